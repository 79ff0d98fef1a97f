#!/usr/bin/env bash
# Runs two builds of one benchmark binary side by side, in one script on one machine, and prints
# the median of each benchmark for both and their ratio: the before/after check of a change.
#   scripts/bench_compare.sh BEFORE_BINARY AFTER_BINARY [ROUNDS] [-- BENCHMARK_ARGS...]
# e.g. (a copy of the old binary kept before the change):
#   scripts/bench_compare.sh /tmp/old/bench_solver build/bench/bench_solver 5 -- \
#     --benchmark_filter='N:150000'
# The two binaries alternate, ROUNDS times each (default 5), so that a change in the machine's
# load hits both; each round is one Google Benchmark run. The spread column is the largest
# relative distance of a round from the median, of either binary: the run-to-run noise.
set -euo pipefail
BEFORE="${1:?usage: bench_compare.sh BEFORE AFTER [ROUNDS] [-- ARGS...]}"
AFTER="${2:?usage: bench_compare.sh BEFORE AFTER [ROUNDS] [-- ARGS...]}"
shift 2
ROUNDS=5
if [[ $# -gt 0 && "$1" != "--" ]]; then
  ROUNDS="$1"
  shift
fi
[[ $# -gt 0 && "$1" == "--" ]] && shift
TMP="$(mktemp -d)"
trap 'rm -rf "${TMP}"' EXIT
for ((r = 0; r < ROUNDS; ++r)); do
  "${BEFORE}" --benchmark_format=json "$@" >"${TMP}/before_${r}.json"
  "${AFTER}" --benchmark_format=json "$@" >"${TMP}/after_${r}.json"
done
python3 - "${TMP}" "${ROUNDS}" <<'EOF'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
def load(which):
    runs = {}
    for r in range(rounds):
        for b in json.load(open(f"{tmp}/{which}_{r}.json"))["benchmarks"]:
            if b.get("run_type") == "aggregate":
                continue
            rate = next((b[k] for k in ("particle_steps_per_s", "fluid_evals_per_s", "pairs_per_s", "items_per_second")
                         if k in b), None)
            value = rate if rate is not None else 1.0 / b["real_time"]
            runs.setdefault(b["name"], []).append(value)
    return runs
before, after = load("before"), load("after")
print(f"{'benchmark':64s} {'before':>12s} {'after':>12s} {'after/before':>12s} {'spread':>7s}")
for name in before:
    if name not in after:
        continue
    b, a = statistics.median(before[name]), statistics.median(after[name])
    spread = max(max(abs(x / b - 1) for x in before[name]), max(abs(x / a - 1) for x in after[name]))
    print(f"{name:64s} {b:12.4g} {a:12.4g} {a / b:12.3f} {100 * spread:6.1f}%")
print("(rates: the benchmark counter particle_steps_per_s, fluid_evals_per_s or items_per_second,"
      " else 1/time; medians of", rounds, "rounds each)")
EOF
