//! The scene file format: one structure ([`SceneFile`]), read from and written
//! as TOML or JSON. `docs/scene-format.md` documents every field.
//!
//! The structure is plain serde derive, one struct per table, with
//! `deny_unknown_fields`: serde reads it, [`serde_path_to_error`] gives the
//! field path of a rejection (`lights[2].cutoff`) and the parser its
//! position (toml attaches the span of the value being read to an error
//! raised inside that value's `Deserialize`, serde_json its line), so a
//! message names the file, the line and the field. A value's own rule runs as
//! a `deserialize_with` function (the `checked!` list below) that calls the
//! core type's validator ([`Light`], [`Material`], [`Camera`],
//! [`ImageSettings`], [`validate_transform`], the shape registry of
//! [`crate::mesh::builtin`]), so that no range is written twice. Rules that
//! relate fields (a field the light's `type` does not have, a parameter the
//! shape does not have) run once the file is read; where such a rule names a
//! field, [`Source::line_of`] finds that field's line by walking the text a
//! second time to the path. Rules that only the whole scene can break
//! (`far > near`, `mesh` or `shape`, material names) name the field and the
//! file.
//!
//! To add a key to a table: add an `Option` field to its struct (the field
//! name is the key), with `#[serde(deserialize_with = "given",
//! skip_serializing_if = "Option::is_none")]`; where the value has a rule,
//! add a line to `checked!` that calls the core's validator and name that
//! function in `deserialize_with` instead; then use the field where the
//! table becomes its core type (`MaterialFile::material`, ...) and fill it
//! where the core type becomes the table (`MaterialFile::from`), so that
//! the writer keeps it. A built-in shape parameter is also a slot in
//! `ObjectFile::parameters`.

use std::collections::HashMap;
use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use crate::budget::MemoryBudget;
use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::light::{
    self, Attenuation, DirectionalLight, DiskLight, Light, LightColor, PointLight, RectLight, SpotLight,
    DEFAULT_SHADOW_SAMPLES,
};
use crate::material::{self as material, Brdf, Distribution, Fresnel, Material, ModelKeys, WardForm, PRESETS};
use crate::mesh::builtin::{check_parameter, ParameterRange, ParameterValue, Shape, ShapeKind, ShapeParameter};
use crate::mesh::{self, Mesh};
use crate::names::{EnumNames, UnknownName};
use crate::scene::{
    compose_transform, validate_transform, Cull, ImageSettings, Interpolation, MeshSource, Object, Outline,
    OutputEncoding, Scene, ShadingSettings,
};
use crate::texture::{Filter, MapSlot, MaterialMaps, Sampler, TextureTable, UvTransform, Wrap};

/// The text of the built-in demo scene (`glint`'s example scene file).
pub const DEMO_TOML: &str = include_str!("demo.toml");

pub use crate::mesh::builtin::MAX_SHAPE_TRIANGLES;

/// Read a scene file: `.toml` or `.json` by extension. Mesh paths in it are
/// relative to the file's directory. Built-in shapes are held to the
/// machine's memory ([`MemoryBudget::machine`]); see [`load_within`].
pub fn load(path: &Path) -> Result<Scene> {
    load_within(path, &MemoryBudget::machine())
}

/// [`load`], refusing built-in shapes that would not fit in `budget`
/// (`--max-memory`) before any is built.
pub fn load_within(path: &Path, budget: &MemoryBudget) -> Result<Scene> {
    let format = Format::of(path)?;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, &e))?;
    let base_dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    parse(Source { text: &text, format, file: path }, base_dir, budget)
}

impl Scene {
    /// Read a scene file; see [`load`].
    pub fn load(path: impl AsRef<Path>) -> Result<Scene> {
        load(path.as_ref())
    }
}

/// Parse a scene written in TOML. `source` names the text in messages;
/// mesh paths are resolved against `base_dir`.
pub fn parse_toml(text: &str, source: &Path, base_dir: &Path) -> Result<Scene> {
    parse(Source { text, format: Format::Toml, file: source }, base_dir, &MemoryBudget::machine())
}

/// Parse a scene written in JSON (the same structure as the TOML form).
/// `source` names the text in messages; mesh paths are resolved against
/// `base_dir`.
pub fn parse_json(text: &str, source: &Path, base_dir: &Path) -> Result<Scene> {
    parse(Source { text, format: Format::Json, file: source }, base_dir, &MemoryBudget::machine())
}

fn parse(source: Source<'_>, base_dir: &Path, budget: &MemoryBudget) -> Result<Scene> {
    let document: Document = source.read()?;
    build(document.0, &source, base_dir, budget)
}

/// The two spellings of the format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Toml,
    Json,
}

impl Format {
    /// The format a file's extension names.
    pub(crate) fn of(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("toml") => Ok(Format::Toml),
            Some("json") => Ok(Format::Json),
            _ => Err(Error::Io {
                path: path.to_path_buf(),
                message: "not a scene file: the name must end in .toml or .json".to_string(),
            }),
        }
    }
}

// ---------------------------------------------------------------------------
// The text being read: parser errors to glint errors (one line, the file, the
// line, the field path), and the line of a field found again.

/// A scene file's text, its format and the name messages give it.
struct Source<'a> {
    text: &'a str,
    format: Format,
    file: &'a Path,
}

impl Source<'_> {
    /// Deserialize the whole text as `T`, every error with file, line and path.
    fn read<T: de::DeserializeOwned>(&self) -> Result<T> {
        match self.format {
            Format::Toml => serde_path_to_error::deserialize(toml::Deserializer::new(self.text)).map_err(|e| {
                let line = e.inner().span().map(|span| self.line_at(span.start));
                self.error(line, &field_path(e.path()), e.inner().message())
            }),
            Format::Json => {
                let mut deserializer = serde_json::Deserializer::from_str(self.text);
                let value = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
                    let data = e.inner().classify() == serde_json::error::Category::Data;
                    let path = match field_path(e.path()) {
                        path if path.is_empty() && data => "scene".to_string(),
                        path => path,
                    };
                    self.json_error(&path, e.inner())
                })?;
                deserializer.end().map_err(|e| self.json_error("", &e))?;
                Ok(value)
            }
        }
    }

    fn json_error(&self, path: &str, err: &serde_json::Error) -> Error {
        let full = err.to_string();
        let suffix = format!(" at line {} column {}", err.line(), err.column());
        let message = full.strip_suffix(&suffix).unwrap_or(&full);
        self.error((err.line() > 0).then_some(err.line()), path, message)
    }

    /// The 1-based line of byte `offset`.
    fn line_at(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    /// An error at `line` (where known) on the field `path` (`""` for none),
    /// with the parser's or a rule's `message` made one line.
    fn error(&self, line: Option<usize>, path: &str, message: &str) -> Error {
        let (suffix, message) = split_suffix(message);
        let message = one_line(message);
        let mut field = format!("{path}{suffix}");
        // serde names a key given twice (JSON allows it) without its path.
        if let Some(key) = message.strip_prefix("duplicate field `").and_then(|m| m.split('`').next()) {
            field = join(&field, key);
        }
        match line {
            Some(line) => {
                let message = if field.is_empty() { message } else { format!("{field}: {message}") };
                Error::Syntax { path: self.file.to_path_buf(), line, message }
            }
            None => Error::Field {
                path: Some(self.file.to_path_buf()),
                field: if field.is_empty() { "scene".to_string() } else { field },
                message,
            },
        }
    }

    /// The line where the value at `path` is written, found by reading the
    /// text again up to it.
    fn line_of(&self, path: &[Step<'_>]) -> Option<usize> {
        let probe = Probe { path };
        match self.format {
            Format::Toml => {
                let err = probe.deserialize(toml::Deserializer::new(self.text)).err()?;
                (err.message() == Probe::FOUND).then(|| err.span().map(|s| self.line_at(s.start)))?
            }
            Format::Json => {
                let err = probe.deserialize(&mut serde_json::Deserializer::from_str(self.text)).err()?;
                (err.to_string().starts_with(Probe::FOUND) && err.line() > 0).then_some(err.line())
            }
        }
    }
}

fn one_line(message: &str) -> String {
    message.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}

/// `parent.key`, quoting a key that is not a bare TOML key.
fn join(parent: &str, key: &str) -> String {
    let bare = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let key = if bare { key.to_string() } else { format!("{key:?}") };
    if parent.is_empty() {
        key
    } else {
        format!("{parent}.{key}")
    }
}

fn index(parent: &str, i: usize) -> String {
    format!("{parent}[{i}]")
}

/// The path serde_path_to_error recorded, spelled as the format's documentation does.
fn field_path(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index: i } => out = index(&out, *i),
            Segment::Map { key } => out = join(&out, key),
            Segment::Enum { variant } => out = join(&out, variant),
            Segment::Unknown => out = join(&out, "?"),
        }
    }
    out
}

/// One step of a field path, for [`Source::line_of`].
#[derive(Debug, Clone, Copy)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn steps_text(path: &[Step<'_>]) -> String {
    path.iter().fold(String::new(), |out, step| match step {
        Step::Key(key) => join(&out, key),
        Step::Index(i) => index(&out, *i),
    })
}

/// Walks the text to `path` and fails there, so that the parser's error
/// carries the position of that value.
struct Probe<'p> {
    path: &'p [Step<'p>],
}

impl Probe<'_> {
    const FOUND: &'static str = "found the field";
}

impl<'de> DeserializeSeed<'de> for Probe<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<(), D::Error> {
        if self.path.is_empty() {
            return Err(de::Error::custom(Probe::FOUND));
        }
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Probe<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table or an array")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<(), A::Error> {
        while let Some(key) = map.next_key::<String>()? {
            match self.path.split_first() {
                Some((Step::Key(wanted), rest)) if *wanted == key => return map.next_value_seed(Probe { path: rest }),
                _ => map.next_value::<IgnoredAny>().map(|_| ())?,
            }
        }
        Err(de::Error::custom("no such field"))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<(), A::Error> {
        let mut i = 0;
        loop {
            let found = match self.path.split_first() {
                Some((Step::Index(wanted), rest)) if *wanted == i => seq.next_element_seed(Probe { path: rest })?,
                _ => seq.next_element::<IgnoredAny>()?.map(|_| ()),
            };
            if found.is_none() {
                return Err(de::Error::custom("no such element"));
            }
            i += 1;
        }
    }
}

// ---------------------------------------------------------------------------
// Values: numbers, names, and the core's rules as `deserialize_with`.

/// A rule's message for the field being read, with a tail for the path
/// (`[1]`: the second component) that [`Source::error`] appends.
fn with_suffix(suffix: &str, message: &str) -> String {
    if suffix.is_empty() {
        message.to_string()
    } else {
        format!("{SUFFIX}{suffix}{SUFFIX}{message}")
    }
}

/// Marks the path tail in a rule's message ([`with_suffix`]).
const SUFFIX: char = '\u{1}';

fn split_suffix(message: &str) -> (&str, &str) {
    message.strip_prefix(SUFFIX).and_then(|rest| rest.split_once(SUFFIX)).unwrap_or(("", message))
}

/// `value` held to a core rule. The rule's field names the value itself
/// (`cutoff`), or a part of it (`attenuation[1]`): the part is kept.
fn rule<T, E: de::Error>(value: T, check: impl FnOnce(&T) -> Result<()>) -> std::result::Result<T, E> {
    match check(&value) {
        Ok(()) => Ok(value),
        Err(Error::Field { field, message, .. }) | Err(Error::Limit { what: field, message, .. }) => {
            let part = field.trim_start_matches(|c: char| c.is_ascii_alphanumeric() || c == '_');
            Err(E::custom(with_suffix(part, &message)))
        }
        Err(other) => Err(E::custom(other)),
    }
}

/// A finite number that fits an `f32`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Real(f32);

/// A number for messages: plain when of a readable size, else scientific.
struct Number(f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude != 0.0 && magnitude.is_finite() && !(1e-4..1e9).contains(&magnitude) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl Real {
    fn new<E: de::Error>(x: f64) -> std::result::Result<Real, E> {
        if !x.is_finite() {
            return Err(E::custom(format!("expected a finite number, found {}", Number(x))));
        }
        let single = x as f32;
        if !single.is_finite() {
            return Err(E::custom(format!("{} is too large (the largest 32-bit float is {:e})", Number(x), f32::MAX)));
        }
        Ok(Real(single))
    }
}

struct RealVisitor;

impl Visitor<'_> for RealVisitor {
    type Value = Real;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Real, E> {
        Real::new(v)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Real, E> {
        Real::new(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Real, E> {
        Real::new(v as f64)
    }
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Real, D::Error> {
        deserializer.deserialize_f64(RealVisitor)
    }
}

impl Serialize for Real {
    /// The shortest decimal that reads back as the same `f32`.
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        // Display gives the shortest string that parses back to the same f32;
        // as f64 it is that decimal, which the reader rounds to the f32 again.
        serializer.serialize_f64(self.0.to_string().parse::<f64>().unwrap_or(f64::from(self.0)))
    }
}

/// Three numbers: a position, a colour, angles.
type Triple = [Real; 3];

fn vec3([x, y, z]: Triple) -> Vec3 {
    Vec3::new(x.0, y.0, z.0)
}

fn triple(v: Vec3) -> Triple {
    v.to_array().map(Real)
}

fn attenuation_of([constant, linear, quadratic]: Triple) -> Attenuation {
    Attenuation { constant: constant.0, linear: linear.0, quadratic: quadratic.0 }
}

/// One number for every component, or `N` numbers (`alpha = 0.2` or
/// `alpha = [0.1, 0.4]`; `ior = 1.5` or `ior = [0.2, 0.4, 1.4]`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reals<const N: usize>([f32; N]);

struct RealsVisitor<const N: usize>;

impl<'de, const N: usize> Visitor<'de> for RealsVisitor<N> {
    type Value = Reals<N>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a number or an array of {N} numbers")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Reals<N>, E> {
        Ok(Reals([Real::new::<E>(v)?.0; N]))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Reals<N>, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Reals<N>, E> {
        self.visit_f64(v as f64)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Reals<N>, A::Error> {
        let mut out = [0.0; N];
        for (i, x) in out.iter_mut().enumerate() {
            *x = seq.next_element::<Real>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?.0;
        }
        if seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(N + 1, &self));
        }
        Ok(Reals(out))
    }
}

impl<'de, const N: usize> Deserialize<'de> for Reals<N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Reals<N>, D::Error> {
        deserializer.deserialize_any(RealsVisitor::<N>)
    }
}

impl<const N: usize> Serialize for Reals<N> {
    /// One number when every component is the same.
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        if self.0.iter().all(|&x| x == self.0[0]) {
            Real(self.0[0]).serialize(serializer)
        } else {
            self.0.map(Real).serialize(serializer)
        }
    }
}

