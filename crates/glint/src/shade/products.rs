//! Per-material quantities of the equation: a material's coefficients in
//! lanes ([`MaterialLanes`]) and, computed once per scene, each distinct
//! material's products with each light's colours ([`MaterialLightTable`]).

use glam::{Vec3, Vec4};

use crate::light::LightColor;
use crate::material::{Brdf, Material};
use crate::wide::isa::{kernel, F8Ops};
use crate::wide::{F32x16, Lanes, V3};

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
    /// [`super::shade_lanes`] visits them (directional, point, spot, area).
    pub fn new(materials: &[Material], lights: &LightSet) -> MaterialLightTable {
        let colors: Vec<&LightColor> = (lights.directional.iter().map(|d| &d.color))
            .chain(lights.point.iter().map(|p| &p.color))
            .chain(lights.spot.iter().map(|s| &s.color))
            .chain(lights.area.iter().map(|a| &a.color))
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

/// How many numbers [`PackedParams`] holds.
pub const PARAM_NUMBERS: usize = 17;
/// How many colours [`PackedParams`] holds.
pub const PARAM_COLORS: usize = 4;

/// A material's parameters for the models beyond OpenGL's, as the light
/// loop reads them: numbers and colours in slots each model's file names
/// (its `pack`), for every model at once (so that the table does not
/// depend on the scene's default model), and the object's world-space
/// tangent. One per distinct material and object tangent, computed once
/// per scene ([`crate::pipeline::vertex::WorldGeometry::params`]); lanes
/// carry only the index ([`MaterialLanes::ids`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackedParams {
    /// The models' numbers.
    pub p: [f32; PARAM_NUMBERS],
    /// The models' colours.
    pub c: [Vec3; PARAM_COLORS],
    /// The object's tangent (world space, not yet projected onto the
    /// surface).
    pub tangent: Vec3,
}

impl PackedParams {
    /// The parameters of material `m` on an object of world-space tangent
    /// `tangent`.
    pub fn new(m: &Material, tangent: Vec3) -> PackedParams {
        brdf::pack(m, tangent)
    }
}

/// [`PackedParams`] in lanes.
#[derive(Debug, Clone, Copy)]
pub struct ParamLanes<T> {
    /// The models' numbers.
    pub p: [T; PARAM_NUMBERS],
    /// The models' colours.
    pub c: [V3<T>; PARAM_COLORS],
    /// The object's tangent.
    pub tangent: V3<T>,
}

impl<T: Lanes> ParamLanes<T> {
    /// These parameters with Cook-Torrance's (and Ward's) `alpha` set to
    /// `alpha` in the lanes where it is not negative (isotropic there):
    /// [`MaterialLanes::alpha`].
    #[inline(always)]
    pub fn with_alpha(mut self, alpha: Option<T>) -> Self {
        if let Some(a) = alpha {
            let set = a.ge(T::splat(0.0));
            self.p[0] = T::select(set, a, self.p[0]);
            self.p[1] = T::select(set, a, self.p[1]);
            self.p[5] = T::select(set, T::splat(0.0), self.p[5]);
        }
        self
    }

    /// The same parameters in every lane.
    #[inline(always)]
    pub fn splat(q: &PackedParams) -> Self {
        // Loops, not `array::map`: a map's closure may be left out of line,
        // outside the ISA's instructions.
        let mut p = [T::splat(0.0); PARAM_NUMBERS];
        for (lane, &x) in p.iter_mut().zip(&q.p) {
            *lane = T::splat(x);
        }
        let mut c = [V3::splat(Vec3::ZERO); PARAM_COLORS];
        for (lane, &x) in c.iter_mut().zip(&q.c) {
            *lane = V3::splat(x);
        }
        ParamLanes { p, c, tangent: V3::splat(q.tangent) }
    }

