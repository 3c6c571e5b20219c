//! The REYES core against exact answers: coverage, silhouettes, energy, closed surfaces,
//! and bit-identical images for any thread count.

use crate::common::*;

/// Orthographic camera where one world unit is one pixel, origin at the top-left corner.
fn ortho_header(w: u32, h: u32, samples: u32, filter: &str) -> String {
    format!(
        "Format {w} {h} 1\nProjection \"orthographic\"\nScreenWindow 0 {w} {neg_h} 0\nPixelSamples {samples} {samples}\nPixelFilter {filter}\nTranslate 0 0 5\nScale 1 -1 1\n",
        neg_h = -(h as i64)
    )
}

fn rect_polygon(x0: f64, x1: f64, y0: f64, y1: f64) -> String {
    format!("Polygon \"P\" [{x0} {y0} 0  {x1} {y0} 0  {x1} {y1} 0  {x0} {y1} 0]\n")
}

#[test]
fn axis_aligned_polygon_coverage_is_exact_under_a_box_filter() {
    let rects = [
        [3.3, 17.8, 2.25, 9.6],
        [20.1, 20.9, 4.0, 30.5],
        [5.5, 28.75, 12.125, 27.0],
    ];
    let mut src = ortho_header(32, 32, 8, "\"box\" 1 1");
    src.push_str("WorldBegin\nSurface \"constant\"\n");
    for r in &rects {
        src.push_str(&rect_polygon(r[0], r[1], r[2], r[3]));
    }
    src.push_str("WorldEnd\n");
    let f = render_ok(&src, 2);
    let a = alpha(&f);
    let mut max_err: f64 = 0.0;
    let mut sum_err = 0.0;
    for py in 0..32 {
        for px in 0..32 {
            let pix = [px as f64, px as f64 + 1.0, py as f64, py as f64 + 1.0];
            // The rectangles overlap; coverage is of their union, so clip by inclusion.
            let mut inside = 0usize;
            let n = 64;
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = (
                        px as f64 + (i as f64 + 0.5) / n as f64,
                        py as f64 + (j as f64 + 0.5) / n as f64,
                    );
                    if rects
                        .iter()
                        .any(|r| x >= r[0] && x < r[1] && y >= r[2] && y < r[3])
                    {
                        inside += 1;
                    }
                }
            }
            let exact = if rects.iter().filter(|r| overlap(pix, **r) > 0.0).count() <= 1 {
                rects.iter().map(|r| overlap(pix, *r)).sum::<f64>()
            } else {
                inside as f64 / (n * n) as f64
            };
            let err = (a[py * 32 + px] as f64 - exact).abs();
            max_err = max_err.max(err);
            sum_err += err;
        }
    }
    // 8x8 stratified samples: one partial stratum row or column per edge bounds the error.
    assert!(max_err <= 0.2, "max per-pixel error {max_err}");
    assert!(sum_err / 1024.0 < 0.01, "mean error {}", sum_err / 1024.0);
}

#[test]
fn perspective_sphere_silhouette_matches_ray_casting() {
    let (w, h) = (64u32, 48u32);
    let src = format!(
        "Format {w} {h} 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nTranslate 0.3 -0.2 5\nSphere 1 -1 1 360\nWorldEnd\n"
    );
    let f = render_ok(&src, 2);
    let a = alpha(&f);
    let reference = raycast_sphere(w, h, 40.0, [0.3, -0.2, 5.0], 1.0, 16);
    crate::common::assert_matches_coverage(&a, &reference);
}

#[test]
fn filtering_conserves_energy() {
    for filter in [
        "\"gaussian\" 2 2",
        "\"triangle\" 2 2",
        "\"box\" 3 3",
        "\"catmull-rom\" 3 3",
        "\"sinc\" 4 4",
        "\"separable-catmull-rom\" 4 4",
        "\"sinc\" 3 5",
    ] {
        let mut src = ortho_header(40, 40, 4, filter);
        src.push_str("WorldBegin\nSurface \"constant\"\n");
        src.push_str(&rect_polygon(10.3, 25.7, 12.2, 30.1));
        src.push_str("WorldEnd\n");
        let f = render_ok(&src, 1);
        let total: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
        let exact = (25.7 - 10.3) * (30.1 - 12.2);
        assert!(
            (total - exact).abs() / exact < 0.01,
            "{filter}: {total} vs {exact}"
        );
    }
}

