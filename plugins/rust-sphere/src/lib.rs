//! A Procedural2 DynamicLoad plugin in Rust. The renderer's Ri calls are declared here and
//! resolved when streak loads the library, as a C plugin's are; nothing links against the
//! renderer. Parameters: `"float radius"` (default 1) and `"int copies"` (default 1):
//! `copies` spheres of that radius, two radii apart along x.

use std::ffi::{CStr, c_char, c_void};

unsafe extern "C" {
    fn RiSphereV(
        radius: f32,
        zmin: f32,
        zmax: f32,
        thetamax: f32,
        n: i32,
        tokens: *const *const c_char,
        parms: *const *const c_void,
    );
    fn RiTransformBegin();
    fn RiTransformEnd();
    fn RiTranslate(dx: f32, dy: f32, dz: f32);
}

/// Reads the parameter whose token mentions `name` (tokens may carry an inline declaration).
///
/// # Safety
/// `toks` and `vals` hold `n` entries; the value for `name` points to a `T`.
unsafe fn param<T: Copy>(
    n: i32,
    toks: *const *const c_char,
    vals: *const *const c_void,
    name: &str,
) -> Option<T> {
    for i in 0..n.max(0) as usize {
        // SAFETY: the caller's promise: i < n, tokens are NUL-terminated.
        let (t, v) = unsafe { (CStr::from_ptr(*toks.add(i)), *vals.add(i)) };
        if t.to_str()
            .is_ok_and(|t| t.split_whitespace().last() == Some(name))
        {
            // SAFETY: the caller's promise about the value's type.
            return Some(unsafe { *v.cast::<T>() });
        }
    }
    None
}

/// The Subdivide2 entry point the renderer looks up by name.
///
/// # Safety
/// Called by the renderer with a parameter list of `n` entries.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn Subdivide2(
    _ctx: *mut c_void,
    _detail: f32,
    n: i32,
    toks: *const *const c_char,
    vals: *const *const c_void,
) {
    // SAFETY: forwarded from the renderer.
    let r: f32 = unsafe { param(n, toks, vals, "radius") }.unwrap_or(1.0);
    // SAFETY: as above.
    let copies: i32 = unsafe { param(n, toks, vals, "copies") }.unwrap_or(1);
    for i in 0..copies.max(0) {
        // SAFETY: Ri calls made inside Subdivide2, on the renderer's thread, as the API
        // requires; the sphere has no parameter list.
        unsafe {
            RiTransformBegin();
            RiTranslate(2.0 * r * i as f32, 0.0, 0.0);
            RiSphereV(r, -r, r, 360.0, 0, std::ptr::null(), std::ptr::null());
            RiTransformEnd();
        }
    }
}
