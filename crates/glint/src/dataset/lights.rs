//! The lights of a dataset's views: the fixed three-light rig, or lights
//! drawn for each view from ranges.
//!
//! Random lights are directional (the object is the unit sphere, so their
//! distance would not matter), plus the rig's ambient 0.1. View `i` of
//! object `id` draws from [`SplitMix64`] seeded with `fnv1a64(id) ^ (seed
//! << 32) ^ i`: the same config gives every object and view the same lights
//! on every machine and in every run (a resumed run relights a view exactly
//! as before), and objects do not share one lighting sequence
//! ([`super::views::object_rng`] with salt `i`). For each
//! light, in order:
//!
//! 1. the count (once per view, before the lights): `lo + floor(u (hi - lo +
//!    1))` of `light_count = [lo, hi]`;
//! 2. the direction towards the light, uniform on the cap of directions
//!    within `light_spread` degrees of the direction towards the eye:
//!    `cos theta = 1 - u (1 - cos spread)`, azimuth `2 pi v` about it;
//! 3. the intensity, uniform in `light_intensity`;
//! 4. the colour: the intensity times `1 - tint u_k` per channel `k`
//!    (`light_tint = 0`: white).
//!
//! Each light's colour is its diffuse and specular colour (no ambient
//! part), as the rig's are. `lights.json` records every view's lights in
//! the scene file's form.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::views::object_rng;
use crate::error::{Error, Result};
use crate::light::{Attenuation, DirectionalLight, DiskLight, Light, LightColor, PointLight, RectLight, SpotLight};
use crate::shade::brdf::frame_about;
use crate::wide::V3;

/// How each view is lit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSetup {
    /// The three-light rig of [`crate::scene::model::three_light_rig`],
    /// fixed in the world for every view (so views agree).
    #[default]
    Rig,
    /// Directional lights drawn for each view (the module docs).
    Random,
    /// The file's own lights (glTF's `KHR_lights_punctual`), moved and
    /// scaled with the object ([`normalized`]); the rig where it has none.
    File,
}

crate::names::enum_names!(LightSetup {
    "rig" => LightSetup::Rig; "three fixed lights, the same for every view",
    "random" => LightSetup::Random; "directional lights drawn for each view from the light ranges",
    "file" => LightSetup::File; "the file's own lights (glTF), moved with the object; the rig where it has none",
});

/// `light` of the file's frame in the normalised world `p_world = (p_file -
/// centre) / radius`: positions moved and scaled, area lights' sizes scaled,
/// directions kept, and distance attenuation `k_c + k_l d + k_q d^2`
/// rewritten for distances `radius` times shorter (`[k_c, k_l r, k_q r^2]`),
/// so that every point of the object receives what it received in the file.
pub fn normalized(light: Light, centre: Vec3, radius: f32) -> Light {
    let at = |p: Vec3| (p - centre) / radius;
    let attenuation = |a: Attenuation| Attenuation {
        constant: a.constant,
        linear: a.linear * radius,
        quadratic: a.quadratic * radius * radius,
    };
    match light {
        Light::Ambient { .. } | Light::Directional(_) => light,
        Light::Point(p) => Light::Point(PointLight {
            position: at(p.position),
            attenuation: attenuation(p.attenuation),
            range: p.range.map(|r| r / radius),
            ..p
        }),
        Light::Spot(s) => Light::Spot(SpotLight {
            position: at(s.position),
            attenuation: attenuation(s.attenuation),
            range: s.range.map(|r| r / radius),
            ..s
        }),
        Light::Rect(r) => Light::Rect(RectLight { position: at(r.position), u: r.u / radius, v: r.v / radius, ..r }),
        Light::Disk(d) => Light::Disk(DiskLight { position: at(d.position), radius: d.radius / radius, ..d }),
    }
}

/// The most random lights one view may have.
pub const MAX_RANDOM_LIGHTS: u32 = 8;

/// The ranges random lights are drawn from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightSpec {
    /// Lights per view, `[lo, hi]`, in 1..=[`MAX_RANDOM_LIGHTS`].
    pub count: [u32; 2],
    /// Intensity range, `[lo, hi]`, finite and >= 0.
    pub intensity: [f32; 2],
    /// Degrees from the direction towards the eye, in (0, 180].
    pub spread: f32,
    /// Colour variation in [0, 1] (0: white).
    pub tint: f32,
    /// The run's seed.
    pub seed: u32,
}

/// The ambient light of every setup (the rig's).
const AMBIENT: f32 = 0.1;

