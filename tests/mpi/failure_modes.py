#!/usr/bin/env python3
"""How a multi-rank job ends when a rank fails (tests/mpi/failure_probe.cpp):
- a rank that throws while the others wait in a collective call ends the whole job, nonzero,
  with the error and the rank named, within a time limit (never a hang);
- an input refused on every rank (Communicator::agree) is reported once, with exit status 2;
- a run without failure ends with status 0.
Usage: failure_modes.py MPIEXEC PROBE [RANKS]"""
import subprocess
import sys

mpiexec, probe = sys.argv[1], sys.argv[2]
ranks = int(sys.argv[3]) if len(sys.argv) > 3 else 2
failures = []


def run(mode):
    cmd = [mpiexec, "--oversubscribe", "-n", str(ranks), probe, mode]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        failures.append(f"{mode}: the job hung (no end within 60 s)")
        return None
    return p


p = run("throw")
if p is not None:
    out = p.stdout + p.stderr
    want = f"sph: rank {ranks - 1} of {ranks}: density out of band at particle 17"
    if p.returncode == 0:
        failures.append(f"throw: exit status 0, expected nonzero\n{out}")
    if want not in out:
        failures.append(f"throw: the output does not name the rank and the error ({want!r}):\n{out}")
    if "probe finished" in out:
        failures.append(f"throw: the other ranks went on:\n{out}")

p = run("refuse")
if p is not None:
    out = p.stdout + p.stderr
    message = "sph: --dx = 0.5: must be in [0.005, 0.1]"
    if p.returncode != 2:
        failures.append(f"refuse: exit status {p.returncode}, expected 2\n{out}")
    if out.count(message) != 1:
        failures.append(f"refuse: the message appears {out.count(message)} times, expected once:\n{out}")

p = run("pass")
if p is not None and (p.returncode != 0 or "probe finished" not in p.stdout):
    failures.append(f"pass: exit status {p.returncode}\n{p.stdout}{p.stderr}")

for f in failures:
    print("FAILED", f)
print(f"failure modes on {ranks} ranks: {3 - len(failures)} of 3 as expected"
      if not failures else f"{len(failures)} failure mode(s) not as expected")
sys.exit(1 if failures else 0)
