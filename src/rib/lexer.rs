//! ASCII RIB tokenizer (RISpec 3.2 Appendix C). Works on a byte slice held in memory and
//! hands out borrowed tokens, each with its line and column.

use std::borrow::Cow;

#[derive(Clone, Debug, PartialEq)]
pub enum Tok<'a> {
    /// A bare identifier: a request name, or something misplaced.
    Name(&'a str),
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
    /// True when nothing more can be read from this stream (binary RIB, for example).
    pub fatal: bool,
}

pub struct Lexer<'a> {
    src: &'a [u8],
    pos: usize,
    line: u32,
    line_start: usize,
    /// In a RunProgram reply, `\377` ends the stream.
    framed: bool,
}

/// Where a RunProgram reply read so far ends: the offset just past its `\377` frame end as
/// the lexer sees it (bare, or inside a comment, but not inside a string), or None when the
/// reply is not complete yet. A fatal lexer error (binary RIB) is returned, since no frame
/// end can be found past it.
pub fn reply_end(buf: &[u8]) -> Result<Option<usize>, LexError> {
    let mut lx = Lexer::framed(buf);
    loop {
        match lx.next_token() {
            Ok(Token {
                tok: Tok::ReplyEnd, ..
            }) => return Ok(Some(lx.offset())),
            Ok(Token { tok: Tok::Eof, .. }) => return Ok(None),
            Ok(_) => {}
            Err(e) if e.fatal => return Err(e),
            Err(_) => {}
        }
    }
}

/// Exact powers of ten representable in f64 (Clinger's fast path).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

impl<'a> Lexer<'a> {
    pub fn new(src: &'a [u8]) -> Self {
        Lexer {
            src,
            pos: 0,
            line: 1,
            line_start: 0,
            framed: false,
        }
    }

    /// A lexer for a RunProgram reply, where `\377` ends the stream.
    pub fn framed(src: &'a [u8]) -> Self {
        Lexer {
            framed: true,
            ..Lexer::new(src)
        }
    }

    /// Byte offset of the next unread byte.
    pub fn offset(&self) -> usize {
        self.pos
    }

