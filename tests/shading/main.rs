//! The Shading Language: the library against reference formulas, uniform and varying
//! rules, masks in varying control flow, located errors, the standard shaders against
//! analytic answers on synthetic grids, and the compile cache.

// Points are indexed across several parallel arrays at once.
#![allow(clippy::needless_range_loop)]

mod aov;
mod cache;
mod control;
mod displacement;
mod errors;
mod fuzz;
mod helpers;
mod imager;
mod library;
mod messages;
mod parametric;
mod primvars;
mod render;
mod standard;
mod uniformity;
