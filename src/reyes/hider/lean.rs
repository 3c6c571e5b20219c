//! The lean path for moving micropolygons: one key segment, in front of the eye
//! throughout, with projected paths that stay within a quarter pixel of their chords (see
//! `Samples::sample_linear`). `Samples::sample_moving` hands such micropolygons here, with
//! their grid's per-vertex table (`TwoKeyVertices`), before its general path sees them.

use glam::{BVec4A, Mat4, Vec3, Vec4};

use super::edges::SegmentEdges;
use super::general::MovingFrame;
use super::moving::{
    ROUNDING_PER_PIXEL, hidden_behind, live_interval, meets, stratum_all_nearer, triangle_depth,
    verts_at,
};
use super::segments::SegmentStrata;
use super::sheared::SweepFrame;
use super::{Samples, for_each_stratum_run, small_floor};
use crate::reyes::camera::Camera;
use crate::reyes::grid::{EMPTY, Grid, box_union};

/// A micropolygon moving along one key segment, in front of the eye throughout, whose
/// projected corners stay near enough their chords (`MAX_LINEAR_BOW`).
pub(super) struct LinearMp<'g> {
    /// Its raster boxes `[x0, x1, y0, y1]` at the two keys, grown by how far its corners
    /// can stray from their chords (`LeanBoxes::boxes`). Read in place: a copy made
    /// here is stored in pieces and then loaded whole, which stalls.
    boxes: &'g [[f32; 4]; 2],
    /// The first key's time and one over the segment's length.
    t0: f32,
    inv: f32,
    idx: [usize; 4],
    /// Its index in the grid.
    m: usize,
    /// Whether it faces away from the eye at the first key (`LeanBoxes::away`).
    away: bool,
    /// Its segment's strata and the sample times it owns.
    strata: &'g SegmentStrata,
}

impl LinearMp<'_> {
    /// Its box over the segment (the box at segment parameter u is the lerp of the grown
    /// key boxes), with the range of u in which it meets `region`, and the grown box at
    /// the segment's end; None when it never meets the region. Both lean paths start here.
    fn live_sweep(&self, region: [f32; 4]) -> Option<(Sweep, [f32; 4])> {
        let [a, b] = *self.boxes;
        let live = live_interval(&a, &b, 0.0, region)?;
        let sweep = Sweep {
            a,
            d: std::array::from_fn(|k| b[k] - a[k]),
            t0: self.t0,
            inv: self.inv,
            live,
            window: self.strata.window,
        };
        Some((sweep, b))
    }
}

/// A two-key grid's per-micropolygon set-up for the lean path, made once with the grid
/// (`Grid::lean`): every bucket the grid sweeps through used to redo it (the projections,
/// the chord bows and the boxes), about a quarter of a lean micropolygon's instructions in
/// each on spheres400-moving. It also stands for the grid's `Grid::motion_box`, which such a
/// grid does not keep.
#[derive(Debug, Default)]
pub struct LeanBoxes {
    /// Per micropolygon the lean path takes: its raster boxes `[x0, x1, y0, y1]` at the
    /// two keys, each grown by how far its corners' projected paths can bow off their
    /// chords over the segment (so the box at segment parameter u is the lerp of the two,
    /// and their union holds it over the shutter). Per other micropolygon (a corner at or
    /// behind the eye at a key, or a bow the lean path refuses): its motion box, twice.
    /// Empty unless the grid has exactly two keys and the second is later (as
    /// `MovingFrame` decides which grids have a segment the lean path can take).
    pub boxes: Vec<[[f32; 4]; 2]>,
    /// Per micropolygon: `LEAN` when the lean path takes it, and `AWAY` when its grid is
    /// two-sided and it faces away from the eye at the first key (`hider::faces_away`),
    /// for `hidden_behind`.
    pub flags: Vec<u8>,
}

impl LeanBoxes {
    pub const LEAN: u8 = 1;
    pub const AWAY: u8 = 2;

    /// Bytes held, for the memory report.
    pub fn bytes(&self) -> usize {
        self.boxes.len() * 32 + self.flags.len()
    }

    /// Micropolygon `m`'s box over the shutter, None past the table.
    #[inline]
    pub fn shutter_box(&self, m: usize) -> Option<[f32; 4]> {
        let [a, b] = self.boxes.get(m)?;
        Some(box_union(*a, *b))
    }

    /// The box of every micropolygon's boxes (`EMPTY` for none).
    pub fn grid_box(&self) -> [f32; 4] {
        self.boxes
            .iter()
            .fold(EMPTY, |acc, [a, b]| box_union(acc, box_union(*a, *b)))
    }
}

