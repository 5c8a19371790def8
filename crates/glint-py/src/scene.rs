//! `glint.Scene`: objects, lights, a camera and the image and shading
//! settings; from a scene file or built in code.
//!
//! Design rule: the scene is validated and moved to world space once (a
//! `PreparedScene`, cached), and every render shares that immutable data;
//! adding an object or a light drops the cache. Renders never hold a borrow
//! of the scene while the GIL is released, so another thread may change the
//! scene meanwhile without blocking or being blocked.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use glam::{Mat4, Vec3};
use glint::EnumNames;
use glint::{
    Brdf, Cull, ImageSettings, Interpolation, Light, Material, Object, Outline, OutputEncoding, PreparedScene, Scene,
    ShadingSettings,
};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};

use crate::arrays::{self, tuple3};
use crate::camera::{image_edge, PyCamera, View};
use crate::error::to_py_err;
use crate::light;
use crate::material;
use crate::mesh::{self, PyMesh};
use crate::pool;
use crate::state;

/// A scene: what to render.
#[pyclass(name = "Scene", module = "glint")]
pub struct PyScene {
    /// The core scene (its `camera` is unused: see `camera`).
    pub inner: Scene,
    /// The camera used when a render names none.
    pub camera: PyCamera,
    /// The prepared scene of the current objects and lights, once built.
    prepared: Mutex<Option<Arc<PreparedScene>>>,
    /// Counts changes to objects and lights, so that a preparation started
    /// before a change is not cached after it.
    generation: u64,
}

fn parse_choice<T: Copy>(value: &str, name: &str, choices: &[(&str, T)]) -> PyResult<T> {
    let wanted = value.trim().to_ascii_lowercase().replace('_', "-");
    choices.iter().find(|(n, _)| *n == wanted).map(|(_, v)| *v).ok_or_else(|| {
        let names: Vec<String> = choices.iter().map(|(n, _)| format!("{n:?}")).collect();
        PyValueError::new_err(format!("{name}: must be one of {}, got {value:?}", names.join(", ")))
    })
}

fn name_of<T: Copy + PartialEq>(value: T, choices: &[(&'static str, T)]) -> &'static str {
    choices.iter().find(|(_, v)| *v == value).map_or("?", |(n, _)| n)
}

/// `interpolation` values.
pub const INTERPOLATIONS: &[(&str, Interpolation)] = Interpolation::NAMES;
/// `model` values.
pub const MODELS: &[(&str, Brdf)] = Brdf::NAMES;
/// `cull` values.
pub const CULLS: &[(&str, Cull)] = Cull::NAMES;
/// `output` values.
pub const OUTPUTS: &[(&str, OutputEncoding)] = OutputEncoding::NAMES;

/// Parse an `interpolation` argument.
pub fn interpolation(value: &str) -> PyResult<Interpolation> {
    parse_choice(value, "interpolation", INTERPOLATIONS)
}
/// Parse a `model` argument.
pub fn model(value: &str) -> PyResult<Brdf> {
    parse_choice(value, "model", MODELS)
}
/// Parse a `cull` argument.
pub fn cull(value: &str) -> PyResult<Cull> {
    parse_choice(value, "cull", CULLS)
}
/// Parse an `output` argument.
pub fn output(value: &str) -> PyResult<OutputEncoding> {
    parse_choice(value, "output", OUTPUTS)
}
/// Check a `samples` argument.
pub fn samples(value: i64) -> PyResult<u32> {
    if ![1, 2, 4].contains(&value) {
        return Err(PyValueError::new_err(format!("samples: must be 1, 2 or 4 (per axis), got {value}")));
    }
    Ok(value as u32)
}

/// An `outline` argument: None, or a dict with `width` (pixels, an
/// integer) and `color` (linear RGB or a grey), each optional (1, black),
/// held to the core's rule (`glint::Outline::validate`).
pub fn outline(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Outline>> {
    let Some(value) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    let dict = value.cast::<PyDict>().map_err(|_| {
        PyValueError::new_err("outline: expected None or a dict such as {\"width\": 1, \"color\": (0, 0, 0)}")
    })?;
    let rule = |err: glint::Error| PyValueError::new_err(err.under("outline").to_string());
    let mut outline = Outline::default();
    for (key, item) in dict.iter() {
        match key.extract::<String>().unwrap_or_default().as_str() {
            "width" => {
                let width: i64 = item
                    .extract()
                    .map_err(|_| PyValueError::new_err(format!("outline.width: expected an integer, got {item}")))?;
                Outline::validate_width(width).map_err(rule)?;
                outline.width = width as u32;
            }
            "color" => outline.color = arrays::color(&item, "outline.color")?,
            _ => {
                return Err(PyValueError::new_err(format!("outline: unknown key {key}; the keys are width and color")))
            }
        }
    }
    outline.validate().map_err(rule)?;
    Ok(Some(outline))
}

/// An outline as the dict `outline` reads.
fn outline_dict<'py>(py: Python<'py>, outline: &Option<Outline>) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(o) = outline else { return Ok(None) };
    let dict = PyDict::new(py);
    dict.set_item("width", o.width)?;
    dict.set_item("color", tuple3(o.color))?;
    Ok(Some(dict))
}

/// An affine, invertible object-to-world matrix (4 x 4, as on paper).
fn transform(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Mat4> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Mat4::IDENTITY) };
    let m = arrays::mat4(obj, "transform")?;
    glint::scene::validate_transform(&m).map_err(to_py_err)?;
    Ok(m)
}

