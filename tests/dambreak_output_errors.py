#!/usr/bin/env python3
"""Output errors of sph-dambreak: a full disk and a read-only output folder must end the run
with a clear error (status 2, a message naming the file that could not be written) and never
leave a corrupt checkpoint or a run.json claiming success; after a disk filled up during a run,
the last checkpoint still resumes to the straight run's outputs bit for bit.
A full disk is simulated by a file size limit (RLIMIT_FSIZE, as `ulimit -f`) with SIGXFSZ
ignored, so that a write beyond the limit fails with EFBIG as a full disk's fails with ENOSPC.
The read-only folder is tested as the user running the test or, for root (whom permissions do
not stop), as user nobody; it is skipped with a message where neither is possible."""
import filecmp
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile

exe = sys.argv[1]
root = tempfile.mkdtemp(prefix="sph-output-errors-")
scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "dambreak",
                     "box_tank.toml")
common = ["--scene", scene, "--dx", "0.05", "--t-end", "0.04", "--no-progress", "--threads", "1"]
outputs = ["gauges.csv", "pressure.csv", "particles.pvd"]


def folder(name):
    return os.path.join(root, name)


def run(args, limit=None, user=None):
    def preexec():
        if limit is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        if user is not None:
            os.setgid(user.pw_gid)
            os.setuid(user.pw_uid)
    return subprocess.run([exe] + args, capture_output=True, text=True, preexec_fn=preexec)


def expect_error(res, needles, label):
    assert res.returncode == 2, (label, res.returncode, res.stdout, res.stderr)
    for needle in needles:
        assert needle in res.stderr, (label, needle, res.stderr)
    print(f"{label}: status 2, {res.stderr.strip().splitlines()[-1]}")


def no_success_claimed(d, label):
    """run.json, if written at all, does not say the run completed."""
    path = os.path.join(d, "run.json")
    if os.path.exists(path):
        try:
            status = json.load(open(path)).get("status")
        except ValueError:
            raise AssertionError(f"{label}: run.json is not valid JSON")
        assert status != "completed", f"{label}: run.json claims a completed run"


def snapshots(d):
    return sorted(f for f in os.listdir(d) if f.endswith(".vtu"))


def same_outputs(a, b):
    assert snapshots(a) == snapshots(b), (snapshots(a), snapshots(b))
    files = [f for f in outputs if os.path.exists(os.path.join(a, f))] + snapshots(a)
    _, mismatch, errors = filecmp.cmpfiles(a, b, files, shallow=False)
    assert not mismatch and not errors, f"{a} and {b} differ in {mismatch + errors}"


# The straight runs (with and without snapshots), and the sizes of their files.
snapshotted = folder("snapshotted")
res = run(common + ["--vtk-every", "0.02", "--out", snapshotted])
assert res.returncode == 0, (res.stdout, res.stderr)
straight = folder("straight")
res = run(common + ["--checkpoint-every", "0.01", "--out", straight])
assert res.returncode == 0, (res.stdout, res.stderr)
size = {f: os.path.getsize(os.path.join(d, f)) for d in (snapshotted, straight)
        for f in os.listdir(d)}
first = folder("first")
res = run(common + ["--checkpoint-every", "0.01", "--max-steps", "1", "--out", first])
assert res.returncode == 0, (res.stdout, res.stderr)
first_checkpoint = os.path.getsize(os.path.join(first, "checkpoint.sphc"))
print(f"file sizes: {size}; the checkpoint after one step {first_checkpoint} bytes")

# 1. The sampled series cannot be written: gauges.csv and pressure.csv outgrow a limit of half
# pressure.csv's final size.
limit = size["pressure.csv"] // 2
d = folder("csv_full")
res = run(common + ["--out", d], limit)
expect_error(res, [".csv", "disk full"], f"the series beyond {limit} bytes")
no_success_claimed(d, "csv_full")

