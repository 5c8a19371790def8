//! Area lights made ready for shading: the polygon whose Lambert term is
//! exact, and the samples over the light that its specular lobe and its
//! shadows take.
//!
//! Design rule: the diffuse term of a Lambertian lobe under an area light
//! of radiance `C` is `k_d C F`, with `F = (1/pi) ∫ cos(theta) dω` over the
//! part of the light above the surface's horizon: the polygon's form
//! factor, in closed form (Lambert 1760; the edge sum of Baum, Rushmeier
//! and Winget 1989), with the polygon clipped to the horizon lane by lane
//! and no branch per lane ([`AreaSource::form_factor`]). A disk is the
//! regular [`DISK_EDGES`]-gon of the same area (its form factor is within
//! 1e-4 of the disk's; the tests measure it). What has no closed form here
//! (the specular lobes, the other diffuse models, the visible fraction of
//! a shadowed light) is summed over a fixed grid of `shadow_samples` points
//! of equal area on the light ([`AreaSource::samples`]), each a point light
//! of colour `C cos(theta_light) dA / (pi r^2)` in the light loop's
//! convention: deterministic, the same for every thread count.

use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use glam::Vec3;

use crate::light::{DiskLight, LightColor, RectLight};
use crate::wide::{Lanes, V3};

/// The edges of the polygon that stands for a disk light's outline.
pub const DISK_EDGES: usize = 32;

/// An area light ready for shading.
#[derive(Debug, Clone, PartialEq)]
pub struct AreaSource {
    /// The outline, in order (a rect's 4 corners; a disk's
    /// [`DISK_EDGES`]-gon of equal area).
    pub corners: Vec<Vec3>,
    /// The centre.
    pub centre: Vec3,
    /// Unit normal of the emitting side (`u x v`, or the disk's
    /// direction).
    pub normal: Vec3,
    /// Whether it emits on both sides.
    pub two_sided: bool,
    /// Its radiance as the light loop's colours: no ambient part, the
    /// radiance for the diffuse and the specular lobes.
    pub color: LightColor,
    /// Points of equal area on the light, one per cell of a grid.
    pub samples: Vec<Vec3>,
    /// `area / (pi * samples)`: a sample's factor is `cos(theta_light)`
    /// times this over `r^2`.
    pub sample_weight: f32,
    /// Whether it casts shadows.
    pub shadows: bool,
}

/// The grid of `n` cells closest to square: `(a, b)` with `a b = n`, `a <=
/// b`, `a` the largest divisor of `n` up to its square root.
pub fn grid(n: u32) -> (u32, u32) {
    let mut a = (n as f64).sqrt() as u32;
    while a > 1 && n % a != 0 {
        a -= 1;
    }
    let a = a.max(1);
    (a, n / a)
}

impl AreaSource {
    /// A rect light: corners `c -+ u/2 -+ v/2` in order; samples at the
    /// centres of a grid of `shadow_samples` cells, the longer side of the
    /// grid along the longer edge.
    pub fn rect(r: &RectLight) -> AreaSource {
        let (c, u, v) = (r.position, r.u, r.v);
        let corners = vec![c - 0.5 * u - 0.5 * v, c + 0.5 * u - 0.5 * v, c + 0.5 * u + 0.5 * v, c - 0.5 * u + 0.5 * v];
        let (short, long) = grid(r.shadow_samples);
        let (nu, nv) = if u.length_squared() >= v.length_squared() { (long, short) } else { (short, long) };
        let mut samples = Vec::with_capacity(r.shadow_samples as usize);
        for j in 0..nv {
            for i in 0..nu {
                let s = (i as f32 + 0.5) / nu as f32 - 0.5;
                let t = (j as f32 + 0.5) / nv as f32 - 0.5;
                samples.push(c + s * u + t * v);
            }
        }
        let cross = u.cross(v);
        let area = cross.length();
        AreaSource {
            corners,
            centre: c,
            normal: cross / area,
            two_sided: r.two_sided,
            color: radiance(r.color),
            sample_weight: area / (PI * samples.len() as f32),
            samples,
            shadows: r.shadows,
        }
    }

