//! The camera of a view and the camera files written for it: NeRF /
//! nerfstudio `transforms.json`, OpenCV JSON and COLMAP text.
//!
//! Conventions (docs/dataset.md says the same):
//!
//! - glint's camera is OpenGL's: +x right, +y up, looking down -z. The
//!   NeRF `transform_matrix` is that camera's camera-to-world matrix.
//! - OpenCV and COLMAP cameras look down +z with +y down: their
//!   world-to-camera rotation is diag(1, -1, -1) times OpenGL's.
//! - Pixel centres: nerfstudio and COLMAP put the centre of pixel (i, j) at
//!   (i + 0.5, j + 0.5), so the principal point is (w / 2, h / 2); OpenCV
//!   puts it at (i, j), so its K has ((w - 1) / 2, (h - 1) / 2).
//! - Square pixels: fl_x = fl_y = (h / 2) / tan(fov_y / 2), and
//!   camera_angle_x = 2 atan(w / (2 fl_x)).

use glam::{Mat4, Vec3};
use serde_json::{json, Value};

use super::views::ViewPoint;
use crate::camera::Camera;
use crate::frame::{Aov, Frame};
use crate::scene::model::orbit_camera;

/// The camera of view `v` of an object normalised to the unit sphere:
/// [`orbit_camera`] about the origin, radius 1.
pub fn view_camera(v: &ViewPoint) -> Camera {
    orbit_camera(Vec3::ZERO, 1.0, (v.azimuth, v.elevation), v.fov_y_deg, v.distance)
}

/// Pinhole intrinsics in pixels, pixel centres at +0.5 (nerfstudio,
/// COLMAP).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length in pixels along x.
    pub fl_x: f64,
    /// Focal length in pixels along y.
    pub fl_y: f64,
    /// Principal point x: w / 2.
    pub cx: f64,
    /// Principal point y: h / 2.
    pub cy: f64,
}

impl Intrinsics {
    /// The intrinsics of a vertical field of view on a `width` x `height`
    /// image with square pixels (the projection glint renders).
    pub fn new(fov_y_deg: f32, width: u32, height: u32) -> Intrinsics {
        let f = 0.5 * f64::from(height) / (0.5 * f64::from(fov_y_deg).to_radians()).tan();
        Intrinsics { width, height, fl_x: f, fl_y: f, cx: 0.5 * f64::from(width), cy: 0.5 * f64::from(height) }
    }

    /// The horizontal field of view in radians: 2 atan(w / (2 fl_x)).
    pub fn camera_angle_x(&self) -> f64 {
        2.0 * (f64::from(self.width) / (2.0 * self.fl_x)).atan()
    }

    /// The vertical field of view in radians: 2 atan(h / (2 fl_y)).
    pub fn camera_angle_y(&self) -> f64 {
        2.0 * (f64::from(self.height) / (2.0 * self.fl_y)).atan()
    }
    /// OpenCV's K (rows), whose pixel centres are at integers: the
    /// principal point half a pixel before these intrinsics' (OpenCV's and
    /// BOP's camera files).
    pub fn opencv_k(&self) -> [[f64; 3]; 3] {
        [[self.fl_x, 0.0, self.cx - 0.5], [0.0, self.fl_y, self.cy - 0.5], [0.0, 0.0, 1.0]]
    }
}

/// The ray distance of every pixel of `frame` (which holds the depth AOV):
/// its planar depth times the length of its centre's ray per unit of depth,
/// `sqrt(1 + ((u - cx) / f)^2 + ((v - cy) / f)^2)` with `u = i + 0.5`, `v =
/// j + 0.5` and the [`Intrinsics`] of the vertical field of view
/// `fov_y_deg` (in f64, rounded once). Empty pixels (infinite depth) stay
/// infinite.
pub fn ray_distance(frame: &Frame, fov_y_deg: f32) -> Vec<f32> {
    let k = Intrinsics::new(fov_y_deg, frame.width, frame.height);
    let depth = frame.aov(Aov::Depth).map_or(&[][..], |b| &b.data[..]);
    let width = frame.width as usize;
    depth
        .iter()
        .enumerate()
        .map(|(p, &z)| {
            let (i, j) = ((p % width) as f64, (p / width) as f64);
            let (x, y) = ((i + 0.5 - k.cx) / k.fl_x, (j + 0.5 - k.cy) / k.fl_y);
            (f64::from(z) * (1.0 + x * x + y * y).sqrt()) as f32
        })
        .collect()
}

