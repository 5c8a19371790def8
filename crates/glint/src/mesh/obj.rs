//! Wavefront OBJ meshes with their MTL materials.
//!
//! Design rule: every problem is reported with its file and line. glint reads
//! an OBJ file once, statement by statement, checking each statement it uses
//! and building the mesh as it goes; it stops at the first bad one with an
//! [`Error::Syntax`] naming it. MTL files are checked the same way, and only
//! their checked statements are handed to the `tobj` crate, which assembles
//! the materials (it reports errors without a line, and panics on a few
//! malformed inputs, such as `Kd` with two numbers).
//!
//! What is read:
//! - `v x y z [w]` (divided by `w`), `vn`, `f` with `v`, `v/vt`, `v//vn` or
//!   `v/vt/vn` vertices and negative (relative) indices; polygons are split
//!   into triangle fans (convex polygons come out right). Every index must
//!   refer to an element defined before the face. All models (`o`, `g`) of a
//!   file are merged into one [`Mesh`]. A line ending in `\` continues on the
//!   next one (messages name the statement's first line); a comment does not.
//! - Normals: the file's `vn`, renormalized, when every face vertex has one;
//!   if any face vertex lacks one, all normals are generated
//!   ([`NormalWeighting::Angle`]), since mixing given and generated normals
//!   across a surface shows seams. A zero-length `vn` is replaced by the
//!   generated normal of that vertex. Vertices are shared by position, given
//!   normal and texture coordinate, and numbered in the order the faces first
//!   use them: a texture seam (one position, two `vt`) is two vertices, with
//!   the same normal (normals are generated on the mesh shared by position
//!   and normal alone, so the seam does not show).
//! - Texture coordinates: `vt u [v [w]]` (`v` 0 when absent, `w` ignored),
//!   kept as given (OBJ's `t = 0` is the image's bottom row, glint's
//!   convention too) when every face vertex names one; if any face vertex
//!   lacks one, the mesh has none ([`Mesh::texcoords`] empty).
//! - Materials: `mtllib` (several files on one line are allowed) and
//!   `usemtl`; [`Mesh::materials`] lists the libraries' materials in file
//!   order, and `triangle_materials` indexes it. Faces before the first
//!   `usemtl` get an extra last material named `default` (OpenGL's default
//!   material). A `usemtl` naming no material of the libraries loaded before
//!   it is an error; without any `mtllib` the names are ignored and the mesh
//!   has no materials (the scene's material applies).
//! - MTL statements `Ka Kd Ks Ke` (`r g b`, or `r` alone for grey), `Ns`
//!   (the shininess, used as given), `d` (opacity) or `Tr` (1 - opacity) and
//!   `illum`: 0 is unlit, the colour is `Kd` (emission = `Kd`, no ambient,
//!   diffuse or specular); 1 has no specular term; 2 and above, or no
//!   `illum`, use every term. Absent values are OpenGL's defaults: `Ka` 0.2,
//!   `Kd` 0.8, `Ks` 0, `Ke` 0, `Ns` 0, opacity 1.
//! - MTL texture maps `map_Kd map_Ka map_Ks map_Ke map_Ns map_d norm bump
//!   map_Bump` with the options `-s`, `-o`, `-clamp`, `-bm` (others read and
//!   ignored, see docs/scene-format.md), file names with spaces and `\`
//!   separators, resolved against the MTL file's folder: kept as
//!   [`NamedMaterial::maps`] and read when the mesh joins a scene.
//!
//! What is ignored: vertex
//! colours, smoothing groups, polylines (`l`), points, free-form geometry and
//! MTL statements not listed above (`Ni`, `Tf`, physically based extensions).
//! Text that is not UTF-8 is read with replacement characters; a leading
//! byte order mark is skipped.

use std::collections::{HashMap, HashSet};
use std::io::BufRead;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::normals::{vertex_normals, NormalWeighting};
use super::{Mesh, NamedMaterial};
use crate::error::{Error, Result};
use crate::material::{BrdfParams, Material};
use crate::texture::{MapFile, MapSlot, MaterialMaps, Sampler, UvTransform, Wrap};

/// Load an OBJ file and the MTL files it names (relative to the OBJ's
/// folder) into one triangle mesh. See the module documentation for what is
/// supported; every error names the file and, for a bad statement, its line.
///
/// The file is read once, as a stream: what stays in memory is its vertices,
/// normals and triangle corners, never its text.
pub fn load(path: &Path) -> Result<Mesh> {
    let file = std::fs::File::open(path).map_err(|err| Error::io(path, &err))?;
    let mut statements = Statements::new(std::io::BufReader::with_capacity(1 << 16, file));
    let mut reader = ObjReader::new(path);
    let mut text = String::new();
    while let Some(line) = statements.next(&mut text).map_err(|err| Error::io(path, &err))? {
        if let Err(err) = reader.statement(line, text.trim()) {
            return Err(reader.first_error(err, &mut statements));
        }
    }
    let mesh = reader.finish().map_err(|err| err.in_file(path))?;
    mesh.validate().map_err(|err| err.in_file(path))?;
    Ok(mesh)
}

/// The file as text: invalid UTF-8 replaced, a byte order mark removed.
fn read_text(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    let text = String::from_utf8_lossy(&bytes);
    Ok(text.strip_prefix('\u{feff}').unwrap_or(&text).to_owned())
}

/// What the operating system said, briefly.
fn io_reason(err: &std::io::Error) -> String {
    match err.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_owned(),
        _ => err.to_string(),
    }
}

fn syntax(path: &Path, line: usize, message: String) -> Error {
    Error::Syntax { path: path.to_path_buf(), line, message }
}

/// A statement as quoted in messages: at most 60 characters.
fn quote(statement: &str) -> String {
    match statement.char_indices().nth(57) {
        Some((cut, _)) if statement.chars().count() > 60 => format!("{}...", &statement[..cut]),
        _ => statement.to_owned(),
    }
}

/// The text after a statement's keyword.
fn argument<'a>(line: &'a str, keyword: &str) -> &'a str {
    line[keyword.len()..].trim()
}

/// The message for a token that is not a number.
fn not_a_number(token: &str) -> String {
    let hint = if token.starts_with('#') { " (comments must be on lines of their own)" } else { "" };
    format!("`{token}` is not a number{hint}")
}

/// Parse a statement's numeric arguments.
fn numbers<'a>(tokens: impl Iterator<Item = &'a str>) -> Result<Vec<f32>, String> {
    tokens.map(|t| t.parse::<f32>().map_err(|_| not_a_number(t))).collect()
}

/// Parse a statement's numeric arguments without allocating: the first `N`
/// values and how many there are. Every argument must be a number.
fn numbers_up_to<'a, const N: usize>(tokens: impl Iterator<Item = &'a str>) -> Result<([f32; N], usize), String> {
    let mut values = [0.0; N];
    let mut count = 0;
    for token in tokens {
        let value = token.parse::<f32>().map_err(|_| not_a_number(token))?;
        if let Some(slot) = values.get_mut(count) {
            *slot = value;
        }
        count += 1;
    }
    Ok((values, count))
}

/// The statements of a text stream: lines without their line ends, invalid
/// UTF-8 replaced, a leading byte order mark removed, a line that ends in
/// `\` (a comment excepted) joined to the next.
struct Statements<R> {
    reader: R,
    bytes: Vec<u8>,
    /// Lines read so far.
    line: usize,
}

impl<R: BufRead> Statements<R> {
    fn new(reader: R) -> Self {
        Statements { reader, bytes: Vec::new(), line: 0 }
    }

