//! PLY meshes (the Stanford polygon format): `ascii`, `binary_little_endian`
//! and `binary_big_endian`.
//!
//! Design rule: the header is the contract, and the body is checked against
//! it. The file is read into memory once and parsed in place (binary values
//! straight from byte slices, ascii tokens without copies); a body that is
//! shorter than its header declares, a value that is not a number, or a face
//! that names a vertex the file does not have is one error naming the file,
//! the element, the record's index and where it is (byte offset for binary
//! bodies, line for ascii ones).
//!
//! What is read, from the element `vertex`:
//! - `x y z` (required), any scalar type;
//! - normals `nx ny nz` (or `normal_x normal_y normal_z`), renormalized; a
//!   zero-length one is replaced by the generated normal of that vertex, and
//!   without them all normals are generated (angle-weighted);
//! - colours `red green blue` (or `r g b`, `diffuse_red` ...): integer types
//!   are divided by their maximum (255 for `uchar`), floats are used as
//!   given, as linear RGB; `alpha` is ignored;
//! - texture coordinates (`u v`, `s t`, `texture_u texture_v`, ...) are
//!   skipped like any other property: glint's [`Mesh`] has no texture
//!   coordinates yet.
//!
//! From the element `face`: the list `vertex_indices` (or `vertex_index`)
//! with any integer count and index types; polygons are split into triangle
//! fans (convex polygons come out right), faces with fewer than three
//! vertices are skipped with a warning. Face colours (`red green blue` on the
//! face element) colour every corner of their face: such a mesh is unshared,
//! three vertices per triangle, with the normals computed (or read) on the
//! shared mesh first, so shading stays smooth. Every other element and
//! property is skipped (lists included, in binary bodies too).
//!
//! Header defects seen in the wild are read with a warning where the intent
//! is unambiguous: `\r\n` line ends, trailing blanks, blank lines, a
//! `format` line without its version; `comment` and `obj_info` lines may
//! stand anywhere in the header.

use std::path::Path;

use glam::Vec3;

use super::normals::{vertex_normals, NormalWeighting};
use super::Mesh;
use crate::error::{Error, Result};

/// Load a PLY file into one triangle mesh. `warn` receives one line per
/// tolerated defect (without the file name). See the module documentation.
pub fn load(path: &Path, warn: &mut dyn FnMut(String)) -> Result<Mesh> {
    let data = std::fs::read(path).map_err(|err| Error::io(path, &err))?;
    parse(&data, warn).map_err(|problem| problem.into_error(path))
}

/// A problem before the file name is known to it.
#[derive(Debug)]
enum Problem {
    /// A header line (1-based) and what is wrong with it.
    Header(usize, String),
    /// Anything else: where, and what.
    Body(String),
}

