//! Whole frames: the bundled bench scenes, and the like-for-like scenes in ../shared/bench
//! when that folder is present.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use streak::session::render_rib;

fn scenes() -> Vec<(String, PathBuf)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [root.join("scenes/bench"), root.join("../shared/bench")] {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            eprintln!("SKIPPED: {} is not present", dir.display());
            continue;
        };
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "rib"))
            .collect();
        files.sort();
        for f in files {
            out.push((f.file_stem().unwrap().to_string_lossy().into_owned(), f));
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame");
    g.sample_size(10);
    for (name, path) in scenes() {
        let src = std::fs::read(&path).unwrap();
        let file = path.to_string_lossy().into_owned();
        for threads in [1, 2] {
            g.bench_function(format!("{name}_t{threads}"), |b| {
                b.iter(|| render_rib(&src, &file, threads).0.len())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
