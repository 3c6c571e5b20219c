//! Graphics-state calls: shaders and lights, attributes without a parameter list, bases,
//! transforms and coordinate systems, objects and archives. Handles that C wants back
//! (lights, objects) are names the renderer makes up, handed out as C strings.

use std::ffi::{CString, c_char, c_void};
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{DMat4, DVec3};

use super::{array, c_str, malformed, send_named, send_str, send_typed, slice, stray, with};
use crate::rib::{Arg, BasisArg, Handle, Kind, ParamList, Typed};

/// Makes a new handle name (`capi-light-3`) and the C string standing for it. The
/// string is never freed: C code may hold a handle for the rest of the run, and there is
/// one per light or object a plugin declares.
fn new_handle(kind: &str) -> (String, *mut c_void) {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    let name = format!("capi-{kind}-{}", NEXT.fetch_add(1, Ordering::Relaxed));
    let c = CString::new(name.clone()).expect("a name made here holds no NUL");
    (
        name,
        Box::leak(c.into_boxed_c_str()).as_ptr() as *mut c_void,
    )
}

named_list_calls! {
    RiDisplacementV => Displacement,
    RiAtmosphereV => Atmosphere,
    RiInteriorV => Interior,
    RiExteriorV => Exterior,
    RiDeformationV => Deformation,
}

/// Declares a light under a new handle name and returns it.
///
/// # Safety
/// `name` is a NUL-terminated string; the list is as for [`super::params::read`].
unsafe fn light(
    request: for<'a> fn(&'a str, Handle<'a>) -> Typed<'a>,
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) -> *mut c_void {
    if stray() {
        return std::ptr::null_mut();
    }
    // SAFETY: the caller's promise.
    let Some(shader) = (unsafe { c_str(name) }) else {
        let kind = request("", Handle::Name("")).kind();
        with(|_, diags, loc, _| {
            diags.error(&loc, format!("Ri{}: a null or non-UTF-8 name", kind.name()))
        });
        return std::ptr::null_mut();
    };
    let (handle, c) = new_handle("light");
    let t = request(shader, Handle::Name(&handle));
    let sizes = super::ClassSizes::ONE;
    // SAFETY: the caller's promise.
    unsafe { super::send_with_params(t, sizes, n, tokens, values) };
    c
}

/// # Safety
/// As for [`light`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiLightSourceV(
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) -> *mut c_void {
    // SAFETY: forwarded.
    unsafe {
        light(
            |name, handle| Typed::LightSource { name, handle },
            name,
            n,
            tokens,
            values,
        )
    }
}

/// # Safety
/// As for [`light`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiAreaLightSourceV(
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) -> *mut c_void {
    // SAFETY: forwarded.
    unsafe {
        light(
            |name, handle| Typed::AreaLightSource { name, handle },
            name,
            n,
            tokens,
            values,
        )
    }
}

#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn RiTextureCoordinates(
    s1: f32,
    t1: f32,
    s2: f32,
    t2: f32,
    s3: f32,
    t3: f32,
    s4: f32,
    t4: f32,
) {
    let st = [s1, t1, s2, t2, s3, t3, s4, t4].map(f64::from);
    send_typed(Typed::TextureCoordinates { st: &st }, ParamList::default());
}

/// # Safety
/// `ty` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiShadingInterpolation(ty: *const c_char) {
    // SAFETY: forwarded.
    unsafe { send_str(|ty| Typed::ShadingInterpolation { ty }, ty) }
}

/// # Safety
/// `bound` points to 6 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiBound(bound: *const f32) {
    // SAFETY: RtBound is 6 floats.
    if let Some(bound) = array(Kind::Bound, unsafe { slice(bound, 6) }) {
        send_typed(Typed::Bound { bound: &bound }, ParamList::default());
    }
}

/// # Safety
/// `bound` points to 6 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiDetail(bound: *const f32) {
    // SAFETY: RtBound is 6 floats.
    if let Some(bound) = array(Kind::Detail, unsafe { slice(bound, 6) }) {
        send_typed(Typed::Detail { bound: &bound }, ParamList::default());
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn RiDetailRange(minvis: f32, lowtran: f32, uptran: f32, maxvis: f32) {
    let range = [minvis, lowtran, uptran, maxvis].map(f64::from);
    send_typed(Typed::DetailRange { range: &range }, ParamList::default());
}

/// # Safety
/// `ty` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiGeometricApproximation(ty: *const c_char, value: f32) {
    // SAFETY: the caller's promise.
    match unsafe { c_str(ty) } {
        Some(ty) => {
            let value = f64::from(value);
            let t = Typed::GeometricApproximation { ty, value };
            send_typed(t, ParamList::default())
        }
        None => {
            with(|_, diags, loc, _| {
                diags.error(&loc, "RiGeometricApproximation: a null or non-UTF-8 type")
            });
        }
    }
}

unsafe extern "C" {
    // The standard bases, defined in csrc/ri_shim.c.
    static RiBezierBasis: [f32; 16];
    static RiBSplineBasis: [f32; 16];
    static RiCatmullRomBasis: [f32; 16];
    static RiHermiteBasis: [f32; 16];
    static RiPowerBasis: [f32; 16];
}

/// A basis as RiBasis is given it, owned until the request is made.
enum CBasis {
    Name(&'static str),
    Matrix([f64; 16]),
}

impl CBasis {
    fn arg(&self) -> BasisArg<'_> {
        match self {
            CBasis::Name(name) => BasisArg::Name(name),
            CBasis::Matrix(m) => BasisArg::Matrix(m),
        }
    }
}

