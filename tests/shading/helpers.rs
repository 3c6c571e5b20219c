//! Synthetic grids and shorthands for compiling and running shaders.

use std::sync::Arc;

use streak::internals::sl::lex::Loader;
use streak::internals::sl::run::Value;
use streak::internals::sl::{Instance, Options, Program, ProgramLights, RunResult, ShadingGrid};
use streak::session::{RenderedFrame, render_rib};

/// Compiles `src`; panics with the located errors on failure (a test's own shader).
pub fn compile(src: &str) -> Arc<Program> {
    compile_with(src, &Options::default())
}

pub fn compile_with(src: &str, opts: &Options) -> Arc<Program> {
    match streak::internals::sl::compile_source("test.sl", src, &Loader::default(), opts) {
        Ok(c) => c.program,
        Err(e) => panic!("{e}"),
    }
}

/// The first error of compiling `src` (formatted), or None when it compiles.
pub fn compile_error(src: &str) -> Option<String> {
    compile_error_with(src, &Loader::default())
}

pub fn compile_error_with(src: &str, loader: &Loader) -> Option<String> {
    match streak::internals::sl::compile_source("test.sl", src, loader, &Options::default()) {
        Ok(_) => None,
        Err(e) => {
            let first = e.first().expect("an error").clone();
            Some(e.format_one(&first))
        }
    }
}

/// A flat grid of `w` x `h` points on the plane z = `z` in camera space, spanning x and y
/// in [-half, half], facing the eye (N = -z), with u, v, s, t across it.
pub fn plane(w: usize, h: usize, z: f32, half: f32) -> ShadingGrid {
    let n = w * h;
    let mut g = ShadingGrid::new(n);
    g.shape = Some((w, h));
    let mut p = Vec::new();
    let mut u = Vec::new();
    let mut v = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let fu = if w > 1 {
                i as f32 / (w - 1) as f32
            } else {
                0.0
            };
            let fv = if h > 1 {
                j as f32 / (h - 1) as f32
            } else {
                0.0
            };
            u.push(fu);
            v.push(fv);
            p.push([(fu * 2.0 - 1.0) * half, (fv * 2.0 - 1.0) * half, z]);
        }
    }
    g.set3("P", &p);
    let i: Vec<[f32; 3]> = p.clone();
    g.set3("I", &i);
    g.set3("N", &vec![[0.0, 0.0, -1.0]; n]);
    g.set3("Ng", &vec![[0.0, 0.0, -1.0]; n]);
    g.set3("Cs", &vec![[1.0, 1.0, 1.0]; n]);
    g.set3("Os", &vec![[1.0, 1.0, 1.0]; n]);
    g.set("u", u.clone());
    g.set("v", v.clone());
    g.set("s", u);
    g.set("t", v);
    g.set("du", vec![if w > 1 { 1.0 / (w - 1) as f32 } else { 1.0 }]);
    g.set("dv", vec![if h > 1 { 1.0 / (h - 1) as f32 } else { 1.0 }]);
    g.set("E", vec![0.0, 0.0, 0.0]);
    g
}

/// A grid on the front of a sphere of radius `r` centred at (0, 0, `cz`), over polar
/// angles up to `max_theta` from the direction towards the eye.
pub fn sphere_cap(w: usize, h: usize, r: f32, cz: f32, max_theta: f32) -> ShadingGrid {
    let n = w * h;
    let mut g = ShadingGrid::new(n);
    g.shape = Some((w, h));
    let mut p = Vec::new();
    let mut nn = Vec::new();
    let mut u = Vec::new();
    let mut v = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let fu = i as f32 / (w - 1) as f32;
            let fv = j as f32 / (h - 1) as f32;
            let theta = fv * max_theta;
            let phi = fu * std::f32::consts::TAU;
            // Towards the eye is -z.
            let d = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                -theta.cos(),
            ];
            p.push([d[0] * r, d[1] * r, cz + d[2] * r]);
            nn.push(d);
            u.push(fu);
            v.push(fv);
        }
    }
    g.set3("P", &p);
    g.set3("I", &p);
    g.set3("N", &nn);
    g.set3("Ng", &nn);
    g.set3("Cs", &vec![[1.0, 1.0, 1.0]; n]);
    g.set3("Os", &vec![[1.0, 1.0, 1.0]; n]);
    g.set("u", u.clone());
    g.set("v", v.clone());
    g.set("s", u);
    g.set("t", v);
    g.set("du", vec![1.0 / (w - 1) as f32]);
    g.set("dv", vec![1.0 / (h - 1) as f32]);
    g
}

