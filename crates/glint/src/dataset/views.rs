//! Seeded view generation: orbit rings, the Fibonacci sphere, uniform random
//! directions on the sphere or the upper hemisphere; radius and field of
//! view drawn from ranges.
//!
//! The random numbers come from [`SplitMix64`], written here (not `rand`,
//! whose streams may change between versions): the same seed gives the same
//! 64-bit draws on every machine and build. A view is an azimuth and
//! elevation (the convention of [`crate::scene::model`]: azimuth from +z
//! towards +x, elevation above the xz plane, +y up), a distance from the
//! origin and a vertical field of view.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scene::model::framing_distance;

/// Sebastiano Vigna's SplitMix64: a 64-bit state advanced by the golden
/// gamma, each output a bijective mix of the state.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1): the top 53 bits over 2^53, exact in f64.
    pub fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// FNV-1a, 64-bit, of `bytes`: the hash of an object's id in its seeds
/// (random lights, materials) and of a config in its fingerprint.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &byte| (h ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3))
}

/// The generator of object `id`'s draws of one kind (`salt`) under the
/// run's `seed`: seeded with `fnv1a64(id) ^ (seed << 32) ^ salt`.
pub fn object_rng(id: &str, seed: u32, salt: u64) -> SplitMix64 {
    SplitMix64::new(fnv1a64(id.as_bytes()) ^ (u64::from(seed) << 32) ^ salt)
}

/// How the view directions are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pattern {
    /// Rings: `azimuths` evenly spaced azimuths (from 0) at each of
    /// `elevations`; views = azimuths x elevations, ring by ring.
    Orbit,
    /// The Fibonacci sphere: view i at height y = 1 - (2i + 1) / n and
    /// azimuth i x the golden angle (180 (3 - sqrt 5) degrees).
    Fibonacci,
    /// Uniform on the sphere: sin(elevation) = 2u - 1, azimuth 360 v.
    Random,
    /// Uniform on the upper hemisphere (y >= 0): sin(elevation) = u,
    /// azimuth 360 v.
    Hemisphere,
}

/// One camera position: looking at the origin from (azimuth, elevation)
/// degrees at `distance`, with a vertical field of view `fov_y_deg`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewPoint {
    /// Azimuth in degrees, from +z towards +x.
    pub azimuth: f32,
    /// Elevation in degrees above the xz plane, in [-90, 90].
    pub elevation: f32,
    /// Distance of the eye from the origin (the object's centre), > 1.
    pub distance: f32,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
}

/// What the generator needs: the pattern and its count, the ranges and the
/// seed. Ranges are `[lo, hi]` (equal for a fixed value), drawn uniformly.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSpec {
    /// The layout of directions.
    pub pattern: Pattern,
    /// Number of views (for [`Pattern::Orbit`], azimuths x elevations).
    pub views: u32,
    /// Orbit: the number of azimuths per ring.
    pub azimuths: u32,
    /// Orbit: the elevation of each ring, degrees.
    pub elevations: Vec<f32>,
    /// Distance range; `None` frames the unit sphere: the distance at which
    /// it just fills the view's height ([`framing_distance`]).
    pub distance: Option<[f32; 2]>,
    /// Vertical field of view range, degrees.
    pub fov_y_deg: [f32; 2],
    /// The seed of every random draw.
    pub seed: u64,
}

/// The most views one object may have.
pub const MAX_VIEWS: u32 = 100_000;

