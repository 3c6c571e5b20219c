//! DynamicLoad plugins: shared libraries loaded once per path and never unloaded (child
//! procedurals keep pointers to their functions), the C types of their entry points, the
//! per-plugin lock that serialises calls into one plugin, and blind data freed exactly once
//! by the function its owner named.

use std::collections::HashMap;
use std::ffi::{CString, c_char, c_void};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::ThreadId;

use crate::rib::{ParamList, Values};

/// `RtVoid Subdivide(RtPointer data, RtFloat detail)`.
pub type SubdivFn = unsafe extern "C" fn(*mut c_void, f32);
/// `RtVoid Free(RtPointer data)`.
pub type FreeFn = unsafe extern "C" fn(*mut c_void);
/// `RtPointer ConvertParameters(RtString paramstr)`.
pub type ConvertFn = unsafe extern "C" fn(*mut c_char) -> *mut c_void;
/// `RtVoid Subdivide2(RtContextHandle, RtFloat detail, RtInt n, RtToken toks[], RtPointer vals[])`.
pub type Subdiv2Fn =
    unsafe extern "C" fn(*mut c_void, f32, i32, *const *const c_char, *const *const c_void);
/// `RtVoid Bound(RtInt n, RtToken toks[], RtPointer vals[], RtBound result[2])`.
pub type BoundFn =
    unsafe extern "C" fn(i32, *const *const c_char, *const *const c_void, *mut [f32; 6]);

/// A lock one thread may take again while it holds it: a plugin's Subdivide may create a
/// procedural whose bound comes from the same plugin's Bound, on the same thread.
#[derive(Default)]
pub struct PluginLock {
    owner: Mutex<(Option<ThreadId>, usize)>,
    freed: Condvar,
}

pub struct PluginGuard<'a>(&'a PluginLock);

impl PluginLock {
    pub fn lock(&self) -> PluginGuard<'_> {
        let me = std::thread::current().id();
        let mut st = self.owner.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            match st.0 {
                None => {
                    *st = (Some(me), 1);
                    break;
                }
                Some(t) if t == me => {
                    st.1 += 1;
                    break;
                }
                Some(_) => st = self.freed.wait(st).unwrap_or_else(|e| e.into_inner()),
            }
        }
        PluginGuard(self)
    }
}

impl Drop for PluginGuard<'_> {
    fn drop(&mut self) {
        let mut st = self.0.owner.lock().unwrap_or_else(|e| e.into_inner());
        st.1 -= 1;
        if st.1 == 0 {
            st.0 = None;
            self.0.freed.notify_one();
        }
    }
}

/// A loaded plugin and the entry points it exports.
pub struct Plugin {
    pub path: PathBuf,
    /// Held so the library stays mapped; never dropped before the process ends.
    _lib: libloading::os::unix::Library,
    pub convert: Option<ConvertFn>,
    pub subdivide: Option<SubdivFn>,
    pub free: Option<FreeFn>,
    pub subdivide2: Option<Subdiv2Fn>,
    pub bound: Option<BoundFn>,
    pub lock: PluginLock,
}

impl std::fmt::Debug for Plugin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Plugin({})", self.path.display())
    }
}

impl PartialEq for Plugin {
    fn eq(&self, o: &Self) -> bool {
        self.path == o.path
    }
}

impl Plugin {
    /// The entry point `name`, or an error naming it and the plugin.
    pub fn need<T: Copy>(&self, f: Option<T>, name: &str) -> Result<T, String> {
        f.ok_or_else(|| format!("`{}` does not export `{name}`", self.path.display()))
    }
}

fn registry() -> &'static Mutex<HashMap<PathBuf, Arc<Plugin>>> {
    static PLUGINS: OnceLock<Mutex<HashMap<PathBuf, Arc<Plugin>>>> = OnceLock::new();
    PLUGINS.get_or_init(Default::default)
}

/// Loads the plugin at `path` once per process; later calls return the same one.
pub fn load(path: &Path) -> Result<Arc<Plugin>, String> {
    let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let mut reg = registry().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = reg.get(&key) {
        return Ok(p.clone());
    }
    // SAFETY: loading a library runs its initialisers. That is what DynamicLoad asks for
    // (and what --no-exec refuses). RTLD_NOW makes a plugin whose Ri calls cannot be
    // resolved against this executable fail here, with dlopen's message, rather than at
    // its first call.
    let lib = unsafe {
        libloading::os::unix::Library::open(
            Some(&key),
            libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
        )
    }
    .map_err(|e| {
        let why = std::error::Error::source(&e).map_or(e.to_string(), |s| s.to_string());
        format!("cannot load `{}`: {why}", key.display())
    })?;
    // SAFETY: each symbol is read as the C type the procedural-primitive interface gives
    // that name; a plugin exporting the name with another type breaks that contract.
    let sym = |name: &[u8]| unsafe { lib.get::<*const c_void>(name).ok().map(|s| *s) };
    let (c, s, f, s2, b) = (
        sym(b"ConvertParameters"),
        sym(b"Subdivide"),
        sym(b"Free"),
        sym(b"Subdivide2"),
        sym(b"Bound"),
    );
    // SAFETY: as above; the pointers are functions of these C signatures, and they stay
    // valid because the library is never closed.
    let plugin = unsafe {
        Plugin {
            path: key.clone(),
            convert: c.map(|p| std::mem::transmute::<*const c_void, ConvertFn>(p)),
            subdivide: s.map(|p| std::mem::transmute::<*const c_void, SubdivFn>(p)),
            free: f.map(|p| std::mem::transmute::<*const c_void, FreeFn>(p)),
            subdivide2: s2.map(|p| std::mem::transmute::<*const c_void, Subdiv2Fn>(p)),
            bound: b.map(|p| std::mem::transmute::<*const c_void, BoundFn>(p)),
            _lib: lib,
            lock: PluginLock::default(),
        }
    };
    let plugin = Arc::new(plugin);
    reg.insert(key, plugin.clone());
    Ok(plugin)
}

