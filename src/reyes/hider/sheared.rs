//! A bucket's moving samples indexed in a frame that moves with a grid.
//!
//! A sample at raster `(x, y)` and time `t`, seen from a frame moving at raster velocity
//! `v`, sits at `(x, y) - v (t - t_ref)`. A micropolygon moving at about `v` barely moves
//! in that frame, so its box there over the whole shutter is little larger than its box at
//! one time, and the samples inside that box are the only ones it can hit. The index sorts
//! the bucket's samples by cell of the moving frame (a counting sort, rows of cells in
//! order), so a box's samples in one row of cells are one run of the arrays.
//!
//! Per-stratum boxes (`hider::lean`) look at a whole pixel's sample in each stratum that a
//! box touches; this looks at the samples within a cell (a quarter pixel wide, half a
//! pixel tall) of the box, at every time at once. It pays for the sort once per bucket and
//! velocity, which the grids that share the velocity share.

use glam::Vec4;

use crate::reyes::raster_rect::RasterRect;

/// The finest cell width, in pixels.
const CELL: f32 = 0.25;

/// Cells are this many times as tall as they are wide. A box's samples in one row of cells
/// are one run of the arrays, so a box costs by the rows it spans more than by the columns:
/// on spheres400-moving, cells of 0.25 by 0.5 pixels against square ones look at 21% more
/// samples (16.3% of them hit, against 19.8%) and take 5% less time.
const CELL_ASPECT: f32 = 2.0;

/// At most this many cells a sample: where a fast frame spreads the samples thin over a
/// long box, cells grow rather than the table.
const MAX_CELLS_PER_SAMPLE: f32 = 8.0;

/// How far (pixels, over the shutter, per axis) a grid's velocity may differ from an
/// index's for the grid to use it.
pub(super) const SHARE_TOLERANCE: f32 = 0.5;

/// How far (pixels, over the shutter) a grid's vertices may stray from the frame that
/// follows the grid for it to be sampled through an index: beyond that, its boxes in the
/// frame grow past what per-stratum boxes look at.
pub(super) const MAX_STRAY: f32 = 1.0;

/// How many of a frame's micropolygons a bucket samples by strata before it sorts its
/// samples for the frame, so that a frame that few follow never pays for the sort. Sorting
/// is cheap against the strata path's per-micropolygon cost: against 1024, 64 takes
/// crowd-dra's instructions from 10.46 to 8.30 G (4801 indices then serve 1.50 M
/// micropolygons, against 1041 serving 0.28 M) and spheres400-moving's from 4.86 to
/// 4.81 G; 256 and 128 lie between.
const BUILD_AFTER: usize = 64;

/// How many buckets on a frame stays followed without enough followers in one.
const FOLLOWED_FOR: u64 = 4;

/// At most this many frames a bucket: the least recently used makes room.
const MAX_FRAMES: usize = 8;

/// A bucket's stratum samples sorted by cell of a frame moving at `vel`.
#[derive(Default)]
pub(super) struct ShearedIndex {
    /// Raster velocity of the frame, pixels per unit time, and the earliest and latest
    /// sample times (the frame is at rest at the earliest).
    vel: [f32; 2],
    times: (f32, f32),
    /// The run `[lo, hi)` of the stratum arrays whose samples it holds (`Samples::frame_for`).
    range: (usize, usize),
    /// The lowest moving-frame coordinates of any sample: cell (0, 0) starts there.
    origin: [f32; 2],
    /// One over the cells' width and height.
    inv_cell: [f32; 2],
    ncx: usize,
    ncy: usize,
    /// The last cell's column and row, as floats: cell coordinates are clamped to them.
    last: [f32; 2],
    /// Row-major cells: cell c's samples are `start[c]..start[c + 1]`.
    start: Vec<u32>,
    /// The samples in cell order: raster position, time, and place in the stratum arrays.
    /// Three more of each, so that four lanes can be read from any sample on.
    pub(super) x: Vec<f32>,
    pub(super) y: Vec<f32>,
    pub(super) t: Vec<f32>,
    pub(super) k: Vec<u32>,
    last_used: u64,
    /// Whether the samples have been sorted for this frame, and how many micropolygons
    /// were sampled by strata while they were not.
    built: bool,
    seen: usize,
    /// Storage for the sort: the samples' moving-frame coordinates and cells.
    scratch: (Vec<f32>, Vec<f32>, Vec<u32>),
}

