//! The built-in surface shaders and light sources, evaluated at grid vertices in camera
//! space. Colours follow RenderMan's convention: `Ci` is premultiplied by `Oi`.

use glam::{DMat4, Vec2, Vec3};

use super::aov::AovSet;
use super::camera::Camera;
use crate::geom::{Diced, Moves};
use crate::ri::{Attributes, Chain, Light, LightKind, SurfaceShader};
use crate::sl;

/// What one vertex is shaded with.
pub struct ShadeInput {
    pub p: Vec3,
    /// Unit normal, already oriented.
    pub n: Vec3,
    /// Unit viewing direction from the eye to `p`.
    pub i: Vec3,
    pub cs: Vec3,
    pub os: Vec3,
    pub st: Vec2,
}

fn faceforward(n: Vec3, i: Vec3) -> Vec3 {
    if n.dot(i) < 0.0 { n } else { -n }
}

/// Direction to the light (unit) and its colour at `p`; None for ambient lights.
fn illuminance(l: &Light, p: Vec3) -> Option<(Vec3, Vec3)> {
    match &l.kind {
        // Shader lights are run by `shade_grid_sl`, which every grid they light takes.
        LightKind::Ambient | LightKind::Program(_) => None,
        LightKind::Distant { dir } => Some((-*dir, l.color)),
        LightKind::Point { pos } => {
            let d = *pos - p;
            let d2 = d.length_squared().max(1e-30);
            Some((d / d2.sqrt(), l.color / d2))
        }
        LightKind::Spot {
            pos,
            dir,
            cos_outer,
            cos_inner,
            beam,
        } => {
            let d = *pos - p;
            let d2 = d.length_squared().max(1e-30);
            let ldir = d / d2.sqrt();
            let cosang = (-ldir).dot(*dir);
            if cosang <= *cos_outer {
                return Some((ldir, Vec3::ZERO));
            }
            let edge = if cos_inner > cos_outer {
                let t = ((cosang - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
                t * t * (3.0 - 2.0 * t)
            } else {
                1.0
            };
            Some((ldir, l.color * cosang.max(0.0).powf(*beam) * edge / d2))
        }
    }
}

fn ambient(lights: &[&Light]) -> Vec3 {
    lights
        .iter()
        .filter(|l| l.kind == LightKind::Ambient)
        .map(|l| l.color)
        .sum()
}

fn diffuse(lights: &[&Light], p: Vec3, nf: Vec3) -> Vec3 {
    let mut c = Vec3::ZERO;
    for l in lights {
        if let Some((ld, cl)) = illuminance(l, p) {
            c += cl * nf.dot(ld).max(0.0);
        }
    }
    c
}

fn specular(lights: &[&Light], p: Vec3, nf: Vec3, v: Vec3, roughness: f32) -> Vec3 {
    let mut c = Vec3::ZERO;
    let e = 1.0 / roughness.max(1e-4);
    for l in lights {
        if let Some((ld, cl)) = illuminance(l, p) {
            if nf.dot(ld) <= 0.0 {
                continue;
            }
            let h = (ld + v).normalize_or_zero();
            c += cl * nf.dot(h).max(0.0).powf(e);
        }
    }
    c
}

/// Shades one vertex; returns (Ci, Oi).
pub fn shade(shader: &SurfaceShader, lights: &[&Light], s: &ShadeInput) -> (Vec3, Vec3) {
    let os = s.os;
    let ci = match *shader {
        SurfaceShader::Constant => s.cs,
        SurfaceShader::Matte { ka, kd } => {
            let nf = faceforward(s.n, s.i);
            s.cs * (ka * ambient(lights) + kd * diffuse(lights, s.p, nf))
        }
        SurfaceShader::Plastic {
            ka,
            kd,
            ks,
            roughness,
            specular: sc,
        } => {
            let nf = faceforward(s.n, s.i);
            let v = -s.i;
            s.cs * (ka * ambient(lights) + kd * diffuse(lights, s.p, nf))
                + sc * ks * specular(lights, s.p, nf, v, roughness)
        }
        SurfaceShader::Metal { ka, ks, roughness } => {
            let nf = faceforward(s.n, s.i);
            s.cs * (ka * ambient(lights) + ks * specular(lights, s.p, nf, -s.i, roughness))
        }
        SurfaceShader::Default => {
            let d = s.n.dot(s.i).abs();
            s.cs * (0.2 + 0.8 * d)
        }
        SurfaceShader::ShowN => s.n * 0.5 + Vec3::splat(0.5),
        SurfaceShader::ShowSt => Vec3::new(s.st.x, s.st.y, 0.0),
        // Run a grid at a time by `shade_grid_sl`, never here.
        SurfaceShader::Program(_) => s.cs,
    };
    (ci * os, os)
}

/// Shades a whole grid through the Shading Language: a shader surface, or a built-in
/// surface lit by a shader light (its standard shader from shaders/ then runs in its
/// place, with the same parameters). None when the built-in per-vertex path applies.
/// `n_at` gives vertex normals (unit, oriented); `p0` the camera-space positions;
/// `displaced` what the displacement shader left (its parameters are messages here).
#[allow(clippy::too_many_arguments)]
pub fn shade_grid_sl(
    cam: &Camera,
    attrs: &Attributes,
    xform: &Chain,
    lights: &[&Light],
    diced: &Diced,
    p0: &[Vec3],
    n_at: &dyn Fn(usize) -> Vec3,
    displaced: Option<&Displaced>,
    aovs: &AovSet,
) -> Option<Shaded> {
    let sl_lights = lights
        .iter()
        .any(|l| matches!(l.kind, LightKind::Program(_)));
    let surface = match &*attrs.surface {
        SurfaceShader::Program(b) => bound_instance(b, diced),
        other if sl_lights || attrs.atmosphere_shader.is_some() => builtin_instance(other)?,
        _ => return None,
    };
    let mut grid = shading_grid(cam, attrs, xform, diced, p0, n_at, &surface);
    // The surface and its lights read the displacement's parameters.
    let from_displacement = displaced.map_or(Vec::new(), |d| d.messages.clone());
    grid.messages = from_displacement.clone();
    let instances: Vec<&sl::Instance> = lights
        .iter()
        .filter_map(|l| match &l.kind {
            LightKind::Program(b) => Some(&b.instance),
            _ => None,
        })
        .collect();
    let mut set = sl::ProgramLights::new(instances);
    set.fixed = lights
        .iter()
        .filter(|l| !matches!(l.kind, LightKind::Program(_)))
        .map(|l| builtin_light(l, p0))
        .collect();
    let to_camera = cam.object_to_camera(xform, cam.shutter.0);
    let per_point = per_point_params(&surface, diced, &to_camera);
    let refs: Vec<(&str, &[f32])> = per_point
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let r = sl::run(&surface, &grid, &mut set, &refs);
    report(
        r.warnings.iter().chain(&set.warnings),
        &r.printed,
        &set.printed,
    );
    let n = p0.len();
    // The surface's outputs, before the atmosphere runs (Ci and Oi are taken after it,
    // as the image has them).
    let outputs: Vec<Option<Vec<f32>>> = aovs
        .list
        .iter()
        .map(|a| shader_output(&r, &a.name, a.comps))
        .collect();
    let (mut ci, mut oi) = (r.global("Ci"), r.global("Oi"));
    // The atmosphere sees the surface's Ci and Oi and changes them, and reads the
    // surface's parameters with surface().
    if let Some(atmo) = &attrs.atmosphere_shader {
        let mut g = grid;
        g.messages = r.messages();
        g.messages.extend(from_displacement);
        for (name, v) in [("Ci", &ci), ("Oi", &oi)] {
            if let Some(v) = v {
                g.set(name, v.clone());
            }
        }
        let inst = bound_instance(atmo, diced);
        let a = sl::run(&inst, &g, &mut sl::NoLights, &[]);
        report(a.warnings.iter(), &a.printed, &[]);
        ci = a.global("Ci").or(ci);
        oi = a.global("Oi").or(oi);
    }
    let read = |v: Option<Vec<f32>>, default: Vec3| -> Vec<Vec3> {
        match v {
            Some(v) if v.len() >= 3 * n => (0..n)
                .map(|i| Vec3::new(v[i], v[n + i], v[2 * n + i]))
                .collect(),
            _ => vec![default; n],
        }
    };
    let (ci, oi) = (read(ci, Vec3::ZERO), read(oi, Vec3::ONE));
    let (aov, wrote) = aov_values(
        aovs,
        &AovPoints {
            cam,
            attrs,
            diced,
            p0,
            n_at,
        },
        (&ci, &oi),
        |k| outputs[k].as_deref(),
    );
    Some(Shaded { ci, oi, aov, wrote })
}

/// What shading leaves at a grid's vertices: colour and opacity and, in a frame with
/// arbitrary outputs, their values (`AovSet::width` a vertex, vertex after vertex) and
/// which of the variables a shader wrote.
pub struct Shaded {
    pub ci: Vec<Vec3>,
    pub oi: Vec<Vec3>,
    pub aov: Vec<f32>,
    pub wrote: Vec<bool>,
}

/// What a run left in variable `name` of `comps` scalars, component-major, one per
/// point: an output parameter of that name and size, or else a global the shader used.
fn shader_output(r: &sl::RunResult, name: &str, comps: usize) -> Option<Vec<f32>> {
    if let Some(p) = r.program.param(name) {
        let fits = p.output
            && p.ty.array.is_none()
            && p.ty.base != sl::types::Base::String
            && p.ty.base.comps() == comps;
        return if fits { r.param(name) } else { None };
    }
    if name == "Ci" || name == "Oi" {
        return None;
    }
    r.global(name).filter(|v| v.len() == comps * r.n)
}

/// The grid a frame's outputs are read from when no shader wrote them: the globals as
/// the grid's vertices have them at shutter open.
pub struct AovPoints<'a> {
    pub cam: &'a Camera,
    pub attrs: &'a Attributes,
    pub diced: &'a Diced,
    pub p0: &'a [Vec3],
    pub n_at: &'a dyn Fn(usize) -> Vec3,
}

impl AovPoints<'_> {
    /// Global `name` at vertex `i` (three scalars; a float in the first), None for a name
    /// that is not one of the globals an output can name (`aov::is_global`).
    fn global(&self, name: &str, i: usize) -> Option<[f32; 3]> {
        let d = self.diced;
        let uv = || {
            let w = d.nu + 1;
            let [u0, u1, v0, v1] = d.uv.0;
            let (du, dv) = (
                (u1 - u0) / d.nu.max(1) as f32,
                (v1 - v0) / d.nv.max(1) as f32,
            );
            (u0 + (i % w) as f32 * du, v0 + (i / w) as f32 * dv)
        };
        let v3 = |v: Vec3| Some(v.to_array());
        let f = |x: f32| Some([x, 0.0, 0.0]);
        match name {
            "P" => v3(self.p0[i]),
            "N" | "Ng" => v3((self.n_at)(i)),
            "I" if self.cam.perspective => v3(self.p0[i]),
            "I" => v3(Vec3::new(0.0, 0.0, self.p0[i].z)),
            "Cs" => v3(d.cs.as_ref().map_or(self.attrs.color, |c| c[i])),
            "Os" => v3(d.os.as_ref().map_or(self.attrs.opacity, |c| c[i])),
            "s" => f(d.st_at(i).x),
            "t" => f(d.st_at(i).y),
            "u" => f(uv().0),
            "v" => f(uv().1),
            _ => None,
        }
    }
}

