//! Built-in shapes: sphere (UV and icosahedral), cube, plane, torus, cylinder.
//!
//! Design rule: every shape is centred at the origin, its triangles are
//! counter-clockwise seen from outside, and where the surface is smooth its
//! normals are the exact analytic ones, not averages of facets, so that Phong
//! interpolation shows the true surface and a sphere's highlight does not
//! wobble with the tessellation. Where the surface has a crease (cube edges,
//! cylinder rims) the vertices are duplicated, one copy per face, each with
//! that face's normal. Vertices along a parametric seam are shared, so the
//! closed shapes are watertight by index.
//!
//! The functions take counts and sizes as given and return a [`Mesh`], never
//! an error: counts are clamped to the documented ranges; sizes are expected
//! to be finite and positive (the scene-file layer checks them and reports
//! errors before calling).

use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::Mesh;

/// The largest segment, ring or cell count per direction any shape accepts;
/// larger requests are clamped to it (a 2048 x 2048 grid is already about
/// four million vertices).
pub const MAX_SEGMENTS: u32 = 2048;

/// The largest icosphere subdivision level; larger requests are clamped to it
/// (level 8 has 1,310,720 triangles).
pub const MAX_ICOSPHERE_SUBDIVISIONS: u32 = 8;

/// A mesh without materials from its parts.
fn mesh(positions: Vec<Vec3>, normals: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        positions,
        normals,
        colors: Vec::new(),
        texcoords: Vec::new(),
        triangles,
        triangle_materials: Vec::new(),
        materials: Vec::new(),
    }
}

/// The unit vector at polar angle `theta` from +Y and azimuth `phi` measured
/// from +X towards -Z (counter-clockwise seen from above).
fn spherical(theta: f32, phi: f32) -> Vec3 {
    let (sin_theta, cos_theta) = theta.sin_cos();
    let (sin_phi, cos_phi) = phi.sin_cos();
    Vec3::new(sin_theta * cos_phi, cos_theta, -sin_theta * sin_phi)
}

/// A latitude-longitude sphere.
///
/// `segments` (3..=[`MAX_SEGMENTS`]) divide the azimuth around the y axis;
/// `rings` (2..=[`MAX_SEGMENTS`]) divide the polar angle from the north pole
/// (+Y) to the south pole. Each pole is a single vertex with a triangle fan
/// around it (no degenerate triangles); the `rings - 1` latitude circles have
/// `segments` vertices each, shared across the azimuth seam.
///
/// `(rings - 1) * segments + 2` vertices and `2 * segments * (rings - 1)`
/// triangles. Normals are `position / radius`.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let rings = rings.clamp(2, MAX_SEGMENTS);
    let circles = rings - 1;

    let mut normals = Vec::with_capacity((circles * segments + 2) as usize);
    normals.push(Vec3::Y);
    for ring in 1..rings {
        let theta = PI * ring as f32 / rings as f32;
        for segment in 0..segments {
            normals.push(spherical(theta, TAU * segment as f32 / segments as f32));
        }
    }
    normals.push(-Vec3::Y);
    let south = normals.len() as u32 - 1;
    // Vertex `segment` (taken modulo `segments`) of latitude circle `circle` (0-based).
    let at = |circle: u32, segment: u32| 1 + circle * segments + segment % segments;

    let mut triangles = Vec::with_capacity((2 * segments * circles) as usize);
    for s in 0..segments {
        triangles.push([0, at(0, s), at(0, s + 1)]);
    }
    for circle in 0..circles - 1 {
        for s in 0..segments {
            let (upper, upper_next) = (at(circle, s), at(circle, s + 1));
            let (lower, lower_next) = (at(circle + 1, s), at(circle + 1, s + 1));
            triangles.push([upper, lower, lower_next]);
            triangles.push([upper, lower_next, upper_next]);
        }
    }
    for s in 0..segments {
        triangles.push([south, at(circles - 1, s + 1), at(circles - 1, s)]);
    }

    let positions = normals.iter().map(|&n| n * radius).collect();
    mesh(positions, normals, triangles)
}

