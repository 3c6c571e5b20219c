//! Built-in shaders and lights against their formulas, and the image options (exposure,
//! quantize, display modes, extra displays, framebuffer) read back from the files.

use crate::common::{render_ok, streak};

const N: u32 = 32;

/// A white plane filling an orthographic view at depth 5, facing the camera.
fn plane_scene(lights: &str, surface: &str) -> String {
    format!(
        "Format {N} {N} 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 2 2\n\
         PixelFilter \"box\" 1 1\nWorldBegin\n{lights}\nSurface {surface}\n\
         Polygon \"P\" [-2 -2 5  2 -2 5  2 2 5  -2 2 5]\nWorldEnd\n"
    )
}

fn pixel(f: &streak::session::RenderedFrame, x: u32, y: u32) -> [f32; 4] {
    f.result.image.rgba[(y * N + x) as usize]
}

/// Raster pixel centre to the plane point (x, y, 5).
fn plane_point(x: u32, y: u32) -> (f64, f64) {
    (
        (x as f64 + 0.5) / N as f64 * 2.0 - 1.0,
        1.0 - (y as f64 + 0.5) / N as f64 * 2.0,
    )
}

#[test]
fn spotlight_follows_its_cone_and_beam_distribution() {
    let (cone, delta, beam, intensity) = (10f64.to_radians(), 3f64.to_radians(), 3.0, 40.0);
    let light = format!(
        "LightSource \"spotlight\" 1 \"from\" [0 0 0] \"to\" [0 0 1] \"intensity\" [{intensity}] \
         \"coneangle\" [{cone}] \"conedeltaangle\" [{delta}] \"beamdistribution\" [{beam}]"
    );
    let f = render_ok(&plane_scene(&light, "\"matte\" \"Ka\" [0]"), 2);
    let (mut inner, mut outside) = (0, 0);
    for y in 0..N {
        for x in 0..N {
            let (px, py) = plane_point(x, y);
            let d = (px * px + py * py + 25.0).sqrt();
            let cosang = 5.0 / d;
            let ang = cosang.acos();
            let v = pixel(&f, x, y)[0] as f64;
            if ang < cone - delta - 0.02 {
                // Fully inside: intensity cos^beam / d^2, times N.L (also cos).
                let want = intensity * cosang.powf(beam) / (d * d) * cosang;
                assert!(
                    (v - want).abs() < 0.01 * want + 1e-3,
                    "({x}, {y}): {v} vs {want}"
                );
                inner += 1;
            } else if ang > cone + 0.02 {
                assert!(v.abs() < 1e-6, "({x}, {y}) outside the cone: {v}");
                outside += 1;
            }
        }
    }
    assert!(
        inner > 100 && outside > 50,
        "{inner} inside, {outside} outside"
    );
}

#[test]
fn illuminate_turns_lights_off_and_on() {
    let lights = "LightSource \"distantlight\" 1 \"from\" [0 0 0] \"to\" [0 0 1] \"intensity\" [0.25]\n\
                  LightSource \"distantlight\" 2 \"from\" [0 0 0] \"to\" [0 0 1] \"intensity\" [0.5]";
    let both = render_ok(&plane_scene(lights, "\"matte\""), 1);
    let one = render_ok(
        &plane_scene(&format!("{lights}\nIlluminate 1 0"), "\"matte\""),
        1,
    );
    let none = render_ok(
        &plane_scene(
            &format!("{lights}\nIlluminate 1 0\nIlluminate 2 0"),
            "\"matte\"",
        ),
        1,
    );
    let back = render_ok(
        &plane_scene(
            &format!("{lights}\nIlluminate 1 0\nIlluminate 1 1"),
            "\"matte\"",
        ),
        1,
    );
    assert!((pixel(&both, 16, 16)[0] - 0.75).abs() < 1e-5);
    assert!((pixel(&one, 16, 16)[0] - 0.5).abs() < 1e-5);
    assert!(pixel(&none, 16, 16)[0].abs() < 1e-6);
    assert!((pixel(&back, 16, 16)[0] - 0.75).abs() < 1e-5);
}

