//! The seven RenderMan quadrics as surfaces of revolution over a `(u, v)` range.
//! Bounds are exact boxes of the annular sector each piece sweeps, so split children are
//! bounded as tightly as the renderer's own bounds and never by a rotated box.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::Arc;

use glam::{DMat4, DVec3};
use smallvec::{SmallVec, smallvec};

use super::{Aabb, CornerVars, Diced, Dir, Surface, UvRange, mix};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Sphere {
        r: f64,
        zmin: f64,
        zmax: f64,
        thetamax: f64,
    },
    Cylinder {
        r: f64,
        zmin: f64,
        zmax: f64,
        thetamax: f64,
    },
    Cone {
        h: f64,
        r: f64,
        thetamax: f64,
    },
    Disk {
        h: f64,
        r: f64,
        thetamax: f64,
    },
    Paraboloid {
        rmax: f64,
        zmin: f64,
        zmax: f64,
        thetamax: f64,
    },
    Hyperboloid {
        p1: DVec3,
        p2: DVec3,
        thetamax: f64,
    },
    Torus {
        rmaj: f64,
        rmin: f64,
        phimin: f64,
        phimax: f64,
        thetamax: f64,
    },
}

impl Shape {
    /// The sweep angle in radians.
    pub fn thetamax(&self) -> f64 {
        let deg = match *self {
            Shape::Sphere { thetamax, .. }
            | Shape::Cylinder { thetamax, .. }
            | Shape::Cone { thetamax, .. }
            | Shape::Disk { thetamax, .. }
            | Shape::Paraboloid { thetamax, .. }
            | Shape::Hyperboloid { thetamax, .. }
            | Shape::Torus { thetamax, .. } => thetamax,
        };
        deg.to_radians()
    }

    fn sphere_phi(r: f64, z: f64) -> f64 {
        if r == 0.0 {
            0.0
        } else {
            (z / r).clamp(-1.0, 1.0).asin()
        }
    }

    /// Profile at `v`: radius from the axis, height, and their v-derivatives (up to a
    /// positive factor). Not used for the hyperboloid.
    fn profile(&self, v: f64) -> (f64, f64, f64, f64) {
        match *self {
            Shape::Sphere { r, zmin, zmax, .. } => {
                let (a, b) = (Self::sphere_phi(r, zmin), Self::sphere_phi(r, zmax));
                let phi = mix(a, b, v);
                let d = b - a;
                (
                    r * phi.cos(),
                    r * phi.sin(),
                    -r * phi.sin() * d,
                    r * phi.cos() * d,
                )
            }
            Shape::Cylinder { r, zmin, zmax, .. } => (r, mix(zmin, zmax, v), 0.0, zmax - zmin),
            Shape::Cone { h, r, .. } => ((1.0 - v) * r, v * h, -r, h),
            Shape::Disk { h, r, .. } => ((1.0 - v) * r, h, -r, 0.0),
            Shape::Paraboloid {
                rmax, zmin, zmax, ..
            } => {
                let z = mix(zmin, zmax, v);
                let q = if zmax != 0.0 {
                    (z / zmax).max(0.0)
                } else {
                    0.0
                };
                let rho = rmax * q.sqrt();
                // d(rho)/dz = rho / (2z) is infinite at the apex; scale the pair by
                // 2 sqrt(z zmax) / rmax so the normal stays finite there.
                let dz = zmax - zmin;
                let s = if rmax != 0.0 {
                    2.0 * (z * zmax).abs().sqrt() / rmax.abs()
                } else {
                    1.0
                };
                (rho, z, dz.signum() * rmax.signum(), s * dz.signum())
            }
            Shape::Torus {
                rmaj,
                rmin,
                phimin,
                phimax,
                ..
            } => {
                let (a, b) = (phimin.to_radians(), phimax.to_radians());
                let phi = mix(a, b, v);
                let d = b - a;
                (
                    rmaj + rmin * phi.cos(),
                    rmin * phi.sin(),
                    -rmin * phi.sin() * d,
                    rmin * phi.cos() * d,
                )
            }
            Shape::Hyperboloid { .. } => (0.0, 0.0, 0.0, 0.0),
        }
    }

