//! A moving micropolygon's edge functions within one key segment, evaluated at a
//! sample's segment parameter from its corners lerped there, four corners to a vector.

use glam::{Vec3, Vec4, Vec4Swizzles};

/// A moving micropolygon's homogeneous corners within one key segment (relative to its
/// origin), corner c in lane c: at the segment's first key and their change over it.
/// Homogeneous raster coordinates are linear in camera space, so within a segment a
/// corner's homogeneous position is the lerp of its keys', and an edge function at a
/// sample is a cross product of two lerped corners, dotted with the sample.
///
/// A micropolygon meets few samples in each bucket (about five on spheres400-moving), so
/// lerping the corners per sample costs less than setting up quadratics in u per visit.
pub(super) struct SegmentEdges {
    x: Vec4,
    y: Vec4,
    z: Vec4,
    dx: Vec4,
    dy: Vec4,
    dz: Vec4,
}

/// A sample inside a micropolygon: which of its triangles a b d (`first`) or a d c holds
/// it, and what its Cramer depth needs.
pub(super) struct Inside {
    pub(super) first: bool,
    /// The sum of that triangle's edge values, the determinant of its three corners and
    /// the smallest and largest corner depth.
    sum: f32,
    det: f32,
    z_lo: f32,
    z_hi: f32,
}

impl SegmentEdges {
    pub(super) fn new(a: &[Vec3; 4], b: &[Vec3; 4]) -> SegmentEdges {
        let lanes = |v: &[Vec3; 4]| {
            let f = |f: fn(&Vec3) -> f32| Vec4::new(f(&v[0]), f(&v[1]), f(&v[2]), f(&v[3]));
            [f(|p| p.x), f(|p| p.y), f(|p| p.z)]
        };
        SegmentEdges::from_lanes(lanes(a), lanes(b))
    }

    /// From the corners' x, y and depth, a corner a lane, at the segment's two keys.
    #[inline]
    pub(super) fn from_lanes([x, y, z]: [Vec4; 3], [x1, y1, z1]: [Vec4; 3]) -> SegmentEdges {
        SegmentEdges {
            x,
            y,
            z,
            dx: x1 - x,
            dy: y1 - y,
            dz: z1 - z,
        }
    }

    /// The homogeneous corners at `u`, x, y and depth lanes.
    #[inline]
    fn corners_at(&self, u: f32) -> (Vec4, Vec4, Vec4) {
        (
            self.x + u * self.dx,
            self.y + u * self.dy,
            self.z + u * self.dz,
        )
    }

    /// Of four samples at relative positions `xs`, `ys` and segment parameters `us`, the
    /// lanes (a bit each) inside the corners' box projected at each one's own time, or
    /// with a corner within `eye_eps` of the eye then, where no box bounds them. Each box
    /// is grown as `raster_corner_box` grows boxes, to cover the edge test's rounding.
    #[inline]
    pub(super) fn inside_boxes_at(&self, xs: Vec4, ys: Vec4, us: Vec4, eye_eps: f32) -> u32 {
        let (mut x0, mut x1) = (Vec4::INFINITY, Vec4::NEG_INFINITY);
        let (mut y0, mut y1) = (Vec4::INFINITY, Vec4::NEG_INFINITY);
        let mut near = Vec4::INFINITY;
        for c in 0..4 {
            let hz = Vec4::splat(self.z[c]) + us * self.dz[c];
            near = near.min(hz);
            let iz = hz.recip();
            let px = (Vec4::splat(self.x[c]) + us * self.dx[c]) * iz;
            let py = (Vec4::splat(self.y[c]) + us * self.dy[c]) * iz;
            (x0, x1, y0, y1) = (x0.min(px), x1.max(px), y0.min(py), y1.max(py));
        }
        let reach = x0.abs().max(x1.abs()).max(y0.abs().max(y1.abs()));
        let g = Vec4::splat(1e-4) * (x1 - x0).max(y1 - y0).max(Vec4::ONE)
            + Vec4::splat(crate::reyes::grid::lean_boxes::ROUNDING_PER_PIXEL) * reach;
        let boxed = xs.cmpge(x0 - g) & xs.cmple(x1 + g) & ys.cmpge(y0 - g) & ys.cmple(y1 + g);
        (boxed | near.cmple(Vec4::splat(eye_eps))).bitmask()
    }

