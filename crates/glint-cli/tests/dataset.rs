//! End-to-end tests of `glint dataset`: the written cameras put a known
//! world point where glint draws it (projected here by hand from the
//! written matrices, the object's normalisation computed here from the
//! vertices written), transforms.json's intrinsics agree with each other and
//! with the field of view, a rerun renders nothing, a deleted file is
//! rendered again to the same bytes, and a corrupt mesh among good ones is
//! one error line while the others complete.

use std::fs::File;
use std::path::Path;
use std::process::Command;

struct Run {
    status: Option<i32>,
    stderr: String,
}

fn glint(dir: &Path, args: &[&str]) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_glint")).args(args).current_dir(dir).output().expect("run glint");
    Run { status: output.status.code(), stderr: String::from_utf8_lossy(&output.stderr).into_owned() }
}

/// The vertices and triangles of a UV sphere (`segments` around, `rings`
/// pole to pole), counter-clockwise from outside.
/// Vertices and triangles (0-based corner indices).
type Part = (Vec<[f64; 3]>, Vec<[usize; 3]>);

fn sphere(centre: [f64; 3], r: f64, segments: usize, rings: usize) -> Part {
    let mut v = Vec::new();
    for i in 0..=rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            v.push([
                centre[0] + r * theta.sin() * phi.cos(),
                centre[1] + r * theta.cos(),
                centre[2] + r * theta.sin() * phi.sin(),
            ]);
        }
    }
    let mut t = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let a = i * segments + j;
            let b = i * segments + (j + 1) % segments;
            let (c, d) = (a + segments, b + segments);
            t.push([a, b, c]);
            t.push([b, d, c]);
        }
    }
    (v, t)
}

fn write_obj(path: &Path, parts: &[Part]) -> Vec<[f64; 3]> {
    let mut text = String::new();
    let mut all = Vec::new();
    for (v, t) in parts {
        let base = all.len();
        for p in v {
            text.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
        for f in t {
            text.push_str(&format!("f {} {} {}\n", base + f[0] + 1, base + f[1] + 1, base + f[2] + 1));
        }
        all.extend_from_slice(v);
    }
    std::fs::write(path, text).unwrap();
    // What the OBJ reader will read back: the printed numbers.
    all.iter().map(|p| p.map(|c| format!("{c}").parse::<f32>().unwrap() as f64)).collect()
}

fn read_png(path: &Path) -> (u32, u32, png::ColorType, Vec<u8>) {
    let decoder = png::Decoder::new(File::open(path).expect("open png"));
    let mut reader = decoder.read_info().expect("png header");
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).expect("png data");
    buffer.truncate(info.buffer_size());
    (info.width, info.height, info.color_type, buffer)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("parse json")
}

