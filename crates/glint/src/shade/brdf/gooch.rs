//! Gooch, Gooch, Shirley and Cohen 1998, "A Non-Photorealistic Lighting
//! Model for Automatic Technical Illustration": cool-to-warm tones plus the
//! Blinn-Phong highlight. Not a reflectance function.
//!
//! `k_cool = cool + alpha k_d`, `k_warm = warm + beta k_d` (the paper's
//! `k_blue = (0, 0, b)`, `k_yellow = (y, y, 0)`), blended by `t = (1 +
//! N.L) / 2` with the warm tone toward the light: `t k_warm + (1 - t)
//! k_cool`, as Real-Time Rendering, 4th ed., eq. 5.1 orients it. (The
//! paper's printed eq. 3 weights `k_cool` by `(1 + N.L) / 2`, which puts
//! the cool tone toward the light, against its own figures and text.)
//! Each light adds its tones times its diffuse colour, on the side turned
//! away from it too; the highlight `k_s S_j (N.H)^n` where it is above.

use super::{blinn_phong, LightGeometry, Lobe, Lobes};
use crate::material::Material;
use crate::shade::products::{MaterialLanes, PackedParams, ParamLanes};
use crate::wide::Lanes;

/// Its slots of [`PackedParams`]: numbers 9 and 10 (`alpha`, `beta`),
/// colours 2 and 3 (`cool`, `warm`).
pub fn pack(m: &Material, q: &mut PackedParams) {
    let p = &m.params;
    (q.p[9], q.p[10]) = (p.gooch_alpha, p.gooch_beta);
    (q.c[2], q.c[3]) = (p.cool, p.warm);
}

/// Gooch's lobes: the tones on `D_j` everywhere, the highlight on `k_s S_j`.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>, q: &ParamLanes<T>) -> Lobes<T> {
    let (cool, warm) = (q.c[2], q.c[3]);
    let k_cool = m.diffuse.mul_add(q.p[9], cool);
    let k_warm = m.diffuse.mul_add(q.p[10], warm);
    let t = (T::splat(1.0) + g.n_dot_l) * T::splat(0.5);
    let tones = (k_warm - k_cool).mul_add(t, k_cool);
    Lobes { diffuse: Lobe::Everywhere(tones), specular: Lobe::Weight(blinn_phong::highlight(g, m)) }
}