/// The frame's output variables at each vertex, vertex after vertex, and which a shader
/// wrote: `Ci` and `Oi` as the image has them, what `from_shader(k)` gives for variable
/// `k` (component-major), or else the global of that name; a variable none of these
/// gives is 0 at every vertex.
pub fn aov_values<'a>(
    aovs: &AovSet,
    pts: &AovPoints,
    (ci, oi): (&[Vec3], &[Vec3]),
    from_shader: impl Fn(usize) -> Option<&'a [f32]>,
) -> (Vec<f32>, Vec<bool>) {
    let (n, w) = (pts.p0.len(), aovs.width);
    let mut out = vec![0.0f32; n * w];
    let mut wrote = vec![false; aovs.list.len()];
    for (k, a) in aovs.list.iter().enumerate() {
        let slot = |i: usize| i * w + a.at..i * w + a.at + a.comps;
        match a.name.as_str() {
            name @ ("Ci" | "Oi") => {
                let src = if name == "Ci" { ci } else { oi };
                for (i, c) in src.iter().enumerate() {
                    out[slot(i)].copy_from_slice(&c.to_array()[..a.comps]);
                }
            }
            name => {
                if let Some(v) = from_shader(k) {
                    for i in 0..n {
                        for (c, o) in out[slot(i)].iter_mut().enumerate() {
                            *o = v[c * n + i];
                        }
                    }
                } else if super::aov::is_global(name) {
                    for i in 0..n {
                        let g = pts.global(name, i).unwrap_or_default();
                        out[slot(i)].copy_from_slice(&g[..a.comps]);
                    }
                } else {
                    continue;
                }
            }
        }
        wrote[k] = true;
    }
    (out, wrote)
}

