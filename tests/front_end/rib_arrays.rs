//! Number arrays are read by a fast path (`Lexer::number_run`) that hands anything
//! unusual back to the tokenizer; these check that what it hands back is read, located
//! and reported exactly as before.

use streak::rib::record;

fn errors(src: &str) -> Vec<String> {
    let (_, d) = record(src.as_bytes(), "a.rib");
    d.items.iter().map(|x| x.to_string()).collect()
}

fn p_values(src: &str) -> Vec<f64> {
    let (reqs, d) = record(src.as_bytes(), "a.rib");
    assert_eq!(d.errors, 0, "{:?}", d.items);
    reqs[0].params.floats("P").expect("P").to_vec()
}

#[test]
fn lines_inside_arrays_are_counted() {
    let e = errors("Polygon \"P\" [0 0 0\n1 0 0\n1 1 0]\nBogus 1\n");
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].starts_with("a.rib:4:1: error"), "{e:?}");
}

#[test]
fn comments_and_odd_blanks_inside_arrays() {
    let v = p_values("Polygon \"P\" [0 0 0 # a comment ]\n\t1 0 0\r\n 1 1 0 ]\n");
    assert_eq!(v, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    let v = p_values("Polygon \"P\" [-1.5e2 +2 .25 3. 0 0 1 1 1]");
    assert_eq!(&v[..4], [-150.0, 2.0, 0.25, 3.0]);
}

#[test]
fn overflow_inside_an_array_is_located() {
    let e = errors("Polygon \"P\" [0 0 0\n 1 1e999 0 1 1 0]\n");
    assert!(
        e.iter()
            .any(|m| m.starts_with("a.rib:2:4: error") && m.contains("1e999")),
        "{e:?}"
    );
}

#[test]
fn strings_after_numbers_are_a_mixed_array() {
    let e = errors("Surface \"plastic\" \"Kd\" [1 \"a\"]\n");
    assert!(
        e.iter().any(|m| m.contains("mixes numbers and strings")),
        "{e:?}"
    );
}

#[test]
fn a_name_glued_to_a_number_ends_the_array() {
    let e = errors("Polygon \"P\" [0 0 0 1 0 0 1 1 0x]\n");
    assert!(
        e.iter()
            .any(|m| m.starts_with("a.rib:1:") && m.contains("unterminated")),
        "{e:?}"
    );
    let e = errors("Translate [1 2 3x]\n");
    assert!(!e.is_empty() && e[0].starts_with("a.rib:1:"), "{e:?}");
}

#[test]
fn an_array_left_open_at_the_end() {
    let e = errors("Polygon \"P\" [0 0 0 1 0 0");
    assert!(
        e.iter()
            .any(|m| m.starts_with("a.rib:1:13: error") && m.contains("unterminated")),
        "{e:?}"
    );
}
