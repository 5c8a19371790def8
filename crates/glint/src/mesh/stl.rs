//! STL meshes: ascii and binary.
//!
//! Design rule: the file's size decides its encoding, not its first word.
//! Binary STL has an 80-byte header, a triangle count `n` and `50 n` bytes
//! of triangles; many binary writers start the header with `solid`, so a
//! file of exactly `84 + 50 n` bytes is binary whatever its header says.
//! Anything else that starts with `solid` is ascii; every `solid ...
//! endsolid` block of it is read (several bodies in one file are common in
//! CAD exports), merged into one mesh.
//!
//! Shading: STL lists independent triangles, so by default every triangle
//! has three vertices of its own, all with the facet normal the file gives
//! (renormalized): flat shading. Where the facet normal is zero or not
//! finite, the triangle's geometric normal (right-hand rule) is used, and a
//! degenerate triangle without either gets +Y. For smooth shading, weld and
//! re-normal the mesh afterwards with [`super::normals::smooth_normals`]
//! (the scene key and Python's `smooth`). The 2-byte attribute of binary
//! triangles (colour in some writers' dialects) is ignored.

use std::path::Path;

use glam::Vec3;

use super::normals::face_normal;
use super::Mesh;
use crate::error::{Error, Result};

/// Load an STL file into one triangle mesh (flat shaded). `warn` receives
/// one line per tolerated defect (without the file name). See the module
/// documentation.
pub fn load(path: &Path, warn: &mut dyn FnMut(String)) -> Result<Mesh> {
    let data = std::fs::read(path).map_err(|err| Error::io(path, &err))?;
    parse(&data, warn).map_err(|problem| match problem {
        Problem::Line(line, message) => Error::Syntax { path: path.to_path_buf(), line, message },
        Problem::File(message) => Error::Field { path: Some(path.to_path_buf()), field: "stl".into(), message },
    })
}

#[derive(Debug)]
enum Problem {
    Line(usize, String),
    File(String),
}

fn starts_with_solid(data: &[u8]) -> bool {
    let start = data.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(data.len());
    data[start..].get(..5).is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
}

fn parse(data: &[u8], warn: &mut dyn FnMut(String)) -> Result<Mesh, Problem> {
    let declared = data.get(80..84).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64);
    let binary_size = declared.map(|n| 84 + 50 * n);
    if binary_size == Some(data.len() as u64) {
        return binary(data, declared.unwrap_or(0) as usize);
    }
    // Text has no NUL bytes; a binary file of the wrong size usually has.
    let looks_binary = data[..data.len().min(1024)].contains(&0);
    if starts_with_solid(data) && !looks_binary {
        return ascii(data, warn);
    }
    match (declared, binary_size) {
        (Some(n), Some(size)) if size < data.len() as u64 => {
            warn(format!(
                "binary STL with {} bytes after its {n} triangles (84 + 50 x {n} = {size} bytes); ignored",
                data.len() as u64 - size
            ));
            binary(data, n as usize)
        }
        (Some(n), Some(size)) => {
            let complete = (data.len() - 84) / 50;
            Err(Problem::File(format!(
                "binary STL: the header declares {n} triangles (84 + 50 x {n} = {size} bytes), but the file \
                 has {} bytes: it ends inside triangle {complete} (byte {})",
                data.len(),
                84 + 50 * complete
            )))
        }
        _ => Err(Problem::File(format!(
            "not an STL file: {} bytes, too short for a binary STL (84 bytes at least), and not ascii (it does \
             not start with `solid`)",
            data.len()
        ))),
    }
}

/// The normal a corner gets: the file's facet normal, else the geometric one.
fn facet_normal(given: Vec3, corners: [Vec3; 3]) -> Vec3 {
    let n = if given.is_finite() { given.normalize_or_zero() } else { Vec3::ZERO };
    if n != Vec3::ZERO {
        return n;
    }
    let geometric = face_normal(corners[0], corners[1], corners[2]);
    if geometric == Vec3::ZERO {
        Vec3::Y
    } else {
        geometric
    }
}

/// An empty mesh with room for `n` flat triangles.
fn with_room(n: usize) -> Mesh {
    Mesh {
        positions: Vec::with_capacity(3 * n),
        normals: Vec::with_capacity(3 * n),
        triangles: Vec::with_capacity(n),
        ..Mesh::default()
    }
}

fn push_triangle(mesh: &mut Mesh, corners: [Vec3; 3], normal: Vec3) {
    let first = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&corners);
    let n = facet_normal(normal, corners);
    mesh.normals.extend_from_slice(&[n, n, n]);
    mesh.triangles.push([first, first + 1, first + 2]);
}

