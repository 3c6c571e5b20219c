//! Light source requests into camera-space lights.

use glam::{DMat4, DVec3, Vec3};

use crate::rib::ParamList;

use super::attributes::{Light, LightKind};

fn point(p: &ParamList, name: &str, d: DVec3) -> DVec3 {
    p.floats(name)
        .filter(|v| v.len() >= 3)
        .map_or(d, |v| DVec3::new(v[0], v[1], v[2]))
}

/// Builds a built-in light (`ambientlight`, `distantlight`, `pointlight`, `spotlight`)
/// under `to_camera`. `None` for unknown names.
pub fn build(name: &str, p: &ParamList, to_camera: &DMat4) -> Option<Light> {
    let intensity = p.float("intensity").unwrap_or(1.0) as f32;
    let lc = p
        .floats("lightcolor")
        .filter(|v| v.len() >= 3)
        .map_or(Vec3::ONE, |v| {
            Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
        });
    let color = lc * intensity;
    let from = to_camera.project_point3(point(p, "from", DVec3::ZERO));
    let to = to_camera.project_point3(point(p, "to", DVec3::Z));
    let dir = (to - from).try_normalize().unwrap_or(DVec3::Z).as_vec3();
    let kind = match name {
        "ambientlight" => LightKind::Ambient,
        "distantlight" => LightKind::Distant { dir },
        "pointlight" => LightKind::Point {
            pos: from.as_vec3(),
        },
        "spotlight" => {
            let cone = p.float("coneangle").unwrap_or(30f64.to_radians());
            let delta = p.float("conedeltaangle").unwrap_or(5f64.to_radians());
            LightKind::Spot {
                pos: from.as_vec3(),
                dir,
                cos_outer: cone.cos() as f32,
                cos_inner: (cone - delta).cos() as f32,
                beam: p.float("beamdistribution").unwrap_or(2.0) as f32,
            }
        }
        _ => return None,
    };
    Some(Light { kind, color })
}
