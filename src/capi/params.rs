//! C parameter lists (`RtInt n, RtToken tokens[], RtPointer values[]`) read into a
//! [`ParamList`]. C arrays carry no length, so each value count comes from the token's
//! declaration and the request's class sizes, as RenderMan defines them.

use std::ffi::{CStr, c_char, c_void};

use crate::rib::{Class, Declarations, Param, ParamList, Type, Values, params::parse_decl};

/// How many values one element of each storage class has for the request at hand.
#[derive(Clone, Copy, Debug)]
pub struct ClassSizes {
    pub uniform: usize,
    pub varying: usize,
    pub vertex: usize,
    pub facevarying: usize,
}

impl ClassSizes {
    /// A request with no geometry: every class has one element (options, attributes,
    /// shaders, procedurals).
    pub const ONE: ClassSizes = ClassSizes {
        uniform: 1,
        varying: 1,
        vertex: 1,
        facevarying: 1,
    };

    /// A quadric: one face, four corners.
    pub const QUADRIC: ClassSizes = ClassSizes {
        uniform: 1,
        varying: 4,
        vertex: 4,
        facevarying: 4,
    };

    fn of(&self, class: Class) -> usize {
        match class {
            Class::Constant => 1,
            Class::Uniform => self.uniform,
            Class::Varying => self.varying,
            Class::Vertex => self.vertex,
            Class::FaceVarying | Class::FaceVertex => self.facevarying,
        }
    }
}

/// Reads a C string; None for a null pointer or text that is not UTF-8.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string.
pub unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller promises a NUL-terminated string.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// Reads `n` token/value pairs.
///
/// # Safety
/// `tokens` and `values` point to `n` entries each; each value points to at least as many
/// elements of its token's type as the token's class and `sizes` call for (strings as an
/// array of NUL-terminated `char *`).
pub unsafe fn read(
    decls: &Declarations,
    sizes: ClassSizes,
    n: i32,
    tokens: *const *const c_char,
    values: *const *const c_void,
) -> Result<ParamList, String> {
    let mut out = ParamList::default();
    if n <= 0 {
        return Ok(out);
    }
    if tokens.is_null() || values.is_null() {
        return Err("a parameter list with a null token or value array".into());
    }
    for i in 0..n as usize {
        // SAFETY: i < n, within both arrays (the caller's promise).
        let (tp, vp) = unsafe { (*tokens.add(i), *values.add(i)) };
        // SAFETY: tokens are NUL-terminated strings.
        let token = unsafe { c_str(tp) }.ok_or("a null or non-UTF-8 token")?;
        let (decl, name, inline) = if token.trim().contains(char::is_whitespace) {
            let (d, name) = parse_decl(token)?;
            let name = name.ok_or_else(|| format!("`{token}` declares no name"))?;
            (d, name, true)
        } else {
            let d = decls
                .get(token)
                .ok_or_else(|| format!("undeclared parameter `{token}`"))?;
            (d, token.to_string(), false)
        };
        if vp.is_null() {
            return Err(format!("a null value for `{name}`"));
        }
        let count = sizes.of(decl.class) * decl.size();
        // SAFETY: the value points to `count` elements of the declared type.
        let values = unsafe {
            match decl.ty {
                Type::Int | Type::Bool => {
                    Values::Int(std::slice::from_raw_parts(vp.cast::<i32>(), count).to_vec())
                }
                Type::String => {
                    let ptrs = std::slice::from_raw_parts(vp.cast::<*const c_char>(), count);
                    let mut v = Vec::with_capacity(count);
                    for &s in ptrs {
                        v.push(
                            c_str(s)
                                .ok_or("a null or non-UTF-8 string value")?
                                .to_string(),
                        );
                    }
                    Values::Str(v)
                }
                _ => Values::Float(
                    std::slice::from_raw_parts(vp.cast::<f32>(), count)
                        .iter()
                        .map(|&x| x as f64)
                        .collect(),
                ),
            }
        };
        out.0.push(Param {
            name,
            decl,
            inline,
            values,
        });
    }
    Ok(out)
}