    /// The sign of the profile radius away from the axis, which fixes the normal's side.
    fn rho_sign(&self) -> f64 {
        let s = match *self {
            Shape::Sphere { r, .. }
            | Shape::Cylinder { r, .. }
            | Shape::Cone { r, .. }
            | Shape::Disk { r, .. } => r,
            Shape::Paraboloid { rmax, .. } => rmax,
            Shape::Torus {
                rmaj,
                rmin,
                phimin,
                phimax,
                ..
            } => rmaj + rmin * (0.5 * (phimin + phimax)).to_radians().cos(),
            Shape::Hyperboloid { .. } => 1.0,
        };
        if s < 0.0 { -1.0 } else { 1.0 }
    }

    /// Ranges over `v in [v0, v1]`: (rho_min, rho_max, z_min, z_max, angle offset min, max).
    fn ranges(&self, v0: f64, v1: f64) -> [f64; 6] {
        let sorted = |a: f64, b: f64| (a.min(b), a.max(b));
        match *self {
            // A sphere's profile is a torus's with no major radius.
            Shape::Sphere { r, zmin, zmax, .. } => {
                let (a, b) = (Self::sphere_phi(r, zmin), Self::sphere_phi(r, zmax));
                circle_profile_ranges(0.0, r, mix(a, b, v0), mix(a, b, v1))
            }
            Shape::Torus {
                rmaj,
                rmin,
                phimin,
                phimax,
                ..
            } => {
                let (a, b) = (phimin.to_radians(), phimax.to_radians());
                circle_profile_ranges(rmaj, rmin, mix(a, b, v0), mix(a, b, v1))
            }
            Shape::Hyperboloid { p1, p2, .. } => {
                let q0 = p1.lerp(p2, v0);
                let q1 = p1.lerp(p2, v1);
                let d = q1 - q0;
                let dd = d.x * d.x + d.y * d.y;
                let t = if dd > 0.0 {
                    (-(q0.x * d.x + q0.y * d.y) / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let closest = q0 + d * t;
                let rmin = (closest.x * closest.x + closest.y * closest.y).sqrt();
                let rmax = (q0.x * q0.x + q0.y * q0.y)
                    .sqrt()
                    .max((q1.x * q1.x + q1.y * q1.y).sqrt());
                let a0 = q0.y.atan2(q0.x);
                let mut da = q1.y.atan2(q1.x) - a0;
                if da > PI {
                    da -= TAU;
                } else if da < -PI {
                    da += TAU;
                }
                let (z0, z1) = sorted(q0.z, q1.z);
                let (o0, o1) = sorted(a0, a0 + da);
                [rmin, rmax, z0, z1, o0, o1]
            }
            _ => {
                let (ra, za, ..) = self.profile(v0);
                let (rb, zb, ..) = self.profile(v1);
                let (r0, r1) = sorted(ra, rb);
                let (z0, z1) = sorted(za, zb);
                [r0, r1, z0, z1, 0.0, 0.0]
            }
        }
    }

    fn blend(&self, o: &Shape, t: f64) -> Shape {
        use Shape::*;
        let m = |a: f64, b: f64| mix(a, b, t);
        match (*self, *o) {
            (
                Sphere {
                    r,
                    zmin,
                    zmax,
                    thetamax,
                },
                Sphere {
                    r: r2,
                    zmin: a2,
                    zmax: b2,
                    thetamax: t2,
                },
            ) => Sphere {
                r: m(r, r2),
                zmin: m(zmin, a2),
                zmax: m(zmax, b2),
                thetamax: m(thetamax, t2),
            },
            (
                Cylinder {
                    r,
                    zmin,
                    zmax,
                    thetamax,
                },
                Cylinder {
                    r: r2,
                    zmin: a2,
                    zmax: b2,
                    thetamax: t2,
                },
            ) => Cylinder {
                r: m(r, r2),
                zmin: m(zmin, a2),
                zmax: m(zmax, b2),
                thetamax: m(thetamax, t2),
            },
            (
                Cone { h, r, thetamax },
                Cone {
                    h: h2,
                    r: r2,
                    thetamax: t2,
                },
            ) => Cone {
                h: m(h, h2),
                r: m(r, r2),
                thetamax: m(thetamax, t2),
            },
            (
                Disk { h, r, thetamax },
                Disk {
                    h: h2,
                    r: r2,
                    thetamax: t2,
                },
            ) => Disk {
                h: m(h, h2),
                r: m(r, r2),
                thetamax: m(thetamax, t2),
            },
            (
                Paraboloid {
                    rmax,
                    zmin,
                    zmax,
                    thetamax,
                },
                Paraboloid {
                    rmax: r2,
                    zmin: a2,
                    zmax: b2,
                    thetamax: t2,
                },
            ) => Paraboloid {
                rmax: m(rmax, r2),
                zmin: m(zmin, a2),
                zmax: m(zmax, b2),
                thetamax: m(thetamax, t2),
            },
            (
                Hyperboloid { p1, p2, thetamax },
                Hyperboloid {
                    p1: q1,
                    p2: q2,
                    thetamax: t2,
                },
            ) => Hyperboloid {
                p1: p1.lerp(q1, t),
                p2: p2.lerp(q2, t),
                thetamax: m(thetamax, t2),
            },
            (
                Torus {
                    rmaj,
                    rmin,
                    phimin,
                    phimax,
                    thetamax,
                },
                Torus {
                    rmaj: a,
                    rmin: b,
                    phimin: c,
                    phimax: d,
                    thetamax: e,
                },
            ) => Torus {
                rmaj: m(rmaj, a),
                rmin: m(rmin, b),
                phimin: m(phimin, c),
                phimax: m(phimax, d),
                thetamax: m(thetamax, e),
            },
            _ => *self,
        }
    }
}

impl crate::motion::Lerp for Shape {
    fn lerp(&self, other: &Self, t: f64) -> Self {
        self.blend(other, t)
    }
}

/// Ranges of a circular profile `(rmaj + rmin cos phi, rmin sin phi)` for phi between
/// `pa` and `pb`, as [rho_min, rho_max, z_min, z_max, 0, 0].
fn circle_profile_ranges(rmaj: f64, rmin: f64, pa: f64, pb: f64) -> [f64; 6] {
    let sorted = |a: f64, b: f64| (a.min(b), a.max(b));
    let (p0, p1) = sorted(pa, pb);
    let (c0, c1) = cos_range(p0, p1);
    let (s0, s1) = sin_range(p0, p1);
    let (r0, r1) = sorted(rmaj + rmin * c0, rmaj + rmin * c1);
    let (z0, z1) = sorted(rmin * s0, rmin * s1);
    [r0, r1, z0, z1, 0.0, 0.0]
}

/// Range of cos over an angle interval (radians, lo <= hi).
pub fn cos_range(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo >= TAU {
        return (-1.0, 1.0);
    }
    let (a, b) = (lo.cos(), hi.cos());
    let mut mn = a.min(b);
    let mut mx = a.max(b);
    // Extremes of cos sit at multiples of pi.
    let k0 = (lo / PI).ceil() as i64;
    let k1 = (hi / PI).floor() as i64;
    for k in k0..=k1.min(k0 + 3) {
        if k.rem_euclid(2) == 0 {
            mx = 1.0
        } else {
            mn = -1.0
        }
    }
    (mn, mx)
}

/// Range of sin over an angle interval (radians, lo <= hi).
pub fn sin_range(lo: f64, hi: f64) -> (f64, f64) {
    cos_range(lo - FRAC_PI_2, hi - FRAC_PI_2)
}

/// Box of the planar sector `{rho (cos a, sin a)}` for rho in `[r0, r1]`, a in `[a0, a1]`.
fn sector_xy(r0: f64, r1: f64, a0: f64, a1: f64) -> (f64, f64, f64, f64) {
    if r0 < 0.0 || a1 - a0 >= TAU {
        let r = r0.abs().max(r1.abs());
        return (-r, r, -r, r);
    }
    let (c0, c1) = cos_range(a0, a1);
    let (s0, s1) = sin_range(a0, a1);
    // x = rho cos a: extremes are at rho extremes times cos extremes.
    let xs = [r0 * c0, r0 * c1, r1 * c0, r1 * c1];
    let ys = [r0 * s0, r0 * s1, r1 * s0, r1 * s1];
    let mnx = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let mxx = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mny = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let mxy = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mnx, mxx, mny, mxy)
}

/// Per camera axis: the half-extents of a unit circle in the object xy plane, and of a
/// unit ball, under the linear part of `m`.
fn circle_and_ball_extents(m: &DMat4) -> (DVec3, DVec3) {
    let (a, b, c) = (
        m.x_axis.truncate(),
        m.y_axis.truncate(),
        m.z_axis.truncate(),
    );
    let circle = (a * a + b * b).map(f64::sqrt);
    let ball = (a * a + b * b + c * c).map(f64::sqrt);
    (circle, ball)
}

/// The bound under `m` of every circle about the z axis with radius at most `rho` and
/// height between `z0` and `z1`.
fn circles_bound(m: &DMat4, z0: f64, z1: f64, rho: f64) -> Aabb {
    let (circle, _) = circle_and_ball_extents(m);
    let (c0, c1) = (
        m.transform_point3(DVec3::new(0.0, 0.0, z0)),
        m.transform_point3(DVec3::new(0.0, 0.0, z1)),
    );
    let h = circle * rho.abs();
    Aabb::new(c0.min(c1) - h, c0.max(c1) + h)
}

/// The exact bound under `m` of a full turn of a profile whose radius is convex and whose
/// height is linear along the profile (cylinder, cone, disk, hyperboloid): it is the bound
/// of the two end circles, since along any axis the circle's extent is the centre (linear)
/// plus or minus the radius times a constant.
fn end_circles_bound(m: &DMat4, (ra, za): (f64, f64), (rb, zb): (f64, f64)) -> Aabb {
    circles_bound(m, za, za, ra).union(&circles_bound(m, zb, zb, rb))
}

/// A quadric, or a parametric piece of one, with its deformation keys.
#[derive(Clone, Debug)]
pub struct Quadric {
    pub keys: SmallVec<[Shape; 1]>,
    pub times: SmallVec<[f64; 2]>,
    pub u: (f64, f64),
    pub v: (f64, f64),
    pub vars: CornerVars,
}

impl Quadric {
    pub fn new(shape: Shape, vars: CornerVars) -> Self {
        Quadric {
            keys: smallvec![shape],
            times: SmallVec::new(),
            u: (0.0, 1.0),
            v: (0.0, 1.0),
            vars,
        }
    }

