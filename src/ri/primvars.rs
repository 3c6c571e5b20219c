//! What the two primitive builders (`prims` for quadrics and polygons, `patches` for
//! patches and meshes of them) share, so that neither imports the other back: the element
//! counts each class of primitive variable requires and their check, the variables a
//! piece carries, and the one surface a request's pieces make.

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};
use smallvec::SmallVec;

use super::binds::{Binds, GEOMETRY_VARS};
use crate::geom::patch::Mesh;
use crate::geom::polygon::Corner;
use crate::geom::{Surface, UserCorners, UserLayout, UserVar};
use crate::rib::{Class, Diagnostics, Kind, Param, ParamList, Request, Type, Values};

/// What `finish_mesh` says of faces that leave no pieces.
pub(super) const NO_AREA: &str = "the polygon has no area to render";

/// Element counts a primitive offers each class.
#[derive(Clone, Copy)]
pub(super) struct Counts {
    pub uniform: usize,
    pub varying: usize,
    pub vertex: usize,
    pub facevarying: usize,
}

fn expected(c: Counts, class: Class) -> usize {
    match class {
        Class::Constant => 1,
        Class::Uniform => c.uniform,
        Class::Varying => c.varying,
        Class::Vertex => c.vertex,
        Class::FaceVarying | Class::FaceVertex => c.facevarying,
    }
}

/// Checks that every motion key repeats the first key's positional arguments: for the
/// meshes and patches these are all topology (counts, indices, sizes, knots), which only
/// the parameter list may vary from key to key.
pub(super) fn same_topology(keys: &[Request]) -> Result<(), String> {
    if keys[1..].iter().any(|k| k.args != keys[0].args) {
        return Err("motion keys have different topology".into());
    }
    Ok(())
}

/// The error a builder gives when handed a request of another kind (the dispatcher never
/// does this; the typed read needs an answer for it).
pub(super) fn not_a(req: &Request, want: Kind) -> String {
    format!("{} is not {}", req.kind.name(), want.name())
}

/// Checks every parameter's element count against its class; warns about unused ones
/// (those neither the built-in pipeline nor `binds` takes).
pub(super) fn check_counts(
    req: &Request,
    c: Counts,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<(), String> {
    for p in req.params.iter() {
        let want = expected(c, p.decl.class);
        let got = p.values.len() / p.decl.size().max(1);
        if got != want {
            return Err(format!(
                "parameter `{}` ({}) has {got} values, {} needs {want}",
                p.name,
                p.decl,
                req.kind.name()
            ));
        }
        if !GEOMETRY_VARS.contains(&p.name.as_str()) && !binds.mentions(&p.name) {
            diags.warning_once(
                &format!("unused:{}:{}", req.kind.name(), p.name),
                &req.loc,
                format!("{}: parameter `{}` is not used", req.kind.name(), p.name),
            );
        }
    }
    Ok(())
}

pub(super) fn floats<'a>(p: &'a Param, ty: &[Type]) -> Result<&'a [f64], String> {
    match &p.values {
        Values::Float(v) if ty.contains(&p.decl.ty) || ty.is_empty() => Ok(v),
        _ => Err(format!(
            "parameter `{}` has the wrong type ({})",
            p.name, p.decl
        )),
    }
}

/// A per-element accessor for one variable of a primitive.
pub(super) struct Var<'a> {
    pub vals: &'a [f64],
    pub size: usize,
    pub class: Class,
}

impl<'a> Var<'a> {
    fn get(
        params: &'a ParamList,
        name: &str,
        ty: &[Type],
        size: usize,
    ) -> Result<Option<Var<'a>>, String> {
        let Some(p) = params.get(name) else {
            return Ok(None);
        };
        let vals = floats(p, ty)?;
        if p.decl.size() != size {
            return Err(format!(
                "parameter `{name}` must have {size} components, not {}",
                p.decl.size()
            ));
        }
        Ok(Some(Var {
            vals,
            size,
            class: p.decl.class,
        }))
    }

    /// The element for a face `f`, vertex index `v` and face-vertex index `fv`.
    pub fn at(&self, f: usize, v: usize, fv: usize) -> &'a [f64] {
        let i = match self.class {
            Class::Constant => 0,
            Class::Uniform => f,
            Class::Varying | Class::Vertex => v,
            Class::FaceVarying | Class::FaceVertex => fv,
        };
        &self.vals[i * self.size..(i + 1) * self.size]
    }
}

pub(super) fn v3(s: &[f64]) -> Vec3 {
    Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32)
}

/// The geometric variables of a primitive, looked up once.
pub(super) struct Vars<'a> {
    pub cs: Option<Var<'a>>,
    pub os: Option<Var<'a>>,
    pub s: Option<Var<'a>>,
    pub t: Option<Var<'a>>,
    pub st: Option<Var<'a>>,
    pub n: Option<Var<'a>>,
    /// Shader parameters given as primitive variables, and how they are packed.
    pub user: Vec<Var<'a>>,
    pub user_layout: Option<Arc<UserLayout>>,
}