/// `LeanBoxes` for a grid of `nu` by `nv` micropolygons with vertices `pos` at key times
/// `times` and `Grid::away_sign` `away_sign`; `motion_box` gives a refused micropolygon's
/// `Grid::motion_box` from its corners. A corner's bow is how far its projected path bows
/// off its chord, per unit time squared (see `general::segment_bow_rate`), times the
/// segment's length squared.
pub fn lean_boxes(
    cam: &Camera,
    (pos, times): (&[Vec<Vec3>], &[f32]),
    (nu, nv): (usize, usize),
    motion_box: impl Fn([usize; 4]) -> [f32; 4],
    away_sign: f32,
) -> LeanBoxes {
    let ([p0, p1], &[t0, t1]) = (pos, times) else {
        return LeanBoxes::default();
    };
    segment_lean_boxes(cam, ([p0, p1], (t0, t1)), (nu, nv), motion_box, away_sign)
}

/// `lean_boxes` for one key segment from `t0` to `t1`, whose vertices are `p0` and `p1`
/// at its ends: a two-key grid's only segment, or one segment of a grid with more keys
/// (`hider::segments`), or a run of a grid's rows (then `p0` and `p1` hold just their
/// vertices, and `nv` counts just those rows). Empty when the segment has no length.
pub(super) fn segment_lean_boxes(
    cam: &Camera,
    ([p0, p1], (t0, t1)): ([&[Vec3]; 2], (f32, f32)),
    (nu, nv): (usize, usize),
    motion_box: impl Fn([usize; 4]) -> [f32; 4],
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
            let key_boxes = |x: [Vec4; 4], y: [Vec4; 4]| {
                let bb = [
                    x[0].min(x[1]).min(x[2].min(x[3])),
                    x[0].max(x[1]).max(x[2].max(x[3])),
                    y[0].min(y[1]).min(y[2].min(y[3])),
                    y[0].max(y[1]).max(y[2].max(y[3])),
                ];
                // `raster_corner_box`'s hair, then the bow.
                let reach = bb[0]
                    .abs()
                    .max(bb[1].abs())
                    .max(bb[2].abs().max(bb[3].abs()));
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
            let (k0, size0) = key_boxes([x0a, x0b, x0c, x0d], [y0a, y0b, y0c, y0d]);
            let (k1, size1) = key_boxes(runs(&v.x[1]), runs(&v.y[1]));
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
                    let idx = crate::reyes::grid::corners(w, i + l, j);
                    out.boxes.push([motion_box(idx); 2]);
                    out.flags.push(flags);
                } else {
                    out.boxes.push([k0.col(l).to_array(), k1.col(l).to_array()]);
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

/// The homogeneous raster positions of a two-key grid's vertices, made once per bucket
/// visit for the rows that can meet the bucket: a vertex is shared by up to four
/// micropolygons, which would otherwise each transform it. (Kept per grid instead, with
/// the grid, they saved 1.5% of spheres400-moving's instructions and cost crowd-dra 9% of
/// its peak RSS.)
#[derive(Default)]
pub(super) struct TwoKeyVertices {
    h: [Vec<Vec3>; 2],
    perspective: bool,
    t0: f32,
    inv: f32,
}

impl TwoKeyVertices {
    /// Fills the table for the vertices of micropolygon rows `rows` (`[j0, j1)`) of grid
    /// `g`, when it has two keys the lean path can take (`Grid::lean`); false when it
    /// does not. The other vertices' entries are left as they are, and no micropolygon
    /// outside those rows may be sampled with the table.
    pub(super) fn fill(&mut self, g: &Grid, cam: &Camera, rows: (usize, usize)) -> bool {
        if g.lean.boxes.is_empty() {
            return false;
        }
        self.fill_segment(g, cam, rows, 0);
        true
    }

    /// Fills the table as `fill` does, for key segment `s` of grid `g` (which has a later
    /// key `s + 1`), as if the grid had just that segment's two keys.
    pub(super) fn fill_segment(
        &mut self,
        g: &Grid,
        cam: &Camera,
        (j0, j1): (usize, usize),
        s: usize,
    ) {
        let raster = cam.raster_map();
        let (t0, t1) = (g.times[s], g.times[s + 1]);
        (self.perspective, self.t0, self.inv) = (cam.perspective, t0, 1.0 / (t1 - t0));
        let n = g.pos[s].len();
        let w = g.nu + 1;
        let span = (j0 * w).min(n)..((j1 + 1) * w).min(n);
        for (h, pos) in self.h.iter_mut().zip(&g.pos[s..s + 2]) {
            h.resize(n, Vec3::ZERO);
            for (h, &p) in h[span.clone()].iter_mut().zip(&pos[span.clone()]) {
                *h = raster.homogeneous(p);
            }
        }
    }

    /// The segment's first key time and one over its length.
    pub(super) fn segment(&self) -> (f32, f32) {
        (self.t0, self.inv)
    }

    /// Vertex `v` projected at key `k`, None past the table.
    fn xy(&self, k: usize, v: usize) -> Option<[f32; 2]> {
        let a = self.h[k].get(v)?;
        Some(if self.perspective {
            let i = 1.0 / a.z;
            [a.x * i, a.y * i]
        } else {
            [a.x, a.y]
        })
    }

    /// The raster velocity (pixels per unit time) halfway between the slowest and fastest,
    /// on each axis, of the corner and centre vertices of rows `[j0, j1)` of a grid `nu`
    /// micropolygons wide (the rows that can meet the bucket), and how far over the
    /// shutter `span` one of them strays from a frame moving at it; None when one is not
    /// finite. Five vertices stand for the grid: the velocity only chooses a frame, and
    /// each micropolygon's box in it comes from its own corners.
    pub(super) fn frame_velocity(
        &self,
        (nu, (j0, j1)): (usize, (usize, usize)),
        span: f32,
    ) -> Option<([f32; 2], f32)> {
        let w = nu + 1;
        let (top, bottom, middle) = (j0 * w, j1 * w, ((j0 + j1) / 2) * w);
        let probes = [top, top + nu, bottom, bottom + nu, middle + nu / 2];
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for v in probes {
            let (a, b) = (self.xy(0, v)?, self.xy(1, v)?);
            for k in 0..2 {
                let v = (b[k] - a[k]) * self.inv;
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        let vel = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let stray = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]) * span;
        (vel[0].is_finite() && vel[1].is_finite() && stray.is_finite()).then_some((vel, stray))
    }

    /// Micropolygon `m` with corners `idx` of the grid, whose lean set-up for this
    /// table's segment is entry `entry` of `lean` and whose segment's strata are `strata`,
    /// when the lean path can take it.
    #[inline]
    pub(super) fn linear_mp<'g>(
        &self,
        (lean, strata): (&'g LeanBoxes, &'g SegmentStrata),
        idx: [usize; 4],
        (m, entry): (usize, usize),
    ) -> Option<LinearMp<'g>> {
        let flags = *lean.flags.get(entry)?;
        if flags & LeanBoxes::LEAN == 0 {
            return None;
        }
        let boxes = lean.boxes.get(entry)?;
        Some(LinearMp {
            boxes,
            t0: self.t0,
            inv: self.inv,
            idx,
            m,
            away: flags & LeanBoxes::AWAY != 0,
            strata,
        })
    }

    /// The micropolygon's edge functions over the segment, from its homogeneous corners
    /// relative to raster point `origin` (`general::edge_origin`), a corner a lane.
    fn segment_edges(&self, idx: &[usize; 4], origin: [f32; 2]) -> SegmentEdges {
        let (ox, oy) = (Vec4::splat(origin[0]), Vec4::splat(origin[1]));
        let lanes = |k: usize| {
            let h = &self.h[k];
            let (a, b, c, d) = (h[idx[0]], h[idx[1]], h[idx[2]], h[idx[3]]);
            let z = Vec4::new(a.z, b.z, c.z, d.z);
            // Homogeneous: the origin times each corner's w (its depth, under perspective).
            let w = if self.perspective { z } else { Vec4::ONE };
            [
                Vec4::new(a.x, b.x, c.x, d.x) - ox * w,
                Vec4::new(a.y, b.y, c.y, d.y) - oy * w,
                z,
            ]
        };
        SegmentEdges::from_lanes(lanes(0), lanes(1))
    }
}

