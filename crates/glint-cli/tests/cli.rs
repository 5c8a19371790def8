//! End-to-end tests of the `glint` binary: every bad input gives exit status
//! 2, exactly one `glint: error:` line naming the file and line or field, and
//! no output or temporary file; the good paths write valid files of the right
//! size and channels.
//!
//! Scenes with one deliberate mistake are written into a fresh temporary
//! directory per test, so that the expected line number is visible next to
//! the text; `tests/data/` holds the good scenes.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a run of `glint` produced.
struct Run {
    status: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Run `glint` with `args` in `dir`.
fn glint(dir: &Path, args: &[&str]) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_glint")).args(args).current_dir(dir).output().expect("run glint");
    Run {
        status: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

/// The sorted names in `dir`, hidden files included.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A small valid scene, one statement per line; tests append or replace
/// lines and know the line numbers.
const BASE: &[&str] = &[
    "[image]",                      // 1
    "width = 32",                   // 2
    "height = 24",                  // 3
    "",                             // 4
    "[camera]",                     // 5
    "eye = [0.0, 0.0, 4.0]",        // 6
    "target = [0.0, 0.0, 0.0]",     // 7
    "",                             // 8
    "[[lights]]",                   // 9
    "type = \"directional\"",       // 10
    "direction = [0.0, 0.0, -1.0]", // 11
    "",                             // 12
    "[[objects]]",                  // 13
    "shape = \"sphere\"",           // 14
    "segments = 16",                // 15
    "rings = 8",                    // 16
    "material = \"brass\"",         // 17
];

/// `BASE` with line `number` (1-based) replaced by `line`.
fn base_with(number: usize, line: &str) -> String {
    let mut lines: Vec<&str> = BASE.to_vec();
    lines[number - 1] = line;
    lines.join("\n") + "\n"
}

/// `BASE` followed by `more`; the first of `more` is line 18.
fn base_plus(more: &[&str]) -> String {
    let mut lines: Vec<&str> = BASE.to_vec();
    lines.extend_from_slice(more);
    lines.join("\n") + "\n"
}

/// Assert a failed run: status 2, one line, `glint: error:` first, every
/// `needle` in it.
fn assert_error(run: &Run, needles: &[&str]) {
    assert_eq!(run.status, Some(2), "stderr: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "stderr must be one line: {:?}", run.stderr);
    assert!(lines[0].starts_with("glint: error: "), "{:?}", run.stderr);
    for needle in needles {
        assert!(lines[0].contains(needle), "{needle:?} missing from {:?}", lines[0]);
    }
    assert!(run.stdout.is_empty(), "stdout: {:?}", run.stdout);
}

/// Write `files` (name, text) into a fresh directory, run `glint render
/// scene.toml -o out.png` there, assert the error, and that the directory
/// holds nothing but the input files afterwards.
fn assert_render_error(files: &[(&str, &str)], needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write input");
    }
    let before = entries(dir.path());
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png", "--aov", "depth"]);
    assert_error(&run, needles);
    assert_eq!(entries(dir.path()), before, "no output or temporary file may be left");
}

#[test]
fn missing_scene_file() {
    assert_render_error(&[], &["scene.toml", "no such file"]);
}

#[test]
fn malformed_toml_line() {
    assert_render_error(&[("scene.toml", &base_with(3, "height = = 24"))], &["scene.toml:3:"]);
}

#[test]
fn unknown_field() {
    assert_render_error(
        &[("scene.toml", &base_plus(&["shine = 3"]))],
        &["scene.toml:18:", "objects[0].shine", "unknown"],
    );
}

#[test]
fn negative_shininess() {
    let scene = base_with(17, "material = { preset = \"brass\", shininess = -1.0 }");
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:17:", "objects[0].material.shininess"]);
}

#[test]
fn spot_cutoff_95() {
    let scene = base_plus(&["", "[[lights]]", "type = \"spot\"", "position = [0.0, 3.0, 0.0]", "cutoff = 95.0"]);
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:22:", "lights[1].cutoff", "95"]);
}

#[test]
fn zero_length_direction() {
    let scene = base_with(11, "direction = [0.0, 0.0, 0.0]");
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:11:", "lights[0].direction"]);
}

#[test]
fn attenuation_all_zero() {
    let scene = base_plus(&["", "[[lights]]", "type = \"point\"", "attenuation = [0.0, 0.0, 0.0]"]);
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:21:", "lights[1].attenuation"]);
}

#[test]
fn nan_in_a_colour() {
    let scene = base_plus(&["", "[[lights]]", "type = \"point\"", "color = [nan, 0.5, 0.5]"]);
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:21:", "lights[1].color[0]"]);
}

#[test]
fn obj_face_index_out_of_range() {
    let scene = base_plus(&["", "[[objects]]", "mesh = \"tri.obj\""]);
    let obj = "# one triangle with a bad corner\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
    assert_render_error(&[("scene.toml", &scene), ("tri.obj", obj)], &["tri.obj:5"]);
}

#[test]
fn obj_malformed_vertex_line() {
    let scene = base_plus(&["", "[[objects]]", "mesh = \"tri.obj\""]);
    let obj = "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n";
    assert_render_error(&[("scene.toml", &scene), ("tri.obj", obj)], &["tri.obj:2"]);
}

#[test]
fn ply_whose_header_lies() {
    let scene = base_plus(&["", "[[objects]]", "mesh = \"tri.ply\""]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_render_error(
        &[("scene.toml", &scene), ("tri.ply", ply)],
        &["tri.ply: ply: face 0: the file ends at line 13, but the header declares 1 face records"],
    );
}

#[test]
fn truncated_binary_ply_and_empty_stl() {
    let scene = base_plus(&["", "[[objects]]", "mesh = \"tri.PLY\""]);
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        .to_vec();
    let body = ply.len();
    ply.extend([0u8; 3 * 12]);
    ply.extend([3u8, 0, 0, 0, 0, 1, 0, 0, 0]); // a triangle whose third index is missing
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("scene.toml"), &scene).unwrap();
    std::fs::write(dir.path().join("tri.PLY"), &ply).unwrap();
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    let at = format!("tri.PLY: ply: face 0: the file ends at byte {}", body + 36 + 9);
    assert_error(&run, &[&at]);

    let scene = base_plus(&["", "[[objects]]", "mesh = \"empty.stl\""]);
    let empty = format!("{}\0\0\0\0", " ".repeat(80));
    assert_render_error(&[("scene.toml", &scene), ("empty.stl", &empty)], &["empty.stl: stl: no triangles"]);
    let scene = base_plus(&["", "[[objects]]", "mesh = \"model.3ds\""]);
    assert_render_error(
        &[("scene.toml", &scene), ("model.3ds", "x")],
        &["model.3ds: mesh: glint cannot read `.3ds` files; mesh files must be .obj, .ply, .stl, .gltf or .glb"],
    );
}

#[test]
fn missing_obj_file() {
    let scene = base_plus(&["", "[[objects]]", "mesh = \"nowhere.obj\""]);
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml", "objects[1].mesh", "nowhere.obj"]);
}

#[test]
fn width_0_in_the_scene() {
    assert_render_error(&[("scene.toml", &base_with(2, "width = 0"))], &["scene.toml:2:", "image.width"]);
}

#[test]
fn width_100000_in_the_scene() {
    assert_render_error(
        &[("scene.toml", &base_with(2, "width = 100000"))],
        &["scene.toml:2:", "image.width", "100000"],
    );
}

/// Run `glint render scene.toml -o OUT FLAGS` on a good scene in a fresh
/// directory; assert the error and that only the scene is left.
fn assert_flag_error(out: &str, flags: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("scene.toml"), base_plus(&[])).expect("write scene");
    let mut args = vec!["render", "scene.toml", "-o", out];
    args.extend_from_slice(flags);
    assert_error(&glint(dir.path(), &args), needles);
    assert_eq!(entries(dir.path()), vec!["scene.toml".to_string()]);
}

#[test]
fn width_0_flag() {
    assert_flag_error("out.png", &["--width", "0"], &["--width", "1..=16384", "0"]);
}

#[test]
fn height_100000_flag() {
    assert_flag_error("out.png", &["--height", "100000"], &["--height", "100000"]);
}

#[test]
fn samples_3_flag() {
    assert_flag_error("out.png", &["--samples", "3"], &["--samples", "3"]);
}

#[test]
fn threads_0_and_absurd_thread_counts() {
    assert_flag_error("out.png", &["--threads", "0"], &["--threads", "0"]);
    assert_flag_error("out.png", &["--threads", "100000"], &["--threads", "100000"]);
}

#[test]
fn unknown_output_extension() {
    assert_flag_error("x.bmp", &[], &["x.bmp", ".png, .exr or .npy"]);
}

#[test]
fn output_directory_that_does_not_exist() {
    assert_flag_error("no/such/dir/x.png", &[], &["no/such/dir/x.png", "does not exist"]);
}

#[cfg(unix)]
#[test]
fn unwritable_output_directory() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("scene.toml"), base_plus(&[])).expect("write scene");
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    // Permissions do not stop root; /sys and /proc refuse new files to
    // everyone. Without either the test cannot be made, and fails saying so.
    let probe = locked.join("probe");
    let target = if File::create(&probe).is_ok() {
        std::fs::remove_file(&probe).unwrap();
        let stand_in = ["/sys", "/proc"]
            .into_iter()
            .find(|dir| Path::new(dir).is_dir())
            .expect("running as root, and there is neither /sys nor /proc to stand in for an unwritable directory");
        Path::new(stand_in).join("glint-test-output.png")
    } else {
        locked.join("x.png")
    };
    let target_text = target.to_string_lossy().into_owned();
    let run = glint(dir.path(), &["render", "scene.toml", "-o", &target_text, "--aov", "normal"]);
    assert_error(&run, &[&target_text, "cannot create a file"]);
    assert!(!target.exists());
    assert!(entries(&locked).is_empty(), "{:?}", entries(&locked));
    assert_eq!(entries(dir.path()), vec!["locked".to_string(), "scene.toml".to_string()]);
}

