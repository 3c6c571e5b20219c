//! Per-worker scratch of the moving paths: tables they fill per grid or per micropolygon and
//! keep between buckets so that their allocations are reused.

use super::lean::TwoKeyVertices;
use super::segments::SegmentScratch;
use super::sheared::ShearCache;

#[derive(Default)]
pub(super) struct Scratch {
    /// The lean path's time-box pass: room for every stratum sample, plus four for its
    /// unconditional stores.
    pub(super) candidates: Vec<u32>,
    /// The lean path's per-vertex work on a two-key grid.
    pub(super) two_key: TwoKeyVertices,
    /// The bucket's samples indexed in frames moving with its grids (`hider::sheared`).
    pub(super) shear: ShearCache,
    /// The lean path's segments of grids with more than two keys.
    pub(super) segments: SegmentScratch,
}

impl Scratch {
    /// Makes room for a bucket of `samples` samples.
    pub(super) fn fit(&mut self, samples: usize) {
        self.candidates.resize(samples + 4, 0);
    }
}
