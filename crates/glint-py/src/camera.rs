//! `glint.Camera`: look-at cameras (perspective and orthographic), and
//! cameras given by OpenCV intrinsics and extrinsics or OpenGL matrices, with
//! the conversions between the two conventions (`docs/cameras.md`).
//!
//! OpenCV's camera looks down +z with x right and y down, and its pixel
//! coordinates put the centre of the top-left pixel at (0, 0). glint's (and
//! OpenGL's) eye looks down -z with x right and y up, and its pixel (x, y)
//! covers `[x, x+1] x [y, y+1]` with row 0 at the top, so the centre of the
//! top-left pixel is (0.5, 0.5). The conversions below keep every world point
//! on the same pixel: `u_glint = u_opencv + 0.5`, `v_glint = v_opencv + 0.5`.

use glam::{DMat3, DMat4, DVec3, DVec4, Vec3};
use glint::{Camera, CameraMatrices, ImageSettings, Projection};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{dmat4, dmat4_to_numpy, dvec3, float_block, float_rows, tuple3, vec3};
use glint::pipeline::MAX_IMAGE_SIZE;

/// `(K, R, t)` as NumPy arrays.
type OpenCv<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// `(view, projection)` as NumPy arrays.
type OpenGl<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// How the view is defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// A look-at camera; its projection takes the aspect ratio of the image.
    LookAt(Camera),
    /// Fixed matrices (from OpenCV intrinsics or OpenGL matrices).
    Matrices(CameraMatrices),
}

/// A camera: where it is, where it looks, how it projects.
#[pyclass(name = "Camera", module = "glint", frozen, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PyCamera {
    /// The view.
    pub view: View,
    /// The image size the camera was made for, if any.
    pub size: Option<(u32, u32)>,
}

/// OpenCV's camera axes (x right, y down, z forward) from OpenGL's eye axes
/// (x right, y up, z backward) and back: a half turn about x.
const FLIP_YZ: DMat4 = DMat4::from_cols(DVec4::X, DVec4::NEG_Y, DVec4::NEG_Z, DVec4::W);

fn value_error(message: String) -> PyErr {
    PyValueError::new_err(message)
}

/// A core rule's error as a `ValueError` naming Python's argument
/// (`height` is `view_height` here).
fn core_error(err: glint::Error) -> PyErr {
    match err {
        glint::Error::Field { field, message, .. } => {
            let argument = if field == "height" { "view_height" } else { field.as_str() };
            value_error(format!("{argument}: {message}"))
        }
        other => value_error(other.to_string()),
    }
}

/// An image edge given by the user ([`ImageSettings::validate_size`]).
pub fn image_edge(value: i64, name: &str) -> PyResult<u32> {
    let edge = u32::try_from(value).unwrap_or(0);
    ImageSettings::validate_size(name, edge).map_err(|_| {
        // The core's message, with the value as given (it may not fit a u32).
        value_error(format!("{name}: must be in 1..={MAX_IMAGE_SIZE}, got {value}"))
    })?;
    Ok(edge)
}

fn optional_size(width: Option<i64>, height: Option<i64>) -> PyResult<Option<(u32, u32)>> {
    match (width, height) {
        (None, None) => Ok(None),
        (Some(w), Some(h)) => Ok(Some((image_edge(w, "width")?, image_edge(h, "height")?))),
        _ => Err(value_error("width and height: give both or neither".to_string())),
    }
}

/// A look-at camera held to the scene format's `[camera]` rules
/// ([`Camera::validate`]), naming the argument.
fn look_at_camera(
    eye: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    up: Option<&Bound<'_, PyAny>>,
    projection: Projection,
    near: f64,
    far: f64,
) -> PyResult<Camera> {
    let eye = vec3(eye, "eye")?;
    let target = vec3(target, "target")?;
    let up = match up {
        Some(u) => vec3(u, "up")?,
        None => Vec3::Y,
    };
    let camera = Camera { eye, target, up, projection, near: near as f32, far: far as f32 };
    camera.validate().map_err(core_error)?;
    Ok(camera)
}

/// Whether the upper 3 x 3 of `m` is a rotation (orthonormal, det +1).
fn is_rotation(r: DMat3) -> bool {
    let e = r.transpose() * r - DMat3::IDENTITY;
    let error = e.to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    error < 1e-4 && (r.determinant() - 1.0).abs() < 1e-4
}