    pub fn with_motion(
        keys: SmallVec<[Shape; 1]>,
        times: SmallVec<[f64; 2]>,
        vars: CornerVars,
    ) -> Self {
        Quadric {
            keys,
            times,
            u: (0.0, 1.0),
            v: (0.0, 1.0),
            vars,
        }
    }

    fn key_bound(&self, s: &Shape) -> Aabb {
        let th = s.thetamax();
        let [r0, r1, z0, z1, o0, o1] = s.ranges(self.v.0, self.v.1);
        let (ta, tb) = (self.u.0 * th, self.u.1 * th);
        let (a0, a1) = (ta.min(tb) + o0, ta.max(tb) + o1);
        let (x0, x1, y0, y1) = sector_xy(r0, r1, a0, a1);
        Aabb::new(DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1))
    }

    /// The parameter ranges to dice: edges shared with a split sibling (or a seam where
    /// the sweep closes on itself) reach half a micropolygon past the piece. Curved edges
    /// diced at different rates on the two sides would otherwise leave slivers between
    /// their chords for the background to show through.
    fn overlapped_ranges(&self, s: &Shape, nu: usize, nv: usize) -> ((f64, f64), (f64, f64)) {
        let closed_u = (s.thetamax().abs() - TAU).abs() < 1e-9;
        let closed_v = matches!(*s, Shape::Torus { phimin, phimax, .. } if ((phimax - phimin).abs() - 360.0).abs() < 1e-9);
        let grow = |r: (f64, f64), n: usize, closed: bool| {
            let e = 0.5 * (r.1 - r.0) / n as f64;
            let lo = if closed || r.0 > 0.0 { r.0 - e } else { r.0 };
            let hi = if closed || r.1 < 1.0 { r.1 + e } else { r.1 };
            (lo, hi)
        };
        (grow(self.u, nu, closed_u), grow(self.v, nv, closed_v))
    }

