//! A RunProgram helper written in Rust with `streak::rib::client`: it generates a walking
//! crowd, level of detail chosen by the detail the renderer sends.
//!
//! A datablock is `x0 z0 nx nz seed`: a block of nx by nz figures, one unit apart, from
//! (x0, z0). A block of more than one figure seen large splits into four blocks, each a
//! RunProgram procedural back to this helper; otherwise each figure is emitted, as a full
//! figure when its share of the detail is at least 200 pixels, else as a single cylinder.
//!
//! A datablock starting `crowd` is instead a character or body part of the walking crowd
//! that `streak crowd` lays out (`src/crowd`, `docs/crowd.md`); a malformed one makes the
//! helper exit with status 2 and say why on standard error.
//! `--self NAME` is the program string the RIB uses for this helper, so that its own
//! children reach the same process (default `streak-figures`, found along PATH).

use std::io::{BufRead, Write};

use streak::rib::client::RibOut;

/// Pixel area per figure below which a figure is a single cylinder.
const FULL_FIGURE_PIXELS: f64 = 200.0;

/// A small deterministic hash, so a figure's colour and stride depend only on its seat.
fn hash(a: u64, b: u64) -> f64 {
    let mut x = a.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ b.wrapping_add(0x632b_e59b_d9b4_e019);
    x ^= x >> 31;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

fn figure<W: Write>(
    rib: &mut RibOut<W>,
    x: f64,
    z: f64,
    seed: u64,
    full: bool,
) -> std::io::Result<()> {
    let (h1, h2, h3) = (hash(seed, 1), hash(seed, 2), hash(seed, 3));
    rib.attribute_begin()?;
    rib.color(0.2 + 0.8 * h1, 0.2 + 0.8 * h2, 0.2 + 0.8 * h3)?;
    rib.translate(x, 0.0, z)?;
    // Each figure walks up to 0.3 units during the shutter.
    rib.motion_begin(&[0.0, 1.0])?;
    rib.translate(0.0, 0.0, 0.0)?;
    rib.translate(0.6 * h2 - 0.3, 0.0, 0.6 * h3 - 0.3)?;
    rib.motion_end()?;
    rib.rotate(-90.0, 1.0, 0.0, 0.0)?;
    if full {
        rib.cone(0.6, 0.3, 360.0, &[])?;
        rib.translate(0.0, 0.0, 0.6)?;
        rib.cylinder(0.25, 0.0, 0.8, 360.0, &[])?;
        rib.disk(0.8, 0.25, 360.0, &[])?;
        rib.translate(0.0, 0.0, 1.0)?;
        rib.sphere(0.22, -0.22, 0.22, 360.0, &[])?;
    } else {
        rib.cylinder(0.25, 0.0, 1.82, 360.0, &[])?;
    }
    rib.attribute_end()
}

fn block<W: Write>(rib: &mut RibOut<W>, me: &str, detail: f64, data: &str) -> std::io::Result<()> {
    let v: Vec<f64> = data
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    let [x0, z0, nx, nz, seed] = v[..] else {
        return rib.comment(&format!("streak-figures: bad datablock `{data}`"));
    };
    let (nx, nz, seed) = (nx.max(0.0) as u64, nz.max(0.0) as u64, seed as u64);
    let count = (nx * nz).max(1) as f64;
    if nx * nz > 1 && detail / count < FULL_FIGURE_PIXELS * 4.0 && nx * nz <= 64 {
        // Small on screen: emit the figures now rather than split further.
    } else if nx * nz > 1 {
        let (hx, hz) = (nx.div_ceil(2), nz.div_ceil(2));
        for (bx, bz, w, d) in [
            (0, 0, hx, hz),
            (hx, 0, nx - hx, hz),
            (0, hz, hx, nz - hz),
            (hx, hz, nx - hx, nz - hz),
        ] {
            if w == 0 || d == 0 {
                continue;
            }
            let (x, z) = (x0 + bx as f64, z0 + bz as f64);
            // Figures reach 0.6 units from their seat (0.3 across, 0.3 of walking).
            let bound = [
                x - 0.6,
                x + w as f64 - 0.4,
                0.0,
                1.82,
                z - 0.6,
                z + d as f64 - 0.4,
            ];
            let sub = format!(
                "{x} {z} {w} {d} {}",
                seed.wrapping_mul(31).wrapping_add(bx * 1000 + bz)
            );
            rib.run_program(me, &sub, &bound)?;
        }
        return Ok(());
    }
    let full = detail / count >= FULL_FIGURE_PIXELS;
    for j in 0..nz {
        for i in 0..nx {
            figure(
                rib,
                x0 + i as f64,
                z0 + j as f64,
                seed.wrapping_mul(7919).wrapping_add(j * nx + i),
                full,
            )?;
        }
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let me = args
        .iter()
        .position(|a| a == "--self")
        .and_then(|i| args.get(i + 1).cloned())
        .unwrap_or_else(|| "streak-figures".into());
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        let (detail, data) = line.split_once(' ').unwrap_or((&line, ""));
        let detail: f64 = detail.parse().unwrap_or(0.0);
        let mut rib = RibOut::new(&mut out);
        let sent = if data.starts_with("crowd") {
            // The walking crowd of `streak crowd` (src/crowd): a character or a part.
            match streak::crowd::helper_reply(data, &me) {
                Ok(bytes) => out
                    .write_all(&bytes)
                    .and_then(|_| RibOut::new(&mut out).end_reply()),
                Err(why) => {
                    // The renderer reports a failed helper with its last stderr lines.
                    eprintln!("streak-figures: {why}");
                    std::process::exit(2);
                }
            }
        } else {
            block(&mut rib, &me, detail, data).and_then(|_| rib.end_reply())
        };
        // A failed write means the renderer has gone; there is no one left to tell.
        if sent.is_err() {
            break;
        }
    }
}