    /// Read the next statement into `text`; returns the number of its first
    /// line, or `None` at the end of the stream.
    fn next(&mut self, text: &mut String) -> std::io::Result<Option<usize>> {
        text.clear();
        let mut first = None;
        loop {
            self.bytes.clear();
            if self.reader.read_until(b'\n', &mut self.bytes)? == 0 {
                return Ok(first);
            }
            self.line += 1;
            let bytes = self.bytes.strip_suffix(b"\n").unwrap_or(&self.bytes);
            let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
            let piece = String::from_utf8_lossy(bytes);
            text.push_str(if self.line == 1 { piece.strip_prefix('\u{feff}').unwrap_or(&piece) } else { &piece });
            first.get_or_insert(self.line);
            let end = text.trim_end();
            if !end.ends_with('\\') || text.trim_start().starts_with('#') {
                return Ok(first);
            }
            let joint = end[..end.len() - 1].trim_end().len();
            text.truncate(joint);
            text.push(' ');
        }
    }
}

/// "No such element": a face vertex without a normal.
const NONE: u32 = u32::MAX;

/// A face vertex: indices into the file's positions, texture coordinates
/// and normals (0-based, [`NONE`] for a missing one).
#[derive(Clone, Copy)]
struct Corner {
    position: u32,
    texcoord: u32,
    normal: u32,
}

/// An OBJ file being read: what its statements so far have defined.
struct ObjReader<'a> {
    path: &'a Path,
    folder: &'a Path,
    positions: Vec<Vec3>,
    /// The `vn` values as given (not yet normalized).
    normals: Vec<Vec3>,
    /// The `vt` values `(u, v)`.
    texcoords: Vec<Vec2>,
    /// Every face's triangles in file order, fan-split.
    triangles: Vec<[Corner; 3]>,
    /// Number of `f` statements.
    faces: usize,
    /// `(first triangle, material)` wherever the material of the faces
    /// changes: an index into `materials`, `None` before any `usemtl` (or
    /// without libraries).
    material_runs: Vec<(usize, Option<usize>)>,
    /// The material the next face gets.
    material: Option<usize>,
    /// Each `mtllib` argument so far, for messages.
    libraries: Vec<String>,
    /// The materials of those libraries, in file order, and each name's
    /// index in it (a name defined twice: the later one).
    materials: Vec<tobj::Material>,
    material_slots: HashMap<String, usize>,
    /// Every `newmtl` name of those libraries.
    material_names: HashSet<String>,
    /// The texture maps of each material, by name.
    material_maps: HashMap<String, Vec<MapFile>>,
    /// A `usemtl` before any `mtllib`: an error if the file names a library
    /// later, else ignored (the mesh then has no materials).
    unknown_before_library: Option<Error>,
}

impl<'a> ObjReader<'a> {
    fn new(path: &'a Path) -> Self {
        ObjReader {
            path,
            folder: path.parent().unwrap_or(Path::new("")),
            positions: Vec::new(),
            normals: Vec::new(),
            texcoords: Vec::new(),
            triangles: Vec::new(),
            faces: 0,
            material_runs: Vec::new(),
            material: None,
            libraries: Vec::new(),
            materials: Vec::new(),
            material_slots: HashMap::new(),
            material_names: HashSet::new(),
            material_maps: HashMap::new(),
            unknown_before_library: None,
        }
    }

    /// Check and apply one statement (trimmed), which starts on `line`.
    fn statement(&mut self, line: usize, text: &str) -> Result<()> {
        let path = self.path;
        let fail = |message: String| Err(syntax(path, line, format!("{}: {message}", quote(text))));
        let mut tokens = text.split_whitespace();
        let keyword = tokens.next().unwrap_or_default();
        match keyword {
            "v" => {
                let (values, count) = match numbers_up_to::<6>(tokens) {
                    Ok(parsed) => parsed,
                    Err(message) => return fail(message),
                };
                let mut xyz = match count {
                    3 | 4 | 6 => Vec3::new(values[0], values[1], values[2]),
                    n => {
                        return fail(format!(
                            "a vertex needs 3 numbers (x y z), 4 (x y z w) or 6 (x y z r g b), found {n}"
                        ))
                    }
                };
                if count == 4 {
                    if values[3] == 0.0 {
                        return fail("the weight w is 0".into());
                    }
                    xyz /= values[3];
                }
                if !xyz.is_finite() {
                    return fail(format!("position {xyz} is not finite"));
                }
                if self.positions.len() >= NONE as usize {
                    return fail(format!("more than {NONE} vertices"));
                }
                // Vertex colours are not used.
                self.positions.push(xyz);
            }
            "vt" => {
                let uv = match numbers_up_to::<3>(tokens) {
                    Ok((values, 1..=3)) => Vec2::new(values[0], values[1]),
                    Ok((_, n)) => return fail(format!("a texture coordinate needs 1 to 3 numbers, found {n}")),
                    Err(message) => return fail(message),
                };
                if !uv.is_finite() {
                    return fail("the texture coordinate is not finite".into());
                }
                if self.texcoords.len() >= NONE as usize {
                    return fail(format!("more than {} texture coordinates", NONE - 1));
                }
                self.texcoords.push(uv);
            }
            "vn" => {
                let (values, count) = match numbers_up_to::<3>(tokens) {
                    Ok(parsed) => parsed,
                    Err(message) => return fail(message),
                };
                if count != 3 {
                    return fail(format!("a normal needs 3 numbers (x y z), found {count}"));
                }
                if !values.iter().all(|v| v.is_finite()) {
                    return fail("the normal is not finite".into());
                }
                if self.normals.len() >= NONE as usize {
                    return fail(format!("more than {} normals", NONE - 1));
                }
                self.normals.push(Vec3::from_array(values));
            }
            "f" => {
                let count = tokens.clone().count();
                if count < 3 {
                    return fail(format!("a face needs at least 3 vertices, found {count}"));
                }
                if self.material_runs.last().map(|run| run.1) != Some(self.material) {
                    self.material_runs.push((self.triangles.len(), self.material));
                }
                let mut fan = [Corner { position: 0, texcoord: NONE, normal: NONE }; 2];
                for (k, token) in tokens.enumerate() {
                    let corner = match self.corner(token) {
                        Ok(corner) => corner,
                        Err(message) => return fail(message),
                    };
                    match k {
                        0 | 1 => fan[k] = corner,
                        _ => {
                            self.triangles.push([fan[0], fan[1], corner]);
                            fan[1] = corner;
                        }
                    }
                }
                self.faces += 1;
            }
            "mtllib" => {
                if let Some(err) = self.unknown_before_library.take() {
                    return Err(err);
                }
                let spec = argument(text, keyword);
                if spec.is_empty() {
                    return fail("no file name".into());
                }
                let mut combined = String::new();
                for file in library_files(self.folder, spec) {
                    let library = match read_text(&file) {
                        Ok(library) => library,
                        Err(err) => {
                            return fail(format!(
                                "cannot read material library {}: {}",
                                file.display(),
                                io_reason(&err)
                            ))
                        }
                    };
                    combined += &scan_mtl(&file, &library, &mut self.material_names, &mut self.material_maps)?;
                    combined.push('\n');
                }
                let (materials, slots) = tobj::load_mtl_buf(&mut combined.as_bytes()).map_err(|err| Error::Field {
                    path: Some(path.to_path_buf()),
                    field: "obj".into(),
                    message: format!("tobj could not load the checked file: {err}"),
                })?;
                let offset = self.materials.len();
                self.materials.extend(materials);
                self.material_slots.extend(slots.into_iter().map(|(name, slot)| (name, slot + offset)));
                self.libraries.push(spec.to_owned());
            }
            "usemtl" => {
                let name = argument(text, keyword);
                if name.is_empty() {
                    return fail("no material name".into());
                }
                if self.libraries.is_empty() {
                    // Whether the file names a library at all is known only
                    // at its `mtllib`, or at the end.
                    if self.unknown_before_library.is_none() {
                        let message = format!(
                            "{}: unknown material `{name}`: no material library is named before this line",
                            quote(text)
                        );
                        self.unknown_before_library = Some(syntax(path, line, message));
                    }
                } else if !self.material_names.contains(name) {
                    return fail(format!("unknown material `{name}`: it is not in {}", self.libraries.join(", ")));
                }
                self.material = self.material_slots.get(name).copied();
            }
            // `o` and `g` (all models are merged), comments, and everything
            // the module documentation lists as ignored.
            _ => {}
        }
        Ok(())
    }

