//! The shade stage: for each visible sample, interpolate what the chosen
//! interpolation needs from the original triangle, then evaluate the
//! equation (Phong) or blend the lit corner colours (Gouraud, flat).
//!
//! Design rule: samples are shaded in [`Block`]s of eight neighbours of a
//! tile row, one SIMD lane each. A block is interpolated once per distinct
//! triangle among its lanes (one, inside a triangle of a coarse mesh), each
//! pass writing its triangle's lanes, and then lit in one call of
//! [`crate::shade::shade_lanes`] (two blocks at once where a tile row
//! allows: [`ShadeContext::phong_pair`]). Every lane's arithmetic is the scalar
//! path's (the same generic code, multiply-adds fused on both through
//! [`Lanes::mul_add`]), so which samples share a block never changes a
//! picture.

use glam::{Vec3, Vec4};

use super::raster::{FragmentPayload, SetupList, SetupTriangle, WeightPlanes, NO_TRIANGLE};
use super::vertex::{with_color, LitSide, VertexOutputs, Viewer, WorldGeometry};
use crate::scene::{Interpolation, ShadingSettings};
use crate::shade::{shade_lanes, LightSet, MaterialLanes, MaterialLightTable, Terms, TermsLanes};
use crate::wide::{f32x8, i32x8, F32x16, Lanes, V3};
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
fn blend3(values: [Vec3; 3], w: Vec3) -> Vec3 {
    values[0] * w.x + values[1] * w.y + values[2] * w.z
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
    /// World positions.
    position: [Vec3; 3],
    /// Unit vertex normals, before the two-sided flip.
    normal: [Vec3; 3],
    /// -1 for a back face lit two-sided, else 1.
    flip: f32,
    /// Vertex colours, when the scene has them.
    vertex_color: [Vec4; 3],
    material: u32,
}

