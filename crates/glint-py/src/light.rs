//! The six kinds of light: `AmbientLight`, `DirectionalLight`, `PointLight`,
//! `SpotLight`, and the area lights `RectLight` and `DiskLight`, checked as
//! the scene format checks them.

use glam::{DVec3, Vec3};
use glint::light::{DiskLight, RectLight, DEFAULT_SHADOW_SAMPLES};
use glint::{Attenuation, DirectionalLight, Light, LightColor, PointLight, SpotLight};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::{color as read_color, decimal, dvec3, tuple3, vec3};

/// A direction normalized in `f64` and rounded once (as the scene format does).
fn direction(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    let v = DVec3::from_array(dvec3(obj, name)?);
    v.try_normalize()
        .map(|u| u.as_vec3())
        .ok_or_else(|| PyValueError::new_err(format!("{name}: must be a non-zero vector, got {v}")))
}

fn attenuation(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Attenuation> {
    let Some(obj) = obj else { return Ok(Attenuation::default()) };
    let [a, b, c] = dvec3(obj, "attenuation")?;
    if a < 0.0 || b < 0.0 || c < 0.0 || (a == 0.0 && b == 0.0 && c == 0.0) {
        return Err(PyValueError::new_err(format!(
            "attenuation: each of (constant, linear, quadratic) must be >= 0 and not all 0, got ({a}, {b}, {c})"
        )));
    }
    Ok(Attenuation { constant: a as f32, linear: b as f32, quadratic: c as f32 })
}

/// The intensities of a directional, point or spot light: `color` sets
/// diffuse and specular; `diffuse` and `specular` override it.
fn light_color(
    color_arg: Option<&Bound<'_, PyAny>>,
    ambient: Option<&Bound<'_, PyAny>>,
    diffuse: Option<&Bound<'_, PyAny>>,
    specular: Option<&Bound<'_, PyAny>>,
) -> PyResult<LightColor> {
    let base = match color_arg {
        Some(c) => read_color(c, "color")?,
        None => Vec3::ONE,
    };
    let pick = |v: Option<&Bound<'_, PyAny>>, name: &str, default: Vec3| v.map_or(Ok(default), |v| read_color(v, name));
    Ok(LightColor {
        ambient: pick(ambient, "ambient", Vec3::ZERO)?,
        diffuse: pick(diffuse, "diffuse", base)?,
        specular: pick(specular, "specular", base)?,
    })
}

fn color_kwargs<'py>(py: Python<'py>, c: &LightColor, kwargs: &Bound<'py, PyDict>) -> PyResult<()> {
    let _ = py;
    kwargs.set_item("ambient", tuple3(c.ambient))?;
    kwargs.set_item("diffuse", tuple3(c.diffuse))?;
    kwargs.set_item("specular", tuple3(c.specular))?;
    Ok(())
}

fn fmt(v: Vec3) -> String {
    format!("({}, {}, {})", v.x, v.y, v.z)
}

/// `glint._glint._rebuild(cls, kwargs)`: the pickling constructor.
#[pyfunction]
pub fn _rebuild<'py>(cls: &Bound<'py, PyAny>, kwargs: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyAny>> {
    cls.call((), Some(kwargs))
}

fn reduce<'py>(
    obj: &Bound<'py, PyAny>,
    kwargs: Bound<'py, PyDict>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let py = obj.py();
    let rebuild = py.import("glint._glint")?.getattr("_rebuild")?;
    Ok((rebuild, (obj.get_type(), kwargs).into_pyobject(py)?))
}

/// Light that adds to the global ambient: `AmbientLight(color)`.
#[pyclass(name = "AmbientLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyAmbientLight {
    color: Vec3,
}

#[pymethods]
impl PyAmbientLight {
    /// `color`: the ambient intensity added to the global ambient.
    #[new]
    fn new(color: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PyAmbientLight { color: read_color(color, "color")? })
    }

    /// The ambient intensity.
    #[getter]
    fn color(&self) -> (f64, f64, f64) {
        tuple3(self.color)
    }

    fn __repr__(&self) -> String {
        format!("glint.AmbientLight(color={})", fmt(self.color))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        kwargs.set_item("color", tuple3(slf.get().color))?;
        reduce(slf.as_any(), kwargs)
    }
}

