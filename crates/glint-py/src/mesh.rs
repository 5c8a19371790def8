//! `glint.Mesh`: an immutable triangle mesh, from NumPy arrays, a mesh file (OBJ, PLY, STL) or
//! a built-in shape. Meshes are shared (not copied) by the objects that use
//! them.

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec2;
use glint::mesh::builtin::{ParameterRange, Shape, ShapeKind, ShapeParameter};
use glint::mesh::normals::{vertex_normals, NormalWeighting};
use glint::mesh::NamedMaterial;
use glint::scene::MeshSource;
use glint::Mesh;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use crate::arrays::{self, tuple3, vec3_rows, vec3s_to_numpy};
use crate::error::to_py_err;
use crate::state::{self, MaterialState};

/// An indexed triangle mesh in object space.
#[pyclass(name = "Mesh", module = "glint", frozen)]
#[derive(Clone)]
pub struct PyMesh {
    /// The core mesh, shared with the scenes that use it.
    pub inner: Arc<Mesh>,
    /// A default object name (the shape or file name).
    pub name: String,
    /// What the mesh came from, for `Scene.save`.
    pub source: MeshSource,
}

/// A mesh from Python arrays, every argument checked.
pub fn from_arrays(
    vertices: &Bound<'_, PyAny>,
    faces: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    colors: Option<&Bound<'_, PyAny>>,
    texcoords: Option<&Bound<'_, PyAny>>,
) -> PyResult<Mesh> {
    let positions = arrays::float_rows(vertices, "vertices", &[3])?;
    let count = positions.nrows();
    arrays::check_count(count, "vertices")?;
    let triangles = arrays::faces(faces, "faces", count)?;
    arrays::check_count(triangles.len(), "faces")?;
    let positions = vec3_rows(&positions);
    let same_rows = |rows: &Array2<f32>, name: &str| -> PyResult<()> {
        if rows.nrows() != count {
            return Err(PyValueError::new_err(format!(
                "{name}: {} rows for {count} vertices; give one per vertex",
                rows.nrows()
            )));
        }
        Ok(())
    };
    let normals = match normals.filter(|n| !n.is_none()) {
        Some(n) => {
            let rows = arrays::float_rows(n, "normals", &[3])?;
            same_rows(&rows, "normals")?;
            let normals = vec3_rows(&rows);
            if let Some(i) = normals.iter().position(|n| n.length_squared() < 1e-24) {
                return Err(PyValueError::new_err(format!("normals[{i}]: has zero length")));
            }
            normals
        }
        None => vertex_normals(&positions, &triangles, NormalWeighting::default()),
    };
    let colors = match colors.filter(|c| !c.is_none()) {
        Some(c) => {
            let rows = arrays::colors(c, "colors")?;
            same_rows(&rows, "colors")?;
            vec3_rows(&rows)
        }
        None => Vec::new(),
    };
    let texcoords = match texcoords.filter(|t| !t.is_none()) {
        Some(t) => {
            let rows = arrays::float_rows(t, "texcoords", &[2])?;
            same_rows(&rows, "texcoords")?;
            rows.outer_iter().map(|r| Vec2::new(r[0], r[1])).collect()
        }
        None => Vec::new(),
    };
    let mesh = Mesh { positions, normals, colors, texcoords, triangles, ..Mesh::default() };
    mesh.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(mesh)
}

fn positive(value: f64, name: &str) -> PyResult<f32> {
    if !(value.is_finite() && value > 0.0) {
        return Err(PyValueError::new_err(format!("{name}: must be a finite number > 0, got {value}")));
    }
    Ok(value as f32)
}

/// A count within the shape registry's range for `parameter` of `kind`.
fn count_in(value: i64, kind: ShapeKind, parameter: ShapeParameter) -> PyResult<u32> {
    let name = parameter.to_string();
    let Some(ParameterRange::Count { low, high }) = kind.range(parameter) else {
        return Err(PyValueError::new_err(format!("{name}: a {kind} has no such count")));
    };
    if value < i64::from(low) || value > i64::from(high) {
        return Err(PyValueError::new_err(format!("{name}: must be in {low}..={high}, got {value}")));
    }
    Ok(value as u32)
}

