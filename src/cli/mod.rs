//! Subcommand implementations for the binary.

pub mod cat;
pub mod check_bounds;
pub mod crowd;
pub mod frames;
pub mod merge;
pub mod render;
pub mod stats_json;
pub mod tiles;

use streak::rib::{Diagnostic, Diagnostics};

/// Prints diagnostics as `path:line:col: severity: message` on standard error.
pub fn print_diagnostics(items: &[Diagnostic]) {
    for d in items {
        eprintln!("{d}");
    }
}

/// Reads input `name` (`-` is standard input): its bytes, or the error reported (and
/// None) when it cannot be read, and the name diagnostics give it.
fn read_input(name: &str, diags: &mut Diagnostics) -> (Option<Vec<u8>>, String) {
    let (bytes, label) = if name == "-" {
        (streak::rib::source::read_stdin(), "<stdin>".to_string())
    } else {
        (
            streak::rib::source::read_rib(std::path::Path::new(name)),
            name.to_string(),
        )
    };
    match bytes {
        Ok(b) => (Some(b), label),
        Err(e) => {
            let loc = streak::rib::Loc::new(label.as_str().into(), 0, 0);
            diags.error(&loc, format!("cannot read `{label}`: {e}"));
            (None, label)
        }
    }
}

/// Reads every input (`-` is standard input): each one's bytes and the name diagnostics
/// give it. One that cannot be read is reported and left out.
pub fn read_inputs(files: &[String], diags: &mut Diagnostics) -> Vec<(Vec<u8>, String)> {
    files
        .iter()
        .filter_map(|name| match read_input(name, diags) {
            (Some(b), label) => Some((b, label)),
            (None, _) => None,
        })
        .collect()
}

/// Reads each input (`-` is standard input) and hands its bytes to `f`, one at a time,
/// until an error handler aborts.
pub fn for_each_input(
    files: &[String],
    diags: &mut Diagnostics,
    mut f: impl FnMut(&[u8], &str, &mut Diagnostics),
) {
    for name in files {
        if let (Some(b), label) = read_input(name, diags) {
            f(&b, &label, diags);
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
