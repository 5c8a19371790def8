//! Per-vertex normals from triangle geometry.
//!
//! Design rule: generated normals are a pure function of positions and
//! triangles, always unit length and always deterministic, even for
//! degenerate input (zero-area triangles, unused vertices, out-of-range
//! indices). A mesh with a missing or NaN normal would poison every fragment
//! it touches, so the fallbacks are part of the contract, not an afterthought.

use glam::Vec3;

/// How the faces around a vertex are weighted when their normals are summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalWeighting {
    /// Area-weighted: the sum of the unnormalized face cross products
    /// `(b - a) x (c - a)`, whose length is twice the triangle's area. Large
    /// faces dominate; cheap, and the classic choice.
    Area,
    /// Angle-weighted (Thürmer and Wüthrich, 1998): each face's unit normal
    /// times the angle of the face at that vertex. Independent of how a
    /// surface is split into triangles, so long thin triangles do not tilt
    /// the result; the default for meshes loaded without normals.
    #[default]
    Angle,
}

/// The unit normal of the triangle `a b c`, counter-clockwise seen from the
/// front (right-hand rule); `Vec3::ZERO` when the triangle is degenerate
/// (zero area, or a non-finite coordinate).
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// One unit normal per position: the weighted sum of the normals of the
/// triangles that use it, normalized.
///
/// Fallbacks, so that every entry is a unit vector:
/// - a vertex whose sum vanishes (used only by degenerate triangles, or by
///   faces whose normals cancel) takes the normal of the first vertex that
///   shares a triangle with it and has a normal of its own (triangles in
///   order, then corners in order);
/// - a vertex with no such neighbour, or used by no triangle at all, gets +Y.
///
/// Triangles with an index out of range are skipped ([`super::Mesh::validate`]
/// reports them).
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]], weighting: NormalWeighting) -> Vec<Vec3> {
    let count = positions.len();
    let in_range = |t: &[u32; 3]| t.iter().all(|&i| (i as usize) < count);
    let mut sums = vec![Vec3::ZERO; count];

    for tri in triangles.iter().filter(|t| in_range(t)) {
        let p = tri.map(|i| positions[i as usize]);
        match weighting {
            NormalWeighting::Area => {
                let cross = (p[1] - p[0]).cross(p[2] - p[0]);
                if cross.is_finite() {
                    for &i in tri {
                        sums[i as usize] += cross;
                    }
                }
            }
            NormalWeighting::Angle => {
                let unit = face_normal(p[0], p[1], p[2]);
                if unit == Vec3::ZERO {
                    continue;
                }
                for corner in 0..3 {
                    let here = p[corner];
                    let angle = corner_angle(p[(corner + 1) % 3] - here, p[(corner + 2) % 3] - here);
                    sums[tri[corner] as usize] += unit * angle;
                }
            }
        }
    }

    let own: Vec<Vec3> = sums.iter().map(|s| s.normalize_or_zero()).collect();
    let mut normals = own.clone();
    for (vertex, normal) in normals.iter_mut().enumerate() {
        if *normal == Vec3::ZERO {
            *normal = neighbour_normal(vertex as u32, triangles, &own, count).unwrap_or(Vec3::Y);
        }
    }
    normals
}

/// The angle between two edge vectors leaving a corner, in radians, robust
/// for angles near 0 and pi (`atan2` of sine and cosine terms rather than
/// `acos` of a normalized dot product).
fn corner_angle(e1: Vec3, e2: Vec3) -> f32 {
    e1.cross(e2).length().atan2(e1.dot(e2))
}

