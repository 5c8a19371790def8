//! Scenes: what to render. The in-memory [`Scene`] here; the TOML/JSON file
//! format in [`file`](mod@file); the scene of a bare mesh file in [`model`].

pub mod file;
pub mod model;
pub mod write;

use std::path::Path;
use std::sync::Arc;

use glam::{DMat4, Mat3, Mat4, Vec3, Vec4};

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::light::Light;
use crate::material::{Brdf, Material};
use crate::mesh::Mesh;

pub use file::{load, load_within, parse_json, parse_toml, SceneFile, DEMO_TOML, MAX_SHAPE_TRIANGLES};
pub use model::{is_model_file, load_model, ModelScene};
pub use write::{save, to_document, to_json, to_toml, MeshSource};

/// How the final colour is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputEncoding {
    /// Clamp to [0, 1] and write as computed (OpenGL without sRGB framebuffers).
    #[default]
    None,
    /// Clamp, then apply the sRGB transfer function.
    Srgb,
}

/// The picture to make.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels, 1..=16384.
    pub width: u32,
    /// Height in pixels, 1..=16384.
    pub height: u32,
    /// Colour where no surface is visible.
    pub background: Vec3,
    /// Supersamples per axis: 1, 2 or 4 (box filtered).
    pub samples: u32,
    /// Encoding of the colour output.
    pub output: OutputEncoding,
    /// When true the colour output's alpha is the coverage and the background
    /// is transparent; when false the image is opaque over `background`.
    pub transparent: bool,
    /// Silhouette and crease lines drawn over the resolved picture, or none
    /// ([`crate::pipeline::outline`]).
    pub outline: Option<Outline>,
}

/// The outline image pass (`[image] outline = { width = 1, color = [0, 0,
/// 0] }`): lines `width` pixels wide along the depth and normal
/// discontinuities of the picture, drawn on the nearer surface in `color`
/// (linear RGB, encoded like the background). The rule is
/// [`crate::pipeline::outline`]'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// Line width in pixels, 1..=[`MAX_OUTLINE_WIDTH`].
    pub width: u32,
    /// Line colour, linear RGB, each component finite and >= 0.
    pub color: Vec3,
}

/// The widest outline, in pixels.
pub const MAX_OUTLINE_WIDTH: u32 = 32;

impl Default for Outline {
    fn default() -> Self {
        Outline { width: 1, color: Vec3::ZERO }
    }
}

impl Outline {
    /// Check every value; errors name the field relative to the outline
    /// (`width`).
    pub fn validate(&self) -> Result<()> {
        Outline::validate_width(i64::from(self.width))?;
        Outline::validate_color(self.color)
    }

    /// The rule for `width`: 1..=[`MAX_OUTLINE_WIDTH`] pixels.
    pub fn validate_width(width: i64) -> Result<()> {
        if (1..=i64::from(MAX_OUTLINE_WIDTH)).contains(&width) {
            Ok(())
        } else {
            Err(Error::field("width", format!("must be in 1..={MAX_OUTLINE_WIDTH} pixels, got {width}")))
        }
    }

    /// The rule for `color`: finite components >= 0.
    pub fn validate_color(color: Vec3) -> Result<()> {
        if color.is_finite() && color.min_element() >= 0.0 {
            Ok(())
        } else {
            Err(Error::field("color", format!("must be finite and >= 0, got {color}")))
        }
    }
}

/// The largest image width and height, in pixels.
pub const MAX_IMAGE_SIZE: u32 = 16384;

/// The allowed supersampling factors per axis.
pub const IMAGE_SAMPLES: [u32; 3] = [1, 2, 4];

impl ImageSettings {
    /// Check every value. Errors name the field relative to the image
    /// (`width`); callers prefix it (`image`).
    pub fn validate(&self) -> Result<()> {
        ImageSettings::validate_size("width", self.width)?;
        ImageSettings::validate_size("height", self.height)?;
        ImageSettings::validate_samples(self.samples)?;
        if !self.background.is_finite() {
            return Err(Error::field("background", "must be finite"));
        }
        if let Some(outline) = &self.outline {
            outline.validate().map_err(|err| err.under("outline"))?;
        }
        Ok(())
    }
}

