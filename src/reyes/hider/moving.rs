//! Moving micropolygons: the per-grid set-up of `sample_moving`, which hands each
//! micropolygon to the lean path (`hider::lean`) or the general one (`hider::general`), and
//! the per-visit checks both use (hidden strata); the box and bow math is
//! `hider::motion_math`, the edge test itself `hider::edges`.

use glam::Vec4;

use super::buffer::SampleBuffer;
use super::general::{GeneralScratch, MovingFrame};
use super::lean::TwoKeyVertices;
use super::sheared::{self, ShearedIndex};
use super::strata::TimeStrata;
use super::{Samples, record_cell};
use crate::reyes::camera::Camera;
use crate::reyes::grid::Grid;
use crate::reyes::raster_rect::RasterRect;
use crate::ri::options::MotionPaths;

impl Samples {
    /// Records micropolygon `m`'s hit on the stratum sample at `k`, through the
    /// opaque-only path when its grid is solid.
    pub(super) fn record_stratum_hit(&mut self, g: &Grid, m: usize, key: u64, k: usize, z: f32) {
        let cell = self.strata.cell[k] as usize;
        let pix = |_: &SampleBuffer, s: &TimeStrata| s.pix[k] as usize;
        let hit = (z, key, g.color[m], g.opacity[m], g.matte, g.surface);
        let (buf, strata) = (&mut self.buf, &mut self.strata);
        if g.solid {
            record_cell::<true>(buf, strata, cell, pix, hit);
        } else {
            record_cell::<false>(buf, strata, cell, pix, hit);
        }
    }

    /// Moving micropolygons. The shutter is cut into as many time strata as a pixel has
    /// samples, and every pixel has exactly one sample in each stratum. A micropolygon is
    /// bounded per stratum (its camera-space vertices are linear between keys, and a
    /// projected segment is a segment, so the box of its projected stratum end points and
    /// inner keys holds it), and only that stratum's samples inside the box are tested,
    /// each at its own time.
    ///
    /// Homogeneous raster coordinates are linear in camera space, so within a key segment
    /// a vertex's homogeneous position is linear in the segment parameter u: a sample's
    /// edge test lerps the corners to its u and crosses them (`SegmentEdges`), with no
    /// transform and no divide.
    pub(super) fn sample_moving(&mut self, g: &Grid, cam: &Camera) {
        self.ensure_times();
        let region = RasterRect::new(
            self.buf.px0 as f32,
            (self.buf.px0 + self.buf.pw) as f32,
            self.buf.py0 as f32,
            (self.buf.py0 + self.buf.ph) as f32,
        );
        let nstrata = (self.buf.sx * self.buf.sy) as usize;
        let npix = (self.buf.pw * self.buf.ph) as usize;
        let fr = MovingFrame::new(g, cam, self.strata.shutter, nstrata, region, npix);
        let keys = fr.keys;
        if keys >= 2 && fr.live_segs.is_empty() {
            return;
        }
        // Made when the general path first needs it: a grid the lean path takes whole
        // would only allocate it.
        let mut scratch = None;
        let (mut tests, mut hits) = (0u64, 0u64);
        let Some(rows) = rows_meeting(g, region) else {
            return;
        };
        let mut shear = std::mem::take(&mut self.scratch.shear);
        if keys > 2 && self.paths != MotionPaths::General {
            let (t, h) = self.sample_segments(g, cam, (&fr, rows), &mut scratch, &mut shear);
            tests += t;
            hits += h;
        } else {
            // Two-key grids share the per-vertex work of the lean path's micropolygons.
            let mut table = std::mem::take(&mut self.scratch.two_key);
            let two_key = table.fill(g, cam, rows).then_some(&table);
            // A grid whose vertices all move at about one raster velocity finds its
            // samples in an index that moves with it, when it has enough micropolygons to
            // share one.
            let span = (self.strata.shutter.1 - self.strata.shutter.0) as f32;
            let every = (0, fr.bounds.len() - 1);
            let frame =
                two_key.and_then(|v| self.frame_for(&mut shear, v, (g.nu, rows), span, every));
            let (slot, indexed) = match frame {
                Some(f) => (Some(f.slot), f.index),
                None => (None, None),
            };
            let (t, h, lean) = self.sample_mps(g, cam, (&fr, rows), &mut scratch, two_key, indexed);
            self.scratch.two_key = table;
            tests += t;
            hits += h;
            if indexed.is_some() {
                self.frame_micropolygons += lean as u64;
            }
            if let Some(slot) = slot {
                shear.count(slot, lean);
            }
        }
        self.frame_indices += std::mem::take(&mut shear.built);
        self.scratch.shear = shear;
        self.tests += tests;
        self.hits += hits;
    }

