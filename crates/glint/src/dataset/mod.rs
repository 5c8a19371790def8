//! Datasets: many objects, many views each, every pass written as files,
//! with the camera files ML tools read (docs/dataset.md).
//!
//! The unit of work is [`render_object`]: a pure function of the object
//! and the [`DatasetConfig`] (plus where to write): it reads the mesh,
//! normalises it to the unit sphere, renders every view that is not yet
//! complete and writes the camera files and the object's `done.json`. A
//! process pool or a Dask front end maps it over the objects; [`run`] is the
//! local loop (one object at a time, each render on every core).
//!
//! The object's scene is [`crate::scene::load_model`]'s (its materials, or
//! the neutral one; sRGB and culling for glTF, both sides for other
//! formats) with three changes: the object is placed by its
//! [`Normalization`] (the bounding sphere of [`bounding_sphere`], the rule
//! `glint render MODEL` frames by, moved to the origin and scaled to radius
//! 1), the lights are [`three_light_rig`] about the default view
//! (30, 20 degrees), fixed in the world for every view so that views agree,
//! and the background is transparent (alpha is coverage).
//!
//! Resuming: every file goes through [`crate::output`]'s atomic writer, so
//! a file that exists is complete. A view whose files all exist is not
//! rendered again; an object whose `done.json` matches the config is not
//! even read. [`prepare_output`] refuses an OUT written with another config.

pub mod cameras;
pub mod lights;
pub mod options;
pub mod source;
pub mod views;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Instant;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use serde_json::json;

pub use cameras::{Intrinsics, Normalization, ViewFiles};
pub use lights::{DrawnLight, LightSetup, LightSpec};
pub use options::DatasetOptions;
pub use source::SourceObject;
pub use views::{Pattern, SplitMix64, ViewPoint, ViewSpec};

use crate::budget::MemoryBudget;
use crate::camera::{Camera, CameraMatrices};
use crate::error::{Error, Result};
use crate::frame::{Aov, AovSet, Frame};
use crate::material::Material;
use crate::output::{
    is_temporary_name, write_aov_with, write_color16_with, write_color_with, write_depth16_with, write_file_atomically,
    write_floats, PngCompression,
};
use crate::pipeline::{PreparedScene, RenderOptions};
use crate::scene::model::{bounding_sphere, framing_camera, load_model, three_light_rig, DEFAULT_VIEW};
use crate::scene::ImageSettings;

/// A per-view output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Pass {
    /// Colour: `images/NNNN.png`, RGBA 8-bit, alpha the coverage.
    Rgb,
    /// Planar depth (-z_eye, world units = object radii; +inf where empty):
    /// `depth/NNNN.exr`, one float32 channel `Z`.
    Depth,
    /// World-space unit normals: `normals/NNNN.exr`, float32 `R G B`
    /// (zero where empty).
    Normal,
    /// Coverage: `masks/NNNN.png`, 8-bit grey (255 covered, 0 empty).
    Mask,
    /// Ray distance: the distance from the eye to the surface along each
    /// pixel centre's ray (planar depth times the ray's length per unit of
    /// depth, `sqrt(1 + ((u - cx) / f)^2 + ((v - cy) / f)^2)`; +inf where
    /// empty): `distance/NNNN.exr`, one float32 channel `Z`.
    Distance,
    /// Camera-space unit normals, OpenCV's axes (+x right, +y down, +z
    /// forward; `n_cam = R n_world` with `cameras_opencv.json`'s R):
    /// `camera_normals/NNNN.exr`, float32 `R G B` (zero where empty).
    #[serde(rename = "camera_normal")]
    CameraNormal,
    /// Planar depth as 16-bit grey PNG: `depth16/NNNN.png`, each value the
    /// depth divided by `depth_scale` (object radii per step), rounded to
    /// nearest; 0 where empty (BOP's convention). The config is refused when
    /// its farthest view could see a depth past 65535 steps.
    Depth16,
    /// Instance ids as 16-bit grey PNG: `instances/NNNN.png`, 1 on the
    /// object and 0 where empty (one object a scene: BOP's `obj_id` 1),
    /// from each pixel's nearest sample as depth and normals are.
    Instance,
}

