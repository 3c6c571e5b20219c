//! Bad requests of `--tile`, `--crop` and `--frames` are errors that say what is wrong,
//! and nothing is rendered or written.

use super::support::{run_fails, run_ok, scene};

fn folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.rib"),
        scene("PixelFilter \"gaussian\" 2 2", ""),
    )
    .unwrap();
    dir
}

#[test]
fn bad_window_and_frame_requests_are_errors() {
    let dir = folder();
    let d = dir.path();
    for (args, says) in [
        (
            vec!["--tile", "3"],
            "streak: error: --tile `3`: expected I/N",
        ),
        (
            vec!["--tile", "one/4"],
            "streak: error: --tile `one/4`: expected I/N",
        ),
        (
            vec!["--tile", "-1/4"],
            "streak: error: --tile `-1/4`: expected I/N",
        ),
        (
            vec!["--tile", "0/0"],
            "streak: error: --tile `0/0`: there must be at least one tile",
        ),
        (
            vec!["--tile", "6/6"],
            "streak: error: --tile `6/6`: tile 6 does not exist; the 3x2 grid's 6 tiles are numbered 0 to 5",
        ),
        (
            vec!["--tile", "2/2x0"],
            "streak: error: --tile `2/2x0`: a grid needs at least one column",
        ),
        (
            vec!["--tile", "0/2", "--crop", "0", "1", "0", "1"],
            "streak: error: --crop and --tile both choose the window to render; give one",
        ),
        (
            vec!["--crop", "0", "1", "0", "two"],
            "streak: error: --crop `0 1 0 two`: `two` is not a number",
        ),
        (
            vec!["--crop", "-0.5", "1", "0", "1"],
            "streak: error: --crop `-0.5 1 0 1`: the window is in NDC",
        ),
        (
            vec!["--crop", "0.5", "0.2", "0", "1"],
            "streak: error: --crop `0.5 0.2 0 1`: the window is empty",
        ),
        (
            vec!["--frames", "2-1"],
            "streak: error: --frames `2-1`: the range `2-1` runs backwards",
        ),
        (
            vec!["--frames", "1,x"],
            "streak: error: --frames `1,x`: `x` is not a frame number",
        ),
        (
            vec!["--frames", "7"],
            "streak: error: --frames `7`: the stream has no frame 7",
        ),
    ] {
        let mut all = vec!["render", "s.rib", "-o", "out.exr"];
        all.extend(&args);
        run_fails(&all, d, &[says]);
        assert!(!d.join("out.exr").exists(), "{args:?} wrote an image");
    }
}

#[test]
fn a_tile_must_be_an_exr_and_hold_a_pixel() {
    let dir = folder();
    let d = dir.path();
    run_fails(
        &["render", "s.rib", "--tile", "1/4", "-o", "t.png"],
        d,
        &[
            "-o `t.png`: error: --tile writes OpenEXR",
            "`t.png` would be a PNG",
            "frame 1 not rendered",
        ],
    );
    assert!(!d.join("t.png").exists());
    // The stream's own Display, without -o.
    std::fs::write(
        d.join("tif.rib"),
        scene(
            "PixelFilter \"gaussian\" 2 2",
            "Display \"t.tif\" \"file\" \"rgba\"",
        ),
    )
    .unwrap();
    run_fails(
        &["render", "tif.rib", "--tile", "1/4"],
        d,
        &[
            "tif.rib:6:1: error: --tile writes OpenEXR",
            "`t.tif` would be a TIFF",
        ],
    );
    assert!(!d.join("t.tif").exists());
    // 100 columns of a 72-pixel-wide frame: some hold no pixel.
    run_fails(
        &["render", "s.rib", "--tile", "3/100x1", "-o", "thin.exr"],
        d,
        &[
            "streak: error: --tile 3/100x1 (column 3, row 0) holds no pixel of frame 1's 72x54 image",
            "use fewer tiles",
        ],
    );
    assert!(!d.join("thin.exr").exists());
    // A crop may still write a PNG of its pixels alone, as CropWindow does.
    run_ok(
        &[
            "render", "s.rib", "--crop", "0", "0.5", "0", "0.5", "-o", "c.png",
        ],
        d,
    );
    let png = image::open(d.join("c.png")).unwrap();
    assert_eq!((png.width(), png.height()), (36, 27));
}
