//! The geometry calls beyond quadrics and polygons: patches, patch meshes, NURBS and trim
//! curves, points, curves, subdivision meshes, blobbies, named geometry and solids. Each
//! works out the class sizes its parameter list has from its own arguments (and the
//! current basis steps, for cubic meshes and curves), as RISpec 3.2 counts them, and
//! feeds the request of the same name.

use std::ffi::{c_char, c_void};

use super::{ClassSizes, c_str, counts_of, send_typed, send_with_params, slice, widen, with};
use crate::rib::{Arg, ParamList, Typed};

/// Reports a call whose own arguments make its class sizes undefined; its parameter list
/// cannot be read, so the request is not made.
fn refuse(request: &str, why: String) {
    with(|_, diags, loc, _| diags.error(&loc, format!("{request}: {why}")));
}

/// Reads a C string argument, reporting a null one.
///
/// # Safety
/// `p` is null or a NUL-terminated string.
unsafe fn name_arg(request: &str, what: &str, p: *const c_char) -> Option<String> {
    // SAFETY: the caller's promise.
    let s = unsafe { c_str(p) }.map(str::to_string);
    if s.is_none() {
        refuse(request, format!("a null or non-UTF-8 {what}"));
    }
    s
}

fn sizes(uniform: usize, varying: usize, vertex: usize, facevarying: usize) -> ClassSizes {
    ClassSizes {
        uniform,
        varying,
        vertex,
        facevarying,
    }
}

/// Patches along one direction of a mesh of `n` control points, or why there are none.
fn patches_along(n: i32, periodic: bool, cubic: bool, step: i32) -> Result<usize, String> {
    let step = step.max(1);
    let ok = match (cubic, periodic) {
        (false, _) => n >= 2,
        (true, true) => n >= step && n % step == 0,
        (true, false) => n >= 4 && (n - 4) % step == 0,
    };
    if !ok {
        let kind = if cubic {
            format!("cubic spans of step {step}")
        } else {
            "linear spans".to_string()
        };
        return Err(format!("{n} control points do not make whole {kind}"));
    }
    Ok(match (cubic, periodic) {
        (false, true) => n,
        (false, false) => n - 1,
        (true, true) => n / step,
        (true, false) => (n - 4) / step + 1,
    } as usize)
}

fn patch_type(request: &str, t: &str) -> Option<bool> {
    match t {
        "bilinear" => Some(false),
        "bicubic" => Some(true),
        other => {
            refuse(
                request,
                format!("unknown patch type \"{other}\" (bilinear or bicubic)"),
            );
            None
        }
    }
}

fn wrap(request: &str, w: &str) -> Option<bool> {
    match w {
        "periodic" => Some(true),
        "nonperiodic" => Some(false),
        other => {
            refuse(
                request,
                format!("unknown wrap mode \"{other}\" (periodic or nonperiodic)"),
            );
            None
        }
    }
}

/// The current basis steps (u, v), which decide a cubic mesh's patch count.
fn basis_steps() -> (i32, i32) {
    with(|ctx, _, _, _| {
        let b = &ctx.attributes().basis;
        (b.0.step, b.1.step)
    })
    .unwrap_or((3, 3))
}

/// # Safety
/// `ty` is a NUL-terminated string; the list is as for [`super::params::read`] with a
/// patch's class sizes (16 vertices when bicubic, 4 otherwise; 4 varying).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPatchV(
    ty: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let Some(t) = (unsafe { name_arg("RiPatch", "type", ty) }) else {
        return;
    };
    let Some(cubic) = patch_type("RiPatch", &t) else {
        return;
    };
    let vertex = if cubic { 16 } else { 4 };
    let s = sizes(1, 4, vertex, 4);
    // SAFETY: the caller's promise.
    unsafe { send_with_params(Typed::Patch { ty: &t }, s, n, tokens, values) }
}

/// # Safety
/// The strings are NUL-terminated; the list is as for [`super::params::read`] with the
/// mesh's class sizes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPatchMeshV(
    ty: *const c_char,
    nu: i32,
    uwrap: *const c_char,
    nv: i32,
    vwrap: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    const R: &str = "RiPatchMesh";
    // SAFETY: the caller's promise.
    let (Some(t), Some(uw), Some(vw)) = (unsafe {
        (
            name_arg(R, "type", ty),
            name_arg(R, "uwrap", uwrap),
            name_arg(R, "vwrap", vwrap),
        )
    }) else {
        return;
    };
    let (Some(cubic), Some(uper), Some(vper)) = (patch_type(R, &t), wrap(R, &uw), wrap(R, &vw))
    else {
        return;
    };
    let (us, vs) = basis_steps();
    let (nup, nvp) = match (
        patches_along(nu, uper, cubic, us),
        patches_along(nv, vper, cubic, vs),
    ) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) => return refuse(R, format!("in u, {e}")),
        (_, Err(e)) => return refuse(R, format!("in v, {e}")),
    };
    let vary_u = if uper { nup } else { nup + 1 };
    let vary_v = if vper { nvp } else { nvp + 1 };
    let s = sizes(
        nup * nvp,
        vary_u * vary_v,
        (nu as usize) * (nv as usize),
        vary_u * vary_v,
    );
    let t = Typed::PatchMesh {
        ty: &t,
        nu,
        uwrap: &uw,
        nv,
        vwrap: &vw,
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, s, n, tokens, values) }
}

