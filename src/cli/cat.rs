//! `streak cat`: normalised ASCII RIB on standard output, whether the input was ASCII or
//! binary RIB.

use std::io::Write;

use crate::rib::writer::RibWriter;
use crate::rib::{Declarations, Diagnostics, Request, RiHandler};

struct Catter {
    writer: RibWriter,
    out: String,
    decls: Declarations,
}

impl RiHandler for Catter {
    fn request(&mut self, req: Request, _: &mut Diagnostics) {
        self.writer.write(&req, &mut self.out);
        if self.out.len() > 1 << 16 {
            flush(&mut self.out);
        }
    }
    fn declarations(&mut self) -> &mut Declarations {
        &mut self.decls
    }
}

fn flush(out: &mut String) {
    let _ = std::io::stdout().lock().write_all(out.as_bytes());
    out.clear();
}

pub fn run(files: &[String]) -> bool {
    let mut diags = Diagnostics::new();
    let mut cat = Catter {
        writer: RibWriter::new(),
        out: String::new(),
        decls: Declarations::default(),
    };
    super::for_each_input(
        files,
        &super::Held::default(),
        &mut diags,
        |input, label, d| {
            crate::rib::parse_stream(input, label, &mut cat, d);
        },
    );
    flush(&mut cat.out);
    super::print_diagnostics(&diags.drain());
    !diags.has_errors()
}
