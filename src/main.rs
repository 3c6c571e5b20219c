//! The `streak` command line. All rendering lives in the library; this file only parses
//! arguments, prints diagnostics and sets the exit status.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    Render(cli::render::RenderArgs),
    /// Assemble tiles of a frame (from `render --tile` or `--crop`) into the whole frame,
    /// refusing tiles that overlap, leave holes, or come from other scenes or settings.
    Merge(cli::merge::MergeArgs),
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
    Crowd(cli::crowd::CrowdArgs),
    /// Check and compile Shading Language (.sl) files, reporting errors with their place.
    Shader(cli::shader::ShaderArgs),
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.command {
        Command::Render(args) => cli::render::run(args),
        Command::Merge(args) => cli::merge::run(args),
        Command::Crowd(args) => cli::crowd::run(args),
        Command::Shader(args) => cli::shader::run(args),
        Command::Cat { files } => cli::cat::run(&files),
        Command::CheckBounds {
            files,
            no_exec,
            verbose,
        } => cli::check_bounds::run(&files, no_exec, verbose),
        Command::Config { arch, include_dir } => {
            if arch {
                println!("{}", streak::exec::plugin::arch());
            }
            match (include_dir, cli::include_dir()) {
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
