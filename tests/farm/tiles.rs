//! Tiles merge into the very file the unsplit render writes, for any tiling, thread count
//! and filter reach: each tile samples the pixels beyond its edge that its filter reads,
//! exactly as the whole frame does. The unsplit render is the independent reference:
//! it never crops, so the tiles and it share no window arithmetic.

use std::path::Path;

use streak::internals::output::exr::read_planes;

use super::support::{assert_same_file, crop_edge, run_ok, scene};

/// Renders every window of a tiling (each entry the arguments choosing one window) with
/// `threads`, merges them, and returns the merged file's name.
fn render_and_merge(
    dir: &Path,
    rib: &str,
    name: &str,
    windows: &[Vec<String>],
    threads: &str,
) -> String {
    let mut tiles = Vec::new();
    for (i, w) in windows.iter().enumerate() {
        let out = format!("{name}-{i}.exr");
        let mut args = vec!["render", rib, "-o", &out, "--threads", threads];
        args.extend(w.iter().map(String::as_str));
        run_ok(&args, dir);
        tiles.push(out);
    }
    // Given in reverse: merge does not depend on the order of its tiles.
    tiles.reverse();
    let merged = format!("{name}.exr");
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(String::as_str));
    args.extend(["-o", &merged]);
    run_ok(&args, dir);
    merged
}

fn grid(spec: &str, n: usize) -> Vec<Vec<String>> {
    (0..n)
        .map(|i| vec!["--tile".to_string(), format!("{i}/{spec}")])
        .collect()
}

fn crops(windows: &[[f64; 4]]) -> Vec<Vec<String>> {
    windows
        .iter()
        .map(|w| {
            let mut a = vec!["--crop".to_string()];
            a.extend(w.iter().map(|v| v.to_string()));
            a
        })
        .collect()
}

#[test]
fn tilings_merge_into_the_unsplit_render_for_wide_and_narrow_filters() {
    // gaussian 3 3 reaches past a pixel, so every sample is kept and weighted in the
    // filter pass; the 2 2 default is spread by the bucket that owns the samples;
    // catmull-rom 4 4 reaches two pixels with negative lobes.
    for filter in [
        "PixelFilter \"gaussian\" 3 3",
        "PixelFilter \"gaussian\" 2 2",
        "PixelFilter \"catmull-rom\" 4 4",
    ] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("s.rib"), scene(filter, "")).unwrap();
        run_ok(&["render", "s.rib", "-o", "full.exr", "--threads", "2"], d);
        let full = read_planes(&d.join("full.exr")).unwrap();
        let red = &full.channels.iter().find(|(n, _)| n == "R").unwrap().1;
        let mut distinct: Vec<u32> = red.iter().map(|v| v.to_bits()).collect();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(
            distinct.len() > 500,
            "{filter}: a nearly flat image ({} values)",
            distinct.len()
        );
        let tilings = [
            ("quarters", grid("4", 4), "1"),
            // Tiles 14 or 15 pixels wide and 18 high: narrower than a bucket, so tile
            // edges cut buckets and every tile's apron reaches into three others.
            ("fifteen", grid("5x3", 15), "3"),
            (
                "uneven",
                crops(&[
                    [0.0, 0.37, 0.0, 1.0],
                    [0.37, 1.0, 0.0, 0.61],
                    [0.37, 1.0, 0.61, 1.0],
                ]),
                "1",
            ),
        ];
        for (name, windows, threads) in tilings {
            let merged = render_and_merge(d, "s.rib", name, &windows, threads);
            assert_same_file(&d.join(&merged), &d.join("full.exr"));
        }
    }
}

#[test]
fn a_moving_crowd_frame_merges_into_the_unsplit_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run_ok(
        &[
            "crowd",
            "--characters",
            "30",
            "--seed",
            "7",
            "--spread",
            "5",
            "--width",
            "192",
            "--height",
            "108",
            "--out",
            ".",
        ],
        d,
    );
    let rib = "crowd-dra.rib";
    run_ok(
        &[
            "render",
            rib,
            "-o",
            "full.exr",
            "--threads",
            "1",
            "--stats-json",
            "full.json",
        ],
        d,
    );
    for (name, spec, n, threads) in [("four", "4", 4, "2"), ("six", "6", 6, "1")] {
        let merged = render_and_merge(d, rib, name, &grid(spec, n), threads);
        assert_same_file(&d.join(&merged), &d.join("full.exr"));
    }
    // A tile expands only the procedurals it reaches: each expands fewer than the whole
    // frame, and together they expand at least as many (those straddling an edge are
    // expanded by every tile they reach).
    let expanded = |json: &str| -> u64 {
        let s = std::fs::read_to_string(d.join(json)).unwrap();
        let at = s.find("\"expanded\": ").expect("stats have `expanded`") + 12;
        s[at..]
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let whole = expanded("full.json");
    assert!(whole > 100, "the crowd expanded only {whole} procedurals");
    let mut sum = 0;
    for i in 0..4 {
        let json = format!("t{i}.json");
        let tile = format!("{i}/4");
        run_ok(
            &[
                "render",
                rib,
                "--tile",
                &tile,
                "-o",
                "t.exr",
                "--stats-json",
                &json,
            ],
            d,
        );
        let e = expanded(&json);
        assert!(e < whole, "tile {i} expanded {e} of the frame's {whole}");
        sum += e;
    }
    assert!(sum >= whole, "the tiles expanded {sum}, the frame {whole}");
}