    /// The parameters of each lane's material: `table[ids[i]]` in lane `i`.
    #[inline(always)]
    pub fn gather(table: &[PackedParams], ids: &[u32; 16]) -> Self {
        let ids = &ids[..T::LANES];
        if ids.iter().all(|&i| i == ids[0]) {
            return ParamLanes::splat(&table[ids[0] as usize]);
        }
        let at = |i: usize| &table[ids[i] as usize];
        #[inline(always)]
        fn v3<T: Lanes>(f: impl Fn(usize) -> Vec3) -> V3<T> {
            V3 { x: T::from_lanes(|i| f(i).x), y: T::from_lanes(|i| f(i).y), z: T::from_lanes(|i| f(i).z) }
        }
        let mut p = [T::splat(0.0); PARAM_NUMBERS];
        for (k, lane) in p.iter_mut().enumerate() {
            *lane = T::from_lanes(
                #[inline(always)]
                |i| at(i).p[k],
            );
        }
        let mut c = [V3::splat(Vec3::ZERO); PARAM_COLORS];
        for (k, lane) in c.iter_mut().enumerate() {
            *lane = v3(
                #[inline(always)]
                |i| at(i).c[k],
            );
        }
        ParamLanes {
            p,
            c,
            tangent: v3(
                #[inline(always)]
                |i| at(i).tangent,
            ),
        }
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
    /// Each lane's index into the scene's table of [`PackedParams`] (the
    /// first `T::LANES`; read only by the models beyond OpenGL's).
    pub ids: [u32; 16],
    /// Per-sample Cook-Torrance `alpha` (isotropic) where a texture set it
    /// (a metallic-roughness map), negative in lanes that keep their
    /// material's; `None` (every lane its material's) but in textured
    /// blocks. Read only by the models beyond OpenGL's
    /// ([`ParamLanes::with_alpha`]).
    pub alpha: Option<T>,
}

impl<T: Lanes> MaterialLanes<T> {
    /// The same material, of index `id` (its row of the scene's table of
    /// [`PackedParams`]), in every lane.
    #[inline(always)]
    pub fn splat(m: &Material, id: u32) -> Self {
        MaterialLanes {
            emission: V3::splat(m.emission),
            ambient: V3::splat(m.ambient),
            diffuse: V3::splat(m.diffuse),
            specular: V3::splat(m.specular),
            shininess: T::splat(m.shininess),
            ids: [id; 16],
            alpha: None,
        }
    }
}

impl<T: F8Ops> MaterialLanes<T> {
    /// Eight materials, one per lane, of indices `ids`; splatted when they
    /// are all the same (the common case), gathered otherwise.
    #[inline(always)]
    pub fn gather(ms: &[Material; 8], ids: [u32; 8]) -> Self {
        if ms.iter().all(|m| m == &ms[0]) && ids.iter().all(|&i| i == ids[0]) {
            return MaterialLanes::splat(&ms[0], ids[0]);
        }
        let lane = kernel(
            #[inline(always)]
            |f: fn(&Material) -> f32| T::from(std::array::from_fn::<f32, 8, _>(|i| f(&ms[i]))),
        );
        let mut all = [ids[0]; 16];
        all[..8].copy_from_slice(&ids);
        MaterialLanes {
            emission: V3 { x: lane(|m| m.emission.x), y: lane(|m| m.emission.y), z: lane(|m| m.emission.z) },
            ambient: V3 { x: lane(|m| m.ambient.x), y: lane(|m| m.ambient.y), z: lane(|m| m.ambient.z) },
            diffuse: V3 { x: lane(|m| m.diffuse.x), y: lane(|m| m.diffuse.y), z: lane(|m| m.diffuse.z) },
            specular: V3 { x: lane(|m| m.specular.x), y: lane(|m| m.specular.y), z: lane(|m| m.specular.z) },
            shininess: lane(|m| m.shininess),
            ids: all,
            alpha: None,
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

/// The material of some lanes, ready to light: the coefficients, the model
/// of every lane, and the index of the material when every lane has it
/// unchanged (its row of the [`MaterialLightTable`] then applies).
#[derive(Clone, Copy)]
pub struct LitMaterial<T: Lanes> {
    /// The coefficients of every lane.
    pub lanes: MaterialLanes<T>,
    /// The model of every lane.
    pub brdf: BrdfLanes,
    /// The one material of every lane, without vertex colours.
    pub one: Option<u32>,
}

impl<T: Lanes> LitMaterial<T> {
    /// Material `id` unchanged in every lane (`default` is the model of
    /// materials that name none): the common case, which every path takes
    /// through here or through [`LitMaterial::new`].
    #[inline(always)]
    pub fn one(materials: &[Material], default: Brdf, id: u32) -> LitMaterial<T> {
        let m = &materials[id as usize];
        LitMaterial {
            lanes: MaterialLanes::splat(m, id),
            brdf: BrdfLanes::One(m.brdf.unwrap_or(default)),
            one: Some(id),
        }
    }
}

impl<T: F8Ops> LitMaterial<T> {
    /// The lanes' material, built the one way every path builds it
    /// (`default` is the model of materials that name none).
    #[inline(always)]
    pub fn new(materials: &[Material], default: Brdf, which: LaneMaterials) -> LitMaterial<T> {
        let brdf_of = |m: &Material| m.brdf.unwrap_or(default);
        match which {
            LaneMaterials::One(id) => LitMaterial::one(materials, default, id),
            LaneMaterials::PerLane(ids, None) if ids.iter().all(|&i| i == ids[0]) => {
                LitMaterial::one(materials, default, ids[0])
            }
            LaneMaterials::PerLane(ids, colors) => {
                let ms: [Material; 8] = std::array::from_fn(|i| {
                    let m = materials[ids[i] as usize];
                    colors.map_or(m, |c| with_color(m, c[i]))
                });
                let first = brdf_of(&ms[0]);
                let brdf = if ms.iter().all(|m| brdf_of(m) == first) {
                    BrdfLanes::One(first)
                } else {
                    BrdfLanes::Mixed(
                        Brdf::ALL.map(|b| (0..8).filter(|&i| brdf_of(&ms[i]) == b).fold(0u32, |bits, i| bits | 1 << i)),
                    )
                };
                LitMaterial { lanes: MaterialLanes::gather(&ms, ids), brdf, one: None }
            }
        }
    }
}

impl<H: F8Ops> LitMaterial<F32x16<H>> {
    /// Two blocks' materials side by side (`a` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(a: &LitMaterial<H>, b: &LitMaterial<H>) -> Self {
        LitMaterial {
            lanes: MaterialLanes::from_halves(&a.lanes, &b.lanes),
            brdf: BrdfLanes::from_halves(&a.brdf, &b.brdf),
            one: a.one.filter(|&m| b.one == Some(m)),
        }
    }
}

impl BrdfLanes {
    /// Two blocks' models side by side (`a` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(a: &BrdfLanes, b: &BrdfLanes) -> Self {
        let bits = |x: &BrdfLanes, m: Brdf| match x {
            BrdfLanes::One(one) => {
                if *one == m {
                    0xff
                } else {
                    0
                }
            }
            BrdfLanes::Mixed(bits) => bits[m as usize],
        };
        match (a, b) {
            (BrdfLanes::One(x), BrdfLanes::One(y)) if x == y => BrdfLanes::One(*x),
            _ => BrdfLanes::Mixed(Brdf::ALL.map(|m| bits(a, m) | bits(b, m) << 8)),
        }
    }
}

impl<H: F8Ops> MaterialLanes<F32x16<H>> {
    /// Two blocks' materials side by side (`a` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(a: &MaterialLanes<H>, b: &MaterialLanes<H>) -> Self {
        MaterialLanes {
            emission: V3::from_halves(a.emission, b.emission),
            ambient: V3::from_halves(a.ambient, b.ambient),
            diffuse: V3::from_halves(a.diffuse, b.diffuse),
            specular: V3::from_halves(a.specular, b.specular),
            shininess: F32x16::from_halves(a.shininess, b.shininess),
            ids: {
                let mut ids = a.ids;
                ids[8..].copy_from_slice(&b.ids[..8]);
                ids
            },
            alpha: match (a.alpha, b.alpha) {
                (None, None) => None,
                (x, y) => {
                    let own = H::splat(-1.0);
                    Some(F32x16::from_halves(x.unwrap_or(own), y.unwrap_or(own)))
                }
            },
        }
    }
}
