#!/usr/bin/env bash
# Soak of the full strategy in virtual time (exp2_0p2hz through run_sim): no overrun, no NaN in
# the telemetry, zero RT allocations, no resident-memory growth after warm-up.
# Usage: ci/soak.sh [hours=24]   (CI runs the one-hour version: ctest --preset dev -L soak)
# Builds build/soak (RelWithDebInfo) with -j2; at ~3x real time... see docs/safety.md for speed.
set -euo pipefail
cd "$(dirname "$0")/.."
hours="${1:-24}"
secs=$(python3 -c "print(int(float('$hours') * 3600))" 2>/dev/null || echo $(( ${hours%.*} * 3600 )))
build=build/soak
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEXO_WERROR=ON >/dev/null
cmake --build "$build" --target exo_soak_tests -j "${JOBS:-2}"
echo "soak: ${secs} s of simulated time ($(( secs * 1000 )) ticks)"
# Telemetry every 100 ticks keeps the scanned CSV at ~100 bytes per 0.1 s simulated.
EXO_SOAK_S="$secs" EXO_SOAK_LOG_EVERY="${EXO_SOAK_LOG_EVERY:-100}" \
  "$build/tests/integration/exo_soak_tests" --gtest_filter='Soak.*'
