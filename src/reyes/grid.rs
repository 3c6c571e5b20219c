//! Shaded grids: a diced surface moved into camera space at each of its time keys, shaded
//! once at shutter open, with per-micropolygon colour and facing.

use glam::{DMat3, DMat4, DVec3, Vec2, Vec3};
use smallvec::SmallVec;
use std::sync::Arc;

use crate::geom::{Diced, Surface};
use crate::ri::{Attributes, Chain, Handedness, Light};

use super::aov::AovSet;
use super::camera::Camera;
use super::raster_rect::RasterRect;
use super::shade::{AovPoints, ShadeInput, Shaded, aov_values, shade};
use super::times::{grid_times, motion_times};

pub(super) mod lean_boxes;
pub(super) mod swept_sides;
pub use lean_boxes::LeanBoxes;
use lean_boxes::lean_boxes;

/// A grid ready for the hider.
#[derive(Debug)]
pub struct Grid {
    pub nu: usize,
    pub nv: usize,
    /// Tie-break key of the grid (from its node's ID).
    pub key: u64,
    /// Key of the primitive this grid's piece was split from: split siblings overlap a
    /// little against cracks, and a transparent surface must not count the overlap twice.
    pub surface: u64,
    /// Absolute times of the position keys; empty when the grid does not move.
    pub times: SmallVec<[f32; 4]>,
    /// How many of those keys are sub-keys added for turning motion.
    pub subkeys: usize,
    /// Camera-space vertex positions, one list per time key.
    pub pos: SmallVec<[Vec<Vec3>; 1]>,
    /// Projected vertices (raster x, y, camera z) of a static grid; empty when moving.
    pub raster: Vec<[f32; 3]>,
    /// Per micropolygon: premultiplied colour and opacity.
    pub color: Vec<[f32; 3]>,
    pub opacity: Vec<[f32; 3]>,
    /// Per micropolygon: false when backface culling or a trim curve removes it; empty
    /// when none is removed.
    pub visible: Vec<bool>,
    /// For a two-sided grid, the sign that a micropolygon's raster cross product
    /// `((b - a) + (d - c)) x ((c - a) + (d - b))` has, times this, when it faces away from
    /// the eye (positive then; at the first key for a moving grid); zero for one-sided
    /// grids. The hider checks such micropolygons against the depths already in front
    /// before sampling them: on a closed surface they are hidden.
    pub away_sign: f32,
    /// Per micropolygon of a moving grid: its raster box over the whole shutter (the box
    /// of its corners at every key, since paths are straight between keys and project to
    /// straight segments), or an infinite box when a corner reaches the eye plane. Lets
    /// each bucket skip the micropolygons that never come near it. Empty when `lean`
    /// stands for it (`Grid::shutter_box`).
    pub motion_box: Vec<RasterRect>,
    /// Per key segment of a moving grid: the raster box of every vertex at the segment's
    /// two keys (infinite when one reaches the eye plane there, empty when all are behind
    /// the eye at both). Under long multi-key motion a bucket meets a grid in a few of its
    /// segments, and the hider does the per-key work of only those.
    pub segment_box: Vec<RasterRect>,
    /// Per micropolygon of a grid with two keys the lean moving path can take: its grown
    /// raster boxes at the keys and its facing (`grid::lean_boxes`); empty for other grids.
    pub lean: LeanBoxes,
    /// Per micropolygon of a moving two-sided grid: a depth that every point of it stays
    /// beyond throughout the shutter (its nearest corner over the keys, less the slack of
    /// the hider's depths), for skipping it where every sample it could reach holds a
    /// nearer opaque point; empty for other grids.
    pub hidden_depth: Vec<f32>,
    pub matte: bool,
    /// Every micropolygon is fully opaque and not matte: the hider's plain nearest-point
    /// path serves the whole grid.
    pub solid: bool,
    /// Per micropolygon, in a frame with arbitrary outputs: the mean of its corners'
    /// output variables (`AovSet::width` scalars each, micropolygon after micropolygon),
    /// premultiplied as the shader left them, like `color`; None in other frames.
    pub aov: Option<Arc<[f32]>>,
    /// Which of the frame's output variables this grid's shading wrote; empty without
    /// outputs.
    pub aov_wrote: Vec<bool>,
}

