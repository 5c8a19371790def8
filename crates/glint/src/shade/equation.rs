//! The light loop: OpenGL's bracket for every light, kinds summed apart.

use glam::Vec3;

use crate::light::LightColor;
use crate::material::{Brdf, Material};
use crate::wide::isa::{kernel, Isa};
use crate::wide::{Lanes, V3};

use super::area::AreaSource;
use super::brdf::{self, BrdfLanes, LightGeometry, Lobe, Lobes};
use super::surface::{Surface, Viewer};

use super::lights::{within_range, LightSet};
use super::products::{LightProducts, MaterialLanes, PackedParams, ParamLanes};
use super::shadow::Occluders;
use super::terms::{Terms, TermsLanes};

/// The per-block quantities a model's lobes read besides the light: `N.V`
/// and the tangent frame (zero for OpenGL's models, which read neither).
#[derive(Debug, Clone, Copy)]
struct BlockGeometry<T> {
    n_dot_v: T,
    t: V3<T>,
    b: V3<T>,
}

/// Where a light's lobes come from: a trait with an always-inlined method
/// (a closure here was compiled as a call per light).
trait LobeSource<T> {
    fn lobes(&self, g: &LightGeometry<T>) -> Lobes<T>;
}

/// OpenGL's models ([`brdf::classic_lobes`]).
struct Classic<'a, T> {
    model: Brdf,
    m: &'a MaterialLanes<T>,
}

impl<T: Lanes> LobeSource<T> for Classic<'_, T> {
    #[inline(always)]
    fn lobes(&self, g: &LightGeometry<T>) -> Lobes<T> {
        brdf::classic_lobes(self.model, g, self.m)
    }
}

/// Any model, with the lanes' parameters ([`brdf::lobes`]).
struct Any<'a, T> {
    model: Brdf,
    m: &'a MaterialLanes<T>,
    q: &'a ParamLanes<T>,
}

impl<T: Lanes> LobeSource<T> for Any<'_, T> {
    #[inline(always)]
    fn lobes(&self, g: &LightGeometry<T>) -> Lobes<T> {
        brdf::lobes(self.model, g, self.m, self.q)
    }
}

/// A shadowing light's ray from the lanes' points: the occluders, and the
/// distance to the light (`None`: a directional light, no end).
#[derive(Clone, Copy)]
struct ShadowRay<'a, T> {
    occluders: &'a Occluders,
    p: V3<T>,
    distance: Option<T>,
}

/// The bracket of the equation for one light, scaled by `factor = att * spot`
/// (zero where the light does not reach), added into `terms`. The
/// coefficient products `k_a A_j`, `k_d D_j`, `k_s S_j` come from
/// `products` when the lanes share one material, else lane by lane. With
/// `shadow`, the diffuse and specular terms are scaled by the light's
/// visibility too (traced only in lanes the light reaches); the ambient one
/// never is.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_light<T: Lanes>(
    terms: &mut TermsLanes<T>,
    m: &MaterialLanes<T>,
    lobes: &impl LobeSource<T>,
    products: Option<&LightProducts>,
    model: Brdf,
    [n, v]: [V3<T>; 2],
    block: &BlockGeometry<T>,
    l: V3<T>,
    color: &LightColor,
    factor: T,
    shadow: Option<ShadowRay<'_, T>>,
) {
    let zero = T::splat(0.0);
    // The same f32 products either way, so the same bits.
    let product = kernel(
        #[inline(always)]
        |k: usize, coefficient: V3<T>, light: Vec3| match products {
            Some(p) => V3::splat(p[k]),
            None => coefficient * V3::splat(light),
        },
    );
    // Most lights have no ambient part: adding its zero would change nothing.
    if color.ambient != Vec3::ZERO {
        terms.ambient = product(0, m.ambient, color.ambient).mul_add(factor, terms.ambient);
    }
    let n_dot_l = n.dot(l);
    // B_j: no diffuse or specular from a light below the surface. Where no
    // lane is lit, both terms would add exact zeros: skip them (except for
    // Gooch's tones, which shade the far side too).
    let lit = n_dot_l.gt(zero);
    if !T::any(lit) && model != Brdf::Gooch {
        return;
    }
    // Multiplying by a visibility of 1 changes no bit: lanes in light keep
    // the values of an unshadowed light.
    let factor = match shadow {
        Some(s) => factor * s.occluders.visibility(s.p, l, s.distance, T::and(lit, factor.gt(zero))),
        None => factor,
    };
    let g = LightGeometry { n, v, l, n_dot_l, n_dot_v: block.n_dot_v, t: block.t, b: block.b };
    let lobes = lobes.lobes(&g);
    let add = kernel(
        #[inline(always)]
        |sum: V3<T>, lobe: Lobe<T>, k: usize, coefficient: V3<T>, light: Vec3| match lobe {
            Lobe::Off => sum,
            Lobe::Weight(w) => product(k, coefficient, light).mul_add(T::keep(lit, factor * w), sum),
            Lobe::Color(c) => (c * V3::splat(light)).mul_add(T::keep(lit, factor), sum),
            Lobe::Everywhere(c) => (c * V3::splat(light)).mul_add(factor, sum),
        },
    );
    terms.diffuse = add(terms.diffuse, lobes.diffuse, 1, m.diffuse, color.diffuse);
    terms.specular = add(terms.specular, lobes.specular, 2, m.specular, color.specular);
}