#[test]
fn written_cameras_project_sphere_centres_onto_the_rendered_mask() {
    let dir = tempfile::tempdir().unwrap();
    let centres = [[1.0, 0.0, 0.0], [-1.0, 0.5, 0.3]];
    let r = 0.1;
    let vertices =
        write_obj(&dir.path().join("two.obj"), &[sphere(centres[0], r, 48, 24), sphere(centres[1], r, 48, 24)]);
    let run = glint(
        dir.path(),
        &[
            "dataset",
            "two.obj",
            "-o",
            "out",
            "--views",
            "8",
            "--pattern",
            "random",
            "--seed",
            "5",
            "--size",
            "200x150",
            "--samples",
            "2",
            "--passes",
            "rgb,mask",
            "--cameras",
            "nerf,bop",
            "-q",
        ],
    );
    assert_eq!(run.status, Some(0), "{}", run.stderr);

    // The normalisation by hand: the box centre to the origin, half the
    // diagonal to 1.
    let lo = (0..3).map(|k| vertices.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min)).collect::<Vec<_>>();
    let hi = (0..3).map(|k| vertices.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max)).collect::<Vec<_>>();
    let centre: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let radius = 0.5 * (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let world: Vec<[f64; 3]> = centres.iter().map(|c| [0, 1, 2].map(|k| (c[k] - centre[k]) / radius)).collect();

    let t = json(&dir.path().join("out/two/transforms.json"));
    let (fx, fy, cx, cy) = (
        t["fl_x"].as_f64().unwrap(),
        t["fl_y"].as_f64().unwrap(),
        t["cx"].as_f64().unwrap(),
        t["cy"].as_f64().unwrap(),
    );
    let bop_cameras = json(&dir.path().join("out/two/scene_camera.json"));
    let bop_gt = json(&dir.path().join("out/two/scene_gt.json"));
    let mut checked = 0;
    for (index, frame) in t["frames"].as_array().unwrap().iter().enumerate() {
        let m: Vec<Vec<f64>> = serde_json::from_value(frame["transform_matrix"].clone()).unwrap();
        // OpenGL camera-to-world: camera coordinates are the dot products
        // of (p - eye) with the columns; the camera looks down -z, +y up.
        let project = |p: &[f64; 3]| {
            let d = [p[0] - m[0][3], p[1] - m[1][3], p[2] - m[2][3]];
            let c: Vec<f64> = (0..3).map(|j| (0..3).map(|i| m[i][j] * d[i]).sum()).collect();
            (cx + fx * c[0] / -c[2], cy - fy * c[1] / -c[2])
        };
        let projected: Vec<(f64, f64)> = world.iter().map(project).collect();
        // BOP: the file's frame and units (taken as mm), OpenCV's axes and
        // pixel centres (at integers), x_cam = R p + t; camera and pose
        // agree (one object, its frame the world's).
        let (camera, pose) = (&bop_cameras[index.to_string()], &bop_gt[index.to_string()][0]);
        let v = |value: &serde_json::Value| -> Vec<f64> { serde_json::from_value(value.clone()).unwrap() };
        let (k, r, tr) = (v(&camera["cam_K"]), v(&camera["cam_R_w2c"]), v(&camera["cam_t_w2c"]));
        assert_eq!(
            (v(&pose["cam_R_m2c"]), v(&pose["cam_t_m2c"]), pose["obj_id"].as_u64()),
            (r.clone(), tr.clone(), Some(1))
        );
        assert!((camera["depth_scale"].as_f64().unwrap() - radius * 1e-4).abs() < 1e-6 * radius);
        for (c, p) in centres.iter().zip(&projected) {
            let x: Vec<f64> = (0..3).map(|i| (0..3).map(|j| r[3 * i + j] * c[j]).sum::<f64>() + tr[i]).collect();
            let (u, w) = (k[0] * x[0] / x[2] + k[2], k[4] * x[1] / x[2] + k[5]);
            assert!((u + 0.5 - p.0).abs() < 1e-3 && (w + 0.5 - p.1).abs() < 1e-3, "BOP ({u}, {w}), NeRF {p:?}");
        }
        let apart = (projected[0].0 - projected[1].0).hypot(projected[0].1 - projected[1].1);
        if apart < 40.0 {
            continue; // the spheres overlap in the picture
        }
        let mask = dir.path().join("out/two").join(frame["mask_path"].as_str().unwrap());
        let (w, h, kind, bytes) = read_png(&mask);
        assert_eq!((w, h, kind), (200, 150, png::ColorType::Grayscale));
        // Each covered pixel goes to the nearer projected centre; the
        // coverage-weighted centroid of pixel centres (x + 0.5, y + 0.5).
        let mut sums = [[0.0f64; 3]; 2];
        for y in 0..h as usize {
            for x in 0..w as usize {
                let a = f64::from(bytes[y * w as usize + x]) / 255.0;
                if a == 0.0 {
                    continue;
                }
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let k = usize::from(
                    (px - projected[1].0).hypot(py - projected[1].1) < (px - projected[0].0).hypot(py - projected[0].1),
                );
                sums[k][0] += a * px;
                sums[k][1] += a * py;
                sums[k][2] += a;
            }
        }
        for k in 0..2 {
            assert!(sums[k][2] > 20.0, "sphere {k} barely visible: {frame}");
            let (mx, my) = (sums[k][0] / sums[k][2], sums[k][1] / sums[k][2]);
            let off = (mx - projected[k].0).hypot(my - projected[k].1);
            assert!(off < 0.3, "sphere {k}: mask centroid ({mx}, {my}), projected {:?}, {off} px", projected[k]);
        }
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} views had the spheres apart");
    // The colour picture is RGBA 8-bit of the same size.
    let (w, h, kind, _) = read_png(&dir.path().join("out/two/images/0000.png"));
    assert_eq!((w, h, kind), (200, 150, png::ColorType::Rgba));
}