impl Grid {
    pub fn micropolygons(&self) -> usize {
        self.nu * self.nv
    }
    pub fn is_moving(&self) -> bool {
        !self.times.is_empty()
    }
    /// Micropolygon `m`'s raster box over the shutter (`motion_box`), None for a grid that
    /// does not move.
    #[inline]
    pub fn shutter_box(&self, m: usize) -> Option<RasterRect> {
        match self.motion_box.get(m) {
            Some(b) => Some(*b),
            None => self.lean.shutter_box(m),
        }
    }
    /// Whether micropolygon `m` can meet raster region `region` at some time in the
    /// shutter: its shutter box meets it, and (where the grid keeps them) its swept sides
    /// do too. True for a still grid.
    #[inline]
    pub fn may_meet(&self, m: usize, region: &RasterRect) -> bool {
        self.shutter_box(m).is_none_or(|b| b.meets(region))
            && self.lean.sides.get(m).is_none_or(|s| s.meets(region))
    }
    /// Bytes held, for the memory report.
    pub fn bytes(&self) -> usize {
        self.pos.iter().map(|p| p.len() * 12).sum::<usize>()
            + self.raster.len() * 12
            + self.color.len() * 25
            + self.motion_box.len() * 16
            + self.segment_box.len() * 16
            + self.hidden_depth.len() * 4
            + self.visible.len()
            + self.lean.bytes()
            + self.aov.as_ref().map_or(0, |a| a.len() * 4)
    }
}

/// The vertex indices of micropolygon (i, j) in a grid `w` vertices wide, in the order
/// (u0 v0, u1 v0, u0 v1, u1 v1).
#[inline]
pub fn corners(w: usize, i: usize, j: usize) -> [usize; 4] {
    [
        j * w + i,
        j * w + i + 1,
        (j + 1) * w + i,
        (j + 1) * w + i + 1,
    ]
}

pub struct GridInput<'a> {
    pub surface: &'a dyn Surface,
    pub attrs: &'a Attributes,
    pub xform: &'a Chain,
    pub lights: &'a [Light],
    pub key: u64,
    /// Key of the primitive the piece was split from (see `Grid::surface`).
    pub origin: u64,
    /// Half the diagonal of the node's raster rectangle, for choosing sub-keys.
    pub raster_radius: f64,
    /// The frame's arbitrary output variables (usually none).
    pub aovs: &'a AovSet,
}

/// Dices, moves and shades. Also returns the nanoseconds spent on geometry and shading.
pub fn make_grid(cam: &Camera, g: &GridInput, nu: usize, nv: usize) -> (Grid, u64, u64) {
    let t0 = std::time::Instant::now();
    let diced = g.surface.dice(nu, nv);
    let (nu, nv) = (diced.nu, diced.nv);
    let times = grid_times(cam, g.xform, g.surface, g.raster_radius);
    let subkeys =
        times.len() - motion_times(cam, g.xform, g.surface.key_times(), f64::INFINITY).len();
    let (mut pos, m_open) = camera_positions(cam, g, &diced, &times);
    let normals = NormalMap::new(m_open, g.attrs.orientation);
    let t1 = std::time::Instant::now();
    let n_at = |v: usize| diced.n.get(v).map_or(Vec3::ZERO, |&n| normals.apply(n));
    let shaded_n = super::shade::displace(cam, g.attrs, g.xform, &diced, &mut pos, &n_at);
    let shaded = shade_vertices(cam, g, &diced, &pos[0], &normals, shaded_n.as_ref());
    let (color, opacity) = micropolygon_means(&shaded.ci, &shaded.oi, nu, nv);
    let aov = (!g.aovs.is_empty())
        .then(|| Arc::from(micropolygon_aov_means(&shaded.aov, g.aovs.width, nu, nv)));
    let moving = times.len() > 1;
    let (visible, away_sign) = visibility(cam, g.attrs, &pos, &diced.kept, (nu, nv));
    let raster = if moving {
        Vec::new()
    } else {
        static_raster(cam, &pos[0])
    };
    let hidden_depth = if moving && g.attrs.sides == 2 {
        hidden_depths(&pos, nu, nv)
    } else {
        Vec::new()
    };
    let solid = !g.attrs.matte && opacity.iter().flatten().all(|&o| o >= 1.0);
    let times: SmallVec<[f32; 4]> = if moving {
        times.iter().map(|&t| t as f32).collect()
    } else {
        SmallVec::new()
    };
    let (lean, motion_box, segment_box) = motion_tables(cam, &pos, &times, (nu, nv), away_sign);
    let grid = Grid {
        nu,
        nv,
        key: g.key,
        surface: g.origin,
        subkeys,
        times,
        pos,
        raster,
        color,
        opacity,
        visible,
        away_sign,
        motion_box,
        segment_box,
        hidden_depth,
        lean,
        matte: g.attrs.matte,
        solid,
        aov,
        aov_wrote: shaded.wrote,
    };
    let t2 = std::time::Instant::now();
    (
        grid,
        (t1 - t0).as_nanos() as u64,
        (t2 - t1).as_nanos() as u64,
    )
}