#[test]
fn closed_surfaces_show_no_background() {
    // A cube as one PointsPolygons mesh, turned to show three faces, and a sphere that is
    // split many times (small grid size): every pixel well inside the silhouette is covered.
    let src = "Format 96 96 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 3 3\nPixelFilter \"box\" 1 1\n\
        Option \"limits\" \"gridsize\" [16]\nWorldBegin\nSurface \"constant\"\nAttributeBegin\nTranslate -0.9 0 6\nRotate 35 1 1 0\n\
        PointsPolygons [4 4 4 4 4 4] [0 1 3 2  4 6 7 5  0 4 5 1  2 3 7 6  0 2 6 4  1 5 7 3]\n\
        \"P\" [-0.6 -0.6 -0.6  0.6 -0.6 -0.6  -0.6 0.6 -0.6  0.6 0.6 -0.6  -0.6 -0.6 0.6  0.6 -0.6 0.6  -0.6 0.6 0.6  0.6 0.6 0.6]\n\
        AttributeEnd\nAttributeBegin\nTranslate 1.0 0 6\nRotate 70 1 0.3 0\nSphere 0.7 -0.7 0.7 360\nAttributeEnd\nWorldEnd\n";
    let f = render_ok(src, 2);
    let a = alpha(&f);
    let rc = raycast_sphere(96, 96, 40.0, [1.0, 0.0, 6.0], 0.7, 4);
    let mut checked = 0;
    // Interior pixels: the ray-cast sphere covers the pixel and all eight neighbours, so
    // the diced sphere's chords (which lie inside the true silhouette) cannot matter.
    let interior = |i: usize| {
        [
            i - 97,
            i - 96,
            i - 95,
            i - 1,
            i,
            i + 1,
            i + 95,
            i + 96,
            i + 97,
        ]
        .iter()
        .all(|&k| rc[k] == 1.0)
    };
    #[allow(clippy::needless_range_loop)]
    for i in 97..rc.len() - 97 {
        if interior(i) {
            assert_eq!(a[i], 1.0, "sphere pixel {i} shows background");
            checked += 1;
        }
    }
    assert!(checked > 200);
    // The cube: a pixel whose neighbours are all at least partly covered lies inside.
    let mut holes = 0;
    for y in 1..95 {
        for x in 1..47 {
            let i = y * 96 + x;
            let ring = [i - 97, i - 96, i - 95, i - 1, i + 1, i + 95, i + 96, i + 97];
            if ring.iter().all(|&k| a[k] > 0.99) && a[i] < 1.0 {
                holes += 1;
            }
        }
    }
    assert_eq!(holes, 0, "background shows through the cube");
}

#[test]
fn images_are_bit_identical_for_any_thread_count() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/tests/core/mixed.rib"
    ))
    .unwrap();
    let one = render_ok(&src, 1);
    for threads in [2, 3, 5] {
        let many = render_ok(&src, threads);
        assert!(
            one.result.image == many.result.image,
            "{threads} threads differ from 1"
        );
        assert_eq!(
            one.result.counts.micropolygons,
            many.result.counts.micropolygons
        );
    }
}

#[test]
fn moving_images_are_bit_identical_for_any_thread_count() {
    // Moving grids take the lean, sheared and general paths, whose per-worker scratch
    // (sample indices, key corners) must not leak between buckets: an orbit and a
    // three-key V path, and a small walking crowd (procedurals, five-key limbs, a cape
    // deforming).
    let arcs = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/motion-arcs.rib"
    ))
    .unwrap()
    .replace("PixelSamples 6 6", "PixelSamples 3 3");
    let one = render_ok(&arcs, 1);
    assert!(one.result.counts.moving_grids > 0);
    for threads in [2, 3] {
        assert!(
            one.result.image == render_ok(&arcs, threads).result.image,
            "motion-arcs: {threads} threads differ from 1"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let made = streak(
        &[
            "crowd",
            "--characters",
            "12",
            "--spread",
            "3",
            "--width",
            "160",
            "--height",
            "90",
            "--out",
            "crowd",
        ],
        dir.path(),
    );
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let crowd = dir.path().join("crowd");
    for (threads, name) in [("1", "one.exr"), ("3", "three.exr")] {
        let o = streak(
            &["render", "crowd-dra.rib", "--threads", threads, "-o", name],
            &crowd,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read = |name: &str| std::fs::read(crowd.join(name)).unwrap();
    assert!(
        read("one.exr") == read("three.exr"),
        "crowd: 3 threads differ from 1"
    );
}

#[test]
fn every_grid_is_shaded_once() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/tests/core/mixed.rib"
    ))
    .unwrap();
    let f = render_ok(&src, 2);
    let c = &f.result.counts;
    assert!(c.grids > 0);
    assert_eq!(
        c.grids, c.grids_released,
        "every grid is released by the end of the frame"
    );
}

