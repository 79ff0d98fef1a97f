#!/usr/bin/env python3
"""Bad command lines and bad scene files of sph-dambreak: each must exit with status 2 (not
crash, not run) and a message naming the option or key, the value and what is allowed."""
import os
import subprocess
import sys
import tempfile

exe = sys.argv[1]
marin = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "dambreak",
                     "marin.toml")
good = open(marin).read()
scenes = tempfile.mkdtemp(prefix="sph-bad-scenes-")


def scene(name, text):
    """A scene file in the temporary folder (its measured file is the bundled one)."""
    path = os.path.join(scenes, name + ".toml")
    text = text.replace('file = "data/measured_H2_H4_P1.csv"',
                        'file = "' + os.path.join(os.path.dirname(marin), "data",
                                                  "measured_H2_H4_P1.csv") + '"')
    open(path, "w").write(text)
    return path
table = [
    (["--dx", "0"], "invalid --dx '0': must be a number of metres in [0.005, 0.2]"),
    (["--dx", "-0.04"], "invalid --dx '-0.04'"),
    (["--dx", "abc"], "invalid --dx 'abc'"),
    (["--dx", "nan"], "invalid --dx 'nan'"),
    (["--dx"], "invalid --dx '': needs a value"),
    (["--particles", "10"], "invalid --particles '10'"),
    (["--h-over-dx", "0.5"], "invalid --h-over-dx '0.5'"),
    (["--t-end", "0"], "invalid --t-end '0'"),
    (["--t-end", "100"], "invalid --t-end '100'"),
    (["--max-steps", "0"], "invalid --max-steps '0'"),
    (["--courant", "0"], "invalid --courant '0'"),
    (["--courant", "1.5"], "invalid --courant '1.5'"),
    (["--alpha", "-1"], "invalid --alpha '-1'"),
    (["--density-band", "2"], "invalid --density-band '2'"),
    (["--min-distance", "1"], "invalid --min-distance '1'"),
    (["--exclude-max", "-1"], "invalid --exclude-max '-1'"),
    (["--rebalance-above", "0.5"], "invalid --rebalance-above '0.5': must be 0 (never) or a number in [1, 100]"),
    (["--rebalance-above", "nan"], "invalid --rebalance-above 'nan'"),
    (["--exclude-max", "2.5"], "invalid --exclude-max '2.5'"),
    (["--threads", "0"], "invalid --threads '0'"),
    (["--vtk-every", "-1"], "invalid --vtk-every '-1'"),
    (["--sample-every", "0.1"], "invalid --sample-every '0.1'"),
    (["--checkpoint-every", "-1"], "invalid --checkpoint-every '-1'"),
    (["--case", "0"], "invalid --case '0': must be an integer in 1..13"),
    (["--case", "14"], "invalid --case '14'"),
    (["--case", "2.5"], "invalid --case '2.5'"),
    (["--integrator", "euler"], "invalid --integrator 'euler': must be one of predictor-corrector | verlet | symplectic"),
    (["--filter", "shepard"], "invalid --filter 'shepard': must be one of none | mls | delta-sph"),
    (["--viscosity", "sph"], "invalid --viscosity 'sph'"),
    (["--kernel", "gauss"], "invalid --kernel 'gauss'"),
    (["--shifting", "lind"], "invalid --shifting 'lind': must be one of none | fickian"),
    (["--shifting", "fickian", "--kernel", "cubic"], "invalid --shifting 'fickian': needs --kernel wendland"),
    (["--boundary", "ghost"], "invalid --boundary 'ghost': must be one of dbc | mdbc"),
    (["--boundary", "mdbc", "--kernel", "cubic"], "invalid --boundary 'mdbc': needs --kernel wendland and --integrator symplectic"),
    (["--boundary", "mdbc", "--integrator", "verlet"], "invalid --boundary 'mdbc': needs --kernel wendland and --integrator symplectic"),
    (["--sound-speed", "0"], "invalid --sound-speed '0': must be a speed in m/s in (0, 1000]"),
    (["--xsph", "2"], "invalid --xsph '2': must be a number in [0, 1]"),
    (["--wall-factor", "11"], "invalid --wall-factor '11': must be a number in [0, 10]"),
    (["--wall-factor", "0", "--viscosity", "laminar+sps"],
     "invalid --wall-factor '0': scales the artificial viscosity; the composition's viscosity, laminar+sps, has none"),
    (["--case", "2", "--wall-factor", "0.5"], "invalid --wall-factor '0.5': scales the artificial viscosity"),
    (["--bogus"], "invalid option '--bogus': unknown option"),
    (["--measured", "/nonexistent/measured.csv"], "invalid --measured '/nonexistent/measured.csv': cannot read"),
    (["--resume", "/nonexistent/checkpoint.sphc"], "cannot open checkpoint /nonexistent/checkpoint.sphc"),
    (["study", "--dx-list", "0.04,1"], "invalid --dx-list '1'"),
    (["study", "--boundary", "mdbc"], "invalid --boundary 'mdbc': runs single cases only"),
    (["stability", "--boundary", "mdbc"], "invalid --boundary 'mdbc': runs single cases only"),
    (["study", "--cases", "1,13"], "invalid --cases '13'"),
    (["study", "--twins", "--shifting", "fickian"],
     "invalid --twins '--shifting fickian': adds Fickian shifting to each case"),
    (["study", "--twins", "--kernel", "cubic"], "invalid --twins '--kernel cubic': adds Fickian shifting"),
    (["--twins"], "invalid option '--twins': unknown option"),
    (["study", "--resume", "x.sphc"], "invalid --resume 'x.sphc': resumes single runs only"),
    (["stability", "--courant", "5"], "invalid --courant '5'"),
    (["--scene", "/nonexistent/scene.toml"], "scene /nonexistent/scene.toml: cannot read"),
    (["--scene", scene("unknown_key", good.replace("wall_layers = 2", "wall_layers = 2\ncolour = 3"))],
     "tank.colour = 3: unknown key"),
    (["--scene", scene("typo_table", good.replace("[fluid]", "[fluids]"))], "fluids = "),
    (["--scene", scene("syntax", good.replace("size = [3.22, 1.0, 1.0]", "size = [3.22, 1.0"))],
     "syntax.toml:"),
    (["--scene", scene("no_tank", good.replace("[tank]", "[tank_]"))], "tank = (missing): is required"),
    (["--scene", scene("size2", good.replace("size = [3.22, 1.0, 1.0]", "size = [3.22, 1.0]"))],
     "tank.size = [3.22, 1]: must be [length, width, height]"),
    (["--scene", scene("negative", good.replace("size = [3.22, 1.0, 1.0]", "size = [3.22, -1.0, 1.0]"))],
     "tank.size = "),
    (["--scene", scene("water_out", good.replace("max = [3.22, 1.0, 0.55]", "max = [3.5, 1.0, 0.55]"))],
     "water.max = [3.5, 1, 0.55]: must lie inside the tank"),
    (["--scene", scene("water_flat", good.replace("max = [3.22, 1.0, 0.55]", "max = [3.22, 1.0, 0.0]"))],
     "water.max = [3.22, 1, 0]: must exceed min"),
    (["--scene", scene("floating", good.replace("min = [0.6635, 0.2985, 0.0]", "min = [0.6635, 0.2985, 0.1]"))],
     "obstacle[0].min = [0.6635, 0.2985, 0.1]: z must be 0"),
    (["--scene", scene("gauge_out", good.replace("x = 2.638", "x = 4.0"))],
     "gauge[3].x = 4: must lie in the tank"),
    (["--scene", scene("sensor_out", good.replace("position = [0.8245, 0.4745, 0.021]", "position = [0.8245, 0.4745, 1.5]"))],
     "sensor[0].position = [0.8245, 0.4745, 1.5]: must lie inside the tank"),
    (["--scene", scene("zero_normal", good.replace("normal = [1.0, 0.0, 0.0]", "normal = [0.0, 0.0, 0.0]", 1))],
     "sensor[0].normal = [0, 0, 0]: must not be zero"),
    (["--scene", scene("wide_face", good.replace("normal = [1.0, 0.0, 0.0]", "normal = [1.0, 0.0, 0.0]\nface_diameter = 0.1", 1))],
     "sensor[0].face_diameter = 0.1: must be a diameter in [0, 0.05] m"),
    (["--scene", scene("duplicate", good.replace('name = "H3"', 'name = "H2"'))],
     "gauge[2].name = H2: must be unique"),
    (["--scene", scene("columns", good.replace('columns = ["H2", "H4", "P1"]', 'columns = ["H2", "H9", "P1"]'))],
     'measured.columns = "H9": must name a gauge or sensor'),
    (["--scene", scene("density", good.replace("density = 1000.0", "density = -1000.0"))],
     "fluid.density = -1000: must be in [1, 1e5]"),
    (["--scene", scene("dx", good.replace("dx = 0.04", "dx = 0"))],
     "run.dx = 0: must be a spacing in [0.005, 0.2] m"),
    (["--scene", scene("window", good.replace("sensor_window = 0.0 ", "sensor_window = 0.5 "))],
     "run.sensor_window = 0.5: must be in [0, 0.1] s; 0 = instantaneous readings"),
    (["--scene", scene("layers", good.replace("wall_layers = 2", "wall_layers = 2.5"))],
     "tank.wall_layers = 2.5: must be an integer in 1..10"),
    (["--scene", scene("wall_height", good.replace("wall_layers = 2", "wall_layers = 2\nwall_height = 1.5"))],
     "tank.wall_height = 1.5: must be in (0, tank.size[2]] m"),
    (["--scene", scene("wall_below_water", good.replace("wall_layers = 2", "wall_layers = 2\nwall_height = 0.5"))],
     "tank.wall_height = 0.5: must be above the water's top, water.max[2] = 0.55 m"),
    (["--scene", scene("water_in_obstacle", good.replace("min = [1.992, 0.0, 0.0]", "min = [0.67, 0.3, 0.0]")
                                               .replace("max = [3.22, 1.0, 0.55]", "max = [0.82, 0.7, 0.15]"))],
     "no fluid particle at dx = 0.04 m (the water box lies inside obstacles"),
    (["--scene", scene("water_thin", good.replace("max = [3.22, 1.0, 0.55]", "max = [3.22, 1.0, 0.01]"))],
     "no fluid particle at dx = 0.04 m"),
    (["--scene", scene("asymmetric", good.replace("min = [0.6635, 0.2985, 0.0]", "min = [0.6635, 0.1, 0.0]")), "--half"],
     "invalid --half"),
]
failures = 0
for args, needle in table:
    res = subprocess.run([exe] + args, capture_output=True, text=True, timeout=120)
    ok = res.returncode == 2 and needle in res.stderr
    if not ok:
        failures += 1
        print(f"FAIL {args}: status {res.returncode}, stderr: {res.stderr.strip()}")
    else:
        print(f"ok   {' '.join(args)}: {res.stderr.strip().splitlines()[0]}")
print(f"{len(table)} bad command lines, {failures} failures")
import shutil
shutil.rmtree(scenes)
sys.exit(1 if failures else 0)