    /// The moving frame, in `shear`, that the vertices `verts` of rows `rows` of a grid
    /// `nu` micropolygons wide follow over a time `span` (their key segment's within the
    /// shutter), when their velocities agree closely enough and indexed paths may be taken.
    /// Its index holds the samples of time strata `[first, end)`: those whose times the
    /// key segment can own (`SegmentStrata::strata`), which are all a segment's time boxes
    /// keep, so a grid of three keys sorts half the bucket's samples a segment.
    pub(super) fn frame_for<'s>(
        &self,
        shear: &'s mut sheared::ShearCache,
        verts: &TwoKeyVertices,
        (nu, rows): (usize, (usize, usize)),
        span: f32,
        (first, end): (usize, usize),
    ) -> Option<sheared::FollowedFrame<'s>> {
        if self.paths != MotionPaths::All {
            return None;
        }
        let (vel, stray) = verts.frame_velocity((nu, rows), span)?;
        if stray > sheared::MAX_STRAY {
            return None;
        }
        // Strata are in time order, one sample a pixel each: their samples are one run.
        let npix = (self.buf.pw * self.buf.ph) as usize;
        let range = (first * npix, end * npix);
        let samples = (&self.strata.x[..], &self.strata.y[..], &self.strata.t[..]);
        Some(shear.frame_for(vel, span, samples, range, self.strata.times))
    }

    /// Samples each micropolygon of a moving grid that meets the region, in its rows `rows`
    /// that can (`rows_meeting`), on the lean path through frame index `ix` when there is
    /// one; returns the tests, the hits and how many took the lean path.
    fn sample_mps(
        &mut self,
        g: &Grid,
        cam: &Camera,
        (fr, (j0, j1)): (&MovingFrame, (usize, usize)),
        scratch: &mut Option<GeneralScratch>,
        two_key: Option<&TwoKeyVertices>,
        ix: Option<&ShearedIndex>,
    ) -> (u64, u64, usize) {
        let region = fr.region;
        let (mut tests, mut hits, mut lean) = (0u64, 0u64, 0usize);
        // The index's frame as this grid's segment meets it.
        let whole = (f32::NEG_INFINITY, f32::INFINITY);
        let frame = ix
            .zip(two_key)
            .and_then(|(ix, v)| ix.sweep_frame(v.segment(), whole));
        let w = g.nu + 1;
        for j in j0..j1 {
            for i in 0..g.nu {
                let m = j * g.nu + i;
                if !g.visible.is_empty() && !g.visible[m] {
                    continue;
                }
                if !g.may_meet(m, &region) {
                    continue;
                }
                let idx = crate::reyes::grid::corners(w, i, j);
                // One key segment with every corner in front of the eye at both keys (so
                // throughout): the box at segment parameter u is the lerp of the key
                // boxes, widened by how far a projected path can bow off its chord over
                // the segment (zero when no depth changes). When that is small, the lean
                // path serves it.
                let linear = two_key
                    .filter(|_| self.paths != MotionPaths::General)
                    .and_then(|v| {
                        Some((v, v.linear_mp((&g.lean, &fr.two_key_strata), idx, (m, m))?))
                    });
                let (t, h) = match linear {
                    Some((verts, mp)) => {
                        lean += 1;
                        match &frame {
                            Some(sf) => self.sample_linear_sheared(g, cam, &mp, verts, fr, sf),
                            None => self.sample_linear(g, cam, &mp, verts, fr),
                        }
                    }
                    None => {
                        let nstrata = fr.bounds.len() - 1;
                        let scratch =
                            scratch.get_or_insert_with(|| GeneralScratch::new(fr.keys, nstrata));
                        self.sample_general::<false>(g, cam, fr, scratch, m, idx)
                    }
                };
                tests += t;
                hits += h;
            }
        }
        (tests, hits, lean)
    }
}