fn binary(data: &[u8], n: usize) -> Result<Mesh, Problem> {
    if n == 0 {
        return Err(Problem::File("no triangles (a binary STL that declares 0 triangles)".into()));
    }
    if n > (u32::MAX / 3) as usize {
        return Err(Problem::File(format!("{n} triangles: more than glint's limit of {}", u32::MAX / 3)));
    }
    let mut mesh = with_room(n);
    for (t, record) in data[84..84 + 50 * n].chunks_exact(50).enumerate() {
        let f = |i: usize| f32::from_le_bytes([record[4 * i], record[4 * i + 1], record[4 * i + 2], record[4 * i + 3]]);
        let normal = Vec3::new(f(0), f(1), f(2));
        let corners = [Vec3::new(f(3), f(4), f(5)), Vec3::new(f(6), f(7), f(8)), Vec3::new(f(9), f(10), f(11))];
        if let Some(p) = corners.iter().find(|p| !p.is_finite()) {
            return Err(Problem::File(format!("triangle {t} (byte {}): vertex {p} is not finite", 84 + 50 * t)));
        }
        push_triangle(&mut mesh, corners, normal);
    }
    Ok(mesh)
}

/// The open facet of an ascii file.
struct Facet {
    line: usize,
    normal: Vec3,
    vertices: Vec<Vec3>,
}

