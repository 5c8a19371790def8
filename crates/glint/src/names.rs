//! The names of the core enums, in one table each: the scene file, the CLI
//! and Python read and write these, through [`EnumNames`], [`FromStr`] and
//! [`Display`](fmt::Display), and keep no tables of their own.

use std::fmt;

use crate::frame::Aov;
use crate::material::{Brdf, Distribution, Geometry, WardForm};
use crate::scene::{Cull, Interpolation, OutputEncoding};
use crate::texture::{Filter, Wrap};

/// An enum whose values have one spelling each in every front end.
pub trait EnumNames: Copy + PartialEq + 'static {
    /// Every value with its name, in the order the documentation lists them.
    const NAMES: &'static [(&'static str, Self)];
    /// One line of help per value, in the order of [`Self::NAMES`] (empty
    /// where the name says it all): the CLI's `--help` shows these.
    const HELP: &'static [&'static str] = &[];

    /// The help line of `self` (empty if it has none).
    fn help(self) -> &'static str {
        Self::NAMES.iter().position(|(_, v)| *v == self).and_then(|i| Self::HELP.get(i)).copied().unwrap_or("")
    }

    /// The name of `self`.
    fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, v)| *v == self).map_or("?", |(name, _)| name)
    }

    /// The value named exactly `name`.
    fn from_name(name: &str) -> Option<Self> {
        Self::NAMES.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }

    /// The names for a message: `"a", "b" or "c"`.
    fn expected() -> String {
        let names: Vec<String> = Self::NAMES.iter().map(|(n, _)| format!("{n:?}")).collect();
        match names.split_last() {
            None => String::new(),
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        }
    }
}

/// A name that is none of an enum's ([`FromStr`]'s error).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// The name given.
    pub given: String,
    /// The names allowed, as [`EnumNames::expected`] writes them.
    pub expected: String,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown value {:?}, expected {}", self.given, self.expected)
    }
}

impl std::error::Error for UnknownName {}

macro_rules! enum_names {
    ($ty:ty { $($text:literal => $value:expr $(; $help:literal)?),+ $(,)? }) => {
        impl $crate::names::EnumNames for $ty {
            const NAMES: &'static [(&'static str, Self)] = &[$(($text, $value)),+];
            const HELP: &'static [&'static str] = &[$(concat!("" $(, $help)?)),+];
        }
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::names::EnumNames::name(*self))
            }
        }
        impl std::str::FromStr for $ty {
            type Err = $crate::names::UnknownName;
            fn from_str(s: &str) -> std::result::Result<Self, $crate::names::UnknownName> {
                <$ty as $crate::names::EnumNames>::from_name(s).ok_or_else(|| $crate::names::UnknownName {
                    given: s.to_string(),
                    expected: <$ty as $crate::names::EnumNames>::expected(),
                })
            }
        }
    };
}

/// The one way to give an enum its names (also used by
/// [`crate::mesh::builtin`]).
pub(crate) use enum_names;

enum_names!(Brdf {
    "blinn-phong" => Brdf::BlinnPhong; "(N.H)^n, OpenGL's",
    "phong" => Brdf::Phong; "(R.V)^n",
    "lambert" => Brdf::Lambert; "No specular term",
    "blinn-phong-normalized" => Brdf::BlinnPhongNormalized; "Lambert plus (n + 8) / (8 pi) (N.H)^n",
    "cook-torrance" => Brdf::CookTorrance; "Lambert plus the microfacet lobe D F G / (4 (N.L)(N.V))",
    "ward" => Brdf::Ward; "Lambert plus Ward's anisotropic lobe",
    "oren-nayar" => Brdf::OrenNayar; "Oren and Nayar's rough diffuse surface",
    "gooch" => Brdf::Gooch; "Gooch's cool-to-warm tones",
    "toon" => Brdf::Toon; "Banded cartoon shading",
});
enum_names!(Distribution { "ggx" => Distribution::Ggx, "beckmann" => Distribution::Beckmann });
enum_names!(Geometry { "smith" => Geometry::Smith, "v-cavity" => Geometry::VCavity });
enum_names!(WardForm { "gmd2010" => WardForm::Gmd2010, "ward1992" => WardForm::Ward1992 });
enum_names!(Interpolation {
    "flat" => Interpolation::Flat; "Once per triangle, with its face normal",
    "gouraud" => Interpolation::Gouraud; "At the vertices; colours interpolated",
    "phong" => Interpolation::Phong; "At every sample; normals interpolated",
});
enum_names!(Cull { "back" => Cull::Back, "front" => Cull::Front, "none" => Cull::None });
enum_names!(OutputEncoding {
    "none" => OutputEncoding::None; "Clamped linear values, as OpenGL writes them",
    "srgb" => OutputEncoding::Srgb; "Clamped, then the sRGB transfer function",
});
enum_names!(Filter { "nearest" => Filter::Nearest, "bilinear" => Filter::Bilinear, "trilinear" => Filter::Trilinear });
enum_names!(Wrap {
    "repeat" => Wrap::Repeat,
    "clamp-to-edge" => Wrap::ClampToEdge,
    "mirrored-repeat" => Wrap::MirroredRepeat,
});
enum_names!(Aov {
    "depth" => Aov::Depth,
    "normal" => Aov::Normal,
    "alpha" => Aov::Alpha,
    "object_id" => Aov::ObjectId,
    "emission" => Aov::Emission,
    "ambient" => Aov::Ambient,
    "diffuse" => Aov::Diffuse,
    "specular" => Aov::Specular,
    "shadow" => Aov::Shadow,
});

#[cfg(test)]
mod tests {
    use super::*;
    use std::str::FromStr;

    fn round_trips<T: EnumNames + FromStr<Err = UnknownName> + fmt::Display + fmt::Debug>() {
        for &(name, value) in T::NAMES {
            assert_eq!(value.to_string(), name);
            assert_eq!(name.parse::<T>(), Ok(value));
        }
    }

    #[test]
    fn every_name_reads_back_as_its_value() {
        round_trips::<Brdf>();
        round_trips::<Distribution>();
        round_trips::<Geometry>();
        round_trips::<WardForm>();
        round_trips::<Interpolation>();
        round_trips::<Cull>();
        round_trips::<OutputEncoding>();
        round_trips::<Aov>();
        round_trips::<Filter>();
        round_trips::<Wrap>();
    }

    #[test]
    fn names_are_those_of_the_scene_format() {
        assert_eq!(Brdf::BlinnPhong.to_string(), "blinn-phong");
        assert_eq!(Brdf::CookTorrance.to_string(), "cook-torrance");
        assert_eq!(Brdf::ALL.len(), <Brdf as EnumNames>::NAMES.len());
        for (i, b) in Brdf::ALL.into_iter().enumerate() {
            assert_eq!(b as usize, i);
        }
        assert_eq!(Aov::ObjectId.to_string(), "object_id");
        assert_eq!(Cull::None.to_string(), "none");
        assert_eq!(<OutputEncoding as EnumNames>::NAMES.len(), 2);
        assert_eq!(Aov::ALL.len(), <Aov as EnumNames>::NAMES.len());
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        let err = "gouraud ".parse::<Interpolation>().unwrap_err();
        assert_eq!(err.to_string(), r#"unknown value "gouraud ", expected "flat", "gouraud" or "phong""#);
    }
}
