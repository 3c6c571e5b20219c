//! Moving micropolygons, checked against exact time-averaged coverage. (The full motion
//! capability is its own issue; this guards the per-key camera-space grids it builds on.)

use crate::common::*;
use streak::session::RenderedFrame;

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
        let want = moving_overlap(x as f64, 10.0, 20.0, 30.0);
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
    // Three turns between two keys need sub-keys: the two keys alone coincide.
    let c = &f.result.counts;
    assert!(
        c.moving_grids > 0 && c.motion_subkeys >= 3 * 12 * c.moving_grids,
        "{} sub-keys for {} grids",
        c.motion_subkeys,
        c.moving_grids
    );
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

#[test]
fn a_long_orbit_is_whole_in_buckets_that_see_few_of_its_key_segments() {
    // One and a half turns with a perspective camera tilted to the orbit's plane, so that
    // depth changes along the path: the grid gets dozens of sub-keys, and a 4x4-pixel
    // bucket meets each micropolygon in a few of its key segments (the hider makes only
    // those). Every bucket size must find the same hits, and with the camera looking down
    // the orbit's axis (depth constant) the summed coverage is the disk's projected area.
    let scene = |bucket: u32, tilt: f64| {
        format!(
            "Format 64 64 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 6 6\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
             Option \"limits\" \"bucketsize\" [{bucket} {bucket}]\n\
             Translate 0 0 12\nRotate {tilt} 1 0 0\nWorldBegin\nSurface \"constant\"\n\
             MotionBegin [0 1]\nRotate 0 0 0 1\nRotate 540 0 0 1\nMotionEnd\n\
             Translate 3 0 0\nDisk 0 0.8 360\nWorldEnd\n"
        )
    };
    for tilt in [0.0, 50.0] {
        let small = render_ok(&scene(4, tilt), 2);
        let whole = render_ok(&scene(64, tilt), 2);
        assert_finite(&small);
        let c = &small.result.counts;
        assert!(
            c.motion_subkeys >= 20 * c.moving_grids,
            "{} sub-keys",
            c.motion_subkeys
        );
        assert_eq!(
            c.sample_hits, whole.result.counts.sample_hits,
            "tilt {tilt}"
        );
        assert_eq!(alpha(&small), alpha(&whole), "tilt {tilt}");
        if tilt == 0.0 {
            // A unit at depth 12 is 64 / (2 * 12 * tan 20) pixels.
            let s = 64.0 / (2.0 * 12.0 * 20f64.to_radians().tan());
            let want = std::f64::consts::PI * (0.8 * s).powi(2);
            let total: f64 = alpha(&small).iter().map(|&a| a as f64).sum();
            assert!((total - want).abs() < 0.03 * want, "{total} vs {want}");
        }
    }
}

/// Renders a unit-height square moving along x under an orthographic camera (1 unit = 1
/// pixel) and returns the mean coverage of its middle rows per column.
fn column_profile(shutter: &str, motion: &str, polygon: &str) -> Vec<f64> {
    let f = render_ok(&ortho_strip(shutter, &format!("{motion}\n{polygon}")), 2);
    column_means(&alpha(&f))
}

fn square(x0: f64, x1: f64) -> String {
    format!("Polygon \"P\" [{x0} 4 0  {x1} 4 0  {x1} 12 0  {x0} 12 0]")
}

#[test]
fn a_partial_shutter_sees_only_its_part_of_the_motion() {
    // Keys at 0 and 1 move the square 40 pixels; the shutter [0.25, 0.75] sees 10..30.
    let got = column_profile(
        "Shutter 0.25 0.75",
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 40 0 0\nMotionEnd",
        &square(10.0, 20.0),
    );
    for (x, g) in got.iter().enumerate() {
        let want = moving_overlap(x as f64, 20.0, 30.0, 20.0);
        assert!((g - want).abs() < 0.06, "column {x}: {g} vs {want}");
    }
}

