//! The RenderMan C API that plugins call back into (`include/ri.h`). Each call becomes a
//! [`Request`] fed to the scene builder bound to the calling thread, so a plugin's output
//! goes through exactly the checks a RIB file's does. The variadic forms live in
//! `csrc/ri_shim.c`, which gathers their arguments and calls the V forms here.
//!
//! A binding exists only while the renderer is inside a plugin's Subdivide or
//! Subdivide2, on that thread; a call made at any other time is counted and ignored.
//!
//! # Parameter lists
//!
//! A V call's parameter list is `n` tokens and `n` values: `tokens` and `values` point to
//! `n` entries each, and each value points to at least as many elements of its token's
//! type as the token's class and the call's class sizes ask for (strings as an array of
//! NUL-terminated `char *`). Tokens are declared names or inline declarations.
//!
//! # Query results
//!
//! `RxAttribute` and `RxOption` copy the answer into `result`, which points to
//! `resultlen` writable bytes; `ty` and `count`, when not null, receive its type and its
//! number of elements.

/// Exports, for each `RiNameV => Kind`, the C call `RiNameV(name, n, tokens, values)` that
/// sends request `Kind` with the name and the parameter list: the shape that options and
/// the non-surface shaders share. Defined before the modules that use it.
macro_rules! named_list_calls {
    ($($name:ident => $kind:ident),* $(,)?) => {
        $(
            /// # Safety
            /// `name` is a NUL-terminated string; the list is as for
            /// [`super::params::read`] with one element per class.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(
                name: *const c_char,
                n: i32,
                tokens: *const *const c_char,
                values: *const *const c_void,
            ) {
                // SAFETY: forwarded.
                unsafe { send_named(|name| Typed::$kind { name }, name, n, tokens, values) }
            }
        )*
    };
}

mod control;
mod filters;
mod geometry;
mod options;
mod params;
mod state;

use std::cell::Cell;
use std::ffi::{c_char, c_void};
use std::ptr::NonNull;
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};

use crate::exec::plugin::{Blind, CParams, FreeFn, Plugin, Subdiv2Fn, SubdivFn};
use crate::geom::Aabb;
use crate::ri::{BoundPair, Context, ProcKind};
use crate::rib::params::parse_decl;
use crate::rib::{Diagnostics, Handle, Kind, Loc, ParamList, Request, RiHandler, Typed};

pub(crate) use control::CONTEXT_HANDLE;
pub(crate) use params::{ClassSizes, c_str};

/// What a plugin call writes into.
struct Binding {
    ctx: NonNull<Context<'static>>,
    diags: NonNull<Diagnostics>,
    /// Names the plugin and its data in diagnostics; the line is the call's number.
    label: Arc<str>,
    calls: u32,
    plugin: Option<Arc<Plugin>>,
}

thread_local! {
    static BINDING: Cell<Option<NonNull<Binding>>> = const { Cell::new(None) };
}

/// Ri calls made with no binding (outside any Subdivide), which do nothing.
pub static STRAY_CALLS: AtomicU64 = AtomicU64::new(0);

/// `RiLastError` (ri.h): the outcome of the last Ri call. An atomic, because plugins on
/// different threads call in at once; it has the size and alignment of the `RtInt` that C
/// reads.
#[unsafe(no_mangle)]
pub static RiLastError: AtomicI32 = AtomicI32::new(0);

/// The RIE_ codes RiLastError takes (ri.h gives the spec's values).
const RIE_NOERROR: i32 = 0;
const RIE_NOTSTARTED: i32 = 23;
const RIE_ILLSTATE: i32 = 28;

