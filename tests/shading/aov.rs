//! Arbitrary output variables (`Display "+name.exr" "exr" "varname"`) against the values
//! they take analytically, against the colour they are composited and filtered with, and
//! their failure paths; and string primitive variables reaching string parameters.

use std::process::Command;

use streak::session::RenderedFrame;

// The frames here are `helpers::render_in_square`'s.
use crate::helpers::render_in_square as render;

/// Output variable `name`'s values at pixel `(x, y)` of a rendered frame.
fn aov<'a>(f: &'a RenderedFrame, name: &str, x: usize, y: usize) -> &'a [f32] {
    let r = &f.result;
    let a = r
        .aovs
        .list
        .iter()
        .find(|a| a.name == name)
        .unwrap_or_else(|| panic!("no output {name} in {:?}", r.aovs));
    let k = r.image.aov_width;
    let at = (y * r.image.width as usize + x) * k + a.at;
    &r.image.aov[at..at + a.comps]
}

/// A shader writing the colour ramp (s, t, 0.25) to an output and its colour Cs * Os.
const RAMP: &str = "surface ramp(output varying color ramp = 0; output varying float f = 0;) {
    ramp = color(s, t, 0.25);
    f = 0.7;
    Oi = Os;
    Ci = Cs * Oi;
}";

/// A square patch over the whole view at depth 5; u (and s) runs with x, v (and t) up.
const SQUARE: &str = "Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]";

#[test]
fn an_output_colour_ramp_is_its_analytic_value_at_every_pixel() {
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (32, 32),
        "PixelFilter \"box\" 1 1\nDisplay \"main.exr\" \"exr\" \"rgba\"\n\
         Display \"+ramp.exr\" \"exr\" \"ramp\"",
        &format!("Surface \"ramp\"\nTranslate 0 0 5\n{SQUARE}"),
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let mut worst = 0.0f32;
    for y in 0..32 {
        for x in 0..32 {
            let v = aov(&f, "ramp", x, y);
            // The box filter averages the pixel's samples: the mean of a linear ramp over
            // the pixel is its value at the centre. Flat-shaded micropolygons of a
            // quarter pixel leave up to an eighth of a pixel's step (1/32) between them.
            let s = (x as f32 + 0.5) / 32.0;
            let t = 1.0 - (y as f32 + 0.5) / 32.0;
            worst = worst.max((v[0] - s).abs()).max((v[1] - t).abs());
            assert!((v[2] - 0.25).abs() < 1e-6, "({x}, {y}): {v:?}");
        }
    }
    assert!(worst < 0.25 / 32.0 + 1e-5, "largest difference {worst}");
}

/// Opaque and half-transparent, moving and still, shader and built-in surfaces over
/// one another and over the background.
fn mixed_scene() -> String {
    "LightSource \"distantlight\" 1\n\
     AttributeBegin\nSurface \"ramp\"\nColor [0.9 0.3 0.2]\nOpacity [0.5 0.4 0.6]\n\
     Translate 0 0 4\nPatch \"bilinear\" \"P\" [-0.8 -0.8 0  0.3 -0.8 0  -0.8 0.3 0  0.3 0.3 0]\n\
     AttributeEnd\n\
     AttributeBegin\nSurface \"plastic\"\nColor [0.2 0.5 0.9]\n\
     MotionBegin [0 1]\nTranslate -0.3 0 6\nTranslate 0.4 0.1 6\nMotionEnd\n\
     Sphere 0.6 -0.6 0.6 360\nAttributeEnd\n\
     AttributeBegin\nSurface \"ramp\"\nColor [0.1 0.8 0.3]\nTranslate 0.3 -0.2 7\n\
     Rotate 30 0 0 1\nPatch \"bilinear\" \"P\" [-0.6 -0.6 0  0.6 -0.6 0  -0.6 0.6 0  0.6 0.6 0]\n\
     AttributeEnd"
        .to_string()
}

/// The output `Ci` of `mixed_scene` against its colour, bit for bit, under `filter`.
fn ci_output_is_the_colour(filter: &str) {
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (40, 30),
        &format!(
            "{filter}\nDisplay \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+ci.exr\" \"exr\" \"Ci\""
        ),
        &mixed_scene(),
        2,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    let (mut partial, mut lit) = (0, 0);
    for y in 0..30 {
        for x in 0..40 {
            let p = img.rgba[y * 40 + x];
            let v = aov(&f, "Ci", x, y);
            for c in 0..3 {
                assert_eq!(
                    p[c].to_bits(),
                    v[c].to_bits(),
                    "({x}, {y}) {p:?} against {v:?}"
                );
            }
            partial += usize::from(p[3] > 0.01 && p[3] < 0.99);
            lit += usize::from(p[0] > 0.01);
        }
    }
    // The scene does have edges, transparency and colour to compare.
    assert!(
        partial > 40 && lit > 200,
        "{partial} partial, {lit} lit pixels"
    );
}

