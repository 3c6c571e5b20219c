//! Deferred procedurals in the pipeline: both request forms, the detail they are given, and
//! the recursion cap. (The full procedural framework is its own issue; these guard what the
//! core already does with DelayedReadArchive.)

use std::path::Path;

use streak::session::render_rib;

/// Orthographic camera where one world unit is one pixel, 40x30, box filter (apron 0.5 px).
const ORTHO: &str = "Format 40 30 1\nProjection \"orthographic\"\nScreenWindow 0 40 -30 0\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\n";

fn write_archive(dir: &Path) -> String {
    let p = dir.join("square.rib");
    std::fs::write(&p, "Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n").unwrap();
    p.to_string_lossy().into_owned()
}

fn run(src: &str) -> streak::session::RenderedFrame {
    let (mut frames, d) = render_rib(src.as_bytes(), "p.rib", 2);
    assert_eq!(
        d.errors,
        0,
        "{:?}",
        d.items.iter().map(|x| x.to_string()).collect::<Vec<_>>()
    );
    frames.remove(0)
}

#[test]
fn both_forms_expand_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    for form in [
        format!("Procedural \"DelayedReadArchive\" [\"{a}\"] [0 1 0 1 0 0]"),
        format!(
            "Procedural2 \"DelayedReadArchive\" \"SimpleBound\" \"string filename\" \"{a}\" \"float[6] __bound\" [0 1 0 1 0 0]"
        ),
        format!(
            "Procedural2 \"DelayedReadArchive\" \"SimpleBound\" \"string filename\" [\"{a}\"] \"bound\" [0 1 0 1 0 0]"
        ),
        format!(
            "Procedural2 \"DelayedReadArchive\" \"SimpleBound\" \"string filename\" \"{a}\" \"___bound\" [0 1 0 1 0 0]"
        ),
        // RenderMan for Maya's name for the same procedural.
        format!(
            "Procedural2 \"DelayedReadArchive2\" \"SimpleBound\" \"string filename\" [\"{a}\"] \"float[6] bound\" [0 1 0 1 0 0]"
        ),
    ] {
        let src = format!(
            "{ORTHO}WorldBegin\nSurface \"constant\"\nTranslate 10 5 0\nScale 8 4 1\n{form}\nWorldEnd\n"
        );
        let f = run(&src);
        assert_eq!(f.result.counts.procs_expanded, 1, "{form}");
        // The square archive scaled to 8 x 4 pixels.
        let covered: f64 = crate::common::alpha(&f).iter().map(|&a| a as f64).sum();
        assert!((covered - 32.0).abs() < 0.01, "{form}: {covered}");
    }
}

#[test]
fn detail_is_the_clipped_raster_area_times_relative_detail() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    let proc_at = |x0: f64, x1: f64| {
        format!("Procedural \"DelayedReadArchive\" [\"{a}\"] [{x0} {x1} 2 7 0 0]\n")
    };
    // On screen: 10 x 5 pixels. Half off the left edge: clipped to the apron (0.5 px).
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\n{}{}AttributeBegin\nRelativeDetail 0.25\n{}AttributeEnd\nWorldEnd\n",
        proc_at(5.0, 15.0),
        proc_at(-20.0, 3.0),
        proc_at(20.0, 30.0)
    );
    let f = run(&src);
    let details: Vec<f64> = f.result.expansions.iter().map(|e| e.detail).collect();
    assert_eq!(details.len(), 3);
    assert!((details[0] - 50.0).abs() < 1e-6, "{details:?}");
    assert!((details[1] - 3.5 * 5.0).abs() < 1e-6, "{details:?}");
    assert!((details[2] - 0.25 * 50.0).abs() < 1e-6, "{details:?}");
    // RelativeDetail before WorldBegin is the default for the whole world.
    let src = format!(
        "{ORTHO}RelativeDetail 2\nWorldBegin\nSurface \"constant\"\n{}WorldEnd\n",
        proc_at(5.0, 15.0)
    );
    let f = run(&src);
    assert!((f.result.expansions[0].detail - 100.0).abs() < 1e-6);
}

#[test]
fn a_bound_through_the_eye_plane_gets_the_whole_image_and_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    let src = format!(
        "Format 40 30 1\nProjection \"perspective\" \"fov\" [60]\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nRelativeDetail 0.5\n\
         Procedural \"DelayedReadArchive\" [\"{a}\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"
    );
    let f = run(&src);
    assert_eq!(f.result.counts.detail_clamps, 1);
    // The image plus the half-pixel apron on every side, times RelativeDetail.
    assert!(
        (f.result.expansions[0].detail - 41.0 * 31.0 * 0.5).abs() < 1e-6,
        "{:?}",
        f.result.expansions
    );
}

