//! Renders random numeric mutations of a scene and reports any panic (a robustness aid).
fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: renderfuzz FILE.rib [cases] [seed]");
    let cases: u64 = std::env::args()
        .nth(2)
        .and_then(|c| c.parse().ok())
        .unwrap_or(200);
    let base = std::fs::read_to_string(&path).expect("readable");
    let vals = [
        "0", "-0", "1e-30", "1e30", "-1e30", "360", "-360", "1e-7", "7", "-3", "0.5", "1e10",
        "100000",
    ];
    // The seed picks another set of cases; a zero seed would stay zero.
    let seed: u64 = std::env::args()
        .nth(3)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let mut x: u64 = 0x9e3779b97f4a7c15 ^ seed.wrapping_mul(0x2545f4914f6cdd1d);
    if x == 0 {
        x = 1;
    }
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    for case in 0..cases {
        let mut out = String::new();
        for tok in base.split_inclusive(|c: char| c.is_whitespace()) {
            let t = tok.trim_end();
            if t.parse::<f64>().is_ok() && next() % 6 == 0 {
                out.push_str(vals[(next() % vals.len() as u64) as usize]);
                out.push_str(&tok[t.len()..]);
            } else {
                out.push_str(tok);
            }
        }
        let out = out.replace("Format 160 120 1", "Format 40 30 1");
        eprintln!("case {case}");
        let started = std::time::Instant::now();
        std::fs::write("/tmp/fuzz-current.rib", &out).unwrap();
        let r =
            std::panic::catch_unwind(|| streak::session::render_rib(out.as_bytes(), "fuzz.rib", 2));
        if r.is_err() {
            std::fs::write(format!("/tmp/fuzz-panic-{case}.rib"), &out).unwrap();
            println!("case {case}: panic, scene saved");
        }
        let took = started.elapsed().as_secs_f64();
        if took > 5.0 {
            std::fs::write(format!("/tmp/fuzz-slow-{case}.rib"), &out).unwrap();
            println!("case {case}: {took:.1} s, scene saved");
        }
    }
    println!("done");
}
