//! Criterion micro-benchmarks of the inner loops: the power function, the
//! illumination equation (scalar, eight lanes, two blocks of eight), triangle
//! rasterization into a tile, and the front end's projection of vertices
//! (one or eight at a time) and cluster culling. `cargo bench -p glint`.
//! The lanes are those of the instruction set renders pick here (the
//! bench names say which; `GLINT_CPU=baseline` forces the baseline).

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use glam::{Vec3, Vec4};
use glint::pipeline::clip::ClipVertex;
use glint::pipeline::cluster::{ClusterBounds, ClusterCull};
use glint::pipeline::raster::{Viewport, VisibilityBuffer};
use glint::shade::{shade_fragment, shade_lanes, LightSet, MaterialLanes, MaterialLightTable, PackedParams, Surface};
use glint::wide::isa::{F8Ops, Isa};
use glint::wide::{pow, Lanes, V3};
use glint::{Attenuation, Brdf, DirectionalLight, Light, LightColor, Material, PointLight, SpotLight};

fn eight_lights() -> LightSet {
    let c = LightColor::default();
    let mut lights = vec![Light::Ambient { color: Vec3::splat(0.1) }];
    for d in [Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, -0.5, -1.0), Vec3::new(0.0, 1.0, -1.0)] {
        lights.push(Light::Directional(DirectionalLight { shadows: false, direction: d, color: c }));
    }
    for p in [Vec3::new(2.0, 2.0, 3.0), Vec3::new(-2.0, 1.0, 3.0), Vec3::new(0.0, -3.0, 2.0)] {
        lights.push(Light::Point(PointLight {
            shadows: false,
            position: p,
            attenuation: Attenuation::default(),
            color: c,
            range: None,
        }));
    }
    for (p, d) in
        [(Vec3::new(0.0, 3.0, 3.0), Vec3::new(0.0, -1.0, -1.0)), (Vec3::new(3.0, 0.0, 3.0), Vec3::new(-1.0, 0.0, -1.0))]
    {
        lights.push(Light::Spot(SpotLight {
            shadows: false,
            position: p,
            direction: d,
            cutoff_deg: 30.0,
            exponent: 4.0,
            attenuation: Attenuation::default(),
            color: c,
            inner_cutoff_deg: None,
            range: None,
        }));
    }
    LightSet::new(&lights).unwrap()
}

fn bench_pow(c: &mut Criterion) {
    let xs: Vec<f32> = (0..1024).map(|i| (i as f32 + 0.5) / 1024.0).collect();
    let mut g = c.benchmark_group("pow");
    g.throughput(Throughput::Elements(xs.len() as u64));
    g.bench_function("libm powf", |b| b.iter(|| xs.iter().map(|&x| black_box(x).powf(27.9)).sum::<f32>()));
    g.bench_function("wide::pow scalar", |b| b.iter(|| xs.iter().map(|&x| pow(black_box(x), 27.9)).sum::<f32>()));
    glint::with_isa!(|isa| bench_pow_lanes(isa, &mut g, &xs));
    g.finish();
}

fn bench_pow_lanes<I: Isa>(isa: I, g: &mut BenchmarkGroup<'_, WallTime>, xs: &[f32]) {
    g.bench_function(format!("wide::pow f32x8 ({})", I::CPU.name()), |b| {
        b.iter(|| {
            isa.run(
                #[inline(always)]
                || {
                    xs.chunks_exact(8)
                        .map(|c| pow(I::F8::from_slice(black_box(c)), I::F8::splat(27.9)))
                        .fold(I::F8::splat(0.0), |a, v| a + v)
                        .to_array()
                },
            )
        })
    });
}

fn bench_shade(c: &mut Criterion) {
    let lights = eight_lights();
    let m = Material::preset("brass").unwrap();
    let normals: Vec<Vec3> =
        (0..1024).map(|i| Vec3::new((i as f32 * 0.37).sin(), (i as f32 * 0.11).cos(), 1.0).normalize()).collect();
    let mut g = c.benchmark_group("shade, 8 lights, Blinn-Phong");
    g.throughput(Throughput::Elements(normals.len() as u64));
    g.bench_function("scalar", |b| {
        b.iter(|| {
            normals
                .iter()
                .map(|&n| shade_fragment(&m, &lights, Brdf::BlinnPhong, Vec3::ZERO, black_box(n), Vec3::Z).total().x)
                .sum::<f32>()
        })
    });
    glint::with_isa!(|isa| bench_shade_lanes(isa, &mut g, &normals, &lights, m));
    g.finish();
}

