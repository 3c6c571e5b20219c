//! Contexts, frame and world blocks, and error handling. A plugin runs inside the world
//! block of the renderer's own context, so most of these can only be refused; they go
//! through the scene builder where it has a request for them, so the refusal is the one
//! a RIB file would get.

use std::ffi::{c_char, c_void};

use super::{c_str, send_typed, with};
use crate::rib::{ErrorMode, ParamList, Typed};

/// A call that has no RIB request and no meaning inside a plugin.
fn refused(name: &str, why: &str) {
    with(|_, diags, loc, _| diags.error(&loc, format!("{name}: {why}")));
}

#[unsafe(no_mangle)]
pub extern "C" fn RiBegin(_name: *const c_char) {
    refused(
        "RiBegin",
        "a plugin runs inside the renderer's own context and cannot begin another",
    );
}

#[unsafe(no_mangle)]
pub extern "C" fn RiEnd() {
    refused(
        "RiEnd",
        "a plugin runs inside the renderer's own context and cannot end it",
    );
}

/// The context handle plugins are given. Ri calls find their context through the
/// thread's binding, so one non-null value serves every expansion; it is the value the
/// procedural expander passes to Subdivide2, so RiGetContext returns what Subdivide2 got.
pub const CONTEXT_HANDLE: *mut c_void = std::ptr::NonNull::<u8>::dangling().as_ptr().cast();

/// The handle of the context the calling plugin writes into (null when none is bound).
#[unsafe(no_mangle)]
pub extern "C" fn RiGetContext() -> *mut c_void {
    with(|_, _, _, _| CONTEXT_HANDLE).unwrap_or(std::ptr::null_mut())
}

/// Selecting the context already bound does nothing; any other is refused.
#[unsafe(no_mangle)]
pub extern "C" fn RiContext(handle: *mut c_void) {
    with(|_, diags, loc, _| {
        if handle != CONTEXT_HANDLE {
            diags.error(&loc, "RiContext: a plugin cannot switch to another context");
        }
    });
}

#[unsafe(no_mangle)]
pub extern "C" fn RiFrameBegin(frame: i32) {
    send_typed(
        Typed::FrameBegin { frame: Some(frame) },
        ParamList::default(),
    );
}

#[unsafe(no_mangle)]
pub extern "C" fn RiFrameEnd() {
    send_typed(Typed::FrameEnd {}, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiWorldBegin() {
    send_typed(Typed::WorldBegin {}, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiWorldEnd() {
    send_typed(Typed::WorldEnd {}, ParamList::default());
}

/// The C type of an error handler.
type ErrorFn = unsafe extern "C" fn(i32, i32, *const c_char);

/// Selects one of the standard handlers, which set the diagnostics' mode as
/// `ErrorHandler` does in RIB. A plugin's own handler is never called: it warns and the
/// mode stays.
#[unsafe(no_mangle)]
pub extern "C" fn RiErrorHandler(handler: Option<ErrorFn>) {
    let addr = handler.map_or(0, |h| h as usize);
    let standard = [
        (
            RiErrorIgnore as ErrorFn as usize,
            "ignore",
            ErrorMode::Ignore,
        ),
        (RiErrorPrint as ErrorFn as usize, "print", ErrorMode::Print),
        (RiErrorAbort as ErrorFn as usize, "abort", ErrorMode::Abort),
    ];
    let Some(&(_, name, mode)) = standard.iter().find(|s| s.0 == addr) else {
        with(|_, diags, loc, _| {
            diags.warning(
                &loc,
                "RiErrorHandler: a plugin's own error handler is not called; the current handler stays",
            )
        });
        return;
    };
    with(|_, diags, _, _| diags.mode = mode);
    send_typed(Typed::ErrorHandler { name }, ParamList::default());
}

/// Records a message a plugin passes to a standard handler as a diagnostic of its
/// severity (RIE_INFO and RIE_WARNING as warnings). The library never prints, and never
/// exits on a plugin's behalf.
///
/// # Safety
/// `message` is null or a NUL-terminated string.
unsafe fn record(handler: &str, code: i32, severity: i32, message: *const c_char) {
    // SAFETY: the caller's promise.
    let text = unsafe { c_str(message) }
        .unwrap_or("(no message)")
        .to_string();
    with(|_, diags, loc, _| {
        let m = format!("{handler}: error {code}: {text}");
        if severity >= 2 {
            diags.error(&loc, m);
        } else {
            diags.warning(&loc, m);
        }
    });
}

/// Does nothing, as the spec's ignoring handler does.
#[unsafe(no_mangle)]
pub extern "C" fn RiErrorIgnore(_code: i32, _severity: i32, _message: *const c_char) {}

/// # Safety
/// `message` is null or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiErrorPrint(code: i32, severity: i32, message: *const c_char) {
    // SAFETY: forwarded.
    unsafe { record("RiErrorPrint", code, severity, message) }
}

/// Records the message as an error whatever its severity; the renderer does not exit.
///
/// # Safety
/// `message` is null or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiErrorAbort(code: i32, _severity: i32, message: *const c_char) {
    // SAFETY: forwarded.
    unsafe { record("RiErrorAbort", code, 2, message) }
}
