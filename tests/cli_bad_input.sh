#!/usr/bin/env bash
# Bad input to the subcommands: exit status 2, exactly one line on stderr that names the problem,
# and no output folder left behind.
source "$(dirname "$0")/cli_common.sh"

expect_bad_in() {  # expect_bad_in SUBCOMMAND NAME PATTERN ARGS...
    local command=$1 name=$2 pattern=$3
    shift 3
    local out=${OUT:-$tmp/out_$name}
    "$mcnr" "$command" "$@" -o "$out" --quiet 2>"$tmp/err" >/dev/null
    local status=$?
    local lines
    lines=$(wc -l <"$tmp/err")
    if [[ $status -ne 2 ]]; then echo "FAIL $name: exit status $status, expected 2"; fail=1; fi
    if [[ $lines -ne 1 ]]; then echo "FAIL $name: $lines lines on stderr, expected 1"; cat "$tmp/err"; fail=1; fi
    if ! grep -q -- "$pattern" "$tmp/err"; then echo "FAIL $name: stderr lacks '$pattern':"; cat "$tmp/err"; fail=1; fi
    if [[ -z ${OUT:-} && -e $out ]]; then echo "FAIL $name: $out was written"; fail=1; fi
    [[ $fail -eq 0 ]] && echo "ok $name: $(cat "$tmp/err")"
}
expect_bad() { expect_bad_in render "$@"; }
expect_denoise_bad() { expect_bad_in denoise "$@"; }

printf '{"settings": {"width": 4,}' >"$tmp/malformed.json"
printf '{"settings": {"width": 4, "colour": 1}}' >"$tmp/unknown.json"
printf '{"settings": {"width": [4]}}' >"$tmp/type.json"
printf '{"objects": [{"type": "sphere", "radius": -2}]}' >"$tmp/radius.json"
printf '{"settings": {"width": 0}}' >"$tmp/size.json"

expect_bad missing "nothing.json: cannot open" "$tmp/nothing.json"
expect_bad malformed "malformed.json:1:" "$tmp/malformed.json"
expect_bad unknown "/settings/colour: unknown key" "$tmp/unknown.json"
expect_bad type "/settings/width: expected a positive integer" "$tmp/type.json"
expect_bad radius "/objects/0/radius: expected a positive number" "$tmp/radius.json"
expect_bad size "/settings/width: expected a positive integer, found a number 0" "$tmp/size.json"
expect_bad frames "expected frames within 0-29" "$src/scenes/paper-gray.json" --frames 25-40
expect_bad option "--spp" "$src/scenes/paper-gray.json" --spp zero
expect_bad huge_frame "expected frame numbers that fit an int" "$src/scenes/paper-gray.json" --frames 99999999999

# Numbers out of range once converted to the float the renderer uses (they used to pass and
# then abort inside Embree, or make an object vanish and write nulls into sequence.json).
scene_case() {  # scene_case NAME PATTERN JSON
    printf '%s' "$3" >"$tmp/$1.json"
    expect_bad "$1" "$2" "$tmp/$1.json"
}
scene_case camera_1e308 "/camera/position/0: expected a number within +-1e+12, found a number 1e+308" \
    '{"camera": {"position": [1e308, 0, 0]}}'
scene_case fps_1e-300 "/settings/fps: expected a positive number in \[1e-06, 1e+06\], found a number 1e-300" \
    '{"settings": {"fps": 1e-300}}'
scene_case translation_1e308 "/objects/0/transform/translation/1: expected a number within" \
    '{"objects": [{"type": "sphere", "transform": {"translation": [0, 1e308, 0]}}]}'
scene_case scale_1e308 "/objects/0/transform/scale: expected a positive number in \[1e-06, 1e+06\]" \
    '{"objects": [{"type": "box", "transform": {"scale": 1e308}}]}'
scene_case radius_1e308 "/objects/0/radius: expected a positive number in" \
    '{"objects": [{"type": "sphere", "radius": 1e308}]}'
scene_case intensity_1e39 "/lights/0/intensity: expected a number that fits a float" \
    '{"lights": [{"intensity": 1e39}]}'
scene_case colour_1e39 "/materials/red/color/0: expected a number that fits a float" \
    '{"materials": {"red": {"color": [1e39, 0, 0]}}}'
scene_case box_size_zero "/objects/0/size: expected three positive sizes" \
    '{"objects": [{"type": "box", "size": [0, 1, 1]}]}'
