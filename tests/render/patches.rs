//! Patch, PatchMesh and NuPatch against independent answers: areas from the polynomials
//! the bases define, exact circles, a ray-cast sphere, and a curved mesh with no cracks.

use crate::common::{alpha, assert_finite, assert_matches_coverage, raycast_sphere, render_ok};
use glam::{DMat4, DVec4};

/// The standard cubic bases (RIB matrix order, rows of t^3, t^2, t, 1), typed from the
/// RenderMan specification rather than taken from the renderer.
fn basis(name: &str) -> [f64; 16] {
    let s = 1.0 / 6.0;
    match name {
        "bezier" => [
            -1., 3., -3., 1., 3., -6., 3., 0., -3., 3., 0., 0., 1., 0., 0., 0.,
        ],
        "b-spline" => [
            -s,
            3. * s,
            -3. * s,
            s,
            3. * s,
            -6. * s,
            3. * s,
            0.,
            -3. * s,
            0.,
            3. * s,
            0.,
            s,
            4. * s,
            s,
            0.,
        ],
        "catmull-rom" => [
            -0.5, 1.5, -1.5, 0.5, 1., -2.5, 2., -0.5, -0.5, 0., 0.5, 0., 0., 1., 0., 0.,
        ],
        "hermite" => [
            2., 1., -2., 1., -3., -2., 3., -1., 0., 1., 0., 0., 1., 0., 0., 0.,
        ],
        "power" => [
            1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
        ],
        _ => unreachable!(),
    }
}

/// The four geometry values that make `basis` trace the cubic with power coefficients
/// `c` (of t^3, t^2, t, 1): the solution of M g = c.
fn geometry_for(m: &[f64; 16], c: [f64; 4]) -> [f64; 4] {
    // glam is column-major: build M from its rows by transposing.
    let mm = DMat4::from_cols_array(m).transpose();
    let g = mm.inverse() * DVec4::from_array(c);
    g.to_array()
}

fn ortho(n: u32) -> String {
    format!(
        "Format {n} {n} 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 8 8\n\
         PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
    )
}

fn total_alpha(src: &str) -> f64 {
    let f = render_ok(src, 2);
    assert_finite(&f);
    alpha(&f).iter().map(|&a| a as f64).sum()
}

