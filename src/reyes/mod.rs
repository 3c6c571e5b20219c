//! The REYES pipeline: bucket scheduling, bound, cull, split, dice, shade, sample, filter.
//! It reads the scene from `ri` and never the RIB text itself.

pub mod bound;
pub mod camera;
pub mod check;
pub mod context;
pub mod crack;
pub mod grid;
pub mod handover;
pub mod hider;
pub mod id;
pub mod item;
pub mod layers;
pub mod measure;
pub mod node;
pub mod render;
pub mod shade;
pub mod stats;
pub mod times;
pub mod view;

pub use context::Expansion;
pub use render::{RenderConfig, RenderResult, render};
pub use stats::Counts;
