//! The lean path for moving micropolygons: one key segment, in front of the eye
//! throughout, with projected paths that stay within a quarter pixel of their chords (see
//! `Samples::sample_linear`). `Samples::sample_moving` hands such micropolygons here, with
//! their grid's per-vertex table (`TwoKeyVertices`), before its general path sees them.

use glam::{Vec3, Vec4};

use super::edges::SegmentEdges;
use super::general::MovingFrame;
use super::motion_math::{live_interval, triangle_depth, verts_at};
use super::moving::{hidden_behind, stratum_all_nearer};
use super::segments::SegmentStrata;
use super::sheared::SweepFrame;
use super::{Samples, for_each_stratum_run, small_floor};
use crate::reyes::camera::Camera;
use crate::reyes::grid::Grid;
use crate::reyes::grid::lean_boxes::LeanBoxes;
use crate::reyes::raster_rect::RasterRect;

/// A micropolygon moving along one key segment, in front of the eye throughout, whose
/// projected corners stay near enough their chords (`grid::lean_boxes::MAX_LINEAR_BOW`).
pub(super) struct LinearMp<'g> {
    /// Its raster boxes at the two keys, grown by how far its corners can stray from
    /// their chords (`LeanBoxes::boxes`). Read in place: a copy made here is stored in
    /// pieces and then loaded whole, which stalls.
    boxes: &'g [RasterRect; 2],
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
    fn live_sweep(&self, region: RasterRect) -> Option<(Sweep, RasterRect)> {
        let [a, b] = *self.boxes;
        let live = live_interval(&a, &b, 0.0, region)?;
        let sweep = Sweep {
            a,
            d: a.edge_steps(b),
            t0: self.t0,
            inv: self.inv,
            live,
            window: self.strata.window,
        };
        Some((sweep, b))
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

/// A box moving linearly in segment parameter u: its edges are `a + u d`, over the live
/// part of the segment.
struct Sweep {
    a: RasterRect,
    /// Each edge's change over the segment, in `RasterRect::lanes` order.
    d: [f32; 4],
    /// The segment's first key time and one over its length.
    t0: f32,
    inv: f32,
    /// The range of u in which the box meets the region.
    live: (f32, f32),
    /// The sample times the segment owns (`SegmentStrata::window`).
    window: (f32, f32),
}

/// A box moving linearly in segment parameter u (`a + u d`, each edge `x0, x1, y0, y1`
/// splat over four lanes) over a segment from `t0` with one over its length `inv`, for
/// testing four samples at their own times.
struct SweepLanes {
    a: [Vec4; 4],
    d: [Vec4; 4],
    t0: Vec4,
    inv: Vec4,
    /// The sample times the segment owns, `[lo, hi)`.
    window: (Vec4, Vec4),
}

impl SweepLanes {
    fn new(
        a: &RasterRect,
        d: &[f32; 4],
        (t0, inv): (f32, f32),
        (lo, hi): (f32, f32),
    ) -> SweepLanes {
        SweepLanes {
            a: a.to_array().map(Vec4::splat),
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
        let (la, ld) = (sw.a.lanes(), Vec4::from_array(sw.d));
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
            Vec4::new(r.x0, r.x0, r.y0, r.y0),
            Vec4::new(r.x1 - 0.5, r.x1 - 0.5, r.y1 - 0.5, r.y1 - 0.5),
        );
        let origin = Vec4::new(r.x0, r.x0, r.y0, r.y0);
        for st in first..end_st {
            let (ua, ub) = (bounds_u[st] - pad, bounds_u[st + 1] + pad);
            if ua > u1 {
                break;
            }
            let (ba, bb) = (la + ld * ua, la + ld * ub);
            let (lo, hi) = (ba.min(bb), ba.max(bb));
            // The box over the stratum, in `RasterRect::lanes` order.
            let sbox = Vec4::new(lo.x, hi.y, lo.z, hi.w);
            if !RasterRect::from_lanes(sbox).meets(&r) {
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
    use crate::reyes::grid::lean_boxes::lean_boxes;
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
            let unbounded = RasterRect::EVERYWHERE;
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
                        let at = a.lerp(b, u);
                        for &v in &idx {
                            let p = pos[0][v].lerp(pos[1][v], u);
                            let [x, y, _] = cam.project(p);
                            let hair = 1e-5 * (1.0 + x.abs().max(y.abs()));
                            assert!(
                                x >= at.x0 - hair && x <= at.x1 + hair,
                                "case {case}, micropolygon {m}, u {u}: x {x} outside"
                            );
                            assert!(
                                y >= at.y0 - hair && y <= at.y1 + hair,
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
