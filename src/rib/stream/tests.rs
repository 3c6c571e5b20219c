//! A stream parsed in pieces of every size, read a few bytes at a time, against the same
//! stream parsed whole by `parser::parse`.

use super::*;
use crate::rib::diag::end_loc;
use crate::rib::parser::parse;
use crate::rib::recorder::Recorder;
use crate::rib::requests::Request;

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

/// What a parse gave: each request with its line and column, the diagnostics as printed,
/// and how it ended.
#[derive(Debug, PartialEq)]
struct Outcome {
    requests: Vec<(Request, u32, u32)>,
    diagnostics: Vec<String>,
    counts: (usize, usize),
    end: ParseEnd,
    last: Loc,
}

fn outcome(r: Recorder, d: &Diagnostics, end: ParseEnd, last: Loc) -> Outcome {
    Outcome {
        requests: r
            .requests
            .into_iter()
            .map(|q| {
                let (line, col) = (q.loc.line, q.loc.col);
                (q, line, col)
            })
            .collect(),
        diagnostics: d.items.iter().map(|i| i.to_string()).collect(),
        counts: (d.errors, d.warnings),
        end,
        last,
    }
}

fn whole(src: &[u8]) -> Outcome {
    let mut r = Recorder::default();
    let mut d = Diagnostics::new();
    let end = parse(src, "s.rib", &mut r, &mut d);
    outcome(r, &d, end, end_loc(src, "s.rib"))
}

fn in_pieces(src: &[u8], piece: usize, step: usize) -> Outcome {
    let mut r = Recorder::default();
    let mut d = Diagnostics::new();
    let mut reader = Trickle { src, step };
    let s = parse_stream_in(&mut reader, piece, "s.rib", &mut r, &mut d);
    outcome(r, &d, s.end, s.last)
}

fn assert_pieces_agree(src: &[u8]) {
    let want = whole(src);
    assert!(!want.requests.is_empty());
    for step in [1, 3, 4096] {
        for piece in 1..=src.len() + 2 {
            assert_eq!(
                in_pieces(src, piece, step),
                want,
                "pieces of {piece} bytes read {step} at a time"
            );
        }
    }
}

#[test]
fn ascii_with_errors_parses_the_same_in_pieces() {
    assert_pieces_agree(
        b"##RenderMan RIB\n\
          # a comment\n\
          Declare \"k\" \"uniform float\"\n\
          Format 64 48 1\r\n\
          Display \"x.tif\" \"file\" \"rgba\"\n\
          WorldBegin\n\
          Attribute \"identifier\" \"name\" [\"a \\\"b\\\"\n\
          c\"]\n\
          Surface \"plastic\" \"k\" [0.5]\n\
          Sphere 1 -1\n 1 360\n\
          Frobnicate 1 2 3\n\
          PointsPolygons [3] [0 1 2] \"P\" [0 0 0\n 1 0 0\n 0 1 0] \"bogus\" [1]\n\
          12 Sphere 1 -1 1 360 \"k\"\n\
          Color [1 2\n\
          ]\n\
          WorldEnd",
    );
}

#[test]
fn an_unterminated_string_at_the_end_parses_the_same_in_pieces() {
    assert_pieces_agree(b"WorldBegin\nSphere 1 -1 1 360\nAttribute \"a\" \"b\n c\n");
}

#[test]
fn an_abort_parses_the_same_in_pieces() {
    assert_pieces_agree(
        b"ErrorHandler \"abort\"\nWorldBegin\nSphere 1 -1 1\nSphere 1 -1 1 360\nWorldEnd\n",
    );
}

#[test]
fn binary_definitions_carry_over_pieces() {
    // Request code 5 is Sphere, 7 an unknown name; string token 1 is "P". 0200 0012 is the
    // integer 10, whose byte is a newline; 0310 3 is an array of three singles, one of
    // whose bytes is a newline too.
    let mut src = b"version 3.03\n\xcc\x05\x96Sphere\xcd\x01\x91P\xcc\x07\x93Foo\n".to_vec();
    src.extend(b"\xa6\x05 \x80\x0a -1 \x80\x0a\n 360\n\xa6\x07 1 2\nPolygon \xcf\x01 \xc8\x03");
    for v in [1.5f32, f32::from_bits(0x3f80_0a00), -2.0] {
        src.extend(v.to_be_bytes());
    }
    src.extend(b"\n\xa6\x05 1 -1 1 360\n\xa6\x07\n");
    assert_pieces_agree(&src);
    let w = whole(&src);
    assert_eq!(
        w.requests
            .iter()
            .filter(|r| r.0.kind == crate::rib::Kind::Sphere)
            .count(),
        2,
        "{w:?}"
    );
    assert_eq!(w.counts.0, 2, "{:?}", w.diagnostics);
}

