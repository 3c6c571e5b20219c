#!/usr/bin/env bash
# Writes a shot of the walking crowd, frames FIRST to LAST, as one multi-frame RIB for the
# farm example (docs/farm.md):
#
#   scenes/farm/make_shot.sh OUT FIRST LAST [streak crowd flags...]
#
# Each frame's crowd goes to OUT/fN/ (`streak crowd --frame N`), and OUT/shot.rib holds
# every frame as `FrameBegin N ... FrameEnd`, its character archives named by their folder.
# The RIB is self-contained at the top level: what differs between frames is in it, so its
# digest, which every tile records, tells the frames' scenes apart.
set -euo pipefail

if [ $# -lt 3 ]; then
    echo "usage: $0 OUT FIRST LAST [streak crowd flags...]" >&2
    exit 2
fi
out=$1 first=$2 last=$3
shift 3
streak=${STREAK:-streak}
if ! [[ $first =~ ^[0-9]+$ && $last =~ ^[0-9]+$ ]] || [ "$first" -gt "$last" ]; then
    echo "$0: error: frames \`$first\` to \`$last\`: give two frame numbers, the first not above the last" >&2
    exit 2
fi

mkdir -p "$out"
shot=$out/shot.rib
tmp=$shot.tmp
{
    echo "# A walking crowd, frames $first to $last, written by scenes/farm/make_shot.sh."
    for ((f = first; f <= last; f++)); do
        "$streak" crowd --frame "$f" --out "$out/f$f" "$@" >/dev/null
        echo "FrameBegin $f"
        # The top level names each character's archive; the archives name their parts
        # beside themselves, so only the top level needs the frame's folder.
        sed -e "s|\[\"walk-|[\"f$f/walk-|g" "$out/f$f/crowd-dra.rib"
        echo "FrameEnd"
    done
} >"$tmp"
mv "$tmp" "$shot"
echo "wrote $shot: frames $first-$last"
