# The scenes two builds are compared on (sourced by tools/compare_images.sh and
# tools/compare_stats.sh): the bundled scenes, the bench scenes, the crowd, and where
# ../shared is present its bench and reference scenes and the real exporters' files
# (those that fail, for a child archive or a missing plugin, fail alike with both builds
# and compare as two missing images). Sets the array `scenes`; needs `root`.
scenes=("$root"/scenes/*.rib "$root"/scenes/bench/*.rib "$root"/scenes/crowd/crowd-dra.rib
        "$root"/scenes/crowd/crowd-runprogram.rib)
if [ -d "$root/../shared" ]; then
    scenes+=("$root/../shared"/bench/*.rib "$root/../shared"/reference/*/scene.rib)
    while IFS= read -r f; do scenes+=("$f"); done \
        < <(find "$root/../shared/scenes-external" -name '*.rib' | sort)
else
    echo "SKIPPED: ../shared is not present; comparing the bundled scenes only"
fi