/// Rows `ry0..ry1` of cells `cx0..cx1` each: where a box's samples lie.
pub(super) struct CellRect {
    cx0: usize,
    cx1: usize,
    ry0: usize,
    ry1: usize,
}

impl ShearedIndex {
    /// Sorts the `n` samples at `x`, `y`, `t` (each with at least `n` entries), whose times
    /// lie in `times`, by cell of the frame moving at `vel`, reusing this index's storage.
    /// Sample `i` is entry `base + i` of the stratum arrays.
    // Inlined, with `ShearCache::frame_for`, into `Samples::frame_for`: built out of line
    // the index took 1.7% more of grid100's instructions, zeroing and copying its tables.
    #[inline(always)]
    fn build(
        &mut self,
        (x, y, t): (&[f32], &[f32], &[f32]),
        (n, base): (usize, usize),
        vel: [f32; 2],
        times: (f32, f32),
    ) {
        self.vel = vel;
        self.times = times;
        let t_ref = times.0;
        let (x, y, t) = (&x[..n], &y[..n], &t[..n]);
        let (mut fx, mut fy, mut cell_of) = std::mem::take(&mut self.scratch);
        // The samples' moving-frame coordinates, each axis in one pass the compiler can
        // vectorise, and their extent.
        let shift = |v: f32| move |(&p, &t): (&f32, &f32)| p - v * (t - t_ref);
        fx.clear();
        fx.extend(x.iter().zip(t).map(shift(vel[0])));
        fy.clear();
        fy.extend(y.iter().zip(t).map(shift(vel[1])));
        // Four lanes at a time, so that the running minimum is not one chain of
        // dependent comparisons. A lane's `min` and `max` give their second operand where
        // the first is NaN, so a NaN coordinate is passed over (its sample lands in cell 0).
        let extent = |v: &[f32]| {
            let mut chunks = v.chunks_exact(4);
            let (mut lo, mut hi) = (Vec4::INFINITY, Vec4::NEG_INFINITY);
            for c in &mut chunks {
                let p = Vec4::from_slice(c);
                (lo, hi) = (p.min(lo), p.max(hi));
            }
            chunks
                .remainder()
                .iter()
                .fold((lo.min_element(), hi.max_element()), |(lo, hi), &p| {
                    (if p < lo { p } else { lo }, if p > hi { p } else { hi })
                })
        };
        let ((mut x0, mut x1), (mut y0, mut y1)) = (extent(&fx), extent(&fy));
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            // Nothing to index (or a velocity no frame can follow): one cell holds all.
            (x0, x1, y0, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let (w, h) = (x1 - x0, y1 - y0);
        // Cells grow until the table has at most MAX_CELLS_PER_SAMPLE a sample by area, and
        // no more than that many a sample along either side (a frame fast along one axis
        // spreads the samples over a long thin strip).
        let most = MAX_CELLS_PER_SAMPLE * n.max(1) as f32;
        let cell = CELL
            .max(((w + CELL) * (h + CELL) / most).sqrt())
            .max(w.max(h) / most);
        self.inv_cell = [1.0 / cell, 1.0 / (CELL_ASPECT * cell)];
        self.origin = [x0, y0];
        self.ncx = (w * self.inv_cell[0]) as usize + 1;
        self.ncy = (h * self.inv_cell[1]) as usize + 1;
        self.last = [(self.ncx - 1) as f32, (self.ncy - 1) as f32];
        let cells = self.ncx * self.ncy;
        cell_of.clear();
        cell_of.extend(
            fx.iter()
                .zip(&fy)
                .map(|(&px, &py)| self.cell(px, py) as u32),
        );
        // A counting sort. Each cell's count goes two places on, so that after the running
        // sum the entry one on is where the cell's samples begin, and moving it on as they
        // are placed leaves it where the next cell's begin: `start` then needs no copy.
        // Slices rather than the fields, so that a store through one buffer does not, as
        // far as the compiler knows, move another.
        self.start.clear();
        self.start.resize(cells + 2, 0);
        let start = &mut self.start[..];
        for &c in &cell_of {
            start[c as usize + 2] += 1;
        }
        let mut sum = 0;
        for s in start.iter_mut() {
            sum += *s;
            *s = sum;
        }
        // Every place below n is written, and the padding is never read as a sample.
        for v in [&mut self.x, &mut self.y, &mut self.t] {
            v.resize(n + 3, 0.0);
        }
        self.k.resize(n, 0);
        let (xs, ys, ts, ks) = (
            &mut self.x[..n],
            &mut self.y[..n],
            &mut self.t[..n],
            &mut self.k[..n],
        );
        for (i, &c) in cell_of.iter().enumerate() {
            let at = start[c as usize + 1] as usize;
            start[c as usize + 1] += 1;
            xs[at] = x[i];
            ys[at] = y[i];
            ts[at] = t[i];
            ks[at] = (base + i) as u32;
        }
        self.start.truncate(cells + 1);
        self.scratch = (fx, fy, cell_of);
    }

    /// The cell of moving-frame point `(px, py)`, clamped into the table. The floor of a
    /// rounded difference and product is monotonic in the point, so a box's corner cells
    /// found the same way hold every point inside it.
    #[inline]
    fn cell(&self, px: f32, py: f32) -> usize {
        let (cx, cy) = self.cell_xy(px, py);
        cy * self.ncx + cx
    }

    #[inline]
    fn cell_xy(&self, px: f32, py: f32) -> (usize, usize) {
        // Plain comparisons, which turn NaN into 0 as they are written, so both lie in
        // [0, last], finite.
        let clamp = |f: f32, last: f32| {
            let f = if f > 0.0 { f } else { 0.0 };
            if f < last { f } else { last }
        };
        let fx = clamp((px - self.origin[0]) * self.inv_cell[0], self.last[0]);
        let fy = clamp((py - self.origin[1]) * self.inv_cell[1], self.last[1]);
        // SAFETY: fx and fy are finite and within [0, ncx - 1] and [0, ncy - 1], cell
        // counts far below i32::MAX, so the conversions are in range. (The checked `as`
        // costs several instructions more here, where every sample passes twice.)
        let (cx, cy) = unsafe { (fx.to_int_unchecked::<i32>(), fy.to_int_unchecked::<i32>()) };
        (cx as usize, cy as usize)
    }

    /// The cells that can hold a sample inside a box that moves linearly from `a` at
    /// segment parameter 0 to `b` at 1, over a segment from `t0` with one over its length
    /// `inv` (see `SweepFrame::cells`).
    #[cfg(test)]
    fn cells_of_sweep(
        &self,
        a: &RasterRect,
        b: &RasterRect,
        segment: (f32, f32),
        window: (f32, f32),
    ) -> Option<CellRect> {
        self.sweep_frame(segment, window)?.cells(a, b)
    }

    /// What the boxes of the micropolygons on a segment from `t0` with one over its length
    /// `inv` share when their cells are found (`SweepFrame::cells`), for the samples whose
    /// times lie in `[lo, hi]`: the times their corners in the moving frame are taken at,
    /// and the shift of the frame then. None when no sample time is in that window.
    pub(super) fn sweep_frame(
        &self,
        (t0, inv): (f32, f32),
        (lo, hi): (f32, f32),
    ) -> Option<SweepFrame<'_>> {
        let t_ref = self.times.0;
        // The sample times the window keeps (all of them for a grid's only segment).
        let times = (self.times.0.max(lo), self.times.1.min(hi));
        // NaN times fail this and give no frame.
        if times.0.partial_cmp(&times.1).is_none_or(|o| o.is_gt()) {
            return None;
        }
        let vel = Vec4::new(self.vel[0], self.vel[1], self.vel[0], self.vel[1]);
        let point = |t: f32| {
            let u = ((t - t0) * inv).clamp(0.0, 1.0);
            (Vec4::splat(u), vel * (t - t_ref))
        };
        let mut points = [
            point(times.0),
            point(times.1),
            point(times.1),
            point(times.1),
        ];
        let mut n = 2;
        let t1 = t0 + 1.0 / inv;
        // A segment that starts or ends among the sample times bends the box's path there.
        for t in [t0, t1] {
            if t > times.0 && t < times.1 {
                points[n] = point(t);
                n += 1;
            }
        }
        Some(SweepFrame {
            ix: self,
            points,
            n,
            shift_reach: vel.abs().max_element()
                * (times.0 - t_ref).abs().max((times.1 - t_ref).abs()),
        })
    }