impl LightSpec {
    /// The rules of the ranges, naming the config key.
    pub fn validate(&self) -> Result<()> {
        let [c0, c1] = self.count;
        if !(1 <= c0 && c0 <= c1 && c1 <= MAX_RANDOM_LIGHTS) {
            return Err(Error::field(
                "light_count",
                format!("must be ordered and in 1..={MAX_RANDOM_LIGHTS}, got [{c0}, {c1}]"),
            ));
        }
        let [i0, i1] = self.intensity;
        if !(i0 >= 0.0 && i0 <= i1 && i1.is_finite()) {
            return Err(Error::field("light_intensity", format!("must be ordered, finite and >= 0, got [{i0}, {i1}]")));
        }
        if !(self.spread > 0.0 && self.spread <= 180.0) {
            return Err(Error::field("light_spread", format!("must be in (0, 180] degrees, got {}", self.spread)));
        }
        if !(0.0..=1.0).contains(&self.tint) {
            return Err(Error::field("light_tint", format!("must be in [0, 1], got {}", self.tint)));
        }
        Ok(())
    }

    /// The directional lights of view `index` of object `id`, whose eye is
    /// towards the unit vector `to_eye` from the object's centre.
    pub fn draw(&self, id: &str, index: usize, to_eye: Vec3) -> Vec<DrawnLight> {
        let mut rng = object_rng(id, self.seed, index as u64);
        let [c0, c1] = self.count;
        let count = c0 + ((rng.next_unit() * f64::from(c1 - c0 + 1)) as u32).min(c1 - c0);
        let (t, b) = frame_about(V3::from_vec3(to_eye));
        let (t, b) = (t.to_vec3(), b.to_vec3());
        let cos_spread = f64::from(self.spread).to_radians().cos();
        let mut lights = Vec::with_capacity(count as usize);
        for _ in 0..count {
            let (u, v) = (rng.next_unit(), rng.next_unit());
            let cos_theta = 1.0 - u * (1.0 - cos_spread);
            let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
            let phi = 2.0 * std::f64::consts::PI * v;
            let (x, y, z) = (sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta);
            let toward = (t * x as f32 + b * y as f32 + to_eye * z as f32).normalize();
            let [i0, i1] = self.intensity;
            let intensity = (f64::from(i0) + (f64::from(i1) - f64::from(i0)) * rng.next_unit()) as f32;
            let tint = f64::from(self.tint);
            let channel = |u: f64| intensity * (1.0 - tint * u) as f32;
            let color = Vec3::new(channel(rng.next_unit()), channel(rng.next_unit()), channel(rng.next_unit()));
            lights.push(DrawnLight { direction: -toward, color });
        }
        lights
    }
}

/// One drawn light: a directional light of diffuse and specular colour
/// `color` travelling along `direction` (unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnLight {
    /// The direction the light travels (unit), as the scene file's.
    pub direction: Vec3,
    /// Its diffuse and specular colour.
    pub color: Vec3,
}

/// The scene's lights for `drawn`: the ambient light, then each drawn one.
pub fn scene_lights(drawn: &[DrawnLight]) -> Vec<Light> {
    let mut lights = vec![Light::Ambient { color: Vec3::splat(AMBIENT) }];
    lights.extend(drawn.iter().map(|d| {
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: d.direction,
            color: LightColor { ambient: Vec3::ZERO, diffuse: d.color, specular: d.color },
        })
    }));
    lights
}

