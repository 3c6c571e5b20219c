//! The camera: world to camera (possibly moving), projection to raster space, clipping.

use std::sync::Arc;

use glam::{DMat4, DVec3, Vec3, Vec4};

use crate::geom::Aabb;
use crate::ri::{Chain, Options, Projection};

#[derive(Clone, Debug)]
pub struct Camera {
    pub world_to_camera: Arc<Chain>,
    pub perspective: bool,
    /// raster x = ax * (x / z) + bx (perspective) or ax * x + bx (orthographic).
    pub ax: f64,
    pub bx: f64,
    pub ay: f64,
    pub by: f64,
    pub near: f64,
    pub far: f64,
    /// Depth at or below which a point cannot be projected.
    pub eye_eps: f64,
    pub xres: u32,
    pub yres: u32,
    pub shutter: (f64, f64),
}

/// Raster coordinates are kept inside this range so f32 stays exact enough and finite.
pub const RASTER_LIMIT: f64 = 1e9;

/// Camera space to homogeneous raster space, in f32 (see `Camera::homogeneous`).
#[derive(Clone, Copy, Debug)]
pub struct RasterMap {
    ax: f32,
    bx: f32,
    ay: f32,
    by: f32,
    perspective: bool,
}

impl RasterMap {
    #[inline]
    pub fn homogeneous(&self, p: Vec3) -> Vec3 {
        if self.perspective {
            Vec3::new(
                self.ax * p.x + self.bx * p.z,
                self.ay * p.y + self.by * p.z,
                p.z,
            )
        } else {
            Vec3::new(self.ax * p.x + self.bx, self.ay * p.y + self.by, 1.0)
        }
    }

    /// `homogeneous` for four points under perspective, x, y and z in lanes: the same
    /// operations in the same order, lane by lane.
    #[inline]
    pub fn homogeneous4_perspective(&self, [x, y, z]: [Vec4; 3]) -> [Vec4; 3] {
        [
            Vec4::splat(self.ax) * x + Vec4::splat(self.bx) * z,
            Vec4::splat(self.ay) * y + Vec4::splat(self.by) * z,
            z,
        ]
    }
}

impl Camera {
    pub fn new(opts: &Options, world_to_camera: Arc<Chain>) -> Camera {
        let [l, r, b, t] = opts.window();
        let (perspective, k) = match opts.projection {
            Projection::Perspective { fov } => (true, 1.0 / (fov.to_radians() * 0.5).tan()),
            Projection::Orthographic => (false, 1.0),
        };
        let (xr, yr) = (opts.xres as f64, opts.yres as f64);
        Camera {
            world_to_camera,
            perspective,
            ax: k * xr / (r - l),
            bx: -l * xr / (r - l),
            ay: -k * yr / (t - b),
            by: t * yr / (t - b),
            near: opts.near,
            far: opts.far,
            eye_eps: if perspective {
                opts.near.min(1e-10)
            } else {
                f64::NEG_INFINITY
            },
            xres: opts.xres,
            yres: opts.yres,
            shutter: opts.shutter,
        }
    }

    /// Object to camera at time `t`.
    pub fn object_to_camera(&self, object_to_world: &Chain, t: f64) -> DMat4 {
        self.world_to_camera.at(t) * object_to_world.at(t)
    }

    /// The raster position of camera-space point `c` in f64, for measuring: a point at or
    /// behind the eye is taken as at the eye's epsilon, so that the split tree's test
    /// grids near the eye plane get large, finite lengths rather than none.
    #[inline]
    pub fn raster_f64(&self, c: DVec3) -> (f64, f64) {
        if self.perspective {
            let z = c.z.max(self.eye_eps.max(1e-300));
            (self.ax * c.x / z + self.bx, self.ay * c.y / z + self.by)
        } else {
            (self.ax * c.x + self.bx, self.ay * c.y + self.by)
        }
    }

