#!/usr/bin/env bash
# Renders one tile of a submitted shot again, alone, and merges its frame once it is done
# (docs/farm.md). Give the arguments submit.sh was given, split the same way the merge's
# error message prints them, then the frame and the tile:
#
#   scenes/farm/resubmit.sh SHOT.rib FIRST TILES OUT FRAME TILE
#
# Prints the two job IDs, one a line.
set -euo pipefail

if [ $# -ne 6 ]; then
    echo "usage: $0 SHOT.rib FIRST TILES OUT FRAME TILE" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
shot=$(realpath "$1") first=$2 tiles=$3 out=$(realpath "$4") frame=$5 tile=$6
for v in "$first" "$tiles" "$frame" "$tile"; do
    if ! [[ $v =~ ^[0-9]+$ ]]; then
        echo "$0: error: \`$v\` is not a number" >&2
        exit 2
    fi
done
if [ "$frame" -lt "$first" ] || [ "$tile" -ge "$tiles" ]; then
    echo "$0: error: frame $frame, tile $tile: frames start at $first and tiles run 0 to $((tiles - 1))" >&2
    exit 2
fi
task=$(((frame - first) * tiles + tile))
render=$(sbatch --parsable --array="$task" --output="$out/logs/tile-%A_%a.log" \
    "$here/render_tile.sh" "$shot" "$first" "$tiles" "$out")
render=${render%%;*}
merge=$(sbatch --parsable --array=$((frame - first)) --dependency=afterok:"$render" \
    --output="$out/logs/merge-%A_%a.log" \
    "$here/merge_frame.sh" "$shot" "$first" "$tiles" "$out")
merge=${merge%%;*}
echo "render: job $render, task $task (frame $frame, tile $tile of $tiles)" >&2
echo "merge:  job $merge, task $((frame - first)) (frame $frame), once job $render succeeds" >&2
echo "$render"
echo "$merge"