/// `R` as a 3 x 3 rotation matrix or a Rodrigues vector (OpenCV's `rvec`).
fn rotation(obj: &Bound<'_, PyAny>) -> PyResult<DMat3> {
    let shape: Vec<usize> = crate::arrays::shape(obj)?;
    let r = if shape.iter().product::<usize>() == 3 && shape.len() <= 2 {
        let v = float_block(&crate::arrays::reshaped(obj, 3)?, "R", &[3])?;
        let v = DVec3::new(v[0], v[1], v[2]);
        let angle = v.length();
        if angle == 0.0 {
            DMat3::IDENTITY
        } else {
            DMat3::from_axis_angle(v / angle, angle)
        }
    } else {
        let v = float_block(obj, "R", &[3, 3])?;
        DMat3::from_cols_array(&[v[0], v[3], v[6], v[1], v[4], v[7], v[2], v[5], v[8]])
    };
    if !is_rotation(r) {
        return Err(value_error(
            "R: must be a rotation matrix (orthonormal, determinant +1) or a Rodrigues vector".to_string(),
        ));
    }
    Ok(r)
}

/// glint's `clip_from_view` for OpenCV intrinsics `K` at `width` x `height`.
fn clip_from_view_of_k(k: DMat3, width: f64, height: f64, near: f64, far: f64) -> DMat4 {
    let (fx, s, cx) = (k.x_axis.x, k.y_axis.x, k.z_axis.x);
    let (fy, cy) = (k.y_axis.y, k.z_axis.y);
    // Rows as on paper; see docs/cameras.md for the derivation.
    let rows = [
        [2.0 * fx / width, -2.0 * s / width, 1.0 - 2.0 * (cx + 0.5) / width, 0.0],
        [0.0, 2.0 * fy / height, 2.0 * (cy + 0.5) / height - 1.0, 0.0],
        [0.0, 0.0, -(far + near) / (far - near), -2.0 * far * near / (far - near)],
        [0.0, 0.0, -1.0, 0.0],
    ];
    DMat4::from_cols_array_2d(&rows).transpose()
}

impl PyCamera {
    /// The image size to render at: the arguments, else the camera's own
    /// size, else `fallback` (the scene's).
    pub fn resolve_size(&self, width: Option<u32>, height: Option<u32>, fallback: (u32, u32)) -> (u32, u32) {
        let (w, h) = self.size.unwrap_or(fallback);
        (width.unwrap_or(w), height.unwrap_or(h))
    }

    /// The pipeline's matrices for an image of `width` x `height`.
    pub fn matrices(&self, width: u32, height: u32) -> CameraMatrices {
        match self.view {
            View::LookAt(camera) => CameraMatrices::new(&camera, width, height),
            View::Matrices(m) => m,
        }
    }

    fn size_for(&self, width: Option<i64>, height: Option<i64>, what: &str) -> PyResult<(u32, u32)> {
        if let Some(size) = optional_size(width, height)? {
            return Ok(size);
        }
        self.size.ok_or_else(|| {
            value_error(format!("{what} needs the image size: pass width and height (this camera has none)"))
        })
    }

    fn double_matrices(&self, width: u32, height: u32) -> (DMat4, DMat4) {
        let m = self.matrices(width, height);
        (m.view_from_world.as_dmat4(), m.clip_from_view.as_dmat4())
    }
}