/// The first non-zero normal among the other corners of the triangles that
/// use `vertex`.
fn neighbour_normal(vertex: u32, triangles: &[[u32; 3]], own: &[Vec3], count: usize) -> Option<Vec3> {
    triangles
        .iter()
        .filter(|t| t.contains(&vertex) && t.iter().all(|&i| (i as usize) < count))
        .flat_map(|t| t.iter())
        .map(|&i| own[i as usize])
        .find(|n| *n != Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_close(actual: Vec3, expected: [f64; 3]) {
        let e = Vec3::new(expected[0] as f32, expected[1] as f32, expected[2] as f32);
        assert!((actual - e).length() < 1e-6, "got {actual}, expected {e}");
    }

    /// `v / |v|` in f64, independently of glam.
    fn unit(v: [f64; 3]) -> [f64; 3] {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / len, v[1] / len, v[2] / len]
    }

    #[test]
    fn face_normal_follows_the_right_hand_rule() {
        assert_eq!(face_normal(Vec3::ZERO, Vec3::X, Vec3::Y), Vec3::Z);
        assert_eq!(face_normal(Vec3::ZERO, Vec3::Y, Vec3::X), -Vec3::Z);
        // Scale does not matter: the result is unit length.
        assert_eq!(face_normal(Vec3::ZERO, Vec3::new(0.0, 5.0, 0.0), Vec3::new(0.0, 0.0, 0.25)), Vec3::X);
    }

    #[test]
    fn face_normal_of_degenerate_triangles_is_zero() {
        // Collinear points, a repeated point, and a NaN coordinate.
        assert_eq!(face_normal(Vec3::ZERO, Vec3::X, Vec3::X * 2.0), Vec3::ZERO);
        assert_eq!(face_normal(Vec3::Y, Vec3::Y, Vec3::Z), Vec3::ZERO);
        assert_eq!(face_normal(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y), Vec3::ZERO);
    }

    #[test]
    fn single_right_triangle_has_its_face_normal_everywhere() {
        let positions = [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0)];
        for weighting in [NormalWeighting::Area, NormalWeighting::Angle] {
            let normals = vertex_normals(&positions, &[[0, 1, 2]], weighting);
            assert_eq!(normals, vec![Vec3::Z; 3], "{weighting:?}");
        }
    }

    /// Two triangles folded 90 degrees along the x axis: T1 = (O, X, Y) lies in
    /// the z = 0 plane with normal +Z and area 1/2; T2 = (X, O, P), P = (0, 0, -2),
    /// lies in the y = 0 plane with normal -Y and area 1. Both have a right
    /// angle at O, so the weightings disagree there.
    fn folded_pair() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.0, 0.0, -2.0)];
        (positions, vec![[0, 1, 2], [1, 0, 3]])
    }

    #[test]
    fn area_weighting_of_the_folded_pair() {
        let (positions, triangles) = folded_pair();
        let n = vertex_normals(&positions, &triangles, NormalWeighting::Area);
        // Cross products: T1 -> (0, 0, 1) (twice its area 1/2), T2 -> (0, -2, 0).
        assert_close(n[0], unit([0.0, -2.0, 1.0]));
        assert_close(n[1], unit([0.0, -2.0, 1.0]));
        assert_close(n[2], [0.0, 0.0, 1.0]);
        assert_close(n[3], [0.0, -1.0, 0.0]);
    }

    #[test]
    fn angle_weighting_of_the_folded_pair() {
        let (positions, triangles) = folded_pair();
        let n = vertex_normals(&positions, &triangles, NormalWeighting::Angle);
        let quarter = std::f64::consts::FRAC_PI_4;
        // At O both corners are right angles: equal weights.
        assert_close(n[0], unit([0.0, -1.0, 1.0]));
        // At X: T1's corner is 45 degrees, T2's corner between (-1, 0, 0) and
        // (-1, 0, -2) is atan(2).
        assert_close(n[1], unit([0.0, -(2.0f64).atan(), quarter]));
        assert_close(n[2], [0.0, 0.0, 1.0]);
        assert_close(n[3], [0.0, -1.0, 0.0]);
    }

    #[test]
    fn angle_weighting_ignores_how_a_face_is_split() {
        // A unit square in z = 0 split into three triangles fanned from corner 0,
        // plus a unit square in x = 0 folded down from the edge 0-4, split into
        // two. At corner 0 each square contributes a right angle in total, so
        // the normal is the bisector however the squares are split.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        ];
        let triangles = vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 6], [0, 6, 5]];
        let n = vertex_normals(&positions, &triangles, NormalWeighting::Angle);
        assert_close(n[0], unit([-1.0, 0.0, 1.0]));
    }

    #[test]
    fn degenerate_only_vertices_borrow_a_neighbours_normal() {
        // Vertex 3 is used only by a zero-area triangle (3 lies on the segment 0-1).
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.5, 0.0, 0.0)];
        let triangles = vec![[0, 1, 2], [0, 3, 1]];
        for weighting in [NormalWeighting::Area, NormalWeighting::Angle] {
            let n = vertex_normals(&positions, &triangles, weighting);
            assert_eq!(n[3], Vec3::Z, "{weighting:?}");
        }
    }

    #[test]
    fn unused_and_isolated_vertices_get_plus_y() {
        // Vertex 3 is unused; vertices 4..6 form only a degenerate triangle.
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::ONE, Vec3::ZERO, Vec3::ZERO, Vec3::X];
        let n = vertex_normals(&positions, &[[0, 1, 2], [4, 5, 6]], NormalWeighting::Angle);
        assert_eq!(n[0], -Vec3::Y);
        assert_eq!(&n[3..], &[Vec3::Y; 4]);
    }

    #[test]
    fn out_of_range_triangles_are_skipped() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let n = vertex_normals(&positions, &[[0, 1, 2], [0, 2, 7]], NormalWeighting::Area);
        assert_eq!(n, vec![Vec3::Z; 3]);
    }
}
