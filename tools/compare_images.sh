#!/usr/bin/env bash
# Renders the bundled scenes, the crowd, the shared bench and reference scenes with two
# streak binaries and reports, per scene, whether the images are byte-identical and each
# binary's wall time (one run each, side by side, so a shared machine moves both alike).
#
#   tools/compare_images.sh OLD_STREAK NEW_STREAK [OUT_DIR]
#
# Scenes are rendered to EXR with -o, from the scene's own folder so that relative
# archives and helpers resolve as they do for a user.
set -euo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
out=$(realpath -m "${3:-target/compare-images}")
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
# shellcheck source=tools/comparison_scenes.sh
. "$root/tools/comparison_scenes.sh"
export PATH="$root/target/release:$PATH"
status=0
for s in "${scenes[@]}"; do
    tag=$(echo "${s#"$root"/}" | tr '/.' '__')
    rm -f "$out/$tag".*.exr
    for which in old new; do
        bin=$old; [ "$which" = new ] && bin=$new
        start=$(date +%s.%N)
        (cd "$(dirname "$s")" && "$bin" render "$(basename "$s")" -o "$out/$tag.$which.exr" \
            > "$out/$tag.$which.log" 2>&1) || true
        end=$(date +%s.%N)
        printf -v "t_$which" '%.2f' "$(echo "$end - $start" | bc)"
    done
    if [ ! -e "$out/$tag.old.exr" ] && [ ! -e "$out/$tag.new.exr" ]; then same=no-image
    elif cmp -s "$out/$tag.old.exr" "$out/$tag.new.exr"; then same=identical
    else same=DIFFERENT; status=1; fi
    printf '%-60s %-10s old %6ss new %6ss\n' "${s#"$root"/}" "$same" "$t_old" "$t_new"
done
exit $status
