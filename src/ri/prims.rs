//! Builds geometry from primitive requests: quadrics, Polygon and PointsPolygons, with
//! their primitive variables checked against the counts each class requires. A list of
//! requests of one kind is a deformation-motion block (one request per key).

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};
use smallvec::SmallVec;

use super::attributes::{Attributes, TextureCoords};
use super::binds::Binds;
use super::patches;
use super::primvars::{Counts, Vars, check_counts, finish_mesh, floats, not_a, same_topology};
use crate::geom::polygon::{self, Corner};
use crate::geom::quadric::{Quadric, Shape};
use crate::geom::{Aabb, CornerVars, Surface};
use crate::rib::{Diagnostics, Kind, Request, Type, Typed};

fn shape_of(req: &Request) -> Result<Shape, String> {
    // A sweep beyond a full turn covers nothing more; clamping keeps split pieces shrinking.
    let sweep = |deg: f64| deg.clamp(-360.0, 360.0);
    Ok(match req.typed() {
        Typed::Sphere {
            dims: &[r, zmin, zmax, thetamax],
        } => Shape::Sphere {
            r,
            zmin,
            zmax,
            thetamax: sweep(thetamax),
        },
        Typed::Cylinder {
            dims: &[r, zmin, zmax, thetamax],
        } => Shape::Cylinder {
            r,
            zmin,
            zmax,
            thetamax: sweep(thetamax),
        },
        Typed::Cone {
            dims: &[h, r, thetamax],
        } => Shape::Cone {
            h,
            r,
            thetamax: sweep(thetamax),
        },
        Typed::Disk {
            dims: &[h, r, thetamax],
        } => Shape::Disk {
            h,
            r,
            thetamax: sweep(thetamax),
        },
        Typed::Paraboloid {
            dims: &[rmax, zmin, zmax, thetamax],
        } => Shape::Paraboloid {
            rmax,
            zmin,
            zmax,
            thetamax: sweep(thetamax),
        },
        Typed::Hyperboloid {
            dims: &[x1, y1, z1, x2, y2, z2, thetamax],
        } => Shape::Hyperboloid {
            p1: DVec3::new(x1, y1, z1),
            p2: DVec3::new(x2, y2, z2),
            thetamax: sweep(thetamax),
        },
        Typed::Torus {
            dims: &[rmaj, rmin, phimin, phimax, thetamax],
        } => Shape::Torus {
            rmaj,
            rmin,
            phimin,
            phimax: phimax.clamp(phimin - 360.0, phimin + 360.0),
            thetamax: sweep(thetamax),
        },
        _ => return Err(format!("{} is not a quadric", req.kind.name())),
    })
}

pub fn is_geometry(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Sphere
            | Kind::Cylinder
            | Kind::Cone
            | Kind::Disk
            | Kind::Paraboloid
            | Kind::Hyperboloid
            | Kind::Torus
            | Kind::Polygon
            | Kind::PointsPolygons
            | Kind::GeneralPolygon
            | Kind::PointsGeneralPolygons
            | Kind::Patch
            | Kind::PatchMesh
            | Kind::NuPatch
    )
}

/// The arrival cull, asked of a surface before it is built: whether a surface whose
/// `bounds` and `key_times` would be these boxes and times can never be seen
/// (`ArrivalCull::never_seen_boxes` under the primitive's attributes and transform).
pub type CullBoxes<'a> = &'a dyn Fn(&[Aabb], &[f64]) -> bool;

/// What building a primitive gave.
pub enum Built {
    Surface(Arc<dyn Surface>),
    /// Checked but not built: `CullBoxes` said its bound can never be seen.
    NeverSeen,
    /// A mesh of no faces (`RiPointsPolygons(0, ...)`, which plugins write for a piece
    /// with nothing to show): valid, and nothing to draw.
    Empty,
}

