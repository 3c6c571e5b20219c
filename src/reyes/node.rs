//! The split tree. A node is a surface or a procedural with its camera-space bound over the
//! shutter. Each node decides once whether it is culled, split, expanded or diced; its
//! children and its grid are made at most once and shared by every bucket that reaches it.

use std::sync::{Arc, Mutex, OnceLock};

use crate::geom::{Aabb, Dir, Surface};
use crate::ri::{Attributes, Chain, Prim};
use crate::rib::Loc;

use super::camera::Camera;
use super::context::FrameContext;
use super::grid::{Grid, GridInput, make_grid};
use super::id::Id;
use super::item::Item;
use super::measure::{RASTER_SATURATION, camera_points, raster_lengths};
use super::stats::bump;
use super::times::{grid_times, unfollowed_turn};
use super::view::{Placement, grid_reach};

/// What a node does when a bucket reaches it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Still straddling the eye plane after the eye-split limit.
    Discard,
    /// At the split-depth limit and still too large to measure in raster space: only
    /// degenerate input (a piece spanning ~1e12 pixels after 40 halvings) gets here, and
    /// a grid of it would show nothing true.
    Unresolvable,
    Split(Dir),
    /// Split across the eye plane along `dir` at the two cuts (0 <= a < b <= 1): the
    /// pieces before `a` and after `b` lie wholly on one side, the middle one straddles.
    EyeSplit(Dir, f64, f64),
    Expand,
    Dice(u32, u32),
}

/// What a node holds that can be let go of once no bucket needs it: a surface's grid, or
/// a procedural's expansion (its children, and with them the whole subtree).
#[derive(Debug)]
pub enum Slot {
    Empty,
    Grid(Arc<Grid>),
    Expansion(Arc<[Arc<Node>]>),
    /// The grid was let go while buckets that need it are still to come, to keep the
    /// grids held within Option "limits" "gridmemory" (`Buckets::hold_grid`): the next
    /// bucket that needs it dices it again. Dicing and shading are deterministic, so the
    /// new grid is the old one, bit for bit.
    Shed,
    Released,
}

/// A node's children: a surface's split pieces live as long as the node; a procedural's
/// expansion is shared out by reference count, so it can be dropped from the node while a
/// bucket still walks it.
pub enum Children<'a> {
    Split(&'a [Arc<Node>]),
    Expanded(Arc<[Arc<Node>]>),
}

impl std::ops::Deref for Children<'_> {
    type Target = [Arc<Node>];
    fn deref(&self) -> &[Arc<Node>] {
        match self {
            Children::Split(c) => c,
            Children::Expanded(c) => c,
        }
    }
}

#[derive(Debug)]
pub struct Node {
    pub id: Id,
    pub item: Item,
    pub attrs: Arc<Attributes>,
    pub xform: Arc<Chain>,
    /// The request that made the primitive this node comes from, for diagnostics.
    pub loc: Loc,
    /// Camera-space bound over the shutter.
    pub cam: Aabb,
    /// Crosses the eye plane, so it has no raster rectangle of its own.
    pub eye: bool,
    /// Raster rectangle `[x0, x1, y0, y1]` (the whole image when `eye`).
    pub rect: [f64; 4],
    /// For a moving node whose bound over the shutter crosses the eye plane, the raster
    /// rectangles of its bounds over the intervals between bound times that can be seen
    /// (the whole image for one through the eye plane); empty for every other node, whose
    /// `rect` is all there is. A Vec, empty and unallocated for nearly every node: an
    /// inline array would add 128 bytes to each of a crowd's waiting procedurals.
    pub spans: Vec<[f64; 4]>,
    /// For a surface in front of the eye moving straight and further than its own size,
    /// its camera-space bounds at its bound times (`view::Placement::sweep`): between two
    /// of them it lies in their lerp, so it reaches a bucket only if that sweep does. A
    /// fast diagonal move's rectangle holds mostly buckets its path never crosses. Empty
    /// for every other node.
    pub sweep: Box<[Aabb]>,
    pub split_depth: u16,
    pub eye_depth: u16,
    action: OnceLock<Action>,
    children: OnceLock<Vec<Arc<Node>>>,
    pub slot: Mutex<Slot>,
}

/// Splits deeper than this dice whatever they measure, so degenerate input terminates.
const MAX_SPLIT_DEPTH: u16 = 40;