#[test]
fn bad_bench_and_info_inputs() {
    let dir = tempfile::tempdir().expect("tempdir");
    assert_error(&glint(dir.path(), &["bench", "--frames", "0"]), &["--frames", "0"]);
    assert_error(&glint(dir.path(), &["bench", "--min-time=-1"]), &["--min-time", "-1"]);
    assert_error(&glint(dir.path(), &["bench", "--min-time", "NaN"]), &["--min-time", "NaN"]);
    assert_error(&glint(dir.path(), &["bench", "gone.toml"]), &["gone.toml"]);
    assert_error(&glint(dir.path(), &["info", "gone.toml"]), &["gone.toml"]);
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn usage_errors_exit_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    assert_eq!(glint(dir.path(), &["render", "-o", "x.png", "--aov", "shade"]).status, Some(2));
    assert_eq!(glint(dir.path(), &["render"]).status, Some(2));
    assert_eq!(glint(dir.path(), &["paint"]).status, Some(2));
    assert!(entries(dir.path()).is_empty());
}

// ---------------------------------------------------------------------------
// Good paths.

struct Png {
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    bytes: Vec<u8>,
}

fn read_png(path: &Path) -> Png {
    let decoder = png::Decoder::new(File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())));
    let mut reader = decoder.read_info().expect("png header");
    let mut bytes = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut bytes).expect("png data");
    bytes.truncate(info.buffer_size());
    Png { width: info.width, height: info.height, color: info.color_type, depth: info.bit_depth, bytes }
}

