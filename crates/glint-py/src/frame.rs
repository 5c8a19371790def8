//! `glint.Frame`: a rendered picture as NumPy arrays.
//!
//! The core's buffers are moved into NumPy arrays without a copy: `rgba` is
//! the core's `(H, W, 4)` float32 colour buffer itself and `color` a view of
//! its first three channels; each AOV is its core buffer. Saving copies the
//! arrays back into a core `Frame` (so a file holds what the arrays hold,
//! even after in-place edits) and writes it with `glint::output`.

use std::path::PathBuf;

use glint::output::{aov_path, write_aov, write_color};
use glint::{Aov, AovBuffer, Frame, RenderStats};
use numpy::ndarray::{Array3, ArrayD, IxDyn};
use numpy::{PyArray3, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyEllipsis, PySlice, PyTuple};

use crate::error::to_py_err;

/// A rendered picture: colour and the AOVs that were asked for.
#[pyclass(name = "Frame", module = "glint", frozen)]
pub struct PyFrame {
    width: u32,
    height: u32,
    rgba: Py<PyArray3<f32>>,
    aovs: Vec<(Aov, Py<PyArrayDyn<f32>>)>,
    stats: RenderStats,
}

/// Parse an AOV name, or a `ValueError` listing the names.
pub fn aov_named(name: &str) -> PyResult<Aov> {
    Aov::from_name(name.trim()).ok_or_else(|| {
        let names: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
        PyValueError::new_err(format!("aovs: unknown AOV {name:?}; the AOVs are: {} (or \"all\")", names.join(", ")))
    })
}

/// 8-bit quantization, round to nearest (the core's `Frame::rgba8`).
fn quantize(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl PyFrame {
    /// Move a core frame's buffers into NumPy arrays.
    pub fn new(py: Python<'_>, frame: Frame) -> PyResult<PyFrame> {
        let (w, h) = (frame.width as usize, frame.height as usize);
        let rgba = Array3::from_shape_vec((h, w, 4), frame.color)
            .map_err(|e| PyValueError::new_err(format!("frame.color: {e}")))?;
        let rgba = PyArray3::from_owned_array(py, rgba).unbind();
        let mut aovs = Vec::with_capacity(frame.aovs.len());
        for buffer in frame.aovs {
            let shape: Vec<usize> = if buffer.aov.channels() == 1 { vec![h, w] } else { vec![h, w, 3] };
            let array = ArrayD::from_shape_vec(IxDyn(&shape), buffer.data)
                .map_err(|e| PyValueError::new_err(format!("frame.aovs.{}: {e}", buffer.aov.name())))?;
            aovs.push((buffer.aov, PyArrayDyn::from_owned_array(py, array).unbind()));
        }
        Ok(PyFrame { width: frame.width, height: frame.height, rgba, aovs, stats: frame.stats })
    }

    fn buffer<'py>(&self, py: Python<'py>, aov: Aov) -> PyResult<&Bound<'py, PyArrayDyn<f32>>> {
        self.aovs.iter().find(|(a, _)| *a == aov).map(|(_, b)| b.bind(py)).ok_or_else(|| {
            let rendered: Vec<&str> = self.aovs.iter().map(|(a, _)| a.name()).collect();
            PyKeyError::new_err(format!(
                "the {0} AOV was not rendered (rendered: {1}); pass aovs=(\"{0}\",) to glint.render",
                aov.name(),
                if rendered.is_empty() { "none".to_string() } else { rendered.join(", ") }
            ))
        })
    }

    fn aov_array<'py>(&self, py: Python<'py>, aov: Aov) -> PyResult<Bound<'py, PyAny>> {
        let buffer = self.buffer(py, aov)?;
        if aov == Aov::ObjectId {
            // Stored as float32 (-1 where empty); handed out as int32.
            return buffer.call_method1("astype", ("int32",));
        }
        Ok(buffer.clone().into_any())
    }

    /// A core frame holding copies of the arrays.
    fn core_frame(&self, py: Python<'_>) -> PyResult<Frame> {
        let color: Vec<f32> = self.rgba.bind(py).readonly().as_array().iter().copied().collect();
        let aovs = self
            .aovs
            .iter()
            .map(|(aov, b)| AovBuffer { aov: *aov, data: b.bind(py).readonly().as_array().iter().copied().collect() })
            .collect();
        Ok(Frame { width: self.width, height: self.height, color, aovs, stats: self.stats })
    }

    fn rgba8_bytes(&self, py: Python<'_>) -> Vec<u8> {
        self.rgba.bind(py).readonly().as_array().iter().map(|&v| quantize(v)).collect()
    }
}

