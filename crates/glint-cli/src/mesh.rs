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
use std::sync::OnceLock;

use clap::builder::PossibleValue;
use clap::{Args, ValueEnum};
use glint::mesh::builtin::{check_parameter, ParameterValue, Shape, ShapeKind, ShapeParameter};
use glint::mesh::{obj, Mesh};
use glint::{EnumNames, Error, Result};

use crate::common::print_stderr;

/// A built-in shape, named as the registry names it ([`ShapeKind`]): the
/// values `glint mesh` takes, and their help, come from the registry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShapeArg(pub ShapeKind);

impl ValueEnum for ShapeArg {
    fn value_variants<'a>() -> &'a [Self] {
        static VARIANTS: OnceLock<Vec<ShapeArg>> = OnceLock::new();
        VARIANTS.get_or_init(|| ShapeKind::NAMES.iter().map(|&(_, kind)| ShapeArg(kind)).collect())
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let flags: Vec<String> = self.0.parameters().iter().map(|(p, _, _)| flag(*p)).collect();
        Some(PossibleValue::new(self.0.name()).help(flags.join(" ")))
    }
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

/// The flag of a shape parameter: `--major-radius` for `major_radius`.
fn flag(parameter: ShapeParameter) -> String {
    format!("--{}", parameter.name().replace('_', "-"))
}

impl MeshArgs {
    /// The parameters given as flags, with their values.
    fn given(&self) -> Vec<(ShapeParameter, ParameterValue)> {
        use ParameterValue::{Count, Length};
        use ShapeParameter::*;
        let flags = [
            (Radius, self.radius.map(Length)),
            (Segments, self.segments.map(Count)),
            (Rings, self.rings.map(Count)),
            (Subdivisions, self.subdivisions.map(Count)),
            (Size, self.size.map(Length)),
            (MajorRadius, self.major_radius.map(Length)),
            (MinorRadius, self.minor_radius.map(Length)),
            (MajorSegments, self.major_segments.map(Count)),
            (MinorSegments, self.minor_segments.map(Count)),
            (Height, self.height.map(Length)),
        ];
        flags.into_iter().filter_map(|(p, v)| v.map(|v| (p, v))).collect()
    }

    /// The mesh the flags describe, every flag checked first against the
    /// shape registry ([`glint::mesh::builtin`]).
    pub fn build(&self) -> Result<Mesh> {
        let kind = self.shape.0;
        let given = self.given();
        if let Some(&(parameter, _)) = given.iter().find(|(p, _)| !kind.has(*p)) {
            let own: Vec<String> = kind.parameters().iter().map(|(p, _, _)| flag(*p)).collect();
            return Err(Error::field(
                flag(parameter),
                format!("a {kind} has no such parameter (its parameters: {})", own.join(", ")),
            ));
        }
        for &(parameter, range, _) in kind.parameters() {
            if let Some(&(_, value)) = given.iter().find(|(p, _)| *p == parameter) {
                check_parameter(range, value).map_err(|message| Error::field(flag(parameter), message))?;
            }
        }
        let shape = Shape::new(kind, &given);
        if let Err(err) = shape.validate() {
            return Err(match (err, shape) {
                (Error::Field { .. }, Shape::Torus { major_radius, minor_radius, .. }) => Error::field(
                    flag(ShapeParameter::MinorRadius),
                    format!("must be less than the major radius {major_radius}, found {minor_radius}"),
                ),
                (Error::Field { field, message, .. }, _) => {
                    let name = ShapeParameter::from_name(&field).map_or(field, flag);
                    Error::field(name, message)
                }
                (other, _) => other,
            });
        }
        Ok(shape.build())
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
        args.shape.0.name(),
        mesh.positions.len(),
        mesh.triangle_count()
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_arguments_are_the_registry_with_their_parameters() {
        let args = ShapeArg::value_variants();
        assert_eq!(args.len(), ShapeKind::NAMES.len());
        for arg in args {
            let value = arg.to_possible_value().expect("a value");
            assert_eq!(ShapeKind::from_name(value.get_name()), Some(arg.0));
            let help = value.get_help().map(|h| h.to_string()).unwrap_or_default();
            for (parameter, _, _) in arg.0.parameters() {
                assert!(help.contains(&flag(*parameter)), "{}: {help}", value.get_name());
            }
        }
        let torus = ShapeArg(ShapeKind::Torus).to_possible_value().and_then(|v| v.get_help().map(|h| h.to_string()));
        assert_eq!(torus.as_deref(), Some("--major-radius --minor-radius --major-segments --minor-segments"));
    }
}
