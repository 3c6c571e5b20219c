//! Image output: OpenEXR floats, 8-bit PNG and TIFF. Every file is written under a
//! temporary name beside its final one and renamed when complete, so a failed render
//! never leaves a half-written image under the final name.

use std::path::{Path, PathBuf};

use crate::film::{Image, expose, quantize};
use crate::sample::{Rng, pixel_seed};

pub(crate) mod exr;
pub(crate) mod merge;
pub(crate) mod provenance;
mod reference;
pub use provenance::{Provenance, RibDigest};
pub use reference::rgb_rmse;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Exr,
    Png,
    Tiff,
}

/// Which channels a display wants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channels {
    pub rgb: bool,
    pub a: bool,
    pub z: bool,
}

/// The `Display` modes: the one list a mode is checked against and messages list.
const MODES: &[(&str, Channels)] = &[
    ("rgb", Channels::new(true, false, false)),
    ("rgba", Channels::new(true, true, false)),
    ("rgbz", Channels::new(true, false, true)),
    ("rgbaz", Channels::new(true, true, true)),
    ("a", Channels::new(false, true, false)),
    ("z", Channels::new(false, false, true)),
    ("az", Channels::new(false, true, true)),
];

impl Channels {
    const fn new(rgb: bool, a: bool, z: bool) -> Channels {
        Channels { rgb, a, z }
    }

    /// The channels a `Display` mode names, if it is one of [`Channels::names`].
    pub fn parse(mode: &str) -> Option<Channels> {
        MODES.iter().find(|(n, _)| *n == mode).map(|&(_, c)| c)
    }

    /// The accepted modes, in the order messages list them.
    pub fn names() -> impl Iterator<Item = &'static str> {
        MODES.iter().map(|&(n, _)| n)
    }
}

/// How pixel values are turned into file values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoding {
    pub gain: f32,
    pub gamma: f32,
    /// one, min, max, dither; `one == 0` writes floats as they are.
    pub quantize: [f32; 4],
    pub frame: i64,
}

/// The format a file name and driver ask for.
pub fn format_for(driver: &str, path: &Path) -> Format {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match driver {
        "exr" | "openexr" => Format::Exr,
        "png" => Format::Png,
        "tiff" | "tif" => Format::Tiff,
        _ => match ext.as_str() {
            "exr" => Format::Exr,
            "png" => Format::Png,
            _ => Format::Tiff,
        },
    }
}

fn temp_name(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".streak-{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// The pixels `[x0, x1) x [y0, y1)` of an image: what a crop window writes.
pub type Window = (u32, u32, u32, u32);

/// The indices of `window`'s pixels in `img`, row by row.
fn window_pixels(img: &Image, (x0, x1, y0, y1): Window) -> Vec<usize> {
    let w = img.width as usize;
    (y0 as usize..y1 as usize)
        .flat_map(|y| (x0 as usize..x1 as usize).map(move |x| y * w + x))
        .collect()
}

/// Writes the `window` of `img` to `path` in `format` with the channels `ch`. An EXR keeps
/// the full frame as its display window and the crop as its data window, and records
/// `provenance` in its header; PNG and TIFF hold the window's pixels alone.
pub fn write(
    img: &Image,
    path: &Path,
    format: Format,
    ch: Channels,
    enc: &Encoding,
    window: Window,
    provenance: &Provenance,
) -> Result<(), String> {
    write_via_temp(path, |tmp| match format {
        Format::Exr => exr::write_planes(exr::planes_of(img, ch, enc, window, provenance), tmp),
        Format::Png | Format::Tiff => write_8bit(img, tmp, format, ch, enc, window),
    })
}

/// Writes arbitrary output variable `aov` of `img` (its `comps` scalars from scalar
/// `at` of each pixel's run in `Image::aov`) over `window` to the OpenEXR file `path`,
/// as floats just as they were filtered (no exposure, no quantization): a three-scalar
/// variable as channels R, G and B, a float as Y.
pub fn write_aov(
    img: &Image,
    path: &Path,
    (at, comps): (usize, usize),
    window: Window,
    provenance: &Provenance,
) -> Result<(), String> {
    let names: &[&str] = if comps == 3 { &["R", "G", "B"] } else { &["Y"] };
    let (x0, x1, y0, y1) = window;
    let (w, k) = (img.width as usize, img.aov_width);
    let channels = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let mut v = Vec::with_capacity((x1 - x0) as usize * (y1 - y0) as usize);
            for y in y0 as usize..y1 as usize {
                for x in x0 as usize..x1 as usize {
                    v.push(
                        img.aov
                            .get((y * w + x) * k + at + c)
                            .copied()
                            .unwrap_or(0.0),
                    );
                }
            }
            (name.to_string(), v)
        })
        .collect();
    let planes = exr::Planes {
        display: (img.width, img.height),
        window,
        channels,
        provenance: Some(provenance.clone()),
    };
    write_via_temp(path, |tmp| exr::write_planes(planes, tmp))
}

