//! Bound checking: does every child a procedural makes lie inside the procedural's bound,
//! at every motion sample time of the child? RenderMan renders such children with
//! dropouts and says nothing; `streak check-bounds` (every procedural, on screen or not)
//! and `streak render --check-bounds` (the ones a render expands) say where.
//!
//! Both sides are the renderer's own camera-space bounds (`reyes::bound::bound_at`): the
//! parent's box (its Bound pair interpolated at the time) mapped through its transform,
//! and the child's tightest bound: whole quadrics by their exact extent under the map, so
//! a rotated sphere inside its parent's box passes; other surfaces by their object box
//! mapped through their transform, so a mesh rotated within its parent can report the
//! corners of its own box.

use std::sync::Arc;

use super::bound::bound_at;
use super::camera::Camera;
use super::node::Item;
use crate::procedural::describe;
use crate::ri::{Prim, PrimKind, Procedural, Scene};
use crate::rib::{Diagnostics, Loc};

/// One child that escapes its parent's bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The child's request.
    pub child: Loc,
    /// What made it: the procedural's kind and data, and its identifier name.
    pub parent: String,
    pub time: f64,
    /// How far the child reaches outside the parent, in camera-space units, and along
    /// which camera axis.
    pub overshoot: f64,
    pub axis: char,
}

impl Violation {
    pub fn message(&self) -> String {
        format!(
            "child of {} escapes its bound by {:.6} camera-space units along {} at time {}",
            self.parent, self.overshoot, self.axis, self.time
        )
    }
}