/// The diced vertices in camera space at each of `times`, curved grids' boundaries widened
/// against cracks, and the object-to-camera matrix at the first time.
fn camera_positions(
    cam: &Camera,
    g: &GridInput,
    diced: &Diced,
    times: &[f64],
) -> (SmallVec<[Vec<Vec3>; 1]>, DMat4) {
    let key_times = g.surface.key_times();
    let mut pos: SmallVec<[Vec<Vec3>; 1]> = SmallVec::new();
    let mut m_open = DMat4::IDENTITY;
    for (k, &t) in times.iter().enumerate() {
        let m = cam.object_to_camera(g.xform, t);
        if k == 0 {
            m_open = m;
        }
        let p = diced.positions_at(key_times, t);
        let mut key: Vec<Vec3> = p.iter().map(|q| m.project_point3(*q).as_vec3()).collect();
        if g.surface.curved_edges() {
            super::crack::widen_boundary(&mut key, diced.nu, diced.nv);
        }
        pos.push(key);
    }
    (pos, m_open)
}

/// Object normals to camera space: the inverse transpose of the object-to-camera matrix,
/// on the side the orientation attribute and the transform's handedness choose.
struct NormalMap {
    m: DMat3,
    sign: f64,
}

impl NormalMap {
    fn new(object_to_camera: DMat4, orientation: Handedness) -> Self {
        let mirrored = object_to_camera.determinant() < 0.0;
        let flip = mirrored != (orientation == Handedness::Right);
        NormalMap {
            m: DMat3::from_mat4(object_to_camera).inverse().transpose(),
            sign: if flip { -1.0 } else { 1.0 },
        }
    }

    /// The unit camera-space normal (zero for a zero normal).
    fn apply(&self, n: DVec3) -> Vec3 {
        (self.m * n * self.sign).as_vec3().normalize_or_zero()
    }
}

/// Colour and opacity of each vertex, shaded at its shutter-open position `p0`.
fn shade_vertices(
    cam: &Camera,
    g: &GridInput,
    diced: &Diced,
    p0: &[Vec3],
    normals: &NormalMap,
    displaced: Option<&super::shade::Displaced>,
) -> Shaded {
    let lights: Vec<&Light> = g
        .attrs
        .lights
        .iter()
        .filter_map(|&i| g.lights.get(i as usize))
        .collect();
    let n_at = |v: usize| match displaced {
        Some(d) => d.normals[v],
        None => diced.n.get(v).map_or(Vec3::ZERO, |&n| normals.apply(n)),
    };
    let sl = super::shade::shade_grid_sl(
        cam, g.attrs, g.xform, &lights, diced, p0, &n_at, displaced, g.aovs,
    );
    if let Some(shaded) = sl {
        return shaded;
    }
    let mut ci = Vec::with_capacity(p0.len());
    let mut oi = Vec::with_capacity(p0.len());
    let uses_st = g.attrs.surface.uses_st();
    for (v, &p) in p0.iter().enumerate() {
        let n = n_at(v);
        let i = if cam.perspective {
            p.normalize_or_zero()
        } else {
            Vec3::Z
        };
        let input = ShadeInput {
            p,
            n,
            i,
            cs: diced.cs.as_ref().map_or(g.attrs.color, |c| c[v]),
            os: diced.os.as_ref().map_or(g.attrs.opacity, |c| c[v]),
            st: if uses_st { diced.st_at(v) } else { Vec2::ZERO },
        };
        let (c, o) = if diced.user.is_empty() {
            shade(&g.attrs.surface, &lights, &input)
        } else {
            // Shader parameters given per vertex override the shader's own.
            let mut s = (*g.attrs.surface).clone();
            for group in &diced.user {
                let d = group.layout.dim;
                let vals = &group.vals[v * d..(v + 1) * d];
                for var in &group.layout.vars {
                    s.set_param(&var.name, &vals[var.at..var.at + var.size]);
                }
            }
            shade(&s, &lights, &input)
        };
        ci.push(c);
        oi.push(o);
    }
    if g.aovs.is_empty() {
        return Shaded {
            ci,
            oi,
            aov: Vec::new(),
            wrote: Vec::new(),
        };
    }
    builtin_aovs(cam, g, diced, p0, &n_at, (ci, oi))
}

