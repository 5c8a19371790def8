//! The options a front end sets over a config file: the CLI's flags and
//! Python's keywords of `glint.dataset.render` are the same options, read
//! by the same rules here (names, ranges, sizes, shards), each front end
//! spelling the option its own way in messages (`--pattern`, `pattern`).

use serde_json::json;

use super::{CameraFormat, DatasetConfig, ObjectReport, Pass, Pattern, SourceObject};
use crate::error::{Error, Result};
use crate::names::UnknownName;

/// Every option, unset where the config file (or the default) stands.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DatasetOptions {
    /// Views per object.
    pub views: Option<u32>,
    /// `fibonacci`, `orbit`, `random` or `hemisphere`.
    pub pattern: Option<String>,
    /// Orbit: azimuths per ring.
    pub azimuths: Option<u32>,
    /// Orbit: ring elevations in degrees.
    pub elevations: Option<Vec<f32>>,
    /// Camera distance in object radii: one value or MIN, MAX.
    pub radius: Option<Vec<f32>>,
    /// Vertical field of view in degrees: one value or MIN, MAX.
    pub fov: Option<Vec<f32>>,
    /// Seed of the random views.
    pub seed: Option<u32>,
    /// Width and height in pixels.
    pub size: Option<(u32, u32)>,
    /// Supersamples per axis.
    pub samples: Option<u32>,
    /// Pass names (`rgb`, `depth`, `normal`, `mask`, `distance`,
    /// `camera_normal`).
    pub passes: Option<Vec<String>>,
    /// Bits per channel of the colour PNG (8 or 16).
    pub bit_depth: Option<u32>,
    /// Object radii per step of the `depth16` pass.
    pub depth_scale: Option<f32>,
    /// Camera format names (`nerf`, `opencv`, `colmap`, `bop`).
    pub cameras: Option<Vec<String>>,
    /// PNG compression level name (`fast`, `default`, `best`).
    pub png_compression: Option<String>,
    /// `rig` or `random`.
    pub lights: Option<String>,
    /// Random lights per view: one value or MIN, MAX.
    pub light_count: Option<Vec<u32>>,
    /// Random lights' intensity: one value or MIN, MAX.
    pub light_intensity: Option<Vec<f32>>,
    /// Random lights: the most degrees from the eye.
    pub light_spread: Option<f32>,
    /// Random lights' colour variation.
    pub light_tint: Option<f32>,
    /// Material preset names.
    pub materials: Option<Vec<String>>,
}

/// The view patterns by name.
pub const PATTERNS: [(&str, Pattern); 4] = [
    ("fibonacci", Pattern::Fibonacci),
    ("orbit", Pattern::Orbit),
    ("random", Pattern::Random),
    ("hemisphere", Pattern::Hemisphere),
];

/// The camera formats by name.
pub const CAMERA_FORMATS: [(&str, CameraFormat); 4] = [
    ("nerf", CameraFormat::Nerf),
    ("opencv", CameraFormat::Opencv),
    ("colmap", CameraFormat::Colmap),
    ("bop", CameraFormat::Bop),
];

/// Each of `names` looked up in `all`; an unknown one is an error of option
/// `option` listing the known names.
pub fn parse_names<T: Copy>(option: &str, names: &[String], all: &[(&str, T)]) -> Result<Vec<T>> {
    names
        .iter()
        .map(|name| {
            all.iter().find(|(n, _)| n == name).map(|(_, v)| *v).ok_or_else(|| {
                let known: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
                Error::field(option, format!("unknown value '{name}'; use {}", known.join(", ")))
            })
        })
        .collect()
}

/// One value `v` as the range `[v, v]`, or two as `[min, max]`.
pub fn parse_range<T: Copy>(option: &str, values: &[T]) -> Result<[T; 2]> {
    match values {
        [v] => Ok([*v, *v]),
        [a, b] => Ok([*a, *b]),
        _ => Err(Error::field(option, format!("takes one value or MIN,MAX, got {} values", values.len()))),
    }
}

