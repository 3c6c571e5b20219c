//! A moving micropolygon's edge functions within one key segment, as quadratics in the
//! segment parameter, four edges to a vector.

use glam::{Vec3, Vec4};

/// A moving micropolygon's edge functions within one key segment. Homogeneous raster
/// coordinates are linear in camera space, so within a segment a corner's homogeneous
/// position is linear in the segment parameter u, and an edge function (a cross product
/// of two such positions, dotted with the sample) is a quadratic in u.
///
/// The four outer edges ab, bd, dc and ca are the lanes of `x`, `y` and `one`: their
/// coefficients of the sample's x, its y and 1, each for u^0, u^1 and u^2. The diagonal
/// ad, shared by the triangles a b d and a d c, is kept apart. Lane for lane the
/// arithmetic is the scalar cross-and-dot's, in the same order, so the values are the
/// same to the bit.
pub(super) struct SegmentEdges {
    x: [Vec4; 3],
    y: [Vec4; 3],
    one: [Vec4; 3],
    diagonal: [Vec3; 3],
    /// Homogeneous corners (relative to the micropolygon's origin) at the segment's keys.
    a: [Vec3; 4],
    b: [Vec3; 4],
}

/// Each outer edge's first and second corner, lane by lane: ab, bd, dc, ca.
const FROM: [usize; 4] = [0, 1, 3, 2];
const TO: [usize; 4] = [1, 3, 2, 0];

/// Three lanes of vectors, one per coordinate.
struct Lanes {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl Lanes {
    fn of(v: &[Vec3; 4], at: [usize; 4]) -> Lanes {
        let l =
            |f: fn(&Vec3) -> f32| Vec4::new(f(&v[at[0]]), f(&v[at[1]]), f(&v[at[2]]), f(&v[at[3]]));
        Lanes {
            x: l(|p| p.x),
            y: l(|p| p.y),
            z: l(|p| p.z),
        }
    }

    /// The lanes' cross products, in glam's order of operations.
    fn cross(&self, q: &Lanes) -> Lanes {
        Lanes {
            x: self.y * q.z - q.y * self.z,
            y: self.z * q.x - q.z * self.x,
            z: self.x * q.y - q.x * self.y,
        }
    }

