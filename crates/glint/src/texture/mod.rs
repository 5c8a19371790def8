//! Textures: decoding, the mip chain, sampling, and the per-scene table that
//! materials refer to.
//!
//! Design rule: a texture is decoded once into linear light (sRGB images
//! through [`decode::srgb_to_linear_table`], the exact sRGB formula; PNG
//! `gAMA`/`cHRM` chunks ignored, as glTF says) and stored as `[f32; 4]` RGBA
//! per texel, row 0 the image's *bottom* row (OpenGL's convention: `t = 0`
//! at the bottom), so that sampling is index arithmetic and a blend, never a
//! decode. Sampling follows OpenGL 4.6 section 8.14 exactly where OpenGL
//! defines it (texel coordinates `u = s w - 1/2`, wrap modes on integer
//! texel indices, `lambda = log2 rho` with `rho` the larger of the two
//! screen-space derivative vectors' lengths in texels, levels `floor(lambda)`
//! and the next one blended by `frac(lambda)`), and says what it chose
//! where OpenGL leaves a choice (the mip filter, anisotropy). The sampler is
//! written once, generically over [`Lanes`](crate::wide::Lanes)
//! ([`sample::sample`]), so the scalar and the eight-lane sampler give the
//! same bits; per-lane work is only the texel gather.
//!
//! A material refers to a texture by a small [`TextureId`] into the scene's
//! [`TextureTable`] (so [`Material`](crate::Material) stays `Copy` and
//! cheap); the table's [`TextureCache`] keys decoded images on their
//! canonical path and colour space, so a texture shared by several
//! materials is read and decoded once.

pub mod decode;
pub mod mip;
pub mod sample;

use std::collections::HashMap;
use std::num::NonZeroU32;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat2, Vec2};

use crate::error::{Error, Result};

/// How an image's 8- or 16-bit values become linear values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ColorSpace {
    /// sRGB-encoded colour (alpha stays linear, as `GL_SRGB8_ALPHA8`).
    #[default]
    Srgb,
    /// Values taken as they are (`value / 255`, `value / 65535`).
    Linear,
}

/// The texture filter (OpenGL's minification filter; magnification is
/// `GL_NEAREST` for [`Filter::Nearest`] and `GL_LINEAR` otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Filter {
    /// `GL_NEAREST`: the texel containing the point, level 0.
    Nearest,
    /// `GL_LINEAR`: the 2x2 texels around the point, blended, level 0.
    Bilinear,
    /// `GL_LINEAR_MIPMAP_LINEAR`: bilinear in the two levels around
    /// `lambda`, blended by its fraction.
    #[default]
    Trilinear,
}

/// What a texture coordinate outside [0, 1] reads (per axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrap {
    /// `GL_REPEAT`.
    #[default]
    Repeat,
    /// `GL_CLAMP_TO_EDGE`.
    ClampToEdge,
    /// `GL_MIRRORED_REPEAT`.
    MirroredRepeat,
}

/// The most samples an anisotropic lookup takes.
pub const MAX_ANISOTROPY: u32 = 16;

/// How a texture is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sampler {
    /// The filter.
    pub filter: Filter,
    /// Wrap mode of `s` (horizontal).
    pub wrap_s: Wrap,
    /// Wrap mode of `t` (vertical).
    pub wrap_t: Wrap,
    /// The most trilinear samples along the footprint's major axis
    /// (`GL_TEXTURE_MAX_ANISOTROPY`), 1 (off) to [`MAX_ANISOTROPY`]; used
    /// with [`Filter::Trilinear`] only.
    pub anisotropy: u32,
}

impl Default for Sampler {
    /// Trilinear, repeat on both axes, no anisotropy.
    fn default() -> Self {
        Sampler { filter: Filter::Trilinear, wrap_s: Wrap::Repeat, wrap_t: Wrap::Repeat, anisotropy: 1 }
    }
}

impl Sampler {
    /// Check the anisotropy's range.
    pub fn validate(&self) -> Result<()> {
        Sampler::validate_anisotropy(self.anisotropy)
    }

    /// `anisotropy` must be in 1..=[`MAX_ANISOTROPY`].
    pub fn validate_anisotropy(anisotropy: u32) -> Result<()> {
        if (1..=MAX_ANISOTROPY).contains(&anisotropy) {
            Ok(())
        } else {
            Err(Error::field("anisotropy", format!("must be in 1..={MAX_ANISOTROPY}, got {anisotropy}")))
        }
    }
}