/// Runs `f` (a call into a plugin) with Ri calls on this thread going to `ctx`.
pub(crate) fn bind<R>(
    ctx: &mut Context<'static>,
    diags: &mut Diagnostics,
    label: &str,
    plugin: Option<Arc<Plugin>>,
    f: impl FnOnce() -> R,
) -> R {
    let mut b = Binding {
        ctx: NonNull::from(ctx),
        diags: NonNull::from(diags),
        label: Arc::from(label),
        calls: 0,
        plugin,
    };
    let prev = BINDING.with(|c| c.replace(Some(NonNull::from(&mut b))));
    // Restores the previous binding even if `f` unwinds.
    struct Restore(Option<NonNull<Binding>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            BINDING.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(prev);
    f()
}

/// Whether no plugin call is being served on this thread; such a call is counted and does
/// nothing (functions that return a handle return null without making one).
fn stray() -> bool {
    if BINDING.with(Cell::get).is_some() {
        return false;
    }
    STRAY_CALLS.fetch_add(1, Ordering::Relaxed);
    RiLastError.store(RIE_NOTSTARTED, Ordering::Relaxed);
    true
}

/// Runs `f` with the bound context, its diagnostics and the location for this call.
fn with<R>(
    f: impl FnOnce(&mut Context<'static>, &mut Diagnostics, Loc, &Binding) -> R,
) -> Option<R> {
    let Some(mut b) = BINDING.with(Cell::get) else {
        STRAY_CALLS.fetch_add(1, Ordering::Relaxed);
        RiLastError.store(RIE_NOTSTARTED, Ordering::Relaxed);
        return None;
    };
    // SAFETY: a binding is installed only by `bind`, which keeps the Binding and the
    // context and diagnostics it points to alive, and unborrowed, until it is removed; it
    // is only ever read on the thread that installed it (a thread-local), and Ri calls do
    // not nest (a request never calls back into a plugin), so these are the only live
    // references.
    let b = unsafe { b.as_mut() };
    b.calls += 1;
    let loc = Loc::new(b.label.clone(), b.calls, 0);
    // SAFETY: as above.
    let (ctx, diags) = unsafe { (b.ctx.as_mut(), b.diags.as_mut()) };
    let before = diags.errors;
    let r = f(ctx, diags, loc, b);
    let code = if diags.errors > before {
        RIE_ILLSTATE
    } else {
        RIE_NOERROR
    };
    RiLastError.store(code, Ordering::Relaxed);
    Some(r)
}

/// Feeds one request made from typed arguments (`rib::Typed`, the request table's own
/// shape, so it always conforms) to the bound context.
fn send_typed(t: Typed<'_>, params: ParamList) {
    with(|ctx, diags, loc, _| ctx.request(Request::from_typed(t, loc, params), diags));
}

/// `N` floats widened for a typed argument; None, reported as a malformed call of `kind`,
/// when the caller gave another number (a null pointer gives none).
fn array<const N: usize>(kind: Kind, v: &[f32]) -> Option<[f64; N]> {
    match <[f32; N]>::try_from(v) {
        Ok(a) => Some(a.map(f64::from)),
        Err(_) => {
            malformed(kind);
            None
        }
    }
}

/// Reports a call of `kind` whose arguments the request cannot be made of.
fn malformed(kind: Kind) {
    with(|_, diags, loc, _| diags.error(&loc, format!("{}: malformed call", kind.name())));
}

/// Reads a C parameter list for the request `t` and feeds the request.
///
/// # Safety
/// As for [`params::read`].
unsafe fn send_with_params(
    t: Typed<'_>,
    sizes: ClassSizes,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    let read = with(|ctx, diags, loc, _| {
        // SAFETY: the caller's promise.
        let r = unsafe { params::read(ctx.declarations(), sizes, n, tokens, values) };
        r.map_err(|why| diags.error(&loc, format!("Ri{}: {why}", t.kind().name())))
            .ok()
    });
    if let Some(Some(p)) = read {
        send_typed(t, p);
    }
}

/// C floats widened to the request table's `f64`.
fn widen(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| f64::from(x)).collect()
}

/// # Safety
/// `p` points to `n` readable values (or `n` is 0).
unsafe fn slice<'a, T>(p: *const T, n: i32) -> &'a [T] {
    if p.is_null() || n <= 0 {
        return &[];
    }
    // SAFETY: the caller's promise.
    unsafe { std::slice::from_raw_parts(p, n as usize) }
}

// The C entry points. Every pointer argument is, by the RenderMan C binding, either null
// where the binding allows it or valid for the sizes the request implies; each function
// states what it reads. `#[unsafe(no_mangle)]` gives them their C names for plugins.

/// # Safety
/// `request` is a NUL-terminated string (the shim passes a literal).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn streak_param_list_truncated(request: *const c_char) {
    // SAFETY: the shim passes a string literal.
    let name = unsafe { c_str(request) }.unwrap_or("Ri call").to_string();
    with(|_, diags, loc, _| {
        diags.error(
            &loc,
            format!("{name}: more than 256 parameters; the rest were dropped"),
        )
    });
}

macro_rules! simple {
    ($($name:ident => $kind:ident),* $(,)?) => {
        $(
            #[unsafe(no_mangle)]
            pub extern "C" fn $name() {
                send_typed(Typed::$kind {}, ParamList::default());
            }
        )*
    };
}

