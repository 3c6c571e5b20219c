//! Splitting and dicing, per primitive and grid size; whole frames at extreme detail; and
//! the cost of one procedural expansion of each kind. See docs/benchmarks.md.
//!
//! Every primitive is made the way a scene makes it, from its RIB request through the scene
//! builder, so the benches measure the surfaces that rendering actually splits and dices.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use smallvec::smallvec;
use streak::internals::geom::patch::{Bilinear, Mesh};
use streak::internals::geom::{CornerVars, Dir, Surface};
use streak::internals::ri::{Context, PrimKind, Scene};
use streak::rib::Diagnostics;
use streak::session::render_rib;

/// Grid sizes (micropolygons a side) that every primitive is diced at.
const GRID_SIDES: [usize; 3] = [4, 16, 64];

/// The primitives the first version of this bench had, which keep its sizes too so that
/// their earlier case names still run.
const FIRST_CASES: [&str; 4] = ["sphere", "torus", "hyperboloid", "bilinear"];
const FIRST_SIDES: [usize; 2] = [8, 32];

/// Parses `rib` (named `file`, so relative names resolve beside it) into the scenes its
/// WorldEnds hand over, without rendering them. Panics with the diagnostics on an error:
/// a bench whose scene is wrong would measure nothing meaningful.
fn scenes_of(rib: &str, file: &str) -> Vec<Scene> {
    let mut scenes = Vec::new();
    let mut diags = Diagnostics::new();
    {
        let mut ctx = Context::new(Box::new(|scene, _| scenes.push(scene)));
        ctx.set_base_dir(Path::new(file).parent().map(Path::to_path_buf));
        streak::rib::parse(rib.as_bytes(), file, &mut ctx, &mut diags);
        ctx.finish(&streak::rib::end_loc(rib.as_bytes(), file), &mut diags);
    }
    assert_eq!(diags.errors, 0, "{file}: {:?}", messages(&diags));
    assert_eq!(scenes.len(), 1, "{file}: expected one world block");
    scenes
}

fn messages(d: &Diagnostics) -> Vec<String> {
    d.items.iter().map(|x| x.to_string()).collect()
}

/// The surfaces one request makes (a teapot makes several).
fn surfaces_of(request: &str) -> Vec<Arc<dyn Surface>> {
    let rib = format!("WorldBegin\n{request}\nWorldEnd\n");
    let scene = scenes_of(&rib, "split_dice.rib").remove(0);
    let out: Vec<_> = scene
        .prims
        .iter()
        .filter_map(|p| match &p.kind {
            PrimKind::Surface(s) => Some(s.clone()),
            PrimKind::Procedural(_) => None,
        })
        .collect();
    assert!(!out.is_empty(), "`{request}` made no surface");
    out
}

/// Splits aggregates (meshes) until every piece may be diced.
fn leaves(top: &[Arc<dyn Surface>]) -> Vec<Arc<dyn Surface>> {
    let mut stack = top.to_vec();
    let mut out = Vec::new();
    while let Some(s) = stack.pop() {
        if s.diceable() {
            out.push(s);
        } else {
            stack.extend(s.split(Dir::U));
        }
    }
    out
}

/// Control points of an `n` x `n` net over [-1, 1]^2, gently domed, as RIB numbers.
fn net(n: usize, weights: bool) -> String {
    let mut s = String::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (
                -1.0 + 2.0 * i as f64 / (n - 1) as f64,
                -1.0 + 2.0 * j as f64 / (n - 1) as f64,
            );
            let z = 0.3 * (1.0 - x * x) * (1.0 - y * y);
            if weights {
                // Weights other than one make the patch rational; the point is w * (x, y, z).
                let w = 1.0 + 0.5 * ((i + j) % 2) as f64;
                s.push_str(&format!("{} {} {} {w} ", x * w, y * w, z * w));
            } else {
                s.push_str(&format!("{x} {y} {z} "));
            }
        }
    }
    s
}