    /// The bound of a full turn (the piece spans all of u) under `m`, exact for every kind
    /// but a partial sphere, a partial torus and the paraboloid, which get the bound of all
    /// circles within their radius and height ranges.
    fn full_turn_bound(&self, s: &Shape, m: &DMat4) -> Option<Aabb> {
        let full = (s.thetamax().abs() - TAU).abs() < 1e-9 || s.thetamax().abs() > TAU;
        if !full || self.u != (0.0, 1.0) {
            return None;
        }
        let whole_v = self.v == (0.0, 1.0);
        let ball = |rmaj: f64, rmin: f64| {
            let (circle, ball) = circle_and_ball_extents(m);
            let c = m.transform_point3(DVec3::ZERO);
            let h = circle * rmaj.abs() + ball * rmin.abs();
            Aabb::new(c - h, c + h)
        };
        let ends = |q0: DVec3, q1: DVec3| {
            let rad = |q: DVec3| (q.x * q.x + q.y * q.y).sqrt();
            end_circles_bound(m, (rad(q0), q0.z), (rad(q1), q1.z))
        };
        let [_, rmax, z0, z1, ..] = s.ranges(self.v.0, self.v.1);
        let generic = circles_bound(m, z0, z1, rmax);
        Some(match *s {
            Shape::Sphere { r, zmin, zmax, .. }
                if whole_v && zmin <= -r.abs() && zmax >= r.abs() =>
            {
                ball(0.0, r)
            }
            Shape::Torus {
                rmaj,
                rmin,
                phimin,
                phimax,
                ..
            } if whole_v && (phimax - phimin).abs() >= 360.0 => ball(rmaj, rmin),
            Shape::Cylinder { .. } | Shape::Cone { .. } | Shape::Disk { .. } => {
                let (ra, za, ..) = s.profile(self.v.0);
                let (rb, zb, ..) = s.profile(self.v.1);
                end_circles_bound(m, (ra, za), (rb, zb))
            }
            Shape::Hyperboloid { p1, p2, .. } => ends(p1.lerp(p2, self.v.0), p1.lerp(p2, self.v.1)),
            _ => generic,
        })
    }

