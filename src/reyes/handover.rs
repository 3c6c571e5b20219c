//! Buckets hand their samples to the pixel tiles that filter them.
//!
//! A bucket samples only its own pixels. Each output bucket is filtered in two passes: its
//! pixel rows except the bottom `ry` ones (which need only the bucket rows above and its
//! own), then those bottom rows (which also need the row below). A bucket's samples are
//! held in row pieces (top `ry` rows, middle, bottom `2 ry` rows), each dropped once every
//! pass whose filter reaches it is done. So the middle of a bucket is let go as soon as its
//! row neighbours are filtered, and only thin strips wait for the next bucket row: memory
//! follows the buckets in flight, not rows of them. Whichever worker completes the last
//! bucket a pass needs runs that pass; samples are visited in global row-major order, so
//! images do not depend on bucket size, crop or thread count.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use crate::film::IntFilter;

use super::hider::{SampleTile, filter_aov_tiles, filter_tiles};

/// `[x0, x1) x [y0, y1)` in pixels.
pub type Rect = (i32, i32, i32, i32);

/// Filtered pixels, for the main thread to copy into the image.
pub struct Tile {
    pub rect: Rect,
    pub rgba: Vec<[f32; 4]>,
    pub z: Vec<f32>,
    /// The arbitrary output variables, `AovSet::width` scalars a pixel; empty without.
    pub aov: Vec<f32>,
}

struct Piece {
    rows: (i32, i32),
    tile: Arc<SampleTile>,
    users: usize,
}

fn intersects(a: Rect, b: Rect) -> bool {
    a.0 < b.1 && b.0 < a.1 && a.2 < b.3 && b.2 < a.3
}

fn is_empty(r: Rect) -> bool {
    r.0 >= r.1 || r.2 >= r.3
}

pub struct Handover {
    /// Each bucket's rectangle (its samples) and its pixels inside the crop window.
    rects: Vec<Rect>,
    outputs: Vec<Rect>,
    nbx: usize,
    nby: usize,
    /// Filter reach in pixels, and in buckets.
    reach_px: (i32, i32),
    reach_b: (usize, usize),
    background_z: f32,
    pieces: Vec<Mutex<Vec<Piece>>>,
    sampled: Vec<AtomicBool>,
    /// Per bucket and pass: claimed by the worker that runs it.
    claimed: Vec<AtomicBool>,
}

impl Handover {
    pub fn new(
        rects: Vec<Rect>,
        outputs: Vec<Rect>,
        (nbx, nby): (usize, usize),
        reach_px: (i32, i32),
        reach_b: (usize, usize),
        background_z: f32,
    ) -> Handover {
        let n = rects.len();
        Handover {
            rects,
            outputs,
            nbx,
            nby,
            reach_px,
            reach_b,
            background_z,
            pieces: (0..n).map(|_| Mutex::new(Vec::new())).collect(),
            sampled: (0..n).map(|_| AtomicBool::new(false)).collect(),
            claimed: (0..2 * n).map(|_| AtomicBool::new(false)).collect(),
        }
    }

    /// Bucket `b`'s rectangle (the pixels it samples).
    pub fn rect(&self, b: usize) -> Rect {
        self.rects[b]
    }

