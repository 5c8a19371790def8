//! The equation through the whole pipeline: viewer models, two-sided
//! lighting, interpolation modes and the term AOVs, on a quad whose every
//! pixel can be worked out by hand.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use glint::*;

/// A 2 x 2 quad in the z = 0 plane facing +z (counter-clockwise from +z).
fn quad() -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// The quad filling a 32 x 32 image, seen from `eye_z` on the z axis.
fn scene(material: Material, lights: Vec<Light>, eye_z: f32) -> Scene {
    let mut s = Scene::default();
    s.image.width = 32;
    s.image.height = 32;
    s.camera.eye = Vec3::new(0.0, 0.0, eye_z);
    s.camera.target = Vec3::ZERO;
    s.camera.projection = Projection::Orthographic { height: 2.0 };
    s.lights = lights;
    s.objects.push(Object::new("quad", Arc::new(quad()), material, Mat4::IDENTITY));
    s
}

fn shiny() -> Material {
    Material { ambient: Vec3::ZERO, diffuse: Vec3::ZERO, specular: Vec3::ONE, shininess: 64.0, ..Material::default() }
}

fn headlight() -> Light {
    Light::Directional(DirectionalLight { shadows: false, direction: -Vec3::Z, color: LightColor::default() })
}

#[test]
fn infinite_viewer_gives_a_uniform_highlight_local_viewer_a_centred_one() {
    // Light along the view axis. Infinite viewer: V = +z everywhere, so
    // H = N at every pixel and the specular is exactly k_s = 1 everywhere.
    let mut s = scene(shiny(), vec![headlight()], 2.0);
    s.shading.local_viewer = false;
    let f = render(&s, &RenderOptions::default()).unwrap();
    for y in 0..32 {
        for x in 0..32 {
            assert_eq!(f.pixel(x, y)[0], 1.0, "pixel {x},{y}");
        }
    }
    // Local viewer 2 units away: at the corner pixel centre (-0.96875,
    // 0.96875) V tilts away from N, and H by about half as much.
    s.shading.local_viewer = true;
    let f = render(&s, &RenderOptions::default()).unwrap();
    let p = Vec3::new(-0.96875, 0.96875, 0.0);
    let v = (Vec3::new(0.0, 0.0, 2.0) - p).normalize();
    let h = (Vec3::Z + v).normalize();
    let expected = (h.z as f64).powf(64.0) as f32;
    assert!((f.pixel(0, 0)[0] - expected).abs() < 1e-4, "{} vs {expected}", f.pixel(0, 0)[0]);
    assert!(f.pixel(0, 0)[0] < 0.5 && f.pixel(15, 15)[0] > 0.99);
}

#[test]
fn two_sided_lights_back_faces_with_the_reversed_normal() {
    // Seen from behind (eye at -z) with culling off, the light at the eye.
    let m = Material { ambient: Vec3::ZERO, diffuse: Vec3::splat(0.5), ..Material::default() };
    let light =
        Light::Directional(DirectionalLight { shadows: false, direction: Vec3::Z, color: LightColor::default() });
    let mut s = scene(m, vec![light], -2.0);
    s.shading.cull = Cull::None;
    let one_sided = render(&s, &RenderOptions::default()).unwrap();
    // One-sided: the normal (+z) points away from the light: B = 0, black.
    assert_eq!(one_sided.pixel(10, 10)[..3], [0.0, 0.0, 0.0]);
    assert_eq!(one_sided.stats.covered_pixels, 32 * 32);
    s.shading.two_sided = true;
    let two_sided = render(&s, &RenderOptions::with_aovs(AovSet::NONE.with(Aov::Normal))).unwrap();
    // Two-sided: N = -z faces the light: k_d D (N.L) = 0.5.
    assert_eq!(two_sided.pixel(10, 10)[..3], [0.5, 0.5, 0.5]);
    let n = &two_sided.aov(Aov::Normal).unwrap().data[..3];
    assert_eq!(n, &[0.0, 0.0, -1.0]);
    // Back-face culling removes it.
    s.shading.cull = Cull::Back;
    assert_eq!(render(&s, &RenderOptions::default()).unwrap().stats.covered_pixels, 0);
}