    /// A disk light: the [`DISK_EDGES`]-gon of the disk's area, and samples
    /// at the images of a grid's cell centres under Shirley and Chiu's
    /// concentric map (equal areas).
    pub fn disk(d: &DiskLight) -> AreaSource {
        let normal = crate::light::unit_direction(d.direction).unwrap_or(Vec3::Z);
        let (e1, e2) = normal.any_orthonormal_pair();
        let on_disk = |x: f32, y: f32| d.position + d.radius * (x * e1 + y * e2);
        let k = DISK_EDGES as f64;
        let equal_area = (2.0 * std::f64::consts::PI / (k * (2.0 * std::f64::consts::PI / k).sin())).sqrt();
        let corners = (0..DISK_EDGES)
            .map(|i| {
                let phi = 2.0 * std::f64::consts::PI * i as f64 / k;
                on_disk((equal_area * phi.cos()) as f32, (equal_area * phi.sin()) as f32)
            })
            .collect();
        let (a, b) = grid(d.shadow_samples);
        let mut samples = Vec::with_capacity(d.shadow_samples as usize);
        for j in 0..a {
            for i in 0..b {
                let x = 2.0 * (i as f32 + 0.5) / b as f32 - 1.0;
                let y = 2.0 * (j as f32 + 0.5) / a as f32 - 1.0;
                let (r, phi) =
                    if x.abs() > y.abs() { (x, FRAC_PI_4 * y / x) } else { (y, FRAC_PI_2 - FRAC_PI_4 * x / y) };
                samples.push(on_disk(r * phi.cos(), r * phi.sin()));
            }
        }
        AreaSource {
            corners,
            centre: d.position,
            normal,
            two_sided: d.two_sided,
            color: radiance(d.color),
            sample_weight: d.radius * d.radius / samples.len() as f32,
            samples,
            shadows: d.shadows,
        }
    }

    /// Per lane, whether `p` is on a side the light emits to.
    #[inline(always)]
    pub fn faces<T: Lanes>(&self, p: V3<T>) -> T::Mask {
        let height = (p - V3::splat(self.centre)).dot(V3::splat(self.normal));
        if self.two_sided {
            T::splat(0.0).ge(T::splat(0.0))
        } else {
            height.gt(T::splat(0.0))
        }
    }

    /// `cos(theta)` at the light of the unit direction `l` from a point
    /// towards it (negative where the light faces away).
    #[inline(always)]
    pub fn cos_at_light<T: Lanes>(&self, l: V3<T>) -> T {
        let c = -l.dot(V3::splat(self.normal));
        if self.two_sided {
            c.max(-c)
        } else {
            c
        }
    }

    /// The form factor `F = (1/pi) ∫ max(N.L, 0) dω` of the light's
    /// polygon at points `p` of unit normal `n`, in `[0, 1]`; zero where
    /// `p` is behind a one-sided light. The polygon is clipped to each
    /// lane's horizon: an edge with both ends below adds nothing, an edge
    /// that crosses is cut where it crosses, and the cut points are joined
    /// by an edge in the horizon plane.
    #[inline(always)]
    pub fn form_factor<T: Lanes>(&self, p: V3<T>, n: V3<T>) -> T {
        let (zero, one, half) = (T::splat(0.0), T::splat(1.0), T::splat(0.5));
        let above = |h: T| T::select(h.gt(zero), one, zero);
        let last = V3::splat(self.corners[self.corners.len() - 1]) - p;
        let (mut a, mut ha) = (last, n.dot(last));
        let (mut sum, mut crossings) = (zero, zero);
        let (mut exit, mut entry) = (V3 { x: zero, y: zero, z: zero }, V3 { x: zero, y: zero, z: zero });
        for &corner in &self.corners {
            let b = V3::splat(corner) - p;
            let hb = n.dot(b);
            let (fa, fb) = (above(ha), above(hb));
            let step = fa - fb;
            let crosses = (step * step).gt(half);
            let x = a + (b - a).scale(ha / T::select(crosses, ha - hb, one));
            let from = V3::select(ha.gt(zero), a, x);
            let to = V3::select(hb.gt(zero), b, x);
            sum = sum + T::keep((fa + fb).gt(half), edge(from, to, n));
            exit = V3::select(step.gt(half), x, exit);
            entry = V3::select((-step).gt(half), x, entry);
            crossings = crossings + step * step;
            (a, ha) = (b, hb);
        }
        sum = sum + T::keep(crossings.gt(half), edge(exit, entry, n));
        let f = sum.max(-sum) * T::splat(0.5 / PI);
        T::keep(self.faces(p), f)
    }
}

