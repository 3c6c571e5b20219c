#!/usr/bin/env bash
# Submits a shot to Slurm: one job array rendering every tile of every frame, and one job
# array, waiting for it, that merges each frame (docs/farm.md).
#
#   scenes/farm/submit.sh SHOT.rib FIRST-LAST TILES OUT
#
# Tiles go to OUT/tiles/, frames to OUT/frames/, logs to OUT/logs/. sbatch's own
# SBATCH_* environment variables (SBATCH_PARTITION, SBATCH_ACCOUNT, ...) reach both jobs.
# Prints the two job IDs, one a line, after what it says about them.
set -euo pipefail

if [ $# -ne 4 ]; then
    echo "usage: $0 SHOT.rib FIRST-LAST TILES OUT" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
shot=$(realpath "$1") range=$2 tiles=$3 out=$4
if ! [[ $range =~ ^([0-9]+)-([0-9]+)$ ]] || [ "${BASH_REMATCH[1]}" -gt "${BASH_REMATCH[2]}" ]; then
    echo "$0: error: frames \`$range\`: give FIRST-LAST, as in 1-24" >&2
    exit 2
fi
first=${BASH_REMATCH[1]} last=${BASH_REMATCH[2]}
if ! [[ $tiles =~ ^[1-9][0-9]*$ ]]; then
    echo "$0: error: tiles \`$tiles\`: give a number of tiles per frame, 1 or more" >&2
    exit 2
fi
mkdir -p "$out/logs"
out=$(realpath "$out")
frames=$((last - first + 1))
tasks=$((frames * tiles))

render=$(sbatch --parsable --array=0-$((tasks - 1)) --output="$out/logs/tile-%A_%a.log" \
    "$here/render_tile.sh" "$shot" "$first" "$tiles" "$out")
render=${render%%;*}
merge=$(sbatch --parsable --array=0-$((frames - 1)) --dependency=afterany:"$render" \
    --output="$out/logs/merge-%A_%a.log" \
    "$here/merge_frame.sh" "$shot" "$first" "$tiles" "$out")
merge=${merge%%;*}
echo "render: job $render, tasks 0-$((tasks - 1)): task K is frame $first + K / $tiles, tile K mod $tiles" >&2
echo "merge:  job $merge, tasks 0-$((frames - 1)): task K merges frame $first + K, once job $render is done" >&2
echo "$render"
echo "$merge"
