//! Filtering into pixels. A bucket samples only its own pixels and hands over a
//! `SampleTile`; a pixel tile is filtered once every bucket its filter reaches has handed
//! over its samples. Every pixel sums the same terms in the same order whatever the
//! bucket size, crop or thread count.
//!
//! Narrow separable filters (reach at most one pixel: the default gaussian, box, triangle)
//! are spread by the bucket that owns the samples: each pixel's samples are weighted into
//! the 3 x 3 pixels around it, in the pixel's own sample order, and the tile holds those
//! nine sums. A filtered pixel then adds its nine neighbours' sums in a fixed order. This
//! does the weighting once per sample, where it used to be done in every filter pass that
//! read the sample, and holds 9 sums per pixel instead of every sample. Wider filters keep
//! every sample's colour and offset and are weighted in the pass, in global row-major
//! order of samples.

use glam::Vec4;

use crate::film::IntFilter;
use crate::sample::Patterns;

use super::buffer::SampleBuffer;

/// One pixel's samples weighted into the 3 x 3 pixels around it (row-major, from the
/// pixel up and left of it), with the weight sums.
#[derive(Clone, Copy, Debug)]
struct Spread {
    rgba: [Vec4; 9],
    w: [f32; 9],
}

/// A narrow filter's weights for every entry of a frame's position pattern table, so a
/// bucket spreads its samples without looking a weight up. Per entry, the samples are
/// grouped by the 2 x 2 block of pixels they reach (four groups), each with its four
/// weights; the weight sums depend on the entry alone and are made here once.
pub struct SpreadTable {
    n: usize,
    sx: usize,
    /// Per entry: sample indices grouped by block, and where each group starts (and the
    /// last ends).
    order: Vec<u16>,
    starts: Vec<[u16; 5]>,
    /// Per entry and grouped sample: the weights of the block's four pixels.
    weights: Vec<Vec4>,
    wsum: Vec<[f32; 9]>,
}

/// The slot of each group's top-left pixel: groups are the four blocks a sample can
/// reach, from the pixel up and left of its own.
const GROUP_SLOT: [usize; 4] = [0, 1, 3, 4];

impl SpreadTable {
    /// None when `f` is not narrow (wider filters weight samples in the filter pass).
    pub fn new(patterns: &Patterns, f: &IntFilter) -> Option<SpreadTable> {
        let [nx, ny] = f.narrow()?;
        let n = patterns.samples_per_pixel();
        let entries = patterns.entries();
        let mut t = SpreadTable {
            n,
            sx: patterns.sx as usize,
            order: Vec::with_capacity(entries * n),
            starts: Vec::with_capacity(entries),
            weights: Vec::with_capacity(entries * n),
            wsum: Vec::with_capacity(entries),
        };
        for e in 0..entries {
            let sub = patterns.entry_sub(e);
            let group = |k: usize| {
                let (ax, ay) = (nx[sub[k][0] as usize], ny[sub[k][1] as usize]);
                ((ay.first + 1) * 2 + ax.first + 1) as usize
            };
            let mut starts = [0u16; 5];
            let mut wsum = [0.0f32; 9];
            for g in 0..4 {
                starts[g] = (t.order.len() - e * n) as u16;
                for k in (0..n).filter(|&k| group(k) == g) {
                    let (ax, ay) = (nx[sub[k][0] as usize], ny[sub[k][1] as usize]);
                    let w = [
                        ax.w[0] * ay.w[0],
                        ax.w[1] * ay.w[0],
                        ax.w[0] * ay.w[1],
                        ax.w[1] * ay.w[1],
                    ];
                    let s = GROUP_SLOT[g];
                    for (slot, w) in [s, s + 1, s + 3, s + 4].into_iter().zip(w) {
                        wsum[slot] += w;
                    }
                    t.order.push(k as u16);
                    t.weights.push(Vec4::from_array(w));
                }
            }
            starts[4] = n as u16;
            t.starts.push(starts);
            t.wsum.push(wsum);
        }
        Some(t)
    }
}