/// `repr` of a light, its closing parenthesis after `shadows=True` when it
/// casts shadows (the keyword is left out at its default).
fn with_shadows(repr: String, shadows: bool) -> String {
    match repr.strip_suffix(')') {
        Some(head) if shadows => format!("{head}, shadows=True)"),
        _ => repr,
    }
}

/// A light at infinity shining along `direction` (the way the light travels).
#[pyclass(name = "DirectionalLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDirectionalLight {
    inner: DirectionalLight,
}

#[pymethods]
impl PyDirectionalLight {
    /// `DirectionalLight(direction=(0, 0, -1), color=1, ambient=0, diffuse=color, specular=color, shadows=False)`.
    #[new]
    #[pyo3(signature = (direction=None, color=None, *, ambient=None, diffuse=None, specular=None, shadows=false))]
    fn new(
        direction: Option<&Bound<'_, PyAny>>,
        color: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        shadows: bool,
    ) -> PyResult<Self> {
        let dir = match direction {
            Some(d) => self::direction(d, "direction")?,
            None => Vec3::NEG_Z,
        };
        Ok(PyDirectionalLight {
            inner: DirectionalLight { shadows, direction: dir, color: light_color(color, ambient, diffuse, specular)? },
        })
    }

    /// The unit direction the light travels.
    #[getter]
    fn direction(&self) -> (f64, f64, f64) {
        tuple3(self.inner.direction)
    }

    /// Whether occluders shadow the light's diffuse and specular terms.
    #[getter]
    fn shadows(&self) -> bool {
        self.inner.shadows
    }

    /// `A_j`.
    #[getter]
    fn ambient(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.ambient)
    }

    /// `D_j`.
    #[getter]
    fn diffuse(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.diffuse)
    }

    /// `S_j`.
    #[getter]
    fn specular(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.specular)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner.color;
        with_shadows(
            format!(
                "glint.DirectionalLight(direction={}, ambient={}, diffuse={}, specular={})",
                fmt(self.inner.direction),
                fmt(c.ambient),
                fmt(c.diffuse),
                fmt(c.specular)
            ),
            self.inner.shadows,
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        let l = slf.get().inner;
        kwargs.set_item("direction", tuple3(l.direction))?;
        color_kwargs(slf.py(), &l.color, &kwargs)?;
        if l.shadows {
            kwargs.set_item("shadows", true)?;
        }
        reduce(slf.as_any(), kwargs)
    }
}

/// A point light at `position`, radiating equally in all directions.
#[pyclass(name = "PointLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPointLight {
    inner: PointLight,
}

