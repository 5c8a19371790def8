//! Triangle meshes: the in-memory type, mesh files (OBJ/MTL, PLY, STL, glTF; see
//! [`load`]), built-in shapes and normal generation.
//!
//! Design rule: a [`Mesh`] is always complete once built: every vertex has a
//! unit normal, every index is in range, every triangle has a material slot.
//! The pipeline then never checks these per fragment.

pub mod builtin;
pub mod gltf;
pub mod normals;
pub mod obj;
pub mod ply;
pub mod shapes;
pub mod stl;
pub mod tangents;
pub mod teapot;

use std::path::Path;

use glam::{Vec2, Vec3};

use crate::error::{Error, Result};
use crate::material::Material;

/// A material as a mesh file names it (an MTL `newmtl`).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMaterial {
    /// The MTL name.
    pub name: String,
    /// The material, already mapped to glint's coefficients (its texture
    /// slots empty: the maps below are not read yet).
    pub material: Material,
    /// The texture maps the material file names, read when the material
    /// joins a scene ([`crate::texture::TextureTable::resolve`]).
    pub maps: Vec<crate::texture::MapFile>,
}

impl NamedMaterial {
    /// A material without texture maps.
    pub fn new(name: impl Into<String>, material: Material) -> Self {
        NamedMaterial { name: name.into(), material, maps: Vec::new() }
    }
}

/// An indexed triangle mesh in object space.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Per-vertex linear RGB colours, or empty. Where present they replace
    /// the material's ambient and diffuse coefficients (OpenGL's
    /// `glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)`).
    pub colors: Vec<Vec3>,
    /// Per-vertex texture coordinates `(s, t)`, or empty: OpenGL's and OBJ's
    /// convention, `t = 0` at the image's bottom row (docs/conventions.md).
    /// Meshes read from files that give none, and meshes built in code
    /// without them, have none; built-in shapes have them.
    pub texcoords: Vec<Vec2>,
    /// Triangles, counter-clockwise when seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle index into `materials`; empty when the mesh has no
    /// materials of its own (every triangle then uses slot 0).
    pub triangle_materials: Vec<u32>,
    /// The materials the mesh file defines (from its MTL), possibly empty.
    pub materials: Vec<NamedMaterial>,
}

/// The mesh file types [`load`] reads, by extension (compared without case).
pub const MESH_FILE_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// Load a mesh file, the reader chosen by its extension: `.obj` ([`obj`]),
/// `.ply` ([`ply`]), `.stl` ([`stl`]), `.gltf` and `.glb` ([`gltf`](mod@gltf)), in any case. Warnings about tolerated
/// defects go to standard error as `glint: warning: FILE: ...` lines; use
/// [`load_reporting`] to receive them instead.
///
/// Every front end (scene files, Python) loads mesh files through this one
/// function, so they accept the same files.
pub fn load(path: &Path) -> Result<Mesh> {
    load_reporting(path, &mut |warning| eprintln!("glint: warning: {warning}"))
}

/// [`load`], with each warning (one line, starting with the file name)
/// passed to `warn`, once the file has loaded: a file that fails to load
/// gives its one error and no warnings.
pub fn load_reporting(path: &Path, warn: &mut dyn FnMut(String)) -> Result<Mesh> {
    let mut warnings = Vec::new();
    let mesh = load_collecting(path, &mut warnings)?;
    for warning in warnings {
        warn(format!("{}: {warning}", path.display()));
    }
    Ok(mesh)
}

