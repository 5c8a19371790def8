//! The resolve stage: rasterize and shade one band of tiles, box-filter the
//! samples of each pixel, encode the colour, and write the pixels (and AOVs)
//! once into the frame.
//!
//! Design rule: a band (one row of tiles) owns disjoint slices of every
//! output buffer, so bands run in parallel with no locks and no copies, and
//! each pixel's value depends only on the triangles in submission order:
//! output is identical for any number of threads. Scratch buffers are
//! allocated once per band and reused for each of its tiles; nothing is
//! allocated per sample.

use glam::Vec3;

use super::fragment::{Block, GouraudFragments, ShadeContext};
use super::raster::{NoPayload, SetupList, SetupTriangle, TileBins, VisibilityBuffer, LANES, NO_TRIANGLE, TILE_PIXELS};
use crate::frame::Aov;
use crate::scene::{ImageSettings, Interpolation, OutputEncoding};
use crate::shade::{Terms, TermsLanes};
use crate::wide::isa::{kernel, F8Ops, Isa};
use crate::wide::{stream, Lanes, V3};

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

/// The sRGB transfer function (IEC 61966-2-1) on values in [0, 1], any
/// number of lanes (within 2e-5 of the exact curve: the power goes through
/// [`crate::wide::pow`]).
#[inline(always)]
pub fn srgb_encode<T: Lanes>(c: T) -> T {
    let curve = T::splat(1.055) * crate::wide::pow(c, T::splat(1.0 / 2.4)) - T::splat(0.055);
    // Exact at white (1.055 - 0.055 rounds below 1 in f32).
    let upper = T::select(c.ge(T::splat(1.0)), T::splat(1.0), curve);
    T::select(c.gt(T::splat(0.003_130_8)), upper, T::splat(12.92) * c)
}

/// Clamp to [0, 1] and apply the output encoding, one channel of any number
/// of lanes (NaN becomes 0).
#[inline(always)]
fn encode_channel<T: Lanes>(c: T, output: OutputEncoding) -> T {
    let c = c.max(T::splat(0.0)).min(T::splat(1.0));
    match output {
        OutputEncoding::None => c,
        OutputEncoding::Srgb => srgb_encode(c),
    }
}

/// Clamp to [0, 1] and apply the output encoding.
#[inline(always)]
pub(crate) fn encode(rgb: Vec3, output: OutputEncoding) -> Vec3 {
    Vec3::new(encode_channel(rgb.x, output), encode_channel(rgb.y, output), encode_channel(rgb.z, output))
}

/// Scratch memory for one tile's samples, reused from tile to tile, band to
/// band and frame to frame (see [`TileScratchPool`]).
#[derive(Debug, Default)]
pub struct TileScratch {
    vis: VisibilityBuffer,
    /// Shaded colour of every sample, channel by channel (slots as in
    /// `vis`); sized on first use (the one-pass resolve needs none).
    color: [Vec<f32>; 3],
    /// The terms of every sample; sized on first use, for the term AOVs.
    terms: Vec<Terms>,
}

impl TileScratch {
    #[inline(always)]
    fn color_at(&self, slot: usize) -> Vec3 {
        Vec3::new(self.color[0][slot], self.color[1][slot], self.color[2][slot])
    }

    /// Size the colour planes (and the terms, when kept) for the current
    /// tile.
    fn fit_planes(&mut self, keep_terms: bool) {
        let n = self.vis.depth.len();
        for plane in &mut self.color {
            if plane.len() < n {
                plane.resize(n, 0.0);
            }
        }
        if keep_terms && self.terms.len() < n {
            self.terms.resize(n, Terms::default());
        }
    }
}

/// The tile scratch of the bands being rendered: a band takes one when it
/// meets its first tile with triangles (a band of background needs none)
/// and gives it back when done, so a frame allocates nothing once the
/// pool holds one per thread.
pub type TileScratchPool = std::sync::Mutex<Vec<TileScratch>>;

