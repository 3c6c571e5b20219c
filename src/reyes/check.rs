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

use std::collections::{BTreeMap, HashSet};
use std::sync::Arc;

use super::bound::bound_at;
use super::camera::Camera;
use super::id::Id;
use super::item::Item;
use crate::procedural::describe;
use crate::ri::{Prim, PrimKind, Procedural, Scene};
use crate::rib::{Diagnostics, Loc, Severity};

/// One child that escapes its parent's bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The child's request.
    pub child: Loc,
    /// What made it: the procedural's kind and data, and its identifier name.
    pub parent: String,
    /// Its worst time.
    pub time: f64,
    /// How far the child reaches outside the parent at that time, in camera-space units,
    /// and along which camera axis.
    pub overshoot: f64,
    pub axis: char,
    /// Every sample time at which it is outside, in order.
    pub times: Vec<f64>,
}

impl Violation {
    pub fn message(&self) -> String {
        format!(
            "child of {} escapes its bound by {:.6} camera-space units along {} at time {}",
            self.parent, self.overshoot, self.axis, self.time
        )
    }

    /// Larger overshoot first; ties by the child's location and time, so that which one
    /// is the worst does not depend on the order expansions happened in.
    fn worse_than(&self, other: &Violation) -> bool {
        let key = |v: &Violation| (v.child.file.clone(), v.child.line, v.child.col);
        match self.overshoot.total_cmp(&other.overshoot) {
            std::cmp::Ordering::Equal => {
                (key(self), self.time.to_bits()) < (key(other), other.time.to_bits())
            }
            o => o.is_gt(),
        }
    }
}

/// What checking one expansion's children found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checked {
    /// Every sample time some child was compared at, in order.
    pub times: Vec<f64>,
    /// The children that escape, in their order.
    pub violations: Vec<Violation>,
}