#[test]
fn transforms_json_intrinsics_agree_with_the_field_of_view() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 12, 6)]);
    let run = glint(
        dir.path(),
        &[
            "dataset",
            "ball.obj",
            "-o",
            "out",
            "--views",
            "3",
            "--size",
            "160x120",
            "--samples",
            "1",
            "--fov",
            "50",
            "-q",
        ],
    );
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let t = json(&dir.path().join("out/ball/transforms.json"));
    let fl_x = t["fl_x"].as_f64().unwrap();
    // fl = (h / 2) / tan(fov_y / 2) = 60 / tan(25 degrees).
    assert!((fl_x - 60.0 / 25f64.to_radians().tan()).abs() < 1e-9, "{fl_x}");
    assert_eq!(t["fl_y"].as_f64().unwrap(), fl_x);
    assert_eq!((t["w"].as_u64(), t["h"].as_u64()), (Some(160), Some(120)));
    assert_eq!((t["cx"].as_f64(), t["cy"].as_f64()), (Some(80.0), Some(60.0)));
    let angle_x = t["camera_angle_x"].as_f64().unwrap();
    assert!((angle_x - 2.0 * (160.0 / (2.0 * fl_x)).atan()).abs() < 1e-12);
    let frames = t["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    // nerfstudio's paths, with extensions, relative to the object folder.
    assert_eq!(frames[1]["file_path"], "images/0001.png");
    assert_eq!(frames[1]["depth_file_path"], "depth/0001.exr");
    assert_eq!(frames[1]["normal_file_path"], "normals/0001.exr");
    assert_eq!(frames[1]["mask_path"], "masks/0001.png");
    for f in frames {
        for key in ["file_path", "depth_file_path", "normal_file_path", "mask_path"] {
            assert!(dir.path().join("out/ball").join(f[key].as_str().unwrap()).is_file(), "{key}");
        }
        // The rotation part is orthonormal; the eye is outside the sphere.
        let m: Vec<Vec<f64>> = serde_json::from_value(f["transform_matrix"].clone()).unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let dot: f64 = (0..3).map(|i| m[i][a] * m[i][b]).sum();
                assert!((dot - f64::from(u8::from(a == b))).abs() < 1e-5);
            }
        }
        assert!((m[0][3].powi(2) + m[1][3].powi(2) + m[2][3].powi(2)).sqrt() > 1.0);
    }
    // COLMAP: one shared camera, two lines per image, no points.
    let cameras = std::fs::read_to_string(dir.path().join("out/ball/sparse/0/cameras.txt")).unwrap();
    let data: Vec<&str> = cameras.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(data.len(), 1);
    assert!(data[0].starts_with("1 PINHOLE 160 120 "), "{}", data[0]);
    let points = std::fs::read_to_string(dir.path().join("out/ball/sparse/0/points3D.txt")).unwrap();
    assert!(points.lines().all(|l| l.starts_with('#')));
    // The resolved config is in OUT and reads back.
    let config = std::fs::read_to_string(dir.path().join("out/config.toml")).unwrap();
    assert!(config.contains("views = 3") && config.contains("width = 160"), "{config}");
}

