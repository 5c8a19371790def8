//! Homogeneous clipping of triangles against the view volume.
//!
//! Design rules, and why:
//! - Clipping happens in clip space, before the divide by w, so nothing
//!   behind the eye can wrap around onto the screen; a triangle crossing the
//!   near plane is cut there, not dropped.
//! - x and y are clipped against a guard band [`GUARD_BAND`] times wider than
//!   the viewport rather than against the viewport itself: the rasterizer
//!   ignores what lies off screen anyway, and the guard band keeps the
//!   snapped screen coordinates small enough for exact integer edge
//!   functions, while new vertices (and their rounding) stay off screen.
//! - An edge crossing a plane is always cut by interpolating from its inside
//!   end to its outside end, so two triangles sharing that edge compute the
//!   very same new vertex, bit for bit: no cracks along clipped seams.
//! - A clipped vertex carries its barycentric coordinates with respect to
//!   the original triangle; attributes are looked up from those later, so
//!   the clipper stays small and independent of what is being interpolated.

use crate::wide::isa::{I8Ops, Isa};
use crate::wide::Lanes;
use glam::{Vec3, Vec4};

/// Half-width of the x/y clipping volume in units of w (1 = the viewport).
pub const GUARD_BAND: f32 = 4.0;

/// A polygon vertex: clip-space position and barycentric coordinates with
/// respect to the original triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub clip: Vec4,
    /// Weights of the original triangle's three corners.
    pub bary: Vec3,
}

/// The most vertices a triangle can have after six planes.
pub const MAX_CLIPPED_VERTICES: usize = 9;

/// A convex polygon produced by clipping one triangle.
#[derive(Debug, Clone, Copy)]
pub struct ClippedPolygon {
    /// The vertices; only the first `len` are valid.
    pub vertices: [ClipVertex; MAX_CLIPPED_VERTICES],
    /// Number of valid vertices (0, or 3 and more).
    pub len: usize,
}

/// Signed distances to the six planes; inside where >= 0.
#[inline(always)]
fn plane_distance(v: Vec4, plane: usize) -> f32 {
    let g = GUARD_BAND * v.w;
    match plane {
        0 => v.z + v.w, // near
        1 => v.w - v.z, // far
        2 => v.x + g,
        3 => g - v.x,
        4 => v.y + g,
        _ => g - v.y,
    }
}

/// Bit `i` set when `v` is outside plane `i`.
#[inline(always)]
pub fn outcode(v: Vec4) -> u8 {
    let mut code = 0;
    for plane in 0..6 {
        // NaN counts as outside.
        let d = plane_distance(v, plane);
        if d.is_nan() || d < 0.0 {
            code |= 1 << plane;
        }
    }
    code
}

/// [`outcode`] of eight points given coordinate by coordinate: the same
/// bits, lane by lane.
#[inline(always)]
pub fn outcode_lanes<I: Isa>(x: I::F8, y: I::F8, z: I::F8, w: I::F8) -> I::I8 {
    let g = I::F8::splat(GUARD_BAND) * w;
    let distances = [z + w, w - z, x + g, g - x, y + g, g - y];
    let mut code = I::I8::splat(0);
    for (plane, d) in distances.into_iter().enumerate() {
        // Outside unless d >= 0: NaN counts as outside.
        let inside: I::I8 = bytemuck::cast(d.ge(I::F8::splat(0.0)));
        code |= !inside & I::I8::splat(1 << plane);
    }
    code
}

/// What clipping did to a triangle.
// Returned by value on the stack; boxing the polygon would allocate once per
// clipped triangle.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
pub enum ClipResult {
    /// All three corners inside: draw as is.
    Inside,
    /// Entirely outside one plane (or nothing left after clipping).
    Outside,
    /// Cut: draw this polygon.
    Clipped(ClippedPolygon),
}

/// Clip the triangle with clip-space corners `v`.
pub fn clip_triangle(v: [Vec4; 3]) -> ClipResult {
    let codes = v.map(outcode);
    if codes[0] | codes[1] | codes[2] == 0 {
        return ClipResult::Inside;
    }
    if codes[0] & codes[1] & codes[2] != 0 {
        return ClipResult::Outside;
    }
    let corner = |i: usize, bary: Vec3| ClipVertex { clip: v[i], bary };
    let mut poly = ClippedPolygon { vertices: [corner(0, Vec3::X); MAX_CLIPPED_VERTICES], len: 3 };
    poly.vertices[1] = corner(1, Vec3::Y);
    poly.vertices[2] = corner(2, Vec3::Z);
    let crossed = codes[0] | codes[1] | codes[2];
    let mut scratch = poly;
    for plane in 0..6 {
        if crossed & (1 << plane) == 0 {
            continue;
        }
        clip_against(&poly, &mut scratch, plane);
        std::mem::swap(&mut poly, &mut scratch);
        if poly.len < 3 {
            return ClipResult::Outside;
        }
    }
    ClipResult::Clipped(poly)
}