/// The surface's instance, compiled again with the parameters that primitive variables
/// give per vertex made varying (a constant or uniform variable is the same over the
/// grid: the parameter stays uniform and takes it as it is).
fn bound_instance(b: &sl::bind::Bound, diced: &Diced) -> sl::Instance {
    let names: Vec<String> = diced
        .user
        .iter()
        .flat_map(|g| g.layout.vars.iter())
        .filter(|v| {
            v.varies
                && b.instance.program.param(&v.name).is_some_and(|p| {
                    !p.ty.varying && !p.declared_uniform && p.ty.base != sl::types::Base::String
                })
        })
        .map(|v| v.name.clone())
        .collect();
    if names.is_empty() {
        return b.instance.clone();
    }
    b.with_varying(&names)
        .unwrap_or_else(|_| b.instance.clone())
}

/// A built-in surface as its standard shader, for grids lit by shader lights.
fn builtin_instance(s: &SurfaceShader) -> Option<sl::Instance> {
    use sl::run::Value::Floats;
    let (name, params): (&str, Vec<(&str, Vec<f32>)>) = match *s {
        SurfaceShader::Constant => ("constant", vec![]),
        SurfaceShader::Matte { ka, kd } => ("matte", vec![("Ka", vec![ka]), ("Kd", vec![kd])]),
        SurfaceShader::Plastic {
            ka,
            kd,
            ks,
            roughness,
            specular,
        } => (
            "plastic",
            vec![
                ("Ka", vec![ka]),
                ("Kd", vec![kd]),
                ("Ks", vec![ks]),
                ("roughness", vec![roughness]),
                ("specularcolor", specular.to_array().to_vec()),
            ],
        ),
        SurfaceShader::Metal { ka, ks, roughness } => (
            "metal",
            vec![
                ("Ka", vec![ka]),
                ("Ks", vec![ks]),
                ("roughness", vec![roughness]),
            ],
        ),
        SurfaceShader::Default => ("defaultsurface", vec![]),
        _ => return None,
    };
    let mut inst = sl::Instance::new(sl::bind::embedded(name)?);
    for (k, v) in params {
        inst.set(k, Floats(v)).ok()?;
    }
    Some(inst)
}

