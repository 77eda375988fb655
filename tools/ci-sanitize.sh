#!/usr/bin/env bash
# CI's sanitizer stages (.ci/run calls this after the README's test command and the Slurm test).
# One tree, build-sanitize/: clang, -DMCNR_FUZZ=ON, so every library is built once with
# AddressSanitizer (leaks included), UndefinedBehaviorSanitizer with float-cast-overflow and
# libFuzzer's coverage instrumentation, and both stages link against it:
#   asan  mcnr, mcnr_tests and mcnr_same_pixels; the test suite but the tests named in
#         tests/sanitizer/skip.txt.
#   fuzz  libFuzzer on the scene parser, the OBJ reader and the EXR frame reader from the seed
#         corpora in tests/fuzz/corpus/<scene|obj|exr>/: a fixed number of inputs from a fixed
#         seed each (about 60 s apiece on the 2-core CI machine), so that every run tries the
#         same inputs (docs/robustness.md).
# Any sanitizer report, crash, leak or failed test exits non-zero.
# Usage: tools/ci-sanitize.sh [asan|fuzz]... (default: both)
# Longer fuzzing by hand: FUZZ_RUNS (inputs per target; -1: no limit), FUZZ_SECONDS (the time
# cap per target, default 180), FUZZ_SEED (default 17) and FUZZ_ARGS (more libFuzzer flags, which
# win over these), e.g. FUZZ_RUNS=-1 FUZZ_SECONDS=3600 FUZZ_ARGS=-use_cmp=1 tools/ci-sanitize.sh fuzz
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
((${#stages[@]})) || stages=(asan fuzz)
for stage in "${stages[@]}"; do
    [[ $stage == asan || $stage == fuzz ]] || { echo "usage: $0 [asan|fuzz]..." >&2; exit 2; }
done
jobs=$(nproc)
tree=build-sanitize
# Inputs per fuzz target, each about 60 s on the 2-core CI machine (2026-12-15). They bound the
# stage, not the clock: -max_total_time (FUZZ_SECONDS) is only a safety cap, at 3x.
declare -A fuzz_runs=([fuzz_scene]=400000 [fuzz_obj]=700000 [fuzz_exr]=30000)
seconds=${FUZZ_SECONDS:-180}
seed=${FUZZ_SEED:-17}  # any fixed value; 0 would have libFuzzer pick one
read -ra fuzz_args <<<"${FUZZ_ARGS-}"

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
        # Without address-space randomisation where the system allows it: with it, some inputs
        # covered an edge more or less from one process to the next (branches that depend on
        # where things are), and the search went elsewhere from there.
        fixed_layout=(setarch -R)
        "${fixed_layout[@]}" true 2>/dev/null || {
            fixed_layout=()
            echo "ci-sanitize: warning: setarch -R is not permitted here; runs may differ" >&2
        }
        for target in fuzz_scene fuzz_obj fuzz_exr; do
            corpus=tests/fuzz/corpus/${target#fuzz_}
            # libFuzzer runs the seeds smallest first, and seeds of one size in the order the
            # folder lists them, which differs between clones: sizes must differ.
            same=$(find "$corpus" -type f -printf '%s\n' | sort | uniq -d | paste -sd' ')
            [[ -z $same ]] || { echo "ci-sanitize: $corpus: two seeds of $same bytes (sizes must differ)" >&2; exit 1; }
            # New inputs go to a scratch folder: the seed corpus in the repository stays as is.
            # The log stays outside it (libFuzzer would read it as an input).
            scratch=$(mktemp -d)
            log=$tree/$target.log
            runs=${FUZZ_RUNS:-${fuzz_runs[$target]}}
            echo "ci-sanitize: $target, $runs inputs from seed $seed (at most $seconds s)" >&2
            # Reproducible: one process (no -jobs), a fixed seed and number of runs, a fixed
            # address-space layout (above), and
            # - no mutations from compared values (-use_cmp=0, -use_value_profile=0): some
            #   compares in the instrumented code are of addresses, which differ between runs;
            # - no leak check per input (-detect_leaks=0): it reruns an input that allocated more
            #   than it freed and counts the rerun, and that varied (fuzz_obj, 1 run in 4: one
            #   more while reading the seeds, which shifted every later input). Leaks still fail
            #   the stage: LeakSanitizer checks the process at exit (ASAN_OPTIONS above); to
            #   find the input, rerun the target with FUZZ_ARGS=-detect_leaks=1;
            # - no corpus reload (-reload=0), which is driven by the clock.
            "${fixed_layout[@]}" "$tree/$target" -seed="$seed" -runs="$runs" -max_total_time="$seconds" \
                -use_value_profile=0 -use_cmp=0 -detect_leaks=0 -reload=0 \
                -rss_limit_mb=2048 -timeout=10 \
                -print_final_stats=1 -artifact_prefix="$tree/artifacts/" "${fuzz_args[@]}" \
                "$scratch" "$corpus" 2>"$log" \
                || { tail -40 "$log" >&2; echo "ci-sanitize: $target FAILED (log: $log)" >&2; exit 1; }
            grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$log" >&2 || true
            executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
            if ((runs >= 0 && ${executed:-0} < runs)); then
                echo "ci-sanitize: warning: $target stopped after ${executed:-0} of $runs inputs" \
                    "(at the $seconds s cap, unless FUZZ_ARGS set -runs): not the reproducible run" >&2
            fi
            rm -rf "$scratch"
        done
        echo "ci-sanitize: fuzz build and runs in $((SECONDS - start)) s" >&2
        ;;
    esac
done