/// One level of a mip chain: linear RGBA, row 0 at the bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// Width in texels, >= 1.
    pub width: u32,
    /// Height in texels, >= 1.
    pub height: u32,
    /// `width * height` texels, row by row from the bottom row up.
    pub texels: Vec<[f32; 4]>,
}

impl Level {
    /// The texel in column `i`, row `j` (from the bottom), both in range.
    #[inline(always)]
    pub fn texel(&self, i: u32, j: u32) -> [f32; 4] {
        self.texels[(j as usize) * (self.width as usize) + i as usize]
    }
}

/// A decoded texture: its full mip chain (level 0 the image itself).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Level 0 first, down to 1x1 ([`mip::chain`]).
    pub levels: Vec<Level>,
    /// Whether the image had an alpha channel (else alpha is 1).
    pub has_alpha: bool,
}

impl Texture {
    /// A texture of `width x height` linear texels given row by row from the
    /// *bottom* row up, with its mip chain.
    pub fn from_linear(width: u32, height: u32, texels: Vec<[f32; 4]>, has_alpha: bool) -> Result<Texture> {
        if width == 0 || height == 0 || texels.len() != (width as usize) * (height as usize) {
            return Err(Error::field("texels", format!("need {width} x {height} texels, got {}", texels.len())));
        }
        Ok(Texture { levels: mip::chain(Level { width, height, texels }), has_alpha })
    }

    /// Level 0's width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.levels[0].width, self.levels[0].height)
    }
}

/// An affine texture coordinate transform, in glint's `(s, t)` (OpenGL's:
/// `t = 0` at the image's bottom row): `(s, t)' = linear (s, t) + offset`.
///
/// The two front ends that give one: MTL's `-s` and `-o` ([`UvTransform::scale_offset`])
/// and glTF's `KHR_texture_transform` ([`UvTransform::gltf`]), which is
/// defined in glTF's own `(u, v)` with `v` down and is carried over here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvTransform {
    /// The linear part, column-major: `s' = linear.x_axis.x s + linear.y_axis.x t + offset.x`.
    pub linear: Mat2,
    /// Added after the linear part.
    pub offset: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        UvTransform { linear: Mat2::IDENTITY, offset: Vec2::ZERO }
    }
}

impl UvTransform {
    /// `(s, t) * scale + offset`, per axis (MTL `-s u v`, `-o u v`).
    pub fn scale_offset(scale: Vec2, offset: Vec2) -> Self {
        UvTransform { linear: Mat2::from_diagonal(scale), offset }
    }