/// NPY v1.0: (shape text from the header, values).
fn read_npy(path: &Path) -> (String, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "magic and version");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + header_len) % 64, 0, "data aligned to 64 bytes");
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).expect("ascii header");
    assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': ("), "{header}");
    let shape = header.split("'shape': ").nth(1).and_then(|s| s.split(')').next()).expect("shape").to_string() + ")";
    let values =
        bytes[10 + header_len..].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    (shape, values)
}

#[test]
fn render_demo_makes_an_800x600_rgba_png() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = glint(dir.path(), &["render", "-o", "x.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let line = run.stderr.trim_end();
    assert!(line.starts_with("wrote x.png (800x600, ") && line.ends_with(" ms)"), "{line}");
    assert!(!line.contains('\n'), "one line: {line}");
    let image = read_png(&dir.path().join("x.png"));
    assert_eq!((image.width, image.height), (800, 600));
    assert_eq!((image.color, image.depth), (png::ColorType::Rgba, png::BitDepth::Eight));
    // The demo is opaque and not uniform.
    assert!(image.bytes.chunks_exact(4).all(|p| p[3] == 255));
    assert!(image.bytes.chunks_exact(4).any(|p| p[..3] != image.bytes[..3]));
    assert_eq!(entries(dir.path()), vec!["x.png".to_string()]);
}

#[test]
fn shadows_from_the_flag_with_their_aov_and_the_gouraud_warning() {
    // BASE's sphere (radius 1, seen from z = 4) before a wall at z = -2
    // that fills the view, lit along (1, 0, -1): the sphere's shadow on the
    // wall is an ellipse centred at (2, 0, -2), 1.41 wide each side in x and
    // 1 in y. Column 28, row 12 sees the wall at about (2.59, -0.1, -2):
    // inside it, and beside the sphere's image.
    let dir = tempfile::tempdir().expect("tempdir");
    let wall = [
        "",
        "[[objects]]",
        "shape = \"plane\"",
        "size = 20.0",
        "rotate = [90.0, 0.0, 0.0]",
        "translate = [0.0, 0.0, -2.0]",
    ];
    let scene = base_plus(&wall).replace("direction = [0.0, 0.0, -1.0]", "direction = [1.0, 0.0, -1.0]");
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.npy", "--aov", "shadow", "--shadows"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let shadow = std::fs::read(dir.path().join("shadow.aov.npy")).unwrap();
    // float32 values after the header: 1 in light, 0 in shadow.
    let header = 10 + u16::from_le_bytes([shadow[8], shadow[9]]) as usize;
    let values: Vec<f32> =
        shadow[header..].chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(values.len(), 32 * 24);
    // The corners see the wall in light; the centre sees the sphere, lit
    // head on (its own surface does not shadow it).
    assert_eq!([values[0], values[31], values[12 * 32 + 16]], [1.0, 1.0, 1.0]);
    assert_eq!(values[12 * 32 + 28], 0.0);
    // Left of the sphere nothing is shadowed.
    assert!((0..24).all(|row| (0..8).all(|col| values[row * 32 + col] == 1.0)));
    // Without --shadows, nothing casts any: 1 everywhere, no zero.
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.npy", "--aov", "shadow"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let unshadowed = std::fs::read(dir.path().join("shadow.aov.npy")).unwrap();
    assert!(unshadowed[header..].chunks_exact(4).all(|b| f32::from_le_bytes(b.try_into().unwrap()) == 1.0));
    // Gouraud: rendered unshadowed, with one warning that says so.
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "g.png", "--shadows", "--interpolation", "gouraud"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("warning: shadows are computed in phong interpolation only"), "{}", run.stderr);
}

#[test]
fn render_writes_png_aovs_beside_the_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::create_dir(dir.path().join("renders")).unwrap();
    let args =
        ["render", "-o", "renders/x.png", "--width", "64", "--height", "48", "--aov", "depth,normal,alpha,object_id"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let renders = dir.path().join("renders");
    assert_eq!(entries(&renders), ["alpha.aov.png", "depth.aov.png", "normal.aov.png", "object_id.aov.png", "x.png"]);

    let color = read_png(&renders.join("x.png"));
    assert_eq!((color.width, color.height, color.color), (64, 48, png::ColorType::Rgba));
    let expected = [
        ("depth.aov.png", png::ColorType::Grayscale, png::BitDepth::Sixteen),
        ("normal.aov.png", png::ColorType::Rgb, png::BitDepth::Eight),
        ("alpha.aov.png", png::ColorType::Grayscale, png::BitDepth::Eight),
        ("object_id.aov.png", png::ColorType::Grayscale, png::BitDepth::Sixteen),
    ];
    for (name, color_type, depth) in expected {
        let image = read_png(&renders.join(name));
        assert_eq!((image.width, image.height), (64, 48), "{name}");
        assert_eq!((image.color, image.depth), (color_type, depth), "{name}");
    }
    // The demo shows background at the top and objects below: both the
    // empty value 0 and real object ids (>= 1) appear.
    let ids = read_png(&renders.join("object_id.aov.png")).bytes;
    let ids: Vec<u16> = ids.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect();
    assert!(ids.contains(&0) && ids.iter().any(|&id| id >= 1), "{ids:?}");
}

