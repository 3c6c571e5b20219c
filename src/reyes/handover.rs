//! Buckets hand their samples to the pixel tiles that filter them. A bucket samples only
//! its own pixels; a pixel tile is filtered by whichever worker completes the last bucket
//! within its filter's reach, and a bucket's samples are dropped once every tile that
//! reads them is done, so memory follows the buckets in flight.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::hider::SampleTile;

pub struct Handover {
    tiles: Vec<Mutex<Option<Arc<SampleTile>>>>,
    sampled: Vec<AtomicBool>,
    filtered: Vec<AtomicBool>,
    /// Pixel tiles that still have to read each bucket's samples.
    users: Vec<AtomicUsize>,
}

impl Handover {
    pub fn new(n: usize) -> Handover {
        Handover {
            tiles: (0..n).map(|_| Mutex::new(None)).collect(),
            sampled: (0..n).map(|_| AtomicBool::new(false)).collect(),
            filtered: (0..n).map(|_| AtomicBool::new(false)).collect(),
            users: (0..n).map(|_| AtomicUsize::new(0)).collect(),
        }
    }

    /// Keeps bucket `b`'s samples for the `users` pixel tiles that will read them.
    pub fn store(&self, b: usize, tile: SampleTile, users: usize) {
        self.users[b].store(users, Ordering::Release);
        if users > 0 {
            *self.tiles[b].lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(tile));
        }
        // Set after the samples are in place: a reader that sees the flag finds them.
        self.sampled[b].store(true, Ordering::Release);
    }

    pub fn is_sampled(&self, b: usize) -> bool {
        self.sampled[b].load(Ordering::Acquire)
    }

    /// True for exactly one caller per bucket: the one that filters its pixels.
    pub fn claim(&self, b: usize) -> bool {
        !self.filtered[b].swap(true, Ordering::AcqRel)
    }

    pub fn get(&self, b: usize) -> Option<Arc<SampleTile>> {
        self.tiles[b]
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// One pixel tile is done with bucket `b`'s samples; the last lets them go.
    pub fn release_use(&self, b: usize) {
        if self.users[b].fetch_sub(1, Ordering::AcqRel) == 1 {
            *self.tiles[b].lock().unwrap_or_else(|e| e.into_inner()) = None;
        }
    }
}
