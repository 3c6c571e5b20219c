//! DynamicLoad plugins written in C against `include/ri.h`, compiled here with nothing but
//! `cc -shared -fPIC -I include`: both ABIs (Procedural's ConvertParameters, Subdivide and
//! Free; Procedural2's Subdivide2 and Bound), recursion, Free counts, `$ARCH`, and the
//! failures (a missing plugin, a missing symbol, --no-exec).

use std::path::{Path, PathBuf};
use std::process::Command;

use streak::session::render_rib;

/// Compiles `source` into `dir/name.so` the way the docs tell plugin authors to, against
/// the checkout's `include/`.
fn compile(dir: &Path, name: &str, source: &str) -> PathBuf {
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    crate::common::compile_plugin(dir, name, source, &include, &[])
}

/// The seed document's DynamicLoad sphere, as written there.
const SEED_SPHERE: &str = r#"#include <stdlib.h>
#include <string.h>
#include <ri.h>

RtPointer
ConvertParameters(RtString paramstr)
{
    RtFloat *radius_p;

    /* convert the string to a float */
    radius_p = (RtFloat *)malloc(sizeof(RtFloat));
    *radius_p = atof(paramstr);

    /* return the blind data pointer */
    return (RtPointer)radius_p;
}

RtVoid
Subdivide(RtPointer data, RtFloat detail)
{
    RtFloat *radius_p = (RtFloat *)data;

    /* output a sphere with the given radius */
    RiSphere( *radius_p, -*radius_p, *radius_p, 360.0, RI_NULL );
}

RtVoid
Free(RtPointer data)
{
    free(data);
}
"#;

/// The seed's Subdivide2 sphere; its slip (`vals[i]` with no `i`) is read as `vals[n]`.
const SEED_SPHERE2: &str = r#"#include <stdlib.h>
#include <string.h>
#include <ri.h>

RtVoid
Subdivide2(RtContextHandle ctx, RtFloat detail,
           RtInt n, RtToken const toks[], RtPointer const vals[])
{
    RtFloat radius = 1;
    while(--n >= 0)
    {
        if(strstr(toks[n], "radius")) // poor man's parser to cope with
                                     // inline declarations
        {
            radius = *(RtFloat *) vals[n];
            break;
        }
    }
    /* output a sphere with the given radius */
    RiSphere( radius, -radius, radius, 360.0, RI_NULL);
}
"#;

const CAMERA: &str = "Format 48 36 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n";

struct Run {
    errors: usize,
    messages: Vec<String>,
    alpha: Vec<f32>,
    counts: Option<streak::internals::reyes::Counts>,
}

fn render_in(dir: &Path, src: &str) -> Run {
    let main = dir.join("main.rib");
    let (frames, d) = render_rib(src.as_bytes(), &main.to_string_lossy(), 2);
    Run {
        errors: d.errors,
        messages: d.items.iter().map(|x| x.to_string()).collect(),
        alpha: frames.first().map(crate::common::alpha).unwrap_or_default(),
        counts: frames.first().map(|f| f.result.counts.clone()),
    }
}

/// Mean absolute difference from a ray-cast sphere of radius `r` at depth 6.
fn sphere_error(alpha: &[f32], r: f64) -> f64 {
    let exact = crate::common::raycast_sphere(48, 36, 40.0, [0.0, 0.0, 6.0], r, 8);
    exact
        .iter()
        .zip(alpha)
        .map(|(e, &a)| (e - a as f64).abs())
        .sum::<f64>()
        / exact.len() as f64
}

#[test]
fn the_seeds_procedural_sphere_plugin_renders_its_sphere() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "a_sphere", SEED_SPHERE);
    // The extension is optional; the name is found beside the RIB file.
    let src = format!(
        "{CAMERA}Translate 0 0 6\nWorldBegin\nSurface \"constant\"\nProcedural \"DynamicLoad\" [\"a_sphere\" \"1.5\"] [-1.5 1.5 -1.5 1.5 -1.5 1.5]\nWorldEnd\n"
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    let err = sphere_error(&r.alpha, 1.5);
    assert!(err < 0.01, "mean error {err}");
    let c = r.counts.unwrap();
    assert_eq!(
        (c.procs_created, c.procs_expanded, c.procs_freed),
        (1, 1, 1)
    );
}

