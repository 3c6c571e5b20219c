//! The frame scheduler. Buckets run in parallel, handed out row by row or column by column
//! (`BucketOrder`); each walks the split tree lazily, front to back, culling against its
//! own depth buffer. Grids are released once every bucket that overlaps them is done, so
//! memory follows the buckets in flight. The image does not depend on the number of
//! threads.

use std::cmp::Ordering as CmpOrdering;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::film::{Image, IntFilter};
use crate::ri::Scene;
use crate::rib::Diagnostic;
use crate::sample::Patterns;

use super::aov::{AovSet, Mode};
use super::context::{Expansion, FrameContext};
use super::grid::Grid;
use super::handover::{Handover, Tile};
use super::hider::{SampleTile, Samples, SpreadTable};
use super::id::Id;
use super::node::{Action, Node, Released};
use super::stats::{Counts, bump};

/// Depth written where nothing was hit.
pub const BACKGROUND_Z: f32 = f32::MAX;

pub struct RenderConfig<'a> {
    pub threads: usize,
    /// Called with (buckets done, buckets total) as buckets finish.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Check each expansion's children against its bound, as warnings.
    pub check_bounds: bool,
    /// Keep every procedural expansion with its detail in `RenderResult::expansions`,
    /// for tests and tools that read them. The list grows with the crowd (a million
    /// expansions hold 32 MB, and twice that while it grows), so a render that does not
    /// read it should not keep it.
    pub record_expansions: bool,
}

impl Default for RenderConfig<'_> {
    fn default() -> Self {
        RenderConfig {
            threads: 1,
            progress: None,
            check_bounds: false,
            record_expansions: true,
        }
    }
}

#[derive(Debug)]
pub struct RenderResult {
    pub image: Image,
    pub counts: Counts,
    pub diagnostics: Vec<Diagnostic>,
    pub errors: usize,
    /// Wall seconds: geometry (split, dice) and shading are interleaved with sampling in
    /// the bucket walk, so they are reported together as `sampling`; `filter` is separate.
    pub sampling_s: f64,
    pub filter_s: f64,
    /// Every procedural expansion of the frame with the detail it was given, sorted by
    /// the procedural's location (so the list is the same for any thread count); empty
    /// unless `RenderConfig::record_expansions`.
    pub expansions: Vec<Expansion>,
    /// The frame's arbitrary output variables (where each is in `Image::aov`) and what
    /// each display's mode was taken to be.
    pub aovs: AovSet,
    pub aov_modes: Vec<Mode>,
}

/// The frame's buckets and what they hold for one another, shared by all workers of one
/// frame, around the context every node reads (`FrameContext`).
pub struct Buckets<'a> {
    pub ctx: FrameContext<'a>,
    pub filter_table: IntFilter,
    /// The frame's sample pattern tables, drawn once and shared by every bucket.
    patterns: Arc<Patterns>,
    /// The filter's weights per pattern entry, for filters narrow enough to spread.
    spread: Option<SpreadTable>,
    /// The bucket grid's origin: buckets sit where they would in the full frame, so a crop
    /// samples each of its pixels in the same region (and the same arithmetic) as the full
    /// frame does. The grid covers the crop window and the ring of pixels around it that
    /// its filter reaches.
    origin: (i32, i32),
    /// Each bucket's samples, held in row pieces until every filter pass that reads them
    /// is done.
    handover: Handover,
    bw: i32,
    bh: i32,
    nbx: usize,
    nby: usize,
    /// What each bucket lets go of once it and every bucket before it in dispatch order
    /// are done.
    retire: Vec<Mutex<Vec<Retiring>>>,
    done: Vec<AtomicBool>,
    /// Buckets in dispatch order (`BucketOrder`); the watermark counts places in it.
    order: Vec<usize>,
    /// Bytes of the grids held for buckets still to come, and their limit (Option
    /// "limits" "gridmemory", 0 for none): `hold_grid`.
    grids_held: AtomicU64,
    grid_memory: u64,
    watermark: Mutex<usize>,
    /// Expanded procedurals, oldest first, when their number is limited.
    held: Mutex<std::collections::VecDeque<Arc<Node>>>,
}

