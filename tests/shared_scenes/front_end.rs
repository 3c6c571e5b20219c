//! The RIB front end on the external files.

use std::path::{Path, PathBuf};

use streak::rib::{Diagnostics, parse};

fn external_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().contains(".rib") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Every external file parses without an error, the binary RIB ones (plain and gzipped)
/// included.
pub fn every_external_scene_parses(shared: &Path) {
    let files = external_files(&shared.join("scenes-external"));
    assert!(files.len() >= 30, "found {} files", files.len());
    for f in &files {
        let bytes = streak::internals::rib::source::read_rib(f).unwrap();
        let (reqs, d) = streak::rib::record(&bytes, "t.rib");
        let errors = crate::common::errors(&d);
        assert!(errors.is_empty(), "{}: {errors:?}", f.display());
        assert!(!reqs.is_empty(), "{}", f.display());
    }
}

/// Building scenes from the external files: the ones the core cannot render yet warn and go
/// on; no error is reported except for missing plugins or helpers.
pub fn external_scenes_build_with_warnings_only(shared: &Path) {
    for f in external_files(&shared.join("scenes-external")) {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let bytes = streak::internals::rib::source::read_rib(&f).unwrap();
        let mut d = Diagnostics::new();
        let mut frames = 0;
        {
            let mut ctx = streak::internals::ri::Context::new(Box::new(|_scene, _| frames += 1));
            ctx.set_base_dir(f.parent().map(Path::to_path_buf));
            parse(&bytes, &f.to_string_lossy(), &mut ctx, &mut d);
        }
        let errors = crate::common::errors(&d);
        // testcommands.rib is a writer test full of deliberately odd requests.
        if name != "testcommands.rib" {
            assert!(errors.is_empty(), "{name}: {errors:?}");
        }
        let _ = frames;
    }
}
