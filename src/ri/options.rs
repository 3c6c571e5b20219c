//! Frame options: camera, image, sampling, output. They are set before WorldBegin and
//! frozen there.

use super::searchpath;
use crate::film::{Filter, FilterKind};
use crate::rib::{
    Arg, Decl, Declarations, Diagnostics, Kind, Loc, ParamList, Request, Typed, Values,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    Perspective { fov: f64 },
    Orthographic,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Display {
    pub name: String,
    pub driver: String,
    pub mode: String,
    pub params: ParamList,
    /// The Display request, for messages about writing the image.
    pub loc: Option<Loc>,
    /// The variable the mode names and its type, when the mode carries an inline
    /// declaration (`"color diffusecolor"`) or names a token `Declare` declared before
    /// the request: what an arbitrary output display is typed by (`reyes::aov`).
    pub declared: Option<(String, Decl)>,
}

impl Display {
    /// Types the mode from its inline declaration or from `decls`, as the request
    /// stands; a mode that is neither keeps `declared` empty.
    pub fn type_mode(&mut self, decls: &Declarations) {
        self.declared = decls
            .resolve(&self.mode)
            .ok()
            .map(|(name, decl, _)| (name, decl));
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantize {
    pub one: f64,
    pub min: f64,
    pub max: f64,
    pub dither: f64,
}

/// `PixelFilter`: which filter, and its full widths in pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterDesc {
    pub kind: FilterKind,
    pub xwidth: f64,
    pub ywidth: f64,
}

impl FilterDesc {
    pub fn filter(&self) -> Filter {
        Filter::new(self.kind, self.xwidth, self.ywidth)
    }
}

/// Colon-separated search paths, already expanded (`@`, `&`, `$VAR`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchPaths {
    pub archive: Vec<String>,
    pub procedural: Vec<String>,
    pub shader: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub xres: u32,
    pub yres: u32,
    pub pixel_aspect: f64,
    pub frame_aspect: Option<f64>,
    pub screen_window: Option<[f64; 4]>,
    pub crop: [f64; 4],
    pub projection: Projection,
    pub near: f64,
    pub far: f64,
    pub shutter: (f64, f64),
    pub samples: (u32, u32),
    pub filter: FilterDesc,
    pub exposure: (f64, f64),
    /// Set by an explicit `Quantize "rgba"`; otherwise each driver picks its default.
    pub quantize: Option<Quantize>,
    pub quantize_z: Option<Quantize>,
    pub displays: Vec<Display>,
    pub hider: String,
    pub jitter: bool,
    /// `Hider "hidden" "string motionpaths"`: which of the moving hider's paths may serve a
    /// grid. Every choice draws the same image; the narrower ones exist so that tests can
    /// check that, and so that a suspected fast-path fault can be ruled out.
    pub motion_paths: MotionPaths,
    /// fstop, focal length, focal distance.
    pub depth_of_field: Option<(f64, f64, f64)>,
    pub bucket_size: (u32, u32),
    pub grid_size: u32,
    pub eye_splits: u32,
    /// Option "limits" "nodebudget": split-tree nodes a bucket may visit per pixel of its
    /// sample region (at least 65536 in all) before it skips the rest with a warning.
    pub node_budget: u32,
    /// Option "limits" "expansions": the most procedural expansions held at once (0, the
    /// default, for no limit). Older ones are dropped, and regenerated if needed again.
    pub max_expansions: u32,
    /// Option "limits" "gridmemory", in bytes (given in kilobytes; 0 for no limit): how
    /// much grid memory may be held for buckets still to come. A grid beyond it is let go
    /// as soon as the bucket that made it has sampled it, and diced again by the next
    /// bucket that needs it, which costs time and changes no pixel.
    pub grid_memory: u64,
    /// Option "limits" "helpertimeout": seconds a RunProgram helper may stay silent in the
    /// middle of a reply before it is killed.
    pub helper_timeout: f64,
    pub relative_detail: f64,
    pub search: SearchPaths,
    pub statistics: i32,
    pub frame: Option<i32>,
    /// Options Streak does not act on, `Option "user"` among them, kept by
    /// "category:name" for conditional expressions (IfBegin) to read.
    pub user: std::collections::BTreeMap<String, crate::rib::Values>,
    /// The `Imager` shader, run over the filtered image before exposure and quantization.
    pub imager: Option<std::sync::Arc<Imager>>,
}

/// An imager shader as an `Imager` request bound it, and where the request was (the
/// place its run-time warnings are reported at).
#[derive(Clone, Debug, PartialEq)]
pub struct Imager {
    pub instance: crate::sl::Instance,
    pub loc: Loc,
}

/// Largest values accepted for the image, so hostile input cannot ask for terabytes.
pub const MAX_RES: u32 = 16384;
pub const MAX_SAMPLES: u32 = 64;
/// Option "limits" "gridmemory" unless set, in kilobytes (32 MB).
pub const DEFAULT_GRID_MEMORY_KB: u64 = 32 << 10;

impl Default for Options {
    fn default() -> Self {
        Options {
            xres: 640,
            yres: 480,
            pixel_aspect: 1.0,
            frame_aspect: None,
            screen_window: None,
            crop: [0.0, 1.0, 0.0, 1.0],
            projection: Projection::Orthographic,
            near: f64::EPSILON,
            far: f64::INFINITY,
            shutter: (0.0, 0.0),
            samples: (2, 2),
            filter: FilterDesc {
                kind: FilterKind::Gaussian,
                xwidth: 2.0,
                ywidth: 2.0,
            },
            exposure: (1.0, 1.0),
            quantize: None,
            quantize_z: None,
            displays: Vec::new(),
            hider: "hidden".into(),
            jitter: true,
            motion_paths: MotionPaths::All,
            depth_of_field: None,
            bucket_size: (16, 16),
            grid_size: 256,
            eye_splits: 10,
            node_budget: 64,
            max_expansions: 0,
            grid_memory: DEFAULT_GRID_MEMORY_KB << 10,
            helper_timeout: crate::exec::helpers::DEFAULT_TIMEOUT_S,
            relative_detail: 1.0,
            search: SearchPaths::default(),
            statistics: 0,
            frame: None,
            user: Default::default(),
            imager: None,
        }
    }
}

impl Options {
    pub fn aspect(&self) -> f64 {
        self.frame_aspect
            .unwrap_or(self.xres as f64 * self.pixel_aspect / self.yres.max(1) as f64)
    }

    /// The screen window: given, or derived from the frame aspect ratio.
    pub fn window(&self) -> [f64; 4] {
        if let Some(w) = self.screen_window {
            return w;
        }
        let a = self.aspect();
        if a >= 1.0 {
            [-a, a, -1.0, 1.0]
        } else {
            [-1.0, 1.0, -1.0 / a, 1.0 / a]
        }
    }

    /// Whether the shutter is open long enough for anything to move.
    pub fn has_motion_blur(&self) -> bool {
        self.shutter.1 > self.shutter.0
    }

    /// Camera space from screen space (RenderMan's projection, with screen z running from
    /// 0 at the near plane to 1 at the far plane).
    pub fn screen_from_camera(&self) -> glam::DMat4 {
        use glam::{DMat4, DVec4};
        let (n, f) = (
            self.near,
            if self.far.is_finite() {
                self.far
            } else {
                self.near * 1e12
            },
        );
        match self.projection {
            Projection::Perspective { fov } => {
                let k = 1.0 / (fov.to_radians() * 0.5).tan();
                DMat4::from_cols(
                    DVec4::new(k, 0.0, 0.0, 0.0),
                    DVec4::new(0.0, k, 0.0, 0.0),
                    DVec4::new(0.0, 0.0, f / (f - n), 1.0),
                    DVec4::new(0.0, 0.0, -f * n / (f - n), 0.0),
                )
            }
            Projection::Orthographic => DMat4::from_cols(
                DVec4::new(1.0, 0.0, 0.0, 0.0),
                DVec4::new(0.0, 1.0, 0.0, 0.0),
                DVec4::new(0.0, 0.0, 1.0 / (f - n), 0.0),
                DVec4::new(0.0, 0.0, -n / (f - n), 1.0),
            ),
        }
    }

    /// Camera space from one of the built-in image spaces: "screen", "raster" or "NDC".
    pub fn camera_from(&self, space: &str) -> glam::DMat4 {
        use glam::{DMat4, DVec3};
        let [l, r, b, t] = self.window();
        let (xr, yr) = (self.xres as f64, self.yres as f64);
        // NDC from screen: x to (x - l) / (r - l), y to (t - y) / (t - b).
        let ndc_from_screen = DMat4::from_translation(DVec3::new(-l / (r - l), t / (t - b), 0.0))
            * DMat4::from_scale(DVec3::new(1.0 / (r - l), -1.0 / (t - b), 1.0));
        let screen = self.screen_from_camera();
        let from_camera = match space {
            "screen" => screen,
            "NDC" => ndc_from_screen * screen,
            _ => DMat4::from_scale(DVec3::new(xr, yr, 1.0)) * ndc_from_screen * screen,
        };
        from_camera.inverse()
    }

    /// The crop window in pixels: `[x0, x1) x [y0, y1)`, as RenderMan rounds it.
    pub fn crop_pixels(&self) -> (u32, u32, u32, u32) {
        let c = self.crop;
        let px = |f: f64, n: u32| ((f * n as f64).ceil().clamp(0.0, n as f64)) as u32;
        let (x0, x1) = (px(c[0], self.xres), px(c[1], self.xres));
        let (y0, y1) = (px(c[2], self.yres), px(c[3], self.yres));
        (x0, x1.max(x0), y0, y1.max(y0))
    }
}

/// Which of the moving hider's paths may serve a grid (`Options::motion_paths`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionPaths {
    /// Each grid takes the cheapest path that holds it (`"all"`, the default).
    All,
    /// No sheared sample index: two-key grids the lean path can take are sampled through
    /// the time strata (`"lean"`).
    Lean,
    /// Every moving micropolygon takes the general path (`"general"`).
    General,
}

