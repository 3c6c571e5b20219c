//! How large a piece looks, and how far it moves, measured on a coarse test grid at each
//! time its grid will keep: what the split tree's dice rate and split direction come from.

use glam::DVec3;
use smallvec::SmallVec;

use crate::geom::{Diced, Surface};
use crate::ri::Chain;

use super::camera::Camera;
use super::times::grid_times;

/// Raster lengths are clamped here, so that no arithmetic on them overflows.
pub const RASTER_SATURATION: f64 = 1e12;

/// Test-grid micropolygons a side.
const N: usize = 4;
/// Test-grid vertices a row.
const W: usize = N + 1;

/// A surface's size, measured on a coarse test grid over the time keys in the shutter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measure {
    /// The largest raster lengths along u and along v (visible edges only, when any is).
    pub u: f64,
    pub v: f64,
    /// The farthest any visible test vertex moves in raster space over the shutter.
    pub motion: f64,
    /// The largest camera-space lengths along u and v, to choose a split direction when
    /// both raster lengths saturate.
    pub cam_u: f64,
    pub cam_v: f64,
}

/// A raster position, in f64.
type Raster = (f64, f64);

/// Measures piece `s` under `xform` through `cam`, counting only edges that touch the
/// raster window `win` ([x0, x1, y0, y1]) where any does. With `front_only`, only the times
/// at which the whole test grid lies beyond the near plane are measured (a piece that
/// reaches the eye only by moving there is diced for how it looks in front; the hider
/// skips it per sample while it is behind), unless there are none.
#[inline]
pub fn raster_lengths(
    s: &dyn Surface,
    xform: &Chain,
    cam: &Camera,
    win: [f64; 4],
    front_only: bool,
) -> Measure {
    let d = s.dice(N, N);
    // The piece's own points, without the overlap `dice` adds: how near the piece comes.
    let own = s.probe(N, N);
    let keys = s.key_times();
    let (mut lu, mut lv) = (0.0f64, 0.0f64);
    let (mut cam_u, mut cam_v) = (0.0f64, 0.0f64);
    let (mut seen, mut unseen_u, mut unseen_v) = (false, f64::INFINITY, f64::INFINITY);
    // Each test vertex's raster position at the first and last time measured, or None
    // where it is past the near limit then.
    let mut first: Option<Vec<Option<Raster>>> = None;
    let mut last: Vec<Option<Raster>> = Vec::new();
    for t in measured_times(&d, s, xform, cam, front_only) {
        let m = cam.object_to_camera(xform, t);
        let c = camera_points(&d, keys, &m, t);
        let (u, v) = camera_lengths(&c);
        (cam_u, cam_v) = (cam_u.max(u), cam_v.max(v));
        let r: Vec<Raster> = c.iter().map(|&p| cam.raster_f64(p)).collect();
        let limit = near_limit(cam, || {
            own.positions_at(keys, t)
                .iter()
                .map(|q| m.project_point3(*q).z)
                .fold(f64::INFINITY, f64::min)
        });
        let past: Vec<bool> = c.iter().map(|p| p.z <= limit).collect();
        let l = edge_lengths(&r, &past, win);
        // A time at which the piece is wholly off screen does not set its rate: under a
        // camera panning a quarter turn, the end key puts everything beside the eye, huge
        // and unseen. If it is off screen at every time, its smallest look serves.
        if l.seen_u.is_some() || l.seen_v.is_some() {
            seen = true;
            lu = lu.max(l.seen_u.map_or(l.u, |v| l.u.min(v)));
            lv = lv.max(l.seen_v.map_or(l.v, |v| l.v.min(v)));
        } else {
            unseen_u = unseen_u.min(l.u);
            unseen_v = unseen_v.min(l.v);
        }
        let placed: Vec<Option<Raster>> = r
            .iter()
            .zip(&past)
            .map(|(&r, &past)| (!past).then_some(r))
            .collect();
        if first.is_none() {
            first = Some(placed.clone());
        }
        last = placed;
    }
    if !seen {
        (lu, lv) = (unseen_u, unseen_v);
    }
    let motion = first.map_or(0.0, |f| visible_motion(&f, &last, win));
    Measure {
        u: lu.min(RASTER_SATURATION),
        v: lv.min(RASTER_SATURATION),
        motion: motion.min(RASTER_SATURATION),
        cam_u,
        cam_v,
    }
}

