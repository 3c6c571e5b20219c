#!/usr/bin/env bash
# How many procedural expansions tiling a frame repeats (docs/farm.md). Writes the walking
# crowd with `streak crowd` (300 characters, seed 1, spread 12, 640x360: the bundled
# scenes/crowd), renders it whole and in each tiling with --stats-json, and prints:
#
#   one row per tiling: procedurals created and expanded, summed over its tiles, against
#   the whole frame's; the expansions the tiling repeats (the sum less the whole frame's:
#   a character straddling a tile edge is expanded by every tile it reaches); the most any
#   one tile expands; the tiles' wall seconds, summed; and whether the merged tiles are the
#   whole frame's file, byte for byte; then, for the first tiling, one row per tile.
#
#   tools/tile_expansions.sh [STREAK] [TILES ...]     (default: target/release/streak, 4 9 16)
#
# Inputs, tiles and JSON go to target/tile-expansions/. Needs python3.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath "${1:-$root/target/release/streak}")
shift || true
tilings=("$@")
[ ${#tilings[@]} -eq 0 ] && tilings=(4 9 16)
dir=$root/target/tile-expansions
mkdir -p "$dir"
crowd=$dir/crowd
[ -f "$crowd/crowd-dra.rib" ] ||
    "$bin" crowd --characters 300 --seed 1 --spread 12 --out "$crowd" >/dev/null
rib=$crowd/crowd-dra.rib
# created expanded never_expanded regenerated wall-seconds, from a stats file.
counts() {
    python3 -c 'import json,sys
d=json.load(open(sys.argv[1])); p=d["procedurals"]
print(p["created"], p["expanded"], p["never_expanded"], p["regenerated"], d["time_s"]["total"])' "$1"
}
"$bin" render "$rib" -o "$dir/whole.exr" --stats-json "$dir/whole.json"
read -r w_created w_expanded _ _ w_s < <(counts "$dir/whole.json")
echo "whole frame: $w_created created, $w_expanded expanded, $(printf '%.2f' "$w_s") s"
echo
printf '| tiles | grid | created (sum) | expanded (sum) | repeated expansions | expanded / whole | most in one tile | wall s (sum) | merged = whole |\n'
printf '| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n'
per_tile=""
for n in "${tilings[@]}"; do
    created=0 expanded=0 most=0 seconds=0 files=()
    rows=""
    for ((i = 0; i < n; i++)); do
        json=$dir/t$n-$i.json
        "$bin" render "$rib" --tile "$i/$n" -o "$dir/t$n-$i.exr" --stats-json "$json"
        files+=("$dir/t$n-$i.exr")
        read -r c e never regen s < <(counts "$json")
        created=$((created + c)) expanded=$((expanded + e))
        seconds=$(python3 -c "print(f'{$seconds + $s:.2f}')")
        [ "$e" -gt "$most" ] && most=$e
        rows+="| $i | $c | $e | $never | $regen | $(printf '%.2f' "$s") |"$'\n'
    done
    "$bin" merge "${files[@]}" -o "$dir/merged-$n.exr"
    same=no
    cmp -s "$dir/merged-$n.exr" "$dir/whole.exr" && same=yes
    grid=$(python3 -c "n=$n; c=next(d for d in range(1,n+1) if n%d==0 and d*d>=n); print(f'{c}x{n//c}')")
    ratio=$(python3 -c "print(f'{$expanded / $w_expanded:.2f}')")
    printf '| %d | %s | %d | %d | %d | %s | %d | %s | %s |\n' "$n" "$grid" "$created" "$expanded" \
        $((expanded - w_expanded)) "$ratio" "$most" "$seconds" "$same"
    [ -z "$per_tile" ] && per_tile="$n"$'\n'"$rows"
done
echo
n=${per_tile%%$'\n'*}
echo "Tiles of the $n-tile grid:"
echo
printf '| tile | created | expanded | never expanded | regenerated | wall s |\n'
printf '| ---: | ---: | ---: | ---: | ---: | ---: |\n'
printf '%s' "${per_tile#*$'\n'}"
