//! The attribute state carried by every primitive: colour, shading, sidedness, lights.
//! Shaders are described here by name and parameters; `reyes::shade` runs them.

use std::sync::Arc;

use glam::{DMat4, Vec2, Vec3};
use smallvec::SmallVec;

use crate::geom::Aabb;
use crate::geom::trim::{TrimLoops, TrimSense};
use crate::rib::{BasisArg, Diagnostics, Kind, ParamList, Request, Typed, Values};

/// Parameters of the built-in surfaces that a primitive variable of the same name
/// overrides per vertex (RenderMan binds shader parameters to primitive variables by
/// name), with their sizes.
pub const BINDABLE_PARAMS: &[(&str, usize)] = &[
    ("Ka", 1),
    ("Kd", 1),
    ("Ks", 1),
    ("roughness", 1),
    ("specularcolor", 3),
];

#[derive(Clone, Debug, PartialEq)]
pub enum SurfaceShader {
    Constant,
    Matte {
        ka: f32,
        kd: f32,
    },
    Plastic {
        ka: f32,
        kd: f32,
        ks: f32,
        roughness: f32,
        specular: Vec3,
    },
    Metal {
        ka: f32,
        ks: f32,
        roughness: f32,
    },
    Default,
    ShowN,
    ShowSt,
    /// A Shading Language surface (`reyes::shade::shade_grid_sl` runs it).
    Program(Arc<crate::sl::bind::Bound>),
}

impl SurfaceShader {
    /// Whether the shader reads texture coordinates (grids make them only then).
    pub fn uses_st(&self) -> bool {
        matches!(self, SurfaceShader::ShowSt | SurfaceShader::Program(_))
    }

    /// This shader with parameter `name` set to `v` (see BINDABLE_PARAMS); parameters
    /// the shader does not have are ignored, as RenderMan ignores primitive variables no
    /// shader parameter is named after.
    pub fn set_param(&mut self, name: &str, v: &[f32]) {
        let x = v.first().copied().unwrap_or(0.0);
        match (self, name) {
            (SurfaceShader::Matte { ka, .. }, "Ka")
            | (SurfaceShader::Plastic { ka, .. }, "Ka")
            | (SurfaceShader::Metal { ka, .. }, "Ka") => *ka = x,
            (SurfaceShader::Matte { kd, .. }, "Kd") | (SurfaceShader::Plastic { kd, .. }, "Kd") => {
                *kd = x
            }
            (SurfaceShader::Plastic { ks, .. }, "Ks") | (SurfaceShader::Metal { ks, .. }, "Ks") => {
                *ks = x
            }
            (SurfaceShader::Plastic { roughness, .. }, "roughness")
            | (SurfaceShader::Metal { roughness, .. }, "roughness") => *roughness = x,
            (SurfaceShader::Plastic { specular, .. }, "specularcolor") if v.len() >= 3 => {
                *specular = Vec3::new(v[0], v[1], v[2])
            }
            _ => {}
        }
    }

    /// The parameters built-in surface `name` has (RISpec's standard shaders), or `None`
    /// for a name that is not built in.
    pub fn accepted(name: &str) -> Option<&'static [&'static str]> {
        Some(match name {
            "constant" | "defaultsurface" | "showN" | "shownormals" | "showst" | "showSt" => &[],
            "matte" => &["Ka", "Kd"],
            "metal" => &["Ka", "Ks", "roughness"],
            "shinymetal" => &["Ka", "Ks", "Kr", "roughness", "texturename"],
            "plastic" => &["Ka", "Kd", "Ks", "roughness", "specularcolor"],
            "paintedplastic" => &[
                "Ka",
                "Kd",
                "Ks",
                "roughness",
                "specularcolor",
                "texturename",
            ],
            _ => return None,
        })
    }

    /// Builds a built-in surface from its name and parameters. `None` for unknown names.
    pub fn from_request(name: &str, p: &ParamList) -> Option<SurfaceShader> {
        let f = |n: &str, d: f32| p.float(n).map_or(d, |v| v as f32);
        let c = |n: &str, d: Vec3| {
            p.floats(n)
                .filter(|v| v.len() >= 3)
                .map_or(d, |v| Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
        };
        Some(match name {
            "constant" => SurfaceShader::Constant,
            "matte" => SurfaceShader::Matte {
                ka: f("Ka", 1.0),
                kd: f("Kd", 1.0),
            },
            "plastic" | "paintedplastic" => SurfaceShader::Plastic {
                ka: f("Ka", 1.0),
                kd: f("Kd", 0.5),
                ks: f("Ks", 0.5),
                roughness: f("roughness", 0.1),
                specular: c("specularcolor", Vec3::ONE),
            },
            "metal" | "shinymetal" => SurfaceShader::Metal {
                ka: f("Ka", 1.0),
                ks: f("Ks", 1.0),
                roughness: f("roughness", 0.1),
            },
            "defaultsurface" => SurfaceShader::Default,
            "showN" | "shownormals" => SurfaceShader::ShowN,
            "showst" | "showSt" => SurfaceShader::ShowSt,
            _ => return None,
        })
    }
}

