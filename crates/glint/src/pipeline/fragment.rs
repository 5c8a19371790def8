//! The shade stage: for each visible sample, interpolate what the chosen
//! interpolation needs from the original triangle, then evaluate the
//! equation (Phong, eight samples at a time) or look the colour up (Gouraud,
//! flat).
//!
//! Design rule: interpolation is scalar and writes a structure of arrays
//! ([`PhongQueue`]); lighting then runs over that queue in blocks of eight
//! lanes through [`crate::shade::shade_lanes`], whose scalar instance gives
//! the same bits, so the block size never changes a picture.

use glam::{Vec3, Vec4};

use super::raster::{SetupTriangle, WeightPlanes};
use super::vertex::{with_color, LitSide, VertexOutputs, Viewer, WorldGeometry};
use crate::scene::{Interpolation, ShadingSettings};
use crate::shade::{shade_lanes, LightSet, MaterialLanes, Terms};
use crate::wide::{f32x8, V3};

/// Everything shading needs for one view, shared read-only by all tiles.
#[derive(Debug, Clone, Copy)]
pub struct ShadeContext<'a> {
    /// World-space geometry.
    pub world: &'a WorldGeometry,
    /// Clip positions and Gouraud/flat colours.
    pub vertex: &'a VertexOutputs,
    /// The lights.
    pub lights: &'a LightSet,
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

/// The values at the corners of set-up triangle `t`, given the values at
/// the original triangle's corners. A clipped piece's corners are blends of
/// the original corners; the original weights are linear in the piece's,
/// so blending the corner values once gives the same interpolant.
#[inline(always)]
fn piece(t: &SetupTriangle, values: [Vec3; 3]) -> [Vec3; 3] {
    if t.clipped {
        t.bary.map(|b| blend3(values, b))
    } else {
        values
    }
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
        blend3(self.color, self.weights.at(sx, sy))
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
    /// The original triangle, for its face normal where the vertex normals
    /// cancel (rare, so not fetched up front).
    triangle: u32,
    /// Vertex colours, when the scene has them.
    vertex_color: [Vec4; 3],
    material: u32,
}

/// Visible samples waiting to be lit, as a structure of arrays of fixed
/// capacity (one tile's samples); [`PhongQueue::writer`] fills it.
#[derive(Debug, Default)]
pub struct PhongQueue {
    len: usize,
    /// Index of the sample in the tile.
    slot: Vec<u32>,
    /// World positions.
    position: [Vec<f32>; 3],
    /// Interpolated shading normals, not yet normalized.
    normal: [Vec<f32>; 3],
    /// World material index.
    material: Vec<u32>,
    /// Interpolated vertex colour (`w > 0`: colour material applies); empty
    /// when the scene has no vertex colours.
    color: Vec<Vec4>,
}

impl PhongQueue {
    /// An empty queue with room for `capacity` samples, with vertex colours
    /// when `colors`.
    pub fn with_capacity(capacity: usize, colors: bool) -> PhongQueue {
        let v = || vec![0.0; capacity];
        PhongQueue {
            len: 0,
            slot: vec![0; capacity],
            position: [v(), v(), v()],
            normal: [v(), v(), v()],
            material: vec![0; capacity],
            color: if colors { vec![Vec4::ZERO; capacity] } else { Vec::new() },
        }
    }

    /// Empty the queue and return a writer that appends to it. The writer
    /// keeps the arrays and the count in locals, so appending a sample is a
    /// few stores (no capacity checks, no length fields in memory).
    pub fn writer(&mut self) -> QueueWriter<'_> {
        let [px, py, pz] = &mut self.position;
        let [nx, ny, nz] = &mut self.normal;
        QueueWriter {
            count: 0,
            total: &mut self.len,
            slot: &mut self.slot,
            position: [px, py, pz],
            normal: [nx, ny, nz],
            material: &mut self.material,
            color: &mut self.color,
        }
    }

    /// Number of queued samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the queue is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Appends samples to a [`PhongQueue`]; the queue's length is set when the
/// writer is dropped.
#[derive(Debug)]
pub struct QueueWriter<'a> {
    count: usize,
    total: &'a mut usize,
    slot: &'a mut [u32],
    position: [&'a mut [f32]; 3],
    normal: [&'a mut [f32]; 3],
    material: &'a mut [u32],
    color: &'a mut [Vec4],
}

impl QueueWriter<'_> {
    /// Append one sample. At most the queue's capacity samples fit (a tile
    /// queues each of its samples at most once).
    #[inline(always)]
    fn push(&mut self, slot: u32, p: Vec3, n: Vec3, material: u32, color: impl FnOnce() -> Vec4) {
        let i = self.count;
        self.slot[i] = slot;
        for k in 0..3 {
            self.position[k][i] = p[k];
            self.normal[k][i] = n[k];
        }
        self.material[i] = material;
        if !self.color.is_empty() {
            self.color[i] = color();
        }
        self.count = i + 1;
    }
}

impl Drop for QueueWriter<'_> {
    fn drop(&mut self) {
        *self.total = self.count;
    }
}

/// Eight lanes of `v` from `start`; past the end the last element repeats
/// (those lanes are computed and discarded).
#[inline(always)]
fn load8(v: &[f32], start: usize) -> f32x8 {
    match v.get(start..start + 8) {
        Some(lanes) => f32x8::from(<[f32; 8]>::try_from(lanes).unwrap_or([0.0; 8])),
        None => {
            let last = v.len() - 1;
            f32x8::from(std::array::from_fn::<f32, 8, _>(|i| v[(start + i).min(last)]))
        }
    }
}

