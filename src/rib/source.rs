//! Reading RIB bytes from files and standard input, with transparent gzip.

use std::io::Read;
use std::path::Path;

/// Decompressed RIB larger than this is refused rather than exhausting memory.
pub const MAX_RIB_BYTES: u64 = 4 << 30;

/// Reads a whole RIB stream, inflating it if it starts with the gzip magic bytes
/// (whatever the file is called).
pub fn read_rib(path: &Path) -> std::io::Result<Vec<u8>> {
    let raw = std::fs::read(path)?;
    maybe_gunzip(raw)
}

/// Reads standard input to the end (with the same gzip detection).
pub fn read_stdin() -> std::io::Result<Vec<u8>> {
    let mut raw = Vec::new();
    std::io::stdin().lock().read_to_end(&mut raw)?;
    maybe_gunzip(raw)
}

pub fn maybe_gunzip(raw: Vec<u8>) -> std::io::Result<Vec<u8>> {
    if raw.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::with_capacity(raw.len() * 4);
        let mut dec = flate2::read::MultiGzDecoder::new(&raw[..]).take(MAX_RIB_BYTES + 1);
        dec.read_to_end(&mut out)
            .map_err(|e| std::io::Error::new(e.kind(), format!("bad gzip data: {e}")))?;
        if out.len() as u64 > MAX_RIB_BYTES {
            return Err(std::io::Error::other("decompressed RIB exceeds 4 GiB"));
        }
        Ok(out)
    } else {
        Ok(raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn gzip_is_detected_by_magic() {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(b"Sphere 1 -1 1 360\n").unwrap();
        let gz = enc.finish().unwrap();
        assert_eq!(maybe_gunzip(gz).unwrap(), b"Sphere 1 -1 1 360\n");
        assert_eq!(maybe_gunzip(b"WorldBegin".to_vec()).unwrap(), b"WorldBegin");
        assert!(maybe_gunzip(vec![0x1f, 0x8b, 0, 1, 2]).is_err());
    }
}