/// Rasterize, shade and resolve every tile of `band`; returns the number of
/// pixels with at least one covered sample.
/// Runs in `isa`'s instructions, as every function below does.
pub fn render_band<I: Isa>(
    isa: I,
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    bins: &TileBins,
    image: &ImageSettings,
    band: &mut Band<'_>,
    pool: &TileScratchPool,
) -> usize {
    isa.run(
        #[inline(always)]
        || render_band_in(isa, ctx, triangles, bins, image, band, pool),
    )
}

#[inline(always)]
fn render_band_in<I: Isa>(
    isa: I,
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    bins: &TileBins,
    image: &ImageSettings,
    band: &mut Band<'_>,
    pool: &TileScratchPool,
) -> usize {
    let s = image.samples as i32;
    let take = || pool.lock().ok().and_then(|mut p| p.pop()).unwrap_or_default();
    let mut scratch: Option<TileScratch> = None;
    let (width_px, height_px) = (image.width as i32, image.height as i32);
    let band_y0 = band.row as i32 * TILE_PIXELS as i32;
    let band_y1 = (band_y0 + TILE_PIXELS as i32).min(height_px);
    let mut covered_pixels = 0;
    // Columns `[x0, x1)` of background tiles not yet written: neighbouring
    // empty tiles are filled together (a band of background in one sweep).
    let mut pending_background: Option<[i32; 2]> = None;
    // One sample a pixel, opaque, no AOVs: shaded and resolved in one pass
    // (Gouraud colours blended as the triangles are rasterized).
    let plain = s == 1 && band.aovs.is_empty() && !image.transparent;
    let one_pass_gouraud = plain && ctx.shading.interpolation == Interpolation::Gouraud;
    for column in 0..bins.columns {
        let tile = (band.row * bins.columns + column) as usize;
        let px0 = column as i32 * TILE_PIXELS as i32;
        let px1 = (px0 + TILE_PIXELS as i32).min(width_px);
        let bin = bins.bin(tile);
        if bin.is_empty() {
            let run = pending_background.get_or_insert([px0, px1]);
            run[1] = px1;
            continue;
        }
        if let Some([x0, x1]) = pending_background.take() {
            fill_background(image, band, [x0, band_y0, x1, band_y1]);
        }
        let scratch = scratch.get_or_insert_with(take);
        scratch.vis.reset([px0 * s, band_y0 * s, (px1 - px0) * s, (band_y1 - band_y0) * s]);
        if one_pass_gouraud {
            scratch.fit_planes(false);
            for &i in bin {
                let t = triangles.get(i);
                let mut payload = GouraudFragments { corners: ctx.gouraud_corners(t), color: &mut scratch.color };
                scratch.vis.rasterize_with(isa, t, i, &mut payload);
            }
        } else {
            for &i in bin {
                scratch.vis.rasterize_with(isa, triangles.get(i), i, &mut NoPayload);
            }
        }
        // Only the pixels some triangle's bounds touch need the full path;
        // the rest of the tile (all of it, when the bin's triangles miss
        // its samples) is background.
        let Some([dx0, dy0, dx1, dy1]) = scratch.vis.drawn_blocks() else {
            fill_background(image, band, [px0, band_y0, px1, band_y1]);
            continue;
        };
        let cover = [dx0 / s, dy0 / s, (dx1 + s - 1) / s, (dy1 + s - 1) / s];
        let [cx0, cy0, cx1, cy1] = cover;
        covered_pixels += if plain {
            shade_and_resolve_plain(isa, ctx, triangles, image, band, &scratch.vis, &scratch.color, cover)
        } else {
            scratch.fit_planes(ctx.keep_terms);
            shade_tile(isa, ctx, triangles, scratch);
            resolve_tile(isa, ctx, triangles, image, band, scratch, cover)
        };
        // The four strips of the tile around the covered rectangle.
        fill_background(image, band, [px0, band_y0, px1, cy0]);
        fill_background(image, band, [px0, cy1, px1, band_y1]);
        fill_background(image, band, [px0, cy0, cx0, cy1]);
        fill_background(image, band, [cx1, cy0, px1, cy1]);
    }
    if let Some([x0, x1]) = pending_background {
        fill_background(image, band, [x0, band_y0, x1, band_y1]);
    }
    if let (Some(scratch), Ok(mut pool)) = (scratch, pool.lock()) {
        pool.push(scratch);
    }
    // The colour went out by streaming stores: make them visible before the
    // band is reported done.
    stream::stream_fence();
    covered_pixels
}

