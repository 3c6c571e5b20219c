//! Message passing: lights and atmospheres reading the surface's parameters with
//! `surface("name", v)`, and the surface reading the displacement's with
//! `displacement("name", v)`.

use crate::helpers::render_with_shaders;

/// `body` rendered at 16 x 16 with the shaders `files`: its pixels and messages.
fn render(files: &[(&str, &str)], body: &str) -> (Vec<[f32; 4]>, Vec<String>) {
    let (f, msgs) = render_with_shaders(files, 16, 16, body);
    (f.result.image.rgba, msgs)
}

const SQUARE: &str = "Translate 0 0 5\nPatch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]";

#[test]
fn a_light_reads_the_surface_parameters() {
    // The light's colour is the surface's Kd, and whether it was found; a name the
    // surface does not have is not found and leaves the variable alone.
    let light = "light peek() {
        float k = -1, m = 0.5;
        float found = surface(\"Kd\", k);
        float missing = surface(\"nothing\", m);
        solar(vector(0, 0, 1), 0) { Cl = color(k, found, m + missing); }
    }";
    let surf = "surface lit(float Kd = 0.25;) {
        Oi = 1; Ci = 0;
        illuminance(P) { Ci += Cl; }
    }";
    let (img, msgs) = render(
        &[("peek.sl", light), ("lit.sl", surf)],
        &format!("LightSource \"peek\" 1\nSurface \"lit\" \"Kd\" [0.4]\n{SQUARE}"),
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    for p in &img {
        assert!(
            (p[0] - 0.4).abs() < 1e-6 && (p[1] - 1.0).abs() < 1e-6 && (p[2] - 0.5).abs() < 1e-6,
            "{p:?}"
        );
    }
}

#[test]
fn an_atmosphere_reads_the_surface_parameters_per_point() {
    // Kd is a varying primitive variable equal to u: the atmosphere's colour is Kd where
    // the surface found it, blue where it did not.
    let atmo = "volume showkd() {
        float k = 0;
        if (surface(\"Kd\", k) == 1) Ci = color(k, 0, 0); else Ci = color(0, 0, 1);
        Oi = 1;
    }";
    let surf = "surface flat(float Kd = 0.25;) { Oi = 1; Ci = 0; }";
    let (img, msgs) = render(
        &[("showkd.sl", atmo), ("flat.sl", surf)],
        &format!(
            "Atmosphere \"showkd\"\nSurface \"flat\"\n{SQUARE} \"varying float Kd\" [0 1 0 1]"
        ),
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    for y in 1..15usize {
        for x in 1..15usize {
            let p = img[y * 16 + x];
            let u = (x as f32 + 0.5) / 16.0;
            assert!(
                (p[0] - u).abs() < 1.0 / 16.0 && p[2] == 0.0,
                "({x}, {y}): {p:?} against u {u}"
            );
        }
    }
}

#[test]
fn the_surface_reads_the_displacement_parameters() {
    let disp = "displacement still(float amp = 0.2;) { P = P; }";
    let surf = "surface readdisp() {
        float k = -1;
        float found = displacement(\"amp\", k);
        Oi = 1; Ci = color(k, found, 0);
    }";
    let (img, msgs) = render(
        &[("still.sl", disp), ("readdisp.sl", surf)],
        &format!("Displacement \"still\" \"amp\" [0.3]\nSurface \"readdisp\"\n{SQUARE}"),
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    for p in &img {
        assert!(
            (p[0] - 0.3).abs() < 1e-6 && (p[1] - 1.0).abs() < 1e-6,
            "{p:?}"
        );
    }
}
