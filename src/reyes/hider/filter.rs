//! Filtering a bucket's samples into its pixels: the general scatter for any filter, the
//! unclipped 2 x 2 scatter for narrow separable ones, and the tile's weight division and
//! nearest depths.

use glam::Vec4;

use crate::film::{IntFilter, Narrow};

use super::Samples;

impl Samples {
    /// Filters the samples into the pixels `[x0, x1) x [y0, y1)` (absolute), writing
    /// premultiplied RGBA and the nearest depth. Each sample is scattered to the pixels
    /// within the filter's reach, visiting samples in a fixed order, so every pixel sums the
    /// same terms in the same order whichever bucket computes it. Weights come from
    /// integer sub-pixel offsets, so no float-to-integer conversion runs per sample.
    #[allow(clippy::too_many_arguments)]
    pub fn filter_into(
        &self,
        f: &IntFilter,
        x0: i32,
        x1: i32,
        y0: i32,
        y1: i32,
        out: &mut [[f32; 4]],
        zout: &mut [f32],
        background_z: f32,
    ) {
        let tw = (x1 - x0).max(0) as usize;
        let th = (y1 - y0).max(0) as usize;
        // Premultiplied RGBA and the weight sum per tile pixel.
        let mut acc = vec![(Vec4::ZERO, 0.0f32); tw * th];
        // Only buckets that met a transparent surface have layers to composite.
        let layered = !self.layers.is_empty();
        if let Some(narrow) = f.narrow() {
            self.accumulate_narrow(narrow, layered, x0, x1, y0, y1, &mut acc);
        } else {
            self.accumulate(f, layered, x0, x1, y0, y1, &mut acc);
        }
        self.finish_tile(&acc, x0, x1, y0, y1, out, zout, background_z, layered);
    }

    /// Scatters every sample into the tile pixels its filter reaches: any filter.
    #[allow(clippy::too_many_arguments)]
    fn accumulate(
        &self,
        f: &IntFilter,
        layered: bool,
        x0: i32,
        x1: i32,
        y0: i32,
        y1: i32,
        acc: &mut [(Vec4, f32)],
    ) {
        let tw = (x1 - x0).max(0) as usize;
        let cells_y = self.ph as usize * self.sy as usize;
        let ry = f.ry;
        let separable = f.is_separable();
        let mut wxs = [0.0f32; 33];
        let mut wys = [0.0f32; 33];
        for cy in 0..cells_y {
            let sample_y = self.py0 + self.cell_py[cy] as i32;
            // Pixels whose filters can reach this row of samples, clipped to the tile.
            if sample_y + ry < y0 || sample_y - ry > y1 - 1 {
                continue;
            }
            let row = cy * self.cw;
            for cx in 0..self.cw {
                let c = row + cx;
                let [fx, fy] = self.sub[c];
                let (fx, fy) = (fx as i32, fy as i32);
                let sample_x = self.px0 + self.cell_px[cx] as i32;
                // Exactly the pixels inside the filter's support around this sample.
                let (lx, hx) = f.reach_x(fx);
                let (ly, hy) = f.reach_y(fy);
                let qx0 = (sample_x - hx).max(x0);
                let qx1 = (sample_x - lx).min(x1 - 1);
                let qy0 = (sample_y - hy).max(y0);
                let qy1 = (sample_y - ly).min(y1 - 1);
                if qx0 > qx1 || qy0 > qy1 {
                    continue;
                }
                let terms = if layered {
                    self.resolve(c).0
                } else {
                    let v = &self.vis[c];
                    Vec4::new(v.color[0], v.color[1], v.color[2], v.alpha)
                };
                let nx = (qx1 - qx0 + 1) as usize;
                let ny = (qy1 - qy0 + 1) as usize;
                let base = (qy0 - y0) as usize * tw + (qx0 - x0) as usize;
                if separable && nx <= 2 && ny <= 2 {
                    // Filters up to two pixels wide reach at most 2x2 pixels: unrolled.
                    let wx0 = f.wx(sample_x - qx0, fx);
                    let wx1 = if nx == 2 {
                        f.wx(sample_x - qx0 - 1, fx)
                    } else {
                        0.0
                    };
                    let wy0 = f.wy(sample_y - qy0, fy);
                    let wy1 = if ny == 2 {
                        f.wy(sample_y - qy0 - 1, fy)
                    } else {
                        0.0
                    };
                    let mut add = |i: usize, w: f32| {
                        let a = &mut acc[i];
                        a.0 += terms * w;
                        a.1 += w;
                    };
                    add(base, wx0 * wy0);
                    if nx == 2 {
                        add(base + 1, wx1 * wy0);
                    }
                    if ny == 2 {
                        add(base + tw, wx0 * wy1);
                        if nx == 2 {
                            add(base + tw + 1, wx1 * wy1);
                        }
                    }
                    continue;
                }
                if separable {
                    for (k, w) in wxs.iter_mut().enumerate().take(nx) {
                        *w = f.wx(sample_x - (qx0 + k as i32), fx);
                    }
                    for (k, w) in wys.iter_mut().enumerate().take(ny) {
                        *w = f.wy(sample_y - (qy0 + k as i32), fy);
                    }
                }
                for qy in qy0..=qy1 {
                    let row_base = base + (qy - qy0) as usize * tw;
                    let wy = wys[(qy - qy0) as usize];
                    for (k, a) in acc[row_base..row_base + nx].iter_mut().enumerate() {
                        let w = if separable {
                            wxs[k] * wy
                        } else {
                            f.weight(sample_x - (qx0 + k as i32), fx, sample_y - qy, fy)
                        };
                        a.0 += terms * w;
                        a.1 += w;
                    }
                }
            }
        }
    }

