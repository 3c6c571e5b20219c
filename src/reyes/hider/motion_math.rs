//! The motion math the moving paths share, on a micropolygon's corners and raster boxes
//! (`RasterRect`): where a linearly moving box meets a region (`live_interval`), raster
//! boxes of projected corners, how far a projected path bows off its chord, corners at a
//! time, and the slow-path depths (a projected triangle's plane, or the eye ray's hit when
//! a corner is at or behind the eye). A leaf: it uses only the camera, the raster
//! rectangle, the key search and the triangle of `hider`.

use glam::{Vec3, Vec4};

use super::Tri;
use crate::motion::segment;
use crate::reyes::camera::Camera;
use crate::reyes::grid::lean_boxes::ROUNDING_PER_PIXEL;
use crate::reyes::raster_rect::RasterRect;

/// The range of segment parameters u in [0, 1] where a box moving linearly from `a` to `b`,
/// grown by `grow`, overlaps `region`; None when it never does.
pub(super) fn live_interval(
    a: &RasterRect,
    b: &RasterRect,
    grow: f32,
    region: RasterRect,
) -> Option<(f32, f32)> {
    // Each condition, a lane, is p + u q >= c: a half-line in u. The lanes are
    // hi_x(u) >= region x0, -lo_x(u) >= -region x1, and likewise in y.
    let (va, vb) = (
        Vec4::new(a.x1, -a.x0, a.y1, -a.y0),
        Vec4::new(b.x1, -b.x0, b.y1, -b.y0),
    );
    let p = va + Vec4::splat(grow);
    let q = vb - va;
    let c = Vec4::new(region.x0, -region.x1, region.y0, -region.y1);
    let (rising, falling) = (q.cmpgt(Vec4::ZERO), q.cmplt(Vec4::ZERO));
    // A lane that does not move (or whose rate is NaN) either always holds or never does.
    if (!(rising | falling) & p.cmplt(c)).any() {
        return None;
    }
    let r = (c - p) / q;
    // The latest start and the earliest end. A NaN bound (infinite edges) fails both
    // comparisons and is passed over, as are bounds that 0 and 1 already beat, so the
    // selected values are never NaN and their extremes are exact.
    let lo = Vec4::select(rising & r.cmpgt(Vec4::ZERO), r, Vec4::ZERO).max_element();
    let hi = Vec4::select(falling & r.cmplt(Vec4::ONE), r, Vec4::ONE).min_element();
    // A little slack either side for rounding in the division.
    (lo <= hi + 1e-6).then_some((lo - 1e-6, hi + 1e-6))
}

/// The raster box of four homogeneous corners, four lanes at a time; None when one is at
/// or behind the eye.
pub(super) fn raster_box(h: &[Vec3; 4], perspective: bool, eye_eps: f32) -> Option<RasterRect> {
    let (mut xs, mut ys) = (
        Vec4::new(h[0].x, h[1].x, h[2].x, h[3].x),
        Vec4::new(h[0].y, h[1].y, h[2].y, h[3].y),
    );
    if perspective {
        let zs = Vec4::new(h[0].z, h[1].z, h[2].z, h[3].z);
        if zs.min_element() <= eye_eps {
            return None;
        }
        let iz = zs.recip();
        xs *= iz;
        ys *= iz;
    }
    Some(raster_corner_box(xs, ys))
}

/// The box of four projected corners (x and y in lanes), grown by a hair for rounding in
/// the f32 projection, so it still holds the micropolygon the f64 path would have drawn.
#[inline]
pub(super) fn raster_corner_box(xs: Vec4, ys: Vec4) -> RasterRect {
    let bb = RasterRect::new(
        xs.min_element(),
        xs.max_element(),
        ys.min_element(),
        ys.max_element(),
    );
    bb.grown(1e-4 * bb.longer_side().max(1.0) + ROUNDING_PER_PIXEL * bb.reach())
}

