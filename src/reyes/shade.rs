//! The built-in surface shaders and light sources, evaluated at grid vertices in camera
//! space. Colours follow RenderMan's convention: `Ci` is premultiplied by `Oi`.

use glam::{Vec2, Vec3};

use crate::ri::{Light, LightKind, SurfaceShader};

/// What one vertex is shaded with.
pub struct ShadeInput {
    pub p: Vec3,
    /// Unit normal, already oriented.
    pub n: Vec3,
    /// Unit viewing direction from the eye to `p`.
    pub i: Vec3,
    pub cs: Vec3,
    pub os: Vec3,
    pub st: Vec2,
}

fn faceforward(n: Vec3, i: Vec3) -> Vec3 {
    if n.dot(i) < 0.0 { n } else { -n }
}

/// Direction to the light (unit) and its colour at `p`; None for ambient lights.
fn illuminance(l: &Light, p: Vec3) -> Option<(Vec3, Vec3)> {
    match &l.kind {
        LightKind::Ambient => None,
        LightKind::Distant { dir } => Some((-*dir, l.color)),
        LightKind::Point { pos } => {
            let d = *pos - p;
            let d2 = d.length_squared().max(1e-30);
            Some((d / d2.sqrt(), l.color / d2))
        }
        LightKind::Spot {
            pos,
            dir,
            cos_outer,
            cos_inner,
            beam,
        } => {
            let d = *pos - p;
            let d2 = d.length_squared().max(1e-30);
            let ldir = d / d2.sqrt();
            let cosang = (-ldir).dot(*dir);
            if cosang <= *cos_outer {
                return Some((ldir, Vec3::ZERO));
            }
            let edge = if cos_inner > cos_outer {
                let t = ((cosang - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
                t * t * (3.0 - 2.0 * t)
            } else {
                1.0
            };
            Some((ldir, l.color * cosang.max(0.0).powf(*beam) * edge / d2))
        }
    }
}

fn ambient(lights: &[&Light]) -> Vec3 {
    lights
        .iter()
        .filter(|l| l.kind == LightKind::Ambient)
        .map(|l| l.color)
        .sum()
}

fn diffuse(lights: &[&Light], p: Vec3, nf: Vec3) -> Vec3 {
    let mut c = Vec3::ZERO;
    for l in lights {
        if let Some((ld, cl)) = illuminance(l, p) {
            c += cl * nf.dot(ld).max(0.0);
        }
    }
    c
}

fn specular(lights: &[&Light], p: Vec3, nf: Vec3, v: Vec3, roughness: f32) -> Vec3 {
    let mut c = Vec3::ZERO;
    let e = 1.0 / roughness.max(1e-4);
    for l in lights {
        if let Some((ld, cl)) = illuminance(l, p) {
            if nf.dot(ld) <= 0.0 {
                continue;
            }
            let h = (ld + v).normalize_or_zero();
            c += cl * nf.dot(h).max(0.0).powf(e);
        }
    }
    c
}

/// Shades one vertex; returns (Ci, Oi).
pub fn shade(shader: &SurfaceShader, lights: &[&Light], s: &ShadeInput) -> (Vec3, Vec3) {
    let os = s.os;
    let ci = match *shader {
        SurfaceShader::Constant => s.cs,
        SurfaceShader::Matte { ka, kd } => {
            let nf = faceforward(s.n, s.i);
            s.cs * (ka * ambient(lights) + kd * diffuse(lights, s.p, nf))
        }
        SurfaceShader::Plastic {
            ka,
            kd,
            ks,
            roughness,
            specular: sc,
        } => {
            let nf = faceforward(s.n, s.i);
            let v = -s.i;
            s.cs * (ka * ambient(lights) + kd * diffuse(lights, s.p, nf))
                + sc * ks * specular(lights, s.p, nf, v, roughness)
        }
        SurfaceShader::Metal { ka, ks, roughness } => {
            let nf = faceforward(s.n, s.i);
            s.cs * (ka * ambient(lights) + ks * specular(lights, s.p, nf, -s.i, roughness))
        }
        SurfaceShader::Default => {
            let d = s.n.dot(s.i).abs();
            s.cs * (0.2 + 0.8 * d)
        }
        SurfaceShader::ShowN => s.n * 0.5 + Vec3::splat(0.5),
        SurfaceShader::ShowSt => Vec3::new(s.st.x, s.st.y, 0.0),
    };
    (ci * os, os)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(n: Vec3) -> ShadeInput {
        ShadeInput {
            p: Vec3::new(0.0, 0.0, 5.0),
            n,
            i: Vec3::Z,
            cs: Vec3::ONE,
            os: Vec3::ONE,
            st: Vec2::ZERO,
        }
    }

    #[test]
    fn matte_is_lambertian_and_two_sided() {
        let l = Light {
            kind: LightKind::Distant { dir: Vec3::Z },
            color: Vec3::ONE,
        };
        let lights = [&l];
        let m = SurfaceShader::Matte { ka: 1.0, kd: 1.0 };
        let (c, _) = shade(&m, &lights, &input(-Vec3::Z));
        assert!((c - Vec3::ONE).length() < 1e-6);
        // The back of the surface is lit the same way after faceforward.
        let (c2, _) = shade(&m, &lights, &input(Vec3::Z));
        assert!((c2 - Vec3::ONE).length() < 1e-6);
        let tilted = Vec3::new(0.0, 0.6, -0.8);
        let (c3, _) = shade(&m, &lights, &input(tilted));
        assert!((c3.x - 0.8).abs() < 1e-6);
    }

    #[test]
    fn point_light_falls_off_with_square_distance() {
        let l = Light {
            kind: LightKind::Point {
                pos: Vec3::new(0.0, 0.0, 3.0),
            },
            color: Vec3::ONE,
        };
        let m = SurfaceShader::Matte { ka: 0.0, kd: 1.0 };
        let (c, _) = shade(&m, &[&l], &input(-Vec3::Z));
        assert!((c.x - 0.25).abs() < 1e-6);
    }

    #[test]
    fn colour_is_premultiplied_by_opacity() {
        let mut s = input(-Vec3::Z);
        s.os = Vec3::splat(0.5);
        let (c, o) = shade(&SurfaceShader::Constant, &[], &s);
        assert_eq!(c, Vec3::splat(0.5));
        assert_eq!(o, Vec3::splat(0.5));
    }
}
