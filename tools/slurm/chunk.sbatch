#!/usr/bin/env bash
#SBATCH --job-name=mcnr-chunk
#SBATCH --requeue
# One chunk of a sequence (submitted by submit.sh): frames A-B of FIRST-LAST, with the halo its
# denoiser window needs, into MCNR_OUT/chunks/A-B. --resume: a requeued or re-submitted task
# keeps the frames it already finished.
set -euo pipefail
count=$((MCNR_LAST - MCNR_FIRST + 1))
size=$(((count + MCNR_CHUNKS - 1) / MCNR_CHUNKS))
a=$((MCNR_FIRST + SLURM_ARRAY_TASK_ID * size))
b=$((a + size - 1 < MCNR_LAST ? a + size - 1 : MCNR_LAST))
if ((a > MCNR_LAST)); then echo "chunk $SLURM_ARRAY_TASK_ID: no frames"; exit 0; fi
# The reference frames this chunk holds.
mine=()
if [[ $MCNR_REFS != none ]]; then
    IFS=, read -ra all <<<"$MCNR_REFS"
    for f in "${all[@]}"; do ((f >= a && f <= b)) && mine+=("$f"); done
fi
if ((${#mine[@]})); then
    refs=(--reference-frames "$(IFS=,; echo "${mine[*]}")")
else
    refs=(--no-reference)
fi
echo "chunk $SLURM_ARRAY_TASK_ID on $(hostname): frames $a-$b ${refs[*]}"
# shellcheck disable=SC2086 # MCNR_RUN_ARGS is meant to be split into options
exec "$MCNR" run "$MCNR_SCENE" --frames "$a-$b" "${refs[@]}" --resume --quiet $MCNR_RUN_ARGS \
    -o "$MCNR_OUT/chunks/$a-$b"