impl ShadeContext<'_> {
    /// Whether a triangle is lit as a back face (two-sided lighting).
    #[inline(always)]
    fn flipped(&self, t: &SetupTriangle) -> bool {
        self.shading.two_sided && !t.front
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

    /// The lit corner colours of set-up triangle `t`, fetched once for a
    /// run of its samples.
    #[inline(always)]
    pub fn gouraud_corners(&self, t: &SetupTriangle) -> GouraudCorners {
        let side = if self.flipped(t) { &self.vertex.back } else { &self.vertex.front };
        let idx = self.world.triangles[t.triangle as usize].map(|i| i as usize);
        GouraudCorners { weights: t.weight_planes(), color: piece(t, idx.map(|i| side.color[i])) }
    }

    /// What Phong interpolation needs of set-up triangle `t`, fetched once
    /// for a run of its samples.
    #[inline(always)]
    pub fn phong_corners(&self, t: &SetupTriangle) -> PhongCorners {
        let world = self.world;
        let tri = t.triangle as usize;
        let idx = world.triangles[tri].map(|i| i as usize);
        let vertex_color = if world.colors.is_empty() {
            [Vec4::ZERO; 3]
        } else {
            let c = idx.map(|i| world.colors[i]);
            if t.clipped {
                t.bary.map(|b| c[0] * b.x + c[1] * b.y + c[2] * b.z)
            } else {
                c
            }
        };
        PhongCorners {
            weights: t.weight_planes(),
            position: piece(t, idx.map(|i| world.positions[i])),
            normal: piece(t, idx.map(|i| world.normals[i])),
            flip: if self.flipped(t) { -1.0 } else { 1.0 },
            triangle: t.triangle,
            vertex_color,
            material: world.triangle_material[tri],
        }
    }

    /// Queue sample `slot` at `(sx, sy)` of the triangle of `c` for Phong
    /// lighting.
    #[inline(always)]
    pub fn queue_phong(&self, queue: &mut QueueWriter<'_>, slot: u32, c: &PhongCorners, sx: i32, sy: i32) {
        let w = c.weights.at(sx, sy);
        let p = blend3(c.position, w);
        // Unnormalized: `light_queue` normalizes eight at a time. Where the
        // vertex normals cancel, the face normal stands in.
        let n = blend3(c.normal, w);
        let n = if n.length_squared() == 0.0 { self.world.face_normal(c.triangle as usize) } else { n } * c.flip;
        let [c0, c1, c2] = c.vertex_color;
        queue.push(slot, p, n, c.material, || c0 * w.x + c1 * w.y + c2 * w.z);
    }

    /// Light every queued sample, eight at a time, writing each clamped
    /// colour to `color[slot]` and, when given, its terms to `terms[slot]`.
    pub fn light_queue(&self, queue: &PhongQueue, color: &mut [Vec3], mut terms: Option<&mut [Terms]>) {
        let n = queue.len();
        let (zero, one) = (f32x8::splat(0.0), f32x8::splat(1.0));
        let mut start = 0;
        while start < n {
            let lanes = (n - start).min(8);
            let p = V3 {
                x: load8(&queue.position[0][..n], start),
                y: load8(&queue.position[1][..n], start),
                z: load8(&queue.position[2][..n], start),
            };
            let normal = V3 {
                x: load8(&queue.normal[0][..n], start),
                y: load8(&queue.normal[1][..n], start),
                z: load8(&queue.normal[2][..n], start),
            }
            .normalize_or_zero();
            let v = self.viewer.at(p);
            let material = self.material_lanes(queue, start, lanes);
            let t = shade_lanes(&material, self.lights, self.shading.model, p, normal, v);
            // The colour is the terms' sum in the order `Terms::total` adds
            // them, clamped as `Vec3::clamp` does: the same bits as the
            // scalar path.
            let total = t.emission + t.ambient + t.diffuse + t.specular;
            let [r, g, b] = [total.x, total.y, total.z].map(|c| c.max(zero).min(one).to_array());
            let slots = &queue.slot[start..start + lanes];
            for (i, &slot) in slots.iter().enumerate() {
                color[slot as usize] = Vec3::new(r[i], g[i], b[i]);
            }
            if let Some(terms) = terms.as_deref_mut() {
                let lane_terms = t.unpack();
                for (i, &slot) in slots.iter().enumerate() {
                    terms[slot as usize] = lane_terms[i];
                }
            }
            start += 8;
        }
    }

    /// The materials of lanes `start..start + lanes` (the last repeated past
    /// the end), vertex colours applied.
    #[inline(always)]
    fn material_lanes(&self, queue: &PhongQueue, start: usize, lanes: usize) -> MaterialLanes<f32x8> {
        let world = self.world;
        let ids = &queue.material[start..start + lanes];
        // The common case: one material and no vertex colours.
        if queue.color.is_empty() && ids.iter().all(|&m| m == ids[0]) {
            return MaterialLanes::splat(&world.materials[ids[0] as usize]);
        }
        MaterialLanes::gather(&std::array::from_fn(|i| {
            let k = start + i.min(lanes - 1);
            let m = world.materials[queue.material[k] as usize];
            if queue.color.is_empty() {
                m
            } else {
                with_color(m, queue.color[k])
            }
        }))
    }

    /// The colour (clamped) and terms of a Gouraud or flat sample.
    #[inline]
    pub fn interpolated_color(&self, t: &SetupTriangle, sx: i32, sy: i32) -> (Vec3, Terms) {
        let side = if self.flipped(t) { &self.vertex.back } else { &self.vertex.front };
        let tri = t.triangle as usize;
        match self.shading.interpolation {
            Interpolation::Flat => (side.color[tri], if self.keep_terms { side.terms[tri] } else { Terms::default() }),
            _ => {
                // The colour exactly as the run path computes it, so asking
                // for term AOVs does not move it by a rounding.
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
