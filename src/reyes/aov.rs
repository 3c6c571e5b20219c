//! Arbitrary output variables (RISpec 3.2, `Display`): a display whose mode names a
//! shader variable rather than a set of channels (`Display "+diffuse.exr" "exr"
//! "color diffusecolor"`). Which variables a frame outputs, and their types, are found
//! here from its displays; grids carry each variable per micropolygon beside their colour
//! (`Grid::aov`), and the hider composites and filters them as it does the colour.
//!
//! A variable's type comes from the mode's inline declaration, from a `Declare` before
//! the `Display`, from the global of that name (`Ci`, `Oi`, `Cs`, `Os`, `P`, `N`, `Ng`,
//! `I`, `s`, `t`, `u`, `v`), or from an output parameter of that name in a surface shader
//! of the frame's primitives, in that order.

use crate::output::Channels;
use crate::ri::{Options, Prim, SurfaceShader};
use crate::rib::Type;

/// One output variable of a frame: its name, its scalar count (1 for a float, 3 for a
/// colour, point, vector or normal) and its first scalar in a point's run of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Aov {
    pub name: String,
    pub comps: usize,
    pub at: usize,
}

/// The frame's output variables, each once however many displays name it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AovSet {
    pub list: Vec<Aov>,
    /// Scalars a point carries: the sum of the variables' counts.
    pub width: usize,
}

/// No output variables: what a frame without arbitrary outputs has.
pub static NO_AOVS: AovSet = AovSet {
    list: Vec::new(),
    width: 0,
};

impl AovSet {
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Each variable's scalar count, in order (what compositing needs to know of them).
    pub fn comps(&self) -> Vec<u8> {
        self.list.iter().map(|a| a.comps as u8).collect()
    }

    fn add(&mut self, name: &str, comps: usize) -> usize {
        if let Some(k) = self.list.iter().position(|a| a.name == name) {
            return k;
        }
        self.list.push(Aov {
            name: name.to_string(),
            comps,
            at: self.width,
        });
        self.width += comps;
        self.list.len() - 1
    }
}

/// What one display's mode is.
#[derive(Clone, Debug, PartialEq)]
pub enum Mode {
    /// One of the channel sets (`rgba`, `z`, ...).
    Channels(Channels),
    /// Output variable `k` of the frame's `AovSet`.
    Aov(usize),
    /// Neither: why, as the error at the display says it after the mode.
    Refused(String),
}

/// The globals an output can name without a declaration, and their scalar counts.
const GLOBALS: &[(&str, usize)] = &[
    ("Ci", 3),
    ("Oi", 3),
    ("Cs", 3),
    ("Os", 3),
    ("P", 3),
    ("N", 3),
    ("Ng", 3),
    ("I", 3),
    ("s", 1),
    ("t", 1),
    ("u", 1),
    ("v", 1),
];

/// Whether `name` is a global an output can name.
pub fn is_global(name: &str) -> bool {
    GLOBALS.iter().any(|g| g.0 == name)
}

/// The scalar count of a declared type an output can carry.
fn type_comps(ty: Type, array: Option<u32>) -> Result<usize, String> {
    if array.is_some() {
        return Err("an array".into());
    }
    match ty {
        Type::Float => Ok(1),
        Type::Color | Type::Point | Type::Vector | Type::Normal => Ok(3),
        other => Err(format!("a {}", other.name())),
    }
}

/// The frame's output variables and what each display's mode is. `prims` are the
/// frame's primitives, whose surface shaders' output parameters type a mode that no
/// declaration types.
pub fn resolve(options: &Options, prims: &[Prim]) -> (AovSet, Vec<Mode>) {
    let mut set = AovSet::default();
    let mut modes = Vec::with_capacity(options.displays.len());
    for d in &options.displays {
        if let Some(c) = Channels::parse(&d.mode) {
            modes.push(Mode::Channels(c));
            continue;
        }
        let typed = if let Some((name, decl)) = &d.declared {
            type_comps(decl.ty, decl.array).map(|c| (name.clone(), c))
        } else if let Some(&(name, c)) = GLOBALS.iter().find(|g| g.0 == d.mode) {
            Ok((name.to_string(), c))
        } else {
            match shader_output(prims, &d.mode) {
                Some(r) => r.map(|c| (d.mode.clone(), c)),
                None => {
                    modes.push(Mode::Refused(format!(
                        " (Streak has {}), and it names no declared variable, global or \
                         output parameter of a surface shader of the frame",
                        Channels::names().collect::<Vec<_>>().join(", ")
                    )));
                    continue;
                }
            }
        };
        modes.push(match typed {
            Ok((name, comps)) => Mode::Aov(set.add(&name, comps)),
            Err(what) => Mode::Refused(format!(
                ": the variable is {what}; an arbitrary output is a float, color, point, \
                 vector or normal"
            )),
        });
    }
    (set, modes)
}

/// The scalar count of the first output parameter `name` of the frame's surface shaders
/// (or why it cannot be output), None when no shader of the frame has one.
fn shader_output(prims: &[Prim], name: &str) -> Option<Result<usize, String>> {
    let mut seen = std::collections::HashSet::new();
    for p in prims {
        let SurfaceShader::Program(b) = &*p.attrs.surface else {
            continue;
        };
        // Many primitives share one shader request.
        if !seen.insert(std::sync::Arc::as_ptr(b)) {
            continue;
        }
        if let Some(param) = b.instance.program.param(name).filter(|q| q.output) {
            let base = param.ty.base;
            return Some(if param.ty.array.is_some() {
                Err("an array".into())
            } else {
                use crate::sl::types::Base;
                match base {
                    Base::Float | Base::Color | Base::Point | Base::Vector | Base::Normal => {
                        Ok(base.comps())
                    }
                    _ => Err(format!("a {}", base.name())),
                }
            });
        }
    }
    None
}