impl<'a> Buckets<'a> {
    fn new(scene: &'a Scene) -> Buckets<'a> {
        let o = &scene.options;
        let ctx = FrameContext::new(scene);
        let filter = o.filter.filter();
        let (x0, x1, y0, y1) = o.crop_pixels();
        let (bw, bh) = (o.bucket_size.0 as i32, o.bucket_size.1 as i32);
        let (rx, ry) = filter.radius_pixels();
        let (w, h) = (o.xres as i32, o.yres as i32);
        let (gx0, gx1) = ((x0 as i32 - rx).max(0), (x1 as i32 + rx).min(w));
        let (gy0, gy1) = ((y0 as i32 - ry).max(0), (y1 as i32 + ry).min(h));
        let origin = ((gx0 / bw) * bw, (gy0 / bh) * bh);
        let (nbx, nby) = if x1 > x0 && y1 > y0 {
            (
                (gx1 - origin.0 + bw - 1) as usize / bw as usize,
                (gy1 - origin.1 + bh - 1) as usize / bh as usize,
            )
        } else {
            (0, 0)
        };
        let reach = (
            (rx.max(0) + bw - 1) as usize / bw as usize,
            (ry.max(0) + bh - 1) as usize / bh as usize,
        );
        let n = nbx * nby;
        let rect_of = |b: usize| {
            let (bx, by) = ((b % nbx) as i32, (b / nbx) as i32);
            let (px0, py0) = (origin.0 + bx * bw, origin.1 + by * bh);
            (px0, (px0 + bw).min(w), py0, (py0 + bh).min(h))
        };
        let rects: Vec<_> = (0..n).map(rect_of).collect();
        let (cx0, cx1, cy0, cy1) = (x0 as i32, x1 as i32, y0 as i32, y1 as i32);
        let outputs = rects
            .iter()
            .map(|&(a, b, c, d)| (a.max(cx0), b.min(cx1), c.max(cy0), d.min(cy1)))
            .collect();
        let handover = Handover::new(rects, outputs, (nbx, nby), (rx, ry), reach, BACKGROUND_Z);
        let patterns = Arc::new(Patterns::new(
            scene.frame as i64,
            o.samples.0,
            o.samples.1,
            o.jitter,
        ));
        let filter_table = IntFilter::new(&filter);
        Buckets {
            ctx,
            spread: SpreadTable::new(&patterns, &filter_table),
            patterns,
            filter_table,
            origin,
            handover,
            bw,
            bh,
            nbx,
            nby,
            retire: (0..n).map(|_| Mutex::new(Vec::new())).collect(),
            done: (0..n).map(|_| AtomicBool::new(false)).collect(),
            order: (0..n).collect(),
            grids_held: AtomicU64::new(0),
            grid_memory: o.grid_memory,
            watermark: Mutex::new(0),
            held: Mutex::new(Default::default()),
        }
    }

    /// Whether a raster rectangle can touch any rendered pixel's filter support.
    pub fn rect_visible(&self, r: &[f64; 4]) -> bool {
        self.ctx.view.rect_visible(r)
    }

    /// The buckets (inclusive ranges) a raster rectangle overlaps.
    fn bucket_range(&self, r: &[f64; 4]) -> Option<(usize, usize, usize, usize)> {
        if !self.rect_visible(r) || self.nbx == 0 || self.nby == 0 {
            return None;
        }
        let (x0, y0) = self.origin;
        let bx = |v: f64| {
            (((v - x0 as f64) / self.bw as f64)
                .floor()
                .clamp(0.0, (self.nbx - 1) as f64)) as usize
        };
        let by = |v: f64| {
            (((v - y0 as f64) / self.bh as f64)
                .floor()
                .clamp(0.0, (self.nby - 1) as f64)) as usize
        };
        // A bucket samples only its own pixels, so only the buckets the rectangle itself
        // overlaps need it; the filter reaches neighbours' samples through the handover.
        Some((bx(r[0]), bx(r[1]), by(r[2]), by(r[3])))
    }

    /// The one bucket a rectangle lies in, when it lies in only one: what that bucket makes
    /// for it no other bucket will ask for, so it can be let go as soon as it is used.
    fn only_bucket(&self, r: &[f64; 4]) -> Option<usize> {
        match self.bucket_range(r)? {
            (bx0, bx1, by0, by1) if bx0 == bx1 && by0 == by1 => Some(by0 * self.nbx + bx0),
            _ => None,
        }
    }

    /// Reports, once per frame, that a bucket spent its node budget, and on what: nodes
    /// visited, or the grids' micropolygon time keys (fast turns add many sub-keys).
    fn warn_budget(&self, loc: &crate::rib::Loc, bucket: usize, spent: &BudgetSpent) {
        let (x0, _, y0, _) = self.bucket_rect(bucket);
        let BudgetSpent {
            budget,
            nodes,
            grid_units,
            skipped,
        } = *spent;
        let hint = if nodes >= grid_units {
            "degenerate geometry?"
        } else {
            "motion keys of fast turns?"
        };
        self.ctx.warn_once(
            "bucket-node-budget",
            loc,
            format!(
                "bucket at pixel ({x0}, {y0}) spent its budget of {budget} split-tree nodes \
                 (Option \"limits\" \"nodebudget\"): {nodes} nodes visited, and {grid_units} \
                 for the grids sampled (one per {MICROPOLYGONS_PER_NODE} micropolygon time \
                 keys); {skipped} pieces skipped, the first from this primitive ({hint})"
            ),
        );
    }

    /// The bucket's rectangle in the full frame's bucket grid, clipped to the image: the
    /// region its samples are laid out for.
    fn bucket_rect(&self, b: usize) -> (i32, i32, i32, i32) {
        self.handover.rect(b)
    }

    /// Lets go of a node's grid or expansion once the last bucket its rectangle touches
    /// is done, and every bucket before it in dispatch order (`BucketOrder`; in either
    /// order the rectangle's bottom right bucket is its last).
    fn retire_after_last_bucket(&self, node: &Arc<Node>) {
        match self.bucket_range(&node.rect) {
            Some((_, bx1, _, by1)) => self.retire_after(by1 * self.nbx + bx1, node, Then::Release),
            None => {
                node.release();
            }
        }
    }

    fn retire_after(&self, bucket: usize, node: &Arc<Node>, then: Then) {
        self.retire[bucket]
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(Retiring {
                node: node.clone(),
                then,
            });
    }

    /// Called when a bucket has just diced and sampled `node`'s grid, which other buckets
    /// share: decides whether it is held for them. What is held waits for its last bucket,
    /// so what straddles the cut between the buckets done and those to come is held at
    /// once (a crowd in frame held 100 MB of grids so). A grid is held while the grids
    /// held fit in `grid_memory`; beyond it, it is shed now, and the next bucket that
    /// needs it dices it again. Which grids are shed depends on the order buckets finish
    /// in, but a grid diced again is the same grid, so the image does not.
    fn hold_grid(&self, node: &Arc<Node>, g: &Grid) {
        let Some((_, bx1, _, by1)) = self.bucket_range(&node.rect) else {
            node.release();
            return;
        };
        let bytes = g.bytes() as u64;
        let held = self.grids_held.fetch_add(bytes, Ordering::Relaxed) + bytes;
        if self.grid_memory == 0 || held <= self.grid_memory {
            self.retire_after(by1 * self.nbx + bx1, node, Then::ReleaseHeld(bytes));
        } else {
            self.grids_held.fetch_sub(bytes, Ordering::Relaxed);
            if node.shed() == Released::Grid {
                bump(&self.ctx.stats.grids_released, 1);
            }
        }
    }

    /// Called when a procedural node has expanded: schedules its release after its last
    /// bucket, and, under Option "limits" "expansions", lets go of the oldest expansions
    /// held beyond the limit (a bucket that needs one again regenerates it).
    fn hold_expansion(&self, node: &Arc<Node>) {
        // An expansion only one bucket needs is let go by that bucket as soon as it has
        // queued the children (`run_bucket`); listing it would keep the node to the end.
        if self.only_bucket(&node.rect).is_none() {
            self.retire_after_last_bucket(node);
        }
        let limit = self.ctx.options.max_expansions as usize;
        if limit == 0 {
            return;
        }
        let mut held = self.held.lock().unwrap_or_else(|e| e.into_inner());
        held.push_back(node.clone());
        while held.len() > limit {
            if let Some(old) = held.pop_front() {
                old.release();
            }
        }
    }

    fn bucket_done(&self, b: usize) {
        self.done[b].store(true, Ordering::Release);
        let mut wm = self.watermark.lock().unwrap_or_else(|e| e.into_inner());
        while *wm < self.order.len() && self.done[self.order[*wm]].load(Ordering::Acquire) {
            let at = self.order[*wm];
            let list =
                std::mem::take(&mut *self.retire[at].lock().unwrap_or_else(|e| e.into_inner()));
            for Retiring { node, then } in list {
                let let_go = match then {
                    Then::Release => node.release(),
                    Then::ReleaseHeld(bytes) => {
                        self.grids_held.fetch_sub(bytes, Ordering::Relaxed);
                        node.release()
                    }
                };
                if let_go == Released::Grid {
                    bump(&self.ctx.stats.grids_released, 1);
                }
            }
            *wm += 1;
        }
    }
}

/// A node a bucket lets go of when it is done, and how.
struct Retiring {
    node: Arc<Node>,
    then: Then,
}

enum Then {
    /// For good: no bucket after this one needs it.
    Release,
    /// For good, a grid counted in `Buckets::grids_held` with these bytes.
    ReleaseHeld(u64),
}

/// The order buckets are handed out in. What a node holds for several buckets (a grid, an
/// expansion) is kept until the last of them in this order is done, so what is held at
/// once is what straddles the cut between the buckets done and those not yet begun. A
/// row-major walk holds everything that crosses the current row boundary, the whole
/// image wide; a column-major walk what crosses a column boundary, the image high. A
/// crowd seen from inside thins to a dense band of small characters along the horizon: a
/// row boundary runs along it, and held a whole band of expansions at once (1.5 GB for
/// 100,000 walking characters), while a column boundary only crosses it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum BucketOrder {
    Rows,
    Columns,
}

