//! The registry of built-in shapes: their kinds, parameters, defaults and
//! limits, in one place. The scene file's `shape = "..."` objects, `glint
//! mesh` and Python's `Mesh.sphere(...)` all read it; each front end only
//! spells the parameter its own way (`radius`, `--radius`) and writes its
//! own messages. The generators themselves are in [`shapes`] and [`teapot`].

use std::fmt;

use super::{shapes, teapot, Mesh};
use crate::error::{Error, Result};
use crate::names::{enum_names, EnumNames};

/// The most triangles one built-in shape may have; a larger request is an
/// error rather than an attempt to allocate it.
pub const MAX_SHAPE_TRIANGLES: u64 = 50_000_000;

/// The kinds of built-in shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeKind {
    /// Latitude-longitude sphere, poles on y.
    Sphere,
    /// Subdivided icosahedron.
    Icosphere,
    /// Cube centred at the origin.
    Cube,
    /// Square in the XZ plane, facing +y.
    Plane,
    /// Torus around y.
    Torus,
    /// Capped cylinder, axis y, centred.
    Cylinder,
    /// Newell's teapot, 3.15 tall, standing on y = 0, spout towards +x.
    Teapot,
}

/// A parameter of some built-in shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeParameter {
    /// Sphere, icosphere, cylinder: the radius.
    Radius,
    /// Sphere, cylinder: divisions around y.
    Segments,
    /// Sphere: divisions from pole to pole.
    Rings,
    /// Icosphere: levels; plane: cells per side; teapot: per patch side.
    Subdivisions,
    /// Cube, plane: the edge length.
    Size,
    /// Torus: the radius of the ring.
    MajorRadius,
    /// Torus: the radius of the tube.
    MinorRadius,
    /// Torus: divisions around the ring.
    MajorSegments,
    /// Torus: divisions around the tube.
    MinorSegments,
    /// Cylinder: the length along y.
    Height,
}

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterRange {
    /// A finite length > 0.
    Length,
    /// An integer count in `low..=high`.
    Count {
        /// The smallest allowed.
        low: u32,
        /// The largest allowed.
        high: u32,
    },
}

/// One parameter's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParameterValue {
    /// A length.
    Length(f32),
    /// A count.
    Count(u32),
}

impl fmt::Display for ParameterValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParameterValue::Length(v) => write!(f, "{v}"),
            ParameterValue::Count(n) => write!(f, "{n}"),
        }
    }
}

enum_names!(ShapeKind {
    "sphere" => ShapeKind::Sphere,
    "icosphere" => ShapeKind::Icosphere,
    "cube" => ShapeKind::Cube,
    "plane" => ShapeKind::Plane,
    "torus" => ShapeKind::Torus,
    "cylinder" => ShapeKind::Cylinder,
    "teapot" => ShapeKind::Teapot,
});

enum_names!(ShapeParameter {
    "radius" => ShapeParameter::Radius,
    "segments" => ShapeParameter::Segments,
    "rings" => ShapeParameter::Rings,
    "subdivisions" => ShapeParameter::Subdivisions,
    "size" => ShapeParameter::Size,
    "major_radius" => ShapeParameter::MajorRadius,
    "minor_radius" => ShapeParameter::MinorRadius,
    "major_segments" => ShapeParameter::MajorSegments,
    "minor_segments" => ShapeParameter::MinorSegments,
    "height" => ShapeParameter::Height,
});

const fn count(low: u32, high: u32) -> ParameterRange {
    ParameterRange::Count { low, high }
}

/// Segments around an axis: the generators' limits.
const SEGMENTS: ParameterRange = count(3, shapes::MAX_SEGMENTS);
const RINGS: ParameterRange = count(2, shapes::MAX_SEGMENTS);
const ICOSPHERE_LEVELS: ParameterRange = count(0, shapes::MAX_ICOSPHERE_SUBDIVISIONS);
const PLANE_CELLS: ParameterRange = count(1, shapes::MAX_SEGMENTS);
const TEAPOT_SUBDIVISIONS: ParameterRange = count(1, teapot::MAX_TEAPOT_SUBDIVISIONS);

