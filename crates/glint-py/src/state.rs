//! Pickling: the pieces of state that `Mesh`, `Scene` and `Frame` pickle as.
//!
//! Design rule: a pickle holds the core values themselves, bit for bit, so an
//! unpickled scene renders the same bytes. Floats travel as little-endian
//! `f32` bytes (never through decimal text or the Python constructors, which
//! would normalize or round again); names travel as the strings the Python
//! API takes. Unpickling checks what it rebuilds as the constructors do
//! (shapes, names, `Mesh::validate`, the material checks), so a damaged
//! pickle is a `ValueError`, never a panic.

use glam::Vec3;
use glint::{Brdf, BrdfParams, Distribution, Fresnel, Geometry, Material, WardForm};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::material;
use crate::scene::MODELS;

/// `f32` values as little-endian bytes.
pub fn f32_bytes<'py>(py: Python<'py>, values: impl IntoIterator<Item = f32>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.into_iter().flat_map(f32::to_le_bytes).collect();
    PyBytes::new(py, &bytes)
}

/// `u32` values as little-endian bytes.
pub fn u32_bytes<'py>(py: Python<'py>, values: impl IntoIterator<Item = u32>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.into_iter().flat_map(u32::to_le_bytes).collect();
    PyBytes::new(py, &bytes)
}

/// `Vec3`s as little-endian `f32` bytes.
pub fn vec3_bytes<'py>(py: Python<'py>, values: &[Vec3]) -> Bound<'py, PyBytes> {
    f32_bytes(py, values.iter().flat_map(|v| v.to_array()))
}

/// The error of a state that is not one glint wrote.
pub fn damaged(what: &str) -> PyErr {
    PyValueError::new_err(format!("not a glint pickle: bad {what}"))
}

fn words<'a>(bytes: &'a [u8], what: &str) -> PyResult<impl Iterator<Item = [u8; 4]> + 'a> {
    if bytes.len() % 4 != 0 {
        return Err(damaged(what));
    }
    Ok(bytes.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]))
}

/// Little-endian `f32` bytes back as values.
pub fn read_f32s(bytes: &[u8], what: &str) -> PyResult<Vec<f32>> {
    Ok(words(bytes, what)?.map(f32::from_le_bytes).collect())
}

/// Little-endian `u32` bytes back as values.
pub fn read_u32s(bytes: &[u8], what: &str) -> PyResult<Vec<u32>> {
    Ok(words(bytes, what)?.map(u32::from_le_bytes).collect())
}

/// Little-endian `f32` bytes back as `Vec3`s.
pub fn read_vec3s(bytes: &[u8], what: &str) -> PyResult<Vec<Vec3>> {
    let values = read_f32s(bytes, what)?;
    if values.len() % 3 != 0 {
        return Err(damaged(what));
    }
    Ok(values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
}

/// Exactly `N` little-endian `f32` values.
pub fn read_array<const N: usize>(bytes: &[u8], what: &str) -> PyResult<[f32; N]> {
    read_f32s(bytes, what)?.try_into().map_err(|_| damaged(what))
}

/// A material's state: its 47 numbers (the 14 of OpenGL's coefficients,
/// then the models' parameters, enums as their index, then the
/// metallic-roughness factors: a flag, base colour, metallic, roughness)
/// and its model's name (None: the scene's).
pub type MaterialState<'py> = (Bound<'py, PyBytes>, Option<&'static str>);

/// How many numbers a material's state holds.
const MATERIAL_NUMBERS: usize = 47;

/// The state of a material.
pub fn material_state<'py>(py: Python<'py>, m: &Material) -> MaterialState<'py> {
    // Python materials carry no texture maps (`maps` is always empty here).
    let Material { emission, ambient, diffuse, specular, shininess, opacity, brdf, params: q, maps: _ } = *m;
    let mut values = Vec::with_capacity(MATERIAL_NUMBERS);
    for v in [emission, ambient, diffuse, specular] {
        values.extend(v.to_array());
    }
    values.extend([shininess, opacity]);
    values.extend(q.alpha);
    values.push(q.sigma);
    values.extend(q.cool.to_array().into_iter().chain(q.warm.to_array()));
    values.extend([q.gooch_alpha, q.gooch_beta]);
    values.extend(q.toon_thresholds);
    values.extend([f32::from(q.toon_count), q.rim]);
    let (tag, ior, extinction) = match q.fresnel {
        Fresnel::Schlick => (0.0, Vec3::ZERO, Vec3::ZERO),
        Fresnel::Exact { ior, extinction } => (1.0, ior, extinction),
    };
    values.push(tag);
    values.extend(ior.to_array().into_iter().chain(extinction.to_array()));
    values.extend([q.distribution as u8, q.geometry as u8, q.ward as u8].map(f32::from));
    match q.metal_rough {
        None => values.extend([0.0; 6]),
        Some(f) => values.extend([1.0, f.base_color.x, f.base_color.y, f.base_color.z, f.metallic, f.roughness]),
    }
    debug_assert_eq!(values.len(), MATERIAL_NUMBERS);
    let brdf = brdf.map(|b| MODELS.iter().find(|(_, v)| *v == b).map_or("?", |(n, _)| *n));
    (f32_bytes(py, values), brdf)
}

/// The value of an enum from its index in the state.
fn variant<T: Copy>(x: f32, all: &[T]) -> PyResult<T> {
    all.get(x as usize).copied().filter(|_| x.fract() == 0.0 && x >= 0.0).ok_or_else(|| damaged("material"))
}

/// A material back from its state, checked.
pub fn material_from_state(values: &[u8], brdf: Option<&str>) -> PyResult<Material> {
    let v: [f32; MATERIAL_NUMBERS] = read_array(values, "material")?;
    let vec3 = |i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]);
    let brdf: Option<Brdf> = brdf.map(crate::scene::model).transpose()?;
    let count = v[29];
    if !(count.fract() == 0.0 && (0.0..=255.0).contains(&count)) {
        return Err(damaged("material"));
    }
    let params = BrdfParams {
        alpha: [v[14], v[15]],
        sigma: v[16],
        cool: vec3(17),
        warm: vec3(20),
        gooch_alpha: v[23],
        gooch_beta: v[24],
        toon_thresholds: [v[25], v[26], v[27], v[28]],
        toon_count: count as u8,
        rim: v[30],
        fresnel: match v[31] {
            0.0 => Fresnel::Schlick,
            1.0 => Fresnel::Exact { ior: vec3(32), extinction: vec3(35) },
            _ => return Err(damaged("material")),
        },
        distribution: variant(v[38], &[Distribution::Ggx, Distribution::Beckmann])?,
        geometry: variant(v[39], &[Geometry::Smith, Geometry::VCavity])?,
        ward: variant(v[40], &[WardForm::Gmd2010, WardForm::Ward1992])?,
        metal_rough: match v[41] {
            0.0 => None,
            1.0 => Some(glint::material::MetalRough { base_color: vec3(42), metallic: v[45], roughness: v[46] }),
            _ => return Err(damaged("material")),
        },
    };
    let m = Material {
        emission: vec3(0),
        ambient: vec3(3),
        diffuse: vec3(6),
        specular: vec3(9),
        shininess: v[12],
        opacity: v[13],
        brdf,
        params,
        maps: glint::texture::MaterialMaps::NONE,
    };
    material::check(&m)?;
    Ok(m)
}
