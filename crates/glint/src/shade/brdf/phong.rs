//! Phong's original model: Lambert's diffuse lobe and the highlight
//! `(R.V)^n` with `R = 2 (N.L) N - L`, the mirror direction of `L`.

use super::{LightGeometry, Lobe, Lobes};
use crate::shade::products::MaterialLanes;
use crate::wide::{self, Lanes};

/// Phong's lobes: `N.L` and `(R.V)+^n`.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>) -> Lobes<T> {
    let r = g.n.scale(T::splat(2.0) * g.n_dot_l) - g.l;
    Lobes { diffuse: Lobe::Weight(g.n_dot_l), specular: Lobe::Weight(wide::pow(r.dot(g.v), m.shininess)) }
}