impl Problem {
    fn into_error(self, path: &Path) -> Error {
        match self {
            Problem::Header(line, message) => Error::Syntax { path: path.to_path_buf(), line, message },
            Problem::Body(message) => Error::Field { path: Some(path.to_path_buf()), field: "ply".into(), message },
        }
    }
}

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// What a colour channel of this type is divided by.
    fn colour_scale(self) -> f32 {
        match self {
            Scalar::I8 => 127.0,
            Scalar::U8 => 255.0,
            Scalar::I16 => 32767.0,
            Scalar::U16 => 65535.0,
            Scalar::I32 => 2147483647.0,
            Scalar::U32 => 4294967295.0,
            Scalar::F32 | Scalar::F64 => 1.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

impl Element {
    fn find(&self, names: &[&str]) -> Option<usize> {
        names.iter().find_map(|n| self.properties.iter().position(|p| p.name == *n))
    }

    /// The size of one record when every property is a scalar.
    fn fixed_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(s.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the body.
    body: usize,
}

fn parse_header(data: &[u8], warn: &mut dyn FnMut(String)) -> Result<Header, Problem> {
    let mut pos = 0;
    let mut number = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let (mut crlf, mut trailing, mut blank) = (false, false, false);
    loop {
        number += 1;
        let Some(end) = data[pos..].iter().position(|&b| b == b'\n').map(|e| pos + e) else {
            let what = if number == 1 { "not a PLY file (no line end)" } else { "the header has no `end_header` line" };
            return Err(Problem::Header(number, what.into()));
        };
        let mut raw = &data[pos..end];
        pos = end + 1;
        if let Some(stripped) = raw.strip_suffix(b"\r") {
            raw = stripped;
            crlf = true;
        }
        let Ok(text) = std::str::from_utf8(raw) else {
            let what = if number == 1 { "not a PLY file (the first line must be `ply`)" } else { "not text" };
            return Err(Problem::Header(number, what.into()));
        };
        let line = text.trim();
        trailing |= line.len() != text.trim_start().len();
        if number == 1 {
            if line != "ply" {
                return Err(Problem::Header(1, "not a PLY file (the first line must be `ply`)".into()));
            }
            continue;
        }
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else {
            blank = true;
            continue;
        };
        let rest: Vec<&str> = tokens.collect();
        let bad = |message: String| Err(Problem::Header(number, message));
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                if encoding.is_some() {
                    return bad("a second `format` line".into());
                }
                encoding = Some(match rest.first().copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => {
                        return bad(format!(
                            "format `{}`: expected ascii, binary_little_endian or binary_big_endian",
                            other.unwrap_or("")
                        ))
                    }
                });
                match rest.get(1) {
                    None => warn(format!("line {number}: `format` without a version; read as 1.0")),
                    Some(&"1.0") | Some(&"1") => {}
                    Some(v) => warn(format!("line {number}: format version {v}; read as 1.0")),
                }
            }
            "element" => {
                let (Some(name), Some(count), None) = (rest.first(), rest.get(1), rest.get(2)) else {
                    return bad("expected `element NAME COUNT`".into());
                };
                let Ok(count) = count.parse::<usize>() else {
                    return bad(format!("element {name}: count `{count}` is not a non-negative integer"));
                };
                elements.push(Element { name: (*name).to_owned(), count, properties: Vec::new() });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return bad("`property` before any `element`".into());
                };
                let scalar = |name: &str| {
                    Scalar::from_name(name).ok_or_else(|| Problem::Header(number, format!("unknown type `{name}`")))
                };
                let (kind, name) = match rest.as_slice() {
                    ["list", count, item, name] => {
                        let count = scalar(count)?;
                        if count.is_float() {
                            return bad(format!("list {name}: the count type must be an integer type"));
                        }
                        (Kind::List { count, item: scalar(item)? }, name)
                    }
                    [ty, name] if *ty != "list" => (Kind::Scalar(scalar(ty)?), name),
                    _ => return bad("expected `property TYPE NAME` or `property list COUNT_TYPE TYPE NAME`".into()),
                };
                element.properties.push(Property { name: (*name).to_owned(), kind });
            }
            "end_header" => break,
            other => return bad(format!("unknown header keyword `{other}`")),
        }
    }
    let Some(encoding) = encoding else {
        return Err(Problem::Header(2, "the header has no `format` line".into()));
    };
    if crlf {
        warn("the header's lines end in \\r\\n; read as \\n".into());
    }
    if trailing {
        warn("blanks at the end of header lines; ignored".into());
    }
    if blank {
        warn("blank lines in the header; ignored".into());
    }
    Ok(Header { encoding, elements, body: pos })
}

/// Why a value could not be read.
enum Short {
    /// The data ends.
    End,
    /// An ascii token that is not a number of the property's type.
    Bad(String),
}

/// A record-by-record reader of a PLY body.
trait Body {
    /// Read a scalar of type `ty` as a float.
    fn float(&mut self, ty: Scalar) -> Result<f64, Short>;
    /// Read a scalar of an integer type (a float type is read and must be
    /// integral).
    fn int(&mut self, ty: Scalar) -> Result<i64, Short>;
    /// Skip one scalar.
    fn skip(&mut self, ty: Scalar) -> Result<(), Short>;
    /// Where the next value is, for messages.
    fn place(&self) -> String;
    /// Whether anything but blanks follows.
    fn has_more(&mut self) -> bool;
    /// Bytes left.
    fn remaining(&self) -> usize;
    /// Skip `count` records of `size` bytes each, if the body can do so at
    /// once (binary); false if it cannot (the caller then reads them).
    fn skip_fixed(&mut self, _size: usize, _count: usize) -> Option<bool> {
        None
    }
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    /// Offset of `data[0]` in the file.
    base: usize,
    big: bool,
}

impl Binary<'_> {
    #[inline(always)]
    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], Short> {
        let slice = self.data.get(self.pos..self.pos + N).ok_or(Short::End)?;
        self.pos += N;
        let mut out: [u8; N] = slice.try_into().map_err(|_| Short::End)?;
        if self.big {
            out.reverse();
        }
        Ok(out)
    }
}

