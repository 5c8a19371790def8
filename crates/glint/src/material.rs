//! Surface materials: OpenGL's `glMaterial` quantities and the named presets.
//!
//! The presets are the classic SGI `teapots.c` table (shininess already scaled
//! to 0..128) plus glint's own `metal`, `plastic` and `planet`, which keep
//! `k_a + k_d + k_s < 1` (lit by one white light of colour 1, and an ambient
//! of at most 1, a surface stays below 1: nothing clips) and `k_a = 0.1`.

use glam::Vec3;

use crate::error::{Error, Result};

/// The coefficients of the illumination equation for one surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// `k_e`: light the surface emits by itself.
    pub emission: Vec3,
    /// `k_a`: reflectance of ambient light.
    pub ambient: Vec3,
    /// `k_d`: Lambertian (diffuse) reflectance.
    pub diffuse: Vec3,
    /// `k_s`: specular reflectance.
    pub specular: Vec3,
    /// `n_s`: the specular exponent, >= 0.
    pub shininess: f32,
    /// Opacity (OpenGL's diffuse alpha, MTL `d`). glint does not blend; the
    /// value is written to the alpha output where the surface is visible.
    pub opacity: f32,
    /// The reflectance model; `None` takes the scene's default
    /// ([`crate::ShadingSettings::model`], `[shading] model` in a file).
    pub brdf: Option<Brdf>,
}

impl Default for Material {
    /// OpenGL's default material.
    fn default() -> Self {
        Material {
            emission: Vec3::ZERO,
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            shininess: 0.0,
            opacity: 1.0,
            brdf: None,
        }
    }
}

/// The reflectance model of a material: how its diffuse and specular
/// coefficients turn light into colour. A closed enum, matched once per block
/// of samples, never per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Brdf {
    /// Blinn's `(N . H)^n` with `H = normalize(L + V)` (OpenGL's).
    #[default]
    BlinnPhong,
    /// Phong's `(R . V)^n` with `R = 2 (N . L) N - L`.
    Phong,
    /// No specular term: emission, ambient and Lambertian diffuse only.
    Lambert,
}

impl Brdf {
    /// Every model, in declaration order (`Brdf::ALL[b as usize] == b`).
    pub const ALL: [Brdf; 3] = [Brdf::BlinnPhong, Brdf::Phong, Brdf::Lambert];
}

/// A named material preset.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// The name used in scene files, lower case, words separated by spaces.
    pub name: &'static str,
    /// Where the values come from.
    pub source: &'static str,
    /// The material.
    pub material: Material,
}

const fn mat(a: [f32; 3], d: [f32; 3], s: [f32; 3], n: f32) -> Material {
    Material {
        emission: Vec3::ZERO,
        ambient: Vec3::from_array(a),
        diffuse: Vec3::from_array(d),
        specular: Vec3::from_array(s),
        shininess: n,
        opacity: 1.0,
        brdf: None,
    }
}

const SGI: &str = "SGI teapots.c (Kilgard 1994)";
const GLINT: &str = "glint (k_a + k_d + k_s < 1, k_a = 0.1)";

