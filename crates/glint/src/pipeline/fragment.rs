//! The shade stage: for one visible sample, interpolate what the chosen
//! interpolation needs from the original triangle and evaluate (Phong) or
//! look up (Gouraud, flat) the illumination.

use glam::{Vec3, Vec4};

use super::raster::SetupTriangle;
use super::vertex::{with_color, LitSide, VertexOutputs, Viewer, WorldGeometry};
use crate::scene::{Interpolation, ShadingSettings};
use crate::shade::{shade_fragment, LightSet, Terms};

/// What one visible sample contributes to its pixel.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fragment {
    /// The colour, clamped to [0, 1].
    pub color: Vec3,
    /// The unclamped terms (zero unless asked for).
    pub terms: Terms,
    /// The world-space unit shading normal.
    pub normal: Vec3,
    /// Eye-space distance along the view axis.
    pub depth: f32,
    /// Scene object index.
    pub object: u32,
    /// The material's opacity.
    pub opacity: f32,
}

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
    /// Whether to fill [`Fragment::terms`].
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

impl ShadeContext<'_> {
    /// Shade the sample `(sx, sy)` covered by setup triangle `t`.
    #[inline]
    pub fn shade_sample(&self, t: &SetupTriangle, sx: i32, sy: i32) -> Fragment {
        let world = self.world;
        let tri = t.triangle as usize;
        let corners = world.triangles[tri];
        let idx = corners.map(|i| i as usize);
        let w = t.original_weights(sx, sy);
        let position = blend3(idx.map(|i| world.positions[i]), w);
        let material = &world.materials[world.triangle_material[tri] as usize];
        // Two-sided lighting: a back face is lit with the reversed normal.
        let flip = self.shading.two_sided && !t.front;
        let sign = if flip { -1.0 } else { 1.0 };
        let side = if flip { &self.vertex.back } else { &self.vertex.front };
        let (color, terms, normal) = match self.shading.interpolation {
            Interpolation::Phong => {
                let mut n = blend3(idx.map(|i| world.normals[i]), w).normalize_or_zero();
                if n == Vec3::ZERO {
                    n = world.face_normal(tri);
                }
                let n = sign * n;
                let colored;
                let material = if world.colors.is_empty() {
                    material
                } else {
                    let c = idx.map(|i| world.colors[i]);
                    colored = with_color(*material, c[0] * w.x + c[1] * w.y + c[2] * w.z);
                    &colored
                };
                let terms =
                    shade_fragment(material, self.lights, self.shading.model, position, n, self.viewer.at(position));
                (terms.total().clamp(Vec3::ZERO, Vec3::ONE), terms, n)
            }
            Interpolation::Gouraud => {
                let color = blend3(idx.map(|i| side.color[i]), w);
                let terms = if self.keep_terms { blend_terms(side, idx, w) } else { Terms::default() };
                let n = sign * blend3(idx.map(|i| world.normals[i]), w).normalize_or_zero();
                (color, terms, n)
            }
            Interpolation::Flat => {
                let terms = if self.keep_terms { side.terms[tri] } else { Terms::default() };
                (side.color[tri], terms, sign * world.face_normal(tri))
            }
        };
        Fragment {
            color,
            terms,
            normal,
            depth: self.depth_row.dot(position.extend(1.0)),
            object: world.triangle_object[tri],
            opacity: material.opacity,
        }
    }
}
