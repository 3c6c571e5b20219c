//! What the scene builder hands the renderer at WorldEnd: options, camera, lights and the
//! list of top-level primitives, plus what a deferred procedural needs to expand later.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::geom::{Aabb, Surface};
use crate::rib::{Declarations, Loc, ParamList, Request};

use super::attributes::{Attributes, Light};
use super::options::Options;
use super::transform::Chain;

/// How a deferred primitive makes its children.
#[derive(Clone, Debug)]
pub enum ProcKind {
    /// The file name is shared by every procedural that names the same file (the scene
    /// builder holds each name once), as a crowd's thousands of figures do.
    DelayedReadArchive { filename: Arc<str> },
    /// A helper program (its command line, split like a shell's) and the datablock sent to
    /// it.
    RunProgram { program: String, datablock: String },
    /// `Procedural "DynamicLoad"`: a plugin and the string its ConvertParameters reads.
    DynamicLoad { dso: String, initial: String },
    /// `Procedural2 "DynamicLoad"`: a plugin and the parameters its Subdivide2 gets
    /// (meta-parameters removed).
    DynamicLoad2 { dso: String, params: ParamList },
    /// Made by a plugin's RiProcedural with its own Subdivide; the blind data is in
    /// `Procedural::blind`.
    Native {
        subdivide: crate::exec::plugin::SubdivFn,
        plugin: Option<Arc<crate::exec::plugin::Plugin>>,
    },
    /// Made by a plugin's RiProcedural2 with its own Subdivide2.
    Native2 {
        subdivide: crate::exec::plugin::Subdiv2Fn,
        params: ParamList,
        plugin: Option<Arc<crate::exec::plugin::Plugin>>,
    },
}

/// The archive file names procedurals have named, each held once: a crowd's figures name
/// a few files thousands of times.
#[derive(Debug, Default)]
pub struct ArchiveNames {
    held: std::collections::HashSet<Arc<str>>,
    /// The name shared last: a crowd names the same few files over and over, mostly
    /// the same one several times running, and comparing it is cheaper than hashing.
    last: Option<Arc<str>>,
}

impl ArchiveNames {
    pub fn share(&mut self, name: &str) -> Arc<str> {
        if let Some(last) = &self.last
            && **last == *name
        {
            return last.clone();
        }
        let shared = match self.held.get(name) {
            Some(held) => held.clone(),
            None => {
                let held: Arc<str> = name.into();
                self.held.insert(held.clone());
                held
            }
        };
        self.last = Some(shared.clone());
        shared
    }
}

/// The graphics state a procedural was created under, restored before it expands.
#[derive(Clone, Debug)]
pub struct SavedState {
    pub attrs: Arc<Attributes>,
    pub xform: Arc<Chain>,
    /// Shared copy-on-write, so holding it costs a pointer.
    pub decls: Declarations,
    /// Directory that relative archive names resolve against (the including file's).
    /// Shared by every procedural of one file.
    pub base_dir: Option<Arc<std::path::Path>>,
    /// Nesting depth of procedural expansion, for the recursion cap.
    pub depth: u32,
}

/// A procedural's bound in its object space, at shutter open and shutter close. A
/// SimpleBound gives the same box twice; a plugin's Bound routine may give two. The
/// close box is held only when it differs: every waiting procedural holds one of these.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundPair {
    open: Aabb,
    close: Option<Box<Aabb>>,
}

impl BoundPair {
    pub fn single(b: Aabb) -> Self {
        BoundPair {
            open: b,
            close: None,
        }
    }

    pub fn new(open: Aabb, close: Aabb) -> Self {
        BoundPair {
            open,
            close: (close != open).then(|| Box::new(close)),
        }
    }

    pub fn open(&self) -> Aabb {
        self.open
    }

    pub fn close(&self) -> Aabb {
        self.close.as_deref().copied().unwrap_or(self.open)
    }

    pub fn is_single(&self) -> bool {
        self.close.is_none()
    }

    /// The box at shutter fraction `u` (0 at open, 1 at close), on the straight path.
    pub fn at(&self, u: f64) -> Aabb {
        match &self.close {
            None => self.open,
            Some(close) => self.open.lerp(close, u.clamp(0.0, 1.0)),
        }
    }
}

/// Counts of procedurals made and freed in one frame, shared by every procedural of it.
#[derive(Debug, Default)]
pub struct ProcLifetimes {
    pub created: AtomicU64,
    pub freed: AtomicU64,
}

/// Held by each procedural: counts its creation, and its freeing when the last reference
/// goes. Dropping is the one place a procedural's data is released, so it happens exactly
/// once, whether or not the procedural was ever expanded.
#[derive(Debug)]
pub struct Lifetime(Arc<ProcLifetimes>);

impl Lifetime {
    pub fn new(counts: &Arc<ProcLifetimes>) -> Self {
        counts.created.fetch_add(1, Ordering::Relaxed);
        Lifetime(counts.clone())
    }
}

