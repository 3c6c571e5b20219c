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

/// An input named on the command line, opened as a stream (`-` is standard input, or
/// its bytes when `stdin` holds them already), and the name diagnostics give it; the
/// error is reported when it cannot be opened.
fn open_input<'a>(
    name: &str,
    stdin: Option<&'a [u8]>,
    diags: &mut Diagnostics,
) -> (Option<Box<dyn std::io::Read + 'a>>, String) {
    let (reader, label): (std::io::Result<Box<dyn std::io::Read + 'a>>, String) = match name {
        "-" => match stdin {
            Some(held) => (Ok(Box::new(held)), "<stdin>".to_string()),
            None => (
                streak::rib::source::open_stdin().map(|r| r as Box<dyn std::io::Read>),
                "<stdin>".to_string(),
            ),
        },
        _ => (
            streak::rib::source::open_rib(std::path::Path::new(name))
                .map(|r| r as Box<dyn std::io::Read>),
            name.to_string(),
        ),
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

/// Opens each input (`-` is standard input, or `stdin`'s bytes when given) and hands it
/// to `f` as a stream, to be parsed as it is read (`streak::rib::parse_stream`), one at a
/// time, until an error handler aborts.
pub fn for_each_input(
    files: &[String],
    stdin: Option<&[u8]>,
    diags: &mut Diagnostics,
    mut f: impl FnMut(&mut dyn std::io::Read, &str, &mut Diagnostics),
) {
    for name in files {
        if let (Some(mut r), label) = open_input(name, stdin, diags) {
            f(&mut r, &label, diags);
        }
        if diags.aborted {
            break;
        }
    }
}

/// The digest of every input (`output::RibDigest`), each read through once for it before
/// the render reads it again to parse: every frame's files record the digest of the whole
/// stream, and the stream is not held. An input that cannot be opened is left out here;
/// the parse reports it.
pub fn digest_inputs(files: &[String], stdin: Option<&[u8]>) -> String {
    let mut digest = streak::output::RibDigest::new();
    for name in files {
        let mut quiet = Diagnostics::new();
        if let (Some(mut r), _) = open_input(name, stdin, &mut quiet) {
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
