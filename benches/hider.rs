//! The hider: static against moving micropolygons at equal samples, and a grid spinning
//! one and a half turns, whose sub-keys (dozens) take the general moving path.

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use smallvec::smallvec;
use streak::geom::CornerVars;
use streak::geom::patch::Bilinear;
use streak::motion::Motion;
use streak::reyes::camera::Camera;
use streak::reyes::grid::{GridInput, make_grid};
use streak::reyes::hider::Samples;
use streak::ri::transform::Op;
use streak::ri::{Attributes, Chain, Options, Projection};
use streak::sample::Patterns;

/// How the benchmark grid moves.
#[derive(Clone, Copy, PartialEq)]
enum GridMotion {
    Still,
    Sliding,
    Spinning,
}

fn setup(motion: GridMotion) -> (Camera, streak::reyes::grid::Grid) {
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
    let surface = Bilinear::new(smallvec![quad], smallvec![], CornerVars::default());
    let mut xform = Chain::identity();
    if motion == GridMotion::Spinning {
        xform.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![Op::Rotate(0.0, DVec3::Z), Op::Rotate(540.0, DVec3::Z)],
        ));
    }
    if motion == GridMotion::Sliding {
        xform.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![
                Op::Translate(DVec3::new(-0.1, 0.0, 0.0)),
                Op::Translate(DVec3::new(0.1, 0.0, 0.0)),
            ],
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
    };
    let (grid, _, _) = make_grid(&cam, &input, 48, 48);
    (cam, grid)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("hider");
    for (name, motion) in [
        ("static_grid", GridMotion::Still),
        ("moving_grid", GridMotion::Sliding),
        ("spinning_grid", GridMotion::Spinning),
    ] {
        let (cam, grid) = setup(motion);
        let patterns = Arc::new(Patterns::new(1, 4, 4, true));
        let mut s = Samples::new();
        s.reset(16, 16, 32, 32, &patterns, (0.0, 1.0));
        s.sample_grid(&grid, &cam);
        eprintln!(
            "hider/{name}: {} tests, {} hits, efficiency {:.1}%",
            s.tests,
            s.hits,
            100.0 * s.hits as f64 / s.tests.max(1) as f64
        );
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

criterion_group!(benches, bench);
criterion_main!(benches);
