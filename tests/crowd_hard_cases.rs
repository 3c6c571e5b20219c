//! Hard cases at crowd scale: walking characters (DelayedReadArchive procedurals with
//! five-key limb swings) in the places a crowd render goes wrong. Each must finish with
//! finite pixels, bounded work (no bucket spends its node budget) and what the geometry
//! says on screen.

mod common;

use std::fmt::Write;
use std::path::Path;

use streak::session::{RenderedFrame, render_rib};

/// A character about 1.45 units tall standing on y = 0: head, body and two legs that
/// swing back and forth about the hip through five keys.
const CHARACTER: &str = "AttributeBegin\nTranslate 0 1.2 0\nSphere 0.2 -0.2 0.2 360\nAttributeEnd\n\
AttributeBegin\nTranslate 0 0.5 0\nRotate -90 1 0 0\nCylinder 0.15 0 0.6 360\nAttributeEnd\n\
AttributeBegin\nTranslate 0.08 0.5 0\nMotionBegin [0 0.25 0.5 0.75 1]\nRotate -30 1 0 0\nRotate 0 1 0 0\nRotate 30 1 0 0\nRotate 0 1 0 0\nRotate -30 1 0 0\nMotionEnd\nRotate 90 1 0 0\nCylinder 0.06 0 0.5 360\nAttributeEnd\n\
AttributeBegin\nTranslate -0.08 0.5 0\nMotionBegin [0 0.25 0.5 0.75 1]\nRotate 30 1 0 0\nRotate 0 1 0 0\nRotate -30 1 0 0\nRotate 0 1 0 0\nRotate 30 1 0 0\nMotionEnd\nRotate 90 1 0 0\nCylinder 0.06 0 0.5 360\nAttributeEnd\n";

/// The character's bound: the legs swing 30 degrees of a 0.5 leg, 0.25 forward and back.
const BOUND: &str = "[-0.3 0.3 0 1.45 -0.3 0.3]";

fn write_character(dir: &Path) -> String {
    let p = dir.join("character.rib");
    std::fs::write(&p, CHARACTER).unwrap();
    p.to_string_lossy().into_owned()
}

/// One character at `at`, walking by `step` over the shutter.
fn character(out: &mut String, file: &str, at: [f64; 3], step: [f64; 3]) {
    let _ = writeln!(
        out,
        "AttributeBegin\nTranslate {} {} {}\nMotionBegin [0 1] Translate 0 0 0 Translate {} {} {} MotionEnd\nProcedural \"DelayedReadArchive\" [\"{file}\"] {BOUND}\nAttributeEnd",
        at[0], at[1], at[2], step[0], step[1], step[2]
    );
}

fn frame(w: u32, h: u32, world: &str) -> String {
    format!(
        "Format {w} {h} 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 3 3\nShutter 0 1\nWorldBegin\nLightSource \"ambientlight\" 1 \"intensity\" [1]\nSurface \"matte\"\n{world}WorldEnd\n"
    )
}

fn render(src: &str, dir: &Path) -> RenderedFrame {
    let (mut frames, d) = render_rib(src.as_bytes(), &dir.join("crowd.rib").to_string_lossy(), 2);
    assert_eq!(d.errors, 0, "{:?}", common::errors(&d));
    let f = frames.remove(0);
    common::assert_finite(&f);
    assert_eq!(
        f.result.counts.budget_skipped, 0,
        "a bucket spent its node budget"
    );
    f
}

fn covered(f: &RenderedFrame) -> f64 {
    common::alpha(f).iter().map(|&a| a as f64).sum()
}

#[test]
fn characters_walking_through_the_eye_plane_past_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_character(dir.path());
    let mut world = String::new();
    // A row of characters walking from in front of the camera to behind it, just beside
    // it, and one walking straight through the eye.
    for i in 0..8 {
        let x = -1.2 + 0.35 * i as f64;
        character(&mut world, &file, [x, -0.9, 1.5], [0.0, 0.0, -3.0]);
    }
    character(&mut world, &file, [0.0, -0.7, 2.0], [0.0, 0.0, -4.0]);
    let f = render(&frame(96, 64, &world), dir.path());
    // They sweep past the lens, so they cover much of the frame for part of the shutter.
    assert!(covered(&f) > 0.05 * 96.0 * 64.0, "{}", covered(&f));
}

