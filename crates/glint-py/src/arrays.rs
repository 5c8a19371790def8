//! Reading NumPy arrays (and anything `numpy.asarray` accepts) into glint's
//! types, with errors that name the argument and the offending element.
//!
//! Design rule: every check happens here, before any glint type is built, so
//! that a bad array is a `ValueError` naming the Python argument (`faces[3]`),
//! never a confusing error from deep inside the core, and never a panic.

use glam::{DMat4, Mat4, Vec3};
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Axis-aligned bounds `((min x, y, z), (max x, y, z))`.
pub type Bounds = ((f64, f64, f64), (f64, f64, f64));

/// `numpy.asarray(obj)`, refusing dtypes whose kind is not in `kinds`
/// (NumPy's kind letters: `b` bool, `i` signed, `u` unsigned, `f` float).
fn as_array<'py>(obj: &Bound<'py, PyAny>, name: &str, kinds: &str, wanted: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("asarray", (obj,))
        .map_err(|err| PyValueError::new_err(format!("{name}: cannot be read as an array of {wanted} ({err})")))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !kinds.contains(kind.as_str()) {
        let dtype_name: String = dtype.getattr("name")?.extract()?;
        return Err(PyValueError::new_err(format!("{name}: must be an array of {wanted}, got dtype {dtype_name}")));
    }
    Ok(array)
}

/// `array.astype(dtype, copy=False)`: a copy only when the dtype differs.
fn astype<'py>(array: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(array.py());
    kwargs.set_item("copy", false)?;
    array.call_method("astype", (dtype,), Some(&kwargs))
}

fn shape_of(array: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    array.getattr("shape")?.extract()
}

/// The shape of `numpy.asarray(obj)`.
pub fn shape(obj: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    let array = obj.py().import("numpy")?.call_method1("asarray", (obj,))?;
    shape_of(&array)
}

/// `numpy.asarray(obj).reshape(count)`.
pub fn reshaped<'py>(obj: &Bound<'py, PyAny>, count: usize) -> PyResult<Bound<'py, PyAny>> {
    obj.py().import("numpy")?.call_method1("asarray", (obj,))?.call_method1("reshape", (count,))
}

fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// An `(N, columns)` array of floats (integers are accepted and converted) as
/// `f32`, every value finite. `columns` lists the accepted widths.
pub fn float_rows(obj: &Bound<'_, PyAny>, name: &str, columns: &[usize]) -> PyResult<Array2<f32>> {
    let array = as_array(obj, name, "iuf", "numbers")?;
    let shape = shape_of(&array)?;
    let widths: Vec<String> = columns.iter().map(|c| format!("(N, {c})")).collect();
    if shape.len() != 2 || !columns.contains(&shape[1]) {
        return Err(PyValueError::new_err(format!(
            "{name}: must have shape {}, got {}",
            widths.join(" or "),
            shape_text(&shape)
        )));
    }
    let is_f32 = array.getattr("dtype")?.getattr("name")?.extract::<String>()? == "float32";
    let owned = if is_f32 {
        array.cast::<PyArray2<f32>>().map_err(PyErr::from)?.readonly().as_array().to_owned()
    } else {
        // Read wider types as f64 and round here, so that a value beyond
        // f32's range is reported rather than silently (or noisily) turned
        // into infinity by NumPy's cast.
        let wide = astype(&array, "float64")?;
        let wide = wide.cast::<PyArray2<f64>>().map_err(PyErr::from)?.readonly();
        let wide = wide.as_array();
        if let Some(((row, column), value)) =
            wide.indexed_iter().find(|(_, v)| !(v.is_finite() && v.abs() <= f32::MAX as f64))
        {
            let problem = if value.is_finite() {
                format!("{value:e} is outside the float32 range")
            } else {
                format!("{value} is not finite")
            };
            return Err(PyValueError::new_err(format!("{name}[{row}, {column}]: {problem}")));
        }
        wide.mapv(|v| v as f32)
    };
    if let Some(((row, column), value)) = owned.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}[{row}, {column}]: {value} is not finite")));
    }
    Ok(owned)
}

/// Per-vertex colours: `(N, 3)` or `(N, 4)` (alpha is ignored), floats as
/// given (linear RGB), or integers of any dtype as 0 to 255 (divided by 255;
/// a value outside that range is refused, naming the dtype).
pub fn colors(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Array2<f32>> {
    let array = as_array(obj, name, "iuf", "numbers")?;
    let dtype = array.getattr("dtype")?;
    let integer = dtype.getattr("kind")?.extract::<String>()? != "f";
    let rows = float_rows(&array, name, &[3, 4])?;
    let rgb = rows.slice(numpy::ndarray::s![.., 0..3]).to_owned();
    if !integer {
        return Ok(rgb);
    }
    // Integers convert to f32 exactly up to 2^24, and a wider value stays
    // above 255 when rounded, so the check on the rounded values is exact.
    if let Some(((row, column), value)) = rgb.indexed_iter().find(|(_, v)| !(0.0..=255.0).contains(*v)) {
        let dtype_name: String = dtype.getattr("name")?.extract()?;
        return Err(PyValueError::new_err(format!(
            "{name}[{row}, {column}]: {value} is outside 0..255; integer colours ({dtype_name}) are 8-bit values \
             (give floats for linear RGB)"
        )));
    }
    Ok(rgb.mapv(|v| v / 255.0))
}

/// An `(M, 3)` array of integer vertex indices, each in `0..vertex_count`.
pub fn faces(obj: &Bound<'_, PyAny>, name: &str, vertex_count: usize) -> PyResult<Vec<[u32; 3]>> {
    let array = as_array(obj, name, "iu", "integer vertex indices")?;
    let shape = shape_of(&array)?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: must have shape (M, 3) (triangles only), got {}",
            shape_text(&shape)
        )));
    }
    let unsigned = array.getattr("dtype")?.getattr("kind")?.extract::<String>()? == "u";
    let converted = astype(&array, if unsigned { "uint64" } else { "int64" })?;
    let check = |row: usize, column: usize, index: i128| -> PyResult<u32> {
        if index < 0 || index >= vertex_count as i128 {
            return Err(PyValueError::new_err(format!(
                "{name}[{row}, {column}]: vertex index {index} is out of range ({vertex_count} vertices)"
            )));
        }
        Ok(index as u32)
    };
    let mut out = Vec::with_capacity(shape[0]);
    if unsigned {
        let array = converted.cast::<PyArray2<u64>>().map_err(PyErr::from)?.readonly();
        push_rows(array.as_array(), &mut out, |r, c, v| check(r, c, v as i128))?;
    } else {
        let array = converted.cast::<PyArray2<i64>>().map_err(PyErr::from)?.readonly();
        push_rows(array.as_array(), &mut out, |r, c, v| check(r, c, v as i128))?;
    }
    Ok(out)
}

