//! The scene file format: one structure, written as TOML or as JSON, read into
//! a [`Scene`]. `docs/scene-format.md` documents every field.
//!
//! Design rule: every value is checked while it is read, at a known path such
//! as `lights[2].cutoff`, so that a rejection carries both that path and the
//! parser's position of the value (hence the line). serde's derive cannot pass
//! a path down to the values it reads, and its internally tagged and untagged
//! enums buffer their input, which loses the position; so the tables are read
//! by the small hand-written visitors below (`Table`, `TableSchema`) and
//! each value is checked inside the visitor that receives it. Rules that
//! relate several fields (eye and target, `mesh` or `shape`, material names)
//! are checked once the whole file is read, and name the field.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::light::{
    Attenuation, DirectionalLight, Light, LightColor, PointLight, SpotLight, SPOT_CUTOFF_RANGE_DEG, SPOT_EXPONENT_RANGE,
};
use crate::material::Brdf;
use crate::material::{Material, PRESETS};
use crate::mesh::builtin::{ParameterRange, ParameterValue, Shape, ShapeKind, ShapeParameter};
use crate::mesh::{obj, Mesh};
use crate::names::EnumNames;
use crate::scene::{
    compose_transform, validate_transform, Cull, ImageSettings, Interpolation, MeshSource, Object, OutputEncoding,
    Scene, ShadingSettings, IMAGE_SAMPLES, MAX_IMAGE_SIZE,
};

/// The text of the built-in demo scene (`glint`'s example scene file).
pub const DEMO_TOML: &str = include_str!("demo.toml");

pub use crate::mesh::builtin::MAX_SHAPE_TRIANGLES;

/// Read a scene file: `.toml` or `.json` by extension. Mesh paths in it are
/// relative to the file's directory.
pub fn load(path: &Path) -> Result<Scene> {
    let format = match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("toml") => Format::Toml,
        Some("json") => Format::Json,
        _ => {
            return Err(Error::Io {
                path: path.to_path_buf(),
                message: "not a scene file: the name must end in .toml or .json".to_string(),
            })
        }
    };
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, &e))?;
    let base_dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    match format {
        Format::Toml => parse_toml(&text, path, base_dir),
        Format::Json => parse_json(&text, path, base_dir),
    }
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
    let parsed = Nested::root().deserialize(toml::Deserializer::new(text)).map_err(|e| toml_error(text, source, &e))?;
    build(parsed, source, base_dir)
}

/// Parse a scene written in JSON (the same structure as the TOML form).
/// `source` names the text in messages; mesh paths are resolved against
/// `base_dir`.
pub fn parse_json(text: &str, source: &Path, base_dir: &Path) -> Result<Scene> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let parsed = Nested::root()
        .deserialize(&mut deserializer)
        .and_then(|parsed| deserializer.end().map(|()| parsed))
        .map_err(|e| json_error(source, &e))?;
    build(parsed, source, base_dir)
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Toml,
    Json,
}

// ---------------------------------------------------------------------------
// Parser errors to glint errors: one line, the file, the line, the path.

fn one_line(message: &str) -> String {
    message.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}

fn toml_error(text: &str, source: &Path, err: &toml::de::Error) -> Error {
    let message = one_line(err.message());
    match err.span() {
        Some(span) => {
            let end = span.start.min(text.len());
            let line = text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1;
            Error::Syntax { path: source.to_path_buf(), line, message }
        }
        None => Error::Field { path: Some(source.to_path_buf()), field: "scene".to_string(), message },
    }
}

fn json_error(source: &Path, err: &serde_json::Error) -> Error {
    let full = err.to_string();
    let suffix = format!(" at line {} column {}", err.line(), err.column());
    let message = one_line(full.strip_suffix(&suffix).unwrap_or(&full));
    if err.line() == 0 {
        Error::Field { path: Some(source.to_path_buf()), field: "scene".to_string(), message }
    } else {
        Error::Syntax { path: source.to_path_buf(), line: err.line(), message }
    }
}

// ---------------------------------------------------------------------------
// Field paths.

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

// ---------------------------------------------------------------------------
// Leaf values: read whole into `Raw`, then checked into their final type.

/// A value as the file spelled it, before it is checked. Tables are not kept:
/// a table where a plain value belongs is only ever reported.
#[derive(Debug, Clone, PartialEq)]
enum Raw {
    Bool(bool),
    Integer(i128),
    Float(f64),
    Str(String),
    Array(Vec<Raw>),
    Table,
    Null,
}

impl fmt::Display for Raw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Raw::Bool(b) => write!(f, "the boolean {b}"),
            Raw::Integer(i) => write!(f, "the integer {i}"),
            Raw::Float(x) => write!(f, "the number {}", Number(*x)),
            Raw::Str(s) => write!(f, "the string {s:?}"),
            Raw::Array(items) => write!(f, "an array of {} values", items.len()),
            Raw::Table => write!(f, "a table"),
            Raw::Null => write!(f, "null"),
        }
    }
}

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

/// Why a value was rejected; `at` is appended to the value's path (`[1]` for
/// the second component of an array).
#[derive(Debug)]
struct Rejection {
    at: String,
    message: String,
}

impl From<String> for Rejection {
    fn from(message: String) -> Self {
        Rejection { at: String::new(), message }
    }
}

type Checked<T> = std::result::Result<T, Rejection>;

fn reject<T>(message: String) -> Checked<T> {
    Err(Rejection::from(message))
}

/// An interval for a real number; `None` for an open end at infinity, the
/// flag says whether the end point is included.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    low: Option<(f64, bool)>,
    high: Option<(f64, bool)>,
}

impl Bounds {
    const ANY: Bounds = Bounds { low: None, high: None };
    const POSITIVE: Bounds = Bounds { low: Some((0.0, false)), high: None };
    const NON_NEGATIVE: Bounds = Bounds { low: Some((0.0, true)), high: None };
    const UNIT: Bounds = Bounds { low: Some((0.0, true)), high: Some((1.0, true)) };
    const CUTOFF: Bounds = Bounds {
        low: Some((SPOT_CUTOFF_RANGE_DEG.0 as f64, false)),
        high: Some((SPOT_CUTOFF_RANGE_DEG.1 as f64, true)),
    };
    const SPOT_EXPONENT: Bounds =
        Bounds { low: Some((SPOT_EXPONENT_RANGE.0 as f64, true)), high: Some((SPOT_EXPONENT_RANGE.1 as f64, true)) };
    const FIELD_OF_VIEW: Bounds = Bounds { low: Some((0.0, false)), high: Some((180.0, false)) };

