//! The objects of a dataset: a folder (recursively, every mesh file glint
//! reads), a glob (`*` and `?` within a name, `**` for any number of
//! folders), a manifest (`.csv` with a header naming `path` and optionally
//! `id`, fields quoted as RFC 4180 has them where they hold commas or
//! quotes; `.jsonl` with one `{"path": ..., "id": ...}` per line; paths
//! relative to the manifest's folder), or one mesh file.
//!
//! An object's id names its folder under OUT: the manifest's `id`, else its
//! path relative to the folder (or the glob's fixed prefix) without the
//! extension, folder separators as `_`. Objects are sorted by id; two with
//! one id are an error.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::scene::is_model_file;

/// One object to render.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceObject {
    /// Its folder's name under OUT.
    pub id: String,
    /// The mesh file.
    pub path: PathBuf,
}

/// The objects `source` names (see the module doc), sorted by id.
pub fn collect(source: &str) -> Result<Vec<SourceObject>> {
    let path = Path::new(source);
    let mut objects = if source.contains(['*', '?']) {
        glob(source)?
    } else if path.is_dir() {
        let mut files = Vec::new();
        walk(path, &mut files)?;
        files.into_iter().map(|f| object_under(path, f)).collect()
    } else if !path.exists() {
        return Err(Error::NotFound { path: path.to_path_buf() });
    } else if has_extension(path, "csv") {
        manifest_csv(path)?
    } else if has_extension(path, "jsonl") {
        manifest_jsonl(path)?
    } else if is_model_file(path) {
        vec![object_under(path.parent().unwrap_or(Path::new("")), path.to_path_buf())]
    } else {
        return Err(Error::Field {
            path: Some(path.to_path_buf()),
            field: "source".into(),
            message: "is not a folder, a glob, a manifest (.csv, .jsonl) or a mesh file".into(),
        });
    };
    if objects.is_empty() {
        return Err(Error::Field {
            path: Some(path.to_path_buf()),
            field: "source".into(),
            message: "names no mesh file (.obj .ply .stl .gltf .glb)".into(),
        });
    }
    objects.sort_by(|a, b| a.id.cmp(&b.id));
    for pair in objects.windows(2) {
        if pair[0].id == pair[1].id {
            return Err(Error::field(
                "id",
                format!(
                    "{} and {} have the same id '{}'; give them ids in a manifest",
                    pair[0].path.display(),
                    pair[1].path.display(),
                    pair[0].id
                ),
            ));
        }
    }
    Ok(objects)
}

/// The rule for an id: not empty, no folder separator, not starting with
/// a dot, at most 200 bytes.
pub fn validate_id(id: &str) -> std::result::Result<(), String> {
    if id.is_empty() || id.len() > 200 || id.starts_with('.') || id.contains(['/', '\\', '\0']) {
        return Err(format!("id '{id}' must be 1 to 200 bytes, not start with '.', and have no '/' or '\\'"));
    }
    Ok(())
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

fn object_under(root: &Path, path: PathBuf) -> SourceObject {
    let relative = path.strip_prefix(root).unwrap_or(&path).with_extension("");
    let id: Vec<String> = relative.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    SourceObject { id: id.join("_"), path }
}

/// Every mesh file under `dir`, recursively (symbolic links to folders are
/// not followed).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|err| Error::io(dir, &err))?;
    for entry in entries {
        let entry = entry.map_err(|err| Error::io(dir, &err))?;
        let path = entry.path();
        let kind = entry.file_type().map_err(|err| Error::io(&path, &err))?;
        if kind.is_dir() {
            walk(&path, out)?;
        } else if is_model_file(&path) && path.is_file() {
            out.push(path);
        }
    }
    Ok(())
}

/// `*` any characters of one name, `?` one character.
fn name_matches(pattern: &[char], name: &[char]) -> bool {
    match pattern.split_first() {
        None => name.is_empty(),
        Some(('*', rest)) => (0..=name.len()).any(|i| name_matches(rest, &name[i..])),
        Some(('?', rest)) => !name.is_empty() && name_matches(rest, &name[1..]),
        Some((c, rest)) => name.first() == Some(c) && name_matches(rest, &name[1..]),
    }
}

