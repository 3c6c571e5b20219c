//! The standard library (RISpec 3.2, chapter 15): signatures for overload resolution and
//! implementations that run across a grid's points.
//!
//! A signature's arguments are letters: `f` float, `c` colour, `p` point, vector or
//! normal, `t` any triple, `m` matrix, `s` string; upper case marks an output argument
//! (the call writes the variable given); `?` starts optional arguments and `*` repeats the
//! letter before it. Results: those letters, `x` for none, `0` the first argument's type,
//! `M` the wider of the first two, `w` the type the context wants among float, colour,
//! point and vector (noise, random, cellnoise).

use super::ast::ShaderKind;
use super::ir::{BuiltinFn, R};
use super::noise;
use super::vm::{Exec, IDENTITY, cross, dot, mat_mul, normalize};

pub struct Sig {
    pub name: &'static str,
    pub ret: char,
    pub args: &'static str,
    pub f: BuiltinFn,
    /// The result differs between points even for uniform arguments.
    pub varying: bool,
}

macro_rules! sig {
    ($name:expr, $ret:expr, $args:expr, $f:expr) => {
        Sig {
            name: $name,
            ret: $ret,
            args: $args,
            f: $f,
            varying: false,
        }
    };
    ($name:expr, $ret:expr, $args:expr, $f:expr, varying) => {
        Sig {
            name: $name,
            ret: $ret,
            args: $args,
            f: $f,
            varying: true,
        }
    };
}

macro_rules! unary {
    ($f:expr) => {
        |e: &mut Exec, d: R, a: &[R]| {
            let x = a[0];
            e.map(d, |e, c, i| ($f)(e.get(x, c, i)))
        }
    };
}
macro_rules! binary {
    ($f:expr) => {
        |e: &mut Exec, d: R, a: &[R]| {
            let (x, y) = (a[0], a[1]);
            e.map(d, |e, c, i| ($f)(e.get(x, c, i), e.get(y, c, i)))
        }
    };
}

fn safe_div(a: f32, b: f32) -> f32 {
    if b == 0.0 { 0.0 } else { a / b }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    if x <= e0 {
        0.0
    } else if x >= e1 {
        1.0
    } else {
        let t = (x - e0) / (e1 - e0);
        t * t * (3.0 - 2.0 * t)
    }
}

fn fmod(a: f32, b: f32) -> f32 {
    if b == 0.0 {
        0.0
    } else {
        // RISpec's mod is always in [0, b): a floored modulus.
        a - b * (a / b).floor()
    }
}

