//! The reflectance model is a material's: a scene may mix models, and each
//! object then looks exactly as it does when its model is the whole scene's.
//! The reference for every pixel is the single-model render (the path the
//! conformance suite proves against Mesa), not a value glint computed the
//! new way.

mod common;

use common::*;
use glam::{Mat4, Vec3};
use glint::*;

/// Two overlapping spheres (so blocks of eight samples along the
/// silhouettes mix them), shiny enough that the models differ visibly,
/// under a directional, a point and a spot light.
fn two_spheres(first: Option<Brdf>, second: Option<Brdf>, default: Brdf) -> Scene {
    let mut s =
        scene(96, 64, camera(Vec3::new(0.0, 0.4, 4.0), Vec3::ZERO, Projection::Perspective { fov_y_deg: 45.0 }));
    let material = |brdf| Material {
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::new(0.6, 0.3, 0.2),
        specular: Vec3::splat(0.7),
        shininess: 20.0,
        brdf,
        ..Material::default()
    };
    let left = Mat4::from_translation(Vec3::new(-0.55, 0.0, 0.0));
    let right = Mat4::from_translation(Vec3::new(0.55, 0.0, -0.4));
    s.objects.push(object("left", icosphere(0.8, 3), material(first), left));
    s.objects.push(object("right", icosphere(0.8, 3), material(second), right));
    s.lights = vec![
        Light::Ambient { color: Vec3::splat(0.1) },
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::new(-1.0, -1.0, -1.0),
            color: LightColor::default(),
        }),
        Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(2.0, 2.0, 3.0),
            attenuation: Attenuation { constant: 1.0, linear: 0.1, quadratic: 0.0 },
            color: LightColor::default(),
            range: None,
        }),
        Light::Spot(SpotLight {
            shadows: false,
            position: Vec3::new(0.0, 3.0, 2.0),
            direction: Vec3::new(0.0, -1.0, -0.6),
            cutoff_deg: 40.0,
            exponent: 3.0,
            attenuation: Attenuation::default(),
            color: LightColor::default(),
            inner_cutoff_deg: None,
            range: None,
        }),
    ];
    s.shading.model = default;
    s
}

fn render_with(scene: &Scene, interpolation: Interpolation, samples: u32, aovs: &[Aov]) -> Frame {
    let mut s = scene.clone();
    s.shading.interpolation = interpolation;
    s.image.samples = samples;
    render(&s, &RenderOptions::with_aovs(aovs.iter().copied().collect())).unwrap()
}

#[test]
fn each_object_of_a_mixed_scene_looks_as_under_its_own_model_alone() {
    let pairs = [(Brdf::Lambert, Brdf::Phong), (Brdf::Phong, Brdf::BlinnPhong), (Brdf::BlinnPhong, Brdf::Lambert)];
    for interpolation in [Interpolation::Phong, Interpolation::Gouraud, Interpolation::Flat] {
        for (a, b) in pairs {
            // The default model is neither of the two: both materials name theirs.
            let default = Brdf::ALL.into_iter().find(|m| *m != a && *m != b).unwrap();
            let mixed = two_spheres(Some(a), Some(b), default);
            // Colour from the plain path (one sample, no AOVs), object ids
            // from a second pass.
            let ids = render_with(&mixed, interpolation, 1, &[Aov::ObjectId]);
            let ids = aov(&ids, Aov::ObjectId);
            let got = render_with(&mixed, interpolation, 1, &[]);
            let alone = [a, b].map(|m| render_with(&two_spheres(None, None, m), interpolation, 1, &[]));
            let (mut mixed_blocks, mut counted) = (0, [0usize; 2]);
            for y in 0..64 {
                for x in 0..96 {
                    let id = ids[y * 96 + x];
                    if id < 0.0 {
                        continue;
                    }
                    let want = alone[id as usize].pixel(x as u32, y as u32);

                    assert_eq!(got.pixel(x as u32, y as u32), want, "{interpolation:?} {a:?}/{b:?} pixel {x},{y}");
                    counted[id as usize] += 1;
                    if x % 8 == 0 && (x..x + 8).any(|i| ids[y * 96 + i] != id && ids[y * 96 + i] >= 0.0) {
                        mixed_blocks += 1;
                    }
                }
            }
            assert!(counted.iter().all(|&c| c > 300), "both spheres are seen: {counted:?}");
            assert!(mixed_blocks > 5, "blocks mixing the spheres: {mixed_blocks}");
            // The models do differ here, so the test can fail.
            assert_ne!(alone[0].color, alone[1].color, "{a:?} and {b:?} render alike");
        }
    }
}

#[test]
fn a_material_without_a_model_takes_the_scenes() {
    for model in Brdf::ALL {
        let named = render_with(&two_spheres(Some(model), Some(model), Brdf::BlinnPhong), Interpolation::Phong, 2, &[]);
        let default = render_with(&two_spheres(None, None, model), Interpolation::Phong, 2, &[]);
        assert_eq!(named.color, default.color, "{model:?}");
    }
}

