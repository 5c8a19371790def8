//! Per-vertex normals from triangle geometry.
//!
//! Design rule: generated normals are a pure function of positions and
//! triangles, always unit length and always deterministic, even for
//! degenerate input (zero-area triangles, unused vertices, out-of-range
//! indices). A mesh with a missing or NaN normal would poison every fragment
//! it touches, so the fallbacks are part of the contract, not an afterthought.

use std::collections::HashMap;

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
    if !own.contains(&Vec3::ZERO) {
        return own;
    }
    // The fallbacks in one pass over the triangles (in order): a vertex
    // without a normal of its own takes the first own normal among the
    // corners (in order) of the first triangle using it that has one.
    let mut normals = own.clone();
    let mut settled: Vec<bool> = own.iter().map(|n| *n != Vec3::ZERO).collect();
    for tri in triangles.iter().filter(|t| in_range(t)) {
        if tri.iter().all(|&i| settled[i as usize]) {
            continue;
        }
        let Some(neighbour) = tri.iter().map(|&i| own[i as usize]).find(|n| *n != Vec3::ZERO) else { continue };
        for &i in tri {
            if !settled[i as usize] {
                normals[i as usize] = neighbour;
                settled[i as usize] = true;
            }
        }
    }
    for (normal, settled) in normals.iter_mut().zip(settled) {
        if !settled {
            *normal = Vec3::Y;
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

/// The mesh with vertices welded by position and smooth, angle-weighted
/// normals, keeping creases: each triangle corner gets the angle-weighted
/// sum of the unit normals of the triangles around its position whose
/// normals are within `crease_degrees` of its own triangle's normal (180 or
/// more: every triangle around it, fully smooth; 0: only triangles parallel
/// to its own, flat). Corners that end up with equal position, normal and
/// colour share one vertex. For STL files, whose triangles share no
/// vertices, this turns flat shading into smooth shading with sharp edges
/// kept (the scene's `smooth`, Python's `Mesh.load(path, smooth=...)`).
///
/// Triangle order, materials and colours are kept. A degenerate triangle
/// (zero area) takes the fully smooth normal of each of its corners; a
/// corner whose sum vanishes keeps the normal it had.
pub fn smooth_normals(mesh: &super::Mesh, crease_degrees: f32) -> super::Mesh {
    // Bits as hash keys; adding +0.0 turns -0.0 into 0.0, so they weld.
    let key = |v: Vec3| (v + Vec3::ZERO).to_array().map(f32::to_bits);
    // Weld: one id per distinct position.
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    let mut welded: Vec<Vec3> = Vec::new();
    let vertex_id: Vec<u32> = mesh
        .positions
        .iter()
        .map(|&p| {
            *ids.entry(key(p)).or_insert_with(|| {
                welded.push(p);
                welded.len() as u32 - 1
            })
        })
        .collect();
    drop(ids);
    let corners: Vec<[u32; 3]> = mesh.triangles.iter().map(|t| t.map(|i| vertex_id[i as usize])).collect();
    let unit: Vec<Vec3> = corners
        .iter()
        .map(|t| face_normal(welded[t[0] as usize], welded[t[1] as usize], welded[t[2] as usize]))
        .collect();
    let angle = |t: usize, c: usize| {
        let p = corners[t].map(|i| welded[i as usize]);
        corner_angle(p[(c + 1) % 3] - p[c], p[(c + 2) % 3] - p[c])
    };
    // The triangles around each welded position (compressed rows).
    let mut start = vec![0u32; welded.len() + 1];
    for t in &corners {
        for &i in t {
            start[i as usize + 1] += 1;
        }
    }
    for i in 0..welded.len() {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut around = vec![(0u32, 0u8); 3 * corners.len()];
    for (t, tri) in corners.iter().enumerate() {
        for (c, &i) in tri.iter().enumerate() {
            around[fill[i as usize] as usize] = (t as u32, c as u8);
            fill[i as usize] += 1;
        }
    }
    drop(fill);
    let cos_limit = if crease_degrees >= 180.0 { -2.0 } else { crease_degrees.max(0.0).to_radians().cos() - 1e-6 };

    let mut out = super::Mesh {
        triangle_materials: mesh.triangle_materials.clone(),
        materials: mesh.materials.clone(),
        triangles: Vec::with_capacity(corners.len()),
        ..super::Mesh::default()
    };
    let has_colours = !mesh.colors.is_empty();
    let mut shared: HashMap<(u32, [u32; 3], [u32; 3]), u32> = HashMap::with_capacity(welded.len());
    for (t, tri) in corners.iter().enumerate() {
        let own = unit[t];
        let mut new = [0u32; 3];
        for (c, &id) in tri.iter().enumerate() {
            let mut sum = Vec3::ZERO;
            for &(f, fc) in &around[start[id as usize] as usize..start[id as usize + 1] as usize] {
                let n = unit[f as usize];
                if n != Vec3::ZERO && (own == Vec3::ZERO || n.dot(own) >= cos_limit) {
                    sum += n * angle(f as usize, fc as usize);
                }
            }
            let original = mesh.triangles[t][c] as usize;
            let normal = match sum.normalize_or_zero() {
                n if n != Vec3::ZERO => n,
                _ => mesh.normals[original],
            };
            let colour = if has_colours { mesh.colors[original] } else { Vec3::ZERO };
            new[c] = *shared.entry((id, key(normal), key(colour))).or_insert_with(|| {
                out.positions.push(welded[id as usize]);
                out.normals.push(normal);
                if has_colours {
                    out.colors.push(colour);
                }
                out.positions.len() as u32 - 1
            });
        }
        out.triangles.push(new);
    }
    out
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

    /// A unit cube as an STL would have it: 12 triangles, 36 corners of
    /// their own, flat normals.
    fn flat_cube() -> super::super::Mesh {
        let mut m = super::super::Mesh::default();
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let mut n = Vec3::ZERO;
                n[axis] = sign;
                let (u, v) = (n.any_orthonormal_vector(), n.cross(n.any_orthonormal_vector()));
                let quad = [n - u - v, n + u - v, n + u + v, n - u + v].map(|p| p * 0.5);
                for tri in [[0, 1, 2], [0, 2, 3]] {
                    let first = m.positions.len() as u32;
                    for k in tri {
                        m.positions.push(quad[k]);
                        m.normals.push(n);
                    }
                    m.triangles.push([first, first + 1, first + 2]);
                }
            }
        }
        m
    }

    #[test]
    fn smoothing_a_cube_welds_its_corners() {
        let cube = flat_cube();
        for t in &cube.triangles {
            let p = t.map(|i| cube.positions[i as usize]);
            assert!(face_normal(p[0], p[1], p[2]).dot(cube.normals[t[0] as usize]) > 0.99, "counter-clockwise");
        }
        // Fully smooth: 8 vertices, each normal along its corner's diagonal
        // (three faces, each meeting the corner at a right angle in total).
        let smooth = smooth_normals(&cube, 180.0);
        assert_eq!(smooth.positions.len(), 8);
        assert_eq!(smooth.triangles.len(), 12);
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            assert!((*n - p.normalize()).length() < 1e-6, "{p} {n}");
        }
        // A 30 degree crease keeps the 90 degree edges: 6 faces x 4 corners.
        let creased = smooth_normals(&cube, 30.0);
        assert_eq!(creased.positions.len(), 24);
        for t in &creased.triangles {
            let p = t.map(|i| creased.positions[i as usize]);
            for &i in t {
                assert!((creased.normals[i as usize] - face_normal(p[0], p[1], p[2])).length() < 1e-6);
            }
        }
        // 90 degrees includes the neighbouring faces again (cos 90 = 0 <= dot).
        assert_eq!(smooth_normals(&cube, 90.0).positions.len(), 8);
    }
}
