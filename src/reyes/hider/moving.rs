//! Moving micropolygons: per time stratum boxes and the live strata of each key segment
//! (see `sample_moving`); the edge test itself is `hider::edges`.

use glam::{Vec3, Vec4};
use smallvec::SmallVec;

use crate::motion::segment;

use super::edges::SegmentEdges;
use super::lean::LinearFrame;
use super::{Samples, Tri, floor_i32, for_each_stratum_run};
use crate::reyes::camera::Camera;
use crate::reyes::grid::Grid;

/// The range of segment parameters u in [0, 1] where a box moving linearly from `a` to `b`
/// (`[x0, x1, y0, y1]`), grown by `grow`, overlaps `region`; None when it never does.
pub(super) fn live_interval(
    a: &[f32; 4],
    b: &[f32; 4],
    grow: f32,
    region: [f32; 4],
) -> Option<(f32, f32)> {
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    // Each condition is p + u q >= c (or <= c): a half-line in u.
    let mut at_least = |p: f32, q: f32, c: f32| {
        if q > 0.0 {
            lo = lo.max((c - p) / q);
        } else if q < 0.0 {
            hi = hi.min((c - p) / q);
        } else if p < c {
            hi = -1.0;
        }
    };
    // hi_x(u) >= region x0, -lo_x(u) >= -region x1, and likewise in y.
    at_least(a[1] + grow, b[1] - a[1], region[0]);
    at_least(-(a[0] - grow), -(b[0] - a[0]), -region[1]);
    at_least(a[3] + grow, b[3] - a[3], region[2]);
    at_least(-(a[2] - grow), -(b[2] - a[2]), -region[3]);
    // A little slack either side for rounding in the division.
    (lo <= hi + 1e-6).then_some((lo - 1e-6, hi + 1e-6))
}

