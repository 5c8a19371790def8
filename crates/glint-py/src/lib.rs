//! # glint-py
//!
//! The Python extension module `glint._glint` behind the `glint` Python
//! package (distributed as `glint-renderer`). It exposes glint's scenes,
//! meshes, materials, lights and cameras, and renders into NumPy arrays; the
//! pure-Python part of the package (`python/glint/`) re-exports it and adds
//! helpers. `docs/python.md` is the user's guide.
//!
//! Design rules:
//! - Renders release the GIL and run on one rayon pool per process
//!   ([`pool`]), so any number of Python threads may render at once; there is
//!   no other process-global state.
//! - Every bad argument is a Python exception naming the argument
//!   (`ValueError`, `glint.SceneError`, `FileNotFoundError`), never a panic.
//! - A scene is prepared (validated, moved to world space) once and shared by
//!   every render of it.

#![warn(missing_docs)]

mod arrays;
mod brdf;
mod camera;
mod dataset;
mod error;
mod frame;
mod light;
mod material;
mod mesh;
mod pool;
mod scene;
mod state;

use glam::Vec3;
use glint::{AovSet, RenderOptions};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyString;

use camera::PyCamera;
use frame::{aov_named, PyFrame};
use scene::PyScene;

/// The overrides a render call may give, already checked.
#[derive(Default)]
struct Overrides {
    width: Option<u32>,
    height: Option<u32>,
    samples: Option<u32>,
    background: Option<Vec3>,
    output: Option<glint::OutputEncoding>,
    transparent: Option<bool>,
    interpolation: Option<glint::Interpolation>,
    model: Option<glint::Brdf>,
    local_viewer: Option<bool>,
    two_sided: Option<bool>,
    cull: Option<glint::Cull>,
    aovs: AovSet,
    budget: glint::MemoryBudget,
    /// Worker threads (0: the default count).
    threads: usize,
}

/// The AOVs of an `aovs` argument: None, `"all"`, a name, or names.
fn aov_set(obj: Option<&Bound<'_, PyAny>>) -> PyResult<AovSet> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(AovSet::NONE) };
    if let Ok(text) = obj.cast::<PyString>() {
        let text: String = text.extract()?;
        if text.trim() == "all" {
            return Ok(AovSet::ALL);
        }
        return text.split(',').map(aov_named).collect();
    }
    let mut set = AovSet::NONE;
    for item in
        obj.try_iter().map_err(|_| PyValueError::new_err("aovs: must be a name, \"all\" or a sequence of names"))?
    {
        let name: String = item?.extract().map_err(|_| PyValueError::new_err("aovs: names must be strings"))?;
        set = if name == "all" { AovSet::ALL } else { set.with(aov_named(&name)?) };
    }
    Ok(set)
}

/// The budget of a `max_memory` argument: None (the machine's), a size
/// string (`"512M"`, `"4G"`) or an int of bytes.
fn budget(obj: Option<&Bound<'_, PyAny>>) -> PyResult<glint::MemoryBudget> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(glint::MemoryBudget::machine()) };
    if let Ok(text) = obj.cast::<PyString>() {
        let text: String = text.extract()?;
        return glint::MemoryBudget::parse(&text).map_err(|m| PyValueError::new_err(format!("max_memory: {m}")));
    }
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyValueError::new_err("max_memory: must be a size (\"512M\", \"4G\") or an int of bytes"));
    }
    match obj.extract::<i128>() {
        Ok(bytes) if bytes > 0 => Ok(glint::MemoryBudget::new(u64::try_from(bytes).unwrap_or(u64::MAX))),
        Ok(bytes) => Err(PyValueError::new_err(format!("max_memory: must be more than 0 bytes, got {bytes}"))),
        Err(_) => Err(PyValueError::new_err("max_memory: must be a size (\"512M\", \"4G\") or an int of bytes")),
    }
}

impl Overrides {
    #[allow(clippy::too_many_arguments)]
    fn parse(
        width: Option<i64>,
        height: Option<i64>,
        interpolation: Option<&str>,
        model: Option<&str>,
        samples: Option<i64>,
        aovs: Option<&Bound<'_, PyAny>>,
        background: Option<&Bound<'_, PyAny>>,
        output: Option<&str>,
        transparent: Option<bool>,
        local_viewer: Option<bool>,
        two_sided: Option<bool>,
        cull: Option<&str>,
        max_memory: Option<&Bound<'_, PyAny>>,
        threads: Option<i64>,
    ) -> PyResult<Overrides> {
        Ok(Overrides {
            width: width.map(|w| camera::image_edge(w, "width")).transpose()?,
            height: height.map(|h| camera::image_edge(h, "height")).transpose()?,
            samples: samples.map(scene::samples).transpose()?,
            background: background.map(|b| arrays::color(b, "background")).transpose()?,
            output: output.map(scene::output).transpose()?,
            transparent,
            interpolation: interpolation.map(scene::interpolation).transpose()?,
            model: model.map(scene::model).transpose()?,
            local_viewer,
            two_sided,
            cull: cull.map(scene::cull).transpose()?,
            aovs: aov_set(aovs)?,
            budget: budget(max_memory)?,
            threads: pool::thread_argument(threads, "threads")?,
        })
    }
}

