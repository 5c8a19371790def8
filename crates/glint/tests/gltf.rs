//! glTF 2.0: the Khronos sample models of tests/data/gltf (see its README)
//! read as their JSON states, in every packaging; every feature of the
//! mapping on small files built here, with the values worked by hand; and
//! each kind of broken file giving one error that names where.
//! (python/tests/test_gltf.py compares counts, bounds and first triangles
//! with pygltflib and a node walk of its own.)

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use glint::mesh::gltf::{load_scene, GltfScene};
use glint::{Light, Projection};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf").join(name)
}

fn scene(path: &Path) -> (GltfScene, Vec<String>) {
    let mut warnings = Vec::new();
    let s = load_scene(path, &mut |w| warnings.push(w)).unwrap_or_else(|e| panic!("{e}"));
    (s, warnings)
}

fn error(path: &Path) -> String {
    load_scene(path, &mut |_| {}).unwrap_err().to_string()
}

#[test]
fn box_textured_in_every_packaging_is_the_same_mesh() {
    let (embedded, warnings) = scene(&data("BoxTextured/BoxTextured-Embedded.gltf"));
    assert!(warnings.is_empty(), "{warnings:?}");
    let mesh = &embedded.mesh;
    // 36 indices, 24 vertices with NORMAL.
    assert_eq!(mesh.triangles.len(), 12);
    assert_eq!(mesh.positions.len(), 24);
    // The root node's matrix has columns (1,0,0), (0,0,-1), (0,1,0): (x, y, z) -> (x, z, -y).
    // POSITION element 0 is (-0.5, -0.5, 0.5) (bytes 288.. of the buffer).
    assert_eq!(mesh.positions[0], Vec3::new(-0.5, 0.5, 0.5));
    assert_eq!(mesh.bounds(), Some((Vec3::splat(-0.5), Vec3::splat(0.5))));
    // NORMAL element 0 is (0, 0, 1): -> (0, 1, 0).
    assert_eq!(mesh.normals[0], Vec3::new(0.0, 1.0, 0.0));
    // Indices at byte 768: 0 1 2 3 2 1.
    assert_eq!(mesh.triangles[0], [0, 1, 2]);
    assert_eq!(mesh.triangles[1], [3, 2, 1]);
    // TEXCOORD_0 element 0 is (6, 0), element 2 is (6, 0.99999988): stored (u, 1 - v).
    assert_eq!(mesh.texcoords[0], Vec2::new(6.0, 1.0));
    assert_eq!(mesh.texcoords[2], Vec2::new(6.0, 1.0 - f32::from_bits(0x3f7ffffe)));
    // One material: metallicFactor 0, roughness and base colour by default 1.
    assert_eq!(mesh.materials.len(), 1);
    assert_eq!(mesh.materials[0].name, "Texture");
    let m = mesh.materials[0].material;
    assert_eq!((m.diffuse, m.specular), (Vec3::ONE, Vec3::splat(0.04)));
    assert_eq!(m.params.alpha, [1.0, 1.0]);
    // The texture is read, not sampled: texture 0, image 0, sampler 0.
    let t = embedded.materials[0].base_color_texture.unwrap();
    assert_eq!((t.texture, t.image, t.sampler, t.tex_coord), (0, Some(0), Some(0), 0));

    for other in [
        "BoxTextured/glTF/BoxTextured.gltf",
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        "BoxWithSpaces/Box With Spaces.gltf",
        "BoxWithSpaces/Box With Spaces raw.gltf",
    ] {
        let (s, _) = scene(&data(other));
        assert_eq!(without_maps(&s.mesh), without_maps(&embedded.mesh), "{other}");
        // The same base colour map, from a file, a buffer view or a data
        // URI: the same texels.
        if other.starts_with("BoxTextured") {
            assert_eq!(texels(&s.mesh), texels(&embedded.mesh), "{other}");
        }
    }
    // The embedded image is the file's 256 x 256 PNG, decoded: one map, the
    // base colour's (in the diffuse slot; glTF's model takes k_d, k_a and
    // F0 from it per sample).
    let embedded_texels = texels(&embedded.mesh);
    assert_eq!(embedded_texels.len(), 1);
    assert_eq!((embedded_texels[0].0, embedded_texels[0].1), (256, 256));
    // And through mesh::load, by extension.
    let glb = glint::mesh::load(&data("BoxTextured/glTF-Binary/BoxTextured.glb")).unwrap();
    assert_eq!(without_maps(&glb), without_maps(&embedded.mesh));
}

/// The mesh with its materials' maps left out (they name where the image
/// is, which differs between packagings).
fn without_maps(mesh: &glint::Mesh) -> glint::Mesh {
    let mut mesh = mesh.clone();
    for m in &mut mesh.materials {
        m.maps.clear();
    }
    mesh
}

