//! Lambert: the diffuse lobe alone, `f_r = k_d / pi`; with OpenGL's light
//! convention its term is `k_d D_j (N.L)`.

use super::{LightGeometry, Lobe, Lobes};
use crate::wide::Lanes;

/// Lambert's lobes: `N.L`, no specular.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>) -> Lobes<T> {
    Lobes { diffuse: Lobe::Weight(g.n_dot_l), specular: Lobe::Off }
}
