#!/usr/bin/env bash
# The distribution of step times of sph-dambreak on 1 thread, on 2 threads with the thread
# governor off (--fixed-threads) and on 2 governed threads, on an idle machine and beside one
# busy process (a shell loop that never sleeps):
#   bench/step_times.sh [BINARY]        # default build/examples/dambreak/sph-dambreak
# MARIN case 9, dx 0.04, --half, 1500 steps (STEP_TIMES_STEPS=N for N); the first step (set-up)
# is left out. Prints, per run, the mean and percentiles of the step's wall time (--step-times),
# the share of 3-step windows (consecutive, non-overlapping) whose mean is below 0.8 of the
# run's mean, and the steps that ran on one thread. docs/performance.md, "Threads on a shared
# machine", explains what the figures say. Run it on an otherwise quiet machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BIN="${1:-build/examples/dambreak/sph-dambreak}"
ARGS=(--case 9 --dx 0.04 --half --max-steps "${STEP_TIMES_STEPS:-1500}" --no-progress --step-times)
source bench/busy_process.sh

summary() {  # step_times.csv label -> one table row
  python3 - "$1" "$2" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))[1:]
ms = [1e3 * float(r["wall_seconds"]) for r in rows]
on_one = sum(1 for r in rows if r["threads"] == "1")
s = sorted(ms)
q = lambda f: s[min(len(s) - 1, int(f * len(s)))]
mean = statistics.fmean(ms)
windows = [statistics.fmean(ms[k:k + 3]) for k in range(0, len(ms) - 2, 3)]
low = sum(1 for w in windows if w < 0.8 * mean) / len(windows)
print(f"| {sys.argv[2]} | {mean:.1f} | {q(0.1):.1f} | {q(0.5):.1f} | {q(0.9):.1f} | {q(0.99):.1f} "
      f"| {s[-1]:.1f} | {100 * low:.0f} % | {on_one} of {len(ms)} |")
PY
}

echo "| load, threads | mean [ms] | p10 | median | p90 | p99 | max | 3-step windows < 0.8 mean | on one thread |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
for load in idle busy; do
  [[ "${load}" == busy ]] && start_busy_process
  for mode in "1" "2 --fixed-threads" "2"; do
    read -r threads extra <<<"${mode}"
    "${BIN}" "${ARGS[@]}" --threads "${threads}" ${extra} --out "${TMP}/run" >/dev/null 2>&1
    label="${load}, ${threads}"
    [[ "${threads}" == 2 ]] && label+=$([[ -n "${extra}" ]] && echo " fixed" || echo " governed")
    summary "${TMP}/run/step_times.csv" "${label}"
  done
done