scene_case quad_size_negative "/objects/0/size: expected two positive sizes" \
    '{"objects": [{"type": "quad", "size": [1, -1]}]}'
scene_case nan_literal "malformed JSON" '{"settings": {"fps": NaN}}'
scene_case width_not_int "/settings/width: expected a positive integer, found a number 4.5" \
    '{"settings": {"width": 4.5}}'
printf 'v 0 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n' >"$tmp/far.obj"
scene_case obj_1e30 "far.obj:2: expected coordinates within +-1e+12, found 1e+30" \
    '{"objects": [{"type": "mesh", "file": "far.obj"}]}'
printf 'v 0 0 0\nv 1 0 0\nf 1 2 4\n' >"$tmp/badface.obj"
scene_case obj_face_index "badface.obj:3: face index 4 out of range" \
    '{"objects": [{"type": "mesh", "file": "badface.obj"}]}'
# Memory and sequence.json are checked before anything is written.
scene_case memory_100000 "100000x100000: needs about .* GiB (.*), the machine has .* available" \
    '{"settings": {"width": 100000, "height": 100000}}'
expect_bad_in render denoise_memory "memory_100000.json: 100000x100000: needs about" "$tmp/memory_100000.json" --denoise
scene_case sequence_1M "/settings/frames: expected at most 1048576 matrices in sequence.json" \
    '{"settings": {"width": 1, "height": 1, "frames": 1000000}, "lights": [{}]}'
expect_bad_in run run_memory "needs about" "$tmp/memory_100000.json"
expect_bad_in reference reference_memory "needs about" "$tmp/memory_100000.json" --frames 0

# Options: empty and reversed ranges, negative seeds and threads, windows.
expect_bad frames_empty "--frames: expected a list of frames" "$src/scenes/paper-gray.json" --frames ""
expect_bad frames_reversed "--frames: expected frames within 0-29 .* found 5-3" "$src/scenes/paper-gray.json" --frames 5-3
expect_bad seed_negative "--seed: expected an integer >= 0, found -1" "$src/scenes/paper-gray.json" --seed -1
expect_bad threads_negative "--threads: expected a positive integer (0: all cores), found -1" "$src/scenes/paper-gray.json" --threads -1
expect_bad render_window_zero "--window: expected an odd number" "$src/scenes/paper-gray.json" --denoise --window 0
expect_bad_in reference reference_seed "--seed: expected an integer >= 0" "$src/scenes/paper-gray.json" --frames 3 --seed -2
expect_bad_in reference reference_frames_empty "--frames: expected a list" "$src/scenes/paper-gray.json" --frames ""
expect_bad_in run run_frames_empty "--frames: expected a list of frames" "$src/scenes/paper-gray.json" --frames ""
expect_bad_in bench bench_threads "--threads: expected a positive integer" "$src/scenes/paper-gray.json" --threads -3
expect_bad_in run run_passes_value "--spatial-passes: expected FIELD=N items, N a count of passes, found \"spot=x\"" "$src/scenes/paper-gray.json" --spatial-passes spot=x
expect_bad_in run run_passes_field "--spatial-passes: expected field names from albedo,emission,shadow,reflection,spot, found \"glow=1\"" "$src/scenes/paper-gray.json" --spatial-passes glow=1
expect_bad render_passes_range "--spatial-passes: expected spot=0 to 8, found 9" "$src/scenes/paper-gray.json" --denoise --spatial-passes spot=9
expect_bad render_shadow_guard "--shadow-guard: expected a value >= 0, found -1" "$src/scenes/paper-gray.json" --denoise --shadow-guard -1
# An output folder that cannot be made: a path through a file.
touch "$tmp/afile"
OUT=$tmp/afile/x expect_bad unwritable "afile/x: cannot create the output folder" "$src/scenes/paper-gray.json" --frames 0
OUT=$tmp/afile/x expect_bad_in run run_unwritable "afile/x: cannot create the output folder" "$src/scenes/paper-gray.json" --frames 0
[[ $(ls "$tmp" | grep -c '^out_') -eq 0 ]] || { echo "FAIL: output folders left: $(ls "$tmp" | grep '^out_')"; fail=1; }

# Non-finite samples: dropped and counted, the first named so that it can be replayed alone.
printf '%s' '{"settings": {"width": 12, "height": 9, "frames": 1, "spp": 2}, "objects": [
    {"type": "sphere", "radius": 0.5, "transform": {"translation": [0.6, 0, 0.5]}, "material": {"emission": [3e38, 3e38, 3e38]}},
    {"type": "sphere", "radius": 0.5, "transform": {"translation": [-0.6, 0, 0.5]}, "material": {"emission": [3e38, 3e38, 3e38], "mirror": 1}}]}' >"$tmp/hot.json"
