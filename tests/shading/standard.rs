//! The standard shaders (shaders/*.sl) against analytic answers on synthetic grids.

use crate::helpers::*;
use streak::internals::sl::Instance;

fn ci(r: &streak::internals::sl::RunResult) -> Vec<[f32; 3]> {
    (0..r.n).map(|i| r.at3("Ci", i).unwrap()).collect()
}

fn norm(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[test]
fn every_standard_shader_compiles() {
    for name in [
        "constant",
        "matte",
        "metal",
        "shinymetal",
        "plastic",
        "paintedplastic",
        "ambientlight",
        "distantlight",
        "pointlight",
        "spotlight",
        "depthcue",
        "fog",
        "bumpy",
        "defaultsurface",
    ] {
        standard(name);
    }
}

#[test]
fn matte_under_a_distant_light_follows_lamberts_cosine_law() {
    let g = sphere_cap(24, 16, 1.0, 5.0, 1.5);
    let matte = instance(&standard("matte"), &[("Kd", f(&[0.8]))]);
    for to in [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.3, -0.5, 1.0]] {
        let light = instance(
            &standard("distantlight"),
            &[("to", f(&to)), ("intensity", f(&[1.5]))],
        );
        let r = shade(&matte, &g, &[&light]);
        let c = ci(&r);
        let l = norm([-to[0] as f64, -to[1] as f64, -to[2] as f64]);
        for (i, got) in c.iter().enumerate() {
            let n = g.at3("N", i);
            let n = [n[0] as f64, n[1] as f64, n[2] as f64];
            // matte turns N towards the eye (faceforward): past the limb it is dark.
            let p = g.at3("P", i);
            let n = if dot(n, [p[0] as f64, p[1] as f64, p[2] as f64]) > 0.0 {
                [-n[0], -n[1], -n[2]]
            } else {
                n
            };
            let want = 0.8 * 1.5 * dot(n, l).max(0.0);
            for k in 0..3 {
                assert!(
                    (got[k] as f64 - want).abs() < 1e-5,
                    "to {to:?} point {i}: {} vs {want}",
                    got[k]
                );
            }
        }
    }
}

#[test]
fn ambient_and_point_lights() {
    let g = plane(11, 11, 5.0, 2.0);
    let matte = instance(&standard("matte"), &[]);
    let amb = instance(
        &standard("ambientlight"),
        &[
            ("intensity", f(&[0.3])),
            ("lightcolor", f(&[1.0, 0.5, 0.0])),
        ],
    );
    let r = shade(&matte, &g, &[&amb]);
    for c in ci(&r) {
        assert!(close(c[0], 0.3, 1e-6) && close(c[1], 0.15, 1e-6) && c[2] == 0.0);
    }
    // A point light at the eye: cos / d^2, with cos = 5 / d.
    let pl = instance(&standard("pointlight"), &[("intensity", f(&[10.0]))]);
    let r = shade(&matte, &g, &[&pl]);
    for (i, c) in ci(&r).iter().enumerate() {
        let p = g.at3("P", i);
        let d2 = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) as f64;
        let want = 10.0 * (5.0 / d2.sqrt()) / d2;
        assert!(
            (c[0] as f64 - want).abs() < 1e-5 * want,
            "{i}: {} {want}",
            c[0]
        );
    }
}

#[test]
fn plastics_highlight_is_where_the_normal_meets_the_half_vector() {
    // A row of points along x on the plane z = 5 (the middle row of three), lit from
    // L = normalize(a, 0, -1): the mirror direction of the eye meets L at x = 5a.
    let g = plane(501, 3, 5.0, 2.5);
    let a = 0.2f64;
    let plastic = instance(
        &standard("plastic"),
        &[
            ("Ka", f(&[0.0])),
            ("Kd", f(&[0.0])),
            ("Ks", f(&[1.0])),
            ("roughness", f(&[0.05])),
        ],
    );
    let light = instance(
        &standard("distantlight"),
        &[("to", f(&[-a as f32, 0.0, 1.0]))],
    );
    let r = shade(&plastic, &g, &[&light]);
    let c = ci(&r);
    let row = 501..1002;
    let (best, _) = row
        .clone()
        .map(|i| (i, c[i][0]))
        .fold((0, -1.0), |b, x| if x.1 > b.1 { x } else { b });
    let x = g.at3("P", best)[0] as f64;
    assert!(
        (x - 5.0 * a).abs() <= 0.0101,
        "highlight at {x}, want {}",
        5.0 * a
    );
    assert!(c[best][0] > 0.99);
    // And everywhere, the Blinn lobe of RISpec's specularbrdf.
    let l = norm([a, 0.0, -1.0]);
    for i in row {
        let p = g.at3("P", i);
        let v = norm([-p[0] as f64, -p[1] as f64, -p[2] as f64]);
        let h = norm([l[0] + v[0], l[1] + v[1], l[2] + v[2]]);
        let want = dot([0.0, 0.0, -1.0], h).max(0.0).powf(1.0 / 0.05);
        assert!(
            (c[i][0] as f64 - want).abs() < 2e-5,
            "{i}: {} {want}",
            c[i][0]
        );
    }
}

