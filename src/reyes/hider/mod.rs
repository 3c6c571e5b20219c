//! The hider: a bucket's samples on a sub-pixel stratum grid, micropolygon sampling in
//! x, y and t, and filtering of samples into pixels.
//!
//! Samples sit one per stratum cell, so a micropolygon's raster box selects exactly the
//! cells whose samples could fall inside it.

use std::sync::Arc;

use glam::Vec4;

use crate::ri::options::MotionPaths;
use crate::sample::{Patterns, PixelTimes};

use super::camera::Camera;
use super::grid::Grid;
use super::layers::{Layer, Layers};

mod edges;
mod filter;
mod general;
pub use filter::{SampleTile, SpreadTable, filter_tiles};
pub use lean::{LeanBoxes, lean_boxes};
mod lean;
mod moving;
mod segments;
mod sheared;
mod time_sorted;

/// The nearest opaque point a sample sees: colour and alpha (zero for a matte surface,
/// which hides what is behind it and shows nothing itself) and the tie-break key. Its
/// depth is kept apart, packed (`Samples::depth`): the depth test and the per-pixel
/// farthest depth read only that.
#[derive(Clone, Copy, Debug)]
struct Visible {
    rgba: [f32; 4],
    key: u64,
}

const EMPTY: Visible = Visible {
    rgba: [0.0; 4],
    key: u64::MAX,
};

/// The depth of a cell with no opaque point.
const NO_DEPTH: f32 = f32::INFINITY;

/// Per-bucket sample storage, reused across buckets by one worker.
pub struct Samples {
    /// Region origin and size in pixels (the bucket).
    pub px0: i32,
    pub py0: i32,
    pub pw: i32,
    pub ph: i32,
    pub sx: u32,
    pub sy: u32,
    /// Cells per row (pw * sx).
    cw: usize,
    pos: Vec<[f32; 2]>,
    vis: Vec<Visible>,
    /// Each cell's opaque point's depth.
    depth: Vec<f32>,
    /// Points of surfaces that are not opaque, in front of each cell's opaque point.
    layers: Layers,
    /// Per region pixel: the farthest visible depth of its samples (infinite if any is
    /// empty), recomputed when dirty. This is what occlusion culling tests against.
    pix_maxz: Vec<f32>,
    pix_dirty: Vec<bool>,
    /// Per region pixel: its position pattern's table entry, which also gives its
    /// samples' offsets for filtering (see `filter::SpreadTable`).
    entry: Vec<u32>,
    /// Region pixel column of each cell column, and row of each cell row.
    cell_px: Vec<u32>,
    cell_py: Vec<u32>,
    patterns: Arc<Patterns>,
    shutter: (f64, f64),
    times_ready: bool,
    /// For each time stratum and region pixel (stratum-major, then rows): that pixel's
    /// sample in the stratum, as its cell and its x, y and t, laid out so a moving
    /// micropolygon's tests read memory in order, four at a time.
    strat_cell: Vec<u32>,
    /// And its pixel in the region, row-major: a hit marks the pixel's farthest depth
    /// stale, and finding it from the cell would take two integer divisions.
    strat_pix: Vec<u32>,
    strat_x: Vec<f32>,
    strat_y: Vec<f32>,
    strat_t: Vec<f32>,
    /// The earliest and latest of `strat_t`.
    strat_times: (f32, f32),
    /// The depth of each stratum sample's opaque point (as `depth`, in stratum order), and
    /// each cell's place in the stratum arrays: a moving micropolygon that faces away
    /// passes over a stratum whose samples in its box all hold something nearer.
    strat_z: Vec<f32>,
    cell_strat: Vec<u32>,
    /// Scratch for the lean path's time-box pass: room for every stratum sample, plus
    /// four for its unconditional stores.
    candidates: Vec<u32>,
    /// Scratch for the lean path's per-vertex work on a two-key grid.
    two_key: lean::TwoKeyVertices,
    /// The bucket's samples indexed in frames moving with its grids (`hider::sheared`).
    shear: sheared::ShearCache,
    /// Scratch for the lean path's segments of grids with more than two keys.
    segments: segments::SegmentScratch,
    /// The samples of each time stratum sorted by time, made when the general path first
    /// wants them in a bucket.
    by_time: time_sorted::TimeSorted,
    /// Which moving paths may serve a grid (`Options::motion_paths`).
    pub paths: MotionPaths,
    pub tests: u64,
    pub hits: u64,
    /// Static micropolygons skipped whole because every pixel they touch already holds
    /// nearer opaque points at all its samples.
    pub occluded: u64,
    /// Indices of the samples in a moving frame made in this bucket, and the moving
    /// micropolygons sampled through them (`hider::sheared`).
    pub frame_indices: u64,
    pub frame_micropolygons: u64,
}

