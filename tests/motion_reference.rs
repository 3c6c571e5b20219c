//! Perspective motion against images from an independent path tracer
//! (`../shared/reference/`: Cycles, spheres moving in depth along straight segments).
//! Error is the RGB RMSE over the image; the limits sit above the noise of both sides at
//! these sample counts and far below the error of a wrong path (using only a motion
//! block's first and last keys leaves grid100 at 0.155).

mod common;
use common::*;

use exr::prelude::*;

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
    let r = read_first_flat_layer_from_file(dir.join("reference.exr")).expect("reference exr");
    let chan = |name: &str| -> Vec<f32> {
        let c = r
            .layer_data
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .expect("channel");
        c.sample_data.values_as_f32().collect()
    };
    let refs = [chan("R"), chan("G"), chan("B")];
    let img = &f.result.image.rgba;
    assert_eq!(img.len(), refs[0].len(), "image size");
    let se: f64 = img
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (0..3)
                .map(|c| (p[c] as f64 - refs[c][i] as f64).powi(2))
                .sum::<f64>()
        })
        .sum();
    (se / (3 * img.len()) as f64).sqrt()
}

#[test]
fn moving_spheres_match_the_path_traced_references() {
    let Some(shared) = shared_dir() else { return };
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