/// Builds one surface from one request per deformation key (one request when static).
/// Polygons, whose bound is known from their positions alone, are put to `cull` (when
/// given) once every check that reports bad input has passed, and are built only if it
/// keeps them: building the pieces and ear clipping is most of their cost.
pub fn build(
    keys: &[Request],
    times: &[f64],
    attrs: &Attributes,
    cull: Option<CullBoxes>,
    diags: &mut Diagnostics,
) -> Result<Built, String> {
    let first = &keys[0];
    let times: SmallVec<[f64; 2]> = if keys.len() > 1 {
        times.iter().copied().collect()
    } else {
        SmallVec::new()
    };
    let b = &Binds::new(first, attrs, diags);
    let surface = match first.kind {
        Kind::Polygon => return polygon(keys, times, cull, b, diags),
        Kind::PointsPolygons => return points_polygons(keys, times, cull, b, diags),
        Kind::GeneralPolygon => return general_polygon(keys, times, cull, b, diags),
        Kind::PointsGeneralPolygons => {
            return points_general_polygons(keys, times, cull, b, diags);
        }
        Kind::Patch => patches::patch(keys, times, attrs, b, diags),
        Kind::PatchMesh => patches::patch_mesh(keys, times, attrs, b, diags),
        Kind::NuPatch => patches::nu_patch(keys, times, attrs, b, diags),
        _ => quadric(keys, times, attrs.texture_coords, b, diags),
    };
    surface.map(Built::Surface)
}

/// The boxes a polygon mesh's `bounds` will be: for each key, the box of the positions
/// its faces use. Every vertex of a face lies on one of the face's pieces (ear clipping
/// and hole bridging keep them all), and a piece's bound is the box of its corners, so
/// the mesh's bound is exactly this; the arrival cull gets the answer it would give the
/// built mesh. (Only which zero a box corner holds may differ, +0 or -0, with the order
/// of the min and max; the cull compares and adds, to which the two are alike.)
fn used_boxes(pos: &[Vec<DVec3>], used: &[i32]) -> SmallVec<[Aabb; 1]> {
    pos.iter()
        .map(|key| {
            let mut b = Aabb::EMPTY;
            for &v in used {
                b.add(key[v as usize]);
            }
            b
        })
        .collect()
}

/// Whether `cull` drops a polygon mesh with these positions and key times.
fn never_seen(cull: Option<CullBoxes>, pos: &[Vec<DVec3>], used: &[i32], times: &[f64]) -> bool {
    cull.is_some_and(|cull| cull(&used_boxes(pos, used), times))
}

/// As `never_seen`, for a polygon that uses every position.
fn never_seen_all(cull: Option<CullBoxes>, pos: &[Vec<DVec3>], times: &[f64]) -> bool {
    cull.is_some_and(|cull| {
        let boxes: SmallVec<[Aabb; 1]> = pos.iter().map(Aabb::from_points).collect();
        cull(&boxes, times)
    })
}