#[test]
fn the_seeds_procedural2_sphere_plugin_reads_its_parameter() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "sphere2", SEED_SPHERE2);
    let src = format!(
        "{CAMERA}Translate 0 0 6\nWorldBegin\nSurface \"constant\"\nProcedural2 \"DynamicLoad\" \"SimpleBound\" \"string __dsoname\" \"sphere2.so\" \"float[6] __bound\" [-2 2 -2 2 -2 2] \"float radius\" [1.25]\nWorldEnd\n"
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    let err = sphere_error(&r.alpha, 1.25);
    assert!(err < 0.01, "mean error {err}");
}

/// A plugin that logs each ConvertParameters and Free to the file its string names, and
/// makes a unit square per call; "split" makes four quarter-size children through
/// RiProcedural with its own Subdivide and Free, recursively, down to squares of 1/8.
const LOGGING: &str = r#"#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ri.h>

typedef struct { char log[512]; float x, y, size; } Box;

static void note(const Box *b, const char *what) {
    FILE *f = fopen(b->log, "a");
    if (f) { fprintf(f, "%s %g %g %g\n", what, b->x, b->y, b->size); fclose(f); }
}

RtPointer ConvertParameters(RtString s) {
    Box *b = malloc(sizeof *b);
    snprintf(b->log, sizeof b->log, "%s", s);
    b->x = 0; b->y = 0; b->size = 8;
    note(b, "convert");
    return b;
}

RtVoid Free(RtPointer p) {
    note(p, "free");
    free(p);
}

RtVoid Subdivide(RtPointer p, RtFloat detail) {
    Box *b = p;
    if (b->size > 1) {
        for (int i = 0; i < 4; i++) {
            Box *c = malloc(sizeof *c);
            *c = *b;
            c->size = b->size / 2;
            c->x = b->x + (i % 2) * c->size;
            c->y = b->y + (i / 2) * c->size;
            RtBound bound = { c->x, c->x + c->size, c->y, c->y + c->size, 0, 0 };
            note(c, "make");
            RiProcedural(c, bound, Subdivide, Free);
        }
        return;
    }
    RtPoint pts[4] = { {b->x, b->y, 0}, {b->x + 1, b->y, 0}, {b->x + 1, b->y + 1, 0}, {b->x, b->y + 1, 0} };
    RiPolygon(4, RI_P, (RtPointer)pts, RI_NULL);
}
"#;

const ORTHO: &str = "Format 40 30 1\nProjection \"orthographic\"\nScreenWindow 0 40 -30 0\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nScale 1 -1 1\n";

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn a_recursive_plugin_renders_its_leaves_and_every_blind_data_is_freed_once() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "quads", LOGGING);
    let log = dir.path().join("quads.log");
    // On screen: 8 x 8 units, split to 64 unit squares. Off screen: converted never,
    // since it is never expanded.
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nTranslate 4 4 0\nProcedural \"DynamicLoad\" [\"quads\" \"{log}\"] [0 8 0 8 0 0]\n\
         Translate 100 0 0\nProcedural \"DynamicLoad\" [\"quads\" \"{log}.off\"] [0 8 0 8 0 0]\nWorldEnd\n",
        log = log.display()
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    let covered: f64 = r.alpha.iter().map(|&a| a as f64).sum();
    assert_eq!(covered, 64.0);
    let l = lines(&log);
    let count = |w: &str| l.iter().filter(|x| x.starts_with(w)).count();
    // 4 + 16 + 64 children made, plus the converted root: each freed exactly once.
    assert_eq!(count("convert"), 1, "{l:?}");
    assert_eq!(count("make"), 84, "{l:?}");
    assert_eq!(count("free"), 85, "{l:?}");
    let mut made: Vec<&str> = l.iter().filter_map(|x| x.strip_prefix("make ")).collect();
    let mut freed: Vec<&str> = l
        .iter()
        .filter_map(|x| x.strip_prefix("free "))
        .filter(|x| !x.ends_with(" 8"))
        .collect();
    made.sort();
    freed.sort();
    assert_eq!(made, freed, "each child freed once");
    assert!(
        !dir.path().join("quads.log.off").exists(),
        "never expanded, never converted"
    );
    let c = r.counts.unwrap();
    assert_eq!(c.procs_created, 86);
    assert_eq!(c.procs_freed, 86);
}