/// The normals of `frame` (its world-space normal AOV) in `camera`'s OpenCV
/// axes: `R n` with [`world_to_camera_cv`]'s R (in f64, rounded once).
/// Empty pixels (zero normals) stay zero.
pub fn camera_normals(frame: &Frame, camera: &Camera) -> Vec<f32> {
    let (r, _) = world_to_camera_cv(camera);
    let normals = frame.aov(Aov::Normal).map_or(&[][..], |b| &b.data[..]);
    normals
        .chunks_exact(3)
        .flat_map(|n| {
            let n = [n[0], n[1], n[2]].map(f64::from);
            r.map(|row| (row[0] * n[0] + row[1] * n[1] + row[2] * n[2]) as f32)
        })
        .collect()
}

/// Camera-to-world of `camera`, OpenGL axes, as rows: the columns are the
/// camera's right, up and backward axes in world space (the transpose of
/// the rotation glint's `view_from_world` uses) and the eye.
pub fn camera_to_world_gl(camera: &Camera) -> [[f64; 4]; 4] {
    let view = camera.view_from_world();
    let eye = camera.eye;
    let mut m = [[0.0; 4]; 4];
    for (row, m_row) in m.iter_mut().enumerate().take(3) {
        for (col, value) in m_row.iter_mut().enumerate().take(3) {
            // c2w rotation = transpose of w2c's.
            *value = f64::from(view.row(col)[row]);
        }
        m_row[3] = f64::from(eye[row]);
    }
    m[3][3] = 1.0;
    m
}

/// World-to-camera of `camera` in OpenCV / COLMAP axes (+y down, +z
/// forward): rotation rows and translation, `x_cam = R x_world + t`.
pub fn world_to_camera_cv(camera: &Camera) -> ([[f64; 3]; 3], [f64; 3]) {
    let c2w = camera_to_world_gl(camera);
    let flip = [1.0, -1.0, -1.0];
    let mut r = [[0.0; 3]; 3];
    let mut t = [0.0; 3];
    for (i, (row, t_i)) in r.iter_mut().zip(t.iter_mut()).enumerate() {
        // R_gl = c2w rotation transposed; R_cv = diag(1, -1, -1) R_gl.
        *row = [0, 1, 2].map(|j| flip[i] * c2w[j][i]);
        *t_i = -(0..3).map(|j| row[j] * c2w[j][3]).sum::<f64>();
    }
    (r, t)
}