/// The interpolated inputs of the equation at the lanes of a block.
struct PhongInputs {
    /// World position.
    p: V3<f32x8>,
    /// Unit shading normal.
    n: V3<f32x8>,
    material: MaterialLanes<f32x8>,
    /// The material of every lane, when they share one and no vertex
    /// colours replace it.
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

/// The values at the corners blended by weights `w`, any number of lanes
/// (fused: `v0 w0 + v1 w1 + v2 w2` rounded twice, not five times).
#[inline(always)]
fn blend<T: Lanes>(values: [Vec3; 3], [w0, w1, w2]: [T; 3]) -> V3<T> {
    let channel =
        |k: usize| T::splat(values[2][k]).mul_add(w2, T::splat(values[1][k]).mul_add(w1, T::splat(values[0][k]) * w0));
    V3 { x: channel(0), y: channel(1), z: channel(2) }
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

    /// The interpolated unit normal of triangle `t` at weights `w`, falling
    /// back to the face normal where the vertex normals cancel.
    #[inline(always)]
    fn normal_at(&self, t: &SetupTriangle, idx: [usize; 3], w: Vec3) -> Vec3 {
        let world = self.world;
        let tri = t.triangle as usize;
        let n = match self.shading.interpolation {
            Interpolation::Flat => world.face_normal(tri),
            _ => {
                let n = blend3(idx.map(|i| world.normals[i]), w).normalize_or_zero();
                if n == Vec3::ZERO {
                    world.face_normal(tri)
                } else {
                    n
                }
            }
        };
        if self.flipped(t) {
            -n
        } else {
            n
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
            position: idx.map(|i| world.positions[i]),
            normal: idx.map(|i| world.normals[i]),
            flip: self.flip_sign(t),
            vertex_color,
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
    /// position, normal and material interpolated per lane as
    /// [`ShadeContext::phong_corners`] gives them, then the equation.
    #[inline(always)]
    pub fn phong_block(&self, triangles: &SetupList, block: &Block) -> TermsLanes<f32x8> {
        let PhongInputs { p, n, material, one_material } = self.phong_inputs(triangles, block);
        let products = one_material.map(|m| self.products.of(m));
        shade_lanes(&material, products, self.lights, self.shading.model, p, n, self.viewer.at(p))
    }

    /// [`ShadeContext::phong_block`] of two blocks at once (`a` in lanes 0
    /// to 7): the same values, lit in one pass of sixteen lanes.
    #[inline(always)]
    pub fn phong_pair(&self, triangles: &SetupList, a: &Block, b: &Block) -> TermsLanes<F32x16> {
        let (a, b) = (self.phong_inputs(triangles, a), self.phong_inputs(triangles, b));
        let p = V3::from_halves(a.p, b.p);
        let material = MaterialLanes::from_halves(&a.material, &b.material);
        let one_material = a.one_material.filter(|&m| b.one_material == Some(m));
        let products = one_material.map(|m| self.products.of(m));
        shade_lanes(
            &material,
            products,
            self.lights,
            self.shading.model,
            p,
            V3::from_halves(a.n, b.n),
            self.viewer.at(p),
        )
    }

    /// What the equation needs at the lanes of `block`, interpolated.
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
            // Unnormalized, as the scalar path has it before lighting.
            let mut normal = blend(c.normal, w);
            if c.flip != 1.0 {
                normal = normal.scale(f32x8::splat(c.flip));
            }
            if k == 0 {
                // Every lane, no select: later triangles overwrite
                // theirs, and the rest are empty.
                (p, n) = (blend(c.position, w), normal);
            } else {
                p = V3::select(lanes, blend(c.position, w), p);
                n = V3::select(lanes, normal, n);
            }
            if !world.colors.is_empty() {
                for k in 0..4 {
                    let [c0, c1, c2] = c.vertex_color.map(|v| f32x8::splat(v[k]));
                    vertex_color[k] =
                        lanes.blend(Lanes::mul_add(c2, w[2], Lanes::mul_add(c1, w[1], c0 * w[0])), vertex_color[k]);
                }
            }
            mixed |= first_material.is_some_and(|m| m != c.material);
            first_material.get_or_insert(c.material);
        }
        let covered = block.covered();
        // Where the vertex normals cancel, the face normal stands in (rare:
        // found once per block, then lane by lane).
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
        let one_material = (world.colors.is_empty() && !mixed).then_some(first);
        let material = if one_material.is_some() {
            MaterialLanes::splat(&world.materials[first as usize])
        } else {
            let colors = vertex_color.map(|c| c.to_array());
            MaterialLanes::gather(&std::array::from_fn(|i| {
                let id = block.ids[i];
                if id == NO_TRIANGLE {
                    return world.materials[first as usize];
                }
                let m = world.materials[world.triangle_material[triangles.get(id).triangle as usize] as usize];
                if world.colors.is_empty() {
                    m
                } else {
                    with_color(m, Vec4::new(colors[0][i], colors[1][i], colors[2][i], colors[3][i]))
                }
            }))
        };
        PhongInputs { p, n: n.normalize_or_zero(), material, one_material }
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

    /// Normal, depth and object of a visible sample, for the AOVs.
    #[inline]
    pub fn surface(&self, t: &SetupTriangle, sx: i32, sy: i32) -> SurfaceSample {
        let world = self.world;
        let tri = t.triangle as usize;
        let idx = world.triangles[tri].map(|i| i as usize);
        let w = t.original_weights(sx, sy);
        let p = blend3(idx.map(|i| world.positions[i]), w);
        SurfaceSample {
            normal: self.normal_at(t, idx, w),
            depth: self.depth_row.dot(p.extend(1.0)),
            object: world.triangle_object[tri],
        }
    }

    /// The opacity of the material of triangle `t`.
    #[inline(always)]
    pub fn opacity(&self, t: &SetupTriangle) -> f32 {
        self.world.materials[self.world.triangle_material[t.triangle as usize] as usize].opacity
    }
}