/// x = u - 1/2 and y = v h(u) with h(u) = 0.3 + 0.4u + 0.6u^2 - 0.5u^3, written in each
/// basis: the patch covers exactly the area under h, 0.575.
#[test]
fn every_basis_traces_its_polynomials() {
    let n = 64;
    let px = (2.0 / n as f64).powi(2);
    let exact = 0.575 / px;
    for name in ["bezier", "b-spline", "catmull-rom", "hermite", "power"] {
        let m = basis(name);
        let xu = geometry_for(&m, [0.0, 0.0, 1.0, -0.5]);
        let one = geometry_for(&m, [0.0, 0.0, 0.0, 1.0]);
        let hu = geometry_for(&m, [-0.5, 0.6, 0.4, 0.3]);
        let lin = geometry_for(&m, [0.0, 0.0, 1.0, 0.0]);
        let mut p = String::new();
        for a in 0..4 {
            for b in 0..4 {
                p += &format!("{} {} 0  ", xu[b] * one[a], hu[b] * lin[a]);
            }
        }
        let list = |m: &[f64; 16]| {
            m.iter()
                .map(|x| format!("{x}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        // Once by name and once as an explicit matrix.
        for decl in [
            format!("Basis \"{name}\" 1 \"{name}\" 1\n"),
            format!("Basis [{}] 1 [{}] 1\n", list(&m), list(&m)),
        ] {
            let src = format!(
                "{}{decl}Translate 0 -0.3 0\nPatch \"bicubic\" \"P\" [{p}]\nWorldEnd\n",
                ortho(n)
            );
            let got = total_alpha(&src);
            assert!(
                (got - exact).abs() / exact < 0.003,
                "{name}: area {got} vs {exact} ({decl})"
            );
        }
    }
}

/// A periodic b-spline mesh: the closed curve of 8 points on a square, swept between 0.5
/// and 0.75 of its size. Its area comes from the curve's own shoelace sum.
#[test]
fn periodic_mesh_closes_on_itself() {
    let ring: Vec<(f64, f64)> = (0..8)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 8.0;
            let r = if k % 2 == 0 { 1.2 } else { 0.9 };
            (r * a.cos(), r * a.sin())
        })
        .collect();
    // The uniform cubic b-spline of the ring, evaluated by its blending functions.
    let b = |t: f64| {
        [
            (1.0 - t).powi(3) / 6.0,
            (3.0 * t.powi(3) - 6.0 * t * t + 4.0) / 6.0,
            (-3.0 * t.powi(3) + 3.0 * t * t + 3.0 * t + 1.0) / 6.0,
            t.powi(3) / 6.0,
        ]
    };
    let steps = 20000;
    let mut pts = Vec::new();
    for seg in 0..8 {
        for k in 0..steps {
            let w = b(k as f64 / steps as f64);
            let (mut x, mut y) = (0.0, 0.0);
            for (i, wi) in w.iter().enumerate() {
                let q = ring[(seg + i) % 8];
                x += wi * q.0;
                y += wi * q.1;
            }
            pts.push((x, y));
        }
    }
    let curve_area: f64 = (0..pts.len())
        .map(|i| {
            let (a, c) = (pts[i], pts[(i + 1) % pts.len()]);
            a.0 * c.1 - c.0 * a.1
        })
        .sum::<f64>()
        .abs()
        / 2.0;
    let annulus = curve_area * (0.75f64.powi(2) - 0.5f64.powi(2));
    let scales = [0.25, 0.5, 0.75, 1.0];
    let mut p = String::new();
    for s in scales {
        for q in &ring {
            p += &format!("{} {} 0  ", q.0 * s, q.1 * s);
        }
    }
    let n = 96;
    let src = format!(
        "{}Basis \"b-spline\" 1 \"b-spline\" 1\nPatchMesh \"bicubic\" 8 \"periodic\" 4 \"nonperiodic\" \"P\" [{p}]\nWorldEnd\n",
        ortho(n)
    );
    let got = total_alpha(&src) * (2.0 / n as f64).powi(2);
    assert!(
        (got - annulus).abs() / annulus < 0.003,
        "area {got} vs {annulus}"
    );
}

/// The rational quadratic circle: 9 points, weights 1 and 1/sqrt 2 (homogeneous Pw).
fn circle(r: f64, z: f64) -> Vec<[f64; 4]> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let sq = [
        (1., 0.),
        (1., 1.),
        (0., 1.),
        (-1., 1.),
        (-1., 0.),
        (-1., -1.),
        (0., -1.),
        (1., -1.),
        (1., 0.),
    ];
    sq.iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            let w = if i % 2 == 1 { h } else { 1.0 };
            [x * r * w, y * r * w, z * w, w]
        })
        .collect()
}

const CIRCLE_KNOTS: &str = "[0 0 0 1 1 2 2 3 3 4 4 4] 0 4";

fn pw(points: &[[f64; 4]]) -> String {
    points
        .iter()
        .map(|p| format!("{} {} {} {}", p[0], p[1], p[2], p[3]))
        .collect::<Vec<_>>()
        .join("  ")
}

/// A NuPatch disk (a rational circle in u, linear from the centre in v) has area pi r^2.
#[test]
fn nupatch_disk_is_an_exact_circle() {
    let r = 0.8;
    let mut pts: Vec<[f64; 4]> = circle(r, 0.0)
        .iter()
        .map(|p| [0.0, 0.0, 0.0, p[3]])
        .collect();
    pts.extend(circle(r, 0.0));
    let n = 80;
    let src = format!(
        "{}NuPatch 9 3 {CIRCLE_KNOTS} 2 2 [0 0 1 1] 0 1 \"Pw\" [{}]\nWorldEnd\n",
        ortho(n),
        pw(&pts)
    );
    let got = total_alpha(&src) * (2.0 / n as f64).powi(2);
    let exact = std::f64::consts::PI * r * r;
    assert!((got - exact).abs() / exact < 0.003, "area {got} vs {exact}");
    // Clipped to half its parameter range in u, it is a half disk.
    let src = format!(
        "{}NuPatch 9 3 [0 0 0 1 1 2 2 3 3 4 4 4] 0 2 2 2 [0 0 1 1] 0 1 \"Pw\" [{}]\nWorldEnd\n",
        ortho(n),
        pw(&pts)
    );
    let got = total_alpha(&src) * (2.0 / n as f64).powi(2);
    assert!(
        (got - exact / 2.0).abs() / exact < 0.003,
        "half disk {got} vs {}",
        exact / 2.0
    );
}

