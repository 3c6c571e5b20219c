//! `--frames` renders only the frames chosen, each the same file the whole stream's
//! render writes for it; the worlds of the others are read past without being built.

use super::support::{assert_same_file, run_fails, run_ok, scene};

/// Three frames whose sphere stands in a different place in each. Frames 1 and 3 also
/// read an archive that does not exist and hold a malformed request, inside their
/// worlds. Frame 1's world declares `specksize` a string, which makes frame 2's numbers
/// for it an error: a declaration outlasts its block, skipped or not.
fn three_frames() -> String {
    let base = scene("PixelFilter \"gaussian\" 2 2", "");
    let (head, world) = base.split_once("WorldBegin\n").unwrap();
    let mut s = String::new();
    for f in 1..=3 {
        let w = world.replace(
            "Translate -0.6 0.2 4",
            &format!("Translate {} 0.2 4", -0.8 + 0.2 * f as f64),
        );
        let trouble = if f == 2 {
            "Surface \"plastic\" \"specksize\" [0.5]\n".to_string()
        } else {
            format!("ReadArchive \"missing-{f}.rib\"\nSphere \"one\" -1 1 360\n")
        };
        let declare = if f == 1 {
            "Declare \"specksize\" \"string\"\n"
        } else {
            ""
        };
        s += &format!("FrameBegin {f}\n{head}WorldBegin\n{declare}{trouble}{w}FrameEnd\n");
    }
    s
}

#[test]
fn only_the_chosen_frames_are_rendered_and_match_the_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("shot.rib"), three_frames()).unwrap();
    // The whole stream reports the trouble in frames 1 and 3, and writes all three.
    let declared = "Surface: parameter `specksize` is a string but has numbers";
    run_fails(
        &["render", "shot.rib", "-o", "all-#.exr"],
        d,
        &[
            "cannot find `missing-1.rib`",
            "cannot find `missing-3.rib`",
            "Sphere: expected a number",
            declared,
        ],
    );
    let args = [
        "render",
        "shot.rib",
        "--frames",
        "2",
        "-o",
        "two-#.exr",
        "--stats-json",
        "s.json",
    ];
    // Frame 2's own error is there; nothing of the frames read past is.
    let err = run_fails(&args, d, &[declared]);
    assert!(
        !err.contains("missing-") && !err.contains("Sphere"),
        "{err}"
    );
    assert!(!d.join("two-1.exr").exists() && !d.join("two-3.exr").exists());
    assert_same_file(&d.join("two-2.exr"), &d.join("all-2.exr"));
    let stats = std::fs::read_to_string(d.join("s.json")).unwrap();
    assert!(stats.contains("\"frames\": 1,"), "{stats}");

    run_fails(
        &["render", "shot.rib", "--frames", "1,3", "-o", "odd-#.exr"],
        d,
        &["cannot find `missing-1.rib`", "cannot find `missing-3.rib`"],
    );
    assert!(!d.join("odd-2.exr").exists());
    for f in [1, 3] {
        assert_same_file(
            &d.join(format!("odd-{f}.exr")),
            &d.join(format!("all-{f}.exr")),
        );
    }
    // The frames the stream has are rendered; the others are an error.
    let err = run_fails(
        &[
            "render",
            "shot.rib",
            "--frames",
            "2-5,9",
            "-o",
            "late-#.exr",
        ],
        d,
        &["streak: error: --frames `2-5,9`: the stream has no frame 4-5, 9"],
    );
    assert!(!err.contains("missing-1"), "{err}");
    assert_same_file(&d.join("late-2.exr"), &d.join("all-2.exr"));
    assert_same_file(&d.join("late-3.exr"), &d.join("all-3.exr"));
}

#[test]
fn worlds_without_frame_blocks_are_numbered_by_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let one = scene("PixelFilter \"gaussian\" 2 2", "");
    let moved = one.replace("Translate -0.6 0.2 4", "Translate 0.3 0.2 4");
    std::fs::write(d.join("a.rib"), &one).unwrap();
    std::fs::write(d.join("b.rib"), &moved).unwrap();
    // Two files, one stream of two worlds: the second is frame 2.
    run_ok(&["render", "a.rib", "b.rib", "-o", "all-#.exr"], d);
    run_ok(
        &[
            "render",
            "a.rib",
            "b.rib",
            "--frames",
            "2",
            "-o",
            "sel-#.exr",
        ],
        d,
    );
    assert!(!d.join("sel-1.exr").exists());
    assert_same_file(&d.join("sel-2.exr"), &d.join("all-2.exr"));
    let a = std::fs::read(d.join("all-1.exr")).unwrap();
    assert_ne!(
        a,
        std::fs::read(d.join("all-2.exr")).unwrap(),
        "the two frames should differ"
    );
}

#[test]
fn frames_and_tiles_combine() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("shot.rib"),
        three_frames()
            .replace("ReadArchive", "# ReadArchive")
            .replace("Sphere \"one\" -1 1 360\n", "")
            .replace("\"specksize\" [0.5]", ""),
    )
    .unwrap();
    run_ok(&["render", "shot.rib", "-o", "all-#.exr"], d);
    for i in 0..3 {
        let (t, o) = (format!("{i}/3"), format!("f3-t{i}.exr"));
        run_ok(
            &[
                "render", "shot.rib", "--frames", "3", "--tile", &t, "-o", &o,
            ],
            d,
        );
    }
    run_ok(
        &[
            "merge",
            "f3-t0.exr",
            "f3-t1.exr",
            "f3-t2.exr",
            "-o",
            "f3.exr",
        ],
        d,
    );
    assert_same_file(&d.join("f3.exr"), &d.join("all-3.exr"));
}

#[test]
fn a_skipped_world_larger_than_a_stream_piece_is_read_past() {
    // The stream is parsed a piece (1 MiB) at a time: frame 1's world is 2.4 MB of
    // polygons, some arrays many lines long and one a single 400 KB line, so that
    // skipped requests run across the ends of pieces. Frame 2 alone, and frame 2 of the
    // whole stream, are the same file; the skipped world is not built.
    let base = scene("PixelFilter \"gaussian\" 2 2", "");
    let (head, world) = base.split_once("WorldBegin\n").unwrap();
    let mut big = String::new();
    for i in 0..6000 {
        big += "Polygon \"P\" [\n";
        for k in 0..40 {
            big += &format!("{} {} 5.{k}\n", i % 7, k % 3);
        }
        big += "]\n";
    }
    big += "Points \"P\" [";
    for k in 0..40_000 {
        big += &format!("{k}.5 1 2 ");
    }
    big += "] \"constantwidth\" [0.1]\n";
    let shot = format!(
        "FrameBegin 1\n{head}WorldBegin\n{big}{world}FrameEnd\nFrameBegin 2\n{head}WorldBegin\n{world}FrameEnd\n"
    );
    assert!(shot.len() > 2_300_000, "{}", shot.len());
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("shot.rib"), &shot).unwrap();
    run_ok(&["render", "shot.rib", "-o", "all-#.exr"], d);
    let o = run_ok(
        &[
            "render",
            "shot.rib",
            "--frames",
            "2",
            "-o",
            "two-#.exr",
            "--stats-json",
            "s.json",
        ],
        d,
    );
    let said = super::support::text(&o);
    assert!(!said.contains("error"), "{said}");
    assert_same_file(&d.join("all-2.exr"), &d.join("two-2.exr"));
    assert!(!d.join("two-1.exr").exists());
    let stats = std::fs::read_to_string(d.join("s.json")).unwrap();
    assert!(stats.contains("\"frames\": 1"), "{stats}");
}