"$mcnr" render "$tmp/hot.json" -o "$tmp/hot" --quiet 2>"$tmp/hot.log" || { echo "FAIL hot render"; fail=1; }
replay=$(grep -o -- '--debug-sample [0-9,]*' "$tmp/hot.log")
if [[ -z $replay ]]; then
    echo "FAIL hot: no non-finite samples reported:"; cat "$tmp/hot.log"; fail=1
else
    "$mcnr" render "$tmp/hot.json" $replay | grep -q "^beauty *inf" || { echo "FAIL hot: $replay does not replay an inf"; fail=1; }
fi
"$mcnr" compare "$tmp/hot/frame_0000.exr" "$tmp/hot/frame_0000.exr" | grep -qi "nan" && { echo "FAIL hot: NaN in the frame"; fail=1; }
expect_debug_bad() {
    "$mcnr" render "$tmp/hot.json" --debug-sample "$1" >/dev/null 2>"$tmp/err"
    if [[ $? -ne 2 ]] || ! grep -q "^mcnr: --debug-sample: expected FRAME,X,Y,SAMPLE within 0-0, 12x9, found \"$1\"$" "$tmp/err"; then
        echo "FAIL debug_sample $1:"; cat "$tmp/err"; fail=1
    else
        echo "ok debug_sample $1: $(cat "$tmp/err")"
    fi
}
expect_debug_bad 0,12,0,0
expect_debug_bad 1,0,0,0
expect_debug_bad 0,0,0
expect_debug_bad 0,-1,0,0

# The denoiser's input: a folder without frames or sequence.json, and bad options.
mkdir -p "$tmp/empty"
expect_denoise_bad no_sequence "sequence.json: cannot open" "$tmp/empty"
expect_bad_in reference reference_frames "expected frames within 0-29" "$src/scenes/paper-gray.json" --frames 3,40
expect_bad_in reference reference_spp "expected 2 <= min <= max" "$src/scenes/paper-gray.json" --frames 3 --min-spp 64 --max-spp 8
expect_bad render_window "--window: expected an odd number" "$src/scenes/paper-gray.json" --denoise --window 4

# And a good run writes what it should.
"$mcnr" render "$src/scenes/paper-gray.json" --frames 2-2 --spp 1 -o "$tmp/good" --quiet || { echo "FAIL good run"; fail=1; }
for f in frame_0002.exr frame_0002.png sequence.json; do
    [[ -f $tmp/good/$f ]] || { echo "FAIL good run: no $f"; fail=1; }
done
ls "$tmp/good" | grep -q tmp && { echo "FAIL good run: temporary files left"; fail=1; }

# Denoising that folder: a frame missing in the middle is refused, whole folders work.
cp -r "$tmp/good" "$tmp/gap"
"$mcnr" render "$src/scenes/paper-gray.json" --frames 0-0 -o "$tmp/gap" --quiet || { echo "FAIL render 0"; fail=1; }
expect_denoise_bad gap "expected consecutive frames, found frame 0 then 2" "$tmp/gap"
"$mcnr" render "$src/scenes/paper-gray.json" --frames 0-4 --denoise --window 3 -o "$tmp/seq" --quiet || { echo "FAIL render --denoise"; fail=1; }
"$mcnr" denoise "$tmp/seq" -o "$tmp/seq_dn" --window 3 --quiet || { echo "FAIL denoise"; fail=1; }
for f in frame_0000.exr frame_0004.exr frame_0004.png frame_0004.accepted.png; do
    [[ -f $tmp/seq/denoised/$f && -f $tmp/seq_dn/$f ]] || { echo "FAIL denoise: no $f"; fail=1; }
done
"$mcnr" compare "$tmp/seq_dn/frame_0002.exr" "$tmp/seq/frame_0002.exr" | grep -q "^predictable *beauty" \
    || { echo "FAIL compare"; fail=1; }
