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
    /// glTF's `range` ([`range_window`]): beyond this distance the light
    /// gives nothing. `None` (OpenGL's lights): no cut-off.
    pub range: Option<f32>,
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
    /// glTF's `innerConeAngle` in degrees, in [0, `cutoff_deg`): where given,
    /// the cone's edge is glTF's smooth falloff ([`SpotLight::smooth_falloff`])
    /// from full intensity inside it to none at `cutoff_deg` (glTF's
    /// `outerConeAngle`), times OpenGL's `max(cos, 0)^exponent`. `None`:
    /// OpenGL's hard edge.
    pub inner_cutoff_deg: Option<f32>,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// glTF's `range` ([`range_window`]), or `None`: no cut-off.
    pub range: Option<f32>,
    /// Its intensities.
    pub color: LightColor,
}

impl SpotLight {
    /// `cos(cutoff)`: a point is lit when `-L . S >= cos_cutoff`.
    #[inline]
    pub fn cos_cutoff(&self) -> f32 {
        (self.cutoff_deg as f64).to_radians().cos() as f32
    }

    /// The smooth edge of a glTF spot light (`KHR_lights_punctual`), as
    /// `(scale, offset)`: at `cd = -L . S` the factor is
    /// `clamp(cd scale + offset, 0, 1)^2`, with `scale = 1 / max(0.001,
    /// cos(inner) - cos(outer))` and `offset = -cos(outer) scale` (the
    /// extension's own formula). `None` without an inner angle.
    pub fn smooth_falloff(&self) -> Option<(f32, f32)> {
        let inner = self.inner_cutoff_deg?;
        let cos = |deg: f32| (deg as f64).to_radians().cos();
        let scale = 1.0 / (cos(inner) - cos(self.cutoff_deg)).max(0.001);
        Some((scale as f32, (-cos(self.cutoff_deg) * scale) as f32))
    }
}

/// glTF's recommended range window (`KHR_lights_punctual`): at distance `r`
/// from a light of range `range`, `clamp(1 - (r / range)^4, 0, 1)`; it
/// multiplies the light's distance attenuation.
#[inline(always)]
pub fn range_window<T: Lanes>(r: T, range: f32) -> T {
    let q = r * T::splat(1.0 / range);
    let q2 = q * q;
    (T::splat(1.0) - q2 * q2).max(T::splat(0.0)).min(T::splat(1.0))
}

/// The number of shadow samples an area light takes when it gives none.
pub const DEFAULT_SHADOW_SAMPLES: u32 = 64;

/// The allowed number of samples over an area light: `[1, 4096]`.
pub const SHADOW_SAMPLES_RANGE: (u32, u32) = (1, 4096);

/// A parallelogram that emits light (`type = "rect"`): the points
/// `position + s u + t v` for `s`, `t` in `[-1/2, 1/2]`. It is not drawn.
///
/// `color` is its radiance: a Lambertian surface under a whole hemisphere
/// of radiance `C` reflects `k_d C`, as OpenGL's diffuse term does under a
/// light of colour `C` at normal incidence. No attenuation is given: the
/// falloff is the solid angle the light subtends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectLight {
    /// Whether occluders between a point and the light shadow it (soft
    /// shadows: the visible fraction of the light, by `shadow_samples`).
    pub shadows: bool,
    /// World-space centre.
    pub position: Vec3,
    /// The first edge, a full side's length.
    pub u: Vec3,
    /// The second edge.
    pub v: Vec3,
    /// Emitted radiance.
    pub color: Vec3,
    /// Whether it emits on both sides; else only on the side `u x v`
    /// points to.
    pub two_sided: bool,
    /// Samples over the light for its shadows and its specular lobe.
    pub shadow_samples: u32,
}

/// A disk that emits light (`type = "disk"`). It is not drawn; `color` is
/// its radiance, as for [`RectLight`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskLight {
    /// Whether occluders between a point and the light shadow it.
    pub shadows: bool,
    /// World-space centre.
    pub position: Vec3,
    /// Unit normal: the side it emits to (both, with `two_sided`).
    pub direction: Vec3,
    /// Its radius, > 0.
    pub radius: f32,
    /// Emitted radiance.
    pub color: Vec3,
    /// Whether it emits on both sides.
    pub two_sided: bool,
    /// Samples over the light for its shadows and its specular lobe.
    pub shadow_samples: u32,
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
    /// See [`RectLight`].
    Rect(RectLight),
    /// See [`DiskLight`].
    Disk(DiskLight),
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
            Light::Rect(r) => r.shadows,
            Light::Disk(d) => d.shadows,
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
            Light::Rect(r) => r.shadows = shadows,
            Light::Disk(d) => d.shadows = shadows,
        }
    }

    /// A short name of the kind: `ambient`, `directional`, `point`, `spot`,
    /// `rect`, `disk`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Light::Ambient { .. } => "ambient",
            Light::Directional(_) => "directional",
            Light::Point(_) => "point",
            Light::Spot(_) => "spot",
            Light::Rect(_) => "rect",
            Light::Disk(_) => "disk",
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

