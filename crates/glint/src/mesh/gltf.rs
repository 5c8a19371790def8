//! glTF 2.0 (`.gltf` with its buffers, data URIs, `.glb`): the default
//! scene's node hierarchy flattened into one [`Mesh`] in world space, with
//! its materials, lights (`KHR_lights_punctual`) and cameras ([`load_scene`]).
//!
//! The `gltf` crate parses and validates the JSON (index references); the
//! bytes are read here: GLB chunks, buffers (the GLB binary chunk, base64
//! data URIs, files by relative URI, percent-decoded, or as written when the
//! decoded name does not exist), and accessors (every component type,
//! normalized integers, strides, sparse substitution), each range checked
//! against its buffer so that a bad file is one error naming where in it.
//!
//! The mapping onto glint (docs/scene-format.md says the same):
//! - triangles, strips and fans become triangles; points and lines are
//!   skipped with one warning. A node whose transform mirrors (negative
//!   determinant) has its winding reversed, so front faces stay front faces.
//! - without `NORMAL`, flat normals (the glTF specification's rule: each
//!   triangle gets its own three vertices).
//! - `TEXCOORD_0` is stored as `(u, 1 - v)` (glint's texture convention is
//!   OpenGL's: t = 0 at the image's bottom row; glTF's v = 0 is the top).
//! - metallic-roughness materials are [`Material::metallic_roughness`]
//!   (Cook-Torrance, GGX, Smith, Schlick) of the factors; the emissive factor
//!   times `KHR_materials_emissive_strength` is the emission;
//!   `KHR_materials_unlit` is emission = base colour, no ambient, diffuse or
//!   specular reflection (OpenGL's equation then gives the base colour).
//! - `COLOR_0` multiplies the base colour (glTF); glint's vertex colours
//!   replace the material's ambient and diffuse coefficients, so a vertex's
//!   colour is `COLOR_0.rgb * baseColorFactor.rgb * (1 - metallic)`, the
//!   `k_d` the metallic-roughness mapping would give that vertex. The
//!   specular `F0` keeps the factor's colour; `COLOR_0`'s alpha is ignored.
//! - `doubleSided` materials get each triangle twice, the second reversed
//!   with negated normals: under glint's back-face culling both sides are
//!   drawn and lit with the normal facing the viewer, as glTF specifies;
//!   single-sided ones are culled as the scene's `cull` says.
//! - alpha: `OPAQUE` draws everything; `MASK` compares the base colour
//!   factor's alpha with `alphaCutoff` (0.5 by default) and drops the
//!   material's triangles below it (no alpha textures yet); `BLEND` is read as
//!   `MASK` at 0.5 with a warning, its alpha the material's opacity.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};

use super::{Mesh, NamedMaterial};
use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::light::{Attenuation, DirectionalLight, Light, LightColor, PointLight, SpotLight};
use crate::material::Material;
use crate::texture::{Filter, MapFile, MapSlot, Sampler, UvTransform, Wrap};

/// The extensions glint reads; any other in `extensionsRequired` is an error.
pub const SUPPORTED_EXTENSIONS: [&str; 4] =
    ["KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_texture_transform"];

/// A camera of the file, placed by its node.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfCamera {
    /// The camera's name, or `camera N`.
    pub name: String,
    /// Eye, target and up from the node's transform (the camera looks down
    /// its local -z, +y up), its projection (`yfov`, or `2 ymag` high), near
    /// and far (far = 1000 near where the file gives none).
    pub camera: Camera,
    /// The file's `aspectRatio` (or `xmag / ymag`), where it gives one.
    pub aspect_ratio: Option<f32>,
}

/// A texture a material refers to (read, not yet sampled: kept so that
/// textures can be wired to it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TextureRef {
    /// Index into the file's `textures`.
    pub texture: usize,
    /// The texture's `source`: index into `images`.
    pub image: Option<usize>,
    /// The texture's `sampler`: index into `samplers`.
    pub sampler: Option<usize>,
    /// Which `TEXCOORD_n` it reads.
    pub tex_coord: u32,
}

/// What a glTF material said beyond the glint [`Material`] it became.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfMaterialInfo {
    /// The material's name, or `material N` (`default` for primitives without one).
    pub name: String,
    /// `baseColorFactor`.
    pub base_color: Vec4,
    /// `metallicFactor`.
    pub metallic: f32,
    /// `roughnessFactor`.
    pub roughness: f32,
    /// `KHR_materials_unlit`.
    pub unlit: bool,
    /// `doubleSided`.
    pub double_sided: bool,
    /// `alphaMode`: `OPAQUE`, `MASK` or `BLEND`.
    pub alpha_mode: &'static str,
    /// `baseColorTexture`.
    pub base_color_texture: Option<TextureRef>,
    /// `metallicRoughnessTexture`.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// `normalTexture`.
    pub normal_texture: Option<TextureRef>,
    /// `occlusionTexture`.
    pub occlusion_texture: Option<TextureRef>,
    /// `emissiveTexture`.
    pub emissive_texture: Option<TextureRef>,
}

