//! Motion blur: coverage against closed forms, hard cases, bounds that hold the moving
//! geometry, and `streak check-bounds`.
//!
//! One test binary of several modules, so the tests link once.

#[path = "../common/mod.rs"]
mod common;

mod check_bounds;
mod motion_basics;
mod motion_bounds;
mod motion_hard_cases;
mod motion_paths;