/// Test grid `d`'s points at time `t` in camera space, `m` being the object-to-camera
/// matrix then.
#[inline]
pub fn camera_points(d: &Diced, keys: &[f64], m: &glam::DMat4, t: f64) -> Vec<DVec3> {
    d.positions_at(keys, t)
        .iter()
        .map(|q| m.project_point3(*q))
        .collect()
}

/// The times the grid will keep (`grid_times`), or with `front_only` those at which the
/// whole test grid `d` is beyond the near plane, when there are any.
#[inline]
fn measured_times(
    d: &Diced,
    s: &dyn Surface,
    xform: &Chain,
    cam: &Camera,
    front_only: bool,
) -> SmallVec<[f64; 4]> {
    let times = grid_times(cam, xform, s, 1.0);
    if front_only {
        let in_front = |t: f64| {
            let m = cam.object_to_camera(xform, t);
            d.positions_at(s.key_times(), t)
                .iter()
                .all(|q| m.project_point3(*q).z > cam.near)
        };
        let front: Vec<f64> = times.iter().copied().filter(|&t| in_front(t)).collect();
        if !front.is_empty() {
            return front.into();
        }
    }
    times
}

/// The longest row (along u) and column (along v) of the test grid in camera space.
#[inline]
fn camera_lengths(c: &[DVec3]) -> (f64, f64) {
    let row = |j: usize| {
        (0..N)
            .map(|i| c[j * W + i].distance(c[j * W + i + 1]))
            .sum()
    };
    let col = |i: usize| {
        (0..N)
            .map(|j| c[j * W + i].distance(c[(j + 1) * W + i]))
            .sum()
    };
    (
        (0..=N).map(row).fold(0.0, f64::max),
        (0..=N).map(col).fold(0.0, f64::max),
    )
}

/// How near a test vertex may come before its edges go unmeasured, given the piece's own
/// nearest depth. The test grid reaches past the piece against cracks (`Surface::dice`).
/// A test vertex at or behind the near plane, or nearer than half the nearest of the
/// piece's own points, is such an overlap vertex reaching toward the eye: projected from
/// beside the eye, its edges would make a piece next to the eye plane look unboundedly
/// large however finely it was split. Orthographic views have no such limit, and do not
/// ask for the nearest depth.
#[inline]
fn near_limit(cam: &Camera, nearest_own: impl FnOnce() -> f64) -> f64 {
    if cam.perspective {
        cam.near.max(0.5 * nearest_own())
    } else {
        f64::NEG_INFINITY
    }
}

/// Whether the box of segment `a`–`b` touches the window [x0, x1, y0, y1].
#[inline]
fn touches(win: [f64; 4], a: Raster, b: Raster) -> bool {
    a.0.max(b.0) >= win[0]
        && a.0.min(b.0) <= win[1]
        && a.1.max(b.1) >= win[2]
        && a.1.min(b.1) <= win[3]
}

#[inline]
fn distance(a: Raster, b: Raster) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// One time's raster lengths of the test grid.
#[derive(Debug, PartialEq)]
struct EdgeLengths {
    /// The longest row and column, over the edges whose ends are not past the near limit.
    u: f64,
    v: f64,
    /// The longest such edge touching the window, times the test grid's edges a side: what
    /// a piece reaching far off screen is measured by, or it would split without end on
    /// area no bucket will ever sample. None when no edge touches the window.
    seen_u: Option<f64>,
    seen_v: Option<f64>,
}

