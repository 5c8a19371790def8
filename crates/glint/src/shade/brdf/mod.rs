//! The reflectance models, one file each, under one interface.
//!
//! Design rule: a BRDF sees one light at a time through [`LightGeometry`]
//! (the unit normal, viewer and light directions of every lane and their
//! `N.L`) and the lanes' material, and returns its [`Lobes`]: the weights by
//! which the light loop ([`super::equation`]) multiplies the material's
//! products with the light's colours. Everything the models share (the
//! light's attenuation and spot factor, OpenGL's `B_j` gate for light below
//! the surface, the ambient term) stays in the loop, so a new model is one
//! new file here and one arm in [`lobes`]. [`Brdf`] is a closed enum,
//! matched once per light and block of lanes; lanes of different models are
//! lit one model at a time ([`BrdfLanes`]), never through a trait object.

mod blinn_phong;
mod lambert;
mod phong;

use crate::material::Brdf;
use crate::wide::{Lanes, V3};

use super::products::MaterialLanes;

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
}

/// What a model makes of one light, before the light's attenuation and
/// colour: the light adds `factor * diffuse * k_d D_j` and `factor *
/// specular * k_s S_j` where `N.L > 0`.
#[derive(Debug, Clone, Copy)]
pub struct Lobes<T> {
    /// The diffuse weight, `N.L` for Lambert's lobe.
    pub diffuse: T,
    /// The specular weight, or `None` for a model without a specular lobe.
    pub specular: Option<T>,
}

/// The lobes of model `brdf` for light `g` at lanes of material `m`.
#[inline(always)]
pub fn lobes<T: Lanes>(brdf: Brdf, g: &LightGeometry<T>, m: &MaterialLanes<T>) -> Lobes<T> {
    match brdf {
        Brdf::BlinnPhong => blinn_phong::lobes(g, m),
        Brdf::Phong => phong::lobes(g, m),
        Brdf::Lambert => lambert::lobes(g),
    }
}

/// The model of every lane.
#[derive(Debug, Clone, Copy)]
pub enum BrdfLanes<T: Lanes> {
    /// One model for every lane (the common case).
    One(Brdf),
    /// The lanes of each model, indexed by `Brdf as usize` (lanes of no
    /// model are empty).
    Mixed([T::Mask; Brdf::ALL.len()]),
}