    fn contains(self, x: f64) -> bool {
        let above = match self.low {
            None => true,
            Some((lo, true)) => x >= lo,
            Some((lo, false)) => x > lo,
        };
        let below = match self.high {
            None => true,
            Some((hi, true)) => x <= hi,
            Some((hi, false)) => x < hi,
        };
        above && below
    }
}

impl fmt::Display for Bounds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.low, self.high) {
            (Some((lo, lo_in)), Some((hi, hi_in))) => {
                write!(f, "in {}{lo}, {hi}{}", if lo_in { '[' } else { '(' }, if hi_in { ']' } else { ')' })
            }
            (Some((lo, true)), None) => write!(f, ">= {lo}"),
            (Some((lo, false)), None) => write!(f, "> {lo}"),
            (None, Some((hi, true))) => write!(f, "<= {hi}"),
            (None, Some((hi, false))) => write!(f, "< {hi}"),
            (None, None) => write!(f, "finite"),
        }
    }
}

/// A finite real number within `bounds`, as `f32`.
fn real(raw: Raw, bounds: Bounds) -> Checked<f32> {
    let x = match raw {
        Raw::Integer(i) => i as f64,
        Raw::Float(x) => x,
        other => return reject(format!("expected a number, found {other}")),
    };
    if !x.is_finite() {
        return reject(format!("expected a finite number, found {}", Number(x)));
    }
    if !bounds.contains(x) {
        return reject(format!("must be {bounds}, found {}", Number(x)));
    }
    let single = x as f32;
    if !single.is_finite() {
        return reject(format!("{} is too large (the largest 32-bit float is {:e})", Number(x), f32::MAX));
    }
    Ok(single)
}

/// An integer in `low..=high`.
fn integer(raw: Raw, low: u32, high: u32) -> Checked<u32> {
    match raw {
        Raw::Integer(i) if (i128::from(low)..=i128::from(high)).contains(&i) => Ok(i as u32),
        Raw::Integer(i) => reject(format!("must be in {low}..={high}, found {i}")),
        Raw::Float(x) => reject(format!("expected an integer, found the number {}", Number(x))),
        other => reject(format!("expected an integer, found {other}")),
    }
}

fn boolean(raw: Raw) -> Checked<bool> {
    match raw {
        Raw::Bool(b) => Ok(b),
        other => reject(format!("expected true or false, found {other}")),
    }
}

fn string(raw: Raw) -> Checked<String> {
    match raw {
        Raw::Str(s) => Ok(s),
        other => reject(format!("expected a string, found {other}")),
    }
}

/// `"a", "b" or "c"`.
fn quoted_list(names: impl Iterator<Item = &'static str>) -> String {
    let names: Vec<String> = names.map(|n| format!("{n:?}")).collect();
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// One of a fixed set of strings.
fn choice<T: Copy>(raw: Raw, options: &[(&'static str, T)]) -> Checked<T> {
    let allowed = || quoted_list(options.iter().map(|(name, _)| *name));
    match raw {
        Raw::Str(s) => match options.iter().find(|(name, _)| *name == s) {
            Some(&(_, value)) => Ok(value),
            None => reject(format!("unknown value {s:?}, expected {}", allowed())),
        },
        other => reject(format!("expected {}, found {other}", allowed())),
    }
}

/// An array of exactly `N` finite numbers within `bounds`.
fn reals<const N: usize>(raw: Raw, bounds: Bounds) -> Checked<[f32; N]> {
    let items = match raw {
        Raw::Array(items) if items.len() == N => items,
        other => return reject(format!("expected an array of {N} numbers, found {other}")),
    };
    let mut out = [0.0; N];
    for (i, (slot, item)) in out.iter_mut().zip(items).enumerate() {
        *slot = real(item, bounds).map_err(|r| Rejection { at: format!("[{i}]"), message: r.message })?;
    }
    Ok(out)
}

/// Three finite numbers (a position, a translation, angles).
fn vector(raw: Raw) -> Checked<Vec3> {
    reals::<3>(raw, Bounds::ANY).map(Vec3::from_array)
}

/// A linear RGB colour: three finite numbers. As in OpenGL, values above 1
/// and below 0 (a light that darkens) are allowed; the result is clamped at
/// the end.
fn colour(raw: Raw) -> Checked<Vec3> {
    reals::<3>(raw, Bounds::ANY).map(Vec3::from_array)
}

/// A direction, normalized (in f64, rounded once).
fn unit_direction(raw: Raw) -> Checked<Vec3> {
    let v = vector(raw)?;
    let unit = v.as_dvec3().try_normalize().map(|u| u.as_vec3());
    unit.ok_or_else(|| Rejection::from("must not be the zero vector".to_string()))
}

fn attenuation(raw: Raw) -> Checked<Attenuation> {
    let [constant, linear, quadratic] = reals::<3>(raw, Bounds::NON_NEGATIVE)?;
    if constant == 0.0 && linear == 0.0 && quadratic == 0.0 {
        return reject("constant, linear and quadratic must not all be 0".to_string());
    }
    Ok(Attenuation { constant, linear, quadratic })
}

/// A uniform scale (a number) or per-axis scale factors; none may be 0.
fn scale(raw: Raw) -> Checked<Vec3> {
    let factors = match raw {
        Raw::Integer(_) | Raw::Float(_) => Vec3::splat(real(raw, Bounds::ANY)?),
        Raw::Array(_) => Vec3::from_array(reals::<3>(raw, Bounds::ANY)?),
        other => return reject(format!("expected a number or an array of 3 numbers, found {other}")),
    };
    if let Some(axis) = factors.to_array().iter().position(|&s| s == 0.0) {
        let at = if factors == Vec3::ZERO { String::new() } else { format!("[{axis}]") };
        return Err(Rejection { at, message: "a scale factor must not be 0".to_string() });
    }
    // The core's rule for a transform, here where the line is known: the
    // factors' product is the determinant, which must be a normal f32.
    if validate_transform(&Mat4::from_scale(factors)).is_err() {
        let product = factors.as_dvec3().element_product();
        return reject(format!(
            "the factors multiply to {product:.2e}, which makes a transform that is not finite and invertible in 32-bit floats"
        ));
    }
    Ok(factors)
}

/// 16 numbers, row-major, of an invertible affine transform.
fn affine_matrix(raw: Raw) -> Checked<Mat4> {
    let rows = reals::<16>(raw, Bounds::ANY)?;
    // `from_cols_array` reads column-major: the rows given become columns.
    let m = Mat4::from_cols_array(&rows).transpose();
    let last = m.row(3);
    if last != glam::Vec4::W {
        return reject(format!(
            "must be affine: the last row must be 0, 0, 0, 1, found {}, {}, {}, {}",
            last.x, last.y, last.z, last.w
        ));
    }
    let linear = Mat3::from_mat4(m);
    let scale = linear.x_axis.length() * linear.y_axis.length() * linear.z_axis.length();
    let det = linear.determinant();
    if !(det.is_finite() && det.abs() > 1e-6 * scale) || validate_transform(&m).is_err() {
        return reject("is not invertible (its upper-left 3x3 part is singular)".to_string());
    }
    Ok(m)
}

fn preset(raw: Raw) -> Checked<Material> {
    let name = string(raw)?;
    Material::preset(&name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
        Rejection::from(format!("unknown preset {name:?}; the presets are: {}", names.join(", ")))
    })
}

// ---------------------------------------------------------------------------
// The visitors.

/// Implements the scalar `visit_*` methods of a visitor by handing the value,
/// as a [`Raw`], to the visitor's own `scalar` method.
macro_rules! visit_scalars {
    () => {
        fn visit_bool<E: de::Error>(self, v: bool) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Bool(v))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Integer(v.into()))
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Integer(v.into()))
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Float(v))
        }
        fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Str(v.to_owned()))
        }
        fn visit_string<E: de::Error>(self, v: String) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Str(v))
        }
        fn visit_unit<E: de::Error>(self) -> std::result::Result<Self::Value, E> {
            self.scalar(Raw::Null)
        }
    };
}

