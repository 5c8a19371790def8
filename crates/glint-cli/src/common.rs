//! What the subcommands share: the flags that override a scene, thread pools,
//! scene loading, the names of settings, and JSON numbers.
//!
//! Flags are validated here, before any file is read, with the same bounds as
//! the scene file, so that a bad flag is reported as the flag (`--width: ...`)
//! and never as a confusing failure deep in the renderer.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use glam::Vec3;
use glint::{Brdf, EnumNames, Error, Interpolation, OutputEncoding, Result, Scene};

/// The largest image side a scene file or a flag may ask for.
pub const MAX_IMAGE_SIDE: u32 = glint::scene::MAX_IMAGE_SIZE;

/// The most worker threads `--threads` accepts (the core's limit).
pub const MAX_THREADS: usize = glint::MAX_THREADS;

/// A flag value that is a core enum's, spelled and explained as the core's
/// [`EnumNames`] table has it: the CLI keeps no list of its own.
macro_rules! named_arg {
    ($(#[$doc:meta])* $arg:ident($core:ty)) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $arg(pub $core);

        impl clap::ValueEnum for $arg {
            fn value_variants<'a>() -> &'a [Self] {
                static VARIANTS: std::sync::OnceLock<Vec<$arg>> = std::sync::OnceLock::new();
                VARIANTS.get_or_init(|| <$core as EnumNames>::NAMES.iter().map(|&(_, v)| $arg(v)).collect())
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let value = clap::builder::PossibleValue::new(self.0.name());
                Some(match self.0.help() {
                    "" => value,
                    help => value.help(help),
                })
            }
        }
    };
}

named_arg!(
    /// `--interpolation`: where the illumination equation is evaluated.
    InterpolationArg(Interpolation)
);
named_arg!(
    /// `--model`: the reflectance model of materials that name none.
    ModelArg(Brdf)
);
named_arg!(
    /// `--output`: how the colour is encoded.
    EncodingArg(OutputEncoding)
);

/// The flags that replace fields of the scene, shared by `render` and `bench`.
#[derive(Debug, Clone, Args)]
pub struct SceneOverrides {
    /// Image width in pixels, 1..=16384 [default: the scene's]
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// Image height in pixels, 1..=16384 [default: the scene's]
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
    /// Where lighting is evaluated: per face, per vertex or per pixel [default: the scene's]
    #[arg(long, value_enum, value_name = "MODE")]
    pub interpolation: Option<InterpolationArg>,
    /// Reflectance model of materials that name none [default: the scene's]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Supersamples per axis, 1, 2 or 4, box filtered [default: the scene's]
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,
    /// Every light casts shadows (as `[shading] shadows = true`; exact, per sample, in Phong interpolation)
    #[arg(long)]
    pub shadows: bool,
}

impl SceneOverrides {
    /// Reject out-of-range values, naming the flag.
    pub fn check(&self) -> Result<()> {
        check_side("--width", self.width)?;
        check_side("--height", self.height)?;
        if let Some(samples) = self.samples {
            if ![1, 2, 4].contains(&samples) {
                return Err(Error::field(
                    "--samples",
                    format!("must be 1, 2 or 4 (samples per axis), found {samples}"),
                ));
            }
        }
        Ok(())
    }

    /// Replace the scene's fields by the flags given.
    pub fn apply(&self, scene: &mut Scene) {
        if let Some(width) = self.width {
            scene.image.width = width;
        }
        if let Some(height) = self.height {
            scene.image.height = height;
        }
        if let Some(samples) = self.samples {
            scene.image.samples = samples;
        }
        if let Some(interpolation) = self.interpolation {
            scene.shading.interpolation = interpolation.0;
        }
        if let Some(model) = self.model {
            scene.shading.model = model.0;
        }
        if self.shadows {
            for light in &mut scene.lights {
                light.set_shadows(true);
            }
        }
    }
}

/// `--max-memory`, on every command that renders.
#[derive(Debug, Clone, Args)]
pub struct MemoryLimit {
    /// Refuse to render when the render would need more memory than SIZE
    /// (bytes, or with K, M, G or T: 512M, 4G) [default: 7/8 of the
    /// machine's memory, or of ulimit -v or the cgroup limit when lower]
    #[arg(long = "max-memory", value_name = "SIZE")]
    pub max_memory: Option<String>,
}

impl MemoryLimit {
    /// The budget asked for, or the machine's; a bad SIZE names the flag.
    pub fn budget(&self) -> Result<glint::MemoryBudget> {
        match &self.max_memory {
            None => Ok(glint::MemoryBudget::machine()),
            Some(text) => glint::MemoryBudget::parse(text).map_err(|message| Error::field("--max-memory", message)),
        }
    }
}

/// Print the depth-precision warning of the scene's camera, if any: once
/// per command, before rendering.
pub fn warn_depth(scene: &Scene) {
    let view = glint::CameraMatrices::new(&scene.camera, scene.image.width, scene.image.height);
    if let Some(warning) = glint::budget::depth_warning(&view) {
        print_stderr(&format!("glint: warning: {warning}"));
    }
}

fn check_side(flag: &str, value: Option<u32>) -> Result<()> {
    match value {
        Some(side) if !(1..=MAX_IMAGE_SIDE).contains(&side) => {
            Err(Error::field(flag, format!("must be in 1..={MAX_IMAGE_SIDE}, found {side}")))
        }
        _ => Ok(()),
    }
}

/// A rayon pool of `threads` workers, or `None` for rayon's global pool (one
/// worker per core).
pub fn thread_pool(threads: Option<usize>) -> Result<Option<rayon::ThreadPool>> {
    let Some(threads) = threads else { return Ok(None) };
    if !(1..=MAX_THREADS).contains(&threads) {
        return Err(Error::field("--threads", format!("must be in 1..={MAX_THREADS}, found {threads}")));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(Some)
        .map_err(|err| Error::field("--threads", format!("cannot start {threads} threads: {err}")))
}

/// Run `work` on `pool` (the renderer uses rayon's current pool), or on the
/// global pool.
pub fn run_in<T: Send>(pool: Option<&rayon::ThreadPool>, work: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(pool) => pool.install(work),
        None => work(),
    }
}

/// The scene at `path`, or the built-in demo; with the name to report. Its
/// built-in shapes must fit in `budget` (`--max-memory`, or the machine's).
pub fn load_scene(path: Option<&Path>, budget: &glint::MemoryBudget) -> Result<(Scene, String)> {
    let loaded = load_any(path, budget, None)?;
    Ok((loaded.scene, loaded.name))
}

/// What [`load_any`] read.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// The name to report (the path, or `demo`).
    pub name: String,
    /// A model file's cameras (glTF); empty for scene files.
    pub cameras: Vec<glint::mesh::gltf::GltfCamera>,
    /// For a model file, the line saying what was chosen
    /// ([`glint::scene::ModelScene::summary`]).
    pub summary: Option<String>,
}

