//! Per-material quantities of the equation: a material's coefficients in
//! lanes ([`MaterialLanes`]) and, computed once per scene, each distinct
//! material's products with each light's colours ([`MaterialLightTable`]).

use glam::{Vec3, Vec4};

use crate::light::LightColor;
use crate::material::{Brdf, Material};
use crate::wide::{f32x8, F32x16, Lanes, V3};

use super::brdf::{self, BrdfLanes};
use super::lights::LightSet;

/// One material's coefficients times one light's colours: `[k_a A_j,
/// k_d D_j, k_s S_j]`.
pub type LightProducts = [Vec3; 3];

/// Every material's [`LightProducts`] with every light, computed once per
/// scene: where a block's lanes share a material, lighting loads these
/// instead of multiplying them out per light and block.
#[derive(Debug, Clone, Default)]
pub struct MaterialLightTable {
    products: Vec<LightProducts>,
    lights: usize,
}

impl MaterialLightTable {
    /// The table of `materials` under `lights`, lights in the order
    /// [`super::shade_lanes`] visits them (directional, point, spot).
    pub fn new(materials: &[Material], lights: &LightSet) -> MaterialLightTable {
        let colors: Vec<&LightColor> = (lights.directional.iter().map(|d| &d.color))
            .chain(lights.point.iter().map(|p| &p.color))
            .chain(lights.spot.iter().map(|s| &s.color))
            .collect();
        let products = materials
            .iter()
            .flat_map(|m| {
                colors.iter().map(|c| [m.ambient * c.ambient, m.diffuse * c.diffuse, m.specular * c.specular])
            })
            .collect();
        MaterialLightTable { products, lights: colors.len() }
    }

    /// Material `material`'s products, one per light.
    #[inline(always)]
    pub fn of(&self, material: u32) -> &[LightProducts] {
        let start = material as usize * self.lights;
        &self.products[start..start + self.lights]
    }
}

/// A material's parameters for its model, as lanes carry them: six
/// numbers and two colours whose meaning each model's file gives (its
/// `pack`), and the object's world-space tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackedParams {
    /// The model's numbers.
    pub p: [f32; 6],
    /// The model's colours.
    pub c: [Vec3; 2],
    /// The object's tangent (world space, not yet projected onto the
    /// surface).
    pub tangent: Vec3,
}

impl PackedParams {
    /// Nothing: the parameters of models that take none.
    pub const ZERO: PackedParams = PackedParams { p: [0.0; 6], c: [Vec3::ZERO; 2], tangent: Vec3::X };

    /// The same with the object's tangent `t`.
    pub fn with_tangent(self, tangent: Vec3) -> PackedParams {
        PackedParams { tangent, ..self }
    }
}

/// [`PackedParams`] in lanes.
#[derive(Debug, Clone, Copy)]
pub struct ParamLanes<T> {
    /// The model's numbers.
    pub p: [T; 6],
    /// The model's colours.
    pub c: [V3<T>; 2],
    /// The object's tangent.
    pub tangent: V3<T>,
}

impl<T: Lanes> ParamLanes<T> {
    /// The same parameters in every lane.
    #[inline(always)]
    pub fn splat(q: &PackedParams) -> Self {
        ParamLanes { p: q.p.map(T::splat), c: q.c.map(V3::splat), tangent: V3::splat(q.tangent) }
    }
}

/// The material coefficients of every lane.
#[derive(Debug, Clone, Copy)]
pub struct MaterialLanes<T> {
    /// `k_e`.
    pub emission: V3<T>,
    /// `k_a`.
    pub ambient: V3<T>,
    /// `k_d`.
    pub diffuse: V3<T>,
    /// `k_s`.
    pub specular: V3<T>,
    /// `n_s`.
    pub shininess: T,
    /// The model's parameters (read only by the models beyond OpenGL's).
    pub params: ParamLanes<T>,
}

impl MaterialLanes<f32> {
    /// One material as a single lane, with its model's parameters `q`.
    #[inline(always)]
    pub fn one(m: &Material, q: &PackedParams) -> Self {
        MaterialLanes {
            emission: V3::from_vec3(m.emission),
            ambient: V3::from_vec3(m.ambient),
            diffuse: V3::from_vec3(m.diffuse),
            specular: V3::from_vec3(m.specular),
            shininess: m.shininess,
            params: ParamLanes::splat(q),
        }
    }
}

impl MaterialLanes<f32x8> {
    /// The same material in every lane, with its model's parameters `q`.
    #[inline(always)]
    pub fn splat(m: &Material, q: &PackedParams) -> Self {
        MaterialLanes {
            emission: V3::splat(m.emission),
            ambient: V3::splat(m.ambient),
            diffuse: V3::splat(m.diffuse),
            specular: V3::splat(m.specular),
            shininess: f32x8::splat(m.shininess),
            params: ParamLanes::splat(q),
        }
    }

    /// Eight materials, one per lane, with their parameters; splatted when
    /// they are all the same (the common case), gathered otherwise.
    #[inline(always)]
    pub fn gather(ms: &[Material; 8], qs: &[PackedParams; 8]) -> Self {
        if ms.iter().all(|m| m == &ms[0]) && qs.iter().all(|q| q == &qs[0]) {
            return MaterialLanes::splat(&ms[0], &qs[0]);
        }
        #[inline(always)]
        fn lane(f: impl Fn(usize) -> f32) -> f32x8 {
            f32x8::from(std::array::from_fn::<f32, 8, _>(f))
        }
        #[inline(always)]
        fn v3(f: impl Fn(usize) -> Vec3) -> V3<f32x8> {
            V3 { x: lane(|i| f(i).x), y: lane(|i| f(i).y), z: lane(|i| f(i).z) }
        }
        MaterialLanes {
            emission: v3(|i| ms[i].emission),
            ambient: v3(|i| ms[i].ambient),
            diffuse: v3(|i| ms[i].diffuse),
            specular: v3(|i| ms[i].specular),
            shininess: lane(|i| ms[i].shininess),
            params: ParamLanes {
                p: std::array::from_fn(|k| lane(|i| qs[i].p[k])),
                c: std::array::from_fn(|k| v3(|i| qs[i].c[k])),
                tangent: v3(|i| qs[i].tangent),
            },
        }
    }
}