/// The point where edge `inside -> outside` meets the plane, always
/// interpolated from the inside end (see the module docs).
#[inline(always)]
fn intersect(inside: &ClipVertex, d_in: f32, outside: &ClipVertex, d_out: f32) -> ClipVertex {
    let t = d_in / (d_in - d_out);
    ClipVertex {
        clip: inside.clip + (outside.clip - inside.clip) * t,
        bary: inside.bary + (outside.bary - inside.bary) * t,
    }
}

/// Sutherland-Hodgman against one plane.
fn clip_against(src: &ClippedPolygon, dst: &mut ClippedPolygon, plane: usize) {
    dst.len = 0;
    let n = src.len;
    for i in 0..n {
        let a = &src.vertices[i];
        let b = &src.vertices[(i + 1) % n];
        let da = plane_distance(a.clip, plane);
        let db = plane_distance(b.clip, plane);
        let a_in = da >= 0.0;
        let b_in = db >= 0.0;
        if a_in {
            dst.vertices[dst.len] = *a;
            dst.len += 1;
        }
        if a_in != b_in {
            dst.vertices[dst.len] = if a_in { intersect(a, da, b, db) } else { intersect(b, db, a, da) };
            dst.len += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, w: f32) -> Vec4 {
        Vec4::new(x, y, z, w)
    }

    #[test]
    fn inside_and_outside_are_classified_without_cutting() {
        assert!(matches!(
            clip_triangle([v(0., 0., 0., 1.), v(0.5, 0., 0., 1.), v(0., 0.5, 0., 1.)]),
            ClipResult::Inside
        ));
        // All behind the near plane (z < -w).
        assert!(matches!(
            clip_triangle([v(0., 0., -2., 1.), v(0.5, 0., -3., 1.), v(0., 0.5, -2., 1.)]),
            ClipResult::Outside
        ));
    }

    #[test]
    fn near_plane_cut_keeps_the_front_part_with_exact_barycentrics() {
        // Corner 0 in front (z = 0), corners 1, 2 behind (z = -3w): the near
        // plane z = -w cuts both edges from corner 0 a third of the way.
        let r = clip_triangle([v(0., 0., 0., 1.), v(0.3, 0., -3., 1.), v(0., 0.3, -3., 1.)]);
        let ClipResult::Clipped(p) = r else { panic!("expected a cut") };
        assert_eq!(p.len, 3);
        for vert in &p.vertices[..p.len] {
            assert!(plane_distance(vert.clip, 0) >= -1e-6);
            assert!((vert.bary.x + vert.bary.y + vert.bary.z - 1.0).abs() < 1e-6);
        }
        let cut = p.vertices[1];
        assert!((cut.bary - Vec3::new(2.0 / 3.0, 1.0 / 3.0, 0.0)).length() < 1e-6);
        assert!((cut.clip.z + cut.clip.w).abs() < 1e-6);
    }

    #[test]
    fn shared_edge_is_cut_identically_from_both_sides() {
        let a = v(0.1, 0.2, 0.5, 1.0);
        let b = v(-0.4, 0.9, -2.5, 0.7);
        let c1 = v(0.8, -0.3, 0.2, 1.1);
        let c2 = v(-0.9, -0.1, 0.1, 0.9);
        // Triangle 1 has edge a->b, triangle 2 has b->a.
        let ClipResult::Clipped(p1) = clip_triangle([a, b, c1]) else { panic!() };
        let ClipResult::Clipped(p2) = clip_triangle([b, a, c2]) else { panic!() };
        let near_points = |p: &ClippedPolygon| -> Vec<Vec4> {
            p.vertices[..p.len]
                .iter()
                .map(|v| v.clip)
                .filter(|c| c.z + c.w == 0.0 || (c.z + c.w).abs() < 1e-6)
                .collect()
        };
        let s1 = near_points(&p1);
        let s2 = near_points(&p2);
        // The point on edge ab is the same bit pattern in both.
        assert!(s1.iter().any(|x| s2.iter().any(|y| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits))));
    }
}
