#!/usr/bin/env bash
# report.html in a real browser (headless Chromium): every image and the video load, and the
# page fits a 1400-pixel-wide window. Skipped (exit 77) where Chromium is not installed.
chromium=$(command -v chromium || command -v chromium-browser || true)
if [[ -z $chromium ]]; then
    echo "skip: chromium is not installed (apt-get install chromium; .ci/run installs it)"
    exit 77
fi
source "$(dirname "$0")/cli_common.sh"
"$mcnr" run "$src/scenes/paper-gray.json" -D settings.width=96 -D settings.height=72 -D settings.frames=7 \
    --window 3 --reference-frames 2,4 -o "$tmp/run" --quiet || { echo "FAIL run"; exit 1; }

# A copy of the page that also records its width; the media check is the page's own script.
sed 's#</body>#<script>document.documentElement.dataset.width = document.documentElement.scrollWidth + "/" + window.innerWidth;</script></body>#' \
    "$tmp/run/report.html" >"$tmp/run/report_test.html"
browse() {
    timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --autoplay-policy=no-user-gesture-required --user-data-dir="$tmp/profile" \
        --window-size=1400,1000 --virtual-time-budget=15000 "$@" 2>>"$tmp/chromium.log"
}
browse --dump-dom "file://$tmp/run/report_test.html" >"$tmp/dom.html"
media=$(grep -o 'data-media="[^"]*"' "$tmp/dom.html" | head -1)
if [[ $media == 'data-media="loaded"' ]]; then
    echo "ok every image and video loaded"
else
    echo "FAIL media: ${media:-no data-media attribute}"; tail -5 "$tmp/chromium.log"; fail=1
fi
width=$(grep -o 'data-width="[0-9]*/[0-9]*"' "$tmp/dom.html" | grep -o '[0-9]*/[0-9]*')
if [[ -n $width && ${width%/*} -le ${width#*/} ]]; then
    echo "ok the page fits the window ($width)"
else
    echo "FAIL the page is wider than the window (${width:-unknown})"; fail=1
fi
images=$(grep -c '<img ' "$tmp/dom.html"); videos=$(grep -c '<video ' "$tmp/dom.html")
[[ $images -eq 2 ]] || { echo "FAIL $images images, expected 2"; fail=1; }
if command -v ffmpeg >/dev/null; then
    [[ $videos -eq 1 ]] || { echo "FAIL $videos videos, expected 1"; fail=1; }
fi
# Every panel is labelled, the table has units, the stage times are there.
for text in '<span>noisy</span><span>final</span><span>reference</span><span>error</span><span>supersampled</span>' \
    'SNR final (dB)' 'SNR brute force, equal rays (dB)' 'Stage times' 'brute force at equal rays'; do
    grep -qF "$text" "$tmp/dom.html" || { echo "FAIL the page lacks: $text"; fail=1; }
done
browse --screenshot="$tmp/shot.png" "file://$tmp/run/report.html" >/dev/null
[[ -s $tmp/shot.png ]] || { echo "FAIL no screenshot"; fail=1; }
if [[ -n ${MCNR_KEEP_SCREENSHOT:-} ]]; then cp "$tmp/shot.png" "$MCNR_KEEP_SCREENSHOT"; fi
exit $fail