#[test]
fn a_rerun_renders_nothing_and_a_lost_file_comes_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 12, 6)]);
    let args = ["dataset", "ball.obj", "-o", "out", "--views", "4", "--size", "48", "--samples", "1", "-q"];
    let first = glint(dir.path(), &args);
    assert_eq!(first.status, Some(0), "{}", first.stderr);
    assert!(first.stderr.contains("4 views rendered, 0 already there"), "{}", first.stderr);
    let again = glint(dir.path(), &args);
    assert_eq!(again.status, Some(0));
    assert!(again.stderr.contains("1 done (1 already complete)"), "{}", again.stderr);
    assert!(again.stderr.contains("0 views rendered"), "{}", again.stderr);

    // Lose two files and the done record: only that view is rendered again,
    // to the same bytes.
    let object = dir.path().join("out/ball");
    let png = std::fs::read(object.join("images/0002.png")).unwrap();
    let exr = std::fs::read(object.join("depth/0002.exr")).unwrap();
    std::fs::remove_file(object.join("images/0002.png")).unwrap();
    std::fs::remove_file(object.join("depth/0002.exr")).unwrap();
    std::fs::remove_file(object.join("done.json")).unwrap();
    let third = glint(dir.path(), &args);
    assert_eq!(third.status, Some(0));
    assert!(third.stderr.contains("1 views rendered, 3 already there"), "{}", third.stderr);
    assert_eq!(std::fs::read(object.join("images/0002.png")).unwrap(), png);
    assert_eq!(std::fs::read(object.join("depth/0002.exr")).unwrap(), exr);

    // Another config into the same OUT is refused, naming the file.
    let other = glint(dir.path(), &["dataset", "ball.obj", "-o", "out", "--views", "5", "-q"]);
    assert_eq!(other.status, Some(2));
    assert!(other.stderr.contains("config.toml") && other.stderr.contains("another config"), "{}", other.stderr);
    // The run log has one line per object and run.
    let log = std::fs::read_to_string(dir.path().join("out/log.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 3);
}

#[test]
fn a_corrupt_mesh_is_one_line_and_the_others_complete() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("sub")).unwrap();
    write_obj(&models.join("a.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 8, 4)]);
    write_obj(&models.join("sub/c.obj"), &[sphere([2.0, 0.0, 0.0], 0.5, 8, 4)]);
    std::fs::write(models.join("b.obj"), "v 0 0 0\nv 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(models.join("notes.txt"), "not a mesh").unwrap();
    let run =
        glint(dir.path(), &["dataset", "models", "-o", "out", "--views", "2", "--size", "32", "--samples", "1", "-q"]);
    assert_eq!(run.status, Some(2), "{}", run.stderr);
    let errors: Vec<&str> = run.stderr.lines().filter(|l| l.starts_with("glint: error:")).collect();
    assert_eq!(errors.len(), 1, "{}", run.stderr);
    assert!(errors[0].contains("b.obj:2"), "{}", errors[0]);
    assert!(run.stderr.contains("3 objects: 2 done (0 already complete), 1 failed"), "{}", run.stderr);
    for id in ["a", "sub_c"] {
        assert!(dir.path().join("out").join(id).join("done.json").is_file(), "{id}");
        assert!(dir.path().join("out").join(id).join("images/0001.png").is_file(), "{id}");
    }
    assert!(!dir.path().join("out/b/done.json").exists());
    // The glob and a manifest name the same objects.
    let glob = glint(
        dir.path(),
        &["dataset", "models/**/*.obj", "-o", "out", "--views", "2", "--size", "32", "--samples", "1", "-q"],
    );
    assert!(glob.stderr.contains("3 objects: 2 done (2 already complete), 1 failed"), "{}", glob.stderr);
    std::fs::write(dir.path().join("list.csv"), "path,id\nmodels/a.obj,first\n").unwrap();
    let csv = glint(dir.path(), &["dataset", "list.csv", "-o", "out2", "--size", "32", "--views", "1", "-q"]);
    assert_eq!(csv.status, Some(0), "{}", csv.stderr);
    assert!(dir.path().join("out2/first/done.json").is_file());
}

#[test]
fn every_png_compression_level_writes_the_same_pixels() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 16, 8)]);
    let levels = ["fast", "balanced", "best"];
    for level in levels {
        let out = format!("out_{level}");
        let mut args = vec!["dataset", "ball.obj", "-o", &out, "--views", "2", "--size", "64", "-q"];
        args.extend(["--passes", "rgb,mask,depth16", "--png-compression", level]);
        let run = glint(dir.path(), &args);
        assert_eq!(run.status, Some(0), "{}", run.stderr);
    }
    for name in ["images/0001.png", "masks/0001.png", "depth16/0001.png"] {
        let at = |level: &str| dir.path().join(format!("out_{level}/ball")).join(name);
        let [fast, balanced, best] = levels.map(|l| read_png(&at(l)));
        assert_eq!(fast, balanced, "{name}");
        assert_eq!(fast, best, "{name}");
        // The levels are not one encoder under three names.
        let bytes = levels.map(|l| std::fs::read(at(l)).unwrap());
        assert!(bytes[0] != bytes[1] && bytes[1].len() <= bytes[0].len(), "{name}");
    }
    // The default level is not written to the config (folders written
    // before it existed resume), the others are.
    assert!(!std::fs::read_to_string(dir.path().join("out_fast/config.toml")).unwrap().contains("png_compression"));
    assert!(std::fs::read_to_string(dir.path().join("out_best/config.toml"))
        .unwrap()
        .contains("png_compression = \"best\""));
    let bad = glint(dir.path(), &["dataset", "ball.obj", "-o", "x", "--png-compression", "fastest"]);
    assert_eq!(bad.status, Some(2));
    assert!(bad.stderr.contains("--png-compression") && bad.stderr.contains("\"fastest\""), "{}", bad.stderr);
}

