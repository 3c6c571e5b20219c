//! Camera-space bounds of surfaces and procedurals, over the shutter and at one time. The
//! split tree culls and buckets with them, and `check-bounds` compares a procedural's
//! children against their parent with the same functions, so it is exactly as tight as
//! the renderer.

use std::cell::RefCell;
use std::sync::Arc;

use glam::DMat4;
use smallvec::SmallVec;

use crate::geom::{Aabb, Surface};
use crate::ri::{Attributes, Chain};

use super::camera::Camera;
use super::item::Item;
use super::times::motion_times;

/// Turning this far between bound samples lets a chord stray about 1e-3 of the radius
/// from the arc; the box is grown by that much (see `camera_bound`).
const BOUND_STEP_DEG: f64 = 5.0;

/// The times a bound is evaluated at: the motion keys and a sample every BOUND_STEP_DEG of
/// turning. Products of moving factors are not linear between keys, so every moving
/// segment is also sampled at least eight times.
fn bound_times(cam: &Camera, xform: &Chain, keys: &[f64]) -> SmallVec<[f64; 8]> {
    let mut t: SmallVec<[f64; 8]> = motion_times(cam, xform, keys, BOUND_STEP_DEG)
        .into_iter()
        .collect();
    if t.len() > 1 && (!xform.is_static() || !cam.world_to_camera.is_static()) {
        let base = t.clone();
        for w in base.windows(2) {
            for s in 1..8 {
                t.push(w[0] + (w[1] - w[0]) * s as f64 / 8.0);
            }
        }
        t.sort_by(f64::total_cmp);
    }
    t
}

/// The object-space boxes an item is bounded by and the times they hold at: a surface's
/// deformation keys, a procedural's Bound pair at shutter open and close, or one box.
pub fn object_keys(cam: &Camera, item: &Item) -> (SmallVec<[Aabb; 1]>, SmallVec<[f64; 2]>) {
    match item {
        Item::Surface(s) => (s.bounds(), s.key_times().iter().copied().collect()),
        Item::Procedural(p) if !p.bound.is_single() && cam.shutter.1 > cam.shutter.0 => (
            smallvec::smallvec![p.bound.open(), p.bound.close()],
            smallvec::smallvec![cam.shutter.0, cam.shutter.1],
        ),
        Item::Procedural(p) => (smallvec::smallvec![p.bound.open()], SmallVec::new()),
    }
}

/// The camera-space bound of an item at time `t`.
pub fn bound_at(cam: &Camera, item: &Item, attrs: &Attributes, xform: &Chain, t: f64) -> Aabb {
    let (boxes, keys) = object_keys(cam, item);
    bound_at_keys(cam, tight_of(item), attrs, xform, t, (&boxes, &keys))
}

/// The surface that may know a tighter bound of itself than its boxes (`bound_under`).
fn tight_of(item: &Item) -> Option<&dyn Surface> {
    match item {
        Item::Surface(s) => Some(&**s),
        Item::Procedural(_) => None,
    }
}

fn bound_at_keys(
    cam: &Camera,
    tight: Option<&dyn Surface>,
    attrs: &Attributes,
    xform: &Chain,
    t: f64,
    (boxes, keys): (&[Aabb], &[f64]),
) -> Aabb {
    let grow = attrs.displacement_bound.max(0.0);
    let ob = if boxes.len() > 1 && keys.len() == boxes.len() {
        let (i, u) = crate::motion::segment(keys, t);
        boxes[i].lerp(&boxes[i + 1], u)
    } else {
        boxes[0]
    };
    let m = cam.object_to_camera(xform, t);
    bound_under_matrix(tight, grow, keys.is_empty(), ob, &m)
}

/// `bound_at_keys` once the object-space box `ob` and the object-to-camera matrix `m` at
/// its time are known.
fn bound_under_matrix(
    tight: Option<&dyn Surface>,
    grow: f64,
    rigid: bool,
    ob: Aabb,
    m: &DMat4,
) -> Aabb {
    let b = ob.grown(grow).transformed(m);
    // A rigid, undisplaced shape may know a tighter bound of itself under `m`; both bound
    // it at `t`, so their intersection does. A deforming shape is bounded by lerping its
    // key boxes, which an intersection would not survive.
    if let (Some(s), true) = (tight, grow == 0.0 && rigid)
        && let Some(tight) = s.bound_under(0, m)
    {
        let both = b.intersection(&tight);
        if !both.is_empty() {
            return both;
        }
    }
    b
}

thread_local! {
    /// The camera chain, object chain and matrix of the last static bound on this thread.
    /// The camera chain is held, so its address cannot be reused while it is compared by
    /// address; the object chain is compared by value.
    static STATIC_MATRIX: RefCell<Option<(Arc<Chain>, Chain, DMat4)>> =
        const { RefCell::new(None) };
}