/// The bow (pixels) the lean path always takes. Beyond it, and beyond `LINEAR_BOW_PER_SIZE`
/// of the micropolygon's size, the general path's per-stratum boxes, exact at the stratum
/// ends, test so many fewer samples that they pay for their cost per test.
pub(super) const MAX_LINEAR_BOW: f32 = 0.25;

/// The bow the lean path takes as a share of the micropolygon's smaller side at either key
/// (its raster box's width or height). Its box grows by the bow on every side, so it tests
/// up to about (1 + 2 × this)² times the samples of an exact box, but a test of the general
/// path costs many lean ones. On grid100 (the reference scene's 3-key paths in depth, at
/// 320×240 and 4×4 samples) shares of 0.5, 2 and 4 took 3.02, 2.70 and 2.68 G
/// instructions, against 3.23 G with none; a square rushing at the eye, whose bows far
/// exceed either, took 3% more with any of them.
pub(super) const LINEAR_BOW_PER_SIZE: f32 = 2.0;

impl Samples {
    /// Samples one micropolygon of the lean path. Its box at segment parameter u is the
    /// lerp of the key boxes, widened by the bow: each edge of the chords' box is a min or
    /// max of linear functions, which the lerp bounds. So one box formula serves every
    /// stratum and every sample time, and a stratum needs only its two end boxes to find
    /// its pixels. Out of line: inlined beside `sample_linear_sheared` in the grid's loop,
    /// the two made each other slower (bench crop 1.39 against 1.34 G).
    #[inline(never)]
    pub(super) fn sample_linear(
        &mut self,
        g: &Grid,
        cam: &Camera,
        mp: &LinearMp<'_>,
        verts: &TwoKeyVertices,
        f: &MovingFrame,
    ) -> (u64, u64) {
        let Some((sweep, _)) = mp.live_sweep(f.region) else {
            return (0, 0);
        };
        // The time-box pass runs apart from the edge tests: its loop then keeps its
        // state in registers, and the candidates are packed without a branch per lane.
        let mut candidates = std::mem::take(&mut self.scratch.candidates);
        let by_stratum = StratumSamples {
            x: &self.strata.x,
            y: &self.strata.y,
            t: &self.strata.t,
            z: &self.strata.z,
            npix: (self.buf.pw * self.buf.ph) as usize,
            pw: self.buf.pw as usize,
        };
        let behind = hidden_behind(g, mp.m, mp.away, &f.front);
        let behind_z = behind.map(|b| b.0);
        let (tests, found, hidden) = if mp.strata.is_whole() {
            by_stratum.within_sweep::<false>((&sweep, mp.strata), f, behind_z, &mut candidates)
        } else {
            by_stratum.within_sweep::<true>((&sweep, mp.strata), f, behind_z, &mut candidates)
        };
        if let Some((_, true)) = behind {
            f.front.record(hidden);
        }
        if tests == 0 && hidden {
            self.occluded += 1;
        }
        let hits = self.hits_among(g, cam, mp, verts, f, &candidates[..found]);
        self.scratch.candidates = candidates;
        (tests, hits)
    }