#[test]
fn raster_coordinate_system_places_geometry_on_pixels() {
    // A square given in raster space covers exactly pixels 10..20 in x and 5..15 in y.
    let src = "Format 40 30 1\nProjection \"perspective\" \"fov\" [50]\nClipping 1 10\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nTranslate 0 0 3\nRotate 20 0 1 0\n\
        WorldBegin\nSurface \"constant\"\nCoordSysTransform \"raster\"\nPolygon \"P\" [10 5 0.5  20 5 0.5  20 15 0.5  10 15 0.5]\nWorldEnd\n";
    let f = render_ok(src, 1);
    let a = alpha(&f);
    for y in 0..30 {
        for x in 0..40 {
            let inside = (10..20).contains(&x) && (5..15).contains(&y);
            assert_eq!(
                a[y * 40 + x],
                if inside { 1.0 } else { 0.0 },
                "pixel {x},{y}"
            );
        }
    }
}

#[test]
fn images_do_not_depend_on_the_bucket_size() {
    // Filtering crosses bucket edges correctly: every pixel sees the same samples whatever
    // bucket computes it, so any bucket size gives the same image.
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/tests/core/mixed.rib"
    ))
    .unwrap();
    let reference = render_ok(&src, 2);
    for size in ["7 5", "64 64", "160 120", "1 1"] {
        let other = render_ok(&src.replace("[16 16]", &format!("[{size}]")), 2);
        assert!(
            reference.result.image == other.result.image,
            "bucket size {size} changes the image"
        );
    }
}

fn covered_fraction(src: &str) -> f64 {
    let f = render_ok(src, 2);
    let a = alpha(&f);
    a.iter().map(|&x| x as f64).sum::<f64>() / a.len() as f64
}

#[test]
fn sides_and_orientation_decide_what_is_culled() {
    let head = "Format 32 32 1\nProjection \"perspective\" \"fov\" [60]\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n";
    // Inside a sphere every surface normal points away from the eye.
    assert_eq!(
        covered_fraction(&format!("{head}Sides 1\nSphere 3 -3 3 360\nWorldEnd\n")),
        0.0
    );
    assert_eq!(
        covered_fraction(&format!(
            "{head}Sides 1\nReverseOrientation\nSphere 3 -3 3 360\nWorldEnd\n"
        )),
        1.0
    );
    assert_eq!(
        covered_fraction(&format!(
            "{head}Sides 1\nOrientation \"inside\"\nSphere 3 -3 3 360\nWorldEnd\n"
        )),
        1.0
    );
    assert_eq!(
        covered_fraction(&format!("{head}Sides 2\nSphere 3 -3 3 360\nWorldEnd\n")),
        1.0
    );
    // A disk's normal is +z: facing away from a camera looking down +z.
    let away = covered_fraction(&format!(
        "{head}Sides 1\nTranslate 0 0 5\nDisk 0 1 360\nWorldEnd\n"
    ));
    let toward = covered_fraction(&format!(
        "{head}Sides 1\nTranslate 0 0 5\nRotate 180 1 0 0\nDisk 0 1 360\nWorldEnd\n"
    ));
    assert_eq!(away, 0.0);
    assert!(toward > 0.05, "{toward}");
    // A mirror flips the coordinate system's handedness and with it the normals, unless
    // Orientation "outside" is given after it.
    let mirrored = covered_fraction(&format!(
        "{head}Sides 1\nTranslate 0 0 5\nRotate 180 1 0 0\nScale -1 1 1\nDisk 0 1 360\nWorldEnd\n"
    ));
    let mirrored_outside = covered_fraction(&format!(
        "{head}Sides 1\nTranslate 0 0 5\nRotate 180 1 0 0\nScale -1 1 1\nOrientation \"outside\"\nDisk 0 1 360\nWorldEnd\n"
    ));
    assert_eq!(mirrored, 0.0);
    assert!((mirrored_outside - toward).abs() < 1e-9);
}