impl BucketOrder {
    /// The order under which the fewest root nodes wait at once: for each order, every
    /// root that spans several buckets waits from its first bucket to its last, and the
    /// most waiting at any cut is compared. Roots stand for what they expand to (a crowd's
    /// characters), which is not known before the walk. Ties go to the order with the
    /// shorter cut (columns in a wide image), which holds less of anything spread evenly.
    fn choose(buckets: &Buckets, roots: &[Arc<Node>]) -> BucketOrder {
        let (nbx, nby) = (buckets.nbx, buckets.nby);
        let n = nbx * nby;
        if n == 0 {
            return BucketOrder::Rows;
        }
        let mut rows = vec![0i64; n + 1];
        let mut cols = vec![0i64; n + 1];
        for r in roots {
            if let Some((bx0, bx1, by0, by1)) = buckets.bucket_range(&r.rect) {
                // The first bucket a rectangle meets is its top left one in either order,
                // the last its bottom right one.
                rows[by0 * nbx + bx0] += 1;
                rows[by1 * nbx + bx1] -= 1;
                cols[bx0 * nby + by0] += 1;
                cols[bx1 * nby + by1] -= 1;
            }
        }
        let most = |d: &[i64]| {
            d.iter()
                .scan(0i64, |held, &x| {
                    *held += x;
                    Some(*held)
                })
                .max()
                .unwrap_or(0)
        };
        let (by_rows, by_cols) = (most(&rows), most(&cols));
        if by_cols < by_rows || (by_cols == by_rows && nby < nbx) {
            BucketOrder::Columns
        } else {
            BucketOrder::Rows
        }
    }