/// Runs `write` on a temporary name beside `path`, then renames the result into place;
/// on failure the temporary file is removed and `path` is left as it was.
pub fn write_via_temp(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let tmp = temp_name(path);
    match write(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("cannot rename to `{}`: {e}", path.display())
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Applies exposure and quantization to one channel value of pixel `i`.
fn encode(v: f32, i: usize, c: usize, img: &Image, enc: &Encoding, is_alpha: bool) -> f32 {
    let e = if is_alpha {
        v
    } else {
        expose(v, enc.gain, enc.gamma)
    };
    let [one, min, max, dither] = enc.quantize;
    if one == 0.0 {
        return e;
    }
    let (x, y) = ((i as u32 % img.width) as i64, (i as u32 / img.width) as i64);
    let mut r = Rng::new(pixel_seed(x, y, enc.frame, 100 + c as u64));
    let noise = r.next_f32() * 2.0 - 1.0;
    quantize(e, one, min, max, dither, noise)
}

fn write_8bit(
    img: &Image,
    path: &Path,
    format: Format,
    ch: Channels,
    enc: &Encoding,
    window: Window,
) -> Result<(), String> {
    let (w, h) = (window.1 - window.0, window.3 - window.2);
    let pixels = window_pixels(img, window);
    let mut enc = *enc;
    if enc.quantize[0] == 0.0 {
        enc.quantize = [255.0, 0.0, 255.0, 0.0];
    }
    let q = |i: usize, c: usize, a: bool| {
        encode(img.rgba[i][c], i, c, img, &enc, a).clamp(0.0, 255.0) as u8
    };
    // PNG and TIFF RGBA files carry unassociated alpha, so colour is divided by coverage
    // before it is quantized (the image itself, like RenderMan's, is premultiplied).
    let straight = |i: usize, c: usize| {
        let [r, g, b, a] = img.rgba[i];
        let v = [r, g, b][c];
        let v = if a > 0.0 { v / a } else { 0.0 };
        encode(v, i, c, img, &enc, false).clamp(0.0, 255.0) as u8
    };
    let fmt = match format {
        Format::Png => image::ImageFormat::Png,
        _ => image::ImageFormat::Tiff,
    };
    let result = if ch.rgb && ch.a {
        let buf: Vec<u8> = pixels
            .iter()
            .flat_map(|&i| {
                [
                    straight(i, 0),
                    straight(i, 1),
                    straight(i, 2),
                    q(i, 3, true),
                ]
            })
            .collect();
        image::RgbaImage::from_raw(w, h, buf).map(|im| im.save_with_format(path, fmt))
    } else if ch.rgb {
        let buf: Vec<u8> = pixels
            .iter()
            .flat_map(|&i| [q(i, 0, false), q(i, 1, false), q(i, 2, false)])
            .collect();
        image::RgbImage::from_raw(w, h, buf).map(|im| im.save_with_format(path, fmt))
    } else {
        let buf: Vec<u8> = pixels.iter().map(|&i| q(i, 3, true)).collect();
        image::GrayImage::from_raw(w, h, buf).map(|im| im.save_with_format(path, fmt))
    };
    match result {
        Some(Ok(())) => Ok(()),
        Some(Err(e)) => Err(format!("cannot write `{}`: {e}", path.display())),
        None => Err("image buffer has the wrong size".into()),
    }
}
