//! Oren and Nayar's rough diffuse surface, the qualitative model (Oren and
//! Nayar 1994, eq. 30): `f_r = k_d / pi (A + B max(0, cos(phi_i - phi_r))
//! sin(alpha) tan(beta))` with `A = 1 - 0.5 s / (s + 0.33)`, `B = 0.45 s /
//! (s + 0.09)`, `s = sigma^2` (radians), `alpha = max(theta_i, theta_r)`,
//! `beta = min(theta_i, theta_r)`.
//!
//! Without angles: `sin(theta_i) sin(theta_r) cos(phi_i - phi_r)` is the dot
//! product of `L` and `V` projected onto the surface, `L.V - (N.L)(N.V)`, and
//! `sin(alpha) tan(beta) = sin(theta_i) sin(theta_r) / cos(beta)` with
//! `cos(beta) = max(N.L, N.V)`.

use super::{LightGeometry, Lobe, Lobes};
use crate::material::Material;
use crate::shade::products::{PackedParams, ParamLanes};
use crate::wide::Lanes;

/// `A` and `B` of roughness `sigma` in degrees.
pub fn a_b(sigma_degrees: f32) -> (f32, f32) {
    let s = (sigma_degrees as f64).to_radians().powi(2);
    ((1.0 - 0.5 * s / (s + 0.33)) as f32, (0.45 * s / (s + 0.09)) as f32)
}

/// Its slots of [`PackedParams`]: numbers 7 and 8, `A` and `B`.
pub fn pack(m: &Material, q: &mut PackedParams) {
    (q.p[7], q.p[8]) = a_b(m.params.sigma);
}

/// Oren-Nayar's lobes: `(N.L) (A + B ...)` on `k_d D_j`, no specular.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, q: &ParamLanes<T>) -> Lobes<T> {
    let (a, b) = (q.p[7], q.p[8]);
    let (nl, nv) = (g.n_dot_l, g.n_dot_v);
    let projected = (-nl).mul_add(nv, g.l.dot(g.v)).max(T::splat(0.0));
    // N.L > 0 wherever the light loop keeps the lobe, so cos(beta) > 0.
    let cos_beta = nl.max(nv).max(T::splat(f32::MIN_POSITIVE));
    Lobes { diffuse: Lobe::Weight(nl * b.mul_add(projected / cos_beta, a)), specular: Lobe::Off }
}