impl MotionPaths {
    /// The RIB names, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["all", "lean", "general"];

    pub fn from_name(name: &str) -> Option<MotionPaths> {
        match name {
            "all" => Some(MotionPaths::All),
            "lean" => Some(MotionPaths::Lean),
            "general" => Some(MotionPaths::General),
            _ => None,
        }
    }
}

/// Whether `kind` is a request [`apply`] carries out: one that sets a frame option.
pub fn applies_to(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Format
            | Kind::FrameAspectRatio
            | Kind::ScreenWindow
            | Kind::CropWindow
            | Kind::Projection
            | Kind::Clipping
            | Kind::Shutter
            | Kind::PixelSamples
            | Kind::PixelVariance
            | Kind::PixelFilter
            | Kind::Exposure
            | Kind::Quantize
            | Kind::Display
            | Kind::Hider
            | Kind::DepthOfField
            | Kind::Option
    )
}

/// The `Projection` names Streak takes: RISpec's two, and RenderMan's RIS cameras, which
/// are rendered as the nearest of those (with a warning).
const PROJECTIONS: &[&str] = &[
    "perspective",
    "orthographic",
    "PxrCamera",
    "PxrPerspective",
    "PxrOrthographic",
];

/// The `Hider` names Streak takes; both are its one hider.
const HIDERS: &[&str] = &["hidden", "stochastic"];