/// The material slots of an object using `mesh`, from a `material` argument.
fn materials(obj: Option<&Bound<'_, PyAny>>, mesh: &glint::Mesh) -> PyResult<Vec<Material>> {
    let slots = mesh.materials.len().max(1);
    if let Some(list) = obj.and_then(|o| o.cast::<PyList>().ok()) {
        let list: Vec<Material> = list
            .iter()
            .map(|m| material::from_python(Some(&m)).map(|m| m.unwrap_or_default()))
            .collect::<PyResult<_>>()?;
        if list.is_empty() {
            return Err(PyValueError::new_err("material: an empty list; give at least one material"));
        }
        return Ok(list);
    }
    Ok(match material::from_python(obj)? {
        Some(m) => vec![m; slots],
        None if !mesh.materials.is_empty() => mesh.materials.iter().map(|m| m.material).collect(),
        None => vec![Material::default()],
    })
}

impl PyScene {
    /// A scene around a core scene, with the core scene's camera.
    pub fn wrap(inner: Scene) -> PyScene {
        let camera = PyCamera { view: View::LookAt(inner.camera), size: None };
        PyScene { inner, camera, prepared: Mutex::new(None), generation: 0 }
    }

    fn changed(&mut self) {
        self.generation += 1;
        *self.prepared.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
    }

    /// The prepared scene, built (with the GIL released, within `budget`,
    /// on the pool of `threads` workers, 0 for the default count) if not
    /// cached.
    pub fn prepared(
        slf: &Bound<'_, PyScene>,
        budget: &glint::MemoryBudget,
        threads: usize,
    ) -> PyResult<Arc<PreparedScene>> {
        let py = slf.py();
        let (snapshot, generation) = {
            let scene = slf.try_borrow()?;
            if let Some(p) = scene.prepared.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                return Ok(Arc::clone(p));
            }
            // Meshes are shared, so the copy is cheap.
            (scene.inner.clone(), scene.generation)
        };
        let prepared = pool::run(py, threads, || PreparedScene::with_budget(&snapshot, budget))?.map_err(to_py_err)?;
        let prepared = Arc::new(prepared);
        let scene = slf.try_borrow()?;
        if scene.generation == generation {
            *scene.prepared.lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::clone(&prepared));
        }
        Ok(prepared)
    }

    fn push_object(
        &mut self,
        mesh: Arc<glint::Mesh>,
        source: glint::scene::MeshSource,
        name: String,
        material: Option<&Bound<'_, PyAny>>,
        transform_arg: Option<&Bound<'_, PyAny>>,
        tangent: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let materials = materials(material, &mesh)?;
        for m in &materials {
            material::check(m)?;
        }
        let world_from_object = transform(transform_arg)?;
        let tangent = match tangent.filter(|t| !t.is_none()) {
            Some(t) => {
                let t = arrays::vec3(t, "tangent")?;
                Object::validate_tangent(t).map_err(|e| PyValueError::new_err(e.to_string()))?;
                Some(t)
            }
            None => None,
        };
        self.inner.objects.push(Object { name, mesh, materials, world_from_object, source, tangent });
        self.changed();
        Ok(self.inner.objects.len() - 1)
    }
}

