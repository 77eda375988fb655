#!/usr/bin/env bash
# Renders a sequence on a Slurm cluster: a job array with one `mcnr run --frames A-B` per chunk,
# then a gather job (after every chunk has succeeded) that builds OUT's frames, metrics and
# report. Prints the two job ids. See docs/farm.md.
#
#   tools/slurm/submit.sh -f 0-299 -c 10 -o /shared/shot42 scene.json [mcnr run options...]
#
# -f FIRST-LAST  the sequence's frames (required)
# -c CHUNKS      how many array tasks (default 4)
# -o OUT         output folder on a file system every node sees (required); chunk i writes
#                OUT/chunks/A-B, the gather OUT itself
# -r LIST        reference frames, e.g. 50,150,250 (default: three spread over FIRST-LAST, as
#                `mcnr run` picks); each chunk renders those it holds. -r none: no references
# -m MCNR        the mcnr executable (default: mcnr on PATH)
# Any other sbatch options go in SBATCH_* environment variables (e.g. SBATCH_PARTITION) or in
# MCNR_SBATCH_ARGS (word-split), given to both jobs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
chunks=4 frames="" out="" refs="" mcnr=$(command -v mcnr || true)
while getopts "f:c:o:r:m:" opt; do
    case $opt in
        f) frames=$OPTARG ;;
        c) chunks=$OPTARG ;;
        o) out=$OPTARG ;;
        r) refs=$OPTARG ;;
        m) mcnr=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
usage="usage: submit.sh -f FIRST-LAST [-c CHUNKS] -o OUT [-r LIST|none] [-m MCNR] SCENE [mcnr run options]"
[[ $# -ge 1 && $frames =~ ^[0-9]+-[0-9]+$ && -n $out && $chunks =~ ^[1-9][0-9]*$ ]] || { echo "$usage" >&2; exit 2; }
[[ -x $mcnr ]] || { echo "submit.sh: no mcnr executable (give -m MCNR)" >&2; exit 2; }
scene=$(realpath "$1")
shift
first=${frames%-*} last=${frames#*-}
count=$((last - first + 1))
((count >= 1)) || { echo "submit.sh: -f $frames: expected FIRST <= LAST" >&2; exit 2; }
((chunks <= count)) || chunks=$count
if [[ -z $refs ]]; then  # as `mcnr run` picks them over the whole range
    refs=$(for k in 1 3 5; do echo $((first + count * k / 6)); done | uniq | paste -sd,)
fi
mkdir -p "$out/chunks" "$out/logs"
out=$(realpath "$out")
# shellcheck disable=SC2086 # MCNR_SBATCH_ARGS is meant to be split into options
array=$(MCNR="$(realpath "$mcnr")" MCNR_SCENE="$scene" MCNR_OUT="$out" MCNR_FIRST=$first MCNR_LAST=$last \
        MCNR_CHUNKS=$chunks MCNR_REFS="$refs" MCNR_RUN_ARGS="$*" \
        sbatch --parsable --export=ALL --array=0-$((chunks - 1)) ${MCNR_SBATCH_ARGS:-} \
        --output="$out/logs/chunk_%a.log" "$here/chunk.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
gather=$(MCNR="$(realpath "$mcnr")" MCNR_OUT="$out" \
         sbatch --parsable --export=ALL --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
         ${MCNR_SBATCH_ARGS:-} --output="$out/logs/gather.log" "$here/gather.sbatch")
echo "chunks: job $array (array 0-$((chunks - 1))); gather: job ${gather%%;*}"