/// A value of a core enum, by the name [`EnumNames`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Named<T>(T);

struct NamedVisitor<T>(PhantomData<T>);

impl<T: EnumNames + FromStr<Err = UnknownName>> Visitor<'_> for NamedVisitor<T> {
    type Value = Named<T>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&T::expected())
    }
    fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Named<T>, E> {
        v.parse().map(Named).map_err(E::custom)
    }
}

impl<'de, T: EnumNames + FromStr<Err = UnknownName>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        deserializer.deserialize_str(NamedVisitor(PhantomData))
    }
}

impl<T: EnumNames> Serialize for Named<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.0.name())
    }
}

/// A wrap mode for both axes, or `[s, t]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wraps([Wrap; 2]);

struct WrapsVisitor;

impl<'de> Visitor<'de> for WrapsVisitor {
    type Value = Wraps;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} or an array of two of them ([s, t])", Wrap::expected())
    }
    fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Wraps, E> {
        let wrap: Wrap = v.parse().map_err(E::custom)?;
        Ok(Wraps([wrap; 2]))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Wraps, A::Error> {
        let mut out = [Wrap::Repeat; 2];
        for (i, x) in out.iter_mut().enumerate() {
            *x = seq.next_element::<Named<Wrap>>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?.0;
        }
        if seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(3, &self));
        }
        Ok(Wraps(out))
    }
}

impl<'de> Deserialize<'de> for Wraps {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Wraps, D::Error> {
        deserializer.deserialize_any(WrapsVisitor)
    }
}

impl Serialize for Wraps {
    /// One name when both axes agree.
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        if self.0[0] == self.0[1] {
            Named(self.0[0]).serialize(serializer)
        } else {
            self.0.map(Named).serialize(serializer)
        }
    }
}

/// `deserialize_with` functions: each reads a value of its type and holds it
/// to a rule of the core (or of the format, for the mesh path), so the value
/// is refused at its line. The field is an `Option`, given or not.
macro_rules! checked {
    ($($(#[$meta:meta])* $name:ident: $ty:ty => $check:expr;)+) => {$(
        $(#[$meta])*
        fn $name<'de, D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Option<$ty>, D::Error> {
            let value = <$ty as Deserialize>::deserialize(deserializer)?;
            rule(value, $check).map(Some)
        }
    )+};
}

checked! {
    width: u32 => |w| ImageSettings::validate_size("width", *w);
    height: u32 => |h| ImageSettings::validate_size("height", *h);
    samples: u32 => |n| ImageSettings::validate_samples(*n);
    outline_width: i64 => |w| Outline::validate_width(*w);
    tangent: Triple => |t| Object::validate_tangent(vec3(*t));
    outline_color: Triple => |c| Outline::validate_color(vec3(*c));
    fov_y: Real => |x| Projection::Perspective { fov_y_deg: x.0 }.validate();
    view_height: Real => |x| Projection::Orthographic { height: x.0 }.validate();
    near: Real => |x| Camera::validate_near(x.0);
    up: Triple => |v| Camera::validate_up(vec3(*v));
    direction: Triple => |v| light::validate_direction(vec3(*v));
    attenuation: Triple => |v| attenuation_of(*v).validate();
    cutoff: Real => |x| light::validate_cutoff(x.0);
    exponent: Real => |x| light::validate_exponent(x.0);
    range: Real => |x| light::validate_range(Some(x.0));
    radius: Real => |x| light::validate_radius(x.0);
    shadow_samples: u32 => |n| light::validate_shadow_samples(*n);
    edge: Triple => |e| light::validate_edge("u", vec3(*e));
    shininess: Real => |x| Material::validate_shininess(x.0);
    anisotropy: u32 => |n| Sampler::validate_anisotropy(*n);
    texture_path: String => |path| if path.trim().is_empty() {
        Err(Error::field("map", "must not be empty"))
    } else {
        Ok(())
    };
    opacity: Real => |x| Material::validate_opacity(x.0);
    preset: String => |name| match Material::preset(name) {
        Some(_) => Ok(()),
        None => {
            let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
            Err(Error::field("preset", format!("unknown preset {name:?}; the presets are: {}", names.join(", "))))
        }
    };
    mesh_path: String => |path| if path.trim().is_empty() {
        Err(Error::field("mesh", "must not be empty"))
    } else {
        Ok(())
    };
}

/// `deserialize_with` for a field without a rule of its own: the value
/// itself, so that JSON's `null` is refused like any other wrong type (serde
/// would read it as the field left out).
fn given<'de, D: Deserializer<'de>, T: Deserialize<'de>>(deserializer: D) -> std::result::Result<Option<T>, D::Error> {
    T::deserialize(deserializer).map(Some)
}

/// A table, never an array in its place (serde's derive would read a
/// struct from an array of its fields in order).
trait Section: for<'de> Deserialize<'de> {
    /// Words for messages: "a light table".
    const WHAT: &'static str;
}

struct SectionVisitor<T>(PhantomData<T>);

impl<'de, T: Section> Visitor<'de> for SectionVisitor<T> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(T::WHAT)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<T, A::Error> {
        T::deserialize(de::value::MapAccessDeserializer::new(map))
    }
}

/// `deserialize_with` for an optional table field.
fn optional_table<'de, D: Deserializer<'de>, T: Section>(deserializer: D) -> std::result::Result<Option<T>, D::Error> {
    table(deserializer).map(Some)
}

/// `deserialize_with` for a table field.
fn table<'de, D: Deserializer<'de>, T: Section>(deserializer: D) -> std::result::Result<T, D::Error> {
    deserializer.deserialize_any(SectionVisitor(PhantomData))
}

/// A table, for the elements of an array of tables.
struct Entry<T>(T);

impl<'de, T: Section> Deserialize<'de> for Entry<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        table(deserializer).map(Entry)
    }
}

/// `deserialize_with` for an array of tables (`[[lights]]`).
fn tables<'de, D: Deserializer<'de>, T: Section>(deserializer: D) -> std::result::Result<Vec<T>, D::Error> {
    struct Tables<T>(PhantomData<T>);
    impl<'de, T: Section> Visitor<'de> for Tables<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of {}s", T::WHAT.trim_start_matches("a "))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Vec<T>, A::Error> {
            let mut out = Vec::new();
            while let Some(Entry(item)) = seq.next_element::<Entry<T>>()? {
                out.push(item);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_seq(Tables(PhantomData))
}

// ---------------------------------------------------------------------------
// The document, table by table.

/// A scene in the scene-file format, as read or to be written: each table
/// holds what the file gives, each absent field its default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneFile {
    #[serde(deserialize_with = "table")]
    image: ImageFile,
    #[serde(deserialize_with = "table")]
    shading: ShadingFile,
    #[serde(deserialize_with = "table")]
    camera: CameraFile,
    #[serde(deserialize_with = "tables", skip_serializing_if = "Vec::is_empty")]
    lights: Vec<LightFile>,
    #[serde(skip_serializing_if = "Materials::is_empty")]
    materials: Materials,
    #[serde(deserialize_with = "tables", skip_serializing_if = "Vec::is_empty")]
    objects: Vec<ObjectFile>,
}

impl Section for SceneFile {
    const WHAT: &'static str = "a table of sections (image, shading, camera, lights, materials, objects)";
}

/// The whole text: [`SceneFile`], a table.
struct Document(SceneFile);

impl<'de> Deserialize<'de> for Document {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        table(deserializer).map(Document)
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ImageFile {
    #[serde(deserialize_with = "width", skip_serializing_if = "Option::is_none")]
    width: Option<u32>,
    #[serde(deserialize_with = "height", skip_serializing_if = "Option::is_none")]
    height: Option<u32>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    background: Option<Triple>,
    #[serde(deserialize_with = "samples", skip_serializing_if = "Option::is_none")]
    samples: Option<u32>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    output: Option<Named<OutputEncoding>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    transparent: Option<bool>,
    #[serde(deserialize_with = "optional_table", skip_serializing_if = "Option::is_none")]
    outline: Option<OutlineFile>,
}

impl Section for ImageFile {
    const WHAT: &'static str = "a table";
}

/// `[image] outline = { width = 1, color = [0, 0, 0] }`: each field
/// defaults to [`Outline::default`]'s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct OutlineFile {
    #[serde(deserialize_with = "outline_width", skip_serializing_if = "Option::is_none")]
    width: Option<i64>,
    #[serde(deserialize_with = "outline_color", skip_serializing_if = "Option::is_none")]
    color: Option<Triple>,
}

impl Section for OutlineFile {
    const WHAT: &'static str = "an outline table ({ width = 1, color = [0, 0, 0] })";
}

impl OutlineFile {
    fn outline(&self) -> Outline {
        let d = Outline::default();
        // `width` was checked to be in 1..=MAX_OUTLINE_WIDTH.
        Outline { width: self.width.map_or(d.width, |w| w as u32), color: self.color.map_or(d.color, vec3) }
    }
}

impl From<&Outline> for OutlineFile {
    fn from(outline: &Outline) -> Self {
        OutlineFile { width: Some(i64::from(outline.width)), color: Some(triple(outline.color)) }
    }
}

impl ImageFile {
    fn settings(&self) -> ImageSettings {
        let d = ImageSettings::default();
        ImageSettings {
            width: self.width.unwrap_or(d.width),
            height: self.height.unwrap_or(d.height),
            background: self.background.map_or(d.background, vec3),
            samples: self.samples.unwrap_or(d.samples),
            output: self.output.map_or(d.output, |n| n.0),
            transparent: self.transparent.unwrap_or(d.transparent),
            outline: self.outline.as_ref().map(OutlineFile::outline),
        }
    }
}

