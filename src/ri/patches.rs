//! Builds Patch, PatchMesh and NuPatch requests into pieces the pipeline splits and dices:
//! bilinear pieces, and Bezier patches (`geom::bezier`) for every curved form, with each
//! class of primitive variable mapped onto the pieces.
//!
//! Class counts follow the RenderMan rules: uniform is one value per patch (per knot span
//! of a NuPatch), varying one per patch corner, vertex one per control point. Facevarying
//! on these primitives counts as varying, since a patch mesh has no shared face corners
//! that could differ.

use std::sync::Arc;

use glam::{DVec3, Vec2};
use smallvec::SmallVec;

use crate::geom::bezier::{BezierPatch, Net, VertexVars};
use crate::geom::nurbs::{Knots, Span, bezier_net};
use crate::geom::patch::Bilinear;
use crate::geom::trim::{Trim, Trimmed};
use crate::geom::{CornerVars, Surface};
use crate::rib::{Class, Diagnostics, Kind, Param, Request, Type, Typed, Values};

use super::attributes::{Attributes, Basis, TextureCoords};
use super::binds::Binds;
use super::primvars::{Counts, Var, Vars, check_counts, finish_mesh, not_a, same_topology, v3};

/// Homogeneous control points (wx, wy, wz, w) of every key, `nu * nv` of them, from P,
/// Pw, or Pz (whose x and y run evenly over [0, 1] across the control grid).
fn control_points(keys: &[Request], nu: usize, nv: usize) -> Result<Vec<Vec<[f64; 4]>>, String> {
    let want = nu * nv;
    let one = |req: &Request| -> Result<Vec<[f64; 4]>, String> {
        let vals = |p: &Param, ty: Type| match &p.values {
            Values::Float(v) if p.decl.ty == ty => Ok(v.clone()),
            _ => Err(format!(
                "parameter `{}` has the wrong type ({})",
                p.name, p.decl
            )),
        };
        let pts: Vec<[f64; 4]> = if let Some(p) = req.params.get("P") {
            vals(p, Type::Point)?
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2], 1.0])
                .collect()
        } else if let Some(p) = req.params.get("Pw") {
            let v = vals(p, Type::HPoint)?;
            let pts: Vec<[f64; 4]> = v
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect();
            if let Some(i) = pts.iter().position(|c| c[3].is_nan() || c[3] <= 0.0) {
                return Err(format!(
                    "Pw point {i} has weight {}; weights must be positive",
                    pts[i][3]
                ));
            }
            pts
        } else if let Some(p) = req.params.get("Pz") {
            let v = vals(p, Type::Float)?;
            let at = |i: usize, n: usize| {
                if n > 1 {
                    i as f64 / (n - 1) as f64
                } else {
                    0.0
                }
            };
            v.iter()
                .enumerate()
                .map(|(k, &z)| [at(k % nu.max(1), nu), at(k / nu.max(1), nv), z, 1.0])
                .collect()
        } else {
            return Err("needs a \"P\", \"Pw\" or \"Pz\" parameter".into());
        };
        if pts.len() != want {
            return Err(format!("has {} control points; it needs {want}", pts.len()));
        }
        if pts.iter().flatten().any(|x| !x.is_finite()) {
            return Err("a control point is not finite".into());
        }
        Ok(pts)
    };
    keys.iter().map(one).collect()
}

/// Checks that every motion key repeats the first key's positional arguments.
/// Drops repeated keys: a still motion block is a static primitive.
fn collapse_still(pts: &mut Vec<Vec<[f64; 4]>>, times: &mut SmallVec<[f64; 2]>) {
    if pts.iter().all(|p| *p == pts[0]) {
        pts.truncate(1);
        times.clear();
    }
}

/// The matrix taking a curve's four control points in `basis` to its Bezier points.
fn to_bezier(b: &Basis) -> [[f64; 4]; 4] {
    // The inverse of the Bezier basis matrix: the Bezier points of t^3, t^2, t and 1.
    const INV: [[f64; 4]; 4] = [
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0 / 3.0, 1.0],
        [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
        [1.0, 1.0, 1.0, 1.0],
    ];
    let mut out = [[0.0; 4]; 4];
    for (i, row) in out.iter_mut().enumerate() {
        for (k, x) in row.iter_mut().enumerate() {
            *x = (0..4).map(|a| INV[i][a] * b.matrix[a * 4 + k]).sum();
        }
    }
    out
}