#[derive(Debug)]
enum TileData {
    /// Per pixel, row-major.
    Spread(Vec<Spread>),
    /// Per sample, `pw * sx` across and `ph * sy` down, row-major: premultiplied RGBA and
    /// the offset inside its pixel in 1/SUBPIXEL units.
    Samples {
        sx: usize,
        sy: usize,
        terms: Vec<Vec4>,
        sub: Vec<[u16; 2]>,
    },
}

/// One bucket's resolved samples, ready for filtering.
#[derive(Debug)]
pub struct SampleTile {
    pub px0: i32,
    pub py0: i32,
    pub pw: i32,
    pub ph: i32,
    data: TileData,
    /// Nearest depth per pixel (infinite where nothing was hit).
    zpix: Vec<f32>,
    /// The arbitrary output variables, in a frame that has them.
    aov: Option<AovTile>,
}

/// A tile's output variables, `width` scalars a value, laid out as its colours are: per
/// pixel its nine spread sums (slot after slot), or per sample its composited values.
#[derive(Debug)]
struct AovTile {
    width: usize,
    vals: Vec<f32>,
}

impl SampleTile {
    /// Whether this tile holds spread sums (a narrow filter) rather than samples.
    pub fn is_spread(&self) -> bool {
        matches!(self.data, TileData::Spread(_))
    }

    /// The pixel rows `[y0, y1)` of this tile (which must hold them) as a tile of their own.
    pub fn rows(&self, y0: i32, y1: i32) -> SampleTile {
        let (a, b) = ((y0 - self.py0) as usize, (y1 - self.py0) as usize);
        let pw = self.pw as usize;
        let data = match &self.data {
            TileData::Spread(s) => TileData::Spread(s[a * pw..b * pw].to_vec()),
            TileData::Samples { sx, sy, terms, sub } => {
                let per_row = pw * sx * sy;
                TileData::Samples {
                    sx: *sx,
                    sy: *sy,
                    terms: terms[a * per_row..b * per_row].to_vec(),
                    sub: sub[a * per_row..b * per_row].to_vec(),
                }
            }
        };
        let aov = self.aov.as_ref().map(|t| {
            let per_row = match &self.data {
                TileData::Spread(_) => pw * 9 * t.width,
                TileData::Samples { sx, sy, .. } => pw * sx * sy * t.width,
            };
            AovTile {
                width: t.width,
                vals: t.vals[a * per_row..b * per_row].to_vec(),
            }
        });
        SampleTile {
            px0: self.px0,
            py0: y0,
            pw: self.pw,
            ph: y1 - y0,
            data,
            zpix: self.zpix[a * pw..b * pw].to_vec(),
            aov,
        }
    }
}

impl SampleBuffer {
    /// This bucket's samples, composited, for filtering once its neighbours are done:
    /// spread by `spread` when the filter is narrow, or else kept per sample.
    pub(super) fn take_tile(&mut self, spread: Option<&SpreadTable>) -> SampleTile {
        let layered = !self.layers.is_empty();
        let (sx, sy) = (self.sx as usize, self.sy as usize);
        let (pw, ph) = (self.pw as usize, self.ph as usize);
        let mut zpix = vec![f32::INFINITY; pw * ph];
        let term = |c: usize| {
            if layered {
                self.resolve(c)
            } else {
                (Vec4::from_array(self.vis[c].rgba), self.depth[c])
            }
        };
        let data = if let Some(table) = spread {
            // Filled pixel by pixel: zeroing it first was a tenth of this function.
            let mut out = Vec::with_capacity(pw * ph);
            if layered {
                self.spread_pixels(table, &mut out, &mut zpix, |s, c| s.resolve(c));
            } else {
                self.spread_pixels(table, &mut out, &mut zpix, |s, c| {
                    (Vec4::from_array(s.vis[c].rgba), s.depth[c])
                });
            }
            TileData::Spread(out)
        } else {
            let n = self.vis.len();
            let (mut terms, mut sub) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for cy in 0..ph * sy {
                let (py, j) = (cy / sy, cy % sy);
                for px in 0..pw {
                    let offsets = self.patterns.entry_sub(self.entry[py * pw + px] as usize);
                    let z = &mut zpix[py * pw + px];
                    let row = cy * self.cw + px * sx;
                    for (c, s) in (row..row + sx).zip(&offsets[j * sx..(j + 1) * sx]) {
                        let (t, d) = term(c);
                        *z = z.min(d);
                        terms.push(t);
                        sub.push(*s);
                    }
                }
            }
            TileData::Samples { sx, sy, terms, sub }
        };
        SampleTile {
            px0: self.px0,
            py0: self.py0,
            pw: self.pw,
            ph: self.ph,
            data,
            zpix,
            aov: None,
        }
    }