    /// Bucket indices (row-major, `y * nbx + x`) in dispatch order. In both orders a
    /// rectangle's last bucket is its bottom right one, which is where
    /// `Buckets::retire_after_last_bucket` lists what it holds.
    fn buckets(self, nbx: usize, nby: usize) -> Vec<usize> {
        match self {
            BucketOrder::Rows => (0..nbx * nby).collect(),
            BucketOrder::Columns => (0..nbx * nby).map(|k| (k % nby) * nbx + k / nby).collect(),
        }
    }
}

/// A node in a bucket's front-to-back queue: nearest first, ties by ID. A node's place is
/// the near depth of its bound, except that what a procedural expands to takes the
/// procedural's place: its whole expansion is drawn before anything behind the
/// procedural's own near depth, and, since a child's ID extends its parent's, before
/// anything at the same depth that the procedural was queued ahead of. A bucket then holds
/// one character of a crowd at a time, not every character's parts at once (a crowd inside
/// one bucket is 100,000 expansions). The order decides only what occlusion culling can
/// skip and what an exhausted budget leaves undone: hits are kept by depth and then by
/// key, whatever order they arrive in.
struct Queued {
    depth: f64,
    node: Arc<Node>,
}

impl Queued {
    fn at_own_depth(node: Arc<Node>) -> Queued {
        Queued {
            depth: node.cam.min.z,
            node,
        }
    }
}