/// A rational NuPatch sphere (a circle swept by a semicircle) against a ray-cast sphere.
#[test]
fn nupatch_sphere_matches_a_ray_cast_sphere() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // The semicircle from the south pole to the north in (radius, z), with weights.
    let arc = [
        (0.0, -1.0, 1.0),
        (1.0, -1.0, h),
        (1.0, 0.0, 1.0),
        (1.0, 1.0, h),
        (0.0, 1.0, 1.0),
    ];
    let ring = circle(1.0, 0.0);
    let mut pts = Vec::new();
    for &(rad, z, wv) in &arc {
        for q in &ring {
            let wu = q[3];
            let (x, y) = (q[0] / wu, q[1] / wu);
            let w = wu * wv;
            pts.push([x * rad * w, y * rad * w, z * w, w]);
        }
    }
    let (w, hgt) = (96u32, 72u32);
    let src = format!(
        "Format {w} {hgt} 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n\
         WorldBegin\nSurface \"constant\"\nTranslate 0.3 -0.2 5\nRotate 30 1 0 0\n\
         NuPatch 9 3 {CIRCLE_KNOTS} 5 3 [0 0 0 1 1 2 2 2] 0 2 \"Pw\" [{}]\nWorldEnd\n",
        pw(&pts)
    );
    let f = render_ok(&src, 2);
    assert_finite(&f);
    let a = alpha(&f);
    let reference = raycast_sphere(w, hgt, 40.0, [0.3, -0.2, 5.0], 1.0, 16);
    assert_matches_coverage(&a, &reference);
}

/// A bezier mesh of 4 x 4 patches whose inner control points wave inside the plane, so
/// the shared patch edges are curves; seen at a slant, neighbouring patches dice at
/// different rates. Every pixel well inside the square's projection must be covered.
#[test]
fn curved_mesh_edges_leave_no_cracks() {
    let k = 13;
    let mut p = String::new();
    for j in 0..k {
        for i in 0..k {
            let (mut x, mut y) = (i as f64 / 6.0 - 1.0, j as f64 / 6.0 - 1.0);
            if i > 0 && i < k - 1 && j > 0 && j < k - 1 {
                x += 0.06 * (j as f64 * 1.7).sin();
                y += 0.06 * (i as f64 * 2.3).cos();
            }
            p += &format!("{x} {y} 0  ");
        }
    }
    let (w, h) = (128u32, 128u32);
    let fov: f64 = 50.0;
    let src = format!(
        "Format {w} {h} 1\nProjection \"perspective\" \"fov\" [{fov}]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n\
         ShadingRate 4\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 3\nRotate -60 1 0 0\n\
         PatchMesh \"bicubic\" {k} \"nonperiodic\" {k} \"nonperiodic\" \"P\" [{p}]\nWorldEnd\n"
    );
    let f = render_ok(&src, 2);
    let a = alpha(&f);
    // The square's corners in camera space, projected to raster.
    let t = (fov.to_radians() / 2.0).tan();
    let (c, s) = ((-60f64).to_radians().cos(), (-60f64).to_radians().sin());
    let corner = |x: f64, y: f64| {
        let (cy, cz) = (y * c, y * s + 3.0);
        let sx = (x / cz / t + 1.0) * 0.5 * w as f64;
        let sy = (1.0 - cy / cz / t) * 0.5 * h as f64;
        (sx, sy)
    };
    let quad = [
        corner(-1., -1.),
        corner(1., -1.),
        corner(1., 1.),
        corner(-1., 1.),
    ];
    let inside = |x: f64, y: f64| {
        let mut sign = 0.0;
        for e in 0..4 {
            let (a, b) = (quad[e], quad[(e + 1) % 4]);
            let cross = (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0);
            if sign == 0.0 {
                sign = cross.signum();
            } else if cross.signum() != sign {
                return false;
            }
        }
        true
    };
    let mut checked = 0;
    let mut holes = Vec::new();
    for y in 0..h {
        for x in 0..w {
            // The pixel and a one-pixel margin lie inside the quad.
            let (x0, y0, x1, y1) = (
                x as f64 - 1.0,
                y as f64 - 1.0,
                x as f64 + 2.0,
                y as f64 + 2.0,
            );
            if inside(x0, y0) && inside(x1, y0) && inside(x0, y1) && inside(x1, y1) {
                checked += 1;
                let v = a[(y * w + x) as usize];
                if v != 1.0 {
                    holes.push((x, y, v));
                }
            }
        }
    }
    assert!(
        holes.is_empty(),
        "{} pixels show background: {holes:?}",
        holes.len()
    );
    assert!(checked > 2000, "only {checked} interior pixels");
}

