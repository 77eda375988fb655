#!/usr/bin/env bash
# The command line as a person meets it: --version, help, a mistyped subcommand, the one frame
# grammar, the one -o default, -D scene overrides, the progress lines and the MP4's tags.
source "$(dirname "$0")/cli_common.sh"
check() {  # check NAME CONDITION-STATUS [DETAIL]
    if [[ $2 -ne 0 ]]; then echo "FAIL $1${3:+: $3}"; fail=1; else echo "ok $1"; fi
}
# A small copy of paper-gray through -D (no scene file is copied).
tiny=(-D settings.width=32 -D settings.height=24 -D settings.frames=7)
gray=$src/scenes/paper-gray.json

version=$("$mcnr" --version)
[[ $? -eq 0 && $version =~ ^mcnr\ [0-9]+\.[0-9]+\.[0-9]+$ ]]; check "--version ($version)" $?

"$mcnr" help >"$tmp/help" 2>&1; status=$?
[[ $status -eq 0 ]] && grep -q "^  run " "$tmp/help" && grep -q "^  help " "$tmp/help"
check "mcnr help lists the subcommands" $?
"$mcnr" >"$tmp/bare" 2>&1
cmp -s "$tmp/help" "$tmp/bare"; check "mcnr alone prints the help" $?

for sub in run render denoise reference compare bench gather; do
    "$mcnr" help "$sub" >"$tmp/help_$sub" 2>&1 || { check "help $sub" 1 "exit status"; continue; }
    "$mcnr" "$sub" --help >"$tmp/help2_$sub" 2>&1
    cmp -s "$tmp/help_$sub" "$tmp/help2_$sub"; check "mcnr help $sub = mcnr $sub --help" $?
    grep -q "^Example:" "$tmp/help_$sub" && grep -q "^  mcnr $sub\|&& mcnr $sub" "$tmp/help_$sub"
    check "help $sub has an example" $?
    # Plain value names, no parser internals.
    ! grep -E "ENUM|INT|FLOAT|TEXT|UINT|->| OR \{|REQUIRED" "$tmp/help_$sub"
    check "help $sub has plain value names" $? "$(grep -E "ENUM|INT|FLOAT|TEXT|UINT|->| OR \{|REQUIRED" "$tmp/help_$sub")"
    # Every option with a value says its default (or that it is required).
    missing=$(grep -E '^  +-' "$tmp/help_$sub" | grep -E '^  +(-[A-Za-z],)?--[a-z-]+ [A-Z]' \
        | grep -v -e '(default' -e '(required)' -e 'repeatable')
    [[ -z $missing ]]; check "help $sub shows defaults" $? "$missing"
done
grep -q -- "--supersample MODEL" "$tmp/help_run"; check "help run: --supersample MODEL" $?
grep -q -- "--frames LIST" "$tmp/help_render"; check "help render: --frames LIST" $?

expect_one_line() {  # expect_one_line NAME PATTERN COMMAND...
    local name=$1 pattern=$2
    shift 2
    "$@" >/dev/null 2>"$tmp/err"
    local status=$?
    [[ $status -eq 2 && $(wc -l <"$tmp/err") -eq 1 ]] && grep -qF -- "$pattern" "$tmp/err"
    check "$name" $? "status $status: $(cat "$tmp/err")"
}
expect_one_line "mistyped subcommand" "mcnr: unknown subcommand renderr; did you mean render?" "$mcnr" renderr
expect_one_line "mistyped help topic" "unknown subcommand rnu; did you mean run?" "$mcnr" help rnu
expect_one_line "unknown subcommand" "unknown subcommand paint; expected one of: run, render" "$mcnr" paint

# One frame grammar: lists and ranges everywhere; the denoising subcommands need a run of frames.
(cd "$tmp" && "$mcnr" render "$gray" "${tiny[@]}" --frames 1,3-4 --quiet) \
    && [[ $(cd "$tmp/mcnr-render" && ls frame_????.exr | tr '\n' ' ') == "frame_0001.exr frame_0003.exr frame_0004.exr " ]]
check "render --frames 1,3-4 (into mcnr-render/, the default)" $? "$(ls "$tmp/mcnr-render" 2>&1)"
(cd "$tmp" && "$mcnr" reference "$gray" "${tiny[@]}" --frames 2,4 --max-spp 16 --quiet) \
    && [[ -f $tmp/mcnr-reference/frame_0002.exr && -f $tmp/mcnr-reference/frame_0004.exr ]]
check "reference --frames 2,4 (into mcnr-reference/)" $?
mkdir "$tmp/dn"
(cd "$tmp/dn" && "$mcnr" render "$gray" "${tiny[@]}" --frames 0-2 --quiet && "$mcnr" denoise mcnr-render --window 3 --quiet) \
    && [[ -f $tmp/dn/mcnr-denoise/frame_0002.exr ]]
check "denoise into mcnr-denoise/" $?
expect_one_line "run --frames must be consecutive" "--frames: expected consecutive frames (the denoiser's window), found 1,3" \
    "$mcnr" run "$gray" "${tiny[@]}" --frames 1,3 -o "$tmp/nope"
expect_one_line "render --denoise needs consecutive frames" "--denoise: expected consecutive frames" \
    "$mcnr" render "$gray" "${tiny[@]}" --frames 1,3 --denoise -o "$tmp/nope"
expect_one_line "--reference-frames names itself" "--reference-frames: expected a list like 3,5,10-20" \
    "$mcnr" run "$gray" "${tiny[@]}" --reference-frames x -o "$tmp/nope"
[[ ! -e $tmp/nope ]]; check "nothing written on bad frames" $?

# -D: a value set, an unknown key path refused in one line.
"$mcnr" render "$gray" "${tiny[@]}" -D settings.width=20 --frames 0 -o "$tmp/d" --quiet \
    && oiiotool --info "$tmp/d/frame_0000.exr" | grep -Eq "20 x +24,"
check "-D settings.width=20 renders 20 pixels wide" $?
expect_one_line "-D unknown key path" "-D setings.width=640: " "$mcnr" render "$gray" -D setings.width=640 -o "$tmp/nope"
expect_one_line "-D without =" "expected key.path=value" "$mcnr" run "$gray" -D settings.width -o "$tmp/nope"
expect_one_line "bench -D unknown key path" "-D setings.width=640: " "$mcnr" bench "$gray" -D setings.width=640 -o "$tmp/nope"

# Progress off a terminal: a first line that says what runs; the rate agrees with the summary.
"$mcnr" render "$gray" "${tiny[@]}" --frames 0-2 -o "$tmp/p" 2>"$tmp/progress" >/dev/null
head -1 "$tmp/progress" | grep -qx "render: $gray, 32x24, 1 spp, frames 0-2 (3), into $tmp/p/"
check "first progress line names the job" $? "$(head -1 "$tmp/progress")"
bar_rate=$(grep -o '3.0/3 frames, [0-9.]* Mrays/s' "$tmp/progress" | grep -o '[0-9.]* Mrays' | head -1)
sum_rate=$(grep -o '^rendered 3 frames.* [0-9.]* Mrays/s' "$tmp/progress" | grep -o '[0-9.]* Mrays' | tail -1)
[[ -n $bar_rate && $bar_rate == "$sum_rate" ]]; check "bar's Mrays/s ($bar_rate) = summary's ($sum_rate)" $? "$(cat "$tmp/progress")"
"$mcnr" run "$gray" "${tiny[@]}" --frames 0-4 --window 3 --reference-frames 2 -o "$tmp/r" 2>"$tmp/run_progress" >/dev/null
head -1 "$tmp/run_progress" | grep -qx "run: $gray, 32x24, 1 spp, frames 0-4 (5), into $tmp/r/"
check "run's first line names the job" $? "$(head -1 "$tmp/run_progress")"
# The bar counts the halo frame (5) that frame 4's window needs.
bar_rate=$(grep -o '^run: [0-9.]*/[0-9]* frames, [0-9.]* Mrays/s' "$tmp/run_progress" | tail -1 | grep -o '[0-9.]* Mrays')
sum_rate=$(grep -o '^stages: render [0-9.]* s ([0-9.]* Mrays/s' "$tmp/run_progress" | grep -o '[0-9.]* Mrays')
[[ -n $bar_rate && $bar_rate == "$sum_rate" ]]; check "run: bar's Mrays/s ($bar_rate) = stages' ($sum_rate)" $? "$(cat "$tmp/run_progress")"

# The MP4: H.264 tagged BT.709, its index (moov) before the data (mdat) so it plays at once.
if command -v ffprobe >/dev/null; then
    tags=$(ffprobe -v error -select_streams v:0 -show_entries stream=color_space,color_primaries,color_transfer \
        -of csv=p=0 "$tmp/r/noisy_vs_final.mp4")
    [[ $tags == "bt709,bt709,bt709" ]]; check "MP4 tagged BT.709 ($tags)" $?
    moov=$(grep -obUa moov "$tmp/r/noisy_vs_final.mp4" | head -1 | cut -d: -f1)
    mdat=$(grep -obUa mdat "$tmp/r/noisy_vs_final.mp4" | head -1 | cut -d: -f1)
    [[ -n $moov && -n $mdat && $moov -lt $mdat ]]; check "MP4 faststart (moov $moov < mdat $mdat)" $?
else
    echo "skip MP4 checks: ffmpeg is not installed"
fi
exit $fail