pub static BUILTINS: &[Sig] = &[
    // Math.
    sig!("radians", 'f', "f", unary!(|x: f32| x.to_radians())),
    sig!("degrees", 'f', "f", unary!(|x: f32| x.to_degrees())),
    sig!("sin", 'f', "f", unary!(f32::sin)),
    sig!("cos", 'f', "f", unary!(f32::cos)),
    sig!("tan", 'f', "f", unary!(f32::tan)),
    sig!("asin", 'f', "f", unary!(|x: f32| x.clamp(-1.0, 1.0).asin())),
    sig!("acos", 'f', "f", unary!(|x: f32| x.clamp(-1.0, 1.0).acos())),
    sig!("atan", 'f', "f", unary!(f32::atan)),
    sig!("atan", 'f', "ff", binary!(f32::atan2)),
    sig!("pow", 'f', "ff", binary!(f32::powf)),
    sig!("pow", '0', "tf", binary!(f32::powf)),
    sig!("exp", 'f', "f", unary!(f32::exp)),
    sig!("exp", '0', "t", unary!(f32::exp)),
    sig!("sqrt", 'f', "f", unary!(|x: f32| x.max(0.0).sqrt())),
    sig!("sqrt", '0', "t", unary!(|x: f32| x.max(0.0).sqrt())),
    sig!(
        "inversesqrt",
        'f',
        "f",
        unary!(|x: f32| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 })
    ),
    sig!(
        "log",
        'f',
        "f",
        unary!(|x: f32| if x > 0.0 { x.ln() } else { f32::MIN })
    ),
    sig!(
        "log",
        'f',
        "ff",
        binary!(|x: f32, b: f32| if x > 0.0 && b > 0.0 && b != 1.0 {
            x.ln() / b.ln()
        } else {
            0.0
        })
    ),
    sig!("mod", 'f', "ff", binary!(fmod)),
    sig!("mod", '0', "tf", binary!(fmod)),
    sig!("abs", 'f', "f", unary!(f32::abs)),
    sig!("abs", '0', "t", unary!(f32::abs)),
    sig!(
        "sign",
        'f',
        "f",
        unary!(|x: f32| if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        })
    ),
    sig!("floor", 'f', "f", unary!(f32::floor)),
    sig!("floor", '0', "t", unary!(f32::floor)),
    sig!("ceil", 'f', "f", unary!(f32::ceil)),
    sig!("ceil", '0', "t", unary!(f32::ceil)),
    sig!("round", 'f', "f", unary!(f32::round)),
    sig!("round", '0', "t", unary!(f32::round)),
    sig!("min", 'f', "fff*", minmax::<false>),
    sig!("min", 'M', "ttt*", minmax::<false>),
    sig!("max", 'f', "fff*", minmax::<true>),
    sig!("max", 'M', "ttt*", minmax::<true>),
    sig!("clamp", 'f', "fff", clamp),
    sig!("clamp", 'M', "ttt", clamp),
    sig!(
        "step",
        'f',
        "ff",
        binary!(|e: f32, x: f32| if x < e { 0.0 } else { 1.0 })
    ),
    sig!("smoothstep", 'f', "fff", |e, d, a| {
        let (p, q, x) = (a[0], a[1], a[2]);
        e.map(d, |e, _, i| {
            smoothstep(e.get(p, 0, i), e.get(q, 0, i), e.get(x, 0, i))
        })
    }),
    sig!("filterstep", 'f', "ff?f*", filterstep, varying),
    sig!("mix", 'M', "ttf", mix),
    sig!("mix", 'M', "ttt", mix),
    sig!("mix", 'f', "fff", mix),
    sig!("spline", 'f', "sfff*", spline),
    sig!("spline", 'f', "ffff*", spline),
    sig!("spline", '1', "sftt*", spline),
    sig!("spline", 'M', "fttt*", spline),
    sig!("Du", '0', "t", deriv_u, varying),
    sig!("Du", 'f', "f", deriv_u, varying),
    sig!("Dv", '0', "t", deriv_v, varying),
    sig!("Dv", 'f', "f", deriv_v, varying),
    sig!("Deriv", '0', "tf", deriv, varying),
    sig!("Deriv", 'f', "ff", deriv, varying),
    sig!("random", 'w', "", random, varying),
    sig!("noise", 'w', "f", noise_fn::<0>),
    sig!("noise", 'w', "ff", noise_fn::<0>),
    sig!("noise", 'w', "p", noise_fn::<0>),
    sig!("noise", 'w', "pf", noise_fn::<0>),
    sig!("pnoise", 'w', "ff", noise_fn::<1>),
    sig!("pnoise", 'w', "ffff", noise_fn::<1>),
    sig!("pnoise", 'w', "pp", noise_fn::<1>),
    sig!("pnoise", 'w', "pfpf", noise_fn::<1>),
    sig!("cellnoise", 'w', "f", noise_fn::<2>),
    sig!("cellnoise", 'w', "ff", noise_fn::<2>),
    sig!("cellnoise", 'w', "p", noise_fn::<2>),
    sig!("cellnoise", 'w', "pf", noise_fn::<2>),
    // Geometry.
    sig!("xcomp", 'f', "p", |e, d, a| comp_k(e, d, a[0], 0)),
    sig!("ycomp", 'f', "p", |e, d, a| comp_k(e, d, a[0], 1)),
    sig!("zcomp", 'f', "p", |e, d, a| comp_k(e, d, a[0], 2)),
    sig!("setxcomp", 'x', "Pf", |e, _, a| setcomp_k(e, a[0], 0, a[1])),
    sig!("setycomp", 'x', "Pf", |e, _, a| setcomp_k(e, a[0], 1, a[1])),
    sig!("setzcomp", 'x', "Pf", |e, _, a| setcomp_k(e, a[0], 2, a[1])),
    sig!("comp", 'f', "tf", comp),
    sig!("comp", 'f', "mff", comp),
    sig!("setcomp", 'x', "Tff", setcomp),
    sig!("setcomp", 'x', "Mfff", setcomp),
    sig!("length", 'f', "p", |e, d, a| {
        let x = a[0];
        e.map(d, |e, _, i| {
            let v = e.get3(x, i);
            dot(v, v).sqrt()
        })
    }),
    sig!("normalize", '0', "p", |e, d, a| {
        let x = a[0];
        e.map3(d, |e, i| normalize(e.get3(x, i)))
    }),
    sig!("distance", 'f', "pp", |e, d, a| {
        let (x, y) = (a[0], a[1]);
        e.map(d, |e, _, i| {
            let p = e.get3(x, i);
            let q = e.get3(y, i);
            let v = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
            dot(v, v).sqrt()
        })
    }),
    sig!("ptlined", 'f', "ppp", ptlined),
    sig!("rotate", 'p', "pfpp", rotate_point),
    sig!("area", 'f', "p", area, varying),
    sig!("faceforward", '0', "pp?p", faceforward),
    sig!("reflect", '0', "pp", |e, d, a| {
        let (x, y) = (a[0], a[1]);
        e.map3(d, |e, i| reflect(e.get3(x, i), e.get3(y, i)))
    }),
    sig!("refract", '0', "ppf", refract_fn),
    sig!("fresnel", 'x', "ppfFF", fresnel_fn),
    sig!("fresnel", 'x', "ppfFFPP", fresnel_fn),
    sig!("transform", 'p', "sp", |e, d, a| transform(
        e,
        d,
        None,
        Some(a[0]),
        a[1],
        0
    )),
    sig!("transform", 'p', "ssp", |e, d, a| transform(
        e,
        d,
        Some(a[0]),
        Some(a[1]),
        a[2],
        0
    )),
    sig!("transform", 'p', "mp", |e, d, a| transform_m(
        e, d, None, a[0], a[1], 0
    )),
    sig!("transform", 'p', "smp", |e, d, a| transform_m(
        e,
        d,
        Some(a[0]),
        a[1],
        a[2],
        0
    )),
    sig!("vtransform", 'v', "sp", |e, d, a| transform(
        e,
        d,
        None,
        Some(a[0]),
        a[1],
        1
    )),
    sig!("vtransform", 'v', "ssp", |e, d, a| transform(
        e,
        d,
        Some(a[0]),
        Some(a[1]),
        a[2],
        1
    )),
    sig!("vtransform", 'v', "mp", |e, d, a| transform_m(
        e, d, None, a[0], a[1], 1
    )),
    sig!("ntransform", 'n', "sp", |e, d, a| transform(
        e,
        d,
        None,
        Some(a[0]),
        a[1],
        2
    )),
    sig!("ntransform", 'n', "ssp", |e, d, a| transform(
        e,
        d,
        Some(a[0]),
        Some(a[1]),
        a[2],
        2
    )),
    sig!("ntransform", 'n', "mp", |e, d, a| transform_m(
        e, d, None, a[0], a[1], 2
    )),
    sig!("depth", 'f', "p", depth),
    sig!("calculatenormal", 'n', "p", calculatenormal, varying),
    // Matrices.
    sig!("determinant", 'f', "m", |e, d, a| {
        let x = a[0];
        e.map(d, |e, _, i| determinant(&e.get16(x, i)))
    }),
    sig!("translate", 'm', "mp", |e, d, a| {
        let (m, v) = (a[0], a[1]);
        e.map16(d, |e, i| {
            let t = e.get3(v, i);
            let mut tm = IDENTITY;
            tm[12] = t[0];
            tm[13] = t[1];
            tm[14] = t[2];
            mat_mul(&tm, &e.get16(m, i))
        })
    }),
    sig!("scale", 'm', "mp", |e, d, a| {
        let (m, v) = (a[0], a[1]);
        e.map16(d, |e, i| {
            let t = e.get3(v, i);
            let mut sm = IDENTITY;
            sm[0] = t[0];
            sm[5] = t[1];
            sm[10] = t[2];
            mat_mul(&sm, &e.get16(m, i))
        })
    }),
    sig!("rotate", 'm', "mfp", |e, d, a| {
        let (m, ang, ax) = (a[0], a[1], a[2]);
        e.map16(d, |e, i| {
            mat_mul(&rotation(e.get(ang, 0, i), e.get3(ax, i)), &e.get16(m, i))
        })
    }),
    // Colour.
    sig!("ctransform", 'c', "sc", |e, d, a| ctransform(
        e, d, None, a[0], a[1]
    )),
    sig!("ctransform", 'c', "ssc", |e, d, a| ctransform(
        e,
        d,
        Some(a[0]),
        a[1],
        a[2]
    )),
    // Shading and lighting.
    sig!("ambient", 'c', "", ambient, varying),
    sig!("diffuse", 'c', "p", diffuse, varying),
    sig!("specular", 'c', "ppf", specular, varying),
    sig!("specularbrdf", 'c', "pppf", |e, d, a| {
        let (l, n, v, r) = (a[0], a[1], a[2], a[3]);
        e.map3(d, |e, i| {
            let x = specular_brdf(e.get3(l, i), e.get3(n, i), e.get3(v, i), e.get(r, 0, i));
            [x; 3]
        })
    }),
    sig!("phong", 'c', "ppf", phong, varying),
    sig!("trace", 'c', "pp", |e, d, _| {
        e.warn("trace(): Streak does not trace rays; black is returned".into());
        e.map(d, |_, _, _| 0.0)
    }),
    sig!("texture", 'w', "s?a*", |e, d, a| lookup(
        e, d, a, "texture", 1.0
    )),
    sig!("environment", 'w', "s?a*", |e, d, a| lookup(
        e,
        d,
        a,
        "environment",
        0.0
    )),
    sig!("shadow", 'f', "s?a*", |e, d, a| lookup(
        e, d, a, "shadow", 0.0
    )),
    sig!("bump", 'p', "s?a*", |e, d, a| {
        lookup(e, d, a, "bump", 0.0);
    }),
    sig!("textureinfo", 'f', "sSA", |e, d, a| {
        let _ = a;
        e.map(d, |_, _, _| 0.0)
    }),
    // Message passing: a value found is written and 1 returned, else 0.
    sig!("lightsource", 'f', "sA", lightsource),
    // The surface's value can vary over the points: the variable written is varying.
    sig!("surface", 'f', "sA", surface_message, varying),
    sig!("displacement", 'f', "sA", displacement_message, varying),
    sig!("atmosphere", 'f', "sA", not_found),
    sig!("incident", 'f', "sA", not_found),
    sig!("opposite", 'f', "sA", not_found),
    sig!("attribute", 'f', "sA", not_found),
    sig!("option", 'f', "sA", not_found),
    sig!("rendererinfo", 'f', "sA", renderer_info),
    // Strings.
    sig!("concat", 's', "ss*", |e, d, a| {
        let s: String = a.iter().map(|&r| e.str(r).to_string()).collect();
        e.strs[d as usize] = s;
    }),
    sig!("format", 's', "s?a*", |e, d, a| {
        let s = format_lane(e, a, 0);
        e.strs[d as usize] = s;
    }),
    sig!("printf", 'x', "s?a*", printf),
    sig!("match", 'f', "ss", |e, d, a| {
        let found = e.str(a[1]).contains(e.str(a[0]));
        e.map(d, |_, _, _| found as i32 as f32)
    }),
];

