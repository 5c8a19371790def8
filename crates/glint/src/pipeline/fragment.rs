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

use super::raster::SetupTriangle;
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

/// Visible samples waiting to be lit, as a structure of arrays.
#[derive(Debug, Default)]
pub struct PhongQueue {
    /// Index of the sample in the tile.
    pub slot: Vec<u32>,
    /// World positions.
    pub position: [Vec<f32>; 3],
    /// Interpolated shading normals, not yet normalized.
    pub normal: [Vec<f32>; 3],
    /// World material index.
    pub material: Vec<u32>,
    /// Interpolated vertex colour (`w > 0`: colour material applies).
    pub color: Vec<Vec4>,
}

impl PhongQueue {
    /// An empty queue with room for `capacity` samples.
    pub fn with_capacity(capacity: usize) -> PhongQueue {
        let v = || Vec::with_capacity(capacity);
        PhongQueue {
            slot: Vec::with_capacity(capacity),
            position: [v(), v(), v()],
            normal: [v(), v(), v()],
            material: Vec::with_capacity(capacity),
            color: Vec::with_capacity(capacity),
        }
    }

    /// Forget every queued sample, keeping the memory.
    pub fn clear(&mut self) {
        self.slot.clear();
        self.position.iter_mut().for_each(Vec::clear);
        self.normal.iter_mut().for_each(Vec::clear);
        self.material.clear();
        self.color.clear();
    }

    /// Number of queued samples.
    pub fn len(&self) -> usize {
        self.slot.len()
    }

    /// Whether the queue is empty.
    pub fn is_empty(&self) -> bool {
        self.slot.is_empty()
    }
}

/// Lane `i` of eight gathered from `v[start..]`, repeating the last element
/// past the end (those lanes are computed and discarded).
#[inline(always)]
fn gather(v: &[f32], start: usize) -> f32x8 {
    let last = v.len() - 1;
    f32x8::from(std::array::from_fn::<f32, 8, _>(|i| v[(start + i).min(last)]))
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

    /// Queue sample `slot` at `(sx, sy)` of triangle `t` for Phong lighting.
    #[inline]
    pub fn queue_phong(&self, queue: &mut PhongQueue, slot: u32, t: &SetupTriangle, sx: i32, sy: i32) {
        let world = self.world;
        let tri = t.triangle as usize;
        let idx = world.triangles[tri].map(|i| i as usize);
        let w = t.original_weights(sx, sy);
        let p = blend3(idx.map(|i| world.positions[i]), w);
        // Unnormalized: `light_queue` normalizes eight at a time. Where the
        // vertex normals cancel, the face normal stands in.
        let mut n = blend3(idx.map(|i| world.normals[i]), w);
        if n.length_squared() == 0.0 {
            n = world.face_normal(tri);
        }
        if self.flipped(t) {
            n = -n;
        }
        queue.slot.push(slot);
        for k in 0..3 {
            queue.position[k].push(p[k]);
            queue.normal[k].push(n[k]);
        }
        queue.material.push(world.triangle_material[tri]);
        if !world.colors.is_empty() {
            let c = idx.map(|i| world.colors[i]);
            queue.color.push(c[0] * w.x + c[1] * w.y + c[2] * w.z);
        }
    }

    /// Light every queued sample, eight at a time; `out(slot, colour, terms)`
    /// receives each clamped colour and its terms.
    pub fn light_queue(&self, queue: &PhongQueue, mut out: impl FnMut(u32, Vec3, &Terms)) {
        let n = queue.len();
        let mut start = 0;
        while start < n {
            let lanes = (n - start).min(8);
            let p = V3 {
                x: gather(&queue.position[0], start),
                y: gather(&queue.position[1], start),
                z: gather(&queue.position[2], start),
            };
            let normal = V3 {
                x: gather(&queue.normal[0], start),
                y: gather(&queue.normal[1], start),
                z: gather(&queue.normal[2], start),
            }
            .normalize_or_zero();
            let v = self.viewer.at(p);
            let material = self.material_lanes(queue, start, lanes);
            let terms = shade_lanes(&material, self.lights, self.shading.model, p, normal, v);
            let lane_terms = terms.unpack();
            for (i, t) in lane_terms.iter().enumerate().take(lanes) {
                out(queue.slot[start + i], t.total().clamp(Vec3::ZERO, Vec3::ONE), t);
            }
            start += 8;
        }
    }

    /// The materials of lanes `start..start + lanes` (the last repeated past
    /// the end), vertex colours applied.
    #[inline(always)]
    fn material_lanes(&self, queue: &PhongQueue, start: usize, lanes: usize) -> MaterialLanes<f32x8> {
        let world = self.world;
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
                let idx = self.world.triangles[tri].map(|i| i as usize);
                let w = t.original_weights(sx, sy);
                let color = blend3(idx.map(|i| side.color[i]), w);
                (color, if self.keep_terms { blend_terms(side, idx, w) } else { Terms::default() })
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