# Bad denoiser input: its own output folder, a truncated frame, frames of another render,
# negative threads, a window below 1. None of them writes anything.
before=$(ls "$tmp/seq" | wc -l)
OUT=$tmp/seq expect_denoise_bad in_place "expected an output folder other than the input" "$tmp/seq"
[[ $(ls "$tmp/seq" | wc -l) -eq $before ]] || { echo "FAIL in_place: files were added to the input"; fail=1; }
expect_denoise_bad denoise_threads "--threads: expected a positive integer (0: all cores), found -1" "$tmp/seq" --threads -1
expect_denoise_bad denoise_window "--window: expected an odd number" "$tmp/seq" --window -1
cp -r "$tmp/seq" "$tmp/truncated"
size=$(stat -c %s "$tmp/truncated/frame_0003.exr")
truncate -s $((size * 2 / 3)) "$tmp/truncated/frame_0003.exr"
expect_denoise_bad truncated "frame_0003.exr" "$tmp/truncated"
cp -r "$tmp/seq" "$tmp/mixed"
"$mcnr" render "$src/scenes/paper-gray.json" --frames 3-4 --seed 7 -o "$tmp/mixed" --quiet || { echo "FAIL render seed 7"; fail=1; }
expect_denoise_bad mixed "frame_0000.exr: expected render key .* as in .*sequence.json, found" "$tmp/mixed"
# compare: a mask of another size, and a missing image.
sed -e 's/"width": 320/"width": 16/' -e 's/"height": 243/"height": 12/' "$src/scenes/paper-gray.json" >"$tmp/small.json"
sed -i "s#\"meshes/#\"$src/scenes/meshes/#" "$tmp/small.json"
"$mcnr" render "$tmp/small.json" --frames 0-2 --denoise --window 3 -o "$tmp/small" --quiet || { echo "FAIL small render"; fail=1; }
expect_compare_bad() {  # expect_compare_bad NAME PATTERN ARGS...
    local name=$1 pattern=$2
    shift 2
    "$mcnr" compare "$@" >/dev/null 2>"$tmp/err"
    local status=$?
    if [[ $status -ne 2 || $(wc -l <"$tmp/err") -ne 1 ]] || ! grep -q -- "$pattern" "$tmp/err"; then
        echo "FAIL $name: exit status $status, expected 2 and one line with '$pattern':"; cat "$tmp/err"; fail=1
    else
        echo "ok $name: $(cat "$tmp/err")"
    fi
}
expect_compare_bad mask_size "small/denoised/frame_0001.exr: expected a mask of 320x243 pixels, found 16x12" \
    "$tmp/seq_dn/frame_0002.exr" "$tmp/seq/frame_0002.exr" --mask-from "$tmp/small/denoised/frame_0001.exr"
expect_compare_bad compare_missing "nothing.exr: cannot read" "$tmp/nothing.exr" "$tmp/seq/frame_0002.exr"
expect_compare_bad compare_truncated "frame_0003.exr" "$tmp/truncated/frame_0003.exr" "$tmp/seq/frame_0003.exr"
# The one command on a short sequence: every stage's folder and the metrics.
"$mcnr" run "$src/scenes/paper-gray.json" --frames 0-4 --window 3 -o "$tmp/run" --quiet || { echo "FAIL run"; fail=1; }
for f in noisy/frame_0004.exr denoised/frame_0002.exr final/frame_0002.png reference/frame_0002.exr metrics.csv; do
    [[ -f $tmp/run/$f ]] || { echo "FAIL run: no $f"; fail=1; }
done
[[ $(grep -c ',all,' "$tmp/run/metrics.csv") -eq 3 ]] || { echo "FAIL run: metrics.csv rows"; cat "$tmp/run/metrics.csv"; fail=1; }
# report.html names its images, and every one of them exists; it loads nothing from outside.
[[ -f $tmp/run/report.html ]] || { echo "FAIL run: no report.html"; fail=1; }
images=$(grep -o 'src="[^"]*"' "$tmp/run/report.html" | sed 's/^src="//; s/"$//')
[[ $(echo "$images" | grep -c png) -eq 3 ]] || { echo "FAIL run: report.html names $(echo "$images" | wc -l) images"; fail=1; }
for img in $images; do [[ -f $tmp/run/$img ]] || { echo "FAIL run: report.html names missing $img"; fail=1; }; done
if grep -o 'https\?://[^"]*' "$tmp/run/report.html" | grep -qv '^http://www.w3.org/2000/svg$'; then
    echo "FAIL run: report.html refers to the network"; fail=1
fi
grep -q '<svg' "$tmp/run/report.html" || { echo "FAIL run: no SNR plot"; fail=1; }
# The MP4 of noisy | final exists exactly when ffmpeg is installed, and is shown in the report.
if command -v ffmpeg >/dev/null; then
    [[ -s $tmp/run/noisy_vs_final.mp4 ]] || { echo "FAIL run: no MP4 although ffmpeg is installed"; fail=1; }
    grep -q '<video src="noisy_vs_final.mp4"' "$tmp/run/report.html" || { echo "FAIL run: MP4 not in the report"; fail=1; }
