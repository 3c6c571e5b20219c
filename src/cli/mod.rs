//! Subcommand implementations for the binary.

pub mod cat;
pub mod check_bounds;
pub mod render;
pub mod stats_json;

use streak::rib::{Diagnostic, Diagnostics};

/// Prints diagnostics as `path:line:col: severity: message` on standard error.
pub fn print_diagnostics(items: &[Diagnostic]) {
    for d in items {
        eprintln!("{d}");
    }
}

/// Reads each input (`-` is standard input) and hands its bytes to `f`.
pub fn for_each_input(
    files: &[String],
    diags: &mut Diagnostics,
    mut f: impl FnMut(&[u8], &str, &mut Diagnostics),
) {
    for name in files {
        let (bytes, label) = if name == "-" {
            (streak::rib::source::read_stdin(), "<stdin>".to_string())
        } else {
            (
                streak::rib::source::read_rib(std::path::Path::new(name)),
                name.clone(),
            )
        };
        match bytes {
            Ok(b) => f(&b, &label, diags),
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

/// What `$ARCH` expands to: RMAN_ARCHITECTURE if set, else the platform's name.
pub fn arch() -> String {
    std::env::var("RMAN_ARCHITECTURE").unwrap_or_else(|_| {
        let os = std::env::consts::OS;
        let cpu = std::env::consts::ARCH.replace('_', "-");
        format!("{os}-{cpu}")
    })
}