/// `WIDTHxHEIGHT`, or `W` for a square.
pub fn parse_size(option: &str, text: &str) -> Result<(u32, u32)> {
    let bad = || Error::field(option, format!("must be WIDTHxHEIGHT or W, got '{text}'"));
    let parse = |s: &str| s.trim().parse::<u32>().map_err(|_| bad());
    match text.split_once(['x', 'X']) {
        Some((w, h)) => Ok((parse(w)?, parse(h)?)),
        None => parse(text).map(|w| (w, w)),
    }
}

/// `I/N` with `0 <= I < N`.
pub fn parse_shard(option: &str, text: &str) -> Result<(usize, usize)> {
    let bad = || Error::field(option, format!("must be I/N with 0 <= I < N, got '{text}'"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Shard `i` of `n` of `objects` (sorted, as [`super::source::collect`]
/// returns them): those whose index is `i` modulo `n`, so that `n`
/// machines given the same source split it without talking.
pub fn shard(objects: Vec<SourceObject>, (i, n): (usize, usize)) -> Vec<SourceObject> {
    objects.into_iter().enumerate().filter(|(k, _)| k % n == i).map(|(_, o)| o).collect()
}

impl DatasetOptions {
    /// `config` with every set option applied, resolved
    /// ([`DatasetConfig::resolved`]). `name` spells an option as the front
    /// end does, for messages (`pattern` -> `--pattern`).
    pub fn apply(&self, mut c: DatasetConfig, name: &dyn Fn(&str) -> String) -> Result<DatasetConfig> {
        if let Some(v) = self.views {
            c.views = Some(v);
        }
        if let Some(p) = &self.pattern {
            c.pattern = parse_names(&name("pattern"), std::slice::from_ref(p), &PATTERNS)?[0];
        }
        if let Some(a) = self.azimuths {
            c.azimuths = a;
        }
        if let Some(e) = &self.elevations {
            c.elevations = e.clone();
        }
        if let Some(r) = &self.radius {
            c.radius = Some(parse_range(&name("radius"), r)?);
        }
        if let Some(f) = &self.fov {
            c.fov = parse_range(&name("fov"), f)?;
        }
        if let Some(s) = self.seed {
            c.seed = s;
        }
        if let Some((w, h)) = self.size {
            (c.width, c.height) = (w, h);
        }
        if let Some(s) = self.samples {
            c.samples = s;
        }
        if let Some(p) = &self.passes {
            let all: Vec<(&str, Pass)> = Pass::ALL.iter().map(|p| (p.name(), *p)).collect();
            c.passes = parse_names(&name("passes"), p, &all)?;
        }
        if let Some(f) = &self.cameras {
            c.cameras = parse_names(&name("cameras"), f, &CAMERA_FORMATS)?;
        }
        if let Some(b) = self.bit_depth {
            c.bit_depth = b;
        }
        if let Some(s) = self.depth_scale {
            c.depth_scale = s;
        }
        if let Some(setup) = &self.lights {
            c.lights = setup.parse().map_err(|e: UnknownName| Error::field(name("lights"), e.to_string()))?;
        }
        if let Some(count) = &self.light_count {
            c.light_count = parse_range(&name("light_count"), count)?;
        }
        if let Some(i) = &self.light_intensity {
            c.light_intensity = parse_range(&name("light_intensity"), i)?;
        }
        if let Some(s) = self.light_spread {
            c.light_spread = s;
        }
        if let Some(t) = self.light_tint {
            c.light_tint = t;
        }
        if let Some(m) = &self.materials {
            c.materials = m.clone();
        }
        if let Some(level) = &self.png_compression {
            c.png_compression =
                level.parse().map_err(|e: UnknownName| Error::field(name("png_compression"), e.to_string()))?;
        }
        c.resolved().map_err(|e| match e {
            // The config's own rules name the config key; say the option.
            Error::Field { path, field, message }
                if [
                    "bit_depth",
                    "depth_scale",
                    "light_count",
                    "light_intensity",
                    "light_spread",
                    "light_tint",
                    "materials",
                ]
                .contains(&field.as_str()) =>
            {
                let field = name(&field);
                Error::Field { path, field, message }
            }
            other => other,
        })
    }
}

/// The line `OUT/log.jsonl` gets for one object's outcome (without the
/// newline): `object`, `views`, `rendered`, `status` (`done`, `skipped` or
/// `failed`), `seconds`, `error`.
pub fn log_line(object: &SourceObject, outcome: std::result::Result<&ObjectReport, &Error>) -> String {
    let value = match outcome {
        Ok(r) => {
            let status = if r.already_done { "skipped" } else { "done" };
            json!({"object": r.id, "views": r.rendered + r.skipped, "rendered": r.rendered,
                   "status": status, "seconds": r.seconds, "error": null})
        }
        Err(err) => json!({"object": object.id, "views": 0, "rendered": 0, "status": "failed",
                           "seconds": null, "error": err.to_string()}),
    };
    value.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_shards_and_ranges_parse() {
        assert_eq!(parse_size("--size", "640x480").unwrap(), (640, 480));
        assert_eq!(parse_size("--size", "256").unwrap(), (256, 256));
        assert!(parse_size("--size", "64y").unwrap_err().to_string().contains("--size"));
        assert_eq!(parse_shard("--shard", "1/4").unwrap(), (1, 4));
        assert!(parse_shard("shard", "4/4").unwrap_err().to_string().contains("shard"));
        assert_eq!(parse_range("fov", &[30.0]).unwrap(), [30.0, 30.0]);
        assert!(parse_range("fov", &[1.0, 2.0, 3.0]).is_err());
    }

    #[test]
    fn options_override_the_config_and_name_themselves_as_the_front_end_does() {
        let options = DatasetOptions {
            pattern: Some("orbit".into()),
            azimuths: Some(4),
            elevations: Some(vec![10.0]),
            size: Some((64, 32)),
            passes: Some(vec!["mask".into(), "rgb".into()]),
            ..DatasetOptions::default()
        };
        let c = options.apply(DatasetConfig::default(), &|o| format!("--{o}")).unwrap();
        assert_eq!((c.views, c.width, c.height), (Some(4), 64, 32));
        assert_eq!(c.passes, vec![Pass::Rgb, Pass::Mask]);
        let bad = DatasetOptions { cameras: Some(vec!["blender".into()]), ..DatasetOptions::default() };
        let err = bad.apply(DatasetConfig::default(), &|o| o.to_string()).unwrap_err().to_string();
        assert!(err.contains("cameras") && err.contains("unknown value 'blender'; use nerf, opencv, colmap"), "{err}");
    }

    /// Views at distance 10 see depths up to 11 radii: 11 / 65535 =
    /// 1.68e-4 radii per step at least.
    #[test]
    fn depth16_needs_a_scale_that_holds_the_farthest_depth() {
        let far = |scale: f32| DatasetOptions {
            passes: Some(vec!["depth16".into()]),
            radius: Some(vec![10.0]),
            depth_scale: Some(scale),
            ..DatasetOptions::default()
        };
        let err = far(1e-4).apply(DatasetConfig::default(), &|o| format!("--{o}")).unwrap_err().to_string();
        assert!(err.contains("--depth-scale") || err.contains("--depth_scale"), "{err}");
        assert!(err.contains("up to 11 radii"), "{err}");
        assert!(far(2e-4).apply(DatasetConfig::default(), &|o| o.to_string()).is_ok());
        assert!(far(-1.0).apply(DatasetConfig::default(), &|o| o.to_string()).is_err());
    }

    #[test]
    fn shards_split_the_sorted_list_by_index() {
        let objects: Vec<SourceObject> =
            (0..5).map(|i| SourceObject { id: format!("o{i}"), path: format!("o{i}.obj").into() }).collect();
        let ids = |s: Vec<SourceObject>| s.into_iter().map(|o| o.id).collect::<Vec<_>>();
        assert_eq!(ids(shard(objects.clone(), (1, 2))), ["o1", "o3"]);
        assert_eq!(ids(shard(objects, (0, 2))), ["o0", "o2", "o4"]);
    }
}
