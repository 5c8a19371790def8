//! Writing a [`Scene`] back in the scene-file format (TOML or JSON), so that
//! reading the text again gives the same scene: the same numbers (each `f32`
//! written as its shortest decimal, which reads back as the same `f32`), the
//! same meshes and the same pictures.
//!
//! The writer and the reader share one structure, [`SceneFile`]
//! ([`file`](super::file) derives both directions), so a key the reader
//! learns is a key the writer can write. The written file is the resolved
//! scene: every field explicit, placements as `matrix` (row-major),
//! materials inline. An object's mesh is written as what it came from
//! ([`MeshSource`]): the OBJ file by its absolute path, or the built-in shape
//! with every parameter. A mesh built in code has no such name, and a scene
//! holding one cannot be written.

use std::path::{Path, PathBuf};

use super::file::{Format, SceneFile};
use super::Scene;
use crate::error::{Error, Result};

/// Where an object's mesh came from: what a scene file names to get it.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum MeshSource {
    /// Built in code (from arrays, or changed after loading): no file names it.
    #[default]
    Code,
    /// A Wavefront OBJ file, as the reader found it.
    File(PathBuf),
    /// A built-in shape with every parameter.
    Shape(crate::mesh::builtin::Shape),
}

/// The scene as a scene-file document (the structure of
/// `docs/scene-format.md`), ready to serialize.
pub fn to_document(scene: &Scene) -> Result<SceneFile> {
    SceneFile::from_scene(scene)
}

/// The scene as TOML text.
pub fn to_toml(scene: &Scene) -> Result<String> {
    let document = to_document(scene)?;
    toml::to_string(&document).map_err(|e| Error::field("scene", format!("cannot be written as TOML: {e}")))
}

/// The scene as JSON text (pretty-printed).
pub fn to_json(scene: &Scene) -> Result<String> {
    let document = to_document(scene)?;
    serde_json::to_string_pretty(&document)
        .map_err(|e| Error::field("scene", format!("cannot be written as JSON: {e}")))
}

/// Write the scene to `path`, as TOML or JSON by its extension, atomically
/// ([`crate::output::write_file_atomically`]).
pub fn save(scene: &Scene, path: &Path) -> Result<()> {
    let text = match Format::of(path)? {
        Format::Toml => to_toml(scene)?,
        Format::Json => to_json(scene)? + "\n",
    };
    crate::output::write_file_atomically(path, |out| std::io::Write::write_all(out, text.as_bytes()))
        .map_err(|e| e.in_file(path))
}

impl Scene {
    /// Write the scene as a scene file; see [`save`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        save(self, path.as_ref())
    }
}