else
    [[ ! -e $tmp/run/noisy_vs_final.mp4 ]] || { echo "FAIL run: an MP4 without ffmpeg"; fail=1; }
fi
ls "$tmp/run" | grep -q '\.tmp' && { echo "FAIL run: temporary files left"; fail=1; }
# A second run of the same scene and settings reuses the references on disk; another seed
# renders them anew.
ref_before=$(stat -c %Y.%s "$tmp/run/reference/frame_0002.exr")
"$mcnr" run "$src/scenes/paper-gray.json" --frames 0-4 --window 3 --reference-frames 2 -o "$tmp/run" 2>"$tmp/rerun.log" || { echo "FAIL rerun"; fail=1; }
grep -q "(1 of 1 reused)" "$tmp/rerun.log" || { echo "FAIL rerun: references not reused"; grep stages "$tmp/rerun.log"; fail=1; }
[[ $(stat -c %Y.%s "$tmp/run/reference/frame_0002.exr") == "$ref_before" ]] || { echo "FAIL rerun: reference rewritten"; fail=1; }
"$mcnr" run "$src/scenes/paper-gray.json" --frames 0-4 --window 3 --reference-frames 2 --seed 7 -o "$tmp/run" 2>"$tmp/rerun.log" || { echo "FAIL rerun seed"; fail=1; }
grep -q "(0 of 1 reused)" "$tmp/rerun.log" || { echo "FAIL rerun: a reference of another seed was reused"; grep stages "$tmp/rerun.log"; fail=1; }
# A corrupt reference under its final name (its header and key intact) is rendered again,
# not a failure after everything else was rendered.
size=$(stat -c %s "$tmp/run/reference/frame_0002.exr")
truncate -s $((size / 2)) "$tmp/run/reference/frame_0002.exr"
rm -f "$tmp/run/metrics.csv"
"$mcnr" run "$src/scenes/paper-gray.json" --frames 0-4 --window 3 --reference-frames 2 --seed 7 -o "$tmp/run" 2>"$tmp/rerun.log" \
    || { echo "FAIL rerun over a corrupt reference: exit status $?"; tail -2 "$tmp/rerun.log"; fail=1; }
grep -q "(0 of 1 reused)" "$tmp/rerun.log" || { echo "FAIL rerun: a corrupt reference was reused"; fail=1; }
[[ -f $tmp/run/metrics.csv ]] || { echo "FAIL rerun over a corrupt reference: no metrics.csv"; fail=1; }
"$mcnr" compare "$tmp/run/final/frame_0002.exr" "$tmp/run/reference/frame_0002.exr" >/dev/null \
    || { echo "FAIL rerun: the reference was not rewritten whole"; fail=1; }
# --no-reference writes no reference folder.
"$mcnr" run "$src/scenes/paper-gray.json" --frames 0-2 --window 3 --no-reference -o "$tmp/noref" --quiet || { echo "FAIL run --no-reference"; fail=1; }
[[ ! -e $tmp/noref/reference ]] || { echo "FAIL run --no-reference: reference/ was created"; fail=1; }
expect_bad_in run run_reference "expected frames within --frames 0-4" "$src/scenes/paper-gray.json" --frames 0-4 --reference-frames 9

# The bench: bad input, and a --quick sweep on a 16x12 copy of paper-wood.
expect_bad_in bench bench_scene "nothing.json: cannot open" "$tmp/nothing.json"
expect_bad_in bench bench_frames "expected frames within 0-29" "$src/scenes/paper-gray.json" --frames 40
sed -e 's/"width": 320/"width": 16/' -e 's/"height": 243/"height": 12/' -e 's/"frames": 30/"frames": 7/' \
    -e "s#\"meshes/#\"$src/scenes/meshes/#" "$src/scenes/paper-wood.json" >"$tmp/tiny.json"
"$mcnr" bench "$tmp/tiny.json" --quick -o "$tmp/bench" --quiet >/dev/null || { echo "FAIL bench"; fail=1; }
for f in snr_vs_spp.csv equal_time.csv snr_vs_spp.svg snr_vs_seconds.svg bench.md reference/frame_0003.exr; do
    [[ -f $tmp/bench/$f ]] || { echo "FAIL bench: no $f"; fail=1; }