/// Vertex-class colour on a bicubic patch follows the patch's own basis; varying colour
/// is bilinear in the corners. A constant-colour plane makes both visible in the image.
#[test]
fn vertex_and_varying_colour_interpolate_by_their_class() {
    let n = 32;
    let mut p = String::new();
    let mut vertex_cs = String::new();
    let bez = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
    for j in 0..4 {
        for i in 0..4 {
            p += &format!("{} {} 0  ", bez[i] * 2.0 - 1.0, bez[j] * 2.0 - 1.0);
            // Red is u^3 in Bezier form: only the last column is 1.
            let r = if i == 3 { 1.0 } else { 0.0 };
            vertex_cs += &format!("{r} 0 0  ");
        }
    }
    let render = |cs: &str| {
        let src = format!("{}Patch \"bicubic\" \"P\" [{p}] {cs}\nWorldEnd\n", ortho(n));
        render_ok(&src, 1)
    };
    let f = render(&format!("\"vertex color Cs\" [{vertex_cs}]"));
    let g = render("\"varying color Cs\" [0 0 0  1 0 0  0 0 0  1 0 0]");
    for x in 0..n {
        let u = (x as f64 + 0.5) / n as f64;
        let red_f = f.result.image.rgba[(n / 2 * n + x) as usize][0] as f64;
        let red_g = g.result.image.rgba[(n / 2 * n + x) as usize][0] as f64;
        // Shading is per micropolygon, so allow a micropolygon's worth of slope.
        assert!((red_f - u.powi(3)).abs() < 0.05, "vertex at u={u}: {red_f}");
        assert!((red_g - u).abs() < 0.05, "varying at u={u}: {red_g}");
    }
}

#[test]
fn bad_patches_are_located_errors() {
    let cases = [
        ("Patch \"bicubic\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]", "16"),
        (
            "Patch \"trilinear\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
            "unknown patch type",
        ),
        (
            "PatchMesh \"bicubic\" 5 \"nonperiodic\" 4 \"nonperiodic\" \"P\" [0 0 0]",
            "4 plus a multiple",
        ),
        (
            "PatchMesh \"bilinear\" 2 \"sometimes\" 2 \"nonperiodic\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
            "wrap mode",
        ),
        (
            "NuPatch 2 2 [0 0 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
            "uknot",
        ),
        (
            "NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pw\" [0 0 0 1 1 0 0 0 0 1 0 1 1 1 0 1]",
            "weight",
        ),
        (
            "NuPatch 2 2 [0 0 1 1] 0.5 0.2 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
            "umin",
        ),
        (
            "NuPatch 2 40 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
            "uorder 40 is more than 32",
        ),
    ];
    for (req, want) in cases {
        let src = format!("WorldBegin\n{req}\nWorldEnd\n");
        let (_, d) = streak::session::render_rib(src.as_bytes(), "bad.rib", 1);
        let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
        assert_eq!(d.errors, 1, "{req}: {msgs:?}");
        assert!(
            msgs.iter()
                .any(|m| m.contains(want) && m.contains("bad.rib:2")),
            "{req}: {msgs:?}"
        );
    }
}

