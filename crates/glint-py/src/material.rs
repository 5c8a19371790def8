//! `glint.Material`: OpenGL's material coefficients and the named presets.

use glam::Vec3;
use glint::material::{ModelKeys, PRESETS};
use glint::names::EnumNames;
use glint::{Brdf, Distribution, Geometry, Material, WardForm};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::{color, decimal, tuple3};
use crate::error::to_py_err;

/// A surface material: the coefficients of the illumination equation.
#[pyclass(name = "Material", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMaterial {
    /// The core material.
    pub inner: Material,
}

/// Check the values the pipeline requires, naming the argument (the
/// core's rules, [`Material::validate`]).
pub fn check(m: &Material) -> PyResult<()> {
    m.validate().map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The keywords of the models beyond the Blinn-Phong family, in the order
/// they are applied.
const MODEL_KEYWORDS: &[&str] = &[
    "model",
    "distribution",
    "alpha",
    "roughness",
    "geometry",
    "ior",
    "extinction",
    "conductor",
    "form",
    "sigma",
    "cool",
    "warm",
    "beta",
    "bands",
    "thresholds",
    "rim",
];

/// A name of enum `T`, or a `ValueError` naming the keyword.
fn named<T: EnumNames>(v: &Bound<'_, PyAny>, key: &str) -> PyResult<T> {
    let name: String = v.extract().map_err(|_| PyValueError::new_err(format!("{key}: must be a string")))?;
    T::from_name(&name)
        .ok_or_else(|| PyValueError::new_err(format!("{key}: unknown value {name:?}, expected {}", T::expected())))
}

/// One number or `N` of them.
fn numbers<const N: usize>(v: &Bound<'_, PyAny>, key: &str) -> PyResult<[f32; N]> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok([x as f32; N]);
    }
    let list: Vec<f64> =
        v.extract().map_err(|_| PyValueError::new_err(format!("{key}: must be a number or {N} numbers")))?;
    let arr: [f64; N] =
        list.try_into().map_err(|_| PyValueError::new_err(format!("{key}: must be a number or {N} numbers")))?;
    Ok(arr.map(|x| x as f32))
}