done
[[ $(grep -c '^\(brute\|mcnr\),[1248],' "$tmp/bench/snr_vs_spp.csv") -eq 24 ]] \
    || { echo "FAIL bench: snr_vs_spp.csv rows"; cat "$tmp/bench/snr_vs_spp.csv"; fail=1; }
# Again: the reference is reused, and the sweep's SNRs are the same (rays and SNR are
# deterministic; the extra brute-force points for the equal-time table depend on timings).
grep '^\(brute\|mcnr\),[1248],' "$tmp/bench/snr_vs_spp.csv" | cut -d, -f1-4 >"$tmp/bench_snr_first.csv"
"$mcnr" bench "$tmp/tiny.json" --quick -o "$tmp/bench" 2>"$tmp/bench_again.log" >/dev/null || { echo "FAIL bench again"; fail=1; }
grep -q "reference frame 3: .*(reused)" "$tmp/bench_again.log" || { echo "FAIL bench: reference not reused"; fail=1; }
grep '^\(brute\|mcnr\),[1248],' "$tmp/bench/snr_vs_spp.csv" | cut -d, -f1-4 | cmp -s - "$tmp/bench_snr_first.csv" || { echo "FAIL bench: SNRs differ on a rerun"; fail=1; }
# --quick: the equal-time table has a value (brute force measured at more spp if need be).
grep -Eq '^[0-9]+,[0-9.]+,-?[0-9.]+,-?[0-9.]+,' "$tmp/bench/equal_time.csv" \
    || { echo "FAIL bench: equal-time table empty"; cat "$tmp/bench/equal_time.csv"; fail=1; }
# Several scenes: DIR/<scene name>/ each, and a summary; two scenes of one name are refused.
mkdir -p "$tmp/other" && cp "$tmp/tiny.json" "$tmp/other/tiny.json" && cp "$tmp/tiny.json" "$tmp/tiny2.json"
expect_bad_in bench bench_same_name "another scene is also named tiny" "$tmp/tiny.json" "$tmp/other/tiny.json" --quick
"$mcnr" bench "$tmp/tiny.json" "$tmp/tiny2.json" --quick -o "$tmp/benches" --quiet >/dev/null || { echo "FAIL bench scenes"; fail=1; }
for f in tiny/bench.md tiny2/snr_vs_spp.csv tiny2/reference/frame_0003.exr summary.md summary.csv summary_equal_time.csv; do
    [[ -f $tmp/benches/$f ]] || { echo "FAIL bench scenes: no $f"; fail=1; }
done
[[ $(grep -c '^tiny2\?,[1248],' "$tmp/benches/summary.csv") -eq 8 ]] \
    || { echo "FAIL bench scenes: summary.csv rows"; cat "$tmp/benches/summary.csv"; fail=1; }
for scene in tiny tiny2; do
    grep -Eq "^$scene,[0-9]+,[0-9.]+,-?[0-9.]+,-?[0-9.]+," "$tmp/benches/summary_equal_time.csv" \
        || { echo "FAIL bench scenes: no equal-time value for $scene"; cat "$tmp/benches/summary_equal_time.csv"; fail=1; }
done
# A write that fails ends the run, written inline (the default) or on the writer thread: exit
# status 2, one line naming the file, no hang (a folder where frame 2's noisy EXR goes makes its
# rename fail).
for queue in 0 1; do
    rm -rf "$tmp/badwrite"
    mkdir -p "$tmp/badwrite/noisy/frame_0002.exr/occupied"
    timeout 300 "$mcnr" run "$tmp/tiny.json" --frames 0-4 --window 3 --no-reference --write-queue $queue \
        -o "$tmp/badwrite" --quiet 2>"$tmp/badwrite.err" >/dev/null
    status=$?
    [[ $status -eq 2 ]] || { echo "FAIL write error (queue $queue): exit status $status, expected 2"; cat "$tmp/badwrite.err"; fail=1; }
    [[ $(wc -l <"$tmp/badwrite.err") -eq 1 ]] && grep -q "frame_0002.exr" "$tmp/badwrite.err" \
        || { echo "FAIL write error (queue $queue): expected one line naming frame_0002.exr"; cat "$tmp/badwrite.err"; fail=1; }
    ls "$tmp/badwrite/noisy" | grep -q '\.tmp\.' && { echo "FAIL write error (queue $queue): a temporary file was left"; fail=1; }
    [[ -e $tmp/badwrite/noisy/frame_0003.exr ]] && { echo "FAIL write error (queue $queue): frames written after the failure"; fail=1; }
done
exit $fail