    fn piece(&self, u: (f64, f64), v: (f64, f64), rel: (f64, f64, f64, f64)) -> Arc<dyn Surface> {
        Arc::new(Quadric {
            keys: self.keys.clone(),
            times: self.times.clone(),
            u,
            v,
            vars: self.vars.sub(rel.0, rel.1, rel.2, rel.3),
        })
    }
}

/// The fewest micropolygons that span `angle` radians of a circle and keep most of the
/// shape's area: one per eighth of a turn (a whole turn as an octagon, 90% of the disk).
fn least_for_angle(angle: f64) -> u32 {
    (angle.abs() / std::f64::consts::FRAC_PI_4 - 1e-9)
        .ceil()
        .clamp(1.0, 8.0) as u32
}

impl Surface for Quadric {
    fn key_times(&self) -> &[f64] {
        &self.times
    }

    fn least_dice(&self) -> (u32, u32) {
        let shape = &self.keys[0];
        let u = least_for_angle((self.u.1 - self.u.0) * shape.thetamax());
        // Around v only the sphere's meridians and the torus's tube turn.
        let v_angle = match *shape {
            Shape::Sphere { r, zmin, zmax, .. } => {
                Shape::sphere_phi(r, zmax) - Shape::sphere_phi(r, zmin)
            }
            Shape::Torus { phimin, phimax, .. } => (phimax - phimin).to_radians(),
            _ => 0.0,
        };
        (u, least_for_angle((self.v.1 - self.v.0) * v_angle))
    }

    fn bounds(&self) -> SmallVec<[Aabb; 1]> {
        self.keys.iter().map(|s| self.key_bound(s)).collect()
    }