/// The scene file at `path`, or the scene of a bare mesh file
/// ([`glint::scene::load_model`], framed from `view` if given), or the
/// built-in demo.
pub fn load_any(path: Option<&Path>, budget: &glint::MemoryBudget, view: Option<(f32, f32)>) -> Result<Loaded> {
    match path {
        Some(path) if glint::scene::is_model_file(path) => {
            let model = glint::scene::load_model(path, view, &mut |w| print_stderr(&format!("glint: warning: {w}")))?;
            Ok(Loaded {
                scene: model.scene,
                name: path.display().to_string(),
                cameras: model.cameras,
                summary: Some(model.summary),
            })
        }
        Some(path) => {
            if view.is_some() {
                return Err(Error::field("--view", "frames a mesh file; a scene file has its own camera"));
            }
            Ok(Loaded {
                scene: glint::scene::load_within(path, budget)?,
                name: path.display().to_string(),
                cameras: Vec::new(),
                summary: None,
            })
        }
        None => {
            Ok(Loaded { scene: glint::scene::demo(), name: "demo".to_string(), cameras: Vec::new(), summary: None })
        }
    }
}

/// `--view AZIMUTH,ELEVATION` in degrees.
pub fn parse_view(text: &str) -> std::result::Result<(f32, f32), String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, e] = parts.as_slice() else {
        return Err("expected AZIMUTH,ELEVATION in degrees, e.g. 30,20".into());
    };
    let number = |s: &str| s.parse::<f32>().map_err(|_| format!("{s:?} is not a number"));
    Ok((number(a)?, number(e)?))
}

/// Write `text` to standard output. A closed pipe (`glint info | head`) is
/// not an error.
pub fn print_stdout(text: &str) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        Err(err) if err.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io(PathBuf::from("<stdout>"), &err)),
        _ => Ok(()),
    }
}