/// Values of the shader's parameters from primitive variables of their names: per point
/// (component-major, array elements one after another) for a varying parameter, one
/// value for a uniform one (which takes only variables that do not vary over a grid).
/// Points, vectors and normals are moved from object space by `to_camera`.
fn per_point_params(
    inst: &sl::Instance,
    diced: &Diced,
    to_camera: &DMat4,
) -> Vec<(String, Vec<f32>)> {
    let n = diced.verts();
    let normal_m = glam::DMat3::from_mat4(*to_camera).inverse().transpose();
    let mut out = Vec::new();
    for group in &diced.user {
        let d = group.layout.dim;
        for var in &group.layout.vars {
            let Some(p) = inst.program.param(&var.name) else {
                continue;
            };
            let (comps, len) = (p.ty.base.comps(), p.ty.array.unwrap_or(1) as usize);
            if p.ty.base == sl::types::Base::String
                || comps * len != var.size
                || (!p.ty.varying && var.varies)
            {
                continue;
            }
            let lanes = if p.ty.varying { n } else { 1 };
            let mut v = vec![0.0; var.size * lanes];
            for i in 0..lanes {
                let Some(src) = group.vals.get(i * d + var.at..i * d + var.at + var.size) else {
                    continue;
                };
                for (e, x) in src.chunks_exact(comps).enumerate() {
                    let x = match (var.moves, x) {
                        (Moves::Not, _) | (_, [_]) => x.to_vec(),
                        (m, x) => {
                            let q = glam::DVec3::new(x[0] as f64, x[1] as f64, x[2] as f64);
                            let q = match m {
                                Moves::Point => to_camera.project_point3(q),
                                Moves::Vector => to_camera.transform_vector3(q),
                                _ => normal_m * q,
                            };
                            vec![q.x as f32, q.y as f32, q.z as f32]
                        }
                    };
                    for (c, &xc) in x.iter().enumerate() {
                        v[(e * comps + c) * lanes + i] = xc;
                    }
                }
            }
            out.push((var.name.clone(), v));
        }
    }
    out
}