#[pymethods]
impl PyCamera {
    /// A perspective camera at `eye` looking at `target` (gluLookAt and
    /// gluPerspective): `fov_y` is the vertical field of view in degrees; the
    /// aspect ratio is the image's. `width`/`height`, if given, are the image
    /// size it renders at by default.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=None, fov_y=45.0, near=0.1, far=100.0, width=None, height=None))]
    #[allow(clippy::too_many_arguments)]
    fn look_at(
        eye: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        up: Option<&Bound<'_, PyAny>>,
        fov_y: f64,
        near: f64,
        far: f64,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<Self> {
        let projection = Projection::Perspective { fov_y_deg: fov_y as f32 };
        let camera = look_at_camera(eye, target, up, projection, near, far)?;
        Ok(PyCamera { view: View::LookAt(camera), size: optional_size(width, height)? })
    }

    /// An orthographic (parallel) camera at `eye` looking at `target` (glOrtho):
    /// `view_height` is the height of the view volume in world units.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=None, view_height=2.0, near=0.1, far=100.0, width=None, height=None))]
    #[allow(clippy::too_many_arguments)]
    fn orthographic(
        eye: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        up: Option<&Bound<'_, PyAny>>,
        view_height: f64,
        near: f64,
        far: f64,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<Self> {
        let projection = Projection::Orthographic { height: view_height as f32 };
        let camera = look_at_camera(eye, target, up, projection, near, far)?;
        Ok(PyCamera { view: View::LookAt(camera), size: optional_size(width, height)? })
    }

    /// A pinhole camera from OpenCV's model: `K` the 3 x 3 intrinsics (pixels;
    /// skew allowed, principal point anywhere), `R` (3 x 3 rotation, or a
    /// Rodrigues vector) and `t` (3) the world-to-camera transform
    /// `x_cam = R x_world + t`, camera axes x right, y down, z forward, for an
    /// image of `width` x `height`. A world point that OpenCV projects to
    /// pixel (u, v) lands on glint's pixel centre (u + 0.5, v + 0.5).
    #[staticmethod]
    #[pyo3(name = "from_opencv", signature = (K, R, t, width, height, near=0.1, far=100.0))]
    #[allow(non_snake_case)]
    fn from_opencv(
        K: &Bound<'_, PyAny>,
        R: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
        width: i64,
        height: i64,
        near: f64,
        far: f64,
    ) -> PyResult<Self> {
        let (w, h) = (image_edge(width, "width")?, image_edge(height, "height")?);
        Camera::validate_clipping(near as f32, far as f32).map_err(core_error)?;
        let k = float_block(K, "K", &[3, 3])?;
        if k[8] == 0.0 {
            return Err(value_error("K: K[2, 2] must not be 0".to_string()));
        }
        let k: Vec<f64> = k.iter().map(|v| v / k[8]).collect();
        if k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 {
            return Err(value_error("K: must be upper triangular [[fx, s, cx], [0, fy, cy], [0, 0, 1]]".to_string()));
        }
        if k[0] <= 0.0 || k[4] <= 0.0 {
            return Err(value_error(format!("K: fx and fy must be > 0, got {} and {}", k[0], k[4])));
        }
        let k = DMat3::from_cols_array(&[k[0], k[3], k[6], k[1], k[4], k[7], k[2], k[5], k[8]]);
        let r = rotation(R)?;
        let t_shape = crate::arrays::shape(t)?;
        if t_shape.iter().product::<usize>() != 3 || t_shape.len() > 2 {
            return Err(value_error(format!("t: must have 3 elements (shape (3,) or (3, 1)), got shape {t_shape:?}")));
        }
        let t = DVec3::from_array(dvec3(&crate::arrays::reshaped(t, 3)?, "t")?);
        let cv_from_world =
            DMat4::from_cols(r.x_axis.extend(0.0), r.y_axis.extend(0.0), r.z_axis.extend(0.0), t.extend(1.0));
        let view_from_world = FLIP_YZ * cv_from_world;
        let clip_from_view = clip_from_view_of_k(k, w as f64, h as f64, near, far);
        let m = CameraMatrices { view_from_world: view_from_world.as_mat4(), clip_from_view: clip_from_view.as_mat4() };
        Ok(PyCamera { view: View::Matrices(m), size: Some((w, h)) })
    }

    /// A camera from OpenGL matrices: `view` (world to eye, rigid) and
    /// `projection` (eye to clip), 4 x 4 each, written as on paper
    /// (`p' = M @ p`; transpose a column-major `glGetFloatv` array).
    #[staticmethod]
    #[pyo3(signature = (view, projection, width=None, height=None))]
    fn from_opengl(
        view: &Bound<'_, PyAny>,
        projection: &Bound<'_, PyAny>,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<Self> {
        let v = dmat4(view, "view")?;
        let p = dmat4(projection, "projection")?;
        if v.row(3) != DVec4::W || !is_rotation(DMat3::from_mat4(v)) {
            return Err(value_error(
                "view: must be rigid (a rotation and a translation, last row 0 0 0 1)".to_string(),
            ));
        }
        if p.determinant().abs() < 1e-300 {
            return Err(value_error("projection: must be invertible".to_string()));
        }
        let m = CameraMatrices { view_from_world: v.as_mat4(), clip_from_view: p.as_mat4() };
        Ok(PyCamera { view: View::Matrices(m), size: optional_size(width, height)? })
    }

    /// This camera with a default image size.
    fn with_size(&self, width: i64, height: i64) -> PyResult<Self> {
        Ok(PyCamera { view: self.view, size: Some((image_edge(width, "width")?, image_edge(height, "height")?)) })
    }

    /// `(view, projection)`: OpenGL's matrices, 4 x 4 float64 each, as on
    /// paper. A look-at camera needs the image size (its own or the arguments).
    #[pyo3(signature = (width=None, height=None))]
    #[allow(clippy::wrong_self_convention)]
    fn to_opengl<'py>(&self, py: Python<'py>, width: Option<i64>, height: Option<i64>) -> PyResult<OpenGl<'py>> {
        let (w, h) = match self.view {
            View::Matrices(_) => (1, 1),
            View::LookAt(_) => self.size_for(width, height, "to_opengl")?,
        };
        let (v, p) = self.double_matrices(w, h);
        Ok((dmat4_to_numpy(py, v), dmat4_to_numpy(py, p)))
    }

