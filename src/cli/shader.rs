//! `streak shader FILE.sl...`: checks and compiles Shading Language files, printing each
//! error as `file:line:col: error: message` with the source line and a caret. Exits 1 if
//! any file has an error.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ShaderArgs {
    /// Shading Language source files.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Folders to look for #include files in (after the including file's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Print the shader's kind, name, parameters and size once compiled.
    #[arg(long, short)]
    pub verbose: bool,
}

pub fn run(args: ShaderArgs) -> bool {
    let mut ok = true;
    for f in &args.files {
        if let Some(ext) = f.extension().and_then(|e| e.to_str())
            && matches!(ext, "slo" | "sdl" | "slx" | "sdr" | "oso")
        {
            eprintln!(
                "{}: error: compiled for another renderer, give the .sl",
                f.display()
            );
            ok = false;
            continue;
        }
        match crate::sl::compile_file(f, &args.include, &Default::default()) {
            Ok(c) => {
                if !c.warnings.items.is_empty() {
                    eprintln!("{}", c.warnings);
                }
                let p = &c.program;
                if args.verbose {
                    println!(
                        "{}: {} \"{}\": {} instructions, {} registers",
                        f.display(),
                        p.kind.name(),
                        p.name,
                        p.instructions,
                        p.regs.len()
                    );
                    for param in &p.params {
                        println!(
                            "  {}{} {}",
                            if param.output { "output " } else { "" },
                            param.ty,
                            param.name
                        );
                    }
                }
            }
            Err(e) => {
                eprintln!("{e}");
                ok = false;
            }
        }
    }
    ok
}
