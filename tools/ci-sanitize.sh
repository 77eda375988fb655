#!/usr/bin/env bash
# The second and third CI builds (.ci/run calls this after the README's test command):
#   build-asan/  gcc, -DMCNR_SANITIZE=ON: AddressSanitizer (leaks included) and
#                UndefinedBehaviorSanitizer with float-cast-overflow; the affordable tests.
#   build-fuzz/  clang, -DMCNR_FUZZ=ON: libFuzzer on the scene parser, the OBJ reader and the
#                EXR frame reader, FUZZ_SECONDS each (default 60) from tests/fuzz/corpus/<target>/.
# Any sanitizer report, crash, leak or failed test exits non-zero.
# Usage: tools/ci-sanitize.sh [asan|fuzz]... (default: both)
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
((${#stages[@]})) || stages=(asan fuzz)
jobs=$(nproc)
seconds=${FUZZ_SECONDS:-60}

# clang and libFuzzer's runtime, only when missing (as tools/setup.sh does).
need=()
for p in clang libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})) && [[ " ${stages[*]} " == *" fuzz "* ]]; then
    echo "ci-sanitize: installing ${need[*]}" >&2
    sudo=""
    [[ $(id -u) -eq 0 ]] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Leaks are errors; a sanitizer report fails the process. Third-party libraries' one-time
# allocations that live until exit are listed in tests/sanitizer/lsan.supp.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0

for stage in "${stages[@]}"; do
    case $stage in
    asan)
        start=$SECONDS
        cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMCNR_SANITIZE=ON "${launcher[@]}" >/dev/null
        # Only what its tests need: the test executable and mcnr (no benchmarks).
        cmake --build build-asan -j"$jobs" --target mcnr_tests mcnr -- --no-print-directory --quiet
        # Every test but those named in tests/sanitizer/skip.txt (long ones that only repeat
        # renders the others make).
        ctest --test-dir build-asan --output-on-failure -j"$jobs" -E "$(paste -sd'|' tests/sanitizer/skip.txt)"
        echo "ci-sanitize: asan build and tests in $((SECONDS - start)) s" >&2
        ;;
    fuzz)
        start=$SECONDS
        cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMCNR_FUZZ=ON \
            -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" >/dev/null
        cmake --build build-fuzz -j"$jobs" --target fuzz_scene fuzz_obj fuzz_exr -- --no-print-directory --quiet
        for target in fuzz_scene fuzz_obj fuzz_exr; do
            corpus=tests/fuzz/corpus/${target#fuzz_}
            # New inputs go to a scratch folder: the seed corpus in the repository stays as is.
            scratch=$(mktemp -d)
            echo "ci-sanitize: $target for $seconds s" >&2
            mkdir -p build-fuzz/artifacts
            "build-fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
                -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/ "$scratch" "$corpus" 2>"$scratch/log" \
                || { tail -40 "$scratch/log" >&2; echo "ci-sanitize: $target FAILED" >&2; exit 1; }
            grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$scratch/log" >&2 || true
            rm -rf "$scratch"
        done
        echo "ci-sanitize: fuzz build and runs in $((SECONDS - start)) s" >&2
        ;;
    *)
        echo "usage: $0 [asan|fuzz]..." >&2
        exit 2
        ;;
    esac
done
