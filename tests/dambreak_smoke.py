#!/usr/bin/env python3
"""Smoke test of sph-dambreak: a very short, coarse 3D run whose outputs must have the
documented format. Reads a particle snapshot back with the VTK library (python3-vtk9)."""
import csv
import json
import math
import os
import subprocess
import sys
import shutil
import tempfile

exe = sys.argv[1]
root = tempfile.mkdtemp(prefix="sph-smoke-")


def scratch(prefix):
    """A new folder under the test's root folder (removed when every check has passed)."""
    return tempfile.mkdtemp(prefix=prefix, dir=root)


out = scratch("run-")
cmd = [exe, "--dx", "0.08", "--t-end", "0.05", "--vtk-every", "0.025", "--out", out,
       "--no-progress", "--threads", "2"]
res = subprocess.run(cmd, capture_output=True, text=True)
print(res.stdout, res.stderr)
assert res.returncode == 0, f"exit status {res.returncode}"


def rows(name, header):
    with open(os.path.join(out, name)) as f:
        r = list(csv.reader(f))
    assert r[0] == header, f"{name} header {r[0]}"
    data = [[float(x) for x in row] for row in r[1:]]
    assert all(len(row) == len(header) and all(math.isfinite(v) for v in row) for row in data)
    t = [row[0] for row in data]
    assert t[0] == 0.0 and t[-1] >= 0.05 - 1e-9, "covers [0, t_end]"
    assert all(b - a <= 0.01 + 1e-9 for a, b in zip(t, t[1:])), "sampled at least every 0.01 s"
    return data


gauges = rows("gauges.csv", ["t", "H1", "H2", "H3", "H4"])
pressure = rows("pressure.csv", ["t"] + [f"P{k}" for k in range(1, 9)])
# At t = 0 the reservoir gauge H4 reads the still-water depth 0.55 m within a quarter of a
# particle spacing (the water height integrates the fluid fraction), and the dry gauges read 0.
h4 = gauges[0][4]
assert abs(h4 - 0.55) < 0.02, f"H4(0) = {h4}"
assert gauges[0][1] == 0 and gauges[0][2] == 0, "H1, H2 dry at t = 0"

run = json.load(open(os.path.join(out, "run.json")))
for key in ["composition", "dx", "h", "c0", "particles", "steps", "wall_seconds",
            "particle_steps_per_second", "threads", "status", "diagnosis", "metrics"]:
    assert key in run, key
assert run["status"] == "completed"
assert run["particles"]["fluid"] > 0 and run["particles"]["boundary"] > 0
assert run["threads"] == 2
for key in ["nrmse_h2", "nrmse_h4", "h2_first_above_2cm", "p1_peak", "p1_peak_time",
            "p1_first_above_1kPa"]:
    assert key in run["metrics"], key

import xml.etree.ElementTree as ET
pvd = ET.parse(os.path.join(out, "particles.pvd")).getroot()
sets = pvd.findall("./Collection/DataSet")
assert len(sets) >= 2, "at least two snapshots"
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
reader = vtkXMLUnstructuredGridReader()
reader.SetFileName(os.path.join(out, sets[0].get("file")))
reader.Update()
grid = reader.GetOutput()
n = run["particles"]["fluid"] + run["particles"]["boundary"]
assert grid.GetNumberOfPoints() == n, f"{grid.GetNumberOfPoints()} points, expected {n}"
pd = grid.GetPointData()
for name in ["velocity", "density", "pressure", "kind"]:
    assert pd.GetArray(name) is not None, name
rho = pd.GetArray("density")
lo, hi = rho.GetRange()
assert 900 < lo and hi < 1100, f"density range {lo}..{hi}"
kind = pd.GetArray("kind")
fluid = sum(1 for i in range(n) if kind.GetValue(i) == 0)
assert fluid == run["particles"]["fluid"], "kind marks the fluid particles"
# Fluid that flies over the open top's walls is removed as spilled: beyond the outermost wall
# particles in x or y, at or above the highest. run.json gives those limits; they are the
# snapshot's boundary particles' extent (float32 in both).
points = grid.GetPoints()
walls = [points.GetPoint(i) for i in range(n) if kind.GetValue(i) == 1]
limits = run["spill_limits"]
for axis, name in [(0, "x"), (1, "y")]:
    extent = [min(p[axis] for p in walls), max(p[axis] for p in walls)]
    assert all(abs(a - b) < 1e-6 for a, b in zip(limits[name], extent)), (name, limits, extent)