/// [`scene_lights`] of `drawn` as the scene file writes lights (`type`,
/// `direction`, `color`): a view's entry of `lights.json`.
pub fn lights_json(drawn: &[DrawnLight]) -> serde_json::Value {
    let mut lights = vec![json!({ "type": "ambient", "color": [AMBIENT, AMBIENT, AMBIENT] })];
    lights.extend(
        drawn.iter().map(
            |d| json!({ "type": "directional", "direction": d.direction.to_array(), "color": d.color.to_array() }),
        ),
    );
    serde_json::Value::Array(lights)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> LightSpec {
        LightSpec { count: [1, 4], intensity: [0.2, 0.9], spread: 60.0, tint: 0.5, seed: 3 }
    }

    #[test]
    fn random_lights_keep_to_their_ranges() {
        let s = spec();
        let mut counts = [0; 5];
        for index in 0..400 {
            let to_eye = Vec3::new((index as f32).sin(), 0.3, (index as f32).cos()).normalize();
            let d = s.draw("obj", index, to_eye);
            counts[d.len()] += 1;
            for light in &d {
                let toward = -light.direction;
                assert!((toward.length() - 1.0).abs() < 1e-5);
                assert!(toward.dot(to_eye) >= 60f32.to_radians().cos() - 1e-5, "{toward} vs {to_eye}");
                // A channel of 1 - 0.5 u at the largest u is the intensity
                // itself only in the limit: bound the others by the largest.
                let c = light.color;
                assert!(c.max_element() <= 0.9 + 1e-6 && c.min_element() >= 0.2 * 0.5 - 1e-6, "{c}");
                assert!(c.min_element() >= c.max_element() * 0.5 - 1e-6, "{c}");
            }
            let lights = scene_lights(&d);
            assert_eq!(lights[0], Light::Ambient { color: Vec3::splat(0.1) });
            for (light, drawn) in lights[1..].iter().zip(&d) {
                let Light::Directional(l) = light else { panic!("{light:?}") };
                assert_eq!(
                    (l.direction, l.color.diffuse, l.color.specular),
                    (drawn.direction, drawn.color, drawn.color)
                );
                assert_eq!(l.color.ambient, Vec3::ZERO);
            }
        }
        // Every count of 1..=4 is drawn, about equally (100 each of 400).
        assert_eq!(counts[0], 0);
        for (n, &k) in counts.iter().enumerate().skip(1) {
            assert!((60..=140).contains(&k), "count {n}: {k} of 400");
        }
    }

    #[test]
    fn the_same_object_and_view_get_the_same_lights_and_others_differ() {
        let s = spec();
        let eye = Vec3::Z;
        assert_eq!(s.draw("a", 5, eye), s.draw("a", 5, eye));
        assert_ne!(s.draw("a", 5, eye), s.draw("a", 6, eye));
        assert_ne!(s.draw("a", 5, eye), s.draw("b", 5, eye));
        assert_ne!(s.draw("a", 5, eye), LightSpec { seed: 4, ..s }.draw("a", 5, eye));
    }

    #[test]
    fn the_whole_sphere_is_reached_with_a_spread_of_180() {
        let s = LightSpec { count: [8, 8], spread: 180.0, ..spec() };
        let behind =
            (0..100).flat_map(|i| s.draw("x", i, Vec3::Y)).filter(|l| (-l.direction).dot(Vec3::Y) < -0.5).count();
        // A quarter of the sphere's area lies beyond 120 degrees: 200 of 800.
        assert!((150..=250).contains(&behind), "{behind}");
    }

    /// A point of the object and a point light in the file's frame: the
    /// normalised light's attenuation at the normalised distance is the
    /// file's at the file's distance (worked in f64 by hand).
    #[test]
    fn normalized_lights_light_the_object_as_in_the_file() {
        let (centre, radius) = (Vec3::new(3.0, -1.0, 2.0), 4.0);
        let a = Attenuation { constant: 0.5, linear: 0.25, quadratic: 0.125 };
        let color = LightColor::default();
        let light = Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(9.0, 1.0, 2.0),
            attenuation: a,
            color,
            range: Some(10.0),
        });
        let Light::Point(p) = normalized(light, centre, radius) else { panic!() };
        assert_eq!(p.position, Vec3::new(1.5, 0.5, 0.0));
        // The range shrinks with the object: 10 file units are 2.5 radii.
        assert_eq!(p.range, Some(2.5));
        let point = Vec3::new(4.0, -1.0, 2.0);
        let d_file = f64::from((Vec3::new(9.0, 1.0, 2.0) - point).length());
        let d_world = f64::from((p.position - (point - centre) / radius).length());
        let want = 0.5 + 0.25 * d_file + 0.125 * d_file * d_file;
        let got = f64::from(p.attenuation.constant)
            + f64::from(p.attenuation.linear) * d_world
            + f64::from(p.attenuation.quadratic) * d_world * d_world;
        assert!((got - want).abs() < 1e-5 * want, "{got} vs {want}");
        // Directions and ambient lights stay.
        let sun = Light::Directional(DirectionalLight { shadows: false, direction: Vec3::X, color });
        assert_eq!(normalized(sun, centre, radius), sun);
    }

    #[test]
    fn bad_ranges_name_their_key() {
        let s = spec();
        for (bad, key) in [
            (LightSpec { count: [0, 2], ..s }, "light_count"),
            (LightSpec { count: [3, 2], ..s }, "light_count"),
            (LightSpec { count: [1, 9], ..s }, "light_count"),
            (LightSpec { intensity: [-0.1, 1.0], ..s }, "light_intensity"),
            (LightSpec { intensity: [0.5, f32::INFINITY], ..s }, "light_intensity"),
            (LightSpec { spread: 0.0, ..s }, "light_spread"),
            (LightSpec { spread: 181.0, ..s }, "light_spread"),
            (LightSpec { tint: 1.5, ..s }, "light_tint"),
        ] {
            let err = bad.validate().unwrap_err().to_string();
            assert!(err.starts_with(key), "{err}");
        }
        s.validate().unwrap();
    }
}