impl Node {
    /// Makes a node, or None when its bound shows it can never be seen.
    pub fn new(
        ctx: &FrameContext,
        id: Id,
        item: Item,
        attrs: Arc<Attributes>,
        xform: Arc<Chain>,
        loc: Loc,
        (split_depth, eye_depth): (u16, u16),
    ) -> Option<Arc<Node>> {
        let Some(Placement {
            cam,
            eye,
            rect,
            spans,
            sweep,
        }) = ctx.view.place(&item, &attrs, &xform)
        else {
            bump(&ctx.stats.frustum_culled, 1);
            return None;
        };
        Some(Arc::new(Node {
            id,
            item,
            attrs,
            xform,
            loc,
            cam,
            eye,
            rect,
            spans,
            sweep,
            split_depth,
            eye_depth,
            action: OnceLock::new(),
            children: OnceLock::new(),
            slot: Mutex::new(Slot::Empty),
        }))
    }

    /// Whether the node can reach raster region `region` at some time in the shutter.
    pub fn meets(&self, region: &[f64; 4], cam: &Camera) -> bool {
        let overlaps = |r: &[f64; 4]| {
            r[1] >= region[0] && r[0] <= region[1] && r[3] >= region[2] && r[2] <= region[3]
        };
        overlaps(&self.rect)
            && (self.spans.is_empty() || self.spans.iter().any(overlaps))
            && (self.sweep.is_empty() || self.swept_over(region, cam))
    }

    /// Whether the node's sweep reaches `region`, grown as its rectangle is
    /// (`view::grid_reach`).
    fn swept_over(&self, region: &[f64; 4], cam: &Camera) -> bool {
        let g = grid_reach(&self.attrs);
        let win = [region[0] - g, region[1] + g, region[2] - g, region[3] + g];
        self.sweep
            .windows(2)
            .any(|w| cam.sweep_meets(&w[0], &w[1], win))
    }

    pub fn from_prim(ctx: &FrameContext, id: Id, p: &Prim) -> Option<Arc<Node>> {
        let item = Item::of(p);
        let (attrs, xform) = (p.attrs.clone(), p.xform.clone());
        Node::new(ctx, id, item, attrs, xform, p.loc.clone(), (0, 0))
    }

    pub fn action(&self, ctx: &FrameContext) -> Action {
        *self.action.get_or_init(|| {
            let a = decide(self, ctx);
            match a {
                Action::Discard => bump(&ctx.stats.eye_split_discards, 1),
                Action::Unresolvable => bump(&ctx.stats.split_limit_discards, 1),
                _ => {}
            }
            a
        })
    }

