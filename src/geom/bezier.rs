//! Bezier patches of any degree in u and v, rational or not: the one form that bicubic
//! Patch, every bicubic PatchMesh piece and every NuPatch knot span are converted to.
//!
//! Positions are kept as homogeneous control points (wx, wy, wz, w), so a rational patch
//! splits and dices exactly; polynomial patches have w = 1. Splitting is de Casteljau
//! subdivision, which is exact, and the bound is the box of the control hull, which holds
//! the patch whenever every weight is positive (checked where patches are built).

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};
use smallvec::SmallVec;

use super::{Aabb, CornerVars, Diced, Dir, Surface, UserGrid, UserLayout};

/// A tensor-product control net: `(du+1) * (dv+1)` points of `dim` values, u fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Net {
    pub du: usize,
    pub dv: usize,
    pub dim: usize,
    pub pts: Vec<f64>,
}

/// Splits one curve of `d+1` points of `dim` values at `t` into its two halves.
fn split_curve(pts: &[f64], d: usize, dim: usize, t: f64, left: &mut [f64], right: &mut [f64]) {
    let mut w = pts.to_vec();
    for r in 0..=d {
        left[r * dim..(r + 1) * dim].copy_from_slice(&w[..dim]);
        right[(d - r) * dim..(d - r + 1) * dim]
            .copy_from_slice(&w[(d - r) * dim..(d - r + 1) * dim]);
        for k in 0..d - r {
            for c in 0..dim {
                w[k * dim + c] += (w[(k + 1) * dim + c] - w[k * dim + c]) * t;
            }
        }
    }
}

/// Evaluates one curve of `d+1` points at `t`, writing the value and its derivative.
fn eval_curve(pts: &[f64], d: usize, dim: usize, t: f64, value: &mut [f64], deriv: &mut [f64]) {
    if d == 0 {
        value.copy_from_slice(&pts[..dim]);
        deriv.iter_mut().for_each(|x| *x = 0.0);
        return;
    }
    let mut w = pts.to_vec();
    // Reduce to the last two points; the value lies between them and the derivative is
    // the degree times their difference.
    for r in 1..d {
        for k in 0..=d - r {
            for c in 0..dim {
                w[k * dim + c] += (w[(k + 1) * dim + c] - w[k * dim + c]) * t;
            }
        }
    }
    for c in 0..dim {
        let (a, b) = (w[c], w[dim + c]);
        value[c] = a + (b - a) * t;
        deriv[c] = d as f64 * (b - a);
    }
}

impl Net {
    pub fn new(du: usize, dv: usize, dim: usize, pts: Vec<f64>) -> Net {
        debug_assert_eq!(pts.len(), (du + 1) * (dv + 1) * dim);
        Net { du, dv, dim, pts }
    }

    /// The curves along `dir`: how many, their degree, and the strides (in points)
    /// from one curve to the next and from one point of a curve to the next.
    fn layout(&self, dir: Dir) -> (usize, usize, usize, usize) {
        let w = self.du + 1;
        match dir {
            Dir::U => (self.dv + 1, self.du, w, 1),
            Dir::V => (self.du + 1, self.dv, 1, w),
        }
    }

    /// The two nets of the `[0, t]` and `[t, 1]` pieces along `dir`.
    pub fn split(&self, dir: Dir, t: f64) -> (Net, Net) {
        let (curves, d, sc, sk) = self.layout(dir);
        let dim = self.dim;
        let at = |c: usize, k: usize| (c * sc + k * sk) * dim;
        let mut a = self.clone();
        let mut b = self.clone();
        let mut buf = vec![0.0; (d + 1) * dim];
        let mut left = vec![0.0; (d + 1) * dim];
        let mut right = vec![0.0; (d + 1) * dim];
        for c in 0..curves {
            for k in 0..=d {
                let o = at(c, k);
                buf[k * dim..(k + 1) * dim].copy_from_slice(&self.pts[o..o + dim]);
            }
            split_curve(&buf, d, dim, t, &mut left, &mut right);
            for k in 0..=d {
                let o = at(c, k);
                a.pts[o..o + dim].copy_from_slice(&left[k * dim..(k + 1) * dim]);
                b.pts[o..o + dim].copy_from_slice(&right[k * dim..(k + 1) * dim]);
            }
        }
        (a, b)
    }

