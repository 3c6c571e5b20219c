//! Shaders found for requests: `NAME.sl` along the shader searchpath compiled (once per
//! frame, `cache`), RIB parameters bound to the shader's by name and declared type,
//! point-like values moved into "current" space as RISpec asks.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use glam::DMat4;

use super::ast::ShaderKind;
use super::run::Value;
use super::types::Base;
use super::{Instance, Options, ShaderCache};
use crate::rib::{ParamList, Values};

pub use super::cache::Found;

/// A shader instance made from a request, with what is needed to compile it again with
/// other parameters varying (a primitive variable bound per vertex): its file, and the
/// cache of the frame it was made in.
#[derive(Clone, Debug)]
pub struct Bound {
    pub instance: Instance,
    pub path: PathBuf,
    pub dirs: Vec<PathBuf>,
    pub cache: Arc<ShaderCache>,
}

/// The same instance of the same file (the cache it came from is not compared).
impl PartialEq for Bound {
    fn eq(&self, o: &Bound) -> bool {
        self.instance == o.instance && self.path == o.path && self.dirs == o.dirs
    }
}

impl Bound {
    /// This instance compiled with `names` varying as well (same parameter values).
    pub fn with_varying(&self, names: &[String]) -> Result<Instance, String> {
        let mut force: Vec<String> = names.to_vec();
        force.sort();
        force.dedup();
        let opts = Options {
            force_varying: force,
        };
        let c = self.cache.get(&self.path, &self.dirs, &opts)?;
        Ok(Instance {
            program: c.program,
            values: self.instance.values.clone(),
            shader_space: self.instance.shader_space,
        })
    }
}

/// Extensions other renderers compile shaders to.
pub const FOREIGN: &[&str] = &["slo", "sdl", "slx", "sdr", "oso", "slb"];

/// Looks for `name.sl` (or `name` itself when it ends in `.sl`), then for other
/// renderers' compiled files, with `resolve` (the searchpath lookup).
pub fn find(name: &str, resolve: impl Fn(&str) -> Option<PathBuf>) -> Found {
    let base = name.strip_suffix(".sl").unwrap_or(name);
    if base.is_empty() {
        return Found::Nothing;
    }
    if let Some(p) = resolve(&format!("{base}.sl")) {
        return Found::Source(p);
    }
    for ext in FOREIGN {
        if let Some(p) = resolve(&format!("{base}.{ext}")) {
            return Found::Foreign(p);
        }
    }
    Found::Nothing
}

/// Converts a camera-from-current matrix into the shader-space matrix a run wants
/// (current to shader, row vectors).
pub fn shader_space(to_camera: &DMat4) -> [f32; 16] {
    let m = to_camera.inverse().to_cols_array();
    std::array::from_fn(|k| m[k] as f32)
}

/// Compiles `path` and binds `params`. `to_camera` maps the request's current space to
/// camera space. Err is the message for the request; the strings returned are warnings.
pub fn bind(
    cache: &Arc<ShaderCache>,
    path: &Path,
    dirs: &[PathBuf],
    want: &[ShaderKind],
    params: &ParamList,
    to_camera: &DMat4,
) -> Result<(Bound, Vec<String>), String> {
    let compiled = cache.get(path, dirs, &Options::default())?;
    let prog = compiled.program.clone();
    if !want.contains(&prog.kind) {
        let an = |k: ShaderKind| {
            let n = k.name();
            let vowel = n.starts_with(['a', 'e', 'i', 'o', 'u']);
            format!("{} {n}", if vowel { "an" } else { "a" })
        };
        return Err(format!(
            "`{}` holds {} shader, not {} shader",
            path.display(),
            an(prog.kind),
            an(want[0])
        ));
    }
    let warnings: Vec<String> = compiled
        .warnings
        .items
        .iter()
        .map(|d| compiled.warnings.format_one(d))
        .collect();
    let (inst, warnings) = bind_params(prog, warnings, params, to_camera);
    Ok((
        Bound {
            instance: inst,
            path: path.to_path_buf(),
            dirs: dirs.to_vec(),
            cache: cache.clone(),
        },
        warnings,
    ))
}