simple! {
    RiAttributeBegin => AttributeBegin,
    RiAttributeEnd => AttributeEnd,
    RiTransformBegin => TransformBegin,
    RiTransformEnd => TransformEnd,
    RiIdentity => Identity,
    RiReverseOrientation => ReverseOrientation,
    RiMotionEnd => MotionEnd,
}

/// # Safety
/// `color` points to 3 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiColor(color: *const f32) {
    // SAFETY: RtColor is 3 floats.
    if let Some(rgb) = array(Kind::Color, unsafe { slice(color, 3) }) {
        send_typed(Typed::Color { rgb: &rgb }, ParamList::default());
    }
}

/// # Safety
/// `color` points to 3 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiOpacity(color: *const f32) {
    // SAFETY: RtColor is 3 floats.
    if let Some(rgb) = array(Kind::Opacity, unsafe { slice(color, 3) }) {
        send_typed(Typed::Opacity { rgb: &rgb }, ParamList::default());
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn RiShadingRate(size: f32) {
    let rate = f64::from(size);
    send_typed(Typed::ShadingRate { rate }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiSides(sides: i32) {
    send_typed(Typed::Sides { sides }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiMatte(onoff: i16) {
    let on = i32::from(onoff);
    send_typed(Typed::Matte { on }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiRelativeDetail(rd: f32) {
    let detail = f64::from(rd);
    send_typed(Typed::RelativeDetail { detail }, ParamList::default());
}

/// Sends the request `make` makes of a string, its one argument.
///
/// # Safety
/// `s` is null or a NUL-terminated string.
unsafe fn send_str(make: fn(&str) -> Typed<'_>, s: *const c_char) {
    // SAFETY: the caller's promise.
    match unsafe { c_str(s) } {
        Some(s) => send_typed(make(s), ParamList::default()),
        None => {
            let kind = make("").kind();
            with(|_, diags, loc, _| {
                diags.error(&loc, format!("Ri{}: a null or non-UTF-8 name", kind.name()))
            });
        }
    }
}

/// # Safety
/// `o` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiOrientation(o: *const c_char) {
    // SAFETY: forwarded.
    unsafe { send_str(|orientation| Typed::Orientation { orientation }, o) }
}

/// # Safety
/// `space` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiCoordinateSystem(space: *const c_char) {
    // SAFETY: forwarded.
    unsafe { send_str(|name| Typed::CoordinateSystem { name }, space) }
}

/// # Safety
/// `space` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiCoordSysTransform(space: *const c_char) {
    // SAFETY: forwarded.
    unsafe { send_str(|name| Typed::CoordSysTransform { name }, space) }
}

/// Object and light handles from C are names: `(RtObjectHandle)"name"`, as the handles of
/// a RIB file's `ObjectBegin "name"` are.
///
/// # Safety
/// `handle` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiObjectInstance(handle: *const c_char) {
    // SAFETY: the handle is a name (see above).
    match unsafe { c_str(handle) } {
        Some(h) => send_typed(
            Typed::ObjectInstance {
                handle: Handle::Name(h),
            },
            ParamList::default(),
        ),
        None => {
            with(|_, diags, loc, _| diags.error(&loc, "RiObjectInstance: a null handle"));
        }
    }
}

/// # Safety
/// `light` is a NUL-terminated string (a light's name).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiIlluminate(light: *const c_char, onoff: i16) {
    // SAFETY: the handle is a name.
    if let Some(h) = unsafe { c_str(light) } {
        let (light, on) = (Handle::Name(h), i32::from(onoff));
        send_typed(Typed::Illuminate { light, on }, ParamList::default());
    }
}

/// # Safety
/// `m` points to 16 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiTransform(m: *const f32) {
    // SAFETY: RtMatrix is 16 floats.
    if let Some(matrix) = array(Kind::Transform, unsafe { slice(m, 16) }) {
        send_typed(Typed::Transform { matrix: &matrix }, ParamList::default());
    }
}

/// # Safety
/// `m` points to 16 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiConcatTransform(m: *const f32) {
    // SAFETY: RtMatrix is 16 floats.
    if let Some(matrix) = array(Kind::ConcatTransform, unsafe { slice(m, 16) }) {
        send_typed(
            Typed::ConcatTransform { matrix: &matrix },
            ParamList::default(),
        );
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn RiTranslate(dx: f32, dy: f32, dz: f32) {
    let xyz = [dx, dy, dz].map(f64::from);
    send_typed(Typed::Translate { xyz: &xyz }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiRotate(angle: f32, dx: f32, dy: f32, dz: f32) {
    let angle_axis = [angle, dx, dy, dz].map(f64::from);
    send_typed(
        Typed::Rotate {
            angle_axis: &angle_axis,
        },
        ParamList::default(),
    );
}

#[unsafe(no_mangle)]
pub extern "C" fn RiScale(sx: f32, sy: f32, sz: f32) {
    let xyz = [sx, sy, sz].map(f64::from);
    send_typed(Typed::Scale { xyz: &xyz }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiSkew(angle: f32, dx1: f32, dy1: f32, dz1: f32, dx2: f32, dy2: f32, dz2: f32) {
    let angle_axes = [angle, dx1, dy1, dz1, dx2, dy2, dz2].map(f64::from);
    send_typed(
        Typed::Skew {
            angle_axes: &angle_axes,
        },
        ParamList::default(),
    );
}

/// # Safety
/// `times` points to `n` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiMotionBeginV(n: i32, times: *const f32) {
    // SAFETY: the caller's promise.
    let times: Vec<f64> = unsafe { slice(times, n) }
        .iter()
        .map(|&t| f64::from(t))
        .collect();
    send_typed(Typed::MotionBegin { times: &times }, ParamList::default());
}

/// Declares a parameter; returns the name (RenderMan returns a token for it). The
/// declaration is entered as the RIB parser enters a `Declare`, before the request is
/// passed on, so later calls' parameter lists are read with it.
///
/// # Safety
/// Both are NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiDeclare(name: *mut c_char, decl: *const c_char) -> *mut c_char {
    // SAFETY: the caller's promise.
    let (Some(n), Some(d)) = (unsafe { (c_str(name), c_str(decl)) }) else {
        with(|_, diags, loc, _| diags.error(&loc, "RiDeclare: a null or non-UTF-8 name"));
        return std::ptr::null_mut();
    };
    let declared = with(|ctx, diags, loc, _| match parse_decl(d) {
        Ok((decl, None)) => {
            ctx.declarations().declare(n, decl);
            true
        }
        Ok((_, Some(extra))) => {
            diags.error(
                &loc,
                format!("Declare: unexpected name `{extra}` in declaration"),
            );
            false
        }
        Err(e) => {
            diags.error(&loc, format!("Declare: {e}"));
            false
        }
    });
    if declared != Some(true) {
        return std::ptr::null_mut();
    }
    send_typed(
        Typed::Declare {
            name: n,
            declaration: d,
        },
        ParamList::default(),
    );
    name
}

/// Sends the request `make` makes of a name, its one argument, with a parameter list.
///
/// # Safety
/// `name` is a NUL-terminated string; the list is a [parameter list](crate::capi#parameter-lists).
unsafe fn send_named(
    make: fn(&str) -> Typed<'_>,
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    if let Some(s) = unsafe { c_str(name) } {
        // SAFETY: the caller's promise.
        unsafe { send_with_params(make(s), ClassSizes::ONE, n, tokens, values) }
    }
}

/// # Safety
/// `name` is a NUL-terminated string; the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiAttributeV(
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe { send_named(|name| Typed::Attribute { name }, name, n, tokens, values) }
}

/// # Safety
/// `name` is a NUL-terminated string; the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiSurfaceV(
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe { send_named(|name| Typed::Surface { name }, name, n, tokens, values) }
}

macro_rules! quadric {
    ($name:ident, $kind:ident, $($a:ident),*) => {
        /// # Safety
        /// The list is a [parameter list](crate::capi#parameter-lists), with a quadric's class sizes.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            $($a: f32,)*
            n: i32,
            tokens: *const *const c_char,
            values: *const *const c_void,
        ) {
            let t = Typed::$kind { dims: &[$(f64::from($a)),*] };
            // SAFETY: the caller's promise.
            unsafe { send_with_params(t, ClassSizes::QUADRIC, n, tokens, values) }
        }
    };
}

quadric!(RiSphereV, Sphere, radius, zmin, zmax, thetamax);
quadric!(RiCylinderV, Cylinder, radius, zmin, zmax, thetamax);
quadric!(RiConeV, Cone, height, radius, thetamax);
quadric!(RiDiskV, Disk, height, radius, thetamax);
quadric!(RiParaboloidV, Paraboloid, rmax, zmin, zmax, thetamax);
quadric!(RiTorusV, Torus, rmaj, rmin, phimin, phimax, thetamax);

/// # Safety
/// `p1` and `p2` point to 3 floats; the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiHyperboloidV(
    p1: *const f32,
    p2: *const f32,
    thetamax: f32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: RtPoint is 3 floats.
    let (a, b) = unsafe { (slice(p1, 3), slice(p2, 3)) };
    if a.len() != 3 || b.len() != 3 {
        return;
    }
    let dims = [a[0], a[1], a[2], b[0], b[1], b[2], thetamax].map(f64::from);
    let t = Typed::Hyperboloid { dims: &dims };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, ClassSizes::QUADRIC, n, tokens, values) }
}

