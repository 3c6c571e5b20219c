//! Hard cases that break naive renderers. Each has an independent expected answer, and
//! every pixel must stay finite.

use crate::common::*;

fn persp(w: u32, h: u32) -> String {
    format!(
        "Format {w} {h} 1\nProjection \"perspective\" \"fov\" [60]\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
    )
}

/// A 64 x 48 level view of a ground plane: every pixel below the horizon (the middle row,
/// y = 24) is covered and every pixel above it empty, but for the rows beside it.
fn assert_covered_below_the_horizon(f: &streak::session::RenderedFrame) {
    let a = alpha(f);
    for y in 0..48 {
        for x in 0..64 {
            let v = a[y * 64 + x];
            if y >= 26 {
                assert_eq!(v, 1.0, "pixel {x},{y} below the horizon is empty");
            } else if y < 23 {
                assert_eq!(v, 0.0, "pixel {x},{y} above the horizon is covered");
            }
        }
    }
}

#[test]
fn ground_plane_from_behind_the_camera_to_the_horizon() {
    // The plane y = -1 runs from z = -1000 (behind the eye) to z = 1e6. Below the horizon
    // every pixel sees it; above it, none does.
    let src = format!(
        "{}Clipping 0.01 1e7\nWorldBegin\nSurface \"constant\"\nPolygon \"P\" [-1e6 -1 -1000  1e6 -1 -1000  1e6 -1 1e6  -1e6 -1 1e6]\nWorldEnd\n",
        persp(64, 48)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert_covered_below_the_horizon(&f);
    assert!(f.result.counts.eye_splits > 0);
}

#[test]
fn sphere_enclosing_the_eye_covers_every_pixel() {
    let src = format!(
        "{}WorldBegin\nSurface \"constant\"\nSphere 3 -3 3 360\nWorldEnd\n",
        persp(32, 32)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert!(alpha(&f).iter().all(|&a| a == 1.0));
}

/// The eye split cuts a sphere round the eye along test-grid rows; turned 30 degrees, one
/// such row lies on the eye plane, and a piece beside it touches the plane at its edge.
/// Measured with its crack overlap reaching behind the eye, that piece looked unboundedly
/// large at every split, until the bucket's budget ran out and nothing was drawn.
#[test]
fn sphere_enclosing_a_turned_eye_covers_every_pixel() {
    for turn in [
        "30 1 0 0",
        "30 0 1 0",
        "60 1 0 0",
        "45 1 1 0",
        "150 0.3 1 0.2",
    ] {
        let src = format!(
            "Format 40 30 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 2 2\nRotate {turn}\nWorldBegin\nSurface \"constant\"\nSphere 10 -10 10 360\nWorldEnd\n"
        );
        let f = render_ok(&src, 2);
        assert_finite(&f);
        assert_eq!(f.result.counts.budget_skipped, 0, "Rotate {turn}");
        let a = alpha(&f);
        assert!(
            a.iter().all(|&a| a == 1.0),
            "Rotate {turn}: a pixel is not covered"
        );
    }
}

#[test]
fn wall_grazing_the_eye_covers_half_the_image() {
    // The plane x = 0.001 seen almost edge-on covers what lies right of the centre line.
    let src = format!(
        "{}Clipping 0.0001 1e6\nWorldBegin\nSurface \"constant\"\nPolygon \"P\" [0.001 -100 -5  0.001 100 -5  0.001 100 1000  0.001 -100 1000]\nWorldEnd\n",
        persp(32, 32)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    for y in 0..32 {
        for x in 0..32 {
            let v = a[y * 32 + x];
            if x >= 17 {
                assert_eq!(v, 1.0, "{x},{y}");
            }
            if x <= 14 {
                assert_eq!(v, 0.0, "{x},{y}");
            }
        }
    }
}

/// A sphere of radius `r` at distance `5r` looks the same at every scale.
fn sphere_at_scale(r: f64) -> Vec<f32> {
    let src = format!(
        "Format 48 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nClipping {} {}\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 {}\nSphere {r} {} {r} 360\nWorldEnd\n",
        r * 0.01,
        r * 100.0,
        5.0 * r,
        -r
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    alpha(&f)
}

#[test]
fn huge_and_tiny_coordinates_render_the_same_picture() {
    let reference = raycast_sphere(48, 48, 40.0, [0.0, 0.0, 5.0], 1.0, 8);
    for r in [1e-6, 1.0, 1e6] {
        let a = sphere_at_scale(r);
        let mean: f64 = a
            .iter()
            .zip(&reference)
            .map(|(x, y)| (*x as f64 - y).abs())
            .sum::<f64>()
            / a.len() as f64;
        assert!(mean < 0.02, "radius {r}: mean difference {mean}");
    }
}

#[test]
fn sphere_far_from_the_origin_with_the_camera_beside_it() {
    // World coordinates near 1e6 with the camera next to the object: transforms in f64.
    let src = "Format 48 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n\
        Translate -1000000 -1000000 -1000000\nWorldBegin\nSurface \"constant\"\nTranslate 1000000 1000000 1000005\nSphere 1 -1 1 360\nWorldEnd\n";
    let f = render_ok(src, 1);
    let reference = raycast_sphere(48, 48, 40.0, [0.0, 0.0, 5.0], 1.0, 8);
    let a = alpha(&f);
    let mean: f64 = a
        .iter()
        .zip(&reference)
        .map(|(x, y)| (*x as f64 - y).abs())
        .sum::<f64>()
        / a.len() as f64;
    assert!(mean < 0.02, "mean difference {mean}");
}

#[test]
fn near_singular_transform_flattens_without_nan() {
    // Squashed to a disc of radius 1 facing the camera; edge-on it vanishes.
    let face = "Format 48 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nScale 1 1 1e-12\nSphere 1 -1 1 360\nWorldEnd\n";
    let f = render_ok(face, 2);
    assert_finite(&f);
    let covered: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
    let reference: f64 = raycast_sphere(48, 48, 40.0, [0.0, 0.0, 5.0], 1.0, 8)
        .iter()
        .sum();
    // The flattened sphere's outline is the sphere's own, minus a sliver of perspective.
    assert!(
        (covered - reference).abs() / reference < 0.05,
        "{covered} vs {reference}"
    );
    let edge = face.replace("Scale 1 1 1e-12", "Scale 1e-12 1 1");
    let f = render_ok(&edge, 2);
    assert_finite(&f);
    assert!(alpha(&f).iter().map(|&a| a as f64).sum::<f64>() < 1.0);
}

#[test]
fn zero_area_and_zero_radius_primitives_render_nothing() {
    let src = format!(
        "{}WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nSphere 0 0 0 360\nDisk 0 0 360\nCylinder 1 0 0 360\nPolygon \"P\" [0 0 0  1 1 0  2 2 0]\nPolygon \"P\" [1 1 0 1 1 0 1 1 0 1 1 0]\nTorus 0 0 0 360 360\nWorldEnd\n",
        persp(32, 32)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert!(alpha(&f).iter().all(|&a| a == 0.0));
}

#[test]
fn grid_thinner_than_a_sample_keeps_its_area_on_average() {
    // A strip 0.05 pixels wide and 30 long, orthographic: its expected coverage is 1.5.
    let src = "Format 40 40 1\nProjection \"orthographic\"\nScreenWindow 0 40 -40 0\nPixelSamples 16 16\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\n\
        WorldBegin\nSurface \"constant\"\nPolygon \"P\" [5.3 5.0 0  5.35 5.0 0  5.35 35 0  5.3 35 0]\nWorldEnd\n";
    let f = render_ok(src, 1);
    assert_finite(&f);
    let total: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
    assert!((total - 1.5).abs() < 0.5, "coverage {total}");
}

#[test]
fn sweeps_beyond_a_turn_are_a_full_turn() {
    // thetamax -1e30 once split without end; it is one full (reversed) turn.
    let full = format!(
        "{}WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nDisk 0 1 360\nWorldEnd\n",
        persp(32, 32)
    );
    let huge = full.replace("Disk 0 1 360", "Disk 0 1 -1e30");
    let (a, b) = (render_ok(&full, 2), render_ok(&huge, 2));
    assert_finite(&b);
    let sum = |f: &streak::session::RenderedFrame| alpha(f).iter().map(|&x| x as f64).sum::<f64>();
    assert!(
        (sum(&a) - sum(&b)).abs() < 0.5,
        "{} vs {}",
        sum(&a),
        sum(&b)
    );
}

#[test]
fn annulus_reaching_1e30_is_a_ground_plane() {
    // A flat hyperboloid from radius 1 to 1e30 in the plane y = -1. Its raster size
    // saturates both ways, which once made every split take the same direction and the
    // split tree grow without end. It must look like the ground plane: covered below the
    // horizon, empty above it.
    let src = format!(
        "{}WorldBegin\nSurface \"constant\"\nTranslate 0 -1 0\nRotate 90 1 0 0\nHyperboloid 1 0 0 1e30 0 0 360\nWorldEnd\n",
        persp(64, 48)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert_covered_below_the_horizon(&f);
    assert_eq!(f.result.counts.budget_skipped, 0);
    assert!(
        f.result.counts.splits < 20_000,
        "{} splits",
        f.result.counts.splits
    );
}

#[test]
fn a_spent_node_budget_skips_geometry_with_a_warning() {
    // One node per pixel cannot hold a wall of one-micropolygon grids four to a pixel; the
    // buckets give up on what is left, say so once, and the render still finishes.
    let src = format!(
        "{}Option \"limits\" \"nodebudget\" [1]\nOption \"limits\" \"gridsize\" [1]\nShadingRate 0.25\nWorldBegin\nSurface \"constant\"\nPolygon \"P\" [-9 -9 5  9 -9 5  9 9 5  -9 9 5]\nWorldEnd\n",
        persp(64, 48)
    );
    let warned = the_budget_warning(&src, "budget.rib");
    assert!(warned.starts_with("budget.rib:"), "{warned}");
    // Nodes spent it, and the warning says so.
    assert!(warned.contains("(degenerate geometry?)"), "{warned}");
}

/// Renders `src` as file `name`, checks that some pieces were skipped for the budget and
/// that this was warned of once, and returns that warning.
fn the_budget_warning(src: &str, name: &str) -> String {
    let (frames, d) = streak::session::render_rib(src.as_bytes(), name, 2);
    assert_eq!(d.errors, 0);
    let f = &frames[0];
    assert_finite(f);
    assert!(f.result.counts.budget_skipped > 0);
    let text: Vec<String> = f.result.diagnostics.iter().map(|x| x.to_string()).collect();
    let warned: Vec<_> = text.iter().filter(|t| t.contains("budget")).collect();
    assert_eq!(warned.len(), 1, "{text:?}");
    warned[0].clone()
}

#[test]
fn a_budget_spent_on_sub_keys_says_so() {
    // A cylinder turning 4000 degrees between each of 64 keys: each grid keeps hundreds of
    // sub-keys, and a few grids spend the bucket's budget. The warning must put it down to
    // the motion keys, not to split-tree nodes.
    let n = 64;
    let times: Vec<String> = (0..n)
        .map(|k| format!("{}", k as f64 / (n - 1) as f64))
        .collect();
    let turns: Vec<String> = (0..n)
        .map(|k| format!("Rotate {} 0.3 1 0.2", if k % 2 == 1 { 2000 } else { -2000 }))
        .collect();
    let src = format!(
        "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 2 2\nShutter 0 1\n\
         Translate 0 0 8\nWorldBegin\nSurface \"constant\"\nMotionBegin [{}] {} MotionEnd\n\
         Cylinder 1.5 -1 1 360\nWorldEnd\n",
        times.join(" "),
        turns.join(" ")
    );
    let warned = the_budget_warning(&src, "spin.rib");
    assert!(warned.contains("(motion keys of fast turns?)"), "{warned}");
}

#[test]
fn node_budget_out_of_range_is_an_error() {
    let src = "Option \"limits\" \"nodebudget\" [0]\nWorldBegin\nWorldEnd\n";
    let (_, d) = streak::session::render_rib(src.as_bytes(), "b.rib", 1);
    assert_eq!(d.errors, 1);
    assert!(d.items[0].to_string().contains("nodebudget"));
}

/// A wall turned 60 degrees flies through the eye: while it passes, its micropolygons
/// straddle the eye plane in view, and their part in front must be seen (by casting the
/// sample's ray, as they cannot be projected). Coarse micropolygons straddle for longer;
/// skipping them lost 7% of the wall's coverage at ShadingRate 100. The reference averages
/// still frames, which eye-split the wall instead.
#[test]
fn a_tilted_wall_through_the_eye_is_seen_while_it_straddles() {
    let scene = |samples: u32, shutter: &str| {
        format!(
            "{}ShadingRate 100\n{shutter}\nWorldBegin\nSurface \"constant\"\n\
             MotionBegin [0 1]\nTranslate 0 0 2\nTranslate 0 0 -2\nMotionEnd\n\
             Rotate 60 0 1 0\nPolygon \"P\" [-3 -1 0  3 -1 0  3 1 0  -3 1 0]\nWorldEnd\n",
            persp(48, 48).replace(
                "PixelSamples 2 2",
                &format!("PixelSamples {samples} {samples}")
            )
        )
    };
    let f = render_ok(&scene(4, "Shutter 0 1"), 2);
    assert_finite(&f);
    let got: Vec<f64> = alpha(&f).iter().map(|&a| a as f64).collect();
    let n = 32;
    let mut want = vec![0.0; got.len()];
    for k in 0..n {
        let t = (k as f64 + 0.5) / n as f64;
        let still = render_ok(&scene(2, &format!("Shutter {t} {t}")), 2);
        for (w, a) in want.iter_mut().zip(alpha(&still)) {
            *w += a as f64 / n as f64;
        }
    }
    let (g, w): (f64, f64) = (got.iter().sum(), want.iter().sum());
    assert!(w > 100.0, "the reference sees the wall ({w})");
    assert!((g / w - 1.0).abs() < 0.01, "coverage {g} against {w}");
}

#[test]
fn a_square_flying_through_the_eye_covers_the_centre_while_in_front() {
    // A wide square moves from depth 5 to depth -5 during the shutter, through the eye.
    // The centre pixel sees it exactly while it is in front: half the shutter.
    let src = format!(
        "{}PixelSamples 8 8\nShutter 0 1\nWorldBegin\nSurface \"constant\"\n\
         MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 0 0 -5\nMotionEnd\n\
         Polygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nWorldEnd\n",
        persp(32, 32).replace("PixelSamples 2 2\n", "")
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let centre = (a[15 * 32 + 15] + a[15 * 32 + 16] + a[16 * 32 + 15] + a[16 * 32 + 16]) / 4.0;
    assert!((centre - 0.5).abs() < 0.1, "centre coverage {centre}");
    // A corner pixel is covered only while the square is near enough to fill the view.
    assert!(a[0] < centre, "corner {} centre {centre}", a[0]);

    // Three keys, coming from behind: wholly behind the eye at the first two (depths -5 and
    // -3), so the grid is out of sight over the first segment, then through the eye to
    // depth 5. In front from t = 0.5 + 0.5 * 3 / 8 on: 0.3125 of the shutter.
    let src = src.replace(
        "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 0 0 -5\nMotionEnd",
        "MotionBegin [0 0.5 1]\nTranslate 0 0 -5\nTranslate 0 0 -3\nTranslate 0 0 5\nMotionEnd",
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let centre = (a[15 * 32 + 15] + a[15 * 32 + 16] + a[16 * 32 + 15] + a[16 * 32 + 16]) / 4.0;
    assert!(
        (centre - 0.3125).abs() < 0.1,
        "coming from behind: centre {centre}"
    );

    // One sample a pixel, so one time stratum holds the whole shutter and the key at 0.1
    // lies inside it. The square reaches the eye at t = 0.1 + 0.9 * 4 / 9 = 0.5, within the
    // piece after that key, which has no box at its far end but is in view: the centre
    // must still be covered half the time (averaged over its 8 x 8 pixels, against a
    // standard deviation of 0.06), not only while the first piece lasts (0.1).
    let src = src.replace("PixelSamples 8 8", "PixelSamples 1 1").replace(
        "MotionBegin [0 0.5 1]\nTranslate 0 0 -5\nTranslate 0 0 -3\nTranslate 0 0 5\nMotionEnd",
        "MotionBegin [0 0.1 1]\nTranslate 0 0 5\nTranslate 0 0 4\nTranslate 0 0 -5\nMotionEnd",
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let a = &a;
    let centre: f32 = (12..20)
        .flat_map(|y| (12..20).map(move |x| a[y * 32 + x]))
        .sum::<f32>()
        / 64.0;
    assert!(
        (centre - 0.5).abs() < 0.2,
        "a key inside the stratum: centre {centre}"
    );
}

#[test]
fn a_sphere_flying_through_the_eye_plane_far_aside_is_never_tested() {
    // A small sphere passes behind the eye plane a thousand units to the left of the view,
    // sweeping across to the right behind the eye: it is never in view, though its bound
    // over the shutter is (so the split tree cannot cull it). Its corners cross the eye
    // plane during the shutter, which leaves its stratum boxes unbounded; the hider must
    // still see that it stays outside the view's side planes (and behind the eye) and test
    // no sample. It used to test every sample of every bucket in each such stratum, for
    // minutes at full size and with a few spurious hits. Now the split tree sees it first:
    // its bound over each interval of the shutter is behind the eye or beside the view, so
    // it is culled before dicing (`outside_region_view` keeps its own unit tests).
    let src = format!(
        "{}PixelSamples 4 4\nShutter 0 1\nWorldBegin\nSurface \"constant\"\n\
         MotionBegin [0 1]\nTranslate -1000 0 5\nTranslate 1000 0 -500\nMotionEnd\n\
         Sphere 0.5 -0.5 0.5 360\nWorldEnd\n",
        persp(48, 32).replace("PixelSamples 2 2\n", "")
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let c = &f.result.counts;
    assert!(c.frustum_culled > 0, "the sphere was culled");
    assert_eq!(c.micropolygons, 0, "the sphere was diced");
    assert_eq!(c.sample_tests, 0, "{} sample tests", c.sample_tests);
    assert!(alpha(&f).iter().all(|&a| a == 0.0));
}

#[test]
fn a_sphere_rushing_in_from_1e10_units_leaves_the_rest_intact() {
    // One sphere stands still; another comes from 1e10 units away to beside it during the
    // shutter. Straight motion needs no bound growth: grown by a fraction of its reach,
    // the mover's bound used to cross the eye plane and be split until the node budget ran
    // out, which dropped the whole picture. The mover spends all but about 1e-10 of the
    // shutter too far away to cover anything (its time-averaged projected area is
    // pi (f r)^2 / (z0 z1) with depths z0 = 1e10 and z1 = 5), so the picture is the
    // still sphere's alone.
    let still = "AttributeBegin\nTranslate -0.8 0 5\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n";
    let mover = "AttributeBegin\nMotionBegin [0 1]\nTranslate 0.8 0 1e10\nTranslate 0.8 0 5\n\
                 MotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n";
    let scene = |body: &str| {
        format!(
            "{}PixelSamples 4 4\nShutter 0 1\nWorldBegin\nSurface \"constant\"\n{body}WorldEnd\n",
            persp(48, 32).replace("PixelSamples 2 2\n", "")
        )
    };
    let alone = render_ok(&scene(still), 2);
    let both = render_ok(&scene(&format!("{still}{mover}")), 2);
    assert_finite(&both);
    let c = &both.result.counts;
    assert_eq!(c.eye_splits, 0, "the bound reached the eye");
    let sum = |f: &streak::session::RenderedFrame| alpha(f).iter().map(|&a| a as f64).sum::<f64>();
    assert!(sum(&alone) > 10.0);
    assert!(
        (sum(&both) - sum(&alone)).abs() < 1e-3,
        "{} against {}",
        sum(&both),
        sum(&alone)
    );
}

#[test]
fn a_moving_camera_beside_a_long_wall_keeps_the_wall_off_the_eye_plane() {
    // A wall from depth 1 to 5000 beside a camera that slides a hundredth of a unit: the
    // wall never reaches the eye plane, so its bound must not either (a bound grown by a
    // thousandth of its 5000-unit reach did, and was split for it).
    let src = format!(
        "{}Shutter 0 1\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.01 0 0\nMotionEnd\n\
         WorldBegin\nSurface \"constant\"\n\
         Polygon \"P\" [1 -1 1  1 1 1  1 1 5000  1 -1 5000]\nWorldEnd\n",
        persp(64, 48)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    assert_eq!(f.result.counts.eye_splits, 0);
    assert!(f.result.counts.sample_hits > 0);
}

#[test]
fn a_surface_through_the_eye_plane_wholly_beside_the_view_costs_nothing() {
    // A cylinder a million units below the view, reaching from 10,000 units behind the eye
    // to 10,000 in front (and one sweeping there over the shutter): its bound crosses the
    // eye plane, so it has no raster rectangle, but it lies below the plane through the
    // eye and the window's bottom edge. It is culled whole, with no eye split or grid.
    for body in [
        "Translate 0 -1e6 0\nScale 1 1 1e4\nCylinder 1 -1 1 360\n",
        "MotionBegin [0 1]\nTranslate 0 -1e6 -1e4\nTranslate 0 -1e6 1e4\nMotionEnd\nCylinder 1 -1 1 360\n",
    ] {
        let src = format!(
            "{}Shutter 0 1\nWorldBegin\nSurface \"constant\"\n{body}WorldEnd\n",
            persp(32, 24)
        );
        let f = render_ok(&src, 2);
        let c = &f.result.counts;
        assert_eq!((c.eye_splits, c.grids), (0, 0), "{body}");
        assert!(c.frustum_culled >= 1, "{body}");
        assert!(alpha(&f).iter().all(|&a| a == 0.0), "{body}");
    }
}

#[test]
fn a_grid_spends_the_node_budget_by_its_time_keys_too() {
    // A wall four micropolygons to a pixel, quivering in depth by a thousandth over two
    // keys and over 64: the same grids in the same buckets, but each key is a copy of a
    // grid's vertices. At one node per pixel the two-key wall fits in every bucket's
    // budget and the 64-key one does not, so the budget bounds its memory too.
    let wall = |keys: usize, budget: u32| {
        let times: Vec<String> = (0..keys)
            .map(|k| format!("{}", k as f64 / (keys - 1) as f64))
            .collect();
        let mut block = format!("MotionBegin [{}]\n", times.join(" "));
        for k in 0..keys {
            let z = if k % 2 == 0 { 0.0 } else { 1e-3 };
            block += &format!("Polygon \"P\" [-9 -9 {z}  9 -9 {z}  9 9 {z}  -9 9 {z}]\n");
        }
        format!(
            "{}Option \"limits\" \"nodebudget\" [{budget}]\nShadingRate 0.25\nShutter 0 1\nWorldBegin\nSurface \"constant\"\n\
             Translate 0 0 5\n{block}MotionEnd\nWorldEnd\n",
            persp(64, 48)
        )
    };
    let (two, many) = (render_ok(&wall(2, 1), 2), render_ok(&wall(64, 1), 2));
    assert_finite(&many);
    let (a, b) = (&two.result.counts, &many.result.counts);
    // With the default budget the 64-key wall makes the same grids as the two-key one.
    let roomy = render_ok(&wall(64, 64), 2);
    assert_eq!(roomy.result.counts.grids, a.grids);
    assert_eq!(roomy.result.counts.budget_skipped, 0);
    assert!(
        b.motion_keys >= 64 * b.moving_grids,
        "{} keys",
        b.motion_keys
    );
    assert_eq!(a.budget_skipped, 0);
    assert!(b.budget_skipped > 0);
}
