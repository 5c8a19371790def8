//! `glint brdf`: the BRDF view of one material (`glint::brdf_view`): a sheet
//! with the polar plot of f_r in the plane of incidence, the lobe in 3D, a
//! lit sphere and the directional albedo, and the numbers behind them (for
//! Gooch and toon, which have no f_r: the light loop's response and its
//! transfer curve).

use std::path::PathBuf;

use clap::Args;
use glint::brdf_view::{sheet, BrdfSheet, SheetOptions};
use glint::material::Material;
use glint::{Brdf, Error, Frame, RenderStats, Result};
use serde_json::{json, Value};

use crate::common::{json_number, json_vec3, load_scene, print_stderr, print_stdout, ModelArg};

/// The arguments of `glint brdf`.
#[derive(Debug, Args)]
pub struct BrdfArgs {
    /// A material preset (`glint materials`), or with --scene the name of
    /// one of its objects (its first material)
    pub material: String,
    /// Take MATERIAL from this scene file's objects (and the scene's default model)
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// The light: THETA[,PHI] in degrees, THETA from the normal in [0, 90),
    /// PHI from the tangent (the direction of alpha[0])
    #[arg(long, value_name = "THETA[,PHI]", default_value = "45")]
    pub light: String,
    /// The model, for a material that names none [default: the scene's, else blinn-phong]
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// The sheet (PNG, EXR or NPY picture), replaced atomically
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Side of one of the four panels in pixels, 64..=4096
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Print the numbers (polar plot and albedo curve; for gooch and toon
    /// the response and its transfer curve) as one JSON object
    #[arg(long)]
    pub json: bool,
    /// Write the numbers as PREFIX.polar.npy (angle, r, g, b rows) and
    /// PREFIX.albedo.npy (angle of incidence, r, g, b rows; for gooch and
    /// toon PREFIX.transfer.npy, the light's angle from the normal)
    #[arg(long, value_name = "PREFIX")]
    pub npy: Option<PathBuf>,
}

/// Parse `THETA[,PHI]`.
fn parse_light(text: &str) -> Result<(f32, f32)> {
    let bad = || Error::field("--light", format!("expected THETA or THETA,PHI in degrees, not {text:?}"));
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let number = |s: &str| s.parse::<f32>().map_err(|_| bad());
    match parts.as_slice() {
        [theta] => Ok((number(theta)?, 0.0)),
        [theta, phi] => Ok((number(theta)?, number(phi)?)),
        _ => Err(bad()),
    }
}

/// The material named on the command line and its model.
fn material(args: &BrdfArgs) -> Result<(Material, Brdf, String)> {
    let (scene_default, objects) = match &args.scene {
        Some(path) => {
            let (scene, _) = load_scene(Some(path), &glint::MemoryBudget::machine())?;
            (scene.shading.model, scene.objects)
        }
        None => (Brdf::BlinnPhong, Vec::new()),
    };
    let default = args.model.map(|m| m.0).unwrap_or(scene_default);
    if let Some(object) = objects.iter().find(|o| o.name == args.material) {
        let m = object.materials[0];
        return Ok((m, m.brdf.unwrap_or(default), format!("object {:?}", object.name)));
    }
    match Material::preset(&args.material) {
        Some(m) => Ok((m, m.brdf.unwrap_or(default), format!("preset {:?}", args.material))),
        None => Err(Error::field(
            "MATERIAL",
            format!(
                "{:?} is neither a preset (glint materials lists them){}",
                args.material,
                if args.scene.is_some() {
                    " nor an object of the scene"
                } else {
                    "; use --scene for a scene's objects"
                }
            ),
        )),
    }
}

fn table(rows: &[(f32, glam::Vec3)]) -> Vec<f32> {
    rows.iter().flat_map(|&(a, f)| [a, f.x, f.y, f.z]).collect()
}

fn numbers(s: &BrdfSheet, what: &str) -> Value {
    let rows = |rows: &[(f32, glam::Vec3)]| -> Vec<Value> {
        rows.iter().map(|&(a, f)| json!({"angle_deg": json_number(a), "value": json_vec3(f)})).collect()
    };
    let mut numbers = json!({
        "material": what,
        "model": s.model.to_string(),
        "quantity": s.quantity.name(),
        "light": json_vec3(s.light),
        "polar": rows(&s.polar),
    });
    numbers[s.quantity.curve_name()] = Value::Array(rows(&s.curve));
    numbers
}

/// Run `glint brdf`.
pub fn run(args: &BrdfArgs) -> Result<()> {
    if args.output.is_none() && !args.json && args.npy.is_none() {
        return Err(Error::field("brdf", "nothing to write: give -o OUT, --json or --npy PREFIX"));
    }
    if let Some(out) = &args.output {
        glint::output::check_extension(out)?;
        glint::output::check_destination(out)?;
    }
    let (theta_deg, phi_deg) = parse_light(&args.light)?;
    let (m, brdf, what) = material(args)?;
    let s = sheet(&m, brdf, &SheetOptions { theta_deg, phi_deg, panel: args.size })?;
    if let Some(out) = &args.output {
        let frame = Frame {
            width: s.width,
            height: s.height,
            color: s.rgba.clone(),
            aovs: Vec::new(),
            stats: RenderStats::default(),
        };
        glint::output::write_color(out, &frame)?;
        print_stderr(&format!(
            "glint brdf: {what}, {brdf}, light at {theta_deg} deg ({phi_deg} deg azimuth) -> {}",
            out.display()
        ));
    }
    if let Some(prefix) = &args.npy {
        let with = |suffix: &str| {
            let mut name = prefix.as_os_str().to_owned();
            name.push(suffix);
            PathBuf::from(name)
        };
        glint::output::write_npy_table(&with(".polar.npy"), s.polar.len(), 4, &table(&s.polar))?;
        let curve = with(&format!(".{}.npy", s.quantity.curve_name()));
        glint::output::write_npy_table(&curve, s.curve.len(), 4, &table(&s.curve))?;
    }
    if args.json {
        print_stdout(&format!("{}\n", numbers(&s, &what)))?;
    }
    Ok(())
}
