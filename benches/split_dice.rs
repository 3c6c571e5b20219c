//! Splitting and dicing, per primitive and grid size.

use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use smallvec::smallvec;
use streak::geom::patch::{Bilinear, Mesh};
use streak::geom::quadric::{Quadric, Shape};
use streak::geom::{CornerVars, Dir, Surface};

fn shapes() -> Vec<(&'static str, Arc<dyn Surface>)> {
    let q = |s: Shape| -> Arc<dyn Surface> { Arc::new(Quadric::new(s, CornerVars::default())) };
    let quad = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.2),
    ];
    vec![
        (
            "sphere",
            q(Shape::Sphere {
                r: 1.0,
                zmin: -1.0,
                zmax: 1.0,
                thetamax: 360.0,
            }),
        ),
        (
            "torus",
            q(Shape::Torus {
                rmaj: 1.0,
                rmin: 0.3,
                phimin: 0.0,
                phimax: 360.0,
                thetamax: 360.0,
            }),
        ),
        (
            "hyperboloid",
            q(Shape::Hyperboloid {
                p1: DVec3::new(1.0, 0.0, -1.0),
                p2: DVec3::new(0.0, 1.0, 1.0),
                thetamax: 360.0,
            }),
        ),
        (
            "bilinear",
            Arc::new(Bilinear::new(
                smallvec![quad],
                smallvec![],
                CornerVars::default(),
            )),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("split_dice");
    for (name, s) in shapes() {
        for n in [8usize, 16, 32] {
            g.bench_with_input(
                BenchmarkId::new(format!("{name}_dice"), n * n),
                &n,
                |b, &n| b.iter(|| s.dice(n, n).p[0].len()),
            );
        }
        g.bench_function(format!("{name}_split"), |b| {
            b.iter(|| s.split(Dir::U).len() + s.split(Dir::V).len())
        });
        g.bench_function(format!("{name}_bound"), |b| b.iter(|| s.bounds()[0]));
    }
    // A mesh of 4096 pieces split down to its leaves.
    let pieces: Vec<Arc<dyn Surface>> = (0..4096)
        .map(|i| {
            let (x, y) = ((i % 64) as f64, (i / 64) as f64);
            let c = [
                DVec3::new(x, y, 0.0),
                DVec3::new(x + 1.0, y, 0.0),
                DVec3::new(x, y + 1.0, 0.0),
                DVec3::new(x + 1.0, y + 1.0, 0.0),
            ];
            Arc::new(Bilinear::new(
                smallvec![c],
                smallvec![],
                CornerVars::default(),
            )) as Arc<dyn Surface>
        })
        .collect();
    let mesh: Arc<dyn Surface> = Arc::new(Mesh::new(pieces, smallvec![]));
    g.bench_function("mesh4096_split_to_leaves", |b| {
        b.iter(|| {
            let mut stack = vec![mesh.clone()];
            let mut leaves = 0;
            while let Some(m) = stack.pop() {
                if m.diceable() {
                    leaves += 1;
                } else {
                    stack.extend(m.split(Dir::U));
                }
            }
            leaves
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
