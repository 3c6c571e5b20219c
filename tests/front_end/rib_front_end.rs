//! The RIB front end: real files from elsewhere, the `streak cat` round trip as a property,
//! and robustness against random and mutated input.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use streak::internals::rib::params::parse_decl;
use streak::internals::rib::writer::RibWriter;
use streak::rib::{
    Arg, ArgSpec, Declarations, Diagnostics, Kind, Param, ParamList, Request, RiHandler, Values,
    parse,
};

fn parse_all(src: &[u8]) -> (Vec<Request>, Diagnostics) {
    streak::rib::record(src, "t.rib")
}

fn arb_string() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-zA-Z0-9_. ]{0,12}",
        any::<String>().prop_map(|s| s.chars().take(12).collect()),
    ]
}

fn arb_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-1000i32..1000).prop_map(|i| i as f64),
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        (-1e6f64..1e6),
    ]
}

fn arb_arg(spec: ArgSpec) -> BoxedStrategy<Arg> {
    match spec {
        ArgSpec::Int => any::<i32>().prop_map(Arg::Int).boxed(),
        ArgSpec::OptInt => prop_oneof![any::<i32>().prop_map(Arg::Int), Just(Arg::None)].boxed(),
        ArgSpec::Float => arb_float().prop_map(Arg::Float).boxed(),
        ArgSpec::Str => arb_string().prop_map(Arg::Str).boxed(),
        ArgSpec::Floats(n) => proptest::collection::vec(arb_float(), n)
            .prop_map(Arg::Floats)
            .boxed(),
        ArgSpec::FloatArray => proptest::collection::vec(arb_float(), 0..6)
            .prop_map(Arg::Floats)
            .boxed(),
        ArgSpec::IntArray => proptest::collection::vec(any::<i32>(), 0..6)
            .prop_map(Arg::Ints)
            .boxed(),
        ArgSpec::StrArray => proptest::collection::vec(arb_string(), 0..4)
            .prop_map(Arg::Strs)
            .boxed(),
        ArgSpec::Handle => prop_oneof![
            any::<i32>().prop_map(Arg::Int),
            arb_string().prop_map(Arg::Str)
        ]
        .boxed(),
        ArgSpec::Basis => prop_oneof![
            arb_string().prop_map(Arg::Str),
            proptest::collection::vec(arb_float(), 16).prop_map(Arg::Floats)
        ]
        .boxed(),
        ArgSpec::Rest => proptest::collection::vec(
            prop_oneof![
                arb_float().prop_map(Arg::Float),
                arb_string().prop_map(Arg::Str),
                proptest::collection::vec(arb_float(), 0..4).prop_map(Arg::Floats),
                proptest::collection::vec(arb_string(), 1..3).prop_map(Arg::Strs),
            ],
            0..4,
        )
        .prop_map(Arg::List)
        .boxed(),
    }
}

fn arb_param() -> impl Strategy<Value = Param> {
    let decls = Declarations::default();
    let p = decls.get("P").unwrap();
    let cs = decls.get("Cs").unwrap();
    prop_oneof![
        proptest::collection::vec(arb_float(), 0..4).prop_map(move |v| {
            let v: Vec<f64> = v.into_iter().flat_map(|x| [x, x * 0.5, -x]).collect();
            Param {
                name: "P".into(),
                decl: p,
                inline: false,
                values: Values::Float(v),
            }
        }),
        proptest::collection::vec(arb_float(), 3).prop_map(move |v| Param {
            name: "Cs".into(),
            decl: cs,
            inline: false,
            values: Values::Float(v)
        }),
        proptest::collection::vec(any::<i32>(), 2).prop_map(|v| Param {
            name: "bs".into(),
            decl: parse_decl("uniform int[2]").unwrap().0,
            inline: true,
            values: Values::Int(v)
        }),
        arb_string().prop_map(|s| Param {
            name: "texname".into(),
            decl: parse_decl("constant string").unwrap().0,
            inline: true,
            values: Values::Str(vec![s])
        }),
    ]
}

