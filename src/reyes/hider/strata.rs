//! The time-stratum layout of a bucket's samples: the shutter is cut into as many time
//! strata as a pixel has samples, every pixel has exactly one sample in each, and the
//! moving hiders read a stratum's samples in arrays laid out stratum by stratum, four at a
//! time. Made the first time a moving grid is sampled in a bucket: a bucket that sees no
//! motion pays nothing for time sampling.

use crate::sample::PixelTimes;

use super::buffer::{NO_DEPTH, SampleBuffer};
use super::time_sorted::TimeSorted;

/// A bucket's samples by time stratum.
pub(super) struct TimeStrata {
    /// The shutter interval sample times are drawn in.
    pub(super) shutter: (f64, f64),
    /// Laid out for the bucket's current samples.
    pub(super) ready: bool,
    /// For each time stratum and region pixel (stratum-major, then rows): that pixel's
    /// sample in the stratum, as its cell and its x, y and t, laid out so a moving
    /// micropolygon's tests read memory in order, four at a time.
    pub(super) cell: Vec<u32>,
    /// And its pixel in the region, row-major: a hit marks the pixel's farthest depth
    /// stale, and finding it from the cell would take two integer divisions.
    pub(super) pix: Vec<u32>,
    pub(super) x: Vec<f32>,
    pub(super) y: Vec<f32>,
    pub(super) t: Vec<f32>,
    /// The earliest and latest of `t`.
    pub(super) times: (f32, f32),
    /// The depth of each stratum sample's opaque point (as `SampleBuffer::depth`, in
    /// stratum order), and each cell's place in the stratum arrays: a moving micropolygon
    /// that faces away passes over a stratum whose samples in its box all hold something
    /// nearer.
    pub(super) z: Vec<f32>,
    of_cell: Vec<u32>,
    /// The samples of each time stratum sorted by time, made when the general path first
    /// wants them in a bucket.
    pub(super) by_time: TimeSorted,
}

impl TimeStrata {
    pub(super) fn new() -> Self {
        TimeStrata {
            shutter: (0.0, 0.0),
            ready: false,
            cell: Vec::new(),
            pix: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            t: Vec::new(),
            times: (0.0, 0.0),
            z: Vec::new(),
            of_cell: Vec::new(),
            by_time: Default::default(),
        }
    }

    /// Forgets the layout: the next bucket's samples are laid out when it first needs them.
    pub(super) fn reset(&mut self, shutter: (f64, f64)) {
        self.shutter = shutter;
        self.ready = false;
        self.by_time.ready = false;
    }

    /// Keeps the stratum copy of cell `cell`'s opaque depth, now `z`, once laid out.
    #[inline(always)]
    pub(super) fn note_depth(&mut self, cell: usize, z: f32) {
        if self.ready {
            self.z[self.of_cell[cell] as usize] = z;
        }
    }

    /// Lays out the stratum arrays (`x` and the rest) from the positions of `buf`, the
    /// depths so far and each pixel's time pattern.
    pub(super) fn fill(&mut self, buf: &SampleBuffer) {
        let (sxu, syu) = (buf.sx as usize, buf.sy as usize);
        let npix = buf.npix();
        let n = sxu * syu * npix;
        // Every entry below n is written below; the padding (four lanes can be read from
        // any sample on) only feeds lanes that are masked off, so nothing is cleared.
        self.cell.resize(n, 0);
        self.pix.resize(n, 0);
        self.of_cell.resize(n, 0);
        for v in [&mut self.x, &mut self.y, &mut self.t] {
            v.resize(n + 3, 0.0);
        }
        self.z.resize(n + 3, NO_DEPTH);
        let span = (self.shutter.1 - self.shutter.0) as f32;
        let open = self.shutter.0 as f32;
        // Slices rather than the fields: a store through one field's buffer could
        // otherwise, as far as the compiler knows, move another's, and each store would
        // reload them all.
        let (strat_cell, cell_strat) = (&mut self.cell[..n], &mut self.of_cell[..n]);
        let strat_pix = &mut self.pix[..n];
        let (strat_x, strat_y) = (&mut self.x[..n], &mut self.y[..n]);
        let (strat_t, strat_z) = (&mut self.t[..n], &mut self.z[..n]);
        let (pos, depth) = (&buf.pos[..n], &buf.depth[..n]);
        let mut times = (f32::INFINITY, f32::NEG_INFINITY);
        // Each sample's cell relative to its pixel's first.
        let offsets: Vec<usize> = (0..sxu * syu)
            .map(|k| (k / sxu) * buf.cw + k % sxu)
            .collect();
        // Each pixel's time pattern and first cell, in pixel order.
        let pixels: Vec<(PixelTimes, usize)> = (0..buf.ph)
            .flat_map(|py| (0..buf.pw).map(move |px| (px, py)))
            .map(|(px, py)| {
                let (x, y) = (buf.px0 + px, buf.py0 + py);
                let base = py as usize * syu * buf.cw + px as usize * sxu;
                (buf.patterns.times(x as i64, y as i64), base)
            })
            .collect();
        // Stratum by stratum, so that the stratum arrays are written in order: written a
        // pixel at a time, their writes went to as many places as a pixel has samples.
        let m = pixels.len();
        for stratum in 0..sxu * syu {
            // This stratum's rows of the arrays, sliced to the pixels' count so that the
            // writes below need no bounds checks.
            let row = stratum * npix;
            let (s_cell, s_pix) = (&mut strat_cell[row..][..m], &mut strat_pix[row..][..m]);
            let (s_x, s_y) = (&mut strat_x[row..][..m], &mut strat_y[row..][..m]);
            let (s_t, s_z) = (&mut strat_t[row..][..m], &mut strat_z[row..][..m]);
            for (pix, (t, base)) in pixels.iter().enumerate() {
                let k = t.in_stratum[stratum] as usize;
                let c = base + offsets[k];
                s_cell[pix] = c as u32;
                s_pix[pix] = pix as u32;
                cell_strat[c] = (row + pix) as u32;
                // Still grids sampled before the bucket's first moving one have already
                // left depths.
                s_z[pix] = depth[c];
                (s_x[pix], s_y[pix]) = (pos[c][0], pos[c][1]);
                let t = open + span * t.times[k];
                s_t[pix] = t;
                // Plain comparisons, single instructions where `f32::min` is several (the
                // times are finite).
                times.0 = if t < times.0 { t } else { times.0 };
                times.1 = if t > times.1 { t } else { times.1 };
            }
        }
        self.times = times;
        self.ready = true;
    }
}
