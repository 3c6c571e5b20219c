#!/usr/bin/env bash
#SBATCH --job-name=streak-merge
#SBATCH --cpus-per-task=1
# Merges one frame's tiles, as one task of a job array that waits for the render array
# (scenes/farm/submit.sh submits both; docs/farm.md explains them).
#
#   sbatch --array=0-K --dependency=afterany:RENDER merge_frame.sh SHOT.rib FIRST TILES OUT
#   merge_frame.sh SHOT.rib FIRST TILES OUT TASK      (any other scheduler)
#
# Task K merges frame FIRST + K from OUT/tiles/ into OUT/frames/frame-F.exr. A missing
# tile (its render failed) is named, with the command that renders it again.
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
frame=$((first + task))
echo "streak farm: merging frame $frame from $tiles tiles (task $task${SLURM_ARRAY_JOB_ID:+ of job $SLURM_ARRAY_JOB_ID}, on $(hostname))"

files=() missing=()
for ((t = 0; t < tiles; t++)); do
    f=$out/tiles/frame-$frame.tile-$t.exr
    if [ -f "$f" ]; then files+=("$f"); else missing+=("$t"); fi
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "streak farm: error: frame $frame: no file for tile ${missing[*]} of $tiles (see that task's log)." >&2
    for t in "${missing[@]}"; do
        echo "  render it again under Slurm: scenes/farm/resubmit.sh $shot $first $tiles $out $frame $t" >&2
    done
    exit 1
fi
streak=${STREAK:-streak}
mkdir -p "$out/frames"
"$streak" merge "${files[@]}" -o "$out/frames/frame-$frame.exr"
echo "streak farm: frame $frame: wrote $out/frames/frame-$frame.exr in ${SECONDS}s"