# 2. A snapshot cannot be written.
limit = size["particles_00000.vtu"] // 2
d = folder("vtu_full")
res = run(common + ["--vtk-every", "0.02", "--out", d], limit)
expect_error(res, ["particles_00000.vtu"], f"a snapshot beyond {limit} bytes")
no_success_claimed(d, "vtu_full")
assert snapshots(d) == [], f"a torn snapshot was left: {snapshots(d)}"

# 3. The first checkpoint cannot be written: refused, no checkpoint and no .tmp left behind.
limit = first_checkpoint // 2
d = folder("checkpoint_full")
res = run(common + ["--checkpoint-every", "0.01", "--out", d], limit)
expect_error(res, ["checkpoint", "disk full"], f"a checkpoint beyond {limit} bytes")
assert not os.path.exists(os.path.join(d, "checkpoint.sphc"))
assert not os.path.exists(os.path.join(d, "checkpoint.sphc.tmp"))
no_success_claimed(d, "checkpoint_full")

# 4. The disk fills up during the run: the checkpoint grows with the series it holds, so a
# limit between its first and its final size lets the first checkpoints through and stops a
# later one. The last complete checkpoint stays, and resumes (the disk freed) bit for bit.
limit = (first_checkpoint + size["checkpoint.sphc"]) // 2
d = folder("fills_up")
res = run(common + ["--checkpoint-every", "0.01", "--out", d], limit)
expect_error(res, ["checkpoint", "disk full"], f"the disk fills up at {limit} bytes")
no_success_claimed(d, "fills_up")
ckpt = os.path.join(d, "checkpoint.sphc")
assert os.path.exists(ckpt) and not os.path.exists(ckpt + ".tmp")
assert first_checkpoint <= os.path.getsize(ckpt) <= limit
res = run(["--resume", ckpt, "--no-progress", "--threads", "1"])
assert res.returncode == 0, (res.stdout, res.stderr)
same_outputs(straight, d)
print("after the disk filled up: the last checkpoint resumed, outputs bitwise identical")

# 5. A read-only output folder: refused before anything is written, for a new run and for a
# resumed one (whose outputs are left as they were).
user = None
if os.geteuid() == 0:
    import pwd
    try:
        user = pwd.getpwnam("nobody")
    except KeyError:
        user = None
ro_root = tempfile.mkdtemp(prefix="sph-read-only-")
os.chmod(ro_root, 0o755)  # (user nobody must reach the folders in it)
d = os.path.join(ro_root, "new")
os.makedirs(d)
ro = os.path.join(ro_root, "resumed")
shutil.copytree(first, ro)
for p in [ro] + [os.path.join(ro, f) for f in os.listdir(ro)]:
    os.chmod(p, 0o755 if os.path.isdir(p) else 0o644)
os.chmod(d, 0o555)
os.chmod(ro, 0o555)
probe = run(["--version"], user=user)
if os.geteuid() == 0 and user is None:
    print("read-only folder: skipped (running as root and there is no user nobody)")
elif probe.returncode != 0:
    print(f"read-only folder: skipped (cannot run {exe} as user nobody: {probe.stderr.strip()})")
else:
    res = run(common + ["--checkpoint-every", "0.01", "--out", d], user=user)
    expect_error(res, ["cannot write", d], "read-only output folder")
    assert os.listdir(d) == [], os.listdir(d)
    before = {f: open(os.path.join(ro, f), "rb").read() for f in os.listdir(ro)}
    res = run(["--resume", os.path.join(ro, "checkpoint.sphc"), "--t-end", "0.04",
               "--no-progress"], user=user)
    expect_error(res, ["cannot write", ro], "resume into a read-only folder")
    after = {f: open(os.path.join(ro, f), "rb").read() for f in os.listdir(ro)}
    assert after == before, "a refused resume changed the outputs"
os.chmod(d, 0o755)
os.chmod(ro, 0o755)
shutil.rmtree(ro_root)

shutil.rmtree(root)
print("output errors: all checks passed")
