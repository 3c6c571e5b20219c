//! The command line contract: exit codes, error format, outputs, stats, config.

use std::path::Path;
use std::process::Output;

use crate::common::streak;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SMALL: &str = "Format 32 24 1\nProjection \"perspective\" \"fov\" [40]\nDisplay \"small.png\" \"file\" \"rgba\"\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n";

#[test]
fn renders_and_writes_stats() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.rib"), SMALL).unwrap();
    let o = streak(&["render", "a.rib", "--stats-json", "s.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("small.png").is_file());
    let json = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    for key in [
        "\"time_s\"",
        "\"parse\"",
        "\"geometry\"",
        "\"shading\"",
        "\"sampling\"",
        "\"filter\"",
        "\"output\"",
        "\"total\"",
        "\"primitives\"",
        "\"splits\"",
        "\"eye_splits\"",
        "\"eye_split_discards\"",
        "\"detail_clamps\"",
        "\"occlusion_culled\"",
        "\"occluded_micropolygons\"",
        "\"grids\"",
        "\"micropolygons\"",
        "\"shaded_points\"",
        "\"sample_tests\"",
        "\"sample_hits\"",
        "\"procedurals\"",
        "\"created\"",
        "\"expanded\"",
        "\"freed\"",
        "\"never_expanded\"",
        "\"regenerated\"",
        "\"peak_rss_bytes\"",
    ] {
        assert!(json.contains(key), "missing {key} in {json}");
    }
}

#[test]
fn output_override_picks_the_format_and_reads_stdin() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = crate::common::streak_in(dir.path())
        .args(["render", "-", "-o", "out.exr"])
        .stdin(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(SMALL.as_bytes())
        .unwrap();
    assert!(child.wait().unwrap().success());
    let bytes = std::fs::read(dir.path().join("out.exr")).unwrap();
    assert_eq!(&bytes[..4], &[0x76, 0x2f, 0x31, 0x01], "EXR magic");
    assert!(!dir.path().join("small.png").exists());
}

#[test]
fn errors_name_file_line_and_request_and_set_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let src = SMALL.replace(
        "Sphere 1 -1 1 360",
        "Sphere 1 -1 \"oops\" 360\nBogus 3\nSphere 1 -1 1 360",
    );
    std::fs::write(dir.path().join("bad.rib"), src).unwrap();
    let o = streak(&["render", "bad.rib"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("bad.rib:7:13: error: Sphere:"), "{e}");
    assert!(
        e.contains("bad.rib:8:1: error: unknown request `Bogus`"),
        "{e}"
    );
    // The rest of the scene still rendered.
    assert!(dir.path().join("small.png").is_file());
}

#[test]
fn warnings_do_not_change_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let src = SMALL.replace("Surface \"constant\"", "Surface \"nosuchshader\"\nSubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]");
    std::fs::write(dir.path().join("w.rib"), src).unwrap();
    let o = streak(&["render", "w.rib"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: Surface: unknown shader"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_failed_write_leaves_no_file_behind() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.rib"), SMALL).unwrap();
    let o = streak(
        &["render", "a.rib", "-o", "missing/dir/out.png"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error: Display"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the RIB file remains"
    );
}

/// Two frames drawing a constant sphere, red in the first and green in the second, with
/// the frame numbers given.
fn red_then_green(n1: i32, n2: i32) -> String {
    let body = |c: &str| SMALL.replace("Surface", &format!("Color [{c}]\nSurface"));
    format!(
        "FrameBegin {n1}\n{}FrameEnd\nFrameBegin {n2}\n{}FrameEnd\n",
        body("1 0 0"),
        body("0 1 0")
    )
}

/// The centre pixel of a PNG, as RGB bytes.
fn centre_rgb(path: &Path) -> [u8; 3] {
    let img = image::open(path).unwrap().to_rgb8();
    let p = img.get_pixel(img.width() / 2, img.height() / 2);
    [p[0], p[1], p[2]]
}

#[test]
fn several_frames_take_their_numbers_from_the_hash_in_the_output_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("two.rib"), red_then_green(1, 2)).unwrap();
    let o = streak(&["render", "two.rib", "-o", "f#.png"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(centre_rgb(&dir.path().join("f1.png")), [255, 0, 0]);
    assert_eq!(centre_rgb(&dir.path().join("f2.png")), [0, 255, 0]);
}

#[test]
fn an_output_name_without_a_hash_writes_the_first_frame_and_warns() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("two.rib"), red_then_green(1, 2)).unwrap();
    let o = streak(&["render", "two.rib", "-o", "single.png"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: -o `single.png` has no `#`") && err.contains("frame 2"),
        "{err}"
    );
    assert_eq!(centre_rgb(&dir.path().join("single.png")), [255, 0, 0]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn a_repeated_frame_number_does_not_overwrite_an_earlier_frame() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("same.rib"), red_then_green(1, 1)).unwrap();
    let o = streak(&["render", "same.rib", "-o", "f#.png"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: frame 1 would overwrite `f1.png`") && err.contains("`f1_2.png`"),
        "{err}"
    );
    assert_eq!(centre_rgb(&dir.path().join("f1.png")), [255, 0, 0]);
    assert_eq!(centre_rgb(&dir.path().join("f1_2.png")), [0, 255, 0]);
    // The same holds for a Display name that every frame repeats, with no -o.
    std::fs::write(dir.path().join("same.rib"), red_then_green(1, 1)).unwrap();
    let o = streak(&["render", "same.rib"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        // Named by the second frame's Display request.
        stderr(&o).contains("same.rib:15:1: warning: frame 1 would overwrite `small.png`"),
        "{}",
        stderr(&o)
    );
    assert_eq!(centre_rgb(&dir.path().join("small.png")), [255, 0, 0]);
    assert_eq!(centre_rgb(&dir.path().join("small_2.png")), [0, 255, 0]);
}

#[test]
fn images_are_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/core/mixed.rib");
    let s = scene.to_str().unwrap();
    for (t, name) in [("1", "one.exr"), ("2", "two.exr"), ("4", "four.exr")] {
        let o = streak(&["render", s, "--threads", t, "-o", name], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let one = std::fs::read(dir.path().join("one.exr")).unwrap();
    assert!(
        one == std::fs::read(dir.path().join("two.exr")).unwrap(),
        "2 threads differ"
    );
    assert!(
        one == std::fs::read(dir.path().join("four.exr")).unwrap(),
        "4 threads differ"
    );
}

/// A stream over several pieces with errors, warnings, declarations (made in the stream
/// and in an archive it reads) and frames, some left out by `--frames`.
fn stream_of_every_kind() -> String {
    let mut s = String::from("Declare \"k\" \"uniform float\"\n");
    for frame in 1..=3 {
        s.push_str(&format!(
            "FrameBegin {frame}\nFormat 24 16 1\nDisplay \"f{frame}.exr\" \"file\" \"rgba\"\n\
             Projection \"perspective\" \"fov\" [40]\nWorldBegin\n\
             Sphere 1 -1 1 360 \"arc\" [1 2 3]\nReadArchive \"decl.rib\"\n\
             Sphere 1 -1 1 360 \"arc\" [1 2 3]\n"
        ));
        for i in 0..12_000 {
            s.push_str(&format!(
                "AttributeBegin\nColor [{} 0.5 0.25]\nTranslate {} 0 8\n",
                (i % 10) as f32 / 10.0,
                (i % 7) as f32 - 3.0
            ));
            match i % 2500 {
                7 => s.push_str("Frobnicate 1 2\n"),
                8 => s.push_str("Sphere 1 -1\n"),
                9 => s.push_str("Sphere 0.1 -0.1 0.1 360 \"k\" [1] \"bogus\" [2]\n"),
                _ if i % 400 == 0 => s.push_str("Sphere 0.1 -0.1 0.1 360\n"),
                _ => {}
            }
            s.push_str("AttributeEnd\n");
        }
        s.push_str("WorldEnd\nFrameEnd\n");
    }
    s
}

/// What is reported, where, and what renders do not depend on the thread count, over a
/// stream of several pieces with frames left out by `--frames`.
#[test]
fn diagnostics_and_frames_are_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let text = stream_of_every_kind();
    assert!(text.len() > 2 << 20, "the stream spans several pieces");
    std::fs::write(dir.path().join("s.rib"), text).unwrap();
    std::fs::write(
        dir.path().join("decl.rib"),
        "Declare \"arc\" \"uniform float[3]\"\n",
    )
    .unwrap();
    for frames in [None, Some("2")] {
        let mut outs = Vec::new();
        for t in ["1", "2"] {
            let mut args = vec!["render", "s.rib", "--threads", t];
            if let Some(f) = frames {
                args.extend(["--frames", f]);
            }
            let o = streak(&args, dir.path());
            let images: Vec<Option<Vec<u8>>> = (1..=3)
                .map(|f| {
                    let p = dir.path().join(format!("f{f}.exr"));
                    let bytes = std::fs::read(&p).ok();
                    let _ = std::fs::remove_file(&p);
                    bytes
                })
                .collect();
            outs.push((o.status.code(), stderr(&o), images));
        }
        let err = &outs[0].1;
        // Each kind of report is there: an unknown request, a short one, an unknown
        // parameter; and the archive's declaration is in force after the first archive
        // read and not before (declarations outlive frames; a left-out frame's archive is
        // not read).
        for want in ["`Frobnicate`", "Sphere: expected a number", "`bogus`"] {
            assert!(err.contains(want), "no report of {want}: {err}");
        }
        assert_eq!(
            err.matches("undeclared parameter `arc`").count(),
            1,
            "{err}"
        );
        assert_eq!(
            outs[0], outs[1],
            "1 and 2 threads differ (frames {frames:?})"
        );
    }
}

#[test]
fn config_prints_the_architecture() {
    let dir = tempfile::tempdir().unwrap();
    let o = streak(&["config", "--arch"], dir.path());
    let arch = String::from_utf8_lossy(&o.stdout).trim().to_string();
    assert_eq!(
        arch,
        format!(
            "{}-{}",
            std::env::consts::OS,
            std::env::consts::ARCH.replace('_', "-")
        )
    );
    let o = crate::common::streak_in(Path::new("."))
        .args(["config", "--arch"])
        .env("RMAN_ARCHITECTURE", "custom-arch")
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "custom-arch");
}

/// Peak RSS of `streak render` on `rib` (from its stats JSON).
fn render_peak_rss(rib: &str, dir: &Path) -> u64 {
    std::fs::write(dir.join("p.rib"), rib).unwrap();
    let o = streak(
        &["render", "p.rib", "-o", "p.exr", "--stats-json", "p.json"],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json = std::fs::read_to_string(dir.join("p.json")).unwrap();
    let v = json.split("\"peak_rss_bytes\": ").nth(1).unwrap();
    v.trim().trim_end_matches('}').trim().parse().unwrap()
}

/// A frame renders inside its WorldEnd request. The text before it is parsed as it is
/// read and not held: 24 MB of requests ahead of a small scene add far less than 24 MB to
/// the peak (holding the file whole, they added all of it).
#[test]
fn the_text_already_parsed_is_not_held_while_a_frame_renders() {
    let dir = tempfile::tempdir().unwrap();
    let alone = render_peak_rss(SMALL, dir.path());
    let padding = "Color [0.5 0.5 0.5]\n".repeat(1_200_000);
    let padded = render_peak_rss(&format!("{padding}{SMALL}"), dir.path());
    assert!(
        padded < alone + 8_000_000,
        "{} MB of text ahead of the scene: peak RSS {padded} B against {alone} B without it",
        padding.len() / 1_000_000
    );
}

/// A gzipped file is inflated as it is read (by its magic bytes, whatever its name), and
/// renders the image its plain text does.
#[test]
fn a_gzipped_file_renders_as_its_text_does() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("plain.rib"), SMALL).unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(SMALL.as_bytes()).unwrap();
    std::fs::write(dir.path().join("packed.rib"), gz.finish().unwrap()).unwrap();
    for (rib, out) in [("plain.rib", "plain.exr"), ("packed.rib", "packed.exr")] {
        let o = streak(&["render", rib, "-o", out], dir.path());
        assert!(o.status.success(), "{rib}: {}", stderr(&o));
    }
    let (a, b) = (
        std::fs::read(dir.path().join("plain.exr")).unwrap(),
        std::fs::read(dir.path().join("packed.exr")).unwrap(),
    );
    assert!(
        a == b,
        "the gzipped file's image differs from the plain file's"
    );
}

