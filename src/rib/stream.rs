//! Parsing a RIB stream as it is read, a piece at a time, so that the text already parsed
//! is not held. A frame renders inside its `WorldEnd` request; reading the whole file first
//! would keep all of a large scene's text alive through the render (65 MB for a crowd of
//! 100,000 characters), where this keeps about one piece.
//!
//! Each piece but the last ends just after a newline, so that no name or number token is
//! cut; the parser carries a request out only once the token after it is in the piece, and
//! takes back one that reaches the piece's end, to parse it again with more of the stream
//! (`parser::parse_piece`). So a request waits for the token after it, and is held with
//! any comments between them. Lines, columns, diagnostics and requests are those of a parse
//! of the whole stream at once.

use std::io::Read;

use super::diag::{Diagnostics, Loc, count_newlines};
use super::lexer::Mark;
use super::parser::{ParseEnd, PieceEnd, RiHandler, parse_piece};

/// How much is read before each piece is parsed.
pub const PIECE_BYTES: usize = 1 << 20;

/// A request that alone is longer than this (with no newline in it, a binary stream may be
/// one) is refused rather than held, as a file that large would be.
pub const MAX_REQUEST_BYTES: usize = super::source::MAX_RIB_BYTES as usize;

/// How a stream ended.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamEnd {
    pub end: ParseEnd,
    /// The stream's last line that holds anything, for messages about how it ended (a
    /// block left open); what `diag::end_loc` gives for the whole text.
    pub last: Loc,
}

/// Parses everything `reader` gives into `handler`, reading `PIECE_BYTES` at a time.
/// A read error is reported (naming `file`) and ends the stream where it happened.
pub fn parse_stream(
    reader: &mut dyn Read,
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> StreamEnd {
    parse_stream_in(reader, PIECE_BYTES, file, handler, diags)
}

/// `parse_stream` reading `piece` bytes at a time (tests use small pieces).
pub fn parse_stream_in(
    reader: &mut dyn Read,
    piece: usize,
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> StreamEnd {
    let piece = piece.max(1);
    let mut buf: Vec<u8> = Vec::new();
    let mut at = Mark::start();
    let mut defs = None;
    let mut lines = LastLine::default();
    let mut ended = false;
    // The buffer must reach this many bytes, with a newline at or past `past`, before the
    // next piece is parsed.
    let mut want = piece;
    let mut past = 0;
    loop {
        while !ended && (buf.len() < want || last_newline(&buf, past).is_none()) {
            let before = buf.len();
            let more = want.saturating_sub(before).max(piece) as u64;
            match (&mut *reader).take(more).read_to_end(&mut buf) {
                Ok(0) => ended = true,
                Ok(_) => {}
                Err(e) => {
                    diags.error(
                        &Loc::new(file.into(), 0, 0),
                        format!("cannot read `{file}`: {e}"),
                    );
                    return StreamEnd {
                        end: ParseEnd::Eof,
                        last: lines.loc(file),
                    };
                }
            }
            lines.add(&buf[before..]);
            if buf.len() - at.offset() > MAX_REQUEST_BYTES {
                diags.error(
                    &Loc::new(file.into(), at.line(), 0),
                    format!("a request in `{file}` is longer than 4 GiB; it is not read"),
                );
                return StreamEnd {
                    end: ParseEnd::Eof,
                    last: lines.loc(file),
                };
            }
        }
        let end = match last_newline(&buf, past) {
            Some(i) if !ended => i + 1,
            _ => buf.len(),
        };
        match parse_piece(&buf[..end], at, defs.take(), ended, file, handler, diags) {
            PieceEnd::Done(end) => {
                return StreamEnd {
                    end,
                    last: lines.loc(file),
                };
            }
            PieceEnd::More {
                at: next,
                defs: d,
                complete,
            } => {
                defs = d;
                let cut = next.offset();
                // The next piece must reach past this one's end, which ran out inside a
                // request or just after one. When not one request fitted, twice as far
                // (so that a request over many pieces is parsed a bounded number of
                // times), unless it was whole and only wants the token after it: then a
                // piece more, rather than as much again as a long request.
                past = end - cut;
                let held = buf.len() - cut;
                want = if cut != at.offset() {
                    piece
                } else if complete {
                    held + piece
                } else {
                    2 * held.max(piece)
                };
                buf.drain(..cut);
                at = next.rebased(cut);
            }
        }
    }
}

/// The offset of the last newline in `buf` at or after `from`.
fn last_newline(buf: &[u8], from: usize) -> Option<usize> {
    let from = from.min(buf.len());
    buf[from..]
        .iter()
        .rposition(|&b| b == b'\n')
        .map(|i| from + i)
}

/// The line of the last byte that is not ASCII white space, counted as the stream arrives.
#[derive(Default)]
struct LastLine {
    newlines: usize,
    line: usize,
}

impl LastLine {
    fn add(&mut self, block: &[u8]) {
        match block.iter().rposition(|b| !b.is_ascii_whitespace()) {
            Some(i) => {
                let before = count_newlines(&block[..i]);
                self.line = self.newlines + before + 1;
                self.newlines += before + count_newlines(&block[i..]);
            }
            None => self.newlines += count_newlines(block),
        }
    }

    fn loc(&self, file: &str) -> Loc {
        Loc::new(file.into(), self.line.max(1) as u32, 1)
    }
}

#[cfg(test)]
mod tests;
