//! Writing frames to PNG, EXR and NPY files.
//!
//! The format follows the file's extension: `.png` (8- or 16-bit integers,
//! for looking at), `.exr` (32-bit float, values kept exactly) and `.npy`
//! (32-bit float, NumPy's array file, values kept exactly).
//!
//! Design rule: a target file is either left untouched or replaced by a
//! complete new file, never by a partly written one. Every write goes to a
//! temporary file in the target's directory (so that the final `rename` stays
//! on one file system and is atomic), is flushed and synced, and only then
//! renamed over the target; on any error the temporary file is removed. The
//! extension is checked by [`check_extension`] before a caller spends time
//! rendering, so that a typo in the output name costs nothing.

mod exr;
mod npy;
mod png;

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::frame::{Aov, Frame};

/// How hard a PNG is compressed (the `png` crate's levels). The pixels are
/// the same at every level (PNG is lossless) and each level's bytes are the
/// same from run to run; only the file size and the time to write it
/// differ. [`PngCompression::Fast`] (the `fdeflate` encoder, the `png`
/// crate's default) is what glint writes unless told; `balanced` and `best`
/// are zlib's default and best levels, about 2.8 times smaller files for a
/// 512x512 dataset view (docs/dataset.md measures them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PngCompression {
    /// fdeflate: fast, lighter compression (what every writer here uses
    /// unless told).
    #[default]
    Fast,
    /// zlib's default level.
    Balanced,
    /// zlib's best level: smallest files, slowest.
    Best,
}

crate::names::enum_names!(PngCompression {
    "fast" => PngCompression::Fast; "fdeflate: fast, larger files (the default)",
    "balanced" => PngCompression::Balanced; "zlib's default level",
    "best" => PngCompression::Best; "zlib's best level: smallest files, slowest",
});

/// The file formats glint writes, chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Exr,
    Npy,
}

/// The extensions [`check_extension`] accepts, as named in messages.
const ALLOWED: &str = ".png, .exr or .npy";

impl Format {
    /// The format of `path` by its extension (case-insensitive).
    fn of(path: &Path) -> Result<Format> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some("npy") => Ok(Format::Npy),
            Some(other) => Err(output_error(path, format!("unknown extension `.{other}`; use {ALLOWED}"))),
            None => Err(output_error(path, format!("no file extension; use {ALLOWED}"))),
        }
    }
}

fn output_error(path: &Path, message: String) -> Error {
    Error::Field { path: Some(path.to_path_buf()), field: "output".to_string(), message }
}

/// Fail unless `path` ends in `.png`, `.exr` or `.npy` (any case).
///
/// Call it before rendering: it needs nothing but the name.
pub fn check_extension(path: &Path) -> Result<()> {
    Format::of(path).map(|_| ())
}

/// Fail unless `path` has a known extension, is not a directory, and a file
/// can be created in its directory.
///
/// The checks a command-line tool makes before rendering, so that a bad
/// output name costs no render time. Creating a file is tried for real (a
/// temporary file, removed at once): permissions alone do not tell.
pub fn check_destination(path: &Path) -> Result<()> {
    check_extension(path)?;
    if path.is_dir() {
        return Err(Error::Io { path: path.to_path_buf(), message: "is a directory".to_string() });
    }
    let (temporary, file) = create_temporary(path)?;
    drop(file);
    std::fs::remove_file(&temporary).map_err(|err| Error::io(&temporary, &err))
}

/// Where the AOV `aov` of a picture written to `out` goes: `NAME.aov.EXT` in
/// the directory of `out`, with `NAME` = [`Aov::name`] and `EXT` the extension
/// of `out` (`renders/x.png` gives `renders/depth.aov.png`).
pub fn aov_path(out: &Path, aov: Aov) -> PathBuf {
    let file_name = match out.extension() {
        Some(extension) => format!("{}.aov.{}", aov.name(), extension.to_string_lossy()),
        None => format!("{}.aov", aov.name()),
    };
    out.with_file_name(file_name)
}