fn minmax<const MAX: bool>(e: &mut Exec, d: R, a: &[R]) {
    let args = a.to_vec();
    e.map(d, |e, c, i| {
        let mut v = e.get(args[0], c, i);
        for &r in &args[1..] {
            let x = e.get(r, c, i);
            v = if MAX { v.max(x) } else { v.min(x) };
        }
        v
    })
}

fn clamp(e: &mut Exec, d: R, a: &[R]) {
    let (x, lo, hi) = (a[0], a[1], a[2]);
    e.map(d, |e, c, i| {
        e.get(x, c, i).max(e.get(lo, c, i)).min(e.get(hi, c, i))
    })
}

fn mix(e: &mut Exec, d: R, a: &[R]) {
    let (x, y, t) = (a[0], a[1], a[2]);
    e.map(d, |e, c, i| {
        let t = e.get(t, c, i);
        e.get(x, c, i) * (1.0 - t) + e.get(y, c, i) * t
    })
}

/// A step from 0 to 1 at `edge`, box-filtered over the width `x` changes by across a
/// micropolygon.
fn filterstep(e: &mut Exec, d: R, a: &[R]) {
    let (edge, x) = (a[0], a[1]);
    let w = filter_width(e, x);
    e.map(d, |e, _, i| {
        let (x, ed) = (e.get(x, 0, i), e.get(edge, 0, i));
        let w = w[i.min(w.len() - 1)];
        if w <= 0.0 {
            if x < ed { 0.0 } else { 1.0 }
        } else {
            ((x - ed) / w + 0.5).clamp(0.0, 1.0)
        }
    })
}

fn filter_width(e: &Exec, x: R) -> Vec<f32> {
    let (du, dv) = (uniform_global(e, "du"), uniform_global(e, "dv"));
    (0..e.n)
        .map(|i| {
            (dir_deriv(e, x, 0, i, true) * du).abs() + (dir_deriv(e, x, 0, i, false) * dv).abs()
        })
        .collect()
}

fn uniform_global(e: &Exec, name: &str) -> f32 {
    e.grid
        .get(name)
        .and_then(|v| v.first().copied())
        .unwrap_or(0.0)
}

