#!/usr/bin/env bash
# Installs every Debian package exo needs (host build, sim, tests, cross builds, plots).
# Idempotent: it checks dpkg first and returns in well under a second when all is present.
# Usage: ci/install-deps.sh [--no-cross]
set -euo pipefail
cross=1
[ "${1:-}" = "--no-cross" ] && cross=0

pkgs=(build-essential cmake ninja-build pkg-config git
      libeigen3-dev libsundials-dev libtomlplusplus-dev libcli11-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      rt-tests stress-ng can-utils
      python3-matplotlib python3-numpy python3-scipy python3-sklearn python3-can
      clang libclang-rt-14-dev clang-format valgrind)
if [ "$cross" = 1 ]; then
  pkgs+=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user)
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