    /// Read one `f` vertex (`v`, `v/vt`, `v//vn` or `v/vt/vn`), checking it
    /// against the elements defined so far; the error is the message without
    /// the statement.
    fn corner(&self, token: &str) -> Result<Corner, String> {
        if token.bytes().filter(|&b| b == b'/').count() > 2 {
            return Err(format!("`{token}`: a face vertex is v, v/vt, v//vn or v/vt/vn"));
        }
        if token.starts_with('/') {
            return Err(format!("`{token}`: no vertex index"));
        }
        let kinds = [
            ("vertex", self.positions.len()),
            ("texture coordinate", self.texcoords.len()),
            ("normal", self.normals.len()),
        ];
        let mut indices = [NONE; 3];
        for ((part, (kind, defined)), slot) in token.split('/').zip(kinds).zip(&mut indices) {
            if part.is_empty() {
                continue;
            }
            let index: i64 = part.parse().map_err(|_| format!("`{part}` is not a {kind} index"))?;
            if index == 0 {
                return Err(format!("{kind} index 0 is invalid (OBJ indices start at 1)"));
            }
            if index.unsigned_abs() > defined as u64 {
                return Err(format!("{kind} index {index} out of range ({defined} defined before this line)"));
            }
            // In range, so both fit: 1-based from the start, or counted back
            // from the last element defined.
            *slot = if index > 0 { index - 1 } else { defined as i64 + index } as u32;
        }
        Ok(Corner { position: indices[0], texcoord: indices[1], normal: indices[2] })
    }

    /// The error to report when a statement failed with `err`: an earlier
    /// `usemtl` of an unknown material if the rest of the file names a
    /// library (`statements` continues after the failed statement).
    fn first_error<R: BufRead>(&mut self, err: Error, statements: &mut Statements<R>) -> Error {
        let Some(earlier) = self.unknown_before_library.take() else { return err };
        let mut text = String::new();
        loop {
            match statements.next(&mut text) {
                Ok(Some(_)) if text.split_whitespace().next() == Some("mtllib") => return earlier,
                Ok(Some(_)) => {}
                Ok(None) => return err,
                Err(io) => return Error::io(self.path, &io),
            }
        }
    }

    /// Build the mesh: share vertices by position (and given normal), drop
    /// degenerate triangles, generate the normals the file does not give,
    /// split the shared vertices by texture coordinate and map the
    /// materials.
    fn finish(self) -> Result<Mesh> {
        let corners = || self.triangles.iter().flatten();
        let given_normals = !self.triangles.is_empty() && corners().all(|corner| corner.normal != NONE);
        let given_texcoords = !self.triangles.is_empty() && corners().all(|corner| corner.texcoord != NONE);

        let mut shared: HashMap<([u32; 3], [u32; 3]), u32> =
            HashMap::with_capacity(self.positions.len().min(3 * self.triangles.len()));
        let mut positions = Vec::new();
        let mut file_normals = Vec::new();
        let mut triangles = Vec::with_capacity(self.triangles.len());
        // With texture coordinates: each kept triangle's corners as
        // (shared vertex, texture coordinate bits).
        let mut textured: Vec<[(u32, [u32; 2]); 3]> = Vec::new();
        // The material of each kept triangle, when the libraries define any.
        let mut slots: Vec<Option<usize>> = Vec::new();
        let mut run = 0;
        for (t, corners) in self.triangles.iter().enumerate() {
            let [a, b, c] = corners.map(|corner| {
                let p = self.positions[corner.position as usize];
                let n = if given_normals { self.normals[corner.normal as usize] } else { Vec3::ZERO };
                *shared.entry((bits(p), bits(n))).or_insert_with(|| {
                    positions.push(p);
                    file_normals.push(n.normalize_or_zero());
                    positions.len() as u32 - 1
                })
            });
            if a != b && b != c && c != a {
                triangles.push([a, b, c]);
                if given_texcoords {
                    let uv = corners.map(|corner| uv_bits(self.texcoords[corner.texcoord as usize]));
                    textured.push([(a, uv[0]), (b, uv[1]), (c, uv[2])]);
                }
                if !self.materials.is_empty() {
                    while self.material_runs.get(run + 1).is_some_and(|next| next.0 <= t) {
                        run += 1;
                    }
                    slots.push(self.material_runs[run].1);
                }
            }
        }
        drop(shared);
        if triangles.is_empty() {
            let why = if self.faces == 0 { "the file has no faces" } else { "every face is degenerate" };
            return Err(Error::field("mesh", format!("no triangles ({why})")));
        }
        let ObjReader { materials, mut material_maps, .. } = self;

        let needs_generated = !given_normals || file_normals.contains(&Vec3::ZERO);
        let generated =
            if needs_generated { vertex_normals(&positions, &triangles, NormalWeighting::Angle) } else { Vec::new() };
        let normals: Vec<Vec3> = if given_normals {
            file_normals.iter().enumerate().map(|(i, &n)| if n == Vec3::ZERO { generated[i] } else { n }).collect()
        } else {
            generated
        };
        let (positions, normals, texcoords, triangles) = if given_texcoords {
            split_by_texcoord(&positions, &normals, &textured)
        } else {
            (positions, normals, Vec::new(), triangles)
        };

        let mut named: Vec<NamedMaterial> = materials
            .iter()
            .map(|m| NamedMaterial {
                name: m.name.clone(),
                material: to_material(m),
                maps: material_maps.remove(&m.name).unwrap_or_default(),
            })
            .collect();
        let triangle_materials = if named.is_empty() {
            Vec::new()
        } else {
            let default_slot = named.len() as u32;
            if slots.iter().any(Option::is_none) {
                named.push(NamedMaterial::new("default", Material::default()));
            }
            slots.iter().map(|slot| slot.map_or(default_slot, |s| s as u32)).collect()
        };

        Ok(Mesh { positions, normals, colors: Vec::new(), texcoords, triangles, triangle_materials, materials: named })
    }
}

/// The vertices of `textured` (each corner a shared vertex and its texture
/// coordinate's bits), one per distinct pair, numbered in the order the
/// triangles first use them: positions and normals copied from the shared
/// vertex, so a seam splits a vertex without changing its normal.
#[allow(clippy::type_complexity)]
fn split_by_texcoord(
    positions: &[Vec3],
    normals: &[Vec3],
    textured: &[[(u32, [u32; 2]); 3]],
) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>) {
    let mut split: HashMap<(u32, [u32; 2]), u32> = HashMap::with_capacity(positions.len());
    let (mut p, mut n, mut uv) = (Vec::new(), Vec::new(), Vec::new());
    let triangles = textured
        .iter()
        .map(|corners| {
            corners.map(|(vertex, st)| {
                *split.entry((vertex, st)).or_insert_with(|| {
                    p.push(positions[vertex as usize]);
                    n.push(normals[vertex as usize]);
                    uv.push(Vec2::from_array(st.map(f32::from_bits)));
                    p.len() as u32 - 1
                })
            })
        })
        .collect();
    (p, n, uv, triangles)
}

/// Bit pattern of a texture coordinate, with -0 taken as +0.
fn uv_bits(uv: Vec2) -> [u32; 2] {
    (uv + Vec2::ZERO).to_array().map(f32::to_bits)
}