/// The hair a box lerped between boxes `a` and `b` needs beyond theirs, for the lerp's
/// own rounding: it works in the larger box's coordinates, so near the smaller one it
/// can be out by units in the last place of the larger (a micropolygon that crosses
/// thousands of pixels to end near the origin), more than that box's own hair allows.
#[inline]
pub(super) fn lerp_hair(a: &RasterRect, b: &RasterRect) -> f32 {
    ROUNDING_PER_PIXEL * a.reach().max(b.reach())
}

/// `general::segment_bow_rate` for one corner with homogeneous positions `a` and `b` at the ends of
/// a key segment `1 / inv` long; None when it reaches the eye plane.
#[inline]
pub(super) fn corner_bow_rate(a: Vec3, b: Vec3, inv: f32) -> Option<f32> {
    let zmin = a.z.min(b.z);
    if zmin <= 0.0 {
        return None;
    }
    let (dx, dy, dz) = ((b.x - a.x) * inv, (b.y - a.y) * inv, (b.z - a.z) * inv);
    let k = (dz * a.x - dx * a.z).abs().max((dz * a.y - dy * a.z).abs());
    Some(0.25 * dz.abs() * k / (zmin * zmin * zmin))
}

/// A micropolygon's four camera-space vertices at time `t` (one key search).
#[inline(always)]
pub(super) fn verts_at(pos: &[Vec<Vec3>], times: &[f64], idx: &[usize; 4], t: f64) -> [Vec3; 4] {
    if pos.len() > 1 {
        let (s, u) = segment(times, t);
        let (a, b, u) = (&pos[s], &pos[s + 1], u as f32);
        [
            a[idx[0]].lerp(b[idx[0]], u),
            a[idx[1]].lerp(b[idx[1]], u),
            a[idx[2]].lerp(b[idx[2]], u),
            a[idx[3]].lerp(b[idx[3]], u),
        ]
    } else {
        let a = &pos[0];
        [a[idx[0]], a[idx[1]], a[idx[2]], a[idx[3]]]
    }
}

/// The depth at raster `(x, y)` of the plane of triangle a b d (`in_first`) or a d c of
/// projected corners `r`, falling back to the other triangle when that one is degenerate:
/// the slow path, for orthographic views and slivers whose Cramer depth lost precision.
/// None when `(x, y)` lies outside the corners' box: the homogeneous edge test can call a
/// point on the line through a sliver inside, far past its ends, as the sliver's edge
/// values are all rounding there.
pub(super) fn triangle_depth(r: [[f32; 3]; 4], in_first: bool, x: f32, y: f32) -> Option<f32> {
    let (xs, ys) = (
        Vec4::new(r[0][0], r[1][0], r[2][0], r[3][0]),
        Vec4::new(r[0][1], r[1][1], r[2][1], r[3][1]),
    );
    if !raster_corner_box(xs, ys).holds_point(x, y) {
        return None;
    }
    let first = Tri::new(r[0], r[1], r[3]);
    let second = || Tri::new(r[0], r[3], r[2]);
    let tri = if in_first {
        first.or_else(second)
    } else {
        second().or(first)
    };
    tri.map(|t| t.plane_depth([x, y]))
}