/// A glTF file's default scene, flattened.
#[derive(Debug, Clone)]
pub struct GltfScene {
    /// Every triangle of the scene in world space (node transforms applied),
    /// with the file's materials as the mesh's material slots.
    pub mesh: Mesh,
    /// One entry per `mesh.materials` slot.
    pub materials: Vec<GltfMaterialInfo>,
    /// `KHR_lights_punctual` lights in world space, by the light convention
    /// (docs/scene-format.md): an intensity of `I` candela (point, spot) or lux
    /// (directional) is a light of colour `I color / pi`; point and spot lights
    /// fall off as `1 / r^2`.
    pub lights: Vec<Light>,
    /// The cameras, in the order of the nodes that hold them.
    pub cameras: Vec<GltfCamera>,
}

/// Load a glTF file as one mesh ([`load_scene`]'s `mesh`).
pub fn load(path: &Path, warn: &mut dyn FnMut(String)) -> Result<Mesh> {
    Ok(load_scene(path, warn)?.mesh)
}

/// Load a glTF file (`.gltf` or `.glb`, told apart by the GLB magic, not
/// the extension): the default scene (else the first; else every root
/// node) flattened, with materials, lights and cameras. Errors are one line
/// naming the file and the place inside it (`accessors[3]`, `buffers[0]`,
/// `GLB header`); warnings (skipped points and lines, BLEND read as MASK,
/// spot cones and ranges glint approximates) go to `warn`, without the file
/// name.
pub fn load_scene(path: &Path, warn: &mut dyn FnMut(String)) -> Result<GltfScene> {
    let data = std::fs::read(path).map_err(|err| Error::io(path, &err))?;
    let fail =
        |field: &str, message: String| Error::Field { path: Some(path.to_path_buf()), field: field.into(), message };
    let (json, blob) =
        if data.starts_with(b"glTF") { split_glb(&data).map_err(|m| fail("GLB", m))? } else { (&data[..], None) };
    let root = gltf::json::Root::from_slice(json).map_err(|err| {
        let at = if err.line() > 0 {
            format!(" (JSON line {}, column {})", err.line(), err.column())
        } else {
            String::new()
        };
        fail("json", format!("{err}{at}"))
    })?;
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(fail(
                &format!("extensionsRequired[{i}]"),
                format!(
                    "glint does not support the required extension {ext} (it reads {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    let document = gltf::Document::from_json(root).map_err(|err| match err {
        gltf::Error::Validation(errors) => {
            let (at, what) = &errors[0];
            let more =
                if errors.len() > 1 { format!(" (and {} more problems)", errors.len() - 1) } else { String::new() };
            fail(&at.to_string(), format!("{}{more}", what.to_string().to_lowercase()))
        }
        other => fail("json", other.to_string()),
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let buffers = load_buffers(&document, blob, base).map_err(|(field, m)| fail(&field, m))?;
    let (scene, warnings) =
        Flattener { buffers: &buffers, file: path.to_path_buf(), base: base.to_path_buf(), ..Flattener::default() }
            .run(&document)
            .map_err(|(field, m)| fail(&field, m))?;
    for w in warnings {
        warn(w);
    }
    Ok(scene)
}

/// The JSON chunk and the binary chunk of a GLB file, checked against the
/// lengths its header and chunk headers give.
fn split_glb(data: &[u8]) -> std::result::Result<(&[u8], Option<&[u8]>), String> {
    let word =
        |at: usize| -> Option<u32> { data.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])) };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(format!("the file has {} bytes, fewer than the 12 of a GLB header", data.len()));
    };
    if version != 2 {
        return Err(format!("version {version}; glint reads glTF 2.0 (GLB version 2)"));
    }
    if (length as usize) > data.len() {
        return Err(format!("the header says {length} bytes but the file has {} (truncated)", data.len()));
    }
    let data = &data[..length as usize];
    let mut at = 12;
    let mut chunks = Vec::new();
    while at < data.len() {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("chunk {} at byte {at}: its 8-byte header is cut off", chunks.len()));
        };
        let start = at + 8;
        let end = start.checked_add(len as usize).filter(|&e| e <= data.len()).ok_or_else(|| {
            format!(
                "chunk {} at byte {at}: {len} bytes past the end of the file ({} bytes; truncated)",
                chunks.len(),
                data.len()
            )
        })?;
        chunks.push((kind, &data[start..end]));
        at = (end + 3) & !3;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.first() {
        Some(&(JSON, json)) => Ok((json, chunks.get(1).filter(|c| c.0 == BIN).map(|c| c.1))),
        _ => Err("the first chunk is not JSON".into()),
    }
}

type Problem = (String, String);

fn load_buffers(
    document: &gltf::Document,
    blob: Option<&[u8]>,
    base: &Path,
) -> std::result::Result<Vec<Vec<u8>>, Problem> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let field = format!("buffers[{}]", buffer.index());
        let bytes = match buffer.source() {
            gltf::buffer::Source::Bin => match blob {
                Some(b) => b.to_vec(),
                None => return Err((field, "refers to the GLB binary chunk, which the file does not have".into())),
            },
            gltf::buffer::Source::Uri(uri) => read_uri(uri, base).map_err(|m| (format!("{field}.uri"), m))?,
        };
        if bytes.len() < buffer.length() {
            return Err((
                field,
                format!("byteLength is {} but the data has {} bytes (truncated)", buffer.length(), bytes.len()),
            ));
        }
        out.push(bytes);
    }
    Ok(out)
}

