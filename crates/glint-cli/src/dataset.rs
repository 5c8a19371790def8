//! `glint dataset SOURCE -o OUT`: many objects, many views each, every pass
//! and camera file; resumable. The work is `glint::dataset`'s; this file
//! only reads flags and a config file into a `DatasetConfig` and prints.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use glint::dataset::{self, options, DatasetConfig, DatasetOptions, Outcome};
use glint::Result;
use indicatif::{ProgressBar, ProgressStyle};

use crate::common::{print_stderr, run_in, thread_pool, MemoryLimit};

/// The arguments of `glint dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// A folder (every .obj .ply .stl .gltf .glb under it), a glob (`*`, `?`, `**`; quote it), a manifest (.csv with a header `path[,id]`, or .jsonl lines {"path": ..., "id": ...}) or one mesh file
    #[arg(value_name = "SOURCE")]
    pub source: String,
    /// Output folder: OUT/config.toml, OUT/log.jsonl, one folder per object
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: PathBuf,
    /// A TOML file with any of the options below (flags override it)
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Views per object [default: 24; orbit: azimuths x elevations]
    #[arg(long, value_name = "N")]
    pub views: Option<u32>,
    /// View layout: fibonacci, orbit, random (sphere), hemisphere (upper, y >= 0) [default: fibonacci]
    #[arg(long, value_name = "PATTERN")]
    pub pattern: Option<String>,
    /// Orbit: azimuths per ring [default: 8]
    #[arg(long, value_name = "N")]
    pub azimuths: Option<u32>,
    /// Orbit: ring elevations in degrees [default: 0,30]
    #[arg(long, value_name = "DEG,...", value_delimiter = ',', allow_hyphen_values = true)]
    pub elevations: Option<Vec<f32>>,
    /// Camera distance from the centre in object radii, fixed or a range MIN,MAX (> 1) [default: the unit sphere fills the view]
    #[arg(long, value_name = "R[,MAX]", value_delimiter = ',')]
    pub radius: Option<Vec<f32>>,
    /// Vertical field of view in degrees, fixed or a range MIN,MAX [default: 40]
    #[arg(long, value_name = "DEG[,MAX]", value_delimiter = ',')]
    pub fov: Option<Vec<f32>>,
    /// Seed of the random views [default: 0]
    #[arg(long, value_name = "K")]
    pub seed: Option<u32>,
    /// Image size WIDTHxHEIGHT, or W for a square [default: 512]
    #[arg(long, value_name = "W[xH]")]
    pub size: Option<String>,
    /// Supersamples per axis: 1, 2 or 4 [default: 2]
    #[arg(long, value_name = "S")]
    pub samples: Option<u32>,
    /// Per-view files: rgb, depth, normal, mask, distance (ray distance), camera_normal (OpenCV camera space), depth16 (uint16 PNG depth), instance (uint16 PNG, 1 on the object), comma-separated [default: rgb,depth,normal,mask]
    #[arg(long, value_name = "PASS,...", value_delimiter = ',')]
    pub passes: Option<Vec<String>>,
    /// Bits per channel of the colour PNG: 8 or 16 [default: 8]
    #[arg(long, value_name = "BITS")]
    pub bit_depth: Option<u32>,
    /// Object radii per step of the depth16 pass (uint16 PNG depth) [default: 0.0001]
    #[arg(long, value_name = "RADII")]
    pub depth_scale: Option<f32>,
    /// Camera files: nerf, opencv, colmap, bop (scene_camera.json and scene_gt.json, the mesh file's units as mm), comma-separated [default: nerf,opencv,colmap]
    #[arg(long, value_name = "FORMAT,...", value_delimiter = ',')]
    pub cameras: Option<Vec<String>>,
    /// Lights: rig (three fixed lights, the same for every view), random (directional lights drawn for each view from the ranges below) or file (the file's own, moved with the object; the rig where it has none) [default: rig]
    #[arg(long, value_name = "SETUP")]
    pub lights: Option<String>,
    /// Random lights per view, fixed or a range MIN,MAX in 1..=8 [default: 1,3]
    #[arg(long, value_name = "N[,MAX]", value_delimiter = ',')]
    pub light_count: Option<Vec<u32>>,
    /// Random lights' intensity, fixed or a range MIN,MAX [default: 0.4,1]
    #[arg(long, value_name = "I[,MAX]", value_delimiter = ',')]
    pub light_intensity: Option<Vec<f32>>,
    /// Random lights: the most degrees between a light and the eye, seen from the object, in (0, 180] [default: 90]
    #[arg(long, value_name = "DEG")]
    pub light_spread: Option<f32>,
    /// Random lights' colour variation in [0, 1]: each channel is the intensity times 1 - tint u [default: 0, white]
    #[arg(long, value_name = "T")]
    pub light_tint: Option<f32>,
    /// Material presets (glint materials lists them): one for every object, or several to draw each object's from [default: the file's materials]
    #[arg(long, value_name = "PRESET,...", value_delimiter = ',')]
    pub materials: Option<Vec<String>>,
    /// PNG compression: fast (fdeflate), balanced or best (zlib's default and best levels); the same pixels at each [default: fast]
    #[arg(long, value_name = "LEVEL")]
    pub png_compression: Option<String>,
    /// Render only shard I of N (0-based): objects whose index in the sorted list is I modulo N
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Print only errors and the summary (no progress bar, no line per object)
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Worker threads, 1..=1024 [default: one per core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// The memory budget.
    #[command(flatten)]
    pub memory: MemoryLimit,
}

