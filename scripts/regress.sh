#!/usr/bin/env bash
# Records the outputs of short runs that together exercise every integrator, filter, viscosity,
# kernel, the shifting, both boundary treatments, the symmetry plane and both 2D examples, for
# checking that a restructuring keeps the results bit for bit:
#   scripts/regress.sh OUT [BUILD_DIR]        # writes OUT/<run>/...
#   diff -r --exclude=run.json OUT_BEFORE OUT_AFTER && echo identical
# run.json holds wall-clock figures and is left out of the comparison (run.solver.json is it
# without them); every other file
# (gauges.csv, pressure.csv, particles_*.vtu, surge_front.csv, the 2D programs' printed
# numbers without their timing lines) must be identical. One thread, so that the comparison
# does not depend on the machine's load (results do not depend on the thread count anyway).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT="${1:?usage: scripts/regress.sh OUT [BUILD_DIR]}"
BUILD="${2:-build}"
DAMBREAK="${BUILD}/examples/dambreak/sph-dambreak"
export OMP_NUM_THREADS=1
mkdir -p "${OUT}"

dambreak() {
  local name="$1"
  shift
  "${DAMBREAK}" --no-progress --out "${OUT}/${name}" --vtk-every 0.02 "$@" >"${OUT}/${name}.log" 2>&1 ||
    echo "${name}: exit $?" >>"${OUT}/${name}.log"
  # The log carries timings; keep only what the solver computed.
  grep -v -iE 'second|/s|speed|wall|elapsed' "${OUT}/${name}.log" | sed "s|${OUT}|OUT|g" \
    >"${OUT}/${name}.out" || true
  rm -f "${OUT}/${name}.log"
  # run.json without its wall-clock figures
  python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
for k in ("wall_seconds", "particle_steps_per_second", "threads", "resumed_from", "checkpoint"):
    j.pop(k, None)
json.dump(j, open(sys.argv[2], "w"), indent=1, sort_keys=True)' "${OUT}/${name}/run.json" "${OUT}/${name}/run.solver.json"
}

dambreak default --max-steps 300
dambreak case4-pc-mls-sps --case 4 --dx 0.08 --max-steps 200
dambreak case8-verlet-mls-sps --case 8 --dx 0.08 --max-steps 200
dambreak case12-symplectic-mls-sps --case 12 --dx 0.08 --max-steps 200
dambreak case1-pc-half --case 1 --dx 0.06 --half --max-steps 200
dambreak case7-verlet-mls-half --case 7 --dx 0.06 --half --max-steps 200
dambreak delta-cubic --filter delta-sph --kernel cubic --dx 0.08 --max-steps 200
dambreak case10-sps-half --case 10 --dx 0.06 --half --max-steps 200
dambreak impact --dx 0.08 --t-end 0.7
dambreak case13-shifting --case 13 --dx 0.08 --max-steps 200
dambreak case13-mdbc-half --case 13 --boundary mdbc --dx 0.06 --half --max-steps 200
dambreak exclude --dx 0.08 --density-band 0.05 --exclude-max 100000 --t-end 0.7

"${BUILD}/examples/collapse_2d/sph-collapse-2d" --per-a 20 --t-end 0.3 --out "${OUT}/collapse" \
  2>&1 | grep -v -iE 'second|/s\b|wall|elapsed' | sed "s|${OUT}|OUT|g" >"${OUT}/collapse.out" || true
"${BUILD}/examples/hydrostatic_2d/sph-hydrostatic-2d" --t-end 0.2 --dx 0.02 2>&1 |
  grep -v -iE 'second|/s\b|wall|elapsed' >"${OUT}/hydrostatic.out" || true
echo "recorded in ${OUT}"
