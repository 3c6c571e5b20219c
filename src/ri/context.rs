//! The scene builder: graphics state, options, attribute and transform stacks, motion
//! blocks, instances and archives. It implements [`RiHandler`], so the RIB parser, the C
//! API and procedural expansion all drive it the same way.

use smallvec::SmallVec;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, Vec3};

use crate::geom::Aabb;
use crate::rib::{
    self, Arg, Declarations, Diagnostics, Kind, Loc, ParamList, Request, RiHandler, Typed, Values,
};

use super::attributes::{Attributes, Light, SurfaceShader};
use super::conditional::{CondLookup, CondValue, Conditionals};
use super::options::{Options, Projection};
use super::scene::{
    ArchiveNames, ArrivalCull, ArrivalCullMaker, BoundPair, FrameShared, Lifetime, Prim, PrimKind,
    ProcKind, Procedural, SavedState, Scene,
};
use super::transform::{Chain, RecentFactors};
use super::{attributes, binds, lights, options, prims, searchpath, transform};

/// The current space to camera at shutter open, from the parts of the state it needs
/// (so that a caller may hold the attributes mutably meanwhile).
fn to_camera_open(options: &Options, camera: &Chain, xform: &Chain, in_world: bool) -> DMat4 {
    let t = options.shutter.0;
    if in_world {
        camera.at(t) * xform.at(t)
    } else {
        xform.at(t)
    }
}

/// The names `Geometry` takes.
const GEOMETRIES: &[&str] = &["teapot"];

/// ReadArchive and instance nesting deeper than this is refused.
pub const MAX_NESTING: usize = 64;
/// Procedurals expanding procedurals deeper than this are refused.
pub const MAX_PROCEDURAL_DEPTH: u32 = 64;

/// What WorldEnd hands the renderer.
pub type FrameSink<'a> = Box<dyn FnMut(Scene, &mut Diagnostics) + 'a>;

/// Which frames to build, by frame number (`Context::select_frames`).
pub type FrameSelection<'a> = Box<dyn Fn(i32) -> bool + 'a>;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scope {
    Attribute,
    Transform,
    Frame,
    World,
}

/// An open motion block: its times and the requests given so far, inline for the two keys
/// most blocks have (a crowd's RIB has one a character, and would otherwise allocate for
/// both lists each time).
struct MotionBlock {
    times: SmallVec<[f64; 2]>,
    loc: Loc,
    reqs: SmallVec<[Request; 2]>,
}

struct Recording {
    is_object: bool,
    loc: Loc,
    name: String,
    reqs: Vec<Request>,
    /// Nested ArchiveBegin blocks inside an archive being recorded.
    depth: usize,
}

struct Saved {
    scope: Scope,
    attrs: Arc<Attributes>,
    xform: Arc<Chain>,
    options: Option<Box<Options>>,
    /// Frame and world blocks also end the lights, objects and inline archives defined in
    /// them; what was defined outside lives on.
    defs: Option<Box<Definitions>>,
    /// Where the block began, for messages about a block left open.
    loc: Loc,
}

/// The attributes and transforms `Resource` saved, by name.
type SavedResources = HashMap<String, (Arc<Attributes>, Arc<Chain>)>;

/// What a frame or world block restores at its end: the lights, light handles, objects
/// and inline archives defined before it began.
struct Definitions {
    lights: usize,
    light_handles: HashMap<String, u32>,
    objects: HashMap<String, Arc<Vec<Request>>>,
    inline_archives: HashMap<String, Arc<Vec<Request>>>,
}

pub struct Context<'a> {
    options: Options,
    decls: Declarations,
    in_world: bool,
    /// Building a procedural's children: no world block, options fixed.
    expanding: bool,
    camera: Arc<Chain>,
    attrs: Arc<Attributes>,
    xform: Arc<Chain>,
    /// Moving factors made lately, so that repeats are held once (`RecentFactors`).
    recent_factors: RecentFactors,
    /// DelayedReadArchive file names, each held once.
    archive_names: ArchiveNames,
    stack: Vec<Saved>,
    motion: Option<MotionBlock>,
    lights: Vec<Light>,
    shared: FrameShared,
    coordsys: HashMap<String, (Arc<Chain>, bool)>,
    recording: Option<Recording>,
    /// Files being read, innermost last, to refuse an archive that includes itself.
    files: Vec<PathBuf>,
    nesting: usize,
    base_dir: Option<Arc<Path>>,
    proc_depth: u32,
    prims: Vec<Prim>,
    /// Primitives made in this world or expansion, with those dropped on arrival.
    arrived: u32,
    /// Set by the renderer: makes each world's arrival cull at WorldBegin.
    cull_maker: Option<ArrivalCullMaker>,
    /// This world's arrival cull; surfaces it says can never be seen are counted, not kept.
    cull: Option<Box<dyn ArrivalCull>>,
    arrival_culled: u64,
    frame_count: i32,
    /// The open IfBegin blocks; requests are carried out only in their active branches.
    conditionals: Conditionals,
    /// Attributes and transforms saved by `Resource`, and the sets ResourceBegin saved.
    resource_handles: SavedResources,
    resources: Vec<SavedResources>,
    sink: Option<FrameSink<'a>>,
    /// Replaces every world's CropWindow (the renderer's `--crop` and `--tile`).
    crop_override: Option<[f64; 4]>,
    /// The frames to build; the worlds of the others are read past (`skipping_world`).
    frame_selection: Option<FrameSelection<'a>>,
    /// Inside the world block of a frame not selected: nothing is carried out until its
    /// WorldEnd, and the parser reads past the requests without building them.
    skipping_world: bool,
}

impl<'a> Context<'a> {
    /// A top-level builder; every WorldEnd hands a [`Scene`] to `sink`.
    pub fn new(sink: FrameSink<'a>) -> Self {
        Context {
            options: Options::default(),
            decls: Declarations::default(),
            in_world: false,
            expanding: false,
            camera: Arc::new(Chain::identity()),
            attrs: Arc::new(Attributes::default()),
            xform: Arc::new(Chain::identity()),
            recent_factors: RecentFactors::default(),
            archive_names: ArchiveNames::default(),
            stack: Vec::new(),
            motion: None,
            lights: Vec::new(),
            shared: FrameShared::default(),
            coordsys: HashMap::new(),
            recording: None,
            files: Vec::new(),
            nesting: 0,
            base_dir: None,
            proc_depth: 0,
            prims: Vec::new(),
            arrived: 0,
            cull_maker: None,
            cull: None,
            arrival_culled: 0,
            frame_count: 0,
            conditionals: Conditionals::new(),
            resource_handles: HashMap::new(),
            resources: Vec::new(),
            sink: Some(sink),
            crop_override: None,
            frame_selection: None,
            skipping_world: false,
        }
    }