/// # Safety
/// `uknot` holds `nu + uorder` floats and `vknot` `nv + vorder`; the list is as for
/// [`super::params::read`] with the patch's class sizes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiNuPatchV(
    nu: i32,
    uorder: i32,
    uknot: *const f32,
    umin: f32,
    umax: f32,
    nv: i32,
    vorder: i32,
    vknot: *const f32,
    vmin: f32,
    vmax: f32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    const R: &str = "RiNuPatch";
    for (count, order, which) in [(nu, uorder, "u"), (nv, vorder, "v")] {
        if order < 1 || count < order {
            return refuse(
                R,
                format!(
                    "n{which} ({count}) must be at least {which}order ({order}), which must be positive"
                ),
            );
        }
    }
    // SAFETY: the caller's promise on the knot vectors' lengths.
    let (uk, vk) = unsafe { (slice(uknot, nu + uorder), slice(vknot, nv + vorder)) };
    let (su, sv) = ((nu - uorder + 1) as usize, (nv - vorder + 1) as usize);
    let s = sizes(
        su * sv,
        (su + 1) * (sv + 1),
        (nu as usize) * (nv as usize),
        (su + 1) * (sv + 1),
    );
    let (uknot, vknot) = (widen(uk), widen(vk));
    let t = Typed::NuPatch {
        nu,
        uorder,
        uknot: &uknot,
        umin: f64::from(umin),
        umax: f64::from(umax),
        nv,
        vorder,
        vknot: &vknot,
        vmin: f64::from(vmin),
        vmax: f64::from(vmax),
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, s, n, tokens, values) }
}

/// # Safety
/// The arrays hold the counts RISpec gives: `ncurves` has `nloops` entries; `order`,
/// `min`, `max` and `n` one per curve; `knot` the sum of `order + n`; `u`, `v`, `w` the
/// sum of `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiTrimCurve(
    nloops: i32,
    ncurves: *const i32,
    order: *const i32,
    knot: *const f32,
    min: *const f32,
    max: *const f32,
    nvert: *const i32,
    u: *const f32,
    v: *const f32,
    w: *const f32,
) {
    // SAFETY: the caller's promise (each count read before the array it sizes).
    unsafe {
        let (loops, curves) = counts_of(ncurves, nloops);
        let orders = slice(order, curves).to_vec();
        let (ns, points) = counts_of(nvert, curves);
        let knots: i32 = orders
            .iter()
            .zip(&ns)
            .map(|(&o, &k)| o.max(0) + k.max(0))
            .sum();
        let t = Typed::TrimCurve {
            ncurves: &loops,
            order: &orders,
            knot: &widen(slice(knot, knots)),
            min: &widen(slice(min, curves)),
            max: &widen(slice(max, curves)),
            n: &ns,
            u: &widen(slice(u, points)),
            v: &widen(slice(v, points)),
            w: &widen(slice(w, points)),
        };
        send_typed(t, ParamList::default());
    }
}

/// # Safety
/// The list is as for [`super::params::read`], with `npoints` vertices.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPointsV(
    npoints: i32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    let p = npoints.max(0) as usize;
    // SAFETY: the caller's promise.
    unsafe { send_with_params(Typed::Points {}, sizes(1, p, p, p), n, tokens, values) }
}

/// # Safety
/// The strings are NUL-terminated, `nvertices` holds `ncurves` ints, and the list is as
/// for [`super::params::read`] with the curves' class sizes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiCurvesV(
    ty: *const c_char,
    ncurves: i32,
    nvertices: *const i32,
    wrap_mode: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    const R: &str = "RiCurves";
    // SAFETY: the caller's promise.
    let (Some(t), Some(wm)) =
        (unsafe { (name_arg(R, "type", ty), name_arg(R, "wrap", wrap_mode)) })
    else {
        return;
    };
    let cubic = match t.as_str() {
        "linear" => false,
        "cubic" => true,
        other => {
            return refuse(
                R,
                format!("unknown curve type \"{other}\" (linear or cubic)"),
            );
        }
    };
    let Some(periodic) = wrap(R, &wm) else { return };
    // SAFETY: the caller's promise.
    let (counts, vertex) = unsafe { counts_of(nvertices, ncurves) };
    let step = basis_steps().1.max(1);
    let mut varying = 0usize;
    for &nv in &counts {
        // A curve's varying values sit at its segment ends.
        let segs = if cubic {
            patches_along(nv, periodic, true, step)
        } else if periodic {
            Ok(nv.max(0) as usize)
        } else {
            Ok((nv - 1).max(0) as usize)
        };
        match segs {
            Ok(s) => varying += if periodic { s } else { s + 1 },
            Err(e) => return refuse(R, format!("a curve of {e}")),
        }
    }
    let s = sizes(counts.len(), varying, vertex as usize, varying);
    let t = Typed::Curves {
        ty: &t,
        nvertices: &counts,
        wrap: &wm,
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, s, n, tokens, values) }
}

