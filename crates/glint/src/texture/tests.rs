//! Texture tests: every expected value is computed by hand from OpenGL's
//! definitions (or the sRGB formula), never taken from glint.

use std::sync::Arc;

use super::sample::{sample, wrap, Derivatives};
use super::*;
use crate::wide::{f32x8, Lanes};

/// A texture whose red channel is `red` (row by row from the bottom), green
/// `1 - red`, blue 0, alpha 1.
fn grey(width: u32, height: u32, red: &[f32]) -> Texture {
    let texels = red.iter().map(|&r| [r, 1.0 - r, 0.0, 1.0]).collect();
    Texture::from_linear(width, height, texels, false).unwrap()
}

fn sampler(filter: Filter, wrap: Wrap) -> Sampler {
    Sampler { filter, wrap_s: wrap, wrap_t: wrap, anisotropy: 1 }
}

const STILL: Derivatives<f32> = Derivatives { s_dx: 0.0, t_dx: 0.0, s_dy: 0.0, t_dy: 0.0 };

fn red(texture: &Texture, sampler: &Sampler, s: f32, t: f32, d: &Derivatives<f32>) -> f32 {
    sample(texture, sampler, s, t, d)[0]
}

/// The 2x2 texture of the tests: bottom row 0, 1; top row 0.5, 0.25.
fn two_by_two() -> Texture {
    grey(2, 2, &[0.0, 1.0, 0.5, 0.25])
}

#[test]
fn srgb_table_is_the_formula() {
    let table = decode::srgb_to_linear_table();
    assert_eq!(table[0], 0.0);
    assert_eq!(table[255], 1.0);
    // Linear segment: 10 / 255 / 12.92.
    assert_eq!(table[10], (10.0f64 / 255.0 / 12.92) as f32);
    // ((128/255 + 0.055) / 1.055)^2.4 = 0.21586050011389926 (the published value).
    assert_eq!(table[128], 0.215_860_5_f32);
    // 0.04045 * 255 = 10.31: entry 11 is on the power segment.
    let c = 11.0f64 / 255.0;
    assert_eq!(table[11], ((c + 0.055) / 1.055).powf(2.4) as f32);
}

#[test]
fn nearest_reads_the_texel_containing_the_point() {
    let t = two_by_two();
    let s = sampler(Filter::Nearest, Wrap::Repeat);
    assert_eq!(red(&t, &s, 0.25, 0.25, &STILL), 0.0);
    assert_eq!(red(&t, &s, 0.75, 0.25, &STILL), 1.0);
    assert_eq!(red(&t, &s, 0.25, 0.75, &STILL), 0.5);
    assert_eq!(red(&t, &s, 0.75, 0.75, &STILL), 0.25);
    // s = 0.5 is u = 1: the second column (floor).
    assert_eq!(red(&t, &s, 0.5, 0.0, &STILL), 1.0);
    // Repeat: s = 1.25 is s = 0.25; clamp: column 1.
    assert_eq!(red(&t, &s, 1.25, 0.25, &STILL), 0.0);
    assert_eq!(red(&t, &sampler(Filter::Nearest, Wrap::ClampToEdge), 1.25, 0.25, &STILL), 1.0);
}

#[test]
fn bilinear_weights_are_gl_s() {
    let t = two_by_two();
    let s = sampler(Filter::Bilinear, Wrap::Repeat);
    // Centre: u - 1/2 = 0.5 on both axes, the mean of the four.
    assert_eq!(red(&t, &s, 0.5, 0.5, &STILL), (0.0 + 1.0 + 0.5 + 0.25) / 4.0);
    // s = 0.375: alpha = 0.25; t = 0.5: beta = 0.5.
    // (1-a)(1-b) 0 + a(1-b) 1 + (1-a) b 0.5 + a b 0.25 = 0.125 + 0.1875 + 0.03125.
    assert_eq!(red(&t, &s, 0.375, 0.5, &STILL), 0.34375);
    // Green is 1 - red, blended with the same weights.
    assert_eq!(sample(&t, &s, 0.375, 0.5, &STILL)[1], 1.0 - 0.34375);
    // At a texel centre the texel itself.
    assert_eq!(red(&t, &s, 0.75, 0.75, &STILL), 0.25);
}

