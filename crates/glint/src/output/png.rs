//! PNG: 8- and 16-bit integer pictures for viewing, through the `png` crate.
//!
//! The AOV mappings (documented on [`super::write_aov`]) trade exact values
//! for a picture a person can look at; EXR and NPY keep the values.

use std::io::Write;

use ::png::{BitDepth, ColorType, Compression, Encoder};

use super::{EncodeResult, Pixels, PngCompression};
use crate::frame::Aov;

/// Encoded samples and how to label them.
pub(super) struct Image {
    width: usize,
    height: usize,
    color: ColorType,
    depth: BitDepth,
    /// Samples, row-major, top row first; 16-bit samples big-endian.
    bytes: Vec<u8>,
}

/// `[0, 1]` to 8 bits, rounded to nearest, as [`crate::Frame::rgba8`] does.
fn quantize8(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl Image {
    /// 8-bit RGBA samples as [`crate::Frame::rgba8`] gives them.
    pub(super) fn rgba8(width: usize, height: usize, bytes: Vec<u8>) -> Image {
        Image { width, height, color: ColorType::Rgba, depth: BitDepth::Eight, bytes }
    }

    /// 16-bit RGBA samples of `values` in [0, 1] (clamped), rounded to
    /// nearest of 65535 steps.
    pub(super) fn rgba16(width: usize, height: usize, values: &[f32]) -> Image {
        let bytes = values.iter().flat_map(|&v| ((v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16).to_be_bytes()).collect();
        Image { width, height, color: ColorType::Rgba, depth: BitDepth::Sixteen, bytes }
    }

    /// Depths as 16-bit grey steps of `scale` ([`depth16_step`]).
    pub(super) fn depth16(width: usize, height: usize, depths: &[f32], scale: f32) -> Image {
        let steps: Vec<u16> = depths.iter().map(|&d| depth16_step(d, scale)).collect();
        Image::gray16(width, height, &steps)
    }

    /// The viewing picture of one AOV; `pixels` holds `aov.channels()`
    /// channels.
    pub(super) fn of_aov(aov: Aov, pixels: &Pixels) -> Image {
        let (width, height) = (pixels.width, pixels.height);
        match aov {
            Aov::Depth => {
                let gray: Vec<u16> = depth_to_gray16(pixels.data);
                Image::gray16(width, height, &gray)
            }
            Aov::ObjectId => {
                let gray: Vec<u16> = pixels.data.iter().map(|&id| object_id_to_gray16(id)).collect();
                Image::gray16(width, height, &gray)
            }
            Aov::Alpha | Aov::Shadow => Image {
                width,
                height,
                color: ColorType::Grayscale,
                depth: BitDepth::Eight,
                bytes: pixels.data.iter().map(|&a| quantize8(a)).collect(),
            },
            Aov::Normal => {
                let mut bytes = Vec::with_capacity(pixels.data.len());
                for n in pixels.data.chunks_exact(3) {
                    if n.iter().all(|&c| c == 0.0) {
                        bytes.extend_from_slice(&[0, 0, 0]);
                    } else {
                        bytes.extend(n.iter().map(|&c| quantize8(c * 0.5 + 0.5)));
                    }
                }
                Image { width, height, color: ColorType::Rgb, depth: BitDepth::Eight, bytes }
            }
            Aov::Emission | Aov::Ambient | Aov::Diffuse | Aov::Specular => Image {
                width,
                height,
                color: ColorType::Rgb,
                depth: BitDepth::Eight,
                bytes: pixels.data.iter().map(|&c| quantize8(c)).collect(),
            },
        }
    }

    fn gray16(width: usize, height: usize, samples: &[u16]) -> Image {
        let bytes = samples.iter().flat_map(|s| s.to_be_bytes()).collect();
        Image { width, height, color: ColorType::Grayscale, depth: BitDepth::Sixteen, bytes }
    }
}

/// Depth to 16-bit grey: the nearest finite depth is 0, the farthest 65534,
/// linear between; non-finite depths (the background's infinity) are 65535.
fn depth_to_gray16(depths: &[f32]) -> Vec<u16> {
    let finite = depths.iter().copied().filter(|d| d.is_finite());
    let nearest = finite.clone().fold(f32::INFINITY, f32::min);
    let farthest = finite.fold(f32::NEG_INFINITY, f32::max);
    let range = f64::from(farthest) - f64::from(nearest);
    depths
        .iter()
        .map(|&d| {
            if !d.is_finite() {
                u16::MAX
            } else if range > 0.0 {
                let t = (f64::from(d) - f64::from(nearest)) / range;
                (t * 65534.0).round() as u16
            } else {
                0
            }
        })
        .collect()
}

/// A depth as a 16-bit step of `scale`: `round(depth / scale)` in f64,
/// saturating at 65535; 0 where the depth is not finite (empty).
pub(crate) fn depth16_step(depth: f32, scale: f32) -> u16 {
    if depth.is_finite() {
        (f64::from(depth) / f64::from(scale)).round().clamp(0.0, 65535.0) as u16
    } else {
        0
    }
}

/// Object id to 16-bit grey: `id + 1`, saturating at 65535; empty (negative
/// or non-finite) is 0.
fn object_id_to_gray16(id: f32) -> u16 {
    if id.is_finite() && id >= 0.0 {
        (id.round() + 1.0).min(65535.0) as u16
    } else {
        0
    }
}

/// Encode `image`, compressed at `level`.
pub(super) fn write(out: &mut impl Write, image: &Image, level: PngCompression) -> EncodeResult {
    let width = u32::try_from(image.width).map_err(|_| format!("width {} is too large for PNG", image.width))?;
    let height = u32::try_from(image.height).map_err(|_| format!("height {} is too large for PNG", image.height))?;
    let mut encoder = Encoder::new(out, width, height);
    encoder.set_color(image.color);
    encoder.set_depth(image.depth);
    encoder.set_compression(match level {
        PngCompression::Fast => Compression::Fast,
        PngCompression::Balanced => Compression::Default,
        PngCompression::Best => Compression::Best,
    });
    let mut writer = encoder.write_header().map_err(|err| err.to_string())?;
    writer.write_image_data(&image.bytes).map_err(|err| err.to_string())?;
    writer.finish().map_err(|err| err.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth16_steps_round_saturate_and_leave_empty_at_zero() {
        assert_eq!(depth16_step(2.5, 1e-4), 25000);
        assert_eq!(depth16_step(0.00016, 1e-4), 2);
        assert_eq!(depth16_step(10.0, 1e-4), 65535);
        assert_eq!(depth16_step(f32::INFINITY, 1e-4), 0);
        assert_eq!(depth16_step(f32::NAN, 1e-4), 0);
    }
}