/// The bytes a buffer or image URI names: a base64 data URI, or a file
/// relative to the glTF file. The file name is the percent-decoded URI;
/// files written with raw spaces (or other characters URIs should escape)
/// are found as written when the decoded name does not exist.
pub fn read_uri(uri: &str, base: &Path) -> std::result::Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((meta, payload)) = rest.split_once(',') else {
            return Err("a data URI without a ',' before its data".into());
        };
        if !meta.ends_with(";base64") {
            return Err("a data URI that is not base64; glint reads base64 data URIs".into());
        }
        return decode_base64(payload).ok_or_else(|| "a data URI whose base64 data is malformed".into());
    }
    if uri.contains("://") {
        return Err(format!("{uri}: glint reads only relative file URIs and data URIs"));
    }
    let decoded = percent_decode(uri);
    let candidates: Vec<PathBuf> = match &decoded {
        Some(d) if d != uri => vec![base.join(d), base.join(uri)],
        _ => vec![base.join(uri)],
    };
    for candidate in &candidates {
        match std::fs::read(candidate) {
            Ok(bytes) => return Ok(bytes),
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => continue,
            Err(err) => return Err(format!("{}: {err}", candidate.display())),
        }
    }
    Err(format!("{}: no such file", candidates[0].display()))
}

/// `%XX` escapes decoded (UTF-8); `None` when an escape is malformed or the
/// result is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Standard base64 (RFC 4648, `+/`, optional `=` padding); `None` when malformed.
fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits >= 6 {
        return None;
    }
    Some(out)
}

/// The most components an accessor without a buffer view may have (its
/// zeros are allocated, not read): 2^28, 1 GiB of f32.
const MAX_VIEWLESS_COMPONENTS: usize = 1 << 28;

/// One accessor's elements as f32 components (`count * components`), with
/// normalized integers mapped to [0, 1] or [-1, 1] as glTF specifies.
fn read_accessor(accessor: &gltf::Accessor, buffers: &[Vec<u8>]) -> std::result::Result<Vec<f32>, Problem> {
    let field = format!("accessors[{}]", accessor.index());
    let components = accessor.dimensions().multiplicity();
    let count = accessor.count();
    let kind = accessor.data_type();
    let normalized = accessor.normalized();
    let total = count.checked_mul(components).ok_or_else(|| (field.clone(), "count is too large".into()))?;
    // Elements come from a view (whose range is checked before anything is
    // allocated) or are zeros to be replaced by sparse values: bound those.
    if accessor.view().is_none() && total > MAX_VIEWLESS_COMPONENTS {
        return Err((field, format!("count {count} without a bufferView is too large")));
    }
    let mut out = Vec::new();
    if let Some(view) = accessor.view() {
        let (bytes, stride) = view_bytes(&view, buffers, accessor.size(), &field)?;
        let start = accessor.offset();
        let element = accessor.size();
        if count > 0 {
            let end = start.checked_add((count - 1).saturating_mul(stride)).and_then(|e| e.checked_add(element));
            if end.is_none_or(|e| e > bytes.len()) {
                return Err((
                    field,
                    format!(
                        "{count} elements of {element} bytes at offset {start}, stride {stride}, run past the end of bufferViews[{}] ({} bytes)",
                        view.index(),
                        bytes.len()
                    ),
                ));
            }
        }
        out = vec![0.0f32; total];
        for i in 0..count {
            let at = start + i * stride;
            for c in 0..components {
                out[i * components + c] = component(bytes, at + c * kind.size(), kind, normalized);
            }
        }
    }
    if out.is_empty() {
        out = vec![0.0f32; total];
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        let indices = sparse.indices();
        let index_type = match indices.index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let sparse_field = format!("{field}.sparse");
        let (ib, _) = view_bytes(&indices.view(), buffers, index_type.size(), &sparse_field)?;
        let (vb, _) = view_bytes(&sparse.values().view(), buffers, accessor.size(), &sparse_field)?;
        let (io, vo) = (indices.offset(), sparse.values().offset());
        if io.saturating_add(n.saturating_mul(index_type.size())) > ib.len()
            || vo.saturating_add(n.saturating_mul(accessor.size())) > vb.len()
        {
            return Err((sparse_field, format!("{n} entries run past the end of their buffer views")));
        }
        for k in 0..n {
            let target = component(ib, io + k * index_type.size(), index_type, false) as usize;
            if target >= count {
                return Err((sparse_field, format!("entry {k}: index {target} out of range ({count} elements)")));
            }
            for c in 0..components {
                out[target * components + c] =
                    component(vb, vo + k * accessor.size() + c * kind.size(), kind, normalized);
            }
        }
    }
    Ok(out)
}

/// A buffer view's bytes and its stride (the element size where the view
/// gives none), checked against its buffer.
fn view_bytes<'b>(
    view: &gltf::buffer::View,
    buffers: &'b [Vec<u8>],
    element: usize,
    field: &str,
) -> std::result::Result<(&'b [u8], usize), Problem> {
    let buffer = &buffers[view.buffer().index()];
    let (start, len) = (view.offset(), view.length());
    let Some(bytes) = start.checked_add(len).and_then(|end| buffer.get(start..end)) else {
        return Err((
            format!("bufferViews[{}]", view.index()),
            format!(
                "bytes {start}..{} are past the end of buffers[{}] ({} bytes)",
                start.saturating_add(len),
                view.buffer().index(),
                buffer.len()
            ),
        ));
    };
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err((
            format!("bufferViews[{}].byteStride", view.index()),
            format!("{stride} is less than the {element}-byte elements of {field}"),
        ));
    }
    Ok((bytes, stride))
}

