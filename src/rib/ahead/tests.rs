//! A stream parsed ahead on its own thread against the same stream parsed on one
//! (`stream::parse_stream_in`): the handler must see the same requests, diagnostics and
//! end, whatever the handler changes that the parser reads.

use super::*;
use crate::rib::diag::Loc;

/// A handler that records what it is given and, like the scene builder, changes what the
/// parser reads from it: a `ReadArchive` declares `from_archive` (as an archive's own
/// `Declare` would), a `WorldBegin` of a world it leaves out makes it skip until its
/// `WorldEnd`, and the request on the line `abort_at` reports an error.
#[derive(Default)]
struct Builder {
    seen: Vec<String>,
    decls: Declarations,
    skip_worlds: bool,
    skipping: bool,
    abort_at: u32,
}

impl RiHandler for Builder {
    fn request(&mut self, req: Request, diags: &mut Diagnostics) {
        self.seen.push(format!(
            "{}:{}: {:?} {:?}",
            req.loc.line, req.loc.col, req, req.params
        ));
        match req.kind {
            Kind::ReadArchive => {
                let (decl, _) = parse_decl("uniform float[2]").unwrap();
                self.decls.declare("from_archive", decl);
            }
            Kind::WorldBegin if self.skip_worlds => self.skipping = true,
            Kind::WorldEnd => self.skipping = false,
            _ => {}
        }
        if req.loc.line == self.abort_at {
            diags.error(&req.loc, "the handler refuses this request");
        }
    }
    fn declarations(&mut self) -> &mut Declarations {
        &mut self.decls
    }
    fn skips(&self, kind: Kind) -> bool {
        self.skipping && kind != Kind::WorldEnd
    }
}

/// A reader that hands out at most `step` bytes a call.
struct Trickle<'a> {
    src: &'a [u8],
    step: usize,
}

impl Read for Trickle<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = self.step.min(out.len()).min(self.src.len());
        out[..n].copy_from_slice(&self.src[..n]);
        self.src = &self.src[n..];
        Ok(n)
    }
}

#[derive(Debug, PartialEq)]
struct Outcome {
    seen: Vec<String>,
    diagnostics: Vec<String>,
    counts: (usize, usize, bool),
    end: ParseEnd,
    last: Loc,
}

fn run(src: &[u8], piece: usize, make: &dyn Fn() -> Builder, ahead: bool) -> Outcome {
    let mut b = make();
    let mut d = Diagnostics::new();
    let mut reader = Trickle { src, step: 4096 };
    let end = if ahead {
        parse_stream_ahead_in(&mut reader, piece, "s.rib", &mut b, &mut d)
    } else {
        parse_stream_in(&mut reader, piece, "s.rib", &mut b, &mut d)
    };
    Outcome {
        seen: b.seen,
        diagnostics: d.items.iter().map(|i| i.to_string()).collect(),
        counts: (d.errors, d.warnings, d.aborted),
        end: end.end,
        last: end.last,
    }
}

fn assert_agrees(src: &[u8], make: &dyn Fn() -> Builder) {
    for piece in [1, 7, 64, 1 << 20] {
        let want = run(src, piece, make, false);
        assert!(!want.seen.is_empty());
        assert_eq!(run(src, piece, make, true), want, "pieces of {piece} bytes");
    }
}

/// Many requests, so that batches fill and the channel between the threads runs full.
fn long_stream(middle: &str) -> Vec<u8> {
    let mut s = String::from("##RenderMan RIB\nDeclare \"k\" \"uniform float\"\nWorldBegin\n");
    for i in 0..2000 {
        s.push_str(&format!(
            "AttributeBegin\nColor [{i} 0.5 0.25]\nSphere 1 -1 1 360 \"k\" [{i}]\n"
        ));
        if i == 1000 {
            s.push_str(middle);
        }
        s.push_str("AttributeEnd\n");
    }
    s.push_str("WorldEnd\n");
    s.into_bytes()
}

#[test]
fn a_stream_with_errors_is_carried_out_the_same_ahead() {
    let src = long_stream(
        "Frobnicate 1 2\nSphere 1 -1\nAttribute \"identifier\" \"name\" [\"a\"]\n\
         ErrorHandler \"bogus\"\nPolygon \"P\" [0 0 0 1 0 0 0 1 0] \"nope\" [1]\n",
    );
    assert_agrees(&src, &|| Builder::default());
}

#[test]
fn declarations_made_in_the_stream_and_by_the_handler_reach_the_parse() {
    // `from_archive` is declared only by the handler, at the ReadArchive: the Surface
    // after it must be parsed with that declaration (two floats), and the one before
    // without it (the default, a float).
    let src = long_stream(
        "Surface \"s\" \"from_archive\" [1 2]\nReadArchive \"a.rib\"\n\
         Surface \"s\" \"from_archive\" [1 2]\nDeclare \"late\" \"uniform color\"\n\
         Surface \"s\" \"late\" [1 2 3]\n",
    );
    assert_agrees(&src, &|| Builder::default());
    let got = run(&src, 1 << 20, &|| Builder::default(), true);
    let typed: Vec<bool> = got
        .seen
        .iter()
        .filter(|s| s.contains("\"from_archive\""))
        .map(|s| s.contains("array: Some(2)"))
        .collect();
    assert_eq!(typed, [false, true], "{:?}", got.seen);
}

#[test]
fn what_the_handler_skips_is_read_past_ahead() {
    let mut src = long_stream("");
    src.extend(b"FrameBegin 2\nWorldBegin\nSphere 1 -1 1 360 \"bad\" [1]\nWorldEnd\nFrameEnd\n");
    let make = || Builder {
        skip_worlds: true,
        ..Default::default()
    };
    assert_agrees(&src, &make);
    let got = run(&src, 1 << 20, &make, true);
    assert!(
        !got.seen.iter().any(|s| s.contains("Sphere")),
        "a skipped world's Sphere was carried out"
    );
}

#[test]
fn an_abort_in_the_parse_ends_the_same_ahead() {
    let mut src = b"ErrorHandler \"abort\"\n".to_vec();
    src.extend(long_stream("Sphere 1 -1\n"));
    assert_agrees(&src, &|| Builder::default());
}

#[test]
fn an_abort_by_the_handler_stops_the_parse_at_that_request() {
    let mut src = b"ErrorHandler \"abort\"\n".to_vec();
    src.extend(long_stream(""));
    let make = || Builder {
        abort_at: 3000,
        ..Default::default()
    };
    let want = run(&src, 1 << 20, &make, false);
    let got = run(&src, 1 << 20, &make, true);
    assert_eq!(
        (&got.seen, &got.diagnostics, got.counts, got.end),
        (&want.seen, &want.diagnostics, want.counts, want.end)
    );
    assert_eq!(got.seen.len(), want.seen.len());
    assert!(
        got.seen.last().unwrap().starts_with("3000:"),
        "{:?}",
        got.seen.last()
    );
    // Where it stopped is the request that aborted, not how far the parse had read.
    assert_eq!(got.last.line, 3000);
}