/// Reads any value into a [`Raw`] without judging it (array elements).
struct AnyRaw;

impl AnyRaw {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<Raw, E> {
        Ok(raw)
    }
}

impl<'de> DeserializeSeed<'de> for AnyRaw {
    type Value = Raw;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<Raw, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for AnyRaw {
    type Value = Raw;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a value")
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<Raw, A::Error> {
        collect_seq(seq).map(Raw::Array)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<Raw, A::Error> {
        skip_map(map).map(|()| Raw::Table)
    }
}

fn collect_seq<'de, A: SeqAccess<'de>>(mut seq: A) -> std::result::Result<Vec<Raw>, A::Error> {
    let mut items = Vec::new();
    while let Some(item) = seq.next_element_seed(AnyRaw)? {
        items.push(item);
    }
    Ok(items)
}

fn skip_map<'de, A: MapAccess<'de>>(mut map: A) -> std::result::Result<(), A::Error> {
    while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
    Ok(())
}

fn path_error<E: de::Error>(path: &str, rejection: Rejection) -> E {
    E::custom(format!("{path}{}: {}", rejection.at, rejection.message))
}

/// One plain value at `path`, checked by `check` inside the visitor, that is
/// while the parser still points at the value (so its position is the
/// value's).
struct Leaf<'p, F> {
    path: &'p str,
    check: F,
}

impl<T, F: FnOnce(Raw) -> Checked<T>> Leaf<'_, F> {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<T, E> {
        (self.check)(raw).map_err(|r| path_error(self.path, r))
    }
}

impl<'de, T, F: FnOnce(Raw) -> Checked<T>> DeserializeSeed<'de> for Leaf<'_, F> {
    type Value = T;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<T, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de, T, F: FnOnce(Raw) -> Checked<T>> Visitor<'de> for Leaf<'_, F> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a value for {}", self.path)
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<T, A::Error> {
        let items = collect_seq(seq)?;
        self.scalar(Raw::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<T, A::Error> {
        skip_map(map)?;
        self.scalar(Raw::Table)
    }
}

/// The fields of one kind of table, as an enum with their spelling.
trait FieldName: Copy + PartialEq + 'static {
    /// Every field, in the order the documentation lists them.
    const ALL: &'static [(&'static str, Self)];

    fn name(self) -> &'static str {
        Self::ALL.iter().find(|(_, f)| *f == self).map_or("?", |(name, _)| name)
    }

    fn list() -> String {
        Self::ALL.iter().map(|(name, _)| *name).collect::<Vec<_>>().join(", ")
    }
}

/// Declares a table's field enum and its [`FieldName`] spelling table.
macro_rules! fields {
    ($(#[$meta:meta])* enum $name:ident { $($variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum $name { $($variant),+ }
        impl FieldName for $name {
            const ALL: &'static [(&'static str, Self)] = &[$(($text, $name::$variant)),+];
        }
    };
}

/// Reads a key of a table whose fields are `K`: rejects unknown keys (listing
/// the known ones), keys given twice (JSON allows that syntactically) and keys
/// that `applies` refuses (a field that the table's kind does not have).
struct KeySeed<'a, K> {
    table: &'a str,
    seen: &'a [K],
    applies: &'a dyn Fn(K) -> std::result::Result<(), String>,
}

impl<'de, K: FieldName> DeserializeSeed<'de> for KeySeed<'_, K> {
    type Value = K;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<K, D::Error> {
        deserializer.deserialize_identifier(self)
    }
}

impl<'de, K: FieldName> Visitor<'de> for KeySeed<'_, K> {
    type Value = K;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a field name ({})", K::list())
    }
    fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<K, E> {
        let path = join(self.table, v);
        let Some(&(_, key)) = K::ALL.iter().find(|(name, _)| *name == v) else {
            return Err(E::custom(format!("{path}: unknown field `{v}`, expected one of: {}", K::list())));
        };
        if self.seen.contains(&key) {
            return Err(E::custom(format!("{path}: given twice")));
        }
        (self.applies)(key).map_err(|message| E::custom(format!("{path}: {message}")))?;
        Ok(key)
    }
}

/// A table being read: the parser's map, the table's path and the fields
/// read so far.
struct Table<A, K> {
    map: A,
    path: String,
    seen: Vec<K>,
}

