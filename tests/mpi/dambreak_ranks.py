#!/usr/bin/env python3
"""sph-dambreak under mpirun (a build with SPH_WITH_MPI) against the same run on one rank:
- MARIN case 9 at dx 0.06, --half, 0.5 s (through the impact on the box, which P2-P4 read; P1
  is dry at this dx) on 2, 3 and 4 ranks writes
  gauges.csv and pressure.csv byte for byte as on one rank, with run.json naming the ranks;
- the snapshot's pieces (particles_*.pvtu, one .vtu per rank) read back with VTK hold every
  particle once, with the one-rank snapshot's densities;
- case 1 (predictor-corrector), case 5 (Verlet), case 12 (MLS + laminar+SPS) and case 13
  (delta-SPH + Fickian shifting) on 3 ranks, shorter, the same; case 13 with mDBC on 2 and 4;
  case 9 with the cubic spline and Monaghan's tensile correction on 3;
- case 9 stopped halfway on 2 ranks (by --max-steps, with --checkpoint-every) and resumed on 3
  writes gauges.csv and pressure.csv byte for byte as the straight run on one rank; so does a
  4-rank checkpoint resumed by one process;
- removing particles (--density-band, --exclude-max) on 3 ranks: the same outputs and the same
  list of removals in run.json as on one rank;
- a bad option, and what is not distributed yet (the study mode), are refused
  with one message and exit status 2.
Usage: dambreak_ranks.py MPIEXEC SPH_DAMBREAK"""
import json
import os
import subprocess
import sys
import tempfile

mpiexec, program = sys.argv[1], sys.argv[2]
failures = []


def run(ranks, out, *args, timeout=600):
    cmd = [mpiexec, "--oversubscribe", "-n", str(ranks), program, "--no-progress",
           "--threads", "1", "--out", out, *args]
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        failures.append(f"{' '.join(cmd)}: no end within {timeout} s")
        return None


def read(path):
    with open(path, "rb") as f:
        return f.read()


def densities(path):
    import vtk  # python3-vtk9
    from vtk.util.numpy_support import vtk_to_numpy
    reader = vtk.vtkXMLPUnstructuredGridReader() if path.endswith(".pvtu") else \
        vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    return grid.GetNumberOfPoints(), sorted(vtk_to_numpy(grid.GetPointData().GetArray("density")))