#[test]
fn wrap_modes_at_the_edge() {
    let t = two_by_two();
    // s = 0, t = 0.25: u - 1/2 = -0.5 -> i0 = -1, i1 = 0, alpha = 0.5; row 0.
    let at = |mode| red(&t, &sampler(Filter::Bilinear, mode), 0.0, 0.25, &STILL);
    assert_eq!(at(Wrap::Repeat), 0.5); // i0 -> 1: (1 + 0) / 2
    assert_eq!(at(Wrap::ClampToEdge), 0.0); // i0 -> 0
    assert_eq!(at(Wrap::MirroredRepeat), 0.0); // i0 = -1 mirrors to 0
                                               // Per axis: t wraps by its own mode.
    let mixed = Sampler { wrap_s: Wrap::ClampToEdge, wrap_t: Wrap::Repeat, ..sampler(Filter::Bilinear, Wrap::Repeat) };
    // s = 0.25 (column 0 exactly), t = 0: rows -1 -> 1 and 0, beta = 0.5: (0.5 + 0) / 2.
    assert_eq!(red(&t, &mixed, 0.25, 0.0, &STILL), 0.25);
}

#[test]
fn wrap_indices_are_gl_s_table() {
    // OpenGL 4.6 table 8.20 for size 4.
    let cases: [(i64, u32, u32, u32); 9] = [
        // (i, repeat, clamp, mirrored)
        (0, 0, 0, 0),
        (3, 3, 3, 3),
        (4, 0, 3, 3),
        (5, 1, 3, 2),
        (7, 3, 3, 0),
        (8, 0, 3, 0),
        (-1, 3, 0, 0),
        (-2, 2, 0, 1),
        (-5, 3, 0, 3),
    ];
    for (i, repeat, clamp, mirrored) in cases {
        assert_eq!(wrap(i, 4, Wrap::Repeat), repeat, "repeat {i}");
        assert_eq!(wrap(i, 4, Wrap::ClampToEdge), clamp, "clamp {i}");
        assert_eq!(wrap(i, 4, Wrap::MirroredRepeat), mirrored, "mirrored {i}");
    }
}

#[test]
fn mip_sizes_and_odd_box_weights() {
    // 5 x 3, each texel's red its column: 0 1 2 3 4.
    let texels: Vec<f32> = (0..15).map(|k| (k % 5) as f32).collect();
    let t = grey(5, 3, &texels);
    let sizes: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
    // Texel 0 of level 1 covers columns [0, 2.5): (2*0 + 2*1 + 1*2) / 5.
    assert!((t.levels[1].texel(0, 0)[0] - 0.8).abs() < 1e-6);
    // Texel 1 covers [2.5, 5): (1*2 + 2*3 + 2*4) / 5.
    assert!((t.levels[1].texel(1, 0)[0] - 3.2).abs() < 1e-6);
    // The last level is the mean of level 0.
    assert!((t.levels[2].texel(0, 0)[0] - 2.0).abs() < 1e-6);
    let t = grey(8, 2, &[0.0; 16]);
    let sizes: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(8, 2), (4, 1), (2, 1), (1, 1)]);
}

/// 4x4, red = texel index 0..15 / 16 (row by row from the bottom).
fn four_by_four() -> Texture {
    let texels: Vec<f32> = (0..16).map(|k| k as f32 / 16.0).collect();
    grey(4, 4, &texels)
}

