//! Each library function against a formula computed here, independently of the VM.

use crate::helpers::*;

const N: usize = 33;

fn svals() -> Vec<f32> {
    (0..N).map(|i| i as f32 / (N - 1) as f32).collect()
}

/// Checks EXPR (of s in [0, 1]) against `want(s)`.
#[track_caller]
fn check(expr: &str, want: impl Fn(f32) -> f32) {
    let g = line(N);
    let s = svals();
    let got = eval_float(expr, &g);
    assert_close(&got, |i| want(s[i]), 1e-5, expr);
}

#[test]
fn trigonometry_and_angles() {
    check("sin(s * 3)", |s| (s * 3.0).sin());
    check("cos(s * 3)", |s| (s * 3.0).cos());
    check("tan(s)", |s| s.tan());
    check("asin(s)", |s| s.asin());
    check("acos(s)", |s| s.acos());
    check("atan(s)", |s| s.atan());
    check("atan(s - .5, .3)", |s| (s - 0.5).atan2(0.3));
    check("radians(s * 180)", |s| s * std::f32::consts::PI);
    check("degrees(s)", |s| s.to_degrees());
    check("PI * s", |s| std::f32::consts::PI * s);
}

#[test]
fn powers_and_logarithms() {
    check("pow(s, 2.5)", |s| s.powf(2.5));
    check("exp(s)", |s| s.exp());
    check("sqrt(s)", |s| s.sqrt());
    check("inversesqrt(s + 1)", |s| 1.0 / (s + 1.0).sqrt());
    check("log(s + 1)", |s| (s + 1.0).ln());
    check("log(s + 1, 2)", |s| (s + 1.0).log2());
}

#[test]
fn rounding_and_ranges() {
    check("abs(s - .5)", |s| (s - 0.5).abs());
    check("sign(s - .5)", |s| {
        if s > 0.5 {
            1.0
        } else if s < 0.5 {
            -1.0
        } else {
            0.0
        }
    });
    check("floor(s * 4.5)", |s| (s * 4.5).floor());
    check("ceil(s * 4.5)", |s| (s * 4.5).ceil());
    check("round(s * 4.5)", |s| (s * 4.5).round());
    check("mod(s * 7 - 3, 2)", |s| (s * 7.0 - 3.0).rem_euclid(2.0));
    check("min(s, .3)", |s| s.min(0.3));
    check("max(s, .3, .6)", |s| s.max(0.6));
    check("clamp(s, .2, .7)", |s| s.clamp(0.2, 0.7));
    check("step(.4, s)", |s| if s < 0.4 { 0.0 } else { 1.0 });
    check("smoothstep(.2, .8, s)", |s| {
        let t = ((s - 0.2) / 0.6).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    });
    check("mix(2, 5, s)", |s| 2.0 + 3.0 * s);
}

#[test]
fn spline_through_knots() {
    // Catmull-Rom through evenly spaced values on a line is that line between the
    // second knot and the second last.
    check("spline(s, 0, 1, 2, 3)", |s| 1.0 + s);
    check("spline(s, 0, 1, 2, 3, 4, 5)", |s| 1.0 + 3.0 * s);
    // At the ends of a segment the curve passes through the knots.
    let g = line(3);
    let got = eval_float("spline(s, 7, 2, -1, 4, 9)", &g);
    assert!(close(got[0], 2.0, 1e-6) && close(got[1], -1.0, 1e-6) && close(got[2], 4.0, 1e-6));
    check("spline(\"linear\", s, 0, 0, 10, 10)", |s| 10.0 * s);
    // A cubic Bezier with its four control values.
    check("spline(\"bezier\", s, 0, 1, 1, 0)", |s| 3.0 * s * (1.0 - s));
}