/// The depth at which the eye ray through raster `(x, y)` meets the micropolygon with
/// camera-space corners `v` (triangles 0-1-3 and 0-3-2, as `triangle_depth`), for a
/// micropolygon with a corner at or behind the eye plane, which cannot be projected. Its
/// part in front is still seen; skipping it would leave a hole while it straddles the
/// plane. The nearer hit in front of the eye, or None.
pub(super) fn ray_quad_depth(cam: &Camera, v: [Vec3; 4], x: f32, y: f32) -> Option<f32> {
    if !cam.perspective {
        return None;
    }
    let d = glam::DVec3::new(
        (x as f64 - cam.bx) / cam.ax,
        (y as f64 - cam.by) / cam.ay,
        1.0,
    );
    let p = v.map(|c| c.as_dvec3());
    // Moller-Trumbore; with d.z = 1 the ray parameter is the camera depth.
    let hit = |a: glam::DVec3, b: glam::DVec3, c: glam::DVec3| {
        let (e1, e2) = (b - a, c - a);
        let q = d.cross(e2);
        let det = e1.dot(q);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let s = -a;
        let beta = s.dot(q) / det;
        let r = s.cross(e1);
        let gamma = d.dot(r) / det;
        let z = e2.dot(r) / det;
        (beta >= 0.0 && gamma >= 0.0 && beta + gamma <= 1.0 && z > cam.eye_eps).then_some(z)
    };
    let near = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    near(hit(p[0], p[1], p[3]), hit(p[0], p[3], p[2])).map(|z| z as f32)
}

