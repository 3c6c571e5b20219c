//! Prints where a frame's bucket time goes (a profiling aid).
fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: timing FILE.rib [threads]");
    let threads = std::env::args()
        .nth(2)
        .and_then(|t| t.parse().ok())
        .unwrap_or(1);
    let src = std::fs::read(&path).expect("readable file");
    let (frames, _) = streak::session::render_rib(&src, &path, threads);
    for f in frames {
        let c = &f.result.counts;
        let ms = |ns: u64| ns as f64 / 1e6;
        println!(
            "bucket {:.1} ms: reset {:.1}, geometry {:.1}, shading {:.1}, filter {:.1}; wall {:.1} ms; {} mps, {} tests, {} hits",
            ms(c.bucket_ns),
            ms(c.reset_ns),
            ms(c.geometry_ns),
            ms(c.shading_ns),
            ms(c.filter_ns),
            f.result.sampling_s * 1e3,
            c.micropolygons,
            c.sample_tests,
            c.sample_hits
        );
    }
}
