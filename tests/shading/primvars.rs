//! Primitive variables reaching the shader parameters of their names, of every class and
//! declared type, against the values they take analytically over the surface.

use streak::session::RenderedFrame;

use crate::helpers::render_with_shaders;

/// `body` rendered with the shader `src` written as `name.sl` (`render_with_shaders`).
fn render(name: &str, src: &str, w: u32, h: u32, body: &str) -> (RenderedFrame, Vec<String>) {
    render_with_shaders(&[(&format!("{name}.sl"), src)], w, h, body)
}

const SHOW: &str = "surface show(float f = 0.3; color c = 0; float w[2] = {0, 0};
        point q = 0;) {
    Oi = 1;
    Ci = color(f, comp(c, 1), (w[0] + w[1]) * zcomp(q) / 5);
}";

/// A square patch over the whole view at depth 5; u runs with x, v with y.
const SQUARE: &str = "Translate 0 0 5\nPatch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]";

/// Every pixel (x, y) not on the image's border against `want(u, v)` at its centre; the
/// largest difference. Flat-shaded micropolygons of a quarter pixel and 16 samples a
/// pixel leave about 1/(4 w) of u between a sample and its micropolygon's centre.
fn worst(f: &RenderedFrame, want: impl Fn(f32, f32) -> [f32; 3]) -> f32 {
    let img = &f.result.image;
    let (w, h) = (img.width as usize, img.height as usize);
    let mut worst = 0.0f32;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let u = (x as f32 + 0.5) / w as f32;
            // Raster y runs down; v (and camera y) up.
            let v = 1.0 - (y as f32 + 0.5) / h as f32;
            let p = img.rgba[y * w + x];
            let e = want(u, v);
            for c in 0..3 {
                worst = worst.max((p[c] - e[c]).abs());
            }
            assert!((p[3] - 1.0).abs() < 1e-5, "alpha at ({x}, {y}): {p:?}");
        }
    }
    worst
}

#[test]
fn varying_vertex_constant_and_point_variables_reach_their_parameters() {
    let body = format!(
        "Surface \"show\"\n{SQUARE} \"varying float f\" [0 1 0 1] \
         \"vertex color c\" [0 0 0  0 0 0  0 1 0  0 1 0] \"constant float[2] w\" [0.25 0.5] \
         \"constant point q\" [0 0 0]"
    );
    let (f, msgs) = render("show", SHOW, 32, 32, &body);
    assert!(msgs.is_empty(), "{msgs:?}");
    // f = u, c's green = v, and the object origin is 5 from the eye in camera space:
    // blue = (0.25 + 0.5) * 5 / 5.
    let d = worst(&f, |u, v| [u, v, 0.75]);
    assert!(d < 1.0 / 32.0, "largest difference {d}");
}

#[test]
fn facevarying_and_uniform_variables_follow_their_faces() {
    // Two faces side by side: uniform f is each face's own; facevarying c runs up the left
    // face only (the right face's corners are all 0.5).
    let body = "Surface \"show\"\nTranslate 0 0 5\n\
        PointsPolygons [4 4] [0 1 4 3  1 2 5 4] \
        \"P\" [-1 -1 0  0 -1 0  1 -1 0  -1 1 0  0 1 0  1 1 0] \"uniform float f\" [0.2 0.8] \
        \"facevarying color c\" [0 0 0  0 0 0  0 1 0  0 1 0  \
        0 0.5 0  0 0.5 0  0 0.5 0  0 0.5 0]";
    let (f, msgs) = render("show", SHOW, 32, 32, body);
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    // The two columns either side of x = 0 mix both faces.
    for y in 1..31usize {
        for x in (1..31usize).filter(|&x| x != 15 && x != 16) {
            let p = img.rgba[y * 32 + x];
            let v = 1.0 - (y as f32 + 0.5) / 32.0;
            let e = if x < 16 { [0.2, v] } else { [0.8, 0.5] };
            assert!(
                (p[0] - e[0]).abs() < 1e-5 && (p[1] - e[1]).abs() < 1.0 / 32.0,
                "({x}, {y}): {p:?} against {e:?}"
            );
        }
    }
}

#[test]
fn a_variable_of_the_wrong_type_is_warned_about_and_the_default_kept() {
    let src = "surface show(float f = 0.3; uniform float g = 0.6;) {
        Oi = 1; Ci = color(f, g, 0);
    }";
    let body = format!(
        "Surface \"show\"\n{SQUARE} \"varying color f\" [0 0 0  1 1 1  0 0 0  1 1 1] \
         \"varying float g\" [0 1 0 1] \"varying float nobody\" [0 1 0 1]"
    );
    let (f, msgs) = render("show", src, 16, 16, &body);
    let has = |s: &[&str]| msgs.iter().any(|m| s.iter().all(|p| m.contains(p)));
    assert!(
        has(&[
            "test.rib:",
            "Patch: primitive variable \"f\" (varying color)",
            "parameter \"f\" (uniform float) of surface shader \"show\"",
            "keeps its default"
        ]),
        "{msgs:?}"
    );
    assert!(
        has(&["\"g\"", "declared uniform", "keeps its default"]),
        "{msgs:?}"
    );
    // A name no shader has is unused, as before; the refused ones are not called unused.
    assert!(has(&["`nobody` is not used"]), "{msgs:?}");
    assert!(
        !has(&["`f` is not used"]) && !has(&["`g` is not used"]),
        "{msgs:?}"
    );
    let d = worst(&f, |_, _| [0.3, 0.6, 0.0]);
    assert!(d < 1e-5, "largest difference {d}");
}

#[test]
fn a_displacement_shader_takes_its_variables_too() {
    // The displacement moves each point towards the eye by `lift`, which runs with u; the
    // surface shows the depth it sees, so the image is 1 - lift / 4 across.
    let disp = "displacement lift(float lift = 0;) {
        P += point(0, 0, -lift); N = calculatenormal(P);
    }";
    let (f, msgs) = render_with_shaders(
        &[
            ("lift.sl", disp),
            (
                "depth.sl",
                "surface depth() { Oi = 1; Ci = color(zcomp(P) / 5); }",
            ),
        ],
        32,
        32,
        &format!(
            "Attribute \"displacementbound\" \"sphere\" [1]\nDisplacement \"lift\"\n\
             Surface \"depth\"\n{SQUARE} \"varying float lift\" [0 1 0 1]"
        ),
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let dd = worst(&f, |u, _| [(5.0 - u) / 5.0; 3]);
    assert!(dd < 1.0 / 32.0, "largest difference {dd}");
}