#[test]
fn procedurals_nested_without_end_stop_at_the_depth_cap() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("again.rib");
    std::fs::write(
        &p,
        format!(
            "Procedural \"DelayedReadArchive\" [\"{}\"] [0 1 0 1 0 0]\n",
            p.display()
        ),
    )
    .unwrap();
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nTranslate 10 10 0\nProcedural \"DelayedReadArchive\" [\"{}\"] [0 1 0 1 0 0]\nWorldEnd\n",
        p.display()
    );
    let (frames, d) = render_rib(src.as_bytes(), "p.rib", 2);
    assert_eq!(frames.len(), 1);
    assert_eq!(d.errors, 1, "{:?}", d.items);
    assert!(
        d.items
            .iter()
            .any(|x| x.message.contains("procedurals nested deeper than 64")),
        "{:?}",
        d.items
    );
}

#[test]
fn every_procedural_is_freed_once_expanded_or_not() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    // An archive that makes two more procedurals: one on screen, one far off it.
    let nest = dir.path().join("nest.rib");
    std::fs::write(
        &nest,
        format!(
            "Procedural \"DelayedReadArchive\" [\"{a}\"] [0 1 0 1 0 0]\nProcedural \"DelayedReadArchive\" [\"{a}\"] [500 501 0 1 0 0]\n"
        ),
    )
    .unwrap();
    let dra =
        |file: &str, b: &str| format!("Procedural \"DelayedReadArchive\" [\"{file}\"] [{b}]\n");
    // On screen; nesting; off screen; hidden behind a wall (camera depths 5, 6 and 7).
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\n{}{}{}\
         Polygon \"P\" [0 0 1  40 0 1  40 30 1  0 30 1]\n\
         Translate 20 20 2\n{}WorldEnd\n",
        dra(&a, "2 4 2 4 0 0"),
        dra(&nest.to_string_lossy(), "10 20 10 20 0 0"),
        dra(&a, "100 110 0 5 0 0"),
        dra(&a, "0 2 0 2 0 0"),
    );
    let f = run(&src);
    let c = &f.result.counts;
    assert_eq!(c.procs_created, 6, "{c:?}");
    // The first, the nest, and the nest's on-screen child.
    assert_eq!(c.procs_expanded, 3, "{c:?}");
    assert_eq!(c.procs_never_expanded, 3, "{c:?}");
    assert_eq!(c.procs_freed, 6, "{c:?}");
}

#[test]
fn expansions_dropped_under_a_limit_are_regenerated_to_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    // Three overlapping procedurals, each spanning every bucket, stacked in depth, with
    // room for one expansion at a time: each bucket has to expand them afresh.
    let mut world = String::new();
    for (i, (x, y)) in [(3.0, 4.0), (9.0, 7.0), (15.0, 2.0)].iter().enumerate() {
        world += &format!(
            "AttributeBegin\nColor [{} 0.5 0.2]\nTranslate {x} {y} {}\nScale 20 20 1\nProcedural \"DelayedReadArchive\" [\"{a}\"] [0 1 0 1 0 0]\nAttributeEnd\n",
            0.3 * i as f64,
            i as f64 * 0.5
        );
    }
    let scene = |limit: &str| {
        format!(
            "{ORTHO}Option \"limits\" \"bucketsize\" [8 8]\n{limit}WorldBegin\nSurface \"constant\"\n{world}WorldEnd\n"
        )
    };
    let free = run(&scene(""));
    let tight = run(&scene("Option \"limits\" \"expansions\" [1]\n"));
    let (cf, ct) = (&free.result.counts, &tight.result.counts);
    assert_eq!(cf.procs_regenerated, 0);
    assert!(ct.procs_regenerated > 0, "{ct:?}");
    assert_eq!(ct.procs_created, ct.procs_freed);
    assert_eq!(free.result.image.rgba, tight.result.image.rgba);
    // Independently: the union of the three 20 x 20 squares, clipped to the 40 x 30 image.
    let covered: f64 = crate::common::alpha(&tight).iter().map(|&a| a as f64).sum();
    let inside = |px: f64, py: f64| {
        [(3.0, 4.0), (9.0, 7.0), (15.0, 2.0)]
            .iter()
            .any(|&(x, y)| px >= x && px < x + 20.0 && py >= y && py < y + 20.0)
    };
    let exact = (0..40 * 30)
        .filter(|i| inside((i % 40) as f64 + 0.5, (i / 40) as f64 + 0.5))
        .count() as f64;
    assert!((covered - exact).abs() < 1e-3, "{covered} vs {exact}");
}

