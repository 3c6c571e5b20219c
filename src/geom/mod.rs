//! Geometric primitives that bound, split and dice themselves. Everything here works in the
//! primitive's own object space and knows nothing of cameras or buckets; each primitive
//! carries all of its deformation-motion keys with identical topology.

pub(crate) mod aabb;
pub(crate) mod bezier;
pub(crate) mod nurbs;
pub(crate) mod patch;
pub(crate) mod polygon;
pub(crate) mod quadric;
pub(crate) mod trim;
pub(crate) mod vars;

pub use aabb::Aabb;
pub use vars::{CornerVars, Moves, UserCorners, UserGrid, UserLayout, UserVar, UvRange};

use glam::{DVec3, Vec2, Vec3};
use smallvec::SmallVec;
use std::fmt::Debug;
use std::sync::Arc;

/// Which parametric direction to split in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    U,
    V,
}

/// A diced grid in object space: `(nu+1) * (nv+1)` vertices, row-major in v then u.
#[derive(Clone, Debug, Default)]
pub struct Diced {
    pub nu: usize,
    pub nv: usize,
    /// Positions, one list per deformation key.
    pub p: SmallVec<[Vec<DVec3>; 1]>,
    /// Normals at the first key, by the lh rule `dPdu x dPdv`; not normalised.
    pub n: Vec<DVec3>,
    pub cs: Option<Vec<Vec3>>,
    pub os: Option<Vec<Vec3>>,
    /// Texture coordinates per vertex, or (when empty) the bilinear blend of `st_corners`
    /// over the grid: most shaders never read them, so they are made on demand.
    pub st: Vec<Vec2>,
    pub st_corners: [Vec2; 4],
    /// User variables per vertex, in groups that each carry their own layout.
    pub user: Vec<UserGrid>,
    /// Per micropolygon (u fastest): whether trim curves keep it (`trim::Trimmed`); empty
    /// when nothing trims the grid.
    pub kept: Vec<bool>,
    /// The grid's place in its primitive's parametric square (u and v for shaders).
    pub uv: UvRange,
}

impl Diced {
    pub fn verts(&self) -> usize {
        (self.nu + 1) * (self.nv + 1)
    }

    /// Vertex `v`'s texture coordinates.
    pub fn st_at(&self, v: usize) -> Vec2 {
        if let Some(&st) = self.st.get(v) {
            return st;
        }
        let w = self.nu + 1;
        let (u, t) = (
            (v % w) as f32 / self.nu.max(1) as f32,
            (v / w) as f32 / self.nv.max(1) as f32,
        );
        let c = &self.st_corners;
        let (a, b) = (c[0].lerp(c[1], u), c[2].lerp(c[3], u));
        a.lerp(b, t)
    }

    /// Positions at time `t`, blended linearly between the deformation keys at
    /// `key_times` (held at the ends); the first key when the grid does not deform.
    pub fn positions_at(&self, key_times: &[f64], t: f64) -> std::borrow::Cow<'_, [DVec3]> {
        if self.p.len() == 1 || key_times.len() != self.p.len() {
            return std::borrow::Cow::Borrowed(&self.p[0]);
        }
        let (i, u) = crate::motion::segment(key_times, t);
        std::borrow::Cow::Owned(
            self.p[i]
                .iter()
                .zip(&self.p[i + 1])
                .map(|(a, b)| a.lerp(*b, u))
                .collect(),
        )
    }
}

/// A surface primitive in the split/dice pipeline.
pub trait Surface: Send + Sync + Debug {
    /// Times of the deformation keys; empty when the shape does not deform.
    fn key_times(&self) -> &[f64];
    /// Object-space bound at each deformation key (one entry when static).
    fn bounds(&self) -> SmallVec<[Aabb; 1]>;
    /// Whether `dice` may be called; aggregates (meshes) must split first.
    fn diceable(&self) -> bool {
        true
    }
    /// Splits into pieces that together cover exactly this surface. `dir` is the preferred
    /// parametric direction; aggregates ignore it.
    fn split(&self, dir: Dir) -> Vec<Arc<dyn Surface>>;
    /// The piece between parameters `t0` and `t1` (in 0..1 of this piece) along `dir`, for
    /// parametric surfaces; None for aggregates.
    fn sub_range(&self, _dir: Dir, _t0: f64, _t1: f64) -> Option<Arc<dyn Surface>> {
        None
    }
    /// Whether neighbouring grids of this surface meet along curves, so that their chords
    /// can part and need the crack guard (`reyes::crack`). Flat-edged pieces need none.
    fn curved_edges(&self) -> bool {
        false
    }
    /// The fewest micropolygons a grid of this piece may have in u and v, however small it
    /// looks: a surface that curves round through a large angle has no area at one
    /// micropolygon (a whole sphere diced 1x1 is a point), so a tiny one would vanish.
    fn least_dice(&self) -> (u32, u32) {
        (1, 1)
    }
    /// Evaluates an `nu` x `nv` micropolygon grid.
    fn dice(&self, nu: usize, nv: usize) -> Diced;
    /// A test grid for measuring the piece (how large it looks, where it meets the eye
    /// plane): `dice`, but over the piece alone. A grid that reaches past the piece's edges
    /// against cracks would be measured there too; near the eye plane that reach can go
    /// behind the eye, and the piece would look unboundedly large however finely it is
    /// split. The default suits surfaces whose grids end at their edges.
    fn probe(&self, nu: usize, nv: usize) -> Diced {
        self.dice(nu, nv)
    }
    /// A bound of the shape at deformation key `key` after the affine map `m`, when the
    /// shape knows one tighter than its object box mapped through `m` (a rotated sphere's
    /// box is up to sqrt(3) too wide). None when it does not.
    fn bound_under(&self, _key: usize, _m: &glam::DMat4) -> Option<Aabb> {
        None
    }
}

/// Linear blend used for parameter ranges.
#[inline]
pub fn mix(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}
