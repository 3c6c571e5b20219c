//! Filtering into pixels. A bucket samples only its own pixels and hands over a
//! `SampleTile` (each sample's composited colour, depth and sub-pixel offset); a pixel
//! tile is filtered once every bucket its filter reaches has handed over its samples.
//! Samples are visited in global row-major order, so every pixel sums the same terms in
//! the same order whatever the bucket size, crop or thread count.

use glam::Vec4;

use crate::film::IntFilter;

use super::Samples;

/// One bucket's resolved samples: `pw * sx` cells across and `ph * sy` down, row-major.
#[derive(Debug)]
pub struct SampleTile {
    pub px0: i32,
    pub py0: i32,
    pub pw: i32,
    pub ph: i32,
    sx: usize,
    sy: usize,
    /// Premultiplied RGBA per sample.
    terms: Vec<Vec4>,
    /// Sub-pixel offset per sample, in 1/SUBPIXEL units.
    sub: Vec<[u16; 2]>,
    /// Nearest depth per pixel (infinite where nothing was hit).
    zpix: Vec<f32>,
}

impl SampleTile {
    fn cells_across(&self) -> usize {
        self.pw as usize * self.sx
    }

    /// The pixel rows `[y0, y1)` of this tile (which must hold them) as a tile of their own.
    pub fn rows(&self, y0: i32, y1: i32) -> SampleTile {
        let (a, b) = ((y0 - self.py0) as usize, (y1 - self.py0) as usize);
        let per_row = self.cells_across() * self.sy;
        SampleTile {
            px0: self.px0,
            py0: y0,
            pw: self.pw,
            ph: y1 - y0,
            sx: self.sx,
            sy: self.sy,
            terms: self.terms[a * per_row..b * per_row].to_vec(),
            sub: self.sub[a * per_row..b * per_row].to_vec(),
            zpix: self.zpix[a * self.pw as usize..b * self.pw as usize].to_vec(),
        }
    }

    fn contains(&self, x: i32, y: i32) -> bool {
        x >= self.px0 && x < self.px0 + self.pw && y >= self.py0 && y < self.py0 + self.ph
    }
}

impl Samples {
    /// This bucket's samples, composited, for filtering once its neighbours are done.
    /// Their sub-pixel offsets move into the tile (the next `reset` lays out new ones).
    pub fn take_tile(&mut self) -> SampleTile {
        let layered = !self.layers.is_empty();
        let n = self.vis.len();
        let mut terms = Vec::with_capacity(n);
        let (sx, sy) = (self.sx as usize, self.sy as usize);
        let mut zpix = vec![f32::INFINITY; (self.pw * self.ph) as usize];
        for c in 0..n {
            let (t, d) = if layered {
                self.resolve(c)
            } else {
                let v = &self.vis[c];
                (Vec4::new(v.color[0], v.color[1], v.color[2], v.alpha), v.z)
            };
            terms.push(t);
            let (cx, cy) = (c % self.cw, c / self.cw);
            let p = &mut zpix[(cy / sy) * self.pw as usize + cx / sx];
            *p = p.min(d);
        }
        SampleTile {
            px0: self.px0,
            py0: self.py0,
            pw: self.pw,
            ph: self.ph,
            sx: self.sx as usize,
            sy: self.sy as usize,
            terms,
            sub: std::mem::take(&mut self.sub),
            zpix,
        }
    }
}

