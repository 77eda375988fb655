#!/usr/bin/env bash
# Chunks and resume give one run's pixels: `run --frames 0-4` and `5-9` gathered equal one
# `run --frames 0-9` (noisy, denoised and final frames, metrics.csv but its seconds column), and
# so does a run killed with SIGKILL mid-sequence and resumed.
set -u
mcnr=$1
src=$2
same_pixels=$3
source "$(dirname "$0")/shell_helpers.sh"
start_test
small_scene "$src" 10
run() { "$mcnr" run "$scene" --window 5 --spp 2 "$@" --quiet; }

same_frames() {  # same_frames DIR_A DIR_B WHAT FIRST LAST: noisy/denoised/final EXRs identical
    "$same_pixels" "$1" "$2" "$4" "$5" >/dev/null 2>"$tmp/differ" || { echo "FAIL $3:"; cat "$tmp/differ"; fail=1; }
}
same_metrics() {  # same_metrics CSV_A CSV_B WHAT: all columns but seconds (the 8th)
    if ! cmp -s <(cut -d, -f1-7,9- "$1") <(cut -d, -f1-7,9- "$2"); then
        echo "FAIL $3: metrics.csv differs"; diff "$1" "$2"; fail=1
    fi
    [[ $(grep -c ',all,' "$1") -eq 2 ]] || { echo "FAIL $3: expected 2 reference rows"; cat "$1"; fail=1; }
}

run --frames 0-9 --reference-frames 2,7 -o "$tmp/whole" || { echo "FAIL whole run"; fail=1; }
# The references (the slow part) are reused by key in the other folders.
for d in chunk0 chunk1 killed; do mkdir -p "$tmp/$d/reference"; cp "$tmp/whole/reference/"* "$tmp/$d/reference/"; done
# Chunks: each renders its halo, writes only its frames, and renders the references it holds.
run --frames 0-4 --reference-frames 2 -o "$tmp/chunk0" || { echo "FAIL chunk 0-4"; fail=1; }
run --frames 5-9 --reference-frames 7 -o "$tmp/chunk1" || { echo "FAIL chunk 5-9"; fail=1; }
[[ -e $tmp/chunk0/noisy/frame_0005.exr || -e $tmp/chunk1/final/frame_0004.exr ]] \
    && { echo "FAIL chunks: a halo frame was written"; fail=1; }
same_frames "$tmp/whole" "$tmp/chunk0" "chunk 0-4" 0 4
same_frames "$tmp/whole" "$tmp/chunk1" "chunk 5-9" 5 9
"$mcnr" gather -o "$tmp/gathered" "$tmp/chunk0" "$tmp/chunk1" --quiet || { echo "FAIL gather"; fail=1; }
same_frames "$tmp/whole" "$tmp/gathered" gather 0 9
same_metrics "$tmp/whole/metrics.csv" "$tmp/gathered/metrics.csv" gather
for f in side_by_side_0002.png side_by_side_0007.png; do
    cmp -s "$tmp/whole/$f" "$tmp/gathered/$f" || { echo "FAIL gather: $f differs"; fail=1; }
done
grep -q "supersampled .* of pixels" "$tmp/gathered/report.html" || { echo "FAIL gather: report.html"; fail=1; }
[[ $(grep -o 'supersampled [^<]*render' "$tmp/whole/report.html") == $(grep -o 'supersampled [^<]*render' "$tmp/gathered/report.html") ]] \
    || { echo "FAIL gather: the rays line differs"; fail=1; }
# Gather refuses overlapping chunks and gaps.
"$mcnr" gather -o "$tmp/bad" "$tmp/chunk0" "$tmp/whole" --quiet 2>"$tmp/err"
[[ $? -eq 2 ]] && grep -q "frame 0: in both" "$tmp/err" || { echo "FAIL gather overlap:"; cat "$tmp/err"; fail=1; }
mkdir -p "$tmp/gap"
cp -r "$tmp/chunk1" "$tmp/gap/chunk1"
rm "$tmp/gap/chunk1/final/frame_0005.exr"
"$mcnr" gather -o "$tmp/bad" "$tmp/chunk0" "$tmp/gap/chunk1" --quiet 2>"$tmp/err"
[[ $? -eq 2 ]] && grep -q "frame 5: in none of the chunks" "$tmp/err" || { echo "FAIL gather gap:"; cat "$tmp/err"; fail=1; }

# Resume: kill a run once it has finished frame 3, resume it, and compare with the whole run.
"$mcnr" run "$scene" --window 5 --spp 2 --frames 0-9 --reference-frames 2,7 --threads 1 \
    -o "$tmp/killed" --quiet &
victim=$!
pids+=("$victim")
for _ in $(seq 1200); do
    [[ -e $tmp/killed/final/frame_0003.png ]] && break
    kill -0 "$victim" 2>/dev/null || break
    sleep 0.05
done
if kill -9 "$victim" 2>/dev/null; then
    wait "$victim" 2>/dev/null
    [[ -e $tmp/killed/final/frame_0009.png ]] && { echo "FAIL resume: the run finished before it was killed"; fail=1; }
else
    echo "FAIL resume: the run ended before it could be killed"; fail=1
fi
"$mcnr" run "$scene" --window 5 --spp 2 --frames 0-9 --reference-frames 2,7 --resume \
    -o "$tmp/killed" 2>"$tmp/resume.log" || { echo "FAIL resume run"; cat "$tmp/resume.log"; fail=1; }
grep -q "; [0-9] of 10 frames done now" "$tmp/resume.log" || { echo "FAIL resume: nothing kept"; grep stages "$tmp/resume.log"; fail=1; }
same_frames "$tmp/whole" "$tmp/killed" resume 0 9
same_metrics "$tmp/whole/metrics.csv" "$tmp/killed/metrics.csv" resume
# Resuming a complete folder renders nothing and changes nothing.
"$mcnr" run "$scene" --window 5 --spp 2 --frames 0-9 --reference-frames 2,7 --resume \
    -o "$tmp/killed" 2>"$tmp/resume.log" || { echo "FAIL resume again"; fail=1; }
grep -q "; 0 of 10 frames done now" "$tmp/resume.log" || { echo "FAIL resume again: frames redone"; grep stages "$tmp/resume.log"; fail=1; }
same_metrics "$tmp/whole/metrics.csv" "$tmp/killed/metrics.csv" "resume again"
# Other settings are not resumed from: every frame is done again.
"$mcnr" run "$scene" --window 5 --spp 3 --frames 0-9 --no-reference --resume \
    -o "$tmp/killed" 2>"$tmp/resume.log" || { echo "FAIL resume spp"; fail=1; }
grep -q "; 10 of 10 frames done now" "$tmp/resume.log" || { echo "FAIL resume: frames of another spp kept"; grep stages "$tmp/resume.log"; fail=1; }
ls -a "$tmp"/killed/* | grep -q '\.tmp' && { echo "FAIL resume: temporaries left"; fail=1; }
[[ $fail -eq 0 ]] && echo "ok: chunks and a resumed run equal one run"
exit $fail