/// The times to compare at, within the shutter: the child's motion sample times (its
/// transform's keys, which include the parent's, and its own deformation keys) and, when
/// the parent has a Bound pair, shutter close, since its box moves even if the child does
/// not; each clamped into the shutter, and shutter open.
fn sample_times(cam: &Camera, parent: &Procedural, prim: &Prim) -> Vec<f64> {
    let (s0, s1) = cam.shutter;
    let mut t: Vec<f64> = vec![s0];
    t.extend(prim.xform.key_times());
    match &prim.kind {
        PrimKind::Surface(s) => t.extend_from_slice(s.key_times()),
        PrimKind::Procedural(p) if !p.bound.is_single() => t.push(s1),
        PrimKind::Procedural(_) => {}
    }
    if !parent.bound.is_single() {
        t.push(s1);
    }
    for x in &mut t {
        *x = x.clamp(s0, s1.max(s0));
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

fn item_of(prim: &Prim) -> Item {
    match &prim.kind {
        PrimKind::Surface(s) => Item::Surface(s.clone()),
        PrimKind::Procedural(p) => Item::Procedural(p.clone()),
    }
}

/// Checks `children`, just made by `parent`, against the parent's bound.
pub fn check_children(cam: &Camera, parent: &Arc<Procedural>, children: &[Prim]) -> Vec<Violation> {
    let pitem = Item::Procedural(parent.clone());
    let (pattrs, pxform) = (&parent.state.attrs, &parent.state.xform);
    let mut out = Vec::new();
    for child in children {
        let citem = item_of(child);
        let mut worst: Option<Violation> = None;
        for t in sample_times(cam, parent, child) {
            let pb = bound_at(cam, &pitem, pattrs, pxform, t);
            let cb = bound_at(cam, &citem, &child.attrs, &child.xform, t);
            if cb.is_empty() || pb.is_empty() {
                continue;
            }
            // Rounding in the two mappings is not an escape.
            let reach =
                pb.min.abs().max(pb.max.abs()).max_element() + (pb.max - pb.min).max_element();
            let tol = 1e-9 * reach + 1e-300;
            let over = (pb.min - cb.min).max(cb.max - pb.max);
            let (axis, amount) = [('x', over.x), ('y', over.y), ('z', over.z)]
                .into_iter()
                .fold(
                    ('x', f64::NEG_INFINITY),
                    |a, b| if b.1 > a.1 { b } else { a },
                );
            if amount > tol && worst.as_ref().is_none_or(|w| amount > w.overshoot) {
                worst = Some(Violation {
                    child: child.loc.clone(),
                    parent: describe(parent),
                    time: t,
                    overshoot: amount,
                    axis,
                });
            }
        }
        out.extend(worst);
    }
    out
}

/// The detail check-bounds expands with: the raster area of the shutter-open bound's
/// screen rectangle, not clipped to the image (an off-screen procedural still gets its
/// size), times RelativeDetail; a bound through the eye plane gets the image area times
/// RelativeDetail.
fn unclipped_detail(cam: &Camera, p: &Procedural) -> f64 {
    let rd = p.state.attrs.relative_detail;
    let m = cam.object_to_camera(&p.state.xform, cam.shutter.0);
    let b = p.bound.open.transformed(&m);
    if cam.crosses_eye(&b) {
        return cam.xres as f64 * cam.yres as f64 * rd;
    }
    let r = cam.raster_rect(&b);
    let area = (r[1] - r[0]).max(0.0) * (r[3] - r[2]).max(0.0);
    if area.is_finite() { area * rd } else { 0.0 }
}

/// What checking a scene found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub expanded: usize,
    pub children: usize,
    pub violations: usize,
}

/// Expands every procedural of `scene`, recursively, whether or not it is on screen, and
/// reports every child outside its parent's bound as an error at the child's request.
pub fn check_scene(scene: &Scene, diags: &mut Diagnostics) -> Summary {
    let cam = Camera::new(&scene.options, scene.camera.clone());
    let mut todo: Vec<Arc<Procedural>> = scene
        .prims
        .iter()
        .filter_map(|p| match &p.kind {
            PrimKind::Procedural(pr) => Some(pr.clone()),
            PrimKind::Surface(_) => None,
        })
        .collect();
    todo.reverse();
    let mut sum = Summary::default();
    while let Some(p) = todo.pop() {
        let detail = unclipped_detail(&cam, &p);
        let children = crate::procedural::expand(
            &p,
            detail,
            &scene.options,
            scene.camera.clone(),
            &scene.shared,
            diags,
        );
        sum.expanded += 1;
        sum.children += children.len();
        for v in check_children(&cam, &p, &children) {
            sum.violations += 1;
            diags.error(&v.child, v.message());
        }
        // Depth first, in file order.
        for c in children.iter().rev() {
            if let PrimKind::Procedural(pr) = &c.kind {
                todo.push(pr.clone());
            }
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Aabb;
    use crate::ri::{BoundPair, Lifetime, ProcKind, ProcLifetimes, SavedState};
    use glam::DVec3;

    /// The camera and primitives of a small world.
    fn world(body: &str) -> Scene {
        let src = format!(
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nShutter 0 1\nTranslate 0 0 20\nWorldBegin\n{body}WorldEnd\n"
        );
        let mut got = None;
        {
            let mut ctx = crate::ri::Context::new(Box::new(|s, _| got = Some(s)));
            let mut d = Diagnostics::new();
            crate::rib::parse(src.as_bytes(), "t.rib", &mut ctx, &mut d);
            assert_eq!(d.errors, 0);
        }
        got.expect("a frame")
    }

    /// A parent whose Bound pair moves the unit box from x = 0 at shutter open to x = 10
    /// at shutter close.
    fn moving_parent() -> Arc<Procedural> {
        let unit = |x: f64| {
            Aabb::new(
                DVec3::new(x - 1.0, -1.0, -1.0),
                DVec3::new(x + 1.0, 1.0, 1.0),
            )
        };
        Arc::new(Procedural {
            kind: ProcKind::DelayedReadArchive {
                filename: "pair.rib".into(),
            },
            bound: BoundPair {
                open: unit(0.0),
                close: unit(10.0),
            },
            state: SavedState {
                attrs: Default::default(),
                xform: Default::default(),
                decls: Default::default(),
                base_dir: None,
                depth: 0,
            },
            loc: Loc::new("t.rib".into(), 1, 1),
            lifetime: Lifetime::new(&Arc::new(ProcLifetimes::default())),
            blind: None,
        })
    }

    #[test]
    fn children_are_compared_with_the_interpolated_bound_pair() {
        let parent = moving_parent();
        // Follows the pair; stays at the open box; follows it but its middle key strays.
        let s = world(
            "AttributeBegin\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 10 0 0\nMotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n\
             Sphere 0.5 -0.5 0.5 360\n\
             AttributeBegin\nMotionBegin [0 0.5 1]\nTranslate 0 0 0\nTranslate 5 3 0\nTranslate 10 0 0\nMotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n",
        );
        let cam = Camera::new(&s.options, s.camera.clone());
        let v = check_children(&cam, &parent, &s.prims);
        assert_eq!(v.len(), 2, "{v:?}");
        // At time 1 the close box starts at x = 9; the static sphere reaches down to -0.5.
        assert_eq!(v[0].child.line, 13);
        assert!(
            (v[0].time - 1.0).abs() < 1e-12 && (v[0].overshoot - 9.5).abs() < 1e-9,
            "{v:?}"
        );
        // The middle key is 3 + 0.5 - 1 = 2.5 above the box at time 0.5.
        assert_eq!(v[1].child.line, 20);
        assert!(
            (v[1].time - 0.5).abs() < 1e-12 && (v[1].overshoot - 2.5).abs() < 1e-9,
            "{v:?}"
        );
        assert_eq!(v[1].axis, 'y');
    }
}