#[test]
fn a_character_far_away_is_a_pixel_or_less() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_character(dir.path());
    let mut world = String::new();
    character(&mut world, &file, [0.0, 0.0, 1e5], [100.0, 0.0, 0.0]);
    let f = render(&frame(64, 48, &world), dir.path());
    // 1.45 units tall at 1e5 units is 1.45e-5 of the distance: about 1e-3 of a pixel
    // across at this fov, so it covers well under one pixel, but is not lost as NaN.
    let c = covered(&f);
    assert!(c < 1.0, "{c}");
}

#[test]
fn a_walk_that_turns_more_than_a_full_circle_in_the_shutter() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_character(dir.path());
    // The character is carried round a circle of radius 2 about the view axis, one and a
    // half turns within the shutter (five keys of 135 degrees).
    let world = format!(
        "Translate 0 0 10\nAttributeBegin\nMotionBegin [0 0.25 0.5 0.75 1]\nRotate 0 0 0 1\nRotate 135 0 0 1\nRotate 270 0 0 1\nRotate 405 0 0 1\nRotate 540 0 0 1\nMotionEnd\nTranslate 2 0 0\nProcedural \"DelayedReadArchive\" [\"{file}\"] {BOUND}\nAttributeEnd\n"
    );
    let f = render(&frame(64, 64, &world), dir.path());
    // Its streak is a ring about the centre: the centre pixel is empty, and pixels at
    // radius 2 units on all four sides are touched.
    let a = common::alpha(&f);
    assert_eq!(a[32 * 64 + 32], 0.0, "the centre is not on the path");
    // 2 units at distance 10 with fov 40: 2 / (10 tan 20deg) * 32 = 17.6 pixels out.
    for (x, y) in [(50usize, 32usize), (14, 32), (32, 14), (32, 50)] {
        let a = &a;
        let near: f32 = (y - 3..=y + 3)
            .flat_map(|yy| (x - 3..=x + 3).map(move |xx| a[yy * 64 + xx]))
            .sum();
        assert!(near > 0.0, "nothing on the path near ({x}, {y})");
    }
}

#[test]
fn a_hundred_thousand_characters_inside_one_buckets_view() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_character(dir.path());
    let mut world = String::with_capacity(100_000 * 160);
    // A far-off wall of 100,000 characters, 400 across and 250 high, all inside the bucket
    // of pixels 32 to 47 in x and y: at distance 2000 a pixel is 2000 tan(20 deg) / 32 =
    // 22.7 units, so the wall (120 by 125 units, centred 182 units right of and below the
    // view axis) spans pixels 37 to 43 across and about 37 to 43 down.
    for i in 0..100_000 {
        let (gx, gy) = ((i % 400) as f64, (i / 400) as f64);
        character(
            &mut world,
            &file,
            [122.0 + 0.3 * gx, -120.0 - 0.5 * gy, 2000.0],
            [0.2, 0.0, 0.0],
        );
    }
    let src = format!(
        "Format 64 64 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 2 2\nShutter 0 1\nOption \"limits\" \"bucketsize\" [16 16]\nWorldBegin\nSurface \"constant\"\n{world}WorldEnd\n"
    );
    let f = render(&src, dir.path());
    let c = &f.result.counts;
    // Every character is created; only what reaches a bucket expands, and none is lost.
    assert_eq!(c.procs_created, 100_000);
    assert!(c.procs_expanded <= c.procs_created);
    assert!(covered(&f) > 0.0);
    // Nothing is drawn outside that bucket.
    let a = common::alpha(&f);
    for y in 0..64 {
        for x in 0..64 {
            if !((32..48).contains(&x) && (32..48).contains(&y)) {
                assert_eq!(a[y * 64 + x], 0.0, "pixel ({x}, {y})");
            }
        }
    }
    // Memory: the scene's text (16 MB) and 100,000 waiting procedurals are held for the
    // whole frame (about 150 MB); the bucket must hold one character's expansion at a
    // time. Expanding every character before drawing any, or keeping each diced part
    // until the bucket ends, holds all 400,000 parts at once: about 1.1 GB. The peak is
    // the whole test process's, shared with this file's other tests, which are small.
    let peak = peak_rss_bytes();
    assert!(
        peak < 500_000_000,
        "peak RSS {} MB: the bucket held too much of the crowd at once",
        peak / 1_000_000
    );
}

/// This process's peak resident set (VmHWM in /proc/self/status), in bytes.
fn peak_rss_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/self/status");
    kb * 1024
}
