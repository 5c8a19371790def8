//! Shadows through the whole pipeline, on a scene whose every pixel can be
//! worked out by hand: a ground quad, a small square above it, a light at
//! 45 degrees, an orthographic camera looking straight down.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use glint::*;

/// A square of side `2 half` centred on the z axis at height `z`, facing +z.
fn square(half: f32, z: f32) -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-half, -half, z),
            Vec3::new(half, -half, z),
            Vec3::new(half, half, z),
            Vec3::new(-half, half, z),
        ],
        normals: vec![Vec3::Z; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// Ground: k_a 0.2, k_d 0.5 (no specular).
fn chalk() -> Material {
    Material { ambient: Vec3::splat(0.2), diffuse: Vec3::splat(0.5), specular: Vec3::ZERO, ..Material::default() }
}

/// Light travelling along (1, 0, -1) / sqrt 2, with an ambient part 0.5.
fn slanted(shadows: bool) -> Light {
    Light::Directional(DirectionalLight {
        shadows,
        direction: Vec3::new(1.0, 0.0, -1.0),
        color: LightColor { ambient: Vec3::splat(0.5), ..LightColor::default() },
    })
}

/// The 2 x 2 ground at z = 0 and the 0.5 x 0.5 square at z = 0.5 filling a
/// 32 x 32 picture from above: pixel (i, j) sees x = -1 + (i + 0.5) / 16,
/// y = 1 - (j + 0.5) / 16.
fn scene(light: Light) -> Scene {
    let mut s = Scene::default();
    s.image.width = 32;
    s.image.height = 32;
    s.camera.eye = Vec3::new(0.0, 0.0, 3.0);
    s.camera.target = Vec3::ZERO;
    s.camera.projection = Projection::Orthographic { height: 2.0 };
    s.camera.near = 0.5;
    s.camera.far = 10.0;
    s.lights = vec![light];
    s.objects.push(Object::new("ground", Arc::new(square(1.0, 0.0)), chalk(), Mat4::IDENTITY));
    s.objects.push(Object::new("blocker", Arc::new(square(0.25, 0.5)), chalk(), Mat4::IDENTITY));
    s
}

/// Lit: k_a A + k_d D (N.L) = 0.2 * 0.5 + 0.5 * cos 45. In shadow: the
/// ambient part alone, 0.1.
const LIT: f32 = 0.1 + 0.5 * std::f32::consts::FRAC_1_SQRT_2;
const SHADOWED: f32 = 0.1;

/// Whether pixel (i, j) is ground in the square's shadow: the ray from the
/// ground point (x, y, 0) to the light, (x - t, y, t), is at height 0.5 at
/// x - 0.5, inside the square when |x - 0.5| < 0.25 and |y| < 0.25, that
/// is x in (0.25, 0.75): columns 20 to 27, rows 12 to 19 (the square
/// itself covers columns and rows 12 to 19).
fn in_shadow(i: usize, j: usize) -> bool {
    (20..=27).contains(&i) && (12..=19).contains(&j)
}

#[test]
fn a_shadowed_light_keeps_its_ambient_term_and_loses_the_rest_behind_an_occluder() {
    let f = render(&scene(slanted(true)), &RenderOptions::default()).unwrap();
    for j in 0..32 {
        for i in 0..32 {
            let want = if in_shadow(i, j) { SHADOWED } else { LIT };
            let got = f.pixel(i as u32, j as u32)[0];
            assert!((got - want).abs() < 1e-6, "pixel ({i}, {j}): {got}, want {want}");
        }
    }
}

#[test]
fn without_shadows_the_light_passes_through_the_occluder_as_in_opengl() {
    let f = render(&scene(slanted(false)), &RenderOptions::default()).unwrap();
    for j in 0..32 {
        for i in 0..32 {
            assert!(
                (f.pixel(i as u32, j as u32)[0] - LIT).abs() < 1e-6,
                "pixel ({i}, {j}): {}",
                f.pixel(i as u32, j as u32)[0]
            );
        }
    }
}

#[test]
fn the_shadow_aov_is_zero_exactly_where_the_light_is_blocked() {
    let options = RenderOptions::with_aovs(AovSet::NONE.with(Aov::Shadow));
    let f = render(&scene(slanted(true)), &options).unwrap();
    let shadow = f.aov(Aov::Shadow).unwrap();
    for j in 0..32 {
        for i in 0..32 {
            let want = if in_shadow(i, j) { 0.0 } else { 1.0 };
            assert_eq!(shadow.data[j * 32 + i], want, "pixel ({i}, {j})");
        }
    }
    // No light casts shadows: 1 everywhere.
    let f = render(&scene(slanted(false)), &options).unwrap();
    assert!(f.aov(Aov::Shadow).unwrap().data.iter().all(|&v| v == 1.0));
}

#[test]
fn a_point_light_is_blocked_only_up_to_its_position() {
    let light = |z: f32| {
        Light::Point(PointLight {
            shadows: true,
            position: Vec3::new(0.0, 0.0, z),
            attenuation: Attenuation::default(),
            color: LightColor::default(),
            range: None,
        })
    };
    let options = RenderOptions::with_aovs(AovSet::NONE.with(Aov::Shadow));
    // Light at (0, 0, 2): the square's edge |x| = 0.25 at height 0.5 falls
    // on the ground at |x| = 0.25 * 2 / 1.5 = 0.333. On row 15 (y =
    // 0.03125), column 20 (x = 0.28125) is ground in the shadow, column 21
    // (x = 0.34375) ground in light; columns 12 to 19 show the square.
    let f = render(&scene(light(2.0)), &options).unwrap();
    let data = &f.aov(Aov::Shadow).unwrap().data;
    assert_eq!([data[15 * 32 + 20], data[15 * 32 + 21], data[15 * 32 + 11], data[15 * 32 + 10]], [0.0, 1.0, 0.0, 1.0]);
    assert_eq!(f.pixel(20, 15)[0], 0.0);
    assert!(f.pixel(21, 15)[0] > 0.4);
    // Light at (0, 0, 0.25), between the ground and the square: the square
    // lies beyond the light, and shadows no ground point.
    let f = render(&scene(light(0.25)), &options).unwrap();
    let data = &f.aov(Aov::Shadow).unwrap().data;
    for (k, v) in data.iter().enumerate() {
        let (i, j) = (k % 32, k / 32);
        if !((12..=19).contains(&i) && (12..=19).contains(&j)) {
            assert_eq!(*v, 1.0, "ground pixel ({i}, {j})");
        }
    }
}

#[test]
fn gouraud_and_flat_scenes_render_unshadowed_and_say_so() {
    let mut s = scene(slanted(true));
    assert_eq!(s.unshadowed_reason(), None);
    for mode in [Interpolation::Gouraud, Interpolation::Flat] {
        s.shading.interpolation = mode;
        assert!(s.unshadowed_reason().unwrap().contains("phong interpolation only"));
        let f = render(&s, &RenderOptions::default()).unwrap();
        for j in 0..32 {
            for i in 0..32 {
                assert!(
                    (f.pixel(i as u32, j as u32)[0] - LIT).abs() < 1e-6,
                    "{mode:?} pixel ({i}, {j}): {}",
                    f.pixel(i as u32, j as u32)[0]
                );
            }
        }
    }
}

/// `PreparedScene::relight` renders what a scene prepared with the new
/// lights renders, bit for bit: to shadows and back, and to a light whose
/// pixels are worked out by hand.
#[test]
fn a_relit_scene_renders_as_one_prepared_with_its_lights() {
    let unshadowed = scene(slanted(false));
    let view = CameraMatrices::new(&unshadowed.camera, 32, 32);
    let render =
        |p: &PreparedScene| p.render(&view, &unshadowed.image, &unshadowed.shading, &RenderOptions::default()).unwrap();
    let mut prepared = PreparedScene::new(&unshadowed).unwrap();
    let budget = MemoryBudget::default();
    for light in [slanted(true), slanted(false), slanted(true)] {
        prepared.relight(&[light], &budget).unwrap();
        let mut fresh = unshadowed.clone();
        fresh.lights = vec![light];
        assert_eq!(render(&prepared).color, render(&PreparedScene::new(&fresh).unwrap()).color);
    }
    // The last is the shadowed light: the hand values.
    let f = render(&prepared);
    for j in 0..32 {
        for i in 0..32 {
            let want = if in_shadow(i, j) { SHADOWED } else { LIT };
            assert!((f.pixel(i as u32, j as u32)[0] - want).abs() < 1e-6, "pixel ({i}, {j})");
        }
    }
    // A bad light is refused and named, as a scene's is.
    let bad =
        Light::Directional(DirectionalLight { shadows: false, direction: Vec3::ZERO, color: LightColor::default() });
    assert!(prepared.relight(&[bad], &budget).is_err());
}