/// A cubic spline through the values (RISpec: Catmull-Rom unless a basis is named;
/// "linear" joins the values with straight lines).
fn spline(e: &mut Exec, d: R, a: &[R]) {
    let (basis, rest) = if e.comps(a[0]) == 0 {
        (e.str(a[0]).to_string(), &a[1..])
    } else {
        ("catmull-rom".to_string(), a)
    };
    let x = rest[0];
    let knots: Vec<R> = rest[1..].to_vec();
    // The RIB bases by name; any other (and "linear", handled below) is Catmull-Rom's.
    let (m, step) =
        crate::rib::bases::standard_basis(&basis).unwrap_or((crate::rib::bases::CATMULL_ROM, 1));
    let (m, step) = (m.map(|v| v as f32), step as usize);
    let linear = basis == "linear";
    e.map(d, |e, c, i| {
        let k = knots.len();
        let t = e.get(x, 0, i).clamp(0.0, 1.0);
        if linear {
            // The first and last values are control points only (as for Catmull-Rom).
            let segs = k.saturating_sub(3).max(1);
            let f = t * segs as f32;
            let s = (f.floor() as usize).min(segs - 1);
            let u = f - s as f32;
            let v0 = e.get(knots[(s + 1).min(k - 1)], c, i);
            let v1 = e.get(knots[(s + 2).min(k - 1)], c, i);
            return v0 + (v1 - v0) * u;
        }
        if k < 4 {
            return e.get(knots[0], c, i);
        }
        let segs = (k - 4) / step + 1;
        let f = t * segs as f32;
        let s = (f.floor() as usize).min(segs - 1);
        let u = f - s as f32;
        let p: Vec<f32> = (0..4).map(|j| e.get(knots[s * step + j], c, i)).collect();
        // value = [u^3 u^2 u 1] M p
        let us = [u * u * u, u * u, u, 1.0];
        let mut v = 0.0;
        for r in 0..4 {
            for (j, pj) in p.iter().enumerate() {
                v += us[r] * m[r * 4 + j] * pj;
            }
        }
        v
    })
}

/// The rate of change of component `c` of `x` at point `i` along u (or v) per unit of u
/// (or v): central differences inside the grid, one-sided at its edges.
fn dir_deriv(e: &Exec, x: R, c: usize, i: usize, along_u: bool) -> f32 {
    if !e.varying(x) {
        return 0.0;
    }
    let Some((w, h)) = e.grid.shape else {
        return 0.0;
    };
    if w * h != e.n {
        return 0.0;
    }
    let (col, row) = (i % w, i / w);
    let (len, pos, stride) = if along_u { (w, col, 1) } else { (h, row, w) };
    if len < 2 {
        return 0.0;
    }
    let lo = if pos > 0 { i - stride } else { i };
    let hi = if pos + 1 < len { i + stride } else { i };
    let param = if along_u { "u" } else { "v" };
    let dp = match e.grid.get(param) {
        Some(p) if p.len() == e.n => p[hi] - p[lo],
        _ => (hi - lo) as f32 / stride as f32 / (len - 1) as f32,
    };
    if dp == 0.0 {
        0.0
    } else {
        (e.get(x, c, hi) - e.get(x, c, lo)) / dp
    }
}

fn deriv_u(e: &mut Exec, d: R, a: &[R]) {
    let x = a[0];
    e.map(d, |e, c, i| dir_deriv(e, x, c, i, true))
}
fn deriv_v(e: &mut Exec, d: R, a: &[R]) {
    let x = a[0];
    e.map(d, |e, c, i| dir_deriv(e, x, c, i, false))
}
/// Deriv(num, den) = dnum/du / dden/du + dnum/dv / dden/dv (each ratio left out where its
/// denominator is zero).
fn deriv(e: &mut Exec, d: R, a: &[R]) {
    let (x, y) = (a[0], a[1]);
    e.map(d, |e, c, i| {
        safe_div(dir_deriv(e, x, c, i, true), dir_deriv(e, y, 0, i, true))
            + safe_div(dir_deriv(e, x, c, i, false), dir_deriv(e, y, 0, i, false))
    })
}

/// Deterministic: the stream depends on how many random() calls the run has made and
/// on the point, so a grid shades the same every time.
fn random(e: &mut Exec, d: R, _: &[R]) {
    e.random_calls = e.random_calls.wrapping_add(1);
    let counter = e.random_calls.wrapping_mul(0x9e37_79b9);
    e.map(d, |_, c, i| {
        noise::random(counter.wrapping_add(c as u32 * 7919), i as u32)
    })
}

/// noise (KIND 0), pnoise (1), cellnoise (2), each in the argument forms of the table.
fn noise_fn<const KIND: u8>(e: &mut Exec, d: R, a: &[R]) {
    let a = a.to_vec();
    e.map(d, |e, c, i| {
        let seed = c as u32 * 0x2545_f491;
        let mut p = [0f32; 4];
        let mut per = [0f32; 4];
        let mut dims = 0;
        let half = if KIND == 1 { a.len() / 2 } else { a.len() };
        for &r in &a[..half] {
            for k in 0..e.comps(r) {
                p[dims] = e.get(r, k, i);
                dims += 1;
            }
        }
        if KIND == 1 {
            let mut q = 0;
            for &r in &a[half..] {
                for k in 0..e.comps(r) {
                    per[q] = e.get(r, k, i);
                    q += 1;
                }
            }
        }
        let dims = dims.clamp(1, 4);
        match KIND {
            0 => noise::noise(&p[..dims], seed),
            1 => noise::pnoise(&p[..dims], &per[..dims], seed),
            _ => noise::cellnoise(&p[..dims], seed),
        }
    })
}

fn comp_k(e: &mut Exec, d: R, x: R, k: usize) {
    e.map(d, |e, _, i| e.get(x, k, i))
}

fn setcomp_k(e: &mut Exec, dst: R, k: usize, v: R) {
    // dst is the temporary copy of the variable the lowering writes back.
    let n = e.lanes(dst);
    let mut d = e.take(dst);
    for i in 0..n {
        d[k * n + i] = e.get(v, 0, i);
    }
    e.put(dst, d);
}

