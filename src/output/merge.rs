//! Assembling a frame from tiles (`streak merge`): EXRs of windows of one frame, rendered
//! apart, become the whole frame. The tiles must come from the same RIB stream with the
//! same settings (their `Provenance`), share a display window and channels, not overlap,
//! and together cover every pixel. Each tile holds exactly the pixels the whole-frame
//! render computes there, so the merged file is the one that render writes.

use std::path::{Path, PathBuf};

use super::exr::{Planes, read_planes, write_planes};
use super::write_via_temp;

/// Why a merge was refused: the file at fault, when one is, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MergeError {
    pub path: Option<PathBuf>,
    pub message: String,
}

/// What a merge wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Merged {
    pub tiles: usize,
    pub width: u32,
    pub height: u32,
}

fn refuse(path: &Path, message: String) -> MergeError {
    MergeError {
        path: Some(path.to_path_buf()),
        message,
    }
}

fn channel_names(p: &Planes) -> String {
    let names: Vec<&str> = p.channels.iter().map(|(n, _)| n.as_str()).collect();
    names.join(" ")
}

/// The pixels two windows share, if any.
fn intersection(a: super::Window, b: super::Window) -> Option<super::Window> {
    let (x0, x1) = (a.0.max(b.0), a.1.min(b.1));
    let (y0, y1) = (a.2.max(b.2), a.3.min(b.3));
    (x0 < x1 && y0 < y1).then_some((x0, x1, y0, y1))
}

/// Checks that `tile` (read from `path`) belongs to the same frame as `first`.
fn check_same_frame(
    (path, tile): (&Path, &Planes),
    (first_path, first): (&Path, &Planes),
) -> Result<(), MergeError> {
    let f = first_path.display();
    if tile.display != first.display {
        return Err(refuse(
            path,
            format!(
                "its frame is {}x{} pixels, but `{f}`'s is {}x{}",
                tile.display.0, tile.display.1, first.display.0, first.display.1
            ),
        ));
    }
    let (Some(a), Some(b)) = (&tile.provenance, &first.provenance) else {
        return Err(refuse(path, "its header records no provenance".into()));
    };
    if a.digest != b.digest {
        return Err(refuse(
            path,
            format!(
                "comes from a different RIB stream than `{f}` (digest {} against {})",
                a.digest, b.digest
            ),
        ));
    }
    if a.settings != b.settings {
        return Err(refuse(
            path,
            format!(
                "was rendered with other settings than `{f}`: `{}` against `{}`",
                a.settings, b.settings
            ),
        ));
    }
    let names = |p: &Planes| {
        p.channels
            .iter()
            .map(|(n, _)| n.clone())
            .collect::<Vec<_>>()
    };
    if names(tile) != names(first) {
        return Err(refuse(
            path,
            format!(
                "holds the channels {}, but `{f}` holds {}",
                channel_names(tile),
                channel_names(first)
            ),
        ));
    }
    Ok(())
}

/// Which pixels no tile holds: their count and the rectangle around them.
fn uncovered(tiles: &[(PathBuf, Planes)], (w, h): (u32, u32)) -> Option<(u64, super::Window)> {
    let mut covered = vec![false; w as usize * h as usize];
    for (_, t) in tiles {
        let (x0, x1, y0, y1) = t.window;
        for y in y0..y1 {
            let row = (y * w) as usize;
            covered[row + x0 as usize..row + x1 as usize].fill(true);
        }
    }
    let mut count = 0u64;
    let mut bound = (u32::MAX, 0, u32::MAX, 0);
    for (i, _) in covered.iter().enumerate().filter(|(_, c)| !**c) {
        let (x, y) = (i as u32 % w, i as u32 / w);
        count += 1;
        bound = (
            bound.0.min(x),
            bound.1.max(x + 1),
            bound.2.min(y),
            bound.3.max(y + 1),
        );
    }
    (count > 0).then_some((count, bound))
}

/// Merges the tiles at `paths` into the frame at `out` (written under a temporary name and
/// renamed, so a refused merge leaves nothing there).
pub fn merge(paths: &[PathBuf], out: &Path) -> Result<Merged, MergeError> {
    let mut tiles: Vec<(PathBuf, Planes)> = Vec::with_capacity(paths.len());
    for path in paths {
        let planes = read_planes(path).map_err(|m| refuse(path, m))?;
        if planes.provenance.is_none() {
            return Err(refuse(
                path,
                "its header has no `streak/digest` and `streak/settings`: it was not \
                 written by `streak render`, so nothing says which scene it shows"
                    .into(),
            ));
        }
        tiles.push((path.clone(), planes));
    }
    let Some((first_path, first)) = tiles.first() else {
        return Err(MergeError {
            path: None,
            message: "no tiles to merge".into(),
        });
    };
    for (path, t) in &tiles[1..] {
        check_same_frame((path, t), (first_path, first))?;
    }
    for (j, (path, t)) in tiles.iter().enumerate() {
        for (earlier, e) in &tiles[..j] {
            if let Some((x0, x1, y0, y1)) = intersection(t.window, e.window) {
                let also = if earlier == path {
                    " (the same file is given twice)"
                } else {
                    ""
                };
                return Err(refuse(
                    path,
                    format!(
                        "overlaps `{}` in pixels x {x0}..{x1}, y {y0}..{y1}{also}",
                        earlier.display()
                    ),
                ));
            }
        }
    }
    let (w, h) = first.display;
    if let Some((count, (x0, x1, y0, y1))) = uncovered(&tiles, (w, h)) {
        return Err(MergeError {
            path: None,
            message: format!(
                "the tiles leave {count} of the frame's {w}x{h} pixels uncovered, within x \
                 {x0}..{x1}, y {y0}..{y1}; is a tile missing?"
            ),
        });
    }
    let frame = assemble(&tiles, (w, h));
    write_via_temp(out, |tmp| write_planes(frame, tmp)).map_err(|m| MergeError {
        path: Some(out.to_path_buf()),
        message: m,
    })?;
    Ok(Merged {
        tiles: tiles.len(),
        width: w,
        height: h,
    })
}

/// The whole frame from tiles already checked to cover it once.
fn assemble(tiles: &[(PathBuf, Planes)], (w, h): (u32, u32)) -> Planes {
    let first = &tiles[0].1;
    let mut channels: Vec<(String, Vec<f32>)> = first
        .channels
        .iter()
        .map(|(n, _)| (n.clone(), vec![0.0; w as usize * h as usize]))
        .collect();
    for (_, t) in tiles {
        let (x0, x1, y0, y1) = t.window;
        let tw = (x1 - x0) as usize;
        for ((_, full), (_, part)) in channels.iter_mut().zip(&t.channels) {
            for (r, y) in (y0..y1).enumerate() {
                let at = (y * w + x0) as usize;
                full[at..at + tw].copy_from_slice(&part[r * tw..(r + 1) * tw]);
            }
        }
    }
    Planes {
        display: (w, h),
        window: (0, w, 0, h),
        channels,
        provenance: first.provenance.clone(),
    }
}