fn arb_request() -> impl Strategy<Value = Request> {
    let kinds: Vec<Kind> = Kind::ALL
        .iter()
        .copied()
        .filter(|k| !matches!(k, Kind::Declare | Kind::ErrorHandler | Kind::ArchiveRecord))
        .collect();
    proptest::sample::select(kinds).prop_flat_map(|kind| {
        let args: Vec<BoxedStrategy<Arg>> = kind.signature().iter().map(|s| arb_arg(*s)).collect();
        let params = if kind.takes_params() {
            proptest::collection::vec(arb_param(), 0..3).boxed()
        } else {
            Just(Vec::new()).boxed()
        };
        (args, params).prop_map(move |(args, params)| {
            Request::new(
                kind,
                streak::rib::Loc::internal("gen"),
                args,
                ParamList(params),
            )
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Writing requests as RIB and parsing them back gives the same requests.
    #[test]
    fn cat_output_parses_back_to_the_same_requests(reqs in proptest::collection::vec(arb_request(), 1..12)) {
        let mut w = RibWriter::new();
        let mut text = String::new();
        for r in &reqs {
            w.write(r, &mut text);
        }
        let (back, d) = parse_all(text.as_bytes());
        prop_assert!(d.items.is_empty(), "diagnostics {:?} for\n{}", d.items, text);
        prop_assert_eq!(back, reqs, "text:\n{}", text);
    }

    /// Random bytes never panic or hang the parser or the scene builder.
    #[test]
    fn random_bytes_are_handled(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        check_robust(&bytes);
    }

    /// Mutations of a real scene never panic or hang.
    #[test]
    fn mutated_scenes_are_handled(seed in any::<u64>(), edits in 1usize..20) {
        let base = include_bytes!("../../scenes/tests/core/mixed.rib");
        let mut b = base.to_vec();
        let mut x = seed | 1;
        for _ in 0..edits {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            let pos = (x as usize) % b.len().max(1);
            match x % 4 {
                0 => { b.remove(pos); }
                1 => b.insert(pos, b"[]\"#0.e-9Z"[(x >> 8) as usize % 10]),
                2 => b[pos] = (x >> 16) as u8,
                _ => { let end = (pos + (x >> 20) as usize % 40).min(b.len()); b.drain(pos..end); }
            }
        }
        check_robust(&b);
    }
}

/// Parses and builds scenes from `bytes` (without rendering), within a generous time limit.
fn check_robust(bytes: &[u8]) {
    let start = Instant::now();
    let (_, _) = parse_all(bytes);
    let mut d = Diagnostics::new();
    {
        let mut ctx = streak::internals::ri::Context::new(Box::new(|_scene, _| {}));
        parse(bytes, "fuzz.rib", &mut ctx, &mut d);
    }
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "took {:?}",
        start.elapsed()
    );
}

#[test]
fn streak_cat_round_trips_the_bundled_scenes() {
    for f in ["scenes/spheres.rib", "scenes/tests/core/mixed.rib"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(f);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
            .arg("cat")
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let (a, _) = parse_all(&std::fs::read(&path).unwrap());
        let (b, d) = parse_all(&out.stdout);
        assert_eq!(d.errors, 0);
        assert_eq!(a, b, "{f}");
    }
}

/// Builds scenes from `src` and returns the diagnostics as text.
fn build_messages(src: &str, dir: Option<&Path>) -> (Vec<String>, usize) {
    let mut d = Diagnostics::new();
    {
        let mut ctx = streak::internals::ri::Context::new(Box::new(|_scene, _| {}));
        ctx.set_base_dir(dir.map(Path::to_path_buf));
        parse(src.as_bytes(), "s.rib", &mut ctx, &mut d);
        ctx.finish(&streak::rib::end_loc(src.as_bytes(), "s.rib"), &mut d);
    }
    (d.items.iter().map(|x| x.to_string()).collect(), d.errors)
}

fn assert_error(src: &str, needle: &str) {
    let (m, errors) = build_messages(src, None);
    assert!(errors >= 1, "no error for {src:?}");
    assert!(
        m.iter().any(|x| x.contains("error") && x.contains(needle)),
        "{needle:?} not in {m:?}"
    );
}

#[test]
fn scene_builder_errors_are_located() {
    assert_error(
        "AttributeEnd\n",
        "s.rib:1:1: error: AttributeEnd without a matching Begin",
    );
    assert_error(
        "WorldBegin\nAttributeEnd\nWorldEnd\n",
        "s.rib:2:1: error: AttributeEnd closes a WorldBegin block",
    );
    assert_error(
        "WorldBegin\nTransformBegin\nAttributeEnd\nWorldEnd\n",
        "AttributeEnd closes a TransformBegin block",
    );
    assert_error(
        "WorldBegin\nAttributeBegin\nWorldEnd\n",
        "s.rib:3:1: error: WorldEnd: the AttributeBegin at line 2 is still open",
    );
    assert_error(
        "WorldBegin\nSphere 1 -1 1 360\n",
        "s.rib:2:1: error: the stream ends inside the WorldBegin at line 1 of s.rib",
    );
    assert_error(
        "WorldBegin\nMotionBegin [0 1]\nTranslate 1 0 0\nRotate 30 0 0 1\nMotionEnd\nWorldEnd\n",
        "s.rib:4:1: error: Rotate: a motion block cannot mix Translate and Rotate",
    );
    assert_error(
        "WorldBegin\nMotionBegin [0 0.5 1]\nTranslate 1 0 0\nTranslate 2 0 0\nMotionEnd\nWorldEnd\n",
        "s.rib:2:1: error: MotionBegin: 3 times but 2 Translate requests",
    );
    assert_error(
        "WorldBegin\nMotionBegin [1 0]\nTranslate 1 0 0\nTranslate 2 0 0\nMotionEnd\nWorldEnd\n",
        "times must be given in increasing order",
    );
    assert_error(
        "WorldBegin\nMotionEnd\nWorldEnd\n",
        "MotionEnd without MotionBegin",
    );
    assert_error(
        "WorldBegin\nMotionBegin [0 1]\nPolygon \"P\" [0 0 0 1 0 0 1 1 0]\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nMotionEnd\nWorldEnd\n",
        "Polygon: motion keys have different numbers of vertices",
    );
    assert_error(
        "WorldBegin\nFormat 10 10 1\nWorldEnd\n",
        "Format: options cannot change inside the world block",
    );
    assert_error(
        "WorldBegin\nObjectInstance 7\nWorldEnd\n",
        "ObjectInstance: no object with handle 7",
    );
    assert_error(
        "WorldBegin\nIlluminate 3 1\nWorldEnd\n",
        "Illuminate: no light with handle 3",
    );
    assert_error(
        "WorldBegin\nPointsPolygons [3] [0 1 5] \"P\" [0 0 0 1 0 0 1 1 0]\nWorldEnd\n",
        "vertex index 5 is out of range",
    );
    assert_error(
        "WorldBegin\nSphere 1 -1 1 360 \"Cs\" [1 0 0 0 1 0]\nWorldEnd\n",
        "parameter `Cs` (varying color) has 2 values, Sphere needs 4",
    );
    assert_error("Format 0 10 1\n", "Format: resolution 0x10 is out of range");
    assert_error(
        "WorldBegin\nSkew 90 0 1 0 1 0 0\nWorldEnd\n",
        "Skew: the skew angle reaches the second vector",
    );
    assert_error(
        "WorldBegin\nReadArchive \"does-not-exist.rib\"\nWorldEnd\n",
        "ReadArchive: cannot find `does-not-exist.rib`",
    );
    assert_error(
        "WorldBegin\nCoordSysTransform \"nowhere\"\nWorldEnd\n",
        "unknown coordinate system \"nowhere\"",
    );
    assert_error("WorldBegin\nSides 3\nWorldEnd\n", "Sides: must be 1 or 2");
    assert_error(
        "WorldBegin\nProcedural \"Bogus\" [\"x\"] [0 1 0 1 0 1]\nWorldEnd\n",
        "unknown procedural \"Bogus\"",
    );
    assert_error(
        "Declare \"x\" \"uniform flaot\"\n",
        "Declare: unknown type `flaot`",
    );
}

#[test]
fn an_archive_that_includes_itself_is_an_error_not_a_stack_overflow() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("loop.rib"),
        "Sphere 1 -1 1 360\nReadArchive \"loop.rib\"\n",
    )
    .unwrap();
    let (m, errors) = build_messages(
        "WorldBegin\nReadArchive \"loop.rib\"\nWorldEnd\n",
        Some(dir.path()),
    );
    assert_eq!(errors, 1, "{m:?}");
    assert!(
        m[0].contains("loop.rib:2:1: error: ReadArchive: `") && m[0].contains("includes itself"),
        "{m:?}"
    );
}

#[test]
fn archives_instances_and_inline_archives_replay() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("child.rib.gz"), {
        use std::io::Write;
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(b"Sphere 1 -1 1 360\n").unwrap();
        e.finish().unwrap()
    })
    .unwrap();
    let src = "WorldBegin\nReadArchive \"child.rib.gz\"\nObjectBegin \"o\"\nDisk 0 1 360\nCone 1 1 360\nObjectEnd\nObjectInstance \"o\"\nObjectInstance \"o\"\n\
               ArchiveBegin \"inline\"\nTorus 1 0.2 0 360 360\nArchiveEnd\nReadArchive \"inline\"\nWorldEnd\n";
    let mut prims = 0;
    let mut d = Diagnostics::new();
    {
        let mut ctx =
            streak::internals::ri::Context::new(Box::new(|scene, _| prims = scene.prims.len()));
        ctx.set_base_dir(Some(dir.path().to_path_buf()));
        parse(src.as_bytes(), "s.rib", &mut ctx, &mut d);
    }
    assert_eq!(d.errors, 0, "{:?}", d.items);
    assert_eq!(prims, 1 + 2 * 2 + 1);
}

