#!/usr/bin/env bash
# CI's sanitizer stages (.ci/run calls this after the README's test command and the Slurm test).
# One tree, build-sanitize/: clang, -DMCNR_FUZZ=ON, so every library is built once with
# AddressSanitizer (leaks included), UndefinedBehaviorSanitizer with float-cast-overflow and
# libFuzzer's coverage instrumentation, and both stages link against it:
#   asan  mcnr, mcnr_tests and mcnr_same_pixels; the test suite but the tests named in
#         tests/sanitizer/skip.txt.
#   fuzz  libFuzzer on the scene parser, the OBJ reader and the EXR frame reader, FUZZ_SECONDS
#         each (default 60) from the seed corpora in tests/fuzz/corpus/<scene|obj|exr>/.
# Any sanitizer report, crash, leak or failed test exits non-zero.
# Usage: tools/ci-sanitize.sh [asan|fuzz]... (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
((${#stages[@]})) || stages=(asan fuzz)
for stage in "${stages[@]}"; do
    [[ $stage == asan || $stage == fuzz ]] || { echo "usage: $0 [asan|fuzz]..." >&2; exit 2; }
done
jobs=$(nproc)
seconds=${FUZZ_SECONDS:-60}
tree=build-sanitize

# clang and libFuzzer's runtime, only when missing (as tools/setup.sh does).
bash tools/install_missing.sh clang libclang-rt-14-dev

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# -O1 and line tables only: the sanitizers' recommended level, and a third of the build time of
# -O2 -g; the reports still name file and line.
cmake -S . -B "$tree" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DMCNR_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" >/dev/null

# Leaks are errors; a sanitizer report fails the process. Third-party libraries' one-time
# allocations that live until exit are listed in tests/sanitizer/lsan.supp.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0

for stage in "${stages[@]}"; do
    start=$SECONDS
    case $stage in
    asan)
        # Only what the tests need: the test executable, mcnr and the pixel comparer that
        # cli_chunks_resume calls (no benchmarks).
        cmake --build "$tree" -j"$jobs" --target mcnr_tests mcnr mcnr_same_pixels -- --no-print-directory --quiet
        echo "ci-sanitize: asan build in $((SECONDS - start)) s" >&2
        # Every test but those named in tests/sanitizer/skip.txt (comment lines start with #).
        skip=$(grep -v '^#' tests/sanitizer/skip.txt | grep . | paste -sd'|')
        ctest --test-dir "$tree" --output-on-failure -j"$jobs" ${skip:+-E "$skip"}
        echo "ci-sanitize: asan build and tests in $((SECONDS - start)) s" >&2
        ;;
    fuzz)
        cmake --build "$tree" -j"$jobs" --target fuzz_scene fuzz_obj fuzz_exr -- --no-print-directory --quiet
        echo "ci-sanitize: fuzz build in $((SECONDS - start)) s" >&2
        mkdir -p "$tree/artifacts"
        for target in fuzz_scene fuzz_obj fuzz_exr; do
            corpus=tests/fuzz/corpus/${target#fuzz_}
            # New inputs go to a scratch folder: the seed corpus in the repository stays as is.
            # The log stays outside it (libFuzzer would read it as an input).
            scratch=$(mktemp -d)
            log=$tree/$target.log
            echo "ci-sanitize: $target for $seconds s" >&2
            "$tree/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
                -print_final_stats=1 -artifact_prefix="$tree/artifacts/" "$scratch" "$corpus" 2>"$log" \
                || { tail -40 "$log" >&2; echo "ci-sanitize: $target FAILED (log: $log)" >&2; exit 1; }
            grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$log" >&2 || true
            rm -rf "$scratch"
        done
        echo "ci-sanitize: fuzz build and runs in $((SECONDS - start)) s" >&2
        ;;
    esac
done