impl ShapeKind {
    /// The parameters of this kind, with their range and default, in the
    /// order the documentation lists them.
    pub fn parameters(self) -> &'static [(ShapeParameter, ParameterRange, ParameterValue)] {
        use ParameterRange::Length as L;
        use ParameterValue::{Count as C, Length as F};
        use ShapeParameter::*;
        match self {
            ShapeKind::Sphere => &[(Radius, L, F(1.0)), (Segments, SEGMENTS, C(64)), (Rings, RINGS, C(32))],
            ShapeKind::Icosphere => &[(Radius, L, F(1.0)), (Subdivisions, ICOSPHERE_LEVELS, C(3))],
            ShapeKind::Cube => &[(Size, L, F(1.0))],
            ShapeKind::Plane => &[(Size, L, F(2.0)), (Subdivisions, PLANE_CELLS, C(1))],
            ShapeKind::Torus => &[
                (MajorRadius, L, F(1.0)),
                (MinorRadius, L, F(0.25)),
                (MajorSegments, SEGMENTS, C(64)),
                (MinorSegments, SEGMENTS, C(32)),
            ],
            ShapeKind::Cylinder => &[(Radius, L, F(0.5)), (Height, L, F(1.0)), (Segments, SEGMENTS, C(64))],
            ShapeKind::Teapot => &[(Subdivisions, TEAPOT_SUBDIVISIONS, C(8))],
        }
    }

    /// Whether this kind has `parameter`.
    pub fn has(self, parameter: ShapeParameter) -> bool {
        self.parameters().iter().any(|(p, _, _)| *p == parameter)
    }

    /// The range of `parameter` for this kind; `None` when it has none.
    pub fn range(self, parameter: ShapeParameter) -> Option<ParameterRange> {
        self.parameters().iter().find(|(p, _, _)| *p == parameter).map(|(_, r, _)| *r)
    }

    /// The default of `parameter` for this kind; `None` when it has none.
    pub fn default_value(self, parameter: ShapeParameter) -> Option<ParameterValue> {
        self.parameters().iter().find(|(p, _, _)| *p == parameter).map(|(_, _, d)| *d)
    }
}

impl ShapeParameter {
    /// The values the parameter takes for any shape that has it: for a
    /// count, the union of the shapes' ranges (used before the shape is
    /// known); `None` for a name no shape uses.
    pub fn widest_range(self) -> Option<ParameterRange> {
        let mut out: Option<ParameterRange> = None;
        for &(_, kind) in ShapeKind::NAMES {
            out = match (out, kind.range(self)) {
                (None, r) | (r, None) => r,
                (Some(ParameterRange::Count { low: a, high: b }), Some(ParameterRange::Count { low: c, high: d })) => {
                    Some(count(a.min(c), b.max(d)))
                }
                (Some(r), Some(_)) => Some(r),
            };
        }
        out
    }
}

/// A parameter's value checked against `range`: `Err` with a message
/// (`must be in 3..=2048, found 2`) that the caller prefixes with the name.
pub fn check_parameter(range: ParameterRange, value: ParameterValue) -> std::result::Result<(), String> {
    match (range, value) {
        (ParameterRange::Length, ParameterValue::Length(v)) if v.is_finite() && v > 0.0 => Ok(()),
        (ParameterRange::Length, ParameterValue::Length(v)) => Err(format!("must be a finite number > 0, found {v}")),
        (ParameterRange::Count { low, high }, ParameterValue::Count(n)) if (low..=high).contains(&n) => Ok(()),
        (ParameterRange::Count { low, high }, ParameterValue::Count(n)) => {
            Err(format!("must be in {low}..={high}, found {n}"))
        }
        (ParameterRange::Length, ParameterValue::Count(_)) => Err("must be a number".to_string()),
        (ParameterRange::Count { .. }, ParameterValue::Length(_)) => Err("must be an integer".to_string()),
    }
}

/// A built-in shape with every parameter: what `shape = "..."` and its
/// parameters, `glint mesh SHAPE --flags` or `Mesh.sphere(...)` ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// See [`shapes::uv_sphere`].
    Sphere {
        /// > 0.
        radius: f32,
        /// Divisions around y.
        segments: u32,
        /// Divisions from pole to pole.
        rings: u32,
    },
    /// See [`shapes::icosphere`].
    Icosphere {
        /// > 0.
        radius: f32,
        /// Subdivision levels.
        subdivisions: u32,
    },
    /// See [`shapes::cube`].
    Cube {
        /// Edge length.
        size: f32,
    },
    /// See [`shapes::plane`].
    Plane {
        /// Edge length.
        size: f32,
        /// Cells per side.
        subdivisions: u32,
    },
    /// See [`shapes::torus`].
    Torus {
        /// Radius of the ring, > `minor_radius`.
        major_radius: f32,
        /// Radius of the tube.
        minor_radius: f32,
        /// Divisions around the ring.
        major_segments: u32,
        /// Divisions around the tube.
        minor_segments: u32,
    },
    /// See [`shapes::cylinder`].
    Cylinder {
        /// > 0.
        radius: f32,
        /// Length along y.
        height: f32,
        /// Divisions around y.
        segments: u32,
    },
    /// See [`teapot::teapot`].
    Teapot {
        /// Per patch side.
        subdivisions: u32,
    },
}