impl Body for Binary<'_> {
    #[inline]
    fn float(&mut self, ty: Scalar) -> Result<f64, Short> {
        Ok(match ty {
            Scalar::F32 => f32::from_le_bytes(self.bytes()?) as f64,
            Scalar::F64 => f64::from_le_bytes(self.bytes()?),
            _ => self.int(ty)? as f64,
        })
    }

    #[inline]
    fn int(&mut self, ty: Scalar) -> Result<i64, Short> {
        Ok(match ty {
            Scalar::I8 => i8::from_le_bytes(self.bytes()?) as i64,
            Scalar::U8 => u8::from_le_bytes(self.bytes()?) as i64,
            Scalar::I16 => i16::from_le_bytes(self.bytes()?) as i64,
            Scalar::U16 => u16::from_le_bytes(self.bytes()?) as i64,
            Scalar::I32 => i32::from_le_bytes(self.bytes()?) as i64,
            Scalar::U32 => u32::from_le_bytes(self.bytes()?) as i64,
            Scalar::F32 | Scalar::F64 => {
                let value = self.float(ty)?;
                if value.fract() != 0.0 || !value.is_finite() {
                    return Err(Short::Bad(format!("{value} is not an integer")));
                }
                value as i64
            }
        })
    }

    #[inline]
    fn skip(&mut self, ty: Scalar) -> Result<(), Short> {
        let end = self.pos + ty.size();
        if end > self.data.len() {
            return Err(Short::End);
        }
        self.pos = end;
        Ok(())
    }

    fn place(&self) -> String {
        format!("byte {}", self.base + self.pos)
    }

    fn has_more(&mut self) -> bool {
        self.pos < self.data.len()
    }

    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    fn skip_fixed(&mut self, size: usize, count: usize) -> Option<bool> {
        let need = size.checked_mul(count)?;
        if self.data.len() - self.pos >= need {
            self.pos += need;
            Some(true)
        } else {
            Some(false)
        }
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    /// The 1-based line of `pos`.
    line: usize,
    /// The line of the last token read.
    last_line: usize,
}

impl<'a> Ascii<'a> {
    #[inline]
    fn token(&mut self) -> Result<&'a [u8], Short> {
        while let Some(&b) = self.data.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        if start == self.data.len() {
            self.line = self.last_line;
            return Err(Short::End);
        }
        self.last_line = self.line;
        while self.data.get(self.pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.pos += 1;
        }
        if start == self.pos {
            Err(Short::End)
        } else {
            Ok(&self.data[start..self.pos])
        }
    }

    fn text(token: &[u8]) -> Result<&str, Short> {
        std::str::from_utf8(token).map_err(|_| Short::Bad("a token that is not text".into()))
    }
}

impl Body for Ascii<'_> {
    fn float(&mut self, ty: Scalar) -> Result<f64, Short> {
        let token = Self::text(self.token()?)?;
        if !ty.is_float() {
            return self.int_of(token, ty).map(|v| v as f64);
        }
        // float32 text is rounded once, to float32 (not through f64).
        let value = if ty == Scalar::F32 { token.parse::<f32>().map(f64::from) } else { token.parse::<f64>() };
        value.map_err(|_| Short::Bad(format!("`{token}` is not a number")))
    }

    fn int(&mut self, ty: Scalar) -> Result<i64, Short> {
        let token = Self::text(self.token()?)?;
        self.int_of(token, ty)
    }

    fn skip(&mut self, _ty: Scalar) -> Result<(), Short> {
        self.token().map(|_| ())
    }

    fn place(&self) -> String {
        format!("line {}", self.line)
    }

    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    fn has_more(&mut self) -> bool {
        let (line, last) = (self.line, self.last_line);
        let more = self.token().is_ok();
        (self.line, self.last_line) = (line, last);
        more
    }
}

impl Ascii<'_> {
    fn int_of(&self, token: &str, ty: Scalar) -> Result<i64, Short> {
        if let Ok(value) = token.parse::<i64>() {
            return Ok(value);
        }
        // Integral floats (`3.0`) are accepted for integer properties, as
        // several writers print every value as a float.
        match token.parse::<f64>() {
            Ok(v) if v.fract() == 0.0 && v.abs() < 9.0e15 => Ok(v as i64),
            _ => Err(Short::Bad(format!("`{token}` is not an integer (a {} value)", ty_name(ty)))),
        }
    }
}

fn ty_name(ty: Scalar) -> &'static str {
    match ty {
        Scalar::I8 => "char",
        Scalar::U8 => "uchar",
        Scalar::I16 => "short",
        Scalar::U16 => "ushort",
        Scalar::I32 => "int",
        Scalar::U32 => "uint",
        Scalar::F32 => "float",
        Scalar::F64 => "double",
    }
}

/// What is kept of the vertex element: property indices.
struct VertexLayout {
    position: [usize; 3],
    normal: Option<[usize; 3]>,
    colour: Option<[usize; 3]>,
}

