//! Every scene file in the repository, written back with `scene::to_toml`
//! and `scene::to_json` and read again, is the same scene and renders the
//! same bytes.
//!
//! Design rule: the reference is the scene as read from the repository's own
//! file, which the writer never saw; equality is exact (every `f32`, every
//! mesh, every pixel), not within a tolerance.

use std::path::{Path, PathBuf};

use glint::scene::{self, MeshSource};
use glint::{RenderOptions, Scene};

fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every scene file the repository holds, the demo included. The
/// conformance scenes name meshes that `conformance/meshes.py` generates
/// (they are not in the repository); each is copied into `dir` beside a
/// stand-in mesh of the same name (a small icosphere written as OBJ), which
/// leaves every other field of the scene as it is.
fn scene_files(dir: &Path) -> Vec<PathBuf> {
    let root = repository();
    let mut conformance: Vec<PathBuf> = std::fs::read_dir(root.join("conformance/scenes"))
        .expect("conformance/scenes")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    conformance.sort();
    assert!(conformance.len() >= 47, "only {} conformance scenes", conformance.len());
    let (scenes, meshes) = (dir.join("scenes"), dir.join("meshes"));
    std::fs::create_dir_all(&scenes).expect("scenes");
    std::fs::create_dir_all(&meshes).expect("meshes");
    let stand_in = glint::mesh::shapes::icosphere(1.0, 2);
    let mut files = Vec::new();
    for file in conformance {
        let text = std::fs::read_to_string(&file).expect("scene text");
        for piece in text.split("\"../meshes/").skip(1) {
            let name = piece.split('"').next().expect("a mesh name");
            let mesh = meshes.join(name);
            if !mesh.exists() {
                glint::mesh::obj::write(&mesh, &stand_in).expect("stand-in mesh");
            }
        }
        let copy = scenes.join(file.file_name().expect("file name"));
        std::fs::write(&copy, text).expect("copy of the scene");
        files.push(copy);
    }
    for extra in [
        "crates/glint/src/scene/demo.toml",
        "crates/glint/tests/data/scenes/shared_mesh.toml",
        "crates/glint/tests/data/scenes/shared_mesh.json",
        "crates/glint-cli/tests/data/sphere.toml",
        "crates/glint-cli/tests/data/looking-away.toml",
    ] {
        files.push(root.join(extra));
    }
    files
}

fn canonical(source: &MeshSource) -> MeshSource {
    match source {
        MeshSource::File(path) => MeshSource::File(path.canonicalize().unwrap_or_else(|_| path.clone())),
        other => other.clone(),
    }
}

fn assert_same(original: &Scene, back: &Scene, what: &str) {
    assert_eq!(original.image, back.image, "{what}: image");
    assert_eq!(original.shading, back.shading, "{what}: shading");
    assert_eq!(original.camera, back.camera, "{what}: camera");
    assert_eq!(original.lights, back.lights, "{what}: lights");
    assert_eq!(original.objects.len(), back.objects.len(), "{what}: objects");
    for (i, (a, b)) in original.objects.iter().zip(&back.objects).enumerate() {
        assert_eq!(a.name, b.name, "{what}: objects[{i}].name");
        assert_eq!(a.materials, b.materials, "{what}: objects[{i}].materials");
        assert_eq!(a.world_from_object, b.world_from_object, "{what}: objects[{i}] transform");
        assert_eq!(canonical(&a.source), canonical(&b.source), "{what}: objects[{i}] source");
        assert!(*a.mesh == *b.mesh, "{what}: objects[{i}].mesh differs");
    }
}

/// The colour bytes of a small render (the scene's own size would make the
/// debug build slow; the size changes no rule the round trip could break).
fn pixels(scene: &Scene) -> Vec<u32> {
    let mut small = scene.clone();
    let aspect = scene.image.width as f32 / scene.image.height as f32;
    small.image.width = 48;
    small.image.height = ((48.0 / aspect).round() as u32).max(1);
    let frame = glint::render(&small, &RenderOptions::default()).expect("render");
    frame.color.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn every_scene_in_the_repository_survives_writing_and_reading() {
    let dir = tempfile_dir();
    for file in scene_files(&dir) {
        let what = file.strip_prefix(repository()).unwrap_or(&file).display().to_string();
        let original = scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
        let expected = pixels(&original);
        for extension in ["toml", "json"] {
            // Written elsewhere: the mesh paths must not depend on where.
            let target = dir.join(format!("written/scene.{extension}"));
            original.save(&target).unwrap_or_else(|e| panic!("{what}: {e}"));
            let back = scene::load(&target).unwrap_or_else(|e| panic!("{what} as {extension}: {e}"));
            assert_same(&original, &back, &format!("{what} as {extension}"));
            assert!(pixels(&back) == expected, "{what} as {extension}: the pictures differ");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mesh_built_in_code_cannot_be_written_and_says_so() {
    let mut scene = Scene::default();
    let mesh = std::sync::Arc::new(glint::mesh::shapes::cube(1.0));
    scene.objects.push(glint::Object::new("arrays", mesh, glint::Material::default(), glam::Mat4::IDENTITY));
    let err = scene::to_toml(&scene).unwrap_err().to_string();
    assert!(err.starts_with("objects[0].mesh: \"arrays\" was built in code"), "{err}");
}

/// A fresh directory under the system's temporary directory.
fn tempfile_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-round-trip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("written")).expect("create the test directory");
    dir
}
