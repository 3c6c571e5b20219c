//! The `Imager` shader (RISpec 3.2's imager shaders): run over the finished, filtered
//! image before exposure and quantization (which the output drivers apply), each pixel a
//! point of a shading grid. `P` is the pixel's centre in raster space (x + 0.5, y + 0.5,
//! 0), `Ci` its premultiplied colour, `Oi` its alpha in every channel and `alpha` its
//! alpha; what the shader leaves in `Ci` is the pixel's colour, and in `alpha` (or, for a
//! shader that uses `Oi` and not `alpha`, in `Oi`) its alpha.
//!
//! The image is complete when this runs, so the result depends on no thread count or
//! bucket size. It runs over the crop window's rows in chunks of about `CHUNK_POINTS`
//! pixels, a size that depends on the image's width alone, so that a shader's memory
//! stays bounded on large frames and `random()` (per point of a grid) repeats the same
//! way on every run.

use crate::film::Image;
use crate::ri::options::Imager;
use crate::rib::Diagnostics;
use crate::sl;

/// Pixels per run of the shader, at most (a chunk holds whole rows, at least one).
const CHUNK_POINTS: usize = 16384;

/// Runs `imager` over the pixels of `image` inside `crop` (x0, x1, y0, y1: the pixels
/// rendered), in place. Shader warnings are reported at the `Imager` request.
pub fn run(
    imager: &Imager,
    image: &mut Image,
    crop: (u32, u32, u32, u32),
    diags: &mut Diagnostics,
) {
    let (x0, x1, y0, y1) = crop;
    let (x1, y1) = (x1.min(image.width), y1.min(image.height));
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    let prog = &imager.instance.program;
    // Which of the shader's globals carries the alpha it leaves: RISpec's `alpha`, or the
    // opacity for a shader written with `Oi` alone.
    let alpha_from = if prog.global("alpha").is_some() {
        Some("alpha")
    } else if prog.global("Oi").is_some() {
        Some("Oi")
    } else {
        None
    };
    let w = (x1 - x0) as usize;
    let rows = (CHUNK_POINTS / w).max(1) as u32;
    let stride = image.width as usize;
    let mut y = y0;
    while y < y1 {
        let ye = (y + rows).min(y1);
        let n = w * (ye - y) as usize;
        // Rows of the chunk, as (first point, first pixel of the image).
        let rows_of = (y..ye).map(|yy| {
            let k0 = (yy - y) as usize * w;
            (k0, yy as usize * stride + x0 as usize, yy)
        });
        let mut p = vec![0.0f32; 3 * n];
        let mut ci = vec![0.0f32; 3 * n];
        let mut oi = vec![0.0f32; 3 * n];
        let mut alpha = vec![0.0f32; n];
        for (k0, at, yy) in rows_of.clone() {
            for (i, px) in image.rgba[at..at + w].iter().enumerate() {
                let k = k0 + i;
                p[k] = (x0 as usize + i) as f32 + 0.5;
                p[n + k] = yy as f32 + 0.5;
                for c in 0..3 {
                    ci[c * n + k] = px[c];
                    oi[c * n + k] = px[3];
                }
                alpha[k] = px[3];
            }
        }
        let mut grid = sl::ShadingGrid::new(n);
        grid.set("P", p);
        grid.set("Ci", ci);
        grid.set("Oi", oi);
        grid.set("alpha", alpha);
        grid.set("ncomps", vec![3.0]);
        let r = sl::run(&imager.instance, &grid, &mut sl::NoLights, &[]);
        for msg in &r.warnings {
            diags.warning_once(
                &format!("imager-run:{msg}"),
                &imager.loc,
                format!("Imager: shader \"{}\": {msg}", prog.name),
            );
        }
        for line in &r.printed {
            eprint!("{line}");
        }
        let ci = r.global("Ci").filter(|v| v.len() >= 3 * n);
        let alpha = alpha_from
            .and_then(|g| r.global(g))
            .filter(|v| v.len() >= n);
        let alpha_is_oi = alpha_from == Some("Oi");
        for (k0, at, _) in rows_of {
            for (i, px) in image.rgba[at..at + w].iter_mut().enumerate() {
                let k = k0 + i;
                if let Some(ci) = &ci {
                    for c in 0..3 {
                        px[c] = ci[c * n + k];
                    }
                }
                if let Some(a) = &alpha {
                    px[3] = if alpha_is_oi {
                        let (r, g, b) = (a[k], a[n + k], a[2 * n + k]);
                        // The mean, unless all three agree (the mean of three equal
                        // values need not round back to the value).
                        if r == g && g == b {
                            r
                        } else {
                            (r + g + b) / 3.0
                        }
                    } else {
                        a[k]
                    };
                }
            }
        }
        y = ye;
    }
}