    /// `(K, R, t)`: OpenCV's intrinsics (3 x 3), rotation (3 x 3) and
    /// translation (3,) such that `K (R x + t)` projects a world point x to
    /// OpenCV pixel coordinates. Exact for pinhole projections without skew
    /// in the z row; an orthographic camera has no K and raises ValueError.
    #[pyo3(signature = (width=None, height=None))]
    #[allow(clippy::wrong_self_convention)]
    fn to_opencv<'py>(&self, py: Python<'py>, width: Option<i64>, height: Option<i64>) -> PyResult<OpenCv<'py>> {
        if let View::LookAt(Camera { projection: Projection::Orthographic { .. }, .. }) = self.view {
            return Err(value_error("to_opencv: an orthographic camera has no pinhole intrinsics".to_string()));
        }
        let (w, h) = self.size_for(width, height, "to_opencv")?;
        let (v, p) = self.double_matrices(w, h);
        let (w, h) = (w as f64, h as f64);
        // Normalize so that the w row is (0, 0, -1, 0).
        let c = p.row(3);
        let perspective = c.x == 0.0 && c.y == 0.0 && c.w == 0.0 && c.z < 0.0;
        if !perspective || p.row(0).w != 0.0 || p.row(1).w != 0.0 || p.row(1).x != 0.0 {
            return Err(value_error(
                "to_opencv: the projection is not a pinhole projection (its last row must be 0 0 -c 0, c > 0)"
                    .to_string(),
            ));
        }
        let p = p * (-1.0 / c.z);
        let (r0, r1) = (p.row(0), p.row(1));
        let fx = r0.x * w / 2.0;
        let s = -r0.y * w / 2.0;
        let cx = (1.0 - r0.z) * w / 2.0 - 0.5;
        let fy = r1.y * h / 2.0;
        let cy = (r1.z + 1.0) * h / 2.0 - 0.5;
        let k = Array2::from_shape_vec((3, 3), vec![fx, s, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]).expect("9");
        let cv = FLIP_YZ * v;
        let rows: Vec<f64> = (0..3).flat_map(|i| cv.row(i).truncate().to_array()).collect();
        let r = Array2::from_shape_vec((3, 3), rows).expect("9");
        let t = vec![cv.w_axis.x, cv.w_axis.y, cv.w_axis.z];
        Ok((PyArray2::from_owned_array(py, k), PyArray2::from_owned_array(py, r), PyArray1::from_vec(py, t)))
    }

    /// Project world points `(N, 3)` to `(N, 3)` float64 rows `(x, y, depth)`:
    /// glint pixel coordinates (the centre of pixel (i, j) is (i + 0.5, j + 0.5),
    /// row 0 at the top; subtract 0.5 for OpenCV's) and the eye-space depth
    /// (the depth AOV). Points behind a perspective camera get NaN x and y.
    #[pyo3(signature = (points, width=None, height=None))]
    fn project<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (w, h) = self.size_for(width, height, "project")?;
        let (v, p) = self.double_matrices(w, h);
        // float_rows checks the shape and finiteness; read again in f64.
        float_rows(points, "points", &[3])?;
        let array = points.py().import("numpy")?.call_method1("asarray", (points, "float64"))?;
        let array = array.cast::<PyArray2<f64>>().map_err(PyErr::from)?.readonly();
        let view = array.as_array();
        let mut out = Vec::with_capacity(view.nrows() * 3);
        for row in view.outer_iter() {
            let eye = v * DVec4::new(row[0], row[1], row[2], 1.0);
            let clip = p * eye;
            let (x, y) = if clip.w > 0.0 {
                ((clip.x / clip.w + 1.0) * 0.5 * w as f64, (1.0 - clip.y / clip.w) * 0.5 * h as f64)
            } else {
                (f64::NAN, f64::NAN)
            };
            out.extend_from_slice(&[x, y, -eye.z]);
        }
        let rows = view.nrows();
        Ok(PyArray2::from_owned_array(py, Array2::from_shape_vec((rows, 3), out).expect("3 per row")))
    }

    /// The image width the camera was made for, or None.
    #[getter]
    fn width(&self) -> Option<u32> {
        self.size.map(|s| s.0)
    }

    /// The image height the camera was made for, or None.
    #[getter]
    fn height(&self) -> Option<u32> {
        self.size.map(|s| s.1)
    }

    /// The eye (centre of projection) in world space.
    #[getter]
    fn eye(&self) -> (f64, f64, f64) {
        match self.view {
            View::LookAt(c) => tuple3(c.eye),
            View::Matrices(m) => {
                let e = m.view_from_world.as_dmat4().inverse().transform_point3(DVec3::ZERO);
                (e.x, e.y, e.z)
            }
        }
    }

    /// `"perspective"`, `"orthographic"` (look-at cameras) or `"matrices"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.view {
            View::LookAt(Camera { projection: Projection::Perspective { .. }, .. }) => "perspective",
            View::LookAt(Camera { projection: Projection::Orthographic { .. }, .. }) => "orthographic",
            View::Matrices(_) => "matrices",
        }
    }

    fn __repr__(&self) -> String {
        let size = self.size.map_or(String::new(), |(w, h)| format!(", width={w}, height={h}"));
        match self.view {
            View::LookAt(c) => {
                let what = match c.projection {
                    Projection::Perspective { fov_y_deg } => format!("look_at(fov_y={fov_y_deg}"),
                    Projection::Orthographic { height } => format!("orthographic(view_height={height}"),
                };
                format!(
                    "glint.Camera.{what}, eye={:?}, target={:?}, up={:?}, near={}, far={}{size})",
                    tuple3(c.eye),
                    tuple3(c.target),
                    tuple3(c.up),
                    c.near,
                    c.far
                )
            }
            View::Matrices(_) => format!("glint.Camera(matrices, eye={:?}{size})", self.eye()),
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let c = slf.get();
        let state: Vec<f64> = match c.view {
            View::LookAt(cam) => {
                let (kind, value) = match cam.projection {
                    Projection::Perspective { fov_y_deg } => (0.0, fov_y_deg),
                    Projection::Orthographic { height } => (1.0, height),
                };
                let mut s = vec![kind, value as f64, cam.near as f64, cam.far as f64];
                s.extend([cam.eye, cam.target, cam.up].iter().flat_map(|v| v.to_array().map(|x| x as f64)));
                s
            }
            View::Matrices(m) => {
                let mut s = vec![2.0];
                s.extend(m.view_from_world.to_cols_array().iter().map(|&x| x as f64));
                s.extend(m.clip_from_view.to_cols_array().iter().map(|&x| x as f64));
                s
            }
        };
        let rebuild = py.import("glint._glint")?.getattr("_camera_from_state")?;
        Ok((rebuild, (state, c.size).into_pyobject(py)?))
    }
}

