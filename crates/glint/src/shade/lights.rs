//! The scene's lights made ready for shading: validated, directions
//! normalized, and sorted by kind ([`LightSet`]), so that the equation sums
//! each kind in its own loop and no per-fragment code branches on the kind
//! of a light.

use std::sync::Arc;

use glam::Vec3;

use crate::error::Result;
use crate::light::{Attenuation, Light, LightColor};
use crate::wide::{self, Lanes, V3};

use super::area::AreaSource;
use super::shadow::Occluders;

/// A directional light ready for shading: `to_light` is the unit `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalSource {
    /// Unit vector from any surface point towards the light.
    pub to_light: Vec3,
    /// Its intensities.
    pub color: LightColor,
    /// Whether it casts shadows.
    pub shadows: bool,
}

/// A point light ready for shading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSource {
    /// World position.
    pub position: Vec3,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// glTF's range, or infinity ([`crate::light::range_window`]).
    pub range: f32,
    /// Its intensities.
    pub color: LightColor,
    /// Whether it casts shadows.
    pub shadows: bool,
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
    /// glTF's smooth edge `(scale, offset)` ([`crate::light::SpotLight::smooth_falloff`]).
    pub smooth: Option<(f32, f32)>,
    /// Distance attenuation.
    pub attenuation: Attenuation,
    /// glTF's range, or infinity ([`crate::light::range_window`]).
    pub range: f32,
    /// Its intensities.
    pub color: LightColor,
    /// Whether it casts shadows.
    pub shadows: bool,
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

    /// [`SpotSource::falloff`] times the smooth edge, where the light has
    /// one (a choice per light, as the exponent's).
    #[inline(always)]
    pub(crate) fn cone<T: Lanes>(&self, x: T) -> T {
        let hard = self.falloff(x);
        match self.smooth {
            None => hard,
            Some((scale, offset)) => {
                let t = x.mul_add(T::splat(scale), T::splat(offset)).max(T::splat(0.0)).min(T::splat(1.0));
                hard * (t * t)
            }
        }
    }
}

/// The distance attenuation `att` at `r` with the range window applied,
/// where the light has a range.
#[inline(always)]
pub(crate) fn within_range<T: Lanes>(att: T, r: T, range: f32) -> T {
    if range.is_finite() {
        att * crate::light::range_window(r, range)
    } else {
        att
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
    /// Area lights (rect and disk), in scene order.
    pub area: Vec<AreaSource>,
    /// What shadow rays test, when some light casts shadows
    /// ([`LightSet::cast_shadows_on`]); shared, as a scene's many views
    /// share it.
    pub occluders: Option<Arc<Occluders>>,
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
                Light::Directional(d) => set.directional.push(DirectionalSource {
                    to_light: -unit(d.direction),
                    color: d.color,
                    shadows: d.shadows,
                }),
                Light::Point(p) => set.point.push(PointSource {
                    position: p.position,
                    attenuation: p.attenuation,
                    range: p.range.unwrap_or(f32::INFINITY),
                    color: p.color,
                    shadows: p.shadows,
                }),
                Light::Spot(s) => set.spot.push(SpotSource {
                    position: s.position,
                    axis: unit(s.direction),
                    cos_cutoff: s.cos_cutoff(),
                    exponent: s.exponent,
                    smooth: s.smooth_falloff(),
                    attenuation: s.attenuation,
                    range: s.range.unwrap_or(f32::INFINITY),
                    color: s.color,
                    shadows: s.shadows,
                }),
                Light::Rect(r) => set.area.push(AreaSource::rect(r)),
                Light::Disk(d) => set.area.push(AreaSource::disk(d)),
            }
        }
        Ok(set)
    }

    /// Whether any light casts shadows.
    pub fn any_shadows(&self) -> bool {
        self.directional.iter().any(|d| d.shadows)
            || self.point.iter().any(|p| p.shadows)
            || self.spot.iter().any(|s| s.shadows)
            || self.area.iter().any(|a| a.shadows)
    }

    /// The shadowing lights' occluders: the triangles `triangles` of
    /// `positions` (the world's), in their hierarchy. Nothing when no light
    /// casts shadows.
    pub fn cast_shadows_on(&mut self, positions: &[Vec3], triangles: &[[u32; 3]]) {
        self.occluders = self.any_shadows().then(|| Arc::new(Occluders::new(positions, triangles)));
    }

    /// The mean visibility over the lights that cast shadows at `p` (1 when
    /// none does): the `shadow` AOV. Geometric, with no `N.L` test; an area
    /// light's is the fraction of its samples in sight.
    pub fn mean_visibility(&self, p: Vec3) -> f32 {
        let Some(o) = self.occluders.as_deref() else { return 1.0 };
        let mut sum = 0.0;
        let mut count = 0;
        let mut add = |blocked: bool| {
            sum += if blocked { 0.0 } else { 1.0 };
            count += 1;
        };
        for d in self.directional.iter().filter(|d| d.shadows) {
            add(o.segment_blocked(p, d.to_light, f32::INFINITY));
        }
        for (position, shadows) in
            self.point.iter().map(|s| (s.position, s.shadows)).chain(self.spot.iter().map(|s| (s.position, s.shadows)))
        {
            if shadows {
                // The light loop's `L` and distance.
                let (l, r) = super::equation::towards(position, V3::<f32>::from_vec3(p));
                add(o.segment_blocked(p, l.to_vec3(), r));
            }
        }
        // An area light: the fraction of its samples in sight.
        for a in self.area.iter().filter(|a| a.shadows) {
            let visible = a
                .samples
                .iter()
                .filter(|s| {
                    let (l, r) = super::equation::towards(**s, V3::<f32>::from_vec3(p));
                    !o.segment_blocked(p, l.to_vec3(), r)
                })
                .count();
            sum += visible as f32 / a.samples.len() as f32;
            count += 1;
        }
        if count == 0 {
            1.0
        } else {
            sum / count as f32
        }
    }

    /// Number of non-ambient lights.
    pub fn len(&self) -> usize {
        self.directional.len() + self.point.len() + self.spot.len() + self.area.len()
    }

    /// True when there are no lights at all, ambient included.
    pub fn is_empty(&self) -> bool {
        self.len() == 0 && self.global_ambient == Vec3::ZERO
    }
}