/// Write the background (and the AOVs' empty values) to the pixels
/// `[x0, y0, x1, y1)` of the band.
fn fill_background(image: &ImageSettings, band: &mut Band<'_>, [x0, y0, x1, y1]: [i32; 4]) {
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    let band_y0 = band.row as i32 * TILE_PIXELS as i32;
    let width_px = image.width as i32;
    let alpha = if image.transparent { 0.0 } else { 1.0 };
    let rgba = encode(image.background, image.output).extend(alpha).to_array();
    let w = width_px as usize;
    let (r0, r1) = ((y0 - band_y0) as usize, (y1 - band_y0) as usize);
    // Whole rows are one run of memory: one sweep instead of one per row.
    let (runs, len, stride) =
        if x0 == 0 && x1 == width_px { (1, (r1 - r0) * w, 0) } else { (r1 - r0, (x1 - x0) as usize, w) };
    let start = r0 * w + x0 as usize;
    for k in 0..runs {
        let (a, b) = (start + k * stride, start + k * stride + len);
        stream::fill(&mut band.color[4 * a..4 * b], rgba);
        for (aov, data) in band.aovs.iter_mut() {
            let channels = aov.channels();
            data[channels * a..channels * b].fill(aov.empty());
        }
    }
}

/// Shade every visible sample of the tile into `scratch.color` (and
/// `scratch.terms`).
fn shade_tile<I: Isa>(isa: I, ctx: &ShadeContext<'_>, triangles: &SetupList, scratch: &mut TileScratch) {
    isa.run(
        #[inline(always)]
        || shade_tile_in(isa, ctx, triangles, scratch),
    )
}

#[inline(always)]
fn shade_tile_in<I: Isa>(isa: I, ctx: &ShadeContext<'_>, triangles: &SetupList, scratch: &mut TileScratch) {
    let TileScratch { vis, color, terms } = scratch;
    let interpolation = ctx.shading.interpolation;
    let [red, green, blue] = color;
    match interpolation {
        Interpolation::Phong => {
            let mut put = kernel(
                #[inline(always)]
                |block: &Block, slot: usize, t: &TermsLanes<I::F8>| {
                    let total = t.clamped_total();
                    for (plane, c) in [&mut *red, &mut *green, &mut *blue].into_iter().zip([total.x, total.y, total.z])
                    {
                        plane[slot..slot + 8].copy_from_slice(&c.to_array());
                    }
                    if ctx.keep_terms {
                        for (i, lane) in t.unpack().into_iter().enumerate() {
                            if block.ids[i] != NO_TRIANGLE {
                                terms[slot + i] = lane;
                            }
                        }
                    }
                },
            );
            // Two blocks lit at once where both show something, as in the
            // one-pass resolve.
            for_each_block_pair(
                vis,
                #[inline(always)]
                |a, b| match b {
                    Some((b, b_slot)) => {
                        let (ta, tb) = ctx.phong_pair(isa, triangles, &a.0, &b).halves();
                        put(&a.0, a.1, &ta);
                        put(&b, b_slot, &tb);
                    }
                    None => put(&a.0, a.1, &ctx.phong_block(isa, triangles, &a.0)),
                },
            );
        }
        Interpolation::Gouraud if !ctx.keep_terms => for_each_block(
            vis,
            #[inline(always)]
            |block, slot| {
                let rgb = ctx.gouraud_block(isa, triangles, &block);
                red[slot..slot + 8].copy_from_slice(&rgb.x.to_array());
                green[slot..slot + 8].copy_from_slice(&rgb.y.to_array());
                blue[slot..slot + 8].copy_from_slice(&rgb.z.to_array());
            },
        ),
        // Per sample: flat colours need no interpolation, and the terms
        // AOVs are rare enough not to need the fast path.
        _ => {
            for_each_sample(
                vis,
                triangles,
                #[inline(always)]
                |t, slot, sx, sy| {
                    let (c, ts) = ctx.interpolated_color(isa, t, sx, sy);
                    [red[slot], green[slot], blue[slot]] = c.to_array();
                    if ctx.keep_terms {
                        terms[slot] = ts;
                    }
                },
            );
        }
    }
}

