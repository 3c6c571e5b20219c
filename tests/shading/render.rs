//! Shaders in the renderer: `.sl` found along the shader searchpath, run a grid at a time,
//! against the built-in shaders (a different implementation of the same formulas) and
//! against analytic images.

use streak::session::{RenderedFrame, render_rib};

fn shaders_dir() -> String {
    format!("{}/shaders", env!("CARGO_MANIFEST_DIR"))
}

fn render(src: &str) -> (RenderedFrame, Vec<String>) {
    let (mut frames, d) = render_rib(src.as_bytes(), "test.rib", 1);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(d.errors, 0, "{msgs:?}");
    assert_eq!(frames.len(), 1);
    (frames.remove(0), msgs)
}

fn scene(search: Option<&str>, lights: &str, body: &str) -> String {
    let sp = search.map_or(String::new(), |s| {
        format!("Option \"searchpath\" \"shader\" [\"{s}\"]\n")
    });
    format!(
        "{sp}Format 48 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\n{lights}\n{body}\nWorldEnd\n"
    )
}

fn max_diff(a: &RenderedFrame, b: &RenderedFrame) -> f32 {
    let (pa, pb) = (&a.result.image.rgba, &b.result.image.rgba);
    pa.iter()
        .zip(pb)
        .map(|(p, q)| (0..4).map(|k| (p[k] - q[k]).abs()).fold(0.0, f32::max))
        .fold(0.0, f32::max)
}

fn lit_pixels(f: &RenderedFrame) -> usize {
    f.result.image.rgba.iter().filter(|p| p[0] > 0.05).count()
}

#[test]
fn sl_matte_renders_as_the_built_in_matte() {
    let lights = "LightSource \"ambientlight\" 1 \"intensity\" [0.1]\nLightSource \"distantlight\" 2 \"to\" [0.4 -0.5 1]";
    let body =
        "Color [0.9 0.6 0.3]\nSurface \"matte\" \"Kd\" [0.8]\nTranslate 0 0 5\nSphere 1 -1 1 360";
    let (builtin, _) = render(&scene(None, lights, body));
    let (sl, _) = render(&scene(Some(&shaders_dir()), lights, body));
    assert!(lit_pixels(&builtin) > 200);
    let d = max_diff(&builtin, &sl);
    assert!(d < 2e-5, "largest difference {d}");
}

#[test]
fn sl_plastic_and_lights_render_as_the_built_in_ones() {
    let lights = "LightSource \"pointlight\" 1 \"from\" [2 2 0] \"intensity\" [20]\n\
        LightSource \"spotlight\" 2 \"from\" [0 0 0] \"to\" [0 0 1] \"coneangle\" [0.15] \"intensity\" [30]";
    let body = "Surface \"plastic\" \"roughness\" [0.2] \"specularcolor\" [1 0.5 0.5]\nTranslate 0 0 5\nSphere 1 -1 1 360";
    let (builtin, _) = render(&scene(None, lights, body));
    let (sl, _) = render(&scene(Some(&shaders_dir()), lights, body));
    let d = max_diff(&builtin, &sl);
    assert!(d < 1e-4, "largest difference {d}");
}

#[test]
fn a_vertex_variable_reaches_the_parameter_of_its_name() {
    let lights = "LightSource \"distantlight\" 1";
    let body = "Surface \"matte\"\nTranslate 0 0 4\n\
        Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0] \"varying float Kd\" [0 1 0 1]";
    let (builtin, _) = render(&scene(None, lights, body));
    let (sl, msgs) = render(&scene(Some(&shaders_dir()), lights, body));
    assert!(msgs.is_empty(), "{msgs:?}");
    let d = max_diff(&builtin, &sl);
    assert!(d < 2e-5, "largest difference {d}");
    // Kd runs from 0 at the left to 1 at the right.
    let img = &sl.result.image;
    let row = (img.height / 2) as usize * img.width as usize;
    assert!(img.rgba[row + 12][0] < img.rgba[row + 36][0]);
}

#[test]
fn a_shader_reads_world_space_and_its_parameters() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("halves.sl"),
        "surface halves(color left = 0; color right = 1;) {
            point Pw = transform(\"world\", P);
            Oi = 1;
            Ci = xcomp(Pw) < 0 ? left : right;
        }",
    )
    .unwrap();
    // The camera is moved right by 0.5: the world's x = 0 is left of the image centre.
    let src = format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 40 20 1\nPixelSamples 1 1\nProjection \"orthographic\"\n\
         ScreenWindow -2 2 -1 1\nTranslate -0.5 0 0\nWorldBegin\n\
         Surface \"halves\" \"color left\" [1 0 0] \"right\" [0 0 1]\n\
         Translate 0 0 5\nPatch \"bilinear\" \"P\" [-2 -1 0  2 -1 0  -2 1 0  2 1 0]\nWorldEnd\n",
        dir.path().display()
    );
    let (f, msgs) = render(&src);
    let img = &f.result.image;
    let row = 10 * 40;
    // World x = 0 is at camera x = -0.5: pixel column 15 of 40 across [-2, 2].
    for x in 0..40 {
        let p = img.rgba[row + x];
        let cx = -2.0 + (x as f32 + 0.5) * 0.1;
        let world_x = cx + 0.5;
        // The patch covers camera x in [-2.5, 1.5]; its edge pixels are partly covered.
        if cx > 1.3 {
            continue;
        }
        if world_x < -0.35 {
            assert!(p[0] > 0.99 && p[2] < 0.01, "column {x}: {p:?}");
        } else if world_x > 0.35 {
            assert!(p[2] > 0.99 && p[0] < 0.01, "column {x}: {p:?} {msgs:?}");
        }
    }
}