/// The files an `mtllib` argument names: the whole argument if such a file
/// exists (names may contain spaces), else its whitespace-separated words.
fn library_files(folder: &Path, spec: &str) -> Vec<PathBuf> {
    let whole = folder.join(spec);
    if whole.is_file() || !spec.contains(char::is_whitespace) {
        vec![whole]
    } else {
        spec.split_whitespace().map(|name| folder.join(name)).collect()
    }
}

/// Check every statement of an MTL file that glint uses; returns the text
/// for tobj (the used statements, normalized) and adds the material names to
/// `names`.
fn scan_mtl(
    path: &Path,
    text: &str,
    names: &mut HashSet<String>,
    maps: &mut HashMap<String, Vec<MapFile>>,
) -> Result<String> {
    let mut kept_text = String::with_capacity(text.len());
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut current: Option<String> = None;
    for (index, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let fail = |message: String| Err(syntax(path, index + 1, format!("{}: {message}", quote(line))));
        let mut tokens = line.split_whitespace();
        let keyword = tokens.next().unwrap_or_default();
        let single = |tokens: std::str::SplitWhitespace| match numbers(tokens) {
            Ok(values) if values.len() == 1 && values[0].is_finite() => Ok(values[0]),
            Ok(values) if values.len() == 1 => Err("the value is not finite".to_owned()),
            Ok(values) => Err(format!("needs one number, found {}", values.len())),
            Err(message) => Err(message),
        };
        let kept = match keyword {
            "newmtl" => {
                let name = argument(line, keyword);
                if name.is_empty() {
                    return fail("no material name".into());
                }
                names.insert(name.to_owned());
                current = Some(name.to_owned());
                format!("newmtl {name}")
            }
            "map_Kd" | "map_Ka" | "map_Ks" | "map_Ke" | "map_Ns" | "map_d" | "norm" | "map_Bump" | "map_bump"
            | "bump" => {
                let slot = match keyword {
                    "map_Kd" => MapSlot::Diffuse,
                    "map_Ka" => MapSlot::Ambient,
                    "map_Ks" => MapSlot::Specular,
                    "map_Ke" => MapSlot::Emission,
                    "map_Ns" => MapSlot::Shininess,
                    "map_d" => MapSlot::Opacity,
                    "norm" => MapSlot::Normal,
                    _ => MapSlot::Bump,
                };
                let Some(material) = &current else { return fail("a texture map before any newmtl".into()) };
                let mut map = match map_statement(folder, argument(line, keyword)) {
                    Ok(map) => map,
                    Err(message) => return fail(message),
                };
                map.slot = slot;
                map.source = (path.to_path_buf(), index + 1);
                let list = maps.entry(material.clone()).or_default();
                // A later statement for the same slot replaces the earlier.
                list.retain(|m| m.slot != slot);
                list.push(map);
                String::new()
            }
            "Ka" | "Kd" | "Ks" | "Ke" => {
                if let Some(form @ ("spectral" | "xyz")) = tokens.clone().next() {
                    return fail(format!("the `{form}` form is not supported; give r g b"));
                }
                let values = match numbers(tokens) {
                    Ok(values) => values,
                    Err(message) => return fail(message),
                };
                let rgb = match values[..] {
                    [grey] => [grey; 3],
                    [r, g, b] => [r, g, b],
                    _ => return fail(format!("a colour needs 3 numbers (r g b) or 1 (grey), found {}", values.len())),
                };
                if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
                    return fail("colour components must be finite and >= 0".into());
                }
                format!("{keyword} {} {} {}", rgb[0], rgb[1], rgb[2])
            }
            "Ns" => match single(tokens) {
                Ok(ns) if ns >= 0.0 => format!("Ns {ns}"),
                Ok(_) => return fail("the shininess must be >= 0".into()),
                Err(message) => return fail(message),
            },
            "d" | "Tr" => {
                if tokens.clone().next() == Some("-halo") {
                    return fail("`-halo` is not supported".into());
                }
                match single(tokens) {
                    Ok(value) if (0.0..=1.0).contains(&value) => format!("{keyword} {value}"),
                    Ok(_) => return fail("must be between 0 and 1".into()),
                    Err(message) => return fail(message),
                }
            }
            "illum" => match tokens.clone().next().map(str::parse::<u8>) {
                Some(Ok(model)) if model <= 10 && tokens.clone().count() == 1 => format!("illum {model}"),
                _ => return fail("the illumination model must be one integer from 0 to 10".into()),
            },
            _ => String::new(),
        };
        kept_text += &kept;
        kept_text.push('\n');
    }
    Ok(kept_text)
}

/// The options and file of a texture map statement (the text after its
/// keyword); the slot and source are the caller's to set.
fn map_statement(folder: &Path, text: &str) -> Result<MapFile, String> {
    let mut map = MapFile {
        slot: MapSlot::Diffuse,
        path: PathBuf::new(),
        embedded: None,
        sampler: Sampler::default(),
        transform: UvTransform::default(),
        bump_multiplier: 1.0,
        source: (PathBuf::new(), 0),
    };
    let mut rest = text.trim_start();
    // Each option: its name and how many values it takes (at least, at most).
    while rest.starts_with('-') {
        let (option, after) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
        let (least, most) = match option {
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-bm" | "-boost" | "-texres" | "-imfchan" | "-type" => (1, 1),
            "-mm" => (2, 2),
            "-o" | "-s" | "-t" => (1, 3),
            _ => return Err(format!("unknown option `{option}`")),
        };
        rest = after.trim_start();
        let mut values = Vec::new();
        while values.len() < most {
            let (token, after) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
            let numeric = token.parse::<f32>().is_ok_and(f32::is_finite);
            let word = matches!(option, "-blendu" | "-blendv" | "-cc" | "-clamp" | "-imfchan" | "-type");
            if token.is_empty() || !(word || numeric) {
                break;
            }
            values.push(token);
            rest = after.trim_start();
        }
        if values.len() < least {
            return Err(format!("`{option}` needs {least} value{}", if least == 1 { "" } else { "s" }));
        }
        let number = |k: usize, absent: f32| values.get(k).map_or(absent, |v| v.parse::<f32>().unwrap_or(absent));
        match option {
            "-clamp" => match values[0] {
                "on" => (map.sampler.wrap_s, map.sampler.wrap_t) = (Wrap::ClampToEdge, Wrap::ClampToEdge),
                "off" => (map.sampler.wrap_s, map.sampler.wrap_t) = (Wrap::Repeat, Wrap::Repeat),
                other => return Err(format!("`-clamp {other}`: must be on or off")),
            },
            "-s" => map.transform.linear = glam::Mat2::from_diagonal(Vec2::new(number(0, 1.0), number(1, 1.0))),
            "-o" => map.transform.offset = Vec2::new(number(0, 0.0), number(1, 0.0)),
            "-bm" => map.bump_multiplier = number(0, 1.0),
            // Blending, colour correction, boost, range, resolution, channel
            // and turbulence are read and ignored.
            _ => {}
        }
    }
    let name = rest.trim();
    if name.is_empty() {
        return Err("no texture file name".into());
    }
    // Windows separators, as exporters on Windows write them.
    let name = name.replace('\\', "/");
    map.path = folder.join(name);
    Ok(map)
}