    /// Whether sample `pt` (relative to the origin, with 1 as its third coordinate) is
    /// inside at `u`. The outer edges ab, bd, dc and ca are the cross products of the
    /// lanes taken in the orders a b d c and b d c a; the diagonal ad is shared by both
    /// triangles.
    #[inline]
    pub(super) fn inside(&self, pt: Vec3, u: f32) -> Option<Inside> {
        let (hx, hy, hz) = self.corners_at(u);
        let (px, py, pz) = (hx.xywz(), hy.xywz(), hz.xywz());
        let (qx, qy, qz) = (hx.ywzx(), hy.ywzx(), hz.ywzx());
        let cx = py * qz - qy * pz;
        let cy = pz * qx - qz * px;
        let cz = px * qy - qx * py;
        let outer = cx * pt.x + cy * pt.y + cz;
        let [eab, ebd, edc, eca] = outer.to_array();
        let corner = |c: usize| Vec3::new(hx[c], hy[c], hz[c]);
        let (h0, h3) = (corner(0), corner(3));
        let ead = h0.cross(h3).dot(pt);
        // Sign bits, lanes ab bd dc ca then ad: whether a triangle's three edge values
        // share a sign is worked out without a branch per comparison, as whether a
        // sample is inside is close to a coin toss.
        let ge = outer.cmpge(Vec4::ZERO).bitmask() | u32::from(ead >= 0.0) << 4;
        let le = outer.cmple(Vec4::ZERO).bitmask() | u32::from(ead <= 0.0) << 4;
        // a b d: ab and bd with the diagonal reversed; a d c: ad, dc and ca.
        let first = (ge & 3 == 3) & (le & 16 != 0) | (le & 3 == 3) & (ge & 16 != 0);
        let second = (ge & 28 == 28) | (le & 28 == 28);
        // The triangles' determinants: h0 . (h1 x h3) is h0 against edge bd's cross
        // product (lane 1), and h0 . (h3 x h2) against edge dc's (lane 2).
        let det = |lane: usize| h0.x * cx[lane] + h0.y * cy[lane] + h0.z * cz[lane];
        if !(first | second) {
            return None;
        }
        // Both triangles' sums and determinants are cheap: choosing between them keeps
        // the choice of triangle off the branch predictor too.
        let (sum, det) = if first {
            (eab + ebd - ead, det(1))
        } else {
            (ead + edc + eca, det(2))
        };
        Some(Inside {
            first,
            sum,
            det,
            z_lo: hz.min_element(),
            z_hi: hz.max_element(),
        })
    }
}