/// The `Quantize` types.
const QUANTIZE_TYPES: &[&str] = &["rgba", "z"];

/// `a, b, c`, for a message listing what is accepted.
fn accepted(list: &[&str]) -> String {
    list.join(", ")
}

/// Carries out an option request (one `applies_to` accepts) on `o`. Options are frozen
/// at WorldBegin: `in_world` refuses all but `Option` (whose user options conditionals
/// read) and `PixelVariance` (which Streak ignores).
pub fn apply(o: &mut Options, req: &Request, in_world: bool, diags: &mut Diagnostics) {
    let loc = &req.loc;
    match req.typed() {
        Typed::PixelVariance { .. } => {}
        Typed::Option { name } => set_option(o, name, req, in_world, diags),
        _ if in_world => diags.error(
            loc,
            format!(
                "{}: options cannot change inside the world block",
                req.kind.name()
            ),
        ),
        Typed::Format {
            xres: x,
            yres: y,
            pixel_aspect,
        } => {
            if x < 1 || y < 1 || x as u32 > MAX_RES || y as u32 > MAX_RES {
                diags.error(
                    loc,
                    format!("Format: resolution {x}x{y} is out of range (1 to {MAX_RES})"),
                );
                return;
            }
            o.xres = x as u32;
            o.yres = y as u32;
            o.pixel_aspect = if pixel_aspect > 0.0 {
                pixel_aspect
            } else {
                1.0
            };
        }
        Typed::FrameAspectRatio { aspect } => {
            if aspect > 0.0 {
                o.frame_aspect = Some(aspect);
            } else {
                diags.error(loc, "FrameAspectRatio: must be positive");
            }
        }
        Typed::ScreenWindow { window: w } => {
            if w[0] == w[1] || w[2] == w[3] {
                diags.error(loc, "ScreenWindow: the window is empty");
                return;
            }
            o.screen_window = Some(*w);
        }
        Typed::CropWindow { window } => {
            let c = window.map(|v| v.clamp(0.0, 1.0));
            if c[0] >= c[1] || c[2] >= c[3] {
                diags.error(loc, "CropWindow: the window is empty");
                return;
            }
            o.crop = c;
        }
        Typed::Projection { name } => projection(o, name, req, diags),
        Typed::Clipping { near: n, far: f } => {
            if !(n > 0.0 && f > n) {
                diags.error(loc, format!("Clipping: need 0 < near < far, got {n} {f}"));
                return;
            }
            o.near = n;
            o.far = f;
        }
        Typed::Shutter { open: a, close: b } => o.shutter = (a.min(b), a.max(b)),
        Typed::PixelSamples {
            xsamples: x,
            ysamples: y,
        } => {
            let c = |v: f64| (v.round().max(1.0) as u32).min(MAX_SAMPLES);
            if x > MAX_SAMPLES as f64 || y > MAX_SAMPLES as f64 {
                diags.warning(loc, format!("PixelSamples: clamped to {MAX_SAMPLES}"));
            }
            o.samples = (c(x), c(y));
        }
        Typed::PixelFilter {
            name,
            xwidth,
            ywidth,
        } => {
            let (mut xw, mut yw) = (xwidth, ywidth);
            let kind = FilterKind::from_name(name).unwrap_or_else(|| {
                // Newer renderers have filters of their own (PxrGaussian and the like);
                // the default filter is the nearest honest choice, and the warning says so.
                let names: Vec<&str> = FilterKind::names().collect();
                diags.warning_once(
                    &format!("filter:{name}"),
                    loc,
                    format!(
                        "PixelFilter: unknown filter \"{name}\"; using \"gaussian\" 2 2 \
                         (Streak has {})",
                        names.join(", ")
                    ),
                );
                (xw, yw) = (2.0, 2.0);
                FilterKind::Gaussian
            });
            if !(xw > 0.0 && yw > 0.0 && xw <= 16.0 && yw <= 16.0) {
                diags.error(loc, "PixelFilter: widths must be between 0 and 16");
                return;
            }
            o.filter = FilterDesc {
                kind,
                xwidth: xw,
                ywidth: yw,
            };
        }
        Typed::Exposure { gain, gamma } => {
            o.exposure = (gain, if gamma > 0.0 { gamma } else { 1.0 });
        }
        Typed::Quantize {
            ty,
            one,
            min,
            max,
            dither,
        } => {
            let q = Quantize {
                one,
                min,
                max,
                dither,
            };
            match ty {
                "rgba" => o.quantize = Some(q),
                "z" => o.quantize_z = Some(q),
                other => diags.warning(
                    loc,
                    format!(
                        "Quantize: unknown type \"{other}\"; ignored (Streak has {})",
                        accepted(QUANTIZE_TYPES)
                    ),
                ),
            }
        }
        Typed::Display { name, driver, mode } => {
            let d = Display {
                name: name.trim_start_matches('+').to_string(),
                driver: driver.to_string(),
                mode: mode.to_string(),
                params: req.params.clone(),
                loc: Some(req.loc.clone()),
                declared: None,
            };
            if !name.starts_with('+') {
                o.displays.clear();
            }
            o.displays.push(d);
        }
        Typed::Hider { name } => hider(o, name, req, diags),
        Typed::DepthOfField { values } => depth_of_field(o, values, loc, diags),
        // Only the requests `applies_to` accepts come here.
        _ => {}
    }
}

