//! Surfaces that can never be seen are dropped as they arrive (`reyes::view`), and only
//! those: a bound must be outside the view at every time in the shutter, with the
//! object's and the camera's motion, the filter apron and the displacement bound counted.
//! Dropped surfaces still count as primitives and as frustum-culled.

use streak::internals::ri::{Context, Prim};
use streak::rib::{Diagnostics, parse};

/// The primitives a world keeps, with the arrival cull on, and how many it dropped.
fn kept(body: &str) -> (Vec<Prim>, u64) {
    let src =
        format!("Format 100 100 1\nProjection \"perspective\" \"fov\" [90]\nShutter 0 1\n{body}");
    let mut got = None;
    let mut d = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|s, _| got = Some((s.prims, s.arrival_culled))));
        ctx.set_arrival_cull(streak::internals::reyes::view::arrival_cull);
        parse(src.as_bytes(), "t.rib", &mut ctx, &mut d);
    }
    assert_eq!(d.errors, 0, "{:?}", d.items);
    got.expect("one world")
}

/// A unit square at depth `z` in front of a camera at the origin looking down +z.
fn square(z: f64) -> String {
    format!("Polygon \"P\" [-0.5 -0.5 {z} 0.5 -0.5 {z} 0.5 0.5 {z} -0.5 0.5 {z}]\n")
}

#[test]
fn behind_the_eye_is_dropped_and_counted() {
    let body = format!(
        "WorldBegin\n{}{}{}WorldEnd\n",
        square(-2.0),
        square(5.0),
        square(-9.0)
    );
    let (prims, culled) = kept(&body);
    assert_eq!(culled, 2);
    assert_eq!(prims.len(), 1);
    // The survivor keeps its place, so its ID is what it would be with nothing dropped.
    assert_eq!(prims[0].index, 1);

    let f = crate::common::render_ok(
        &format!("Format 100 100 1\nProjection \"perspective\" \"fov\" [90]\n{body}"),
        1,
    );
    assert_eq!(f.result.counts.primitives, 3);
    assert_eq!(f.result.counts.frustum_culled, 2);
    // The visible square covers the middle of the image (half-width 0.5 at depth 5 with a
    // 90 degree field of view: a tenth of the frame each side of the centre).
    let a = crate::common::alpha(&f);
    assert!(a[50 * 100 + 50] > 0.99, "{}", a[50 * 100 + 50]);
}

#[test]
fn moving_into_view_during_the_shutter_is_kept() {
    // Behind the eye at shutter open, in front of it at close.
    let body = format!(
        "WorldBegin\nMotionBegin [0 1] Translate 0 0 0 Translate 0 0 10 MotionEnd\n{}WorldEnd\n",
        square(-4.0)
    );
    let (prims, culled) = kept(&body);
    assert_eq!((prims.len(), culled), (1, 0));
}

#[test]
fn camera_motion_is_counted() {
    // The camera moves back by 10 during the shutter: a square 4 behind the eye at open is
    // 6 in front of it at close.
    let body = format!(
        "MotionBegin [0 1] Translate 0 0 0 Translate 0 0 10 MotionEnd\nWorldBegin\n{}WorldEnd\n",
        square(-4.0)
    );
    let (prims, culled) = kept(&body);
    assert_eq!((prims.len(), culled), (1, 0));
    // Without the motion the same square is never seen.
    let (prims, culled) = kept(&format!("WorldBegin\n{}WorldEnd\n", square(-4.0)));
    assert_eq!((prims.len(), culled), (0, 1));
}

#[test]
fn the_displacement_bound_is_counted() {
    // 0.2 behind the eye, but displacement may move it by up to 1.
    let body = format!(
        "WorldBegin\nAttribute \"displacementbound\" \"sphere\" [1]\n{}WorldEnd\n",
        square(-0.2)
    );
    let (prims, culled) = kept(&body);
    assert_eq!((prims.len(), culled), (1, 0));
}

#[test]
fn the_filter_apron_is_counted() {
    // At depth 1 the frame spans x in [-1, 1], 50 pixels a unit. A square whose left edge
    // is at 1.06 starts 3 pixels right of the frame, 2 once the split tree's allowance of
    // a micropolygon (one pixel at ShadingRate 1) is taken off: within a 6-pixel-wide box
    // filter's reach (3 pixels), beyond a 1-pixel box filter's (half a pixel).
    let sq = "Polygon \"P\" [1.06 -0.1 1 1.2 -0.1 1 1.2 0.1 1 1.06 0.1 1]\n";
    let wide = format!("PixelFilter \"box\" 6 6\nWorldBegin\n{sq}WorldEnd\n");
    assert_eq!(kept(&wide).0.len(), 1);
    let narrow = format!("PixelFilter \"box\" 1 1\nWorldBegin\n{sq}WorldEnd\n");
    let (prims, culled) = kept(&narrow);
    assert_eq!((prims.len(), culled), (0, 1));
}

#[test]
fn procedurals_are_never_dropped_on_arrival() {
    // Behind the eye, but a procedural counts as created and freed, and check-bounds
    // expands every one: it stays for the renderer to cull.
    let body = "WorldBegin\nProcedural \"DelayedReadArchive\" [\"none.rib\"] [-1 1 -1 1 -5 -4]\nWorldEnd\n";
    let (prims, culled) = kept(body);
    assert_eq!((prims.len(), culled), (1, 0));
}