/// Write the colour of `frame` to `path`, in the format its extension names.
///
/// `.png`: 8-bit RGBA, rounded to nearest as [`Frame::rgba8`] does. `.exr`:
/// 32-bit float channels `R G B A`. `.npy`: a little-endian `float32` array of
/// shape `(height, width, 4)`. The file is replaced atomically.
pub fn write_color(path: &Path, frame: &Frame) -> Result<()> {
    write_color_with(path, frame, PngCompression::Fast)
}

/// [`write_color`] with a PNG compressed at `level`.
pub fn write_color_with(path: &Path, frame: &Frame, level: PngCompression) -> Result<()> {
    let format = Format::of(path)?;
    let (width, height) = frame_size(path, frame)?;
    check_values(path, "frame.color", frame.color.len(), (width, height, 4))?;
    let pixels = Pixels { width, height, names: &["R", "G", "B", "A"], data: &frame.color };
    match format {
        Format::Png => {
            let image = png::Image::rgba8(width, height, frame.try_rgba8()?);
            write_atomically(path, |out| png::write(out, &image, level))
        }
        Format::Exr => write_atomically(path, |out| exr::write(out, &pixels)),
        Format::Npy => write_atomically(path, |out| npy::write(out, &pixels)),
    }
}

/// Write the colour of `frame` to `path` as a 16-bit RGBA PNG: each value
/// clamped to [0, 1] and rounded to nearest of 65535 steps (as `.png` does
/// to 255). The file is replaced atomically.
pub fn write_color16(path: &Path, frame: &Frame) -> Result<()> {
    write_color16_with(path, frame, PngCompression::Fast)
}

/// [`write_color16`] compressed at `level`.
pub fn write_color16_with(path: &Path, frame: &Frame, level: PngCompression) -> Result<()> {
    if Format::of(path)? != Format::Png {
        return Err(Error::field("bit_depth", "16-bit colour is a PNG's; give the file a .png name").in_file(path));
    }
    let (width, height) = frame_size(path, frame)?;
    check_values(path, "frame.color", frame.color.len(), (width, height, 4))?;
    let image = png::Image::rgba16(width, height, &frame.color);
    write_atomically(path, |out| png::write(out, &image, level))
}

/// Write `frame`'s depth AOV to `path` (a `.png`) as 16-bit grey, each
/// value `round(depth / scale)` (saturating at 65535) and 0 where the depth
/// is not finite (empty): the uint16 depth of BOP and most RGB-D datasets,
/// with its scale stated by the caller.
pub fn write_depth16(path: &Path, frame: &Frame, scale: f32) -> Result<()> {
    write_depth16_with(path, frame, scale, PngCompression::Fast)
}

/// [`write_depth16`] compressed at `level`.
pub fn write_depth16_with(path: &Path, frame: &Frame, scale: f32, level: PngCompression) -> Result<()> {
    if Format::of(path)? != Format::Png {
        return Err(Error::field("depth16", "16-bit depth is a PNG's; give the file a .png name").in_file(path));
    }
    let (width, height) = frame_size(path, frame)?;
    let depth = frame.aov(Aov::Depth).map(|b| &b.data[..]).unwrap_or(&[]);
    check_values(path, "frame.aovs.depth", depth.len(), (width, height, 1))?;
    let image = png::Image::depth16(width, height, depth, scale);
    write_atomically(path, |out| png::write(out, &image, level))
}

/// Write `data` (the frame's size, `names.len()` channels interleaved, top
/// row first) to `path` as `.exr` (channels `names`) or `.npy` (float32,
/// `(height, width, channels)`): for values derived from a frame's AOVs.
pub fn write_floats(path: &Path, frame: &Frame, names: &[&str], data: &[f32]) -> Result<()> {
    let format = Format::of(path)?;
    let (width, height) = frame_size(path, frame)?;
    check_values(path, "data", data.len(), (width, height, names.len()))?;
    let pixels = Pixels { width, height, names, data };
    match format {
        Format::Exr => write_atomically(path, |out| exr::write(out, &pixels)),
        Format::Npy => write_atomically(path, |out| npy::write(out, &pixels)),
        Format::Png => {
            Err(Error::field("format", "derived floats are written as .exr or .npy, not .png").in_file(path))
        }
    }
}

