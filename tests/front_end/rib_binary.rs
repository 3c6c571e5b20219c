//! Binary RIB (RISpec 3.2 Appendix C.2). Each code is hand-encoded here from the appendix's
//! description and must give the tokens its ASCII form gives; each malformed encoding is a
//! located error; random bytes never panic or hang; the binary external scenes parse to the
//! requests of their ASCII twins and render.

use proptest::prelude::*;
use streak::internals::rib::lexer::{Lexer, Tok, reply_end};
use streak::rib::{Kind, record};

// ---------------------------------------------------------------------------------------
// An encoder written from the appendix, independent of the decoder under test.

/// 0200 + w: a signed integer in the fewest bytes that hold it.
fn int(v: i32) -> Vec<u8> {
    let w = (1..=4)
        .find(|&n| {
            let bits = 8 * n;
            let lo = -(1i64 << (bits - 1));
            let hi = (1i64 << (bits - 1)) - 1;
            (lo..=hi).contains(&(v as i64))
        })
        .unwrap();
    let mut out = vec![0o200 + (w as u8 - 1)];
    out.extend(&v.to_be_bytes()[4 - w..]);
    out
}

/// 0200 + 4d + w: the `bytes` (w + 1 of them, two's complement) with the last `d` after
/// the point.
fn fixed(d: u8, bytes: &[u8]) -> Vec<u8> {
    let mut out = vec![0o200 + 4 * d + (bytes.len() as u8 - 1)];
    out.extend(bytes);
    out
}

/// 0220 + w for short strings, else 0240 + l with an `l + 1`-byte length.
fn string(s: &[u8], l: usize) -> Vec<u8> {
    if s.len() < 16 && l == usize::MAX {
        let mut out = vec![0o220 + s.len() as u8];
        out.extend(s);
        return out;
    }
    let mut out = vec![0o240 + l as u8];
    out.extend(&(s.len() as u32).to_be_bytes()[3 - l..]);
    out.extend(s);
    out
}

fn short(s: &str) -> Vec<u8> {
    string(s.as_bytes(), usize::MAX)
}

fn single(v: f32) -> Vec<u8> {
    let mut out = vec![0o244];
    out.extend(v.to_be_bytes());
    out
}

fn double(v: f64) -> Vec<u8> {
    let mut out = vec![0o245];
    out.extend(v.to_be_bytes());
    out
}

/// 0310 + l: a float array with an `l + 1`-byte count.
fn floats(l: usize, vs: &[f32]) -> Vec<u8> {
    let mut out = vec![0o310 + l as u8];
    out.extend(&(vs.len() as u32).to_be_bytes()[3 - l..]);
    for v in vs {
        out.extend(v.to_be_bytes());
    }
    out
}

fn define_request(code: u8, name: &str) -> Vec<u8> {
    let mut out = vec![0o314, code];
    out.extend(short(name));
    out
}

fn request(code: u8) -> Vec<u8> {
    vec![0o246, code]
}

/// 0315 + w: string token `t` in `w + 1` bytes, then the string.
fn define_string(w: usize, t: u16, s: &[u8]) -> Vec<u8> {
    let mut out = vec![0o315 + w as u8];
    out.extend(&t.to_be_bytes()[1 - w..]);
    out.extend(s);
    out
}

fn use_string(w: usize, t: u16) -> Vec<u8> {
    let mut out = vec![0o317 + w as u8];
    out.extend(&t.to_be_bytes()[1 - w..]);
    out
}

fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

// ---------------------------------------------------------------------------------------

/// A token without its position, owning its text.
#[derive(Debug, PartialEq)]
enum T {
    Name(String),
    Num(f64, bool),
    Str(String),
    Open,
    Close,
    Structure(String),
    ReplyEnd,
}

/// The tokens of `src`, or the first error's message.
fn tokens(src: &[u8], framed: bool) -> Result<Vec<T>, String> {
    let mut lx = if framed {
        Lexer::framed(src)
    } else {
        Lexer::new(src)
    };
    let mut out = Vec::new();
    loop {
        let t = lx.next_token().map_err(|e| e.message)?;
        out.push(match t.tok {
            Tok::Eof => return Ok(out),
            Tok::Name(n) => T::Name(n.to_string()),
            Tok::Str(s) => T::Str(s.into_owned()),
            Tok::Num(v, i) => T::Num(v, i),
            Tok::Open => T::Open,
            Tok::Close => T::Close,
            Tok::Structure(s) => T::Structure(s.to_string()),
            Tok::ReplyEnd => T::ReplyEnd,
        });
    }
}