/// One view to render: its matrices and settings.
struct Job {
    view: glint::CameraMatrices,
    image: glint::ImageSettings,
    shading: glint::ShadingSettings,
}

fn job(scene: &PyScene, camera: Option<&PyCamera>, o: &Overrides) -> Job {
    let mut image = scene.inner.image;
    let mut shading = scene.inner.shading;
    let camera = camera.copied().unwrap_or(scene.camera);
    let (width, height) = camera.resolve_size(o.width, o.height, (image.width, image.height));
    image.width = width;
    image.height = height;
    image.samples = o.samples.unwrap_or(image.samples);
    image.background = o.background.unwrap_or(image.background);
    image.output = o.output.unwrap_or(image.output);
    image.transparent = o.transparent.unwrap_or(image.transparent);
    shading.interpolation = o.interpolation.unwrap_or(shading.interpolation);
    shading.model = o.model.unwrap_or(shading.model);
    shading.local_viewer = o.local_viewer.unwrap_or(shading.local_viewer);
    shading.two_sided = o.two_sided.unwrap_or(shading.two_sided);
    shading.cull = o.cull.unwrap_or(shading.cull);
    Job { view: camera.matrices(width, height), image, shading }
}

fn render_jobs(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    cameras: Vec<Option<PyCamera>>,
    o: Overrides,
) -> PyResult<Vec<PyFrame>> {
    let prepared = PyScene::prepared(scene, &o.budget, o.threads)?;
    let jobs: Vec<Job> = {
        let s = scene.try_borrow()?;
        cameras.iter().map(|c| job(&s, c.as_ref(), &o)).collect()
    };
    // One warning per call, however many views share the problem.
    if let Some(warning) = jobs.iter().find_map(|j| glint::budget::depth_warning(&j.view)) {
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        PyErr::warn(py, category.as_any(), &std::ffi::CString::new(warning).unwrap_or_default(), 1)?;
    }
    let options = RenderOptions { aovs: o.aovs, budget: o.budget };
    let frames = pool::run(py, o.threads, || {
        jobs.iter().map(|j| prepared.render(&j.view, &j.image, &j.shading, &options)).collect::<glint::Result<Vec<_>>>()
    })?
    .map_err(error::to_py_err)?;
    frames.into_iter().map(|f| PyFrame::new(py, f)).collect()
}

/// Render `scene` through `camera` (default: the scene's camera) and return
/// a `glint.Frame`. Keyword arguments override the scene's settings for this
/// render only; `aovs` names the extra outputs (`"depth"`, `"normal"`,
/// `"alpha"`, `"object_id"`, `"emission"`, `"ambient"`, `"diffuse"`,
/// `"specular"`, or `"all"`). The image size is `width`/`height`, else the
/// camera's, else the scene's. `threads` is the number of worker threads
/// (default: `set_threads`'s). The GIL is released while rendering.
#[pyfunction]
#[pyo3(signature = (scene, camera=None, *, width=None, height=None, interpolation=None, model=None, samples=None,
    aovs=None, background=None, output=None, transparent=None, local_viewer=None, two_sided=None, cull=None,
    max_memory=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn render(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    camera: Option<&Bound<'_, PyCamera>>,
    width: Option<i64>,
    height: Option<i64>,
    interpolation: Option<&str>,
    model: Option<&str>,
    samples: Option<i64>,
    aovs: Option<&Bound<'_, PyAny>>,
    background: Option<&Bound<'_, PyAny>>,
    output: Option<&str>,
    transparent: Option<bool>,
    local_viewer: Option<bool>,
    two_sided: Option<bool>,
    cull: Option<&str>,
    max_memory: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
) -> PyResult<PyFrame> {
    let o = Overrides::parse(
        width,
        height,
        interpolation,
        model,
        samples,
        aovs,
        background,
        output,
        transparent,
        local_viewer,
        two_sided,
        cull,
        max_memory,
        threads,
    )?;
    let mut frames = render_jobs(py, scene, vec![camera.map(|c| *c.get())], o)?;
    frames.pop().ok_or_else(|| PyValueError::new_err("no frame"))
}