#[test]
fn without_the_cull_every_primitive_is_kept() {
    let src = format!("WorldBegin\n{}WorldEnd\n", square(-2.0));
    let mut got = None;
    let mut d = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|s, _| {
            got = Some((s.prims.len(), s.arrival_culled))
        }));
        parse(src.as_bytes(), "t.rib", &mut ctx, &mut d);
    }
    assert_eq!(got, Some((1, 0)));
}

/// The diagnostics of `body` in a world, as text, with the arrival cull on or off.
fn messages(body: &str, cull: bool) -> (Vec<String>, u64) {
    let src = format!(
        "Format 100 100 1\nProjection \"perspective\" \"fov\" [90]\nWorldBegin\n{body}WorldEnd\n"
    );
    let mut culled = 0;
    let mut d = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|s, _| culled = s.arrival_culled));
        if cull {
            ctx.set_arrival_cull(streak::internals::reyes::view::arrival_cull);
        }
        parse(src.as_bytes(), "t.rib", &mut ctx, &mut d);
    }
    (d.items.iter().map(|m| m.to_string()).collect(), culled)
}

/// A polygon is put to the arrival cull before it is built, but only once every check
/// that reports bad input has passed: malformed geometry behind the eye, which the cull
/// would drop, still gets its located error, the same one as with no cull.
#[test]
fn malformed_polygons_behind_the_eye_still_report_their_errors() {
    // Four points behind a camera at the origin looking down +z.
    let p4 = "\"P\" [0 0 -5 1 0 -5 1 1 -5 0 1 -5]";
    let cases = [
        (
            format!("PointsPolygons [4] [0 1 2 9] {p4}\n"),
            "PointsPolygons: vertex index 9 is out of range (4 positions)",
        ),
        (
            format!("PointsPolygons [4] [0 1 2] {p4}\n"),
            "PointsPolygons: nvertices adds up to 4 but there are 3 vertex indices",
        ),
        (
            format!("PointsPolygons [2] [0 1] {p4}\n"),
            "PointsPolygons: every polygon needs at least 3 vertices",
        ),
        (
            format!("PointsPolygons [4] [0 1 -2 3] {p4}\n"),
            "PointsPolygons: negative vertex index",
        ),
        (
            format!("PointsPolygons [4] [0 1 2 3] {p4} \"Cs\" [1 0 0 0 1 0]\n"),
            "PointsPolygons: parameter `Cs` (varying color) has 2 values, PointsPolygons needs 4",
        ),
        (
            format!("PointsPolygons [4] [0 1 2 3] {p4} \"constant float Cs\" [1]\n"),
            "PointsPolygons: parameter `Cs` has the wrong type (constant float)",
        ),
        (
            "PointsPolygons [3] [0 1 2] \"Cs\" [1 0 0 0 1 0 0 0 1]\n".to_string(),
            "PointsPolygons: needs a \"P\" or \"Pw\" parameter",
        ),
        (
            "Polygon \"P\" [0 0 -5 1 0 -5]\n".to_string(),
            "Polygon: a polygon needs at least 3 vertices, not 2",
        ),
        (
            format!("GeneralPolygon [3 3] {p4}\n"),
            "GeneralPolygon: the loops have 6 vertices but P has 4",
        ),
        (
            format!("PointsGeneralPolygons [2] [4] [0 1 2 3] {p4}\n"),
            "PointsGeneralPolygons: nloops adds up to 2 but there are 1 loops",
        ),
    ];
    for (i, (body, want)) in cases.iter().enumerate() {
        // The request is on line 4, after Format, Projection and WorldBegin.
        let (with, culled) = messages(body, true);
        assert_eq!(with, vec![format!("t.rib:4:1: error: {want}")], "case {i}");
        assert_eq!(culled, 0, "case {i}: a request in error is not a primitive");
        assert_eq!(messages(body, false).0, with, "case {i}");
    }
    // A mesh of no faces is valid and draws nothing, culled or not: no message, and no
    // primitive to drop.
    for cull in [true, false] {
        let (none, culled) = messages(&format!("PointsPolygons [] [] {p4}\n"), cull);
        assert!(none.is_empty(), "{none:?}");
        assert_eq!(culled, 0);
    }
    // Well formed, the same primitive is dropped, with no message.
    let (none, culled) = messages(&format!("PointsPolygons [4] [0 1 2 3] {p4}\n"), true);
    assert!(none.is_empty(), "{none:?}");
    assert_eq!(culled, 1);
}

/// An unused parameter's warning is given whether or not the primitive is then dropped.
#[test]
fn warnings_of_culled_polygons_are_kept() {
    let body = "PointsPolygons [4] [0 1 2 3] \"P\" [0 0 -5 1 0 -5 1 1 -5 0 1 -5] \"uniform float zork\" [1]\n";
    let (with, culled) = messages(body, true);
    assert_eq!(culled, 1);
    assert_eq!(with, messages(body, false).0);
    assert_eq!(with.len(), 1, "{with:?}");
    assert!(with[0].contains("parameter `zork` is not used"), "{with:?}");
}