    /// Calls `f` with each run of the arrays that the cells of `r` hold, one a row.
    #[inline(always)]
    pub(super) fn for_each_run(&self, r: &CellRect, mut f: impl FnMut(usize, usize)) {
        for ry in r.ry0..r.ry1 {
            let row = ry * self.ncx;
            let (lo, hi) = (self.start[row + r.cx0], self.start[row + r.cx1]);
            if hi > lo {
                f(lo as usize, hi as usize);
            }
        }
    }
}

/// An index's moving frame as the boxes of micropolygons on one key segment meet it
/// (`ShearedIndex::sweep_frame`).
pub(super) struct SweepFrame<'a> {
    pub(super) ix: &'a ShearedIndex,
    /// Segment parameter (all lanes) and the frame's shift (lanes x, y, x, y) at the
    /// earliest and latest sample times, then at the segment's ends that fall between
    /// them: `n` in all.
    points: [(Vec4, Vec4); 4],
    n: usize,
    /// The largest shift over the sample times, on either axis.
    shift_reach: f32,
}

impl SweepFrame<'_> {
    /// The cells that can hold a sample inside a box that moves linearly from `a` at
    /// segment parameter 0 to `b` at 1, the parameter held at 0 and 1 outside the segment:
    /// the box in the moving frame is linear in time between the segment's ends and the
    /// first and last sample times, so its corners there bound it.
    #[inline]
    pub(super) fn cells(&self, a: &RasterRect, b: &RasterRect) -> Option<CellRect> {
        let ix = self.ix;
        // Lanes x0, y0, x1, y1: the box's low corner, then its high one.
        let la = a.corner_lanes();
        let ld = b.corner_lanes() - la;
        let at = |(u, shift): (Vec4, Vec4)| (la + ld * u) - shift;
        let (p, q) = (at(self.points[0]), at(self.points[1]));
        let (mut lo, mut hi) = (p.min(q), p.max(q));
        for &point in &self.points[2..self.n] {
            let r = at(point);
            (lo, hi) = (lo.min(r), hi.max(r));
        }
        // A sample's shift and a box corner's round differently, by a few ulps of the
        // largest term in either: the coordinates, or the shift over the sample times.
        let reach = la.abs().max((la + ld).abs()).max_element() + self.shift_reach;
        let slack = (reach + 16.0) * (8.0 / (1u32 << 23) as f32);
        let (x0, y0, x1, y1) = (lo.x - slack, lo.y - slack, hi.z + slack, hi.w + slack);
        // NaN fails these and is rejected.
        if !(x1 >= ix.origin[0] && y1 >= ix.origin[1] && x0 <= x1 && y0 <= y1) {
            return None;
        }
        let (cx0, ry0) = ix.cell_xy(x0, y0);
        let (cx1, ry1) = ix.cell_xy(x1, y1);
        Some(CellRect {
            cx0,
            cx1: cx1 + 1,
            ry0,
            ry1: ry1 + 1,
        })
    }
}