/// An instance of `prog` with `params` bound by name and declared type (point-like
/// values moved by `to_camera`); the warnings are `warnings` and what binding adds.
pub fn bind_params(
    prog: Arc<super::Program>,
    mut warnings: Vec<String>,
    params: &ParamList,
    to_camera: &DMat4,
) -> (Instance, Vec<String>) {
    let mut inst = Instance::new(prog.clone());
    inst.shader_space = shader_space(to_camera);
    for p in params.iter() {
        let Some(sp) = prog.param(&p.name) else {
            if !p.name.starts_with("__") {
                warnings.push(format!(
                    "shader \"{}\" has no parameter \"{}\"",
                    prog.name, p.name
                ));
            }
            continue;
        };
        let value = match (&p.values, sp.ty.base) {
            (Values::Str(s), Base::String) => match s.first() {
                Some(s) => Value::Str(s.clone()),
                None => continue,
            },
            (Values::Str(_), _) | (_, Base::String) => {
                warnings.push(format!(
                    "parameter \"{}\" of \"{}\" is {}; given {}, so left at its default",
                    p.name, prog.name, sp.ty, p.decl
                ));
                continue;
            }
            (Values::Float(f), b) => Value::Floats(moved(f, b, to_camera)),
            (Values::Int(i), b) => {
                let f: Vec<f64> = i.iter().map(|&x| x as f64).collect();
                Value::Floats(moved(&f, b, to_camera))
            }
        };
        if let Err(e) = inst.set(&p.name, value) {
            warnings.push(format!("{e}; left at its default"));
        }
    }
    (inst, warnings)
}

/// RIB values in the shader's component-major layout, point-like ones moved to camera.
fn moved(f: &[f64], base: Base, to_camera: &DMat4) -> Vec<f32> {
    let comps = base.comps().max(1);
    let count = f.len() / comps;
    let mut out = vec![0.0f32; f.len()];
    for e in 0..count {
        let v = &f[e * comps..(e + 1) * comps];
        let moved: Vec<f64> = match base {
            Base::Point => to_camera
                .project_point3(glam::DVec3::new(v[0], v[1], v[2]))
                .to_array()
                .to_vec(),
            Base::Vector => to_camera
                .transform_vector3(glam::DVec3::new(v[0], v[1], v[2]))
                .to_array()
                .to_vec(),
            Base::Normal => (glam::DMat3::from_mat4(*to_camera).inverse().transpose()
                * glam::DVec3::new(v[0], v[1], v[2]))
            .to_array()
            .to_vec(),
            _ => v.to_vec(),
        };
        // Component-major per element: an element of an array is one register.
        for (c, x) in moved.iter().enumerate() {
            out[e * comps + c] = *x as f32;
        }
    }
    out
}

/// A standard shader of shaders/ built into the binary: for built-in surfaces that must
/// run with shader lights (see `reyes::shade`), and the `background` imager, which
/// `Imager "background"` runs when the searchpath holds no `background.sl`.
pub fn embedded(name: &str) -> Option<Arc<super::Program>> {
    static SOURCES: &[(&str, &str)] = &[
        ("constant", include_str!("../../shaders/constant.sl")),
        ("matte", include_str!("../../shaders/matte.sl")),
        ("metal", include_str!("../../shaders/metal.sl")),
        ("plastic", include_str!("../../shaders/plastic.sl")),
        (
            "defaultsurface",
            include_str!("../../shaders/defaultsurface.sl"),
        ),
        ("background", include_str!("../../shaders/background.sl")),
    ];
    static COMPILED: OnceLock<Vec<(&'static str, Arc<super::Program>)>> = OnceLock::new();
    let all = COMPILED.get_or_init(|| {
        SOURCES
            .iter()
            .filter_map(|(n, src)| {
                super::compile_source(n, src, &Default::default(), &Options::default())
                    .ok()
                    .map(|c| (*n, c.program))
            })
            .collect()
    });
    all.iter().find(|(n, _)| *n == name).map(|(_, p)| p.clone())
}

/// The shader a request names, when the searchpath (`resolve`) finds its `.sl`: compiled
/// (through the frame's `cache`), bound, its warnings given once. None, with an error reported, when it does not compile
/// or only another renderer's compiled file is there; None, silently, when nothing is
/// found (the caller's built-in shaders apply). `what` is the request's name.
#[allow(clippy::too_many_arguments)]
pub fn for_request(
    cache: &Arc<ShaderCache>,
    what: &str,
    name: &str,
    want: &[ShaderKind],
    params: &ParamList,
    to_camera: &DMat4,
    (place, resolve): (&str, impl Fn(&str) -> Option<PathBuf>),
    loc: &crate::rib::Loc,
    diags: &mut crate::rib::Diagnostics,
) -> Option<Bound> {
    let path = match cache.find(name, place, |n| find(n, resolve)) {
        Found::Nothing => return None,
        Found::Foreign(p) => {
            diags.error(
                loc,
                format!(
                    "{what}: \"{name}\": `{}` is compiled for another renderer, give the .sl",
                    p.display()
                ),
            );
            return None;
        }
        Found::Source(p) => p,
    };
    let dirs: Vec<PathBuf> = path.parent().map(Path::to_path_buf).into_iter().collect();
    match bind(cache, &path, &dirs, want, params, to_camera) {
        Ok((b, warnings)) => {
            for w in warnings {
                diags.warning_once(
                    &format!("sl:{}:{w}", path.display()),
                    loc,
                    format!("{what}: {w}"),
                );
            }
            Some(b)
        }
        Err(e) => {
            diags.error(loc, format!("{what}: \"{name}\": {e}"));
            None
        }
    }
}
