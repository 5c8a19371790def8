//! `glint info`: what a scene contains, as text or as one JSON object.
//!
//! Both forms are printed from the same [`serde_json::Value`], built once by
//! [`describe`], so that they can never disagree.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use glam::Vec3;
use glint::material::{Preset, PRESETS};
use glint::{Attenuation, Light, LightColor, Material, Object, Projection, Result, Scene};
use serde_json::{json, Map, Value};

use crate::common::{json_number, json_vec3, load_any, print_stdout, text_number};

/// The arguments of `glint info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Scene file (.toml or .json), or a mesh file (.obj .ply .stl .gltf .glb) as `glint render` frames it [default: the built-in demo scene]
    #[arg(value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
}

/// Run `glint info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    let loaded = load_any(args.scene.as_deref(), &glint::MemoryBudget::machine(), None)?;
    let mut description = describe(&loaded.scene, &loaded.name);
    // A model file's own cameras (the scene's camera is one of them, or the framing one).
    let cameras: Vec<Value> = loaded.cameras.iter().map(|c| camera_json(&c.name, &c.camera, c.aspect_ratio)).collect();
    description["cameras"] = Value::Array(cameras);
    if let Some(summary) = loaded.summary {
        description["chosen"] = summary.into();
    }
    if args.json {
        print_stdout(&format!("{description}\n"))
    } else {
        print_stdout(&to_text(&description))
    }
}

/// The axis-aligned world-space bounds of `object`: its object-space box's
/// eight corners through `world_from_object`. `None` without vertices.
pub fn world_bounds(object: &Object) -> Option<(Vec3, Vec3)> {
    let (lo, hi) = object.mesh.bounds()?;
    let corners = (0..8).map(|i| {
        let pick = |bit: u32, lo: f32, hi: f32| if i & bit == 0 { lo } else { hi };
        object.world_from_object.transform_point3(Vec3::new(
            pick(1, lo.x, hi.x),
            pick(2, lo.y, hi.y),
            pick(4, lo.z, hi.z),
        ))
    });
    Some(
        corners
            .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| (lo.min(p), hi.max(p))),
    )
}

/// A name for material slot `slot` of `object`: the mesh file's (MTL) name
/// when the slot still holds that material; else a preset with exactly these
/// values; else a preset with the same colours and other scalars, as
/// `brass (modified: shininess)`; else `custom`. (Scene files name materials,
/// but an [`Object`] keeps only their values.)
fn material_name(object: &Object, slot: usize, material: &Material) -> String {
    if let Some(named) = object.mesh.materials.get(slot) {
        if named.material == *material {
            return named.name.clone();
        }
    }
    if let Some(preset) = PRESETS.iter().find(|p| p.material == *material) {
        return preset.name.to_string();
    }
    let same_colours = |p: &&Preset| {
        let m = &p.material;
        (m.ambient, m.diffuse, m.specular) == (material.ambient, material.diffuse, material.specular)
    };
    match PRESETS.iter().find(same_colours) {
        Some(preset) => {
            let base = &preset.material;
            let changed: Vec<&str> = [
                ("emission", base.emission != material.emission),
                ("shininess", base.shininess != material.shininess),
                ("opacity", base.opacity != material.opacity),
            ]
            .into_iter()
            .filter_map(|(name, differs)| differs.then_some(name))
            .collect();
            format!("{} (modified: {})", preset.name, changed.join(", "))
        }
        None => "custom".to_string(),
    }
}

fn material_json(name: String, m: &Material) -> Value {
    json!({
        "name": name,
        "emission": json_vec3(m.emission),
        "ambient": json_vec3(m.ambient),
        "diffuse": json_vec3(m.diffuse),
        "specular": json_vec3(m.specular),
        "shininess": json_number(m.shininess),
        "opacity": json_number(m.opacity),
    })
}

fn color_json(fields: &mut Map<String, Value>, color: &LightColor) {
    fields.insert("ambient".into(), json_vec3(color.ambient));
    fields.insert("diffuse".into(), json_vec3(color.diffuse));
    fields.insert("specular".into(), json_vec3(color.specular));
}

fn attenuation_json(a: &Attenuation) -> Value {
    json!({
        "constant": json_number(a.constant),
        "linear": json_number(a.linear),
        "quadratic": json_number(a.quadratic),
    })
}