#[test]
fn a_negative_expansion_limit_is_an_error() {
    let src = "Option \"limits\" \"expansions\" [-1]\nWorldBegin\nWorldEnd\n";
    let (_, d) = render_rib(src.as_bytes(), "x.rib", 1);
    assert_eq!(d.errors, 1);
    assert!(
        d.items[0].to_string().starts_with("x.rib:1:"),
        "{:?}",
        d.items
    );
}

#[test]
fn a_procedural_crossing_the_screen_between_off_screen_ends_is_rendered() {
    // A 4 x 4 square travels from x = -100 to x = 100 during the shutter: off screen at
    // both ends, and over each of the 40 x 4 pixels of its row for 4 / 200 of the time.
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    let src = format!(
        "{}Shutter 0 1\nPixelSamples 8 8\nWorldBegin\nSurface \"constant\"\nTranslate 0 10 0\n\
         MotionBegin [0 1]\nTranslate -100 0 0\nTranslate 100 0 0\nMotionEnd\nScale 4 4 1\n\
         Procedural \"DelayedReadArchive\" [\"{a}\"] [0 1 0 1 0 0]\nWorldEnd\n",
        ORTHO.replace("PixelSamples 2 2\n", "")
    );
    let f = run(&src);
    assert_eq!(f.result.counts.procs_expanded, 1);
    let covered: f64 = crate::common::alpha(&f).iter().map(|&a| a as f64).sum();
    let expected = 40.0 * 4.0 * 4.0 / 200.0;
    assert!(
        (covered - expected).abs() < 0.25 * expected,
        "{covered} vs {expected}"
    );
}

/// Renders `src` as `dir/main.rib` (so `@` means `dir`), returning errors and coverage.
fn run_in(dir: &Path, src: &str) -> (usize, Vec<String>, f64) {
    let main = dir.join("main.rib");
    let (frames, d) = render_rib(src.as_bytes(), &main.to_string_lossy(), 1);
    let covered = frames.first().map_or(0.0, |f| {
        crate::common::alpha(f).iter().map(|&a| a as f64).sum()
    });
    (
        d.errors,
        d.items.iter().map(|x| x.to_string()).collect(),
        covered,
    )
}

#[test]
fn archive_searchpaths_follow_their_entries_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    write_archive(&sub);
    let world = "WorldBegin\nSurface \"constant\"\nTranslate 10 5 0\nScale 8 4 1\nProcedural \"DelayedReadArchive\" [\"square.rib\"] [0 1 0 1 0 0]\nWorldEnd\n";
    let sp = |v: &str| format!("Option \"searchpath\" \"archive\" [\"{v}\"]\n");
    let s = sub.to_string_lossy();
    // Found along an absolute entry, after a missing one.
    let (e, _, c) = run_in(
        dir.path(),
        &format!("{ORTHO}{}{world}", sp(&format!("/nowhere:{s}"))),
    );
    assert_eq!((e, c), (0, 32.0));
    // `&` keeps the previous list.
    let (e, _, c) = run_in(
        dir.path(),
        &format!("{ORTHO}{}{}{world}", sp(&s), sp("/nowhere:&")),
    );
    assert_eq!((e, c), (0, 32.0));
    // Without `@` the including file's folder is not searched...
    write_archive(dir.path());
    std::fs::remove_file(sub.join("square.rib")).unwrap();
    let (e, msgs, c) = run_in(dir.path(), &format!("{ORTHO}{}{world}", sp("/nowhere")));
    assert_eq!((e, c), (1, 0.0));
    assert!(msgs[0].contains("main.rib:13:1: error:"), "{msgs:?}");
    assert!(msgs[0].contains("cannot find `square.rib`"), "{msgs:?}");
    // ...and with it, it is.
    let (e, _, c) = run_in(dir.path(), &format!("{ORTHO}{}{world}", sp("/nowhere:@")));
    assert_eq!((e, c), (0, 32.0));
}

#[test]
fn searchpath_entries_expand_environment_variables() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    write_archive(&sub);
    let src = format!(
        "{ORTHO}Option \"searchpath\" \"archive\" [\"$STREAK_TEST_ARCHIVES\"]\nWorldBegin\nSurface \"constant\"\nProcedural \"DelayedReadArchive\" [\"square.rib\"] [0 1 0 1 0 0]\nWorldEnd\n"
    );
    std::fs::write(dir.path().join("main.rib"), src).unwrap();
    // A child process, so the variable is set without touching this process's environment.
    let o = crate::common::streak_in(dir.path())
        .args(["render", "main.rib", "-o", "out.png"])
        .env("STREAK_TEST_ARCHIVES", &sub)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = crate::common::streak_in(dir.path())
        .args(["render", "main.rib", "-o", "out.png"])
        .env_remove("STREAK_TEST_ARCHIVES")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot find `square.rib`"));
}

