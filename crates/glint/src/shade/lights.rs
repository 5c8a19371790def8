//! The scene's lights made ready for shading: validated, directions
//! normalized, and sorted by kind ([`LightSet`]), so that the equation sums
//! each kind in its own loop and no per-fragment code branches on the kind
//! of a light.

use glam::Vec3;

use crate::error::{Error, Result};
use crate::light::{Attenuation, Light, LightColor};
use crate::wide::{self, Lanes};

/// A directional light ready for shading: `to_light` is the unit `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalSource {
    /// Unit vector from any surface point towards the light.
    pub to_light: Vec3,
    /// Its intensities.
    pub color: LightColor,
}

/// A point light ready for shading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSource {
    /// World position.
    pub position: Vec3,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// Its intensities.
    pub color: LightColor,
}

/// A spot light ready for shading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpotSource {
    /// World position.
    pub position: Vec3,
    /// Unit axis `S`, the way the light points.
    pub axis: Vec3,
    /// `cos(cutoff)`.
    pub cos_cutoff: f32,
    /// Angular falloff exponent.
    pub exponent: f32,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// Its intensities.
    pub color: LightColor,
}

impl SpotSource {
    /// The falloff `max(x, 0)^exponent` for any number of lanes. A small
    /// integral exponent (the common 0 to 8) is a few exact products
    /// instead of [`wide::pow`]; the choice is per light, so every lane and
    /// the scalar path take the same branch.
    #[inline(always)]
    pub(crate) fn falloff<T: Lanes>(&self, x: T) -> T {
        let e = self.exponent;
        if e == e.trunc() && e <= 8.0 {
            let x = x.max(T::splat(0.0));
            let mut result = T::splat(1.0);
            let mut square = x;
            let mut k = e as u32;
            // Binary powering: exact for 0 and 1, within a few ulps above.
            while k > 0 {
                if k & 1 == 1 {
                    result = result * square;
                }
                k >>= 1;
                if k > 0 {
                    square = square * square;
                }
            }
            result
        } else {
            wide::pow(x, T::splat(e))
        }
    }
}

/// A scene's lights, validated and sorted by kind.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LightSet {
    /// `A_global`: the sum of the scene's ambient lights.
    pub global_ambient: Vec3,
    /// Directional lights, in scene order.
    pub directional: Vec<DirectionalSource>,
    /// Point lights, in scene order.
    pub point: Vec<PointSource>,
    /// Spot lights, in scene order.
    pub spot: Vec<SpotSource>,
}

fn finite3(v: Vec3) -> bool {
    v.is_finite()
}

fn check_color(i: usize, c: &LightColor) -> Result<()> {
    for (name, v) in [("ambient", c.ambient), ("diffuse", c.diffuse), ("specular", c.specular)] {
        if !finite3(v) {
            return Err(Error::field(format!("lights[{i}].{name}"), "must be finite"));
        }
    }
    Ok(())
}

fn check_attenuation(i: usize, a: &Attenuation) -> Result<()> {
    let parts = [a.constant, a.linear, a.quadratic];
    if parts.iter().any(|v| !v.is_finite() || *v < 0.0) || parts.iter().all(|v| *v == 0.0) {
        return Err(Error::field(
            format!("lights[{i}].attenuation"),
            "each of constant, linear, quadratic must be finite and >= 0, and not all 0",
        ));
    }
    Ok(())
}

fn unit(i: usize, field: &str, v: Vec3) -> Result<Vec3> {
    let len = v.length();
    if !v.is_finite() || len <= 1e-12 || !len.is_finite() {
        return Err(Error::field(format!("lights[{i}].{field}"), "must be a finite, non-zero vector"));
    }
    Ok(v / len)
}

impl LightSet {
    /// Validate `lights` and sort them by kind. Directions are normalized.
    pub fn new(lights: &[Light]) -> Result<LightSet> {
        let mut set = LightSet::default();
        for (i, light) in lights.iter().enumerate() {
            match light {
                Light::Ambient { color } => {
                    if !finite3(*color) {
                        return Err(Error::field(format!("lights[{i}].color"), "must be finite"));
                    }
                    set.global_ambient += *color;
                }
                Light::Directional(d) => {
                    check_color(i, &d.color)?;
                    set.directional
                        .push(DirectionalSource { to_light: -unit(i, "direction", d.direction)?, color: d.color });
                }
                Light::Point(p) => {
                    check_color(i, &p.color)?;
                    check_attenuation(i, &p.attenuation)?;
                    if !p.position.is_finite() {
                        return Err(Error::field(format!("lights[{i}].position"), "must be finite"));
                    }
                    set.point.push(PointSource { position: p.position, attenuation: p.attenuation, color: p.color });
                }
                Light::Spot(s) => {
                    check_color(i, &s.color)?;
                    check_attenuation(i, &s.attenuation)?;
                    if !s.position.is_finite() {
                        return Err(Error::field(format!("lights[{i}].position"), "must be finite"));
                    }
                    if !(s.cutoff_deg > 0.0 && s.cutoff_deg <= 90.0) {
                        return Err(Error::field(format!("lights[{i}].cutoff"), "must be in (0, 90] degrees"));
                    }
                    if !(0.0..=128.0).contains(&s.exponent) {
                        return Err(Error::field(format!("lights[{i}].exponent"), "must be in [0, 128]"));
                    }
                    set.spot.push(SpotSource {
                        position: s.position,
                        axis: unit(i, "direction", s.direction)?,
                        cos_cutoff: s.cos_cutoff(),
                        exponent: s.exponent,
                        attenuation: s.attenuation,
                        color: s.color,
                    });
                }
            }
        }
        Ok(set)
    }

    /// Number of non-ambient lights.
    pub fn len(&self) -> usize {
        self.directional.len() + self.point.len() + self.spot.len()
    }

    /// True when there are no lights at all, ambient included.
    pub fn is_empty(&self) -> bool {
        self.len() == 0 && self.global_ambient == Vec3::ZERO
    }
}
