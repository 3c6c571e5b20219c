//! The u and v a shader sees are the primitive's parameters, whatever pieces it is split
//! into before dicing.

use crate::helpers::render_with_shaders;

/// A sphere filling a 64 x 64 orthographic view, split into many grids: at each pixel of
/// an annulus around the pole that faces the eye, u = phi / 2 pi and v = (asin z + pi/2)
/// / pi at the point the pixel sees (RISpec's sphere: z = r sin(phimin + v (phimax -
/// phimin)), with phimin = -pi/2 and phimax = pi/2 for zmin = -r and zmax = r).
#[test]
fn u_and_v_run_over_the_whole_sphere() {
    let (f, _) = render_with_shaders(
        &[("uv.sl", "surface uv() { Oi = 1; Ci = color(u, v, 0); }")],
        64,
        64,
        "Surface \"uv\"\nTranslate 0 0 5\nSphere 1 -1 1 360",
    );
    let img = &f.result.image;
    assert!(
        f.result.counts.grids > 8,
        "the sphere is diced in {} grids; the test needs many",
        f.result.counts.grids
    );
    let mut checked = 0;
    for y in 0..64usize {
        for x in 0..64usize {
            let (cx, cy) = (
                -1.0 + (x as f64 + 0.5) / 32.0,
                1.0 - (y as f64 + 0.5) / 32.0,
            );
            let r = cx.hypot(cy);
            let phi = cy.atan2(cx).rem_euclid(std::f64::consts::TAU);
            // Away from the pole (where u turns fast), the silhouette, and the seam at
            // phi = 0.
            if !(0.3..0.8).contains(&r) || !(0.15..std::f64::consts::TAU - 0.15).contains(&phi) {
                continue;
            }
            let z = -(1.0 - r * r).sqrt();
            let pi = std::f64::consts::PI;
            let (u, v) = (phi / std::f64::consts::TAU, (z.asin() + pi / 2.0) / pi);
            let p = img.rgba[y * 64 + x];
            assert!(
                (p[0] as f64 - u).abs() < 0.02 && (p[1] as f64 - v).abs() < 0.02,
                "pixel ({x}, {y}): {p:?}, want u {u:.4} v {v:.4}"
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked} pixels checked");
}
