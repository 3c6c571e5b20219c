//! The general path for moving micropolygons: several key segments, or perspective paths
//! that bow off their chords by more than the lean path allows. Each micropolygon is boxed
//! per time stratum from its corners at the stratum's ends and inner keys, and only that
//! stratum's samples in the box are tested (see `Samples::sample_moving`).

use glam::{Vec3, Vec4};
use smallvec::SmallVec;

use super::edges::SegmentEdges;
use super::motion_math::{
    corner_bow_rate, lerp_hair, live_interval, outside_region_view, raster_box, ray_quad_depth,
    triangle_depth, verts_at,
};
use super::moving::{FrontChecks, hidden_behind, stratum_all_nearer};
use super::segments::SegmentStrata;
use super::time_sorted::live_window;
use super::{Samples, faces_away, floor_i32, for_each_stratum_run_in};
use crate::reyes::camera::{Camera, RasterMap};
use crate::reyes::grid::Grid;
use crate::reyes::raster_rect::RasterRect;

/// What one bucket visit of a moving grid shares among its micropolygons, on the lean path
/// and the general one.
pub(super) struct MovingFrame {
    /// How the hidden-stratum checks of micropolygons facing the eye are paying.
    pub(super) front: FrontChecks,
    pub(super) keys: usize,
    /// The key times (the shutter's opening for a grid with one key).
    pub(super) times: Vec<f64>,
    pub(super) times32: Vec<f32>,
    /// Per key segment, one over its length (zero for a segment of no length).
    pub(super) inv_span: Vec<f32>,
    /// The time strata's bounds, `nstrata + 1` of them.
    pub(super) bounds: Vec<f64>,
    /// A two-key grid's segment's strata (for the lean path); empty for other grids.
    pub(super) two_key_strata: SegmentStrata,
    /// Which keys lie strictly inside each stratum (their boxes join the stratum's).
    inner: Vec<Vec<usize>>,
    nstrata: usize,
    open: f32,
    stratum_dt: f32,
    inv_dt: f32,
    /// Sample times are f32 and may sit a hair outside their stratum.
    pub(super) pad: f32,
    pub(super) region: RasterRect,
    /// The raster point every micropolygon's edge functions are taken relative to in this
    /// visit (`edge_origin`).
    pub(super) origin: [f32; 2],
    npix: usize,
    perspective: bool,
    eye_eps: f32,
    raster: RasterMap,
    pub(super) near: f32,
    pub(super) far: f32,
    /// The key segments in which some of the grid meets the region: every micropolygon is
    /// out of it in the others.
    pub(super) live_segs: SmallVec<[usize; 8]>,
}

impl MovingFrame {
    pub(super) fn new(
        g: &Grid,
        cam: &Camera,
        shutter: (f64, f64),
        nstrata: usize,
        region: RasterRect,
        npix: usize,
    ) -> MovingFrame {
        let times: Vec<f64> = if g.times.is_empty() {
            vec![shutter.0]
        } else {
            g.times.iter().map(|&t| t as f64).collect()
        };
        let (open, span) = (shutter.0, shutter.1 - shutter.0);
        let bounds: Vec<f64> = (0..=nstrata)
            .map(|k| open + span * k as f64 / nstrata as f64)
            .collect();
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
        let inner = (0..nstrata)
            .map(|st| {
                (0..times.len())
                    .filter(|&k| times[k] > bounds[st] && times[k] < bounds[st + 1])
                    .collect()
            })
            .collect();
        let stratum_dt = (span / nstrata as f64) as f32;
        let raster = cam.raster_map();
        let eye_eps = cam.eye_eps as f32;
        let live_segs = (0..keys.saturating_sub(1))
            .filter(|&s| {
                let Some(b) = g.segment_box.get(s) else {
                    return true;
                };
                if !b.meets(&region) {
                    return false;
                }
                // A vertex reaching the eye plane leaves the box unbounded; the grid can
                // still be wholly out of this region's view over the segment.
                if !cam.perspective || b.is_finite() {
                    return true;
                }
                let points: Vec<Vec3> = g.pos[s]
                    .iter()
                    .chain(&g.pos[s + 1])
                    .map(|&p| raster.homogeneous(p))
                    .collect();
                !outside_region_view(&points, region, eye_eps)
            })
            .collect();
        let mut fr = MovingFrame {
            two_key_strata: SegmentStrata::default(),
            keys,
            times,
            times32,
            inv_span,
            bounds,
            inner,
            nstrata,
            open: open as f32,
            stratum_dt,
            inv_dt: if stratum_dt > 0.0 {
                1.0 / stratum_dt
            } else {
                0.0
            },
            pad: 1e-5 * span as f32,
            region,
            origin: edge_origin(region),
            npix,
            perspective: cam.perspective,
            eye_eps: cam.eye_eps as f32,
            raster: cam.raster_map(),
            near: cam.near as f32,
            far: cam.far.min(f32::MAX as f64) as f32,
            live_segs,
            front: FrontChecks::default(),
        };
        if keys == 2 && fr.inv_span[0] > 0.0 {
            fr.two_key_strata = SegmentStrata::new(&fr, 0);
        }
        fr
    }

    /// The key segment holding `t`, and how far along it.
    fn segment_of(&self, t: f32) -> (usize, f32) {
        let keys = self.keys;
        if keys < 2 {
            return (0, 0.0);
        }
        let s = if keys == 2 {
            0
        } else {
            self.times32[1..keys - 1].partition_point(|&k| k <= t)
        };
        (
            s,
            ((t - self.times32[s]) * self.inv_span[s]).clamp(0.0, 1.0),
        )
    }

    /// The time stratum holding `t`, clamped to the shutter.
    fn stratum_of(&self, t: f32) -> usize {
        ((t - self.open) * self.inv_dt)
            .floor()
            .clamp(0.0, (self.nstrata - 1) as f32) as usize
    }
}