/// The coefficient product `k_a A_j`, `k_d D_j` or `k_s S_j` (`k` = 0, 1,
/// 2): loaded from `products` when the lanes share one material, else
/// multiplied lane by lane; the same f32 products either way, so the same
/// bits.
#[inline(always)]
fn product_of<T: Lanes>(products: Option<&LightProducts>, k: usize, coefficient: V3<T>, light: Vec3) -> V3<T> {
    match products {
        Some(p) => V3::splat(p[k]),
        None => coefficient * V3::splat(light),
    }
}

/// `sum` plus one lobe of one light, scaled by `factor`: a
/// [`Lobe::Weight`] on the coefficient's `product` with the light's colour
/// (`k_d D_j`), a colour on the light's colour alone; both only where
/// `lit`, except [`Lobe::Everywhere`].
#[inline(always)]
fn add_lobe<T: Lanes>(
    sum: V3<T>,
    lobe: Lobe<T>,
    product: impl FnOnce() -> V3<T>,
    light: Vec3,
    lit: T::Mask,
    factor: T,
) -> V3<T> {
    match lobe {
        Lobe::Off => sum,
        Lobe::Weight(w) => product().mul_add(T::keep(lit, factor * w), sum),
        Lobe::Color(c) => (c * V3::splat(light)).mul_add(T::keep(lit, factor), sum),
        Lobe::Everywhere(c) => (c * V3::splat(light)).mul_add(factor, sum),
    }
}

/// The bracket of the equation for one area light, added into `terms`
/// (the design of [`super::area`]). A Lambertian diffuse lobe is `k_d C F`,
/// `F` the light's exact form factor, times the light's visible fraction
/// when it casts shadows (the samples' visibility weighted by their
/// Lambert terms). Every other lobe is the sum over the light's samples,
/// each a point light of factor `cos(theta_light) dA / (pi r^2)` and its
/// own visibility.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_area_light<T: Lanes>(
    terms: &mut TermsLanes<T>,
    m: &MaterialLanes<T>,
    lobes: &impl LobeSource<T>,
    products: Option<&LightProducts>,
    model: Brdf,
    [n, v]: [V3<T>; 2],
    block: &BlockGeometry<T>,
    p: V3<T>,
    light: &AreaSource,
    occluders: Option<&Occluders>,
) {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let faces = light.faces(p);
    if !T::any(faces) {
        return;
    }
    let color = &light.color;
    let lambert = brdf::lambert_diffuse(model);
    // The samples are needed for shadows, a diffuse lobe not Lambert's, or
    // a specular lobe that is not zero in every lane (OpenGL's default
    // material has k_s = 0).
    let ks = m.specular;
    let specular = brdf::has_specular(model)
        && (!brdf::specular_scales_with_ks(model) || T::any((ks.x * ks.x + ks.y * ks.y + ks.z * ks.z).gt(zero)));
    let sampled = occluders.is_some() || !lambert || specular;
    // The Lambert weights of the samples, all of them and those in sight.
    let (mut weights, mut visible) = (zero, zero);
    for &s in light.samples.iter().filter(|_| sampled) {
        let (l, r) = towards(s, p);
        let cos_light = light.cos_at_light(l);
        let factor = T::keep(cos_light.gt(zero), cos_light * T::splat(light.sample_weight) / (r * r));
        let n_dot_l = n.dot(l);
        let lit = n_dot_l.gt(zero);
        let reaches = T::and(lit, factor.gt(zero));
        if !T::any(reaches) && model != Brdf::Gooch {
            continue;
        }
        let seen = match occluders {
            Some(o) => o.visibility(p, l, Some(r), reaches),
            None => one,
        };
        if lambert && occluders.is_some() {
            let w = T::keep(reaches, factor * n_dot_l);
            weights = weights + w;
            visible = w.mul_add(seen, visible);
        }
        let g = LightGeometry { n, v, l, n_dot_l, n_dot_v: block.n_dot_v, t: block.t, b: block.b };
        let lobes = lobes.lobes(&g);
        let factor = factor * seen;
        terms.specular = add_lobe(
            terms.specular,
            lobes.specular,
            || product_of(products, 2, m.specular, color.specular),
            color.specular,
            lit,
            factor,
        );
        if !lambert {
            terms.diffuse = add_lobe(
                terms.diffuse,
                lobes.diffuse,
                || product_of(products, 1, m.diffuse, color.diffuse),
                color.diffuse,
                lit,
                factor,
            );
        }
    }
    if lambert {
        let f = light.form_factor(p, n);
        let f = if occluders.is_some() {
            let some = weights.gt(zero);
            f * T::select(some, visible / T::select(some, weights, one), one)
        } else {
            f
        };
        terms.diffuse = product_of(products, 1, m.diffuse, color.diffuse).mul_add(f, terms.diffuse);
    }
}

/// Unit vector and distance from `p` to `position` (also the shadow AOV's
/// ray, [`LightSet::mean_visibility`]).
#[inline(always)]
pub(super) fn towards<T: Lanes>(position: Vec3, p: V3<T>) -> (V3<T>, T) {
    (V3::splat(position) - p).normalize_with_length()
}

/// The illumination equation for any number of lanes at once.
///
/// At `surface` (world position, unit normal, material, tangent), with `v`
/// the unit vector towards the viewer, per lane. `products` is the
/// material's row of a [`MaterialLightTable`] when every lane has that
/// material (its products are then loaded instead of multiplied), or `None`.
/// OpenGL's models are lit inline; the others out of line, one instance of
/// the loop each.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn shade_lanes<I: Isa, T: Lanes>(
    isa: I,
    surface: &Surface<'_, T>,
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    model: Brdf,
    v: V3<T>,
) -> TermsLanes<T> {
    if !model.is_classic() {
        return shade_other(isa, surface, products, params, lights, model, v);
    }
    // OpenGL's models read no parameters: the lanes of nothing.
    let (m, p, n) = (surface.material, surface.position, surface.normal);
    let zero = V3::splat(Vec3::ZERO);
    let block = BlockGeometry { n_dot_v: T::splat(0.0), t: zero, b: zero };
    let lobes = Classic { model, m };
    let mut terms = light_loop(m, &lobes, products, lights, model, p, n, v, &block);
    with_area_lights(isa, &mut terms, m, &lobes, products, lights, model, p, [n, v], &block);
    terms
}

