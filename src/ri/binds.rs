//! Which primitive variables of a request reach shader parameters of the same name
//! (RenderMan binds them by name), decided once per request against the primitive's
//! surface and displacement shaders; one that does not fit a parameter's declared type is
//! warned about at the request, and that parameter keeps its default.

use super::attributes::{Attributes, BINDABLE_PARAMS, SurfaceShader};
use crate::geom::Moves;
use crate::rib::{Class, Decl, Diagnostics, Request, Type};
use crate::sl::types::Base;

/// Parameters the built-in pipeline reads on geometry; never shader parameters.
pub(super) const GEOMETRY_VARS: &[&str] = &["P", "Pw", "Pz", "N", "Cs", "Os", "s", "t", "st"];

/// One primitive variable that reaches shader parameters.
pub(super) struct Bind {
    pub name: String,
    /// Scalars per element.
    pub size: usize,
    pub moves: Moves,
}

/// The primitive variables of one request that reach its shaders.
#[derive(Default)]
pub(super) struct Binds {
    pub list: Vec<Bind>,
    /// Names that match a shader parameter but were refused (and warned about).
    refused: Vec<String>,
}

impl Binds {
    /// Whether primitive variable `name` is carried to the shaders.
    pub fn binds(&self, name: &str) -> bool {
        self.list.iter().any(|b| b.name == name)
    }

    /// Whether `name` was looked at as a shader parameter (bound, or refused with a
    /// warning): not an unused variable.
    pub fn mentions(&self, name: &str) -> bool {
        self.binds(name) || self.refused.iter().any(|r| r == name)
    }

    /// The bindings of `req` under `attrs`. With only built-in shaders, the parameters of
    /// the built-in surfaces (BINDABLE_PARAMS) are the ones bound, at their sizes.
    pub fn new(req: &Request, attrs: &Attributes, diags: &mut Diagnostics) -> Binds {
        // Most geometry carries only what the pipeline reads (a crowd's or an exporter's
        // "P", "N", "st"): nothing to bind, and nothing to look up in the shaders.
        if req
            .params
            .iter()
            .all(|p| GEOMETRY_VARS.contains(&p.name.as_str()))
        {
            return Binds::default();
        }
        let surface = match &*attrs.surface {
            SurfaceShader::Program(b) => Some(&b.instance.program),
            _ => None,
        };
        let displacement = attrs
            .displacement_shader
            .as_ref()
            .map(|b| &b.instance.program);
        let mut out = Binds::default();
        if surface.is_none() && displacement.is_none() {
            for &(name, size) in BINDABLE_PARAMS {
                if req.params.get(name).is_some() {
                    out.list.push(Bind {
                        name: name.to_string(),
                        size,
                        moves: Moves::Not,
                    });
                }
            }
            return out;
        }
        let programs = [surface, displacement];
        for p in req.params.iter() {
            let name = p.name.as_str();
            if GEOMETRY_VARS.contains(&name) {
                continue;
            }
            // Strings reach string parameters through the primitive's shader instances
            // (`with_string_vars`), which also warns about those that cannot.
            if p.decl.ty == Type::String {
                if programs
                    .iter()
                    .flatten()
                    .any(|prog| prog.param(name).is_some())
                {
                    out.refused.push(name.to_string());
                }
                continue;
            }
            let builtin = BINDABLE_PARAMS
                .iter()
                .find(|b| b.0 == name && surface.is_none());
            let mut takers = 0;
            let mut refused = false;
            for prog in programs.iter().flatten() {
                let Some(sp) = prog.param(name) else {
                    continue;
                };
                takers += 1;
                if let Err(why) = fits(&p.decl, sp) {
                    refused = true;
                    diags.warning_once(
                        &format!("bind:{}:{name}:{}", req.kind.name(), prog.name),
                        &req.loc,
                        format!(
                            "{}: primitive variable \"{name}\" ({}) does not fit parameter \
                             \"{name}\" ({}) of {} shader \"{}\": {why}; the parameter keeps \
                             its default",
                            req.kind.name(),
                            p.decl,
                            sp.ty,
                            prog.kind.name(),
                            prog.name
                        ),
                    );
                }
            }
            if refused {
                out.refused.push(name.to_string());
            } else if let Some(&(_, size)) = builtin {
                out.list.push(Bind {
                    name: name.to_string(),
                    size,
                    moves: Moves::Not,
                });
            } else if takers > 0 {
                out.list.push(Bind {
                    name: name.to_string(),
                    size: p.decl.size(),
                    moves: match p.decl.ty {
                        Type::Point => Moves::Point,
                        Type::Vector => Moves::Vector,
                        Type::Normal => Moves::Normal,
                        _ => Moves::Not,
                    },
                });
            }
        }
        out
    }
}