/// The raster point a bucket visit's edge functions are relative to: the region's centre,
/// in whole pixels.
///
/// Edge functions are cross products of homogeneous positions (raster position times
/// depth), which cancel badly in f32 far from their origin, so the origin is where the
/// samples are. It is the same for every micropolygon of the visit: a corner two
/// neighbours share then has the same relative coordinates in both, their shared edge's
/// function is exactly negated from one to the other, and no sample can fall between
/// them. (Taken at each micropolygon's first corner at the first key, neighbours rounded
/// their shared edges differently, and under a whip pan, where that corner is thousands of
/// pixels from the samples of later keys, about one sample in a hundred was lost.)
pub(super) fn edge_origin(region: RasterRect) -> [f32; 2] {
    [
        (0.5 * (region.x0 + region.x1)).floor(),
        (0.5 * (region.y0 + region.y1)).floor(),
    ]
}

/// A micropolygon's corners over the one key segment a stratum lies in, for boxing
/// samples at their own times (`SegmentEdges::inside_boxes_at`).
struct ExactBoxes {
    edges: SegmentEdges,
    /// The segment's first key time and one over its length.
    t0: f32,
    inv: f32,
    /// The times this segment's corners hold.
    span: (f32, f32),
    eye_eps: f32,
    /// The raster point `edges` are relative to (`edge_origin`).
    origin: [f32; 2],
}

impl ExactBoxes {
    /// The boxes of a micropolygon over key segment `s` of frame `fr`, from its corners
    /// there as `edges` (relative to its raster `origin`).
    fn new(edges: SegmentEdges, s: usize, fr: &MovingFrame, origin: [f32; 2]) -> ExactBoxes {
        // A sample a hair outside the stratum can be in the next segment, where this one's
        // corners do not hold it: such lanes are kept. Before the first key and after the
        // last the ends are held, as clamping holds them.
        let times = &fr.times32;
        let before = if s == 0 { f32::NEG_INFINITY } else { times[s] };
        let after = if s + 2 == fr.keys {
            f32::INFINITY
        } else {
            times[s + 1]
        };
        ExactBoxes {
            edges,
            t0: times[s],
            inv: fr.inv_span[s],
            span: (before, after),
            eye_eps: fr.eye_eps,
            origin,
        }
    }

    /// Of four stratum samples, the lanes (a bit each) that the box at their own times
    /// keeps, with those outside `span` kept too.
    #[inline]
    fn inside(&self, xs: Vec4, ys: Vec4, ts: Vec4) -> u32 {
        let us = ((ts - Vec4::splat(self.t0)) * self.inv).clamp(Vec4::ZERO, Vec4::ONE);
        let (ox, oy) = (Vec4::splat(self.origin[0]), Vec4::splat(self.origin[1]));
        let inside = self
            .edges
            .inside_boxes_at(xs - ox, ys - oy, us, self.eye_eps);
        let elsewhere = ts.cmplt(Vec4::splat(self.span.0)) | ts.cmpgt(Vec4::splat(self.span.1));
        inside | elsewhere.bitmask()
    }
}

/// One piece of a stratum with keys inside it: its times, and its raster boxes at both
/// ends with its bow, or none when it is out of the region's view.
struct Piece {
    t: (f32, f32),
    boxed: Option<(RasterRect, RasterRect, f32)>,
}

impl Piece {
    /// The raster box the piece can reach over its times (its end boxes' union grown by its
    /// bow), or none when it holds no sample.
    fn reach(&self) -> Option<RasterRect> {
        self.boxed.map(|(a, b, bow)| a.union_past_nan(b).grown(bow))
    }

    /// Whether the sample at `(x, y)` and time `t` (held to the piece's ends) can be in
    /// the micropolygon: inside the lerp of the end boxes at `t`, grown by the bow.
    #[inline]
    fn holds(&self, t: f32, x: f32, y: f32) -> bool {
        let Some((a, b, bow)) = self.boxed else {
            return false;
        };
        let (ta, tb) = self.t;
        let f = if tb > ta {
            ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        a.lerp(b, f).grown(bow).holds_point(x, y)
    }
}

/// A time in a stratum with keys inside it (its ends and those keys), the corners then and
/// their raster box (none with a corner at or behind the eye plane).
type Stop = (f32, [Vec3; 4], Option<RasterRect>);

/// Fills `v` with the pieces between consecutive stops, each boxed or out of the region's
/// view; false when one has no box and is in view. `bow` is None without perspective (no
/// bow), and otherwise a bow that holds for every piece, or none: then each boxed piece
/// has its own, from its ends.
fn pieces_between(
    stops: &[Stop],
    bow: Option<Option<f32>>,
    region: RasterRect,
    eye_eps: f32,
    v: &mut Vec<Piece>,
) -> bool {
    v.clear();
    for w in stops.windows(2) {
        let ((ta, ha, ba), (tb, hb, bb)) = (&w[0], &w[1]);
        let boxed = ba.zip(*bb).map(|(a, b)| {
            let bow = match bow {
                None => 0.0,
                Some(Some(bow)) => bow,
                Some(None) if tb > ta => segment_bow_rate(ha, hb, 1.0 / (tb - ta))
                    .map_or(f32::INFINITY, |r| r * (tb - ta) * (tb - ta)),
                Some(None) => 0.0,
            };
            (a, b, bow + lerp_hair(&a, &b))
        });
        if boxed.is_none() {
            let corners = [ha[0], ha[1], ha[2], ha[3], hb[0], hb[1], hb[2], hb[3]];
            if !outside_region_view(&corners, region, eye_eps) {
                return false;
            }
        }
        v.push(Piece {
            t: (*ta, *tb),
            boxed,
        });
    }
    true
}

/// Where a micropolygon of a two-key grid can be, row by row, over part of its segment.
///
/// A corner's homogeneous position is linear in the segment parameter u, so its raster
/// position runs straight from its first key's to its second's, reaching fraction
/// `s = u z1 / z(u)` of the way at u (z its depth; s = u without perspective), which rises
/// with u. The micropolygon at u is then inside the lerp of its two key boxes at some s
/// between its corners' least and greatest s then, and over a stretch of u inside the union
/// of those lerped boxes over an interval of s: the hull of the boxes at its ends (a box
/// whose edges move linearly sweeps the hull of where it starts and ends). Under a rush at
/// the eye, or any path bowing hard, the stratum's box is the box of a long diagonal streak,
/// mostly empty; the union's span in each pixel row is the streak itself.
struct StreakRows {
    /// The key boxes' edges at s = 0 and their change to s = 1, `RasterRect::lanes` order.
    a: [f32; 4],
    d: [f32; 4],
    /// The interval of s the stretch reaches, widened for rounding.
    s: (f32, f32),
    /// Slack for rounding in the lerped edges, pixels.
    slack: f32,
}

impl StreakRows {
    /// For a micropolygon with key boxes `boxes` and homogeneous corners `h` at its two keys,
    /// over segment parameters `(ua, ub)`.
    fn new(
        (a, b): (RasterRect, RasterRect),
        (h0, h1): (&[Vec3; 4], &[Vec3; 4]),
        (ua, ub): (f32, f32),
        perspective: bool,
    ) -> StreakRows {
        let s_at = |u: f32, c: usize| {
            if perspective {
                let (z0, z1) = (h0[c].z, h1[c].z);
                u * z1 / (z0 + u * (z1 - z0))
            } else {
                u
            }
        };
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for c in 0..4 {
            lo = lo.min(s_at(ua, c));
            hi = hi.max(s_at(ub, c));
        }
        let (ea, eb) = (a.to_array(), b.to_array());
        let d: [f32; 4] = std::array::from_fn(|k| eb[k] - ea[k]);
        let travel = d.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        let reach = ea.iter().chain(&eb).fold(0.0f32, |m, x| m.max(x.abs()));
        StreakRows {
            a: ea,
            d,
            // Eight units in the last place of s, and of the edges' reach.
            s: ((lo - 1e-6).max(0.0), (hi + 1e-6).min(1.0)),
            slack: 1e-6 * (travel + reach) + 1e-3,
        }
    }