/// Apply the model keywords of `kwargs` to `m`; `specular_given` says
/// whether `specular` was among the caller's keywords.
fn with_model_keywords(
    mut m: Material,
    kwargs: Option<&Bound<'_, PyDict>>,
    specular_given: bool,
) -> PyResult<Material> {
    let Some(kwargs) = kwargs else { return Ok(m) };
    for key in kwargs.keys() {
        let key: String = key.extract()?;
        if !MODEL_KEYWORDS.contains(&key.as_str()) {
            return Err(PyTypeError::new_err(format!("Material: unexpected keyword argument {key:?}")));
        }
    }
    // Only the conversions from Python values are here; the rules (which
    // keys go together, the ranges) are the core's, as for scene files.
    let get = |key: &str| kwargs.get_item(key);
    if let Some(v) = get("model")? {
        m.brdf = if v.is_none() { None } else { Some(named::<Brdf>(&v, "model")?) };
    }
    let opt = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> { Ok(get(key)?.filter(|v| !v.is_none())) };
    let vec3 = |key: &str| -> PyResult<Option<Vec3>> {
        opt(key)?.map(|v| Ok(Vec3::from_array(numbers::<3>(&v, key)?))).transpose()
    };
    let keys = ModelKeys {
        distribution: opt("distribution")?.map(|v| named::<Distribution>(&v, "distribution")).transpose()?,
        alpha: opt("alpha")?.map(|v| numbers::<2>(&v, "alpha")).transpose()?,
        roughness: opt("roughness")?.map(|v| numbers::<2>(&v, "roughness")).transpose()?,
        geometry: opt("geometry")?.map(|v| named::<Geometry>(&v, "geometry")).transpose()?,
        ior: vec3("ior")?,
        extinction: vec3("extinction")?,
        conductor: opt("conductor")?
            .map(|c| c.extract::<String>().map_err(|_| PyValueError::new_err("conductor: must be a string")))
            .transpose()?,
        form: opt("form")?.map(|v| named::<WardForm>(&v, "form")).transpose()?,
        sigma: opt("sigma")?.map(|v| numbers::<1>(&v, "sigma").map(|[x]| x)).transpose()?,
        cool: opt("cool")?.map(|v| color(&v, "cool")).transpose()?,
        warm: opt("warm")?.map(|v| color(&v, "warm")).transpose()?,
        beta: opt("beta")?.map(|v| numbers::<1>(&v, "beta").map(|[x]| x)).transpose()?,
        bands: opt("bands")?
            .map(|b| b.extract::<u32>().map_err(|_| PyValueError::new_err("bands: must be a whole number")))
            .transpose()?,
        thresholds: opt("thresholds")?
            .map(|t| {
                t.extract::<Vec<f32>>().map_err(|_| PyValueError::new_err("thresholds: must be a list of numbers"))
            })
            .transpose()?,
        rim: opt("rim")?.map(|v| numbers::<1>(&v, "rim").map(|[x]| x)).transpose()?,
    };
    m.params = keys.apply(m.params, m.brdf, specular_given).map_err(to_py_err)?;
    Ok(m)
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
    kwargs: Option<&Bound<'_, PyDict>>,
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
    let m = with_model_keywords(m, kwargs, specular.is_some())?;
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
    /// The models' own parameters are keywords too (`model="cook-torrance",
    /// alpha=0.2`, see docs/scene-format.md).
    #[pyo3(signature = (diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None, **kwargs))]
    fn new(
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let inner =
            with_overrides(Material::default(), emission, ambient, diffuse, specular, shininess, opacity, kwargs)?;
        Ok(PyMaterial { inner })
    }

    /// A named preset (`glint.Material.presets()` lists them), with optional
    /// overrides. Case, `_` and `-` are forgiven.
    #[staticmethod]
    #[pyo3(name = "preset", signature = (name, *, diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None, **kwargs))]
    #[allow(clippy::too_many_arguments)]
    fn py_preset(
        name: &str,
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let inner = with_overrides(preset(name)?, emission, ambient, diffuse, specular, shininess, opacity, kwargs)?;
        Ok(PyMaterial { inner })
    }

    /// The preset names: SGI's table in its order, then glint's metal, plastic and planet.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESETS.iter().map(|p| p.name).collect()
    }

    /// A copy with some values replaced.
    #[pyo3(signature = (*, diffuse=None, ambient=None, specular=None, emission=None, shininess=None, opacity=None, **kwargs))]
    #[allow(clippy::too_many_arguments)]
    fn replace(
        &self,
        diffuse: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        shininess: Option<f64>,
        opacity: Option<f64>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let inner = with_overrides(self.inner, emission, ambient, diffuse, specular, shininess, opacity, kwargs)?;
        Ok(PyMaterial { inner })
    }

    /// glTF's metallic-roughness material as Cook-Torrance (GGX, Smith,
    /// Schlick): `k_d = base (1 - metallic)`, `F0 = mix(0.04, base,
    /// metallic)`, `alpha = roughness^2`.
    #[staticmethod]
    fn metallic_roughness(base_color: &Bound<'_, PyAny>, metallic: f64, roughness: f64) -> PyResult<Self> {
        let base = color(base_color, "base_color")?;
        let inner = Material::metallic_roughness(base, metallic as f32, roughness as f32)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyMaterial { inner })
    }

    /// The reflectance model's name, or None (the scene's).
    #[getter]
    fn model(&self) -> Option<&'static str> {
        self.inner.brdf.map(|b| b.name())
    }

    /// The microfacet slope parameter `(ax, ay)` of Cook-Torrance and Ward.
    #[getter]
    fn alpha(&self) -> (f64, f64) {
        (decimal(self.inner.params.alpha[0]), decimal(self.inner.params.alpha[1]))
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
        let py = slf.py();
        let state = crate::state::material_state(py, &slf.get().inner);
        let rebuild = py.import("glint._glint")?.getattr("_material_from_state")?;
        Ok((rebuild, (state,).into_pyobject(py)?))
    }
}

/// A material back from its pickled state.
#[pyfunction]
pub fn _material_from_state(state: (Vec<u8>, Option<String>)) -> PyResult<PyMaterial> {
    Ok(PyMaterial { inner: crate::state::material_from_state(&state.0, state.1.as_deref())? })
}