/// The attributes of `req` with its string primitive variables given to the string
/// parameters of the same name of its surface and displacement shaders, or None when it
/// gives none. Strings are uniform in the Shading Language, so a string variable binds
/// when it is one value over the primitive: constant, or uniform with every face's value
/// the same. One that cannot bind (another parameter type, a varying class, faces that
/// differ) is warned about once per request kind, name and shader, and the parameter
/// keeps its value.
pub(super) fn with_string_vars(
    req: &Request,
    attrs: &Attributes,
    diags: &mut Diagnostics,
) -> Option<Attributes> {
    if !req.params.iter().any(|p| p.decl.ty == Type::String) {
        return None;
    }
    let mut surface = match &*attrs.surface {
        SurfaceShader::Program(b) => Some((**b).clone()),
        _ => None,
    };
    let mut displacement = attrs.displacement_shader.as_ref().map(|b| (**b).clone());
    let mut changed = false;
    for p in req.params.iter().filter(|p| p.decl.ty == Type::String) {
        let name = p.name.as_str();
        for b in [surface.as_mut(), displacement.as_mut()]
            .into_iter()
            .flatten()
        {
            let prog = b.instance.program.clone();
            let Some(sp) = prog.param(name) else {
                continue;
            };
            let values = p.strings().unwrap_or(&[]);
            let why = if sp.ty.base != Base::String {
                Some(format!("a string is not a {}", sp.ty.base.name()))
            } else if sp.ty.array.is_some() || p.decl.array.is_some() {
                Some("string arrays are not bound to shader parameters".to_string())
            } else if !matches!(p.decl.class, Class::Constant | Class::Uniform) {
                Some(format!(
                    "strings are uniform in the Shading Language and {} strings are not \
                     supported",
                    p.decl.class.name()
                ))
            } else if values.iter().any(|v| *v != values[0]) {
                Some("its faces' values differ, and a shader takes one string a primitive".into())
            } else {
                None
            };
            let (kind, prog_name) = (prog.kind.name(), prog.name.clone());
            let result = match (why, values.first()) {
                (None, Some(v)) => b
                    .instance
                    .set(name, crate::sl::run::Value::Str(v.clone()))
                    .map_err(|e| e.to_string()),
                (None, None) => Err("it has no value".into()),
                (Some(why), _) => Err(why),
            };
            match result {
                Ok(()) => changed = true,
                Err(why) => diags.warning_once(
                    &format!("bind:{}:{name}:{prog_name}", req.kind.name()),
                    &req.loc,
                    format!(
                        "{}: primitive variable \"{name}\" ({}) does not fit parameter \
                         \"{name}\" ({}) of {kind} shader \"{prog_name}\": {why}; the \
                         parameter keeps its value",
                        req.kind.name(),
                        p.decl,
                        sp.ty,
                    ),
                ),
            }
        }
    }
    if !changed {
        return None;
    }
    let mut out = attrs.clone();
    if let Some(b) = surface {
        out.surface = std::sync::Arc::new(SurfaceShader::Program(std::sync::Arc::new(b)));
    }
    if let Some(b) = displacement {
        out.displacement_shader = Some(std::sync::Arc::new(b));
    }
    Some(out)
}

/// Whether a primitive variable declared `decl` can give shader parameter `sp` its values;
/// Err says why not.
fn fits(decl: &Decl, sp: &crate::sl::ir::Param) -> Result<(), String> {
    let base = match decl.ty {
        Type::Float => Base::Float,
        Type::Color => Base::Color,
        Type::Point => Base::Point,
        Type::Vector => Base::Vector,
        Type::Normal => Base::Normal,
        Type::Matrix => Base::Matrix,
        Type::String => {
            return Err("string primitive variables are not bound to shader parameters".into());
        }
        Type::Int | Type::Bool => {
            return Err("declare it float to bind it to a float parameter".into());
        }
        Type::HPoint => return Err("an hpoint is not a shader type".into()),
    };
    if base != sp.ty.base {
        return Err(format!(
            "a {} is not a {}",
            decl.ty.name(),
            sp.ty.base.name()
        ));
    }
    if decl.array != sp.ty.array {
        let len = |a: Option<u32>| a.map_or("not an array".to_string(), |n| format!("[{n}]"));
        return Err(format!(
            "array lengths differ ({} against {})",
            len(decl.array),
            len(sp.ty.array)
        ));
    }
    if sp.declared_uniform && !matches!(decl.class, Class::Constant | Class::Uniform) {
        return Err(format!(
            "the parameter is declared uniform and a {} variable varies over the surface",
            decl.class.name()
        ));
    }
    Ok(())
}
