//! What real exporters' RIB relies on: state declared outside a frame lasts for every frame
//! and state inside one ends with it (RISpec 3.2, 4.1: FrameEnd restores what FrameBegin
//! saved), lights keep their handles whatever their shader, newer renderers' requests are
//! warnings with stand-ins, and misspelt shader parameters are named.

use streak::session::{RenderedFrame, render_rib};

fn render(src: &str) -> (Vec<RenderedFrame>, Vec<String>, usize) {
    let (frames, d) = render_rib(src.as_bytes(), "test.rib", 2);
    let msgs = d.items.iter().map(|x| x.to_string()).collect();
    (frames, msgs, d.errors)
}

/// The red channel at the image centre.
fn centre_red(f: &RenderedFrame) -> f32 {
    let img = &f.result.image;
    let (w, h) = (f.options.xres as usize, f.options.yres as usize);
    img.rgba[(h / 2) * w + w / 2][0]
}

const CAMERA: &str = "Format 16 16 1\nProjection \"orthographic\"\nPixelSamples 2 2\n";

/// A frame that draws a matte square filling the view, lit by whatever lights are on.
fn lit_frame(n: i32, before_world: &str) -> String {
    format!(
        "FrameBegin {n}\n{CAMERA}{before_world}WorldBegin\nSurface \"matte\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\nFrameEnd\n"
    )
}