impl PyMesh {
    /// The mesh of a built-in shape (parameters checked by the caller).
    fn shape(spec: Shape) -> PyMesh {
        PyMesh { inner: Arc::new(spec.build()), name: spec.kind().to_string(), source: MeshSource::Shape(spec) }
    }
}

#[pymethods]
impl PyMesh {
    /// `Mesh(vertices, faces, normals=None, colors=None, *, texcoords=None)`:
    /// `vertices` (N, 3) floats, `faces` (M, 3) integer indices
    /// (counter-clockwise seen from the front), `normals` (N, 3) (computed,
    /// angle-weighted, when omitted), `colors` (N, 3) or (N, 4) linear RGB
    /// floats or uint8 (divided by 255; alpha ignored), which replace the
    /// material's ambient and diffuse, `texcoords` (N, 2) texture
    /// coordinates (s, t), t = 0 at the image's bottom row.
    #[new]
    #[pyo3(signature = (vertices, faces, normals=None, colors=None, *, texcoords=None))]
    fn new(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        texcoords: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(PyMesh {
            inner: Arc::new(from_arrays(vertices, faces, normals, colors, texcoords)?),
            name: "mesh".to_string(),
            source: MeshSource::Code,
        })
    }

    /// Read a Wavefront OBJ file (and the MTL files it names).
    #[staticmethod]
    fn load_obj(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let mesh = py.detach(|| glint::mesh::obj::load(&path)).map_err(to_py_err)?;
        let name = path.display().to_string();
        let absolute = std::path::absolute(&path).unwrap_or(path);
        Ok(PyMesh { inner: Arc::new(mesh), name, source: MeshSource::File(absolute) })
    }

