//! The shade stage: for each visible sample, interpolate what the chosen
//! interpolation needs from the original triangle, then evaluate the
//! equation (Phong) or blend the lit corner colours (Gouraud, flat).
//!
//! Design rule: samples are shaded in [`Block`]s of eight neighbours of a
//! tile row, one SIMD lane each. A block is interpolated once per distinct
//! triangle among its lanes (one, inside a triangle of a coarse mesh), each
//! pass writing its triangle's lanes (through
//! [`crate::shade::SurfaceCorners::interpolate`], the interpolation every
//! path shares), and then lit in one call of [`crate::shade::light`] (two
//! blocks at once where a tile row allows: [`ShadeContext::phong_pair`]). Every lane's arithmetic is the scalar
//! path's (the same generic code, multiply-adds fused on both through
//! [`Lanes::mul_add`]), so which samples share a block never changes a
//! picture.

use glam::{Vec3, Vec4};

use super::raster::{FragmentPayload, SetupList, SetupTriangle, WeightPlanes, NO_TRIANGLE};
use super::vertex::{LitSide, VertexOutputs, WorldGeometry};
use crate::scene::{Interpolation, ShadingSettings};
use crate::shade::surface::{blend, finish_normal};
use crate::shade::{
    light, LaneMaterials, LightSet, LitMaterial, MaterialLightTable, Surface, SurfaceCorners, Terms, TermsLanes, Viewer,
};
use crate::wide::isa::{kernel, F8Ops, I8Ops, Isa};
use crate::wide::{F32x16, Lanes, V3};

/// Everything shading needs for one view, shared read-only by all tiles.
#[derive(Debug, Clone, Copy)]
pub struct ShadeContext<'a> {
    /// World-space geometry.
    pub world: &'a WorldGeometry,
    /// Clip positions and Gouraud/flat colours.
    pub vertex: &'a VertexOutputs,
    /// The lights.
    pub lights: &'a LightSet,
    /// Every material's products with every light.
    pub products: &'a MaterialLightTable,
    /// Shading settings.
    pub shading: ShadingSettings,
    /// How `V` is found.
    pub viewer: Viewer,
    /// Maps a world point `(p, 1)` to its eye-space depth `-z_eye` by a dot product.
    pub depth_row: Vec4,
    /// Whether to keep the four terms (for the term AOVs).
    pub keep_terms: bool,
}

#[inline(always)]
fn blend_terms(side: &LitSide, idx: [usize; 3], w: Vec3) -> Terms {
    side.terms[idx[0]].scale(w.x).add(&side.terms[idx[1]].scale(w.y)).add(&side.terms[idx[2]].scale(w.z))
}

/// The geometric quantities of a visible sample, for the AOVs.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceSample {
    /// World-space position.
    pub position: Vec3,
    /// World-space unit shading normal (after the two-sided flip).
    pub normal: Vec3,
    /// Eye-space distance along the view axis.
    pub depth: f32,
    /// Scene object index.
    pub object: u32,
}

/// A set-up triangle's lit corner colours (see [`ShadeContext::gouraud_corners`]).
#[derive(Debug, Clone, Copy)]
pub struct GouraudCorners {
    weights: WeightPlanes,
    color: [Vec3; 3],
}

impl GouraudCorners {
    /// The Gouraud colour at sample `(sx, sy)`.
    #[inline(always)]
    pub fn at<I: Isa>(&self, sx: i32, sy: i32) -> Vec3 {
        let c = blend(self.color, self.weights.at_in::<I>(sx, sy));
        Vec3::new(c.x.into(), c.y.into(), c.z.into())
    }
}

/// The one-pass Gouraud path's [`FragmentPayload`]: the colour of each
/// sample a triangle keeps, blended as [`ShadeContext::gouraud_block`]
/// blends it (the same bits), written to the tile's colour planes as the
/// triangle is rasterized. No triangle is looked up per block of samples
/// afterwards; a sample drawn over is shaded again, which for a colour
/// blend costs less than the lookups.
pub struct GouraudFragments<'a> {
    /// The triangle being rasterized.
    pub corners: GouraudCorners,
    /// The tile's colour planes, slots as in its visibility buffer.
    pub color: &'a mut [Vec<f32>; 3],
}