/// The teapot (Geometry "teapot") against a point cloud of its own patches evaluated by
/// their Bernstein sums: pixels deep inside the cloud's silhouette are fully covered (no
/// cracks between the 32 patches), pixels far outside it are empty.
#[test]
fn teapot_matches_its_bernstein_evaluation() {
    let bern = |t: f64| {
        let s = 1.0 - t;
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
    };
    let (w, h) = (160usize, 120usize);
    // Two views, as camera-space maps of object points (RIB row-vector matrices).
    type View = ([f64; 16], fn([f64; 3]) -> [f64; 3]);
    let views: [View; 2] = [
        (
            [
                1., 0., 0., 0., 0., 0., -1., 0., 0., 1., 0., 0., 0., -1.5, 10., 1.,
            ],
            |p| [p[0], p[2] - 1.5, -p[1] + 10.0],
        ),
        (
            [
                1., 0., 0., 0., 0., 1., 0., 0., 0., 0., -1., 0., 0., 0., 10., 1.,
            ],
            |p| [p[0], p[1], -p[2] + 10.0],
        ),
    ];
    for (matrix, map) in views {
        let mut cloud = vec![0u32; w * h];
        let n = 300;
        for i in 0..32 {
            let cp = streak::internals::ri::teapot::patch_points(i);
            for b in 0..=n {
                let bv = bern(b as f64 / n as f64);
                for a in 0..=n {
                    let bu = bern(a as f64 / n as f64);
                    let mut p = [0.0; 3];
                    for (k, q) in cp.iter().enumerate() {
                        let wgt = bu[k % 4] * bv[k / 4];
                        for c in 0..3 {
                            p[c] += wgt * q[c];
                        }
                    }
                    let c = map(p);
                    let (x, y) = ((c[0] + 4.0) / 8.0 * w as f64, (3.0 - c[1]) / 6.0 * h as f64);
                    if x >= 0.0 && y >= 0.0 && (x as usize) < w && (y as usize) < h {
                        cloud[y as usize * w + x as usize] += 1;
                    }
                }
            }
        }
        let m = matrix.map(|x| x.to_string()).join(" ");
        let src = format!(
            "Format {w} {h} 1\nProjection \"orthographic\"\nScreenWindow -4 4 -3 3\nPixelSamples 4 4\n\
             PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nConcatTransform [{m}]\nGeometry \"teapot\"\nWorldEnd\n"
        );
        let f = render_ok(&src, 2);
        let a = alpha(&f);
        let around = |x: usize, y: usize, pred: &dyn Fn(u32) -> bool| {
            (0..25).all(|k| pred(cloud[(y + k / 5 - 2) * w + x + k % 5 - 2]))
        };
        let (mut solid, mut empty) = (0, 0);
        for y in 2..h - 2 {
            for x in 2..w - 2 {
                let v = a[y * w + x];
                if around(x, y, &|c| c > 0) {
                    solid += 1;
                    assert_eq!(
                        v, 1.0,
                        "pixel ({x}, {y}) inside the teapot shows background"
                    );
                } else if around(x, y, &|c| c == 0) {
                    empty += 1;
                    assert_eq!(v, 0.0, "pixel ({x}, {y}) outside the teapot is covered");
                }
            }
        }
        assert!(
            solid > 3000 && empty > 5000,
            "{solid} solid, {empty} empty pixels"
        );
    }
}

#[test]
fn unknown_geometry_warns_and_is_skipped() {
    let (frames, d) = streak::session::render_rib(
        b"WorldBegin\nGeometry \"dodecahedron\"\nWorldEnd\n",
        "g.rib",
        1,
    );
    assert_eq!(d.errors, 0);
    assert!(
        d.items
            .iter()
            .any(|x| x.message.contains("unknown geometry \"dodecahedron\""))
    );
    assert!(alpha(&frames[0]).iter().all(|&a| a == 0.0));
}

/// Degenerate and extreme patches finish with finite pixels: every control point the
/// same, a patch collapsed to a line, one at 1e30 and one at 1e-6, a NuPatch whose spans
/// all have zero length but one, and a patch through the eye plane.
#[test]
fn degenerate_patches_render_finitely() {
    let grid = |f: &dyn Fn(usize, usize) -> [f64; 3]| {
        let mut p = String::new();
        for j in 0..4 {
            for i in 0..4 {
                let q = f(i, j);
                p += &format!("{} {} {}  ", q[0], q[1], q[2]);
            }
        }
        format!("Patch \"bicubic\" \"P\" [{p}]")
    };
    let cases = [
        grid(&|_, _| [0.1, 0.2, 0.0]),
        grid(&|i, _| [i as f64 * 0.3 - 0.5, 0.0, 0.0]),
        grid(&|i, j| [i as f64 * 1e30, j as f64 * 1e30, 1e29]),
        grid(&|i, j| [i as f64 * 1e-6, j as f64 * 1e-6, 0.0]),
        grid(&|i, j| [i as f64 - 1.5, 0.3 * j as f64 - 0.5, j as f64 * 3.0 - 5.5]),
        "NuPatch 4 3 [0 0 0 1 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [-1 -1 0 0 -1 0.5 1 -1 0 1 -0.5 0  -1 1 0 0 1 0.5 1 1 0 1 1.5 0]".into(),
    ];
    for geo in cases {
        let src = format!(
            "Format 48 36 1\nProjection \"perspective\" \"fov\" [50]\nPixelSamples 2 2\nWorldBegin\n\
             Surface \"matte\"\nLightSource \"distantlight\" 1\nTranslate 0 0 5\n{geo}\nWorldEnd\n"
        );
        let (frames, d) = streak::session::render_rib(src.as_bytes(), "d.rib", 2);
        assert_eq!(d.errors, 0, "{geo}: {:?}", d.items);
        assert_finite(&frames[0]);
    }
}