#[test]
fn unsupported_requests_warn_once_per_name() {
    let (m, errors) = build_messages(
        "WorldBegin\nCurves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 1 1 1]\nCurves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 1 1 1]\nBlobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [\"\"]\nBlobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [\"\"]\nWorldEnd\n",
        None,
    );
    assert_eq!(errors, 0);
    assert_eq!(
        m.iter()
            .filter(|x| x.contains("Curves is not supported yet"))
            .count(),
        1,
        "{m:?}"
    );
    assert_eq!(
        m.iter()
            .filter(|x| x.contains("Blobby is not supported yet"))
            .count(),
        1,
        "{m:?}"
    );
}

#[test]
fn nan_or_infinite_values_from_any_source_are_errors() {
    // The lexer cannot produce NaN, but the C API and procedurals hand requests over
    // directly; the scene builder checks every value.
    use streak::rib::{Arg, Kind, Loc, Request};
    let mut d = Diagnostics::new();
    let mut prims = 0;
    {
        let mut ctx =
            streak::internals::ri::Context::new(Box::new(|scene, _| prims = scene.prims.len()));
        let loc = Loc::new("api".into(), 3, 1);
        let req = |kind, args| Request::new(kind, loc.clone(), args, Default::default());
        ctx.request(req(Kind::WorldBegin, vec![]), &mut d);
        ctx.request(
            req(Kind::Translate, vec![Arg::Floats(vec![f64::NAN, 0.0, 0.0])]),
            &mut d,
        );
        ctx.request(
            req(
                Kind::Sphere,
                vec![Arg::Floats(vec![1.0, -1.0, f64::INFINITY, 360.0])],
            ),
            &mut d,
        );
        ctx.request(req(Kind::WorldEnd, vec![]), &mut d);
    }
    let m: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(d.errors, 2, "{m:?}");
    assert!(
        m[0].starts_with("api:3:1: error: Translate: a value is NaN or infinite"),
        "{m:?}"
    );
    assert!(m[1].contains("Sphere: a value is NaN or infinite"), "{m:?}");
    assert_eq!(prims, 0);
}

#[test]
fn requests_that_do_not_match_their_signature_are_errors() {
    // Requests from outside the parser (the C API) may be malformed; none may panic.
    use streak::rib::{Arg, Kind, Loc, Request};
    let mut d = Diagnostics::new();
    {
        let mut ctx = streak::internals::ri::Context::new(Box::new(|_, _| {}));
        let loc = Loc::new("api".into(), 1, 1);
        ctx.request(
            Request::new(Kind::WorldBegin, loc.clone(), vec![], Default::default()),
            &mut d,
        );
        for kind in Kind::ALL {
            ctx.request(
                Request::new(
                    *kind,
                    loc.clone(),
                    vec![Arg::Floats(vec![1.0])],
                    Default::default(),
                ),
                &mut d,
            );
        }
    }
    assert!(d.errors > 50, "{}", d.errors);
    assert!(
        d.items
            .iter()
            .any(|x| x.message == "Sphere: arguments do not match the request's signature")
    );
}
