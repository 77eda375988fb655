# Sourced by the shell tests.

# start_test: $tmp, a temporary folder removed at exit; $pids, processes killed at exit; fail=0.
start_test() {
    tmp=$(mktemp -d)
    pids=()
    trap 'for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT
    fail=0
}

# small_scene SRC FRAMES: $scene, paper-gray at 40x30 with FRAMES frames (at most 30), written
# in $tmp, its meshes found in SRC/scenes/meshes.
small_scene() {
    scene=$tmp/small.json
    sed -e 's/"width": 320/"width": 40/' -e 's/"height": 243/"height": 30/' \
        -e "s/\"frames\": 30/\"frames\": $2/" -e "s#\"meshes/#\"$1/scenes/meshes/#" \
        "$1/scenes/paper-gray.json" >"$scene"
}