#[test]
fn a_file_that_cannot_be_written_fails_its_object_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 12, 6)]);
    // A folder where view 2's mask goes: the writer thread cannot put the
    // file there.
    std::fs::create_dir_all(dir.path().join("out/ball/masks/0002.png")).unwrap();
    let args = ["dataset", "ball.obj", "-o", "out", "--views", "5", "--size", "32", "--samples", "1", "-q"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(2), "{}", run.stderr);
    let errors: Vec<&str> = run.stderr.lines().filter(|l| l.starts_with("glint: error:")).collect();
    assert_eq!(errors.len(), 1, "{}", run.stderr);
    assert!(errors[0].contains("0002.png"), "{}", errors[0]);
    let object = dir.path().join("out/ball");
    assert!(!object.join("done.json").exists());
    assert!(object.join("images/0000.png").is_file() && object.join("masks/0001.png").is_file());
    // Once the way is clear, a rerun completes the object.
    std::fs::remove_dir(object.join("masks/0002.png")).unwrap();
    let again = glint(dir.path(), &args);
    assert_eq!(again.status, Some(0), "{}", again.stderr);
    assert!(object.join("done.json").is_file() && object.join("masks/0002.png").is_file());
}

#[test]
fn random_lights_are_drawn_per_view_within_their_ranges_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 16, 8)]);
    let base = ["dataset", "ball.obj", "--views", "6", "--size", "48", "--samples", "1", "-q", "--passes", "rgb"];
    let mut args = base.to_vec();
    args.extend(["-o", "out", "--lights", "random", "--light-count", "2,3", "--light-spread", "50"]);
    args.extend(["--light-intensity", "0.5,0.8", "--light-tint", "0.25"]);
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let object = dir.path().join("out/ball");
    let lights = json(&object.join("lights.json"));
    let transforms = json(&object.join("transforms.json"));
    let views = lights["views"].as_array().unwrap();
    assert_eq!(views.len(), 6);
    let mut counts = Vec::new();
    for (k, view) in views.iter().enumerate() {
        assert_eq!(view["file_path"], format!("images/{k:04}.png"));
        let frame = &transforms["frames"][k]["transform_matrix"];
        // The eye of camera-to-world's translation, seen from the centre.
        let eye: Vec<f64> = (0..3).map(|r| frame[r][3].as_f64().unwrap()).collect();
        let len = eye.iter().map(|e| e * e).sum::<f64>().sqrt();
        let list = view["lights"].as_array().unwrap();
        assert_eq!(list[0]["type"], "ambient");
        counts.push(list.len() - 1);
        for light in &list[1..] {
            assert_eq!(light["type"], "directional");
            let d: Vec<f64> = (0..3).map(|i| light["direction"][i].as_f64().unwrap()).collect();
            let cos = -(0..3).map(|i| d[i] * eye[i]).sum::<f64>() / len;
            assert!(cos >= 50f64.to_radians().cos() - 1e-5, "view {k}: {cos}");
            let c: Vec<f64> = (0..3).map(|i| light["color"][i].as_f64().unwrap()).collect();
            let (lo, hi) = (c.iter().cloned().fold(f64::MAX, f64::min), c.iter().cloned().fold(0.0, f64::max));
            assert!(hi <= 0.8 + 1e-6 && lo >= 0.75 * 0.5 - 1e-6 && lo >= 0.75 * hi - 1e-6, "view {k}: {c:?}");
        }
    }
    assert!(counts.iter().all(|n| (2..=3).contains(n)), "{counts:?}");
    // A view rendered again after a loss is lit as before (the draw is the
    // seed's, the object's and the view's, not the run's).
    let png = std::fs::read(object.join("images/0004.png")).unwrap();
    std::fs::remove_file(object.join("images/0004.png")).unwrap();
    std::fs::remove_file(object.join("done.json")).unwrap();
    let again = glint(dir.path(), &args);
    assert_eq!(again.status, Some(0), "{}", again.stderr);
    assert_eq!(std::fs::read(object.join("images/0004.png")).unwrap(), png);
    // The rig lights the same views otherwise, and writes no lights.json.
    let mut rig = base.to_vec();
    rig.extend(["-o", "rig"]);
    assert_eq!(glint(dir.path(), &rig).status, Some(0));
    assert!(!dir.path().join("rig/ball/lights.json").exists());
    assert_ne!(std::fs::read(dir.path().join("rig/ball/images/0004.png")).unwrap(), png);
    let bad = glint(dir.path(), &["dataset", "ball.obj", "-o", "x", "--lights", "random", "--light-count", "0,2"]);
    assert_eq!(bad.status, Some(2));
    assert!(bad.stderr.contains("--light-count"), "{}", bad.stderr);
}

