//! Procedural primitives: expanding a deferred primitive into requests fed to a scene
//! builder that has been restored to the procedural's saved graphics state.

pub mod check;

use std::sync::Arc;

use crate::ri::{Chain, Context, FrameShared, Options, Prim, ProcKind, Procedural, searchpath};
use crate::rib::Diagnostics;

/// Expands `p` at `detail` (raster area, already scaled by RelativeDetail) into primitives.
pub fn expand(
    p: &Procedural,
    detail: f64,
    options: &Options,
    camera: Arc<Chain>,
    shared: &FrameShared,
    diags: &mut Diagnostics,
) -> Vec<Prim> {
    let _ = detail; // DelayedReadArchive ignores detail, as RenderMan does.
    let mut ctx = Context::for_expansion(&p.state, options, camera, shared);
    match &p.kind {
        ProcKind::DelayedReadArchive { filename } => {
            match searchpath::resolve(
                filename,
                &options.search.archive,
                p.state.base_dir.as_deref(),
            ) {
                Some(path) => ctx.read_file(&path, &p.loc, diags),
                None => diags.error(
                    &p.loc,
                    format!("Procedural: DelayedReadArchive cannot find `{filename}`"),
                ),
            }
        }
    }
    ctx.finish(&p.loc, diags);
    ctx.take_prims()
}