/// `m` with a vertex colour applied: where `c.w > 0` the colour replaces the
/// ambient and diffuse coefficients (OpenGL's colour material).
#[inline(always)]
pub fn with_color(m: Material, c: Vec4) -> Material {
    if c.w > 0.0 {
        let rgb = c.truncate();
        Material { ambient: rgb, diffuse: rgb, ..m }
    } else {
        m
    }
}

/// Which materials eight lanes have: indices into a scene's materials.
#[derive(Debug, Clone, Copy)]
pub enum LaneMaterials {
    /// The same material in every lane, without vertex colours.
    One(u32),
    /// A material per lane, each with its vertex colour where the scene has
    /// them.
    PerLane([u32; 8], Option<[Vec4; 8]>),
}

/// The material of eight lanes, ready to light: the coefficients, the
/// model of every lane, and the index of the material when every lane has
/// it unchanged (its row of the [`MaterialLightTable`] then applies).
#[derive(Debug, Clone, Copy)]
pub struct LitMaterial {
    /// The coefficients of every lane.
    pub lanes: MaterialLanes<f32x8>,
    /// The model of every lane.
    pub brdf: BrdfLanes<f32x8>,
    /// The one material of every lane, without vertex colours.
    pub one: Option<u32>,
}

impl LitMaterial {
    /// The lanes' material, built the one way every path builds it
    /// (`default` is the model of materials that name none; `tangents` the
    /// world-space tangent of each material's object, one per material).
    #[inline(always)]
    pub fn new(materials: &[Material], tangents: &[Vec3], default: Brdf, which: LaneMaterials) -> LitMaterial {
        let brdf_of = |m: &Material| m.brdf.unwrap_or(default);
        let params = |id: u32, m: &Material| {
            let b = brdf_of(m);
            if b.is_classic() {
                PackedParams::ZERO
            } else {
                brdf::pack(b, m).with_tangent(tangents[id as usize])
            }
        };
        let one = |id: u32| {
            let m = &materials[id as usize];
            LitMaterial {
                lanes: MaterialLanes::splat(m, &params(id, m)),
                brdf: BrdfLanes::One(brdf_of(m)),
                one: Some(id),
            }
        };
        match which {
            LaneMaterials::One(id) => one(id),
            LaneMaterials::PerLane(ids, None) if ids.iter().all(|&i| i == ids[0]) => one(ids[0]),
            LaneMaterials::PerLane(ids, colors) => {
                let ms: [Material; 8] = std::array::from_fn(|i| {
                    let m = materials[ids[i] as usize];
                    colors.map_or(m, |c| with_color(m, c[i]))
                });
                let qs: [PackedParams; 8] = std::array::from_fn(|i| params(ids[i], &ms[i]));
                let first = brdf_of(&ms[0]);
                let brdf = if ms.iter().all(|m| brdf_of(m) == first) {
                    BrdfLanes::One(first)
                } else {
                    BrdfLanes::Mixed(Brdf::ALL.map(|b| {
                        let lanes: [u32; 8] = std::array::from_fn(|i| if brdf_of(&ms[i]) == b { !0 } else { 0 });
                        bytemuck::cast(lanes)
                    }))
                };
                LitMaterial { lanes: MaterialLanes::gather(&ms, &qs), brdf, one: None }
            }
        }
    }
}

impl<T: Lanes> BrdfLanes<T> {
    /// The lanes of model `b`, all or none of them for [`BrdfLanes::One`].
    #[inline(always)]
    fn mask(&self, b: Brdf, all: T::Mask, none: T::Mask) -> T::Mask {
        match self {
            BrdfLanes::One(one) => {
                if *one == b {
                    all
                } else {
                    none
                }
            }
            BrdfLanes::Mixed(masks) => masks[b as usize],
        }
    }
}

impl BrdfLanes<F32x16> {
    /// Two blocks' models side by side (`a` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(a: &BrdfLanes<f32x8>, b: &BrdfLanes<f32x8>) -> Self {
        match (a, b) {
            (BrdfLanes::One(x), BrdfLanes::One(y)) if x == y => BrdfLanes::One(*x),
            _ => {
                let (all, none) = (bytemuck::cast([!0u32; 8]), f32x8::splat(0.0));
                BrdfLanes::Mixed(Brdf::ALL.map(|m| F32x16::from_halves(a.mask(m, all, none), b.mask(m, all, none))))
            }
        }
    }
}

impl MaterialLanes<F32x16> {
    /// Two blocks' materials side by side (`a` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(a: &MaterialLanes<f32x8>, b: &MaterialLanes<f32x8>) -> Self {
        MaterialLanes {
            emission: V3::from_halves(a.emission, b.emission),
            ambient: V3::from_halves(a.ambient, b.ambient),
            diffuse: V3::from_halves(a.diffuse, b.diffuse),
            specular: V3::from_halves(a.specular, b.specular),
            shininess: F32x16::from_halves(a.shininess, b.shininess),
            params: ParamLanes {
                p: std::array::from_fn(|k| F32x16::from_halves(a.params.p[k], b.params.p[k])),
                c: std::array::from_fn(|k| V3::from_halves(a.params.c[k], b.params.c[k])),
                tangent: V3::from_halves(a.params.tangent, b.params.tangent),
            },
        }
    }
}
