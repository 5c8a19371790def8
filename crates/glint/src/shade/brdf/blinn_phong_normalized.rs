//! Blinn-Phong with the highlight normalized for energy: `f_r = k_d / pi +
//! k_s (n + 8) / (8 pi) (N.H)^n` (the normalization of Akenine-Moeller,
//! Haines and Hoffman, Real-Time Rendering, 3rd ed., eq. 7.49; at `n = 0`
//! the highlight is the Lambertian `k_s / pi`).

use super::{blinn_phong, LightGeometry, Lobe, Lobes};
use crate::shade::products::MaterialLanes;
use crate::wide::Lanes;

/// The lobes: `N.L` and `pi f_s (N.L) / k_s = (n + 8) / 8 (N.H)^n (N.L)`.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>) -> Lobes<T> {
    let scale = (m.shininess + T::splat(8.0)) * T::splat(0.125);
    Lobes { diffuse: Lobe::Weight(g.n_dot_l), specular: Lobe::Weight(blinn_phong::highlight(g, m) * scale * g.n_dot_l) }
}