/// Map an MTL material to glint's coefficients (see the module
/// documentation for the rules).
fn to_material(mtl: &tobj::Material) -> Material {
    let rgb = |value: Option<[f32; 3]>, absent: f32| value.map(Vec3::from_array).unwrap_or(Vec3::splat(absent));
    let emission = rgb(mtl.emissive, 0.0);
    let ambient = rgb(mtl.ambient, 0.2);
    let diffuse = rgb(mtl.diffuse, 0.8);
    let specular = rgb(mtl.specular, 0.0);
    let shininess = mtl.shininess.unwrap_or(0.0);
    let transparency = mtl.unknown_param.get("Tr").and_then(|tr| tr.parse::<f32>().ok());
    let opacity = mtl.dissolve.or(transparency.map(|tr| 1.0 - tr)).unwrap_or(1.0);
    match mtl.illumination_model.unwrap_or(2) {
        0 => Material {
            emission: diffuse,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            shininess,
            opacity,
            brdf: None,
            params: BrdfParams::DEFAULT,
            maps: MaterialMaps::NONE,
        },
        1 => Material {
            emission,
            ambient,
            diffuse,
            specular: Vec3::ZERO,
            shininess,
            opacity,
            brdf: None,
            params: BrdfParams::DEFAULT,
            maps: MaterialMaps::NONE,
        },
        _ => Material {
            emission,
            ambient,
            diffuse,
            specular,
            shininess,
            opacity,
            brdf: None,
            params: BrdfParams::DEFAULT,
            maps: MaterialMaps::NONE,
        },
    }
}

/// Bit pattern of a vector for exact-equality keys, with -0 taken as +0.
fn bits(v: Vec3) -> [u32; 3] {
    (v + Vec3::ZERO).to_array().map(f32::to_bits)
}

