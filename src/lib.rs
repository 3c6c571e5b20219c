//! Streak: a REYES micropolygon renderer for motion-blurred procedural scenes.
//!
//! The modules are layered; each imports only those below it (see docs/ARCHITECTURE.md).

pub mod geom;
pub mod motion;
pub mod ri;
pub mod rib;