/// Indices of a triple of properties, all present or none.
fn triple(element: &Element, names: &[[&str; 3]]) -> Option<[usize; 3]> {
    names.iter().find_map(|n| {
        let [a, b, c] = n.map(|name| element.properties.iter().position(|p| p.name == name));
        Some([a?, b?, c?])
    })
}

const COLOUR_NAMES: [[&str; 3]; 3] =
    [["red", "green", "blue"], ["r", "g", "b"], ["diffuse_red", "diffuse_green", "diffuse_blue"]];

/// The parsed file, before normals and face colours are resolved.
struct Parsed {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    colors: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// One colour per triangle, when the faces have colours.
    triangle_colors: Vec<Vec3>,
}

fn parse(data: &[u8], warn: &mut dyn FnMut(String)) -> Result<Mesh, Problem> {
    let header = parse_header(data, warn)?;
    let body = &data[header.body..];
    let parsed = match header.encoding {
        Encoding::Ascii => {
            // The body's first line is the one after `end_header`.
            let line = data[..header.body].iter().filter(|&&b| b == b'\n').count() + 1;
            read_body(&header, &mut Ascii { data: body, pos: 0, line, last_line: line }, warn)?
        }
        Encoding::Little | Encoding::Big => {
            let big = header.encoding == Encoding::Big;
            read_body(&header, &mut Binary { data: body, pos: 0, base: header.body, big }, warn)?
        }
    };
    Ok(assemble(parsed))
}

fn read_body(header: &Header, body: &mut impl Body, warn: &mut dyn FnMut(String)) -> Result<Parsed, Problem> {
    let Some(vertex) = header.elements.iter().find(|e| e.name == "vertex") else {
        return Err(Problem::Body("the header declares no `vertex` element".into()));
    };
    let Some(face) = header.elements.iter().find(|e| e.name == "face") else {
        return Err(Problem::Body("no triangles (the header declares no `face` element: a point cloud?)".into()));
    };
    let layout = vertex_layout(vertex)?;
    let face_list = match face.find(&["vertex_indices", "vertex_index"]) {
        Some(i) if matches!(face.properties[i].kind, Kind::List { item, .. } if !item.is_float()) => i,
        Some(_) => return Err(Problem::Body("face: `vertex_indices` must be a list of an integer type".into())),
        None => return Err(Problem::Body("face: no `vertex_indices` (or `vertex_index`) list".into())),
    };
    let face_colour = triple(face, &COLOUR_NAMES);

    let mut parsed = Parsed {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: Vec::new(),
        triangles: Vec::new(),
        triangle_colors: Vec::new(),
    };
    let mut vertices_read = false;
    let mut short_faces = 0usize;
    for element in &header.elements {
        if std::ptr::eq(element, vertex) && !vertices_read {
            read_vertices(element, &layout, body, &mut parsed)?;
            vertices_read = true;
        } else if std::ptr::eq(element, face) {
            if !vertices_read {
                return Err(Problem::Body("the `face` element comes before the `vertex` element".into()));
            }
            short_faces = read_faces(element, face_list, face_colour, body, &mut parsed)?;
        } else {
            skip_element(element, body)?;
        }
    }
    if short_faces > 0 {
        warn(format!("{short_faces} faces with fewer than 3 vertices; skipped"));
    }
    if body.has_more() {
        warn(format!("data after the last element (from {}); ignored", body.place()));
    }
    if parsed.triangles.is_empty() {
        return Err(Problem::Body(format!("no triangles ({} faces)", face.count)));
    }
    Ok(parsed)
}

fn vertex_layout(vertex: &Element) -> Result<VertexLayout, Problem> {
    let scalar = |i: usize| match vertex.properties[i].kind {
        Kind::Scalar(_) => Ok(i),
        Kind::List { .. } => {
            Err(Problem::Body(format!("vertex: property `{}` is a list, expected a number", vertex.properties[i].name)))
        }
    };
    let checked = |t: Option<[usize; 3]>| -> Result<Option<[usize; 3]>, Problem> {
        match t {
            Some([a, b, c]) => Ok(Some([scalar(a)?, scalar(b)?, scalar(c)?])),
            None => Ok(None),
        }
    };
    let Some(position) = checked(triple(vertex, &[["x", "y", "z"]]))? else {
        return Err(Problem::Body("vertex: the header declares no `x y z` properties".into()));
    };
    Ok(VertexLayout {
        position,
        normal: checked(triple(vertex, &[["nx", "ny", "nz"], ["normal_x", "normal_y", "normal_z"]]))?,
        colour: checked(triple(vertex, &COLOUR_NAMES))?,
    })
}