impl PartialEq for Queued {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == CmpOrdering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<CmpOrdering> {
        Some(self.cmp(o))
    }
}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> CmpOrdering {
        // BinaryHeap is a max-heap: reverse so the smallest depth comes out first.
        o.depth
            .total_cmp(&self.depth)
            .then_with(|| o.node.id.cmp(&self.node.id))
    }
}

/// A bucket's work budget: Option "limits" "nodebudget" split-tree nodes per pixel of its
/// sample region (counted as at least MIN_BUDGET_PIXELS pixels), where sampling a grid
/// costs one node per MICROPOLYGONS_PER_NODE micropolygon keys (micropolygons times the
/// grid's time keys, which is what its memory and its per-key work grow with). A bucket
/// that spends it stops refining and skips the rest, with a warning. Real scenes stay far
/// below it (at the default of 64, a bucket may sample 4096 still or 2048 two-key
/// micropolygons per pixel); it exists so that degenerate input which defeats the size
/// estimates cannot split or dice without end, nor hold gigabytes of sub-keys.
const MIN_BUDGET_PIXELS: usize = 1024;
/// Nodes of a bucket's budget that each primitive reaching the bucket adds (from the scene
/// or from a procedural's expansion): room for it to split and dice as any ordinary
/// primitive does, on top of the per-pixel budget.
const PRIMITIVE_BUDGET: usize = 32;
const MICROPOLYGONS_PER_NODE: usize = 64;

/// What a bucket had spent its budget on when it ran out: one per node visited, and one
/// per MICROPOLYGONS_PER_NODE micropolygon keys of each grid sampled.
#[derive(Clone, Copy)]
struct BudgetSpent {
    budget: usize,
    nodes: usize,
    grid_units: usize,
    skipped: u64,
}

