//! The RIB front end: lexing, parsing and scene building, binary RIB, exporters' files,
//! archives, user variables and the command line.
//!
//! One test binary of several modules, so the tests link once.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod closed_lists;
mod exporter_rib;
mod rib_arrays;
mod rib_binary;
mod rib_front_end;
mod user_vars;
mod zip_archives;