impl Shape {
    /// The shape of `kind` with the parameters `given` (by name; a name the
    /// kind does not have is ignored: check with [`ShapeKind::has`] first)
    /// and the registry's defaults for the rest. Not checked: see
    /// [`Shape::validate`].
    pub fn new(kind: ShapeKind, given: &[(ShapeParameter, ParameterValue)]) -> Shape {
        let value = |p: ShapeParameter| {
            given.iter().rev().find(|(q, _)| *q == p).map(|(_, v)| *v).or_else(|| kind.default_value(p))
        };
        let length = |p| match value(p) {
            Some(ParameterValue::Length(v)) => v,
            Some(ParameterValue::Count(n)) => n as f32,
            None => 0.0,
        };
        let count = |p| match value(p) {
            Some(ParameterValue::Count(n)) => n,
            // Not a count: 0 is outside every count's range, so that
            // `validate` refuses it.
            Some(ParameterValue::Length(_)) | None => 0,
        };
        use ShapeParameter::*;
        match kind {
            ShapeKind::Sphere => {
                Shape::Sphere { radius: length(Radius), segments: count(Segments), rings: count(Rings) }
            }
            ShapeKind::Icosphere => Shape::Icosphere { radius: length(Radius), subdivisions: count(Subdivisions) },
            ShapeKind::Cube => Shape::Cube { size: length(Size) },
            ShapeKind::Plane => Shape::Plane { size: length(Size), subdivisions: count(Subdivisions) },
            ShapeKind::Torus => Shape::Torus {
                major_radius: length(MajorRadius),
                minor_radius: length(MinorRadius),
                major_segments: count(MajorSegments),
                minor_segments: count(MinorSegments),
            },
            ShapeKind::Cylinder => {
                Shape::Cylinder { radius: length(Radius), height: length(Height), segments: count(Segments) }
            }
            ShapeKind::Teapot => Shape::Teapot { subdivisions: count(Subdivisions) },
        }
    }

    /// The kind of shape.
    pub fn kind(&self) -> ShapeKind {
        match self {
            Shape::Sphere { .. } => ShapeKind::Sphere,
            Shape::Icosphere { .. } => ShapeKind::Icosphere,
            Shape::Cube { .. } => ShapeKind::Cube,
            Shape::Plane { .. } => ShapeKind::Plane,
            Shape::Torus { .. } => ShapeKind::Torus,
            Shape::Cylinder { .. } => ShapeKind::Cylinder,
            Shape::Teapot { .. } => ShapeKind::Teapot,
        }
    }

    /// Every parameter with its value, in the registry's order.
    pub fn parameters(&self) -> Vec<(ShapeParameter, ParameterValue)> {
        use ParameterValue::{Count as C, Length as F};
        use ShapeParameter::*;
        match *self {
            Shape::Sphere { radius, segments, rings } => {
                vec![(Radius, F(radius)), (Segments, C(segments)), (Rings, C(rings))]
            }
            Shape::Icosphere { radius, subdivisions } => vec![(Radius, F(radius)), (Subdivisions, C(subdivisions))],
            Shape::Cube { size } => vec![(Size, F(size))],
            Shape::Plane { size, subdivisions } => vec![(Size, F(size)), (Subdivisions, C(subdivisions))],
            Shape::Torus { major_radius, minor_radius, major_segments, minor_segments } => vec![
                (MajorRadius, F(major_radius)),
                (MinorRadius, F(minor_radius)),
                (MajorSegments, C(major_segments)),
                (MinorSegments, C(minor_segments)),
            ],
            Shape::Cylinder { radius, height, segments } => {
                vec![(Radius, F(radius)), (Height, F(height)), (Segments, C(segments))]
            }
            Shape::Teapot { subdivisions } => vec![(Subdivisions, C(subdivisions))],
        }
    }

