//! Helpers shared by the integration tests: hand-built meshes, a small
//! deterministic random generator, the mapping from pixels to rays, and an
//! independent double-precision evaluation of OpenGL's lighting equation.
//!
//! Design rule: nothing here calls glint's shading, projection or mesh
//! generation code, so a test compares glint against an independent
//! computation and never against itself. Every test binary uses only some of
//! these helpers, hence the `dead_code` allowance.

#![allow(dead_code)]

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec2, DVec3, Mat4, Vec3};
use glint::{Aov, Brdf, Camera, Frame, Light, Material, Mesh, Object, Projection, Scene};

/// A planar quad from four corners given counter-clockwise as seen from the
/// front; every vertex gets the face normal.
pub fn quad(corners: [Vec3; 4]) -> Mesh {
    let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
    Mesh {
        positions: corners.to_vec(),
        normals: vec![normal; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// An axis-aligned rectangle in the plane `z`, facing +z (counter-clockwise
/// as seen from +z).
pub fn rect_facing_z(x0: f32, x1: f32, y0: f32, y1: f32, z: f32) -> Mesh {
    quad([Vec3::new(x0, y0, z), Vec3::new(x1, y0, z), Vec3::new(x1, y1, z), Vec3::new(x0, y1, z)])
}

/// The same mesh with every triangle's winding reversed (normals kept).
pub fn reversed(mesh: &Mesh) -> Mesh {
    let mut out = mesh.clone();
    for t in &mut out.triangles {
        t.swap(1, 2);
    }
    out
}

/// A geodesic sphere: the icosahedron, each face split into four
/// `subdivisions` times, vertices pushed onto the sphere. Normals are the
/// exact radial directions.
pub fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let phi = (1.0 + 5.0f64.sqrt()) / 2.0;
    let mut unit: Vec<DVec3> = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-phi, phi] {
            unit.push(DVec3::new(a, b, 0.0));
            unit.push(DVec3::new(0.0, a, b));
            unit.push(DVec3::new(b, 0.0, a));
        }
    }
    // The icosahedron's faces are the triples of vertices at mutual distance
    // 2 (its edge length); orient each outward.
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let is_edge = |i: usize, j: usize| ((unit[i] - unit[j]).length_squared() - 4.0).abs() < 1e-9;
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if is_edge(i, j) && is_edge(j, k) && is_edge(i, k) {
                    let outward = (unit[j] - unit[i]).cross(unit[k] - unit[i]).dot(unit[i] + unit[j] + unit[k]) > 0.0;
                    faces.push(if outward { [i as u32, j as u32, k as u32] } else { [i as u32, k as u32, j as u32] });
                }
            }
        }
    }
    assert_eq!(faces.len(), 20, "icosahedron construction");
    for p in &mut unit {
        *p = p.normalize();
    }
    for _ in 0..subdivisions {
        let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, unit: &mut Vec<DVec3>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                unit.push((unit[a as usize] + unit[b as usize]).normalize());
                (unit.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = mid(a, b, &mut unit);
            let bc = mid(b, c, &mut unit);
            let ca = mid(c, a, &mut unit);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh {
        positions: unit.iter().map(|p| (*p * radius as f64).as_vec3()).collect(),
        normals: unit.iter().map(|p| p.as_vec3()).collect(),
        triangles: faces,
        ..Default::default()
    }
}

/// The six outward face normals of a cube, in the order [`cube`] emits faces.
pub const CUBE_FACE_NORMALS: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];

/// An axis-aligned cube of edge `size` centred at the origin: 4 vertices and
/// 2 triangles per face (faces in [`CUBE_FACE_NORMALS`] order), with face
/// normals.
pub fn cube(size: f32) -> Mesh {
    let h = 0.5 * size;
    let mut mesh = Mesh::default();
    for n in CUBE_FACE_NORMALS {
        // Any unit u perpendicular to n; v = n x u makes (u, v, n) right-handed.
        let u = if n.x != 0.0 { Vec3::Y } else { Vec3::X };
        let v = n.cross(u);
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.positions.push((n + su * u + sv * v) * h);
            mesh.normals.push(n);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
    }
    mesh
}

/// A single-material object with the given transform.
pub fn object(name: &str, mesh: Mesh, material: Material, world_from_object: Mat4) -> Object {
    Object::new(name, Arc::new(mesh), material, world_from_object)
}

/// A scene of `width` x `height` pixels seen by `camera`, no objects or lights.
pub fn scene(width: u32, height: u32, camera: Camera) -> Scene {
    let mut scene = Scene { camera, ..Scene::default() };
    scene.image.width = width;
    scene.image.height = height;
    scene
}

/// A camera at `eye` looking at `target`, +y up, near 0.1, far 100.
pub fn camera(eye: Vec3, target: Vec3, projection: Projection) -> Camera {
    Camera { eye, target, up: Vec3::Y, projection, near: 0.1, far: 100.0 }
}

/// The data of AOV `aov`, which the render must have been asked for.
pub fn aov(frame: &Frame, aov: Aov) -> &[f32] {
    &frame.aov(aov).unwrap_or_else(|| panic!("the render was not asked for {}", aov.name())).data
}