    /// A builder for one procedural's children, restored to its saved graphics state.
    pub fn for_expansion(
        state: &SavedState,
        options: &Options,
        camera: Arc<Chain>,
        shared: &FrameShared,
    ) -> Context<'static> {
        let mut c = Context::new(Box::new(|_, _| {}));
        c.sink = None;
        c.options = options.clone();
        c.decls = state.decls.clone();
        c.in_world = true;
        c.expanding = true;
        c.camera = camera;
        c.attrs = state.attrs.clone();
        c.xform = state.xform.clone();
        c.base_dir = state.base_dir.clone();
        c.proc_depth = state.depth + 1;
        c.shared.light_handles = shared.light_handles.clone();
        c.shared.objects = shared.objects.clone();
        c.shared.inline_archives = shared.inline_archives.clone();
        c.shared.lifetimes = shared.lifetimes.clone();
        c.shared.helpers = shared.helpers.clone();
        c.shared.no_exec = shared.no_exec;
        c.shared.shaders = shared.shaders.clone();
        c
    }

    /// The primitives made so far (what an expansion produced).
    pub fn take_prims(&mut self) -> Vec<Prim> {
        std::mem::take(&mut self.prims)
    }

    /// Drops surfaces that can never be seen as they arrive, by the test `maker` makes
    /// from each world's options and camera (the renderer's `reyes::view::arrival_cull`).
    /// Without it every primitive is kept, as tools that read the scene need.
    pub fn set_arrival_cull(&mut self, maker: ArrivalCullMaker) {
        self.cull_maker = Some(maker);
    }

    /// Refuses RunProgram and DynamicLoad procedurals from now on (`--no-exec`).
    pub fn set_no_exec(&mut self, no_exec: bool) {
        self.shared.no_exec = no_exec;
    }

    /// Renders every frame with the crop window `crop` (NDC, as CropWindow takes it)
    /// whatever CropWindow the stream gives.
    pub fn set_crop(&mut self, crop: Option<[f64; 4]>) {
        self.crop_override = crop;
    }

    /// Builds only the frames whose number `selected` accepts. A frame's number is its
    /// FrameBegin's, or for a world outside any frame block its place among the worlds
    /// (the number `Scene::frame` gets). The world block of any other frame is read past:
    /// its requests are not carried out (so it reads no archives and makes no scene),
    /// and the parser reads them only as far as needed to find its WorldEnd, applying
    /// only `Declare` and `ErrorHandler`, which outlast the block. What a frame block
    /// sets before WorldBegin is still carried out, so the frames after it see the same
    /// state as in a full render.
    pub fn select_frames(&mut self, selected: FrameSelection<'a>) {
        self.frame_selection = Some(selected);
    }

    /// Ends the world block of a frame not selected: what `world_end` does to the state,
    /// without a scene.
    fn end_skipped_world(&mut self, req: &Request, diags: &mut Diagnostics) {
        self.skipping_world = false;
        self.frame_count += 1;
        self.pop(Scope::World, req, diags);
        self.in_world = false;
    }

    /// Sets the folder relative names resolve against (the top-level file's).
    pub fn set_base_dir(&mut self, dir: Option<PathBuf>) {
        self.base_dir = dir.map(Arc::from);
    }

    /// Reads and parses a RIB file into this context.
    pub fn read_file(&mut self, path: &Path, loc: &Loc, diags: &mut Diagnostics) {
        let canon = rib::archive_zip::canonical(path);
        if self.files.contains(&canon) {
            diags.error(
                loc,
                format!("ReadArchive: `{}` includes itself", path.display()),
            );
            return;
        }
        if self.nesting >= MAX_NESTING {
            diags.error(
                loc,
                format!("ReadArchive: archives nested deeper than {MAX_NESTING}"),
            );
            return;
        }
        let bytes = match rib::archive_zip::read_rib(path) {
            Ok(b) => b,
            Err(e) => {
                diags.error(loc, format!("cannot read `{}`: {e}", path.display()));
                return;
            }
        };
        let old_base = std::mem::replace(
            &mut self.base_dir,
            rib::archive_zip::folder_of(path).map(Arc::from),
        );
        self.files.push(canon);
        self.nesting += 1;
        rib::parse(&bytes, &path.to_string_lossy(), self, diags);
        self.nesting -= 1;
        self.files.pop();
        self.base_dir = old_base;
    }

    /// Checks that the stream ended with every block closed. `loc` is the stream's last
    /// line; each block still open is named with the line where it began.
    pub fn finish(&mut self, loc: &Loc, diags: &mut Diagnostics) {
        if let Some(m) = &self.motion {
            diags.error(
                loc,
                format!(
                    "the stream ends inside the MotionBegin at line {}",
                    m.loc.line
                ),
            );
        }
        if let Some(r) = &self.recording {
            let what = if r.is_object {
                "ObjectBegin"
            } else {
                "ArchiveBegin"
            };
            diags.error(
                loc,
                format!(
                    "the stream ends inside {what} \"{}\" (line {}), which is never closed",
                    r.name, r.loc.line
                ),
            );
        }
        if self.conditionals.depth() > 0 {
            diags.error(
                loc,
                format!(
                    "the stream ends inside {} IfBegin block(s); add IfEnd",
                    self.conditionals.depth()
                ),
            );
        }
        if self.expanding {
            if let Some(s) = self.stack.last() {
                diags.error(
                    loc,
                    format!(
                        "the stream ends inside the {:?}Begin at line {}",
                        s.scope, s.loc.line
                    ),
                );
            }
            return;
        }
        // Innermost first: that is the block the user most likely forgot to close.
        for s in self.stack.iter().rev() {
            let hint = if s.scope == Scope::World {
                "; the frame is not rendered"
            } else {
                ""
            };
            diags.error(
                loc,
                format!(
                    "the stream ends inside the {:?}Begin at line {} of {}{hint}",
                    s.scope, s.loc.line, s.loc.file
                ),
            );
        }
        // Only when nothing else explains the empty result (an unreadable file does).
        if self.frame_count == 0 && !self.in_world && !diags.has_errors() {
            diags.error(
                loc,
                "the stream has no WorldBegin, so there is nothing to render (an archive \
                 on its own is read with ReadArchive from a scene)",
            );
        }
    }

    fn attrs_mut(&mut self) -> &mut Attributes {
        Arc::make_mut(&mut self.attrs)
    }

    /// The current space to camera, at shutter open.
    fn to_camera_open(&self) -> DMat4 {
        to_camera_open(&self.options, &self.camera, &self.xform, self.in_world)
    }

    fn push(&mut self, scope: Scope, loc: &Loc) {
        let options = matches!(scope, Scope::Frame).then(|| Box::new(self.options.clone()));
        let defs = matches!(scope, Scope::Frame | Scope::World).then(|| {
            Box::new(Definitions {
                lights: self.lights.len(),
                light_handles: self.shared.light_handles.clone(),
                objects: self.shared.objects.clone(),
                inline_archives: self.shared.inline_archives.clone(),
            })
        });
        self.stack.push(Saved {
            scope,
            attrs: self.attrs.clone(),
            xform: self.xform.clone(),
            options,
            defs,
            loc: loc.clone(),
        });
    }

    /// Ends a block: restores what it saved.
    fn restore(&mut self, s: Saved) {
        if s.scope != Scope::Transform {
            self.attrs = s.attrs;
        }
        self.xform = s.xform;
        if let Some(o) = s.options {
            self.options = *o;
        }
        if let Some(d) = s.defs {
            self.lights.truncate(d.lights);
            self.shared.light_handles = d.light_handles;
            self.shared.objects = d.objects;
            self.shared.inline_archives = d.inline_archives;
        }
    }

    fn pop(&mut self, scope: Scope, req: &Request, diags: &mut Diagnostics) {
        match self.stack.last() {
            None => diags.error(
                &req.loc,
                format!("{} without a matching Begin", req.kind.name()),
            ),
            Some(s) if s.scope != scope => diags.error(
                &req.loc,
                format!("{} closes a {:?}Begin block", req.kind.name(), s.scope),
            ),
            Some(_) => {
                let s = self.stack.pop().expect("checked");
                self.restore(s);
            }
        }
    }

    fn add_prim(&mut self, kind: PrimKind, loc: &Loc) {
        self.add_prim_with(kind, loc, self.attrs.clone());
    }

    /// `add_prim` under `attrs` rather than the current attributes.
    fn add_prim_with(&mut self, kind: PrimKind, loc: &Loc, attrs: Arc<Attributes>) {
        let prim = Prim {
            index: self.arrived,
            kind,
            attrs,
            xform: self.xform.clone(),
            loc: loc.clone(),
        };
        self.arrived = self.arrived.saturating_add(1);
        if let Some(cull) = &self.cull
            && cull.never_seen(&prim)
        {
            self.arrival_culled += 1;
            return;
        }
        self.prims.push(prim);
    }

    fn geometry(&mut self, reqs: &[Request], times: &[f64], diags: &mut Diagnostics) {
        // String primitive variables set their shaders' string parameters: the primitive
        // takes attributes of its own.
        let strung = binds::with_string_vars(&reqs[0], &self.attrs, diags).map(Arc::new);
        let attrs = strung.as_ref().unwrap_or(&self.attrs);
        let xform = &self.xform;
        let cull = self.cull.as_deref().map(|c| {
            move |boxes: &[Aabb], keys: &[f64]| c.never_seen_boxes(boxes, keys, attrs, xform)
        });
        let built = prims::build(
            reqs,
            times,
            attrs,
            cull.as_ref().map(|c| c as prims::CullBoxes),
            diags,
        );
        match built {
            Ok(prims::Built::Surface(s)) => {
                let attrs = strung.unwrap_or_else(|| self.attrs.clone());
                self.add_prim_with(PrimKind::Surface(s), &reqs[0].loc, attrs)
            }
            Ok(prims::Built::NeverSeen) => {
                // What add_prim does with a surface its cull drops.
                self.arrived = self.arrived.saturating_add(1);
                self.arrival_culled += 1;
            }
            Ok(prims::Built::Empty) => {}
            Err(e) => diags.error(&reqs[0].loc, format!("{}: {e}", reqs[0].kind.name())),
        }
    }

    fn motion_end(&mut self, req: &Request, diags: &mut Diagnostics) {
        let Some(block) = self.motion.take() else {
            diags.error(&req.loc, "MotionEnd without MotionBegin");
            return;
        };
        if block.reqs.is_empty() {
            diags.warning(&block.loc, "MotionBegin: empty motion block");
            return;
        }
        if block.reqs.len() != block.times.len() {
            diags.error(
                &block.loc,
                format!(
                    "MotionBegin: {} times but {} {} requests",
                    block.times.len(),
                    block.reqs.len(),
                    block.reqs[0].kind.name()
                ),
            );
            return;
        }
        let kind = block.reqs[0].kind;
        // A transform's keys, unless its first key cannot be made (a degenerate Skew),
        // which is carried out alone below so that its error is given.
        let first_is_transform = match kind {
            Kind::Identity => false,
            Kind::Skew => transform::op_of(&block.reqs[0]).is_ok(),
            k => transform::applies_to(k),
        };
        if first_is_transform {
            let (xform, recent) = (&mut self.xform, &mut self.recent_factors);
            transform::apply(xform, recent, &block.reqs, &block.times, diags);
        } else if prims::is_geometry(kind) {
            self.geometry(&block.reqs, &block.times, diags);
        } else {
            diags.warning_once(
                &format!("motion:{}", kind.name()),
                &block.loc,
                format!(
                    "MotionBegin: motion of {} is not supported; using the first key",
                    kind.name()
                ),
            );
            let mut first = block.reqs.into_iter().next().expect("non-empty");
            first.loc = block.loc;
            self.execute(&first, diags);
        }
    }

    fn motion_begin(&mut self, req: &Request, diags: &mut Diagnostics) {
        if self.motion.is_some() {
            diags.error(&req.loc, "MotionBegin: motion blocks cannot nest");
            return;
        }
        let Typed::MotionBegin { times } = req.typed() else {
            return;
        };
        let times: SmallVec<[f64; 2]> = times.iter().copied().collect();
        if times.is_empty() || times.windows(2).any(|w| w[1] < w[0]) {
            diags.error(
                &req.loc,
                "MotionBegin: times must be given in increasing order",
            );
            // Swallow the block so its requests are not applied one by one.
        }
        self.motion = Some(MotionBlock {
            times,
            loc: req.loc.clone(),
            reqs: SmallVec::new(),
        });
    }

    fn light_source(&mut self, req: &Request, diags: &mut Diagnostics) {
        let (name, handle) = match req.typed() {
            Typed::LightSource { name, handle }
            | Typed::AreaLightSource { name, handle }
            | Typed::Light { name, handle } => (name, handle.key()),
            _ => return,
        };
        let what = req.kind.name();
        if self.expanding {
            diags.warning(
                &req.loc,
                format!("{what}: lights cannot be added by a procedural; ignored"),
            );
            return;
        }
        let sl = match req.kind {
            Kind::LightSource => {
                self.sl_shader(req, name, &[crate::sl::ast::ShaderKind::Light], diags)
            }
            _ => None,
        };
        let built = match (req.kind, sl) {
            (_, Some(b)) => Some(super::Light {
                kind: super::LightKind::Program(Arc::new(b)),
                color: Vec3::ZERO,
            }),
            (Kind::LightSource, None) => lights::build(name, &req.params, &self.to_camera_open()),
            _ => None,
        };
        let light = match built {
            Some(light) => {
                if !matches!(light.kind, super::LightKind::Program(_)) {
                    lights::check_params(name, &req.params, &req.loc, what, diags);
                }
                light
            }
            None => match lights::stand_in(name, &req.params, &self.to_camera_open()) {
                Some((light, like)) => {
                    diags.warning_once(
                        &format!("light:{name}"),
                        &req.loc,
                        format!("{what}: \"{name}\" is not run; {like} stands in for it"),
                    );
                    light
                }
                None => {
                    let why = if req.kind == Kind::AreaLightSource {
                        "area lights are not run yet"
                    } else {
                        "unknown light shader"
                    };
                    diags.warning_once(
                        &format!("light:{name}"),
                        &req.loc,
                        format!(
                            "{what}: {why} \"{name}\"; light {handle} exists but gives no light"
                        ),
                    );
                    lights::dark()
                }
            },
        };
        let idx = self.lights.len() as u32;
        self.lights.push(light);
        self.shared.light_handles.insert(handle, idx);
        self.attrs_mut().lights.push(idx);
    }

    /// The Shading Language shader `name` that `req` asks for, found along the shader
    /// searchpath (`sl::bind::for_request`); None when there is no `.sl` of that name.
    fn sl_shader(
        &self,
        req: &Request,
        name: &str,
        want: &[crate::sl::ast::ShaderKind],
        diags: &mut Diagnostics,
    ) -> Option<crate::sl::bind::Bound> {
        let (paths, base) = (&self.options.search.shader, self.base_dir.as_deref());
        let resolve = |n: &str| searchpath::resolve(n, paths, base);
        let place = format!("{paths:?} {base:?}");
        let what = req.kind.name();
        let m = self.to_camera_open();
        let find = (place.as_str(), resolve);
        let cache = &self.shared.shaders;
        crate::sl::bind::for_request(
            cache,
            what,
            name,
            want,
            &req.params,
            &m,
            find,
            &req.loc,
            diags,
        )
    }

    fn illuminate(&mut self, req: &Request, diags: &mut Diagnostics) {
        let Typed::Illuminate { light, on } = req.typed() else {
            return;
        };
        let handle = light.key();
        let Some(&idx) = self.shared.light_handles.get(&handle) else {
            diags.error(
                &req.loc,
                format!("Illuminate: no light with handle {handle}"),
            );
            return;
        };
        let on = on != 0;
        let lights = &mut self.attrs_mut().lights;
        lights.retain(|&mut l| l != idx);
        if on {
            lights.push(idx);
            lights.sort_unstable();
        }
    }

    fn procedural(&mut self, req: &Request, diags: &mut Diagnostics) {
        let name = req.kind.name();
        // Borrowed from the request, not copied: a crowd's RIB is mostly procedurals.
        // Procedural: [data...] [bound]. Procedural2: named parameters, meta ones included.
        let (generator, data, simple_bound, bound_kind) = match req.typed() {
            Typed::Procedural {
                generator,
                data,
                bound,
            } => (generator, data, Some(&bound[..]), "SimpleBound"),
            Typed::Procedural2 {
                generator,
                bound_routine,
            } => {
                let bound = ["__bound", "___bound", "bound"]
                    .iter()
                    .find_map(|n| req.params.floats(n));
                (generator, &[][..], bound, bound_routine)
            }
            _ => return,
        };
        let proc2 = req.kind == Kind::Procedural2;
        if self.shared.no_exec && matches!(generator, "RunProgram" | "DynamicLoad") {
            let what = if generator == "RunProgram" {
                "running programs"
            } else {
                "loading code"
            };
            diags.error(
                &req.loc,
                format!("{name}: {generator} refused: --no-exec forbids {what}"),
            );
            return;
        }
        let bad =
            |diags: &mut Diagnostics, msg: &str| diags.error(&req.loc, format!("{name}: {msg}"));
        let kind = match generator {
            // RenderMan for Maya writes the Procedural2 form as DelayedReadArchive2.
            "DelayedReadArchive" | "DelayedReadArchive2" => {
                let file = if proc2 {
                    req.params.string("filename")
                } else {
                    data.first().map(String::as_str)
                };
                let Some(filename) = file else {
                    return bad(diags, "DelayedReadArchive needs a file name");
                };
                ProcKind::DelayedReadArchive {
                    filename: self.archive_names.share(filename),
                }
            }
            "RunProgram" if !proc2 => {
                let (Some(program), Some(datablock)) = (data.first(), data.get(1)) else {
                    return bad(diags, "RunProgram needs [\"program\" \"datablock\"]");
                };
                ProcKind::RunProgram {
                    program: program.clone(),
                    datablock: datablock.clone(),
                }
            }
            "DynamicLoad" if !proc2 => {
                let (Some(dso), Some(initial)) = (data.first(), data.get(1)) else {
                    return bad(diags, "DynamicLoad needs [\"dsoname\" \"initial string\"]");
                };
                ProcKind::DynamicLoad {
                    dso: dso.clone(),
                    initial: initial.clone(),
                }
            }
            "DynamicLoad" => {
                let Some(dso) = ["___dsoname", "__dsoname", "dsoname"]
                    .iter()
                    .find_map(|n| req.params.string(n))
                else {
                    return bad(diags, "DynamicLoad needs \"string __dsoname\"");
                };
                // Meta-parameters steer the renderer; only the plugin's own reach it.
                let params = ParamList(
                    req.params
                        .0
                        .iter()
                        .filter(|p| !crate::exec::plugin::is_meta_parameter(&p.name))
                        .cloned()
                        .collect(),
                );
                ProcKind::DynamicLoad2 {
                    dso: dso.to_string(),
                    params,
                }
            }
            other => {
                let has = if proc2 {
                    "DelayedReadArchive, DelayedReadArchive2, DynamicLoad"
                } else {
                    "DelayedReadArchive, RunProgram, DynamicLoad"
                };
                return bad(
                    diags,
                    &format!("unknown procedural \"{other}\" (Streak has {has})"),
                );
            }
        };
        let bound = match bound_kind {
            "SimpleBound" => match simple_bound.filter(|b| b.len() == 6) {
                Some(b) => BoundPair::single(Aabb::from_rib(b)),
                None => return bad(diags, "needs a bound of 6 numbers"),
            },
            "DSOBound" => match &kind {
                ProcKind::DynamicLoad2 { dso, params } => match self.dso_bound(dso, params) {
                    Ok(b) => b,
                    Err(why) => return bad(diags, &format!("DSOBound: {why}")),
                },
                _ => return bad(diags, "DSOBound needs a DynamicLoad procedural"),
            },
            other => {
                return bad(
                    diags,
                    &format!(
                        "unknown bound routine \"{other}\" (Streak has SimpleBound, DSOBound)"
                    ),
                );
            }
        };
        self.make_procedural(kind, bound, None, &req.loc, diags);
    }

    /// Finds a plugin by name: `$ARCH`/`%ARCH` expanded, along the procedural searchpath
    /// (whose `@` is the including file's folder, then the working directory), with or
    /// without its `.so` extension.
    pub fn resolve_plugin(&self, name: &str) -> Result<PathBuf, String> {
        let name = crate::exec::plugin::expand_arch(name, &crate::exec::plugin::arch());
        let search = &self.options.search.procedural;
        let base = self.base_dir.as_deref();
        searchpath::resolve(&name, search, base)
            .or_else(|| searchpath::resolve(&format!("{name}.so"), search, base))
            .ok_or_else(|| format!("cannot find plugin `{name}` along the procedural searchpath"))
    }

    /// Asks a plugin's Bound routine for the box pair at shutter open and close.
    fn dso_bound(&self, dso: &str, params: &ParamList) -> Result<BoundPair, String> {
        let plugin = crate::exec::plugin::load(&self.resolve_plugin(dso)?)?;
        let bound = plugin.need(plugin.bound, "Bound")?;
        let c = crate::exec::plugin::CParams::new(params);
        let mut out = [[0f32; 6]; 2];
        {
            let _guard = plugin.lock.lock();
            // SAFETY: Bound takes n tokens and values laid out as C expects (CParams keeps
            // them alive for the call) and writes two RtBounds into `out`.
            unsafe { bound(c.n(), c.tokens(), c.values(), out.as_mut_ptr()) };
        }
        let b = |r: &[f32; 6]| Aabb::from_rib(&r.map(f64::from));
        let pair = BoundPair::new(b(&out[0]), b(&out[1]));
        let finite = |b: &Aabb| b.min.is_finite() && b.max.is_finite();
        if !(finite(&pair.open()) && finite(&pair.close())) {
            return Err(format!("`{dso}` gave a bound that is not finite"));
        }
        Ok(pair)
    }

    /// Adds a procedural made by a request or by a plugin, in the current graphics state.
    pub fn make_procedural(
        &mut self,
        kind: ProcKind,
        bound: BoundPair,
        blind: Option<Box<crate::exec::plugin::Blind>>,
        loc: &Loc,
        diags: &mut Diagnostics,
    ) {
        if self.proc_depth >= MAX_PROCEDURAL_DEPTH {
            diags.error(
                loc,
                format!("Procedural: procedurals nested deeper than {MAX_PROCEDURAL_DEPTH}"),
            );
            return;
        }
        let state = SavedState {
            attrs: self.attrs.clone(),
            xform: self.xform.clone(),
            decls: self.decls.clone(),
            base_dir: self.base_dir.clone(),
            depth: self.proc_depth,
        };
        let p = Procedural {
            kind,
            bound,
            state,
            loc: loc.clone(),
            lifetime: Lifetime::new(&self.shared.lifetimes),
            blind,
        };
        self.add_prim(PrimKind::Procedural(Arc::new(p)), loc);
    }

    /// The matrix from a named space to camera space at shutter open, for
    /// RiTransformPoints: "camera", "object" (and "current" and "shader", which Streak does
    /// not tell apart from it), "world", "screen", "raster", "NDC", or a coordinate system
    /// named by CoordinateSystem or Camera. `None` for a name that is none of these.
    pub fn space_to_camera(&self, name: &str) -> Option<DMat4> {
        let t = self.options.shutter.0;
        let world = || {
            if self.in_world {
                self.camera.at(t)
            } else {
                DMat4::IDENTITY
            }
        };
        Some(match name {
            "camera" => DMat4::IDENTITY,
            "object" | "current" | "shader" => self.to_camera_open(),
            "world" => world(),
            "screen" | "raster" | "NDC" => self.options.camera_from(name),
            _ => {
                let (chain, camera_relative) = self.coordsys.get(name)?;
                // Named outside the world, a system's chain already ends in camera space.
                if *camera_relative {
                    chain.at(t)
                } else {
                    world() * chain.at(t)
                }
            }
        })
    }

    /// The attributes in force (for RxAttribute).
    pub fn attributes(&self) -> &Attributes {
        &self.attrs
    }

    /// The options in force (for RxOption).
    pub fn options(&self) -> &Options {
        &self.options
    }

    fn read_archive(&mut self, req: &Request, diags: &mut Diagnostics) {
        let Typed::ReadArchive { name } = req.typed() else {
            return;
        };
        if let Some(reqs) = self.shared.inline_archives.get(name).cloned() {
            self.replay(&reqs, &req.loc, diags);
            return;
        }
        match searchpath::resolve(name, &self.options.search.archive, self.base_dir.as_deref()) {
            Some(path) => self.read_file(&path, &req.loc, diags),
            None => diags.error(&req.loc, format!("ReadArchive: cannot find `{name}`")),
        }
    }

    fn replay(&mut self, reqs: &[Request], loc: &Loc, diags: &mut Diagnostics) {
        if self.nesting >= MAX_NESTING {
            diags.error(loc, format!("instances nested deeper than {MAX_NESTING}"));
            return;
        }
        self.nesting += 1;
        for r in reqs {
            self.request(r.clone(), diags);
        }
        self.nesting -= 1;
    }

    fn world_end(&mut self, req: &Request, diags: &mut Diagnostics) {
        while let Some(s) = self.stack.last() {
            if s.scope == Scope::World {
                break;
            }
            diags.error(
                &req.loc,
                format!(
                    "WorldEnd: the {:?}Begin at line {} is still open",
                    s.scope, s.loc.line
                ),
            );
            let s = self.stack.pop().expect("checked");
            self.restore(s);
        }
        self.frame_count += 1;
        // The scene takes the lights and definitions as they stand at WorldEnd; ending the
        // world block then drops those made inside it, and keeps those made outside for the
        // frames that follow.
        let no_exec = self.shared.no_exec;
        let shared = FrameShared {
            light_handles: self.shared.light_handles.clone(),
            objects: self.shared.objects.clone(),
            inline_archives: self.shared.inline_archives.clone(),
            lifetimes: std::mem::take(&mut self.shared.lifetimes),
            helpers: std::mem::take(&mut self.shared.helpers),
            no_exec,
            // The next frame compiles its shaders afresh.
            shaders: std::mem::take(&mut self.shared.shaders),
        };
        // Doubling left up to half the list unused; the renderer holds it all frame.
        self.prims.shrink_to_fit();
        let scene = Scene {
            options: Arc::new(self.options.clone()),
            camera: self.camera.clone(),
            lights: Arc::new(self.lights.clone()),
            prims: std::mem::take(&mut self.prims),
            arrival_culled: std::mem::take(&mut self.arrival_culled),
            shared: Arc::new(shared),
            frame: self.options.frame.unwrap_or(self.frame_count),
        };
        self.arrived = 0;
        self.cull = None;
        self.pop(Scope::World, req, diags);
        self.in_world = false;
        self.coordsys
            .retain(|_, (_, camera_relative)| *camera_relative);
        if let Some(sink) = self.sink.as_mut() {
            sink(scene, diags);
        }
    }

    /// Applies one request that is not being recorded or gathered into a motion block:
    /// options, attributes and transforms in the modules of the state they change, the
    /// rest (blocks, lights, shaders, definitions, archives, geometry) here.
    fn execute(&mut self, req: &Request, diags: &mut Diagnostics) {
        if !req.kind.supported() {
            diags.warning_once(
                req.kind.name(),
                &req.loc,
                format!("{} is not supported yet; skipped", req.kind.name()),
            );
            return;
        }
        let loc = &req.loc;
        match req.kind {
            // A crowd's own requests first, each a single kind, then the groups most
            // requests of a large scene belong to: geometry, then transforms and
            // attributes, then options.
            Kind::AttributeBegin => self.push(Scope::Attribute, loc),
            Kind::AttributeEnd => self.pop(Scope::Attribute, req, diags),
            Kind::MotionBegin => self.motion_begin(req, diags),
            Kind::MotionEnd => self.motion_end(req, diags),
            Kind::Procedural | Kind::Procedural2 => self.procedural(req, diags),
            k if prims::is_geometry(k) => self.geometry(std::slice::from_ref(req), &[], diags),
            k if transform::applies_to(k) => transform::apply(
                &mut self.xform,
                &mut self.recent_factors,
                std::slice::from_ref(req),
                &[],
                diags,
            ),
            k if attributes::applies_to(k) => {
                let (o, c, x, w) = (&self.options, &self.camera, &self.xform, self.in_world);
                let to_camera = || to_camera_open(o, c, x, w);
                attributes::apply(&mut self.attrs, req, to_camera, diags)
            }
            Kind::Imager => self.imager(req, diags),
            k if options::applies_to(k) => {
                options::apply(&mut self.options, req, self.in_world, diags);
                // An arbitrary output's mode is typed by the declarations as they stand
                // at the request.
                if k == Kind::Display
                    && let Some(d) = self.options.displays.last_mut()
                {
                    d.type_mode(&self.decls);
                }
            }
            Kind::Version | Kind::Declare | Kind::ErrorHandler | Kind::ArchiveRecord => {}
            Kind::FrameBegin => self.frame_begin(req, diags),
            Kind::FrameEnd => self.pop(Scope::Frame, req, diags),
            Kind::WorldBegin => self.world_begin(req, diags),
            Kind::WorldEnd => {
                if !self.in_world || self.expanding {
                    diags.error(loc, "WorldEnd without WorldBegin");
                    return;
                }
                self.world_end(req, diags);
            }
            Kind::TransformBegin => self.push(Scope::Transform, loc),
            Kind::TransformEnd => self.pop(Scope::Transform, req, diags),
            Kind::RelativeDetail => self.relative_detail(req, diags),
            Kind::LightSource | Kind::AreaLightSource | Kind::Light => {
                self.light_source(req, diags)
            }
            Kind::Illuminate => self.illuminate(req, diags),
            Kind::Surface => self.surface(req, diags),
            Kind::Displacement | Kind::Atmosphere | Kind::Interior | Kind::Exterior => {
                self.volume_or_displacement(req, diags)
            }
            Kind::Bxdf => self.bxdf(req, diags),
            Kind::Pattern
            | Kind::Integrator
            | Kind::LightFilter
            | Kind::DisplayFilter
            | Kind::SampleFilter => self.ris_not_run(req, diags),
            Kind::Camera => self.camera(req),
            Kind::CoordinateSystem | Kind::ScopedCoordinateSystem => self.coordinate_system(req),
            Kind::CoordSysTransform => self.coord_sys_transform(req, diags),
            Kind::ObjectBegin | Kind::ArchiveBegin => self.record(req),
            Kind::ObjectEnd => diags.error(loc, "ObjectEnd without ObjectBegin"),
            Kind::ObjectInstance => self.object_instance(req, diags),
            Kind::ArchiveEnd => diags.error(loc, "ArchiveEnd without ArchiveBegin"),
            Kind::ReadArchive => self.read_archive(req, diags),
            Kind::Resource => self.resource(req, diags),
            Kind::ResourceBegin => self.resources.push(self.resource_handles.clone()),
            Kind::ResourceEnd => match self.resources.pop() {
                Some(saved) => self.resource_handles = saved,
                None => diags.error(loc, "ResourceEnd without ResourceBegin"),
            },
            Kind::Geometry => self.named_geometry(req, diags),
            k => diags.warning_once(
                k.name(),
                loc,
                format!("{} is not supported yet; skipped", k.name()),
            ),
        }
    }

    /// ObjectBegin and ArchiveBegin: the requests up to the matching end are kept, not
    /// carried out.
    fn record(&mut self, req: &Request) {
        let (is_object, name) = match req.typed() {
            Typed::ObjectBegin { handle } => (true, handle.key()),
            Typed::ArchiveBegin { name } => (false, name.to_string()),
            _ => return,
        };
        self.recording = Some(Recording {
            is_object,
            loc: req.loc.clone(),
            name,
            reqs: Vec::new(),
            depth: 0,
        });
    }

    /// `Geometry`: the named geometry Streak has.
    fn named_geometry(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        match req.typed() {
            Typed::Geometry { ty: "teapot" } => {
                let mesh =
                    crate::geom::patch::Mesh::new(super::teapot::teapot(), Default::default());
                self.add_prim(PrimKind::Surface(Arc::new(mesh)), loc);
            }
            Typed::Geometry { ty } => diags.warning_once(
                &format!("Geometry:{ty}"),
                loc,
                format!(
                    "Geometry: unknown geometry \"{ty}\"; skipped (Streak has {})",
                    GEOMETRIES.join(", ")
                ),
            ),
            _ => {}
        }
    }

    /// FrameBegin: a frame block, which also saves the options.
    fn frame_begin(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        if self.in_world {
            diags.error(loc, "FrameBegin inside the world block");
            return;
        }
        self.push(Scope::Frame, loc);
        if let Typed::FrameBegin { frame: Some(n) } = req.typed() {
            self.options.frame = Some(n);
        }
    }

    /// WorldBegin: the camera is the current transform; options are frozen from here.
    fn world_begin(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        if self.in_world {
            diags.error(loc, "WorldBegin inside the world block");
            return;
        }
        self.push(Scope::World, loc);
        self.in_world = true;
        let frame = self.options.frame.unwrap_or(self.frame_count + 1);
        if self.frame_selection.as_ref().is_some_and(|s| !s(frame)) {
            self.skipping_world = true;
            return;
        }
        if let Some(c) = self.crop_override {
            self.options.crop = c;
        }
        self.camera = self.xform.clone();
        self.xform = Arc::new(Chain::identity());
        self.attrs_mut().relative_detail = self.options.relative_detail;
        self.cull = self
            .cull_maker
            .map(|make| make(&self.options, &self.camera));
    }

    /// Surface: a Shading Language shader along the searchpath, else a built-in one.
    fn surface(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let Typed::Surface { name } = req.typed() else {
            return;
        };
        if let Some(b) = self.sl_shader(req, name, &[crate::sl::ast::ShaderKind::Surface], diags) {
            self.attrs_mut().surface = Arc::new(SurfaceShader::Program(Arc::new(b)));
            return;
        }
        let shader = SurfaceShader::from_request(name, &req.params).unwrap_or_else(|| {
            diags.warning_once(
                &format!("surface:{name}"),
                loc,
                format!("Surface: unknown shader \"{name}\"; using defaultsurface"),
            );
            SurfaceShader::Default
        });
        if let Some(ok) = SurfaceShader::accepted(name) {
            // A misspelt parameter would otherwise be dropped without a word.
            for p in req.params.iter() {
                let n = p.name.as_str();
                if ok.contains(&n) || n.starts_with("__") {
                    continue;
                }
                let takes = if ok.is_empty() {
                    "it takes none".to_string()
                } else {
                    format!("it takes {}", ok.join(", "))
                };
                diags.warning_once(
                    &format!("surfaceparam:{name}:{n}"),
                    loc,
                    format!("Surface: \"{name}\" has no parameter \"{n}\"; {takes}"),
                );
            }
        }
        self.attrs_mut().surface = Arc::new(shader);
    }

    /// Imager: an imager shader along the searchpath, else the built-in `background`;
    /// `"null"` turns the imager off. The shader replaces the frame's imager either way:
    /// one that cannot be run leaves none, with a warning that it is not run.
    fn imager(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let Typed::Imager { name } = req.typed() else {
            return;
        };
        if self.in_world {
            diags.error(loc, "Imager: options cannot change inside the world block");
            return;
        }
        use crate::sl::ast::ShaderKind;
        let instance = match self.sl_shader(req, name, &[ShaderKind::Imager], diags) {
            Some(b) => Some(b.instance),
            None => crate::sl::bind::embedded(name)
                .filter(|p| p.kind == ShaderKind::Imager)
                .map(|prog| {
                    let m = self.to_camera_open();
                    let (inst, warnings) =
                        crate::sl::bind::bind_params(prog, Vec::new(), &req.params, &m);
                    for w in warnings {
                        diags.warning_once(
                            &format!("imager:{name}:{w}"),
                            loc,
                            format!("Imager: {w}"),
                        );
                    }
                    inst
                }),
        };
        if instance.is_none() && name != "null" {
            diags.warning_once(
                &format!("imager:{name}"),
                loc,
                format!(
                    "Imager: \"{name}\" is not run: no {name}.sl along the shader searchpath \
                     that compiles to an imager, and no built-in imager of that name \
                     (Streak has background)"
                ),
            );
        }
        self.options.imager = instance.map(|instance| {
            Arc::new(options::Imager {
                instance,
                loc: loc.clone(),
            })
        });
    }

    /// Displacement, Atmosphere, Interior and Exterior.
    fn volume_or_displacement(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let name = match req.typed() {
            Typed::Displacement { name }
            | Typed::Atmosphere { name }
            | Typed::Interior { name }
            | Typed::Exterior { name } => name,
            _ => return,
        };
        let shader: Arc<str> = Arc::from(name);
        if matches!(req.kind, Kind::Displacement | Kind::Atmosphere) {
            let want = match req.kind {
                Kind::Displacement => crate::sl::ast::ShaderKind::Displacement,
                _ => crate::sl::ast::ShaderKind::Volume,
            };
            let b = self.sl_shader(req, name, &[want], diags).map(Arc::new);
            let found = b.is_some();
            let a = self.attrs_mut();
            if req.kind == Kind::Displacement {
                a.displacement_shader = b;
                a.displacement = found.then(|| shader.clone());
            } else {
                a.atmosphere_shader = b;
                a.volumes[0] = found.then(|| shader.clone());
            }
            if found {
                return;
            }
        }
        diags.warning_once(
            &format!("notrun:{}", req.kind.name()),
            loc,
            format!("{}: \"{name}\" is kept as an attribute but not run; only built-in surfaces and lights are", req.kind.name()),
        );
        let a = self.attrs_mut();
        match req.kind {
            Kind::Displacement => a.displacement = Some(shader),
            Kind::Atmosphere => a.volumes[0] = Some(shader),
            Kind::Interior => a.volumes[1] = Some(shader),
            _ => a.volumes[2] = Some(shader),
        }
    }

    /// RelativeDetail: an option before the world block, an attribute in it.
    fn relative_detail(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let Typed::RelativeDetail { detail: d } = req.typed() else {
            return;
        };
        if d < 0.0 {
            diags.error(loc, "RelativeDetail: must not be negative");
            return;
        }
        if self.in_world {
            self.attrs_mut().relative_detail = d;
        } else {
            self.options.relative_detail = d;
            self.attrs_mut().relative_detail = d;
        }
    }

    /// ObjectInstance: the object's requests, replayed in an attribute block.
    fn object_instance(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let Typed::ObjectInstance { handle } = req.typed() else {
            return;
        };
        let h = handle.key();
        match self.shared.objects.get(&h).cloned() {
            Some(reqs) => {
                self.push(Scope::Attribute, loc);
                self.replay(&reqs, loc, diags);
                let end =
                    Request::from_typed(Typed::AttributeEnd {}, loc.clone(), Default::default());
                self.pop(Scope::Attribute, &end, diags);
            }
            None => diags.error(loc, format!("ObjectInstance: no object with handle {h}")),
        }
    }

    /// Bxdf: a RIS surface, stood in for by a built-in one where there is one.
    fn bxdf(&mut self, req: &Request, diags: &mut Diagnostics) {
        let loc = &req.loc;
        let Typed::Bxdf { name, .. } = req.typed() else {
            return;
        };
        match super::ris::bxdf(name, &req.params) {
            Some(stand_in) => {
                diags.warning_once(
                    &format!("bxdf:{name}"),
                    loc,
                    format!(
                        "Bxdf: \"{name}\" is not run; the built-in \"{}\" stands in for it, with its colour",
                        stand_in.like
                    ),
                );
                let a = self.attrs_mut();
                a.surface = Arc::new(stand_in.shader);
                if let Some(c) = stand_in.color {
                    a.color = c;
                }
            }
            None => diags.warning_once(
                &format!("bxdf:{name}"),
                loc,
                format!(
                    "Bxdf: \"{name}\" is not run and has no stand-in; the surface is left as it was"
                ),
            ),
        }
    }

    /// Pattern, Integrator, LightFilter, DisplayFilter, SampleFilter: not run.
    fn ris_not_run(&mut self, req: &Request, diags: &mut Diagnostics) {
        let name = match req.typed() {
            Typed::Pattern { name, .. }
            | Typed::Integrator { name, .. }
            | Typed::LightFilter { name, .. }
            | Typed::DisplayFilter { name, .. }
            | Typed::SampleFilter { name, .. } => name,
            _ => return,
        };
        let why = match req.kind {
            Kind::Pattern => "parameters connected to it keep their own values",
            Kind::Integrator => "surfaces are shaded by their built-in shaders and lights",
            _ => "the image is as if it were absent",
        };
        diags.warning_once(
            &format!("ris:{}", req.kind.name()),
            &req.loc,
            format!(
                "{}: \"{name}\" is not run (Streak runs no RIS nodes); {why}",
                req.kind.name(),
            ),
        );
    }

    /// CoordinateSystem and ScopedCoordinateSystem (and Camera): the current transform
    /// under a name, kept past the world block if named outside it.
    fn coordinate_system(&mut self, req: &Request) {
        let name = match req.typed() {
            Typed::CoordinateSystem { name }
            | Typed::ScopedCoordinateSystem { name }
            | Typed::Camera { name } => name,
            _ => return,
        };
        self.coordsys
            .insert(name.to_string(), (self.xform.clone(), !self.in_world));
    }

    /// Camera: a named coordinate system at the camera transform.
    fn camera(&mut self, req: &Request) {
        // A named camera is a coordinate system at the current (camera) transform;
        // its projection parameters, where given, are those of a perspective camera.
        self.coordinate_system(req);
        if let Some(fov) = req.params.float("fov")
            && !self.in_world
            && fov > 0.0
            && fov < 180.0
        {
            self.options.projection = Projection::Perspective { fov };
        }
    }

    /// IfBegin, ElseIf, Else and IfEnd. A condition that cannot be evaluated is an error and
    /// counts as false, so none of what it guards is drawn by mistake.
    fn conditional(&mut self, req: &Request, diags: &mut Diagnostics) {
        let mut failure = None;
        let mut eval =
            |condition: &str, ctx: &Context| match super::conditional::evaluate(condition, ctx) {
                Ok(v) => v,
                Err(e) => {
                    failure = Some(e);
                    false
                }
            };
        let (condition, result) = match req.typed() {
            Typed::IfBegin { condition } => {
                let outer = self.conditionals.active();
                let cond = outer && eval(condition, self);
                self.conditionals.begin(cond);
                (condition, Ok(()))
            }
            Typed::ElseIf { condition } => {
                let this = &*self;
                let mut c = self.conditionals.clone();
                let r = c.else_if(|| eval(condition, this));
                self.conditionals = c;
                (condition, r)
            }
            Typed::Else {} => ("", self.conditionals.else_()),
            _ => ("", self.conditionals.end()),
        };
        if let Some(e) = failure {
            diags.error(
                &req.loc,
                format!(
                    "{}: cannot evaluate \"{condition}\": {e}; the branch is not taken",
                    req.kind.name(),
                ),
            );
        }
        if let Err(e) = result {
            diags.error(&req.loc, format!("{}: {e}", req.kind.name()));
        }
    }

    /// `Resource handle "attributes" "string operation" "save"|"restore"` (RISpec 3.3): saves
    /// the attributes and transform under a name, or brings them back.
    fn resource(&mut self, req: &Request, diags: &mut Diagnostics) {
        let Typed::Resource { handle, ty } = req.typed() else {
            return;
        };
        if ty != "attributes" {
            diags.warning_once(
                &format!("resource:{ty}"),
                &req.loc,
                format!(
                    "Resource: type \"{ty}\" is not supported; skipped (Streak has \"attributes\")"
                ),
            );
            return;
        }
        match req.params.string("operation").unwrap_or("save") {
            "save" => {
                self.resource_handles
                    .insert(handle.to_string(), (self.attrs.clone(), self.xform.clone()));
            }
            "restore" => match self.resource_handles.get(handle) {
                Some((a, x)) => (self.attrs, self.xform) = (a.clone(), x.clone()),
                None => diags.error(
                    &req.loc,
                    format!("Resource: no saved attributes named \"{handle}\""),
                ),
            },
            other => diags.warning(
                &req.loc,
                format!("Resource: unknown operation \"{other}\" (save or restore); skipped"),
            ),
        }
    }

    fn coord_sys_transform(&mut self, req: &Request, diags: &mut Diagnostics) {
        let Typed::CoordSysTransform { name } = req.typed() else {
            return;
        };
        let cam_inv = || Chain::from_matrix(self.camera.at(self.options.shutter.0).inverse());
        let chain = match name {
            "world" => Chain::identity(),
            "object" => return,
            "camera" if self.in_world => cam_inv(),
            "camera" => Chain::identity(),
            "screen" | "raster" | "NDC" => {
                let to_camera = self.options.camera_from(name);
                if self.in_world {
                    cam_inv().then(&Chain::from_matrix(to_camera))
                } else {
                    Chain::from_matrix(to_camera)
                }
            }
            _ => match self.coordsys.get(name) {
                Some((c, camera_relative)) if *camera_relative && self.in_world => {
                    cam_inv().then(c)
                }
                Some((c, _)) => (**c).clone(),
                None => {
                    diags.error(
                        &req.loc,
                        format!("CoordSysTransform: unknown coordinate system \"{name}\""),
                    );
                    return;
                }
            },
        };
        self.xform = Arc::new(chain);
    }

    fn check_finite(req: &Request) -> bool {
        fn arg_ok(a: &Arg) -> bool {
            match a {
                Arg::Float(v) => v.is_finite(),
                Arg::Floats(_) | Arg::InlineFloats { .. } => {
                    a.as_floats().unwrap_or(&[]).iter().all(|x| x.is_finite())
                }
                Arg::List(items) => items.iter().all(arg_ok),
                _ => true,
            }
        }
        req.args.iter().all(arg_ok)
            && req.params.iter().all(|p| match &p.values {
                Values::Float(v) => v.iter().all(|x| x.is_finite()),
                _ => true,
            })
    }
}