    /// The raster x-span the stretch can reach in the pixel row from `y` to `y + 1`, or
    /// None when it cannot reach the row.
    #[inline]
    fn row_span(&self, y: f32) -> Option<(f32, f32)> {
        let (mut lo, mut hi) = self.s;
        let (e, d) = (self.slack, &self.d);
        // The box's top edge at s no lower than the row's bottom, and its bottom edge no
        // higher than the row's top: each holds on a half-line of s.
        let mut keep = |a: f32, d: f32, bound: f32, below: bool| {
            // a + s d <= bound when `below`, else >= bound.
            let gap = bound - a;
            if d == 0.0 {
                if (below && gap < 0.0) || (!below && gap > 0.0) {
                    hi = f32::NEG_INFINITY;
                }
            } else {
                let at = gap / d;
                if below == (d > 0.0) {
                    hi = hi.min(at);
                } else {
                    lo = lo.max(at);
                }
            }
        };
        keep(self.a[2], d[2], y + 1.0 + e, true);
        keep(self.a[3], d[3], y - e, false);
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return None;
        }
        let x0 = (self.a[0] + lo * d[0]).min(self.a[0] + hi * d[0]);
        let x1 = (self.a[1] + lo * d[1]).max(self.a[1] + hi * d[1]);
        Some((x0 - e, x1 + e))
    }
}

/// What a sample's edge test needs of the key segment holding its time.
struct SegmentSetup {
    seg: usize,
    /// The corners' edge lanes, relative to the visit's origin (`edge_origin`).
    edges: SegmentEdges,
    /// Each corner's change of depth over the segment.
    dz: [f32; 4],
    /// Every corner in front of the eye throughout the segment.
    in_front: bool,
}

/// A bucket visit's working space for the general path, reused from one micropolygon to
/// the next.
pub(super) struct GeneralScratch {
    kc: KeyCorners,
    /// The micropolygon's runs of live strata and its bow rate over them, as the plain
    /// pass found them.
    live: (SmallVec<[(usize, usize); 4]>, Option<f32>),
    /// The micropolygon's raster box at each stratum bound, and whether it has been made
    /// for this micropolygon.
    ends: Vec<Option<RasterRect>>,
    ends_made: Vec<bool>,
    /// The pieces of the stratum being sampled, when keys lie inside it.
    pieces: Vec<Piece>,
    /// The pixel rects of that stratum to look at.
    looks: Vec<[i32; 4]>,
}

impl GeneralScratch {
    pub(super) fn new(keys: usize, nstrata: usize) -> GeneralScratch {
        GeneralScratch {
            kc: KeyCorners::new(keys),
            live: (SmallVec::new(), None),
            ends: vec![None; nstrata + 1],
            ends_made: vec![false; nstrata + 1],
            pieces: Vec::new(),
            looks: Vec::new(),
        }
    }
}

/// How far any corner of a moving micropolygon's projection can bow off its chord between
/// two times within the key segment from corners `a` to `b` (`1 / inv` long), per unit time
/// squared (multiply by the interval squared); None when a corner reaches the eye plane
/// (then no time box is used).
///
/// A corner's raster x is hx(t) / hz(t) with both linear in t within a key segment, whose
/// second derivative is 2 hz' (hz' hx - hx' hz) / hz^3 (the bracket is the same at every
/// t); a curve strays from its chord by at most an eighth of that times the interval
/// squared. The smallest depth of a segment is at one of its keys.
fn segment_bow_rate(a: &[Vec3; 4], b: &[Vec3; 4], inv: f32) -> Option<f32> {
    if inv <= 0.0 {
        return Some(0.0);
    }
    let mut rate = 0.0f32;
    for (&p, &q) in a.iter().zip(b) {
        rate = rate.max(corner_bow_rate(p, q, inv)?);
    }
    Some(rate)
}

/// Stratum boxes over at least this many pixels are worth a look for a narrower time
/// window (`time_sorted::live_window`).
const BY_TIME_FROM: usize = 16;

/// The samples found by time are taken instead of the box's pixels when they are fewer by
/// this factor: the box's samples are looked at four to a step.
const BY_TIME_GAIN: usize = 4;

/// Above this bow (pixels) over a stratum, the general path bounds the bow again from
/// the stratum's own ends, which costs two corner lerps a stratum.
const LOCAL_BOW_FROM: f32 = 0.5;

/// What a micropolygon's corners at a key are made from.
struct KeySource<'a> {
    pos: &'a [Vec<Vec3>],
    inv_span: &'a [f32],
    raster: RasterMap,
    perspective: bool,
    eye_eps: f32,
}

