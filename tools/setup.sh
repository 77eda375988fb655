#!/usr/bin/env bash
# Installs what mcnr needs from Debian 12 (only what is missing), then configures and builds
# into build/. Idempotent and quiet when everything is already there. The README's "Building"
# table says what each package is for: keep the two lists alike.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake libembree-dev libopenimageio-dev openimageio-tools libglm-dev libtinygltf-dev
          catch2 libtbb-dev libcli11-dev nlohmann-json3-dev libbenchmark-dev)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}" >&2
    sudo=""
    [[ $(id -u) -eq 0 ]] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [[ ! -f build/CMakeCache.txt ]]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -j"$(nproc)" -- --no-print-directory --quiet >/dev/null \
    || cmake --build build -j1   # on failure, rebuild serially so the error is readable