/// Samples bucket `b`'s own pixels; filtering waits until its neighbours have sampled
/// theirs (`Handover::hand_over`).
fn run_bucket(
    buckets: &Buckets,
    roots: &[Arc<Node>],
    bin: &[u32],
    b: usize,
    samples: &mut Samples,
) -> SampleTile {
    let (bx0, bx1, by0, by1) = buckets.bucket_rect(b);
    let o = &buckets.ctx.options;
    let (px0, py0) = (bx0, by0);
    let (pw, ph) = (bx1 - bx0, by1 - by0);
    let t_reset = Instant::now();
    samples.reset(px0, py0, pw, ph, &buckets.patterns, o.shutter);
    samples.paths = o.motion_paths;
    bump(
        &buckets.ctx.stats.reset_ns,
        t_reset.elapsed().as_nanos() as u64,
    );
    // The region a node must touch to matter here: the bucket, as a raster rectangle.
    let region = [px0 as f64, (px0 + pw) as f64, py0 as f64, (py0 + ph) as f64];
    let mut heap = BinaryHeap::new();
    for &i in bin {
        let n = &roots[i as usize];
        if n.meets(&region, &buckets.ctx.camera) {
            heap.push(Queued::at_own_depth(n.clone()));
        }
    }
    let per_pixel = o.node_budget as usize;
    // The budget bounds runaway splitting, not the scene: every primitive the scene or a
    // procedural hands this bucket brings its own allowance, so a dense crowd is drawn
    // whole while one piece splitting without end is still stopped.
    let mut budget = per_pixel * ((pw * ph).max(0) as usize).max(MIN_BUDGET_PIXELS)
        + PRIMITIVE_BUDGET * heap.len();
    let (mut nodes, mut grid_units) = (0usize, 0usize);
    while let Some(Queued { depth, node }) = heap.pop() {
        nodes += 1;
        if nodes + grid_units > budget {
            // Counted per bucket, from the bucket's own deterministic walk, so the image
            // does not depend on which thread made a node first.
            let skipped = heap.len() as u64 + 1;
            bump(&buckets.ctx.stats.budget_skipped, skipped);
            let spent = BudgetSpent {
                budget,
                nodes,
                grid_units,
                skipped,
            };
            buckets.warn_budget(&node.loc, b, &spent);
            break;
        }
        // A grid reaches past its piece's bound (split siblings overlap by up to half a
        // micropolygon against cracks, which for a coarse grid is half the piece), so its
        // nearest point may lie up to half the bound's depth range in front of it.
        let nearest = node.cam.min.z - 0.5 * (node.cam.max.z - node.cam.min.z);
        if !node.eye && (nearest as f32) > samples.max_depth_in(node.rect) {
            bump(&buckets.ctx.stats.occlusion_culled, 1);
            continue;
        }
        match node.action(&buckets.ctx) {
            Action::Discard | Action::Unresolvable => {}
            action @ (Action::Split(_) | Action::EyeSplit(..) | Action::Expand) => {
                let before = heap.len();
                let expand = matches!(action, Action::Expand);
                let (children, expanded_now) = node.children(&buckets.ctx);
                if expanded_now {
                    buckets.hold_expansion(&node);
                }
                for c in children.iter() {
                    if c.meets(&region, &buckets.ctx.camera) {
                        heap.push(if expand {
                            Queued {
                                depth,
                                node: c.clone(),
                            }
                        } else {
                            Queued::at_own_depth(c.clone())
                        });
                    }
                }
                if expand {
                    budget += PRIMITIVE_BUDGET * (heap.len() - before);
                    // The queue holds the children now; an expansion no other bucket
                    // needs is let go at once, so a crowd inside one bucket is held only
                    // as far as the queue has not yet reached it.
                    if buckets.only_bucket(&node.rect) == Some(b) {
                        node.release();
                    }
                }
            }
            Action::Dice(nu, nv) => {
                if let Some((g, made)) = node.grid(&buckets.ctx, nu, nv) {
                    grid_units += g.micropolygons() * g.pos.len() / MICROPOLYGONS_PER_NODE;
                    if g.aov.is_some() {
                        samples.note_aovs(&g);
                    }
                    samples.sample_grid(&g, &buckets.ctx.camera);
                    // A grid only this bucket samples goes now; one that others share is
                    // kept until the last of them is done, within the grid-memory limit
                    // (`Buckets::hold_grid`). Only the shared ones are listed for that, so
                    // the list does not keep every diced node of a crowd inside one
                    // bucket alive to the bucket's end.
                    if buckets.only_bucket(&node.rect) == Some(b) {
                        if node.release() == Released::Grid {
                            bump(&buckets.ctx.stats.grids_released, 1);
                        }
                    } else if made {
                        buckets.hold_grid(&node, &g);
                    }
                }
            }
        }
    }
    bump(&buckets.ctx.stats.sample_tests, samples.tests);
    bump(&buckets.ctx.stats.sample_hits, samples.hits);
    bump(&buckets.ctx.stats.occluded_micropolygons, samples.occluded);
    bump(
        &buckets.ctx.stats.moving_frame_indices,
        samples.frame_indices,
    );
    bump(
        &buckets.ctx.stats.moving_frame_micropolygons,
        samples.frame_micropolygons,
    );
    samples.take_tile(buckets.spread.as_ref())
}