#[test]
fn render_writes_npy_aovs_with_their_shapes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let scene = scene.to_str().unwrap();
    let run = glint(dir.path(), &["render", scene, "-o", "x.npy", "--aov", "depth,normal,alpha,object_id"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stderr.starts_with("wrote x.npy and 4 AOVs beside it (48x32, 528 triangles, "), "{}", run.stderr);

    let (shape, color) = read_npy(&dir.path().join("x.npy"));
    assert_eq!(shape, "(32, 48, 4)");
    assert_eq!(color.len(), 32 * 48 * 4);
    let (shape, depth) = read_npy(&dir.path().join("depth.aov.npy"));
    assert_eq!(shape, "(32, 48, 1)");
    // The sphere of radius 1 seen from distance 4: its depths lie in [3, 5]
    // and the corners are empty (infinite).
    assert!(depth.iter().filter(|d| d.is_finite()).all(|&d| (3.0..=5.0).contains(&d)), "{depth:?}");
    assert!(depth[0].is_infinite());
    let (shape, normal) = read_npy(&dir.path().join("normal.aov.npy"));
    assert_eq!(shape, "(32, 48, 3)");
    for n in normal.chunks_exact(3) {
        let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!(length == 0.0 || (length - 1.0).abs() < 1e-3, "normal {n:?}");
    }
    let (shape, alpha) = read_npy(&dir.path().join("alpha.aov.npy"));
    assert_eq!(shape, "(32, 48, 1)");
    assert!(alpha.iter().all(|a| (0.0..=1.0).contains(a)));
    let (shape, ids) = read_npy(&dir.path().join("object_id.aov.npy"));
    assert_eq!(shape, "(32, 48, 1)");
    // One object: id 0 where covered, -1 where empty, and the two agree
    // with the depth.
    for (id, d) in ids.iter().zip(&depth) {
        assert_eq!(*id, if d.is_finite() { 0.0 } else { -1.0 });
    }
}

#[test]
fn render_writes_exr_aovs_with_their_channels() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let args =
        ["render", scene.to_str().unwrap(), "-o", "x.exr", "--aov", "depth,normal,alpha,object_id", "--threads", "1"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let expected: [(&str, &[&str]); 5] = [
        ("x.exr", &["A", "B", "G", "R"]),
        ("depth.aov.exr", &["Z"]),
        ("normal.aov.exr", &["B", "G", "R"]),
        ("alpha.aov.exr", &["A"]),
        ("object_id.aov.exr", &["id"]),
    ];
    for (name, channels) in expected {
        let image = exr::prelude::read_first_flat_layer_from_file(dir.path().join(name)).expect(name);
        let layer = image.layer_data;
        assert_eq!((layer.size.width(), layer.size.height()), (48, 32), "{name}");
        let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
        assert_eq!(names, channels, "{name}");
        for channel in &layer.channel_data.list {
            assert!(matches!(channel.sample_data, exr::prelude::FlatSamples::F32(_)), "{name} is f32");
        }
    }
}

#[test]
fn flags_override_the_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let args = ["render", scene.to_str().unwrap(), "-o", "x.png", "--width", "20", "--height", "10", "--samples", "2"];
    let args: Vec<&str> =
        args.into_iter().chain(["--interpolation", "gouraud", "--model", "lambert", "--output", "srgb"]).collect();
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let image = read_png(&dir.path().join("x.png"));
    assert_eq!((image.width, image.height), (20, 10));
}