/// Which rule a surface's normals follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handedness {
    Left,
    Right,
}

impl Handedness {
    pub fn flipped(self) -> Self {
        match self {
            Handedness::Left => Handedness::Right,
            Handedness::Right => Handedness::Left,
        }
    }
}

/// The attribute state. Color and opacity, which a crowd sets for every character, are
/// held inline; the rest is shared copy-on-write (reached through `Deref`, and copied by
/// `DerefMut` only when written while shared), so that each waiting procedural of a crowd
/// holds a 40-byte copy rather than 300 bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Attributes {
    pub color: Vec3,
    pub opacity: Vec3,
    shared: Arc<SharedAttributes>,
}

impl std::ops::Deref for Attributes {
    type Target = SharedAttributes;
    fn deref(&self) -> &SharedAttributes {
        &self.shared
    }
}

impl std::ops::DerefMut for Attributes {
    fn deref_mut(&mut self) -> &mut SharedAttributes {
        Arc::make_mut(&mut self.shared)
    }
}

/// The attributes besides color and opacity (`Attributes`).
#[derive(Clone, Debug, PartialEq)]
pub struct SharedAttributes {
    pub surface: Arc<SurfaceShader>,
    pub shading_rate: f64,
    pub relative_detail: f64,
    /// 1 or 2.
    pub sides: u8,
    pub orientation: Handedness,
    pub matte: bool,
    /// Indices into the frame's light list that illuminate this primitive.
    pub lights: SmallVec<[u32; 4]>,
    pub name: Option<Arc<str>>,
    pub displacement_bound: f64,
    pub motion_factor: f64,
    /// Attribute "procedural" "reentrant": calls into this procedural's plugin may run
    /// side by side.
    pub reentrant_procedurals: bool,
    /// From `Bound`; informational.
    pub bound: Option<Aabb>,
    pub smooth_shading: bool,
    /// Displacement, atmosphere, interior and exterior shader names: held and scoped, not
    /// run (only built-in surfaces and lights are executed).
    pub displacement: Option<Arc<str>>,
    /// The Shading Language displacement shader, when `displacement` names one found.
    pub displacement_shader: Option<Arc<crate::sl::bind::Bound>>,
    /// The Shading Language volume shader of `Atmosphere`, run on the surface's colour.
    pub atmosphere_shader: Option<Arc<crate::sl::bind::Bound>>,
    pub volumes: [Option<Arc<str>>; 3],
    /// u and v bases (RIB matrix order) with their steps, for bicubic patches. Shared:
    /// 272 bytes that nearly every attribute block would otherwise copy.
    pub basis: Arc<(Basis, Basis)>,
    /// Attributes Streak does not act on, `Attribute "user"` among them, by
    /// "category:name", for conditional expressions (IfBegin) to read. Shared, so that
    /// copying the attributes for a change elsewhere stays cheap.
    pub user: Arc<std::collections::BTreeMap<String, crate::rib::Values>>,
    /// The current trim loops (TrimCurve), applied to NuPatches; None when none are set.
    pub trim: Option<Arc<TrimLoops>>,
    /// Attribute "trimcurve" "sense": which side of the loops is cut away.
    pub trim_sense: TrimSense,
    /// TextureCoordinates; None while they are the default (s, t) = (u, v).
    pub texture_coords: Option<TextureCoords>,
}