#[test]
fn noise_is_deterministic_in_range_and_cellnoise_is_flat_on_cells() {
    let g = line(200);
    let a = eval_float("noise(s * 17.3)", &g);
    let b = eval_float("noise(s * 17.3)", &g);
    assert_eq!(a, b);
    assert!(a.iter().all(|&x| (0.0..=1.0).contains(&x)));
    let spread =
        a.iter().cloned().fold(0.0f32, f32::max) - a.iter().cloned().fold(1.0f32, f32::min);
    assert!(spread > 0.2, "noise varies: {spread}");
    let mean: f32 = a.iter().sum::<f32>() / a.len() as f32;
    assert!((mean - 0.5).abs() < 0.12, "mean {mean}");
    // Integer lattice points give 0.5.
    let at = eval_float("noise(floor(s * 10) + 0.0)", &g);
    assert!(at.iter().all(|&x| (x - 0.5).abs() < 1e-6));
    // cellnoise is constant across each unit cell.
    let c = eval_float("cellnoise(s * 4)", &g);
    for i in 1..200 {
        let s0 = (i - 1) as f32 / 199.0 * 4.0;
        let s1 = i as f32 / 199.0 * 4.0;
        if s0.floor() == s1.floor() {
            assert_eq!(c[i - 1], c[i]);
        }
    }
    // pnoise repeats with its period.
    let p = eval_float("pnoise(s * 3, 2) - pnoise(s * 3 + 2, 2)", &g);
    assert!(p.iter().all(|&x| x.abs() < 1e-5));
    // Colour noise has independent components.
    let cn = eval_triple("color", "color noise(P * 5)", &g);
    assert!(cn.iter().any(|c| (c[0] - c[1]).abs() > 1e-3));
}

#[test]
fn colour_spaces() {
    let g = line(2);
    let red = eval_triple("color", "color \"hsv\" (0, 1, 1)", &g);
    assert_eq!(red[0], [1.0, 0.0, 0.0]);
    let h = eval_triple("color", "ctransform(\"hsv\", color(0, 1, 0))", &g);
    assert!(close(h[0][0], 1.0 / 3.0, 1e-6) && h[0][1] == 1.0 && h[0][2] == 1.0);
    // Round trips through every space.
    for space in ["hsv", "hsl", "XYZ", "xyY", "YIQ"] {
        let c = eval_triple(
            "color",
            &format!(
                "ctransform(\"{space}\", \"rgb\", ctransform(\"{space}\", color(.2, .5, .7)))"
            ),
            &g,
        );
        for (k, want) in [0.2, 0.5, 0.7].iter().enumerate() {
            assert!(close(c[0][k], *want, 1e-4), "{space}: {:?}", c[0]);
        }
    }
    // Luminance of white in XYZ is 1.
    let y = eval_float("comp(ctransform(\"XYZ\", color(1, 1, 1)), 1)", &g);
    assert!(close(y[0], 1.0, 1e-4));
}

#[test]
fn geometry() {
    let g = line(N);
    let s = svals();
    check("length(vector(s, 2, 2))", |s| (s * s + 8.0).sqrt());
    check("distance(point(s, 0, 0), point(0, 1, 0))", |s| {
        (s * s + 1.0).sqrt()
    });
    check("xcomp(normalize(vector(s + 1, 1, 0)))", |s| {
        (s + 1.0) / ((s + 1.0).powi(2) + 1.0).sqrt()
    });
    check("vector(1, 2, 3) . vector(s, 1, 0)", |s| s + 2.0);
    check("zcomp(vector(1, 0, 0) ^ vector(0, s, 0))", |s| s);
    check(
        "ptlined(point(0, 0, 0), point(1, 0, 0), point(s * 3 - 1, 1, 0))",
        |s| {
            let x = s * 3.0 - 1.0;
            let dx = if x < 0.0 {
                x
            } else if x > 1.0 {
                x - 1.0
            } else {
                0.0
            };
            (dx * dx + 1.0).sqrt()
        },
    );
    // Reflection against I - 2 (I.N) N.
    let r = eval_triple("vector", "reflect(vector(s, -1, 0), normal(0, 1, 0))", &g);
    for (i, v) in r.iter().enumerate() {
        assert!(close(v[0], s[i], 1e-6) && close(v[1], 1.0, 1e-6));
    }
    // Refraction obeys Snell's law: sin t = eta sin i.
    let t = eval_triple(
        "vector",
        "refract(normalize(vector(s, -1, 0)), normal(0, 1, 0), 0.8)",
        &g,
    );
    for (i, v) in t.iter().enumerate() {
        let sin_i = s[i] / (s[i] * s[i] + 1.0).sqrt();
        let len = (v[0] * v[0] + v[1] * v[1]).sqrt();
        assert!(close(v[0] / len, 0.8 * sin_i, 1e-5), "{i}");
    }
    // faceforward turns N against I.
    let ff = eval_triple(
        "normal",
        "faceforward(normal(0, 0, 1), vector(0, 0, 1), normal(0, 0, 1))",
        &g,
    );
    assert_eq!(ff[0], [0.0, 0.0, -1.0]);
    // A quarter turn about z.
    let rot = eval_triple(
        "point",
        "rotate(point(1, 0, 0), PI / 2, point(0, 0, 0), point(0, 0, 1))",
        &g,
    );
    assert!(close(rot[0][1], 1.0, 1e-6) && rot[0][0].abs() < 1e-6);
}

