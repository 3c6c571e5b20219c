//! Grids with more than two keys on the lean path. A bucket visit takes each key segment in
//! which the grid meets the bucket as a two-key grid of its own, over just the samples
//! whose times that segment owns (the ones `motion::segment` places in it), and a
//! micropolygon the lean path can take in every such segment is sampled segment by
//! segment. The others go to the general path whole. Both paths place a sample in the same
//! segment and lerp its corners there alike, so they record the same hits.

use super::Samples;
use super::general::{GeneralScratch, MovingFrame};
use super::lean::TwoKeyVertices;
use super::sheared::ShearCache;
use crate::reyes::camera::Camera;
use crate::reyes::grid::Grid;
use crate::reyes::grid::lean_boxes::{LeanBoxes, segment_lean_boxes};
use crate::reyes::raster_rect::RasterRect;

/// The time strata a key segment's samples lie in, and which sample times it owns.
#[derive(Debug, Default)]
pub(super) struct SegmentStrata {
    /// The strata's bounds as parameters of the segment, held to [0, 1]: `nstrata + 1` of
    /// them, or none for a grid that has no segment the lean path can take.
    pub(super) bounds_u: Vec<f32>,
    /// The strata `[first, end)` that can hold a sample the segment owns.
    pub(super) strata: (usize, usize),
    /// The sample times `[lo, hi)` the segment owns: its keys' times, except that the
    /// first segment also owns every earlier time and the last every later one (where the
    /// grid holds its end keys' positions).
    pub(super) window: (f32, f32),
}

impl SegmentStrata {
    /// Key segment `s` of the grid whose bucket visit is `fr`; its length must be more
    /// than zero.
    pub(super) fn new(fr: &MovingFrame, s: usize) -> SegmentStrata {
        let (t0, inv) = (fr.times32[s], fr.inv_span[s]);
        let bounds_u: Vec<f32> = fr
            .bounds
            .iter()
            .map(|&b| ((b as f32 - t0) * inv).clamp(0.0, 1.0))
            .collect();
        let (lo, hi) = owned_times(&fr.times32, s);
        // A sample's time may sit a hair (`pad`) outside its stratum.
        let nstrata = fr.bounds.len() - 1;
        let pad = fr.pad;
        let first = (0..nstrata)
            .find(|&st| fr.bounds[st + 1] as f32 + pad >= lo)
            .unwrap_or(nstrata);
        let end = (first..nstrata)
            .rev()
            .find(|&st| (fr.bounds[st] as f32 - pad) < hi)
            .map_or(first, |st| st + 1);
        SegmentStrata {
            bounds_u,
            strata: (first, end),
            window: (lo, hi),
        }
    }
}

impl SegmentStrata {
    /// Whether the segment owns every sample time: a two-key grid's only segment.
    #[inline]
    pub(super) fn is_whole(&self) -> bool {
        self.window == (f32::NEG_INFINITY, f32::INFINITY)
    }
}

/// The sample times `[lo, hi)` that key segment `s` of keys at `times` owns
/// (`SegmentStrata::window`).
fn owned_times(times: &[f32], s: usize) -> (f32, f32) {
    let lo = if s == 0 { f32::NEG_INFINITY } else { times[s] };
    let hi = if s + 2 >= times.len() {
        f32::INFINITY
    } else {
        times[s + 1]
    };
    (lo, hi)
}

/// One live key segment of a multi-key grid's bucket visit: its strata, and the lean
/// boxes of the visit's rows of micropolygons over it.
#[derive(Default)]
struct LiveSegment {
    s: usize,
    strata: SegmentStrata,
    /// Entry `m - first` is micropolygon `m`'s.
    boxes: LeanBoxes,
    first: usize,
}

/// The multi-key lean path's working space, reused from one grid to the next.
#[derive(Default)]
pub(super) struct SegmentScratch {
    segments: Vec<LiveSegment>,
    /// Per micropolygon of the visit's rows: whether the lean path takes it in every live
    /// segment.
    lean: Vec<bool>,
    verts: TwoKeyVertices,
}

