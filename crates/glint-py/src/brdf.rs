//! `glint.brdf`: a material's reflectance function at given directions.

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
    let [l, v, n, t] = [(l, "l"), (v, "v"), (n, "n"), (t, "t")].map(|(a, name)| float_rows(a, name, &[3]));
    let (l, v, n, t) = (l?, v?, n?, t?);
    let rows = l.nrows();
    if [v.nrows(), n.nrows(), t.nrows()].iter().any(|&r| r != rows) {
        return Err(PyValueError::new_err("l, v, n, t: must have the same number of rows"));
    }
    let row = |a: &numpy::ndarray::Array2<f32>, i: usize| Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]);
    let out = py.detach(|| {
        let mut out = numpy::ndarray::Array2::<f32>::zeros((rows, 3));
        for i in 0..rows {
            let f = glint::shade::brdf::reflectance(&m, model, row(&l, i), row(&v, i), row(&n, i), row(&t, i))
                .unwrap_or(Vec3::ZERO);
            out[[i, 0]] = f.x;
            out[[i, 1]] = f.y;
            out[[i, 2]] = f.z;
        }
        out
    });
    Ok(PyArray2::from_owned_array(py, out))
}
