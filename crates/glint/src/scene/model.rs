//! A scene from a bare mesh file (`glint render model.glb`, Python's
//! `glint.load`): the one rule that frames a model, lights it and chooses
//! its materials when no scene file says how.
//!
//! - Geometry: the file through [`crate::mesh::load`] (glTF: its default
//!   scene flattened, node transforms applied) as one object at the identity.
//! - Materials: the file's own (MTL, glTF); else [`neutral_material`].
//! - Camera: the file's first camera (glTF) unless a view is asked for; else
//!   framed: the bounding sphere (centre and radius of the bounds' box)
//!   fills the height of a 40-degree view from [`DEFAULT_VIEW`] (azimuth
//!   from +z towards +x, elevation above the xz plane, degrees, +y up).
//! - Lights: the file's own (glTF `KHR_lights_punctual`); else
//!   [`three_light_rig`] about the view direction.
//! - Shading: glTF files are linear (their colours and lights): sRGB output;
//!   back-face culling (double-sided glTF materials carry both faces). Other
//!   formats say nothing of their orientation: no culling, two-sided lighting,
//!   linear output as OpenGL.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::{Cull, Object, OutputEncoding, Scene};
use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::light::{DirectionalLight, Light, LightColor};
use crate::material::Material;
use crate::mesh::gltf::GltfCamera;
use crate::mesh::{self, MESH_FILE_EXTENSIONS};

/// The view of a framed model: azimuth 30, elevation 20 degrees.
pub const DEFAULT_VIEW: (f32, f32) = (30.0, 20.0);

/// The framing camera's vertical field of view, in degrees.
pub const FRAMING_FOV_Y_DEG: f32 = 40.0;

/// A scene built from a model file, with what was chosen and why.
#[derive(Debug, Clone)]
pub struct ModelScene {
    /// The scene to render.
    pub scene: Scene,
    /// The file's cameras (glTF), whichever the scene uses.
    pub cameras: Vec<GltfCamera>,
    /// One line: what the scene's camera, lights and materials are and
    /// where each came from.
    pub summary: String,
    /// Whether the scene's lights are the file's own (else the rig).
    pub file_lights: bool,
}

/// Whether `path` names a mesh file (by extension, in any case) rather than
/// a scene file.
pub fn is_model_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_FILE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// The material of models whose file has none: a light grey plastic.
pub fn neutral_material() -> Material {
    Material {
        ambient: Vec3::splat(0.6),
        diffuse: Vec3::splat(0.6),
        specular: Vec3::splat(0.2),
        shininess: 32.0,
        ..Material::default()
    }
}

/// The lights of models whose file has none, about the view direction
/// `forward` (eye to target, unit) with `up`: a key light from above left of
/// the camera (0.8), a fill from its right (0.3), a rim light from behind
/// above (0.4), and an ambient 0.1. Directional: the model's size does not
/// matter.
pub fn three_light_rig(forward: Vec3, up: Vec3) -> Vec<Light> {
    let right = forward.cross(up).normalize();
    let up = right.cross(forward);
    let light = |travel: Vec3, intensity: f32| {
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: travel.normalize(),
            color: LightColor {
                ambient: Vec3::ZERO,
                diffuse: Vec3::splat(intensity),
                specular: Vec3::splat(intensity),
            },
        })
    };
    vec![
        Light::Ambient { color: Vec3::splat(0.1) },
        light(forward + right - up, 0.8),
        light(forward - right * 1.5 - up * 0.2, 0.3),
        light(-forward - up * 1.5, 0.4),
    ]
}

/// The bounding sphere of bounds `(lo, hi)`: the box's centre and half its
/// diagonal (at least 1e-6). The one rule for a model's centre and size:
/// [`framing_camera`] frames it, `dataset` normalises by it.
pub fn bounding_sphere(lo: Vec3, hi: Vec3) -> (Vec3, f32) {
    ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1e-6))
}

/// The direction from the target to the eye of a view (azimuth, elevation
/// in radians): `(cos el sin az, sin el, cos el cos az)`.
pub fn view_direction(az: f32, el: f32) -> Vec3 {
    Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos())
}

/// The camera looking at the sphere (`centre`, `radius`) from `view`
/// (azimuth, elevation in degrees) at `distance` from its centre (greater
/// than `radius`) with a vertical field of view `fov_y_deg`: +y up (-z / +z
/// when looking straight down / up), near half way to the sphere, far two
/// radii behind it.
pub fn orbit_camera(centre: Vec3, radius: f32, view: (f32, f32), fov_y_deg: f32, distance: f32) -> Camera {
    let (az, el) = (view.0.to_radians(), view.1.to_radians());
    let back = view_direction(az, el);
    // Straight up or down, +y is parallel to the view: take -z / +z as up.
    let up = if el.cos().abs() < 1e-4 { Vec3::new(-az.sin(), 0.0, -az.cos()) * el.sin().signum() } else { Vec3::Y };
    Camera {
        eye: centre + back * distance,
        target: centre,
        up,
        projection: Projection::Perspective { fov_y_deg },
        near: (distance - radius) * 0.5,
        far: distance + radius * 2.0,
    }
}

/// The distance at which a sphere of `radius` just fills a vertical field
/// of view of `fov_y_deg`: `radius / sin(fov_y / 2)`.
pub fn framing_distance(radius: f32, fov_y_deg: f32) -> f32 {
    radius / (fov_y_deg.to_radians() * 0.5).sin()
}

/// The framing camera of bounds `(lo, hi)` seen from `view` (azimuth,
/// elevation in degrees): the bounding sphere just fills the view's height
/// (and its width, for images wider than high).
pub fn framing_camera(lo: Vec3, hi: Vec3, view: (f32, f32)) -> Camera {
    let (centre, radius) = bounding_sphere(lo, hi);
    orbit_camera(centre, radius, view, FRAMING_FOV_Y_DEG, framing_distance(radius, FRAMING_FOV_Y_DEG))
}

