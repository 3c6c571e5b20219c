//! Malformed shaders: each gives `file:line:col: error: message`, the source line and a
//! caret under the column.

use crate::helpers::*;
use streak::internals::sl::lex::Loader;

/// (source, line, column, part of the message).
const CATALOGUE: &[(&str, u32, u32, &str)] = &[
    ("surface t() {\n  Ci = q;\n}", 2, 8, "unknown variable `q`"),
    (
        "surface t() {\n  Ci = Cs + P;\n}",
        2,
        11,
        "`+` cannot combine color and point",
    ),
    (
        "surface t() {\n  Ci = Cs\n}",
        3,
        1,
        "expected `;`, found `}`",
    ),
    (
        "surface t() {\n  printf(\"abc);\n}",
        2,
        10,
        "unterminated string",
    ),
    (
        "surface t() {\n  Ci = 1;\n",
        3,
        1,
        "expected `}`, found end of file",
    ),
    ("#if 1\nsurface t() {}\n", 1, 1, "#if without #endif"),
    ("#else\nsurface t() {}\n", 1, 1, "#else without #if"),
    (
        "#pragma x\n#frobnicate\nsurface t() {}\n",
        2,
        2,
        "unknown preprocessor directive #frobnicate",
    ),
    (
        "#include \"missing.h\"\nsurface t() {}\n",
        1,
        10,
        "cannot find include file \"missing.h\"",
    ),
    (
        "float f(float x) { return f(x); }\nsurface t() { Ci = f(1); }",
        1,
        27,
        "calls itself",
    ),
    (
        "surface t() {\n  Ci = sqrt(1, 2, 3);\n}",
        2,
        8,
        "no form of `sqrt` takes (float, float, float)",
    ),
    (
        "surface t() {\n  Ci = frob(1);\n}",
        2,
        8,
        "unknown function `frob`",
    ),
    (
        "light l() {\n  illuminance(P) { Cl = 1; }\n}",
        2,
        3,
        "illuminance belongs in a surface shader",
    ),
    (
        "surface t() {\n  illuminate(P) { Ci = 1; }\n}",
        2,
        3,
        "illuminate belongs in a light shader",
    ),
    ("surface t() {\n  break;\n}", 2, 3, "`break` outside a loop"),
    (
        "void f() { return 1; }\nsurface t() { f(); }",
        1,
        19,
        "void function `f` returns a value",
    ),
    (
        "float f() { return; }\nsurface t() { Ci = f(); }",
        1,
        13,
        "`f` must return a value",
    ),
    (
        "surface t() {\n  float a[3];\n  Ci = a[3];\n}",
        3,
        10,
        "index 3 is outside `a` (length 3)",
    ),
    (
        "surface t() {\n  float x;\n  float x;\n}",
        3,
        9,
        "`x` is already declared in this scope",
    ),
    (
        "surface t() {\n  Ci = (1, 2);\n}",
        2,
        8,
        "a parenthesised list has 3",
    ),
    (
        "surface a() {}\nsurface b() {}\n",
        2,
        1,
        "a file holds one shader",
    ),
    (
        "float f(float x) { return x; }\n",
        1,
        1,
        "no shader in this file",
    ),
    (
        "#define F(a, b) a + b\nsurface t() { Ci = F(1); }",
        2,
        20,
        "macro `F` takes 2 arguments, given 1",
    ),
    (
        "surface t() {\n  Ci = 1 +;\n}",
        2,
        11,
        "expected an expression, found `;`",
    ),
    (
        "surface t() {\n  3 = Ci;\n}",
        2,
        3,
        "only a variable or an array element can be assigned to",
    ),
    (
        "surface t(float Kd;) {}",
        1,
        17,
        "shader parameter `Kd` needs a default value",
    ),
    (
        "surface t() {\n  Ci = color \"nowhere\" (1, 2, 3);\n}",
        2,
        8,
        "unknown colour space \"nowhere\"",
    ),
    (
        "surface t() {\n  vector v = P ^ Cs;\n}",
        2,
        16,
        "`^` cannot combine point and color",
    ),
    (
        "float f(float x) { x = 2; return x; }\nsurface t() { Ci = f(1); }",
        1,
        22,
        "not declared `output`",
    ),
    (
        "surface t() {\n  string s = \"a\";\n  if (u > .5) s = \"b\";\n}",
        3,
        17,
        "strings are uniform",
    ),
    (
        "surface t() {\n  Ci = 1;\n  /* never closed\n}",
        3,
        3,
        "unterminated comment",
    ),
    (
        "surface t() {\n  Ci = 1 @ 2;\n}",
        2,
        10,
        "unexpected character `@`",
    ),
    (
        "surface t() {\n  float c = s < Cs;\n}",
        2,
        15,
        "`<` cannot combine float and color",
    ),
    (
        "surface t() {\n  fresnel(I, N, 1.5, 0.2, 0.3);\n}",
        2,
        22,
        "is an output: give a variable",
    ),
];

#[test]
fn every_malformed_shader_gives_a_located_error() {
    for (src, line, col, msg) in CATALOGUE {
        let Some(e) = compile_error(src) else {
            panic!("no error for:\n{src}");
        };
        let first = e.lines().next().unwrap();
        let want = format!("test.sl:{line}:{col}: error: ");
        assert!(
            first.starts_with(&want) && first.contains(msg),
            "for:\n{src}\nwant {want}...{msg}\ngot:\n{e}"
        );
        // The source line and a caret under the column.
        let lines: Vec<&str> = e.lines().collect();
        let text_line = src.lines().nth(*line as usize - 1).unwrap_or("");
        if !text_line.is_empty() {
            assert_eq!(
                lines.get(1).map(|l| l.trim_start()),
                Some(text_line.trim_start()),
                "{e}"
            );
            let caret = lines[2];
            assert_eq!(caret.find('^'), Some(*col as usize), "caret of:\n{e}");
        }
    }
}

#[test]
fn errors_in_an_included_file_name_that_file() {
    let mut l = Loader::default();
    l.virtual_files
        .insert("lib.h".into(), "float f() {\n  return nope;\n}\n".into());
    let e = compile_error_with("#include \"lib.h\"\nsurface t() { Ci = f(); }", &l).unwrap();
    assert!(
        e.starts_with("lib.h:2:10: error: unknown variable `nope`"),
        "{e}"
    );
}

#[test]
fn the_command_reports_errors_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.sl");
    std::fs::write(&bad, "surface bad() {\n  Ci = Cs * ;\n}\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args(["shader", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.sl:2:13: error: expected an expression"),
        "{err}"
    );
    assert!(err.contains("  Ci = Cs * ;"), "{err}");
    let good = dir.path().join("good.sl");
    std::fs::write(&good, "surface good() { Ci = Cs; }\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args(["shader", good.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let slo = dir.path().join("plastic.slo");
    std::fs::write(&slo, [0u8, 1, 2]).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args(["shader", slo.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("compiled for another renderer, give the .sl")
    );
}
