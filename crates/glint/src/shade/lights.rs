//! The scene's lights made ready for shading: validated, directions
//! normalized, and sorted by kind ([`LightSet`]), so that the equation sums
//! each kind in its own loop and no per-fragment code branches on the kind
//! of a light.

use glam::Vec3;

use crate::error::Result;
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

/// A direction already checked by [`Light::validate`], normalized.
fn unit(v: Vec3) -> Vec3 {
    crate::light::unit_direction(v).unwrap_or(v)
}

impl LightSet {
    /// Validate `lights` ([`Light::validate`]) and sort them by kind.
    /// Directions are normalized.
    pub fn new(lights: &[Light]) -> Result<LightSet> {
        let mut set = LightSet::default();
        for (i, light) in lights.iter().enumerate() {
            light.validate().map_err(|e| e.under(&format!("lights[{i}]")))?;
            match light {
                Light::Ambient { color } => set.global_ambient += *color,
                Light::Directional(d) => {
                    set.directional.push(DirectionalSource { to_light: -unit(d.direction), color: d.color })
                }
                Light::Point(p) => {
                    set.point.push(PointSource { position: p.position, attenuation: p.attenuation, color: p.color })
                }
                Light::Spot(s) => set.spot.push(SpotSource {
                    position: s.position,
                    axis: unit(s.direction),
                    cos_cutoff: s.cos_cutoff(),
                    exponent: s.exponent,
                    attenuation: s.attenuation,
                    color: s.color,
                }),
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