fn same_tokens(binary: &[u8], ascii: &str) {
    let b = tokens(binary, false);
    let a = tokens(ascii.as_bytes(), false);
    assert!(a.is_ok(), "{ascii:?}: {a:?}");
    assert_eq!(b, a, "binary {binary:x?} against {ascii:?}");
}

#[test]
fn integers_match_their_ascii_form() {
    for v in [
        0,
        1,
        -1,
        127,
        -128,
        128,
        -129,
        32767,
        -32768,
        40000,
        -8_388_608,
        8_388_608,
        i32::MAX,
        i32::MIN,
    ] {
        same_tokens(&int(v), &v.to_string());
    }
}

#[test]
fn fixed_point_numbers_match_their_exact_decimal() {
    // Values over a power of 256 are exact in decimal, so the ASCII form is exact too.
    let cases: &[(u8, &[u8], &str)] = &[
        (1, &[0x01, 0x80], "1.5"),
        (1, &[0xff, 0x80], "-0.5"),
        (1, &[0x40], "0.25"),
        (2, &[0x03, 0x07, 0xae], "3.029998779296875"),
        (2, &[0x00, 0x01], "0.0000152587890625"),
        (3, &[0x01], "0.000000059604644775390625"),
        (3, &[0x01, 0x00, 0x00, 0x00], "1.0"),
        (3, &[0xff, 0x00, 0x00, 0x00], "-1.0"),
        (2, &[0x7f, 0xff, 0xff, 0xff], "32767.9999847412109375"),
    ];
    for &(d, bytes, ascii) in cases {
        same_tokens(&fixed(d, bytes), ascii);
    }
}