    /// `KHR_texture_transform`'s `offset`, `rotation` (radians) and `scale`,
    /// in glint's `(s, t) = (u, 1 - v)`.
    ///
    /// The extension's transform is `uv' = T R S uv` in glTF's `(u, v)` (v
    /// down), with `R` the matrix the sample viewer and Blender use, rows
    /// `[cos r, sin r]` and `[-sin r, cos r]`: the transpose of the GLSL
    /// listing in the extension's README, which is the standard
    /// counter-clockwise matrix of a y-up space (KhronosGroup/glTF#1563).
    /// With `F(s, t) = (s, 1 - t)` the flip between the two spaces,
    /// `(s, t)' = F(T R S F(s, t))`: the linear part `D R S D` (`D =
    /// diag(1, -1)`) and the offset `D R S (0, 1) + D T + (0, 1)`, computed
    /// in f64 and rounded once.
    pub fn gltf(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Self {
        let (sin, cos) = (rotation as f64).sin_cos();
        let (sx, sy) = (scale[0] as f64, scale[1] as f64);
        let (ox, oy) = (offset[0] as f64, offset[1] as f64);
        // D R S D, row by row.
        let (a, b, c, d) = (cos * sx, -sin * sy, sin * sx, cos * sy);
        UvTransform {
            linear: Mat2::from_cols(Vec2::new(a as f32, c as f32), Vec2::new(b as f32, d as f32)),
            offset: Vec2::new((sin * sy + ox) as f32, (1.0 - cos * sy - oy) as f32),
        }
    }

    /// Whether the transform scales each axis by itself (no rotation or
    /// shear), as every MTL transform does.
    pub fn is_axis_aligned(&self) -> bool {
        self.linear.x_axis.y == 0.0 && self.linear.y_axis.x == 0.0
    }

    /// The transformed coordinates of `st` (f32, for tests and the scalar
    /// front ends; the sampler applies the same arithmetic lane-wise).
    pub fn apply(&self, st: Vec2) -> Vec2 {
        self.linear * st + self.offset
    }
}

/// One texture as a material uses it: the image, how it is read, and the
/// coordinate transform.
#[derive(Debug, Clone)]
pub struct TextureMap {
    /// The decoded image (shared with every map of the same file).
    pub texture: Arc<Texture>,
    /// The file it came from, for messages and `glint info` (empty for an
    /// image made in code).
    pub path: PathBuf,
    /// How it is read.
    pub sampler: Sampler,
    /// The coordinate transform.
    pub transform: UvTransform,
    /// The map's one number: a bump map's height multiplier (MTL `-bm`), a
    /// normal map's `scale` and an occlusion map's `strength` (glTF); 1
    /// otherwise.
    pub bump_multiplier: f32,
}

impl TextureMap {
    /// A map of `texture` with the default sampler and no transform.
    pub fn new(texture: Arc<Texture>) -> Self {
        TextureMap {
            texture,
            path: PathBuf::new(),
            sampler: Sampler::default(),
            transform: UvTransform::default(),
            bump_multiplier: 1.0,
        }
    }
}

/// A small index into a scene's [`TextureTable`] (`Option<TextureId>` is
/// four bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TextureId(NonZeroU32);

impl TextureId {
    /// Its index in the table.
    pub fn index(self) -> usize {
        self.0.get() as usize - 1
    }
}

/// The textures of a material, one optional slot per coefficient; each map
/// multiplies its coefficient (MTL's and glTF's definition).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MaterialMaps {
    /// `map_Kd`: multiplies `k_d` (RGB) and the opacity (its alpha).
    pub diffuse: Option<TextureId>,
    /// `map_Ka`: multiplies `k_a`.
    pub ambient: Option<TextureId>,
    /// `map_Ks`: multiplies `k_s`.
    pub specular: Option<TextureId>,
    /// `map_Ke`: multiplies `k_e`.
    pub emission: Option<TextureId>,
    /// `map_Ns`: multiplies the shininess (red channel, linear).
    pub shininess: Option<TextureId>,
    /// `map_d`: multiplies the opacity (alpha where the image has it, else
    /// red; linear).
    pub opacity: Option<TextureId>,
    /// `norm`: a tangent-space normal map (linear).
    pub normal: Option<TextureId>,
    /// `bump` / `map_Bump`: a height map (linear, red channel).
    pub bump: Option<TextureId>,
    /// glTF's `metallicRoughnessTexture` (linear): blue multiplies the
    /// metallic factor, green the roughness factor, of a metallic-roughness
    /// material ([`crate::material::MetalRough`]; ignored on others).
    pub metallic_roughness: Option<TextureId>,
    /// glTF's `occlusionTexture` (linear, red channel): `1 + strength (occ -
    /// 1)` multiplies `k_a` (the ambient term, glint's only indirect light).
    pub occlusion: Option<TextureId>,
}

/// The kinds of slot in [`MaterialMaps`], with their MTL statement names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapSlot {
    /// `map_Kd`.
    Diffuse,
    /// `map_Ka`.
    Ambient,
    /// `map_Ks`.
    Specular,
    /// `map_Ke`.
    Emission,
    /// `map_Ns`.
    Shininess,
    /// `map_d`.
    Opacity,
    /// `norm`.
    Normal,
    /// `bump`, `map_Bump`.
    Bump,
    /// glTF's `metallicRoughnessTexture`.
    MetallicRoughness,
    /// glTF's `occlusionTexture`.
    Occlusion,
}

impl MapSlot {
    /// Every slot, in [`MaterialMaps`] order.
    pub const ALL: [MapSlot; 10] = [
        MapSlot::Diffuse,
        MapSlot::Ambient,
        MapSlot::Specular,
        MapSlot::Emission,
        MapSlot::Shininess,
        MapSlot::Opacity,
        MapSlot::Normal,
        MapSlot::Bump,
        MapSlot::MetallicRoughness,
        MapSlot::Occlusion,
    ];

    /// The colour maps are sRGB-encoded images (as Blender and three.js
    /// read MTL files); the others are linear data.
    pub const fn color_space(self) -> ColorSpace {
        match self {
            MapSlot::Diffuse | MapSlot::Ambient | MapSlot::Specular | MapSlot::Emission => ColorSpace::Srgb,
            _ => ColorSpace::Linear,
        }
    }

