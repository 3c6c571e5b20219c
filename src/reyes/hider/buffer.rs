//! A bucket's sample buffer: the region it covers, one sample per stratum cell with its
//! position, what it sees (the nearest opaque point and the layers in front of it), and per
//! pixel the farthest depth for occlusion culling and the pattern entry for filtering.
//!
//! Samples sit one per stratum cell, so a micropolygon's raster box selects exactly the
//! cells whose samples could fall inside it (`SampleBuffer::cell_range`).

use std::sync::Arc;

use glam::Vec4;

use crate::reyes::layers::Layers;
use crate::sample::Patterns;

use super::floor_i64;

/// The nearest opaque point a sample sees: colour and alpha (zero for a matte surface,
/// which hides what is behind it and shows nothing itself) and the tie-break key. Its
/// depth is kept apart, packed (`SampleBuffer::depth`): the depth test and the per-pixel
/// farthest depth read only that.
#[derive(Clone, Copy, Debug)]
pub(super) struct Visible {
    pub(super) rgba: [f32; 4],
    pub(super) key: u64,
}

const EMPTY: Visible = Visible {
    rgba: [0.0; 4],
    key: u64::MAX,
};

/// The depth of a cell with no opaque point.
pub(super) const NO_DEPTH: f32 = f32::INFINITY;

/// A hit to record on a sample: depth, tie-break key, colour, opacity, whether matte, and
/// the surface it belongs to.
pub(super) type Hit = (f32, u64, [f32; 3], [f32; 3], bool, u64);

/// One bucket's samples, reused across buckets by one worker.
pub(super) struct SampleBuffer {
    /// Region origin and size in pixels (the bucket).
    pub(super) px0: i32,
    pub(super) py0: i32,
    pub(super) pw: i32,
    pub(super) ph: i32,
    /// Samples a pixel across and down.
    pub(super) sx: u32,
    pub(super) sy: u32,
    /// Cells per row (pw * sx).
    pub(super) cw: usize,
    pub(super) pos: Vec<[f32; 2]>,
    pub(super) vis: Vec<Visible>,
    /// Each cell's opaque point's depth.
    pub(super) depth: Vec<f32>,
    /// Points of surfaces that are not opaque, in front of each cell's opaque point.
    pub(super) layers: Layers,
    /// Per region pixel: the farthest visible depth of its samples (infinite if any is
    /// empty), recomputed when dirty. This is what occlusion culling tests against.
    pix_maxz: Vec<f32>,
    pix_dirty: Vec<bool>,
    /// Per region pixel: its position pattern's table entry, which also gives its
    /// samples' offsets for filtering (see `filter::SpreadTable`).
    pub(super) entry: Vec<u32>,
    /// Region pixel column of each cell column, and row of each cell row.
    cell_px: Vec<u32>,
    cell_py: Vec<u32>,
    pub(super) patterns: Arc<Patterns>,
    /// The arbitrary output variables of the grids sampled here, found again from each
    /// sample's key when the bucket is done; empty in a frame without outputs.
    pub(super) aov: AovGrids,
}

/// The output variables of a bucket's grids, per micropolygon, found by the tie-break
/// key a sample keeps: a grid's micropolygon `m` is recorded with key `Grid::key + m`.
/// So the hider's record path (and the layers) need not carry them: they are looked up
/// once per sample when the bucket is done, in frames that have outputs.
#[derive(Default)]
pub(super) struct AovGrids {
    /// Each grid's first key, its micropolygon count and its values; sorted by first key
    /// once the bucket is sampled.
    grids: Vec<(u64, u64, Arc<[f32]>)>,
    /// Scalars a micropolygon carries (`AovSet::width`).
    pub(super) width: usize,
    /// Each variable's scalar count.
    pub(super) comps: Vec<u8>,
}

impl AovGrids {
    pub(super) fn clear(&mut self) {
        self.grids.clear();
    }

    /// Sets the frame's variables' scalar counts (`AovSet::comps`); none for a frame
    /// without outputs.
    pub(super) fn set_comps(&mut self, comps: &[u8]) {
        if self.comps != comps {
            self.comps = comps.to_vec();
            self.width = comps.iter().map(|&c| c as usize).sum();
        }
    }

    /// Adds a grid of first key `key` and `n` micropolygons, with its per-micropolygon
    /// `values`.
    pub(super) fn add(&mut self, key: u64, n: usize, values: &Arc<[f32]>) {
        let n = n as u64;
        // A range that wraps past the end of the keys is kept as its two halves.
        let room = u64::MAX - key;
        if n > 0 && room < n - 1 {
            self.grids.push((key, room + 1, values.clone()));
            let width = values.len() / n as usize;
            let rest: Arc<[f32]> = Arc::from(&values[(room as usize + 1) * width..]);
            self.grids.push((0, n - room - 1, rest));
        } else {
            self.grids.push((key, n, values.clone()));
        }
    }