#[test]
fn material_presets_replace_the_files_materials_one_or_drawn_per_object() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    for k in 0..10 {
        write_obj(&models.join(format!("m{k}.obj")), &[sphere([0.0, 0.0, 0.0], 1.0, 12, 6)]);
    }
    let base = ["dataset", "models", "--views", "1", "--size", "24", "--samples", "1", "-q", "--passes", "rgb"];
    let run = |out: &str, extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(["-o", out]);
        args.extend(extra);
        let r = glint(dir.path(), &args);
        assert_eq!(r.status, Some(0), "{}", r.stderr);
        (0..10)
            .map(|k| {
                let done = json(&dir.path().join(out).join(format!("m{k}/done.json")));
                let png = std::fs::read(dir.path().join(out).join(format!("m{k}/images/0000.png"))).unwrap();
                (done["material"].as_str().map(str::to_string), png)
            })
            .collect::<Vec<_>>()
    };
    let plain = run("plain", &[]);
    let chrome = run("chrome", &["--materials", "chrome"]);
    assert!(plain.iter().all(|(m, _)| m.is_none()));
    assert!(chrome.iter().all(|(m, _)| m.as_deref() == Some("chrome")));
    assert_ne!(plain[0].1, chrome[0].1);
    // Drawn from three: each object one of them, the same objects in the
    // same presets in another run, and identical spheres in the same
    // preset identical pictures.
    let list = ["--materials", "brass,chrome,gold"];
    let drawn = run("drawn", &list);
    assert_eq!(drawn, run("again", &list));
    let names: Vec<&str> = drawn.iter().map(|(m, _)| m.as_deref().unwrap()).collect();
    assert!(names.iter().all(|n| ["brass", "chrome", "gold"].contains(n)), "{names:?}");
    let distinct: std::collections::BTreeSet<&str> = names.iter().copied().collect();
    assert!(distinct.len() >= 2, "{names:?}");
    for (k, (m, png)) in drawn.iter().enumerate() {
        if m.as_deref() == Some("chrome") {
            assert_eq!(*png, chrome[k].1, "m{k}");
        }
    }
    let mut seeded = list.to_vec();
    seeded.extend(["--seed", "9"]);
    assert_ne!(
        run("seeded", &seeded).iter().map(|(m, _)| m.clone()).collect::<Vec<_>>(),
        drawn.iter().map(|(m, _)| m.clone()).collect::<Vec<_>>()
    );
    let bad = glint(dir.path(), &["dataset", "models", "-o", "bad", "--materials", "brass,unobtainium"]);
    assert_eq!(bad.status, Some(2));
    assert!(bad.stderr.contains("--materials") && bad.stderr.contains("unobtainium"), "{}", bad.stderr);
}

#[test]
fn the_instance_pass_is_one_on_the_object_and_zero_where_empty() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 24, 12)]);
    let args = ["dataset", "ball.obj", "-o", "out", "--views", "2", "--size", "40", "-q", "--passes", "mask,instance"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let object = dir.path().join("out/ball");
    let (w, h, kind, mask) = read_png(&object.join("masks/0001.png"));
    let (iw, ih, ikind, ids) = read_png(&object.join("instances/0001.png"));
    assert_eq!((iw, ih, ikind), (w, h, png::ColorType::Grayscale));
    assert_eq!((kind, ids.len()), (png::ColorType::Grayscale, 2 * mask.len()));
    let (mut on, mut off) = (0, 0);
    for (k, &m) in mask.iter().enumerate() {
        let id = u16::from_be_bytes([ids[2 * k], ids[2 * k + 1]]);
        // The nearest sample's object where covered at all; whole pixels
        // are the object, empty ones nothing.
        assert!(id <= 1, "pixel {k}: {id}");
        assert!(id == 0 || m > 0, "pixel {k}: id {id}, mask {m}");
        assert!(m < 255 || id == 1, "pixel {k}: id {id}, mask {m}");
        assert!(m > 0 || id == 0, "pixel {k}: id {id}, mask {m}");
        if id == 1 {
            on += 1
        } else {
            off += 1
        }
    }
    assert!(on > 100 && off > 100, "{on} on, {off} off");
}