    fn split(&self, dir: Dir) -> Vec<Arc<dyn Surface>> {
        match dir {
            Dir::U => {
                let m = 0.5 * (self.u.0 + self.u.1);
                vec![
                    self.piece((self.u.0, m), self.v, (0.0, 0.5, 0.0, 1.0)),
                    self.piece((m, self.u.1), self.v, (0.5, 1.0, 0.0, 1.0)),
                ]
            }
            Dir::V => {
                let m = 0.5 * (self.v.0 + self.v.1);
                vec![
                    self.piece(self.u, (self.v.0, m), (0.0, 1.0, 0.0, 0.5)),
                    self.piece(self.u, (m, self.v.1), (0.0, 1.0, 0.5, 1.0)),
                ]
            }
        }
    }

    fn sub_range(&self, dir: Dir, t0: f64, t1: f64) -> Option<Arc<dyn Surface>> {
        Some(match dir {
            Dir::U => self.piece(
                (mix(self.u.0, self.u.1, t0), mix(self.u.0, self.u.1, t1)),
                self.v,
                (t0, t1, 0.0, 1.0),
            ),
            Dir::V => self.piece(
                self.u,
                (mix(self.v.0, self.v.1, t0), mix(self.v.0, self.v.1, t1)),
                (0.0, 1.0, t0, t1),
            ),
        })
    }

    fn bound_under(&self, key: usize, m: &DMat4) -> Option<Aabb> {
        // The circle extents hold for affine maps only.
        if m.row(3) != glam::DVec4::W {
            return None;
        }
        self.full_turn_bound(self.keys.get(key)?, m)
    }

    fn dice(&self, nu: usize, nv: usize) -> Diced {
        self.dice_over(nu, nv, true)
    }

    fn probe(&self, nu: usize, nv: usize) -> Diced {
        self.dice_over(nu, nv, false)
    }
}