/// # Safety
/// The list is a [parameter list](crate::capi#parameter-lists), with `nverts` vertices.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPolygonV(
    nverts: i32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    let v = nverts.max(0) as usize;
    let sizes = ClassSizes {
        uniform: 1,
        varying: v,
        vertex: v,
        facevarying: v,
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(Typed::Polygon {}, sizes, n, tokens, values) }
}

/// # Safety
/// `nverts` points to `nloops` ints; the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiGeneralPolygonV(
    nloops: i32,
    nverts: *const i32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let (counts, v) = unsafe { counts_of(nverts, nloops) };
    let v = v as usize;
    let sizes = ClassSizes {
        uniform: 1,
        varying: v,
        vertex: v,
        facevarying: v,
    };
    // SAFETY: the caller's promise.
    unsafe {
        send_with_params(
            Typed::GeneralPolygon { nverts: &counts },
            sizes,
            n,
            tokens,
            values,
        )
    }
}

/// `n` counts (vertices per face, loops per polygon) and how many things they count in
/// all, negative counts taken as none.
///
/// # Safety
/// `p` points to `n` readable ints (or `n` is 0).
unsafe fn counts_of(p: *const i32, n: i32) -> (Vec<i32>, i32) {
    // SAFETY: the caller's promise.
    let v = unsafe { slice(p, n) }.to_vec();
    let total = v.iter().map(|&c| c.max(0)).sum();
    (v, total)
}