    /// The net of the piece between `t0` and `t1` along `dir`.
    pub fn sub(&self, dir: Dir, t0: f64, t1: f64) -> Net {
        let head = if t1 < 1.0 {
            self.split(dir, t1.max(1e-300)).0
        } else {
            self.clone()
        };
        if t0 > 0.0 {
            head.split(dir, (t0 / t1).min(1.0)).1
        } else {
            head
        }
    }

    /// Values and derivatives on an `nu` x `nv` grid of parameters (vertices u fastest):
    /// `(value, d/du, d/dv)`, each `dim` values per vertex.
    pub fn eval_grid(&self, nu: usize, nv: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let dim = self.dim;
        let (w, h) = (self.du + 1, self.dv + 1);
        let nverts = (nu + 1) * (nv + 1);
        let mut val = vec![0.0; nverts * dim];
        let mut ddu = vec![0.0; nverts * dim];
        let mut ddv = vec![0.0; nverts * dim];
        let mut column = vec![0.0; h * dim];
        // Each control column collapsed to v: the u curve at this v, and its v derivative.
        let mut q = vec![0.0; w * dim];
        let mut qv = vec![0.0; w * dim];
        let mut scratch = vec![0.0; dim];
        for j in 0..=nv {
            let v = j as f64 / nv as f64;
            for c in 0..w {
                for k in 0..h {
                    let o = (k * w + c) * dim;
                    column[k * dim..(k + 1) * dim].copy_from_slice(&self.pts[o..o + dim]);
                }
                eval_curve(
                    &column,
                    self.dv,
                    dim,
                    v,
                    &mut q[c * dim..(c + 1) * dim],
                    &mut qv[c * dim..(c + 1) * dim],
                );
            }
            for i in 0..=nu {
                let u = i as f64 / nu as f64;
                let o = (j * (nu + 1) + i) * dim;
                eval_curve(
                    &q,
                    self.du,
                    dim,
                    u,
                    &mut val[o..o + dim],
                    &mut ddu[o..o + dim],
                );
                eval_curve(&qv, self.du, dim, u, &mut ddv[o..o + dim], &mut scratch);
            }
        }
        (val, ddu, ddv)
    }
}

/// Vertex-class variables carried on their own polynomial net, with the same degrees as
/// the positions, and where each variable sits among its values.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexVars {
    pub net: Net,
    pub cs: Option<usize>,
    pub os: Option<usize>,
    pub st: Option<usize>,
    pub n: Option<usize>,
    /// Vertex-class user variables: their layout and where they start. The other classes'
    /// values are zero here and come from the corners.
    pub user: Option<(Arc<UserLayout>, usize)>,
}

#[derive(Clone, Debug)]
pub struct BezierPatch {
    /// Homogeneous position nets (dim 4), one per deformation key.
    pub keys: SmallVec<[Net; 1]>,
    pub times: SmallVec<[f64; 2]>,
    /// Constant, uniform and varying variables (bilinear over the patch).
    pub vars: CornerVars,
    pub vertex: Option<Arc<VertexVars>>,
}

impl BezierPatch {
    fn piece(&self, dir: Dir, t0: f64, t1: f64) -> Arc<dyn Surface> {
        let (u0, u1, v0, v1) = match dir {
            Dir::U => (t0, t1, 0.0, 1.0),
            Dir::V => (0.0, 1.0, t0, t1),
        };
        Arc::new(BezierPatch {
            keys: self.keys.iter().map(|n| n.sub(dir, t0, t1)).collect(),
            times: self.times.clone(),
            vars: self.vars.sub(u0, u1, v0, v1),
            vertex: self.vertex.as_ref().map(|vv| {
                Arc::new(VertexVars {
                    net: vv.net.sub(dir, t0, t1),
                    ..(**vv).clone()
                })
            }),
        })
    }

    fn hull_bound(net: &Net) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in net.pts.chunks_exact(4) {
            let w = p[3];
            b.add(DVec3::new(p[0] / w, p[1] / w, p[2] / w));
        }
        b
    }

    /// The unnormalised lh normal at `(u, v)` of key 0, by direct evaluation.
    fn normal_at(&self, u: f64, v: f64) -> DVec3 {
        let one = Net {
            du: self.keys[0].du,
            dv: self.keys[0].dv,
            dim: 4,
            pts: self.keys[0].sub(Dir::U, u, 1.0).sub(Dir::V, v, 1.0).pts,
        };
        let (p, pu, pv) = one.eval_grid(1, 1);
        let (_, du, dv) = cartesian(&p[..4], &pu[..4], &pv[..4]);
        du.cross(dv)
    }
}