/// A basis argument: the name of a standard basis when `m` is one of the shim's tables
/// (so its fractions keep full precision, as a RIB name does), else its 16 values; None
/// when there are not 16 (a null pointer).
///
/// # Safety
/// `m` is null or points to 16 floats.
unsafe fn basis_arg(m: *const f32) -> Option<CBasis> {
    let standard = [
        (&raw const RiBezierBasis, "bezier"),
        (&raw const RiBSplineBasis, "b-spline"),
        (&raw const RiCatmullRomBasis, "catmull-rom"),
        (&raw const RiHermiteBasis, "hermite"),
        (&raw const RiPowerBasis, "power"),
    ];
    match standard.iter().find(|(p, _)| p.cast::<f32>() == m) {
        Some(&(_, name)) => Some(CBasis::Name(name)),
        // SAFETY: the caller's promise.
        None => <[f32; 16]>::try_from(unsafe { slice(m, 16) })
            .ok()
            .map(|a| CBasis::Matrix(a.map(f64::from))),
    }
}

/// # Safety
/// `u` and `v` point to 16 floats each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiBasis(u: *const f32, ustep: i32, v: *const f32, vstep: i32) {
    // SAFETY: the caller's promise.
    let (Some(ua), Some(va)) = (unsafe { (basis_arg(u), basis_arg(v)) }) else {
        return malformed(Kind::Basis);
    };
    let t = Typed::Basis {
        ubasis: ua.arg(),
        ustep,
        vbasis: va.arg(),
        vstep,
    };
    send_typed(t, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiPerspective(fov: f32) {
    let fov = f64::from(fov);
    send_typed(Typed::Perspective { fov }, ParamList::default());
}

/// # Safety
/// `space` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiScopedCoordinateSystem(space: *const c_char) {
    // SAFETY: forwarded.
    unsafe { send_str(|name| Typed::ScopedCoordinateSystem { name }, space) }
}

/// Converts `points` in place from one space to another, returning them, or null when
/// the conversion is not available (it warns) or the call is stray. The spaces are those
/// `Context::space_to_camera` knows, at shutter open: camera, object, world, the image
/// spaces and named coordinate systems.
///
/// # Safety
/// The names are NUL-terminated strings; `points` points to `npoints` RtPoints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiTransformPoints(
    from: *const c_char,
    to: *const c_char,
    npoints: i32,
    points: *mut [f32; 3],
) -> *mut [f32; 3] {
    // SAFETY: the caller's promise.
    let (Some(f), Some(t)) = (unsafe { (c_str(from), c_str(to)) }) else {
        with(|_, diags, loc, _| {
            diags.error(&loc, "RiTransformPoints: a null or non-UTF-8 space name")
        });
        return std::ptr::null_mut();
    };
    let m = with(|ctx, diags, loc, _| {
        if f == t {
            return Some(DMat4::IDENTITY);
        }
        match (ctx.space_to_camera(f), ctx.space_to_camera(t)) {
            (Some(from_f), Some(from_t)) if from_t.determinant() != 0.0 => {
                Some(from_t.inverse() * from_f)
            }
            (a, b) => {
                let why = match (a, b) {
                    (None, _) => format!("\"{f}\" is not a space Streak knows"),
                    (_, None) => format!("\"{t}\" is not a space Streak knows"),
                    _ => format!("\"{t}\" is singular"),
                };
                diags.warning(
                    &loc,
                    format!("RiTransformPoints: from \"{f}\" to \"{t}\": {why}; returned RI_NULL"),
                );
                None
            }
        }
    })
    .flatten();
    let Some(m) = m else {
        return std::ptr::null_mut();
    };
    if points.is_null() || npoints <= 0 {
        return points;
    }
    // SAFETY: the caller's promise: `npoints` writable RtPoints.
    let pts = unsafe { std::slice::from_raw_parts_mut(points, npoints as usize) };
    for p in pts {
        let q = m.project_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        *p = [q.x as f32, q.y as f32, q.z as f32];
    }
    points
}

/// Starts recording an object under a new handle name and returns it.
#[unsafe(no_mangle)]
pub extern "C" fn RiObjectBegin() -> *mut c_void {
    if stray() {
        return std::ptr::null_mut();
    }
    let (name, c) = new_handle("object");
    let t = Typed::ObjectBegin {
        handle: Handle::Name(&name),
    };
    send_typed(t, ParamList::default());
    c
}

#[unsafe(no_mangle)]
pub extern "C" fn RiObjectEnd() {
    send_typed(Typed::ObjectEnd {}, ParamList::default());
}

/// Starts an inline archive; its handle is its name (the caller's string).
///
/// # Safety
/// `name` is a NUL-terminated string; the list is as for [`super::params::read`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiArchiveBeginV(
    name: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) -> *mut c_void {
    // SAFETY: forwarded.
    unsafe { send_named(|name| Typed::ArchiveBegin { name }, name, n, tokens, values) };
    name as *mut c_void
}

#[unsafe(no_mangle)]
pub extern "C" fn RiArchiveEnd() {
    send_typed(Typed::ArchiveEnd {}, ParamList::default());
}

/// RiArchiveRecord's text, formatted by the shim.
///
/// # Safety
/// Both are null or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn streak_archive_record(ty: *const c_char, text: *const c_char) {
    // SAFETY: the caller's promise.
    let (t, x) = unsafe { (c_str(ty), c_str(text)) };
    let Some(t) = t else {
        with(|_, diags, loc, _| diags.error(&loc, "RiArchiveRecord: a null or non-UTF-8 type"));
        return;
    };
    let text = [Arg::Str(x.unwrap_or("").to_string())];
    send_typed(
        Typed::ArchiveRecord { ty: t, text: &text },
        ParamList::default(),
    );
}
