//! The physics of the reflectance models: reciprocity, energy (the white
//! furnace, by quadrature), closed forms at special angles, and the rules
//! of their parameters. Reference values are worked out from the papers'
//! equations, never taken from glint's output.

use glam::Vec3;

use super::{cook_torrance, reflectance};
use crate::material::{Brdf, BrdfParams, Distribution, Fresnel, Geometry, Material, WardForm};

const PI: f64 = std::f64::consts::PI;

/// A material of model `brdf` with `params`, diffuse `kd`, specular `ks`.
fn material(brdf: Brdf, params: BrdfParams, kd: f32, ks: f32, shininess: f32) -> Material {
    Material {
        diffuse: Vec3::splat(kd),
        specular: Vec3::splat(ks),
        shininess,
        brdf: Some(brdf),
        params,
        ..Material::default()
    }
}

/// The direction at polar angle `theta` and azimuth `phi` about +z.
fn dir(theta: f64, phi: f64) -> Vec3 {
    Vec3::new((theta.sin() * phi.cos()) as f32, (theta.sin() * phi.sin()) as f32, theta.cos() as f32)
}

fn f(m: &Material, l: Vec3, v: Vec3) -> Vec3 {
    reflectance(m, m.brdf.unwrap(), l, v, Vec3::Z, Vec3::X).unwrap()
}

/// Every physically based model, in the variants the furnace and
/// reciprocity must hold for, with `F = 1` (Schlick with `F0 = 1`) and no
/// diffuse lobe unless the model is diffuse.
fn physical() -> Vec<(String, Material)> {
    let d = BrdfParams::DEFAULT;
    let mut out = Vec::new();
    for distribution in [Distribution::Ggx, Distribution::Beckmann] {
        for geometry in [Geometry::Smith, Geometry::VCavity] {
            for alpha in [[0.3, 0.3], [0.6, 0.6], [1.0, 1.0], [0.3, 0.7]] {
                let p = BrdfParams { distribution, geometry, alpha, ..d };
                out.push((
                    format!("cook-torrance {distribution:?} {geometry:?} {alpha:?}"),
                    material(Brdf::CookTorrance, p, 0.0, 1.0, 0.0),
                ));
            }
        }
    }
    for alpha in [[0.3, 0.3], [0.5, 0.5], [0.3, 0.6]] {
        let p = BrdfParams { alpha, ward: WardForm::Gmd2010, ..d };
        out.push((format!("ward gmd2010 {alpha:?}"), material(Brdf::Ward, p, 0.0, 1.0, 0.0)));
    }
    for sigma in [0.0, 20.0, 45.0, 90.0] {
        out.push((format!("oren-nayar {sigma}"), material(Brdf::OrenNayar, BrdfParams { sigma, ..d }, 1.0, 0.0, 0.0)));
    }
    out.push(("blinn-phong-normalized n=0".into(), material(Brdf::BlinnPhongNormalized, d, 0.0, 1.0, 0.0)));
    out.push(("lambert".into(), material(Brdf::Lambert, d, 1.0, 0.0, 0.0)));
    out
}

/// `int f_r(l, v) cos(theta_l) dl` over the upper hemisphere: the midpoint
/// rule in `cos(theta)` and `phi` (`d omega = d cos d phi`).
fn albedo(m: &Material, v: Vec3, steps: usize) -> f64 {
    let mut sum = 0.0;
    for i in 0..steps {
        let u = (i as f64 + 0.5) / steps as f64;
        let theta = u.acos();
        for j in 0..steps {
            let phi = 2.0 * PI * (j as f64 + 0.5) / steps as f64;
            sum += f(m, dir(theta, phi), v).x as f64 * u;
        }
    }
    sum * 2.0 * PI / (steps * steps) as f64
}

#[test]
fn white_furnace_albedo_is_at_most_one() {
    for (name, m) in physical() {
        let mut at_normal = 0.0;
        for theta_v in [0.0f64, 30.0, 60.0, 80.0, 88.0] {
            let a = albedo(&m, dir(theta_v.to_radians(), 0.4), 300);
            assert!(a <= 1.0 + 1e-3, "{name} at {theta_v} degrees: albedo {a}");
            if theta_v == 0.0 {
                at_normal = a;
            }
        }
        // Not vacuous: light comes back (GGX at alpha 1 returns the least,
        // 1 - ln 2, see below).
        assert!(at_normal > 0.3, "{name}: albedo {at_normal} at normal incidence");
    }
}

#[test]
fn ggx_smith_at_alpha_one_returns_one_minus_ln_2_at_normal_incidence() {
    // alpha = 1: D = 1 / pi, G1(V = N) = 1, G1(L) = 2 u / (u + 1) with u =
    // N.L, so f = 1 / (2 pi (1 + u)) and the albedo is int_0^1 u / (1 + u)
    // du = 1 - ln 2.
    let p = BrdfParams { alpha: [1.0, 1.0], ..BrdfParams::DEFAULT };
    let a = albedo(&material(Brdf::CookTorrance, p, 0.0, 1.0, 0.0), Vec3::Z, 300);
    assert!((a - (1.0 - 2f64.ln())).abs() < 1e-4, "{a}");
}