impl Pass {
    /// Every pass, in the order files are listed.
    pub const ALL: [Pass; 8] = [
        Pass::Rgb,
        Pass::Depth,
        Pass::Normal,
        Pass::Mask,
        Pass::Distance,
        Pass::CameraNormal,
        Pass::Depth16,
        Pass::Instance,
    ];

    /// The passes a run writes unless told.
    pub const DEFAULT: [Pass; 4] = [Pass::Rgb, Pass::Depth, Pass::Normal, Pass::Mask];

    /// The pass's name in flags and config files.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Rgb => "rgb",
            Pass::Depth => "depth",
            Pass::Normal => "normal",
            Pass::Mask => "mask",
            Pass::Distance => "distance",
            Pass::CameraNormal => "camera_normal",
            Pass::Depth16 => "depth16",
            Pass::Instance => "instance",
        }
    }

    /// The pass's file of view `index`, relative to the object's folder.
    pub fn file(self, index: usize) -> String {
        match self {
            Pass::Rgb => format!("images/{index:04}.png"),
            Pass::Depth => format!("depth/{index:04}.exr"),
            Pass::Normal => format!("normals/{index:04}.exr"),
            Pass::Mask => format!("masks/{index:04}.png"),
            Pass::Distance => format!("distance/{index:04}.exr"),
            Pass::CameraNormal => format!("camera_normals/{index:04}.exr"),
            Pass::Depth16 => format!("depth16/{index:04}.png"),
            Pass::Instance => format!("instances/{index:04}.png"),
        }
    }
}

/// A camera file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum CameraFormat {
    /// NeRF / instant-ngp / nerfstudio `transforms.json`.
    Nerf,
    /// OpenCV K, R, t: `cameras_opencv.json`.
    Opencv,
    /// COLMAP text: `sparse/0/cameras.txt`, `images.txt`, `points3D.txt`.
    Colmap,
    /// BOP: `scene_camera.json` and `scene_gt.json` (millimetres, the mesh
    /// file's frame; [`cameras::bop_json`]).
    Bop,
}

impl CameraFormat {
    /// Every format.
    pub const ALL: [CameraFormat; 4] =
        [CameraFormat::Nerf, CameraFormat::Opencv, CameraFormat::Colmap, CameraFormat::Bop];

    /// The formats a run writes unless told (BOP only when asked: its
    /// millimetres are the mesh file's units, which only the user knows).
    pub const DEFAULT: [CameraFormat; 3] = [CameraFormat::Nerf, CameraFormat::Opencv, CameraFormat::Colmap];
}

