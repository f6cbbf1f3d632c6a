//! File input and output shared by every module: atomic writes and PNG images.

mod atomic;
mod png;

pub use atomic::{write_atomic, write_atomic_with};
pub use png::{
    read_gray16, read_gray8, read_gray_normalized, read_png_header, write_gray16, write_gray8, write_rgb8,
    PngColour, PngHeader,
};
