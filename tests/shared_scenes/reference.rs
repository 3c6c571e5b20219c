//! Perspective motion against images from an independent path tracer
//! (`../shared/reference/`: Cycles, spheres moving in depth along straight segments).
//! Error is the RGB RMSE over the image; the limits sit above the noise of both sides at
//! these sample counts and far below the error of a wrong path (using only a motion
//! block's first and last keys leaves grid100 at 0.155).

use std::path::Path;

use crate::common::{assert_finite, render_ok};

/// Renders `scene` with `PixelSamples n n` and returns its RGB RMSE against `reference`.
fn rmse(dir: &std::path::Path, n: u32) -> f64 {
    let path = dir.join("scene.rib");
    let src: String = std::fs::read_to_string(&path)
        .expect("scene")
        .lines()
        .map(|l| {
            if l.starts_with("PixelSamples") {
                format!("PixelSamples {n} {n}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let f = render_ok(&src, 2);
    assert_finite(&f);
    streak::internals::output::rgb_rmse(&f.result.image, &dir.join("reference.exr"))
        .expect("reference")
}

pub fn moving_spheres_match_the_path_traced_references(shared: &Path) {
    // (scene, samples a side, limit); measured 0.0026, 0.0022 and 0.0165 (docs/performance.md).
    for (name, n, limit) in [
        ("linear", 8, 0.004),
        ("vee", 8, 0.004),
        ("grid100", 4, 0.02),
    ] {
        let e = rmse(&shared.join("reference").join(name), n);
        eprintln!("{name} at {n}x{n}: RMSE {e:.4}");
        assert!(e < limit, "{name}: RMSE {e} above {limit}");
    }
}