/// The bicubic Bezier net of 16 control points (`get(k)` gives point k, v-major).
fn cubic_net(
    get: impl Fn(usize) -> SmallVec<[f64; 8]>,
    dim: usize,
    cu: &[[f64; 4]; 4],
    cv: &[[f64; 4]; 4],
) -> Net {
    let g: Vec<SmallVec<[f64; 8]>> = (0..16).map(get).collect();
    // Along u within each control row, then along v within each column.
    let mut t = vec![0.0; 16 * dim];
    for a in 0..4 {
        for j in 0..4 {
            for b in 0..4 {
                for c in 0..dim {
                    t[(a * 4 + j) * dim + c] += cu[j][b] * g[a * 4 + b][c];
                }
            }
        }
    }
    let mut pts = vec![0.0; 16 * dim];
    for i in 0..4 {
        for j in 0..4 {
            for a in 0..4 {
                for c in 0..dim {
                    pts[(i * 4 + j) * dim + c] += cv[i][a] * t[(a * 4 + j) * dim + c];
                }
            }
        }
    }
    Net::new(3, 3, dim, pts)
}

/// Where vertex-class texture coordinates come from (st, or s and t apart) and where
/// they sit among the packed values.
#[derive(Clone, Copy)]
struct StSource<'a> {
    st: Option<&'a Var<'a>>,
    s: Option<&'a Var<'a>>,
    t: Option<&'a Var<'a>>,
    at: usize,
}

/// The vertex-class variables of a curved primitive, packed as extra values per
/// control point: where each sits, and the total count.
struct VertexLayout<'a> {
    vars: SmallVec<[(&'a Var<'a>, usize); 4]>,
    st: Option<StSource<'a>>,
    dim: usize,
    cs: Option<usize>,
    os: Option<usize>,
    n: Option<usize>,
    /// Where the user variables sit, when any is of vertex class.
    user: Option<usize>,
    all: &'a Vars<'a>,
}

impl<'a> VertexLayout<'a> {
    fn new(v: &'a Vars<'a>) -> Option<VertexLayout<'a>> {
        let vertex = |x: &'a Option<Var<'a>>| x.as_ref().filter(|x| x.class == Class::Vertex);
        let mut l = VertexLayout {
            vars: SmallVec::new(),
            st: None,
            dim: 0,
            cs: None,
            os: None,
            n: None,
            user: None,
            all: v,
        };
        for (var, slot) in [(&v.cs, 0), (&v.os, 1), (&v.n, 2)] {
            if let Some(x) = vertex(var) {
                let at = l.dim;
                match slot {
                    0 => l.cs = Some(at),
                    1 => l.os = Some(at),
                    _ => l.n = Some(at),
                }
                l.vars.push((x, at));
                l.dim += 3;
            }
        }
        let (st, s, t) = (vertex(&v.st), vertex(&v.s), vertex(&v.t));
        if st.is_some() || s.is_some() || t.is_some() {
            l.st = Some(StSource {
                st,
                s,
                t,
                at: l.dim,
            });
            l.dim += 2;
        }
        if let Some(layout) = &v.user_layout
            && v.user.iter().any(|x| x.class == Class::Vertex)
        {
            l.user = Some(l.dim);
            l.dim += layout.dim;
        }
        (l.dim > 0).then_some(l)
    }

    /// The packed values of control point `k`.
    fn point(&self, k: usize) -> SmallVec<[f64; 8]> {
        let mut out: SmallVec<[f64; 8]> = SmallVec::from_elem(0.0, self.dim);
        for (var, at) in &self.vars {
            out[*at..*at + 3].copy_from_slice(var.at(0, k, k));
        }
        if let Some(StSource { st, s, t, at }) = self.st {
            if let Some(st) = st {
                out[at..at + 2].copy_from_slice(st.at(0, k, k));
            } else {
                out[at] = s.map_or(0.0, |x| x.at(0, k, k)[0]);
                out[at + 1] = t.map_or(0.0, |x| x.at(0, k, k)[0]);
            }
        }
        if let Some(mut at) = self.user {
            // Only the vertex-class ones; the rest come bilinear from the corners and
            // are added to these zeros.
            for var in &self.all.user {
                if var.class == Class::Vertex {
                    for (o, &x) in out[at..at + var.size].iter_mut().zip(var.at(0, k, k)) {
                        *o = x;
                    }
                }
                at += var.size;
            }
        }
        out
    }

    fn with_net(&self, net: Net) -> Arc<VertexVars> {
        Arc::new(VertexVars {
            net,
            cs: self.cs,
            os: self.os,
            st: self.st.map(|s| s.at),
            n: self.n,
            user: self
                .user
                .zip(self.all.user_layout.clone())
                .map(|(at, layout)| (layout, at)),
        })
    }
}

