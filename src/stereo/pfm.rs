//! PFM disparity files, Middlebury convention: a text header `Pf` (one channel),
//! `width height`, and a scale whose sign gives the byte order (negative = little-endian,
//! which is what we write), then `f32` rows from the bottom of the image to the top.
//! `inf` marks invalid pixels.

use crate::io::write_atomic;
use crate::{Error, Raster, Result};
use std::path::Path;

/// The bytes of a single-channel little-endian PFM holding `raster`.
pub fn encode_pfm(raster: &Raster<f32>) -> Vec<u8> {
    let (w, h) = raster.size();
    let mut bytes = format!("Pf\n{w} {h}\n-1.0\n").into_bytes();
    bytes.reserve(w * h * 4);
    for y in (0..h).rev() {
        for v in raster.row(y) {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// Writes `raster` (row 0 at the top) as a PFM file, atomically.
pub fn write_pfm(path: impl AsRef<Path>, raster: &Raster<f32>) -> Result<()> {
    write_atomic(path, &encode_pfm(raster))
}

/// Reads a PFM file written by [`write_pfm`] or by other tools (either byte order). Colour
/// (`PF`) files, bad headers and truncated data are errors naming the file.
pub fn read_pfm(path: impl AsRef<Path>) -> Result<Raster<f32>> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_pfm(&bytes).map_err(|msg| Error::format(path, msg))
}

/// Splits the next whitespace-delimited header token off `rest`.
fn token<'a>(rest: &mut &'a [u8]) -> std::result::Result<&'a str, String> {
    let start = rest.iter().position(|b| !b.is_ascii_whitespace()).ok_or("header ends early")?;
    let len = rest[start..].iter().position(|b| b.is_ascii_whitespace()).ok_or("header ends early")?;
    let tok = std::str::from_utf8(&rest[start..start + len]).map_err(|_| "header is not text")?;
    *rest = &rest[start + len..];
    Ok(tok)
}

/// Parses PFM bytes; the error is the message (the caller adds the file).
pub fn decode_pfm(bytes: &[u8]) -> std::result::Result<Raster<f32>, String> {
    let mut rest = bytes;
    match token(&mut rest)? {
        "Pf" => {}
        "PF" => return Err("colour PFM (PF); only single-channel Pf is supported".into()),
        other => return Err(format!("not a PFM file (magic {other:?})")),
    }
    let parse_size = |t: &str| t.parse::<usize>().map_err(|_| format!("bad size {t:?} in the header"));
    let width = parse_size(token(&mut rest)?)?;
    let height = parse_size(token(&mut rest)?)?;
    let scale_text = token(&mut rest)?;
    let scale: f32 = scale_text.parse().map_err(|_| format!("bad scale {scale_text:?} in the header"))?;
    if scale == 0.0 || !scale.is_finite() {
        return Err(format!("bad scale {scale_text:?} in the header"));
    }
    // Exactly one whitespace byte separates the header from the data.
    let data = &rest[1.min(rest.len())..];
    let expected = width.checked_mul(height).and_then(|n| n.checked_mul(4)).ok_or("size overflows")?;
    if data.len() != expected {
        return Err(format!("{width}x{height} needs {expected} data bytes, the file has {}", data.len()));
    }
    let little_endian = scale < 0.0;
    let mut raster = Raster::filled(width, height, 0f32);
    for (i, chunk) in data.chunks_exact(4).enumerate() {
        let raw = [chunk[0], chunk[1], chunk[2], chunk[3]];
        let value = if little_endian { f32::from_le_bytes(raw) } else { f32::from_be_bytes(raw) };
        let (x, row_from_bottom) = (i % width, i / width);
        *raster.get_mut(x, height - 1 - row_from_bottom) = value;
    }
    Ok(raster)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_bottom_to_top_little_endian() {
        let r = Raster::from_vec(2, 2, vec![1.0, 2.0, 3.0, f32::INFINITY]).unwrap();
        let bytes = encode_pfm(&r);
        let header = b"Pf\n2 2\n-1.0\n";
        assert_eq!(&bytes[..header.len()], header);
        assert_eq!(&bytes[header.len()..header.len() + 4], &3.0f32.to_le_bytes());
        assert_eq!(&bytes[bytes.len() - 4..], &2.0f32.to_le_bytes());
        assert_eq!(decode_pfm(&bytes).unwrap(), r);
    }

    #[test]
    fn reads_big_endian_and_rejects_bad_files() {
        let mut bytes = b"Pf 1 2 1.0\n".to_vec();
        bytes.extend_from_slice(&5.0f32.to_be_bytes());
        bytes.extend_from_slice(&7.0f32.to_be_bytes());
        assert_eq!(decode_pfm(&bytes).unwrap().data, vec![7.0, 5.0]);
        assert!(decode_pfm(&bytes[..bytes.len() - 1]).unwrap_err().contains("needs 8 data bytes"));
        assert!(decode_pfm(b"PF\n1 1\n-1\n\0\0\0\0\0\0\0\0\0\0\0\0").unwrap_err().contains("colour"));
        assert!(decode_pfm(b"P5\n1 1\n255\n\0").is_err());
        assert!(decode_pfm(b"Pf\n1 x\n-1\n\0\0\0\0").unwrap_err().contains("bad size"));
        assert!(decode_pfm(b"Pf\n1 1\n0\n\0\0\0\0").unwrap_err().contains("bad scale"));
        assert!(decode_pfm(b"Pf\n1").is_err());
    }
}