/// One line to standard error; a failure to write it cannot be reported.
pub fn print_stderr(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// An `f32` as the JSON number of its shortest decimal form (0.1, not
/// 0.10000000149011612); `null` when not finite.
pub fn json_number(value: f32) -> serde_json::Value {
    // Display gives the shortest string that reads back as the same f32.
    match value.to_string().parse::<f64>() {
        Ok(decimal) if value.is_finite() => serde_json::Value::from(decimal),
        _ => serde_json::Value::Null,
    }
}

/// A vector as a JSON array of three numbers.
pub fn json_vec3(v: Vec3) -> serde_json::Value {
    serde_json::Value::Array(v.to_array().into_iter().map(json_number).collect())
}

/// A number for people: at most 6 significant digits (like C's `%g`), no
/// trailing zeros, so that `1.5999999` reads `1.6` and `0.992157` stays.
pub fn text_number(value: f32) -> String {
    if value == 0.0 || !value.is_finite() {
        return if value == 0.0 { "0".to_string() } else { value.to_string() };
    }
    let magnitude = f64::from(value.abs()).log10().floor() as i32;
    let decimals = (5 - magnitude).clamp(0, 45) as usize;
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.') } else { &text };
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// A vector as `(x, y, z)`, each component by [`text_number`].
pub fn text_vec3(v: Vec3) -> String {
    format!("({}, {}, {})", text_number(v.x), text_number(v.y), text_number(v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_out_of_range_name_the_flag() {
        let mut flags = SceneOverrides {
            width: Some(0),
            height: None,
            interpolation: None,
            model: None,
            samples: None,
            shadows: false,
        };
        assert_eq!(flags.check().unwrap_err().to_string(), "--width: must be in 1..=16384, found 0");
        flags.width = Some(16384);
        flags.height = Some(16385);
        assert!(flags.check().unwrap_err().to_string().starts_with("--height: "));
        flags.height = Some(1);
        flags.samples = Some(3);
        assert_eq!(flags.check().unwrap_err().to_string(), "--samples: must be 1, 2 or 4 (samples per axis), found 3");
        flags.samples = Some(4);
        assert!(flags.check().is_ok());
    }

    #[test]
    fn overrides_replace_only_what_is_given() {
        let mut scene = Scene::default();
        let flags = SceneOverrides {
            width: Some(64),
            height: None,
            interpolation: Some(InterpolationArg(Interpolation::Gouraud)),
            model: Some(ModelArg(Brdf::Lambert)),
            samples: Some(2),
            shadows: false,
        };
        scene.lights = glint::scene::demo().lights;
        flags.apply(&mut scene);
        assert_eq!((scene.image.width, scene.image.height, scene.image.samples), (64, 600, 2));
        assert_eq!(scene.shading.interpolation, Interpolation::Gouraud);
        assert_eq!(scene.shading.model, Brdf::Lambert);
        assert!(scene.lights.iter().all(|l| !l.shadows()));
        // --shadows: every light but the ambient ones casts shadows.
        SceneOverrides { shadows: true, ..flags }.apply(&mut scene);
        let kinds: Vec<(&str, bool)> = scene.lights.iter().map(|l| (l.kind_name(), l.shadows())).collect();
        assert!(kinds.iter().all(|&(kind, shadows)| shadows == (kind != "ambient")), "{kinds:?}");
        assert!(kinds.iter().any(|&(kind, _)| kind == "ambient"));
    }

    #[test]
    fn thread_counts_are_bounded() {
        assert_eq!(thread_pool(Some(0)).unwrap_err().to_string(), "--threads: must be in 1..=1024, found 0");
        assert!(thread_pool(Some(1_000_000)).is_err());
        assert!(thread_pool(None).unwrap().is_none());
        let pool = thread_pool(Some(3)).unwrap().unwrap();
        assert_eq!(run_in(Some(&pool), rayon::current_num_threads), 3);
    }

    #[test]
    fn text_numbers_have_six_significant_digits() {
        assert_eq!(text_number(1.599_999_9), "1.6");
        assert_eq!(text_number(0.992_157), "0.992157");
        assert_eq!(text_number(-0.394_055_22), "-0.394055");
        assert_eq!(text_number(27.8974), "27.8974");
        assert_eq!(text_number(36144.0), "36144");
        assert_eq!(text_number(1234567.0), "1234567");
        assert_eq!(text_number(0.000_012_5), "0.0000125");
        assert_eq!(text_number(-0.0), "0");
        assert_eq!(text_number(f32::INFINITY), "inf");
        assert_eq!(text_vec3(Vec3::new(0.0, 1.0, -2.5)), "(0, 1, -2.5)");
    }

    #[test]
    fn json_numbers_are_shortest_decimals() {
        assert_eq!(json_number(0.1).to_string(), "0.1");
        assert_eq!(json_number(27.8974).to_string(), "27.8974");
        assert_eq!(json_number(f32::INFINITY), serde_json::Value::Null);
        assert_eq!(json_vec3(Vec3::new(1.0, -0.5, 0.0)).to_string(), "[1.0,-0.5,0.0]");
    }
}