impl Samples {
    pub fn new() -> Self {
        Samples {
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
            shutter: (0.0, 0.0),
            times_ready: false,
            strat_cell: Vec::new(),
            strat_pix: Vec::new(),
            strat_x: Vec::new(),
            strat_y: Vec::new(),
            strat_t: Vec::new(),
            strat_times: (0.0, 0.0),
            strat_z: Vec::new(),
            cell_strat: Vec::new(),
            candidates: Vec::new(),
            two_key: Default::default(),
            segments: Default::default(),
            by_time: Default::default(),
            shear: Default::default(),
            paths: MotionPaths::All,
            tests: 0,
            hits: 0,
            occluded: 0,
            frame_indices: 0,
            frame_micropolygons: 0,
        }
    }

    /// Lays out the samples of region `[px0, px0+pw) x [py0, py0+ph)`.
    pub fn reset(
        &mut self,
        px0: i32,
        py0: i32,
        pw: i32,
        ph: i32,
        patterns: &Arc<Patterns>,
        shutter: (f64, f64),
    ) {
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
        self.tests = 0;
        self.hits = 0;
        self.occluded = 0;
        self.frame_indices = 0;
        self.frame_micropolygons = 0;
        self.patterns = patterns.clone();
        self.shutter = shutter;
        self.times_ready = false;
        self.by_time.ready = false;
        self.shear.clear();
        self.fill_positions();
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

    /// Lays out the stratum arrays (`strat_x` and the rest) from the positions, the depths
    /// so far and each pixel's time pattern.
    fn fill_times(&mut self) {
        let (sxu, syu) = (self.sx as usize, self.sy as usize);
        let npix = (self.pw * self.ph) as usize;
        let n = sxu * syu * npix;
        // Every entry below n is written below; the padding (four lanes can be read from
        // any sample on) only feeds lanes that are masked off, so nothing is cleared.
        self.strat_cell.resize(n, 0);
        self.strat_pix.resize(n, 0);
        self.cell_strat.resize(n, 0);
        for v in [&mut self.strat_x, &mut self.strat_y, &mut self.strat_t] {
            v.resize(n + 3, 0.0);
        }
        self.strat_z.resize(n + 3, NO_DEPTH);
        self.candidates.resize(n + 4, 0);
        let span = (self.shutter.1 - self.shutter.0) as f32;
        let open = self.shutter.0 as f32;
        let patterns = self.patterns.clone();
        // Slices rather than the fields: a store through one field's buffer could
        // otherwise, as far as the compiler knows, move another's, and each store would
        // reload them all.
        let (strat_cell, cell_strat) = (&mut self.strat_cell[..n], &mut self.cell_strat[..n]);
        let strat_pix = &mut self.strat_pix[..n];
        let (strat_x, strat_y) = (&mut self.strat_x[..n], &mut self.strat_y[..n]);
        let (strat_t, strat_z) = (&mut self.strat_t[..n], &mut self.strat_z[..n]);
        let (pos, depth) = (&self.pos[..n], &self.depth[..n]);
        let mut times = (f32::INFINITY, f32::NEG_INFINITY);
        // Each sample's cell relative to its pixel's first.
        let offsets: Vec<usize> = (0..sxu * syu)
            .map(|k| (k / sxu) * self.cw + k % sxu)
            .collect();
        // Each pixel's time pattern and first cell, in pixel order.
        let pixels: Vec<(PixelTimes, usize)> = (0..self.ph)
            .flat_map(|py| (0..self.pw).map(move |px| (px, py)))
            .map(|(px, py)| {
                let (x, y) = (self.px0 + px, self.py0 + py);
                let base = py as usize * syu * self.cw + px as usize * sxu;
                (patterns.times(x as i64, y as i64), base)
            })
            .collect();
        // Stratum by stratum, so that the stratum arrays are written in order: written a
        // pixel at a time, their writes went to as many places as a pixel has samples.
        let m = pixels.len();
        for st in 0..sxu * syu {
            // This stratum's rows of the arrays, sliced to the pixels' count so that the
            // writes below need no bounds checks.
            let row = st * npix;
            let (s_cell, s_pix) = (&mut strat_cell[row..][..m], &mut strat_pix[row..][..m]);
            let (s_x, s_y) = (&mut strat_x[row..][..m], &mut strat_y[row..][..m]);
            let (s_t, s_z) = (&mut strat_t[row..][..m], &mut strat_z[row..][..m]);
            for (pix, (t, base)) in pixels.iter().enumerate() {
                let k = t.in_stratum[st] as usize;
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
        self.strat_times = times;
    }

    /// Draws the sample times, the first time a moving grid is sampled in this bucket:
    /// a bucket that sees no motion pays nothing for time sampling.
    fn ensure_times(&mut self) {
        if !self.times_ready {
            self.times_ready = true;
            self.fill_times();
        }
    }

    /// Cell range `[c0, c1]` covering raster span `[lo, hi]` on one axis, or None.
    #[inline]
    fn cell_range(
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
    pub fn max_depth_in(&mut self, r: [f64; 4]) -> f32 {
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
    fn max_depth_px(&mut self, x0: usize, x1: usize, y0: usize, y1: usize) -> f32 {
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

    /// Records a hit on the sample in cell `(cx, cy)`. With `SOLID` the caller knows the
    /// surface is opaque and not matte.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn record<const SOLID: bool>(
        &mut self,
        cx: usize,
        cy: usize,
        z: f32,
        key: u64,
        color: [f32; 3],
        opacity: [f32; 3],
        matte: bool,
        surface: u64,
    ) {
        let pix = |s: &Self| s.cell_py[cy] as usize * s.pw as usize + s.cell_px[cx] as usize;
        let hit = (z, key, color, opacity, matte, surface);
        self.record_cell::<SOLID>(cy * self.cw + cx, pix, hit);
    }

    /// Records a hit `(z, key, color, opacity, matte, surface)` on the sample in cell `cell`,
    /// whose region pixel (row-major) `pix` gives, asked only when the hit is nearer.
    #[inline(always)]
    fn record_cell<const SOLID: bool>(
        &mut self,
        cell: usize,
        pix: impl FnOnce(&Self) -> usize,
        (z, key, color, opacity, matte, surface): (f32, u64, [f32; 3], [f32; 3], bool, u64),
    ) {
        let near = self.depth[cell];
        if !(z < near || (z == near && key < self.vis[cell].key)) {
            return;
        }
        if !SOLID && opacity.iter().any(|&o| o < 1.0) {
            let cells = self.vis.len();
            self.layers.push(
                cells,
                cell,
                Layer {
                    z,
                    key,
                    color,
                    opacity,
                    matte,
                    surface,
                },
            );
            return;
        }
        self.vis[cell] = if !SOLID && matte {
            Visible {
                rgba: [0.0; 4],
                key,
            }
        } else {
            Visible {
                rgba: [color[0], color[1], color[2], 1.0],
                key,
            }
        };
        self.depth[cell] = z;
        if self.times_ready {
            self.strat_z[self.cell_strat[cell] as usize] = z;
        }
        let pix = pix(self);
        self.pix_dirty[pix] = true;
    }

    /// A sample's premultiplied colour and alpha, its layers composited over its opaque
    /// point, and the nearest depth.
    fn resolve(&self, cell: usize) -> (Vec4, f32) {
        let v = &self.vis[cell];
        self.layers
            .composite(cell, Vec4::from_array(v.rgba), self.depth[cell], v.key)
    }

    /// Samples every micropolygon of a grid that falls in this region.
    pub fn sample_grid(&mut self, g: &Grid, cam: &Camera) {
        if g.is_moving() || g.raster.is_empty() {
            self.sample_moving(g, cam);
        } else {
            if g.solid {
                self.sample_static::<true>(g, cam);
            } else {
                self.sample_static::<false>(g, cam);
            }
        }
    }

    fn sample_static<const SOLID: bool>(&mut self, g: &Grid, cam: &Camera) {
        let w = g.nu + 1;
        let (near, far) = (cam.near as f32, cam.far.min(f32::MAX as f64) as f32);
        let cells_x = self.cw;
        let cells_y = self.ph as usize * self.sy as usize;
        // Region bounds in raster space, to skip micropolygons quickly.
        let (rx0, rx1) = (self.px0 as f32, (self.px0 + self.pw) as f32);
        let (ry0, ry1) = (self.py0 as f32, (self.py0 + self.ph) as f32);
        let (mut tests, mut hits) = (0u64, 0u64);
        for j in 0..g.nv {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                if !g.visible.is_empty() && !g.visible[m] {
                    continue;
                }
                let a = g.raster[j * w + i];
                let b = g.raster[j * w + i + 1];
                let c = g.raster[(j + 1) * w + i];
                let d = g.raster[(j + 1) * w + i + 1];
                // Plain comparisons compile to single min/max instructions; a NaN corner
                // is caught by `cell_range` or the convexity test.
                let (lo, hi) = (
                    |p: f32, q: f32| if p < q { p } else { q },
                    |p: f32, q: f32| {
                        if p > q { p } else { q }
                    },
                );
                let minx = lo(lo(a[0], b[0]), lo(c[0], d[0]));
                let maxx = hi(hi(a[0], b[0]), hi(c[0], d[0]));
                if maxx < rx0 || minx >= rx1 {
                    continue;
                }
                let miny = lo(lo(a[1], b[1]), lo(c[1], d[1]));
                let maxy = hi(hi(a[1], b[1]), hi(c[1], d[1]));
                if maxy < ry0 || miny >= ry1 {
                    continue;
                }
                let Some((cx0, cx1)) = Self::cell_range(minx, maxx, self.px0, self.sx, cells_x)
                else {
                    continue;
                };
                let Some((cy0, cy1)) = Self::cell_range(miny, maxy, self.py0, self.sy, cells_y)
                else {
                    continue;
                };
                // Behind every sample it could reach: a point of the micropolygon lies
                // in one of its two triangles, so its depth is no nearer than the
                // nearest corner. (Half of a closed surface is hidden by its other half.)
                // Only micropolygons facing away are checked: most of them are hidden,
                // where the check would seldom pay for itself on the others.
                let nearest = lo(lo(a[2], b[2]), lo(c[2], d[2]));
                let (sxu, syu) = (self.sx as usize, self.sy as usize);
                if faces_away(g.away_sign, [a, b, c, d])
                    && nearest > self.max_depth_px(cx0 / sxu, cx1 / sxu, cy0 / syu, cy1 / syu)
                {
                    self.occluded += 1;
                    continue;
                }
                let key = g.key.wrapping_add(m as u64);
                let (color, opacity) = (g.color[m], g.opacity[m]);
                if let Some(q) = ConvexQuad::new(a, b, c, d) {
                    // The common case: one four-lane edge test per sample.
                    for cy in cy0..=cy1 {
                        let row = cy * self.cw;
                        for cx in cx0..=cx1 {
                            let p = self.pos[row + cx];
                            tests += 1;
                            let Some(z) = q.depth_at(p) else { continue };
                            if z < near || z > far {
                                continue;
                            }
                            hits += 1;
                            self.record::<SOLID>(
                                cx, cy, z, key, color, opacity, g.matte, g.surface,
                            );
                        }
                    }
                    continue;
                }
                let t1 = Tri::new(a, b, d);
                let t2 = Tri::new(a, d, c);
                if t1.is_none() && t2.is_none() {
                    continue;
                }
                for cy in cy0..=cy1 {
                    let row = cy * self.cw;
                    for cx in cx0..=cx1 {
                        let p = self.pos[row + cx];
                        tests += 1;
                        // The second triangle is only tried when the first misses.
                        let z = match t1.as_ref().and_then(|t| t.depth_at(p)) {
                            Some(z) => z,
                            None => match t2.as_ref().and_then(|t| t.depth_at(p)) {
                                Some(z) => z,
                                None => continue,
                            },
                        };
                        if z < near || z > far {
                            continue;
                        }
                        hits += 1;
                        self.record::<SOLID>(cx, cy, z, key, color, opacity, g.matte, g.surface);
                    }
                }
            }
        }
        self.tests += tests;
        self.hits += hits;
    }
}

/// Whether a micropolygon with raster corners `a b c d` (grid order; x and y first, as
/// in the still path's raster x, y, depth) faces away from the eye: its cross product
/// `((b - a) + (d - c)) x ((c - a) + (d - b))` times its grid's `Grid::away_sign` is
/// positive. A NaN corner makes it NaN, which does not face away.
#[inline(always)]
fn faces_away<const N: usize>(away_sign: f32, [a, b, c, d]: [[f32; N]; 4]) -> bool {
    let du = [b[0] - a[0] + d[0] - c[0], b[1] - a[1] + d[1] - c[1]];
    let dv = [c[0] - a[0] + d[0] - b[0], c[1] - a[1] + d[1] - b[1]];
    away_sign * (du[0] * dv[1] - du[1] * dv[0]) > 0.0
}

impl Default for Samples {
    fn default() -> Self {
        Self::new()
    }
}

/// Calls `f(first, lanes)` for each run of up to four samples of stratum `st` in region
/// pixels `[px0, px1] x [py0, py1]`, row by row, in stratum arrays of `npix` pixels a
/// stratum and `pw` a row: both moving hiders test them four lanes at a time.
#[inline(always)]
fn for_each_stratum_run(
    (npix, pw): (usize, usize),
    st: usize,
    rect: [i32; 4],
    f: impl FnMut(usize, usize),
) {
    for_each_stratum_run_in(&[rect], (npix, pw), st, f);
}

/// `for_each_stratum_run` over each of the pixel rects `rects` in turn, taking `f` once so
/// that it is inlined at its one call. Half-open ranges: an inclusive range's iterator
/// tests a flag at every step.
#[inline(always)]
fn for_each_stratum_run_in(
    rects: &[[i32; 4]],
    (npix, pw): (usize, usize),
    st: usize,
    mut f: impl FnMut(usize, usize),
) {
    for &[px0, px1, py0, py1] in rects {
        for py in py0..py1 + 1 {
            let row = st * npix + py as usize * pw;
            let mut px = px0;
            while px <= px1 {
                f(row + px as usize, ((px1 - px + 1) as usize).min(4));
                px += 4;
            }
        }
    }
}

/// `v` moved by the fewest ulps that put it in cell `cell` of an axis cut into `s` cells
/// a unit, as `floor(v * s)` finds cells (`Samples::cell_range`).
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

/// `floor` as an integer without a libm call (baseline x86-64 has no rounding
/// instruction); inputs are clamped to the i32 range.
#[inline]
fn floor_i32(x: f32) -> i32 {
    let x = x.clamp(-2.0e9, 2.0e9);
    let t = x as i32;
    t - i32::from((t as f32) > x)
}

/// The floors of four lanes below 2^22 in magnitude, as integers: adding 1.5 * 2^23 to
/// an integral f32 that small leaves it in the low bits, which is cheaper than four
/// saturating casts.
#[inline(always)]
fn small_floor(v: Vec4) -> [i32; 4] {
    const MAGIC: f32 = 12_582_912.0;
    (v.floor() + Vec4::splat(MAGIC))
        .to_array()
        .map(|f| f.to_bits() as i32 - MAGIC.to_bits() as i32)
}

/// `floor` as an i64 without a libm call, saturating at the ends of the range (an
/// infinite input gives `i64::MIN` or `i64::MAX`; the caller rejects NaN).
#[inline]
fn floor_i64(x: f32) -> i64 {
    let t = x as i64;
    t.saturating_sub(i64::from((t as f32) > x))
}

/// A convex micropolygon `a b d c` (grid order a=(i,j), b=(i+1,j), c=(i,j+1), d=(i+1,j+1)):
/// its four edge functions in SIMD lanes, oriented so inside is non-negative, and the depth
/// planes of its two triangles on either side of the diagonal a-d.
struct ConvexQuad {
    ex: Vec4,
    ey: Vec4,
    ec: Vec4,
    /// Diagonal a -> d, positive on b's side.
    diag: [f32; 3],
    z1: [f32; 3],
    z2: [f32; 3],
}

impl ConvexQuad {
    #[inline]
    fn new(a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3]) -> Option<ConvexQuad> {
        let ring = [a, b, d, c];
        let cross = |o: [f32; 3], p: [f32; 3], q: [f32; 3]| {
            (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
        };
        let turns = [
            cross(a, b, d),
            cross(b, d, c),
            cross(d, c, a),
            cross(c, a, b),
        ];
        let pos = turns.iter().all(|&t| t >= 0.0);
        let neg = turns.iter().all(|&t| t <= 0.0);
        if !(pos || neg) || turns.iter().all(|&t| t == 0.0) || !turns.iter().all(|t| t.is_finite())
        {
            return None;
        }
        let s = if pos { 1.0 } else { -1.0 };
        let mut ex = [0.0; 4];
        let mut ey = [0.0; 4];
        let mut ec = [0.0; 4];
        for k in 0..4 {
            let (p, q) = (ring[k], ring[(k + 1) % 4]);
            ex[k] = -(q[1] - p[1]) * s;
            ey[k] = (q[0] - p[0]) * s;
            ec[k] = -(ex[k] * p[0] + ey[k] * p[1]);
        }
        let plane = |p: [f32; 3], q: [f32; 3], r: [f32; 3]| -> Option<[f32; 3]> {
            let area = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
            if area == 0.0 {
                return None;
            }
            let inv = 1.0 / area;
            let zx = ((q[2] - p[2]) * (r[1] - p[1]) - (r[2] - p[2]) * (q[1] - p[1])) * inv;
            let zy = ((r[2] - p[2]) * (q[0] - p[0]) - (q[2] - p[2]) * (r[0] - p[0])) * inv;
            Some([zx, zy, p[2] - zx * p[0] - zy * p[1]])
        };
        // A triangle with a collapsed edge has one usable plane; use it for both halves.
        let (z1, z2) = match (plane(a, b, d), plane(a, d, c)) {
            (Some(p), Some(q)) => (p, q),
            (Some(p), None) | (None, Some(p)) => (p, p),
            (None, None) => return None,
        };
        let sb = cross(a, d, b).signum();
        let dx = -(d[1] - a[1]) * sb;
        let dy = (d[0] - a[0]) * sb;
        let diag = [dx, dy, -(dx * a[0] + dy * a[1])];
        Some(ConvexQuad {
            ex: Vec4::from_array(ex),
            ey: Vec4::from_array(ey),
            ec: Vec4::from_array(ec),
            diag,
            z1,
            z2,
        })
    }

    #[inline]
    fn depth_at(&self, p: [f32; 2]) -> Option<f32> {
        let e = self.ex * p[0] + self.ey * p[1] + self.ec;
        if !e.cmpge(Vec4::ZERO).all() {
            return None;
        }
        let z = if self.diag[0] * p[0] + self.diag[1] * p[1] + self.diag[2] >= 0.0 {
            self.z1
        } else {
            self.z2
        };
        Some(z[0] * p[0] + z[1] * p[1] + z[2])
    }
}

/// A raster triangle's edge functions, oriented so inside is positive, and its depth plane.
struct Tri {
    e: [[f32; 3]; 3],
    /// z = zx * x + zy * y + zc
    zx: f32,
    zy: f32,
    zc: f32,
}

impl Tri {
    #[inline]
    fn new(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> Option<Tri> {
        let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area == 0.0 || !area.is_finite() {
            return None;
        }
        let s = area.signum();
        let edge = |p: [f32; 3], q: [f32; 3]| {
            // e(x, y) = (q - p) x (r - p), positive inside after orienting by s.
            let ex = -(q[1] - p[1]) * s;
            let ey = (q[0] - p[0]) * s;
            [ex, ey, -(ex * p[0] + ey * p[1])]
        };
        let inv = 1.0 / area;
        // Plane through the three depths.
        let zx = ((b[2] - a[2]) * (c[1] - a[1]) - (c[2] - a[2]) * (b[1] - a[1])) * inv;
        let zy = ((c[2] - a[2]) * (b[0] - a[0]) - (b[2] - a[2]) * (c[0] - a[0])) * inv;
        let zc = a[2] - zx * a[0] - zy * a[1];
        Some(Tri {
            e: [edge(a, b), edge(b, c), edge(c, a)],
            zx,
            zy,
            zc,
        })
    }

    /// Depth of the triangle's plane at `p`, inside or not.
    #[inline]
    fn plane_depth(&self, p: [f32; 2]) -> f32 {
        self.zx * p[0] + self.zy * p[1] + self.zc
    }

    #[inline]
    fn depth_at(&self, p: [f32; 2]) -> Option<f32> {
        for e in &self.e {
            if e[0] * p[0] + e[1] * p[1] + e[2] < 0.0 {
                return None;
            }
        }
        Some(self.zx * p[0] + self.zy * p[1] + self.zc)
    }
}

#[cfg(test)]
mod tests {
    use super::moving::live_interval;
    use super::*;

    #[test]
    fn live_interval_is_where_a_moving_box_meets_the_region() {
        // x from [0, 1] to [10, 11]; the region's x is [4, 6]: u from 0.3 to 0.6.
        let (a, b) = ([0.0, 1.0, 0.0, 1.0], [10.0, 11.0, 0.0, 1.0]);
        let (u0, u1) = live_interval(&a, &b, 0.0, [4.0, 6.0, -5.0, 5.0]).unwrap();
        assert!(
            (u0 - 0.3).abs() < 1e-5 && (u1 - 0.6).abs() < 1e-5,
            "{u0} {u1}"
        );
        // Growing the box by 1 widens it by 0.1 each side.
        let (u0, u1) = live_interval(&a, &b, 1.0, [4.0, 6.0, -5.0, 5.0]).unwrap();
        assert!(
            (u0 - 0.2).abs() < 1e-5 && (u1 - 0.7).abs() < 1e-5,
            "{u0} {u1}"
        );
        // Never in y; never reached in x; a still box inside.
        assert!(live_interval(&a, &b, 0.0, [4.0, 6.0, 3.0, 5.0]).is_none());
        assert!(live_interval(&a, &b, 0.0, [20.0, 30.0, -5.0, 5.0]).is_none());
        assert_eq!(
            live_interval(&a, &a, 0.0, [0.5, 6.0, -5.0, 5.0]).map(|r| r.0 <= 0.0 && r.1 >= 1.0),
            Some(true)
        );
    }

    /// On random boxes, growths and regions, some with edges that do not move: every u at
    /// which the lerped box meets the region lies in the interval, and every u well inside
    /// the interval is one at which it does.
    #[test]
    fn live_interval_holds_every_meeting_and_no_more() {
        let mut rng = crate::sample::Rng::new(41);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut met, mut missed) = (0, 0);
        for case in 0..3000 {
            let mut side = |still: bool, at: f32| {
                let lo = at + 4.0 * r();
                let w = 2.0 * r().abs();
                let d = if still { 0.0 } else { 8.0 * r() };
                ([lo, lo + w], [lo + d, lo + w + d])
            };
            let (ax, bx) = side(case % 7 == 0, 0.0);
            let (ay, by) = side(case % 11 == 0, 0.0);
            let (a, b) = ([ax[0], ax[1], ay[0], ay[1]], [bx[0], bx[1], by[0], by[1]]);
            let grow = if case % 3 == 0 { 0.0 } else { r().abs() };
            let (x0, y0) = (3.0 * r(), 3.0 * r());
            let region = [x0, x0 + 1.0 + r().abs(), y0, y0 + 1.0 + r().abs()];
            let live = live_interval(&a, &b, grow, region);
            for k in 0..=64 {
                let u = k as f32 / 64.0;
                let at = |q: usize| a[q] + u * (b[q] - a[q]);
                let meets = |e: f32| {
                    at(1) + grow >= region[0] + e
                        && at(0) - grow <= region[1] - e
                        && at(3) + grow >= region[2] + e
                        && at(2) - grow <= region[3] - e
                };
                if meets(0.0) {
                    met += 1;
                    let (lo, hi) = live.expect("meets somewhere, so an interval");
                    assert!(u >= lo && u <= hi, "case {case}: u {u} outside {lo}..{hi}");
                } else {
                    missed += 1;
                }
                if let Some((lo, hi)) = live
                    && u > lo + 1e-3
                    && u < hi - 1e-3
                {
                    assert!(meets(-1e-3), "case {case}: u {u} inside {lo}..{hi} misses");
                }
            }
        }
        assert!(
            met > 10_000 && missed > 10_000,
            "{met} met, {missed} missed"
        );
    }

    #[test]
    fn cell_ranges_clamp_infinite_and_reject_nan_bounds() {
        // 4 cells per pixel, region from pixel 16, 64 cells across.
        assert_eq!(
            Samples::cell_range(f32::NEG_INFINITY, 18.0, 16, 4, 64),
            Some((0, 8))
        );
        assert_eq!(
            Samples::cell_range(17.3, f32::INFINITY, 16, 4, 64),
            Some((5, 63))
        );
        assert_eq!(
            Samples::cell_range(f32::NEG_INFINITY, 15.0, 16, 4, 64),
            None
        );
        assert_eq!(Samples::cell_range(1e30, f32::INFINITY, 16, 4, 64), None);
        assert_eq!(Samples::cell_range(f32::NAN, 18.0, 16, 4, 64), None);
        assert_eq!(Samples::cell_range(18.0, 17.0, 16, 4, 64), None);
    }

    #[test]
    fn every_sample_lies_in_its_own_cell() {
        // Far from the origin a pixel offset's rounding can land a sample on the next
        // cell's edge, where `cell_range` would not find it.
        for (sx, sy) in [(4, 4), (3, 5), (7, 2)] {
            let patterns = Arc::new(Patterns::new(5, sx, sy, true));
            let mut stray = 0;
            for (px0, py0) in [(0, 0), (4000, 3000), (65_536, 1_000_000)] {
                let mut s = Samples::new();
                s.reset(px0, py0, 16, 16, &patterns, (0.0, 0.0));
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

    #[test]
    fn small_floor_is_floor() {
        let v = Vec4::new(-3.5, 0.0, 2.999_999_8, 4_000_000.5);
        assert_eq!(small_floor(v), [-4, 0, 2, 4_000_000]);
        assert_eq!(small_floor(Vec4::new(-0.0, 1.0, -1.0, 0.5)), [0, 1, -1, 0]);
    }

    #[test]
    fn integer_floor() {
        for x in [-2.5f32, -2.0, -0.1, 0.0, 0.1, 1.0, 1.9, 3e9, -3e9] {
            assert_eq!(floor_i32(x), x.clamp(-2.0e9, 2.0e9).floor() as i32, "{x}");
        }
        for x in [-2.5f32, -2.0, -0.1, 0.0, 0.1, 1.9, 3e9, -3e9, 1e30, -1e30] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        assert_eq!(floor_i64(f32::INFINITY), i64::MAX);
        assert_eq!(floor_i64(f32::NEG_INFINITY), i64::MIN);
    }

    #[test]
    fn convex_quad_agrees_with_its_two_triangles() {
        let mut x: u32 = 7;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x % 1000) as f32 / 100.0
        };
        let mut checked = 0;
        for _ in 0..300 {
            let (a, b, c, d) = (
                [r(), r(), r()],
                [r(), r(), r()],
                [r(), r(), r()],
                [r(), r(), r()],
            );
            let Some(q) = ConvexQuad::new(a, b, c, d) else {
                continue;
            };
            let (t1, t2) = (Tri::new(a, b, d), Tri::new(a, d, c));
            for _ in 0..50 {
                let p = [r(), r()];
                let tri = t1
                    .as_ref()
                    .and_then(|t| t.depth_at(p))
                    .or_else(|| t2.as_ref().and_then(|t| t.depth_at(p)));
                let quad = q.depth_at(p);
                match (tri, quad) {
                    (Some(zt), Some(zq)) => {
                        assert!((zt - zq).abs() < 1e-3 * (1.0 + zt.abs()), "{zt} {zq}")
                    }
                    (None, None) => {}
                    // Points on an edge may go either way by a rounding error.
                    (t, qd) => {
                        let e = q.ex * p[0] + q.ey * p[1] + q.ec;
                        assert!(e.min_element().abs() < 1e-3, "{t:?} vs {qd:?} at {p:?}");
                    }
                }
                checked += 1;
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn triangle_inside_and_depth() {
        let t = Tri::new([0.0, 0.0, 1.0], [4.0, 0.0, 1.0], [0.0, 4.0, 5.0]).unwrap();
        assert!((t.depth_at([1.0, 1.0]).unwrap() - 2.0).abs() < 1e-5);
        assert!(t.depth_at([3.0, 3.0]).is_none());
        // Reversed winding behaves the same.
        let r = Tri::new([0.0, 0.0, 1.0], [0.0, 4.0, 5.0], [4.0, 0.0, 1.0]).unwrap();
        assert!(r.depth_at([1.0, 1.0]).is_some());
        assert!(Tri::new([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 1.0]).is_none());
    }
}
