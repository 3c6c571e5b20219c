//! Archives inside zip files (`cache.zip!member.rib`) through ReadArchive and
//! DelayedReadArchive, the zip found along the archive searchpath. Coverage is checked
//! against the disc the sphere projects to, worked out here, not against earlier renders.

use std::io::Write;
use std::path::Path;

use streak::session::render_rib;

/// Orthographic camera where one world unit is one pixel, 40x30, box filter one pixel wide,
/// so a pixel's alpha is the share of its own samples the sphere covers.
const ORTHO: &str = "Format 40 30 1\nProjection \"orthographic\"\nScreenWindow 0 40 -30 0\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\n";

/// The sphere the archives draw: centre (20, 15) in pixels, radius 6.
const BALL: &str = "AttributeBegin\nTranslate 20 15 0\nSphere 6 -6 6 360\nAttributeEnd\n";
const CENTRE: [f64; 2] = [20.0, 15.0];
const RADIUS: f64 = 6.0;

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

/// Writes a zip file holding `members`, deflated.
fn make_zip(path: &Path, members: &[(&str, &[u8])]) {
    let mut w = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in members {
        w.start_file(*name, opts).unwrap();
        w.write_all(bytes).unwrap();
    }
    w.finish().unwrap();
}

/// A folder `caches` holding `cache.zip`, whose members draw the ball in several ways.
fn cache_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let caches = dir.path().join("caches");
    std::fs::create_dir(&caches).unwrap();
    // Beside the zip, for a member that reads a plain archive by a relative name.
    std::fs::write(caches.join("beside.rib"), BALL).unwrap();
    make_zip(
        &caches.join("cache.zip"),
        &[
            ("ball.rib", BALL.as_bytes()),
            ("sub/ball.rib.gz", &gzip(BALL.as_bytes())),
            ("reads_beside.rib", b"ReadArchive \"beside.rib\"\n"),
            (
                "reads_itself.rib",
                b"ReadArchive \"cache.zip!reads_itself.rib\"\n",
            ),
            ("broken.rib", b"Sphere 6 -6 6 360\nSphere \"six\"\n"),
        ],
    );
    dir
}

fn render(dir: &Path, body: &str) -> (Vec<streak::session::RenderedFrame>, Vec<String>) {
    let src = format!(
        "{ORTHO}Option \"searchpath\" \"archive\" [\"{}\"]\nWorldBegin\nSurface \"constant\"\n{body}\nWorldEnd\n",
        dir.join("caches").display()
    );
    let (frames, d) = render_rib(src.as_bytes(), "scene.rib", 2);
    let msgs = d.items.iter().map(|x| x.to_string()).collect();
    (frames, msgs)
}

/// Every pixel wholly inside the disc is covered, every pixel wholly outside it is empty,
/// and the total is the disc's area to within the sampling of its edge pixels.
fn assert_ball(f: &streak::session::RenderedFrame) {
    let alpha = crate::common::alpha(f);
    let (w, h) = (40, 30);
    let mut total = 0.0;
    for y in 0..h {
        for x in 0..w {
            let a = alpha[y * w + x] as f64;
            total += a;
            // Nearest and farthest points of the pixel square from the centre.
            let (x0, y0) = (x as f64, y as f64);
            let near = |lo: f64, c: f64| (c.clamp(lo, lo + 1.0) - c).abs();
            let far = |lo: f64, c: f64| (lo - c).abs().max((lo + 1.0 - c).abs());
            let dmin = near(x0, CENTRE[0]).hypot(near(y0, CENTRE[1]));
            let dmax = far(x0, CENTRE[0]).hypot(far(y0, CENTRE[1]));
            if dmax < RADIUS {
                assert!(a > 0.999, "pixel ({x},{y}) inside the disc has alpha {a}");
            }
            if dmin > RADIUS {
                assert!(a < 1e-6, "pixel ({x},{y}) outside the disc has alpha {a}");
            }
        }
    }
    let area = std::f64::consts::PI * RADIUS * RADIUS;
    assert!(
        (total - area).abs() < 0.03 * area,
        "covered {total} pixels, the disc has {area}"
    );
}