impl Samples {
    /// Samples the micropolygons of moving grid `g` in rows `[j0, j1)` (`rows_meeting`),
    /// a grid with more than two keys, on the lean path segment by segment where it can
    /// take one in all of its live segments (through an index of `shear` in the segments
    /// where the grid follows a moving frame) and otherwise on the general path; returns
    /// the tests and the hits.
    pub(super) fn sample_segments(
        &mut self,
        g: &Grid,
        cam: &Camera,
        (fr, (j0, j1)): (&MovingFrame, (usize, usize)),
        scratch: &mut Option<GeneralScratch>,
        shear: &mut ShearCache,
    ) -> (u64, u64) {
        let mut work = std::mem::take(&mut self.scratch.segments);
        let w = g.nu + 1;
        let first = j0 * g.nu;
        let count = (j1 - j0) * g.nu;
        let rows = (j0 * w)..((j1 + 1) * w);
        // Segments of no length own no samples.
        let live = fr.live_segs.iter().filter(|&&s| fr.inv_span[s] > 0.0);
        work.segments.clear();
        for &s in live {
            let boxes = segment_lean_boxes(
                cam,
                (
                    [&g.pos[s][rows.clone()], &g.pos[s + 1][rows.clone()]],
                    (g.times[s], g.times[s + 1]),
                ),
                (g.nu, j1 - j0),
                |_| RasterRect::EVERYWHERE,
                g.away_sign,
            );
            work.segments.push(LiveSegment {
                s,
                strata: SegmentStrata::new(fr, s),
                boxes,
                first,
            });
        }
        work.lean.clear();
        work.lean.resize(count, true);
        for seg in &work.segments {
            for (k, lean) in work.lean.iter_mut().enumerate() {
                let flags = seg.boxes.flags.get(k).copied().unwrap_or(0);
                *lean &= flags & LeanBoxes::LEAN != 0;
            }
        }
        let region = fr.region;
        // As `sample_mps` passes them over: invisible, or out of the region all shutter.
        let wanted = |m: usize| (g.visible.is_empty() || g.visible[m]) && g.may_meet(m, &region);
        let (mut tests, mut hits) = (0u64, 0u64);
        let shutter = (self.strata.shutter.0 as f32, self.strata.shutter.1 as f32);
        for seg in &work.segments {
            work.verts.fill_segment(g, cam, (j0, j1), seg.s);
            // The segment's part of the shutter, over which its vertices should keep up
            // with a moving frame for the index to pay.
            // A segment wholly outside the shutter owns no sample and follows no frame.
            let (lo, hi) = seg.strata.window;
            let span = hi.min(shutter.1) - lo.max(shutter.0);
            let frame = (span > 0.0)
                .then(|| {
                    let verts = &work.verts;
                    self.frame_for(shear, verts, (g.nu, (j0, j1)), span, seg.strata.strata)
                })
                .flatten();
            let (slot, indexed) = match frame {
                Some(f) => (Some(f.slot), f.index),
                None => (None, None),
            };
            let sweep_frame =
                indexed.and_then(|ix| ix.sweep_frame(work.verts.segment(), seg.strata.window));
            let mut lean = 0;
            for j in j0..j1 {
                for i in 0..g.nu {
                    let m = j * g.nu + i;
                    if !work.lean[m - first] || !wanted(m) {
                        continue;
                    }
                    let idx = crate::reyes::grid::corners(w, i, j);
                    let Some(mp) =
                        work.verts
                            .linear_mp((&seg.boxes, &seg.strata), idx, (m, m - seg.first))
                    else {
                        continue;
                    };
                    lean += 1;
                    let (t, h) = match &sweep_frame {
                        Some(sf) => self.sample_linear_sheared(g, cam, &mp, &work.verts, fr, sf),
                        None => self.sample_linear(g, cam, &mp, &work.verts, fr),
                    };
                    tests += t;
                    hits += h;
                }
            }
            if sweep_frame.is_some() {
                self.frame_micropolygons += lean as u64;
            }
            if let Some(slot) = slot {
                shear.count(slot, lean);
            }
        }
        for j in j0..j1 {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                if !wanted(m) {
                    continue;
                }
                if work.lean[m - first] {
                    continue;
                }
                let idx = crate::reyes::grid::corners(w, i, j);
                let nstrata = fr.bounds.len() - 1;
                let scratch = scratch.get_or_insert_with(|| GeneralScratch::new(fr.keys, nstrata));
                let (t, h) = self.sample_general::<false>(g, cam, fr, scratch, m, idx);
                tests += t;
                hits += h;
            }
        }
        self.scratch.segments = work;
        (tests, hits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Times on both sides of every key, and at the keys, are owned by exactly one
    /// segment: the one `motion::segment` gives them. A segment of no length owns none.
    #[test]
    fn each_time_is_owned_by_the_segment_motion_places_it_in() {
        let times = [0.0f32, 0.25, 0.25, 0.5, 1.0];
        let keys: Vec<f64> = times.iter().map(|&t| t as f64).collect();
        for k in -20..=120 {
            let t = k as f32 / 100.0;
            let owners: Vec<usize> = (0..times.len() - 1)
                .filter(|&s| {
                    let (lo, hi) = owned_times(&times, s);
                    t >= lo && t < hi
                })
                .collect();
            let (s, _) = crate::motion::segment(&keys, t as f64);
            assert_eq!(owners, vec![s], "t {t}");
        }
    }
}