/// One primitive of every type the renderer splits and dices, named as the benches are.
fn primitives() -> Vec<(&'static str, String)> {
    // A 6 x 6 cubic NURBS net: uniform knots with clamped ends give 3 x 3 spans.
    let knots = "[0 0 0 0 1 2 3 3 3 3]";
    let nupatch = |pw: bool| -> String {
        let (token, pts) = if pw {
            ("Pw", net(6, true))
        } else {
            ("P", net(6, false))
        };
        format!("NuPatch 6 4 {knots} 0 3 6 4 {knots} 0 3 \"{token}\" [{pts}]")
    };
    // A circular hole of radius 1 about the centre of the (0..3, 0..3) parameter square,
    // as a rational quadratic NURBS loop of four quarter arcs. TrimCurve's (u, v, w) are
    // homogeneous, so the corner points (weight 1/sqrt 2) are given times their weight.
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [
        (2.5, 1.5, 1.0),
        (2.5, 2.5, r),
        (1.5, 2.5, 1.0),
        (0.5, 2.5, r),
        (0.5, 1.5, 1.0),
        (0.5, 0.5, r),
        (1.5, 0.5, 1.0),
        (2.5, 0.5, r),
        (2.5, 1.5, 1.0),
    ];
    let list = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        arc.iter()
            .map(|p| f(p).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let trim = format!(
        "TrimCurve [1] [3] [0 0 0 1 1 2 2 3 3 4 4 4] [0] [4] [9] [{}] [{}] [{}]",
        list(&|p| p.0 * p.2),
        list(&|p| p.1 * p.2),
        list(&|p| p.2)
    );
    // PointsPolygons: an 8 x 8 grid of quads sharing their vertices.
    let mut pp_nverts = String::new();
    let mut pp_verts = String::new();
    for j in 0..8 {
        for i in 0..8 {
            let v = j * 9 + i;
            pp_nverts.push_str("4 ");
            pp_verts.push_str(&format!("{} {} {} {} ", v, v + 1, v + 10, v + 9));
        }
    }
    let mut pp_p = String::new();
    for j in 0..9 {
        for i in 0..9 {
            pp_p.push_str(&format!("{} {} {} ", i as f64 * 0.25, j as f64 * 0.25, 0.0));
        }
    }
    vec![
        ("sphere", "Sphere 1 -1 1 360".into()),
        ("cylinder", "Cylinder 1 -1 1 360".into()),
        ("cone", "Cone 2 1 360".into()),
        ("disk", "Disk 0 1 360".into()),
        ("paraboloid", "Paraboloid 1 0 2 360".into()),
        ("hyperboloid", "Hyperboloid 1 0 -1 0 1 1 360".into()),
        ("torus", "Torus 1 0.3 0 360 360".into()),
        (
            "polygon_convex",
            "Polygon \"P\" [1 0 0 0.5 0.866 0 -0.5 0.866 0 -1 0 0 -0.5 -0.866 0 0.5 -0.866 0]"
                .into(),
        ),
        (
            // A five-pointed star: ten vertices, five of them reflex.
            "polygon_concave",
            {
                let mut p = String::from("Polygon \"P\" [");
                for k in 0..10 {
                    let a = std::f64::consts::PI * k as f64 / 5.0;
                    let r = if k % 2 == 0 { 1.0 } else { 0.4 };
                    p.push_str(&format!("{} {} 0 ", r * a.cos(), r * a.sin()));
                }
                p.push(']');
                p
            },
        ),
        (
            "general_polygon_holes",
            "GeneralPolygon [4 4 4] \"P\" [0 0 0 4 0 0 4 4 0 0 4 0 \
             1 1 0 1 3 0 1.5 3 0 1.5 1 0 2.5 1 0 2.5 3 0 3 3 0 3 1 0]"
                .into(),
        ),
        (
            "points_polygons",
            format!("PointsPolygons [{pp_nverts}] [{pp_verts}] \"P\" [{pp_p}]"),
        ),
        (
            "bilinear",
            "Patch \"bilinear\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0.2]".into(),
        ),
        (
            "bicubic",
            format!("Patch \"bicubic\" \"P\" [{}]", net(4, false)),
        ),
        (
            // Bezier basis, step 3: a 13 x 13 net is 4 x 4 patches.
            "patch_mesh",
            format!(
                "PatchMesh \"bicubic\" 13 \"nonperiodic\" 13 \"nonperiodic\" \"P\" [{}]",
                net(13, false)
            ),
        ),
        ("nupatch", nupatch(false)),
        ("nupatch_rational", nupatch(true)),
        ("nupatch_trimmed", format!("{trim}\n{}", nupatch(false))),
        ("teapot", "Geometry \"teapot\"".into()),
    ]
}

fn bench_primitives(c: &mut Criterion) {
    let mut g = c.benchmark_group("split_dice");
    for (name, request) in primitives() {
        let top = surfaces_of(&request);
        let diceable = leaves(&top);
        eprintln!(
            "split_dice/{name}: {} surfaces, {} diceable pieces",
            top.len(),
            diceable.len()
        );
        let extra: &[usize] = if FIRST_CASES.contains(&name) {
            &FIRST_SIDES
        } else {
            &[]
        };
        let mut sides: Vec<usize> = GRID_SIDES.iter().chain(extra).copied().collect();
        sides.sort_unstable();
        for n in sides {
            // Every diceable piece of the primitive once: for a single surface, one grid.
            g.bench_with_input(
                BenchmarkId::new(format!("{name}_dice"), n * n),
                &n,
                |b, &n| {
                    b.iter(|| {
                        diceable
                            .iter()
                            .map(|s| s.dice(n, n).p[0].len())
                            .sum::<usize>()
                    })
                },
            );
        }
        g.bench_function(format!("{name}_split"), |b| {
            b.iter(|| {
                top.iter()
                    .map(|s| s.split(Dir::U).len() + s.split(Dir::V).len())
                    .sum::<usize>()
            })
        });
        g.bench_function(format!("{name}_bound"), |b| {
            b.iter(|| top.iter().map(|s| s.bounds()[0].min.x).sum::<f64>())
        });
    }
    // A mesh of 4096 pieces split down to its leaves.
    let pieces: Vec<Arc<dyn Surface>> = (0..4096)
        .map(|i| {
            let (x, y) = ((i % 64) as f64, (i / 64) as f64);
            let c = [
                DVec3::new(x, y, 0.0),
                DVec3::new(x + 1.0, y, 0.0),
                DVec3::new(x, y + 1.0, 0.0),
                DVec3::new(x + 1.0, y + 1.0, 0.0),
            ];
            Arc::new(Bilinear::new(
                smallvec![c],
                smallvec![],
                CornerVars::default(),
            )) as Arc<dyn Surface>
        })
        .collect();
    let mesh: Arc<dyn Surface> = Arc::new(Mesh::new(pieces, smallvec![]));
    g.bench_function("mesh4096_split_to_leaves", |b| {
        b.iter(|| leaves(std::slice::from_ref(&mesh)).len())
    });
    g.finish();
}

/// Renders `rib` once, checking it renders without an error, for a frame bench.
fn checked_frame(name: &str, rib: &str) -> Vec<u8> {
    let (frames, d) = render_rib(rib.as_bytes(), &format!("{name}.rib"), 1);
    assert_eq!(d.errors, 0, "{name}: {:?}", messages(&d));
    assert_eq!(frames.len(), 1, "{name}: expected one frame");
    let c = &frames[0].result.counts;
    eprintln!(
        "split_dice/{name}: {} splits, {} eye splits, {} grids, {} micropolygons",
        c.splits, c.eye_splits, c.grids, c.micropolygons
    );
    rib.as_bytes().to_vec()
}

/// Whole frames where split and dice dominate: grid size limits, and extreme detail.
fn bench_frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("split_dice");
    g.sample_size(10);
    // A sphere filling a 128 x 128 view; Option "limits" "gridsize" caps the
    // micropolygons a grid may hold, so smaller limits mean more splits and more grids.
    for gridsize in [16, 64, 256, 1024] {
        let rib = format!(
            "Format 128 128 1\nPixelSamples 2 2\nOption \"limits\" \"gridsize\" [{gridsize}]\n\
             Projection \"perspective\" \"fov\" [40]\nWorldBegin\nTranslate 0 0 2.5\n\
             Sphere 1 -1 1 360\nWorldEnd\n"
        );
        let src = checked_frame(&format!("frame_gridsize/{gridsize}"), &rib);
        g.bench_with_input(
            BenchmarkId::new("frame_gridsize", gridsize),
            &src,
            |b, src| b.iter(|| render_rib(src, "gridsize.rib", 1).0.len()),
        );
    }
    // Extreme detail: a sphere filling a 64 x 64 view at ShadingRate 0.01 (a hundred
    // micropolygons a pixel), and a ground patch running from behind the eye to far in
    // front of it, so that the split tree meets the eye plane.
    let cases = [
        (
            "extreme_fill_view_sr0.01",
            "Format 64 64 1\nPixelSamples 2 2\nShadingRate 0.01\n\
             Projection \"perspective\" \"fov\" [40]\nWorldBegin\nTranslate 0 0 2.5\n\
             Sphere 1 -1 1 360\nWorldEnd\n",
        ),
        (
            "extreme_eye_plane",
            "Format 128 128 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [60]\n\
             WorldBegin\nPatch \"bilinear\" \"P\" [-50 -1 -20 50 -1 -20 -50 -1 100 50 -1 100]\n\
             WorldEnd\n",
        ),
    ];
    for (name, rib) in cases {
        let src = checked_frame(name, rib);
        g.bench_function(name, |b| {
            b.iter(|| render_rib(&src, "extreme.rib", 1).0.len())
        });
    }
    g.finish();
}