impl Quadric {
    /// An `nu` x `nv` grid over the piece, reaching half a micropolygon past its shared
    /// edges when `overlap` is set (`overlapped_ranges`).
    fn dice_over(&self, nu: usize, nv: usize, overlap: bool) -> Diced {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let mut d = Diced {
            nu,
            nv,
            ..Default::default()
        };
        let verts = d.verts();
        for (k, s) in self.keys.iter().enumerate() {
            let (ur, vr) = if overlap {
                self.overlapped_ranges(s, nu, nv)
            } else {
                (self.u, self.v)
            };
            let th = s.thetamax();
            let trig: Vec<(f64, f64)> = (0..=nu)
                .map(|i| {
                    let a = th * mix(ur.0, ur.1, i as f64 / nu as f64);
                    (a.cos(), a.sin())
                })
                .collect();
            let mut p = Vec::with_capacity(verts);
            let want_n = k == 0 && self.vars.n.is_none();
            if want_n {
                d.n.reserve(verts);
            }
            let sign = th.signum() * s.rho_sign();
            for j in 0..=nv {
                let v = mix(vr.0, vr.1, j as f64 / nv as f64);
                if let Shape::Hyperboloid { p1, p2, .. } = *s {
                    let q = p1.lerp(p2, v);
                    let dq = p2 - p1;
                    for &(c, sn) in &trig {
                        let x = q.x * c - q.y * sn;
                        let y = q.x * sn + q.y * c;
                        p.push(DVec3::new(x, y, q.z));
                        if want_n {
                            let dx = dq.x * c - dq.y * sn;
                            let dy = dq.x * sn + dq.y * c;
                            let mut n =
                                DVec3::new(x * dq.z, y * dq.z, -(x * dx + y * dy)) * th.signum();
                            if n.length_squared() == 0.0 {
                                // On the axis the sweep is degenerate; the line's own
                                // direction rotated a quarter turn gives the side.
                                n = DVec3::new(-dy, dx, 0.0).cross(DVec3::new(dx, dy, dq.z))
                                    * th.signum();
                            }
                            d.n.push(n);
                        }
                    }
                } else {
                    let (rho, z, dr, dz) = s.profile(v);
                    for &(c, sn) in &trig {
                        p.push(DVec3::new(rho * c, rho * sn, z));
                        if want_n {
                            d.n.push(DVec3::new(dz * c, dz * sn, -dr) * sign);
                        }
                    }
                }
            }
            d.p.push(p);
        }
        self.vars.dice_into(&mut d);
        // The ranges diced, overlap included, are the shape's own u and v.
        let (ur, vr) = if overlap {
            self.overlapped_ranges(&self.keys[0], nu, nv)
        } else {
            (self.u, self.v)
        };
        d.uv = UvRange([ur.0, ur.1, vr.0, vr.1].map(|x| x as f32));
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_shapes() -> Vec<Shape> {
        vec![
            Shape::Sphere {
                r: 1.0,
                zmin: -0.5,
                zmax: 0.9,
                thetamax: 300.0,
            },
            Shape::Cylinder {
                r: 0.5,
                zmin: -1.0,
                zmax: 1.0,
                thetamax: 360.0,
            },
            Shape::Cone {
                h: 2.0,
                r: 1.0,
                thetamax: 200.0,
            },
            Shape::Disk {
                h: 0.3,
                r: 1.0,
                thetamax: 360.0,
            },
            Shape::Paraboloid {
                rmax: 1.0,
                zmin: 0.0,
                zmax: 2.0,
                thetamax: 270.0,
            },
            Shape::Hyperboloid {
                p1: DVec3::new(1.0, -0.5, -1.0),
                p2: DVec3::new(0.2, 1.0, 1.0),
                thetamax: 360.0,
            },
            Shape::Torus {
                rmaj: 1.0,
                rmin: 0.3,
                phimin: -90.0,
                phimax: 270.0,
                thetamax: 360.0,
            },
            Shape::Sphere {
                r: 1.0,
                zmin: -1.0,
                zmax: 1.0,
                thetamax: -90.0,
            },
        ]
    }

    /// Every diced point of every split piece lies in that piece's bound.
    #[test]
    fn bounds_contain_diced_points_of_pieces() {
        for s in all_shapes() {
            let q = Quadric::new(s, CornerVars::default());
            let mut pieces: Vec<Arc<dyn Surface>> = vec![Arc::new(q)];
            for round in 0..4 {
                let dir = if round % 2 == 0 { Dir::U } else { Dir::V };
                pieces = pieces.iter().flat_map(|p| p.split(dir)).collect();
            }
            for p in &pieces {
                let b = p.bounds()[0];
                let d = p.dice(16, 16);
                // Edge rows reach half a micropolygon into the neighbours (the crack
                // overlap); every other vertex lies on this piece.
                for j in 1..16 {
                    for i in 1..16 {
                        let pt = d.p[0][j * 17 + i];
                        assert!(
                            b.grown(1e-9).contains_box(&Aabb::new(pt, pt), 0.0),
                            "{s:?} {pt} {b:?}"
                        );
                    }
                }
            }
        }
    }

    /// Rotations, skews and scales to try the transformed bounds under.
    fn maps() -> Vec<DMat4> {
        vec![
            DMat4::IDENTITY,
            DMat4::from_rotation_x(0.7) * DMat4::from_rotation_y(-1.1),
            DMat4::from_translation(DVec3::new(3.0, -1.0, 8.0))
                * DMat4::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 2.0)
                * DMat4::from_scale(DVec3::new(1.0, 0.3, 2.0)),
            DMat4::from_cols_array(&[
                1.0, 0.4, 0.0, 0.0, 0.0, 1.0, 0.7, 0.0, 0.2, 0.0, 1.0, 0.0, 0.0, 0.0, 5.0, 1.0,
            ]),
        ]
    }

