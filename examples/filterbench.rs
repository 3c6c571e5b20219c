//! Times filtering alone (a profiling aid): one 16 x 16 pixel tile filtered from the
//! samples of its bucket and its eight neighbours.
use streak::internals::film::{Filter, IntFilter};
use streak::internals::reyes::hider::{SampleTile, Samples, SpreadTable, filter_tiles};
use streak::internals::sample::Patterns;
fn main() {
    for name in ["box", "gaussian", "catmull-rom"] {
        let w = match name {
            "box" => 1.0,
            "gaussian" => 2.0,
            _ => 4.0,
        };
        let f = Filter::from_name(name, w, w).expect("a filter Streak has");
        let t = IntFilter::new(&f);
        let patterns = std::sync::Arc::new(Patterns::new(1, 4, 4, true));
        let spread = SpreadTable::new(&patterns, &t);
        let mut tiles: Vec<SampleTile> = Vec::new();
        for by in -1..=1 {
            for bx in -1..=1 {
                let mut s = Samples::new();
                s.reset(bx * 16, by * 16, 16, 16, &patterns, (0.0, 0.0));
                tiles.push(s.take_tile(spread.as_ref()));
            }
        }
        let refs: Vec<&SampleTile> = tiles.iter().collect();
        let mut out = vec![[0.0f32; 4]; 256];
        let mut z = vec![0.0f32; 256];
        let n: u32 = std::env::var("N")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(2000);
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            filter_tiles(&t, &refs, (0, 16, 0, 16), &mut out, &mut z, 1e30);
        }
        let per = t0.elapsed().as_nanos() as f64 / n as f64;
        println!(
            "{name}: {:.1} us per 16 x 16 tile ({:.1} ns per pixel sample)",
            per / 1e3,
            per / 4096.0
        );
    }
}