impl ImageSettings {
    /// The rule for a width or height (`name`): 1..=[`MAX_IMAGE_SIZE`].
    pub fn validate_size(name: &str, pixels: u32) -> Result<()> {
        if (1..=MAX_IMAGE_SIZE).contains(&pixels) {
            Ok(())
        } else {
            Err(Error::field(name, format!("must be in 1..={MAX_IMAGE_SIZE}, got {pixels}")))
        }
    }

    /// The rule for `samples`: one of [`IMAGE_SAMPLES`] per axis.
    pub fn validate_samples(samples: u32) -> Result<()> {
        if IMAGE_SAMPLES.contains(&samples) {
            Ok(())
        } else {
            Err(Error::field("samples", format!("must be 1, 2 or 4 (samples per axis), got {samples}")))
        }
    }
}

impl Default for ImageSettings {
    fn default() -> Self {
        ImageSettings {
            width: 800,
            height: 600,
            background: Vec3::ZERO,
            samples: 1,
            output: OutputEncoding::None,
            transparent: false,
            outline: None,
        }
    }
}

/// Where the illumination equation is evaluated: per face, per vertex or per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Faceted: one face normal per triangle, lit once at its centroid.
    Flat,
    /// Light the vertices, clamp, interpolate the colours.
    Gouraud,
    /// Interpolate normals and positions, renormalize, light every sample.
    #[default]
    Phong,
}

/// Which triangles to discard by their winding on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cull {
    /// Discard triangles seen from behind (clockwise on screen).
    #[default]
    Back,
    /// Discard triangles seen from the front.
    Front,
    /// Keep all.
    None,
}

/// How surfaces are lit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShadingSettings {
    /// The BRDF of materials that name none ([`Material::brdf`] is `None`).
    pub model: Brdf,
    /// Flat, Gouraud or Phong interpolation.
    pub interpolation: Interpolation,
    /// `V` from the point to the eye (true) or the infinite viewer (false).
    pub local_viewer: bool,
    /// Light back faces with the reversed normal.
    pub two_sided: bool,
    /// Face culling.
    pub cull: Cull,
}

impl Default for ShadingSettings {
    fn default() -> Self {
        ShadingSettings {
            model: Brdf::BlinnPhong,
            interpolation: Interpolation::Phong,
            local_viewer: true,
            two_sided: false,
            cull: Cull::Back,
        }
    }
}

/// A mesh placed in the world with its materials.
#[derive(Debug, Clone)]
pub struct Object {
    /// A name for messages and `glint info` (the mesh path or shape name).
    pub name: String,
    /// The geometry, in object space; shared between objects and views.
    pub mesh: Arc<Mesh>,
    /// Material slots: `mesh.triangle_materials` indexes into these; at least
    /// one entry.
    pub materials: Vec<Material>,
    /// The affine object-to-world transform.
    pub world_from_object: Mat4,
    /// What `mesh` came from (a file, a built-in shape, code), so that the
    /// scene can be written back as a scene file ([`save`]). It must describe
    /// `mesh`: whoever replaces the mesh sets it too.
    pub source: MeshSource,
    /// The world-space tangent of the anisotropic models (Cook-Torrance and
    /// Ward with `ax != ay`), projected onto the surface at every sample:
    /// `t' = normalize(t - (t.n) n)`. `None`: each triangle's `dp/du` where
    /// the mesh has texture coordinates (as Mitsuba and pbrt take it), else
    /// `+x` ([`crate::pipeline::vertex::WorldGeometry::tangents`]).
    pub tangent: Option<Vec3>,
}

impl Object {
    /// An object with a single material.
    pub fn new(name: impl Into<String>, mesh: Arc<Mesh>, material: Material, world_from_object: Mat4) -> Self {
        Object {
            name: name.into(),
            mesh,
            materials: vec![material],
            world_from_object,
            source: MeshSource::Code,
            tangent: None,
        }
    }

    /// Check the materials and the transform (not the mesh: see
    /// [`Mesh::validate`]). Errors name the field relative to the object
    /// (`materials[1].opacity`, `transform`); callers prefix it (`objects[0]`).
    pub fn validate(&self) -> Result<()> {
        if self.materials.is_empty() {
            return Err(Error::field("materials", "an object needs at least one material"));
        }
        for (i, m) in self.materials.iter().enumerate() {
            m.validate().map_err(|e| e.under(&format!("materials[{i}]")))?;
        }
        if let Some(t) = self.tangent {
            Object::validate_tangent(t)?;
        }
        validate_transform(&self.world_from_object)
    }

