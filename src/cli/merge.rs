//! `streak merge`: tiles of a frame into the whole frame.

use std::path::PathBuf;

use clap::Args;

use crate::output::merge::merge;

#[derive(Args)]
pub struct MergeArgs {
    /// The tiles: EXRs written by `streak render --tile` or `--crop`, in any order.
    #[arg(required = true, value_name = "TILE.exr")]
    tiles: Vec<PathBuf>,
    /// The merged frame (OpenEXR).
    #[arg(short = 'o', value_name = "FRAME.exr", required = true)]
    output: PathBuf,
}

pub fn run(args: MergeArgs) -> bool {
    let out = &args.output;
    let is_exr = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if !is_exr {
        eprintln!(
            "streak: error: -o `{}`: merge writes OpenEXR; name the output .exr",
            out.display()
        );
        return false;
    }
    let same_file = |a: &PathBuf| {
        a == out
            || matches!(
                (std::fs::canonicalize(a), std::fs::canonicalize(out)),
                (Ok(x), Ok(y)) if x == y
            )
    };
    if let Some(t) = args.tiles.iter().find(|t| same_file(t)) {
        eprintln!(
            "streak: error: -o `{}` is one of the tiles (`{}`); write the frame elsewhere",
            out.display(),
            t.display()
        );
        return false;
    }
    match merge(&args.tiles, out) {
        Ok(_) => true,
        Err(e) => {
            match &e.path {
                Some(p) => eprintln!("{}: error: {}", p.display(), e.message),
                None => eprintln!("streak: error: merge: {}", e.message),
            }
            false
        }
    }
}