fn light_json(light: &Light) -> Value {
    let mut fields = Map::new();
    fields.insert("kind".into(), light.kind_name().into());
    match light {
        Light::Ambient { color } => {
            fields.insert("color".into(), json_vec3(*color));
        }
        Light::Directional(d) => {
            fields.insert("direction".into(), json_vec3(d.direction));
            color_json(&mut fields, &d.color);
        }
        Light::Point(p) => {
            fields.insert("position".into(), json_vec3(p.position));
            fields.insert("attenuation".into(), attenuation_json(&p.attenuation));
            color_json(&mut fields, &p.color);
        }
        Light::Spot(s) => {
            fields.insert("position".into(), json_vec3(s.position));
            fields.insert("direction".into(), json_vec3(s.direction));
            fields.insert("cutoff_deg".into(), json_number(s.cutoff_deg));
            fields.insert("exponent".into(), json_number(s.exponent));
            fields.insert("attenuation".into(), attenuation_json(&s.attenuation));
            color_json(&mut fields, &s.color);
        }
        Light::Rect(r) => {
            fields.insert("position".into(), json_vec3(r.position));
            fields.insert("u".into(), json_vec3(r.u));
            fields.insert("v".into(), json_vec3(r.v));
            fields.insert("color".into(), json_vec3(r.color));
            fields.insert("two_sided".into(), r.two_sided.into());
            fields.insert("shadow_samples".into(), r.shadow_samples.into());
        }
        Light::Disk(d) => {
            fields.insert("position".into(), json_vec3(d.position));
            fields.insert("direction".into(), json_vec3(d.direction));
            fields.insert("radius".into(), json_number(d.radius));
            fields.insert("color".into(), json_vec3(d.color));
            fields.insert("two_sided".into(), d.two_sided.into());
            fields.insert("shadow_samples".into(), d.shadow_samples.into());
        }
    }
    if !matches!(light, Light::Ambient { .. }) {
        fields.insert("shadows".into(), light.shadows().into());
    }
    Value::Object(fields)
}

fn object_json(object: &Object) -> Value {
    let bounds = match world_bounds(object) {
        Some((lo, hi)) => json!({ "min": json_vec3(lo), "max": json_vec3(hi) }),
        None => Value::Null,
    };
    let materials: Vec<Value> =
        object.materials.iter().enumerate().map(|(slot, m)| material_json(material_name(object, slot, m), m)).collect();
    json!({
        "name": object.name,
        "vertices": object.mesh.positions.len(),
        "triangles": object.mesh.triangle_count(),
        "world_bounds": bounds,
        "materials": materials,
    })
}

fn projection_json(projection: Projection) -> Value {
    match projection {
        Projection::Perspective { fov_y_deg } => json!({ "kind": "perspective", "fov_y_deg": json_number(fov_y_deg) }),
        Projection::Orthographic { height } => json!({ "kind": "orthographic", "height": json_number(height) }),
    }
}

fn camera_json(name: &str, camera: &glint::Camera, aspect: Option<f32>) -> Value {
    json!({
        "name": name,
        "eye": json_vec3(camera.eye),
        "target": json_vec3(camera.target),
        "up": json_vec3(camera.up),
        "projection": projection_json(camera.projection),
        "near": json_number(camera.near),
        "far": json_number(camera.far),
        "aspect_ratio": aspect.map(json_number),
    })
}

/// Everything `glint info` reports about `scene` (named `name`).
pub fn describe(scene: &Scene, name: &str) -> Value {
    let image = &scene.image;
    let shading = &scene.shading;
    let camera = &scene.camera;
    let projection = match camera.projection {
        Projection::Perspective { fov_y_deg } => json!({ "kind": "perspective", "fov_y_deg": json_number(fov_y_deg) }),
        Projection::Orthographic { height } => json!({ "kind": "orthographic", "height": json_number(height) }),
    };
    json!({
        "scene": name,
        "image": {
            "width": image.width,
            "height": image.height,
            "samples": image.samples,
            "background": json_vec3(image.background),
            "output": image.output.to_string(),
            "transparent": image.transparent,
        },
        "shading": {
            "model": shading.model.to_string(),
            "interpolation": shading.interpolation.to_string(),
            "local_viewer": shading.local_viewer,
            "two_sided": shading.two_sided,
            "cull": shading.cull.to_string(),
        },
        "camera": {
            "eye": json_vec3(camera.eye),
            "target": json_vec3(camera.target),
            "up": json_vec3(camera.up),
            "projection": projection,
            "near": json_number(camera.near),
            "far": json_number(camera.far),
        },
        "objects": scene.objects.iter().map(object_json).collect::<Vec<_>>(),
        "triangles": scene.triangle_count(),
        "lights": scene.lights.iter().map(light_json).collect::<Vec<_>>(),
        // The instruction set renders run on here (`GLINT_CPU`).
        "cpu": glint::Cpu::active().name(),
        // The resolved scene in the scene-file format (what `glint render`
        // reads); null for a scene that has no such form.
        "scene_file": glint::scene::to_document(scene).ok().and_then(|d| serde_json::to_value(d).ok()),
    })
}