    /// Check every parameter against the registry, the torus's radii
    /// against each other and the triangle count against
    /// [`MAX_SHAPE_TRIANGLES`]. Errors name the parameter (`minor_radius`);
    /// front ends spell it their way.
    pub fn validate(&self) -> Result<()> {
        let kind = self.kind();
        for (parameter, value) in self.parameters() {
            if let Some(range) = kind.range(parameter) {
                check_parameter(range, value).map_err(|m| Error::field(parameter.name(), m))?;
            }
        }
        if let Shape::Torus { major_radius, minor_radius, .. } = *self {
            if minor_radius >= major_radius {
                return Err(Error::field(
                    ShapeParameter::MinorRadius.name(),
                    format!("must be smaller than major_radius ({major_radius}), found {minor_radius}"),
                ));
            }
        }
        let triangles = self.triangle_bound();
        if triangles > MAX_SHAPE_TRIANGLES {
            return Err(Error::limit(
                kind.name(),
                format!("has up to {triangles} triangles, more than the limit of {MAX_SHAPE_TRIANGLES}"),
            ));
        }
        Ok(())
    }

    /// An upper bound on the number of triangles the shape will have.
    pub fn triangle_bound(&self) -> u64 {
        let n = |v: u32| u64::from(v);
        match *self {
            Shape::Sphere { segments, rings, .. } => 2 * n(segments) * n(rings),
            Shape::Icosphere { subdivisions, .. } => 20 * 4u64.saturating_pow(subdivisions),
            Shape::Cube { .. } => 12,
            Shape::Plane { subdivisions, .. } => 2 * n(subdivisions) * n(subdivisions),
            Shape::Torus { major_segments, minor_segments, .. } => 2 * n(major_segments) * n(minor_segments),
            Shape::Cylinder { segments, .. } => 4 * n(segments),
            // 32 bicubic patches, each an n x n grid of quads.
            Shape::Teapot { subdivisions } => 64 * n(subdivisions) * n(subdivisions),
        }
    }

    /// The mesh. Call [`Shape::validate`] first: the generators clamp counts
    /// and expect lengths > 0.
    pub fn build(&self) -> Mesh {
        match *self {
            Shape::Sphere { radius, segments, rings } => shapes::uv_sphere(radius, segments, rings),
            Shape::Icosphere { radius, subdivisions } => shapes::icosphere(radius, subdivisions),
            Shape::Cube { size } => shapes::cube(size),
            Shape::Plane { size, subdivisions } => shapes::plane(size, subdivisions),
            Shape::Torus { major_radius, minor_radius, major_segments, minor_segments } => {
                shapes::torus(major_radius, minor_radius, major_segments, minor_segments)
            }
            Shape::Cylinder { radius, height, segments } => shapes::cylinder(radius, height, segments),
            Shape::Teapot { subdivisions } => teapot::teapot(subdivisions),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_those_of_the_scene_format_documentation() {
        // docs/scene-format.md, "Shape parameters".
        assert_eq!(Shape::new(ShapeKind::Sphere, &[]), Shape::Sphere { radius: 1.0, segments: 64, rings: 32 });
        assert_eq!(Shape::new(ShapeKind::Cylinder, &[]), Shape::Cylinder { radius: 0.5, height: 1.0, segments: 64 });
        assert_eq!(Shape::new(ShapeKind::Plane, &[]), Shape::Plane { size: 2.0, subdivisions: 1 });
        assert_eq!(Shape::new(ShapeKind::Teapot, &[]), Shape::Teapot { subdivisions: 8 });
        for &(_, kind) in ShapeKind::NAMES {
            Shape::new(kind, &[]).validate().unwrap();
        }
    }

    #[test]
    fn a_given_parameter_replaces_the_default_and_is_checked() {
        let given = [(ShapeParameter::Segments, ParameterValue::Count(2))];
        let sphere = Shape::new(ShapeKind::Sphere, &given);
        assert_eq!(sphere, Shape::Sphere { radius: 1.0, segments: 2, rings: 32 });
        assert_eq!(sphere.validate().unwrap_err().to_string(), "segments: must be in 3..=2048, found 2");
        let torus = Shape::new(ShapeKind::Torus, &[(ShapeParameter::MinorRadius, ParameterValue::Length(1.0))]);
        assert_eq!(
            torus.validate().unwrap_err().to_string(),
            "minor_radius: must be smaller than major_radius (1), found 1"
        );
    }

    #[test]
    fn the_widest_range_covers_every_shape() {
        // Subdivisions: icosphere 0..=8, plane 1..=2048, teapot 1..=128.
        assert_eq!(ShapeParameter::Subdivisions.widest_range(), Some(count(0, 2048)));
        assert_eq!(ShapeParameter::Radius.widest_range(), Some(ParameterRange::Length));
    }

    #[test]
    fn triangle_bounds_are_the_generators_counts_or_more() {
        for &(_, kind) in ShapeKind::NAMES {
            let shape = Shape::new(kind, &[]);
            let mesh = shape.build();
            assert!(mesh.triangle_count() as u64 <= shape.triangle_bound(), "{kind}");
        }
    }
}