    /// Adds the bucket's output variables to `tile`, which `take_tile` made with
    /// `spread`. Apart from `take_tile`, whose code is then what it is in a frame without
    /// outputs: built in, they cost spheres400-static 3% more instructions (callgrind, 1
    /// thread) where it has none, LLVM no longer turning the spread sums' zeroing into a
    /// zeroed allocation.
    #[cold]
    #[inline(never)]
    pub(super) fn add_aov_tile(&mut self, tile: &mut SampleTile, spread: Option<&SpreadTable>) {
        tile.aov = Some(self.aov_tile(spread));
    }

    /// The bucket's output variables as `take_tile` lays out its colours: spread by
    /// `spread` with the same weights in the same order (so that an output of `Ci` is
    /// the colour to the bit), or kept per sample.
    fn aov_tile(&mut self, spread: Option<&SpreadTable>) -> AovTile {
        self.aov.prepare();
        let wd = self.aov.width;
        let (sx, sy) = (self.sx as usize, self.sy as usize);
        let (pw, ph) = (self.pw as usize, self.ph as usize);
        let mut term = vec![0.0f32; wd];
        let vals = if let Some(table) = spread {
            let mut out = vec![0.0f32; pw * ph * 9 * wd];
            let mut acc = vec![0.0f32; 4 * wd];
            let offset = self.cell_offsets();
            for (p, dst) in out.chunks_exact_mut(9 * wd).enumerate() {
                let (base, _, order, weights, starts) = self.spread_entry(table, p);
                for (g, &slot) in GROUP_SLOT.iter().enumerate() {
                    let run = starts[g] as usize..starts[g + 1] as usize;
                    acc.fill(0.0);
                    for (&k, w) in order[run.clone()].iter().zip(&weights[run]) {
                        self.resolve_aov(base + offset[k as usize], &mut term);
                        let (a0, rest) = acc.split_at_mut(wd);
                        let (a1, rest) = rest.split_at_mut(wd);
                        let (a2, a3) = rest.split_at_mut(wd);
                        let lanes = a0.iter_mut().zip(a1).zip(a2.iter_mut().zip(a3));
                        for (((x0, x1), (x2, x3)), &t) in lanes.zip(&term) {
                            *x0 += t * w.x;
                            *x1 += t * w.y;
                            *x2 += t * w.z;
                            *x3 += t * w.w;
                        }
                    }
                    for (q, s) in [slot, slot + 1, slot + 3, slot + 4].into_iter().enumerate() {
                        let from = &acc[q * wd..(q + 1) * wd];
                        for (d, &a) in dst[s * wd..(s + 1) * wd].iter_mut().zip(from) {
                            *d += a;
                        }
                    }
                }
            }
            out
        } else {
            let mut out = Vec::with_capacity(self.vis.len() * wd);
            for cy in 0..ph * sy {
                for px in 0..pw {
                    let row = cy * self.cw + px * sx;
                    for c in row..row + sx {
                        self.resolve_aov(c, &mut term);
                        out.extend_from_slice(&term);
                    }
                }
            }
            out
        };
        AovTile { width: wd, vals }
    }
    /// Each sample's cell relative to its pixel's first, in pattern order.
    fn cell_offsets(&self) -> Vec<usize> {
        let sx = self.sx as usize;
        (0..sx * self.sy as usize)
            .map(|k| (k / sx) * self.cw + k % sx)
            .collect()
    }