with tempfile.TemporaryDirectory() as tmp:
    def same_outputs(label, ranks_list, *args):
        base = os.path.join(tmp, f"{label}-1")
        p = run(1, base, *args)
        if p is None or p.returncode != 0:
            failures.append(f"{label} on 1 rank failed: {p and p.stderr}")
            return None
        for ranks in ranks_list:
            out = os.path.join(tmp, f"{label}-{ranks}")
            p = run(ranks, out, *args)
            if p is None:
                continue
            if p.returncode != 0:
                failures.append(f"{label} on {ranks} ranks: exit {p.returncode}\n{p.stderr}")
                continue
            for name in ("gauges.csv", "pressure.csv"):
                if read(os.path.join(base, name)) != read(os.path.join(out, name)):
                    failures.append(f"{label}: {name} on {ranks} ranks differs from 1 rank")
            info = json.load(open(os.path.join(out, "run.json")))
            if info["ranks"] != ranks or info["status"] != "completed":
                failures.append(f"{label} on {ranks} ranks: run.json says ranks {info['ranks']}, "
                                f"status {info['status']}")
        return base

    base = same_outputs("case9", [2, 3, 4], "--case", "9", "--dx", "0.06", "--half",
                        "--t-end", "0.5", "--vtk-every", "0.25")
    if base is not None:
        rows = read(os.path.join(base, "pressure.csv")).decode().splitlines()[1:]
        if max(float(v) for r in rows for v in r.split(",")[1:]) <= 0:
            failures.append("case9: no sensor reads a pressure: the comparison misses the impact")
        n1, rho1 = densities(os.path.join(base, "particles_00002.vtu"))
        n4, rho4 = densities(os.path.join(tmp, "case9-4", "particles_00002.pvtu"))
        pieces = [f for f in os.listdir(os.path.join(tmp, "case9-4")) if f.startswith("particles_00002_")]
        if len(pieces) != 4:
            failures.append(f"case9 on 4 ranks: {len(pieces)} pieces of snapshot 2, expected 4")
        if n1 != n4 or rho1 != rho4:
            failures.append(f"case9: the 4-rank snapshot holds {n4} particles (1 rank: {n1}) "
                            "or other densities")
    if base is not None:
        # stop halfway on 2 ranks, resume on 3; stop on 4 ranks, resume on 1
        steps = json.load(open(os.path.join(base, "run.json")))["steps"]
        for first, then in ((2, 3), (4, 1)):
            out = os.path.join(tmp, f"case9-ckpt-{first}-{then}")
            p = run(first, out, "--case", "9", "--dx", "0.06", "--half", "--t-end", "0.5",
                    "--max-steps", str(steps // 2), "--checkpoint-every", "0.1")
            if p is None or p.returncode != 0:
                failures.append(f"case9 stopped on {first} ranks: {p and p.stderr}")
                continue
            p = run(then, out, "--resume", os.path.join(out, "checkpoint.sphc"),
                    "--max-steps", "100000000")
            if p is None or p.returncode != 0:
                failures.append(f"case9 resumed on {then} ranks: {p and p.stderr}")
                continue
            for name in ("gauges.csv", "pressure.csv"):
                if read(os.path.join(base, name)) != read(os.path.join(out, name)):
                    failures.append(f"case9 stopped on {first} ranks and resumed on {then}: {name} "
                                    "differs from the straight run on 1 rank")
            info = json.load(open(os.path.join(out, "run.json")))
            if info["steps"] != steps or info["ranks"] != then:
                failures.append(f"case9 resumed on {then} ranks: {info['steps']} steps "
                                f"(straight: {steps}), ranks {info['ranks']}")
    same_outputs("case1", [3], "--case", "1", "--dx", "0.06", "--half", "--t-end", "0.2")
    same_outputs("case5", [3], "--case", "5", "--dx", "0.06", "--half", "--t-end", "0.2")
    # removals: a density band of 1.2 % that some particles leave, up to 1000 of them
    base = same_outputs("exclude", [3], "--case", "9", "--dx", "0.06", "--half", "--t-end", "0.3",
                        "--density-band", "0.012", "--exclude-max", "1000")
    if base is not None:
        one = json.load(open(os.path.join(base, "run.json")))["exclusions"]
        three = json.load(open(os.path.join(tmp, "exclude-3", "run.json")))["exclusions"]
        if not one or one != three:
            failures.append(f"--exclude-max: {len(one)} removals on 1 rank, {len(three)} on 3, "
                            "or another list")
    same_outputs("case13", [3], "--case", "13", "--dx", "0.06", "--half", "--t-end", "0.2")
    same_outputs("case12", [3], "--case", "12", "--dx", "0.06", "--half", "--t-end", "0.2")
    # mDBC: 3 wall layers, a solid box, ghost nodes up to 5 dx from their particles
    same_outputs("case13-mdbc", [2, 4], "--case", "13", "--boundary", "mdbc", "--dx", "0.06",
                 "--half", "--t-end", "0.2")

    # SPHysics' set-up: the cubic spline with Monaghan's tensile correction
    same_outputs("tensile", [3], "--case", "9", "--kernel", "cubic", "--tensile", "monaghan",
                 "--dx", "0.06", "--half", "--t-end", "0.2")

    for args, text in ((["--dx", "5"], "invalid --dx '5'"),
                       (["study", "--cases", "9"], "invalid study/stability")):
        if args[0] == "study":  # the mode comes first, before run's options
            cmd = [mpiexec, "--oversubscribe", "-n", "3", program, *args, "--out",
                   os.path.join(tmp, "refused")]
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        else:
            p = run(3, os.path.join(tmp, "refused"), *args, timeout=120)
        if p is None:
            continue
        said = p.stdout + p.stderr
        if p.returncode != 2 or said.count(text) != 1:
            failures.append(f"{args} on 3 ranks: exit {p.returncode}, {said.count(text)} messages "
                            f"with {text!r} (expected exit 2 and one):\n{said}")

for f in failures:
    print("FAILED", f)
print("sph-dambreak under mpirun: " + ("as on one rank" if not failures else f"{len(failures)} failure(s)"))
sys.exit(1 if failures else 0)
