//! Procedural primitives: expanding a deferred primitive into requests fed to a scene
//! builder that has been restored to the procedural's saved graphics state.

pub mod check;
pub mod runprogram;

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
    let mut ctx = Context::for_expansion(&p.state, options, camera, shared);
    match &p.kind {
        // DelayedReadArchive ignores detail, as RenderMan does.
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
        ProcKind::RunProgram { program, datablock } => {
            let how = runprogram::CallSettings {
                search: &options.search.procedural,
                base: p.state.base_dir.as_deref(),
                timeout: std::time::Duration::from_secs_f64(options.helper_timeout),
            };
            match shared.helpers.call(program, detail, datablock, &how) {
                Ok(reply) => {
                    // Diagnostics in the reply name the program and the datablock.
                    let label = format!("RunProgram `{program}` [{datablock}]");
                    crate::rib::parse_framed(&reply, &label, &mut ctx, diags);
                }
                Err(why) => diags.error(
                    &p.loc,
                    format!("Procedural: RunProgram `{program}` with datablock `{datablock}`: {why}; the primitive is skipped"),
                ),
            }
        }
    }
    ctx.finish(&p.loc, diags);
    ctx.take_prims()
}