/// One micropolygon's homogeneous corners and raster boxes at the grid's keys, and its bow
/// rate per key segment, made only for the keys a bucket visit reads: under long multi-key
/// motion a micropolygon meets a bucket in a few of its segments, and the per-key work of
/// the others would be wasted. Reused from one micropolygon to the next.
struct KeyCorners {
    h: Vec<[Vec3; 4]>,
    boxes: Vec<Option<RasterRect>>,
    rate: Vec<Option<f32>>,
    /// Which micropolygon key `k` (and segment `k`'s rate) was last made for.
    made: Vec<u32>,
    rate_made: Vec<u32>,
    stamp: u32,
}

impl KeyCorners {
    fn new(keys: usize) -> KeyCorners {
        KeyCorners {
            h: vec![[Vec3::ZERO; 4]; keys],
            boxes: vec![None; keys],
            rate: vec![None; keys],
            made: vec![0; keys],
            rate_made: vec![0; keys],
            stamp: 0,
        }
    }

    /// Forgets the previous micropolygon's keys.
    fn next(&mut self) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.made.fill(0);
            self.rate_made.fill(0);
            self.stamp = 1;
        }
    }

    #[inline(always)]
    fn key(&mut self, src: &KeySource, idx: &[usize; 4], k: usize) {
        if self.made[k] == self.stamp {
            return;
        }
        self.made[k] = self.stamp;
        let a = &src.pos[k];
        self.h[k] = idx.map(|i| src.raster.homogeneous(a[i]));
        self.boxes[k] = raster_box(&self.h[k], src.perspective, src.eye_eps);
    }

    /// Makes segment `s`'s two keys and returns its bow rate (`segment_bow_rate`; zero
    /// without perspective).
    #[inline]
    fn segment(&mut self, src: &KeySource, idx: &[usize; 4], s: usize) -> Option<f32> {
        self.key(src, idx, s);
        self.key(src, idx, s + 1);
        if self.rate_made[s] != self.stamp {
            self.rate_made[s] = self.stamp;
            self.rate[s] = if src.perspective {
                segment_bow_rate(&self.h[s], &self.h[s + 1], src.inv_span[s])
            } else {
                Some(0.0)
            };
        }
        self.rate[s]
    }

    /// Whether no corner's depth changes over segment `s` (made for this micropolygon), so
    /// that raster motion is linear there.
    fn still_depth(&self, s: usize) -> bool {
        self.rate_made[s] == self.stamp && self.rate[s] == Some(0.0)
    }

    /// The corners at parameter `u` of segment `s` (or at the only key).
    fn at(&self, (s, u): (usize, f32)) -> [Vec3; 4] {
        debug_assert_eq!(self.made[s], self.stamp, "key {s} read before it was made");
        if self.h.len() < 2 {
            return self.h[0];
        }
        debug_assert_eq!(self.made[s + 1], self.stamp);
        let (a, b) = (&self.h[s], &self.h[s + 1]);
        std::array::from_fn(|c| a[c].lerp(b[c], u))
    }
}