/// A Procedural2 plugin with a Bound: the box moves from x = 0 at shutter open to x = 10 at
/// shutter close; Subdivide2 emits a sphere on a three-key path whose middle key is
/// `"float lift"` above the straight path.
const MOVING: &str = r#"#include <string.h>
#include <ri.h>

static float lift(RtInt n, RtToken const toks[], RtPointer const vals[]) {
    for (int i = 0; i < n; i++)
        if (strstr(toks[i], "lift")) return *(RtFloat *)vals[i];
    return 0;
}

RtVoid Bound(RtInt n, RtToken const toks[], RtPointer const vals[], RtBound result[2]) {
    RtBound open = { -1, 1, -1, 1, -1, 1 }, close = { 9, 11, -1, 1, -1, 1 };
    memcpy(result[0], open, sizeof open);
    memcpy(result[1], close, sizeof close);
}

RtVoid Subdivide2(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const toks[],
                  RtPointer const vals[]) {
    RiAttributeBegin();
    RiMotionBegin(3, 0.0, 0.5, 1.0);
    RiTranslate(0, 0, 0);
    RiTranslate(5, lift(n, toks, vals), 0);
    RiTranslate(10, 0, 0);
    RiMotionEnd();
    RiSphere(0.5, -0.5, 0.5, 360, RI_NULL);
    RiAttributeEnd();
}
"#;

#[test]
fn check_bounds_catches_a_middle_key_escaping_a_plugins_bound_pair() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "mover", MOVING);
    let scene = |lift: f64| {
        format!(
            "Format 64 48 1\nProjection \"perspective\" \"fov\" [60]\nShutter 0 1\nTranslate -5 0 20\nWorldBegin\nSurface \"constant\"\n\
             Procedural2 \"DynamicLoad\" \"DSOBound\" \"string __dsoname\" \"mover\" \"float lift\" [{lift}]\nWorldEnd\n"
        )
    };
    let run = |lift: f64| {
        std::fs::write(dir.path().join("main.rib"), scene(lift)).unwrap();
        crate::common::streak_in(dir.path())
            .args(["check-bounds", "main.rib"])
            .output()
            .unwrap()
    };
    // Along the pair's straight path: inside at every key.
    let o = run(0.0);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Lifted 3 at the middle key: both end keys are inside, the middle one is 2.5 out.
    let o = run(3.0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("DynamicLoad \"mover\""), "{err}");
    assert!(
        err.contains("by 2.500000") && err.contains("at time 0.5"),
        "{err}"
    );
    // And it renders, moving with its pair.
    let r = render_in(dir.path(), &scene(0.0));
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    assert!(r.alpha.iter().any(|&a| a > 0.0));
}

