//! The hider: static against moving micropolygons at equal samples; the same slide as 2
//! and as 5 keys, made by a moving transform or by deforming the patch itself; the 2-key
//! slide through each moving path in turn (the sheared index, the time strata, the general
//! path); a grid rushing at the eye; and a grid spinning one and a half turns, whose
//! sub-keys (dozens) take the general moving path. See docs/benchmarks.md.

use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DVec3, Vec3};
use smallvec::smallvec;
use streak::internals::geom::CornerVars;
use streak::internals::geom::patch::Bilinear;
use streak::internals::motion::Motion;
use streak::internals::reyes::camera::Camera;
use streak::internals::reyes::grid::{Grid, GridInput, make_grid};
use streak::internals::reyes::hider::Samples;
use streak::internals::ri::options::MotionPaths;
use streak::internals::ri::transform::Op;
use streak::internals::ri::{Attributes, Chain, Options, Projection};
use streak::internals::sample::Patterns;

/// How the benchmark grid moves.
#[derive(Clone, Copy, PartialEq)]
enum GridMotion {
    Still,
    /// A slide of 0.2 units along x over the shutter, by a Translate with this many keys.
    Sliding(usize),
    /// The same slide, by this many deformation keys of the patch's own vertices.
    Deforming(usize),
    Spinning,
    /// A Translate from depth 5 to depth 0.5 over the shutter: ten times larger at the end.
    Rushing,
}

/// The slide's offset along x at `keys` evenly spaced times, and those times. The path is
/// a straight line whatever the count, so 2 and 5 keys cover the same samples.
fn slide(keys: usize) -> Vec<(f64, f64)> {
    (0..keys)
        .map(|k| {
            let t = k as f64 / (keys - 1) as f64;
            (t, -0.1 + 0.2 * t)
        })
        .collect()
}

fn setup(motion: GridMotion) -> (Camera, Grid) {
    let opts = Options {
        xres: 64,
        yres: 64,
        projection: Projection::Perspective { fov: 40.0 },
        shutter: (0.0, 1.0),
        samples: (4, 4),
        ..Options::default()
    };
    let cam = Camera::new(&opts, Arc::new(Chain::identity()));
    let quad = [
        DVec3::new(-1.0, -1.0, 5.0),
        DVec3::new(1.0, -1.0, 5.0),
        DVec3::new(-1.0, 1.0, 5.0),
        DVec3::new(1.0, 1.0, 5.0),
    ];
    let surface = match motion {
        GridMotion::Deforming(keys) => {
            let path = slide(keys);
            Bilinear::new(
                path.iter()
                    .map(|&(_, dx)| quad.map(|p| p + DVec3::new(dx, 0.0, 0.0)))
                    .collect(),
                path.iter().map(|&(t, _)| t).collect(),
                CornerVars::default(),
            )
        }
        _ => Bilinear::new(smallvec![quad], smallvec![], CornerVars::default()),
    };
    let mut xform = Chain::identity();
    if motion == GridMotion::Spinning {
        xform.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![Op::Rotate(0.0, DVec3::Z), Op::Rotate(540.0, DVec3::Z)],
        ));
    }
    if motion == GridMotion::Rushing {
        xform.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![
                Op::Translate(DVec3::ZERO),
                Op::Translate(DVec3::new(0.0, 0.0, -4.5)),
            ],
        ));
    }
    if let GridMotion::Sliding(keys) = motion {
        let path = slide(keys);
        let times: Vec<f64> = path.iter().map(|&(t, _)| t).collect();
        xform.push(Motion::from_keys(
            &times,
            path.iter()
                .map(|&(_, dx)| Op::Translate(DVec3::new(dx, 0.0, 0.0)))
                .collect(),
        ));
    }
    let attrs = Attributes::default();
    let input = GridInput {
        surface: &surface,
        attrs: &attrs,
        xform: &xform,
        lights: &[],
        key: 1,
        origin: 1,
        raster_radius: 32.0,
        aovs: &streak::internals::reyes::aov::NO_AOVS,
    };
    let (grid, _, _) = make_grid(&cam, &input, 48, 48);
    (cam, grid)
}