/// Class sizes of a points-polygons mesh: uniform per face, vertex and varying per point
/// (the largest index plus one), facevarying per face corner.
fn mesh_sizes(faces: usize, verts: &[i32]) -> ClassSizes {
    let points = verts
        .iter()
        .map(|&v| v.max(0) as usize + 1)
        .max()
        .unwrap_or(0);
    ClassSizes {
        uniform: faces,
        varying: points,
        vertex: points,
        facevarying: verts.len(),
    }
}

/// # Safety
/// `nverts` points to `npolys` ints and `verts` to their sum; the list is as for
/// a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPointsPolygonsV(
    npolys: i32,
    nverts: *const i32,
    verts: *const i32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let (counts, total) = unsafe { counts_of(nverts, npolys) };
    // SAFETY: the caller's promise.
    let idx = unsafe { slice(verts, total) }.to_vec();
    let sizes = mesh_sizes(counts.len(), &idx);
    let t = Typed::PointsPolygons {
        nverts: &counts,
        verts: &idx,
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, sizes, n, tokens, values) }
}

/// # Safety
/// `nloops` points to `npolys` ints, `nverts` to their sum, `verts` to the sum of those;
/// the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiPointsGeneralPolygonsV(
    npolys: i32,
    nloops: *const i32,
    nverts: *const i32,
    verts: *const i32,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let (loops, nl) = unsafe { counts_of(nloops, npolys) };
    // SAFETY: the caller's promise.
    let (counts, total) = unsafe { counts_of(nverts, nl) };
    // SAFETY: the caller's promise.
    let idx = unsafe { slice(verts, total) }.to_vec();
    let sizes = mesh_sizes(loops.len(), &idx);
    let t = Typed::PointsGeneralPolygons {
        nloops: &loops,
        nverts: &counts,
        verts: &idx,
    };
    // SAFETY: the caller's promise.
    unsafe { send_with_params(t, sizes, n, tokens, values) }
}

/// # Safety
/// `name` is a NUL-terminated string; the list is a [parameter list](crate::capi#parameter-lists).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiReadArchiveV(
    name: *const c_char,
    _callback: *const c_void,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe { send_named(|name| Typed::ReadArchive { name }, name, n, tokens, values) }
}

/// A built-in routine called directly where it only makes sense passed to `to`.
fn misused(name: &str, to: &str) {
    with(|_, diags, loc, _| {
        diags.error(
            &loc,
            format!("{name}: pass it to {to} rather than calling it"),
        )
    });
}