#[test]
fn arch_names_the_platform_folder_and_rman_architecture_overrides_it() {
    let dir = tempfile::tempdir().unwrap();
    let arch = streak::internals::exec::plugin::arch();
    for sub in [arch.as_str(), "my-site-arch"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
        compile(&dir.path().join(sub), "a_sphere", SEED_SPHERE);
    }
    let src = format!(
        "{CAMERA}Translate 0 0 6\nWorldBegin\nSurface \"constant\"\nProcedural \"DynamicLoad\" [\"$ARCH/a_sphere\" \"1\"] [-1 1 -1 1 -1 1]\nProcedural \"DynamicLoad\" [\"%ARCH/a_sphere.so\" \"1\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"
    );
    std::fs::write(dir.path().join("main.rib"), &src).unwrap();
    let run = |env: Option<&str>| {
        let mut c = crate::common::streak_in(dir.path());
        c.args(["render", "main.rib", "-o", "o.png"]);
        match env {
            Some(v) => c.env("RMAN_ARCHITECTURE", v),
            None => c.env_remove("RMAN_ARCHITECTURE"),
        };
        c.output().unwrap()
    };
    let o = run(None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(Some("my-site-arch"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(Some("no-such-arch"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("cannot find plugin `no-such-arch/a_sphere`"),
        "{err}"
    );
    let o = crate::common::streak_in(Path::new("."))
        .args(["config", "--arch"])
        .env("RMAN_ARCHITECTURE", "my-site-arch")
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "my-site-arch");
}

#[test]
fn a_missing_plugin_and_a_missing_symbol_are_errors_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "sphere2", SEED_SPHERE2);
    let src = format!(
        "{CAMERA}Translate 0 0 6\nWorldBegin\nSurface \"constant\"\n\
         Procedural \"DynamicLoad\" [\"nowhere\" \"1\"] [-1 1 -1 1 -1 1]\n\
         Procedural \"DynamicLoad\" [\"sphere2\" \"1\"] [-1 1 -1 1 -1 1]\n\
         Procedural2 \"DynamicLoad\" \"DSOBound\" \"string __dsoname\" \"sphere2\"\nWorldEnd\n"
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 3, "{:?}", r.messages);
    let all = r.messages.join("\n");
    assert!(
        all.contains("main.rib:8:1: error:") && all.contains("cannot find plugin `nowhere`"),
        "{all}"
    );
    // The Procedural form needs ConvertParameters; DSOBound needs Bound.
    assert!(
        all.contains("main.rib:9:1: error:") && all.contains("does not export `ConvertParameters`"),
        "{all}"
    );
    assert!(
        all.contains("main.rib:10:1: error:") && all.contains("does not export `Bound`"),
        "{all}"
    );
}

#[test]
fn no_exec_refuses_dynamicload() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "a_sphere", SEED_SPHERE);
    let src = format!(
        "{CAMERA}WorldBegin\nProcedural \"DynamicLoad\" [\"a_sphere\" \"1\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"
    );
    std::fs::write(dir.path().join("main.rib"), src).unwrap();
    let o = crate::common::streak_in(dir.path())
        .args(["check-bounds", "--no-exec", "main.rib"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("main.rib:6:1: error:") && err.contains("--no-exec"),
        "{err}"
    );
}

