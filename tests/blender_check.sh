#!/usr/bin/env bash
# Blender (Debian's, headless) reads a frame's passes, its float object index and its
# Cryptomatte layer: tools/check_blender.py composites the floor's matte. Skipped (status 77)
# where Blender is not installed.
set -u
mcnr=$1
src=$2
if ! command -v blender >/dev/null; then
    echo "skipped: blender is not installed (apt-get install blender)"
    exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A denoised frame: half colour, as the product is written.
"$mcnr" render "$src/scenes/paper-wood.json" --frames 6-8 --denoise --window 3 -o "$tmp/frames" --quiet \
    || { echo "FAIL render"; exit 1; }
blender -b --factory-startup --python-exit-code 1 --python "$src/tools/check_blender.py" -- \
    "$tmp/frames/denoised/frame_0007.exr" "$tmp/out" 2>&1 | grep -E '^(ok|FAIL|passes)|Error'
exit "${PIPESTATUS[0]}"
