//! Cartoon shading: `N.L` and the Blinn-Phong highlight `(N.H)^n` in bands.
//! Not a reflectance function.
//!
//! With `k` thresholds `t_1 < ... < t_k` in (0, 1) (`thresholds`, or
//! `bands = k + 1` uniform ones, `t_i = i / (k + 1)`), a value `x` becomes
//! `#{i : x >= t_i} / k`: 0 below the first threshold, 1 from the last. The
//! diffuse term is `k_d D_j` times the band of `N.L`, the specular `k_s
//! S_j` times the band of `(N.H)^n`; with `rim = r > 0`, lanes with `N.V <
//! r` get the full highlight from every light above their surface (a
//! light rim along the silhouette).

use super::{blinn_phong, LightGeometry, Lobe, Lobes};
use crate::material::{Material, MAX_TOON_THRESHOLDS};
use crate::shade::products::{MaterialLanes, PackedParams, ParamLanes};
use crate::wide::Lanes;

/// Its slots of [`PackedParams`]: numbers 11 to 16, `[t_1, t_2, t_3, t_4,
/// 1 / k, rim]`, thresholds past the `k`th at 2 (never reached).
pub fn pack(m: &Material, q: &mut PackedParams) {
    let p = &m.params;
    let k = usize::from(p.toon_count).clamp(1, MAX_TOON_THRESHOLDS);
    let mut t = [2.0; MAX_TOON_THRESHOLDS];
    t[..k].copy_from_slice(&p.toon_thresholds[..k]);
    q.p[11..17].copy_from_slice(&[t[0], t[1], t[2], t[3], 1.0 / k as f32, p.rim]);
}

/// The band of `x` (`p`: the six toon slots).
#[inline(always)]
fn band<T: Lanes>(x: T, p: &[T]) -> T {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let count = p[..MAX_TOON_THRESHOLDS].iter().fold(zero, |n, &t| n + T::select(x.ge(t), one, zero));
    count * p[4]
}

/// Toon's lobes: bands of `N.L` and of the highlight.
#[inline(always)]
pub fn lobes<T: Lanes>(g: &LightGeometry<T>, m: &MaterialLanes<T>, q: &ParamLanes<T>) -> Lobes<T> {
    let p = &q.p[11..17];
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    // `rim = 0` (the default) is no rim, also where `N.V < 0` (smooth
    // normals turned away at the silhouette).
    let rim = T::select(T::and(p[5].gt(zero), p[5].gt(g.n_dot_v)), one, zero);
    let highlight = band(blinn_phong::highlight(g, m), p).max(rim);
    Lobes { diffuse: Lobe::Weight(band(g.n_dot_l, p)), specular: Lobe::Weight(highlight) }
}
