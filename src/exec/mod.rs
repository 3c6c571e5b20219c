//! Code Streak runs on a scene's behalf: RunProgram helper processes and DynamicLoad
//! plugin libraries. Only procedural expansion uses it, and `--no-exec` keeps a scene from
//! reaching it.

pub(crate) mod helper_failure;
pub(crate) mod helpers;
pub(crate) mod plugin;
pub(crate) mod stderr_tail;
