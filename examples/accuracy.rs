//! What accuracy costs in time: renders scenes at a range of settings and writes, for each,
//! the wall time and the error against an independent answer, as CSV on standard output.
//! `tools/accuracy.sh` runs it and draws `docs/accuracy.md` and its plot from the CSV.
//!
//! Scenes and their answers:
//! - `grid100`, `linear`, `vee` (from `../shared/reference/`): RGB RMSE against the path
//!   tracer's image, so bias shows as well as noise;
//! - `strip5`: a square sliding along a five-key path in an orthographic strip, whose
//!   per-pixel coverage is integrated exactly (alpha RMSE);
//! - `crowd`: `scenes/crowd/crowd-dra.rib` against its own render at 16x16 samples and
//!   ShadingRate 0.25 (there is no independent image of it, so only convergence shows).
//!
//! Axes: PixelSamples (1 to 16 a side), ShadingRate (0.25 to 16), motionfactor (0 to 16)
//! and time jitter (Hider "hidden" "jitter" 0 or 1), each varied from a base of 4x4,
//! ShadingRate 1, motionfactor 0, jitter 1.
//!
//! usage: accuracy [--quick]   (`--quick` renders fewer settings, for a smoke test)

use std::path::{Path, PathBuf};
use std::time::Instant;

use streak::internals::film::Image;

/// One way of rendering a scene.
#[derive(Clone, Copy)]
struct Setting {
    axis: &'static str,
    samples: u32,
    shading_rate: f64,
    motion_factor: f64,
    jitter: bool,
}

impl Setting {
    const BASE: Setting = Setting {
        axis: "base",
        samples: 4,
        shading_rate: 1.0,
        motion_factor: 0.0,
        jitter: true,
    };

    fn value(&self) -> String {
        match self.axis {
            "samples" => format!("{0}x{0}", self.samples),
            "shadingrate" => format!("{}", self.shading_rate),
            "motionfactor" => format!("{}", self.motion_factor),
            "jitter" => format!("{}", self.jitter as u8),
            _ => "base".into(),
        }
    }

    /// The scene text with this setting's options put in front of WorldBegin (later
    /// requests of the same kind win, so the scene's own are overridden) and its
    /// attributes at the start of the world.
    fn apply(&self, rib: &str) -> String {
        let options = format!(
            "PixelSamples {0} {0}\nHider \"hidden\" \"jitter\" [{1}]\n",
            self.samples, self.jitter as u8
        );
        let attributes = format!(
            "ShadingRate {}\nGeometricApproximation \"motionfactor\" {}\n",
            self.shading_rate, self.motion_factor
        );
        let without_samples: String = rib
            .lines()
            .filter(|l| !l.trim_start().starts_with("PixelSamples"))
            .map(|l| format!("{l}\n"))
            .collect();
        without_samples.replacen(
            "WorldBegin",
            &format!("{options}WorldBegin\n{attributes}"),
            1,
        )
    }
}

fn settings(quick: bool) -> Vec<Setting> {
    let b = Setting::BASE;
    let mut out = vec![b];
    let samples: &[u32] = if quick { &[1, 4] } else { &[1, 2, 4, 8, 16] };
    for &s in samples {
        out.push(Setting {
            axis: "samples",
            samples: s,
            ..b
        });
    }
    let rates: &[f64] = if quick {
        &[4.0]
    } else {
        &[0.25, 1.0, 4.0, 16.0]
    };
    for &r in rates {
        out.push(Setting {
            axis: "shadingrate",
            shading_rate: r,
            ..b
        });
    }
    let factors: &[f64] = if quick {
        &[4.0]
    } else {
        &[0.0, 1.0, 4.0, 16.0]
    };
    for &m in factors {
        out.push(Setting {
            axis: "motionfactor",
            motion_factor: m,
            ..b
        });
    }
    for j in [false, true] {
        out.push(Setting {
            axis: "jitter",
            jitter: j,
            ..b
        });
    }
    out
}

/// How a scene's error is measured.
enum Answer {
    /// A reference EXR from another renderer: RGB RMSE.
    Exr(PathBuf),
    /// Exact coverage per pixel: alpha RMSE.
    Coverage(Vec<f64>),
    /// The scene's own render at this setting: RGB RMSE against it.
    Own(Setting),
}

struct Scene {
    name: &'static str,
    rib: String,
    /// The file name the scene is read as (archives resolve beside it).
    file: PathBuf,
    answer: Answer,
}