    fn add(&self, q: &Lanes) -> Lanes {
        Lanes {
            x: self.x + q.x,
            y: self.y + q.y,
            z: self.z + q.z,
        }
    }
}

impl SegmentEdges {
    pub(super) fn new(a: &[Vec3; 4], b: &[Vec3; 4]) -> SegmentEdges {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2], b[3] - a[3]];
        let (ap, aq) = (Lanes::of(a, FROM), Lanes::of(a, TO));
        let (dp, dq) = (Lanes::of(&d, FROM), Lanes::of(&d, TO));
        let c0 = ap.cross(&aq);
        let c1 = ap.cross(&dq).add(&dp.cross(&aq));
        let c2 = dp.cross(&dq);
        SegmentEdges {
            x: [c0.x, c1.x, c2.x],
            y: [c0.y, c1.y, c2.y],
            one: [c0.z, c1.z, c2.z],
            diagonal: [
                a[0].cross(a[3]),
                a[0].cross(d[3]) + d[0].cross(a[3]),
                d[0].cross(d[3]),
            ],
            a: *a,
            b: *b,
        }
    }

    /// Whether sample `pt` (relative to the origin, with 1 as its third coordinate) is
    /// inside at `u`: in the first triangle (true) or the second (false), with the sum of
    /// that triangle's edge values.
    #[inline]
    pub(super) fn inside(&self, pt: Vec3, u: f32) -> Option<(bool, f32)> {
        let at = |c: &[Vec4; 3]| c[0] + u * (c[1] + u * c[2]);
        let e = at(&self.x) * pt.x + at(&self.y) * pt.y + at(&self.one);
        let [eab, ebd, edc, eca] = e.to_array();
        let c = &self.diagonal;
        let ead = (c[0] + u * (c[1] + u * c[2])).dot(pt);
        let same = |x: f32, y: f32, z: f32| {
            (x >= 0.0 && y >= 0.0 && z >= 0.0) || (x <= 0.0 && y <= 0.0 && z <= 0.0)
        };
        if same(eab, ebd, -ead) {
            Some((true, eab + ebd - ead))
        } else if same(ead, edc, eca) {
            Some((false, ead + edc + eca))
        } else {
            None
        }
    }

    /// Under perspective, the depth of the triangle's point seen at the sample, from the
    /// same edge values: with homogeneous corners h, the point of triangle (i, j, k) has
    /// depth det[hi hj hk] over the sum of its three edge functions (Cramer's rule on
    /// h c = p, whose weights c sum to 1 / depth). None when the ratio lost its precision
    /// (a sliver seen edge-on, or very near the eye): a plane point's depth lies within
    /// its corners'.
    #[inline]
    pub(super) fn depth(&self, u: f32, in_first: bool, sum: f32) -> Option<f32> {
        let (a, b) = (&self.a, &self.b);
        let h = |c: usize| a[c] + u * (b[c] - a[c]);
        let det = if in_first {
            h(0).dot(h(1).cross(h(3)))
        } else {
            h(0).dot(h(3).cross(h(2)))
        };
        let zs = [h(0).z, h(1).z, h(2).z, h(3).z];
        let lo = zs.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = zs.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let slack = 1e-3 * hi.abs().max(1e-6);
        Some(det / sum)
            .filter(|z| z.is_finite() && *z > 0.0 && *z >= lo - slack && *z <= hi + slack)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// Against the edge functions made the direct way, by lerping the corners to u and
    /// crossing them: the same inside/outside answer and sum, to rounding.
    #[test]
    fn quadratic_edges_agree_with_lerped_corners() {
        let mut rng = Rng::new(11);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut agree, mut inside) = (0, 0);
        for _ in 0..4000 {
            let corner = |r: &mut dyn FnMut() -> f32, z: f32| Vec3::new(r() * z, r() * z, z);
            let (za, zb) = (2.0 + r(), 2.0 + r());
            let a = [0, 1, 2, 3].map(|_| corner(&mut r, za));
            let b = [0, 1, 2, 3].map(|_| corner(&mut r, zb));
            let (u, pt) = (0.5 + 0.5 * r(), Vec3::new(0.5 * r(), 0.5 * r(), 1.0));
            let seg = SegmentEdges::new(&a, &b);
            let h: Vec<Vec3> = (0..4).map(|c| a[c].lerp(b[c], u)).collect();
            let e = |p: usize, q: usize| h[p].cross(h[q]).dot(pt);
            let (eab, ebd, edc, eca, ead) = (e(0, 1), e(1, 3), e(3, 2), e(2, 0), e(0, 3));
            let scale = h.iter().map(|v| v.length_squared()).fold(0.0f32, f32::max);
            let tol = 1e-4 * scale;
            let clear = |v: [f32; 3]| v.iter().all(|x| x.abs() > tol);
            // Cases within rounding of an edge are skipped: either answer is right.
            if !clear([eab, ebd, ead]) || !clear([ead, edc, eca]) {
                continue;
            }
            let want = if (eab > 0.0) == (ebd > 0.0) && (ebd > 0.0) == (ead < 0.0) {
                Some((true, eab + ebd - ead))
            } else if (ead > 0.0) == (edc > 0.0) && (edc > 0.0) == (eca > 0.0) {
                Some((false, ead + edc + eca))
            } else {
                None
            };
            let got = seg.inside(pt, u);
            assert_eq!(got.map(|g| g.0), want.map(|w| w.0), "u {u} pt {pt}");
            if let (Some(g), Some(w)) = (got, want) {
                assert!((g.1 - w.1).abs() <= 10.0 * tol, "{} vs {}", g.1, w.1);
                inside += 1;
            }
            agree += 1;
        }
        assert!(agree > 3000 && inside > 300, "{agree} {inside}");
    }
}
