//! What lighting sees of a surface, and the one way it is interpolated.
//!
//! Design rule: every path that lights something (vertices and faces for
//! Gouraud and flat shading, blocks of samples for Phong, single samples
//! for the AOVs) describes it as a [`Surface`] and lights it through
//! [`super::light`]; every path that interpolates a triangle's corners
//! does it through [`SurfaceCorners::interpolate`], for one lane or eight.
//! Which path a sample takes can then never change its value, and a new
//! per-vertex attribute (texture coordinates, a tangent) is one new field
//! of [`SurfaceCorners`] and of [`Surface`], interpolated here.

use glam::{Vec3, Vec4};

use crate::wide::{Lanes, V3};

use super::products::MaterialLanes;

/// A surface at some lanes: where it is, which way it faces, and what it
/// is made of there (the material's coefficients after vertex colours,
/// borrowed: the lanes of a material are more registers than a CPU has,
/// and a copy of them into each surface was a copy through the stack per
/// block, measured in the Phong loop).
#[derive(Debug, Clone, Copy)]
pub struct Surface<'a, T> {
    /// World position.
    pub position: V3<T>,
    /// Unit shading normal (two-sided lighting has already flipped it).
    pub normal: V3<T>,
    /// The material's coefficients at the lanes.
    pub material: &'a MaterialLanes<T>,
    /// The tangent the anisotropic models project onto the surface, per
    /// lane ([`crate::pipeline::vertex::WorldGeometry::tangents`]), or `None`:
    /// each lane's material row's object tangent ([`super::PackedParams`]).
    pub tangent: Option<V3<T>>,
}

/// How the viewer direction `V` is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viewer {
    /// `V = normalize(eye - P)`.
    Local(Vec3),
    /// The same `V` everywhere: eye-space +z in world space.
    Infinite(Vec3),
}

impl Viewer {
    /// `V` at world points `p`, for any number of lanes.
    #[inline(always)]
    pub fn at<T: Lanes>(&self, p: V3<T>) -> V3<T> {
        match *self {
            Viewer::Local(eye) => (V3::splat(eye) - p).normalize_or_zero(),
            Viewer::Infinite(v) => V3::splat(v),
        }
    }
}

/// What interpolation needs of one triangle's corners, fetched once per
/// triangle and block it shows in.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceCorners {
    /// World positions.
    pub position: [Vec3; 3],
    /// Unit vertex normals, before the two-sided flip.
    pub normal: [Vec3; 3],
    /// -1 for a back face lit two-sided, else 1.
    pub flip: f32,
    /// Vertex colours, when the scene has them (`w = 0` where an object has
    /// none).
    pub vertex_color: [Vec4; 3],
    /// Normal-map tangent frames (`xyz` the tangent, `w` the bitangent
    /// sign; [`crate::pipeline::vertex::WorldGeometry::frame_tangents`]),
    /// when the scene has normal maps; zero otherwise. Not flipped.
    pub tangent: [Vec4; 3],
}

/// The values at the corners blended by weights `w`, any number of lanes
/// (fused: `v0 w0 + v1 w1 + v2 w2` rounded twice, not five times).
#[inline(always)]
pub fn blend<T: Lanes>(values: [Vec3; 3], [w0, w1, w2]: [T; 3]) -> V3<T> {
    let channel =
        |k: usize| T::splat(values[2][k]).mul_add(w2, T::splat(values[1][k]).mul_add(w1, T::splat(values[0][k]) * w0));
    V3 { x: channel(0), y: channel(1), z: channel(2) }
}

impl SurfaceCorners {
    /// Position and normal at the corners' weights `w` (perspective-correct
    /// weights of the original triangle): the normal flipped but not yet
    /// normalized (see [`finish_normal`]).
    #[inline(always)]
    pub fn interpolate<T: Lanes>(&self, w: [T; 3]) -> (V3<T>, V3<T>) {
        let mut normal = blend(self.normal, w);
        if self.flip != 1.0 {
            normal = normal.scale(T::splat(self.flip));
        }
        (blend(self.position, w), normal)
    }

    /// The vertex colour (RGBA, `w` > 0 where there is one) at weights `w`.
    #[inline(always)]
    pub fn color<T: Lanes>(&self, w: [T; 3]) -> [T; 4] {
        let v = &self.vertex_color;
        let channel = crate::wide::isa::kernel(
            #[inline(always)]
            |k: usize| {
                let [c0, c1, c2] = [T::splat(v[0][k]), T::splat(v[1][k]), T::splat(v[2][k])];
                c2.mul_add(w[2], c1.mul_add(w[1], c0 * w[0]))
            },
        );
        [channel(0), channel(1), channel(2), channel(3)]
    }
}

impl SurfaceCorners {
    /// The normal-map tangent at weights `w` (unnormalized, flipped with
    /// the normal) and the bitangent sign (corner 0's, flipped too: a back
    /// face lit two-sided turns the whole frame, as glTF's reference viewer
    /// does, so its mapped normal is the front's negated).
    #[inline(always)]
    pub fn tangent<T: Lanes>(&self, w: [T; 3]) -> (V3<T>, T) {
        let t = blend(self.tangent.map(|t| t.truncate()), w);
        // No frame (w = 0: no texture coordinates) is a right-handed one.
        let sign = if self.tangent[0].w < 0.0 { -1.0 } else { 1.0 };
        (t.scale(T::splat(self.flip)), T::splat(sign * self.flip))
    }
}

/// A tangent-space normal map's texel `rgb` (linear, in [0, 1]) applied to
/// unit normal `n` with tangent `t` (any length, projected off `n` and
/// normalized; a frame from `n` alone where it is along `n`) and bitangent
/// sign `sign`: glTF's `normalize((2 rgb - 1) * (scale, scale, 1))` in the
/// frame `(T, B = sign N x T, N)`, normalized. The one rule, for the
/// shading lanes and the normal AOV.
#[inline(always)]
pub fn normal_mapped<T: Lanes>(n: V3<T>, t: V3<T>, sign: T, rgb: [T; 3], scale: T) -> V3<T> {
    let (one, two) = (T::splat(1.0), T::splat(2.0));
    let (t, b) = super::brdf::tangent_frame(n, t);
    let b = b.scale(sign);
    let x = (rgb[0] * two - one) * scale;
    let y = (rgb[1] * two - one) * scale;
    let z = rgb[2] * two - one;
    // The frame is orthonormal, so normalizing the combination once is
    // normalizing (x, y, z) first.
    (t.scale(x) + b.scale(y) + n.scale(z)).normalize_or_zero()
}

/// The unit normal from an interpolated one: normalized, or `face` (the
/// flipped face normal, asked for only where needed) where the vertex
/// normals cancel.
#[inline(always)]
pub fn finish_normal(n: V3<f32>, face: impl FnOnce() -> Vec3) -> Vec3 {
    let n = if n.dot(n) == 0.0 { V3::from_vec3(face()) } else { n };
    n.normalize_or_zero().to_vec3()
}