/// Everything a dataset run is given; the TOML of `--config` and of
/// `OUT/config.toml`. Every key is optional in a file ([`Default`] fills
/// it); [`DatasetConfig::resolved`] makes `views` explicit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DatasetConfig {
    /// Views per object [24; orbit: azimuths x elevations].
    pub views: Option<u32>,
    /// The layout of view directions [fibonacci].
    pub pattern: Pattern,
    /// Orbit: azimuths per ring [8].
    pub azimuths: u32,
    /// Orbit: ring elevations in degrees [0, 30].
    pub elevations: Vec<f32>,
    /// Camera distance range from the centre in object radii [none: the
    /// unit sphere fills the view's height].
    pub radius: Option<[f32; 2]>,
    /// Vertical field of view range in degrees [40, 40].
    pub fov: [f32; 2],
    /// Seed of the random views [0].
    pub seed: u32,
    /// Image width in pixels [512].
    pub width: u32,
    /// Image height in pixels [512].
    pub height: u32,
    /// Supersamples per axis: 1, 2 or 4 [2].
    pub samples: u32,
    /// The per-view files [rgb, depth, normal, mask; also distance,
    /// camera_normal, depth16].
    pub passes: Vec<Pass>,
    /// Bits per channel of the colour PNG: 8 or 16 [8].
    #[serde(skip_serializing_if = "is_eight")]
    pub bit_depth: u32,
    /// Object radii per step of the `depth16` pass [0.0001: depths up to
    /// 6.5535 radii].
    #[serde(skip_serializing_if = "is_default_depth_scale")]
    pub depth_scale: f32,
    /// The camera files [nerf, opencv, colmap; also bop].
    pub cameras: Vec<CameraFormat>,
    /// How hard the PNG passes are compressed [fast; balanced, best: zlib's
    /// default and best levels]. The same pixels at every level.
    #[serde(skip_serializing_if = "is_fast")]
    pub png_compression: PngCompression,
    /// How each view is lit [rig; random: drawn per view from the ranges
    /// below, see [`lights`]].
    #[serde(skip_serializing_if = "is_rig")]
    pub lights: LightSetup,
    /// Random lights: lights per view, `[min, max]` in 1..=8 [1, 3].
    #[serde(skip_serializing_if = "is_default_light_count")]
    pub light_count: [u32; 2],
    /// Random lights: intensity range [0.4, 1.0].
    #[serde(skip_serializing_if = "is_default_light_intensity")]
    pub light_intensity: [f32; 2],
    /// Random lights: the most degrees between a light and the eye, seen
    /// from the object [90: the eye's hemisphere].
    #[serde(skip_serializing_if = "is_default_light_spread")]
    pub light_spread: f32,
    /// Random lights: colour variation in [0, 1] [0: white].
    #[serde(skip_serializing_if = "is_default_light_tint")]
    pub light_tint: f32,
    /// Material presets (`glint materials`) [none: the file's materials];
    /// one: every object's; several: each object's drawn from them
    /// ([`DatasetConfig::material_of`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub materials: Vec<String>,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        DatasetConfig {
            views: None,
            pattern: Pattern::Fibonacci,
            azimuths: 8,
            elevations: vec![0.0, 30.0],
            radius: None,
            fov: [crate::scene::model::FRAMING_FOV_Y_DEG; 2],
            seed: 0,
            width: 512,
            height: 512,
            samples: 2,
            passes: Pass::DEFAULT.to_vec(),
            bit_depth: 8,
            depth_scale: DEFAULT_DEPTH_SCALE,
            cameras: CameraFormat::DEFAULT.to_vec(),
            png_compression: PngCompression::Fast,
            lights: LightSetup::Rig,
            light_count: DEFAULT_LIGHT_COUNT,
            light_intensity: DEFAULT_LIGHT_INTENSITY,
            light_spread: DEFAULT_LIGHT_SPREAD,
            light_tint: 0.0,
            materials: Vec::new(),
        }
    }
}

/// The salt of an object's material draw (the bytes of "material"), apart
/// from its views' light draws (salts 0, 1, ...).
pub const MATERIAL_SALT: u64 = 0x6d61_7465_7269_616c;

/// Default views per object.
pub const DEFAULT_VIEWS: u32 = 24;

/// The default `bit_depth`, left out of the config file (so that a folder
/// written before there was a choice resumes).
fn is_eight(bits: &u32) -> bool {
    *bits == 8
}

/// The default `png_compression`, left out of the config file as
/// `bit_depth` is.
fn is_fast(level: &PngCompression) -> bool {
    *level == PngCompression::Fast
}

/// The default `lights` and its ranges, left out of the config file as
/// `bit_depth` is.
fn is_rig(setup: &LightSetup) -> bool {
    *setup == LightSetup::Rig
}
const DEFAULT_LIGHT_COUNT: [u32; 2] = [1, 3];
const DEFAULT_LIGHT_INTENSITY: [f32; 2] = [0.4, 1.0];
const DEFAULT_LIGHT_SPREAD: f32 = 90.0;
fn is_default_light_count(v: &[u32; 2]) -> bool {
    *v == DEFAULT_LIGHT_COUNT
}
fn is_default_light_intensity(v: &[f32; 2]) -> bool {
    *v == DEFAULT_LIGHT_INTENSITY
}
fn is_default_light_spread(v: &f32) -> bool {
    *v == DEFAULT_LIGHT_SPREAD
}
fn is_default_light_tint(v: &f32) -> bool {
    *v == 0.0
}

/// The default `depth_scale`: object radii per step of a `depth16` value.
pub const DEFAULT_DEPTH_SCALE: f32 = 1e-4;

/// The default `depth_scale`, left out of the config file as `bit_depth` is.
fn is_default_depth_scale(scale: &f32) -> bool {
    *scale == DEFAULT_DEPTH_SCALE
}