/// The names `Vars::new` looks up, besides the bound ones.
const VAR_NAMES: &[&str] = &["Cs", "Os", "s", "t", "st", "N"];

impl<'a> Vars<'a> {
    pub fn new(p: &'a ParamList, binds: &Binds) -> Result<Self, String> {
        // Most primitives carry only positions: one pass over their names settles it.
        let named = |n: &str| VAR_NAMES.contains(&n) || binds.binds(n);
        if !p.iter().any(|q| named(&q.name)) {
            return Ok(Vars {
                cs: None,
                os: None,
                s: None,
                t: None,
                st: None,
                n: None,
                user: Vec::new(),
                user_layout: None,
            });
        }
        let mut user = Vec::new();
        let mut layout = UserLayout {
            vars: Vec::new(),
            dim: 0,
        };
        for b in &binds.list {
            if let Some(var) = Var::get(p, &b.name, &[], b.size)? {
                layout.vars.push(UserVar {
                    name: b.name.clone(),
                    at: layout.dim,
                    size: b.size,
                    moves: b.moves,
                    varies: !matches!(var.class, Class::Constant | Class::Uniform),
                });
                layout.dim += b.size;
                user.push(var);
            }
        }
        let user_layout = (!user.is_empty()).then(|| Arc::new(layout));
        Ok(Vars {
            cs: Var::get(p, "Cs", &[Type::Color], 3)?,
            os: Var::get(p, "Os", &[Type::Color], 3)?,
            s: Var::get(p, "s", &[Type::Float], 1)?,
            t: Var::get(p, "t", &[Type::Float], 1)?,
            st: Var::get(p, "st", &[Type::Float], 2)?,
            n: Var::get(p, "N", &[Type::Normal, Type::Vector, Type::Point], 3)?,
            user,
            user_layout,
        })
    }

    /// The packed user values for face `f`, vertex `v` and face-vertex `fv`; with
    /// `skip_vertex`, vertex-class variables are left at zero (they travel elsewhere).
    pub fn user_at(&self, f: usize, v: usize, fv: usize, skip_vertex: bool) -> SmallVec<[f32; 4]> {
        let mut out = SmallVec::new();
        for var in &self.user {
            if skip_vertex && var.class == Class::Vertex {
                out.extend(std::iter::repeat_n(0.0, var.size));
            } else {
                out.extend(var.at(f, v, fv).iter().map(|&x| x as f32));
            }
        }
        out
    }

    /// User values at four corners, given as (face, vertex, face-vertex) indices.
    pub fn user_corners(
        &self,
        at: [(usize, usize, usize); 4],
        skip_vertex: bool,
    ) -> Option<Arc<UserCorners>> {
        let layout = self.user_layout.as_ref()?;
        Some(Arc::new(UserCorners {
            layout: layout.clone(),
            vals: at.map(|(f, v, fv)| self.user_at(f, v, fv, skip_vertex).to_vec()),
        }))
    }

    fn st_at(&self, f: usize, v: usize, fv: usize) -> Option<Vec2> {
        if let Some(st) = &self.st {
            let e = st.at(f, v, fv);
            return Some(Vec2::new(e[0] as f32, e[1] as f32));
        }
        if self.s.is_none() && self.t.is_none() {
            return None;
        }
        let s = self.s.as_ref().map_or(0.0, |x| x.at(f, v, fv)[0]);
        let t = self.t.as_ref().map_or(0.0, |x| x.at(f, v, fv)[0]);
        Some(Vec2::new(s as f32, t as f32))
    }

    pub fn corner(&self, f: usize, v: usize, fv: usize) -> Corner {
        Corner {
            pos: SmallVec::new(),
            cs: self.cs.as_ref().map(|x| v3(x.at(f, v, fv))),
            os: self.os.as_ref().map(|x| v3(x.at(f, v, fv))),
            st: self.st_at(f, v, fv),
            n: self.n.as_ref().map(|x| {
                let e = x.at(f, v, fv);
                DVec3::new(e[0], e[1], e[2])
            }),
            user: self
                .user_layout
                .as_ref()
                .map(|l| (l.clone(), self.user_at(f, v, fv, false))),
        }
    }
}

pub(super) fn finish_mesh(
    mut pieces: Vec<Arc<dyn Surface>>,
    times: SmallVec<[f64; 2]>,
) -> Result<Arc<dyn Surface>, String> {
    match pieces.len() {
        0 => Err(NO_AREA.into()),
        1 => Ok(pieces.remove(0)),
        _ => Ok(Arc::new(Mesh::new(pieces, times))),
    }
}