/// A geodesic sphere: the regular icosahedron with each triangle split into
/// four `subdivisions` times (0..=[`MAX_ICOSPHERE_SUBDIVISIONS`]), the new
/// vertices pushed out onto the sphere.
///
/// `20 * 4^s` triangles and `10 * 4^s + 2` shared vertices. Normals are
/// `position / radius`. Triangles are more uniform in size than a UV
/// sphere's, with no poles.
pub fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let subdivisions = subdivisions.min(MAX_ICOSPHERE_SUBDIVISIONS);
    // The 12 vertices (0, +-1, +-g), (+-1, +-g, 0), (+-g, 0, +-1) with g the
    // golden ratio; the 20 faces as five around vertex 0, five around its
    // opposite vertex 3, and the ten in the band between.
    let g = (1.0 + 5.0f32.sqrt()) / 2.0;
    let mut normals: Vec<Vec3> = [
        (-1.0, g, 0.0),
        (1.0, g, 0.0),
        (-1.0, -g, 0.0),
        (1.0, -g, 0.0),
        (0.0, -1.0, g),
        (0.0, 1.0, g),
        (0.0, -1.0, -g),
        (0.0, 1.0, -g),
        (g, 0.0, -1.0),
        (g, 0.0, 1.0),
        (-g, 0.0, -1.0),
        (-g, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];

    for _ in 0..subdivisions {
        // One midpoint per edge, shared by the two triangles on either side.
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32, normals: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                normals.push((normals[a as usize] + normals[b as usize]).normalize());
                normals.len() as u32 - 1
            })
        };
        let mut finer = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut normals);
            let bc = midpoint(b, c, &mut normals);
            let ca = midpoint(c, a, &mut normals);
            finer.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = finer;
    }

    let positions = normals.iter().map(|&n| n * radius).collect();
    mesh(positions, normals, triangles)
}

/// An axis-aligned cube with edge length `size`: 6 faces of 4 vertices each
/// (24 vertices, not shared, so each face carries its own normal), 12
/// triangles.
pub fn cube(size: f32) -> Mesh {
    let half = 0.5 * size;
    // Each face as (normal, u, v) with u x v = normal, so the corner order
    // (-u -v), (+u -v), (+u +v), (-u +v) is counter-clockwise seen from outside.
    let faces = [
        (Vec3::X, -Vec3::Z, Vec3::Y),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, -Vec3::Z),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, -Vec3::X, Vec3::Y),
    ];
    let mut positions = Vec::with_capacity(24);
    let mut normals = Vec::with_capacity(24);
    let mut triangles = Vec::with_capacity(12);
    for (normal, u, v) in faces {
        let first = positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            positions.push((normal + u * su + v * sv) * half);
            normals.push(normal);
        }
        triangles.push([first, first + 1, first + 2]);
        triangles.push([first, first + 2, first + 3]);
    }
    mesh(positions, normals, triangles)
}

/// A square of side `size` in the XZ plane (y = 0), facing +Y, divided into
/// `subdivisions` x `subdivisions` cells (1..=[`MAX_SEGMENTS`]).
///
/// `(subdivisions + 1)^2` vertices, `2 * subdivisions^2` triangles, all
/// normals +Y. Open: it has a boundary and is seen from above only when
/// back faces are culled.
pub fn plane(size: f32, subdivisions: u32) -> Mesh {
    let cells = subdivisions.clamp(1, MAX_SEGMENTS);
    let side = cells + 1;
    let coordinate = |i: u32| size * (i as f32 / cells as f32 - 0.5);
    let mut positions = Vec::with_capacity((side * side) as usize);
    for iz in 0..side {
        for ix in 0..side {
            positions.push(Vec3::new(coordinate(ix), 0.0, coordinate(iz)));
        }
    }
    let at = |ix: u32, iz: u32| iz * side + ix;
    let mut triangles = Vec::with_capacity((2 * cells * cells) as usize);
    for iz in 0..cells {
        for ix in 0..cells {
            // z x x = +y: going towards +z first, then +x, is counter-clockwise from above.
            triangles.push([at(ix, iz), at(ix, iz + 1), at(ix + 1, iz)]);
            triangles.push([at(ix + 1, iz), at(ix, iz + 1), at(ix + 1, iz + 1)]);
        }
    }
    let normals = vec![Vec3::Y; positions.len()];
    mesh(positions, normals, triangles)
}