    /// The rule for `tangent`: finite and not zero (the scene file's
    /// `tangent`, Python's `tangent=`).
    pub fn validate_tangent(tangent: Vec3) -> Result<()> {
        if tangent.is_finite() && tangent.length_squared() > 0.0 {
            Ok(())
        } else {
            Err(Error::field("tangent", "must be finite and not zero (it gives the direction of alpha[0])"))
        }
    }
}

/// `world_from_object = T * Rz * Ry * Rx * S` (column vectors): scale, then
/// rotate about x, then y, then z (degrees, right-handed), then translate.
/// The one composition of a placement, used by the scene file and Python.
///
/// Composed in f64 and rounded to f32 once: each entry is then the float
/// nearest the exact value (a 90-degree turn leaves 6e-17 where 0 belongs,
/// not the 4e-8 of f32 arithmetic).
pub fn compose_transform(translate: Vec3, rotate_deg: Vec3, scale: Vec3) -> Mat4 {
    let degrees = rotate_deg.as_dvec3();
    let m = DMat4::from_translation(translate.as_dvec3())
        * DMat4::from_rotation_z(degrees.z.to_radians())
        * DMat4::from_rotation_y(degrees.y.to_radians())
        * DMat4::from_rotation_x(degrees.x.to_radians())
        * DMat4::from_scale(scale.as_dvec3());
    m.as_mat4()
}

/// The rule for an object-to-world transform: finite, invertible (in f32)
/// and affine. The error's field is `transform`.
pub fn validate_transform(m: &Mat4) -> Result<()> {
    let det = Mat3::from_mat4(*m).determinant();
    if !m.is_finite() || det.abs() <= f32::MIN_POSITIVE || !det.is_finite() {
        return Err(Error::field("transform", "must be finite and invertible"));
    }
    if m.row(3) != Vec4::W {
        return Err(Error::field("transform", "must be affine (last row 0 0 0 1)"));
    }
    Ok(())
}

/// Everything needed to render a picture.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Image size, background, supersampling and encoding.
    pub image: ImageSettings,
    /// Illumination model, interpolation, viewer, sides and culling.
    pub shading: ShadingSettings,
    /// The camera.
    pub camera: Camera,
    /// Lights, any number, in world space.
    pub lights: Vec<Light>,
    /// The objects.
    pub objects: Vec<Object>,
    /// The texture maps the objects' materials refer to
    /// ([`Material::maps`]).
    pub textures: crate::texture::TextureTable,
}

impl Scene {
    /// Total number of triangles over all objects.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// Why the scene's texture maps are not applied, if they are not: maps
    /// apply in Phong interpolation only, Gouraud and flat scenes render
    /// their materials untextured (the one rule; front ends print it as a
    /// warning).
    pub fn untextured_reason(&self) -> Option<String> {
        let mode = match self.shading.interpolation {
            Interpolation::Phong => return None,
            Interpolation::Gouraud => "gouraud",
            Interpolation::Flat => "flat",
        };
        let textured = self.objects.iter().flat_map(|o| o.materials.iter()).any(|m| m.maps.any());
        textured.then(|| {
            format!(
                "texture maps apply in phong interpolation only: this {mode} scene renders its materials untextured (set interpolation = \"phong\" in [shading])"
            )
        })
    }

    /// Why the scene's shadows are not drawn, when they are not: they are
    /// computed per sample, in Phong interpolation only.
    pub fn unshadowed_reason(&self) -> Option<String> {
        let mode = match self.shading.interpolation {
            Interpolation::Phong => return None,
            Interpolation::Gouraud => "gouraud",
            Interpolation::Flat => "flat",
        };
        self.lights.iter().any(|l| l.shadows()).then(|| {
            format!(
                "shadows are computed in phong interpolation only: this {mode} scene renders unshadowed (set interpolation = \"phong\" in [shading])"
            )
        })
    }
}

/// The built-in demo scene ([`DEMO_TOML`]): the brass teapot beside a red
/// plastic sphere on a plane, a row of small spheres in other presets, lit by
/// an ambient, a directional, a point and a spot light. Built-in shapes only,
/// so it needs no files.
pub fn demo() -> Scene {
    // The text is part of the crate and a test parses it, so a failure here
    // is a bug in glint, never a user's error.
    parse_toml(DEMO_TOML, Path::new("demo.toml"), Path::new("."))
        .unwrap_or_else(|err| panic!("the built-in demo scene does not parse: {err}"))
}