#[pymethods]
impl PyFrame {
    /// Width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.height
    }

    /// RGBA, (H, W, 4) float32 in [0, 1], row 0 at the top: the renderer's
    /// buffer itself (no copy).
    #[getter]
    fn rgba<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        self.rgba.bind(py).clone()
    }

    /// RGB, (H, W, 3) float32: a view of `rgba` (no copy).
    #[getter]
    fn color<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let index =
            PyTuple::new(py, [PyEllipsis::get(py).to_owned().into_any(), PySlice::new(py, 0, 3, 1).into_any()])?;
        self.rgba.bind(py).get_item(index)
    }

    /// The names of the AOVs that were rendered.
    #[getter]
    fn aov_names(&self) -> Vec<&'static str> {
        self.aovs.iter().map(|(a, _)| a.name()).collect()
    }

    /// The AOV `name`: depth/alpha (H, W) float32, object_id (H, W) int32
    /// (-1 where empty), the others (H, W, 3) float32. KeyError if it was not
    /// rendered.
    fn aov<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, aov_named(name)?)
    }

    /// Eye-space depth (-z_eye), (H, W) float32; +inf where empty.
    #[getter]
    fn depth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Depth)
    }

    /// World-space unit normals, (H, W, 3) float32; zero where empty.
    #[getter]
    fn normal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Normal)
    }

    /// Coverage times opacity, (H, W) float32.
    #[getter]
    fn alpha<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Alpha)
    }

    /// Index of the visible object, (H, W) int32; -1 where empty.
    #[getter]
    fn object_id<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::ObjectId)
    }

    /// The emission term, (H, W, 3) float32.
    #[getter]
    fn emission<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Emission)
    }

    /// The ambient terms, (H, W, 3) float32.
    #[getter]
    fn ambient<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Ambient)
    }

    /// The diffuse terms, (H, W, 3) float32.
    #[getter]
    fn diffuse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Diffuse)
    }

    /// The specular terms, (H, W, 3) float32.
    #[getter]
    fn specular<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Specular)
    }

    /// The mean visibility of the lights that cast shadows, (H, W)
    /// float32: 1 in light (and where empty), 0 in every one's shadow.
    #[getter]
    fn shadow<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.aov_array(py, Aov::Shadow)
    }

    /// The colour quantized to 8 bits, (H, W, 4) uint8, rounded to nearest
    /// (the pixels of the PNG that `save` writes).
    fn rgba8<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (w, h) = (self.width as usize, self.height as usize);
        let array = Array3::from_shape_vec((h, w, 4), self.rgba8_bytes(py))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyArray3::from_owned_array(py, array))
    }

    /// Write the colour to `path`: `.png` (8-bit RGBA), `.exr` (float) or
    /// `.npy` (float32 H x W x 4), replaced atomically. With `aovs=True`,
    /// every rendered AOV is also written beside it as `NAME.aov.EXT` (as
    /// `glint render --aov` does).
    #[pyo3(signature = (path, aovs=false))]
    fn save(&self, py: Python<'_>, path: PathBuf, aovs: bool) -> PyResult<()> {
        let frame = self.core_frame(py)?;
        let names: Vec<Aov> = if aovs { self.aovs.iter().map(|(a, _)| *a).collect() } else { Vec::new() };
        py.detach(|| {
            for aov in names {
                write_aov(&aov_path(&path, aov), &frame, aov)?;
            }
            write_color(&path, &frame)
        })
        .map_err(to_py_err)
    }

    /// Write the AOV `name` to `path` (`.png` for viewing, `.exr`/`.npy`
    /// exact; see `glint::output::write_aov`).
    fn save_aov(&self, py: Python<'_>, name: &str, path: PathBuf) -> PyResult<()> {
        let aov = aov_named(name)?;
        self.buffer(py, aov)?;
        let frame = self.core_frame(py)?;
        py.detach(|| write_aov(&path, &frame, aov)).map_err(to_py_err)
    }

    /// The picture as PNG bytes (IPython/Jupyter display it inline).
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let data = self.rgba8_bytes(py);
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(|e| PyValueError::new_err(e.to_string()))?;
            writer.write_image_data(&data).map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        Ok(PyBytes::new(py, &out))
    }

    /// What happened to the triangles: `triangles`, `outside`, `culled`,
    /// `degenerate`, `rasterized`, `covered_pixels`.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.stats;
        let d = PyDict::new(py);
        d.set_item("triangles", s.triangles)?;
        d.set_item("outside", s.outside)?;
        d.set_item("culled", s.culled)?;
        d.set_item("degenerate", s.degenerate)?;
        d.set_item("rasterized", s.rasterized)?;
        d.set_item("covered_pixels", s.covered_pixels)?;
        Ok(d)
    }

    /// `numpy.asarray(frame)`: the RGBA array, (H, W, 4) float32 (`rgba`
    /// itself unless `dtype` or `copy=True` asks for a copy).
    #[pyo3(signature = (dtype=None, copy=None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rgba = self.rgba.bind(py).clone().into_any();
        let numpy = py.import("numpy")?;
        let same_dtype = match dtype {
            None => true,
            Some(d) => numpy.call_method1("dtype", (d,))?.eq(rgba.getattr("dtype")?)?,
        };
        match (same_dtype, copy) {
            (true, None | Some(false)) => Ok(rgba),
            (false, Some(false)) => Err(PyValueError::new_err(
                "Frame: cannot give the array in another dtype without a copy (the colour is float32)",
            )),
            (true, Some(true)) => rgba.call_method0("copy"),
            (false, _) => rgba.call_method1("astype", (dtype,)),
        }
    }

    /// Pickle support: size, the colour and AOV arrays, the statistics (see
    /// `_frame_from_state`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let f = slf.get();
        let aovs: Vec<(&'static str, Bound<'py, PyArrayDyn<f32>>)> =
            f.aovs.iter().map(|(aov, buffer)| (aov.name(), buffer.bind(py).clone())).collect();
        let s = &f.stats;
        let stats = (s.triangles, s.outside, s.culled, s.degenerate, s.rasterized, s.covered_pixels);
        let args = (f.width, f.height, f.rgba.bind(py).clone(), aovs, stats);
        let rebuild = py.import("glint._glint")?.getattr("_frame_from_state")?;
        Ok((rebuild, args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.aovs.iter().map(|(a, _)| a.name()).collect();
        format!(
            "glint.Frame({}x{}, aovs=[{}], covered_pixels={})",
            self.width,
            self.height,
            names.join(", "),
            self.stats.covered_pixels
        )
    }
}

