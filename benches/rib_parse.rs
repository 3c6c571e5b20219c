//! RIB parsing throughput on a large, float-heavy generated scene.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use streak::rib::{Declarations, Diagnostics, Request, RiHandler, parse};

/// Drops every request: measures the lexer and parser alone.
struct Sink(Declarations, usize);

impl RiHandler for Sink {
    fn request(&mut self, req: Request, _: &mut Diagnostics) {
        self.1 += req.params.0.len();
    }
    fn declarations(&mut self) -> &mut Declarations {
        &mut self.0
    }
}

fn float_heavy_scene(polys: usize) -> String {
    let mut s = String::from("WorldBegin\n");
    let mut x: u32 = 12345;
    let mut num = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        format!("{:.6}", (x % 2_000_000) as f64 / 1000.0 - 1000.0)
    };
    for _ in 0..polys {
        s.push_str("PointsPolygons [4 4] [0 1 2 3 3 2 4 5] \"P\" [");
        for _ in 0..18 {
            s.push_str(&num());
            s.push(' ');
        }
        s.push_str("] \"Cs\" [");
        for _ in 0..18 {
            s.push_str(&num());
            s.push(' ');
        }
        s.push_str("]\n");
    }
    s.push_str("WorldEnd\n");
    s
}

fn bench(c: &mut Criterion) {
    let src = float_heavy_scene(40_000);
    let mut g = c.benchmark_group("rib_parse");
    g.throughput(Throughput::Bytes(src.len() as u64));
    g.sample_size(10);
    g.bench_function("float_heavy", |b| {
        b.iter(|| {
            let mut sink = Sink(Declarations::default(), 0);
            let mut d = Diagnostics::new();
            parse(src.as_bytes(), "bench.rib", &mut sink, &mut d);
            assert_eq!(d.errors, 0);
            sink.1
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
