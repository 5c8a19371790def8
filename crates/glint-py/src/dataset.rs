//! `glint.dataset.render`'s Rust half: the plan of a run (its config, its
//! objects, its output folder checked) and one object rendered, so that
//! the Python front end can run the objects here, one after another, or on
//! a Dask cluster's workers, and log each as it comes back. The options
//! are the CLI's (`glint::dataset::DatasetOptions`, read by the same rules).

use std::path::PathBuf;

use glint::dataset::{self, options, DatasetConfig, DatasetOptions, SourceObject};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::error::to_py_err;
use crate::pool;

/// A non-negative integer keyword as u32.
fn count(obj: Option<i64>, name: &str) -> PyResult<Option<u32>> {
    obj.map(|v| {
        u32::try_from(v).map_err(|_| PyValueError::new_err(format!("{name}: must be from 0 to 2^32 - 1, got {v}")))
    })
    .transpose()
}

/// One count or a sequence of counts.
fn counts(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<u32>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    let bad = || PyValueError::new_err(format!("{name}: must be an integer from 0 to 2^32 - 1 or a sequence of them"));
    let values: Vec<i64> = match obj.extract::<i64>() {
        Ok(v) => vec![v],
        Err(_) => obj.extract::<Vec<i64>>().map_err(|_| bad())?,
    };
    values.into_iter().map(|v| u32::try_from(v).map_err(|_| bad())).collect::<PyResult<_>>().map(Some)
}

/// One number or a sequence of numbers.
fn numbers(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<f32>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    if let Ok(v) = obj.extract::<f32>() {
        return Ok(Some(vec![v]));
    }
    obj.extract::<Vec<f32>>()
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{name}: must be a number or a sequence of numbers")))
}

/// Names as one comma-separated string or a sequence of strings.
fn names(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<String>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    if let Ok(text) = obj.cast::<PyString>() {
        let text: String = text.extract()?;
        return Ok(Some(text.split(',').map(|s| s.trim().to_string()).collect()));
    }
    obj.extract::<Vec<String>>()
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{name}: must be a comma-separated string or a sequence of names")))
}

/// `"WxH"`, `"W"`, an int W (square) or `(W, H)`.
fn size(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<(u32, u32)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    let text = if let Ok(text) = obj.cast::<PyString>() {
        text.extract::<String>()?
    } else if let Ok(w) = obj.extract::<i64>() {
        w.to_string()
    } else if let Ok((w, h)) = obj.extract::<(i64, i64)>() {
        format!("{w}x{h}")
    } else {
        return Err(PyValueError::new_err("size: must be \"WxH\", an int or a (width, height) pair"));
    };
    options::parse_size("size", &text).map(Some).map_err(to_py_err)
}

/// `"I/N"` or `(I, N)`.
fn shard(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<(usize, usize)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(None) };
    let text = if let Ok(text) = obj.cast::<PyString>() {
        text.extract::<String>()?
    } else if let Ok((i, n)) = obj.extract::<(i64, i64)>() {
        format!("{i}/{n}")
    } else {
        return Err(PyValueError::new_err("shard: must be \"I/N\" or an (i, n) pair"));
    };
    options::parse_shard("shard", &text).map(Some).map_err(to_py_err)
}

/// The plan of a run: the resolved config (as the TOML `OUT/config.toml`
/// holds) and the objects `(id, path)` of `source` (this shard's), with
/// OUT created and its config written or checked. See
/// `glint.dataset.render` for the arguments.
#[pyfunction]
#[pyo3(signature = (source, out, config=None, views=None, pattern=None, azimuths=None, elevations=None,
    radius=None, fov=None, seed=None, size=None, samples=None, passes=None, bit_depth=None, depth_scale=None, cameras=None, png_compression=None, lights=None, light_count=None,
    light_intensity=None, light_spread=None, light_tint=None, materials=None, shard=None))]
