//! Malformed input never panics or hangs: every truncation of the standard shaders, random
//! token soups, and deep nesting.

use crate::helpers::*;

fn standard_sources() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn every_truncation_compiles_or_fails_with_a_located_error() {
    for src in standard_sources() {
        let chars: Vec<char> = src.chars().collect();
        for cut in 0..chars.len() {
            let s: String = chars[..cut].iter().collect();
            if let Some(e) = compile_error(&s) {
                assert!(e.starts_with("test.sl:"), "{e}");
            }
        }
    }
}

#[test]
fn random_token_soups_do_not_panic() {
    const WORDS: &[&str] = &[
        "surface",
        "light",
        "float",
        "color",
        "point",
        "uniform",
        "varying",
        "output",
        "if",
        "else",
        "for",
        "while",
        "break",
        "continue",
        "return",
        "illuminance",
        "solar",
        "illuminate",
        "(",
        ")",
        "{",
        "}",
        "[",
        "]",
        ";",
        ",",
        "=",
        "+=",
        "+",
        "-",
        "*",
        "/",
        ".",
        "^",
        "?",
        ":",
        "<",
        "==",
        "&&",
        "!",
        "1",
        "2.5",
        "\"str\"",
        "P",
        "N",
        "Ci",
        "Cs",
        "x",
        "f",
        "normalize",
        "diffuse",
        "mix",
        "#define",
        "#if",
        "#endif",
        "\n",
    ];
    let mut seed: u64 = 0x1234_5678;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    for _ in 0..3000 {
        let n = next() % 40;
        let mut s = String::from("surface t() { ");
        for _ in 0..n {
            s.push_str(WORDS[next() % WORDS.len()]);
            s.push(' ');
        }
        let _ = compile_error(&s);
        // And soups that are whole files.
        let mut s = String::new();
        for _ in 0..n {
            s.push_str(WORDS[next() % WORDS.len()]);
            s.push(' ');
        }
        let _ = compile_error(&s);
    }
}

#[test]
fn deep_nesting_is_refused_not_overflowed() {
    let deep = format!(
        "surface t() {{ Ci = {}1{}; }}",
        "(".repeat(5000),
        ")".repeat(5000)
    );
    let e = compile_error(&deep).unwrap();
    assert!(e.contains("nesting too deep"), "{e}");
    let blocks = format!(
        "surface t() {{ {} {} }}",
        "{".repeat(5000),
        "}".repeat(5000)
    );
    let e = compile_error(&blocks).unwrap();
    assert!(e.contains("nesting too deep"), "{e}");
    let neg = format!("surface t() {{ Ci = {}1; }}", "-".repeat(5000));
    assert!(compile_error(&neg).unwrap().contains("nesting too deep"));
}

#[test]
fn a_macro_that_names_itself_stops() {
    let src = "#define A A + 1\n#define B C\n#define C B\nsurface t(output varying float r = 0;) { float A = 1, B = 2; r = A; }";
    // A expands once (then stands for itself), B -> C -> B stops: a compile error (`A + 1`
    // is not a name to declare), not a hang.
    assert!(compile_error(src).is_some());
}

#[test]
fn mutated_shaders_that_compile_also_run() {
    // One word or symbol of a shader swapped for another: what still compiles must run
    // over a grid, lights and all, without panicking.
    const SWAPS: &[&str] = &[
        "s",
        "t",
        "u",
        "P",
        "N",
        "I",
        "Cs",
        "0",
        "1",
        "-1",
        "2.5",
        "+",
        "-",
        "*",
        "/",
        ".",
        "^",
        "<",
        ">",
        "==",
        "float",
        "color",
        "point",
        "vector",
        "normal",
        "varying",
        "uniform",
        "break",
        "(",
        ")",
        ",",
        "length(P)",
        "noise(P)",
        "Du(s)",
        "\"world\"",
        "\"\"",
    ];
    let g = sphere_cap(6, 5, 1.0, 5.0, 1.2);
    let sun = instance(&standard("distantlight"), &[]);
    let spot = instance(&standard("spotlight"), &[]);
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let mut ran = 0;
    for src in standard_sources() {
        let words: Vec<&str> = src.split_whitespace().collect();
        for _ in 0..150 {
            let mut w = words.clone();
            let k = next() % w.len();
            w[k] = SWAPS[next() % SWAPS.len()];
            let text = w.join(" ");
            if let Ok(c) = streak::internals::sl::compile_source(
                "m.sl",
                &text,
                &Default::default(),
                &Default::default(),
            ) {
                let inst = streak::internals::sl::Instance::new(c.program);
                let _ = shade(&inst, &g, &[&sun, &spot]);
                ran += 1;
            }
        }
    }
    assert!(ran > 200, "{ran} mutants compiled");
}
