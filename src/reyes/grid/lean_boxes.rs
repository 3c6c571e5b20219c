//! The lean boxes of a moving grid: per micropolygon of a two-key grid (or of one key
//! segment of a grid with more keys), its raster boxes at the segment's two keys grown by
//! how far its projected corners can bow off their chords, and its facing. The grid makes
//! them once (`make_grid`, for `Grid::lean`) and the hider's lean path reads them
//! (`hider::lean`, and `hider::segments`, a segment at a time per bucket), so they sit
//! here, below both: this module uses only the camera, the raster rectangle and its
//! parent's corner indices.

use glam::{BVec4A, Mat4, Vec3, Vec4};

use super::corners;
use super::swept_sides::SweptSides;
use crate::reyes::camera::Camera;
use crate::reyes::raster_rect::RasterRect;

/// How far, per pixel of distance from the raster origin, a box is grown beyond its hair
/// (`hider::motion_math::raster_corner_box`)
/// for the rounding of the f32 lerps and subtractions that place it at a sample's time:
/// about eight units in the last place. A fast micropolygon's box thousands of pixels
/// from where it started is lerped from coordinates that large.
pub(in crate::reyes) const ROUNDING_PER_PIXEL: f32 = 1e-6;

/// The bow (pixels) the lean path always takes. Beyond it, and beyond `LINEAR_BOW_PER_SIZE`
/// of the micropolygon's size, the general path's per-stratum boxes, exact at the stratum
/// ends, test so many fewer samples that they pay for their cost per test.
pub(in crate::reyes) const MAX_LINEAR_BOW: f32 = 0.25;

/// The bow the lean path takes as a share of the micropolygon's smaller side at either key
/// (its raster box's width or height). Its box grows by the bow on every side, so it tests
/// up to about (1 + 2 × this)² times the samples of an exact box, but a test of the general
/// path costs many lean ones. On grid100 (the reference scene's 3-key paths in depth, at
/// 320×240 and 4×4 samples) shares of 0.5, 2 and 4 took 3.02, 2.70 and 2.68 G
/// instructions, against 3.23 G with none; a square rushing at the eye, whose bows far
/// exceed either, took 3% more with any of them.
pub(in crate::reyes) const LINEAR_BOW_PER_SIZE: f32 = 2.0;

/// A two-key grid's per-micropolygon set-up for the lean path, made once with the grid
/// (`Grid::lean`): every bucket the grid sweeps through used to redo it (the projections,
/// the chord bows and the boxes), about a quarter of a lean micropolygon's instructions in
/// each on spheres400-moving. It also stands for the grid's `Grid::motion_box`, which such a
/// grid does not keep.
#[derive(Debug, Default)]
pub struct LeanBoxes {
    /// Per micropolygon the lean path takes: its raster boxes at the two keys, each grown
    /// by how far its corners' projected paths can bow off their chords over the segment
    /// (so the box at segment parameter u is the lerp of the two, and their union holds it
    /// over the shutter). Per other micropolygon (a corner at or behind the eye at a key,
    /// or a bow the lean path refuses): its motion box, twice. Empty unless the grid has
    /// exactly two keys and the second is later (as `hider::general::MovingFrame` decides
    /// which grids have a segment the lean path can take).
    pub boxes: Vec<[RasterRect; 2]>,
    /// Per micropolygon: `LEAN` when the lean path takes it, and `AWAY` when its grid is
    /// two-sided and it faces away from the eye at the first key (`hider::faces_away`),
    /// for `hider::moving::hidden_behind`.
    pub flags: Vec<u8>,
    /// Per micropolygon of a two-key grid when the lean path refuses some of them: for
    /// each refused one the slanted sides of the hull it sweeps (`SweptSides`), which let
    /// the buckets in the empty corners of its motion box pass it by before the general
    /// path's set-up; `SweptSides::EVERYWHERE` for the others. Empty when none is refused.
    pub sides: Vec<SweptSides>,
}

impl LeanBoxes {
    pub const LEAN: u8 = 1;
    pub const AWAY: u8 = 2;

