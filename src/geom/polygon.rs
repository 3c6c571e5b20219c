//! Polygons (convex or concave) become bilinear pieces: a convex planar quad stays one
//! piece, anything else is ear-clipped into triangles, each a patch with a collapsed edge.

use std::sync::Arc;

use glam::{DVec2, DVec3, Vec2, Vec3};
use smallvec::SmallVec;

use super::patch::{Bilinear, Quad};
use super::{CornerVars, Surface};

/// One polygon vertex: its position at each deformation key and its interpolated variables.
#[derive(Clone, Debug, Default)]
pub struct Corner {
    pub pos: SmallVec<[DVec3; 1]>,
    pub cs: Option<Vec3>,
    pub os: Option<Vec3>,
    pub st: Option<Vec2>,
    pub n: Option<DVec3>,
}

/// Newell normal of a polygon loop.
pub fn loop_normal(pts: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

/// Drops the normal's dominant axis, mirrored so the loop keeps its winding in 2D.
fn project(pts: &[DVec3], n: DVec3) -> Vec<DVec2> {
    let a = n.abs();
    pts.iter()
        .map(|p| {
            if a.z >= a.x && a.z >= a.y {
                DVec2::new(p.x, p.y * n.z.signum())
            } else if a.x >= a.y {
                DVec2::new(p.y, p.z * n.x.signum())
            } else {
                DVec2::new(p.z, p.x * n.y.signum())
            }
        })
        .collect()
}

fn cross2(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

/// Triangulates a simple polygon (convex or concave) by ear clipping in its dominant plane.
/// Triangles keep the loop's winding. Degenerate input still yields a fan, never a panic.
pub fn triangulate(pts: &[DVec3]) -> Vec<[usize; 3]> {
    let n = pts.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    let normal = loop_normal(pts);
    let p2 = project(pts, normal);
    let area: f64 = (0..n).map(|i| p2[i].perp_dot(p2[(i + 1) % n])).sum();
    let sign = if area >= 0.0 { 1.0 } else { -1.0 };
    let mut idx: Vec<usize> = (0..n).collect();
    let mut tris = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            if cross2(p2[a], p2[b], p2[c]) * sign <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&o| {
                o != a && o != b && o != c && {
                    let (d1, d2, d3) = (
                        cross2(p2[a], p2[b], p2[o]) * sign,
                        cross2(p2[b], p2[c], p2[o]) * sign,
                        cross2(p2[c], p2[a], p2[o]) * sign,
                    );
                    d1 >= 0.0 && d2 >= 0.0 && d3 >= 0.0
                }
            });
            if !inside {
                tris.push([a, b, c]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    // Whatever is left (three vertices, or a degenerate remainder) becomes a fan.
    for k in 1..idx.len().saturating_sub(1) {
        tris.push([idx[0], idx[k], idx[k + 1]]);
    }
    tris
}

fn is_convex_planar_quad(pts: &[DVec3]) -> bool {
    if pts.len() != 4 {
        return false;
    }
    let n = loop_normal(pts);
    let len = n.length();
    if len == 0.0 {
        return false;
    }
    let nn = n / len;
    let scale = pts
        .iter()
        .map(|p| (*p - pts[0]).length())
        .fold(0.0, f64::max);
    if pts
        .iter()
        .any(|p| (p - pts[0]).dot(nn).abs() > 1e-9 * scale.max(1e-300))
    {
        return false;
    }
    (0..4).all(|i| {
        (pts[(i + 1) % 4] - pts[i])
            .cross(pts[(i + 2) % 4] - pts[(i + 1) % 4])
            .dot(n)
            > 0.0
    })
}

fn piece(c: [&Corner; 4], times: &SmallVec<[f64; 2]>, face_uv: [Vec2; 4]) -> Arc<dyn Surface> {
    let nkeys = c[0].pos.len();
    let keys: SmallVec<[Quad; 1]> = (0..nkeys)
        .map(|k| [c[0].pos[k], c[1].pos[k], c[2].pos[k], c[3].pos[k]])
        .collect();
    let vars = CornerVars {
        cs: c[0].cs.map(|_| c.map(|x| x.cs.unwrap_or(Vec3::ONE))),
        os: c[0].os.map(|_| c.map(|x| x.os.unwrap_or(Vec3::ONE))),
        st: if c[0].st.is_some() {
            c.map(|x| x.st.unwrap_or(Vec2::ZERO))
        } else {
            face_uv
        },
        n: c[0].n.map(|_| c.map(|x| x.n.unwrap_or(DVec3::Z))),
    };
    Arc::new(Bilinear::new(keys, times.clone(), vars))
}

/// The bilinear pieces of one polygon, in loop order.
pub fn pieces(corners: &[Corner], times: &SmallVec<[f64; 2]>) -> Vec<Arc<dyn Surface>> {
    let pts: Vec<DVec3> = corners.iter().map(|c| c.pos[0]).collect();
    let uv = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 1.0),
    ];
    if is_convex_planar_quad(&pts) {
        let c = corners;
        return vec![piece([&c[0], &c[1], &c[3], &c[2]], times, uv)];
    }
    triangulate(&pts)
        .into_iter()
        .map(|[a, b, c]| {
            let k = corners;
            piece(
                [&k[a], &k[b], &k[c], &k[c]],
                times,
                [uv[0], uv[1], uv[2], uv[2]],
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(pts: &[DVec3], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                0.5 * (pts[t[1]] - pts[t[0]])
                    .cross(pts[t[2]] - pts[t[0]])
                    .length()
            })
            .sum()
    }

    #[test]
    fn concave_polygon_area_is_exact() {
        // An L shape of area 3.
        let pts: Vec<DVec3> = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 0.0))
            .collect();
        let t = triangulate(&pts);
        assert_eq!(t.len(), 4);
        assert!((area(&pts, &t) - 3.0).abs() < 1e-12);
        // Clockwise input keeps its winding.
        let rev: Vec<DVec3> = pts.iter().rev().copied().collect();
        let t2 = triangulate(&rev);
        assert!((area(&rev, &t2) - 3.0).abs() < 1e-12);
        for tri in &t2 {
            let n = (rev[tri[1]] - rev[tri[0]]).cross(rev[tri[2]] - rev[tri[0]]);
            assert!(n.z < 0.0);
        }
    }

    #[test]
    fn degenerate_polygons_do_not_panic() {
        let line: Vec<DVec3> = (0..5).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let _ = triangulate(&line);
        let same = vec![DVec3::ONE; 6];
        let _ = triangulate(&same);
        assert!(triangulate(&line[..2]).is_empty());
    }
}
