//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use streak::session::{RenderedFrame, render_rib};

/// Renders RIB text; panics with the diagnostics if any error was reported.
pub fn render_ok(src: &str, threads: usize) -> RenderedFrame {
    let (mut frames, d) = render_rib(src.as_bytes(), "test.rib", threads);
    assert_eq!(
        d.errors,
        0,
        "errors: {:?}",
        d.items.iter().map(|x| x.to_string()).collect::<Vec<_>>()
    );
    assert_eq!(frames.len(), 1, "expected one frame");
    frames.remove(0)
}

pub fn alpha(f: &RenderedFrame) -> Vec<f32> {
    f.result.image.rgba.iter().map(|p| p[3]).collect()
}

/// Asserts that every channel of every pixel is finite.
pub fn assert_finite(f: &RenderedFrame) {
    for (i, p) in f.result.image.rgba.iter().enumerate() {
        assert!(p.iter().all(|v| v.is_finite()), "pixel {i} is {p:?}");
    }
    for z in &f.result.image.z {
        assert!(z.is_finite());
    }
}

/// Where the shared folder beside the checkout is (`../shared`). The tests that need it are
/// in `tests/shared_scenes`, which reports them as ignored when it is absent.
pub fn shared_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared")
}

/// Exact area of the intersection of two axis-aligned rectangles.
pub fn overlap(a: [f64; 4], b: [f64; 4]) -> f64 {
    let w = (a[1].min(b[1]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[2].max(b[2])).max(0.0);
    w * h
}

/// Per-pixel coverage of a sphere by brute-force ray casting on an n x n lattice per
/// pixel: an independent method from the renderer's dicing and sampling.
/// Perspective camera at the origin looking down +z, fov across the shorter side.
pub fn raycast_sphere(w: u32, h: u32, fov_deg: f64, c: [f64; 3], r: f64, n: u32) -> Vec<f64> {
    let aspect = w as f64 / h as f64;
    let t = (fov_deg.to_radians() / 2.0).tan();
    let (sw, sh) = if aspect >= 1.0 {
        (aspect * t, t)
    } else {
        (t, t / aspect)
    };
    let mut out = vec![0.0; (w * h) as usize];
    for py in 0..h {
        for px in 0..w {
            let mut hit = 0;
            for j in 0..n {
                for i in 0..n {
                    let x = (px as f64 + (i as f64 + 0.5) / n as f64) / w as f64;
                    let y = (py as f64 + (j as f64 + 0.5) / n as f64) / h as f64;
                    let d = [(2.0 * x - 1.0) * sw, (1.0 - 2.0 * y) * sh, 1.0];
                    // |o + s d - c|^2 = r^2 with o = 0.
                    let a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    let b = -2.0 * (d[0] * c[0] + d[1] * c[1] + d[2] * c[2]);
                    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - r * r;
                    if b * b - 4.0 * a * cc >= 0.0 {
                        hit += 1;
                    }
                }
            }
            out[(py * w + px) as usize] = hit as f64 / (n * n) as f64;
        }
    }
    out
}

/// Asserts that per-pixel alpha `a` matches the ray-cast coverage `reference`: a mean
/// absolute difference under 0.01 and a total area within 0.5%.
pub fn assert_matches_coverage(a: &[f32], reference: &[f64]) {
    let (mut diff, mut sa, mut sr) = (0.0, 0.0, 0.0);
    for (x, r) in a.iter().zip(reference) {
        diff += (*x as f64 - r).abs();
        sa += *x as f64;
        sr += r;
    }
    let mean = diff / a.len() as f64;
    assert!(mean < 0.01, "mean abs difference {mean}");
    assert!((sa - sr).abs() / sr < 0.005, "area {sa} vs {sr}");
}

/// The error diagnostics, as text.
pub fn errors(d: &streak::rib::Diagnostics) -> Vec<String> {
    d.items
        .iter()
        .filter(|x| x.severity == streak::rib::Severity::Error)
        .map(|x| x.to_string())
        .collect()
}

/// The `streak` binary, to be run in `dir` (add arguments and environment, then run it).
pub fn streak_in(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_streak"));
    c.current_dir(dir);
    c
}

/// Runs `streak` with `args` in `dir`.
pub fn streak(args: &[&str], dir: &Path) -> Output {
    streak_in(dir).args(args).output().unwrap()
}

/// Exact time-averaged coverage of the unit span `[p, p + 1]` by an interval
/// `[a0 + v t, a1 + v t]`, t uniform in [0, 1], integrated in closed form: the overlap is
/// piecewise linear in t, so Simpson's rule on its pieces is exact.
pub fn moving_overlap(p: f64, a0: f64, a1: f64, v: f64) -> f64 {
    let overlap = |t: f64| ((a1 + v * t).min(p + 1.0) - (a0 + v * t).max(p)).max(0.0);
    // The overlap bends where an end of the interval crosses an end of the span.
    let mut cuts = vec![0.0, 1.0];
    if v != 0.0 {
        for c in [p - a0, p + 1.0 - a0, p - a1, p + 1.0 - a1] {
            let t = c / v;
            if t > 0.0 && t < 1.0 {
                cuts.push(t);
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2)
        .map(|w| {
            (w[1] - w[0]) * (overlap(w[0]) + 4.0 * overlap(0.5 * (w[0] + w[1])) + overlap(w[1]))
                / 6.0
        })
        .sum()
}

/// A 64 by 16 orthographic frame, one unit a pixel with rows counted down, 8x8 samples,
/// box filter, constant surface: the motion tests' strip.
pub fn ortho_strip(shutter: &str, body: &str) -> String {
    format!(
        "Format 64 16 1\nProjection \"orthographic\"\nScreenWindow 0 64 -16 0\nPixelSamples 8 8\n\
         PixelFilter \"box\" 1 1\n{shutter}\nTranslate 0 0 5\nScale 1 -1 1\nWorldBegin\n\
         Surface \"constant\"\n{body}\nWorldEnd\n"
    )
}

/// The mean coverage of rows 5..11 (inside the test squares' height) per column.
pub fn column_means(a: &[f32]) -> Vec<f64> {
    (0..64)
        .map(|x| (5..11).map(|y| a[y * 64 + x] as f64).sum::<f64>() / 6.0)
        .collect()
}

/// The largest and the mean per-pixel difference (the largest over the four channels)
/// between two frames' images of the same size.
pub fn image_difference(a: &RenderedFrame, b: &RenderedFrame) -> (f32, f32) {
    let (pa, pb) = (&a.result.image.rgba, &b.result.image.rgba);
    assert_eq!(pa.len(), pb.len(), "image sizes differ");
    let (mut worst, mut sum) = (0.0f32, 0.0f32);
    for (p, q) in pa.iter().zip(pb) {
        let d = (0..4).map(|k| (p[k] - q[k]).abs()).fold(0.0, f32::max);
        worst = worst.max(d);
        sum += d;
    }
    (worst, sum / pa.len().max(1) as f32)
}

/// Compiles C `source` into `dir/name.so` as a plugin author would: `cc -shared -fPIC
/// -Wall -Werror`, the extra `flags`, and `-I include` for `ri.h`. Panics with the
/// compiler's messages if it fails.
pub fn compile_plugin(
    dir: &Path,
    name: &str,
    source: &str,
    include: &Path,
    flags: &[&str],
) -> PathBuf {
    let c = dir.join(format!("{name}.c"));
    std::fs::write(&c, source).unwrap();
    let so = dir.join(format!("{name}.so"));
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-Wall", "-Werror"])
        .args(flags)
        .arg("-I")
        .arg(include)
        .arg(&c)
        .arg("-o")
        .arg(&so)
        .output()
        .expect("a C compiler (cc)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    so
}
