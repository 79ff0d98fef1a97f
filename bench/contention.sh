#!/usr/bin/env bash
# Speed of sph-dambreak on 1 and 2 threads, on an idle machine and beside one busy process (a
# shell loop that never sleeps), for one or two builds side by side in one run:
#   bench/contention.sh [BINARY ...]     # default build/examples/dambreak/sph-dambreak
# e.g. bench/contention.sh /tmp/old/sph-dambreak build/examples/dambreak/sph-dambreak
# Prints particle-steps per second (run.json) of MARIN case 9, dx 0.04, --half, 600 steps
# (CONTENTION_STEPS=N for N: on a fast processor 600 steps take a few seconds, too few to
# compare runs beside the busy process).
# Run it on an otherwise quiet machine: it adds the one competing process itself.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BINARIES=("$@")
[[ ${#BINARIES[@]} -gt 0 ]] || BINARIES=(build/examples/dambreak/sph-dambreak)
ARGS=(--case 9 --dx 0.04 --half --max-steps "${CONTENTION_STEPS:-600}" --no-progress)
source bench/busy_process.sh

rate() {  # binary threads -> particle-steps per second [steps the governor ran on one thread]
  "$1" "${ARGS[@]}" --threads "$2" --out "${TMP}/run" >/dev/null 2>&1
  python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))
one = r.get("single_thread_steps")
print("%.3g" % r["particle_steps_per_second"] + ("" if one is None or sys.argv[2] == "1" else " [%d]" % one))' \
    "${TMP}/run/run.json" "$2"
}

printf '%-48s %-6s %14s %22s\n' binary load "1 thread" "2 threads [on one]"
for load in idle busy; do
  [[ "${load}" == busy ]] && start_busy_process
  for bin in "${BINARIES[@]}"; do
    printf '%-48s %-6s %14s %22s\n' "${bin}" "${load}" "$(rate "${bin}" 1)" "$(rate "${bin}" 2)"
  done
done
echo "(particle-steps per second; [on one]: of the 2-thread run's steps, those the thread governor"
echo " ran on one thread, where the binary reports it; busy: one competing CPU-bound process)"