impl<'de, A: MapAccess<'de>, K: FieldName> Table<A, K> {
    /// The next field, or `None` at the end of the table.
    fn next(&mut self) -> std::result::Result<Option<K>, A::Error> {
        self.next_where(|_| Ok(()))
    }

    /// The next field, refused with the returned message when `applies`
    /// says it does not belong to this table's kind.
    fn next_where(
        &mut self,
        applies: impl Fn(K) -> std::result::Result<(), String>,
    ) -> std::result::Result<Option<K>, A::Error> {
        let key = self.map.next_key_seed(KeySeed { table: &self.path, seen: &self.seen, applies: &applies })?;
        if let Some(key) = key {
            self.seen.push(key);
        }
        Ok(key)
    }

    fn path_of(&self, field: K) -> String {
        join(&self.path, field.name())
    }

    /// The value of `field`, checked by `check`.
    fn value<T>(&mut self, field: K, check: impl FnOnce(Raw) -> Checked<T>) -> std::result::Result<T, A::Error> {
        let path = self.path_of(field);
        self.map.next_value_seed(Leaf { path: &path, check })
    }

    /// The value of `field`, read by `seed`.
    fn value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> std::result::Result<S::Value, A::Error> {
        self.map.next_value_seed(seed)
    }

    /// An error about the table as a whole.
    fn error(&self, message: &str) -> A::Error {
        de::Error::custom(format!("{}: {message}", self.path))
    }
}

/// How one kind of table is read into its output.
trait TableSchema: Sized {
    type Field: FieldName;
    type Output;
    /// Words for messages: "a table", "a light table".
    const WHAT: &'static str;
    fn read<'de, A: MapAccess<'de>>(
        self,
        table: &mut Table<A, Self::Field>,
    ) -> std::result::Result<Self::Output, A::Error>;
}

/// A table at `path`, read by `schema`.
struct Nested<S> {
    path: String,
    schema: S,
}

impl Nested<DocumentSchema> {
    fn root() -> Self {
        Nested { path: String::new(), schema: DocumentSchema }
    }
}

impl<S: TableSchema> Nested<S> {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<S::Output, E> {
        let path = if self.path.is_empty() { "scene" } else { &self.path };
        Err(E::custom(format!("{path}: expected {}, found {raw}", S::WHAT)))
    }
}

