//! `streak check-bounds`: expands every procedural of every frame and reports children
//! outside their parent's bound (see `crate::reyes::check`): one line per procedural
//! request, or with `--verbose` one per child.

use std::path::Path;

use crate::reyes::check::{Summary, check_scene};
use crate::ri::Context;
use crate::rib::{Diagnostics, Loc};

/// Returns true when every child lies inside its parent and the stream had no errors.
pub fn run(files: &[String], no_exec: bool, verbose: bool) -> bool {
    let mut diags = Diagnostics::new();
    let mut total = Summary::default();
    {
        let mut ctx = Context::new(Box::new(|scene, d| {
            super::print_diagnostics(&d.drain());
            let mut found = Diagnostics::new();
            let s = check_scene(&scene, verbose, &mut found);
            super::print_diagnostics(&found.drain());
            d.errors += found.errors;
            total.expanded += s.expanded;
            total.children += s.children;
            total.violations += s.violations;
        }));
        ctx.set_no_exec(no_exec);
        let mut last = String::from("<stdin>");
        super::for_each_input(
            files,
            &super::Held::default(),
            &mut diags,
            |input, label, d| {
                ctx.set_base_dir(Path::new(label).parent().map(Path::to_path_buf));
                crate::rib::parse_stream(input, label, &mut ctx, d);
                last = label.to_string();
            },
        );
        ctx.finish(&Loc::new(last.as_str().into(), 0, 0), &mut diags);
    }
    super::print_diagnostics(&diags.drain());
    let hint = if total.violations > 0 && !verbose {
        " (--verbose lists each)"
    } else {
        ""
    };
    println!(
        "check-bounds: {} procedurals expanded, {} children checked, {} outside their parent's bound{hint}",
        total.expanded, total.children, total.violations
    );
    total.violations == 0 && !diags.has_errors()
}
