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

/// Opens a RIB file to be read as a stream (`stream::parse_stream`), inflating it as it is
/// read if it starts with the gzip magic bytes.
pub fn open_rib(path: &Path) -> std::io::Result<Box<dyn Read>> {
    gunzip_stream(std::fs::File::open(path)?)
}

/// Standard input as a stream (with the same gzip detection): frames render as their text
/// arrives.
pub fn open_stdin() -> std::io::Result<Box<dyn Read>> {
    gunzip_stream(std::io::stdin().lock())
}

/// `raw` as it is, or inflated when its first two bytes are the gzip magic.
pub fn gunzip_stream(mut raw: impl Read + 'static) -> std::io::Result<Box<dyn Read>> {
    let mut head = Vec::with_capacity(2);
    (&mut raw).take(2).read_to_end(&mut head)?;
    let whole = std::io::Cursor::new(head).chain(raw);
    if whole.get_ref().0.get_ref().starts_with(&[0x1f, 0x8b]) {
        Ok(Box::new(Gunzip(flate2::read::MultiGzDecoder::new(whole))))
    } else {
        Ok(Box::new(whole))
    }
}

/// A gzip stream whose read errors say that the data is bad, as `maybe_gunzip`'s do.
struct Gunzip<R: Read>(flate2::read::MultiGzDecoder<R>);

impl<R: Read> Read for Gunzip<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0
            .read(buf)
            .map_err(|e| std::io::Error::new(e.kind(), format!("bad gzip data: {e}")))
    }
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

    #[test]
    fn a_stream_is_inflated_by_magic_as_it_is_read() {
        let read = |bytes: Vec<u8>| {
            let mut out = Vec::new();
            gunzip_stream(std::io::Cursor::new(bytes))?.read_to_end(&mut out)?;
            Ok::<_, std::io::Error>(out)
        };
        let text = b"Sphere 1 -1 1 360\n".repeat(1000);
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(&text).unwrap();
        assert_eq!(read(enc.finish().unwrap()).unwrap(), text);
        assert_eq!(read(text.clone()).unwrap(), text);
        assert_eq!(read(b"W".to_vec()).unwrap(), b"W");
        assert_eq!(read(Vec::new()).unwrap(), b"");
        let e = read(vec![0x1f, 0x8b, 0, 1, 2]).unwrap_err();
        assert!(e.to_string().starts_with("bad gzip data"), "{e}");
    }
}