    /// The MTL statement (glTF's texture name for the slots MTL lacks).
    pub const fn mtl_name(self) -> &'static str {
        match self {
            MapSlot::Diffuse => "map_Kd",
            MapSlot::Ambient => "map_Ka",
            MapSlot::Specular => "map_Ks",
            MapSlot::Emission => "map_Ke",
            MapSlot::Shininess => "map_Ns",
            MapSlot::Opacity => "map_d",
            MapSlot::Normal => "norm",
            MapSlot::Bump => "bump",
            MapSlot::MetallicRoughness => "metallicRoughnessTexture",
            MapSlot::Occlusion => "occlusionTexture",
        }
    }

    /// The scene file's key on `[materials.X]`.
    pub const fn key(self) -> &'static str {
        match self {
            MapSlot::Diffuse => "map_diffuse",
            MapSlot::Ambient => "map_ambient",
            MapSlot::Specular => "map_specular",
            MapSlot::Emission => "map_emission",
            MapSlot::Shininess => "map_shininess",
            MapSlot::Opacity => "map_opacity",
            MapSlot::Normal => "map_normal",
            MapSlot::Bump => "map_bump",
            MapSlot::MetallicRoughness => "map_metallic_roughness",
            MapSlot::Occlusion => "map_occlusion",
        }
    }
}

impl MaterialMaps {
    /// No texture in any slot.
    pub const NONE: MaterialMaps = MaterialMaps {
        diffuse: None,
        ambient: None,
        specular: None,
        emission: None,
        shininess: None,
        opacity: None,
        normal: None,
        bump: None,
        metallic_roughness: None,
        occlusion: None,
    };

    /// The slot's texture.
    pub fn get(&self, slot: MapSlot) -> Option<TextureId> {
        match slot {
            MapSlot::Diffuse => self.diffuse,
            MapSlot::Ambient => self.ambient,
            MapSlot::Specular => self.specular,
            MapSlot::Emission => self.emission,
            MapSlot::Shininess => self.shininess,
            MapSlot::Opacity => self.opacity,
            MapSlot::Normal => self.normal,
            MapSlot::Bump => self.bump,
            MapSlot::MetallicRoughness => self.metallic_roughness,
            MapSlot::Occlusion => self.occlusion,
        }
    }

    /// Set the slot's texture.
    pub fn set(&mut self, slot: MapSlot, id: Option<TextureId>) {
        let field = match slot {
            MapSlot::Diffuse => &mut self.diffuse,
            MapSlot::Ambient => &mut self.ambient,
            MapSlot::Specular => &mut self.specular,
            MapSlot::Emission => &mut self.emission,
            MapSlot::Shininess => &mut self.shininess,
            MapSlot::Opacity => &mut self.opacity,
            MapSlot::Normal => &mut self.normal,
            MapSlot::Bump => &mut self.bump,
            MapSlot::MetallicRoughness => &mut self.metallic_roughness,
            MapSlot::Occlusion => &mut self.occlusion,
        };
        *field = id;
    }

    /// Whether any slot holds a texture.
    pub fn any(&self) -> bool {
        MapSlot::ALL.iter().any(|&slot| self.get(slot).is_some())
    }
}

/// Decoded images by canonical path and colour space: each file is read and
/// decoded once however many maps use it.
#[derive(Debug, Clone, Default)]
pub struct TextureCache {
    decoded: HashMap<(PathBuf, ColorSpace), Arc<Texture>>,
    reads: usize,
}

impl TextureCache {
    /// The texture of `path` decoded in `space`, from the cache or read now.
    /// A missing or undecodable file is one line naming it.
    pub fn load(&mut self, path: &Path, space: ColorSpace) -> Result<Arc<Texture>> {
        let canonical = std::fs::canonicalize(path).map_err(|err| Error::io(path, &err))?;
        self.cached(canonical, space, || decode::read(path, space))
    }

    /// The texture under `key` in `space`, or `decode`d now and kept.
    fn cached(
        &mut self,
        key: PathBuf,
        space: ColorSpace,
        decode: impl FnOnce() -> Result<Texture>,
    ) -> Result<Arc<Texture>> {
        if let Some(texture) = self.decoded.get(&(key.clone(), space)) {
            return Ok(texture.clone());
        }
        let texture = Arc::new(decode()?);
        self.reads += 1;
        self.decoded.insert((key, space), texture.clone());
        Ok(texture)
    }

    /// The texture of an image held inside a file (a glTF buffer view or
    /// data URI) decoded in `space`, from the cache or decoded now. `name`
    /// says where it is (`model.glb#images[0]`) and keys the cache.
    pub fn load_embedded(&mut self, name: &Path, bytes: &[u8], space: ColorSpace) -> Result<Arc<Texture>> {
        self.cached(name.to_path_buf(), space, || {
            decode::decode(bytes, space).map_err(|message| Error::Io { path: name.to_path_buf(), message })
        })
    }

