#!/usr/bin/env bash
# Runs PySPH's 3D dam break (pysph/examples/dam_break_3d.py, Debian package python3-pysph)
# and this library's sph-dambreak at the same dx, thread count and number of steps, with file
# output off, and prints both rates and their ratio. Run it on a quiet machine.
#
#   bench/compare_pysph.sh                         # dx 0.02 (~150k particles), 2 threads, 40 steps
#   bench/compare_pysph.sh --dx 0.03 --threads 1 --steps 20
#   bench/compare_pysph.sh --ours-only             # skip PySPH
#
# The two runs are the same physics as far as the codes allow:
#   PySPH  WCSPHScheme: Tait (gamma 7), continuity, momentum with artificial viscosity
#          (alpha 0.25), XSPH (eps 0.5), Hughes-Graham wall correction, WendlandQuintic
#          (= Wendland C2), h = 1.3 dx, EPEC predictor-corrector (2 evaluations per step),
#          one layer of wall particles, --openmp, --disable-output
#   sph    --integrator predictor-corrector (2 evaluations per step) --viscosity artificial
#          --alpha 0.25, XSPH 0.5, Wendland C2, h = 1.3 dx, dynamic boundaries (2 layers); no
#          VTK output; it writes its three small CSV/JSON files (gauges sampled every 0.01 s
#          of physical time, about once in the run) into a temporary folder
# The two scenes have the same tank, water column and box but different walls, so the
# particle counts differ: the rate compared is particle-steps per second (all particles x
# steps / wall seconds of the stepping loop, set-up and PySPH's code generation excluded).
#
# Environment: SPH_BUILD_DIR (default build), PYSPH_PYTHON (default /usr/bin/python3, Debian's
# interpreter, which is the one python3-pysph installs into).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

DX=0.02
THREADS=2
STEPS=40
OURS_ONLY=0
BUILD_DIR="${SPH_BUILD_DIR:-build}"
PY="${PYSPH_PYTHON:-/usr/bin/python3}"

usage() { sed -n '2,25p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --dx) DX="$2"; shift ;;
    --threads) THREADS="$2"; shift ;;
    --steps) STEPS="$2"; shift ;;
    --ours-only) OURS_ONLY=1 ;;
    --help | -h) usage; exit 0 ;;
    *) echo "compare_pysph.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

WORK="$(mktemp -d)"
trap 'rm -rf "${WORK}"' EXIT
export OMP_NUM_THREADS="${THREADS}"

load1="$(cut -d' ' -f1 /proc/loadavg)"
if awk -v l="${load1}" 'BEGIN { exit !(l > 0.5) }'; then
  echo "compare_pysph.sh: warning: load average ${load1}: the machine is not quiet" >&2
fi

