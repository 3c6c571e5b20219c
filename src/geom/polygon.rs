//! Polygons (convex or concave) become bilinear pieces: a convex planar quad stays one
//! piece, anything else is ear-clipped into triangles, each a patch with a collapsed edge.

use std::sync::Arc;

use glam::{DVec2, DVec3, Vec2, Vec3};
use smallvec::SmallVec;

use super::patch::{Bilinear, Quad};
use super::{CornerVars, Surface, UserCorners, UserLayout};

/// One polygon vertex: its position at each deformation key and its interpolated variables.
#[derive(Clone, Debug, Default)]
pub struct Corner {
    pub pos: SmallVec<[DVec3; 1]>,
    pub cs: Option<Vec3>,
    pub os: Option<Vec3>,
    pub st: Option<Vec2>,
    pub n: Option<DVec3>,
    /// User variables at this corner, packed by the primitive's layout.
    pub user: Option<(Arc<UserLayout>, SmallVec<[f32; 4]>)>,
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
                // Bridge edges repeat vertices; a copy of a corner is not inside the ear.
                o != a
                    && o != b
                    && o != c
                    && p2[o] != p2[a]
                    && p2[o] != p2[b]
                    && p2[o] != p2[c]
                    && {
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

fn signed_area(p: &[DVec2], lp: &[usize]) -> f64 {
    (0..lp.len())
        .map(|i| p[lp[i]].perp_dot(p[lp[(i + 1) % lp.len()]]))
        .sum::<f64>()
        * 0.5
}

fn segments_cross(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (o(a, b, c), o(a, b, d), o(c, d, a), o(c, d, b));
    (d1 > 0.0) != (d2 > 0.0)
        && (d3 > 0.0) != (d4 > 0.0)
        && d1 != 0.0
        && d2 != 0.0
        && d3 != 0.0
        && d4 != 0.0
}

/// Joins hole loops to the outer loop (the first) with bridge edges, giving one loop of
/// indices into `pts` that ear clipping can triangulate. Holes are made to wind against the
/// outer loop; each is bridged from its rightmost vertex to the nearest loop vertex the
/// bridge can reach without crossing an edge.
pub fn bridge_holes(pts: &[DVec3], loops: &[Vec<usize>]) -> Vec<usize> {
    let Some(outer) = loops.first() else {
        return Vec::new();
    };
    let normal = loop_normal(&outer.iter().map(|&i| pts[i]).collect::<Vec<_>>());
    let p2 = project(pts, normal);
    let mut merged = outer.clone();
    let outer_sign = signed_area(&p2, outer).signum();
    let mut holes: Vec<Vec<usize>> = loops[1..]
        .iter()
        .filter(|h| h.len() >= 3)
        .map(|h| {
            let mut h = h.clone();
            if signed_area(&p2, &h).signum() == outer_sign {
                h.reverse();
            }
            h
        })
        .collect();
    // Rightmost holes first, so later bridges can run to holes already joined.
    holes.sort_by(|a, b| {
        let mx = |h: &Vec<usize>| h.iter().map(|&i| p2[i].x).fold(f64::NEG_INFINITY, f64::max);
        mx(b).total_cmp(&mx(a))
    });
    for (n, hole) in holes.iter().enumerate() {
        let hi = (0..hole.len())
            .max_by(|&a, &b| p2[hole[a]].x.total_cmp(&p2[hole[b]].x))
            .unwrap_or(0);
        let h = p2[hole[hi]];
        let edges_clear = |m: DVec2| {
            let all = std::iter::once(&merged).chain(holes[n..].iter());
            all.flat_map(|lp| (0..lp.len()).map(move |k| (lp[k], lp[(k + 1) % lp.len()])))
                .all(|(a, b)| !segments_cross(h, m, p2[a], p2[b]))
        };
        let mut best: Option<(f64, usize)> = None;
        let mut fallback: Option<(f64, usize)> = None;
        for (k, &mi) in merged.iter().enumerate() {
            let d = (p2[mi] - h).length_squared();
            if fallback.is_none_or(|(bd, _)| d < bd) {
                fallback = Some((d, k));
            }
            if best.is_none_or(|(bd, _)| d < bd) && edges_clear(p2[mi]) {
                best = Some((d, k));
            }
        }
        let Some((_, k)) = best.or(fallback) else {
            continue;
        };
        let mut joined = Vec::with_capacity(merged.len() + hole.len() + 2);
        joined.extend_from_slice(&merged[..=k]);
        joined.extend((0..=hole.len()).map(|j| hole[(hi + j) % hole.len()]));
        joined.extend_from_slice(&merged[k..]);
        merged = joined;
    }
    merged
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
        user: c[0].user.as_ref().map(|(layout, _)| {
            Arc::new(UserCorners {
                layout: layout.clone(),
                vals: c.map(|x| {
                    x.user
                        .as_ref()
                        .map_or(vec![0.0; layout.dim], |u| u.1.to_vec())
                }),
            })
        }),
        // u and v run over each piece a polygon becomes.
        uv: Default::default(),
    };
    Arc::new(Bilinear::new(keys, times.clone(), vars))
}

/// The bilinear pieces of a general polygon: the first loop is the outline, the others holes.
pub fn pieces_with_holes(
    corners: &[Corner],
    loops: &[Vec<usize>],
    times: &SmallVec<[f64; 2]>,
) -> Vec<Arc<dyn Surface>> {
    if loops.len() <= 1 {
        let outline: Vec<Corner> = loops.first().map_or(Vec::new(), |l| {
            l.iter().map(|&i| corners[i].clone()).collect()
        });
        return if outline.len() >= 3 {
            pieces(&outline, times)
        } else {
            Vec::new()
        };
    }
    let pts: Vec<DVec3> = corners.iter().map(|c| c.pos[0]).collect();
    let ring = bridge_holes(&pts, loops);
    let ring_pts: Vec<DVec3> = ring.iter().map(|&i| pts[i]).collect();
    let uv = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
    ];
    triangulate(&ring_pts)
        .into_iter()
        .map(|[a, b, c]| {
            let (a, b, c) = (&corners[ring[a]], &corners[ring[b]], &corners[ring[c]]);
            piece([a, b, c, c], times, [uv[0], uv[1], uv[2], uv[2]])
        })
        .collect()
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
    fn holes_are_cut_out_exactly() {
        // A 4x4 square with a 1x1 hole and a 2x1 hole: area 16 - 1 - 2 = 13.
        let mut pts: Vec<DVec3> = [(0., 0.), (4., 0.), (4., 4.), (0., 4.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 0.0))
            .collect();
        let hole = |pts: &mut Vec<DVec3>, x0: f64, y0: f64, w: f64, h: f64| -> Vec<usize> {
            let base = pts.len();
            for (x, y) in [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)] {
                pts.push(DVec3::new(x, y, 0.0));
            }
            (base..base + 4).collect()
        };
        let h1 = hole(&mut pts, 0.5, 0.5, 1.0, 1.0);
        let h2 = hole(&mut pts, 1.5, 2.5, 2.0, 1.0);
        let loops = vec![vec![0, 1, 2, 3], h1, h2];
        let ring = bridge_holes(&pts, &loops);
        let ring_pts: Vec<DVec3> = ring.iter().map(|&i| pts[i]).collect();
        let tris = triangulate(&ring_pts);
        assert!(
            (area(&ring_pts, &tris) - 13.0).abs() < 1e-9,
            "{}",
            area(&ring_pts, &tris)
        );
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
