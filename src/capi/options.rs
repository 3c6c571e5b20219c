//! Options and the texture-making calls. A plugin runs inside the world block, where the
//! scene builder refuses options with the error a RIB file gets; they are passed on so
//! that the refusal, and `RiOption`'s per-option rules, are the scene builder's.

use std::ffi::{c_char, c_void};

use super::filters::{FilterFn, name_of};
use super::{c_str, send_named, send_typed, widen, with};
use crate::rib::{Arg, ParamList, Typed};

#[unsafe(no_mangle)]
pub extern "C" fn RiFormat(xres: i32, yres: i32, aspect: f32) {
    let pixel_aspect = f64::from(aspect);
    let t = Typed::Format {
        xres,
        yres,
        pixel_aspect,
    };
    send_typed(t, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiFrameAspectRatio(aspect: f32) {
    let aspect = f64::from(aspect);
    send_typed(Typed::FrameAspectRatio { aspect }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiScreenWindow(left: f32, right: f32, bottom: f32, top: f32) {
    let window = [left, right, bottom, top].map(f64::from);
    send_typed(
        Typed::ScreenWindow { window: &window },
        ParamList::default(),
    );
}

#[unsafe(no_mangle)]
pub extern "C" fn RiCropWindow(xmin: f32, xmax: f32, ymin: f32, ymax: f32) {
    let window = [xmin, xmax, ymin, ymax].map(f64::from);
    send_typed(Typed::CropWindow { window: &window }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiClipping(hither: f32, yon: f32) {
    let (near, far) = (f64::from(hither), f64::from(yon));
    send_typed(Typed::Clipping { near, far }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiShutter(open: f32, close: f32) {
    let (open, close) = (f64::from(open), f64::from(close));
    send_typed(Typed::Shutter { open, close }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiPixelSamples(xs: f32, ys: f32) {
    let (xsamples, ysamples) = (f64::from(xs), f64::from(ys));
    let t = Typed::PixelSamples { xsamples, ysamples };
    send_typed(t, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiExposure(gain: f32, gamma: f32) {
    let (gain, gamma) = (f64::from(gain), f64::from(gamma));
    send_typed(Typed::Exposure { gain, gamma }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiPixelVariance(variation: f32) {
    let variation = f64::from(variation);
    send_typed(Typed::PixelVariance { variation }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiClippingPlane(x: f32, y: f32, z: f32, nx: f32, ny: f32, nz: f32) {
    let plane = [x, y, z, nx, ny, nz].map(f64::from);
    send_typed(Typed::ClippingPlane { plane: &plane }, ParamList::default());
}

#[unsafe(no_mangle)]
pub extern "C" fn RiDepthOfField(fstop: f32, focallength: f32, focaldistance: f32) {
    let values = [fstop, focallength, focaldistance].map(|v| Arg::Float(f64::from(v)));
    send_typed(
        Typed::DepthOfField { values: &values },
        ParamList::default(),
    );
}

/// A standard filter becomes its RIB name; a plugin's own function cannot be used.
#[unsafe(no_mangle)]
pub extern "C" fn RiPixelFilter(f: Option<FilterFn>, xwidth: f32, ywidth: f32) {
    let Some(name) = name_of(f) else {
        with(|_, diags, loc, _| {
            diags.error(
                &loc,
                "RiPixelFilter: only the standard filter functions (RiBoxFilter, ...) can be used",
            )
        });
        return;
    };
    let (xwidth, ywidth) = (f64::from(xwidth), f64::from(ywidth));
    let t = Typed::PixelFilter {
        name,
        xwidth,
        ywidth,
    };
    send_typed(t, ParamList::default());
}

/// # Safety
/// `ty` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiQuantize(ty: *const c_char, one: i32, min: i32, max: i32, dither: f32) {
    // SAFETY: the caller's promise.
    let Some(t) = (unsafe { c_str(ty) }) else {
        with(|_, diags, loc, _| diags.error(&loc, "RiQuantize: a null or non-UTF-8 type"));
        return;
    };
    let [one, min, max] = [one, min, max].map(f64::from);
    let t = Typed::Quantize {
        ty: t,
        one,
        min,
        max,
        dither: f64::from(dither),
    };
    send_typed(t, ParamList::default());
}

/// # Safety
/// `nrgb` and `rgbn` hold `3 n` floats each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiColorSamples(n: i32, nrgb: *const f32, rgbn: *const f32) {
    let k = n.max(0).saturating_mul(3);
    // SAFETY: the caller's promise.
    let (a, b) = unsafe { (super::slice(nrgb, k), super::slice(rgbn, k)) };
    let t = Typed::ColorSamples {
        nrgb: &widen(a),
        rgbn: &widen(b),
    };
    send_typed(t, ParamList::default());
}

named_list_calls! {
    RiProjectionV => Projection,
    RiImagerV => Imager,
    RiHiderV => Hider,
    RiOptionV => Option,
}

/// # Safety
/// The strings are NUL-terminated; the list is as for [`super::params::read`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiDisplayV(
    name: *const c_char,
    ty: *const c_char,
    mode: *const c_char,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) {
    // SAFETY: the caller's promise.
    let strs = unsafe { [c_str(name), c_str(ty), c_str(mode)] };
    let [Some(a), Some(b), Some(c)] = strs else {
        with(|_, diags, loc, _| diags.error(&loc, "RiDisplay: a null or non-UTF-8 name"));
        return;
    };
    let t = Typed::Display {
        name: a,
        driver: b,
        mode: c,
    };
    // SAFETY: the caller's promise.
    unsafe { super::send_with_params(t, super::ClassSizes::ONE, n, tokens, values) }
}

/// The texture-making requests are not supported: each warns as in RIB. Their
/// arguments are kept as the RIB parser keeps them; their parameter lists are not read.
///
/// # Safety
/// Each pointer is null or a NUL-terminated string.
unsafe fn make(
    request: fn(&[Arg]) -> Typed<'_>,
    names: &[*const c_char],
    filter: Option<Option<FilterFn>>,
    nums: &[f32],
) {
    let mut rest: Vec<Arg> = names
        .iter()
        // SAFETY: the caller's promise.
        .map(|&p| Arg::Str(unsafe { c_str(p) }.unwrap_or("").to_string()))
        .collect();
    if let Some(f) = filter {
        rest.push(Arg::Str(name_of(f).unwrap_or("").to_string()));
    }
    rest.extend(nums.iter().map(|&v| Arg::Float(v as f64)));
    send_typed(request(&rest), ParamList::default());
}

/// # Safety
/// The names are NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiMakeTextureV(
    pic: *const c_char,
    tex: *const c_char,
    swrap: *const c_char,
    twrap: *const c_char,
    filter: Option<FilterFn>,
    swidth: f32,
    twidth: f32,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    let names = [pic, tex, swrap, twrap];
    // SAFETY: forwarded.
    unsafe {
        make(
            |values| Typed::MakeTexture { values },
            &names,
            Some(filter),
            &[swidth, twidth],
        )
    }
}

/// # Safety
/// The names are NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiMakeBumpV(
    pic: *const c_char,
    tex: *const c_char,
    swrap: *const c_char,
    twrap: *const c_char,
    filter: Option<FilterFn>,
    swidth: f32,
    twidth: f32,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    let names = [pic, tex, swrap, twrap];
    // SAFETY: forwarded.
    unsafe {
        make(
            |values| Typed::MakeBump { values },
            &names,
            Some(filter),
            &[swidth, twidth],
        )
    }
}

/// # Safety
/// The names are NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiMakeLatLongEnvironmentV(
    pic: *const c_char,
    tex: *const c_char,
    filter: Option<FilterFn>,
    swidth: f32,
    twidth: f32,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe {
        make(
            |values| Typed::MakeLatLongEnvironment { values },
            &[pic, tex],
            Some(filter),
            &[swidth, twidth],
        )
    }
}

/// # Safety
/// The names are NUL-terminated strings.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn RiMakeCubeFaceEnvironmentV(
    px: *const c_char,
    nx: *const c_char,
    py: *const c_char,
    ny: *const c_char,
    pz: *const c_char,
    nz: *const c_char,
    tex: *const c_char,
    fov: f32,
    filter: Option<FilterFn>,
    swidth: f32,
    twidth: f32,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    let names = [px, nx, py, ny, pz, nz, tex];
    // SAFETY: forwarded.
    unsafe {
        make(
            |values| Typed::MakeCubeFaceEnvironment { values },
            &names,
            Some(filter),
            &[fov, swidth, twidth],
        )
    }
}

/// # Safety
/// The names are NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn RiMakeShadowV(
    pic: *const c_char,
    tex: *const c_char,
    _n: i32,
    _tokens: *const *const c_char,
    _values: *const *const c_void,
) {
    // SAFETY: forwarded.
    unsafe {
        make(
            |values| Typed::MakeShadow { values },
            &[pic, tex],
            None,
            &[],
        )
    }
}