/// The globals of a grid at its shutter-open position, and the named spaces.
fn shading_grid(
    cam: &Camera,
    attrs: &Attributes,
    xform: &Chain,
    diced: &Diced,
    p0: &[Vec3],
    n_at: &dyn Fn(usize) -> Vec3,
    surface: &sl::Instance,
) -> sl::ShadingGrid {
    let n = p0.len();
    let (w, h) = (diced.nu + 1, diced.nv + 1);
    let mut g = sl::ShadingGrid::new(n);
    g.shape = (w * h == n).then_some((w, h));
    let uses = |name: &str| surface.program.global(name).is_some();
    let triples = |f: &dyn Fn(usize) -> Vec3| -> Vec<f32> {
        let mut v = vec![0.0; 3 * n];
        for i in 0..n {
            let x = f(i);
            v[i] = x.x;
            v[n + i] = x.y;
            v[2 * n + i] = x.z;
        }
        v
    };
    g.set("P", triples(&|i| p0[i]));
    let normals = triples(n_at);
    g.set("Ng", normals.clone());
    g.set("N", normals);
    g.set(
        "I",
        triples(&|i| {
            if cam.perspective {
                p0[i]
            } else {
                Vec3::new(0.0, 0.0, p0[i].z)
            }
        }),
    );
    g.set("E", vec![0.0; 3]);
    g.set(
        "Cs",
        match &diced.cs {
            Some(c) => triples(&|i| c[i]),
            None => attrs.color.to_array().to_vec(),
        },
    );
    g.set(
        "Os",
        match &diced.os {
            Some(c) => triples(&|i| c[i]),
            None => attrs.opacity.to_array().to_vec(),
        },
    );
    // u and v are the primitive's parameters: this grid spans `diced.uv` of them.
    let (nu, nv) = (diced.nu.max(1) as f32, diced.nv.max(1) as f32);
    let [u0, u1, v0, v1] = diced.uv.0;
    let (du, dv) = ((u1 - u0) / nu, (v1 - v0) / nv);
    g.set("u", (0..n).map(|i| u0 + (i % w) as f32 * du).collect());
    g.set("v", (0..n).map(|i| v0 + (i / w) as f32 * dv).collect());
    g.set("du", vec![du]);
    g.set("dv", vec![dv]);
    if uses("s") || uses("t") {
        let st: Vec<Vec2> = (0..n).map(|i| diced.st_at(i)).collect();
        g.set("s", st.iter().map(|v| v.x).collect());
        g.set("t", st.iter().map(|v| v.y).collect());
    }
    if (uses("dPdu") || uses("dPdv")) && w * h == n {
        // Differences between grid neighbours (central inside, one-sided at the edges),
        // per unit of u and v.
        let diff = |i: usize, along_u: bool| -> Vec3 {
            let (len, pos, stride, step) = if along_u {
                (w, i % w, 1, du)
            } else {
                (h, i / w, w, dv)
            };
            if len < 2 {
                return Vec3::ZERO;
            }
            let lo = if pos > 0 { i - stride } else { i };
            let hi = if pos + 1 < len { i + stride } else { i };
            let span = ((hi - lo) / stride) as f32 * step;
            (p0[hi] - p0[lo]) / span
        };
        g.set("dPdu", triples(&|i| diff(i, true)));
        g.set("dPdv", triples(&|i| diff(i, false)));
    }
    g.set("time", vec![cam.shutter.0 as f32]);
    g.spaces = spaces(cam, xform);
    g.clipping = [cam.near as f32, cam.far as f32];
    g
}

/// RSL's row-vector matrix of a column-vector transform.
fn rsl(m: DMat4) -> [f32; 16] {
    let a = m.to_cols_array();
    std::array::from_fn(|k| a[k] as f32)
}