    /// Pixel `p`'s first cell and its spread entry in `table`: the entry, its samples'
    /// order and weights, and where each block's group of them starts.
    #[inline(always)]
    fn spread_entry<'t>(
        &self,
        table: &'t SpreadTable,
        p: usize,
    ) -> (usize, usize, &'t [u16], &'t [Vec4], [u16; 5]) {
        let (pw, sx, sy) = (self.pw as usize, self.sx as usize, self.sy as usize);
        let (px, py) = (p % pw, p / pw);
        let e = self.entry[p] as usize;
        let span = e * table.n..(e + 1) * table.n;
        (
            py * sy * self.cw + px * sx,
            e,
            &table.order[span.clone()],
            &table.weights[span],
            table.starts[e],
        )
    }

    /// Weights each pixel's samples (colour and depth from `term`) into the 3 x 3 pixels
    /// around it, pushed onto `spread` (empty), and finds its nearest depth.
    fn spread_pixels(
        &self,
        table: &SpreadTable,
        spread: &mut Vec<Spread>,
        zpix: &mut [f32],
        term: impl Fn(&SampleBuffer, usize) -> (Vec4, f32),
    ) {
        let (sx, sy) = (self.sx as usize, self.sy as usize);
        debug_assert_eq!((table.n, table.sx), (sx * sy, sx));
        let offset = self.cell_offsets();
        for (p, zout) in zpix.iter_mut().enumerate() {
            let (base, e, order, weights, starts) = self.spread_entry(table, p);
            let mut rgba = [Vec4::ZERO; 9];
            let mut z = f32::INFINITY;
            for (g, &slot) in GROUP_SLOT.iter().enumerate() {
                let run = starts[g] as usize..starts[g + 1] as usize;
                let mut acc = [Vec4::ZERO; 4];
                for (&k, w) in order[run.clone()].iter().zip(&weights[run]) {
                    let (t, d) = term(self, base + offset[k as usize]);
                    if d < z {
                        z = d;
                    }
                    acc[0] += t * w.x;
                    acc[1] += t * w.y;
                    acc[2] += t * w.z;
                    acc[3] += t * w.w;
                }
                rgba[slot] += acc[0];
                rgba[slot + 1] += acc[1];
                rgba[slot + 3] += acc[2];
                rgba[slot + 4] += acc[3];
            }
            spread.push(Spread {
                rgba,
                w: table.wsum[e],
            });
            *zout = z;
        }
    }
}

