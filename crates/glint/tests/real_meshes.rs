//! Mesh files written by others (crates/glint/tests/data/real, see its
//! README) read as what they state: the counts of the PLY header, the
//! triangle count of a binary STL's header, the number of `endfacet`s of an
//! ascii STL, and the bunny's first vertex and face as its text gives them.
//! (python/tests/test_ply_stl.py compares bounds and triangles with
//! independent Python readers.)

use std::path::{Path, PathBuf};

use glam::Vec3;

fn real(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real").join(name)
}

fn load(name: &str) -> (glint::Mesh, Vec<String>) {
    let mut warnings = Vec::new();
    let mesh = glint::mesh::load_reporting(&real(name), &mut |w| warnings.push(w)).unwrap();
    (mesh, warnings)
}

#[test]
fn the_stanford_bunny() {
    let (mesh, warnings) = load("bun_zipper.ply");
    assert!(warnings.is_empty(), "{warnings:?}");
    // "element vertex 35947", "element face 69451", all triangles.
    assert_eq!(mesh.positions.len(), 35947);
    assert_eq!(mesh.triangles.len(), 69451);
    // First body line "-0.0378297 0.12794 0.00447467 0.850855 0.5", first
    // face line "3 20399 21215 21216".
    assert_eq!(mesh.positions[0], Vec3::new(-0.0378297, 0.12794, 0.00447467));
    assert_eq!(mesh.triangles[0], [20399, 21215, 21216]);
    assert!(mesh.colors.is_empty());
}

#[test]
fn binary_stls_by_their_declared_counts() {
    // (file, the u32 at byte 80, trailing bytes beyond 84 + 50 n)
    for (name, n, extra) in [
        ("trimesh_teapot.stl", 894, 0),
        ("trimesh_20mm-xyz-cube.stl", 260, 0),
        ("numpy-stl_binary_HalfDonut.stl", 288, 1),
    ] {
        let (mesh, warnings) = load(name);
        assert_eq!(mesh.triangles.len(), n, "{name}");
        assert_eq!(mesh.positions.len(), 3 * n, "{name}: flat, unshared");
        assert_eq!(warnings.len(), extra, "{name}: {warnings:?}");
    }
}

#[test]
fn ascii_stls_with_every_solid_block() {
    // (file, `endfacet` lines)
    for (name, n) in [
        ("trimesh_multibody.stl", 32),
        ("trimesh_two_objects_mixed_case_names.stl", 24),
        ("numpy-stl_ascii_HalfDonut.stl", 288),
    ] {
        let (mesh, warnings) = load(name);
        assert!(warnings.is_empty(), "{name}: {warnings:?}");
        assert_eq!(mesh.triangles.len(), n, "{name}");
    }
    // The same model in both encodings has the same triangles (the ascii
    // file prints 6 decimals, so within 1e-5 of the model's size).
    let (a, _) = load("numpy-stl_ascii_HalfDonut.stl");
    let (b, _) = load("numpy-stl_binary_HalfDonut.stl");
    let size = (b.bounds().unwrap().1 - b.bounds().unwrap().0).max_element();
    for (p, q) in a.positions.iter().zip(&b.positions) {
        assert!((*p - *q).abs().max_element() <= 1e-5 * size.max(1.0), "{p} {q}");
    }
}

#[test]
fn smoothing_welds_a_real_stl() {
    let (flat, _) = load("trimesh_teapot.stl");
    let smooth = flat.smooth_normals(180.0);
    smooth.validate().unwrap();
    assert_eq!(smooth.triangles.len(), flat.triangles.len());
    assert!(smooth.positions.len() < flat.positions.len() / 4, "{} vertices", smooth.positions.len());
}