/// Write a table of numbers (`rows` x `columns` values, row by row) to
/// `path` as a NumPy array of shape `(rows, columns)`; the name must end
/// in `.npy`.
pub fn write_npy_table(path: &Path, rows: usize, columns: usize, data: &[f32]) -> Result<()> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("npy")) {
        return Err(Error::Io { path: path.to_path_buf(), message: "a table is written as .npy".to_string() });
    }
    if data.len() != rows * columns {
        return Err(Error::field("table", format!("has {} values, expected {rows} x {columns}", data.len())));
    }
    write_atomically(path, |out| npy::write_table(out, rows, columns, data))
}

/// Write the AOV `aov` of `frame` to `path`, in the format its extension names.
///
/// EXR and NPY keep the values exactly: EXR channels are `Z` (depth), `A`
/// (alpha), `id` (object id, -1 where empty) or `R G B`; NPY arrays have shape
/// `(height, width, C)` with `C` = [`Aov::channels`]. PNG is for viewing and
/// maps values to integers:
///
/// - depth: 16-bit grey, linear from the nearest finite depth in the frame
///   (0) to the farthest (65534); empty pixels (infinite depth) are 65535;
/// - normal: 8-bit RGB of `n * 0.5 + 0.5`; empty pixels (zero normal) are 0;
/// - alpha: 8-bit grey;
/// - object id: 16-bit grey of `id + 1` (at most 65535); empty pixels are 0;
/// - emission, ambient, diffuse, specular: 8-bit RGB clamped to [0, 1].
pub fn write_aov(path: &Path, frame: &Frame, aov: Aov) -> Result<()> {
    write_aov_with(path, frame, aov, PngCompression::Fast)
}

/// [`write_aov`] with a PNG compressed at `level`.
pub fn write_aov_with(path: &Path, frame: &Frame, aov: Aov, level: PngCompression) -> Result<()> {
    let format = Format::of(path)?;
    let (width, height) = frame_size(path, frame)?;
    let field = format!("frame.aovs.{}", aov.name());
    let buffer = frame.aov(aov).ok_or_else(|| Error::Field {
        path: Some(path.to_path_buf()),
        field: field.clone(),
        message: "not in the frame (it was not asked for in RenderOptions::aovs)".to_string(),
    })?;
    check_values(path, &field, buffer.data.len(), (width, height, aov.channels()))?;
    let names: &[&str] = match aov {
        Aov::Depth => &["Z"],
        Aov::Alpha => &["A"],
        Aov::ObjectId => &["id"],
        Aov::Shadow => &["V"],
        Aov::Normal | Aov::Emission | Aov::Ambient | Aov::Diffuse | Aov::Specular => &["R", "G", "B"],
    };
    let pixels = Pixels { width, height, names, data: &buffer.data };
    match format {
        Format::Png => {
            let image = png::Image::of_aov(aov, &pixels);
            write_atomically(path, |out| png::write(out, &image, level))
        }
        Format::Exr => write_atomically(path, |out| exr::write(out, &pixels)),
        Format::Npy => write_atomically(path, |out| npy::write(out, &pixels)),
    }
}

/// Floats ready to be written: `names.len()` channels interleaved per pixel,
/// row-major, top row first.
struct Pixels<'a> {
    width: usize,
    height: usize,
    /// Channel names, in the interleaved order (EXR names).
    names: &'a [&'a str],
    data: &'a [f32],
}

impl Pixels<'_> {
    fn channels(&self) -> usize {
        self.names.len()
    }
}

/// A failure inside an encoder, to be reported against the target path.
type EncodeResult = std::result::Result<(), String>;

