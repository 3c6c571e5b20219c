//! Compiled shaders kept per (file, options), so that each `.sl` of a frame is compiled
//! once however many requests name it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::{Compiled, Options, compile_file};

#[derive(Default)]
pub struct ShaderCache {
    map: Mutex<HashMap<(PathBuf, Options), Result<Compiled, String>>>,
    compiles: AtomicUsize,
}

impl ShaderCache {
    pub fn new() -> Self {
        Self::default()
    }

    /// The compiled shader of `path` (compiled now if this cache has not seen it with these
    /// options); Err holds the located errors, formatted.
    pub fn get(&self, path: &Path, dirs: &[PathBuf], opts: &Options) -> Result<Compiled, String> {
        let key = (path.to_path_buf(), opts.clone());
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(r) = map.get(&key) {
            return r.clone();
        }
        self.compiles.fetch_add(1, Ordering::Relaxed);
        let r = compile_file(path, dirs, opts).map_err(|e| e.to_string());
        map.insert(key, r.clone());
        r
    }

    /// How many compiles this cache has run.
    pub fn compiles(&self) -> usize {
        self.compiles.load(Ordering::Relaxed)
    }
}

impl std::fmt::Debug for ShaderCache {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "ShaderCache({} compiles)", self.compiles())
    }
}
