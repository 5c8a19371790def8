//! Cook-Torrance: Lambert's `k_d / pi` plus the microfacet lobe
//! `f_s = D F G / (4 (N.L)(N.V))` (Cook and Torrance 1982, in the form of
//! Walter, Marschner, Li and Torrance 2007, eq. 20).
//!
//! The 1982 paper prints the lobe as `F D G / (pi (N.L)(N.V))` with a
//! Beckmann `D` that lacks its `1 / (pi alpha^2 cos^4)` normalization
//! (their eq. 4 is normalized differently from their eq. 3); taken as
//! printed, the white-furnace albedo comes out near 4. The form here has
//! a normalized `D` (the projected microfacet area integrates to 1), so
//! with `F = 1` the albedo is at most 1 (tested by quadrature).
//!
//! - `D`: GGX (Walter eq. 33, anisotropic as Heitz 2014 eq. 85) or
//!   Beckmann (Walter eq. 25; Heitz eq. 84), alpha `[ax, ay]` along the
//!   tangent and bitangent.
//! - `G`: separable Smith `G1(L) G1(V)` with the exact `Lambda` of each
//!   distribution (Walter eqs. 27, 34; Heitz eqs. 86, 87), or the 1982
//!   V-cavities `min(1, 2 (N.H)(N.V)/(V.H), 2 (N.H)(N.L)/(V.H))`.
//! - `F`: Schlick with `F0 = k_s`, or the exact Fresnel reflectance of a
//!   complex index `eta + i kappa` per channel (unpolarized; `kappa = 0`
//!   is a dielectric).
//!
//! Everything is written with the unnormalized half vector `H = L + V`:
//! `D` is homogeneous in `H`, so `|H|^4` stands in for the normalization.
//! Beckmann's `Lambda` needs `erfc`, taken from Abramowitz and Stegun
//! 7.1.26 (absolute error below 1.5e-7, so `G1` is within 1e-7).

use super::{flag, LightGeometry, Lobe, Lobes};
use crate::material::{Distribution, Fresnel, Geometry, Material};
use crate::shade::products::{MaterialLanes, PackedParams, ParamLanes};
use crate::wide::{self, Lanes, V3};

/// Its slots of [`PackedParams`]: numbers 0 to 5 `[ax, ay, beckmann,
/// v-cavity, exact Fresnel, anisotropic]` (flags 0 or 1, alpha and the
/// anisotropy flag shared with Ward), colours 0 and 1 `[eta, kappa]`.
pub fn pack(m: &Material, q: &mut PackedParams) {
    let p = &m.params;
    let [ax, ay] = p.alpha;
    let exact = match p.fresnel {
        Fresnel::Schlick => 0.0,
        Fresnel::Exact { ior, extinction } => {
            q.c[0] = ior;
            q.c[1] = extinction;
            1.0
        }
    };
    let beckmann = f32::from(p.distribution == Distribution::Beckmann);
    let v_cavity = f32::from(p.geometry == Geometry::VCavity);
    q.p[..6].copy_from_slice(&[ax, ay, beckmann, v_cavity, exact, f32::from(ax != ay)]);
}

/// `x^2`.
#[inline(always)]
fn sq<T: Lanes>(x: T) -> T {
    x * x
}

/// Whether any lane's flag is set, and whether any lane's is clear.
#[inline(always)]
fn set_and_clear<T: Lanes>(x: T) -> (bool, bool) {
    (T::any(flag(x)), T::any(flag(T::splat(1.0) - x)))
}

/// `alpha^2 tan^2 theta (cos theta)^2` of direction `w` with cosine `c`
/// (Heitz 2014's `alpha_o^2 tan^2 theta_o` times `cos^2`): `ax^2 (w.X)^2 +
/// ay^2 (w.Y)^2`, or `ax^2 (1 - c^2)` where isotropic.
#[inline(always)]
fn slope_term<T: Lanes>(g: &LightGeometry<T>, w: V3<T>, c: T, [ax, ay]: [T; 2], aniso: bool) -> T {
    if aniso {
        sq(ax * g.t.dot(w)) + sq(ay * g.b.dot(w))
    } else {
        sq(ax) * (T::splat(1.0) - c * c).max(T::splat(0.0))
    }
}

/// Beckmann's `1 + Lambda` for direction cosine `c` and slope term `s`
/// (`a = c / sqrt(s)`): `Lambda = (e^(-a^2) / (a sqrt(pi)) - erfc(a)) / 2`.
#[inline(always)]
fn beckmann_one_plus_lambda<T: Lanes>(c: T, s: T) -> T {
    let one = T::splat(1.0);
    // 1 / a, and a, where s > 0; s = 0 (the normal itself) has Lambda = 0.
    let positive = s.gt(T::splat(0.0));
    let inv_a = T::keep(positive, s.sqrt() / c);
    let a = c / T::select(positive, s.sqrt(), one);
    let t = one / T::splat(0.327_591_1).mul_add(a, one);
    let poly = t * T::splat(1.061_405_4)
        .mul_add(t, T::splat(-1.453_152))
        .mul_add(t, T::splat(1.421_413_8))
        .mul_add(t, T::splat(-0.284_496_74))
        .mul_add(t, T::splat(0.254_829_6));
    let e = T::keep(positive, wide::exp(-(a * a)));
    let lambda = T::splat(0.5) * e * inv_a.mul_add(T::splat(FRAC_1_SQRT_PI), -poly);
    one + lambda.max(T::splat(0.0))
}