impl SegmentEdges {
    /// `inside` and `Inside::depth` for four samples at once, a sample a lane, at relative
    /// positions `xs`, `ys` and segment parameters `us`: the lanes inside (a bit each), the
    /// lanes whose Cramer depth kept its precision, and those depths. Each lane is worked
    /// out with the same operations in the same order as `inside` and `depth` would, so
    /// gives the same answer; a lane inside without a depth goes to the slow path.
    #[inline]
    pub(super) fn depths4(&self, xs: Vec4, ys: Vec4, us: Vec4) -> (u32, u32, Vec4) {
        let corner = |c: usize| {
            (
                Vec4::splat(self.x[c]) + us * self.dx[c],
                Vec4::splat(self.y[c]) + us * self.dy[c],
                Vec4::splat(self.z[c]) + us * self.dz[c],
            )
        };
        let h = [corner(0), corner(1), corner(2), corner(3)];
        // Edge p q's cross product of homogeneous corners, as `inside` takes it.
        let cross = |p: usize, q: usize| {
            let ((px, py, pz), (qx, qy, qz)) = (h[p], h[q]);
            (py * qz - qy * pz, pz * qx - qz * px, px * qy - qx * py)
        };
        let value = |(cx, cy, cz): (Vec4, Vec4, Vec4)| cx * xs + cy * ys + cz;
        let (ab, bd, dc, ca, ad) = (
            cross(0, 1),
            cross(1, 3),
            cross(3, 2),
            cross(2, 0),
            cross(0, 3),
        );
        let (eab, ebd, edc, eca, ead) = (value(ab), value(bd), value(dc), value(ca), value(ad));
        let ge = |e: Vec4| e.cmpge(Vec4::ZERO);
        let le = |e: Vec4| e.cmple(Vec4::ZERO);
        let first = (ge(eab) & ge(ebd) & le(ead)) | (le(eab) & le(ebd) & ge(ead));
        let second = (ge(ead) & ge(edc) & ge(eca)) | (le(ead) & le(edc) & le(eca));
        let (h0x, h0y, h0z) = h[0];
        let det = |(cx, cy, cz): (Vec4, Vec4, Vec4)| h0x * cx + h0y * cy + h0z * cz;
        let sum = Vec4::select(first, eab + ebd - ead, ead + edc + eca);
        let det = Vec4::select(first, det(bd), det(dc));
        let (z_lo, z_hi) = (
            h[0].2.min(h[1].2).min(h[2].2).min(h[3].2),
            h[0].2.max(h[1].2).max(h[2].2).max(h[3].2),
        );
        let slack = Vec4::splat(1e-3) * z_hi.abs().max(Vec4::splat(1e-6));
        let z = det / sum;
        let ok = z.is_finite_mask()
            & z.cmpgt(Vec4::ZERO)
            & z.cmpge(z_lo - slack)
            & z.cmple(z_hi + slack);
        ((first | second).bitmask(), ok.bitmask(), z)
    }
}

