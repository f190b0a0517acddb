#!/usr/bin/env bash
# The README's test command: installs what is missing, builds the dev preset, runs every test.
# Usage: ci/test.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
ci/install-deps.sh --no-cross
cmake --preset dev >/dev/null
cmake --build --preset dev -j "$(nproc)"
ctest --preset dev -j "$(nproc)" "$@"