assert abs(limits["height"] - max(p[2] for p in walls)) < 1e-6, limits
assert run["spilled"] == 0 and run["spills"] == [], run["spills"]
# The thread governor: run.json says whether it was on and how many steps it ran on one thread;
# on the team of 2 it probes one thread for at least 4 steps after its first 64. With
# --fixed-threads every step runs on the team, --step-times lists each step, and the results
# are the same bit for bit.
governed = {}
for fixed in [False, True]:
    folder = scratch("fixed-" if fixed else "governed-")
    res = subprocess.run([exe, "--dx", "0.08", "--t-end", "1", "--max-steps", "150", "--out",
                          folder, "--no-progress", "--threads", "2", "--step-times"]
                         + (["--fixed-threads"] if fixed else []), capture_output=True, text=True)
    assert res.returncode == 0, f"fixed {fixed}: exit status {res.returncode}: {res.stderr}"
    r = json.load(open(os.path.join(folder, "run.json")))
    assert r["steps"] == 150 and r["adapt_threads"] is (not fixed), r
    with open(os.path.join(folder, "step_times.csv")) as f:
        steps = list(csv.reader(f))
    assert steps[0] == ["step", "t", "wall_seconds", "threads"], steps[0]
    assert [int(row[0]) for row in steps[1:]] == list(range(1, 151)), "one row a step"
    assert all(float(row[2]) > 0 for row in steps[1:]), "wall times > 0"
    assert abs(float(steps[-1][1]) - r["simulated_time"]) < 1e-8 * r["simulated_time"]
    on_one = sum(1 for row in steps[1:] if row[3] == "1")
    assert all(row[3] in ("1", "2") for row in steps[1:]) and on_one == r["single_thread_steps"]
    assert (on_one == 0) if fixed else (on_one >= 4), (fixed, on_one)
    files = [open(os.path.join(folder, n)).read() for n in ["gauges.csv", "pressure.csv"]]
    if fixed:
        assert files == governed["files"], "--fixed-threads gives the same results"
    else:
        governed["files"] = files
# The modified dynamic boundary (mDBC) composes and runs, in the half tank with its symmetry plane.
out_mdbc = scratch("mdbc-")
res = subprocess.run([exe, "--boundary", "mdbc", "--half", "--dx", "0.08", "--t-end", "0.05",
                      "--out", out_mdbc, "--no-progress", "--threads", "2"],
                     capture_output=True, text=True)
assert res.returncode == 0, f"mdbc run: exit status {res.returncode}: {res.stderr}"
run_mdbc = json.load(open(os.path.join(out_mdbc, "run.json")))
assert run_mdbc["status"] == "completed", run_mdbc["status"]
assert "mDBC" in run_mdbc["composition"]["boundary"], run_mdbc["composition"]
# mDBC walls hold the kernel support 2h = 2.6 dx of a particle at the wall: 3 layers, the
# scene's 2 with DBC.
assert run_mdbc["wall_layers"] == 3 and run["wall_layers"] == 2, (run_mdbc["wall_layers"],
                                                                   run["wall_layers"])
# --case 13, the recommended composition, is what --help and docs/dambreak.md say; options after
# it override its values.
for extra, alpha, xsph in [([], 0.0, 0.0), (["--alpha", "0.01", "--xsph", "0.5"], 0.01, 0.5)]:
    out_13 = scratch("case13-")
    res = subprocess.run([exe, "--case", "13"] + extra + ["--dx", "0.08", "--max-steps", "3",
                          "--out", out_13, "--no-progress"], capture_output=True, text=True)
    assert res.returncode == 0, f"case 13 run: exit status {res.returncode}: {res.stderr}"
    c = json.load(open(os.path.join(out_13, "run.json")))["composition"]
    assert (c["integrator"], c["filter"], c["viscosity"], c["shifting"], c["alpha"], c["xsph"]) == \
        ("symplectic", "delta-sph", "artificial", "fickian", alpha, xsph), c