#[test]
fn term_aovs_add_up_to_the_colour() {
    let m = Material {
        emission: Vec3::new(0.05, 0.0, 0.1),
        ambient: Vec3::splat(0.2),
        diffuse: Vec3::new(0.3, 0.2, 0.1),
        specular: Vec3::splat(0.3),
        shininess: 8.0,
        opacity: 1.0,
        brdf: None,
        params: glint::BrdfParams::DEFAULT,
        maps: glint::texture::MaterialMaps::NONE,
    };
    let lights = vec![
        Light::Ambient { color: Vec3::splat(0.3) },
        Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(0.5, 0.5, 1.5),
            attenuation: Attenuation { constant: 1.0, linear: 0.2, quadratic: 0.0 },
            color: LightColor::default(),
            range: None,
        }),
    ];
    for interpolation in [Interpolation::Flat, Interpolation::Gouraud, Interpolation::Phong] {
        let mut s = scene(m, lights.clone(), 3.0);
        s.shading.interpolation = interpolation;
        let f = render(&s, &RenderOptions::with_aovs(AovSet::ALL)).unwrap();
        let term = |a: Aov| f.aov(a).unwrap().data.clone();
        let (e, a, d, sp) = (term(Aov::Emission), term(Aov::Ambient), term(Aov::Diffuse), term(Aov::Specular));
        for p in 0..32 * 32 {
            for c in 0..3 {
                let sum = e[3 * p + c] + a[3 * p + c] + d[3 * p + c] + sp[3 * p + c];
                assert!((sum - f.color[4 * p + c]).abs() < 1e-5, "{interpolation:?} pixel {p}");
            }
            assert!((e[3 * p] - 0.05).abs() < 1e-6);
            assert!((a[3 * p] - 0.06).abs() < 1e-6);
        }
    }
}

#[test]
fn gouraud_clamps_vertex_colours_before_interpolating() {
    // Emission 2 saturates every vertex; a colour interpolated from clamped
    // vertices is 1, and the diffuse AOV still shows the unclamped terms.
    let m = Material { emission: Vec3::splat(2.0), ..Material::default() };
    let mut s = scene(m, vec![headlight()], 2.0);
    s.shading.interpolation = Interpolation::Gouraud;
    let f = render(&s, &RenderOptions::with_aovs(AovSet::NONE.with(Aov::Emission))).unwrap();
    assert_eq!(f.pixel(5, 5)[..3], [1.0, 1.0, 1.0]);
    assert_eq!(f.aov(Aov::Emission).unwrap().data[0], 2.0);
}

#[test]
fn gouraud_misses_a_highlight_between_vertices_that_phong_catches() {
    // Gouraud's classic artifact: a sharp highlight at the centre of a quad
    // whose vertices are all far from it is lost.
    let light = Light::Point(PointLight {
        shadows: false,
        position: Vec3::new(0.0, 0.0, 1.0),
        attenuation: Attenuation::default(),
        color: LightColor::default(),
        range: None,
    });
    let mut s = scene(Material { shininess: 100.0, ..shiny() }, vec![light], 1.0);
    s.camera.eye = Vec3::new(0.0, 0.0, 1.0);
    s.shading.interpolation = Interpolation::Phong;
    let phong = render(&s, &RenderOptions::default()).unwrap();
    s.shading.interpolation = Interpolation::Gouraud;
    let gouraud = render(&s, &RenderOptions::default()).unwrap();
    // Pixel (16, 16) is centred 1/32 right of and below the axis: L = V
    // there, so H = V and the highlight is cos(angle)^100.
    let p = Vec3::new(1.0 / 32.0, -1.0 / 32.0, 0.0);
    let expected = ((Vec3::new(0.0, 0.0, 1.0) - p).normalize().z as f64).powf(100.0) as f32;
    assert!((phong.pixel(16, 16)[0] - expected).abs() < 1e-4, "{} vs {expected}", phong.pixel(16, 16)[0]);
    assert!(expected > 0.9);
    // At the corners: L and V tilt by atan(sqrt 2) = 54.7 degrees from N,
    // and both lie along the same line, so H = V: (N.H)^100 = cos^100 ~ 0.
    assert!(gouraud.pixel(16, 16)[0] < 1e-3);
}