/// A built-in surface's shading with the frame's output variables: it has no output
/// parameters, so its outputs are Ci, Oi and the globals. Kept out of the per-vertex
/// loop of `shade_vertices`, which frames without outputs run.
#[cold]
#[inline(never)]
fn builtin_aovs(
    cam: &Camera,
    g: &GridInput,
    diced: &Diced,
    p0: &[Vec3],
    n_at: &dyn Fn(usize) -> Vec3,
    (ci, oi): (Vec<Vec3>, Vec<Vec3>),
) -> Shaded {
    let pts = AovPoints {
        cam,
        attrs: g.attrs,
        diced,
        p0,
        n_at,
    };
    let (aov, wrote) = aov_values(g.aovs, &pts, (&ci, &oi), |_| None);
    Shaded { ci, oi, aov, wrote }
}

/// Each micropolygon's output variables, `width` scalars a vertex in `vals`: the mean of
/// its four corners', summed in the order `micropolygon_means` sums the colour (so that
/// an output of `Ci` is the colour to the bit).
#[cold]
#[inline(never)]
fn micropolygon_aov_means(vals: &[f32], width: usize, nu: usize, nv: usize) -> Vec<f32> {
    let w = nu + 1;
    let mut out = Vec::with_capacity(nu * nv * width);
    for j in 0..nv {
        for i in 0..nu {
            let idx = corners(w, i, j);
            for c in 0..width {
                let sum = idx.iter().fold(0.0f32, |s, &k| s + vals[k * width + c]);
                out.push(sum * 0.25);
            }
        }
    }
    out
}

/// Each micropolygon's colour and opacity: the mean of its four corners'.
fn micropolygon_means(
    ci: &[Vec3],
    oi: &[Vec3],
    nu: usize,
    nv: usize,
) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let w = nu + 1;
    let mut color = Vec::with_capacity(nu * nv);
    let mut opacity = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            let idx = corners(w, i, j);
            let c = idx.iter().map(|&k| ci[k]).sum::<Vec3>() * 0.25;
            let o = idx.iter().map(|&k| oi[k]).sum::<Vec3>() * 0.25;
            color.push(c.to_array());
            opacity.push(o.to_array());
        }
    }
    (color, opacity)
}

/// Which micropolygons can be seen (`Grid::visible`) and the two-sided grid's away sign
/// (`Grid::away_sign`): a one-sided grid hides those facing away, a two-sided one keeps all
/// and checks the ones facing away against the depths in front; trim curves hide theirs.
fn visibility(
    cam: &Camera,
    attrs: &Attributes,
    pos: &[Vec<Vec3>],
    kept: &[bool],
    (nu, nv): (usize, usize),
) -> (Vec<bool>, f32) {
    let (visible, away_sign) = if attrs.sides == 2 {
        // `facing` tests o (du x dv) . view < 0 in camera space. Projection maps the
        // tangents' cross product dotted with the view direction to the raster cross
        // product, times the sign of the raster scales (x right, y down).
        let o = orientation_sign(attrs.orientation);
        let raster = (cam.ax * cam.ay).signum() as f32;
        (Vec::new(), o * raster)
    } else {
        (facing(cam, pos, nu, nv, attrs.orientation), 0.0)
    };
    // Micropolygons that trim curves cut away are hidden as backfaces are.
    let visible = match (kept.is_empty(), visible.is_empty()) {
        (true, _) => visible,
        (false, true) => kept.to_vec(),
        (false, false) => visible.iter().zip(kept).map(|(a, b)| *a && *b).collect(),
    };
    (visible, away_sign)
}

/// A still grid's projected vertices (`Grid::raster`), or none when a vertex is at or
/// behind the eye, where projection is undefined: the moving path takes such a grid.
fn static_raster(cam: &Camera, p0: &[Vec3]) -> Vec<[f32; 3]> {
    if p0
        .iter()
        .any(|p| cam.perspective && (p.z as f64) <= cam.eye_eps)
    {
        Vec::new()
    } else {
        p0.iter().map(|p| cam.project(*p)).collect()
    }
}

