//! Whole frames: the bundled bench scenes, the like-for-like scenes in ../shared/bench when
//! that folder is present, the crowd in scenes/crowd/crowd-dra.rib at a few image sizes,
//! a generated crowd of N DelayedReadArchive figures, and the moving hider's hard cases
//! beside their still frames. See docs/benchmarks.md.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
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

/// Renders `src` once, checking it renders one frame without an error, and says what it
/// holds, so that a case's time can be read against its work.
fn checked(name: &str, src: &[u8], file: &str) {
    let (frames, d) = render_rib(src, file, 1);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(d.errors, 0, "frame/{name}: {msgs:?}");
    assert_eq!(frames.len(), 1, "frame/{name}: expected one frame");
    let c = &frames[0].result.counts;
    eprintln!(
        "frame/{name}: {} procedurals made, {} expanded, {} grids, {} micropolygons",
        c.procs_created, c.procs_expanded, c.grids, c.micropolygons
    );
}

/// `rib` with its image size set to `w` x `h`: each Format request is replaced (the
/// crowd's own is 640 x 360), or one is put first when there is none.
fn with_format(rib: &str, w: u32, h: u32) -> String {
    let format = format!("Format {w} {h} 1");
    let mut found = false;
    let mut out = String::with_capacity(rib.len() + 32);
    for line in rib.lines() {
        if line.trim_start().starts_with("Format ") {
            found = true;
            out.push_str(&format);
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    if !found {
        out.insert_str(0, &format!("{format}\n"));
    }
    out
}

/// One stand-in figure, about 1.8 units tall on y = 0: head, body, shoulders, skirt.
const FIGURE: &str = "AttributeBegin\nTranslate 0 1.6 0\nSphere 0.22 -0.22 0.22 360\nAttributeEnd\n\
     AttributeBegin\nTranslate 0 0.6 0\nRotate -90 1 0 0\nCylinder 0.25 0 0.8 360\n\
     Disk 0.8 0.25 360\nAttributeEnd\n\
     AttributeBegin\nRotate -90 1 0 0\nCone 0.6 0.3 360\nAttributeEnd\n";

/// A crowd of `n` figures on a square lattice over the same 50 x 40 unit patch of ground
/// (times `spread` a side) whatever `n` (so more figures stand closer), each a DelayedReadArchive of `figure.rib`
/// in its own attribute block with a colour and a 2-key Translate, seen from the camera
/// the bundled crowd uses.
fn generated_crowd(n: usize, spread: f64) -> String {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut s = String::from(
        "Format 320 180 1\nProjection \"perspective\" \"fov\" [35]\nPixelSamples 4 4\n\
         ShadingRate 1\nShutter 0 1\nTranslate 0 -0.5 30\nRotate -20 1 0 0\nWorldBegin\n\
         LightSource \"ambientlight\" 1 \"intensity\" [0.1]\n\
         LightSource \"distantlight\" 2 \"from\" [1 3 -2] \"to\" [0 0 0]\nSurface \"plastic\"\n",
    );
    for i in 0..n {
        let (col, row) = (i % side, i / side);
        let x = spread * (-25.0 + 50.0 * (col as f64 + 0.5) / side as f64);
        let z = spread * (-10.0 + 40.0 * (row as f64 + 0.5) / side as f64);
        // Colours and strides from the seat, so the scene is the same on every run.
        let h = |k: usize| ((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0;
        let _ = write!(
            s,
            "AttributeBegin\nColor [{:.3} {:.3} {:.3}]\nTranslate {x:.3} 0 {z:.3}\n\
             MotionBegin [0 1] Translate 0 0 0 Translate {:.3} 0 {:.3} MotionEnd\n\
             Procedural \"DelayedReadArchive\" [\"figure.rib\"] [-0.6 0.6 0 1.82 -0.6 0.6]\n\
             AttributeEnd\n",
            0.2 + 0.8 * h(1),
            0.2 + 0.8 * h(2),
            0.2 + 0.8 * h(3),
            0.3 * (h(4) - 0.5),
            0.3 * (h(5) - 0.5),
        );
    }
    s.push_str("WorldEnd\n");
    s
}

fn bench_scenes(c: &mut Criterion) {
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

fn bench_crowds(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame");
    g.sample_size(10);
    // Whatever the crowd file holds now: its figures are archives beside it, so it is
    // named by its own path for them to be found.
    let crowd = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/crowd/crowd-dra.rib");
    let file = crowd.to_string_lossy().into_owned();
    match std::fs::read_to_string(&crowd) {
        Ok(rib) => {
            for (w, h) in [(160, 90), (320, 180), (640, 360)] {
                let src = with_format(&rib, w, h).into_bytes();
                let name = format!("crowd_dra_{w}x{h}");
                checked(&name, &src, &file);
                g.bench_function(name, |b| b.iter(|| render_rib(&src, &file, 1).0.len()));
            }
        }
        Err(e) => eprintln!("SKIPPED: frame/crowd_dra_*: {}: {e}", crowd.display()),
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("figure.rib"), FIGURE).unwrap();
    let file = dir.path().join("crowd.rib").to_string_lossy().into_owned();
    // The whole crowd in frame, and the same lattice spread ten times wider a side, so
    // that most figures are off screen or far away and are never expanded.
    for (case, spread, counts) in [
        ("crowd_n", 1.0, &[100, 1000, 10_000][..]),
        ("crowd_n_wide", 10.0, &[1000, 10_000][..]),
    ] {
        for &n in counts {
            let src = generated_crowd(n, spread).into_bytes();
            checked(&format!("{case}/{n}"), &src, &file);
            g.bench_with_input(BenchmarkId::new(case, n), &src, |b, src| {
                b.iter(|| render_rib(src, &file, 1).0.len())
            });
        }
    }
    g.finish();
}

/// The moving hider's hard cases (`scenes/tests/motion`), each beside its still frame (the
/// same file with `Shutter 0 0`), on two threads: what their motion costs as a multiple of
/// the still frame.
fn bench_hard_motion(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame");
    g.sample_size(10);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/motion");
    for (name, scene) in [
        ("rush_at_eye", "rush-at-eye.rib"),
        ("pan_inside_sphere", "pan-inside-sphere.rib"),
    ] {
        let path = dir.join(scene);
        let file = path.to_string_lossy().into_owned();
        let rib = std::fs::read_to_string(&path).unwrap();
        assert!(
            rib.contains("Shutter 0 1"),
            "{scene} has moved off its shutter"
        );
        let still = rib.replace("Shutter 0 1", "Shutter 0 0");
        for (case, src) in [(name.to_string(), rib), (format!("{name}_still"), still)] {
            let src = src.into_bytes();
            checked(&case, &src, &file);
            g.bench_function(case, |b| b.iter(|| render_rib(&src, &file, 2).0.len()));
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // Frames take up to a second or so: ten samples in a short window keep the set within
    // minutes; criterion's command-line flags still override these.
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(10)
        .without_plots();
    targets = bench_scenes, bench_crowds, bench_hard_motion
}
criterion_main!(benches);