impl From<&ImageSettings> for ImageFile {
    fn from(image: &ImageSettings) -> Self {
        ImageFile {
            width: Some(image.width),
            height: Some(image.height),
            background: Some(triple(image.background)),
            samples: Some(image.samples),
            output: Some(Named(image.output)),
            transparent: Some(image.transparent),
            outline: image.outline.as_ref().map(OutlineFile::from),
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ShadingFile {
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    model: Option<Named<Brdf>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    interpolation: Option<Named<Interpolation>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    local_viewer: Option<bool>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    two_sided: Option<bool>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    cull: Option<Named<Cull>>,
    /// Shadows for every light (`shadows = true` on each): applied to the
    /// lights as they are read, not a setting of the renderer.
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    shadows: Option<bool>,
}

impl Section for ShadingFile {
    const WHAT: &'static str = "a table";
}

impl ShadingFile {
    fn settings(&self) -> ShadingSettings {
        let d = ShadingSettings::default();
        ShadingSettings {
            model: self.model.map_or(d.model, |n| n.0),
            interpolation: self.interpolation.map_or(d.interpolation, |n| n.0),
            local_viewer: self.local_viewer.unwrap_or(d.local_viewer),
            two_sided: self.two_sided.unwrap_or(d.two_sided),
            cull: self.cull.map_or(d.cull, |n| n.0),
        }
    }
}

impl From<&ShadingSettings> for ShadingFile {
    fn from(s: &ShadingSettings) -> Self {
        ShadingFile {
            model: Some(Named(s.model)),
            interpolation: Some(Named(s.interpolation)),
            local_viewer: Some(s.local_viewer),
            two_sided: Some(s.two_sided),
            cull: Some(Named(s.cull)),
            shadows: None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ProjectionKind {
    Perspective,
    Orthographic,
}

crate::names::enum_names!(ProjectionKind {
    "perspective" => ProjectionKind::Perspective,
    "orthographic" => ProjectionKind::Orthographic,
});

/// The orthographic view height when the file gives none.
const DEFAULT_ORTHOGRAPHIC_HEIGHT: f32 = 2.0;

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct CameraFile {
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    projection: Option<Named<ProjectionKind>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    eye: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    target: Option<Triple>,
    #[serde(deserialize_with = "up", skip_serializing_if = "Option::is_none")]
    up: Option<Triple>,
    #[serde(deserialize_with = "fov_y", skip_serializing_if = "Option::is_none")]
    fov_y: Option<Real>,
    #[serde(deserialize_with = "view_height", skip_serializing_if = "Option::is_none")]
    height: Option<Real>,
    #[serde(deserialize_with = "near", skip_serializing_if = "Option::is_none")]
    near: Option<Real>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    far: Option<Real>,
}

impl Section for CameraFile {
    const WHAT: &'static str = "a table";
}

impl CameraFile {
    fn camera(&self) -> Camera {
        let d = Camera::default();
        let default_fov = match d.projection {
            Projection::Perspective { fov_y_deg } => fov_y_deg,
            Projection::Orthographic { .. } => 45.0,
        };
        let projection = match self.projection.map_or(ProjectionKind::Perspective, |n| n.0) {
            ProjectionKind::Perspective => {
                Projection::Perspective { fov_y_deg: self.fov_y.map_or(default_fov, |x| x.0) }
            }
            ProjectionKind::Orthographic => {
                Projection::Orthographic { height: self.height.map_or(DEFAULT_ORTHOGRAPHIC_HEIGHT, |x| x.0) }
            }
        };
        Camera {
            eye: self.eye.map_or(d.eye, vec3),
            target: self.target.map_or(d.target, vec3),
            up: self.up.map_or(d.up, vec3),
            projection,
            near: self.near.map_or(d.near, |x| x.0),
            far: self.far.map_or(d.far, |x| x.0),
        }
    }
}

impl From<&Camera> for CameraFile {
    fn from(c: &Camera) -> Self {
        let (projection, fov_y, height) = match c.projection {
            Projection::Perspective { fov_y_deg } => (ProjectionKind::Perspective, Some(Real(fov_y_deg)), None),
            Projection::Orthographic { height } => (ProjectionKind::Orthographic, None, Some(Real(height))),
        };
        CameraFile {
            projection: Some(Named(projection)),
            eye: Some(triple(c.eye)),
            target: Some(triple(c.target)),
            up: Some(triple(c.up)),
            fov_y,
            height,
            near: Some(Real(c.near)),
            far: Some(Real(c.far)),
        }
    }
}

// --- lights

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LightKind {
    Ambient,
    Directional,
    Point,
    Spot,
    Rect,
    Disk,
}

crate::names::enum_names!(LightKind {
    "ambient" => LightKind::Ambient,
    "directional" => LightKind::Directional,
    "point" => LightKind::Point,
    "spot" => LightKind::Spot,
    "rect" => LightKind::Rect,
    "disk" => LightKind::Disk,
});

impl LightKind {
    /// The keys a light of this kind has, in the documentation's order.
    fn fields(self) -> &'static [&'static str] {
        match self {
            LightKind::Ambient => &["type", "color"],
            LightKind::Directional => &["type", "color", "ambient", "diffuse", "specular", "direction", "shadows"],
            LightKind::Point => {
                &["type", "color", "ambient", "diffuse", "specular", "position", "attenuation", "range", "shadows"]
            }
            LightKind::Spot => &[
                "type",
                "color",
                "ambient",
                "diffuse",
                "specular",
                "position",
                "direction",
                "attenuation",
                "cutoff",
                "inner_cutoff",
                "exponent",
                "range",
                "shadows",
            ],
            LightKind::Rect => &["type", "color", "position", "u", "v", "two_sided", "shadows", "shadow_samples"],
            LightKind::Disk => {
                &["type", "color", "position", "direction", "radius", "two_sided", "shadows", "shadow_samples"]
            }
        }
    }

    /// The keys a light of this kind must give.
    fn required(self) -> &'static [&'static str] {
        match self {
            LightKind::Rect => &["u", "v"],
            LightKind::Disk => &["radius"],
            _ => &[],
        }
    }
}

/// The position of a point or spot light that gives none. OpenGL has no
/// default for a positional light (its default light is directional).
const DEFAULT_LIGHT_POSITION: Vec3 = Vec3::ZERO;
/// OpenGL's default spot direction `(0, 0, -1)`, also the direction of a
/// directional light at OpenGL's default position `(0, 0, 1, 0)`.
const DEFAULT_LIGHT_DIRECTION: Vec3 = Vec3::NEG_Z;
/// OpenGL's default cutoff, 180, means "not a spot"; a glint spot light needs
/// a cone, and the widest one is the hemisphere.
const DEFAULT_SPOT_CUTOFF_DEG: f32 = 90.0;
/// The colour of an ambient light that gives none: OpenGL's default light
/// ambient, 0. (OpenGL's implicit global ambient of 0.2 does not exist here:
/// the global ambient is the sum of the ambient lights given.)
const DEFAULT_AMBIENT_LIGHT: Vec3 = Vec3::ZERO;

/// One `[[lights]]` table: `type` and the fields of that type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    #[serde(rename = "type")]
    kind: Named<LightKind>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    color: Option<Triple>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    ambient: Option<Triple>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    diffuse: Option<Triple>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    specular: Option<Triple>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    position: Option<Triple>,
    #[serde(default, deserialize_with = "direction", skip_serializing_if = "Option::is_none")]
    direction: Option<Triple>,
    #[serde(default, deserialize_with = "attenuation", skip_serializing_if = "Option::is_none")]
    attenuation: Option<Triple>,
    #[serde(default, deserialize_with = "cutoff", skip_serializing_if = "Option::is_none")]
    cutoff: Option<Real>,
    #[serde(default, deserialize_with = "exponent", skip_serializing_if = "Option::is_none")]
    exponent: Option<Real>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    inner_cutoff: Option<Real>,
    #[serde(default, deserialize_with = "range", skip_serializing_if = "Option::is_none")]
    range: Option<Real>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    shadows: Option<bool>,
    #[serde(default, deserialize_with = "edge", skip_serializing_if = "Option::is_none")]
    u: Option<Triple>,
    #[serde(default, deserialize_with = "edge", skip_serializing_if = "Option::is_none")]
    v: Option<Triple>,
    #[serde(default, deserialize_with = "radius", skip_serializing_if = "Option::is_none")]
    radius: Option<Real>,
    #[serde(default, deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    two_sided: Option<bool>,
    #[serde(default, deserialize_with = "shadow_samples", skip_serializing_if = "Option::is_none")]
    shadow_samples: Option<u32>,
}

impl Section for LightFile {
    const WHAT: &'static str = "a light table";
}

impl LightFile {
    /// The light; `shadows` is `[shading] shadows`, for a light that does
    /// not say.
    fn light(&self, shadows: bool) -> Light {
        let shadows = self.shadows.unwrap_or(shadows);
        let defaults = LightColor::default();
        let v = |t: Option<Triple>| t.map(vec3);
        let color = LightColor {
            ambient: v(self.ambient).unwrap_or(defaults.ambient),
            diffuse: v(self.diffuse).or(v(self.color)).unwrap_or(defaults.diffuse),
            specular: v(self.specular).or(v(self.color)).unwrap_or(defaults.specular),
        };
        let position = v(self.position).unwrap_or(DEFAULT_LIGHT_POSITION);
        // Normalized in f64, rounded once.
        let direction = v(self.direction)
            .and_then(|d| d.as_dvec3().try_normalize())
            .map_or(DEFAULT_LIGHT_DIRECTION, |d| d.as_vec3());
        let attenuation = self.attenuation.map(attenuation_of).unwrap_or_default();
        match self.kind.0 {
            LightKind::Ambient => Light::Ambient { color: v(self.color).unwrap_or(DEFAULT_AMBIENT_LIGHT) },
            LightKind::Directional => Light::Directional(DirectionalLight { shadows, direction, color }),
            LightKind::Point => {
                Light::Point(PointLight { shadows, position, attenuation, range: self.range.map(|x| x.0), color })
            }
            LightKind::Spot => Light::Spot(SpotLight {
                shadows,
                position,
                direction,
                cutoff_deg: self.cutoff.map_or(DEFAULT_SPOT_CUTOFF_DEG, |x| x.0),
                exponent: self.exponent.map_or(0.0, |x| x.0),
                inner_cutoff_deg: self.inner_cutoff.map(|x| x.0),
                attenuation,
                range: self.range.map(|x| x.0),
                color,
            }),
            // `u`, `v` and `radius` are required ([`LightKind::required`]).
            LightKind::Rect => Light::Rect(RectLight {
                shadows,
                position,
                u: v(self.u).unwrap_or(Vec3::X),
                v: v(self.v).unwrap_or(Vec3::Y),
                color: v(self.color).unwrap_or(Vec3::ONE),
                two_sided: self.two_sided.unwrap_or(false),
                shadow_samples: self.shadow_samples.unwrap_or(DEFAULT_SHADOW_SAMPLES),
            }),
            LightKind::Disk => Light::Disk(DiskLight {
                shadows,
                position,
                direction,
                radius: self.radius.map_or(1.0, |x| x.0),
                color: v(self.color).unwrap_or(Vec3::ONE),
                two_sided: self.two_sided.unwrap_or(false),
                shadow_samples: self.shadow_samples.unwrap_or(DEFAULT_SHADOW_SAMPLES),
            }),
        }
    }
}

impl From<&Light> for LightFile {
    fn from(l: &Light) -> Self {
        let mut file = LightFile {
            kind: Named(LightKind::Ambient),
            color: None,
            ambient: None,
            diffuse: None,
            specular: None,
            position: None,
            direction: None,
            attenuation: None,
            cutoff: None,
            exponent: None,
            inner_cutoff: None,
            range: None,
            shadows: l.shadows().then_some(true),
            u: None,
            v: None,
            radius: None,
            two_sided: None,
            shadow_samples: None,
        };
        let attenuation = |a: &Attenuation| Some([a.constant, a.linear, a.quadratic].map(Real));
        let colors = |file: &mut LightFile, c: &LightColor| {
            file.ambient = Some(triple(c.ambient));
            file.diffuse = Some(triple(c.diffuse));
            file.specular = Some(triple(c.specular));
        };
        match l {
            Light::Ambient { color } => file.color = Some(triple(*color)),
            Light::Directional(d) => {
                file.kind = Named(LightKind::Directional);
                colors(&mut file, &d.color);
                file.direction = Some(triple(d.direction));
            }
            Light::Point(p) => {
                file.kind = Named(LightKind::Point);
                colors(&mut file, &p.color);
                file.position = Some(triple(p.position));
                file.attenuation = attenuation(&p.attenuation);
                file.range = p.range.map(Real);
            }
            Light::Spot(s) => {
                file.kind = Named(LightKind::Spot);
                colors(&mut file, &s.color);
                file.position = Some(triple(s.position));
                file.direction = Some(triple(s.direction));
                file.attenuation = attenuation(&s.attenuation);
                file.cutoff = Some(Real(s.cutoff_deg));
                file.exponent = Some(Real(s.exponent));
                file.inner_cutoff = s.inner_cutoff_deg.map(Real);
                file.range = s.range.map(Real);
            }
            Light::Rect(r) => {
                file.kind = Named(LightKind::Rect);
                file.color = Some(triple(r.color));
                file.position = Some(triple(r.position));
                file.u = Some(triple(r.u));
                file.v = Some(triple(r.v));
                file.two_sided = r.two_sided.then_some(true);
                file.shadow_samples = (r.shadow_samples != DEFAULT_SHADOW_SAMPLES).then_some(r.shadow_samples);
            }
            Light::Disk(d) => {
                file.kind = Named(LightKind::Disk);
                file.color = Some(triple(d.color));
                file.position = Some(triple(d.position));
                file.direction = Some(triple(d.direction));
                file.radius = Some(Real(d.radius));
                file.two_sided = d.two_sided.then_some(true);
                file.shadow_samples = (d.shadow_samples != DEFAULT_SHADOW_SAMPLES).then_some(d.shadow_samples);
            }
        }
        file
    }
}

// --- materials

/// A material table: a preset (optional) and fields that override it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct MaterialFile {
    #[serde(deserialize_with = "preset", skip_serializing_if = "Option::is_none")]
    preset: Option<String>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    emission: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    ambient: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    diffuse: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    specular: Option<Triple>,
    #[serde(deserialize_with = "shininess", skip_serializing_if = "Option::is_none")]
    shininess: Option<Real>,
    #[serde(deserialize_with = "opacity", skip_serializing_if = "Option::is_none")]
    opacity: Option<Real>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    model: Option<Named<Brdf>>,
    // The model parameters ([`ModelKeys`], docs/scene-format.md).
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    distribution: Option<Named<Distribution>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    alpha: Option<Reals<2>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    roughness: Option<Reals<2>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    geometry: Option<Named<material::Geometry>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    ior: Option<Reals<3>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    extinction: Option<Reals<3>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    conductor: Option<String>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    form: Option<Named<WardForm>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    sigma: Option<Real>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    cool: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    warm: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    beta: Option<Real>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    bands: Option<u32>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    thresholds: Option<Vec<Real>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    rim: Option<Real>,
    // The metallic-roughness form (glTF's; `Material::metallic_roughness`).
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    base_color: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    metallic: Option<Real>,
    // Texture maps (image files relative to the scene file) and how they
    // are read ([`MaterialFile::maps`]).
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_diffuse: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_ambient: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_specular: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_emission: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_shininess: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_opacity: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_normal: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_bump: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_metallic_roughness: Option<String>,
    #[serde(deserialize_with = "texture_path", skip_serializing_if = "Option::is_none")]
    map_occlusion: Option<String>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    texture_filter: Option<Named<Filter>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    texture_wrap: Option<Wraps>,
    #[serde(deserialize_with = "anisotropy", skip_serializing_if = "Option::is_none")]
    anisotropy: Option<u32>,
}

impl Section for MaterialFile {
    const WHAT: &'static str = "a material table";
}

impl MaterialFile {
    /// The preset (the base whatever its place in the table), each given
    /// field overriding it.
    /// Errors name the key (`roughness`), relative to the table.
    fn material(&self) -> Result<Material> {
        if self.base_color.is_some() || self.metallic.is_some() {
            return self.metallic_roughness();
        }
        let base = self.preset.as_deref().and_then(Material::preset).unwrap_or_default();
        let brdf = self.model.map(|n| n.0).or(base.brdf);
        let keys = ModelKeys {
            distribution: self.distribution.map(|n| n.0),
            alpha: self.alpha.map(|a| a.0),
            roughness: self.roughness.map(|r| r.0),
            geometry: self.geometry.map(|n| n.0),
            ior: self.ior.map(|r| Vec3::from_array(r.0)),
            extinction: self.extinction.map(|r| Vec3::from_array(r.0)),
            conductor: self.conductor.clone(),
            form: self.form.map(|n| n.0),
            sigma: self.sigma.map(|x| x.0),
            cool: self.cool.map(vec3),
            warm: self.warm.map(vec3),
            beta: self.beta.map(|x| x.0),
            bands: self.bands,
            thresholds: self.thresholds.as_ref().map(|t| t.iter().map(|x| x.0).collect()),
            rim: self.rim.map(|x| x.0),
        };
        Ok(Material {
            emission: self.emission.map_or(base.emission, vec3),
            ambient: self.ambient.map_or(base.ambient, vec3),
            diffuse: self.diffuse.map_or(base.diffuse, vec3),
            specular: self.specular.map_or(base.specular, vec3),
            shininess: self.shininess.map_or(base.shininess, |x| x.0),
            opacity: self.opacity.map_or(base.opacity, |x| x.0),
            brdf,
            params: keys.apply(base.params, brdf, self.specular.is_some())?,
            maps: MaterialMaps::NONE,
        })
    }
}

impl MaterialFile {
    /// The metallic-roughness form: `base_color` (default [1, 1, 1]),
    /// `metallic` (default 1) and `roughness` (one number, default 1), glTF's
    /// defaults, as [`Material::metallic_roughness`]; `emission` and
    /// `opacity` may be given besides, every key that the form sets itself is
    /// refused.
    fn metallic_roughness(&self) -> Result<Material> {
        let set_by_the_form = [
            ("preset", self.preset.is_some()),
            ("ambient", self.ambient.is_some()),
            ("diffuse", self.diffuse.is_some()),
            ("specular", self.specular.is_some()),
            ("shininess", self.shininess.is_some()),
            ("model", self.model.is_some_and(|m| m.0 != Brdf::CookTorrance)),
            ("distribution", self.distribution.is_some()),
            ("alpha", self.alpha.is_some()),
            ("geometry", self.geometry.is_some()),
            ("ior", self.ior.is_some()),
            ("extinction", self.extinction.is_some()),
            ("conductor", self.conductor.is_some()),
            ("form", self.form.is_some()),
            ("sigma", self.sigma.is_some()),
            ("cool", self.cool.is_some()),
            ("warm", self.warm.is_some()),
            ("beta", self.beta.is_some()),
            ("bands", self.bands.is_some()),
            ("thresholds", self.thresholds.is_some()),
            ("rim", self.rim.is_some()),
        ];
        if let Some((key, _)) = set_by_the_form.iter().find(|(_, given)| *given) {
            return Err(Error::field(
                *key,
                "not allowed with base_color/metallic (the metallic-roughness form sets the cook-torrance material itself)",
            ));
        }
        let roughness = match self.roughness.map(|r| r.0) {
            None => 1.0,
            Some([r, ry]) if r == ry => r,
            Some(_) => {
                return Err(Error::field("roughness", "the metallic-roughness form takes one number (isotropic)"))
            }
        };
        let base_color = self.base_color.map_or(Vec3::ONE, vec3);
        let mut m = Material::metallic_roughness(base_color, self.metallic.map_or(1.0, |x| x.0), roughness)?;
        m.emission = self.emission.map_or(m.emission, vec3);
        m.opacity = self.opacity.map_or(m.opacity, |x| x.0);
        Ok(m)
    }

    /// The map file given for `slot`.
    fn map_file(&self, slot: MapSlot) -> Option<&String> {
        match slot {
            MapSlot::Diffuse => self.map_diffuse.as_ref(),
            MapSlot::Ambient => self.map_ambient.as_ref(),
            MapSlot::Specular => self.map_specular.as_ref(),
            MapSlot::Emission => self.map_emission.as_ref(),
            MapSlot::Shininess => self.map_shininess.as_ref(),
            MapSlot::Opacity => self.map_opacity.as_ref(),
            MapSlot::Normal => self.map_normal.as_ref(),
            MapSlot::Bump => self.map_bump.as_ref(),
            MapSlot::MetallicRoughness => self.map_metallic_roughness.as_ref(),
            MapSlot::Occlusion => self.map_occlusion.as_ref(),
        }
    }

    /// Read the table's texture maps (relative to `base_dir`) into
    /// `textures`: the material's slots. Errors name the key
    /// (`map_diffuse`) and the image file.
    fn maps(&self, base_dir: &Path, textures: &mut TextureTable) -> Result<MaterialMaps> {
        let default = Sampler::default();
        let [wrap_s, wrap_t] = self.texture_wrap.map_or([default.wrap_s, default.wrap_t], |w| w.0);
        let sampler = Sampler {
            filter: self.texture_filter.map_or(default.filter, |f| f.0),
            wrap_s,
            wrap_t,
            anisotropy: self.anisotropy.unwrap_or(default.anisotropy),
        };
        let mut maps = MaterialMaps::NONE;
        for slot in MapSlot::ALL {
            let Some(file) = self.map_file(slot) else { continue };
            let path = base_dir.join(file);
            let id = textures
                .load(&path, slot.color_space(), sampler, UvTransform::default())
                .map_err(|err| Error::field(slot.key(), err.to_string()))?;
            maps.set(slot, Some(id));
        }
        Ok(maps)
    }
}

impl From<&Material> for MaterialFile {
    /// Every field (`model` only when the material names one).
    fn from(m: &Material) -> Self {
        if let Some(mr) = m.params.metal_rough {
            // The metallic-roughness form, which reads back to the same material.
            return MaterialFile {
                base_color: Some(triple(mr.base_color)),
                metallic: Some(Real(mr.metallic)),
                roughness: Some(Reals([mr.roughness; 2])),
                emission: Some(triple(m.emission)),
                opacity: Some(Real(m.opacity)),
                ..MaterialFile::default()
            };
        }
        MaterialFile {
            preset: None,
            emission: Some(triple(m.emission)),
            ambient: Some(triple(m.ambient)),
            diffuse: Some(triple(m.diffuse)),
            // With an `ior` the Fresnel term scales the lobe and `specular` is refused.
            specular: matches!(m.params.fresnel, Fresnel::Schlick).then_some(triple(m.specular)),
            shininess: Some(Real(m.shininess)),
            opacity: Some(Real(m.opacity)),
            model: m.brdf.map(Named),
            ..MaterialFile::params_of(m)
        }
    }
}

impl MaterialFile {
    /// The model parameters of `m` that differ from the defaults (the
    /// specular colour is Schlick's F0, so a material with an `ior` is
    /// written without `specular`).
    fn params_of(m: &Material) -> MaterialFile {
        let (q, d) = (&m.params, material::BrdfParams::DEFAULT);
        let differs = |same: bool| !same;
        let (ior, extinction) = match q.fresnel {
            Fresnel::Schlick => (None, None),
            Fresnel::Exact { ior, extinction } => {
                (Some(Reals(ior.to_array())), (extinction != Vec3::ZERO).then_some(Reals(extinction.to_array())))
            }
        };
        let count = q.toon_count as usize;
        MaterialFile {
            distribution: differs(q.distribution == d.distribution).then_some(Named(q.distribution)),
            alpha: if m.brdf == Some(Brdf::Gooch) {
                differs(q.gooch_alpha == d.gooch_alpha).then_some(Reals([q.gooch_alpha; 2]))
            } else {
                differs(q.alpha == d.alpha).then_some(Reals(q.alpha))
            },
            geometry: differs(q.geometry == d.geometry).then_some(Named(q.geometry)),
            ior,
            extinction,
            form: differs(q.ward == d.ward).then_some(Named(q.ward)),
            sigma: differs(q.sigma == d.sigma).then_some(Real(q.sigma)),
            cool: differs(q.cool == d.cool).then_some(triple(q.cool)),
            warm: differs(q.warm == d.warm).then_some(triple(q.warm)),
            beta: differs(q.gooch_beta == d.gooch_beta).then_some(Real(q.gooch_beta)),
            thresholds: differs(q.toon_thresholds == d.toon_thresholds && q.toon_count == d.toon_count)
                .then(|| q.toon_thresholds[..count].iter().map(|&t| Real(t)).collect()),
            rim: differs(q.rim == d.rim).then_some(Real(q.rim)),
            ..MaterialFile::default()
        }
    }
}

/// The `[materials]` table: names of the file's choosing, each a material
/// table, in file order. A name given twice (JSON allows it) is refused.
#[derive(Debug, Clone, Default, PartialEq)]
struct Materials(Vec<(String, MaterialFile)>);

impl Materials {
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// Refuses a value at its place (the line and path are the value's).
struct Refuse(&'static str);

impl<'de> DeserializeSeed<'de> for Refuse {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, _: D) -> std::result::Result<(), D::Error> {
        Err(de::Error::custom(self.0))
    }
}

impl<'de> Deserialize<'de> for Materials {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct Names;
        impl<'de> Visitor<'de> for Names {
            type Value = Materials;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of named materials")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Materials, A::Error> {
                let mut out: Vec<(String, MaterialFile)> = Vec::new();
                while let Some(name) = map.next_key::<String>()? {
                    if out.iter().any(|(n, _)| *n == name) {
                        map.next_value_seed(Refuse("given twice"))?;
                    }
                    let Entry(material) = map.next_value::<Entry<MaterialFile>>()?;
                    out.push((name, material));
                }
                Ok(Materials(out))
            }
        }
        deserializer.deserialize_map(Names)
    }
}

impl Serialize for Materials {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, material) in &self.0 {
            map.serialize_entry(name, material)?;
        }
        map.end()
    }
}