/// C strings as RIB string values; a null entry is reported.
///
/// # Safety
/// `p` points to `n` pointers, each null or a NUL-terminated string.
unsafe fn strings(p: *const *const c_char, n: i32) -> Vec<String> {
    // SAFETY: the caller's promise.
    unsafe { slice(p, n) }
        .iter()
        // SAFETY: as above.
        .map(|&s| unsafe { c_str(s) }.unwrap_or("").to_string())
        .collect()
}

fn ints(v: Vec<i32>) -> Arg {
    Arg::Floats(v.into_iter().map(f64::from).collect())
}

/// The positional arguments of a subdivision mesh, as the RIB parser keeps them.
///
/// # Safety
/// The arrays hold the counts RISpec gives for `nfaces` faces and `ntags` tags.
#[allow(clippy::too_many_arguments)]
unsafe fn subdivision_args(
    scheme: *const c_char,
    nfaces: i32,
    nvertices: *const i32,
    vertices: *const i32,
    ntags: i32,
    tags: *const *const c_char,
    nargs: *const i32,
    intargs: *const i32,
    floatargs: *const f32,
) -> (Vec<Arg>, i32) {
    // SAFETY: the caller's promise (each count read before the array it sizes).
    unsafe {
        let (counts, corners) = counts_of(nvertices, nfaces);
        let idx = slice(vertices, corners).to_vec();
        let tag_names = strings(tags, ntags);
        let na = slice(nargs, ntags.max(0) * 3).to_vec();
        let sum = |k: usize| na.iter().skip(k).step_by(3).map(|&x| x.max(0)).sum::<i32>();
        let (ni, nf, ns) = (sum(0), sum(1), sum(2));
        let args = vec![
            Arg::Str(c_str(scheme).unwrap_or("").to_string()),
            ints(counts),
            ints(idx),
            Arg::Strs(tag_names),
            ints(na),
            ints(slice(intargs, ni).to_vec()),
            Arg::Floats(widen(slice(floatargs, nf))),
        ];
        (args, ns)
    }
}

/// Subdivision meshes are not rendered yet: the request warns as in RIB. Its parameter
/// list is not read (the request's table row takes none).
///
/// # Safety
/// The arrays hold the counts RISpec gives.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiSubdivisionMeshV(
    scheme: *const c_char,
    nfaces: i32,
    nvertices: *const i32,
    vertices: *const i32,
    ntags: i32,
    tags: *const *const c_char,
    nargs: *const i32,
    intargs: *const i32,
    floatargs: *const f32,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let (args, _) = unsafe {
        subdivision_args(
            scheme, nfaces, nvertices, vertices, ntags, tags, nargs, intargs, floatargs,
        )
    };
    send_typed(
        Typed::SubdivisionMesh { values: &args },
        ParamList::default(),
    );
}

/// As [`RiSubdivisionMeshV`], with string tag arguments.
///
/// # Safety
/// The arrays hold the counts RISpec gives.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiHierarchicalSubdivisionMeshV(
    scheme: *const c_char,
    nfaces: i32,
    nvertices: *const i32,
    vertices: *const i32,
    ntags: i32,
    tags: *const *const c_char,
    nargs: *const i32,
    intargs: *const i32,
    floatargs: *const f32,
    stringargs: *const *const c_char,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let (mut args, ns) = unsafe {
        subdivision_args(
            scheme, nfaces, nvertices, vertices, ntags, tags, nargs, intargs, floatargs,
        )
    };
    // SAFETY: the caller's promise.
    args.push(Arg::Strs(unsafe { strings(stringargs, ns) }));
    send_typed(
        Typed::HierarchicalSubdivisionMesh { values: &args },
        ParamList::default(),
    );
}

/// Blobbies are not rendered yet: the request warns as in RIB, and its parameter list is
/// not read.
///
/// # Safety
/// `code` holds `ncode` ints, `flt` `nflt` floats and `strs` `nstr` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiBlobbyV(
    nleaf: i32,
    ncode: i32,
    code: *const i32,
    nflt: i32,
    flt: *const f32,
    nstr: i32,
    strs: *const *const c_char,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let args = unsafe {
        vec![
            Arg::Float(nleaf as f64),
            ints(slice(code, ncode).to_vec()),
            Arg::Floats(widen(slice(flt, nflt))),
            Arg::Strs(strings(strs, nstr)),
        ]
    };
    send_typed(Typed::Blobby { values: &args }, ParamList::default());
}

/// # Safety
/// `ty` is a NUL-terminated string; the list is as for [`super::params::read`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiGeometryV(
    ty: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe { super::send_named(|ty| Typed::Geometry { ty }, ty, n, tokens, values) }
}

/// # Safety
/// `op` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiSolidBegin(op: *const c_char) {
    // SAFETY: forwarded.
    unsafe { super::send_str(|operation| Typed::SolidBegin { operation }, op) }
}

#[unsafe(no_mangle)]
pub extern "C" fn RiSolidEnd() {
    send_typed(Typed::SolidEnd {}, ParamList::default());
}
