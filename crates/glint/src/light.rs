//! Light sources, in world space.
//!
//! A closed enum: the shading stage sorts lights by kind once per frame
//! ([`crate::shade::LightSet`]) so that no per-fragment code branches on the
//! kind of a light or dispatches dynamically.

use glam::Vec3;

use crate::wide::Lanes;

/// OpenGL's per-light split of intensity into the three terms it feeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightColor {
    /// `A_j`: multiplies the material's ambient coefficient.
    pub ambient: Vec3,
    /// `D_j`: multiplies the material's diffuse coefficient.
    pub diffuse: Vec3,
    /// `S_j`: multiplies the material's specular coefficient.
    pub specular: Vec3,
}

impl Default for LightColor {
    /// OpenGL's GL_LIGHT0 defaults: no ambient, white diffuse and specular.
    fn default() -> Self {
        LightColor { ambient: Vec3::ZERO, diffuse: Vec3::ONE, specular: Vec3::ONE }
    }
}

/// Distance attenuation `1 / (constant + linear r + quadratic r^2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attenuation {
    /// `a`, the constant term.
    pub constant: f32,
    /// `b`, the linear term.
    pub linear: f32,
    /// `c`, the quadratic term.
    pub quadratic: f32,
}

impl Default for Attenuation {
    /// OpenGL's default `(1, 0, 0)`: no attenuation.
    fn default() -> Self {
        Attenuation { constant: 1.0, linear: 0.0, quadratic: 0.0 }
    }
}

impl Attenuation {
    /// The factor at distance `r`, for any number of lanes. Without linear
    /// and quadratic terms (OpenGL's default) it is the constant `1 / a`,
    /// computed once instead of per lane (the same value for any finite `r`,
    /// which is multiplied by zeros).
    #[inline(always)]
    pub fn at<T: Lanes>(&self, r: T) -> T {
        if self.linear == 0.0 && self.quadratic == 0.0 {
            return T::splat(1.0 / self.constant);
        }
        let polynomial = r.mul_add(r.mul_add(T::splat(self.quadratic), T::splat(self.linear)), T::splat(self.constant));
        T::splat(1.0) / polynomial
    }
}

/// A light at infinity: the same direction at every point (w = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalLight {
    /// Unit vector: the way the light travels (from the light into the scene).
    pub direction: Vec3,
    /// Its intensities.
    pub color: LightColor,
}

/// A point light (w = 1), radiating equally in all directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    /// World-space position.
    pub position: Vec3,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// Its intensities.
    pub color: LightColor,
}

/// A point light restricted to a cone around `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpotLight {
    /// World-space position.
    pub position: Vec3,
    /// Unit vector: the axis of the cone, the way the light points (`S`).
    pub direction: Vec3,
    /// Half-angle of the cone in degrees, in (0, 90].
    pub cutoff_deg: f32,
    /// Angular falloff exponent `e`, in [0, 128].
    pub exponent: f32,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// Its intensities.
    pub color: LightColor,
}

impl SpotLight {
    /// `cos(cutoff)`: a point is lit when `-L . S >= cos_cutoff`.
    #[inline]
    pub fn cos_cutoff(&self) -> f32 {
        (self.cutoff_deg as f64).to_radians().cos() as f32
    }
}

/// One light of a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Adds its colour to the global ambient (OpenGL's light-model ambient).
    Ambient {
        /// The ambient intensity `I_La` it adds.
        color: Vec3,
    },
    /// See [`DirectionalLight`].
    Directional(DirectionalLight),
    /// See [`PointLight`].
    Point(PointLight),
    /// See [`SpotLight`].
    Spot(SpotLight),
}

impl Light {
    /// A short name of the kind: `ambient`, `directional`, `point`, `spot`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Light::Ambient { .. } => "ambient",
            Light::Directional(_) => "directional",
            Light::Point(_) => "point",
            Light::Spot(_) => "spot",
        }
    }
}
