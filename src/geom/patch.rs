//! Bilinear patches, the piece every polygon becomes, and a mesh aggregate that splits
//! spatially into them.

use std::sync::Arc;

use glam::DVec3;
use smallvec::SmallVec;

use super::{Aabb, CornerVars, Diced, Dir, Surface};

/// Corners in RenderMan order: (u0,v0), (u1,v0), (u0,v1), (u1,v1).
pub type Quad = [DVec3; 4];

fn bilerp(c: &Quad, u: f64, v: f64) -> DVec3 {
    c[0].lerp(c[1], u).lerp(c[2].lerp(c[3], u), v)
}

/// The Newell normal of the corner loop; robust for degenerate (triangle) patches.
pub fn quad_normal(c: &Quad) -> DVec3 {
    let ring = [c[0], c[1], c[3], c[2]];
    let mut n = DVec3::ZERO;
    for i in 0..4 {
        let (a, b) = (ring[i], ring[(i + 1) % 4]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    // Newell's sum is right-handed for a counter-clockwise ring; the lh rule
    // dPdu x dPdv used for every other surface agrees with it for this corner order.
    n
}

#[derive(Clone, Debug)]
pub struct Bilinear {
    pub keys: SmallVec<[Quad; 1]>,
    pub times: SmallVec<[f64; 2]>,
    pub vars: CornerVars,
}

impl Bilinear {
    pub fn new(keys: SmallVec<[Quad; 1]>, times: SmallVec<[f64; 2]>, vars: CornerVars) -> Self {
        Bilinear { keys, times, vars }
    }

    fn sub(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> Arc<dyn Surface> {
        let keys = self
            .keys
            .iter()
            .map(|c| {
                [
                    bilerp(c, u0, v0),
                    bilerp(c, u1, v0),
                    bilerp(c, u0, v1),
                    bilerp(c, u1, v1),
                ]
            })
            .collect();
        Arc::new(Bilinear {
            keys,
            times: self.times.clone(),
            vars: self.vars.sub(u0, u1, v0, v1),
        })
    }

    pub fn key_bound(c: &Quad) -> Aabb {
        Aabb::from_points(c.iter())
    }
}

impl Surface for Bilinear {
    fn key_times(&self) -> &[f64] {
        &self.times
    }

    fn bounds(&self) -> SmallVec<[Aabb; 1]> {
        self.keys.iter().map(Self::key_bound).collect()
    }

    fn split(&self, dir: Dir) -> Vec<Arc<dyn Surface>> {
        match dir {
            Dir::U => vec![self.sub(0.0, 0.5, 0.0, 1.0), self.sub(0.5, 1.0, 0.0, 1.0)],
            Dir::V => vec![self.sub(0.0, 1.0, 0.0, 0.5), self.sub(0.0, 1.0, 0.5, 1.0)],
        }
    }

    fn sub_range(&self, dir: Dir, t0: f64, t1: f64) -> Option<Arc<dyn Surface>> {
        Some(match dir {
            Dir::U => self.sub(t0, t1, 0.0, 1.0),
            Dir::V => self.sub(0.0, 1.0, t0, t1),
        })
    }

    fn dice(&self, nu: usize, nv: usize) -> Diced {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let mut d = Diced {
            nu,
            nv,
            ..Default::default()
        };
        for c in &self.keys {
            let mut p = Vec::with_capacity(d.verts());
            for j in 0..=nv {
                let v = j as f64 / nv as f64;
                let a = c[0].lerp(c[2], v);
                let b = c[1].lerp(c[3], v);
                for i in 0..=nu {
                    p.push(a.lerp(b, i as f64 / nu as f64));
                }
            }
            d.p.push(p);
        }
        if self.vars.n.is_none() {
            let c = &self.keys[0];
            let face = quad_normal(c);
            d.n.reserve(d.verts());
            for j in 0..=nv {
                let v = j as f64 / nv as f64;
                for i in 0..=nu {
                    let u = i as f64 / nu as f64;
                    let du = (c[1] - c[0]).lerp(c[3] - c[2], v);
                    let dv = (c[2] - c[0]).lerp(c[3] - c[1], u);
                    let n = du.cross(dv);
                    // Collapsed edges (triangles) have no cross product; the face has one.
                    d.n.push(if n.length_squared() > 1e-12 * face.length_squared() {
                        n
                    } else {
                        face
                    });
                }
            }
        }
        self.vars.dice_into(&mut d);
        d
    }
}

/// Many pieces under one bound. Splits into two halves about the median centroid of its
/// longest axis, so a big mesh gets a bounding hierarchy lazily.
#[derive(Debug)]
pub struct Mesh {
    pieces: Vec<Arc<dyn Surface>>,
    bounds: SmallVec<[Aabb; 1]>,
    times: SmallVec<[f64; 2]>,
}

/// Meshes this small split straight into their pieces.
const LEAF_PIECES: usize = 4;

impl Mesh {
    pub fn new(pieces: Vec<Arc<dyn Surface>>, times: SmallVec<[f64; 2]>) -> Self {
        let nkeys = pieces.first().map_or(1, |p| p.bounds().len());
        let mut bounds: SmallVec<[Aabb; 1]> = (0..nkeys).map(|_| Aabb::EMPTY).collect();
        for p in &pieces {
            for (b, pb) in bounds.iter_mut().zip(p.bounds()) {
                *b = b.union(&pb);
            }
        }
        Mesh {
            pieces,
            bounds,
            times,
        }
    }

    pub fn len(&self) -> usize {
        self.pieces.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }
}

impl Surface for Mesh {
    fn key_times(&self) -> &[f64] {
        &self.times
    }
    fn bounds(&self) -> SmallVec<[Aabb; 1]> {
        self.bounds.clone()
    }
    fn diceable(&self) -> bool {
        false
    }
    fn split(&self, _: Dir) -> Vec<Arc<dyn Surface>> {
        if self.pieces.len() <= LEAF_PIECES {
            return self.pieces.clone();
        }
        let b = self.bounds[0];
        let ext = b.max - b.min;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mut keyed: Vec<(f64, usize)> = self
            .pieces
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let pb = p.bounds()[0];
                ((pb.min[axis] + pb.max[axis]) * 0.5, i)
            })
            .collect();
        // Ties broken by index keep the split deterministic.
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let half = keyed.len() / 2;
        let pick = |r: &[(f64, usize)]| -> Arc<dyn Surface> {
            Arc::new(Mesh::new(
                r.iter().map(|&(_, i)| self.pieces[i].clone()).collect(),
                self.times.clone(),
            ))
        };
        vec![pick(&keyed[..half]), pick(&keyed[half..])]
    }
    fn dice(&self, _: usize, _: usize) -> Diced {
        Diced::default()
    }
}
