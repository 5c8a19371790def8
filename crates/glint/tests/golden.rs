//! Golden images from an independent computation: a finely tessellated
//! sphere under an orthographic camera, lit by a directional, a point and a
//! spot light, and a faceted cube.
//!
//! Design rule: the reference for every pixel is the exact geometry (the true
//! sphere point and normal under the pixel centre, or the cube face the
//! centre falls in) lit by this file's own f64 evaluation of OpenGL's
//! equation (`common::gl_lighting`), not by glint's shading code. Pixels so
//! close to a silhouette, face edge or spot cone edge that tessellation or
//! sampling may decide either way are tested for what holds either way.

mod common;

use glam::{DVec2, DVec3, Mat4, Vec3};
use glint::{
    Aov, AovSet, Attenuation, Brdf, Cull, DirectionalLight, Frame, Interpolation, Light, LightColor, Material,
    PointLight, Projection, RenderOptions, Scene, SpotLight,
};

use common::{aov, camera, clamp01, gl_lighting, icosphere, object, scene, to_u8};

const SIZE: u32 = 96;
/// World units across the image (orthographic height).
const VIEW: f64 = 2.4;
/// Pixels per world unit.
const SCALE: f64 = SIZE as f64 / VIEW;
const BACKGROUND: Vec3 = Vec3::new(0.05, 0.1, 0.15);
/// Tessellation error allowed on a channel.
const TOLERANCE: f64 = 2.0 / 255.0;

fn sphere_material() -> Material {
    Material {
        emission: Vec3::new(0.02, 0.0, 0.03),
        ambient: Vec3::new(0.15, 0.1, 0.1),
        diffuse: Vec3::new(0.6, 0.45, 0.3),
        specular: Vec3::new(0.5, 0.5, 0.6),
        shininess: 20.0,
        opacity: 1.0,
        brdf: None,
        params: glint::BrdfParams::DEFAULT,
        maps: glint::texture::MaterialMaps::NONE,
    }
}

/// A unit sphere (icosphere, 5 subdivisions: 20480 triangles) at the origin
/// seen orthographically from +z, Phong interpolation, infinite viewer.
fn render_sphere(lights: &[Light]) -> Frame {
    let mut s = scene(
        SIZE,
        SIZE,
        camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: VIEW as f32 }),
    );
    s.image.background = BACKGROUND;
    s.shading.interpolation = Interpolation::Phong;
    s.shading.model = Brdf::BlinnPhong;
    s.shading.local_viewer = false;
    s.objects.push(object("sphere", icosphere(1.0, 5), sphere_material(), Mat4::IDENTITY));
    s.lights = lights.to_vec();
    glint::render(&s, &RenderOptions::with_aovs(AovSet::NONE.with(Aov::ObjectId))).unwrap()
}

/// The world (x, y) under the centre of pixel (`px`, `py`) of a `SIZE`-pixel
/// orthographic view of height `view` centred on the origin.
fn world_xy(px: u32, py: u32, size: u32, view: f64) -> DVec2 {
    let scale = size as f64 / view;
    DVec2::new((px as f64 + 0.5 - 0.5 * size as f64) / scale, (0.5 * size as f64 - (py as f64 + 0.5)) / scale)
}

/// The point of the unit sphere seen at pixel (`px`, `py`), which is also its
/// normal; `None` off the sphere.
fn sphere_point(px: i64, py: i64) -> Option<DVec3> {
    if px < 0 || py < 0 || px >= SIZE as i64 || py >= SIZE as i64 {
        return None;
    }
    let xy = world_xy(px as u32, py as u32, SIZE, VIEW);
    let r2 = xy.length_squared();
    (r2 < 1.0).then(|| DVec3::new(xy.x, xy.y, (1.0 - r2).sqrt()))
}

fn rgb(frame: &Frame, px: u32, py: u32) -> DVec3 {
    let c = frame.pixel(px, py);
    DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64)
}