/// A JSON value on one line the way a person reads it: numbers as they are,
/// arrays of numbers as `(x, y, z)`, strings unquoted, objects as
/// `key value, key value`.
fn inline(value: &Value) -> String {
    match value {
        Value::Null => "-".to_string(),
        Value::Bool(b) => if *b { "yes" } else { "no" }.to_string(),
        // Integers as they are; floats were f32 and print in their shortest form.
        Value::Number(n) if n.is_f64() => n.as_f64().map(|f| text_number(f as f32)).unwrap_or_else(|| n.to_string()),
        Value::Number(n) => n.to_string(),
        Value::String(s) => s.clone(),
        Value::Array(items) => format!("({})", items.iter().map(inline).collect::<Vec<_>>().join(", ")),
        Value::Object(fields) => {
            fields.iter().map(|(k, v)| format!("{k} {}", inline(v))).collect::<Vec<_>>().join(", ")
        }
    }
}

/// `key value, ...` for the listed keys of `value` that are present; nested
/// objects in parentheses.
fn fields(value: &Value, keys: &[&str]) -> String {
    let nested = |v: &Value| match v {
        Value::Object(_) => format!("({})", inline(v)),
        _ => inline(v),
    };
    keys.iter().filter_map(|&k| value.get(k).map(|v| format!("{k} {}", nested(v)))).collect::<Vec<_>>().join(", ")
}

