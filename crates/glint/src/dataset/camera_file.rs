//! Camera files as a dataset's views (`camera_file`, `--camera-file`):
//! every format the dataset writes ([`super::cameras`]), also as other
//! tools write them. docs/dataset.md ("Views from a camera file") says the
//! same.
//!
//! - **NeRF / instant-ngp / nerfstudio `transforms.json`**: `frames[i].
//!   transform_matrix`, the OpenGL camera-to-world (rows); intrinsics at the
//!   top level or per frame (a frame's win): `fl_x`, `fl_y`, `cx`, `cy`,
//!   `w`, `h` (pixel centres at +0.5, as glint's), or the original NeRF
//!   loader's `camera_angle_x` alone (then `fl_y = fl_x`, the principal
//!   point the image's centre, the size the run's). `camera_model` absent,
//!   `PINHOLE`, `SIMPLE_PINHOLE` or `OPENCV`, with every distortion
//!   coefficient (`k1 k2 k3 k4 p1 p2`) absent or 0.
//! - **OpenCV** (`cameras_opencv.json`): `frames[i]` with `K` (pixel
//!   centres at integers: glint's principal point is `K`'s plus 0.5; no
//!   skew), the world-to-camera `R` (rows) and `t` (+y down, +z forward),
//!   `width`, `height`.
//! - **COLMAP text**: a folder (or its `cameras.txt` / `images.txt`) with
//!   `cameras.txt` (models `PINHOLE fx fy cx cy` and `SIMPLE_PINHOLE f cx
//!   cy`; COLMAP centres pixels at +0.5, as glint) and `images.txt` (`ID QW
//!   QX QY QZ TX TY TZ CAMERA_ID NAME`, world-to-camera Hamilton
//!   quaternion, then one line of 2D points, read and ignored), views in
//!   increasing IMAGE_ID.
//! - **BOP `scene_camera.json`**: per image id (views in increasing id)
//!   `cam_K` (row-major, OpenCV's pixel centres), `cam_R_w2c`, `cam_t_w2c`
//!   in millimetres of the mesh file's frame (as glint writes it), the size
//!   the run's.
//!
//! Poses of the first three are in the dataset's world: the object
//! normalised to the unit sphere at the origin (as glint writes them). A
//! BOP file's are in the mesh file's frame and are moved with the object
//! ([`super::Normalization`]).

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::cameras::{Intrinsics, Normalization, View};
use super::views::{fnv1a64, MAX_VIEWS};
use crate::error::{Error, Result};

/// Which format a camera file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraFileFormat {
    /// `transforms.json`.
    Nerf,
    /// `cameras_opencv.json`.
    Opencv,
    /// COLMAP text.
    Colmap,
    /// BOP `scene_camera.json`.
    Bop,
}

/// A view's intrinsics as the file gives them, pixel centres at +0.5.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FileIntrinsics {
    /// Focal lengths and principal point; the image size where the file
    /// states it, else the run's; a principal point `None` is the centre.
    Pinhole { fl_x: f64, fl_y: f64, cx: Option<f64>, cy: Option<f64>, size: Option<(u32, u32)> },
    /// The original NeRF loader's horizontal field of view (radians) alone.
    AngleX(f64),
}

/// One view of a camera file.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FileView {
    /// OpenGL camera-to-world, rows, in the file's world.
    c2w: [[f64; 4]; 4],
    k: FileIntrinsics,
    /// Where it is in the file, for messages (`frames[3]`, `images.txt:9`).
    place: Place,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    Frame(usize),
    Line(usize),
    Key(u64),
}

/// A camera file read and checked: its views, in the file's world.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFile {
    /// The file (for COLMAP, `images.txt`).
    pub path: PathBuf,
    /// Its format.
    pub format: CameraFileFormat,
    /// FNV-1a (64-bit) of its bytes (COLMAP: of `cameras.txt` then
    /// `images.txt`): what `done.json` records.
    pub hash: u64,
    views: Vec<FileView>,
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|err| Error::io(path, &err))
}

