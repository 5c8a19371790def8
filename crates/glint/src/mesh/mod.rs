//! Triangle meshes: the in-memory type, OBJ/MTL loading, built-in shapes and
//! normal generation.
//!
//! Design rule: a [`Mesh`] is always complete once built: every vertex has a
//! unit normal, every index is in range, every triangle has a material slot.
//! The pipeline then never checks these per fragment.

use glam::Vec3;

use crate::material::Material;

/// A material as a mesh file names it (an MTL `newmtl`).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMaterial {
    /// The MTL name.
    pub name: String,
    /// The material, already mapped to glint's coefficients.
    pub material: Material,
}

/// An indexed triangle mesh in object space.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Triangles, counter-clockwise when seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle index into `materials`; empty when the mesh has no
    /// materials of its own (every triangle then uses slot 0).
    pub triangle_materials: Vec<u32>,
    /// The materials the mesh file defines (from its MTL), possibly empty.
    pub materials: Vec<NamedMaterial>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))))
    }
}