    /// `sample_linear` for a micropolygon whose grid moves at about the velocity that
    /// index `ix` follows: its samples come from the index's cells that its box, in the
    /// index's moving frame, reaches over the shutter, and are time-boxed as there.
    pub(super) fn sample_linear_sheared(
        &mut self,
        g: &Grid,
        cam: &Camera,
        mp: &LinearMp<'_>,
        verts: &TwoKeyVertices,
        f: &MovingFrame,
        frame: &SweepFrame<'_>,
    ) -> (u64, u64) {
        let Some((sweep, b)) = mp.live_sweep(f.region) else {
            return (0, 0);
        };
        let Some(cells) = frame.cells(&sweep.a, &b) else {
            return (0, 0);
        };
        let ix = frame.ix;
        // A row of cells whose samples all hold an opaque point nearer than the micropolygon
        // can come is passed over, as a stratum whose samples in its box all do is on the
        // strata's path; where only some are nearer, those samples are passed over one by
        // one before the edge test.
        let behind = hidden_behind(g, mp.m, mp.away, &f.front);
        let behind_z = behind.map(|b| b.0);
        let depths = &self.strata.z;
        let (mut runs, mut hidden_runs) = (0u32, 0u32);
        let mut candidates = std::mem::take(&mut self.scratch.candidates);
        let time_box = SweepLanes::new(&sweep.a, &sweep.d, (mp.t0, mp.inv), sweep.window);
        let (mut tests, mut found) = (0u64, 0usize);
        let len = ix.x.len().min(ix.y.len()).min(ix.t.len());
        let (x, y, t) = (&ix.x[..len], &ix.y[..len], &ix.t[..len]);
        // A segment of a grid with more keys owns only some of the run's samples, and the
        // others do not keep it from being hidden.
        let (lo_t, hi_t) = sweep.window;
        let windowed = !mp.strata.is_whole();
        ix.for_each_run(&cells, |lo, hi| {
            runs += 1;
            if let Some(z) = behind_z {
                let hidden = if windowed {
                    (lo..hi).all(|p| depths[ix.k[p] as usize] < z || !(t[p] >= lo_t && t[p] < hi_t))
                } else {
                    ix.k[lo..hi].iter().all(|&k| depths[k as usize] < z)
                };
                if hidden {
                    hidden_runs += 1;
                    return;
                }
            }
            tests += (hi - lo) as u64;
            let mut base = lo;
            while base < hi {
                let n = (hi - base).min(4);
                let mask = if windowed {
                    time_box.inside::<true>((x, y, t), base, n)
                } else {
                    time_box.inside::<false>((x, y, t), base, n)
                };
                let lanes = PACKED_LANES[mask];
                candidates[found..found + 4]
                    .copy_from_slice(&lanes.map(|l| ix.k[base + l as usize]));
                found += LANE_COUNTS[mask] as usize;
                base += 4;
            }
        });
        if let Some((_, true)) = behind {
            f.front.record(hidden_runs > 0);
        }
        if runs > 0 && hidden_runs == runs {
            self.occluded += 1;
        }
        if let Some(z) = behind_z {
            let mut kept = 0;
            for i in 0..found {
                let k = candidates[i];
                candidates[kept] = k;
                kept += usize::from(depths[k as usize] >= z);
            }
            found = kept;
        }
        let hits = self.hits_among(g, cam, mp, verts, f, &candidates[..found]);
        self.scratch.candidates = candidates;
        (tests, hits)
    }

