//! Light sources, in world space.
//!
//! A closed enum: the shading stage sorts lights by kind once per frame
//! ([`crate::shade::LightSet`]) so that no per-fragment code branches on the
//! kind of a light or dispatches dynamically.

use glam::Vec3;

use crate::error::{Error, Result};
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
    /// Whether occluders between a point and the light shadow it: the
    /// light's diffuse and specular terms there are multiplied by its
    /// visibility (`shade::shadow`); its ambient term never is.
    pub shadows: bool,
    /// Unit vector: the way the light travels (from the light into the scene).
    pub direction: Vec3,
    /// Its intensities.
    pub color: LightColor,
}

/// A point light (w = 1), radiating equally in all directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    /// Whether occluders between a point and the light shadow it: the
    /// light's diffuse and specular terms there are multiplied by its
    /// visibility (`shade::shadow`); its ambient term never is.
    pub shadows: bool,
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
    /// Whether occluders between a point and the light shadow it: the
    /// light's diffuse and specular terms there are multiplied by its
    /// visibility (`shade::shadow`); its ambient term never is.
    pub shadows: bool,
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
    /// Whether the light casts shadows (`shadows = true`; an ambient light
    /// has no direction and casts none).
    pub fn shadows(&self) -> bool {
        match self {
            Light::Ambient { .. } => false,
            Light::Directional(d) => d.shadows,
            Light::Point(p) => p.shadows,
            Light::Spot(s) => s.shadows,
        }
    }

    /// Make the light cast shadows or not (an ambient light casts none:
    /// unchanged).
    pub fn set_shadows(&mut self, shadows: bool) {
        match self {
            Light::Ambient { .. } => {}
            Light::Directional(d) => d.shadows = shadows,
            Light::Point(p) => p.shadows = shadows,
            Light::Spot(s) => s.shadows = shadows,
        }
    }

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

/// The allowed spot cutoff, in degrees: `(0, 90]`.
pub const SPOT_CUTOFF_RANGE_DEG: (f32, f32) = (0.0, 90.0);

/// The allowed spot exponent: `[0, 128]`.
pub const SPOT_EXPONENT_RANGE: (f32, f32) = (0.0, 128.0);

/// `v / |v|`, or `None` when `v` is not finite or too short to have a
/// direction. The one rule for a light's direction: validation and the
/// shading stage's normalization both use it.
pub fn unit_direction(v: Vec3) -> Option<Vec3> {
    let len = v.length();
    if !v.is_finite() || len <= 1e-12 || !len.is_finite() {
        return None;
    }
    Some(v / len)
}

impl LightColor {
    /// Every term finite; fields `ambient`, `diffuse`, `specular`.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("ambient", self.ambient), ("diffuse", self.diffuse), ("specular", self.specular)] {
            if !v.is_finite() {
                return Err(Error::field(name, "must be finite"));
            }
        }
        Ok(())
    }
}

impl Attenuation {
    /// Each term finite and >= 0, not all 0. The field is `attenuation`, or
    /// `attenuation[i]` for the term at fault (0 constant, 1 linear, 2
    /// quadratic).
    pub fn validate(&self) -> Result<()> {
        let parts = [self.constant, self.linear, self.quadratic];
        if let Some(i) = parts.iter().position(|v| !v.is_finite() || *v < 0.0) {
            return Err(Error::field(
                format!("attenuation[{i}]"),
                format!("must be finite and >= 0, got {}", parts[i]),
            ));
        }
        if parts.iter().all(|v| *v == 0.0) {
            return Err(Error::field("attenuation", "constant, linear and quadratic must not all be 0"));
        }
        Ok(())
    }
}

/// The rule for a spot light's cutoff angle: [`SPOT_CUTOFF_RANGE_DEG`].
pub fn validate_cutoff(deg: f32) -> Result<()> {
    let (low, high) = SPOT_CUTOFF_RANGE_DEG;
    if deg > low && deg <= high {
        Ok(())
    } else {
        Err(Error::field("cutoff", format!("must be in ({low}, {high}] degrees, got {deg}")))
    }
}

/// The rule for a spot light's exponent: [`SPOT_EXPONENT_RANGE`].
pub fn validate_exponent(exponent: f32) -> Result<()> {
    let (low, high) = SPOT_EXPONENT_RANGE;
    if (low..=high).contains(&exponent) {
        Ok(())
    } else {
        Err(Error::field("exponent", format!("must be in [{low}, {high}], got {exponent}")))
    }
}

/// The rule for a light's direction: [`unit_direction`] finds one.
pub fn validate_direction(direction: Vec3) -> Result<()> {
    match unit_direction(direction) {
        Some(_) => Ok(()),
        None => Err(Error::field("direction", "must be a finite, non-zero vector")),
    }
}

impl Light {
    /// Check every value of the light. Errors name the field relative to the
    /// light (`cutoff`, `direction`); callers prefix it (`lights[2]`) with
    /// [`Error::under`] and attach a file where there is one.
    pub fn validate(&self) -> Result<()> {
        let position = |p: Vec3| if p.is_finite() { Ok(()) } else { Err(Error::field("position", "must be finite")) };
        match self {
            Light::Ambient { color } => {
                if !color.is_finite() {
                    return Err(Error::field("color", "must be finite"));
                }
            }
            Light::Directional(d) => {
                d.color.validate()?;
                validate_direction(d.direction)?;
            }
            Light::Point(p) => {
                p.color.validate()?;
                p.attenuation.validate()?;
                position(p.position)?;
            }
            Light::Spot(s) => {
                s.color.validate()?;
                s.attenuation.validate()?;
                position(s.position)?;
                validate_cutoff(s.cutoff_deg)?;
                validate_exponent(s.exponent)?;
                validate_direction(s.direction)?;
            }
        }
        Ok(())
    }
}