/// The corner values of one patch from its uniform index `f` and the varying indices of
/// its four corners. Vertex-class variables are left out when `curved` (they travel on
/// their own net); `st` defaults to the patch's place in the whole primitive.
fn corner_vars(
    vars: &Vars,
    f: usize,
    idx: [usize; 4],
    st_default: [Vec2; 4],
    curved: bool,
) -> CornerVars {
    let pick = |x: &Option<Var<'_>>| -> bool {
        x.as_ref()
            .is_some_and(|x| !(curved && x.class == Class::Vertex))
    };
    let at = |x: &Option<Var<'_>>, k: usize| -> Vec<f64> {
        x.as_ref().expect("picked").at(f, idx[k], idx[k]).to_vec()
    };
    let st = if pick(&vars.st) {
        [0, 1, 2, 3].map(|k| {
            let e = at(&vars.st, k);
            Vec2::new(e[0] as f32, e[1] as f32)
        })
    } else {
        [0, 1, 2, 3].map(|k| {
            let s = if pick(&vars.s) {
                at(&vars.s, k)[0] as f32
            } else {
                st_default[k].x
            };
            let t = if pick(&vars.t) {
                at(&vars.t, k)[0] as f32
            } else {
                st_default[k].y
            };
            Vec2::new(s, t)
        })
    };
    CornerVars {
        user: vars.user_corners(idx.map(|i| (f, i, i)), curved),
        cs: pick(&vars.cs).then(|| [0, 1, 2, 3].map(|k| v3(&at(&vars.cs, k)))),
        os: pick(&vars.os).then(|| [0, 1, 2, 3].map(|k| v3(&at(&vars.os, k)))),
        st,
        n: pick(&vars.n).then(|| {
            [0, 1, 2, 3].map(|k| {
                let e = at(&vars.n, k);
                DVec3::new(e[0], e[1], e[2])
            })
        }),
        // Each patch of a mesh has its own u and v, 0 to 1.
        uv: Default::default(),
    }
}

/// The shape of a patch mesh: control counts, periodicity and patch stepping.
struct MeshShape {
    nu: usize,
    nv: usize,
    uper: bool,
    vper: bool,
    cubic: bool,
    ustep: usize,
    vstep: usize,
}

impl MeshShape {
    /// Patches in one direction of `n` control points.
    fn count(&self, n: usize, periodic: bool, step: usize, which: &str) -> Result<usize, String> {
        let (n, step) = (n as i64, step as i64);
        if !self.cubic {
            return match (periodic, n) {
                (false, n) if n >= 2 => Ok(n as usize - 1),
                (true, n) if n >= 2 => Ok(n as usize),
                _ => Err(format!(
                    "n{which} must be at least 2 for a bilinear mesh, not {n}"
                )),
            };
        }
        let ok = if periodic {
            n >= step && n % step == 0
        } else {
            n >= 4 && (n - 4) % step == 0
        };
        if !ok {
            let rule = if periodic {
                format!("a multiple of the {which} step ({step})")
            } else {
                format!("4 plus a multiple of the {which} step ({step})")
            };
            return Err(format!("n{which} ({n}) must be {rule}"));
        }
        Ok(if periodic {
            n / step
        } else {
            (n - 4) / step + 1
        } as usize)
    }

    fn patches(&self) -> Result<(usize, usize), String> {
        Ok((
            self.count(self.nu, self.uper, self.ustep, "u")?,
            self.count(self.nv, self.vper, self.vstep, "v")?,
        ))
    }
}