/// The text form of a [`describe`] value.
fn to_text(d: &Value) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(out, "scene     {}", inline(&d["scene"]));
    let _ = writeln!(out, "cpu       {}", glint::Cpu::active().describe());
    let _ = writeln!(
        out,
        "image     {}",
        fields(&d["image"], &["width", "height", "samples", "background", "output", "transparent"])
    );
    let _ = writeln!(
        out,
        "shading   {}",
        fields(&d["shading"], &["model", "interpolation", "local_viewer", "two_sided", "cull"])
    );
    let _ = writeln!(out, "camera    {}", fields(&d["camera"], &["eye", "target", "up", "near", "far"]));
    let projection = &d["camera"]["projection"];
    let _ = writeln!(
        out,
        "          projection {}, {}",
        inline(&projection["kind"]),
        fields(projection, &["fov_y_deg", "height"])
    );
    let objects = d["objects"].as_array().map(Vec::as_slice).unwrap_or_default();
    let _ = writeln!(out, "objects   {} ({} triangles in all)", objects.len(), inline(&d["triangles"]));
    for (index, object) in objects.iter().enumerate() {
        let bounds = match &object["world_bounds"] {
            Value::Null => "no vertices".to_string(),
            b => format!("world bounds {} .. {}", inline(&b["min"]), inline(&b["max"])),
        };
        let _ = writeln!(
            out,
            "  [{index}] {}: {} vertices, {} triangles, {bounds}",
            inline(&object["name"]),
            inline(&object["vertices"]),
            inline(&object["triangles"])
        );
        let materials = object["materials"].as_array().map(Vec::as_slice).unwrap_or_default();
        for (slot, m) in materials.iter().enumerate() {
            let _ = writeln!(
                out,
                "      material {slot} {}: {}",
                inline(&m["name"]),
                fields(m, &["ambient", "diffuse", "specular", "shininess", "emission", "opacity"])
            );
        }
    }
    let lights = d["lights"].as_array().map(Vec::as_slice).unwrap_or_default();
    let _ = writeln!(out, "lights    {}", lights.len());
    for (index, light) in lights.iter().enumerate() {
        let details = fields(
            light,
            &[
                "color",
                "position",
                "direction",
                "cutoff_deg",
                "exponent",
                "attenuation",
                "ambient",
                "diffuse",
                "specular",
            ],
        );
        let _ = writeln!(out, "  [{index}] {}: {details}", inline(&light["kind"]));
    }
    out
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Mat4;
    use glint::mesh::NamedMaterial;
    use glint::{Mesh, PointLight};

    use super::*;

    fn unit_cube_corners() -> Mesh {
        Mesh {
            positions: vec![Vec3::ZERO, Vec3::ONE, Vec3::new(0.5, 0.2, 0.9)],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            materials: vec![NamedMaterial::new("shiny", Material::default())],
            ..Mesh::default()
        }
    }

    #[test]
    fn world_bounds_transform_all_eight_corners() {
        // Rotating the unit box 90 degrees about z maps x to y and y to -x:
        // [0,1]^3 becomes [-1,0] x [0,1] x [0,1]; then shift by (10, 0, 0)
        // and scale by 2 first: [-2,0] x [0,2] x [0,2] + (10, 0, 0).
        let world_from_object = Mat4::from_translation(Vec3::new(10.0, 0.0, 0.0))
            * Mat4::from_rotation_z(std::f32::consts::FRAC_PI_2)
            * Mat4::from_scale(Vec3::splat(2.0));
        let object = Object::new("box", Arc::new(unit_cube_corners()), Material::default(), world_from_object);
        let (lo, hi) = world_bounds(&object).unwrap();
        assert!(lo.abs_diff_eq(Vec3::new(8.0, 0.0, 0.0), 1e-5), "{lo}");
        assert!(hi.abs_diff_eq(Vec3::new(10.0, 2.0, 2.0), 1e-5), "{hi}");
        let empty = Object::new("none", Arc::new(Mesh::default()), Material::default(), Mat4::IDENTITY);
        assert!(world_bounds(&empty).is_none());
    }

    #[test]
    fn materials_are_named_by_mtl_then_preset() {
        let brass = Material::preset("brass").unwrap();
        let mut object = Object::new("o", Arc::new(unit_cube_corners()), Material::default(), Mat4::IDENTITY);
        assert_eq!(material_name(&object, 0, &object.materials[0].clone()), "shiny");
        object.materials = vec![brass, brass];
        assert_eq!(material_name(&object, 0, &brass), "brass");
        assert_eq!(material_name(&object, 1, &brass), "brass");
        let polished = Material { shininess: 40.0, opacity: 0.5, ..brass };
        assert_eq!(material_name(&object, 1, &polished), "brass (modified: shininess, opacity)");
        let odd = Material { diffuse: Vec3::splat(0.3), ..brass };
        assert_eq!(material_name(&object, 1, &odd), "custom");
    }

    #[test]
    fn description_has_every_part_in_json_and_text() {
        let mut scene = Scene::default();
        let mut object =
            Object::new("tri", Arc::new(unit_cube_corners()), Material::preset("brass").unwrap(), Mat4::IDENTITY);
        object.materials.push(Material::preset("jade").unwrap());
        scene.objects.push(object);
        scene.lights.push(Light::Ambient { color: Vec3::splat(0.2) });
        scene.lights.push(Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(1.0, 2.0, 3.0),
            attenuation: Attenuation { constant: 1.0, linear: 0.5, quadratic: 0.25 },
            color: LightColor::default(),
            range: None,
        }));
        let d = describe(&scene, "test.toml");
        assert_eq!(d["image"]["width"], 800);
        assert_eq!(d["camera"]["projection"]["fov_y_deg"], 45.0);
        assert_eq!(d["triangles"], 1);
        assert_eq!(d["objects"][0]["vertices"], 3);
        assert_eq!(d["objects"][0]["materials"][1]["name"], "jade");
        assert_eq!(d["objects"][0]["world_bounds"]["max"], json!([1.0, 1.0, 1.0]));
        assert_eq!(d["lights"][1]["attenuation"]["linear"], 0.5);
        assert_eq!(d["lights"][0]["color"], json!([0.2, 0.2, 0.2]));

        let text = to_text(&d);
        assert!(text.contains("material 0 brass: ambient (0.329412, 0.223529, 0.027451)"), "{text}");
        assert!(text.contains("[0] tri: 3 vertices, 1 triangles, world bounds (0, 0, 0) .. (1, 1, 1)"), "{text}");
        assert!(
            text.contains("[1] point: position (1, 2, 3), attenuation (constant 1, linear 0.5, quadratic 0.25)"),
            "{text}"
        );
        assert!(text.contains("[0] ambient: color (0.2, 0.2, 0.2)"), "{text}");
        assert!(text.contains("objects   1 (1 triangles in all)"), "{text}");
    }
}