#[test]
fn a_plugin_written_in_rust_renders() {
    // plugins/rust-sphere is its own crate with no dependencies, so it builds offline.
    let dir = tempfile::tempdir().unwrap();
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("plugins/rust-sphere/Cargo.toml");
    let out = Command::new(env!("CARGO"))
        .args(["build", "--release", "--offline", "--manifest-path"])
        .arg(&manifest)
        .arg("--target-dir")
        .arg(dir.path().join("target"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let so = dir.path().join("target/release/libstreak_rust_sphere.so");
    assert!(so.is_file());
    let src = format!(
        "{CAMERA}Translate 0 0 6\nWorldBegin\nSurface \"constant\"\nProcedural2 \"DynamicLoad\" \"SimpleBound\" \"string __dsoname\" \"{}\" \"float[6] __bound\" [-2 2 -2 2 -2 2] \"float radius\" [1.25] \"int copies\" [1]\nWorldEnd\n",
        so.display()
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    let err = sphere_error(&r.alpha, 1.25);
    assert!(err < 0.01, "mean error {err}");
}

/// Exercises the API beyond primitives: queries, archives, instances, attributes and a
/// per-vertex colour list, on the orthographic pixel camera.
const API: &str = r#"#include <string.h>
#include <ri.h>

RtVoid Subdivide2(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const toks[],
                  RtPointer const vals[]) {
    char *name = 0;
    RxInfoType_t ty;
    int count;
    float rate = 0;
    if (RxAttribute("identifier:name", &name, sizeof name, &ty, &count) != 0 || ty != RxInfoStringV)
        return;
    if (RxAttribute("Ri:ShadingRate", &rate, sizeof rate, &ty, &count) != 0 || count != 1)
        return;
    float fmt[3];
    if (RxOption("Ri:Format", fmt, sizeof fmt, &ty, &count) != 0 || fmt[0] != 40)
        return;
    if (strcmp(name, "bob") != 0)
        return;
    /* An archive and an instance, side by side; then a square as wide as the rate. */
    RiReadArchive("square.rib", 0, RI_NULL);
    RiTranslate(2, 0, 0);
    RiObjectInstance((RtObjectHandle)"sq");
    RiTranslate(2, 0, 0);
    RtPoint p[4] = { {0, 0, 0}, {rate, 0, 0}, {rate, 1, 0}, {0, 1, 0} };
    RtColor cs[4] = { {1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0} };
    RiPolygon(4, RI_P, (RtPointer)p, "varying color Cs", (RtPointer)cs, RI_NULL);
}
"#;

#[test]
fn plugins_query_state_read_archives_and_instance_objects() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "api", API);
    std::fs::write(
        dir.path().join("square.rib"),
        "Polygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n",
    )
    .unwrap();
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nObjectBegin \"sq\"\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nObjectEnd\n\
         Attribute \"identifier\" \"name\" \"bob\"\nShadingRate 3\nTranslate 2 2 0\nScale 4 4 1\n\
         Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string __dsoname\" \"api\" \"float[6] __bound\" [0 7 0 1 0 0]\nWorldEnd\n"
    );
    let main = dir.path().join("main.rib");
    let (frames, d) = render_rib(src.as_bytes(), &main.to_string_lossy(), 2);
    assert_eq!(d.errors, 0, "{:?}", d.items);
    let img = &frames[0].result.image;
    let covered: f64 = img.rgba.iter().map(|p| p[3] as f64).sum();
    // Two squares of 4 x 4 pixels (archive, instance) and one of 12 x 4 (the shading
    // rate, 3, times the scale, 4).
    let row: Vec<f32> = (0..40).map(|x| img.rgba[4 * 40 + x][3]).collect();
    assert_eq!(covered, 2.0 * 16.0 + 48.0, "{row:?}");
    // The last square takes its colour from the per-vertex list: red.
    assert_eq!(img.rgba[4 * 40 + 20], [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(img.rgba[4 * 40 + 3], [1.0, 1.0, 1.0, 1.0]);
}

/// Records how many threads are inside its Subdivide2 at once.
const COUNTING: &str = r#"#include <stdio.h>
#include <unistd.h>
#include <ri.h>

static int inside, most;

RtVoid Subdivide2(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const toks[],
                  RtPointer const vals[]) {
    int now = __atomic_add_fetch(&inside, 1, __ATOMIC_SEQ_CST);
    int seen = __atomic_load_n(&most, __ATOMIC_SEQ_CST);
    while (now > seen && !__atomic_compare_exchange_n(&most, &seen, now, 0, __ATOMIC_SEQ_CST, __ATOMIC_SEQ_CST))
        ;
    usleep(20000);
    RtPoint p[4] = { {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0} };
    RiPolygon(4, RI_P, (RtPointer)p, RI_NULL);
    __atomic_sub_fetch(&inside, 1, __ATOMIC_SEQ_CST);
}

int most_inside(void) { return most; }
"#;

#[test]
fn calls_into_one_plugin_are_serialised() {
    let dir = tempfile::tempdir().unwrap();
    let so = compile(dir.path(), "counting", COUNTING);
    // Sixteen procedurals in different buckets, rendered on two threads.
    let mut world = String::new();
    for i in 0..16 {
        world += &format!(
            "AttributeBegin\nTranslate {} {} 0\nProcedural2 \"DynamicLoad\" \"SimpleBound\" \"string __dsoname\" \"counting\" \"float[6] __bound\" [0 1 0 1 0 0]\nAttributeEnd\n",
            (i % 4) * 10 + 2,
            (i / 4) * 7 + 2
        );
    }
    let src = format!(
        "{ORTHO}Option \"limits\" \"bucketsize\" [8 8]\nWorldBegin\nSurface \"constant\"\n{world}WorldEnd\n"
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    assert_eq!(r.alpha.iter().map(|&a| a as f64).sum::<f64>(), 16.0);
    // SAFETY: the library is the one just built; most_inside takes nothing and returns
    // an int. Opening it again finds the copy the renderer loaded.
    let most = unsafe {
        let lib = libloading::Library::new(&so).unwrap();
        let f: libloading::Symbol<unsafe extern "C" fn() -> i32> = lib.get(b"most_inside").unwrap();
        f()
    };
    assert_eq!(most, 1);
}

/// Procedural2 all the way down: Subdivide2 makes two children through RiProcedural2 with
/// its own Subdivide2 and Bound, carrying a "float size" parameter, until squares of 1.
const HALVES: &str = r#"#include <string.h>
#include <ri.h>

static float param(RtInt n, RtToken const toks[], RtPointer const vals[], const char *name, int i) {
    for (int k = 0; k < n; k++)
        if (strstr(toks[k], name)) return ((RtFloat *)vals[k])[i];
    return 0;
}

RtVoid Bound(RtInt n, RtToken const toks[], RtPointer const vals[], RtBound result[2]) {
    float x = param(n, toks, vals, "origin", 0), s = param(n, toks, vals, "size", 0);
    RtBound b = { x, x + s, 0, 1, 0, 0 };
    memcpy(result[0], b, sizeof b);
    memcpy(result[1], b, sizeof b);
}

RtVoid Subdivide2(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const toks[],
                  RtPointer const vals[]) {
    float x = param(n, toks, vals, "origin", 0), s = param(n, toks, vals, "size", 0);
    if (s > 1) {
        for (int i = 0; i < 2; i++) {
            RtFloat origin = x + i * s / 2, size = s / 2;
            RiProcedural2(Subdivide2, Bound, "float origin", &origin, "float size", &size, RI_NULL);
        }
        return;
    }
    RtPoint p[4] = { {x, 0, 0}, {x + 1, 0, 0}, {x + 1, 1, 0}, {x, 1, 0} };
    RiPolygon(4, RI_P, (RtPointer)p, RI_NULL);
}
"#;

#[test]
fn a_procedural2_plugin_recurses_with_its_own_subdivide2_and_bound() {
    let dir = tempfile::tempdir().unwrap();
    compile(dir.path(), "halves", HALVES);
    let src = format!(
        "{ORTHO}WorldBegin\nSurface \"constant\"\nTranslate 4 4 0\nScale 1 4 1\n\
         Procedural2 \"DynamicLoad\" \"DSOBound\" \"string __dsoname\" \"halves\" \"float origin\" [0] \"float size\" [16]\nWorldEnd\n"
    );
    let r = render_in(dir.path(), &src);
    assert_eq!(r.errors, 0, "{:?}", r.messages);
    // Sixteen unit squares side by side, 4 pixels tall: 64 pixels.
    assert_eq!(r.alpha.iter().map(|&a| a as f64).sum::<f64>(), 64.0);
    let c = r.counts.unwrap();
    // 1 + 2 + 4 + 8 + 16 procedurals, all expanded and freed.
    assert_eq!(
        (c.procs_created, c.procs_expanded, c.procs_freed),
        (31, 31, 31)
    );
    // And check-bounds finds every child inside its parent's Bound.
    std::fs::write(dir.path().join("main.rib"), &src).unwrap();
    let o = crate::common::streak_in(dir.path())
        .args(["check-bounds", "main.rib"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && out.contains("31 procedurals expanded"),
        "{out}"
    );
}
