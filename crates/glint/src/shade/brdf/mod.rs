//! The reflectance models, one file each, under one interface.
//!
//! Design rule: a BRDF sees one light at a time through [`LightGeometry`]
//! (the unit normal, viewer and light directions of every lane, their
//! `N.L` and `N.V`, the tangent frame) and the lanes' material, and returns
//! its [`Lobes`]: the weights by which the light loop
//! ([`super::equation`]) multiplies the material's products with the
//! light's colours. Everything the models share (the light's attenuation
//! and spot factor, OpenGL's `B_j` gate for light below the surface, the
//! ambient term) stays in the loop, so a new model is one new file here
//! and one arm in [`lobes`] (and one in [`pack`], for its parameters).
//! [`Brdf`] is a closed enum, matched once per light and block of lanes;
//! lanes of different models are lit one model at a time ([`BrdfLanes`]),
//! never through a trait object.
//!
//! The convention that ties a BRDF to OpenGL's lights: under a light of
//! colour `C` (its diffuse colour `D_j` for the diffuse lobe, its specular
//! colour `S_j` for the specular one) a BRDF `f_r` contributes `att spot pi
//! f_r(L, V) (N.L) C`. Lambert's `f_r = k_d / pi` gives OpenGL's diffuse
//! term `k_d D_j (N.L)` exactly. A lobe's weight is therefore `pi f_r
//! (N.L)`, divided by `k_d` or `k_s` when it is a [`Lobe::Weight`] on the
//! material's coefficient.

mod blinn_phong;
mod blinn_phong_normalized;
mod cook_torrance;
mod gooch;
mod lambert;
mod oren_nayar;
mod phong;
mod toon;
mod ward;

use glam::Vec3;

use crate::material::{Brdf, Material};
use crate::wide::{Lanes, V3};

use super::products::{MaterialLanes, PackedParams, ParamLanes, PARAM_COLORS, PARAM_NUMBERS};

/// One light as every lane sees it.
#[derive(Debug, Clone, Copy)]
pub struct LightGeometry<T> {
    /// Unit shading normal `N`.
    pub n: V3<T>,
    /// Unit vector towards the viewer `V`.
    pub v: V3<T>,
    /// Unit vector towards the light `L`.
    pub l: V3<T>,
    /// `N.L`, as the loop computed it for the gate.
    pub n_dot_l: T,
    /// `N.V` (computed once per block; zero for OpenGL's models, which do
    /// not read it).
    pub n_dot_v: T,
    /// Unit tangent `X` orthogonal to `N` (anisotropic models only; zero
    /// for the others).
    pub t: V3<T>,
    /// Unit bitangent `Y = N x X`.
    pub b: V3<T>,
}

/// What a model makes of one light's diffuse or specular colour.
#[derive(Debug, Clone, Copy)]
pub enum Lobe<T> {
    /// No lobe.
    Off,
    /// A weight on the material's coefficient times the light's colour
    /// (`k_d D_j`, `k_s S_j`), where the light is above the surface.
    Weight(T),
    /// A colour on the light's colour alone (`D_j`, `S_j`), where the
    /// light is above the surface: the lobe's own RGB reflectance (a
    /// Fresnel term per channel).
    Color(V3<T>),
    /// As [`Lobe::Color`], for every lane, lit from above or not (Gooch's
    /// tones, which shade the side turned away too).
    Everywhere(V3<T>),
}

/// What a model makes of one light, before the light's attenuation.
#[derive(Debug, Clone, Copy)]
pub struct Lobes<T> {
    /// The diffuse lobe, `Weight(N.L)` for Lambert's.
    pub diffuse: Lobe<T>,
    /// The specular lobe.
    pub specular: Lobe<T>,
}

