//! Masks: varying if, while and for, break and continue, return from functions.

use crate::helpers::*;

fn s5() -> streak::internals::sl::ShadingGrid {
    line(5) // s = 0, .25, .5, .75, 1
}

#[test]
fn varying_if_else_writes_each_side_its_points() {
    let r = eval_float(
        "0; if (s < .3) r = 1; else if (s < .6) r = 2; else r = 3",
        &s5(),
    );
    assert_eq!(r, vec![1.0, 1.0, 2.0, 3.0, 3.0]);
}

#[test]
fn varying_while_runs_each_point_its_own_count() {
    let r = eval_float("0; float n = 0; while (n < s * 8) n += 1; r = n", &s5());
    assert_eq!(r, vec![0.0, 2.0, 4.0, 6.0, 8.0]);
}

#[test]
fn break_and_continue_under_varying_conditions() {
    // Counts i = 0..9, skipping odd i, stopping when i passes s * 10.
    let src = "0; float i, c = 0;
        for (i = 0; i < 10; i += 1) {
            if (i > s * 10) break;
            if (mod(i, 2) == 1) continue;
            c += 1;
        }
        r = c";
    let r = eval_float(src, &s5());
    let want: Vec<f32> = [0.0f32, 0.25, 0.5, 0.75, 1.0]
        .iter()
        .map(|s| {
            (0..10)
                .filter(|&i| i as f32 <= s * 10.0 && i % 2 == 0)
                .count() as f32
        })
        .collect();
    assert_eq!(r, want);
}

#[test]
fn break_two_leaves_both_loops() {
    let src = "0; float i, j, c = 0;
        for (i = 0; i < 4; i += 1) {
            for (j = 0; j < 4; j += 1) {
                if (i * 4 + j >= s * 12) break 2;
                c += 1;
            }
        }
        r = c";
    let r = eval_float(src, &s5());
    assert_eq!(r, vec![0.0, 3.0, 6.0, 9.0, 12.0]);
}

#[test]
fn return_under_a_varying_condition_ends_the_function_for_those_points() {
    let src = "float pick(float x) {
            if (x < .5) return -1;
            float y = x * 10;
            return y;
        }
        surface t(output varying float r = 0;) { r = pick(s); }";
    let r = eval(src, &s5());
    assert_eq!(r, vec![-1.0, -1.0, 5.0, 7.5, 10.0]);
}

#[test]
fn output_parameters_write_back_under_the_mask() {
    let src = "void bump(output float x) { x += 10; }
        surface t(output varying float r = 0;) {
            float v = s;
            if (s > .6) bump(v);
            r = v;
        }";
    let r = eval(src, &s5());
    assert_eq!(r, vec![0.0, 0.25, 0.5, 10.75, 11.0]);
}

#[test]
fn arrays_with_constant_and_varying_indices() {
    let src = "surface t(output varying float r = 0;) {
            float a[4] = {10, 20, 30, 40};
            a[1] = 25;
            float k = floor(s * 3.99);
            a[k] += 1;
            r = a[k];
        }";
    let r = eval(src, &s5());
    assert_eq!(r, vec![11.0, 11.0, 26.0, 31.0, 41.0]);
}

#[test]
fn ternary_and_logic() {
    let r = eval_float("(s > .3 && s < .9) || s == 0 ? 1 : -1", &s5());
    assert_eq!(r, vec![1.0, -1.0, 1.0, 1.0, -1.0]);
    let r = eval_float("!(s > .5)", &s5());
    assert_eq!(r, vec![1.0, 1.0, 1.0, 0.0, 0.0]);
}

#[test]
fn preprocessor_macros_and_conditionals() {
    let src = "#define SCALE 4
        #define TWICE(x) ((x) * 2)
        #ifdef SCALE
        #if SCALE > 3 && defined(TWICE)
        #define PICKED 1
        #else
        #define PICKED 2
        #endif
        #endif
        #ifndef PICKED
        #error not reached
        #endif
        surface t(output varying float r = 0;) { r = TWICE(s) * SCALE + PICKED; }";
    let r = eval(src, &s5());
    assert_eq!(r, vec![1.0, 3.0, 5.0, 7.0, 9.0]);
}