/// splitmix64: a tiny, deterministic generator, so tests need no extra crate
/// and fail the same way every run.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// A point uniform in the box `[lo, hi)`.
    pub fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(
            self.uniform(lo.x as f64, hi.x as f64) as f32,
            self.uniform(lo.y as f64, hi.y as f64) as f32,
            self.uniform(lo.z as f64, hi.z as f64) as f32,
        )
    }

    /// A uniformly distributed unit vector (rejection from the cube).
    pub fn unit_vector(&mut self) -> Vec3 {
        loop {
            let v = DVec3::new(self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0));
            let len2 = v.length_squared();
            if len2 > 1e-4 && len2 <= 1.0 {
                return (v / len2.sqrt()).as_vec3();
            }
        }
    }
}

/// NDC of a point given in pixels (or samples) of a `width` x `height`
/// raster, row 0 at the top.
pub fn ndc(x: f64, y: f64, width: f64, height: f64) -> DVec2 {
    DVec2::new(2.0 * x / width - 1.0, 1.0 - 2.0 * y / height)
}

/// The view-space direction (not normalized, `z = -1`) of the ray through
/// NDC point `p` of a perspective camera with vertical field of view
/// `fov_y_deg` and aspect `width / height`. With `z = -1` the ray parameter
/// of a point is its eye-space depth.
pub fn perspective_ray(p: DVec2, fov_y_deg: f64, aspect: f64) -> DVec3 {
    let t = (0.5 * fov_y_deg).to_radians().tan();
    DVec3::new(p.x * t * aspect, p.y * t, -1.0)
}

/// Where the ray `origin + s dir` meets the plane through `point` with
/// normal `normal`: the parameter `s`, or `None` when parallel.
pub fn ray_plane(origin: DVec3, dir: DVec3, point: DVec3, normal: DVec3) -> Option<f64> {
    let denom = normal.dot(dir);
    (denom.abs() > 1e-12).then(|| normal.dot(point - origin) / denom)
}

/// Barycentric weights of `p` in the 2D triangle `(a, b, c)`.
pub fn barycentric_2d(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> DVec3 {
    let area = (b - a).perp_dot(c - a);
    let wa = (c - b).perp_dot(p - b) / area;
    let wb = (a - c).perp_dot(p - c) / area;
    DVec3::new(wa, wb, 1.0 - wa - wb)
}

/// `max(x, 0)^n` with OpenGL's `0^0 = 1` (`f64::powf` gives 1 for `0^0`).
fn positive_pow(x: f64, n: f64) -> f64 {
    x.max(0.0).powf(n)
}

fn dv(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// OpenGL's lighting equation (the OpenGL 2.1 specification, section 2.14.1,
/// "Lighting") in double precision, unclamped:
///
/// `I = k_e + k_a A_global + sum_j att_j spot_j [k_a A_j + B_j (k_d D_j (N.L) + k_s S_j (N.H)+^n)]`
///
/// at world point `p` with unit normal `n`, `v` the unit vector to the
/// viewer.
pub fn gl_lighting(m: &Material, lights: &[Light], model: Brdf, p: DVec3, n: DVec3, v: DVec3) -> DVec3 {
    let (ka, kd, ks) = (dv(m.ambient), dv(m.diffuse), dv(m.specular));
    let shininess = m.shininess as f64;
    let mut color = dv(m.emission);
    // One light's bracket, already with L known.
    let bracket = |l: DVec3, ambient: Vec3, diffuse: Vec3, specular: Vec3| -> DVec3 {
        let mut c = ka * dv(ambient);
        let n_dot_l = n.dot(l);
        if n_dot_l > 0.0 {
            let highlight = match model {
                Brdf::BlinnPhong => positive_pow(n.dot((l + v).normalize()), shininess),
                Brdf::Phong => positive_pow((2.0 * n_dot_l * n - l).dot(v), shininess),
                Brdf::Lambert => 0.0,
                // The OpenGL reference covers OpenGL's models only; the
                // others are checked against their papers (shade/brdf).
                other => unimplemented!("no OpenGL reference for {other:?}"),
            };
            c += kd * dv(diffuse) * n_dot_l + ks * dv(specular) * highlight;
        }
        c
    };
    for light in lights {
        match light {
            Light::Ambient { color: a } => color += ka * dv(*a),
            Light::Directional(d) => {
                let l = -dv(d.direction).normalize();
                color += bracket(l, d.color.ambient, d.color.diffuse, d.color.specular);
            }
            Light::Point(pl) => {
                let to_light = dv(pl.position) - p;
                let r = to_light.length();
                let a = pl.attenuation;
                let att = 1.0 / (a.constant as f64 + a.linear as f64 * r + a.quadratic as f64 * r * r);
                color += att * bracket(to_light / r, pl.color.ambient, pl.color.diffuse, pl.color.specular);
            }
            Light::Spot(s) => {
                let to_light = dv(s.position) - p;
                let r = to_light.length();
                let l = to_light / r;
                let spot_dot = -l.dot(dv(s.direction).normalize());
                if spot_dot >= (s.cutoff_deg as f64).to_radians().cos() {
                    let spot = spot_dot.powf(s.exponent as f64);
                    let a = s.attenuation;
                    let att = 1.0 / (a.constant as f64 + a.linear as f64 * r + a.quadratic as f64 * r * r);
                    color += att * spot * bracket(l, s.color.ambient, s.color.diffuse, s.color.specular);
                }
            }
            other => unimplemented!("no OpenGL reference for {other:?}"),
        }
    }
    color
}

/// Each channel clamped to [0, 1], as OpenGL clamps colours.
pub fn clamp01(c: DVec3) -> DVec3 {
    c.clamp(DVec3::ZERO, DVec3::ONE)
}

/// A colour in [0, 1] quantized to 8 bits, round to nearest.
pub fn to_u8(c: DVec3) -> [u8; 3] {
    let q = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z)]
}
