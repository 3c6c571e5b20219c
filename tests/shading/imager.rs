//! Imager shaders (`Imager "name"`): run over the filtered image's pixels before exposure
//! and quantization. Each result is checked against the same scene rendered without the
//! imager, or against the analytic value the shader gives at each pixel.

use streak::session::{RenderedFrame, render_rib};

const BACKGROUND_SL: &str = include_str!("../../shaders/background.sl");

/// A scene with `options` before the world block and a red constant square covering x
/// in [-1, 0.3] of the [-1, 1] screen (columns 0 to 5 of 8 fully, column 5 in part), all
/// rows; the shader searchpath is `dir`.
fn rib(dir: &std::path::Path, options: &str) -> String {
    format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 8 6 1\nPixelSamples 4 4\n\
         PixelFilter \"gaussian\" 2 2\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n\
         {options}\nWorldBegin\nSurface \"constant\"\nColor [1 0.5 0.25]\n\
         Polygon \"P\" [-1 -1.1 1  0.3 -1.1 1  0.3 1.1 1  -1 1.1 1]\nWorldEnd\n",
        dir.display()
    )
}

/// Renders `src` with `threads`; the frame and every message.
fn render(src: &str, threads: usize) -> (RenderedFrame, Vec<String>, usize) {
    let (mut frames, d) = render_rib(src.as_bytes(), "test.rib", threads);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(frames.len(), 1, "{msgs:?}");
    (frames.remove(0), msgs, d.errors)
}

fn render_ok(src: &str, threads: usize) -> (RenderedFrame, Vec<String>) {
    let (f, msgs, errors) = render(src, threads);
    assert_eq!(errors, 0, "{msgs:?}");
    (f, msgs)
}

fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, src) in files {
        std::fs::write(dir.path().join(name), src).unwrap();
    }
    dir
}

/// `background` composites bgcolor under each pixel by its own alpha: Ci + (1 - a) *
/// bgcolor, alpha 1, against the image rendered without the imager.
#[track_caller]
fn check_background(plain: &RenderedFrame, with: &RenderedFrame, bg: [f32; 3]) {
    let (a, b) = (&plain.result.image.rgba, &with.result.image.rgba);
    assert_eq!(a.len(), b.len());
    let partial = a.iter().filter(|p| p[3] > 0.01 && p[3] < 0.99).count();
    let empty = a.iter().filter(|p| p[3] == 0.0).count();
    assert!(partial > 0 && empty > 0, "the frame must be half covered");
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        for c in 0..3 {
            let want = p[c] + (1.0 - p[3]) * bg[c];
            assert!(
                (q[c] - want).abs() <= 1e-6,
                "pixel {i} channel {c}: got {}, want {want} (alpha {})",
                q[c],
                p[3]
            );
        }
        assert_eq!(q[3], 1.0, "pixel {i}: alpha");
    }
    assert_eq!(
        plain.result.image.z, with.result.image.z,
        "depth is untouched"
    );
}