#[test]
fn another_renderers_compiled_shader_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("wood.slo"), [1u8, 2, 3]).unwrap();
    let src = scene(
        Some(&dir.path().display().to_string()),
        "",
        "Surface \"wood\"\nSphere 1 -1 1 360",
    );
    let (_, d) = render_rib(src.as_bytes(), "test.rib", 1);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert!(
        msgs.iter()
            .any(|m| m.contains("wood.slo` is compiled for another renderer, give the .sl")),
        "{msgs:?}"
    );
}

#[test]
fn a_shader_that_does_not_compile_is_reported_with_its_place() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("broken.sl"),
        "surface broken() {\n  Ci = Cs +;\n}\n",
    )
    .unwrap();
    let src = scene(
        Some(&dir.path().display().to_string()),
        "",
        "Surface \"broken\"\nSphere 1 -1 1 360",
    );
    let (frames, d) = render_rib(src.as_bytes(), "test.rib", 1);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert!(
        msgs.iter()
            .any(|m| m.contains("broken.sl:2:12: error: expected an expression")),
        "{msgs:?}"
    );
    // The render goes on with the default surface.
    assert_eq!(frames.len(), 1);
}

#[test]
fn an_atmosphere_shader_fogs_the_surface() {
    let lights = "";
    let body = "Atmosphere \"fog\" \"distance\" [4] \"background\" [0 0 1]\nSurface \"constant\"\n\
        Translate 0 0 4\nPatch \"bilinear\" \"P\" [-3 -3 0  3 -3 0  -3 3 0  3 3 0]";
    let (f, msgs) = render(&scene(Some(&shaders_dir()), lights, body));
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    let centre = img.rgba[(img.height / 2 * img.width + img.width / 2) as usize];
    // At the centre the eye is 4 away: a share 1 - e^-1 of the background.
    let d = 1.0 - (-1.0f32).exp();
    assert!((centre[0] - (1.0 - d)).abs() < 0.01, "{centre:?}");
    assert!((centre[2] - 1.0).abs() < 0.01, "{centre:?}");
    // Further out the fog is thicker.
    let corner = img.rgba[(2 * img.width + 2) as usize];
    assert!(corner[0] < centre[0] - 0.01, "{corner:?} {centre:?}");
}

#[test]
fn dpdu_and_dpdv_follow_the_surface() {
    let dir = tempfile::tempdir().unwrap();
    // On the patch P = (4u - 2, 2v - 1, 0) + (0, 0, 5), dPdu runs along x and dPdv along
    // y, and a step of du and dv spans one micropolygon, whatever the dicing (du and dv
    // are each grid's share of the patch's u and v).
    std::fs::write(
        dir.path().join("tangents.sl"),
        "surface tangents() {
            Ci = color(xcomp(normalize(dPdu)), ycomp(normalize(dPdv)),
                       abs(ycomp(dPdu)) + abs(xcomp(dPdv)));
            Oi = color(length(dPdu * du - Du(P) * du) + length(dPdv * dv - Dv(P) * dv));
        }",
    )
    .unwrap();
    let src = scene(
        Some(&dir.path().display().to_string()),
        "",
        "Surface \"tangents\"\nTranslate 0 0 5\nPatch \"bilinear\" \"P\" [-2 -1 0  2 -1 0  -2 1 0  2 1 0]",
    );
    let (f, _) = render(&src);
    let img = &f.result.image;
    let p = img.rgba[(img.height / 2 * img.width + img.width / 2) as usize];
    assert!(
        (p[0] - 1.0).abs() < 1e-4 && (p[1] - 1.0).abs() < 1e-4 && p[2].abs() < 1e-4,
        "{p:?}"
    );
    // dPdu and dPdv are the derivatives Du(P) and Dv(P) take: Oi = 0 (alpha 0 here).
    assert!(p[3].abs() < 1e-4, "{p:?}");
}

#[test]
fn shader_images_are_the_same_for_any_thread_count() {
    let lights = "LightSource \"pointlight\" 1 \"from\" [2 2 0] \"intensity\" [20]";
    let body = "Surface \"plastic\"\nTranslate 0 0 5\nSphere 1 -1 1 360\n\
        Translate 0.5 0.5 -1\nSurface \"matte\"\nSphere 0.3 -0.3 0.3 360";
    let src = scene(Some(&shaders_dir()), lights, body);
    let one = render_rib(src.as_bytes(), "test.rib", 1).0.remove(0);
    let two = render_rib(src.as_bytes(), "test.rib", 2).0.remove(0);
    assert_eq!(one.result.image.rgba, two.result.image.rgba);
}