/// The message for a record that could not be read.
fn record_problem(element: &Element, index: usize, place: String, short: Short) -> Problem {
    let name = &element.name;
    Problem::Body(match short {
        Short::End => format!(
            "{name} {index}: the file ends at {place}, but the header declares {} {name} records",
            element.count
        ),
        Short::Bad(what) => format!("{name} {index} ({place}): {what}"),
    })
}

/// Room to reserve for `count` records claimed by a header: no more than
/// the rest of the body could hold (a record takes a byte at least), so a
/// lying header cannot make glint reserve memory it will never fill.
fn room(count: usize, body: &impl Body) -> usize {
    count.min(body.remaining())
}

fn read_vertices(
    element: &Element,
    layout: &VertexLayout,
    body: &mut impl Body,
    out: &mut Parsed,
) -> Result<(), Problem> {
    // Which slot each property fills: 0..3 position, 3..6 normal, 6..9 colour.
    let mut slot = vec![usize::MAX; element.properties.len()];
    for (k, &p) in layout.position.iter().enumerate() {
        slot[p] = k;
    }
    for (k, &p) in layout.normal.iter().flatten().enumerate() {
        slot[p] = 3 + k;
    }
    for (k, &p) in layout.colour.iter().flatten().enumerate() {
        slot[p] = 6 + k;
    }
    let colour_scale: Vec<f32> = element
        .properties
        .iter()
        .map(|p| match p.kind {
            Kind::Scalar(s) => s.colour_scale(),
            Kind::List { .. } => 1.0,
        })
        .collect();
    let room = room(element.count, body);
    out.positions.reserve(room);
    if layout.normal.is_some() {
        out.normals.reserve(room);
    }
    if layout.colour.is_some() {
        out.colors.reserve(room);
    }
    for index in 0..element.count {
        let mut values = [0.0f32; 9];
        for (k, property) in element.properties.iter().enumerate() {
            let step = match property.kind {
                Kind::Scalar(ty) if slot[k] < 9 => body.float(ty).map(|v| {
                    values[slot[k]] = if slot[k] >= 6 { v as f32 / colour_scale[k] } else { v as f32 };
                }),
                Kind::Scalar(ty) => body.skip(ty),
                Kind::List { count, item } => skip_list(body, count, item),
            };
            step.map_err(|short| record_problem(element, index, body.place(), short))?;
        }
        let p = Vec3::new(values[0], values[1], values[2]);
        if !p.is_finite() {
            return Err(Problem::Body(format!("vertex {index}: position {p} is not finite")));
        }
        out.positions.push(p);
        if layout.normal.is_some() {
            let n = Vec3::new(values[3], values[4], values[5]);
            out.normals.push(if n.is_finite() { n.normalize_or_zero() } else { Vec3::ZERO });
        }
        if layout.colour.is_some() {
            let c = Vec3::new(values[6], values[7], values[8]);
            if !c.is_finite() {
                return Err(Problem::Body(format!("vertex {index}: colour {c} is not finite")));
            }
            out.colors.push(c);
        }
    }
    Ok(())
}

fn skip_list(body: &mut impl Body, count: Scalar, item: Scalar) -> Result<(), Short> {
    let n = body.int(count)?;
    if n < 0 {
        return Err(Short::Bad(format!("list length {n} is negative")));
    }
    for _ in 0..n {
        body.skip(item)?;
    }
    Ok(())
}

fn read_faces(
    element: &Element,
    list: usize,
    colour: Option<[usize; 3]>,
    body: &mut impl Body,
    out: &mut Parsed,
) -> Result<usize, Problem> {
    let vertex_count = out.positions.len();
    let mut short_faces = 0;
    let mut corners: Vec<u32> = Vec::with_capacity(16);
    out.triangles.reserve(room(element.count, body));
    for index in 0..element.count {
        let mut rgb = [0.0f32; 3];
        corners.clear();
        for (k, property) in element.properties.iter().enumerate() {
            let step = match property.kind {
                Kind::List { count, item } if k == list => (|| {
                    let n = body.int(count)?;
                    if n < 0 {
                        return Err(Short::Bad(format!("list length {n} is negative")));
                    }
                    for _ in 0..n {
                        let i = body.int(item)?;
                        if i < 0 || i as usize >= vertex_count {
                            return Err(Short::Bad(format!("vertex index {i} out of range ({vertex_count} vertices)")));
                        }
                        corners.push(i as u32);
                    }
                    Ok(())
                })(),
                Kind::List { count, item } => skip_list(body, count, item),
                Kind::Scalar(ty) => match colour.and_then(|c| c.iter().position(|&p| p == k)) {
                    Some(channel) => body.float(ty).map(|v| rgb[channel] = v as f32 / ty.colour_scale()),
                    None => body.skip(ty),
                },
            };
            step.map_err(|short| record_problem(element, index, body.place(), short))?;
        }
        if corners.len() < 3 {
            short_faces += 1;
            continue;
        }
        for k in 1..corners.len() - 1 {
            out.triangles.push([corners[0], corners[k], corners[k + 1]]);
            if colour.is_some() {
                out.triangle_colors.push(Vec3::from(rgb));
            }
        }
        if colour.is_some() && !Vec3::from(rgb).is_finite() {
            return Err(Problem::Body(format!("face {index}: colour {} is not finite", Vec3::from(rgb))));
        }
    }
    Ok(short_faces)
}