assert run_mdbc["spill_limits"]["y"][1] is None, "nothing spills across the symmetry plane"
# A scene whose walls stop at wall_height, above anything the flow reaches in this run: the same
# particles but the rows above, and bit for bit the same gauges and sensors.
source_scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples",
                            "dambreak", "marin.toml")
scene_text = open(source_scene).read()
assert "wall_layers = 2\n" in scene_text and 'file = "data/' in scene_text


def run_scene(name, text):
    """Runs the smoke run on a scene file of the given text (its measured file the bundled one);
    returns the output folder and its run.json."""
    path = os.path.join(scratch(f"{name}-"), name + ".toml")
    with open(path, "w") as f:
        f.write(text.replace('file = "data/', 'file = "' +
                             os.path.dirname(os.path.abspath(source_scene)) + '/data/'))
    folder = scratch(f"{name}-out-")
    res = subprocess.run([exe, "--scene", path, "--dx", "0.08", "--t-end", "0.05", "--out",
                          folder, "--no-progress", "--threads", "2"], capture_output=True, text=True)
    assert res.returncode == 0, f"{name} run: exit status {res.returncode}: {res.stderr}"
    return folder, json.load(open(os.path.join(folder, "run.json")))


out_walls, run_walls = run_scene(
    "low_walls", scene_text.replace("wall_layers = 2\n", "wall_layers = 2\nwall_height = 0.8\n"))
assert run_walls["particles"]["fluid"] == run["particles"]["fluid"]
assert run_walls["particles"]["boundary"] < run["particles"]["boundary"], "rows above 0.8 m left out"
for name in ["gauges.csv", "pressure.csv"]:
    assert open(os.path.join(out, name)).read() == open(os.path.join(out_walls, name)).read(), \
        f"{name} differs with wall_height = 0.8"
# SPHysics' set-up: the cubic spline with Monaghan's tensile correction composes and runs.
out_tensile = scratch("tensile-")
res = subprocess.run([exe, "--kernel", "cubic", "--tensile", "monaghan", "--dx", "0.08", "--t-end",
                      "0.05", "--out", out_tensile, "--no-progress", "--threads", "2"],
                     capture_output=True, text=True)
assert res.returncode == 0, f"tensile run: exit status {res.returncode}: {res.stderr}"
run_tensile = json.load(open(os.path.join(out_tensile, "run.json")))
assert run_tensile["status"] == "completed", run_tensile["status"]
assert run_tensile["composition"]["tensile_correction"] == "monaghan", run_tensile["composition"]
assert run["composition"]["tensile_correction"] == "none", run["composition"]
# The walls' share of the artificial viscosity (--wall-factor) reaches the composition.
out_wall_factor = scratch("wall-factor-")
res = subprocess.run([exe, "--wall-factor", "0", "--dx", "0.08", "--t-end", "0.05", "--out",
                      out_wall_factor, "--no-progress", "--threads", "2"],
                     capture_output=True, text=True)
assert res.returncode == 0, f"wall-factor run: exit status {res.returncode}: {res.stderr}"
run_wall_factor = json.load(open(os.path.join(out_wall_factor, "run.json")))
assert run_wall_factor["status"] == "completed", run_wall_factor["status"]
assert run_wall_factor["composition"]["wall_factor"] == 0, run_wall_factor["composition"]
assert run["composition"]["wall_factor"] == 1, run["composition"]
# A sensor with a face (face_diameter) reads the area mean over it; run.json says so, and the
# sensors without one read as before, bit for bit.
out_face, run_face = run_scene(
    "face", scene_text.replace("normal = [1.0, 0.0, 0.0]",
                               "normal = [1.0, 0.0, 0.0]\nface_diameter = 0.04", 1))