    /// Bytes held, for the memory report.
    pub fn bytes(&self) -> usize {
        self.boxes.len() * 32 + self.flags.len() + self.sides.len() * size_of::<SweptSides>()
    }

    /// Micropolygon `m`'s box over the shutter, None past the table.
    #[inline]
    pub fn shutter_box(&self, m: usize) -> Option<RasterRect> {
        let [a, b] = self.boxes.get(m)?;
        Some(a.union(*b))
    }

    /// The box of every micropolygon's boxes (`RasterRect::EMPTY` for none).
    pub fn grid_box(&self) -> RasterRect {
        self.boxes
            .iter()
            .fold(RasterRect::EMPTY, |acc, [a, b]| acc.union(a.union(*b)))
    }
}

/// `LeanBoxes` for a grid of `nu` by `nv` micropolygons with vertices `pos` at key times
/// `times` and `Grid::away_sign` `away_sign`; `motion_box` gives a refused micropolygon's
/// `Grid::motion_box` from its corners. A corner's bow is how far its projected path bows
/// off its chord, per unit time squared (see `hider::general::segment_bow_rate`), times the
/// segment's length squared.
pub fn lean_boxes(
    cam: &Camera,
    (pos, times): (&[Vec<Vec3>], &[f32]),
    (nu, nv): (usize, usize),
    motion_box: impl Fn([usize; 4]) -> RasterRect,
    away_sign: f32,
) -> LeanBoxes {
    let ([p0, p1], &[t0, t1]) = (pos, times) else {
        return LeanBoxes::default();
    };
    let mut out = segment_lean_boxes(cam, ([p0, p1], (t0, t1)), (nu, nv), motion_box, away_sign);
    if out.flags.iter().any(|&f| f & LeanBoxes::LEAN == 0) {
        out.sides = refused_sides(cam, [p0, p1], (nu, nv), &out.flags);
    }
    out
}

/// `LeanBoxes::sides` of a two-key grid whose vertices are `p0` and `p1` at its keys, for
/// the micropolygons that `flags` say the lean path refuses.
fn refused_sides(
    cam: &Camera,
    [p0, p1]: [&[Vec3]; 2],
    (nu, nv): (usize, usize),
    flags: &[u8],
) -> Vec<SweptSides> {
    let raster = cam.raster_map();
    let eye_eps = cam.eye_eps as f32;
    // A corner at or behind the eye plane at a key is not finite here, which leaves its
    // micropolygon's sides everywhere.
    let project = |p: Vec3| {
        let h = raster.homogeneous(p);
        match cam.perspective {
            true if h.z > eye_eps => [h.x / h.z, h.y / h.z],
            true => [f32::NAN; 2],
            false => [h.x, h.y],
        }
    };
    let w = nu + 1;
    let mut out = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            if flags[j * nu + i] & LeanBoxes::LEAN != 0 {
                out.push(SweptSides::EVERYWHERE);
                continue;
            }
            let idx = corners(w, i, j);
            let pts = std::array::from_fn(|k| {
                let key = if k < 4 { p0 } else { p1 };
                project(key[idx[k % 4]])
            });
            out.push(SweptSides::of_hull(&pts));
        }
    }
    out
}