/// `cam.object_to_camera(xform, cam.shutter.0)` for a static camera and object, from
/// `STATIC_MATRIX` when the chains are those of the last call on this thread: a static
/// chain's matrix does not depend on the time, so the same matrix, bit for bit.
fn static_object_to_camera(cam: &Camera, xform: &Chain) -> DMat4 {
    STATIC_MATRIX.with(|cell| {
        let mut cached = cell.borrow_mut();
        if let Some((camera, object, m)) = &*cached
            && Arc::ptr_eq(camera, &cam.world_to_camera)
            && object == xform
        {
            return *m;
        }
        let m = cam.object_to_camera(xform, cam.shutter.0);
        *cached = Some((cam.world_to_camera.clone(), xform.clone(), m));
        m
    })
}

/// The camera-space bounds of an item at its motion keys only (shutter open, close and the
/// keys between; no sub-keys). For an item that moves only by translation and deformation
/// every point moves straight between them, so at any time it lies in the lerp of the two
/// around it (`Node::sweep`).
pub fn key_bounds(
    cam: &Camera,
    item: &Item,
    attrs: &Attributes,
    xform: &Chain,
) -> SmallVec<[Aabb; 2]> {
    let (boxes, keys) = object_keys(cam, item);
    motion_times(cam, xform, &keys, f64::INFINITY)
        .into_iter()
        .map(|t| bound_at_keys(cam, tight_of(item), attrs, xform, t, (&boxes, &keys)))
        .collect()
}

/// The camera-space bound of an item over the whole shutter.
pub fn camera_bound(cam: &Camera, item: &Item, attrs: &Attributes, xform: &Chain) -> Aabb {
    camera_bounds(cam, item, attrs, xform).0
}

/// The camera-space bound of an item over the whole shutter, and its bounds at each bound
/// time. Between two consecutive times the item lies in the union of their bounds, so a
/// fast pan's interval bounds come from these pairs: each says which part of the frame the
/// piece can be in then, where the whole bound covers its whole sweep.
pub fn camera_bounds(
    cam: &Camera,
    item: &Item,
    attrs: &Attributes,
    xform: &Chain,
) -> (Aabb, SmallVec<[Aabb; 8]>) {
    let (boxes, keys) = object_keys(cam, item);
    camera_bounds_of(cam, (&boxes, &keys), tight_of(item), attrs, xform)
}

/// `camera_bounds` of whatever has the object-space `boxes` at deformation `keys` (one box
/// and no keys when static), and, if `tight` is given, that surface's `bound_under`. The
/// scene builder's arrival cull asks this of a primitive's boxes before building it.
pub fn camera_bounds_of(
    cam: &Camera,
    (boxes, keys): (&[Aabb], &[f64]),
    tight: Option<&dyn Surface>,
    attrs: &Attributes,
    xform: &Chain,
) -> (Aabb, SmallVec<[Aabb; 8]>) {
    let mut at: SmallVec<[Aabb; 8]> =
        if keys.is_empty() && xform.is_static() && cam.world_to_camera.is_static() {
            // Nothing moves: one bound, at shutter open (what `bound_times` gives then),
            // under the matrix the last such bound on this thread used if the chains are
            // the same. The scene builder asks this of every polygon as it arrives, most
            // often under one transform, and the arrival cull's whole cost was once
            // mostly the matrix.
            let grow = attrs.displacement_bound.max(0.0);
            let m = static_object_to_camera(cam, xform);
            smallvec::smallvec![bound_under_matrix(tight, grow, true, boxes[0], &m)]
        } else {
            bound_times(cam, xform, keys)
                .into_iter()
                .map(|t| bound_at_keys(cam, tight, attrs, xform, t, (boxes, keys)))
                .collect()
        };
    let mut out = at.iter().fold(Aabb::EMPTY, |a, b| a.union(b));
    let straight =
        xform.moves_only_by_translation() && cam.world_to_camera.moves_only_by_translation();
    if !straight {
        // Chords between samples BOUND_STEP_DEG apart stray up to r (1 - cos 2.5 deg), about
        // 1e-3 r, inside the arc; r is at most the box's reach from the camera-space origin
        // plus its size. Paths that are straight between keys need no growth: growing a
        // box a billion units away by a millionth of its reach would bring it to the eye.
        // Every time's box takes the whole bound's growth, which holds for its chords too
        // (growing the union of two boxes is the union of the grown boxes).
        let reach = out.min.abs().max(out.max.abs()).length() + (out.max - out.min).length();
        out = out.grown(1.0e-3 * reach);
        for b in &mut at {
            *b = b.grown(1.0e-3 * reach);
        }
    }
    (out, at)
}
