//! Crack guard for curved surfaces.
//!
//! Neighbouring grids of a curved surface share edges that are curves, but each grid cuts
//! its edge into its own chords. Where the two sides dice at different rates, the sliver
//! between the coarser side's chords and the true curve lets the background through. Each
//! grid's boundary is pushed outward by an estimate of its own chord sag, so both sides
//! reach past the curve and the sliver is covered. The overlap is a small fraction of a
//! micropolygon and hides behind the neighbour's equal depth.

use glam::Vec3;

/// How far past its estimated sag a boundary is pushed: the estimate is exact for circular
/// arcs and this leaves room for curves whose bend changes along the edge.
const SAG_FACTOR: f32 = 2.0;

/// Pushes the boundary vertices of an `nu` x `nv` grid (`(nu+1) * (nv+1)` positions, u
/// fastest) outward. Edges of fewer than two segments have no sag estimate and are left.
pub fn widen_boundary(p: &mut [Vec3], nu: usize, nv: usize) {
    let w = nu + 1;
    let mut delta = vec![Vec3::ZERO; p.len()];
    // Each edge: its vertices and the vertices one row or column inside it.
    let edges: [(Vec<usize>, Vec<usize>); 4] = [
        ((0..=nu).collect(), (0..=nu).map(|i| w + i).collect()),
        (
            (0..=nu).map(|i| nv * w + i).collect(),
            (0..=nu).map(|i| (nv - 1) * w + i).collect(),
        ),
        (
            (0..=nv).map(|j| j * w).collect(),
            (0..=nv).map(|j| j * w + 1).collect(),
        ),
        (
            (0..=nv).map(|j| j * w + nu).collect(),
            (0..=nv).map(|j| j * w + nu - 1).collect(),
        ),
    ];
    for (edge, inner) in &edges {
        let n = edge.len() - 1;
        if n < 2 || inner.iter().any(|&i| i >= p.len()) {
            continue;
        }
        // An arc's second difference is the bend across two chords; a chord sags from
        // the arc by an eighth of it.
        let sag: Vec<f32> = (1..n)
            .map(|k| (p[edge[k - 1]] - 2.0 * p[edge[k]] + p[edge[k + 1]]).length() / 8.0)
            .collect();
        for k in 0..=n {
            let lo = k.saturating_sub(2).min(sag.len() - 1);
            let hi = k.min(sag.len() - 1);
            let s = sag[lo..=hi].iter().copied().fold(0.0f32, f32::max);
            let out = (p[edge[k]] - p[inner[k]]).normalize_or_zero();
            delta[edge[k]] += out * (s * SAG_FACTOR);
        }
    }
    for (q, d) in p.iter_mut().zip(delta) {
        *q += d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid on a disk sector: the rim is an arc. Widened, every rim chord reaches the
    /// circle, and interior vertices do not move.
    #[test]
    fn widened_rim_chords_reach_the_arc() {
        let (nu, nv, r) = (6usize, 3usize, 10.0f32);
        let mut p = Vec::new();
        for j in 0..=nv {
            for i in 0..=nu {
                let a = 0.8 * i as f32 / nu as f32;
                let rad = r * (0.5 + 0.5 * j as f32 / nv as f32);
                p.push(Vec3::new(rad * a.cos(), rad * a.sin(), 0.0));
            }
        }
        let before = p.clone();
        widen_boundary(&mut p, nu, nv);
        for i in 0..nu {
            let (a, b) = (p[nv * (nu + 1) + i], p[nv * (nu + 1) + i + 1]);
            assert!(
                ((a + b) * 0.5).length() >= r,
                "chord {i} falls inside the arc"
            );
        }
        for j in 1..nv {
            for i in 1..nu {
                assert_eq!(p[j * (nu + 1) + i], before[j * (nu + 1) + i]);
            }
        }
        // Straight edges (the two radial sides) have no sag and stay on their line.
        for j in 0..=nv {
            let q = p[j * (nu + 1)];
            assert!(q.y.abs() < 1e-5, "radial edge moved: {q}");
        }
    }
}