/// Micropolygon `idx`'s runs of live strata in bucket visit `fr`, disjoint and in order,
/// and the greatest bow rate of its path over the key segments they reach (None where a
/// corner reaches the eye plane there), making its keys in `kc` as it goes.
///
/// Within a key segment the box moves linearly (within the bow), so the times at which it
/// can meet the region form one run per segment, solved for directly; only strata in those
/// runs are visited (a micropolygon crosses a bucket in a few of its strata).
// Inlined into `sample_general`: out of line, the rushing square took 2% more instructions.
#[inline(always)]
fn live_strata(
    kc: &mut KeyCorners,
    src: &KeySource,
    idx: &[usize; 4],
    fr: &MovingFrame,
) -> (SmallVec<[(usize, usize); 4]>, Option<f32>) {
    let MovingFrame {
        keys,
        nstrata,
        pad,
        region,
        perspective,
        eye_eps,
        ..
    } = *fr;
    let (times32, bounds) = (&fr.times32, &fr.bounds);
    let segment_of = |t: f32| fr.segment_of(t);
    // Runs of live strata, one per live segment (neighbours may share strata).
    let mut runs: SmallVec<[(usize, usize); 4]> = SmallVec::new();
    if keys < 2 {
        kc.key(src, idx, 0);
        runs.push((0, nstrata - 1));
    } else {
        let to_st = |t: f32| fr.stratum_of(t);
        for &s in &fr.live_segs {
            let rate = kc.segment(src, idx, s);
            let (ta, tb) = (times32[s], times32[s + 1]);
            let seg_bow = rate.map(|r| r * (tb - ta) * (tb - ta));
            let u = match (kc.boxes[s], kc.boxes[s + 1], seg_bow) {
                // Boxed at both keys, so in front of the eye throughout. Grown by a
                // large bow the lerped boxes are loose; the side planes of the
                // region's view are exact for straight homogeneous motion.
                (Some(a), Some(b), Some(bw)) if bw > LOCAL_BOW_FROM => {
                    live_interval(&a, &b, bw, region).and_then(|(u0, u1)| {
                        let (w0, w1) = live_window(&kc.h[s], &kc.h[s + 1], region, perspective)?;
                        let (lo, hi) = (u0.max(w0), u1.min(w1));
                        (lo <= hi).then_some((lo, hi))
                    })
                }
                (Some(a), Some(b), Some(bw)) => live_interval(&a, &b, bw, region),
                _ if perspective => {
                    let (a, b) = (&kc.h[s], &kc.h[s + 1]);
                    let corners = [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]];
                    (!outside_region_view(&corners, region, eye_eps)).then_some((0.0, 1.0))
                }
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
                runs.push((to_st(x - pad), to_st(y + pad)));
            }
        }
    }
    // Many short key segments can share a stratum (sub-keys of a fast turn): merged,
    // the runs are disjoint, and each stratum and key is visited once below.
    runs.sort_unstable();
    let mut merged: SmallVec<[(usize, usize); 4]> = SmallVec::new();
    for (a, b) in runs {
        match merged.last_mut() {
            Some(last) if a <= last.1 + 1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    let runs = merged;
    // The keys the live strata reach (their ends, inner keys and samples, with
    // the samples' pad), and how far a path can bow there.
    let mut bow_rate = Some(0.0f32);
    if keys >= 2 {
        for &(a, b) in &runs {
            let lo = segment_of(bounds[a] as f32 - pad).0;
            let hi = segment_of(bounds[b + 1] as f32 + pad).0;
            for s in lo..=hi {
                let r = kc.segment(src, idx, s);
                bow_rate = bow_rate.zip(r).map(|(a, b)| a.max(b));
            }
        }
    }
    (runs, bow_rate)
}

/// The bow (pixels) past which a stratum's time box counts as loose in `sample_general`.
const LOOSE_BOW: f32 = 1.0;

impl Samples {
    /// Samples micropolygon `m` (corners `idx`) of moving grid `g` in the bucket: the
    /// general path of `sample_moving`. Returns its sample tests and hits.
    #[inline(never)]
    ///
    /// `LOOSE` says whether a stratum may be loose (see `LOOSE_BOW`). A micropolygon is
    /// first sampled without: once its bow is known it is begun again with, if it needs
    /// it. The loose strata's code, though it never ran there, slowed the others' loop
    /// (grid100's crop: 2.27 against 2.12 G instructions).
    pub(super) fn sample_general<const LOOSE: bool>(
        &mut self,
        g: &Grid,
        cam: &Camera,
        fr: &MovingFrame,
        scratch: &mut GeneralScratch,
        m: usize,
        idx: [usize; 4],
    ) -> (u64, u64) {
        let MovingFrame {
            keys,
            nstrata,
            stratum_dt,
            inv_dt,
            pad,
            region,
            npix,
            perspective,
            eye_eps,
            near,
            far,
            ..
        } = *fr;
        let (times32, bounds, inner) = (&fr.times32, &fr.bounds, &fr.inner);
        let GeneralScratch {
            kc,
            live,
            ends,
            ends_made,
            pieces: piece_list,
            looks,
        } = scratch;
        let src = KeySource {
            pos: &g.pos,
            inv_span: &fr.inv_span,
            raster: fr.raster,
            perspective,
            eye_eps,
        };
        let segment_of = |t: f32| fr.segment_of(t);
        let verts_at = |idx: &[usize; 4], t: f64| verts_at(&g.pos, &fr.times, idx, t);
        let raster_box = |h: &[Vec3; 4]| raster_box(h, perspective, eye_eps);
        // Where a box has a NaN edge (a NaN corner), the other's is kept.
        let union = RasterRect::union_past_nan;
        let (mut tests, mut hits, mut hidden) = (0u64, 0u64, false);
        // The loose pass only ever follows the plain one for the same micropolygon, and
        // keeps the keys that one made.
        if !LOOSE {
            kc.next();
        }
        // The loose pass follows the plain one for the same micropolygon at once, and takes
        // the live strata and the bow rate it found.
        if !LOOSE {
            *live = live_strata(kc, &src, &idx, fr);
        }
        let (runs, bow_rate) = live.clone();
        kc.key(&src, &idx, 0);
        // The first key's projected corners, for the facing test of `hidden_behind`.
        let behind = if g.hidden_depth.is_empty() {
            None
        } else {
            let first = kc.h[0].map(|h| match perspective {
                true if h.z > eye_eps => [h.x / h.z, h.y / h.z],
                true => [f32::NAN; 2],
                false => [h.x, h.y],
            });
            hidden_behind(g, m, faces_away(g.away_sign, first), &fr.front)
        };
        let (behind, front) = (behind.map(|b| b.0), behind.is_some_and(|b| b.1));
        let origin = fr.origin;
        let relative = |h: &[Vec3; 4]| {
            h.map(|mut p| {
                let w = if perspective { p.z } else { 1.0 };
                p.x -= origin[0] * w;
                p.y -= origin[1] * w;
                p
            })
        };
        let bow = bow_rate.map(|r| r * stratum_dt * stratum_dt);
        // A stratum's bow is at most the micropolygon's, so none is loose unless this is.
        let loose = perspective && keys >= 2 && bow.is_none_or(|b| b > LOOSE_BOW);
        if loose && !LOOSE {
            return self.sample_general::<true>(g, cam, fr, scratch, m, idx);
        }
        let key = g.key.wrapping_add(m as u64);
        // The edge set-ups of the last two key segments the samples were in: with a key
        // inside a stratum, its samples alternate between the two segments around it.
        let mut setups: [Option<SegmentSetup>; 2] = [None, None];
        let mut cur = 0;
        // Out of `self` while the strata are visited, which record hits through it.
        let mut by_time = std::mem::take(&mut self.strata.by_time);
        // Stratum end boxes are made only for the live strata: most micropolygons
        // cross a bucket in a fraction of the shutter.
        for &(a, b) in &runs {
            ends_made[a..=b + 1].iter_mut().for_each(|m| *m = false);
        }
        // Half-open ranges: an inclusive range's iterator tests a flag at every step.
        for st in runs.iter().flat_map(|&(a, b)| a..b + 1) {
            for e in [st, st + 1] {
                if !ends_made[e] {
                    ends_made[e] = true;
                    // No depth change within a segment: raster motion is linear
                    // there, and so is the box between the key boxes.
                    let (sg, u) = segment_of(bounds[e] as f32);
                    let still_depth = keys >= 2 && kc.still_depth(sg);
                    ends[e] = match (still_depth, kc.boxes[sg], kc.boxes.get(sg + 1)) {
                        (true, Some(a), Some(Some(b))) => {
                            Some(a.lerp(*b, u).grown(lerp_hair(&a, b)))
                        }
                        _ => raster_box(&kc.at((sg, u))),
                    };
                }
            }
            // A corner at or behind the eye plane leaves the stratum box unbounded, and
            // every sample of the bucket in the stratum would be tested. The
            // micropolygon is still out of sight if its corners at the stratum's ends
            // and inner keys are all out of the region's view: homogeneous positions are
            // linear in time, so they stay out in between.
            if perspective && (ends[st].is_none() || ends[st + 1].is_none()) {
                let mut points: SmallVec<[Vec3; 16]> = SmallVec::new();
                for t in [bounds[st], bounds[st + 1]] {
                    points.extend(kc.at(segment_of(t as f32)));
                }
                for &k in &inner[st] {
                    points.extend(kc.h[k]);
                }
                if outside_region_view(&points, region, eye_eps) {
                    continue;
                }
            }
            // With keys inside the stratum, the time box is piecewise: each piece between
            // its end times (the stratum's ends and the inner keys) has the lerp of its
            // end boxes, widened by its own bow (motion is straight within each piece).
            // A piece with a corner at or behind the eye plane at an end has no box, but
            // may be wholly out of the region's view, and then holds no sample; if it is
            // not, the stratum falls back to the whole region, with no time box.
            let pieces: Option<&[Piece]> = if inner[st].is_empty() {
                None
            } else {
                let mut stops: SmallVec<[Stop; 8]> = SmallVec::new();
                let start = bounds[st] as f32;
                stops.push((start, kc.at(segment_of(start)), ends[st]));
                for &k in &inner[st] {
                    stops.push((times32[k], kc.h[k], kc.boxes[k]));
                }
                let end = bounds[st + 1] as f32;
                stops.push((end, kc.at(segment_of(end)), ends[st + 1]));
                // A small bow over the whole micropolygon holds for every piece; a large
                // one (or none) is worth bounding again from each piece's own ends.
                let shared = bow.filter(|&b| b <= LOOSE_BOW);
                pieces_between(
                    &stops,
                    perspective.then_some(shared),
                    region,
                    eye_eps,
                    piece_list,
                )
                .then_some(&piece_list[..])
            };
            let bb = match &pieces {
                Some(pc) => match pc.iter().filter_map(Piece::reach).reduce(union) {
                    Some(b) => b,
                    None => continue,
                },
                None => {
                    let mut bb = match (ends[st], ends[st + 1]) {
                        (Some(a), Some(b)) => Some(union(a, b)),
                        _ => None,
                    };
                    for &k in &inner[st] {
                        bb = bb.zip(kc.boxes[k]).map(|(a, b)| union(a, b));
                    }
                    bb.unwrap_or(region)
                }
            };
            if !bb.meets(&region) {
                continue;
            }
            // The micropolygon's box at time t within the stratum: the lerp of its
            // boxes at the stratum's ends (a box's edges bound its corners', whose
            // paths are straight between keys), widened by how far a projected
            // path can bow off its chord (zero without perspective). It rejects most
            // samples of the stratum box in a few operations.
            //
            // The micropolygon's bow is taken at its nearest depth over every live
            // segment. A path rushing at the eye (or through it, where there is no bow
            // bound at all) bows far less in strata away from its nearest point: there,
            // the stratum's own ends give the bound (within one key segment).
            let bow = match bow {
                Some(b) if b <= LOCAL_BOW_FROM => Some(b),
                _ if keys >= 2 && inner[st].is_empty() => {
                    let (ta, tb) = (bounds[st] as f32, bounds[st + 1] as f32);
                    let local = (tb > ta && ends[st].is_some() && ends[st + 1].is_some())
                        .then(|| {
                            let (p, q) = (kc.at(segment_of(ta)), kc.at(segment_of(tb)));
                            segment_bow_rate(&p, &q, 1.0 / (tb - ta))
                                .map(|r| r * (tb - ta) * (tb - ta))
                        })
                        .flatten();
                    match (bow, local) {
                        (Some(b), Some(l)) => Some(b.min(l)),
                        (b, l) => b.or(l),
                    }
                }
                _ => bow,
            };
            let tb = match (ends[st], ends[st + 1], bow, inner[st].is_empty()) {
                (Some(a), Some(b), Some(bow), true) => Some((a, b, bow)),
                _ => None,
            };
            let t_start = bounds[st] as f32;
            let px0 = (floor_i32(bb.x0.max(region.x0)) - self.buf.px0).max(0);
            let px1 = (floor_i32(bb.x1.min(region.x1 - 0.5)) - self.buf.px0).min(self.buf.pw - 1);
            let py0 = (floor_i32(bb.y0.max(region.y0)) - self.buf.py0).max(0);
            let py1 = (floor_i32(bb.y1.min(region.y1 - 0.5)) - self.buf.py0).min(self.buf.ph - 1);
            if let Some(behind) = behind
                && stratum_all_nearer(
                    &self.strata.z,
                    (npix, self.buf.pw as usize),
                    st,
                    [px0, px1, py0, py1],
                    behind,
                )
            {
                hidden = true;
                continue;
            }
            // A stratum box over many pixels may hold the micropolygon's path across the
            // bucket in a sliver of the stratum's time (a surface rushing at the eye moves
            // hundreds of pixels in one): then only the samples from that sliver are
            // looked at, found by time.
            let pixels = ((px1 - px0 + 1).max(0) * (py1 - py0 + 1).max(0)) as usize;
            let mut by_time_window = None;
            // A loose stratum of a two-key grid in front of the eye at both keys: the
            // pixels looked at are each row's span of the micropolygon's streak over the
            // stratum (`StreakRows`), not its box's, and the corners' box at each sample's
            // time is used (`exact`, below). The streak's rows already leave out what a
            // time window would, for less than the window costs.
            let streak_keys =
                (LOOSE && keys == 2 && inner[st].is_empty() && bow.is_none_or(|b| b > LOOSE_BOW))
                    .then(|| kc.boxes[0].zip(kc.boxes[1]))
                    .flatten();
            if streak_keys.is_none() && pieces.is_none() && keys >= 2 && pixels >= BY_TIME_FROM {
                let (ta, tb) = (bounds[st] as f32, bounds[st + 1] as f32);
                let (p, q) = (kc.at(segment_of(ta)), kc.at(segment_of(tb)));
                let in_front = !perspective || p.iter().chain(&q).all(|h| h.z > eye_eps);
                if in_front {
                    let Some((u0, u1)) = live_window(&p, &q, region, perspective) else {
                        continue;
                    };
                    // Samples a hair outside the stratum belong to it too; where the
                    // window reaches an end of the stratum, so do they.
                    let lo = if u0 <= 0.0 {
                        f32::NEG_INFINITY
                    } else {
                        ta + u0 * (tb - ta)
                    };
                    let hi = if u1 >= 1.0 {
                        f32::INFINITY
                    } else {
                        ta + u1 * (tb - ta)
                    };
                    by_time_window = Some((lo, hi));
                }
            }
            if by_time_window.is_some() && !by_time.ready {
                by_time.build(&self.strata.t[..nstrata * npix], nstrata, npix);
            }
            let by_time_samples = by_time_window
                .map(|w| by_time.within(st, npix, w))
                .filter(|c| c.len() * BY_TIME_GAIN < pixels);
            // Where the time box is loose (a large bow, or none: a corner reaches the eye
            // plane) and the stratum lies in one key segment, the corners' box at each
            // sample's own time takes its place: it costs a division a corner, and
            // rejects nearly every sample the edge test would. Samples seen with a corner
            // at or behind the eye plane go to the edge test, as before.
            // (A loose pass is only begun for a perspective grid with keys, above.)
            let exact =
                (LOOSE && inner[st].is_empty() && bow.is_none_or(|b| b > LOOSE_BOW)).then(|| {
                    let s = segment_of(0.5 * (bounds[st] + bounds[st + 1]) as f32).0;
                    kc.key(&src, &idx, s);
                    kc.key(&src, &idx, s + 1);
                    let edges = SegmentEdges::new(&relative(&kc.h[s]), &relative(&kc.h[s + 1]));
                    ExactBoxes::new(edges, s, fr, origin)
                });
            // The time box as lanes: corner-box edges at the stratum's start, grown by the
            // bow, and their change over it.
            let lanes = tb.filter(|_| exact.is_none()).map(|(a, b, bow)| {
                let start = a.grown(bow + lerp_hair(&a, &b));
                (start.to_array(), a.edge_steps(b))
            });
            let (rx0, ry0, pw) = (self.buf.px0, self.buf.py0, self.buf.pw as usize);
            let streak = streak_keys.map(|boxes| {
                let u = |t: f32| ((t - times32[0]) * fr.inv_span[0]).clamp(0.0, 1.0);
                let stretch = (u(bounds[st] as f32 - pad), u(bounds[st + 1] as f32 + pad));
                StreakRows::new(boxes, (&kc.h[0], &kc.h[1]), stretch, perspective)
            });
            let mut visit = |base: usize, n: usize| {
                tests += n as u64;
                // Which of the (up to) four samples the time box keeps.
                let mut mask: u32 = match (&lanes, &exact) {
                    (Some((s0, ch)), _) => {
                        // Lanes past the run read the next pixels' samples
                        // (or the padding) and are masked off.
                        let xs = Vec4::from_slice(&self.strata.x[base..base + 4]);
                        let ys = Vec4::from_slice(&self.strata.y[base..base + 4]);
                        let ts = Vec4::from_slice(&self.strata.t[base..base + 4]);
                        let f = ((ts - Vec4::splat(t_start)) * inv_dt).clamp(Vec4::ZERO, Vec4::ONE);
                        let edge = |k: usize| Vec4::splat(s0[k]) + f * ch[k];
                        let keep = xs.cmpge(edge(0))
                            & xs.cmple(edge(1))
                            & ys.cmpge(edge(2))
                            & ys.cmple(edge(3));
                        keep.bitmask() & ((1u32 << n) - 1)
                    }
                    (None, Some(ex)) => {
                        let xs = Vec4::from_slice(&self.strata.x[base..base + 4]);
                        let ys = Vec4::from_slice(&self.strata.y[base..base + 4]);
                        let ts = Vec4::from_slice(&self.strata.t[base..base + 4]);
                        ex.inside(xs, ys, ts) & ((1u32 << n) - 1)
                    }
                    (None, None) => match &pieces {
                        Some(pc) => {
                            let mut m = 0u32;
                            for lane in 0..n {
                                let k = base + lane;
                                let (t, x, y) =
                                    (self.strata.t[k], self.strata.x[k], self.strata.y[k]);
                                // A sample a hair outside the stratum takes its first or
                                // last piece, whose boxes are held past their ends.
                                let i = pc[..pc.len() - 1].partition_point(|p| p.t.1 <= t);
                                if pc[i].holds(t, x, y) {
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
                        (self.strata.x[k], self.strata.y[k], self.strata.t[k]);
                    let (s, u) = segment_of(sample_t);
                    if setups[cur].as_ref().is_none_or(|x| x.seg != s) {
                        cur = 1 - cur;
                        if setups[cur].as_ref().is_none_or(|x| x.seg != s) {
                            let next = (s + 1).min(keys - 1);
                            // A sample a hair outside its stratum can reach a key
                            // the visit has not made yet.
                            kc.key(&src, &idx, s);
                            kc.key(&src, &idx, next);
                            let (a, b) = (&kc.h[s], &kc.h[next]);
                            setups[cur] = Some(SegmentSetup {
                                seg: s,
                                edges: SegmentEdges::new(&relative(a), &relative(b)),
                                dz: std::array::from_fn(|c| b[c].z - a[c].z),
                                // In front of the eye at both keys means in front
                                // throughout: depth is a convex combination of theirs.
                                in_front: !perspective || a.iter().chain(b).all(|p| p.z > eye_eps),
                            });
                        }
                    }
                    let Some(setup) = setups[cur].as_ref() else {
                        continue;
                    };
                    if !setup.in_front {
                        let a = &kc.h[s];
                        if (0..4).any(|c| a[c].z + u * setup.dz[c] <= eye_eps) {
                            let v = verts_at(&idx, sample_t as f64);
                            let z = ray_quad_depth(cam, v, sample_x, sample_y);
                            if let Some(z) = z.filter(|z| (near..=far).contains(z)) {
                                hits += 1;
                                self.record_stratum_hit(g, m, key, k, z);
                            }
                            continue;
                        }
                    }
                    let pt = Vec3::new(sample_x - origin[0], sample_y - origin[1], 1.0);
                    let Some(hit) = setup.edges.inside(pt, u) else {
                        continue;
                    };
                    let fast = if perspective { hit.depth() } else { None };
                    // Orthographic, or a degenerate triangle: project the
                    // corners at t and fit the triangle's plane.
                    let z = fast.or_else(|| {
                        let v = verts_at(&idx, sample_t as f64);
                        if perspective && v.iter().any(|p| (p.z as f64) <= cam.eye_eps) {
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
            };
            // The pixel rects to look at: the stratum box's, or with keys inside the stratum
            // (whose box holds a path that may turn) one a row, only where some piece's box
            // (the boxes at its two ends, with its bow) reaches, as every sample the
            // pieces' time boxes keep is there. One call of the run loop below keeps the
            // sampling closure inlined into it.
            if let Some(samples) = by_time_samples {
                let first = st * npix;
                for &k in samples {
                    let pix = k as usize - first;
                    let (px, py) = ((pix % pw) as i32, (pix / pw) as i32);
                    if px >= px0 && px <= px1 && py >= py0 && py <= py1 {
                        visit(k as usize, 1);
                    }
                }
                continue;
            }
            looks.clear();
            match pieces {
                Some(pc) => {
                    let rect = |p: &Piece| {
                        p.reach().map(|b| {
                            [
                                floor_i32(b.x0) - rx0,
                                floor_i32(b.x1) - rx0,
                                floor_i32(b.y0) - ry0,
                                floor_i32(b.y1) - ry0,
                            ]
                        })
                    };
                    let rects: SmallVec<[[i32; 4]; 8]> = pc.iter().filter_map(rect).collect();
                    for py in py0..=py1 {
                        let (mut lo, mut hi) = (i32::MAX, i32::MIN);
                        for r in rects.iter().filter(|r| r[2] <= py && py <= r[3]) {
                            (lo, hi) = (lo.min(r[0]), hi.max(r[1]));
                        }
                        let (lo, hi) = (lo.max(px0), hi.min(px1));
                        if lo <= hi {
                            looks.push([lo, hi, py, py]);
                        }
                    }
                }
                None => match &streak {
                    Some(sr) => {
                        for py in py0..=py1 {
                            if let Some((x0, x1)) = sr.row_span((py + ry0) as f32) {
                                let lo = (floor_i32(x0) - rx0).max(px0);
                                let hi = (floor_i32(x1) - rx0).min(px1);
                                if lo <= hi {
                                    looks.push([lo, hi, py, py]);
                                }
                            }
                        }
                    }
                    None => looks.push([px0, px1, py0, py1]),
                },
            }
            for_each_stratum_run_in(looks, (npix, pw), st, visit);
        }
        self.strata.by_time = by_time;
        if front {
            fr.front.record(hidden);
        }
        if tests == 0 && hidden {
            self.occluded += 1;
        }
        (tests, hits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// Containment: random two-key micropolygons in front of the eye (homogeneous raster
    /// corners, some rushing at the eye, some receding, some sliding), over random stretches
    /// of their segment; every point of either triangle of the corners at a time in the
    /// stretch lies in its pixel row's span. And the spans are narrower than the stretch's
    /// box for a diagonal streak, or they would not be worth their cost.
    #[test]
    fn every_point_a_streak_reaches_is_in_its_row_span() {
        let mut rng = Rng::new(0x57_4ea6);
        let mut narrower = 0;
        for case in 0..3000 {
            let mut r = || rng.next_f32();
            let perspective = case % 5 != 0;
            let z0 = 0.05 + 20.0 * r();
            let z1 = if r() < 0.5 {
                0.05 + 0.2 * r()
            } else {
                0.05 + 20.0 * r()
            };
            let centre = [(r() - 0.5) * 400.0, (r() - 0.5) * 400.0];
            let travel = [(r() - 0.5) * 300.0, (r() - 0.5) * 300.0];
            let size = 0.2 + 5.0 * r();
            let corner = |k: usize, c: usize, r: &mut dyn FnMut() -> f32| {
                let (x, y) = (
                    centre[0] + travel[0] * k as f32 + size * (c % 2) as f32 + 0.3 * r(),
                    centre[1] + travel[1] * k as f32 + size * (c / 2) as f32 + 0.3 * r(),
                );
                let z = if !perspective {
                    1.0
                } else if k == 0 {
                    z0 * (1.0 + 0.1 * r())
                } else {
                    z1 * (1.0 + 0.1 * r())
                };
                // Homogeneous: raster position times depth.
                Vec3::new(x * z, y * z, z)
            };
            let h0: [Vec3; 4] = std::array::from_fn(|c| corner(0, c, &mut r));
            let h1: [Vec3; 4] = std::array::from_fn(|c| corner(1, c, &mut r));
            let (Some(a), Some(b)) = (
                raster_box(&h0, perspective, 1e-4),
                raster_box(&h1, perspective, 1e-4),
            ) else {
                continue;
            };
            let (mut ua, mut ub) = (r(), r());
            if ua > ub {
                (ua, ub) = (ub, ua);
            }
            let rows = StreakRows::new((a, b), (&h0, &h1), (ua, ub), perspective);
            let project = |h: Vec3| {
                if perspective {
                    [h.x / h.z, h.y / h.z]
                } else {
                    [h.x, h.y]
                }
            };
            let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
            for _ in 0..40 {
                let u = ua + r() * (ub - ua);
                let at: [[f32; 2]; 4] = std::array::from_fn(|c| project(h0[c].lerp(h1[c], u)));
                let (mut p, mut q) = (r(), r());
                if p + q > 1.0 {
                    (p, q) = (1.0 - p, 1.0 - q);
                }
                let tri = if r() < 0.5 { [0, 1, 3] } else { [0, 3, 2] };
                let pt: [f32; 2] = std::array::from_fn(|k| {
                    at[tri[0]][k]
                        + p * (at[tri[1]][k] - at[tri[0]][k])
                        + q * (at[tri[2]][k] - at[tri[0]][k])
                });
                for k in 0..2 {
                    lo[k] = lo[k].min(pt[k]);
                    hi[k] = hi[k].max(pt[k]);
                }
                let y = pt[1].floor();
                let span = rows.row_span(y);
                assert!(
                    span.is_some_and(|(x0, x1)| x0 <= pt[0] && pt[0] <= x1),
                    "case {case}: point {pt:?} at u {u} is outside its row's span {span:?}"
                );
            }
            // The widest row span against the width of the points' box.
            let widest = (lo[1].floor() as i32..=hi[1].floor() as i32)
                .filter_map(|y| rows.row_span(y as f32))
                .map(|(x0, x1)| x1 - x0)
                .fold(0.0f32, f32::max);
            if widest < 0.5 * (hi[0] - lo[0]) {
                narrower += 1;
            }
        }
        assert!(
            narrower > 500,
            "only {narrower} streaks had narrower rows than their box"
        );
    }
}