fn projection(o: &mut Options, name: &str, req: &Request, diags: &mut Diagnostics) {
    let loc = &req.loc;
    match name {
        "perspective" => {
            let fov = req.params.float("fov").unwrap_or(90.0);
            if !(fov > 0.0 && fov < 180.0) {
                diags.error(
                    loc,
                    format!("Projection: fov {fov} must be between 0 and 180"),
                );
                return;
            }
            o.projection = Projection::Perspective { fov };
        }
        "orthographic" => o.projection = Projection::Orthographic,
        ris @ ("PxrCamera" | "PxrPerspective") => {
            let fov = req.params.float("fov").unwrap_or(90.0);
            diags.warning_once(
                &format!("projection:{ris}"),
                loc,
                format!(
                    "Projection: \"{ris}\" is rendered as \"perspective\" with fov {fov}; its lens effects are not"
                ),
            );
            if fov > 0.0 && fov < 180.0 {
                o.projection = Projection::Perspective { fov };
            }
        }
        "PxrOrthographic" => {
            diags.warning_once(
                "projection:PxrOrthographic",
                loc,
                "Projection: \"PxrOrthographic\" is rendered as \"orthographic\"",
            );
            o.projection = Projection::Orthographic;
        }
        other => diags.error(
            loc,
            format!(
                "Projection: unknown projection \"{other}\" (Streak has {})",
                accepted(PROJECTIONS)
            ),
        ),
    }
}