#[test]
fn trilinear_level_from_the_larger_derivative_length() {
    let t = four_by_four();
    let s = sampler(Filter::Trilinear, Wrap::Repeat);
    // Level 1 texel (0, 0) is the mean of texels 0, 1, 4, 5: 10 / 64.
    let level1 = (0.0 + 1.0 + 4.0 + 5.0) / 64.0;
    assert_eq!(t.levels[1].texel(0, 0)[0], level1);
    // Level 2 is the mean of all: 120 / 256.
    let level2 = 120.0 / 256.0;
    assert_eq!(t.levels[2].texel(0, 0)[0], level2);
    // s = t = 0.25 is level 1's texel (0, 0) centre (u - 1/2 = 0).
    // Two texels per sample along x: rho = 2, lambda = 1: level 1 alone.
    let d = Derivatives { s_dx: 0.5, t_dx: 0.0, s_dy: 0.0, t_dy: 0.0 };
    assert_eq!(red(&t, &s, 0.25, 0.25, &d), level1);
    // The larger of the two vectors decides: y's is 4 texels, lambda = 2.
    let d = Derivatives { s_dx: 0.5, t_dx: 0.0, s_dy: 0.0, t_dy: 1.0 };
    assert_eq!(red(&t, &s, 0.25, 0.25, &d), level2);
    // The vector (2, 2) texels has length sqrt 8: lambda = 1.5 (the
    // per-component shortcut would say 1): halfway between levels 1 and 2.
    let d = Derivatives { s_dx: 0.5, t_dx: 0.5, s_dy: 0.0, t_dy: 0.0 };
    assert_eq!(red(&t, &s, 0.25, 0.25, &d), (level1 + level2) / 2.0);
    // Magnification (rho <= 1) is bilinear in level 0.
    let d = Derivatives { s_dx: 0.125, t_dx: 0.0, s_dy: 0.0, t_dy: 0.125 };
    let bilinear = red(&t, &sampler(Filter::Bilinear, Wrap::Repeat), 0.3, 0.6, &STILL);
    assert_eq!(red(&t, &s, 0.3, 0.6, &d), bilinear);
    // Beyond the last level: the last level.
    let d = Derivatives { s_dx: 100.0, t_dx: 0.0, s_dy: 0.0, t_dy: 0.0 };
    assert_eq!(red(&t, &s, 0.3, 0.6, &d), level2);
    // lambda = log2 3 between levels 1 and 2.
    let d = Derivatives { s_dx: 0.75, t_dx: 0.0, s_dy: 0.0, t_dy: 0.0 };
    let f = 3f64.log2() - 1.0;
    let expected = level1 as f64 + f * (level2 as f64 - level1 as f64);
    assert!((red(&t, &s, 0.25, 0.25, &d) as f64 - expected).abs() < 1e-6);
}

#[test]
fn anisotropic_averages_samples_along_the_major_axis() {
    // 8 x 1, red 0 in columns 0-3, 1 in 4-7; clamp.
    let t = grey(8, 1, &[0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
    let s = Sampler { anisotropy: 4, ..sampler(Filter::Trilinear, Wrap::ClampToEdge) };
    // x: 4 texels, y: 1 texel: N = 4, lambda = log2(4 / 4) = 0, level 0.
    let d = Derivatives { s_dx: 0.5, t_dx: 0.0, s_dy: 0.0, t_dy: 1.0 };
    // u = 3.6; offsets (i/5 - 1/2) 4 = -1.2, -0.4, 0.4, 1.2 texels; u - 1/2 =
    // 1.9, 2.7, 3.5, 4.3: bilinear 0, 0, 0.5, 1; mean 0.375.
    let got = red(&t, &s, 0.45, 0.5, &d);
    assert!((got - 0.375).abs() < 1e-5, "{got}");
    // Without anisotropy: lambda = 2, level 2 (2 x 1: 0, 1), u - 1/2 = 0.4: 0.4.
    let iso = Sampler { anisotropy: 1, ..s };
    let got = red(&t, &iso, 0.45, 0.5, &d);
    assert!((got - 0.4).abs() < 1e-6, "{got}");
    // A round footprint takes one sample: the isotropic value.
    let round = Derivatives { s_dx: 0.5, t_dx: 0.0, s_dy: 0.0, t_dy: 4.0 };
    assert_eq!(red(&t, &s, 0.45, 0.5, &round), red(&t, &iso, 0.45, 0.5, &round));
}

/// A deterministic stream of awkward numbers.
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let k = (self.0 >> 33) as u32;
        match k % 23 {
            0 => f32::NAN,
            1 => 1e12,
            2 => -3e9,
            3 => 0.0,
            _ => ((k >> 5) as f32 / (1u32 << 27) as f32) * 6.0 - 3.0,
        }
    }
}