/// An object's `material`: a name (of `[materials]` or a preset) or an
/// inline material table.
#[derive(Debug, Clone, PartialEq)]
enum MaterialRef {
    Named(String),
    Inline(Box<MaterialFile>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct Either;
        impl<'de> Visitor<'de> for Either {
            type Value = MaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a material name (a string) or a material table")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<MaterialRef, E> {
                Ok(MaterialRef::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<MaterialRef, A::Error> {
                MaterialFile::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|m| MaterialRef::Inline(Box::new(m)))
            }
        }
        deserializer.deserialize_any(Either)
    }
}

impl Serialize for MaterialRef {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            MaterialRef::Named(name) => serializer.serialize_str(name),
            MaterialRef::Inline(material) => material.serialize(serializer),
        }
    }
}

// --- objects

/// `scale`: a number (uniform) or three factors; none 0, and a transform
/// the core accepts ([`validate_transform`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scale(Vec3);

impl Scale {
    fn check<E: de::Error>(factors: Vec3) -> std::result::Result<Scale, E> {
        if let Some(axis) = factors.to_array().iter().position(|&s| s == 0.0) {
            let part = if factors == Vec3::ZERO { String::new() } else { format!("[{axis}]") };
            return Err(E::custom(with_suffix(&part, "a scale factor must not be 0")));
        }
        // The core's rule for a transform, here where the line is known: the
        // factors' product is the determinant, which must be a normal f32.
        if validate_transform(&Mat4::from_scale(factors)).is_err() {
            let product = factors.as_dvec3().element_product();
            return Err(E::custom(format!(
                "the factors multiply to {product:.2e}, which makes a transform that is not finite and invertible in 32-bit floats"
            )));
        }
        Ok(Scale(factors))
    }
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct Factors;
        impl<'de> Visitor<'de> for Factors {
            type Value = Scale;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an array of 3 numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Scale, E> {
                Scale::check(Vec3::splat(Real::new(v)?.0))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Scale, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Scale, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<Scale, A::Error> {
                let factors = Triple::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
                Scale::check(vec3(factors))
            }
        }
        deserializer.deserialize_any(Factors)
    }
}

impl Serialize for Scale {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        if self.0.x == self.0.y && self.0.y == self.0.z {
            Real(self.0.x).serialize(serializer)
        } else {
            triple(self.0).serialize(serializer)
        }
    }
}

/// `matrix`: 16 numbers, row-major, of an invertible affine transform.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Matrix(Mat4);

impl<'de> Deserialize<'de> for Matrix {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let rows = <[Real; 16]>::deserialize(deserializer)?.map(|x| x.0);
        // `from_cols_array` reads column-major: the rows given become columns.
        let m = Mat4::from_cols_array(&rows).transpose();
        let last = m.row(3);
        if last != glam::Vec4::W {
            return Err(de::Error::custom(format!(
                "must be affine: the last row must be 0, 0, 0, 1, found {}, {}, {}, {}",
                last.x, last.y, last.z, last.w
            )));
        }
        let linear = Mat3::from_mat4(m);
        let scale = linear.x_axis.length() * linear.y_axis.length() * linear.z_axis.length();
        let det = linear.determinant();
        if !(det.is_finite() && det.abs() > 1e-6 * scale) || validate_transform(&m).is_err() {
            return Err(de::Error::custom("is not invertible (its upper-left 3x3 part is singular)"));
        }
        Ok(Matrix(m))
    }
}

impl Serialize for Matrix {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.transpose().to_cols_array().map(Real).serialize(serializer)
    }
}

/// A built-in shape parameter's value, within the widest range any shape
/// gives it ([`ShapeParameter::widest_range`]); the shape's own range is
/// checked once the shape is known.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Parameter(ParameterValue);

fn shape_parameter<'de, D: Deserializer<'de>>(
    deserializer: D,
    parameter: ShapeParameter,
) -> std::result::Result<Option<Parameter>, D::Error> {
    let (range, value) = match parameter.widest_range() {
        Some(range @ ParameterRange::Count { .. }) => (range, ParameterValue::Count(u32::deserialize(deserializer)?)),
        range => (range.unwrap_or(ParameterRange::Length), ParameterValue::Length(Real::deserialize(deserializer)?.0)),
    };
    check_parameter(range, value).map_err(de::Error::custom)?;
    Ok(Some(Parameter(value)))
}

impl Serialize for Parameter {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self.0 {
            ParameterValue::Length(v) => Real(v).serialize(serializer),
            ParameterValue::Count(n) => serializer.serialize_u32(n),
        }
    }
}

/// `deserialize_with` functions for the shape parameters, by name.
macro_rules! shape_parameters {
    ($($name:ident => $parameter:ident),+ $(,)?) => {$(
        pub(super) fn $name<'de, D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Option<Parameter>, D::Error> {
            shape_parameter(deserializer, ShapeParameter::$parameter)
        }
    )+};
}

/// The functions live in a module of their own: their names are the keys.
mod parameter {
    use super::*;
    shape_parameters! {
        radius => Radius,
        segments => Segments,
        rings => Rings,
        subdivisions => Subdivisions,
        size => Size,
        major_radius => MajorRadius,
        minor_radius => MinorRadius,
        major_segments => MajorSegments,
        minor_segments => MinorSegments,
        height => Height,
    }
}

/// One `[[objects]]` table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ObjectFile {
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(deserialize_with = "mesh_path", skip_serializing_if = "Option::is_none")]
    mesh: Option<String>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    shape: Option<Named<ShapeKind>>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    material: Option<MaterialRef>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    translate: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    rotate: Option<Triple>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    scale: Option<Scale>,
    #[serde(deserialize_with = "given", skip_serializing_if = "Option::is_none")]
    matrix: Option<Matrix>,
    /// The world-space tangent of anisotropic models ([`Object::tangent`]).
    #[serde(deserialize_with = "tangent", skip_serializing_if = "Option::is_none")]
    tangent: Option<Triple>,
    // The built-in shapes' parameters ([`crate::mesh::builtin`]).
    #[serde(deserialize_with = "parameter::radius", skip_serializing_if = "Option::is_none")]
    radius: Option<Parameter>,
    #[serde(deserialize_with = "parameter::segments", skip_serializing_if = "Option::is_none")]
    segments: Option<Parameter>,
    #[serde(deserialize_with = "parameter::rings", skip_serializing_if = "Option::is_none")]
    rings: Option<Parameter>,
    #[serde(deserialize_with = "parameter::subdivisions", skip_serializing_if = "Option::is_none")]
    subdivisions: Option<Parameter>,
    #[serde(deserialize_with = "parameter::size", skip_serializing_if = "Option::is_none")]
    size: Option<Parameter>,
    #[serde(deserialize_with = "parameter::major_radius", skip_serializing_if = "Option::is_none")]
    major_radius: Option<Parameter>,
    #[serde(deserialize_with = "parameter::minor_radius", skip_serializing_if = "Option::is_none")]
    minor_radius: Option<Parameter>,
    #[serde(deserialize_with = "parameter::major_segments", skip_serializing_if = "Option::is_none")]
    major_segments: Option<Parameter>,
    #[serde(deserialize_with = "parameter::minor_segments", skip_serializing_if = "Option::is_none")]
    minor_segments: Option<Parameter>,
    #[serde(deserialize_with = "parameter::height", skip_serializing_if = "Option::is_none")]
    height: Option<Parameter>,
}

impl Section for ObjectFile {
    const WHAT: &'static str = "an object table";
}

impl ObjectFile {
    /// Every shape parameter's slot (a test checks that each parameter of
    /// the registry has one).
    fn parameters(&mut self) -> [(ShapeParameter, &mut Option<Parameter>); 10] {
        use ShapeParameter::*;
        [
            (Radius, &mut self.radius),
            (Segments, &mut self.segments),
            (Rings, &mut self.rings),
            (Subdivisions, &mut self.subdivisions),
            (Size, &mut self.size),
            (MajorRadius, &mut self.major_radius),
            (MinorRadius, &mut self.minor_radius),
            (MajorSegments, &mut self.major_segments),
            (MinorSegments, &mut self.minor_segments),
            (Height, &mut self.height),
        ]
    }

