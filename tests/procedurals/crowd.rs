//! The walking crowd (`streak crowd`, the `streak-figures` helper, `plugins/crowd`): the
//! three variants give the same image, their bounds pass `check-bounds`, a bound that
//! misses a key segment is caught, the geometry stays in its bounds at any shutter time,
//! the layout is deterministic, and bad input is an error that says so.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use proptest::prelude::*;
use streak::crowd::helper_reply;
use streak::internals::crowd::character::{
    Coverage, Part, character_bound, part_box, part_surface_point, posed_parts,
};
use streak::internals::crowd::layout::{CrowdSpec, placements};
use streak::internals::crowd::walk::{self, PHASE_CLASSES, pose};

fn bin_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_streak"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The plugin, built by cargo into the folder beside `streak` (a plain `cargo test` builds
/// only its unit-test harness, so the test builds the library itself, once).
fn plugin() -> PathBuf {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT
        .get_or_init(|| {
            let o = std::process::Command::new(env!("CARGO"))
                .args(["build", "--release", "--locked", "-p", "streak-crowd"])
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let so = bin_dir().join("libstreak_crowd.so");
            assert!(so.is_file(), "{} was not built", so.display());
            so
        })
        .clone()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Writes a small crowd into `dir`; `extra` flags replace the defaults of the same name.
fn generate(dir: &Path, extra: &[&str]) -> Output {
    plugin();
    let mut flags: Vec<(&str, &str)> = vec![
        ("--characters", "30"),
        ("--seed", "7"),
        ("--spread", "5"),
        ("--width", "192"),
        ("--height", "108"),
        ("--out", "."),
    ];
    let mut switches = Vec::new();
    let mut it = extra.iter();
    while let Some(&f) = it.next() {
        if f == "--wrong-bound" {
            switches.push(f);
            continue;
        }
        let v = *it.next().unwrap();
        match flags.iter_mut().find(|(k, _)| *k == f) {
            Some(slot) => slot.1 = v,
            None => flags.push((f, v)),
        }
    }
    let kv: Vec<String> = flags.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let mut args = vec!["crowd"];
    args.extend(kv.iter().map(String::as_str));
    args.extend(switches);
    crate::common::streak(&args, dir)
}

const VARIANTS: [&str; 3] = [
    "crowd-dra.rib",
    "crowd-runprogram.rib",
    "crowd-dynamicload.rib",
];

fn rgba(path: &Path) -> Vec<u8> {
    image::open(path).unwrap().to_rgba8().into_raw()
}

#[test]
fn the_archive_helper_and_plugin_crowds_render_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let o = generate(dir.path(), &[]);
    assert!(o.status.success(), "{}", text(&o));
    let mut images = Vec::new();
    for (i, v) in VARIANTS.iter().enumerate() {
        let png = format!("v{i}.png");
        let json = format!("v{i}.json");
        let o = crate::common::streak(
            &["render", v, "-o", &png, "--stats-json", &json],
            dir.path(),
        );
        assert!(o.status.success(), "{v}: {}", text(&o));
        let stats = std::fs::read_to_string(dir.path().join(&json)).unwrap();
        assert!(!stats.contains("\"expanded\": 0,"), "{v}: {stats}");
        images.push(rgba(&dir.path().join(&png)));
    }
    // Not a blank frame: shirts and capes are saturated colours that the sky and ground
    // (pale or dull) never reach, as the same frame with no characters shows.
    let vivid = |im: &[u8]| {
        im.chunks(4)
            .filter(|p| p[..3].iter().max().unwrap() - p[..3].iter().min().unwrap() > 80)
            .count()
    };
    let o = generate(dir.path(), &["--characters", "0", "--out", "empty"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = crate::common::streak(
        &["render", "empty/crowd-dra.rib", "-o", "e.png"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(vivid(&rgba(&dir.path().join("e.png"))), 0);
    let n = vivid(&images[0]);
    assert!(n > 100, "only {n} vivid pixels: no characters drawn?");
    // The same requests with the same f32 values reach the renderer each way, and the
    // image does not depend on which bucket expanded what, so the images are identical.
    for (v, im) in VARIANTS.iter().zip(&images).skip(1) {
        let diff = im.iter().zip(&images[0]).filter(|(a, b)| a != b).count();
        assert_eq!(
            diff, 0,
            "{v} differs from the archive crowd in {diff} channel values"
        );
    }
}

#[test]
fn check_bounds_passes_on_every_variant() {
    let dir = tempfile::tempdir().unwrap();
    assert!(generate(dir.path(), &[]).status.success());
    for v in VARIANTS {
        let o = crate::common::streak(&["check-bounds", v], dir.path());
        let t = text(&o);
        assert!(o.status.success(), "{v}: {t}");
        // 30 characters, each with 13 parts, each part with its primitives.
        assert!(t.contains("420 procedurals expanded"), "{v}: {t}");
        assert!(t.contains(" 0 outside their parent's bound"), "{v}: {t}");
    }
}

#[test]
fn a_bound_missing_the_last_walk_segment_is_caught_at_motion_sample_5() {
    let dir = tempfile::tempdir().unwrap();
    let o = generate(dir.path(), &["--wrong-bound"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = crate::common::streak(&["check-bounds", "crowd-dra.rib"], dir.path());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("crowd-dra.rib:"), "{t}");
    assert!(t.contains("DelayedReadArchive \"walk-"), "{t}");
    assert!(t.contains("at time 1, motion sample 5 of 5"), "{t}");
    // Only the last key is outside: the first four segments' keys are covered.
    assert!(!t.contains("motion sample 4 of 5"), "{t}");
    // The same mistake through the helper is caught the same way.
    let o = crate::common::streak(&["check-bounds", "crowd-runprogram.rib"], dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("motion sample 5 of 5"), "{}", text(&o));
}

#[test]
fn off_screen_characters_never_expand() {
    let dir = tempfile::tempdir().unwrap();
    // A tall, narrow frame sees only a band of the crowd: the fov spans the narrow side.
    let o = generate(
        dir.path(),
        &[
            "--spread",
            "20",
            "--characters",
            "60",
            "--width",
            "24",
            "--height",
            "108",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = crate::common::streak(
        &[
            "render",
            "crowd-dra.rib",
            "-o",
            "a.png",
            "--stats-json",
            "s.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let stats = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    let count = |key: &str| -> u64 {
        let at = stats.find(&format!("\"{key}\": ")).unwrap() + key.len() + 4;
        stats[at..]
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    // Each character that expands makes 13 parts; one that never expands makes none.
    let (created, expanded, never) = (count("created"), count("expanded"), count("never_expanded"));
    let characters_expanded = (created - 60) / 13;
    assert_eq!(created, 60 + 13 * characters_expanded, "{stats}");
    assert!(
        characters_expanded > 0 && characters_expanded <= 50,
        "{stats}"
    );
    assert!(never >= 60 - characters_expanded, "{stats}");
    assert!(expanded < created, "{stats}");
}

#[test]
fn the_generator_is_deterministic_for_a_seed() {
    let (a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    assert!(generate(a.path(), &[]).status.success());
    assert!(generate(b.path(), &[]).status.success());
    assert!(generate(c.path(), &["--seed", "8"]).status.success());
    let mut names: Vec<_> = std::fs::read_dir(a.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names.len(), 3 + 8 + 7 + 8, "{names:?}");
    for n in &names {
        let (x, y) = (a.path().join(n), b.path().join(n));
        assert_eq!(
            std::fs::read(x).unwrap(),
            std::fs::read(y).unwrap(),
            "{n:?}"
        );
    }
    let top = |d: &Path| std::fs::read(d.join("crowd-dra.rib")).unwrap();
    assert_ne!(top(a.path()), top(c.path()), "another seed, another crowd");
    // The layout itself: every character stands inside the spread.
    let spec = CrowdSpec {
        characters: 500,
        seed: 3,
        spread: 9.0,
        ..CrowdSpec::default()
    };
    let p = placements(&spec);
    assert_eq!(p, placements(&spec));
    assert!(
        p.iter()
            .all(|c| c.x.abs() <= 9.0 && c.z.abs() <= 9.0 && c.class < PHASE_CLASSES)
    );
    // All phase classes and both directions occur.
    for k in 0..PHASE_CLASSES {
        assert!(p.iter().any(|c| c.class == k), "class {k}");
    }
    assert!(p.iter().any(|c| c.heading > 0.0) && p.iter().any(|c| c.heading < 0.0));
}

#[test]
fn the_walk_is_a_cycle_with_the_legs_half_a_cycle_apart() {
    for i in 0..20 {
        let ph = i as f64 * 0.137;
        let (a, b) = (pose(ph), pose(ph + 1.0));
        assert!((a.hip[0] - b.hip[0]).abs() < 1e-9 && (a.knee[1] - b.knee[1]).abs() < 1e-9);
        let half = pose(ph + 0.5);
        assert!((a.hip[0] - half.hip[1]).abs() < 1e-9);
        assert!((a.knee[0] - half.knee[1]).abs() < 1e-9);
        // Knees bend one way only.
        assert!(a.knee[0] > 0.0 && a.knee[1] > 0.0);
    }
    // The keys are the shutter's five times, and interpolate back to themselves.
    let keys = [1.0, 3.0, -2.0, 5.0, 4.0];
    for (k, t) in walk::TIMES.iter().enumerate() {
        assert_eq!(walk::lerp_keys(&keys, *t as f64), keys[k]);
    }
    assert_eq!(walk::lerp_keys(&keys, 0.125), 2.0);
}

/// The points of every part at shutter time `t`, in the character's frame.
fn character_points(class: u32, frame: f64, t: f64, uv: &[(f64, f64)]) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for (part, m) in posed_parts(class, frame, t) {
        for (i, &(u, v)) in uv.iter().enumerate() {
            let p = part_surface_point(part, class, frame, t, i, u, v);
            assert!(
                part_box(part, class, frame).grown(1e-6).contains(p),
                "{part:?} {p:?}"
            );
            out.push(m.apply(p));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn every_character_stays_inside_its_bound_at_any_shutter_time(
        class in 0..PHASE_CLASSES,
        frame in -50.0f64..50.0,
        t in 0.0f64..=1.0,
        uv in proptest::collection::vec((0.0f64..=1.0, 0.0f64..=1.0), 6),
    ) {
        let b = character_bound(class, frame, Coverage::Shutter);
        for p in character_points(class, frame, t, &uv) {
            prop_assert!(b.contains(p), "{p:?} outside {b:?} at t={t}");
        }
    }
}

#[test]
fn the_wrong_bound_misses_geometry_in_the_last_segment_only() {
    // The containment check above can fail: with the last segment left out, some part
    // leaves the bound late in the shutter, and none does before time 0.75.
    let uv: Vec<(f64, f64)> = (0..12)
        .map(|i| (i as f64 / 11.0, (i * 7 % 12) as f64 / 11.0))
        .collect();
    let mut escaped = 0;
    for class in 0..PHASE_CLASSES {
        let b = character_bound(class, 1.0, Coverage::WithoutLastSegment);
        for n in 0..=30 {
            let t = 0.75 * n as f64 / 30.0;
            for p in character_points(class, 1.0, t, &uv) {
                assert!(b.grown(1e-4).contains(p), "class {class} t={t}");
            }
        }
        escaped += character_points(class, 1.0, 1.0, &uv)
            .iter()
            .filter(|p| !b.contains(**p))
            .count();
    }
    assert!(escaped > 0);
    // Every part kind is used by a character, and each is a procedural of its own.
    let kinds: Vec<Part> = posed_parts(0, 1.0, 0.5).iter().map(|p| p.0).collect();
    assert_eq!(kinds.len(), 13);
    assert!(Part::ALL.iter().all(|k| kinds.contains(k)));
}

#[test]
fn bad_generator_flags_are_errors_that_name_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (flags, says) in [
        (&["--spread=-1"][..], "--spread must be a finite distance"),
        (&["--frame", "NaN"][..], "--frame must be finite"),
        (
            &["--width", "0"][..],
            "--width and --height must be at least 1",
        ),
        (&["--characters", "many"][..], "invalid value 'many'"),
        (
            &["--pixel-samples", "0"][..],
            "--pixel-samples must be at least 1",
        ),
        (
            &["--shading-rate", "0"][..],
            "--shading-rate must be above 0",
        ),
        (
            &["--camera-distance", "inf"][..],
            "--camera-distance must be finite",
        ),
    ] {
        let mut args = vec!["crowd", "--out", "."];
        args.extend_from_slice(flags);
        let o = crate::common::streak(&args, dir.path());
        assert_eq!(o.status.code().map(|c| c != 0), Some(true), "{flags:?}");
        assert!(text(&o).contains(says), "{flags:?}: {}", text(&o));
    }
    // An output folder that cannot be made.
    std::fs::write(dir.path().join("file"), "x").unwrap();
    let o = crate::common::streak(&["crowd", "--out", "file/sub"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("streak crowd: error: cannot create `file/sub`"),
        "{}",
        text(&o)
    );
    // A file that cannot be written (a folder has its name).
    std::fs::create_dir_all(dir.path().join("taken/walk-3.rib")).unwrap();
    let o = crate::common::streak(&["crowd", "--out", "taken"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("streak crowd: error: cannot write `taken/walk-3.rib`"),
        "{}",
        text(&o)
    );
}

#[test]
fn the_helper_refuses_bad_crowd_datablocks_with_a_reason() {
    for (data, says) in [
        ("crowd walk 99 1", "phase class 99 is not below 8"),
        ("crowd walk x 1", "bad phase class `x`"),
        ("crowd walk 1 soon", "bad frame `soon`"),
        ("crowd walk 1 inf", "bad frame `inf`"),
        ("crowd part elbow 1 1", "no body part `elbow`"),
        ("crowd dance", "bad crowd datablock `crowd dance`"),
    ] {
        let e = helper_reply(data, "streak-figures").unwrap_err();
        assert!(e.contains(says), "{data}: {e}");
    }
    assert!(helper_reply("crowd part cape 3 2", "h").is_ok());
    // Through the renderer: the helper exits and the error names the request and the
    // helper's reason.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.rib"),
        "Format 32 32 1\nProjection \"perspective\"\nTranslate 0 0 5\nWorldBegin\nProcedural \"RunProgram\" [\"streak-figures\" \"crowd walk 99 1\"] [-1 1 -1 1 -1 1]\nWorldEnd\n",
    )
    .unwrap();
    let o = crate::common::streak(&["render", "bad.rib", "-o", "b.png"], dir.path());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("bad.rib:5:1: error:"), "{t}");
    assert!(t.contains("phase class 99 is not below 8"), "{t}");
}

#[test]
fn the_bundled_crowd_scenes_pass_check_bounds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/crowd");
    plugin();
    // crowd-dynamicload.rib finds the plugin in target/release, from the repository root.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for v in VARIANTS {
        let o = crate::common::streak(&["check-bounds", dir.join(v).to_str().unwrap()], root);
        assert!(o.status.success(), "{v}: {}", text(&o));
    }
}