impl Inside {
    /// Under perspective, the depth of the triangle's point seen at the sample: with
    /// homogeneous corners h, the point of triangle (i, j, k) has depth det[hi hj hk]
    /// over the sum of its three edge functions (Cramer's rule on h c = p, whose weights
    /// c sum to 1 / depth). None when the ratio lost its precision (a sliver seen
    /// edge-on, or very near the eye): a plane point's depth lies within its corners'.
    #[inline]
    pub(super) fn depth(&self) -> Option<f32> {
        let slack = 1e-3 * self.z_hi.abs().max(1e-6);
        Some(self.det / self.sum).filter(|z| {
            z.is_finite() && *z > 0.0 && *z >= self.z_lo - slack && *z <= self.z_hi + slack
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// Four samples tested at once get, lane by lane, exactly what one at a time gets:
    /// inside or not, and the same depth bits where the depth kept its precision. On
    /// random micropolygons changing depth, some of them slivers and some folded, with
    /// samples spread over and around them.
    #[test]
    fn four_lanes_agree_with_one_sample_at_a_time() {
        let mut rng = Rng::new(23);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut inside, mut fast, mut slow) = (0, 0, 0);
        for case in 0..2000 {
            let z = 1.0 + 20.0 * r().abs();
            let z1 = z * (1.0 + 0.5 * r());
            let shift = [2.0 * r(), 2.0 * r()];
            // Every fifth one flattened onto the line y = 0, where its samples lie too: its
            // edge values there are all zero, and its depth is the slow path's.
            let flat = case % 5 == 0;
            let (squash, jitter) = if flat { (0.0, 0.0) } else { (1.0, 0.3) };
            let mut corner = |z: f32, at: [f32; 2]| {
                let z = z * (1.0 + 0.05 * r());
                let (x, y) = (at[0] + 0.3 * r(), at[1] * squash + jitter * r());
                Vec3::new(x * z, y * z, z)
            };
            // A folded quad where d and c swap sides.
            let fold = if case % 7 == 0 { -1.0 } else { 1.0 };
            let at = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [fold, 1.0]];
            let a = at.map(|p| corner(z, p));
            let b = at.map(|p| corner(z1, [p[0] + shift[0], p[1] + shift[1]]));
            let seg = SegmentEdges::new(&a, &b);
            let xs = Vec4::new(r(), r(), r(), r()) * 0.8 + Vec4::splat(0.5);
            let ys = Vec4::new(r(), r(), r(), r()) * 0.8 + Vec4::splat(0.5);
            let ys = if flat { Vec4::ZERO } else { ys };
            let us = Vec4::new(r().abs(), r().abs(), r().abs(), r().abs());
            let (lanes_in, lanes_fast, zs) = seg.depths4(xs, ys, us);
            for l in 0..4 {
                let one = seg.inside(Vec3::new(xs[l], ys[l], 1.0), us[l]);
                assert_eq!(
                    lanes_in & (1 << l) != 0,
                    one.is_some(),
                    "case {case} lane {l}"
                );
                let Some(hit) = one else { continue };
                inside += 1;
                match hit.depth() {
                    Some(z) => {
                        fast += 1;
                        assert!(lanes_fast & (1 << l) != 0, "case {case} lane {l}");
                        assert_eq!(zs[l].to_bits(), z.to_bits(), "case {case} lane {l}");
                    }
                    None => {
                        slow += 1;
                        assert_eq!(lanes_fast & (1 << l), 0, "case {case} lane {l}");
                    }
                }
            }
        }
        // Both depth outcomes occur, so both branches were compared.
        assert!(
            inside > 1000 && fast > 500 && slow > 0,
            "{inside} {fast} {slow}"
        );
    }

    /// Every sample the edge test calls inside is kept by the box at its own time, and
    /// samples clear of the projected corners are not, for corners that change depth by
    /// up to ten times over the segment (a surface rushing at the eye).
    #[test]
    fn boxes_at_sample_times_hold_every_inside_sample_and_drop_far_ones() {
        let mut rng = Rng::new(5);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        let (mut inside, mut dropped, mut far) = (0, 0, 0);
        for _ in 0..3000 {
            let (za, zb) = (1.0 + r().abs() * 9.0, 0.1 + r().abs());
            let mut corner = |z: f32, at: [f32; 2]| {
                let z = z * (1.0 + 0.1 * r());
                Vec3::new((at[0] + r()) * z, (at[1] + r()) * z, z)
            };
            let at = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]];
            let a = at.map(|p| corner(za, p));
            let b = at.map(|p| corner(zb, [p[0] * 4.0, p[1] * 4.0]));
            let seg = SegmentEdges::new(&a, &b);
            let us = Vec4::new(r().abs(), r().abs(), r().abs(), r().abs());
            let (xs, ys) = (
                Vec4::new(r(), r(), r(), r()) * 6.0 + Vec4::splat(2.0),
                Vec4::new(r(), r(), r(), r()) * 6.0 + Vec4::splat(2.0),
            );
            let kept = seg.inside_boxes_at(xs, ys, us, 1e-6);
            for lane in 0..4 {
                let (u, x, y) = (us[lane], xs[lane], ys[lane]);
                let kept = kept & (1 << lane) != 0;
                if seg.inside(Vec3::new(x, y, 1.0), u).is_some() {
                    inside += 1;
                    assert!(kept, "inside at ({x}, {y}), u {u}, dropped by its box");
                }
                // Clear of every projected corner's box by a pixel on some side.
                let p: Vec<[f32; 2]> = (0..4)
                    .map(|c| {
                        let h = a[c].lerp(b[c], u);
                        [h.x / h.z, h.y / h.z]
                    })
                    .collect();
                let clear = p.iter().all(|q| q[0] < x - 1.0)
                    || p.iter().all(|q| q[0] > x + 1.0)
                    || p.iter().all(|q| q[1] < y - 1.0)
                    || p.iter().all(|q| q[1] > y + 1.0);
                if clear {
                    far += 1;
                    dropped += usize::from(!kept);
                }
            }
        }
        assert!(inside > 500 && far > 2000, "{inside} inside, {far} far");
        assert_eq!(dropped, far, "every sample clear of the corners is dropped");