/// Calls `f(sample pixel x, sample pixel y, sub-pixel x, sub-pixel y, terms)` for every
/// sample of `tiles` in pixel rows `y0..y1` and columns `x0..x1`, in global row-major
/// order of samples. `tiles` must be sorted by (py0, px0), form whole bucket rows and
/// hold samples.
fn for_each_sample(
    tiles: &[&SampleTile],
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    mut f: impl FnMut(i32, i32, i32, i32, Vec4, (&SampleTile, usize)),
) {
    let mut band = 0;
    while band < tiles.len() {
        let py0 = tiles[band].py0;
        let end = band + tiles[band..].iter().take_while(|t| t.py0 == py0).count();
        let row_tiles = &tiles[band..end];
        band = end;
        let ph = row_tiles[0].ph;
        let (lo, hi) = ((y0 - py0).max(0), (y1 - py0).min(ph));
        let Some(sy) = row_tiles.iter().find_map(|t| match &t.data {
            TileData::Samples { sy, .. } => Some(*sy),
            TileData::Spread(_) => None,
        }) else {
            continue;
        };
        for ly in lo..hi {
            for j in 0..sy {
                let cy = ly as usize * sy + j;
                for t in row_tiles {
                    let TileData::Samples { sx, terms, sub, .. } = &t.data else {
                        continue;
                    };
                    let sx = *sx;
                    let (clo, chi) = ((x0 - t.px0).max(0), (x1 - t.px0).min(t.pw));
                    if clo >= chi {
                        continue;
                    }
                    let row = cy * t.pw as usize * sx;
                    let span = row + clo as usize * sx..row + chi as usize * sx;
                    let (cells, subs) = (&terms[span.clone()], &sub[span.clone()]);
                    for (k, (terms, sub)) in cells
                        .chunks_exact(sx)
                        .zip(subs.chunks_exact(sx))
                        .enumerate()
                    {
                        let px = t.px0 + clo + k as i32;
                        let first = span.start + k * sx;
                        for (i, (&v, &[fx, fy])) in terms.iter().zip(sub).enumerate() {
                            f(px, py0 + ly, fx as i32, fy as i32, v, (t, first + i));
                        }
                    }
                }
            }
        }
    }
}

/// Calls `f(slot, tile, spread, src, dst, n)` for each run of `n` spread sums that lands
/// in the pixels `[x0, x1) x [y0, y1)` (`tw` wide): slot by slot, so that each pixel adds
/// its neighbours' sums in the same order whichever tiles hold them (one source pixel a
/// pixel and slot). `src` is the run's first source pixel in its tile's spread table and
/// `dst` its first output pixel. `filter_tiles` and `filter_aov_tiles` share it, so an
/// output variable is summed over exactly the colour's terms.
#[inline(always)]
fn for_each_spread_run(
    tiles: &[&SampleTile],
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    tw: usize,
    mut f: impl FnMut(usize, &SampleTile, &[Spread], usize, usize, usize),
) {
    for slot in 0..9 {
        let (ox, oy) = (slot as i32 % 3 - 1, slot as i32 / 3 - 1);
        for t in tiles {
            let TileData::Spread(spread) = &t.data else {
                continue;
            };
            // Source pixels whose slot lands inside the output rectangle.
            let (sx0, sx1) = ((x0 - ox).max(t.px0), (x1 - ox).min(t.px0 + t.pw));
            let (sy0, sy1) = ((y0 - oy).max(t.py0), (y1 - oy).min(t.py0 + t.ph));
            if sx0 >= sx1 {
                continue;
            }
            let n = (sx1 - sx0) as usize;
            for y in sy0..sy1 {
                let src = (y - t.py0) as usize * t.pw as usize + (sx0 - t.px0) as usize;
                let dst = (y + oy - y0) as usize * tw + (sx0 + ox - x0) as usize;
                f(slot, t, spread, src, dst, n);
            }
        }
    }
}

/// Calls `add(p, w)` for each pixel `p` (an index into the pixels `[x0, x1) x [y0, y1)`,
/// `tw` wide) inside filter `f`'s support around the sample at pixel `(sx, sy)` and
/// fraction `(fx, fy)`, with the sample's weight there: exactly the pixels the filter
/// reaches, in rows.
#[inline(always)]
fn for_each_weight(
    f: &IntFilter,
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    tw: usize,
    (sx, sy, fx, fy): (i32, i32, i32, i32),
    mut add: impl FnMut(usize, f32),
) {
    let separable = f.is_separable();
    let (lx, hx) = f.reach_x(fx);
    let (ly, hy) = f.reach_y(fy);
    let qx0 = (sx - hx).max(x0);
    let qx1 = (sx - lx).min(x1 - 1);
    let qy0 = (sy - hy).max(y0);
    let qy1 = (sy - ly).min(y1 - 1);
    for qy in qy0..=qy1 {
        let wy = if separable { f.wy(sy - qy, fy) } else { 1.0 };
        for qx in qx0..=qx1 {
            let w = if separable {
                f.wx(sx - qx, fx) * wy
            } else {
                f.weight(sx - qx, fx, sy - qy, fy)
            };
            add((qy - y0) as usize * tw + (qx - x0) as usize, w);
        }
    }
}

