//! The hider: a bucket's samples on a sub-pixel stratum grid, micropolygon sampling in
//! x, y and t, and filtering of samples into pixels.
//!
//! `Samples` owns a worker's three parts: the bucket's sample buffer (`buffer`), its
//! samples' time-stratum layout (`strata`) and the moving paths' scratch (`scratch`).

use std::sync::Arc;

use glam::Vec4;

use crate::ri::options::MotionPaths;
use crate::sample::Patterns;

use super::camera::Camera;
use super::grid::Grid;

mod buffer;
mod edges;
mod filter;
mod general;
pub use filter::{SampleTile, SpreadTable, filter_aov_tiles, filter_tiles};
mod lean;
mod motion_math;
mod moving;
mod scratch;
mod segments;
mod sheared;
mod strata;
mod time_sorted;

use super::layers::Layer;
use buffer::{Hit, SampleBuffer, Visible};
use scratch::Scratch;
use strata::TimeStrata;

/// The hider's state for one worker: the bucket's sample buffer, its samples' time
/// strata, the moving paths' scratch, and the counters the bucket reports.
pub struct Samples {
    buf: SampleBuffer,
    strata: TimeStrata,
    scratch: Scratch,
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
    /// The frame's output variables' scalar counts (`AovSet::comps`); empty without.
    pub aov_comps: Vec<u8>,
}

