//! The motion issue's hard cases, each against an exact time-averaged coverage or a
//! clear error: motion across the whole frame, 64 segments at uneven times, a shutter of
//! 1e-6, a polygon that collapses to a line at one key, NaN or infinite keys, the arc a
//! turning bar sweeps, a square rushing at the eye, and the noise of a streak, which must
//! have no structure.
//! (Flying through the eye plane and three turns in one shutter are in `stability.rs`
//! and `motion_basics.rs`.)

use crate::common::*;

const SQUARE: &str = "Polygon \"P\" [0 4 0  8 4 0  8 12 0  0 12 0]";

#[test]
fn motion_across_the_whole_frame_in_one_shutter() {
    // From wholly left of the frame to wholly right of it: 8 units wide, 84 travelled.
    let src = ortho_strip(
        "Shutter 0 1",
        &format!("MotionBegin [0 1]\nTranslate -10 0 0\nTranslate 74 0 0\nMotionEnd\n{SQUARE}"),
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let got = column_means(&a);
    let mut expected = 0.0;
    for (x, g) in got.iter().enumerate() {
        let want = moving_overlap(x as f64, -10.0, -2.0, 84.0);
        assert!((g - want).abs() < 0.03, "column {x}: {g} vs {want}");
        expected += 8.0 * want;
    }
    // Energy: the time-averaged area in frame, summed over every pixel. Each pixel's 64
    // samples see the square in 6 or 7 of their time strata, which leaves the sum a
    // standard deviation of about 0.2% (7 samples in 3121): 1.5% still tells a 5% error.
    let total: f64 = a.iter().map(|&v| v as f64).sum();
    assert!(
        (total / expected - 1.0).abs() < 0.015,
        "{total} vs {expected}"
    );
}

#[test]
fn sixty_four_segments_at_uneven_times_keep_their_exact_coverage() {
    // 65 keys at times bunched towards the shutter's start: out to the right over the
    // first quarter of the shutter, back over the rest, with a wobble on the way.
    let times: Vec<f64> = (0..=64).map(|k| (k as f64 / 64.0).powi(2)).collect();
    let xs: Vec<f64> = (0..=64)
        .map(|k| {
            let k = k as f64;
            let path = if k <= 32.0 {
                1.5 * k
            } else {
                48.0 - (k - 32.0)
            };
            path + 2.0 * (k * 1.3).sin()
        })
        .collect();
    let keys: String = xs.iter().map(|x| format!("Translate {x} 0 0\n")).collect();
    let list: Vec<String> = times.iter().map(|t| t.to_string()).collect();
    let src = ortho_strip(
        "Shutter 0 1",
        &format!(
            "MotionBegin [{}]\n{keys}MotionEnd\n{SQUARE}",
            list.join(" ")
        ),
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert!(f.result.counts.motion_keys >= 65 * f.result.counts.moving_grids);
    let got = column_means(&alpha(&f));
    for (x, g) in got.iter().enumerate() {
        let want: f64 = (0..64)
            .map(|s| {
                let (x0, x1) = (xs[s], xs[s + 1]);
                (times[s + 1] - times[s]) * moving_overlap(x as f64, x0, x0 + 8.0, x1 - x0)
            })
            .sum();
        assert!((g - want).abs() < 0.04, "column {x}: {g} vs {want}");
    }
}

#[test]
fn a_shutter_of_1e_6_sees_the_object_still() {
    // Keys a unit of time apart move the square 40 pixels; a shutter 1e-6 long sees it
    // move 4e-5 of a pixel, sharp where it is then. The same far from time zero, where a
    // single-precision time cannot tell the shutter's ends apart.
    for (shutter, keys, at) in [
        ("Shutter 0.5 0.500001", "[0 1]", 20.0),
        ("Shutter 1000.25 1000.250001", "[1000 1001]", 10.0),
    ] {
        let src = ortho_strip(
            shutter,
            &format!("MotionBegin {keys}\nTranslate 0 0 0\nTranslate 40 0 0\nMotionEnd\n{SQUARE}"),
        );
        let f = render_ok(&src, 2);
        assert_finite(&f);
        let got = column_means(&alpha(&f));
        for (x, g) in got.iter().enumerate() {
            let want = moving_overlap(x as f64, at, at + 8.0, 0.0);
            assert!(
                (g - want).abs() < 1e-3,
                "{shutter}: column {x}: {g} vs {want}"
            );
        }
    }
}

#[test]
fn a_polygon_collapsing_to_a_line_at_one_key_shrinks_linearly() {
    // The top edge (y = 12) comes down onto the bottom edge (y = 4): at the second key the
    // polygon is a line. Row y is covered while the top edge is below it by the overlap
    // of [4, 12 - 8 t] with [y, y + 1].
    let body = "MotionBegin [0 1]\n\
        Polygon \"P\" [10 4 0  20 4 0  20 12 0  10 12 0]\n\
        Polygon \"P\" [10 4 0  20 4 0  20 4 0  10 4 0]\nMotionEnd";
    let f = render_ok(&ortho_strip("Shutter 0 1", body), 2);
    assert_finite(&f);
    let a = alpha(&f);
    let mut total = 0.0;
    for y in 0..16 {
        // The span [4, 12 - 8t] is [-4, 12 - 8t], which moves rigidly, less its part
        // [-4, 4] below the pinned bottom edge, which stands still.
        let want = moving_overlap(y as f64, 4.0 - 8.0, 12.0, -8.0)
            - moving_overlap(y as f64, 4.0 - 8.0, 4.0, 0.0);
        let got: f64 = (11..19).map(|x| a[y * 64 + x] as f64).sum::<f64>() / 8.0;
        assert!((got - want).abs() < 0.04, "row {y}: {got} vs {want}");
        total += (0..64).map(|x| a[y * 64 + x] as f64).sum::<f64>();
    }
    // Energy: the mean area, half of 80.
    assert!((total - 40.0).abs() < 0.5, "total {total}");
}

#[test]
fn nan_or_infinite_motion_keys_are_errors_at_their_request() {
    // The lexer cannot write NaN; the C API and procedurals can.
    use streak::rib::{Arg, Diagnostics, Kind, Loc, Request, RiHandler};
    let mut d = Diagnostics::new();
    let mut prims = usize::MAX;
    {
        let mut ctx =
            streak::internals::ri::Context::new(Box::new(|scene, _| prims = scene.prims.len()));
        let at = |line| Loc::new("api".into(), line, 1);
        let req = |kind, line, args| Request::new(kind, at(line), args, Default::default());
        ctx.request(req(Kind::WorldBegin, 1, vec![]), &mut d);
        ctx.request(
            req(Kind::MotionBegin, 2, vec![Arg::Floats(vec![0.0, 1.0])]),
            &mut d,
        );
        ctx.request(
            req(Kind::Translate, 3, vec![Arg::Floats(vec![0.0, 0.0, 0.0])]),
            &mut d,
        );
        ctx.request(
            req(
                Kind::Translate,
                4,
                vec![Arg::Floats(vec![f64::INFINITY, 0.0, 0.0])],
            ),
            &mut d,
        );
        ctx.request(req(Kind::MotionEnd, 5, vec![]), &mut d);
        ctx.request(
            req(Kind::MotionBegin, 6, vec![Arg::Floats(vec![0.0, f64::NAN])]),
            &mut d,
        );
        ctx.request(req(Kind::MotionEnd, 7, vec![]), &mut d);
        ctx.request(
            req(
                Kind::Sphere,
                8,
                vec![Arg::Floats(vec![1.0, -1.0, 1.0, 360.0])],
            ),
            &mut d,
        );
        ctx.request(req(Kind::WorldEnd, 9, vec![]), &mut d);
    }
    let m: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert!(
        m.iter().any(|e| e.starts_with("api:4:1: error: Translate")),
        "{m:?}"
    );
    assert!(
        m.iter()
            .any(|e| e.starts_with("api:6:1: error: MotionBegin")),
        "{m:?}"
    );
    // The sphere after the bad blocks still renders, unmoved.
    assert_eq!(prims, 1, "{m:?}");
}

#[test]
fn a_turning_bar_sweeps_its_exact_arc() {
    // A bar from radius 2 to 7, half a unit wide, turns from -45 to +45 degrees about the
    // view axis (symmetric, so the sense of the turn does not matter). Orthographic, four
    // pixels a unit. The expected image integrates, for points spread over each pixel,
    // the fraction of the shutter the bar covers them.
    let src = "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -8 8 -8 8\n\
        PixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\nTranslate 0 0 5\nWorldBegin\n\
        Surface \"constant\"\nMotionBegin [0 1]\nRotate -45 0 0 1\nRotate 45 0 0 1\nMotionEnd\n\
        Polygon \"P\" [2 -0.25 0  7 -0.25 0  7 0.25 0  2 0.25 0]\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let covered = |x: f64, y: f64| {
        let steps = 360;
        (0..steps)
            .filter(|&i| {
                let ang = (-45.0 + 90.0 * (i as f64 + 0.5) / steps as f64).to_radians();
                // The point in the bar's own frame.
                let (u, v) = (
                    x * ang.cos() + y * ang.sin(),
                    -x * ang.sin() + y * ang.cos(),
                );
                (2.0..=7.0).contains(&u) && v.abs() <= 0.25
            })
            .count() as f64
            / steps as f64
    };
    let (mut got_sum, mut want_sum) = ([0.0f64; 9], [0.0f64; 9]);
    for py in 0..64 {
        for px in 0..64 {
            let n = 6;
            let mut want = 0.0;
            for j in 0..n {
                for i in 0..n {
                    let x = -8.0 + (px as f64 + (i as f64 + 0.5) / n as f64) / 4.0;
                    let y = 8.0 - (py as f64 + (j as f64 + 0.5) / n as f64) / 4.0;
                    want += covered(x, y);
                }
            }
            want /= (n * n) as f64;
            let got = a[py * 64 + px] as f64;
            assert!(
                (got - want).abs() < 0.12,
                "pixel {px},{py}: {got} vs {want}"
            );
            // Sums over 10-degree sectors of the sweep (and beyond its ends).
            let (x, y) = (
                -8.0 + (px as f64 + 0.5) / 4.0,
                8.0 - (py as f64 + 0.5) / 4.0,
            );
            let sector = ((y.atan2(x).to_degrees() + 45.0) / 10.0)
                .floor()
                .clamp(0.0, 8.0);
            got_sum[sector as usize] += got;
            want_sum[sector as usize] += want;
        }
    }
    for (k, (g, w)) in got_sum.iter().zip(&want_sum).enumerate() {
        assert!((g - w).abs() < 0.03 * w + 0.2, "sector {k}: {g} vs {w}");
    }
    // Energy: the bar's area, 2.5 square units, is 40 pixels.
    let total: f64 = a.iter().map(|&v| v as f64).sum();
    assert!((total - 40.0).abs() < 0.5, "total {total}");
}

#[test]
fn a_horizontal_streak_has_no_row_or_column_structure_in_its_noise() {
    // A 60-unit square travels 240 units: every pixel of the frame is covered for exactly a
    // quarter of the shutter, so the image is 0.25 plus sampling noise. Noise shared along
    // columns or rows (time patterns repeating down a column, say) would make the column
    // or row means spread more than independent pixels allow, and banding would correlate
    // neighbours.
    let (w, h) = (128usize, 96usize);
    let src = format!(
        "Format {w} {h} 1\nProjection \"orthographic\"\nScreenWindow 0 {w} -{h} 0\nPixelSamples 2 2\n\
         PixelFilter \"box\" 1 1\nShutter 0 1\nTranslate 0 0 5\nScale 1 -1 1\nWorldBegin\n\
         Surface \"constant\"\nMotionBegin [0 1]\nTranslate -60 0 0\nTranslate 180 0 0\nMotionEnd\n\
         Polygon \"P\" [0 -1 0  60 -1 0  60 {y1} 0  0 {y1} 0]\nWorldEnd\n",
        y1 = h + 1
    );
    let f = render_ok(&src, 2);
    let a: Vec<f64> = alpha(&f).iter().map(|&v| v as f64).collect();
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    assert!((mean - 0.25).abs() < 0.01, "mean coverage {mean}");
    let var = a.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / a.len() as f64;
    assert!(var > 0.0, "no noise at all: the test would see nothing");
    let spread = |means: Vec<f64>, per: usize| {
        let m = means.iter().sum::<f64>() / means.len() as f64;
        let v = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / means.len() as f64;
        // Independent pixels: each mean's variance is var / per.
        v / (var / per as f64)
    };
    let cols = spread(
        (0..w)
            .map(|x| (0..h).map(|y| a[y * w + x]).sum::<f64>() / h as f64)
            .collect(),
        h,
    );
    let rows = spread(
        (0..h)
            .map(|y| (0..w).map(|x| a[y * w + x]).sum::<f64>() / w as f64)
            .collect(),
        w,
    );
    assert!(
        cols < 2.0 && rows < 2.0,
        "column spread {cols}, row spread {rows}"
    );
    // Neighbours' noise: lag-one correlations along rows and down columns.
    let corr = |dx: usize, dy: usize| {
        let mut s = 0.0;
        let mut n = 0.0;
        for y in 0..h - dy {
            for x in 0..w - dx {
                s += (a[y * w + x] - mean) * (a[(y + dy) * w + x + dx] - mean);
                n += 1.0;
            }
        }
        s / n / var
    };
    let (cx, cy) = (corr(1, 0), corr(0, 1));
    assert!(
        cx.abs() < 0.1 && cy.abs() < 0.1,
        "neighbour correlations {cx}, {cy}"
    );
}

#[test]
fn a_moving_camera_blurs_the_scene_and_instances_move_with_their_block() {
    // A camera sliding 30 units right sees a still square slide 30 units left; an object
    // instance under a motion block moves with it. Both against the closed form.
    let camera = "Format 64 16 1\nProjection \"orthographic\"\nScreenWindow 0 64 -16 0\n\
        PixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        MotionBegin [0 1]\nTranslate 0 0 0\nTranslate -30 0 0\nMotionEnd\n\
        Translate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\nTranslate 40 0 0\n\
        Polygon \"P\" [0 4 0  8 4 0  8 12 0  0 12 0]\nWorldEnd\n";
    let instance = ortho_strip(
        "Shutter 0 1",
        &format!(
            "ObjectBegin \"sq\"\n{SQUARE}\nObjectEnd\n\
             MotionBegin [0 1]\nTranslate 10 0 0\nTranslate 40 0 0\nMotionEnd\nObjectInstance \"sq\""
        ),
    );
    for (src, start, travel) in [(camera.to_string(), 40.0, -30.0), (instance, 10.0, 30.0)] {
        let f = render_ok(&src, 2);
        assert_finite(&f);
        assert!(f.result.counts.moving_grids > 0);
        for (x, g) in column_means(&alpha(&f)).iter().enumerate() {
            let want = moving_overlap(x as f64, start, start + 8.0, travel);
            assert!(
                (g - want).abs() < 0.04,
                "start {start}: column {x}: {g} vs {want}"
            );
        }
    }
}

/// A 32 by 24 perspective view of a unit sphere 8 units ahead, the camera turned by
/// `camera` (RIB before the translation that sets the sphere's distance).
fn panned(samples: u32, camera: &str) -> Vec<f64> {
    let src = format!(
        "Format 32 24 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples {samples} {samples}\n\
         PixelFilter \"box\" 1 1\nShutter 0 1\n{camera}\nTranslate 0 0 8\nWorldBegin\n\
         Surface \"constant\"\nSphere 1 -1 1 360\nWorldEnd\n"
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    alpha(&f).iter().map(|&a| a as f64).collect()
}

#[test]
fn a_panning_camera_matches_the_average_of_still_frames() {
    // A quarter-turn whip pan, and three whole turns. Turning the camera turns the sphere
    // round the eye: it ends beside the eye (a quarter turn) or passes behind it (whole
    // turns), where its bound over the shutter reaches the eye plane. Neither may cost
    // more than a still frame by much, nor lose the sphere while it is in view. The
    // reference averages still frames at angles spread evenly over the sweep (over one
    // turn for the whole turns: the sphere is in view within 33 degrees of straight ahead,
    // and the rest of the turn is empty).
    let quarter = panned(
        16,
        "MotionBegin [0 1]\nRotate 0 0 1 0\nRotate 90 0 1 0\nMotionEnd",
    );
    let turns = panned(
        16,
        "MotionBegin [0 1]\nRotate 0 0 1 0\nRotate 1080 0 1 0\nMotionEnd",
    );
    let still = |deg: f64| panned(4, &format!("Rotate {deg} 0 1 0"));
    let mean = |angles: Vec<f64>, over: usize| {
        let mut sum = vec![0.0; 32 * 24];
        for a in angles {
            for (s, v) in sum.iter_mut().zip(still(a)) {
                *s += v;
            }
        }
        sum.iter().map(|s| s / over as f64).collect::<Vec<f64>>()
    };
    let quarter_ref = mean((0..180).map(|k| (k as f64 + 0.5) * 0.5).collect(), 180);
    let turn_ref = mean(
        (0..160).map(|k| -40.0 + (k as f64 + 0.5) * 0.5).collect(),
        720,
    );
    for (name, got, want) in [
        ("quarter", &quarter, &quarter_ref),
        ("turns", &turns, &turn_ref),
    ] {
        let (g, w): (f64, f64) = (got.iter().sum(), want.iter().sum());
        assert!(w > 1.0, "{name}: the reference sees the sphere ({w})");
        assert!((g / w - 1.0).abs() < 0.02, "{name}: energy {g} vs {w}");
        let rmse = (got
            .iter()
            .zip(want)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / got.len() as f64)
            .sqrt();
        assert!(rmse < 0.01, "{name}: RMSE {rmse}");
    }
}

/// Pixels of `f` short of full coverage, as (x, y, alpha).
fn uncovered(f: &streak::session::RenderedFrame) -> Vec<(usize, usize, f32)> {
    let w = f.result.image.width as usize;
    alpha(f)
        .iter()
        .enumerate()
        .filter(|&(_, &a)| a < 1.0 - 1e-6)
        .map(|(i, &a)| (i % w, i / w, a))
        .collect()
}

#[test]
fn a_camera_panning_inside_a_sphere_sees_it_everywhere() {
    // Whip pans from the centre of a sphere: at every time the sphere fills the view, so
    // every sample must hit it. Each piece's bound over the shutter sweeps round the eye
    // and reaches every bucket; pieces reach only the buckets their bounds over the
    // shutter's intervals meet, so no bucket spends its node budget before reaching what
    // it sees. Under the pan a micropolygon's later key segments are thousands of pixels
    // from its first key; edge functions taken relative to each micropolygon's first
    // corner there lost about one sample in a hundred, more with finer dicing.
    for (angle, samples, rate) in [(150, 1, 1.0), (90, 3, 1.0), (90, 3, 0.25), (45, 3, 4.0)] {
        let src = format!(
            "Format 160 120 1\nPixelSamples {samples} {samples}\nPixelFilter \"box\" 1 1\n\
             ShadingRate {rate}\nProjection \"perspective\" \"fov\" [40]\nShutter 0 1\n\
             MotionBegin [0 1] Rotate 0 0 1 0 Rotate {angle} 0 1 0 MotionEnd\n\
             WorldBegin\nSurface \"constant\"\nSphere 10 -10 10 360\nWorldEnd\n"
        );
        let f = render_ok(&src, 2);
        assert_finite(&f);
        assert_eq!(f.result.counts.budget_skipped, 0);
        let short = uncovered(&f);
        assert!(
            short.is_empty(),
            "{angle} degrees, {samples}x{samples}, rate {rate}: {} pixels short, first {:?}",
            short.len(),
            &short[..short.len().min(5)]
        );
    }
}

/// A wall at depth 10 far wider than the view, seen by a camera moving `to` (x, y) over
/// the shutter, at `(w, h)` pixels, `samples` a side, ShadingRate `rate`, through the
/// moving hider's `paths`.
fn wall_slide((w, h): (u32, u32), samples: u32, rate: f64, paths: &str, to: (f64, f64)) -> String {
    format!(
        "Format {w} {h} 1\nPixelSamples {samples} {samples}\nPixelFilter \"box\" 1 1\n\
         ShadingRate {rate}\nHider \"hidden\" \"string motionpaths\" \"{paths}\"\n\
         Projection \"perspective\" \"fov\" [40]\nShutter 0 1\n\
         MotionBegin [0 1] Translate 0 0 0 Translate {} {} 0 MotionEnd\n\
         WorldBegin\nSurface \"constant\"\n\
         Polygon \"P\" [-20000 -20000 10  20000 -20000 10  20000 20000 10  -20000 20000 10]\n\
         WorldEnd\n",
        to.0, to.1
    )
}

#[test]
fn a_fast_camera_slide_before_a_wall_sees_it_everywhere() {
    // Two keys, the wall crossing the frame a hundred times over in the shutter (16,500
    // pixels at its depth): every sample is on the wall at its time. Boxes lerped from
    // coordinates that large are grown for their rounding, and edge functions are taken
    // near the samples, not where each micropolygon started. A micropolygon that ends the
    // shutter near the samples is boxed between a key box thousands of pixels away and one
    // near them, and the box at a sample's time is lerped in the far one's coordinates: its
    // hair must be that key's, or samples a ten-thousandth of a pixel inside an edge late
    // in the shutter are dropped before the edge test. Each case below but the first lost
    // one to three samples that way, on every path.
    let every = &["all", "lean", "general"][..];
    let cases = [
        ((160, 120), 1.0, 3, &["all"][..]),
        ((80, 60), 1.0, 4, every),
        ((80, 60), 1.0, 6, every),
        ((160, 120), 4.0, 4, every),
        ((160, 120), 4.0, 6, every),
    ];
    for ((w, h), rate, samples, paths) in cases {
        for paths in paths {
            let src = wall_slide((w, h), samples, rate, paths, (1000.0, 0.0));
            let f = render_ok(&src, 2);
            let short = uncovered(&f);
            assert!(
                short.is_empty(),
                "{w}x{h}, rate {rate}, {samples}x{samples}, paths {paths}: {} pixels short: {:?}",
                short.len(),
                &short[..short.len().min(5)]
            );
        }
    }
}

#[test]
fn a_fast_diagonal_slide_before_a_wall_sees_it_everywhere() {
    // The wall crosses 2,200 by 1,650 pixels in the shutter, diagonally. Each piece's
    // rectangle over the shutter holds the whole frame, but its path crosses a band a few
    // buckets wide: pieces reach only the buckets their sweep does. Bucketed by their
    // rectangles, every bucket diced every piece and ran out of its node budget, and the
    // frame came out nearly empty, with a warning.
    let src = wall_slide((160, 120), 3, 1.0, "all", (100.0, -75.0));
    let f = render_ok(&src, 2);
    assert_eq!(f.result.counts.budget_skipped, 0);
    let short = uncovered(&f);
    assert!(
        short.is_empty(),
        "{} pixels short: {:?}",
        short.len(),
        &short[..short.len().min(5)]
    );
}

#[test]
fn a_square_swept_diagonally_keeps_its_coverage() {
    // A square 8 pixels wide moving 60 by 45 pixels in the shutter, in frame throughout:
    // its swept rectangle is far larger than itself, so buckets are given it by its sweep.
    // Whatever it covers at each time is in the image, so the frame's total coverage is
    // its area (energy), spread along the diagonal only: nothing off the path.
    let src = "Format 128 96 1\nPixelSamples 6 6\nPixelFilter \"box\" 1 1\n\
               Projection \"orthographic\"\nScreenWindow 0 128 0 96\nShutter 0 1\n\
               WorldBegin\nSurface \"constant\"\n\
               MotionBegin [0 1] Translate 20 20 5 Translate 80 65 5 MotionEnd\n\
               Polygon \"P\" [0 0 0  8 0 0  8 8 0  0 8 0]\nWorldEnd\n";
    let f = render_ok(src, 2);
    let a = alpha(&f);
    let (w, h) = (128usize, 96usize);
    let total: f64 = a.iter().map(|&v| v as f64).sum();
    assert!((total / 64.0 - 1.0).abs() < 0.02, "coverage {total} vs 64");
    // Raster y runs down: the square's corner goes from (20, 76) to (80, 31), and every
    // covered pixel is within the square's reach of that path.
    for y in 0..h {
        for x in 0..w {
            if a[y * w + x] == 0.0 {
                continue;
            }
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let on_path = (0..=200).any(|k| {
                let t = k as f64 / 200.0;
                let (cx, cy) = (20.0 + 60.0 * t, 76.0 - 45.0 * t);
                px >= cx - 1.0 && px <= cx + 9.0 && py <= cy + 1.0 && py >= cy - 9.0
            });
            assert!(on_path, "pixel ({x}, {y}) covered off the square's path");
        }
    }
}

#[test]
fn turns_too_fast_for_sub_keys_blur_a_ring_with_a_warning() {
    // A million degrees in one shutter would need 33,000 sub-keys of 30 degrees, and a grid
    // keeps at most 256 a segment. Such a Rotate is rendered as 20 or 21 turns with the same
    // fraction of a turn (280 degrees here), said once at its key: its disk of radius 1 at
    // distance 3 blurs into a ring whose centre line is covered for the same share of time
    // as under whole turns, 2 asin(1/6) / pi, less the fraction's weight (at most 1/20).
    let spin = |motion: &str| {
        format!(
            "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -5 5 -5 5\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
             Translate 0 0 5\nWorldBegin\nSurface \"constant\"\n{motion}Translate 3 0 0\nDisk 0 1 360\nWorldEnd\n"
        )
    };
    let render = |motion: &str| {
        let (frames, d) = streak::session::render_rib(spin(motion).as_bytes(), "spin.rib", 2);
        assert_eq!(d.errors, 0);
        let f = frames.into_iter().next().expect("a frame");
        assert_finite(&f);
        // The session's diagnostics hold those of reading the scene and of rendering it.
        let said: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
        (f, said)
    };
    let (f, said) = render("MotionBegin [0 1]\nRotate 0 0 0 1\nRotate 1e6 0 0 1\nMotionEnd\n");
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].starts_with("spin.rib:12:") && said[0].contains("7480.0"),
        "{}",
        said[0]
    );
    // Each pixel's expected alpha under whole turns: the share of time a point at radius r
    // from the axis spends inside the disk, acos((r^2 + 8) / 6r) / pi, averaged over the
    // pixel. The pixels of the ring's centre band (centres within half a pixel of radius
    // 3) are checked together: with 64 samples one pixel's alpha has a spread of about
    // 0.03 (the sample times fall at random within each turn), so the band's mean is held
    // to the fraction's weight plus three spreads of a mean of that many pixels, and each
    // pixel only to a bound a gap or a doubled stretch would still break.
    let a = alpha(&f);
    let want = 2.0 * 2.0 * (1.0f64 / 6.0).asin() / (2.0 * std::f64::consts::PI);
    let share = |r: f64| ((r * r + 8.0) / (6.0 * r)).clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
    let px = 10.0 / 64.0;
    let world = |p: f64| p * px - 5.0;
    let (mut sum_got, mut sum_want, mut n) = (0.0, 0.0, 0usize);
    for py in 0..64 {
        for pxi in 0..64 {
            let (cx, cy) = (world(pxi as f64 + 0.5), -world(py as f64 + 0.5));
            if (cx.hypot(cy) - 3.0).abs() > 0.5 * px {
                continue;
            }
            let expected: f64 = (0..16 * 16)
                .map(|k| {
                    let (i, j) = ((k % 16) as f64 + 0.5, (k / 16) as f64 + 0.5);
                    share(world(pxi as f64 + i / 16.0).hypot(world(py as f64 + j / 16.0)))
                })
                .sum::<f64>()
                / 256.0;
            let got = a[py * 64 + pxi] as f64;
            assert!(
                (got - expected).abs() < 0.15,
                "ring pixel ({pxi}, {py}): {got} vs {expected}"
            );
            (sum_got, sum_want, n) = (sum_got + got, sum_want + expected, n + 1);
        }
    }
    assert!(n > 100, "{n} pixels in the band");
    let (mean_got, mean_want) = (sum_got / n as f64, sum_want / n as f64);
    assert!(
        (mean_got - mean_want).abs() < want / 20.0 + 3.0 * 0.035 / (n as f64).sqrt(),
        "ring band of {n} pixels: mean {mean_got} vs {mean_want}"
    );
    // Two Rotates, each within the cap, that together outrun the sub-keys: one warning a
    // frame, at the primitive. Three turns need neither warning.
    let (_, said) = render(
        "MotionBegin [0 1]\nRotate 0 0 0 1\nRotate 5000 0 0 1\nMotionEnd\nMotionBegin [0 1]\nRotate 0 0 0 1\nRotate 5000 0 0 1\nMotionEnd\n",
    );
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].starts_with("spin.rib:19:") && said[0].contains("sub-keys"),
        "{}",
        said[0]
    );
    let (_, said) = render("MotionBegin [0 1]\nRotate 0 0 0 1\nRotate 1080 0 0 1\nMotionEnd\n");
    assert!(said.is_empty(), "{said:?}");
}