assert run_face["sensor_reading"]["face_diameter"]["P1"] == 0.04, run_face["sensor_reading"]
assert run_face["sensor_reading"]["face_diameter"]["P2"] == 0, run_face["sensor_reading"]
assert run["sensor_reading"]["face_diameter"]["P1"] == 0, run["sensor_reading"]
assert open(os.path.join(out, "gauges.csv")).read() == open(os.path.join(out_face, "gauges.csv")).read()


def without_p1(folder):
    lines = open(os.path.join(folder, "pressure.csv")).read().splitlines()
    return [line.split(",")[:1] + line.split(",")[2:] for line in lines]


assert without_p1(out_face) == without_p1(out), "t and P2-P8 as before"
# A study with --twins runs each case and then its stabilised twin: the same composition plus
# Fickian shifting, and delta-SPH where laminar+SPS has no filter; study.csv says which is which.
out_study = scratch("study-")
res = subprocess.run([exe, "study", "--cases", "9,2", "--twins", "--dx-list", "0.08", "--t-end",
                      "0.02", "--half", "--out", out_study, "--no-progress", "--threads", "2"],
                     capture_output=True, text=True)
assert res.returncode == 0, f"twin study: exit status {res.returncode}: {res.stderr}"
with open(os.path.join(out_study, "study.csv")) as f:
    study_rows = list(csv.DictReader(f))
composed = [(r["case"], r["integrator"], r["filter"], r["viscosity"], r["shifting"])
            for r in study_rows]
assert composed == [("9", "symplectic", "none", "artificial", "none"),
                    ("9", "symplectic", "none", "artificial", "fickian"),
                    ("2", "predictor-corrector", "none", "laminar+sps", "none"),
                    ("2", "predictor-corrector", "delta-sph", "laminar+sps", "fickian")], composed
for r in study_rows:
    assert r["status"] == "completed" and r["kernel"] == "wendland", r
    assert float(r["alpha"]) == 0.1 and float(r["c0"]) > 0, r
    composition = json.load(open(os.path.join(r["out"], "run.json")))["composition"]
    assert composition["shifting"] == r["shifting"], composition
assert [os.path.basename(r["out"]) for r in study_rows] == ["case9", "case9_twin", "case2",
                                                            "case2_twin"], study_rows
# Bad options: exit status 2 and a message naming the option and the allowed range.
bad = [(["--dx", "0"], "--dx", "[0.005, 0.2]"), (["--dx", "abc"], "--dx", "metres"),
       (["--case", "14"], "--case", "1..13"), (["--case", "2.5"], "--case", "1..13"),
       (["--t-end", "-1"], "--t-end", "(0, 20]"), (["--courant", "1.5"], "--courant", "(0, 1]"),
       (["--threads", "0"], "--threads", "[1, 1024]"), (["--integrator", "euler"], "--integrator", "symplectic"),
       (["--filter", "x"], "--filter", "mls"), (["--viscosity", "x"], "--viscosity", "artificial"),
       (["--kernel", "x"], "--kernel", "wendland"), (["--vtk-every", "-2"], "--vtk-every", "[0, 20]"),
       (["--density-band", "0"], "--density-band", "(0, 1]"), (["--frobnicate"], "option", "unknown"),
       (["--dx"], "--dx", "needs a value"), (["--tensile", "x"], "--tensile", "monaghan"),
       (["--tensile", "monaghan"], "--tensile", "needs --kernel cubic")]
for args, name, allowed in bad:
    r = subprocess.run([exe] + args, capture_output=True, text=True)
    assert r.returncode == 2, f"{args}: exit {r.returncode}"
    assert name in r.stderr and allowed in r.stderr, f"{args}: message {r.stderr!r}"
help_text = subprocess.run([exe, "--help"], capture_output=True, text=True)
assert help_text.returncode == 0 and "--half" in help_text.stdout and "--case" in help_text.stdout
shutil.rmtree(root)
print("dambreak smoke: 6 passed, 0 failed")