#[pymethods]
impl PyPointLight {
    /// `PointLight(position=(0, 0, 0), color=1, ambient=0, diffuse=color, specular=color,
    /// attenuation=(1, 0, 0), range=None)`; the factor is `1 / (a + b r + c r^2)`,
    /// times glTF's window `clamp(1 - (r / range)^4, 0, 1)` where a range is given.
    #[new]
    #[pyo3(signature = (position=None, color=None, *, ambient=None, diffuse=None, specular=None, attenuation=None, range=None, shadows=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        position: Option<&Bound<'_, PyAny>>,
        color: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        attenuation: Option<&Bound<'_, PyAny>>,
        range: Option<f64>,
        shadows: bool,
    ) -> PyResult<Self> {
        let light = PointLight {
            shadows,
            position: position.map_or(Ok(Vec3::ZERO), |p| vec3(p, "position"))?,
            attenuation: self::attenuation(attenuation)?,
            range: range.map(|r| r as f32),
            color: light_color(color, ambient, diffuse, specular)?,
        };
        rule(glint::light::validate_range(light.range))?;
        Ok(PyPointLight { inner: light })
    }

    /// glTF's range (the light gives nothing beyond it), or `None`.
    #[getter]
    fn range(&self) -> Option<f64> {
        self.inner.range.map(decimal)
    }

    /// World-space position.
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        tuple3(self.inner.position)
    }

    /// `(constant, linear, quadratic)`.
    #[getter]
    fn attenuation(&self) -> (f64, f64, f64) {
        let a = self.inner.attenuation;
        (decimal(a.constant), decimal(a.linear), decimal(a.quadratic))
    }

    /// Whether occluders shadow the light's diffuse and specular terms.
    #[getter]
    fn shadows(&self) -> bool {
        self.inner.shadows
    }

    /// `A_j`.
    #[getter]
    fn ambient(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.ambient)
    }

    /// `D_j`.
    #[getter]
    fn diffuse(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.diffuse)
    }

    /// `S_j`.
    #[getter]
    fn specular(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.specular)
    }

    fn __repr__(&self) -> String {
        let (l, c) = (&self.inner, &self.inner.color);
        let repr = format!(
            "glint.PointLight(position={}, ambient={}, diffuse={}, specular={}, attenuation=({}, {}, {}))",
            fmt(l.position),
            fmt(c.ambient),
            fmt(c.diffuse),
            fmt(c.specular),
            l.attenuation.constant,
            l.attenuation.linear,
            l.attenuation.quadratic
        );
        with_shadows(optional(repr, "range", l.range), self.inner.shadows)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        let l = slf.get().inner;
        kwargs.set_item("position", tuple3(l.position))?;
        kwargs.set_item("attenuation", slf.get().attenuation())?;
        kwargs.set_item("range", l.range.map(decimal))?;
        color_kwargs(slf.py(), &l.color, &kwargs)?;
        if l.shadows {
            kwargs.set_item("shadows", true)?;
        }
        reduce(slf.as_any(), kwargs)
    }
}

/// A point light restricted to a cone of half-angle `cutoff` (degrees)
/// around `direction`, with falloff `(-L . S)^exponent`.
#[pyclass(name = "SpotLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySpotLight {
    inner: SpotLight,
}

