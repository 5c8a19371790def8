//! PNG and JPEG files into linear texels (the `image` crate decodes; glint
//! converts).
//!
//! sRGB values are decoded by the exact sRGB formula (IEC 61966-2-1:
//! `c / 12.92` up to 0.04045, else `((c + 0.055) / 1.055)^2.4`), evaluated
//! in f64 and rounded once to f32: a 256-entry table for 8-bit images, the
//! formula per value for 16-bit ones. Colour-management chunks (PNG `gAMA`,
//! `cHRM`, `iCCP`, `sRGB`) are ignored, as glTF specifies. Alpha is always
//! linear. Grey images become `(g, g, g)`.

use std::path::Path;
use std::sync::OnceLock;

use image::DynamicImage;

use super::{ColorSpace, Texture};
use crate::error::{Error, Result};

/// The sRGB transfer function, decoding: encoded `c` in [0, 1] to linear.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// `srgb_to_linear(i / 255)` for every 8-bit value, rounded once to f32.
pub fn srgb_to_linear_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0) as f32))
}

/// Read and decode the image at `path` (PNG or JPEG, by content), with its
/// mip chain. Errors name the file.
pub fn read(path: &Path, space: ColorSpace) -> Result<Texture> {
    let bytes = std::fs::read(path).map_err(|err| Error::io(path, &err))?;
    decode(&bytes, space).map_err(|message| Error::Io { path: path.to_path_buf(), message })
}

/// Decode an image file's bytes; the message says why not.
pub fn decode(bytes: &[u8], space: ColorSpace) -> std::result::Result<Texture, String> {
    let format = image::guess_format(bytes).map_err(|_| "not a PNG or JPEG image".to_owned())?;
    if !matches!(format, image::ImageFormat::Png | image::ImageFormat::Jpeg) {
        return Err(format!("{format:?} images are not supported (PNG and JPEG are)"));
    }
    let image =
        image::load_from_memory_with_format(bytes, format).map_err(|err| format!("cannot decode image: {err}"))?;
    let (width, height) = (image.width(), image.height());
    let has_alpha = image.color().has_alpha();
    let texels = match image {
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageRgb8(_)
        | DynamicImage::ImageRgba8(_) => {
            let rgba = image.into_rgba8();
            let table = srgb_to_linear_table();
            let color = |v: u8| match space {
                ColorSpace::Srgb => table[v as usize],
                ColorSpace::Linear => v as f32 / 255.0,
            };
            to_bottom_up(
                width,
                height,
                rgba.pixels().map(|p| {
                    let [r, g, b, a] = p.0;
                    [color(r), color(g), color(b), a as f32 / 255.0]
                }),
            )
        }
        _ => {
            let rgba = image.into_rgba16();
            let color = |v: u16| match space {
                ColorSpace::Srgb => srgb_to_linear(v as f64 / 65535.0) as f32,
                ColorSpace::Linear => (v as f64 / 65535.0) as f32,
            };
            to_bottom_up(
                width,
                height,
                rgba.pixels().map(|p| {
                    let [r, g, b, a] = p.0;
                    [color(r), color(g), color(b), (a as f64 / 65535.0) as f32]
                }),
            )
        }
    };
    Texture::from_linear(width, height, texels, has_alpha).map_err(|err| err.to_string())
}

/// Texels given top row first (as image files store them), reordered bottom
/// row first.
fn to_bottom_up(width: u32, height: u32, top_down: impl Iterator<Item = [f32; 4]>) -> Vec<[f32; 4]> {
    let rows: Vec<[f32; 4]> = top_down.collect();
    let w = width as usize;
    let mut texels = Vec::with_capacity(rows.len());
    for j in (0..height as usize).rev() {
        texels.extend_from_slice(&rows[j * w..(j + 1) * w]);
    }
    texels
}