#[test]
fn a_shutter_wider_than_the_keys_holds_the_end_keys() {
    // Keys at 0.25 and 0.75; shutter [0, 1]: still for a quarter at each end.
    let got = column_profile(
        "Shutter 0 1",
        "MotionBegin [0.25 0.75]\nTranslate 0 0 0\nTranslate 20 0 0\nMotionEnd",
        &square(10.0, 20.0),
    );
    for (x, g) in got.iter().enumerate() {
        let want = 0.25 * moving_overlap(x as f64, 10.0, 20.0, 0.0)
            + 0.5 * moving_overlap(x as f64, 10.0, 20.0, 20.0)
            + 0.25 * moving_overlap(x as f64, 30.0, 40.0, 0.0);
        assert!((g - want).abs() < 0.06, "column {x}: {g} vs {want}");
    }
}

#[test]
fn a_closed_shutter_means_no_blur() {
    let got = column_profile(
        "Shutter 0.5 0.5",
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 40 0 0\nMotionEnd",
        &square(10.0, 20.0),
    );
    for (x, g) in got.iter().enumerate() {
        // At t = 0.5 the square sits at 30..40, sharp.
        let want = if (30..40).contains(&x) { 1.0 } else { 0.0 };
        assert_eq!(*g, want, "column {x}");
    }
}

#[test]
fn a_growing_square_deforms_linearly() {
    // The right edge moves from 20 to 40 over the shutter; coverage of column x is the
    // fraction of the shutter during which 20 + 20 t > x.
    let motion = "MotionBegin [0 1]";
    let polys = format!("{}\n{}\nMotionEnd", square(10.0, 20.0), square(10.0, 40.0));
    let got = column_profile("Shutter 0 1", motion, &polys);
    for (x, g) in got.iter().enumerate() {
        let want = if x < 10 {
            0.0
        } else if x < 20 {
            1.0
        } else {
            // Average over the pixel of the time the edge is past each point of it.
            let n = 1000;
            (0..n)
                .map(|i| {
                    let px = x as f64 + (i as f64 + 0.5) / n as f64;
                    (1.0 - (px - 20.0) / 20.0).clamp(0.0, 1.0)
                })
                .sum::<f64>()
                / n as f64
        };
        assert!((g - want).abs() < 0.06, "column {x}: {g} vs {want}");
    }
}

#[test]
fn motionfactor_coarsens_fast_movers_only() {
    // The same 40-pixel move with motionfactor 0 and 1: with 1 the shading rate grows by
    // 40 / 16 = 2.5, so there are about 2.5 times fewer micropolygons (dice counts round up);
    // the coverage stays the same.
    let scene = |mf: f64, motion: bool| {
        let keys = if motion {
            "Translate 40 0 0"
        } else {
            "Translate 0 0 0"
        };
        format!(
            "Format 64 16 1\nProjection \"orthographic\"\nScreenWindow 0 64 -16 0\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
             Translate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\nShadingRate 0.25\nGeometricApproximation \"motionfactor\" {mf}\n\
             MotionBegin [0 1]\nTranslate 0 0 0\n{keys}\nMotionEnd\nPolygon \"P\" [10 4 0  20 4 0  20 12 0  10 12 0]\nWorldEnd\n"
        )
    };
    let m0 = render_ok(&scene(0.0, true), 2);
    let m1 = render_ok(&scene(1.0, true), 2);
    let still = render_ok(&scene(1.0, false), 2);
    let (n0, n1) = (
        m0.result.counts.micropolygons,
        m1.result.counts.micropolygons,
    );
    let ratio = n0 as f64 / n1 as f64;
    assert!(
        (1.8..3.5).contains(&ratio),
        "motionfactor 1: {n1} micropolygons against {n0}"
    );
    assert_eq!(
        still.result.counts.micropolygons,
        render_ok(&scene(0.0, false), 2).result.counts.micropolygons
    );
    let sum = |f: &streak::session::RenderedFrame| alpha(f).iter().map(|&a| a as f64).sum::<f64>();
    assert!(
        (sum(&m0) - sum(&m1)).abs() < 1.0,
        "{} vs {}",
        sum(&m0),
        sum(&m1)
    );
}

