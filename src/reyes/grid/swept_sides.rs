//! The slanted sides of the region a moving micropolygon sweeps over a key segment.
//!
//! Within a key segment each corner's homogeneous raster position is linear in time, so
//! while it stays in front of the eye its projection runs along the straight raster segment
//! between its two key projections. The micropolygon at any time in the segment is two
//! triangles of its corners then, so it lies in the convex hull of its eight key corners.
//! Its motion box (`Grid::shutter_box`) is that hull's bounding box: for a micropolygon
//! streaking diagonally (a surface rushing at the eye, whose micropolygons fly out from the
//! centre of view) the box is mostly empty, and a bucket in its corner would do a visit's
//! set-up for nothing. The hull's slanted sides let such buckets pass it by.

use glam::Vec4;

use crate::reyes::raster_rect::RasterRect;

/// Up to four slanted sides of a micropolygon's swept hull, as lanes: the hull lies where
/// `nx x + ny y <= c` on every lane. Unused lanes hold `0 <= 1`, which every point meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweptSides {
    nx: Vec4,
    ny: Vec4,
    c: Vec4,
}

impl SweptSides {
    /// Sides that hold everywhere: for a micropolygon with a corner at or behind the eye
    /// at a key, or not finite, whose path is not bounded by its key projections.
    pub const EVERYWHERE: SweptSides = SweptSides {
        nx: Vec4::ZERO,
        ny: Vec4::ZERO,
        c: Vec4::ONE,
    };

    /// The slanted sides of the convex hull of the raster points `pts` (a micropolygon's
    /// corners at both keys of a segment), each moved out by a hair for the f32 rounding of
    /// the hider's positions at sample times: the same hair as the motion box's
    /// (`grid::quad_motion_box`), a thousandth of the hull's longer extent. Sides within a
    /// hundredth of a radian of an axis are left out: the motion box already holds them.
    pub fn of_hull(pts: &[[f32; 2]; 8]) -> SweptSides {
        if pts.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return SweptSides::EVERYWHERE;
        }
        let (hull, count) = convex_hull(pts);
        let hull = &hull[..count];
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for p in pts {
            (x0, x1) = (x0.min(p[0]), x1.max(p[0]));
            (y0, y1) = (y0.min(p[1]), y1.max(p[1]));
        }
        let hair = 1e-3 * (x1 - x0).max(y1 - y0).max(1.0);
        // Each slanted side with its length, longest first.
        let mut sides = [(0.0f32, [0.0f32; 2]); 8];
        let mut found = 0;
        for i in 0..hull.len() {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = (dx * dx + dy * dy).sqrt();
            if len <= 0.0 || dx.abs().min(dy.abs()) < 1e-2 * len {
                continue;
            }
            // The outward normal of a counter-clockwise hull (in x right, y up terms).
            sides[found] = (len, [dy / len, -dx / len]);
            found += 1;
        }
        let sides = &mut sides[..found];
        sides.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        let mut out = SweptSides::EVERYWHERE;
        for (lane, (_, n)) in sides.iter().take(4).enumerate() {
            // The offset from every point, not just the side's ends, so that rounding in
            // the normal cannot leave a point outside.
            let c = pts
                .iter()
                .map(|p| n[0] * p[0] + n[1] * p[1])
                .fold(f32::MIN, f32::max);
            out.nx[lane] = n[0];
            out.ny[lane] = n[1];
            out.c[lane] = c + hair;
        }
        out
    }

    /// Whether rectangle `r` can meet the hull: false when it lies wholly beyond one side.
    #[inline]
    pub fn meets(&self, r: &RasterRect) -> bool {
        let (cx, cy) = (0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1));
        let (hw, hh) = (0.5 * (r.x1 - r.x0), 0.5 * (r.y1 - r.y0));
        // The rectangle's least reach along each side's normal.
        let nearest = self.nx * cx + self.ny * cy - (self.nx.abs() * hw + self.ny.abs() * hh);
        !nearest.cmpgt(self.c).any()
    }
}