/// The lobes of model `brdf` for light `g` at lanes of material `m` with
/// model parameters `q`.
#[inline(always)]
pub fn lobes<T: Lanes>(brdf: Brdf, g: &LightGeometry<T>, m: &MaterialLanes<T>, q: &ParamLanes<T>) -> Lobes<T> {
    match brdf {
        Brdf::BlinnPhong => blinn_phong::lobes(g, m),
        Brdf::Phong => phong::lobes(g, m),
        Brdf::Lambert => lambert::lobes(g),
        Brdf::BlinnPhongNormalized => blinn_phong_normalized::lobes(g, m),
        Brdf::CookTorrance => cook_torrance::lobes(g, m, q),
        Brdf::Ward => ward::lobes(g, q),
        Brdf::OrenNayar => oren_nayar::lobes(g, q),
        Brdf::Gooch => gooch::lobes(g, m, q),
        Brdf::Toon => toon::lobes(g, m, q),
    }
}

/// [`lobes`] for OpenGL's three models only (any other is lit as Lambert):
/// the inline loop of the common case then holds no other model's code.
#[inline(always)]
pub fn classic_lobes<T: Lanes>(brdf: Brdf, g: &LightGeometry<T>, m: &MaterialLanes<T>) -> Lobes<T> {
    match brdf {
        Brdf::BlinnPhong => blinn_phong::lobes(g, m),
        Brdf::Phong => phong::lobes(g, m),
        _ => lambert::lobes(g),
    }
}

/// Material `m`'s parameters for every model, in the slots each model's
/// `pack` fills, on an object of world-space tangent `tangent`.
pub fn pack(m: &Material, tangent: Vec3) -> PackedParams {
    let mut q = PackedParams { p: [0.0; PARAM_NUMBERS], c: [Vec3::ZERO; PARAM_COLORS], tangent };
    cook_torrance::pack(m, &mut q);
    ward::pack(m, &mut q);
    oren_nayar::pack(m, &mut q);
    gooch::pack(m, &mut q);
    toon::pack(m, &mut q);
    q
}

/// Whether model `brdf`'s diffuse lobe is Lambert's, `Weight(N.L)`: under
/// an area light it is then the polygon's exact form factor
/// ([`super::area`]) instead of a sum over the light's samples.
#[inline(always)]
pub fn lambert_diffuse(brdf: Brdf) -> bool {
    !matches!(brdf, Brdf::OrenNayar | Brdf::Gooch | Brdf::Toon)
}

/// Whether model `brdf` has a specular lobe.
#[inline(always)]
pub fn has_specular(brdf: Brdf) -> bool {
    !matches!(brdf, Brdf::Lambert | Brdf::OrenNayar)
}

/// Whether model `brdf`'s specular lobe is a [`Lobe::Weight`] on the
/// material's `k_s` (zero with it); Cook-Torrance's is a Fresnel colour.
#[inline(always)]
pub fn specular_scales_with_ks(brdf: Brdf) -> bool {
    brdf != Brdf::CookTorrance
}

/// Whether model `brdf` reads the tangent frame.
#[inline(always)]
pub fn needs_tangent(brdf: Brdf) -> bool {
    matches!(brdf, Brdf::CookTorrance | Brdf::Ward)
}

/// A flag of [`PackedParams`] (0 or 1) as a mask.
#[inline(always)]
pub(crate) fn flag<T: Lanes>(x: T) -> T::Mask {
    x.gt(T::splat(0.5))
}

