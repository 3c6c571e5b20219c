//! Frame options: camera, image, sampling, output. They are set before WorldBegin and
//! frozen there.

use crate::film::{Filter, FilterKind};
use crate::rib::{Loc, ParamList};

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