/// [`shade_lanes`] for the models beyond OpenGL's: the lanes' parameters
/// from the scene's table, `N.V` and the tangent frame once per block, then
/// the loop, one instance per model (the model is matched once here, not
/// per light). Out of line, in `isa`'s instructions.
#[inline(never)]
fn shade_other<I: Isa, T: Lanes>(
    isa: I,
    surface: &Surface<'_, T>,
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    model: Brdf,
    v: V3<T>,
) -> TermsLanes<T> {
    isa.run(
        #[inline(always)]
        || shade_other_in(isa, surface, products, params, lights, model, v),
    )
}

/// The body of [`shade_other`], inlined into its ISA's instructions.
#[inline(always)]
fn shade_other_in<I: Isa, T: Lanes>(
    isa: I,
    surface: &Surface<'_, T>,
    products: Option<&[LightProducts]>,
    params: &[PackedParams],
    lights: &LightSet,
    model: Brdf,
    v: V3<T>,
) -> TermsLanes<T> {
    let (m, p, n) = (surface.material, surface.position, surface.normal);
    let q = ParamLanes::gather(params, &m.ids).with_alpha(m.alpha);
    let zero = V3::splat(Vec3::ZERO);
    let (t, b) = if brdf::needs_tangent(model) {
        brdf::tangent_frame(n, surface.tangent.unwrap_or(q.tangent))
    } else {
        (zero, zero)
    };
    let block = BlockGeometry { n_dot_v: n.dot(v), t, b };
    let run = kernel(
        #[inline(always)]
        |model: Brdf| {
            let lobes = Any { model, m, q: &q };
            let mut terms = light_loop(m, &lobes, products, lights, model, p, n, v, &block);
            with_area_lights(isa, &mut terms, m, &lobes, products, lights, model, p, [n, v], &block);
            terms
        },
    );
    match model {
        Brdf::BlinnPhongNormalized => run(Brdf::BlinnPhongNormalized),
        Brdf::CookTorrance => run(Brdf::CookTorrance),
        Brdf::Ward => run(Brdf::Ward),
        Brdf::OrenNayar => run(Brdf::OrenNayar),
        Brdf::Gooch => run(Brdf::Gooch),
        Brdf::Toon => run(Brdf::Toon),
        classic => run(classic),
    }
}

/// Every light's bracket, kinds summed apart.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn light_loop<T: Lanes>(
    m: &MaterialLanes<T>,
    lobes: &impl LobeSource<T>,
    products: Option<&[LightProducts]>,
    lights: &LightSet,
    model: Brdf,
    p: V3<T>,
    n: V3<T>,
    v: V3<T>,
    block: &BlockGeometry<T>,
) -> TermsLanes<T> {
    let zero = V3::splat(Vec3::ZERO);
    let mut terms = TermsLanes {
        emission: m.emission,
        ambient: m.ambient * V3::splat(lights.global_ambient),
        diffuse: zero,
        specular: zero,
    };
    // Light j's products, j counting the lights in the order visited.
    let (points, spots) = (lights.directional.len(), lights.directional.len() + lights.point.len());
    let of = kernel(
        #[inline(always)]
        |j: usize| products.map(|row| &row[j]),
    );
    let shadow = kernel(
        #[inline(always)]
        |shadows: bool, distance: Option<T>| match (shadows, lights.occluders.as_deref()) {
            (true, Some(occluders)) => Some(ShadowRay { occluders, p, distance }),
            _ => None,
        },
    );
    for (j, d) in lights.directional.iter().enumerate() {
        let (l, one) = (V3::splat(d.to_light), T::splat(1.0));
        add_light(&mut terms, m, lobes, of(j), model, [n, v], block, l, &d.color, one, shadow(d.shadows, None));
    }
    for (j, s) in lights.point.iter().enumerate() {
        let (l, r) = towards(s.position, p);
        let att = within_range(s.attenuation.at(r), r, s.range);
        add_light(
            &mut terms,
            m,
            lobes,
            of(points + j),
            model,
            [n, v],
            block,
            l,
            &s.color,
            att,
            shadow(s.shadows, Some(r)),
        );
    }
    for (j, s) in lights.spot.iter().enumerate() {
        let (l, r) = towards(s.position, p);
        let att = within_range(s.attenuation.at(r), r, s.range);
        let spot_dot = -l.dot(V3::splat(s.axis));
        // Outside the cone the whole light is dropped, its ambient included.
        let inside = spot_dot.ge(T::splat(s.cos_cutoff));
        if !T::any(inside) {
            continue;
        }
        let spot = s.cone(spot_dot);
        let factor = T::keep(inside, att * spot);
        add_light(
            &mut terms,
            m,
            lobes,
            of(spots + j),
            model,
            [n, v],
            block,
            l,
            &s.color,
            factor,
            shadow(s.shadows, Some(r)),
        );
    }
    terms
}