#[test]
fn procedural_output_can_read_archives_instance_objects_and_be_gzipped() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    write_archive(dir.path());
    // The expansion reads square.rib, instances an object defined in the main file, and
    // is itself a gzipped file with a plain name.
    let body = "ReadArchive \"square.rib\"\nTranslate 2 0 0\nObjectInstance \"sq\"\n";
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(body.as_bytes()).unwrap();
    std::fs::write(dir.path().join("kids.rib.gz"), gz.finish().unwrap()).unwrap();
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nObjectBegin \"sq\"\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nObjectEnd\n\
         Translate 10 5 0\nScale 4 4 1\nProcedural \"DelayedReadArchive\" [\"kids.rib.gz\"] [0 3 0 1 0 0]\nWorldEnd\n"
    );
    let (e, msgs, c) = run_in(dir.path(), &src);
    assert_eq!(e, 0, "{msgs:?}");
    // Two 4 x 4 squares, side by side with a gap of one square.
    assert_eq!(c, 32.0);
}

#[test]
fn expansion_restores_the_state_the_procedural_was_made_in() {
    let dir = tempfile::tempdir().unwrap();
    // The archive's first square takes the procedural's colour; it then sets its own
    // colour and transform for a second square.
    std::fs::write(
        dir.path().join("kids.rib"),
        "Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nColor [0 1 0]\nTranslate 2 0 0\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n",
    )
    .unwrap();
    // After the procedural the stream moves on and turns blue; neither reaches it.
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nAttributeBegin\nColor [1 0 0]\nTranslate 4 4 0\nScale 4 4 1\n\
         Procedural \"DelayedReadArchive\" [\"kids.rib\"] [0 3 0 1 0 0]\nColor [0 0 1]\nTranslate 0 3 0\n\
         Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nAttributeEnd\nWorldEnd\n"
    );
    let main = dir.path().join("main.rib");
    let (frames, d) = render_rib(src.as_bytes(), &main.to_string_lossy(), 1);
    assert_eq!(d.errors, 0, "{:?}", d.items);
    let img = &frames[0].result.image;
    let px = |x: usize, y: usize| img.rgba[y * 40 + x];
    assert_eq!(px(5, 5), [1.0, 0.0, 0.0, 1.0], "the procedural's colour");
    assert_eq!(px(13, 5), [0.0, 1.0, 0.0, 1.0], "the archive's own colour");
    assert_eq!(
        px(9, 5),
        [0.0, 0.0, 0.0, 0.0],
        "the gap between the squares"
    );
    assert_eq!(
        px(5, 17),
        [0.0, 0.0, 1.0, 1.0],
        "the stream's square after it"
    );
    assert_eq!(
        px(13, 17),
        [0.0, 0.0, 0.0, 0.0],
        "nothing else moved up there"
    );
}

#[test]
fn children_inherit_the_procedurals_transformation_motion() {
    // The procedural moves 10 pixels right during the shutter; its 4 x 4 square smears
    // over 14 columns, fully covering only the columns it never leaves (none here) and
    // keeping its area.
    let dir = tempfile::tempdir().unwrap();
    let a = write_archive(dir.path());
    let src = format!(
        "{}Shutter 0 1\nPixelSamples 8 8\nWorldBegin\nSurface \"constant\"\nTranslate 5 5 0\n\
         MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 10 0 0\nMotionEnd\nScale 4 4 1\n\
         Procedural \"DelayedReadArchive\" [\"{a}\"] [0 1 0 1 0 0]\nWorldEnd\n",
        ORTHO.replace("PixelSamples 2 2\n", "")
    );
    let f = run(&src);
    let a = crate::common::alpha(&f);
    let col = |x: usize| (5..9).map(|y| a[y * 40 + x] as f64).sum::<f64>() / 4.0;
    // Column 10 is under the square for 4 of its 10 units of travel.
    assert!((col(10) - 0.4).abs() < 0.12, "{}", col(10));
    assert_eq!(col(3), 0.0);
    assert_eq!(col(20), 0.0);
    let total: f64 = a.iter().map(|&v| v as f64).sum();
    assert!((total - 16.0).abs() < 1.0, "{total}");
}