#[pymethods]
impl PySpotLight {
    /// `SpotLight(position=(0, 0, 0), direction=(0, 0, -1), cutoff=90, exponent=0, color=1,
    /// ambient=0, diffuse=color, specular=color, attenuation=(1, 0, 0), inner_cutoff=None,
    /// range=None)`; `inner_cutoff` (degrees) gives the cone glTF's smooth edge from
    /// it to `cutoff`.
    #[new]
    #[pyo3(signature = (position=None, direction=None, cutoff=90.0, exponent=0.0, color=None, *, ambient=None, diffuse=None, specular=None, attenuation=None, inner_cutoff=None, range=None, shadows=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        position: Option<&Bound<'_, PyAny>>,
        direction: Option<&Bound<'_, PyAny>>,
        cutoff: f64,
        exponent: f64,
        color: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        attenuation: Option<&Bound<'_, PyAny>>,
        inner_cutoff: Option<f64>,
        range: Option<f64>,
        shadows: bool,
    ) -> PyResult<Self> {
        if !(cutoff > 0.0 && cutoff <= 90.0) {
            return Err(PyValueError::new_err(format!("cutoff: must be in (0, 90] degrees, got {cutoff}")));
        }
        if !(0.0..=128.0).contains(&exponent) {
            return Err(PyValueError::new_err(format!("exponent: must be in [0, 128], got {exponent}")));
        }
        Ok(PySpotLight {
            inner: SpotLight {
                shadows,
                position: position.map_or(Ok(Vec3::ZERO), |p| vec3(p, "position"))?,
                direction: direction.map_or(Ok(Vec3::NEG_Z), |d| self::direction(d, "direction"))?,
                cutoff_deg: cutoff as f32,
                exponent: exponent as f32,
                inner_cutoff_deg: inner_cutoff.map(|d| d as f32),
                attenuation: self::attenuation(attenuation)?,
                range: range.map(|r| r as f32),
                color: light_color(color, ambient, diffuse, specular)?,
            },
        })
        .and_then(|light: PySpotLight| {
            rule(glint::light::validate_inner_cutoff(light.inner.inner_cutoff_deg, light.inner.cutoff_deg))?;
            rule(glint::light::validate_range(light.inner.range))?;
            Ok(light)
        })
    }

    /// glTF's inner cone angle in degrees, or `None` (OpenGL's hard edge).
    #[getter]
    fn inner_cutoff(&self) -> Option<f64> {
        self.inner.inner_cutoff_deg.map(decimal)
    }

    /// glTF's range (the light gives nothing beyond it), or `None`.
    #[getter]
    fn range(&self) -> Option<f64> {
        self.inner.range.map(decimal)
    }

    /// World-space position.
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        tuple3(self.inner.position)
    }

    /// The unit axis of the cone, the way the light points.
    #[getter]
    fn direction(&self) -> (f64, f64, f64) {
        tuple3(self.inner.direction)
    }

    /// Half-angle of the cone, degrees.
    #[getter]
    fn cutoff(&self) -> f64 {
        decimal(self.inner.cutoff_deg)
    }

    /// Angular falloff exponent.
    #[getter]
    fn exponent(&self) -> f64 {
        decimal(self.inner.exponent)
    }

    /// `(constant, linear, quadratic)`.
    #[getter]
    fn attenuation(&self) -> (f64, f64, f64) {
        let a = self.inner.attenuation;
        (decimal(a.constant), decimal(a.linear), decimal(a.quadratic))
    }

    /// Whether occluders shadow the light's diffuse and specular terms.
    #[getter]
    fn shadows(&self) -> bool {
        self.inner.shadows
    }

    /// `A_j`.
    #[getter]
    fn ambient(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.ambient)
    }

    /// `D_j`.
    #[getter]
    fn diffuse(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.diffuse)
    }

    /// `S_j`.
    #[getter]
    fn specular(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color.specular)
    }

    fn __repr__(&self) -> String {
        let (l, c) = (&self.inner, &self.inner.color);
        let repr = format!(
            "glint.SpotLight(position={}, direction={}, cutoff={}, exponent={}, ambient={}, diffuse={}, specular={}, attenuation=({}, {}, {}))",
            fmt(l.position),
            fmt(l.direction),
            l.cutoff_deg,
            l.exponent,
            fmt(c.ambient),
            fmt(c.diffuse),
            fmt(c.specular),
            l.attenuation.constant,
            l.attenuation.linear,
            l.attenuation.quadratic
        );
        with_shadows(optional(optional(repr, "inner_cutoff", l.inner_cutoff_deg), "range", l.range), self.inner.shadows)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        let l = slf.get().inner;
        kwargs.set_item("position", tuple3(l.position))?;
        kwargs.set_item("direction", tuple3(l.direction))?;
        kwargs.set_item("cutoff", decimal(l.cutoff_deg))?;
        kwargs.set_item("exponent", decimal(l.exponent))?;
        kwargs.set_item("attenuation", slf.get().attenuation())?;
        kwargs.set_item("inner_cutoff", l.inner_cutoff_deg.map(decimal))?;
        kwargs.set_item("range", l.range.map(decimal))?;
        color_kwargs(slf.py(), &l.color, &kwargs)?;
        if l.shadows {
            kwargs.set_item("shadows", true)?;
        }
        reduce(slf.as_any(), kwargs)
    }
}

/// `repr` with `, NAME=VALUE` before its closing parenthesis where the
/// optional field is given.
fn optional(repr: String, name: &str, value: Option<f32>) -> String {
    match (repr.strip_suffix(')'), value) {
        (Some(head), Some(v)) => format!("{head}, {name}={v})"),
        _ => repr,
    }
}

/// A core rule's rejection as Python's `ValueError`.
fn rule(result: glint::Result<()>) -> PyResult<()> {
    result.map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A new area light, held to the core's rules (`Light::validate`).
fn checked(light: Light) -> PyResult<Light> {
    light.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(light)
}

/// A rectangle that emits light: the points `position + s u + t v`, `s`
/// and `t` in [-1/2, 1/2], of radiance `color`, on the side `u x v` points
/// to (both with `two_sided`). Not drawn.
#[pyclass(name = "RectLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyRectLight {
    inner: RectLight,
}

