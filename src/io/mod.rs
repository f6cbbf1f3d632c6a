//! File input and output shared by every module: atomic writes, PNG images, SHA-256
//! content hashes.

mod atomic;
mod png;
pub mod sha256;

pub use atomic::{write_atomic, write_atomic_with};
pub use png::{
    decode_gray16, decode_gray8, encode_gray16, encode_gray8, encode_rgb8, png_header, read_gray16,
    read_gray8, read_gray_normalized, read_png_header, write_gray16, write_gray8, write_rgb8, PngColour,
    PngHeader,
};