    /// Raster x, y and camera depth of a camera-space point in front of the eye.
    #[inline]
    pub fn project(&self, p: Vec3) -> [f32; 3] {
        if self.perspective {
            let iz = 1.0 / p.z as f64;
            [
                (self.ax * p.x as f64 * iz + self.bx) as f32,
                (self.ay * p.y as f64 * iz + self.by) as f32,
                p.z,
            ]
        } else {
            [
                (self.ax * p.x as f64 + self.bx) as f32,
                (self.ay * p.y as f64 + self.by) as f32,
                p.z,
            ]
        }
    }

    /// Homogeneous raster coordinates `(x w, y w, w)` of a camera-space point: edge tests
    /// on these need no perspective divide (valid for points in front of the eye).
    #[inline]
    pub fn homogeneous(&self, p: Vec3) -> Vec3 {
        self.raster_map().homogeneous(p)
    }

    /// The projection's constants in f32, for loops that map many points.
    #[inline]
    pub fn raster_map(&self) -> RasterMap {
        RasterMap {
            ax: self.ax as f32,
            bx: self.bx as f32,
            ay: self.ay as f32,
            by: self.by as f32,
            perspective: self.perspective,
        }
    }

    /// Whether a camera-space box reaches the eye plane, where projection breaks down.
    pub fn crosses_eye(&self, b: &Aabb) -> bool {
        self.perspective && b.min.z <= self.eye_eps
    }

    /// Whether every camera-space point lies beyond one of the four planes through the eye
    /// and the edges of raster window `win` (`[x0, x1, y0, y1]`). Then none of their
    /// convex hull is in view, wherever it lies in depth: this holds for hulls that
    /// straddle the eye plane, which have no raster rectangle. Perspective only.
    pub fn beyond_view_side(&self, points: &[DVec3], win: [f64; 4]) -> bool {
        if !self.perspective {
            return false;
        }
        // Homogeneous raster x and y against the window's edges times depth: raster x is
        // hx / z, so x >= x0 in front of the eye is hx - x0 z >= 0, a plane through the eye.
        let hx = |c: &DVec3| self.ax * c.x + self.bx * c.z;
        let hy = |c: &DVec3| self.ay * c.y + self.by * c.z;
        let beyond = |f: &dyn Fn(&DVec3) -> f64| points.iter().all(|c| f(c) < 0.0);
        beyond(&|c| hx(c) - win[0] * c.z)
            || beyond(&|c| win[1] * c.z - hx(c))
            || beyond(&|c| hy(c) - win[2] * c.z)
            || beyond(&|c| win[3] * c.z - hy(c))
    }

    /// Whether the camera-space box lerped from `a` to `b` (each corner moving straight
    /// from one box's to the other's) reaches the view of raster window `win` at some
    /// point of the lerp; both boxes in front of the eye. A corner's homogeneous raster
    /// coordinates are linear along the lerp, so each side plane of the window's view has
    /// the whole box beyond it on an interval of the lerp (where all eight corners are),
    /// and the box can be in view exactly where it is beyond none: at the start, or
    /// where one of those intervals ends.
    pub fn sweep_meets(&self, a: &Aabb, b: &Aabb, win: [f64; 4]) -> bool {
        // Each corner's signed distances to the four side planes, at both boxes: raster x
        // is hx / w, so x >= x0 is hx - x0 w >= 0.
        let sides = |c: DVec3| {
            let w = if self.perspective { c.z } else { 1.0 };
            let (hx, hy) = (self.ax * c.x + self.bx * w, self.ay * c.y + self.by * w);
            [
                hx - win[0] * w,
                win[1] * w - hx,
                hy - win[2] * w,
                win[3] * w - hy,
            ]
        };
        let (ca, cb) = (a.corners(), b.corners());
        // Each side's open interval of the lerp parameter with every corner beyond it.
        let mut beyond = [(f64::NEG_INFINITY, f64::INFINITY); 4];
        for (p, q) in ca.into_iter().zip(cb) {
            let (fa, fb) = (sides(p), sides(q));
            for k in 0..4 {
                let d = fb[k] - fa[k];
                let (lo, hi) = &mut beyond[k];
                // Beyond where fa + u d < 0.
                if d > 0.0 {
                    *hi = hi.min(-fa[k] / d);
                } else if d < 0.0 {
                    *lo = lo.max(-fa[k] / d);
                } else if fa[k] >= 0.0 {
                    *hi = f64::NEG_INFINITY;
                }
            }
        }
        let seen = |u: f64| beyond.iter().all(|&(lo, hi)| !(lo < u && u < hi));
        // The set seen is closed, so if it is not empty its least point is the start or
        // the end of an interval beyond a side.
        seen(0.0)
            || beyond
                .iter()
                .any(|&(_, hi)| (0.0..=1.0).contains(&hi) && seen(hi))
    }