// The built-in procedural routines. Plugins name them in RiProcedural and RiProcedural2;
// the renderer recognises them by address. Called directly, they expand into the bound
// context at once.

/// # Safety
/// `data` points to one `char *`, the archive's name.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiProcDelayedReadArchive(data: *mut c_void, _detail: f32) {
    // SAFETY: the caller's promise.
    let strs = unsafe { c_strings(data, 1) };
    if let Some(f) = strs.first() {
        send_typed(Typed::ReadArchive { name: f }, ParamList::default());
    }
}

/// Called directly, it cannot run a helper: that needs the frame's helper pool. Plugins
/// pass it to RiProcedural instead.
#[unsafe(no_mangle)]
pub extern "C" fn RiProcRunProgram(_data: *mut c_void, _detail: f32) {
    misused("RiProcRunProgram", "RiProcedural");
}

/// As for RiProcRunProgram.
#[unsafe(no_mangle)]
pub extern "C" fn RiProcDynamicLoad(_data: *mut c_void, _detail: f32) {
    misused("RiProcDynamicLoad", "RiProcedural");
}

/// Frees blind data with the C library's `free`.
///
/// # Safety
/// `data` came from `malloc` (or is null).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiProcFree(data: *mut c_void) {
    // SAFETY: the caller's promise: memory from the C allocator goes back to it.
    unsafe { libc::free(data) }
}

#[unsafe(no_mangle)]
pub extern "C" fn RiProc2DelayedReadArchive(
    _ctx: *mut c_void,
    _detail: f32,
    _n: i32,
    _toks: *const *const c_char,
    _vals: *const *const c_void,
) {
    misused("RiProc2DelayedReadArchive", "RiProcedural2");
}

#[unsafe(no_mangle)]
pub extern "C" fn RiProc2DynamicLoad(
    _ctx: *mut c_void,
    _detail: f32,
    _n: i32,
    _toks: *const *const c_char,
    _vals: *const *const c_void,
) {
    misused("RiProc2DynamicLoad", "RiProcedural2");
}

/// Reads `__bound` (or `bound`, `___bound`) from the list into both results.
///
/// # Safety
/// The list is a [parameter list](crate::capi#parameter-lists) with one element per class; `result` points to two
/// RtBounds.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiSimpleBound(
    n: i32,
    toks: *const *const c_char,
    vals: *const *const c_void,
    result: *mut [f32; 6],
) {
    // SAFETY: the caller's promise.
    let list = with(|ctx, _, _, _| unsafe {
        params::read(ctx.declarations(), ClassSizes::ONE, n, toks, vals)
    });
    let b = list.and_then(Result::ok).and_then(|l| {
        ["__bound", "___bound", "bound"]
            .iter()
            .find_map(|k| l.floats(k).map(<[f64]>::to_vec))
    });
    if let (Some(b), false) = (b, result.is_null()) {
        let r: [f32; 6] = std::array::from_fn(|i| b.get(i).copied().unwrap_or(0.0) as f32);
        // SAFETY: result points to two RtBounds.
        unsafe {
            *result = r;
            *result.add(1) = r;
        }
    }
}

/// A marker: the renderer asks the plugin's own Bound. Called directly, it does nothing.
#[unsafe(no_mangle)]
pub extern "C" fn RiDSOBound(
    _n: i32,
    _toks: *const *const c_char,
    _vals: *const *const c_void,
    _result: *mut [f32; 6],
) {
}

/// Reads up to `n` C strings from a `char **`.
///
/// # Safety
/// `data` is null or points to `n` pointers, each null or a NUL-terminated string.
unsafe fn c_strings(data: *mut c_void, n: usize) -> Vec<String> {
    if data.is_null() {
        return Vec::new();
    }
    let p = data.cast::<*const c_char>();
    // SAFETY: the caller's promise.
    (0..n)
        .filter_map(|i| unsafe { c_str(*p.add(i)) }.map(str::to_string))
        .collect()
}