#[test]
fn file_lights_are_moved_with_the_object_and_a_file_without_lights_gets_the_rig() {
    let dir = tempfile::tempdir().unwrap();
    // A 2 x 2 quad at z = 0 facing +z and a point light 0.5 above its
    // centre (glTF, its buffer beside it).
    let positions: Vec<u8> = [-1.0f32, -1.0, 0.0, 1.0, -1.0, 0.0, -1.0, 1.0, 0.0, 1.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    std::fs::write(dir.path().join("quad.bin"), &positions).unwrap();
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0.0, 0.0, 0.5]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 5, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 3.0}]}},
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 48}],
        "buffers": [{"uri": "quad.bin", "byteLength": 48}]
    });
    std::fs::write(dir.path().join("quad.gltf"), gltf.to_string()).unwrap();
    write_obj(&dir.path().join("ball.obj"), &[sphere([0.0, 0.0, 0.0], 1.0, 12, 6)]);
    let base = ["--views", "1", "--size", "40", "--samples", "1", "--passes", "rgb"];
    let render = |source: &str, out: &str, lights: &str| {
        let mut args = vec!["dataset", source, "-o", out, "--lights", lights];
        args.extend(base);
        let r = glint(dir.path(), &args);
        assert_eq!(r.status, Some(0), "{}", r.stderr);
        let (_, _, _, rgba) = read_png(
            &dir.path()
                .join(out)
                .join(source.trim_end_matches(".gltf").trim_end_matches(".obj"))
                .join("images/0000.png"),
        );
        (rgba, r.stderr)
    };
    let (lit, said) = render("quad.gltf", "file", "file");
    assert!(!said.contains("warning"), "{said}");
    let (rig, _) = render("quad.gltf", "rig", "rig");
    assert_ne!(lit, rig);
    // The view looks at the quad face on: its centre pixel is 0.5 / sqrt 2
    // radii below the light, a pixel 11 across and down 2.5 times farther
    // and more slanted: far darker under the file's point light.
    let red = |rgba: &[u8], x: usize, y: usize| rgba[4 * (40 * y + x)];
    let (centre, corner) = (red(&lit, 20, 20), red(&lit, 31, 31));
    assert!(f64::from(centre) > 1.5 * f64::from(corner) && corner > 0, "centre {centre}, corner {corner}");
    // An OBJ has no lights: the rig, and a warning naming the file.
    let (_, said) = render("ball.obj", "obj", "file");
    assert!(said.contains("ball.obj") && said.contains("the rig lights it"), "{said}");
}

/// Every file under `root` but the log, by relative path.
fn tree(root: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().unwrap() != "log.jsonl" {
                let name = path.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

#[test]
fn a_run_killed_at_any_moment_and_rerun_writes_the_uninterrupted_tree() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    for k in 0..6 {
        write_obj(&models.join(format!("m{k}.obj")), &[sphere([0.0, 0.0, 0.0], 1.0 + k as f64, 48, 24)]);
    }
    // About a second uninterrupted (the dev build); the cuts land early.
    let options = ["--views", "16", "--size", "128", "-q", "--passes", "rgb,depth,normal,mask,depth16"];
    let mut whole = vec!["dataset", "models", "-o", "whole"];
    whole.extend(options);
    assert_eq!(glint(dir.path(), &whole).status, Some(0));
    let want = tree(&dir.path().join("whole"));
    // Killed (SIGKILL) after a few delays, each rerun picks up where the
    // last was cut; some cuts land mid-write and leave temporary files.
    let mut args = vec!["dataset", "models", "-o", "cut"];
    args.extend(options);
    for delay_ms in [50, 120, 200, 300] {
        let mut child =
            Command::new(env!("CARGO_BIN_EXE_glint")).args(&args).current_dir(dir.path()).spawn().expect("run glint");
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        child.wait().unwrap();
    }
    let last = glint(dir.path(), &args);
    assert_eq!(last.status, Some(0), "{}", last.stderr);
    let got = tree(&dir.path().join("cut"));
    assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>());
    for (name, bytes) in &want {
        assert!(got[name] == *bytes, "{name} differs");
    }
}