/// The unpickling constructor of `Camera`.
#[pyfunction]
pub fn _camera_from_state(state: Vec<f64>, size: Option<(u32, u32)>) -> PyResult<PyCamera> {
    let bad = || value_error("not a glint camera state".to_string());
    let f = |i: usize| state.get(i).map(|&x| x as f32).ok_or_else(bad);
    let v3 = |i: usize| -> PyResult<Vec3> { Ok(Vec3::new(f(i)?, f(i + 1)?, f(i + 2)?)) };
    let view = match state.first().copied() {
        Some(k) if k == 0.0 || k == 1.0 => {
            let projection = if k == 0.0 {
                Projection::Perspective { fov_y_deg: f(1)? }
            } else {
                Projection::Orthographic { height: f(1)? }
            };
            View::LookAt(Camera { projection, near: f(2)?, far: f(3)?, eye: v3(4)?, target: v3(7)?, up: v3(10)? })
        }
        Some(k) if k == 2.0 && state.len() == 33 => {
            let cols = |o: usize| -> [f32; 16] { std::array::from_fn(|i| state[o + i] as f32) };
            View::Matrices(CameraMatrices {
                view_from_world: glam::Mat4::from_cols_array(&cols(1)),
                clip_from_view: glam::Mat4::from_cols_array(&cols(17)),
            })
        }
        _ => return Err(bad()),
    };
    Ok(PyCamera { view, size })
}
