//! One-call rendering of a RIB stream held in memory: parse, build each frame, render it.
//! Tests, benches and tools use this; the CLI adds output files and progress on top.

use std::path::Path;

use crate::reyes::{RenderConfig, RenderResult, render};
use crate::ri::{Context, Options};
use crate::rib::Diagnostics;

/// A rendered frame with the options it was rendered under.
pub struct RenderedFrame {
    pub options: Options,
    pub result: RenderResult,
}

/// Renders every frame of `src` (named `file` in diagnostics; relative archive names
/// resolve against `file`'s folder) with `threads` workers.
pub fn render_rib(src: &[u8], file: &str, threads: usize) -> (Vec<RenderedFrame>, Diagnostics) {
    let mut frames = Vec::new();
    let mut diags = Diagnostics::new();
    {
        let cfg = RenderConfig {
            threads,
            progress: None,
            check_bounds: false,
            record_expansions: true,
        };
        let mut ctx = Context::new(Box::new(|scene, _d| {
            let options = (*scene.options).clone();
            let result = render(scene, &cfg);
            frames.push(RenderedFrame { options, result });
        }));
        ctx.set_base_dir(Path::new(file).parent().map(Path::to_path_buf));
        ctx.set_arrival_cull(crate::reyes::view::arrival_cull);
        crate::rib::parse(src, file, &mut ctx, &mut diags);
        ctx.finish(&crate::rib::end_loc(src, file), &mut diags);
    }
    for f in &frames {
        diags.errors += f.result.errors;
        diags.items.extend(f.result.diagnostics.iter().cloned());
    }
    (frames, diags)
}
