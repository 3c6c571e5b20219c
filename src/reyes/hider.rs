//! The hider: a bucket's samples on a sub-pixel stratum grid, micropolygon sampling in
//! x, y and t, and filtering of samples into pixels.
//!
//! Samples sit one per stratum cell, so a micropolygon's raster box selects exactly the
//! cells whose samples could fall inside it.

use glam::{Vec3, Vec4};
use smallvec::SmallVec;

use crate::film::{IntFilter, Narrow, SUBPIXEL};
use crate::motion::segment;
use crate::sample::{PixelPattern, pixel_offsets};

use super::camera::Camera;
use super::grid::{Grid, MotionPrep};
use super::layers::{Layer, Layers};

/// The nearest opaque point a sample sees: depth, tie-break key, colour and alpha (zero
/// for a matte surface, which hides what is behind it and shows nothing itself).
#[derive(Clone, Copy, Debug)]
struct Visible {
    z: f32,
    key: u64,
    color: [f32; 3],
    alpha: f32,
}

const EMPTY: Visible = Visible {
    z: f32::INFINITY,
    key: u64::MAX,
    color: [0.0; 3],
    alpha: 0.0,
};

/// The range of segment parameters u in [0, 1] where a box moving linearly from `a` to `b`
/// (`[x0, x1, y0, y1]`), grown by `grow`, overlaps `region`; None when it never does.
fn live_interval(a: &[f32; 4], b: &[f32; 4], grow: f32, region: [f32; 4]) -> Option<(f32, f32)> {
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    // Each condition is p + u q >= c (or <= c): a half-line in u.
    let mut at_least = |p: f32, q: f32, c: f32| {
        if q > 0.0 {
            lo = lo.max((c - p) / q);
        } else if q < 0.0 {
            hi = hi.min((c - p) / q);
        } else if p < c {
            hi = -1.0;
        }
    };
    // hi_x(u) >= region x0, -lo_x(u) >= -region x1, and likewise in y.
    at_least(a[1] + grow, b[1] - a[1], region[0]);
    at_least(-(a[0] - grow), -(b[0] - a[0]), -region[1]);
    at_least(a[3] + grow, b[3] - a[3], region[2]);
    at_least(-(a[2] - grow), -(b[2] - a[2]), -region[3]);
    // A little slack either side for rounding in the division.
    (lo <= hi + 1e-6).then_some((lo - 1e-6, hi + 1e-6))
}

/// The raster box of four homogeneous corners, four lanes at a time; None when one is at
/// or behind the eye.
fn raster_box(h: &[Vec3; 4], perspective: bool, eye_eps: f32) -> Option<[f32; 4]> {
    let (mut xs, mut ys) = (
        Vec4::new(h[0].x, h[1].x, h[2].x, h[3].x),
        Vec4::new(h[0].y, h[1].y, h[2].y, h[3].y),
    );
    if perspective {
        let zs = Vec4::new(h[0].z, h[1].z, h[2].z, h[3].z);
        if zs.min_element() <= eye_eps {
            return None;
        }
        let iz = zs.recip();
        xs *= iz;
        ys *= iz;
    }
    let bb = [
        xs.min_element(),
        xs.max_element(),
        ys.min_element(),
        ys.max_element(),
    ];
    // Rounding in f32 projection: grow by a hair so the box still holds the
    // micropolygon the f64 path would have drawn.
    let e = 1e-4 * (bb[1] - bb[0]).max(bb[3] - bb[2]).max(1.0);
    Some([bb[0] - e, bb[1] + e, bb[2] - e, bb[3] + e])
}

/// A micropolygon's raster boxes at increasing times within one stratum.
type TimeBoxes = SmallVec<[(f32, [f32; 4]); 6]>;