impl ViewSpec {
    /// The rules: views in 1..=[`MAX_VIEWS`] (orbit: azimuths x
    /// elevations), elevations in [-90, 90], ranges ordered and finite,
    /// distances > 1 (outside the unit sphere), fields of view in (0, 180).
    pub fn validate(&self) -> Result<()> {
        if self.pattern == Pattern::Orbit {
            if self.azimuths == 0 || self.elevations.is_empty() {
                return Err(Error::field("azimuths", "an orbit needs at least one azimuth and one elevation"));
            }
            if let Some(e) = self.elevations.iter().find(|e| !(-90.0..=90.0).contains(*e)) {
                return Err(Error::field("elevations", format!("must be in [-90, 90] degrees, got {e}")));
            }
            let n = u64::from(self.azimuths) * self.elevations.len() as u64;
            if n != u64::from(self.views) {
                return Err(Error::field(
                    "views",
                    format!(
                        "an orbit has azimuths x elevations = {} x {} = {n} views, not {}",
                        self.azimuths,
                        self.elevations.len(),
                        self.views
                    ),
                ));
            }
        }
        if !(1..=MAX_VIEWS).contains(&self.views) {
            return Err(Error::field("views", format!("must be in 1..={MAX_VIEWS}, got {}", self.views)));
        }
        let [f0, f1] = self.fov_y_deg;
        if !(f0 > 0.0 && f1 < 180.0 && f0 <= f1) {
            return Err(Error::field("fov", format!("must be ordered degrees in (0, 180), got [{f0}, {f1}]")));
        }
        if let Some([d0, d1]) = self.distance {
            if !(d0 > 1.0 && d1.is_finite() && d0 <= d1) {
                return Err(Error::field(
                    "radius",
                    format!("must be ordered, finite and > 1 (outside the unit sphere), got [{d0}, {d1}]"),
                ));
            }
        }
        Ok(())
    }

    /// The views, in order. Every view draws four numbers from one
    /// [`SplitMix64`] seeded with `seed` (direction u, v; distance;
    /// field of view), whether its pattern and ranges use them or not, so
    /// view i's draws do not depend on the other options.
    pub fn generate(&self) -> Result<Vec<ViewPoint>> {
        self.validate()?;
        let mut rng = SplitMix64::new(self.seed);
        let n = self.views as usize;
        let golden_deg = 180.0 * (3.0 - 5f64.sqrt());
        let mut views = Vec::with_capacity(n);
        for i in 0..n {
            let (u, v, w, f) = (rng.next_unit(), rng.next_unit(), rng.next_unit(), rng.next_unit());
            let (azimuth, elevation) = match self.pattern {
                Pattern::Orbit => {
                    let ring = i / self.azimuths as usize;
                    let k = i % self.azimuths as usize;
                    (360.0 * k as f64 / f64::from(self.azimuths), f64::from(self.elevations[ring]))
                }
                Pattern::Fibonacci => {
                    let y = 1.0 - (2 * i + 1) as f64 / n as f64;
                    ((i as f64 * golden_deg) % 360.0, y.asin().to_degrees())
                }
                Pattern::Random => (360.0 * v, (2.0 * u - 1.0).asin().to_degrees()),
                Pattern::Hemisphere => (360.0 * v, u.asin().to_degrees()),
            };
            let lerp = |[a, b]: [f32; 2], t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t) as f32;
            let fov_y_deg = lerp(self.fov_y_deg, f);
            let distance = match self.distance {
                Some(range) => lerp(range, w),
                None => framing_distance(1.0, fov_y_deg),
            };
            views.push(ViewPoint { azimuth: azimuth as f32, elevation: elevation as f32, distance, fov_y_deg });
        }
        Ok(views)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(pattern: Pattern, views: u32) -> ViewSpec {
        ViewSpec {
            pattern,
            views,
            azimuths: 4,
            elevations: vec![0.0, 30.0],
            distance: None,
            fov_y_deg: [40.0, 40.0],
            seed: 7,
        }
    }

    #[test]
    fn splitmix64_matches_the_reference_outputs() {
        // Vigna's splitmix64.c seeded with 0: its first three outputs.
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(rng.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(rng.next_u64(), 0x06c4_5d18_8009_454f);
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_unit(), (0xe220_a839_7b1d_cdafu64 >> 11) as f64 / 9_007_199_254_740_992.0);
    }