/// Calls `f(sample pixel x, sample pixel y, sub-pixel x, sub-pixel y, terms)` for every
/// sample of `tiles` in pixel rows `y0..y1` and columns `x0..x1`, in global row-major
/// order of samples. `tiles` must be sorted by (py0, px0) and form whole bucket rows.
fn for_each_sample(
    tiles: &[&SampleTile],
    (x0, x1, y0, y1): (i32, i32, i32, i32),
    mut f: impl FnMut(i32, i32, i32, i32, Vec4),
) {
    let mut band = 0;
    while band < tiles.len() {
        let py0 = tiles[band].py0;
        let end = band + tiles[band..].iter().take_while(|t| t.py0 == py0).count();
        let row_tiles = &tiles[band..end];
        band = end;
        let (ph, sy) = (row_tiles[0].ph, row_tiles[0].sy);
        let (lo, hi) = ((y0 - py0).max(0), (y1 - py0).min(ph));
        for ly in lo..hi {
            for j in 0..sy {
                let cy = ly as usize * sy + j;
                for t in row_tiles {
                    let (clo, chi) = ((x0 - t.px0).max(0), (x1 - t.px0).min(t.pw));
                    if clo >= chi {
                        continue;
                    }
                    let row = cy * t.cells_across();
                    let (cells, subs) = (
                        &t.terms[row + clo as usize * t.sx..row + chi as usize * t.sx],
                        &t.sub[row + clo as usize * t.sx..row + chi as usize * t.sx],
                    );
                    for (k, (terms, sub)) in cells
                        .chunks_exact(t.sx)
                        .zip(subs.chunks_exact(t.sx))
                        .enumerate()
                    {
                        let px = t.px0 + clo + k as i32;
                        for (&v, &[fx, fy]) in terms.iter().zip(sub) {
                            f(px, py0 + ly, fx as i32, fy as i32, v);
                        }
                    }
                }
            }
        }
    }
}

/// Filters the samples of `tiles` (every tile within the filter's reach of the pixels
/// `[x0, x1) x [y0, y1)`, sorted by (py0, px0)) into those pixels, writing premultiplied
/// RGBA and the nearest depth of each pixel's own samples.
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
    let reach = (x0 - rx, x1 + rx, y0 - ry, y1 + ry);
    // Premultiplied RGBA and the weight sum per pixel, with a border one pixel wider than
    // the filter's reach, so that no sample of the narrow path needs clipping.
    let (ex, ey) = (rx + 1, ry + 1);
    let bw = tw + 2 * ex as usize;
    let mut acc = vec![(Vec4::ZERO, 0.0f32); bw * (th + 2 * ey as usize)];
    let at = |x: i32, y: i32| (y - y0 + ey) as usize * bw + (x - x0 + ex) as usize;
    if let Some([nx, ny]) = f.narrow() {
        for_each_sample(tiles, reach, |sx, sy, fx, fy, terms| {
            let (ax, ay) = (nx[fx as usize], ny[fy as usize]);
            // Samples in the border reach pixels outside the tile; the buffer has room.
            let base = at(sx + ax.first, sy + ay.first);
            // The 2 x 2 block as two row pairs, so the four additions need no more checks.
            let (top, below) = acc[base..].split_at_mut(bw);
            let (top, below) = (&mut top[..2], &mut below[..2]);
            let add = |a: &mut (Vec4, f32), w: f32| {
                a.0 += terms * w;
                a.1 += w;
            };
            add(&mut top[0], ax.w[0] * ay.w[0]);
            add(&mut top[1], ax.w[1] * ay.w[0]);
            add(&mut below[0], ax.w[0] * ay.w[1]);
            add(&mut below[1], ax.w[1] * ay.w[1]);
        });
    } else {
        let separable = f.is_separable();
        for_each_sample(tiles, reach, |sx, sy, fx, fy, terms| {
            // Exactly the pixels inside the filter's support around this sample.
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
                    let a = &mut acc[at(qx, qy)];
                    a.0 += terms * w;
                    a.1 += w;
                }
            }
        });
    }
    for y in y0..y1 {
        for x in x0..x1 {
            let i = (y - y0) as usize * tw + (x - x0) as usize;
            let (sum, wsum) = acc[at(x, y)];
            out[i] = if wsum != 0.0 {
                (sum / wsum).to_array()
            } else {
                [0.0; 4]
            };
            let zmin = tiles
                .iter()
                .find(|t| t.contains(x, y))
                .map_or(f32::INFINITY, |t| {
                    t.zpix[(y - t.py0) as usize * t.pw as usize + (x - t.px0) as usize]
                });
            zout[i] = if zmin.is_finite() { zmin } else { background_z };
        }
    }
}