    /// The shape parameters given, with their values.
    fn parameters_given(&mut self) -> Vec<(ShapeParameter, ParameterValue)> {
        self.parameters().into_iter().filter_map(|(p, v)| v.map(|v| (p, v.0))).collect()
    }
}

// ---------------------------------------------------------------------------
// From the file to the scene: the rules that relate fields, materials, meshes.

/// `Err` with an error at the later of two fields when a table of some kind
/// has a field its kind does not: `kind_key` is the field that says the kind
/// (`type`, `shape`), `field` the one it refuses, `table` their table.
fn at_the_later(source: &Source<'_>, table: &[Step<'_>], kind_key: &str, field: &str, message: &str) -> Error {
    let at = |key: &str| {
        let mut steps: Vec<Step<'_>> = table.to_vec();
        steps.push(Step::Key(key));
        source.line_of(&steps).map(|line| (line, steps_text(&steps)))
    };
    match (at(field), at(kind_key)) {
        (Some((line, path)), Some((kind_line, _))) if line >= kind_line => source.error(Some(line), &path, message),
        (_, Some((kind_line, kind_path))) => source.error(Some(kind_line), &kind_path, &given_above(message, field)),
        (Some((line, path)), None) => source.error(Some(line), &path, message),
        (None, None) => source.error(None, &join(&steps_text(table), field), message),
    }
}

/// The message for a field reported at the kind given after it: "..., given
/// above (...)".
fn given_above(message: &str, field: &str) -> String {
    match message.split_once(" (") {
        Some((head, tail)) if head.contains(&format!("`{field}`")) => format!("{head}, given above ({tail}"),
        _ => format!("{field} (given above) {message}"),
    }
}

fn build(file: SceneFile, source: &Source<'_>, base_dir: &Path, budget: &MemoryBudget) -> Result<Scene> {
    let field_error =
        |field: String, message: String| Error::Field { path: Some(source.file.to_path_buf()), field, message };
    let in_file = |prefix: String| move |e: Error| e.under(&prefix).in_file(source.file);

    let image = file.image.settings();
    let shading = file.shading.settings();
    let camera = file.camera.camera();
    // The core's rules, so that no value reaches the renderer's own checks
    // without the file. Each value was held to its own rule where its line
    // is known; these catch what only a combination breaks.
    image.validate().map_err(in_file("image".into()))?;
    camera.validate().map_err(in_file("camera".into()))?;

    let mut lights = Vec::with_capacity(file.lights.len());
    for (i, light_file) in file.lights.iter().enumerate() {
        let kind = light_file.kind.0;
        for key in keys_given(light_file) {
            if !kind.fields().contains(&key.as_str()) {
                let article = if kind == LightKind::Ambient { "an" } else { "a" };
                let message = format!(
                    "{article} {} light has no `{key}` (its fields: {})",
                    kind.name(),
                    kind.fields().join(", ")
                );
                return Err(at_the_later(source, &[Step::Key("lights"), Step::Index(i)], "type", &key, &message));
            }
        }
        let given = keys_given(light_file);
        if let Some(missing) = kind.required().iter().find(|key| !given.iter().any(|g| g == *key)) {
            let steps = [Step::Key("lights"), Step::Index(i)];
            let message = format!("a {} light needs `{missing}`", kind.name());
            return Err(source.error(
                source.line_of(&[Step::Key("lights"), Step::Index(i), Step::Key("type")]),
                &steps_text(&steps),
                &message,
            ));
        }
        let light = light_file.light(file.shading.shadows.unwrap_or(false));
        // What only a combination breaks (a rect's parallel edges): at the
        // field's line.
        light.validate().map_err(|err| match err {
            Error::Field { field, message, .. } => {
                let steps = [Step::Key("lights"), Step::Index(i), Step::Key(&field)];
                source.error(source.line_of(&steps), &steps_text(&steps), &message)
            }
            other => in_file(index("lights", i))(other),
        })?;
        lights.push(light);
    }
    let mut textures = TextureTable::default();
    let materials: Vec<(String, Material)> = file
        .materials
        .0
        .iter()
        .map(|(name, m)| {
            let mut material = m.material().map_err(in_file(join("materials", name)))?;
            // A map's error names its key: at the key's line.
            material.maps = m.maps(base_dir, &mut textures).map_err(|err| match err {
                Error::Field { field, message, .. } => {
                    let steps = [Step::Key("materials"), Step::Key(name), Step::Key(&field)];
                    source.error(source.line_of(&steps), &steps_text(&steps), &message)
                }
                other => in_file(join("materials", name))(other),
            })?;
            Ok((name.clone(), material))
        })
        .collect::<Result<_>>()?;
    for (name, material) in &materials {
        material.validate().map_err(in_file(join("materials", name)))?;
    }

    // Check every object before loading any mesh: a typo in the last object
    // should not cost the time of loading the first.
    let mut plans = Vec::with_capacity(file.objects.len());
    for (i, mut object) in file.objects.into_iter().enumerate() {
        let path = index("objects", i);
        if let Some(kind) = object.shape.map(|n| n.0) {
            check_shape_parameters(source, i, kind, &mut object)?;
        }
        let mut plan = plan_object(&mut object, &materials).map_err(|(field, message)| {
            let field = if field.is_empty() { path.clone() } else { join(&path, field) };
            field_error(field, message)
        })?;
        if let (Some(MaterialRef::Inline(inline)), Some(material)) = (&object.material, &mut plan.material) {
            material.maps = inline.maps(base_dir, &mut textures).map_err(in_file(join(&path, "material")))?;
        }
        if let Some(material) = &plan.material {
            material.validate().map_err(in_file(join(&path, "material")))?;
        }
        if let Err(Error::Field { message, .. }) = validate_transform(&plan.world_from_object) {
            let given = if object.matrix.is_some() { "matrix" } else { "translate, rotate and scale" };
            let field = if object.matrix.is_some() { "matrix" } else { "scale" };
            return Err(field_error(join(&path, field), format!("{given} make a transform that {message}")));
        }
        plans.push(plan);
    }

    // Shapes that would not fit in memory are refused before any is built.
    let mut shapes: Vec<(&Shape, usize)> = Vec::new();
    for (i, plan) in plans.iter().enumerate() {
        if let Geometry::Shape(spec) = &plan.geometry {
            if !shapes.iter().any(|(s, _)| *s == spec) {
                shapes.push((spec, i));
            }
        }
    }
    let triangles = shapes.iter().map(|(s, _)| s.triangle_bound()).sum();
    if let Some(&(largest, i)) = shapes.iter().max_by_key(|(s, _)| s.triangle_bound()) {
        let object = format!("{} {:?}", index("objects", i), plans[i].name);
        crate::budget::check_shapes(source.file, triangles, (&object, largest.triangle_bound()), budget)?;
    }

    let mut files: HashMap<PathBuf, Arc<Mesh>> = HashMap::new();
    let mut built_shapes: Vec<(Shape, Arc<Mesh>)> = Vec::new();
    let mut objects = Vec::with_capacity(plans.len());
    for (i, plan) in plans.into_iter().enumerate() {
        let mesh = match &plan.geometry {
            Geometry::File(relative) => {
                let file = base_dir.join(relative);
                if !file.is_file() {
                    let why = if file.exists() { "is not a file" } else { "not found" };
                    return Err(field_error(join(&index("objects", i), "mesh"), format!("{}: {why}", file.display())));
                }
                let key = file.canonicalize().unwrap_or_else(|_| file.clone());
                match files.get(&key) {
                    Some(mesh) => Arc::clone(mesh),
                    None => {
                        let mesh = Arc::new(mesh::load(&file)?);
                        files.insert(key, Arc::clone(&mesh));
                        mesh
                    }
                }
            }
            Geometry::Shape(spec) => match built_shapes.iter().find(|(s, _)| s == spec) {
                Some((_, mesh)) => Arc::clone(mesh),
                None => {
                    let mesh = Arc::new(spec.build());
                    built_shapes.push((*spec, Arc::clone(&mesh)));
                    mesh
                }
            },
        };
        let materials = match plan.material {
            Some(material) => vec![material; mesh.materials.len().max(1)],
            None if !mesh.materials.is_empty() => {
                mesh.materials.iter().map(|m| textures.resolve(m)).collect::<Result<Vec<_>>>()?
            }
            None => vec![Material::default()],
        };
        let source = match plan.geometry {
            // Absolute, so that the scene can be written anywhere later.
            Geometry::File(relative) => {
                let file = base_dir.join(relative);
                MeshSource::File(std::path::absolute(&file).unwrap_or(file))
            }
            Geometry::Shape(spec) => MeshSource::Shape(spec),
        };
        objects.push(Object {
            name: plan.name,
            mesh,
            materials,
            world_from_object: plan.world_from_object,
            source,
            tangent: plan.tangent,
        });
    }

    Ok(Scene { image, shading, camera, lights, objects, textures })
}

