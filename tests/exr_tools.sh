#!/usr/bin/env bash
# The EXRs as other tools see them (docs/exr-layout.md): oiiotool shows the metadata, idiff
# finds render --denoise and denoise-from-files identical, run --write writes only the folders
# asked for.
source "$(dirname "$0")/cli_common.sh"
scene=$src/scenes/paper-gray.json

"$mcnr" render "$scene" --frames 0-4 --denoise --window 3 -o "$tmp/seq" --quiet || { echo "FAIL render"; fail=1; }
info=$(oiiotool --info -v "$tmp/seq/frame_0002.exr")
for pattern in 'worldToCamera: ' 'worldToNDC: ' 'samplesPerPixel: 1$' 'renderTimeSeconds: [0-9]' \
               "Software: \"mcnr [0-9]" 'mcnr:frame: 2$' 'mcnr:render_key: "[0-9a-f]\{16\}"' \
               'cryptomatte/[0-9a-f]\{7\}/name: "CryptoObject"' 'cryptomatte/[0-9a-f]\{7\}/hash: "MurmurHash3_32"' \
               'cryptomatte/[0-9a-f]\{7\}/conversion: "uint32_to_float32"' \
               'cryptomatte/[0-9a-f]\{7\}/manifest: "{.*"floor":"[0-9a-f]\{8\}"' \
               'channel list: R, G, B, A, Z, CryptoObject00.R, .*IndexOB.X, N.X'; do
    if echo "$info" | grep -q -- "$pattern"; then echo "ok oiiotool shows $pattern"
    else echo "FAIL oiiotool --info -v lacks '$pattern'"; fail=1; fi
done
echo "$info" | grep -q '^ *channel list:.*\bid\b' && { echo "FAIL the frame file has the uint32 id"; fail=1; }
oiiotool --info -v "$tmp/seq/frame_0002.mcnr.exr" | grep -q 'channel list: coverage (float), id (uint), lights (uint)' \
    || { echo "FAIL the bookkeeping file's channels"; oiiotool --info -v "$tmp/seq/frame_0002.mcnr.exr"; fail=1; }
# The denoised colour is half by default, the noisy float.
oiiotool --info -v "$tmp/seq/denoised/frame_0002.exr" | grep -q 'R (half), G (half), B (half), A (half)' \
    || { echo "FAIL denoised colour is not half"; fail=1; }
oiiotool --info -v "$tmp/seq/frame_0002.exr" | grep -q '^ *channel list: R, G' \
    || { echo "FAIL noisy colour is not float"; fail=1; }
# idiff compares finite numbers: the background's depth is no longer inf.
idiff "$tmp/seq/frame_0002.exr" "$tmp/seq/frame_0002.exr" | grep -qi 'nan' && { echo "FAIL idiff finds NaN"; fail=1; }

# Denoising from the files gives what render --denoise gave, in both files of every frame.
"$mcnr" denoise "$tmp/seq" -o "$tmp/seq_dn" --window 3 --quiet || { echo "FAIL denoise"; fail=1; }
for f in 0 2 4; do
    for file in frame_000$f.exr frame_000$f.mcnr.exr; do
        idiff -fail 0 -warn 0 "$tmp/seq/denoised/$file" "$tmp/seq_dn/$file" >/dev/null \
            || { echo "FAIL denoise from files differs from render --denoise: $file"; fail=1; }
    done
done

# run --write: only the frames asked for, and the reference frames in full (the metrics read
# them back), and the references.
"$mcnr" run "$scene" --frames 0-2 --window 3 --reference-frames 1 --write final -o "$tmp/run" --quiet \
    || { echo "FAIL run --write final"; fail=1; }
[[ -f $tmp/run/final/frame_0000.exr && -f $tmp/run/final/frame_0001.mcnr.exr && -f $tmp/run/reference/frame_0001.exr ]] \
    || { echo "FAIL run --write final: no final or reference frame"; fail=1; }
[[ -f $tmp/run/noisy/frame_0001.exr && -f $tmp/run/denoised/frame_0001.exr && -f $tmp/run/metrics.csv ]] \
    || { echo "FAIL run --write final: the reference frame's noisy and denoised files or the metrics are missing"; fail=1; }
[[ ! -e $tmp/run/noisy/frame_0000.exr && ! -e $tmp/run/denoised/frame_0002.exr ]] \
    || { echo "FAIL run --write final wrote noisy or denoised frames"; fail=1; }
# Written on a writer thread (--write-queue), the same files as written inline.
"$mcnr" run "$scene" --frames 0-2 --window 3 --reference-frames 1 --write final --write-queue 2 \
    -o "$tmp/run_queued" --quiet || { echo "FAIL run --write-queue 2"; fail=1; }
for file in final/frame_0000.exr final/frame_0002.mcnr.exr noisy/frame_0001.exr denoised/frame_0001.mcnr.exr; do
    idiff -fail 0 -warn 0 "$tmp/run/$file" "$tmp/run_queued/$file" >/dev/null \
        || { echo "FAIL run --write-queue 2 differs from writing inline: $file"; fail=1; }
done
"$mcnr" run "$scene" --frames 0-2 --write final,bogus -o "$tmp/bad" --quiet 2>"$tmp/err"
[[ $? -eq 2 && ! -e $tmp/bad ]] || { echo "FAIL run --write bogus: $(cat "$tmp/err")"; fail=1; }
"$mcnr" run "$scene" --frames 0-2 --write denoised -o "$tmp/bad" --quiet 2>"$tmp/err"
[[ $? -eq 2 && $(wc -l <"$tmp/err") -eq 1 && ! -e $tmp/bad ]] || { echo "FAIL run --write without final: $(cat "$tmp/err")"; fail=1; }
[[ $fail -eq 0 ]] && echo "ok"
exit $fail
