//! `glint mesh`: a built-in shape written as an OBJ file.
//!
//! The mesh is exactly the one a scene's `shape = "..."` object gets (the
//! same generator, the same defaults and limits as `docs/scene-format.md`),
//! so that another renderer can be handed glint's own triangles: the
//! conformance suite draws glint's teapot with Mesa this way.
//!
//! Design rule, as for every subcommand: the flags are checked before any
//! work is done, each error names its flag, and the file is written whole or
//! not at all.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use glint::mesh::{obj, shapes, teapot, Mesh};
use glint::{Error, Result};

use crate::common::print_stderr;

/// The built-in shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShapeArg {
    /// Latitude-longitude sphere, poles on y (--radius --segments --rings).
    Sphere,
    /// Subdivided icosahedron (--radius --subdivisions).
    Icosphere,
    /// Cube centred at the origin (--size).
    Cube,
    /// Square in the XZ plane facing +y (--size --subdivisions).
    Plane,
    /// Torus around y (--major-radius --minor-radius --major-segments --minor-segments).
    Torus,
    /// Capped cylinder, axis y (--radius --height --segments).
    Cylinder,
    /// Newell's Utah teapot, 3.15 tall, on y = 0 (--subdivisions).
    Teapot,
}

/// The arguments of `glint mesh`.
#[derive(Debug, Args)]
pub struct MeshArgs {
    /// The shape to write
    #[arg(value_enum, value_name = "SHAPE")]
    pub shape: ShapeArg,
    /// Output OBJ file (v, vn, f a//a b//b c//c)
    #[arg(short = 'o', long = "out", value_name = "OUT.obj")]
    pub out: PathBuf,
    /// sphere, icosphere, cylinder: the radius, > 0 [default: 1, cylinder 0.5]
    #[arg(long, value_name = "R")]
    pub radius: Option<f32>,
    /// sphere, cylinder: divisions around y, 3..=2048 [default: 64]
    #[arg(long, value_name = "N")]
    pub segments: Option<u32>,
    /// sphere: divisions from pole to pole, 2..=2048 [default: 32]
    #[arg(long, value_name = "N")]
    pub rings: Option<u32>,
    /// icosphere 0..=8 [default: 3], plane 1..=2048 [default: 1], teapot 1..=128 per patch side [default: 8]
    #[arg(long, value_name = "N")]
    pub subdivisions: Option<u32>,
    /// cube, plane: the edge length, > 0 [default: cube 1, plane 2]
    #[arg(long, value_name = "S")]
    pub size: Option<f32>,
    /// torus: the radius of the ring, > 0 and > --minor-radius [default: 1]
    #[arg(long, value_name = "R")]
    pub major_radius: Option<f32>,
    /// torus: the radius of the tube, > 0 [default: 0.25]
    #[arg(long, value_name = "R")]
    pub minor_radius: Option<f32>,
    /// torus: divisions around the ring, 3..=2048 [default: 64]
    #[arg(long, value_name = "N")]
    pub major_segments: Option<u32>,
    /// torus: divisions around the tube, 3..=2048 [default: 32]
    #[arg(long, value_name = "N")]
    pub minor_segments: Option<u32>,
    /// cylinder: the length along y, > 0 [default: 1]
    #[arg(long, value_name = "H")]
    pub height: Option<f32>,
}

impl ShapeArg {
    /// The name scene files use.
    fn name(self) -> &'static str {
        match self {
            ShapeArg::Sphere => "sphere",
            ShapeArg::Icosphere => "icosphere",
            ShapeArg::Cube => "cube",
            ShapeArg::Plane => "plane",
            ShapeArg::Torus => "torus",
            ShapeArg::Cylinder => "cylinder",
            ShapeArg::Teapot => "teapot",
        }
    }

    /// The flags this shape takes.
    fn parameters(self) -> &'static [&'static str] {
        match self {
            ShapeArg::Sphere => &["--radius", "--segments", "--rings"],
            ShapeArg::Icosphere => &["--radius", "--subdivisions"],
            ShapeArg::Cube => &["--size"],
            ShapeArg::Plane => &["--size", "--subdivisions"],
            ShapeArg::Torus => &["--major-radius", "--minor-radius", "--major-segments", "--minor-segments"],
            ShapeArg::Cylinder => &["--radius", "--height", "--segments"],
            ShapeArg::Teapot => &["--subdivisions"],
        }
    }
}

