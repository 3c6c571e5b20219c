//! The moving hider's paths draw the same image: `Hider "hidden" "motionpaths"` narrows
//! which paths may serve a grid (all; lean without the sheared index; general only), and
//! on random moving scenes every choice must record the same hits, so give byte-identical
//! images.

use streak::internals::sample::Rng;

use crate::common::{alpha, render_ok};

/// A random moving scene of a few quads and spheres, 64x48 at 3x3 samples: two-key
/// slides (some fast, some along the view axis rushing at the eye), turns that need
/// sub-keys, deforming polygons with 2 to 8 keys, and moving cameras.
fn random_scene(rng: &mut Rng) -> String {
    let mut r = || rng.next_f32();
    let mut s = String::from(
        "Format 64 48 1\nPixelSamples 3 3\nPixelFilter \"box\" 1 1\n\
         Projection \"perspective\" \"fov\" [45]\nShutter 0 1\n",
    );
    let pick = r();
    if pick < 0.3 {
        // The camera pans or slides.
        let turn = 40.0 * (r() - 0.5);
        s += &format!("MotionBegin [0 1] Rotate 0 0 1 0 Rotate {turn} 0 1 0 MotionEnd\n");
    } else if pick < 0.45 {
        let d = 3.0 * (r() - 0.5);
        s += &format!("MotionBegin [0 1] Translate 0 0 0 Translate {d} 0 0 MotionEnd\n");
    }
    s += "WorldBegin\nSurface \"constant\"\n";
    let shapes = 2 + (r() * 4.0) as usize;
    for _ in 0..shapes {
        let (x, y, z) = (4.0 * (r() - 0.5), 3.0 * (r() - 0.5), 3.0 + 5.0 * r());
        s += &format!(
            "AttributeBegin\nColor [{} {} {}]\n",
            0.2 + 0.8 * r(),
            0.2 + 0.8 * r(),
            0.2 + 0.8 * r()
        );
        if r() < 0.15 {
            s += "Sides 1\n";
        }
        let kind = r();
        if kind < 0.35 {
            // Two keys: a slide, fast or slow, or a rush towards the eye.
            let (dx, dy) = (4.0 * (r() - 0.5), 2.0 * (r() - 0.5));
            let dz = if r() < 0.3 {
                0.1 - z
            } else {
                2.0 * (r() - 0.5)
            };
            s += &format!(
                "MotionBegin [0 1] Translate {x} {y} {z} Translate {} {} {} MotionEnd\n",
                x + dx,
                y + dy,
                z + dz
            );
        } else if kind < 0.6 {
            // A turn about a tilted axis, fast enough for sub-keys.
            let turn = 200.0 * r();
            s += &format!(
                "Translate {x} {y} {z}\nMotionBegin [0 1] Rotate 0 0.3 1 0.2 Rotate {turn} 0.3 1 0.2 MotionEnd\n"
            );
        } else {
            s += &format!("Translate {x} {y} {z}\n");
        }
        if r() < 0.5 {
            s += &format!("Sphere {} -1 1 360\n", 0.3 + 0.7 * r());
        } else {
            // A quad deforming over 2 to 8 keys at uneven times.
            let keys = 2 + (r() * 7.0) as usize;
            let mut times: Vec<f32> = (0..keys).map(|_| r()).collect();
            times.sort_by(f32::total_cmp);
            times[0] = 0.0;
            times[keys - 1] = 1.0;
            times.dedup();
            let list: Vec<String> = times.iter().map(|t| t.to_string()).collect();
            s += &format!("MotionBegin [{}]\n", list.join(" "));
            for _ in &times {
                let c: Vec<String> = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                    .iter()
                    .map(|[cx, cy]| {
                        format!(
                            "{} {} {}",
                            cx * (0.5 + r()),
                            cy * (0.5 + r()),
                            0.8 * (r() - 0.5)
                        )
                    })
                    .collect();
                s += &format!("Polygon \"P\" [{}]\n", c.join("  "));
            }
            s += "MotionEnd\n";
        }
        s += "AttributeEnd\n";
    }
    s + "WorldEnd\n"
}

fn with_paths(src: &str, paths: &str) -> String {
    src.replace(
        "WorldBegin\n",
        &format!("Hider \"hidden\" \"motionpaths\" \"{paths}\"\nWorldBegin\n"),
    )
}

/// What rendering one scene with each choice of paths showed.
struct PathsSeen {
    /// Pixels the scene covers.
    covered: usize,
    /// The lean path made other sample tests than the general one: it served some grid.
    lean_differs: bool,
    /// The sheared index served some micropolygon.
    index_used: bool,
}

/// Renders `src` with every choice of moving paths and requires byte-identical images,
/// and that only the default choice uses the sheared index.
fn paths_agree(src: &str, case: usize) -> PathsSeen {
    let all = render_ok(&with_paths(src, "all"), 2);
    let lean = render_ok(&with_paths(src, "lean"), 2);
    let general = render_ok(&with_paths(src, "general"), 2);
    for (name, other) in [("lean", &lean), ("general", &general)] {
        assert!(
            all.result.image == other.result.image,
            "case {case}: \"{name}\" draws a different image from \"all\":\n{src}"
        );
    }
    let (ca, cl, cg) = (
        &all.result.counts,
        &lean.result.counts,
        &general.result.counts,
    );
    assert_eq!(cl.moving_frame_micropolygons, 0, "case {case}");
    assert_eq!(cg.moving_frame_micropolygons, 0, "case {case}");
    PathsSeen {
        covered: alpha(&all).iter().filter(|&&a| a > 0.0).count(),
        lean_differs: cl.sample_tests != cg.sample_tests,
        index_used: ca.moving_frame_micropolygons > 0,
    }
}