fn skip_element(element: &Element, body: &mut impl Body) -> Result<(), Problem> {
    if let Some(size) = element.fixed_size() {
        // Otherwise read record by record: for the message, or for ascii.
        if body.skip_fixed(size, element.count) == Some(true) {
            return Ok(());
        }
    }
    for index in 0..element.count {
        for property in &element.properties {
            let step = match property.kind {
                Kind::Scalar(ty) => body.skip(ty),
                Kind::List { count, item } => skip_list(body, count, item),
            };
            step.map_err(|short| record_problem(element, index, body.place(), short))?;
        }
    }
    Ok(())
}

/// Normals and face colours resolved into a complete mesh.
fn assemble(parsed: Parsed) -> Mesh {
    let Parsed { positions, normals: file_normals, colors, triangles, triangle_colors } = parsed;
    let needs_generated = file_normals.is_empty() || file_normals.contains(&Vec3::ZERO);
    let generated =
        if needs_generated { vertex_normals(&positions, &triangles, NormalWeighting::Angle) } else { Vec::new() };
    let normals = if file_normals.is_empty() {
        generated
    } else if needs_generated {
        file_normals.iter().zip(&generated).map(|(&n, &g)| if n == Vec3::ZERO { g } else { n }).collect()
    } else {
        file_normals
    };
    if triangle_colors.is_empty() {
        return Mesh { positions, normals, colors, triangles, ..Mesh::default() };
    }
    // Face colours: three vertices of their own per triangle.
    let corners = triangles.len() * 3;
    let (mut p, mut n, mut c) = (Vec::with_capacity(corners), Vec::with_capacity(corners), Vec::with_capacity(corners));
    for (tri, &colour) in triangles.iter().zip(&triangle_colors) {
        for &i in tri {
            p.push(positions[i as usize]);
            n.push(normals[i as usize]);
            c.push(colour);
        }
    }
    let triangles = (0..triangles.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    Mesh { positions: p, normals: n, colors: c, triangles, ..Mesh::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(data: &[u8]) -> (Result<Mesh, String>, Vec<String>) {
        let mut warnings = Vec::new();
        let result = parse(data, &mut |w| warnings.push(w)).map_err(|p| p.into_error(Path::new("m.ply")).to_string());
        (result, warnings)
    }

    fn ok(data: &[u8]) -> Mesh {
        let (mesh, warnings) = read(data);
        assert!(warnings.is_empty(), "{warnings:?}");
        let mesh = mesh.unwrap();
        mesh.validate().unwrap();
        mesh
    }

    fn err(data: &[u8]) -> String {
        read(data).0.unwrap_err()
    }

    const SQUARE_ASCII: &str = "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\n\
        property float x\nproperty float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

    #[test]
    fn ascii_square_is_fanned_into_two_triangles() {
        let m = ok(SQUARE_ASCII.as_bytes());
        assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        // Counter-clockwise in z = 0 seen from +z: generated normals are +Z.
        assert_eq!(m.normals, vec![Vec3::Z; 4]);
        assert!(m.colors.is_empty());
    }

    /// A binary file: the header, then the records written by hand with
    /// `to_le_bytes` / `to_be_bytes`.
    fn binary(big: bool, header_rest: &str, body: &[u8]) -> Vec<u8> {
        let format = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut out = format!("ply\nformat {format} 1.0\n{header_rest}end_header\n").into_bytes();
        out.extend_from_slice(body);
        out
    }

    struct Bytes(Vec<u8>, bool);
    impl Bytes {
        fn f32(mut self, v: f32) -> Self {
            self.0.extend(if self.1 { v.to_be_bytes() } else { v.to_le_bytes() });
            self
        }
        fn f64(mut self, v: f64) -> Self {
            self.0.extend(if self.1 { v.to_be_bytes() } else { v.to_le_bytes() });
            self
        }
        fn u8(mut self, v: u8) -> Self {
            self.0.push(v);
            self
        }
        fn i32(mut self, v: i32) -> Self {
            self.0.extend(if self.1 { v.to_be_bytes() } else { v.to_le_bytes() });
            self
        }
        fn u16(mut self, v: u16) -> Self {
            self.0.extend(if self.1 { v.to_be_bytes() } else { v.to_le_bytes() });
            self
        }
    }

    /// A triangle with normals (double), uchar colours with alpha, texture
    /// coordinates, an extra `confidence` property and a list on each
    /// vertex, faces with `uint16` counts and an extra list and scalar, and
    /// an `edge` element between vertices and faces (a list, so skipped
    /// record by record).
    fn rich(big: bool) -> Vec<u8> {
        let header = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
            property double nx\nproperty double ny\nproperty double nz\nproperty uchar red\n\
            property uchar green\nproperty uchar blue\nproperty uchar alpha\nproperty float u\n\
            property float v\nproperty float confidence\nproperty list uchar int extra\n\
            element edge 1\nproperty list uchar int ends\nproperty uchar flags\n\
            element face 1\nproperty uchar flags\nproperty list ushort int vertex_index\n\
            property list uchar float weights\n";
        let mut b = Bytes(Vec::new(), big);
        let pts = [[0.0f32, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        for (i, p) in pts.iter().enumerate() {
            b = b.f32(p[0]).f32(p[1]).f32(p[2]).f64(0.0).f64(0.0).f64(3.0);
            b = b.u8(255).u8(51 * i as u8).u8(0).u8(128).f32(0.25).f32(0.75).f32(1.0);
            b = b.u8(2).i32(7).i32(8);
        }
        b = b.u8(2).i32(0).i32(1).u8(9);
        b = b.u8(1).u16(3).i32(0).i32(1).i32(2).u8(1).f32(0.5);
        binary(big, header, &b.0)
    }

    #[test]
    fn binary_both_endians_read_every_property_kind() {
        for big in [false, true] {
            let m = ok(&rich(big));
            assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0)]);
            assert_eq!(m.normals, vec![Vec3::Z; 3], "file normals renormalized");
            assert_eq!(m.colors[1], Vec3::new(1.0, 51.0 / 255.0, 0.0));
            assert_eq!(m.colors[2], Vec3::new(1.0, 102.0 / 255.0, 0.0));
            assert_eq!(m.triangles, vec![[0, 1, 2]]);
        }
    }

    #[test]
    fn face_colours_unshare_the_vertices() {
        let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
            property float z\nelement face 2\nproperty list uchar uint vertex_indices\n\
            property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n\
            0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 0 255\n";
        let m = ok(text.as_bytes());
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(m.positions[3..], [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        assert_eq!(m.colors[..3], [Vec3::X; 3]);
        assert_eq!(m.colors[3..], [Vec3::Z; 3]);
        assert_eq!(m.normals, vec![Vec3::Z; 6]);
    }

    #[test]
    fn float_colours_are_used_as_given() {
        let text = SQUARE_ASCII
            .replace(
                "property float z\n",
                "property float z\nproperty float red\nproperty float green\nproperty float blue\n",
            )
            .replace("0 0 0\n1 0 0\n1 1 0\n0 1 0\n", "0 0 0 0.5 0.25 1\n1 0 0 0 0 0\n1 1 0 1 1 1\n0 1 0 0.1 0.2 0.3\n");
        let m = ok(text.as_bytes());
        assert_eq!(m.colors[0], Vec3::new(0.5, 0.25, 1.0));
        assert_eq!(m.colors[3], Vec3::new(0.1, 0.2, 0.3));
    }

    #[test]
    fn small_header_defects_read_with_warnings() {
        let crlf = SQUARE_ASCII.replace('\n', "\r\n").replace("format ascii 1.0", "format ascii 1.0  ");
        let (mesh, warnings) = read(crlf.as_bytes());
        assert_eq!(mesh.unwrap().triangles.len(), 2);
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0].contains("\\r\\n"), "{warnings:?}");
        assert!(warnings[1].contains("blanks"), "{warnings:?}");

        let no_version = SQUARE_ASCII.replace("format ascii 1.0", "format ascii\n\nobj_info from a scanner");
        let (mesh, warnings) = read(no_version.as_bytes());
        assert_eq!(mesh.unwrap().triangles.len(), 2);
        assert_eq!(warnings, ["line 2: `format` without a version; read as 1.0", "blank lines in the header; ignored"]);

        // A binary body after `end_header\r\n` starts after the `\n`.
        let mut data = rich(false);
        let text = String::from_utf8_lossy(&data[..data.windows(11).position(|w| w == b"end_header\n").unwrap()])
            .replace('\n', "\r\n");
        let body = data.split_off(text.len() - text.matches('\r').count() + 11);
        let mut crlf_binary = text.into_bytes();
        crlf_binary.extend_from_slice(b"end_header\r\n");
        crlf_binary.extend_from_slice(&body);
        let (mesh, warnings) = read(&crlf_binary);
        assert_eq!(mesh.unwrap().positions[1], Vec3::new(2.0, 0.0, 0.0));
        assert_eq!(warnings.len(), 1);
    }

    #[test]
    fn lying_headers_are_one_error_naming_the_place() {
        // More vertices declared than given: the fifth vertex reads `4 0 1`
        // of the face line, then the face's list runs out at that line.
        let more = SQUARE_ASCII.replace("element vertex 4", "element vertex 5");
        assert_eq!(
            err(more.as_bytes()),
            "m.ply: ply: face 0: the file ends at line 15, but the header declares 1 face records"
        );
        // Fewer: the face line is read as a vertex, and no face remains.
        let fewer = SQUARE_ASCII.replace("element vertex 4", "element vertex 3");
        assert_eq!(err(fewer.as_bytes()), "m.ply: ply: no triangles (1 faces)");

        let out_of_range = SQUARE_ASCII.replace("4 0 1 2 3", "4 0 1 2 4");
        assert_eq!(
            err(out_of_range.as_bytes()),
            "m.ply: ply: face 0 (line 15): vertex index 4 out of range (4 vertices)"
        );
        let negative = SQUARE_ASCII.replace("4 0 1 2 3", "3 0 -1 2");
        assert_eq!(err(negative.as_bytes()), "m.ply: ply: face 0 (line 15): vertex index -1 out of range (4 vertices)");
        let not_a_number = SQUARE_ASCII.replace("1 1 0", "1 one 0");
        assert_eq!(err(not_a_number.as_bytes()), "m.ply: ply: vertex 2 (line 13): `one` is not a number");

        // Truncated binary bodies: the byte offset where the data ends. Each
        // vertex is 12 + 24 + 4 + 8 + 4 + 9 = 61 bytes, the edge 10, the face 20.
        let full = rich(false);
        let body = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(full.len(), body + 3 * 61 + 10 + 20);
        let cut = |n: usize| err(&full[..full.len() - n]);
        assert_eq!(
            cut(30),
            format!("m.ply: ply: edge 0: the file ends at byte {}, but the header declares 1 edge records", body + 183)
        );
        // The face's last float, 4 bytes, loses one: it starts at byte 16 of the face.
        assert_eq!(
            cut(1),
            format!("m.ply: ply: face 0: the file ends at byte {}, but the header declares 1 face records", body + 209)
        );
        // Inside the second vertex's normal (bytes 12..36 of it): its nx is read,
        // ny is cut.
        assert_eq!(
            err(&full[..body + 61 + 12 + 8 + 3]),
            format!(
                "m.ply: ply: vertex 1: the file ends at byte {}, but the header declares 3 vertex records",
                body + 61 + 20
            )
        );
        // An index out of range in a binary face names the face and the byte
        // after the bad index.
        let mut bad = full.clone();
        let third_index = body + 183 + 10 + 3 + 8;
        bad[third_index..third_index + 4].copy_from_slice(&3i32.to_le_bytes());
        assert_eq!(
            err(&bad),
            format!("m.ply: ply: face 0 (byte {}): vertex index 3 out of range (3 vertices)", third_index + 4)
        );
    }

    #[test]
    fn bad_headers_name_their_line() {
        assert_eq!(err(b"solid x\n"), "m.ply:1: not a PLY file (the first line must be `ply`)");
        assert_eq!(err(b"ply\nformat ascii 1.0\nelement vertex 1\n"), "m.ply:4: the header has no `end_header` line");
        assert_eq!(
            err(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
            "m.ply:3: `property` before any `element`"
        );
        assert_eq!(
            err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n"),
            "m.ply:4: unknown type `real`"
        );
        assert_eq!(
            err(b"ply\nformat binary 1.0\nend_header\n"),
            "m.ply:2: format `binary`: expected ascii, binary_little_endian or binary_big_endian"
        );
        assert_eq!(
            err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n"),
            "m.ply: ply: no triangles (the header declares no `face` element: a point cloud?)"
        );
        let empty = SQUARE_ASCII.replace("element face 1", "element face 0").replace("4 0 1 2 3\n", "");
        assert_eq!(err(empty.as_bytes()), "m.ply: ply: no triangles (0 faces)");
    }
}