/// Render `scene` from each of `cameras` (an iterable of `glint.Camera`),
/// sharing the prepared scene; returns a list of `glint.Frame`. Takes the
/// same keyword arguments as `render`.
#[pyfunction]
#[pyo3(signature = (scene, cameras, *, width=None, height=None, interpolation=None, model=None, samples=None,
    aovs=None, background=None, output=None, transparent=None, local_viewer=None, two_sided=None, cull=None,
    max_memory=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn render_views(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    cameras: &Bound<'_, PyAny>,
    width: Option<i64>,
    height: Option<i64>,
    interpolation: Option<&str>,
    model: Option<&str>,
    samples: Option<i64>,
    aovs: Option<&Bound<'_, PyAny>>,
    background: Option<&Bound<'_, PyAny>>,
    output: Option<&str>,
    transparent: Option<bool>,
    local_viewer: Option<bool>,
    two_sided: Option<bool>,
    cull: Option<&str>,
    max_memory: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
) -> PyResult<Vec<PyFrame>> {
    let o = Overrides::parse(
        width,
        height,
        interpolation,
        model,
        samples,
        aovs,
        background,
        output,
        transparent,
        local_viewer,
        two_sided,
        cull,
        max_memory,
        threads,
    )?;
    let mut list = Vec::new();
    for (i, item) in cameras.try_iter()?.enumerate() {
        let item = item?;
        let camera = item.cast::<PyCamera>().map_err(|_| {
            PyValueError::new_err(format!(
                "cameras[{i}]: must be a glint.Camera, got {}",
                item.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        list.push(Some(*camera.get()));
    }
    render_jobs(py, scene, list, o)
}

/// The object-to-world matrix of the scene format's `translate`, `rotate`
/// (degrees about x, then y, then z) and `scale` (a number or three):
/// `T * Rz * Ry * Rx * S`, as a (4, 4) float64 array, composed exactly as
/// scene files compose it.
#[pyfunction]
#[pyo3(signature = (translate=None, rotate=None, scale=None))]
fn transform<'py>(
    py: Python<'py>,
    translate: Option<&Bound<'py, PyAny>>,
    rotate: Option<&Bound<'py, PyAny>>,
    scale: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    // Scene files hold these as f32; round the same way before composing.
    let t = translate.map_or(Ok(Vec3::ZERO), |v| arrays::vec3(v, "translate"))?;
    let r = rotate.map_or(Ok(Vec3::ZERO), |v| arrays::vec3(v, "rotate"))?;
    let s = scale.map_or(Ok(Vec3::ONE), |v| arrays::color(v, "scale"))?;
    if s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
        return Err(PyValueError::new_err(format!("scale: no factor may be 0, got {s}")));
    }
    let m = glint::scene::compose_transform(t, r, s);
    Ok(arrays::dmat4_to_numpy(py, m.as_dmat4()))
}

/// The number of worker threads renders use when they ask for none
/// (`set_threads`'s count, else `RAYON_NUM_THREADS`, else one per core).
#[pyfunction]
fn thread_count() -> PyResult<usize> {
    pool::threads()
}

/// Set the number of worker threads renders use when they ask for none
/// (`threads=`); None or 0 restores the default (`RAYON_NUM_THREADS`, else
/// one per core). Each count's threads are started once, on first use.
#[pyfunction]
#[pyo3(signature = (threads))]
fn set_threads(threads: Option<i64>) -> PyResult<()> {
    pool::set_default(pool::thread_argument(threads, "threads")?);
    Ok(())
}

/// The instruction set renders run on: "avx2" (AVX2 and FMA) or
/// "baseline" (SSE2), chosen at run time; the environment variable
/// GLINT_CPU=baseline forces the baseline.
#[pyfunction]
fn cpu() -> &'static str {
    glint::Cpu::active().name()
}

/// The extension module.
#[pymodule]
fn _glint(m: &Bound<'_, PyModule>) -> PyResult<()> {
    glint::Cpu::from_env().map_err(pyo3::exceptions::PyImportError::new_err)?;
    let py = m.py();
    m.add("SceneError", py.get_type::<error::SceneError>())?;
    m.add_class::<PyScene>()?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<material::PyMaterial>()?;
    m.add_class::<light::PyAmbientLight>()?;
    m.add_class::<light::PyDirectionalLight>()?;
    m.add_class::<light::PyPointLight>()?;
    m.add_class::<light::PySpotLight>()?;
    m.add_class::<light::PyRectLight>()?;
    m.add_class::<light::PyDiskLight>()?;
    m.add_class::<PyCamera>()?;
    m.add_class::<PyFrame>()?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(brdf::brdf, m)?)?;
    m.add_function(wrap_pyfunction!(brdf::light_response, m)?)?;
    m.add_function(wrap_pyfunction!(material::_material_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(render_views, m)?)?;
    m.add_function(wrap_pyfunction!(transform, m)?)?;
    m.add_function(wrap_pyfunction!(thread_count, m)?)?;
    m.add_function(wrap_pyfunction!(set_threads, m)?)?;
    m.add_function(wrap_pyfunction!(light::_rebuild, m)?)?;
    m.add_function(wrap_pyfunction!(camera::_camera_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::_mesh_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(scene::_scene_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(frame::_frame_from_state, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(cpu, m)?)?;
    m.add_function(wrap_pyfunction!(dataset::_dataset_plan, m)?)?;
    m.add_function(wrap_pyfunction!(dataset::_dataset_object, m)?)?;
    m.add_function(wrap_pyfunction!(dataset::_dataset_append_log, m)?)?;
    Ok(())
}
