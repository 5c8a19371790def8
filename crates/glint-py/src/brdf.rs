//! `glint.brdf`: a material's reflectance function at given directions, and
//! `glint.light_response`: what one light adds there, for every model.

use glam::Vec3;
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::float_rows;
use crate::material;

/// `f_r(l, v)` (no cosine) of `material` for rows of unit directions `l`
/// (towards the light), `v` (towards the viewer), normals `n` and tangents
/// `t`, all `(N, 3)` (the Python wrapper broadcasts them): an `(N, 3)`
/// array of RGB values, 0 where `n.l <= 0`. Gooch and toon are not
/// reflectance functions: `ValueError`.
#[pyfunction]
#[pyo3(name = "_brdf")]
pub fn brdf<'py>(
    py: Python<'py>,
    material: &Bound<'py, PyAny>,
    l: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let m = material::from_python(Some(material))?.unwrap_or_default();
    let model = m.brdf.unwrap_or_default();
    if !model.is_reflectance() {
        return Err(PyValueError::new_err(format!(
            "model: {model} is not a reflectance function (it has no f_r to evaluate)"
        )));
    }
    rows_of(py, [l, v, n, t], |[l, v, n, t]| {
        glint::shade::brdf::reflectance(&m, model, l, v, n, t).unwrap_or(Vec3::ZERO)
    })
}

/// What one white light of colour 1, unattenuated, adds at rows of a
/// surface of `material` (`glint::shade::brdf::response`, the light loop's
/// bracket: diffuse plus specular terms), for every model, Gooch and toon
/// included; the same rows as [`brdf`].
#[pyfunction]
#[pyo3(name = "_light_response")]
pub fn light_response<'py>(
    py: Python<'py>,
    material: &Bound<'py, PyAny>,
    l: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let m = material::from_python(Some(material))?.unwrap_or_default();
    let model = m.brdf.unwrap_or_default();
    rows_of(py, [l, v, n, t], |[l, v, n, t]| glint::shade::brdf::response(&m, model, l, v, n, t))
}

/// `f` of each row of the four `(N, 3)` arrays `l, v, n, t`, as `(N, 3)`.
fn rows_of<'py>(
    py: Python<'py>,
    arrays: [&Bound<'py, PyAny>; 4],
    f: impl Fn([Vec3; 4]) -> Vec3 + Send + Sync,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let [l, v, n, t] = arrays;
    let [l, v, n, t] = [(l, "l"), (v, "v"), (n, "n"), (t, "t")].map(|(a, name)| float_rows(a, name, &[3]));
    let rows = [l?, v?, n?, t?];
    let count = rows[0].nrows();
    if rows.iter().any(|r| r.nrows() != count) {
        return Err(PyValueError::new_err("l, v, n, t: must have the same number of rows"));
    }
    let row = |a: &numpy::ndarray::Array2<f32>, i: usize| Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]);
    let out = py.detach(|| {
        let mut out = numpy::ndarray::Array2::<f32>::zeros((count, 3));
        for i in 0..count {
            let value = f([row(&rows[0], i), row(&rows[1], i), row(&rows[2], i), row(&rows[3], i)]);
            out[[i, 0]] = value.x;
            out[[i, 1]] = value.y;
            out[[i, 2]] = value.z;
        }
        out
    });
    Ok(PyArray2::from_owned_array(py, out))
}
