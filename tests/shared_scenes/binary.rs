//! The binary RIB files among the external ones, against their ASCII twins.

use std::path::{Path, PathBuf};

use streak::internals::rib::writer::RibWriter;
use streak::rib::{Request, record};

fn scene(shared: &Path, rel: &str) -> PathBuf {
    shared.join("scenes-external").join(rel)
}

/// The requests of a file as `streak cat` would print them, one a line.
fn cat_lines(path: &Path) -> Vec<String> {
    let bytes = streak::internals::rib::source::read_rib(path).unwrap();
    let (reqs, d) = record(&bytes, &path.to_string_lossy());
    assert_eq!(
        d.errors,
        0,
        "{}: {:?}",
        path.display(),
        crate::common::errors(&d)
    );
    let mut w = RibWriter::new();
    reqs.iter()
        .map(|r: &Request| {
            let mut s = String::new();
            w.write(r, &mut s);
            s.trim().to_string()
        })
        .collect()
}

/// Whether two printed requests say the same, numbers allowed to differ by what the ASCII
/// twin's printing lost: it writes single-precision values with six decimals (`%f`).
fn same_request(a: &str, b: &str) -> bool {
    same_request_within(a, b, 5e-7)
}

/// As `same_request`, numbers allowed to differ by `abs` beside the rounding to single.
fn same_request_within(a: &str, b: &str, abs: f64) -> bool {
    let (wa, wb): (Vec<&str>, Vec<&str>) = (a.split(' ').collect(), b.split(' ').collect());
    wa.len() == wb.len()
        && wa.iter().zip(&wb).all(|(x, y)| {
            let num = |s: &str| s.trim_matches(|c| c == '[' || c == ']').parse::<f64>().ok();
            match (num(x), num(y)) {
                (Some(p), Some(q)) => {
                    x.starts_with('[') == y.starts_with('[')
                        && x.ends_with(']') == y.ends_with(']')
                        && (p - q).abs() <= abs + 1.2e-7 * p.abs().max(q.abs())
                }
                _ => x == y,
            }
        })
}

/// Compares two files request by request; `differ` lists the lines (0-based) where the
/// twins are known to say different things, which must differ, and nowhere else.
fn assert_twins(binary: &Path, ascii: &Path, differ: &[usize]) {
    let (b, a) = (cat_lines(binary), cat_lines(ascii));
    assert_eq!(b.len(), a.len(), "{}", binary.display());
    assert!(b.len() > 10);
    for (i, (x, y)) in b.iter().zip(&a).enumerate() {
        // The binary version is fixed-point with two bytes after the point: 3.03 to
        // within half of 1/65536.
        let same = if x.starts_with("version") {
            same_request_within(x, y, 1.0 / 131072.0)
        } else {
            same_request(x, y)
        };
        if differ.contains(&i) {
            assert!(!same, "line {i} was expected to differ: {x}");
        } else {
            assert!(same, "{}: line {i}:\n  {x}\n  {y}", binary.display());
        }
    }
}

pub fn the_aqsis_binary_scenes_parse_to_their_ascii_twin(shared: &Path) {
    let dir = "aqsis/testing/regression/RIBs/RIBProcessing";
    let twin = scene(shared, &format!("{dir}/ascii_gzip.rib"));
    // Line 9 is the Display request: each file names its own image.
    for f in ["binary.rib", "binary_gzip.rib"] {
        let path = scene(shared, &format!("{dir}/{f}"));
        assert_twins(&path, &twin, &[9]);
        let display = &cat_lines(&path)[9];
        let stem = f.trim_end_matches(".rib");
        assert!(
            display.starts_with(&format!("Display \"{stem}.tif\"")),
            "{display}"
        );
    }
    // binary_gzip.rib is gzip of a binary stream, not of ASCII.
    let raw = std::fs::read(scene(shared, &format!("{dir}/binary_gzip.rib"))).unwrap();
    assert_eq!(&raw[..2], &[0x1f, 0x8b]);
    let inflated = streak::internals::rib::source::maybe_gunzip(raw).unwrap();
    assert!(inflated.iter().any(|&b| b >= 0o200));
}

pub fn the_ricpp_binary_scene_parses_to_its_ascii_twin(shared: &Path) {
    let dir = "ricpp/ricpp2/RibSamples";
    let bin = scene(shared, &format!("{dir}/testbin.rib"));
    let twin = scene(shared, &format!("{dir}/testascii.rib"));
    // testbin.rib opens with a structure comment its twin lacks, and numbers its light 1
    // where the twin says 0; everything else is the same.
    let mut b = cat_lines(&bin);
    assert_eq!(b.remove(0), "##RenderMan RIB-Structure 1.1");
    let a = cat_lines(&twin);
    assert_eq!(b.len(), a.len());
    for (i, (x, y)) in b.iter().zip(&a).enumerate() {
        if x.starts_with("LightSource") {
            let renumbered = x.replacen("\"windowlight\" 1 ", "\"windowlight\" 0 ", 1);
            assert_ne!(renumbered, *x);
            assert!(same_request(&renumbered, y), "line {i}:\n  {x}\n  {y}");
        } else {
            assert!(same_request(x, y), "line {i}:\n  {x}\n  {y}");
        }
    }
}

pub fn the_binary_scenes_render(shared: &Path) {
    for rel in [
        "aqsis/testing/regression/RIBs/RIBProcessing/binary.rib",
        "aqsis/testing/regression/RIBs/RIBProcessing/binary_gzip.rib",
        "ricpp/ricpp2/RibSamples/testbin.rib",
    ] {
        let path = scene(shared, rel);
        let dir = tempfile::tempdir().unwrap();
        let o = crate::common::streak(
            &["render", &path.to_string_lossy(), "-o", "out.png"],
            dir.path(),
        );
        assert!(
            o.status.success(),
            "{rel}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(dir.path().join("out.png").is_file(), "{rel}");
        // And the frame has the sphere in it.
        let bytes = streak::internals::rib::source::read_rib(&path).unwrap();
        let (frames, d) = streak::session::render_rib(&bytes, rel, 2);
        assert_eq!(d.errors, 0, "{rel}: {:?}", crate::common::errors(&d));
        let covered = crate::common::alpha(&frames[0])
            .iter()
            .filter(|&&a| a > 0.0)
            .count();
        assert!(covered > 0, "{rel}: nothing on screen");
    }
}