#[test]
fn srgb_output_encodes_the_clamped_colour() {
    let m = Material { emission: Vec3::new(0.5, 0.0031308, 1.5), ambient: Vec3::ZERO, ..Material::default() };
    let mut s = scene(m, vec![], 2.0);
    s.image.output = OutputEncoding::Srgb;
    let f = render(&s, &RenderOptions::default()).unwrap();
    let [r, g, b, a] = f.pixel(3, 3);
    assert!((r - (1.055 * 0.5f32.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6);
    assert!((g - 12.92 * 0.0031308).abs() < 1e-6);
    assert_eq!((b, a), (1.0, 1.0));
}

#[test]
fn supersampling_box_filters_partial_coverage() {
    // A white quad covering exactly the left half of pixel column 16 at 4x4
    // supersampling: that column is half covered, half background.
    let m = Material { emission: Vec3::ONE, ambient: Vec3::ZERO, ..Material::default() };
    let mut s = scene(m, vec![], 2.0);
    s.image.samples = 4;
    s.image.background = Vec3::new(0.0, 0.0, 1.0);
    // Ortho height 2 over 32 pixels: one pixel = 1/16 unit. Shift the quad
    // right by half a pixel plus half the image so its left edge runs through
    // the middle of column 16.
    s.objects[0].world_from_object = Mat4::from_translation(Vec3::new(1.0 + 1.0 / 32.0, 0.0, 0.0));
    let f = render(&s, &RenderOptions::with_aovs(AovSet::NONE.with(Aov::Alpha))).unwrap();
    // Half white (1, 1, 1), half blue background (0, 0, 1).
    assert_eq!(f.pixel(16, 10), [0.5, 0.5, 1.0, 1.0]);
    assert_eq!(f.pixel(17, 10), [1.0, 1.0, 1.0, 1.0]);
    assert_eq!(f.pixel(15, 10), [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(f.aov(Aov::Alpha).unwrap().data[10 * 32 + 16], 0.5);
}

#[test]
fn vertex_colours_replace_ambient_and_diffuse() {
    // Colour material: k_a = k_d = the vertex colour. Under an ambient light
    // of 0.5 and a head-on directional light of 1, the colour is
    // c * 0.5 + c * 1 * (N.L = 1) = 1.5 c in every interpolation mode.
    let c = Vec3::new(0.2, 0.4, 0.6);
    let mut mesh = quad();
    mesh.colors = vec![c; 4];
    let lights = vec![Light::Ambient { color: Vec3::splat(0.5) }, headlight()];
    for interpolation in [Interpolation::Flat, Interpolation::Gouraud, Interpolation::Phong] {
        let mut s = scene(Material::default(), lights.clone(), 2.0);
        s.shading.interpolation = interpolation;
        s.objects[0].mesh = Arc::new(mesh.clone());
        let f = render(&s, &RenderOptions::default()).unwrap();
        let [r, g, b, _] = f.pixel(7, 20);
        let expected = c * 1.5;
        assert!((Vec3::new(r, g, b) - expected).abs().max_element() < 1e-6, "{interpolation:?}: {r} {g} {b}");
    }
    // An object without colours beside it keeps its material.
    let mut s = scene(Material::default(), lights, 2.0);
    s.objects[0].mesh = Arc::new(mesh);
    s.objects[0].world_from_object = Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0));
    s.objects.push(Object::new("plain", Arc::new(quad()), Material::default(), Mat4::from_translation(Vec3::X)));
    let f = render(&s, &RenderOptions::default()).unwrap();
    assert!((f.pixel(4, 16)[1] - 0.6).abs() < 1e-6);
    // Default material: 0.2 * 0.5 + 0.8 * 1.
    assert!((f.pixel(28, 16)[1] - 0.9).abs() < 1e-6);
}

/// Where a triangle's vertex normals cancel exactly, Phong shading uses its
/// face normal (as the normal AOV does) rather than lighting a zero normal.
/// The triangle's corner 0 (normal +z) sits on pixel column 0's centres and
/// the opposite, vertical edge (normals -z) 16 columns right, so the
/// interpolated normal `2 w0 - 1` is exactly zero down column 8 (every
/// weight is a multiple of 1/16, exact in f32). There the colour must be
/// the face normal's (+z), bit for bit: the same triangle with +z normals
/// everywhere gives it.
#[test]
fn phong_uses_the_face_normal_where_vertex_normals_cancel() {
    // Pixel (px, py) of the 32 x 32 view is world (px / 16 - 1, 1 - py / 16).
    let at = |px: f32, py: f32| Vec3::new(px / 16.0 - 1.0, 1.0 - py / 16.0, 0.0);
    let triangle = |normals: [Vec3; 3]| Mesh {
        positions: vec![at(0.5, 16.0), at(16.5, 32.0), at(16.5, 0.0)],
        normals: normals.to_vec(),
        triangles: vec![[0, 1, 2]],
        ..Default::default()
    };
    let render = |mesh: Mesh, aovs: &[Aov]| {
        let mut s = scene(
            Material { ambient: Vec3::splat(0.2), diffuse: Vec3::splat(0.6), ..Material::default() },
            vec![headlight()],
            5.0,
        );
        s.shading.interpolation = Interpolation::Phong;
        s.objects[0].mesh = Arc::new(mesh);
        glint::render(&s, &RenderOptions::with_aovs(aovs.iter().copied().collect())).unwrap()
    };
    for aovs in [&[][..], &[Aov::Normal, Aov::Diffuse][..]] {
        let cancelling = render(triangle([Vec3::Z, -Vec3::Z, -Vec3::Z]), aovs);
        let facing = render(triangle([Vec3::Z; 3]), aovs);
        for y in 10..22 {
            let (got, want) = (cancelling.pixel(8, y), facing.pixel(8, y));
            assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "pixel (8, {y}) with AOVs {aovs:?}");
            // Lit: a zero normal would leave the ambient term alone.
            assert!(got[0] > 0.5, "pixel (8, {y}): {got:?}");
            // One column right the normals point away from the light.
            assert!(cancelling.pixel(9, y)[0] < 0.3, "pixel (9, {y})");
        }
    }
}