/// As the tiles light them: one material, its light products from the
/// scene's table, eight lanes or two blocks of eight at once.
fn bench_shade_lanes<I: Isa>(
    isa: I,
    g: &mut BenchmarkGroup<'_, WallTime>,
    normals: &[Vec3],
    lights: &LightSet,
    m: Material,
) {
    let table = MaterialLightTable::new(&[m], lights);
    let lanes = MaterialLanes::<I::F8>::gather(&[m; 8], [0; 8]);
    let params = [PackedParams::new(&m, Vec3::X)];
    let normal_lanes = |c: &[Vec3]| V3 {
        x: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| c[i].x)),
        y: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| c[i].y)),
        z: I::F8::from(std::array::from_fn::<f32, 8, _>(|i| c[i].z)),
    };
    let name = I::CPU.name();
    g.bench_function(format!("f32x8 ({name})"), |b| {
        b.iter(|| {
            isa.run(
                #[inline(always)]
                || {
                    normals
                        .chunks_exact(8)
                        .map(|c| {
                            let n = black_box(normal_lanes(c));
                            let surface =
                                Surface { position: V3::splat(Vec3::ZERO), normal: n, material: &lanes, tangent: None };
                            let t = shade_lanes(
                                isa,
                                &surface,
                                Some(table.of(0)),
                                &params,
                                lights,
                                Brdf::BlinnPhong,
                                V3::splat(Vec3::Z),
                            );
                            t.diffuse.x + t.specular.x
                        })
                        .fold(I::F8::splat(0.0), |a, v| a + v)
                        .to_array()
                },
            )
        })
    });
    let pair = MaterialLanes::from_halves(&lanes, &lanes);
    g.bench_function(format!("f32x16 (two blocks, {name})"), |b| {
        b.iter(|| {
            isa.run(
                #[inline(always)]
                || {
                    normals
                        .chunks_exact(16)
                        .map(|c| {
                            let n = black_box(V3::from_halves(normal_lanes(&c[..8]), normal_lanes(&c[8..])));
                            let surface =
                                Surface { position: V3::splat(Vec3::ZERO), normal: n, material: &pair, tangent: None };
                            let t = shade_lanes(
                                isa,
                                &surface,
                                Some(table.of(0)),
                                &params,
                                lights,
                                Brdf::BlinnPhong,
                                V3::splat(Vec3::Z),
                            );
                            let sum = t.diffuse.x + t.specular.x;
                            sum.lo + sum.hi
                        })
                        .fold(I::F8::splat(0.0), |a, v| a + v)
                        .to_array()
                },
            )
        })
    });
}

fn bench_raster(c: &mut Criterion) {
    // A 64x64 tile covered by a grid of 512 small triangles (about 8 samples each).
    let viewport = Viewport { width: 64, height: 64 };
    let mut tris = Vec::new();
    let clip = |x: f32, y: f32| ClipVertex { clip: Vec4::new(x / 32.0 - 1.0, 1.0 - y / 32.0, 0.5, 1.0), bary: Vec3::X };
    for j in 0..16 {
        for i in 0..16 {
            let (x, y) = (i as f32 * 4.0, j as f32 * 4.0);
            let (a, b, c2, d) = (clip(x, y), clip(x + 4.0, y), clip(x + 4.0, y + 4.0), clip(x, y + 4.0));
            for corners in [[&a, &d, &b], [&b, &d, &c2]] {
                if let Ok(t) = viewport.setup(corners, 0, true, true) {
                    tris.push(t);
                }
            }
        }
    }
    let mut vis = VisibilityBuffer::with_capacity(64 * 64);
    let mut g = c.benchmark_group("raster");
    g.throughput(Throughput::Elements(tris.len() as u64));
    g.bench_function("512 small triangles into a 64x64 tile", |b| {
        b.iter(|| {
            vis.reset([0, 0, 64, 64]);
            for (i, t) in tris.iter().enumerate() {
                vis.rasterize(black_box(t), i as u32);
            }
        })
    });
    g.finish();
}

fn bench_front_end(c: &mut Criterion) {
    // Clip-space points of a 1080p view, as the vertex stage makes them.
    let viewport = Viewport { width: 1920, height: 1080 };
    let points: Vec<Vec4> = (0..4096)
        .map(|i| {
            let t = i as f32 * 0.001;
            Vec4::new(t.sin() * 0.9, t.cos() * 0.9, 0.5 + 0.4 * (3.0 * t).sin(), 1.0 + t)
        })
        .collect();
    let mut g = c.benchmark_group("front end");
    g.throughput(Throughput::Elements(points.len() as u64));
    g.bench_function("project 4096 vertices one at a time", |b| {
        b.iter(|| {
            for &p in &points {
                black_box(viewport.project(black_box(p)));
            }
        })
    });
    glint::with_isa!(|isa| bench_project_eight(isa, &mut g, viewport, &points));
    // The bench harness's million-triangle sphere, from its camera: the
    // clusters of 64 triangles, each tested once.
    let sphere = glint::mesh::shapes::uv_sphere(1.0, 1000, 501);
    let bounds = ClusterBounds::new(&sphere.positions, &sphere.triangles);
    let camera = glint::Camera {
        eye: Vec3::new(0.0, 0.0, 3.57),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: glint::Projection::Perspective { fov_y_deg: 45.0 },
        near: 0.5,
        far: 20.0,
    };
    let clip_from_world = glint::CameraMatrices::new(&camera, 1920, 1080).clip_from_world();
    let test = ClusterCull::new(clip_from_world, viewport, glint::Cull::Back).expect("a perspective view");
    let clusters = sphere.triangles.len().div_ceil(64);
    g.throughput(Throughput::Elements(clusters as u64));
    g.bench_function("cluster culling test, 1M-triangle sphere", |b| {
        b.iter(|| (0..clusters).filter(|&k| bounds.get(k).is_some_and(|c| test.culls(black_box(c)))).count())
    });
    g.finish();
}

fn bench_project_eight<I: Isa>(isa: I, g: &mut BenchmarkGroup<'_, WallTime>, viewport: Viewport, points: &[Vec4]) {
    g.bench_function(format!("project 4096 vertices eight at a time ({})", I::CPU.name()), |b| {
        b.iter(|| {
            isa.run(
                #[inline(always)]
                || {
                    for p in points.chunks_exact(8) {
                        let lanes = [0, 1, 2, 3].map(|k| I::F8::from(std::array::from_fn::<f32, 8, _>(|i| p[i][k])));
                        black_box(viewport.project_eight_in(isa, black_box(lanes)));
                    }
                },
            )
        })
    });
}

criterion_group!(benches, bench_pow, bench_shade, bench_raster, bench_front_end);
criterion_main!(benches);