impl RiHandler for Context<'_> {
    fn request(&mut self, req: Request, diags: &mut Diagnostics) {
        self.receive(&mut Some(req), false, diags);
    }

    fn parsed_request(&mut self, slot: &mut Option<Request>, diags: &mut Diagnostics) {
        self.receive(slot, true, diags)
    }

    fn declarations(&mut self) -> &mut Declarations {
        &mut self.decls
    }

    fn skips(&self, kind: Kind) -> bool {
        self.skipping_world && !matches!(kind, Kind::WorldEnd | Kind::Declare | Kind::ErrorHandler)
    }
}

impl Context<'_> {
    /// One request, from the parser (`parsed`: it conforms to the request table by
    /// construction, so its shapes are not checked again: 2% of a crowd's front end) or
    /// from elsewhere (the C API), whose shapes are checked before anything reads them.
    /// The request is taken from `slot` when it is kept (recorded, or gathered into a
    /// motion block), and left there otherwise.
    fn receive(&mut self, slot: &mut Option<Request>, parsed: bool, diags: &mut Diagnostics) {
        let Some(req) = slot.as_ref() else {
            return;
        };
        // A world not selected ends at its WorldEnd, whatever comes before it.
        if self.skipping_world {
            if req.kind == Kind::WorldEnd {
                self.end_skipped_world(req, diags);
            }
            return;
        }
        // Conditionals come first: a request in a branch not taken is not recorded into an
        // object or archive, nor gathered into a motion block.
        if matches!(
            req.kind,
            Kind::IfBegin | Kind::ElseIf | Kind::Else | Kind::IfEnd
        ) {
            self.conditional(req, diags);
            return;
        }
        if !self.conditionals.active() {
            return;
        }
        if let Some(rec) = self.recording.as_mut() {
            let ends = if rec.is_object {
                req.kind == Kind::ObjectEnd
            } else if req.kind == Kind::ArchiveBegin {
                rec.depth += 1;
                false
            } else if req.kind == Kind::ArchiveEnd {
                if rec.depth == 0 {
                    true
                } else {
                    rec.depth -= 1;
                    false
                }
            } else {
                false
            };
            if rec.is_object && req.kind == Kind::ObjectBegin {
                diags.error(&req.loc, "ObjectBegin: objects cannot nest");
                return;
            }
            if !ends {
                rec.reqs.push(slot.take().expect("checked"));
                return;
            }
            let rec = self.recording.take().expect("checked");
            let map = if rec.is_object {
                &mut self.shared.objects
            } else {
                &mut self.shared.inline_archives
            };
            map.insert(rec.name, Arc::new(rec.reqs));
            return;
        }
        debug_assert!(!parsed || req.conforms(), "the parser built {req:?}");
        if !parsed && !req.conforms() {
            diags.error(
                &req.loc,
                format!(
                    "{}: arguments do not match the request's signature",
                    req.kind.name()
                ),
            );
            return;
        }
        // The lexer refuses every number that is not finite, so a parsed request's are.
        debug_assert!(
            !parsed || Self::check_finite(req),
            "the parser built {req:?}"
        );
        if !parsed && !Self::check_finite(req) {
            diags.error(
                &req.loc,
                format!("{}: a value is NaN or infinite", req.kind.name()),
            );
            return;
        }
        if let Some(block) = self.motion.as_mut()
            && req.kind != Kind::MotionEnd
        {
            if let Some(first) = block.reqs.first()
                && first.kind != req.kind
            {
                diags.error(
                    &req.loc,
                    format!(
                        "{}: a motion block cannot mix {} and {}",
                        req.kind.name(),
                        first.kind.name(),
                        req.kind.name()
                    ),
                );
                return;
            }
            block.reqs.push(slot.take().expect("checked"));
            return;
        }
        self.execute(req, diags);
    }
}