#[test]
fn metal_and_shinymetal_follow_the_blinn_highlight() {
    // Light from the camera: the highlight is where the normal faces the eye, which for an
    // orthographic view of a flat plane is everywhere; with the light tilted far off, none.
    let ambient = "LightSource \"ambientlight\" 1 \"intensity\" [0.2]";
    for name in ["metal", "shinymetal"] {
        let f = render_ok(
            &plane_scene(
                &format!(
                    "{ambient}\nLightSource \"distantlight\" 2 \"from\" [0 0 0] \"to\" [0 0 1]"
                ),
                &format!("\"{name}\" \"Ka\" [1] \"Ks\" [1] \"roughness\" [0.1]"),
            ),
            1,
        );
        // Half vector along the normal: specular 1, plus ambient 0.2.
        assert!(
            (pixel(&f, 16, 16)[0] - 1.2).abs() < 1e-4,
            "{name}: {:?}",
            pixel(&f, 16, 16)
        );
        let g = render_ok(
            &plane_scene(
                &format!(
                    "{ambient}\nLightSource \"distantlight\" 2 \"from\" [0 0 0] \"to\" [1 0 0.2]"
                ),
                &format!("\"{name}\" \"Ka\" [1] \"Ks\" [1] \"roughness\" [0.1]"),
            ),
            1,
        );
        // Tilted, the highlight falls off as (N.H)^(1 / roughness); metal has no diffuse.
        let l = glam::DVec3::new(-1.0, 0.0, -0.2).normalize();
        let h = (l + glam::DVec3::new(0.0, 0.0, -1.0)).normalize();
        let want = 0.2 + h.z.abs().powf(10.0);
        assert!(
            (pixel(&g, 16, 16)[0] as f64 - want).abs() < 1e-3,
            "{name}: {:?} vs {want}",
            pixel(&g, 16, 16)
        );
    }
}

#[test]
fn debug_views_show_normals_and_texture_coordinates() {
    // A unit sphere seen orthographically: its outward normal at a pixel is known.
    let src = format!(
        "Format {N} {N} 1\nProjection \"orthographic\"\nScreenWindow -1.2 1.2 -1.2 1.2\nPixelSamples 2 2\n\
         PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"showN\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n"
    );
    let f = render_ok(&src, 1);
    for (x, y) in [(16, 16), (6, 16), (20, 8), (25, 22)] {
        let (px, py) = plane_point(x, y);
        let (px, py) = (px * 1.2, py * 1.2);
        let n = glam::DVec3::new(px, py, -(1.0 - px * px - py * py).sqrt());
        let p = pixel(&f, x, y);
        for c in 0..3 {
            let want = n[c] * 0.5 + 0.5;
            assert!(
                (p[c] as f64 - want).abs() < 0.03,
                "({x}, {y}) channel {c}: {p:?} vs {n}"
            );
        }
    }
    let src = format!(
        "Format {N} {N} 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 2 2\n\
         PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"showst\"\n\
         Patch \"bilinear\" \"P\" [-1 -1 5  1 -1 5  -1 1 5  1 1 5]\nWorldEnd\n"
    );
    let f = render_ok(&src, 1);
    for (x, y) in [(3, 20), (16, 16), (28, 5)] {
        let p = pixel(&f, x, y);
        let (s, t) = plane_point(x, y);
        let (s, t) = ((s + 1.0) / 2.0, (t + 1.0) / 2.0);
        assert!(
            (p[0] as f64 - s).abs() < 0.04 && (p[1] as f64 - t).abs() < 0.04,
            "({x}, {y}): {p:?} vs {s}, {t}"
        );
    }
}