/// How the pixels of a sphere picture were checked.
#[derive(Debug, Default)]
struct SphereCheck {
    /// Pixels compared with the reference inside the silhouette.
    inside: usize,
    /// Pixels inside the silhouette the reference skipped.
    skipped: usize,
    /// Pixels compared with the background outside it.
    outside: usize,
}

/// Compare every pixel at least 1.5 pixels inside the silhouette with
/// `reference(point)` (the same point is the unit normal; `None` skips it)
/// and every pixel at least 1.5 pixels outside with the background.
fn check_sphere(frame: &Frame, mut reference: impl FnMut(u32, u32, DVec3) -> Option<DVec3>) -> SphereCheck {
    let margin = 1.5 / SCALE;
    let ids = aov(frame, Aov::ObjectId);
    let mut check = SphereCheck::default();
    for py in 0..SIZE {
        for px in 0..SIZE {
            let r = world_xy(px, py, SIZE, VIEW).length();
            let i = (py * SIZE + px) as usize;
            if r <= 1.0 - margin {
                let p = sphere_point(px as i64, py as i64).expect("inside the silhouette");
                assert_eq!(ids[i], 0.0, "pixel ({px}, {py}) is on the sphere");
                let Some(expected) = reference(px, py, p) else {
                    check.skipped += 1;
                    continue;
                };
                let expected = clamp01(expected);
                let got = rgb(frame, px, py);
                let err = (got - expected).abs().max_element();
                assert!(
                    err <= TOLERANCE,
                    "pixel ({px}, {py}) at {p}: {got} vs reference {expected} (error {:.1}/255)",
                    err * 255.0
                );
                check.inside += 1;
            } else if r >= 1.0 + margin {
                assert_eq!(frame.pixel(px, py), [BACKGROUND.x, BACKGROUND.y, BACKGROUND.z, 1.0], "pixel ({px}, {py})");
                assert_eq!(ids[i], -1.0);
                check.outside += 1;
            }
        }
    }
    // The disc of radius 40 pixels less the rims: about 4600 and 3900 pixels.
    assert!(check.inside + check.skipped > 4000 && check.outside > 3500, "{check:?}");
    check
}

fn global_ambient() -> Light {
    Light::Ambient { color: Vec3::splat(0.2) }
}

/// The infinite viewer's V: the camera looks down -z.
const V: DVec3 = DVec3::Z;

#[test]
fn sphere_under_a_directional_light_matches_the_equation() {
    let lights = [
        global_ambient(),
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::new(-1.0, -1.0, -2.0).normalize(),
            color: LightColor { ambient: Vec3::splat(0.05), diffuse: Vec3::new(1.0, 0.95, 0.9), specular: Vec3::ONE },
        }),
    ];
    let frame = render_sphere(&lights);
    let m = sphere_material();
    check_sphere(&frame, |_, _, p| Some(gl_lighting(&m, &lights, Brdf::BlinnPhong, p, p, V)));
    // The highlight is where N = H = normalize(L + V); the reference there is
    // bright, which a wrong sign of L or V would miss.
    let h = (DVec3::new(1.0, 1.0, 2.0).normalize() + V).normalize();
    let px = (h.x * SCALE + 48.0) as u32;
    let py = (48.0 - h.y * SCALE) as u32;
    assert!(rgb(&frame, px, py).min_element() > 0.6, "highlight at ({px}, {py}): {}", rgb(&frame, px, py));
}

#[test]
fn sphere_under_a_point_light_matches_the_equation() {
    let lights = [
        global_ambient(),
        Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(2.0, 1.5, 3.0),
            attenuation: Attenuation { constant: 1.0, linear: 0.1, quadratic: 0.02 },
            color: LightColor { ambient: Vec3::splat(0.1), diffuse: Vec3::new(1.2, 1.1, 1.0), specular: Vec3::ONE },
            range: None,
        }),
    ];
    let frame = render_sphere(&lights);
    let m = sphere_material();
    check_sphere(&frame, |_, _, p| Some(gl_lighting(&m, &lights, Brdf::BlinnPhong, p, p, V)));
}

