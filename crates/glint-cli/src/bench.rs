//! `glint bench`: time repeated renders of one view; one JSON line out.
//!
//! Only `PreparedScene::render` is timed: loading and preparing the scene
//! happen once, before the clock starts, and one untimed warm-up render fills
//! caches and spins up the worker threads. The median is reported first
//! because it ignores the occasional frame slowed by the rest of the machine.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use glint::{CameraMatrices, Error, Light, PreparedScene, RenderOptions, Result, StageTimes};
use serde::Serialize;

use crate::common::{load_scene, print_stdout, run_in, thread_pool, warn_depth, MemoryLimit, SceneOverrides};
use glint::EnumNames;

/// The most timed frames `--frames` accepts, and the most `--min-time` renders.
const MAX_FRAMES: usize = 100_000;

/// The longest `--min-time`, in seconds.
const MAX_MIN_TIME: f64 = 3600.0;

/// The arguments of `glint bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene file (.toml or .json) [default: the built-in demo scene]
    #[arg(value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Timed renders, after one untimed warm-up, 1..=100000
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub frames: usize,
    /// Keep rendering past FRAMES until this many seconds of timed renders
    /// (at most 100000 frames), 0..=3600: short frames then sample more of
    /// the machine's ups and downs
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub min_time: f64,
    /// Worker threads, 1..=1024 [default: one per core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Scene fields to replace.
    #[command(flatten)]
    pub overrides: SceneOverrides,
    /// The memory budget.
    #[command(flatten)]
    pub memory: MemoryLimit,
}

/// Summary statistics of frame times, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Timings {
    median: f64,
    min: f64,
    max: f64,
    mean: f64,
}

impl Timings {
    /// Statistics of a non-empty list of times.
    fn of(times_ms: &[f64]) -> Timings {
        let mut sorted = times_ms.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
        Timings { median, min: sorted[0], max: sorted[n - 1], mean: sorted.iter().sum::<f64>() / n as f64 }
    }
}

/// The median of each stage's time over the timed frames, in milliseconds.
#[derive(Debug, Serialize)]
struct StageMedians {
    vertex: f64,
    setup: f64,
    binning: f64,
    tiles: f64,
}

impl StageMedians {
    fn of(stages: &[StageTimes]) -> StageMedians {
        let median = |f: fn(&StageTimes) -> std::time::Duration| {
            let times: Vec<f64> = stages.iter().map(|s| f(s).as_secs_f64() * 1e3).collect();
            ms(Timings::of(&times).median)
        };
        StageMedians {
            vertex: median(|s| s.vertex),
            setup: median(|s| s.setup),
            binning: median(|s| s.binning),
            tiles: median(|s| s.tiles),
        }
    }
}

/// Round to microseconds for the report.
fn ms(value: f64) -> f64 {
    (value * 1e3).round() / 1e3
}

