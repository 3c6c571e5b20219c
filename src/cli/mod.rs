//! Subcommand implementations for the binary.

pub mod cat;
pub mod check_bounds;
pub mod crowd;
pub mod render;
pub mod stats_json;

use streak::rib::{Diagnostic, Diagnostics};

/// Prints diagnostics as `path:line:col: severity: message` on standard error.
pub fn print_diagnostics(items: &[Diagnostic]) {
    for d in items {
        eprintln!("{d}");
    }
}

/// Opens each input (`-` is standard input) and hands it to `f` as a stream, to be parsed
/// as it is read (`streak::rib::parse_stream`).
pub fn for_each_input(
    files: &[String],
    diags: &mut Diagnostics,
    mut f: impl FnMut(&mut dyn std::io::Read, &str, &mut Diagnostics),
) {
    for name in files {
        let (reader, label) = if name == "-" {
            (streak::rib::source::open_stdin(), "<stdin>".to_string())
        } else {
            (
                streak::rib::source::open_rib(std::path::Path::new(name)),
                name.clone(),
            )
        };
        match reader {
            Ok(mut r) => f(&mut r, &label, diags),
            Err(e) => {
                let loc = streak::rib::Loc::new(label.as_str().into(), 0, 0);
                diags.error(&loc, format!("cannot read `{label}`: {e}"));
            }
        }
        if diags.aborted {
            break;
        }
    }
}

/// The folder holding `ri.h`: the source tree's `include/` when it is still there, else a
/// copy of the header (built into the binary) written under the user's cache folder.
pub fn include_dir() -> Result<std::path::PathBuf, String> {
    let tree = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    if tree.join("ri.h").is_file() {
        return Ok(tree);
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    let dir = base
        .join("streak")
        .join(env!("CARGO_PKG_VERSION"))
        .join("include");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    std::fs::write(dir.join("ri.h"), include_str!("../../include/ri.h"))
        .map_err(|e| format!("cannot write `{}`: {e}", dir.join("ri.h").display()))?;
    Ok(dir)
}
