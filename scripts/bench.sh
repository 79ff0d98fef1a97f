#!/usr/bin/env bash
# Builds and runs every benchmark (bench_kernels, bench_neighbour, bench_solver), writes the
# Google Benchmark JSON of each into out/bench/, then prints a summary table. Run it on a quiet
# machine: the numbers are only as good as the machine is idle (see docs/performance.md).
#
#   scripts/bench.sh                    # Release build in build/, full run (~3 minutes on 2 cores)
#   scripts/bench.sh --quick            # every benchmark once, a few seconds each (functional check)
#   scripts/bench.sh --only solver      # one binary: kernels | neighbour | solver (repeatable)
#   scripts/bench.sh --large            # bench_solver also at N = 1e6 (adds about a minute)
#   scripts/bench.sh --summary          # no build or run: print the table of the JSON in out/bench/
#   scripts/bench.sh -- ARGS...         # ARGS go to every benchmark binary, e.g.
#                                       #   -- --benchmark_filter=N:150000 --benchmark_repetitions=3
#                                       # (with repetitions the table shows the medians)
#
# Environment: SPH_BUILD_DIR (default build), SPH_BENCH_OUT (default out/bench), SPH_JOBS.
# Outputs in out/bench/: bench_<name>.json (Google Benchmark JSON), summary.md (the table),
# solver_rates.dat (rate against N, for plotting), environment.txt (machine, load, commit), and
# performance_rate_vs_n.png when gnuplot is installed.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

BUILD_DIR="${SPH_BUILD_DIR:-build}"
OUT_DIR="${SPH_BENCH_OUT:-out/bench}"
JOBS="${SPH_JOBS:-$(nproc 2>/dev/null || echo 2)}"
ALL=(kernels neighbour solver)
ONLY=()
QUICK=0
RUN=1
EXTRA=()

usage() { sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) QUICK=1 ;;
    --only)
      [[ $# -ge 2 ]] || { echo "bench.sh: --only needs a name (kernels | neighbour | solver)" >&2; exit 2; }
      case "$2" in kernels | neighbour | solver) ONLY+=("$2") ;;
        *) echo "bench.sh: unknown benchmark '$2' (kernels | neighbour | solver)" >&2; exit 2 ;;
      esac
      shift ;;
    --large) export SPH_BENCH_LARGE=1 ;;
    --summary) RUN=0 ;;
    --help | -h) usage; exit 0 ;;
    --) shift; EXTRA+=("$@"); break ;;
    *) echo "bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ ${#ONLY[@]} -gt 0 ]] || ONLY=("${ALL[@]}")

PYTHON="$(command -v python3 || true)"
[[ -n "${PYTHON}" ]] || { echo "bench.sh: python3 is needed for the summary" >&2; exit 2; }
mkdir -p "${OUT_DIR}"

if [[ ${RUN} -eq 1 ]]; then
  # ---- build (Release; the benchmarks are Google Benchmark executables in bench/) ----
  cmake -S . -B "${BUILD_DIR}" -DCMAKE_BUILD_TYPE=Release -DSPH_BUILD_BENCH=ON > /dev/null
  targets=()
  for b in "${ONLY[@]}"; do targets+=("bench_${b}"); done
  cmake --build "${BUILD_DIR}" -j "${JOBS}" --target "${targets[@]}"

  # ---- environment: what the numbers were measured on ----
  {
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- include bench 2>/dev/null || echo ' (+ uncommitted changes)')"
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
    echo "cores: $(nproc)"
    echo "clock (MHz, /proc/cpuinfo): $(grep -m1 'cpu MHz' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
    echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "compiler: $(c++ --version | head -1)"
    echo "OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset} OMP_PROC_BIND=${OMP_PROC_BIND:-unset} SPH_BENCH_LARGE=${SPH_BENCH_LARGE:-0}"
  } > "${OUT_DIR}/environment.txt"
  load1="$(cut -d' ' -f1 /proc/loadavg)"
  if awk -v l="${load1}" 'BEGIN { exit !(l > 0.5) }'; then
    echo "bench.sh: warning: load average ${load1}: the machine is not quiet; timings will be low" >&2
  fi

  # ---- run ----
  args=()
  [[ ${QUICK} -eq 1 ]] && args+=(--benchmark_min_time=0.01)
  for b in "${ONLY[@]}"; do
    exe="${BUILD_DIR}/bench/bench_${b}"
    echo "== bench_${b} -> ${OUT_DIR}/bench_${b}.json"
    "${exe}" "${args[@]}" "${EXTRA[@]}" \
      --benchmark_out="${OUT_DIR}/bench_${b}.json" --benchmark_out_format=json
  done
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "${OUT_DIR}/environment.txt"
fi

# ---- summary: one table over every JSON present ----
"${PYTHON}" - "${OUT_DIR}" <<'PY'
import json, os, sys
out = sys.argv[1]

def si(v):
    for unit, f in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(v) >= f:
            return f"{v / f:.3g} {unit}"
    return f"{v:.3g}"

lines = []
def emit(s=""):
    print(s)
    lines.append(s)

env = os.path.join(out, "environment.txt")
if os.path.exists(env):
    for l in open(env):
        emit("    " + l.rstrip())
    emit()