#[test]
fn a_tile_exr_places_the_tile_in_the_frame_and_records_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The stream's own CropWindow is replaced by the window asked for.
    std::fs::write(
        d.join("s.rib"),
        scene("PixelFilter \"gaussian\" 2 2", "CropWindow 0 0.5 0 0.5"),
    )
    .unwrap();
    std::fs::write(
        d.join("whole.rib"),
        scene("PixelFilter \"gaussian\" 2 2", ""),
    )
    .unwrap();
    run_ok(&["render", "whole.rib", "-o", "full.exr"], d);
    run_ok(&["render", "s.rib", "--tile", "5/3x2", "-o", "tile.exr"], d);
    run_ok(
        &[
            "render", "s.rib", "--crop", "0.25", "1", "0.1", "0.75", "-o", "crop.exr",
        ],
        d,
    );
    let full = read_planes(&d.join("full.exr")).unwrap();
    // Tile 5 of a 3x2 grid is column 2, row 1: x from 2/3 to 1, y from 1/2 to 1.
    for (file, ndc) in [
        ("tile.exr", [2.0 / 3.0, 1.0, 0.5, 1.0]),
        ("crop.exr", [0.25, 1.0, 0.1, 0.75]),
    ] {
        let p = read_planes(&d.join(file)).unwrap();
        let want = (
            crop_edge(ndc[0], 72),
            crop_edge(ndc[1], 72),
            crop_edge(ndc[2], 54),
            crop_edge(ndc[3], 54),
        );
        assert_eq!(p.display, (72, 54), "{file}");
        assert_eq!(p.window, want, "{file}");
        let prov = p.provenance.as_ref().expect("provenance");
        assert!(prov.digest.starts_with("sha256:") && prov.digest.len() == 7 + 64);
        assert!(
            prov.settings.contains(" frame=1 display=0 "),
            "{}",
            prov.settings
        );
        // Its pixels are the whole render's there (which also shows the stream's own
        // CropWindow played no part).
        let (x0, x1, y0, y1) = want;
        for ((name, part), (_, whole)) in p.channels.iter().zip(&full.channels) {
            for y in y0..y1 {
                for x in x0..x1 {
                    let i = ((y - y0) * (x1 - x0) + (x - x0)) as usize;
                    assert_eq!(
                        part[i].to_bits(),
                        whole[(y * 72 + x) as usize].to_bits(),
                        "{file} {name} ({x}, {y})"
                    );
                }
            }
        }
    }
}

#[test]
fn tiles_of_the_same_stream_under_other_paths_merge() {
    // Farm nodes may see the scene under another path: the digest is of the bytes.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rib = scene("PixelFilter \"gaussian\" 3 3", "");
    std::fs::write(d.join("s.rib"), &rib).unwrap();
    std::fs::create_dir(d.join("elsewhere")).unwrap();
    std::fs::write(d.join("elsewhere/shot.rib"), &rib).unwrap();
    run_ok(&["render", "s.rib", "-o", "full.exr"], d);
    run_ok(&["render", "s.rib", "--tile", "0/2", "-o", "a.exr"], d);
    run_ok(
        &[
            "render",
            "elsewhere/shot.rib",
            "--tile",
            "1/2",
            "-o",
            "b.exr",
        ],
        d,
    );
    run_ok(&["merge", "a.exr", "b.exr", "-o", "m.exr"], d);
    assert_same_file(&d.join("m.exr"), &d.join("full.exr"));
}

#[test]
fn tiles_of_a_stream_on_standard_input_merge_to_its_whole_render() {
    // Standard input can be read only once: it is held for the digest and parsed from
    // there, so its tiles carry the same digest as each other and merge.
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let src = super::support::scene("PixelFilter \"box\" 1 1", "");
    std::fs::write(d.join("scene.rib"), &src).unwrap();
    let render_stdin = |args: &[&str]| {
        let mut c = crate::common::streak_in(d);
        let mut child = c
            .args(args)
            .stdin(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(src.as_bytes())
            .unwrap();
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    render_stdin(&["render", "-", "-o", "whole.exr"]);
    render_stdin(&["render", "-", "--tile", "0/2", "-o", "t0.exr"]);
    render_stdin(&["render", "-", "--tile", "1/2", "-o", "t1.exr"]);
    super::support::run_ok(&["merge", "t0.exr", "t1.exr", "-o", "merged.exr"], d);
    super::support::assert_same_file(&d.join("whole.exr"), &d.join("merged.exr"));
    // A tile of the same scene read from its file has the same digest.
    super::support::run_ok(&["render", "scene.rib", "--tile", "1/2", "-o", "f1.exr"], d);
    super::support::run_ok(&["merge", "t0.exr", "f1.exr", "-o", "mixed.exr"], d);
    super::support::assert_same_file(&d.join("whole.exr"), &d.join("mixed.exr"));
}

#[test]
fn a_scene_read_from_a_named_pipe_renders_as_from_its_file() {
    // A pipe can be read only once, and the digest reads every input before it is
    // parsed: the pipe is held whole, not opened twice (the second open would wait for a
    // writer that never comes).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let src = super::support::scene("PixelFilter \"box\" 1 1", "");
    std::fs::write(d.join("scene.rib"), &src).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(d.join("pipe.rib"))
        .status()
        .unwrap();
    assert!(made.success());
    let path = d.join("pipe.rib");
    let writer = std::thread::spawn(move || std::fs::write(path, src).unwrap());
    super::support::run_ok(&["render", "pipe.rib", "-o", "piped.exr"], d);
    writer.join().unwrap();
    super::support::run_ok(&["render", "scene.rib", "-o", "file.exr"], d);
    super::support::assert_same_file(&d.join("file.exr"), &d.join("piped.exr"));
}