#[test]
fn a_light_declared_outside_the_frames_lights_every_frame() {
    // Matte under an ambient light of intensity 0.5 alone is exactly 0.5 wherever the
    // surface covers the pixel (Ka = Kd = 1, Cs = 1).
    let src = format!(
        "LightSource \"ambientlight\" 1 \"intensity\" [0.5]\n{}{}{}",
        lit_frame(1, ""),
        lit_frame(2, ""),
        lit_frame(3, "")
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert_eq!(frames.len(), 3);
    for f in &frames {
        assert!(
            (centre_red(f) - 0.5).abs() < 1e-5,
            "{} in a frame",
            centre_red(f)
        );
    }
}

#[test]
fn a_light_declared_inside_a_frame_ends_with_it() {
    let src = format!(
        "{}{}",
        lit_frame(1, "LightSource \"ambientlight\" 7 \"intensity\" [0.5]\n"),
        lit_frame(2, "Illuminate 7 1\n")
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(frames.len(), 2);
    assert!((centre_red(&frames[0]) - 0.5).abs() < 1e-5);
    // Frame 2 has no light at all: matte is black.
    assert_eq!(centre_red(&frames[1]), 0.0);
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(
        msgs.iter()
            .any(|m| m.contains("Illuminate: no light with handle 7")),
        "{msgs:?}"
    );
}

#[test]
fn a_world_light_ends_with_its_world_and_an_outer_one_stays() {
    // Two worlds in one frame: the first has its own light, the second only the outer one.
    let world = |extra: &str| {
        format!(
            "WorldBegin\n{extra}Surface \"matte\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\n"
        )
    };
    let src = format!(
        "{CAMERA}LightSource \"ambientlight\" 1 \"intensity\" [0.25]\nFrameBegin 1\n{}{}FrameEnd\n",
        world("LightSource \"ambientlight\" 2 \"intensity\" [0.5]\n"),
        world("")
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert!((centre_red(&frames[0]) - 0.75).abs() < 1e-5);
    assert!((centre_red(&frames[1]) - 0.25).abs() < 1e-5);
}

#[test]
fn attributes_and_options_set_in_a_frame_revert_at_frame_end() {
    let src = format!(
        "Color [0.5 0.5 0.5]\nFrameBegin 1\n{CAMERA}Color [1 0 0]\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\nFrameEnd\nFrameBegin 2\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\nFrameEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert_eq!(centre_red(&frames[0]), 1.0);
    // Frame 2: the colour from outside the frames, and the default Format (640x480),
    // since frame 1's Format ended with it.
    assert_eq!(frames[1].options.xres, 640);
    assert!((centre_red(&frames[1]) - 0.5).abs() < 1e-6);
}

#[test]
fn an_object_defined_outside_the_frames_is_there_in_every_frame() {
    let frame = |n: i32| {
        format!(
            "FrameBegin {n}\n{CAMERA}WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nObjectInstance \"square\"\nWorldEnd\nFrameEnd\n"
        )
    };
    let src = format!(
        "ObjectBegin \"square\"\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nObjectEnd\n{}{}",
        frame(1),
        frame(2)
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    for f in &frames {
        assert_eq!(centre_red(f), 1.0);
    }
}

#[test]
fn an_object_defined_in_a_frame_ends_with_it() {
    let src = format!(
        "FrameBegin 1\n{CAMERA}ObjectBegin 3\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nObjectEnd\nWorldBegin\nTranslate 0 0 5\nObjectInstance 3\nWorldEnd\nFrameEnd\nFrameBegin 2\nWorldBegin\nObjectInstance 3\nWorldEnd\nFrameEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(frames.len(), 2);
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(msgs[0].contains("test.rib:15:1: error: ObjectInstance: no object with handle 3"));
}

#[test]
fn an_inline_archive_outside_the_frames_is_there_in_every_frame() {
    let frame = |n: i32| {
        format!(
            "FrameBegin {n}\n{CAMERA}WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nReadArchive \"sq\"\nWorldEnd\nFrameEnd\n"
        )
    };
    let src = format!(
        "ArchiveBegin \"sq\"\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nArchiveEnd\n{}{}",
        frame(1),
        frame(2)
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert!(frames.iter().all(|f| centre_red(f) == 1.0));
}

#[test]
fn a_light_of_an_unknown_shader_keeps_its_handle_and_gives_no_light() {
    let src = format!(
        "{CAMERA}WorldBegin\nLightSource \"windowlight\" 4 \"intensity\" [3]\nLightSource \"ambientlight\" 5 \"intensity\" [0.5]\nIlluminate 4 0\nIlluminate 4 1\nSurface \"matte\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert!(
        msgs.iter()
            .any(|m| m.contains("warning") && m.contains("\"windowlight\"")),
        "{msgs:?}"
    );
    // Only the ambient light gives light.
    assert!((centre_red(&frames[0]) - 0.5).abs() < 1e-5);
}

#[test]
fn an_area_light_has_a_handle_and_a_warning() {
    let src = format!(
        "{CAMERA}WorldBegin\nAttributeBegin\nAreaLightSource \"arealight\" \"key\" \"intensity\" [2]\nSphere 1 -1 1 360\nAttributeEnd\nIlluminate \"key\" 1\nLightSource \"ambientlight\" 5 \"intensity\" [0.5]\nSurface \"matte\"\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert!(
        msgs.iter()
            .any(|m| m.contains("AreaLightSource") && m.contains("warning")),
        "{msgs:?}"
    );
    assert_eq!(frames.len(), 1);
}

#[test]
fn ris_requests_are_warnings_with_stand_ins() {
    // A dome light stands in as ambient light; PxrDiffuse as matte with its colour.
    let src = format!(
        "{CAMERA}Integrator \"PxrPathTracer\" \"pt\" \"int maxPathLength\" [4]\nDisplayFilter \"PxrBackgroundDisplayFilter\" \"bg\"\nSampleFilter \"PxrFilmicTonemapperSampleFilter\" \"tm\"\nHider \"raytrace\" \"int minsamples\" [4]\nWorldBegin\nLight \"PxrDomeLight\" \"dome\" \"float intensity\" [0.5] \"float exposure\" [1]\nLightFilter \"PxrBlockerLightFilter\" \"block\"\nPattern \"PxrTexture\" \"tex\" \"string filename\" [\"a.tex\"]\nBxdf \"PxrDiffuse\" \"d\" \"color diffuseColor\" [0.5 0.25 1]\nTranslate 0 0 5\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    for what in [
        "Integrator",
        "DisplayFilter",
        "SampleFilter",
        "Hider",
        "Light",
        "LightFilter",
        "Pattern",
        "Bxdf",
    ] {
        assert!(
            msgs.iter()
                .any(|m| m.contains(&format!("warning: {what}:"))),
            "no warning for {what}: {msgs:?}"
        );
    }
    // Ambient light 0.5 * 2^1 = 1 times the diffuse colour.
    let img = &frames[0].result.image;
    let c = img.rgba[8 * 16 + 8];
    assert!((c[0] - 0.5).abs() < 1e-5 && (c[1] - 0.25).abs() < 1e-5 && (c[2] - 1.0).abs() < 1e-5);
}

#[test]
fn a_connected_bxdf_parameter_is_accepted() {
    let src = format!(
        "{CAMERA}WorldBegin\nPattern \"PxrTexture\" \"tex\"\nBxdf \"PxrSurface\" \"s\" \"reference color diffuseColor\" [\"tex:resultRGB\"] \"float diffuseGain\" [1]\nPolygon \"P\" [-2 -2 5 2 -2 5 2 2 5 -2 2 5]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert_eq!(frames.len(), 1);
}

#[test]
fn resource_saves_and_restores_attributes() {
    let src = format!(
        "{CAMERA}WorldBegin\nSurface \"constant\"\nColor [0 1 0]\nResource \"green\" \"attributes\" \"string operation\" [\"save\"]\nColor [1 0 0]\nResource \"green\" \"attributes\" \"string operation\" [\"restore\"]\nPolygon \"P\" [-2 -2 5 2 -2 5 2 2 5 -2 2 5]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    let c = frames[0].result.image.rgba[8 * 16 + 8];
    assert_eq!((c[0], c[1]), (0.0, 1.0));
    let bad = format!(
        "{CAMERA}WorldBegin\nResource \"nothing\" \"attributes\" \"string operation\" [\"restore\"]\nResourceEnd\nWorldEnd\n"
    );
    let (_, msgs, errors) = render(&bad);
    assert_eq!(errors, 2, "{msgs:?}");
    assert!(
        msgs[0].contains("test.rib:5:1: error: Resource: no saved attributes named \"nothing\"")
    );
    assert!(msgs[1].contains("ResourceEnd without ResourceBegin"));
}

#[test]
fn misspelt_shader_and_light_parameters_are_named() {
    let src = format!(
        "{CAMERA}WorldBegin\nLightSource \"pointlight\" 1 \"intensty\" [3]\nSurface \"plastic\" \"roughnes\" [0.2] \"Kdd\" [1] \"Ks\" [0.5]\nPolygon \"P\" [-2 -2 5 2 -2 5 2 2 5 -2 2 5]\nWorldEnd\n"
    );
    let (_, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    let find = |p: &str| msgs.iter().find(|m| m.contains(p)).cloned();
    let light = find("\"intensty\"").expect("a warning for intensty");
    assert!(light.contains("intensity, lightcolor, from"), "{light}");
    let surface = find("\"roughnes\"").expect("a warning for roughnes");
    assert!(
        surface.contains("Ka, Kd, Ks, roughness, specularcolor"),
        "{surface}"
    );
    assert!(find("\"Kdd\"").is_some());
    assert!(find("\"Ks\"").is_none(), "{msgs:?}");
}

#[test]
fn an_unknown_pixel_filter_falls_back_to_the_default_with_a_warning() {
    let src = format!(
        "{CAMERA}PixelFilter \"PxrGaussian\" 3 3\nWorldBegin\nPolygon \"P\" [-2 -2 5 2 -2 5 2 2 5 -2 2 5]\nWorldEnd\n"
    );
    let (frames, msgs, errors) = render(&src);
    assert_eq!(errors, 0, "{msgs:?}");
    assert!(msgs[0].contains("warning: PixelFilter: unknown filter \"PxrGaussian\""));
    // The message lists what there is.
    assert!(
        msgs[0].contains("bessel") && msgs[0].contains("catmull-rom"),
        "{msgs:?}"
    );
    let f = &frames[0].options.filter;
    assert_eq!(f.kind, streak::internals::film::FilterKind::Gaussian);
    assert_eq!((f.xwidth, f.ywidth), (2.0, 2.0));
}

#[test]
fn a_stream_without_a_world_block_is_an_error() {
    let (frames, msgs, errors) = render("Sphere 1 -1 1 360\nColor [1 0 0]\n\n");
    assert!(frames.is_empty());
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with("test.rib:2:1: error: the stream has no WorldBegin"),
        "{msgs:?}"
    );
}

#[test]
fn a_block_left_open_is_named_with_the_line_where_it_began() {
    let (_, msgs, _) = render(&format!(
        "{CAMERA}WorldBegin\nAttributeBegin\nSphere 1 -1 1 360\n"
    ));
    let m = msgs.join("\n");
    assert!(
        m.contains("test.rib:6:1: error: the stream ends inside the AttributeBegin at line 5"),
        "{m}"
    );
    assert!(m.contains("WorldBegin at line 4"), "{m}");
    assert!(!m.contains(":0:0"), "{m}");
}

/// A constant square filling a 16x16 view, coloured by what `body` sets.
fn coloured(options: &str, body: &str) -> String {
    format!(
        "{options}FrameBegin 3\n{CAMERA}WorldBegin\nSurface \"constant\"\nAttribute \"identifier\" \"name\" [\"hero\"]\n{body}Polygon \"P\" [-2 -2 5 2 -2 5 2 2 5 -2 2 5]\nWorldEnd\nFrameEnd\n"
    )
}

fn centre_rgb(f: &RenderedFrame) -> [f32; 3] {
    let c = f.result.image.rgba[8 * 16 + 8];
    [c[0], c[1], c[2]]
}

#[test]
fn conditionals_run_exactly_one_branch() {
    let user = "Option \"user\" \"string pass\" [\"beauty\"] \"int level\" [2]\n";
    let body = "IfBegin \"$user:pass == 'shadow'\"\n  Color [1 0 0]\nElseIf \"$(Option:user:level) > 1 && $Frame == 3 && $(Attribute:identifier:name) =~ '^he'\"\n  Color [0 1 0]\n  IfBegin \"defined(nothing)\"\n    Color [1 1 1]\n  IfEnd\nElse\n  Color [0 0 1]\nIfEnd\n";
    let (frames, msgs, errors) = render(&coloured(user, body));
    assert_eq!(errors, 0, "{msgs:?}");
    assert_eq!(centre_rgb(&frames[0]), [0.0, 1.0, 0.0]);
    // The same stream with the user option changed takes the first branch; with the level
    // lowered, the Else.
    let (frames, ..) = render(&coloured(&user.replace("beauty", "shadow"), body));
    assert_eq!(centre_rgb(&frames[0]), [1.0, 0.0, 0.0]);
    let (frames, ..) = render(&coloured(&user.replace("[2]", "[1]"), body));
    assert_eq!(centre_rgb(&frames[0]), [0.0, 0.0, 1.0]);
}

#[test]
fn a_branch_not_taken_defines_nothing() {
    // Geometry, objects and lights in a false branch do not exist, and an IfEnd nested in it
    // does not close the outer block.
    let body = "IfBegin \"0\"\n  ObjectBegin \"x\"\n  Sphere 1 -1 1 360\n  ObjectEnd\n  IfBegin \"1\"\n  Color [1 0 0]\n  IfEnd\n  Color [0 0 1]\nIfEnd\nIfBegin \"!defined(user:none)\"\n  Color [0 1 0]\nIfEnd\n";
    let (frames, msgs, errors) = render(&coloured("", body));
    assert_eq!(errors, 0, "{msgs:?}");
    assert_eq!(centre_rgb(&frames[0]), [0.0, 1.0, 0.0]);
    let (_, msgs, errors) = render(&coloured(
        "",
        "IfBegin \"0\"\n  ObjectBegin \"x\"\n  Sphere 1 -1 1 360\n  ObjectEnd\nIfEnd\nObjectInstance \"x\"\n",
    ));
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(msgs[0].contains("no object with handle x"), "{msgs:?}");
}

#[test]
fn bad_conditionals_are_located_errors_and_take_no_branch() {
    let (frames, msgs, errors) = render(&coloured(
        "",
        "Color [0 0 1]\nIfBegin \"$nothing == 1\"\n  Color [1 0 0]\nIfEnd\n",
    ));
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(
        msgs[0].starts_with("test.rib:9:1: error: IfBegin: cannot evaluate \"$nothing == 1\"")
            && msgs[0].contains("not defined"),
        "{msgs:?}"
    );
    assert_eq!(centre_rgb(&frames[0]), [0.0, 0.0, 1.0]);
    for (body, needle) in [
        (
            "ElseIf \"1\"\n",
            "ElseIf: ElseIf without a matching IfBegin",
        ),
        ("Else\n", "Else: Else without a matching IfBegin"),
        ("IfEnd\n", "IfEnd: IfEnd without a matching IfBegin"),
        (
            "IfBegin \"1\"\nElse\nElseIf \"1\"\nIfEnd\n",
            "ElseIf after Else",
        ),
    ] {
        let (_, msgs, errors) = render(&coloured("", body));
        assert_eq!(errors, 1, "{body}: {msgs:?}");
        assert!(msgs[0].contains(needle), "{body}: {msgs:?}");
    }
    let (_, msgs, _) = render(&format!("{CAMERA}WorldBegin\nIfBegin \"1\"\nWorldEnd\n"));
    assert!(
        msgs.iter()
            .any(|m| m.contains("the stream ends inside 1 IfBegin block")),
        "{msgs:?}"
    );
}

#[test]
fn renderman_21_ri_options_set_the_classic_options() {
    let src = "Option \"Ri\" \"int[2] FormatResolution\" [48 24] \"float FormatPixelAspectRatio\" [1] \"float[2] Shutter\" [0 0.5] \"float[4] CropWindow\" [0 0.5 0 1] \"float[2] Clipping\" [0.5 100] \"float PixelVariance\" [0.01]\nWorldBegin\nPolygon \"P\" [-9 -9 5 9 -9 5 9 9 5 -9 9 5]\nWorldEnd\n";
    let (frames, msgs, errors) = render(src);
    assert_eq!(errors, 0, "{msgs:?}");
    let o = &frames[0].options;
    assert_eq!((o.xres, o.yres), (48, 24));
    assert_eq!(o.shutter, (0.0, 0.5));
    assert_eq!(o.crop, [0.0, 0.5, 0.0, 1.0]);
    assert_eq!((o.near, o.far), (0.5, 100.0));
    let (_, msgs, errors) = render(
        "Option \"Ri\" \"int[2] FormatResolution\" [0 24] \"float[2] Clipping\" [5 1]\nWorldBegin\nWorldEnd\n",
    );
    assert_eq!(errors, 2, "{msgs:?}");
    assert!(
        msgs[0].contains("FormatResolution must be two sizes"),
        "{msgs:?}"
    );
    assert!(
        msgs[1].contains("Clipping: need 0 < near < far"),
        "{msgs:?}"
    );
}