    #[test]
    fn orbit_rings_are_evenly_spaced() {
        let views = spec(Pattern::Orbit, 8).generate().unwrap();
        let got: Vec<(f32, f32)> = views.iter().map(|v| (v.azimuth, v.elevation)).collect();
        let want = [0.0, 90.0, 180.0, 270.0];
        for (i, (az, el)) in got.iter().enumerate() {
            assert_eq!(*az, want[i % 4]);
            assert_eq!(*el, if i < 4 { 0.0 } else { 30.0 });
        }
        // The unit sphere fills 40 degrees: distance 1 / sin 20 degrees.
        assert!((views[0].distance - 1.0 / 20f32.to_radians().sin()).abs() < 1e-6);
        let err = spec(Pattern::Orbit, 9).generate().unwrap_err().to_string();
        assert_eq!(err, "views: an orbit has azimuths x elevations = 4 x 2 = 8 views, not 9");
    }

    #[test]
    fn fibonacci_heights_are_evenly_spaced() {
        let views = spec(Pattern::Fibonacci, 10).generate().unwrap();
        for (i, v) in views.iter().enumerate() {
            let y = v.elevation.to_radians().sin();
            assert!((y - (1.0 - (2 * i + 1) as f32 / 10.0)).abs() < 1e-6, "{i}: {y}");
        }
        // Azimuth steps of the golden angle, 137.5078 degrees, modulo 360.
        assert!((views[1].azimuth - 137.507_76).abs() < 1e-3);
        assert!((views[2].azimuth - 275.015_5).abs() < 1e-3);
    }

    #[test]
    fn the_same_seed_gives_the_same_views_and_another_seed_others() {
        let a = spec(Pattern::Random, 50).generate().unwrap();
        assert_eq!(a, spec(Pattern::Random, 50).generate().unwrap());
        let b = ViewSpec { seed: 8, ..spec(Pattern::Random, 50) }.generate().unwrap();
        assert_ne!(a, b);
        // A longer run starts with the same views.
        assert_eq!(a[..20], spec(Pattern::Random, 20).generate().unwrap()[..]);
    }

    #[test]
    fn random_views_cover_the_sphere_and_the_hemisphere_stays_up() {
        let n = 4000;
        let sphere = spec(Pattern::Random, n).generate().unwrap();
        let up = sphere.iter().filter(|v| v.elevation > 0.0).count() as f64 / f64::from(n);
        assert!((up - 0.5).abs() < 0.03, "{up}");
        // Uniform on the sphere: the mean of y = sin(el) is 0, of y^2 is 1/3.
        let y2: f64 = sphere.iter().map(|v| f64::from(v.elevation.to_radians().sin()).powi(2)).sum::<f64>() / 4000.0;
        assert!((y2 - 1.0 / 3.0).abs() < 0.02, "{y2}");
        let hemi = spec(Pattern::Hemisphere, n).generate().unwrap();
        assert!(hemi.iter().all(|v| v.elevation >= 0.0 && (0.0..360.0).contains(&v.azimuth)));
    }

    #[test]
    fn ranges_are_drawn_within_bounds_and_checked() {
        let s = ViewSpec { distance: Some([2.0, 3.0]), fov_y_deg: [30.0, 60.0], ..spec(Pattern::Random, 200) };
        let views = s.generate().unwrap();
        assert!(views.iter().all(|v| (2.0..=3.0).contains(&v.distance) && (30.0..=60.0).contains(&v.fov_y_deg)));
        assert!(views.iter().any(|v| v.distance > 2.9) && views.iter().any(|v| v.distance < 2.1));
        let bad = ViewSpec { distance: Some([0.5, 3.0]), ..s.clone() };
        assert!(bad.validate().unwrap_err().to_string().starts_with("radius: must be ordered"));
        let bad = ViewSpec { fov_y_deg: [60.0, 30.0], ..s };
        assert!(bad.validate().unwrap_err().to_string().starts_with("fov: must be ordered"));
    }
}
