#!/usr/bin/env bash
# Installs exactly the Debian packages quatcheck uses; does nothing when they
# are all present (idempotent). Called by every Makefile target.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ clang-14 libclang-rt-14-dev llvm-14 python3
  # libraries under test and the reference
  libeigen3-dev libglm-dev libboost-dev libmpfr-dev libgmp-dev
  # test, fuzz and benchmark frameworks
  libgtest-dev librapidcheck-dev libbenchmark-dev
  # CLI, JSON, formatting
  libcli11-dev nlohmann-json3-dev libfmt-dev
  # report plots (matplotlib) and the report's browser test (headless Chromium)
  python3-matplotlib chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: need root to apt-get install: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