/// Every piece of a patch mesh (a single Patch is a 1 x 1 mesh).
fn mesh_pieces(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    shape: MeshShape,
    basis: &(Basis, Basis),
    tc: Option<TextureCoords>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Arc<dyn Surface>, String> {
    same_topology(keys)?;
    let (nup, nvp) = shape.patches()?;
    let vary_u = if shape.uper { nup } else { nup + 1 };
    let vary_v = if shape.vper { nvp } else { nvp + 1 };
    check_counts(
        &keys[0],
        Counts {
            uniform: nup * nvp,
            varying: vary_u * vary_v,
            vertex: shape.nu * shape.nv,
            facevarying: vary_u * vary_v,
        },
        binds,
        diags,
    )?;
    let mut pts = control_points(keys, shape.nu, shape.nv)?;
    collapse_still(&mut pts, &mut times);
    let rational = keys[0].params.get("Pw").is_some() && keys[0].params.get("P").is_none();
    let vars = Vars::new(&keys[0].params, binds)?;
    let layout = if shape.cubic {
        VertexLayout::new(&vars)
    } else {
        None
    };
    let (cu, cv) = (to_bezier(&basis.0), to_bezier(&basis.1));
    let ctrl = |pu: usize, pv: usize, i: usize, j: usize, step: (usize, usize)| {
        ((pv * step.1 + j) % shape.nv) * shape.nu + (pu * step.0 + i) % shape.nu
    };
    let mut pieces: Vec<Arc<dyn Surface>> = Vec::with_capacity(nup * nvp);
    for pv in 0..nvp {
        for pu in 0..nup {
            let f = pv * nup + pu;
            let corner = |a: usize, b: usize| ((pv + b) % vary_v) * vary_u + (pu + a) % vary_u;
            let idx = [corner(0, 0), corner(1, 0), corner(0, 1), corner(1, 1)];
            let param = |a: usize, b: usize| {
                let uv = Vec2::new((pu + a) as f32 / nup as f32, (pv + b) as f32 / nvp as f32);
                tc.map_or(uv, |tc| tc.at(uv))
            };
            let st_default = [param(0, 0), param(1, 0), param(0, 1), param(1, 1)];
            let cvars = corner_vars(&vars, f, idx, st_default, shape.cubic);
            if shape.cubic {
                let step = (shape.ustep, shape.vstep);
                let cp = |k: usize| ctrl(pu, pv, k % 4, k / 4, step);
                let nets = pts
                    .iter()
                    .map(|key| {
                        let mut net = cubic_net(|k| SmallVec::from_slice(&key[cp(k)]), 4, &cu, &cv);
                        if !rational {
                            // A basis whose functions do not sum to one (hermite, power)
                            // would turn w = 1 into a varying weight; P has none.
                            net.pts.chunks_exact_mut(4).for_each(|p| p[3] = 1.0);
                        }
                        net
                    })
                    .collect();
                let vertex = layout
                    .as_ref()
                    .map(|l| l.with_net(cubic_net(|k| l.point(cp(k)), l.dim, &cu, &cv)));
                pieces.push(Arc::new(BezierPatch {
                    keys: nets,
                    times: times.clone(),
                    vars: cvars,
                    vertex,
                }));
            } else {
                let cp = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(i, j)| ctrl(pu, pv, i, j, (1, 1)));
                let quads = pts
                    .iter()
                    .map(|key| {
                        cp.map(|k| {
                            let h = key[k];
                            DVec3::new(h[0], h[1], h[2]) / h[3]
                        })
                    })
                    .collect();
                pieces.push(Arc::new(Bilinear::new(quads, times.clone(), cvars)));
            }
        }
    }
    finish_mesh(pieces, times)
}

fn patch_type(name: &str) -> Result<bool, String> {
    match name {
        "bilinear" => Ok(false),
        "bicubic" => Ok(true),
        other => Err(format!(
            "unknown patch type \"{other}\" (bilinear or bicubic)"
        )),
    }
}

fn wrap(name: &str) -> Result<bool, String> {
    match name {
        "periodic" => Ok(true),
        "nonperiodic" => Ok(false),
        other => Err(format!(
            "unknown wrap mode \"{other}\" (periodic or nonperiodic)"
        )),
    }
}

