//! The REYES pipeline: bucket scheduling, bound, cull, split, dice, shade, sample, filter.
//! It reads the scene from `ri` and never the RIB text itself.

pub mod aov;
pub(crate) mod bound;
pub(crate) mod camera;
pub(crate) mod check;
pub(crate) mod context;
pub(crate) mod crack;
pub(crate) mod grid;
pub(crate) mod handover;
pub(crate) mod hider;
pub(crate) mod id;
pub(crate) mod imager;
pub(crate) mod item;
pub(crate) mod layers;
pub(crate) mod measure;
pub(crate) mod node;
pub(crate) mod raster_rect;
pub(crate) mod render;
pub(crate) mod shade;
pub(crate) mod stats;
pub(crate) mod times;
pub(crate) mod view;

pub use render::{RenderConfig, RenderResult, render};
pub use stats::Counts;