fn push_rows<T: Copy>(
    view: ArrayView2<'_, T>,
    out: &mut Vec<[u32; 3]>,
    check: impl Fn(usize, usize, T) -> PyResult<u32>,
) -> PyResult<()> {
    for (r, row) in view.outer_iter().enumerate() {
        out.push([check(r, 0, row[0])?, check(r, 1, row[1])?, check(r, 2, row[2])?]);
    }
    Ok(())
}

/// Rows of an `(N, 3)` array as `Vec3`s.
pub fn vec3_rows(rows: &Array2<f32>) -> Vec<Vec3> {
    rows.outer_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect()
}

/// A fixed-size float array of the given shape, as `f64`, every value finite.
pub fn float_block(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let array = as_array(obj, name, "iuf", "numbers")?;
    let got = shape_of(&array)?;
    if got != shape {
        return Err(PyValueError::new_err(format!(
            "{name}: must have shape {}, got {}",
            shape_text(shape),
            shape_text(&got)
        )));
    }
    let array = astype(&array, "float64")?;
    let array = array.cast::<PyArrayDyn<f64>>().map_err(PyErr::from)?;
    let values: Vec<f64> = array.readonly().as_array().iter().copied().collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}: element {i} ({}) is not finite", values[i])));
    }
    Ok(values)
}

/// Three finite numbers, as `f64`.
pub fn dvec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let v = float_block(obj, name, &[3])?;
    Ok([v[0], v[1], v[2]])
}

/// Three finite numbers.
pub fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    let [x, y, z] = dvec3(obj, name)?;
    let v = Vec3::new(x as f32, y as f32, z as f32);
    if !v.is_finite() {
        return Err(PyValueError::new_err(format!("{name}: {v} is not finite as float32")));
    }
    Ok(v)
}

/// A colour: three finite numbers, or one number for a grey.
pub fn color(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    if let Ok(grey) = obj.extract::<f64>() {
        if !grey.is_finite() {
            return Err(PyValueError::new_err(format!("{name}: {grey} is not finite")));
        }
        return Ok(Vec3::splat(grey as f32));
    }
    vec3(obj, name)
}

/// A 4 x 4 matrix written as on paper (`m[row][column]`, `p' = M p`).
pub fn dmat4(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DMat4> {
    let v = float_block(obj, name, &[4, 4])?;
    let mut rows = [0.0; 16];
    rows.copy_from_slice(&v);
    Ok(DMat4::from_cols_array(&rows).transpose())
}

/// [`dmat4`] rounded to `f32`.
pub fn mat4(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat4> {
    Ok(dmat4(obj, name)?.as_mat4())
}

/// A matrix as a NumPy `(4, 4)` float64 array, rows as on paper.
pub fn dmat4_to_numpy<'py>(py: Python<'py>, m: DMat4) -> Bound<'py, PyArray2<f64>> {
    let t = m.transpose().to_cols_array();
    let rows = Array2::from_shape_vec((4, 4), t.to_vec()).expect("16 values");
    PyArray2::from_owned_array(py, rows)
}

/// A `(rows, 3)` float32 NumPy array from `Vec3`s (a copy).
pub fn vec3s_to_numpy<'py>(py: Python<'py>, values: &[Vec3]) -> Bound<'py, PyArray2<f32>> {
    let flat: Vec<f32> = values.iter().flat_map(|v| v.to_array()).collect();
    let array = Array2::from_shape_vec((values.len(), 3), flat).expect("3 values per row");
    PyArray2::from_owned_array(py, array)
}

/// An `f32` as the `f64` with the same shortest decimal form (0.2f32 gives
/// 0.2, not 0.20000000298023224), which rounds back to the same `f32`.
pub fn decimal(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(v as f64)
}

/// A Python tuple `(x, y, z)` of a vector, each entry as [`decimal`].
pub fn tuple3(v: Vec3) -> (f64, f64, f64) {
    (decimal(v.x), decimal(v.y), decimal(v.z))
}

/// Check that the array has at most `u32::MAX` rows (glint indexes with `u32`).
pub fn check_count(count: usize, name: &str) -> PyResult<()> {
    if count > (i32::MAX as usize) {
        return Err(PyValueError::new_err(format!("{name}: {count} rows; glint supports at most 2^31 - 1")));
    }
    Ok(())
}