impl DatasetConfig {
    /// The config with `views` filled in (orbit: azimuths x elevations,
    /// else 24), passes and camera formats sorted and without repeats, and
    /// every rule checked.
    pub fn resolved(&self) -> Result<DatasetConfig> {
        let mut c = self.clone();
        let orbit = u32::try_from(u64::from(c.azimuths) * c.elevations.len() as u64).unwrap_or(u32::MAX);
        c.views = Some(c.views.unwrap_or(if c.pattern == Pattern::Orbit { orbit } else { DEFAULT_VIEWS }));
        c.passes.sort();
        c.passes.dedup();
        c.cameras.sort();
        c.cameras.dedup();
        if c.passes.is_empty() {
            let names: Vec<&str> = Pass::ALL.iter().map(|p| p.name()).collect();
            return Err(Error::field("passes", format!("must name at least one of {}", names.join(", "))));
        }
        if c.bit_depth != 8 && c.bit_depth != 16 {
            return Err(Error::field("bit_depth", format!("must be 8 or 16, got {}", c.bit_depth)));
        }
        if !(c.depth_scale.is_finite() && c.depth_scale > 0.0) {
            return Err(Error::field("depth_scale", format!("must be finite and > 0, got {}", c.depth_scale)));
        }
        if c.passes.contains(&Pass::Depth16) {
            // The unit sphere's farthest point is at most a view's distance
            // plus 1 from its eye, and planar depth is at most that.
            let farthest = c.view_spec().generate()?.iter().map(|v| v.distance + 1.0).fold(0.0, f32::max);
            let needed = farthest / 65535.0;
            if needed > c.depth_scale {
                return Err(Error::field(
                    "depth_scale",
                    format!(
                        "{} object radii per step cannot hold the depth16 pass's depths up to {farthest} radii \
                         in 65535 steps; give at least {needed:e}",
                        c.depth_scale
                    ),
                ));
            }
        }
        ImageSettings::validate_size("width", c.width)?;
        ImageSettings::validate_size("height", c.height)?;
        ImageSettings::validate_samples(c.samples)?;
        c.view_spec().validate()?;
        c.light_spec().validate()?;
        if let Some(name) = c.materials.iter().find(|name| Material::preset(name).is_none()) {
            return Err(Error::field("materials", format!("unknown preset {name:?}; `glint materials` lists them")));
        }
        Ok(c)
    }

    /// The preset object `id` is rendered in: none (the file's materials)
    /// without `materials`, the one given, or one of several drawn with
    /// [`views::object_rng`] (salt [`MATERIAL_SALT`]): the same object gets
    /// the same preset on every machine and run, objects independently.
    pub fn material_of(&self, id: &str) -> Option<&str> {
        let n = self.materials.len();
        if n < 2 {
            return self.materials.first().map(String::as_str);
        }
        let u = views::object_rng(id, self.seed, MATERIAL_SALT).next_unit();
        Some(&self.materials[((u * n as f64) as usize).min(n - 1)])
    }

    /// The random lights' part of the config.
    pub fn light_spec(&self) -> LightSpec {
        LightSpec {
            count: self.light_count,
            intensity: self.light_intensity,
            spread: self.light_spread,
            tint: self.light_tint,
            seed: self.seed,
        }
    }

    /// The view generator's part of the config.
    pub fn view_spec(&self) -> ViewSpec {
        ViewSpec {
            pattern: self.pattern,
            views: self.views.unwrap_or(DEFAULT_VIEWS),
            azimuths: self.azimuths,
            elevations: self.elevations.clone(),
            distance: self.radius,
            fov_y_deg: self.fov,
            seed: u64::from(self.seed),
        }
    }

    /// The config file text (TOML), as written to `OUT/config.toml`.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|err| Error::field("config", err.to_string()))
    }

    /// The config file at `path` (a `--config` file, Python's `config=`).
    pub fn from_file(path: &Path) -> Result<DatasetConfig> {
        let text = std::fs::read_to_string(path).map_err(|err| Error::io(path, &err))?;
        DatasetConfig::from_toml(&text, path)
    }

    /// The config of TOML `text` read from `path`; an unknown key or a bad
    /// value names its line.
    pub fn from_toml(text: &str, path: &Path) -> Result<DatasetConfig> {
        toml::from_str(text).map_err(|err: toml::de::Error| {
            let line = err.span().map(|s| text[..s.start].matches('\n').count() + 1).unwrap_or(1);
            Error::Syntax { path: path.to_path_buf(), line, message: err.message().to_string() }
        })
    }

    /// FNV-1a (64-bit) of the resolved config's TOML: what `done.json`
    /// records to tell that an object was rendered with this config.
    pub fn fingerprint(&self) -> Result<String> {
        Ok(format!("{:016x}", views::fnv1a64(self.to_toml()?.as_bytes())))
    }
}

