//! Area lights through the whole pipeline, on scenes worked out by hand: a
//! Lambertian ground quad under a rect light parallel to it, seen straight
//! down by an orthographic camera, against the form factor of a
//! differential area to a parallel rectangle (Howell's catalogue, B-3:
//! superposition of the four rectangles with a corner above the point);
//! the same with a blocker for soft shadows.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use glint::*;

mod common;

/// A square of side `2 half` centred on the z axis at height `z`, facing +z.
fn square(half: f32, z: f32) -> Mesh {
    common::rect_facing_z(-half, half, -half, half, z)
}

const KD: f32 = 0.5;

fn chalk(model: Brdf) -> Material {
    Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(KD),
        specular: Vec3::splat(0.4),
        shininess: 20.0,
        brdf: Some(model),
        ..Material::default()
    }
}

/// A 1 x 0.6 rect light at height 1 facing down (u x v = -z), radiance 2,
/// centred over (cx, 0).
fn rect_at(cx: f32, shadows: bool, shadow_samples: u32) -> Light {
    Light::Rect(RectLight {
        shadows,
        position: Vec3::new(cx, 0.0, 1.0),
        u: Vec3::new(0.0, 0.6, 0.0),
        v: Vec3::new(1.0, 0.0, 0.0),
        color: Vec3::splat(2.0),
        two_sided: false,
        shadow_samples,
    })
}

fn rect(shadows: bool, shadow_samples: u32) -> Light {
    rect_at(0.0, shadows, shadow_samples)
}

/// The 2 x 2 ground filling a 32 x 32 picture from above: pixel (i, j) sees
/// x = -1 + (i + 0.5) / 16, y = 1 - (j + 0.5) / 16. `blocker`: a square of
/// that half-side at height 0.5.
fn scene(light: Light, model: Brdf, blocker: Option<f32>) -> Scene {
    let mut s = Scene::default();
    s.image.width = 32;
    s.image.height = 32;
    s.camera.eye = Vec3::new(0.0, 0.0, 3.0);
    s.camera.target = Vec3::ZERO;
    s.camera.projection = Projection::Orthographic { height: 2.0 };
    s.camera.near = 0.5;
    s.camera.far = 10.0;
    s.lights = vec![light];
    s.objects.push(Object::new("ground", Arc::new(square(1.0, 0.0)), chalk(model), Mat4::IDENTITY));
    if let Some(half) = blocker {
        s.objects.push(Object::new("blocker", Arc::new(square(half, 0.5)), chalk(model), Mat4::IDENTITY));
    }
    s
}

/// The form factor from a point, facing up, at height `c` below a corner
/// of an `a` x `b` rectangle parallel to it (Howell B-3).
fn corner(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
}

/// The form factor at ground point (x, y) of the light `[-0.5, 0.5] x
/// [-0.3, 0.3]` at height 1: the four corner rectangles, signed.
fn howell(x: f64, y: f64) -> f64 {
    let mut f = 0.0;
    for (ex, ey) in [(0.5, 0.3), (-0.5, 0.3), (0.5, -0.3), (-0.5, -0.3)] {
        // The signed corner rectangle from the point's foot to (ex, ey),
        // signed again by the corner's side of the light.
        let (dx, dy) = (ex - x, ey - y);
        let corner_sign = f64::signum(ex) * f64::signum(ey);
        f += corner_sign * (dx.signum() * dy.signum()) * corner(dx.abs(), dy.abs(), 1.0);
    }
    f
}

fn ground_point(i: usize, j: usize) -> (f64, f64) {
    (-1.0 + (i as f64 + 0.5) / 16.0, 1.0 - (j as f64 + 0.5) / 16.0)
}

#[test]
fn a_lambert_ground_under_a_rect_light_is_k_d_c_times_the_form_factor() {
    let f = render(&scene(rect(false, 64), Brdf::Lambert, None), &RenderOptions::default()).unwrap();
    let mut worst = 0.0f64;
    for j in 0..32 {
        for i in 0..32 {
            let (x, y) = ground_point(i, j);
            let want = KD as f64 * 2.0 * howell(x, y);
            let got = f.pixel(i as u32, j as u32)[0] as f64;
            worst = worst.max((got - want).abs());
        }
    }
    // The centre: 4 corners of 0.5 x 0.3 at height 1, by hand: (0.5 /
    // 1.1180 atan(0.3 / 1.1180) + 0.3 / 1.0440 atan(0.5 / 1.0440)) / 2 pi =
    // 0.03909 each, F = 0.1563.
    assert!((howell(0.0, 0.0) - 0.1563).abs() < 1e-4, "{}", howell(0.0, 0.0));
    assert!(worst < 2e-6, "worst {worst}");
}

#[test]
fn a_disk_light_on_its_axis_gives_r2_over_r2_plus_h2() {
    let light = Light::Disk(DiskLight {
        shadows: false,
        position: Vec3::new(0.03125, 0.03125, 1.0),
        direction: Vec3::NEG_Z,
        radius: 0.5,
        color: Vec3::ONE,
        two_sided: false,
        shadow_samples: 16,
    });
    let f = render(&scene(light, Brdf::Lambert, None), &RenderOptions::default()).unwrap();
    // Pixel (16, 15) sees (0.03125, 0.03125): F = 0.25 / 1.25.
    let got = f.pixel(16, 15)[0];
    assert!((got - KD * 0.2).abs() < 5e-5, "{got}");
}