#[test]
fn fresnel_at_normal_incidence_and_total_reflection() {
    let g = line(2);
    let src = "surface t(output varying float r = 0; output varying float q = 0;) {
        float kr, kt;
        fresnel(vector(0, 0, 1), normal(0, 0, -1), 1 / 1.5, kr, kt);
        r = kr; q = kt;
    }";
    let p = compile(src);
    let res = shade(&streak::internals::sl::Instance::new(p), &g, &[]);
    let kr = res.param("r").unwrap()[0];
    let kt = res.param("q").unwrap()[0];
    let want = ((1.5f32 - 1.0) / (1.5 + 1.0)).powi(2);
    assert!(close(kr, want, 1e-5), "{kr} {want}");
    assert!(close(kr + kt, 1.0, 1e-6));
    // Past the critical angle, all is reflected.
    let tir = eval_float(
        "0; float a, b; fresnel(normalize(vector(1, 0, .1)), normal(0, 0, -1), 1.5, a, b); r = a",
        &g,
    );
    assert_eq!(tir[0], 1.0);
}

#[test]
fn space_transforms() {
    let mut g = line(3);
    // "world" is camera translated by (1, 2, 3) and scaled by 2: p_world = (p_cam + t) * 2
    // in row-vector form [2 0 0 0; 0 2 0 0; 0 0 2 0; 2 4 6 1].
    let m = [
        2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 2.0, 4.0, 6.0, 1.0,
    ];
    g.spaces.push(("world".into(), m));
    let p = eval_triple("point", "transform(\"world\", point(1, 1, 1))", &g);
    assert_eq!(p[0], [4.0, 6.0, 8.0]);
    let v = eval_triple("vector", "vtransform(\"world\", vector(1, 1, 1))", &g);
    assert_eq!(v[0], [2.0, 2.0, 2.0]);
    let back = eval_triple(
        "point",
        "transform(\"world\", \"current\", point(4, 6, 8))",
        &g,
    );
    assert!((0..3).all(|k| close(back[0][k], 1.0, 1e-6)));
    // A point written in world space comes back to current space.
    let w = eval_triple("point", "point \"world\" (4, 6, 8)", &g);
    assert!((0..3).all(|k| close(w[0][k], 1.0, 1e-6)));
    // Normals stay perpendicular to transformed tangents under a non-uniform scale.
    g.spaces.push((
        "object".into(),
        [
            3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ],
    ));
    let d = eval_float(
        "ntransform(\"object\", normal(1, 1, 0)) . vtransform(\"object\", vector(1, -1, 0))",
        &g,
    );
    assert!(d[0].abs() < 1e-6);
    // An unknown space warns and stays put.
    let p = compile(
        "surface t(output varying point r = 0;) { r = transform(\"nowhere\", point(1, 2, 3)); }",
    );
    let res = shade(&streak::internals::sl::Instance::new(p), &g, &[]);
    assert!(
        res.warnings.iter().any(|w| w.contains("nowhere")),
        "{:?}",
        res.warnings
    );
}