#[test]
fn the_printed_1982_lobe_would_fail_the_furnace() {
    // At L = V = N with Beckmann: D = 1 / (pi m^2), G = 1, F = 1, so the
    // microfacet form gives f = D / 4. The 1982 paper as printed, R = F D G
    // / (pi (N.L)(N.V)) with D = exp(-tan^2 / m^2) / (m^2 cos^4), gives
    // 1 / (pi m^2) there: four times as much, which the furnace rejects.
    let m = material(
        Brdf::CookTorrance,
        BrdfParams {
            distribution: Distribution::Beckmann,
            geometry: Geometry::VCavity,
            alpha: [0.5, 0.5],
            ..BrdfParams::DEFAULT
        },
        0.0,
        1.0,
        0.0,
    );
    let ours = f(&m, Vec3::Z, Vec3::Z).x as f64;
    // At L = V = N: D = 1 / (pi m^2), G = 1, F = 1: f = D / 4.
    let expected = 1.0 / (PI * 0.25) / 4.0;
    assert!((ours - expected).abs() < 1e-5 * expected, "{ours} vs {expected}");
    // The printed form: D' = 1 / (m^2) (no pi), over pi (N.L)(N.V): f' =
    // 1 / (pi m^2), four times ours.
    let printed = 1.0 / (0.25 * PI);
    assert!((printed / ours - 4.0).abs() < 1e-4);
}

#[test]
fn physically_based_models_are_reciprocal() {
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut models = physical();
    let d = BrdfParams::DEFAULT;
    models.push((
        "cook-torrance gold".into(),
        material(
            Brdf::CookTorrance,
            BrdfParams { fresnel: Fresnel::conductor("Au").unwrap(), alpha: [0.2, 0.4], ..d },
            0.3,
            0.0,
            0.0,
        ),
    ));
    models.push((
        "ward1992".into(),
        material(Brdf::Ward, BrdfParams { ward: WardForm::Ward1992, alpha: [0.2, 0.3], ..d }, 0.3, 0.5, 0.0),
    ));
    models.push(("blinn-phong-normalized n=40".into(), material(Brdf::BlinnPhongNormalized, d, 0.3, 0.5, 40.0)));
    for (name, m) in models {
        for _ in 0..2000 {
            let (a, b) =
                (dir((next() * 0.98).acos(), 2.0 * PI * next()), dir((next() * 0.98).acos(), 2.0 * PI * next()));
            let (a, b) = (a.normalize(), b.normalize());
            let (ab, ba) = (f(&m, a, b), f(&m, b, a));
            let scale = ab.max_element().max(ba.max_element()).max(1e-6);
            assert!((ab - ba).abs().max_element() <= 2e-4 * scale, "{name}: f({a}, {b}) = {ab}, reversed {ba}");
        }
    }
}

#[test]
fn exact_fresnel_at_normal_incidence_and_for_a_dielectric() {
    // Normal incidence: ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2).
    for (n, k) in [(1.5f32, 0.0f32), (0.18299, 3.4242), (1.3456, 7.4746)] {
        let want = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        let got = cook_torrance::fresnel_exact(1.0f32, n, k);
        assert!((got - want).abs() < 1e-6, "{n} + {k}i: {got} vs {want}");
    }
    // Glass at 45 degrees from the Fresnel equations (Hecht 4.42, 4.43):
    // cos_t = sqrt(1 - sin^2 / n^2).
    let (n, c) = (1.5f64, 0.5f64.sqrt());
    let ct = (1.0 - (1.0 - c * c) / (n * n)).sqrt();
    let rs = ((c - n * ct) / (c + n * ct)).powi(2);
    let rp = ((n * c - ct) / (n * c + ct)).powi(2);
    let got = cook_torrance::fresnel_exact(c as f32, n as f32, 0.0) as f64;
    assert!((got - (rs + rp) / 2.0).abs() < 1e-6, "{got} vs {}", (rs + rp) / 2.0);
    // Grazing: everything reflects.
    assert!((cook_torrance::fresnel_exact(0.0f32, 1.5, 0.0) - 1.0).abs() < 1e-6);
}

#[test]
fn lambert_and_the_blinn_phong_family_under_the_convention() {
    // f_r = k_d / pi for Lambert; pi f_r (N.L) is then OpenGL's k_d (N.L).
    let d = BrdfParams::DEFAULT;
    let l = dir(0.7, 0.2);
    let v = dir(0.3, 2.0);
    let lambert = f(&material(Brdf::Lambert, d, 0.8, 0.0, 0.0), l, v).x as f64;
    assert!((lambert - 0.8 / PI).abs() < 1e-7);
    // Normalized Blinn-Phong: k_d / pi + k_s (n + 8) / (8 pi) (N.H)^n.
    let m = material(Brdf::BlinnPhongNormalized, d, 0.2, 0.5, 30.0);
    let h = (l + v).normalize();
    let want = 0.2 / PI + 0.5 * 38.0 / (8.0 * PI) * (h.z as f64).powf(30.0);
    let got = f(&m, l, v).x as f64;
    assert!((got - want).abs() < 1e-5 * want, "{got} vs {want}");
}