/// From camera ("current") to world, object, raster, NDC and screen space at shutter
/// open. Screen space is NDC mapped to [-1, 1] with y up (the screen window's aspect is
/// not applied).
fn spaces(cam: &Camera, xform: &Chain) -> Vec<(String, [f32; 16])> {
    let t = cam.shutter.0;
    let world = cam.world_to_camera.at(t).inverse();
    let object = cam.object_to_camera(xform, t).inverse();
    let (near, far) = (cam.near, cam.far.max(cam.near + 1e-6));
    let raster = if cam.perspective {
        DMat4::from_cols_array(&[
            cam.ax,
            0.0,
            0.0,
            0.0,
            0.0,
            cam.ay,
            0.0,
            0.0,
            cam.bx,
            cam.by,
            far / (far - near),
            1.0,
            0.0,
            0.0,
            -far * near / (far - near),
            0.0,
        ])
    } else {
        DMat4::from_cols_array(&[
            cam.ax,
            0.0,
            0.0,
            0.0,
            0.0,
            cam.ay,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0 / (far - near),
            0.0,
            cam.bx,
            cam.by,
            -near / (far - near),
            1.0,
        ])
    };
    let ndc = DMat4::from_scale(glam::DVec3::new(
        1.0 / cam.xres.max(1) as f64,
        1.0 / cam.yres.max(1) as f64,
        1.0,
    )) * raster;
    let screen = DMat4::from_cols_array(&[
        2.0, 0.0, 0.0, 0.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 0.0, 1.0,
    ]) * ndc;
    vec![
        ("world".into(), rsl(world)),
        ("object".into(), rsl(object)),
        ("raster".into(), rsl(raster)),
        ("NDC".into(), rsl(ndc)),
        ("screen".into(), rsl(screen)),
    ]
}

/// What a displacement shader leaves for shading: its normals (normalised), and its
/// parameters as the surface, lights and atmosphere read them (`displacement()`).
pub struct Displaced {
    pub normals: Vec<Vec3>,
    pub messages: Vec<sl::Message>,
}

/// Runs the displacement shader, if any: moves the grid's positions at every time key by
/// the camera-space offset the shader gives at shutter open, and returns what it leaves.
/// A point moved further than `Attribute "displacementbound"` allows is counted and
/// warned about once per primitive.
pub fn displace(
    cam: &Camera,
    attrs: &Attributes,
    xform: &Chain,
    diced: &Diced,
    pos: &mut [Vec<Vec3>],
    n_at: &dyn Fn(usize) -> Vec3,
) -> Option<Displaced> {
    let b = attrs.displacement_shader.as_ref()?;
    let p0 = pos.first()?.clone();
    let inst = bound_instance(b, diced);
    let grid = shading_grid(cam, attrs, xform, diced, &p0, n_at, &inst);
    let to_camera = cam.object_to_camera(xform, cam.shutter.0);
    let per_point = per_point_params(&inst, diced, &to_camera);
    let refs: Vec<(&str, &[f32])> = per_point
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let r = sl::run(&inst, &grid, &mut sl::NoLights, &refs);
    report(r.warnings.iter(), &r.printed, &[]);
    let n = p0.len();
    let p = r.global("P").filter(|v| v.len() >= 3 * n);
    let nn = r.global("N").filter(|v| v.len() >= 3 * n);
    let to_object = to_camera.inverse();
    let bound = attrs.displacement_bound.max(0.0);
    let mut worst = 0.0f64;
    if let Some(p) = p {
        for i in 0..n {
            let off = Vec3::new(p[i], p[n + i], p[2 * n + i]) - p0[i];
            if off == Vec3::ZERO {
                continue;
            }
            let len = to_object.transform_vector3(off.as_dvec3()).length();
            worst = worst.max(len - bound);
            for key in pos.iter_mut() {
                key[i] += off;
            }
        }
    }
    if worst > 1e-4 * bound.max(1e-3) {
        exceeded(attrs, worst, bound);
    }
    let normals = match nn {
        Some(v) => (0..n)
            .map(|i| Vec3::new(v[i], v[n + i], v[2 * n + i]).normalize_or_zero())
            .collect(),
        None => (0..n).map(n_at).collect(),
    };
    Some(Displaced {
        normals,
        messages: r.messages(),
    })
}

/// Displacements beyond their bound: how many grids had one (for tests and reports),
/// and a warning once per primitive (by its attributes' identity).
pub static DISPLACEMENT_EXCEEDED: std::sync::atomic::AtomicUsize =
    std::sync::atomic::AtomicUsize::new(0);