    fn col_at(&self, pos: usize) -> u32 {
        (pos - self.line_start + 1) as u32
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
        }
    }

    pub fn next_token(&mut self) -> Result<Token<'a>, LexError> {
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
                        .position(|b| !(b.is_ascii_alphanumeric() || *b == b'_'))
                        .unwrap_or(src.len() - start);
                    self.pos += len;
                    // Identifiers are pure ASCII, so this cannot fail.
                    let name = std::str::from_utf8(&src[start..start + len]).unwrap_or("");
                    return tok(Tok::Name(name));
                }
                0xff if self.framed => {
                    self.pos += 1;
                    return tok(Tok::ReplyEnd);
                }
                0x80..=0xff => {
                    self.pos = src.len();
                    return Err(self.err(
                        line,
                        col,
                        format!("binary RIB is not supported (byte 0x{c:02x}); convert the file to ASCII RIB"),
                        true,
                    ));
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

    fn string(&mut self, line: u32, col: u32) -> Result<Token<'a>, LexError> {
        let src = self.src;
        let body_start = self.pos + 1;
        // Fast path: no escapes and no newlines.
        let mut i = body_start;
        while i < src.len() {
            match src[i] {
                b'"' => {
                    self.pos = i + 1;
                    let s = String::from_utf8_lossy(&src[body_start..i]);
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

fn memchr(needle: u8, hay: &[u8]) -> Option<usize> {
    hay.iter().position(|&b| b == needle)
}

/// Parses a RIB number at the start of `s`. Returns the value, whether it is an integer, and
/// the number of bytes used; `None` if `s` does not start with a number.
pub fn parse_number(s: &[u8]) -> Option<(f64, bool, usize)> {
    let mut i = 0;
    let neg = match s.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mant: u64 = 0;
    let mut digits = 0usize;
    let mut significant = 0usize;
    let mut frac_digits = 0i64;
    let mut dropped = false;
    let mut is_int = true;
    while let Some(&c) = s.get(i) {
        if c.is_ascii_digit() {
            accumulate(
                &mut mant,
                &mut significant,
                &mut dropped,
                c,
                false,
                &mut frac_digits,
            );
            digits += 1;
            i += 1;
        } else {
            break;
        }
    }
    if s.get(i) == Some(&b'.') {
        is_int = false;
        i += 1;
        while let Some(&c) = s.get(i) {
            if c.is_ascii_digit() {
                accumulate(
                    &mut mant,
                    &mut significant,
                    &mut dropped,
                    c,
                    true,
                    &mut frac_digits,
                );
                digits += 1;
                i += 1;
            } else {
                break;
            }
        }
    }
    if digits == 0 {
        return None;
    }
    let mut exp: i64 = 0;
    if let Some(b'e' | b'E') = s.get(i) {
        let mut j = i + 1;
        let eneg = match s.get(j) {
            Some(b'-') => {
                j += 1;
                true
            }
            Some(b'+') => {
                j += 1;
                false
            }
            _ => false,
        };
        let estart = j;
        while let Some(&c) = s.get(j) {
            if c.is_ascii_digit() {
                exp = (exp * 10 + (c - b'0') as i64).min(100_000);
                j += 1;
            } else {
                break;
            }
        }
        if j > estart {
            is_int = false;
            i = j;
            if eneg {
                exp = -exp;
            }
        }
    }
    let e10 = exp - frac_digits;
    let v = if !dropped && mant <= (1u64 << 53) && (-22..=22).contains(&e10) {
        let m = mant as f64;
        if e10 >= 0 {
            m * POW10[e10 as usize]
        } else {
            m / POW10[(-e10) as usize]
        }
    } else {
        // Rare: long mantissas or large exponents. The standard parser is exact.
        let text = std::str::from_utf8(&s[usize::from(neg || s[0] == b'+')..i]).ok()?;
        text.parse::<f64>().ok()?
    };
    Some((if neg { -v } else { v }, is_int, i))
}

fn accumulate(
    mant: &mut u64,
    significant: &mut usize,
    dropped: &mut bool,
    c: u8,
    fractional: bool,
    frac_digits: &mut i64,
) {
    if *significant < 19 {
        *mant = *mant * 10 + (c - b'0') as u64;
        if *mant > 0 {
            *significant += 1;
        }
        if fractional {
            *frac_digits += 1;
        }
    } else {
        *dropped = true;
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

    #[test]
    fn numbers_in_every_form() {
        let cases: &[(&str, f64, bool)] = &[
            ("1", 1.0, true),
            ("-2.", -2.0, false),
            (".5", 0.5, false),
            ("1e-3", 1e-3, false),
            ("-42E+10", -42e10, false),
            ("0.E1", 0.0, false),
            ("1.1E23", 1.1e23, false),
            ("+7", 7.0, true),
            ("-2.14846e-007", -2.14846e-7, false),
            ("0.80000000000000004", 0.8, false),
            ("123456789012345678901234", 123456789012345678901234.0, true),
            ("1.33667E-008", 1.33667e-8, false),
        ];
        for &(text, v, int) in cases {
            let (got, is_int, len) = parse_number(text.as_bytes()).unwrap();
            assert_eq!(got, v, "{text}");
            assert_eq!(is_int, int, "{text}");
            assert_eq!(len, text.len(), "{text}");
        }
        assert!(parse_number(b"-").is_none());
        assert!(parse_number(b".").is_none());
    }

    #[test]
    fn fast_path_matches_std_parse() {
        let mut x: u64 = 0x1234_5678_9abc_def0;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mant = x % 100_000_000;
            let e = (x >> 40) % 30;
            let text = format!("{}.{:0>width$}e-{}", mant / 1000, mant % 1000, e, width = 3);
            let (v, _, _) = parse_number(text.as_bytes()).unwrap();
            assert_eq!(v, text.parse::<f64>().unwrap(), "{text}");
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

    #[test]
    fn glued_tokens_and_comments() {
        let t = toks("Color[1 2 3]\"intensity\"# comment\n##RenderMan RIB\n]");
        assert_eq!(
            t,
            vec![
                Tok::Name("Color"),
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

    #[test]
    fn binary_rib_is_a_clean_fatal_error() {
        let mut lx = Lexer::new(b"version 3.03\n\x8a\x01");
        lx.next_token().unwrap();
        lx.next_token().unwrap();
        let e = lx.next_token().unwrap_err();
        assert!(e.fatal && e.message.contains("binary RIB"));
        assert_eq!(lx.next_token().unwrap().tok, Tok::Eof);
    }
}
