//! The per-frame render context: what every node of one frame reads while a bucket walks
//! it (options, camera, view, lights), where the walk's counters and diagnostics go, and
//! how a procedural is expanded with its detail. It knows nothing of buckets or of the
//! split tree, so `node` can take it without depending on the scheduler (`render`),
//! which holds one and hands it to every node.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use crate::ri::{Light, Options, Prim, Procedural, Scene};
use crate::rib::{Diagnostics, Loc};

use super::aov::{AovSet, Mode, resolve};
use super::camera::Camera;
use super::check::{BoundSites, check_children};
use super::id::Id;
use super::stats::{Stats, bump};
use super::times::MAX_SUBKEYS;
use super::view::View;

/// One procedural expansion: where the procedural was made and the detail it was given.
#[derive(Clone, Debug, PartialEq)]
pub struct Expansion {
    pub loc: Loc,
    pub detail: f64,
}

/// Everything a node needs from its frame, shared by all workers of one frame.
pub struct FrameContext<'a> {
    pub options: Arc<Options>,
    pub camera: Camera,
    /// What can be seen: the same test the scene builder's arrival cull makes.
    pub view: View,
    pub lights: Arc<Vec<Light>>,
    pub stats: Stats,
    pub(super) scene: &'a Scene,
    pub(super) diags: Mutex<Diagnostics>,
    pub(super) expansions: Mutex<Vec<Expansion>>,
    pub(super) record_expansions: bool,
    pub(super) check_bounds: bool,
    /// With `check_bounds`, the children outside their bounds, per procedural request.
    pub(super) bound_sites: Mutex<BoundSites>,
    /// The frame's arbitrary output variables (empty for most frames), what each
    /// display's mode is, and per variable whether a shader of the frame wrote it.
    pub aovs: AovSet,
    pub(super) aov_modes: Vec<Mode>,
    pub(super) aov_written: Vec<AtomicBool>,
}

impl<'a> FrameContext<'a> {
    pub fn new(scene: &'a Scene) -> FrameContext<'a> {
        let o = &scene.options;
        let view = View::new(o, scene.camera.clone());
        let (aovs, aov_modes) = resolve(o, &scene.prims);
        FrameContext {
            aov_written: aovs.list.iter().map(|_| AtomicBool::new(false)).collect(),
            aovs,
            aov_modes,
            options: o.clone(),
            camera: view.camera.clone(),
            view,
            lights: scene.lights.clone(),
            stats: Stats::default(),
            scene,
            diags: Mutex::new(Diagnostics::new()),
            expansions: Mutex::new(Vec::new()),
            record_expansions: true,
            check_bounds: false,
            bound_sites: Mutex::default(),
        }
    }

    /// Notes that a grid's shading wrote the output variables `wrote` says it did.
    pub fn note_aovs_written(&self, wrote: &[bool]) {
        for (flag, &w) in self.aov_written.iter().zip(wrote) {
            if w {
                flag.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Warns, at each display of an output variable no shader of the frame wrote, that
    /// its channels are 0.
    pub(super) fn warn_unwritten_aovs(&self) {
        for (disp, mode) in self.options.displays.iter().zip(&self.aov_modes) {
            let Mode::Aov(k) = *mode else { continue };
            if self.aov_written[k].load(Ordering::Relaxed) {
                continue;
            }
            if let Some(loc) = &disp.loc {
                let mut d = self.diags.lock().unwrap_or_else(|e| e.into_inner());
                d.warning(
                    loc,
                    format!(
                        "Display \"{}\": no shader of the frame writes \"{}\" (no surface \
                         shader has an output parameter of that name); its channels are 0",
                        disp.name, self.aovs.list[k].name
                    ),
                );
            }
        }
    }

    /// The raster window whose pixels' filters reach the image, plus a pixel.
    pub fn visible_window(&self) -> [f64; 4] {
        self.view.visible_window()
    }

    /// Expands procedural `p` of split-tree node `id` (whose RelativeDetail is
    /// `relative_detail`) with its detail; diagnostics are collected for the frame.
    pub fn expand(&self, p: &Arc<Procedural>, id: &Id, relative_detail: f64) -> Vec<Prim> {
        let detail = self.detail(p, relative_detail);
        let mut d = Diagnostics::new();
        let prims = crate::procedural::expand(
            p,
            detail,
            &self.options,
            self.camera.world_to_camera.clone(),
            &self.scene.shared,
            &mut d,
        );
        bump(&self.stats.procs_expanded, 1);
        if self.record_expansions {
            self.expansions
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(Expansion {
                    loc: p.loc.clone(),
                    detail,
                });
        }
        bump(&self.stats.primitives, prims.len() as u64);
        if self.check_bounds {
            let checked = check_children(&self.camera, p, &prims);
            self.bound_sites
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .add(Some(id), p, prims.len(), &checked);
        }
        let mut all = self.diags.lock().unwrap_or_else(|e| e.into_inner());
        all.errors += d.errors;
        all.warnings += d.warnings;
        all.items.extend(d.drain());
        prims
    }

    /// Reports, once per frame, motion that turns faster than sub-keys can follow.
    pub fn warn_unfollowed_turn(&self, loc: &Loc, turn: f64) {
        self.warn_once(
            "motion-unfollowed-turn",
            loc,
            format!(
                "motion turns {turn:.3e} degrees between two keys, more than {MAX_SUBKEYS} \
                 sub-keys can follow; its blur is only roughly that of the turn, and may be \
                 slow"
            ),
        );
    }

    /// Reports a warning once per frame under `key`, at `loc`.
    pub fn warn_once(&self, key: &str, loc: &Loc, message: String) {
        let mut d = self.diags.lock().unwrap_or_else(|e| e.into_inner());
        d.warning_once(key, loc, message);
    }

    /// Raster area of the shutter-open bound's screen rectangle, clipped to the image plus
    /// the filter apron, times RelativeDetail. A bound through the eye plane gets the whole
    /// (apron-grown) image: the largest finite value any bound can get. The whole image,
    /// not the crop window: a crop must render the same pixels as the full frame, so what
    /// a procedural is asked for cannot depend on it.
    pub fn detail(&self, p: &Procedural, relative_detail: f64) -> f64 {
        let rd = relative_detail;
        let c = &self.camera;
        let m = c.object_to_camera(&p.state.xform, c.shutter.0);
        let b = p.bound.open().transformed(&m);
        let (x0, x1, y0, y1) = (0, c.xres as i32, 0, c.yres as i32);
        let mg = self.view.margin;
        let (ix0, ix1, iy0, iy1) = (
            x0 as f64 - mg,
            x1 as f64 + mg,
            y0 as f64 - mg,
            y1 as f64 + mg,
        );
        let full = (ix1 - ix0) * (iy1 - iy0);
        if c.crosses_eye(&b) {
            bump(&self.stats.detail_clamps, 1);
            return full * rd;
        }
        let r = c.raster_rect(&b);
        let w = (r[1].min(ix1) - r[0].max(ix0)).max(0.0);
        let h = (r[3].min(iy1) - r[2].max(iy0)).max(0.0);
        w * h * rd
    }
}
