//! `streak check-bounds` and `render --check-bounds`: children outside their procedural's
//! bound are found at the time they escape, conforming ones pass, and the reports name the
//! child's request and the parent.

use std::path::Path;
use std::process::Output;

mod common;
use common::streak;

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A sphere of radius 0.5 on a three-key path whose middle key is at `mid` along x; the
/// end keys are at the origin.
fn three_key_sphere(mid: f64, prelude: &str) -> String {
    format!(
        "AttributeBegin\n{prelude}MotionBegin [0 0.5 1]\nTranslate 0 0 0\nTranslate {mid} 0 0\nTranslate 0 0 0\nMotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n"
    )
}

const CAMERA: &str =
    "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nShutter 0 1\nTranslate 0 0 10\n";

fn scene(dir: &Path, archive: &str, body: &str) -> String {
    std::fs::write(dir.join("child.rib"), body).unwrap();
    let main = format!(
        "{CAMERA}WorldBegin\nAttribute \"identifier\" \"name\" \"bob\"\nProcedural \"DelayedReadArchive\" [\"{archive}\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"
    );
    std::fs::write(dir.join("main.rib"), main).unwrap();
    "main.rib".into()
}

#[test]
fn a_middle_key_that_escapes_is_reported_with_its_time_and_overshoot() {
    let dir = tempfile::tempdir().unwrap();
    let main = scene(dir.path(), "child.rib", &three_key_sphere(3.0, ""));
    let o = streak(&["check-bounds", &main], dir.path());
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    // The Sphere is on line 7 of the archive; 3 + 0.5 - 1 = 2.5 units past x = 1.
    assert!(err.contains("child.rib:7:1: error:"), "{err}");
    assert!(err.contains("DelayedReadArchive \"child.rib\""), "{err}");
    assert!(err.contains("identifier \"bob\""), "{err}");
    assert!(err.contains("by 2.500000"), "{err}");
    assert!(err.contains("at time 0.5"), "{err}");
    assert!(out.contains("1 outside"), "{out}");
}

#[test]
fn a_conforming_rotated_child_passes() {
    // Rotated, and moving 0.4 at the middle key: 0.9 from the centre at most, inside the
    // unit box. The sphere's rotated object box would reach 1.14 and be a false alarm.
    let dir = tempfile::tempdir().unwrap();
    let main = scene(
        dir.path(),
        "child.rib",
        &three_key_sphere(0.4, "Rotate 45 1 1 0\n"),
    );
    let o = streak(&["check-bounds", &main], dir.path());
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(
        out.contains("1 procedurals expanded, 1 children checked, 0 outside"),
        "{out}"
    );
}

#[test]
fn off_screen_and_nested_procedurals_are_checked_too() {
    // The parent is far off screen; its child is a procedural that is fine, and the
    // grandchild escapes its own parent.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("leaf.rib"), three_key_sphere(2.0, "")).unwrap();
    std::fs::write(
        dir.path().join("mid.rib"),
        "Procedural \"DelayedReadArchive\" [\"leaf.rib\"] [-0.5 0.5 -0.5 0.5 -0.5 0.5]\n",
    )
    .unwrap();
    let main = format!(
        "{CAMERA}WorldBegin\nTranslate 500 0 0\nProcedural \"DelayedReadArchive\" [\"mid.rib\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"
    );
    std::fs::write(dir.path().join("main.rib"), main).unwrap();
    let o = streak(&["check-bounds", "main.rib"], dir.path());
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(out.contains("2 procedurals expanded"), "{out}");
    assert!(err.contains("leaf.rib:7:1: error:"), "{err}");
    assert!(err.contains("DelayedReadArchive \"leaf.rib\""), "{err}");
    assert!(!err.contains("mid.rib:1"), "{err}");
}

#[test]
fn render_check_bounds_warns_and_still_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let main = scene(dir.path(), "child.rib", &three_key_sphere(3.0, ""));
    let o = streak(
        &["render", "--check-bounds", &main, "-o", "out.png"],
        dir.path(),
    );
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("child.rib:7:1: warning:"), "{err}");
    // Without the flag the render is silent, as RenderMan is.
    let o = streak(&["render", &main, "-o", "out.png"], dir.path());
    let (_, err) = text(&o);
    assert!(o.status.success());
    assert!(!err.contains("escapes"), "{err}");
}

#[test]
fn a_missing_archive_is_an_error_in_check_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let main = scene(dir.path(), "nowhere.rib", "");
    let o = streak(&["check-bounds", &main], dir.path());
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("main.rib:7:1: error:"), "{err}");
    assert!(err.contains("nowhere.rib"), "{err}");
}