fn comp(e: &mut Exec, d: R, a: &[R]) {
    let x = a[0];
    if a.len() == 3 {
        let (r, c) = (a[1], a[2]);
        e.map(d, |e, _, i| {
            let k = (e.get(r, 0, i) as usize).min(3) * 4 + (e.get(c, 0, i) as usize).min(3);
            e.get(x, k, i)
        })
    } else {
        let k = a[1];
        e.map(d, |e, _, i| e.get(x, (e.get(k, 0, i) as usize).min(2), i))
    }
}

fn setcomp(e: &mut Exec, _: R, a: &[R]) {
    let dst = a[0];
    let n = e.lanes(dst);
    let mut d = e.take(dst);
    for i in 0..n {
        let (k, v) = if a.len() == 4 {
            (
                (e.get(a[1], 0, i) as usize).min(3) * 4 + (e.get(a[2], 0, i) as usize).min(3),
                e.get(a[3], 0, i),
            )
        } else {
            ((e.get(a[1], 0, i) as usize).min(2), e.get(a[2], 0, i))
        };
        d[k * n + i] = v;
    }
    e.put(dst, d);
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale3(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Distance from q to the segment p0 p1.
fn ptlined(e: &mut Exec, d: R, a: &[R]) {
    let (p0, p1, q) = (a[0], a[1], a[2]);
    e.map(d, |e, _, i| {
        let (p0, p1, q) = (e.get3(p0, i), e.get3(p1, i), e.get3(q, i));
        let seg = sub(p1, p0);
        let l2 = dot(seg, seg);
        let t = if l2 > 0.0 {
            (dot(sub(q, p0), seg) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let v = sub(q, add(p0, scale3(seg, t)));
        dot(v, v).sqrt()
    })
}

/// The rotation matrix of `angle` radians about `axis` (row vectors).
fn rotation(angle: f32, axis: [f32; 3]) -> [f32; 16] {
    let [x, y, z] = normalize(axis);
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    // Column-vector form R, written transposed for row vectors.
    [
        t * x * x + c,
        t * x * y + s * z,
        t * x * z - s * y,
        0.0,
        t * x * y - s * z,
        t * y * y + c,
        t * y * z + s * x,
        0.0,
        t * x * z + s * y,
        t * y * z - s * x,
        t * z * z + c,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    ]
}

fn rotate_point(e: &mut Exec, d: R, a: &[R]) {
    let (q, ang, p0, p1) = (a[0], a[1], a[2], a[3]);
    e.map3(d, |e, i| {
        let (q, p0, p1) = (e.get3(q, i), e.get3(p0, i), e.get3(p1, i));
        let m = rotation(e.get(ang, 0, i), sub(p1, p0));
        add(xform_point(&m, sub(q, p0), 1), p0)
    })
}

fn area(e: &mut Exec, d: R, a: &[R]) {
    let p = a[0];
    let (du, dv) = (uniform_global(e, "du"), uniform_global(e, "dv"));
    e.map(d, |e, _, i| {
        let pu: [f32; 3] = std::array::from_fn(|c| dir_deriv(e, p, c, i, true) * du);
        let pv: [f32; 3] = std::array::from_fn(|c| dir_deriv(e, p, c, i, false) * dv);
        let x = cross(pu, pv);
        dot(x, x).sqrt()
    })
}

fn calculatenormal(e: &mut Exec, d: R, a: &[R]) {
    let p = a[0];
    e.map3(d, |e, i| {
        let pu: [f32; 3] = std::array::from_fn(|c| dir_deriv(e, p, c, i, true));
        let pv: [f32; 3] = std::array::from_fn(|c| dir_deriv(e, p, c, i, false));
        let n = cross(pu, pv);
        // Oriented as the geometric normal is, whatever the surface's handedness.
        let ng = e.grid.at3("Ng", i);
        if dot(n, ng) < 0.0 { scale3(n, -1.0) } else { n }
    })
}

/// RISpec: N flipped, if need be, to point against I (judged by Nref, Ng by default).
fn faceforward(e: &mut Exec, d: R, a: &[R]) {
    let (n, iv) = (a[0], a[1]);
    let nref = a.get(2).copied();
    e.map3(d, |e, i| {
        let nv = e.get3(n, i);
        let r = match nref {
            Some(r) => e.get3(r, i),
            None => match e.grid.get("Ng") {
                Some(_) => e.grid.at3("Ng", i),
                None => nv,
            },
        };
        if dot(e.get3(iv, i), r) > 0.0 {
            scale3(nv, -1.0)
        } else {
            nv
        }
    })
}

pub fn reflect(i: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    sub(i, scale3(n, 2.0 * dot(i, n)))
}

fn refract(i: [f32; 3], n: [f32; 3], eta: f32) -> [f32; 3] {
    let idn = dot(i, n);
    let k = 1.0 - eta * eta * (1.0 - idn * idn);
    if k < 0.0 {
        [0.0; 3]
    } else {
        sub(scale3(i, eta), scale3(n, eta * idn + k.sqrt()))
    }
}

fn refract_fn(e: &mut Exec, d: R, a: &[R]) {
    let (iv, n, eta) = (a[0], a[1], a[2]);
    e.map3(d, |e, i| {
        refract(e.get3(iv, i), e.get3(n, i), e.get(eta, 0, i))
    })
}

/// Kr and Kt by Fresnel's equations for unpolarised light (dielectric), and optionally
/// the reflected and refracted directions.
pub fn fresnel(iv: [f32; 3], n: [f32; 3], eta: f32) -> (f32, f32, [f32; 3], [f32; 3]) {
    let iv = normalize(iv);
    let r = reflect(iv, n);
    let t = refract(iv, n, eta);
    let cos_i = -dot(iv, n);
    if dot(t, t) == 0.0 {
        return (1.0, 0.0, r, t);
    }
    let cos_t = -dot(normalize(t), n);
    // eta = n1 / n2.
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let kr = (0.5 * (rs * rs + rp * rp)).clamp(0.0, 1.0);
    (kr, 1.0 - kr, r, t)
}

fn fresnel_fn(e: &mut Exec, _: R, a: &[R]) {
    let (iv, n, eta) = (a[0], a[1], a[2]);
    let outs: Vec<R> = a[3..].to_vec();
    let lanes = outs.iter().map(|&o| e.lanes(o)).max().unwrap_or(1);
    let mut bufs: Vec<Vec<f32>> = outs.iter().map(|&o| e.take(o)).collect();
    for i in 0..lanes {
        let (kr, kt, r, t) = fresnel(e.get3(iv, i), e.get3(n, i), e.get(eta, 0, i));
        let vals: [&[f32]; 4] = [&[kr], &[kt], &r, &t];
        for (k, b) in bufs.iter_mut().enumerate() {
            let l = b.len() / vals[k].len();
            let li = if l == 1 { 0 } else { i };
            for (c, v) in vals[k].iter().enumerate() {
                b[c * l + li] = *v;
            }
        }
    }
    for (o, b) in outs.iter().zip(bufs) {
        e.put(*o, b);
    }
}

/// A point (w = 1, divided by w after), vector (0: no translation) or normal (2: by the
/// inverse transpose) times a row-vector matrix.
pub fn xform_point(m: &[f32; 16], p: [f32; 3], kind: u8) -> [f32; 3] {
    if kind == 2 {
        let inv = invert(m);
        // n' = n * (M^-1)^T: column j of the inverse.
        return [
            p[0] * inv[0] + p[1] * inv[1] + p[2] * inv[2],
            p[0] * inv[4] + p[1] * inv[5] + p[2] * inv[6],
            p[0] * inv[8] + p[1] * inv[9] + p[2] * inv[10],
        ];
    }
    let w = if kind == 1 { 0.0 } else { 1.0 };
    let x = p[0] * m[0] + p[1] * m[4] + p[2] * m[8] + w * m[12];
    let y = p[0] * m[1] + p[1] * m[5] + p[2] * m[9] + w * m[13];
    let z = p[0] * m[2] + p[1] * m[6] + p[2] * m[10] + w * m[14];
    if kind == 1 {
        return [x, y, z];
    }
    let ww = p[0] * m[3] + p[1] * m[7] + p[2] * m[11] + m[15];
    if ww != 0.0 && ww != 1.0 {
        [x / ww, y / ww, z / ww]
    } else {
        [x, y, z]
    }
}

pub fn invert(m: &[f32; 16]) -> [f32; 16] {
    let d: [f64; 16] = std::array::from_fn(|k| m[k] as f64);
    let inv = glam::DMat4::from_cols_array(&d).inverse();
    let a = inv.to_cols_array();
    std::array::from_fn(|k| if a[k].is_finite() { a[k] as f32 } else { 0.0 })
}

pub fn determinant(m: &[f32; 16]) -> f32 {
    let d: [f64; 16] = std::array::from_fn(|k| m[k] as f64);
    glam::DMat4::from_cols_array(&d).determinant() as f32
}

/// The matrix from "current" to space `name`, warning once for a name not known.
pub fn space_matrix(e: &mut Exec, name: &str) -> [f32; 16] {
    if name == "shader" {
        return e.shader_space;
    }
    match e.grid.space(name) {
        Some(m) => m,
        None => {
            e.warn(format!(
                "unknown coordinate system \"{name}\"; \"current\" used"
            ));
            IDENTITY
        }
    }
}

fn transform(e: &mut Exec, d: R, from: Option<R>, to: Option<R>, p: R, kind: u8) {
    let from_m = match from {
        Some(f) => {
            let name = e.str(f).to_string();
            invert(&space_matrix(e, &name))
        }
        None => IDENTITY,
    };
    let to_m = match to {
        Some(t) => {
            let name = e.str(t).to_string();
            space_matrix(e, &name)
        }
        None => IDENTITY,
    };
    let m = mat_mul(&from_m, &to_m);
    e.map3(d, |e, i| xform_point(&m, e.get3(p, i), kind))
}

fn transform_m(e: &mut Exec, d: R, from: Option<R>, m: R, p: R, kind: u8) {
    let from_m = match from {
        Some(f) => {
            let name = e.str(f).to_string();
            invert(&space_matrix(e, &name))
        }
        None => IDENTITY,
    };
    e.map3(d, |e, i| {
        let mm = mat_mul(&from_m, &e.get16(m, i));
        xform_point(&mm, e.get3(p, i), kind)
    })
}

/// Depth in [0, 1] between the near and far clipping planes.
fn depth(e: &mut Exec, d: R, a: &[R]) {
    let p = a[0];
    let [near, far] = e.grid.clipping;
    e.map(d, |e, _, i| safe_div(e.get(p, 2, i) - near, far - near))
}

/// Colour space conversions to and from RGB.
pub fn to_rgb(space: &str, c: [f32; 3]) -> Option<[f32; 3]> {
    Some(match space {
        "rgb" => c,
        "hsv" => {
            let (h, s, v) = (c[0], c[1], c[2]);
            if s <= 0.0 {
                return Some([v; 3]);
            }
            let h = (h - h.floor()) * 6.0;
            let k = h.floor();
            let f = h - k;
            let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
            match k as i32 {
                0 => [v, t, p],
                1 => [q, v, p],
                2 => [p, v, t],
                3 => [p, q, v],
                4 => [t, p, v],
                _ => [v, p, q],
            }
        }
        "hsl" => {
            let (h, s, l) = (c[0], c[1], c[2]);
            if s <= 0.0 {
                return Some([l; 3]);
            }
            let q = if l < 0.5 {
                l * (1.0 + s)
            } else {
                l + s - l * s
            };
            let p = 2.0 * l - q;
            let f = |t: f32| {
                let t = t - t.floor();
                if t < 1.0 / 6.0 {
                    p + (q - p) * 6.0 * t
                } else if t < 0.5 {
                    q
                } else if t < 2.0 / 3.0 {
                    p + (q - p) * (2.0 / 3.0 - t) * 6.0
                } else {
                    p
                }
            };
            [f(h + 1.0 / 3.0), f(h), f(h - 1.0 / 3.0)]
        }
        "XYZ" | "xyz" => {
            let m = glam::Mat3::from_cols_array(&XYZ_FROM_RGB)
                .transpose()
                .inverse();
            (m * glam::Vec3::from(c)).to_array()
        }
        "xyY" => {
            let [x, y, yy] = c;
            if y == 0.0 {
                return Some([0.0; 3]);
            }
            to_rgb("XYZ", [x * yy / y, yy, (1.0 - x - y) * yy / y])?
        }
        "YIQ" | "yiq" => {
            // The exact inverse of from_rgb's matrix, so that round trips return.
            let m = glam::Mat3::from_cols_array(&YIQ_FROM_RGB)
                .transpose()
                .inverse();
            (m * glam::Vec3::from(c)).to_array()
        }
        _ => return None,
    })
}

pub fn from_rgb(space: &str, c: [f32; 3]) -> Option<[f32; 3]> {
    let [r, g, b] = c;
    Some(match space {
        "rgb" => c,
        "hsv" => {
            let max = r.max(g).max(b);
            let min = r.min(g).min(b);
            let v = max;
            let s = if max > 0.0 { (max - min) / max } else { 0.0 };
            let h = hue(r, g, b, max, min);
            [h, s, v]
        }
        "hsl" => {
            let max = r.max(g).max(b);
            let min = r.min(g).min(b);
            let l = (max + min) / 2.0;
            let s = if max == min {
                0.0
            } else if l <= 0.5 {
                (max - min) / (max + min)
            } else {
                (max - min) / (2.0 - max - min)
            };
            [hue(r, g, b, max, min), s, l]
        }
        "XYZ" | "xyz" => {
            let m = glam::Mat3::from_cols_array(&XYZ_FROM_RGB).transpose();
            (m * glam::Vec3::new(r, g, b)).to_array()
        }
        "xyY" => {
            let [x, y, z] = from_rgb("XYZ", c)?;
            let s = x + y + z;
            if s == 0.0 {
                [0.0; 3]
            } else {
                [x / s, y / s, y]
            }
        }
        "YIQ" | "yiq" => {
            let m = glam::Mat3::from_cols_array(&YIQ_FROM_RGB).transpose();
            (m * glam::Vec3::new(r, g, b)).to_array()
        }
        _ => return None,
    })
}

/// Linear RGB (Rec. 709 primaries, D65 white) to CIE XYZ, rows of the matrix.
const XYZ_FROM_RGB: [f32; 9] = [
    0.412453, 0.357580, 0.180423, 0.212671, 0.715160, 0.072169, 0.019334, 0.119193, 0.950227,
];

/// RGB to YIQ, rows of the matrix (NTSC).
const YIQ_FROM_RGB: [f32; 9] = [
    0.299, 0.587, 0.114, 0.596, -0.274, -0.322, 0.211, -0.523, 0.312,
];

fn hue(r: f32, g: f32, b: f32, max: f32, min: f32) -> f32 {
    let d = max - min;
    if d <= 0.0 {
        return 0.0;
    }
    let h = if max == r {
        (g - b) / d
    } else if max == g {
        2.0 + (b - r) / d
    } else {
        4.0 + (r - g) / d
    } / 6.0;
    if h < 0.0 { h + 1.0 } else { h }
}

fn ctransform(e: &mut Exec, d: R, from: Option<R>, to: R, c: R) {
    let from = from.map_or("rgb".to_string(), |f| e.str(f).to_string());
    let to = e.str(to).to_string();
    for s in [&from, &to] {
        if to_rgb(s, [0.0; 3]).is_none() {
            e.warn(format!(
                "ctransform: unknown colour space \"{s}\"; \"rgb\" used"
            ));
        }
    }
    e.map3(d, |e, i| {
        let rgb = to_rgb(&from, e.get3(c, i)).unwrap_or(e.get3(c, i));
        from_rgb(&to, rgb).unwrap_or(rgb)
    })
}

fn ambient(e: &mut Exec, d: R, _: &[R]) {
    let n = e.n;
    let mut sum = vec![0.0f32; 3 * n];
    for l in e.lights().iter().filter(|l| l.ambient) {
        for c in 0..3 {
            for i in 0..n {
                sum[c * n + i] += l.cl_at(c, i, n);
            }
        }
    }
    e.map(d, |_, c, i| sum[c * n + i])
}

/// Sums `f(L unit towards the light, Cl)` over the non-ambient lights that reach each
/// point within 90 degrees of `axis` (RISpec's `illuminance(P, N, PI/2)`).
fn light_sum(e: &mut Exec, d: R, axis: R, mut f: impl FnMut(&Exec, usize, [f32; 3]) -> f32) {
    let n = e.n;
    e.lights();
    let lights = e.light_results.take().unwrap_or_default();
    let mut sum = vec![0.0f32; 3 * n];
    for l in lights.iter().filter(|l| !l.ambient) {
        for i in 0..n {
            if !l.reaches(i) || !e.mask[i] {
                continue;
            }
            let lv = normalize([-l.l_at(0, i, n), -l.l_at(1, i, n), -l.l_at(2, i, n)]);
            let ax = e.get3(axis, i);
            // cos(PI/2) in floats is a hair below zero, which RISpec's loop admits.
            if dot(lv, ax) < -4.4e-8 * dot(ax, ax).sqrt() {
                continue;
            }
            let k = f(e, i, lv);
            for c in 0..3 {
                sum[c * n + i] += l.cl_at(c, i, n) * k;
            }
        }
    }
    e.light_results = Some(lights);
    e.map(d, |_, c, i| sum[c * n + i])
}

fn diffuse(e: &mut Exec, d: R, a: &[R]) {
    let nr = a[0];
    light_sum(e, d, nr, |e, i, l| dot(l, e.get3(nr, i)))
}

pub fn specular_brdf(l: [f32; 3], n: [f32; 3], v: [f32; 3], rough: f32) -> f32 {
    let h = normalize(add(l, v));
    dot(n, h).max(0.0).powf(1.0 / rough.max(1e-4))
}

fn specular(e: &mut Exec, d: R, a: &[R]) {
    let (nr, vr, rr) = (a[0], a[1], a[2]);
    light_sum(e, d, nr, |e, i, l| {
        specular_brdf(l, e.get3(nr, i), e.get3(vr, i), e.get(rr, 0, i))
    })
}

fn phong(e: &mut Exec, d: R, a: &[R]) {
    let (nr, vr, sr) = (a[0], a[1], a[2]);
    light_sum(e, d, nr, |e, i, l| {
        let r = reflect(
            scale3(normalize(e.get3(vr, i)), -1.0),
            normalize(e.get3(nr, i)),
        );
        dot(r, l).max(0.0).powf(e.get(sr, 0, i))
    })
}

/// texture, environment, shadow, bump: no texture files are read; each names the file
/// once in a warning and gives `default`.
fn lookup(e: &mut Exec, d: R, a: &[R], what: &str, default: f32) {
    let name = e.str(a[0]).to_string();
    e.warn(format!(
        "{what}(\"{name}\"): Streak reads no texture files; {default} is used"
    ));
    e.map(d, |_, _, _| default)
}

fn lightsource(e: &mut Exec, d: R, a: &[R]) {
    let name = e.str(a[0]).to_string();
    let out = a[1];
    let found = e
        .current_light
        .and_then(|k| e.light_results.as_ref()?.get(k))
        .and_then(|l| l.outputs.iter().find(|o| o.0 == name))
        // A value of another size than the variable's is not the one asked for.
        .filter(|o| o.1 == e.comps(out))
        .map(|o| o.2.clone());
    let ok = match found {
        Some(v) if !v.is_empty() => {
            e.load(out, &v);
            true
        }
        _ => false,
    };
    e.map(d, |_, _, _| ok as i32 as f32)
}

/// `surface("name", v)`: the surface's parameter `name`, in a light (as the surface had it
/// when it asked for its lights) or an atmosphere (as the surface left it).
fn surface_message(e: &mut Exec, d: R, a: &[R]) {
    message(e, d, a, ShaderKind::Surface)
}

/// `displacement("name", v)`: the displacement's parameter `name` as it left it, in the
/// surface, its lights and the atmosphere.
fn displacement_message(e: &mut Exec, d: R, a: &[R]) {
    message(e, d, a, ShaderKind::Displacement)
}

/// A parameter of the shader of kind `from` that ran (or runs) on these points.
fn message(e: &mut Exec, d: R, a: &[R], from: ShaderKind) {
    let name = e.str(a[0]).to_string();
    let out = a[1];
    let comps = e.comps(out);
    let found = e
        .messages
        .iter()
        .chain(&e.grid.messages)
        .find(|m| m.from == from && m.name == name && m.comps == comps)
        .map(|m| m.vals.clone());
    let ok = match found {
        Some(v) if !v.is_empty() && comps > 0 => {
            e.load(out, &v);
            true
        }
        _ => false,
    };
    e.map(d, |_, _, _| ok as i32 as f32)
}

fn not_found(e: &mut Exec, d: R, _: &[R]) {
    e.map(d, |_, _, _| 0.0)
}

fn renderer_info(e: &mut Exec, d: R, a: &[R]) {
    let name = e.str(a[0]).to_string();
    let out = a[1];
    let ok = if name == "renderer" && e.comps(out) == 0 {
        e.strs[out as usize] = "Streak".into();
        true
    } else {
        false
    };
    e.map(d, |_, _, _| ok as i32 as f32)
}

/// printf's and format's conversions at point `i`: %f %g %e %d %i %s %c %p %m %%.
fn format_lane(e: &Exec, a: &[R], i: usize) -> String {
    let fmt = e.str(a[0]).to_string();
    let mut out = String::new();
    let mut args = a[1..].iter();
    let mut chars = fmt.chars().peekable();
    while let Some(ch) = chars.next() {
        if ch != '%' {
            out.push(ch);
            continue;
        }
        // Flags, width and precision are read and honoured for %f.
        let mut spec = String::new();
        while let Some(&c) = chars.peek() {
            if c.is_ascii_digit() || c == '.' || c == '-' || c == '+' || c == ' ' {
                spec.push(c);
                chars.next();
            } else {
                break;
            }
        }
        let Some(conv) = chars.next() else { break };
        if conv == '%' {
            out.push('%');
            continue;
        }
        let Some(&r) = args.next() else {
            out.push_str("<missing>");
            continue;
        };
        let prec: Option<usize> = spec.split('.').nth(1).and_then(|p| p.parse().ok());
        let num = |x: f32| match (conv, prec) {
            ('d' | 'i', _) => format!("{}", x as i64),
            (_, Some(p)) => format!("{x:.p$}"),
            _ => format!("{x}"),
        };
        if e.comps(r) == 0 {
            out.push_str(e.str(r));
        } else {
            let comps = e.comps(r);
            let parts: Vec<String> = (0..comps).map(|c| num(e.get(r, c, i))).collect();
            out.push_str(&parts.join(" "));
        }
    }
    out
}

fn printf(e: &mut Exec, _: R, a: &[R]) {
    let varying = a.iter().any(|&r| e.varying(r));
    if varying {
        for i in 0..e.n {
            if e.mask[i] {
                let s = format_lane(e, a, i);
                e.printed.push(s);
            }
        }
    } else {
        let s = format_lane(e, a, 0);
        e.printed.push(s);
    }
}

/// The signatures named `name`.
pub fn named(name: &str) -> impl Iterator<Item = &'static Sig> {
    BUILTINS.iter().filter(move |s| s.name == name)
}

pub fn exists(name: &str) -> bool {
    BUILTINS.iter().any(|s| s.name == name)
}