#[inline]
fn edge_lengths(r: &[Raster], past: &[bool], win: [f64; 4]) -> EdgeLengths {
    let u = line_lengths(r, past, win, |line, k| (line * W + k, line * W + k + 1));
    let v = line_lengths(r, past, win, |line, k| (k * W + line, (k + 1) * W + line));
    EdgeLengths {
        u: u.0,
        v: v.0,
        seen_u: u.1,
        seen_v: v.1,
    }
}

/// The longest of the test grid's lines, each line's edges `edge(line, k)` (vertex
/// indices, k along the line), and its longest edge touching the window times N.
#[inline]
fn line_lengths(
    r: &[Raster],
    past: &[bool],
    win: [f64; 4],
    edge: impl Fn(usize, usize) -> (usize, usize),
) -> (f64, Option<f64>) {
    let (mut longest, mut seen) = (0.0f64, None::<f64>);
    for line in 0..=N {
        let mut length = 0.0;
        for k in 0..N {
            let (a, b) = edge(line, k);
            if past[a] || past[b] {
                continue;
            }
            let d = distance(r[a], r[b]);
            length += d;
            if touches(win, r[a], r[b]) {
                seen = Some(seen.unwrap_or(0.0).max(d * N as f64));
            }
        }
        longest = longest.max(length);
    }
    (longest, seen)
}