/// The keys a table gives: those its file type writes back (every `None` is
/// skipped).
fn keys_given<T: Serialize>(table: &T) -> Vec<String> {
    match serde_json::to_value(table) {
        Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// Every shape parameter the object gives belongs to its shape and is in
/// the shape's range; refused at the later of the parameter and `shape`.
fn check_shape_parameters(source: &Source<'_>, i: usize, kind: ShapeKind, object: &mut ObjectFile) -> Result<()> {
    let table = [Step::Key("objects"), Step::Index(i)];
    for (parameter, value) in object.parameters_given() {
        let message = match kind.range(parameter) {
            None => {
                let own: Vec<&str> = kind.parameters().iter().map(|(p, _, _)| p.name()).collect();
                format!(
                    "shape {:?} has no parameter `{}` (its parameters: {})",
                    kind.name(),
                    parameter.name(),
                    own.join(", ")
                )
            }
            Some(range) => match (check_parameter(range, value), range, value) {
                (Ok(()), _, _) => continue,
                (Err(_), ParameterRange::Count { low, high }, ParameterValue::Count(n)) => {
                    format!("must be in {low}..={high} for a {}, found {n}", kind.name())
                }
                (Err(message), _, _) => format!("{message} (for a {})", kind.name()),
            },
        };
        return Err(at_the_later(source, &table, "shape", parameter.name(), &message));
    }
    Ok(())
}

/// A field-relative path (`""` for the table itself) and a message.
type FieldProblem = (&'static str, String);

enum Geometry {
    File(String),
    Shape(Shape),
}

/// An object whose fields passed the cross-field rules, ready to be built.
struct ObjectPlan {
    name: String,
    geometry: Geometry,
    /// The material that overrides the mesh's own, if any.
    material: Option<Material>,
    world_from_object: Mat4,
    tangent: Option<Vec3>,
}

fn plan_object(
    object: &mut ObjectFile,
    materials: &[(String, Material)],
) -> std::result::Result<ObjectPlan, FieldProblem> {
    let given = object.parameters_given();
    let geometry = match (&object.mesh, object.shape.map(|n| n.0)) {
        (Some(_), Some(_)) => {
            return Err(("shape", "give either `mesh` (a file) or `shape` (a built-in shape), not both".to_string()))
        }
        (None, None) => return Err(("", "needs `mesh` (a file) or `shape` (a built-in shape)".to_string())),
        (Some(file), None) => {
            if let Some((parameter, _)) = given.first() {
                return Err((
                    parameter.name(),
                    "is a parameter of built-in shapes; this object loads `mesh`".to_string(),
                ));
            }
            Geometry::File(file.clone())
        }
        (None, Some(kind)) => {
            let spec = Shape::new(kind, &given);
            match spec.validate() {
                Ok(()) => {}
                Err(Error::Field { field, message, .. }) => {
                    let parameter = ShapeParameter::from_name(&field).map_or("shape", |p| p.name());
                    return Err((parameter, message));
                }
                Err(_) => {
                    let triangles = spec.triangle_bound();
                    let field = given.first().map_or("shape", |(p, _)| p.name());
                    return Err((
                        field,
                        format!(
                            "a {} with these parameters has up to {triangles} triangles, more than the limit of {MAX_SHAPE_TRIANGLES}",
                            kind.name()
                        ),
                    ));
                }
            }
            Geometry::Shape(spec)
        }
    };

    let world_from_object = match object.matrix {
        Some(Matrix(matrix)) => {
            let given: Vec<&str> = [
                ("translate", object.translate.is_some()),
                ("rotate", object.rotate.is_some()),
                ("scale", object.scale.is_some()),
            ]
            .into_iter()
            .filter_map(|(name, given)| given.then_some(name))
            .collect();
            if !given.is_empty() {
                return Err(("matrix", format!("cannot be combined with {}", given.join(", "))));
            }
            matrix
        }
        None => compose_transform(
            object.translate.map_or(Vec3::ZERO, vec3),
            object.rotate.map_or(Vec3::ZERO, vec3),
            object.scale.map_or(Vec3::ONE, |s| s.0),
        ),
    };

    let material = match &object.material {
        None => None,
        Some(MaterialRef::Inline(material)) => Some(material.material().map_err(|e| match e {
            Error::Field { field, message, .. } => ("material", format!("{field}: {message}")),
            other => ("material", other.to_string()),
        })?),
        Some(MaterialRef::Named(name)) => match materials.iter().find(|(n, _)| n == name) {
            Some((_, material)) => Some(*material),
            None => match Material::preset(name) {
                Some(material) => Some(material),
                None => {
                    let defined: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
                    let defined = if defined.is_empty() { "none".to_string() } else { defined.join(", ") };
                    return Err((
                        "material",
                        format!("{name:?} is neither a [materials] name (defined: {defined}) nor a preset"),
                    ));
                }
            },
        },
    };

    let name = match (&object.name, &object.mesh, object.shape) {
        (Some(name), _, _) => name.clone(),
        (None, Some(file), _) => file.clone(),
        (None, None, Some(kind)) => kind.0.name().to_string(),
        (None, None, None) => String::new(),
    };
    Ok(ObjectPlan { name, geometry, material, world_from_object, tangent: object.tangent.map(vec3) })
}

// ---------------------------------------------------------------------------
// From the scene to the file (the writer, [`crate::scene::write`]).

impl SceneFile {
    /// The scene as a scene file: every field explicit, placements as
    /// `matrix`, materials inline. An object's mesh is what it came from
    /// ([`MeshSource`]); a mesh built in code has no name in a file, and a
    /// scene holding one cannot be written.
    pub fn from_scene(scene: &Scene) -> Result<SceneFile> {
        let objects = scene.objects.iter().enumerate().map(|(i, o)| object_file(i, o)).collect::<Result<_>>()?;
        Ok(SceneFile {
            image: ImageFile::from(&scene.image),
            shading: ShadingFile::from(&scene.shading),
            camera: CameraFile::from(&scene.camera),
            lights: scene.lights.iter().map(LightFile::from).collect(),
            materials: Materials::default(),
            objects,
        })
    }
}

fn object_file(i: usize, o: &Object) -> Result<ObjectFile> {
    let field = |name: &str| format!("objects[{i}].{name}");
    let mut file = ObjectFile { name: Some(o.name.clone()), tangent: o.tangent.map(triple), ..ObjectFile::default() };
    match &o.source {
        MeshSource::Code => {
            return Err(Error::field(
                field("mesh"),
                format!("{:?} was built in code: a scene file can only name an OBJ file or a built-in shape", o.name),
            ))
        }
        MeshSource::File(path) => {
            let absolute = path.canonicalize().unwrap_or_else(|_| path.clone());
            file.mesh = Some(absolute.to_string_lossy().into_owned());
        }
        MeshSource::Shape(shape) => {
            file.shape = Some(Named(shape.kind()));
            let values = shape.parameters();
            for (parameter, slot) in file.parameters() {
                *slot = values.iter().find(|(p, _)| *p == parameter).map(|(_, v)| Parameter(*v));
            }
        }
    }
    // The materials the reader gives an object that names none.
    let own: Vec<Material> = match o.mesh.materials.as_slice() {
        [] => vec![Material::default()],
        slots => slots.iter().map(|m| m.material).collect(),
    };
    // The reader gives an object whose `material` is a table that material
    // in every slot of its mesh (at least one).
    let slots = o.mesh.materials.len().max(1);
    match o.materials.as_slice() {
        _ if o.materials == own => {}
        [first, rest @ ..] if o.materials.len() == slots && rest.iter().all(|m| m == first) => {
            file.material = Some(MaterialRef::Inline(Box::new(MaterialFile::from(first))))
        }
        _ => {
            return Err(Error::field(
                field("materials"),
                "are not one material for every slot, nor its OBJ's own: a scene file cannot give them",
            ))
        }
    }
    file.matrix = Some(Matrix(o.world_from_object));
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    fn data_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes")
    }

    fn lines(lines: &[&str]) -> String {
        lines.join("\n")
    }

    fn toml_scene(text: &str) -> Scene {
        parse_toml(text, Path::new("test.toml"), &data_dir()).unwrap_or_else(|e| panic!("{e}"))
    }

    fn json_scene(text: &str) -> Scene {
        parse_json(text, Path::new("test.json"), &data_dir()).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The error's message, checked to be a single line.
    fn toml_error_text(text: &str) -> String {
        let message = match parse_toml(text, Path::new("test.toml"), &data_dir()) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        };
        assert!(!message.contains('\n'), "not one line: {message:?}");
        message
    }

    /// The error names test.toml, the line and `field`.
    fn assert_toml_error(text: &str, line: usize, field: &str) -> String {
        let message = toml_error_text(text);
        assert!(message.starts_with(&format!("test.toml:{line}: ")), "wrong line (wanted {line}): {message}");
        assert!(message.contains(field), "`{field}` missing: {message}");
        message
    }

    /// A field error (no line) on `field` of test.toml.
    fn assert_field_error(text: &str, field: &str) -> String {
        let message = toml_error_text(text);
        assert!(message.starts_with(&format!("test.toml: {field}: ")), "wanted a field error on {field}: {message}");
        message
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// The format's reference example (the bunny swapped for the small test
    /// mesh, which exists).
    const FULL_EXAMPLE: &str = r#"
[image]
width = 800                  # 1..=16384
height = 600                 # 1..=16384
background = [0.0, 0.0, 0.0]
samples = 1                  # supersamples per axis: 1, 2, 4
output = "none"              # "none" | "srgb"
transparent = false          # (glint addition) alpha = coverage, background transparent

[shading]
model = "blinn-phong"        # "blinn-phong" | "phong" | "lambert"
interpolation = "phong"      # "flat" | "gouraud" | "phong"
local_viewer = true
two_sided = false
cull = "back"                # "back" | "front" | "none"

[camera]
projection = "perspective"   # "perspective" | "orthographic"
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 45.0                 # degrees (perspective), in (0, 180)
height = 2.0                 # world units (orthographic), > 0
near = 0.1                   # > 0
far = 100.0                  # > near

[[lights]]
type = "ambient"
color = [0.2, 0.2, 0.2]

[[lights]]
type = "directional"
direction = [-1.0, -1.0, -1.0]    # the way the light travels; normalized on load
ambient = [0.0, 0.0, 0.0]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]

[[lights]]
type = "point"
position = [2.0, 3.0, 2.0]
color = [1.0, 0.9, 0.8]           # shorthand: sets diffuse and specular (explicit diffuse/specular win)
attenuation = [1.0, 0.0, 0.0]     # constant, linear, quadratic: each >= 0, not all 0

[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 30.0                     # degrees, (0, 90]
exponent = 2.0                    # 0..=128
attenuation = [1.0, 0.0, 0.0]

[materials.shiny_red]
preset = "red plastic"            # optional; the fields below override it (Material::preset)
emission = [0.0, 0.0, 0.0]
ambient = [0.2, 0.2, 0.2]
diffuse = [0.8, 0.8, 0.8]
specular = [0.0, 0.0, 0.0]
shininess = 0.0                   # >= 0
opacity = 1.0                     # (glint addition) 0..=1

[[objects]]
mesh = "models/tetrahedron.obj"   # relative to the scene file
material = "shiny_red"            # a [materials] name, else a preset name
translate = [0.0, 0.0, 0.0]
rotate = [0.0, 45.0, 0.0]         # degrees about x, then y, then z
scale = 1.0                       # or [sx, sy, sz]; no component 0
name = "bunny"                    # (glint addition) optional
"#;

    /// The same scene in the JSON form.
    const FULL_EXAMPLE_JSON: &str = r#"{
  "image": { "width": 800, "height": 600, "background": [0.0, 0.0, 0.0], "samples": 1,
             "output": "none", "transparent": false },
  "shading": { "model": "blinn-phong", "interpolation": "phong", "local_viewer": true,
               "two_sided": false, "cull": "back" },
  "camera": { "projection": "perspective", "eye": [0.0, 1.0, 5.0], "target": [0.0, 0.0, 0.0],
              "up": [0.0, 1.0, 0.0], "fov_y": 45.0, "height": 2.0, "near": 0.1, "far": 100.0 },
  "lights": [
    { "type": "ambient", "color": [0.2, 0.2, 0.2] },
    { "type": "directional", "direction": [-1.0, -1.0, -1.0], "ambient": [0.0, 0.0, 0.0],
      "diffuse": [1.0, 1.0, 1.0], "specular": [1.0, 1.0, 1.0] },
    { "type": "point", "position": [2.0, 3.0, 2.0], "color": [1.0, 0.9, 0.8],
      "attenuation": [1.0, 0.0, 0.0] },
    { "type": "spot", "position": [0.0, 4.0, 0.0], "direction": [0.0, -1.0, 0.0],
      "cutoff": 30.0, "exponent": 2.0, "attenuation": [1.0, 0.0, 0.0] }
  ],
  "materials": {
    "shiny_red": { "preset": "red plastic", "emission": [0.0, 0.0, 0.0], "ambient": [0.2, 0.2, 0.2],
                   "diffuse": [0.8, 0.8, 0.8], "specular": [0.0, 0.0, 0.0], "shininess": 0.0,
                   "opacity": 1.0 }
  },
  "objects": [
    { "mesh": "models/tetrahedron.obj", "material": "shiny_red", "translate": [0.0, 0.0, 0.0],
      "rotate": [0.0, 45.0, 0.0], "scale": 1.0, "name": "bunny" }
  ]
}"#;

    #[test]
    fn full_example_parses_to_the_expected_values() {
        let scene = toml_scene(FULL_EXAMPLE);
        assert_eq!((scene.image.width, scene.image.height, scene.image.samples), (800, 600, 1));
        assert_eq!(scene.image.output, OutputEncoding::None);
        assert!(!scene.image.transparent);
        assert_eq!(scene.shading.model, Brdf::BlinnPhong);
        assert_eq!(scene.shading.interpolation, Interpolation::Phong);
        assert!(scene.shading.local_viewer && !scene.shading.two_sided);
        assert_eq!(scene.shading.cull, Cull::Back);
        assert_eq!(scene.camera.projection, Projection::Perspective { fov_y_deg: 45.0 });
        assert_eq!((scene.camera.eye, scene.camera.near, scene.camera.far), (Vec3::new(0.0, 1.0, 5.0), 0.1, 100.0));

        assert_eq!(scene.lights.len(), 4);
        assert_eq!(scene.lights[0], Light::Ambient { color: Vec3::splat(0.2) });
        let Light::Directional(sun) = scene.lights[1] else { panic!("{:?}", scene.lights[1]) };
        // (-1, -1, -1) / sqrt(3).
        assert!(close(sun.direction, Vec3::splat(-0.577_350_3)), "{}", sun.direction);
        let Light::Point(lamp) = scene.lights[2] else { panic!("{:?}", scene.lights[2]) };
        assert_eq!(lamp.position, Vec3::new(2.0, 3.0, 2.0));
        assert_eq!(lamp.color.diffuse, Vec3::new(1.0, 0.9, 0.8));
        assert_eq!(lamp.color.specular, Vec3::new(1.0, 0.9, 0.8));
        assert_eq!(lamp.color.ambient, Vec3::ZERO);
        assert_eq!(lamp.attenuation, Attenuation { constant: 1.0, linear: 0.0, quadratic: 0.0 });
        let Light::Spot(spot) = scene.lights[3] else { panic!("{:?}", scene.lights[3]) };
        assert_eq!((spot.cutoff_deg, spot.exponent, spot.direction), (30.0, 2.0, Vec3::NEG_Y));

        assert_eq!(scene.objects.len(), 1);
        let bunny = &scene.objects[0];
        assert_eq!(bunny.name, "bunny");
        // Every field of the preset is overridden: the material is OpenGL's default.
        let expected = Material { shininess: 0.0, ..Material::default() };
        assert!(bunny.materials.iter().all(|m| *m == expected), "{:?}", bunny.materials);
        // A rotation of 45 degrees about y takes +x to (cos 45, 0, -sin 45) = (1, 0, -1) / sqrt(2).
        let p = bunny.world_from_object.transform_point3(Vec3::X);
        assert!(close(p, Vec3::new(1.0, 0.0, -1.0) / 2f32.sqrt()), "{p}");
    }

    #[test]
    fn image_outline_reads_with_defaults_and_its_rules() {
        let scene = toml_scene("[image]\noutline = { width = 3, color = [1.0, 0.5, 0.0] }\n");
        assert_eq!(scene.image.outline, Some(Outline { width: 3, color: Vec3::new(1.0, 0.5, 0.0) }));
        let scene = toml_scene("[image]\noutline = {}\n");
        assert_eq!(scene.image.outline, Some(Outline { width: 1, color: Vec3::ZERO }));
        assert_eq!(toml_scene("[image]\nwidth = 8\n").image.outline, None);
        let scene = toml_scene("[image.outline]\nwidth = 2\n");
        assert_eq!(scene.image.outline, Some(Outline { width: 2, color: Vec3::ZERO }));
        // Written back, it reads the same.
        let written = crate::scene::to_toml(&toml_scene("[image]\noutline = { width = 3, color = [1, 0.5, 0] }\n"));
        assert_eq!(
            toml_scene(&written.unwrap()).image.outline,
            Some(Outline { width: 3, color: Vec3::new(1.0, 0.5, 0.0) })
        );

        let cases: &[(&str, &str, &str)] = &[
            ("outline = { width = 0 }", "image.outline.width", "must be in 1..=32 pixels, got 0"),
            ("outline = { width = -2 }", "image.outline.width", "must be in 1..=32 pixels, got -2"),
            ("outline = { width = 33 }", "image.outline.width", "got 33"),
            ("outline = { width = 1.5 }", "image.outline.width", ""),
            ("outline = { color = [0, -1, 0] }", "image.outline.color", "must be finite and >= 0"),
            ("outline = { color = [0, 0] }", "image.outline.color", ""),
            ("outline = { colour = [0, 0, 0] }", "image.outline", "colour"),
            ("outline = 1", "image.outline", ""),
        ];
        for (line, field, words) in cases {
            let message = assert_toml_error(&format!("[image]\n{line}\n"), 2, field);
            assert!(message.contains(words), "{message}");
        }
    }

    #[test]
    fn shadows_are_per_light_with_the_shading_table_as_default() {
        let lights = "[[lights]]\ntype = \"directional\"\n[[lights]]\ntype = \"point\"\nshadows = true\n\
                      [[lights]]\ntype = \"spot\"\nshadows = false\n[[lights]]\ntype = \"ambient\"\n";
        let shadows = |scene: &Scene| scene.lights.iter().map(|l| l.shadows()).collect::<Vec<_>>();
        // By default none; `shadows = true` on the point light only.
        assert_eq!(shadows(&toml_scene(lights)), [false, true, false, false]);
        // [shading] shadows = true: every light that does not say (the spot
        // light says false; an ambient light casts none).
        let all = format!("[shading]\nshadows = true\n{lights}");
        assert_eq!(shadows(&toml_scene(&all)), [true, true, false, false]);
        // Written back and read again, the same.
        let written = crate::scene::to_toml(&toml_scene(&all)).unwrap();
        assert_eq!(shadows(&toml_scene(&written)), [true, true, false, false]);
        // An ambient light has no `shadows`; and it is a bool.
        let message = assert_toml_error("[[lights]]\ntype = \"ambient\"\nshadows = true\n", 3, "lights[0].shadows");
        assert!(message.contains("an ambient light has no `shadows`"), "{message}");
        assert_toml_error("[[lights]]\ntype = \"point\"\nshadows = 1\n", 3, "lights[0].shadows");
        assert_toml_error("[shading]\nshadows = \"yes\"\n", 2, "shading.shadows");
    }

    #[test]
    fn rect_and_disk_lights_read_write_and_refuse_at_their_lines() {
        let text = lines(&[
            "[[lights]]",
            "type = \"rect\"",
            "position = [0.0, 3.0, 0.0]",
            "u = [2.0, 0.0, 0.0]",
            "v = [0.0, 0.0, 1.0]",
            "color = [4.0, 4.0, 4.0]",
            "shadows = true",
            "shadow_samples = 16",
            "[[lights]]",
            "type = \"disk\"",
            "position = [1.0, 2.0, 0.0]",
            "direction = [0.0, -2.0, 0.0]",
            "radius = 0.5",
            "two_sided = true",
        ]);
        let scene = toml_scene(&text);
        let Light::Rect(rect) = scene.lights[0] else { panic!("{:?}", scene.lights[0]) };
        assert_eq!((rect.u, rect.v, rect.color), (Vec3::new(2.0, 0.0, 0.0), Vec3::Z, Vec3::splat(4.0)));
        assert_eq!((rect.shadows, rect.shadow_samples, rect.two_sided), (true, 16, false));
        let Light::Disk(disk) = scene.lights[1] else { panic!("{:?}", scene.lights[1]) };
        assert_eq!((disk.direction, disk.radius, disk.two_sided), (Vec3::NEG_Y, 0.5, true));
        assert_eq!((disk.color, disk.shadow_samples), (Vec3::ONE, crate::light::DEFAULT_SHADOW_SAMPLES));
        let written = crate::scene::to_toml(&scene).unwrap();
        assert_eq!(toml_scene(&written).lights, scene.lights);

        let rect = |extra: &[&str]| {
            let mut l = vec!["[[lights]]", "type = \"rect\"", "u = [1.0, 0.0, 0.0]"];
            l.extend_from_slice(extra);
            lines(&l)
        };
        // Required, and at the table's `type`.
        let message =
            assert_toml_error(&lines(&["[[lights]]", "type = \"rect\"", "u = [1.0, 0.0, 0.0]"]), 2, "lights[0]");
        assert!(message.contains("a rect light needs `v`"), "{message}");
        let message = assert_toml_error("[[lights]]\ntype = \"disk\"\n", 2, "lights[0]");
        assert!(message.contains("a disk light needs `radius`"), "{message}");
        // Each value at its line; parallel edges at `v`'s.
        assert_toml_error(&rect(&["v = [0.0, 0.0, 0.0]"]), 4, "lights[0].v");
        let message = assert_toml_error(&rect(&["v = [-2.0, 0.0, 0.0]"]), 4, "lights[0].v");
        assert!(message.contains("parallel"), "{message}");
        assert_toml_error(&rect(&["v = [0.0, 1.0, 0.0]", "shadow_samples = 0"]), 5, "lights[0].shadow_samples");
        assert_toml_error(&rect(&["v = [0.0, 1.0, 0.0]", "shadow_samples = 5000"]), 5, "lights[0].shadow_samples");
        assert_toml_error("[[lights]]\ntype = \"disk\"\nradius = -1.0\n", 3, "lights[0].radius");
        // OpenGL's colour split belongs to the other lights.
        let message = assert_toml_error(&rect(&["v = [0.0, 1.0, 0.0]", "diffuse = [1.0, 1.0, 1.0]"]), 5, "diffuse");
        assert!(message.contains("a rect light has no `diffuse`"), "{message}");
    }

    #[test]
    fn json_and_toml_give_the_same_scene() {
        let (a, b) = (toml_scene(FULL_EXAMPLE), json_scene(FULL_EXAMPLE_JSON));
        assert_eq!(a.image, b.image);
        assert_eq!(a.shading, b.shading);
        assert_eq!(a.camera, b.camera);
        assert_eq!(a.lights, b.lights);
        assert_eq!(a.objects.len(), b.objects.len());
        for (x, y) in a.objects.iter().zip(&b.objects) {
            assert_eq!((&x.name, &x.materials, x.world_from_object), (&y.name, &y.materials, y.world_from_object));
            assert_eq!(*x.mesh, *y.mesh);
        }
    }

    #[test]
    fn absent_fields_take_the_defaults_and_there_is_no_implicit_ambient() {
        let scene = toml_scene("");
        assert_eq!(scene.image, ImageSettings::default());
        assert_eq!(scene.shading, ShadingSettings::default());
        assert_eq!(scene.camera, Camera::default());
        assert!(scene.lights.is_empty(), "no implicit global ambient: {:?}", scene.lights);
        assert!(scene.objects.is_empty());

        let scene = toml_scene(&lines(&[
            "[[lights]]",
            "type = \"point\"",
            "[[lights]]",
            "type = \"ambient\"",
            "[[lights]]",
            "type = \"spot\"",
            "[[objects]]",
            "shape = \"cube\"",
        ]));
        let Light::Point(point) = scene.lights[0] else { panic!("{:?}", scene.lights[0]) };
        assert_eq!(point.color, LightColor { ambient: Vec3::ZERO, diffuse: Vec3::ONE, specular: Vec3::ONE });
        assert_eq!(point.attenuation, Attenuation { constant: 1.0, linear: 0.0, quadratic: 0.0 });
        assert_eq!(point.position, Vec3::ZERO);
        assert_eq!(scene.lights[1], Light::Ambient { color: Vec3::ZERO });
        let Light::Spot(spot) = scene.lights[2] else { panic!("{:?}", scene.lights[2]) };
        assert_eq!((spot.direction, spot.cutoff_deg, spot.exponent), (Vec3::NEG_Z, 90.0, 0.0));
        let cube = &scene.objects[0];
        assert_eq!(cube.name, "cube");
        assert_eq!(cube.materials, vec![Material::default()]);
        assert_eq!(cube.world_from_object, Mat4::IDENTITY);
    }

    #[test]
    fn colour_shorthand_yields_to_explicit_diffuse_and_specular() {
        let scene = toml_scene(&lines(&[
            "[[lights]]",
            "type = \"directional\"",
            "specular = [1.0, 0.0, 0.0]",
            "color = [0.5, 0.5, 0.5]",
            "ambient = [-0.1, -0.1, -0.1]",
        ]));
        let Light::Directional(light) = scene.lights[0] else { panic!("{:?}", scene.lights[0]) };
        assert_eq!(light.color.diffuse, Vec3::splat(0.5));
        assert_eq!(light.color.specular, Vec3::new(1.0, 0.0, 0.0));
        // OpenGL allows negative intensities (a light that darkens).
        assert_eq!(light.color.ambient, Vec3::splat(-0.1));
        // No direction given: OpenGL's default light travels along -z.
        assert_eq!(light.direction, Vec3::NEG_Z);
    }

    #[test]
    fn a_preset_is_the_base_whatever_its_place_and_fields_override_it() {
        let scene = toml_scene(&lines(&[
            "[materials.shiny_brass]",
            "shininess = 60",
            "preset = \"Brass\"",
            "[[objects]]",
            "shape = \"sphere\"",
            "material = \"shiny_brass\"",
            "[[objects]]",
            "shape = \"sphere\"",
            "material = { preset = \"brass\", opacity = 0.5 }",
            "[[objects]]",
            "shape = \"sphere\"",
            "material = \"brass\"",
        ]));
        // SGI's brass (the reference table), shininess replaced.
        let brass_ambient = Vec3::new(0.329_412, 0.223_529, 0.027_451);
        let first = scene.objects[0].materials[0];
        assert!(close(first.ambient, brass_ambient), "{:?}", first);
        assert!(close(first.diffuse, Vec3::new(0.780_392, 0.568_627, 0.113_725)), "{:?}", first);
        assert_eq!((first.shininess, first.opacity), (60.0, 1.0));
        let second = scene.objects[1].materials[0];
        assert!(close(second.ambient, brass_ambient));
        assert_eq!((second.shininess, second.opacity), (27.8974, 0.5));
        assert_eq!(scene.objects[2].materials[0].shininess, 27.8974);
    }

    #[test]
    fn transforms_scale_then_rotate_x_y_z_then_translate() {
        let scene = toml_scene(&lines(&[
            "[[objects]]",
            "shape = \"cube\"",
            "scale = 2.0",
            "rotate = [90.0, 90.0, 0.0]",
            "translate = [1.0, 2.0, 3.0]",
            "[[objects]]",
            "shape = \"cube\"",
            "scale = [1.0, 2.0, 3.0]",
            "rotate = [0.0, 0.0, 90.0]",
        ]));
        // (0, 1, 0) -S-> (0, 2, 0) -Rx(90)-> (0, 0, 2) -Ry(90)-> (2, 0, 0) -T-> (3, 2, 3).
        // The other order (Ry first) would give (1, 2, 5).
        let p = scene.objects[0].world_from_object.transform_point3(Vec3::Y);
        assert!(close(p, Vec3::new(3.0, 2.0, 3.0)), "{p}");
        // (1, 1, 1) -S-> (1, 2, 3) -Rz(90)-> (-2, 1, 3).
        let q = scene.objects[1].world_from_object.transform_point3(Vec3::ONE);
        assert!(close(q, Vec3::new(-2.0, 1.0, 3.0)), "{q}");
    }

    #[test]
    fn matrix_is_row_major_affine_and_invertible() {
        let scene = toml_scene(&lines(&[
            "[[objects]]",
            "shape = \"cube\"",
            "matrix = [2.0, 0.0, 0.0, 5.0,  0.0, 3.0, 0.0, 6.0,  0.0, 0.0, 4.0, 7.0,  0.0, 0.0, 0.0, 1.0]",
        ]));
        // Row-major: the last column is the translation.
        let p = scene.objects[0].world_from_object.transform_point3(Vec3::ONE);
        assert_eq!(p, Vec3::new(7.0, 9.0, 11.0));

        let projective =
            lines(&["[[objects]]", "shape = \"cube\"", "matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 1, 0]"]);
        let message = assert_toml_error(&projective, 3, "objects[0].matrix");
        assert!(message.contains("affine"), "{message}");
        let singular =
            lines(&["[[objects]]", "shape = \"cube\"", "matrix = [1, 2, 3, 0,  2, 4, 6, 0,  0, 0, 1, 0,  0, 0, 0, 1]"]);
        let message = assert_toml_error(&singular, 3, "objects[0].matrix");
        assert!(message.contains("invertible"), "{message}");
        let short = lines(&["[[objects]]", "shape = \"cube\"", "matrix = [1, 0, 0]"]);
        assert_toml_error(&short, 3, "objects[0].matrix");
    }

    #[test]
    fn bad_values_name_the_line_and_the_field() {
        let cases: &[(&[&str], usize, &str)] = &[
            (&["[image]", "width = 800", "colour = [1.0, 0.0, 0.0]"], 3, "image.colour"),
            (&["[shading]", "", "model = \"blinn\""], 3, "shading.model"),
            (&["[materials.m]", "diffuse = [0.5, 0.5, 0.5]", "shininess = -1.0"], 3, "materials.m.shininess"),
            (
                &["[[lights]]", "type = \"ambient\"", "", "[[lights]]", "type = \"spot\"", "cutoff = 95.0"],
                6,
                "lights[1].cutoff",
            ),
            (&["[[lights]]", "type = \"spot\"", "exponent = 200"], 3, "lights[0].exponent"),
            (&["[[lights]]", "type = \"directional\"", "direction = [0.0, 0.0, 0.0]"], 3, "lights[0].direction"),
            (&["[[lights]]", "type = \"point\"", "attenuation = [0.0, 0.0, 0.0]"], 3, "lights[0].attenuation"),
            (&["[[lights]]", "type = \"point\"", "attenuation = [1.0, -0.5, 0.0]"], 3, "lights[0].attenuation[1]"),
            (&["[image]", "background = [0.0, nan, 0.0]"], 2, "image.background[1]"),
            (&["[materials.m]", "diffuse = [0.5, inf, 0.5]"], 2, "materials.m.diffuse[1]"),
            (&["[image]", "width = 0"], 2, "image.width"),
            (&["[image]", "height = 600", "width = 100000"], 3, "image.width"),
            (&["[image]", "width = 640.5"], 2, "image.width"),
            (&["[image]", "width = \"wide\""], 2, "image.width"),
            (&["[image]", "samples = 3"], 2, "image.samples"),
            (&["[image]", "output = \"linear\""], 2, "image.output"),
            (&["[camera]", "fov_y = 180.0"], 2, "camera.fov_y"),
            (&["[camera]", "near = 0.0"], 2, "camera.near"),
            (&["[camera]", "up = [0, 0, 0]"], 2, "camera.up"),
            (&["[camera]", "projection = \"fisheye\""], 2, "camera.projection"),
            (&["[materials.m]", "opacity = 1.5"], 2, "materials.m.opacity"),
            (&["[materials.m]", "preset = \"unobtainium\""], 2, "materials.m.preset"),
            (&["[[objects]]", "shape = \"sphere\"", "segments = 2"], 3, "objects[0].segments"),
            (&["[[objects]]", "shape = \"sphere\"", "radius = -1.0"], 3, "objects[0].radius"),
            (&["[[objects]]", "shape = \"icosphere\"", "subdivisions = 9"], 3, "objects[0].subdivisions"),
            (&["[[objects]]", "subdivisions = 9", "shape = \"icosphere\""], 3, "subdivisions"),
            (&["[[objects]]", "shape = \"cube\"", "scale = [1.0, 0.0, 1.0]"], 3, "objects[0].scale[1]"),
            (&["[[objects]]", "shape = \"dodecahedron\""], 2, "objects[0].shape"),
            (&["[[objects]]", "shape = \"cube\"", "material = 3"], 3, "objects[0].material"),
            (
                &["[[objects]]", "shape = \"cube\"", "material = { preset = \"gold\", shine = 3 }"],
                3,
                "objects[0].material.shine",
            ),
            (
                &["[[objects]]", "shape = \"cube\"", "tangent = [0, 0, 0]"],
                3,
                "objects[0].tangent: must be finite and not zero",
            ),
            (&["[[lights]]", "type = \"laser\""], 2, "lights[0].type"),
            (&["[[lights]]", "type = \"point\"", "cutoff = 20.0"], 3, "lights[0].cutoff"),
            (&["[[lights]]", "cutoff = 20.0", "type = \"point\""], 3, "cutoff"),
            (&["lights = 3"], 1, "lights"),
            (&["[imag]", "width = 3"], 1, "imag"),
        ];
        for (text, line, field) in cases {
            assert_toml_error(&lines(text), *line, field);
        }
    }

    #[test]
    fn a_scale_the_core_would_refuse_is_refused_at_its_line() {
        // 1e30^3 = 1e90 is no f32: the composed transform would not be
        // finite, which the renderer would report without file or line.
        let text = lines(&["[[objects]]", "shape = \"cube\"", "scale = 1e30"]);
        let message = assert_toml_error(&text, 3, "objects[0].scale");
        assert!(message.contains("multiply to 1.00e90") && message.contains("finite and invertible"), "{message}");
        // 1e-20^3 = 1e-60 is below the smallest normal f32 (1.2e-38).
        let text = lines(&["[[objects]]", "shape = \"cube\"", "scale = [1e-20, 1e-20, 1e-20]"]);
        assert_toml_error(&text, 3, "objects[0].scale");
        // A large but representable scale passes: 1e12^3 = 1e36 < 3.4e38.
        toml_scene(&lines(&["[[objects]]", "shape = \"cube\"", "scale = 1e12"]));
    }

    #[test]
    fn a_material_names_its_reflectance_model() {
        let scene = toml_scene(&lines(&[
            "[materials.dull]",
            "model = \"lambert\"",
            "[[objects]]",
            "shape = \"cube\"",
            "material = \"dull\"",
            "[[objects]]",
            "shape = \"cube\"",
            "material = { preset = \"gold\", model = \"phong\" }",
            "[[objects]]",
            "shape = \"cube\"",
            "material = \"gold\"",
        ]));
        let brdfs: Vec<Option<Brdf>> = scene.objects.iter().map(|o| o.materials[0].brdf).collect();
        assert_eq!(brdfs, [Some(Brdf::Lambert), Some(Brdf::Phong), None]);
        let text = lines(&["[materials.m]", "model = \"cook\""]);
        let message = assert_toml_error(&text, 2, "materials.m.model");
        assert!(message.contains("\"blinn-phong\", \"phong\", \"lambert\""), "{message}");
    }

    #[test]
    fn metallic_roughness_keys_map_onto_cook_torrance() {
        // By hand: k_d = base (1 - metallic) = (0.8, 0.6, 0.2) 0.75 = (0.6,
        // 0.45, 0.15); F0 = 0.04 + (base - 0.04) 0.25 = (0.23, 0.18, 0.08);
        // alpha = roughness^2 = 0.25; GGX, Smith, Schlick; k_a = k_d.
        let scene = toml_scene(&lines(&[
            "[materials.m]",
            "base_color = [0.8, 0.6, 0.2]",
            "metallic = 0.25",
            "roughness = 0.5",
            "opacity = 0.5",
            "[[objects]]",
            "shape = \"cube\"",
            "material = \"m\"",
        ]));
        let m = scene.objects[0].materials[0];
        let near = |a: Vec3, b: [f32; 3]| (a - Vec3::from_array(b)).abs().max_element() < 1e-6;
        assert!(near(m.diffuse, [0.6, 0.45, 0.15]) && near(m.ambient, [0.6, 0.45, 0.15]), "{m:?}");
        assert!(near(m.specular, [0.23, 0.18, 0.08]), "{m:?}");
        assert_eq!((m.brdf, m.params.alpha, m.opacity), (Some(Brdf::CookTorrance), [0.25, 0.25], 0.5));
        assert_eq!((m.params.distribution, m.params.fresnel), (Distribution::Ggx, Fresnel::Schlick));
        // glTF's defaults: base 1, metallic 1, roughness 1: F0 = 1, no diffuse.
        let scene = toml_scene(&lines(&["[[objects]]", "shape = \"cube\"", "material = { metallic = 1 }"]));
        let m = scene.objects[0].materials[0];
        assert_eq!((m.diffuse, m.specular, m.params.alpha), (Vec3::ZERO, Vec3::ONE, [1.0, 1.0]));
        // Written back (as the cook-torrance material it is), it reads the same.
        let again = toml_scene(&crate::scene::to_toml(&scene).unwrap());
        assert_eq!(again.objects[0].materials[0], m);

        let object = |material: &str| lines(&["[[objects]]", "shape = \"cube\"", &format!("material = {material}")]);
        for (material, field) in [
            ("{ base_color = [1, 1, 1], diffuse = [1, 0, 0] }", "objects[0].material: diffuse: not allowed"),
            ("{ metallic = 0.5, model = \"ward\" }", "objects[0].material: model: not allowed"),
            ("{ metallic = 1.5 }", "objects[0].material: metallic: must be in [0, 1]"),
            ("{ metallic = 0, roughness = [0.2, 0.4] }", "objects[0].material: roughness: the metallic-roughness"),
            ("{ base_color = [1, 1] }", "objects[0].material.base_color"),
        ] {
            let message = toml_error_text(&object(material));
            assert!(message.starts_with("test.toml:") && message.contains(field), "{material}: {message}");
        }
    }

    #[test]
    fn messages_say_what_is_allowed() {
        let message = assert_toml_error(&lines(&["[shading]", "model = \"blinn\""]), 2, "shading.model");
        assert!(message.contains("\"blinn-phong\", \"phong\", \"lambert\""), "{message}");
        let message = assert_toml_error(&lines(&["[[lights]]", "type = \"spot\"", "cutoff = 95.0"]), 3, "cutoff");
        assert!(message.contains("(0, 90]") && message.contains("95"), "{message}");
        let message = assert_toml_error(&lines(&["[image]", "width = 100000"]), 2, "image.width");
        assert!(message.contains("16384") && message.contains("100000"), "{message}");
        let message = assert_toml_error(&lines(&["[image]", "colour = [1, 0, 0]"]), 2, "image.colour");
        assert!(message.contains("unknown field") && message.contains("background"), "{message}");
    }

    #[test]
    fn shape_parameters_must_belong_to_the_shape() {
        let message =
            assert_toml_error(&lines(&["[[objects]]", "shape = \"cube\"", "rings = 4"]), 3, "objects[0].rings");
        assert!(message.contains("size"), "should list the cube's parameters: {message}");
        // Given before the shape: reported at the shape, naming the parameter.
        let message =
            assert_toml_error(&lines(&["[[objects]]", "rings = 4", "shape = \"cube\""]), 3, "objects[0].shape");
        assert!(message.contains("rings"), "{message}");
        // On a mesh object.
        let text = lines(&["[[objects]]", "mesh = \"models/tetrahedron.obj\"", "radius = 2.0"]);
        assert_field_error(&text, "objects[0].radius");
    }

    #[test]
    fn shape_parameters_and_their_defaults() {
        let scene =
            toml_scene(&lines(&["[[objects]]", "shape = \"torus\"", "major_radius = 2.0", "minor_segments = 8"]));
        assert_eq!(scene.objects[0].name, "torus");
        let expected = shapes::torus(2.0, 0.25, 64, 8);
        assert_eq!(*scene.objects[0].mesh, expected);
        let spec = Shape::new(ShapeKind::Sphere, &[]);
        assert_eq!(spec, Shape::Sphere { radius: 1.0, segments: 64, rings: 32 });
        let spec = Shape::new(ShapeKind::Plane, &[]);
        assert_eq!(spec, Shape::Plane { size: 2.0, subdivisions: 1 });

        let text = lines(&["[[objects]]", "shape = \"torus\"", "major_radius = 1.0", "minor_radius = 1.0"]);
        assert_field_error(&text, "objects[0].minor_radius");
    }

    #[test]
    fn the_per_parameter_limits_keep_every_shape_under_the_triangle_cap() {
        for &(_, kind) in ShapeKind::NAMES {
            let most: Vec<(ShapeParameter, ParameterValue)> = kind
                .parameters()
                .iter()
                .filter_map(|&(p, range, _)| match range {
                    ParameterRange::Count { high, .. } => Some((p, ParameterValue::Count(high))),
                    ParameterRange::Length => None,
                })
                .collect();
            let bound = Shape::new(kind, &most).triangle_bound();
            assert!(bound <= MAX_SHAPE_TRIANGLES, "{kind:?}: {bound}");
        }
    }

    #[test]
    fn every_registered_shape_parameter_is_a_key_with_a_slot() {
        for &(name, parameter) in ShapeParameter::NAMES {
            let value = match parameter.widest_range() {
                Some(ParameterRange::Count { low, .. }) => format!("{low}"),
                _ => "1.5".to_string(),
            };
            let text = format!("[[objects]]\nmesh = \"m.obj\"\n{name} = {value}\n");
            let file: Document = Source { text: &text, format: Format::Toml, file: Path::new("t.toml") }
                .read()
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut object = file.0.objects[0].clone();
            let given = object.parameters_given();
            assert_eq!(given.iter().map(|(p, _)| *p).collect::<Vec<_>>(), [parameter], "{name}");
        }
    }

    #[test]
    fn cross_field_rules_name_the_field() {
        assert_field_error(&lines(&["[camera]", "near = 2.0", "far = 1.0"]), "camera.far");
        assert_field_error(&lines(&["[camera]", "eye = [1, 2, 3]", "target = [1, 2, 3]"]), "camera.target");
        assert_field_error(&lines(&["[camera]", "eye = [0, 5, 0]", "target = [0, 0, 0]"]), "camera.up");
        let both = lines(&["[[objects]]", "shape = \"cube\"", "mesh = \"models/tetrahedron.obj\""]);
        assert_field_error(&both, "objects[0].shape");
        assert_field_error(&lines(&["[[objects]]", "name = \"nothing\""]), "objects[0]");
        let mixed = lines(&[
            "[[objects]]",
            "shape = \"cube\"",
            "translate = [1, 0, 0]",
            "matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]",
        ]);
        let message = assert_field_error(&mixed, "objects[0].matrix");
        assert!(message.contains("translate"), "{message}");
        let message = assert_toml_error(&lines(&["[[lights]]", "color = [1, 1, 1]"]), 1, "lights[0]");
        assert!(message.contains("type"), "{message}");
    }

    #[test]
    fn materials_resolve_by_scene_name_then_preset() {
        let text = lines(&["[[objects]]", "shape = \"cube\"", "material = \"shiny_red\""]);
        let message = assert_field_error(&text, "objects[0].material");
        assert!(message.contains("shiny_red"), "{message}");
        // A [materials] entry shadows the preset of the same name.
        let scene = toml_scene(&lines(&[
            "[materials.gold]",
            "diffuse = [0.0, 1.0, 0.0]",
            "[[objects]]",
            "shape = \"cube\"",
            "material = \"gold\"",
        ]));
        assert_eq!(scene.objects[0].materials[0].diffuse, Vec3::Y);
    }

    #[test]
    fn mesh_files_are_relative_to_the_scene_loaded_once_and_keep_their_materials() {
        for file in ["shared_mesh.toml", "shared_mesh.json"] {
            let scene = Scene::load(data_dir().join(file)).unwrap_or_else(|e| panic!("{e}"));
            let [plain, gold] = &scene.objects[..] else { panic!("{:?}", scene.objects) };
            assert!(Arc::ptr_eq(&plain.mesh, &gold.mesh), "{file}: the mesh was loaded twice");
            assert_eq!(plain.mesh.materials.len(), 2, "{file}: the test mesh has two MTL materials");
            let own: Vec<Material> = plain.mesh.materials.iter().map(|m| m.material).collect();
            assert_eq!(plain.materials, own);
            assert_ne!(own[0], own[1]);
            // An override fills every slot the triangles can index.
            let gold_preset = Material::preset("gold").unwrap_or_default();
            assert_eq!(gold.materials, vec![gold_preset; 2]);
            assert_eq!(plain.name, "as modelled");
        }
        // Identical built-in shapes share one mesh too.
        let scene = toml_scene(&lines(&[
            "[[objects]]",
            "shape = \"sphere\"",
            "[[objects]]",
            "shape = \"sphere\"",
            "radius = 1.0",
            "[[objects]]",
            "shape = \"sphere\"",
            "radius = 2.0",
        ]));
        assert!(Arc::ptr_eq(&scene.objects[0].mesh, &scene.objects[1].mesh));
        assert!(!Arc::ptr_eq(&scene.objects[0].mesh, &scene.objects[2].mesh));
    }

    #[test]
    fn file_problems_name_the_file() {
        let missing = lines(&["[[objects]]", "mesh = \"models/missing.obj\""]);
        let message = assert_field_error(&missing, "objects[0].mesh");
        assert!(message.contains("missing.obj"), "{message}");
        // The OBJ loader's error passes through: it names the OBJ file.
        let broken = lines(&["[[objects]]", "mesh = \"models/broken.obj\""]);
        let message = toml_error_text(&broken);
        assert!(message.starts_with(&data_dir().join("models/broken.obj").display().to_string()), "{message}");

        let message = match load(Path::new("scene.yaml")) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("a .yaml file loaded"),
        };
        assert!(message.starts_with("scene.yaml: ") && message.contains(".toml"), "{message}");
        let nowhere = data_dir().join("no such scene.toml");
        let message = load(&nowhere).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(message.starts_with(&nowhere.display().to_string()), "{message}");
    }

    #[test]
    fn syntax_errors_are_one_line_with_the_line_number() {
        assert_toml_error(&lines(&["[image]", "width = 800", "height = = 3"]), 3, "");
        let json = "{\n  \"image\": {\n    \"width\": 800,\n    \"height\" 600\n  }\n}";
        let message = parse_json(json, Path::new("test.json"), &data_dir()).err().map(|e| e.to_string());
        let message = message.unwrap_or_default();
        assert!(message.starts_with("test.json:4: ") && !message.contains("column"), "{message}");
    }

    #[test]
    fn json_errors_name_the_line_and_the_field() {
        let cases: &[(&str, usize, &str)] = &[
            ("{\n  \"lights\": [\n    {\"type\": \"spot\",\n     \"cutoff\": 95}\n  ]\n}", 4, "lights[0].cutoff"),
            ("{\n  \"image\": {\n    \"width\": 800,\n    \"colour\": [1, 0, 0]\n  }\n}", 4, "image.colour"),
            ("{\n  \"image\": {\n    \"width\": 800,\n    \"width\": 640\n  }\n}", 4, "image.width"),
            ("{\"objects\": [{\"shape\": \"cube\"},\n {\"shape\": \"cube\", \"rings\": 3}]}", 2, "objects[1].rings"),
            ("{\"materials\": {\"a\": {}, \"a\": {}}}", 1, "materials.a"),
            ("[1, 2]", 1, "scene"),
            ("{\"camera\": {\"eye\": null}}", 1, "camera.eye"),
            ("{\"image\": {\"width\": null}}", 1, "image.width"),
        ];
        for (text, line, field) in cases {
            let message = match parse_json(text, Path::new("test.json"), &data_dir()) {
                Ok(_) => panic!("expected an error for {text}"),
                Err(e) => e.to_string(),
            };
            assert!(message.starts_with(&format!("test.json:{line}: ")), "wrong line (wanted {line}): {message}");
            assert!(message.contains(field) && !message.contains('\n'), "{message}");
        }
    }

    #[test]
    fn the_demo_scene_parses_with_every_kind_of_light_and_valid_meshes() {
        let scene = crate::scene::demo();
        assert_eq!((scene.image.width, scene.image.height, scene.image.samples), (800, 600, 2));
        for kind in ["ambient", "directional", "point", "spot"] {
            assert!(scene.lights.iter().any(|l| l.kind_name() == kind), "no {kind} light");
        }
        assert!(scene.objects.len() >= 8, "{}", scene.objects.len());
        for object in &scene.objects {
            object.mesh.validate().unwrap_or_else(|e| panic!("{}: {e}", object.name));
            assert!(!object.materials.is_empty());
        }
        let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
        assert!(names.contains(&"teapot") && names.contains(&"red sphere"), "{names:?}");
    }
}