/// `lean_boxes` for one key segment from `t0` to `t1`, whose vertices are `p0` and `p1`
/// at its ends: a two-key grid's only segment, or one segment of a grid with more keys
/// (`hider::segments`), or a run of a grid's rows (then `p0` and `p1` hold just their
/// vertices, and `nv` counts just those rows). Empty when the segment has no length.
pub(in crate::reyes) fn segment_lean_boxes(
    cam: &Camera,
    ([p0, p1], (t0, t1)): ([&[Vec3]; 2], (f32, f32)),
    (nu, nv): (usize, usize),
    motion_box: impl Fn([usize; 4]) -> RasterRect,
    away_sign: f32,
) -> LeanBoxes {
    if t1 <= t0 {
        return LeanBoxes::default();
    }
    let inv = 1.0 / (t1 - t0);
    let v = ProjectedVertices::new(cam, [p0, p1], inv);
    let span = 1.0 / inv;
    let w = nu + 1;
    let mut out = LeanBoxes {
        boxes: Vec::with_capacity(nu * nv),
        flags: Vec::with_capacity(nu * nv),
        sides: Vec::new(),
    };
    // Four micropolygons of a row at a time, a micropolygon a lane: its corners are four
    // runs of the vertex arrays (this row's and the next one's, from its own column and
    // from the next), which whole-vector loads read. Every lane's operations are the
    // scalar ones in the same order, so lanes and scalars give the same boxes.
    for j in 0..nv {
        for i in (0..nu).step_by(4) {
            let at = [
                j * w + i,
                j * w + i + 1,
                (j + 1) * w + i,
                (j + 1) * w + i + 1,
            ];
            let runs = |a: &[f32]| at.map(|k| Vec4::from_slice(&a[k..k + 4]));
            let ([x0a, x0b, x0c, x0d], [y0a, y0b, y0c, y0d]) = (runs(&v.x[0]), runs(&v.y[0]));
            let away = if away_sign != 0.0 {
                let du = [x0b - x0a + x0d - x0c, y0b - y0a + y0d - y0c];
                let dv = [x0c - x0a + x0d - x0b, y0c - y0a + y0d - y0b];
                (Vec4::splat(away_sign) * (du[0] * dv[1] - du[1] * dv[0])).cmpgt(Vec4::ZERO)
            } else {
                BVec4A::FALSE
            };
            let bows = runs(&v.bow);
            let grow = bows[0]
                .max(bows[1])
                .max(bows[2].max(bows[3]))
                .max(Vec4::ZERO)
                * span
                * span;
            // A NaN bow (a corner at or behind the eye, or not finite) refuses the lane.
            let bows_nan = bows.iter().fold(BVec4A::FALSE, |m, b| m | b.is_nan_mask());
            let corner_box = |x: [Vec4; 4], y: [Vec4; 4]| {
                [
                    x[0].min(x[1]).min(x[2].min(x[3])),
                    x[0].max(x[1]).max(x[2].max(x[3])),
                    y[0].min(y[1]).min(y[2].min(y[3])),
                    y[0].max(y[1]).max(y[2].max(y[3])),
                ]
            };
            let (bb0, bb1) = (
                corner_box([x0a, x0b, x0c, x0d], [y0a, y0b, y0c, y0d]),
                corner_box(runs(&v.x[1]), runs(&v.y[1])),
            );
            // Both keys' boxes take the hair for the larger reach (`RasterRect::reach`, a
            // lane a micropolygon): the box at a sample's time is lerped between them, in
            // the larger one's coordinates (`hider::motion_math::lerp_hair`).
            let reach_of = |bb: &[Vec4; 4]| {
                bb[0]
                    .abs()
                    .max(bb[1].abs())
                    .max(bb[2].abs().max(bb[3].abs()))
            };
            let reach = reach_of(&bb0).max(reach_of(&bb1));
            let key_boxes = |bb: [Vec4; 4]| {
                // `raster_corner_box`'s hair, then the bow.
                let e = Vec4::splat(1e-4) * (bb[1] - bb[0]).max(bb[3] - bb[2]).max(Vec4::ONE)
                    + Vec4::splat(ROUNDING_PER_PIXEL) * reach;
                let cols = Mat4::from_cols(
                    bb[0] - e - grow,
                    bb[1] + e + grow,
                    bb[2] - e - grow,
                    bb[3] + e + grow,
                );
                (cols.transpose(), (bb[1] - bb[0]).min(bb[3] - bb[2]))
            };
            let (k0, size0) = key_boxes(bb0);
            let (k1, size1) = key_boxes(bb1);
            let allowed = (Vec4::splat(LINEAR_BOW_PER_SIZE) * size0.min(size1))
                .max(Vec4::splat(MAX_LINEAR_BOW));
            let refused = (bows_nan | grow.cmpgt(allowed)).bitmask();
            let away = away.bitmask();
            for l in 0..(nu - i).min(4) {
                let flags = if away & (1 << l) != 0 {
                    LeanBoxes::AWAY
                } else {
                    0
                };
                if refused & (1 << l) != 0 {
                    let idx = corners(w, i + l, j);
                    out.boxes.push([motion_box(idx); 2]);
                    out.flags.push(flags);
                } else {
                    out.boxes.push([
                        RasterRect::from_lanes(k0.col(l)),
                        RasterRect::from_lanes(k1.col(l)),
                    ]);
                    out.flags.push(flags | LeanBoxes::LEAN);
                }
            }
        }
    }
    out
}