    /// Edge-tests micropolygon `mp` at the stratum samples `candidates`, recording its
    /// hits, and returns how many there were. Under perspective four samples are tested at
    /// once, a sample a lane (`SegmentEdges::depths4`). Inlined into both paths: out of
    /// line, the corner set-up it calls is no longer inlined into it.
    #[inline(always)]
    fn hits_among(
        &mut self,
        g: &Grid,
        cam: &Camera,
        mp: &LinearMp<'_>,
        verts: &TwoKeyVertices,
        f: &MovingFrame,
        candidates: &[u32],
    ) -> u64 {
        if candidates.is_empty() {
            return 0;
        }
        let perspective = cam.perspective;
        let key = g.key.wrapping_add(mp.m as u64);
        let origin = f.origin;
        let seg = verts.segment_edges(&mp.idx, origin);
        // One sample's depth where the micropolygon covers it, one at a time.
        let depth_at = |x: f32, y: f32, t: f32| {
            let u = ((t - mp.t0) * mp.inv).clamp(0.0, 1.0);
            let hit = seg.inside(Vec3::new(x - origin[0], y - origin[1], 1.0), u)?;
            if perspective && let Some(z) = hit.depth() {
                return Some(z);
            }
            // Orthographic, or a degenerate triangle: project the corners at t and fit
            // the triangle's plane.
            let v = verts_at(&g.pos, &f.times, &mp.idx, t as f64);
            triangle_depth(v.map(|p| cam.project(p)), hit.first, x, y)
        };
        let mut hits = 0u64;
        if !perspective {
            for &k in candidates {
                let k = k as usize;
                let Some(z) = depth_at(self.strata.x[k], self.strata.y[k], self.strata.t[k]) else {
                    continue;
                };
                if !(z < f.near || z > f.far) {
                    hits += 1;
                    self.record_stratum_hit(g, mp.m, key, k, z);
                }
            }
            return hits;
        }
        let (t0, inv) = (Vec4::splat(mp.t0), Vec4::splat(mp.inv));
        let (ox, oy) = (Vec4::splat(origin[0]), Vec4::splat(origin[1]));
        for group in candidates.chunks(4) {
            // Lanes past the group repeat its last sample and are masked off.
            let last = group.len() - 1;
            let ks: [usize; 4] = std::array::from_fn(|l| group[l.min(last)] as usize);
            let lanes = |v: &[f32]| Vec4::new(v[ks[0]], v[ks[1]], v[ks[2]], v[ks[3]]);
            let (xs, ys, ts) = (
                lanes(&self.strata.x),
                lanes(&self.strata.y),
                lanes(&self.strata.t),
            );
            let us = ((ts - t0) * inv).clamp(Vec4::ZERO, Vec4::ONE);
            let (inside, fast, zs) = seg.depths4(xs - ox, ys - oy, us);
            for (l, &k) in ks.iter().enumerate().take(group.len()) {
                if inside & (1 << l) == 0 {
                    continue;
                }
                let z = if fast & (1 << l) != 0 {
                    zs[l]
                } else {
                    match depth_at(xs[l], ys[l], ts[l]) {
                        Some(z) => z,
                        None => continue,
                    }
                };
                if !(z < f.near || z > f.far) {
                    hits += 1;
                    self.record_stratum_hit(g, mp.m, key, k, z);
                }
            }
        }
        hits
    }
}

