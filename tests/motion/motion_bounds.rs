//! Property tests: the camera-space bound the renderer culls and buckets with contains the
//! geometry it renders at every time in the shutter, and a moving grid's raster boxes (per
//! micropolygon over the shutter, per key segment over the grid) contain its projection at
//! every time, for random keyed transform chains (Translate, Rotate, Scale at uneven key
//! times, nested), camera motion and deformation.

use proptest::prelude::*;

use streak::internals::reyes::bound::camera_bound;
use streak::internals::reyes::camera::Camera;
use streak::internals::reyes::grid::{GridInput, corners, make_grid};
use streak::internals::reyes::item::Item;
use streak::internals::reyes::raster_rect::RasterRect;
use streak::internals::ri::{Context, PrimKind, Scene};
use streak::rib::Diagnostics;

fn scene_of(src: &str) -> Scene {
    let mut got = None;
    {
        let mut ctx = Context::new(Box::new(|s, _| got = Some(s)));
        let mut d = Diagnostics::new();
        streak::rib::parse(src.as_bytes(), "prop.rib", &mut ctx, &mut d);
        assert_eq!(
            d.errors,
            0,
            "{src}\n{:?}",
            d.items.iter().map(|x| x.to_string()).collect::<Vec<_>>()
        );
    }
    got.expect("one frame")
}

/// Key times: 2 to 4 sorted, distinct, within or a little beyond the shutter [0, 1].
fn arb_times() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(-0.2f64..1.2, 2..=4).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        for i in 1..v.len() {
            if v[i] <= v[i - 1] + 0.01 {
                v[i] = v[i - 1] + 0.01;
            }
        }
        v
    })
}

/// One moving transform request as a motion block.
fn arb_motion() -> impl Strategy<Value = String> {
    (
        arb_times(),
        0..3usize,
        proptest::collection::vec(-1.0f64..1.0, 16),
    )
        .prop_map(|(times, kind, r)| {
            let ts: Vec<String> = times.iter().map(|t| format!("{t}")).collect();
            let mut s = format!("MotionBegin [{}]\n", ts.join(" "));
            for k in 0..times.len() {
                let (a, b, c) = (r[(k * 3) % 16], r[(k * 3 + 1) % 16], r[(k * 3 + 2) % 16]);
                s += &match kind {
                    0 => format!("Translate {} {} {}\n", 2.0 * a, 2.0 * b, 2.0 * c),
                    // Up to two turns between keys, about a random axis.
                    1 => format!("Rotate {} {} {} {}\n", 360.0 * a * 2.0, b + 1.5, c, a - 0.3),
                    _ => format!(
                        "Scale {} {} {}\n",
                        1.0 + 0.5 * a,
                        1.0 + 0.5 * b,
                        1.0 + 0.5 * c
                    ),
                };
            }
            s + "MotionEnd\n"
        })
}