/// Per-bucket sample storage, reused across buckets by one worker.
pub struct Samples {
    /// Region origin and size in pixels (the bucket plus the filter apron).
    pub px0: i32,
    pub py0: i32,
    pub pw: i32,
    pub ph: i32,
    pub sx: u32,
    pub sy: u32,
    /// Cells per row (pw * sx).
    cw: usize,
    pos: Vec<[f32; 2]>,
    /// Each sample's offset inside its pixel, in 1/SUBPIXEL units (for filtering).
    sub: Vec<[u16; 2]>,
    time: Vec<f32>,
    vis: Vec<Visible>,
    /// Points of surfaces that are not opaque, in front of each cell's opaque point.
    layers: Layers,
    /// Per region pixel: the farthest visible depth of its samples (infinite if any is
    /// empty), recomputed when dirty. This is what occlusion culling tests against.
    pix_maxz: Vec<f32>,
    pix_dirty: Vec<bool>,
    /// Region pixel column of each cell column, and row of each cell row.
    cell_px: Vec<u32>,
    cell_py: Vec<u32>,
    pattern: PixelPattern,
    frame: i64,
    jitter: bool,
    shutter: (f64, f64),
    times_ready: bool,
    /// For each time stratum and region pixel (stratum-major, then rows): that pixel's
    /// sample in the stratum, as its cell and its x, y and t, laid out so a moving
    /// micropolygon's tests read memory in order, four at a time.
    strat_cell: Vec<u32>,
    strat_x: Vec<f32>,
    strat_y: Vec<f32>,
    strat_t: Vec<f32>,
    pub tests: u64,
    pub hits: u64,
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
            sub: Vec::new(),
            time: Vec::new(),
            vis: Vec::new(),
            layers: Layers::default(),
            pix_maxz: Vec::new(),
            pix_dirty: Vec::new(),
            cell_px: Vec::new(),
            cell_py: Vec::new(),
            pattern: PixelPattern::new(),
            frame: 0,
            jitter: true,
            shutter: (0.0, 0.0),
            times_ready: false,
            strat_cell: Vec::new(),
            strat_x: Vec::new(),
            strat_y: Vec::new(),
            strat_t: Vec::new(),
            tests: 0,
            hits: 0,
        }
    }

    /// Lays out the samples of region `[px0, px0+pw) x [py0, py0+ph)`.
    #[allow(clippy::too_many_arguments)]
    pub fn reset(
        &mut self,
        px0: i32,
        py0: i32,
        pw: i32,
        ph: i32,
        sx: u32,
        sy: u32,
        frame: i64,
        jitter: bool,
        shutter: (f64, f64),
    ) {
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
        self.sub.clear();
        self.sub.resize(n, [0; 2]);
        self.time.clear();
        self.time.resize(n, shutter.0 as f32);
        self.vis.clear();
        self.vis.resize(n, EMPTY);
        self.layers.clear();
        let npix = (pw * ph) as usize;
        self.pix_maxz.clear();
        self.pix_maxz.resize(npix, f32::INFINITY);
        self.pix_dirty.clear();
        self.pix_dirty.resize(npix, false);
        self.cell_px.clear();
        self.cell_px
            .extend((0..self.cw).map(|c| (c / sx as usize) as u32));
        self.cell_py.clear();
        self.cell_py
            .extend((0..ph as usize * sy as usize).map(|c| (c / sy as usize) as u32));
        self.tests = 0;
        self.hits = 0;
        self.frame = frame;
        self.jitter = jitter;
        self.shutter = shutter;
        self.times_ready = false;
        self.fill_patterns(false);
    }

    /// Lays out sample positions and, with `times`, sample times: both from each pixel's
    /// hashed pattern, so positions are the same whether or not times were drawn.
    fn fill_patterns(&mut self, times: bool) {
        let (sx, sy) = (self.sx, self.sy);
        if times {
            let n = (sx * sy) as usize * (self.pw * self.ph) as usize;
            self.strat_cell.clear();
            self.strat_cell.resize(n, 0);
            // Three more, so four lanes can always be read from any sample on.
            for v in [&mut self.strat_x, &mut self.strat_y, &mut self.strat_t] {
                v.clear();
                v.resize(n + 3, 0.0);
            }
        }
        let span = (self.shutter.1 - self.shutter.0) as f32;
        let open = self.shutter.0 as f32;
        let q = SUBPIXEL as f32;
        let (sxu, syu) = (sx as usize, sy as usize);
        for py in 0..self.ph {
            for px in 0..self.pw {
                let (x, y) = (self.px0 + px, self.py0 + py);
                let base = py as usize * syu * self.cw + px as usize * sxu;
                if !times {
                    let (pos, sub, cw) = (&mut self.pos, &mut self.sub, self.cw);
                    pixel_offsets(
                        x as i64,
                        y as i64,
                        self.frame,
                        sx,
                        sy,
                        self.jitter,
                        |i, j, ox, oy| {
                            let cell = base + j as usize * cw + i as usize;
                            pos[cell] = [x as f32 + ox, y as f32 + oy];
                            sub[cell] = [(ox * q) as u16, (oy * q) as u16];
                        },
                    );
                    continue;
                }
                self.pattern
                    .fill_with(x as i64, y as i64, self.frame, sx, sy, self.jitter, true);
                let pix = (py * self.pw + px) as usize;
                for k in 0..sxu * syu {
                    let cell = base + (k / sxu) * self.cw + k % sxu;
                    self.time[cell] = open + span * self.pattern.times[k];
                    let st = self.pattern.strata[k] as usize;
                    let p = self.pos[cell];
                    let at = st * (self.pw * self.ph) as usize + pix;
                    self.strat_cell[at] = cell as u32;
                    (self.strat_x[at], self.strat_y[at]) = (p[0], p[1]);
                    self.strat_t[at] = self.time[cell];
                }
            }
        }
    }

    /// Draws the sample times, the first time a moving grid is sampled in this bucket:
    /// a bucket that sees no motion pays nothing for time sampling.
    fn ensure_times(&mut self) {
        if !self.times_ready {
            self.times_ready = true;
            self.fill_patterns(true);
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
        let s = per_pixel as f32;
        let (a, b) = ((lo - origin as f32) * s, (hi - origin as f32) * s);
        // NaN fails both comparisons and is rejected here too.
        if !(b >= 0.0 && a < cells as f32 && a <= b) {
            return None;
        }
        let a = floor_i32(a.max(0.0)) as usize;
        let b = floor_i32(b.min(cells as f32)) as usize;
        Some((a, b.min(cells - 1)))
    }

    /// The farthest depth over the region pixels in raster rect `r`.
    pub fn max_depth_in(&mut self, r: [f64; 4]) -> f32 {
        let x0 = ((r[0].floor() as i64 - self.px0 as i64).max(0)) as i32;
        let x1 = ((r[1].floor() as i64 - self.px0 as i64).min(self.pw as i64 - 1)) as i32;
        let y0 = ((r[2].floor() as i64 - self.py0 as i64).max(0)) as i32;
        let y1 = ((r[3].floor() as i64 - self.py0 as i64).min(self.ph as i64 - 1)) as i32;
        let mut m: f32 = f32::NEG_INFINITY;
        for py in y0..=y1 {
            for px in x0..=x1 {
                let pi = (py * self.pw + px) as usize;
                if self.pix_dirty[pi] {
                    self.pix_dirty[pi] = false;
                    let mut mz = f32::NEG_INFINITY;
                    for j in 0..self.sy as usize {
                        let row = (py as usize * self.sy as usize + j) * self.cw
                            + px as usize * self.sx as usize;
                        for v in &self.vis[row..row + self.sx as usize] {
                            mz = mz.max(v.z);
                        }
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

    /// Records a hit. With `SOLID` the caller knows the surface is opaque and not matte.
    #[inline]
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
        let cell = cy * self.cw + cx;
        let v = &mut self.vis[cell];
        if !(z < v.z || (z == v.z && key < v.key)) {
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
        *v = if !SOLID && matte {
            Visible {
                z,
                key,
                color: [0.0; 3],
                alpha: 0.0,
            }
        } else {
            Visible {
                z,
                key,
                color,
                alpha: 1.0,
            }
        };
        let (px, py) = (self.cell_px[cx] as usize, self.cell_py[cy] as usize);
        self.pix_dirty[py * self.pw as usize + px] = true;
    }

    /// A sample's premultiplied colour and alpha, its layers composited over its opaque
    /// point, and the nearest depth.
    fn resolve(&self, cell: usize) -> (Vec4, f32) {
        let v = &self.vis[cell];
        let opaque = Vec4::new(v.color[0], v.color[1], v.color[2], v.alpha);
        self.layers.composite(cell, opaque, v.z, v.key)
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
                let minx = a[0].min(b[0]).min(c[0]).min(d[0]);
                let maxx = a[0].max(b[0]).max(c[0]).max(d[0]);
                if maxx < rx0 || minx >= rx1 {
                    continue;
                }
                let miny = a[1].min(b[1]).min(c[1]).min(d[1]);
                let maxy = a[1].max(b[1]).max(c[1]).max(d[1]);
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

    /// The per-micropolygon motion data that depends on the keys alone (see
    /// `grid::MotionPrep`); `inv_span` holds the reciprocal length of each key segment.
    fn prepare_motion(g: &Grid, cam: &Camera, inv_span: &[f32]) -> MotionPrep {
        let (perspective, eye_eps) = (cam.perspective, cam.eye_eps as f32);
        let hpos: Vec<Vec<Vec3>> = g
            .pos
            .iter()
            .map(|key| key.iter().map(|&p| cam.homogeneous(p)).collect())
            .collect();
        let keys = hpos.len();
        let (w, nmp) = (g.nu + 1, g.nu * g.nv);
        let mut prep = MotionPrep {
            bow: Vec::with_capacity(nmp),
            key_boxes: Vec::with_capacity(nmp * keys),
            in_front: Vec::with_capacity(nmp),
            hpos: Vec::new(),
        };
        let mut hk = vec![[Vec3::ZERO; 4]; keys];
        for j in 0..g.nv {
            for i in 0..g.nu {
                let idx = super::grid::corners(w, i, j);
                for (h, a) in hk.iter_mut().zip(&hpos) {
                    *h = idx.map(|c| a[c]);
                }
                prep.bow.push(if perspective {
                    Self::bow_rate(&hk, inv_span)
                } else {
                    Some(0.0)
                });
                prep.key_boxes
                    .extend(hk.iter().map(|h| raster_box(h, perspective, eye_eps)));
                prep.in_front
                    .push(!perspective || hk.iter().all(|h| h.iter().all(|p| p.z > eye_eps)));
            }
        }
        prep.hpos = hpos;
        prep
    }

    /// How far any corner of a moving micropolygon's projection can bow off its chord
    /// between two times, per unit time squared (multiply by the interval squared); None
    /// when a corner reaches the eye plane (then no time box is used).
    ///
    /// A corner's raster x is hx(t) / hz(t) with both linear in t within a key segment,
    /// whose second derivative is 2 hz' (hz' hx - hx' hz) / hz^3 (the bracket is the same
    /// at every t); a curve strays from its chord by at most an eighth of that times the
    /// interval squared. The smallest depth of a segment is at one of its keys. The four
    /// corners are four lanes.
    fn bow_rate(hk: &[[Vec3; 4]], inv_span: &[f32]) -> Option<f32> {
        let lanes =
            |h: &[Vec3; 4], f: fn(&Vec3) -> f32| Vec4::new(f(&h[0]), f(&h[1]), f(&h[2]), f(&h[3]));
        let mut rate = 0.0f32;
        for (s, &inv) in inv_span.iter().enumerate() {
            if inv <= 0.0 {
                continue;
            }
            let (a, b) = (&hk[s], &hk[s + 1]);
            let (ax, ay, az) = (lanes(a, |p| p.x), lanes(a, |p| p.y), lanes(a, |p| p.z));
            let (bx, by, bz) = (lanes(b, |p| p.x), lanes(b, |p| p.y), lanes(b, |p| p.z));
            let zmin = az.min(bz);
            if zmin.min_element() <= 0.0 {
                return None;
            }
            let (dx, dy, dz) = ((bx - ax) * inv, (by - ay) * inv, (bz - az) * inv);
            if dz == Vec4::ZERO {
                continue;
            }
            let k = (dz * ax - dx * az).abs().max((dz * ay - dy * az).abs());
            let r = 0.25 * dz.abs() * k / (zmin * zmin * zmin);
            rate = rate.max(r.max_element());
        }
        Some(rate)
    }

    /// Moving micropolygons. The shutter is cut into as many time strata as a pixel has
    /// samples, and every pixel has exactly one sample in each stratum. A micropolygon is
    /// bounded per stratum (its camera-space vertices are linear between keys, and a
    /// projected segment is a segment, so the box of its projected stratum end points and
    /// inner keys holds it), and only that stratum's samples inside the box are tested,
    /// each at its own time.
    ///
    /// Homogeneous raster coordinates are linear in camera space, so within a key segment
    /// a vertex's homogeneous position is linear in the segment parameter u, and an edge
    /// function (a cross product of two such positions, dotted with the sample) is a
    /// quadratic in u whose coefficients are set once per micropolygon and segment. A test
    /// is then five short polynomials: no transform, no divide.
    fn sample_moving(&mut self, g: &Grid, cam: &Camera) {
        self.ensure_times();
        let w = g.nu + 1;
        let (near, far) = (cam.near as f32, cam.far.min(f32::MAX as f64) as f32);
        let times: Vec<f64> = if g.times.is_empty() {
            vec![self.shutter.0]
        } else {
            g.times.iter().map(|&t| t as f64).collect()
        };
        let nstrata = (self.sx * self.sy) as usize;
        let (open, span) = (self.shutter.0, self.shutter.1 - self.shutter.0);
        let bounds: Vec<f64> = (0..=nstrata)
            .map(|k| open + span * k as f64 / nstrata as f64)
            .collect();
        let region = [
            self.px0 as f32,
            (self.px0 + self.pw) as f32,
            self.py0 as f32,
            (self.py0 + self.ph) as f32,
        ];
        let (mut tests, mut hits) = (0u64, 0u64);
        let verts_at = |idx: &[usize; 4], t: f64| verts_at(&g.pos, &times, idx, t);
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
        // The key segment holding t, and how far along it.
        let segment_of = |t: f32| -> (usize, f32) {
            if keys < 2 {
                return (0, 0.0);
            }
            let s = if keys == 2 {
                0
            } else {
                times32[1..keys - 1].partition_point(|&k| k <= t)
            };
            (s, ((t - times32[s]) * inv_span[s]).clamp(0.0, 1.0))
        };
        // Which keys lie strictly inside each stratum (their boxes join the stratum's).
        let inner: Vec<Vec<usize>> = (0..nstrata)
            .map(|st| {
                (0..times.len())
                    .filter(|&k| times[k] > bounds[st] && times[k] < bounds[st + 1])
                    .collect()
            })
            .collect();
        let perspective = cam.perspective;
        let eye_eps = cam.eye_eps as f32;
        let npix = (self.pw * self.ph) as usize;
        let mut hk: Vec<[Vec3; 4]> = vec![[Vec3::ZERO; 4]; keys];
        let mut hl = hk.clone();
        let mut ends: Vec<Option<[f32; 4]>> = vec![None; nstrata + 1];
        let mut ends_made: Vec<bool> = vec![false; nstrata + 1];
        let mut live: Vec<bool> = vec![true; nstrata];
        let max_span = times32
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(0.0f32, f32::max);
        let stratum_dt = (span / nstrata as f64) as f32;
        let inv_dt = if stratum_dt > 0.0 {
            1.0 / stratum_dt
        } else {
            0.0
        };
        let raster_box = |h: &[Vec3; 4]| raster_box(h, perspective, eye_eps);
        let union = |a: [f32; 4], b: [f32; 4]| {
            [
                a[0].min(b[0]),
                a[1].max(b[1]),
                a[2].min(b[2]),
                a[3].max(b[3]),
            ]
        };
        let prep = g
            .prep
            .get_or_init(|| Self::prepare_motion(g, cam, &inv_span));
        // The edges of the two triangles a b d and a d c: ab, bd, dc, ca and the diagonal.
        const EDGES: [(usize, usize); 5] = [(0, 1), (1, 3), (3, 2), (2, 0), (0, 3)];
        for j in 0..g.nv {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                if !g.visible.is_empty() && !g.visible[m] {
                    continue;
                }
                if let Some(b) = g.motion_box.get(m)
                    && (b[1] < region[0]
                        || b[0] >= region[1]
                        || b[3] < region[2]
                        || b[2] >= region[3])
                {
                    continue;
                }
                let idx = super::grid::corners(w, i, j);
                for (h, a) in hk.iter_mut().zip(&prep.hpos) {
                    *h = idx.map(|c| a[c]);
                }
                // Edge functions are cross products of homogeneous positions, which are
                // raster position times depth: near x = 1000 they cancel badly in f32.
                // Raster coordinates relative to the first corner keep them small.
                let o = hk[0][0];
                let origin = if perspective && o.z > 0.0 {
                    [o.x / o.z, o.y / o.z]
                } else if perspective {
                    [0.0, 0.0]
                } else {
                    [o.x, o.y]
                };
                hl.copy_from_slice(&hk);
                for h in hl.iter_mut().flatten() {
                    let w = if perspective { h.z } else { 1.0 };
                    h.x -= origin[0] * w;
                    h.y -= origin[1] * w;
                }
                let h_at = |t: f32| -> [Vec3; 4] {
                    if keys < 2 {
                        return hk[0];
                    }
                    let (s, u) = segment_of(t);
                    let (a, b) = (&hk[s], &hk[s + 1]);
                    [
                        a[0].lerp(b[0], u),
                        a[1].lerp(b[1], u),
                        a[2].lerp(b[2], u),
                        a[3].lerp(b[3], u),
                    ]
                };
                // Stratum end boxes are made only for strata that may touch the region:
                // most micropolygons cross a bucket in a fraction of the shutter.
                ends_made.iter_mut().for_each(|m| *m = false);
                let bow_rate = prep.bow[m];
                let bow = bow_rate.map(|r| r * stratum_dt * stratum_dt);
                // The coarse test: within a key segment the box at time t lies within the
                // lerp of the key boxes, widened by the bow over the whole segment.
                let key_boxes = &prep.key_boxes[m * keys..(m + 1) * keys];
                let seg_bow = bow_rate.map(|r| r * max_span * max_span);
                // In front of the eye at every key means in front throughout: depth is a
                // convex combination of the keys' depths.
                let in_front = prep.in_front[m];
                let key = g.key.wrapping_add(m as u64);
                // Edge polynomial coefficients for the segment in use.
                let mut coef_seg = usize::MAX;
                let mut coef = [[Vec3::ZERO; 3]; 5];
                let mut dz = [0.0f32; 4];
                // Within a key segment the box moves linearly (within the bow), so the
                // times at which it can meet the region form one run per segment, solved
                // for directly; only strata in those runs are visited (a micropolygon
                // crosses a bucket in a few of its strata).
                if keys >= 2 {
                    live.iter_mut().for_each(|l| *l = false);
                    let to_st = |t: f32| {
                        ((t - open as f32) * inv_dt)
                            .floor()
                            .clamp(0.0, (nstrata - 1) as f32) as usize
                    };
                    for s in 0..keys - 1 {
                        let (ta, tb) = (times32[s], times32[s + 1]);
                        let u = match (key_boxes[s], key_boxes[s + 1], seg_bow) {
                            (Some(a), Some(b), Some(bw)) => live_interval(&a, &b, bw, region),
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
                            // Sample times are f32 and may sit a hair outside their stratum.
                            let pad = 1e-5 * span as f32;
                            live[to_st(x - pad)..=to_st(y + pad)]
                                .iter_mut()
                                .for_each(|l| *l = true);
                        }
                    }
                }
                for st in 0..nstrata {
                    if keys >= 2 && !live[st] {
                        continue;
                    }
                    for e in [st, st + 1] {
                        if !ends_made[e] {
                            ends_made[e] = true;
                            // No depth change within a segment: raster motion is linear
                            // there, and so is the box between the key boxes.
                            let (sg, u) = segment_of(bounds[e] as f32);
                            ends[e] = match (seg_bow, key_boxes.get(sg), key_boxes.get(sg + 1)) {
                                (Some(0.0), Some(Some(a)), Some(Some(b))) => {
                                    Some(std::array::from_fn(|k| a[k] + u * (b[k] - a[k])))
                                }
                                _ => raster_box(&h_at(bounds[e] as f32)),
                            };
                        }
                    }
                    let mut bb = match (ends[st], ends[st + 1]) {
                        (Some(a), Some(b)) => Some(union(a, b)),
                        _ => None,
                    };
                    for &k in &inner[st] {
                        bb = bb.zip(raster_box(&hk[k])).map(|(a, b)| union(a, b));
                    }
                    let bb = bb.unwrap_or(region);
                    if bb[1] < region[0]
                        || bb[0] >= region[1]
                        || bb[3] < region[2]
                        || bb[2] >= region[3]
                    {
                        continue;
                    }
                    // The micropolygon's box at time t within the stratum: the lerp of its
                    // boxes at the stratum's ends (a box's edges bound its corners', whose
                    // paths are straight between keys), widened by how far a projected
                    // path can bow off its chord (zero without perspective). It rejects most
                    // samples of the stratum box in a few operations.
                    let tb = match (ends[st], ends[st + 1], bow, inner[st].is_empty()) {
                        (Some(a), Some(b), Some(bow), true) => Some((a, b, bow)),
                        _ => None,
                    };
                    // With keys inside the stratum, the time box is piecewise: the boxes at
                    // the stratum's ends and at its inner keys, lerped within the piece
                    // holding the sample's time (motion is straight within each piece).
                    let pieces: Option<TimeBoxes> = match (tb, bow) {
                        (None, Some(_)) if !inner[st].is_empty() => {
                            let mut v = TimeBoxes::new();
                            let mut ok = ends[st].map(|b| v.push((bounds[st] as f32, b))).is_some();
                            for &k in &inner[st] {
                                ok &= key_boxes[k].map(|b| v.push((times32[k], b))).is_some();
                            }
                            ok &= ends[st + 1]
                                .map(|b| v.push((bounds[st + 1] as f32, b)))
                                .is_some();
                            ok.then_some(v)
                        }
                        _ => None,
                    };
                    let bow_now = bow.unwrap_or(0.0);
                    let t_start = bounds[st] as f32;
                    let px0 = (floor_i32(bb[0].max(region[0])) - self.px0).max(0);
                    let px1 = (floor_i32(bb[1].min(region[1] - 0.5)) - self.px0).min(self.pw - 1);
                    let py0 = (floor_i32(bb[2].max(region[2])) - self.py0).max(0);
                    let py1 = (floor_i32(bb[3].min(region[3] - 0.5)) - self.py0).min(self.ph - 1);
                    // The time box as lanes: corner-box edges at the stratum's start and
                    // their change over it, and the bow.
                    let lanes = tb.map(|(a, b, bow)| {
                        let start = [a[0] - bow, a[1] + bow, a[2] - bow, a[3] + bow];
                        let change = [b[0] - a[0], b[1] - a[1], b[2] - a[2], b[3] - a[3]];
                        (start, change)
                    });
                    for py in py0..=py1 {
                        let row = st * npix + py as usize * self.pw as usize;
                        let mut px = px0;
                        while px <= px1 {
                            let base = row + px as usize;
                            let n = ((px1 - px + 1) as usize).min(4);
                            px += 4;
                            tests += n as u64;
                            // Which of the (up to) four samples the time box keeps.
                            let mut mask: u32 = match &lanes {
                                Some((s0, ch)) => {
                                    // Lanes past the run read the next pixels' samples
                                    // (or the padding) and are masked off.
                                    let xs = Vec4::from_slice(&self.strat_x[base..base + 4]);
                                    let ys = Vec4::from_slice(&self.strat_y[base..base + 4]);
                                    let ts = Vec4::from_slice(&self.strat_t[base..base + 4]);
                                    let f = ((ts - Vec4::splat(t_start)) * inv_dt)
                                        .clamp(Vec4::ZERO, Vec4::ONE);
                                    let edge = |k: usize| Vec4::splat(s0[k]) + f * ch[k];
                                    let keep = xs.cmpge(edge(0))
                                        & xs.cmple(edge(1))
                                        & ys.cmpge(edge(2))
                                        & ys.cmple(edge(3));
                                    keep.bitmask() & ((1u32 << n) - 1)
                                }
                                None => match &pieces {
                                    Some(pc) => {
                                        let mut m = 0u32;
                                        for lane in 0..n {
                                            let k = base + lane;
                                            let (t, x, y) =
                                                (self.strat_t[k], self.strat_x[k], self.strat_y[k]);
                                            let i = pc[1..pc.len() - 1]
                                                .partition_point(|p| p.0 <= t)
                                                .min(pc.len() - 2);
                                            let ((ta, a), (tb, b)) = (pc[i], pc[i + 1]);
                                            let f = if tb > ta {
                                                ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
                                            } else {
                                                0.0
                                            };
                                            let at = |c: usize| a[c] + f * (b[c] - a[c]);
                                            if x >= at(0) - bow_now
                                                && x <= at(1) + bow_now
                                                && y >= at(2) - bow_now
                                                && y <= at(3) + bow_now
                                            {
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
                                    (self.strat_x[k], self.strat_y[k], self.strat_t[k]);
                                let (s, u) = segment_of(sample_t);
                                if s != coef_seg {
                                    coef_seg = s;
                                    let (a, b) = (&hl[s], &hl[(s + 1).min(keys - 1)]);
                                    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2], b[3] - a[3]];
                                    for (c, &(p, q)) in coef.iter_mut().zip(EDGES.iter()) {
                                        *c = [
                                            a[p].cross(a[q]),
                                            a[p].cross(d[q]) + d[p].cross(a[q]),
                                            d[p].cross(d[q]),
                                        ];
                                    }
                                    dz = [d[0].z, d[1].z, d[2].z, d[3].z];
                                }
                                if !in_front {
                                    let a = &hk[s];
                                    if (0..4).any(|c| a[c].z + u * dz[c] <= eye_eps) {
                                        continue;
                                    }
                                }
                                let pt = Vec3::new(sample_x - origin[0], sample_y - origin[1], 1.0);
                                let e = |c: &[Vec3; 3]| (c[0] + u * (c[1] + u * c[2])).dot(pt);
                                let (eab, ebd, edc, eca, ead) = (
                                    e(&coef[0]),
                                    e(&coef[1]),
                                    e(&coef[2]),
                                    e(&coef[3]),
                                    e(&coef[4]),
                                );
                                let same = |x: f32, y: f32, z: f32| {
                                    (x >= 0.0 && y >= 0.0 && z >= 0.0)
                                        || (x <= 0.0 && y <= 0.0 && z <= 0.0)
                                };
                                let in_first = same(eab, ebd, -ead);
                                if !in_first && !same(ead, edc, eca) {
                                    continue;
                                }
                                // A hit. Under perspective, depth comes from the same edge
                                // values: with homogeneous corners h, the point of triangle
                                // (i, j, k) seen at the sample has depth det[hi hj hk] over
                                // the sum of its three edge functions (Cramer's rule on
                                // h c = p, whose weights c sum to 1 / depth).
                                let fast = if perspective {
                                    let (a, b) = (&hl[s], &hl[(s + 1).min(keys - 1)]);
                                    let h = |c: usize| a[c] + u * (b[c] - a[c]);
                                    let (det, sum) = if in_first {
                                        (h(0).dot(h(1).cross(h(3))), eab + ebd - ead)
                                    } else {
                                        (h(0).dot(h(3).cross(h(2))), ead + edc + eca)
                                    };
                                    // A plane point's depth lies within its corners'; outside
                                    // that, the ratio lost its precision (a sliver seen
                                    // edge-on, or very near the eye) and the slow path decides.
                                    let zs = [h(0).z, h(1).z, h(2).z, h(3).z];
                                    let lo = zs.iter().copied().fold(f32::INFINITY, f32::min);
                                    let hi = zs.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                                    let slack = 1e-3 * hi.abs().max(1e-6);
                                    Some(det / sum).filter(|z| {
                                        z.is_finite()
                                            && *z > 0.0
                                            && *z >= lo - slack
                                            && *z <= hi + slack
                                    })
                                } else {
                                    None
                                };
                                // Orthographic, or a degenerate triangle: project the
                                // corners at t and fit the triangle's plane.
                                let z = fast.or_else(|| {
                                    let v = verts_at(&idx, sample_t as f64);
                                    if perspective && v.iter().any(|p| (p.z as f64) <= cam.eye_eps)
                                    {
                                        return None;
                                    }
                                    let r = v.map(|p| cam.project(p));
                                    let first = Tri::new(r[0], r[1], r[3]);
                                    let second = || Tri::new(r[0], r[3], r[2]);
                                    let tri = if in_first {
                                        first.or_else(second)
                                    } else {
                                        second().or(first)
                                    };
                                    tri.map(|t| t.plane_depth([sample_x, sample_y]))
                                });
                                let Some(z) = z else { continue };
                                if z < near || z > far {
                                    continue;
                                }
                                hits += 1;
                                let cell = self.strat_cell[k] as usize;
                                let (cx, cy) = (cell % self.cw, cell / self.cw);
                                self.record::<false>(
                                    cx,
                                    cy,
                                    z,
                                    key,
                                    g.color[m],
                                    g.opacity[m],
                                    g.matte,
                                    g.surface,
                                );
                            }
                        }
                    }
                }
            }
        }
        self.tests += tests;
        self.hits += hits;
    }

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

impl Default for Samples {
    fn default() -> Self {
        Self::new()
    }
}

/// A micropolygon's four camera-space vertices at time `t` (one key search).
#[inline(always)]
fn verts_at(pos: &[Vec<Vec3>], times: &[f64], idx: &[usize; 4], t: f64) -> [Vec3; 4] {
    if pos.len() > 1 {
        let (s, u) = segment(times, t);
        let (a, b, u) = (&pos[s], &pos[s + 1], u as f32);
        [
            a[idx[0]].lerp(b[idx[0]], u),
            a[idx[1]].lerp(b[idx[1]], u),
            a[idx[2]].lerp(b[idx[2]], u),
            a[idx[3]].lerp(b[idx[3]], u),
        ]
    } else {
        let a = &pos[0];
        [a[idx[0]], a[idx[1]], a[idx[2]], a[idx[3]]]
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

    use super::*;

    #[test]
    fn integer_floor() {
        for x in [-2.5f32, -2.0, -0.1, 0.0, 0.1, 1.0, 1.9, 3e9, -3e9] {
            assert_eq!(floor_i32(x), x.clamp(-2.0e9, 2.0e9).floor() as i32, "{x}");
        }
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
