//! Renders a scene and prints its RGB RMSE against a reference EXR (an accuracy aid).
use exr::prelude::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let scene = args
        .next()
        .expect("usage: rmse SCENE.rib REFERENCE.exr [samples]");
    let reference = args.next().expect("reference image");
    let samples = args.next();
    let mut src = std::fs::read_to_string(&scene).expect("scene");
    if let Some(n) = samples {
        src = src
            .lines()
            .map(|l| {
                if l.starts_with("PixelSamples") {
                    format!("PixelSamples {n} {n}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
    }
    let t = std::time::Instant::now();
    let (frames, d) = streak::session::render_rib(src.as_bytes(), &scene, 2);
    let secs = t.elapsed().as_secs_f64();
    assert_eq!(d.errors, 0);
    let img = &frames[0].result.image;
    let r = read_first_flat_layer_from_file(&reference).expect("reference exr");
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
    let (rr, gg, bb) = (chan("R"), chan("G"), chan("B"));
    let n = img.rgba.len();
    assert_eq!(n, rr.len(), "size mismatch");
    let mut se = 0.0f64;
    for i in 0..n {
        for (c, refc) in [(0, &rr), (1, &gg), (2, &bb)] {
            let d = img.rgba[i][c] as f64 - refc[i] as f64;
            se += d * d;
        }
    }
    println!(
        "{scene}: RMSE {:.4} in {secs:.2} s",
        (se / (3 * n) as f64).sqrt()
    );
}
