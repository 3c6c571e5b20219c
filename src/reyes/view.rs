//! Whether a bound can ever be seen: the camera (with its motion), the crop window and the
//! filter's reach. It depends only on the options and the camera, both fixed at
//! WorldBegin, so the scene builder can ask it as primitives arrive (`ri::ArrivalCull`)
//! and the split tree asks the same question of every node; a primitive dropped on
//! arrival is one the tree would have culled at its root.

use std::sync::Arc;

use crate::geom::Aabb;
use crate::ri::{ArrivalCull, Attributes, Chain, Options, Prim, PrimKind};

use smallvec::SmallVec;

use super::bound::{camera_bounds, camera_bounds_of, key_bounds};
use super::camera::Camera;
use super::item::Item;

#[derive(Clone, Debug)]
pub struct View {
    pub camera: Camera,
    /// Pixels rendered: the crop window.
    pub crop: (i32, i32, i32, i32),
    /// Filter reach in pixels, as a float margin around the crop window.
    pub margin: f64,
}

/// Where a visible bound lies: what a node keeps of it.
pub struct Placement {
    /// Camera-space bound over the shutter.
    pub cam: Aabb,
    pub eye: bool,
    pub rect: [f64; 4],
    pub spans: Vec<[f64; 4]>,
    /// For a fast surface in front of the eye moving straight between its motion keys, its
    /// camera-space bounds at those keys (`Node::sweep`); empty otherwise.
    pub sweep: Box<[Aabb]>,
}

/// A surface's bounds at its motion keys are kept for sweeping (`Node::sweep`) when its
/// bound over the shutter is more than this many times the area (in camera-space x and y)
/// of its largest bound at one time: it moves further than its own size, and most buckets
/// in its rectangle never see it.
const SWEEP_FROM: f64 = 4.0;

/// How far, in pixels, a grid can reach past its piece's raster rectangle: grids overlap
/// their split siblings by half a micropolygon (see the quadrics), so a rectangle is grown
/// by a micropolygon.
pub fn grid_reach(attrs: &Attributes) -> f64 {
    attrs.shading_rate.max(1.0).sqrt()
}

impl View {
    pub fn new(o: &Options, camera: Arc<Chain>) -> View {
        let filter = o.filter.filter();
        let (x0, x1, y0, y1) = o.crop_pixels();
        View {
            camera: Camera::new(o, camera),
            crop: (x0 as i32, x1 as i32, y0 as i32, y1 as i32),
            margin: (filter.xwidth.max(filter.ywidth) * 0.5) as f64,
        }
    }

    /// Whether a raster rectangle can touch any rendered pixel's filter support.
    pub fn rect_visible(&self, r: &[f64; 4]) -> bool {
        let m = self.margin;
        let (x0, x1, y0, y1) = self.crop;
        r[1] >= x0 as f64 - m
            && r[0] <= x1 as f64 + m
            && r[3] >= y0 as f64 - m
            && r[2] <= y1 as f64 + m
    }

    /// The raster window whose pixels' filters reach the image, plus a pixel. The whole
    /// image, not the crop window: dice rates measured on it must not depend on the crop.
    pub fn visible_window(&self) -> [f64; 4] {
        let m = self.margin + 1.0;
        let (x0, x1, y0, y1) = (0, self.camera.xres as i32, 0, self.camera.yres as i32);
        [x0 as f64 - m, x1 as f64 + m, y0 as f64 - m, y1 as f64 + m]
    }

    /// Where `item` lies over the shutter, or None when no time of it can be seen: its
    /// bound (grown by the displacement bound, at every time, with the camera's motion;
    /// `reyes::bound`) is empty or not finite, beyond a clipping plane, wholly beside the
    /// view, or off the crop window and its filter apron.
    pub fn place(&self, item: &Item, attrs: &Attributes, xform: &Chain) -> Option<Placement> {
        let (cam, bounds_at) = camera_bounds(&self.camera, item, attrs, xform);
        // Between motion keys a surface moving only by translation (and deformation) has
        // every point on a straight path, in the lerp of its bounds: what the sweep needs. A
        // procedural's Bound pair only says its path holds the geometry at some time, and
        // turning paths leave their chords.
        let straight = matches!(item, Item::Surface(_))
            && xform.moves_only_by_translation()
            && self.camera.world_to_camera.moves_only_by_translation();
        // Whether it moves further than its own size, judged in camera space's x and y,
        // which is cheap: the projection is only worth making for what passes.
        let fast = straight && bounds_at.len() > 1 && {
            let area = |b: &Aabb| (b.max.x - b.min.x) * (b.max.y - b.min.y);
            let largest = bounds_at.iter().map(area).fold(0.0, f64::max);
            area(&cam) > SWEEP_FROM * largest
        };
        let mut placed = self.placed((cam, bounds_at), attrs)?;
        if fast && !placed.eye {
            placed.sweep = key_bounds(&self.camera, item, attrs, xform)
                .into_iter()
                .collect();
        }
        Some(placed)
    }