    /// `Mesh.load(path, smooth=False)`: read a mesh file of any supported
    /// type, chosen by its extension (.obj, .ply, .stl, .gltf, .glb; glTF:
    /// the default scene flattened, node transforms applied). Tolerated defects
    /// are reported as `UserWarning`s. `smooth`: `True` welds the vertices
    /// and gives smooth angle-weighted normals, a number (degrees, 0 to 180)
    /// does so but keeps edges sharper than that angle; `False` keeps the
    /// file's normals (STL: flat).
    #[staticmethod]
    #[pyo3(signature = (path, smooth=None))]
    fn load(py: Python<'_>, path: PathBuf, smooth: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let crease = match smooth.filter(|s| !s.is_none()) {
            None => None,
            Some(s) if s.is_instance_of::<pyo3::types::PyBool>() => s.extract::<bool>()?.then_some(180.0),
            Some(s) => {
                let degrees: f64 = s
                    .extract()
                    .map_err(|_| PyValueError::new_err("smooth: expected True, False or a crease angle in degrees"))?;
                if !(0.0..=180.0).contains(&degrees) {
                    return Err(PyValueError::new_err(format!(
                        "smooth: {degrees} degrees is not a crease angle (0 to 180)"
                    )));
                }
                Some(degrees as f32)
            }
        };
        let (mesh, warnings) = py.detach(|| {
            let mut warnings = Vec::new();
            let mesh = glint::mesh::load_reporting(&path, &mut |w| warnings.push(w)).map(|m| match crease {
                Some(degrees) => m.smooth_normals(degrees),
                None => m,
            });
            (mesh, warnings)
        });
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        for warning in warnings {
            let text = std::ffi::CString::new(warning.replace('\0', " ")).unwrap_or_default();
            PyErr::warn(py, &category, &text, 1)?;
        }
        let mesh = mesh.map_err(to_py_err)?;
        let name = path.display().to_string();
        // A scene file cannot say `smooth` yet, so a smoothed mesh is saved
        // as one made in code would be (`Scene.save` refuses it).
        let source = match crease {
            None => MeshSource::File(std::path::absolute(&path).unwrap_or(path)),
            Some(_) => MeshSource::Code,
        };
        Ok(PyMesh { inner: Arc::new(mesh), name, source })
    }

    /// A latitude-longitude sphere centred at the origin, poles on y.
    #[staticmethod]
    #[pyo3(signature = (radius=1.0, segments=64, rings=32))]
    fn sphere(radius: f64, segments: i64, rings: i64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Sphere {
            radius: positive(radius, "radius")?,
            segments: count_in(segments, ShapeKind::Sphere, ShapeParameter::Segments)?,
            rings: count_in(rings, ShapeKind::Sphere, ShapeParameter::Rings)?,
        }))
    }

    /// A subdivided icosahedron centred at the origin.
    #[staticmethod]
    #[pyo3(signature = (radius=1.0, subdivisions=3))]
    fn icosphere(radius: f64, subdivisions: i64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Icosphere {
            radius: positive(radius, "radius")?,
            subdivisions: count_in(subdivisions, ShapeKind::Icosphere, ShapeParameter::Subdivisions)?,
        }))
    }

    /// A cube of edge `size` centred at the origin.
    #[staticmethod]
    #[pyo3(signature = (size=1.0))]
    fn cube(size: f64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Cube { size: positive(size, "size")? }))
    }

    /// A square in the XZ plane facing +y, of edge `size`.
    #[staticmethod]
    #[pyo3(signature = (size=2.0, subdivisions=1))]
    fn plane(size: f64, subdivisions: i64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Plane {
            size: positive(size, "size")?,
            subdivisions: count_in(subdivisions, ShapeKind::Plane, ShapeParameter::Subdivisions)?,
        }))
    }

    /// A torus around y.
    #[staticmethod]
    #[pyo3(signature = (major_radius=1.0, minor_radius=0.25, major_segments=64, minor_segments=32))]
    fn torus(major_radius: f64, minor_radius: f64, major_segments: i64, minor_segments: i64) -> PyResult<Self> {
        let major = positive(major_radius, "major_radius")?;
        let minor = positive(minor_radius, "minor_radius")?;
        if minor >= major {
            return Err(PyValueError::new_err(format!(
                "minor_radius: must be less than major_radius ({major_radius}), got {minor_radius}"
            )));
        }
        Ok(Self::shape(Shape::Torus {
            major_radius: major,
            minor_radius: minor,
            major_segments: count_in(major_segments, ShapeKind::Torus, ShapeParameter::MajorSegments)?,
            minor_segments: count_in(minor_segments, ShapeKind::Torus, ShapeParameter::MinorSegments)?,
        }))
    }

    /// A capped cylinder, axis y, centred at the origin.
    #[staticmethod]
    #[pyo3(signature = (radius=0.5, height=1.0, segments=64))]
    fn cylinder(radius: f64, height: f64, segments: i64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Cylinder {
            radius: positive(radius, "radius")?,
            height: positive(height, "height")?,
            segments: count_in(segments, ShapeKind::Cylinder, ShapeParameter::Segments)?,
        }))
    }

    /// The Utah teapot (3.15 tall, standing on y = 0, spout towards +x).
    #[staticmethod]
    #[pyo3(signature = (subdivisions=8))]
    fn teapot(subdivisions: i64) -> PyResult<Self> {
        Ok(Self::shape(Shape::Teapot {
            subdivisions: count_in(subdivisions, ShapeKind::Teapot, ShapeParameter::Subdivisions)?,
        }))
    }

    /// Vertex positions, (N, 3) float32 (a copy).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3s_to_numpy(py, &self.inner.positions)
    }

    /// Unit vertex normals, (N, 3) float32 (a copy).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3s_to_numpy(py, &self.inner.normals)
    }

    /// Per-vertex colours, (N, 3) float32 (a copy), or None.
    #[getter]
    fn colors<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        (!self.inner.colors.is_empty()).then(|| vec3s_to_numpy(py, &self.inner.colors))
    }

    /// Per-vertex texture coordinates (s, t), (N, 2) float32 (a copy), or
    /// None; t = 0 is the image's bottom row (OpenGL's and OBJ's convention).
    #[getter]
    fn texcoords<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        (!self.inner.texcoords.is_empty()).then(|| {
            let flat: Vec<f32> = self.inner.texcoords.iter().flat_map(|v| v.to_array()).collect();
            let array = Array2::from_shape_vec((self.inner.texcoords.len(), 2), flat).expect("2 per row");
            PyArray2::from_owned_array(py, array)
        })
    }

    /// Triangles, (M, 3) uint32 vertex indices (a copy).
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        let flat: Vec<u32> = self.inner.triangles.iter().flatten().copied().collect();
        let array = Array2::from_shape_vec((self.inner.triangles.len(), 3), flat).expect("3 per row");
        PyArray2::from_owned_array(py, array)
    }

    /// Per-triangle material slot, (M,) uint32, or None when the mesh has no
    /// materials of its own.
    #[getter]
    fn face_materials<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<u32>>> {
        (!self.inner.triangle_materials.is_empty()).then(|| PyArray1::from_slice(py, &self.inner.triangle_materials))
    }

    /// Names of the materials of the mesh file (its MTL), possibly empty.
    #[getter]
    fn material_names(&self) -> Vec<String> {
        self.inner.materials.iter().map(|m| m.name.clone()).collect()
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.inner.positions.len()
    }

    /// Number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.triangles.len()
    }

    /// Object-space bounds `((min x, y, z), (max x, y, z))`, or None when empty.
    fn bounds(&self) -> Option<arrays::Bounds> {
        self.inner.bounds().map(|(lo, hi)| (tuple3(lo), tuple3(hi)))
    }

    /// Pickle support: the mesh's arrays, bit for bit (see `_mesh_from_state`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let m = &this.inner;
        let materials: Vec<(String, MaterialState<'py>)> =
            m.materials.iter().map(|n| (n.name.clone(), state::material_state(py, &n.material))).collect();
        let args = (
            this.name.clone(),
            state::vec3_bytes(py, &m.positions),
            state::vec3_bytes(py, &m.normals),
            state::vec3_bytes(py, &m.colors),
            state::f32_bytes(py, m.texcoords.iter().flat_map(|v| v.to_array())),
            state::u32_bytes(py, m.triangles.iter().flatten().copied()),
            state::u32_bytes(py, m.triangle_materials.iter().copied()),
            materials,
        );
        let rebuild = py.import("glint._glint")?.getattr("_mesh_from_state")?;
        Ok((rebuild, args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "glint.Mesh({:?}, {} vertices, {} triangles{})",
            self.name,
            self.inner.positions.len(),
            self.inner.triangles.len(),
            if self.inner.colors.is_empty() { "" } else { ", vertex colours" },
        )
    }
}

