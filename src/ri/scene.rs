//! What the scene builder hands the renderer at WorldEnd: options, camera, lights and the
//! list of top-level primitives, plus what a deferred procedural needs to expand later.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use crate::geom::{Aabb, Surface};
use crate::rib::{Declarations, Loc, Request};

use super::attributes::{Attributes, Light};
use super::options::Options;
use super::transform::Chain;

/// How a deferred primitive makes its children.
#[derive(Clone, Debug, PartialEq)]
pub enum ProcKind {
    DelayedReadArchive { filename: String },
}

/// The graphics state a procedural was created under, restored before it expands.
#[derive(Clone, Debug)]
pub struct SavedState {
    pub attrs: Arc<Attributes>,
    pub xform: Arc<Chain>,
    pub decls: Arc<Declarations>,
    /// Directory that relative archive names resolve against (the including file's).
    pub base_dir: Option<PathBuf>,
    /// Nesting depth of procedural expansion, for the recursion cap.
    pub depth: u32,
}

#[derive(Debug)]
pub struct Procedural {
    pub kind: ProcKind,
    /// In object space.
    pub bound: Aabb,
    pub state: SavedState,
    pub loc: Loc,
}

#[derive(Clone, Debug)]
pub enum PrimKind {
    Surface(Arc<dyn Surface>),
    Procedural(Arc<Procedural>),
}

#[derive(Clone, Debug)]
pub struct Prim {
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
}

#[derive(Debug)]
pub struct Scene {
    pub options: Arc<Options>,
    /// World to camera.
    pub camera: Arc<Chain>,
    pub lights: Arc<Vec<Light>>,
    pub prims: Vec<Prim>,
    pub shared: Arc<FrameShared>,
    /// Frame number (FrameBegin), or the count of frames so far.
    pub frame: i32,
}
