//! Primitive variables carried to grid vertices by bilinear interpolation of four corner
//! values (u0v0, u1v0, u0v1, u1v1). This covers the constant, uniform, varying and vertex
//! classes for quadrics and for the bilinear pieces polygons become.

use glam::{DVec3, Vec2, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub struct CornerVars {
    pub cs: Option<[Vec3; 4]>,
    pub os: Option<[Vec3; 4]>,
    pub st: [Vec2; 4],
    /// User normals (N), in object space.
    pub n: Option<[DVec3; 4]>,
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
        }
    }

    /// Fills the diced grid's variables.
    pub fn dice_into(&self, d: &mut super::Diced) {
        let (nu, nv) = (d.nu, d.nv);
        let n = d.verts();
        let mut cs = self.cs.map(|_| Vec::with_capacity(n));
        let mut os = self.os.map(|_| Vec::with_capacity(n));
        let mut nn = self.n.map(|_| Vec::with_capacity(n));
        d.st.clear();
        d.st.reserve(n);
        for j in 0..=nv {
            let v = j as f32 / nv as f32;
            for i in 0..=nu {
                let u = i as f32 / nu as f32;
                d.st.push(bilerp2(&self.st, u, v));
                if let (Some(c), Some(out)) = (&self.cs, cs.as_mut()) {
                    out.push(bilerp3(c, u, v));
                }
                if let (Some(c), Some(out)) = (&self.os, os.as_mut()) {
                    out.push(bilerp3(c, u, v));
                }
                if let (Some(c), Some(out)) = (&self.n, nn.as_mut()) {
                    out.push(bilerpd(c, u as f64, v as f64));
                }
            }
        }
        d.cs = cs;
        d.os = os;
        if let Some(nn) = nn {
            d.n = nn;
        }
    }
}
