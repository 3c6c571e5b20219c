//! A file is compiled once per cache, however often it is asked for.

use streak::internals::sl::{Options, ShaderCache};

#[test]
fn each_file_and_options_compile_once() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.sl");
    std::fs::write(&p, "surface m(float Kd = 1;) { Ci = Kd * Cs; }").unwrap();
    let cache = ShaderCache::new();
    let a = cache.get(&p, &[], &Options::default()).unwrap();
    let b = cache.get(&p, &[], &Options::default()).unwrap();
    assert!(std::sync::Arc::ptr_eq(&a.program, &b.program));
    assert_eq!(cache.compiles(), 1);
    let opts = Options {
        force_varying: vec!["Kd".into()],
    };
    let c = cache.get(&p, &[], &opts).unwrap();
    assert!(c.program.param("Kd").unwrap().ty.varying);
    assert_eq!(cache.compiles(), 2);
    // An error is kept too: asked again, it is not compiled again.
    let bad = dir.path().join("bad.sl");
    std::fs::write(&bad, "surface bad() { Ci = ; }").unwrap();
    let e = cache.get(&bad, &[], &Options::default()).unwrap_err();
    assert!(e.contains("bad.sl:1:22: error:"), "{e}");
    let _ = cache.get(&bad, &[], &Options::default()).unwrap_err();
    assert_eq!(cache.compiles(), 3);
}

/// A stream of two frames, each naming shader `tint` twice; the `.sl` is rewritten when
/// the first frame ends (as a stream's author edits a shader between frames). Each frame
/// compiles it once, and the second renders with the new source.
#[test]
fn a_shader_edited_between_frames_is_compiled_again() {
    use std::cell::RefCell;
    use streak::internals::reyes::{RenderConfig, render};
    use streak::internals::ri::Context;
    use streak::rib::Diagnostics;

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tint.sl");
    let tint = |c: &str| format!("surface tint() {{ Oi = 1; Ci = color({c}); }}");
    std::fs::write(&path, tint("1, 0, 0")).unwrap();
    let frame = "Format 8 8 1\nPixelSamples 1 1\nProjection \"orthographic\"\nWorldBegin\n\
        Surface \"tint\"\nTranslate 0 0 5\nPatch \"bilinear\" \"P\" [-2 -2 0  2 -2 0  -2 2 0  2 2 0]\n\
        Surface \"tint\"\nTranslate 0 0 1\nSphere 0.1 -0.1 0.1 360\nWorldEnd\n";
    let src = format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFrameBegin 1\n{frame}FrameEnd\nFrameBegin 2\n{frame}FrameEnd\n",
        dir.path().display()
    );
    let cfg = RenderConfig {
        threads: 1,
        progress: None,
        check_bounds: false,
        record_expansions: false,
    };
    // (centre pixel, compiles the frame's cache ran), per frame.
    let seen = RefCell::new(Vec::new());
    let mut diags = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|scene, _| {
            let compiles = scene.shared.shaders.compiles();
            let r = render(scene, &cfg);
            let img = &r.image;
            let centre = img.rgba[(img.height / 2 * img.width + img.width / 2) as usize];
            seen.borrow_mut().push((centre, compiles));
            std::fs::write(&path, tint("0, 0, 1")).unwrap();
        }));
        streak::rib::parse(src.as_bytes(), "test.rib", &mut ctx, &mut diags);
        ctx.finish(
            &streak::rib::end_loc(src.as_bytes(), "test.rib"),
            &mut diags,
        );
    }
    assert_eq!(diags.errors, 0, "{:?}", diags.items);
    let seen = seen.into_inner();
    assert_eq!(seen.len(), 2);
    assert_eq!(seen[0].1, 1, "two requests, one compile in frame 1");
    assert_eq!(seen[1].1, 1, "one compile again in frame 2");
    assert_eq!(
        &seen[0].0[..3],
        &[1.0, 0.0, 0.0],
        "frame 1 is the first source"
    );
    assert_eq!(
        &seen[1].0[..3],
        &[0.0, 0.0, 1.0],
        "frame 2 is the edited source"
    );
}
