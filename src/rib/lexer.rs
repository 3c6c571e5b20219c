//! RIB tokenizer (RISpec 3.2 Appendix C): ASCII and the binary encoding, mixed freely in one
//! stream. Works on a byte slice held in memory and hands out borrowed tokens, each with its
//! line and column. A binary token gives the same token as its ASCII form would (an encoded
//! float array gives `[`, its numbers and `]`); its bytes (which may hold any value, newline
//! included) do not count as lines, so a location in binary RIB is the line the lexer is on
//! and the column of the token's first byte, and binary errors name the byte offset too.

use std::borrow::Cow;

use super::binary::{self, Encoded, Malformed};
pub use super::number::parse_number;
use super::requests::Kind;

#[derive(Clone, Debug, PartialEq)]
pub enum Tok<'a> {
    /// A bare identifier: a request name, or something misplaced. Borrowed from the input,
    /// or from the request table; owned only for a binary request definition of a name the
    /// table lacks that was carried over from an earlier piece of a stream.
    Name(Cow<'a, str>),
    /// A number; `int` is true when it was written without `.` or exponent.
    Num(f64, bool),
    Str(Cow<'a, str>),
    Open,
    Close,
    /// The text of a `##` structure comment, without the `##`.
    Structure(&'a str),
    /// The `\377` byte that ends a RunProgram reply (bare, or inside a comment).
    ReplyEnd,
    Eof,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Token<'a> {
    pub tok: Tok<'a>,
    pub line: u32,
    pub col: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LexError {
    pub line: u32,
    pub col: u32,
    pub message: String,
    /// True when nothing more can be read from this stream (a reserved binary code, or the
    /// end of the input inside a binary value).
    pub fatal: bool,
    /// True when the input ends inside a binary value: in a RunProgram reply that is still
    /// arriving, the rest may yet come.
    pub cut_short: bool,
}

/// The bytes a string's fast path stops at: its end (`"`), an escape, a newline (which
/// the line count must see) and any byte that is not ASCII (whose text must be checked
/// as UTF-8). One test a byte instead of three, and a string that stops only at its `"`
/// is ASCII and needs no check.
const STRING_STOP: [bool; 256] = {
    let mut t = [false; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = i as u8 == b'"' || i as u8 == b'\\' || i as u8 == b'\n' || i >= 0x80;
        i += 1;
    }
    t
};

/// The bytes that continue an identifier: ASCII letters, digits and `_`.
const IDENT: [bool; 256] = {
    let mut t = [false; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = (i as u8).is_ascii_alphanumeric() || i as u8 == b'_';
        i += 1;
    }
    t
};

pub struct Lexer<'a> {
    src: &'a [u8],
    pos: usize,
    line: u32,
    /// Where the current line starts, so that a column is `pos - line_start + 1`. Wrapping:
    /// a lexer resumed on a later piece of a stream (`Lexer::resume`) may be in a line that
    /// began before its piece did, a "negative" offset.
    line_start: usize,
    /// In a RunProgram reply, `\377` ends the stream.
    framed: bool,
    /// What the next calls owe before scanning on.
    held: Held,
    /// Request and string definitions made by binary tokens, allocated at the first one so
    /// that ASCII streams never pay for the tables.
    defs: Option<Box<Definitions<'a>>>,
}

/// Where a lexer stands between tokens: enough to go on lexing the same stream from the
/// same byte in another piece of it (`Lexer::resume`), with the same lines and columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mark {
    pos: usize,
    line: u32,
    line_start: usize,
    held: Held,
}

impl Mark {
    /// The start of a stream.
    pub fn start() -> Mark {
        Mark {
            pos: 0,
            line: 1,
            line_start: 0,
            held: Held::Nothing,
        }
    }

    /// The line the next byte is on.
    pub fn line(&self) -> u32 {
        self.line
    }

    /// The byte offset, in the piece it was taken in, of the next byte to read.
    pub fn offset(&self) -> usize {
        self.pos
    }

    /// The same place in a piece that starts `cut` bytes later (`cut` at most `offset()`).
    pub fn rebased(self, cut: usize) -> Mark {
        Mark {
            pos: self.pos - cut,
            line_start: self.line_start.wrapping_sub(cut),
            ..self
        }
    }
}

/// Binary definitions carried from one piece of a stream to the next, owning their text.
pub struct Carried(Box<Definitions<'static>>);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Held {
    Nothing,
    /// The values of an encoded float array still to hand out (then its `]`); their bytes
    /// are known to be there.
    Floats(u32),
    /// After a use of an undefined request code: tokens up to the next request are
    /// dropped, as the parser drops the arguments of an unknown request.
    Skip,
}

/// What the binary definition codes (0314, 0315, 0316) have bound so far in this stream.
struct Definitions<'a> {
    requests: [Option<Cow<'a, str>>; 256],
    /// Indexed by string token (up to 65535), grown as tokens are defined.
    strings: Vec<Option<Cow<'a, str>>>,
}

impl Definitions<'_> {
    /// The same definitions owning their text. Names the request table has are borrowed
    /// from it, so that only a name it lacks is copied at each use.
    fn into_owned(self) -> Definitions<'static> {
        let owned = |s: Cow<'_, str>| Cow::Owned(s.into_owned());
        Definitions {
            requests: self.requests.map(|r| {
                r.map(|name| match Kind::lookup(&name) {
                    Some(kind) => Cow::Borrowed(kind.name()),
                    None => owned(name),
                })
            }),
            strings: self.strings.into_iter().map(|s| s.map(owned)).collect(),
        }
    }
}