/// The rule for a view: finite azimuth, elevation in [-90, 90]; the field
/// is `view`.
pub fn validate_view(view: (f32, f32)) -> Result<()> {
    if !(view.0.is_finite() && view.1.is_finite() && (-90.0..=90.0).contains(&view.1)) {
        return Err(Error::field(
            "view",
            format!("azimuth must be finite and elevation in [-90, 90], got {},{}", view.0, view.1),
        ));
    }
    Ok(())
}

/// The scene of model file `path` (see the module doc). `view` frames the
/// model from that direction even when the file has a camera. Warnings of
/// the reader go to `warn`, as [`mesh::load_reporting`] gives them.
pub fn load_model(path: &Path, view: Option<(f32, f32)>, warn: &mut dyn FnMut(String)) -> Result<ModelScene> {
    if let Some(v) = view {
        validate_view(v)?;
    }
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let is_gltf = matches!(extension.as_deref(), Some("gltf" | "glb"));
    let (mesh, lights, cameras) = if is_gltf {
        let mut warnings = Vec::new();
        let file = mesh::gltf::load_scene(path, &mut |w| warnings.push(w))?;
        file.mesh.validate().map_err(|err| err.in_file(path))?;
        for w in warnings {
            warn(format!("{}: {w}", path.display()));
        }
        (file.mesh, file.lights, file.cameras)
    } else {
        (mesh::load_reporting(path, warn)?, Vec::new(), Vec::new())
    };
    let Some((lo, hi)) = mesh.bounds() else {
        return Err(Error::Field {
            path: Some(path.to_path_buf()),
            field: "mesh".into(),
            message: "has no vertices to frame".into(),
        });
    };
    let mut scene = Scene::default();
    let mut said = Vec::new();
    said.push(format!("{} triangles", mesh.triangle_count()));

    let (camera, aspect) = match (view, cameras.first()) {
        (None, Some(c)) => {
            said.push(format!("the file's camera '{}'", c.name));
            (c.camera, c.aspect_ratio)
        }
        _ => {
            let v = view.unwrap_or(DEFAULT_VIEW);
            said.push(format!("framed from azimuth {}, elevation {}", v.0, v.1));
            (framing_camera(lo, hi, v), None)
        }
    };
    scene.camera = camera;
    if let Some(a) = aspect.filter(|a| a.is_finite() && *a > 0.0) {
        scene.image.width = ((scene.image.height as f32 * a).round() as u32).clamp(1, super::MAX_IMAGE_SIZE);
    }

    let file_lights = !lights.is_empty();
    if lights.is_empty() {
        said.push("a three-light rig".into());
        scene.lights = three_light_rig((camera.target - camera.eye).normalize(), camera.up);
    } else {
        said.push(format!("the file's {} light(s)", lights.len()));
        scene.lights = lights;
    }

    let materials: Vec<Material> = if mesh.materials.is_empty() {
        said.push("a neutral material".into());
        vec![neutral_material()]
    } else {
        said.push(format!("the file's {} material(s)", mesh.materials.len()));
        // Their texture maps read as a scene file's mesh reads them.
        mesh.materials.iter().map(|m| scene.textures.resolve(m)).collect::<Result<Vec<_>>>()?
    };
    if is_gltf {
        scene.image.output = OutputEncoding::Srgb;
        said.push("sRGB output".into());
    } else {
        scene.shading.cull = Cull::None;
        scene.shading.two_sided = true;
        said.push("both sides drawn".into());
    }
    let name = path.display().to_string();
    let mut object = Object::new(name.clone(), Arc::new(mesh), materials[0], Mat4::IDENTITY);
    object.materials = materials;
    object.source = super::MeshSource::File(std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()));
    scene.objects.push(object);
    let summary = format!("{name}: {}", said.join(", "));
    Ok(ModelScene { scene, cameras, summary, file_lights })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_framing_sphere_fills_the_height() {
        // A unit cube at the origin: radius sqrt(3)/2; from azimuth 0,
        // elevation 0 the eye is on +z at r / sin(20 deg).
        let c = framing_camera(Vec3::splat(-0.5), Vec3::splat(0.5), (0.0, 0.0));
        let r = 3f32.sqrt() / 2.0;
        let d = r / 20f32.to_radians().sin();
        assert!((c.eye - Vec3::new(0.0, 0.0, d)).length() < 1e-5);
        assert_eq!(c.target, Vec3::ZERO);
        // The sphere's tangent from the eye makes exactly half the field of view.
        let half = (r / c.eye.length()).asin().to_degrees();
        assert!((half - 20.0).abs() < 1e-3);
        assert!(c.near < d - r && c.far > d + r);
        // Azimuth 90 looks from +x; elevation 90 from straight above, still valid.
        let side = framing_camera(Vec3::splat(-0.5), Vec3::splat(0.5), (90.0, 0.0));
        assert!((side.eye.normalize() - Vec3::X).length() < 1e-5);
        framing_camera(Vec3::splat(-0.5), Vec3::splat(0.5), (0.0, 90.0)).validate().unwrap();
        framing_camera(Vec3::splat(-0.5), Vec3::splat(0.5), (45.0, -90.0)).validate().unwrap();
    }

    #[test]
    fn views_out_of_range_are_refused() {
        assert_eq!(
            validate_view((0.0, 91.0)).unwrap_err().to_string(),
            "view: azimuth must be finite and elevation in [-90, 90], got 0,91"
        );
        validate_view((-400.0, -90.0)).unwrap();
    }
}
