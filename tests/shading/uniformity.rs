//! Uniform and varying: what is inferred, what is refused.

use crate::helpers::*;
use streak::internals::sl::Options;

/// Registers a program holds one value per point for, besides the four every program
/// has (L, Cl, Ol, Ps) and its globals.
fn varying_locals(src: &str) -> usize {
    let p = compile(src);
    let globals: Vec<u32> = p.globals.iter().map(|g| g.1).collect();
    p.regs
        .iter()
        .enumerate()
        .filter(|(i, r)| r.varying && r.var && !globals.contains(&(*i as u32)))
        .count()
}

#[test]
fn locals_of_uniform_values_stay_uniform() {
    // a, b, c only ever hold uniform values: one value for the grid.
    let n = varying_locals(
        "surface t(float Ka = 1;) { float a = Ka * 2; float b = a + 1; float c; c = sin(b); Ci = c; }",
    );
    assert_eq!(n, 0);
    // d takes s: varying.
    let n = varying_locals("surface t(float Ka = 1;) { float a = Ka; float d = a * s; Ci = d; }");
    assert_eq!(n, 1);
    // Assigned under a varying condition: varying, though the value is uniform.
    let n = varying_locals("surface t() { float x = 0; if (s > .5) x = 1; Ci = x; }");
    assert_eq!(n, 1);
    // Inference reaches back: x is first uniform, then a later assignment in a loop
    // makes it varying, and y that reads it too.
    let n = varying_locals(
        "surface t() { float x = 0; float y = 0; uniform float i; for (i = 0; i < 3; i += 1) { y = x; x = s; } Ci = y; }",
    );
    assert_eq!(n, 2);
}

#[test]
fn inferred_values_are_right_per_point() {
    let g = line(5);
    let r = eval_float("0; float x = 0; if (s > .5) x = 1; r = x", &g);
    assert_eq!(r, vec![0.0, 0.0, 0.0, 1.0, 1.0]);
}

#[test]
fn declared_uniform_refuses_varying_values() {
    let e = compile_error("surface t() { uniform float x = s; }").unwrap();
    assert!(
        e.contains("cannot assign a varying value to uniform `x`"),
        "{e}"
    );
    let e = compile_error("surface t() { uniform float x = 0; if (s > .5) x = 1; }").unwrap();
    assert!(
        e.contains("uniform `x` is assigned under a varying condition"),
        "{e}"
    );
    let e = compile_error("surface t(float Kd = 1;) { Kd = s; }").unwrap();
    assert!(e.contains("varying value to uniform `Kd`"), "{e}");
    // A uniform loop counter under a varying loop.
    let e =
        compile_error("surface t() { uniform float i = 0; while (i < s) { i += 1; } }").unwrap();
    assert!(
        e.contains("uniform `i` is assigned under a varying condition"),
        "{e}"
    );
    // A varying parameter takes varying values.
    assert!(compile_error("surface t(varying float Kd = 1;) { Kd = s; }").is_none());
}

#[test]
fn function_parameters_take_the_arguments_uniformity() {
    let src = "float twice(float x) { return 2 * x; }
        surface t(float Ka = 3; output varying float r = 0; output float q = 0;) {
            q = twice(Ka);
            r = twice(s);
        }";
    let g = line(3);
    let p = compile(src);
    let res = shade(&streak::internals::sl::Instance::new(p), &g, &[]);
    assert_eq!(res.param("q").unwrap(), vec![6.0; 3]);
    assert_eq!(res.param("r").unwrap(), vec![0.0, 1.0, 2.0]);
    let e =
        compile_error("float f(uniform float x) { return x; } surface t() { Ci = f(s); }").unwrap();
    assert!(e.contains("is uniform, given a varying value"), "{e}");
}

#[test]
fn a_parameter_bound_per_point_is_compiled_varying() {
    let src = "surface t(float Kd = 1; output varying float r = 0;) { r = Kd * 2; }";
    let opts = Options {
        force_varying: vec!["Kd".into()],
    };
    let p = compile_with(src, &opts);
    assert!(p.param("Kd").unwrap().ty.varying);
    let g = line(3);
    let mut ls = streak::internals::sl::NoLights;
    let res = streak::internals::sl::run(
        &streak::internals::sl::Instance::new(p),
        &g,
        &mut ls,
        &[("Kd", &[1.0, 2.0, 3.0])],
    );
    assert_eq!(res.param("r").unwrap(), vec![2.0, 4.0, 6.0]);
}