#[pymethods]
impl PyScene {
    /// An empty scene (no objects, no lights) with the given settings; every
    /// argument has the scene format's default.
    #[new]
    #[pyo3(signature = (*, width=800, height=600, background=None, samples=1, output="none", transparent=false,
        interpolation="phong", model="blinn-phong", local_viewer=true, two_sided=false, cull="back", camera=None,
        outline=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: i64,
        height: i64,
        background: Option<&Bound<'_, PyAny>>,
        samples: i64,
        output: &str,
        transparent: bool,
        interpolation: &str,
        model: &str,
        local_viewer: bool,
        two_sided: bool,
        cull: &str,
        camera: Option<&Bound<'_, PyCamera>>,
        outline: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let image = ImageSettings {
            width: image_edge(width, "width")?,
            height: image_edge(height, "height")?,
            background: background.map_or(Ok(Vec3::ZERO), |b| arrays::color(b, "background"))?,
            samples: self::samples(samples)?,
            output: self::output(output)?,
            transparent,
            outline: self::outline(outline)?,
        };
        let shading = ShadingSettings {
            model: self::model(model)?,
            interpolation: self::interpolation(interpolation)?,
            local_viewer,
            two_sided,
            cull: self::cull(cull)?,
        };
        let mut scene = PyScene::wrap(Scene { image, shading, ..Scene::default() });
        if let Some(c) = camera {
            scene.camera = *c.get();
        }
        Ok(scene)
    }

    /// Read a scene file (`.toml` or `.json`, `docs/scene-format.md`), or a
    /// bare mesh file (`.obj .ply .stl .gltf .glb`) framed and lit as `glint
    /// render` does it (`glint::scene::load_model`: the file's camera, lights
    /// and materials where it has them; `view=(azimuth, elevation)` in
    /// degrees frames it from there). Reader warnings are `UserWarning`s.
    #[staticmethod]
    #[pyo3(signature = (path, view=None))]
    fn load(py: Python<'_>, path: PathBuf, view: Option<(f32, f32)>) -> PyResult<Self> {
        if glint::scene::is_model_file(&path) {
            let (model, warnings) = py.detach(|| {
                let mut warnings = Vec::new();
                let model = glint::scene::load_model(&path, view, &mut |w| warnings.push(w));
                (model, warnings)
            });
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            for warning in warnings {
                let text = std::ffi::CString::new(warning.replace('\0', " ")).unwrap_or_default();
                PyErr::warn(py, &category, &text, 1)?;
            }
            return Ok(PyScene::wrap(model.map_err(to_py_err)?.scene));
        }
        if view.is_some() {
            return Err(crate::error::SceneError::new_err("view: frames a mesh file; a scene file has its own camera"));
        }
        // The core reports a wrong extension as an I/O error; it is a bad
        // argument, so it is a SceneError (ValueError) here.
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(extension.as_deref(), Some("toml") | Some("json")) {
            return Err(crate::error::SceneError::new_err(format!(
                "{}: not a scene file: the name must end in .toml or .json",
                path.display()
            )));
        }
        let scene = py.detach(|| glint::scene::load(&path)).map_err(to_py_err)?;
        Ok(PyScene::wrap(scene))
    }

    /// Write the scene as a scene file, TOML or JSON by the extension of
    /// `path` (replaced whole or not at all). Meshes are named by their OBJ
    /// file or built-in shape; a mesh made from arrays, or a camera made
    /// from matrices, cannot be written (`SceneError`).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let mut scene = self.inner.clone();
        match self.camera.view {
            View::LookAt(camera) => scene.camera = camera,
            View::Matrices(_) => return Err(crate::error::SceneError::new_err(
                "camera: a camera given by matrices cannot be written in a scene file (it has no eye, target and up)",
            )),
        }
        if let Some((width, height)) = self.camera.size {
            (scene.image.width, scene.image.height) = (width, height);
        }
        py.detach(|| scene.save(&path)).map_err(to_py_err)
    }

    /// A scene from TOML text; mesh paths are relative to `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_toml(text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let scene = glint::scene::parse_toml(text, Path::new("<toml>"), &base).map_err(to_py_err)?;
        Ok(PyScene::wrap(scene))
    }

    /// A scene from JSON text; mesh paths are relative to `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_json(text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let scene = glint::scene::parse_json(text, Path::new("<json>"), &base).map_err(to_py_err)?;
        Ok(PyScene::wrap(scene))
    }

    /// The built-in demo scene (the one `glint render` draws by default).
    #[staticmethod]
    fn demo() -> Self {
        PyScene::wrap(glint::scene::demo())
    }

    /// Add a mesh; returns the object's index (its `object_id`).
    ///
    /// `mesh` is a `glint.Mesh`, a `trimesh.Trimesh`, or an (N, 3) array of
    /// vertices with `faces` (M, 3) and optional `normals` (N, 3) and
    /// `colors` (N, 3 or 4). `material` is a `glint.Material`, a preset name,
    /// a list of them (one per material slot of a multi-material OBJ), or
    /// None (the mesh file's own materials, else OpenGL's default).
    /// `transform` is the 4 x 4 object-to-world matrix (see `glint.transform`).
    /// `tangent` is the scene file's `tangent`: the direction of `alpha[0]`
    /// for the anisotropic models (finite, not zero; by default each
    /// triangle's dp/du where the mesh has texture coordinates, else +x).
    #[pyo3(signature = (mesh, faces=None, normals=None, colors=None, *, material=None, transform=None, name=None,
        tangent=None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        mesh: &Bound<'_, PyAny>,
        faces: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        material: Option<&Bound<'_, PyAny>>,
        transform: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
        tangent: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let extra = |what: &str| {
            PyValueError::new_err(format!("{what}: not allowed with a mesh object (they come from the mesh)"))
        };
        if let Ok(m) = mesh.cast::<PyMesh>() {
            if faces.is_some() || normals.is_some() || colors.is_some() {
                return Err(extra("faces, normals, colors"));
            }
            let m = m.get();
            let name = name.unwrap_or_else(|| m.name.clone());
            return self.push_object(Arc::clone(&m.inner), m.source.clone(), name, material, transform, tangent);
        }
        let (core, default_name) = if let Some(faces) = faces.filter(|f| !f.is_none()) {
            (Arc::new(mesh::from_arrays(mesh, faces, normals, colors, None)?), "mesh".to_string())
        } else if (mesh.hasattr("vertices")? && mesh.hasattr("faces")?) || mesh.hasattr("geometry")? {
            if normals.is_some() || colors.is_some() {
                return Err(extra("normals, colors"));
            }
            let converted = py.import("glint._convert")?.call_method1("from_trimesh", (mesh,))?;
            let converted = converted.cast::<PyDict>()?;
            let get = |k: &str| converted.get_item(k).ok().flatten();
            let v = get("vertices").ok_or_else(|| PyValueError::new_err("mesh: no vertices"))?;
            let f = get("faces").ok_or_else(|| PyValueError::new_err("mesh: no faces"))?;
            let n = get("normals");
            let c = get("colors");
            let label: String = get("name").map_or(Ok("trimesh".to_string()), |n| n.extract())?;
            (Arc::new(mesh::from_arrays(&v, &f, n.as_ref(), c.as_ref(), None)?), label)
        } else {
            return Err(PyValueError::new_err(
                "faces: required when mesh is an array of vertices (or pass a glint.Mesh or trimesh.Trimesh)",
            ));
        };
        self.push_object(
            core,
            glint::scene::MeshSource::Code,
            name.unwrap_or(default_name),
            material,
            transform,
            tangent,
        )
    }

    /// Add a built-in shape by name (`sphere`, `icosphere`, `cube`, `plane`,
    /// `torus`, `cylinder`, `teapot`) with its parameters (as `glint.Mesh.sphere`
    /// etc.); returns the object's index. `tangent` as in `add_mesh`.
    #[pyo3(signature = (shape, *, material=None, transform=None, name=None, tangent=None, **params))]
    #[allow(clippy::too_many_arguments)]
    fn add_shape(
        &mut self,
        py: Python<'_>,
        shape: &str,
        material: Option<&Bound<'_, PyAny>>,
        transform: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
        tangent: Option<&Bound<'_, PyAny>>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<usize> {
        if glint::mesh::builtin::ShapeKind::from_name(shape).is_none() {
            let names: Vec<&str> = glint::mesh::builtin::ShapeKind::NAMES.iter().map(|(n, _)| *n).collect();
            return Err(PyValueError::new_err(format!("shape: must be one of {}, got {shape:?}", names.join(", "))));
        }
        let class = py.get_type::<PyMesh>();
        let made = class.getattr(shape)?.call((), params)?;
        let made = made.cast::<PyMesh>()?.get().clone();
        self.push_object(made.inner, made.source, name.unwrap_or(made.name), material, transform, tangent)
    }

    /// Add a light (`AmbientLight`, `DirectionalLight`, `PointLight` or
    /// `SpotLight`); returns its index.
    fn add_light(&mut self, light: &Bound<'_, PyAny>) -> PyResult<usize> {
        let light: Light = light::from_python(light)?;
        self.inner.lights.push(light);
        self.changed();
        Ok(self.inner.lights.len() - 1)
    }

    /// Remove every light.
    fn clear_lights(&mut self) {
        self.inner.lights.clear();
        self.changed();
    }

    /// The lights, as Python objects (copies).
    #[getter]
    fn lights<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.inner.lights.iter().map(|l| light::to_python(py, l)).collect()
    }

    /// The objects' names, in order (the index is the `object_id`).
    #[getter]
    fn object_names(&self) -> Vec<String> {
        self.inner.objects.iter().map(|o| o.name.clone()).collect()
    }

    /// The mesh of object `index`; negative indices count from the end, as
    /// for a list. `IndexError` when out of range.
    fn mesh(&self, index: isize) -> PyResult<PyMesh> {
        let count = self.inner.objects.len();
        let object = index
            .checked_add(if index < 0 { count as isize } else { 0 })
            .and_then(|i| usize::try_from(i).ok())
            .and_then(|i| self.inner.objects.get(i))
            .ok_or_else(|| PyIndexError::new_err(format!("mesh index {index} out of range ({count} objects)")))?;
        Ok(PyMesh { inner: Arc::clone(&object.mesh), name: object.name.clone(), source: object.source.clone() })
    }

    /// Number of objects.
    fn __len__(&self) -> usize {
        self.inner.objects.len()
    }

    /// Total triangles over all objects.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.triangle_count()
    }

    /// World-space bounds of all objects `((min), (max))`, or None when empty.
    fn bounds(&self) -> Option<arrays::Bounds> {
        let mut result: Option<(Vec3, Vec3)> = None;
        for object in &self.inner.objects {
            let Some((lo, hi)) = object.mesh.bounds() else { continue };
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let p = object.world_from_object.transform_point3(corner);
                result = Some(match result {
                    None => (p, p),
                    Some((a, b)) => (a.min(p), b.max(p)),
                });
            }
        }
        result.map(|(lo, hi)| (tuple3(lo), tuple3(hi)))
    }

    /// Validate and prepare the objects and lights now (renders do it on
    /// first use and cache it).
    fn prepare(slf: &Bound<'_, Self>) -> PyResult<()> {
        PyScene::prepared(slf, &glint::MemoryBudget::machine(), 0).map(|_| ())
    }

    /// An independent copy (meshes are shared; they are immutable).
    fn copy(&self) -> PyScene {
        let mut copy = PyScene::wrap(self.inner.clone());
        copy.camera = self.camera;
        *copy.prepared.get_mut().unwrap_or_else(|e| e.into_inner()) =
            self.prepared.lock().unwrap_or_else(|e| e.into_inner()).clone();
        copy
    }

    /// The camera used when `render` is given none.
    #[getter]
    fn get_camera(&self) -> PyCamera {
        self.camera
    }

    #[setter]
    fn set_camera(&mut self, camera: &Bound<'_, PyCamera>) {
        self.camera = *camera.get();
    }

    /// Image width in pixels.
    #[getter]
    fn get_width(&self) -> u32 {
        self.inner.image.width
    }

    #[setter]
    fn set_width(&mut self, value: i64) -> PyResult<()> {
        self.inner.image.width = image_edge(value, "width")?;
        Ok(())
    }

    /// Image height in pixels.
    #[getter]
    fn get_height(&self) -> u32 {
        self.inner.image.height
    }

    #[setter]
    fn set_height(&mut self, value: i64) -> PyResult<()> {
        self.inner.image.height = image_edge(value, "height")?;
        Ok(())
    }

    /// Colour where no surface is seen.
    #[getter]
    fn get_background(&self) -> (f64, f64, f64) {
        tuple3(self.inner.image.background)
    }

    #[setter]
    fn set_background(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.image.background = arrays::color(value, "background")?;
        Ok(())
    }

    /// Supersamples per axis: 1, 2 or 4.
    #[getter]
    fn get_samples(&self) -> u32 {
        self.inner.image.samples
    }

    #[setter]
    fn set_samples(&mut self, value: i64) -> PyResult<()> {
        self.inner.image.samples = samples(value)?;
        Ok(())
    }

    /// Colour encoding: `"none"` (clamped linear) or `"srgb"`.
    #[getter]
    fn get_output(&self) -> &'static str {
        name_of(self.inner.image.output, OUTPUTS)
    }

    #[setter]
    fn set_output(&mut self, value: &str) -> PyResult<()> {
        self.inner.image.output = output(value)?;
        Ok(())
    }

    /// Whether the background is transparent (alpha = coverage).
    #[getter]
    fn get_transparent(&self) -> bool {
        self.inner.image.transparent
    }

    #[setter]
    fn set_transparent(&mut self, value: bool) {
        self.inner.image.transparent = value;
    }

    /// Silhouette and crease lines: None, or `{"width": pixels, "color":
    /// (r, g, b)}` (docs/scene-format.md, `[image] outline`).
    #[getter]
    fn get_outline<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        outline_dict(py, &self.inner.image.outline)
    }

    #[setter]
    fn set_outline(&mut self, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        self.inner.image.outline = outline(value)?;
        Ok(())
    }

    /// `"flat"`, `"gouraud"` or `"phong"`.
    #[getter]
    fn get_interpolation(&self) -> &'static str {
        name_of(self.inner.shading.interpolation, INTERPOLATIONS)
    }

    #[setter]
    fn set_interpolation(&mut self, value: &str) -> PyResult<()> {
        self.inner.shading.interpolation = interpolation(value)?;
        Ok(())
    }

    /// `"blinn-phong"`, `"phong"` or `"lambert"`.
    #[getter]
    fn get_model(&self) -> &'static str {
        name_of(self.inner.shading.model, MODELS)
    }

    #[setter]
    fn set_model(&mut self, value: &str) -> PyResult<()> {
        self.inner.shading.model = model(value)?;
        Ok(())
    }

    /// `V` from the point to the eye (True) or the infinite viewer (False).
    #[getter]
    fn get_local_viewer(&self) -> bool {
        self.inner.shading.local_viewer
    }

    #[setter]
    fn set_local_viewer(&mut self, value: bool) {
        self.inner.shading.local_viewer = value;
    }

    /// Light back faces with the reversed normal.
    #[getter]
    fn get_two_sided(&self) -> bool {
        self.inner.shading.two_sided
    }

    #[setter]
    fn set_two_sided(&mut self, value: bool) {
        self.inner.shading.two_sided = value;
    }

    /// Face culling: `"back"`, `"front"` or `"none"`.
    #[getter]
    fn get_cull(&self) -> &'static str {
        name_of(self.inner.shading.cull, CULLS)
    }

    #[setter]
    fn set_cull(&mut self, value: &str) -> PyResult<()> {
        self.inner.shading.cull = cull(value)?;
        Ok(())
    }

    /// Pickle support: settings, cameras, lights and objects as core values,
    /// bit for bit; each mesh once, however many objects share it (see
    /// `_scene_from_state`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.try_borrow()?;
        let scene = &this.inner;
        let (image, shading) = (&scene.image, &scene.shading);
        let image_state = (
            image.width,
            image.height,
            state::vec3_bytes(py, &[image.background]),
            image.samples,
            name_of(image.output, OUTPUTS),
            image.transparent,
            image.outline.map(|o| (o.width, state::vec3_bytes(py, &[o.color]))),
        );
        let shading_state = (
            name_of(shading.model, MODELS),
            name_of(shading.interpolation, INTERPOLATIONS),
            shading.local_viewer,
            shading.two_sided,
            name_of(shading.cull, CULLS),
        );
        // The core scene's own camera (a look-at camera), kept as well.
        let core_camera = PyCamera { view: View::LookAt(scene.camera), size: None };
        let lights: Vec<_> = scene.lights.iter().map(|l| light::state(py, l)).collect();
        let mut meshes: Vec<PyMesh> = Vec::new();
        let mut objects = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            let index = match meshes.iter().position(|m| Arc::ptr_eq(&m.inner, &object.mesh)) {
                Some(index) => index,
                None => {
                    meshes.push(PyMesh {
                        inner: Arc::clone(&object.mesh),
                        name: object.name.clone(),
                        source: object.source.clone(),
                    });
                    meshes.len() - 1
                }
            };
            let materials: Vec<_> = object.materials.iter().map(|m| state::material_state(py, m)).collect();
            let transform = state::f32_bytes(py, object.world_from_object.to_cols_array());
            objects.push((
                object.name.clone(),
                index,
                materials,
                transform,
                state::vec3_bytes(py, &[object.tangent.unwrap_or(Vec3::ZERO)]),
            ));
        }
        let args = (image_state, shading_state, this.camera, core_camera, lights, meshes, objects);
        let rebuild = py.import("glint._glint")?.getattr("_scene_from_state")?;
        Ok((rebuild, args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "glint.Scene({} objects, {} triangles, {} lights, {}x{})",
            self.inner.objects.len(),
            self.inner.triangle_count(),
            self.inner.lights.len(),
            self.inner.image.width,
            self.inner.image.height
        )
    }
}