#[test]
fn motionfactor_leaves_a_sky_dome_around_a_drifting_camera_alone() {
    // A dome 2000 units round the eye, with a colour gradient, under a camera that drifts
    // 0.125 units in the shutter: on screen it moves well under a pixel, so motionfactor
    // (which coarsens grids that move more than 16 pixels) must not change a thing. The
    // dome crosses the eye plane, where test vertices beside the eye race across raster
    // space with the smallest move; those are not what is seen.
    let scene = |mf: f64| {
        format!(
            "Format 96 48 1\nProjection \"perspective\" \"fov\" [30]\nPixelSamples 2 2\nShutter 0 1\n\
             MotionBegin [0 1]\nTranslate 0 0 0\nTranslate -0.125 0 0\nMotionEnd\n\
             Translate 0 -0.6 26\nRotate -11 1 0 0\nWorldBegin\nSurface \"constant\"\n\
             GeometricApproximation \"motionfactor\" {mf}\nRotate -90 1 0 0\n\
             Sphere 2000 0 250 360 \"varying color Cs\" [0.9 0.9 0.8  0.9 0.9 0.8  0.3 0.5 0.9  0.3 0.5 0.9]\nWorldEnd\n"
        )
    };
    let (m0, m1) = (render_ok(&scene(0.0), 2), render_ok(&scene(1.0), 2));
    assert!(m0.result.counts.micropolygons > 0);
    assert_eq!(
        m0.result.counts.micropolygons,
        m1.result.counts.micropolygons
    );
    assert_eq!(image_difference(&m0, &m1), (0.0, 0.0));
}

#[test]
fn a_three_key_path_keeps_its_exact_coverage_in_small_buckets() {
    // Uniform speed along three keys, the middle one at a stratum boundary (t = 0.5 with
    // 4x4 samples), in 4x4-pixel buckets so that many buckets see the square for only a
    // few strata: every column's time-averaged coverage is exact, however the strata fall.
    let src = "Format 64 16 1\nProjection \"orthographic\"\nScreenWindow 0 64 -16 0\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        Option \"limits\" \"bucketsize\" [4 4]\n\
        Translate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\n\
        MotionBegin [0 0.5 1]\nTranslate 0 0 0\nTranslate 20 0 0\nTranslate 40 0 0\nMotionEnd\n\
        Polygon \"P\" [6 4 0  14 4 0  14 12 0  6 12 0]\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let mut total = 0.0;
    for x in 0..64 {
        let got: f64 = (4..12).map(|y| a[y * 64 + x] as f64).sum::<f64>() / 8.0;
        let want = moving_overlap(x as f64, 6.0, 14.0, 40.0);
        assert!((got - want).abs() < 0.08, "column {x}: {got} vs {want}");
        total += got * 8.0;
    }
    // Energy: the square's area, 64 pixels.
    assert!((total - 64.0).abs() < 1.0, "total {total}");
}