/// What each procedural kind emits: the same four quadrics, so that the kinds' costs
/// differ only by how the requests reach the scene builder.
const FIGURE_RIB: &str = "Sphere 0.22 -0.22 0.22 360\nCylinder 0.25 0 0.8 360\n\
                          Disk 0.8 0.25 360\nCone 0.6 0.3 360\n";

/// The same figure as a C plugin (ConvertParameters, Subdivide, Free).
const FIGURE_PLUGIN: &str = r#"#include <ri.h>
RtPointer ConvertParameters(RtString s) { (void)s; return 0; }
RtVoid Subdivide(RtPointer data, RtFloat detail)
{
    (void)data; (void)detail;
    RiSphere(0.22, -0.22, 0.22, 360.0, RI_NULL);
    RiCylinder(0.25, 0.0, 0.8, 360.0, RI_NULL);
    RiDisk(0.8, 0.25, 360.0, RI_NULL);
    RiCone(0.6, 0.3, 360.0, RI_NULL);
}
RtVoid Free(RtPointer data) { (void)data; }
"#;

/// Compiles the figure plugin into `dir`, as docs/procedurals.md tells plugin authors to.
fn compile_plugin(dir: &Path) -> Result<PathBuf, String> {
    let src = dir.join("figure_plugin.c");
    std::fs::write(&src, FIGURE_PLUGIN).map_err(|e| e.to_string())?;
    let so = dir.join("figure_plugin.so");
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-I"])
        .arg(&include)
        .arg(&src)
        .arg("-o")
        .arg(&so)
        .output()
        .map_err(|e| format!("cannot run cc: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(so)
}

/// One expansion of each procedural kind, repeated: the archive read and parsed, the
/// helper's request and reply (the helper stays running between expansions, as it does
/// within a frame), the plugin's Subdivide called with its Ri calls.
fn bench_expansion(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("figure.rib"), FIGURE_RIB).unwrap();
    // A helper in plain sh: one reply (the figure and a frame end) per request line.
    let helper = dir.path().join("figure.sh");
    let reply = FIGURE_RIB.replace('\n', "\\n");
    std::fs::write(
        &helper,
        format!("#!/bin/sh\nwhile read detail data; do printf '{reply}\\377'; done\n"),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&helper, std::fs::Permissions::from_mode(0o755)).unwrap();
    let bound = "[-1 1 -1 1 -1 1]";
    let mut cases = vec![
        (
            "expand_archive",
            format!("Procedural \"DelayedReadArchive\" [\"figure.rib\"] {bound}"),
            4,
        ),
        (
            "expand_runprogram_sh",
            format!(
                "Procedural \"RunProgram\" [\"{}\" \"\"] {bound}",
                helper.display()
            ),
            4,
        ),
    ];
    // The project's own helper, when it has been built beside this bench's target folder.
    let figures = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/streak-figures");
    if figures.is_file() {
        // One figure (a block of 1 x 1), drawn in full at this detail.
        cases.push((
            "expand_runprogram_figures",
            format!(
                "Procedural \"RunProgram\" [\"{} --self {}\" \"0 0 1 1 7\"] [-1 1 0 2 -1 1]",
                figures.display(),
                figures.display()
            ),
            0,
        ));
    } else {
        eprintln!(
            "SKIPPED: split_dice/expand_runprogram_figures: {} is not built (cargo build --release)",
            figures.display()
        );
    }
    match compile_plugin(dir.path()) {
        Ok(so) => cases.push((
            "expand_dynamicload",
            format!(
                "Procedural \"DynamicLoad\" [\"{}\" \"\"] {bound}",
                so.display()
            ),
            4,
        )),
        Err(e) => eprintln!("SKIPPED: split_dice/expand_dynamicload: {e}"),
    }
    let mut g = c.benchmark_group("split_dice");
    for (name, request, prims) in cases {
        let rib = format!("WorldBegin\nSurface \"plastic\"\n{request}\nWorldEnd\n");
        let file = dir.path().join("expand.rib");
        let scene = scenes_of(&rib, &file.to_string_lossy()).remove(0);
        let PrimKind::Procedural(p) = &scene.prims[0].kind else {
            panic!("{name}: expected a procedural");
        };
        let expand = |d: &mut Diagnostics| {
            streak::internals::procedural::expand(
                p,
                1.0e6,
                &scene.options,
                scene.camera.clone(),
                &scene.shared,
                d,
            )
        };
        let mut d = Diagnostics::new();
        let made = expand(&mut d);
        assert_eq!(d.errors, 0, "{name}: {:?}", messages(&d));
        // The streak-figures reply's size is its own; the others emit the four quadrics.
        assert!(
            made.len() == prims || (prims == 0 && !made.is_empty()),
            "{name}: made {} primitives",
            made.len()
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut d = Diagnostics::new();
                let n = expand(&mut d).len();
                assert_eq!(d.errors, 0);
                n
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // Short windows and no plots: there are about 110 cases, and the whole set of benches
    // should run in minutes on two shared cores. Criterion's command-line flags still
    // override these.
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20)
        .without_plots();
    targets = bench_primitives, bench_frames, bench_expansion
}
criterion_main!(benches);