impl<'de, S: TableSchema> DeserializeSeed<'de> for Nested<S> {
    type Value = S::Output;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<S::Output, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de, S: TableSchema> Visitor<'de> for Nested<S> {
    type Value = S::Output;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(S::WHAT)
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<S::Output, A::Error> {
        let items = collect_seq(seq)?;
        self.scalar(Raw::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<S::Output, A::Error> {
        let mut table = Table { map, path: self.path, seen: Vec::new() };
        self.schema.read(&mut table)
    }
}

/// An array of tables at `path` (`[[lights]]`), each read by `schema`.
struct ListOf<S> {
    path: String,
    schema: S,
}

impl<S: TableSchema + Copy> ListOf<S> {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<Vec<S::Output>, E> {
        Err(E::custom(format!("{}: expected an array of tables ([[{}]]), found {raw}", self.path, self.path)))
    }
}

impl<'de, S: TableSchema + Copy> DeserializeSeed<'de> for ListOf<S> {
    type Value = Vec<S::Output>;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<Self::Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de, S: TableSchema + Copy> Visitor<'de> for ListOf<S> {
    type Value = Vec<S::Output>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of tables")
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(item) =
            seq.next_element_seed(Nested { path: index(&self.path, out.len()), schema: self.schema })?
        {
            out.push(item);
        }
        Ok(out)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<Self::Value, A::Error> {
        skip_map(map)?;
        self.scalar(Raw::Table)
    }
}

// ---------------------------------------------------------------------------
// The document, section by section.

/// What the file says, checked field by field, before the cross-field rules
/// and before any mesh is loaded.
#[derive(Debug, Default)]
struct ParsedScene {
    image: ImageSettings,
    shading: ShadingSettings,
    camera: Camera,
    lights: Vec<Light>,
    materials: Vec<(String, Material)>,
    objects: Vec<ParsedObject>,
}

fields! {
    enum DocumentField {
        Image = "image",
        Shading = "shading",
        Camera = "camera",
        Lights = "lights",
        Materials = "materials",
        Objects = "objects",
    }
}

#[derive(Debug, Clone, Copy)]
struct DocumentSchema;

impl TableSchema for DocumentSchema {
    type Field = DocumentField;
    type Output = ParsedScene;
    const WHAT: &'static str = "a table of sections (image, shading, camera, lights, materials, objects)";

    fn read<'de, A: MapAccess<'de>>(
        self,
        t: &mut Table<A, DocumentField>,
    ) -> std::result::Result<ParsedScene, A::Error> {
        let mut scene = ParsedScene::default();
        while let Some(field) = t.next()? {
            let path = t.path_of(field);
            match field {
                DocumentField::Image => scene.image = t.value_seed(Nested { path, schema: ImageSchema })?,
                DocumentField::Shading => scene.shading = t.value_seed(Nested { path, schema: ShadingSchema })?,
                DocumentField::Camera => scene.camera = t.value_seed(Nested { path, schema: CameraSchema })?,
                DocumentField::Lights => scene.lights = t.value_seed(ListOf { path, schema: LightSchema })?,
                DocumentField::Materials => scene.materials = t.value_seed(MaterialsSeed { path })?,
                DocumentField::Objects => scene.objects = t.value_seed(ListOf { path, schema: ObjectSchema })?,
            }
        }
        Ok(scene)
    }
}

fields! {
    enum ImageField {
        Width = "width",
        Height = "height",
        Background = "background",
        Samples = "samples",
        Output = "output",
        Transparent = "transparent",
    }
}

#[derive(Debug, Clone, Copy)]
struct ImageSchema;

impl TableSchema for ImageSchema {
    type Field = ImageField;
    type Output = ImageSettings;
    const WHAT: &'static str = "a table";

    fn read<'de, A: MapAccess<'de>>(
        self,
        t: &mut Table<A, ImageField>,
    ) -> std::result::Result<ImageSettings, A::Error> {
        let mut image = ImageSettings::default();
        while let Some(field) = t.next()? {
            match field {
                ImageField::Width => image.width = t.value(field, |r| integer(r, 1, MAX_IMAGE_SIZE))?,
                ImageField::Height => image.height = t.value(field, |r| integer(r, 1, MAX_IMAGE_SIZE))?,
                ImageField::Background => image.background = t.value(field, colour)?,
                ImageField::Samples => {
                    image.samples = t.value(field, |r| match integer(r, 1, 4) {
                        Ok(n) if IMAGE_SAMPLES.contains(&n) => Ok(n),
                        Ok(n) => reject(format!("must be 1, 2 or 4 (samples per axis), found {n}")),
                        Err(e) => Err(e),
                    })?
                }
                ImageField::Output => image.output = t.value(field, |r| choice(r, OutputEncoding::NAMES))?,
                ImageField::Transparent => image.transparent = t.value(field, boolean)?,
            }
        }
        Ok(image)
    }
}

fields! {
    enum ShadingField {
        Brdf = "model",
        Interpolation = "interpolation",
        LocalViewer = "local_viewer",
        TwoSided = "two_sided",
        Cull = "cull",
    }
}

#[derive(Debug, Clone, Copy)]
struct ShadingSchema;

impl TableSchema for ShadingSchema {
    type Field = ShadingField;
    type Output = ShadingSettings;
    const WHAT: &'static str = "a table";

    fn read<'de, A: MapAccess<'de>>(
        self,
        t: &mut Table<A, ShadingField>,
    ) -> std::result::Result<ShadingSettings, A::Error> {
        let mut shading = ShadingSettings::default();
        while let Some(field) = t.next()? {
            match field {
                ShadingField::Brdf => shading.model = t.value(field, |r| choice(r, Brdf::NAMES))?,
                ShadingField::Interpolation => {
                    shading.interpolation = t.value(field, |r| choice(r, Interpolation::NAMES))?
                }
                ShadingField::LocalViewer => shading.local_viewer = t.value(field, boolean)?,
                ShadingField::TwoSided => shading.two_sided = t.value(field, boolean)?,
                ShadingField::Cull => shading.cull = t.value(field, |r| choice(r, Cull::NAMES))?,
            }
        }
        Ok(shading)
    }
}

fields! {
    enum CameraField {
        Projection = "projection",
        Eye = "eye",
        Target = "target",
        Up = "up",
        FovY = "fov_y",
        Height = "height",
        Near = "near",
        Far = "far",
    }
}

/// The orthographic view height when the file gives none.
const DEFAULT_ORTHOGRAPHIC_HEIGHT: f32 = 2.0;

#[derive(Debug, Clone, Copy, PartialEq)]
enum ProjectionKind {
    Perspective,
    Orthographic,
}

#[derive(Debug, Clone, Copy)]
struct CameraSchema;

impl TableSchema for CameraSchema {
    type Field = CameraField;
    type Output = Camera;
    const WHAT: &'static str = "a table";

    fn read<'de, A: MapAccess<'de>>(self, t: &mut Table<A, CameraField>) -> std::result::Result<Camera, A::Error> {
        let mut camera = Camera::default();
        let mut kind = ProjectionKind::Perspective;
        let default_fov = match camera.projection {
            Projection::Perspective { fov_y_deg } => fov_y_deg,
            Projection::Orthographic { .. } => 45.0,
        };
        let (mut fov_y_deg, mut height) = (default_fov, DEFAULT_ORTHOGRAPHIC_HEIGHT);
        while let Some(field) = t.next()? {
            match field {
                CameraField::Projection => {
                    kind = t.value(field, |r| {
                        choice(
                            r,
                            &[
                                ("perspective", ProjectionKind::Perspective),
                                ("orthographic", ProjectionKind::Orthographic),
                            ],
                        )
                    })?
                }
                CameraField::Eye => camera.eye = t.value(field, vector)?,
                CameraField::Target => camera.target = t.value(field, vector)?,
                CameraField::Up => {
                    camera.up = t.value(field, |r| {
                        let up = vector(r)?;
                        if up == Vec3::ZERO {
                            return reject("must not be the zero vector".to_string());
                        }
                        Ok(up)
                    })?
                }
                CameraField::FovY => fov_y_deg = t.value(field, |r| real(r, Bounds::FIELD_OF_VIEW))?,
                CameraField::Height => height = t.value(field, |r| real(r, Bounds::POSITIVE))?,
                CameraField::Near => camera.near = t.value(field, |r| real(r, Bounds::POSITIVE))?,
                CameraField::Far => camera.far = t.value(field, |r| real(r, Bounds::POSITIVE))?,
            }
        }
        camera.projection = match kind {
            ProjectionKind::Perspective => Projection::Perspective { fov_y_deg },
            ProjectionKind::Orthographic => Projection::Orthographic { height },
        };
        Ok(camera)
    }
}

// --- lights

fields! {
    enum LightField {
        Type = "type",
        Color = "color",
        Ambient = "ambient",
        Diffuse = "diffuse",
        Specular = "specular",
        Position = "position",
        Direction = "direction",
        Attenuation = "attenuation",
        Cutoff = "cutoff",
        Exponent = "exponent",
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LightKind {
    Ambient,
    Directional,
    Point,
    Spot,
}

const LIGHT_KINDS: &[(&str, LightKind)] = &[
    ("ambient", LightKind::Ambient),
    ("directional", LightKind::Directional),
    ("point", LightKind::Point),
    ("spot", LightKind::Spot),
];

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

impl LightKind {
    fn name(self) -> &'static str {
        LIGHT_KINDS.iter().find(|(_, k)| *k == self).map_or("?", |(name, _)| name)
    }

    fn fields(self) -> &'static [LightField] {
        use LightField::*;
        match self {
            LightKind::Ambient => &[Type, Color],
            LightKind::Directional => &[Type, Color, Ambient, Diffuse, Specular, Direction],
            LightKind::Point => &[Type, Color, Ambient, Diffuse, Specular, Position, Attenuation],
            LightKind::Spot => {
                &[Type, Color, Ambient, Diffuse, Specular, Position, Direction, Attenuation, Cutoff, Exponent]
            }
        }
    }

    /// `Err` with a message when this kind has no such field; `where_given`
    /// is added after the field's name (", given above").
    fn accepts(self, field: LightField, where_given: &str) -> std::result::Result<(), String> {
        if self.fields().contains(&field) {
            return Ok(());
        }
        let own: Vec<&str> = self.fields().iter().map(|f| f.name()).collect();
        Err(format!("a {} light has no `{}`{where_given} (its fields: {})", self.name(), field.name(), own.join(", ")))
    }
}

#[derive(Debug, Clone, Copy)]
struct LightSchema;

impl TableSchema for LightSchema {
    type Field = LightField;
    type Output = Light;
    const WHAT: &'static str = "a light table";

    fn read<'de, A: MapAccess<'de>>(self, t: &mut Table<A, LightField>) -> std::result::Result<Light, A::Error> {
        let mut kind: Option<LightKind> = None;
        let (mut color, mut ambient, mut diffuse, mut specular) = (None, None, None, None);
        let (mut position, mut direction, mut atten, mut cutoff, mut exponent) = (None, None, None, None, None);
        while let Some(field) = t.next_where(|f| kind.map_or(Ok(()), |k| k.accepts(f, "")))? {
            match field {
                LightField::Type => {
                    let earlier = t.seen.clone();
                    kind = Some(t.value(field, |r| {
                        let k = choice(r, LIGHT_KINDS)?;
                        match earlier.iter().find_map(|&f| k.accepts(f, ", given above").err()) {
                            Some(message) => reject(message),
                            None => Ok(k),
                        }
                    })?);
                }
                LightField::Color => color = Some(t.value(field, colour)?),
                LightField::Ambient => ambient = Some(t.value(field, colour)?),
                LightField::Diffuse => diffuse = Some(t.value(field, colour)?),
                LightField::Specular => specular = Some(t.value(field, colour)?),
                LightField::Position => position = Some(t.value(field, vector)?),
                LightField::Direction => direction = Some(t.value(field, unit_direction)?),
                LightField::Attenuation => atten = Some(t.value(field, attenuation)?),
                LightField::Cutoff => cutoff = Some(t.value(field, |r| real(r, Bounds::CUTOFF))?),
                LightField::Exponent => exponent = Some(t.value(field, |r| real(r, Bounds::SPOT_EXPONENT))?),
            }
        }
        let Some(kind) = kind else {
            return Err(
                t.error(&format!("missing field `type` ({})", quoted_list(LIGHT_KINDS.iter().map(|(n, _)| *n))))
            );
        };
        let defaults = LightColor::default();
        let light_color = LightColor {
            ambient: ambient.unwrap_or(defaults.ambient),
            diffuse: diffuse.or(color).unwrap_or(defaults.diffuse),
            specular: specular.or(color).unwrap_or(defaults.specular),
        };
        Ok(match kind {
            LightKind::Ambient => Light::Ambient { color: color.unwrap_or(DEFAULT_AMBIENT_LIGHT) },
            LightKind::Directional => Light::Directional(DirectionalLight {
                direction: direction.unwrap_or(DEFAULT_LIGHT_DIRECTION),
                color: light_color,
            }),
            LightKind::Point => Light::Point(PointLight {
                position: position.unwrap_or(DEFAULT_LIGHT_POSITION),
                attenuation: atten.unwrap_or_default(),
                color: light_color,
            }),
            LightKind::Spot => Light::Spot(SpotLight {
                position: position.unwrap_or(DEFAULT_LIGHT_POSITION),
                direction: direction.unwrap_or(DEFAULT_LIGHT_DIRECTION),
                cutoff_deg: cutoff.unwrap_or(DEFAULT_SPOT_CUTOFF_DEG),
                exponent: exponent.unwrap_or(0.0),
                attenuation: atten.unwrap_or_default(),
                color: light_color,
            }),
        })
    }
}

// --- materials

fields! {
    enum MaterialField {
        Preset = "preset",
        Emission = "emission",
        Ambient = "ambient",
        Diffuse = "diffuse",
        Specular = "specular",
        Shininess = "shininess",
        Opacity = "opacity",
        Model = "model",
    }
}

#[derive(Debug, Clone, Copy)]
struct MaterialSchema;

impl TableSchema for MaterialSchema {
    type Field = MaterialField;
    type Output = Material;
    const WHAT: &'static str = "a material table";

    fn read<'de, A: MapAccess<'de>>(self, t: &mut Table<A, MaterialField>) -> std::result::Result<Material, A::Error> {
        // The preset is the base whatever its place in the table; the other
        // fields override it.
        let mut base = None;
        let (mut emission, mut ambient, mut diffuse, mut specular, mut shininess, mut opacity) =
            (None, None, None, None, None, None);
        let mut model = None;
        while let Some(field) = t.next()? {
            match field {
                MaterialField::Preset => base = Some(t.value(field, preset)?),
                MaterialField::Emission => emission = Some(t.value(field, colour)?),
                MaterialField::Ambient => ambient = Some(t.value(field, colour)?),
                MaterialField::Diffuse => diffuse = Some(t.value(field, colour)?),
                MaterialField::Specular => specular = Some(t.value(field, colour)?),
                MaterialField::Shininess => shininess = Some(t.value(field, |r| real(r, Bounds::NON_NEGATIVE))?),
                MaterialField::Opacity => opacity = Some(t.value(field, |r| real(r, Bounds::UNIT))?),
                MaterialField::Model => model = Some(t.value(field, |r| choice(r, Brdf::NAMES))?),
            }
        }
        let base = base.unwrap_or_default();
        Ok(Material {
            emission: emission.unwrap_or(base.emission),
            ambient: ambient.unwrap_or(base.ambient),
            diffuse: diffuse.unwrap_or(base.diffuse),
            specular: specular.unwrap_or(base.specular),
            shininess: shininess.unwrap_or(base.shininess),
            opacity: opacity.unwrap_or(base.opacity),
            brdf: model.or(base.brdf),
            params: base.params,
        })
    }
}

/// The `[materials]` table: names of the file's choosing, each a material
/// table. Kept in file order for messages.
struct MaterialsSeed {
    path: String,
}

impl MaterialsSeed {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<Vec<(String, Material)>, E> {
        Err(E::custom(format!("{}: expected a table of named materials, found {raw}", self.path)))
    }
}

impl<'de> DeserializeSeed<'de> for MaterialsSeed {
    type Value = Vec<(String, Material)>;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<Self::Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for MaterialsSeed {
    type Value = Vec<(String, Material)>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table of named materials")
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<Self::Value, A::Error> {
        let items = collect_seq(seq)?;
        self.scalar(Raw::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Self::Value, A::Error> {
        let mut out: Vec<(String, Material)> = Vec::new();
        while let Some(name) = map.next_key::<String>()? {
            let path = join(&self.path, &name);
            if out.iter().any(|(n, _)| *n == name) {
                return Err(de::Error::custom(format!("{path}: given twice")));
            }
            let material = map.next_value_seed(Nested { path, schema: MaterialSchema })?;
            out.push((name, material));
        }
        Ok(out)
    }
}

// --- objects

fields! {
    enum ObjectField {
        Name = "name",
        Mesh = "mesh",
        Shape = "shape",
        Material = "material",
        Translate = "translate",
        Rotate = "rotate",
        Scale = "scale",
        Matrix = "matrix",
        Radius = "radius",
        Segments = "segments",
        Rings = "rings",
        Subdivisions = "subdivisions",
        Size = "size",
        MajorRadius = "major_radius",
        MinorRadius = "minor_radius",
        MajorSegments = "major_segments",
        MinorSegments = "minor_segments",
        Height = "height",
    }
}

impl ObjectField {
    /// The shape parameter of the same name, if the field is one
    /// ([`crate::mesh::builtin`] is the registry).
    fn shape_parameter(self) -> Option<ShapeParameter> {
        ShapeParameter::from_name(self.name())
    }

    /// Whether the field is a parameter of some built-in shape.
    fn is_shape_parameter(self) -> bool {
        self.shape_parameter().is_some()
    }
}

/// The names of the parameters of `shape`, for messages.
fn parameter_names(shape: ShapeKind) -> Vec<&'static str> {
    shape.parameters().iter().map(|(p, _, _)| p.name()).collect()
}

/// `Err` with a message when `field` is a shape parameter `shape` does not
/// have; `where_given` is added after the field's name.
fn accepts(shape: ShapeKind, field: ObjectField, where_given: &str) -> std::result::Result<(), String> {
    match field.shape_parameter() {
        Some(parameter) if !shape.has(parameter) => Err(format!(
            "shape {:?} has no parameter `{}`{where_given} (its parameters: {})",
            shape.name(),
            field.name(),
            parameter_names(shape).join(", ")
        )),
        _ => Ok(()),
    }
}

/// `subdivisions` checked against the range of `shape`.
fn check_subdivisions(shape: ShapeKind, n: u32) -> std::result::Result<u32, String> {
    let Some(ParameterRange::Count { low, high }) = shape.range(ShapeParameter::Subdivisions) else {
        return Err(format!("a {} has no subdivisions", shape.name()));
    };
    if (low..=high).contains(&n) {
        Ok(n)
    } else {
        Err(format!("must be in {low}..={high} for a {}, found {n}", shape.name()))
    }
}

/// A shape parameter's value within the widest range any shape allows
/// (the shape may come later in the table).
fn shape_parameter_value(parameter: ShapeParameter, raw: Raw) -> Checked<ParameterValue> {
    match parameter.widest_range() {
        Some(ParameterRange::Count { low, high }) => integer(raw, low, high).map(ParameterValue::Count),
        Some(ParameterRange::Length) | None => real(raw, Bounds::POSITIVE).map(ParameterValue::Length),
    }
}

/// An object's `material`: a name (of `[materials]` or a preset) or an inline
/// material table.
#[derive(Debug, Clone, PartialEq)]
enum MaterialChoice {
    Named(String),
    Inline(Material),
}

struct MaterialChoiceSeed {
    path: String,
}

impl MaterialChoiceSeed {
    fn scalar<E: de::Error>(self, raw: Raw) -> std::result::Result<MaterialChoice, E> {
        match raw {
            Raw::Str(name) => Ok(MaterialChoice::Named(name)),
            other => Err(E::custom(format!(
                "{}: expected a material name (a string) or a material table, found {other}",
                self.path
            ))),
        }
    }
}

impl<'de> DeserializeSeed<'de> for MaterialChoiceSeed {
    type Value = MaterialChoice;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> std::result::Result<MaterialChoice, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for MaterialChoiceSeed {
    type Value = MaterialChoice;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a material name or a material table")
    }
    visit_scalars!();
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> std::result::Result<MaterialChoice, A::Error> {
        let items = collect_seq(seq)?;
        self.scalar(Raw::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<MaterialChoice, A::Error> {
        let mut table = Table { map, path: self.path, seen: Vec::new() };
        MaterialSchema.read(&mut table).map(MaterialChoice::Inline)
    }
}

/// One `[[objects]]` entry, each field as given.
#[derive(Debug, Clone, Default)]
struct ParsedObject {
    name: Option<String>,
    mesh: Option<String>,
    shape: Option<ShapeKind>,
    /// The shape parameters given, with their values.
    parameters: Vec<(ShapeParameter, ParameterValue)>,
    /// The shape parameters given, in file order (for messages).
    parameters_given: Vec<ObjectField>,
    material: Option<MaterialChoice>,
    translate: Option<Vec3>,
    rotate: Option<Vec3>,
    scale: Option<Vec3>,
    matrix: Option<Mat4>,
}

#[derive(Debug, Clone, Copy)]
struct ObjectSchema;

impl TableSchema for ObjectSchema {
    type Field = ObjectField;
    type Output = ParsedObject;
    const WHAT: &'static str = "an object table";

    fn read<'de, A: MapAccess<'de>>(
        self,
        t: &mut Table<A, ObjectField>,
    ) -> std::result::Result<ParsedObject, A::Error> {
        let mut object = ParsedObject::default();
        while let Some(field) = t.next_where(|f| object.shape.map_or(Ok(()), |s| accepts(s, f, "")))? {
            match field {
                ObjectField::Name => object.name = Some(t.value(field, string)?),
                ObjectField::Mesh => {
                    object.mesh = Some(t.value(field, |r| match string(r)? {
                        s if s.trim().is_empty() => reject("must not be empty".to_string()),
                        s => Ok(s),
                    })?)
                }
                ObjectField::Shape => {
                    let earlier = object.parameters_given.clone();
                    let subdivisions = object.parameters.iter().find_map(|(p, v)| match (p, v) {
                        (ShapeParameter::Subdivisions, ParameterValue::Count(n)) => Some(*n),
                        _ => None,
                    });
                    object.shape = Some(t.value(field, |r| {
                        let shape = choice(r, ShapeKind::NAMES)?;
                        if let Some(message) = earlier.iter().find_map(|&f| accepts(shape, f, ", given above").err()) {
                            return reject(message);
                        }
                        if let Some(n) = subdivisions {
                            check_subdivisions(shape, n).map_err(|m| format!("subdivisions (given above) {m}"))?;
                        }
                        Ok(shape)
                    })?);
                }
                ObjectField::Material => {
                    object.material = Some(t.value_seed(MaterialChoiceSeed { path: t.path_of(field) })?)
                }
                ObjectField::Translate => object.translate = Some(t.value(field, vector)?),
                ObjectField::Rotate => object.rotate = Some(t.value(field, vector)?),
                ObjectField::Scale => object.scale = Some(t.value(field, scale)?),
                ObjectField::Matrix => object.matrix = Some(t.value(field, affine_matrix)?),
                ObjectField::Subdivisions => {
                    let shape = object.shape;
                    let n = t.value(field, |r| {
                        let n = match shape_parameter_value(ShapeParameter::Subdivisions, r)? {
                            ParameterValue::Count(n) => n,
                            ParameterValue::Length(_) => 0,
                        };
                        match shape {
                            Some(shape) => Ok(check_subdivisions(shape, n)?),
                            None => Ok(n),
                        }
                    })?;
                    object.parameters.push((ShapeParameter::Subdivisions, ParameterValue::Count(n)));
                }
                _ => {
                    // Every other field is a shape parameter (a test checks
                    // that each one's name is in the registry).
                    if let Some(parameter) = field.shape_parameter() {
                        let value = t.value(field, |r| shape_parameter_value(parameter, r))?;
                        object.parameters.push((parameter, value));
                    }
                }
            }
            if field.is_shape_parameter() {
                object.parameters_given.push(field);
            }
        }
        Ok(object)
    }
}

// ---------------------------------------------------------------------------
// From the parsed file to the scene: cross-field rules, materials, meshes.

fn build(parsed: ParsedScene, source: &Path, base_dir: &Path) -> Result<Scene> {
    let field_error =
        |field: String, message: String| Error::Field { path: Some(source.to_path_buf()), field, message };
    // The core's rules, so that no value reaches the renderer's own checks
    // without the file. The readers above already hold each value to them
    // where the line is known; these catch what only a combination breaks.
    let in_file = |prefix: String| move |e: Error| e.under(&prefix).in_file(source);
    parsed.image.validate().map_err(in_file("image".into()))?;
    parsed.camera.validate().map_err(in_file("camera".into()))?;
    for (i, light) in parsed.lights.iter().enumerate() {
        light.validate().map_err(in_file(index("lights", i)))?;
    }
    for (name, material) in &parsed.materials {
        material.validate().map_err(in_file(join("materials", name)))?;
    }

    // Check every object before loading any mesh: a typo in the last object
    // should not cost the time of loading the first.
    let mut plans = Vec::with_capacity(parsed.objects.len());
    for (i, object) in parsed.objects.iter().enumerate() {
        let path = index("objects", i);
        let plan = plan_object(object, &parsed.materials).map_err(|(field, message)| {
            let field = if field.is_empty() { path.clone() } else { join(&path, field) };
            field_error(field, message)
        })?;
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
    let mut shapes: Vec<&Shape> = Vec::new();
    for plan in &plans {
        if let Geometry::Shape(spec) = &plan.geometry {
            if !shapes.contains(&spec) {
                shapes.push(spec);
            }
        }
    }
    let triangles = shapes.iter().map(|s| s.triangle_bound()).sum();
    crate::budget::check_shapes(source, triangles, &crate::budget::MemoryBudget::machine())?;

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
                        let mesh = Arc::new(obj::load(&file)?);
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
            None if !mesh.materials.is_empty() => mesh.materials.iter().map(|m| m.material).collect(),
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
            tangent: glam::Vec3::X,
        });
    }

    Ok(Scene { image: parsed.image, shading: parsed.shading, camera: parsed.camera, lights: parsed.lights, objects })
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
}

fn plan_object(
    object: &ParsedObject,
    materials: &[(String, Material)],
) -> std::result::Result<ObjectPlan, FieldProblem> {
    let geometry = match (&object.mesh, object.shape) {
        (Some(_), Some(_)) => {
            return Err(("shape", "give either `mesh` (a file) or `shape` (a built-in shape), not both".to_string()))
        }
        (None, None) => return Err(("", "needs `mesh` (a file) or `shape` (a built-in shape)".to_string())),
        (Some(file), None) => {
            if let Some(&field) = object.parameters_given.first() {
                return Err((field.name(), "is a parameter of built-in shapes; this object loads `mesh`".to_string()));
            }
            Geometry::File(file.clone())
        }
        (None, Some(kind)) => {
            let spec = Shape::new(kind, &object.parameters);
            match spec.validate() {
                Ok(()) => {}
                Err(Error::Field { field, message, .. }) => {
                    let parameter = ShapeParameter::from_name(&field).map_or("shape", |p| p.name());
                    return Err((parameter, message));
                }
                Err(_) => {
                    let triangles = spec.triangle_bound();
                    let field = object.parameters_given.first().map_or("shape", |f| f.name());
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
        Some(matrix) => {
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
            object.translate.unwrap_or(Vec3::ZERO),
            object.rotate.unwrap_or(Vec3::ZERO),
            object.scale.unwrap_or(Vec3::ONE),
        ),
    };

    let material = match &object.material {
        None => None,
        Some(MaterialChoice::Inline(material)) => Some(*material),
        Some(MaterialChoice::Named(name)) => match materials.iter().find(|(n, _)| n == name) {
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
        (None, None, Some(kind)) => kind.name().to_string(),
        (None, None, None) => String::new(),
    };
    Ok(ObjectPlan { name, geometry, material, world_from_object })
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
    fn every_object_field_after_matrix_is_a_registered_shape_parameter() {
        let after: Vec<ObjectField> =
            ObjectField::ALL.iter().map(|(_, f)| *f).skip_while(|f| *f != ObjectField::Radius).collect();
        assert_eq!(after.len(), ShapeParameter::NAMES.len());
        for field in after {
            assert!(field.is_shape_parameter(), "{field:?}");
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