/// `RiProcedural(data, bound, subdivide, free)`: the built-in routines become the RIB
/// kinds (their data is copied, and then freed by `free`); a plugin's own become a native
/// procedural that keeps `data` until it is freed.
///
/// # Safety
/// `bound` points to 6 floats; `data` is what `subdivide` expects (for the built-ins, a
/// `char **` of 1 or 2 strings); `free`, if not null, releases `data`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiProcedural(
    data: *mut c_void,
    bound: *const f32,
    subdivide: Option<SubdivFn>,
    free: Option<FreeFn>,
) {
    with(|ctx, diags, loc, b| {
        // SAFETY: RtBound is 6 floats.
        let bv = unsafe { slice(bound, 6) };
        let (Some(sub), 6) = (subdivide, bv.len()) else {
            diags.error(&loc, "RiProcedural: a null subdivide routine or bound");
            return;
        };
        let pair = BoundPair::single(Aabb::from_rib(
            &bv.iter().map(|&x| x as f64).collect::<Vec<_>>(),
        ));
        let blind = Blind {
            data,
            free,
            plugin: b.plugin.clone(),
        };
        let addr = sub as usize;
        // SAFETY: for the built-ins the data is a char ** of that many strings.
        let kind = if addr == RiProcDelayedReadArchive as *const () as usize {
            unsafe { c_strings(data, 1) }
                .first()
                .map(|f| ProcKind::DelayedReadArchive {
                    filename: f.as_str().into(),
                })
        } else if addr == RiProcRunProgram as *const () as usize {
            // SAFETY: RiProcRunProgram's data is a char ** of program and datablock.
            let s = unsafe { c_strings(data, 2) };
            (s.len() == 2).then(|| ProcKind::RunProgram {
                program: s[0].clone(),
                datablock: s[1].clone(),
            })
        } else if addr == RiProcDynamicLoad as *const () as usize {
            // SAFETY: RiProcDynamicLoad's data is a char ** of plugin and initial string.
            let s = unsafe { c_strings(data, 2) };
            (s.len() == 2).then(|| ProcKind::DynamicLoad {
                dso: s[0].clone(),
                initial: s[1].clone(),
            })
        } else {
            Some(ProcKind::Native {
                subdivide: sub,
                plugin: b.plugin.clone(),
            })
        };
        match kind {
            Some(k) => ctx.make_procedural(k, pair, Some(Box::new(blind)), &loc, diags),
            None => {
                diags.error(
                    &loc,
                    "RiProcedural: the built-in routine's data is not a char ** of its strings",
                );
                drop(blind);
            }
        }
    });
}

/// `RiProcedural2V(subdivide, bound, n, tokens, values)`: the built-in routines become the
/// RIB forms; a plugin's own Subdivide2 keeps the list, and its Bound gives the box pair.
///
/// # Safety
/// The list is a [parameter list](crate::capi#parameter-lists) with one element per class; `bound` is a Bound
/// routine of the C signature, or one of the built-ins.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiProcedural2V(
    subdivide: Option<Subdiv2Fn>,
    bound: Option<crate::exec::plugin::BoundFn>,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    let list = with(|ctx, diags, loc, _| {
        // SAFETY: the caller's promise.
        unsafe { params::read(ctx.declarations(), ClassSizes::ONE, n, tokens, values) }
            .map_err(|why| diags.error(&loc, format!("RiProcedural2: {why}")))
            .ok()
    });
    let Some(Some(list)) = list else { return };
    let (Some(sub), Some(bnd)) = (subdivide, bound) else {
        with(|_, diags, loc, _| {
            diags.error(&loc, "RiProcedural2: a null subdivide or bound routine")
        });
        return;
    };
    let (s, b) = (sub as usize, bnd as usize);
    let builtin = if s == RiProc2DelayedReadArchive as *const () as usize {
        Some("DelayedReadArchive")
    } else if s == RiProc2DynamicLoad as *const () as usize {
        Some("DynamicLoad")
    } else {
        None
    };
    let bound_name = if b == RiSimpleBound as *const () as usize {
        Some("SimpleBound")
    } else if b == RiDSOBound as *const () as usize {
        Some("DSOBound")
    } else {
        None
    };
    if let (Some(generator), Some(bn)) = (builtin, bound_name) {
        let t = Typed::Procedural2 {
            generator,
            bound_routine: bn,
        };
        send_typed(t, list);
        return;
    }
    with(|ctx, diags, loc, binding| {
        let c = CParams::new(&list);
        let mut out = [[0f32; 6]; 2];
        // SAFETY: Bound reads the list (kept alive by `c`) and writes two RtBounds.
        unsafe { bnd(c.n(), c.tokens(), c.values(), out.as_mut_ptr()) };
        let bx = |r: &[f32; 6]| Aabb::from_rib(&r.map(f64::from));
        let pair = BoundPair::new(bx(&out[0]), bx(&out[1]));
        if builtin.is_some() {
            diags.error(
                &loc,
                "RiProcedural2: a built-in subdivide routine needs RiSimpleBound or RiDSOBound",
            );
            return;
        }
        let kind = ProcKind::Native2 {
            subdivide: sub,
            params: list,
            plugin: binding.plugin.clone(),
        };
        ctx.make_procedural(kind, pair, None, &loc, diags);
    });
}