#[test]
fn every_moving_path_records_the_same_hits_on_random_scenes() {
    let mut rng = Rng::new(2024);
    let (mut covered, mut lean_differs, mut index_used) = (0usize, 0usize, 0usize);
    for case in 0..24 {
        let src = random_scene(&mut rng);
        let seen = paths_agree(&src, case);
        covered += seen.covered;
        lean_differs += usize::from(seen.lean_differs);
        index_used += usize::from(seen.index_used);
    }
    // The comparison means something only if the scenes are drawn and the paths differ:
    // the lean path served some grids the general one took, and the index served some.
    assert!(covered > 10_000, "{covered} pixels covered in all");
    assert!(
        lean_differs >= 8,
        "the lean path differed in {lean_differs} scenes"
    );
    assert!(
        index_used >= 4,
        "the sheared index served {index_used} scenes"
    );
}

/// A random scene whose every moving thing has three to six keys: spheres on paths that
/// wander in depth (as the grid100 reference's do), some fast enough to cross the frame,
/// some of them one-sided, under a camera that is still or whip-pans over several keys.
fn multi_key_scene(rng: &mut Rng) -> String {
    let mut r = || rng.next_f32();
    let mut s = String::from(
        "Format 64 48 1\nPixelSamples 3 3\nPixelFilter \"box\" 1 1\n\
         Projection \"perspective\" \"fov\" [45]\nShutter 0 1\n",
    );
    let keys = |r: &mut dyn FnMut() -> f32| {
        let n = 3 + (r() * 4.0) as usize;
        let mut t: Vec<f32> = (0..n).map(|k| k as f32 / (n - 1) as f32).collect();
        for key in &mut t[1..n - 1] {
            *key += 0.4 * (r() - 0.5) / (n - 1) as f32;
        }
        t
    };
    let list = |t: &[f32]| {
        t.iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    if r() < 0.4 {
        let t = keys(&mut r);
        let turn = 60.0 * (r() - 0.5);
        let rotations: Vec<String> = t
            .iter()
            .map(|&k| format!("Rotate {} 0 1 0", turn * k))
            .collect();
        s += &format!(
            "MotionBegin [{}] {} MotionEnd\n",
            list(&t),
            rotations.join(" ")
        );
    }
    s += "WorldBegin\nSurface \"constant\"\n";
    for _ in 0..2 + (r() * 4.0) as usize {
        s += &format!(
            "AttributeBegin\nColor [{} {} {}]\n",
            0.2 + 0.8 * r(),
            0.2 + 0.8 * r(),
            0.2 + 0.8 * r()
        );
        if r() < 0.3 {
            s += "Sides 1\n";
        }
        let t = keys(&mut r);
        let reach = if r() < 0.3 { 3.0 } else { 0.6 };
        let (mut x, mut y, mut z) = (3.0 * (r() - 0.5), 2.0 * (r() - 0.5), 3.0 + 4.0 * r());
        let mut moves = Vec::new();
        for _ in &t {
            moves.push(format!("Translate {x} {y} {z}"));
            x += reach * (r() - 0.5);
            y += reach * (r() - 0.5);
            z = (z + 1.5 * (r() - 0.5)).max(1.0);
        }
        s += &format!(
            "MotionBegin [{}] {} MotionEnd\nSphere {} -1 1 360\nAttributeEnd\n",
            list(&t),
            moves.join(" "),
            0.3 + 0.6 * r()
        );
    }
    s + "WorldEnd\n"
}

/// Grids with more than two keys take the lean path segment by segment (and the sheared
/// index in the segments a grid follows a moving frame through), each segment owning just
/// the samples of its own times: every choice of paths draws the same image.
#[test]
fn every_moving_path_records_the_same_hits_on_multi_key_scenes() {
    let mut rng = Rng::new(77);
    let (mut covered, mut lean_differs, mut index_used) = (0usize, 0usize, 0usize);
    for case in 0..16 {
        let src = multi_key_scene(&mut rng);
        let seen = paths_agree(&src, case);
        covered += seen.covered;
        lean_differs += usize::from(seen.lean_differs);
        index_used += usize::from(seen.index_used);
    }
    assert!(covered > 8_000, "{covered} pixels covered in all");
    assert!(
        lean_differs >= 12,
        "the lean path differed in {lean_differs} scenes"
    );
    assert!(
        index_used >= 8,
        "the sheared index served {index_used} scenes"
    );
}

#[test]
fn an_unknown_motion_path_choice_is_an_error_that_names_the_choices() {
    let src = "Hider \"hidden\" \"motionpaths\" \"fastest\"\nWorldBegin\nWorldEnd\n";
    let (_, d) = streak::session::render_rib(src.as_bytes(), "paths.rib", 1);
    let errors = crate::common::errors(&d);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains("paths.rib:1:")
            && errors[0].contains("\"fastest\"")
            && errors[0].contains("all, lean, general"),
        "{}",
        errors[0]
    );
}
