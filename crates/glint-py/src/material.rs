//! `glint.Material`: OpenGL's material coefficients and the named presets.

use glam::Vec3;
use glint::material::PRESETS;
use glint::Material;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{color, decimal, tuple3};

/// A surface material: the coefficients of the illumination equation.
#[pyclass(name = "Material", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMaterial {
    /// The core material.
    pub inner: Material,
}

/// Check the values the pipeline requires, naming the argument.
pub fn check(m: &Material) -> PyResult<()> {
    if !(m.shininess.is_finite() && m.shininess >= 0.0) {
        return Err(PyValueError::new_err(format!("shininess: must be finite and >= 0, got {}", m.shininess)));
    }
    if !(0.0..=1.0).contains(&m.opacity) {
        return Err(PyValueError::new_err(format!("opacity: must be in [0, 1], got {}", m.opacity)));
    }
    Ok(())
}

/// Apply the keyword overrides to `base`.
#[allow(clippy::too_many_arguments)]
fn with_overrides(
    mut m: Material,
    emission: Option<&Bound<'_, PyAny>>,
    ambient: Option<&Bound<'_, PyAny>>,
    diffuse: Option<&Bound<'_, PyAny>>,
    specular: Option<&Bound<'_, PyAny>>,
    shininess: Option<f64>,
    opacity: Option<f64>,
) -> PyResult<Material> {
    let set = |target: &mut Vec3, value: Option<&Bound<'_, PyAny>>, name: &str| -> PyResult<()> {
        if let Some(v) = value {
            *target = color(v, name)?;
        }
        Ok(())
    };
    set(&mut m.emission, emission, "emission")?;
    set(&mut m.ambient, ambient, "ambient")?;
    set(&mut m.diffuse, diffuse, "diffuse")?;
    set(&mut m.specular, specular, "specular")?;
    if let Some(n) = shininess {
        m.shininess = n as f32;
    }
    if let Some(o) = opacity {
        m.opacity = o as f32;
    }
    check(&m)?;
    Ok(m)
}

/// A preset by name, or a `ValueError` listing the names.
pub fn preset(name: &str) -> PyResult<Material> {
    Material::preset(name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
        PyValueError::new_err(format!("unknown material preset {name:?}; the presets are: {}", names.join(", ")))
    })
}

/// A material from a `Material`, a preset name, or `None` (OpenGL's default).
pub fn from_python(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Material>> {
    let Some(obj) = obj else { return Ok(None) };
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(m) = obj.cast::<PyMaterial>() {
        return Ok(Some(m.get().inner));
    }
    if let Ok(name) = obj.extract::<String>() {
        return preset(&name).map(Some);
    }
    let type_name = obj.get_type().name()?;
    Err(PyValueError::new_err(format!("material: must be a glint.Material or a preset name, got {type_name}")))
}

#[pymethods]
impl PyMaterial {
    /// `Material(diffuse=0.8, ambient=0.2, specular=0, emission=0, shininess=0, opacity=1)`.
    /// Colours are three numbers (linear RGB) or one number (a grey).
    #[new]
    #[pyo3(signature = (diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None))]
    fn new(
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
    ) -> PyResult<Self> {
        let inner = with_overrides(Material::default(), emission, ambient, diffuse, specular, shininess, opacity)?;
        Ok(PyMaterial { inner })
    }

    /// A named preset (`glint.Material.presets()` lists them), with optional
    /// overrides. Case, `_` and `-` are forgiven.
    #[staticmethod]
    #[pyo3(name = "preset", signature = (name, *, diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None))]
    #[allow(clippy::too_many_arguments)]
    fn py_preset(
        name: &str,
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
    ) -> PyResult<Self> {
        let inner = with_overrides(preset(name)?, emission, ambient, diffuse, specular, shininess, opacity)?;
        Ok(PyMaterial { inner })
    }

    /// The preset names: SGI's table in its order, then glint's metal, plastic and planet.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESETS.iter().map(|p| p.name).collect()
    }

    /// A copy with some values replaced.
    #[pyo3(signature = (*, diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None))]
    fn replace(
        &self,
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
    ) -> PyResult<Self> {
        let inner = with_overrides(self.inner, emission, ambient, diffuse, specular, shininess, opacity)?;
        Ok(PyMaterial { inner })
    }

    /// `k_d`, the diffuse reflectance.
    #[getter]
    fn diffuse(&self) -> (f64, f64, f64) {
        tuple3(self.inner.diffuse)
    }

    /// `k_a`, the ambient reflectance.
    #[getter]
    fn ambient(&self) -> (f64, f64, f64) {
        tuple3(self.inner.ambient)
    }

    /// `k_s`, the specular reflectance.
    #[getter]
    fn specular(&self) -> (f64, f64, f64) {
        tuple3(self.inner.specular)
    }

    /// `k_e`, the emission.
    #[getter]
    fn emission(&self) -> (f64, f64, f64) {
        tuple3(self.inner.emission)
    }

    /// `n_s`, the specular exponent.
    #[getter]
    fn shininess(&self) -> f64 {
        decimal(self.inner.shininess)
    }

    /// The opacity written to the alpha output.
    #[getter]
    fn opacity(&self) -> f64 {
        decimal(self.inner.opacity)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        let v = |v: Vec3| format!("({}, {}, {})", v.x, v.y, v.z);
        format!(
            "glint.Material(diffuse={}, ambient={}, specular={}, emission={}, shininess={}, opacity={})",
            v(m.diffuse),
            v(m.ambient),
            v(m.specular),
            v(m.emission),
            m.shininess,
            m.opacity
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let m = slf.get().inner;
        let args =
            (tuple3(m.diffuse), tuple3(m.ambient), tuple3(m.specular), tuple3(m.emission), m.shininess, m.opacity);
        Ok((slf.get_type().into_any(), args.into_pyobject(slf.py())?))
    }
}