#[test]
fn sphere_under_a_spot_light_matches_the_equation_inside_and_outside_the_cone() {
    let spot = SpotLight {
        shadows: false,
        position: Vec3::new(0.3, 0.4, 4.0),
        direction: (Vec3::new(-0.1, 0.0, 0.9) - Vec3::new(0.3, 0.4, 4.0)).normalize(),
        cutoff_deg: 12.0,
        exponent: 5.0,
        attenuation: Attenuation { constant: 1.0, linear: 0.05, quadratic: 0.0 },
        color: LightColor { ambient: Vec3::splat(0.1), diffuse: Vec3::ONE, specular: Vec3::ONE },
        inner_cutoff_deg: None,
        range: None,
    };
    let with_spot = [global_ambient(), Light::Spot(spot)];
    let without_spot = [global_ambient()];
    let frame = render_sphere(&with_spot);
    let m = sphere_material();
    let cos_cutoff = (spot.cutoff_deg as f64).to_radians().cos();
    let axis = spot.direction.as_dvec3().normalize();
    let in_cone = |p: DVec3| (p - spot.position.as_dvec3()).normalize().dot(axis) >= cos_cutoff;
    // A pixel is in the edge band when one of its eight neighbours on the
    // sphere lies on the other side of the cone.
    let near_edge = |px: u32, py: u32, inside: bool| {
        (-1i64..=1).any(|dy| {
            (-1i64..=1).any(|dx| sphere_point(px as i64 + dx, py as i64 + dy).is_some_and(|q| in_cone(q) != inside))
        })
    };
    let (mut lit, mut unlit, mut band) = (0, 0, 0);
    let check = check_sphere(&frame, |px, py, p| {
        let inside = in_cone(p);
        let lit_ref = gl_lighting(&m, &with_spot, Brdf::BlinnPhong, p, p, V);
        let unlit_ref = gl_lighting(&m, &without_spot, Brdf::BlinnPhong, p, p, V);
        if near_edge(px, py, inside) {
            // The hard cutoff may fall on either side of this pixel's centre
            // on the tessellated sphere: it must be one of the two.
            let got = rgb(&frame, px, py);
            let close = |r: DVec3| (got - clamp01(r)).abs().max_element() <= TOLERANCE;
            assert!(
                close(lit_ref) || close(unlit_ref),
                "cone edge pixel ({px}, {py}): {got}, lit {lit_ref}, unlit {unlit_ref}"
            );
            band += 1;
            return None;
        }
        if inside {
            // Count where the spot makes a clear difference (not where it
            // grazes the surface and adds little more than its ambient).
            lit += usize::from((lit_ref - unlit_ref).max_element() > 0.1);
            Some(lit_ref)
        } else {
            unlit += 1;
            // The spot's ambient is dropped outside the cone too.
            Some(unlit_ref)
        }
    });
    assert!(lit > 300 && unlit > 300 && band > 30, "lit {lit}, unlit {unlit}, band {band}, {check:?}");
}

// ---------------------------------------------------------------------------
// Faceted shading

const CUBE_SIZE: u32 = 64;
const CUBE_VIEW: f64 = 4.0;