/// The s, t that TextureCoordinates gives the corners (u, v) = (0,0), (1,0), (0,1) and
/// (1,1) of a parametric primitive that has no s, t of its own; bilinear between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureCoords(pub [Vec2; 4]);

impl TextureCoords {
    /// s, t at parameters `uv` of the unit square.
    pub fn at(&self, uv: Vec2) -> Vec2 {
        let c = &self.0;
        c[0].lerp(c[1], uv.x).lerp(c[2].lerp(c[3], uv.x), uv.y)
    }
}

/// A cubic basis matrix and its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis {
    pub matrix: [f64; 16],
    pub step: i32,
}

impl Basis {
    pub const BEZIER: [f64; 16] = crate::rib::bases::BEZIER;

    /// A standard basis by name, with its conventional step (`rib::bases`).
    pub fn named(name: &str) -> Option<Basis> {
        let (matrix, step) = crate::rib::bases::standard_basis(name)?;
        Some(Basis { matrix, step })
    }
}

impl Default for Attributes {
    fn default() -> Self {
        Attributes {
            color: Vec3::ONE,
            opacity: Vec3::ONE,
            shared: Arc::new(SharedAttributes::default()),
        }
    }
}

impl Default for SharedAttributes {
    fn default() -> Self {
        SharedAttributes {
            surface: Arc::new(SurfaceShader::Default),
            shading_rate: 1.0,
            relative_detail: 1.0,
            sides: 2,
            orientation: Handedness::Left,
            matte: false,
            lights: SmallVec::new(),
            name: None,
            displacement_bound: 0.0,
            motion_factor: 0.0,
            reentrant_procedurals: false,
            bound: None,
            smooth_shading: false,
            displacement: None,
            displacement_shader: None,
            atmosphere_shader: None,
            volumes: [None, None, None],
            basis: Arc::new((
                Basis::named("bezier").expect("built in"),
                Basis::named("bezier").expect("built in"),
            )),
            user: Default::default(),
            trim: None,
            trim_sense: TrimSense::Inside,
            texture_coords: None,
        }
    }
}

/// A light, already in camera space (at shutter open).
#[derive(Clone, Debug, PartialEq)]
pub enum LightKind {
    Ambient,
    /// Direction the light travels (unit).
    Distant {
        dir: Vec3,
    },
    Point {
        pos: Vec3,
    },
    Spot {
        pos: Vec3,
        dir: Vec3,
        cos_outer: f32,
        cos_inner: f32,
        beam: f32,
    },
    /// A Shading Language light, declared in the space its shader-space matrix gives.
    Program(Arc<crate::sl::bind::Bound>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// intensity times lightcolor.
    pub color: Vec3,
}

/// Whether `kind` is a request [`apply`] carries out: one that sets an attribute from its
/// own arguments alone. (Shaders, lights and `Illuminate` are the scene builder's, which
/// finds shaders along the searchpath and keeps the light handles.)
pub fn applies_to(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Attribute
            | Kind::Color
            | Kind::Opacity
            | Kind::ShadingRate
            | Kind::ShadingInterpolation
            | Kind::Matte
            | Kind::Bound
            | Kind::GeometricApproximation
            | Kind::Orientation
            | Kind::ReverseOrientation
            | Kind::Sides
            | Kind::Basis
            | Kind::TrimCurve
            | Kind::TextureCoordinates
    )
}

/// The `ShadingInterpolation` types, and whether each is smooth.
const SHADING_INTERPOLATIONS: &[(&str, bool)] = &[("constant", false), ("smooth", true)];

/// The `GeometricApproximation` types Streak knows; only `motionfactor` changes anything.
const APPROXIMATIONS: &[&str] = &["motionfactor", "flatness", "tesselation", "tessellation"];

/// The `Orientation` names.
const ORIENTATIONS: &[&str] = &["outside", "inside", "lh", "rh"];