    /// `place` for a bound given as object-space boxes at deformation keys (see
    /// `bound::camera_bounds_of`), with no tighter bound of its own.
    pub fn place_boxes(
        &self,
        boxes: &[Aabb],
        keys: &[f64],
        attrs: &Attributes,
        xform: &Chain,
    ) -> Option<Placement> {
        let bounds = camera_bounds_of(&self.camera, (boxes, keys), None, attrs, xform);
        self.placed(bounds, attrs)
    }

    fn placed(
        &self,
        (cam, bounds_at): (Aabb, SmallVec<[Aabb; 8]>),
        attrs: &Attributes,
    ) -> Option<Placement> {
        if cam.is_empty() || !cam.min.is_finite() || !cam.max.is_finite() {
            return None;
        }
        let c = &self.camera;
        if cam.max.z < c.near || cam.min.z > c.far {
            return None;
        }
        let eye = c.crosses_eye(&cam);
        // A bound through the eye plane has no raster rectangle, but it may still lie
        // wholly beside the view (geometry far off to one side, stretched in depth).
        if eye && c.beyond_view_side(&cam.corners(), self.visible_window()) {
            return None;
        }
        let raster = |b: &Aabb, eye: bool| {
            if eye {
                let m = 1.0;
                [-m, c.xres as f64 + m, -m, c.yres as f64 + m]
            } else {
                let r = c.raster_rect(b);
                let g = grid_reach(attrs);
                [r[0] - g, r[1] + g, r[2] - g, r[3] + g]
            }
        };
        let rect = raster(&cam, eye);
        if !eye && !self.rect_visible(&rect) {
            return None;
        }
        // Only a bound through the eye plane is worth dividing: one in front has a raster
        // rectangle that its intervals' rectangles would only refine a little.
        let mut spans = Vec::new();
        if eye && bounds_at.len() > 1 {
            let win = self.visible_window();
            for b in bounds_at.windows(2).map(|w| w[0].union(&w[1])) {
                let through = c.crosses_eye(&b);
                let unseen = (through && c.beyond_view_side(&b.corners(), win))
                    || b.min.z > c.far
                    || b.max.z < c.near;
                if !unseen {
                    spans.push(raster(&b, through));
                }
            }
            if spans.is_empty() {
                // Behind the eye or beside the view throughout.
                return None;
            }
        }
        Some(Placement {
            cam,
            eye,
            rect,
            spans,
            sweep: Box::default(),
        })
    }
}

/// Drops surfaces as they arrive when no time of them can be seen. Procedurals are kept:
/// they are small, they count as created and freed, and `check-bounds` expands them all.
impl ArrivalCull for View {
    fn never_seen(&self, prim: &Prim) -> bool {
        match &prim.kind {
            PrimKind::Surface(s) => {
                let item = Item::Surface(s.clone());
                self.place(&item, &prim.attrs, &prim.xform).is_none()
            }
            PrimKind::Procedural(_) => false,
        }
    }

    fn never_seen_boxes(
        &self,
        boxes: &[Aabb],
        keys: &[f64],
        attrs: &Attributes,
        xform: &Chain,
    ) -> bool {
        self.place_boxes(boxes, keys, attrs, xform).is_none()
    }
}

/// The renderer's arrival cull for a world (`ri::Context::set_arrival_cull`).
pub fn arrival_cull(o: &Options, camera: &Arc<Chain>) -> Box<dyn ArrivalCull> {
    Box::new(View::new(o, camera.clone()))
}