/// What one white light of colour 1, unattenuated, adds at a point of
/// material `m` under model `brdf` (diffuse plus specular terms, as the
/// light loop's bracket adds them): at unit normal `n` and tangent `t`
/// (projected onto the surface), for unit `l` towards the light and `v`
/// towards the viewer. The scalar lanes of the light loop, with its gate:
/// nothing where `N.L <= 0`, except Gooch's tones ([`Lobe::Everywhere`]).
/// For every model, the reflectance functions and Gooch and toon alike.
pub fn response(m: &Material, brdf: Brdf, l: Vec3, v: Vec3, n: Vec3, t: Vec3) -> Vec3 {
    let lanes = MaterialLanes::<f32>::splat(m, 0);
    let q = ParamLanes::splat(&pack(m, t));
    let (nv, tv) = (V3::from_vec3(n), V3::from_vec3(t));
    let (t, b) = tangent_frame(nv, tv);
    let n_dot_l = n.dot(l);
    let lit = n_dot_l > 0.0;
    let g = LightGeometry { n: nv, v: V3::from_vec3(v), l: V3::from_vec3(l), n_dot_l, n_dot_v: n.dot(v), t, b };
    let lobes = lobes(brdf, &g, &lanes, &q);
    let part = |lobe: Lobe<f32>, k: Vec3| match lobe {
        Lobe::Weight(w) if lit => k * w,
        Lobe::Color(c) if lit => c.to_vec3(),
        Lobe::Everywhere(c) => c.to_vec3(),
        Lobe::Off | Lobe::Weight(_) | Lobe::Color(_) => Vec3::ZERO,
    };
    part(lobes.diffuse, m.diffuse) + part(lobes.specular, m.specular)
}

/// `f_r(L, V)` of material `m` under model `brdf` (no cosine), at unit
/// normal `n` and tangent `t` (projected onto the surface), for unit `l`
/// towards the light and `v` towards the viewer: the light loop's
/// [`response`] divided by `pi (N.L)`. Zero where `N.L <= 0`. `None` for the
/// models that are not reflectance functions (Gooch, toon).
pub fn reflectance(m: &Material, brdf: Brdf, l: Vec3, v: Vec3, n: Vec3, t: Vec3) -> Option<Vec3> {
    if !brdf.is_reflectance() {
        return None;
    }
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return Some(Vec3::ZERO);
    }
    Some(response(m, brdf, l, v, n, t) / (std::f32::consts::PI * n_dot_l))
}

/// The unit tangent and bitangent at unit normal `n` from the object's
/// tangent `t`: `t' = normalize(t - (t.n) n)`, `b = n x t'`. Where `t` is
/// (nearly) along `n`, a tangent from `n` alone stands in (Frisvad's
/// basis as Duff et al. 2017 revise it), so the frame is always
/// orthonormal.
#[inline(always)]
pub fn tangent_frame<T: Lanes>(n: V3<T>, t: V3<T>) -> (V3<T>, V3<T>) {
    let projected = t - n.scale(t.dot(n));
    let len2 = projected.dot(projected);
    let fine = len2.gt(T::splat(1e-8));
    let one = T::splat(1.0);
    let t = V3::select(fine, projected.scale(one / T::select(fine, len2, one).sqrt()), frame_about(n).0);
    (t, n.cross(t))
}

/// Two unit vectors completing unit `n` to a right-handed orthonormal
/// frame `(t, b, n)` from `n` alone: Frisvad's basis as Duff et al. 2017
/// revise it (no singularity; the sign of `n.z` picks the branch).
#[inline(always)]
pub fn frame_about<T: Lanes>(n: V3<T>) -> (V3<T>, V3<T>) {
    let (one, zero) = (T::splat(1.0), T::splat(0.0));
    let sign = T::select(n.z.ge(zero), one, -one);
    let a = -one / (sign + n.z);
    let c = n.x * n.y * a;
    (V3 { x: one + sign * n.x * n.x * a, y: sign * c, z: -sign * n.x }, V3 { x: c, y: sign + n.y * n.y * a, z: -n.y })
}

/// The model of every lane.
#[derive(Debug, Clone, Copy)]
pub enum BrdfLanes {
    /// One model for every lane (the common case).
    One(Brdf),
    /// The lanes of each model as bits (bit `i`: lane `i`), indexed by
    /// `Brdf as usize` (small to copy; made masks only where lit).
    Mixed([u32; Brdf::ALL.len()]),
}

#[cfg(test)]
mod tests;
