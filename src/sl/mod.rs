//! The RenderMan Shading Language (RISpec 3.2, part II): `.sl` source is preprocessed,
//! parsed, type-checked and lowered to instructions that run across a grid's points at
//! once (`vm`). docs/shading.md describes the language as Streak has it.
//!
//! Layering: this module uses nothing of the renderer but the front end's parameter lists
//! and standard bases (`rib`); `reyes::shade` feeds it grids and lights.

// Registers are structure-of-arrays: loops over point indices that read several arrays
// at once are clearer indexed than zipped.
#![allow(clippy::needless_range_loop)]

pub(crate) mod ast;
pub(crate) mod bind;
pub(crate) mod builtins;
pub(crate) mod cache;
pub(crate) mod diag;
pub(crate) mod ir;
pub(crate) mod lex;
pub(crate) mod lower;
pub(crate) mod noise;
pub(crate) mod parse;
pub(crate) mod run;
pub(crate) mod types;
pub(crate) mod vm;

pub use cache::ShaderCache;
pub use diag::CompileErrors;
pub use ir::Program;
pub use lower::Options;
pub use run::{Instance, ProgramLights, RunResult, run};
pub use vm::{LightResult, Message, NoLights, ShadingGrid};

use std::sync::Arc;

use diag::Sink;

/// A compiled file: its shader and the warnings the compile gave.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub program: Arc<Program>,
    pub warnings: CompileErrors,
}

/// Compiles the one shader of source `text` (named `name` in messages); includes are read
/// through `loader`.
pub fn compile_source(
    name: &str,
    text: &str,
    loader: &lex::Loader,
    opts: &Options,
) -> Result<Compiled, CompileErrors> {
    let mut sink = Sink::default();
    let mut pp = lex::Preprocessor::new(loader, &[]);
    let toks = pp.run(name, text.to_string(), &mut sink);
    let sources = std::mem::take(&mut pp.sources);
    let fail = |sink: Sink, sources| CompileErrors {
        items: sink.items,
        sources,
    };
    if sink.errors() > 0 {
        return Err(fail(sink, sources));
    }
    let Some(file) = parse::parse(&toks, &mut sink) else {
        return Err(fail(sink, sources));
    };
    let def = match file.shaders.as_slice() {
        [one] => one,
        [] => {
            let span = toks.first().map_or(Default::default(), |t| t.span);
            sink.error(
                span,
                "no shader in this file (surface, displacement, light, volume or imager)",
            );
            return Err(fail(sink, sources));
        }
        [_, second, ..] => {
            sink.error(second.span, "a file holds one shader; this is a second");
            return Err(fail(sink, sources));
        }
    };
    let prog = lower::lower(&file, def, opts, &mut sink);
    match prog {
        Some(p) if sink.errors() == 0 => Ok(Compiled {
            program: Arc::new(p),
            warnings: fail(sink, sources),
        }),
        _ => Err(fail(sink, sources)),
    }
}

/// Compiles the shader in file `path`; includes are looked for beside it, then in `dirs`.
pub fn compile_file(
    path: &std::path::Path,
    dirs: &[std::path::PathBuf],
    opts: &Options,
) -> Result<Compiled, CompileErrors> {
    let name = path.display().to_string();
    let text = match std::fs::read(path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        Err(e) => {
            return Err(CompileErrors {
                items: vec![diag::Located {
                    span: diag::Span::default(),
                    warning: false,
                    message: format!("cannot read `{name}`: {e}"),
                }],
                sources: {
                    let mut s = diag::Sources::default();
                    s.add(&name, String::new());
                    s
                },
            });
        }
    };
    let loader = lex::Loader {
        dirs: dirs.to_vec(),
        virtual_files: Default::default(),
    };
    compile_source(&name, &text, &loader, opts)
}