    /// Scatters every sample into the 2 x 2 pixels a narrow separable filter reaches, on
    /// a region-sized buffer with a one-pixel border so no sample needs clipping; then
    /// copies out the tile. Same weights, same order per pixel as `accumulate`.
    #[allow(clippy::too_many_arguments)]
    fn accumulate_narrow(
        &self,
        narrow: &[Vec<Narrow>; 2],
        layered: bool,
        x0: i32,
        x1: i32,
        y0: i32,
        y1: i32,
        acc: &mut [(Vec4, f32)],
    ) {
        let [nx, ny] = narrow;
        let tw = (x1 - x0).max(0) as usize;
        let rw = self.pw as usize + 2;
        let mut racc = vec![(Vec4::ZERO, 0.0f32); rw * (self.ph as usize + 2)];
        let cells_y = self.ph as usize * self.sy as usize;
        for cy in 0..cells_y {
            let py = self.cell_py[cy] as i32 + 1;
            let row = cy * self.cw;
            for cx in 0..self.cw {
                let c = row + cx;
                let [fx, fy] = self.sub[c];
                let (ax, ay) = (nx[fx as usize], ny[fy as usize]);
                let px = self.cell_px[cx] as i32 + 1;
                let base = (py + ay.first) as usize * rw + (px + ax.first) as usize;
                let terms = if layered {
                    self.resolve(c).0
                } else {
                    let v = &self.vis[c];
                    Vec4::new(v.color[0], v.color[1], v.color[2], v.alpha)
                };
                let mut add = |i: usize, w: f32| {
                    let a = &mut racc[i];
                    a.0 += terms * w;
                    a.1 += w;
                };
                add(base, ax.w[0] * ay.w[0]);
                add(base + 1, ax.w[1] * ay.w[0]);
                add(base + rw, ax.w[0] * ay.w[1]);
                add(base + rw + 1, ax.w[1] * ay.w[1]);
            }
        }
        for y in y0..y1 {
            let r = (y - self.py0 + 1) as usize * rw + (x0 - self.px0 + 1) as usize;
            let t = (y - y0) as usize * tw;
            acc[t..t + tw].copy_from_slice(&racc[r..r + tw]);
        }
    }

    /// Divides by the weight sums and finds each pixel's nearest depth.
    #[allow(clippy::too_many_arguments)]
    fn finish_tile(
        &self,
        acc: &[(Vec4, f32)],
        x0: i32,
        x1: i32,
        y0: i32,
        y1: i32,
        out: &mut [[f32; 4]],
        zout: &mut [f32],
        background_z: f32,
        layered: bool,
    ) {
        let tw = (x1 - x0).max(0) as usize;
        let (sx, sy) = (self.sx as usize, self.sy as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = (y - y0) as usize * tw + (x - x0) as usize;
                let (sum, wsum) = acc[i];
                out[i] = if wsum != 0.0 {
                    (sum / wsum).to_array()
                } else {
                    [0.0; 4]
                };
                let (lx, ly) = ((x - self.px0) as usize, (y - self.py0) as usize);
                let mut zmin = f32::INFINITY;
                for j in 0..sy {
                    let r = (ly * sy + j) * self.cw + lx * sx;
                    if layered {
                        for c in r..r + sx {
                            zmin = zmin.min(self.resolve(c).1);
                        }
                    } else {
                        for v in &self.vis[r..r + sx] {
                            zmin = zmin.min(v.z);
                        }
                    }
                }
                zout[i] = if zmin.is_finite() { zmin } else { background_z };
            }
        }
    }
}
