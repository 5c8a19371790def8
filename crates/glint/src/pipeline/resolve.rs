//! The resolve stage: rasterize and shade one band of tiles, box-filter the
//! samples of each pixel, encode the colour, and write the pixels (and AOVs)
//! once into the frame.
//!
//! Design rule: a band (one row of tiles) owns disjoint slices of every
//! output buffer, so bands run in parallel with no locks and no copies, and
//! each pixel's value depends only on the triangles in submission order:
//! output is identical for any number of threads.

use glam::Vec3;

use super::fragment::{Fragment, ShadeContext};
use super::raster::{SetupTriangle, TileBins, VisibilityBuffer, NO_TRIANGLE, TILE_PIXELS};
use crate::frame::Aov;
use crate::scene::{ImageSettings, OutputEncoding};
use crate::shade::Terms;

/// The slices of the frame's buffers that one band of rows owns.
#[derive(Debug)]
pub struct Band<'a> {
    /// Index of the band (tile row).
    pub row: u32,
    /// RGBA pixels of the band's rows.
    pub color: &'a mut [f32],
    /// The asked-for AOVs' pixels of the band's rows.
    pub aovs: Vec<(Aov, &'a mut [f32])>,
}

/// The sRGB transfer function (IEC 61966-2-1) on a value in [0, 1].
#[inline]
pub fn srgb_encode(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else if c >= 1.0 {
        // Exact at white (1.055 - 0.055 rounds below 1 in f32).
        1.0
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Rasterize, shade and resolve every tile of `band`; returns the number of
/// pixels with at least one covered sample.
pub fn render_band(
    ctx: &ShadeContext<'_>,
    triangles: &[SetupTriangle],
    bins: &TileBins,
    image: &ImageSettings,
    band: &mut Band<'_>,
) -> usize {
    let s = image.samples as i32;
    let ts = bins.tile_samples as i32;
    let (width_px, height_px) = (image.width as i32, image.height as i32);
    let mut vis = VisibilityBuffer::with_capacity((ts * ts) as usize);
    let band_y0 = band.row as i32 * TILE_PIXELS as i32;
    let mut covered_pixels = 0;
    let samples_per_pixel = (s * s) as f32;
    let want_nearest = band.aovs.iter().any(|(a, _)| matches!(a, Aov::Depth | Aov::Normal | Aov::ObjectId));
    for column in 0..bins.columns {
        let tile = (band.row * bins.columns + column) as usize;
        let px0 = column as i32 * TILE_PIXELS as i32;
        let px1 = (px0 + TILE_PIXELS as i32).min(width_px);
        let py1 = (band_y0 + TILE_PIXELS as i32).min(height_px);
        let rect = [px0 * s, band_y0 * s, (px1 - px0) * s, (py1 - band_y0) * s];
        vis.reset(rect);
        for &i in &bins.bins[tile] {
            vis.rasterize(&triangles[i as usize], i);
        }
        for py in band_y0..py1 {
            for px in px0..px1 {
                let mut covered = 0u32;
                let mut color_sum = Vec3::ZERO;
                let mut opacity_sum = 0.0f32;
                let mut terms_sum = Terms::default();
                let mut nearest: Option<(f32, Fragment)> = None;
                for j in 0..s {
                    let sy = py * s + j;
                    for i in 0..s {
                        let sx = px * s + i;
                        let slot = ((sy - rect[1]) * rect[2] + (sx - rect[0])) as usize;
                        let t = vis.triangle[slot];
                        if t == NO_TRIANGLE {
                            continue;
                        }
                        let f = ctx.shade_sample(&triangles[t as usize], sx, sy);
                        covered += 1;
                        color_sum += f.color;
                        opacity_sum += f.opacity;
                        if ctx.keep_terms {
                            terms_sum = terms_sum.add(&f.terms);
                        }
                        let z = vis.depth[slot];
                        if want_nearest && nearest.is_none_or(|(nz, _)| z < nz) {
                            nearest = Some((z, f));
                        }
                    }
                }
                covered_pixels += usize::from(covered > 0);
                let uncovered = samples_per_pixel - covered as f32;
                let (rgb, alpha) = if image.transparent {
                    let rgb = if covered > 0 { color_sum / covered as f32 } else { image.background };
                    (rgb, opacity_sum / samples_per_pixel)
                } else {
                    ((color_sum + image.background * uncovered) / samples_per_pixel, 1.0)
                };
                let rgb = rgb.clamp(Vec3::ZERO, Vec3::ONE);
                let rgb = match image.output {
                    OutputEncoding::None => rgb,
                    OutputEncoding::Srgb => Vec3::new(srgb_encode(rgb.x), srgb_encode(rgb.y), srgb_encode(rgb.z)),
                };
                let pixel = ((py - band_y0) * width_px + px) as usize;
                band.color[4 * pixel..4 * pixel + 4].copy_from_slice(&[rgb.x, rgb.y, rgb.z, alpha]);
                let terms = terms_sum.scale(1.0 / samples_per_pixel);
                for (aov, data) in band.aovs.iter_mut() {
                    let near = nearest.map(|(_, f)| f);
                    match aov {
                        Aov::Depth => data[pixel] = near.map_or(f32::INFINITY, |f| f.depth),
                        Aov::Alpha => data[pixel] = opacity_sum / samples_per_pixel,
                        Aov::ObjectId => data[pixel] = near.map_or(-1.0, |f| f.object as f32),
                        Aov::Normal => put3(data, pixel, near.map_or(Vec3::ZERO, |f| f.normal)),
                        Aov::Emission => put3(data, pixel, terms.emission),
                        Aov::Ambient => put3(data, pixel, terms.ambient),
                        Aov::Diffuse => put3(data, pixel, terms.diffuse),
                        Aov::Specular => put3(data, pixel, terms.specular),
                    }
                }
            }
        }
    }
    covered_pixels
}

#[inline(always)]
fn put3(data: &mut [f32], pixel: usize, v: Vec3) {
    data[3 * pixel..3 * pixel + 3].copy_from_slice(&[v.x, v.y, v.z]);
}
