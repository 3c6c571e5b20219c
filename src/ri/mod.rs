//! The graphics state: options, attributes, transforms under motion, instancing, and the
//! scene builder ([`Context`]) that implements the RIB handler trait.

pub mod attributes;
mod binds;
pub mod conditional;
pub mod context;
pub mod lights;
pub mod options;
mod patches;
pub mod prims;
mod primvars;
pub mod ris;
pub mod scene;
pub mod searchpath;
pub mod teapot;
pub mod transform;

pub use attributes::{Attributes, Handedness, Light, LightKind, SurfaceShader};
pub use context::{Context, FrameSelection, FrameSink};
pub use options::{Display, Options, Projection, Quantize};
pub use scene::{
    ArchiveNames, ArrivalCull, ArrivalCullMaker, BoundPair, FrameShared, Lifetime, Prim, PrimKind,
    ProcKind, ProcLifetimes, Procedural, SavedState, Scene,
};
pub use transform::Chain;