/// The motion that sets motionfactor's rate: that of what can be seen, the test vertices
/// in front of the near limit at both ends whose path over the shutter touches the
/// window. Beside the eye, off screen, a vertex's raster position races with the smallest
/// camera move (a sky dome around a drifting camera), and measuring it there would shade
/// the visible part of the piece as if it were a blur streak.
#[inline]
fn visible_motion(first: &[Option<Raster>], last: &[Option<Raster>], win: [f64; 4]) -> f64 {
    first
        .iter()
        .zip(last)
        .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
        .filter(|&(a, b)| touches(win, a, b))
        .map(|(a, b)| distance(a, b))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    const WIN: [f64; 4] = [0.0, 64.0, 0.0, 48.0];

    /// A regular test grid `step` pixels a side with its corner at `o`.
    fn lattice(o: Raster, step: f64) -> Vec<Raster> {
        (0..W * W)
            .map(|k| (o.0 + (k % W) as f64 * step, o.1 + (k / W) as f64 * step))
            .collect()
    }

    #[test]
    fn a_segment_touches_the_window_when_its_box_does() {
        assert!(touches(WIN, (10.0, 10.0), (20.0, 20.0)));
        assert!(touches(WIN, (-10.0, 10.0), (100.0, 10.0)), "across it");
        assert!(touches(WIN, (64.0, 48.0), (70.0, 50.0)), "at its corner");
        assert!(!touches(WIN, (-10.0, -5.0), (-1.0, 60.0)));
        assert!(!touches(WIN, (10.0, 49.0), (20.0, 80.0)));
    }

    #[test]
    fn a_lattice_measures_its_side_each_way() {
        let r = lattice((8.0, 8.0), 2.0);
        let l = edge_lengths(&r, &[false; W * W], WIN);
        assert_eq!((l.u, l.v), (8.0, 8.0));
        assert_eq!((l.seen_u, l.seen_v), (Some(8.0), Some(8.0)));
        // Stretched along u only.
        let r: Vec<Raster> = r.iter().map(|&(x, y)| (3.0 * x, y)).collect();
        let l = edge_lengths(&r, &[false; W * W], WIN);
        assert_eq!((l.u, l.v), (24.0, 8.0));
    }

    #[test]
    fn edges_past_the_near_limit_and_off_screen_are_left_out() {
        let r = lattice((8.0, 8.0), 2.0);
        // Vertex 0 past the limit: its row and column lose one edge each.
        let mut past = [false; W * W];
        past[0] = true;
        let l = edge_lengths(&r, &past, WIN);
        assert_eq!((l.u, l.v), (8.0, 8.0), "other lines are whole");
        // Every vertex of the first row past it: that row measures nothing.
        let mut row0 = [false; W * W];
        row0[..W].fill(true);
        let l = edge_lengths(&r, &row0, WIN);
        assert_eq!(l.u, 8.0);
        assert_eq!(l.v, 6.0, "columns lose their first edge");
        // A lattice wholly off screen is measured, but nothing of it is seen.
        let off = lattice((-100.0, 8.0), 2.0);
        let l = edge_lengths(&off, &[false; W * W], WIN);
        assert_eq!((l.u, l.seen_u, l.seen_v), (8.0, None, None));
        // One touching the window's edge is seen by its edges there only.
        let half = lattice((60.0, 8.0), 2.0);
        assert_eq!(edge_lengths(&half, &[false; W * W], WIN).seen_u, Some(8.0));
    }

    #[test]
    fn camera_lengths_are_the_longest_row_and_column() {
        // Rows 1 unit apart in y, columns 0.5 apart in x; the top row twice as long.
        let c: Vec<DVec3> = (0..W * W)
            .map(|k| {
                let (i, j) = ((k % W) as f64, (k / W) as f64);
                let widen = if j == 0.0 { 2.0 } else { 1.0 };
                DVec3::new(0.5 * i * widen, j, 5.0)
            })
            .collect();
        let (u, v) = camera_lengths(&c);
        assert!((u - 4.0).abs() < 1e-12, "{u}");
        // The last column runs from x = 4 at j = 0 to x = 2: its first edge is longest.
        let want = (2.0f64 * 2.0 + 1.0).sqrt() + 3.0;
        assert!((v - want).abs() < 1e-12, "{v} against {want}");
    }

    #[test]
    fn only_seen_vertices_in_front_at_both_ends_set_the_motion() {
        let first = vec![
            Some((10.0, 10.0)),
            Some((-500.0, 10.0)),
            None,
            Some((30.0, 30.0)),
        ];
        let last = vec![
            Some((13.0, 14.0)),
            Some((-400.0, 10.0)),
            Some((0.0, 0.0)),
            None,
        ];
        // Vertex 0 moves 5 pixels in view; 1 moves 100 off screen; 2 and 3 are past the
        // near limit at one end.
        assert_eq!(visible_motion(&first, &last, WIN), 5.0);
        assert_eq!(visible_motion(&[None], &[None], WIN), 0.0);
    }

    #[test]
    fn the_near_limit_is_half_the_nearest_point_but_never_before_the_near_plane() {
        use crate::ri::{Options, Projection};
        let opts = Options {
            projection: Projection::Perspective { fov: 40.0 },
            ..Options::default()
        };
        let cam = Camera::new(&opts, std::sync::Arc::new(Chain::identity()));
        assert_eq!(near_limit(&cam, || 4.0), 2.0);
        assert_eq!(near_limit(&cam, || 0.0), cam.near);
        let ortho = Camera::new(&Options::default(), std::sync::Arc::new(Chain::identity()));
        assert_eq!(
            near_limit(&ortho, || panic!("not asked")),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn raster_positions_agree_with_the_projection_and_stay_finite_at_the_eye() {
        use crate::ri::{Options, Projection};
        let opts = Options {
            xres: 64,
            yres: 48,
            projection: Projection::Perspective { fov: 40.0 },
            ..Options::default()
        };
        let cam = Camera::new(&opts, std::sync::Arc::new(Chain::identity()));
        let p = DVec3::new(0.3, -0.2, 4.0);
        let (x, y) = cam.raster_f64(p);
        let q = cam.project(p.as_vec3());
        assert!((x - q[0] as f64).abs() < 1e-4 && (y - q[1] as f64).abs() < 1e-4);
        let (x, y) = cam.raster_f64(DVec3::new(0.3, -0.2, -1.0));
        assert!(x.is_finite() && y.is_finite() && x.abs() > 1e6);
    }
}