    /// Sorts the grids for `at`. A grid sampled twice (its node diced again) is the same
    /// values under the same keys.
    pub(super) fn prepare(&mut self) {
        self.grids.sort_by_key(|g| g.0);
        self.grids.dedup_by_key(|g| g.0);
    }

    /// The values of the micropolygon recorded with `key`, if one of the grids has it.
    /// Two grids' keys are digests of their paths in the split tree, 64 bits apart at
    /// random; their ranges meet with a chance far below one in a million million.
    pub(super) fn at(&self, key: u64) -> Option<&[f32]> {
        let i = self.grids.partition_point(|g| g.0 <= key).checked_sub(1)?;
        let (first, n, v) = &self.grids[i];
        let m = key - first;
        (m < *n).then(|| &v[m as usize * self.width..(m as usize + 1) * self.width])
    }
}

impl SampleBuffer {
    pub(super) fn new() -> Self {
        SampleBuffer {
            px0: 0,
            py0: 0,
            pw: 0,
            ph: 0,
            sx: 1,
            sy: 1,
            cw: 0,
            pos: Vec::new(),
            vis: Vec::new(),
            depth: Vec::new(),
            layers: Layers::default(),
            pix_maxz: Vec::new(),
            pix_dirty: Vec::new(),
            entry: Vec::new(),
            cell_px: Vec::new(),
            cell_py: Vec::new(),
            patterns: Arc::new(Patterns::new(0, 1, 1, false)),
            aov: AovGrids::default(),
        }
    }

    /// Lays out empty samples over region `[px0, px0+pw) x [py0, py0+ph)`.
    pub(super) fn reset(&mut self, px0: i32, py0: i32, pw: i32, ph: i32, patterns: &Arc<Patterns>) {
        let (sx, sy) = (patterns.sx, patterns.sy);
        self.px0 = px0;
        self.py0 = py0;
        self.pw = pw;
        self.ph = ph;
        self.sx = sx;
        self.sy = sy;
        self.cw = pw as usize * sx as usize;
        let n = self.cw * ph as usize * sy as usize;
        self.pos.clear();
        self.pos.resize(n, [0.0; 2]);
        self.vis.clear();
        self.vis.resize(n, EMPTY);
        self.depth.clear();
        self.depth.resize(n, NO_DEPTH);
        self.layers.clear();
        let npix = (pw * ph) as usize;
        self.pix_maxz.clear();
        self.pix_maxz.resize(npix, f32::INFINITY);
        self.pix_dirty.clear();
        self.pix_dirty.resize(npix, false);
        self.entry.clear();
        self.entry.resize(npix, 0);
        self.cell_px.clear();
        self.cell_px
            .extend((0..self.cw).map(|c| (c / sx as usize) as u32));
        self.cell_py.clear();
        self.cell_py
            .extend((0..ph as usize * sy as usize).map(|c| (c / sy as usize) as u32));
        self.patterns = patterns.clone();
        self.aov.clear();
        self.fill_positions();
    }

    /// The region's pixels.
    #[inline]
    pub(super) fn npix(&self) -> usize {
        (self.pw * self.ph) as usize
    }

    /// Lays out the sample positions, copied from each pixel's pattern table entry; they
    /// are the same whether or not the bucket draws times.
    fn fill_positions(&mut self) {
        let (sxu, syu) = (self.sx as usize, self.sy as usize);
        let patterns = self.patterns.clone();
        for py in 0..self.ph {
            for px in 0..self.pw {
                let (x, y) = (self.px0 + px, self.py0 + py);
                let base = py as usize * syu * self.cw + px as usize * sxu;
                let p = patterns.offsets(x as i64, y as i64);
                self.entry[(py * self.pw + px) as usize] = p.entry;
                let (fx, fy) = (x as f32, y as f32);
                // The hiders find a sample's cell as the floor of its position times the
                // cells a pixel. Far from the origin, rounding in the sum can put an
                // offset near its cell's edge on a neighbour's, where a micropolygon
                // covering it would not look at its cell: such pixels have their samples
                // settled into their cells. The sum and the product each round by at most
                // an ulp of the position, below 2^-23 of it.
                let rounding = (fx.abs().max(fy.abs()) + 2.0) * (4.0 / (1u32 << 23) as f32);
                let settled = p.margin <= rounding;
                let (cx0, cy0) = (x as i64 * sxu as i64, y as i64 * syu as i64);
                for (j, o) in p.offsets.chunks_exact(sxu).enumerate() {
                    let row = base + j * self.cw;
                    for (i, (at, o)) in self.pos[row..row + sxu].iter_mut().zip(o).enumerate() {
                        *at = [fx + o[0], fy + o[1]];
                        if settled {
                            *at = [
                                settle(at[0], cx0 + i as i64, self.sx as f32),
                                settle(at[1], cy0 + j as i64, self.sy as f32),
                            ];
                        }
                    }
                }
            }
        }
    }