/// The type codes of RxInfoType_t, in ri.h's order.
const RX_FLOAT: i32 = 0;
const RX_INTEGER: i32 = 1;
const RX_STRINGV: i32 = 2;

enum Answer {
    Floats(Vec<f32>),
    Int(i32),
    Str(String),
}

/// Copies an answer into the caller's buffer.
///
/// # Safety
/// `result` points to `resultlen` writable bytes; `ty` and `count` are null or writable.
unsafe fn answer(
    a: Option<Answer>,
    result: *mut c_void,
    resultlen: i32,
    ty: *mut i32,
    count: *mut i32,
) -> i32 {
    let Some(a) = a else { return -1 };
    let (code, n, bytes): (i32, i32, Vec<u8>) = match a {
        Answer::Floats(v) => (
            RX_FLOAT,
            v.len() as i32,
            v.iter().flat_map(|f| f.to_ne_bytes()).collect(),
        ),
        Answer::Int(i) => (RX_INTEGER, 1, i.to_ne_bytes().to_vec()),
        Answer::Str(s) => {
            // A string result is a char * to storage that lives as long as the process;
            // names are few, so they are kept rather than freed.
            let c = std::ffi::CString::new(s).unwrap_or_default();
            let p = Box::leak(c.into_boxed_c_str()).as_ptr() as usize;
            (RX_STRINGV, 1, p.to_ne_bytes().to_vec())
        }
    };
    if result.is_null() || (resultlen as usize) < bytes.len() {
        return -1;
    }
    // SAFETY: the caller's promise; the buffer holds at least `bytes.len()` bytes.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), result.cast::<u8>(), bytes.len());
        if !ty.is_null() {
            *ty = code;
        }
        if !count.is_null() {
            *count = n;
        }
    }
    0
}

/// Answers a query named `name` from the bound context with `look`.
///
/// # Safety
/// `name` is a NUL-terminated string; the result is as in [query results](crate::capi#query-results).
unsafe fn query(
    name: *const c_char,
    (result, resultlen, ty, count): (*mut c_void, i32, *mut i32, *mut i32),
    look: impl FnOnce(&Context<'static>, &str) -> Option<Answer>,
) -> i32 {
    // SAFETY: the caller's promise.
    let Some(name) = (unsafe { c_str(name) }) else {
        return -1;
    };
    let a = with(|ctx, _, _, _| look(ctx, name)).flatten();
    // SAFETY: forwarded.
    unsafe { answer(a, result, resultlen, ty, count) }
}

/// # Safety
/// `name` is a NUL-terminated string; the result is as in [query results](crate::capi#query-results).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RxAttribute(
    name: *const c_char,
    result: *mut c_void,
    resultlen: i32,
    ty: *mut i32,
    count: *mut i32,
) -> i32 {
    // SAFETY: forwarded.
    unsafe {
        query(name, (result, resultlen, ty, count), |ctx, name| {
            let at = ctx.attributes();
            match name {
                "identifier:name" => at.name.as_ref().map(|n| Answer::Str(n.to_string())),
                "Ri:ShadingRate" => Some(Answer::Floats(vec![at.shading_rate as f32])),
                "Ri:RelativeDetail" => Some(Answer::Floats(vec![at.relative_detail as f32])),
                "Ri:Sides" => Some(Answer::Int(at.sides as i32)),
                "Ri:Matte" => Some(Answer::Int(at.matte as i32)),
                _ => None,
            }
        })
    }
}

/// # Safety
/// As for [`RxAttribute`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RxOption(
    name: *const c_char,
    result: *mut c_void,
    resultlen: i32,
    ty: *mut i32,
    count: *mut i32,
) -> i32 {
    // SAFETY: forwarded.
    unsafe {
        query(name, (result, resultlen, ty, count), |ctx, name| {
            let o = ctx.options();
            match name {
                "Ri:Format" => Some(Answer::Floats(vec![
                    o.xres as f32,
                    o.yres as f32,
                    o.pixel_aspect as f32,
                ])),
                "Ri:Shutter" => Some(Answer::Floats(vec![o.shutter.0 as f32, o.shutter.1 as f32])),
                _ => None,
            }
        })
    }
}