fn exceeded(attrs: &Attributes, by: f64, bound: f64) {
    use std::sync::Mutex;
    DISPLACEMENT_EXCEEDED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    static WARNED: Mutex<Vec<usize>> = Mutex::new(Vec::new());
    // A primitive's grids share its attributes' shared block.
    let id = &*attrs.surface as *const SurfaceShader as usize ^ (&**attrs as *const _ as usize);
    let mut w = WARNED.lock().unwrap_or_else(|e| e.into_inner());
    if w.contains(&id) {
        return;
    }
    w.push(id);
    let what = attrs
        .name
        .as_deref()
        .map_or(String::new(), |n| format!(" of \"{n}\""));
    eprintln!(
        "streak: warning: displacement{what} moves points {by:.4} beyond its displacementbound \
         {bound} (object space); geometry may be lost at bucket edges: raise Attribute \
         \"displacementbound\" \"sphere\""
    );
}

/// A built-in light as a shader light loop sees it, at each of `p`.
fn builtin_light(l: &Light, p: &[Vec3]) -> sl::LightResult {
    let n = p.len();
    let mut res = sl::LightResult {
        ambient: matches!(l.kind, LightKind::Ambient),
        ..Default::default()
    };
    if res.ambient {
        res.l = vec![0.0; 3];
        res.cl = l.color.to_array().to_vec();
        return res;
    }
    res.l = vec![0.0; 3 * n];
    res.cl = vec![0.0; 3 * n];
    for (i, &q) in p.iter().enumerate() {
        let (to_light, cl) = illuminance(l, q).unwrap_or((Vec3::ZERO, Vec3::ZERO));
        // From the light to the point: a distant light's direction of travel, else the
        // offset from the light's position.
        let from_light = match &l.kind {
            LightKind::Point { pos } | LightKind::Spot { pos, .. } => q - *pos,
            _ => -to_light,
        };
        for c in 0..3 {
            res.l[c * n + i] = from_light[c];
            res.cl[c * n + i] = cl[c];
        }
    }
    res
}

/// Shader warnings, each once per process, and printf's output, on standard error.
fn report<'a>(warnings: impl Iterator<Item = &'a String>, printed: &[String], more: &[String]) {
    use std::sync::Mutex;
    static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());
    for w in warnings {
        let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
        if !seen.contains(w) {
            seen.push(w.clone());
            eprintln!("streak: warning: shader: {w}");
        }
    }
    for p in printed.iter().chain(more) {
        eprint!("{p}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(n: Vec3) -> ShadeInput {
        ShadeInput {
            p: Vec3::new(0.0, 0.0, 5.0),
            n,
            i: Vec3::Z,
            cs: Vec3::ONE,
            os: Vec3::ONE,
            st: Vec2::ZERO,
        }
    }

    #[test]
    fn matte_is_lambertian_and_two_sided() {
        let l = Light {
            kind: LightKind::Distant { dir: Vec3::Z },
            color: Vec3::ONE,
        };
        let lights = [&l];
        let m = SurfaceShader::Matte { ka: 1.0, kd: 1.0 };
        let (c, _) = shade(&m, &lights, &input(-Vec3::Z));
        assert!((c - Vec3::ONE).length() < 1e-6);
        // The back of the surface is lit the same way after faceforward.
        let (c2, _) = shade(&m, &lights, &input(Vec3::Z));
        assert!((c2 - Vec3::ONE).length() < 1e-6);
        let tilted = Vec3::new(0.0, 0.6, -0.8);
        let (c3, _) = shade(&m, &lights, &input(tilted));
        assert!((c3.x - 0.8).abs() < 1e-6);
    }

    #[test]
    fn point_light_falls_off_with_square_distance() {
        let l = Light {
            kind: LightKind::Point {
                pos: Vec3::new(0.0, 0.0, 3.0),
            },
            color: Vec3::ONE,
        };
        let m = SurfaceShader::Matte { ka: 0.0, kd: 1.0 };
        let (c, _) = shade(&m, &[&l], &input(-Vec3::Z));
        assert!((c.x - 0.25).abs() < 1e-6);
    }

    #[test]
    fn colour_is_premultiplied_by_opacity() {
        let mut s = input(-Vec3::Z);
        s.os = Vec3::splat(0.5);
        let (c, o) = shade(&SurfaceShader::Constant, &[], &s);
        assert_eq!(c, Vec3::splat(0.5));
        assert_eq!(o, Vec3::splat(0.5));
    }
}