/// Carries out an attribute request (one `applies_to` accepts) on the attributes in
/// force. The attributes are copied on write only where a value is set, as every
/// request sets its own. `to_camera` is the current space to camera at shutter open,
/// which `Orientation` needs to know which hand "outside" is.
pub fn apply(
    attrs: &mut Arc<Attributes>,
    req: &Request,
    to_camera: impl FnOnce() -> DMat4,
    diags: &mut Diagnostics,
) {
    let loc = &req.loc;
    match req.typed() {
        Typed::Attribute { name } => set_attribute(attrs, name, req, diags),
        Typed::Color { rgb } => Arc::make_mut(attrs).color = vec3(rgb),
        Typed::Opacity { rgb } => Arc::make_mut(attrs).opacity = vec3(rgb),
        Typed::ShadingRate { rate } => {
            if rate.is_nan() || rate <= 0.0 {
                diags.error(loc, "ShadingRate: must be positive");
                return;
            }
            Arc::make_mut(attrs).shading_rate = rate;
        }
        Typed::ShadingInterpolation { ty } => {
            let smooth = match SHADING_INTERPOLATIONS.iter().find(|(n, _)| *n == ty) {
                Some(&(_, smooth)) => smooth,
                None => {
                    diags.warning_once(
                        &format!("shadinginterpolation:{ty}"),
                        loc,
                        format!(
                            "ShadingInterpolation: unknown type \"{ty}\"; using \"constant\" \
                             (Streak has {})",
                            names(SHADING_INTERPOLATIONS.iter().map(|(n, _)| *n))
                        ),
                    );
                    false
                }
            };
            Arc::make_mut(attrs).smooth_shading = smooth;
        }
        Typed::Matte { on } => Arc::make_mut(attrs).matte = on != 0,
        Typed::Bound { bound } => Arc::make_mut(attrs).bound = Some(Aabb::from_rib(bound)),
        Typed::GeometricApproximation { ty, value } => match ty {
            "motionfactor" => Arc::make_mut(attrs).motion_factor = value.max(0.0),
            other if APPROXIMATIONS.contains(&other) => {}
            other => diags.warning_once(
                &format!("geoapprox:{other}"),
                loc,
                format!(
                    "GeometricApproximation: unknown type \"{other}\"; ignored (Streak has {})",
                    names(APPROXIMATIONS.iter().copied())
                ),
            ),
        },
        Typed::Orientation { orientation } => {
            if !ORIENTATIONS.contains(&orientation) {
                diags.error(
                    loc,
                    format!(
                        "Orientation: unknown orientation \"{orientation}\" (Streak has {})",
                        names(ORIENTATIONS.iter().copied())
                    ),
                );
                return;
            }
            let current = if to_camera().determinant() < 0.0 {
                Handedness::Right
            } else {
                Handedness::Left
            };
            Arc::make_mut(attrs).orientation = match orientation {
                "outside" => current,
                "inside" => current.flipped(),
                "lh" => Handedness::Left,
                _ => Handedness::Right,
            };
        }
        Typed::ReverseOrientation {} => {
            let o = attrs.orientation.flipped();
            Arc::make_mut(attrs).orientation = o;
        }
        Typed::Sides { sides } => match sides {
            s @ (1 | 2) => Arc::make_mut(attrs).sides = s as u8,
            s => diags.error(loc, format!("Sides: must be 1 or 2, not {s}")),
        },
        Typed::Basis {
            ubasis,
            ustep,
            vbasis,
            vstep,
        } => {
            let mut pick = |basis: BasisArg, step: i32| -> Option<Basis> {
                let b = match basis {
                    BasisArg::Name(name) => match Basis::named(name) {
                        Some(b) => b,
                        None => {
                            diags.error(
                                loc,
                                format!(
                                    "Basis: unknown basis \"{name}\" (Streak has {}, or 16 numbers)",
                                    names(crate::rib::bases::names())
                                ),
                            );
                            return None;
                        }
                    },
                    BasisArg::Matrix(m) => Basis { matrix: *m, step },
                };
                if step < 1 {
                    diags.error(loc, "Basis: steps must be positive");
                    return None;
                }
                Some(Basis { step, ..b })
            };
            if let (Some(u), Some(v)) = (pick(ubasis, ustep), pick(vbasis, vstep)) {
                Arc::make_mut(attrs).basis = Arc::new((u, v));
            }
        }
        Typed::TrimCurve {
            ncurves,
            order,
            knot,
            min,
            max,
            n,
            u,
            v,
            w,
        } => {
            let args = crate::geom::trim::TrimArgs {
                ncurves,
                order,
                knot,
                min,
                max,
                n,
                u,
                v,
                w,
            };
            match TrimLoops::new(&args) {
                Ok(loops) => Arc::make_mut(attrs).trim = loops.map(Arc::new),
                Err(e) => diags.error(loc, format!("TrimCurve: {e}")),
            }
        }
        Typed::TextureCoordinates { st } => {
            let c = |i: usize| Vec2::new(st[2 * i] as f32, st[2 * i + 1] as f32);
            let tc = TextureCoords([c(0), c(1), c(2), c(3)]);
            // The default square is kept as None, which costs nothing.
            let unit = TextureCoords([
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
            ]);
            if st.iter().any(|x| !x.is_finite()) {
                diags.error(loc, "TextureCoordinates: a value is not finite");
            } else {
                Arc::make_mut(attrs).texture_coords = (tc != unit).then_some(tc);
            }
        }
        // Only the requests `applies_to` accepts come here.
        _ => {}
    }
}