/// The convex hull of `pts`, counter-clockwise, without collinear points (Andrew's
/// monotone chain), and how many points it has: a hull of eight points has at most eight.
fn convex_hull(pts: &[[f32; 2]; 8]) -> ([[f32; 2]; 8], usize) {
    let mut p = *pts;
    p.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    // Lower chain left to right, then upper chain right to left; each chain's last point
    // is the other's first, so the chains together hold at most nine before that is
    // dropped.
    let mut hull = [[0.0f32; 2]; 17];
    let mut n = 0;
    for pass in 0..2 {
        let start = n;
        for i in 0..8 {
            let q = if pass == 0 { p[i] } else { p[7 - i] };
            while n >= start + 2 && cross(hull[n - 2], hull[n - 1], q) <= 0.0 {
                n -= 1;
            }
            hull[n] = q;
            n += 1;
        }
        n -= 1;
    }
    let mut out = [[0.0f32; 2]; 8];
    let n = n.min(8);
    out[..n].copy_from_slice(&hull[..n]);
    (out, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    fn rect(x0: f32, x1: f32, y0: f32, y1: f32) -> RasterRect {
        RasterRect { x0, x1, y0, y1 }
    }

    /// A unit square at the origin and the same square moved to (100, 100): the streak is
    /// diagonal, so a bucket at (80, 10) is inside the motion box but beyond the sides.
    fn diagonal_streak() -> [[f32; 2]; 8] {
        let sq = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        std::array::from_fn(|k| {
            let p = sq[k % 4];
            let off = if k < 4 { 0.0 } else { 100.0 };
            [p[0] + off, p[1] + off]
        })
    }

    #[test]
    fn a_bucket_off_a_diagonal_streak_is_passed_by_and_one_on_it_is_not() {
        let s = SweptSides::of_hull(&diagonal_streak());
        assert!(!s.meets(&rect(80.0, 96.0, 0.0, 16.0)));
        assert!(!s.meets(&rect(0.0, 16.0, 80.0, 96.0)));
        assert!(s.meets(&rect(48.0, 64.0, 48.0, 64.0)));
        // The corner buckets the streak starts and ends in.
        assert!(s.meets(&rect(-16.0, 0.5, -16.0, 0.5)));
        assert!(s.meets(&rect(100.5, 116.0, 100.5, 116.0)));
    }

    #[test]
    fn axis_aligned_motion_has_no_slanted_sides() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        let pts = std::array::from_fn(|k| {
            let p = sq[k % 4];
            [p[0] + if k < 4 { 0.0 } else { 50.0 }, p[1]]
        });
        assert_eq!(SweptSides::of_hull(&pts), SweptSides::EVERYWHERE);
    }

    #[test]
    fn a_corner_at_the_eye_leaves_the_sides_everywhere() {
        let mut pts = diagonal_streak();
        pts[5] = [f32::NAN, 3.0];
        assert_eq!(SweptSides::of_hull(&pts), SweptSides::EVERYWHERE);
        pts[5] = [f32::INFINITY, 3.0];
        assert_eq!(SweptSides::of_hull(&pts), SweptSides::EVERYWHERE);
    }

    /// Containment: random quads at two keys (moved, and grown as a surface rushing at the
    /// eye grows), and points of the quad with each corner somewhere on its straight path
    /// (as a projected straight homogeneous path runs, at its own rate), each inside a tiny
    /// rectangle: every rectangle holding such a point meets the sides. And the sides do
    /// cut: bucket-sized rectangles placed at random in the motion box are often passed by.
    #[test]
    fn every_point_the_micropolygon_reaches_is_within_its_sides() {
        let mut rng = Rng::new(0x5eed);
        let mut passed_by = 0;
        for _ in 0..2000 {
            let mut r = || rng.next_f32();
            let scale = 10f32.powf(4.0 * r() - 1.0);
            let base = [r() * 2000.0 - 1000.0, r() * 2000.0 - 1000.0];
            let quad: [[f32; 2]; 4] =
                std::array::from_fn(|_| [base[0] + scale * r(), base[1] + scale * r()]);
            let travel = [(r() - 0.5) * 400.0 * scale, (r() - 0.5) * 400.0 * scale];
            let grow = 1.0 + 3.0 * r();
            let end: [[f32; 2]; 4] = std::array::from_fn(|c| {
                [
                    base[0] + travel[0] + grow * (quad[c][0] - base[0]),
                    base[1] + travel[1] + grow * (quad[c][1] - base[1]),
                ]
            });
            let pts: [[f32; 2]; 8] =
                std::array::from_fn(|k| if k < 4 { quad[k] } else { end[k - 4] });
            let sides = SweptSides::of_hull(&pts);
            for _ in 0..50 {
                // Each corner at its own place on its path (perspective moves corners
                // along their segments at different rates), then a point of one triangle.
                let at: [[f32; 2]; 4] = std::array::from_fn(|c| {
                    let f = r();
                    [
                        quad[c][0] + f * (end[c][0] - quad[c][0]),
                        quad[c][1] + f * (end[c][1] - quad[c][1]),
                    ]
                });
                let (mut a, mut b) = (r(), r());
                if a + b > 1.0 {
                    (a, b) = (1.0 - a, 1.0 - b);
                }
                let tri = if r() < 0.5 { [0, 1, 3] } else { [0, 3, 2] };
                let p = [
                    at[tri[0]][0]
                        + a * (at[tri[1]][0] - at[tri[0]][0])
                        + b * (at[tri[2]][0] - at[tri[0]][0]),
                    at[tri[0]][1]
                        + a * (at[tri[1]][1] - at[tri[0]][1])
                        + b * (at[tri[2]][1] - at[tri[0]][1]),
                ];
                let e = 1e-4 * scale;
                assert!(
                    sides.meets(&rect(p[0] - e, p[0] + e, p[1] - e, p[1] + e)),
                    "point {p:?} of a micropolygon swept over {pts:?} is beyond its sides"
                );
            }
            // A bucket-sized rectangle somewhere in the motion box.
            let (lo, hi) = pts
                .iter()
                .fold(([f32::MAX; 2], [f32::MIN; 2]), |(lo, hi), p| {
                    (
                        [lo[0].min(p[0]), lo[1].min(p[1])],
                        [hi[0].max(p[0]), hi[1].max(p[1])],
                    )
                });
            let (x, y) = (lo[0] + r() * (hi[0] - lo[0]), lo[1] + r() * (hi[1] - lo[1]));
            if !sides.meets(&rect(x, x + scale, y, y + scale)) {
                passed_by += 1;
            }
        }
        // Diagonal travel is the usual case here, so many such rectangles miss the hull.
        assert!(passed_by > 200, "only {passed_by} of 2000 passed by");
    }
}