/// Each map of the mesh's first material resolved: width, height and the
/// base level's texels.
fn texels(mesh: &glint::Mesh) -> Vec<(u32, u32, Vec<[f32; 4]>)> {
    let mut table = glint::texture::TextureTable::default();
    let material = table.resolve(&mesh.materials[0]).unwrap();
    let mut out = Vec::new();
    for slot in glint::texture::MapSlot::ALL {
        if let Some(id) = material.maps.get(slot) {
            let level = &table.get(id).texture.levels[0];
            out.push((level.width, level.height, level.texels.clone()));
        }
    }
    out
}

#[test]
fn the_cameras_sample() {
    let (s, _) = scene(&data("Cameras/Cameras.gltf"));
    // Two triangles without NORMAL: flat normals, three vertices each.
    assert_eq!(s.mesh.triangles.len(), 2);
    assert_eq!(s.mesh.positions.len(), 6);
    // rotation (-0.383, 0, 0, 0.92375) is about -45 degrees about x: the
    // square's normal +z turns to (0, sin 45, cos 45) (the quaternion is not
    // quite unit: glTF nodes use it as written, normalized by the normal).
    let n = s.mesh.normals[0];
    assert!(
        (n - Vec3::new(0.0, std::f32::consts::FRAC_1_SQRT_2, std::f32::consts::FRAC_1_SQRT_2)).length() < 2e-3,
        "{n}"
    );
    assert_eq!(s.cameras.len(), 2);
    let c = &s.cameras[0];
    assert_eq!(c.camera.eye, Vec3::new(0.5, 0.5, 3.0));
    assert_eq!(c.camera.target, Vec3::new(0.5, 0.5, 2.0));
    assert_eq!(c.camera.projection, Projection::Perspective { fov_y_deg: 0.7f32.to_degrees() });
    assert_eq!((c.camera.near, c.camera.far, c.aspect_ratio), (0.01, 100.0, Some(1.0)));
    assert_eq!(s.cameras[1].camera.projection, Projection::Orthographic { height: 2.0 });
}

#[test]
fn the_box_vertex_colors_sample() {
    let (s, _) = scene(&data("BoxVertexColors/BoxVertexColors.gltf"));
    assert_eq!(s.mesh.triangles.len(), 12);
    assert_eq!(s.mesh.colors.len(), 24);
    // No material: glTF's default (base colour 1, metallic 1, roughness 1),
    // so k_d = COLOR_0 * 1 * (1 - 1) = 0 at every vertex.
    assert!(s.mesh.colors.iter().all(|&c| c == Vec3::ZERO));
    assert_eq!(s.mesh.materials[0].name, "default");
    assert_eq!(s.mesh.materials[0].material.specular, Vec3::ONE);
}

// ---- small files built here ------------------------------------------------

fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-gltf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A unit right triangle in the xy plane (counter-clockwise seen from +z),
/// as a strip of 4 (two triangles: the unit square), a fan, and points,
/// with u8-normalized RGBA colours; used by nodes with and without a mirror.
fn features_file() -> PathBuf {
    let mut buf = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]); // 48 bytes: 4 positions
    buf.extend([255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255]); // 16 bytes: 4 colours
    buf.extend([0u8, 1, 2, 3]); // strip indices 0 1 2 3 (u8): triangles (0 1 2), (2 1 3)
    buf.extend([0u8, 1, 3, 2]); // fan indices 0 1 3 2: triangles (1 3 0), (3 2 0)
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_unlit", "KHR_materials_emissive_strength"],
        "extensionsRequired": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"mesh": 0},
            {"mesh": 0, "translation": [5.0, 0.0, 0.0], "scale": [-1.0, 1.0, 1.0]},
            {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0.0, 0.0, 4.0]},
            {"extensions": {"KHR_lights_punctual": {"light": 1}}, "rotation": [0.0, 0.0, 0.0, 1.0], "children": [4]},
            {"extensions": {"KHR_lights_punctual": {"light": 2}}, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,3,0,1]}
        ],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0, "COLOR_0": 1}, "indices": 2, "mode": 5, "material": 0},
            {"attributes": {"POSITION": 0}, "indices": 3, "mode": 6, "material": 1},
            {"attributes": {"POSITION": 0}, "mode": 0},
            {"attributes": {"POSITION": 0}, "indices": 2, "mode": 5, "material": 2},
            {"attributes": {"POSITION": 0}, "indices": 2, "mode": 5, "material": 3}
        ]}],
        "materials": [
            {"name": "two-sided", "doubleSided": true,
             "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}},
            {"name": "unlit", "extensions": {"KHR_materials_unlit": {}},
             "pbrMetallicRoughness": {"baseColorFactor": [0.25, 0.5, 1.0, 1.0]}},
            {"name": "masked", "alphaMode": "MASK", "alphaCutoff": 0.3,
             "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 0.2]}},
            {"name": "glowing", "emissiveFactor": [1.0, 0.5, 0.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}}
        ],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": std::f64::consts::TAU},
            {"type": "directional", "intensity": std::f64::consts::PI},
            {"type": "spot", "intensity": 1.0, "range": 10.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}
        ]}},
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
            {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5121, "count": 4, "type": "SCALAR"},
            {"bufferView": 3, "componentType": 5121, "count": 4, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 16},
            {"buffer": 0, "byteOffset": 64, "byteLength": 4},
            {"buffer": 0, "byteOffset": 68, "byteLength": 4}
        ],
        "buffers": [{"byteLength": buf.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&buf))}]
    });
    let path = temp_dir("features").join("features.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(&json).unwrap()).unwrap();
    path
}

