//! Every request argument whose value is one of a closed list of names: an unknown name
//! gives a message located at the request that lists what Streak accepts, and every name
//! the message lists is accepted (so the list in the message is the list the code checks).

use std::cell::RefCell;

use streak::internals::ri::Options;
use streak::rib::{Diagnostics, end_loc, parse};

/// Builds `src` and returns each world's options and the messages as text.
fn build(src: &str) -> (Vec<Options>, Vec<String>) {
    let scenes = RefCell::new(Vec::new());
    let mut d = Diagnostics::new();
    {
        let mut ctx = streak::internals::ri::Context::new(Box::new(|scene, _| {
            scenes.borrow_mut().push((*scene.options).clone())
        }));
        parse(src.as_bytes(), "s.rib", &mut ctx, &mut d);
        ctx.finish(&end_loc(src.as_bytes(), "s.rib"), &mut d);
    }
    let msgs = d.items.iter().map(|x| x.to_string()).collect();
    (scenes.into_inner(), msgs)
}

/// A scene with `line` before the world block, or inside it.
fn scene(line: &str, in_world: bool) -> String {
    if in_world {
        format!("WorldBegin\n{line}\nWorldEnd\n")
    } else {
        format!("{line}\nWorldBegin\nWorldEnd\n")
    }
}

/// The names a message lists after "Streak has" (or "expected one of"), quotes removed.
fn listed(msg: &str) -> Vec<String> {
    let start = ["(Streak has ", "(expected one of "]
        .iter()
        .find_map(|p| msg.find(p).map(|i| i + p.len()))
        .unwrap_or_else(|| panic!("no list of accepted names in {msg:?}"));
    let rest = &msg[start..];
    let list = &rest[..rest.find(')').expect("a closing parenthesis")];
    list.split(", ")
        .map(|s| s.trim_matches('"').to_string())
        .filter(|s| !s.is_empty() && !s.starts_with("or "))
        .collect()
}

/// `template` with `{}` replaced by `bad` gives one `severity` message at the request
/// naming `request` and `bad` and listing the accepted names; each listed name, put in
/// its place, gives no message that calls it unknown. Returns the listed names.
fn check(template: &str, in_world: bool, bad: &str, severity: &str, request: &str) -> Vec<String> {
    let line = if in_world { 2 } else { 1 };
    let (_, msgs) = build(&scene(&template.replace("{}", bad), in_world));
    let head = format!("s.rib:{line}:1: {severity}: {request}:");
    let found: Vec<&String> = msgs
        .iter()
        .filter(|m| m.starts_with(&head) && m.contains(&format!("\"{bad}\"")))
        .collect();
    assert_eq!(found.len(), 1, "{head} ... \"{bad}\" not once in {msgs:?}");
    let names = listed(found[0]);
    assert!(
        names.len() >= 2 || request == "Geometry" || request == "Resource",
        "{names:?}"
    );
    for name in &names {
        let (_, msgs) = build(&scene(&template.replace("{}", name), in_world));
        assert!(
            !msgs.iter().any(|m| m.contains("unknown")),
            "listed name {name:?} is refused: {msgs:?}"
        );
    }
    names
}

#[test]
fn an_unknown_pixel_filter_warns_and_falls_back_to_gaussian_2_2() {
    let names = check(
        "PixelFilter \"{}\" 3 3",
        false,
        "bessel-ish",
        "warning",
        "PixelFilter",
    );
    assert!(names.iter().any(|n| n == "bessel"), "{names:?}");
    assert!(names.iter().any(|n| n == "gaussian"), "{names:?}");
    let (opts, msgs) = build(&scene("PixelFilter \"bessel-ish\" 3 3", false));
    assert!(msgs[0].contains("using \"gaussian\" 2 2"), "{msgs:?}");
    let f = &opts[0].filter;
    assert_eq!(
        (f.kind, f.xwidth, f.ywidth),
        (streak::internals::film::FilterKind::Gaussian, 2.0, 2.0)
    );
    // A known filter is the one rendered: bessel is not gaussian.
    let (opts, _) = build(&scene("PixelFilter \"bessel\" 3 3", false));
    assert_eq!(
        opts[0].filter.kind,
        streak::internals::film::FilterKind::Bessel
    );
}

#[test]
fn an_unknown_projection_is_an_error_listing_the_projections() {
    let names = check("Projection \"{}\"", false, "fisheye", "error", "Projection");
    assert!(names.iter().any(|n| n == "perspective") && names.iter().any(|n| n == "orthographic"));
}

#[test]
fn an_unknown_hider_warns_listing_the_hiders() {
    check("Hider \"{}\"", false, "raytrace", "warning", "Hider");
}

#[test]
fn an_unknown_motion_path_choice_is_an_error_listing_the_choices() {
    check(
        "Hider \"hidden\" \"string motionpaths\" \"{}\"",
        false,
        "fast",
        "error",
        "Hider",
    );
}

#[test]
fn an_unknown_quantize_type_warns_listing_the_types() {
    let names = check(
        "Quantize \"{}\" 255 0 255 0.5",
        false,
        "rgbq",
        "warning",
        "Quantize",
    );
    assert_eq!(names, ["rgba", "z"]);
}

#[test]
fn an_unknown_shading_interpolation_warns_and_is_constant() {
    let names = check(
        "ShadingInterpolation \"{}\"",
        true,
        "phong",
        "warning",
        "ShadingInterpolation",
    );
    assert_eq!(names, ["constant", "smooth"]);
}

#[test]
fn an_unknown_geometric_approximation_warns_listing_the_types() {
    check(
        "GeometricApproximation \"{}\" 1",
        true,
        "focusfactor",
        "warning",
        "GeometricApproximation",
    );
}

#[test]
fn an_unknown_orientation_is_an_error_listing_the_orientations() {
    let names = check(
        "Orientation \"{}\"",
        true,
        "sideways",
        "error",
        "Orientation",
    );
    assert_eq!(names, ["outside", "inside", "lh", "rh"]);
}

#[test]
fn an_unknown_basis_is_an_error_listing_the_standard_bases() {
    let names = check(
        "Basis \"{}\" 1 \"bezier\" 3",
        true,
        "nurbs",
        "error",
        "Basis",
    );
    assert!(names.iter().any(|n| n == "catmull-rom") && names.iter().any(|n| n == "power"));
}

#[test]
fn an_unknown_resource_type_warns_listing_the_types() {
    check(
        "Resource \"r\" \"{}\"",
        true,
        "shading",
        "warning",
        "Resource",
    );
}

#[test]
fn an_unknown_named_geometry_warns_listing_the_geometry() {
    let names = check("Geometry \"{}\"", true, "cube", "warning", "Geometry");
    assert_eq!(names, ["teapot"]);
}

#[test]
fn an_unknown_procedural_is_an_error_listing_the_procedurals() {
    let names = check(
        "Procedural \"{}\" [\"a.rib\" \"b\"] [-1 1 -1 1 -1 1]",
        true,
        "ReadLater",
        "error",
        "Procedural",
    );
    assert!(names.iter().any(|n| n == "DelayedReadArchive"), "{names:?}");
}

#[test]
fn an_unknown_bound_routine_is_an_error_listing_the_routines() {
    let names = check(
        "Procedural2 \"DelayedReadArchive\" \"{}\" \"string filename\" \"a.rib\" \"float[6] bound\" [-1 1 -1 1 -1 1]",
        true,
        "GuessBound",
        "error",
        "Procedural2",
    );
    assert_eq!(names, ["SimpleBound", "DSOBound"]);
}