#[test]
fn background_composites_its_colour_under_the_image() {
    let empty = tempfile::tempdir().unwrap();
    let (plain, _) = render_ok(&rib(empty.path(), ""), 1);
    // Built in: no background.sl on the searchpath.
    let (with, msgs) = render_ok(
        &rib(
            empty.path(),
            "Imager \"background\" \"bgcolor\" [0.2 0.4 0.6]",
        ),
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    check_background(&plain, &with, [0.2, 0.4, 0.6]);
    // The default bgcolor is white.
    let (white, _) = render_ok(&rib(empty.path(), "Imager \"background\""), 1);
    check_background(&plain, &white, [1.0; 3]);
    // shaders/background.sl along the searchpath gives the same.
    let dir = dir_with(&[("background.sl", BACKGROUND_SL)]);
    let (from_sl, msgs) = render_ok(
        &rib(
            dir.path(),
            "Imager \"background\" \"color bgcolor\" [0.2 0.4 0.6]",
        ),
        1,
    );
    assert!(msgs.is_empty(), "{msgs:?}");
    check_background(&plain, &from_sl, [0.2, 0.4, 0.6]);
}

/// An imager reading P gives each pixel its raster centre: Ci = (x + 0.5, y + 0.5, 0) /
/// scale, exactly as the shader's arithmetic gives it; over a crop window only the
/// pixels inside it are run.
#[test]
fn p_is_the_raster_position_of_the_pixel() {
    let ramp = "imager ramp(float scale = 1) {\n  Ci = color(xcomp(P), ycomp(P), zcomp(P)) / scale;\n  alpha = 0.5;\n}\n";
    let dir = dir_with(&[("ramp.sl", ramp)]);
    let (f, msgs) = render_ok(&rib(dir.path(), "Imager \"ramp\" \"scale\" [8]"), 1);
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &f.result.image;
    for y in 0..img.height {
        for x in 0..img.width {
            let p = img.rgba[(y * img.width + x) as usize];
            let want = [(x as f32 + 0.5) / 8.0, (y as f32 + 0.5) / 8.0, 0.0, 0.5];
            assert_eq!(p, want, "pixel {x} {y}");
        }
    }
    // CropWindow: columns 2 to 5, rows 3 to 5 of the 8 x 6 frame are rendered.
    let (f, _) = render_ok(
        &rib(
            dir.path(),
            "CropWindow 0.25 0.75 0.5 1\nImager \"ramp\" \"scale\" [8]",
        ),
        1,
    );
    let img = &f.result.image;
    for y in 0..img.height {
        for x in 0..img.width {
            let p = img.rgba[(y * img.width + x) as usize];
            let inside = (2..6).contains(&x) && (3..6).contains(&y);
            if inside {
                assert_eq!(p[0], (x as f32 + 0.5) / 8.0, "pixel {x} {y}");
                assert_eq!(p[3], 0.5, "pixel {x} {y}");
            } else {
                assert_eq!(p, [0.0; 4], "pixel {x} {y} is outside the crop");
            }
        }
    }
}

/// The image an imager gives is the same for 1 and 2 threads and two bucket sizes,
/// and on a frame larger than one run of the shader (a chunk of rows).
#[test]
fn the_imager_is_independent_of_threads_and_buckets() {
    let shader = "imager mix(color bgcolor = color(0, 0.3, 1)) {\n  \
                  Ci = Ci * color(xcomp(P) / 300, 1, ycomp(P) / 200) + (1 - alpha) * bgcolor;\n  \
                  alpha = 1;\n}\n";
    let dir = dir_with(&[("mixer.sl", shader)]);
    let scene = |bucket: u32| {
        format!(
            "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 300 200 1\nPixelSamples 2 2\n\
             Option \"limits\" \"bucketsize\" [{bucket} {bucket}]\nProjection \"perspective\" \"fov\" [40]\n\
             Imager \"mixer\"\nWorldBegin\nSurface \"matte\"\nLightSource \"ambientlight\" 1\n\
             Translate 0 0 5\nSphere 1 -1 1 360\nTranslate 0.8 0.3 -1\nColor [0.2 0.9 0.3]\n\
             Sphere 0.5 -0.5 0.5 360\nWorldEnd\n",
            dir.path().display()
        )
    };
    let (first, msgs) = render_ok(&scene(16), 1);
    assert!(msgs.is_empty(), "{msgs:?}");
    let img = &first.result.image;
    assert!(img.rgba.iter().all(|p| p[3] == 1.0));
    for (threads, bucket) in [(2, 16), (1, 8), (2, 8)] {
        let (f, _) = render_ok(&scene(bucket), threads);
        assert!(
            f.result.image == *img,
            "{threads} threads, {bucket}-pixel buckets differ"
        );
    }
    // The imager ran on the first and the last chunk of rows.
    let (w, h) = (img.width as usize, img.height as usize);
    let corner = |x: usize, y: usize| img.rgba[y * w + x];
    assert_eq!(corner(0, 0)[2], 1.0);
    assert_eq!(corner(w - 1, h - 1)[1], 0.3);
}

/// The imager sees the filtered colour before quantization, and what it leaves is
/// quantized after: a surface of 0.3 (76.5 of 255, between two levels) makes the
/// shader's (Ci - 0.3) * 1000 + 0.25 near 0.25, which quantizes to 64. Had the shader
/// seen a quantized 77/255 (or 76/255), the pixel would be clamped to 255 (or 0).
#[test]
fn the_imager_runs_before_quantization() {
    let shader = "imager probe() {\n  Ci = (Ci - 0.3) * 1000 + 0.25;\n  alpha = 1;\n}\n";
    let dir = dir_with(&[("probe.sl", shader)]);
    let png = dir.path().join("out.png");
    let src = format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 4 4 1\nPixelSamples 2 2\n\
         PixelFilter \"box\" 1 1\nQuantize \"rgba\" 255 0 255 0\nImager \"probe\"\n\
         Display \"{}\" \"file\" \"rgb\"\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n\
         WorldBegin\nSurface \"constant\"\nColor [0.3 0.3 0.3]\n\
         Polygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n",
        dir.path().display(),
        png.display()
    );
    let rib_path = dir.path().join("scene.rib");
    std::fs::write(&rib_path, src).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args(["render", rib_path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap().to_rgb8();
    for p in img.pixels() {
        assert_eq!(p.0, [64, 64, 64]);
    }
}

/// A shader writing only `Oi` sets the alpha through it; `Imager "null"` turns an
/// earlier imager off.
#[test]
fn oi_alone_sets_alpha_and_null_turns_the_imager_off() {
    let shader = "imager half() {\n  Oi = Oi * 0.5;\n}\n";
    let dir = dir_with(&[("half.sl", shader)]);
    let (plain, _) = render_ok(&rib(dir.path(), ""), 1);
    let (f, _) = render_ok(&rib(dir.path(), "Imager \"half\""), 1);
    for (p, q) in plain.result.image.rgba.iter().zip(&f.result.image.rgba) {
        assert_eq!(&q[..3], &p[..3]);
        assert_eq!(q[3], p[3] * 0.5);
    }
    let (off, msgs) = render_ok(&rib(dir.path(), "Imager \"half\"\nImager \"null\""), 1);
    assert!(msgs.is_empty(), "{msgs:?}");
    assert!(off.result.image == plain.result.image);
}

/// Each way an Imager request can fail is reported at the request, and the image is
/// rendered as if there were no imager.
#[test]
fn failures_are_located_and_leave_the_image_alone() {
    let dir = dir_with(&[
        ("flat.sl", "surface flat() { Ci = 1; }\n"),
        ("broken.sl", "imager broken() {\n  Ci = ;\n}\n"),
        ("other.slo", "\u{0}\u{1}"),
    ]);
    let (plain, _) = render_ok(&rib(dir.path(), ""), 1);
    let line = 7; // the options go on line 7 of the RIB
    let cases: &[(&str, bool, &[&str])] = &[
        (
            "Imager \"nosuch\"",
            false,
            &["Imager: \"nosuch\" is not run: no nosuch.sl along the shader searchpath"],
        ),
        (
            "Imager \"flat\"",
            true,
            &[
                "holds a surface shader, not an imager shader",
                "Imager: \"flat\" is not run",
            ],
        ),
        (
            "Imager \"broken\"",
            true,
            &["Imager: \"broken\"", "Imager: \"broken\" is not run"],
        ),
        (
            "Imager \"other\"",
            true,
            &["compiled for another renderer, give the .sl", "is not run"],
        ),
    ];
    for (req, is_error, wants) in cases {
        let (f, msgs, errors) = render(&rib(dir.path(), req), 1);
        assert_eq!(errors > 0, *is_error, "{req}: {msgs:?}");
        for want in *wants {
            assert!(
                msgs.iter()
                    .any(|m| m.contains(want) && m.starts_with(&format!("test.rib:{line}:"))),
                "{req}: no located message with {want:?} in {msgs:?}"
            );
        }
        assert!(f.result.image == plain.result.image, "{req}");
    }
}

/// Imager is an option: inside the world block it is refused.
#[test]
fn imager_inside_the_world_is_an_error() {
    let src = "Format 4 4 1\nWorldBegin\nImager \"background\"\nWorldEnd\n";
    let (f, msgs, errors) = render(src, 1);
    assert_eq!(errors, 1, "{msgs:?}");
    assert!(
        msgs.iter().any(|m| m.starts_with("test.rib:3:")
            && m.contains("Imager: options cannot change inside the world block")),
        "{msgs:?}"
    );
    assert!(f.result.image.rgba.iter().all(|p| *p == [0.0; 4]));
}

/// Parameters the shader lacks, or of the wrong size, are warned about at the request and
/// keep their defaults; a warning of the shader's run is reported at the request too.
#[test]
fn parameter_and_run_warnings_are_located() {
    let empty = tempfile::tempdir().unwrap();
    let (plain, _) = render_ok(&rib(empty.path(), ""), 1);
    let (f, msgs) = render_ok(
        &rib(
            empty.path(),
            "Imager \"background\" \"bgcolour\" [0 0 0] \"float bgcolor\" [0.5]",
        ),
        1,
    );
    for want in [
        "shader \"background\" has no parameter \"bgcolour\"",
        "parameter \"bgcolor\" of \"background\" is",
    ] {
        assert!(
            msgs.iter()
                .any(|m| m.starts_with("test.rib:7:") && m.contains(want)),
            "{want:?} in {msgs:?}"
        );
    }
    check_background(&plain, &f, [1.0; 3]);
    let tex = "imager tex() {\n  Ci = texture(\"missing.tx\");\n  alpha = 1;\n}\n";
    let dir = dir_with(&[("tex.sl", tex)]);
    let (_, msgs) = render_ok(&rib(dir.path(), "Imager \"tex\""), 1);
    assert!(
        msgs.iter()
            .any(|m| m.starts_with("test.rib:7:") && m.contains("Imager: shader \"tex\"")),
        "{msgs:?}"
    );
}