/// A torus around the y axis: the circle of radius `minor_radius` swept
/// around the circle of radius `major_radius` in the XZ plane.
///
/// `major_segments` and `minor_segments` (each 3..=[`MAX_SEGMENTS`]) divide
/// the two circles. `major_segments * minor_segments` vertices, shared across
/// both seams, and twice as many triangles. Normals are the unit vectors from
/// the nearest point of the core circle. A ring torus needs
/// `major_radius > minor_radius > 0`; otherwise the surface intersects itself.
pub fn torus(major_radius: f32, minor_radius: f32, major_segments: u32, minor_segments: u32) -> Mesh {
    let majors = major_segments.clamp(3, MAX_SEGMENTS);
    let minors = minor_segments.clamp(3, MAX_SEGMENTS);
    let count = (majors * minors) as usize;
    let mut positions = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    for i in 0..majors {
        // The direction from the y axis to the core circle, counter-clockwise seen from above.
        let (sin_phi, cos_phi) = (TAU * i as f32 / majors as f32).sin_cos();
        let radial = Vec3::new(cos_phi, 0.0, -sin_phi);
        for j in 0..minors {
            let (sin_theta, cos_theta) = (TAU * j as f32 / minors as f32).sin_cos();
            let normal = radial * cos_theta + Vec3::Y * sin_theta;
            positions.push(radial * major_radius + normal * minor_radius);
            normals.push(normal);
        }
    }
    let at = |i: u32, j: u32| (i % majors) * minors + j % minors;
    let mut triangles = Vec::with_capacity(2 * count);
    for i in 0..majors {
        for j in 0..minors {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    mesh(positions, normals, triangles)
}

/// A closed cylinder with axis y from `-height / 2` to `+height / 2`.
///
/// `segments` (3..=[`MAX_SEGMENTS`]) divide the circumference. The side has
/// two circles of `segments` vertices with radial normals; each flat cap has
/// its own centre vertex and circle of `segments` vertices with normal +Y or
/// -Y, so the rims are sharp. `4 * segments + 2` vertices, `4 * segments`
/// triangles (two per side quad, one per cap wedge).
pub fn cylinder(radius: f32, height: f32, segments: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let half = 0.5 * height;
    let radial: Vec<Vec3> = (0..segments)
        .map(|s| {
            let (sin_phi, cos_phi) = (TAU * s as f32 / segments as f32).sin_cos();
            Vec3::new(cos_phi, 0.0, -sin_phi)
        })
        .collect();
    let rim = |s: u32, y: f32| radial[s as usize] * radius + Vec3::new(0.0, y, 0.0);
    let n = segments;
    let mut positions = Vec::with_capacity((4 * n + 2) as usize);
    let mut normals = Vec::with_capacity((4 * n + 2) as usize);
    let mut triangles = Vec::with_capacity((4 * n) as usize);

    // Side: top circle at 0..n, bottom circle at n..2n.
    for y in [half, -half] {
        for s in 0..n {
            positions.push(rim(s, y));
            normals.push(radial[s as usize]);
        }
    }
    for s in 0..n {
        let next = (s + 1) % n;
        triangles.push([s, n + s, n + next]);
        triangles.push([s, n + next, next]);
    }

    // Caps: centre, then its circle.
    for (y, normal) in [(half, Vec3::Y), (-half, -Vec3::Y)] {
        let centre = positions.len() as u32;
        positions.push(Vec3::new(0.0, y, 0.0));
        positions.extend((0..n).map(|s| rim(s, y)));
        normals.extend(std::iter::repeat_n(normal, n as usize + 1));
        for s in 0..n {
            let (a, b) = (centre + 1 + s, centre + 1 + (s + 1) % n);
            // Azimuth grows counter-clockwise seen from above.
            triangles.push(if y > 0.0 { [centre, a, b] } else { [centre, b, a] });
        }
    }
    mesh(positions, normals, triangles)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mesh::normals::face_normal;

    /// How the edges of a mesh are used: the checks behind "watertight" and
    /// "consistently oriented".
    #[derive(Debug, Default)]
    pub(crate) struct EdgeReport {
        /// Edges used by exactly two triangles, once in each direction.
        pub interior: usize,
        /// Edges used by exactly one triangle.
        pub boundary: usize,
        /// Edges used twice in the same direction or by more than two triangles.
        pub bad: usize,
        /// Number of connected loops formed by the boundary edges.
        pub boundary_loops: usize,
    }

    /// Count edge uses. With `weld`, vertices at bit-identical positions
    /// count as one (for shapes whose creases duplicate vertices).
    pub(crate) fn edge_report(mesh: &Mesh, weld: bool) -> EdgeReport {
        let mut canonical: Vec<u32> = (0..mesh.positions.len() as u32).collect();
        if weld {
            let mut first_at: HashMap<[u32; 3], u32> = HashMap::new();
            for (i, p) in mesh.positions.iter().enumerate() {
                // + 0.0 turns -0.0 into 0.0.
                let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
                canonical[i] = *first_at.entry(key).or_insert(i as u32);
            }
        }
        let mut uses: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
        for tri in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (canonical[tri[k] as usize], canonical[tri[(k + 1) % 3] as usize]);
                assert_ne!(a, b, "degenerate triangle {tri:?}");
                let entry = uses.entry((a.min(b), a.max(b))).or_default();
                if a < b {
                    entry.0 += 1;
                } else {
                    entry.1 += 1;
                }
            }
        }
        let mut report = EdgeReport::default();
        let mut boundary_edges = Vec::new();
        for (&edge, &(forward, backward)) in &uses {
            match (forward, backward) {
                (1, 1) => report.interior += 1,
                (1, 0) | (0, 1) => {
                    report.boundary += 1;
                    boundary_edges.push(edge);
                }
                _ => report.bad += 1,
            }
        }
        report.boundary_loops = connected_components(&boundary_edges);
        report
    }

    /// Number of connected components of a graph given by its edges.
    fn connected_components(edges: &[(u32, u32)]) -> usize {
        let mut parent: HashMap<u32, u32> = HashMap::new();
        fn root(parent: &mut HashMap<u32, u32>, v: u32) -> u32 {
            let mut r = v;
            while let Some(&p) = parent.get(&r) {
                if p == r {
                    break;
                }
                r = p;
            }
            parent.insert(v, r);
            r
        }
        for &(a, b) in edges {
            parent.entry(a).or_insert(a);
            parent.entry(b).or_insert(b);
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                parent.insert(ra, rb);
            }
        }
        let vertices: Vec<u32> = parent.keys().copied().collect();
        let mut roots: Vec<u32> = vertices.iter().map(|&v| root(&mut parent, v)).collect();
        roots.sort_unstable();
        roots.dedup();
        roots.len()
    }

    /// Closed, every edge shared by two triangles in opposite directions.
    pub(crate) fn assert_watertight(mesh: &Mesh, weld: bool) {
        let report = edge_report(mesh, weld);
        assert_eq!((report.boundary, report.bad), (0, 0), "{report:?}");
        assert!(report.interior > 0);
    }

    /// Unit normals, `validate()` passes, and every triangle's winding agrees
    /// with its vertex normals.
    pub(crate) fn assert_normals_consistent(mesh: &Mesh) {
        mesh.validate().unwrap();
        for n in &mesh.normals {
            assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} not unit");
        }
        for tri in &mesh.triangles {
            let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
            let face = face_normal(a, b, c);
            assert!(face.length() > 0.5, "degenerate triangle {tri:?}");
            for &i in tri {
                let n = mesh.normals[i as usize];
                assert!(face.dot(n) > 0.0, "triangle {tri:?} faces {face}, vertex {i} normal {n}");
            }
        }
    }

    /// The signed volume enclosed by a closed mesh (divergence theorem).
    pub(crate) fn signed_volume(mesh: &Mesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn uv_sphere_counts_topology_and_normals() {
        for (segments, rings) in [(3, 2), (4, 3), (32, 16), (7, 5)] {
            let radius = 2.5;
            let m = uv_sphere(radius, segments, rings);
            assert_eq!(m.triangle_count() as u32, 2 * segments * (rings - 1));
            assert_eq!(m.positions.len() as u32, (rings - 1) * segments + 2);
            assert_watertight(&m, false);
            assert_normals_consistent(&m);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!((p.length() - radius).abs() < 1e-5);
                assert!((*p / radius - *n).length() < 1e-6, "normal {n} at {p}");
            }
        }
    }

    #[test]
    fn uv_sphere_poles_and_volume() {
        let m = uv_sphere(1.0, 64, 32);
        assert_eq!(m.positions[0], Vec3::Y);
        assert_eq!(*m.positions.last().unwrap(), -Vec3::Y);
        // An inscribed polyhedron: a little under 4/3 pi, within 1 %.
        let volume = signed_volume(&m);
        let sphere = 4.0 / 3.0 * std::f64::consts::PI;
        assert!(volume < sphere && volume > 0.99 * sphere, "volume {volume}");
    }

    #[test]
    fn uv_sphere_clamps_counts() {
        let m = uv_sphere(1.0, 0, 0);
        assert_eq!(m.triangle_count(), 2 * 3);
        assert_watertight(&m, false);
    }

    #[test]
    fn icosphere_counts_topology_and_normals() {
        for s in 0..4u32 {
            let m = icosphere(3.0, s);
            assert_eq!(m.triangle_count(), 20 * 4usize.pow(s));
            assert_eq!(m.positions.len(), 10 * 4usize.pow(s) + 2);
            assert_watertight(&m, false);
            assert_normals_consistent(&m);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!((p.length() - 3.0).abs() < 1e-5);
                assert!((*p / 3.0 - *n).length() < 1e-6);
            }
        }
    }

    #[test]
    fn icosahedron_is_regular() {
        // All 30 edges of the base icosahedron have the same length:
        // 4 / sqrt(10 + 2 sqrt 5) for the unit circumradius.
        let m = icosphere(1.0, 0);
        let expected = 4.0 / (10.0 + 2.0 * 5.0f32.sqrt()).sqrt();
        for t in &m.triangles {
            for k in 0..3 {
                let d = m.positions[t[k] as usize].distance(m.positions[t[(k + 1) % 3] as usize]);
                assert!((d - expected).abs() < 1e-6, "edge {d}");
            }
        }
    }

    #[test]
    fn cube_faces_volume_and_extent() {
        let m = cube(2.0);
        assert_eq!(m.positions.len(), 24);
        assert_eq!(m.triangle_count(), 12);
        assert_watertight(&m, true);
        assert_normals_consistent(&m);
        assert_eq!(m.bounds(), Some((Vec3::splat(-1.0), Vec3::splat(1.0))));
        assert!((signed_volume(&m) - 8.0).abs() < 1e-9);
        // Each vertex's normal is its face's: the vertex lies on that face's plane.
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert_eq!(p.dot(*n), 1.0);
        }
    }

    #[test]
    fn plane_grid() {
        let m = plane(4.0, 3);
        assert_eq!(m.positions.len(), 16);
        assert_eq!(m.triangle_count(), 18);
        assert_normals_consistent(&m);
        assert_eq!(m.bounds(), Some((Vec3::new(-2.0, 0.0, -2.0), Vec3::new(2.0, 0.0, 2.0))));
        assert!(m.normals.iter().all(|&n| n == Vec3::Y));
        let report = edge_report(&m, false);
        // 3 x 3 cells: 12 boundary edges in one loop, no bad edges.
        assert_eq!((report.boundary, report.bad, report.boundary_loops), (12, 0, 1));
        // Total area 16, facing +Y.
        let area: f32 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                0.5 * (b - a).cross(c - a).y
            })
            .sum();
        assert!((area - 16.0).abs() < 1e-5);
        assert_eq!(plane(1.0, 0).triangle_count(), 2);
    }

    #[test]
    fn torus_counts_topology_and_normals() {
        let (major, minor) = (2.0, 0.5);
        let m = torus(major, minor, 24, 12);
        assert_eq!(m.positions.len(), 24 * 12);
        assert_eq!(m.triangle_count(), 2 * 24 * 12);
        assert_watertight(&m, false);
        assert_normals_consistent(&m);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            // The nearest point of the core circle, and the normal away from it.
            let core = Vec3::new(p.x, 0.0, p.z).normalize() * major;
            assert!(((*p - core).length() - minor).abs() < 1e-5);
            assert!(((*p - core) / minor - *n).length() < 1e-5);
        }
        // The polyhedron's volume: each horizontal slice of a wedge between two
        // meridians is a difference of isosceles triangles, so the volume is
        // n sin(2 pi / n) times the cross-section's area times the distance of
        // its centroid from the axis (Pappus with chords for arcs); the
        // cross-section is a regular 12-gon, area 6 r^2 sin(2 pi / 12).
        let tau = std::f64::consts::TAU;
        let polygon = 6.0 * 0.25 * (tau / 12.0).sin();
        let exact = 24.0 * (tau / 24.0).sin() * polygon * 2.0;
        assert!((signed_volume(&m) - exact).abs() < 1e-4, "volume {}", signed_volume(&m));
        let (lo, hi) = m.bounds().unwrap();
        assert!((hi.y - minor).abs() < 1e-6 && (lo.y + minor).abs() < 1e-6);
        assert!((hi.x - 2.5).abs() < 1e-6);
    }

    #[test]
    fn cylinder_counts_topology_and_normals() {
        let (radius, height, n) = (0.75, 3.0, 16u32);
        let m = cylinder(radius, height, n);
        assert_eq!(m.positions.len() as u32, 4 * n + 2);
        assert_eq!(m.triangle_count() as u32, 4 * n);
        assert_watertight(&m, true);
        assert_normals_consistent(&m);
        for (p, normal) in m.positions.iter().zip(&m.normals) {
            if normal.y == 0.0 {
                assert!(((*normal * radius) - Vec3::new(p.x, 0.0, p.z)).length() < 1e-6);
                assert!((p.y.abs() - 1.5).abs() < 1e-6);
            } else {
                assert_eq!(p.y, 1.5 * normal.y);
            }
        }
        // A prism on a regular 16-gon: area n/2 r^2 sin(2 pi / n), times the height.
        let exact = n as f64 / 2.0 * 0.5625 * (std::f64::consts::TAU / n as f64).sin() * 3.0;
        assert!((signed_volume(&m) - exact).abs() < 1e-5);
    }
}