/// Renders `rib` with the CLI in a temporary folder; returns the folder.
fn render_files(rib: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.rib"), rib).unwrap();
    let o = streak(&["render", "s.rib"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
}

fn grey(display: &str, extra: &str, v: f64) -> String {
    format!(
        "{display}\nFormat 8 8 1\n{extra}\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n\
         PixelSamples 1 1\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nColor [{v} {v} {v}]\n\
         Polygon \"P\" [-2 -2 5  2 -2 5  2 2 5  -2 2 5]\nWorldEnd\n"
    )
}

fn exr_channels(path: &std::path::Path) -> Vec<(String, Vec<f32>)> {
    use exr::prelude::*;
    let img = read_all_flat_layers_from_file(path).unwrap();
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect()
}

#[test]
fn exposure_applies_gain_then_gamma() {
    let dir = render_files(&grey(
        "Display \"e.exr\" \"file\" \"rgba\"",
        "Exposure 2 2",
        0.18,
    ));
    let ch = exr_channels(&dir.path().join("e.exr"));
    let want = (2.0f32 * 0.18).powf(0.5);
    for (name, vals) in &ch {
        let expect = if name == "A" { 1.0 } else { want };
        assert!(
            vals.iter().all(|v| (v - expect).abs() < 1e-5),
            "{name}: {:?}",
            &vals[..2]
        );
    }
}

#[test]
fn quantize_without_dither_rounds_every_pixel_alike() {
    let dir = render_files(&grey(
        "Display \"q.png\" \"file\" \"rgb\"",
        "Quantize \"rgba\" 255 0 255 0",
        0.5,
    ));
    let img = image::open(dir.path().join("q.png")).unwrap().to_rgb8();
    // 0.5 * 255 = 127.5 rounds to 128, with no noise to move it.
    assert!(
        img.pixels().all(|p| p[0] == 128),
        "{:?}",
        img.pixels().next()
    );
    // A float file quantized to 0..4095 in steps: values are multiples of 1/4095.
    let dir = render_files(&grey(
        "Display \"q.exr\" \"file\" \"rgb\"",
        "Quantize \"rgba\" 4095 0 4095 0",
        0.3,
    ));
    for (_, vals) in exr_channels(&dir.path().join("q.exr")) {
        let k = (0.3f32 * 4095.0).round() / 4095.0;
        assert!(
            vals.iter().all(|v| (v - k).abs() < 1e-6),
            "{:?}",
            &vals[..2]
        );
    }
}

#[test]
fn display_modes_choose_the_channels_and_extra_displays_add_files() {
    let displays = "Display \"main.exr\" \"file\" \"rgbaz\"\nDisplay \"+alpha.exr\" \"file\" \"a\"\n\
                    Display \"+depth.exr\" \"file\" \"z\"\nDisplay \"+colour.exr\" \"file\" \"rgb\"";
    let dir = render_files(&grey(displays, "", 0.5));
    let names = |f: &str| -> Vec<String> {
        let mut v: Vec<String> = exr_channels(&dir.path().join(f))
            .into_iter()
            .map(|c| c.0)
            .collect();
        v.sort();
        v
    };
    assert_eq!(names("main.exr"), ["A", "B", "G", "R", "Z"]);
    assert_eq!(names("alpha.exr"), ["A"]);
    assert_eq!(names("depth.exr"), ["Z"]);
    assert_eq!(names("colour.exr"), ["B", "G", "R"]);
    let z = exr_channels(&dir.path().join("depth.exr")).remove(0).1;
    assert!(z.iter().all(|&d| (d - 5.0).abs() < 1e-4), "{:?}", &z[..2]);
}

#[test]
fn framebuffer_writes_a_png_and_says_so_once() {
    let dir = tempfile::tempdir().unwrap();
    let rib = grey("Display \"fb\" \"framebuffer\" \"rgb\"", "", 0.5);
    std::fs::write(dir.path().join("s.rib"), format!("{rib}{rib}")).unwrap();
    let o = streak(&["render", "s.rib"], dir.path());
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("no framebuffer window").count(), 1, "{err}");
    assert!(dir.path().join("fb.png").is_file());
}

#[test]
fn an_unknown_display_mode_is_a_located_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.rib"),
        grey("Display \"x.exr\" \"file\" \"rgbq\"", "", 0.5),
    )
    .unwrap();
    let o = streak(&["render", "s.rib"], dir.path());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown mode \"rgbq\""), "{err}");
    // It lists the modes there are, each of which renders.
    let list = err.split("(Streak has ").nth(1).expect("a list of modes");
    let modes: Vec<&str> = list[..list.find(')').unwrap()].split(", ").collect();
    assert_eq!(modes, ["rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"]);
    for mode in modes {
        let display = format!("Display \"x.exr\" \"file\" \"{mode}\"");
        std::fs::write(dir.path().join("s.rib"), grey(&display, "", 0.5)).unwrap();
        let o = streak(&["render", "s.rib"], dir.path());
        assert!(
            o.status.success(),
            "{mode}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// J1 by its integral form, (1/π) ∫₀^π cos(τ − x sin τ) dτ, with Simpson's rule.
fn bessel_j1(x: f64) -> f64 {
    let n = 2000;
    let h = std::f64::consts::PI / n as f64;
    let f = |t: f64| (t - x * t.sin()).cos();
    let mut sum = f(0.0) + f(std::f64::consts::PI);
    for i in 1..n {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0 / std::f64::consts::PI
}

#[test]
fn pixel_filter_bessel_spreads_a_pixel_by_the_jinc() {
    // One white pixel-sized square at the centre of a 15×15 frame: each pixel's value is
    // the filter integrated over the square, divided by its integral over the plane. The
    // ratio of a neighbour to the centre is then independent of that normalisation.
    let n = 15;
    let scene = format!(
        "Format {n} {n} 1\nProjection \"orthographic\"\nScreenWindow 0 {n} -{n} 0\n\
         PixelSamples 16 16\nPixelFilter \"bessel\" 6.49 6.49\nTranslate 0 0 5\nScale 1 -1 1\n\
         WorldBegin\nSurface \"constant\"\nPolygon \"P\" [7 7 0  8 7 0  8 8 0  7 8 0]\nWorldEnd\n"
    );
    let (frames, d) = streak::session::render_rib(scene.as_bytes(), "bessel.rib", 2);
    assert_eq!(d.warnings, 0, "{:?}", d.items);
    let img = &frames[0].result.image;
    let at = |x: usize, y: usize| img.rgba[y * n + x][0] as f64;
    // The jinc averaged over the unit square around each offset, on a lattice.
    let jinc = |r: f64| {
        let x = std::f64::consts::PI * r;
        if x < 1e-9 {
            1.0
        } else {
            2.0 * bessel_j1(x) / x
        }
    };
    let averaged = |dx: f64, dy: f64| {
        let m = 12;
        let mut s = 0.0;
        for j in 0..m {
            for i in 0..m {
                let (u, v) = (
                    dx + (i as f64 + 0.5) / m as f64 - 0.5,
                    dy + (j as f64 + 0.5) / m as f64 - 0.5,
                );
                s += jinc((u * u + v * v).sqrt());
            }
        }
        s / (m * m) as f64
    };
    let centre = at(7, 7);
    assert!(centre > 0.0);
    for (dx, dy) in [(1, 0), (0, 1), (1, 1), (2, 0)] {
        let got = at(7 + dx, 7 + dy) / centre;
        let want = averaged(dx as f64, dy as f64) / averaged(0.0, 0.0);
        assert!(
            (got - want).abs() < 0.03,
            "offset ({dx}, {dy}): {got} against {want}"
        );
    }
    // Between the jinc's first and second zeros (1.22 and 2.23 pixels) its ring is
    // negative, which no positive filter gives.
    assert!(at(8, 8) < 0.0, "{}", at(8, 8));
}
