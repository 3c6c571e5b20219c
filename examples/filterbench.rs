//! Times the hider's filtering step alone (a profiling aid).
use streak::film::{Filter, IntFilter};
use streak::reyes::hider::Samples;
fn main() {
    for name in ["box", "gaussian"] {
        let w = if name == "box" { 1.0 } else { 2.0 };
        let f = Filter::from_name(name, w, w);
        let t = IntFilter::new(&f);
        let (rx, _) = f.radius_pixels();
        let mut s = Samples::new();
        s.reset(
            -rx,
            -rx,
            16 + 2 * rx,
            16 + 2 * rx,
            4,
            4,
            1,
            true,
            (0.0, 0.0),
        );
        let mut out = vec![[0.0f32; 4]; 256];
        let mut z = vec![0.0f32; 256];
        let n: u32 = std::env::var("N")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(2000);
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            s.filter_into(&t, 0, 16, 0, 16, &mut out, &mut z, 1e30);
        }
        let per = t0.elapsed().as_nanos() as f64 / n as f64;
        let samples = ((16 + 2 * rx) * (16 + 2 * rx) * 16) as f64;
        println!(
            "{name}: {:.1} us per bucket, {:.1} ns per sample",
            per / 1e3,
            per / samples
        );
    }
}