/// Merges sorted `more` into sorted, distinct `into`.
fn merge_times(into: &mut Vec<f64>, more: &[f64]) {
    into.extend_from_slice(more);
    into.sort_by(f64::total_cmp);
    into.dedup();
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

/// Checks `children`, just made by `parent`, against the parent's bound.
pub fn check_children(cam: &Camera, parent: &Arc<Procedural>, children: &[Prim]) -> Checked {
    let pitem = Item::Procedural(parent.clone());
    let (pattrs, pxform) = (&parent.state.attrs, &parent.state.xform);
    let mut out = Checked::default();
    for child in children {
        let citem = Item::of(child);
        let mut worst: Option<Violation> = None;
        let mut escaped = Vec::new();
        let times = sample_times(cam, parent, child);
        for &t in &times {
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
            if amount > tol {
                escaped.push(t);
                if worst.as_ref().is_none_or(|w| amount > w.overshoot) {
                    worst = Some(Violation {
                        child: child.loc.clone(),
                        parent: describe(parent),
                        time: t,
                        overshoot: amount,
                        axis,
                        times: Vec::new(),
                    });
                }
            }
        }
        merge_times(&mut out.times, &times);
        if let Some(mut w) = worst {
            w.times = escaped;
            out.violations.push(w);
        }
    }
    out
}

/// Findings gathered per procedural call site: the request that made the parents (file,
/// line and column) and what it names, over every expansion of it. A crowd's figure
/// archive that makes 2000 leaves from one line is then one line of counts.
#[derive(Debug, Default)]
pub struct BoundSites {
    sites: BTreeMap<(Arc<str>, u32, u32, String), Site>,
    /// Expansions already counted: a render may expand a procedural again after
    /// releasing it, identically, and that is not a second finding.
    seen: HashSet<Id>,
}

#[derive(Debug, Default)]
struct Site {
    loc: Option<Loc>,
    expansions: usize,
    escaping: usize,
    children: usize,
    outside: usize,
    times: Vec<f64>,
    escaped: Vec<f64>,
    worst: Option<Violation>,
}

impl BoundSites {
    /// Counts one expansion of `parent`, with what checking its `children` found; `id`
    /// names the expansion, so that counting it again does nothing.
    pub fn add(&mut self, id: Option<&Id>, parent: &Procedural, children: usize, c: &Checked) {
        if let Some(id) = id
            && !self.seen.insert(id.clone())
        {
            return;
        }
        let l = &parent.loc;
        let site = self
            .sites
            .entry((l.file.clone(), l.line, l.col, describe(parent)))
            .or_default();
        site.loc.get_or_insert_with(|| l.clone());
        site.expansions += 1;
        site.children += children;
        merge_times(&mut site.times, &c.times);
        if c.violations.is_empty() {
            return;
        }
        site.escaping += 1;
        site.outside += c.violations.len();
        for v in &c.violations {
            merge_times(&mut site.escaped, &v.times);
            if site.worst.as_ref().is_none_or(|w| v.worse_than(w)) {
                site.worst = Some(v.clone());
            }
        }
    }

    /// One diagnostic per call site with children outside, at its Procedural request, in
    /// file order: errors for `check-bounds`, warnings for `render --check-bounds`.
    pub fn report(&self, severity: Severity, diags: &mut Diagnostics) {
        for ((.., what), s) in &self.sites {
            let (Some(w), Some(loc)) = (&s.worst, &s.loc) else {
                continue;
            };
            let expansions = if s.expansions > 1 {
                format!(", in {} of {} expansions", s.escaping, s.expansions)
            } else {
                String::new()
            };
            let noun = if s.children == 1 { "child" } else { "children" };
            // Which motion sample the worst is at, so a multi-segment walk names the key
            // whose bound is too small.
            let sample = match s.times.iter().position(|&t| t == w.time) {
                Some(k) if s.times.len() > 1 => {
                    format!(", motion sample {} of {}", k + 1, s.times.len())
                }
                _ => String::new(),
            };
            let m = format!(
                "{what}{expansions}: {} of {} {noun} outside its bound at {} of {} sample times, \
                 worst by {:.6} camera-space units along {} at time {}{sample} ({})",
                s.outside,
                s.children,
                s.escaped.len(),
                s.times.len(),
                w.overshoot,
                w.axis,
                w.time,
                w.child
            );
            match severity {
                Severity::Error => diags.error(loc, m),
                Severity::Warning => diags.warning(loc, m),
            }
        }
    }
}

/// The detail check-bounds expands with: the raster area of the shutter-open bound's
/// screen rectangle, not clipped to the image (an off-screen procedural still gets its
/// size), times RelativeDetail; a bound through the eye plane gets the image area times
/// RelativeDetail.
fn unclipped_detail(cam: &Camera, p: &Procedural) -> f64 {
    let rd = p.state.attrs.relative_detail;
    let m = cam.object_to_camera(&p.state.xform, cam.shutter.0);
    let b = p.bound.open().transformed(&m);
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
/// reports the children outside their parent's bound as errors: one per call site, at the
/// Procedural request, or with `each_child` one per child, at the child's request.
pub fn check_scene(scene: &Scene, each_child: bool, diags: &mut Diagnostics) -> Summary {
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
    let mut sites = BoundSites::default();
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
        let checked = check_children(&cam, &p, &children);
        sum.violations += checked.violations.len();
        if each_child {
            for v in &checked.violations {
                diags.error(&v.child, v.message());
            }
        } else {
            // Each expansion here happens once.
            sites.add(None, &p, children.len(), &checked);
        }
        // Depth first, in file order.
        for c in children.iter().rev() {
            if let PrimKind::Procedural(pr) = &c.kind {
                todo.push(pr.clone());
            }
        }
    }
    sites.report(Severity::Error, diags);
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Aabb;
    use crate::ri::scene::{Lifetime, ProcLifetimes, SavedState};
    use crate::ri::{BoundPair, ProcKind};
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
            bound: BoundPair::new(unit(0.0), unit(10.0)),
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
        let c = check_children(&cam, &parent, &s.prims);
        let v = &c.violations;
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

    #[test]
    fn findings_are_one_line_per_call_site_and_expansion() {
        let parent = moving_parent();
        let s = world(
            "AttributeBegin\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 10 0 0\nMotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n\
             Sphere 0.5 -0.5 0.5 360\n\
             AttributeBegin\nMotionBegin [0 0.5 1]\nTranslate 0 0 0\nTranslate 5 3 0\nTranslate 10 0 0\nMotionEnd\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\n",
        );
        let cam = Camera::new(&s.options, s.camera.clone());
        let c = check_children(&cam, &parent, &s.prims);
        // Shutter open and close for all three; the third child's middle key too.
        assert_eq!(c.times, [0.0, 0.5, 1.0]);
        assert_eq!(c.violations[0].times, [1.0]);
        assert_eq!(c.violations[1].times, [0.5]);
        let mut sites = BoundSites::default();
        sites.add(Some(&Id::root(0)), &parent, s.prims.len(), &c);
        // The same expansion again (a render's regeneration) is not counted twice.
        sites.add(Some(&Id::root(0)), &parent, s.prims.len(), &c);
        let mut d = Diagnostics::new();
        sites.report(Severity::Warning, &mut d);
        assert_eq!((d.warnings, d.errors), (1, 0), "{:?}", d.items);
        let m = &d.items[0];
        assert_eq!(m.loc, parent.loc);
        assert_eq!(
            m.message,
            "DelayedReadArchive \"pair.rib\": 2 of 3 children outside its bound at 2 of 3 sample \
             times, worst by 9.500000 camera-space units along x at time 1, motion sample 3 of 3 \
             (t.rib:13:1)"
        );
        // A second expansion of the same request, with nothing outside.
        sites.add(Some(&Id::root(1)), &parent, 1, &Checked::default());
        let mut d = Diagnostics::new();
        sites.report(Severity::Error, &mut d);
        assert_eq!(d.errors, 1);
        assert!(
            d.items[0]
                .message
                .contains("\"pair.rib\", in 1 of 2 expansions: 2 of 4 children outside"),
            "{:?}",
            d.items
        );
    }
}