/// The moving frames a bucket has met so far, with the indices made for those that enough
/// micropolygons follow, reused by the grids whose velocities they match.
#[derive(Default)]
pub(super) struct ShearCache {
    frames: Vec<ShearedIndex>,
    /// How many of `frames` belong to this bucket; the rest are storage kept for reuse.
    live: usize,
    clock: u64,
    /// Velocities of frames that enough micropolygons followed in one of the worker's
    /// recent buckets, with the bucket count when they last did: the next buckets usually
    /// see the same movers, and make their indices at once.
    followed: Vec<([f32; 2], u64)>,
    buckets: u64,
    /// How many indices have been made, for the stats.
    pub(super) built: u64,
}

/// How a grid's micropolygons find their samples in this bucket. Either way they are
/// counted towards frame `slot` (`ShearCache::count`).
pub(super) struct FollowedFrame<'a> {
    pub(super) slot: usize,
    /// The index of a frame that follows the grid; None while the frame has too few
    /// followers to pay for one, and its micropolygons are sampled by time strata.
    pub(super) index: Option<&'a ShearedIndex>,
}

impl ShearCache {
    /// Forgets the frames, keeping their storage, for a new bucket.
    pub(super) fn clear(&mut self) {
        self.buckets += 1;
        let now = self.buckets;
        for f in &self.frames[..self.live] {
            if f.seen < BUILD_AFTER {
                continue;
            }
            match self.followed.iter_mut().find(|(v, _)| *v == f.vel) {
                Some(e) => e.1 = now,
                None => self.followed.push((f.vel, now)),
            }
        }
        self.followed
            .retain(|&(_, when)| now - when <= FOLLOWED_FOR);
        self.live = 0;
    }