/// Filters the samples of `tiles` (every tile within the filter's reach of the pixels
/// `[x0, x1) x [y0, y1)`, sorted by (py0, px0), all made by `take_tile` for `f`, all
/// spread or none) into
/// those pixels, writing premultiplied RGBA and the nearest depth of each pixel's own
/// samples.
pub fn filter_tiles(
    f: &IntFilter,
    tiles: &[&SampleTile],
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    out: &mut [[f32; 4]],
    zout: &mut [f32],
    background_z: f32,
) {
    let tw = (x1 - x0).max(0) as usize;
    let th = (y1 - y0).max(0) as usize;
    let (rx, ry) = (f.rx, f.ry);
    // Premultiplied RGBA and the weight sum per pixel.
    let mut acc = vec![(Vec4::ZERO, 0.0f32); tw * th];
    let at = |x: i32, y: i32| (y - y0) as usize * tw + (x - x0) as usize;
    // The tiles say which path made them: spread sums, or samples to weight here.
    let rect = (x0, x1, y0, y1);
    if tiles.iter().any(|t| t.is_spread()) {
        for_each_spread_run(tiles, rect, tw, |slot, _, spread, src, dst, n| {
            for (a, s) in acc[dst..dst + n].iter_mut().zip(&spread[src..src + n]) {
                a.0 += s.rgba[slot];
                a.1 += s.w[slot];
            }
        });
    } else {
        let reach = (x0 - rx, x1 + rx, y0 - ry, y1 + ry);
        for_each_sample(tiles, reach, |sx, sy, fx, fy, terms, _| {
            for_each_weight(f, rect, tw, (sx, sy, fx, fy), |p, w| {
                let a = &mut acc[p];
                a.0 += terms * w;
                a.1 += w;
            });
        });
    }
    for (o, &(sum, wsum)) in out.iter_mut().zip(&acc) {
        *o = if wsum != 0.0 {
            (sum / wsum).to_array()
        } else {
            [0.0; 4]
        };
    }
    // Each pixel's own nearest depth, from the tile that holds it.
    zout[..tw * th].fill(background_z);
    for t in tiles {
        let (cx0, cx1) = (x0.max(t.px0), x1.min(t.px0 + t.pw));
        let (cy0, cy1) = (y0.max(t.py0), y1.min(t.py0 + t.ph));
        if cx0 >= cx1 {
            continue;
        }
        for y in cy0..cy1 {
            let src = (y - t.py0) as usize * t.pw as usize + (cx0 - t.px0) as usize;
            let n = (cx1 - cx0) as usize;
            let dst = at(cx0, y);
            for (o, &z) in zout[dst..dst + n].iter_mut().zip(&t.zpix[src..src + n]) {
                if z.is_finite() {
                    *o = z;
                }
            }
        }
    }
}