/// The light loop's colours of radiance `c`.
fn radiance(c: Vec3) -> LightColor {
    LightColor { ambient: Vec3::ZERO, diffuse: c, specular: c }
}

/// One edge's part of the polygon sum: the angle the edge `a -> b`
/// subtends at the origin times the cosine of its plane's normal with `n`.
#[inline(always)]
fn edge<T: Lanes>(a: V3<T>, b: V3<T>, n: V3<T>) -> T {
    let c = a.cross(b);
    let s = c.dot(c).sqrt();
    let theta = atan2_upper(s, a.dot(b));
    let ok = s.gt(T::splat(0.0));
    T::keep(ok, theta * n.dot(c) / T::select(ok, s, T::splat(1.0)))
}

/// `atan2(y, x)` for `y >= 0`, in `[0, pi]`, for any number of lanes:
/// reduced to `|z| <= tan(pi/8)` and the odd series to `z^15`, whose
/// truncation error is below `2e-8`.
#[inline(always)]
pub fn atan2_upper<T: Lanes>(y: T, x: T) -> T {
    let ax = x.max(-x);
    let (lo, hi) = (y.min(ax), y.max(ax));
    let zero = T::splat(0.0);
    let t = lo / T::select(hi.gt(zero), hi, T::splat(1.0));
    let big = t.gt(T::splat(0.414_213_57));
    let z = T::select(big, (t - T::splat(1.0)) / (t + T::splat(1.0)), t);
    let z2 = z * z;
    let mut poly = T::splat(-1.0 / 15.0);
    for c in [1.0 / 13.0, -1.0 / 11.0, 1.0 / 9.0, -1.0 / 7.0, 1.0 / 5.0, -1.0 / 3.0, 1.0] {
        poly = poly.mul_add(z2, T::splat(c));
    }
    let a = T::select(big, T::splat(FRAC_PI_4), zero) + z * poly;
    let a = T::select(y.gt(ax), T::splat(FRAC_PI_2) - a, a);
    T::select(ax.gt(x), T::splat(PI) - a, a)
}

#[cfg(test)]
mod tests {
    //! The form factor against independent values: the on-axis disk's
    //! `r^2 / (r^2 + d^2)` (a hand calculation), and a float64 sum over a
    //! fine grid of the light's area of `cos cos' / (pi r^2)` for lights
    //! that cross the horizon or lie at an angle.

    use super::*;

    fn rect(position: Vec3, u: Vec3, v: Vec3, two_sided: bool) -> AreaSource {
        AreaSource::rect(&RectLight { shadows: false, position, u, v, color: Vec3::ONE, two_sided, shadow_samples: 16 })
    }

    fn disk(position: Vec3, direction: Vec3, radius: f32) -> AreaSource {
        AreaSource::disk(&DiskLight {
            shadows: false,
            position,
            direction,
            radius,
            color: Vec3::ONE,
            two_sided: false,
            shadow_samples: 16,
        })
    }

    fn ff(a: &AreaSource, p: Vec3, n: Vec3) -> f32 {
        a.form_factor(V3::<f32>::from_vec3(p), V3::from_vec3(n))
    }

