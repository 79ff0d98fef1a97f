#!/usr/bin/env bash
# Configures build/ if it is not configured yet, builds it and runs the test suite.
# Extra arguments are passed to the configure step (and force it), e.g.
#   scripts/test.sh -DSPH_WARNINGS_AS_ERRORS=ON
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

BUILD_DIR=build
JOBS="${SPH_JOBS:-$(nproc 2>/dev/null || echo 2)}"

if [[ ! -f "${BUILD_DIR}/CMakeCache.txt" || $# -gt 0 ]]; then
  cmake -S . -B "${BUILD_DIR}" "$@"
fi
cmake --build "${BUILD_DIR}" -j "${JOBS}"
ctest --test-dir "${BUILD_DIR}" --output-on-failure