/// A homogeneous point and its derivatives to a point and its Cartesian derivatives.
fn cartesian(h: &[f64], hu: &[f64], hv: &[f64]) -> (DVec3, DVec3, DVec3) {
    let w = h[3];
    let p = DVec3::new(h[0], h[1], h[2]) / w;
    let d = |x: &[f64]| (DVec3::new(x[0], x[1], x[2]) - p * x[3]) / w;
    (p, d(hu), d(hv))
}

impl Surface for BezierPatch {
    fn key_times(&self) -> &[f64] {
        &self.times
    }

    fn bounds(&self) -> SmallVec<[Aabb; 1]> {
        self.keys.iter().map(Self::hull_bound).collect()
    }

    fn split(&self, dir: Dir) -> Vec<Arc<dyn Surface>> {
        vec![self.piece(dir, 0.0, 0.5), self.piece(dir, 0.5, 1.0)]
    }

    fn sub_range(&self, dir: Dir, t0: f64, t1: f64) -> Option<Arc<dyn Surface>> {
        Some(self.piece(dir, t0, t1))
    }

    fn curved_edges(&self) -> bool {
        self.keys[0].du > 1 || self.keys[0].dv > 1
    }

    fn dice(&self, nu: usize, nv: usize) -> Diced {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let mut d = Diced {
            nu,
            nv,
            ..Default::default()
        };
        let nverts = d.verts();
        for (k, net) in self.keys.iter().enumerate() {
            let (h, hu, hv) = net.eval_grid(nu, nv);
            let mut p = Vec::with_capacity(nverts);
            for i in 0..nverts {
                let s = i * 4..i * 4 + 4;
                let (pos, du, dv) = cartesian(&h[s.clone()], &hu[s.clone()], &hv[s]);
                p.push(pos);
                if k == 0 {
                    d.n.push(du.cross(dv));
                }
            }
            d.p.push(p);
        }
        // A collapsed edge (a pole, a degenerate corner) has no cross product there; the
        // normal just inside the patch stands in for it.
        let scale = d.n.iter().map(|n| n.length_squared()).fold(0.0, f64::max);
        for j in 0..=nv {
            for i in 0..=nu {
                let n = &mut d.n[j * (nu + 1) + i];
                if n.length_squared() > 1e-14 * scale {
                    continue;
                }
                let inward = |x: usize, n: usize| {
                    let t = x as f64 / n as f64;
                    if x == n { t - 1e-4 } else { t + 1e-4 }
                };
                *n = self.normal_at(inward(i, nu), inward(j, nv));
            }
        }
        self.vars.dice_into(&mut d);
        if let Some(vv) = &self.vertex {
            let (vals, _, _) = vv.net.eval_grid(nu, nv);
            let dim = vv.net.dim;
            let at = |o: usize| -> Vec<Vec3> {
                vals.chunks_exact(dim)
                    .map(|c| Vec3::new(c[o] as f32, c[o + 1] as f32, c[o + 2] as f32))
                    .collect()
            };
            if let Some(o) = vv.cs {
                d.cs = Some(at(o));
            }
            if let Some(o) = vv.os {
                d.os = Some(at(o));
            }
            if let Some(o) = vv.st {
                d.st = vals
                    .chunks_exact(dim)
                    .map(|c| Vec2::new(c[o] as f32, c[o + 1] as f32))
                    .collect();
            }
            if let Some(o) = vv.n {
                d.n = vals
                    .chunks_exact(dim)
                    .map(|c| DVec3::new(c[o], c[o + 1], c[o + 2]))
                    .collect();
            }
            if let Some((layout, o)) = &vv.user {
                let ud = layout.dim;
                let from_net = vals
                    .chunks_exact(dim)
                    .flat_map(|c| c[*o..*o + ud].iter().map(|&x| x as f32));
                match d.user.iter_mut().find(|g| g.layout == *layout) {
                    Some(g) => g.vals.iter_mut().zip(from_net).for_each(|(a, b)| *a += b),
                    None => d.user.push(UserGrid {
                        layout: layout.clone(),
                        vals: from_net.collect(),
                    }),
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bernstein(d: usize, i: usize, t: f64) -> f64 {
        let binom = (0..i).fold(1.0, |acc, k| acc * (d - k) as f64 / (k + 1) as f64);
        binom * t.powi(i as i32) * (1.0 - t).powi((d - i) as i32)
    }

    fn net(du: usize, dv: usize) -> Net {
        let mut pts = Vec::new();
        for j in 0..=dv {
            for i in 0..=du {
                let w = 1.0 + 0.3 * ((i * 7 + j * 3) % 4) as f64;
                let p = [i as f64, j as f64, ((i * j) % 3) as f64 - 1.0];
                pts.extend_from_slice(&[p[0] * w, p[1] * w, p[2] * w, w]);
            }
        }
        Net::new(du, dv, 4, pts)
    }

    /// The rational surface by its definition: Bernstein sums over the weighted points.
    fn exact(n: &Net, u: f64, v: f64) -> DVec3 {
        let mut h = [0.0; 4];
        for j in 0..=n.dv {
            for i in 0..=n.du {
                let b = bernstein(n.du, i, u) * bernstein(n.dv, j, v);
                for (c, hc) in h.iter_mut().enumerate() {
                    *hc += b * n.pts[(j * (n.du + 1) + i) * 4 + c];
                }
            }
        }
        DVec3::new(h[0], h[1], h[2]) / h[3]
    }

    #[test]
    fn dicing_matches_the_bernstein_definition() {
        for (du, dv) in [(3, 3), (2, 4), (1, 3), (5, 2)] {
            let n = net(du, dv);
            let (h, _, _) = n.eval_grid(4, 5);
            for j in 0..=5 {
                for i in 0..=4 {
                    let o = (j * 5 + i) * 4;
                    let p = DVec3::new(h[o], h[o + 1], h[o + 2]) / h[o + 3];
                    let e = exact(&n, i as f64 / 4.0, j as f64 / 5.0);
                    assert!((p - e).length() < 1e-12, "{du}x{dv} at {i},{j}: {p} vs {e}");
                }
            }
        }
    }

    #[test]
    fn split_pieces_reparametrise_the_same_surface() {
        let n = net(3, 2);
        for dir in [Dir::U, Dir::V] {
            let (a, b) = n.split(dir, 0.3);
            let s = n.sub(dir, 0.2, 0.7);
            for k in 0..=10 {
                let t = k as f64 / 10.0;
                let (uv_a, uv_b, uv_s, uv) = match dir {
                    Dir::U => ((t, 0.4), (t, 0.4), (t, 0.4), 0.4),
                    Dir::V => ((0.4, t), (0.4, t), (0.4, t), 0.4),
                };
                let whole = |x: f64| match dir {
                    Dir::U => exact(&n, x, uv),
                    Dir::V => exact(&n, uv, x),
                };
                assert!((exact(&a, uv_a.0, uv_a.1) - whole(0.3 * t)).length() < 1e-12);
                assert!((exact(&b, uv_b.0, uv_b.1) - whole(0.3 + 0.7 * t)).length() < 1e-12);
                assert!((exact(&s, uv_s.0, uv_s.1) - whole(0.2 + 0.5 * t)).length() < 1e-12);
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let n = net(3, 3);
        let patch = BezierPatch {
            keys: SmallVec::from_elem(n.clone(), 1),
            times: SmallVec::new(),
            vars: CornerVars::default(),
            vertex: None,
        };
        let d = patch.dice(4, 4);
        let e = 1e-6;
        for (u, v, idx) in [(0.25, 0.5, 2 * 5 + 1), (0.75, 0.75, 3 * 5 + 3)] {
            let pu = (exact(&n, u + e, v) - exact(&n, u - e, v)) / (2.0 * e);
            let pv = (exact(&n, u, v + e) - exact(&n, u, v - e)) / (2.0 * e);
            let want = pu.cross(pv);
            assert!(
                (d.n[idx] - want).length() < 1e-5 * want.length(),
                "{} vs {want}",
                d.n[idx]
            );
        }
    }

    #[test]
    fn hull_bound_holds_the_surface() {
        let n = net(3, 4);
        let b = BezierPatch::hull_bound(&n);
        for j in 0..=20 {
            for i in 0..=20 {
                let p = exact(&n, i as f64 / 20.0, j as f64 / 20.0);
                assert!(b.contains_box(&Aabb::new(p, p), 1e-12), "{p} outside {b:?}");
            }
        }
    }
}