/// Where a RunProgram reply read so far ends: the offset just past its `\377` frame end as
/// the lexer sees it (bare, or inside a comment, but not inside a string), or None when the
/// reply is not complete yet (which includes a binary value cut short by the end of what
/// has arrived). Any other fatal lexer error (a reserved binary code) is returned, since no
/// frame end can be found past it.
pub fn reply_end(buf: &[u8]) -> Result<Option<usize>, LexError> {
    let mut lx = Lexer::framed(buf);
    loop {
        match lx.next_token() {
            Ok(Token {
                tok: Tok::ReplyEnd, ..
            }) => return Ok(Some(lx.offset())),
            Ok(Token { tok: Tok::Eof, .. }) => return Ok(None),
            Ok(_) => {}
            Err(e) if e.cut_short => return Ok(None),
            Err(e) if e.fatal => return Err(e),
            Err(_) => {}
        }
    }
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a [u8]) -> Self {
        Lexer {
            src,
            pos: 0,
            line: 1,
            line_start: 0,
            framed: false,
            held: Held::Nothing,
            defs: None,
        }
    }

    /// A lexer for a RunProgram reply, where `\377` ends the stream.
    pub fn framed(src: &'a [u8]) -> Self {
        Lexer {
            framed: true,
            ..Lexer::new(src)
        }
    }

    /// A lexer going on with a stream read in pieces: `src` is a later piece, `at` a mark
    /// taken in an earlier one and rebased to `src`, `defs` the binary definitions made
    /// before it.
    pub fn resume(src: &'a [u8], at: Mark, defs: Option<Carried>) -> Self {
        Lexer {
            src,
            pos: at.pos,
            line: at.line,
            line_start: at.line_start,
            framed: false,
            held: at.held,
            defs: defs.map(|Carried(d)| d as Box<Definitions<'a>>),
        }
    }

    /// Where the lexer stands now.
    pub fn mark(&self) -> Mark {
        Mark {
            pos: self.pos,
            line: self.line,
            line_start: self.line_start,
            held: self.held,
        }
    }

    /// The binary definitions made so far, made to own their text so that they outlive this
    /// piece of the stream.
    pub fn take_definitions(&mut self) -> Option<Carried> {
        self.defs.take().map(|d| Carried(Box::new(d.into_owned())))
    }

    /// Byte offset of the next unread byte.
    pub fn offset(&self) -> usize {
        self.pos
    }

    fn col_at(&self, pos: usize) -> u32 {
        (pos.wrapping_sub(self.line_start) + 1) as u32
    }

    fn newline(&mut self, pos_after: usize) {
        self.line += 1;
        self.line_start = pos_after;
    }

    fn err(&self, line: u32, col: u32, message: String, fatal: bool) -> LexError {
        LexError {
            line,
            col,
            message,
            fatal,
            cut_short: false,
        }
    }

    /// Reads the ASCII numbers and blanks of an array body straight into `out`, without
    /// making a token of each: float-heavy RIB is mostly this. Returns true when it has
    /// consumed the `]` that closes the array. Anything else (a string, a comment, a
    /// binary byte, a number that overflows, held binary values) stops it before that
    /// byte, for `next_token` to read with all its rules and errors; what it did consume
    /// is what `next_token` would have read the same way.
    pub fn number_run(&mut self, out: &mut Vec<f64>) -> bool {
        if self.held != Held::Nothing {
            return false;
        }
        let src = self.src;
        // A local position, written back once, so that it can stay in a register across
        // the vector's growth.
        let mut pos = self.pos;
        let closed = loop {
            let Some(&c) = src.get(pos) else {
                break false;
            };
            match c {
                b' ' | b'\t' | b'\r' | 0x0c | 0x0b | 0 => pos += 1,
                b'\n' => {
                    pos += 1;
                    self.newline(pos);
                }
                b']' => {
                    pos += 1;
                    break true;
                }
                b'0'..=b'9' | b'-' | b'+' | b'.' => match parse_number(&src[pos..]) {
                    Some((v, _, len)) if v.is_finite() => {
                        out.push(v);
                        pos += len;
                    }
                    _ => break false,
                },
                _ => break false,
            }
        };
        self.pos = pos;
        closed
    }

    /// Reads past the ASCII numbers and blanks of an array body without reading the
    /// numbers' values, for a request being skipped: the bytes of numbers are passed over
    /// as they come, so a malformed number there is not an error (its request is never
    /// made). Returns true when it has consumed the `]` that closes the array; anything
    /// else (a string, a comment, a binary byte, held binary values) stops it before that
    /// byte, as `number_run` stops.
    pub fn skip_number_run(&mut self) -> bool {
        if self.held != Held::Nothing {
            return false;
        }
        let src = self.src;
        let mut pos = self.pos;
        let closed = loop {
            let Some(&c) = src.get(pos) else {
                break false;
            };
            match c {
                b' ' | b'\t' | b'\r' | 0x0c | 0x0b | 0 => pos += 1,
                b'0'..=b'9' | b'-' | b'+' | b'.' => pos += 1,
                // An exponent only after a digit or point, so that a request name after an
                // unterminated array (`Exposure`) is left whole for the parser to find.
                b'e' | b'E' if pos > self.pos && matches!(src[pos - 1], b'0'..=b'9' | b'.') => {
                    pos += 1
                }
                b'\n' => {
                    pos += 1;
                    self.newline(pos);
                }
                b']' => {
                    pos += 1;
                    break true;
                }
                _ => break false,
            }
        };
        self.pos = pos;
        closed
    }

    /// The next token's value when it is an ASCII number, read without making a token:
    /// bare arguments (`Translate 0 0 1`) are mostly this. Anything else (a string, a
    /// comment, a binary byte, a number that overflows, held binary values) returns None
    /// having consumed only blanks, which `next_token` skips the same way, for it to read
    /// with all its rules and errors.
    pub fn bare_number(&mut self) -> Option<f64> {
        self.bare_number_inline()
    }

    /// Up to `n` bare numbers, read into `out` one after another as `bare_number` reads
    /// each, in one call (a Translate's three): how many were read.
    pub fn bare_numbers(&mut self, n: usize, out: &mut Vec<f64>) -> usize {
        let mut got = 0;
        while got < n {
            match self.bare_number_inline() {
                Some(v) => out.push(v),
                None => break,
            }
            got += 1;
        }
        got
    }

    #[inline(always)]
    fn bare_number_inline(&mut self) -> Option<f64> {
        if self.held != Held::Nothing {
            return None;
        }
        let src = self.src;
        let mut pos = self.pos;
        let value = loop {
            let Some(&c) = src.get(pos) else {
                break None;
            };
            match c {
                b' ' | b'\t' | b'\r' | 0x0c | 0x0b | 0 => pos += 1,
                b'\n' => {
                    pos += 1;
                    self.newline(pos);
                }
                b'0'..=b'9' | b'-' | b'+' | b'.' => {
                    break match parse_number(&src[pos..]) {
                        Some((v, _, len)) if v.is_finite() => {
                            pos += len;
                            Some(v)
                        }
                        _ => None,
                    };
                }
                _ => break None,
            }
        };
        self.pos = pos;
        value
    }

    pub fn next_token(&mut self) -> Result<Token<'a>, LexError> {
        // One test of a field per token is all that binary support costs an ASCII stream
        // (the test is here rather than in a wrapper, whose call and copy of the token
        // cost more than the test).
        if self.held != Held::Nothing {
            return self.held_token();
        }
        let src = self.src;
        loop {
            let Some(&c) = src.get(self.pos) else {
                return Ok(Token {
                    tok: Tok::Eof,
                    line: self.line,
                    col: self.col_at(self.pos),
                });
            };
            let start = self.pos;
            let line = self.line;
            let col = self.col_at(start);
            let tok = |tok| Ok(Token { tok, line, col });
            match c {
                b'\n' => {
                    self.pos += 1;
                    self.newline(self.pos);
                }
                b' ' | b'\t' | b'\r' | 0x0c | 0x0b | 0 => self.pos += 1,
                b'#' => {
                    let end = memchr(b'\n', &src[start..]).map_or(src.len(), |i| start + i);
                    self.pos = end;
                    let body = &src[start..end];
                    if self.framed && body.contains(&0xff) {
                        self.pos = start + 1 + body.iter().position(|&b| b == 0xff).unwrap_or(0);
                        return tok(Tok::ReplyEnd);
                    }
                    if body.starts_with(b"##") {
                        let text = std::str::from_utf8(&body[2..]).unwrap_or("");
                        return tok(Tok::Structure(text.trim_end_matches('\r')));
                    }
                }
                b'[' => {
                    self.pos += 1;
                    return tok(Tok::Open);
                }
                b']' => {
                    self.pos += 1;
                    return tok(Tok::Close);
                }
                b'"' => return self.string(line, col),
                b'0'..=b'9' | b'-' | b'+' | b'.' => {
                    if let Some((v, is_int, len)) = parse_number(&src[start..]) {
                        self.pos += len;
                        if !v.is_finite() {
                            let text = String::from_utf8_lossy(&src[start..start + len]);
                            return Err(self.err(
                                line,
                                col,
                                format!("number `{text}` overflows to infinity"),
                                false,
                            ));
                        }
                        return tok(Tok::Num(v, is_int));
                    }
                    self.pos += 1;
                    return Err(self.err(
                        line,
                        col,
                        format!("unexpected character `{}`", c as char),
                        false,
                    ));
                }
                b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                    let len = src[start..]
                        .iter()
                        .position(|&b| !IDENT[b as usize])
                        .unwrap_or(src.len() - start);
                    self.pos += len;
                    let bytes = &src[start..start + len];
                    // Every request name passes here; validating bytes that are ASCII
                    // by construction was 4% of a crowd's parse.
                    // SAFETY: `IDENT` admits only ASCII bytes, and `c` is an ASCII letter
                    // or `_`, so `bytes` is ASCII, which is valid UTF-8.
                    let name = unsafe { std::str::from_utf8_unchecked(bytes) };
                    return tok(Tok::Name(Cow::Borrowed(name)));
                }
                0xff if self.framed => {
                    self.pos += 1;
                    return tok(Tok::ReplyEnd);
                }
                0xff => {
                    self.pos += 1;
                    return Err(self.err(
                        line,
                        col,
                        format!("byte 0377 (at byte {start}) ends a RunProgram reply; it has no place outside one"),
                        false,
                    ));
                }
                0x80..=0xfe => {
                    if let Some(t) = self.encoded(start, line, col)? {
                        return Ok(t);
                    }
                    // A definition makes no token: scan on.
                }
                _ => {
                    self.pos += 1;
                    return Err(self.err(
                        line,
                        col,
                        format!("unexpected character `{}`", (c as char).escape_default()),
                        false,
                    ));
                }
            }
        }
    }

    /// The next of what `held` owes. Kept out of line, as is `encoded`, so that the ASCII
    /// loop of `next_token` stays small.
    #[inline(never)]
    fn held_token(&mut self) -> Result<Token<'a>, LexError> {
        let line = self.line;
        let col = self.col_at(self.pos);
        match self.held {
            Held::Nothing => self.next_token(),
            Held::Floats(0) => {
                self.held = Held::Nothing;
                Ok(Token {
                    tok: Tok::Close,
                    line,
                    col,
                })
            }
            Held::Floats(left) => {
                let at = self.pos;
                self.held = Held::Floats(left - 1);
                self.pos += 4;
                // `binary::decode` checked that the whole array is there; were it not,
                // this would end the array rather than panic.
                let Some(v) = binary::single_at(self.src, at) else {
                    self.held = Held::Nothing;
                    self.pos = self.src.len();
                    return Ok(Token {
                        tok: Tok::Close,
                        line,
                        col,
                    });
                };
                if !v.is_finite() {
                    return Err(self.err(
                        line,
                        col,
                        format!(
                            "encoded float array holds {v} (at byte {at}), not a finite number"
                        ),
                        false,
                    ));
                }
                Ok(Token {
                    tok: Tok::Num(v, false),
                    line,
                    col,
                })
            }
            Held::Skip => loop {
                self.held = Held::Nothing;
                match self.next_token() {
                    Ok(t)
                        if matches!(
                            t.tok,
                            Tok::Name(_) | Tok::Eof | Tok::ReplyEnd | Tok::Structure(_)
                        ) =>
                    {
                        return Ok(t);
                    }
                    Ok(_) => {
                        // An encoded float array is dropped whole.
                        if let Held::Floats(left) = self.held {
                            self.pos += 4 * left as usize;
                        }
                        self.held = Held::Skip;
                    }
                    Err(e) => {
                        if !e.fatal {
                            self.held = Held::Skip;
                        }
                        return Err(e);
                    }
                }
            },
        }
    }

    /// The binary token whose code byte (0200 to 0376) is at `start`; None for a definition,
    /// which makes no token.
    #[inline(never)]
    fn encoded(
        &mut self,
        start: usize,
        line: u32,
        col: u32,
    ) -> Result<Option<Token<'a>>, LexError> {
        let code = self.src[start];
        let (enc, end) = binary::decode(self.src, start)
            .map_err(|m| self.malformed(m, code, start, line, col))?;
        self.pos = end;
        let tok = |tok| Ok(Some(Token { tok, line, col }));
        match enc {
            Encoded::Num(v, is_int) => {
                if !v.is_finite() {
                    return Err(self.err(
                        line,
                        col,
                        format!(
                            "{} (code 0{code:o} at byte {start}) is {v}, not a finite number",
                            binary::describe(code)
                        ),
                        false,
                    ));
                }
                tok(Tok::Num(v, is_int))
            }
            Encoded::Str(bytes) => tok(Tok::Str(text(bytes))),
            Encoded::Floats(n) => {
                self.held = Held::Floats(n);
                tok(Tok::Open)
            }
            Encoded::UseRequest(c) => {
                match self
                    .defs
                    .as_ref()
                    .and_then(|d| d.requests[c as usize].clone())
                {
                    Some(name) => tok(Tok::Name(name)),
                    None => {
                        self.held = Held::Skip;
                        Err(self.err(
                            line,
                            col,
                            format!("request code {c} (0246 at byte {start}) was never defined (0314); the request is skipped"),
                            false,
                        ))
                    }
                }
            }
            Encoded::UseString(t) => match self.defined_string(t) {
                Some(s) => tok(Tok::Str(s)),
                None => Err(self.undefined_string(t, code, start, line, col)),
            },
            Encoded::DefineRequest(c) => {
                let name = self.definition_operand("request definition", start, line, col)?;
                let name = request_name(name).map_err(|m| {
                    self.err(
                        line,
                        col,
                        format!("request definition (0314 at byte {start}) for code {c}: {m}"),
                        false,
                    )
                })?;
                self.definitions().requests[c as usize] = Some(Cow::Borrowed(name));
                Ok(None)
            }
            Encoded::DefineString(t) => {
                let s = self.definition_operand("string definition", start, line, col)?;
                let strings = &mut self.definitions().strings;
                if strings.len() <= t as usize {
                    strings.resize(t as usize + 1, None);
                }
                strings[t as usize] = Some(s);
                Ok(None)
            }
        }
    }

    fn definitions(&mut self) -> &mut Definitions<'a> {
        self.defs.get_or_insert_with(|| {
            Box::new(Definitions {
                requests: std::array::from_fn(|_| None),
                strings: Vec::new(),
            })
        })
    }

    fn defined_string(&self, token: u16) -> Option<Cow<'a, str>> {
        self.defs.as_ref()?.strings.get(token as usize)?.clone()
    }

    fn undefined_string(
        &self,
        token: u16,
        code: u8,
        start: usize,
        line: u32,
        col: u32,
    ) -> LexError {
        self.err(
            line,
            col,
            format!(
                "string token {token} (0{code:o} at byte {start}) was never defined (0315, 0316)"
            ),
            false,
        )
    }

    fn malformed(&mut self, m: Malformed, code: u8, start: usize, line: u32, col: u32) -> LexError {
        let what = binary::describe(code);
        match m {
            Malformed::Truncated { need, have, .. } => {
                self.pos = self.src.len();
                LexError {
                    cut_short: true,
                    ..self.err(
                        line,
                        col,
                        format!("{what} (code 0{code:o} at byte {start}) is cut short: it needs {need} more bytes and the input has {have}"),
                        true,
                    )
                }
            }
            Malformed::Reserved => {
                self.pos = self.src.len();
                self.err(
                    line,
                    col,
                    format!("byte 0{code:o} (at byte {start}) is a reserved binary RIB code; nothing past it can be read"),
                    true,
                )
            }
        }
    }

    /// The string a definition code binds: encoded, quoted ASCII, or a defined string's use,
    /// after any ASCII white space.
    fn definition_operand(
        &mut self,
        what: &str,
        code_at: usize,
        line: u32,
        col: u32,
    ) -> Result<Cow<'a, str>, LexError> {
        let src = self.src;
        while let Some(&c) = src.get(self.pos) {
            match c {
                b'\n' => {
                    self.pos += 1;
                    self.newline(self.pos);
                }
                b' ' | b'\t' | b'\r' | 0x0c | 0x0b | 0 => self.pos += 1,
                _ => break,
            }
        }
        let at = self.pos;
        let (sline, scol) = (self.line, self.col_at(at));
        match src.get(at) {
            Some(b'"') => match self.string(sline, scol)?.tok {
                Tok::Str(s) => Ok(s),
                // `string` makes only strings.
                _ => Err(self.err(sline, scol, format!("{what}: bad string"), false)),
            },
            Some(&c @ (0o220..=0o243 | 0o317..=0o320)) => {
                let (enc, end) =
                    binary::decode(src, at).map_err(|m| self.malformed(m, c, at, sline, scol))?;
                self.pos = end;
                match enc {
                    Encoded::Str(bytes) => Ok(text(bytes)),
                    Encoded::UseString(t) => self
                        .defined_string(t)
                        .ok_or_else(|| self.undefined_string(t, c, at, sline, scol)),
                    // Codes 0220 to 0243, 0317 and 0320 are all strings.
                    _ => Err(self.err(sline, scol, format!("{what}: bad string"), false)),
                }
            }
            _ => Err(self.err(
                line,
                col,
                format!("{what} (code at byte {code_at}) is not followed by a string"),
                false,
            )),
        }
    }

    fn string(&mut self, line: u32, col: u32) -> Result<Token<'a>, LexError> {
        let src = self.src;
        let body_start = self.pos + 1;
        // Fastest path: ASCII with no escapes and no newlines, borrowed unchecked.
        let mut i = body_start;
        while i < src.len() && !STRING_STOP[src[i] as usize] {
            i += 1;
        }
        if src.get(i) == Some(&b'"') {
            self.pos = i + 1;
            // SAFETY: every byte before `i` is below 0x80 (`STRING_STOP` stops at the
            // others), so the body is ASCII, which is valid UTF-8.
            let s = unsafe { std::str::from_utf8_unchecked(&src[body_start..i]) };
            return Ok(Token {
                tok: Tok::Str(Cow::Borrowed(s)),
                line,
                col,
            });
        }
        // Fast path: no escapes and no newlines, the text checked as UTF-8.
        while i < src.len() {
            match src[i] {
                b'"' => {
                    self.pos = i + 1;
                    let s = text(&src[body_start..i]);
                    return Ok(Token {
                        tok: Tok::Str(s),
                        line,
                        col,
                    });
                }
                b'\\' | b'\n' => break,
                _ => i += 1,
            }
        }
        let mut out: Vec<u8> = src[body_start..i.min(src.len())].to_vec();
        while i < src.len() {
            let c = src[i];
            match c {
                b'"' => {
                    self.pos = i + 1;
                    let s = String::from_utf8_lossy(&out).into_owned();
                    return Ok(Token {
                        tok: Tok::Str(Cow::Owned(s)),
                        line,
                        col,
                    });
                }
                b'\n' => {
                    out.push(b'\n');
                    i += 1;
                    self.newline(i);
                }
                b'\\' => {
                    let Some(&e) = src.get(i + 1) else { break };
                    i += 2;
                    match e {
                        b'n' => out.push(b'\n'),
                        b't' => out.push(b'\t'),
                        b'r' => out.push(b'\r'),
                        b'b' => out.push(8),
                        b'f' => out.push(12),
                        b'\n' => self.newline(i),
                        b'\r' if src.get(i) == Some(&b'\n') => {
                            i += 1;
                            self.newline(i);
                        }
                        b'0'..=b'7' => {
                            let mut v = (e - b'0') as u32;
                            let mut n = 1;
                            while n < 3 && matches!(src.get(i), Some(b'0'..=b'7')) {
                                v = v * 8 + (src[i] - b'0') as u32;
                                i += 1;
                                n += 1;
                            }
                            out.push((v & 0xff) as u8);
                        }
                        other => out.push(other),
                    }
                }
                _ => {
                    out.push(c);
                    i += 1;
                }
            }
        }
        self.pos = src.len();
        Err(self.err(line, col, "unterminated string".into(), false))
    }
}