#[test]
fn include_reads_a_file_beside_the_shader() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("lib.h"),
        "float half(float x) { return x / 2; }\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("t.sl"),
        "#include \"lib.h\"\nsurface t(output varying float r = 0;) { r = half(s); }\n",
    )
    .unwrap();
    let c = streak::internals::sl::compile_file(&dir.path().join("t.sl"), &[], &Default::default())
        .unwrap();
    let res = shade(&streak::internals::sl::Instance::new(c.program), &s5(), &[]);
    assert_eq!(res.param("r").unwrap(), vec![0.0, 0.125, 0.25, 0.375, 0.5]);
}

#[test]
fn light_loop_break_ends_the_loop_per_point() {
    // Two distant lights; the loop counts the lights each point sees and stops after
    // the first when s > .5.
    let d = standard("distantlight");
    let l1 = instance(&d, &[("intensity", f(&[1.0]))]);
    let l2 = instance(&d, &[("intensity", f(&[2.0]))]);
    let src = "surface t(output varying float r = 0;) {
        illuminance(P) { r += comp(Cl, 0); if (s > .5) break; }
    }";
    let p = compile(src);
    let res = shade(&streak::internals::sl::Instance::new(p), &s5(), &[&l1, &l2]);
    assert_eq!(res.param("r").unwrap(), vec![3.0, 3.0, 3.0, 1.0, 1.0]);
}

#[test]
fn light_categories_choose_the_lights_a_loop_runs_over() {
    let src = "light cat(string __category = \"\"; float intensity = 1;) {
        solar(vector(0, 0, 1), 0) Cl = intensity;
    }";
    let p = compile(src);
    let key = instance(
        &p,
        &[
            (
                "__category",
                streak::internals::sl::run::Value::Str("key,warm".into()),
            ),
            ("intensity", f(&[1.0])),
        ],
    );
    let fill = instance(
        &p,
        &[
            (
                "__category",
                streak::internals::sl::run::Value::Str("fill".into()),
            ),
            ("intensity", f(&[10.0])),
        ],
    );
    let sum = |cat: &str| {
        let s = compile(&format!(
            "surface t(output varying float r = 0;) {{ illuminance(\"{cat}\", P) r += comp(Cl, 0); }}"
        ));
        let res = shade(
            &streak::internals::sl::Instance::new(s),
            &s5(),
            &[&key, &fill],
        );
        res.param("r").unwrap()[0]
    };
    assert_eq!(sum("warm"), 1.0);
    assert_eq!(sum("fill"), 10.0);
    assert_eq!(sum("-key"), 10.0);
    assert_eq!(sum(""), 11.0);
}

#[test]
fn a_surface_reads_a_lights_output_parameter() {
    let light = compile(
        "light l(output varying float val = 0; output varying color tint = 0;) {
            solar(vector(0, 0, 1), 0) { Cl = 1; val = 0.25 + s; tint = color(1, 2, 3); }
        }",
    );
    let li = instance(&light, &[]);
    let src = "surface t(output varying float r = 0; output varying float q = 0;) {
        illuminance(P) {
            float v = 0;
            color c = 0;
            if (lightsource(\"val\", v) == 1) r += v;
            // A name the light lacks, or a value of another type, is not found.
            q = lightsource(\"nothing\", v) + lightsource(\"tint\", v) + 10 * lightsource(\"tint\", c);
        }
    }";
    let p = compile(src);
    let res = shade(&streak::internals::sl::Instance::new(p), &s5(), &[&li]);
    assert_eq!(res.param("r").unwrap(), vec![0.25, 0.5, 0.75, 1.0, 1.25]);
    assert_eq!(res.param("q").unwrap(), vec![10.0; 5]);
}
