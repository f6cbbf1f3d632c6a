//! [`Raster`]: a plain row-major 2-D image buffer (depth maps, label maps, masks,
//! disparities, IR images). Pixel `(x, y)` is `data[y * width + x]`; `x` grows to the
//! right, `y` downwards, as in image files.

use crate::{Error, Result};

/// A pixel of a binary mask: `u8` (nonzero = inside; [`crate::Mask`], what the crate's
/// masks are) or `bool`. Functions that read masks take either.
pub trait MaskPixel: Copy {
    /// Whether the pixel is inside the mask.
    fn inside(self) -> bool;
}

impl MaskPixel for u8 {
    fn inside(self) -> bool {
        self != 0
    }
}

impl MaskPixel for bool {
    fn inside(self) -> bool {
        self
    }
}

/// A row-major `width × height` grid of `T`.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster<T> {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// `width * height` values, row by row.
    pub data: Vec<T>,
}

impl<T: Clone> Raster<T> {
    /// A raster filled with `value`.
    pub fn filled(width: usize, height: usize, value: T) -> Self {
        Raster { width, height, data: vec![value; width * height] }
    }

    /// Wraps `data`; errors unless `data.len() == width * height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Result<Self> {
        if data.len() != width * height {
            return Err(Error::shape(
                "raster",
                format!("{} values for a {width}x{height} raster", data.len()),
            ));
        }
        Ok(Raster { width, height, data })
    }

    /// The value at column `x`, row `y`. Panics if out of bounds (a programmer error).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> &T {
        assert!(
            x < self.width && y < self.height,
            "({x}, {y}) is outside a {}x{} raster",
            self.width,
            self.height
        );
        &self.data[y * self.width + x]
    }

    /// Mutable access to the value at column `x`, row `y`. Panics if out of bounds.
    #[inline]
    pub fn get_mut(&mut self, x: usize, y: usize) -> &mut T {
        assert!(
            x < self.width && y < self.height,
            "({x}, {y}) is outside a {}x{} raster",
            self.width,
            self.height
        );
        &mut self.data[y * self.width + x]
    }

    /// Row `y` as a slice.
    #[inline]
    pub fn row(&self, y: usize) -> &[T] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// A new raster with `f` applied to every value.
    pub fn map<U>(&self, f: impl Fn(&T) -> U) -> Raster<U> {
        Raster { width: self.width, height: self.height, data: self.data.iter().map(f).collect() }
    }

    /// Whether `(x, y)` lies inside the raster (signed, so callers can test neighbours).
    #[inline]
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height
    }

    /// `(width, height)`.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexing_is_row_major() {
        let r = Raster::from_vec(3, 2, vec![0, 1, 2, 3, 4, 5]).unwrap();
        assert_eq!(*r.get(2, 0), 2);
        assert_eq!(*r.get(0, 1), 3);
        assert_eq!(r.row(1), &[3, 4, 5]);
        assert!(Raster::from_vec(3, 2, vec![0u8; 5]).is_err());
        assert!(r.contains(2, 1) && !r.contains(3, 1) && !r.contains(-1, 0));
    }
}
