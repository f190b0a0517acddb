#!/usr/bin/env bash
# Cross-build the board firmware (core, hal, modules, apps; no SUNDIALS) and run its unit tests
# under qemu-user. Usage: ci/cross.sh aarch64|armhf
set -euo pipefail
cd "$(dirname "$0")/.."
arch="${1:?usage: ci/cross.sh aarch64|armhf}"
ci/install-deps.sh
cmake --preset "$arch" >/dev/null
cmake --build --preset "$arch" -j "$(nproc)"
file build/"$arch"/apps/exo/exo
# Wall-clock timing tests skip themselves under emulation (EXO_UNDER_EMULATION), with the reason.
ctest --preset "$arch" -j "$(nproc)"
