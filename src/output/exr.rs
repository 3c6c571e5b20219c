//! OpenEXR files as Streak writes them: float channels over a data window (the crop or
//! tile) inside the full frame's display window, with the frame's provenance in the
//! header; and the same read back, for `merge`. Renders and merges write through the one
//! function here, so a merged frame is the unsplit render's file byte for byte.

use std::path::Path;

use exr::prelude::*;
use rayon::prelude::*;

use super::provenance::{DIGEST_ATTRIBUTE, Provenance, SETTINGS_ATTRIBUTE};
use super::{Channels, Encoding, Window, encode};
use crate::film::Image;

/// An EXR's float channels over a data window.
#[derive(Clone, Debug, PartialEq)]
pub struct Planes {
    /// The display window's size (the full frame); it starts at pixel (0, 0).
    pub display: (u32, u32),
    /// The data window, `[x0, x1) x [y0, y1)` in display pixels.
    pub window: Window,
    /// Channels by name, each the window's pixels row by row.
    pub channels: Vec<(String, Vec<f32>)>,
    pub provenance: Option<Provenance>,
}

impl Planes {
    pub fn width(&self) -> usize {
        (self.window.1 - self.window.0) as usize
    }

    pub fn height(&self) -> usize {
        (self.window.3 - self.window.2) as usize
    }
}

/// The channels a display asks for, from the `window` of `img`, exposed and quantized as
/// `enc` says.
pub fn planes_of(
    img: &Image,
    ch: Channels,
    enc: &Encoding,
    window: Window,
    provenance: &Provenance,
) -> Planes {
    let one = enc.quantize[0];
    let scale = if one != 0.0 { 1.0 / one } else { 1.0 };
    // Unquantized at unit exposure (the default), values go out as they are.
    let plain = one == 0.0 && enc.gain == 1.0 && enc.gamma == 1.0;
    let (x0, x1, y0, y1) = window;
    let w = img.width as usize;
    // Channel index (3 is alpha, 4 is depth) and name.
    let mut wanted: smallvec::SmallVec<[(usize, &str); 5]> = smallvec::SmallVec::new();
    if ch.rgb {
        wanted.extend([(0, "R"), (1, "G"), (2, "B")]);
    }
    if ch.a {
        wanted.push((3, "A"));
    }
    if ch.z {
        wanted.push((4, "Z"));
    }
    // One channel per task: gathering a full frame's channels is a few milliseconds of
    // the frame's serial tail.
    let build = |&(c, name): &(usize, &str)| {
        let mut v = Vec::with_capacity((x1 - x0) as usize * (y1 - y0) as usize);
        for y in y0 as usize..y1 as usize {
            let row = y * w + x0 as usize..y * w + x1 as usize;
            if c == 4 {
                v.extend_from_slice(&img.z[row]);
            } else if plain {
                v.extend(img.rgba[row].iter().map(|p| p[c]));
            } else {
                v.extend(row.map(|i| encode(img.rgba[i][c], i, c, img, enc, c == 3) * scale));
            }
        }
        (name.to_string(), v)
    };
    Planes {
        display: (img.width, img.height),
        window,
        channels: wanted.par_iter().map(build).collect(),
        provenance: Some(provenance.clone()),
    }
}

fn text(s: &str, what: &str) -> std::result::Result<Text, String> {
    Text::new_or_none(s).ok_or_else(|| format!("{what} `{s}` cannot be stored in an EXR header"))
}

/// Writes `planes` to `path` (the caller renames it into place).
pub fn write_planes(planes: Planes, path: &Path) -> std::result::Result<(), String> {
    let (x0, _, y0, _) = planes.window;
    let size = (planes.width(), planes.height());
    let mut list: smallvec::SmallVec<[AnyChannel<FlatSamples>; 4]> = smallvec::SmallVec::new();
    for (name, v) in planes.channels {
        list.push(AnyChannel::new(
            text(&name, "channel name")?,
            FlatSamples::F32(v),
        ));
    }
    let mut attributes = LayerAttributes {
        layer_position: Vec2(x0 as i32, y0 as i32),
        ..Default::default()
    };
    let full = IntegerBounds::new(
        (0, 0),
        (planes.display.0 as usize, planes.display.1 as usize),
    );
    let mut image_attributes = ImageAttributes::new(full);
    // One custom attribute in each map (see `provenance`): the header's bytes never
    // depend on a hash map's order.
    if let Some(p) = &planes.provenance {
        image_attributes.other.insert(
            text(DIGEST_ATTRIBUTE, "attribute name")?,
            AttributeValue::Text(text(&p.digest, "digest")?),
        );
        attributes.other.insert(
            text(SETTINGS_ATTRIBUTE, "attribute name")?,
            AttributeValue::Text(text(&p.settings, "settings")?),
        );
    }
    let layer = Layer::new(
        size,
        attributes,
        // Scan lines in increasing order keep the file the same byte for byte whatever
        // order the compression threads finish in.
        exr::image::Encoding {
            compression: Compression::RLE,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        },
        AnyChannels::sort(list),
    );
    exr::image::Image::new(image_attributes, layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// Reads an EXR of one layer of f32 channels whose display window starts at (0, 0), as
/// Streak writes them. The message of an error says what is wrong, without the path.
pub fn read_planes(path: &Path) -> std::result::Result<Planes, String> {
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(|e| match e {
            Error::Io(io) => format!("cannot read: {io}"),
            other => format!("not an OpenEXR file Streak can read: {other}"),
        })?;
    let display = image.attributes.display_window;
    if display.position != Vec2(0, 0) {
        return Err(format!(
            "its display window starts at ({}, {}), not at (0, 0) as Streak's do",
            display.position.0, display.position.1
        ));
    }
    let [layer] = &image.layer_data[..] else {
        return Err(format!(
            "it holds {} layers; a Streak render has one",
            image.layer_data.len()
        ));
    };
    let (w, h) = (layer.size.0, layer.size.1);
    let pos = layer.attributes.layer_position;
    let (dw, dh) = (display.size.0 as i64, display.size.1 as i64);
    let (x0, y0) = (pos.0 as i64, pos.1 as i64);
    if x0 < 0 || y0 < 0 || x0 + w as i64 > dw || y0 + h as i64 > dh {
        return Err(format!(
            "its data window (x {x0}..{}, y {y0}..{}) leaves its {dw}x{dh} display window",
            x0 + w as i64,
            y0 + h as i64
        ));
    }
    let mut channels = Vec::new();
    for c in &layer.channel_data.list {
        let name = c.name.to_string();
        match &c.sample_data {
            FlatSamples::F32(v) => channels.push((name, v.clone())),
            _ => {
                return Err(format!(
                    "channel `{name}` is not 32-bit float as Streak writes"
                ));
            }
        }
    }
    let find = |key: &str| {
        let key = Text::new_or_none(key)?;
        let v = layer
            .attributes
            .other
            .get(&key)
            .or_else(|| image.attributes.other.get(&key))?;
        match v {
            AttributeValue::Text(t) => Some(t.to_string()),
            _ => None,
        }
    };
    let provenance = match (find(DIGEST_ATTRIBUTE), find(SETTINGS_ATTRIBUTE)) {
        (Some(digest), Some(settings)) => Some(Provenance { digest, settings }),
        _ => None,
    };
    Ok(Planes {
        display: (display.size.0 as u32, display.size.1 as u32),
        window: (
            x0 as u32,
            (x0 + w as i64) as u32,
            y0 as u32,
            (y0 + h as i64) as u32,
        ),
        channels,
        provenance,
    })
}