/// Points along a line: s from 0 to 1 in `n` steps, with P = (s, 0, 1).
pub fn line(n: usize) -> ShadingGrid {
    let mut g = plane(n, 1, 1.0, 0.5);
    let s: Vec<f32> = (0..n).map(|i| i as f32 / (n - 1) as f32).collect();
    g.set("s", s);
    g
}

/// Reads a standard shader from shaders/.
pub fn standard(name: &str) -> Arc<Program> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("shaders")
        .join(format!("{name}.sl"));
    match streak::internals::sl::compile_file(&path, &[], &Options::default()) {
        Ok(c) => c.program,
        Err(e) => panic!("{e}"),
    }
}

pub fn instance(p: &Arc<Program>, params: &[(&str, Value)]) -> Instance {
    let mut i = Instance::new(p.clone());
    for (k, v) in params {
        i.set(k, v.clone()).unwrap_or_else(|e| panic!("{e}"));
    }
    i
}

pub fn f(v: &[f32]) -> Value {
    Value::Floats(v.to_vec())
}

/// Runs surface `s` over `grid` under light instances `lights`.
pub fn shade(s: &Instance, grid: &ShadingGrid, lights: &[&Instance]) -> RunResult {
    let mut ls = ProgramLights::new(lights.to_vec());
    streak::internals::sl::run(s, grid, &mut ls, &[])
}

/// Runs source `src` (a surface with an output parameter `r`) over `grid` and gives r.
pub fn eval(src: &str, grid: &ShadingGrid) -> Vec<f32> {
    let p = compile(src);
    let r = shade(&Instance::new(p), grid, &[]);
    r.param("r").expect("an output r")
}

/// `surface t(output varying float r = 0;) { r = EXPR; }` over `grid`.
pub fn eval_float(expr: &str, grid: &ShadingGrid) -> Vec<f32> {
    eval(
        &format!("surface t(output varying float r = 0;) {{ r = {expr}; }}"),
        grid,
    )
}

/// As eval_float for a colour or point expression: component-major triples.
pub fn eval_triple(ty: &str, expr: &str, grid: &ShadingGrid) -> Vec<[f32; 3]> {
    let v = eval(
        &format!("surface t(output varying {ty} r = 0;) {{ r = {expr}; }}"),
        grid,
    );
    let n = v.len() / 3;
    (0..n).map(|i| [v[i], v[n + i], v[2 * n + i]]).collect()
}

pub fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[track_caller]
pub fn assert_close(got: &[f32], want: impl Fn(usize) -> f32, tol: f32, what: &str) {
    for (i, &g) in got.iter().enumerate() {
        let w = want(i);
        assert!(close(g, w, tol), "{what}: point {i}: got {g}, want {w}");
    }
}

/// Renders `body` with the shaders `files` (file name, source) on the shader searchpath,
/// in a `w` x `h` orthographic view of [-1, 1]^2 at 4 x 4 samples a pixel, box filter,
/// ShadingRate 0.25. Panics on an error; the frame and every message reported.
pub fn render_with_shaders(
    files: &[(&str, &str)],
    w: u32,
    h: u32,
    body: &str,
) -> (RenderedFrame, Vec<String>) {
    render_in_square(files, (w, h), "PixelFilter \"box\" 1 1", body, 1)
}

/// `render_with_shaders` with `options` (displays, the filter) before WorldBegin, in place
/// of the box filter, on `threads` workers.
pub fn render_in_square(
    files: &[(&str, &str)],
    (w, h): (u32, u32),
    options: &str,
    body: &str,
    threads: usize,
) -> (RenderedFrame, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    for (name, src) in files {
        std::fs::write(dir.path().join(name), src).unwrap();
    }
    let rib = format!(
        "Option \"searchpath\" \"shader\" [\"{}\"]\nFormat {w} {h} 1\nPixelSamples 4 4\n\
         ShadingRate 0.25\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n{options}\n\
         WorldBegin\n{body}\nWorldEnd\n",
        dir.path().display()
    );
    let (mut frames, d) = render_rib(rib.as_bytes(), "test.rib", threads);
    let msgs: Vec<String> = d.items.iter().map(|x| x.to_string()).collect();
    assert_eq!(d.errors, 0, "{msgs:?}");
    assert_eq!(frames.len(), 1);
    (frames.remove(0), msgs)
}
