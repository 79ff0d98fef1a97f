#!/usr/bin/env python3
"""Reliability of sph-dambreak on a short, coarse 3D run (dx = 0.08 m, 0.1 s):
- determinism: the same inputs give bitwise-identical outputs, run after run and on 1 or 2
  threads;
- checkpoint and resume: a run stopped halfway (by --max-steps) and resumed gives gauges,
  pressures, snapshots and final particles bitwise identical to the run that went straight
  through;
- interrupt: SIGINT and SIGTERM during a run exit with status 4 after writing a checkpoint;
  resuming it reproduces the straight run;
- damaged checkpoints (truncated, corrupted, other version, not a checkpoint) are refused with
  a message and status 2, and the outputs they would continue are left untouched."""
import filecmp
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

exe = sys.argv[1]
root = tempfile.mkdtemp(prefix="sph-reliability-")
common = ["--dx", "0.08", "--vtk-every", "0.025", "--no-progress"]
T_END = "0.1"
outputs = ["gauges.csv", "pressure.csv", "particles.pvd"]


def run(args, expect):
    res = subprocess.run([exe] + args, capture_output=True, text=True)
    assert res.returncode == expect, (args, res.returncode, res.stdout, res.stderr)
    return res


def folder(name):
    return os.path.join(root, name)


def snapshots(d):
    return sorted(f for f in os.listdir(d) if f.endswith(".vtu"))


def same_outputs(a, b):
    files = outputs + snapshots(a)
    assert snapshots(a) == snapshots(b), (snapshots(a), snapshots(b))
    match, mismatch, errors = filecmp.cmpfiles(a, b, files, shallow=False)
    assert not mismatch and not errors, f"{a} and {b} differ in {mismatch + errors}"
    return len(files)