/// The rows `[j0, j1)` of micropolygons of grid `g` that can meet pixel region `region`
/// (visible, and able to meet it: `Grid::may_meet`), or None when none can: the lean path's
/// vertex table is made only for their vertices.
fn rows_meeting(g: &Grid, region: RasterRect) -> Option<(usize, usize)> {
    if !g.is_moving() {
        return (g.nv > 0).then_some((0, g.nv));
    }
    let meets_row = |j: usize| {
        (j * g.nu..(j + 1) * g.nu).any(|m| {
            // As `sample_mps` skips them: invisible, or with a box that misses the region.
            (g.visible.is_empty() || g.visible[m]) && g.may_meet(m, &region)
        })
    };
    let j0 = (0..g.nv).find(|&j| meets_row(j))?;
    let j1 = (j0..g.nv).rev().find(|&j| meets_row(j))?;
    Some((j0, j1 + 1))
}

/// For micropolygon `m`, which faces away from the eye at the first key when `away`: its
/// `Grid::hidden_depth`, and whether it faces the eye there. One that faces away is always
/// checked (most of those on a closed surface are hidden by its other half); one facing the
/// eye only while such checks keep paying in this grid's visit (`FrontChecks`), as they do
/// where figures of a crowd hide each other and seldom do on a lone surface. Nothing for a
/// one-sided grid.
#[inline]
pub(super) fn hidden_behind(
    g: &Grid,
    m: usize,
    away: bool,
    front: &FrontChecks,
) -> Option<(f32, bool)> {
    let z = g.hidden_depth.get(m).copied().filter(|z| !z.is_nan())?;
    (away || front.worth_trying()).then_some((z, !away))
}

/// How the hidden-stratum checks of micropolygons facing the eye have fared in one grid's
/// bucket visit: they go on while at least a quarter of them hide something.
#[derive(Default)]
pub(super) struct FrontChecks {
    tried: std::cell::Cell<u32>,
    paid: std::cell::Cell<u32>,
}

impl FrontChecks {
    /// Checks made before the share that paid decides.
    const TRIAL: u32 = 4;

    fn worth_trying(&self) -> bool {
        let (tried, paid) = (self.tried.get(), self.paid.get());
        tried < Self::TRIAL || 4 * paid >= tried
    }

    /// Counts one check of a micropolygon facing the eye, and whether it hid a stratum.
    pub(super) fn record(&self, hid: bool) {
        self.tried.set(self.tried.get() + 1);
        self.paid.set(self.paid.get() + u32::from(hid));
    }
}

/// Whether every sample of stratum `st` in region pixels `[px0, px1] x [py0, py1]` holds
/// an opaque point nearer than `z`, from the stratum depths `depths` of a region
/// `npix` pixels in all and `pw` a row.
#[inline]
pub(super) fn stratum_all_nearer(
    depths: &[f32],
    (npix, pw): (usize, usize),
    st: usize,
    [px0, px1, py0, py1]: [i32; 4],
    z: f32,
) -> bool {
    if px1 < px0 || py1 < py0 || px0 < 0 || py0 < 0 {
        return false;
    }
    let width = (px1 - px0 + 1) as usize;
    let first = st * npix + px0 as usize;
    let mut rows = (py0 as usize..=py1 as usize).map(|py| first + py * pw);
    if width <= 4 {
        // Four lanes a row; lanes past the box read the next pixels (or the padding)
        // and are masked off.
        let (zs, lanes) = (Vec4::splat(z), (1u32 << width) - 1);
        rows.all(|at| {
            depths
                .get(at..at + 4)
                .is_some_and(|d| Vec4::from_slice(d).cmplt(zs).bitmask() & lanes == lanes)
        })
    } else {
        rows.all(|at| depths[at..at + width].iter().all(|&d| d < z))
    }
}
