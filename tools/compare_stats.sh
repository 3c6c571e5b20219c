#!/usr/bin/env bash
# Renders the scenes tools/compare_images.sh renders, and a generated crowd in all three
# forms (DelayedReadArchive, RunProgram, and DynamicLoad, whose plugin builds its
# characters through the C API), with two streak binaries on one thread, and reports per
# scene whether the images are byte-identical and the --stats-json counts equal (times,
# memory and byte sizes left out). One thread, because with more the order buckets finish
# in moves a few counts (sample tests) from run to run, while the image does not move.
#
#   tools/compare_stats.sh OLD_STREAK NEW_STREAK [OUT_DIR]
#
# The crowd is `streak crowd --characters 300 --width 320 --height 180`, written by the
# new binary with the plugin from target/release. Needs python3.
set -euo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
out=$(realpath -m "${3:-target/compare-stats}")
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
# shellcheck source=tools/comparison_scenes.sh
. "$root/tools/comparison_scenes.sh"
crowd="$out/crowd"
rm -rf "$crowd"
"$new" crowd --characters 300 --width 320 --height 180 --out "$crowd" \
    --plugin-dir "$root/target/release" > /dev/null
scenes+=("$crowd/crowd-dra.rib" "$crowd/crowd-runprogram.rib" "$crowd/crowd-dynamicload.rib")
export PATH="$root/target/release:$PATH"
status=0
for s in "${scenes[@]}"; do
    tag=$(echo "${s#"$root"/}" | tr '/.' '__')
    for which in old new; do
        bin=$old; [ "$which" = new ] && bin=$new
        rm -f "$out/$tag.$which.exr" "$out/$tag.$which.json"
        (cd "$(dirname "$s")" && "$bin" render "$(basename "$s")" --threads 1 \
            -o "$out/$tag.$which.exr" --stats-json "$out/$tag.$which.json" \
            > "$out/$tag.$which.log" 2>&1) || true
    done
    if [ ! -e "$out/$tag.old.exr" ] && [ ! -e "$out/$tag.new.exr" ]; then image=no-image
    elif cmp -s "$out/$tag.old.exr" "$out/$tag.new.exr"; then image=identical
    else image=DIFFERENT; status=1; fi
    stats=$(python3 - "$out/$tag.old.json" "$out/$tag.new.json" <<'PY'
import json, os, sys
def counts(p):
    if not os.path.exists(p):
        return None
    d = json.load(open(p))
    return {k: v for k, v in d.items() if k not in ("time_s", "peak_rss_bytes", "grid_bytes")}
a, b = counts(sys.argv[1]), counts(sys.argv[2])
print("no-stats" if a is None and b is None else "equal" if a == b else "DIFFERENT")
PY
)
    [ "$stats" = DIFFERENT ] && status=1
    printf '%-60s image %-10s stats %s\n' "${s#"$root"/}" "$image" "$stats"
done
exit $status