fn ascii(data: &[u8], warn: &mut dyn FnMut(String)) -> Result<Mesh, Problem> {
    let mut mesh = with_room(data.len() / 250);
    let mut solid: Option<usize> = None;
    let mut solids = 0;
    let mut facet: Option<Facet> = None;
    let mut unclosed = 0;
    let mut number = 0;
    for raw in data.split(|&b| b == b'\n') {
        number += 1;
        let mut words = raw.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty());
        let Some(keyword) = words.next() else { continue };
        let is = |name: &str| keyword.eq_ignore_ascii_case(name.as_bytes());
        let bad = |message: String| Err(Problem::Line(number, message));
        let numbers = |words: &mut dyn Iterator<Item = &[u8]>, what: &str| -> Result<Vec3, Problem> {
            let mut v = [0.0f32; 3];
            for slot in &mut v {
                let Some(word) = words.next() else {
                    return Err(Problem::Line(number, format!("`{what}` needs 3 numbers")));
                };
                let text = String::from_utf8_lossy(word);
                *slot = text.parse().map_err(|_| Problem::Line(number, format!("`{text}` is not a number")))?;
            }
            if words.next().is_some() {
                return Err(Problem::Line(number, format!("`{what}` takes 3 numbers")));
            }
            Ok(Vec3::from(v))
        };
        if is("solid") {
            if solid.is_some() {
                unclosed += 1;
            }
            if let Some(f) = &facet {
                return bad(format!("`solid` inside the facet of line {}", f.line));
            }
            solid = Some(number);
            solids += 1;
        } else if is("endsolid") {
            if let Some(f) = &facet {
                return bad(format!("`endsolid` inside the facet of line {} (no `endfacet`)", f.line));
            }
            if solid.is_none() {
                return bad("`endsolid` without `solid`".into());
            }
            solid = None;
        } else if solid.is_none() {
            return bad(format!("`{}` outside a `solid` block", String::from_utf8_lossy(keyword)));
        } else if is("facet") {
            if let Some(f) = &facet {
                return bad(format!("`facet` inside the facet of line {} (no `endfacet`)", f.line));
            }
            let normal = match words.next() {
                Some(w) if w.eq_ignore_ascii_case(b"normal") => numbers(&mut words, "facet normal")?,
                None => Vec3::ZERO,
                Some(_) => return bad("expected `facet normal NX NY NZ`".into()),
            };
            facet = Some(Facet { line: number, normal, vertices: Vec::with_capacity(3) });
        } else if is("outer") || is("endloop") {
            // `outer loop` and `endloop` group a facet's vertices; nothing to keep.
        } else if is("vertex") {
            let p = numbers(&mut words, "vertex")?;
            if !p.is_finite() {
                return bad(format!("vertex {p} is not finite"));
            }
            match &mut facet {
                Some(f) => f.vertices.push(p),
                None => return bad("`vertex` outside a facet".into()),
            }
        } else if is("endfacet") {
            let Some(f) = facet.take() else { return bad("`endfacet` without `facet`".into()) };
            if f.vertices.len() < 3 {
                return bad(format!("the facet of line {} has {} vertices; a facet needs 3", f.line, f.vertices.len()));
            }
            // Polygons (some writers) are split into triangle fans.
            for k in 1..f.vertices.len() - 1 {
                push_triangle(&mut mesh, [f.vertices[0], f.vertices[k], f.vertices[k + 1]], f.normal);
            }
            if mesh.triangles.len() > (u32::MAX / 3) as usize {
                return bad(format!("more than glint's limit of {} triangles", u32::MAX / 3));
            }
        } else {
            return bad(format!("unknown STL statement `{}`", String::from_utf8_lossy(keyword)));
        }
    }
    if let Some(f) = facet {
        return Err(Problem::Line(f.line, "the file ends inside this facet (no `endfacet`)".into()));
    }
    if solid.is_some() {
        unclosed += 1;
    }
    if unclosed > 0 {
        warn(format!("{unclosed} of {solids} `solid` blocks have no `endsolid`; read to the next block or the end"));
    }
    if mesh.triangles.is_empty() {
        return Err(Problem::File(format!("no triangles (an ascii STL with {solids} empty `solid` blocks)")));
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(data: &[u8]) -> (Result<Mesh, String>, Vec<String>) {
        let mut warnings = Vec::new();
        let result = parse(data, &mut |w| warnings.push(w)).map_err(|p| match p {
            Problem::Line(line, m) => format!("{line}: {m}"),
            Problem::File(m) => m,
        });
        (result, warnings)
    }

    fn ok(data: &[u8]) -> Mesh {
        let (mesh, warnings) = read(data);
        assert!(warnings.is_empty(), "{warnings:?}");
        let mesh = mesh.unwrap();
        mesh.validate().unwrap();
        mesh
    }

    /// A binary STL written field by field: header, count, then per
    /// triangle normal, three corners and the attribute.
    fn binary_file(header: &[u8], triangles: &[([f32; 3], [[f32; 3]; 3])]) -> Vec<u8> {
        let mut out = vec![b' '; 80];
        out[..header.len()].copy_from_slice(header);
        out.extend((triangles.len() as u32).to_le_bytes());
        for (n, corners) in triangles {
            for v in n.iter().chain(corners.iter().flatten()) {
                out.extend(v.to_le_bytes());
            }
            out.extend([0u8, 0]);
        }
        out
    }

    const TWO: [([f32; 3], [[f32; 3]; 3]); 2] = [
        ([0.0, 0.0, 2.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        // A zero normal: the geometric one, (1,0,0) x (0,0,1) = (0,-1,0).
        ([0.0, 0.0, 0.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    ];

    #[test]
    fn binary_gives_flat_triangles_with_facet_or_geometric_normals() {
        for header in [&b"made by hand"[..], b"solid but binary: the size decides"] {
            let m = ok(&binary_file(header, &TWO));
            assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
            assert_eq!(m.positions[5], Vec3::Z);
            assert_eq!(m.normals, vec![Vec3::Z, Vec3::Z, Vec3::Z, -Vec3::Y, -Vec3::Y, -Vec3::Y]);
        }
    }

    #[test]
    fn binary_size_mismatches() {
        let full = binary_file(b"x", &TWO);
        let (m, w) = read(&[&full[..], b"pad"].concat());
        assert_eq!(m.unwrap().triangles.len(), 2);
        assert_eq!(w, ["binary STL with 3 bytes after its 2 triangles (84 + 50 x 2 = 184 bytes); ignored"]);
        assert_eq!(
            read(&full[..150]).0.unwrap_err(),
            "binary STL: the header declares 2 triangles (84 + 50 x 2 = 184 bytes), but the file has 150 bytes: \
             it ends inside triangle 1 (byte 134)"
        );
        assert_eq!(
            read(&binary_file(b"solid empty", &[])).0.unwrap_err(),
            "no triangles (a binary STL that declares 0 triangles)"
        );
        assert!(read(b"hello").0.unwrap_err().starts_with("not an STL file: 5 bytes"));
    }

    const ASCII: &str =
        "solid first\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      \
        vertex 0 1 0\n    endloop\n  endfacet\nendsolid first\n\
        SOLID second part\r\n FACET NORMAL 0 0 0\r\n OUTER LOOP\r\n VERTEX 0 0 0\r\n VERTEX 1 0 0\r\n \
        VERTEX 0 0 1e0\r\n ENDLOOP\r\n ENDFACET\r\nENDSOLID\r\n";

    #[test]
    fn ascii_reads_every_solid_block() {
        let m = ok(ASCII.as_bytes());
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.positions[5], Vec3::Z);
        assert_eq!(m.normals, vec![Vec3::Z, Vec3::Z, Vec3::Z, -Vec3::Y, -Vec3::Y, -Vec3::Y]);
    }

    #[test]
    fn ascii_defects_name_their_line() {
        let err = |text: &str| read(text.as_bytes()).0.unwrap_err();
        assert_eq!(err(&ASCII.replace("vertex 1 0 0", "vertex 1 0")), "5: `vertex` needs 3 numbers");
        assert_eq!(err(&ASCII.replace("vertex 1 0 0", "vertex 1 zero 0")), "5: `zero` is not a number");
        assert_eq!(err(&ASCII.replace("  endfacet\n", "")), "8: `endsolid` inside the facet of line 2 (no `endfacet`)");
        assert_eq!(
            err(&ASCII.replace("      vertex 0 1 0\n", "")),
            "7: the facet of line 2 has 2 vertices; a facet needs 3"
        );
        assert_eq!(err(&ASCII.replace("outer loop", "outer lop\n banana")), "4: unknown STL statement `banana`");
        assert_eq!(
            err("solid a\nendsolid a\nsolid b\nendsolid\n"),
            "no triangles (an ascii STL with 2 empty `solid` blocks)"
        );
        assert_eq!(
            err("solid a\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n"),
            "2: the file ends inside this facet (no `endfacet`)"
        );
        let (m, w) = read(ASCII.replace("endsolid first\n", "").as_bytes());
        assert_eq!(m.unwrap().triangles.len(), 2);
        assert_eq!(w, ["1 of 2 `solid` blocks have no `endsolid`; read to the next block or the end"]);
    }
}
