//! Rendering on a farm: tiles (`--tile`, `--crop`) merged by `streak merge` into the file
//! the unsplit render writes, merge's refusals, frame ranges (`--frames`), and the errors
//! each option gives for bad requests.
//!
//! One test binary of several modules, so the tests link once.

#[path = "../common/mod.rs"]
mod common;

mod arguments;
mod frames;
mod merge_refusals;
mod support;
mod tiles;