#[test]
fn matrices() {
    let g = line(2);
    check(
        "determinant(matrix(2,0,0,0, 0,3,0,0, 0,0,4,0, 0,0,0,1))",
        |_| 24.0,
    );
    check(
        "comp(matrix(2) * matrix(1,0,0,0, 0,1,0,0, 0,0,1,0, 5,6,7,1), 3, 1)",
        |_| 12.0,
    );
    let t = eval_triple(
        "point",
        "transform(translate(matrix(1), vector(1, 2, 3)), point(1, 1, 1))",
        &g,
    );
    assert_eq!(t[0], [2.0, 3.0, 4.0]);
    let s = eval_triple(
        "point",
        "transform(scale(matrix(1), point(2, 3, 4)), point(1, 1, 1))",
        &g,
    );
    assert_eq!(s[0], [2.0, 3.0, 4.0]);
    check("comp(matrix(2) / matrix(2), 0, 0)", |_| 1.0);
}

#[test]
fn derivatives_on_a_grid() {
    // A plane of 9 x 5 points: P = (2u - 1, 2v - 1, 5) * half, with half = 1.
    let g = plane(9, 5, 5.0, 1.0);
    let du = eval_triple("vector", "Du(P)", &g);
    let dv = eval_triple("vector", "Dv(P)", &g);
    for i in 0..45 {
        assert!(
            close(du[i][0], 2.0, 1e-5) && du[i][1].abs() < 1e-5,
            "{:?}",
            du[i]
        );
        assert!(close(dv[i][1], 2.0, 1e-5) && dv[i][0].abs() < 1e-5);
    }
    // Central differences of a quadratic are exact inside the grid.
    let d = eval_float("Du(u * u)", &g);
    for j in 0..5 {
        for i in 1..8 {
            let u = i as f32 / 8.0;
            assert!(
                close(d[j * 9 + i], 2.0 * u, 1e-4),
                "{} {}",
                d[j * 9 + i],
                2.0 * u
            );
        }
    }
    // area: |Du(P) du x Dv(P) dv| = (2/8)(2/4).
    let a = eval_float("area(P)", &g);
    assert!(a.iter().all(|&x| close(x, 0.25 * 0.5, 1e-5)));
    // calculatenormal is along Ng.
    let n = eval_triple("normal", "normalize(calculatenormal(P))", &g);
    assert!(n.iter().all(|v| close(v[2], -1.0, 1e-6)));
    // Deriv(v*v, v) = 2v.
    let dd = eval_float("Deriv(v * v, v)", &g);
    assert!(close(dd[2 * 9 + 4], 1.0, 1e-4));
    // A uniform value does not change.
    let z = eval_float("Du(3)", &g);
    assert!(z.iter().all(|&x| x == 0.0));
}

#[test]
fn strings_printf_trace_and_textures() {
    let g = line(3);
    let p = compile(
        "surface t(output varying color r = 1;) {
            printf(\"value %f %s\\n\", 1.5, concat(\"a\", \"b\"));
            printf(\"s=%.2f\\n\", s);
            r = trace(P, vector(0, 0, 1)) + color texture(\"brick.tx\", s, t);
        }",
    );
    let res = shade(&streak::internals::sl::Instance::new(p), &g, &[]);
    assert_eq!(res.printed[0], "value 1.5 ab\n");
    assert_eq!(&res.printed[1..], &["s=0.00\n", "s=0.50\n", "s=1.00\n"]);
    assert!(res.warnings.iter().any(|w| w.starts_with("trace()")));
    assert!(res.warnings.iter().any(|w| w.contains("brick.tx")));
    // trace is black, texture white.
    assert!(res.param("r").unwrap().iter().all(|&x| x == 1.0));
    // format and match.
    check("match(\"ell\", format(\"h%sllo\", \"e\"))", |_| 1.0);
}

#[test]
fn random_is_in_range_and_varies() {
    let g = line(100);
    let r = eval_float("random()", &g);
    assert!(r.iter().all(|&x| (0.0..1.0).contains(&x)));
    let distinct: std::collections::HashSet<u32> = r.iter().map(|x| x.to_bits()).collect();
    assert!(distinct.len() > 90);
}