    /// Cell range `[c0, c1]` covering raster span `[lo, hi]` on one axis, or None.
    #[inline]
    pub(super) fn cell_range(
        lo: f32,
        hi: f32,
        origin: i32,
        per_pixel: u32,
        cells: usize,
    ) -> Option<(usize, usize)> {
        // NaN fails this comparison and is rejected.
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return None;
        }
        // Cells are found in absolute raster units and then shifted by the region's first
        // cell, so the rounding is the same whichever bucket samples the micropolygon.
        let s = per_pixel as f32;
        let first = origin as i64 * per_pixel as i64;
        let (a, b) = (
            // Saturating: an infinite corner casts to the end of the i64 range.
            floor_i64(lo * s).saturating_sub(first),
            floor_i64(hi * s).saturating_sub(first),
        );
        if b < 0 || a >= cells as i64 {
            return None;
        }
        Some((a.max(0) as usize, b.min(cells as i64 - 1) as usize))
    }

    /// The farthest depth over the region pixels in raster rect `r`.
    pub(super) fn max_depth_in(&mut self, r: [f64; 4]) -> f32 {
        let x0 = ((r[0].floor() as i64 - self.px0 as i64).max(0)) as usize;
        let x1 = (r[1].floor() as i64 - self.px0 as i64).min(self.pw as i64 - 1);
        let y0 = ((r[2].floor() as i64 - self.py0 as i64).max(0)) as usize;
        let y1 = (r[3].floor() as i64 - self.py0 as i64).min(self.ph as i64 - 1);
        if x1 < 0 || y1 < 0 {
            return f32::NEG_INFINITY;
        }
        self.max_depth_px(x0, x1 as usize, y0, y1 as usize)
    }

    /// The farthest visible depth over region pixels `[x0, x1] x [y0, y1]` (infinite if
    /// any of their samples is empty), from the per-pixel cache.
    pub(super) fn max_depth_px(&mut self, x0: usize, x1: usize, y0: usize, y1: usize) -> f32 {
        let (sx, sy, pw) = (self.sx as usize, self.sy as usize, self.pw as usize);
        let mut m: f32 = f32::NEG_INFINITY;
        for py in y0..=y1 {
            for px in x0..=x1 {
                let pi = py * pw + px;
                if self.pix_dirty[pi] {
                    self.pix_dirty[pi] = false;
                    let mut mz = f32::NEG_INFINITY;
                    for j in 0..sy {
                        let row = (py * sy + j) * self.cw + px * sx;
                        // Depths are never NaN (those samples are not recorded), so a
                        // plain comparison is a max.
                        mz = self.depth[row..row + sx]
                            .iter()
                            .fold(mz, |m, &z| if z > m { z } else { m });
                    }
                    self.pix_maxz[pi] = mz;
                }
                m = m.max(self.pix_maxz[pi]);
                if m == f32::INFINITY {
                    return m;
                }
            }
        }
        m
    }

    /// The region pixel (row-major) of cell `(cx, cy)`.
    #[inline(always)]
    pub(super) fn cell_pixel(&self, cx: usize, cy: usize) -> usize {
        self.cell_py[cy] as usize * self.pw as usize + self.cell_px[cx] as usize
    }

    /// Marks region pixel `pix` (row-major) as holding a new opaque point: its farthest
    /// depth is found again when next asked for.
    #[inline(always)]
    pub(super) fn mark_pixel(&mut self, pix: usize) {
        self.pix_dirty[pix] = true;
    }

    /// A sample's premultiplied colour and alpha, its layers composited over its opaque
    /// point, and the nearest depth.
    pub(super) fn resolve(&self, cell: usize) -> (Vec4, f32) {
        let v = &self.vis[cell];
        self.layers
            .composite(cell, Vec4::from_array(v.rgba), self.depth[cell], v.key)
    }

    /// A sample's output variables (`aov.width` scalars into `out`), composited as
    /// `resolve` composites its colour: the opaque point's, none for an empty sample or a
    /// matte point, under the layers in front of it. `prepare` must have run.
    pub(super) fn resolve_aov(&self, cell: usize, out: &mut [f32]) {
        let v = &self.vis[cell];
        let z = self.depth[cell];
        // A matte opaque point shows nothing (alpha 0); an empty sample has no depth.
        let shown = z != NO_DEPTH && v.rgba[3] != 0.0;
        match self.aov.at(v.key).filter(|_| shown) {
            Some(vals) => out.copy_from_slice(vals),
            None => out.fill(0.0),
        }
        if !self.layers.is_empty() {
            let aov = &self.aov;
            self.layers
                .composite_values(cell, (z, v.key), &aov.comps, |k| aov.at(k), out);
        }
    }
}