/// Whether homogeneous raster points `points` (raster position times depth, and depth)
/// all lie outside the part of the view in front of the eye that reaches pixel region
/// `region` (with a pixel of slack): then so does every convex combination of them, and a
/// micropolygon whose corners at two keys all pass is out of the region over the whole
/// segment, since its homogeneous corners are linear in time between keys.
///
/// That view is the region's pyramid (x0 z <= hx <= x1 z, likewise in y) cut by the plane
/// z = `eye_eps`. A side plane alone does not separate a point that has passed behind the
/// eye, where the pyramid's mirror image lies; a plane through the meeting line of a side
/// plane and the eye plane, tilted towards the eye, can: the points are separated when, for
/// one side, some λ >= 0 makes side(p) + λ (z - eye_eps) negative at all of them.
pub(super) fn outside_region_view(points: &[Vec3], region: RasterRect, eye_eps: f32) -> bool {
    let RasterRect { x0, x1, y0, y1 } = region.grown(1.0);
    let sides: [&dyn Fn(&Vec3) -> f32; 4] = [
        &|p| p.x - x0 * p.z,
        &|p| x1 * p.z - p.x,
        &|p| p.y - y0 * p.z,
        &|p| y1 * p.z - p.y,
    ];
    // A point that is not finite is never out of view.
    if !points.iter().all(|p| p.is_finite()) {
        return false;
    }
    sides.iter().any(|side| {
        // The bounds on λ each point sets.
        let (mut lo, mut hi) = (0.0f32, f32::INFINITY);
        for p in points {
            let (f, dz) = (side(p), p.z - eye_eps);
            if f >= 0.0 {
                // Inside the side's half-space: only a point behind the eye plane can be
                // tilted out, and then by a large enough λ.
                if dz >= 0.0 {
                    return false;
                }
                lo = lo.max(f / -dz);
            } else if dz > 0.0 {
                hi = hi.min(-f / dz);
            }
        }
        // A hair of room against rounding in the quotients.
        lo * (1.0 + 1e-4) < hi
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    const REGION: RasterRect = RasterRect::new(100.0, 116.0, 50.0, 66.0);
    const EPS: f32 = 1e-3;

    /// Whether some convex combination of `points` that is in front of the eye projects
    /// into the region (with its pixel of slack), tried at random weights.
    fn seen(points: &[Vec3], rng: &mut Rng) -> bool {
        let RasterRect { x0, x1, y0, y1 } = REGION.grown(1.0);
        (0..4000).any(|_| {
            // Sharp weights reach the corners and edges, where the view is usually met.
            let w: Vec<f32> = points.iter().map(|_| rng.next_f32().powi(8)).collect();
            let sum: f32 = w.iter().sum();
            let p = points
                .iter()
                .zip(&w)
                .fold(Vec3::ZERO, |acc, (&p, &w)| acc + p * (w / sum));
            p.z > EPS && (x0..=x1).contains(&(p.x / p.z)) && (y0..=y1).contains(&(p.y / p.z))
        })
    }

    /// Homogeneous raster point of raster position (x, y) at depth z.
    fn at(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x * z, y * z, z)
    }

    #[test]
    fn a_corner_passing_behind_the_eye_off_to_one_side_is_out_of_view() {
        // In front, left of the region at its middle row; it passes the eye plane heading
        // left and ends behind the eye, where its homogeneous point lies inside the left
        // side's half-space (the pyramid's mirror image). That side alone does not
        // separate it, the side tilted towards the eye does.
        let (a, b) = (at(20.0, 58.0, 5.0), Vec3::new(-300.0, -290.0, -5.0));
        assert!(b.x - (REGION.x0 - 1.0) * b.z > 0.0);
        assert!(outside_region_view(&[a, b], REGION, EPS));
        assert!(!seen(&[a, b], &mut Rng::new(1)));
    }

    #[test]
    fn a_corner_passing_the_eye_plane_towards_the_region_is_in_view() {
        // From raster (60, 58) at depth 5 it heads right as it nears the eye plane, and
        // sweeps through the region on the way.
        let (a, b) = (at(60.0, 58.0, 5.0), Vec3::new(900.0, -290.0, -5.0));
        assert!(seen(&[a, b], &mut Rng::new(2)));
        assert!(!outside_region_view(&[a, b], REGION, EPS));
    }

    /// A sliver's slow-path depth is given only within its corners' box: on the line
    /// through it, past its ends, the homogeneous edge test can call a point inside.
    #[test]
    fn a_sliver_has_no_depth_past_its_ends() {
        let r = [
            [0.0, 0.0, 5.0],
            [10.0, 5.0002, 5.1],
            [0.0002, 0.0, 5.0],
            [10.0, 5.0, 5.1],
        ];
        assert_eq!(triangle_depth(r, true, 20.0, 10.0), None);
        assert_eq!(triangle_depth(r, false, -6.0, -3.0), None);
        // Within the box the plane's depth still comes back, between the corners'.
        let z = triangle_depth(r, true, 5.0, 2.5).expect("inside the box");
        assert!((5.0..=5.1).contains(&z), "{z}");
    }

    #[test]
    fn points_all_behind_the_eye_are_out_of_view_and_a_visible_one_is_not() {
        let behind = [Vec3::new(1.0, 2.0, -1.0), Vec3::new(-300.0, 900.0, -0.5)];
        assert!(outside_region_view(&behind, REGION, EPS));
        let inside = [at(108.0, 58.0, 2.0), Vec3::new(5.0, 5.0, -3.0)];
        assert!(!outside_region_view(&inside, REGION, EPS));
        let nan = [Vec3::new(f32::NAN, 0.0, 1.0)];
        assert!(!outside_region_view(&nan, REGION, EPS));
    }

    /// Whenever the test says a set of points is out of view, no convex combination in
    /// front of the eye projects into the region: checked on random sets, some of them
    /// behind the eye.
    #[test]
    fn out_of_view_never_hides_a_point_in_view() {
        let mut rng = Rng::new(7);
        let (mut said_out, mut cases) = (0, 0);
        while cases < 3000 {
            let n = 2 + (rng.next_f32() * 7.0) as usize;
            let pts: Vec<Vec3> = (0..n)
                .map(|_| {
                    let z = rng.next_f32() * 12.0 - 4.0;
                    let (x, y) = (
                        rng.next_f32() * 400.0 - 100.0,
                        rng.next_f32() * 300.0 - 80.0,
                    );
                    Vec3::new(x * z.abs().max(0.1), y * z.abs().max(0.1), z)
                })
                .collect();
            cases += 1;
            if outside_region_view(&pts, REGION, EPS) {
                said_out += 1;
                assert!(!seen(&pts, &mut rng), "{pts:?}");
            }
        }
        // The check does say "out" often enough for this to test something.
        assert!(said_out > 300, "{said_out}");
    }

    #[test]
    fn live_interval_is_where_a_moving_box_meets_the_region() {
        // x from [0, 1] to [10, 11]; the region's x is [4, 6]: u from 0.3 to 0.6.
        let rect = RasterRect::new;
        let (a, b) = (rect(0.0, 1.0, 0.0, 1.0), rect(10.0, 11.0, 0.0, 1.0));
        let (u0, u1) = live_interval(&a, &b, 0.0, rect(4.0, 6.0, -5.0, 5.0)).unwrap();
        assert!(
            (u0 - 0.3).abs() < 1e-5 && (u1 - 0.6).abs() < 1e-5,
            "{u0} {u1}"
        );
        // Growing the box by 1 widens it by 0.1 each side.
        let (u0, u1) = live_interval(&a, &b, 1.0, rect(4.0, 6.0, -5.0, 5.0)).unwrap();
        assert!(
            (u0 - 0.2).abs() < 1e-5 && (u1 - 0.7).abs() < 1e-5,
            "{u0} {u1}"
        );
        // Never in y; never reached in x; a still box inside.
        assert!(live_interval(&a, &b, 0.0, rect(4.0, 6.0, 3.0, 5.0)).is_none());
        assert!(live_interval(&a, &b, 0.0, rect(20.0, 30.0, -5.0, 5.0)).is_none());
        assert_eq!(
            live_interval(&a, &a, 0.0, rect(0.5, 6.0, -5.0, 5.0)).map(|r| r.0 <= 0.0 && r.1 >= 1.0),
            Some(true)
        );
    }

    /// On random boxes, growths and regions, some with edges that do not move: every u at
    /// which the lerped box meets the region lies in the interval, and every u well inside
    /// the interval is one at which it does.
    #[test]
    fn live_interval_holds_every_meeting_and_no_more() {
        let mut rng = crate::sample::Rng::new(41);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut met, mut missed) = (0, 0);
        for case in 0..3000 {
            let mut side = |still: bool, at: f32| {
                let lo = at + 4.0 * r();
                let w = 2.0 * r().abs();
                let d = if still { 0.0 } else { 8.0 * r() };
                ([lo, lo + w], [lo + d, lo + w + d])
            };
            let (ax, bx) = side(case % 7 == 0, 0.0);
            let (ay, by) = side(case % 11 == 0, 0.0);
            let (a, b) = ([ax[0], ax[1], ay[0], ay[1]], [bx[0], bx[1], by[0], by[1]]);
            let grow = if case % 3 == 0 { 0.0 } else { r().abs() };
            let (x0, y0) = (3.0 * r(), 3.0 * r());
            let region = [x0, x0 + 1.0 + r().abs(), y0, y0 + 1.0 + r().abs()];
            let rect = |e: [f32; 4]| RasterRect::new(e[0], e[1], e[2], e[3]);
            let live = live_interval(&rect(a), &rect(b), grow, rect(region));
            // Edge by edge, `[x0, x1, y0, y1]`.
            for k in 0..=64 {
                let u = k as f32 / 64.0;
                let at = |q: usize| a[q] + u * (b[q] - a[q]);
                let meets = |e: f32| {
                    at(1) + grow >= region[0] + e
                        && at(0) - grow <= region[1] - e
                        && at(3) + grow >= region[2] + e
                        && at(2) - grow <= region[3] - e
                };
                if meets(0.0) {
                    met += 1;
                    let (lo, hi) = live.expect("meets somewhere, so an interval");
                    assert!(u >= lo && u <= hi, "case {case}: u {u} outside {lo}..{hi}");
                } else {
                    missed += 1;
                }
                if let Some((lo, hi)) = live
                    && u > lo + 1e-3
                    && u < hi - 1e-3
                {
                    assert!(meets(-1e-3), "case {case}: u {u} inside {lo}..{hi} misses");
                }
            }
        }
        assert!(
            met > 10_000 && missed > 10_000,
            "{met} met, {missed} missed"
        );
    }
}