/// Whether a Procedural2 parameter is meant for the renderer rather than the plugin:
/// `___` names, and the `__dsoname`, `__bound`, `dsoname` and `bound` written in the wild.
pub fn is_meta_parameter(name: &str) -> bool {
    name.starts_with("___") || matches!(name, "__dsoname" | "__bound" | "dsoname" | "bound")
}

/// Replaces `$ARCH` and `%ARCH` with `arch`.
pub fn expand_arch(name: &str, arch: &str) -> String {
    name.replace("$ARCH", arch).replace("%ARCH", arch)
}

/// What `$ARCH` expands to: RMAN_ARCHITECTURE if set, else the platform's name
/// (`linux-x86-64` here).
pub fn arch() -> String {
    std::env::var("RMAN_ARCHITECTURE").unwrap_or_else(|_| {
        let os = std::env::consts::OS;
        let cpu = std::env::consts::ARCH.replace('_', "-");
        format!("{os}-{cpu}")
    })
}

/// A plugin's blind data, with the function that frees it. Dropped exactly once, when the
/// procedural that holds it goes; the free runs under the plugin's lock.
pub struct Blind {
    pub data: *mut c_void,
    pub free: Option<FreeFn>,
    pub plugin: Option<Arc<Plugin>>,
}

// SAFETY: the pointer is only ever handed back to the plugin's own functions, under the
// plugin's lock (unless the plugin is marked reentrant), so moving it between threads
// does not let two threads use it at once.
unsafe impl Send for Blind {}
// SAFETY: as for Send; the renderer itself never reads through the pointer.
unsafe impl Sync for Blind {}

impl std::fmt::Debug for Blind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Blind({:p})", self.data)
    }
}

impl Drop for Blind {
    fn drop(&mut self) {
        if let Some(free) = self.free {
            let _guard = self.plugin.as_ref().map(|p| p.lock.lock());
            // SAFETY: `free` is the function the blind data's owner named to release it,
            // and this is the only place it is called for this pointer.
            unsafe { free(self.data) };
        }
    }
}

/// A parameter list laid out as C expects it (`RtInt n, RtToken toks[], RtPointer vals[]`),
/// owned by the renderer and alive as long as this value.
pub struct CParams {
    tokens: Vec<CString>,
    floats: Vec<Vec<f32>>,
    ints: Vec<Vec<i32>>,
    strings: Vec<(Vec<CString>, Vec<*const c_char>)>,
    token_ptrs: Vec<*const c_char>,
    value_ptrs: Vec<*const c_void>,
}

impl CParams {
    /// Inline-declared parameters keep their declaration in the token, so a plugin can see
    /// the type; declared ones pass their bare name.
    pub fn new(params: &ParamList) -> CParams {
        let mut c = CParams {
            tokens: Vec::new(),
            floats: Vec::new(),
            ints: Vec::new(),
            strings: Vec::new(),
            token_ptrs: Vec::new(),
            value_ptrs: Vec::new(),
        };
        for p in &params.0 {
            let text = if p.inline {
                format!("{} {}", p.decl, p.name)
            } else {
                p.name.clone()
            };
            c.tokens
                .push(CString::new(text.replace('\0', "")).unwrap_or_default());
            let ptr = match &p.values {
                Values::Float(v) => {
                    c.floats.push(v.iter().map(|&x| x as f32).collect());
                    c.floats
                        .last()
                        .map_or(std::ptr::null(), |v| v.as_ptr().cast())
                }
                Values::Int(v) => {
                    c.ints.push(v.clone());
                    c.ints
                        .last()
                        .map_or(std::ptr::null(), |v| v.as_ptr().cast())
                }
                Values::Str(v) => {
                    let owned: Vec<CString> = v
                        .iter()
                        .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
                        .collect();
                    let ptrs = owned.iter().map(|s| s.as_ptr()).collect();
                    c.strings.push((owned, ptrs));
                    c.strings
                        .last()
                        .map_or(std::ptr::null(), |(_, p)| p.as_ptr().cast())
                }
            };
            c.value_ptrs.push(ptr);
        }
        // The inner vectors never move once filled (only the outer ones grow), so the
        // pointers taken above stay valid.
        c.token_ptrs = c.tokens.iter().map(|t| t.as_ptr()).collect();
        c
    }

    pub fn n(&self) -> i32 {
        self.token_ptrs.len() as i32
    }
    pub fn tokens(&self) -> *const *const c_char {
        self.token_ptrs.as_ptr()
    }
    pub fn values(&self) -> *const *const c_void {
        self.value_ptrs.as_ptr()
    }
}