#[test]
fn eight_lanes_give_the_scalar_bits() {
    let mut numbers = Numbers(7);
    let texels: Vec<[f32; 4]> = (0..(7 * 5)).map(|_| [0.0; 4].map(|_: f32| numbers.next().abs().min(1.0))).collect();
    let odd = Texture::from_linear(7, 5, texels, true).unwrap();
    let textures = [four_by_four(), odd];
    let filters = [Filter::Nearest, Filter::Bilinear, Filter::Trilinear];
    let wraps = [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat];
    let mut checked = 0;
    for texture in &textures {
        for filter in filters {
            for (k, wrap_s) in wraps.into_iter().enumerate() {
                for anisotropy in [1, 3, 16] {
                    let s = Sampler { filter, wrap_s, wrap_t: wraps[(k + 1) % 3], anisotropy };
                    for _ in 0..40 {
                        let mut lanes = || f32x8::from(std::array::from_fn::<f32, 8, _>(|_| numbers.next()));
                        let (u, v) = (lanes(), lanes());
                        let scale = f32x8::splat(0.1);
                        let d = Derivatives {
                            s_dx: lanes() * scale,
                            t_dx: lanes() * scale,
                            s_dy: lanes(),
                            t_dy: lanes() * scale,
                        };
                        let wide = sample(texture, &s, u, v, &d).map(|c| c.to_array());
                        let (u, v) = (u.to_array(), v.to_array());
                        let ds = [d.s_dx, d.t_dx, d.s_dy, d.t_dy].map(|c| c.to_array());
                        for lane in 0..8 {
                            let d1 = Derivatives {
                                s_dx: ds[0][lane],
                                t_dx: ds[1][lane],
                                s_dy: ds[2][lane],
                                t_dy: ds[3][lane],
                            };
                            let one = sample(texture, &s, u[lane], v[lane], &d1);
                            for c in 0..4 {
                                assert_eq!(one[c].to_bits(), wide[c][lane].to_bits(), "{s:?} lane {lane} channel {c}");
                                assert!(one[c].is_finite());
                            }
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(checked, 2 * 3 * 3 * 3 * 40 * 8);
    // Lanes' select is the trait's, so the f32x8 type is only a carrier here.
    let _ = <f32x8 as Lanes>::splat(0.0);
}

/// Write an 8-bit RGBA PNG (rows top first) with the `png` crate.
fn write_png(path: &std::path::Path, width: u32, height: u32, rgba: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header().unwrap().write_image_data(rgba).unwrap();
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-texture-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn png_decodes_bottom_row_first_in_linear_light() {
    let dir = scratch("png");
    let path = dir.join("a.png");
    // Top row: (128, 0, 255, 64) (0, 0, 0, 255); bottom row: (255, 10, 0, 255) (0, 0, 0, 0).
    write_png(&path, 2, 2, &[128, 0, 255, 64, 0, 0, 0, 255, 255, 10, 0, 255, 0, 0, 0, 0]);
    let t = decode::read(&path, ColorSpace::Srgb).unwrap();
    assert!(t.has_alpha);
    let table = decode::srgb_to_linear_table();
    assert_eq!(t.levels[0].texel(0, 0), [1.0, table[10], 0.0, 1.0]);
    assert_eq!(t.levels[0].texel(0, 1), [table[128], 0.0, 1.0, 64.0 / 255.0]);
    let linear = decode::read(&path, ColorSpace::Linear).unwrap();
    assert_eq!(linear.levels[0].texel(0, 1), [128.0 / 255.0, 0.0, 1.0, 64.0 / 255.0]);
    // The mip filter works in linear light: level 1 red is the mean of the linear values.
    let mean = (1.0f64 + table[128] as f64) / 4.0;
    assert!((t.levels[1].texel(0, 0)[0] as f64 - mean).abs() < 1e-7);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_shared_file_is_decoded_once() {
    let dir = scratch("cache");
    write_png(&dir.join("a.png"), 1, 1, &[1, 2, 3, 4]);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let mut table = TextureTable::default();
    let a = table.load(&dir.join("a.png"), ColorSpace::Srgb, Sampler::default(), UvTransform::default()).unwrap();
    let b =
        table.load(&dir.join("sub/../a.png"), ColorSpace::Srgb, Sampler::default(), UvTransform::default()).unwrap();
    assert_ne!(a, b);
    assert!(Arc::ptr_eq(&table.get(a).texture, &table.get(b).texture));
    assert_eq!(table.cache.reads(), 1);
    // Another colour space is another decode.
    table.load(&dir.join("a.png"), ColorSpace::Linear, Sampler::default(), UvTransform::default()).unwrap();
    assert_eq!(table.cache.reads(), 2);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_files_are_one_line_naming_them() {
    let dir = scratch("bad");
    let missing = dir.join("missing.png");
    let err = decode::read(&missing, ColorSpace::Srgb).unwrap_err();
    assert_eq!(err.to_string(), format!("{}: no such file", missing.display()));
    assert_eq!(err.kind(), crate::ErrorKind::NotFound);
    let junk = dir.join("junk.png");
    std::fs::write(&junk, b"not an image at all").unwrap();
    let err = decode::read(&junk, ColorSpace::Srgb).unwrap_err();
    assert_eq!(err.to_string(), format!("{}: not a PNG or JPEG image", junk.display()));
    // A truncated PNG: the header only.
    let truncated = dir.join("truncated.png");
    write_png(&dir.join("whole.png"), 4, 4, &[7; 64]);
    let bytes = std::fs::read(dir.join("whole.png")).unwrap();
    std::fs::write(&truncated, &bytes[..40]).unwrap();
    let err = decode::read(&truncated, ColorSpace::Srgb).unwrap_err().to_string();
    assert!(err.starts_with(&format!("{}: cannot decode image: ", truncated.display())), "{err}");
    assert!(!err.contains('\n'));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn scene_file_maps_load_once_and_name_their_key() {
    let dir = scratch("scene");
    write_png(&dir.join("wood.png"), 2, 1, &[255, 255, 255, 255, 0, 0, 0, 255]);
    let text = r#"
[materials.a]
map_diffuse = "wood.png"
texture_filter = "nearest"
texture_wrap = ["clamp-to-edge", "mirrored-repeat"]
anisotropy = 4
[materials.b]
map_diffuse = "wood.png"
map_ambient = "wood.png"
map_bump = "wood.png"
[[objects]]
shape = "sphere"
material = "a"
[[objects]]
shape = "cube"
material = "b"
"#;
    let source = dir.join("s.toml");
    let scene = crate::scene::parse_toml(text, &source, &dir).unwrap();
    // One decode per colour space: the bump map is linear data.
    assert_eq!(scene.textures.cache.reads(), 2);
    let a = scene.objects[0].materials[0].maps;
    let map = scene.textures.get(a.diffuse.unwrap());
    assert_eq!(
        map.sampler,
        Sampler { filter: Filter::Nearest, wrap_s: Wrap::ClampToEdge, wrap_t: Wrap::MirroredRepeat, anisotropy: 4 }
    );
    assert_eq!(map.texture.size(), (2, 1));
    let b = scene.objects[1].materials[0].maps;
    assert!(Arc::ptr_eq(&scene.textures.get(b.diffuse.unwrap()).texture, &map.texture));
    assert!(b.ambient.is_some() && b.bump.is_some() && b.specular.is_none());
    assert_eq!(scene.textures.get(b.diffuse.unwrap()).sampler, Sampler::default());

    let missing = text.replace("map_ambient = \"wood.png\"", "map_ambient = \"gone.png\"");
    let err = crate::scene::parse_toml(&missing, &source, &dir).unwrap_err().to_string();
    assert_eq!(
        err,
        // Line 9: the text's first line is empty.
        format!("{}:9: materials.b.map_ambient: {}: no such file", source.display(), dir.join("gone.png").display())
    );
    let bad = text.replace("anisotropy = 4", "anisotropy = 17");
    let err = crate::scene::parse_toml(&bad, &source, &dir).unwrap_err().to_string();
    assert!(err.contains("anisotropy") && err.contains("1..=16"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn obj_maps_resolve_through_the_scene_and_missing_ones_name_the_material() {
    let dir = scratch("objmaps");
    write_png(&dir.join("t.png"), 1, 1, &[10, 20, 30, 255]);
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n",
    )
    .unwrap();
    std::fs::write(dir.join("m.mtl"), "newmtl a\nmap_Kd t.png\nnewmtl b\nmap_Kd t.png\nmap_Ks t.png\n").unwrap();
    let text = "[[objects]]\nmesh = \"m.obj\"\n";
    let source = dir.join("s.toml");
    let scene = crate::scene::parse_toml(text, &source, &dir).unwrap();
    assert_eq!(scene.textures.cache.reads(), 1);
    let m = &scene.objects[0].materials;
    assert!(m[0].maps.diffuse.is_some() && m[1].maps.diffuse.is_some() && m[1].maps.specular.is_some());
    let texel = scene.textures.get(m[0].maps.diffuse.unwrap()).texture.levels[0].texel(0, 0);
    let table = decode::srgb_to_linear_table();
    assert_eq!(texel, [table[10], table[20], table[30], 1.0]);
    std::fs::write(dir.join("m.mtl"), "newmtl a\nmap_Kd t.png\nnewmtl b\nKd 1 1 1\nmap_Ks -clamp on gone 1.png\n")
        .unwrap();
    let err = crate::scene::parse_toml(text, &source, &dir).unwrap_err().to_string();
    assert_eq!(
        err,
        format!(
            "{}:5: material `b`: map_Ks {}: no such file",
            dir.join("m.mtl").display(),
            dir.join("gone 1.png").display()
        )
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// A unit-square quad of side 2 facing +z with texture coordinates 0..1,
/// seen head-on by an orthographic camera that it fills, at `size x size`
/// pixels, lit by an ambient light of 1 with `k_a = 1` and no diffuse: each
/// pixel is `k_a` times the sampled texel.
fn textured_quad(texture: Texture, sampler: Sampler, size: u32, perspective: bool) -> Vec<f32> {
    use crate::{Light, Material};
    use glam::Vec3;
    lit_quad(texture, sampler, size, perspective, vec![Light::Ambient { color: Vec3::ONE }], |id| {
        let mut material = Material { ambient: Vec3::ONE, diffuse: Vec3::ZERO, ..Material::default() };
        material.maps.ambient = Some(id);
        material
    })
}

/// The quad of [`textured_quad`] with `lights` and the material that
/// `material` makes of the texture's id.
fn lit_quad(
    texture: Texture,
    sampler: Sampler,
    size: u32,
    perspective: bool,
    lights: Vec<crate::Light>,
    material: impl FnOnce(super::TextureId) -> crate::Material,
) -> Vec<f32> {
    use crate::{Camera, Mesh, Object, Projection, RenderOptions, Scene};
    use glam::{Mat4, Vec2, Vec3};
    let mesh = Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        texcoords: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    };
    let mut scene = Scene::default();
    let id = scene.textures.add(TextureMap { sampler, ..TextureMap::new(Arc::new(texture)) }).unwrap();
    scene.objects.push(Object::new("quad", Arc::new(mesh), material(id), Mat4::IDENTITY));
    scene.lights = lights;
    scene.image.width = size;
    scene.image.height = size;
    scene.camera = Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: if perspective {
            Projection::Perspective { fov_y_deg: 2.0 * (1.0f32 / 5.0).atan().to_degrees() }
        } else {
            Projection::Orthographic { height: 2.0 }
        },
        near: 1.0,
        far: 10.0,
    };
    crate::render(&scene, &RenderOptions::default()).unwrap().color
}

#[test]
fn a_lit_checker_is_the_texels_times_the_lighting() {
    use crate::light::{DirectionalLight, LightColor};
    use crate::{Light, Material};
    use glam::Vec3;
    // 2x2 RGB checker, bottom row first.
    let texels = [[1.0, 0.5, 0.25, 1.0], [0.25, 1.0, 0.5, 1.0], [0.5, 0.25, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0]];
    let t = Texture::from_linear(2, 2, texels.to_vec(), false).unwrap();
    let lights = vec![
        Light::Ambient { color: Vec3::splat(0.25) },
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::NEG_Z,
            color: LightColor { ambient: Vec3::ZERO, diffuse: Vec3::splat(0.8), specular: Vec3::splat(0.5) },
        }),
    ];
    // map_Kd = map_Ka (GL_MODULATE), k_s untextured, shininess 0 so that
    // the specular factor (N.H)^0 is 1 wherever N.L > 0.
    let color = lit_quad(t, sampler(Filter::Nearest, Wrap::Repeat), 4, false, lights, |id| {
        let mut m = Material {
            ambient: Vec3::ONE,
            diffuse: Vec3::splat(0.5),
            specular: Vec3::splat(0.2),
            shininess: 0.0,
            ..Material::default()
        };
        m.maps.ambient = Some(id);
        m.maps.diffuse = Some(id);
        m
    });
    // By hand: texel * (k_a I_a + k_d D N.L) + k_s S = texel * (0.25 + 0.5 * 0.8) + 0.2 * 0.5.
    for y in 0..4 {
        for x in 0..4 {
            // Image row 0 is the top: texture row 1.
            let texel = texels[(1 - y / 2) * 2 + x / 2];
            for c in 0..3 {
                let expected = texel[c] * 0.65 + 0.1;
                let got = color[(y * 4 + x) * 4 + c];
                assert!((got - expected).abs() < 1e-6, "pixel {x}, {y}, channel {c}: {got} vs {expected}");
            }
        }
    }
}

#[test]
fn a_textured_quad_shows_its_texels() {
    // 2x2: bottom row 0.1 0.2, top row 0.3 0.4 (red; green 1 - red).
    let t = grey(2, 2, &[0.1, 0.2, 0.3, 0.4]);
    let color = textured_quad(t, sampler(Filter::Nearest, Wrap::Repeat), 4, false);
    let red = |x: usize, y: usize| color[(y * 4 + x) * 4];
    // Image row 0 is the top: t = 0.875, the texture's top row.
    let expected = [[0.3, 0.3, 0.4, 0.4], [0.3, 0.3, 0.4, 0.4], [0.1, 0.1, 0.2, 0.2], [0.1, 0.1, 0.2, 0.2]];
    for (y, row) in expected.iter().enumerate() {
        for (x, &e) in row.iter().enumerate() {
            assert_eq!(red(x, y), e, "pixel {x}, {y}");
            assert_eq!(color[(y * 4 + x) * 4 + 1], 1.0 - e);
        }
    }
    // Bilinear at pixel centres u = 0.125.. of a 2x2: u - 1/2 = -0.25, 0.25, 0.75, 1.25 (repeat).
    let t = grey(2, 2, &[0.1, 0.2, 0.3, 0.4]);
    let color = textured_quad(t, sampler(Filter::Bilinear, Wrap::ClampToEdge), 4, false);
    // Bottom image row: v - 1/2 = 0.25 - 0.5 < 0 -> clamped to row 0 on both taps? v = 0.125*2 - 0.5 = -0.25:
    // rows -1 -> 0 and 0, so row 0 only; columns: u - 1/2 = -0.25 -> 0.1; 0.25 -> 0.1 + 0.25 * 0.1.
    let got = color[(3 * 4 + 1) * 4];
    assert!((got - 0.125).abs() < 1e-6, "{got}");
    assert!((color[(3 * 4) * 4] - 0.1).abs() < 1e-6);
}

#[test]
fn perspective_texture_coordinates_and_exact_derivatives() {
    // Head-on perspective view of the same quad: the plane is parallel to the
    // image, so s is affine in x and ds/dx is exactly 1/size per pixel:
    // with a 64-texel-wide texture at 16 pixels, rho = 4, lambda = 2: level 2
    // (16 texels) read at texel centres, so each pixel is one level-2 texel.
    let texels: Vec<f32> = (0..64 * 64).map(|k| ((k % 64) / 4) as f32 / 16.0).collect();
    let t = grey(64, 64, &texels);
    let color = textured_quad(t, sampler(Filter::Trilinear, Wrap::Repeat), 16, true);
    for x in 0..16 {
        let got = color[(8 * 16 + x) * 4];
        assert!((got - x as f32 / 16.0).abs() < 1e-5, "pixel {x}: {got}");
    }
}

#[test]
fn gltf_texture_transform_in_gl_coordinates() {
    // KHR_texture_transform in glTF's own (u, v), v down, written out from
    // the extension with the rotation matrix of KhronosGroup/glTF#1563
    // (rows [cos, sin], [-sin, cos]; the README's GLSL listing is its
    // transpose), in f64; glint stores (s, t) = (u, 1 - v).
    let gltf = |(u, v): (f64, f64), offset: [f64; 2], r: f64, scale: [f64; 2]| {
        let (u, v) = (u * scale[0], v * scale[1]);
        (r.cos() * u + r.sin() * v + offset[0], -r.sin() * u + r.cos() * v + offset[1])
    };
    let cases = [
        ([0.0, 0.0], 0.0, [1.0, 1.0]),
        ([0.5, 0.25], 0.0, [1.0, 1.0]),
        ([0.0, 0.0], std::f64::consts::FRAC_PI_8, [1.0, 1.0]),
    ];
    let cases = cases.into_iter().chain([([0.3, -0.2], 1.1, [1.5, 0.5]), ([-0.5, 1.0], -2.0, [2.0, -1.0])]);
    for (offset, r, scale) in cases {
        let m = UvTransform::gltf(offset.map(|x| x as f32), r as f32, scale.map(|x| x as f32));
        for uv in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.25, 0.75), (2.0, -1.5)] {
            let (u, v) = gltf(uv, offset, r as f32 as f64, scale);
            let st = m.apply(glam::Vec2::new(uv.0 as f32, (1.0 - uv.1) as f32));
            assert!((f64::from(st.x) - u).abs() < 1e-5, "{offset:?} {r} {scale:?} {uv:?}: s {} vs {u}", st.x);
            assert!(
                (f64::from(st.y) - (1.0 - v)).abs() < 1e-5,
                "{offset:?} {r} {scale:?} {uv:?}: t {} vs {}",
                st.y,
                1.0 - v
            );
        }
    }
    // A quarter turn: (u, v) -> (v, -u), so glTF's u axis maps onto -v: the
    // point a quarter of the way along u reads v' = -0.25 (t = 1.25).
    let quarter = UvTransform::gltf([0.0, 0.0], std::f32::consts::FRAC_PI_2, [1.0, 1.0]);
    let st = quarter.apply(glam::Vec2::new(0.25, 1.0));
    assert!((st - glam::Vec2::new(0.0, 1.25)).abs().max_element() < 1e-6, "{st}");
    assert!(UvTransform::scale_offset(glam::Vec2::new(2.0, 3.0), glam::Vec2::ZERO).is_axis_aligned());
    assert!(!quarter.is_axis_aligned());
}

#[test]
fn a_rotated_map_reads_the_rotated_texel_and_footprint() {
    // A rotated map samples the image at the transformed coordinates, with
    // the derivatives through the linear part: the same as sampling the
    // transformed point directly with hand-transformed derivatives.
    let texture = Arc::new(four_by_four());
    let mut map = TextureMap::new(texture.clone());
    map.sampler = sampler(Filter::Trilinear, Wrap::Repeat);
    map.transform = UvTransform::gltf([0.1, 0.2], 0.7, [1.5, 2.0]);
    let a = map.transform.linear;
    let d = Derivatives { s_dx: 0.3, t_dx: 0.05, s_dy: -0.02, t_dy: 0.4 };
    for (s, t) in [(0.1, 0.2), (0.6, 0.9), (1.3, -0.4)] {
        let st = map.transform.apply(glam::Vec2::new(s, t));
        let dx = a * glam::Vec2::new(d.s_dx, d.t_dx);
        let dy = a * glam::Vec2::new(d.s_dy, d.t_dy);
        let want =
            sample(&texture, &map.sampler, st.x, st.y, &Derivatives { s_dx: dx.x, t_dx: dx.y, s_dy: dy.x, t_dy: dy.y });
        let got = super::sample::sample_map(&map, s, t, &d);
        for k in 0..4 {
            assert!((got[k] - want[k]).abs() < 1e-5, "{s} {t}: {got:?} vs {want:?}");
        }
    }
}
