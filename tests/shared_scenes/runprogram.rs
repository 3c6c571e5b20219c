//! The RunProgram scene among the external files, whose helper is missing.

use std::path::Path;

pub fn the_aqsis_runprogram_scene_quotes_pythons_complaint(shared: &Path) {
    // Its helper script, sphereproc.py, is not in the collection: python starts, cannot
    // open it, says so on its standard error and exits 2 before reading a request.
    let rib =
        shared.join("scenes-external/aqsis/testing/regression/RIBs/Procedurals/runsphereproc.rib");
    let dir = tempfile::tempdir().unwrap();
    let o = crate::common::streak_in(dir.path())
        .arg("render")
        .arg(&rib)
        .args(["-o", "out.png"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let first = err.lines().next().unwrap_or("");
    assert!(
        first.starts_with(&format!("{}:12:1: error:", rib.display())),
        "{err}"
    );
    if streak::internals::exec::helpers::find_in_path("python").is_none() {
        assert!(first.contains("cannot find `python`"), "{err}");
        return;
    }
    assert!(
        first.contains("`python sphereproc.py` with datablock `1.0`: exited with status 2 before reading its request")
            && first.ends_with("its standard error:"),
        "{err}"
    );
    // Python's own line follows, indented, and nothing of it is printed raw.
    let second = err.lines().nth(1).unwrap_or("");
    assert!(
        second.starts_with("    ") && second.contains("sphereproc.py"),
        "{err}"
    );
    assert!(
        err.lines()
            .filter(|l| l.contains("can't open file"))
            .all(|l| l.starts_with("    ")),
        "{err}"
    );
}