# ---- our side ----
cmake -S . -B "${BUILD_DIR}" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "${BUILD_DIR}" -j "$(nproc 2>/dev/null || echo 2)" --target sph-dambreak > /dev/null
ours="${BUILD_DIR}/examples/dambreak/sph-dambreak"
echo "== sph-dambreak: dx ${DX}, ${THREADS} thread(s), ${STEPS} steps"
"${ours}" --integrator predictor-corrector --viscosity artificial --alpha 0.25 --dx "${DX}" \
  --threads "${THREADS}" --max-steps "${STEPS}" --t-end 20 --sample-every 0.01 --no-progress \
  --out "${WORK}/ours" > "${WORK}/ours.log" 2>&1 || {
  echo "sph-dambreak failed:" >&2
  cat "${WORK}/ours.log" >&2
  exit 1
}
read -r OURS_N OURS_STEPS OURS_WALL OURS_RATE OURS_FLUID < <(
  "${PY}" -c 'import json,sys; r=json.load(open(sys.argv[1]))
print(r["particles"]["total"], r["steps"], r["wall_seconds"], r["particle_steps_per_second"], r["particles"]["fluid"])' \
    "${WORK}/ours/run.json")
echo "   ${OURS_N} particles (${OURS_FLUID} fluid), ${OURS_STEPS} steps in ${OURS_WALL} s: $(printf '%.4g' "${OURS_RATE}") particle-steps/s"

# ---- PySPH ----
have_pysph() { "${PY}" -c 'import pysph' > /dev/null 2>&1; }
if [[ ${OURS_ONLY} -eq 1 ]]; then
  exit 0
fi
if ! have_pysph; then
  candidate="$(apt-cache policy python3-pysph 2>/dev/null | awk '/Candidate:/ { print $2 }')"
  if [[ -n "${candidate}" && "${candidate}" != "(none)" && "$(id -u)" -eq 0 ]]; then
    echo "== installing python3-pysph ${candidate} (apt-get)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends python3-pysph > "${WORK}/apt.log" 2>&1 || true
  fi
fi
if ! have_pysph; then
  echo
  echo "PySPH is NOT available (python3-pysph: apt-cache candidate '${candidate:-none}'; ${PY} cannot import pysph)."
  echo "Only our side was run; install python3-pysph (Debian 12: apt-get install python3-pysph) to compare."
  exit 0
fi
example="$("${PY}" -c 'import os, pysph.examples as e; print(os.path.join(os.path.dirname(e.__file__), "dam_break_3d.py"))')"
pysph_version="$("${PY}" -c 'import pysph; print(pysph.__version__)')"
echo "== PySPH ${pysph_version} dam_break_3d: dx ${DX}, ${THREADS} thread(s), ${STEPS} steps (code generation on first use takes a minute)"
"${PY}" "${example}" --dx "${DX}" --max-steps "${STEPS}" --tf 20 --openmp --disable-output \
  -d "${WORK}/pysph" > "${WORK}/pysph.log" 2>&1 || {
  echo "PySPH failed:" >&2
  tail -30 "${WORK}/pysph.log" >&2
  exit 1
}
read -r PY_N PY_FLUID PY_STEPS PY_WALL PY_EVALS PY_EVAL_S < <(
  "${PY}" - "${WORK}/pysph" <<'PYEOF'
import csv, json, os, re, sys
d = sys.argv[1]
log = open(os.path.join(d, "dam_break_3d.log")).read()
info = json.load(open(os.path.join(d, "dam_break_3d.info")))
n = int(re.search(r"Total: (\d+)", log).group(1))
fluid = int(re.search(r"fluid: (\d+)", log).group(1))
# Steps: calls of Integrator.initialize (once per EPEC step) in PySPH's profile.
steps, evals, eval_s = 0, 0, 0.0
for row in csv.DictReader(open(os.path.join(d, "profile_info.csv"))):
    if row["function"] == "Integrator.initialize":
        steps = int(row["calls"])
    if row["function"].startswith("acceleration_eval"):
        evals += int(row["calls"])
        eval_s += float(row["time"])
print(n, fluid, steps, info["cpu_time"], evals, eval_s)
PYEOF
)
PY_RATE="$(awk -v n="${PY_N}" -v s="${PY_STEPS}" -v w="${PY_WALL}" 'BEGIN { printf "%.6g", n * s / w }')"
echo "   ${PY_N} particles (${PY_FLUID} fluid), ${PY_STEPS} steps in $(printf '%.4g' "${PY_WALL}") s (\"Run took\"): $(printf '%.4g' "${PY_RATE}") particle-steps/s"
echo "   acceleration evaluations: ${PY_EVALS} in $(printf '%.4g' "${PY_EVAL_S}") s (profile_info.csv)"

echo
printf '%-28s %10s %10s %8s %10s %16s\n' "code" "particles" "fluid" "steps" "wall s" "particle-steps/s"
printf '%-28s %10s %10s %8s %10.4g %16.4g\n' "sph (this library)" "${OURS_N}" "${OURS_FLUID}" "${OURS_STEPS}" "${OURS_WALL}" "${OURS_RATE}"
printf '%-28s %10s %10s %8s %10.4g %16.4g\n' "PySPH ${pysph_version}" "${PY_N}" "${PY_FLUID}" "${PY_STEPS}" "${PY_WALL}" "${PY_RATE}"
echo "ratio sph / PySPH (particle-steps/s): $(awk -v a="${OURS_RATE}" -v b="${PY_RATE}" 'BEGIN { printf "%.3g", a / b }')"
echo "(dx ${DX}, ${THREADS} thread(s), both 2 rate evaluations per step; load average now $(cut -d' ' -f1 /proc/loadavg))"