    /// A full turn's bound under a map contains every densely diced point of the mapped
    /// shape and its split pieces, and for the exact kinds is the box of those points to
    /// within the chord error.
    #[test]
    fn bounds_under_maps_contain_and_hug_the_shape() {
        let mut shapes = all_shapes();
        shapes.push(Shape::Torus {
            rmaj: 1.0,
            rmin: 0.3,
            phimin: 0.0,
            phimax: 360.0,
            thetamax: 360.0,
        });
        shapes.push(Shape::Cone {
            h: 2.0,
            r: 1.0,
            thetamax: 360.0,
        });
        shapes.push(Shape::Paraboloid {
            rmax: 1.0,
            zmin: 0.2,
            zmax: 2.0,
            thetamax: 360.0,
        });
        let mut checked = 0;
        for s in shapes {
            let q = Quadric::new(s, CornerVars::default());
            let mut pieces: Vec<Arc<dyn Surface>> = vec![Arc::new(q.clone())];
            pieces.extend(q.split(Dir::V));
            for m in maps() {
                for (k, p) in pieces.iter().enumerate() {
                    let Some(b) = p.bound_under(0, &m) else {
                        continue;
                    };
                    checked += 1;
                    let d = p.dice(720, 200);
                    // Edge rows reach half a micropolygon into split neighbours.
                    let pts: Vec<DVec3> = (1..200)
                        .flat_map(|j| (1..720).map(move |i| j * 721 + i))
                        .map(|i| m.transform_point3(d.p[0][i]))
                        .collect();
                    let pb = Aabb::from_points(&pts);
                    assert!(
                        b.grown(1e-9).contains_box(&pb, 0.0),
                        "{s:?} {k} {b:?} {pb:?}"
                    );
                    let partial_round =
                        k > 0 && matches!(s, Shape::Sphere { .. } | Shape::Torus { .. });
                    let exact = !matches!(s, Shape::Paraboloid { .. }) && !partial_round;
                    if exact {
                        let slack = (b.max - pb.max).max(pb.min - b.min).max_element();
                        assert!(slack < 2e-2, "{s:?} piece {k}: {b:?} vs {pb:?}");
                    }
                }
            }
        }
        assert!(checked > 20);
    }

    /// A rotated whole sphere is bounded by its radius on every axis, not by its rotated
    /// object box.
    #[test]
    fn a_rotated_sphere_is_bounded_by_its_radius() {
        let s = Shape::Sphere {
            r: 2.0,
            zmin: -2.0,
            zmax: 2.0,
            thetamax: 360.0,
        };
        let q = Quadric::new(s, CornerVars::default());
        let m = DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0))
            * DMat4::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 0.9);
        let b = q.bound_under(0, &m).unwrap();
        assert!((b.min - DVec3::new(-1.0, 0.0, 1.0)).abs().max_element() < 1e-12);
        assert!((b.max - DVec3::new(3.0, 4.0, 5.0)).abs().max_element() < 1e-12);
        let boxed = q.bounds()[0].transformed(&m);
        assert!(
            boxed.max.x - boxed.min.x > 4.5,
            "the object box would be loose"
        );
    }

    /// The bound is tight: it is the box of densely diced points, to within the sagitta.
    #[test]
    fn bounds_are_tight() {
        for s in all_shapes() {
            let q = Quadric::new(s, CornerVars::default());
            let b = q.bounds()[0];
            let d = q.dice(720, 200);
            let pb = Aabb::from_points(&d.p[0]);
            assert!(
                (b.min - pb.min).abs().max_element() < 2e-2,
                "{s:?} {b:?} {pb:?}"
            );
            assert!(
                (b.max - pb.max).abs().max_element() < 2e-2,
                "{s:?} {b:?} {pb:?}"
            );
        }
    }

    /// Normals agree with the lh rule dPdu x dPdv taken by finite differences.
    #[test]
    fn normals_follow_the_cross_rule() {
        for s in all_shapes() {
            let q = Quadric::new(s, CornerVars::default());
            let d = q.dice(8, 8);
            let w = 9;
            for j in 1..8 {
                for i in 1..8 {
                    let p = &d.p[0];
                    let du = p[j * w + i + 1] - p[j * w + i - 1];
                    let dv = p[(j + 1) * w + i] - p[(j - 1) * w + i];
                    let fd = du.cross(dv);
                    let n = d.n[j * w + i];
                    assert!(
                        fd.normalize().dot(n.normalize()) > 0.9,
                        "{s:?} at {i},{j}: {fd} vs {n}"
                    );
                }
            }
        }
    }

    #[test]
    fn sphere_normal_points_outward() {
        let q = Quadric::new(
            Shape::Sphere {
                r: 2.0,
                zmin: -2.0,
                zmax: 2.0,
                thetamax: 360.0,
            },
            CornerVars::default(),
        );
        let d = q.dice(4, 4);
        for (p, n) in d.p[0].iter().zip(&d.n) {
            assert!(p.dot(*n) > 0.0);
        }
    }
}