#[test]
fn an_output_of_ci_is_the_image_exactly_with_a_narrow_filter() {
    ci_output_is_the_colour("PixelFilter \"gaussian\" 2 2");
}

#[test]
fn an_output_of_ci_is_the_image_exactly_with_a_wide_filter() {
    ci_output_is_the_colour("PixelFilter \"catmull-rom\" 4 4");
}

#[test]
fn outputs_composite_through_a_half_transparent_surface_exactly() {
    // A half-transparent red square before an opaque blue one, each writing its colour
    // premultiplied (Ci = Cs * Oi, as `ramp` writes it) and a float f = 0.7 that it does
    // not premultiply. Over every sample: Ci = 0.5 red + 0.5 blue; an opaque point's f
    // counts through what is in front: 0.7 + (1 - 0.5) * 0.7.
    let body = format!(
        "Surface \"ramp\"\nAttributeBegin\nColor [1 0 0]\nOpacity [0.5 0.5 0.5]\n\
         Translate 0 0 4\n{SQUARE}\nAttributeEnd\n\
         AttributeBegin\nColor [0 0 1]\nTranslate 0 0 6\n{SQUARE}\nAttributeEnd"
    );
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (16, 16),
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+cs.exr\" \"exr\" \"Ci\"\n\
         Display \"+oi.exr\" \"exr\" \"Oi\"\nDisplay \"+f.exr\" \"exr\" \"float f\"",
        &body,
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    for y in 0..16 {
        for x in 0..16 {
            let (ci, oi, fv) = (aov(&f, "Ci", x, y), aov(&f, "Oi", x, y), aov(&f, "f", x, y));
            for (got, want) in ci.iter().zip([0.5, 0.0, 0.5]) {
                assert!((got - want).abs() < 1e-6, "({x}, {y}) Ci {ci:?}");
            }
            // Oi composited as a premultiplied value: 0.5 + 0.5 * 1.
            for got in oi {
                assert!((got - 1.0).abs() < 1e-6, "({x}, {y}) Oi {oi:?}");
            }
            assert!((fv[0] - 1.05).abs() < 1e-6, "({x}, {y}) f {fv:?}");
        }
    }
}

#[test]
fn an_output_is_weighted_by_coverage_as_the_colour_is() {
    // An opaque square over the left half of the view (its edge on a pixel boundary),
    // and a disc whose edge cuts pixels: f = 0.7 on both is 0.7 times the pixel's alpha.
    let body = "Surface \"ramp\"\nTranslate 0 0 5\n\
        Patch \"bilinear\" \"P\" [-1 -1 0  0 -1 0  -1 1 0  0 1 0]\n\
        Translate 0.5 0 0\nDisk 0 0.3 360";
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (20, 20),
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+f.exr\" \"exr\" \"f\"",
        body,
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    let mut partial = 0;
    for y in 0..20 {
        for x in 0..20 {
            let a = img.rgba[y * 20 + x][3];
            let v = aov(&f, "f", x, y)[0];
            assert!((v - 0.7 * a).abs() < 1e-6, "({x}, {y}): f {v}, alpha {a}");
            // Away from the edges (the gaussian reaches a pixel past the square's edge
            // at x = 10 and the disc's, from x = 12 to 18 and y = 7 to 13), whole pixels
            // are full or empty.
            let clear = x == 19 || (x == 11 && !(6..14).contains(&y));
            if (1..19).contains(&y) && (x < 9 || clear) {
                let want = if x < 9 { 0.7 } else { 0.0 };
                assert!((v - want).abs() < 1e-6, "({x}, {y}): {v}");
            }
            partial += usize::from(a > 0.05 && a < 0.95);
        }
    }
    assert!(partial > 8, "{partial} partly covered pixels");
}