fn field(path: &Path, field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::field(field, message).in_file(path)
}

/// The rotation rows `r` and translation `t` of an OpenCV / COLMAP
/// world-to-camera (+y down, +z forward) as an OpenGL camera-to-world:
/// rotation `R^T diag(1, -1, -1)`, eye `-R^T t`.
fn c2w_of_cv(r: &[[f64; 3]; 3], t: &[f64; 3]) -> [[f64; 4]; 4] {
    let flip = [1.0, -1.0, -1.0];
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate().take(3) {
        for (j, value) in row.iter_mut().enumerate().take(3) {
            *value = r[j][i] * flip[j];
        }
        row[3] = -(0..3).map(|j| r[j][i] * t[j]).sum::<f64>();
    }
    m[3][3] = 1.0;
    m
}

/// The rotation matrix (rows) of the Hamilton quaternion (w, x, y, z),
/// normalised first.
fn rotation_of_quaternion(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    let [w, x, y, z] = q.map(|c| c / n);
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// Value `v` as `N` numbers (a flat array of N, or for a matrix rows of
/// `N / rows`).
fn numbers(path: &Path, name: &str, v: Option<&Value>, n: usize) -> Result<Vec<f64>> {
    let v = v.ok_or_else(|| field(path, name, "is missing"))?;
    let flat: Vec<&Value> = match v.as_array() {
        Some(items) if items.iter().all(Value::is_array) => {
            items.iter().flat_map(|row| row.as_array().into_iter().flatten()).collect()
        }
        Some(items) => items.iter().collect(),
        None => Vec::new(),
    };
    let values: Option<Vec<f64>> = flat.iter().map(|x| x.as_f64()).collect();
    match values {
        Some(values) if values.len() == n && values.iter().all(|x| x.is_finite()) => Ok(values),
        _ => Err(field(path, name, format!("must be {n} finite numbers"))),
    }
}

fn number(path: &Path, name: &str, v: &Value) -> Result<f64> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| field(path, name, format!("must be a finite number, got {v}")))
}

fn edge(path: &Path, name: &str, v: &Value) -> Result<u32> {
    v.as_u64()
        .filter(|&x| x >= 1)
        .and_then(|x| u32::try_from(x).ok())
        .ok_or_else(|| field(path, name, format!("must be a whole number of pixels >= 1, got {v}")))
}