/// Filters the output variables of `tiles` into pixels `[x0, x1) x [y0, y1)` as
/// `filter_tiles` filters their colours (the same weights, summed in the same order),
/// writing `width` scalars a pixel into `out`, row by row; a tile without variables adds
/// zeros at its samples' weights. Does nothing when no tile has variables.
pub fn filter_aov_tiles(
    f: &IntFilter,
    tiles: &[&SampleTile],
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    out: &mut Vec<f32>,
) {
    let Some(wd) = tiles.iter().find_map(|t| t.aov.as_ref().map(|a| a.width)) else {
        return;
    };
    let tw = (x1 - x0).max(0) as usize;
    let th = (y1 - y0).max(0) as usize;
    let (rx, ry) = (f.rx, f.ry);
    let mut sum = vec![0.0f32; tw * th * wd];
    let mut wsum = vec![0.0f32; tw * th];
    let rect = (x0, x1, y0, y1);
    if tiles.iter().any(|t| t.is_spread()) {
        for_each_spread_run(tiles, rect, tw, |slot, t, spread, src, dst, n| {
            for i in 0..n {
                wsum[dst + i] += spread[src + i].w[slot];
                if let Some(a) = &t.aov {
                    let from = &a.vals[((src + i) * 9 + slot) * wd..][..wd];
                    for (s, v) in sum[(dst + i) * wd..][..wd].iter_mut().zip(from) {
                        *s += v;
                    }
                }
            }
        });
    } else {
        let reach = (x0 - rx, x1 + rx, y0 - ry, y1 + ry);
        for_each_sample(tiles, reach, |sx, sy, fx, fy, _, (t, idx)| {
            let vals = t.aov.as_ref().map(|a| &a.vals[idx * wd..(idx + 1) * wd]);
            for_each_weight(f, rect, tw, (sx, sy, fx, fy), |p, w| {
                if let Some(vals) = vals {
                    for (s, &v) in sum[p * wd..(p + 1) * wd].iter_mut().zip(vals) {
                        *s += v * w;
                    }
                }
                wsum[p] += w;
            });
        });
    }
    out.clear();
    out.reserve(tw * th * wd);
    for (p, &w) in wsum.iter().enumerate() {
        for &s in &sum[p * wd..(p + 1) * wd] {
            out.push(if w != 0.0 { s / w } else { 0.0 });
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::film::Filter;
    use crate::sample::Rng;

    /// Filters a 3 x 3 block of 8 x 8 buckets of random sample colours through the spread
    /// path and through the per-sample path, which weights every sample in the pass.
    fn both_paths(name: &str, width: f32, sx: u32, sy: u32) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
        let f = IntFilter::new(&Filter::from_name(name, width as f64, width as f64).unwrap());
        let patterns = Arc::new(Patterns::new(3, sx, sy, true));
        let spread = SpreadTable::new(&patterns, &f).expect("a narrow filter");
        let mut rng = Rng::new(11);
        let (mut spread_tiles, mut sample_tiles) = (Vec::new(), Vec::new());
        for by in 0..3 {
            for bx in 0..3 {
                let mut s = SampleBuffer::new();
                s.reset(bx * 8, by * 8, 8, 8, &patterns);
                for (v, z) in s.vis.iter_mut().zip(s.depth.iter_mut()) {
                    v.rgba = [rng.next_f32(), rng.next_f32(), rng.next_f32(), 1.0];
                    *z = 1.0 + rng.next_f32();
                }
                spread_tiles.push(s.take_tile(Some(&spread)));
                sample_tiles.push(s.take_tile(None));
            }
        }
        let run = |tiles: &[SampleTile]| {
            let refs: Vec<&SampleTile> = tiles.iter().collect();
            let (mut out, mut z) = (vec![[0.0; 4]; 64], vec![0.0; 64]);
            filter_tiles(&f, &refs, (8, 16, 8, 16), &mut out, &mut z, 1e30);
            out
        };
        (run(&spread_tiles), run(&sample_tiles))
    }

    #[test]
    fn spreading_gives_what_weighting_every_sample_gives() {
        for (name, width, sx, sy) in [
            ("gaussian", 2.0, 4, 4),
            ("triangle", 2.0, 3, 5),
            ("box", 1.0, 2, 2),
            ("box", 2.0, 4, 4),
            ("gaussian", 1.5, 1, 1),
        ] {
            let (spread, samples) = both_paths(name, width, sx, sy);
            for (a, b) in spread.iter().zip(&samples) {
                for k in 0..4 {
                    assert!(
                        (a[k] - b[k]).abs() < 1e-5,
                        "{name} {width} at {sx}x{sy}: {a:?} against {b:?}"
                    );
                }
            }
        }
    }
}
