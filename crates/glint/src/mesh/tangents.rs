//! Per-vertex tangent frames for normal maps, where a file gives none.
//!
//! glTF requires MikkTSpace's tangents where `TANGENT` is absent. This is
//! MikkTSpace's per-vertex accumulation (Mikkelsen 2008, as the reference
//! `mikktspace.c` does it), written here:
//!
//! - per triangle corner, the triangle's `dp/ds` and `dp/dt` (from its
//!   texture coordinates, oriented by the sign of its texture-space area)
//!   projected onto the plane of the corner's vertex normal and normalized;
//! - summed per vertex, weighted by the corner's angle (the angle between
//!   its two edges projected onto that plane);
//! - the sum projected onto the plane again and normalized: the tangent;
//!   the sign `w` is that of `(N x T) . sum(dp/dt)`, so `B = w N x T`
//!   points along `dp/dt` (glTF's `TANGENT` convention).
//!
//! Where it departs from the reference: a vertex is never split. The
//! reference splits a vertex whose triangles disagree in handedness
//! (mirrored texture coordinates) or whose tangents diverge by more than
//! its angular thresholds, giving each group its own tangent; here such a
//! vertex gets one tangent, the weighted sum of all. glint's mesh readers
//! already split vertices at texture seams (OBJ keys vertices on `(v, vt,
//! vn)`, glTF vertices carry their own coordinates), so the two agree on
//! meshes whose texture layout is not mirrored across a shared vertex.
//! Degenerate triangles (zero texture-space area) add nothing; a vertex
//! that receives nothing gets a tangent perpendicular to its normal from
//! the normal alone, `w = 1`.

use glam::{Vec2, Vec3, Vec4};

/// The tangent `(x, y, z, w)` of every vertex: `xyz` unit and orthogonal
/// to the vertex normal, along `dp/ds`; `w` = ±1 the bitangent's sign.
/// `texcoords` and `normals` have one entry per position.
pub fn generate(positions: &[Vec3], normals: &[Vec3], texcoords: &[Vec2], triangles: &[[u32; 3]]) -> Vec<Vec4> {
    let mut t_sum = vec![Vec3::ZERO; positions.len()];
    let mut b_sum = vec![Vec3::ZERO; positions.len()];
    let project = |v: Vec3, n: Vec3| (v - n * n.dot(v)).normalize_or_zero();
    for tri in triangles {
        let i = tri.map(|i| i as usize);
        let p = i.map(|i| positions[i]);
        let uv = i.map(|i| texcoords[i]);
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let area = d1.x * d2.y - d2.x * d1.y;
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let orient = area.signum();
        let s_dir = (e1 * d2.y - e2 * d1.y) * orient;
        let t_dir = (e2 * d1.x - e1 * d2.x) * orient;
        for corner in 0..3 {
            let v = i[corner];
            let n = normals[v];
            let a = project(p[(corner + 1) % 3] - p[corner], n);
            let b = project(p[(corner + 2) % 3] - p[corner], n);
            let angle = a.dot(b).clamp(-1.0, 1.0).acos();
            t_sum[v] += project(s_dir, n) * angle;
            b_sum[v] += project(t_dir, n) * angle;
        }
    }
    normals
        .iter()
        .zip(t_sum.iter().zip(&b_sum))
        .map(|(&n, (&t, &b))| {
            let t = (t - n * n.dot(t)).normalize_or_zero();
            let t = if t == Vec3::ZERO { n.any_orthonormal_vector() } else { t };
            let w = if n.cross(t).dot(b) < 0.0 { -1.0 } else { 1.0 };
            t.extend(w)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_laid_out_along_its_axes_has_tangent_x_and_sign_plus_one() {
        // s along +x, t along +y, normal +z: T = +x, N x T = +y = dp/dt, w = 1.
        let p =
            [Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        let uv = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
        let t = generate(&p, &[Vec3::Z; 4], &uv, &[[0, 1, 2], [0, 2, 3]]);
        for t in &t {
            assert!((*t - Vec4::new(1.0, 0.0, 0.0, 1.0)).length() < 1e-6, "{t}");
        }
        // Mirrored in s: T = -x (dp/ds), and B = w N x T = w (-y) must be +y.
        let mirrored = uv.map(|c| Vec2::new(1.0 - c.x, c.y));
        for t in generate(&p, &[Vec3::Z; 4], &mirrored, &[[0, 1, 2], [0, 2, 3]]) {
            assert!((t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).length() < 1e-6, "{t}");
        }
    }

    #[test]
    fn tangents_are_orthogonal_to_tilted_normals_and_degenerate_texcoords_fall_back() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let n = Vec3::new(0.3, 0.0, 1.0).normalize();
        let uv = [Vec2::ZERO, Vec2::X, Vec2::Y];
        let t = generate(&p, &[n; 3], &uv, &[[0, 1, 2]]);
        // By hand: dp/ds = +x, projected off n and normalized.
        let want = (Vec3::X - n * n.x).normalize();
        assert!((t[0].truncate() - want).length() < 1e-6 && t[0].w == 1.0);
        let flat = generate(&p, &[Vec3::Z; 3], &[Vec2::ZERO; 3], &[[0, 1, 2]]);
        assert!(flat.iter().all(|t| t.truncate().dot(Vec3::Z).abs() < 1e-6 && t.truncate().length() > 0.99));
    }
}