/// `terms` of [`light_loop`] with the area lights' brackets added, after
/// every other light's (their rows of `products` follow the others'),
/// when there are any.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn with_area_lights<I: Isa, T: Lanes>(
    isa: I,
    terms: &mut TermsLanes<T>,
    m: &MaterialLanes<T>,
    lobes: &impl LobeSource<T>,
    products: Option<&[LightProducts]>,
    lights: &LightSet,
    model: Brdf,
    p: V3<T>,
    [n, v]: [V3<T>; 2],
    block: &BlockGeometry<T>,
) {
    if lights.area.is_empty() {
        return;
    }
    let others = lights.directional.len() + lights.point.len() + lights.spot.len();
    // The two sums go out and come back by value: `terms` itself never
    // escapes into the call, or it would have to live in memory on the
    // common path too (measured: a 768-byte memcpy per pair of blocks).
    let sums = [terms.diffuse, terms.specular];
    [terms.diffuse, terms.specular] =
        area_lights(isa, sums, m, lobes, products.map(|row| &row[others..]), lights, model, p, [n, v], block);
}

/// The area lights' brackets ([`add_area_light`]) added into the sums of
/// diffuse and specular terms. Out of line, in `isa`'s instructions: the
/// loop over a light's samples would otherwise grow every caller of the common case.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn area_lights<I: Isa, T: Lanes>(
    isa: I,
    [diffuse, specular]: [V3<T>; 2],
    m: &MaterialLanes<T>,
    lobes: &impl LobeSource<T>,
    products: Option<&[LightProducts]>,
    lights: &LightSet,
    model: Brdf,
    p: V3<T>,
    [n, v]: [V3<T>; 2],
    block: &BlockGeometry<T>,
) -> [V3<T>; 2] {
    isa.run(
        #[inline(always)]
        || {
            let zero = V3::splat(Vec3::ZERO);
            let mut terms = TermsLanes { emission: zero, ambient: zero, diffuse, specular };
            for (j, a) in lights.area.iter().enumerate() {
                let occluders = lights.occluders.as_deref().filter(|_| a.shadows);
                let row = products.map(|row| &row[j]);
                add_area_light(&mut terms, m, lobes, row, model, [n, v], block, p, a, occluders);
            }
            [terms.diffuse, terms.specular]
        },
    )
}

/// Evaluate the illumination equation at one surface point: the scalar
/// twin of the lanes, through the same entry point ([`super::light`]).
///
/// `p` is the world position, `n` the unit normal, `v` the unit vector
/// towards the viewer (see [`crate::scene::ShadingSettings::local_viewer`]).
/// The same code as eight lanes run, so results agree bit for bit with the
/// SIMD path.
#[inline]
pub fn shade_fragment(m: &Material, lights: &LightSet, brdf: Brdf, p: Vec3, n: Vec3, v: Vec3) -> Terms {
    shade_fragment_with_tangent(m, Vec3::X, lights, brdf, p, n, v)
}

/// [`shade_fragment`] on an object whose world-space tangent is `tangent`
/// (read by the anisotropic models).
#[inline]
pub fn shade_fragment_with_tangent(
    m: &Material,
    tangent: Vec3,
    lights: &LightSet,
    brdf: Brdf,
    p: Vec3,
    n: Vec3,
    v: Vec3,
) -> Terms {
    let params = [PackedParams::new(m, tangent)];
    let surface = Surface {
        position: V3::from_vec3(p),
        normal: V3::from_vec3(n),
        material: &MaterialLanes::splat(m, 0),
        tangent: None,
    };
    // An infinite viewer along `v` is `v` itself at every point.
    super::light(
        crate::wide::isa::Baseline::new(),
        &surface,
        &BrdfLanes::One(brdf),
        None,
        &params,
        lights,
        Viewer::Infinite(v),
    )
    .to_terms()
}

#[cfg(test)]
mod tests {
    //! The equation one term at a time, against values worked out by hand
    //! from the lighting equation's formulas (angles and distances chosen so the numbers
    //! are easy to check on paper).

    use super::*;
    use crate::light::{Attenuation, DirectionalLight, Light, PointLight, SpotLight};
    use crate::shade::products::MaterialLightTable;
    use crate::wide::{f32x8, F32x16};