#[test]
fn unreadable_input_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = streak(&["render", "nope.rib"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with("nope.rib: error: cannot read"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn eight_bit_outputs_are_dithered_without_bias() {
    // A flat 0.5 grey quantizes to 127 or 128, and the default dither makes the mean 127.5.
    let dir = tempfile::tempdir().unwrap();
    let rib = "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\n\
               WorldBegin\nSurface \"constant\"\nColor [0.5 0.5 0.5]\nPolygon \"P\" [-2 -2 0 2 -2 0 2 2 0 -2 2 0]\nWorldEnd\n";
    std::fs::write(dir.path().join("g.rib"), rib).unwrap();
    for name in ["g.png", "g.tif"] {
        let o = streak(&["render", "g.rib", "-o", name], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let img = image::open(dir.path().join(name)).unwrap().to_rgba8();
        let reds: Vec<u8> = img.pixels().map(|p| p[0]).collect();
        assert!(
            reds.iter().all(|&r| r == 127 || r == 128),
            "{name}: values outside 127..128"
        );
        let mean = reds.iter().map(|&r| r as f64).sum::<f64>() / reds.len() as f64;
        assert!((mean - 127.5).abs() < 0.1, "{name}: mean {mean}");
        assert!(img.pixels().all(|p| p[3] == 255), "{name}: alpha");
    }
}

#[test]
fn png_rgba_carries_unassociated_alpha() {
    // A square covering the left half of each pixel column pair: alpha 0.5, colour 0.8.
    let dir = tempfile::tempdir().unwrap();
    let rib = "Format 8 8 1\nProjection \"orthographic\"\nScreenWindow 0 8 -8 0\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\n\
               WorldBegin\nSurface \"constant\"\nColor [0.8 0.8 0.8]\nPolygon \"P\" [0 0 0 4.5 0 0 4.5 8 0 0 8 0]\nWorldEnd\n";
    std::fs::write(dir.path().join("h.rib"), rib).unwrap();
    let o = streak(&["render", "h.rib", "-o", "h.png"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(dir.path().join("h.png")).unwrap().to_rgba8();
    let p = img.get_pixel(4, 3);
    // Half covered: alpha about 128, colour still about 0.8 * 255 = 204 (not 102).
    assert!((p[3] as i32 - 128).abs() <= 8, "alpha {}", p[3]);
    assert!((p[0] as i32 - 204).abs() <= 3, "colour {}", p[0]);
}
