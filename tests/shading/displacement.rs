//! Displacement shaders move P and recompute N; `displacementbound` grows the bounds.

use streak::session::{RenderedFrame, render_rib};

const LIFT: &str = "displacement lift(float amount = 0; float wave = 0;) {
    normal Nf = normalize(faceforward(N, I));
    P += (amount + wave * sin(2 * PI * s)) * Nf;
    N = calculatenormal(P);
}";

fn render(dir: &std::path::Path, body: &str, res: u32) -> RenderedFrame {
    let src = format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat {res} {res} 1\nPixelSamples 4 4\n\
         Projection \"perspective\" \"fov\" [40]\nWorldBegin\n{body}\nWorldEnd\n",
        dir.display()
    );
    let (mut frames, d) = render_rib(src.as_bytes(), "test.rib", 1);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(d.errors, 0, "{msgs:?}");
    frames.remove(0)
}

fn shader_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("lift.sl"), LIFT).unwrap();
    dir
}

const PLANE: &str = "Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]";

/// Pixels covered (the sum of alpha).
fn coverage(f: &RenderedFrame) -> f64 {
    f.result.image.rgba.iter().map(|p| p[3] as f64).sum()
}

#[test]
fn a_lifted_plane_covers_the_area_of_the_nearer_plane() {
    let dir = shader_dir();
    let res = 64u32;
    // Half the image spans tan(20 deg) at unit distance.
    let px = |z: f64| (res as f64 / 2.0) / (z * 20f64.to_radians().tan());
    for d in [0.0, 0.5, 1.0] {
        let f = render(
            dir.path(),
            &format!(
                "Attribute \"displacementbound\" \"sphere\" [{d}]\nDisplacement \"lift\" \"amount\" [{d}]\n\
                 Surface \"constant\"\nTranslate 0 0 5\n{PLANE}"
            ),
            res,
        );
        let side = 2.0 * px(5.0 - d);
        let want = side * side;
        let got = coverage(&f);
        assert!(
            (got - want).abs() < 0.01 * want,
            "lift {d}: {got} px, want {want}"
        );
    }
}

#[test]
fn a_sine_displaced_plane_has_the_exact_silhouette() {
    let dir = shader_dir();
    let res = 96u32;
    let a = 1.0;
    let f = render(
        dir.path(),
        &format!(
            "Attribute \"displacementbound\" \"sphere\" [{a}]\nDisplacement \"lift\" \"wave\" [{a}]\n\
             Surface \"constant\"\nTranslate 0 0 5\n{PLANE}"
        ),
        res,
    );
    let tan = 20f64.to_radians().tan();
    let img = &f.result.image;
    // Column X (in units of tan(20 deg) at unit distance): the s whose displaced edge
    // projects there, found by bisection on x/z, which rises with s.
    let mut checked = 0;
    for col in (12..84).step_by(2) {
        let x_img = ((col as f64 + 0.5) / res as f64 * 2.0 - 1.0) * tan;
        let proj = |s: f64| (2.0 * s - 1.0) / (5.0 - a * (2.0 * std::f64::consts::PI * s).sin());
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if proj(mid) < x_img {
                lo = mid
            } else {
                hi = mid
            }
        }
        let s = 0.5 * (lo + hi);
        // Near its left and right edges a column is only partly covered.
        if !(0.08..0.92).contains(&s) {
            continue;
        }
        checked += 1;
        let z = 5.0 - a * (2.0 * std::f64::consts::PI * s).sin();
        // The plane spans y in [-1, 1]: 2 / z at unit distance, in pixels.
        let want = 2.0 / z / tan * res as f64 / 2.0;
        let got: f64 = (0..res as usize)
            .map(|row| img.rgba[row * res as usize + col][3] as f64)
            .sum();
        assert!(
            (got - want).abs() < 0.3,
            "column {col}: {got} px, want {want}"
        );
    }
    assert!(checked > 20, "{checked}");
}

/// Wide enough for many buckets across the sphere.
const W: usize = 160;