#[test]
fn faceted_cube_shows_three_exact_face_colours() {
    let rotation = Mat4::from_rotation_x(30f32.to_radians()) * Mat4::from_rotation_y(-40f32.to_radians());
    let direction = Vec3::new(-0.4, -0.7, -0.6).normalize();
    let lights = [
        global_ambient(),
        Light::Directional(DirectionalLight { shadows: false, direction, color: LightColor::default() }),
    ];
    let material = Material {
        emission: Vec3::ZERO,
        ambient: Vec3::new(0.1, 0.1, 0.1),
        diffuse: Vec3::new(0.5, 0.35, 0.2),
        specular: Vec3::new(0.3, 0.3, 0.3),
        shininess: 20.0,
        opacity: 1.0,
        brdf: None,
        params: glint::BrdfParams::DEFAULT,
        maps: glint::texture::MaterialMaps::NONE,
    };
    let mut s: Scene = scene(
        CUBE_SIZE,
        CUBE_SIZE,
        camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: CUBE_VIEW as f32 }),
    );
    s.image.background = BACKGROUND;
    s.shading.interpolation = Interpolation::Flat;
    s.shading.local_viewer = false;
    s.shading.cull = Cull::Back;
    s.objects.push(object("cube", common::cube(2.0), material, rotation));
    s.lights = lights.to_vec();
    let frame = glint::render(&s, &RenderOptions::with_aovs(AovSet::NONE.with(Aov::ObjectId))).unwrap();
    let rgba = frame.rgba8();
    let ids = aov(&frame, Aov::ObjectId);

    // The visible faces, their expected 8-bit colours, and their outlines on
    // screen (orthographic: world x, y), counter-clockwise.
    let r = rotation.as_dmat4();
    let mut faces: Vec<([u8; 3], [DVec2; 4])> = Vec::new();
    for n in common::CUBE_FACE_NORMALS {
        let n_world = r.transform_vector3(n.as_dvec3());
        if n_world.z <= 0.0 {
            continue;
        }
        let color = clamp01(gl_lighting(&material, &lights, Brdf::BlinnPhong, DVec3::ZERO, n_world, V));
        for c in color.to_array() {
            let frac = (c * 255.0).fract();
            assert!((frac - 0.5).abs() > 0.02, "reference {c} is too close to an 8-bit rounding boundary");
        }
        let n = n.as_dvec3();
        let u = if n.x != 0.0 { DVec3::Y } else { DVec3::X };
        let v = n.cross(u);
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(a, b)| r.transform_point3(n + a * u + b * v).truncate());
        faces.push((to_u8(color), corners));
    }
    assert_eq!(faces.len(), 3, "three faces face the camera");
    let colors: Vec<[u8; 3]> = faces.iter().map(|f| f.0).collect();
    assert!(colors[0] != colors[1] && colors[1] != colors[2] && colors[0] != colors[2], "{colors:?}");

    // Signed distance of p inside a counter-clockwise convex polygon: the
    // least over its edges (negative outside).
    let inset = |p: DVec2, poly: &[DVec2; 4]| {
        (0..4)
            .map(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % 4]);
                (b - a).perp_dot(p - a) / (b - a).length()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let margin = 0.5 * CUBE_VIEW / CUBE_SIZE as f64;
    let mut per_face = [0usize; 3];
    for py in 0..CUBE_SIZE {
        for px in 0..CUBE_SIZE {
            let i = (py * CUBE_SIZE + px) as usize;
            let got = [rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]];
            let p = world_xy(px, py, CUBE_SIZE, CUBE_VIEW);
            let insets: Vec<f64> = faces.iter().map(|f| inset(p, &f.1)).collect();
            if let Some(k) = insets.iter().position(|&d| d >= margin) {
                assert_eq!(got, faces[k].0, "pixel ({px}, {py}) inside face {k}");
                per_face[k] += 1;
            } else if insets.iter().all(|&d| d <= -margin) {
                assert_eq!(ids[i], -1.0, "pixel ({px}, {py}) off the cube");
                assert_eq!(got, to_u8(BACKGROUND.as_dvec3()));
            }
            if ids[i] == 0.0 {
                // Even at the edges, each pixel shows one face's colour.
                assert!(colors.contains(&got), "pixel ({px}, {py}) shows {got:?}, not a face colour");
            }
        }
    }
    assert!(per_face.iter().all(|&n| n > 100), "pixels per face {per_face:?}");
    assert_eq!(frame.stats.culled, 6, "the three hidden faces are back faces");
}