/// A grid's tables for the moving hider: lean boxes for the two-key grids the lean path
/// takes, and otherwise each micropolygon's box over the shutter and each key segment's
/// box. All empty for a still grid.
fn motion_tables(
    cam: &Camera,
    pos: &[Vec<Vec3>],
    times: &[f32],
    (nu, nv): (usize, usize),
    away_sign: f32,
) -> (LeanBoxes, Vec<RasterRect>, Vec<RasterRect>) {
    let lean = lean_boxes(
        cam,
        (pos, times),
        (nu, nv),
        |quad| corner_motion_box(cam, pos, quad),
        away_sign,
    );
    // The lean boxes stand for the motion boxes, and their union for the one segment's
    // box: each lean micropolygon is sampled only inside its boxes, and each other one
    // inside its motion box, which its pair holds.
    let (motion_box, segment_box) = if !lean.boxes.is_empty() {
        (Vec::new(), vec![lean.grid_box()])
    } else if times.len() > 1 {
        motion_boxes(cam, pos, nu, nv)
    } else {
        (Vec::new(), Vec::new())
    };
    (lean, motion_box, segment_box)
}

/// The side `facing` takes the plain cross product of camera tangents to: Orientation
/// picks it.
fn orientation_sign(orientation: Handedness) -> f32 {
    if orientation == Handedness::Right {
        -1.0
    } else {
        1.0
    }
}

/// Which micropolygons face the eye at some time key: backface culling of one-sided
/// surfaces keeps those (a moving grid can turn towards the camera mid-shutter).
fn facing(
    cam: &Camera,
    pos: &[Vec<Vec3>],
    nu: usize,
    nv: usize,
    orientation: Handedness,
) -> Vec<bool> {
    let w = nu + 1;
    // The lh-rule normal in camera space is the plain cross product of camera tangents;
    // Orientation picks its side (the transform's handedness is already in the tangents).
    let o = orientation_sign(orientation);
    let mut vis = vec![false; nu * nv];
    for p in pos {
        for j in 0..nv {
            for i in 0..nu {
                let a = p[j * w + i];
                let du = p[j * w + i + 1] - a + (p[(j + 1) * w + i + 1] - p[(j + 1) * w + i]);
                let dv = p[(j + 1) * w + i] - a + (p[(j + 1) * w + i + 1] - p[j * w + i + 1]);
                let ng = du.cross(dv) * o;
                let view = if cam.perspective {
                    a + p[(j + 1) * w + i + 1]
                } else {
                    Vec3::Z
                };
                if ng.dot(view) < 0.0 {
                    vis[j * nu + i] = true;
                }
            }
        }
    }
    vis
}

/// `Grid::hidden_depth`: each micropolygon's nearest corner depth over the keys (a point
/// of it is a convex combination of its corners, whose paths are straight between keys),
/// less the slack the hider's hit depths carry (`hider::edges`: a thousandth of the
/// farthest corner's); NaN, which never culls, when that is not finite.
fn hidden_depths(pos: &[Vec<Vec3>], nu: usize, nv: usize) -> Vec<f32> {
    let w = nu + 1;
    // Plain comparisons, single instructions where `f32::min` is several. They pass over
    // a NaN depth as `min` does, and the ranges are never NaN.
    let (lower, higher) = (
        |b: f32, r: f32| if r < b { r } else { b },
        |b: f32, r: f32| if r > b { r } else { b },
    );
    let range: Vec<(f32, f32)> = (0..pos[0].len())
        .map(|v| {
            pos.iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), key| {
                    (lower(lo, key[v].z), higher(hi, key[v].z))
                })
        })
        .collect();
    let mut out = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            let (near, far) = corners(w, i, j)
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &k| {
                    (lower(lo, range[k].0), higher(hi, range[k].1))
                });
            let z = near - 1e-3 * far.abs().max(1e-6);
            out.push(if z.is_finite() { z } else { f32::NAN });
        }
    }
    out
}

/// Vertex `v`'s raster box over the keys `pos`, or None if it reaches the eye plane at
/// one: a motion box's piece.
#[inline]
fn vertex_motion_box(cam: &Camera, pos: &[Vec<Vec3>], v: usize) -> Option<RasterRect> {
    let mut b = RasterRect::EMPTY;
    for key in pos {
        let p = key[v];
        if cam.perspective && (p.z as f64) <= cam.eye_eps {
            return None;
        }
        b = grow_to_point(b, cam.project(p));
    }
    Some(b)
}

/// Box `b` grown to hold projected point `r`. As `RasterRect::union` does, it keeps the
/// box when a coordinate is NaN (a NaN vertex), so the boxes themselves are never NaN.
#[inline]
fn grow_to_point(b: RasterRect, r: [f32; 3]) -> RasterRect {
    b.union(RasterRect::at_point(r[0], r[1]))
}