/// Call `shade(block, slot)` for every [`Block`] of eight neighbouring
/// samples of a tile row that shows some triangle, `slot` being its first
/// lane's.
#[inline(always)]
fn for_each_block(vis: &VisibilityBuffer, mut shade: impl FnMut(Block, usize)) {
    let Some([x0, y0, x1, y1]) = vis.drawn_blocks() else { return };
    for sy in y0..y1 {
        for sx in (x0..x1).step_by(LANES as usize) {
            let slot = vis.slot(sx, sy);
            let block = Block { sx, sy, ids: vis.block_ids(slot) };
            if !block.is_empty() {
                shade(block, slot);
            }
        }
    }
}

/// [`for_each_block`] two at a time: `shade(first, second)` for the
/// blocks that show some triangle, paired with the next such block of the
/// same row when there is one. The one-pass resolve pairs neighbouring
/// blocks instead, writing empty ones as it goes: walking it through this
/// (as an iterator, to keep the lighting inline) measured 3-6 % slower on
/// 8-light Phong.
#[inline(always)]
fn for_each_block_pair(vis: &VisibilityBuffer, mut shade: impl FnMut((Block, usize), Option<(Block, usize)>)) {
    let mut pending: Option<(Block, usize)> = None;
    for_each_block(
        vis,
        #[inline(always)]
        |block, slot| match pending.take() {
            Some(first) if first.0.sy == block.sy => shade(first, Some((block, slot))),
            // A row's last block goes alone.
            Some(first) => {
                shade(first, None);
                pending = Some((block, slot));
            }
            None => pending = Some((block, slot)),
        },
    );
    if let Some(first) = pending {
        shade(first, None);
    }
}

/// Call `sample(triangle, slot, sx, sy)` for every covered sample of the
/// tile, in row order.
#[inline(always)]
fn for_each_sample(
    vis: &VisibilityBuffer,
    triangles: &SetupList,
    mut sample: impl FnMut(&SetupTriangle, usize, i32, i32),
) {
    let Some([x0, y0, x1, y1]) = vis.drawn_blocks() else { return };
    for sy in y0..y1 {
        for sx in x0..x1 {
            let slot = vis.slot(sx, sy);
            let t = vis.triangle[slot];
            if t != NO_TRIANGLE {
                sample(triangles.get(t), slot, sx, sy);
            }
        }
    }
}