/// That a buffer `field` of `len` values holds `width x height` pixels of
/// `channels` values: the one check of every writer.
fn check_values(path: &Path, field: &str, len: usize, (width, height, channels): (usize, usize, usize)) -> Result<()> {
    let expected = width * height * channels;
    if len == expected {
        return Ok(());
    }
    Err(Error::Field {
        path: Some(path.to_path_buf()),
        field: field.to_string(),
        message: format!("has {len} values, expected {width} x {height} x {channels} = {expected}"),
    })
}

fn frame_size(path: &Path, frame: &Frame) -> Result<(usize, usize)> {
    if frame.width == 0 || frame.height == 0 {
        return Err(Error::Field {
            path: Some(path.to_path_buf()),
            field: "frame".to_string(),
            message: format!("is {} x {} pixels; both must be at least 1", frame.width, frame.height),
        });
    }
    Ok((frame.width as usize, frame.height as usize))
}

/// The directory a file path lives in (`.` for a bare file name).
fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Distinguishes temporary files of concurrent writes within one process.
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// glint's one atomic file writer: `fill` writes to a temporary file beside
/// `target` (so that the rename stays on one file system), which is then
/// flushed, synced and renamed over `target`. On any error the temporary file
/// is removed and `target` is left as it was. Pictures, AOVs, OBJ files and
/// scene files are all written through it.
pub fn write_file_atomically(
    target: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    write_atomically(target, |out| fill(out).map_err(|err| err.to_string()))
}

/// Run `encode` on a temporary file beside `target`, then rename it over
/// `target`. On any error the temporary file is removed and `target` is left
/// as it was.
fn write_atomically(target: &Path, encode: impl FnOnce(&mut BufWriter<File>) -> EncodeResult) -> Result<()> {
    let (temporary, file) = create_temporary(target)?;
    let result = fill_and_sync(file, encode)
        .map_err(|message| Error::Io { path: target.to_path_buf(), message })
        .and_then(|()| std::fs::rename(&temporary, target).map_err(|err| Error::io(target, &err)));
    if result.is_err() {
        // The temporary file is ours and incomplete; failing to remove it
        // must not hide the error that matters.
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// Whether `name` is one of [`write_file_atomically`]'s temporary files
/// (`.x.png.tmp-PID-N`): what a process killed while writing leaves.
pub fn is_temporary_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else { return false };
    let Some((_, tail)) = rest.rsplit_once(".tmp-") else { return false };
    let mut parts = tail.split('-');
    let numeric = |p: Option<&str>| p.is_some_and(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()));
    numeric(parts.next()) && numeric(parts.next()) && parts.next().is_none()
}