#[test]
fn outputs_are_the_same_for_one_and_two_threads() {
    let run = |threads| {
        render(
            &[("ramp.sl", RAMP)],
            (40, 30),
            "Shutter 0 1\nDisplay \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+ramp.exr\" \"exr\" \"ramp\"\n\
             Display \"+n.exr\" \"exr\" \"N\"\nDisplay \"+s.exr\" \"exr\" \"s\"",
            &mixed_scene(),
            threads,
        )
        .0
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.result.aovs, b.result.aovs);
    assert_eq!(a.result.aovs.width, 7);
    let bits = |f: &RenderedFrame| {
        f.result
            .image
            .aov
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(a.result.image.aov.iter().any(|&v| v != 0.0));
}

#[test]
fn a_moving_surface_output_has_its_colour_coverage() {
    // A constant opaque square sliding across half the view over the shutter: f = 0.7
    // is 0.7 times the blurred alpha, and Cs is the colour (Ci = Cs * Os, Os = 1) at
    // every pixel, both through the moving hider.
    let body = format!(
        "Surface \"ramp\"\nColor [0.3 0.6 0.9]\nMotionBegin [0 1]\nTranslate -0.6 0 5\n\
         Translate 0.4 0 5\nMotionEnd\nScale 0.4 0.4 1\n{SQUARE}"
    );
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (32, 16),
        "Shutter 0 1\nDisplay \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+f.exr\" \"exr\" \"f\"\n\
         Display \"+cs.exr\" \"exr\" \"Cs\"",
        &body,
        2,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    let mut blurred = 0;
    for y in 0..16 {
        for x in 0..32 {
            let p = img.rgba[y * 32 + x];
            let v = aov(&f, "f", x, y)[0];
            assert!(
                (v - 0.7 * p[3]).abs() < 1e-6,
                "({x}, {y}): f {v}, alpha {}",
                p[3]
            );
            let cs = aov(&f, "Cs", x, y);
            for c in 0..3 {
                assert!(
                    (cs[c] - p[c]).abs() < 1e-6,
                    "({x}, {y}): Cs {cs:?}, colour {p:?}"
                );
            }
            blurred += usize::from(p[3] > 0.1 && p[3] < 0.9);
        }
    }
    // The slide (a unit of the view, 16 pixels) blurs the square's two vertical edges.
    assert!(blurred > 40, "{blurred} blurred pixels");
}

#[test]
fn an_output_no_shader_writes_is_zero_with_a_warning_at_its_display() {
    let (f, msgs) = render(
        &[("ramp.sl", RAMP)],
        (8, 8),
        "Display \"main.exr\" \"exr\" \"rgba\"\nDeclare \"nope\" \"varying color\"\n\
         Display \"+nope.exr\" \"exr\" \"nope\"",
        &format!("Surface \"ramp\"\nTranslate 0 0 5\n{SQUARE}"),
        1,
    );
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].contains("test.rib:9:")
            && msgs[0].contains("warning")
            && msgs[0].contains("Display \"nope.exr\"")
            && msgs[0].contains("\"nope\""),
        "{}",
        msgs[0]
    );
    assert!(f.result.image.aov.iter().all(|&v| v == 0.0));
    assert!(f.result.image.rgba.iter().all(|p| p[3] > 0.99));
}