#[test]
fn displacement_within_its_bound_loses_nothing_at_bucket_edges() {
    // A sphere pushed out by 1 is a sphere of radius 2: with the bound given, its
    // coverage is that sphere's, bucket by bucket. (Without it, the buckets that only the
    // displaced surface reaches never see the sphere.)
    let dir = shader_dir();
    let body = |disp: &str, r: f64| {
        format!("{disp}Surface \"constant\"\nTranslate 0 0 8\nSphere {r} -{r} {r} 360")
    };
    let grown = render(
        dir.path(),
        &body(
            "Attribute \"displacementbound\" \"sphere\" [1]\nDisplacement \"lift\" \"amount\" [1]\n",
            1.0,
        ),
        W as u32,
    );
    let big = render(dir.path(), &body("", 2.0), W as u32);
    let (a, b) = (&grown.result.image.rgba, &big.result.image.rgba);
    let cov = |img: &[[f32; 4]]| img.iter().map(|p| p[3] as f64).sum::<f64>();
    assert!(
        (cov(a) - cov(b)).abs() < 0.01 * cov(b),
        "{} vs {}",
        cov(a),
        cov(b)
    );
    // Every pixel well inside the big sphere is covered: no grid lost at a bucket edge.
    let w = W;
    let mut inside = 0;
    for y in 1..w - 1 {
        for x in 1..w - 1 {
            let all = (0..9).all(|k| b[(y + k / 3 - 1) * w + x + k % 3 - 1][3] >= 0.999);
            if all {
                inside += 1;
                assert!(
                    a[y * w + x][3] > 0.999,
                    "pixel {x},{y}: {}",
                    a[y * w + x][3]
                );
            }
        }
    }
    assert!(inside > 5000, "{inside}");
}

#[test]
fn displacement_beyond_its_bound_is_warned_about() {
    let dir = shader_dir();
    let rib = dir.path().join("scene.rib");
    std::fs::write(
        &rib,
        format!(
            "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 32 32 1\nDisplay \"{}\" \"file\" \"rgba\"\n\
             Projection \"perspective\" \"fov\" [40]\nWorldBegin\nDisplacement \"lift\" \"amount\" [0.5]\n\
             Surface \"constant\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n",
            dir.path().display(),
            dir.path().join("out.exr").display()
        ),
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args(["render", rib.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(
        err.matches("beyond its displacementbound").count(),
        1,
        "{err}"
    );
}

#[test]
fn a_displaced_moving_plane_blurs_as_the_nearer_moving_plane() {
    // Lifting a plane by 1 towards the eye gives the plane one unit nearer; both move
    // the same way during the shutter, so their blurred images agree.
    let dir = shader_dir();
    let body = |disp: &str, z: f64| {
        format!(
            "{disp}Surface \"constant\"\nTranslate 0 0 {z}\n\
             MotionBegin [0 1]\nTranslate -0.3 0 0\nTranslate 0.3 0 0\nMotionEnd\n{PLANE}"
        )
    };
    let src = |b: String| {
        format!(
            "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat 64 64 1\nPixelSamples 6 6\n\
             Shutter 0 1\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\n{b}\nWorldEnd\n",
            dir.path().display()
        )
    };
    let lifted = src(body(
        "Attribute \"displacementbound\" \"sphere\" [1]\nDisplacement \"lift\" \"amount\" [1]\n",
        5.0,
    ));
    let near = src(body("", 4.0));
    let r = |s: String| {
        let (mut f, d) = render_rib(s.as_bytes(), "test.rib", 1);
        let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
        assert_eq!(d.errors, 0, "{msgs:?}");
        f.remove(0)
    };
    let (a, b) = (r(lifted), r(near));
    let cov = |f: &RenderedFrame| coverage(f);
    assert!(
        (cov(&a) - cov(&b)).abs() < 0.01 * cov(&b),
        "{} vs {}",
        cov(&a),
        cov(&b)
    );
    // Blurred: some pixels are partly covered, and the two agree pixel by pixel up to
    // the sampling noise of the shutter.
    let partial = a
        .result
        .image
        .rgba
        .iter()
        .filter(|p| p[3] > 0.05 && p[3] < 0.95)
        .count();
    assert!(partial > 100, "{partial}");
    let worst = a
        .result
        .image
        .rgba
        .iter()
        .zip(&b.result.image.rgba)
        .map(|(p, q)| (p[3] - q[3]).abs())
        .fold(0.0, f32::max);
    assert!(worst < 0.15, "largest alpha difference {worst}");
}