    /// `(1/pi) ∫ max(n.l, 0) max(cos', 0) / r^2 dA` over the parallelogram
    /// `c + s u + t v` (or the disk of radius `radius` when given), by the
    /// midpoint rule on a 2000 x 2000 grid in float64.
    fn numeric(c: Vec3, u: Vec3, v: Vec3, disk_radius: Option<f64>, p: Vec3, n: Vec3, light_n: Vec3) -> f64 {
        let k = 2000;
        let (c, u, v, p, n, ln) =
            (c.as_dvec3(), u.as_dvec3(), v.as_dvec3(), p.as_dvec3(), n.as_dvec3(), light_n.as_dvec3());
        let cell = u.cross(v).length() / (k * k) as f64;
        let mut sum = 0.0;
        for j in 0..k {
            for i in 0..k {
                let s = (i as f64 + 0.5) / k as f64 - 0.5;
                let t = (j as f64 + 0.5) / k as f64 - 0.5;
                if let Some(r) = disk_radius {
                    let (x, y) = (s * u.length(), t * v.length());
                    if x * x + y * y > r * r {
                        continue;
                    }
                }
                let d = c + s * u + t * v - p;
                let r2 = d.length_squared();
                let l = d / r2.sqrt();
                let cos = n.dot(l).max(0.0);
                let cos_light = (-l.dot(ln)).max(0.0);
                sum += cos * cos_light / r2 * cell;
            }
        }
        sum / std::f64::consts::PI
    }

    #[test]
    fn atan2_matches_the_library_over_the_upper_half_plane() {
        let mut worst = 0.0f64;
        for i in 0..=400 {
            let phi = std::f64::consts::PI * i as f64 / 400.0;
            for r in [1e-3, 1.0, 7.5] {
                let (y, x) = ((r * phi.sin()).max(0.0) as f32, (r * phi.cos()) as f32);
                let got = atan2_upper(y, x) as f64;
                worst = worst.max((got - (y as f64).atan2(x as f64)).abs());
            }
        }
        assert!(worst < 5e-7, "worst {worst}");
    }

    #[test]
    fn a_disk_on_its_axis_gives_r2_over_r2_plus_d2() {
        // A disk of radius r facing a parallel receiver at distance d: F =
        // r^2 / (r^2 + d^2) (Howell's catalogue, B-13); here 1 / 5.
        let a = disk(Vec3::new(0.0, 2.0, 0.0), Vec3::NEG_Y, 1.0);
        let f = ff(&a, Vec3::ZERO, Vec3::Y);
        assert!((f - 0.2).abs() < 1e-4, "{f}");
        // Behind a one-sided light: nothing.
        assert_eq!(ff(&a, Vec3::new(0.0, 3.0, 0.0), Vec3::NEG_Y), 0.0);
    }

    #[test]
    fn a_huge_rect_above_is_the_whole_hemisphere() {
        // u x v = x x z = -y: facing down, towards the point.
        let a = rect(Vec3::new(0.0, 1.0, 0.0), Vec3::new(1e4, 0.0, 0.0), Vec3::new(0.0, 0.0, 1e4), false);
        let f = ff(&a, Vec3::ZERO, Vec3::Y);
        assert!((f - 1.0).abs() < 1e-3, "{f}");
    }

