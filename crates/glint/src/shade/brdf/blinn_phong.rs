//! Blinn-Phong, OpenGL's model: Lambert's diffuse lobe and the highlight
//! `(N.H)^n` with `H = normalize(L + V)` (OpenGL 2.1, section 2.14.1).

use super::{LightGeometry, Lobe, Lobes};
use crate::shade::products::MaterialLanes;
use crate::wide::{self, Lanes};

/// Blinn-Phong's lobes: `N.L` and `(N.H)+^n`.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>) -> Lobes<T> {
    Lobes { diffuse: Lobe::Weight(g.n_dot_l), specular: Lobe::Weight(highlight(g, m)) }
}

/// `(N.H)+^n`, with `0^0 = 1` as OpenGL has it.
#[inline(always)]
pub fn highlight<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>) -> T {
    // (N.H)^n with H = (L + V) / |L + V|, as (N.(L + V))^2 / |L + V|^2 to the
    // power n / 2: the same value without the square root and the division
    // that normalizing H costs. Where N.(L + V) <= 0 (H = 0 included) the
    // power sees 0, as `pow` clamps N.H.
    let h = g.l + g.v;
    let n_dot_h = g.n.dot(h);
    let squared = T::keep(n_dot_h.gt(T::splat(0.0)), n_dot_h * n_dot_h / h.dot(h));
    wide::pow(squared, m.shininess * T::splat(0.5))
}