#[test]
fn moving_surfaces_keep_their_depths_and_their_order() {
    // Perspective. A red wall at depth 5 and a blue one at depth 9 behind it, both sliding
    // sideways; where the red one always covers, the image is red and its depth is 5. A
    // tilted moving plane has depth that varies across it: checked against ray casting.
    let src = "Format 48 32 1\nProjection \"perspective\" \"fov\" [60]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        WorldBegin\nSurface \"constant\"\n\
        AttributeBegin\nColor [1 0 0]\nMotionBegin [0 1]\nTranslate -0.5 0 0\nTranslate 0.5 0 0\nMotionEnd\n\
        Polygon \"P\" [-2 -1 5  2 -1 5  2 1 5  -2 1 5]\nAttributeEnd\n\
        AttributeBegin\nColor [0 0 1]\nMotionBegin [0 1]\nTranslate 1 0 0\nTranslate -1 0 0\nMotionEnd\n\
        Polygon \"P\" [-6 -3 9  6 -3 9  6 3 9  -6 3 9]\nAttributeEnd\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let img = &f.result.image;
    // The red wall always covers x in [-1.5, 1.5], y in [-1, 1] at depth 5: with fov 60 on
    // 32 rows, a unit at depth 5 is 32 / (2 * 5 * tan 30) = 5.54 pixels.
    let s = 32.0 / (2.0 * 5.0 * (30f64.to_radians()).tan());
    let (cx, cy) = (24.0, 16.0);
    let mut checked = 0;
    for y in 0..32 {
        for x in 0..48 {
            let (px, py) = (x as f64 + 0.5 - cx, cy - (y as f64 + 0.5));
            if px.abs() < 1.4 * s - 1.0 && py.abs() < 0.9 * s - 1.0 {
                let p = img.rgba[y * 48 + x];
                assert_eq!(p, [1.0, 0.0, 0.0, 1.0], "pixel {x},{y}");
                let z = img.z[y * 48 + x];
                assert!((z - 5.0).abs() < 1e-3, "pixel {x},{y} depth {z}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn a_moving_tilted_plane_has_the_ray_cast_depth() {
    // The plane z = 6 + x / 2 (camera space), sliding in y, covers the whole image: the
    // depth at pixel centre direction (dx, dy, 1) is where 6 + s dx / 2 = s.
    let src = "Format 32 32 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
        WorldBegin\nSurface \"constant\"\nMotionBegin [0 1]\nTranslate 0 -0.5 0\nTranslate 0 0.5 0\nMotionEnd\n\
        Polygon \"P\" [-20 -20 -4  20 -20 16  20 20 16  -20 20 -4]\nWorldEnd\n";
    let f = render_ok(src, 2);
    let img = &f.result.image;
    let t = (20f64.to_radians()).tan();
    let mut worst = 0.0f64;
    for y in 0..32 {
        for x in 0..32 {
            let dx = ((x as f64 + 0.5) / 32.0 * 2.0 - 1.0) * t;
            let want = 6.0 / (1.0 - dx / 2.0);
            let got = img.z[y * 32 + x] as f64;
            // The nearest sample in the pixel: the plane's depth varies across a pixel by
            // about its slope times a pixel's width.
            worst = worst.max((got - want).abs() / want);
        }
    }
    assert!(worst < 0.01, "worst relative depth error {worst}");
}

/// A square moving across and in depth under perspective: its projected area at depth z
/// is (S k / z)^2, so with z linear in t the time-averaged coverage sums to
/// S^2 k^2 / (z0 z1). Slow depth motion takes the hider's lean path (the chord bow is a
/// hair), fast depth motion its general one; both must keep the energy.
#[test]
fn a_square_moving_in_depth_keeps_its_time_averaged_area() {
    let k = 32.0 / (20f64).to_radians().tan();
    for (z0, z1, dx) in [(6.0, 6.5, 0.8), (3.0, 9.0, 0.5), (8.0, 7.0, -1.0)] {
        let src = format!(
            "Format 64 64 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n\
             WorldBegin\nSurface \"constant\"\n\
             MotionBegin [0 1]\nTranslate -0.4 0 {z0}\nTranslate {} 0 {z1}\nMotionEnd\n\
             Polygon \"P\" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0]\nWorldEnd\n",
            -0.4 + dx
        );
        let f = render_ok(&src, 2);
        assert_finite(&f);
        let total: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
        let exact = k * k / (z0 * z1);
        assert!(
            (total - exact).abs() / exact < 0.01,
            "z {z0} -> {z1}: {total} vs {exact}"
        );
    }
}

/// Where a nearer opaque surface covers every sample a moving micropolygon could reach in a
/// time stratum, that stratum is passed over; everywhere else the square is drawn with its
/// exact time-averaged coverage. A still red wall at depth 4 covers columns 0..24 of rows
/// 0..10; a blue square at depth 5, rows 4..12, slides from columns 10..20 to 14..24, so its
/// lower rows show below the wall and the rest is hidden (in the first bucket, wholly: the
/// wall leaves rows 10..12 open, so the bucket still dices the square). The square faces
/// away in one winding (always checked) and the eye in the other (checked while checks pay).
#[test]
fn a_moving_surface_is_hidden_only_where_something_nearer_covers_it() {
    for square in [
        "Polygon \"P\" [10 4 0  10 12 0  20 12 0  20 4 0]",
        "Polygon \"P\" [10 4 0  20 4 0  20 12 0  10 12 0]",
    ] {
        hidden_only_behind_the_wall(square);
    }
}

fn hidden_only_behind_the_wall(square: &str) {
    let body = format!(
        "AttributeBegin\nColor [1 0 0]\nPolygon \"P\" [0 0 -1  24 0 -1  24 10 -1  0 10 -1]\nAttributeEnd\n\
         Color [0 0 1]\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 4 0 0\nMotionEnd\n{square}"
    );
    let f = render_ok(&ortho_strip("Shutter 0 1", &body), 2);
    assert_finite(&f);
    assert!(
        f.result.counts.occluded_micropolygons > 0,
        "{square}: no moving micropolygon was passed over"
    );
    let img = &f.result.image.rgba;
    for x in 0..64 {
        for y in 0..10 {
            let want = if x < 24 {
                [1.0, 0.0, 0.0, 1.0]
            } else {
                [0.0; 4]
            };
            assert_eq!(img[y * 64 + x], want, "pixel {x},{y}");
        }
        for y in 10..12 {
            let (blue, want) = (
                img[y * 64 + x][2] as f64,
                moving_overlap(x as f64, 10.0, 20.0, 4.0),
            );
            assert!(
                (blue - want).abs() < 0.08,
                "pixel {x},{y}: {blue} vs {want}"
            );
        }
    }
}

/// The hidden back half of a moving two-sided sphere is passed over stratum by stratum,
/// so it costs a fraction of the sample tests the front does, and the picture is what
/// backface culling of the one-sided sphere gives, which never samples the back at all.
/// Two keys take the lean path, three the lean path segment by segment, and forced, the
/// general one.
#[test]
fn the_hidden_half_of_a_moving_sphere_costs_few_tests_and_changes_nothing() {
    let two_keys = "MotionBegin [0 1]\nTranslate -0.6 -0.2 5\nTranslate 0.6 0.1 5\nMotionEnd";
    let three_keys = "MotionBegin [0 0.4 1]\nTranslate -0.6 -0.2 5\nTranslate 0 0.3 5\nTranslate 0.6 0.1 5\nMotionEnd";
    let general = "Hider \"hidden\" \"motionpaths\" \"general\"";
    for (motion, hider) in [(two_keys, ""), (three_keys, ""), (three_keys, general)] {
        let scene = |sides: u32| {
            format!(
                "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nShutter 0 1\n{hider}\nWorldBegin\n\
                 LightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\nSurface \"matte\"\nSides {sides}\n\
                 {motion}\nSphere 0.8 -0.8 0.8 360\nWorldEnd\n"
            )
        };
        // One thread: with two, which buckets a worker did before moves the sheared
        // index's choices and so the counts (by up to a seventh, on a loaded machine).
        let (two, one) = (render_ok(&scene(2), 1), render_ok(&scene(1), 1));
        assert_hidden_half_is_cheap(&two, &one, 1.3, motion);
    }
}

/// That the two-sided sphere `two` passed over some micropolygons as hidden, made under
/// `bound` times the sample tests of the one-sided `one` (without the skip its back half's
/// tests match the front's, about 2x), and drew the same picture.
fn assert_hidden_half_is_cheap(two: &RenderedFrame, one: &RenderedFrame, bound: f64, what: &str) {
    let (c2, c1) = (&two.result.counts, &one.result.counts);
    assert!(c2.occluded_micropolygons > 0, "{what}");
    assert!(
        (c2.sample_tests as f64) < bound * c1.sample_tests as f64,
        "{what}: two-sided {} tests, one-sided {}",
        c2.sample_tests,
        c1.sample_tests
    );
    let (worst, mean) = image_difference(two, one);
    assert!(
        worst < 0.05 && mean < 1e-3,
        "{what}: worst {worst}, mean {mean}"
    );
}

/// The time-averaged coverage of pixel `(px, py)` by the square `[x0, x0 + s] x [y0, y0 + s]`
/// moving by `(dx, dy)` over the shutter: the exact box overlap integrated over time by the
/// midpoint rule (the overlap is piecewise quadratic in time, so 4000 steps leave an error
/// far below the test's tolerance).
fn diagonal_coverage(px: f64, py: f64, (x0, y0, s): (f64, f64, f64), (dx, dy): (f64, f64)) -> f64 {
    let n = 4000;
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            let (x, y) = (x0 + dx * t, y0 + dy * t);
            overlap([px, px + 1.0, py, py + 1.0], [x, x + s, y, y + s])
        })
        .sum::<f64>()
        / n as f64
}

/// A finely diced square moving diagonally: enough micropolygons follow its velocity for
/// the buckets to sample it through indices of their samples in a frame moving with it,
/// and every pixel keeps the exact time-averaged coverage.
#[test]
fn a_square_sampled_in_a_moving_frame_keeps_its_exact_coverage() {
    let src = "Format 64 48 1\nProjection \"orthographic\"\nScreenWindow 0 64 -48 0\nPixelSamples 8 8\n\
        PixelFilter \"box\" 1 1\nShadingRate 0.05\nShutter 0 1\nTranslate 0 0 5\nScale 1 -1 1\nWorldBegin\n\
        Surface \"constant\"\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 30 18 0\nMotionEnd\n\
        Polygon \"P\" [8 8 0  20 8 0  20 20 0  8 20 0]\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert_finite(&f);
    let c = &f.result.counts;
    assert!(
        c.moving_frame_indices > 0 && c.moving_frame_micropolygons > c.micropolygons,
        "indices {}, micropolygons sampled through them {} of {}",
        c.moving_frame_indices,
        c.moving_frame_micropolygons,
        c.micropolygons
    );
    let a = alpha(&f);
    let (mut sq, mut total, mut worst) = (0.0, 0.0, 0.0f64);
    for py in 0..48 {
        for px in 0..64 {
            let want = diagonal_coverage(px as f64, py as f64, (8.0, 8.0, 12.0), (30.0, 18.0));
            let got = a[py * 64 + px] as f64;
            sq += (got - want).powi(2);
            worst = worst.max((got - want).abs());
            total += got;
        }
    }
    let rms = (sq / (64.0 * 48.0)).sqrt();
    // 64 samples a pixel: a half-covered pixel's noise is about 0.06.
    assert!(rms < 0.03 && worst < 0.3, "rms {rms}, worst {worst}");
    // Energy: the square's area (144) is unchanged by motion while it stays in frame.
    assert!((total - 144.0).abs() < 1.5, "total coverage {total}");
}

/// As `the_hidden_half_of_a_moving_sphere_costs_few_tests_and_changes_nothing`, finely
/// diced so that its micropolygons are sampled through a moving frame's index: the hidden
/// back half is passed over there too. Orthographic, so that every grid follows the frame
/// (under perspective the parts of a sphere move at different raster speeds, and which
/// grids follow it differs between the one- and two-sided spheres, whose visible rows
/// differ), and the comparison is of the hidden check alone.
#[test]
fn the_hidden_half_of_a_sphere_sampled_in_a_moving_frame_costs_few_tests() {
    let scene = |sides: u32| {
        format!(
            "Format 64 48 1\nProjection \"orthographic\"\nScreenWindow -2 2 -1.5 1.5\nPixelSamples 4 4\nShadingRate 0.1\nShutter 0 1\n\
             WorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\nSurface \"matte\"\nSides {sides}\n\
             MotionBegin [0 1]\nTranslate -0.6 -0.2 5\nTranslate 0.6 0.1 5\nMotionEnd\nSphere 0.8 -0.8 0.8 360\nWorldEnd\n"
        )
    };
    // One thread: where a bucket makes its index depends on the buckets its worker did
    // before, so with two the counts vary a little from run to run (the images do not).
    let (two, one) = (render_ok(&scene(2), 1), render_ok(&scene(1), 1));
    let (c2, c1) = (&two.result.counts, &one.result.counts);
    // Most of both spheres' micropolygons are sampled through indices.
    assert!(
        2 * c1.moving_frame_micropolygons > c1.micropolygons,
        "{} of {}",
        c1.moving_frame_micropolygons,
        c1.micropolygons
    );
    assert!(c2.moving_frame_micropolygons > 0);
    assert_hidden_half_is_cheap(&two, &one, 1.2, "through the index");
}