/// Time-averaged overlap of the unit pixel span [p, p+1] with [x0, x0 + w] moving along
/// straight segments between `keys` (time, x0) over the shutter [0, 1]: the exact
/// coverage of a pixel by a band sliding across it. Each segment is integrated with
/// Simpson's rule between the times where an end of the band crosses an end of the span,
/// where the overlap, piecewise linear in time, bends.
fn band_coverage(p: f64, w: f64, keys: &[(f64, f64)]) -> f64 {
    let overlap = |x0: f64| ((x0 + w).min(p + 1.0) - x0.max(p)).max(0.0);
    let mut total = 0.0;
    for seg in keys.windows(2) {
        let ((t0, a), (t1, b)) = (seg[0], seg[1]);
        let x_at = |u: f64| a + (b - a) * u;
        let mut cuts = vec![0.0, 1.0];
        if b != a {
            for edge in [p, p + 1.0, p - w, p + 1.0 - w] {
                let u = (edge - a) / (b - a);
                if u > 0.0 && u < 1.0 {
                    cuts.push(u);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        let mean: f64 = cuts
            .windows(2)
            .map(|c| {
                let m = 0.5 * (c[0] + c[1]);
                (c[1] - c[0]) * (overlap(x_at(c[0])) + 4.0 * overlap(x_at(m)) + overlap(x_at(c[1])))
                    / 6.0
            })
            .sum();
        total += (t1 - t0) * mean;
    }
    total
}

/// A square 10 units wide and 8 tall sliding along five keys in a 96x16 orthographic
/// strip (one unit a pixel), with its exact coverage.
fn strip5() -> Scene {
    let keys = [
        (0.0, 4.0),
        (0.25, 30.0),
        (0.5, 22.0),
        (0.75, 60.0),
        (1.0, 80.0),
    ];
    let (w, h, top, height) = (96usize, 16usize, 4usize, 8usize);
    let translates: String = keys
        .iter()
        .map(|(_, x)| format!("Translate {x} 0 0 "))
        .collect();
    let times: Vec<String> = keys.iter().map(|(t, _)| t.to_string()).collect();
    let rib = format!(
        "Format {w} {h} 1\nProjection \"orthographic\"\nScreenWindow 0 {w} -{h} 0\nPixelFilter \"box\" 1 1\nShutter 0 1\nTranslate 0 0 5\nScale 1 -1 1\nWorldBegin\nSurface \"constant\"\nMotionBegin [{}] {translates}MotionEnd\nPolygon \"P\" [0 {top} 0 10 {top} 0 10 {} 0 0 {} 0]\nWorldEnd\n",
        times.join(" "),
        top + height,
        top + height
    );
    let mut cov = vec![0.0; w * h];
    for y in top..top + height {
        for x in 0..w {
            cov[y * w + x] = band_coverage(x as f64, 10.0, &keys);
        }
    }
    Scene {
        name: "strip5",
        rib,
        file: PathBuf::from("strip5.rib"),
        answer: Answer::Coverage(cov),
    }
}

fn rmse_rgb(a: &Image, b: &Image) -> f64 {
    let se: f64 = a
        .rgba
        .iter()
        .zip(&b.rgba)
        .map(|(p, q)| {
            (0..3)
                .map(|c| (p[c] as f64 - q[c] as f64).powi(2))
                .sum::<f64>()
        })
        .sum();
    (se / (3.0 * a.rgba.len() as f64)).sqrt()
}

/// Renders `rib` and returns the image and the wall seconds: the fastest of two runs, or of
/// three while they add up to under a second (short renders are the noisiest on a shared
/// machine, and a first run pays for cold caches). Every run gives the same image.
fn render(rib: &str, file: &Path) -> (Image, f64) {
    let mut best = f64::INFINITY;
    let mut spent = 0.0;
    let mut image = None;
    for run in 0..3 {
        let t = Instant::now();
        let (mut frames, d) =
            streak::session::render_rib(rib.as_bytes(), &file.to_string_lossy(), 2);
        let secs = t.elapsed().as_secs_f64();
        assert_eq!(d.errors, 0, "{}: {:?}", file.display(), d.items);
        image.get_or_insert_with(|| frames.remove(0).result.image);
        best = best.min(secs);
        spent += secs;
        if run >= 1 && spent > 1.0 {
            break;
        }
    }
    (image.expect("rendered once"), best)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scenes = vec![strip5()];
    let reference = root.join("../shared/reference");
    if reference.is_dir() {
        for name in ["grid100", "linear", "vee"] {
            let dir = reference.join(name);
            scenes.push(Scene {
                name,
                rib: std::fs::read_to_string(dir.join("scene.rib")).expect("scene.rib"),
                file: dir.join("scene.rib"),
                answer: Answer::Exr(dir.join("reference.exr")),
            });
        }
    } else {
        eprintln!("SKIPPED: ../shared/reference is absent; only strip5 and the crowd are measured");
    }
    let crowd = root.join("scenes/crowd/crowd-dra.rib");
    scenes.push(Scene {
        name: "crowd",
        rib: std::fs::read_to_string(&crowd).expect("crowd"),
        file: crowd,
        answer: Answer::Own(Setting {
            samples: 16,
            shading_rate: 0.25,
            ..Setting::BASE
        }),
    });
    println!("scene,axis,value,samples,shading_rate,motion_factor,jitter,seconds,rmse");
    for scene in &scenes {
        let own = match &scene.answer {
            Answer::Own(s) => Some(render(&s.apply(&scene.rib), &scene.file).0),
            _ => None,
        };
        for s in settings(quick) {
            let (img, secs) = render(&s.apply(&scene.rib), &scene.file);
            let e = match &scene.answer {
                Answer::Exr(p) => streak::internals::output::rgb_rmse(&img, p).expect("reference"),
                Answer::Coverage(c) => {
                    let se: f64 = img
                        .rgba
                        .iter()
                        .zip(c)
                        .map(|(p, &a)| (p[3] as f64 - a).powi(2))
                        .sum();
                    (se / c.len() as f64).sqrt()
                }
                Answer::Own(_) => rmse_rgb(&img, own.as_ref().expect("rendered")),
            };
            println!(
                "{},{},{},{},{},{},{},{:.3},{:.6}",
                scene.name,
                s.axis,
                s.value(),
                s.samples,
                s.shading_rate,
                s.motion_factor,
                s.jitter as u8,
                secs,
                e
            );
        }
    }
}
