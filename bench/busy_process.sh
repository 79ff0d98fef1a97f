# Sourced by bench/contention.sh and bench/step_times.sh: a scratch folder TMP, and
# start_busy_process, which starts one competing CPU-bound process (a shell loop that never
# sleeps); both are removed when the script exits.
TMP="$(mktemp -d)"
busy_pid=""
cleanup() {
  [[ -n "${busy_pid}" ]] && kill "${busy_pid}" 2>/dev/null || true
  rm -rf "${TMP}"
}
trap cleanup EXIT
start_busy_process() {
  bash -c 'while :; do :; done' &
  busy_pid=$!
}
