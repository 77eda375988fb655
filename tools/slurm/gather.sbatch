#!/usr/bin/env bash
#SBATCH --job-name=mcnr-gather
# After every chunk succeeded (submit.sh's dependency): their frames into MCNR_OUT, and the
# metrics and report over the whole sequence.
set -euo pipefail
shopt -s nullglob
chunks=("$MCNR_OUT"/chunks/*/)
((${#chunks[@]})) || { echo "gather: no chunks in $MCNR_OUT/chunks" >&2; exit 2; }
exec "$MCNR" gather -o "$MCNR_OUT" "${chunks[@]%/}"