/// The unit quaternion (w, x, y, z), Hamilton convention, w >= 0, of the
/// rotation matrix `r` (rows).
pub fn quaternion_of(r: &[[f64; 3]; 3]) -> [f64; 4] {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let q = if trace > 0.0 {
        let s = 2.0 * (trace + 1.0).sqrt();
        [0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s]
    } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
        let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
        [(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s]
    } else if r[1][1] > r[2][2] {
        let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
        [(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s]
    } else {
        let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
        [(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s]
    };
    let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    q.map(|c| sign * c / n)
}

/// One view's files, by path relative to the object's folder.
#[derive(Debug, Clone, Default)]
pub struct ViewFiles {
    /// Colour PNG.
    pub color: Option<String>,
    /// Depth EXR.
    pub depth: Option<String>,
    /// Normal EXR.
    pub normal: Option<String>,
    /// Mask PNG.
    pub mask: Option<String>,
}

/// The object's normalisation, as written into the camera files:
/// `p_world = scale * p_file + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    /// The bounding sphere's centre in the file's coordinates.
    pub centre: Vec3,
    /// Its radius in the file's units.
    pub radius: f32,
}

impl Normalization {
    /// 1 / radius.
    pub fn scale(&self) -> f32 {
        1.0 / self.radius
    }

    /// -centre / radius.
    pub fn translation(&self) -> Vec3 {
        -self.centre * self.scale()
    }

    /// The matrix `world_from_file`: `scale` on the diagonal, `translation`
    /// in the last column.
    pub fn matrix(&self) -> Mat4 {
        let s = self.scale();
        Mat4::from_cols(
            glam::Vec4::new(s, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, s, 0.0, 0.0),
            glam::Vec4::new(0.0, 0.0, s, 0.0),
            self.translation().extend(1.0),
        )
    }

    fn json(&self) -> Value {
        let m = self.matrix();
        let rows: Vec<Vec<f32>> = (0..4).map(|r| m.row(r).to_array().to_vec()).collect();
        json!({
            "rule": "p_world = scale * p_file + translation: the bounds' box centre to the origin, half its diagonal to 1",
            "centre": self.centre.to_array(),
            "radius": self.radius,
            "scale": self.scale(),
            "translation": self.translation().to_array(),
            "world_from_file": rows,
        })
    }
}

fn intrinsics_json(k: &Intrinsics) -> serde_json::Map<String, Value> {
    let mut map = serde_json::Map::new();
    map.insert("camera_angle_x".into(), json!(k.camera_angle_x()));
    map.insert("camera_angle_y".into(), json!(k.camera_angle_y()));
    map.insert("fl_x".into(), json!(k.fl_x));
    map.insert("fl_y".into(), json!(k.fl_y));
    map.insert("cx".into(), json!(k.cx));
    map.insert("cy".into(), json!(k.cy));
    map.insert("w".into(), json!(k.width));
    map.insert("h".into(), json!(k.height));
    map
}

/// The NeRF / nerfstudio `transforms.json` of an object's views: the shared
/// intrinsics at the top (`camera_angle_x` for the original NeRF loader,
/// `fl_x fl_y cx cy w h` for nerfstudio and instant-ngp; when the field of
/// view varies, each frame carries its own too), and per frame the OpenGL
/// camera-to-world `transform_matrix` and the files, paths relative to the
/// object's folder WITH their extension (`file_path`, `depth_file_path`,
/// `normal_file_path`, `mask_path`) as nerfstudio reads them. The original
/// NeRF loader appends `.png` to `file_path` itself: for it, strip the
/// extension.
pub fn transforms_json(
    views: &[ViewPoint],
    files: &[ViewFiles],
    width: u32,
    height: u32,
    normalization: &Normalization,
) -> Value {
    let first = Intrinsics::new(views[0].fov_y_deg, width, height);
    let varying = views.iter().any(|v| v.fov_y_deg != views[0].fov_y_deg);
    let mut top = intrinsics_json(&first);
    top.insert("camera_model".into(), json!("OPENCV"));
    for key in ["k1", "k2", "p1", "p2"] {
        top.insert(key.into(), json!(0.0));
    }
    top.insert("normalization".into(), normalization.json());
    let frames: Vec<Value> = views
        .iter()
        .zip(files)
        .map(|(v, f)| {
            let mut frame = serde_json::Map::new();
            for (key, path) in [
                ("file_path", &f.color),
                ("depth_file_path", &f.depth),
                ("normal_file_path", &f.normal),
                ("mask_path", &f.mask),
            ] {
                if let Some(p) = path {
                    frame.insert(key.into(), json!(p));
                }
            }
            frame.insert("transform_matrix".into(), json!(camera_to_world_gl(&view_camera(v))));
            if varying {
                frame.extend(intrinsics_json(&Intrinsics::new(v.fov_y_deg, width, height)));
            }
            frame.insert("azimuth_deg".into(), json!(v.azimuth));
            frame.insert("elevation_deg".into(), json!(v.elevation));
            Value::Object(frame)
        })
        .collect();
    top.insert("frames".into(), Value::Array(frames));
    Value::Object(top)
}

/// OpenCV cameras: per view `K` (pixel centres at integers: cx = (w - 1) / 2),
/// world-to-camera `R` (rows) and `t`, +y down, +z forward.
pub fn opencv_json(views: &[ViewPoint], files: &[ViewFiles], width: u32, height: u32) -> Value {
    let frames: Vec<Value> = views
        .iter()
        .zip(files)
        .map(|(v, f)| {
            let k = Intrinsics::new(v.fov_y_deg, width, height);
            let (r, t) = world_to_camera_cv(&view_camera(v));
            json!({
                "file_path": f.color,
                "width": width,
                "height": height,
                "K": k.opencv_k(),
                "R": r,
                "t": t,
            })
        })
        .collect();
    json!({
        "convention": "OpenCV: x_cam = R x_world + t, +x right, +y down, +z forward; pixel (i, j) centred at (i, j)",
        "frames": frames,
    })
}

/// BOP's camera files, keyed by image id (`"0"`, `"1"`, ...: view `i` is
/// image `i`): `scene_camera.json` (`cam_K` row-major, as OpenCV's K;
/// `cam_R_w2c`, `cam_t_w2c`; `depth_scale`) and `scene_gt.json` (one
/// object, `obj_id` 1, `cam_R_m2c`, `cam_t_m2c`). BOP's lengths are
/// millimetres and its models are the mesh files, so the mesh file's
/// frame is both BOP's world and model frame and its units are taken as
/// millimetres: with `p_world = (p_file - c) / r` (the [`Normalization`])
/// and glint's OpenCV camera `x_cam = R p_world + t` (object radii),
/// `x_cam_mm = R p_file + (r t - R c)`. `depth_scale` is millimetres per
/// step of the `depth16` pass: `r` times the config's `depth_scale`.
pub fn bop_json(views: &[ViewPoint], width: u32, height: u32, n: &Normalization, depth_scale: f32) -> (Value, Value) {
    let (mut cameras, mut gt) = (serde_json::Map::new(), serde_json::Map::new());
    let (c, r) = (n.centre.to_array().map(f64::from), f64::from(n.radius));
    for (i, v) in views.iter().enumerate() {
        let k = Intrinsics::new(v.fov_y_deg, width, height);
        let (rot, t) = world_to_camera_cv(&view_camera(v));
        let t_mm: Vec<f64> = (0..3).map(|row| r * t[row] - (0..3).map(|j| rot[row][j] * c[j]).sum::<f64>()).collect();
        let rot: Vec<f64> = rot.iter().flatten().copied().collect();
        let cam_k: Vec<f64> = k.opencv_k().concat();
        cameras.insert(
            i.to_string(),
            json!({ "cam_K": cam_k, "cam_R_w2c": rot, "cam_t_w2c": t_mm, "depth_scale": r * f64::from(depth_scale) }),
        );
        gt.insert(i.to_string(), json!([{ "cam_R_m2c": rot, "cam_t_m2c": t_mm, "obj_id": 1 }]));
    }
    (Value::Object(cameras), Value::Object(gt))
}

/// COLMAP text: `cameras.txt` (one PINHOLE camera per distinct field of view,
/// principal point at (w / 2, h / 2): COLMAP centres pixels at +0.5),
/// `images.txt` (world-to-camera Hamilton quaternion QW QX QY QZ and
/// translation; NAME relative to the image folder, every second line empty:
/// no 2D points) and `points3D.txt` (empty). `names[i]` is view i's image.
pub fn colmap_text(views: &[ViewPoint], names: &[String], width: u32, height: u32) -> (String, String, String) {
    let mut fovs: Vec<f32> = Vec::new();
    let mut cameras = String::from(
        "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n",
    );
    let mut images = String::from(
        "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n",
    );
    for (i, (v, name)) in views.iter().zip(names).enumerate() {
        let camera_id = match fovs.iter().position(|f| *f == v.fov_y_deg) {
            Some(p) => p + 1,
            None => {
                fovs.push(v.fov_y_deg);
                let k = Intrinsics::new(v.fov_y_deg, width, height);
                cameras.push_str(&format!(
                    "{} PINHOLE {width} {height} {} {} {} {}\n",
                    fovs.len(),
                    k.fl_x,
                    k.fl_y,
                    k.cx,
                    k.cy
                ));
                fovs.len()
            }
        };
        let (r, t) = world_to_camera_cv(&view_camera(v));
        let q = quaternion_of(&r);
        images.push_str(&format!(
            "{} {} {} {} {} {} {} {} {camera_id} {name}\n\n",
            i + 1,
            q[0],
            q[1],
            q[2],
            q[3],
            t[0],
            t[1],
            t[2]
        ));
    }
    let points = "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[]\n"
        .to_string();
    (cameras, images, points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::AovBuffer;

    /// A frame of `width` x `height` holding only `aov`'s `data`.
    fn frame_with(width: u32, height: u32, aov: Aov, data: Vec<f32>) -> Frame {
        Frame { width, height, color: Vec::new(), aovs: vec![AovBuffer { aov, data }], stats: Default::default() }
    }

    /// By hand: 4 x 2 pixels at 90 degrees vertically, so f = (2 / 2) /
    /// tan 45 = 1 pixel and the principal point is (2, 1); pixel (0, 0)'s
    /// centre is (-1.5, -0.5) from it, its ray sqrt(1 + 2.25 + 0.25) long
    /// per unit of depth; pixel (2, 1)'s is (0.5, 0.5) off, sqrt(1.5).
    #[test]
    fn ray_distance_is_depth_along_each_pixel_centres_ray() {
        let mut depth = vec![2.0; 8];
        depth[1] = f32::INFINITY;
        let d = ray_distance(&frame_with(4, 2, Aov::Depth, depth), 90.0);
        assert!((d[0] - 2.0 * 3.5f32.sqrt()).abs() < 1e-5, "{}", d[0]);
        assert!(d[1].is_infinite());
        assert!((d[6] - 2.0 * 1.5f32.sqrt()).abs() < 1e-5, "{}", d[6]);
    }

    /// By hand: a camera on +z looking at the origin, up +y: OpenCV's +x is
    /// world +x, +y is world -y (down), +z is world -z (forward). A normal
    /// facing the camera is -z in camera space; zero (empty) stays zero.
    #[test]
    fn camera_normals_are_in_opencv_axes() {
        let camera = Camera { eye: Vec3::new(0.0, 0.0, 5.0), ..Camera::default() };
        let normals = vec![0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let n = camera_normals(&frame_with(2, 2, Aov::Normal, normals), &camera);
        let want = [0.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for (a, b) in n.iter().zip(want) {
            assert!((a - b).abs() < 1e-6, "{n:?}");
        }
    }

    fn view() -> ViewPoint {
        ViewPoint { azimuth: 37.0, elevation: 21.0, distance: 3.0, fov_y_deg: 50.0 }
    }

    /// Project with the OpenGL camera-to-world and the intrinsics by hand.
    fn project_gl(c2w: &[[f64; 4]; 4], k: &Intrinsics, p: [f64; 3]) -> (f64, f64) {
        let d = [p[0] - c2w[0][3], p[1] - c2w[1][3], p[2] - c2w[2][3]];
        // Camera coordinates: the dot products with the axes (columns).
        let c: Vec<f64> = (0..3).map(|j| (0..3).map(|i| c2w[i][j] * d[i]).sum()).collect();
        (k.cx + k.fl_x * c[0] / -c[2], k.cy - k.fl_y * c[1] / -c[2])
    }

    #[test]
    fn the_matrices_agree_with_the_renderers_projection() {
        let v = view();
        let camera = view_camera(&v);
        let (w, h) = (320u32, 200u32);
        let clip = camera.clip_from_view(w as f32 / h as f32) * camera.view_from_world();
        let k = Intrinsics::new(v.fov_y_deg, w, h);
        let c2w = camera_to_world_gl(&camera);
        for p in [[0.0, 0.0, 0.0], [0.3, -0.2, 0.5], [-0.7, 0.4, 0.1]] {
            let q = clip * glam::Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, 1.0);
            // NDC to pixels, row 0 at the top, pixel edges at integers.
            let px = (f64::from(q.x / q.w) + 1.0) * 0.5 * f64::from(w);
            let py = (1.0 - f64::from(q.y / q.w)) * 0.5 * f64::from(h);
            let (x, y) = project_gl(&c2w, &k, p);
            assert!((x - px).abs() < 1e-3 && (y - py).abs() < 1e-3, "{p:?}: {x},{y} vs {px},{py}");
            // OpenCV: x_cam = R p + t, pixel = K x_cam / z, then +0.5 to edges.
            let (r, t) = world_to_camera_cv(&camera);
            let xc: Vec<f64> = (0..3).map(|i| (0..3).map(|j| r[i][j] * p[j]).sum::<f64>() + t[i]).collect();
            assert!(xc[2] > 0.0);
            let u = k.fl_x * xc[0] / xc[2] + (k.cx - 0.5) + 0.5;
            let vv = k.fl_y * xc[1] / xc[2] + (k.cy - 0.5) + 0.5;
            assert!((u - px).abs() < 1e-3 && (vv - py).abs() < 1e-3, "cv {u},{vv} vs {px},{py}");
        }
        assert!((k.camera_angle_x() - 2.0 * (f64::from(w) / (2.0 * k.fl_x)).atan()).abs() < 1e-15);
        assert!((k.camera_angle_y() - 50f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn quaternions_give_back_the_rotation() {
        for v in [
            view(),
            ViewPoint { azimuth: 180.0, elevation: -89.0, ..view() },
            ViewPoint { azimuth: 270.0, elevation: 90.0, ..view() },
        ] {
            let (r, _) = world_to_camera_cv(&view_camera(&v));
            let [w, x, y, z] = quaternion_of(&r);
            // The Hamilton quaternion's matrix.
            let m = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
            ];
            for i in 0..3 {
                for j in 0..3 {
                    assert!((m[i][j] - r[i][j]).abs() < 1e-6, "{v:?} {i}{j}");
                }
            }
            assert!(w >= 0.0);
        }
    }

    #[test]
    fn normalization_maps_the_bounds_to_the_unit_sphere() {
        let n = Normalization { centre: Vec3::new(1.0, 2.0, 3.0), radius: 4.0 };
        let m = n.matrix();
        assert_eq!(m.transform_point3(Vec3::new(1.0, 2.0, 3.0)), Vec3::ZERO);
        assert_eq!(m.transform_point3(Vec3::new(5.0, 2.0, 3.0)), Vec3::X);
    }
}