/// A two-key grid's vertices projected at both keys (the reciprocal then a product, as
/// the edge tests' corners are), with each one's bow rate (`corner_bow_rate`), NaN when it
/// is at or behind the eye at a key or a coordinate is not finite: arrays of the vertices
/// in order, each padded so that four lanes can be read from any vertex on.
struct ProjectedVertices {
    x: [Vec<f32>; 2],
    y: [Vec<f32>; 2],
    bow: Vec<f32>,
}

impl ProjectedVertices {
    fn new(cam: &Camera, [p0, p1]: [&[Vec3]; 2], inv: f32) -> ProjectedVertices {
        let raster = cam.raster_map();
        let n = p0.len();
        // Whole fours, and four more for the runs that start at the last vertices.
        let len = n.div_ceil(4) * 4 + 4;
        let mut v = ProjectedVertices {
            x: [vec![0.0; len], vec![0.0; len]],
            y: [vec![0.0; len], vec![0.0; len]],
            bow: vec![0.0; len],
        };
        if n == 0 {
            return v;
        }
        if !cam.perspective {
            for (k, p) in [p0, p1].into_iter().enumerate() {
                for (q, &a) in p.iter().enumerate() {
                    let a = raster.homogeneous(a);
                    (v.x[k][q], v.y[k][q]) = (a.x, a.y);
                }
            }
            for q in 0..n {
                let sum = v.x[0][q] + v.y[0][q] + v.x[1][q] + v.y[1][q];
                v.bow[q] = if sum.is_finite() { 0.0 } else { f32::NAN };
            }
            return v;
        }
        // Four vertices at a time, lane by lane in the scalar operations' order: the three
        // divisions a vertex were most of the time here. Past the last vertex the lanes
        // repeat it.
        let eps = Vec4::splat(cam.eye_eps as f32);
        for q in (0..n).step_by(4) {
            let at: [usize; 4] = std::array::from_fn(|l| (q + l).min(n - 1));
            let lanes = |p: &[Vec3]| {
                let (a, b, c, d) = (p[at[0]], p[at[1]], p[at[2]], p[at[3]]);
                [
                    Vec4::new(a.x, b.x, c.x, d.x),
                    Vec4::new(a.y, b.y, c.y, d.y),
                    Vec4::new(a.z, b.z, c.z, d.z),
                ]
            };
            let [ax, ay, az] = raster.homogeneous4_perspective(lanes(p0));
            let [bx, by, bz] = raster.homogeneous4_perspective(lanes(p1));
            let (ia, ib) = (Vec4::ONE / az, Vec4::ONE / bz);
            let zmin = az.min(bz);
            let (dx, dy, dz) = ((bx - ax) * inv, (by - ay) * inv, (bz - az) * inv);
            let k = (dz * ax - dx * az).abs().max((dz * ay - dy * az).abs());
            let rate = Vec4::splat(0.25) * dz.abs() * k / (zmin * zmin * zmin);
            let (xa, ya, xb, yb) = (ax * ia, ay * ia, bx * ib, by * ib);
            // A sum is finite only when every term is.
            let fine = zmin.cmpgt(Vec4::ZERO)
                & az.cmpgt(eps)
                & bz.cmpgt(eps)
                & (xa + ya + xb + yb).is_finite_mask();
            let store = |a: &mut [f32], x: Vec4| x.write_to_slice(&mut a[q..q + 4]);
            store(&mut v.x[0], xa);
            store(&mut v.y[0], ya);
            store(&mut v.x[1], xb);
            store(&mut v.y[1], yb);
            store(&mut v.bow, Vec4::select(fine, rate, Vec4::NAN));
        }
        v
    }
}
