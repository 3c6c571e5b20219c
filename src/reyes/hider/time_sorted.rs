//! A bucket's samples in each time stratum sorted by time, for micropolygons that cross the
//! bucket in a sliver of a stratum. A surface rushing at the eye moves hundreds of pixels
//! within one stratum, so its stratum box covers the bucket while it is over the bucket for
//! a small part of the stratum's time: the general path then looks only at the stratum's
//! samples from that part (`live_window`), found by time in this table, instead of at every
//! pixel of the box.

use glam::{Vec3, Vec4};

use crate::reyes::raster_rect::RasterRect;

/// Per time stratum, its samples (stratum-array indices) in order of time, and their times.
#[derive(Default)]
pub(super) struct TimeSorted {
    k: Vec<u32>,
    t: Vec<f32>,
    /// Made for the bucket's current samples.
    pub(super) ready: bool,
}

impl TimeSorted {
    /// Sorts the samples of each of `nstrata` strata of `npix` samples, whose times are
    /// `times` in stratum order (`TimeStrata::t`).
    pub(super) fn build(&mut self, times: &[f32], nstrata: usize, npix: usize) {
        let n = nstrata * npix;
        self.k.clear();
        self.k.extend(0..n as u32);
        for run in self.k.chunks_mut(npix.max(1)) {
            // Ties (and NaN) in index order, so the table does not depend on the sort.
            run.sort_unstable_by(|&a, &b| {
                times[a as usize]
                    .total_cmp(&times[b as usize])
                    .then(a.cmp(&b))
            });
        }
        self.t.clear();
        self.t.extend(self.k.iter().map(|&k| times[k as usize]));
        self.ready = true;
    }

    /// The samples of stratum `st` (of `npix` samples each) whose times lie in `[lo, hi]`.
    pub(super) fn within(&self, st: usize, npix: usize, (lo, hi): (f32, f32)) -> &[u32] {
        let first = st * npix;
        let t = &self.t[first..first + npix];
        let a = t.partition_point(|&x| x < lo);
        let b = t.partition_point(|&x| x <= hi);
        &self.k[first + a..first + b.max(a)]
    }
}