/// `v` moved by the fewest ulps that put it in cell `cell` of an axis cut into `s` cells
/// a unit, as `floor(v * s)` finds cells (`SampleBuffer::cell_range`).
#[inline]
fn settle(mut v: f32, cell: i64, s: f32) -> f32 {
    // A region's cell numbers are integers far below 2^24, exact in f32.
    if v * s >= cell as f32 && v * s < (cell + 1) as f32 {
        return v;
    }
    while floor_i64(v * s) > cell {
        v = v.next_down();
    }
    while floor_i64(v * s) < cell {
        v = v.next_up();
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_ranges_clamp_infinite_and_reject_nan_bounds() {
        // 4 cells per pixel, region from pixel 16, 64 cells across.
        let range = SampleBuffer::cell_range;
        assert_eq!(range(f32::NEG_INFINITY, 18.0, 16, 4, 64), Some((0, 8)));
        assert_eq!(range(17.3, f32::INFINITY, 16, 4, 64), Some((5, 63)));
        assert_eq!(range(f32::NEG_INFINITY, 15.0, 16, 4, 64), None);
        assert_eq!(range(1e30, f32::INFINITY, 16, 4, 64), None);
        assert_eq!(range(f32::NAN, 18.0, 16, 4, 64), None);
        assert_eq!(range(18.0, 17.0, 16, 4, 64), None);
    }

    #[test]
    fn outputs_are_found_by_key_even_where_a_grid_s_keys_wrap() {
        let mut g = AovGrids::default();
        g.set_comps(&[1, 3]);
        // A grid of three micropolygons whose keys run past u64::MAX, and another.
        let wraps: Arc<[f32]> = (0..12).map(|v| v as f32).collect();
        let other: Arc<[f32]> = (100..108).map(|v| v as f32).collect();
        g.add(u64::MAX - 1, 3, &wraps);
        g.add(1000, 2, &other);
        g.prepare();
        assert_eq!(g.at(u64::MAX - 1), Some(&[0.0, 1.0, 2.0, 3.0][..]));
        assert_eq!(g.at(u64::MAX), Some(&[4.0, 5.0, 6.0, 7.0][..]));
        assert_eq!(g.at(0), Some(&[8.0, 9.0, 10.0, 11.0][..]));
        assert_eq!(g.at(1001), Some(&[104.0, 105.0, 106.0, 107.0][..]));
        for missing in [1, 999, 1002, u64::MAX - 2] {
            assert_eq!(g.at(missing), None, "{missing}");
        }
    }

    #[test]
    fn every_sample_lies_in_its_own_cell() {
        // Far from the origin a pixel offset's rounding can land a sample on the next
        // cell's edge, where `cell_range` would not find it.
        for (sx, sy) in [(4, 4), (3, 5), (7, 2)] {
            let patterns = Arc::new(Patterns::new(5, sx, sy, true));
            let mut stray = 0;
            for (px0, py0) in [(0, 0), (4000, 3000), (65_536, 1_000_000)] {
                let mut s = SampleBuffer::new();
                s.reset(px0, py0, 16, 16, &patterns);
                for (c, p) in s.pos.iter().enumerate() {
                    let (cx, cy) = ((c % s.cw) as i64, (c / s.cw) as i64);
                    let want = (px0 as i64 * sx as i64 + cx, py0 as i64 * sy as i64 + cy);
                    let got = (floor_i64(p[0] * sx as f32), floor_i64(p[1] * sy as f32));
                    stray += usize::from(got != want);
                    // It stays inside its pixel.
                    assert_eq!(p[0].floor() as i64, px0 as i64 + cx / sx as i64);
                }
            }
            assert_eq!(stray, 0, "{sx}x{sy}: samples outside their cells");
        }
    }
}