/// One component at byte `at` (in range: checked by the caller).
#[inline]
fn component(bytes: &[u8], at: usize, kind: DataType, normalized: bool) -> f32 {
    let b = &bytes[at..at + kind.size()];
    match kind {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U8 if normalized => b[0] as f32 / 255.0,
        DataType::U8 => b[0] as f32,
        DataType::I8 if normalized => (b[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f32,
        DataType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

/// Index accessors as u32, exactly (not through f32).
fn read_indices(accessor: &gltf::Accessor, buffers: &[Vec<u8>]) -> std::result::Result<Vec<u32>, Problem> {
    let field = format!("accessors[{}]", accessor.index());
    let kind = accessor.data_type();
    if accessor.dimensions() != Dimensions::Scalar || !matches!(kind, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err((field, "indices must be SCALAR unsigned bytes, shorts or ints".into()));
    }
    if accessor.sparse().is_some() || accessor.view().is_none() {
        // Rare for indices; read through the general path (exact below 2^24).
        return Ok(read_accessor(accessor, buffers)?.into_iter().map(|v| v as u32).collect());
    }
    let view = accessor.view().unwrap_or_else(|| unreachable!());
    let (bytes, stride) = view_bytes(&view, buffers, kind.size(), &field)?;
    let (count, start) = (accessor.count(), accessor.offset());
    if count > 0 && start.saturating_add((count - 1).saturating_mul(stride)).saturating_add(kind.size()) > bytes.len() {
        return Err((
            field,
            format!(
                "{count} indices at offset {start} run past the end of bufferViews[{}] ({} bytes)",
                view.index(),
                bytes.len()
            ),
        ));
    }
    Ok((0..count)
        .map(|i| {
            let b = &bytes[start + i * stride..];
            match kind {
                DataType::U8 => b[0] as u32,
                DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            }
        })
        .collect())
}

#[derive(Default)]
struct Flattener<'a> {
    buffers: &'a [Vec<u8>],
    /// The glTF file and its folder (image URIs are relative to it).
    file: PathBuf,
    base: PathBuf,
    warnings: Vec<String>,
    mesh: Mesh,
    lights: Vec<Light>,
    cameras: Vec<GltfCamera>,
    /// glTF material index (`None`: the default material) -> mesh slot.
    slots: Vec<(Option<usize>, u32)>,
    materials: Vec<GltfMaterialInfo>,
    /// Per slot: double sided, visible.
    slot_flags: Vec<(bool, bool)>,
    skipped_primitives: usize,
    any_colors: bool,
    any_texcoords: bool,
    /// Per vertex added so far, whether it had colours / texcoords of its own
    /// (filled with defaults otherwise).
    colors: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    hard_spots: usize,
    unlit_colors: bool,
}

impl Flattener<'_> {
    fn run(mut self, document: &gltf::Document) -> std::result::Result<(GltfScene, Vec<String>), Problem> {
        let roots: Vec<gltf::Node> = match document.default_scene().or_else(|| document.scenes().next()) {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; document.nodes().len()];
                for node in document.nodes() {
                    for child in node.children() {
                        is_child[child.index()] = true;
                    }
                }
                document.nodes().filter(|n| !is_child[n.index()]).collect()
            }
        };
        // The specification's hierarchy is disjoint trees: a node with two
        // parents would be drawn twice (and could make the walk explode);
        // a cycle is caught by the depth below.
        let mut parent = vec![None; document.nodes().len()];
        for node in document.nodes() {
            for child in node.children() {
                if let Some(other) = parent[child.index()].replace(node.index()) {
                    return Err((
                        format!("nodes[{}]", child.index()),
                        format!("is a child of both nodes[{other}] and nodes[{}]", node.index()),
                    ));
                }
            }
        }
        let mut stack: Vec<(gltf::Node, Mat4, usize)> =
            roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY, 0)).collect();
        let node_count = document.nodes().len();
        while let Some((node, parent, depth)) = stack.pop() {
            if depth > node_count {
                return Err((format!("nodes[{}]", node.index()), "the node hierarchy has a cycle".into()));
            }
            let local = Mat4::from_cols_array_2d(&node.transform().matrix());
            let world = parent * local;
            if !world.is_finite() {
                return Err((format!("nodes[{}]", node.index()), "its transform is not finite".into()));
            }
            if let Some(mesh) = node.mesh() {
                self.add_mesh(&mesh, world)?;
            }
            if let Some(camera) = node.camera() {
                self.add_camera(&camera, world)?;
            }
            if let Some(light) = node.light() {
                self.add_light(&light, world)?;
            }
            for child in node.children().collect::<Vec<_>>().into_iter().rev() {
                stack.push((child, world, depth + 1));
            }
        }
        self.finish()
    }

    fn slot(&mut self, material: &gltf::Material) -> std::result::Result<u32, Problem> {
        if let Some(&(_, slot)) = self.slots.iter().find(|(i, _)| *i == material.index()) {
            return Ok(slot);
        }
        let field = match material.index() {
            Some(i) => format!("materials[{i}]"),
            None => "materials (the default material)".into(),
        };
        let name = match (material.name(), material.index()) {
            (Some(n), _) => n.to_owned(),
            (None, Some(i)) => format!("material {i}"),
            (None, None) => "default".into(),
        };
        let pbr = material.pbr_metallic_roughness();
        let base = Vec4::from_array(pbr.base_color_factor());
        let (metallic, roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
        let unlit = material.unlit();
        let mut m = if unlit {
            Material {
                emission: base.truncate(),
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                shininess: 0.0,
                brdf: Some(crate::material::Brdf::Lambert),
                ..Material::default()
            }
        } else {
            let mut m = Material::metallic_roughness(base.truncate(), metallic, roughness.clamp(0.01, 1.0))
                .map_err(|e| (field.clone(), e.to_string()))?;
            m.emission = Vec3::from_array(material.emissive_factor()) * material.emissive_strength().unwrap_or(1.0);
            m
        };
        let (visible, mode) = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => (true, "OPAQUE"),
            gltf::material::AlphaMode::Mask => (base.w >= material.alpha_cutoff().unwrap_or(0.5), "MASK"),
            gltf::material::AlphaMode::Blend => {
                self.warnings
                    .push(format!("{field}: alphaMode BLEND is drawn as MASK with cutoff 0.5 (glint does not blend)"));
                m.opacity = base.w.clamp(0.0, 1.0);
                (base.w >= 0.5, "BLEND")
            }
        };
        m.validate().map_err(|e| (field.clone(), e.to_string()))?;
        let tex = |info: Option<gltf::texture::Info>| {
            info.map(|i| TextureRef {
                texture: i.texture().index(),
                image: Some(i.texture().source().index()),
                sampler: i.texture().sampler().index(),
                tex_coord: i.tex_coord(),
            })
        };
        let normal = material.normal_texture().map(|i| TextureRef {
            texture: i.texture().index(),
            image: Some(i.texture().source().index()),
            sampler: i.texture().sampler().index(),
            tex_coord: i.tex_coord(),
        });
        let occlusion = material.occlusion_texture().map(|i| TextureRef {
            texture: i.texture().index(),
            image: Some(i.texture().source().index()),
            sampler: i.texture().sampler().index(),
            tex_coord: i.tex_coord(),
        });
        let slot = self.mesh.materials.len() as u32;
        let mut maps = Vec::new();
        if !unlit {
            // The base colour and metallic-roughness textures feed glTF's
            // model per texel (`Material::metallic_roughness`'s mapping, in
            // the shade stage); the base colour's map sits in the diffuse slot.
            if let Some(info) = pbr.base_color_texture() {
                if let Some(map) = self.info_map(&info, &field, "baseColorTexture")? {
                    maps.push(MapFile { slot: MapSlot::Diffuse, ..map });
                }
            }
            if let Some(info) = pbr.metallic_roughness_texture() {
                let what = "metallicRoughnessTexture";
                if let Some(map) = self.info_map(&info, &field, what)? {
                    maps.push(MapFile { slot: MapSlot::MetallicRoughness, ..map });
                }
            }
            if let Some(info) = material.normal_texture() {
                let (texture, tex_coord, scale) = (info.texture(), info.tex_coord(), info.scale());
                if let Some(map) = self.map_file(&texture, tex_coord, &field, "normalTexture")? {
                    maps.push(MapFile { slot: MapSlot::Normal, bump_multiplier: scale, ..map });
                }
            }
            if let Some(info) = material.occlusion_texture() {
                let (texture, tex_coord, strength) = (info.texture(), info.tex_coord(), info.strength());
                if let Some(map) = self.map_file(&texture, tex_coord, &field, "occlusionTexture")? {
                    maps.push(MapFile { slot: MapSlot::Occlusion, bump_multiplier: strength, ..map });
                }
            }
            if let Some(info) = material.emissive_texture() {
                if let Some(map) = self.info_map(&info, &field, "emissiveTexture")? {
                    maps.push(MapFile { slot: MapSlot::Emission, ..map });
                }
            }
        }
        self.mesh.materials.push(NamedMaterial { name: name.clone(), material: m, maps });
        self.materials.push(GltfMaterialInfo {
            name,
            base_color: base,
            metallic,
            roughness,
            unlit,
            double_sided: material.double_sided(),
            alpha_mode: mode,
            base_color_texture: tex(pbr.base_color_texture()),
            metallic_roughness_texture: tex(pbr.metallic_roughness_texture()),
            normal_texture: normal,
            occlusion_texture: occlusion,
            emissive_texture: tex(material.emissive_texture()),
        });
        self.slot_flags.push((material.double_sided(), visible));
        self.slots.push((material.index(), slot));
        Ok(slot)
    }

    /// [`Self::map_file`] of a texture reference with its
    /// `KHR_texture_transform` (whose `texCoord`, when given, overrides the
    /// reference's).
    fn info_map(
        &mut self,
        info: &gltf::texture::Info,
        field: &str,
        what: &str,
    ) -> std::result::Result<Option<MapFile>, Problem> {
        let (tex_coord, transform) = match info.texture_transform() {
            Some(t) => {
                (t.tex_coord().unwrap_or(info.tex_coord()), UvTransform::gltf(t.offset(), t.rotation(), t.scale()))
            }
            None => (info.tex_coord(), UvTransform::default()),
        };
        Ok(self.map_file(&info.texture(), tex_coord, field, what)?.map(|map| MapFile { transform, ..map }))
    }

    /// The image (a file, or the bytes of one held in a buffer view or
    /// data URI) and sampler of a texture, for the scene to read
    /// ([`crate::texture::TextureTable::resolve`]); `None`, with a warning,
    /// for what glint does not texture yet (a `TEXCOORD_n` other than 0).
    fn map_file(
        &mut self,
        texture: &gltf::Texture,
        tex_coord: u32,
        field: &str,
        what: &str,
    ) -> std::result::Result<Option<MapFile>, Problem> {
        if tex_coord != 0 {
            self.warnings.push(format!(
                "{field}: {what} reads TEXCOORD_{tex_coord}; glint textures from TEXCOORD_0 only, so it is not applied"
            ));
            return Ok(None);
        }
        let image = texture.source();
        let inside = || PathBuf::from(format!("{}#images[{}]", self.file.display(), image.index()));
        let (path, embedded) = match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                // As buffers: the percent-decoded name, else the name as written.
                let path = match percent_decode(uri) {
                    Some(d) if d != uri && self.base.join(&d).exists() => self.base.join(d),
                    _ => self.base.join(uri),
                };
                (path, None)
            }
            gltf::image::Source::Uri { uri, .. } => {
                let bytes = read_uri(uri, &self.base).map_err(|m| (format!("images[{}].uri", image.index()), m))?;
                (inside(), Some(Arc::new(bytes)))
            }
            gltf::image::Source::View { view, .. } => {
                let (bytes, _) = view_bytes(&view, self.buffers, 1, "an image")?;
                (inside(), Some(Arc::new(bytes.to_vec())))
            }
        };
        let sampler = texture.sampler();
        // glTF leaves the filter undefined: trilinear; the mipmapped
        // minifying filters are read as trilinear.
        let filter = match sampler.min_filter() {
            Some(gltf::texture::MinFilter::Nearest) => Filter::Nearest,
            Some(gltf::texture::MinFilter::Linear) => Filter::Bilinear,
            _ => Filter::Trilinear,
        };
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        Ok(Some(MapFile {
            slot: MapSlot::Diffuse,
            path,
            embedded,
            sampler: Sampler { filter, wrap_s: wrap(sampler.wrap_s()), wrap_t: wrap(sampler.wrap_t()), anisotropy: 1 },
            transform: UvTransform::default(),
            bump_multiplier: 1.0,
            source: (self.file.clone(), 0),
        }))
    }

    fn add_mesh(&mut self, mesh: &gltf::Mesh, world: Mat4) -> std::result::Result<(), Problem> {
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        let mirrored = Mat3::from_mat4(world).determinant() < 0.0;
        for primitive in mesh.primitives() {
            let field = format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index());
            let mode = primitive.mode();
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                self.skipped_primitives += 1;
                continue;
            }
            let Some(position_accessor) = primitive.get(&Semantic::Positions) else {
                return Err((format!("{field}.attributes"), "has no POSITION".into()));
            };
            let positions = read_vec3(&position_accessor, self.buffers, &field, "POSITION")?;
            let n = positions.len();
            let normals = match primitive.get(&Semantic::Normals) {
                Some(a) => Some(read_vec3(&a, self.buffers, &field, "NORMAL")?),
                None => None,
            };
            let colors = match primitive.get(&Semantic::Colors(0)) {
                Some(a) if matches!(a.dimensions(), Dimensions::Vec3 | Dimensions::Vec4) => {
                    let k = a.dimensions().multiplicity();
                    let flat = read_accessor(&a, self.buffers)?;
                    Some(flat.chunks_exact(k).map(|c| Vec3::new(c[0], c[1], c[2])).collect::<Vec<_>>())
                }
                Some(a) => return Err((format!("accessors[{}]", a.index()), "COLOR_0 must be VEC3 or VEC4".into())),
                None => None,
            };
            let texcoords = match primitive.get(&Semantic::TexCoords(0)) {
                Some(a) => Some(read_vec2(&a, self.buffers, &field, "TEXCOORD_0")?),
                None => None,
            };
            for (what, len) in [
                ("NORMAL", normals.as_ref().map(Vec::len)),
                ("COLOR_0", colors.as_ref().map(Vec::len)),
                ("TEXCOORD_0", texcoords.as_ref().map(Vec::len)),
            ] {
                if let Some(len) = len.filter(|&l| l != n) {
                    return Err((format!("{field}.attributes.{what}"), format!("{len} elements for {n} positions")));
                }
            }
            let indices = match primitive.indices() {
                Some(a) => read_indices(&a, self.buffers)?,
                None => (0..n as u32).collect(),
            };
            if let Some((k, &bad)) = indices.iter().enumerate().find(|(_, &i)| i as usize >= n) {
                return Err((format!("{field}.indices"), format!("index {k} is {bad}, out of range ({n} vertices)")));
            }
            let mut triangles = assemble(&indices, mode);
            if mirrored {
                for t in &mut triangles {
                    t.swap(1, 2);
                }
            }
            let slot = self.slot(&primitive.material())?;
            let (double_sided, visible) = self.slot_flags[slot as usize];
            if !visible {
                continue;
            }
            let base_k_d = self.mesh.materials[slot as usize].material.diffuse;
            if colors.is_some() && self.materials[slot as usize].unlit {
                self.unlit_colors = true;
            }
            let world_positions: Vec<Vec3> = positions.iter().map(|&p| world.transform_point3(p)).collect();
            let world_normals: Option<Vec<Vec3>> = normals.map(|ns| {
                ns.iter()
                    .map(|&nv| {
                        let w = (normal_matrix * nv).normalize_or_zero();
                        if w == Vec3::ZERO {
                            Vec3::Y
                        } else {
                            w
                        }
                    })
                    .collect()
            });
            let vertex_color = |i: usize| colors.as_ref().map_or(base_k_d, |c| c[i] * base_k_d);
            let vertex_uv = |i: usize| texcoords.as_ref().map_or(Vec2::ZERO, |t| Vec2::new(t[i].x, 1.0 - t[i].y));
            self.any_colors |= colors.is_some();
            self.any_texcoords |= texcoords.is_some();
            match world_normals {
                Some(ns) => {
                    let first = self.mesh.positions.len() as u32;
                    self.mesh.positions.extend_from_slice(&world_positions);
                    self.mesh.normals.extend_from_slice(&ns);
                    self.colors.extend((0..n).map(vertex_color));
                    self.texcoords.extend((0..n).map(vertex_uv));
                    self.push_triangles(triangles.iter().map(|t| t.map(|i| i + first)), slot, double_sided);
                }
                None => {
                    // The specification's rule: flat normals.
                    let mut flat = Vec::with_capacity(triangles.len());
                    for t in &triangles {
                        let first = self.mesh.positions.len() as u32;
                        let p = t.map(|i| world_positions[i as usize]);
                        let nv = super::normals::face_normal(p[0], p[1], p[2]);
                        let nv = if nv == Vec3::ZERO { Vec3::Y } else { nv };
                        for &i in t {
                            self.mesh.positions.push(world_positions[i as usize]);
                            self.mesh.normals.push(nv);
                            self.colors.push(vertex_color(i as usize));
                            self.texcoords.push(vertex_uv(i as usize));
                        }
                        flat.push([first, first + 1, first + 2]);
                    }
                    self.push_triangles(flat.into_iter(), slot, double_sided);
                }
            }
        }
        Ok(())
    }

    /// Triangles of one slot; a double-sided slot's are followed by their
    /// reversed twins on copies of their vertices with negated normals.
    fn push_triangles(&mut self, triangles: impl Iterator<Item = [u32; 3]>, slot: u32, double_sided: bool) {
        let start = self.mesh.triangles.len();
        self.mesh.triangles.extend(triangles);
        let added = self.mesh.triangles.len() - start;
        self.mesh.triangle_materials.extend(std::iter::repeat_n(slot, added));
        if !double_sided || added == 0 {
            return;
        }
        let lo = self.mesh.triangles[start..].iter().flatten().copied().min().unwrap_or(0) as usize;
        let hi = self.mesh.triangles[start..].iter().flatten().copied().max().unwrap_or(0) as usize + 1;
        let offset = self.mesh.positions.len() - lo;
        for i in lo..hi {
            let (p, nv, c, t) = (self.mesh.positions[i], self.mesh.normals[i], self.colors[i], self.texcoords[i]);
            self.mesh.positions.push(p);
            self.mesh.normals.push(-nv);
            self.colors.push(c);
            self.texcoords.push(t);
        }
        for k in start..start + added {
            let [a, b, c] = self.mesh.triangles[k];
            self.mesh.triangles.push([a + offset as u32, c + offset as u32, b + offset as u32]);
        }
        self.mesh.triangle_materials.extend(std::iter::repeat_n(slot, added));
    }

    fn add_camera(&mut self, camera: &gltf::Camera, world: Mat4) -> std::result::Result<(), Problem> {
        let field = format!("cameras[{}]", camera.index());
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(Vec3::NEG_Z);
        let up = world.transform_vector3(Vec3::Y);
        let (projection, near, far, aspect) = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => (
                Projection::Perspective { fov_y_deg: p.yfov().to_degrees() },
                p.znear(),
                p.zfar().unwrap_or(1000.0 * p.znear()),
                p.aspect_ratio(),
            ),
            gltf::camera::Projection::Orthographic(o) => (
                Projection::Orthographic { height: 2.0 * o.ymag().abs() },
                o.znear().max(0.0),
                o.zfar(),
                Some((o.xmag() / o.ymag()).abs()).filter(|a| a.is_finite() && *a > 0.0),
            ),
        };
        // glint's near plane must be > 0; an orthographic znear of 0 becomes
        // a small fraction of far.
        let near = if near > 0.0 { near } else { far * 1e-6 };
        let c = Camera { eye, target: eye + forward.normalize_or_zero(), up, projection, near, far };
        c.validate().map_err(|e| (field, e.to_string()))?;
        let name = camera.name().map_or_else(|| format!("camera {}", camera.index()), str::to_owned);
        self.cameras.push(GltfCamera { name, camera: c, aspect_ratio: aspect });
        Ok(())
    }

    fn add_light(&mut self, light: &gltf::khr_lights_punctual::Light, world: Mat4) -> std::result::Result<(), Problem> {
        use gltf::khr_lights_punctual::Kind;
        let field = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
        let rgb = Vec3::from_array(light.color()) * light.intensity() / std::f32::consts::PI;
        let color = LightColor { ambient: Vec3::ZERO, diffuse: rgb, specular: rgb };
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let inverse_square = Attenuation { constant: 0.0, linear: 0.0, quadratic: 1.0 };
        // `range` is in world units: the extension says a node's scale
        // moves the light but changes none of its properties.
        let range = light.range();
        let l = match light.kind() {
            Kind::Directional => Light::Directional(DirectionalLight { shadows: false, direction, color }),
            Kind::Point => {
                Light::Point(PointLight { shadows: false, position, attenuation: inverse_square, range, color })
            }
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                let cutoff_deg = outer_cone_angle.to_degrees().clamp(1e-3, 90.0);
                let inner = inner_cone_angle.to_degrees().max(0.0);
                // The specification requires inner < outer; a file that
                // breaks it gets the limit of the smooth edge, a hard one.
                if inner >= cutoff_deg {
                    self.hard_spots += 1;
                }
                Light::Spot(SpotLight {
                    shadows: false,
                    position,
                    direction,
                    cutoff_deg,
                    exponent: 0.0,
                    inner_cutoff_deg: (inner < cutoff_deg).then_some(inner),
                    attenuation: inverse_square,
                    range,
                    color,
                })
            }
        };
        l.validate().map_err(|e| (field, e.to_string()))?;
        self.lights.push(l);
        Ok(())
    }

    fn finish(mut self) -> std::result::Result<(GltfScene, Vec<String>), Problem> {
        if self.skipped_primitives > 0 {
            self.warnings.push(format!(
                "{} point or line primitive(s) skipped (glint draws triangles)",
                self.skipped_primitives
            ));
        }
        if self.hard_spots > 0 {
            self.warnings.push(format!(
                "{} spot light(s) with innerConeAngle >= outerConeAngle (the specification requires less): drawn with a hard edge at outerConeAngle",
                self.hard_spots
            ));
        }
        if self.unlit_colors {
            self.warnings.push("COLOR_0 on KHR_materials_unlit materials is ignored".into());
        }
        if self.any_colors {
            self.mesh.colors = self.colors;
        }
        if self.any_texcoords {
            self.mesh.texcoords = self.texcoords;
        }
        if self.mesh.materials.is_empty() {
            self.mesh.triangle_materials.clear();
        }
        Ok((
            GltfScene { mesh: self.mesh, materials: self.materials, lights: self.lights, cameras: self.cameras },
            self.warnings,
        ))
    }
}