/// The part `[u0, u1]` of a stretch of straight motion (u from 0 to 1, within one key
/// segment) in which a micropolygon with homogeneous raster corners `a` at its start and `b`
/// at its end can meet pixel region `region`, with a pixel of slack; None when it never
/// can. Homogeneous coordinates are linear in u, so each side plane of the region's view
/// (x >= x0 w, and so on, with w the depth under perspective and 1 without) holds at a
/// corner on a half-line of u, and the micropolygon is wholly outside the side, and out of
/// the region, where every corner is outside it: an interval. What is left of [0, 1] once
/// the four sides' intervals are taken away holds every time it can be seen; this is the
/// hull of that. Every corner must be in front of the eye throughout (`w > 0`).
pub(super) fn live_window(
    a: &[Vec3; 4],
    b: &[Vec3; 4],
    region: RasterRect,
    perspective: bool,
) -> Option<(f32, f32)> {
    let RasterRect { x0, x1, y0, y1 } = region.grown(1.0);
    // The corners' x, y and w (the depth under perspective, 1 without), a corner a lane.
    let lanes = |h: &[Vec3; 4]| {
        let f = |g: fn(&Vec3) -> f32| Vec4::new(g(&h[0]), g(&h[1]), g(&h[2]), g(&h[3]));
        let w = if perspective { f(|p| p.z) } else { Vec4::ONE };
        (f(|p| p.x), f(|p| p.y), w)
    };
    let ((ax, ay, aw), (bx, by, bw)) = (lanes(a), lanes(b));
    // Taken a little narrower, against rounding in the quotients.
    const SHRINK: f32 = 1e-4;
    let mut outside: [(f32, f32); 4] = [(1.0, 0.0); 4];
    for (k, out) in outside.iter_mut().enumerate() {
        // Side k's value at the corners at both ends: inside where it is positive. Four
        // corners a step (this runs once a stratum for a surface rushing at the eye).
        let (fa, fb) = match k {
            0 => (ax - x0 * aw, bx - x0 * bw),
            1 => (x1 * aw - ax, x1 * bw - bx),
            2 => (ay - y0 * aw, by - y0 * bw),
            _ => (y1 * aw - ay, y1 * bw - by),
        };
        if !(fa.is_finite() && fb.is_finite()) {
            return Some((0.0, 1.0));
        }
        let d = fb - fa;
        // Outside where fa + u d < 0: before the crossing -fa / d where the side is being
        // entered (d > 0), after it where it is being left, always or never where d is 0.
        let r = -fa / d;
        let zero = Vec4::ZERO;
        let mut hi = Vec4::select(d.cmpgt(zero), r, Vec4::INFINITY).min_element();
        let lo = Vec4::select(d.cmplt(zero), r, Vec4::NEG_INFINITY).max_element();
        if (d.cmpeq(zero) & fa.cmpge(zero)).any() {
            hi = f32::NEG_INFINITY;
        }
        if lo < hi {
            *out = (lo + SHRINK, hi - SHRINK);
        }
    }
    // The first time not inside any side's interval, and the last.
    let mut u0 = 0.0f32;
    let mut u1 = 1.0f32;
    for _ in 0..4 {
        for &(lo, hi) in &outside {
            if lo <= u0 && u0 < hi {
                u0 = hi;
            }
            if lo < u1 && u1 <= hi {
                u1 = lo;
            }
        }
    }
    (u0 <= u1 && u0 <= 1.0 && u1 >= 0.0).then_some((u0.max(0.0), u1.min(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    const REGION: RasterRect = RasterRect::new(64.0, 80.0, 32.0, 48.0);

    /// Homogeneous raster point of raster position (x, y) at depth z.
    fn at(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x * z, y * z, z)
    }

    /// Whether the quad with corners `h` (homogeneous, in front of the eye) has a point in
    /// the region: a corner inside it, or the region's centre or a corner of it inside the
    /// quad's projected hull (tested on its triangles), or an edge of each crossing.
    fn meets_region(h: &[Vec3; 4]) -> bool {
        let p: Vec<[f32; 2]> = h.iter().map(|v| [v.x / v.z, v.y / v.z]).collect();
        let inside = |q: &[f32; 2]| {
            q[0] >= REGION.x0 && q[0] <= REGION.x1 && q[1] >= REGION.y0 && q[1] <= REGION.y1
        };
        if p.iter().any(inside) {
            return true;
        }
        // Sampled densely over the quad's bilinear patch: enough to catch a sliver of it
        // over the region, for the random sizes below.
        (0..=24).any(|i| {
            (0..=24).any(|j| {
                let (s, t) = (i as f32 / 24.0, j as f32 / 24.0);
                let lerp = |a: [f32; 2], b: [f32; 2], f: f32| {
                    [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
                };
                inside(&lerp(lerp(p[0], p[1], s), lerp(p[2], p[3], s), t))
            })
        })
    }

    /// Wherever a moving quad meets the region, its time is inside the live window: quads
    /// rushing at the eye, flying past, growing and shrinking, at random.
    #[test]
    fn the_live_window_holds_every_time_the_quad_meets_the_region() {
        let mut rng = Rng::new(3);
        let (mut narrow, mut never, mut met) = (0, 0, 0);
        for case in 0..1000 {
            let mut r = || rng.next_f32();
            let (cx, cy) = (72.0 + 300.0 * (r() - 0.5), 40.0 + 300.0 * (r() - 0.5));
            let size = 1.0 + 30.0 * r();
            let (za, zb) = (0.2 + 8.0 * r(), 0.2 + 8.0 * r());
            let (dx, dy) = (600.0 * (r() - 0.5), 600.0 * (r() - 0.5));
            let corners = |ox: f32, oy: f32, z: f32, grow: f32| {
                let s = size * grow;
                [
                    at(ox - s, oy - s, z),
                    at(ox + s, oy - s, z),
                    at(ox - s, oy + s, z),
                    at(ox + s, oy + s, z),
                ]
            };
            let a = corners(cx, cy, za, 1.0);
            let b = corners(cx + dx, cy + dy, zb, za / zb);
            let window = live_window(&a, &b, REGION, true);
            let mut seen = false;
            for k in 0..=240 {
                let u = k as f32 / 240.0;
                let h: [Vec3; 4] = std::array::from_fn(|c| a[c].lerp(b[c], u));
                if meets_region(&h) {
                    seen = true;
                    let (u0, u1) = window.unwrap_or_else(|| panic!("case {case}: u {u} met"));
                    assert!(u >= u0 && u <= u1, "case {case}: u {u} outside {u0}..{u1}");
                }
            }
            met += usize::from(seen);
            match window {
                None => never += 1,
                Some((u0, u1)) if u1 - u0 < 0.5 => narrow += 1,
                Some(_) => {}
            }
        }
        // The window does narrow things down (or rule the region out), and the cases do
        // meet the region.
        assert!(
            narrow > 50 && never > 300 && met > 100,
            "{narrow} narrow, {never} never, {met} met"
        );
    }

    #[test]
    fn sorted_strata_give_their_samples_in_a_time_range() {
        let (nstrata, npix) = (3, 5);
        let mut rng = Rng::new(8);
        let times: Vec<f32> = (0..nstrata * npix)
            .map(|k| (k / npix) as f32 + rng.next_f32())
            .collect();
        let mut ts = TimeSorted::default();
        ts.build(&times, nstrata, npix);
        for st in 0..nstrata {
            let (lo, hi) = (st as f32 + 0.25, st as f32 + 0.75);
            let mut got: Vec<u32> = ts.within(st, npix, (lo, hi)).to_vec();
            got.sort();
            let want: Vec<u32> = (st * npix..(st + 1) * npix)
                .filter(|&k| times[k] >= lo && times[k] <= hi)
                .map(|k| k as u32)
                .collect();
            assert_eq!(got, want, "stratum {st}");
        }
        assert!(ts.within(1, npix, (5.0, 4.0)).is_empty());
    }
}