rates = []
for name in ("kernels", "neighbour", "solver"):
    path = os.path.join(out, f"bench_{name}.json")
    if not os.path.exists(path):
        continue
    data = json.load(open(path))
    # With --benchmark_repetitions, one row per benchmark: the median aggregate.
    allruns = data.get("benchmarks", [])
    medians = {b["run_name"]: b for b in allruns if b.get("aggregate_name") == "median"}
    runs, seen = [], set()
    for b in allruns:
        key = b.get("run_name", b["name"])
        if key in seen or b.get("run_type") == "aggregate" and key not in medians:
            continue
        seen.add(key)
        runs.append(medians.get(key, b))
    reps = max((b.get("repetitions", 1) for b in allruns), default=1)
    note = f", median of {reps} repetitions" if medians else ""
    emit(f"## bench_{name} ({len(runs)} benchmarks{note}, {data['context'].get('date', '')})")
    emit()
    if name == "solver":
        emit("| benchmark | N | threads | ms | fluid evals/s | particle evals/s | pairs/s | particle-steps/s | B/particle |")
        emit("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    else:
        emit("| benchmark | time | counters |")
        emit("|---|---:|---|")
    for b in runs:
        if b.get("error_occurred"):
            emit(f"| {b['name']} | error: {b.get('error_message', '')} |")
            continue
        t = b["real_time"] if "real_time" in b else b["cpu_time"]
        unit = b.get("time_unit", "ns")
        if name == "solver":
            fam = b.get("run_name", b["name"]).split("/N:")[0]
            g = lambda k: b.get(k, 0.0)
            emit(f"| {fam} | {int(g('N'))} | {int(g('threads'))} | {t:.4g} | {si(g('fluid_evals_per_s'))} | "
                 f"{si(g('particle_evals_per_s'))} | {si(g('pairs_per_s'))} | "
                 f"{si(g('particle_steps_per_s')) if 'particle_steps_per_s' in b else '-'} | "
                 f"{g('bytes_per_particle'):.0f} |")
            rates.append((fam, int(g("N")), int(g("threads")), g("fluid_evals_per_s"),
                          g("particle_steps_per_s")))
        else:
            skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads",
                    "iterations", "real_time", "cpu_time", "time_unit", "family_index",
                    "per_family_instance_index", "aggregate_name", "label"}
            counters = ", ".join(f"{k}={si(v)}" for k, v in b.items()
                                 if k not in skip and isinstance(v, (int, float)))
            emit(f"| {b.get('run_name', b['name'])} | {t:.4g} {unit} | {counters} |")
    emit()

with open(os.path.join(out, "summary.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
if rates:
    with open(os.path.join(out, "solver_rates.dat"), "w") as f:
        f.write("# family N threads fluid_evals_per_s particle_steps_per_s\n")
        for r in rates:
            f.write(f"{r[0]} {r[1]} {r[2]} {r[3]:.6g} {r[4]:.6g}\n")
print(f"summary written to {out}/summary.md")
PY

# ---- chart: fluid evaluations per second against N, 1 and 2 threads ----
if [[ -f "${OUT_DIR}/solver_rates.dat" ]] && command -v gnuplot > /dev/null; then
  dat="${OUT_DIR}/solver_rates.dat"
  sel() { awk -v f="$1" -v t="$2" '$1 == f && $3 == t { print $2, $4 / 1e6 }' "${dat}" | sort -n; }
  tmp="$(mktemp -d)"
  trap 'rm -rf "${tmp}"' EXIT
  plots=()
  colours=("#1f77b4" "#ff7f0e" "#2ca02c")
  k=0
  for fam in rates/float/artificial/none rates/float/artificial/xsph rates/float/laminar+sps/xsph; do
    for t in 1 2; do
      f="${tmp}/$(echo "${fam}" | tr '/+' '__')_${t}.dat"
      sel "${fam}" "${t}" > "${f}"
      [[ -s "${f}" ]] || continue
      if [[ ${t} -eq 1 ]]; then
        label="${fam#rates/float/}, 1 thread" style="dt 2 pt 6"
      else
        label="${fam#rates/float/}, ${t} threads" style="dt 1 pt 7"
      fi
      plots+=("'${f}' using 1:2 with linespoints lw 2 lc rgb '${colours[k]}' ${style} title '${label}'")
    done
    k=$((k + 1))
  done
  # The goals of docs/performance.md (artificial viscosity, float, ~150k particles).
  plots+=("1.6 with lines dt 3 lw 1 lc rgb 'black' title 'goal, 1 thread (1.6 M/s)'")
  plots+=("3.0 with lines dt 4 lw 1 lc rgb 'black' title 'goal, 2 threads (3 M/s)'")
  if [[ ${#plots[@]} -gt 0 ]]; then
    joined="$(IFS=,; echo "${plots[*]}")"
    gnuplot <<GP
set terminal pngcairo size 1000,560 font "DejaVu Sans,11"
set output "${OUT_DIR}/performance_rate_vs_n.png"
set title "MARIN 3D dam break: evaluate\\\\_rates(), float, Wendland C2, h = 1.3 dx"
set xlabel "N (fluid + boundary particles)"
set ylabel "fluid particle-force evaluations / s (millions)"
set logscale x
set format x "10^{%L}"
set yrange [0:*]
set grid
set key outside right top
set xrange [5000:2000000]
plot ${joined}
GP
    echo "chart written to ${OUT_DIR}/performance_rate_vs_n.png"
  fi
fi
