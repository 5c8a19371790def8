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
    light, BrdfLanes, LaneMaterials, LightSet, LitMaterial, MaterialLanes, MaterialLightTable, Surface, SurfaceCorners,
    Terms, TermsLanes, Viewer,
};
use crate::wide::{f32x8, i32x8, F32x16, V3};
use wide::CmpEq;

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
    pub fn at(&self, sx: i32, sy: i32) -> Vec3 {
        let w = self.weights.at(sx, sy);
        blend(self.color, [w.x, w.y, w.z]).to_vec3()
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

impl FragmentPayload for GouraudFragments<'_> {
    #[inline(always)]
    fn keep_sample(&mut self, slot: usize, sx: i32, sy: i32) {
        let c = self.corners.at(sx, sy);
        for (plane, c) in self.color.iter_mut().zip(c.to_array()) {
            plane[slot] = c;
        }
    }

    #[inline(always)]
    fn keep_lanes(&mut self, slot: usize, sx: i32, sy: i32, kept: f32x8) {
        if !kept.any() {
            return;
        }
        let rgb = blend(self.corners.color, self.corners.weights.at_lanes(sx, sy));
        for (plane, c) in self.color.iter_mut().zip([rgb.x, rgb.y, rgb.z]) {
            let dst: &mut [f32; 8] = (&mut plane[slot..slot + 8]).try_into().expect("eight samples of slack");
            *dst = kept.blend(c, f32x8::from(*dst)).to_array();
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

/// The interpolated surface at the lanes of a block, the model of every
/// lane, and the one material of every lane when they share one unchanged.
struct PhongInputs {
    surface: Surface<f32x8>,
    brdf: BrdfLanes<f32x8>,
    one_material: Option<u32>,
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
    pub fn triangles(&self) -> BlockTriangles {
        let ids: i32x8 = bytemuck::cast(self.ids);
        let left = !(ids.cmp_eq(i32x8::splat(NO_TRIANGLE as i32)).move_mask() as u32) & 0xff;
        BlockTriangles { ids, left }
    }

    /// Whether no lane shows a triangle.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.ids == [NO_TRIANGLE; 8]
    }

    /// The lanes that show a triangle.
    #[inline(always)]
    pub fn covered(&self) -> f32x8 {
        let ids: i32x8 = bytemuck::cast(self.ids);
        bytemuck::cast(!ids.cmp_eq(i32x8::splat(NO_TRIANGLE as i32)))
    }
}

/// The iterator of [`Block::triangles`]: `(triangle, lanes)`. An iterator
/// rather than a callback, so that the per-triangle work stays inlined in
/// the shading loop (a callback was compiled out of line).
#[derive(Debug, Clone, Copy)]
pub struct BlockTriangles {
    ids: i32x8,
    /// Covered lanes not yet returned.
    left: u32,
}

impl Iterator for BlockTriangles {
    type Item = (u32, f32x8);

    #[inline(always)]
    fn next(&mut self) -> Option<(u32, f32x8)> {
        if self.left == 0 {
            return None;
        }
        let t = self.ids.as_array_ref()[self.left.trailing_zeros() as usize] as u32;
        let lanes = self.ids.cmp_eq(i32x8::splat(t as i32));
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
        PhongCorners {
            weights: t.weight_planes(),
            corners: SurfaceCorners {
                position: idx.map(|i| world.positions[i]),
                normal: idx.map(|i| world.normals[i]),
                flip: self.flip_sign(t),
                vertex_color,
            },
            material: world.triangle_material[tri],
        }
    }

    /// The Gouraud colours of the lanes of `block` (garbage in empty lanes).
    #[inline(always)]
    pub fn gouraud_block(&self, triangles: &SetupList, block: &Block) -> V3<f32x8> {
        let zero = f32x8::splat(0.0);
        let mut rgb = V3 { x: zero, y: zero, z: zero };
        for (k, (t, lanes)) in block.triangles().enumerate() {
            let c = self.gouraud_corners(triangles.get(t));
            let here = blend(c.color, c.weights.at_lanes(block.sx, block.sy));
            // The first triangle fills every lane (as in `phong_inputs`).
            rgb = if k == 0 { here } else { V3::select(lanes, here, rgb) };
        }
        rgb
    }

    /// Phong-light the lanes of `block` (garbage in empty lanes): the
    /// surface interpolated per lane as [`ShadeContext::phong_corners`] gives
    /// it, then lit.
    #[inline(always)]
    pub fn phong_block(&self, triangles: &SetupList, block: &Block) -> TermsLanes<f32x8> {
        let PhongInputs { surface, brdf, one_material } = self.phong_inputs(triangles, block);
        let products = one_material.map(|m| self.products.of(m));
        light(&surface, &brdf, products, self.lights, self.viewer)
    }

    /// [`ShadeContext::phong_block`] of two blocks at once (`a` in lanes 0
    /// to 7): the same values, lit in one pass of sixteen lanes.
    #[inline(always)]
    pub fn phong_pair(&self, triangles: &SetupList, a: &Block, b: &Block) -> TermsLanes<F32x16> {
        let (a, b) = (self.phong_inputs(triangles, a), self.phong_inputs(triangles, b));
        let surface = Surface {
            position: V3::from_halves(a.surface.position, b.surface.position),
            normal: V3::from_halves(a.surface.normal, b.surface.normal),
            material: MaterialLanes::from_halves(&a.surface.material, &b.surface.material),
        };
        let brdf = BrdfLanes::from_halves(&a.brdf, &b.brdf);
        let one_material = a.one_material.filter(|&m| b.one_material == Some(m));
        let products = one_material.map(|m| self.products.of(m));
        light(&surface, &brdf, products, self.lights, self.viewer)
    }

    /// The surface at the lanes of `block`, interpolated, and its material.
    #[inline(always)]
    fn phong_inputs(&self, triangles: &SetupList, block: &Block) -> PhongInputs {
        let world = self.world;
        let zero = f32x8::splat(0.0);
        let zero3 = V3 { x: zero, y: zero, z: zero };
        let (mut p, mut n) = (zero3, zero3);
        let mut vertex_color = [zero; 4];
        // The first triangle's material, and whether another differs.
        let mut first_material = None;
        let mut mixed = false;
        for (k, (t, lanes)) in block.triangles().enumerate() {
            let c = self.phong_corners(triangles.get(t));
            let w = c.weights.at_lanes(block.sx, block.sy);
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
        let covered = block.covered();
        // Where the vertex normals cancel, the face normal stands in (rare:
        // found once per block, then lane by lane, as `finish_normal` does).
        let cancel = n.dot(n).cmp_eq(zero) & covered;
        if cancel.any() {
            let mut normal = [n.x.to_array(), n.y.to_array(), n.z.to_array()];
            let lanes = cancel.move_mask();
            for (i, &id) in block.ids.iter().enumerate() {
                if lanes >> i & 1 != 0 {
                    let t = triangles.get(id);
                    let face = world.face_normal(t.triangle as usize) * self.flip_sign(t);
                    [normal[0][i], normal[1][i], normal[2][i]] = face.to_array();
                }
            }
            n = V3 { x: normal[0].into(), y: normal[1].into(), z: normal[2].into() };
        }
        let first = first_material.unwrap_or(0);
        let which = if world.colors.is_empty() && !mixed {
            LaneMaterials::One(first)
        } else {
            let ids = block.ids.map(|id| {
                if id == NO_TRIANGLE {
                    first
                } else {
                    world.triangle_material[triangles.get(id).triangle as usize]
                }
            });
            let colors = (!world.colors.is_empty()).then(|| {
                let c = vertex_color.map(|c| c.to_array());
                std::array::from_fn(|i| Vec4::new(c[0][i], c[1][i], c[2][i], c[3][i]))
            });
            LaneMaterials::PerLane(ids, colors)
        };
        let LitMaterial { lanes, brdf, one } =
            LitMaterial::new(&world.materials, &world.material_tangents, self.shading.model, which);
        PhongInputs {
            surface: Surface { position: p, normal: n.normalize_or_zero(), material: lanes },
            brdf,
            one_material: one,
        }
    }

    /// The colour (clamped) and terms of a Gouraud or flat sample.
    #[inline]
    pub fn interpolated_color(&self, t: &SetupTriangle, sx: i32, sy: i32) -> (Vec3, Terms) {
        let side = if self.flipped(t) { &self.vertex.back } else { &self.vertex.front };
        let tri = t.triangle as usize;
        match self.shading.interpolation {
            Interpolation::Flat => (side.color[tri], if self.keep_terms { side.terms[tri] } else { Terms::default() }),
            _ => {
                // The colour exactly as the block path computes it, so
                // asking for term AOVs does not move it by a rounding.
                let color = self.gouraud_corners(t).at(sx, sy);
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
            _ => finish_normal(n, face),
        };
        SurfaceSample { normal, depth: self.depth_row.dot(p.to_vec3().extend(1.0)), object: world.triangle_object[tri] }
    }

    /// The opacity of the material of triangle `t`.
    #[inline(always)]
    pub fn opacity(&self, t: &SetupTriangle) -> f32 {
        self.world.materials[self.world.triangle_material[t.triangle as usize] as usize].opacity
    }
}