fn hider(o: &mut Options, name: &str, req: &Request, diags: &mut Diagnostics) {
    let loc = &req.loc;
    if !HIDERS.contains(&name) {
        diags.warning(
            loc,
            format!(
                "Hider: unknown hider \"{name}\"; using \"hidden\" (Streak has {})",
                accepted(HIDERS)
            ),
        );
        return;
    }
    o.hider = "hidden".into();
    if let Some(j) = req.params.int("jitter") {
        o.jitter = j != 0;
    }
    if let Some(name) = req.params.string("motionpaths") {
        match MotionPaths::from_name(name) {
            Some(p) => o.motion_paths = p,
            None => diags.error(
                loc,
                format!(
                    "Hider: unknown \"motionpaths\" \"{name}\" (expected one of {})",
                    MotionPaths::NAMES.join(", ")
                ),
            ),
        }
    }
}

fn depth_of_field(o: &mut Options, values: &[Arg], loc: &Loc, diags: &mut Diagnostics) {
    let nums: Vec<f64> = values
        .iter()
        .filter_map(|a| {
            if let Arg::Float(v) = a {
                Some(*v)
            } else {
                None
            }
        })
        .collect();
    o.depth_of_field = match nums.as_slice() {
        [] => None,
        [f, l, d] if *f > 0.0 && f.is_finite() && *l > 0.0 && *d > 0.0 => Some((*f, *l, *d)),
        [f, ..] if f.is_infinite() => None,
        _ => {
            diags.error(
                loc,
                "DepthOfField: needs fstop, focallength and focaldistance (all positive)",
            );
            None
        }
    };
    if o.depth_of_field.is_some() {
        diags.warning_once(
            "dof",
            loc,
            "DepthOfField is not rendered yet; the image is pin-hole",
        );
    }
}