/// A micropolygon's `Grid::motion_box` from its corners' boxes over the keys (None for
/// one that reaches the eye plane): their union, with a hair of slack for the hider's
/// f32 projection, or `RasterRect::EVERYWHERE`.
fn quad_motion_box(corner_boxes: [Option<RasterRect>; 4]) -> RasterRect {
    let mut b = RasterRect::EMPTY;
    for c in corner_boxes {
        match c {
            Some(v) => b = b.union(v),
            None => return RasterRect::EVERYWHERE,
        }
    }
    b.grown(1e-3 * b.longer_side().max(1.0))
}

/// Micropolygon `quad`'s `Grid::motion_box`, its corners projected here: for the few
/// micropolygons of a two-key grid that the lean path refuses.
pub fn corner_motion_box(cam: &Camera, pos: &[Vec<Vec3>], quad: [usize; 4]) -> RasterRect {
    quad_motion_box(quad.map(|v| vertex_motion_box(cam, pos, v)))
}

/// Each micropolygon's raster box over all keys (`Grid::motion_box`) and the grid's box
/// over each key segment (`Grid::segment_box`).
fn motion_boxes(
    cam: &Camera,
    pos: &[Vec<Vec3>],
    nu: usize,
    nv: usize,
) -> (Vec<RasterRect>, Vec<RasterRect>) {
    let w = nu + 1;
    // Per vertex: its box over the keys, or None if it reaches the eye plane.
    let per_vertex: Vec<Option<RasterRect>> = (0..pos[0].len())
        .map(|v| vertex_motion_box(cam, pos, v))
        .collect();
    // Per key: the box of every vertex there, or None if one reaches the eye plane. (Most
    // two-key grids take `lean_boxes` instead; the ones here have keys too close for f32.)
    let key_box: Vec<Option<RasterRect>> = pos
        .iter()
        .map(|key| {
            key.iter().try_fold(RasterRect::EMPTY, |acc, &p| {
                let in_front = !cam.perspective || (p.z as f64) > cam.eye_eps;
                in_front.then(|| grow_to_point(acc, cam.project(p)))
            })
        })
        .collect();
    // A key at which every vertex is behind the eye: depth is linear between keys, so a
    // segment with such keys at both ends is out of sight throughout (a panning or dollying
    // camera can leave a grid behind it for part of the shutter). A two-key grid behind
    // the eye at both keys is culled before it is diced.
    let behind: Vec<bool> = if pos.len() == 2 || !cam.perspective {
        vec![false; pos.len()]
    } else {
        pos.iter()
            .map(|key| key.iter().all(|p| (p.z as f64) <= cam.eye_eps))
            .collect()
    };
    let segment_box = key_box
        .windows(2)
        .zip(behind.windows(2))
        .map(|(k, hidden)| match (k[0], k[1]) {
            _ if hidden[0] && hidden[1] => RasterRect::EMPTY,
            (Some(a), Some(b)) => {
                let u = a.union(b);
                u.grown(1e-3 * u.longer_side().max(1.0))
            }
            _ => RasterRect::EVERYWHERE,
        })
        .collect();
    let mut out = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            out.push(quad_motion_box(corners(w, i, j).map(|c| per_vertex[c])));
        }
    }
    (out, segment_box)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::DVec3;
    use smallvec::smallvec;

    use super::*;
    use crate::geom::patch::Bilinear;
    use crate::geom::vars::CornerVars;
    use crate::motion::Motion;
    use crate::ri::transform::Op;
    use crate::ri::{Options, Projection, SurfaceShader};

    fn camera(shutter: (f64, f64)) -> Camera {
        let opts = Options {
            xres: 64,
            yres: 64,
            projection: Projection::Perspective { fov: 40.0 },
            shutter,
            ..Options::default()
        };
        Camera::new(&opts, Arc::new(Chain::identity()))
    }

    /// A square two units wide at depth 5, facing the eye, its corners in u-then-v order.
    fn square() -> Bilinear {
        let quad = [
            DVec3::new(-1.0, -1.0, 5.0),
            DVec3::new(1.0, -1.0, 5.0),
            DVec3::new(-1.0, 1.0, 5.0),
            DVec3::new(1.0, 1.0, 5.0),
        ];
        Bilinear::new(smallvec![quad], smallvec![], CornerVars::default())
    }

    /// `square()`'s corners in camera space under an identity camera.
    fn square_points() -> Vec<Vec3> {
        vec![
            Vec3::new(-1.0, -1.0, 5.0),
            Vec3::new(1.0, -1.0, 5.0),
            Vec3::new(-1.0, 1.0, 5.0),
            Vec3::new(1.0, 1.0, 5.0),
        ]
    }

    fn sliding(dx: f64) -> Chain {
        let mut xform = Chain::identity();
        xform.push(Motion::from_keys(
            &[0.0, 1.0],
            vec![
                Op::Translate(DVec3::ZERO),
                Op::Translate(DVec3::new(dx, 0.0, 0.0)),
            ],
        ));
        xform
    }

    fn input<'a>(s: &'a Bilinear, attrs: &'a Attributes, xform: &'a Chain) -> GridInput<'a> {
        GridInput {
            surface: s,
            attrs,
            xform,
            lights: &[],
            key: 1,
            origin: 1,
            raster_radius: 8.0,
            aovs: &crate::reyes::aov::NO_AOVS,
        }
    }

    #[test]
    fn camera_positions_follow_the_transform_at_each_time() {
        let (cam, s, attrs, xform) = (
            camera((0.0, 1.0)),
            square(),
            Attributes::default(),
            sliding(0.5),
        );
        let diced = s.dice(2, 2);
        let (pos, m_open) =
            camera_positions(&cam, &input(&s, &attrs, &xform), &diced, &[0.0, 0.5, 1.0]);
        assert_eq!(pos.len(), 3);
        assert!(m_open.abs_diff_eq(DMat4::IDENTITY, 1e-12));
        for (k, dx) in [0.0f32, 0.25, 0.5].into_iter().enumerate() {
            for (v, p) in pos[k].iter().enumerate() {
                let (i, j) = ((v % 3) as f32, (v / 3) as f32);
                let want = Vec3::new(i - 1.0 + dx, j - 1.0, 5.0);
                assert!(
                    p.abs_diff_eq(want, 1e-6),
                    "key {k} vertex {v}: {p} against {want}"
                );
            }
        }
    }

    #[test]
    fn normals_stay_perpendicular_and_take_the_chosen_side() {
        // A stretch: the inverse transpose keeps a normal perpendicular to the tangents.
        let stretch = DMat4::from_scale(DVec3::new(2.0, 1.0, 1.0));
        let n = NormalMap::new(stretch, Handedness::Left).apply(DVec3::new(1.0, 1.0, 0.0));
        let tangent = stretch
            .transform_vector3(DVec3::new(1.0, -1.0, 0.0))
            .as_vec3();
        assert!(n.dot(tangent).abs() < 1e-6 && (n.length() - 1.0).abs() < 1e-6);
        let z = DVec3::Z;
        let id = DMat4::IDENTITY;
        assert_eq!(NormalMap::new(id, Handedness::Left).apply(z), Vec3::Z);
        assert_eq!(NormalMap::new(id, Handedness::Right).apply(z), -Vec3::Z);
        // A mirroring transform turns the side over, and so does a second turn.
        let mirror = DMat4::from_scale(DVec3::new(1.0, 1.0, -1.0));
        assert_eq!(NormalMap::new(mirror, Handedness::Left).apply(z), Vec3::Z);
        assert_eq!(NormalMap::new(mirror, Handedness::Right).apply(z), -Vec3::Z);
        assert_eq!(
            NormalMap::new(id, Handedness::Left).apply(DVec3::ZERO),
            Vec3::ZERO
        );
    }

    #[test]
    fn constant_shading_gives_each_vertex_the_colour() {
        let (cam, s) = (camera((0.0, 0.0)), square());
        let mut attrs = Attributes::default();
        attrs.color = Vec3::new(0.2, 0.4, 0.6);
        attrs.opacity = Vec3::new(0.5, 0.5, 0.5);
        attrs.surface = Arc::new(SurfaceShader::Constant);
        let xform = Chain::identity();
        let diced = s.dice(1, 1);
        let g = input(&s, &attrs, &xform);
        let (pos, m) = camera_positions(&cam, &g, &diced, &[0.0]);
        let Shaded { ci, oi, .. } = shade_vertices(
            &cam,
            &g,
            &diced,
            &pos[0],
            &NormalMap::new(m, attrs.orientation),
            None,
        );
        assert_eq!(ci.len(), 4);
        for (c, o) in ci.iter().zip(&oi) {
            // Premultiplied by the opacity.
            assert!(c.abs_diff_eq(Vec3::new(0.1, 0.2, 0.3), 1e-6), "{c}");
            assert_eq!(*o, Vec3::splat(0.5));
        }
    }

    #[test]
    fn a_micropolygon_takes_the_mean_of_its_corners() {
        // A 2 x 1 grid: vertices 0 1 2 on the first row, 3 4 5 on the second.
        let ci: Vec<Vec3> = (0..6).map(|v| Vec3::splat(v as f32)).collect();
        let oi: Vec<Vec3> = (0..6)
            .map(|v| Vec3::new(1.0, v as f32 * 2.0, 0.0))
            .collect();
        let (c, o) = micropolygon_means(&ci, &oi, 2, 1);
        assert_eq!(c, vec![[2.0; 3], [3.0; 3]]);
        assert_eq!(o, vec![[1.0, 4.0, 0.0], [1.0, 6.0, 0.0]]);
        // An output carried beside them (here Oi then Ci, six scalars a vertex) takes the
        // same means.
        let vals: Vec<f32> = (0..6)
            .flat_map(|v| [oi[v], ci[v]])
            .flat_map(|x| x.to_array())
            .collect();
        let m = micropolygon_aov_means(&vals, 6, 2, 1);
        assert_eq!(m, [o[0], c[0], o[1], c[1]].concat());
    }

    #[test]
    fn one_sided_grids_hide_what_faces_away_and_trims_hide_theirs() {
        let cam = camera((0.0, 0.0));
        // The same square, its rows in both orders: one faces the eye, one away.
        let front = square_points();
        let back = vec![front[2], front[3], front[0], front[1]];
        let mut one_sided = Attributes::default();
        one_sided.sides = 1;
        let (vf, sf) = visibility(&cam, &one_sided, std::slice::from_ref(&front), &[], (1, 1));
        let (vb, _) = visibility(&cam, &one_sided, &[back], &[], (1, 1));
        assert_eq!(sf, 0.0);
        assert_ne!(vf, vb, "the two orders face opposite ways");
        // The trim mask hides what it cuts away, facing or not.
        let (vt, _) = visibility(
            &cam,
            &one_sided,
            std::slice::from_ref(&front),
            &[false],
            (1, 1),
        );
        assert_eq!(vt, vec![false]);
        // Two-sided (RISpec's default): nothing hidden, and a sign for the hider's check
        // of the far side.
        let two_sided = Attributes::default();
        assert_eq!(two_sided.sides, 2);
        let (v2, s2) = visibility(&cam, &two_sided, std::slice::from_ref(&front), &[], (1, 1));
        assert!(v2.is_empty() && s2.abs() == 1.0);
        let (v3, _) = visibility(&cam, &two_sided, &[front], &[true], (1, 1));
        assert_eq!(v3, vec![true]);
    }

    #[test]
    fn a_still_grid_is_projected_unless_a_vertex_reaches_the_eye() {
        let cam = camera((0.0, 0.0));
        let p = vec![Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 0.5, 2.0)];
        let r = static_raster(&cam, &p);
        assert_eq!(r, vec![cam.project(p[0]), cam.project(p[1])]);
        // The centre of the view lands at the centre of the 64 x 64 image.
        assert!((r[0][0] - 32.0).abs() < 1e-4 && (r[0][1] - 32.0).abs() < 1e-4);
        assert!(static_raster(&cam, &[p[0], Vec3::new(0.0, 0.0, 0.0)]).is_empty());
        assert!(static_raster(&cam, &[p[0], Vec3::new(0.0, 0.0, -1.0)]).is_empty());
    }

    #[test]
    fn motion_tables_box_the_whole_slide_and_nothing_for_a_still_grid() {
        let cam = camera((0.0, 1.0));
        let still = square_points();
        let (lean, mb, sb) = motion_tables(&cam, std::slice::from_ref(&still), &[], (1, 1), 0.0);
        assert!(lean.boxes.is_empty() && mb.is_empty() && sb.is_empty());
        let moved: Vec<Vec3> = still
            .iter()
            .map(|&p| p + Vec3::new(0.5, 0.0, 0.0))
            .collect();
        let pos = [still, moved];
        let (lean, mb, sb) = motion_tables(&cam, &pos, &[0.0, 1.0], (1, 1), 0.0);
        // A straight two-key slide takes the lean path: its boxes stand for the others.
        assert!(!lean.boxes.is_empty() && mb.is_empty());
        assert_eq!(sb.len(), 1);
        let b = sb[0];
        for p in pos.iter().flatten() {
            let r = cam.project(*p);
            assert!(
                r[0] >= b.x0 && r[0] <= b.x1 && r[1] >= b.y0 && r[1] <= b.y1,
                "{r:?} {b:?}"
            );
        }
        let mbox = lean.shutter_box(0).expect("moving");
        assert!(mbox.x0 <= b.x0 + 1e-3 && mbox.x1 >= b.x1 - 1e-3);
    }
}