    const EPS: f32 = 1e-5;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < EPS
    }

    fn white() -> LightColor {
        LightColor { ambient: Vec3::ZERO, diffuse: Vec3::ONE, specular: Vec3::ONE }
    }

    /// A material with only the coefficient under test switched on.
    fn only(emission: f32, ambient: f32, diffuse: f32, specular: f32, shininess: f32) -> Material {
        Material {
            emission: Vec3::splat(emission),
            ambient: Vec3::splat(ambient),
            diffuse: Vec3::splat(diffuse),
            specular: Vec3::splat(specular),
            shininess,
            opacity: 1.0,
            brdf: None,
            params: crate::material::BrdfParams::DEFAULT,
            maps: crate::texture::MaterialMaps::NONE,
        }
    }

    fn directional(travel: Vec3, color: LightColor) -> Light {
        Light::Directional(DirectionalLight { shadows: false, direction: travel, color })
    }

    fn shade(m: &Material, lights: &[Light], model: Brdf, p: Vec3, n: Vec3, v: Vec3) -> Terms {
        shade_fragment(m, &LightSet::new(lights).unwrap(), model, p, n, v)
    }

    #[test]
    fn emission_alone() {
        let m = Material { emission: Vec3::new(0.1, 0.2, 0.3), ..only(0.0, 0.0, 0.0, 0.0, 0.0) };
        let t = shade(&m, &[], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert_eq!(t, Terms { emission: Vec3::new(0.1, 0.2, 0.3), ..Terms::default() });
    }

    #[test]
    fn ambient_alone_global_and_per_light() {
        // k_a A_global = 0.2 * (0.5 + 0.25); per light: k_a A_j = 0.2 * 0.3,
        // even with the light below the surface (ambient is not gated by B).
        let m = only(0.0, 0.2, 0.8, 0.5, 10.0);
        let below = LightColor { ambient: Vec3::splat(0.3), diffuse: Vec3::ONE, specular: Vec3::ONE };
        let lights = [
            Light::Ambient { color: Vec3::splat(0.5) },
            Light::Ambient { color: Vec3::splat(0.25) },
            directional(Vec3::Y, below),
        ];
        let t = shade(&m, &lights, Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(t.ambient, Vec3::splat(0.2 * 0.75 + 0.2 * 0.3)));
        assert_eq!(t.diffuse, Vec3::ZERO);
        assert_eq!(t.specular, Vec3::ZERO);
    }

    #[test]
    fn diffuse_at_45_degrees() {
        // L at 45 degrees from N: k_d D cos 45 = 0.8 / sqrt 2.
        let m = only(0.0, 0.0, 0.8, 0.0, 0.0);
        let t = shade(
            &m,
            &[directional(Vec3::new(-1.0, -1.0, 0.0), white())],
            Brdf::BlinnPhong,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::Y,
        );
        assert!(close(t.diffuse, Vec3::splat(0.8 / 2f32.sqrt())));
    }

    #[test]
    fn diffuse_uses_the_lights_diffuse_colour_per_channel() {
        let m = Material { diffuse: Vec3::new(0.5, 0.25, 1.0), ..only(0.0, 0.0, 0.0, 0.0, 0.0) };
        let c = LightColor { ambient: Vec3::ZERO, diffuse: Vec3::new(1.0, 0.5, 0.0), specular: Vec3::ONE };
        let t = shade(&m, &[directional(-Vec3::Y, c)], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(t.diffuse, Vec3::new(0.5, 0.125, 0.0)));
    }

    #[test]
    fn specular_exactly_at_n_equals_h() {
        // Light, viewer and normal all along +Y: H = N, (N.H)^n = 1 for any n.
        let m = only(0.0, 0.0, 0.0, 0.6, 50.0);
        let t = shade(&m, &[directional(-Vec3::Y, white())], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(t.specular, Vec3::splat(0.6)));
    }

    #[test]
    fn blinn_specular_at_a_known_angle() {
        // L at 45 degrees, V = N: H bisects them, 22.5 degrees from N.
        let m = only(0.0, 0.0, 0.0, 1.0, 10.0);
        let t = shade(
            &m,
            &[directional(Vec3::new(-1.0, -1.0, 0.0), white())],
            Brdf::BlinnPhong,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::Y,
        );
        let expected = (22.5f64.to_radians().cos()).powf(10.0) as f32;
        assert!(close(t.specular, Vec3::splat(expected)), "{:?} vs {expected}", t.specular);
    }

    #[test]
    fn phong_r_dot_v_differs_from_blinn_n_dot_h() {
        // Same geometry: R is L mirrored about N, 45 degrees from V, so
        // (R.V)^10 = cos(45)^10, against Blinn's cos(22.5)^10.
        let m = only(0.0, 0.0, 0.0, 1.0, 10.0);
        let light = [directional(Vec3::new(-1.0, -1.0, 0.0), white())];
        let phong = shade(&m, &light, Brdf::Phong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        let blinn = shade(&m, &light, Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(phong.specular, Vec3::splat(0.5f32.sqrt().powi(10))));
        assert!(blinn.specular.x > 10.0 * phong.specular.x);
        // Lambert: no specular at all.
        assert_eq!(shade(&m, &light, Brdf::Lambert, Vec3::ZERO, Vec3::Y, Vec3::Y).specular, Vec3::ZERO);
    }

    #[test]
    fn phong_highlight_is_exact_in_the_mirror_direction() {
        let m = only(0.0, 0.0, 0.0, 1.0, 100.0);
        let v = Vec3::new(1.0, 1.0, 0.0).normalize();
        let t = shade(&m, &[directional(Vec3::new(1.0, -1.0, 0.0), white())], Brdf::Phong, Vec3::ZERO, Vec3::Y, v);
        assert!(close(t.specular, Vec3::ONE));
    }

    #[test]
    fn b_gates_diffuse_and_specular_below_the_horizon() {
        let m = only(0.0, 0.0, 0.8, 1.0, 0.0);
        // The light travels up, i.e. shines on the surface from below.
        let t = shade(
            &m,
            &[directional(Vec3::new(0.3, 1.0, 0.0), white())],
            Brdf::BlinnPhong,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::Y,
        );
        assert_eq!((t.diffuse, t.specular), (Vec3::ZERO, Vec3::ZERO));
        // Grazing exactly (N.L = 0) is also unlit: B = 0 when N.L <= 0.
        let t = shade(&m, &[directional(Vec3::X, white())], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert_eq!((t.diffuse, t.specular), (Vec3::ZERO, Vec3::ZERO));
    }

    #[test]
    fn shininess_zero_gives_a_flat_specular_where_lit() {
        // (N.H)^0 = 1 wherever B = 1 and N.H > 0.
        let m = only(0.0, 0.0, 0.0, 0.25, 0.0);
        let t = shade(
            &m,
            &[directional(Vec3::new(-1.0, -0.2, 0.0), white())],
            Brdf::BlinnPhong,
            Vec3::ZERO,
            Vec3::Y,
            Vec3::Y,
        );
        assert!(close(t.specular, Vec3::splat(0.25)));
    }

    #[test]
    fn zero_to_the_zero_is_one_as_opengl_defines() {
        // Shininess 0 with the light above the surface (B = 1) but the half
        // vector below it (N.H < 0, a back face seen one-sided): OpenGL's
        // 0^0 = 1 gives the full k_s S; so does Phong's (R.V)^0 with R.V < 0.
        let m = only(0.0, 0.0, 0.0, 0.5, 0.0);
        let light = [directional(Vec3::new(-0.99, -0.14, 0.0), white())];
        let v = Vec3::new(-1.0, -0.5, 0.0).normalize();
        for model in [Brdf::BlinnPhong, Brdf::Phong] {
            let t = shade(&m, &light, model, Vec3::ZERO, Vec3::Y, v);
            assert!(close(t.specular, Vec3::splat(0.5)), "{model:?}: {:?}", t.specular);
        }
        // With any positive shininess there is no highlight there.
        let t = shade(&Material { shininess: 1.0, ..m }, &light, Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, v);
        assert_eq!(t.specular, Vec3::ZERO);
    }

    #[test]
    fn point_light_attenuation_at_a_known_distance() {
        // r = 3, (a, b, c) = (1, 0.5, 0.25): 1 / (1 + 1.5 + 2.25) = 1 / 4.75.
        let m = only(0.0, 0.5, 0.8, 0.0, 0.0);
        let light = Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(0.0, 3.0, 0.0),
            attenuation: Attenuation { constant: 1.0, linear: 0.5, quadratic: 0.25 },
            color: LightColor { ambient: Vec3::splat(0.4), ..white() },
            range: None,
        });
        let t = shade(&m, &[light], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(t.diffuse, Vec3::splat(0.8 / 4.75)));
        // The light's own ambient is attenuated too.
        assert!(close(t.ambient, Vec3::splat(0.5 * 0.4 / 4.75)));
    }

    fn spot(cutoff: f32, exponent: f32) -> Light {
        Light::Spot(SpotLight {
            shadows: false,
            position: Vec3::new(0.0, 2.0, 0.0),
            direction: -Vec3::Y,
            cutoff_deg: cutoff,
            exponent,
            attenuation: Attenuation::default(),
            color: LightColor { ambient: Vec3::splat(1.0), ..white() },
            inner_cutoff_deg: None,
            range: None,
        })
    }

    /// The point on the floor seen from the spot at `deg` off its axis.
    fn floor_at(deg: f64) -> Vec3 {
        Vec3::new((2.0 * deg.to_radians().tan()) as f32, 0.0, 0.0)
    }

    #[test]
    fn spot_inside_the_cone() {
        // 20 degrees off axis, exponent 2: spot = cos^2(20); N.L = cos(20).
        let m = only(0.0, 0.1, 0.8, 0.0, 0.0);
        let t = shade(&m, &[spot(30.0, 2.0)], Brdf::BlinnPhong, floor_at(20.0), Vec3::Y, Vec3::Y);
        let c = 20f64.to_radians().cos();
        assert!(close(t.diffuse, Vec3::splat((0.8 * c * c * c) as f32)));
        assert!(close(t.ambient, Vec3::splat((0.1 * c * c) as f32)));
    }

    #[test]
    fn spot_at_and_outside_the_cone_edge() {
        let m = only(0.0, 0.1, 0.8, 0.0, 0.0);
        let lit = shade(&m, &[spot(30.0, 0.0)], Brdf::BlinnPhong, floor_at(29.99), Vec3::Y, Vec3::Y);
        let c = 29.99f64.to_radians().cos() as f32;
        // Exponent 0: no angular falloff up to the edge.
        assert!(close(lit.diffuse, Vec3::splat(0.8 * c)));
        // Just outside: the whole light is dropped, its ambient included.
        let dark = shade(&m, &[spot(30.0, 0.0)], Brdf::BlinnPhong, floor_at(30.01), Vec3::Y, Vec3::Y);
        assert_eq!(dark, Terms::default());
    }

    #[test]
    fn gltf_spot_edge_and_range_window() {
        // KHR_lights_punctual's smooth edge from 20 to 30 degrees, and its
        // range window, evaluated here in f64 from the extension's formulas.
        let m = only(0.0, 0.0, 0.8, 0.0, 0.0);
        let gltf = |range: Option<f32>| match spot(30.0, 0.0) {
            Light::Spot(s) => Light::Spot(SpotLight { inner_cutoff_deg: Some(20.0), range, ..s }),
            _ => unreachable!(),
        };
        let (cos_in, cos_out) = (20f64.to_radians().cos(), 30f64.to_radians().cos());
        for (deg, range) in
            [(10.0, None), (20.0, None), (25.0, None), (29.0, None), (25.0, Some(3.0)), (25.0, Some(2.0))]
        {
            let t = shade(&m, &[gltf(range)], Brdf::BlinnPhong, floor_at(deg), Vec3::Y, Vec3::Y);
            let cd = deg.to_radians().cos();
            let edge = ((cd - cos_out) / (cos_in - cos_out)).clamp(0.0, 1.0).powi(2);
            let r = 2.0 / cd;
            let window = range.map_or(1.0, |range: f32| (1.0 - (r / range as f64).powi(4)).clamp(0.0, 1.0));
            let want = 0.8 * cd * edge * window;
            assert!((f64::from(t.diffuse.x) - want).abs() < 1e-6, "{deg} {range:?}: {} vs {want}", t.diffuse.x);
        }
        // Beyond the range, nothing; a point light's range likewise.
        let far = shade(&m, &[gltf(Some(1.9))], Brdf::BlinnPhong, floor_at(0.0), Vec3::Y, Vec3::Y);
        assert_eq!(far.diffuse, Vec3::ZERO);
        let lamp = |range| {
            Light::Point(PointLight {
                shadows: false,
                position: Vec3::new(0.0, 2.0, 0.0),
                attenuation: Attenuation { constant: 0.0, linear: 0.0, quadratic: 1.0 },
                range,
                color: white(),
            })
        };
        let near = shade(&m, &[lamp(Some(4.0))], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        // r = 2: 1/4 times 1 - (2/4)^4 = 15/16.
        assert!((near.diffuse.x - 0.8 / 4.0 * 15.0 / 16.0).abs() < 1e-7);
        let none = shade(&m, &[lamp(None)], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert_eq!(none.diffuse, Vec3::splat(0.8 / 4.0));
    }

    #[test]
    fn gltf_fields_are_checked() {
        let Light::Spot(s) = spot(30.0, 0.0) else { unreachable!() };
        for (light, field) in [
            (Light::Spot(SpotLight { inner_cutoff_deg: Some(30.0), ..s }), "inner_cutoff"),
            (Light::Spot(SpotLight { inner_cutoff_deg: Some(-1.0), ..s }), "inner_cutoff"),
            (Light::Spot(SpotLight { range: Some(0.0), ..s }), "range"),
            (Light::Spot(SpotLight { range: Some(f32::INFINITY), ..s }), "range"),
        ] {
            let err = light.validate().unwrap_err().to_string();
            assert!(err.starts_with(field), "{err}");
        }
        Light::Spot(SpotLight { inner_cutoff_deg: Some(0.0), range: Some(1.0), ..s }).validate().unwrap();
    }

    #[test]
    fn lights_add_up() {
        let m = only(0.0, 0.0, 0.5, 0.0, 0.0);
        let one = [directional(-Vec3::Y, white())];
        let two = [directional(-Vec3::Y, white()), directional(Vec3::new(-1.0, -1.0, 0.0), white())];
        let t1 = shade(&m, &one, Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        let t2 = shade(&m, &two, Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(t2.diffuse - t1.diffuse, Vec3::splat(0.5 / 2f32.sqrt())));
    }

    #[test]
    fn diffuse_is_view_independent_and_the_highlight_symmetric() {
        // Lambert's term does not depend on V. (N.H)^n is symmetric in L and V,
        // though the model as a whole is not reciprocal: its specular
        // intensity is not divided by N.L, so only the lobe is compared.
        let m = only(0.0, 0.0, 0.7, 0.4, 12.0);
        let a = Vec3::new(0.3, 1.0, 0.2).normalize();
        let b = Vec3::new(-0.5, 0.8, 0.1).normalize();
        let lit = |l: Vec3, v: Vec3| shade(&m, &[directional(-l, white())], Brdf::BlinnPhong, Vec3::ZERO, Vec3::Y, v);
        let ab = lit(a, b);
        let ba = lit(b, a);
        assert!(close(lit(a, a).diffuse, ab.diffuse));
        assert!(close(ab.specular, ba.specular));
        assert!(ab.specular.x > 0.0);
    }

    #[test]
    fn invalid_lights_are_rejected_with_their_field() {
        let bad = [
            (directional(Vec3::ZERO, white()), "lights[0].direction"),
            (spot(95.0, 1.0), "lights[0].cutoff"),
            (spot(30.0, 200.0), "lights[0].exponent"),
            (
                Light::Point(PointLight {
                    shadows: false,
                    position: Vec3::ZERO,
                    attenuation: Attenuation { constant: 0.0, linear: 0.0, quadratic: 0.0 },
                    color: white(),
                    range: None,
                }),
                "lights[0].attenuation",
            ),
            (Light::Ambient { color: Vec3::new(f32::NAN, 0.0, 0.0) }, "lights[0].color"),
        ];
        for (light, field) in bad {
            let err = LightSet::new(&[light]).unwrap_err().to_string();
            assert!(err.starts_with(field), "{err}");
        }
    }

    /// Sixteen lanes (two eight-lane halves, the way tiles light two blocks
    /// at once) give each lane exactly the scalar equation's terms, for
    /// every light kind and model, lit and unlit lanes mixed, whether the
    /// light products come from the scene's table or not.
    #[test]
    fn sixteen_lanes_equal_the_scalar_path_bit_for_bit() {
        let lights = LightSet::new(&[
            Light::Ambient { color: Vec3::splat(0.1) },
            directional(Vec3::new(-1.0, -1.0, -1.0), white()),
            Light::Point(PointLight {
                shadows: false,
                position: Vec3::new(2.0, 2.0, 3.0),
                attenuation: Attenuation { constant: 1.0, linear: 0.1, quadratic: 0.01 },
                color: LightColor { ambient: Vec3::splat(0.2), ..white() },
                range: None,
            }),
            spot(30.0, 4.0),
            spot(60.0, 2.5),
        ])
        .unwrap();
        let m = Material { emission: Vec3::new(0.05, 0.0, 0.0), ..only(0.0, 0.3, 0.6, 0.8, 27.9) };
        let lane = |i: usize| {
            let a = i as f32 * 0.7;
            let p = Vec3::new(a.sin(), (1.3 * a).cos() - 0.5, 0.2 * a - 1.0);
            let n = Vec3::new((2.1 * a).cos(), 1.0 - 0.15 * i as f32, (0.9 * a).sin()).normalize();
            (p, n, (Vec3::new(0.0, 0.0, 3.0) - p).normalize())
        };
        let gather = |f: &dyn Fn(usize) -> f32| {
            F32x16::from_halves(
                f32x8::from(std::array::from_fn::<f32, 8, _>(f)),
                f32x8::from(std::array::from_fn::<f32, 8, _>(|i| f(i + 8))),
            )
        };
        let v3 = |g: fn((Vec3, Vec3, Vec3)) -> Vec3| V3 {
            x: gather(&|i| g(lane(i)).x),
            y: gather(&|i| g(lane(i)).y),
            z: gather(&|i| g(lane(i)).z),
        };
        let (p, n, v) = (v3(|l| l.0), v3(|l| l.1), v3(|l| l.2));
        use crate::material::{BrdfParams, Distribution, Fresnel, Geometry, WardForm};
        let d = BrdfParams::DEFAULT;
        let aniso = BrdfParams { alpha: [0.35, 0.12], ..d };
        let cases = [
            (Brdf::BlinnPhong, d),
            (Brdf::Phong, d),
            (Brdf::Lambert, d),
            (Brdf::BlinnPhongNormalized, d),
            (Brdf::CookTorrance, BrdfParams { alpha: [0.3, 0.3], ..d }),
            (Brdf::CookTorrance, BrdfParams { distribution: Distribution::Beckmann, ..aniso }),
            (
                Brdf::CookTorrance,
                BrdfParams {
                    distribution: Distribution::Beckmann,
                    fresnel: Fresnel::conductor("Au").unwrap(),
                    alpha: [0.4, 0.4],
                    ..d
                },
            ),
            (
                Brdf::CookTorrance,
                BrdfParams { geometry: Geometry::VCavity, fresnel: Fresnel::dielectric(Vec3::splat(1.5)), ..aniso },
            ),
            (Brdf::Ward, aniso),
            (Brdf::Ward, BrdfParams { ward: WardForm::Ward1992, alpha: [0.2, 0.2], ..d }),
            (Brdf::OrenNayar, BrdfParams { sigma: 30.0, ..d }),
            (Brdf::Gooch, d),
            (Brdf::Toon, BrdfParams { toon_thresholds: [0.2, 0.5, 0.8, 2.0], toon_count: 3, rim: 0.4, ..d }),
        ];
        let tangent = Vec3::new(0.3, 0.2, 1.0);
        for (model, params) in cases {
            let m = Material { params, ..m };
            let params = [PackedParams::new(&only(0.0, 1.0, 1.0, 1.0, 1.0), Vec3::Y), PackedParams::new(&m, tangent)];
            let table = MaterialLightTable::new(&[only(0.0, 1.0, 1.0, 1.0, 1.0), m], &lights);
            let material = MaterialLanes::from_halves(&MaterialLanes::splat(&m, 1), &MaterialLanes::splat(&m, 1));
            let surface = Surface { position: p, normal: n, material: &material, tangent: None };
            let t = shade_lanes(crate::wide::isa::Baseline::new(), &surface, None, &params, &lights, model, v);
            // The scene's table of light products gives the same bits as
            // multiplying them out.
            let from_table =
                shade_lanes(crate::wide::isa::Baseline::new(), &surface, Some(table.of(1)), &params, &lights, model, v);
            // A surface's own tangent replaces the material row's: the same
            // tangent given per lane gives the same bits, another one (where
            // the model reads it) does not.
            let own = |tangent: Vec3| {
                let surface = Surface { tangent: Some(V3::splat(tangent)), ..surface };
                let params = [params[0], PackedParams::new(&m, Vec3::NEG_Z)];
                shade_lanes(crate::wide::isa::Baseline::new(), &surface, None, &params, &lights, model, v)
            };
            let bits = |t: &TermsLanes<F32x16<f32x8>>| -> Vec<u32> {
                [t.diffuse, t.specular]
                    .iter()
                    .flat_map(|c| [c.x, c.y, c.z])
                    .flat_map(|x| [x.lo.to_array(), x.hi.to_array()])
                    .flatten()
                    .map(f32::to_bits)
                    .collect()
            };
            assert_eq!(bits(&own(tangent)), bits(&t), "{model:?}: the surface's tangent");
            if brdf::needs_tangent(model) && m.params.alpha[0] != m.params.alpha[1] {
                assert_ne!(bits(&own(Vec3::Y)), bits(&t), "{model:?}: another tangent");
            }
            for (a, b) in [
                (&t.emission, &from_table.emission),
                (&t.ambient, &from_table.ambient),
                (&t.diffuse, &from_table.diffuse),
                (&t.specular, &from_table.specular),
            ] {
                for (x, y) in [(a.x, b.x), (a.y, b.y), (a.z, b.z)] {
                    let bits = |v: F32x16| {
                        [v.lo.to_array(), v.hi.to_array()].concat().iter().map(|f| f.to_bits()).collect::<Vec<_>>()
                    };
                    assert_eq!(bits(x), bits(y), "{model:?}: table products differ");
                }
            }
            let at = |c: &V3<F32x16>, i: usize| {
                let pick = |x: F32x16| if i < 8 { x.lo.to_array()[i] } else { x.hi.to_array()[i - 8] };
                Vec3::new(pick(c.x), pick(c.y), pick(c.z))
            };
            let mut lit = 0;
            for i in 0..16 {
                let (p, n, v) = lane(i);
                let want = shade_fragment_with_tangent(&m, tangent, &lights, model, p, n, v);
                let got = [at(&t.emission, i), at(&t.ambient, i), at(&t.diffuse, i), at(&t.specular, i)];
                let want = [want.emission, want.ambient, want.diffuse, want.specular];
                for (g, w) in got.iter().zip(want) {
                    assert_eq!(g.to_array().map(f32::to_bits), w.to_array().map(f32::to_bits), "{model:?} lane {i}");
                }
                lit += usize::from(want[2] != Vec3::ZERO);
            }
            // (Gooch's tones reach the unlit lanes too.)
            let expected = if model == Brdf::Gooch { 16..17 } else { 4..16 };
            assert!(expected.contains(&lit), "{model:?}: {lit} of 16 lanes lit; both kinds should be tested");
        }
    }
}