def straight_and_resumed(args, name):
    """Runs args straight into folder name, and stopped halfway (with checkpoints every 0.01 s)
    and resumed into name + "2"; checks that both write the same outputs, bit for bit, and
    returns the straight run's step count."""
    run(args + ["--out", folder(name)], 0)
    total = json.load(open(os.path.join(folder(name), "run.json")))["steps"]
    run(args + ["--max-steps", str(total // 2), "--checkpoint-every", "0.01",
                "--out", folder(name + "2")], 0)
    run(["--resume", os.path.join(folder(name + "2"), "checkpoint.sphc"), "--max-steps",
         "100000000", "--no-progress"], 0)
    same_outputs(folder(name), folder(name + "2"))
    return total


# Determinism: three straight runs, two on 2 threads and one on 1.
run(common + ["--t-end", T_END, "--threads", "2", "--out", folder("A")], 0)
run(common + ["--t-end", T_END, "--threads", "2", "--out", folder("A2")], 0)
run(common + ["--t-end", T_END, "--threads", "1", "--out", folder("A1")], 0)
n = same_outputs(folder("A"), folder("A2"))
same_outputs(folder("A"), folder("A1"))
print(f"determinism: {n} files bitwise identical over 3 runs (2, 2 and 1 threads)")
steps = json.load(open(os.path.join(folder("A"), "run.json")))["steps"]
assert steps > 20, steps

# Stop halfway by the step limit, with periodic checkpoints; resume to the end.
run(common + ["--t-end", T_END, "--threads", "2", "--max-steps", str(steps // 2),
              "--checkpoint-every", "0.01", "--out", folder("B")], 0)
ckpt = os.path.join(folder("B"), "checkpoint.sphc")
assert os.path.exists(ckpt) and not os.path.exists(ckpt + ".tmp")
run(["--resume", ckpt, "--max-steps", "100000000", "--threads", "2", "--no-progress"], 0)
same_outputs(folder("A"), folder("B"))
b = json.load(open(os.path.join(folder("B"), "run.json")))
assert b["status"] == "completed" and b["steps"] == steps and b["resumed_from"] == ckpt
print(f"checkpoint: stopped at step {steps // 2} of {steps}, resumed: outputs bitwise identical")

# The same with the symmetry plane (--half): its mirror ghosts are rebuilt on resuming.
half_steps = straight_and_resumed(common + ["--t-end", "0.05", "--threads", "2", "--half"], "H")
print(f"checkpoint with --half: stopped at step {half_steps // 2} of {half_steps}, resumed: "
      "outputs bitwise identical")

# A composition option the signature holds only when it is not its default (--wall-factor):
# resuming keeps it, and the resumed run is the straight one.
wf_steps = straight_and_resumed(
    common + ["--t-end", "0.05", "--threads", "2", "--wall-factor", "0.5"], "W")
w2 = json.load(open(os.path.join(folder("W2"), "run.json")))
assert w2["composition"]["wall_factor"] == 0.5, w2["composition"]
run(["--resume", os.path.join(folder("W2"), "checkpoint.sphc"), "--wall-factor", "1"], 2)
print(f"checkpoint with --wall-factor 0.5: stopped at step {wf_steps // 2} of {wf_steps}, "
      "resumed: outputs bitwise identical; changing it on resuming is refused")

# A sensor time window (the scene's run.sensor_window): the readings of the window are part of
# the checkpoint, so the resumed run writes the same means. A floor sensor under the reservoir
# reads the water from the start (the box's sensors stay dry in 0.1 s).
source_scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples",
                            "dambreak", "marin.toml")
scene_text = open(source_scene).read()
assert "sensor_window = 0.0 " in scene_text and 'file = "data/' in scene_text
scene_text = scene_text.replace('file = "data/', 'file = "' +
                                os.path.dirname(os.path.abspath(source_scene)) + '/data/')
scene_text += '\n[[sensor]]\nname = "F1"\nposition = [2.6, 0.5, 0.0]\nnormal = [0.0, 0.0, 1.0]\n'
for name, window in [("instant", "0.0 "), ("windowed", "0.01")]:
    with open(os.path.join(root, name + ".toml"), "w") as f:
        f.write(scene_text.replace("sensor_window = 0.0 ", "sensor_window = " + window))
tw_steps = straight_and_resumed(
    common + ["--t-end", "0.05", "--threads", "2", "--scene", os.path.join(root, "windowed.toml")],
    "T")
run(common + ["--t-end", "0.05", "--threads", "2", "--scene", os.path.join(root, "instant.toml"),
              "--out", folder("T0")], 0)
t_json = json.load(open(os.path.join(folder("T"), "run.json")))
assert t_json["sensor_reading"]["time_window"] == 0.01, t_json["sensor_reading"]
assert filecmp.cmp(os.path.join(folder("T"), "gauges.csv"), os.path.join(folder("T0"), "gauges.csv"),
                   shallow=False), "the window changes the pressures only"


def floor_sensor(d):
    rows = [line.split(",") for line in open(os.path.join(d, "pressure.csv")).read().split()[1:]]
    return [(float(r[0]), float(r[-1])) for r in rows]


windowed, instant = floor_sensor(folder("T")), floor_sensor(folder("T0"))
assert [t for t, _ in windowed] == [t for t, _ in instant]
assert min(p for _, p in windowed) > 1000, "the floor sensor is wet throughout"
assert windowed != instant, "the window averages the readings"
print(f"sensor time window 0.01 s: stopped at step {tw_steps // 2} of {tw_steps}, resumed: "
      "outputs bitwise identical; the gauges are those without a window")

# Removing particles instead of stopping (--exclude-max): a density band of 1.2 % is left by
# some 50 fluid particles in 0.1 s (the first at about 0.037 s, before the halfway stop). The
# run completes, lists each removal, and stopping and resuming it changes nothing.
excl = common + ["--t-end", T_END, "--threads", "2", "--density-band", "0.012"]
run(excl + ["--exclude-max", "1000", "--out", folder("E")], 0)
e = json.load(open(os.path.join(folder("E"), "run.json")))
assert e["status"] == "completed" and 0 < e["excluded"] < e["particles"]["fluid"], e["excluded"]
assert len(e["exclusions"]) == e["excluded"]
assert all(x["check"] in ("density out of band", "particle left the domain") and x["t"] > 0
           for x in e["exclusions"])
assert len({x["particle"] for x in e["exclusions"]}) == e["excluded"], "each particle once"
excl_steps = e["steps"]
run(excl + ["--exclude-max", "1000", "--max-steps", str(excl_steps // 2),
            "--checkpoint-every", "0.01", "--out", folder("E2")], 0)
first_part = json.load(open(os.path.join(folder("E2"), "run.json")))["excluded"]
assert 0 < first_part < e["excluded"], (first_part, e["excluded"])
run(["--resume", os.path.join(folder("E2"), "checkpoint.sphc"), "--max-steps", "100000000",
     "--no-progress"], 0)
same_outputs(folder("E"), folder("E2"))
e2 = json.load(open(os.path.join(folder("E2"), "run.json")))
assert e2["exclusions"] == e["exclusions"], "the resumed run lists the same removals"
# Beyond the allowed number the run stops as without the option, with the removals so far.
res = run(excl + ["--exclude-max", "10", "--out", folder("E3")], 3)
e3 = json.load(open(os.path.join(folder("E3"), "run.json")))
# (those that failed in the step that stopped it are not removed: the state is that step's)
assert e3["status"] == "unstable" and 0 < e3["excluded"] <= 10, (e3["status"], e3["excluded"])
assert e3["diagnosis"].startswith("density out of band"), e3["diagnosis"]
print(f"--exclude-max: {e['excluded']} particles removed, {first_part} before the halfway stop; "
      "resumed: outputs and removal list identical; a limit of 10 stops the run")

# A resumed run refuses to change the scene.
res = run(["--resume", ckpt, "--dx", "0.05"], 2)
assert "--dx" in res.stderr and "fixed by the checkpoint" in res.stderr, res.stderr

# Interrupt with each signal while the run is in progress, then resume.
for sig in (signal.SIGINT, signal.SIGTERM):
    d = folder(f"C{int(sig)}")
    os.makedirs(d)
    proc = subprocess.Popen([exe] + common + ["--t-end", T_END, "--threads", "2", "--out", d],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    gauges = os.path.join(d, "gauges.csv")
    deadline = time.time() + 120
    while time.time() < deadline:
        if os.path.exists(gauges) and sum(1 for _ in open(gauges)) > 6:
            break
        time.sleep(0.005)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 4, (sig, proc.returncode, out, err)
    info = json.load(open(os.path.join(d, "run.json")))
    assert info["status"] == "interrupted", info["status"]
    t_stop = info["simulated_time"]
    assert 0 < t_stop < float(T_END), t_stop
    run(["--resume", os.path.join(d, "checkpoint.sphc"), "--no-progress"], 0)
    same_outputs(folder("A"), d)
    print(f"{signal.Signals(sig).name}: stopped at t = {t_stop:.4f} s with status 4; "
          "resumed: outputs bitwise identical")

# Damaged checkpoints are refused before the outputs are touched.
good = open(ckpt, "rb").read()
gauges_before = open(os.path.join(folder("B"), "gauges.csv"), "rb").read()
bad = {
    "truncated": (good[: len(good) // 2], "truncated"),
    "corrupted": (good[:200] + bytes([good[200] ^ 1]) + good[201:], "checksum mismatch"),
    "version": (good[:8] + bytes([good[8] + 1]) + good[9:], f"format version {good[8] + 1}"),
    "foreign": (b"t,H1,H2,H3,H4\n", "not an sph checkpoint"),
    "empty": (b"", "not an sph checkpoint"),
}
for name, (content, needle) in bad.items():
    path = os.path.join(folder("B"), f"{name}.sphc")
    open(path, "wb").write(content)
    res = run(["--resume", path, "--no-progress"], 2)
    assert needle in res.stderr, (name, res.stderr)
    print(f"{name} checkpoint refused: {res.stderr.strip().splitlines()[0]}")
res = run(["--resume", os.path.join(root, "missing.sphc")], 2)
assert "cannot open checkpoint" in res.stderr, res.stderr
assert open(os.path.join(folder("B"), "gauges.csv"), "rb").read() == gauges_before

shutil.rmtree(root)
print("reliability: all checks passed")