#[test]
fn an_empty_or_blank_stream_ends_on_line_one() {
    for src in [&b""[..], b"\n\n  \n"] {
        let got = in_pieces(src, 2, 1);
        assert_eq!((got.end, got.last.line), (ParseEnd::Eof, 1));
        assert!(got.requests.is_empty() && got.diagnostics.is_empty());
    }
}

/// A handler that notes how much of the stream had been read when a request of `kind`
/// arrived.
struct Watch<'a> {
    kind: crate::rib::Kind,
    read: &'a std::cell::Cell<usize>,
    read_at: Option<usize>,
    decls: crate::rib::Declarations,
}

impl RiHandler for Watch<'_> {
    fn request(&mut self, req: Request, _: &mut Diagnostics) {
        if req.kind == self.kind {
            self.read_at = Some(self.read.get());
        }
    }
    fn declarations(&mut self) -> &mut crate::rib::Declarations {
        &mut self.decls
    }
}

/// A reader that counts what it has handed out.
struct Counting<'a> {
    src: &'a [u8],
    read: &'a std::cell::Cell<usize>,
}

impl Read for Counting<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = out.len().min(self.src.len());
        out[..n].copy_from_slice(&self.src[..n]);
        self.src = &self.src[n..];
        self.read.set(self.read.get() + n);
        Ok(n)
    }
}

/// How much had been read when the first request of `kind` arrived, parsing `src` in
/// pieces of `piece` bytes.
fn read_when(src: &[u8], kind: crate::rib::Kind, piece: usize) -> usize {
    let read = std::cell::Cell::new(0);
    let mut w = Watch {
        kind,
        read: &read,
        read_at: None,
        decls: Default::default(),
    };
    let mut d = Diagnostics::new();
    let mut r = Counting { src, read: &read };
    parse_stream_in(&mut r, piece, "s.rib", &mut w, &mut d);
    assert!(d.items.is_empty(), "{:?}", d.items);
    w.read_at.expect("the request was carried out")
}

/// The text already parsed is let go: a request long after the stream's start is carried
/// out with about a piece's worth read past it, not the whole stream.
#[test]
fn what_is_parsed_is_not_held() {
    let mut src = b"WorldBegin\n".to_vec();
    for i in 0..20_000 {
        src.extend(format!("Color [{i} 0.5 0.25]\n").bytes());
    }
    src.extend(b"WorldEnd\n");
    let world_end = src.len();
    for _ in 0..20_000 {
        src.extend(b"Color [0.5 0.5 0.5]\n");
    }
    let at = read_when(&src, crate::rib::Kind::WorldEnd, 4096);
    assert!(
        at >= world_end && at <= world_end + 2 * 4096,
        "WorldEnd, ending at byte {world_end}, was carried out with {at} bytes read"
    );
}

/// A request longer than a piece, on one line, waits only for the token after it: the
/// stream is not read as far again ahead of it. (The line after it is longer than a piece
/// too, so that a piece ends just after the long one.)
#[test]
fn a_long_line_waits_only_for_the_next_token() {
    let line = |name: &str, n: usize| {
        let mut l = format!("Attribute \"user\" \"uniform float {name}\" [").into_bytes();
        for i in 0..n {
            l.extend(format!("{i} ").bytes());
        }
        l.extend(b"1]\n");
        l
    };
    let mut src = line("x", 30_000);
    let long_end = src.len();
    let next = line("y", 2_000);
    src.extend(&next);
    for _ in 0..20_000 {
        src.extend(b"Opacity [0.5 0.5 0.5]\n");
    }
    let at = read_when(&src, crate::rib::Kind::Attribute, 4096);
    assert!(
        at <= long_end + next.len() + 2 * 4096,
        "a {long_end}-byte line, with a {}-byte one after it, was carried out with {at} bytes read",
        next.len()
    );
}