/// What conditional expressions read: `$Frame`, and the options and attributes in force
/// (`$(Option:user:name)`, `$(Attribute:identifier:name)`, `$user:name`, which looks in the
/// user options, then the user attributes).
impl CondLookup for Context<'_> {
    fn lookup(&self, class: &str, name: &str) -> Option<CondValue> {
        fn value(v: &Values) -> Option<CondValue> {
            Some(match v {
                Values::Float(f) if f.len() == 1 => CondValue::Num(f[0]),
                Values::Float(f) => CondValue::Nums(f.clone()),
                Values::Int(i) if i.len() == 1 => CondValue::Num(f64::from(i[0])),
                Values::Int(i) => CondValue::Nums(i.iter().map(|&x| f64::from(x)).collect()),
                Values::Str(s) if s.len() == 1 => CondValue::Str(s[0].clone()),
                Values::Str(s) => CondValue::Strs(s.clone()),
            })
        }
        let option = |key: &str| self.options.user.get(key).and_then(value);
        let attribute = |key: &str| match key {
            "identifier:name" => self
                .attrs
                .name
                .as_deref()
                .map(|n| CondValue::Str(n.to_string())),
            _ => self.attrs.user.get(key).and_then(value),
        };
        match class {
            "" if name == "Frame" => Some(CondValue::Num(f64::from(
                self.options.frame.unwrap_or(self.frame_count + 1),
            ))),
            "Option" => option(name),
            "Attribute" => attribute(name),
            "user" => {
                let key = format!("user:{name}");
                option(&key).or_else(|| attribute(&key))
            }
            _ => None,
        }
    }
}