#[pymethods]
impl PyRectLight {
    /// `RectLight(position, u, v, color=1, *, two_sided=False, shadows=False, shadow_samples=64)`.
    #[new]
    #[pyo3(signature = (position, u, v, color=None, *, two_sided=false, shadows=false, shadow_samples=DEFAULT_SHADOW_SAMPLES))]
    fn new(
        position: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        color: Option<&Bound<'_, PyAny>>,
        two_sided: bool,
        shadows: bool,
        shadow_samples: u32,
    ) -> PyResult<Self> {
        let light = checked(Light::Rect(RectLight {
            shadows,
            position: vec3(position, "position")?,
            u: vec3(u, "u")?,
            v: vec3(v, "v")?,
            color: color.map_or(Ok(Vec3::ONE), |c| read_color(c, "color"))?,
            two_sided,
            shadow_samples,
        }))?;
        let Light::Rect(inner) = light else { unreachable!("a rect light stays one") };
        Ok(PyRectLight { inner })
    }

    /// World-space centre.
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        tuple3(self.inner.position)
    }

    /// The first edge (a whole side).
    #[getter]
    fn u(&self) -> (f64, f64, f64) {
        tuple3(self.inner.u)
    }

    /// The second edge.
    #[getter]
    fn v(&self) -> (f64, f64, f64) {
        tuple3(self.inner.v)
    }

    /// Emitted radiance.
    #[getter]
    fn color(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color)
    }

    /// Whether it emits on both sides.
    #[getter]
    fn two_sided(&self) -> bool {
        self.inner.two_sided
    }

    /// Whether occluders shadow it (soft shadows).
    #[getter]
    fn shadows(&self) -> bool {
        self.inner.shadows
    }

    /// Samples over the light, for its shadows and its specular lobe.
    #[getter]
    fn shadow_samples(&self) -> u32 {
        self.inner.shadow_samples
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        with_shadows(
            format!(
                "glint.RectLight(position={}, u={}, v={}, color={}, two_sided={}, shadow_samples={})",
                fmt(l.position),
                fmt(l.u),
                fmt(l.v),
                fmt(l.color),
                if l.two_sided { "True" } else { "False" },
                l.shadow_samples
            ),
            l.shadows,
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        let l = slf.get().inner;
        kwargs.set_item("position", tuple3(l.position))?;
        kwargs.set_item("u", tuple3(l.u))?;
        kwargs.set_item("v", tuple3(l.v))?;
        kwargs.set_item("color", tuple3(l.color))?;
        kwargs.set_item("two_sided", l.two_sided)?;
        kwargs.set_item("shadows", l.shadows)?;
        kwargs.set_item("shadow_samples", l.shadow_samples)?;
        reduce(slf.as_any(), kwargs)
    }
}

/// A disk that emits light: centre `position`, unit normal `direction`
/// (the side it emits to; both with `two_sided`), `radius`, radiance
/// `color`. Not drawn.
#[pyclass(name = "DiskLight", module = "glint", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDiskLight {
    inner: DiskLight,
}