fn load_collecting(path: &Path, warnings: &mut Vec<String>) -> Result<Mesh> {
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let mut warn_in_file = |warning: String| warnings.push(warning);
    let mesh = match extension.as_deref() {
        Some("obj") => obj::load(path)?,
        Some("ply") => ply::load(path, &mut warn_in_file)?,
        Some("stl") => stl::load(path, &mut warn_in_file)?,
        Some("gltf" | "glb") => gltf::load(path, &mut warn_in_file)?,
        _ => {
            let what = match path.extension() {
                Some(e) => format!("`.{}` files", e.to_string_lossy()),
                None => "files without an extension".to_owned(),
            };
            return Err(Error::Field {
                path: Some(path.to_path_buf()),
                field: "mesh".into(),
                message: format!("glint cannot read {what}; mesh files must be .obj, .ply, .stl, .gltf or .glb"),
            });
        }
    };
    mesh.validate().map_err(|err| err.in_file(path))?;
    Ok(mesh)
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// This mesh welded by position with smooth, angle-weighted normals
    /// that keep edges sharper than `crease_degrees` (180: fully smooth);
    /// see [`normals::smooth_normals`].
    pub fn smooth_normals(&self, crease_degrees: f32) -> Mesh {
        normals::smooth_normals(self, crease_degrees)
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))))
    }

    /// Check the invariants the pipeline relies on: finite positions; one
    /// finite, non-zero normal per vertex (the pipeline renormalizes, so
    /// meshes built in code need not pass unit normals); every
    /// triangle index in range; `colors` and `texcoords` empty or one finite
    /// value per vertex; `triangle_materials` empty, or one entry per
    /// triangle indexing `materials` (all 0 when `materials` is empty).
    ///
    /// The first violation is returned as an [`Error::Field`] on `mesh` whose
    /// message names the vertex or triangle.
    pub fn validate(&self) -> Result<()> {
        let fail = |message: String| Err(Error::field("mesh", message));
        let vertex_count = self.positions.len();
        if self.normals.len() != vertex_count {
            return fail(format!("{} normals for {} vertices", self.normals.len(), vertex_count));
        }
        if let Some((i, p)) = self.positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return fail(format!("vertex {i}: position {p} is not finite"));
        }
        if let Some((i, n)) = self.normals.iter().enumerate().find(|(_, n)| !n.is_finite()) {
            return fail(format!("vertex {i}: normal {n} is not finite"));
        }
        if let Some((i, n)) = self.normals.iter().enumerate().find(|(_, n)| n.length_squared() < 1e-24) {
            return fail(format!("vertex {i}: normal {n} has zero length"));
        }
        if !self.colors.is_empty() && self.colors.len() != vertex_count {
            return fail(format!("{} colors for {} vertices", self.colors.len(), vertex_count));
        }
        if let Some((i, c)) = self.colors.iter().enumerate().find(|(_, c)| !c.is_finite()) {
            return fail(format!("vertex {i}: color {c} is not finite"));
        }
        if !self.texcoords.is_empty() && self.texcoords.len() != vertex_count {
            return fail(format!("{} texture coordinates for {} vertices", self.texcoords.len(), vertex_count));
        }
        if let Some((i, uv)) = self.texcoords.iter().enumerate().find(|(_, uv)| !uv.is_finite()) {
            return fail(format!("vertex {i}: texture coordinate {uv} is not finite"));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i as usize >= vertex_count) {
                return fail(format!("triangle {t}: vertex index {bad} out of range ({vertex_count} vertices)"));
            }
        }
        if self.triangle_materials.is_empty() {
            return Ok(());
        }
        if self.triangle_materials.len() != self.triangles.len() {
            return fail(format!(
                "{} material indices for {} triangles",
                self.triangle_materials.len(),
                self.triangles.len()
            ));
        }
        let slots = self.materials.len().max(1);
        if let Some((t, &m)) = self.triangle_materials.iter().enumerate().find(|(_, &m)| m as usize >= slots) {
            return fail(format!("triangle {t}: material index {m} out of range ({} materials)", self.materials.len()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> Mesh {
        Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        }
    }

    fn message(mesh: &Mesh) -> String {
        mesh.validate().unwrap_err().to_string()
    }

    #[test]
    fn a_complete_mesh_is_valid() {
        triangle().validate().unwrap();
        let with_materials = Mesh {
            triangle_materials: vec![1],
            materials: vec![NamedMaterial::new("a", Material::default()), NamedMaterial::new("b", Material::default())],
            ..triangle()
        };
        with_materials.validate().unwrap();
        // Without materials of its own, slot 0 (the object's material) is allowed.
        Mesh { triangle_materials: vec![0], ..triangle() }.validate().unwrap();
    }

    #[test]
    fn violations_name_the_vertex_or_triangle() {
        let mut m = triangle();
        m.triangles.push([0, 2, 3]);
        assert_eq!(message(&m), "mesh: triangle 1: vertex index 3 out of range (3 vertices)");

        let mut m = triangle();
        m.positions[2].y = f32::NAN;
        assert_eq!(message(&m), "mesh: vertex 2: position [0, NaN, 0] is not finite");

        let mut m = triangle();
        m.normals[1] = Vec3::new(0.0, 0.0, f32::INFINITY);
        assert_eq!(message(&m), "mesh: vertex 1: normal [0, 0, inf] is not finite");

        let mut m = triangle();
        m.normals[0] = Vec3::new(0.0, 0.0, 0.5);
        m.validate().unwrap();
        m.normals[0] = Vec3::ZERO;
        assert_eq!(message(&m), "mesh: vertex 0: normal [0, 0, 0] has zero length");

        let mut m = triangle();
        m.colors = vec![Vec3::ONE; 2];
        assert_eq!(message(&m), "mesh: 2 colors for 3 vertices");
        m.colors = vec![Vec3::ONE, Vec3::splat(f32::NAN), Vec3::ONE];
        assert_eq!(message(&m), "mesh: vertex 1: color [NaN, NaN, NaN] is not finite");

        let mut m = triangle();
        m.texcoords = vec![Vec2::ZERO; 4];
        assert_eq!(message(&m), "mesh: 4 texture coordinates for 3 vertices");
        m.texcoords = vec![Vec2::ZERO, Vec2::ONE, Vec2::new(0.5, f32::INFINITY)];
        assert_eq!(message(&m), "mesh: vertex 2: texture coordinate [0.5, inf] is not finite");
        m.texcoords.clear();
        m.validate().unwrap();

        let mut m = triangle();
        m.normals.pop();
        assert_eq!(message(&m), "mesh: 2 normals for 3 vertices");

        let m = Mesh { triangle_materials: vec![0, 0], ..triangle() };
        assert_eq!(message(&m), "mesh: 2 material indices for 1 triangles");

        let m = Mesh { triangle_materials: vec![1], ..triangle() };
        assert_eq!(message(&m), "mesh: triangle 0: material index 1 out of range (0 materials)");
    }
}