/// Renders one frame. The scene is consumed so that every procedural of the frame is
/// freed, and counted, before the result is made.
pub fn render(scene: Scene, cfg: &RenderConfig) -> RenderResult {
    let lifetimes = scene.shared.lifetimes.clone();
    let mut result = render_scene(&scene, cfg);
    drop(scene);
    let created = lifetimes.created.load(Ordering::Relaxed);
    let freed = lifetimes.freed.load(Ordering::Relaxed);
    let c = &mut result.counts;
    c.procs_created = created;
    c.procs_freed = freed;
    c.procs_never_expanded = created.saturating_sub(c.procs_expanded);
    result
}

fn render_scene(scene: &Scene, cfg: &RenderConfig) -> RenderResult {
    let mut buckets = Buckets::new(scene);
    buckets.ctx.check_bounds = cfg.check_bounds;
    buckets.ctx.record_expansions = cfg.record_expansions;
    let o = &scene.options;
    let mut image = Image::new(o.xres, o.yres, BACKGROUND_Z);
    if !buckets.ctx.aovs.is_empty() {
        image.aov_width = buckets.ctx.aovs.width;
        image.aov = vec![0.0; image.rgba.len() * image.aov_width];
    }
    let t0 = Instant::now();
    // Surfaces the scene builder dropped on arrival were culled by the same test a root
    // node makes (`reyes::view`), so they count as primitives culled by the frustum.
    bump(
        &buckets.ctx.stats.primitives,
        scene.prims.len() as u64 + scene.arrival_culled,
    );
    bump(&buckets.ctx.stats.frustum_culled, scene.arrival_culled);

    // Each root keeps the index it arrived with, so the IDs (and the depth ties they
    // break) do not depend on what was dropped before it.
    let roots: Vec<Arc<Node>> = scene
        .prims
        .iter()
        .filter_map(|p| Node::from_prim(&buckets.ctx, Id::root(p.index), p))
        .collect();
    let nb = buckets.nbx * buckets.nby;
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); nb];
    for (i, n) in roots.iter().enumerate() {
        if let Some((bx0, bx1, by0, by1)) = buckets.bucket_range(&n.rect) {
            for by in by0..=by1 {
                for bx in bx0..=bx1 {
                    bins[by * buckets.nbx + bx].push(i as u32);
                }
            }
        }
    }

    buckets.order = BucketOrder::choose(&buckets, &roots).buckets(buckets.nbx, buckets.nby);
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    // Filtered tiles go straight into the image, so the copy happens while other
    // workers are still sampling rather than after the last one.
    let image = Mutex::new(image);
    let place = |tiles: Vec<Tile>| {
        let mut image = image.lock().unwrap_or_else(|e| e.into_inner());
        let xres = image.width as usize;
        for t in tiles {
            let (x0, x1, y0, y1) = t.rect;
            let tw = (x1 - x0) as usize;
            for y in y0..y1 {
                let src = (y - y0) as usize * tw..(y - y0 + 1) as usize * tw;
                let dst = y as usize * xres + x0 as usize;
                image.rgba[dst..dst + tw].copy_from_slice(&t.rgba[src.clone()]);
                image.z[dst..dst + tw].copy_from_slice(&t.z[src.clone()]);
                let k = image.aov_width;
                if k > 0 && !t.aov.is_empty() {
                    image.aov[dst * k..(dst + tw) * k]
                        .copy_from_slice(&t.aov[src.start * k..src.end * k]);
                }
            }
        }
    };
    let threads = cfg.threads.max(1);
    let worker = || {
        let mut samples = Samples::new();
        samples.aov_comps = buckets.ctx.aovs.comps();
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= nb {
                break;
            }
            let b = buckets.order[k];
            let t = Instant::now();
            let sampled = run_bucket(&buckets, &roots, &bins[b], b, &mut samples);
            let t_filter = Instant::now();
            let done_tiles = buckets
                .handover
                .hand_over(b, sampled, &buckets.filter_table);
            bump(
                &buckets.ctx.stats.filter_ns,
                t_filter.elapsed().as_nanos() as u64,
            );
            bump(&buckets.ctx.stats.bucket_ns, t.elapsed().as_nanos() as u64);
            place(done_tiles);
            buckets.bucket_done(b);
            let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = cfg.progress {
                p(done, nb);
            }
        }
    };
    if threads == 1 {
        worker();
    } else {
        match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.scope(|s| {
                for _ in 0..threads {
                    s.spawn(|_| worker());
                }
            }),
            Err(_) => worker(),
        }
    }
    let t1 = Instant::now();
    place(buckets.handover.finish(&buckets.filter_table));
    let mut image = image.into_inner().unwrap_or_else(|e| e.into_inner());
    let filter_s = t1.elapsed().as_secs_f64();
    let sampling_s = t1.duration_since(t0).as_secs_f64();
    drop(roots);
    buckets.ctx.warn_unwritten_aovs();
    let counts = buckets.ctx.stats.snapshot();
    let mut expansions = buckets
        .ctx
        .expansions
        .into_inner()
        .unwrap_or_else(|e| e.into_inner());
    expansions.sort_by(|a, b| {
        (&a.loc.file, a.loc.line, a.loc.col)
            .cmp(&(&b.loc.file, b.loc.line, b.loc.col))
            .then(a.detail.total_cmp(&b.detail))
    });
    let mut d = buckets
        .ctx
        .diags
        .into_inner()
        .unwrap_or_else(|e| e.into_inner());
    buckets
        .ctx
        .bound_sites
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .report(crate::rib::Severity::Warning, &mut d);
    // The imager sees the whole filtered image, before the drivers expose and quantize.
    if let Some(imager) = &o.imager {
        super::imager::run(imager, &mut image, o.crop_pixels(), &mut d);
    }
    let mut diagnostics = d.drain();
    diagnostics.sort_by(|a, b| {
        (&a.loc.file, a.loc.line, a.loc.col, &a.message).cmp(&(
            &b.loc.file,
            b.loc.line,
            b.loc.col,
            &b.message,
        ))
    });
    diagnostics.dedup();
    RenderResult {
        aovs: buckets.ctx.aovs.clone(),
        aov_modes: buckets.ctx.aov_modes.clone(),
        image,
        counts,
        diagnostics,
        errors: d.errors,
        sampling_s,
        filter_s,
        expansions,
    }
}