impl<I: Isa> FragmentPayload<I> for GouraudFragments<'_> {
    #[inline(always)]
    fn keep_sample(&mut self, slot: usize, sx: i32, sy: i32) {
        let c = self.corners.at::<I>(sx, sy);
        for (plane, c) in self.color.iter_mut().zip(c.to_array()) {
            plane[slot] = c;
        }
    }

    #[inline(always)]
    fn keep_lanes(&mut self, slot: usize, sx: i32, sy: i32, kept: I::F8) {
        if !I::F8::any(kept) {
            return;
        }
        let rgb = blend(self.corners.color, self.corners.weights.at_lanes::<I>(sx, sy));
        for (plane, c) in self.color.iter_mut().zip([rgb.x, rgb.y, rgb.z]) {
            let dst: &mut [f32; 8] = (&mut plane[slot..slot + 8]).try_into().expect("eight samples of slack");
            *dst = kept.blend(c, I::F8::from(*dst)).to_array();
        }
    }
}

/// What Phong interpolation needs of a set-up triangle (see
/// [`ShadeContext::phong_corners`]).
#[derive(Debug, Clone, Copy)]
pub struct PhongCorners {
    weights: WeightPlanes,
    corners: SurfaceCorners,
    material: u32,
}

/// The interpolated geometry at the lanes of a block, and what they are
/// made of: the one material of every lane when they share one unchanged
/// (the common case, lit without building anything per lane), else the
/// vertex colours the per-lane materials need.
///
/// Plain lanes only: the material lanes are built where they are lit, so
/// the common case never carries (or copies) a per-lane material that it
/// does not use. Measured: building them here and merging the two cases'
/// values cost a third more instructions per Phong block.
struct PhongInputs<I: Isa> {
    position: V3<I::F8>,
    normal: V3<I::F8>,
    one_material: Option<u32>,
    vertex_color: [I::F8; 4],
}

/// Eight neighbouring samples of one tile row, one lane each: lane `i` is
/// sample `(sx + i, sy)`, showing setup triangle `ids[i]` (or
/// [`NO_TRIANGLE`]).
#[derive(Debug, Clone, Copy)]
pub struct Block {
    /// Sample column of lane 0.
    pub sx: i32,
    /// Sample row.
    pub sy: i32,
    /// The visible triangle of each lane.
    pub ids: [u32; 8],
}

impl Block {
    /// Every distinct triangle of the block, in lane order of first
    /// appearance, with the mask of its lanes.
    #[inline(always)]
    pub fn triangles<I: Isa>(&self) -> BlockTriangles<I> {
        let ids: I::I8 = bytemuck::cast(self.ids);
        let left = !(ids.cmp_eq(I::I8::splat(NO_TRIANGLE as i32)).move_mask() as u32) & 0xff;
        BlockTriangles { ids, left }
    }

    /// Whether no lane shows a triangle.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.ids == [NO_TRIANGLE; 8]
    }

    /// The lanes that show a triangle.
    #[inline(always)]
    pub fn covered<I: Isa>(&self) -> I::F8 {
        let ids: I::I8 = bytemuck::cast(self.ids);
        bytemuck::cast(!ids.cmp_eq(I::I8::splat(NO_TRIANGLE as i32)))
    }
}

/// The iterator of [`Block::triangles`]: `(triangle, lanes)`. An iterator
/// rather than a callback, so that the per-triangle work stays inlined in
/// the shading loop (a callback was compiled out of line).
#[derive(Debug, Clone, Copy)]
pub struct BlockTriangles<I: Isa> {
    ids: I::I8,
    /// Covered lanes not yet returned.
    left: u32,
}

impl<I: Isa> Iterator for BlockTriangles<I> {
    type Item = (u32, I::F8);

    #[inline(always)]
    fn next(&mut self) -> Option<(u32, I::F8)> {
        if self.left == 0 {
            return None;
        }
        let t = self.ids.to_array()[self.left.trailing_zeros() as usize] as u32;
        let lanes = self.ids.cmp_eq(I::I8::splat(t as i32));
        self.left &= !(lanes.move_mask() as u32);
        Some((t, bytemuck::cast(lanes)))
    }
}

