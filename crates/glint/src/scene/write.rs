//! Writing a [`Scene`] back in the scene-file format (TOML or JSON), so that
//! reading the text again gives the same scene: the same numbers (each `f32`
//! written as its shortest decimal, which reads back as the same `f32`), the
//! same meshes and the same pictures.
//!
//! The written file is the resolved scene: every field explicit, placements
//! as `matrix` (row-major), materials inline. An object's mesh is written as
//! what it came from ([`MeshSource`]): the OBJ file by its absolute path, or
//! the built-in shape with every parameter. A mesh built in code has no such
//! name, and a scene holding one cannot be written.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use toml::{Table, Value};

use super::{Object, Scene};
use crate::camera::Projection;
use crate::error::{Error, Result};
use crate::light::{Attenuation, Light, LightColor};
use crate::material::Material;
use crate::mesh::builtin::ParameterValue;
use crate::names::EnumNames;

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

/// The shortest decimal of `x` that reads back as the same `f32`.
fn number(x: f32) -> Value {
    // Display gives the shortest string that parses back to the same f32;
    // as f64 it is the decimal, which the reader rounds to that f32 again.
    Value::Float(x.to_string().parse::<f64>().unwrap_or(f64::from(x)))
}

fn vector(v: Vec3) -> Value {
    Value::Array(v.to_array().into_iter().map(number).collect())
}

fn text(s: impl Into<String>) -> Value {
    Value::String(s.into())
}

fn table(entries: impl IntoIterator<Item = (&'static str, Value)>) -> Value {
    Value::Table(entries.into_iter().map(|(k, v)| (k.to_string(), v)).collect::<Table>())
}

fn colors(c: &LightColor) -> [(&'static str, Value); 3] {
    [("ambient", vector(c.ambient)), ("diffuse", vector(c.diffuse)), ("specular", vector(c.specular))]
}

fn attenuation(a: &Attenuation) -> Value {
    Value::Array([a.constant, a.linear, a.quadratic].into_iter().map(number).collect())
}

fn light(l: &Light) -> Value {
    let mut entries = vec![("type", text(l.kind_name()))];
    match l {
        Light::Ambient { color } => entries.push(("color", vector(*color))),
        Light::Directional(d) => {
            entries.extend(colors(&d.color));
            entries.push(("direction", vector(d.direction)));
        }
        Light::Point(p) => {
            entries.extend(colors(&p.color));
            entries.push(("position", vector(p.position)));
            entries.push(("attenuation", attenuation(&p.attenuation)));
        }
        Light::Spot(s) => {
            entries.extend(colors(&s.color));
            entries.push(("position", vector(s.position)));
            entries.push(("direction", vector(s.direction)));
            entries.push(("attenuation", attenuation(&s.attenuation)));
            entries.push(("cutoff", number(s.cutoff_deg)));
            entries.push(("exponent", number(s.exponent)));
        }
    }
    table(entries)
}

/// A material table with every field (`model` only when the material names one).
fn material(m: &Material) -> Value {
    let mut entries = vec![
        ("emission", vector(m.emission)),
        ("ambient", vector(m.ambient)),
        ("diffuse", vector(m.diffuse)),
        ("specular", vector(m.specular)),
        ("shininess", number(m.shininess)),
        ("opacity", number(m.opacity)),
    ];
    if let Some(brdf) = m.brdf {
        entries.push(("model", text(brdf.name())));
    }
    table(entries)
}

/// 16 numbers, row by row.
fn matrix(m: &Mat4) -> Value {
    Value::Array(m.transpose().to_cols_array().into_iter().map(number).collect())
}

fn object(i: usize, o: &Object) -> Result<Value> {
    let field = |name: &str| format!("objects[{i}].{name}");
    let mut entries = vec![("name", text(&o.name))];
    // The materials the reader gives an object that names none.
    let own: Vec<Material> = match o.mesh.materials.as_slice() {
        [] => vec![Material::default()],
        slots => slots.iter().map(|m| m.material).collect(),
    };
    match &o.source {
        MeshSource::Code => {
            return Err(Error::field(
                field("mesh"),
                format!("{:?} was built in code: a scene file can only name an OBJ file or a built-in shape", o.name),
            ))
        }
        MeshSource::File(path) => {
            let absolute = path.canonicalize().unwrap_or_else(|_| path.clone());
            entries.push(("mesh", text(absolute.to_string_lossy())));
        }
        MeshSource::Shape(shape) => {
            entries.push(("shape", text(shape.kind().name())));
            for (parameter, value) in shape.parameters() {
                let value = match value {
                    ParameterValue::Length(v) => number(v),
                    ParameterValue::Count(n) => Value::Integer(i64::from(n)),
                };
                entries.push((parameter.name(), value));
            }
        }
    }
    // The reader gives an object whose `material` is a table that material
    // in every slot of its mesh (at least one).
    let slots = o.mesh.materials.len().max(1);
    match o.materials.as_slice() {
        _ if o.materials == own => {}
        [first, rest @ ..] if o.materials.len() == slots && rest.iter().all(|m| m == first) => {
            entries.push(("material", material(first)))
        }
        _ => {
            return Err(Error::field(
                field("materials"),
                "are not one material for every slot, nor its OBJ's own: a scene file cannot give them",
            ))
        }
    }
    entries.push(("matrix", matrix(&o.world_from_object)));
    Ok(table(entries))
}

/// The scene as a scene-file document (the structure of
/// `docs/scene-format.md`).
pub fn to_document(scene: &Scene) -> Result<Table> {
    let image = &scene.image;
    let shading = &scene.shading;
    let camera = &scene.camera;
    let mut camera_entries = vec![
        ("eye", vector(camera.eye)),
        ("target", vector(camera.target)),
        ("up", vector(camera.up)),
        ("near", number(camera.near)),
        ("far", number(camera.far)),
    ];
    match camera.projection {
        Projection::Perspective { fov_y_deg } => {
            camera_entries.push(("projection", text("perspective")));
            camera_entries.push(("fov_y", number(fov_y_deg)));
        }
        Projection::Orthographic { height } => {
            camera_entries.push(("projection", text("orthographic")));
            camera_entries.push(("height", number(height)));
        }
    }
    let objects = scene.objects.iter().enumerate().map(|(i, o)| object(i, o)).collect::<Result<Vec<_>>>()?;
    let mut document = Table::new();
    document.insert(
        "image".into(),
        table([
            ("width", Value::Integer(i64::from(image.width))),
            ("height", Value::Integer(i64::from(image.height))),
            ("background", vector(image.background)),
            ("samples", Value::Integer(i64::from(image.samples))),
            ("output", text(image.output.name())),
            ("transparent", Value::Boolean(image.transparent)),
        ]),
    );
    document.insert(
        "shading".into(),
        table([
            ("model", text(shading.model.name())),
            ("interpolation", text(shading.interpolation.name())),
            ("local_viewer", Value::Boolean(shading.local_viewer)),
            ("two_sided", Value::Boolean(shading.two_sided)),
            ("cull", text(shading.cull.name())),
        ]),
    );
    document.insert("camera".into(), table(camera_entries));
    document.insert("lights".into(), Value::Array(scene.lights.iter().map(light).collect()));
    document.insert("objects".into(), Value::Array(objects));
    Ok(document)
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
    let text = match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("toml") => to_toml(scene)?,
        Some("json") => to_json(scene)? + "\n",
        _ => {
            return Err(Error::Io {
                path: path.to_path_buf(),
                message: "not a scene file: the name must end in .toml or .json".to_string(),
            })
        }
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
