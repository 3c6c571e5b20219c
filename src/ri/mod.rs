//! The graphics state: options, attributes, transforms under motion, instancing, and the
//! scene builder ([`Context`]) that implements the RIB handler trait.

pub(crate) mod attributes;
mod binds;
pub(crate) mod conditional;
pub(crate) mod context;
pub(crate) mod lights;
pub(crate) mod options;
mod patches;
pub(crate) mod prims;
mod primvars;
pub(crate) mod ris;
pub(crate) mod scene;
pub(crate) mod searchpath;
pub(crate) mod teapot;
pub(crate) mod transform;

pub use attributes::{Attributes, Handedness, Light, LightKind, SurfaceShader};
pub use context::Context;
pub use options::{Display, Options, Projection};
pub use scene::{ArrivalCull, BoundPair, FrameShared, Prim, PrimKind, ProcKind, Procedural, Scene};
pub use transform::Chain;