    #[test]
    fn clipped_and_tilted_polygons_match_numeric_integration() {
        // (light centre, u, v, receiver normal): a light straddling the
        // horizon (clipped), one tilted, one beside and above.
        let cases = [
            (Vec3::new(0.0, 0.0, -2.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0), Vec3::Y),
            (Vec3::new(0.5, 1.5, -1.0), Vec3::new(1.0, 0.0, 0.3), Vec3::new(0.0, 0.8, 0.6), Vec3::new(0.0, 0.6, 0.8)),
            (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.5), Vec3::new(-0.7, 0.7, 0.0), Vec3::Y),
        ];
        for (c, u, v, n) in cases {
            for two_sided in [false, true] {
                let a = rect(c, u, v, two_sided);
                let n = n.normalize();
                let mut want = numeric(c, u, v, None, Vec3::ZERO, n, a.normal);
                if two_sided {
                    want += numeric(c, u, v, None, Vec3::ZERO, n, -a.normal);
                }
                let got = ff(&a, Vec3::ZERO, n) as f64;
                assert!((got - want).abs() < 2e-5 + 1e-4 * want, "{c} {u} {v} {n} {two_sided}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn the_disk_polygon_is_within_1e_4_of_the_disk() {
        // A disk in the plane z = -2 facing +z, seen from points near and
        // far, tilted and straddling their horizon.
        let a = disk(Vec3::new(0.0, 0.0, -2.0), Vec3::Z, 1.5);
        let (u, v) = (Vec3::new(3.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0));
        let (e1, e2) = Vec3::Z.any_orthonormal_pair();
        assert!((e1.cross(e2) - Vec3::Z).length() < 1e-6);
        for (p, n) in [
            (Vec3::ZERO, Vec3::NEG_Z),
            (Vec3::new(1.0, 0.5, -1.5), Vec3::new(0.3, 0.0, -1.0)),
            (Vec3::new(0.2, -0.4, -1.0), Vec3::X),
            (Vec3::new(3.0, 0.0, 1.0), Vec3::new(-1.0, 0.0, -1.0)),
        ] {
            let n = n.normalize();
            let want = numeric(a.centre, u, v, Some(1.5), p, n, a.normal);
            let got = ff(&a, p, n) as f64;
            assert!((got - want).abs() < 1e-4, "{p} {n}: {got} vs {want}");
        }
    }

    #[test]
    fn lanes_agree_with_one_lane_bit_for_bit() {
        use crate::wide::f32x8;
        let a = rect(Vec3::new(0.3, 1.0, -0.2), Vec3::new(1.0, 0.2, 0.0), Vec3::new(0.0, 0.3, 1.2), false);
        let points: [Vec3; 8] = std::array::from_fn(|i| Vec3::new(i as f32 * 0.3 - 1.0, 0.1 * i as f32, 0.2));
        let normals: [Vec3; 8] = std::array::from_fn(|i| Vec3::new(0.1 * i as f32 - 0.4, 1.0, 0.3).normalize());
        let lanes = |f: &dyn Fn(usize) -> Vec3| V3 {
            x: f32x8::from_lanes(|i| f(i).x),
            y: f32x8::from_lanes(|i| f(i).y),
            z: f32x8::from_lanes(|i| f(i).z),
        };
        let wide = a.form_factor(lanes(&|i| points[i]), lanes(&|i| normals[i]));
        for i in 0..8 {
            assert_eq!(wide.lane(i).to_bits(), ff(&a, points[i], normals[i]).to_bits(), "lane {i}");
        }
    }

    #[test]
    fn samples_cover_the_light_in_equal_cells() {
        assert_eq!(grid(64), (8, 8));
        assert_eq!(grid(32), (4, 8));
        assert_eq!(grid(7), (1, 7));
        let a = AreaSource::rect(&RectLight {
            shadows: false,
            position: Vec3::ZERO,
            u: Vec3::new(4.0, 0.0, 0.0),
            v: Vec3::new(0.0, 0.0, 1.0),
            color: Vec3::ONE,
            two_sided: false,
            shadow_samples: 32,
        });
        assert_eq!(a.samples.len(), 32);
        // The longer side of the 4 x 8 grid runs along the longer edge, u.
        let xs: std::collections::BTreeSet<i32> = a.samples.iter().map(|s| (s.x * 1000.0) as i32).collect();
        assert_eq!(xs.len(), 8);
        let d = AreaSource::disk(&DiskLight {
            shadows: false,
            position: Vec3::ZERO,
            direction: Vec3::Y,
            radius: 2.0,
            color: Vec3::ONE,
            two_sided: false,
            shadow_samples: 64,
        });
        assert!(d.samples.iter().all(|s| s.length() < 2.0 && s.y.abs() < 1e-6));
        // Equal areas: the samples' mean squared radius is near the disk's,
        // r^2 / 2 = 2; an 8 x 8 grid's cell centres give 2 (1 - 1/32) (by
        // hand: the mean of max(|x|, |y|)^2 over the centres is 496 / 1024).
        let mean_r2: f32 = d.samples.iter().map(|s| s.length_squared()).sum::<f32>() / d.samples.len() as f32;
        assert!((mean_r2 - 4.0 * 496.0 / 1024.0).abs() < 1e-4, "{mean_r2}");
    }
}