    /// The raster rectangle `[x0, x1, y0, y1]` of a camera-space box entirely in front of
    /// the eye, clamped to +-RASTER_LIMIT.
    pub fn raster_rect(&self, b: &Aabb) -> [f64; 4] {
        let mut r = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let zs: &[f64] = if self.perspective {
            &[b.min.z, b.max.z]
        } else {
            &[1.0]
        };
        for &z in zs {
            for x in [b.min.x, b.max.x] {
                for y in [b.min.y, b.max.y] {
                    let (px, py) = if self.perspective {
                        (self.ax * x / z + self.bx, self.ay * y / z + self.by)
                    } else {
                        (self.ax * x + self.bx, self.ay * y + self.by)
                    };
                    r[0] = r[0].min(px);
                    r[1] = r[1].max(px);
                    r[2] = r[2].min(py);
                    r[3] = r[3].max(py);
                }
            }
        }
        r.map(|v| v.clamp(-RASTER_LIMIT, RASTER_LIMIT))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Rng;

    /// Against the lerped box at many points of the sweep, each projected whole: wherever
    /// one of them overlaps the window the sweep is said to reach it, and a sweep said to
    /// reach it has a point whose box overlaps the window grown by a hair (the dense steps
    /// can pass between the exact touching point's neighbours). Boxes near and far, moving
    /// across, into depth and past the window, under both projections.
    #[test]
    fn a_sweep_reaches_a_window_where_its_lerped_box_does() {
        let mut rng = Rng::new(31);
        let mut r = || rng.next_f32() as f64 * 2.0 - 1.0;
        let (mut reached, mut missed) = (0, 0);
        for case in 0..3000 {
            let projection = if case % 3 == 0 {
                Projection::Orthographic
            } else {
                Projection::Perspective { fov: 40.0 }
            };
            let opts = Options {
                projection,
                ..Options::default()
            };
            let cam = Camera::new(&opts, Arc::new(Chain::identity()));
            let za = 2.0 + 8.0 * r().abs();
            let zb = if case % 2 == 0 {
                za
            } else {
                1.5 + 10.0 * r().abs()
            };
            let mut boxed = |z: f64, spread: f64| {
                let c = DVec3::new(spread * r(), spread * r(), z);
                let h = DVec3::new(0.05 + 0.3 * r().abs(), 0.05 + 0.3 * r().abs(), 0.1);
                Aabb::new(c - h, c + h)
            };
            let (a, b) = (boxed(za, 2.5), boxed(zb, 2.5));
            let (x0, y0) = (
                cam.xres as f64 * (0.5 + 0.5 * r()),
                cam.yres as f64 * (0.5 + 0.5 * r()),
            );
            let win = [x0, x0 + 80.0, y0, y0 + 60.0];
            let overlaps = |rect: [f64; 4], g: f64| {
                rect[1] >= win[0] - g
                    && rect[0] <= win[1] + g
                    && rect[3] >= win[2] - g
                    && rect[2] <= win[3] + g
            };
            let steps = 4000;
            let boxes = (0..=steps).map(|k| cam.raster_rect(&a.lerp(&b, k as f64 / steps as f64)));
            let dense = boxes.clone().any(|rect| overlaps(rect, 0.0));
            let near = boxes.clone().any(|rect| overlaps(rect, 0.5));
            let said = cam.sweep_meets(&a, &b, win);
            if dense {
                assert!(said, "case {case}: a lerped box meets the window");
            }
            if said {
                assert!(
                    near,
                    "case {case}: said to meet, but no lerped box comes near"
                );
                reached += 1;
            } else {
                missed += 1;
            }
        }
        assert!(
            reached > 300 && missed > 300,
            "{reached} reached, {missed} missed"
        );
    }
}
