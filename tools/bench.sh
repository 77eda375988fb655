#!/usr/bin/env bash
# Everything the bench measures, in one go:
#   tools/bench.sh [--quick | --no-sweep] DIR [BUILD]   (BUILD: the build folder, default build)
# 1. `mcnr bench` (the spp sweep of brute force against mcnr): DIR/snr_vs_spp.csv, the SVG
#    plots, DIR/equal_time.csv and DIR/bench.md;
# 2. throughput into DIR/throughput.txt: mcnr_bench (renderer rays/s, the Embree ray-cast
#    floor, 1 thread against all), mcnr_bench_denoise (ms per frame at 320x243 and 1920x1080,
#    n = 3, 5, 9, 1 and 2 threads, and per_render: over a render of as many pixels at the
#    paper's sampling; the floors of a push beside them) and the peak memory of `mcnr run`
#    on paper-wood, and (not with --quick) on paper-wood-1080p, 12 frames.
# --no-sweep: the throughput only.
set -euo pipefail
quick=()
sweep=1
if [[ ${1:-} == --quick ]]; then quick=(--quick); shift; fi
if [[ ${1:-} == --no-sweep ]]; then sweep=0; shift; fi
dir=${1:?usage: tools/bench.sh [--quick | --no-sweep] DIR [BUILD]}
build=${2:-build}
mkdir -p "$dir"
out=$dir/throughput.txt

if [[ $sweep -eq 1 ]]; then "$build/mcnr" bench -o "$dir" "${quick[@]}"; fi

{
    echo "# mcnr throughput, $(date -u +%Y-%m-%dT%H:%MZ)"
    echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(uname -r)"
    echo
    echo "## Renderer: rays/s, the Embree ray-cast floor, 1 thread against all cores"
    "$build/mcnr_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>&1
    echo
    echo "## Denoiser: ms per frame of a steady stream"
    "$build/mcnr_bench_denoise" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>&1
    echo
    echo "## Peak memory of \`mcnr run\` on paper-wood (all 30 frames, references, report)"
    /usr/bin/time -v "$build/mcnr" run -o "$dir/run" --quiet 2>"$dir/run_time.txt" >/dev/null
    grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$dir/run_time.txt"
    if [[ ${#quick[@]} -eq 0 ]]; then
        echo
        echo "## Peak memory of \`mcnr run\` at production size (paper-wood-1080p, 12 frames, n = 9, no references)"
        /usr/bin/time -v "$build/mcnr" run "$(dirname "$0")/../scenes/paper-wood-1080p.json" --frames 0-11 --no-reference \
            -o "$dir/run1080p" 2>"$dir/run1080p_time.txt" >/dev/null
        grep -E "^stages|^writing frames|^wall time|Maximum resident set size|Elapsed \(wall clock\)" "$dir/run1080p_time.txt"
        rm -rf "$dir/run1080p"  # 2 GB of frames
    fi
} | tee "$out"
[[ $sweep -eq 1 ]] && echo "wrote $dir/snr_vs_spp.csv, $dir/equal_time.csv, $dir/bench.md, $dir/*.svg"
echo "wrote $out"
