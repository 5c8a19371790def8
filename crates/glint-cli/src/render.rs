//! `glint render`: one picture, and the AOVs asked for, written atomically.
//!
//! Everything that can be checked without rendering (flags, the output's
//! extension and directory, the scene file) is checked first, so that a
//! mistake costs no render time and leaves no file behind.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use glint::output::{aov_path, check_destination, write_aov, write_color};
use glint::{Aov, AovSet, Error, RenderOptions, Result};

use crate::common::{
    load_any, parse_view, print_stderr, run_in, thread_pool, warn_depth, EncodingArg, MemoryLimit, SceneOverrides,
};
use crate::diagnose::diagnose;

/// `--aov`: an extra per-pixel output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AovArg {
    /// Eye-space depth (-z_eye); infinite where empty.
    Depth,
    /// World-space unit normal.
    Normal,
    /// Coverage times opacity.
    Alpha,
    /// Index of the visible object; -1 where empty.
    #[value(name = "object_id")]
    ObjectId,
    /// The emission term.
    Emission,
    /// The ambient terms.
    Ambient,
    /// The diffuse terms.
    Diffuse,
    /// The specular terms.
    Specular,
    /// The mean visibility of the lights that cast shadows (1 lit, 0 shadowed).
    Shadow,
    /// All of the above.
    All,
}

impl AovArg {
    fn set(self) -> AovSet {
        match self {
            AovArg::Depth => AovSet::NONE.with(Aov::Depth),
            AovArg::Normal => AovSet::NONE.with(Aov::Normal),
            AovArg::Alpha => AovSet::NONE.with(Aov::Alpha),
            AovArg::ObjectId => AovSet::NONE.with(Aov::ObjectId),
            AovArg::Emission => AovSet::NONE.with(Aov::Emission),
            AovArg::Ambient => AovSet::NONE.with(Aov::Ambient),
            AovArg::Diffuse => AovSet::NONE.with(Aov::Diffuse),
            AovArg::Specular => AovSet::NONE.with(Aov::Specular),
            AovArg::Shadow => AovSet::NONE.with(Aov::Shadow),
            AovArg::All => AovSet::ALL,
        }
    }
}

/// The arguments of `glint render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scene file (.toml or .json), or a mesh file (.obj .ply .stl .gltf .glb) to frame and light [default: the built-in demo scene]
    #[arg(value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// For a mesh file: frame it from AZIMUTH,ELEVATION degrees (azimuth from +z towards +x, elevation above the xz plane) instead of its own camera [default: the file's camera, else 30,20]
    #[arg(long, value_name = "AZIMUTH,ELEVATION", value_parser = parse_view, allow_hyphen_values = true)]
    pub view: Option<(f32, f32)>,
    /// Output picture: .png (8-bit RGBA), .exr or .npy (32-bit float RGBA)
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    pub out: PathBuf,
    /// Scene fields to replace.
    #[command(flatten)]
    pub overrides: SceneOverrides,
    /// Colour encoding: clamped linear or sRGB [default: the scene's]
    #[arg(long, value_enum, value_name = "ENCODING")]
    pub output: Option<EncodingArg>,
    /// Worker threads, 1..=1024 [default: one per core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Extra outputs, comma-separated, each written to NAME.aov.EXT beside OUT [default: none]
    #[arg(long = "aov", value_enum, value_delimiter = ',', value_name = "AOV,...")]
    pub aovs: Vec<AovArg>,
    /// The memory budget.
    #[command(flatten)]
    pub memory: MemoryLimit,
}

/// Run `glint render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    args.overrides.check()?;
    let budget = args.memory.budget()?;
    let pool = thread_pool(args.threads)?;
    check_destination(&args.out)?;
    let requested: AovSet = args.aovs.iter().flat_map(|arg| arg.set().iter()).collect();
    for aov in requested.iter() {
        let path = aov_path(&args.out, aov);
        check_destination(&path)?;
        if path == args.out {
            return Err(Error::field(
                "--aov",
                format!("the {} AOV would overwrite {}; name the output differently", aov.name(), args.out.display()),
            ));
        }
    }

    let loaded = load_any(args.scene.as_deref(), &budget, args.view)?;
    if let Some(summary) = &loaded.summary {
        print_stderr(&format!("glint: {summary}"));
    }
    let mut scene = loaded.scene;
    args.overrides.apply(&mut scene);
    if let Some(encoding) = args.output {
        scene.image.output = encoding.0;
    }

    // Only the AOVs written are computed: without them a render takes the
    // one-pass path that `glint bench` times. The diagnostics ask for the
    // alpha AOV (a second render) only in the rare case the colour alone
    // cannot tell them which pixels are covered.
    let options = RenderOptions { aovs: requested, budget };
    warn_depth(&scene);
    let start = Instant::now();
    let frame = run_in(pool.as_ref(), || glint::render(&scene, &options))?;
    let elapsed = start.elapsed();

    for aov in requested.iter() {
        write_aov(&aov_path(&args.out, aov), &frame, aov)?;
    }
    write_color(&args.out, &frame)?;

    let aov_note = match requested.iter().count() {
        0 => String::new(),
        1 => " and 1 AOV beside it".to_string(),
        n => format!(" and {n} AOVs beside it"),
    };
    print_stderr(&format!(
        "wrote {}{aov_note} ({}x{}, {} triangles, {:.1} ms)",
        args.out.display(),
        frame.width,
        frame.height,
        scene.triangle_count(),
        elapsed.as_secs_f64() * 1e3
    ));
    let alpha = || {
        let options = RenderOptions { aovs: AovSet::NONE.with(Aov::Alpha), budget };
        let frame = run_in(pool.as_ref(), || glint::render(&scene, &options)).ok()?;
        frame.aovs.into_iter().find(|buffer| buffer.aov == Aov::Alpha).map(|buffer| buffer.data)
    };
    for warning in diagnose(&scene, &frame, alpha) {
        print_stderr(&format!("glint: warning: {warning}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aov_all_expands_and_names_parse() {
        assert_eq!(AovArg::All.set(), AovSet::ALL);
        assert_eq!(AovArg::from_str("object_id", false), Ok(AovArg::ObjectId));
        // Every AOV has a flag value of the same name as the library's.
        for aov in Aov::ALL {
            let arg = AovArg::from_str(aov.name(), false).unwrap();
            assert_eq!(arg.set().iter().collect::<Vec<_>>(), vec![aov]);
        }
    }
}