#[test]
fn behind_a_one_sided_light_nothing_and_two_sided_the_same_from_both_sides() {
    let mut light = RectLight {
        shadows: false,
        position: Vec3::new(0.0, 0.0, 1.0),
        u: Vec3::new(1.0, 0.0, 0.0),
        v: Vec3::new(0.0, 0.6, 0.0),
        color: Vec3::splat(2.0),
        two_sided: false,
        shadow_samples: 16,
    };
    // u x v = +z: the light faces away from the ground.
    let f = render(&scene(Light::Rect(light), Brdf::BlinnPhong, None), &RenderOptions::default()).unwrap();
    assert!(f.color.chunks(4).all(|p| p[0] == 0.0));
    light.two_sided = true;
    let two = render(&scene(Light::Rect(light), Brdf::Lambert, None), &RenderOptions::default()).unwrap();
    let facing = render(&scene(rect(false, 16), Brdf::Lambert, None), &RenderOptions::default()).unwrap();
    for (a, b) in two.color.chunks(4).zip(facing.color.chunks(4)) {
        assert!((a[0] - b[0]).abs() < 1e-6, "{} vs {}", a[0], b[0]);
    }
}

#[test]
fn soft_shadows_are_dark_in_the_umbra_exact_outside_and_between_in_the_penumbra() {
    // The light over (0.9, 0), the blocker's half-side 0.3 at height 0.5: a
    // ray from ground point (x, y, 0) to light point (sx, sy, 1) crosses
    // the blocker's plane at ((x + sx) / 2, (y + sy) / 2), sx in [0.4,
    // 1.4], sy in [-0.3, 0.3].
    let options = RenderOptions::with_aovs(AovSet::NONE.with(Aov::Shadow));
    let lit = render(&scene(rect_at(0.9, false, 64), Brdf::Lambert, Some(0.3)), &options).unwrap();
    let soft = render(&scene(rect_at(0.9, true, 64), Brdf::Lambert, Some(0.3)), &options).unwrap();
    let aov = &soft.aov(Aov::Shadow).unwrap().data;
    let (mut umbra, mut penumbra, mut clear) = (0, 0, 0);
    for j in 0..32 {
        for i in 0..32 {
            let (x, y) = ground_point(i, j);
            if x.abs() < 0.3 && y.abs() < 0.3 {
                continue; // the blocker, lit from above as without shadows
            }
            let (got, unshadowed) = (soft.pixel(i as u32, j as u32)[0], lit.pixel(i as u32, j as u32)[0]);
            let seen = aov[j * 32 + i];
            let hidden_all = (x + 1.4) / 2.0 < 0.3 && (x + 0.4) / 2.0 > -0.3 && (y.abs() + 0.3) / 2.0 < 0.3;
            let hidden_none = (x + 0.4) / 2.0 > 0.3 || (y.abs() - 0.3) / 2.0 > 0.3;
            if hidden_none {
                clear += 1;
                assert_eq!(got.to_bits(), unshadowed.to_bits(), "({i}, {j}) in full view of the light");
                assert_eq!(seen, 1.0);
            } else if hidden_all {
                umbra += 1;
                assert_eq!((got, seen), (0.0, 0.0), "({i}, {j}) in the umbra");
            } else {
                penumbra += 1;
                assert!(got <= unshadowed && (0.0..=1.0).contains(&seen), "({i}, {j}): {got} of {unshadowed}, {seen}");
            }
        }
    }
    assert!(umbra >= 10 && penumbra > 50 && clear > 300, "{umbra} {penumbra} {clear}");
    // Somewhere in the penumbra, strictly between.
    assert!((0..32 * 32).any(|k| aov[k] > 0.2 && aov[k] < 0.8));
}

#[test]
fn specular_lobes_sum_over_the_samples_and_converge() {
    // Blinn-Phong under the rect light: the specular term is the samples'
    // sum; with 4096 samples it is within 1 % of a float64 midpoint sum of
    // 400 x 240 points of the same integral at the centre pixel.
    // The orthographic camera's viewer is straight up, V = +z.
    let f = |n: u32| render(&scene(rect(false, n), Brdf::BlinnPhong, None), &RenderOptions::default()).unwrap();
    let (coarse, fine) = (f(16), f(4096));
    let p = glam::DVec3::new(-1.0 + 16.5 / 16.0, 1.0 - 15.5 / 16.0, 0.0);
    let (nx, ny) = (400, 240);
    let mut spec = 0.0;
    for b in 0..ny {
        for a in 0..nx {
            let q =
                glam::DVec3::new(-0.5 + (a as f64 + 0.5) / nx as f64, -0.3 + 0.6 * (b as f64 + 0.5) / ny as f64, 1.0);
            let d = q - p;
            let r2 = d.length_squared();
            let l = d / r2.sqrt();
            let h = (l + glam::DVec3::Z).normalize();
            let d_omega = l.z * (0.6 / (nx * ny) as f64) / r2;
            // pi f_s (N.L) = k_s (N.H)^n; the integral of f_s (N.L) C dω.
            spec += 0.4 * h.z.powf(20.0) * 2.0 * d_omega / std::f64::consts::PI;
        }
    }
    let diffuse = KD as f64 * 2.0 * howell(p.x, p.y);
    let want = diffuse + spec;
    let got = fine.pixel(16, 15)[0] as f64;
    assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
    assert!((coarse.pixel(16, 15)[0] as f64 - want).abs() < 0.05 * want);
}

#[test]
fn soft_shadows_are_the_same_for_any_thread_count() {
    let s = scene(rect(true, 16), Brdf::BlinnPhong, Some(0.35));
    let frames: Vec<Vec<f32>> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| render(&s, &RenderOptions::default()).unwrap().color)
        })
        .collect();
    assert!(frames[1] == frames[0] && frames[2] == frames[0]);
}