/// Create a new, empty temporary file beside `target`, named after it, the
/// process and a counter: `.x.png.tmp-PID-N`.
fn create_temporary(target: &Path) -> Result<(PathBuf, File)> {
    let file_name = target.file_name().ok_or_else(|| output_error(target, "is not a file name".to_string()))?;
    let directory = directory_of(target);
    let temporary = directory.join(format!(
        ".{}.tmp-{}-{}",
        file_name.to_string_lossy(),
        std::process::id(),
        TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    match OpenOptions::new().write(true).create_new(true).open(&temporary) {
        Ok(file) => Ok((temporary, file)),
        Err(err) => {
            let message = if !directory.exists() {
                format!("directory {} does not exist", directory.display())
            } else if !directory.is_dir() {
                format!("{} is not a directory", directory.display())
            } else {
                format!("cannot create a file in directory {}: {err}", directory.display())
            };
            Err(Error::Io { path: target.to_path_buf(), message })
        }
    }
}

fn fill_and_sync(file: File, encode: impl FnOnce(&mut BufWriter<File>) -> EncodeResult) -> EncodeResult {
    let mut out = BufWriter::new(file);
    encode(&mut out)?;
    out.flush().map_err(|err| err.to_string())?;
    let file = out.into_inner().map_err(|err| err.error().to_string())?;
    file.sync_all().map_err(|err| err.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{AovBuffer, RenderStats};

    #[test]
    fn the_writers_temporary_names_are_recognised_and_nothing_else() {
        let dir = TestDir::new("temporary-names");
        let (path, _file) = create_temporary(&dir.0.join("0001.png")).unwrap();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        assert!(is_temporary_name(&name), "{name}");
        for other in
            ["0001.png", ".0001.png", ".0001.png.tmp-", ".0001.png.tmp-12", ".x.tmp-1-2-3", "x.tmp-1-2", ".x.tmp-a-2"]
        {
            assert!(!is_temporary_name(other), "{other}");
        }
        assert!(is_temporary_name(".a.tmp-b.png.tmp-7-0"));
    }

    /// A fresh, empty directory under the system temporary directory,
    /// removed when dropped.
    struct TestDir(PathBuf);

    impl TestDir {
        fn new(name: &str) -> TestDir {
            let dir = std::env::temp_dir().join(format!("glint-output-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).expect("create test directory");
            TestDir(dir)
        }

        fn path(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }

        fn entries(&self) -> Vec<String> {
            let mut names: Vec<String> = std::fs::read_dir(&self.0)
                .expect("read test directory")
                .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        }
    }

    impl Drop for TestDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// A 3 x 2 frame whose colours are distinct and exactly representable.
    fn frame_3x2() -> Frame {
        // One image row per source line; colour has 4 values per pixel, the
        // 3-channel AOVs 3.
        let color = vec![
            0.0, 0.25, 0.5, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.5, //
            0.0, 0.0, 1.0, 0.0, 0.75, 0.125, 2.0, 1.0, -1.0, 0.1, 0.3, 1.0,
        ];
        let inf = f32::INFINITY;
        let aovs = vec![
            AovBuffer { aov: Aov::Depth, data: vec![1.0, 3.0, inf, 2.0, inf, 1.5] },
            AovBuffer {
                aov: Aov::Normal,
                data: vec![
                    1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, //
                    0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0,
                ],
            },
            AovBuffer { aov: Aov::Alpha, data: vec![1.0, 0.0, 0.5, 0.25, 0.0, 1.0] },
            AovBuffer { aov: Aov::ObjectId, data: vec![0.0, -1.0, 5.0, 1.0, -1.0, 70000.0] },
            AovBuffer {
                aov: Aov::Diffuse,
                data: vec![
                    0.5, 1.5, -0.5, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, //
                    0.25, 0.75, 0.0, 0.0, 0.0, 0.0, 0.2, 0.4, 0.6,
                ],
            },
        ];
        Frame { width: 3, height: 2, color, aovs, stats: RenderStats::default() }
    }

    fn read_png(path: &Path) -> (::png::OutputInfo, Vec<u8>) {
        let decoder = ::png::Decoder::new(File::open(path).expect("open png"));
        let mut reader = decoder.read_info().expect("png header");
        let mut buffer = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buffer).expect("png data");
        buffer.truncate(info.buffer_size());
        (info, buffer)
    }

    fn be16(bytes: &[u8]) -> Vec<u16> {
        bytes.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect()
    }

    /// Parse an NPY v1.0 file: (header text, values).
    fn read_npy(path: &Path) -> (String, Vec<f32>) {
        let bytes = std::fs::read(path).expect("read npy");
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let header = String::from_utf8(bytes[10..10 + header_len].to_vec()).expect("ascii header");
        let values =
            bytes[10 + header_len..].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        (header, values)
    }

    fn read_exr(path: &Path) -> (usize, usize, Vec<(String, Vec<f32>)>) {
        let image = ::exr::prelude::read_first_flat_layer_from_file(path).expect("read exr");
        let layer = image.layer_data;
        let channels = layer
            .channel_data
            .list
            .iter()
            .map(|c| {
                let values = match &c.sample_data {
                    ::exr::prelude::FlatSamples::F32(v) => v.clone(),
                    other => panic!("channel {} is not f32: {other:?}", c.name),
                };
                (c.name.to_string(), values)
            })
            .collect();
        (layer.size.width(), layer.size.height(), channels)
    }

    #[test]
    fn npy_header_is_numpy_v1_aligned_to_64_bytes() {
        let header = npy::header(&[2, 3, 4]);
        // Magic, version 1.0, then the header length 118 (0x76) little-endian:
        // 10 + 118 = 128 bytes in all.
        let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 4), }";
        let mut expected = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
        expected.extend_from_slice(dict.as_bytes());
        expected.extend_from_slice(&[b' '; 55]);
        expected.push(b'\n');
        assert_eq!(header.len(), 128);
        assert_eq!(header, expected);
    }

    #[test]
    fn npy_color_and_aov_round_trip_exactly() {
        let dir = TestDir::new("npy");
        let frame = frame_3x2();
        let path = dir.path("x.npy");
        write_color(&path, &frame).unwrap();
        let (header, values) = read_npy(&path);
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 4), }"));
        assert!(header.ends_with('\n'));
        assert_eq!((10 + header.len()) % 64, 0);
        assert_eq!(values, frame.color);

        let depth = aov_path(&path, Aov::Depth);
        write_aov(&depth, &frame, Aov::Depth).unwrap();
        let (header, values) = read_npy(&depth);
        assert!(header.contains("'shape': (2, 3, 1)"), "{header}");
        assert_eq!(values, frame.aov(Aov::Depth).unwrap().data);

        let normal = aov_path(&path, Aov::Normal);
        write_aov(&normal, &frame, Aov::Normal).unwrap();
        let (header, values) = read_npy(&normal);
        assert!(header.contains("'shape': (2, 3, 3)"), "{header}");
        assert_eq!(values, frame.aov(Aov::Normal).unwrap().data);
    }

    #[test]
    fn png_color_is_rgba8_rounded_to_nearest() {
        let dir = TestDir::new("png-color");
        let path = dir.path("x.png");
        write_color(&path, &frame_3x2()).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(info.color_type, ::png::ColorType::Rgba);
        assert_eq!(info.bit_depth, ::png::BitDepth::Eight);
        // 0.25 * 255 + 0.5 = 64.25 -> 64; 0.5 -> 128; 0.75 -> 191.75 -> 191;
        // 0.125 -> 32.375 -> 32; 2.0 clamps to 255 and -1.0 to 0;
        // 0.1 -> 26.0 -> 26; 0.3 -> 77.0 -> 77.
        let expected: Vec<u8> = vec![
            0, 64, 128, 255, 255, 0, 0, 255, 0, 255, 0, 128, //
            0, 0, 255, 0, 191, 32, 255, 255, 0, 26, 77, 255,
        ];
        assert_eq!(bytes, expected);
    }

    #[test]
    fn png_aovs_map_values_for_viewing() {
        let dir = TestDir::new("png-aov");
        let frame = frame_3x2();
        let out = dir.path("x.png");

        let path = aov_path(&out, Aov::Depth);
        write_aov(&path, &frame, Aov::Depth).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!((info.color_type, info.bit_depth), (::png::ColorType::Grayscale, ::png::BitDepth::Sixteen));
        // Depths 1 .. 3 map linearly onto 0 .. 65534: 2 -> 32767,
        // 1.5 -> 16383.5 -> 16384 (nearest); infinity -> 65535.
        assert_eq!(be16(&bytes), vec![0, 65534, 65535, 32767, 65535, 16384]);

        let path = aov_path(&out, Aov::Normal);
        write_aov(&path, &frame, Aov::Normal).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.color_type, info.bit_depth), (::png::ColorType::Rgb, ::png::BitDepth::Eight));
        // n * 0.5 + 0.5: 1 -> 255, 0 -> 128, -1 -> 0; a zero normal is empty -> 0.
        let expected: Vec<u8> = vec![
            255, 128, 128, 0, 0, 0, 128, 0, 128, //
            128, 128, 255, 0, 0, 0, 0, 128, 128,
        ];
        assert_eq!(bytes, expected);

        let path = aov_path(&out, Aov::Alpha);
        write_aov(&path, &frame, Aov::Alpha).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.color_type, info.bit_depth), (::png::ColorType::Grayscale, ::png::BitDepth::Eight));
        assert_eq!(bytes, vec![255, 0, 128, 64, 0, 255]);

        let path = aov_path(&out, Aov::ObjectId);
        write_aov(&path, &frame, Aov::ObjectId).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.color_type, info.bit_depth), (::png::ColorType::Grayscale, ::png::BitDepth::Sixteen));
        // id + 1, empty (-1) -> 0, ids past 65534 saturate at 65535.
        assert_eq!(be16(&bytes), vec![1, 0, 6, 2, 0, 65535]);

        let path = aov_path(&out, Aov::Diffuse);
        write_aov(&path, &frame, Aov::Diffuse).unwrap();
        let (info, bytes) = read_png(&path);
        assert_eq!((info.color_type, info.bit_depth), (::png::ColorType::Rgb, ::png::BitDepth::Eight));
        // 0.2 * 255 + 0.5 = 51.5 -> 51; 0.4 -> 102.5 -> 102; 0.6 -> 153.5 -> 153.
        let expected: Vec<u8> = vec![
            128, 255, 0, 0, 0, 0, 255, 255, 255, //
            64, 191, 0, 0, 0, 0, 51, 102, 153,
        ];
        assert_eq!(bytes, expected);
    }

    #[test]
    fn png_depth_with_a_single_finite_depth_is_zero() {
        let dir = TestDir::new("png-flat-depth");
        let mut frame = frame_3x2();
        frame.aovs = vec![AovBuffer { aov: Aov::Depth, data: vec![4.0, f32::INFINITY, 4.0, 4.0, 4.0, f32::NAN] }];
        let path = dir.path("depth.aov.png");
        write_aov(&path, &frame, Aov::Depth).unwrap();
        assert_eq!(be16(&read_png(&path).1), vec![0, 65535, 0, 0, 0, 65535]);
    }

    #[test]
    fn exr_keeps_the_exact_floats_and_names_channels() {
        let dir = TestDir::new("exr");
        let frame = frame_3x2();
        let path = dir.path("x.exr");
        write_color(&path, &frame).unwrap();
        let (width, height, channels) = read_exr(&path);
        assert_eq!((width, height), (3, 2));
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["A", "B", "G", "R"]); // EXR stores channels sorted
        for (name, values) in &channels {
            let offset = ["R", "G", "B", "A"].iter().position(|n| n == name).unwrap();
            let expected: Vec<f32> = frame.color.iter().skip(offset).step_by(4).copied().collect();
            assert_eq!(values, &expected, "channel {name}");
        }

        let depth = aov_path(&path, Aov::Depth);
        write_aov(&depth, &frame, Aov::Depth).unwrap();
        let (_, _, channels) = read_exr(&depth);
        assert_eq!(channels, vec![("Z".to_string(), frame.aov(Aov::Depth).unwrap().data.clone())]);

        let id = aov_path(&path, Aov::ObjectId);
        write_aov(&id, &frame, Aov::ObjectId).unwrap();
        let (_, _, channels) = read_exr(&id);
        assert_eq!(channels, vec![("id".to_string(), vec![0.0, -1.0, 5.0, 1.0, -1.0, 70000.0])]);

        let alpha = aov_path(&path, Aov::Alpha);
        write_aov(&alpha, &frame, Aov::Alpha).unwrap();
        assert_eq!(read_exr(&alpha).2[0].0, "A");

        let normal = aov_path(&path, Aov::Normal);
        write_aov(&normal, &frame, Aov::Normal).unwrap();
        let (_, _, channels) = read_exr(&normal);
        let data = &frame.aov(Aov::Normal).unwrap().data;
        assert_eq!(channels[2], ("R".to_string(), data.iter().step_by(3).copied().collect::<Vec<f32>>()));
    }

    #[test]
    fn write_into_a_missing_directory_fails_and_leaves_nothing() {
        let dir = TestDir::new("missing-dir");
        let path = dir.path("no-such-dir").join("x.png");
        let err = write_color(&path, &frame_3x2()).unwrap_err().to_string();
        assert!(err.contains("x.png") && err.contains("does not exist"), "{err}");
        assert!(!path.exists());
        assert!(dir.entries().is_empty(), "{:?}", dir.entries());
        let err = check_destination(&path).unwrap_err().to_string();
        assert!(err.contains("does not exist"), "{err}");
        assert!(check_destination(&dir.path("x.png")).is_ok());
        assert!(dir.entries().is_empty(), "the probe file must be gone: {:?}", dir.entries());
    }

    #[test]
    fn a_file_in_place_of_the_directory_is_named() {
        let dir = TestDir::new("file-as-dir");
        let file = dir.path("plain");
        std::fs::write(&file, b"p").unwrap();
        let err = write_color(&file.join("x.png"), &frame_3x2()).unwrap_err().to_string();
        assert!(err.ends_with("plain is not a directory"), "{err}");
        std::fs::create_dir(dir.path("d.png")).unwrap();
        let err = check_destination(&dir.path("d.png")).unwrap_err().to_string();
        assert!(err.ends_with("d.png: is a directory"), "{err}");
        assert_eq!(dir.entries(), vec!["d.png".to_string(), "plain".to_string()]);
    }

    #[test]
    fn a_failed_rename_removes_the_temporary_file() {
        // A non-empty directory in the target's place: the temporary file is
        // written completely, then `rename` over the directory fails.
        let dir = TestDir::new("failed-rename");
        let target = dir.path("x.npy");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep"), b"k").unwrap();
        assert!(write_color(&target, &frame_3x2()).is_err());
        assert_eq!(dir.entries(), vec!["x.npy".to_string()]);
        assert_eq!(std::fs::read(target.join("keep")).unwrap(), b"k");
    }

    #[test]
    fn an_existing_target_is_replaced_whole() {
        let dir = TestDir::new("replace");
        let path = dir.path("x.npy");
        std::fs::write(&path, vec![7u8; 10_000]).unwrap();
        write_color(&path, &frame_3x2()).unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().len(), 128 + 6 * 4 * 4);
        assert_eq!(dir.entries(), vec!["x.npy".to_string()]);
    }

    #[test]
    fn inconsistent_frames_are_errors_and_write_nothing() {
        let dir = TestDir::new("inconsistent");
        let mut frame = frame_3x2();
        frame.color.pop();
        let path = dir.path("x.exr");
        let err = write_color(&path, &frame).unwrap_err().to_string();
        assert!(err.contains("frame.color") && err.contains("23"), "{err}");
        let err = write_aov(&dir.path("specular.aov.exr"), &frame, Aov::Specular).unwrap_err().to_string();
        assert!(err.contains("frame.aovs.specular"), "{err}");
        assert!(dir.entries().is_empty());
    }

    #[test]
    fn extensions_are_checked_by_name() {
        assert!(check_extension(Path::new("a/b.png")).is_ok());
        assert!(check_extension(Path::new("b.EXR")).is_ok());
        assert!(check_extension(Path::new("b.npy")).is_ok());
        let err = check_extension(Path::new("renders/x.bmp")).unwrap_err().to_string();
        assert_eq!(err, "renders/x.bmp: output: unknown extension `.bmp`; use .png, .exr or .npy");
        let err = check_extension(Path::new("x")).unwrap_err().to_string();
        assert!(err.starts_with("x: output: no file extension"), "{err}");
    }

    #[test]
    fn aov_files_go_beside_the_output() {
        assert_eq!(aov_path(Path::new("renders/x.png"), Aov::Depth), PathBuf::from("renders/depth.aov.png"));
        assert_eq!(aov_path(Path::new("x.exr"), Aov::ObjectId), PathBuf::from("object_id.aov.exr"));
        assert_eq!(aov_path(Path::new("/a/b/c.npy"), Aov::Specular), PathBuf::from("/a/b/specular.aov.npy"));
    }
}