/// `1 / sqrt(pi)` (std's constant of that name is not stable).
const FRAC_1_SQRT_PI: f32 = 0.564_189_6;

/// The exact Fresnel reflectance of one channel at cosine `c`, for index
/// `eta + i kappa` (unpolarized: the mean of `R_s` and `R_p`).
#[inline(always)]
pub fn fresnel_exact<T: Lanes>(c: T, eta: T, kappa: T) -> T {
    let zero = T::splat(0.0);
    let c2 = c * c;
    let s2 = (T::splat(1.0) - c2).max(zero);
    let t0 = eta * eta - kappa * kappa - s2;
    let a2b2 = t0.mul_add(t0, sq(eta * kappa) * T::splat(4.0)).sqrt();
    let a = ((a2b2 + t0) * T::splat(0.5)).max(zero).sqrt();
    let two_ac = T::splat(2.0) * a * c;
    let rs = (a2b2 - two_ac + c2) / (a2b2 + two_ac + c2);
    let u = a2b2 * c2 + s2 * s2;
    let w = two_ac * s2;
    let rp = rs * (u - w) / (u + w);
    T::splat(0.5) * (rs + rp)
}

/// Cook-Torrance's lobes: Lambert's `N.L`, and the colour `pi f_s (N.L)`
/// on the light's specular colour.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>, q: &ParamLanes<T>) -> Lobes<T> {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let alpha = [q.p[0], q.p[1]];
    let (nl, nv) = (g.n_dot_l, g.n_dot_v);
    let h = g.l + g.v;
    let hh = h.dot(h);
    let hn = g.n.dot(h);
    let front = T::and(hn.gt(zero), nv.gt(zero));
    // Where the lobe is zero, harmless values keep the arithmetic finite.
    let hn = T::select(front, hn, one);
    let nv = T::select(front, nv, one);
    let aniso = T::any(flag(q.p[5]));
    // Pi D: with unit H, 1 / (pi ax ay ((H.X/ax)^2 + (H.Y/ay)^2 + (H.N)^2)^2)
    // (GGX) or exp(-((H.X/ax)^2 + (H.Y/ay)^2) / (H.N)^2) / (pi ax ay
    // (H.N)^4) (Beckmann); with H = L + V, times |H|^4.
    let tangential = if aniso {
        sq(g.t.dot(h) / alpha[0]) + sq(g.b.dot(h) / alpha[1])
    } else {
        (hh - hn * hn).max(zero) / sq(alpha[0])
    };
    let hn2 = hn * hn;
    let scale = hh * hh / (alpha[0] * alpha[1]);
    let (beckmann, ggx) = set_and_clear(q.p[2]);
    let d_ggx = if ggx { scale / sq(tangential + hn2) } else { zero };
    let d = if beckmann {
        let d_beckmann = wide::exp(-(tangential / hn2)) * scale / (hn2 * hn2);
        T::select(flag(q.p[2]), d_beckmann, d_ggx)
    } else {
        d_ggx
    };
    // G / (4 (N.L)(N.V)).
    let (v_cavity, smith) = set_and_clear(q.p[3]);
    let mut vis = zero;
    if smith {
        let (sl, sv) = (slope_term(g, g.l, nl, alpha, aniso), slope_term(g, g.v, nv, alpha, aniso));
        // GGX: G1 = 2 c / (c + sqrt(c^2 + s)), so G / (4 (N.L)(N.V)) =
        // 1 / ((N.L + sqrt(..)) (N.V + sqrt(..))).
        let vis_ggx =
            if ggx { one / ((nl + nl.mul_add(nl, sl).sqrt()) * (nv + nv.mul_add(nv, sv).sqrt())) } else { zero };
        vis = if beckmann {
            let one_plus = beckmann_one_plus_lambda(nl, sl) * beckmann_one_plus_lambda(nv, sv);
            let vis_beckmann = T::splat(0.25) / (one_plus * nl * nv);
            T::select(flag(q.p[2]), vis_beckmann, vis_ggx)
        } else {
            vis_ggx
        };
    }
    let vh = g.v.dot(h);
    if v_cavity {
        let two_hn = T::splat(2.0) * hn;
        let g_v = one.min(two_hn * nv / vh).min(two_hn * nl / vh);
        vis = T::select(flag(q.p[3]), T::splat(0.25) * g_v / (nl * nv), vis);
    }
    // F at cos = V.H / |H|.
    let c = (vh / hh.sqrt()).max(zero).min(one);
    let (exact, schlick) = set_and_clear(q.p[4]);
    let mut f = V3 { x: zero, y: zero, z: zero };
    if schlick {
        let x = one - c;
        let x5 = sq(sq(x)) * x;
        let f0 = m.specular;
        f = V3 {
            x: (one - f0.x).mul_add(x5, f0.x),
            y: (one - f0.y).mul_add(x5, f0.y),
            z: (one - f0.z).mul_add(x5, f0.z),
        };
    }
    if exact {
        let (eta, kappa) = (q.c[0], q.c[1]);
        let e = V3 {
            x: fresnel_exact(c, eta.x, kappa.x),
            y: fresnel_exact(c, eta.y, kappa.y),
            z: fresnel_exact(c, eta.z, kappa.z),
        };
        f = V3::select(flag(q.p[4]), e, f);
    }
    let weight = T::keep(front, d * vis * nl);
    Lobes { diffuse: Lobe::Weight(g.n_dot_l), specular: Lobe::Color(f.scale(weight)) }
}
