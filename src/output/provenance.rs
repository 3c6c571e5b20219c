//! Where an EXR came from, recorded in its header so that `streak merge` can refuse tiles
//! of different scenes or settings: the digest of the RIB stream and the settings the
//! frame was rendered with.
//!
//! Each is one custom text attribute. The exr crate keeps custom attributes in hash maps
//! and writes them in the maps' order, so the digest goes in the image's map and the
//! settings in the layer's, one entry each: the header's bytes then never depend on a
//! hash seed, and a merged frame can be the same file, byte for byte, as the unsplit
//! render.

use sha2::{Digest, Sha256};

/// The header attribute holding the RIB stream's digest.
pub const DIGEST_ATTRIBUTE: &str = "streak/digest";
/// The header attribute holding the settings (`Provenance::settings`).
pub const SETTINGS_ATTRIBUTE: &str = "streak/settings";

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// `sha256:` and the hex SHA-256 of the RIB stream (`RibDigest`).
    pub digest: String,
    /// What else decides the pixels, as `key=value` words: the Streak version, the frame
    /// number, which Display of the frame, whether procedural code could run.
    pub settings: String,
}

impl Provenance {
    /// The settings words for frame `frame`, display `display` (0 for the first).
    pub fn settings_for(frame: i32, display: usize, no_exec: bool) -> String {
        format!(
            "streak={} frame={frame} display={display} no-exec={}",
            env!("CARGO_PKG_VERSION"),
            u8::from(no_exec)
        )
    }
}

/// The digest of a RIB stream, taken file by file as each is read (`add`): the SHA-256 of
/// each file's bytes followed by its length (8 little-endian bytes), so moving text from
/// one file to the next changes the digest. File names are left out: the same scene may
/// sit under another path on each farm node.
pub struct RibDigest {
    h: Sha256,
}

impl Default for RibDigest {
    fn default() -> Self {
        RibDigest::new()
    }
}

impl RibDigest {
    pub fn new() -> RibDigest {
        RibDigest { h: Sha256::new() }
    }

    /// Adds one file, read to its end in pieces (it is not held).
    pub fn add(&mut self, r: &mut dyn std::io::Read) -> std::io::Result<()> {
        let mut buf = vec![0u8; 1 << 16];
        let mut len = 0u64;
        loop {
            let n = match r.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            self.h.update(&buf[..n]);
            len += n as u64;
        }
        self.h.update(len.to_le_bytes());
        Ok(())
    }

    /// `sha256:` and the hex digest.
    pub fn finish(self) -> String {
        let sum = self.h.finalize();
        let mut s = String::with_capacity(7 + 64);
        s.push_str("sha256:");
        for b in sum.iter() {
            s.push_str(&format!("{b:02x}"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `RibDigest` of a stream given as the bytes of each of its files, in order.
    fn digest_of<'a>(files: impl IntoIterator<Item = &'a [u8]>) -> String {
        let mut d = RibDigest::new();
        for mut f in files {
            d.add(&mut f).expect("reading a byte slice cannot fail");
        }
        d.finish()
    }

    /// FIPS 180-2's first example, "abc", framed the way `RibDigest` frames a file: the
    /// bytes, then the length as 8 little-endian bytes.
    #[test]
    fn digest_is_sha256_of_the_framed_files() {
        let framed = [b'a', b'b', b'c', 3u8, 0, 0, 0, 0, 0, 0, 0];
        let direct = Sha256::digest(framed);
        let hex: String = direct.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(digest_of([&b"abc"[..]]), format!("sha256:{hex}"));
        // And the hash itself is SHA-256: the standard's digest of "abc".
        let abc: String = Sha256::digest(b"abc")
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(
            abc,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn file_boundaries_change_the_digest() {
        let one = digest_of([&b"WorldBegin WorldEnd"[..]]);
        let two = digest_of([&b"WorldBegin "[..], &b"WorldEnd"[..]]);
        assert_ne!(one, two);
        assert_eq!(one, digest_of([&b"WorldBegin WorldEnd"[..]]));
    }
}