/// A box moving linearly in segment parameter u: `[x0, x1, y0, y1]` is `a + u d`, over
/// the live part of the segment.
struct Sweep {
    a: [f32; 4],
    d: [f32; 4],
    /// The segment's first key time and one over its length.
    t0: f32,
    inv: f32,
    /// The range of u in which the box meets the region.
    live: (f32, f32),
    /// The sample times the segment owns (`SegmentStrata::window`).
    window: (f32, f32),
}

/// A box moving linearly in segment parameter u (`a + u d`, `[x0, x1, y0, y1]`) over a
/// segment from `t0` with one over its length `inv`, in lanes for testing four samples at
/// their own times.
struct SweepLanes {
    a: [Vec4; 4],
    d: [Vec4; 4],
    t0: Vec4,
    inv: Vec4,
    /// The sample times the segment owns, `[lo, hi)`.
    window: (Vec4, Vec4),
}

impl SweepLanes {
    fn new(a: &[f32; 4], d: &[f32; 4], (t0, inv): (f32, f32), (lo, hi): (f32, f32)) -> SweepLanes {
        SweepLanes {
            a: a.map(Vec4::splat),
            d: d.map(Vec4::splat),
            t0: Vec4::splat(t0),
            inv: Vec4::splat(inv),
            window: (Vec4::splat(lo), Vec4::splat(hi)),
        }
    }

    /// The mask of the first `n` (at most four) of the four samples from `base` of `x`,
    /// `y`, `t` whose times the segment owns and that lie inside the box at their own
    /// times (u held at 0 and 1 outside the segment, where only the first and last
    /// segments of a grid own samples).
    /// Whether the window is checked is `WINDOWED`: a grid's only segment owns every time.
    #[inline(always)]
    fn inside<const WINDOWED: bool>(
        &self,
        (x, y, t): (&[f32], &[f32], &[f32]),
        base: usize,
        n: usize,
    ) -> usize {
        let xs = Vec4::from_slice(&x[base..base + 4]);
        let ys = Vec4::from_slice(&y[base..base + 4]);
        let ts = Vec4::from_slice(&t[base..base + 4]);
        let u = ((ts - self.t0) * self.inv).clamp(Vec4::ZERO, Vec4::ONE);
        let edge = |k: usize| self.a[k] + u * self.d[k];
        let mut keep =
            xs.cmpge(edge(0)) & xs.cmple(edge(1)) & ys.cmpge(edge(2)) & ys.cmple(edge(3));
        if WINDOWED {
            keep &= ts.cmpge(self.window.0) & ts.cmplt(self.window.1);
        }
        (keep.bitmask() & ((1u32 << n) - 1)) as usize
    }
}

/// A bucket's samples by time stratum (see `TimeStrata::x`).
struct StratumSamples<'a> {
    x: &'a [f32],
    y: &'a [f32],
    t: &'a [f32],
    /// Their opaque points' depths.
    z: &'a [f32],
    npix: usize,
    pw: usize,
}