#[test]
fn identical_materials_of_many_objects_share_one_row_of_the_light_table() {
    // 3,000 cubes of one material under 100 lights: one distinct material,
    // so the light table holds 100 products, not 300,000.
    let mut s =
        scene(64, 64, camera(Vec3::new(0.0, 0.0, 80.0), Vec3::ZERO, Projection::Perspective { fov_y_deg: 45.0 }));
    let m = Material::default();
    for i in 0..3000 {
        let at = Vec3::new((i % 60) as f32 - 30.0, (i / 60) as f32 - 25.0, 0.0);
        s.objects.push(object("cube", cube(0.5), m, Mat4::from_translation(at)));
    }
    s.objects.push(object("other", cube(0.5), Material { shininess: 3.0, ..m }, Mat4::IDENTITY));
    s.lights = (0..100)
        .map(|i| {
            Light::Directional(DirectionalLight {
                shadows: false,
                direction: Vec3::new(i as f32, -1.0, -1.0),
                color: LightColor::default(),
            })
        })
        .collect();
    let prepared = PreparedScene::new(&s).unwrap();
    assert_eq!(prepared.world().materials.len(), 2);
}

/// A 2 x 2 square facing +z whose texture coordinates run `u` up the square
/// (`u = (y + 1) / 2`, `v = (1 - x) / 2`): by hand, `dp/du = (0, 2, 0)`, so
/// its tangent is `+y` in object space.
fn square_with_u_along_y() -> Mesh {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    Mesh {
        positions: corners.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect(),
        normals: vec![Vec3::Z; 4],
        texcoords: corners.iter().map(|&(x, y)| glam::Vec2::new((y + 1.0) / 2.0, (1.0 - x) / 2.0)).collect(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

/// An anisotropic highlight (GGX, alpha 0.08 along the tangent, 0.4
/// across) on the square, under a point light, the square placed by
/// `world_from_object` and given `tangent`.
fn anisotropic_square(world_from_object: Mat4, tangent: Option<Vec3>, interpolation: Interpolation) -> Frame {
    let mut s =
        scene(48, 48, camera(Vec3::new(0.3, -0.4, 3.0), Vec3::ZERO, Projection::Perspective { fov_y_deg: 50.0 }));
    let material = Material {
        diffuse: Vec3::splat(0.1),
        specular: Vec3::splat(0.9),
        brdf: Some(Brdf::CookTorrance),
        params: BrdfParams { alpha: [0.08, 0.4], ..BrdfParams::DEFAULT },
        ..Material::default()
    };
    let mut o = object("square", square_with_u_along_y(), material, world_from_object);
    o.tangent = tangent;
    s.objects.push(o);
    s.lights = vec![Light::Point(PointLight {
        shadows: false,
        position: Vec3::new(-0.6, 0.5, 1.5),
        attenuation: Attenuation::default(),
        color: LightColor::default(),
        range: None,
    })];
    s.shading.interpolation = interpolation;
    render(&s, &RenderOptions::default()).unwrap()
}

/// The largest difference between two pictures' colour values.
fn max_difference(a: &Frame, b: &Frame) -> f32 {
    a.color.iter().zip(&b.color).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// Without a `tangent`, a mesh with texture coordinates turns its
/// anisotropic lobes along each triangle's `dp/du` (Mitsuba's and pbrt's
/// rule): the same picture as the hand-derived `dp/du` given as the
/// tangent (to float rounding: one is solved from world-space corners, the
/// other transformed), through rotating and mirroring transforms (the
/// derivative is a tangent vector: the transform's linear part carries it),
/// for every interpolation. The tangent across it gives another picture.
#[test]
fn texture_coordinates_give_the_tangent_as_dp_du() {
    let placements = [
        Mat4::IDENTITY,
        Mat4::from_rotation_z(0.7),
        Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * Mat4::from_rotation_z(-0.4),
    ];
    for world_from_object in placements {
        let dp_du = world_from_object.transform_vector3(Vec3::Y).normalize();
        for interpolation in [Interpolation::Phong, Interpolation::Gouraud, Interpolation::Flat] {
            let from_uv = anisotropic_square(world_from_object, None, interpolation);
            let given = anisotropic_square(world_from_object, Some(dp_du), interpolation);
            let off = max_difference(&from_uv, &given);
            assert!(off < 1e-5, "{world_from_object:?} {interpolation:?}: {off}");
        }
        let across = world_from_object.transform_vector3(Vec3::X);
        let phong = |t| anisotropic_square(world_from_object, t, Interpolation::Phong);
        let off = max_difference(&phong(None), &phong(Some(across)));
        assert!(off > 0.05, "the tangent must matter here: {off}");
    }
}