    /// Buckets within the filter's reach of bucket `b` (itself included), row-major.
    fn neighbours(&self, b: usize) -> impl Iterator<Item = usize> + '_ {
        let (bx, by) = (b % self.nbx, b / self.nbx);
        let (ax, ay) = self.reach_b;
        let xs = bx.saturating_sub(ax)..=(bx + ax).min(self.nbx - 1);
        (by.saturating_sub(ay)..=(by + ay).min(self.nby - 1))
            .flat_map(move |y| xs.clone().map(move |x| y * self.nbx + x))
    }

    /// The pixels of pass `k` (0: all but the bottom `ry` rows of the bucket, 1: those).
    fn pass_rect(&self, c: usize, k: usize) -> Rect {
        let (x0, x1, y0, y1) = self.outputs[c];
        let split = self.rects[c].3 - self.reach_px.1;
        if k == 0 {
            (x0, x1, y0, y1.min(split))
        } else {
            (x0, x1, y0.max(split), y1)
        }
    }

    /// Where pass `k` of bucket `c` reads samples.
    fn pass_reach(&self, c: usize, k: usize) -> Rect {
        let (x0, x1, y0, y1) = self.pass_rect(c, k);
        let (rx, ry) = self.reach_px;
        (x0 - rx, x1 + rx, y0 - ry, y1 + ry)
    }

    /// The passes (bucket, pass) that can read bucket `b`'s samples.
    fn passes_near(&self, b: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.neighbours(b)
            .flat_map(|c| [(c, 0), (c, 1)])
            .filter(|&(c, k)| !is_empty(self.pass_rect(c, k)))
    }

    /// Row cuts of a bucket's samples: top `ry` rows, middle, bottom `2 ry` rows (fewer
    /// pieces when the bucket is too short to cut).
    fn piece_rows(&self, b: usize) -> Vec<(i32, i32)> {
        let (_, _, y0, y1) = self.rects[b];
        let ry = self.reach_px.1;
        let (a, c) = (y0 + ry, y1 - 2 * ry);
        if ry > 0 && a < c {
            vec![(y0, a), (a, c), (c, y1)]
        } else {
            vec![(y0, y1)]
        }
    }

    /// Takes bucket `b`'s samples; runs and returns every filter pass now complete.
    pub fn hand_over(&self, b: usize, tile: SampleTile, filter: &IntFilter) -> Vec<Tile> {
        let (x0, x1, _, _) = self.rects[b];
        // Spread tiles are small whatever the sample count (nine sums a pixel), so they
        // are held whole rather than copied into row pieces.
        let cuts = if tile.is_spread() {
            vec![(self.rects[b].2, self.rects[b].3)]
        } else {
            self.piece_rows(b)
        };
        let whole = cuts.len() == 1;
        let tile = Arc::new(tile);
        let mut pieces = Vec::new();
        for rows in cuts {
            let area = (x0, x1, rows.0, rows.1);
            let users = self
                .passes_near(b)
                .filter(|&(c, k)| intersects(self.pass_reach(c, k), area))
                .count();
            if users > 0 {
                pieces.push(Piece {
                    rows,
                    tile: if whole {
                        tile.clone()
                    } else {
                        Arc::new(tile.rows(rows.0, rows.1))
                    },
                    users,
                });
            }
        }
        drop(tile);
        *self.pieces[b].lock().unwrap_or_else(|e| e.into_inner()) = pieces;
        // Set after the pieces are in place: a reader that sees the flag finds them.
        // SeqCst here and in the loads below: two workers finishing the last two buckets a
        // pass needs must not both miss the other's flag (a store-load reordering, which
        // release and acquire alone allow), or the pass would never run.
        self.sampled[b].store(true, Ordering::SeqCst);
        let ready: Vec<(usize, usize)> = self
            .passes_near(b)
            .filter(|&(c, k)| {
                let reach = self.pass_reach(c, k);
                self.neighbours(c)
                    .filter(|&n| intersects(self.rects[n], reach))
                    .all(|n| self.sampled[n].load(Ordering::SeqCst))
            })
            .collect();
        ready
            .into_iter()
            .filter(|&(c, k)| !self.claimed[2 * c + k].swap(true, Ordering::AcqRel))
            .map(|(c, k)| self.run_pass(c, k, filter))
            .collect()
    }

    /// Runs any pass no worker ran, once every bucket is sampled. Each pass is run by the
    /// worker completing its last bucket, so this finds none; it is the guarantee that
    /// no pixel is lost whatever the scheduling.
    pub fn finish(&self, filter: &IntFilter) -> Vec<Tile> {
        let left: Vec<Tile> = (0..self.rects.len())
            .flat_map(|c| [(c, 0), (c, 1)])
            .filter(|&(c, k)| !is_empty(self.pass_rect(c, k)))
            .filter(|&(c, k)| !self.claimed[2 * c + k].swap(true, Ordering::AcqRel))
            .map(|(c, k)| self.run_pass(c, k, filter))
            .collect();
        debug_assert!(left.is_empty(), "{} filter passes were left", left.len());
        left
    }

    /// Filters one pass from the pieces within its reach, then lets go of the pieces no
    /// other pass needs.
    fn run_pass(&self, c: usize, k: usize, filter: &IntFilter) -> Tile {
        let rect = self.pass_rect(c, k);
        let reach = self.pass_reach(c, k);
        let mut held: Vec<Arc<SampleTile>> = Vec::new();
        for n in self.neighbours(c) {
            let (x0, x1, _, _) = self.rects[n];
            let list = self.pieces[n].lock().unwrap_or_else(|e| e.into_inner());
            for p in list.iter() {
                if intersects(reach, (x0, x1, p.rows.0, p.rows.1)) {
                    held.push(p.tile.clone());
                }
            }
        }
        // Global row-major order: by first row, then by first column.
        held.sort_by_key(|t| (t.py0, t.px0));
        let refs: Vec<&SampleTile> = held.iter().map(|t| t.as_ref()).collect();
        let n = ((rect.1 - rect.0) * (rect.3 - rect.2)).max(0) as usize;
        let mut rgba = vec![[0.0; 4]; n];
        let mut z = vec![self.background_z; n];
        filter_tiles(filter, &refs, rect, &mut rgba, &mut z, self.background_z);
        let mut aov = Vec::new();
        filter_aov_tiles(filter, &refs, rect, &mut aov);
        drop(refs);
        drop(held);
        for nb in self.neighbours(c) {
            let (x0, x1, _, _) = self.rects[nb];
            let mut list = self.pieces[nb].lock().unwrap_or_else(|e| e.into_inner());
            list.retain_mut(|p| {
                if intersects(reach, (x0, x1, p.rows.0, p.rows.1)) {
                    p.users -= 1;
                }
                p.users > 0
            });
        }
        Tile { rect, rgba, z, aov }
    }
}