#[test]
fn polygons_with_holes_cover_their_exact_area() {
    let mut src = ortho_header(40, 40, 8, "\"box\" 1 1");
    src.push_str("WorldBegin\nSurface \"constant\"\n");
    // 20x20 outline with a 5x5 and a 4x8 hole: 400 - 25 - 32 = 343.
    src.push_str("GeneralPolygon [4 4 4] \"P\" [5 5 0  25 5 0  25 25 0  5 25 0   8 8 0  13 8 0  13 13 0  8 13 0   16 10 0  20 10 0  20 18 0  16 18 0]\n");
    // Two faces sharing an edge, the second with a 2x2 hole: 4x6 + 6x6 - 4 = 56.
    src.push_str(
        "PointsGeneralPolygons [1 2] [4 4 4] [0 1 2 3  1 4 5 2  6 7 8 9] \"P\" [2 28 0  6 28 0  6 34 0  2 34 0  12 28 0  12 34 0  8 30 0  10 30 0  10 32 0  8 32 0]\n",
    );
    src.push_str("WorldEnd\n");
    let f = render_ok(&src, 2);
    let total: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
    assert!((total - (343.0 + 56.0)).abs() < 0.5, "coverage {total}");
    // The holes themselves are empty: the centre pixel of each.
    for (x, y) in [(10, 10), (18, 14), (9, 31)] {
        assert_eq!(alpha(&f)[y * 40 + x], 0.0, "hole pixel {x},{y} is covered");
    }
}

/// The sample handover under contention: tiny buckets on many threads, with a filter that
/// reaches two pixels across, give the image of 16 x 16 buckets on one thread.
#[test]
fn tiny_buckets_on_many_threads_lose_no_pixel() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/tests/core/mixed.rib"
    ))
    .unwrap()
    .replace(
        "PixelFilter \"gaussian\" 2 2",
        "PixelFilter \"gaussian\" 4 3",
    );
    let reference = render_ok(&src, 1);
    for size in ["2 2", "5 3", "1 1"] {
        let small = src.replace("[16 16]", &format!("[{size}]"));
        for threads in [2, 4, 8] {
            let other = render_ok(&small, threads);
            assert!(
                reference.result.image == other.result.image,
                "bucket size {size} on {threads} threads changes the image"
            );
        }
    }
}

/// The hidden back half of a two-sided sphere is skipped micropolygon by micropolygon
/// (each is behind the depths already in front of it), and the picture is what backface
/// culling of a one-sided sphere gives: that mechanism never samples the back at all.
#[test]
fn hidden_back_faces_are_skipped_without_changing_the_picture() {
    let scene = |sides: u32| {
        format!(
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nWorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\nSurface \"matte\"\nSides {sides}\nTranslate 0.3 -0.2 5\nSphere 1 -1 1 360\nWorldEnd\n"
        )
    };
    let (two, one) = (render_ok(&scene(2), 2), render_ok(&scene(1), 2));
    let c = &two.result.counts;
    assert!(
        c.occluded_micropolygons * 4 > c.micropolygons,
        "{} of {} skipped",
        c.occluded_micropolygons,
        c.micropolygons
    );
    assert_eq!(one.result.counts.occluded_micropolygons, 0);
    let reference = raycast_sphere(64, 48, 40.0, [0.3, -0.2, 5.0], 1.0, 16);
    crate::common::assert_matches_coverage(&alpha(&two), &reference);
    let (worst, mean) = crate::common::image_difference(&two, &one);
    assert!(worst < 0.05 && mean < 1e-3, "worst {worst}, mean {mean}");
}

