#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang++ with AddressSanitizer + UndefinedBehaviorSanitizer)
# in build-fuzz/ and runs each for SECONDS seconds on a corpus seeded from the repository's real
# inputs: scene files, checkpoints written by the solver, command lines of the tests and
# documentation, measured-series CSV files. Any crash, hang (10 s per input), leak or undefined
# behaviour stops that target, leaves the input in build-fuzz/artifacts/ and makes the script
# fail; a summary line per target gives executions, coverage (cov, ft) and time.
#   scripts/fuzz.sh SECONDS [TARGET...]     (default: every target)
# Environment: SPH_FUZZ_BUILD_DIR (build-fuzz), SPH_FUZZ_JOBS (build jobs, 2), CXX (clang++).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"

if [[ $# -lt 1 || ! "$1" =~ ^[0-9]+$ || "$1" -lt 1 ]]; then
  echo "usage: scripts/fuzz.sh SECONDS [TARGET...]  (SECONDS: a whole number >= 1, per target)" >&2
  exit 2
fi
SECS="$1"
shift
ALL=(fuzz_scene fuzz_command_line fuzz_csv fuzz_checkpoint_file fuzz_checkpoint_state)
TARGETS=("$@")
[[ ${#TARGETS[@]} -eq 0 ]] && TARGETS=("${ALL[@]}")
BUILD="${SPH_FUZZ_BUILD_DIR:-build-fuzz}"
JOBS="${SPH_FUZZ_JOBS:-2}"

cmake -S . -B "${BUILD}" -DCMAKE_CXX_COMPILER="${CXX:-clang++}" -DSPH_BUILD_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DSPH_WARNINGS_AS_ERRORS=ON \
  -DSPH_BUILD_TESTS=OFF -DSPH_BUILD_EXAMPLES=OFF -DSPH_BUILD_BENCH=OFF -DSPH_BUILD_DOCS=OFF \
  -DSPH_INSTALL=OFF -DSPH_NATIVE=OFF -DCMAKE_DISABLE_FIND_PACKAGE_OpenMP=ON >/dev/null
cmake --build "${BUILD}" -j "${JOBS}" --target "${TARGETS[@]}" sph_fuzz_make_seeds

# ---- seed corpora: the real inputs in the repository -----------------------------------------
# (only those of the targets run, so that runs of different targets may share build-fuzz/)
SEEDS="${BUILD}/seeds"
wanted() { [[ " ${TARGETS[*]} " == *" $1 "* ]]; }
for t in "${TARGETS[@]}"; do
  rm -rf "${SEEDS:?}/${t}"
  mkdir -p "${SEEDS}/${t}"
done
if wanted fuzz_scene; then
  git ls-files -z '*.toml' | xargs -0 -I{} cp {} "${SEEDS}/fuzz_scene/"
fi
if wanted fuzz_csv; then
  for f in $(git ls-files '*.csv') ../shared/data/*/*.csv ../shared/data/*/*.dat; do
    if [[ -f "${f}" ]]; then cp "${f}" "${SEEDS}/fuzz_csv/$(echo "${f#../}" | tr '/' '_')"; fi
  done
fi
if wanted fuzz_checkpoint_state || wanted fuzz_checkpoint_file; then
  mkdir -p "${SEEDS}/fuzz_checkpoint_state" "${SEEDS}/fuzz_checkpoint_file"
  "${BUILD}/fuzz/sph_fuzz_make_seeds" "${SEEDS}/fuzz_checkpoint_state" \
    "${SEEDS}/fuzz_checkpoint_file"
fi
# Command lines: a first byte (odd: `study`), then the arguments separated by NUL bytes.
n=0
args_seed() {
  local first="$1"
  shift
  n=$((n + 1))
  { printf '%s' "${first}"; printf '%s\0' "$@"; } | head -c -1 >"${SEEDS}/fuzz_command_line/args${n}"
}
if wanted fuzz_command_line; then
  args_seed 0 --dx 0.05 --t-end 0.1 --out out/x --no-progress
  args_seed 0 --case 9 --half --checkpoint-every 0.5 --vtk-every 0.05 --threads 2
  args_seed 0 --resume out/dambreak/checkpoint.sphc --t-end 3 --max-steps 100
  args_seed 0 --scene examples/dambreak/box_tank.toml --measured m.csv --sample-every 0.005
  args_seed 0 --integrator verlet --filter mls --viscosity laminar+sps --kernel cubic
  args_seed 0 --courant 0.3 --alpha 0.05 --density-band 0.6 --min-distance 0.1 --exclude-max 5
  args_seed 0 --particles 1e5 --h-over-dx 1.5 --help --version
  args_seed 0 --dx=0.04 --t-end
  args_seed 1 --dx-list 0.04,0.03 --cases 1,5,9 --with-delta --out out/study
  args_seed 1 --half --t-end 6 --no-progress
fi

# ---- run ----------------------------------------------------------------------------------
mkdir -p "${BUILD}/corpus" "${BUILD}/artifacts" "${BUILD}/logs"
failed=()
summary=()
for t in "${TARGETS[@]}"; do
  corpus="${BUILD}/corpus/${t}"
  mkdir -p "${corpus}"
  extra=()
  case "${t}" in
    fuzz_scene) extra=(-dict="${ROOT}/fuzz/scene.dict") ;;
    fuzz_command_line) extra=(-dict="${ROOT}/fuzz/command_line.dict") ;;
    # (the measured series are up to 350 kB: inputs are cut to 2 kB, some 50 lines)
    fuzz_csv) extra=(-max_len=2048) ;;
  esac
  log="${BUILD}/logs/${t}.log"
  echo "---- ${t}: ${SECS} s (log ${log})"
  start=$(date +%s)
  rc=0
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}" \
    "${BUILD}/fuzz/${t}" -max_total_time="${SECS}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="${BUILD}/artifacts/${t}-" "${extra[@]}" \
    "${corpus}" "${SEEDS}/${t}" >"${log}" 2>&1 || rc=$?
  took=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "${log}" | tail -1)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "${log}" | tail -1 || true)
  line="${t}: ${execs:-?} executions in ${took} s, ${cov:-cov: ?}, corpus $(ls "${corpus}" | wc -l) files"
  if [[ ${rc} -ne 0 ]]; then
    line="${line}: FAILED (exit ${rc}), see ${log} and ${BUILD}/artifacts/"
    failed+=("${t}")
    grep -E 'ERROR|runtime error|SUMMARY' "${log}" | head -5 || true
  fi
  echo "${line}"
  summary+=("${line}")
done
echo
echo "==== fuzzing summary (${SECS} s per target)"
printf '%s\n' "${summary[@]}"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: findings in ${failed[*]}" >&2
  exit 1
fi