pub fn patch(
    keys: &[Request],
    times: SmallVec<[f64; 2]>,
    attrs: &Attributes,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Arc<dyn Surface>, String> {
    let Typed::Patch { ty } = keys[0].typed() else {
        return Err(not_a(&keys[0], Kind::Patch));
    };
    let cubic = patch_type(ty)?;
    let n = if cubic { 4 } else { 2 };
    let shape = MeshShape {
        nu: n,
        nv: n,
        uper: false,
        vper: false,
        cubic,
        ustep: 3,
        vstep: 3,
    };
    mesh_pieces(
        keys,
        times,
        shape,
        &attrs.basis,
        attrs.texture_coords,
        binds,
        diags,
    )
}

pub fn patch_mesh(
    keys: &[Request],
    times: SmallVec<[f64; 2]>,
    attrs: &Attributes,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Arc<dyn Surface>, String> {
    let basis = &attrs.basis;
    let r = &keys[0];
    let Typed::PatchMesh {
        ty,
        nu,
        uwrap,
        nv,
        vwrap,
    } = r.typed()
    else {
        return Err(not_a(r, Kind::PatchMesh));
    };
    let cubic = patch_type(ty)?;
    if nu < 1 || nv < 1 {
        return Err(format!("nu and nv must be positive, not {nu} and {nv}"));
    }
    let shape = MeshShape {
        nu: nu as usize,
        nv: nv as usize,
        uper: wrap(uwrap)?,
        vper: wrap(vwrap)?,
        cubic,
        ustep: basis.0.step.max(1) as usize,
        vstep: basis.1.step.max(1) as usize,
    };
    mesh_pieces(
        keys,
        times,
        shape,
        basis,
        attrs.texture_coords,
        binds,
        diags,
    )
}

/// A NuPatch, its knot spans as Bezier patches; under trim curves (`attrs.trim`), spans
/// the trim cuts away whole are left out and spans a loop crosses are `Trimmed`.
pub fn nu_patch(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    attrs: &Attributes,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Arc<dyn Surface>, String> {
    same_topology(keys)?;
    let r = &keys[0];
    let Typed::NuPatch {
        nu,
        uorder,
        uknot,
        umin,
        umax,
        nv,
        vorder,
        vknot,
        vmin,
        vmax,
    } = r.typed()
    else {
        return Err(not_a(r, Kind::NuPatch));
    };
    let count = |n: i32, what: &str| -> Result<usize, String> {
        if n < 1 {
            return Err(format!("{what} must be positive, not {n}"));
        }
        Ok(n as usize)
    };
    let (nu, nv) = (count(nu, "nu")?, count(nv, "nv")?);
    let u = Knots {
        order: count(uorder, "uorder")?,
        knots: uknot,
        min: umin,
        max: umax,
    };
    let v = Knots {
        order: count(vorder, "vorder")?,
        knots: vknot,
        min: vmin,
        max: vmax,
    };
    u.validate(nu, "u")?;
    v.validate(nv, "v")?;
    let (pu, pv) = (u.degree(), v.degree());
    let (segs_u, segs_v) = (nu - pu, nv - pv);
    check_counts(
        r,
        Counts {
            uniform: segs_u * segs_v,
            varying: (segs_u + 1) * (segs_v + 1),
            vertex: nu * nv,
            facevarying: (segs_u + 1) * (segs_v + 1),
        },
        binds,
        diags,
    )?;
    let mut pts = control_points(keys, nu, nv)?;
    collapse_still(&mut pts, &mut times);
    let flat: Vec<Vec<f64>> = pts
        .iter()
        .map(|k| k.iter().flatten().copied().collect())
        .collect();
    let vars = Vars::new(&r.params, binds)?;
    let layout = VertexLayout::new(&vars);
    let vertex_flat: Option<Vec<f64>> = layout
        .as_ref()
        .map(|l| (0..nu * nv).flat_map(|k| l.point(k)).collect());
    let (spans_u, spans_v) = (u.spans(nu), v.spans(nv));
    let norm = |k: &Knots, x: f64| ((x - k.min) / (k.max - k.min)) as f32;
    let mut pieces: Vec<Arc<dyn Surface>> = Vec::with_capacity(spans_u.len() * spans_v.len());
    let trim = attrs.trim.as_ref().map(|loops| Trim {
        loops: loops.clone(),
        sense: attrs.trim_sense,
    });
    let mut removed = None;
    for sv in &spans_v {
        for su in &spans_u {
            let (iu, iv) = (su.s - pu, sv.s - pv);
            let f = iv * segs_u + iu;
            let corner = |a: usize, b: usize| (iv + b) * (segs_u + 1) + iu + a;
            let idx = [corner(0, 0), corner(1, 0), corner(0, 1), corner(1, 1)];
            // Varying values sit at the span's knots; a clipped span takes its share.
            let frac = |k: &Knots, s: &Span, x: f64| {
                let (k0, k1) = (k.knots[s.s], k.knots[s.s + 1]);
                (x - k0) / (k1 - k0)
            };
            let full_st = {
                let (k0u, k1u) = (u.knots[su.s], u.knots[su.s + 1]);
                let (k0v, k1v) = (v.knots[sv.s], v.knots[sv.s + 1]);
                let p = |x: f64, y: f64| {
                    let uv = Vec2::new(norm(&u, x), norm(&v, y));
                    attrs.texture_coords.map_or(uv, |tc| tc.at(uv))
                };
                [p(k0u, k0v), p(k1u, k0v), p(k0u, k1v), p(k1u, k1v)]
            };
            let cvars = corner_vars(&vars, f, idx, full_st, true).sub(
                frac(&u, su, su.a),
                frac(&u, su, su.b),
                frac(&v, sv, sv.a),
                frac(&v, sv, sv.b),
            );
            let keys = flat
                .iter()
                .map(|k| Net::new(pu, pv, 4, bezier_net(&u, &v, nu, k, 4, *su, *sv)))
                .collect();
            let vertex = layout.as_ref().zip(vertex_flat.as_ref()).map(|(l, vf)| {
                l.with_net(Net::new(
                    pu,
                    pv,
                    l.dim,
                    bezier_net(&u, &v, nu, vf, l.dim, *su, *sv),
                ))
            });
            let span: Arc<dyn Surface> = Arc::new(BezierPatch {
                keys,
                times: times.clone(),
                vars: cvars,
                vertex,
            });
            match &trim {
                None => pieces.push(span),
                Some(trim) => {
                    let rect = [su.a, su.b, sv.a, sv.b];
                    match Trimmed::piece(span.clone(), rect, trim) {
                        Some(piece) => pieces.push(piece),
                        // Kept (hidden whole) only if every span is cut away, so that
                        // the request still makes a surface.
                        None => {
                            removed.get_or_insert((span, rect));
                        }
                    }
                }
            }
        }
    }
    if pieces.is_empty()
        && let (Some((span, rect)), Some(trim)) = (removed, &trim)
    {
        pieces.push(Trimmed::hidden(span, rect, trim));
    }
    finish_mesh(pieces, times)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve of each basis matches its power form once converted to Bezier points.
    #[test]
    fn basis_conversion_keeps_the_curve() {
        for name in ["bezier", "b-spline", "catmull-rom", "hermite", "power"] {
            let b = Basis::named(name).unwrap();
            let g = [0.3, -1.2, 2.0, 0.7];
            let c = to_bezier(&b);
            let bz: Vec<f64> = (0..4)
                .map(|i| (0..4).map(|k| c[i][k] * g[k]).sum())
                .collect();
            for s in 0..=10 {
                let t = s as f64 / 10.0;
                let tp = [t * t * t, t * t, t, 1.0];
                let want: f64 = (0..4)
                    .map(|k| (0..4).map(|a| tp[a] * b.matrix[a * 4 + k]).sum::<f64>() * g[k])
                    .sum();
                let bern = [
                    (1.0 - t).powi(3),
                    3.0 * t * (1.0 - t).powi(2),
                    3.0 * t * t * (1.0 - t),
                    t.powi(3),
                ];
                let got: f64 = (0..4).map(|i| bern[i] * bz[i]).sum();
                assert!((got - want).abs() < 1e-12, "{name} at {t}: {got} vs {want}");
            }
        }
    }
}