/// `Option name ...`: each parameter in turn. The classic options RenderMan 21 and later
/// write in the "Ri" namespace are carried out as the request of that name.
fn set_option(o: &mut Options, name: &str, req: &Request, in_world: bool, diags: &mut Diagnostics) {
    for p in req.params.iter() {
        let key = format!("{name}:{}", p.name);
        let int = |i: usize| match &p.values {
            Values::Int(v) => v.get(i).copied(),
            Values::Float(v) => v.get(i).map(|&f| f as i32),
            _ => None,
        };
        match (name, p.name.as_str()) {
            (
                "searchpath",
                which @ ("archive" | "procedural" | "shader" | "texture" | "display" | "resource"),
            ) => {
                let Some(v) = p.strings().and_then(|s| s.first()) else {
                    diags.error(
                        &req.loc,
                        format!("Option: searchpath \"{which}\" needs a string"),
                    );
                    continue;
                };
                let sp = &mut o.search;
                match which {
                    "archive" => sp.archive = searchpath::expand(v, &sp.archive),
                    "procedural" => sp.procedural = searchpath::expand(v, &sp.procedural),
                    "shader" => sp.shader = searchpath::expand(v, &sp.shader),
                    _ => {}
                }
            }
            ("limits", "bucketsize") => {
                if let (Some(x), Some(y)) = (int(0), int(1).or(int(0))) {
                    if x >= 1 && y >= 1 && x <= 1024 && y <= 1024 {
                        o.bucket_size = (x as u32, y as u32);
                    } else {
                        diags.error(
                            &req.loc,
                            "Option: limits bucketsize must be between 1 and 1024",
                        );
                    }
                }
            }
            ("limits", "gridsize") => match int(0) {
                Some(g) if (1..=1 << 20).contains(&g) => o.grid_size = g as u32,
                _ => diags.error(&req.loc, "Option: limits gridsize must be positive"),
            },
            ("limits", "eyesplits") => match int(0) {
                Some(g) if (0..=64).contains(&g) => o.eye_splits = g as u32,
                _ => diags.error(
                    &req.loc,
                    "Option: limits eyesplits must be between 0 and 64",
                ),
            },
            ("limits", "nodebudget") => match int(0) {
                Some(g) if (1..=1 << 20).contains(&g) => o.node_budget = g as u32,
                _ => diags.error(
                    &req.loc,
                    "Option: limits nodebudget must be between 1 and 1048576 nodes per pixel",
                ),
            },
            ("limits", "expansions") => match int(0) {
                Some(g) if g >= 0 => o.max_expansions = g as u32,
                _ => diags.error(&req.loc, "Option: limits expansions must be 0 or more"),
            },
            ("limits", "gridmemory") => match int(0) {
                Some(g) if g >= 0 => o.grid_memory = (g as u64) << 10,
                _ => diags.error(
                    &req.loc,
                    "Option: limits gridmemory must be 0 (no limit) or more kilobytes",
                ),
            },
            ("limits", "helpertimeout") => match p.floats().and_then(|f| f.first().copied()) {
                Some(s) if s > 0.0 && s <= 1e6 => o.helper_timeout = s,
                _ => diags.error(
                    &req.loc,
                    "Option: limits helpertimeout must be a number of seconds above 0",
                ),
            },
            ("limits", "texturememory" | "geocachememory" | "threads") => {}
            ("statistics", "endofframe") => o.statistics = int(0).unwrap_or(0),
            ("Ri", "FormatResolution") => match (int(0), int(1)) {
                (Some(x), Some(y))
                    if x >= 1 && y >= 1 && x as u32 <= MAX_RES && y as u32 <= MAX_RES =>
                {
                    (o.xres, o.yres) = (x as u32, y as u32)
                }
                _ => diags.error(
                    &req.loc,
                    format!("Option: Ri FormatResolution must be two sizes from 1 to {MAX_RES}"),
                ),
            },
            ("Ri", "FormatPixelAspectRatio" | "FrameAspectRatio" | "PixelVariance") => {
                let v = p.floats().and_then(|f| f.first().copied());
                match (p.name.as_str(), v) {
                    ("FormatPixelAspectRatio", Some(a)) if a > 0.0 => o.pixel_aspect = a,
                    ("FrameAspectRatio", Some(a)) if a > 0.0 => o.frame_aspect = Some(a),
                    ("PixelVariance", Some(_)) => {}
                    _ => diags.error(
                        &req.loc,
                        format!("Option: Ri {} must be a positive number", p.name),
                    ),
                }
            }
            ("Ri", "ScreenWindow" | "CropWindow" | "Shutter" | "Clipping") => {
                // The same checks as the request of that name: carried out as one.
                let f = p.floats().unwrap_or_default();
                let typed = match (p.name.as_str(), f) {
                    ("Shutter", &[open, close]) => Some(Typed::Shutter { open, close }),
                    ("Clipping", &[near, far]) => Some(Typed::Clipping { near, far }),
                    ("ScreenWindow", f) => <&[f64; 4]>::try_from(f)
                        .ok()
                        .map(|window| Typed::ScreenWindow { window }),
                    ("CropWindow", f) => <&[f64; 4]>::try_from(f)
                        .ok()
                        .map(|window| Typed::CropWindow { window }),
                    _ => None,
                };
                match typed {
                    Some(t) => {
                        let as_request =
                            Request::from_typed(t, req.loc.clone(), ParamList::default());
                        apply(o, &as_request, in_world, diags);
                    }
                    None => {
                        let n = if matches!(p.name.as_str(), "Shutter" | "Clipping") {
                            2
                        } else {
                            4
                        };
                        diags.error(&req.loc, format!("Option: Ri {} needs {n} numbers", p.name))
                    }
                }
            }
            ("statistics", "filelog" | "xmlfilename") => {}
            _ => {
                // User options are data for conditionals, not requests to the renderer.
                if name != "user" {
                    diags.warning_once(
                        &format!("option:{key}"),
                        &req.loc,
                        format!("Option: unknown option \"{name}\" \"{}\"", p.name),
                    );
                }
                o.user.insert(key, p.values.clone());
            }
        }
    }
}