/// Runs `streak render` on `rib` (written as `scene.rib` beside `ramp.sl`) in a fresh
/// folder; returns the folder, whether it succeeded and its standard error.
fn cli(rib: &str) -> (tempfile::TempDir, bool, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ramp.sl"), RAMP).unwrap();
    std::fs::write(dir.path().join("scene.rib"), rib).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_streak"))
        .current_dir(dir.path())
        .args(["render", "--threads", "1", "scene.rib"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (dir, out.status.success(), err)
}

fn cli_scene(displays: &str) -> String {
    format!(
        "Option \"searchpath\" \"shader\" [\"@\"]\nFormat 8 8 1\nProjection \"orthographic\"\n\
         ScreenWindow -1 1 -1 1\n{displays}\nShadingRate 0.25\nWorldBegin\nSurface \"ramp\"\nTranslate 0 0 5\n\
         {SQUARE}\nWorldEnd\n"
    )
}

#[test]
fn the_command_writes_each_output_to_its_own_float_file() {
    let (dir, ok, err) = cli(&cli_scene(
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+ramp.exr\" \"exr\" \"ramp\"\n\
         Display \"+f.exr\" \"exr\" \"f\"\nQuantize \"rgba\" 255 0 255 0.5",
    ));
    assert!(ok, "{err}");
    use streak::internals::output::exr::read_planes;
    let ramp = read_planes(&dir.path().join("ramp.exr")).unwrap();
    let names: Vec<&str> = ramp.channels.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["B", "G", "R"]);
    // Unquantized, whatever Quantize says: s across the 8 pixels' centres.
    let r = &ramp.channels[2].1;
    for x in 0..8 {
        let s = (x as f32 + 0.5) / 8.0;
        assert!((r[3 * 8 + x] - s).abs() < 0.05, "{x}: {}", r[3 * 8 + x]);
    }
    let off_steps = |v: f32| ((v * 255.0) - (v * 255.0).round()).abs() > 1e-3;
    assert!(r.iter().filter(|&&v| off_steps(v)).count() > 32);
    let f = read_planes(&dir.path().join("f.exr")).unwrap();
    assert_eq!(f.channels.len(), 1);
    assert_eq!(f.channels[0].0, "Y");
    // The edge pixels lose a little to the gaussian reaching past the square.
    assert!((f.channels[0].1[3 * 8 + 3] - 0.7).abs() < 1e-6);
}

#[test]
fn an_unknown_mode_is_an_error_naming_the_display() {
    let (dir, ok, err) = cli(&cli_scene(
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+bad.exr\" \"exr\" \"wibble\"",
    ));
    assert!(!ok);
    assert!(
        err.contains(
            "scene.rib:6:1: error: Display \"bad.exr\": unknown mode \"wibble\" (Streak has rgb, "
        ) && err.contains("no declared variable, global or output parameter"),
        "{err}"
    );
    // The other display is still written.
    assert!(dir.path().join("main.exr").exists());
    assert!(!dir.path().join("bad.exr").exists());
}

#[test]
fn an_output_of_a_type_that_cannot_be_output_is_an_error() {
    let (_, ok, err) = cli(&cli_scene(
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+m.exr\" \"exr\" \"matrix m\"",
    ));
    assert!(!ok);
    assert!(
        err.contains("scene.rib:6:1: error: Display \"m.exr\"") && err.contains("a matrix"),
        "{err}"
    );
}

#[test]
fn an_output_to_an_eight_bit_file_is_an_error() {
    let (dir, ok, err) = cli(&cli_scene(
        "Display \"main.exr\" \"exr\" \"rgba\"\nDisplay \"+ramp.png\" \"png\" \"ramp\"",
    ));
    assert!(!ok);
    assert!(
        err.contains("scene.rib:6:1: error: Display \"ramp.png\"") && err.contains("OpenEXR"),
        "{err}"
    );
    assert!(!dir.path().join("ramp.png").exists());
}

/// A shader that branches on a string parameter.
const PICK: &str = "surface pick(string mode = \"none\";) {
    Oi = 1;
    if (mode == \"red\") Ci = color(1, 0, 0);
    else if (mode == \"green\") Ci = color(0, 1, 0);
    else Ci = color(0, 0, 1);
}";

#[test]
fn string_primitive_variables_reach_string_parameters() {
    // Left half: constant "red"; right half: uniform "green"; a strip along the top with
    // none keeps the default (blue).
    let body = "Surface \"pick\"\nTranslate 0 0 5\n\
        Patch \"bilinear\" \"P\" [-1 -1 0  0 -1 0  -1 0.5 0  0 0.5 0] \"constant string mode\" [\"red\"]\n\
        Patch \"bilinear\" \"P\" [0 -1 0  1 -1 0  0 0.5 0  1 0.5 0] \"uniform string mode\" [\"green\"]\n\
        Patch \"bilinear\" \"P\" [-1 0.5 0  1 0.5 0  -1 1 0  1 1 0]";
    let (f, msgs) = render(
        &[("pick.sl", PICK)],
        (16, 16),
        "PixelFilter \"box\" 1 1\nDisplay \"main.exr\" \"exr\" \"rgba\"",
        body,
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    for (x, y, want) in [
        (3, 10, [1.0, 0.0, 0.0]),
        (12, 10, [0.0, 1.0, 0.0]),
        (8, 1, [0.0, 0.0, 1.0]),
    ] {
        let p = img.rgba[y * 16 + x];
        assert_eq!(&p[..3], &want, "({x}, {y})");
    }
}

#[test]
fn strings_that_cannot_bind_are_warned_about_and_keep_the_value() {
    let body = "Surface \"pick\"\nTranslate 0 0 5\n\
        PointsPolygons [4 4] [0 1 4 3  1 2 5 4] \
        \"P\" [-1 -1 0  0 -1 0  1 -1 0  -1 1 0  0 1 0  1 1 0] \
        \"uniform string mode\" [\"red\" \"green\"]\n\
        Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0] \
        \"varying string mode\" [\"red\" \"red\" \"red\" \"red\"]";
    let (f, msgs) = render(
        &[("pick.sl", PICK)],
        (8, 8),
        "Display \"main.exr\" \"exr\" \"rgba\"",
        body,
        1,
    );
    assert_eq!(msgs.len(), 2, "{msgs:?}");
    assert!(
        msgs.iter().any(|m| m.contains("test.rib:11:")
            && m.contains("PointsPolygons: primitive variable \"mode\"")
            && m.contains("faces' values differ")),
        "{msgs:?}"
    );
    assert!(
        msgs.iter().any(|m| m.contains("test.rib:12:")
            && m.contains("Patch: primitive variable \"mode\"")
            && m.contains("varying strings are not supported")),
        "{msgs:?}"
    );
    // Both keep the default: blue.
    let img = &f.result.image;
    assert!(
        img.rgba
            .iter()
            .all(|p| p[0] == 0.0 && p[1] == 0.0 && (p[2] - 1.0).abs() < 1e-5),
        "{:?}",
        img.rgba
    );
}
