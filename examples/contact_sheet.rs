//! Renders RIB files and tiles their first frames, scaled into equal cells with the
//! background shown as dark grey, into one PNG (for the docs).
//!
//! usage: contact_sheet OUT.png COLUMNS CELL_WIDTH FILE.rib...
use image::{Rgb, RgbImage};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (out, cols, cell_w) = (
        &args[1],
        args[2].parse::<u32>().unwrap(),
        args[3].parse::<u32>().unwrap(),
    );
    let files = &args[4..];
    let cell_h = cell_w * 3 / 4;
    let rows = (files.len() as u32).div_ceil(cols);
    let mut sheet = RgbImage::from_pixel(cols * cell_w, rows * cell_h, Rgb([40, 40, 40]));
    for (k, path) in files.iter().enumerate() {
        let src =
            streak::internals::rib::source::read_rib(std::path::Path::new(path)).expect("readable");
        let (frames, _) = streak::session::render_rib(&src, path, 2);
        let Some(f) = frames.first() else { continue };
        let img = &f.result.image;
        // Fit the frame in the cell, keeping its aspect; nearest-pixel sampling.
        let s = (cell_w as f64 / img.width as f64).min(cell_h as f64 / img.height as f64);
        let (w, h) = (
            (img.width as f64 * s) as u32,
            (img.height as f64 * s) as u32,
        );
        let (ox, oy) = (
            (k as u32 % cols) * cell_w + (cell_w - w) / 2,
            (k as u32 / cols) * cell_h + (cell_h - h) / 2,
        );
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = ((x as f64 / s) as u32, (y as f64 / s) as u32);
                let p =
                    img.rgba[(sy.min(img.height - 1) * img.width + sx.min(img.width - 1)) as usize];
                // Over a dark grey background, then the usual display gamma.
                let c = |v: f32| {
                    let v = v + (1.0 - p[3]) * 0.08;
                    (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8
                };
                sheet.put_pixel(ox + x, oy + y, Rgb([c(p[0]), c(p[1]), c(p[2])]));
            }
        }
    }
    sheet.save(out).expect("writable");
}