fn vec3(c: &[f64; 3]) -> Vec3 {
    Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)
}

/// A list of accepted names for a message: `a, b, c`.
pub(crate) fn names<'a>(list: impl Iterator<Item = &'a str>) -> String {
    list.collect::<Vec<_>>().join(", ")
}

/// `Attribute name ...`: each parameter in turn.
fn set_attribute(attrs: &mut Arc<Attributes>, name: &str, req: &Request, diags: &mut Diagnostics) {
    for p in req.params.iter() {
        match (name, p.name.as_str()) {
            ("procedural", "reentrant") => {
                let on = matches!(&p.values, Values::Int(v) if v.first().is_some_and(|&x| x != 0))
                    || matches!(&p.values, Values::Float(v) if v.first().is_some_and(|&x| x != 0.0));
                Arc::make_mut(attrs).reentrant_procedurals = on;
            }
            ("identifier", "name") => {
                let n = p
                    .strings()
                    .and_then(|s| s.first())
                    .cloned()
                    .unwrap_or_default();
                Arc::make_mut(attrs).name = Some(Arc::from(n));
            }
            ("displacementbound", "sphere") => {
                Arc::make_mut(attrs).displacement_bound =
                    p.floats().and_then(|f| f.first()).copied().unwrap_or(0.0);
            }
            ("displacementbound", "coordinatesystem") => {}
            ("trimcurve", "sense") => {
                let s = p.strings().and_then(|s| s.first()).cloned();
                match s.as_deref().and_then(TrimSense::named) {
                    Some(sense) => Arc::make_mut(attrs).trim_sense = sense,
                    None => diags.error(
                        &req.loc,
                        format!(
                            "Attribute: \"trimcurve\" \"sense\" must be \"inside\" or \"outside\", not {}",
                            s.map_or("a non-string".to_string(), |s| format!("\"{s}\""))
                        ),
                    ),
                }
            }
            ("dice", _) | ("cull", _) | ("visibility", _) | ("shade", _) | ("sides", _) => {}
            _ => {
                if name != "user" {
                    diags.warning_once(
                        &format!("attribute:{name}:{}", p.name),
                        &req.loc,
                        format!("Attribute: unknown attribute \"{name}\" \"{}\"", p.name),
                    );
                }
                Arc::make_mut(&mut Arc::make_mut(attrs).user)
                    .insert(format!("{name}:{}", p.name), p.values.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each `Color` of a crowd copies the attributes into the character's procedural:
    /// that copy must stay small, and a change through it must not reach the original.
    #[test]
    fn a_colour_copy_is_small_and_writes_are_its_own() {
        assert!(
            std::mem::size_of::<Attributes>() <= 40,
            "{}",
            std::mem::size_of::<Attributes>()
        );
        let a = Attributes::default();
        let mut b = a.clone();
        b.color = Vec3::new(1.0, 0.0, 0.0);
        assert!(Arc::ptr_eq(&a.shared, &b.shared));
        b.shading_rate = 4.0;
        assert_eq!(a.shading_rate, 1.0);
        assert_eq!(b.shading_rate, 4.0);
        assert!(!Arc::ptr_eq(&a.shared, &b.shared));
    }
}