/// What became of one object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectReport {
    /// The object's id.
    pub id: String,
    /// Views rendered now.
    pub rendered: usize,
    /// Views whose files were already complete.
    pub skipped: usize,
    /// Whether the whole object was already done (`done.json`), not read.
    pub already_done: bool,
    /// Its triangle count (0 when not read).
    pub triangles: usize,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// Check that `out` can hold a dataset of `config` (resolved): create it,
/// and write `out/config.toml`, or, if one is there, fail unless it is the
/// same config (a rerun resumes only what the same config wrote).
pub fn prepare_output(out: &Path, config: &DatasetConfig) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|err| Error::io(out, &err))?;
    // A run killed while writing config.toml left its temporary file (the
    // objects' folders are swept by the objects' own attempts).
    remove_temporaries(out, false)?;
    let path = config_path(out);
    let text = config.to_toml()?;
    match std::fs::read_to_string(&path) {
        Ok(old) if old == text => Ok(()),
        Ok(_) => Err(Error::Field {
            path: Some(path),
            field: "config".into(),
            message: "this folder was written with another config; resume with the same options or use a new OUT"
                .into(),
        }),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
            write_file_atomically(&path, |w| w.write_all(text.as_bytes()))
        }
        Err(err) => Err(Error::io(&path, &err)),
    }
}

fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|err| Error::io(path, &err))
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(|err| Error::field("json", err.to_string()))?;
    text.push('\n');
    write_file_atomically(path, |w| w.write_all(text.as_bytes()))
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    write_file_atomically(path, |w| w.write_all(text.as_bytes()))
}

/// Whether `dir/done.json` says the object is complete for `fingerprint`.
fn is_done(dir: &Path, fingerprint: &str, views: u32) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("done.json")) else { return false };
    let Ok(value) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    value["config_fingerprint"] == fingerprint && value["views"] == views
}