#[pymethods]
impl PyDiskLight {
    /// `DiskLight(position, direction, radius, color=1, *, two_sided=False, shadows=False, shadow_samples=64)`.
    #[new]
    #[pyo3(signature = (position, direction, radius, color=None, *, two_sided=false, shadows=false, shadow_samples=DEFAULT_SHADOW_SAMPLES))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        position: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
        radius: f64,
        color: Option<&Bound<'_, PyAny>>,
        two_sided: bool,
        shadows: bool,
        shadow_samples: u32,
    ) -> PyResult<Self> {
        let light = checked(Light::Disk(DiskLight {
            shadows,
            position: vec3(position, "position")?,
            direction: self::direction(direction, "direction")?,
            radius: radius as f32,
            color: color.map_or(Ok(Vec3::ONE), |c| read_color(c, "color"))?,
            two_sided,
            shadow_samples,
        }))?;
        let Light::Disk(inner) = light else { unreachable!("a disk light stays one") };
        Ok(PyDiskLight { inner })
    }

    /// World-space centre.
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        tuple3(self.inner.position)
    }

    /// Unit normal, the side it emits to.
    #[getter]
    fn direction(&self) -> (f64, f64, f64) {
        tuple3(self.inner.direction)
    }

    /// Its radius.
    #[getter]
    fn radius(&self) -> f64 {
        decimal(self.inner.radius)
    }

    /// Emitted radiance.
    #[getter]
    fn color(&self) -> (f64, f64, f64) {
        tuple3(self.inner.color)
    }

    /// Whether it emits on both sides.
    #[getter]
    fn two_sided(&self) -> bool {
        self.inner.two_sided
    }

    /// Whether occluders shadow it (soft shadows).
    #[getter]
    fn shadows(&self) -> bool {
        self.inner.shadows
    }

    /// Samples over the light, for its shadows and its specular lobe.
    #[getter]
    fn shadow_samples(&self) -> u32 {
        self.inner.shadow_samples
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        with_shadows(
            format!(
                "glint.DiskLight(position={}, direction={}, radius={}, color={}, two_sided={}, shadow_samples={})",
                fmt(l.position),
                fmt(l.direction),
                l.radius,
                fmt(l.color),
                if l.two_sided { "True" } else { "False" },
                l.shadow_samples
            ),
            l.shadows,
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let kwargs = PyDict::new(slf.py());
        let l = slf.get().inner;
        kwargs.set_item("position", tuple3(l.position))?;
        kwargs.set_item("direction", tuple3(l.direction))?;
        kwargs.set_item("radius", decimal(l.radius))?;
        kwargs.set_item("color", tuple3(l.color))?;
        kwargs.set_item("two_sided", l.two_sided)?;
        kwargs.set_item("shadows", l.shadows)?;
        kwargs.set_item("shadow_samples", l.shadow_samples)?;
        reduce(slf.as_any(), kwargs)
    }
}

/// A core light from any of the six classes.
pub fn from_python(obj: &Bound<'_, PyAny>) -> PyResult<Light> {
    if let Ok(l) = obj.cast::<PyAmbientLight>() {
        return Ok(Light::Ambient { color: l.get().color });
    }
    if let Ok(l) = obj.cast::<PyDirectionalLight>() {
        return Ok(Light::Directional(l.get().inner));
    }
    if let Ok(l) = obj.cast::<PyPointLight>() {
        return Ok(Light::Point(l.get().inner));
    }
    if let Ok(l) = obj.cast::<PySpotLight>() {
        return Ok(Light::Spot(l.get().inner));
    }
    if let Ok(l) = obj.cast::<PyRectLight>() {
        return Ok(Light::Rect(l.get().inner));
    }
    if let Ok(l) = obj.cast::<PyDiskLight>() {
        return Ok(Light::Disk(l.get().inner));
    }
    let type_name = obj.get_type().name()?;
    Err(PyValueError::new_err(format!(
        "light: must be a glint.AmbientLight, DirectionalLight, PointLight, SpotLight, RectLight or DiskLight, got {type_name}"
    )))
}

/// The Python object of a core light.
pub fn to_python<'py>(py: Python<'py>, light: &Light) -> PyResult<Bound<'py, PyAny>> {
    Ok(match *light {
        Light::Ambient { color } => Bound::new(py, PyAmbientLight { color })?.into_any(),
        Light::Directional(inner) => Bound::new(py, PyDirectionalLight { inner })?.into_any(),
        Light::Point(inner) => Bound::new(py, PyPointLight { inner })?.into_any(),
        Light::Spot(inner) => Bound::new(py, PySpotLight { inner })?.into_any(),
        Light::Rect(inner) => Bound::new(py, PyRectLight { inner })?.into_any(),
        Light::Disk(inner) => Bound::new(py, PyDiskLight { inner })?.into_any(),
    })
}

