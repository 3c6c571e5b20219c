//! The `streak` command line: argument parsing and the subcommands. All rendering lives in
//! the rest of the library; this module only parses arguments, prints diagnostics and sets
//! the exit status. It is a library module (not part of `src/main.rs`) so that it can use
//! the crate's internal modules, which are not public.

mod cat;
mod check_bounds;
mod crowd;
mod frames;
mod merge;
mod render;
mod shader;
mod stats_json;
mod tiles;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::rib::{Diagnostic, Diagnostics};

/// Prints diagnostics as `path:line:col: severity: message` on standard error.
pub(crate) fn print_diagnostics(items: &[Diagnostic]) {
    for d in items {
        eprintln!("{d}");
    }
}

/// Inputs read whole before the render, because they can be read only once (standard
/// input, a pipe) and the digest reads every input apart from the parse: each one's name
/// on the command line and its bytes.
#[derive(Default)]
pub(crate) struct Held(Vec<(String, Vec<u8>)>);

impl Held {
    /// Reads whole every input of `files` that is standard input (`-`) or not a regular
    /// file; Err names the first that cannot be read.
    pub(crate) fn once_only(files: &[String]) -> Result<Held, String> {
        let mut held = Vec::new();
        for name in files {
            let once =
                name == "-" || std::fs::metadata(name).is_ok_and(|m| !m.is_file() && !m.is_dir());
            if !once || held.iter().any(|(n, _)| n == name) {
                continue;
            }
            let bytes = if name == "-" {
                crate::rib::source::read_stdin()
            } else {
                crate::rib::source::read_rib(std::path::Path::new(name))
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
            crate::rib::source::open_stdin().map(|r| r as Box<dyn std::io::Read>)
        }
        None => crate::rib::source::open_rib(std::path::Path::new(name))
            .map(|r| r as Box<dyn std::io::Read>),
    };
    match reader {
        Ok(r) => (Some(r), label),
        Err(e) => {
            let loc = crate::rib::Loc::new(label.as_str().into(), 0, 0);
            diags.error(&loc, format!("cannot read `{label}`: {e}"));
            (None, label)
        }
    }
}

/// Opens each input (`-` is standard input, or its bytes when `held` has them) and hands
/// it to `f` as a stream, to be parsed as it is read (`crate::rib::parse_stream`), one at a
/// time, until an error handler aborts.
pub(crate) fn for_each_input(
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
pub(crate) fn digest_inputs(files: &[String], held: &Held) -> String {
    let mut digest = crate::output::RibDigest::new();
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
pub(crate) fn include_dir() -> Result<std::path::PathBuf, String> {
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

#[derive(Parser)]
#[command(
    name = "streak",
    version,
    about = "A REYES renderer for motion-blurred procedural scenes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render every frame of the RIB stream (several files are one stream; `-` is stdin).
    Render(render::RenderArgs),
    /// Assemble tiles of a frame (from `render --tile` or `--crop`) into the whole frame,
    /// refusing tiles that overlap, leave holes, or come from other scenes or settings.
    Merge(merge::MergeArgs),
    /// Print the parsed requests as normalised ASCII RIB (whatever the input's encoding).
    Cat {
        /// RIB files (`-` for standard input).
        #[arg(required = true)]
        files: Vec<String>,
    },
    /// Expand every procedural, on screen or not, and report the children that lie outside
    /// their parent's bound at one of their motion sample times, one line per Procedural
    /// request. Exits 1 if any does.
    CheckBounds {
        /// RIB files, one stream (`-` for standard input).
        #[arg(required = true)]
        files: Vec<String>,
        /// Refuse RunProgram and DynamicLoad procedurals.
        #[arg(long)]
        no_exec: bool,
        /// Report each child outside its bound, at the child's request, instead of one
        /// line of counts per Procedural request.
        #[arg(long, short)]
        verbose: bool,
    },
    /// Write a walking crowd: DelayedReadArchive files, and the same crowd as RunProgram
    /// and DynamicLoad scenes (see docs/crowd.md).
    Crowd(crowd::CrowdArgs),
    /// Check and compile Shading Language (.sl) files, reporting errors with their place.
    Shader(shader::ShaderArgs),
    /// Print configuration values.
    Config {
        /// Print what $ARCH expands to.
        #[arg(long)]
        arch: bool,
        /// Print the folder holding ri.h, for building plugins:
        /// cc -shared -fPIC -I"$(streak config --include-dir)" plugin.c -o plugin.so
        #[arg(long)]
        include_dir: bool,
    },
}

/// Runs the `streak` command line on the process's arguments and returns its exit
/// status; `src/main.rs` calls only this.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.command {
        Command::Render(args) => render::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Crowd(args) => crowd::run(args),
        Command::Shader(args) => shader::run(args),
        Command::Cat { files } => cat::run(&files),
        Command::CheckBounds {
            files,
            no_exec,
            verbose,
        } => check_bounds::run(&files, no_exec, verbose),
        Command::Config { arch, include_dir } => {
            if arch {
                println!("{}", crate::exec::plugin::arch());
            }
            match (include_dir, self::include_dir()) {
                (false, _) => true,
                (true, Ok(d)) => {
                    println!("{}", d.display());
                    true
                }
                (true, Err(e)) => {
                    eprintln!("streak: error: {e}");
                    false
                }
            }
        }
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
