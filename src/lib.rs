//! Streak: a REYES micropolygon renderer for motion-blurred procedural scenes.
//!
//! The top-level modules are layered without cycles; docs/ARCHITECTURE.md, "Dependency
//! order", gives the order and the exceptions inside `reyes` and `ri`.

pub mod capi;
pub mod crowd;
pub mod exec;
pub mod film;
pub mod geom;
pub mod motion;
pub mod output;
pub mod procedural;
pub mod reyes;
pub mod ri;
pub mod rib;
pub mod sample;
pub mod session;
pub mod sl;