/// Render object `object` with the resolved `config` into `out/ID/` (see
/// the module doc). Warnings of the mesh reader go to `warn`. Any error
/// (a bad file, a render over `budget`) is returned; files already written
/// stay, complete.
pub fn render_object(
    object: &SourceObject,
    config: &DatasetConfig,
    out: &Path,
    budget: &MemoryBudget,
    warn: &mut dyn FnMut(String),
    view_done: &mut dyn FnMut(),
) -> Result<ObjectReport> {
    let start = Instant::now();
    let dir = out.join(&object.id);
    let views = config.view_spec().generate()?;
    let fingerprint = config.fingerprint()?;
    let mut report = ObjectReport {
        id: object.id.clone(),
        rendered: 0,
        skipped: 0,
        already_done: false,
        triangles: 0,
        seconds: 0.0,
    };
    if is_done(&dir, &fingerprint, views.len() as u32) {
        report.already_done = true;
        report.skipped = views.len();
        report.seconds = start.elapsed().as_secs_f64();
        return Ok(report);
    }

    // This task renders the object now: temporary files in its folder are
    // an earlier attempt's, killed while writing (a kill -9, a lost Dask
    // worker), and would make the tree differ from an uninterrupted run's.
    remove_temporaries(&dir, true)?;
    let model = load_model(&object.path, Some(DEFAULT_VIEW), warn)?;
    let mut scene = model.scene;
    let Some((lo, hi)) = scene.objects[0].mesh.bounds() else {
        return Err(Error::field("mesh", "has no vertices").in_file(&object.path));
    };
    let (centre, radius) = bounding_sphere(lo, hi);
    let normalization = Normalization { centre, radius };
    scene.objects[0].world_from_object = normalization.matrix();
    let rig_view = framing_camera(Vec3::splat(-1.0), Vec3::splat(1.0), DEFAULT_VIEW);
    if config.lights == LightSetup::File && model.file_lights {
        scene.lights = scene.lights.iter().map(|&l| lights::normalized(l, centre, radius)).collect();
    } else {
        if config.lights == LightSetup::File {
            warn(format!("{}: has no lights of its own; the rig lights it", object.path.display()));
        }
        scene.lights = three_light_rig((rig_view.target - rig_view.eye).normalize(), rig_view.up);
    }
    scene.image.width = config.width;
    scene.image.height = config.height;
    scene.image.samples = config.samples;
    scene.image.transparent = true;
    let preset = config.material_of(&object.id);
    if let Some(name) = preset {
        let material = Material::preset(name).expect("resolved configs name known presets");
        // Every slot, so per-triangle material ids stay in range.
        scene.objects[0].materials.iter_mut().for_each(|m| *m = material);
    }
    report.triangles = scene.triangle_count();
    let mut prepared = PreparedScene::with_budget(&scene, budget).map_err(|e| e.in_file(&object.path))?;
    let random_lights = (config.lights == LightSetup::Random).then(|| config.light_spec());
    let mut drawn = Vec::new();

    let passes = &config.passes;
    let mut aovs = AovSet::NONE;
    for pass in passes {
        match pass {
            Pass::Depth | Pass::Distance | Pass::Depth16 => aovs = aovs.with(Aov::Depth),
            Pass::Instance => aovs = aovs.with(Aov::ObjectId),
            Pass::Normal | Pass::CameraNormal => aovs = aovs.with(Aov::Normal),
            Pass::Mask => aovs = aovs.with(Aov::Alpha),
            Pass::Rgb => {}
        }
    }
    let options = RenderOptions { aovs, budget: *budget };
    for pass in passes {
        create_dir(dir.join(pass.file(0)).parent().expect("a pass file is in a folder"))?;
    }

    // Rendering and writing overlap: each view's frame goes to a pool of
    // writer threads (PNG deflate, EXR) while the next view renders, and
    // comes back to be rendered into again. At most `2 * writers + 1`
    // frames exist at once, whatever the number of views.
    let writers = writer_threads();
    let (jobs, queue) = std::sync::mpsc::sync_channel::<ViewJob>(writers);
    let queue = Mutex::new(queue);
    let (spare, spares) = std::sync::mpsc::channel::<Frame>();
    // The error of the lowest view that failed to write.
    let failed: Mutex<Option<(usize, Error)>> = Mutex::new(None);
    let mut files = Vec::with_capacity(views.len());
    let rendered = std::thread::scope(|scope| -> Result<usize> {
        for _ in 0..writers {
            scope.spawn(|| loop {
                let Ok(job) = lock(&queue).recv() else { break };
                if let Err(err) = write_view(&dir, config, &job) {
                    let mut first = lock(&failed);
                    if first.as_ref().is_none_or(|(index, _)| job.index < *index) {
                        *first = Some((job.index, err));
                    }
                }
                // The loop may be gone (it stopped at an error): then the
                // frame is dropped here.
                let _ = spare.send(job.frame);
            });
        }
        let mut rendered = 0;
        for (index, view) in views.iter().enumerate() {
            let mut record = ViewFiles::default();
            let mut missing = Vec::new();
            for &pass in passes {
                let relative = pass.file(index);
                if !dir.join(&relative).is_file() {
                    missing.push(pass);
                }
                match pass {
                    Pass::Rgb => record.color = Some(relative),
                    Pass::Depth => record.depth = Some(relative),
                    Pass::Normal => record.normal = Some(relative),
                    Pass::Mask => record.mask = Some(relative),
                    Pass::Distance | Pass::CameraNormal | Pass::Depth16 | Pass::Instance => {}
                }
            }
            files.push(record);
            let camera = cameras::view_camera(view);
            if let Some(spec) = &random_lights {
                drawn.push(spec.draw(&object.id, index, camera.eye.normalize()));
            }
            if missing.is_empty() {
                continue;
            }
            if lock(&failed).is_some() {
                break;
            }
            if let Some(lights) = drawn.last() {
                prepared.relight(&lights::scene_lights(lights), budget).map_err(|e| e.in_file(&object.path))?;
            }
            camera.validate().map_err(|e| e.under("camera"))?;
            let matrices = CameraMatrices::new(&camera, config.width, config.height);
            let mut frame = spares.try_recv().unwrap_or_else(|_| Frame::empty());
            prepared.render_into(&matrices, &scene.image, &scene.shading, &options, &mut frame)?;
            let job = ViewJob { index, frame, camera, fov_y_deg: view.fov_y_deg, missing };
            if jobs.send(job).is_err() {
                return Err(Error::field("writers", "the writer threads stopped").in_file(&object.path));
            }
            rendered += 1;
            view_done();
        }
        // The writers finish the queue and stop; the scope waits for them.
        drop(jobs);
        Ok(rendered)
    })?;
    if let Some((_, err)) = failed.into_inner().unwrap_or_else(PoisonError::into_inner) {
        return Err(err);
    }
    report.rendered = rendered;
    report.skipped = views.len() - rendered;

    write_camera_files(&dir, config, &views, &files, &normalization)?;
    if random_lights.is_some() {
        let views: Vec<serde_json::Value> = drawn
            .iter()
            .zip(&files)
            .map(|(lights, file)| json!({ "file_path": file.color, "lights": lights::lights_json(lights) }))
            .collect();
        write_json(&dir.join("lights.json"), &json!({ "lights": "random", "views": views }))?;
    }
    let mut done = json!({
        "id": object.id,
        "source": object.path.display().to_string(),
        "views": views.len(),
        "triangles": report.triangles,
        "config_fingerprint": fingerprint,
    });
    if let Some(name) = preset {
        done["material"] = json!(name);
    }
    write_json(&dir.join("done.json"), &done)?;
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// Remove the atomic writer's temporary files ([`is_temporary_name`]) in
/// `dir`, and in its subfolders when `recurse` (nothing if it does not
/// exist).
fn remove_temporaries(dir: &Path, recurse: bool) -> Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(err) => return Err(Error::io(dir, &err)),
    };
    for entry in entries {
        let entry = entry.map_err(|err| Error::io(dir, &err))?;
        let path = entry.path();
        let kind = entry.file_type().map_err(|err| Error::io(&path, &err))?;
        if kind.is_dir() {
            if recurse {
                remove_temporaries(&path, true)?;
            }
        } else if kind.is_file() && entry.file_name().to_str().is_some_and(is_temporary_name) {
            std::fs::remove_file(&path).map_err(|err| Error::io(&path, &err))?;
        }
    }
    Ok(())
}