        // A corner passing behind the eye: no box bounds the samples once it is there.
        let a = [0.0f32, 1.0, 2.0, 3.0].map(|x| Vec3::new(x, x, 1.0));
        let mut b = a;
        b[0].z = -1.0;
        let seg = SegmentEdges::new(&a, &b);
        let (us, far) = (Vec4::new(0.1, 0.9, 0.2, 0.8), Vec4::splat(100.0));
        assert_eq!(seg.inside_boxes_at(far, far, us, 1e-3), 0b1010);
    }

    /// Against edge functions made one corner at a time from the lerped corners, in
    /// double precision: the same inside/outside answer, and the depth where the ray
    /// through the sample meets the plane of the triangle that holds it.
    #[test]
    fn edges_and_depth_agree_with_a_double_precision_plane() {
        let mut rng = Rng::new(11);
        let mut r = || rng.next_f32() as f64 * 2.0 - 1.0;
        let (mut decided, mut inside) = (0, 0);
        for _ in 0..4000 {
            // Corners near depth 2 at each key, as raster position times depth.
            let (za, zb) = (2.0 + r(), 2.0 + r());
            let mut corner = |z: f64| {
                let z = z + 0.2 * r();
                glam::DVec3::new(r() * z, r() * z, z)
            };
            let a = [0, 1, 2, 3].map(|_| corner(za));
            let b = [0, 1, 2, 3].map(|_| corner(zb));
            let (u, pt) = (0.5 + 0.5 * r(), glam::DVec3::new(0.5 * r(), 0.5 * r(), 1.0));
            let h: Vec<glam::DVec3> = (0..4).map(|c| a[c].lerp(b[c], u)).collect();
            let e = |p: usize, q: usize| h[p].cross(h[q]).dot(pt);
            let (eab, ebd, edc, eca, ead) = (e(0, 1), e(1, 3), e(3, 2), e(2, 0), e(0, 3));
            // Cases within rounding of an edge are skipped: either answer is right.
            if [eab, ebd, edc, eca, ead].iter().any(|v| v.abs() < 1e-3) {
                continue;
            }
            let want = if (eab > 0.0) == (ebd > 0.0) && (ebd > 0.0) == (ead < 0.0) {
                Some((true, [0, 1, 3]))
            } else if (ead > 0.0) == (edc > 0.0) && (edc > 0.0) == (eca > 0.0) {
                Some((false, [0, 3, 2]))
            } else {
                None
            };
            let f = |v: &[glam::DVec3; 4]| v.map(|p| p.as_vec3());
            let got = SegmentEdges::new(&f(&a), &f(&b)).inside(pt.as_vec3(), u as f32);
            assert_eq!(
                got.as_ref().map(|g| g.first),
                want.map(|w| w.0),
                "u {u} pt {pt}"
            );
            decided += 1;
            let (Some(g), Some((_, [i, j, k]))) = (got, want) else {
                continue;
            };
            let n = (h[j] - h[i]).cross(h[k] - h[i]);
            let plane = n.dot(h[i]) / n.dot(pt);
            if let Some(z) = g.depth() {
                assert!((z as f64 - plane).abs() < 1e-3 * plane, "{z} vs {plane}");
                inside += 1;
            }
        }
        assert!(decided > 3000 && inside > 300, "{decided} {inside}");
    }
}
