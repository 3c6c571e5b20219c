//! `streak merge` refuses tiles that overlap, leave holes, or come from another scene or
//! other settings, and files that are not Streak's tiles; each refusal names the file
//! and writes nothing.

use std::path::Path;

use streak::internals::output::exr::{Planes, read_planes, write_planes};

use super::support::{crop_edge, run_fails, run_ok, scene};

/// The scene, its four quarter tiles `q0.exr` … `q3.exr`, in a fresh folder.
fn quarters() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.rib"), scene("PixelFilter \"gaussian\" 2 2", "")).unwrap();
    for i in 0..4 {
        let (tile, out) = (format!("{i}/4"), format!("q{i}.exr"));
        run_ok(&["render", "s.rib", "--tile", &tile, "-o", &out], d);
    }
    dir
}

fn refused(d: &Path, args: &[&str], says: &[&str]) {
    let mut all = vec!["merge"];
    all.extend(args);
    if !args.contains(&"-o") {
        all.extend(["-o", "out.exr"]);
    }
    run_fails(&all, d, says);
    assert!(
        !d.join("out.exr").exists(),
        "a refused merge wrote its output"
    );
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn the_four_quarters_merge() {
    let dir = quarters();
    run_ok(
        &[
            "merge", "q0.exr", "q1.exr", "q2.exr", "q3.exr", "-o", "out.exr",
        ],
        dir.path(),
    );
    let p = read_planes(&dir.path().join("out.exr")).unwrap();
    assert_eq!((p.display, p.window), ((72, 54), (0, 72, 0, 54)));
}

#[test]
fn a_missing_tile_is_a_hole_and_says_where() {
    let dir = quarters();
    // The missing quarter, from RenderMan's rounding of 1/2: x 36..72, y 27..54.
    let (x, y) = (crop_edge(0.5, 72), crop_edge(0.5, 54));
    let area = (72 - x) * (54 - y);
    refused(
        dir.path(),
        &["q0.exr", "q1.exr", "q2.exr"],
        &[
            "streak: error: merge: the tiles leave",
            &format!("{area} of the frame's 72x54 pixels uncovered, within x {x}..72, y {y}..54"),
        ],
    );
}

#[test]
fn overlapping_tiles_are_refused() {
    let dir = quarters();
    let d = dir.path();
    run_ok(
        &[
            "render", "s.rib", "--crop", "0", "0.6", "0", "0.5", "-o", "wide.exr",
        ],
        d,
    );
    let x1 = crop_edge(0.6, 72);
    refused(
        d,
        &["wide.exr", "q1.exr", "q2.exr", "q3.exr"],
        &[&format!(
            "q1.exr: error: overlaps `wide.exr` in pixels x 36..{x1}, y 0..27"
        )],
    );
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "q3.exr", "q2.exr"],
        &[
            "q2.exr: error: overlaps `q2.exr`",
            "the same file is given twice",
        ],
    );
}

#[test]
fn tiles_of_another_scene_or_other_settings_are_refused() {
    let dir = quarters();
    let d = dir.path();
    // One byte more is another stream, even with the same picture.
    std::fs::write(
        d.join("other.rib"),
        scene("PixelFilter \"gaussian\" 2 2", "#"),
    )
    .unwrap();
    run_ok(
        &["render", "other.rib", "--tile", "3/4", "-o", "other3.exr"],
        d,
    );
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "other3.exr"],
        &["other3.exr: error: comes from a different RIB stream than `q0.exr` (digest sha256:"],
    );
    // The same stream with procedural code refused.
    run_ok(
        &[
            "render",
            "s.rib",
            "--tile",
            "3/4",
            "--no-exec",
            "-o",
            "noexec3.exr",
        ],
        d,
    );
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "noexec3.exr"],
        &[
            "noexec3.exr: error: was rendered with other settings than `q0.exr`",
            "no-exec=1",
            "no-exec=0",
        ],
    );
}

#[test]
fn tiles_of_another_frame_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let one = scene("PixelFilter \"gaussian\" 2 2", "");
    let two = format!("FrameBegin 1\n{one}FrameEnd\nFrameBegin 2\n{one}FrameEnd\n");
    std::fs::write(d.join("two.rib"), two).unwrap();
    run_ok(
        &[
            "render", "two.rib", "--frames", "1", "--tile", "0/2", "-o", "a.exr",
        ],
        d,
    );
    run_ok(
        &[
            "render", "two.rib", "--frames", "2", "--tile", "1/2", "-o", "b.exr",
        ],
        d,
    );
    refused(
        d,
        &["a.exr", "b.exr"],
        &[
            "b.exr: error: was rendered with other settings",
            "frame=2",
            "frame=1",
        ],
    );
}

/// Files that are not Streak's tiles: not EXR, missing, without provenance, of another
/// size, or with other channels.
#[test]
fn files_that_are_not_streak_tiles_are_refused() {
    let dir = quarters();
    let d = dir.path();
    refused(
        d,
        &["q0.exr", "s.rib"],
        &["s.rib: error: not an OpenEXR file"],
    );
    refused(
        d,
        &["q0.exr", "gone.exr"],
        &["gone.exr: error: cannot read:"],
    );
    let q3 = read_planes(&d.join("q3.exr")).unwrap();
    let write = |name: &str, p: Planes| write_planes(p, &d.join(name)).unwrap();
    write(
        "bare.exr",
        Planes {
            provenance: None,
            ..q3.clone()
        },
    );
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "bare.exr"],
        &["bare.exr: error: its header has no `streak/digest`"],
    );
    write(
        "taller.exr",
        Planes {
            display: (72, 60),
            ..q3.clone()
        },
    );
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "taller.exr"],
        &["taller.exr: error: its frame is 72x60 pixels, but `q0.exr`'s is 72x54"],
    );
    let mut fewer = q3.clone();
    fewer.channels.retain(|(n, _)| n != "A");
    write("no-alpha.exr", fewer);
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "no-alpha.exr"],
        &["no-alpha.exr: error: holds the channels B G R, but `q0.exr` holds A B G R"],
    );
}

#[test]
fn the_output_must_be_a_new_exr() {
    let dir = quarters();
    let d = dir.path();
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "q3.exr", "-o", "out.png"],
        &["streak: error: -o `out.png`: merge writes OpenEXR"],
    );
    assert!(!d.join("out.png").exists());
    let before = std::fs::read(d.join("q3.exr")).unwrap();
    refused(
        d,
        &["q0.exr", "q1.exr", "q2.exr", "q3.exr", "-o", "./q3.exr"],
        &["streak: error: -o `./q3.exr` is one of the tiles (`q3.exr`)"],
    );
    assert_eq!(std::fs::read(d.join("q3.exr")).unwrap(), before);
}