/// One rendered view, to be written by a writer thread.
struct ViewJob {
    index: usize,
    frame: Frame,
    camera: Camera,
    fov_y_deg: f32,
    /// The passes whose files are not there yet.
    missing: Vec<Pass>,
}

/// The writer threads of one object's views: half the cores (the renderer
/// has them all, and a view's writing is shorter than its rendering), one
/// to four.
fn writer_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| (n.get() / 2).clamp(1, 4))
}

/// `mutex` locked, also when a thread panicked holding it (its value is a
/// queue or an error, whole either way).
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Write `job`'s missing files into `dir`.
fn write_view(dir: &Path, config: &DatasetConfig, job: &ViewJob) -> Result<()> {
    let (frame, level) = (&job.frame, config.png_compression);
    for &pass in &job.missing {
        let path = dir.join(pass.file(job.index));
        match pass {
            Pass::Rgb if config.bit_depth == 16 => write_color16_with(&path, frame, level)?,
            Pass::Rgb => write_color_with(&path, frame, level)?,
            Pass::Depth => write_aov_with(&path, frame, Aov::Depth, level)?,
            Pass::Normal => write_aov_with(&path, frame, Aov::Normal, level)?,
            Pass::Mask => write_aov_with(&path, frame, Aov::Alpha, level)?,
            Pass::Distance => {
                let distance = cameras::ray_distance(frame, job.fov_y_deg);
                write_floats(&path, frame, &["Z"], &distance)?
            }
            Pass::CameraNormal => {
                let normals = cameras::camera_normals(frame, &job.camera);
                write_floats(&path, frame, &["R", "G", "B"], &normals)?
            }
            Pass::Depth16 => write_depth16_with(&path, frame, config.depth_scale, level)?,
            // The object id AOV's PNG is id + 1: 1 on the object, 0 empty.
            Pass::Instance => write_aov_with(&path, frame, Aov::ObjectId, level)?,
        }
    }
    Ok(())
}