fn render_ok(dir: &Path, body: &str) -> streak::session::RenderedFrame {
    let (mut frames, msgs) = render(dir, body);
    assert!(msgs.is_empty(), "{body}: {msgs:?}");
    assert_eq!(frames.len(), 1);
    frames.remove(0)
}

#[test]
fn read_archive_renders_a_member_found_along_the_searchpath() {
    let dir = cache_dir();
    for name in ["cache.zip!ball.rib", "cache.zip!sub/ball.rib.gz"] {
        assert_ball(&render_ok(dir.path(), &format!("ReadArchive \"{name}\"")));
    }
}

#[test]
fn delayed_read_archive_renders_a_member_found_along_the_searchpath() {
    let dir = cache_dir();
    let f = render_ok(
        dir.path(),
        "Procedural \"DelayedReadArchive\" [\"cache.zip!ball.rib\"] [14 26 9 21 -6 6]",
    );
    assert_eq!(f.result.counts.procs_expanded, 1);
    assert_ball(&f);
}

#[test]
fn names_in_a_member_resolve_beside_the_zip() {
    let dir = cache_dir();
    // With no searchpath entry for the folder: only the member's own folder (the zip's)
    // can supply `beside.rib`.
    let zip = dir.path().join("caches/cache.zip");
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nReadArchive \"{}!reads_beside.rib\"\nWorldEnd\n",
        zip.display()
    );
    let (mut frames, d) = render_rib(src.as_bytes(), "scene.rib", 2);
    assert_eq!(d.errors, 0, "{:?}", d.items);
    assert_ball(&frames.remove(0));
}

#[test]
fn a_missing_member_is_an_error_naming_the_request_the_archive_and_the_member() {
    let dir = cache_dir();
    for body in [
        "ReadArchive \"cache.zip!nothing.rib\"",
        "Procedural \"DelayedReadArchive\" [\"cache.zip!nothing.rib\"] [14 26 9 21 -6 6]",
    ] {
        let (frames, msgs) = render(dir.path(), body);
        assert_eq!(frames.len(), 1);
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        let m = &msgs[0];
        assert!(m.starts_with("scene.rib:11:1: error:"), "{m}");
        assert!(m.contains("cache.zip` has no member `nothing.rib`"), "{m}");
        assert_eq!(crate::common::alpha(&frames[0]).iter().sum::<f32>(), 0.0);
    }
}

#[test]
fn a_zip_not_on_the_searchpath_is_not_found() {
    let dir = cache_dir();
    let (_, msgs) = render(dir.path(), "ReadArchive \"other.zip!ball.rib\"");
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].contains("error: ReadArchive: cannot find `other.zip!ball.rib`"),
        "{msgs:?}"
    );
}

#[test]
fn a_file_that_is_not_a_zip_and_a_zip_in_a_zip_are_errors() {
    let dir = cache_dir();
    std::fs::write(dir.path().join("caches/fake.zip"), BALL).unwrap();
    let (_, msgs) = render(dir.path(), "ReadArchive \"fake.zip!ball.rib\"");
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].contains("fake.zip` is not a readable zip file"),
        "{msgs:?}"
    );

    let (_, msgs) = render(dir.path(), "ReadArchive \"cache.zip!inner.zip!ball.rib\"");
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(
        msgs[0].contains("zip files inside zip files are not supported"),
        "{msgs:?}"
    );
}

#[test]
fn errors_inside_a_member_are_located_in_the_member() {
    let dir = cache_dir();
    let (frames, msgs) = render(dir.path(), "ReadArchive \"cache.zip!broken.rib\"");
    assert_eq!(frames.len(), 1);
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(msgs[0].contains("cache.zip!broken.rib:2:"), "{msgs:?}");
    assert!(msgs[0].contains("error:"), "{msgs:?}");
}

#[test]
fn a_member_reading_itself_is_refused() {
    let dir = cache_dir();
    let (_, msgs) = render(dir.path(), "ReadArchive \"cache.zip!reads_itself.rib\"");
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert!(msgs[0].contains("includes itself"), "{msgs:?}");
}
