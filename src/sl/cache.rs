//! Compiled shaders kept for one frame, per (file, options), so that each `.sl` of a frame
//! is compiled once however many requests name it, and what the searchpath holds for
//! each shader name is looked for once. A new frame starts a new cache: a `.sl` edited
//! (or added) between the frames of one stream is read again.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::{Compiled, Options, compile_file};

/// What the searchpath holds for a shader name.
#[derive(Clone, Debug)]
pub enum Found {
    Source(PathBuf),
    /// A compiled shader of another renderer, and no `.sl` beside it.
    Foreign(PathBuf),
    Nothing,
}

#[derive(Default)]
pub struct ShaderCache {
    map: Mutex<HashMap<(PathBuf, Options), Result<Compiled, String>>>,
    found: Mutex<HashMap<(String, String), Found>>,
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

    /// `look(name)`, remembered per (name, place) for the life of this cache: a crowd
    /// names the same few shaders in thousands of requests, and each look is several
    /// file tests. `place` identifies the searchpath and the folder it is read from.
    pub fn find(&self, name: &str, place: &str, look: impl FnOnce(&str) -> Found) -> Found {
        let key = (name.to_string(), place.to_string());
        if let Some(f) = self
            .found
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return f.clone();
        }
        let f = look(name);
        self.found
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, f.clone());
        f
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