/// An array of the frame's shape and float32, as the frame's own copy.
fn owned_array<'py>(array: &Bound<'py, PyAny>, shape: &[usize], what: &str) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    let py = array.py();
    let array = py.import("numpy")?.call_method1("array", (array, "float32"))?;
    let got: Vec<usize> = array.getattr("shape")?.extract()?;
    if got != shape {
        return Err(crate::state::damaged(what));
    }
    Ok(array.cast_into::<PyArrayDyn<f32>>()?)
}

/// The unpickling constructor of `Frame` (the arguments `__reduce__` gives).
#[pyfunction]
pub fn _frame_from_state(
    width: u32,
    height: u32,
    rgba: &Bound<'_, PyAny>,
    aovs: Vec<(String, Bound<'_, PyAny>)>,
    stats: (usize, usize, usize, usize, usize, usize),
) -> PyResult<PyFrame> {
    let (w, h) = (width as usize, height as usize);
    let rgba = owned_array(rgba, &[h, w, 4], "frame colour")?.into_any().cast_into::<PyArray3<f32>>()?.unbind();
    let mut buffers = Vec::with_capacity(aovs.len());
    for (name, array) in aovs {
        let aov = aov_named(&name)?;
        let shape: Vec<usize> = if aov.channels() == 1 { vec![h, w] } else { vec![h, w, 3] };
        buffers.push((aov, owned_array(&array, &shape, "frame AOV")?.unbind()));
    }
    let (triangles, outside, culled, degenerate, rasterized, covered_pixels) = stats;
    let stats = RenderStats { triangles, outside, culled, degenerate, rasterized, covered_pixels };
    Ok(PyFrame { width, height, rgba, aovs: buffers, stats })
}