/// The rule for a light's `range`: finite and > 0.
pub fn validate_range(range: Option<f32>) -> Result<()> {
    match range {
        Some(r) if !(r.is_finite() && r > 0.0) => {
            Err(Error::field("range", format!("must be finite and > 0, got {r}")))
        }
        _ => Ok(()),
    }
}

/// The rule for a spot light's inner cone angle: in [0, `cutoff`).
pub fn validate_inner_cutoff(inner: Option<f32>, cutoff: f32) -> Result<()> {
    match inner {
        Some(deg) if !(deg >= 0.0 && deg < cutoff) => {
            Err(Error::field("inner_cutoff", format!("must be in [0, cutoff) = [0, {cutoff}) degrees, got {deg}")))
        }
        _ => Ok(()),
    }
}

/// The rule for an area light's sample count: [`SHADOW_SAMPLES_RANGE`].
pub fn validate_shadow_samples(n: u32) -> Result<()> {
    let (low, high) = SHADOW_SAMPLES_RANGE;
    if (low..=high).contains(&n) {
        Ok(())
    } else {
        Err(Error::field("shadow_samples", format!("must be in [{low}, {high}], got {n}")))
    }
}

/// The rule for a disk light's radius: finite and > 0.
pub fn validate_radius(radius: f32) -> Result<()> {
    if radius.is_finite() && radius > 0.0 {
        Ok(())
    } else {
        Err(Error::field("radius", format!("must be finite and > 0, got {radius}")))
    }
}

/// The rule for one edge of a rect light, field `name`: finite, not zero.
pub fn validate_edge(name: &str, e: Vec3) -> Result<()> {
    if e.is_finite() && e.length_squared() > 0.0 && e.length_squared().is_finite() {
        Ok(())
    } else {
        Err(Error::field(name, "must be a finite, non-zero vector"))
    }
}

/// The rule for a rect light's edges: finite, and spanning an area (not
/// zero, not parallel). The field is `u`, `v`, or `v` for the pair.
pub fn validate_edges(u: Vec3, v: Vec3) -> Result<()> {
    validate_edge("u", u)?;
    validate_edge("v", v)?;
    let area = u.cross(v).length();
    let parallel = area.partial_cmp(&(1e-12 * u.length() * v.length())) != Some(std::cmp::Ordering::Greater);
    if parallel || !area.is_finite() {
        return Err(Error::field("v", "must not be parallel to u (the rectangle has no area)"));
    }
    Ok(())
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
        let color = |c: Vec3| if c.is_finite() { Ok(()) } else { Err(Error::field("color", "must be finite")) };
        match self {
            Light::Ambient { color: c } => color(*c)?,
            Light::Directional(d) => {
                d.color.validate()?;
                validate_direction(d.direction)?;
            }
            Light::Point(p) => {
                p.color.validate()?;
                p.attenuation.validate()?;
                position(p.position)?;
                validate_range(p.range)?;
            }
            Light::Spot(s) => {
                s.color.validate()?;
                s.attenuation.validate()?;
                position(s.position)?;
                validate_cutoff(s.cutoff_deg)?;
                validate_exponent(s.exponent)?;
                validate_inner_cutoff(s.inner_cutoff_deg, s.cutoff_deg)?;
                validate_range(s.range)?;
                validate_direction(s.direction)?;
            }
            Light::Rect(r) => {
                color(r.color)?;
                position(r.position)?;
                validate_edges(r.u, r.v)?;
                validate_shadow_samples(r.shadow_samples)?;
            }
            Light::Disk(d) => {
                color(d.color)?;
                position(d.position)?;
                validate_direction(d.direction)?;
                validate_radius(d.radius)?;
                validate_shadow_samples(d.shadow_samples)?;
            }
        }
        Ok(())
    }
}