/// Path components against pattern components, `**` any number of them.
fn path_matches(pattern: &[String], path: &[String]) -> bool {
    match pattern.split_first() {
        None => path.is_empty(),
        Some((p, rest)) if p == "**" => (0..=path.len()).any(|i| path_matches(rest, &path[i..])),
        Some((p, rest)) => {
            let p: Vec<char> = p.chars().collect();
            path.first().is_some_and(|n| name_matches(&p, &n.chars().collect::<Vec<_>>()))
                && path_matches(rest, &path[1..])
        }
    }
}

fn glob(pattern: &str) -> Result<Vec<SourceObject>> {
    let parts: Vec<&str> = pattern.split('/').collect();
    let fixed = parts.iter().take_while(|p| !p.contains(['*', '?'])).count();
    let root = if fixed == 0 { PathBuf::from(".") } else { PathBuf::from(parts[..fixed].join("/")) };
    let root = if root.as_os_str().is_empty() { PathBuf::from("/") } else { root };
    let rest: Vec<String> = parts[fixed..].iter().map(|s| s.to_string()).collect();
    if !root.is_dir() {
        return Err(Error::NotFound { path: root });
    }
    let mut files = Vec::new();
    walk(&root, &mut files)?;
    let mut objects = Vec::new();
    for f in files {
        let relative: Vec<String> = f
            .strip_prefix(&root)
            .unwrap_or(&f)
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        if path_matches(&rest, &relative) {
            objects.push(object_under(&root, f));
        }
    }
    Ok(objects)
}

fn manifest_error(path: &Path, line: usize, message: String) -> Error {
    Error::Syntax { path: path.to_path_buf(), line, message }
}

fn manifest_object(manifest: &Path, line: usize, file: &str, id: Option<&str>) -> Result<SourceObject> {
    if file.is_empty() {
        return Err(manifest_error(manifest, line, "path is empty".into()));
    }
    let base = manifest.parent().unwrap_or(Path::new(""));
    let path = base.join(file);
    let object = match id {
        Some(id) => SourceObject { id: id.to_string(), path },
        None => object_under(base, path),
    };
    validate_id(&object.id).map_err(|message| manifest_error(manifest, line, message))?;
    Ok(object)
}

fn read_manifest(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|err| Error::io(path, &err))
}

fn manifest_csv(path: &Path) -> Result<Vec<SourceObject>> {
    let text = read_manifest(path)?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Ok(Vec::new());
    };
    let columns = csv_fields(header).map_err(|message| manifest_error(path, 1, message))?;
    let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
    if let Some(unknown) = columns.iter().find(|c| !matches!(**c, "path" | "id")) {
        return Err(manifest_error(path, 1, format!("unknown column '{unknown}'; the columns are path and id")));
    }
    let Some(path_column) = columns.iter().position(|c| *c == "path") else {
        return Err(manifest_error(path, 1, "the header names no 'path' column".into()));
    };
    let id_column = columns.iter().position(|c| *c == "id");
    let mut objects = Vec::new();
    for (index, line) in lines {
        let fields = csv_fields(line).map_err(|message| manifest_error(path, index + 1, message))?;
        if fields.len() != columns.len() {
            return Err(manifest_error(
                path,
                index + 1,
                format!("has {} fields, the header {}", fields.len(), columns.len()),
            ));
        }
        objects.push(manifest_object(path, index + 1, &fields[path_column], id_column.map(|c| fields[c].as_str()))?);
    }
    Ok(objects)
}