#[test]
fn strings_short_and_long_match_their_quoted_form() {
    same_tokens(&short(""), "\"\"");
    same_tokens(&short("matte"), "\"matte\"");
    same_tokens(&short("fifteen bytes.."), "\"fifteen bytes..\"");
    // No escapes in an encoded string: quotes, backslashes and newlines are plain bytes.
    same_tokens(&short("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
    let long = "x".repeat(300);
    for l in 0..4 {
        let s = "sixteen bytes..."; // sixteen: too long for the short form
        same_tokens(&string(s.as_bytes(), l), &format!("\"{s}\""));
    }
    for l in 1..4 {
        same_tokens(&string(long.as_bytes(), l), &format!("\"{long}\""));
    }
}

#[test]
fn ieee_values_match_their_exact_decimal() {
    same_tokens(&single(1.0), "1.0");
    same_tokens(&single(-2.5), "-2.5");
    // The single nearest 0.1 is exactly this decimal.
    same_tokens(&single(0.1), "0.100000001490116119384765625");
    same_tokens(&single(3.0e38), "300000000549775575777803994281145270272.0");
    same_tokens(&double(0.1), "0.1");
    same_tokens(&double(-1e300), "-1e300");
}

#[test]
fn float_arrays_match_their_bracketed_form() {
    same_tokens(&floats(0, &[]), "[]");
    for l in 0..4 {
        same_tokens(&floats(l, &[1.0, -2.5, 0.5]), "[1.0 -2.5 0.5]");
    }
    let many: Vec<f32> = (0..300).map(|i| i as f32 * 0.25).collect();
    let ascii = format!(
        "[{}]",
        many.iter()
            .map(|v| format!("{v:?}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    same_tokens(&floats(1, &many), &ascii);
}

#[test]
fn defined_requests_match_their_names() {
    let b = cat(&[
        &define_request(0, "WorldBegin"),
        &define_request(255, "Sphere"),
        &request(0),
        &request(255),
        &request(255),
        // A definition may use the ASCII string form, and a code may be redefined.
        &[0o314, 0],
        b" \"WorldEnd\"",
        &request(0),
    ]);
    same_tokens(&b, "WorldBegin Sphere Sphere WorldEnd");
}

#[test]
fn defined_strings_match_their_quoted_form() {
    let b = cat(&[
        &define_string(0, 7, &short("plastic")),
        &define_string(1, 0x1234, &string(b"a string of more than fifteen", 0)),
        &use_string(0, 7),
        &use_string(1, 0x1234),
        &use_string(1, 7),
        // Redefined in the ASCII form.
        &define_string(0, 7, b"\"matte\""),
        &use_string(0, 7),
    ]);
    same_tokens(
        &b,
        "\"plastic\" \"a string of more than fifteen\" \"plastic\" \"matte\"",
    );
}

#[test]
fn binary_and_ascii_mix_freely() {
    // The appendix's own example, encoded by hand: a request, then ASCII, then binary.
    let b = cat(&[
        b"version 3.03\n",
        &define_request(1, "Display"),
        &request(1),
        &short("test.25.pic"),
        b" \"file\" ",
        &define_string(0, 2, &short("rgba")),
        &use_string(0, 2),
        b"\nFormat ",
        &int(512),
        &int(307),
        b" 1 Clipping",
        &single(0.5),
        &double(10000.0),
        b"\nMotionBegin",
        &floats(0, &[0.0, 1.0]),
        b"\n",
        &define_request(9, "Sphere"),
        &request(9),
        &int(2),
        &fixed(1, &[0xff, 0x80]),
        b"1.95 175 \"Cs\"",
        &floats(0, &[1.0, 0.0, 0.0]),
    ]);
    let ascii = "version 3.03\nDisplay \"test.25.pic\" \"file\" \"rgba\"\nFormat 512 307 1\n\
                 Clipping 0.5 10000.0\nMotionBegin [0.0 1.0]\nSphere 2 -0.5 1.95 175 \"Cs\" [1. 0. 0.]";
    same_tokens(&b, ascii);
    // The parser sees the same requests.
    let (rb, db) = record(&b, "b.rib");
    let (ra, da) = record(ascii.as_bytes(), "a.rib");
    assert_eq!(
        (db.errors, da.errors),
        (0, 0),
        "{:?}",
        crate::common::errors(&db)
    );
    assert_eq!(rb.len(), 6);
    assert_eq!(rb, ra);
}

#[test]
fn the_reply_end_is_found_past_binary_values_holding_0377() {
    let b = cat(&[
        &define_request(3, "Sphere"),
        &request(3),
        &int(-1), // 0200 0377
        &single(f32::from_bits(0x3fff_ffff)),
        &short("\u{ff}"), // bytes 0303 0277
        &floats(0, &[f32::from_bits(0xc0ff_ff00)]),
        &[0xff],
        b"Rest",
    ]);
    let end = reply_end(&b).unwrap().unwrap();
    assert_eq!(end, b.len() - 4);
    let toks = tokens(&b, true).unwrap();
    assert_eq!(toks.last(), Some(&T::Name("Rest".into())));
    assert_eq!(toks.iter().filter(|t| **t == T::ReplyEnd).count(), 1);
}

// ---------------------------------------------------------------------------------------
// Every malformed encoding is a located error.

/// The error messages from parsing `src` as `t.rib`.
fn errors_of(src: &[u8]) -> Vec<String> {
    let (_, d) = record(src, "t.rib");
    crate::common::errors(&d)
}

fn assert_one_error(src: &[u8], at: &str, needle: &str) {
    let e = errors_of(src);
    assert_eq!(e.len(), 1, "{src:x?}: {e:?}");
    assert_first_error(src, at, needle);
}

/// The first error is `needle` at `at` (what the parser makes of the tokens after it may
/// add more).
fn assert_first_error(src: &[u8], at: &str, needle: &str) {
    let e = errors_of(src);
    assert!(
        e.first()
            .is_some_and(|m| m.starts_with(&format!("t.rib:{at}: error: ")) && m.contains(needle)),
        "expected {needle:?} at {at}: {e:?}"
    );
}

#[test]
fn values_cut_short_are_located_errors() {
    // Each code with one byte too few, at line 2, column 7 (byte 17).
    let cuts: &[(&[u8], &str)] = &[
        (&int(70000), "encoded integer"),
        (&fixed(2, &[1, 2, 3]), "fixed-point"),
        (&short("abc"), "short string"),
        (&string(b"sixteen bytes...", 1), "encoded string"),
        (&single(1.0), "single-precision"),
        (&double(1.0), "double-precision"),
        (&request(1), "encoded request"),
        (&floats(0, &[1.0, 2.0]), "float array"),
        (&define_request(1, "Sphere")[..2], "request definition"),
        (&define_string(1, 300, b"")[..3], "string definition"),
        (&use_string(1, 300), "defined string reference"),
    ];
    for (whole, what) in cuts {
        let src = cat(&[b"WorldBegin\nColor ", &whole[..whole.len() - 1]]);
        assert_one_error(&src, "2:7", what);
        assert_one_error(&src, "2:7", "at byte 17) is cut short");
    }
    // A long string's length field itself cut short.
    assert_one_error(&[0o243, 0, 0], "1:1", "cut short");
    // A string after a definition, cut short.
    assert_one_error(
        &cat(&[&[0o314, 2], &short("Sphere")[..3]]),
        "1:3",
        "cut short",
    );
}

#[test]
fn reserved_codes_are_located_errors_that_end_the_stream() {
    for code in (0o247..=0o307).chain(0o321..=0o376) {
        let src = cat(&[b"WorldBegin\n  ", &[code, 0x80, 1], b"\nWorldEnd"]);
        let (reqs, d) = record(&src, "t.rib");
        let e = crate::common::errors(&d);
        assert_eq!(e.len(), 1, "{e:?}");
        assert!(
            e[0].starts_with(&format!("t.rib:2:3: error: byte 0{code:o} (at byte 13)"))
                && e[0].contains("reserved"),
            "{e:?}"
        );
        // Nothing past a code of unknown length is read.
        assert_eq!(reqs.len(), 1);
    }
}

#[test]
fn an_undefined_request_is_an_error_and_its_arguments_are_skipped() {
    let src = cat(&[
        b"WorldBegin\n",
        &request(4),
        &int(1),
        &floats(0, &[1.0, 2.0]),
        &short("x"),
        b" [1 2]\nWorldEnd\n",
    ]);
    let (reqs, d) = record(&src, "t.rib");
    let e = crate::common::errors(&d);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].starts_with("t.rib:2:1: error: request code 4 (0246 at byte 11) was never defined"),
        "{e:?}"
    );
    let kinds: Vec<Kind> = reqs.iter().map(|r| r.kind).collect();
    assert_eq!(kinds, vec![Kind::WorldBegin, Kind::WorldEnd]);
}

#[test]
fn an_undefined_string_is_an_error() {
    let src = cat(&[b"Surface ", &use_string(1, 513)]);
    let e = errors_of(&src);
    assert!(
        e[0].starts_with("t.rib:1:9: error: string token 513 (0320 at byte 8) was never defined"),
        "{e:?}"
    );
    // As the operand of a definition too.
    let src = cat(&[&[0o315, 1], &use_string(0, 9)]);
    assert_one_error(&src, "1:3", "string token 9");
}

#[test]
fn definitions_need_a_string_naming_a_request() {
    assert_first_error(
        &cat(&[&[0o314, 1], &int(5)]),
        "1:1",
        "request definition (code at byte 0) is not followed by a string",
    );
    assert_first_error(
        &cat(&[&[0o316, 0, 1], b"Sphere"]),
        "1:1",
        "string definition (code at byte 0) is not followed by a string",
    );
    assert_one_error(
        &define_request(1, "two words"),
        "1:1",
        "\"two words\" is not a request name",
    );
    assert_one_error(&define_request(1, ""), "1:1", "is not a request name");
    // A name that does not borrow from the input must be a known request.
    assert_one_error(
        &cat(&[&[0o314, 1], b"\"Fo\\157\""]),
        "1:1",
        "unknown request `Foo`",
    );
    let (reqs, d) = record(&cat(&[&[0o314, 1], b"\"Wor\\154dEnd\"", &request(1)]), "t");
    assert_eq!(d.errors, 0);
    assert_eq!(reqs[0].kind, Kind::WorldEnd);
    // A request defined under a name Streak does not know is unknown where it is used.
    let e = errors_of(&cat(&[
        &define_request(2, "Frobnicate"),
        &request(2),
        &int(1),
    ]));
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].contains("unknown request `Frobnicate`"), "{e:?}");
}

#[test]
fn non_finite_ieee_values_are_errors() {
    for bytes in [
        single(f32::INFINITY),
        single(f32::NAN),
        double(f64::NEG_INFINITY),
        floats(0, &[1.0, f32::NAN]),
    ] {
        let src = cat(&[b"Color ", &bytes]);
        // The single of an array is located at its own bytes.
        let col = if bytes[0] == 0o310 { "13" } else { "7" };
        assert_first_error(&src, &format!("1:{col}"), "not a finite number");
    }
}

#[test]
fn a_reply_end_byte_in_a_file_is_an_error() {
    assert_one_error(
        b"WorldBegin \xff\nWorldEnd",
        "1:12",
        "ends a RunProgram reply",
    );
    let (reqs, _) = record(b"WorldBegin \xff\nWorldEnd", "t.rib");
    assert_eq!(reqs.len(), 2, "the stream goes on past it");
}

// ---------------------------------------------------------------------------------------
// Robustness.

/// Lexes `bytes` to the end both ways, checking that each call moves on.
fn lex_to_the_end(bytes: &[u8]) {
    for framed in [false, true] {
        let mut lx = if framed {
            Lexer::framed(bytes)
        } else {
            Lexer::new(bytes)
        };
        // Each token or error uses at least one byte, except the `]` of an encoded array
        // and the end itself.
        let mut calls = 0;
        loop {
            calls += 1;
            assert!(calls <= 2 * bytes.len() + 2, "the lexer does not move on");
            match lx.next_token() {
                Ok(t) if t.tok == Tok::Eof => break,
                Ok(t) if t.tok == Tok::ReplyEnd && framed => {}
                Ok(_) => {}
                Err(e) if e.fatal => {
                    assert_eq!(lx.next_token().map(|t| t.tok), Ok(Tok::Eof));
                    break;
                }
                Err(_) => {}
            }
            assert!(lx.offset() <= bytes.len());
        }
    }
    let _ = reply_end(bytes);
    let _ = record(bytes, "fuzz.rib");
}

fn binary_heavy_bytes() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(
        prop_oneof![
            4 => 0o200u8..=0o377,
            2 => any::<u8>(),
            1 => Just(b'"'),
            1 => Just(b' '),
        ],
        0..400,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_binary_bytes_never_panic(bytes in binary_heavy_bytes()) {
        lex_to_the_end(&bytes);
    }

    /// A binary scene with bytes changed, removed or cut off.
    #[test]
    fn mutated_binary_scenes_never_panic(seed in any::<u64>(), edits in 1usize..8) {
        let mut b = hand_scene();
        let mut x = seed | 1;
        for _ in 0..edits {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            let pos = (x as usize) % b.len();
            match x % 3 {
                0 => { b.remove(pos); }
                1 => b[pos] = (x >> 16) as u8,
                _ => b.truncate(pos),
            }
            if b.is_empty() {
                break;
            }
        }
        lex_to_the_end(&b);
    }
}

/// A small binary scene that uses every kind of code.
fn hand_scene() -> Vec<u8> {
    cat(&[
        &define_request(0, "WorldBegin"),
        &define_request(1, "Sphere"),
        &define_string(0, 1, &string(b"a long surface name", 0)),
        &request(0),
        b"Surface ",
        &use_string(0, 1),
        &request(1),
        &int(1),
        &fixed(1, &[0xff, 0]),
        &single(1.0),
        &double(360.0),
        &short("Cs"),
        &floats(0, &[1.0, 0.5, 0.25]),
        b"\nWorldEnd\n",
    ])
}

#[test]
fn streak_cat_prints_binary_as_ascii_that_parses_back() {
    let src = hand_scene();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.rib"), &src).unwrap();
    let o = crate::common::streak(&["cat", "s.rib"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.iter().all(|&b| b < 0o200), "the output is ASCII");
    let (a, da) = record(&src, "s.rib");
    let (b, db) = record(&o.stdout, "out.rib");
    assert_eq!((da.errors, db.errors), (0, 0));
    assert_eq!(a.len(), 4);
    assert_eq!(a, b);
}
