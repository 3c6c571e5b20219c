//! Renders a scene and prints its RGB RMSE against a reference EXR (an accuracy aid).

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
    let e = streak::internals::output::rgb_rmse(&frames[0].result.image, reference.as_ref())
        .unwrap_or_else(|e| panic!("{e}"));
    println!("{scene}: RMSE {e:.4} in {secs:.2} s");
}