    /// How many files were read and decoded so far.
    pub fn reads(&self) -> usize {
        self.reads
    }
}

/// A scene's texture maps; materials hold [`TextureId`]s into it.
#[derive(Debug, Clone, Default)]
pub struct TextureTable {
    maps: Vec<TextureMap>,
    /// The decoded images behind the maps.
    pub cache: TextureCache,
}

impl TextureTable {
    /// Add a map; its id.
    pub fn add(&mut self, map: TextureMap) -> Result<TextureId> {
        map.sampler.validate()?;
        let index = u32::try_from(self.maps.len() + 1)
            .ok()
            .and_then(NonZeroU32::new)
            .ok_or_else(|| Error::limit("textures", "too many texture maps"))?;
        self.maps.push(map);
        Ok(TextureId(index))
    }

    /// Read (or take from the cache) the image at `path` in `space` and add
    /// a map of it.
    pub fn load(
        &mut self,
        path: &Path,
        space: ColorSpace,
        sampler: Sampler,
        transform: UvTransform,
    ) -> Result<TextureId> {
        let texture = self.cache.load(path, space)?;
        self.add(TextureMap { texture, path: path.to_path_buf(), sampler, transform, bump_multiplier: 1.0 })
    }

    /// The map of `id` (an id of this table).
    pub fn get(&self, id: TextureId) -> &TextureMap {
        &self.maps[id.index()]
    }

    /// The map of `id`, to change its sampler or transform.
    pub fn get_mut(&mut self, id: TextureId) -> &mut TextureMap {
        &mut self.maps[id.index()]
    }

    /// Every map, in id order.
    pub fn maps(&self) -> &[TextureMap] {
        &self.maps
    }

    /// Whether `id` is an id of this table.
    pub fn contains(&self, id: TextureId) -> bool {
        id.index() < self.maps.len()
    }

    /// The bytes the decoded images hold (each shared image once).
    pub fn bytes(&self) -> usize {
        self.cache
            .decoded
            .values()
            .map(|t| t.levels.iter().map(|l| l.texels.len() * std::mem::size_of::<[f32; 4]>()).sum::<usize>())
            .sum()
    }
}

/// A texture map a mesh file names, not yet read: what [`TextureTable::resolve`]
/// loads when the mesh's materials join a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFile {
    /// Which coefficient it multiplies.
    pub slot: MapSlot,
    /// The image file (resolved against the material file's folder), or
    /// where in its file an embedded image is (`model.glb#images[0]`).
    pub path: PathBuf,
    /// An image held in the mesh file itself (a glTF buffer view or data
    /// URI): its encoded bytes, read instead of `path`.
    pub embedded: Option<Arc<Vec<u8>>>,
    /// The sampler (MTL: trilinear; `-clamp on` clamps both axes).
    pub sampler: Sampler,
    /// The coordinate transform (MTL `-s`, `-o`).
    pub transform: UvTransform,
    /// MTL `-bm`.
    pub bump_multiplier: f32,
    /// The material file and line that named it, for messages.
    pub source: (PathBuf, usize),
}

impl TextureTable {
    /// Load the maps a mesh file's material names (each file once, through
    /// the cache) and return the material with its slots set. A missing or
    /// undecodable image is one line naming the image, the material and the
    /// statement that named it.
    pub fn resolve(&mut self, named: &crate::mesh::NamedMaterial) -> Result<crate::Material> {
        let mut material = named.material;
        for map in &named.maps {
            let texture = match &map.embedded {
                Some(bytes) => self.cache.load_embedded(&map.path, bytes, map.slot.color_space()),
                None => self.cache.load(&map.path, map.slot.color_space()),
            };
            let texture = texture.map_err(|err| {
                let (file, line) = &map.source;
                let reason = match err {
                    Error::NotFound { .. } => "no such file".to_owned(),
                    Error::Io { message, .. } => message,
                    other => other.to_string(),
                };
                let message =
                    format!("material `{}`: {} {}: {reason}", named.name, map.slot.mtl_name(), map.path.display());
                // Line 0: a file without lines to name (glTF's JSON).
                match *line {
                    0 => Error::Io { path: file.clone(), message },
                    line => Error::Syntax { path: file.clone(), line, message },
                }
            })?;
            let id = self.add(TextureMap {
                texture,
                path: map.path.clone(),
                sampler: map.sampler,
                transform: map.transform,
                bump_multiplier: map.bump_multiplier,
            })?;
            material.maps.set(map.slot, Some(id));
        }
        Ok(material)
    }
}

#[cfg(test)]
mod tests;