/// What `Scene.__reduce__` pickles per object: name, mesh index, material
/// states, transform bytes.
type ObjectState<'py> =
    (String, usize, Vec<(Bound<'py, PyBytes>, Option<String>)>, Bound<'py, PyBytes>, Bound<'py, PyBytes>);

/// The unpickling constructor of `Scene` (the arguments `__reduce__` gives).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn _scene_from_state<'py>(
    image: (i64, i64, Bound<'py, PyBytes>, i64, String, bool, Option<(u32, Bound<'py, PyBytes>)>),
    shading: (String, String, bool, bool, String),
    camera: Bound<'py, PyCamera>,
    core_camera: Bound<'py, PyCamera>,
    lights: Vec<(String, Bound<'py, PyBytes>)>,
    meshes: Vec<Bound<'py, PyMesh>>,
    objects: Vec<ObjectState<'py>>,
) -> PyResult<PyScene> {
    let (width, height, background, samples, output, transparent, outline) = image;
    let [r, g, b] = state::read_array::<3>(background.as_bytes(), "background")?;
    let outline = match outline {
        Some((width, color)) => {
            let [r, g, b] = state::read_array::<3>(color.as_bytes(), "outline")?;
            let outline = Outline { width, color: Vec3::new(r, g, b) };
            outline.validate().map_err(|_| state::damaged("outline"))?;
            Some(outline)
        }
        None => None,
    };
    let image = ImageSettings {
        width: image_edge(width, "width")?,
        height: image_edge(height, "height")?,
        background: Vec3::new(r, g, b),
        samples: self::samples(samples)?,
        output: self::output(&output)?,
        transparent,
        outline,
    };
    let (model, interpolation, local_viewer, two_sided, cull) = shading;
    let shading = ShadingSettings {
        model: self::model(&model)?,
        interpolation: self::interpolation(&interpolation)?,
        local_viewer,
        two_sided,
        cull: self::cull(&cull)?,
    };
    let View::LookAt(core_camera) = core_camera.get().view else { return Err(state::damaged("camera")) };
    let lights =
        lights.iter().map(|(kind, values)| light::from_state(kind, values.as_bytes())).collect::<PyResult<_>>()?;
    let objects = objects
        .into_iter()
        .map(|(name, index, materials, transform, tangent)| {
            let mesh = meshes.get(index).ok_or_else(|| state::damaged("object mesh"))?;
            let materials = materials
                .iter()
                .map(|(values, brdf)| state::material_from_state(values.as_bytes(), brdf.as_deref()))
                .collect::<PyResult<Vec<_>>>()?;
            if materials.is_empty() {
                return Err(state::damaged("object materials"));
            }
            let world_from_object = Mat4::from_cols_array(&state::read_array::<16>(transform.as_bytes(), "transform")?);
            // Zero stands for no tangent given (texture coordinates' dp/du).
            let tangent = Vec3::from_array(state::read_array::<3>(tangent.as_bytes(), "tangent")?);
            let tangent = (tangent != Vec3::ZERO).then_some(tangent);
            if let Some(t) = tangent {
                Object::validate_tangent(t).map_err(|_| state::damaged("tangent"))?;
            }
            let mesh = mesh.get();
            Ok(Object {
                name,
                mesh: Arc::clone(&mesh.inner),
                materials,
                world_from_object,
                source: mesh.source.clone(),
                tangent,
            })
        })
        .collect::<PyResult<_>>()?;
    let mut scene =
        PyScene::wrap(Scene { image, shading, camera: core_camera, lights, objects, textures: Default::default() });
    scene.camera = *camera.get();
    Ok(scene)
}