/// A length flag: its value when given, else `default`; finite and > 0.
fn length(flag: &str, value: Option<f32>, default: f32) -> Result<f32> {
    match value {
        None => Ok(default),
        Some(v) if v.is_finite() && v > 0.0 => Ok(v),
        Some(v) => Err(Error::field(flag, format!("must be a finite number > 0, found {v}"))),
    }
}

/// A count flag: its value when given, else `default`; in `low..=high`.
fn count(flag: &str, value: Option<u32>, default: u32, low: u32, high: u32) -> Result<u32> {
    match value {
        None => Ok(default),
        Some(n) if (low..=high).contains(&n) => Ok(n),
        Some(n) => Err(Error::field(flag, format!("must be in {low}..={high}, found {n}"))),
    }
}

impl MeshArgs {
    /// The flags given, by name.
    fn given(&self) -> Vec<&'static str> {
        let flags = [
            ("--radius", self.radius.is_some()),
            ("--segments", self.segments.is_some()),
            ("--rings", self.rings.is_some()),
            ("--subdivisions", self.subdivisions.is_some()),
            ("--size", self.size.is_some()),
            ("--major-radius", self.major_radius.is_some()),
            ("--minor-radius", self.minor_radius.is_some()),
            ("--major-segments", self.major_segments.is_some()),
            ("--minor-segments", self.minor_segments.is_some()),
            ("--height", self.height.is_some()),
        ];
        flags.iter().filter(|(_, given)| *given).map(|(flag, _)| *flag).collect()
    }

    /// The mesh the flags describe, every flag checked first.
    pub fn build(&self) -> Result<Mesh> {
        let shape = self.shape;
        let own = shape.parameters();
        if let Some(flag) = self.given().into_iter().find(|flag| !own.contains(flag)) {
            return Err(Error::field(
                flag,
                format!("a {} has no such parameter (its parameters: {})", shape.name(), own.join(", ")),
            ));
        }
        let segments = shapes::MAX_SEGMENTS;
        Ok(match shape {
            ShapeArg::Sphere => shapes::uv_sphere(
                length("--radius", self.radius, 1.0)?,
                count("--segments", self.segments, 64, 3, segments)?,
                count("--rings", self.rings, 32, 2, segments)?,
            ),
            ShapeArg::Icosphere => shapes::icosphere(
                length("--radius", self.radius, 1.0)?,
                count("--subdivisions", self.subdivisions, 3, 0, shapes::MAX_ICOSPHERE_SUBDIVISIONS)?,
            ),
            ShapeArg::Cube => shapes::cube(length("--size", self.size, 1.0)?),
            ShapeArg::Plane => shapes::plane(
                length("--size", self.size, 2.0)?,
                count("--subdivisions", self.subdivisions, 1, 1, segments)?,
            ),
            ShapeArg::Torus => {
                let major = length("--major-radius", self.major_radius, 1.0)?;
                let minor = length("--minor-radius", self.minor_radius, 0.25)?;
                if minor >= major {
                    return Err(Error::field(
                        "--minor-radius",
                        format!("must be less than the major radius {major}, found {minor}"),
                    ));
                }
                shapes::torus(
                    major,
                    minor,
                    count("--major-segments", self.major_segments, 64, 3, segments)?,
                    count("--minor-segments", self.minor_segments, 32, 3, segments)?,
                )
            }
            ShapeArg::Cylinder => shapes::cylinder(
                length("--radius", self.radius, 0.5)?,
                length("--height", self.height, 1.0)?,
                count("--segments", self.segments, 64, 3, segments)?,
            ),
            ShapeArg::Teapot => {
                teapot::teapot(count("--subdivisions", self.subdivisions, 8, 1, teapot::MAX_TEAPOT_SUBDIVISIONS)?)
            }
        })
    }
}

/// Run `glint mesh`.
pub fn run(args: &MeshArgs) -> Result<()> {
    let extension = args.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if extension.as_deref() != Some("obj") {
        return Err(Error::Field {
            path: Some(args.out.clone()),
            field: "--out".into(),
            message: "the mesh is written as OBJ: the file name must end in .obj".into(),
        });
    }
    if args.out.is_dir() {
        return Err(Error::Io { path: args.out.clone(), message: "is a directory".into() });
    }
    let mesh = args.build()?;
    obj::write(&args.out, &mesh)?;
    print_stderr(&format!(
        "wrote {}: {}, {} vertices, {} triangles",
        args.out.display(),
        args.shape.name(),
        mesh.positions.len(),
        mesh.triangle_count()
    ));
    Ok(())
}
