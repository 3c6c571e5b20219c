//! Axis-aligned boxes in f64.

use glam::{DMat4, DVec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn new(min: DVec3, max: DVec3) -> Self {
        Aabb { min, max }
    }

    /// From RIB's `[xmin xmax ymin ymax zmin zmax]` order.
    pub fn from_rib(b: &[f64]) -> Self {
        let lo = DVec3::new(b[0].min(b[1]), b[2].min(b[3]), b[4].min(b[5]));
        let hi = DVec3::new(b[0].max(b[1]), b[2].max(b[3]), b[4].max(b[5]));
        Aabb { min: lo, max: hi }
    }

    pub fn from_points<'a>(pts: impl IntoIterator<Item = &'a DVec3>) -> Self {
        let mut b = Aabb::EMPTY;
        for p in pts {
            b.add(*p);
        }
        b
    }

    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    pub fn add(&mut self, p: DVec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The common part of two boxes; empty when they are disjoint.
    pub fn intersection(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.max(o.min),
            max: self.max.min(o.max),
        }
    }

    pub fn corners(&self) -> [DVec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            DVec3::new(a.x, a.y, a.z),
            DVec3::new(b.x, a.y, a.z),
            DVec3::new(a.x, b.y, a.z),
            DVec3::new(b.x, b.y, a.z),
            DVec3::new(a.x, a.y, b.z),
            DVec3::new(b.x, a.y, b.z),
            DVec3::new(a.x, b.y, b.z),
            DVec3::new(b.x, b.y, b.z),
        ]
    }

    /// The box around this box's corners mapped through `m` (with the projective divide).
    pub fn transformed(&self, m: &DMat4) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let mut out = Aabb::EMPTY;
        for c in self.corners() {
            out.add(m.project_point3(c));
        }
        out
    }

    /// Grows the box by `d` on every side.
    pub fn grown(&self, d: f64) -> Aabb {
        Aabb {
            min: self.min - DVec3::splat(d),
            max: self.max + DVec3::splat(d),
        }
    }

    pub fn contains_box(&self, o: &Aabb, tol: f64) -> bool {
        o.min.cmpge(self.min - DVec3::splat(tol)).all()
            && o.max.cmple(self.max + DVec3::splat(tol)).all()
    }

    pub fn lerp(&self, o: &Aabb, t: f64) -> Aabb {
        Aabb {
            min: self.min.lerp(o.min, t),
            max: self.max.lerp(o.max, t),
        }
    }
}