/// For each four-bit mask, the lanes of its set bits in order, then padding: the
/// candidates of a run are stored in one go and the count moves on by the popcount.
const PACKED_LANES: [[u32; 4]; 16] = {
    let mut table = [[0u32; 4]; 16];
    let mut mask = 0;
    while mask < 16 {
        let (mut lane, mut n) = (0, 0);
        while lane < 4 {
            if mask & (1 << lane) != 0 {
                table[mask][n] = lane as u32;
                n += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    table
};

/// The set bits of each four-bit mask: a load, where the portable build's `count_ones`
/// is a dozen instructions (it has no popcount instruction).
const LANE_COUNTS: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

impl StratumSamples<'_> {
    /// Writes to `out` the indices of the samples inside the sweep's box at their own
    /// times, stratum by stratum, and returns how many samples were looked at, how many
    /// were written, and whether a stratum was hidden. `out` holds at least every stratum
    /// sample plus four. With `hidden_behind`, a stratum whose samples in the box all
    /// hold an opaque point nearer than that is hidden and passed over, as a still
    /// micropolygon behind its pixels' depths is.
    #[inline(never)]
    fn within_sweep<const WINDOWED: bool>(
        &self,
        (sw, strata): (&Sweep, &SegmentStrata),
        f: &MovingFrame,
        hidden_behind: Option<f32>,
        out: &mut [u32],
    ) -> (u64, usize, bool) {
        let (u0, u1) = sw.live;
        let pad = f.pad * sw.inv;
        let bounds_u = &strata.bounds_u;
        let (lo_st, end_st) = strata.strata;
        let (la, ld) = (Vec4::from_array(sw.a), Vec4::from_array(sw.d));
        let time_box = SweepLanes::new(&sw.a, &sw.d, (sw.t0, sw.inv), sw.window);
        let (mut tests, mut found, mut hidden) = (0u64, 0usize, false);
        // One length for the three arrays, so one bounds check serves all three loads.
        let len = self.x.len().min(self.y.len()).min(self.t.len());
        let (x, y, t) = (&self.x[..len], &self.y[..len], &self.t[..len]);
        // Strata are in time order, so the live ones are a run: from the first whose end
        // reaches u0 to the last whose start is within u1.
        // A scan rather than a binary search: the search's branches mispredict, and the
        // scan's only at its end.
        let first = lo_st
            + bounds_u[lo_st + 1..end_st + 1]
                .iter()
                .position(|&u| u + pad >= u0)
                .unwrap_or(end_st - lo_st);
        let r = f.region;
        // A live stratum box meets the region, so clamping both its edges into the region
        // (the far side half a pixel in, so it floors to the last pixel) keeps its pixels.
        let (clip_lo, clip_hi) = (
            Vec4::new(r[0], r[0], r[2], r[2]),
            Vec4::new(r[1] - 0.5, r[1] - 0.5, r[3] - 0.5, r[3] - 0.5),
        );
        let origin = Vec4::new(r[0], r[0], r[2], r[2]);
        for st in first..end_st {
            let (ua, ub) = (bounds_u[st] - pad, bounds_u[st + 1] + pad);
            if ua > u1 {
                break;
            }
            let (ba, bb) = (la + ld * ua, la + ld * ub);
            let (lo, hi) = (ba.min(bb), ba.max(bb));
            // [x0, x1, y0, y1] of the box over the stratum.
            let sbox = Vec4::new(lo.x, hi.y, lo.z, hi.w);
            if !meets(&sbox.to_array(), r) {
                continue;
            }
            // Region pixels; the subtraction of the whole-pixel origin is exact.
            let pixels = small_floor((sbox.max(clip_lo).min(clip_hi)) - origin);
            let mut run = |base: usize, n: usize| {
                // Lanes past the run read the next pixels' samples (or the padding)
                // and are masked off.
                let mask = time_box.inside::<WINDOWED>((x, y, t), base, n);
                let lanes = PACKED_LANES[mask];
                out[found..found + 4].copy_from_slice(&lanes.map(|l| base as u32 + l));
                found += LANE_COUNTS[mask] as usize;
            };
            let [px0, px1, py0, py1] = pixels;
            let width = (px1 - px0 + 1) as usize;
            if let Some(behind) = hidden_behind
                && stratum_all_nearer(self.z, (self.npix, self.pw), st, pixels, behind)
            {
                hidden = true;
                continue;
            }
            if width <= 4 {
                // Most stratum boxes are a few pixels wide: one run a row keeps the row
                // free of a loop whose length the branch predictor would have to guess.
                tests += (width * (py1 - py0 + 1) as usize) as u64;
                for py in py0..=py1 {
                    run(st * self.npix + py as usize * self.pw + px0 as usize, width);
                }
            } else {
                for_each_stratum_run((self.npix, self.pw), st, pixels, |base, n| {
                    tests += n as u64;
                    run(base, n);
                });
            }
        }
        (tests, found, hidden)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ri::{Chain, Options, Projection};
    use crate::sample::Rng;
    use std::sync::Arc;

    /// Every micropolygon the lean path may take lies, at any time in its segment, inside
    /// the lerp of its two grown key boxes at that time (projected exactly, in f64, from
    /// its lerped camera-space corners); and the boxes of those that swerve hard in depth
    /// are refused; and each one's facing is the one-micropolygon test's. Random two-key
    /// grids of irregular quads (some folded over), some rushing at the eye, some passing
    /// behind it, of sizes that fill the four-lane groups and that do not.
    #[test]
    fn lean_boxes_hold_the_micropolygon_throughout_the_segment() {
        let opts = Options {
            projection: Projection::Perspective { fov: 40.0 },
            ..Options::default()
        };
        let cam = Camera::new(&opts, Arc::new(Chain::identity()));
        let mut rng = Rng::new(17);
        let (mut taken, mut refused, mut checked) = (0, 0, 0);
        for case in 0..400 {
            // Rows of three micropolygons (part of a four-lane group), of four (one whole
            // group) and of six (a group and part of the next); 12, 15 and 28 vertices,
            // whole fours of vertex lanes and not.
            let (nu, nv) = [(3, 2), (4, 2), (6, 3)][(case / 4) % 3];
            let mut r = || rng.next_f32() * 2.0 - 1.0;
            let z0 = 3.0 + 20.0 * r().abs();
            // Depth at the second key: the same, a little nearer, much nearer, or past
            // the eye.
            let z1 = match case % 4 {
                0 => z0,
                1 => z0 * (1.0 + 0.05 * r()),
                2 => 0.3 + r().abs(),
                _ => -1.0 - r().abs(),
            };
            let shift = Vec3::new(3.0 * r(), 2.0 * r(), z1 - z0);
            let (o, step) = (Vec3::new(2.0 * r(), 1.5 * r(), z0), 0.02 + 0.05 * r().abs());
            let key0: Vec<Vec3> = (0..(nu + 1) * (nv + 1))
                .map(|v| {
                    let (i, j) = ((v % (nu + 1)) as f32, (v / (nu + 1)) as f32);
                    o + Vec3::new(i + 0.8 * r(), j + 0.8 * r(), 0.1 * r()) * step
                })
                .collect();
            let key1: Vec<Vec3> = key0.iter().map(|&p| p + shift).collect();
            let (t0, t1) = (0.1, 0.1 + 0.9 * r().abs().max(0.05));
            let pos = vec![key0, key1];
            let unbounded = [
                f32::NEG_INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::INFINITY,
            ];
            // Either side may be the one facing away.
            let away_sign = if case % 2 == 0 { 1.0 } else { -1.0 };
            let lean = lean_boxes(&cam, (&pos, &[t0, t1]), (nu, nv), |_| unbounded, away_sign);
            assert_eq!(lean.boxes.len(), nu * nv);
            let raster = cam.raster_map();
            for j in 0..nv {
                for i in 0..nu {
                    let m = j * nu + i;
                    // The facing is the one-micropolygon test's, on the first key's corners
                    // projected as the hider projects them.
                    let first_key = crate::reyes::grid::corners(nu + 1, i, j).map(|v| {
                        let h = raster.homogeneous(pos[0][v]);
                        let iz = 1.0 / h.z;
                        [h.x * iz, h.y * iz]
                    });
                    assert_eq!(
                        lean.flags[m] & LeanBoxes::AWAY != 0,
                        super::super::faces_away(away_sign, first_key),
                        "case {case}, micropolygon {m}: facing"
                    );
                    let [a, b] = lean.boxes[m];
                    if lean.flags[m] & LeanBoxes::LEAN == 0 {
                        assert_eq!([a, b], [unbounded; 2], "the motion box stands in");
                        refused += 1;
                        continue;
                    }
                    taken += 1;
                    let idx = crate::reyes::grid::corners(nu + 1, i, j);
                    for k in 0..=16 {
                        let u = k as f32 / 16.0;
                        let lerp = |q: usize| a[q] + u * (b[q] - a[q]);
                        for &v in &idx {
                            let p = pos[0][v].lerp(pos[1][v], u);
                            let [x, y, _] = cam.project(p);
                            let hair = 1e-5 * (1.0 + x.abs().max(y.abs()));
                            assert!(
                                x >= lerp(0) - hair && x <= lerp(1) + hair,
                                "case {case}, micropolygon {m}, u {u}: x {x} outside"
                            );
                            assert!(
                                y >= lerp(2) - hair && y <= lerp(3) + hair,
                                "case {case}, micropolygon {m}, u {u}: y {y} outside"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        // Both kinds occur: the test would notice a path that took everything or nothing.
        assert!(
            taken > 500 && refused > 500,
            "{taken} taken, {refused} refused"
        );
        assert!(checked > 30_000, "{checked}");
    }

    #[test]
    fn lane_tables_agree_with_their_masks() {
        for mask in 0..16usize {
            assert_eq!(
                LANE_COUNTS[mask] as u32,
                (mask as u32).count_ones(),
                "{mask}"
            );
            let set: Vec<u32> = (0..4).filter(|l| mask & (1 << l) != 0).collect();
            assert_eq!(&PACKED_LANES[mask][..set.len()], &set[..], "{mask}");
        }
    }
}