    /// The frame following velocity `vel` to within `SHARE_TOLERANCE` over `span` (the
    /// shutter's length), for the run `range` of the bucket's stratum samples `samples`,
    /// whose times lie in `times`. Its index is made from those samples once `BUILD_AFTER`
    /// micropolygons have followed it, here or in one of the worker's last `FOLLOWED_FOR`
    /// buckets.
    #[inline(always)]
    pub(super) fn frame_for(
        &mut self,
        vel: [f32; 2],
        span: f32,
        samples: (&[f32], &[f32], &[f32]),
        range: (usize, usize),
        times: (f32, f32),
    ) -> FollowedFrame<'_> {
        self.clock += 1;
        let near = |v: [f32; 2]| {
            (v[0] - vel[0]).abs() * span <= SHARE_TOLERANCE
                && (v[1] - vel[1]).abs() * span <= SHARE_TOLERANCE
        };
        let at = match self.frames[..self.live]
            .iter()
            .position(|f| f.range == range && near(f.vel))
        {
            Some(at) => at,
            None => {
                let at = if self.live < MAX_FRAMES {
                    if self.live == self.frames.len() {
                        self.frames.push(ShearedIndex::default());
                    }
                    self.live += 1;
                    self.live - 1
                } else {
                    (0..self.live)
                        .min_by_key(|&i| self.frames[i].last_used)
                        .unwrap_or(0)
                };
                let followed_before = self.followed.iter().any(|&(v, _)| near(v));
                let f = &mut self.frames[at];
                (f.vel, f.range, f.built, f.seen) = (vel, range, false, 0);
                if followed_before {
                    f.seen = BUILD_AFTER;
                }
                at
            }
        };
        let f = &mut self.frames[at];
        f.last_used = self.clock;
        if !f.built && f.seen >= BUILD_AFTER {
            let (lo, hi) = range;
            let (x, y, t) = samples;
            let run = (&x[lo..hi], &y[lo..hi], &t[lo..hi]);
            f.build(run, (hi - lo, lo), f.vel, times);
            f.built = true;
            self.built += 1;
        }
        FollowedFrame {
            slot: at,
            index: f.built.then_some(&*f),
        }
    }

    /// Counts `mps` micropolygons that followed frame `slot`.
    pub(super) fn count(&mut self, slot: usize, mps: usize) {
        if let Some(f) = self.frames[..self.live].get_mut(slot) {
            f.seen += mps;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// `n` random samples (with the three entries of padding) over the square of side
    /// `side` from `origin`, at random times in [0, 1).
    fn random_samples(n: usize, origin: [f32; 2], side: f32, rng: &mut Rng) -> [Vec<f32>; 3] {
        let mut along = |o: f32, s: f32| (0..n + 3).map(|_| o + s * rng.next_f32()).collect();
        [
            along(origin[0], side),
            along(origin[1], side),
            along(0.0, 1.0),
        ]
    }

    /// Checks, over `cases` random boxes about a pixel across moving near random frame
    /// velocities up to `speed` (pixels per unit time), some on segments that start or end
    /// inside the shutter, that every sample inside a box at its own time lies in the cells
    /// the index gives for it; returns how many boxes looked at under an eighth of the
    /// samples.
    fn sweeps_keep_their_samples(origin: [f32; 2], speed: f32, cases: usize, seed: u64) -> usize {
        let mut rng = Rng::new(seed);
        let n = 4096;
        let [xs, ys, ts] = random_samples(n, origin, 16.0, &mut rng);
        let mut narrow = 0;
        for case in 0..cases {
            let vel = [
                speed * (2.0 * rng.next_f32() - 1.0),
                0.5 * speed * (2.0 * rng.next_f32() - 1.0),
            ];
            let mut ix = ShearedIndex::default();
            ix.build((&xs, &ys, &ts), (n, 0), vel, (0.0, 1.0));
            let (t0, t1) = if case % 3 == 0 {
                (0.2 + 0.3 * rng.next_f32(), 0.6 + 0.4 * rng.next_f32())
            } else {
                (0.0, 1.0)
            };
            let inv = 1.0 / (t1 - t0);
            // Where the box is at time 0.5, somewhere over the samples' pixels.
            let c = [
                origin[0] - 4.0 + 24.0 * rng.next_f32(),
                origin[1] - 4.0 + 24.0 * rng.next_f32(),
            ];
            let size = 0.2 + 1.5 * rng.next_f32();
            let drift = [rng.next_f32() - 0.5, rng.next_f32() - 0.5];
            // Mostly at the frame's speed, sometimes at twice it: in the frame such a box
            // then turns back where its segment starts and ends, and is farthest out there.
            let with = if case % 5 == 3 { 2.0 } else { 1.0 };
            let d = [
                with * vel[0] * (t1 - t0) + drift[0],
                with * vel[1] * (t1 - t0) + drift[1],
            ];
            let u_half = (0.5 - t0) * inv;
            let mut s0 = [c[0] - u_half * d[0], c[1] - u_half * d[1]];
            if case % 2 == 1 {
                // The box's low edges through a sample at its time, where rounding decides
                // whether it is inside.
                let j = (rng.next_f32() * n as f32) as usize % n;
                let u = ((ts[j] - t0) * inv).clamp(0.0, 1.0);
                s0 = [xs[j] - u * d[0], ys[j] - u * d[1]];
            }
            let a = RasterRect::new(s0[0], s0[0] + size, s0[1], s0[1] + size);
            let b = RasterRect::new(a.x0 + d[0], a.x1 + d[0], a.y0 + d[1], a.y1 + d[1]);
            // Some boxes are for a middle segment of a grid with more keys, which owns
            // only the samples in its own times.
            let window = if case % 7 == 6 {
                (t0, t1)
            } else {
                (f32::NEG_INFINITY, f32::INFINITY)
            };
            let Some(r) = ix.cells_of_sweep(&a, &b, (t0, inv), window) else {
                continue;
            };
            let mut seen = vec![false; n];
            let mut looked = 0;
            ix.for_each_run(&r, |lo, hi| {
                for p in lo..hi {
                    seen[ix.k[p] as usize] = true;
                }
                looked += hi - lo;
            });
            for i in (0..n).filter(|&i| ts[i] >= window.0 && ts[i] < window.1) {
                let u = ((ts[i] - t0) * inv).clamp(0.0, 1.0);
                let inside = a.lerp(b, u).holds_point(xs[i], ys[i]);
                assert!(!inside || seen[i], "case {case}: sample {i} missed");
            }
            if looked < n / 8 {
                narrow += 1;
            }
        }
        narrow
    }

    /// Every sample inside a moving box at its own time lies in the cells the index gives
    /// for the box, whatever the frame's velocity; and those cells are not the whole table.
    #[test]
    fn a_sweeps_cells_hold_every_sample_inside_it() {
        let narrow = sweeps_keep_their_samples([320.0, 160.0], 30.0, 200, 11);
        assert!(narrow > 100, "{narrow}");
    }

    /// The same far from the origin and fast, where the frame's shift nearly cancels large
    /// coordinates and rounds at their scale.
    #[test]
    fn far_and_fast_sweeps_keep_their_samples() {
        let narrow = sweeps_keep_their_samples([9000.0, -7000.0], 20000.0, 200, 5);
        assert!(narrow > 100, "{narrow}");
    }

    /// However fast the frame, along one axis or both, the table stays within a few cells
    /// a sample, and the sweeps keep their samples.
    #[test]
    fn a_fast_frame_keeps_a_small_table() {
        let n = 4096;
        let [xs, ys, ts] = random_samples(n, [0.0, 0.0], 16.0, &mut Rng::new(9));
        for vel in [[1e9, 0.0], [0.0, -3e7], [2e6, 2e6], [1e30, 1e30]] {
            let mut ix = ShearedIndex::default();
            ix.build((&xs, &ys, &ts), (n, 0), vel, (0.0, 1.0));
            assert!(
                ix.ncx * ix.ncy <= 3 * 8 * n + 1,
                "{vel:?}: {} x {}",
                ix.ncx,
                ix.ncy
            );
        }
        sweeps_keep_their_samples([0.0, 0.0], 1e6, 60, 13);
    }

    /// The table starts at the lowest sample in the frame and reaches the highest, also
    /// when those are among the last one to three samples, past the four-lane passes, and
    /// a NaN sample is kept without moving the extent.
    #[test]
    fn the_table_spans_every_sample_past_the_last_four() {
        for n in [1001, 1002, 1003] {
            let [mut xs, mut ys, ts] = random_samples(n, [0.0, 0.0], 8.0, &mut Rng::new(5));
            (xs[n - 1], ys[n - 1]) = (-50.0, 70.0);
            xs[n - 2] = f32::NAN;
            let vel = [5.0, -3.0];
            let mut ix = ShearedIndex::default();
            ix.build((&xs, &ys, &ts), (n, 0), vel, (0.0, 1.0));
            let frame = |i: usize| [xs[i] - vel[0] * ts[i], ys[i] - vel[1] * ts[i]];
            let finite: Vec<[f32; 2]> = (0..n).map(frame).filter(|p| p[0].is_finite()).collect();
            let lowest = |a: usize| finite.iter().map(|p| p[a]).fold(f32::INFINITY, f32::min);
            let highest = |a: usize| {
                finite
                    .iter()
                    .map(|p| p[a])
                    .fold(f32::NEG_INFINITY, f32::max)
            };
            assert_eq!(ix.origin, [lowest(0), lowest(1)], "n {n}");
            assert_eq!(
                frame(n - 1)[0],
                lowest(0),
                "n {n}: the last sample is the lowest"
            );
            // The far side lies in the last cells.
            let reach = |a: usize| (highest(a) - ix.origin[a]) * ix.inv_cell[a];
            assert!(
                reach(0) < ix.ncx as f32 && reach(0) >= (ix.ncx - 1) as f32,
                "n {n}"
            );
            assert!(
                reach(1) < ix.ncy as f32 && reach(1) >= (ix.ncy - 1) as f32,
                "n {n}"
            );
            let mut k: Vec<u32> = ix.k.clone();
            k.sort_unstable();
            assert_eq!(k, (0..n as u32).collect::<Vec<_>>(), "n {n}");
        }
    }

    #[test]
    fn the_cells_keep_every_sample_once() {
        let n = 1000;
        let [xs, ys, ts] = random_samples(n, [0.0, 0.0], 8.0, &mut Rng::new(3));
        let mut ix = ShearedIndex::default();
        ix.build((&xs, &ys, &ts), (n, 0), [5.0, -3.0], (0.0, 1.0));
        let mut k: Vec<u32> = ix.k.clone();
        k.sort_unstable();
        assert_eq!(k, (0..n as u32).collect::<Vec<_>>());
        for (p, &i) in ix.k.iter().enumerate() {
            assert_eq!(
                (ix.x[p], ix.y[p], ix.t[p]),
                (xs[i as usize], ys[i as usize], ts[i as usize])
            );
        }
    }

    /// An index of a run of the stratum arrays (a key segment's strata) keeps each sample
    /// of the run once, under its place in the whole arrays, and none outside it.
    #[test]
    fn an_index_of_a_run_keeps_its_places_in_the_whole_arrays() {
        let n = 1000;
        let [xs, ys, ts] = random_samples(n, [0.0, 0.0], 8.0, &mut Rng::new(5));
        let (lo, hi) = (250, 750);
        let mut ix = ShearedIndex::default();
        let run = (&xs[lo..hi], &ys[lo..hi], &ts[lo..hi]);
        ix.build(run, (hi - lo, lo), [5.0, -3.0], (0.0, 1.0));
        let mut k: Vec<u32> = ix.k.clone();
        k.sort_unstable();
        assert_eq!(k, (lo as u32..hi as u32).collect::<Vec<_>>());
        for (p, &i) in ix.k.iter().enumerate() {
            assert_eq!(
                (ix.x[p], ix.y[p], ix.t[p]),
                (xs[i as usize], ys[i as usize], ts[i as usize])
            );
        }
    }
}
