//! Reading SUMO's input files, which SUMO accepts plain or gzipped
//! (`.net.xml.gz`, `.rou.xml.gz`): the gzip magic bytes decide, not the name.

use flate2::read::MultiGzDecoder;
use std::io::Read;
use std::path::Path;

/// The text of a SUMO input file, gunzipped when it is gzip data.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut text = String::new();
        MultiGzDecoder::new(bytes.as_slice()).read_to_string(&mut text)?;
        Ok(text)
    } else {
        String::from_utf8(bytes)
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn reads_plain_and_gzipped_text_alike() {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("a.xml");
        std::fs::write(&plain, "<net/>").unwrap();
        let gz = dir.path().join("a.xml.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(b"<net/>").unwrap();
        std::fs::write(&gz, enc.finish().unwrap()).unwrap();
        assert_eq!(read_text(&plain).unwrap(), "<net/>");
        assert_eq!(read_text(&gz).unwrap(), "<net/>");
        std::fs::write(&gz, [0x1f, 0x8b, 0, 1, 2]).unwrap();
        assert!(read_text(&gz).is_err());
    }
}