/// Checks that a sliding grid is the still grid moved along the slide: at each of its key
/// times, every vertex sits at the still vertex plus the slide's offset then. A bench of
/// transform against deformation motion means nothing if the two move differently.
fn check_slide(name: &str, grid: &Grid, still: &Grid, keys: usize) {
    assert!(
        grid.times.len() >= keys,
        "hider/{name}: {} time keys, expected at least {keys}",
        grid.times.len()
    );
    for (k, &t) in grid.times.iter().enumerate() {
        let dx = -0.1 + 0.2 * t;
        for (p, q) in grid.pos[k].iter().zip(&still.pos[0]) {
            let want = *q + Vec3::new(dx, 0.0, 0.0);
            assert!(
                (*p - want).abs().max_element() < 1e-5,
                "hider/{name}: at t = {t} a vertex is at {p}, expected {want}"
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("hider");
    let (_, still) = setup(GridMotion::Still);
    let all = MotionPaths::All;
    // Hits of the 2-key slide through the default paths, which the forced paths must match.
    let mut slide_hits = None;
    for (name, motion, paths) in [
        ("static_grid", GridMotion::Still, all),
        // The earlier name of the 2-key transform slide (through the sheared index).
        ("moving_grid", GridMotion::Sliding(2), all),
        (
            "moving_grid_strata",
            GridMotion::Sliding(2),
            MotionPaths::Lean,
        ),
        (
            "moving_grid_general",
            GridMotion::Sliding(2),
            MotionPaths::General,
        ),
        ("transform_5key", GridMotion::Sliding(5), all),
        ("deform_2key", GridMotion::Deforming(2), all),
        ("deform_5key", GridMotion::Deforming(5), all),
        ("rushing_grid", GridMotion::Rushing, all),
        ("spinning_grid", GridMotion::Spinning, all),
    ] {
        let (cam, grid) = setup(motion);
        let patterns = Arc::new(Patterns::new(1, 4, 4, true));
        let mut s = Samples::new();
        s.paths = paths;
        // Twice, as every iteration below follows another: a sheared index is made at once
        // for a frame the worker's last buckets followed (`hider::sheared`).
        for _ in 0..2 {
            s.reset(16, 16, 32, 32, &patterns, (0.0, 1.0));
            s.sample_grid(&grid, &cam);
        }
        eprintln!(
            "hider/{name}: {} tests, {} hits, efficiency {:.1}%, {} micropolygons through \
             a sheared index",
            s.tests,
            s.hits,
            100.0 * s.hits as f64 / s.tests.max(1) as f64,
            s.frame_micropolygons
        );
        // Each forced path must record the hits the default paths record, and only the
        // default may use the sheared index: a bench of a path that is not taken, or that
        // draws another image, means nothing.
        if motion == GridMotion::Sliding(2) {
            let want = *slide_hits.get_or_insert(s.hits);
            assert_eq!(
                s.hits, want,
                "hider/{name}: hits differ from hider/moving_grid"
            );
            assert_eq!(
                s.frame_micropolygons > 0,
                paths == all,
                "hider/{name}: the sheared index served {} micropolygons",
                s.frame_micropolygons
            );
        }
        if let GridMotion::Sliding(keys) | GridMotion::Deforming(keys) = motion {
            check_slide(name, &grid, &still, keys);
        }
        g.bench_function(name, |b| {
            b.iter(|| {
                s.reset(16, 16, 32, 32, &patterns, (0.0, 1.0));
                s.sample_grid(&grid, &cam);
                s.hits
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // Short windows keep the whole set of benches within minutes on two shared cores;
    // criterion's command-line flags still override them.
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30)
        .without_plots();
    targets = bench
}
criterion_main!(benches);