/// The common case, one sample per pixel, an opaque image and no AOVs,
/// shaded and resolved in one pass: each block of eight pixels is shaded
/// (as [`shade_tile`] would; Phong two blocks at a time; Gouraud colours
/// are read from `gouraud`, blended as the rasterizer kept each sample),
/// encoded, and written with the background in its empty lanes, straight
/// into the frame.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn shade_and_resolve_plain<I: Isa>(
    isa: I,
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    image: &ImageSettings,
    band: &mut Band<'_>,
    vis: &VisibilityBuffer,
    gouraud: &[Vec<f32>; 3],
    cover: [i32; 4],
) -> usize {
    isa.run(
        #[inline(always)]
        || shade_and_resolve_plain_in(isa, ctx, triangles, image, band, vis, gouraud, cover),
    )
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn shade_and_resolve_plain_in<I: Isa>(
    isa: I,
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    image: &ImageSettings,
    band: &mut Band<'_>,
    vis: &VisibilityBuffer,
    gouraud: &[Vec<f32>; 3],
    [px0, py0, px1, py1]: [i32; 4],
) -> usize {
    let band_y0 = band.row as i32 * TILE_PIXELS as i32;
    let width_px = image.width as i32;
    let background = encode(image.background, image.output).to_array().map(I::F8::splat);
    let one = I::F8::splat(1.0);
    let mut covered_pixels = 0;
    // Encode and store the shaded lanes of `block` (`rgb` unclamped for
    // Gouraud and flat, clamped for Phong: encoding clamps again, which
    // changes nothing), the background in its empty ones.
    let mut store = kernel(
        #[inline(always)]
        |color: &mut [f32], block: &Block, rgb: [I::F8; 3]| {
            let count = (px1 - block.sx).min(LANES) as usize;
            let covered = block.covered::<I>();
            covered_pixels += (covered.move_mask() as u32 & ((1 << count) - 1)).count_ones() as usize;
            let channel = kernel(
                #[inline(always)]
                |k: usize| covered.blend(encode_channel(rgb[k], image.output), background[k]),
            );
            let out: [I::F8; 3] = [channel(0), channel(1), channel(2)];
            let pixel = ((block.sy - band_y0) * width_px + block.sx) as usize;
            I::store_lanes(&mut color[4 * pixel..], [out[0], out[1], out[2], one], count);
        },
    );
    let fill = kernel(
        #[inline(always)]
        |color: &mut [f32], block: &Block| {
            let count = (px1 - block.sx).min(LANES) as usize;
            let pixel = ((block.sy - band_y0) * width_px + block.sx) as usize;
            I::store_lanes(&mut color[4 * pixel..], [background[0], background[1], background[2], one], count);
        },
    );
    let block_at = |px: i32, py: i32| {
        let ids = if px < px1 { vis.block_ids(vis.slot(px, py)) } else { [NO_TRIANGLE; 8] };
        Block { sx: px, sy: py, ids }
    };
    let interpolation = ctx.shading.interpolation;
    // Phong steps two blocks at a time, the others one.
    let step = if interpolation == Interpolation::Phong { 2 * LANES } else { LANES };
    for py in py0..py1 {
        for px in (px0..px1).step_by(step as usize) {
            let block = block_at(px, py);
            match interpolation {
                Interpolation::Phong => {
                    let next = block_at(px + LANES, py);
                    let shaded = kernel(
                        #[inline(always)]
                        |b: &Block| ctx.phong_block(isa, triangles, b).clamped_total(),
                    );
                    let (a, b) = match (block.is_empty(), next.is_empty()) {
                        (false, false) => ctx.phong_pair(isa, triangles, &block, &next).clamped_total().halves(),
                        (false, true) => (shaded(&block), V3::splat(Vec3::ZERO)),
                        (true, false) => (V3::splat(Vec3::ZERO), shaded(&next)),
                        (true, true) => (V3::splat(Vec3::ZERO), V3::splat(Vec3::ZERO)),
                    };
                    // Each block once, not through an array of the two
                    // (whose copies on the stack were stored and reloaded
                    // in overlapping pieces: a stalled load per block).
                    let mut put = kernel(
                        #[inline(always)]
                        |block: &Block, c: &V3<I::F8>| {
                            if block.sx >= px1 {
                            } else if block.is_empty() {
                                fill(band.color, block);
                            } else {
                                store(band.color, block, [c.x, c.y, c.z]);
                            }
                        },
                    );
                    put(&block, &a);
                    put(&next, &b);
                }
                _ if block.is_empty() => fill(band.color, &block),
                // Blended as the triangles were rasterized.
                Interpolation::Gouraud => {
                    let slot = vis.slot(px, py);
                    let plane = |k: usize| &gouraud[k][slot..slot + 8];
                    let c = [I::F8::from_slice(plane(0)), I::F8::from_slice(plane(1)), I::F8::from_slice(plane(2))];
                    store(band.color, &block, c);
                }
                Interpolation::Flat => {
                    let mut rgb = [[0.0f32; 8]; 3];
                    for (i, &t) in block.ids.iter().enumerate() {
                        if t != NO_TRIANGLE {
                            let c = ctx.interpolated_color(isa, triangles.get(t), px + i as i32, py).0;
                            [rgb[0][i], rgb[1][i], rgb[2][i]] = c.to_array();
                        }
                    }
                    store(band.color, &block, [I::F8::from(rgb[0]), I::F8::from(rgb[1]), I::F8::from(rgb[2])]);
                }
            }
        }
    }
    covered_pixels
}

/// Box-filter, encode and write the pixels `[px0, py0, px1, py1)` of a shaded tile.
fn resolve_tile<I: Isa>(
    isa: I,
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    image: &ImageSettings,
    band: &mut Band<'_>,
    scratch: &TileScratch,
    cover: [i32; 4],
) -> usize {
    isa.run(
        #[inline(always)]
        || resolve_tile_in(ctx, triangles, image, band, scratch, cover),
    )
}

#[inline(always)]
fn resolve_tile_in(
    ctx: &ShadeContext<'_>,
    triangles: &SetupList,
    image: &ImageSettings,
    band: &mut Band<'_>,
    scratch: &TileScratch,
    [px0, py0, px1, py1]: [i32; 4],
) -> usize {
    let band_y0 = band.row as i32 * TILE_PIXELS as i32;
    let s = image.samples as i32;
    let vis = &scratch.vis;
    let width_px = image.width as i32;
    let samples_per_pixel = (s * s) as f32;
    let want_surface =
        band.aovs.iter().any(|(a, _)| matches!(a, Aov::Depth | Aov::Normal | Aov::ObjectId | Aov::Shadow));
    let want_opacity = image.transparent || band.aovs.iter().any(|(a, _)| *a == Aov::Alpha);
    let mut covered_pixels = 0;
    for py in py0..py1 {
        for px in px0..px1 {
            let mut covered = 0u32;
            let mut color_sum = Vec3::ZERO;
            let mut opacity_sum = 0.0f32;
            let mut terms_sum = Terms::default();
            // The nearest covered sample: (depth, slot, triangle, sx, sy).
            let mut nearest: Option<(f32, u32, i32, i32)> = None;
            for j in 0..s {
                let sy = py * s + j;
                for i in 0..s {
                    let sx = px * s + i;
                    let slot = vis.slot(sx, sy);
                    let t = vis.triangle[slot];
                    if t == NO_TRIANGLE {
                        continue;
                    }
                    covered += 1;
                    color_sum += scratch.color_at(slot);
                    if want_opacity {
                        opacity_sum += ctx.opacity(triangles.get(t));
                    }
                    if ctx.keep_terms {
                        terms_sum = terms_sum.add(&scratch.terms[slot]);
                    }
                    let z = vis.depth[slot];
                    if want_surface && nearest.is_none_or(|(nz, ..)| z < nz) {
                        nearest = Some((z, t, sx, sy));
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
            let rgb = encode(rgb, image.output);
            let pixel = ((py - band_y0) * width_px + px) as usize;
            stream::store(&mut band.color[4 * pixel..], [rgb.x, rgb.y, rgb.z, alpha]);
            if band.aovs.is_empty() {
                continue;
            }
            let terms = terms_sum.scale(1.0 / samples_per_pixel);
            let surface = nearest.map(|(_, t, sx, sy)| ctx.surface(triangles.get(t), sx, sy));
            for (aov, data) in band.aovs.iter_mut() {
                match aov {
                    Aov::Depth => data[pixel] = surface.map_or(f32::INFINITY, |f| f.depth),
                    Aov::Alpha => data[pixel] = opacity_sum / samples_per_pixel,
                    Aov::ObjectId => data[pixel] = surface.map_or(-1.0, |f| f.object as f32),
                    Aov::Normal => put3(data, pixel, surface.map_or(Vec3::ZERO, |f| f.normal)),
                    Aov::Emission => put3(data, pixel, terms.emission),
                    Aov::Ambient => put3(data, pixel, terms.ambient),
                    Aov::Diffuse => put3(data, pixel, terms.diffuse),
                    Aov::Specular => put3(data, pixel, terms.specular),
                    Aov::Shadow => data[pixel] = surface.map_or(1.0, |f| ctx.lights.mean_visibility(f.position)),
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