/// The fields of one CSV record on one line, as RFC 4180 writes them (and
/// Python's `csv`, pandas and spreadsheets do): separated by commas; a
/// field in double quotes may hold commas, and a doubled quote stands for
/// one. Unquoted fields are trimmed of spaces around them, quoted ones keep
/// theirs. A record cannot span lines here (no path has a line break).
fn csv_fields(line: &str) -> std::result::Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
        let field = if chars.next_if_eq(&'"').is_some() {
            let mut field = String::new();
            loop {
                match chars.next() {
                    Some('"') if chars.next_if_eq(&'"').is_some() => field.push('"'),
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => return Err(format!("field {} opens a quote it never closes", fields.len() + 1)),
                }
            }
            while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
            if !matches!(chars.peek(), None | Some(',')) {
                return Err(format!("field {} has text after its closing quote", fields.len() + 1));
            }
            field
        } else {
            let mut field = String::new();
            while let Some(c) = chars.next_if(|c| *c != ',') {
                if c == '"' {
                    return Err(format!("field {} has a quote inside an unquoted field", fields.len() + 1));
                }
                field.push(c);
            }
            field.trim_end().to_string()
        };
        fields.push(field);
        if chars.next().is_none() {
            return Ok(fields);
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestLine {
    path: String,
    id: Option<String>,
}

fn manifest_jsonl(path: &Path) -> Result<Vec<SourceObject>> {
    let text = read_manifest(path)?;
    let mut objects = Vec::new();
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let entry: ManifestLine =
            serde_json::from_str(line).map_err(|err| manifest_error(path, index + 1, err.to_string()))?;
        objects.push(manifest_object(path, index + 1, &entry.path, entry.id.as_deref())?);
    }
    Ok(objects)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chars(s: &str) -> Vec<char> {
        s.chars().collect()
    }

    #[test]
    fn glob_patterns_match_names_and_folders() {
        assert!(name_matches(&chars("*.obj"), &chars("a.obj")));
        assert!(name_matches(&chars("a?c.ply"), &chars("abc.ply")));
        assert!(!name_matches(&chars("*.obj"), &chars("a.ply")));
        let p = |s: &str| s.split('/').map(String::from).collect::<Vec<_>>();
        assert!(path_matches(&p("**/*.glb"), &p("x.glb")));
        assert!(path_matches(&p("**/*.glb"), &p("a/b/x.glb")));
        assert!(!path_matches(&p("*/*.glb"), &p("a/b/x.glb")));
        assert!(path_matches(&p("a/*/x.glb"), &p("a/b/x.glb")));
    }

    #[test]
    fn csv_fields_follow_rfc_4180() {
        let f = |s: &str| csv_fields(s).unwrap();
        assert_eq!(f("path,id"), ["path", "id"]);
        assert_eq!(f(" a.obj , x "), ["a.obj", "x"]);
        assert_eq!(f(r#""my chair, v2.obj",chair"#), ["my chair, v2.obj", "chair"]);
        assert_eq!(f(r#""say ""hi"".obj", "b""#), [r#"say "hi".obj"#, "b"]);
        assert_eq!(f(r#"" padded ",x"#), [" padded ", "x"]);
        assert_eq!(f("a,,b"), ["a", "", "b"]);
        assert_eq!(f("a,"), ["a", ""]);
        assert_eq!(f(r#""""#), [""]);
        for (bad, why) in [
            (r#""open.obj,x"#, "field 1 opens a quote"),
            (r#"a,"b"c"#, "field 2 has text after its closing quote"),
            (r#"a"b,c"#, "field 1 has a quote inside"),
        ] {
            let err = csv_fields(bad).unwrap_err();
            assert!(err.starts_with(why), "{bad}: {err}");
        }
    }

    #[test]
    fn quoted_manifest_paths_with_commas_resolve() {
        let dir = std::env::temp_dir().join(format!("glint-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a, b.obj"), "v 0 0 0\n").unwrap();
        let manifest = dir.join("m.csv");
        std::fs::write(&manifest, "path,id\n\"a, b.obj\",ab\n").unwrap();
        let objects = manifest_csv(&manifest).unwrap();
        assert_eq!(objects, [SourceObject { id: "ab".into(), path: dir.join("a, b.obj") }]);
        std::fs::write(&manifest, "path,id\n\"a, b.obj,ab\n").unwrap();
        let err = manifest_csv(&manifest).unwrap_err().to_string();
        assert!(err.contains("m.csv:2") && err.contains("never closes"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn ids_are_checked() {
        assert!(validate_id("chair_01").is_ok());
        for bad in ["", ".hidden", "a/b", "a\\b"] {
            assert!(validate_id(bad).is_err(), "{bad}");
        }
    }
}