/// An attribute accessor of `n` finite components, flat.
fn read_floats(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    n: usize,
    field: &str,
    what: &str,
) -> std::result::Result<Vec<f32>, Problem> {
    if accessor.dimensions().multiplicity() != n {
        return Err((format!("{field}.attributes.{what}"), format!("must have {n} components")));
    }
    let flat = read_accessor(accessor, buffers)?;
    if let Some(k) = flat.iter().position(|v| !v.is_finite()) {
        return Err((format!("accessors[{}]", accessor.index()), format!("element {} is not finite", k / n)));
    }
    Ok(flat)
}

fn read_vec3(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    field: &str,
    what: &str,
) -> std::result::Result<Vec<Vec3>, Problem> {
    Ok(read_floats(accessor, buffers, 3, field, what)?.chunks_exact(3).map(Vec3::from_slice).collect())
}

fn read_vec2(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    field: &str,
    what: &str,
) -> std::result::Result<Vec<Vec2>, Problem> {
    Ok(read_floats(accessor, buffers, 2, field, what)?.chunks_exact(2).map(Vec2::from_slice).collect())
}

/// Triangles from a primitive's indices: lists as they are, strips and fans
/// expanded as the glTF specification numbers them (strip triangle `i` is
/// `{v_i, v_{i+1+i%2}, v_{i+2-i%2}}`, fan triangle `i` is `{v_{i+1},
/// v_{i+2}, v_0}`); triangles that repeat an index are dropped.
pub fn assemble(indices: &[u32], mode: Mode) -> Vec<[u32; 3]> {
    let tris: Vec<[u32; 3]> = match mode {
        Mode::Triangles => indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| [indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]])
            .collect(),
        Mode::TriangleFan => {
            (0..indices.len().saturating_sub(2)).map(|i| [indices[i + 1], indices[i + 2], indices[0]]).collect()
        }
        _ => Vec::new(),
    };
    tris.into_iter().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent_decoding() {
        assert_eq!(decode_base64("AAECAw==").unwrap(), vec![0, 1, 2, 3]);
        assert_eq!(decode_base64("TWFu").unwrap(), b"Man");
        assert_eq!(decode_base64("TWE").unwrap(), b"Ma");
        assert!(decode_base64("T").is_none());
        assert!(decode_base64("TW!u").is_none());
        assert_eq!(percent_decode("Box%20With%20Spaces.bin").unwrap(), "Box With Spaces.bin");
        assert_eq!(percent_decode("a%2").as_deref(), None);
    }

    #[test]
    fn strips_and_fans_follow_the_specification() {
        // Strip 0 1 2 3 4: (0 1 2), (1 3 2) (every other one reversed), (2 3 4).
        assert_eq!(assemble(&[0, 1, 2, 3, 4], Mode::TriangleStrip), vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        // Fan 0 1 2 3: (1 2 0), (2 3 0), each counter-clockwise as (0 1 2), (0 2 3).
        assert_eq!(assemble(&[0, 1, 2, 3], Mode::TriangleFan), vec![[1, 2, 0], [2, 3, 0]]);
        // A degenerate restart triangle is dropped.
        assert_eq!(assemble(&[0, 1, 1, 2], Mode::TriangleStrip), Vec::<[u32; 3]>::new());
        assert_eq!(assemble(&[0, 1, 2, 3, 4, 5, 6], Mode::Triangles), vec![[0, 1, 2], [3, 4, 5]]);
    }
}
