//! Grayscale and RGB PNG files as [`Raster`]s. Errors name the file.

use crate::io::write_atomic_with;
use crate::{Error, Raster, Result};
use image::{DynamicImage, ImageBuffer, ImageEncoder, Luma};
use std::path::Path;

fn open(path: &Path) -> Result<DynamicImage> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| Error::format(path, format!("not a readable PNG: {e}")))
}

/// Reads a PNG of any bit depth and colour type as 8-bit grayscale.
pub fn read_gray8(path: impl AsRef<Path>) -> Result<Raster<u8>> {
    let img = open(path.as_ref())?.into_luma8();
    let (w, h) = img.dimensions();
    Raster::from_vec(w as usize, h as usize, img.into_raw())
}

/// Reads a PNG as 16-bit grayscale (8-bit files are scaled by 257, so 255 → 65535;
/// use [`read_gray_normalized`] when only the relative value matters). For label and
/// depth files, which are written 16-bit, the values come back unchanged.
pub fn read_gray16(path: impl AsRef<Path>) -> Result<Raster<u16>> {
    let img = open(path.as_ref())?.into_luma16();
    let (w, h) = img.dimensions();
    Raster::from_vec(w as usize, h as usize, img.into_raw())
}

/// Reads a grayscale PNG of 8 or 16 bits as values in [0, 1]: value / the maximum of the
/// file's own type (255 or 65535). Colour files are converted to luma first.
pub fn read_gray_normalized(path: impl AsRef<Path>) -> Result<Raster<f32>> {
    let img = open(path.as_ref())?;
    let sixteen = matches!(
        img.color(),
        image::ColorType::L16 | image::ColorType::La16 | image::ColorType::Rgb16 | image::ColorType::Rgba16
    );
    if sixteen {
        let img = img.into_luma16();
        let (w, h) = img.dimensions();
        let data = img.into_raw().into_iter().map(|v| v as f32 / 65535.0).collect();
        Raster::from_vec(w as usize, h as usize, data)
    } else {
        let img = img.into_luma8();
        let (w, h) = img.dimensions();
        let data = img.into_raw().into_iter().map(|v| v as f32 / 255.0).collect();
        Raster::from_vec(w as usize, h as usize, data)
    }
}

fn encode(
    path: &Path,
    bytes: &[u8],
    width: usize,
    height: usize,
    color: image::ExtendedColorType,
) -> Result<()> {
    write_atomic_with(path, |w| {
        image::codecs::png::PngEncoder::new(w)
            .write_image(bytes, width as u32, height as u32, color)
            .map_err(std::io::Error::other)
    })
}

/// Writes an 8-bit grayscale PNG atomically.
pub fn write_gray8(path: impl AsRef<Path>, raster: &Raster<u8>) -> Result<()> {
    encode(path.as_ref(), &raster.data, raster.width, raster.height, image::ExtendedColorType::L8)
}

/// Writes a 16-bit grayscale PNG atomically.
pub fn write_gray16(path: impl AsRef<Path>, raster: &Raster<u16>) -> Result<()> {
    let img: ImageBuffer<Luma<u16>, Vec<u16>> =
        ImageBuffer::from_raw(raster.width as u32, raster.height as u32, raster.data.clone())
            .ok_or_else(|| Error::shape("write_gray16", "raster size and data disagree"))?;
    let bytes: Vec<u8> = bytemuck::cast_slice(img.as_raw()).to_vec();
    encode(path.as_ref(), &bytes, raster.width, raster.height, image::ExtendedColorType::L16)
}

/// Writes an 8-bit RGB PNG atomically.
pub fn write_rgb8(path: impl AsRef<Path>, raster: &Raster<[u8; 3]>) -> Result<()> {
    let bytes: Vec<u8> = raster.data.iter().flatten().copied().collect();
    encode(path.as_ref(), &bytes, raster.width, raster.height, image::ExtendedColorType::Rgb8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_bit_round_trip_and_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("pileseg-png-{}", std::process::id()));
        let path = dir.join("labels.png");
        let r = Raster::from_vec(3, 2, vec![0u16, 1, 2, 300, 65535, 7]).unwrap();
        write_gray16(&path, &r).unwrap();
        assert_eq!(read_gray16(&path).unwrap(), r);
        let n = read_gray_normalized(&path).unwrap();
        assert_eq!(n.data[4], 1.0);
        let g8 = Raster::from_vec(2, 1, vec![0u8, 255]).unwrap();
        write_gray8(dir.join("e.png"), &g8).unwrap();
        assert_eq!(read_gray_normalized(dir.join("e.png")).unwrap().data, vec![0.0, 1.0]);
        std::fs::write(dir.join("bad.png"), b"not a png").unwrap();
        let msg = read_gray8(dir.join("bad.png")).unwrap_err().to_string();
        assert!(msg.contains("bad.png"), "{msg}");
        let msg = read_gray8(dir.join("missing.png")).unwrap_err().to_string();
        assert!(msg.contains("missing.png"), "{msg}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