/// The name a request definition binds, checked to be one the ASCII form could spell. The
/// token must borrow from the input; a name that does not (written with escapes) is taken
/// from the request table.
fn request_name<'a>(name: Cow<'a, str>) -> Result<&'a str, String> {
    let b = name.as_bytes();
    let word = b
        .first()
        .is_some_and(|c| c.is_ascii_alphabetic() || *c == b'_')
        && b.iter().all(|c| c.is_ascii_alphanumeric() || *c == b'_');
    if !word {
        return Err(format!("\"{}\" is not a request name", name.escape_debug()));
    }
    match name {
        Cow::Borrowed(s) => Ok(s),
        Cow::Owned(s) => Kind::lookup(&s)
            .map(Kind::name)
            .ok_or_else(|| format!("unknown request `{s}` (written with escapes)")),
    }
}

fn memchr(needle: u8, hay: &[u8]) -> Option<usize> {
    hay.iter().position(|&b| b == needle)
}

/// A string's bytes as text, borrowed when they are UTF-8 (as RIB's names and paths are);
/// any other bytes are replaced. `from_utf8` checks ASCII a word at a time, where the
/// lossy decoder goes a chunk at a time even through valid text.
fn text(bytes: &[u8]) -> Cow<'_, str> {
    match std::str::from_utf8(bytes) {
        Ok(t) => Cow::Borrowed(t),
        Err(_) => String::from_utf8_lossy(bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok<'_>> {
        let mut lx = Lexer::new(s.as_bytes());
        let mut out = vec![];
        loop {
            let t = lx.next_token().unwrap();
            if t.tok == Tok::Eof {
                return out;
            }
            out.push(t.tok);
        }
    }

    #[test]
    fn strings_that_are_not_utf8_have_their_bad_bytes_replaced() {
        let mut lx = Lexer::new(b"\"a\xffb\" \"ok\"");
        let first = lx.next_token().unwrap().tok;
        assert_eq!(first, Tok::Str(Cow::Owned("a\u{fffd}b".into())));
        // Valid text is borrowed from the input, not copied.
        assert!(matches!(
            lx.next_token().unwrap().tok,
            Tok::Str(Cow::Borrowed("ok"))
        ));
    }

    #[test]
    fn reply_ends_are_found_by_the_lexer_not_by_a_byte_scan() {
        assert_eq!(reply_end(b"Sphere 1 -1 1 360\n\xff"), Ok(Some(19)));
        assert_eq!(
            reply_end(b"Sphere 1 -1 1 360\n# end \xff\nleft"),
            Ok(Some(25))
        );
        // A 0xff inside a string is text; the reply goes on.
        assert_eq!(
            reply_end(b"Attribute \"identifier\" \"name\" \"a\xffb\"\n"),
            Ok(None)
        );
        assert_eq!(
            reply_end(b"Attribute \"identifier\" \"name\" \"a\xffb\"\n\xff"),
            Ok(Some(37))
        );
        // Incomplete: a string still open at the end of what has arrived.
        assert_eq!(reply_end(b"Sphere 1 -1 1 360 \"abc \xff"), Ok(None));
        assert_eq!(reply_end(b""), Ok(None));
    }

    /// What makes `Tok::Name` without validation sound: identifiers are ASCII.
    #[test]
    fn identifier_bytes_are_ascii() {
        for b in 0..=255u8 {
            assert_eq!(
                IDENT[b as usize],
                b.is_ascii_alphanumeric() || b == b'_',
                "{b}"
            );
            assert!(!IDENT[b as usize] || b.is_ascii(), "{b}");
        }
    }

    #[test]
    fn overflow_is_an_error() {
        let mut lx = Lexer::new(b"Sphere 1e999");
        lx.next_token().unwrap();
        let e = lx.next_token().unwrap_err();
        assert!(e.message.contains("infinity"), "{}", e.message);
        assert_eq!((e.line, e.col), (1, 8));
    }

    #[test]
    fn strings_with_escapes_and_newlines() {
        let t = toks(
            r#""a\n\t\\\"\101" "x
y" "long\
line""#,
        );
        assert_eq!(
            t,
            vec![
                Tok::Str("a\n\t\\\"A".into()),
                Tok::Str("x\ny".into()),
                Tok::Str("longline".into())
            ]
        );
    }

    /// Each way out of the ASCII fast path: an escape, a newline (counted), text that is
    /// not ASCII (checked, and kept when it is UTF-8), and a string cut short.
    #[test]
    fn strings_leave_the_ascii_path_where_they_must() {
        let src = "\"plain\" \"caf\u{e9} \u{263a}\" \"a\\\"b\" \"two\nlines\" Name";
        let mut lx = Lexer::new(src.as_bytes());
        let mut got = Vec::new();
        loop {
            let t = lx.next_token().unwrap();
            if t.tok == Tok::Eof {
                break;
            }
            got.push((t.tok, t.line));
        }
        assert_eq!(
            got,
            vec![
                (Tok::Str("plain".into()), 1),
                (Tok::Str("caf\u{e9} \u{263a}".into()), 1),
                (Tok::Str("a\"b".into()), 1),
                (Tok::Str("two\nlines".into()), 1),
                (Tok::Name("Name".into()), 2),
            ]
        );
        assert!(matches!(
            Lexer::new(b"\"plain").next_token(),
            Err(LexError { .. })
        ));
        assert!(matches!(
            Lexer::new(b"\"caf\xe9").next_token(),
            Err(LexError { .. })
        ));
    }

    #[test]
    fn glued_tokens_and_comments() {
        let t = toks("Color[1 2 3]\"intensity\"# comment\n##RenderMan RIB\n]");
        assert_eq!(
            t,
            vec![
                Tok::Name("Color".into()),
                Tok::Open,
                Tok::Num(1.0, true),
                Tok::Num(2.0, true),
                Tok::Num(3.0, true),
                Tok::Close,
                Tok::Str("intensity".into()),
                Tok::Structure("RenderMan RIB"),
                Tok::Close,
            ]
        );
    }

    #[test]
    fn locations_count_lines_and_columns() {
        let mut lx = Lexer::new(b"A\n  B \"x\ny\" C");
        let a = lx.next_token().unwrap();
        let b = lx.next_token().unwrap();
        let s = lx.next_token().unwrap();
        let c = lx.next_token().unwrap();
        assert_eq!((a.line, a.col), (1, 1));
        assert_eq!((b.line, b.col), (2, 3));
        assert_eq!((s.line, s.col), (2, 5));
        assert_eq!((c.line, c.col), (3, 4));
    }

    #[test]
    fn unterminated_string_reported_where_it_opens() {
        let mut lx = Lexer::new(b"Surface\n  \"matte");
        lx.next_token().unwrap();
        let e = lx.next_token().unwrap_err();
        assert_eq!((e.line, e.col), (2, 3));
        assert!(e.message.contains("unterminated"));
        assert_eq!(lx.next_token().unwrap().tok, Tok::Eof);
    }

    #[test]
    fn reply_end_bare_and_in_comment() {
        let mut lx = Lexer::framed(b"Sphere 1 -1 1 360 \xff Rest");
        for _ in 0..5 {
            lx.next_token().unwrap();
        }
        assert_eq!(lx.next_token().unwrap().tok, Tok::ReplyEnd);
        let mut lx = Lexer::framed(b"Sphere #\xff\nRest");
        lx.next_token().unwrap();
        assert_eq!(lx.next_token().unwrap().tok, Tok::ReplyEnd);
        // Inside a string the byte is data, not a frame end.
        let mut lx = Lexer::framed(b"\"a\xffb\"");
        assert!(matches!(lx.next_token().unwrap().tok, Tok::Str(_)));
    }

    fn all(lx: &mut Lexer<'_>) -> Vec<Result<Tok<'static>, String>> {
        let mut out = vec![];
        for _ in 0..1000 {
            match lx.next_token() {
                Ok(Token { tok: Tok::Eof, .. }) => return out,
                Ok(t) => out.push(Ok(owned(t.tok))),
                Err(e) => out.push(Err(e.message)),
            }
        }
        panic!("the lexer did not reach the end");
    }

    fn owned(t: Tok<'_>) -> Tok<'static> {
        match t {
            Tok::Name(n) => Tok::Name(Cow::Borrowed(Kind::lookup(&n).map_or("?", Kind::name))),
            Tok::Str(s) => Tok::Str(Cow::Owned(s.into_owned())),
            Tok::Num(v, i) => Tok::Num(v, i),
            Tok::Open => Tok::Open,
            Tok::Close => Tok::Close,
            Tok::Structure(_) => Tok::Structure(""),
            Tok::ReplyEnd => Tok::ReplyEnd,
            Tok::Eof => Tok::Eof,
        }
    }

    #[test]
    fn binary_tokens_mix_with_ascii() {
        // version 3.03 in ASCII, then a defined Sphere with binary arguments.
        let mut src = b"version 3.03\n\xcc\x05\x96Sphere\xa6\x05".to_vec();
        src.extend([0o200, 1, 0o200, 0xff, 0o244, 0x3f, 0x80, 0, 0]);
        src.extend(b" 360 ");
        let mut lx = Lexer::new(&src);
        assert_eq!(
            all(&mut lx),
            vec![
                Ok(Tok::Name("version".into())),
                Ok(Tok::Num(3.03, false)),
                Ok(Tok::Name("Sphere".into())),
                Ok(Tok::Num(1.0, true)),
                Ok(Tok::Num(-1.0, true)),
                Ok(Tok::Num(1.0, false)),
                Ok(Tok::Num(360.0, true)),
            ]
        );
    }

    #[test]
    fn float_arrays_open_list_and_close() {
        let src = [0o310, 2, 0x3f, 0x80, 0, 0, 0xc0, 0, 0, 0, b']'];
        let mut lx = Lexer::new(&src);
        let toks: Vec<_> = std::iter::from_fn(|| {
            let t = lx.next_token().unwrap();
            (t.tok != Tok::Eof).then_some((t.tok, t.col))
        })
        .collect();
        assert_eq!(
            toks,
            vec![
                (Tok::Open, 1),
                (Tok::Num(1.0, false), 3),
                (Tok::Num(-2.0, false), 7),
                (Tok::Close, 11),
                (Tok::Close, 11),
            ]
        );
    }

    #[test]
    fn an_undefined_request_skips_to_the_next_request() {
        let src = b"\xa6\x09 1 2 [3 4] \xc8\x01\x3f\x80\x00\x00 \"s\" WorldEnd";
        let mut lx = Lexer::new(src);
        let got = all(&mut lx);
        assert_eq!(got.len(), 2, "{got:?}");
        assert!(got[0].as_ref().unwrap_err().contains("request code 9"));
        assert_eq!(got[1], Ok(Tok::Name("WorldEnd".into())));
    }

    #[test]
    fn binary_payload_bytes_are_not_lines() {
        // The short string holds a newline byte; the next token is on the same line.
        let mut lx = Lexer::new(b"\n\x92a\nB");
        let s = lx.next_token().unwrap();
        let b = lx.next_token().unwrap();
        assert_eq!((s.line, s.col), (2, 1));
        assert_eq!(s.tok, Tok::Str("a\n".into()));
        assert_eq!((b.line, b.col, b.tok), (2, 4, Tok::Name("B".into())));
    }

    #[test]
    fn cut_short_values_are_fatal_but_incomplete_replies_wait() {
        let mut lx = Lexer::new(b"A \x83\x01\x02");
        lx.next_token().unwrap();
        let e = lx.next_token().unwrap_err();
        assert!(e.fatal && e.cut_short, "{e:?}");
        assert_eq!((e.line, e.col), (1, 3));
        assert!(e.message.contains("at byte 2"), "{}", e.message);
        assert_eq!(lx.next_token().unwrap().tok, Tok::Eof);
        // In a reply still arriving, a 0377 inside an unfinished value is not its end.
        assert_eq!(reply_end(b"Sphere \x83\x01\xff"), Ok(None));
        // A 0377 inside a finished value is data; the bare one after it ends the reply.
        assert_eq!(reply_end(b"Sphere \x80\xff\xff"), Ok(Some(10)));
    }

    #[test]
    fn reserved_codes_are_fatal() {
        let mut lx = Lexer::new(b"version 3.03\n\xe0\x01");
        lx.next_token().unwrap();
        lx.next_token().unwrap();
        let e = lx.next_token().unwrap_err();
        assert!(e.fatal && !e.cut_short && e.message.contains("reserved"));
        assert_eq!((e.line, e.col), (2, 1));
        assert_eq!(lx.next_token().unwrap().tok, Tok::Eof);
        assert!(reply_end(b"Sphere \xe0\xff").is_err());
    }
}