/// The raster box of four homogeneous corners, four lanes at a time; None when one is at
/// or behind the eye.
pub(super) fn raster_box(h: &[Vec3; 4], perspective: bool, eye_eps: f32) -> Option<[f32; 4]> {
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

/// The box `[x0, x1, y0, y1]` of four projected corners (x and y in lanes), grown by a
/// hair for rounding in the f32 projection, so it still holds the micropolygon the f64
/// path would have drawn.
#[inline]
pub(super) fn raster_corner_box(xs: Vec4, ys: Vec4) -> [f32; 4] {
    let bb = [
        xs.min_element(),
        xs.max_element(),
        ys.min_element(),
        ys.max_element(),
    ];
    let e = 1e-4 * (bb[1] - bb[0]).max(bb[3] - bb[2]).max(1.0);
    [bb[0] - e, bb[1] + e, bb[2] - e, bb[3] + e]
}

/// `Samples::bow_rate` for one corner with homogeneous positions `a` and `b` at the ends of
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

/// A micropolygon's raster boxes at increasing times within one stratum.
type TimeBoxes = SmallVec<[(f32, [f32; 4]); 6]>;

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
pub(super) fn triangle_depth(r: [[f32; 3]; 4], in_first: bool, x: f32, y: f32) -> Option<f32> {
    let first = Tri::new(r[0], r[1], r[3]);
    let second = || Tri::new(r[0], r[3], r[2]);
    let tri = if in_first {
        first.or_else(second)
    } else {
        second().or(first)
    };
    tri.map(|t| t.plane_depth([x, y]))
}

impl Samples {
    /// Records micropolygon `m`'s hit on the stratum sample at `k`, through the
    /// opaque-only path when its grid is solid.
    pub(super) fn record_stratum_hit(&mut self, g: &Grid, m: usize, key: u64, k: usize, z: f32) {
        let cell = self.strat_cell[k] as usize;
        let (cx, cy) = (cell % self.cw, cell / self.cw);
        let (color, opacity) = (g.color[m], g.opacity[m]);
        if g.solid {
            self.record::<true>(cx, cy, z, key, color, opacity, g.matte, g.surface);
        } else {
            self.record::<false>(cx, cy, z, key, color, opacity, g.matte, g.surface);
        }
    }

    /// How far any corner of a moving micropolygon's projection can bow off its chord
    /// between two times, per unit time squared (multiply by the interval squared); None
    /// when a corner reaches the eye plane (then no time box is used).
    ///
    /// A corner's raster x is hx(t) / hz(t) with both linear in t within a key segment,
    /// whose second derivative is 2 hz' (hz' hx - hx' hz) / hz^3 (the bracket is the same
    /// at every t); a curve strays from its chord by at most an eighth of that times the
    /// interval squared. The smallest depth of a segment is at one of its keys.
    fn bow_rate(hk: &[[Vec3; 4]], inv_span: &[f32]) -> Option<f32> {
        let mut rate = 0.0f32;
        for (s, &inv) in inv_span.iter().enumerate() {
            if inv <= 0.0 {
                continue;
            }
            for (&a, &b) in hk[s].iter().zip(&hk[s + 1]) {
                rate = rate.max(corner_bow_rate(a, b, inv)?);
            }
        }
        Some(rate)
    }

    /// Moving micropolygons. The shutter is cut into as many time strata as a pixel has
    /// samples, and every pixel has exactly one sample in each stratum. A micropolygon is
    /// bounded per stratum (its camera-space vertices are linear between keys, and a
    /// projected segment is a segment, so the box of its projected stratum end points and
    /// inner keys holds it), and only that stratum's samples inside the box are tested,
    /// each at its own time.
    ///
    /// Homogeneous raster coordinates are linear in camera space, so within a key segment
    /// a vertex's homogeneous position is linear in the segment parameter u: a sample's
    /// edge test lerps the corners to its u and crosses them (`SegmentEdges`), with no
    /// transform and no divide.
    pub(super) fn sample_moving(&mut self, g: &Grid, cam: &Camera) {
        self.ensure_times();
        let w = g.nu + 1;
        let (near, far) = (cam.near as f32, cam.far.min(f32::MAX as f64) as f32);
        let times: Vec<f64> = if g.times.is_empty() {
            vec![self.shutter.0]
        } else {
            g.times.iter().map(|&t| t as f64).collect()
        };
        let nstrata = (self.sx * self.sy) as usize;
        let (open, span) = (self.shutter.0, self.shutter.1 - self.shutter.0);
        let bounds: Vec<f64> = (0..=nstrata)
            .map(|k| open + span * k as f64 / nstrata as f64)
            .collect();
        let region = [
            self.px0 as f32,
            (self.px0 + self.pw) as f32,
            self.py0 as f32,
            (self.py0 + self.ph) as f32,
        ];
        let (mut tests, mut hits) = (0u64, 0u64);
        let verts_at = |idx: &[usize; 4], t: f64| verts_at(&g.pos, &times, idx, t);
        let keys = g.pos.len();
        let times32: Vec<f32> = times.iter().map(|&t| t as f32).collect();
        let inv_span: Vec<f32> = times32
            .windows(2)
            .map(|w| {
                if w[1] > w[0] {
                    1.0 / (w[1] - w[0])
                } else {
                    0.0
                }
            })
            .collect();
        // The key segment holding t, and how far along it.
        let segment_of = |t: f32| -> (usize, f32) {
            if keys < 2 {
                return (0, 0.0);
            }
            let s = if keys == 2 {
                0
            } else {
                times32[1..keys - 1].partition_point(|&k| k <= t)
            };
            (s, ((t - times32[s]) * inv_span[s]).clamp(0.0, 1.0))
        };
        // Which keys lie strictly inside each stratum (their boxes join the stratum's).
        let inner: Vec<Vec<usize>> = (0..nstrata)
            .map(|st| {
                (0..times.len())
                    .filter(|&k| times[k] > bounds[st] && times[k] < bounds[st + 1])
                    .collect()
            })
            .collect();
        let perspective = cam.perspective;
        let eye_eps = cam.eye_eps as f32;
        let npix = (self.pw * self.ph) as usize;
        let raster = cam.raster_map();
        let homogeneous = |p: Vec3| raster.homogeneous(p);
        let frame = LinearFrame {
            region,
            // The strata's bounds as segment parameters of a two-key grid.
            bounds_u: if keys == 2 && inv_span[0] > 0.0 {
                bounds
                    .iter()
                    .map(|&b| ((b as f32 - times32[0]) * inv_span[0]).clamp(0.0, 1.0))
                    .collect()
            } else {
                Vec::new()
            },
            // Sample times are f32 and may sit a hair outside their stratum.
            pad: 1e-5 * span as f32,
            near,
            far,
            times: times.clone(),
        };
        let mut hk: Vec<[Vec3; 4]> = vec![[Vec3::ZERO; 4]; keys];
        let mut hl = hk.clone();
        let mut ends: Vec<Option<[f32; 4]>> = vec![None; nstrata + 1];
        let mut ends_made: Vec<bool> = vec![false; nstrata + 1];
        let max_span = times32
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(0.0f32, f32::max);
        let stratum_dt = (span / nstrata as f64) as f32;
        let inv_dt = if stratum_dt > 0.0 {
            1.0 / stratum_dt
        } else {
            0.0
        };
        let raster_box = |h: &[Vec3; 4]| raster_box(h, perspective, eye_eps);
        let union = |a: [f32; 4], b: [f32; 4]| {
            [
                a[0].min(b[0]),
                a[1].max(b[1]),
                a[2].min(b[2]),
                a[3].max(b[3]),
            ]
        };
        // Two-key grids share the per-vertex work of the lean path's micropolygons.
        let mut two_key = (keys == 2 && inv_span[0] > 0.0).then(|| {
            let mut v = std::mem::take(&mut self.two_key);
            v.fill(g, cam, [times32[0], times32[1]]);
            v
        });
        for j in 0..g.nv {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                if !g.visible.is_empty() && !g.visible[m] {
                    continue;
                }
                if let Some(b) = g.motion_box.get(m)
                    && (b[1] < region[0]
                        || b[0] >= region[1]
                        || b[3] < region[2]
                        || b[2] >= region[3])
                {
                    continue;
                }
                let idx = crate::reyes::grid::corners(w, i, j);
                // One key segment with every corner in front of the eye at both keys (so
                // throughout): the box at segment parameter u is the lerp of the key
                // boxes, widened by how far a projected path can bow off its chord over
                // the segment (zero when no depth changes). When that is small, the lean
                // path serves it.
                if let Some(verts) = two_key.as_ref()
                    && let Some(mp) = verts.linear_mp(idx, m)
                {
                    let (t, h) = self.sample_linear(g, cam, &mp, verts, &frame);
                    tests += t;
                    hits += h;
                    continue;
                }
                for (h, a) in hk.iter_mut().zip(&g.pos) {
                    *h = [
                        homogeneous(a[idx[0]]),
                        homogeneous(a[idx[1]]),
                        homogeneous(a[idx[2]]),
                        homogeneous(a[idx[3]]),
                    ];
                }
                // Edge functions are cross products of homogeneous positions, which are
                // raster position times depth: near x = 1000 they cancel badly in f32.
                // Raster coordinates relative to the first corner keep them small.
                let o = hk[0][0];
                let origin = if perspective && o.z > 0.0 {
                    [o.x / o.z, o.y / o.z]
                } else if perspective {
                    [0.0, 0.0]
                } else {
                    [o.x, o.y]
                };
                hl.copy_from_slice(&hk);
                for h in hl.iter_mut().flatten() {
                    let w = if perspective { h.z } else { 1.0 };
                    h.x -= origin[0] * w;
                    h.y -= origin[1] * w;
                }
                let h_at = |t: f32| -> [Vec3; 4] {
                    if keys < 2 {
                        return hk[0];
                    }
                    let (s, u) = segment_of(t);
                    let (a, b) = (&hk[s], &hk[s + 1]);
                    [
                        a[0].lerp(b[0], u),
                        a[1].lerp(b[1], u),
                        a[2].lerp(b[2], u),
                        a[3].lerp(b[3], u),
                    ]
                };
                let bow_rate = if perspective {
                    Self::bow_rate(&hk, &inv_span)
                } else {
                    Some(0.0)
                };
                let bow = bow_rate.map(|r| r * stratum_dt * stratum_dt);
                // The coarse test: within a key segment the box at time t lies within the
                // lerp of the key boxes, widened by the bow over the whole segment.
                let key_boxes: SmallVec<[Option<[f32; 4]>; 4]> =
                    hk.iter().map(raster_box).collect();
                let seg_bow = bow_rate.map(|r| r * max_span * max_span);
                // In front of the eye at every key means in front throughout: depth is a
                // convex combination of the keys' depths.
                let in_front = !perspective || hk.iter().all(|h| h.iter().all(|p| p.z > eye_eps));
                let key = g.key.wrapping_add(m as u64);
                // Corners of the segment in use, taken at its first sample.
                let mut edges_seg = usize::MAX;
                let mut edges: Option<SegmentEdges> = None;
                let mut dz = [0.0f32; 4];
                // Within a key segment the box moves linearly (within the bow), so the
                // times at which it can meet the region form one run per segment, solved
                // for directly; only strata in those runs are visited (a micropolygon
                // crosses a bucket in a few of its strata).
                // Runs of live strata, in time order (they may share their end strata).
                let mut runs: SmallVec<[(usize, usize); 4]> = SmallVec::new();
                if keys < 2 {
                    runs.push((0, nstrata - 1));
                } else {
                    let to_st = |t: f32| {
                        ((t - open as f32) * inv_dt)
                            .floor()
                            .clamp(0.0, (nstrata - 1) as f32) as usize
                    };
                    for s in 0..keys - 1 {
                        let (ta, tb) = (times32[s], times32[s + 1]);
                        let u = match (key_boxes[s], key_boxes[s + 1], seg_bow) {
                            (Some(a), Some(b), Some(bw)) => live_interval(&a, &b, bw, region),
                            _ => Some((0.0, 1.0)),
                        };
                        if let Some((u0, u1)) = u {
                            // Before the first key and after the last, the ends are held.
                            let x = if s == 0 && u0 <= 0.0 {
                                f32::NEG_INFINITY
                            } else {
                                ta + u0.max(0.0) * (tb - ta)
                            };
                            let y = if s == keys - 2 && u1 >= 1.0 {
                                f32::INFINITY
                            } else {
                                ta + u1.min(1.0) * (tb - ta)
                            };
                            // Sample times are f32 and may sit a hair outside their stratum.
                            let pad = 1e-5 * span as f32;
                            runs.push((to_st(x - pad), to_st(y + pad)));
                        }
                    }
                }
                // Stratum end boxes are made only for the live strata: most micropolygons
                // cross a bucket in a fraction of the shutter.
                for &(a, b) in &runs {
                    ends_made[a..=b + 1].iter_mut().for_each(|m| *m = false);
                }
                let mut from = 0;
                for st in runs.iter().flat_map(|&(a, b)| {
                    let lo = a.max(from);
                    from = from.max(b + 1);
                    lo..=b
                }) {
                    for e in [st, st + 1] {
                        if !ends_made[e] {
                            ends_made[e] = true;
                            // No depth change within a segment: raster motion is linear
                            // there, and so is the box between the key boxes.
                            let (sg, u) = segment_of(bounds[e] as f32);
                            ends[e] = match (seg_bow, key_boxes.get(sg), key_boxes.get(sg + 1)) {
                                (Some(0.0), Some(Some(a)), Some(Some(b))) => {
                                    Some(std::array::from_fn(|k| a[k] + u * (b[k] - a[k])))
                                }
                                _ => raster_box(&h_at(bounds[e] as f32)),
                            };
                        }
                    }
                    // A corner at or behind the eye plane leaves the stratum box unbounded,
                    // and every sample of the bucket in the stratum would be tested. The
                    // micropolygon is still out of sight if, at the stratum's ends and inner
                    // keys, all its corners are behind the eye, or all lie outside one of the
                    // planes through the eye and the region's edges: homogeneous positions
                    // are linear in time, so they stay there in between.
                    if perspective && (ends[st].is_none() || ends[st + 1].is_none()) {
                        let at_ends = [h_at(bounds[st] as f32), h_at(bounds[st + 1] as f32)];
                        let points = || {
                            at_ends
                                .iter()
                                .chain(inner[st].iter().map(|&k| &hk[k]))
                                .flatten()
                        };
                        let behind = points().all(|p| p.z <= eye_eps);
                        // Inside the region's pyramid: x0 z <= hx <= x1 z, and so for y,
                        // with a pixel of slack for rounding.
                        let [x0, x1, y0, y1] = [
                            region[0] - 1.0,
                            region[1] + 1.0,
                            region[2] - 1.0,
                            region[3] + 1.0,
                        ];
                        let outside = |f: &dyn Fn(&Vec3) -> f32| points().all(|p| f(p) < 0.0);
                        if behind
                            || outside(&|p| p.x - x0 * p.z)
                            || outside(&|p| x1 * p.z - p.x)
                            || outside(&|p| p.y - y0 * p.z)
                            || outside(&|p| y1 * p.z - p.y)
                        {
                            continue;
                        }
                    }
                    let mut bb = match (ends[st], ends[st + 1]) {
                        (Some(a), Some(b)) => Some(union(a, b)),
                        _ => None,
                    };
                    for &k in &inner[st] {
                        bb = bb.zip(raster_box(&hk[k])).map(|(a, b)| union(a, b));
                    }
                    let bb = bb.unwrap_or(region);
                    if bb[1] < region[0]
                        || bb[0] >= region[1]
                        || bb[3] < region[2]
                        || bb[2] >= region[3]
                    {
                        continue;
                    }
                    // The micropolygon's box at time t within the stratum: the lerp of its
                    // boxes at the stratum's ends (a box's edges bound its corners', whose
                    // paths are straight between keys), widened by how far a projected
                    // path can bow off its chord (zero without perspective). It rejects most
                    // samples of the stratum box in a few operations.
                    let tb = match (ends[st], ends[st + 1], bow, inner[st].is_empty()) {
                        (Some(a), Some(b), Some(bow), true) => Some((a, b, bow)),
                        _ => None,
                    };
                    // With keys inside the stratum, the time box is piecewise: the boxes at
                    // the stratum's ends and at its inner keys, lerped within the piece
                    // holding the sample's time (motion is straight within each piece).
                    let pieces: Option<TimeBoxes> = match (tb, bow) {
                        (None, Some(_)) if !inner[st].is_empty() => {
                            let mut v = TimeBoxes::new();
                            let mut ok = ends[st].map(|b| v.push((bounds[st] as f32, b))).is_some();
                            for &k in &inner[st] {
                                ok &= key_boxes[k].map(|b| v.push((times32[k], b))).is_some();
                            }
                            ok &= ends[st + 1]
                                .map(|b| v.push((bounds[st + 1] as f32, b)))
                                .is_some();
                            ok.then_some(v)
                        }
                        _ => None,
                    };
                    let bow_now = bow.unwrap_or(0.0);
                    let t_start = bounds[st] as f32;
                    let px0 = (floor_i32(bb[0].max(region[0])) - self.px0).max(0);
                    let px1 = (floor_i32(bb[1].min(region[1] - 0.5)) - self.px0).min(self.pw - 1);
                    let py0 = (floor_i32(bb[2].max(region[2])) - self.py0).max(0);
                    let py1 = (floor_i32(bb[3].min(region[3] - 0.5)) - self.py0).min(self.ph - 1);
                    // The time box as lanes: corner-box edges at the stratum's start and
                    // their change over it, and the bow.
                    let lanes = tb.map(|(a, b, bow)| {
                        let start = [a[0] - bow, a[1] + bow, a[2] - bow, a[3] + bow];
                        let change = [b[0] - a[0], b[1] - a[1], b[2] - a[2], b[3] - a[3]];
                        (start, change)
                    });
                    for_each_stratum_run(
                        (npix, self.pw as usize),
                        st,
                        [px0, px1, py0, py1],
                        |base, n| {
                            tests += n as u64;
                            // Which of the (up to) four samples the time box keeps.
                            let mut mask: u32 = match &lanes {
                                Some((s0, ch)) => {
                                    // Lanes past the run read the next pixels' samples
                                    // (or the padding) and are masked off.
                                    let xs = Vec4::from_slice(&self.strat_x[base..base + 4]);
                                    let ys = Vec4::from_slice(&self.strat_y[base..base + 4]);
                                    let ts = Vec4::from_slice(&self.strat_t[base..base + 4]);
                                    let f = ((ts - Vec4::splat(t_start)) * inv_dt)
                                        .clamp(Vec4::ZERO, Vec4::ONE);
                                    let edge = |k: usize| Vec4::splat(s0[k]) + f * ch[k];
                                    let keep = xs.cmpge(edge(0))
                                        & xs.cmple(edge(1))
                                        & ys.cmpge(edge(2))
                                        & ys.cmple(edge(3));
                                    keep.bitmask() & ((1u32 << n) - 1)
                                }
                                None => match &pieces {
                                    Some(pc) => {
                                        let mut m = 0u32;
                                        for lane in 0..n {
                                            let k = base + lane;
                                            let (t, x, y) =
                                                (self.strat_t[k], self.strat_x[k], self.strat_y[k]);
                                            let i = pc[1..pc.len() - 1]
                                                .partition_point(|p| p.0 <= t)
                                                .min(pc.len() - 2);
                                            let ((ta, a), (tb, b)) = (pc[i], pc[i + 1]);
                                            let f = if tb > ta {
                                                ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
                                            } else {
                                                0.0
                                            };
                                            let at = |c: usize| a[c] + f * (b[c] - a[c]);
                                            if x >= at(0) - bow_now
                                                && x <= at(1) + bow_now
                                                && y >= at(2) - bow_now
                                                && y <= at(3) + bow_now
                                            {
                                                m |= 1 << lane;
                                            }
                                        }
                                        m
                                    }
                                    None => (1u32 << n) - 1,
                                },
                            };
                            while mask != 0 {
                                let lane = mask.trailing_zeros() as usize;
                                mask &= mask - 1;
                                let k = base + lane;
                                let (sample_x, sample_y, sample_t) =
                                    (self.strat_x[k], self.strat_y[k], self.strat_t[k]);
                                let (s, u) = segment_of(sample_t);
                                if s != edges_seg {
                                    edges_seg = s;
                                    let (a, b) = (&hl[s], &hl[(s + 1).min(keys - 1)]);
                                    edges = Some(SegmentEdges::new(a, b));
                                    dz = std::array::from_fn(|c| b[c].z - a[c].z);
                                }
                                let Some(seg) = edges.as_ref() else { continue };
                                if !in_front {
                                    let a = &hk[s];
                                    if (0..4).any(|c| a[c].z + u * dz[c] <= eye_eps) {
                                        continue;
                                    }
                                }
                                let pt = Vec3::new(sample_x - origin[0], sample_y - origin[1], 1.0);
                                let Some(hit) = seg.inside(pt, u) else {
                                    continue;
                                };
                                let fast = if perspective { hit.depth() } else { None };
                                // Orthographic, or a degenerate triangle: project the
                                // corners at t and fit the triangle's plane.
                                let z = fast.or_else(|| {
                                    let v = verts_at(&idx, sample_t as f64);
                                    if perspective && v.iter().any(|p| (p.z as f64) <= cam.eye_eps)
                                    {
                                        return None;
                                    }
                                    let r = v.map(|p| cam.project(p));
                                    triangle_depth(r, hit.first, sample_x, sample_y)
                                });
                                let Some(z) = z else { continue };
                                if z < near || z > far {
                                    continue;
                                }
                                hits += 1;
                                self.record_stratum_hit(g, m, key, k, z);
                            }
                        },
                    );
                }
            }
        }
        if let Some(v) = two_key.take() {
            self.two_key = v;
        }
        self.tests += tests;
        self.hits += hits;
    }
}