#[test]
fn a_square_rushing_at_the_eye_covers_each_pixel_for_its_exact_share() {
    // A 2x2 square moving from depth 5 to depth 0.05 over the shutter grows a hundredfold
    // on screen; most of its micropolygons bow far off their chords and cross many pixels
    // within one time stratum. A point of the view at screen position (sx, sy) (the
    // shorter side spanning [-1, 1]) is on the square while its depth z(t) = 5 - 4.95 t is
    // at most 1 / (tan 20 max(|sx|, |sy|)), from a time on to the shutter's close: each
    // pixel's alpha is that share of the shutter, averaged over the pixel.
    let (w, h) = (80usize, 60usize);
    let src = format!(
        "Format {w} {h} 1\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n\
         Projection \"perspective\" \"fov\" [40]\nShutter 0 1\nWorldBegin\n\
         Surface \"constant\"\n\
         MotionBegin [0 1] Translate 0 0 5 Translate 0 0 0.05 MotionEnd\n\
         Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n"
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let tan = 20f64.to_radians().tan();
    let half = h as f64 / 2.0;
    let share = |x: f64, y: f64| {
        let (sx, sy) = ((x - w as f64 / 2.0) / half, (y - half) / half);
        let reach = 1.0 / (tan * sx.abs().max(sy.abs()));
        1.0 - ((5.0 - reach) / 4.95).clamp(0.0, 1.0)
    };
    let (mut sum_err, mut worst) = (0.0f64, (0.0f64, 0usize));
    for py in 0..h {
        for px in 0..w {
            let want: f64 = (0..64)
                .map(|k| {
                    let (i, j) = ((k % 8) as f64 + 0.5, (k / 8) as f64 + 0.5);
                    share(px as f64 + i / 8.0, py as f64 + j / 8.0)
                })
                .sum::<f64>()
                / 64.0;
            let err = a[py * w + px] as f64 - want;
            sum_err += err;
            if err.abs() > worst.0 {
                worst = (err.abs(), py * w + px);
            }
        }
    }
    let mean = sum_err / (w * h) as f64;
    // With 64 samples a pixel, stratified in time, one pixel's alpha is off by up to about
    // 0.03, and the mean over the frame by a few hundred-thousandths. A path 1% too slow
    // moves the mean by 0.003; a lost stretch of the shutter moves it by its share.
    assert!(mean.abs() < 0.001, "mean alpha off by {mean}");
    assert!(
        worst.0 < 0.1,
        "pixel ({}, {}) off by {}",
        worst.1 % w,
        worst.1 / w,
        worst.0
    );
}
