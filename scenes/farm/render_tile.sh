#!/usr/bin/env bash
#SBATCH --job-name=streak-tile
#SBATCH --cpus-per-task=1
# One tile of one frame, as one task of a job array; scenes/farm/submit.sh submits it and
# docs/farm.md explains it.
#
#   sbatch --array=0-K render_tile.sh SHOT.rib FIRST TILES OUT
#   render_tile.sh SHOT.rib FIRST TILES OUT TASK      (any other scheduler)
#
# Task K renders frame FIRST + K / TILES, tile K mod TILES (tiles numbered from 0, row by
# row from the top left), into OUT/tiles/frame-F.tile-T.exr. Its log's first line names
# the frame and the tile. `streak` is $STREAK, else found along PATH.
set -euo pipefail

if [ $# -ne 4 ] && [ $# -ne 5 ]; then
    echo "usage: sbatch --array=0-K $0 SHOT.rib FIRST TILES OUT, or $0 SHOT.rib FIRST TILES OUT TASK" >&2
    exit 2
fi
shot=$1 first=$2 tiles=$3 out=$4
task=${5:-${SLURM_ARRAY_TASK_ID:-}}
if ! [[ $task =~ ^[0-9]+$ ]]; then
    echo "$0: error: no task number: run this as a task of a job array (sbatch --array=...), or give TASK" >&2
    exit 2
fi
frame=$((first + task / tiles))
tile=$((task % tiles))
echo "streak farm: frame $frame, tile $tile of $tiles (task $task${SLURM_ARRAY_JOB_ID:+ of job $SLURM_ARRAY_JOB_ID}, on $(hostname))"

streak=${STREAK:-streak}
tile_exr=$out/tiles/frame-$frame.tile-$tile.exr
mkdir -p "$out/tiles"
"$streak" render "$shot" --frames "$frame" --tile "$tile/$tiles" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" -o "$tile_exr"
echo "streak farm: frame $frame, tile $tile of $tiles: wrote $tile_exr in ${SECONDS}s"