impl DatasetArgs {
    /// The config file's config (or the defaults) with the flags applied,
    /// resolved: the flags are `glint::dataset::DatasetOptions`, read by its
    /// rules (Python's keywords are the same options).
    fn config(&self) -> Result<DatasetConfig> {
        let c = match &self.config {
            Some(path) => DatasetConfig::from_file(path)?,
            None => DatasetConfig::default(),
        };
        let options = DatasetOptions {
            views: self.views,
            pattern: self.pattern.clone(),
            azimuths: self.azimuths,
            elevations: self.elevations.clone(),
            radius: self.radius.clone(),
            fov: self.fov.clone(),
            seed: self.seed,
            size: self.size.as_deref().map(|s| options::parse_size("--size", s)).transpose()?,
            samples: self.samples,
            passes: self.passes.clone(),
            bit_depth: self.bit_depth,
            depth_scale: self.depth_scale,
            cameras: self.cameras.clone(),
            png_compression: self.png_compression.clone(),
            lights: self.lights.clone(),
            light_count: self.light_count.clone(),
            light_intensity: self.light_intensity.clone(),
            light_spread: self.light_spread,
            light_tint: self.light_tint,
            materials: self.materials.clone(),
        };
        options.apply(c, &|name| format!("--{}", name.replace('_', "-")))
    }
}

/// Run `glint dataset`: whether every object is done (each failure was
/// printed as one `glint: error:` line naming its file).
pub fn run(args: &DatasetArgs) -> Result<bool> {
    let config = args.config()?;
    let budget = args.memory.budget()?;
    let pool = thread_pool(args.threads)?;
    let shard = args.shard.as_deref().map(|s| options::parse_shard("--shard", s)).transpose()?;
    let mut objects = dataset::source::collect(&args.source)?;
    if let Some(shard) = shard {
        objects = options::shard(objects, shard);
    }
    let quiet = args.quiet;
    // Objects done, views/s and the time left, on stderr where it is a
    // terminal (indicatif draws nothing elsewhere); the lines per object
    // are printed above it.
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(objects.len() as u64) };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} objects, {msg} [{elapsed_precise}, {eta} left]")
            .expect("a valid template"),
    );
    let start = Instant::now();
    let mut views = 0u64;
    let say = |line: String| bar.suspend(|| print_stderr(&line));
    let summary = run_in(pool.as_ref(), || {
        dataset::run(
            &objects,
            &config,
            &args.out,
            &budget,
            &mut |w| {
                if !quiet {
                    say(format!("glint: warning: {w}"));
                }
            },
            &mut |outcome| match outcome {
                Outcome::View => {
                    views += 1;
                    bar.set_message(format!("{:.1} views/s", views as f64 / start.elapsed().as_secs_f64()));
                }
                Outcome::Done(r) => {
                    bar.inc(1);
                    if !quiet {
                        let what = if r.already_done {
                            "already complete".to_string()
                        } else {
                            format!("{} rendered, {} already there", r.rendered, r.skipped)
                        };
                        say(format!(
                            "glint: {}: {} views ({what}), {} triangles, {:.2} s",
                            r.id,
                            r.rendered + r.skipped,
                            r.triangles,
                            r.seconds
                        ));
                    }
                }
                Outcome::Failed(_, err) => {
                    bar.inc(1);
                    say(format!("glint: error: {}", crate::one_line(err)));
                }
            },
        )
    })?;
    bar.finish_and_clear();
    let rate = if summary.seconds > 0.0 { summary.views_rendered as f64 / summary.seconds } else { 0.0 };
    print_stderr(&format!(
        "glint: {} objects: {} done ({} already complete), {} failed; {} views rendered, {} already there; {:.2} s ({rate:.1} views/s)",
        objects.len(),
        summary.done,
        summary.skipped,
        summary.failed.len(),
        summary.views_rendered,
        summary.views_skipped,
        summary.seconds
    ));
    Ok(summary.failed.is_empty())
}