#[test]
fn every_feature_of_the_mapping() {
    let (s, warnings) = scene(&features_file());
    let m = &s.mesh;
    // Per node (two nodes instance the mesh): strip 2 triangles doubled (double-sided) = 4, fan 2
    // (flat normals, 6 vertices), points skipped, masked dropped, glowing
    // strip 2 (flat): 8 triangles a node.
    assert_eq!(m.triangles.len(), 16);
    assert_eq!(
        m.materials.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(),
        ["two-sided", "unlit", "masked", "glowing"]
    );
    // Node 0, strip without NORMAL: flat normals, +z for the
    // counter-clockwise square; its first triangle (0 1 2) on vertices 0..3.
    assert_eq!(&m.positions[0..3], &[Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(m.normals[0], Vec3::Z);
    // The double-sided copies follow: reversed, normals negated.
    assert_eq!(m.triangles[2], [6, 8, 7]);
    assert_eq!(m.normals[6], -Vec3::Z);
    assert_eq!(m.positions[7], Vec3::X);
    // COLOR_0 red (255 as u8 normalized = 1) times k_d = 0.5 (1 - 0).
    assert_eq!(m.colors[0], Vec3::new(0.5, 0.0, 0.0));
    assert_eq!(m.colors[1], Vec3::new(0.0, 0.5, 0.0));
    // Primitives without COLOR_0 carry their material's k_d (unlit: 0).
    assert_eq!(m.colors[12], Vec3::ZERO);
    // Node 1 mirrors x (scale -1) and moves by 5: vertex 1 (1,0,0) lands at
    // (4,0,0) and the winding is reversed so that the face still faces +z.
    let t = m.triangles[8];
    assert_eq!(m.positions[t[0] as usize], Vec3::new(5.0, 0.0, 0.0));
    assert_eq!(m.positions[t[1] as usize], Vec3::new(5.0, 1.0, 0.0));
    assert_eq!(m.positions[t[2] as usize], Vec3::new(4.0, 0.0, 0.0));
    assert_eq!(m.normals[t[0] as usize], Vec3::Z);
    // Materials: two-sided = metallic-roughness of 0.5 grey, roughness 0.5 -> alpha 0.25.
    let two = m.materials[0].material;
    assert_eq!((two.diffuse, two.specular, two.params.alpha), (Vec3::splat(0.5), Vec3::splat(0.04), [0.25, 0.25]));
    // Unlit: emission = base colour, nothing reflected.
    let unlit = m.materials[1].material;
    assert_eq!(
        (unlit.emission, unlit.ambient, unlit.diffuse, unlit.specular),
        (Vec3::new(0.25, 0.5, 1.0), Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)
    );
    // Emissive factor times strength 4.
    assert_eq!(m.materials[3].material.emission, Vec3::new(4.0, 2.0, 0.0));
    // Lights: 2 pi candela of colour (1, .5, .25) -> colour (2, 1, .5), 1/r^2.
    match s.lights[0] {
        Light::Point(p) => {
            assert_eq!(p.position, Vec3::new(0.0, 0.0, 4.0));
            assert!((p.color.diffuse - Vec3::new(2.0, 1.0, 0.5)).abs().max_element() < 1e-6);
            assert_eq!((p.attenuation.constant, p.attenuation.linear, p.attenuation.quadratic), (0.0, 0.0, 1.0));
        }
        other => panic!("{other:?}"),
    }
    match s.lights[1] {
        Light::Directional(d) => {
            assert_eq!(d.direction, Vec3::NEG_Z);
            assert!((d.color.diffuse - Vec3::ONE).abs().max_element() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    match s.lights[2] {
        Light::Spot(sp) => {
            assert_eq!(sp.position, Vec3::new(0.0, 3.0, 0.0));
            assert_eq!(sp.direction, Vec3::NEG_Z);
            assert!((sp.cutoff_deg - 0.5f32.to_degrees()).abs() < 1e-4);
            // The smooth edge from the inner cone and the range, as given.
            assert!((sp.inner_cutoff_deg.unwrap() - 0.2f32.to_degrees()).abs() < 1e-4);
            assert_eq!((sp.exponent, sp.range), (0.0, Some(10.0)));
        }
        other => panic!("{other:?}"),
    }
    match s.lights[0] {
        Light::Point(p) => assert_eq!(p.range, None),
        other => panic!("{other:?}"),
    }
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("2 point or line primitive(s) skipped"), "{warnings:?}");
    m.validate().unwrap();
}

// ---- broken files ---------------------------------------------------------

fn copy_of(name: &str, dir: &Path) -> PathBuf {
    let from = data(name);
    let to = dir.join(from.file_name().unwrap());
    std::fs::copy(&from, &to).unwrap();
    to
}

#[test]
fn broken_files_name_where() {
    let dir = temp_dir("broken");
    // A truncated GLB.
    let glb = std::fs::read(data("BoxTextured/glTF-Binary/BoxTextured.glb")).unwrap();
    let cut = dir.join("cut.glb");
    std::fs::write(&cut, &glb[..glb.len() - 100]).unwrap();
    let e = error(&cut);
    assert!(
        e.starts_with(&format!(
            "{}: GLB: the header says {} bytes but the file has {}",
            cut.display(),
            glb.len(),
            glb.len() - 100
        )),
        "{e}"
    );
    std::fs::write(&cut, &glb[..8]).unwrap();
    assert!(error(&cut).contains("GLB: the file has 8 bytes, fewer than the 12"), "{}", error(&cut));

    // A truncated .bin, then a missing one.
    let gltf = copy_of("BoxTextured/glTF/BoxTextured.gltf", &dir);
    let bin = std::fs::read(data("BoxTextured/glTF/BoxTextured0.bin")).unwrap();
    std::fs::write(dir.join("BoxTextured0.bin"), &bin[..800]).unwrap();
    let e = error(&gltf);
    assert_eq!(e, format!("{}: buffers[0]: byteLength is 840 but the data has 800 bytes (truncated)", gltf.display()));
    std::fs::remove_file(dir.join("BoxTextured0.bin")).unwrap();
    let e = error(&gltf);
    assert_eq!(
        e,
        format!("{}: buffers[0].uri: {}: no such file", gltf.display(), dir.join("BoxTextured0.bin").display())
    );

    // A bad accessor index, a stride shorter than the element, a range past the view.
    let text = std::fs::read_to_string(data("BoxTextured/BoxTextured-Embedded.gltf")).unwrap();
    let edited = |name: &str, from: &str, to: &str| {
        assert!(text.contains(from), "{from}");
        let p = dir.join(name);
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
        p
    };
    let p = edited("index.gltf", "\"indices\": 0", "\"indices\": 9");
    assert_eq!(error(&p), format!("{}: meshes[0].primitives[0].indices: index out of bounds", p.display()));
    let p = edited("stride.gltf", "\"byteStride\": 12", "\"byteStride\": 8");
    assert!(
        error(&p).ends_with("bufferViews[1].byteStride: 8 is less than the 12-byte elements of accessors[2]"),
        "{}",
        error(&p)
    );
    let p = edited(
        "count.gltf",
        "\"count\": 24,\n            \"max\": [\n                6.0",
        "\"count\": 25,\n            \"max\": [\n                6.0",
    );
    assert!(error(&p).ends_with("accessors[3]: 25 elements of 8 bytes at offset 0, stride 8, run past the end of bufferViews[2] (192 bytes)"), "{}", error(&p));

    // A node with two parents.
    let cams = std::fs::read_to_string(data("Cameras/Cameras.gltf")).unwrap();
    let p = dir.join("parents.gltf");
    let twice = cams.replacen("\"mesh\" : 0\n", "\"mesh\" : 0, \"children\" : [ 1 ]\n", 1).replacen(
        "\"camera\" : 1\n",
        "\"camera\" : 1, \"children\" : [ 1 ]\n",
        1,
    );
    std::fs::write(&p, twice).unwrap();
    assert_eq!(error(&p), format!("{}: nodes[1]: is a child of both nodes[0] and nodes[2]", p.display()));

    // An unsupported required extension (a real file: Draco-compressed).
    let p = data("BoxTexturedDraco.glb");
    assert_eq!(
        error(&p),
        format!("{}: extensionsRequired[0]: glint does not support the required extension KHR_draco_mesh_compression (it reads KHR_lights_punctual, KHR_materials_emissive_strength, KHR_materials_unlit, KHR_texture_transform)", p.display())
    );
    std::fs::remove_dir_all(&dir).ok();
}
