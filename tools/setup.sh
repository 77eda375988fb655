#!/usr/bin/env bash
# Installs what mcnr needs from Debian 12 (only what is missing), then configures and builds
# into build/. Idempotent and quiet when everything is already there. The README's "Building"
# table says what each package is for: keep the two lists alike.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake libembree-dev libopenimageio-dev openimageio-tools libglm-dev libtinygltf-dev
          catch2 libtbb-dev libcli11-dev nlohmann-json3-dev libbenchmark-dev)
bash tools/install_missing.sh "${packages[@]}"

if [[ ! -f build/CMakeCache.txt ]]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -j"$(nproc)" -- --no-print-directory --quiet >/dev/null \
    || cmake --build build -j1   # on failure, rebuild serially so the error is readable