#[allow(clippy::too_many_arguments)]
pub fn _dataset_plan(
    source: String,
    out: PathBuf,
    config: Option<PathBuf>,
    views: Option<i64>,
    pattern: Option<String>,
    azimuths: Option<i64>,
    elevations: Option<&Bound<'_, PyAny>>,
    radius: Option<&Bound<'_, PyAny>>,
    fov: Option<&Bound<'_, PyAny>>,
    seed: Option<i64>,
    size: Option<&Bound<'_, PyAny>>,
    samples: Option<i64>,
    passes: Option<&Bound<'_, PyAny>>,
    bit_depth: Option<i64>,
    depth_scale: Option<f32>,
    cameras: Option<&Bound<'_, PyAny>>,
    png_compression: Option<String>,
    lights: Option<String>,
    light_count: Option<&Bound<'_, PyAny>>,
    light_intensity: Option<&Bound<'_, PyAny>>,
    light_spread: Option<f32>,
    light_tint: Option<f32>,
    materials: Option<&Bound<'_, PyAny>>,
    shard: Option<&Bound<'_, PyAny>>,
) -> PyResult<(String, Vec<(String, String)>)> {
    let base = match &config {
        Some(path) => DatasetConfig::from_file(path).map_err(to_py_err)?,
        None => DatasetConfig::default(),
    };
    let options = DatasetOptions {
        views: count(views, "views")?,
        pattern,
        azimuths: count(azimuths, "azimuths")?,
        elevations: numbers(elevations, "elevations")?,
        radius: numbers(radius, "radius")?,
        fov: numbers(fov, "fov")?,
        seed: count(seed, "seed")?,
        size: self::size(size)?,
        samples: count(samples, "samples")?,
        passes: names(passes, "passes")?,
        bit_depth: count(bit_depth, "bit_depth")?,
        depth_scale,
        cameras: names(cameras, "cameras")?,
        png_compression,
        lights,
        light_count: counts(light_count, "light_count")?,
        light_intensity: numbers(light_intensity, "light_intensity")?,
        light_spread,
        light_tint,
        materials: names(materials, "materials")?,
    };
    let resolved = options.apply(base, &|name| name.to_string()).map_err(to_py_err)?;
    let shard = self::shard(shard)?;
    let mut objects = dataset::source::collect(&source).map_err(to_py_err)?;
    if let Some(shard) = shard {
        objects = options::shard(objects, shard);
    }
    dataset::prepare_output(&out, &resolved).map_err(to_py_err)?;
    let toml = resolved.to_toml().map_err(to_py_err)?;
    Ok((toml, objects.into_iter().map(|o| (o.id, o.path.display().to_string())).collect()))
}

/// Render one object of a plan into `out` (the GIL released): a dict of
/// its outcome, `id`, `path`, `status` ("done", "skipped" or "failed"),
/// `views`, `rendered`, `skipped`, `triangles`, `seconds`, `error` (None
/// or the one-line message), `warnings` (the mesh reader's) and `log` (its
/// line for `OUT/log.jsonl`). A failing object is an outcome, not an
/// exception: a run goes on past it.
#[pyfunction]
#[pyo3(signature = (id, path, config, out, max_memory=None, threads=None))]
pub fn _dataset_object<'py>(
    py: Python<'py>,
    id: String,
    path: PathBuf,
    config: &str,
    out: PathBuf,
    max_memory: Option<&Bound<'py, PyAny>>,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = DatasetConfig::from_toml(config, &dataset::config_path(&out)).map_err(to_py_err)?;
    let budget = crate::budget(max_memory)?;
    let threads = pool::thread_argument(threads, "threads")?;
    let object = SourceObject { id, path };
    let (outcome, warnings) = pool::run(py, threads, || {
        let mut warnings = Vec::new();
        let outcome = dataset::render_object(&object, &config, &out, &budget, &mut |w| warnings.push(w), &mut || {});
        (outcome, warnings)
    })?;
    let d = PyDict::new(py);
    d.set_item("id", &object.id)?;
    d.set_item("path", object.path.display().to_string())?;
    d.set_item("log", options::log_line(&object, outcome.as_ref()))?;
    d.set_item("warnings", warnings)?;
    match outcome {
        Ok(r) => {
            d.set_item("status", if r.already_done { "skipped" } else { "done" })?;
            d.set_item("views", r.rendered + r.skipped)?;
            d.set_item("rendered", r.rendered)?;
            d.set_item("skipped", r.skipped)?;
            d.set_item("triangles", r.triangles)?;
            d.set_item("seconds", r.seconds)?;
            d.set_item("error", py.None())?;
        }
        Err(err) => {
            d.set_item("status", "failed")?;
            for key in ["views", "rendered", "skipped", "triangles"] {
                d.set_item(key, 0)?;
            }
            d.set_item("seconds", py.None())?;
            d.set_item("error", err.to_string())?;
        }
    }
    Ok(d)
}

/// Append `lines` (each an object's `log`) to `OUT/log.jsonl`.
#[pyfunction]
pub fn _dataset_append_log(out: PathBuf, lines: Vec<String>) -> PyResult<()> {
    dataset::append_log(&out, &lines).map_err(to_py_err)
}
