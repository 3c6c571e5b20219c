//! RIB parsing throughput on a large, float-heavy generated scene, and the front end end
//! to end (parse and scene build, with the renderer's arrival cull) on geometry that is
//! all behind the camera.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use streak::internals::ri::Context;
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

/// The shape `tools/make_culled_polys.py` writes: one quad per PointsPolygons, twelve
/// three-decimal floats, every point behind a camera at the origin looking down +z.
fn culled_scene(polys: usize) -> String {
    let mut s =
        String::from("Format 640 360 1\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\n");
    let mut x: u32 = 12345;
    let mut num = |behind: bool| {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        let v = (x % 2_000_000) as f64 / 1000.0;
        format!("{:.3}", if behind { -1.0 - v / 2.0 } else { v - 1000.0 })
    };
    for _ in 0..polys {
        s.push_str("PointsPolygons [4] [0 1 2 3] \"P\" [");
        for k in 0..12 {
            s.push_str(&num(k % 3 == 2));
            s.push(' ');
        }
        s.push_str("]\n");
    }
    s.push_str("WorldEnd\n");
    s
}

/// Parse and scene build as `streak render` does them, up to the scene the renderer would
/// get: (primitives kept, primitives dropped on arrival).
fn build_culled(src: &str) -> (usize, u64) {
    let mut got = (0, 0);
    let mut d = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|scene, _| {
            got = (scene.prims.len(), scene.arrival_culled)
        }));
        ctx.set_arrival_cull(streak::internals::reyes::view::arrival_cull);
        parse(src.as_bytes(), "culled.rib", &mut ctx, &mut d);
    }
    assert_eq!(d.errors, 0);
    got
}

fn end_to_end(c: &mut Criterion) {
    // 314,000 polygons: about 40 MB, the size of the case the front end is measured on.
    let polys = 314_000;
    let src = culled_scene(polys);
    assert_eq!(build_culled(&src), (0, polys as u64));
    let mut g = c.benchmark_group("rib_parse");
    g.throughput(Throughput::Bytes(src.len() as u64));
    g.sample_size(10);
    g.bench_function("end_to_end_culled", |b| b.iter(|| build_culled(&src)));
    g.finish();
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

criterion_group!(benches, bench, end_to_end);
criterion_main!(benches);