/// The unpickling constructor of `Mesh` (the arguments `__reduce__` gives).
#[pyfunction]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn _mesh_from_state(
    name: String,
    positions: &[u8],
    normals: &[u8],
    colors: &[u8],
    texcoords: &[u8],
    triangles: &[u8],
    triangle_materials: &[u8],
    materials: Vec<(String, (Bound<'_, PyBytes>, Option<String>))>,
) -> PyResult<PyMesh> {
    let corners = state::read_u32s(triangles, "mesh triangles")?;
    if corners.len() % 3 != 0 {
        return Err(state::damaged("mesh triangles"));
    }
    let materials = materials
        .into_iter()
        .map(|(name, (values, brdf))| {
            Ok(NamedMaterial::new(name, state::material_from_state(values.as_bytes(), brdf.as_deref())?))
        })
        .collect::<PyResult<_>>()?;
    let texcoords = state::read_f32s(texcoords, "mesh texcoords")?;
    if texcoords.len() % 2 != 0 {
        return Err(state::damaged("mesh texcoords"));
    }
    let mesh = Mesh {
        positions: state::read_vec3s(positions, "mesh positions")?,
        normals: state::read_vec3s(normals, "mesh normals")?,
        colors: state::read_vec3s(colors, "mesh colors")?,
        texcoords: texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect(),
        triangles: corners.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        triangle_materials: state::read_u32s(triangle_materials, "mesh materials")?,
        materials,
    };
    mesh.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    // The file or shape a mesh came from is not pickled: an unpickled mesh
    // is one made in code.
    Ok(PyMesh { inner: Arc::new(mesh), name, source: MeshSource::Code })
}
