//! `glint`: render scenes of the classic shading pipeline from the command
//! line.
//!
//! Design rule: every failure is one line on stderr, `glint: error: ...`,
//! naming the file, line or flag to fix, with exit status 2 (the status clap
//! uses for usage errors), and no output file is left behind. Nothing here
//! unwraps user input.

mod bench;
mod brdf;
mod common;
mod dataset;
mod diagnose;
mod info;
mod materials;
mod mesh;
mod render;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::common::print_stderr;

/// Exit status for any error, the same as clap's for usage errors.
const ERROR_STATUS: u8 = 2;

const EXAMPLES: &str = "\
Examples:
  glint render -o demo.png                          the built-in demo scene
  glint render scene.toml -o out.exr --aov depth,normal
  glint render scene.toml -o out.png --width 320 --height 240 --interpolation gouraud
  glint bench scene.toml --frames 20 --threads 4
  glint info scene.toml --json
  glint materials
  glint mesh teapot --subdivisions 16 -o teapot.obj
  glint dataset models/ -o dataset --views 24 --size 512 --passes rgb,depth,normal,mask";

/// A headless CPU renderer of the classic shading pipeline: Blinn-Phong,
/// OpenGL's lights and materials, z-buffer rasterization.
#[derive(Debug, Parser)]
#[command(name = "glint", version, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render a scene to a PNG, EXR or NPY picture, optionally with AOVs.
    ///
    /// Flags replace the scene's fields. Each AOV goes to NAME.aov.EXT in the
    /// directory of OUT (e.g. renders/depth.aov.png); PNG AOVs are for
    /// viewing, EXR and NPY keep the exact values. Files are replaced
    /// atomically. Prints one line to stderr, plus warnings that explain an
    /// empty or black picture.
    Render(render::RenderArgs),
    /// Time repeated renders of a scene; prints one JSON line.
    ///
    /// Loads and prepares the scene once (not timed), renders one warm-up
    /// frame, then times FRAMES renders of the prepared scene. The JSON line
    /// has the scene, its size and settings, the thread count and
    /// ms_median, ms_min, ms_mean, ms_max, every frame's time (frames_ms),
    /// the time preparing the scene took (prepare_ms, not in the frames),
    /// the median of each stage, and what became of the triangles.
    Bench(bench::BenchArgs),
    /// Describe a scene: image, shading, camera, objects, lights.
    ///
    /// Each object with its vertex and triangle counts, world-space bounds
    /// and materials; each light with its parameters.
    Info(info::InfoArgs),
    /// List the named material presets a scene file may use.
    Materials(materials::MaterialsArgs),
    /// Write a built-in shape (the mesh a scene's `shape` gets) as an OBJ file.
    ///
    /// The same generator, defaults and limits as the scene file's shapes;
    /// a flag the shape does not take is an error. The file has `v`, `vn`
    /// and `f a//a b//b c//c` lines, numbers in the shortest form that reads
    /// back to the same 32-bit float, and is replaced atomically.
    Mesh(mesh::MeshArgs),
    /// Draw the BRDF view of a material: f_r with the light held fixed.
    ///
    /// One sheet of four panels: the polar plot of f_r in the plane of
    /// incidence (one curve per colour channel, circles at quarters of the
    /// largest value; the light solid, its mirror direction dashed), the
    /// lobe in 3D (every outgoing direction at radius f_r, rendered by glint
    /// over the surface's disc, the light as a rod), a sphere of the material
    /// lit from the same angle, and the directional albedo against the angle
    /// of incidence (0 to 90 degrees across, grid lines at quarters of 1).
    /// --json and --npy give the numbers.
    Brdf(brdf::BrdfArgs),
    /// Render many objects from many views into a dataset, resumably.
    ///
    /// Each object (normalised to the unit sphere by its bounds) gets OUT/ID/
    /// with images/, depth/, normals/, masks/ (one file per view) and the
    /// camera files (transforms.json, cameras_opencv.json, sparse/0/*.txt).
    /// A rerun skips what is complete; a bad object is reported in one line
    /// and the run goes on (exit 2 at the end). See docs/dataset.md.
    Dataset(Box<dataset::DatasetArgs>),
}

/// Run the command: its exit status, or the error to print.
fn run(command: &Command) -> glint::Result<ExitCode> {
    let ok = |result: glint::Result<()>| result.map(|()| ExitCode::SUCCESS);
    match command {
        Command::Render(args) => ok(render::run(args)),
        Command::Bench(args) => ok(bench::run(args)),
        Command::Info(args) => ok(info::run(args)),
        Command::Materials(args) => ok(materials::run(args)),
        Command::Mesh(args) => ok(mesh::run(args)),
        Command::Brdf(args) => ok(brdf::run(args)),
        // Failed objects were reported one line each; the status says so.
        Command::Dataset(args) => {
            dataset::run(args).map(|all_done| if all_done { ExitCode::SUCCESS } else { ExitCode::from(ERROR_STATUS) })
        }
    }
}

/// The error as exactly one line, whatever a library's message contains.
pub(crate) fn one_line(error: &glint::Error) -> String {
    let text = error.to_string();
    let parts: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    parts.join(" ")
}

fn main() -> ExitCode {
    // A `GLINT_CPU` this machine cannot honour is a usage error.
    if let Err(message) = glint::Cpu::from_env() {
        print_stderr(&format!("glint: error: {message}"));
        return ExitCode::from(ERROR_STATUS);
    }
    // Help and version exit 0 here, usage errors 2.
    let cli = Cli::try_parse().unwrap_or_else(|err| err.exit());
    match run(&cli.command) {
        Ok(code) => code,
        Err(error) => {
            print_stderr(&format!("glint: error: {}", one_line(&error)));
            ExitCode::from(ERROR_STATUS)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }

    #[test]
    fn multi_line_messages_become_one_line() {
        let error = glint::Error::field("scene", "first\n  second\n\nthird");
        assert_eq!(one_line(&error), "scene: first second third");
    }
}