#[test]
fn oren_nayar_at_sigma_zero_is_lambert() {
    let m = material(Brdf::OrenNayar, BrdfParams::DEFAULT, 0.6, 0.0, 0.0);
    let got = f(&m, dir(0.9, 0.0), dir(1.1, 2.5)).x as f64;
    assert!((got - 0.6 / PI).abs() < 1e-7, "{got}");
}

#[test]
fn gooch_and_toon_have_no_reflectance() {
    let d = BrdfParams::DEFAULT;
    for b in [Brdf::Gooch, Brdf::Toon] {
        assert_eq!(reflectance(&material(b, d, 0.5, 0.5, 10.0), b, Vec3::Z, Vec3::Z, Vec3::Z, Vec3::X), None);
    }
}

/// Toon's rim: `rim = 0` adds no highlight anywhere, even where a smooth
/// normal has turned away from the viewer (`N.V < 0`); `rim = 0.3` gives
/// the full highlight `k_s` where `N.V < 0.3` and the light is above.
#[test]
fn toon_rim_zero_is_no_rim() {
    let l = dir(0.3, 0.0);
    // Away from the reflection of `l`: the highlight's band is 0 there.
    let grazing = dir(1.4, std::f64::consts::PI);
    let behind = Vec3::new(-0.2, 0.0, -0.1).normalize();
    for (rim, want) in [(0.0, [0.0, 0.0]), (0.3, [0.5, 0.5])] {
        let params = BrdfParams { rim, ..BrdfParams::DEFAULT };
        let m = material(Brdf::Toon, params, 0.0, 0.5, 10.0);
        for (v, w) in [grazing, behind].into_iter().zip(want) {
            let got = super::response(&m, Brdf::Toon, l, v, Vec3::Z, Vec3::X);
            assert_eq!(got, Vec3::splat(w), "rim {rim}, v {v}");
        }
    }
}

#[test]
fn every_new_field_is_checked_by_name() {
    let d = BrdfParams::DEFAULT;
    let bad = [
        (BrdfParams { alpha: [0.2, 0.0], ..d }, "alpha[1]"),
        (BrdfParams { alpha: [f32::NAN, 0.2], ..d }, "alpha[0]"),
        (
            BrdfParams { fresnel: Fresnel::Exact { ior: Vec3::new(1.5, -1.0, 1.5), extinction: Vec3::ZERO }, ..d },
            "ior[1]",
        ),
        (
            BrdfParams { fresnel: Fresnel::Exact { ior: Vec3::ONE, extinction: Vec3::new(0.0, 0.0, -1.0) }, ..d },
            "extinction[2]",
        ),
        (BrdfParams { sigma: -1.0, ..d }, "sigma"),
        (BrdfParams { cool: Vec3::new(0.0, f32::INFINITY, 0.0), ..d }, "cool"),
        (BrdfParams { warm: Vec3::NAN, ..d }, "warm"),
        (BrdfParams { gooch_alpha: f32::NAN, ..d }, "alpha"),
        (BrdfParams { gooch_beta: f32::INFINITY, ..d }, "beta"),
        (BrdfParams { toon_thresholds: [0.5, 0.4, 2.0, 2.0], toon_count: 2, ..d }, "thresholds[1]"),
        (BrdfParams { toon_count: 0, ..d }, "thresholds"),
        (BrdfParams { rim: 1.5, ..d }, "rim"),
    ];
    for (params, field) in bad {
        let err = Material { params, ..Material::default() }.validate().unwrap_err().to_string();
        assert!(err.starts_with(&format!("{field}:")), "{field}: {err}");
    }
    assert!(Material { params: d, ..Material::default() }.validate().is_ok());
    assert_eq!(BrdfParams::toon_bands(4).unwrap(), ([0.25, 0.5, 0.75, 2.0], 3));
    assert!(BrdfParams::toon_bands(1).unwrap_err().to_string().starts_with("bands:"));
    assert!(BrdfParams::toon_from_thresholds(&[0.3, 0.2]).unwrap_err().to_string().starts_with("thresholds[1]:"));
}

#[test]
fn metallic_roughness_maps_onto_cook_torrance() {
    let base = Vec3::new(0.9, 0.5, 0.1);
    let m = Material::metallic_roughness(base, 0.25, 0.5).unwrap();
    assert_eq!(m.brdf, Some(Brdf::CookTorrance));
    assert!((m.diffuse - base * 0.75).abs().max_element() < 1e-7);
    let f0 = Vec3::splat(0.04) * 0.75 + base * 0.25;
    assert!((m.specular - f0).abs().max_element() < 1e-7);
    assert_eq!(m.params.alpha, [0.25, 0.25]);
    assert_eq!(
        (m.params.distribution, m.params.geometry, m.params.fresnel),
        (Distribution::Ggx, Geometry::Smith, Fresnel::Schlick)
    );
    assert!(Material::metallic_roughness(base, 1.5, 0.5).unwrap_err().to_string().starts_with("metallic:"));
    assert!(Material::metallic_roughness(base, 0.5, 0.0).unwrap_err().to_string().starts_with("roughness:"));
}