/// A light's pickling state: its kind and its numbers (see `state`).
pub fn state<'py>(py: Python<'py>, light: &Light) -> (&'static str, Bound<'py, pyo3::types::PyBytes>) {
    let colors = |c: &LightColor| [c.ambient, c.diffuse, c.specular].into_iter().flat_map(|v| v.to_array());
    let attenuation = |a: &Attenuation| [a.constant, a.linear, a.quadratic];
    let mut values: Vec<f32> = match light {
        Light::Ambient { color } => color.to_array().to_vec(),
        Light::Directional(d) => d.direction.to_array().into_iter().chain(colors(&d.color)).collect(),
        Light::Point(p) => p
            .position
            .to_array()
            .into_iter()
            .chain(attenuation(&p.attenuation))
            .chain(colors(&p.color))
            .chain([p.range.unwrap_or(f32::NAN)])
            .collect(),
        Light::Spot(s) => s
            .position
            .to_array()
            .into_iter()
            .chain(s.direction.to_array())
            .chain([s.cutoff_deg, s.exponent])
            .chain(attenuation(&s.attenuation))
            .chain(colors(&s.color))
            .chain([s.inner_cutoff_deg.unwrap_or(f32::NAN), s.range.unwrap_or(f32::NAN)])
            .collect(),
        Light::Rect(r) => [r.position, r.u, r.v, r.color]
            .into_iter()
            .flat_map(|v| v.to_array())
            .chain([f32::from(u8::from(r.two_sided)), r.shadow_samples as f32])
            .collect(),
        Light::Disk(d) => [d.position, d.direction]
            .into_iter()
            .flat_map(|v| v.to_array())
            .chain([d.radius])
            .chain(d.color.to_array())
            .chain([f32::from(u8::from(d.two_sided)), d.shadow_samples as f32])
            .collect(),
    };
    // A light that casts shadows has one more number, 1 (a state without it
    // is a light without shadows).
    if light.shadows() {
        values.push(1.0);
    }
    (light.kind_name(), crate::state::f32_bytes(py, values))
}

/// A light back from its pickling state (the scene checks lights when it is
/// prepared, as for every light).
pub fn from_state(kind: &str, values: &[u8]) -> PyResult<Light> {
    let v = crate::state::read_f32s(values, "light")?;
    let wanted = match kind {
        "ambient" => 3,
        "directional" => 12,
        "point" => 16,
        "spot" => 22,
        "rect" => 14,
        "disk" => 12,
        _ => 0,
    };
    if wanted == 0 || (v.len() != wanted && !(kind != "ambient" && v.len() == wanted + 1 && v[wanted] == 1.0)) {
        return Err(crate::state::damaged("light"));
    }
    let shadows = v.len() > wanted;
    let vec3 = |i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]);
    let color = |i: usize| LightColor { ambient: vec3(i), diffuse: vec3(i + 3), specular: vec3(i + 6) };
    let attenuation = |i: usize| Attenuation { constant: v[i], linear: v[i + 1], quadratic: v[i + 2] };
    // NaN: not given.
    let optional = |i: usize| (!v[i].is_nan()).then_some(v[i]);
    Ok(match kind {
        "ambient" => Light::Ambient { color: vec3(0) },
        "directional" => Light::Directional(DirectionalLight { shadows, direction: vec3(0), color: color(3) }),
        "point" => Light::Point(PointLight {
            shadows,
            position: vec3(0),
            attenuation: attenuation(3),
            range: optional(15),
            color: color(6),
        }),
        "rect" => Light::Rect(RectLight {
            shadows,
            position: vec3(0),
            u: vec3(3),
            v: vec3(6),
            color: vec3(9),
            two_sided: v[12] == 1.0,
            shadow_samples: v[13] as u32,
        }),
        "disk" => Light::Disk(DiskLight {
            shadows,
            position: vec3(0),
            direction: vec3(3),
            radius: v[6],
            color: vec3(7),
            two_sided: v[10] == 1.0,
            shadow_samples: v[11] as u32,
        }),
        _ => Light::Spot(SpotLight {
            shadows,
            position: vec3(0),
            direction: vec3(3),
            cutoff_deg: v[6],
            exponent: v[7],
            inner_cutoff_deg: optional(20),
            attenuation: attenuation(8),
            range: optional(21),
            color: color(11),
        }),
    })
}
