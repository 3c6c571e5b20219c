//! Primitive variables carried to grid vertices by bilinear interpolation of four corner
//! values (u0v0, u1v0, u0v1, u1v1). This covers the constant, uniform, varying and vertex
//! classes for quadrics and for the bilinear pieces polygons become.

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};

/// How a user variable's values change with the space they are seen in: a point, a
/// vector and a normal each move their own way; floats, colours and matrices are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Moves {
    Not,
    Point,
    Vector,
    Normal,
}

/// One user variable among the values packed per point.
#[derive(Clone, Debug, PartialEq)]
pub struct UserVar {
    pub name: String,
    /// Offset and size (scalars) among the packed values.
    pub at: usize,
    pub size: usize,
    /// Given in object space, moved to the shader's "current" space when shaded.
    pub moves: Moves,
    /// Whether it can differ across a grid (varying, vertex, facevarying); a constant or
    /// uniform one is the same at every point of a grid, and a uniform shader parameter
    /// can take it.
    pub varies: bool,
}

/// User variables of one primitive that reach its grids (shader parameters given per
/// primitive, such as a varying Kd), packed `dim` values per point.
#[derive(Debug, PartialEq)]
pub struct UserLayout {
    pub vars: Vec<UserVar>,
    pub dim: usize,
}

impl UserLayout {
    /// The offset and size of `name`'s values.
    pub fn find(&self, name: &str) -> Option<(usize, usize)> {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .map(|v| (v.at, v.size))
    }
}

/// User variables at the four corners, bilinear between them.
#[derive(Clone, Debug, PartialEq)]
pub struct UserCorners {
    pub layout: Arc<UserLayout>,
    pub vals: [Vec<f32>; 4],
}

/// User variables at every vertex of a diced grid, `layout.dim` values each.
#[derive(Clone, Debug, PartialEq)]
pub struct UserGrid {
    pub layout: Arc<UserLayout>,
    pub vals: Vec<f32>,
}

/// Where a piece lies in its primitive's parametric square, as (u0, u1, v0, v1): the u
/// and v a shader sees run over the whole primitive, not each piece diced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvRange(pub [f32; 4]);

impl Default for UvRange {
    fn default() -> Self {
        UvRange([0.0, 1.0, 0.0, 1.0])
    }
}

impl UvRange {
    /// The sub-rectangle `[u0,u1] x [v0,v1]` of this range (in its own 0..1 terms).
    pub fn sub(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> UvRange {
        let [a, b, c, d] = self.0.map(f64::from);
        let (u, v) = (|t: f64| a + (b - a) * t, |t: f64| c + (d - c) * t);
        UvRange([u(u0), u(u1), v(v0), v(v1)].map(|x| x as f32))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CornerVars {
    pub cs: Option<[Vec3; 4]>,
    pub os: Option<[Vec3; 4]>,
    pub st: [Vec2; 4],
    /// User normals (N), in object space.
    pub n: Option<[DVec3; 4]>,
    pub user: Option<Arc<UserCorners>>,
    pub uv: UvRange,
}

/// The bilinear blend of four corner value lists.
fn bilerp_list(c: &[Vec<f32>; 4], u: f32, v: f32, out: &mut Vec<f32>) {
    for (((&p, &q), &r), &s) in c[0].iter().zip(&c[1]).zip(&c[2]).zip(&c[3]) {
        let a = p + (q - p) * u;
        let b = r + (s - r) * u;
        out.push(a + (b - a) * v);
    }
}

impl Default for CornerVars {
    fn default() -> Self {
        CornerVars {
            cs: None,
            os: None,
            st: [
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
            ],
            n: None,
            user: None,
            uv: UvRange::default(),
        }
    }
}

fn bilerp3(c: &[Vec3; 4], u: f32, v: f32) -> Vec3 {
    let a = c[0].lerp(c[1], u);
    let b = c[2].lerp(c[3], u);
    a.lerp(b, v)
}

fn bilerp2(c: &[Vec2; 4], u: f32, v: f32) -> Vec2 {
    let a = c[0].lerp(c[1], u);
    let b = c[2].lerp(c[3], u);
    a.lerp(b, v)
}

fn bilerpd(c: &[DVec3; 4], u: f64, v: f64) -> DVec3 {
    let a = c[0].lerp(c[1], u);
    let b = c[2].lerp(c[3], u);
    a.lerp(b, v)
}

impl CornerVars {
    /// The corner values of the sub-rectangle `[u0,u1] x [v0,v1]` (in this piece's 0..1 range).
    pub fn sub(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> CornerVars {
        let uv = [(u0, v0), (u1, v0), (u0, v1), (u1, v1)];
        let f = |c: &[Vec3; 4]| uv.map(|(u, v)| bilerp3(c, u as f32, v as f32));
        CornerVars {
            cs: self.cs.as_ref().map(f),
            os: self.os.as_ref().map(f),
            st: uv.map(|(u, v)| bilerp2(&self.st, u as f32, v as f32)),
            n: self.n.as_ref().map(|c| uv.map(|(u, v)| bilerpd(c, u, v))),
            user: self.user.as_ref().map(|c| {
                Arc::new(UserCorners {
                    layout: c.layout.clone(),
                    vals: uv.map(|(u, v)| {
                        let mut out = Vec::with_capacity(c.layout.dim);
                        bilerp_list(&c.vals, u as f32, v as f32, &mut out);
                        out
                    }),
                })
            }),
            uv: self.uv.sub(u0, u1, v0, v1),
        }
    }

    /// Fills the diced grid's variables.
    pub fn dice_into(&self, d: &mut super::Diced) {
        let (nu, nv) = (d.nu, d.nv);
        let n = d.verts();
        let mut cs = self.cs.map(|_| Vec::with_capacity(n));
        let mut os = self.os.map(|_| Vec::with_capacity(n));
        let mut nn = self.n.map(|_| Vec::with_capacity(n));
        let mut user = self
            .user
            .as_ref()
            .map(|c| Vec::with_capacity(n * c.layout.dim));
        d.st.clear();
        d.st_corners = self.st;
        for j in 0..=nv {
            let v = j as f32 / nv as f32;
            for i in 0..=nu {
                let u = i as f32 / nu as f32;
                if let (Some(c), Some(out)) = (&self.cs, cs.as_mut()) {
                    out.push(bilerp3(c, u, v));
                }
                if let (Some(c), Some(out)) = (&self.os, os.as_mut()) {
                    out.push(bilerp3(c, u, v));
                }
                if let (Some(c), Some(out)) = (&self.n, nn.as_mut()) {
                    out.push(bilerpd(c, u as f64, v as f64));
                }
                if let (Some(c), Some(out)) = (&self.user, user.as_mut()) {
                    bilerp_list(&c.vals, u, v, out);
                }
            }
        }
        d.cs = cs;
        d.os = os;
        d.uv = self.uv;
        if let (Some(c), Some(vals)) = (&self.user, user) {
            d.user.push(UserGrid {
                layout: c.layout.clone(),
                vals,
            });
        }
        if let Some(nn) = nn {
            d.n = nn;
        }
    }
}
