//! The illumination equation, term by term.
//!
//! The classic local illumination model in OpenGL's form (OpenGL 2.1, section
//! 2.14.1), evaluated per RGB channel:
//!
//! ```text
//! I = k_e + k_a A_global
//!     + sum_j att_j spot_j [ k_a A_j + B_j ( k_d D_j (N.L_j) + k_s S_j (N.H_j)+^n_s ) ]
//! ```
//!
//! Design rule: this module is the seam between the surface and the
//! lighting. The pipeline interpolates a [`Surface`] (one way, in
//! [`surface`]) and lights it through [`light`], the one entry point of
//! every path (vertices, faces, blocks of samples, single samples), so the
//! paths agree bit for bit by construction. Its parts, one concern a file:
//!
//! | file | what |
//! | --- | --- |
//! | [`lights`] | the scene's lights validated and sorted by kind ([`LightSet`]) |
//! | [`area`] | area lights: the exact Lambert term of a polygon, the samples over a light |
//! | [`products`] | a material in lanes, and each material's products with each light, once per scene |
//! | [`surface`] | the [`Surface`] lighting sees, the viewer, the interpolation of a triangle's corners |
//! | [`equation`] | the light loop: attenuation, spot, ambient, the `B_j` gate, the BRDF's lobes |
//! | [`terms`] | the four terms, kept apart so that each one's contribution can be seen (the term AOVs) |
//! | [`brdf`] | one file per reflectance model, under one interface |
//! | [`shadow`] | the occluders and a shadow ray's visibility |
//!
//! Lights are sorted by kind once and each kind is summed in its own loop;
//! the model is a closed enum matched once per light and block of lanes. No
//! per-fragment code branches on the kind of a light or calls through a
//! trait object.

pub mod area;
pub mod brdf;
pub mod equation;
pub mod lights;
pub mod products;
pub mod shadow;
pub mod surface;
pub mod terms;

pub use brdf::BrdfLanes;
pub use equation::{shade_fragment, shade_lanes};
pub use lights::{DirectionalSource, LightSet, PointSource, SpotSource};
pub use products::{
    with_color, LaneMaterials, LightProducts, LitMaterial, MaterialLanes, MaterialLightTable, PackedParams, ParamLanes,
};
pub use surface::{Surface, SurfaceCorners, Viewer};
pub use terms::{Terms, TermsLanes};

use crate::material::Brdf;
use crate::wide::isa::Isa;
use crate::wide::Lanes;

/// The equation at `surface` under `lights`: the one lighting entry point.
///
/// `brdf` is the model of every lane; `params` the scene's table of
/// model parameters ([`MaterialLanes::ids`] index it); `products` is the row of the scene's
/// [`MaterialLightTable`] when every lane has that one material unchanged
/// (its products are then loaded instead of multiplied, the same bits), or
/// `None`. Lanes of different models are lit one model at a time, out of
/// line (in `isa`'s instructions, as every caller's lanes are).
#[inline(always)]
pub fn light<I: Isa, T: Lanes>(
    isa: I,
    surface: &Surface<'_, T>,
    brdf: &BrdfLanes,
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    viewer: Viewer,
) -> TermsLanes<T> {
    let v = viewer.at(surface.position);
    match brdf {
        BrdfLanes::One(b) => shade_lanes(isa, surface, products, params, lights, *b, v),
        BrdfLanes::Mixed(bits) => light_mixed(isa, *surface, *bits, products, params, lights, v),
    }
}

/// [`light`] for lanes of several models: each model present lights every
/// lane, and keeps its own. Out of line: rare, and the inlined loop would
/// triple the code of every caller.
#[inline(never)]
fn light_mixed<I: Isa, T: Lanes>(
    isa: I,
    surface: Surface<'_, T>,
    bits: [u32; Brdf::ALL.len()],
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    v: crate::wide::V3<T>,
) -> TermsLanes<T> {
    isa.run(
        #[inline(always)]
        || light_mixed_in(isa, surface, bits, products, params, lights, v),
    )
}

/// The body of [`light_mixed`], inlined into its ISA's instructions.
#[inline(always)]
fn light_mixed_in<I: Isa, T: Lanes>(
    isa: I,
    surface: Surface<'_, T>,
    bits: [u32; Brdf::ALL.len()],
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    v: crate::wide::V3<T>,
) -> TermsLanes<T> {
    let mut out: Option<TermsLanes<T>> = None;
    for (b, bits) in Brdf::ALL.into_iter().zip(bits) {
        if bits == 0 {
            continue;
        }
        let t = shade_lanes(isa, &surface, products, params, lights, b, v);
        out = Some(match out {
            None => t,
            Some(o) => TermsLanes::select(T::mask_from_bits(bits), t, o),
        });
    }
    // A mixed block has lanes of at least two models.
    out.unwrap_or_else(|| shade_lanes(isa, &surface, products, params, lights, Brdf::ALL[0], v))
}
