#!/usr/bin/env python3
"""Bad command lines of sph-dambreak: each must exit with status 2 (not crash, not run) and a
message naming the option, the value and the allowed range."""
import subprocess
import sys

exe = sys.argv[1]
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
    (["--threads", "0"], "invalid --threads '0'"),
    (["--vtk-every", "-1"], "invalid --vtk-every '-1'"),
    (["--sample-every", "0.1"], "invalid --sample-every '0.1'"),
    (["--checkpoint-every", "-1"], "invalid --checkpoint-every '-1'"),
    (["--case", "0"], "invalid --case '0': must be an integer in 1..12"),
    (["--case", "13"], "invalid --case '13'"),
    (["--case", "2.5"], "invalid --case '2.5'"),
    (["--integrator", "euler"], "invalid --integrator 'euler': must be one of predictor-corrector | verlet | symplectic"),
    (["--filter", "shepard"], "invalid --filter 'shepard': must be one of none | mls | delta-sph"),
    (["--viscosity", "sph"], "invalid --viscosity 'sph'"),
    (["--kernel", "gauss"], "invalid --kernel 'gauss'"),
    (["--bogus"], "invalid option '--bogus': unknown option"),
    (["--measured", "/nonexistent/measured.csv"], "invalid --measured '/nonexistent/measured.csv': cannot read"),
    (["--resume", "/nonexistent/checkpoint.sphc"], "cannot open checkpoint /nonexistent/checkpoint.sphc"),
    (["study", "--dx-list", "0.04,1"], "invalid --dx-list '1'"),
    (["study", "--cases", "1,13"], "invalid --cases '13'"),
    (["study", "--resume", "x.sphc"], "invalid --resume 'x.sphc': resumes single runs only"),
    (["stability", "--courant", "5"], "invalid --courant '5'"),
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
sys.exit(1 if failures else 0)