impl CameraFile {
    /// The camera file at `path` (format by content: a folder or a `.txt`
    /// is COLMAP text; a JSON object with `frames` of `transform_matrix`
    /// is NeRF's, of `K` OpenCV's; one keyed by image ids with `cam_K` is
    /// BOP's). Any problem names the file and the field or line.
    pub fn read(path: &Path) -> Result<CameraFile> {
        let is_txt = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("txt"));
        if path.is_dir() || is_txt {
            let dir = if is_txt { path.parent().unwrap_or(Path::new(".")) } else { path };
            return CameraFile::read_colmap(dir);
        }
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("bin")) {
            return Err(field(
                path,
                "camera_file",
                "COLMAP's binary model is not read; write it as text (colmap model_converter --output_type TXT)",
            ));
        }
        let text = read_text(path)?;
        let json: Value = serde_json::from_str(&text).map_err(|err| Error::Syntax {
            path: path.to_path_buf(),
            line: err.line(),
            message: err.to_string(),
        })?;
        let hash = fnv1a64(text.as_bytes());
        let Some(top) = json.as_object() else {
            return Err(field(path, "camera_file", "must be a JSON object"));
        };
        let views = if let Some(frames) = top.get("frames") {
            let frames = frames.as_array().ok_or_else(|| field(path, "frames", "must be a list"))?;
            let first = frames.first().ok_or_else(|| field(path, "frames", "is empty: no views"))?;
            if first.get("transform_matrix").is_some() {
                let views = CameraFile::read_nerf(path, &json, frames)?;
                return CameraFile::new(path, CameraFileFormat::Nerf, hash, views);
            } else if first.get("K").is_some() {
                let views = CameraFile::read_opencv(path, frames)?;
                return CameraFile::new(path, CameraFileFormat::Opencv, hash, views);
            }
            return Err(field(path, "frames[0]", "has neither transform_matrix (NeRF) nor K (OpenCV)"));
        } else {
            CameraFile::read_bop(path, top)?
        };
        CameraFile::new(path, CameraFileFormat::Bop, hash, views)
    }

    fn new(path: &Path, format: CameraFileFormat, hash: u64, views: Vec<FileView>) -> Result<CameraFile> {
        if views.is_empty() {
            return Err(field(path, "camera_file", "has no views"));
        }
        if views.len() > MAX_VIEWS as usize {
            return Err(field(path, "camera_file", format!("has {} views, more than {MAX_VIEWS}", views.len())));
        }
        Ok(CameraFile { path: path.to_path_buf(), format, hash, views })
    }

    /// The number of views.
    pub fn len(&self) -> usize {
        self.views.len()
    }

    /// Whether there are none (never: [`CameraFile::read`] refuses it).
    pub fn is_empty(&self) -> bool {
        self.views.is_empty()
    }

    fn read_nerf(path: &Path, top: &Value, frames: &[Value]) -> Result<Vec<FileView>> {
        frames
            .iter()
            .enumerate()
            .map(|(i, frame)| {
                let name = format!("frames[{i}]");
                // A frame's own key wins over the top level's (nerfstudio).
                let key = |k: &str| -> Option<(String, &Value)> {
                    frame.get(k).map(|v| (format!("{name}.{k}"), v)).or_else(|| top.get(k).map(|v| (k.to_string(), v)))
                };
                if let Some((at, model)) = key("camera_model") {
                    let model = model.as_str().unwrap_or_default();
                    if !["PINHOLE", "SIMPLE_PINHOLE", "OPENCV"].contains(&model) {
                        return Err(field(
                            path,
                            at,
                            format!("camera model {model:?} is not read; use PINHOLE, SIMPLE_PINHOLE or OPENCV"),
                        ));
                    }
                }
                for coefficient in ["k1", "k2", "k3", "k4", "p1", "p2"] {
                    if let Some((at, v)) = key(coefficient) {
                        if number(path, &at, v)? != 0.0 {
                            return Err(field(path, at, "lens distortion is not rendered: must be 0"));
                        }
                    }
                }
                let m = numbers(path, &format!("{name}.transform_matrix"), frame.get("transform_matrix"), 16)?;
                let c2w: [[f64; 4]; 4] = [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| m[4 * r + c]));
                let get = |k: &str| key(k).map(|(at, v)| number(path, &at, v).map(|x| (at, x))).transpose();
                let size = match (key("w"), key("h")) {
                    (Some((aw, w)), Some((ah, h))) => Some((edge(path, &aw, w)?, edge(path, &ah, h)?)),
                    (None, None) => None,
                    _ => return Err(field(path, name, "gives one of w and h without the other")),
                };
                let k = match (get("fl_x")?, get("camera_angle_x")?) {
                    (Some((_, fl_x)), _) => {
                        let fl_y = get("fl_y")?.map_or(fl_x, |(_, f)| f);
                        let (cx, cy) = (get("cx")?.map(|c| c.1), get("cy")?.map(|c| c.1));
                        FileIntrinsics::Pinhole { fl_x, fl_y, cx, cy, size }
                    }
                    (None, Some((at, angle))) => {
                        if !(angle > 0.0 && angle < std::f64::consts::PI) {
                            return Err(field(path, at, format!("must be in (0, pi) radians, got {angle}")));
                        }
                        FileIntrinsics::AngleX(angle)
                    }
                    (None, None) => return Err(field(path, name, "has neither fl_x nor camera_angle_x")),
                };
                Ok(FileView { c2w, k, place: Place::Frame(i) })
            })
            .collect()
    }

    /// OpenCV's K (rows, pixel centres at integers) as intrinsics with
    /// glint's centres; no skew, last row 0 0 1.
    fn opencv_k(path: &Path, at: &str, k: &[f64], size: Option<(u32, u32)>) -> Result<FileIntrinsics> {
        if k[1] != 0.0 {
            return Err(field(path, at, format!("skew (K[0][1] = {}) is not rendered: must be 0", k[1])));
        }
        if k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
            return Err(field(path, at, "must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]"));
        }
        Ok(FileIntrinsics::Pinhole { fl_x: k[0], fl_y: k[4], cx: Some(k[2] + 0.5), cy: Some(k[5] + 0.5), size })
    }

    fn read_opencv(path: &Path, frames: &[Value]) -> Result<Vec<FileView>> {
        frames
            .iter()
            .enumerate()
            .map(|(i, frame)| {
                let name = format!("frames[{i}]");
                let k = numbers(path, &format!("{name}.K"), frame.get("K"), 9)?;
                let r = numbers(path, &format!("{name}.R"), frame.get("R"), 9)?;
                let t = numbers(path, &format!("{name}.t"), frame.get("t"), 3)?;
                let size = match (frame.get("width"), frame.get("height")) {
                    (Some(w), Some(h)) => {
                        Some((edge(path, &format!("{name}.width"), w)?, edge(path, &format!("{name}.height"), h)?))
                    }
                    (None, None) => None,
                    _ => return Err(field(path, name, "gives one of width and height without the other")),
                };
                let k = CameraFile::opencv_k(path, &format!("{name}.K"), &k, size)?;
                let r = [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]];
                Ok(FileView { c2w: c2w_of_cv(&r, &[t[0], t[1], t[2]]), k, place: Place::Frame(i) })
            })
            .collect()
    }

    fn read_bop(path: &Path, top: &serde_json::Map<String, Value>) -> Result<Vec<FileView>> {
        let mut views = Vec::with_capacity(top.len());
        for (key, camera) in top {
            let id: u64 = key.parse().map_err(|_| {
                field(path, key.as_str(), "is neither frames (NeRF, OpenCV) nor a BOP image id (a whole number)")
            })?;
            let k = numbers(path, &format!("{key}.cam_K"), camera.get("cam_K"), 9)?;
            if camera.get("cam_R_w2c").is_none() {
                return Err(field(path, key.as_str(), "has no cam_R_w2c / cam_t_w2c: the camera's pose is needed"));
            }
            let r = numbers(path, &format!("{key}.cam_R_w2c"), camera.get("cam_R_w2c"), 9)?;
            let t = numbers(path, &format!("{key}.cam_t_w2c"), camera.get("cam_t_w2c"), 3)?;
            let k = CameraFile::opencv_k(path, &format!("{key}.cam_K"), &k, None)?;
            let r = [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]];
            views.push(FileView { c2w: c2w_of_cv(&r, &[t[0], t[1], t[2]]), k, place: Place::Key(id) });
        }
        views.sort_by_key(|v| match v.place {
            Place::Key(id) => id,
            _ => 0,
        });
        Ok(views)
    }

    fn read_colmap(dir: &Path) -> Result<CameraFile> {
        let cameras_path = dir.join("cameras.txt");
        let images_path = dir.join("images.txt");
        if dir.join("cameras.bin").is_file() && !cameras_path.is_file() {
            return Err(field(
                dir,
                "camera_file",
                "COLMAP's binary model is not read; write it as text (colmap model_converter --output_type TXT)",
            ));
        }
        let cameras_text = read_text(&cameras_path)?;
        let images_text = read_text(&images_path)?;
        let syntax =
            |path: &Path, line: usize, message: String| Error::Syntax { path: path.to_path_buf(), line, message };
        let mut cameras: Vec<(u64, FileIntrinsics)> = Vec::new();
        for (n, line) in cameras_text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            let bad = |what: &str| syntax(&cameras_path, n + 1, what.to_string());
            if words.len() < 4 {
                return Err(bad("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]"));
            }
            let id: u64 = words[0].parse().map_err(|_| bad("CAMERA_ID must be a whole number"))?;
            let w: u32 = words[2].parse().ok().filter(|&w| w >= 1).ok_or_else(|| bad("WIDTH must be >= 1"))?;
            let h: u32 = words[3].parse().ok().filter(|&h| h >= 1).ok_or_else(|| bad("HEIGHT must be >= 1"))?;
            let params: Option<Vec<f64>> = words[4..].iter().map(|p| p.parse().ok()).collect();
            let params = params
                .filter(|p| p.iter().all(|x: &f64| x.is_finite()))
                .ok_or_else(|| bad("PARAMS must be finite numbers"))?;
            let size = Some((w, h));
            let k = match (words[1], params.as_slice()) {
                ("PINHOLE", &[fx, fy, cx, cy]) => {
                    FileIntrinsics::Pinhole { fl_x: fx, fl_y: fy, cx: Some(cx), cy: Some(cy), size }
                }
                ("SIMPLE_PINHOLE", &[f, cx, cy]) => {
                    FileIntrinsics::Pinhole { fl_x: f, fl_y: f, cx: Some(cx), cy: Some(cy), size }
                }
                ("PINHOLE", _) => return Err(bad("PINHOLE takes 4 PARAMS: fx fy cx cy")),
                ("SIMPLE_PINHOLE", _) => return Err(bad("SIMPLE_PINHOLE takes 3 PARAMS: f cx cy")),
                (model, _) => {
                    return Err(syntax(
                        &cameras_path,
                        n + 1,
                        format!(
                            "camera model {model} is not read (lens distortion is not rendered); \
                             use PINHOLE or SIMPLE_PINHOLE"
                        ),
                    ))
                }
            };
            if cameras.iter().any(|(other, _)| *other == id) {
                return Err(bad("CAMERA_ID repeats an earlier camera's"));
            }
            cameras.push((id, k));
        }
        let mut views: Vec<(u64, FileView)> = Vec::new();
        let mut lines = images_text.lines().enumerate();
        while let Some((n, line)) = lines.next() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let bad = |what: String| syntax(&images_path, n + 1, what);
            let words: Vec<&str> = line.split_whitespace().collect();
            if words.len() < 10 {
                return Err(bad("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME".into()));
            }
            let id: u64 = words[0].parse().map_err(|_| bad("IMAGE_ID must be a whole number".into()))?;
            let values: Option<Vec<f64>> = words[1..8].iter().map(|p| p.parse().ok()).collect();
            let v = values
                .filter(|v| v.iter().all(|x: &f64| x.is_finite()))
                .ok_or_else(|| bad("QW QX QY QZ TX TY TZ must be finite numbers".into()))?;
            let q = [v[0], v[1], v[2], v[3]];
            if q.iter().map(|c| c * c).sum::<f64>() < 1e-12 {
                return Err(bad("the quaternion QW QX QY QZ is zero".into()));
            }
            let camera: u64 = words[8].parse().map_err(|_| bad("CAMERA_ID must be a whole number".into()))?;
            let k = cameras
                .iter()
                .find(|(c, _)| *c == camera)
                .map(|(_, k)| *k)
                .ok_or_else(|| bad(format!("CAMERA_ID {camera} is not in {}", cameras_path.display())))?;
            if views.iter().any(|(other, _)| *other == id) {
                return Err(bad("IMAGE_ID repeats an earlier image's".into()));
            }
            let c2w = c2w_of_cv(&rotation_of_quaternion(q), &[v[4], v[5], v[6]]);
            views.push((id, FileView { c2w, k, place: Place::Line(n + 1) }));
            // The image's 2D points: the next line, whatever it holds.
            lines.next();
        }
        views.sort_by_key(|(id, _)| *id);
        let hash = fnv1a64(format!("{cameras_text}{images_text}").as_bytes());
        CameraFile::new(&images_path, CameraFileFormat::Colmap, hash, views.into_iter().map(|(_, v)| v).collect())
    }

    /// The views on the run's `width` x `height` image, in the dataset's
    /// world (a BOP file's moved by `normalization`; without one, a BOP
    /// file's views are refused: `None` only checks the others). A view
    /// stated for another image size is an error naming the file and view.
    pub fn views(&self, width: u32, height: u32, normalization: Option<&Normalization>) -> Result<Vec<View>> {
        self.views
            .iter()
            .map(|v| {
                let at = match v.place {
                    Place::Frame(i) => format!("frames[{i}]"),
                    Place::Key(id) => id.to_string(),
                    Place::Line(_) => "camera".to_string(),
                };
                let err = |e: Error| match v.place {
                    Place::Line(line) => Error::Syntax { path: self.path.clone(), line, message: e.to_string() },
                    _ => e.under(&at).in_file(&self.path),
                };
                let (w, h) = (f64::from(width), f64::from(height));
                let k = match v.k {
                    FileIntrinsics::AngleX(angle) => {
                        let f = 0.5 * w / (0.5 * angle).tan();
                        Intrinsics { width, height, fl_x: f, fl_y: f, cx: 0.5 * w, cy: 0.5 * h }
                    }
                    FileIntrinsics::Pinhole { fl_x, fl_y, cx, cy, size } => {
                        if let Some((fw, fh)) = size.filter(|s| *s != (width, height)) {
                            return Err(err(Error::field(
                                "size",
                                format!(
                                    "the camera is for {fw}x{fh} images but the run renders {width}x{height}; \
                                     render at the camera's size"
                                ),
                            )));
                        }
                        for (name, f) in [("fl_x", fl_x), ("fl_y", fl_y)] {
                            if !(f > 0.0) {
                                return Err(err(Error::field(name, format!("must be > 0 pixels, got {f}"))));
                            }
                        }
                        Intrinsics { width, height, fl_x, fl_y, cx: cx.unwrap_or(0.5 * w), cy: cy.unwrap_or(0.5 * h) }
                    }
                };
                let mut c2w = v.c2w;
                if self.format == CameraFileFormat::Bop {
                    let Some(n) = normalization else { return Ok(None) };
                    // The eye from the mesh file's millimetres to the unit
                    // sphere's radii: (e - c) / r; the rotation is kept.
                    let c = n.centre.to_array().map(f64::from);
                    for (i, row) in c2w.iter_mut().enumerate().take(3) {
                        row[3] = (row[3] - c[i]) / f64::from(n.radius);
                    }
                }
                View::from_pose(c2w, k).map(Some).map_err(err)
            })
            .filter_map(Result::transpose)
            .collect()
    }

    /// Whether the views' poses depend on the object (BOP's are in the
    /// mesh file's frame).
    pub fn is_per_object(&self) -> bool {
        self.format == CameraFileFormat::Bop
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_of_quarter_turns() {
        // 90 degrees about z: (cos 45, 0, 0, sin 45) maps x to y.
        let h = 0.5f64.sqrt();
        let r = rotation_of_quaternion([h, 0.0, 0.0, h]);
        let want = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - want[i][j]).abs() < 1e-15, "{r:?}");
            }
        }
    }

    /// By hand: R = identity, t = (0, 0, 5): the camera at z = -5 looking
    /// down +z (OpenCV); in OpenGL axes its x is +x, y is -y, z (backward)
    /// is -z.
    #[test]
    fn opencv_poses_become_opengl_camera_to_world() {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let m = c2w_of_cv(&id, &[0.0, 0.0, 5.0]);
        assert_eq!(m, [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, -5.0], [0.0, 0.0, 0.0, 1.0]]);
    }
}