impl ShadeContext<'_> {
    /// Whether a triangle is lit as a back face (two-sided lighting).
    #[inline(always)]
    fn flipped(&self, t: &SetupTriangle) -> bool {
        self.shading.two_sided && !t.front
    }

    /// -1 for a triangle lit as a back face, else 1: what its normals are
    /// multiplied by.
    #[inline(always)]
    fn flip_sign(&self, t: &SetupTriangle) -> f32 {
        if self.flipped(t) {
            -1.0
        } else {
            1.0
        }
    }

    /// The lit corner colours of set-up triangle `t`, fetched once per block
    /// it shows in.
    #[inline(always)]
    pub fn gouraud_corners(&self, t: &SetupTriangle) -> GouraudCorners {
        let side = if self.flipped(t) { &self.vertex.back } else { &self.vertex.front };
        let idx = self.world.triangles[t.triangle as usize].map(|i| i as usize);
        GouraudCorners { weights: t.weight_planes(), color: idx.map(|i| side.color[i]) }
    }

    /// What Phong interpolation needs of set-up triangle `t`, fetched once
    /// per block it shows in.
    #[inline(always)]
    pub fn phong_corners(&self, t: &SetupTriangle) -> PhongCorners {
        let world = self.world;
        let tri = t.triangle as usize;
        let idx = world.triangles[tri].map(|i| i as usize);
        let vertex_color = if world.colors.is_empty() { [Vec4::ZERO; 3] } else { idx.map(|i| world.colors[i]) };
        let tangent =
            if world.frame_tangents.is_empty() { [Vec4::ZERO; 3] } else { idx.map(|i| world.frame_tangents[i]) };
        PhongCorners {
            weights: t.weight_planes(),
            corners: SurfaceCorners {
                position: idx.map(|i| world.positions[i]),
                normal: idx.map(|i| world.normals[i]),
                flip: self.flip_sign(t),
                vertex_color,
                tangent,
            },
            material: world.triangle_material[tri],
        }
    }

    /// The Gouraud colours of the lanes of `block` (garbage in empty lanes).
    #[inline(always)]
    pub fn gouraud_block<I: Isa>(&self, _: I, triangles: &SetupList, block: &Block) -> V3<I::F8> {
        let zero = I::F8::splat(0.0);
        let mut rgb = V3 { x: zero, y: zero, z: zero };
        for (k, (t, lanes)) in block.triangles::<I>().enumerate() {
            let c = self.gouraud_corners(triangles.get(t));
            let here = blend(c.color, c.weights.at_lanes::<I>(block.sx, block.sy));
            // The first triangle fills every lane (as in `phong_inputs`).
            rgb = if k == 0 { here } else { V3::select(lanes, here, rgb) };
        }
        rgb
    }

    /// Phong-light the lanes of `block` (garbage in empty lanes): the
    /// surface interpolated per lane as [`ShadeContext::phong_corners`] gives
    /// it, then lit.
    #[inline(always)]
    pub fn phong_block<I: Isa>(&self, isa: I, triangles: &SetupList, block: &Block) -> TermsLanes<I::F8> {
        let inputs = self.phong_inputs::<I>(triangles, block);
        match inputs.one_material {
            Some(id) => self.lit(isa, self.one_material(id), [inputs.position, inputs.normal], None),
            None => self.phong_block_per_lane(isa, triangles, block, &inputs),
        }
    }

    /// [`ShadeContext::phong_block`] of two blocks at once (`a` in lanes 0
    /// to 7): the same values, lit in one pass of sixteen lanes.
    #[inline(always)]
    pub fn phong_pair<I: Isa>(&self, isa: I, triangles: &SetupList, a: &Block, b: &Block) -> TermsLanes<F32x16<I::F8>> {
        let inputs = [self.phong_inputs::<I>(triangles, a), self.phong_inputs::<I>(triangles, b)];
        match (inputs[0].one_material, inputs[1].one_material) {
            (Some(x), Some(y)) if x == y => self.lit(isa, self.one_material(x), halves(&inputs), None),
            _ => self.phong_pair_per_lane(isa, triangles, [a, b], &inputs),
        }
    }

    /// Material `id` in every lane.
    #[inline(always)]
    fn one_material<T: Lanes>(&self, id: u32) -> LitMaterial<T> {
        LitMaterial::one(&self.world.materials, self.shading.model, id)
    }

    /// The lighting of lanes at `position` with unit normal `normal`.
    #[inline(always)]
    fn lit<I: Isa, T: Lanes>(
        &self,
        isa: I,
        material: LitMaterial<T>,
        [position, normal]: [V3<T>; 2],
        tangent: Option<V3<T>>,
    ) -> TermsLanes<T> {
        let products = material.one.map(|m| self.products.of(m));
        let surface = Surface { position, normal, material: &material.lanes, tangent };
        light(isa, &surface, &material.brdf, products, &self.world.params, self.lights, self.viewer)
    }

    /// [`ShadeContext::phong_block`] where the lanes' materials differ or
    /// carry vertex colours. Out of line: less common, and inlined it would
    /// double the code of the loop. Runs in `isa`'s instructions.
    #[inline(never)]
    fn phong_block_per_lane<I: Isa>(
        &self,
        isa: I,
        triangles: &SetupList,
        block: &Block,
        inputs: &PhongInputs<I>,
    ) -> TermsLanes<I::F8> {
        isa.run(
            #[inline(always)]
            || {
                let mut normal = inputs.normal;
                let material = self.lane_materials(isa, triangles, block, inputs, &mut normal);
                self.lit(isa, material, [inputs.position, normal], self.lane_tangents::<I>(triangles, block))
            },
        )
    }

    /// [`ShadeContext::phong_pair`] where the lanes' materials differ or
    /// carry vertex colours (out of line, as [`Self::phong_block_per_lane`]).
    #[inline(never)]
    fn phong_pair_per_lane<I: Isa>(
        &self,
        isa: I,
        triangles: &SetupList,
        blocks: [&Block; 2],
        inputs: &[PhongInputs<I>; 2],
    ) -> TermsLanes<F32x16<I::F8>> {
        isa.run(
            #[inline(always)]
            || {
                let mut normals = [inputs[0].normal, inputs[1].normal];
                let a = self.lane_materials(isa, triangles, blocks[0], &inputs[0], &mut normals[0]);
                let b = self.lane_materials(isa, triangles, blocks[1], &inputs[1], &mut normals[1]);
                let tangents =
                    (self.lane_tangents::<I>(triangles, blocks[0]), self.lane_tangents::<I>(triangles, blocks[1]));
                let tangent = match tangents {
                    (Some(a), Some(b)) => Some(V3::from_halves(a, b)),
                    _ => None,
                };
                let position = V3::from_halves(inputs[0].position, inputs[1].position);
                let normal = V3::from_halves(normals[0], normals[1]);
                self.lit(isa, LitMaterial::from_halves(&a, &b), [position, normal], tangent)
            },
        )
    }

    /// The tangent of every lane of `block`, its triangle's
    /// ([`WorldGeometry::tangents`]; empty lanes take the first covered
    /// lane's, and a block with none `+x`), or `None` where the scene has
    /// no per-triangle tangents.
    #[inline(always)]
    fn lane_tangents<I: Isa>(&self, triangles: &SetupList, block: &Block) -> Option<V3<I::F8>> {
        let tangents = &self.world.tangents;
        if tangents.is_empty() {
            return None;
        }
        let first = block.ids.iter().copied().find(|&id| id != NO_TRIANGLE);
        let of = |i: usize| match (block.ids[i], first) {
            (_, None) => Vec3::X,
            (NO_TRIANGLE, Some(id)) | (id, _) => tangents[triangles.get(id).triangle as usize],
        };
        let lanes: [Vec3; 8] = std::array::from_fn(of);
        let channel = |k: usize| I::F8::from(std::array::from_fn::<f32, 8, _>(|i| lanes[i][k]));
        Some(V3 { x: channel(0), y: channel(1), z: channel(2) })
    }

    /// The material of every lane of `block`, vertex colours applied, and
    /// (textured blocks) `normal` perturbed by normal maps.
    #[inline(always)]
    fn lane_materials<I: Isa>(
        &self,
        isa: I,
        triangles: &SetupList,
        block: &Block,
        inputs: &PhongInputs<I>,
        normal: &mut V3<I::F8>,
    ) -> LitMaterial<I::F8> {
        let world = self.world;
        let material_of = |id: u32| world.triangle_material[triangles.get(id).triangle as usize];
        let which = match inputs.one_material {
            Some(id) => LaneMaterials::One(id),
            None => {
                // Empty lanes take the material of the first covered one.
                let first = block.ids.iter().find(|&&id| id != NO_TRIANGLE).map_or(0, |&id| material_of(id));
                let ids = block.ids.map(|id| if id == NO_TRIANGLE { first } else { material_of(id) });
                let colors = (!world.colors.is_empty()).then(|| {
                    let c = inputs.vertex_color.map(|c| c.to_array());
                    std::array::from_fn(|i| Vec4::new(c[0][i], c[1][i], c[2][i], c[3][i]))
                });
                LaneMaterials::PerLane(ids, colors)
            }
        };
        let mut lit = LitMaterial::new(&world.materials, self.shading.model, which);
        if world.textured {
            self.apply_textures(isa, triangles, block, &mut lit, normal);
        }
        lit
    }

    /// Multiply the lanes' coefficients by their materials' texture maps,
    /// sampled once per sample at its texture coordinates (each distinct
    /// triangle of the block in turn; a map multiplies its coefficient).
    /// A normal map replaces the lanes' unit `normal` by the mapped one.
    /// Out of line (only textured blocks come here) and in `isa`'s
    /// instructions.
    #[inline(never)]
    fn apply_textures<I: Isa>(
        &self,
        isa: I,
        triangles: &SetupList,
        block: &Block,
        lit: &mut LitMaterial<I::F8>,
        normal: &mut V3<I::F8>,
    ) {
        isa.run(
            #[inline(always)]
            || self.apply_textures_in::<I>(triangles, block, lit, normal),
        )
    }

    #[inline(always)]
    fn apply_textures_in<I: Isa>(
        &self,
        triangles: &SetupList,
        block: &Block,
        lit: &mut LitMaterial<I::F8>,
        normal: &mut V3<I::F8>,
    ) {
        use crate::material::metal_rough_coefficients;
        use crate::texture::sample::{sample_map, Derivatives};
        let world = self.world;
        let mut changed = false;
        for (t, lanes) in block.triangles::<I>() {
            let setup = triangles.get(t);
            let tri = setup.triangle as usize;
            let material = &world.materials[world.triangle_material[tri] as usize];
            let maps = material.maps;
            if !maps.any() {
                continue;
            }
            let st = if world.texcoords.is_empty() {
                [glam::Vec2::ZERO; 3]
            } else {
                world.triangles[tri].map(|i| world.texcoords[i as usize])
            };
            let ([s, tc], d) = setup.weight_planes().texcoords_lanes::<I>(block.sx, block.sy, st);
            let d = Derivatives { s_dx: d[0], t_dx: d[1], s_dy: d[2], t_dy: d[3] };
            let m = &mut lit.lanes;
            let texel = kernel(
                #[inline(always)]
                |id: crate::texture::TextureId| sample_map(&world.textures[id.index()], s, tc, &d),
            );
            let rgb = kernel(
                #[inline(always)]
                |id: crate::texture::TextureId| {
                    let c = texel(id);
                    V3 { x: c[0], y: c[1], z: c[2] }
                },
            );
            let apply = kernel(
                #[inline(always)]
                |c: &mut V3<I::F8>, id: Option<crate::texture::TextureId>| {
                    if let Some(id) = id {
                        *c = V3::select(lanes, *c * rgb(id), *c);
                    }
                },
            );
            let metal_rough =
                material.params.metal_rough.filter(|_| maps.diffuse.is_some() || maps.metallic_roughness.is_some());
            if let Some(f) = metal_rough {
                // glTF's model per texel, by the one mapping the factors take:
                // the diffuse slot holds the base colour texture.
                let mut base = V3::splat(f.base_color);
                if let Some(id) = maps.diffuse {
                    base = base * rgb(id);
                }
                let (mut metallic, mut roughness) = (I::F8::splat(f.metallic), I::F8::splat(f.roughness));
                if let Some(id) = maps.metallic_roughness {
                    let c = texel(id);
                    (metallic, roughness) = (metallic * c[2], roughness * c[1]);
                }
                let k = metal_rough_coefficients(base, metallic, roughness);
                m.diffuse = V3::select(lanes, k.diffuse, m.diffuse);
                m.ambient = V3::select(lanes, k.diffuse, m.ambient);
                m.specular = V3::select(lanes, k.specular, m.specular);
                m.alpha = Some(I::F8::select(lanes, k.alpha, m.alpha.unwrap_or(I::F8::splat(-1.0))));
            } else {
                apply(&mut m.diffuse, maps.diffuse);
            }
            apply(&mut m.ambient, maps.ambient);
            apply(&mut m.specular, maps.specular);
            apply(&mut m.emission, maps.emission);
            if let Some(id) = maps.shininess {
                let r = texel(id)[0];
                m.shininess = I::F8::select(lanes, m.shininess * r, m.shininess);
            }
            if let Some(id) = maps.normal {
                let mapped = self.normal_mapped_lanes::<I>(setup, block.sx, block.sy, *normal, texel(id), id);
                *normal = V3::select(lanes, mapped, *normal);
            }
            if let Some(id) = maps.occlusion {
                // glTF: 1 + strength (occ - 1), on the ambient term only.
                let one = I::F8::splat(1.0);
                let strength = I::F8::splat(world.textures[id.index()].bump_multiplier);
                let occlusion = one + strength * (texel(id)[0] - one);
                m.ambient = V3::select(lanes, m.ambient.scale(occlusion), m.ambient);
            }
            changed = true;
        }
        if changed {
            // Per-sample coefficients: the per-material light table no longer applies.
            lit.one = None;
        }
    }

    /// The normal-mapped unit normal at the eight samples `(sx + i, sy)` of
    /// set-up triangle `t`, from their unit `normal` and the normal map
    /// `id`'s texel `c` there: the triangle's interpolated tangent frame
    /// and [`crate::shade::surface::normal_mapped`], for the shading lanes and the
    /// normal AOV alike.
    #[inline(always)]
    fn normal_mapped_lanes<I: Isa>(
        &self,
        t: &SetupTriangle,
        sx: i32,
        sy: i32,
        normal: V3<I::F8>,
        c: [I::F8; 4],
        id: crate::texture::TextureId,
    ) -> V3<I::F8> {
        let corners = self.phong_corners(t).corners;
        let (tangent, sign) = corners.tangent(t.weight_planes().at_lanes::<I>(sx, sy));
        let scale = I::F8::splat(self.world.textures[id.index()].bump_multiplier);
        crate::shade::surface::normal_mapped(normal, tangent, sign, [c[0], c[1], c[2]], scale)
    }

    /// The surface at the lanes of `block`, interpolated, and whether its
    /// lanes share one material unchanged.
    #[inline(always)]
    fn phong_inputs<I: Isa>(&self, triangles: &SetupList, block: &Block) -> PhongInputs<I> {
        let world = self.world;
        let zero = I::F8::splat(0.0);
        let zero3 = V3 { x: zero, y: zero, z: zero };
        let (mut p, mut n) = (zero3, zero3);
        let mut vertex_color = [zero; 4];
        // The first triangle's material, and whether another differs.
        let mut first_material = None;
        let mut mixed = false;
        for (k, (t, lanes)) in block.triangles::<I>().enumerate() {
            let c = self.phong_corners(triangles.get(t));
            let w = c.weights.at_lanes::<I>(block.sx, block.sy);
            // The normal unnormalized, as the scalar path has it before
            // lighting.
            let (position, normal) = c.corners.interpolate(w);
            if k == 0 {
                // Every lane, no select: later triangles overwrite
                // theirs, and the rest are empty.
                (p, n) = (position, normal);
            } else {
                p = V3::select(lanes, position, p);
                n = V3::select(lanes, normal, n);
            }
            if !world.colors.is_empty() {
                let color = c.corners.color(w);
                for k in 0..4 {
                    vertex_color[k] = lanes.blend(color[k], vertex_color[k]);
                }
            }
            mixed |= first_material.is_some_and(|m| m != c.material);
            first_material.get_or_insert(c.material);
        }
        let covered = block.covered::<I>();
        // Where the vertex normals cancel, the face normal stands in (rare:
        // found once per block, then lane by lane, as `finish_normal` does).
        let cancel = n.dot(n).cmp_eq(zero) & covered;
        if I::F8::any(cancel) {
            let mut normal = [n.x.to_array(), n.y.to_array(), n.z.to_array()];
            let lanes = cancel.move_mask();
            for (i, &id) in block.ids.iter().enumerate() {
                if lanes >> i & 1 != 0 {
                    let t = triangles.get(id);
                    let face = world.face_normal(t.triangle as usize) * self.flip_sign(t);
                    [normal[0][i], normal[1][i], normal[2][i]] = face.to_array();
                }
            }
            n = V3 { x: I::F8::from(normal[0]), y: I::F8::from(normal[1]), z: I::F8::from(normal[2]) };
        }
        // A textured material's lanes are built per block (its coefficients
        // vary per sample), never taken from the light table.
        let textured = world.textured && first_material.is_some_and(|m| world.materials[m as usize].maps.any());
        // Per-triangle tangents are gathered per lane too (rare: only
        // anisotropic materials on meshes with texture coordinates have them).
        let one_material = (world.colors.is_empty() && !mixed && !textured && world.tangents.is_empty())
            .then(|| first_material.unwrap_or(0));
        PhongInputs { position: p, normal: n.normalize_or_zero(), one_material, vertex_color }
    }
}

