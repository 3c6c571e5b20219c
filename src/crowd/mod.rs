//! The walking crowd, described once and written three ways: DelayedReadArchive files
//! (`streak crowd`), RunProgram replies (the `streak-figures` helper) and Ri calls from a
//! DynamicLoad plugin (`plugins/crowd`). `walk` and `character` use only `std`, so the
//! plugin compiles the same files; `layout` places characters and writes the world around
//! them, `rib` writes characters and parts as RIB. `docs/crowd.md` is the user's guide.
//! Only [`helper_reply`] is public.

pub(crate) mod character;
pub(crate) mod layout;
pub(crate) mod rib;
pub(crate) mod walk;

/// The public part: the `streak-figures` RunProgram helper (`src/bin`) answers a `crowd ...`
/// datablock with this.
pub use rib::helper_reply;