impl Samples {
    pub fn new() -> Self {
        Samples {
            buf: SampleBuffer::new(),
            strata: TimeStrata::new(),
            scratch: Scratch::default(),
            paths: MotionPaths::All,
            tests: 0,
            hits: 0,
            occluded: 0,
            frame_indices: 0,
            frame_micropolygons: 0,
            aov_comps: Vec::new(),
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
        self.tests = 0;
        self.hits = 0;
        self.occluded = 0;
        self.frame_indices = 0;
        self.frame_micropolygons = 0;
        self.strata.reset(shutter);
        self.scratch.shear.clear();
        self.buf.reset(px0, py0, pw, ph, patterns);
    }

    /// Draws the sample times, the first time a moving grid is sampled in this bucket:
    /// a bucket that sees no motion pays nothing for time sampling.
    fn ensure_times(&mut self) {
        if !self.strata.ready {
            self.strata.fill(&self.buf);
            self.scratch.fit(self.buf.pos.len());
        }
    }

    /// The farthest depth over the region pixels in raster rect `r`.
    pub fn max_depth_in(&mut self, r: [f64; 4]) -> f32 {
        self.buf.max_depth_in(r)
    }

    /// This bucket's samples, composited, for filtering once its neighbours are done:
    /// spread by `spread` when the filter is narrow, or else kept per sample.
    pub fn take_tile(&mut self, spread: Option<&SpreadTable>) -> SampleTile {
        let mut tile = self.buf.take_tile(spread);
        if !self.aov_comps.is_empty() {
            self.buf.aov.set_comps(&self.aov_comps);
            self.buf.add_aov_tile(&mut tile, spread);
        }
        tile
    }

    /// Notes grid `g`'s arbitrary outputs, which it has, for the samples it will record
    /// (`AovGrids`). Called by the bucket walk beside `sample_grid` rather than from it,
    /// so that the sampling code is compiled as it is for frames without outputs.
    #[cold]
    #[inline(never)]
    pub fn note_aovs(&mut self, g: &Grid) {
        if let Some(aov) = &g.aov {
            self.buf.aov.add(g.key, g.micropolygons(), aov);
        }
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

    /// The still path. Kept out of `sample_grid`, where the whole moving visit is inlined
    /// too: its loops are given registers better on their own (about 1% fewer instructions
    /// on spheres400-static, callgrind at 1 thread).
    #[inline(never)]
    fn sample_static<const SOLID: bool>(&mut self, g: &Grid, cam: &Camera) {
        let w = g.nu + 1;
        let (buf, strata) = (&mut self.buf, &mut self.strata);
        let (near, far) = (cam.near as f32, cam.far.min(f32::MAX as f64) as f32);
        let cells_x = buf.cw;
        let cells_y = buf.ph as usize * buf.sy as usize;
        // Region bounds in raster space, to skip micropolygons quickly.
        let (rx0, rx1) = (buf.px0 as f32, (buf.px0 + buf.pw) as f32);
        let (ry0, ry1) = (buf.py0 as f32, (buf.py0 + buf.ph) as f32);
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
                let Some((cx0, cx1)) =
                    SampleBuffer::cell_range(minx, maxx, buf.px0, buf.sx, cells_x)
                else {
                    continue;
                };
                let Some((cy0, cy1)) =
                    SampleBuffer::cell_range(miny, maxy, buf.py0, buf.sy, cells_y)
                else {
                    continue;
                };
                // Behind every sample it could reach: a point of the micropolygon lies
                // in one of its two triangles, so its depth is no nearer than the
                // nearest corner. (Half of a closed surface is hidden by its other half.)
                // Only micropolygons facing away are checked: most of them are hidden,
                // where the check would seldom pay for itself on the others.
                let nearest = lo(lo(a[2], b[2]), lo(c[2], d[2]));
                let (sxu, syu) = (buf.sx as usize, buf.sy as usize);
                if faces_away(g.away_sign, [a, b, c, d])
                    && nearest > buf.max_depth_px(cx0 / sxu, cx1 / sxu, cy0 / syu, cy1 / syu)
                {
                    self.occluded += 1;
                    continue;
                }
                let key = g.key.wrapping_add(m as u64);
                let (color, opacity) = (g.color[m], g.opacity[m]);
                if let Some(q) = ConvexQuad::new(a, b, c, d) {
                    // The common case: one four-lane edge test per sample.
                    for cy in cy0..=cy1 {
                        let row = cy * cells_x;
                        for cx in cx0..=cx1 {
                            let p = buf.pos[row + cx];
                            tests += 1;
                            let Some(z) = q.depth_at(p) else { continue };
                            if z < near || z > far {
                                continue;
                            }
                            hits += 1;
                            let hit = (z, key, color, opacity, g.matte, g.surface);
                            let pix = |b: &SampleBuffer, _: &TimeStrata| b.cell_pixel(cx, cy);
                            record_cell::<SOLID>(buf, strata, row + cx, pix, hit);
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
                    let row = cy * cells_x;
                    for cx in cx0..=cx1 {
                        let p = buf.pos[row + cx];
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
                        let hit = (z, key, color, opacity, g.matte, g.surface);
                        let pix = |b: &SampleBuffer, _: &TimeStrata| b.cell_pixel(cx, cy);
                        record_cell::<SOLID>(buf, strata, row + cx, pix, hit);
                    }
                }
            }
        }
        self.tests += tests;
        self.hits += hits;
    }
}

/// Records `hit` on the sample in cell `cell` of `buf`, whose region pixel (row-major)
/// `pix` gives, asked only when the hit is nearer. With `SOLID` the caller knows the
/// surface is opaque and not matte. A free function over the two parts rather than a
/// method of either: a new opaque point's depth is kept in `buf` and, once they are laid
/// out, in the time strata.
#[inline(always)]
fn record_cell<const SOLID: bool>(
    buf: &mut SampleBuffer,
    strata: &mut TimeStrata,
    cell: usize,
    pix: impl FnOnce(&SampleBuffer, &TimeStrata) -> usize,
    (z, key, color, opacity, matte, surface): Hit,
) {
    let near = buf.depth[cell];
    if !(z < near || (z == near && key < buf.vis[cell].key)) {
        return;
    }
    if !SOLID && opacity.iter().any(|&o| o < 1.0) {
        let cells = buf.vis.len();
        buf.layers.push(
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
    buf.vis[cell] = if !SOLID && matte {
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
    buf.depth[cell] = z;
    strata.note_depth(cell, z);
    let pix = pix(buf, strata);
    buf.mark_pixel(pix);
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
    use super::*;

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