/// Every preset: SGI's table in its order, then glint's three.
#[rustfmt::skip]
pub const PRESETS: &[Preset] = &[
    Preset { name: "emerald", source: SGI, material: mat([0.0215, 0.1745, 0.0215], [0.07568, 0.61424, 0.07568], [0.633, 0.727811, 0.633], 76.8) },
    Preset { name: "jade", source: SGI, material: mat([0.135, 0.2225, 0.1575], [0.54, 0.89, 0.63], [0.316228, 0.316228, 0.316228], 12.8) },
    Preset { name: "obsidian", source: SGI, material: mat([0.05375, 0.05, 0.06625], [0.18275, 0.17, 0.22525], [0.332741, 0.328634, 0.346435], 38.4) },
    Preset { name: "pearl", source: SGI, material: mat([0.25, 0.20725, 0.20725], [1.0, 0.829, 0.829], [0.296648, 0.296648, 0.296648], 11.264) },
    Preset { name: "ruby", source: SGI, material: mat([0.1745, 0.01175, 0.01175], [0.61424, 0.04136, 0.04136], [0.727811, 0.626959, 0.626959], 76.8) },
    Preset { name: "turquoise", source: SGI, material: mat([0.1, 0.18725, 0.1745], [0.396, 0.74151, 0.69102], [0.297254, 0.30829, 0.306678], 12.8) },
    Preset { name: "brass", source: SGI, material: mat([0.329412, 0.223529, 0.027451], [0.780392, 0.568627, 0.113725], [0.992157, 0.941176, 0.807843], 27.8974) },
    Preset { name: "bronze", source: SGI, material: mat([0.2125, 0.1275, 0.054], [0.714, 0.4284, 0.18144], [0.393548, 0.271906, 0.166721], 25.6) },
    Preset { name: "chrome", source: SGI, material: mat([0.25, 0.25, 0.25], [0.4, 0.4, 0.4], [0.774597, 0.774597, 0.774597], 76.8) },
    Preset { name: "copper", source: SGI, material: mat([0.19125, 0.0735, 0.0225], [0.7038, 0.27048, 0.0828], [0.256777, 0.137622, 0.086014], 12.8) },
    Preset { name: "gold", source: SGI, material: mat([0.24725, 0.1995, 0.0745], [0.75164, 0.60648, 0.22648], [0.628281, 0.555802, 0.366065], 51.2) },
    Preset { name: "silver", source: SGI, material: mat([0.19225, 0.19225, 0.19225], [0.50754, 0.50754, 0.50754], [0.508273, 0.508273, 0.508273], 51.2) },
    Preset { name: "black plastic", source: SGI, material: mat([0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.5, 0.5, 0.5], 32.0) },
    Preset { name: "cyan plastic", source: SGI, material: mat([0.0, 0.1, 0.06], [0.0, 0.509_803_9, 0.509_803_9], [0.501_960_8, 0.501_960_8, 0.501_960_8], 32.0) },
    Preset { name: "green plastic", source: SGI, material: mat([0.0, 0.0, 0.0], [0.1, 0.35, 0.1], [0.45, 0.55, 0.45], 32.0) },
    Preset { name: "red plastic", source: SGI, material: mat([0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.7, 0.6, 0.6], 32.0) },
    Preset { name: "white plastic", source: SGI, material: mat([0.0, 0.0, 0.0], [0.55, 0.55, 0.55], [0.7, 0.7, 0.7], 32.0) },
    Preset { name: "yellow plastic", source: SGI, material: mat([0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.6, 0.6, 0.5], 32.0) },
    Preset { name: "black rubber", source: SGI, material: mat([0.02, 0.02, 0.02], [0.01, 0.01, 0.01], [0.4, 0.4, 0.4], 10.0) },
    Preset { name: "cyan rubber", source: SGI, material: mat([0.0, 0.05, 0.05], [0.4, 0.5, 0.5], [0.04, 0.7, 0.7], 10.0) },
    Preset { name: "green rubber", source: SGI, material: mat([0.0, 0.05, 0.0], [0.4, 0.5, 0.4], [0.04, 0.7, 0.04], 10.0) },
    Preset { name: "red rubber", source: SGI, material: mat([0.05, 0.0, 0.0], [0.5, 0.4, 0.4], [0.7, 0.04, 0.04], 10.0) },
    Preset { name: "white rubber", source: SGI, material: mat([0.05, 0.05, 0.05], [0.5, 0.5, 0.5], [0.7, 0.7, 0.7], 10.0) },
    Preset { name: "yellow rubber", source: SGI, material: mat([0.05, 0.05, 0.0], [0.5, 0.5, 0.4], [0.7, 0.7, 0.04], 10.0) },
    // glint's: metal has a large n_s and small k_d, large k_s in the metal's
    // colour; plastic a medium n_s, medium k_d and medium white k_s; a planet
    // n_s = 0 and k_s = 0. Neutral grey: override `diffuse`/`specular` to tint.
    Preset { name: "metal", source: GLINT, material: mat([0.1, 0.1, 0.1], [0.2, 0.2, 0.2], [0.6, 0.6, 0.6], 80.0) },
    Preset { name: "plastic", source: GLINT, material: mat([0.1, 0.1, 0.1], [0.5, 0.5, 0.5], [0.3, 0.3, 0.3], 32.0) },
    Preset { name: "planet", source: GLINT, material: mat([0.1, 0.1, 0.1], [0.8, 0.8, 0.8], [0.0, 0.0, 0.0], 0.0) },
];

impl Material {
    /// Look a preset up by name. Case, `_` and `-` are forgiven:
    /// `"Red_Plastic"` finds `"red plastic"`.
    pub fn preset(name: &str) -> Option<Material> {
        let wanted: String =
            name.trim().chars().map(|c| if c == '_' || c == '-' { ' ' } else { c.to_ascii_lowercase() }).collect();
        PRESETS.iter().find(|p| p.name == wanted).map(|p| p.material)
    }
}

impl Material {
    /// Check every value. Errors name the field relative to the material
    /// (`shininess`); callers prefix it (`objects[0].materials[1]`) with
    /// [`Error::under`].
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("emission", self.emission),
            ("ambient", self.ambient),
            ("diffuse", self.diffuse),
            ("specular", self.specular),
        ] {
            if !v.is_finite() {
                return Err(Error::field(name, "must be finite"));
            }
        }
        Material::validate_shininess(self.shininess)?;
        Material::validate_opacity(self.opacity)
    }

    /// The rule for `shininess`: finite and >= 0.
    pub fn validate_shininess(shininess: f32) -> Result<()> {
        if shininess.is_finite() && shininess >= 0.0 {
            Ok(())
        } else {
            Err(Error::field("shininess", format!("must be finite and >= 0, got {shininess}")))
        }
    }

    /// The rule for `opacity`: in [0, 1].
    pub fn validate_opacity(opacity: f32) -> Result<()> {
        if (0.0..=1.0).contains(&opacity) {
            Ok(())
        } else {
            Err(Error::field("opacity", format!("must be in [0, 1], got {opacity}")))
        }
    }
}
