#!/usr/bin/env bash
# Bad input to the subcommands: exit status 2, exactly one line on stderr that names the problem,
# and no output folder left behind.
source "$(dirname "$0")/cli_common.sh"

expect_bad_in() {  # expect_bad_in SUBCOMMAND NAME PATTERN ARGS...
    local command=$1 name=$2 pattern=$3
    shift 3
    local out="$tmp/out_$name"
    "$mcnr" "$command" "$@" -o "$out" --quiet 2>"$tmp/err" >/dev/null
    local status=$?
    local lines
    lines=$(wc -l <"$tmp/err")
    if [[ $status -ne 2 ]]; then echo "FAIL $name: exit status $status, expected 2"; fail=1; fi
    if [[ $lines -ne 1 ]]; then echo "FAIL $name: $lines lines on stderr, expected 1"; cat "$tmp/err"; fail=1; fi
    if ! grep -q -- "$pattern" "$tmp/err"; then echo "FAIL $name: stderr lacks '$pattern':"; cat "$tmp/err"; fail=1; fi
    if [[ -e $out ]]; then echo "FAIL $name: $out was written"; fail=1; fi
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
# Again: the reference is reused, and the SNRs are the same (rays and SNR are deterministic).
cut -d, -f1-4 "$tmp/bench/snr_vs_spp.csv" >"$tmp/bench_snr_first.csv"
"$mcnr" bench "$tmp/tiny.json" --quick -o "$tmp/bench" 2>"$tmp/bench_again.log" >/dev/null || { echo "FAIL bench again"; fail=1; }
grep -q "reference frame 3: .*(reused)" "$tmp/bench_again.log" || { echo "FAIL bench: reference not reused"; fail=1; }
cut -d, -f1-4 "$tmp/bench/snr_vs_spp.csv" | cmp -s - "$tmp/bench_snr_first.csv" || { echo "FAIL bench: SNRs differ on a rerun"; fail=1; }
exit $fail