    /// The node's children, made on first use, and whether this call expanded a
    /// procedural (the caller then schedules the expansion's release:
    /// `Buckets::hold_expansion`). A procedural whose expansion was released is expanded
    /// again (regenerated): expansion is deterministic, so the children, their IDs and the
    /// image are the same.
    pub fn children<'a>(self: &'a Arc<Self>, ctx: &FrameContext) -> (Children<'a>, bool) {
        let timed = |f: &dyn Fn() -> Vec<Arc<Node>>| {
            let t = std::time::Instant::now();
            let c = f();
            bump(&ctx.stats.geometry_ns, t.elapsed().as_nanos() as u64);
            c
        };
        if !matches!(self.item, Item::Procedural(_)) {
            let split = self
                .children
                .get_or_init(|| timed(&|| make_children(self, ctx)));
            return (Children::Split(split), false);
        }
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Slot::Expansion(c) = &*slot {
            return (Children::Expanded(c.clone()), false);
        }
        if matches!(*slot, Slot::Released) {
            bump(&ctx.stats.procs_regenerated, 1);
        }
        let c: Arc<[Arc<Node>]> = timed(&|| make_children(self, ctx)).into();
        *slot = Slot::Expansion(c.clone());
        drop(slot);
        (Children::Expanded(c), true)
    }

    /// The grid, diced and shaded on first use (and again after it was shed), and whether
    /// this call made it. None once it has been released.
    pub fn grid(&self, ctx: &FrameContext, nu: u32, nv: u32) -> Option<(Arc<Grid>, bool)> {
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        match &*slot {
            Slot::Grid(g) => return Some((g.clone(), false)),
            Slot::Released | Slot::Expansion(_) => return None,
            Slot::Empty | Slot::Shed => {}
        }
        let again = matches!(*slot, Slot::Shed);
        let Item::Surface(s) = &self.item else {
            return None;
        };
        let raster_radius = 0.5
            * ((self.rect[1] - self.rect[0]).powi(2) + (self.rect[3] - self.rect[2]).powi(2))
                .sqrt();
        let input = GridInput {
            surface: s.as_ref(),
            attrs: &self.attrs,
            xform: &self.xform,
            lights: &ctx.lights,
            key: self.id.key(),
            origin: self.id.ancestor_key(self.split_depth as usize),
            raster_radius,
            aovs: &ctx.aovs,
        };
        let (g, geo_ns, shade_ns) = make_grid(&ctx.camera, &input, nu as usize, nv as usize);
        if !g.aov_wrote.is_empty() {
            ctx.note_aovs_written(&g.aov_wrote);
        }
        let g = Arc::new(g);
        bump(&ctx.stats.geometry_ns, geo_ns);
        bump(&ctx.stats.shading_ns, shade_ns);
        if again {
            // The counts describe the frame's grids, whatever memory made them diced twice
            // (which depends on the order buckets finish in, so on the thread count).
            bump(&ctx.stats.grids_rediced, 1);
            *slot = Slot::Grid(g.clone());
            return Some((g, true));
        }
        bump(&ctx.stats.grids, 1);
        bump(&ctx.stats.grid_bytes, g.bytes() as u64);
        if g.is_moving() {
            bump(&ctx.stats.moving_grids, 1);
            bump(&ctx.stats.motion_keys, g.times.len() as u64);
            bump(&ctx.stats.motion_subkeys, g.subkeys as u64);
            if g.subkeys > 0
                && let Some(turn) = unfollowed_turn(&ctx.camera, &self.xform, s.key_times())
            {
                ctx.warn_unfollowed_turn(&self.loc, turn);
            }
        }
        bump(&ctx.stats.micropolygons, g.micropolygons() as u64);
        bump(&ctx.stats.shaded_points, ((g.nu + 1) * (g.nv + 1)) as u64);
        *slot = Slot::Grid(g.clone());
        Some((g, true))
    }

    /// Drops the grid or the expansion for good; returns what was dropped.
    pub fn release(&self) -> Released {
        self.let_go(Slot::Released)
    }

    /// Drops the grid while later buckets still need it (they dice it again); returns
    /// what was dropped.
    pub fn shed(&self) -> Released {
        self.let_go(Slot::Shed)
    }

    fn let_go(&self, then: Slot) -> Released {
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        let what = match *slot {
            Slot::Grid(_) => Released::Grid,
            Slot::Expansion(_) => Released::Expansion,
            Slot::Empty | Slot::Shed | Slot::Released => Released::Nothing,
        };
        if what != Released::Nothing {
            *slot = then;
        }
        what
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Released {
    Nothing,
    Grid,
    Expansion,
}

fn decide(n: &Node, ctx: &FrameContext) -> Action {
    let s = match &n.item {
        Item::Procedural(_) => return Action::Expand,
        Item::Surface(s) => s,
    };
    if !s.diceable() {
        return Action::Split(Dir::U);
    }
    // A piece wholly in front at one end of the shutter and wholly behind at the other
    // reaches the eye by moving, not by its extent: cutting it in parameter space cannot
    // separate it. It is diced for its look in front, and the hider skips its micropolygons
    // per sample while they are at or behind the eye.
    let temporal = n.eye && crosses_only_in_time(s.as_ref(), &n.xform, ctx);
    if n.eye && !temporal {
        if n.eye_depth as u32 >= ctx.options.eye_splits {
            return Action::Discard;
        }
        // Alternate directions so both parameters shrink, unless only the other direction
        // shows where the surface crosses the eye plane.
        let dir = if n.eye_depth.is_multiple_of(2) {
            Dir::U
        } else {
            Dir::V
        };
        let other = if dir == Dir::U { Dir::V } else { Dir::U };
        let cuts = eye_cuts(s.as_ref(), &n.xform, ctx, dir);
        if cuts == (0.5, 0.5) {
            let alt = eye_cuts(s.as_ref(), &n.xform, ctx, other);
            if alt != (0.5, 0.5) {
                return Action::EyeSplit(other, alt.0, alt.1);
            }
        }
        return Action::EyeSplit(dir, cuts.0, cuts.1);
    }
    let m = raster_lengths(
        s.as_ref(),
        &n.xform,
        &ctx.camera,
        ctx.visible_window(),
        temporal,
    );
    let (lu, lv) = (m.u, m.v);
    let side = effective_shading_rate(n.attrs.shading_rate, n.attrs.motion_factor, m.motion)
        .max(1e-6)
        .sqrt();
    let cap = 1e7;
    let nu = (lu / side).ceil().clamp(1.0, cap);
    let nv = (lv / side).ceil().clamp(1.0, cap);
    let grid_max = ctx.options.grid_size as f64;
    if nu * nv > grid_max && n.split_depth < MAX_SPLIT_DEPTH {
        // Saturated raster lengths cannot be compared (a piece reaching 1e30 units across
        // measures 1e12 both ways), and always picking one direction would keep every
        // child as large as its parent; the camera-space lengths still tell them apart.
        let u_longer = if lu >= RASTER_SATURATION && lv >= RASTER_SATURATION {
            m.cam_u >= m.cam_v
        } else {
            lu >= lv
        };
        return Action::Split(if u_longer { Dir::U } else { Dir::V });
    }
    if lu >= RASTER_SATURATION || lv >= RASTER_SATURATION {
        return Action::Unresolvable;
    }
    // Past the depth limit a piece is diced at most one grid's worth each way: it cannot
    // be resolved, and a larger grid would only cost memory.
    let per_side = grid_max.sqrt().ceil().max(1.0);
    let limit = if n.split_depth >= MAX_SPLIT_DEPTH {
        per_side
    } else {
        per_side * 4.0
    };
    // The crack guard estimates sag from three vertices along an edge, and a piece that
    // curves round keeps enough micropolygons to keep its area.
    let least = if s.curved_edges() { 2.0 } else { 1.0 };
    let (least_u, least_v) = s.least_dice();
    Action::Dice(
        nu.min(limit).max(least).max(least_u as f64) as u32,
        nv.min(limit).max(least).max(least_v as f64) as u32,
    )
}

/// Whether a moving surface whose bound over the shutter reaches the eye plane never
/// straddles the near plane where it could be seen: it lies wholly in front of it at one
/// end of the shutter and wholly behind it at the other, or, at every time key and
/// sub-key, wholly on one side or wholly outside the view (and wholly in front at one of
/// them at least). It then reaches the eye plane by moving (passing through it, or
/// sweeping round the eye under a panning camera), not by its extent, and cutting it in
/// parameter space cannot separate it. (One that straddles in view at some key is near
/// the eye, and is eye-split as usual.)
fn crosses_only_in_time(s: &dyn Surface, xform: &Chain, ctx: &FrameContext) -> bool {
    let cam = &ctx.camera;
    let times = grid_times(cam, xform, s, 1.0);
    if times.len() < 2 {
        return false;
    }
    const N: usize = 8;
    let d = s.dice(N, N);
    let keys = s.key_times();
    let win = ctx.visible_window();
    // 1 wholly in front, -1 wholly behind, 2 straddling but wholly beyond one of the planes
    // through the eye and the visible window's edges (unseen then, as beside the eye under
    // a panning camera), 0 straddling in view.
    let side = |t: f64| {
        let m = cam.object_to_camera(xform, t);
        let p = camera_points(&d, keys, &m, t);
        if p.iter().all(|c| c.z > cam.near) {
            return 1;
        }
        if p.iter().all(|c| c.z < cam.near) {
            return -1;
        }
        if cam.beyond_view_side(&p, win) { 2 } else { 0 }
    };
    // The times run from shutter open to shutter close.
    let sides: Vec<i32> = times.iter().map(|&t| side(t)).collect();
    let (open, close) = (sides[0], sides[sides.len() - 1]);
    // Through the eye plane between the ends; or never straddling in view, and wholly in
    // front at some key: diced for that look.
    open * close == -1 || (sides.iter().all(|&s| s != 0) && sides.contains(&1))
}

/// Where to cut a surface that straddles the eye plane along `dir`: measured on a test
/// grid, the cuts fence the rows that cross the near plane, so the outer pieces lie wholly
/// behind it (and are culled) or wholly in front (and project). Cutting at the crossing
/// rather than the midpoint is what lets a ground plane reach from behind the camera to
/// the horizon within a few eye splits. Falls back to the midpoint.
fn eye_cuts(s: &dyn Surface, xform: &Chain, ctx: &FrameContext, dir: Dir) -> (f64, f64) {
    // Refine the crossing band a few times inside itself, so each eye split shrinks the
    // straddling piece by far more than half.
    let (mut a, mut b) = (0.0, 1.0);
    for round in 0..3 {
        let piece = if round == 0 {
            None
        } else {
            s.sub_range(dir, a, b)
        };
        let target = piece.as_deref().unwrap_or(s);
        let Some((ca, cb)) = crossing_band(target, xform, ctx, dir) else {
            break;
        };
        let w = b - a;
        (a, b) = (a + ca * w, a + cb * w);
        if piece.is_none() && round > 0 {
            break;
        }
    }
    if a >= b || (a == 0.0 && b == 1.0) {
        (0.5, 0.5)
    } else {
        (a, b)
    }
}

/// The parameter band (within 0..1 along `dir`) outside which a test grid of `s` lies
/// wholly on one side of the near plane; None when every row crosses it.
fn crossing_band(
    s: &dyn Surface,
    xform: &Chain,
    ctx: &FrameContext,
    dir: Dir,
) -> Option<(f64, f64)> {
    const N: usize = 8;
    let d = s.dice(N, N);
    let cam = &ctx.camera;
    let w = N + 1;
    let mut zmin = [f64::INFINITY; N + 1];
    let mut zmax = [f64::NEG_INFINITY; N + 1];
    let keys = s.key_times();
    for t in grid_times(cam, xform, s, 1.0) {
        let m = cam.object_to_camera(xform, t);
        let p = d.positions_at(keys, t);
        for j in 0..=N {
            for i in 0..=N {
                let z = m.project_point3(p[j * w + i]).z;
                let k = if dir == Dir::U { i } else { j };
                zmin[k] = zmin[k].min(z);
                zmax[k] = zmax[k].max(z);
            }
        }
    }
    // -1 behind the near plane, 1 in front, 0 crossing.
    let side = |k: usize| {
        if zmax[k] < cam.near {
            -1
        } else if zmin[k] > cam.near {
            1
        } else {
            0
        }
    };
    let lo = (0..=N).find(|&k| side(k) == 0 || side(k) != side(0))?;
    let hi = (0..=N)
        .rev()
        .find(|&k| side(k) == 0 || side(k) != side(N))?;
    let a = if side(0) != 0 && lo >= 1 {
        (lo - 1) as f64 / N as f64
    } else {
        0.0
    };
    let b = if side(N) != 0 && hi < N {
        (hi + 1) as f64 / N as f64
    } else {
        1.0
    };
    (a < b && !(a == 0.0 && b == 1.0)).then_some((a, b))
}

/// GeometricApproximation "motionfactor": a grid whose vertices move `motion_px` raster
/// pixels over the shutter is shaded at `rate * max(1, motionfactor * motion_px / 16)`.
/// With the default motionfactor of 0 the rate is unchanged.
pub fn effective_shading_rate(rate: f64, motion_factor: f64, motion_px: f64) -> f64 {
    rate * (motion_factor * motion_px / 16.0).max(1.0)
}

fn make_children(n: &Node, ctx: &FrameContext) -> Vec<Arc<Node>> {
    let action = n.action(ctx);
    let mut out = Vec::new();
    match (&n.item, action) {
        (Item::Surface(s), Action::Split(_) | Action::EyeSplit(..)) => {
            let pieces = match action {
                Action::EyeSplit(dir, a, b) => {
                    bump(&ctx.stats.eye_splits, 1);
                    let cuts = [0.0, a, b, 1.0];
                    let ranged: Option<Vec<_>> = cuts
                        .windows(2)
                        .filter(|w| w[1] > w[0])
                        .map(|w| s.sub_range(dir, w[0], w[1]))
                        .collect();
                    ranged.unwrap_or_else(|| s.split(dir))
                }
                Action::Split(dir) => s.split(dir),
                _ => Vec::new(),
            };
            let eye_step = u16::from(matches!(action, Action::EyeSplit(..)));
            bump(&ctx.stats.splits, 1);
            for (i, c) in pieces.into_iter().enumerate() {
                let id = n.id.child(i as u32);
                if let Some(node) = Node::new(
                    ctx,
                    id,
                    Item::Surface(c),
                    n.attrs.clone(),
                    n.xform.clone(),
                    n.loc.clone(),
                    (n.split_depth + 1, n.eye_depth + eye_step),
                ) {
                    out.push(node);
                }
            }
        }
        (Item::Procedural(p), Action::Expand) => {
            let prims = ctx.expand(p, &n.id, n.attrs.relative_detail);
            for (i, prim) in prims.iter().enumerate() {
                if let Some(node) = Node::from_prim(ctx, n.id.child(i as u32), prim) {
                    out.push(node);
                }
            }
        }
        _ => {}
    }
    out
}