fn quadric(
    keys: &[Request],
    times: SmallVec<[f64; 2]>,
    tc: Option<TextureCoords>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Arc<dyn Surface>, String> {
    let first = &keys[0];
    let c = Counts {
        uniform: 1,
        varying: 4,
        vertex: 4,
        facevarying: 4,
    };
    check_counts(first, c, binds, diags)?;
    let shapes: SmallVec<[Shape; 1]> = keys.iter().map(shape_of).collect::<Result<_, _>>()?;
    let vars = Vars::new(&first.params, binds)?;
    let corner = |i: usize| vars.corner(0, i, i);
    let cs = [corner(0), corner(1), corner(2), corner(3)];
    let cv = CornerVars {
        cs: vars
            .cs
            .as_ref()
            .map(|_| cs.clone().map(|c| c.cs.unwrap_or(Vec3::ONE))),
        os: vars
            .os
            .as_ref()
            .map(|_| cs.clone().map(|c| c.os.unwrap_or(Vec3::ONE))),
        st: if vars.st.is_some() || vars.s.is_some() || vars.t.is_some() {
            cs.clone().map(|c| c.st.unwrap_or(Vec2::ZERO))
        } else {
            tc.map_or(CornerVars::default().st, |tc| tc.0)
        },
        n: None,
        user: vars.user_corners([(0, 0, 0), (0, 1, 1), (0, 2, 2), (0, 3, 3)], false),
        uv: Default::default(),
    };
    // Collapse identical keys: a still motion block is a static primitive.
    if shapes.iter().all(|s| *s == shapes[0]) {
        return Ok(Arc::new(Quadric::new(shapes[0], cv)));
    }
    Ok(Arc::new(Quadric::with_motion(shapes, times, cv)))
}

/// Positions of a request: P, or Pw divided by w.
fn positions(req: &Request) -> Result<Vec<DVec3>, String> {
    if let Some(p) = req.params.get("P") {
        let v = floats(p, &[Type::Point])?;
        return Ok(v
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect());
    }
    if let Some(p) = req.params.get("Pw") {
        let v = floats(p, &[Type::HPoint])?;
        return Ok(v
            .chunks_exact(4)
            .map(|c| {
                let w = if c[3] != 0.0 { c[3] } else { 1.0 };
                DVec3::new(c[0] / w, c[1] / w, c[2] / w)
            })
            .collect());
    }
    Err("needs a \"P\" or \"Pw\" parameter".into())
}

fn key_positions(keys: &[Request]) -> Result<Vec<Vec<DVec3>>, String> {
    let mut all = Vec::with_capacity(keys.len());
    for k in keys {
        all.push(positions(k)?);
    }
    if all.iter().any(|p| p.len() != all[0].len()) {
        return Err("motion keys have different numbers of vertices".into());
    }
    Ok(all)
}

fn static_if_same(pos: &mut Vec<Vec<DVec3>>, times: &mut SmallVec<[f64; 2]>) {
    if pos.iter().all(|p| *p == pos[0]) {
        pos.truncate(1);
        times.clear();
    }
}

/// The positions of a single polygon (Polygon, GeneralPolygon) at every key, and its
/// variables, with the class counts checked for its vertices.
fn polygon_positions<'a>(
    keys: &'a [Request],
    times: &mut SmallVec<[f64; 2]>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<(Vec<Vec<DVec3>>, Vars<'a>), String> {
    let mut pos = key_positions(keys)?;
    let n = pos[0].len();
    check_counts(
        &keys[0],
        Counts {
            uniform: 1,
            varying: n,
            vertex: n,
            facevarying: n,
        },
        binds,
        diags,
    )?;
    static_if_same(&mut pos, times);
    let vars = Vars::new(&keys[0].params, binds)?;
    Ok((pos, vars))
}

/// The corners of a single polygon from its positions and variables.
fn polygon_corners(pos: &[Vec<DVec3>], vars: &Vars) -> Vec<Corner> {
    (0..pos[0].len())
        .map(|i| {
            let mut c = vars.corner(0, i, i);
            c.pos = pos.iter().map(|k| k[i]).collect();
            c
        })
        .collect()
}

fn polygon(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    cull: Option<CullBoxes>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Built, String> {
    let (pos, vars) = polygon_positions(keys, &mut times, binds, diags)?;
    if pos[0].len() < 3 {
        return Err(format!(
            "a polygon needs at least 3 vertices, not {}",
            pos[0].len()
        ));
    }
    if never_seen_all(cull, &pos, &times) {
        return Ok(Built::NeverSeen);
    }
    let corners = polygon_corners(&pos, &vars);
    let pieces = polygon::pieces(&corners, &times);
    finish_mesh(pieces, times).map(Built::Surface)
}

fn points_polygons(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    cull: Option<CullBoxes>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Built, String> {
    same_topology(keys)?;
    let first = &keys[0];
    let Typed::PointsPolygons { nverts, verts } = first.typed() else {
        return Err(not_a(first, Kind::PointsPolygons));
    };
    let pos = indexed_positions(keys, nverts, verts, nverts.len(), &mut times, binds, diags)?;
    let vars = Vars::new(&first.params, binds)?;
    if nverts.is_empty() {
        return Ok(Built::Empty);
    }
    if never_seen(cull, &pos, verts, &times) {
        return Ok(Built::NeverSeen);
    }
    let mut pieces = Vec::new();
    let mut fv = 0;
    for (f, &n) in nverts.iter().enumerate() {
        let corners: Vec<Corner> = (0..n as usize)
            .map(|k| {
                let vi = verts[fv + k] as usize;
                let mut c = vars.corner(f, vi, fv + k);
                c.pos = pos.iter().map(|p| p[vi]).collect();
                c
            })
            .collect();
        fv += n as usize;
        pieces.extend(polygon::pieces(&corners, &times));
    }
    finish_mesh(pieces, times).map(Built::Surface)
}

/// Checks an indexed mesh: `nverts` loops of at least 3 vertices adding up to `verts`,
/// indices inside P, and every variable's count for `faces` faces. Returns the positions of
/// each motion key (one key when they are all the same).
fn indexed_positions(
    keys: &[Request],
    nverts: &[i32],
    verts: &[i32],
    faces: usize,
    times: &mut SmallVec<[f64; 2]>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Vec<Vec<DVec3>>, String> {
    if nverts.iter().any(|&n| n < 3) {
        return Err("every polygon needs at least 3 vertices".into());
    }
    let total: usize = nverts.iter().map(|&n| n as usize).sum();
    if total != verts.len() {
        return Err(format!(
            "nvertices adds up to {total} but there are {} vertex indices",
            verts.len()
        ));
    }
    if verts.iter().any(|&v| v < 0) {
        return Err("negative vertex index".into());
    }
    let nv = verts.iter().map(|&v| v as usize + 1).max().unwrap_or(0);
    let mut pos = key_positions(keys)?;
    if pos[0].len() < nv {
        return Err(format!(
            "vertex index {} is out of range ({} positions)",
            nv - 1,
            pos[0].len()
        ));
    }
    let c = Counts {
        uniform: faces,
        varying: pos[0].len(),
        vertex: pos[0].len(),
        facevarying: total,
    };
    check_counts(&keys[0], c, binds, diags)?;
    static_if_same(&mut pos, times);
    Ok(pos)
}

fn general_polygon(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    cull: Option<CullBoxes>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Built, String> {
    same_topology(keys)?;
    let Typed::GeneralPolygon { nverts: nloops } = keys[0].typed() else {
        return Err(not_a(&keys[0], Kind::GeneralPolygon));
    };
    if nloops.is_empty() || nloops.iter().any(|&n| n < 3) {
        return Err("every loop needs at least 3 vertices".into());
    }
    let (pos, vars) = polygon_positions(keys, &mut times, binds, diags)?;
    let total: usize = nloops.iter().map(|&k| k as usize).sum();
    if total != pos[0].len() {
        return Err(format!(
            "the loops have {total} vertices but P has {}",
            pos[0].len()
        ));
    }
    if never_seen_all(cull, &pos, &times) {
        return Ok(Built::NeverSeen);
    }
    let corners = polygon_corners(&pos, &vars);
    let mut loops = Vec::new();
    let mut start = 0;
    for &k in nloops {
        loops.push((start..start + k as usize).collect::<Vec<_>>());
        start += k as usize;
    }
    let pieces = polygon::pieces_with_holes(&corners, &loops, &times);
    finish_mesh(pieces, times).map(Built::Surface)
}

fn points_general_polygons(
    keys: &[Request],
    mut times: SmallVec<[f64; 2]>,
    cull: Option<CullBoxes>,
    binds: &Binds,
    diags: &mut Diagnostics,
) -> Result<Built, String> {
    same_topology(keys)?;
    let first = &keys[0];
    let Typed::PointsGeneralPolygons {
        nloops,
        nverts,
        verts,
    } = first.typed()
    else {
        return Err(not_a(first, Kind::PointsGeneralPolygons));
    };
    let loops_total: i64 = nloops.iter().map(|&n| n as i64).sum();
    if nloops.iter().any(|&n| n < 1) || loops_total != nverts.len() as i64 {
        return Err(format!(
            "nloops adds up to {loops_total} but there are {} loops",
            nverts.len()
        ));
    }
    let pos = indexed_positions(keys, nverts, verts, nloops.len(), &mut times, binds, diags)?;
    let vars = Vars::new(&first.params, binds)?;
    if nloops.is_empty() {
        return Ok(Built::Empty);
    }
    if never_seen(cull, &pos, verts, &times) {
        return Ok(Built::NeverSeen);
    }
    let mut pieces = Vec::new();
    let (mut loop_i, mut fv) = (0usize, 0usize);
    for (f, &nl) in nloops.iter().enumerate() {
        // This face's corners, and its loops as indices into them.
        let mut corners = Vec::new();
        let mut loops = Vec::new();
        for &n in &nverts[loop_i..loop_i + nl as usize] {
            let mut lp = Vec::new();
            for k in 0..n as usize {
                let vi = verts[fv + k] as usize;
                let mut c = vars.corner(f, vi, fv + k);
                c.pos = pos.iter().map(|p| p[vi]).collect();
                lp.push(corners.len());
                corners.push(c);
            }
            fv += n as usize;
            loops.push(lp);
        }
        loop_i += nl as usize;
        pieces.extend(polygon::pieces_with_holes(&corners, &loops, &times));
    }
    finish_mesh(pieces, times).map(Built::Surface)
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use super::*;

    /// The requests of `rib`, which must parse cleanly.
    fn requests(rib: &str) -> Vec<Request> {
        let (reqs, d) = crate::rib::record(rib.as_bytes(), "t.rib");
        assert_eq!(d.errors, 0, "{:?}", d.items);
        reqs
    }

    /// Builds `keys` twice: without a cull, and with one that records what it is asked and
    /// keeps everything. The boxes and times it was asked must be the built surface's.
    fn asked_is_built(keys: &[Request], times: &[f64]) {
        let attrs = Attributes::default();
        let mut d = Diagnostics::new();
        let Ok(Built::Surface(s)) = build(keys, times, &attrs, None, &mut d) else {
            panic!("{} builds", keys[0].kind.name());
        };
        let asked = RefCell::new(None);
        let record = |b: &[Aabb], t: &[f64]| {
            *asked.borrow_mut() = Some((b.to_vec(), t.to_vec()));
            false
        };
        let Ok(Built::Surface(again)) = build(keys, times, &attrs, Some(&record), &mut d) else {
            panic!("a cull that keeps everything keeps it");
        };
        let (boxes, keyed) = asked.into_inner().expect("the cull was asked");
        assert_eq!(boxes, s.bounds().to_vec(), "{:?}", keys[0]);
        assert_eq!(keyed, s.key_times(), "{:?}", keys[0]);
        assert_eq!(again.bounds(), s.bounds());
        // And a cull that drops it gets it dropped.
        let drop = |_: &[Aabb], _: &[f64]| true;
        assert!(matches!(
            build(keys, times, &attrs, Some(&drop), &mut d),
            Ok(Built::NeverSeen)
        ));
    }

    /// A small deterministic generator of coordinates in [-10, 10), in steps of 1/8.
    fn coords(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed | 1;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 160) as f64 / 8.0 - 10.0
        }
    }

    fn points(next: &mut impl FnMut() -> f64, n: usize) -> String {
        (0..3 * n)
            .map(|_| next().to_string())
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Convex, concave, non-planar and degenerate faces, positions that no face uses,
    /// holes, and two-key motion (moving, and still, which collapses to one key): the
    /// bound the cull is asked about is the built mesh's, box for box.
    #[test]
    fn the_bound_asked_before_building_is_the_built_bound() {
        for seed in 1..200u64 {
            let mut next = coords(seed);
            let mut pts = |n| points(&mut next, n);
            let (p8, q8, p5, p4) = (pts(8), pts(8), pts(5), pts(4));
            // Faces of 3 to 5 vertices over the first 6 of 8 positions.
            let pp =
                |p: &str| format!("PointsPolygons [3 4 5] [0 1 2 2 3 4 5 5 0 3 1 4] \"P\" [{p}]\n");
            let pgp = |p: &str| {
                format!("PointsGeneralPolygons [2 1] [4 3 3] [0 1 2 3 4 5 6 2 6 7] \"P\" [{p}]\n")
            };
            for rib in [
                format!("Polygon \"P\" [{p5}]\n"),
                format!("Polygon \"P\" [{p4}]\n"),
                format!("Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0] \"Cs\" [{p4}]\n"),
                format!("GeneralPolygon [4 4] \"P\" [{p8}]\n"),
                pp(&p8),
                pgp(&p8),
            ] {
                asked_is_built(&requests(&rib), &[]);
            }
            for (a, b) in [(pp(&p8), pp(&q8)), (pp(&p8), pp(&p8)), (pgp(&p8), pgp(&q8))] {
                asked_is_built(&requests(&format!("{a}{b}")), &[0.0, 1.0]);
            }
        }
    }
}