/// A primitive, possibly deforming.
fn arb_prim() -> impl Strategy<Value = String> {
    (0..4usize, 0.2f64..1.0, 0.2f64..1.0).prop_map(|(k, a, b)| match k {
        0 => format!("Sphere {a} -{a} {a} 360\n"),
        1 => format!("Torus {a} {} 0 360 270\n", b * 0.5),
        2 => format!(
            "MotionBegin [0 0.6 1]\nCylinder {a} 0 1 360\nCylinder {b} -0.5 0.5 360\nCylinder {a} 0 {b} 200\nMotionEnd\n"
        ),
        _ => format!(
            "MotionBegin [0.1 0.9]\nPolygon \"P\" [0 0 0 {a} 0 0 {a} {b} 0]\nPolygon \"P\" [0 0 1 {b} 0.5 0 {a} {a} 0.3]\nMotionEnd\n"
        ),
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn bounds_contain_the_geometry_at_every_shutter_time(
        camera_motion in proptest::option::of(arb_motion()),
        outer in arb_motion(),
        inner in proptest::option::of(arb_motion()),
        prim in arb_prim(),
        times in proptest::collection::vec(0.0f64..=1.0, 8),
    ) {
        let src = format!(
            // The offsets make rotations sweep arcs rather than spin things in place.
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [50]\nShutter 0 1\n{}Translate 0 0 12\nWorldBegin\n{outer}Translate 1.5 0.5 0\n{}Translate 0 1 0\n{prim}WorldEnd\n",
            camera_motion.clone().unwrap_or_default(),
            inner.clone().unwrap_or_default(),
        );
        let scene = scene_of(&src);
        let cam = Camera::new(&scene.options, scene.camera.clone());
        let p = &scene.prims[0];
        let PrimKind::Surface(s) = &p.kind else { panic!("a surface") };
        let bound = camera_bound(&cam, &Item::Surface(s.clone()), &p.attrs, &p.xform);
        let d = s.dice(24, 24);
        let reach = bound.min.abs().max(bound.max.abs()).max_element() + 1.0;
        for &t in times.iter().chain([0.0, 1.0].iter()) {
            let m = cam.object_to_camera(&p.xform, t);
            for q in d.positions_at(s.key_times(), t).iter() {
                let c = m.transform_point3(*q);
                prop_assert!(
                    bound.grown(1e-9 * reach).contains_box(&streak::internals::geom::Aabb::new(c, c), 0.0),
                    "point {c} at t {t} outside {bound:?}\n{src}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn grid_raster_boxes_contain_the_grid_at_every_shutter_time(
        camera_motion in proptest::option::of(arb_motion()),
        outer in arb_motion(),
        prim in arb_prim(),
        times in proptest::collection::vec(0.0f64..=1.0, 8),
    ) {
        let src = format!(
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [50]\nShutter 0 1\n{}Translate 0 0 12\nWorldBegin\n{outer}Translate 1.5 0.5 0\n{prim}WorldEnd\n",
            camera_motion.clone().unwrap_or_default(),
        );
        check_grid_raster_boxes(&src, &times, false)?;
    }

    /// The same for grids the lean path takes whole (two keys at or beyond the shutter's
    /// ends, which the shutter cuts to its own; motion in the image plane
    /// and a little in depth), which the random chains above draw only now and then: their
    /// lean boxes stand for the motion boxes and their union for the segment's box.
    #[test]
    fn lean_grid_raster_boxes_contain_the_grid_at_every_shutter_time(
        keys in (-0.4f64..=0.0, 1.0f64..1.4),
        shift in proptest::collection::vec(-1.0f64..1.0, 3),
        prim in arb_prim().prop_filter("not deforming", |p| !p.contains("MotionBegin")),
        times in proptest::collection::vec(0.0f64..=1.0, 8),
    ) {
        let src = format!(
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [50]\nShutter 0 1\nTranslate 0 0 12\nWorldBegin\nMotionBegin [{} {}]\nTranslate 0 0 0\nTranslate {} {} {}\nMotionEnd\nTranslate 1.5 0.5 0\n{prim}WorldEnd\n",
            keys.0, keys.1, 2.0 * shift[0], 2.0 * shift[1], shift[2],
        );
        check_grid_raster_boxes(&src, &times, true)?;
    }
}

/// Checks a moving grid diced from the first primitive of scene `src` (none when it does
/// not move): each key segment's box holds every vertex in front of the eye throughout it,
/// and each micropolygon's box over the shutter holds such corners, at each of `times` and
/// the shutter's ends. With `lean`, the grid must be one the lean path takes.
fn check_grid_raster_boxes(src: &str, times: &[f64], lean: bool) -> Result<(), TestCaseError> {
    let scene = scene_of(src);
    let cam = Camera::new(&scene.options, scene.camera.clone());
    let p = &scene.prims[0];
    let PrimKind::Surface(s) = &p.kind else {
        panic!("a surface")
    };
    let input = GridInput {
        surface: s.as_ref(),
        attrs: &p.attrs,
        xform: &p.xform,
        lights: &[],
        key: 1,
        origin: 1,
        raster_radius: 32.0,
        aovs: &streak::internals::reyes::aov::NO_AOVS,
    };
    let (g, _, _) = make_grid(&cam, &input, 8, 8);
    prop_assume!(g.is_moving());
    if lean {
        prop_assert!(
            !g.lean.boxes.is_empty(),
            "a lean grid, keys {:?}, {} sub-keys\n{src}",
            g.times,
            g.subkeys
        );
    }
    prop_assert_eq!(g.segment_box.len(), g.times.len() - 1);
    // Each micropolygon's box over the shutter: its motion box, or for a grid the lean
    // path takes, the union of its lean boxes.
    let shutter_box: Vec<RasterRect> = (0..g.nu * g.nv).filter_map(|m| g.shutter_box(m)).collect();
    prop_assert_eq!(shutter_box.len(), g.nu * g.nv);
    let inside =
        |b: &RasterRect, r: [f32; 3]| r[0] >= b.x0 && r[0] <= b.x1 && r[1] >= b.y0 && r[1] <= b.y1;
    let eye = cam.eye_eps as f32;
    for &t in times.iter().chain([0.0, 1.0].iter()) {
        // The grid as the hider moves it: camera-space positions lerped between keys.
        let t = t as f32;
        let seg = g.times[1..g.times.len() - 1].partition_point(|&k| k <= t);
        let (t0, t1) = (g.times[seg], g.times[seg + 1]);
        let u = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let (a, b) = (&g.pos[seg], &g.pos[seg + 1]);
        let at = |v: usize| a[v].lerp(b[v], u);
        let front = |v: usize| a[v].z > eye && b[v].z > eye;
        for v in 0..a.len() {
            if front(v) {
                let r = cam.project(at(v));
                prop_assert!(
                    inside(&g.segment_box[seg], r),
                    "vertex {v} at t {t}: {r:?} outside segment {seg}'s box {:?}\n{src}",
                    g.segment_box[seg]
                );
            }
        }
        for j in 0..g.nv {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                for c in corners(g.nu + 1, i, j) {
                    if front(c) {
                        let r = cam.project(at(c));
                        prop_assert!(
                            inside(&shutter_box[m], r),
                            "corner {c} at t {t}: {r:?} outside {:?}\n{src}",
                            shutter_box[m]
                        );
                    }
                }
            }
        }
    }
    Ok(())
}