#[test]
fn spotlight_cone_edges() {
    // A spotlight at the eye looking down +z onto the plane z = 5; matte with Kd = 1.
    let g = plane(701, 3, 5.0, 3.5);
    let matte = instance(&standard("matte"), &[]);
    let spot = instance(
        &standard("spotlight"),
        &[
            ("coneangle", f(&[30f32.to_radians()])),
            ("conedeltaangle", f(&[5f32.to_radians()])),
            ("intensity", f(&[25.0])),
        ],
    );
    let r = shade(&matte, &g, &[&spot]);
    let c = ci(&r);
    let (cos_out, cos_in) = (30f64.to_radians().cos(), 25f64.to_radians().cos());
    let mut inside = 0;
    let mut edge = 0;
    let mut outside = 0;
    for i in 701..1402 {
        let p = g.at3("P", i);
        let d = ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) as f64).sqrt();
        let cosang = 5.0 / d;
        let want = if cosang < cos_out {
            outside += 1;
            0.0
        } else {
            let t = ((cosang - cos_out) / (cos_in - cos_out)).clamp(0.0, 1.0);
            if t < 1.0 {
                edge += 1;
            } else {
                inside += 1;
            }
            let smooth = t * t * (3.0 - 2.0 * t);
            // cos^beam / d^2, times the surface's cosine (also 5 / d).
            25.0 * cosang.powi(2) / (d * d) * smooth * cosang
        };
        assert!(
            (c[i][0] as f64 - want).abs() < 1e-5,
            "x {}: {} vs {want}",
            p[0],
            c[i][0]
        );
    }
    assert!(
        inside > 100 && edge > 50 && outside > 100,
        "{inside} {edge} {outside}"
    );
}

#[test]
fn constant_metal_and_defaultsurface() {
    let mut g = plane(5, 5, 5.0, 1.0);
    g.set3("Cs", &vec![[0.2, 0.4, 0.6]; 25]);
    g.set3("Os", &vec![[0.5, 0.5, 0.5]; 25]);
    let r = shade(&instance(&standard("constant"), &[]), &g, &[]);
    for i in 0..25 {
        assert_eq!(r.at3("Ci", i).unwrap(), [0.1, 0.2, 0.3]);
        assert_eq!(r.at3("Oi", i).unwrap(), [0.5, 0.5, 0.5]);
    }
    // defaultsurface: Cs (0.2 + 0.8 |cos|) times Os.
    let r = shade(&instance(&standard("defaultsurface"), &[]), &g, &[]);
    for i in 0..25 {
        let p = g.at3("P", i);
        let cos = 5.0 / (p[0] * p[0] + p[1] * p[1] + 25.0).sqrt();
        let c = r.at3("Ci", i).unwrap();
        assert!(close(c[0], 0.5 * 0.2 * (0.2 + 0.8 * cos), 1e-5));
    }
    // metal under a light along the view axis: Ks * Cs * (N.H)^(1/r), H from L and V.
    let light = instance(&standard("distantlight"), &[]);
    let r = shade(
        &instance(&standard("metal"), &[("Ka", f(&[0.0]))]),
        &g,
        &[&light],
    );
    for i in 0..25 {
        let p = g.at3("P", i);
        let v = norm([-p[0] as f64, -p[1] as f64, -p[2] as f64]);
        let h = norm([v[0], v[1], v[2] - 1.0]);
        let want = 0.5 * 0.2 * (-h[2]).max(0.0).powf(10.0);
        assert!((r.at3("Ci", i).unwrap()[0] as f64 - want).abs() < 1e-6);
    }
}

#[test]
fn without_textures_painted_plastic_is_plastic_and_shinymetal_is_metal() {
    let g = sphere_cap(12, 8, 1.0, 4.0, 1.2);
    let light = instance(
        &standard("pointlight"),
        &[("from", f(&[1.0, 1.0, 0.0])), ("intensity", f(&[9.0]))],
    );
    let pairs = [("paintedplastic", "plastic"), ("shinymetal", "metal")];
    for (a, b) in pairs {
        let ra = shade(&instance(&standard(a), &[]), &g, &[&light]);
        let rb = shade(&instance(&standard(b), &[]), &g, &[&light]);
        assert_eq!(ci(&ra), ci(&rb), "{a} vs {b}");
    }
}

#[test]
fn fog_and_depthcue() {
    let mut g = plane(5, 1, 2.0, 1.0);
    g.set3("Ci", &[[1.0, 1.0, 1.0]; 5]);
    g.set3("Oi", &[[1.0, 1.0, 1.0]; 5]);
    let fog = instance(
        &standard("fog"),
        &[("distance", f(&[4.0])), ("background", f(&[0.0, 0.0, 1.0]))],
    );
    let r = shade(&fog, &g, &[]);
    for i in 0..5 {
        let p = g.at3("P", i);
        let d = 1.0 - (-(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() / 4.0).exp();
        let c = r.at3("Ci", i).unwrap();
        assert!(close(c[0], 1.0 - d, 1e-5) && close(c[2], 1.0, 1e-5));
    }
    g.clipping = [1.0, 3.0];
    let dc = instance(&standard("depthcue"), &[]);
    let r = shade(&dc, &g, &[]);
    // depth of z = 2 between 1 and 3 is 0.5: halfway to black.
    assert!(close(r.at3("Ci", 2).unwrap()[0], 0.5, 1e-6));
}

#[test]
fn bumpy_without_a_texture_leaves_the_surface() {
    let g = plane(6, 6, 5.0, 1.0);
    let r = shade(&instance(&standard("bumpy"), &[]), &g, &[]);
    for i in 0..36 {
        assert_eq!(r.at3("P", i).unwrap(), g.at3("P", i));
        let n = r.at3("N", i).unwrap();
        assert!(n[2] < 0.0 && n[0].abs() < 1e-6);
    }
}

#[test]
fn instance_parameters_are_checked() {
    let m = standard("matte");
    let mut i = Instance::new(m);
    assert!(
        i.set("Kd", f(&[1.0, 2.0]))
            .unwrap_err()
            .contains("2 values given, 1 needed")
    );
    assert!(
        i.set("Kx", f(&[1.0]))
            .unwrap_err()
            .contains("no parameter \"Kx\"")
    );
    assert!(
        i.set("Kd", streak::internals::sl::run::Value::Str("a".into()))
            .is_err()
    );
}