impl Drop for Lifetime {
    fn drop(&mut self) {
        self.0.freed.fetch_add(1, Ordering::Relaxed);
    }
}

#[derive(Debug)]
pub struct Procedural {
    pub kind: ProcKind,
    /// In object space.
    pub bound: BoundPair,
    pub state: SavedState,
    pub loc: Loc,
    pub lifetime: Lifetime,
    /// A plugin's blind data, freed by its Free when this procedural goes. Boxed: only
    /// a plugin's own procedurals have it.
    pub blind: Option<Box<crate::exec::plugin::Blind>>,
}

#[derive(Clone, Debug)]
pub enum PrimKind {
    Surface(Arc<dyn Surface>),
    Procedural(Arc<Procedural>),
}

#[derive(Clone, Debug)]
pub struct Prim {
    /// Its place among the primitives of its world or expansion, counting any dropped
    /// on arrival (`ArrivalCull`): the renderer's IDs are made from it.
    pub index: u32,
    pub kind: PrimKind,
    pub attrs: Arc<Attributes>,
    /// Object to world.
    pub xform: Arc<Chain>,
    pub loc: Loc,
}

/// Frame-wide state that procedural expansion reads.
#[derive(Debug, Default)]
pub struct FrameShared {
    pub light_handles: HashMap<String, u32>,
    pub objects: HashMap<String, Arc<Vec<Request>>>,
    pub inline_archives: HashMap<String, Arc<Vec<Request>>>,
    pub lifetimes: Arc<ProcLifetimes>,
    /// RunProgram helpers, started on first use and stopped when the frame is dropped.
    pub helpers: Arc<crate::exec::helpers::HelperPool>,
    /// Refuse RunProgram and DynamicLoad (`--no-exec`).
    pub no_exec: bool,
    /// The frame's compiled shaders: a new frame compiles its `.sl` files again.
    pub shaders: Arc<crate::sl::ShaderCache>,
}

#[derive(Debug)]
pub struct Scene {
    pub options: Arc<Options>,
    /// World to camera.
    pub camera: Arc<Chain>,
    pub lights: Arc<Vec<Light>>,
    pub prims: Vec<Prim>,
    /// Surfaces dropped as they arrived because no time of them can be seen; they still
    /// count as primitives (and as culled) in the renderer's stats.
    pub arrival_culled: u64,
    pub shared: Arc<FrameShared>,
    /// Frame number (FrameBegin), or the count of frames so far.
    pub frame: i32,
}

/// Tells, as a primitive arrives, that no time of it can be seen, so the scene need not
/// hold it. The renderer supplies it (`reyes::view`): `ri` knows no cameras.
pub trait ArrivalCull: Send + Sync {
    fn never_seen(&self, prim: &Prim) -> bool;
    /// The same test for a surface not built yet, given what its `Surface::bounds` and
    /// `key_times` would be (object-space boxes, one per deformation key, and the key
    /// times; one box and no times when static) and no tighter bound of its own
    /// (`bound_under`). For equal boxes and keys it answers as `never_seen` would, so a
    /// primitive whose bound is known before it is built need not be built to be dropped.
    fn never_seen_boxes(
        &self,
        boxes: &[Aabb],
        keys: &[f64],
        attrs: &Attributes,
        xform: &Chain,
    ) -> bool;
}

/// Makes a world's `ArrivalCull` from its options and world-to-camera chain, at
/// WorldBegin, when both are fixed for the world.
pub type ArrivalCullMaker = fn(&Options, &Arc<Chain>) -> Box<dyn ArrivalCull>;

#[cfg(test)]
mod tests {
    use super::*;

    /// Every procedural still waiting to expand holds a `Procedural`, so a crowd of a
    /// million holds a million: the close box only when it differs, blind data boxed.
    #[test]
    fn a_single_bound_holds_one_box_and_reads_back_both() {
        let a = Aabb::new(glam::DVec3::ZERO, glam::DVec3::ONE);
        let b = Aabb::new(glam::DVec3::ONE, glam::DVec3::splat(2.0));
        let single = BoundPair::single(a);
        assert!(single.is_single() && BoundPair::new(a, a).is_single());
        assert_eq!((single.open(), single.close(), single.at(0.5)), (a, a, a));
        let pair = BoundPair::new(a, b);
        assert!(!pair.is_single());
        assert_eq!((pair.open(), pair.close()), (a, b));
        assert_eq!(pair.at(0.5), a.lerp(&b, 0.5));
        assert!(
            std::mem::size_of::<BoundPair>() <= std::mem::size_of::<Aabb>() + 8,
            "{}",
            std::mem::size_of::<BoundPair>()
        );
    }

    #[test]
    fn an_archive_name_is_held_once() {
        let mut names = ArchiveNames::default();
        let a = names.share("walk-1.rib");
        let b = names.share("walk-1.rib");
        let c = names.share("walk-2.rib");
        assert!(Arc::ptr_eq(&a, &b));
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!((&*a, &*c), ("walk-1.rib", "walk-2.rib"));
    }
}
