#!/usr/bin/env bash
# One writer per output folder: a second run into a folder in use says so in one line and exits 2;
# temporaries have unique names and a killed run's leftovers are removed by the next run.
set -u
mcnr=$1
src=$2
source "$(dirname "$0")/shell_helpers.sh"
start_test
small_scene "$src" 30

wait_for() {  # wait_for FILE PID: until FILE exists, PID has ended or 60 s have passed
    for _ in $(seq 600); do
        [[ -e $1 ]] && return 0
        kill -0 "$2" 2>/dev/null || return 1
        sleep 0.1
    done
    return 1
}

# A long render holds the folder; a second render into it is refused while the first runs.
"$mcnr" render "$scene" --frames 0-29 --spp 256 --threads 1 -o "$tmp/busy" --quiet &
first=$!
pids+=("$first")
wait_for "$tmp/busy/frame_0000.png" "$first" || { echo "FAIL busy: the first render wrote nothing"; fail=1; }
"$mcnr" render "$scene" --frames 0-0 --spp 1 -o "$tmp/busy" --quiet 2>"$tmp/err"
status=$?
if kill -0 "$first" 2>/dev/null; then
    [[ $status -eq 2 ]] || { echo "FAIL busy: second render exit status $status, expected 2"; fail=1; }
    [[ $(wc -l <"$tmp/err") -eq 1 ]] && grep -q "another mcnr (pid $first) is writing into this folder" "$tmp/err" \
        || { echo "FAIL busy: stderr:"; cat "$tmp/err"; fail=1; }
    "$mcnr" run "$scene" --frames 0-2 --window 3 --no-reference -o "$tmp/busy" --quiet 2>"$tmp/err"
    [[ $? -eq 2 ]] || { echo "FAIL busy: second run was not refused"; fail=1; }
else
    echo "FAIL busy: the first render ended before the second started"; fail=1
fi
# Killed: its lock goes with it. Leftover temporaries of dead writers (a made-up pid above
# pid_max, and the fixed names of older versions) are removed; a live writer's is kept.
kill -9 "$first"
wait "$first" 2>/dev/null
dead=$(( $(cat /proc/sys/kernel/pid_max) + 1 ))
touch "$tmp/busy/.frame_0001.$dead-0123456789abcdef.tmp.exr" "$tmp/busy/frame_0001.tmp.png" \
      "$tmp/busy/.frame_0002.$$-0123456789abcdef.tmp.exr"
"$mcnr" render "$scene" --frames 0-0 --spp 1 -o "$tmp/busy" --quiet || { echo "FAIL after kill: render into the freed folder"; fail=1; }
[[ -e $tmp/busy/.frame_0001.$dead-0123456789abcdef.tmp.exr || -e $tmp/busy/frame_0001.tmp.png ]] \
    && { echo "FAIL stale: dead writers' temporaries left"; ls -a "$tmp/busy"; fail=1; }
[[ -e $tmp/busy/.frame_0002.$$-0123456789abcdef.tmp.exr ]] || { echo "FAIL stale: a live writer's temporary removed"; fail=1; }
rm -f "$tmp/busy/.frame_0002.$$-0123456789abcdef.tmp.exr"
ls -a "$tmp/busy" | grep -q 'tmp' && { echo "FAIL stale: temporaries left"; ls -a "$tmp/busy"; fail=1; }
[[ $fail -eq 0 ]] && echo "ok: a busy folder is refused, stale temporaries are removed"
exit $fail
