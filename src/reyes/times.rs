//! The time-key policy: at which times a moving node's bound is evaluated and its grid
//! keeps positions. Shutter open and close, every key of the object's transform, the
//! camera and the deformation inside the shutter, and sub-keys where a segment turns far
//! enough that straight chords would leave the arc. `bound`, `measure`, `node` and `grid`
//! all ask this module, so the bound, the size estimate and the grid agree on the times.

use smallvec::SmallVec;

use crate::geom::Surface;
use crate::ri::Chain;

use super::camera::Camera;

/// Raster error allowed between a moving point's true path and the straight segments
/// between the time keys a grid keeps.
pub const MOTION_TOLERANCE_PX: f64 = 0.25;
/// At most this many sub-keys are added to one segment.
pub const MAX_SUBKEYS: usize = 256;

/// The most a grid's straight segments between sub-keys may turn and still be said to
/// follow the arc: beyond it the blur is a polygon's, not a ring's.
pub const MAX_FOLLOWED_TURN_DEG: f64 = 30.0;
// A single Rotate is capped (`ri::transform::cap_key_turns`) at what sub-keys follow.
const _: () =
    assert!(MAX_SUBKEYS as f64 * MAX_FOLLOWED_TURN_DEG == crate::ri::transform::MAX_KEY_TURN_DEG);

/// The largest turn, in degrees, between neighbouring keys in the shutter (of the chain,
/// the camera or the deformation `deform_keys`) that MAX_SUBKEYS sub-keys cannot follow
/// within MAX_FOLLOWED_TURN_DEG each; None when they can follow every one.
pub fn unfollowed_turn(cam: &Camera, xform: &Chain, deform_keys: &[f64]) -> Option<f64> {
    let base = motion_times(cam, xform, deform_keys, f64::INFINITY);
    base.windows(2)
        .map(|w| xform.turn_between(w[0], w[1]) + cam.world_to_camera.turn_between(w[0], w[1]))
        .filter(|&turn| turn > MAX_FOLLOWED_TURN_DEG * MAX_SUBKEYS as f64)
        .reduce(f64::max)
}

/// The times a node's grid keeps positions at: shutter open, close, every key of the
/// transforms and deformation inside the shutter, and sub-keys where a segment turns far
/// enough that its chord would stray more than MOTION_TOLERANCE_PX from the arc of a point
/// `raster_radius` pixels from the turning axis. One time when nothing moves.
pub fn grid_times(
    cam: &Camera,
    xform: &Chain,
    surface: &dyn Surface,
    raster_radius: f64,
) -> SmallVec<[f64; 4]> {
    motion_times(
        cam,
        xform,
        surface.key_times(),
        subkey_step_deg(raster_radius),
    )
}

/// The largest turn per segment whose chord stays within the tolerance at `raster_radius`.
pub fn subkey_step_deg(raster_radius: f64) -> f64 {
    let r = raster_radius.max(MOTION_TOLERANCE_PX * 2.0);
    (2.0 * (1.0 - MOTION_TOLERANCE_PX / r).clamp(-1.0, 1.0).acos())
        .to_degrees()
        .clamp(0.25, 30.0)
}

/// Shutter open and close, the keys inside, and sub-keys every `step_deg` of turning.
pub fn motion_times(
    cam: &Camera,
    xform: &Chain,
    deform_keys: &[f64],
    step_deg: f64,
) -> SmallVec<[f64; 4]> {
    let (open, close) = cam.shutter;
    let mut t: SmallVec<[f64; 4]> = SmallVec::new();
    t.push(open);
    let moving = !xform.is_static() || !cam.world_to_camera.is_static() || !deform_keys.is_empty();
    if close > open && moving {
        let keys = xform.key_times();
        let cam_keys = cam.world_to_camera.key_times();
        for &k in keys.iter().chain(cam_keys.iter()).chain(deform_keys) {
            if k > open && k < close {
                t.push(k);
            }
        }
        t.push(close);
        t.sort_by(f64::total_cmp);
        t.dedup();
        let base = t.clone();
        for w in base.windows(2) {
            let turn =
                xform.turn_between(w[0], w[1]) + cam.world_to_camera.turn_between(w[0], w[1]);
            let n = ((turn / step_deg).ceil() as usize).min(MAX_SUBKEYS);
            for s in 1..n {
                t.push(w[0] + (w[1] - w[0]) * s as f64 / n as f64);
            }
        }
        t.sort_by(f64::total_cmp);
    }
    t
}