/// Through the open end of a cut two-sided sphere its inside shows: micropolygons that
/// face away but are not hidden must still be drawn. The normal each pixel shows is
/// checked against a ray cast of the cut sphere (first hit inside the z range).
#[test]
fn visible_back_faces_of_an_open_surface_are_drawn() {
    let (w, h) = (64usize, 48usize);
    let src = "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nWorldBegin\nSurface \"showN\"\nSides 2\nTranslate 0.2 -0.1 5\nRotate 30 0 1 0\nSphere 1 -0.4 1 360\nWorldEnd\n";
    let f = render_ok(src, 2);
    assert!(f.result.counts.occluded_micropolygons > 0);
    let c = glam::DVec3::new(0.2, -0.1, 5.0);
    let rot = glam::DQuat::from_rotation_y(30f64.to_radians());
    let half = (20f64).to_radians().tan();
    let aspect = w as f64 / h as f64;
    // Camera-space normal shown at pixel (x, y), if the ray hits the cut sphere.
    let cast = |x: f64, y: f64| -> Option<glam::DVec3> {
        let d = glam::DVec3::new(
            (2.0 * x / w as f64 - 1.0) * half * aspect,
            (1.0 - 2.0 * y / h as f64) * half,
            1.0,
        )
        .normalize();
        let b = d.dot(c);
        let disc = b * b - (c.length_squared() - 1.0);
        if disc < 0.0 {
            return None;
        }
        [b - disc.sqrt(), b + disc.sqrt()]
            .into_iter()
            .find_map(|t| {
                let n = d * t - c;
                let z = rot.inverse().mul_vec3(n).z;
                (-0.4..=1.0).contains(&z).then_some(n)
            })
    };
    let (mut checked, mut worst) = (0, 0.0f64);
    for py in 1..h - 1 {
        for px in 1..w - 1 {
            // Away from edges: the whole neighbourhood sees the same kind of hit.
            let around: Vec<_> = (0..9)
                .map(|k| {
                    let (x, y) = ((px + k % 3) as f64 - 0.5, (py + k / 3) as f64 - 0.5);
                    cast(x, y)
                })
                .collect();
            let Some(n) = around[4] else { continue };
            if around
                .iter()
                .any(|m| m.is_none_or(|m| (m - n).length() > 0.3))
            {
                continue;
            }
            let p = f.result.image.rgba[py * w + px];
            let want = n * 0.5 + glam::DVec3::splat(0.5);
            for k in 0..3 {
                worst = worst.max((p[k] as f64 - want[k]).abs());
            }
            checked += 1;
        }
    }
    assert!(checked > 250, "{checked} pixels checked");
    assert!(worst < 0.08, "worst channel error {worst}");
}

/// A sphere far smaller than a pixel keeps an area: diced at one micropolygon it would be
/// a point (all four corners at the poles) and vanish, so far-off crowds drew nothing.
/// 400 spheres of radius 0.2 pixel, one at each pixel centre, seen along their axes: the
/// fewest micropolygons a whole sphere keeps (an eighth of a turn each) make its outline
/// the inscribed octagon.
#[test]
fn sub_pixel_spheres_keep_their_area() {
    let mut world = String::new();
    for y in 0..20 {
        for x in 0..20 {
            world.push_str(&format!(
                "TransformBegin\nTranslate {} {} 0\nSphere 0.2 -0.2 0.2 360\nTransformEnd\n",
                x as f64 + 0.5,
                y as f64 + 0.5
            ));
        }
    }
    let src = format!(
        "Format 20 20 1\nProjection \"orthographic\"\nScreenWindow 0 20 -20 0\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\n{world}WorldEnd\n"
    );
    let f = crate::common::render_ok(&src, 2);
    let covered: f64 = crate::common::alpha(&f).iter().map(|&a| a as f64).sum();
    let disks = 400.0 * std::f64::consts::PI * 0.04;
    // The octagon is 2 sqrt(2) / pi = 0.90 of its disk; 64 samples a pixel over 400
    // pixels leave a few percent of sampling error either way.
    assert!(
        covered > 0.8 * disks && covered < 1.02 * disks,
        "{covered} against {disks} for the disks"
    );
}

/// `PointsPolygons` and `PointsGeneralPolygons` of no faces (what a plugin writes for a
/// piece with no face showing, as Aqsis's menger sponge does) are valid and draw nothing:
/// no message, and the frame is the frame without them.
#[test]
fn a_mesh_of_no_faces_draws_nothing_and_says_nothing() {
    let frame = |extra: &str| {
        format!(
            "Format 32 32 1\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\nTranslate 0 0 5\n\
             {extra}Sphere 1 -1 1 360\nWorldEnd\n"
        )
    };
    let empty = "PointsPolygons [] [] \"P\" [0 0 0 1 0 0 1 1 0]\n\
                 PointsGeneralPolygons [] [] [] \"P\" [0 0 0 1 0 0 1 1 0]\n";
    let (with, d) = streak::session::render_rib(frame(empty).as_bytes(), "t.rib", 2);
    assert!(d.items.is_empty(), "{:?}", crate::common::errors(&d));
    let without = crate::common::render_ok(&frame(""), 2);
    assert_eq!(with[0].result.image.rgba, without.result.image.rgba);
    assert!(crate::common::alpha(&without).iter().any(|&a| a > 0.0));
}