#[test]
fn bench_prints_one_json_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let run = glint(dir.path(), &["bench", scene.to_str().unwrap(), "--frames", "3", "--threads", "1"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{:?}", run.stdout);
    let report: serde_json::Value = serde_json::from_str(lines[0]).expect("JSON");
    for field in [
        "scene",
        "width",
        "height",
        "samples",
        "triangles",
        "lights",
        "ambient_lights",
        "threads",
        "interpolation",
        "model",
        "frames",
        "ms_median",
        "ms_min",
        "ms_mean",
    ] {
        assert!(report.get(field).is_some(), "{field} missing from {report}");
    }
    assert_eq!(report["scene"], scene.to_str().unwrap());
    assert_eq!((report["width"].as_u64(), report["height"].as_u64()), (Some(48), Some(32)));
    assert_eq!(report["triangles"], 528);
    assert_eq!((report["lights"].as_u64(), report["ambient_lights"].as_u64()), (Some(2), Some(1)));
    assert_eq!((report["threads"].as_u64(), report["frames"].as_u64()), (Some(1), Some(3)));
    assert_eq!((report["interpolation"].as_str(), report["model"].as_str()), (Some("phong"), Some("blinn-phong")));
    let (min, median, mean) = (
        report["ms_min"].as_f64().unwrap(),
        report["ms_median"].as_f64().unwrap(),
        report["ms_mean"].as_f64().unwrap(),
    );
    assert!(0.0 <= min && min <= median && min <= mean, "{report}");
    let frames: Vec<f64> =
        report["frames_ms"].as_array().expect("frames_ms").iter().filter_map(|t| t.as_f64()).collect();
    assert_eq!(frames.len(), 3, "{report}");
    assert!(frames.iter().all(|&t| t >= min), "{report}");
    assert!(frames.contains(&min), "{report}");
    // Every triangle accounted for once (the sphere needs no clipping, so no
    // triangle makes two pieces; "outside" includes tiny ones whose bounds
    // hold no sample centre); from 4 radii away a sphere shows
    // (1 - 1/4) / 2 = 37.5 % of its surface, so about 62.5 % face away.
    let fates = &report["triangle_fates"];
    let count = |k: &str| fates[k].as_u64().unwrap_or_else(|| panic!("triangle_fates.{k} missing from {report}"));
    let (outside, culled, degenerate, rasterized) =
        (count("outside"), count("culled"), count("degenerate"), count("rasterized"));
    assert_eq!(outside + culled + degenerate + rasterized, 528, "{fates}");
    assert!(rasterized > 100, "{fates}");
    assert!((280..=380).contains(&culled), "{culled} of 528 culled, about 330 expected");
    assert!(entries(dir.path()).is_empty(), "bench writes no files");
}

/// `--min-time` renders past `--frames` until that much time is timed.
#[test]
fn bench_renders_for_at_least_min_time() {
    let dir = tempfile::tempdir().expect("tempdir");
    let args = ["bench", "--frames", "1", "--min-time", "0.2", "--width", "32", "--height", "24"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let report: serde_json::Value = serde_json::from_str(run.stdout.trim()).expect("JSON");
    let frames: Vec<f64> =
        report["frames_ms"].as_array().expect("frames_ms").iter().filter_map(|t| t.as_f64()).collect();
    assert_eq!(report["frames"].as_u64(), Some(frames.len() as u64), "{report}");
    // Each time is rounded to a microsecond.
    let total: f64 = frames.iter().sum();
    assert!(total >= 200.0 - 1e-3 * frames.len() as f64, "{total} ms timed over {} frames", frames.len());
    assert!(frames.len() > 1, "{report}");
}

#[test]
fn bench_takes_the_overrides() {
    let dir = tempfile::tempdir().expect("tempdir");
    let args = ["bench", "--frames", "1", "--width", "40", "--height", "30", "--samples", "1", "--model", "phong"];
    let run = glint(dir.path(), &args);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let report: serde_json::Value = serde_json::from_str(run.stdout.trim()).expect("JSON");
    assert_eq!(report["scene"], "demo");
    assert_eq!(
        (report["width"].as_u64(), report["height"].as_u64(), report["samples"].as_u64()),
        (Some(40), Some(30), Some(1))
    );
    assert_eq!(report["model"], "phong");
}

#[test]
fn info_describes_the_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let run = glint(dir.path(), &["info", scene.to_str().unwrap()]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stdout.contains("brass"), "{}", run.stdout);
    assert!(
        run.stdout.contains("[0] ball: 323 vertices, 528 triangles, world bounds (-1, -1, -1) .. (1, 1, 1)"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("[1] directional: direction (-0.57735, -0.57735, -0.57735)"), "{}", run.stdout);

    let run = glint(dir.path(), &["info", scene.to_str().unwrap(), "--json"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let info: serde_json::Value = serde_json::from_str(&run.stdout).expect("one JSON object");
    assert_eq!(info["triangles"], 528);
    assert_eq!(info["objects"][0]["materials"][0]["name"], "brass");
    assert_eq!(info["objects"][0]["world_bounds"]["min"], serde_json::json!([-1.0, -1.0, -1.0]));
    assert_eq!(info["lights"][0]["kind"], "ambient");
    assert_eq!(info["camera"]["eye"], serde_json::json!([0.0, 0.0, 4.0]));
    // The resolved scene in the scene-file format: written out and rendered,
    // it gives the same bytes as the scene it came from.
    let file = &info["scene_file"];
    assert_eq!(file["objects"][0]["shape"], "sphere");
    assert_eq!(file["objects"][0]["segments"], 24);
    assert_eq!(file["lights"][1]["type"], "directional");
    let resolved = dir.path().join("resolved.json");
    std::fs::write(&resolved, serde_json::to_string(file).expect("JSON")).expect("write");
    let run = glint(dir.path(), &["render", scene.to_str().unwrap(), "-o", "a.npy"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let run = glint(dir.path(), &["render", "resolved.json", "-o", "b.npy"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let (a, b) = (std::fs::read(dir.path().join("a.npy")), std::fs::read(dir.path().join("b.npy")));
    assert!(a.expect("a.npy") == b.expect("b.npy"), "the resolved scene renders differently");

    let run = glint(dir.path(), &["info"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stdout.contains("brass"));
}

#[test]
fn materials_lists_the_presets() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = glint(dir.path(), &["materials"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stdout.lines().any(|l| l.starts_with("brass ") && l.contains("27.8974")), "{}", run.stdout);
    let run = glint(dir.path(), &["materials", "--json"]);
    let presets: serde_json::Value = serde_json::from_str(&run.stdout).expect("JSON");
    let brass = presets.as_array().unwrap().iter().find(|p| p["name"] == "brass").expect("brass");
    assert_eq!(brass["specular"], serde_json::json!([0.992157, 0.941176, 0.807843]));
}

#[test]
fn a_camera_looking_away_is_diagnosed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("looking-away.toml");
    let run = glint(dir.path(), &["render", scene.to_str().unwrap(), "-o", "away.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let warning = run.stderr.lines().find(|l| l.starts_with("glint: warning: ")).expect("a warning");
    assert!(warning.contains("outside the view"), "{warning}");
    assert!(
        warning.contains("camera looking away?") && warning.contains("eye = (0, 0, 4), target = (0, 0, 8)"),
        "{warning}"
    );
    // The picture is still written: all background.
    let image = read_png(&dir.path().join("away.png"));
    assert!(image.bytes.chunks_exact(4).all(|p| p == [0, 0, 0, 255]));
}

/// BASE without its light (lines 9-11).
fn base_without_light() -> Vec<&'static str> {
    BASE.iter().enumerate().filter(|(i, _)| !(8..=10).contains(i)).map(|(_, l)| *l).collect()
}

#[test]
fn a_scene_without_lights_is_diagnosed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = base_without_light();
    std::fs::write(dir.path().join("scene.toml"), scene.join("\n")).unwrap();
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "dark.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(
        run.stderr.contains("glint: warning: the picture is black") && run.stderr.contains("no lights"),
        "{}",
        run.stderr
    );
}

#[test]
fn black_surfaces_on_a_grey_background_are_diagnosed() {
    let dir = tempfile::tempdir().expect("tempdir");
    // BASE without its light, on a grey background: as many black pixels as
    // covered ones, which only the alpha AOV (a second render) can explain.
    let mut scene = base_without_light();
    scene[3] = "background = [0.5, 0.5, 0.5]";
    std::fs::write(dir.path().join("scene.toml"), scene.join("\n")).unwrap();
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "dark.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(
        run.stderr.contains("glint: warning: the picture is black") && run.stderr.contains("no lights"),
        "{}",
        run.stderr
    );
    assert_eq!(entries(dir.path()), ["dark.png", "scene.toml"]);
}

#[test]
fn a_normal_render_has_no_warning() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = data("sphere.toml");
    let run = glint(dir.path(), &["render", scene.to_str().unwrap(), "-o", "x.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(!run.stderr.contains("warning"));
}

#[test]
fn help_teaches_every_flag() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = glint(dir.path(), &["render", "--help"]);
    assert_eq!(run.status, Some(0));
    for flag in
        ["--out", "--width", "--height", "--interpolation", "--model", "--samples", "--output", "--threads", "--aov"]
    {
        assert!(run.stdout.contains(flag), "{flag} missing from help:\n{}", run.stdout);
    }
    assert!(run.stdout.contains("object_id") && run.stdout.contains("blinn-phong"));
    let run = glint(dir.path(), &["bench", "--help"]);
    assert!(run.stdout.contains("--frames") && run.stdout.contains("[default: 10]"), "{}", run.stdout);
}

#[test]
fn mesh_writes_the_shape_a_scene_gets() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = glint(dir.path(), &["mesh", "teapot", "--subdivisions", "4", "-o", "teapot.obj"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stdout.is_empty());
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    // 64 n^2 - 8 n triangles for n subdivisions.
    assert!(run.stderr.starts_with("wrote teapot.obj: teapot, ") && run.stderr.contains(", 992 triangles"));
    assert_eq!(entries(dir.path()), ["teapot.obj"]);
    let text = std::fs::read_to_string(dir.path().join("teapot.obj")).unwrap();
    let count = |tag: &str| text.lines().filter(|l| l.split(' ').next() == Some(tag)).count();
    assert_eq!(count("f"), 992);
    assert_eq!(count("v"), count("vn"));
    assert!(text
        .lines()
        .filter(|l| l.starts_with("f "))
        .all(|l| { l.split(' ').skip(1).all(|corner| matches!(corner.split_once("//"), Some((v, n)) if v == n)) }));

    // Rendered from the file and as a built-in shape: the same picture.
    let scene = |object: &str| {
        format!(
            "[image]\nwidth = 48\nheight = 32\n[camera]\neye = [4.0, 3.0, 5.0]\ntarget = [0.0, 1.2, 0.0]\n\
             [[lights]]\ntype = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n\
             [[objects]]\n{object}\nmaterial = \"brass\"\n"
        )
    };
    std::fs::write(dir.path().join("file.toml"), scene("mesh = \"teapot.obj\"")).unwrap();
    std::fs::write(dir.path().join("shape.toml"), scene("shape = \"teapot\"\nsubdivisions = 4")).unwrap();
    for name in ["file", "shape"] {
        let run = glint(dir.path(), &["render", &format!("{name}.toml"), "-o", &format!("{name}.npy")]);
        assert_eq!(run.status, Some(0), "{}", run.stderr);
    }
    let (shape, from_file) = read_npy(&dir.path().join("file.npy"));
    let (_, from_shape) = read_npy(&dir.path().join("shape.npy"));
    assert!(shape.contains("(32, 48, 4)"), "{shape}");
    let worst = from_file.iter().zip(&from_shape).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "largest difference {worst}");
    assert!(from_file.chunks_exact(4).any(|p| p[0] > 0.1), "the teapot is in the picture");

    // Every shape with its defaults.
    for shape in ["sphere", "icosphere", "cube", "plane", "torus", "cylinder", "teapot"] {
        let run = glint(dir.path(), &["mesh", shape, "-o", &format!("{shape}.obj")]);
        assert_eq!(run.status, Some(0), "{shape}: {}", run.stderr);
    }
    let run = glint(dir.path(), &["mesh", "sphere", "--segments", "8", "--rings", "4", "--radius", "2", "-o", "s.obj"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("43 vertices, 48 triangles"), "{}", run.stderr);
}

#[test]
fn mesh_rejects_bad_flags_naming_them() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["cube", "--segments", "8", "-o", "c.obj"], &["--segments", "a cube has no such parameter", "--size"]),
        (&["sphere", "--segments", "2", "-o", "s.obj"], &["--segments", "3..=2048", "found 2"]),
        (&["teapot", "--subdivisions", "0", "-o", "t.obj"], &["--subdivisions", "1..=128"]),
        (&["plane", "--size=-1", "-o", "p.obj"], &["--size", "> 0", "found -1"]),
        (&["torus", "--minor-radius", "1.5", "-o", "t.obj"], &["--minor-radius", "less than the major radius 1"]),
        (&["cube", "-o", "c.png"], &["c.png", "--out", ".obj"]),
        (&["cube", "-o", "missing/c.obj"], &["missing/c.obj"]),
    ];
    for (args, needles) in cases {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut all = vec!["mesh"];
        all.extend_from_slice(args);
        assert_error(&glint(dir.path(), &all), needles);
        assert!(entries(dir.path()).is_empty(), "{args:?} left {:?}", entries(dir.path()));
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let run = glint(dir.path(), &["mesh", "dodecahedron", "-o", "d.obj"]);
    assert_eq!(run.status, Some(2));
    assert!(run.stderr.contains("teapot"), "{}", run.stderr);
}

/// Run `glint` with `args` in `dir` under `ulimit -v kib` (the address
/// space, in KiB), through `sh`.
fn glint_limited(dir: &Path, kib: u64, args: &[&str]) -> Run {
    let script = format!("ulimit -v {kib} && exec \"$0\" \"$@\"");
    let output = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run sh");
    Run {
        status: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// Write `text` as `scene.toml` into a fresh directory.
fn scene_dir(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("scene.toml"), text).expect("write scene");
    dir
}

/// The largest image allowed, 16384 x 16384: its colour alone is 16384^2
/// pixels x 4 channels x 4 bytes = 4 GiB (`render` computes only the AOVs
/// it writes: none here). Under a 4 GiB address space it used to abort
/// (exit 134); now it is refused before anything is allocated.
#[test]
fn the_largest_image_is_refused_under_ulimit() {
    let dir = scene_dir(&base_with(2, "width = 16384").replace("height = 24", "height = 16384"));
    let run = glint_limited(dir.path(), 4 << 20, &["render", "scene.toml", "-o", "out.npy"]);
    assert_error(&run, &["the render needs 4 GiB (colour 4 GiB for 16384x16384)", "ulimit -v", "lower the width"]);
    assert_eq!(entries(dir.path()), vec!["scene.toml".to_string()]);
}

/// `--max-memory` is the budget, whatever the machine has: 1 GiB is less
/// than the 4 GiB of colour, and `--samples 2` and the AOVs add tile
/// scratch and buffers (depth 1 GiB, normal 3 GiB).
#[test]
fn max_memory_refuses_a_render_that_needs_more() {
    let dir = scene_dir(&base_with(2, "width = 16384").replace("height = 24", "height = 16384"));
    let run = glint(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--samples", "2", "--aov", "depth,normal", "--max-memory", "1G"],
    );
    assert_error(
        &run,
        &["the render needs 8 GiB", "AOVs 4 GiB for depth,normal)", "but the budget is 1 GiB;", "--max-memory"],
    );
    let run = glint(dir.path(), &["bench", "scene.toml", "--frames", "1", "--max-memory", "4096M"]);
    assert_error(&run, &["the render needs 4 GiB", "but the budget is 4 GiB"]);
    assert_eq!(entries(dir.path()), vec!["scene.toml".to_string()]);
}

/// Two spheres at 2048 segments and rings (8.4M triangles each, a file of
/// some 200 bytes) are over 1 GiB as meshes and in world space; under a
/// 1 GiB address space the reader refuses them before building either.
#[test]
fn fine_shapes_are_refused_before_they_are_built() {
    let text = base_plus(&[
        "[[objects]]",
        "shape = \"sphere\"",
        "radius = 2.0",
        "segments = 2048",
        "rings = 2048",
        "[[objects]]",
        "shape = \"sphere\"",
        "radius = 3.0",
        "segments = 2048",
        "rings = 2048",
    ]);
    let dir = scene_dir(&text);
    let run = glint_limited(dir.path(), 1 << 20, &["render", "scene.toml", "-o", "out.png"]);
    assert_error(&run, &["scene.toml: the built-in shapes need", "16777472 triangles", "ulimit -v", "segments, rings"]);
}

/// `--max-memory` is also the reader's budget for built-in shapes: a sphere
/// of 1024 x 1024 has 2 x 1024 x 1024 = 2097152 triangles, some 88 bytes
/// each as a mesh and in world space (176 MiB), far over 64 MiB, and is
/// refused before it is built, naming its object.
#[test]
fn max_memory_is_the_readers_budget_for_shapes() {
    let text = base_with(15, "segments = 1024").replace("rings = 8", "rings = 1024\nname = \"fine sphere\"");
    let dir = scene_dir(&text);
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png", "--max-memory", "64M"]);
    assert_error(
        &run,
        &[
            "scene.toml: the built-in shapes need",
            "2097152 triangles",
            "objects[0] \"fine sphere\" with 2097152",
            "but the budget is 64 MiB",
            "segments, rings",
        ],
    );
    assert_eq!(entries(dir.path()), vec!["scene.toml".to_string()]);
}

/// A budget below what preparing the scene takes: a sphere of 512 x 512
/// (524288 triangles, about 260k vertices: some 12 MiB as a mesh) under
/// `--max-memory 4M`. The sphere is an OBJ file (written by `glint mesh`),
/// so that the reader's check of built-in shapes (the test above) does not
/// answer first.
#[test]
fn max_memory_refuses_a_scene_that_needs_more() {
    let dir = scene_dir(&base_with(14, "mesh = \"sphere.obj\"").replace("segments = 16\nrings = 8\n", ""));
    let mesh = ["mesh", "sphere", "--segments", "512", "--rings", "512", "-o", "sphere.obj"];
    assert_eq!(glint(dir.path(), &mesh).status, Some(0));
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png", "--max-memory", "4M"]);
    assert_error(
        &run,
        &["the scene needs", "to prepare", "523264 triangles", "but the budget is 4 MiB", "--max-memory"],
    );
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png", "--max-memory", "1G"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
}

#[test]
fn a_bad_max_memory_is_one_line() {
    let dir = scene_dir(&base_with(2, "width = 32"));
    for command in ["render", "bench"] {
        for (size, needle) in [("4X", "`4X` is not a size"), ("0", "more than 0 bytes"), ("", "is not a size")] {
            let mut args = vec![command, "scene.toml", "--max-memory", size];
            if command == "render" {
                args.extend(["-o", "out.png"]);
            }
            assert_error(&glint(dir.path(), &args), &["--max-memory: ", needle]);
        }
    }
    assert_eq!(entries(dir.path()), vec!["scene.toml".to_string()]);
}

/// near = 1e-30 and far = 100 make gluPerspective's depth row
/// -(f + n) / (f - n) = -1 in f32: the depth test is lost, so the render
/// warns (once), and still renders.
#[test]
fn a_far_near_ratio_past_depth_precision_is_warned_about() {
    let dir = scene_dir(&base_plus(&[]).replace("[camera]", "[camera]\nnear = 1e-30\nfar = 100.0"));
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let warnings: Vec<&str> = run.stderr.lines().filter(|l| l.contains("far/near")).collect();
    assert_eq!(warnings.len(), 1, "{}", run.stderr);
    assert!(warnings[0].starts_with("glint: warning: the camera's far/near ratio is unbounded"), "{}", run.stderr);
    let run = glint(dir.path(), &["bench", "scene.toml", "--frames", "3"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert_eq!(run.stderr.lines().filter(|l| l.contains("far/near")).count(), 1, "{}", run.stderr);
    let dir = scene_dir(&base_plus(&[]).replace("[camera]", "[camera]\nnear = 0.001\nfar = 100.0"));
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert!(!run.stderr.contains("far/near"), "{}", run.stderr);
}

#[test]
fn a_bad_outline_is_one_line_naming_the_file_line_and_field() {
    let cases = [
        ("outline = { width = 0 }", "image.outline.width", "must be in 1..=32 pixels, got 0"),
        ("outline = { width = -1 }", "image.outline.width", "got -1"),
        ("outline = { color = [0.0, -0.5, 0.0] }", "image.outline.color", "must be finite and >= 0"),
        ("outline = { color = \"black\" }", "image.outline.color", ""),
    ];
    for (line, field, words) in cases {
        // Line 4 of BASE is blank, inside [image].
        let text = base_with(4, line);
        assert_render_error(&[("scene.toml", &text)], &["scene.toml:4:", field, words]);
    }
    // A good one renders.
    let dir = scene_dir(&base_with(4, "outline = { width = 2, color = [1.0, 0.0, 0.0] }"));
    let run = glint(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
}

fn gltf_data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../glint/tests/data/gltf").join(name)
}

/// `glint render MODEL -o out.png` in a fresh directory holding `files`
/// (name, bytes): exit 2, one line with every needle, nothing written.
fn assert_model_error(files: &[(&str, Vec<u8>)], model: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).expect("write input");
    }
    let before = entries(dir.path());
    let run = glint(dir.path(), &["render", model, "-o", "out.png"]);
    assert_error(&run, needles);
    assert_eq!(entries(dir.path()), before, "no output or temporary file may be left");
}

#[test]
fn broken_gltf_files() {
    let glb = std::fs::read(gltf_data("BoxTextured/glTF-Binary/BoxTextured.glb")).unwrap();
    assert_model_error(
        &[("box.glb", glb[..glb.len() - 10].to_vec())],
        "box.glb",
        &[&format!(
            "box.glb: GLB: the header says {} bytes but the file has {} (truncated)",
            glb.len(),
            glb.len() - 10
        )],
    );
    let gltf = std::fs::read(gltf_data("BoxTextured/glTF/BoxTextured.gltf")).unwrap();
    let bin = std::fs::read(gltf_data("BoxTextured/glTF/BoxTextured0.bin")).unwrap();
    assert_model_error(
        &[("box.gltf", gltf.clone()), ("BoxTextured0.bin", bin[..100].to_vec())],
        "box.gltf",
        &["box.gltf: buffers[0]: byteLength is 840 but the data has 100 bytes (truncated)"],
    );
    assert_model_error(
        &[("box.gltf", gltf.clone())],
        "box.gltf",
        &["box.gltf: buffers[0].uri: ", "BoxTextured0.bin: no such file"],
    );
    let text = String::from_utf8(gltf).unwrap();
    let bad_index = text.replacen("\"indices\": 0", "\"indices\": 7", 1).into_bytes();
    assert_model_error(
        &[("box.gltf", bad_index), ("BoxTextured0.bin", bin.clone())],
        "box.gltf",
        &["box.gltf: meshes[0].primitives[0].indices: index out of bounds"],
    );
    let bad_stride = text.replacen("\"byteStride\": 8", "\"byteStride\": 4", 1).into_bytes();
    assert_model_error(
        &[("box.gltf", bad_stride), ("BoxTextured0.bin", bin)],
        "box.gltf",
        &["box.gltf: bufferViews[2].byteStride: 4 is less than the 8-byte elements of accessors[3]"],
    );
    let draco = std::fs::read(gltf_data("BoxTexturedDraco.glb")).unwrap();
    assert_model_error(
        &[("draco.glb", draco)],
        "draco.glb",
        &["draco.glb: extensionsRequired[0]: glint does not support the required extension KHR_draco_mesh_compression"],
    );
}

#[test]
fn any_mesh_file_renders_with_one_command() {
    let dir = tempfile::tempdir().expect("tempdir");
    let model = gltf_data("BoxTextured/glTF-Binary/BoxTextured.glb");
    let run = glint(
        dir.path(),
        &["render", model.to_str().unwrap(), "-o", "box.png", "--width", "64", "--height", "48", "--view", "-30,10"],
    );
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    assert!(
        run.stderr.contains(
            "12 triangles, framed from azimuth -30, elevation 10, a three-light rig, the file's 1 material(s)"
        ),
        "{}",
        run.stderr
    );
    assert!(dir.path().join("box.png").exists());
    // A view out of range is one error, and a view given to a scene file too.
    let run = glint(dir.path(), &["render", model.to_str().unwrap(), "-o", "x.png", "--view", "0,95"]);
    assert_error(&run, &["view: azimuth must be finite and elevation in [-90, 90], got 0,95"]);
    // info --json of a model file: today's keys, and the file's cameras.
    let cameras = gltf_data("Cameras/Cameras.gltf");
    let run = glint(dir.path(), &["info", cameras.to_str().unwrap(), "--json"]);
    assert_eq!(run.status, Some(0), "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(v["triangles"], 2);
    assert_eq!(v["objects"][0]["vertices"], 6);
    assert_eq!(v["cameras"].as_array().unwrap().len(), 2);
    assert_eq!(v["cameras"][1]["projection"]["kind"], "orthographic");
    assert_eq!(v["camera"]["eye"], serde_json::json!([0.5, 0.5, 3.0]));
}

#[test]
fn missing_texture_files() {
    // In the scene file: the line of the key (line 20: `more` starts at
    // line 18), the key and the image.
    let scene = base_plus(&["", "[materials.checker]", "map_diffuse = \"nowhere.png\""]);
    assert_render_error(&[("scene.toml", &scene)], &["scene.toml:20", "map_diffuse", "nowhere.png"]);
    // In an MTL file: the MTL line, the material and the image.
    let scene = base_plus(&["", "[[objects]]", "mesh = \"quad.obj\""]);
    let obj = "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n";
    let mtl = "newmtl skin\nKd 1 1 1\nmap_Kd missing skin.png\n";
    assert_render_error(
        &[("scene.toml", &scene), ("quad.obj", obj), ("quad.mtl", mtl)],
        &["quad.mtl:3", "skin", "missing skin.png"],
    );
}
