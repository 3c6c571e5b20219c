//! Subcommand implementations for the binary.

pub mod cat;
pub mod check_bounds;
pub mod crowd;
pub mod frames;
pub mod merge;
pub mod render;
pub mod shader;
pub mod stats_json;
pub mod tiles;

use streak::rib::{Diagnostic, Diagnostics};

/// Prints diagnostics as `path:line:col: severity: message` on standard error.
pub fn print_diagnostics(items: &[Diagnostic]) {
    for d in items {
        eprintln!("{d}");
    }
}

/// Inputs read whole before the render, because they can be read only once (standard
/// input, a pipe) and the digest reads every input apart from the parse: each one's name
/// on the command line and its bytes.
#[derive(Default)]
pub struct Held(Vec<(String, Vec<u8>)>);

impl Held {
    /// Reads whole every input of `files` that is standard input (`-`) or not a regular
    /// file; Err names the first that cannot be read.
    pub fn once_only(files: &[String]) -> Result<Held, String> {
        let mut held = Vec::new();
        for name in files {
            let once =
                name == "-" || std::fs::metadata(name).is_ok_and(|m| !m.is_file() && !m.is_dir());
            if !once || held.iter().any(|(n, _)| n == name) {
                continue;
            }
            let bytes = if name == "-" {
                streak::rib::source::read_stdin()
            } else {
                streak::rib::source::read_rib(std::path::Path::new(name))
            };
            let label = if name == "-" {
                "<stdin>"
            } else {
                name.as_str()
            };
            let bytes = bytes.map_err(|e| format!("{label}: error: cannot read `{label}`: {e}"))?;
            held.push((name.clone(), bytes));
        }
        Ok(Held(held))
    }

    fn get(&self, name: &str) -> Option<&[u8]> {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| b.as_slice())
    }
}

/// An input named on the command line, opened as a stream (`-` is standard input), or
/// its bytes when `held` has them, and the name diagnostics give it; the error is
/// reported when it cannot be opened.
fn open_input<'a>(
    name: &str,
    held: &'a Held,
    diags: &mut Diagnostics,
) -> (Option<Box<dyn std::io::Read + 'a>>, String) {
    let label = if name == "-" {
        "<stdin>".to_string()
    } else {
        name.to_string()
    };
    let reader: std::io::Result<Box<dyn std::io::Read + 'a>> = match held.get(name) {
        Some(bytes) => Ok(Box::new(bytes)),
        None if name == "-" => {
            streak::rib::source::open_stdin().map(|r| r as Box<dyn std::io::Read>)
        }
        None => streak::rib::source::open_rib(std::path::Path::new(name))
            .map(|r| r as Box<dyn std::io::Read>),
    };
    match reader {
        Ok(r) => (Some(r), label),
        Err(e) => {
            let loc = streak::rib::Loc::new(label.as_str().into(), 0, 0);
            diags.error(&loc, format!("cannot read `{label}`: {e}"));
            (None, label)
        }
    }
}

/// Opens each input (`-` is standard input, or its bytes when `held` has them) and hands
/// it to `f` as a stream, to be parsed as it is read (`streak::rib::parse_stream`), one at a
/// time, until an error handler aborts.
pub fn for_each_input(
    files: &[String],
    held: &Held,
    diags: &mut Diagnostics,
    mut f: impl FnMut(&mut dyn std::io::Read, &str, &mut Diagnostics),
) {
    for name in files {
        if let (Some(mut r), label) = open_input(name, held, diags) {
            f(&mut r, &label, diags);
        }
        if diags.aborted {
            break;
        }
    }
}

/// The digest of every input (`output::RibDigest`), each read through for it apart from
/// the parse, which reads it as a stream and does not hold it (only the inputs in `held`
/// are held). An input that cannot be opened is left out here; the parse reports it.
pub fn digest_inputs(files: &[String], held: &Held) -> String {
    let mut digest = streak::output::RibDigest::new();
    for name in files {
        let mut quiet = Diagnostics::new();
        if let (Some(mut r), _) = open_input(name, held, &mut quiet) {
            // A read error here is met again, and reported, by the parse.
            let _ = digest.add(&mut r);
        }
    }
    digest.finish()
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