/// Run `glint bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    args.overrides.check()?;
    let budget = args.memory.budget()?;
    if !(1..=MAX_FRAMES).contains(&args.frames) {
        return Err(Error::field("--frames", format!("must be in 1..={MAX_FRAMES}, found {}", args.frames)));
    }
    if !(0.0..=MAX_MIN_TIME).contains(&args.min_time) {
        return Err(Error::field(
            "--min-time",
            format!("must be in 0..={MAX_MIN_TIME} seconds, found {}", args.min_time),
        ));
    }
    let pool = thread_pool(args.threads)?;
    let (mut scene, name) = load_scene(args.scene.as_deref(), &budget)?;
    args.overrides.apply(&mut scene);

    let options = RenderOptions { budget, ..RenderOptions::default() };
    warn_depth(&scene);
    let (times_ms, stages, threads, last, prepare) = run_in(pool.as_ref(), || -> Result<_> {
        let start = Instant::now();
        let prepared = PreparedScene::with_budget(&scene, &budget)?;
        let prepare = start.elapsed().as_secs_f64();
        let view = CameraMatrices::new(&scene.camera, scene.image.width, scene.image.height);
        let mut last = prepared.render(&view, &scene.image, &scene.shading, &options)?;
        let mut times_ms = Vec::with_capacity(args.frames);
        let mut stages = Vec::with_capacity(args.frames);
        let mut timed = 0.0;
        while times_ms.len() < MAX_FRAMES && (times_ms.len() < args.frames || timed < args.min_time) {
            let start = Instant::now();
            // Into the same frame: a dataset loop reuses its buffers too.
            stages.push(prepared.render_into(&view, &scene.image, &scene.shading, &options, &mut last)?);
            let elapsed = start.elapsed().as_secs_f64();
            timed += elapsed;
            times_ms.push(elapsed * 1e3);
        }
        Ok((times_ms, stages, rayon::current_num_threads(), last, prepare))
    })?;

    let timings = Timings::of(&times_ms);
    let report = Report {
        scene: name,
        width: scene.image.width,
        height: scene.image.height,
        samples: scene.image.samples,
        triangles: scene.triangle_count(),
        lights: scene.lights.len(),
        ambient_lights: scene.lights.iter().filter(|l| matches!(l, Light::Ambient { .. })).count(),
        threads,
        cpu: glint::Cpu::active().name(),
        interpolation: scene.shading.interpolation.name(),
        model: scene.shading.model.name(),
        frames: times_ms.len(),
        ms_median: ms(timings.median),
        ms_min: ms(timings.min),
        ms_mean: ms(timings.mean),
        ms_max: ms(timings.max),
        frames_ms: times_ms.iter().map(|&t| ms(t)).collect(),
        prepare_ms: ms(prepare * 1e3),
        stages_ms_median: StageMedians::of(&stages),
        covered_pixels: last.stats.covered_pixels,
        triangle_fates: TriangleFates {
            outside: last.stats.outside,
            culled: last.stats.culled,
            degenerate: last.stats.degenerate,
            rasterized: last.stats.rasterized,
        },
        peak_rss_mb: peak_rss_mb(),
    };
    let line = serde_json::to_string(&report)
        .map_err(|err| Error::field("bench", format!("cannot encode the report as JSON: {err}")))?;
    print_stdout(&format!("{line}\n"))
}

/// The JSON line, fields in this order.
#[derive(Debug, Serialize)]
struct Report {
    /// The scene file, or `demo`.
    scene: String,
    width: u32,
    height: u32,
    samples: u32,
    triangles: usize,
    /// All lights, ambient ones included.
    lights: usize,
    ambient_lights: usize,
    /// Worker threads of the pool the renders ran on.
    threads: usize,
    /// The instruction set the renders ran on: `avx2` or `baseline`.
    cpu: &'static str,
    interpolation: &'static str,
    model: &'static str,
    /// Timed frames (the warm-up not counted): `--frames`, or more under
    /// `--min-time`.
    frames: usize,
    ms_median: f64,
    ms_min: f64,
    ms_mean: f64,
    ms_max: f64,
    /// Every timed frame, in order (for statistics over several runs).
    frames_ms: Vec<f64>,
    /// Preparing the scene once (`PreparedScene::new`: world space, cluster
    /// bounds, light table, shadow hierarchy), not in the frames' times.
    prepare_ms: f64,
    /// Median time of each pipeline stage.
    stages_ms_median: StageMedians,
    /// Pixels covered in the last frame: 0 means the benchmark drew nothing.
    covered_pixels: usize,
    /// What became of the last frame's triangles.
    triangle_fates: TriangleFates,
    /// The process's peak resident memory in MiB (Linux `VmHWM`), scene
    /// loading included; `null` where the system does not say.
    peak_rss_mb: Option<f64>,
}

/// [`glint::RenderStats`]' triangle counts.
#[derive(Debug, Serialize)]
struct TriangleFates {
    /// Entirely outside the view volume, or with no sample centre in
    /// their bounds.
    outside: usize,
    /// Removed by face culling.
    culled: usize,
    /// Zero area or non-finite.
    degenerate: usize,
    /// Set up for the rasterizer (pieces of clipped triangles counted one by
    /// one), tiny ones found to cover no sample centre included.
    rasterized: usize,
}

/// The peak resident set of this process, from `/proc/self/status`.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_of_odd_and_even_counts() {
        let odd = Timings::of(&[5.0, 1.0, 3.0]);
        assert_eq!(odd, Timings { median: 3.0, min: 1.0, max: 5.0, mean: 3.0 });
        let even = Timings::of(&[4.0, 1.0, 2.0, 9.0]);
        assert_eq!(even, Timings { median: 3.0, min: 1.0, max: 9.0, mean: 4.0 });
        assert_eq!(Timings::of(&[2.5]).median, 2.5);
    }

    #[test]
    fn milliseconds_round_to_microseconds() {
        assert_eq!(ms(12.345_678), 12.346);
        assert_eq!(ms(0.000_4), 0.0);
    }
}