/// Write `mesh` to `path` as a Wavefront OBJ file that [`load`] reads back
/// exactly: a comment line, one `v x y z`, one `vn x y z` and, when the
/// mesh has texture coordinates, one `vt s t` line per vertex, then one
/// `f a//a b//b c//c` (or `f a/a/a ...`) line per triangle (1-based, the
/// vertex's position, normal and texture coordinate share its index).
///
/// Numbers are printed in the shortest form that parses back to the same
/// `f32` (`0.70710677`, `1e-7`), so positions round-trip bit for bit; [`load`]
/// renormalizes the normals, which moves a unit normal by at most a rounding
/// step. Vertex colours and materials are not written.
///
/// The mesh is checked first ([`Mesh::validate`]). The file is replaced
/// atomically ([`crate::output::write_file_atomically`]): on any error `path`
/// is left as it was.
pub fn write(path: &Path, mesh: &Mesh) -> Result<()> {
    use std::io::Write as _;

    mesh.validate().map_err(|err| err.in_file(path))?;
    crate::output::write_file_atomically(path, |out| {
        writeln!(out, "# {} vertices, {} triangles, written by glint", mesh.positions.len(), mesh.triangles.len())?;
        for p in &mesh.positions {
            writeln!(out, "v {:?} {:?} {:?}", p.x, p.y, p.z)?;
        }
        for n in &mesh.normals {
            writeln!(out, "vn {:?} {:?} {:?}", n.x, n.y, n.z)?;
        }
        for t in &mesh.texcoords {
            writeln!(out, "vt {:?} {:?}", t.x, t.y)?;
        }
        let textured = !mesh.texcoords.is_empty();
        for &[a, b, c] in &mesh.triangles {
            let [a, b, c] = [a, b, c].map(|i| u64::from(i) + 1);
            if textured {
                writeln!(out, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")?;
            } else {
                writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/obj").join(name)
    }

    /// A temporary OBJ file (and `<name>.mtl` beside it when given) in a
    /// folder of its own, removed with the folder when dropped.
    struct Temporary {
        folder: PathBuf,
        obj: PathBuf,
    }

    impl Temporary {
        fn new(name: &str, text: &str, mtl: Option<&str>) -> Self {
            let folder = std::env::temp_dir().join(format!("glint-obj-test-{}-{name}", std::process::id()));
            std::fs::create_dir_all(&folder).unwrap();
            if let Some(mtl) = mtl {
                std::fs::write(folder.join(format!("{name}.mtl")), mtl).unwrap();
            }
            let obj = folder.join(format!("{name}.obj"));
            std::fs::write(&obj, text).unwrap();
            Temporary { folder, obj }
        }

        fn path(&self) -> &Path {
            &self.obj
        }
    }

    impl Drop for Temporary {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.folder);
        }
    }

    /// The line and message of a syntax error in `file`.
    fn syntax_error(result: Result<Mesh>, file: &Path) -> (usize, String) {
        match result {
            Err(Error::Syntax { path, line, message }) => {
                assert_eq!(path, file);
                (line, message)
            }
            other => panic!("expected a syntax error in {}, got {other:?}", file.display()),
        }
    }

    fn assert_close(a: Vec3, b: Vec3) {
        assert!((a - b).length() < 1e-6, "{a} != {b}");
    }

    #[test]
    fn quad_with_materials_from_mtl() {
        let mesh = load(&data("quad_materials.obj")).unwrap();
        assert_eq!(mesh.positions, vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        // `vn 0 0 2`, renormalized.
        assert_eq!(mesh.normals, vec![Vec3::Z; 4]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);

        // MTL order, not order of use.
        let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["glow", "matte", "shiny", "clear"]);
        assert_eq!(mesh.triangle_materials, vec![1, 0]);

        let m = |i: usize| mesh.materials[i].material;
        // illum 0: unlit, colour Kd (Ka is ignored).
        assert_eq!(
            m(0),
            Material {
                emission: Vec3::new(1.0, 0.5, 0.25),
                ambient: Vec3::ZERO,
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                shininess: 0.0,
                opacity: 1.0,
                brdf: None,
                params: BrdfParams::DEFAULT,
                maps: crate::texture::MaterialMaps::NONE,
            }
        );
        // illum 1: Ks dropped; Ka absent, so OpenGL's 0.2.
        assert_eq!(
            m(1),
            Material {
                emission: Vec3::ZERO,
                ambient: Vec3::splat(0.2),
                diffuse: Vec3::new(0.4, 0.5, 0.6),
                specular: Vec3::ZERO,
                shininess: 10.0,
                opacity: 1.0,
                brdf: None,
                params: BrdfParams::DEFAULT,
                maps: crate::texture::MaterialMaps::NONE,
            }
        );
        // illum 2: everything; `Kd 0.5` is grey.
        assert_eq!(
            m(2),
            Material {
                emission: Vec3::new(0.05, 0.0, 0.0),
                ambient: Vec3::new(0.1, 0.2, 0.3),
                diffuse: Vec3::splat(0.5),
                specular: Vec3::splat(0.8),
                shininess: 96.0,
                opacity: 0.75,
                brdf: None,
                params: BrdfParams::DEFAULT,
                maps: crate::texture::MaterialMaps::NONE,
            }
        );
        // No illum, only `Tr 0.25`: full model, OpenGL defaults, opacity 0.75.
        assert_eq!(m(3), Material { opacity: 0.75, ..Material::default() });
    }

    #[test]
    fn missing_normals_are_generated_angle_weighted() {
        // A tetrahedron O, X, Y, Z with texture coordinates that differ per
        // face: 9 distinct (v, vt) pairs, so 9 vertices, but the normals are
        // those of the 4 shared positions (every copy of a position has the
        // same normal, bit for bit).
        let mesh = load(&data("tetra_no_normals.obj")).unwrap();
        assert_eq!(mesh.positions.len(), 9);
        assert_eq!(mesh.texcoords.len(), 9);
        assert_eq!(mesh.triangle_count(), 4);
        for (i, p) in mesh.positions.iter().enumerate() {
            for (j, q) in mesh.positions.iter().enumerate() {
                if p == q {
                    assert_eq!(
                        mesh.normals[i].to_array().map(f32::to_bits),
                        mesh.normals[j].to_array().map(f32::to_bits)
                    );
                }
            }
        }
        // The first face, `f 1/1 3/2 2/3`: O (0, 0), Y (1, 0), X (0, 1).
        let first = mesh.triangles[0].map(|i| (mesh.positions[i as usize], mesh.texcoords[i as usize]));
        assert_eq!(first, [(Vec3::ZERO, Vec2::ZERO), (Vec3::Y, Vec2::X), (Vec3::X, Vec2::Y)]);
        let at = |p: Vec3| mesh.positions.iter().position(|&q| q == p).unwrap();
        assert!(mesh.triangle_materials.is_empty() && mesh.materials.is_empty());
        // At O three right angles, normals -Z, -Y, -X.
        assert_close(mesh.normals[at(Vec3::ZERO)], Vec3::splat(-1.0) / 3.0f32.sqrt());
        // At X: 45 degrees of the -Z and of the -Y face, 60 of the slanted one.
        let (q, t) = (std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_3 / 3.0f64.sqrt());
        let sum = [t, t - q, t - q];
        let len = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
        let expected = Vec3::new((sum[0] / len) as f32, (sum[1] / len) as f32, (sum[2] / len) as f32);
        assert_close(mesh.normals[at(Vec3::X)], expected);
        // Outward everywhere.
        let centre = Vec3::splat(0.25);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((*p - centre).dot(*n) > 0.0);
        }
    }

    #[test]
    fn negative_indices_count_back_from_the_face() {
        let mesh = load(&data("negative_indices.obj")).unwrap();
        let corners: Vec<[Vec3; 3]> = mesh.triangles.iter().map(|t| t.map(|i| mesh.positions[i as usize])).collect();
        let (o, x, xy, y) = (Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        let (oz, xz, yz) = (Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0));
        // The quad `f -4 -3 -2 -1` as a fan, then `f -3 -2 -1` after three more `v`.
        assert_eq!(corners, vec![[o, x, xy], [o, xy, y], [oz, xz, yz]]);
    }

    #[test]
    fn mixed_normals_are_all_generated() {
        // One face gives `vn 1 0 0`, the other none: all generated, +Z.
        let mesh = load(&data("mixed_normals.obj")).unwrap();
        assert_eq!(mesh.normals, vec![Vec3::Z; 4]);
    }

    #[test]
    fn bad_number_names_its_line() {
        let file = data("bad_number.obj");
        let (line, message) = syntax_error(load(&file), &file);
        assert_eq!(line, 3);
        assert_eq!(message, "v 1.0 abc 0: `abc` is not a number");
    }

    #[test]
    fn index_out_of_range_names_its_line() {
        let file = data("index_out_of_range.obj");
        let (line, message) = syntax_error(load(&file), &file);
        assert_eq!(line, 6);
        assert_eq!(message, "f 1 2 99: vertex index 99 out of range (3 defined before this line)");
    }

    #[test]
    fn missing_mtl_names_the_obj_line_and_the_library() {
        let file = data("missing_mtl.obj");
        let (line, message) = syntax_error(load(&file), &file);
        assert_eq!(line, 2);
        let missing = data("does_not_exist.mtl");
        assert_eq!(
            message,
            format!("mtllib does_not_exist.mtl: cannot read material library {}: no such file", missing.display())
        );
    }

    #[test]
    fn nan_vertex_names_its_line() {
        let file = data("nan_vertex.obj");
        let (line, message) = syntax_error(load(&file), &file);
        assert_eq!(line, 4);
        assert!(message.starts_with("v nan 0 0: position"), "{message}");
    }

    #[test]
    fn empty_file_has_no_triangles() {
        let file = data("empty.obj");
        match load(&file) {
            Err(err @ Error::Field { .. }) => {
                assert_eq!(err.to_string(), format!("{}: mesh: no triangles (the file has no faces)", file.display()))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_mtl_value_names_the_mtl_line() {
        let file = data("bad_mtl.obj");
        let mtl = data("bad_mtl.mtl");
        let (line, message) = syntax_error(load(&file), &mtl);
        assert_eq!(line, 3);
        assert_eq!(message, "Kd 0.5 x 0.2: `x` is not a number");
    }

    #[test]
    fn missing_obj_is_an_io_error() {
        let file = data("no_such_file.obj");
        match load(&file) {
            Err(err @ Error::NotFound { .. }) => {
                assert_eq!(err.kind(), crate::ErrorKind::NotFound);
                assert_eq!(err.to_string(), format!("{}: no such file", file.display()));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn malformed_statements_name_their_lines() {
        // (OBJ text, MTL text, line, message)
        let cases: &[(&str, Option<&str>, usize, &str)] = &[
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
                None,
                4,
                "f -1 -2 -4: vertex index -4 out of range (3 defined before this line)",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                None,
                4,
                "f 0 1 2: vertex index 0 is invalid (OBJ indices start at 1)",
            ),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", None, 3, "f 1 2: a face needs at least 3 vertices, found 2"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n",
                None,
                5,
                "f 1//1 2//2 3//1: normal index 2 out of range (1 defined before this line)",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n",
                None,
                4,
                "f 1/1 2/1 3/1: texture coordinate index 1 out of range (0 defined before this line)",
            ),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", None, 4, "f 1/a 2 3: `a` is not a texture coordinate index"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n",
                None,
                4,
                "f 1/1/1/1 2 3: `1/1/1/1`: a face vertex is v, v/vt, v//vn or v/vt/vn",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 3 2 4\nv 1 1 0\n",
                None,
                4,
                "f 3 2 4: vertex index 4 out of range (3 defined before this line)",
            ),
            (
                "v 0 0 0 # origin\n",
                None,
                1,
                "v 0 0 0 # origin: `#` is not a number (comments must be on lines of their own)",
            ),
            ("v 0 0\n", None, 1, "v 0 0: a vertex needs 3 numbers (x y z), 4 (x y z w) or 6 (x y z r g b), found 2"),
            ("v 1 1 1 0\n", None, 1, "v 1 1 1 0: the weight w is 0"),
            ("v 1e39 0 0\n", None, 1, "v 1e39 0 0: position [inf, 0, 0] is not finite"),
            ("vn 0 nan 1\n", None, 1, "vn 0 nan 1: the normal is not finite"),
            ("mtllib\n", None, 1, "mtllib: no file name"),
            ("usemtl\n", None, 1, "usemtl: no material name"),
        ];
        for (k, (obj, mtl, line, message)) in cases.iter().enumerate() {
            let file = Temporary::new(&format!("malformed{k}"), obj, *mtl);
            assert_eq!(syntax_error(load(file.path()), file.path()), (*line, message.to_string()), "case {k}");
        }
    }

    #[test]
    fn malformed_materials_name_their_lines() {
        let obj = "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
        let cases: &[(&str, usize, &str)] = &[
            // tobj itself would panic on a two-number colour.
            ("newmtl a\nKd 0.5 0.5\n", 2, "Kd 0.5 0.5: a colour needs 3 numbers (r g b) or 1 (grey), found 2"),
            ("newmtl a\nKs -1 0 0\n", 2, "Ks -1 0 0: colour components must be finite and >= 0"),
            (
                "newmtl a\nKa spectral file.rfl\n",
                2,
                "Ka spectral file.rfl: the `spectral` form is not supported; give r g b",
            ),
            ("newmtl a\n\nNs -3\n", 3, "Ns -3: the shininess must be >= 0"),
            ("newmtl a\nd 1.5\n", 2, "d 1.5: must be between 0 and 1"),
            ("newmtl a\nTr\n", 2, "Tr: needs one number, found 0"),
            ("newmtl a\nillum 2.5\n", 2, "illum 2.5: the illumination model must be one integer from 0 to 10"),
            ("newmtl a\nillum 11\n", 2, "illum 11: the illumination model must be one integer from 0 to 10"),
            ("newmtl\n", 1, "newmtl: no material name"),
            ("newmtl a\nmap_Kd\n", 2, "map_Kd: no texture file name"),
            ("newmtl a\nmap_Kd -s x.png\n", 2, "map_Kd -s x.png: `-s` needs 1 value"),
            ("newmtl a\nmap_Kd -mm 1 x.png\n", 2, "map_Kd -mm 1 x.png: `-mm` needs 2 values"),
            ("newmtl a\nmap_Ks -zap 1 x.png\n", 2, "map_Ks -zap 1 x.png: unknown option `-zap`"),
            ("newmtl a\nmap_d -clamp yes x.png\n", 2, "map_d -clamp yes x.png: `-clamp yes`: must be on or off"),
            ("map_Kd x.png\nnewmtl a\n", 1, "map_Kd x.png: a texture map before any newmtl"),
        ];
        for (k, (mtl, line, message)) in cases.iter().enumerate() {
            let file =
                Temporary::new(&format!("badmtl{k}"), &obj.replace("lib.mtl", &format!("badmtl{k}.mtl")), Some(mtl));
            let library = file.path().with_extension("mtl");
            assert_eq!(syntax_error(load(file.path()), &library), (*line, message.to_string()), "case {k}");
        }
    }

    #[test]
    fn mtl_texture_maps_with_options_spaces_and_backslashes() {
        let obj = "mtllib maps.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n";
        let mtl = "newmtl a\nKd 1 1 1\nmap_Kd -s 2 3 -o 0.5 0.25 -clamp on -blendu off my tex.png\n\
                   map_Bump -bm 0.5 sub\\bump.png\nnorm n.png\nmap_Kd later.png\nnewmtl b\nmap_d -imfchan m -mm 0 1 a.png\n";
        let file = Temporary::new("maps", obj, Some(mtl));
        let mesh = load(file.path()).unwrap();
        let folder = file.path().parent().unwrap();
        let library = file.path().with_extension("mtl");
        let a = &mesh.materials[0];
        assert_eq!(a.name, "a");
        assert_eq!(a.material.maps, MaterialMaps::NONE);
        let slots: Vec<MapSlot> = a.maps.iter().map(|m| m.slot).collect();
        // The later map_Kd replaces the first.
        assert_eq!(slots, [MapSlot::Bump, MapSlot::Normal, MapSlot::Diffuse]);
        let bump = &a.maps[0];
        assert_eq!(bump.path, folder.join("sub/bump.png"));
        assert_eq!(bump.bump_multiplier, 0.5);
        assert_eq!(bump.source, (library.clone(), 4));
        assert_eq!(a.maps[2].path, folder.join("later.png"));
        assert_eq!(a.maps[2].sampler, Sampler::default());
        // The first map_Kd, parsed on its own.
        let first = map_statement(folder, "-s 2 3 -o 0.5 0.25 -clamp on -blendu off my tex.png").unwrap();
        assert_eq!(first.path, folder.join("my tex.png"));
        assert_eq!(first.transform, UvTransform::scale_offset(Vec2::new(2.0, 3.0), Vec2::new(0.5, 0.25)));
        assert_eq!((first.sampler.wrap_s, first.sampler.wrap_t), (Wrap::ClampToEdge, Wrap::ClampToEdge));
        let b = &mesh.materials[1];
        assert_eq!(b.maps.len(), 1);
        assert_eq!((b.maps[0].slot, b.maps[0].path.clone()), (MapSlot::Opacity, folder.join("a.png")));
        // -s with one value scales u only.
        let one = map_statement(folder, "-s 2 t.png").unwrap();
        assert_eq!(one.transform.linear, glam::Mat2::from_diagonal(Vec2::new(2.0, 1.0)));
    }

    #[test]
    fn unknown_material_is_an_error_only_with_a_library() {
        let faces = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl wood\nf 1 2 3\n";
        let with =
            Temporary::new("unknown_material", &format!("mtllib unknown_material.mtl\n{faces}"), Some("newmtl a\n"));
        let (line, message) = syntax_error(load(with.path()), with.path());
        assert_eq!(line, 5);
        assert_eq!(message, "usemtl wood: unknown material `wood`: it is not in unknown_material.mtl");

        // Named before the library that defines it: tobj would not find it either.
        let early = Temporary::new(
            "used_early",
            "usemtl a\nmtllib used_early.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            Some("newmtl a\n"),
        );
        let (line, message) = syntax_error(load(early.path()), early.path());
        assert_eq!(line, 1);
        assert_eq!(message, "usemtl a: unknown material `a`: no material library is named before this line");

        // No library at all: the name is ignored, the scene's material applies.
        let mesh = load(Temporary::new("no_library", faces, None).path()).unwrap();
        assert!(mesh.materials.is_empty() && mesh.triangle_materials.is_empty());
    }

    #[test]
    fn faces_before_usemtl_get_the_default_material() {
        let obj = "mtllib pre.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nusemtl red\nf 2 4 3\n";
        let mesh = load(Temporary::new("pre", obj, Some("newmtl red\nKd 1 0 0\n")).path()).unwrap();
        let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["red", "default"]);
        assert_eq!(mesh.materials[1].material, Material::default());
        assert_eq!(mesh.triangle_materials, vec![1, 0]);
    }

    #[test]
    fn several_libraries_on_one_line_keep_their_order() {
        let obj = "mtllib first lib.mtl\nmtllib second.mtl third.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                   usemtl four\nf 1 2 3\nusemtl one\nf 1 2 3\n";
        let file = Temporary::new("libs", obj, None);
        let folder = file.path().parent().unwrap();
        let libraries = [
            ("first lib.mtl", "newmtl one\n"),
            ("second.mtl", "newmtl two\nnewmtl three\n"),
            ("third.mtl", "newmtl four\n"),
        ];
        for (name, text) in libraries {
            std::fs::write(folder.join(name), text).unwrap();
        }
        let mesh = load(file.path()).unwrap();
        let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["one", "two", "three", "four"]);
        assert_eq!(mesh.triangle_materials, vec![3, 0]);
    }

    #[test]
    fn ignored_statements_do_not_disturb() {
        // A byte order mark, CRLF line ends, vertex colours, a weight, a
        // polyline of three points (tobj alone would make it a triangle),
        // smoothing groups, free-form and texture statements, a polygon.
        let obj = "\u{feff}# test\r\nv 0 0 0 1 0 0\r\nv 2 0 0 2\r\nv 1 1 0\r\nv 0 1 0 0.5 0.5 0.5\r\n\
                   vt 0.5\r\nvp 0.1 0.2\r\ns 1\r\nl 1 2 3\r\ng part one\r\nf 1/1 2/1 3/1 4/1\r\ns off\r\n";
        let mesh = load(Temporary::new("ignored", obj, None).path()).unwrap();
        assert_eq!(mesh.positions, vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.normals, vec![Vec3::Z; 4]);
    }

    #[test]
    fn continued_lines_join_and_comments_do_not_continue() {
        // A `\` at the end of a line (spaces after it allowed) joins the
        // next; a comment ending in `\` does not swallow the vertex after it.
        let obj = "# exported to C:\\models\\\nv 0 0 0\nv 1 \\\n 0 0\nv 0 1 0\nf 1 \\ \r\n2 \\\n3\nv 1 1 x\n";
        let file = Temporary::new("continued", obj, None);
        // The bad vertex is on line 9: the continued lines still count.
        let (line, message) = syntax_error(load(file.path()), file.path());
        assert_eq!((line, message.as_str()), (9, "v 1 1 x: `x` is not a number"));

        let good = Temporary::new("continued_good", &obj.replace("v 1 1 x\n", ""), None);
        let mesh = load(good.path()).unwrap();
        assert_eq!(mesh.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);

        // A bad statement that was continued is named by its first line,
        // quoted as joined.
        let bad = Temporary::new("continued_bad", "v 0 0 0\nv 1 \\\n0\\\nabc\n", None);
        let (line, message) = syntax_error(load(bad.path()), bad.path());
        assert_eq!((line, message.as_str()), (2, "v 1 0 abc: `abc` is not a number"));
    }

    #[test]
    fn faces_keep_file_order_and_share_by_position_and_normal() {
        // Vertices are numbered in the order faces first use them, not the
        // order of `v`; two `v` with the same position (-0 and +0 alike) are
        // one vertex; a position with two different normals is two.
        let obj = "v 5 5 5\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv -0 0 1\nvn 0 0 1\nvn 0 0 2\nvn 1 0 0\n\
                   f 3//1 4//1 2//1\nf 5//2 3//1 4//1\nf 2//3 3//3 4//3\nf 3//2 4//2 2//2\n";
        let mesh = load(Temporary::new("order", obj, None).path()).unwrap();
        let (x, y, o) = (Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0), Vec3::Z);
        // `v 5 5 5` is never used. `vn 0 0 2` normalizes to `vn 0 0 1` but is
        // another normal of the file, so (-0 0 1, vn 2) is a vertex of its own
        // (3, keeping the -0 it was first used with), which the last face's
        // (0 0 1, vn 2) shares.
        assert_eq!(mesh.positions, vec![x, y, o, o, o, x, y, x, y]);
        assert_eq!(mesh.positions[3].x.to_bits(), (-0.0f32).to_bits());
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 0, 1], [4, 5, 6], [7, 8, 3]]);
        let (z, e) = (Vec3::Z, Vec3::X);
        assert_eq!(mesh.normals, vec![z, z, z, z, e, e, e, z, z]);
    }

    #[test]
    fn texture_coordinates_split_vertices_only_where_they_differ() {
        // A quad of two triangles sharing the edge 1-3, with given normals;
        // `vt` with one number has t = 0, a third number is ignored. The
        // shared edge has the same vt on both sides except at vertex 3,
        // whose second use names vt 4 (a seam): 5 vertices, not 4.
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n\
                   vt 0.25\nvt 1 0 7\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n\
                   f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/5/1 4/4/1\n";
        let mesh = load(Temporary::new("uv_quad", obj, None).path()).unwrap();
        assert_eq!(mesh.positions.len(), 5);
        let corners: Vec<Vec<(Vec3, Vec2)>> = mesh
            .triangles
            .iter()
            .map(|t| t.iter().map(|&i| (mesh.positions[i as usize], mesh.texcoords[i as usize])).collect())
            .collect();
        let (o, x, xy, y) = (Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        assert_eq!(corners[0], [(o, Vec2::new(0.25, 0.0)), (x, Vec2::X), (xy, Vec2::ONE)]);
        assert_eq!(corners[1], [(o, Vec2::new(0.25, 0.0)), (xy, Vec2::splat(0.5)), (y, Vec2::Y)]);
        assert_eq!(mesh.triangles[0][0], mesh.triangles[1][0], "the same (v, vt, vn) is one vertex");
        assert_eq!(mesh.normals, vec![Vec3::Z; 5]);

        // One face vertex without vt: the mesh has no texture coordinates,
        // and its vertices are shared by position and normal as before.
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n\
                   f 1/1 2/2 3/3\nf 1 3 4\n";
        let mesh = load(Temporary::new("uv_partial", obj, None).path()).unwrap();
        assert!(mesh.texcoords.is_empty());
        assert_eq!(mesh.positions.len(), 4);

        // A texture coordinate that is not finite names its line.
        let file = Temporary::new("uv_bad", "v 0 0 0\nvt 0 inf\n", None);
        let (line, message) = syntax_error(load(file.path()), file.path());
        assert_eq!((line, message.as_str()), (2, "vt 0 inf: the texture coordinate is not finite"));
    }

    #[test]
    fn zero_length_normal_falls_back_to_the_generated_one() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 3\nf 1//1 2//2 3//2\n";
        let mesh = load(Temporary::new("zero_normal", obj, None).path()).unwrap();
        assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
    }

    #[test]
    fn degenerate_faces_only() {
        let file = Temporary::new("degenerate", "v 0 0 0\nv 1 0 0\nf 1 1 2\n", None);
        let err = load(file.path()).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("{}: mesh: no triangles (every face is degenerate)", file.path().display())
        );
    }

    #[test]
    fn long_statements_are_shortened_in_messages() {
        let long = format!("v 1 2 {}x", "3".repeat(80));
        let file = Temporary::new("long", &long, None);
        let (_, message) = syntax_error(load(file.path()), file.path());
        assert!(message.starts_with(&format!("{}...: `", &long[..57])), "{message}");
    }

    /// Every triangle corner of `a` and `b`: the same position and texture
    /// coordinate bit for bit, the same normal to within rounding.
    fn assert_same_triangles(a: &Mesh, b: &Mesh) {
        assert_eq!(a.triangles.len(), b.triangles.len());
        for (t, (ta, tb)) in a.triangles.iter().zip(&b.triangles).enumerate() {
            for k in 0..3 {
                let (i, j) = (ta[k] as usize, tb[k] as usize);
                assert_eq!(a.positions[i], b.positions[j], "triangle {t} corner {k}");
                assert!((a.normals[i] - b.normals[j]).length() < 1e-6, "triangle {t} corner {k}");
                assert_eq!(a.texcoords.get(i), b.texcoords.get(j), "triangle {t} corner {k}");
            }
        }
    }

    #[test]
    fn write_round_trips_through_load() {
        use crate::mesh::{shapes, teapot};

        let folder = std::env::temp_dir().join(format!("glint-obj-write-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        // Numbers whose shortest form needs care: tiny, huge, negative zero, 1/3.
        let awkward = Mesh {
            positions: vec![Vec3::new(1e-8, -0.0, 1.0 / 3.0), Vec3::new(3.4028235e38, 0.1, -7.0), Vec3::Y],
            normals: vec![Vec3::new(0.6, 0.0, 0.8), Vec3::Z, Vec3::new(-1e-3, 0.0, 1.0).normalize()],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let meshes = [
            ("awkward", awkward),
            ("teapot", teapot::teapot(6)),
            ("sphere", shapes::uv_sphere(0.7, 12, 7)),
            ("cube", shapes::cube(2.0)),
            ("torus", shapes::torus(1.0, 0.3, 9, 5)),
        ];
        for (name, mesh) in &meshes {
            let path = folder.join(format!("{name}.obj"));
            write(&path, mesh).unwrap();
            let back = load(&path).unwrap();
            assert_eq!(back.positions.len(), mesh.positions.len(), "{name}");
            assert_eq!(back.texcoords.len(), mesh.texcoords.len(), "{name}");
            assert_same_triangles(mesh, &back);
        }
        let text = std::fs::read_to_string(folder.join("awkward.obj")).unwrap();
        assert!(text.contains("v 1e-8 -0.0 0.33333334\n"), "{text}");
        assert!(text.ends_with("f 1//1 2//2 3//3\n"), "{text}");

        // A missing folder: an error naming the file, nothing written.
        let nowhere = folder.join("no such folder").join("x.obj");
        let err = write(&nowhere, &meshes[0].1).unwrap_err();
        assert!(err.to_string().starts_with(&nowhere.display().to_string()), "{err}");
        // An invalid mesh is refused before anything is created.
        let broken = Mesh { normals: Vec::new(), ..meshes[0].1.clone() };
        let err = write(&folder.join("broken.obj"), &broken).unwrap_err();
        assert!(err.to_string().contains("3 vertices"), "{err}");
        let mut left: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["awkward.obj", "cube.obj", "sphere.obj", "teapot.obj", "torus.obj"]);
        let _ = std::fs::remove_dir_all(&folder);
    }
}
