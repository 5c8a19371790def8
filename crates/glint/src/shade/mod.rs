//! The illumination equation, term by term.
//!
//! This is the seeds' "iteration four" in OpenGL's form (OpenGL 2.1, section
//! 2.14.1), evaluated per RGB channel:
//!
//! ```text
//! I = k_e + k_a A_global
//!     + sum_j att_j spot_j [ k_a A_j + B_j ( k_d D_j (N.L_j) + k_s S_j (N.H_j)+^n_s ) ]
//! ```
//!
//! Design rule: lights are sorted by kind once ([`LightSet::new`]) and each
//! kind is summed in its own loop, so no per-fragment code branches on the
//! kind of a light or calls through a trait object. The four terms are kept
//! apart ([`Terms`]) because the seeds ask what each contributes; the colour
//! is their sum.

use glam::Vec3;

use crate::error::{Error, Result};
use crate::light::{Attenuation, Light, LightColor};
use crate::material::Material;
use crate::scene::Model;

/// The four terms of the equation at one point; the colour is their sum
/// (before clamping).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// `k_e`.
    pub emission: Vec3,
    /// `k_a A_global + sum_j att_j spot_j k_a A_j`.
    pub ambient: Vec3,
    /// `sum_j att_j spot_j B_j k_d D_j (N.L_j)`.
    pub diffuse: Vec3,
    /// `sum_j att_j spot_j B_j k_s S_j (N.H_j)+^n_s` (or `(R.V)+^n_s`).
    pub specular: Vec3,
}

impl Terms {
    /// The colour: the sum of the four terms, unclamped.
    #[inline]
    pub fn total(&self) -> Vec3 {
        self.emission + self.ambient + self.diffuse + self.specular
    }

    /// Every term multiplied by `s` (used by interpolation).
    #[inline]
    pub fn scale(&self, s: f32) -> Terms {
        Terms {
            emission: self.emission * s,
            ambient: self.ambient * s,
            diffuse: self.diffuse * s,
            specular: self.specular * s,
        }
    }

    /// Term-by-term sum.
    #[inline]
    pub fn add(&self, o: &Terms) -> Terms {
        Terms {
            emission: self.emission + o.emission,
            ambient: self.ambient + o.ambient,
            diffuse: self.diffuse + o.diffuse,
            specular: self.specular + o.specular,
        }
    }
}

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
                    set.directional.push(DirectionalSource {
                        to_light: -unit(i, "direction", d.direction)?,
                        color: d.color,
                    });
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

/// `x^n` for `x > 0`; 0 otherwise. OpenGL leaves `0^0` to the
/// implementation; glint (like Mesa) gives no highlight when `x <= 0`.
#[inline(always)]
fn positive_pow(x: f32, n: f32) -> f32 {
    if x > 0.0 {
        x.powf(n)
    } else {
        0.0
    }
}

/// The bracket of the equation for one light, scaled by `factor = att * spot`,
/// added into `terms`.
#[inline(always)]
fn add_light(
    terms: &mut Terms,
    m: &Material,
    model: Model,
    n: Vec3,
    v: Vec3,
    l: Vec3,
    color: &LightColor,
    factor: f32,
) {
    terms.ambient += factor * m.ambient * color.ambient;
    let n_dot_l = n.dot(l);
    // B_j: no diffuse or specular from a light below the surface.
    if n_dot_l > 0.0 {
        terms.diffuse += (factor * n_dot_l) * m.diffuse * color.diffuse;
        let highlight = match model {
            Model::BlinnPhong => positive_pow(n.dot((l + v).normalize_or_zero()), m.shininess),
            Model::Phong => positive_pow((2.0 * n_dot_l * n - l).dot(v), m.shininess),
            Model::Lambert => 0.0,
        };
        terms.specular += (factor * highlight) * m.specular * color.specular;
    }
}

/// Evaluate the illumination equation at a surface point.
///
/// `p` is the world position, `n` the unit normal, `v` the unit vector
/// towards the viewer (see [`crate::scene::ShadingSettings::local_viewer`]).
#[inline]
pub fn shade_fragment(m: &Material, lights: &LightSet, model: Model, p: Vec3, n: Vec3, v: Vec3) -> Terms {
    let mut terms = Terms { emission: m.emission, ambient: m.ambient * lights.global_ambient, ..Terms::default() };
    for d in &lights.directional {
        add_light(&mut terms, m, model, n, v, d.to_light, &d.color, 1.0);
    }
    for s in &lights.point {
        let to_light = s.position - p;
        let r = to_light.length();
        let l = if r > 0.0 { to_light / r } else { Vec3::ZERO };
        add_light(&mut terms, m, model, n, v, l, &s.color, s.attenuation.at(r));
    }
    for s in &lights.spot {
        let to_light = s.position - p;
        let r = to_light.length();
        let l = if r > 0.0 { to_light / r } else { Vec3::ZERO };
        let spot_dot = -l.dot(s.axis);
        // Outside the cone the whole light is dropped, its ambient included.
        if spot_dot >= s.cos_cutoff {
            let spot = if s.exponent == 0.0 { 1.0 } else { positive_pow(spot_dot, s.exponent) };
            add_light(&mut terms, m, model, n, v, l, &s.color, s.attenuation.at(r) * spot);
        }
    }
    terms
}
