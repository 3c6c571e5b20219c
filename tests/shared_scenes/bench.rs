//! The like-for-like bench scenes (`../shared/bench/`): the moving one draws the same image
//! on any thread count and through each of the moving hider's paths.

use std::path::Path;

use crate::common::render_ok;

pub fn the_moving_bench_is_the_same_for_any_threads_and_paths(shared: &Path) {
    let src = std::fs::read_to_string(shared.join("bench/spheres400-moving.rib")).expect("bench");
    let one = render_ok(&src, 1);
    // Most of its grids go through the sheared index: the comparison below covers it.
    assert!(one.result.counts.moving_frame_micropolygons > 100_000);
    assert!(
        one.result.image == render_ok(&src, 3).result.image,
        "3 threads differ from 1"
    );
    for paths in ["lean", "general"] {
        let narrowed = src.replace(
            "WorldBegin",
            &format!("Hider \"hidden\" \"motionpaths\" \"{paths}\"\nWorldBegin"),
        );
        let f = render_ok(&narrowed, 2);
        assert_eq!(f.result.counts.moving_frame_micropolygons, 0);
        assert!(
            one.result.image == f.result.image,
            "\"{paths}\" draws a different image"
        );
    }
}