/// Two blocks' positions and normals side by side.
#[inline(always)]
fn halves<I: Isa>(inputs: &[PhongInputs<I>; 2]) -> [V3<F32x16<I::F8>>; 2] {
    [V3::from_halves(inputs[0].position, inputs[1].position), V3::from_halves(inputs[0].normal, inputs[1].normal)]
}

impl ShadeContext<'_> {
    /// The colour (clamped) and terms of a Gouraud or flat sample.
    #[inline(always)]
    pub fn interpolated_color<I: Isa>(&self, _: I, t: &SetupTriangle, sx: i32, sy: i32) -> (Vec3, Terms) {
        let side = if self.flipped(t) { &self.vertex.back } else { &self.vertex.front };
        let tri = t.triangle as usize;
        match self.shading.interpolation {
            Interpolation::Flat => (side.color[tri], if self.keep_terms { side.terms[tri] } else { Terms::default() }),
            _ => {
                // The colour exactly as the block path computes it, so
                // asking for term AOVs does not move it by a rounding.
                let color = self.gouraud_corners(t).at::<I>(sx, sy);
                let terms = if self.keep_terms {
                    let idx = self.world.triangles[tri].map(|i| i as usize);
                    blend_terms(side, idx, t.original_weights(sx, sy))
                } else {
                    Terms::default()
                };
                (color, terms)
            }
        }
    }

    /// Normal, depth and object of a visible sample, for the AOVs: the
    /// surface interpolated as shading interpolates it.
    #[inline]
    pub fn surface(&self, t: &SetupTriangle, sx: i32, sy: i32) -> SurfaceSample {
        let world = self.world;
        let tri = t.triangle as usize;
        let c = self.phong_corners(t);
        let (p, n) = c.corners.interpolate(t.original_weights(sx, sy).to_array());
        let face = || world.face_normal(tri) * c.corners.flip;
        let normal = match self.shading.interpolation {
            Interpolation::Flat => face(),
            Interpolation::Phong => self.normal_mapped_at(t, sx, sy, finish_normal(n, face)),
            _ => finish_normal(n, face),
        };
        let position = p.to_vec3();
        SurfaceSample {
            position,
            normal,
            depth: self.depth_row.dot(position.extend(1.0)),
            object: world.triangle_object[tri],
        }
    }

    /// The unit normal `n` of the sample `(sx, sy)` of set-up triangle `t`
    /// after its material's normal map, if it has one (the normal AOV's;
    /// lane 0 of the lanes' computation, which the shading lanes share).
    fn normal_mapped_at(&self, t: &SetupTriangle, sx: i32, sy: i32, n: Vec3) -> Vec3 {
        use crate::texture::sample::{sample_map, Derivatives};
        use crate::wide::isa::Baseline;
        let world = self.world;
        let tri = t.triangle as usize;
        let Some(id) = world.materials[world.triangle_material[tri] as usize].maps.normal else {
            return n;
        };
        let st = if world.texcoords.is_empty() {
            [glam::Vec2::ZERO; 3]
        } else {
            world.triangles[tri].map(|i| world.texcoords[i as usize])
        };
        let ([s, tc], d) = t.weight_planes().texcoords_lanes::<Baseline>(sx, sy, st);
        let d = Derivatives { s_dx: d[0], t_dx: d[1], s_dy: d[2], t_dy: d[3] };
        let c = sample_map(&world.textures[id.index()], s, tc, &d);
        let m = self.normal_mapped_lanes::<Baseline>(t, sx, sy, V3::splat(n), c, id);
        Vec3::new(m.x.lane(0), m.y.lane(0), m.z.lane(0))
    }

    /// The opacity of the material of triangle `t`.
    #[inline(always)]
    pub fn opacity(&self, t: &SetupTriangle) -> f32 {
        self.world.materials[self.world.triangle_material[t.triangle as usize] as usize].opacity
    }
}
