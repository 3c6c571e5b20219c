//! Streak: a REYES micropolygon renderer for motion-blurred procedural scenes.
//!
//! The public API is small:
//!
//! - [`session`]: parse and render a RIB stream held in memory ([`session::render_rib`]).
//! - [`rib`]: the RIB front end as a library user meets it: [`rib::parse`] and
//!   [`rib::parse_stream`] into any [`rib::RiHandler`], the requests and diagnostics they
//!   produce, and [`rib::client`], for writing RunProgram helpers.
//! - [`capi`]: the C API (`RiBegin`, `RiSphere`, ... as `extern "C"` symbols) that
//!   DynamicLoad plugins call, and its Rust entry points.
//! - [`crowd::helper_reply`]: the walking crowd's RunProgram replies, for the
//!   `streak-figures` helper.
//! - [`cli`]: the `streak` command line, which `src/main.rs` runs.
//!
//! Everything else is internal to the crate. `internals` (hidden from the docs) re-exports
//! what the benches and the integration tests reach into; it is not a stable API.
//!
//! The top-level modules are layered without cycles; docs/ARCHITECTURE.md, "Dependency
//! order", gives the order and the exceptions inside `reyes` and `ri`.

pub mod capi;
pub mod cli;
pub mod crowd;
pub(crate) mod exec;
pub(crate) mod film;
pub(crate) mod geom;
#[doc(hidden)]
pub mod internals;
pub(crate) mod motion;
pub(crate) mod output;
pub(crate) mod procedural;
pub(crate) mod reyes;
pub(crate) mod ri;
pub mod rib;
pub(crate) mod sample;
pub mod session;
pub(crate) mod sl;