fn write_camera_files(
    dir: &Path,
    config: &DatasetConfig,
    views: &[ViewPoint],
    files: &[ViewFiles],
    normalization: &Normalization,
) -> Result<()> {
    let (w, h) = (config.width, config.height);
    for format in &config.cameras {
        match format {
            CameraFormat::Nerf => {
                write_json(&dir.join("transforms.json"), &cameras::transforms_json(views, files, w, h, normalization))?
            }
            CameraFormat::Opencv => {
                write_json(&dir.join("cameras_opencv.json"), &cameras::opencv_json(views, files, w, h))?
            }
            CameraFormat::Colmap => {
                let sparse = dir.join("sparse").join("0");
                create_dir(&sparse)?;
                let names: Vec<String> =
                    (0..views.len()).map(|i| Pass::Rgb.file(i).trim_start_matches("images/").to_string()).collect();
                let (cams, images, points) = cameras::colmap_text(views, &names, w, h);
                write_text(&sparse.join("cameras.txt"), &cams)?;
                write_text(&sparse.join("images.txt"), &images)?;
                write_text(&sparse.join("points3D.txt"), &points)?;
            }
            CameraFormat::Bop => {
                let (cameras, gt) = cameras::bop_json(views, w, h, normalization, config.depth_scale);
                write_json(&dir.join("scene_camera.json"), &cameras)?;
                write_json(&dir.join("scene_gt.json"), &gt)?;
            }
        }
    }
    Ok(())
}

/// What a whole run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Objects rendered (now or before).
    pub done: usize,
    /// Objects already complete, not read.
    pub skipped: usize,
    /// Objects that failed, with their errors.
    pub failed: Vec<(SourceObject, String)>,
    /// Views rendered now.
    pub views_rendered: usize,
    /// Views whose files were already there.
    pub views_skipped: usize,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// The resolved config a run writes into `out` ([`prepare_output`]).
pub fn config_path(out: &Path) -> PathBuf {
    out.join("config.toml")
}

/// The run's log, one JSON line an object ([`options::log_line`]).
pub fn log_path(out: &Path) -> PathBuf {
    out.join("log.jsonl")
}

/// `out`'s log opened for appending (created if missing), with its path.
fn open_log(out: &Path) -> Result<(PathBuf, std::fs::File)> {
    let path = log_path(out);
    let file =
        std::fs::OpenOptions::new().create(true).append(true).open(&path).map_err(|err| Error::io(&path, &err))?;
    Ok((path, file))
}

/// Append `lines` to `out`'s log (for a front end that renders objects
/// elsewhere, a Dask cluster's workers, and logs them as they come back).
pub fn append_log(out: &Path, lines: &[String]) -> Result<()> {
    let (path, mut log) = open_log(out)?;
    let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
    log.write_all(text.as_bytes()).map_err(|err| Error::io(&path, &err))
}

/// One object's outcome, as [`run`] reports it.
#[derive(Debug)]
pub enum Outcome<'a> {
    /// It was rendered (or found complete).
    Done(&'a ObjectReport),
    /// It failed; the error names the file.
    Failed(&'a SourceObject, &'a Error),
    /// A view of the object being rendered was rendered (its files are
    /// being written): for a progress bar.
    View,
}

/// Render every object, in order, into `out` ([`prepare_output`] first).
/// A failing object is reported and skipped; each outcome also goes to
/// `out/log.jsonl` (one JSON line, appended). `config` must be resolved.
pub fn run(
    objects: &[SourceObject],
    config: &DatasetConfig,
    out: &Path,
    budget: &MemoryBudget,
    warn: &mut dyn FnMut(String),
    report: &mut dyn FnMut(Outcome),
) -> Result<Summary> {
    let start = Instant::now();
    prepare_output(out, config)?;
    let (log_path, mut log) = open_log(out)?;
    let mut summary = Summary::default();
    for object in objects {
        let outcome = render_object(object, config, out, budget, warn, &mut || report(Outcome::View));
        let line = options::log_line(object, outcome.as_ref());
        match &outcome {
            Ok(r) => {
                summary.done += 1;
                summary.skipped += usize::from(r.already_done);
                summary.views_rendered += r.rendered;
                summary.views_skipped += r.skipped;
                report(Outcome::Done(r));
            }
            Err(err) => {
                report(Outcome::Failed(object, err));
                summary.failed.push((object.clone(), err.to_string()));
            }
        }
        writeln!(log, "{line}").map_err(|err| Error::io(&log_path, &err))?;
    }
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}
