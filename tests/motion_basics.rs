//! Moving micropolygons, checked against exact time-averaged coverage. (The full motion
//! capability is its own issue; this guards the per-key camera-space grids it builds on.)

mod common;
use common::*;

/// Exact time-averaged coverage of pixel column `px` (width 1) by an interval
/// `[x0 + v t, x1 + v t]`, t uniform in [0, 1].
fn moving_interval_coverage(px: f64, x0: f64, x1: f64, v: f64) -> f64 {
    let n = 20_000;
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            let (a, b) = (x0 + v * t, x1 + v * t);
            (b.min(px + 1.0) - a.max(px)).max(0.0)
        })
        .sum::<f64>()
        / n as f64
}

#[test]
fn a_square_moving_at_constant_speed_has_the_exact_time_averaged_coverage() {
    let src = "Format 64 16 1\nProjection \"orthographic\"\nScreenWindow 0 64 -16 0\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        Translate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\n\
        MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 30 0 0\nMotionEnd\n\
        Polygon \"P\" [10 4 0  20 4 0  20 12 0  10 12 0]\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let mut total = 0.0;
    for x in 0..64 {
        let want = moving_interval_coverage(x as f64, 10.0, 20.0, 30.0);
        // Rows 5..11 are fully inside the square vertically.
        let got: f64 = (5..11).map(|y| a[y * 64 + x] as f64).sum::<f64>() / 6.0;
        assert!((got - want).abs() < 0.06, "column {x}: {got} vs {want}");
        total += (0..16).map(|y| a[y * 64 + x] as f64).sum::<f64>();
    }
    // Energy: the square's area (80) is unchanged by motion while it stays in frame.
    assert!((total - 80.0).abs() < 1.0, "total coverage {total}");
}

#[test]
fn three_turns_in_one_shutter_keep_their_energy() {
    // A disk of radius 1 at distance 3 from the view axis turns three times about it within
    // the shutter. Orthographic: its time-averaged coverage sums to its area, pi, wherever
    // the bound or the bucket walk could lose part of the ring it sweeps.
    let src = "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -5 5 -5 5\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        Translate 0 0 5\nWorldBegin\nSurface \"constant\"\n\
        MotionBegin [0 1]\nRotate 0 0 0 1\nRotate 1080 0 0 1\nMotionEnd\n\
        Translate 3 0 0\nDisk 0 1 360\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let px_area = (10.0f64 / 64.0).powi(2);
    let total: f64 = alpha(&f).iter().map(|&a| a as f64).sum::<f64>() * px_area;
    assert!(
        (total - std::f64::consts::PI).abs() < 0.03 * std::f64::consts::PI,
        "swept area {total}"
    );
    // A point on the ring's centre line (radius 3) is inside the disk while the disk's
    // centre is within 2 asin(1/6) of it in angle: that fraction of every turn.
    let a = alpha(&f);
    let want = 2.0 * 2.0 * (1.0f64 / 6.0).asin() / (2.0 * std::f64::consts::PI);
    for k in 0..16 {
        let ang = k as f64 / 16.0 * std::f64::consts::TAU;
        let (x, y) = (3.0 * ang.cos(), 3.0 * ang.sin());
        let (px, py) = (
            ((x + 5.0) / 10.0 * 64.0) as usize,
            ((5.0 - y) / 10.0 * 64.0) as usize,
        );
        let got = a[py * 64 + px] as f64;
        assert!(
            (got - want).abs() < 0.04,
            "ring pixel at {ang:.2} rad: {got} vs {want}"
        );
    }
}
