//! The BRDF view: one material's reflectance with the incident direction
//! held fixed, as the course notes plot it, on one sheet of four panels.
//!
//! ```text
//! +------------------------+------------------------+
//! | polar plot: f_r in the | the lobe in 3D: every  |
//! | plane of incidence     | outgoing direction v   |
//! | (light fixed)          | at radius f_r(l, v),   |
//! |                        | rendered by glint      |
//! +------------------------+------------------------+
//! | a sphere of the        | directional albedo     |
//! | material, lit from the | against the angle of   |
//! | same angle             | incidence              |
//! +------------------------+------------------------+
//! ```
//!
//! Conventions (docs/conventions.md): the surface's local frame has the
//! normal `n = +z` and the tangent `t = +x` (the direction of `alpha[0]` for
//! anisotropic models). The light is at polar angle `theta` from `n` and
//! azimuth `phi` from `t`. The plane of incidence holds `n` and `l`; in the
//! polar plot the outgoing angle is signed, positive on the light's side.
//! Every value comes from [`crate::shade::brdf::reflectance`], the scalar
//! lanes of the renderer's own light loop, so the sheet shows exactly what
//! renders use. The albedo `rho(theta_l) = integral of f_r(l, v) cos theta_v
//! dv` over the hemisphere is a midpoint sum over `cos theta_v` and `phi_v`
//! (64 x 128 cells; 1/400 of the value or better for the presets, finer
//! lobes than shininess 128 are under-resolved).
//!
//! Gooch and toon shading are not reflectance functions: their sheets plot
//! the light loop's [`response`] instead (what one white light adds, no
//! division by `pi N.L`), and in place of the albedo the transfer curve,
//! the response of a surface seen along its normal as the light turns from
//! the normal (0 degrees) to behind it (180): Gooch's cool-to-warm ramp,
//! toon's bands. [`Quantity`] says which a sheet holds.
//!
//! Design rule: the sheet is data first ([`BrdfSheet`]: the polar samples
//! and the albedo curve the panels draw, for `--json` and `--npy`), then a
//! picture; the two 3D panels are glint renders of ordinary scenes, so the
//! view needs nothing the renderer does not have.

use std::f32::consts::PI;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::camera::{Camera, Projection};
use crate::error::{Error, Result};
use crate::light::{DirectionalLight, Light, LightColor};
use crate::material::{Brdf, Material};
use crate::mesh::builtin::{ParameterValue, Shape, ShapeKind, ShapeParameter};
use crate::mesh::normals::{vertex_normals, NormalWeighting};
use crate::mesh::Mesh;
use crate::pipeline::{render, RenderOptions};
use crate::scene::{ImageSettings, Object, OutputEncoding, Scene, ShadingSettings};
use crate::shade::brdf::{reflectance, response};

/// Samples of the polar plot, -90 to 90 degrees.
pub const POLAR_SAMPLES: usize = 361;
/// Angles of incidence of the albedo curve: 0, 1, ..., 89 degrees.
pub const ALBEDO_ANGLES: usize = 90;
/// Angles of the light of the transfer curve: 0, 1, ..., 180 degrees.
pub const TRANSFER_ANGLES: usize = 181;
const ALBEDO_CELLS: (usize, usize) = (64, 128);

/// What to draw.
#[derive(Debug, Clone, Copy)]
pub struct SheetOptions {
    /// The light's polar angle from the normal, degrees in [0, 90).
    pub theta_deg: f32,
    /// The light's azimuth from the tangent, degrees.
    pub phi_deg: f32,
    /// The side of one panel in pixels (the sheet is twice that square).
    pub panel: u32,
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions { theta_deg: 45.0, phi_deg: 0.0, panel: 512 }
    }
}

/// What a sheet plots: `f_r` for the reflectance functions, the light
/// loop's response for Gooch and toon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `f_r(l, v)`; the curve is the directional albedo against the angle
    /// of incidence, 0 to 89 degrees.
    Reflectance,
    /// What one white light adds, [`response`]; the curve is the response
    /// at `v = n` against the light's angle from the normal, 0 to 180
    /// degrees.
    Response,
}

impl Quantity {
    /// The quantity's name in `--json` (`"f_r"` or `"response"`).
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::Reflectance => "f_r",
            Quantity::Response => "response",
        }
    }

    /// The curve's name in `--json` and `--npy` (`"albedo"` or `"transfer"`).
    pub const fn curve_name(self) -> &'static str {
        match self {
            Quantity::Reflectance => "albedo",
            Quantity::Response => "transfer",
        }
    }

    /// The quantity of model `brdf`.
    pub const fn of(brdf: Brdf) -> Quantity {
        if brdf.is_reflectance() {
            Quantity::Reflectance
        } else {
            Quantity::Response
        }
    }

    /// The largest angle of the curve, degrees.
    const fn curve_end(self) -> f32 {
        match self {
            Quantity::Reflectance => 90.0,
            Quantity::Response => 180.0,
        }
    }
}

/// The numbers of a sheet and its picture.
#[derive(Debug, Clone)]
pub struct BrdfSheet {
    /// The model drawn.
    pub model: Brdf,
    /// What [`Self::polar`] and [`Self::curve`] hold.
    pub quantity: Quantity,
    /// Unit vector towards the light in the local frame.
    pub light: Vec3,
    /// `(signed outgoing angle in degrees, value)` in the plane of
    /// incidence: `f_r`, or the response.
    pub polar: Vec<(f32, Vec3)>,
    /// `(angle of incidence in degrees, directional albedo)`, or `(angle of
    /// the light from the normal in degrees, response at v = n)`.
    pub curve: Vec<(f32, Vec3)>,
    /// The sheet, `2 panel` square, RGBA in [0, 1], sRGB-encoded.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA values, row by row from the top.
    pub rgba: Vec<f32>,
}

/// A unit vector at polar angle `theta` from +z and azimuth `phi` from +x.
fn direction(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

/// Check the options; errors name the flag's field.
fn validate(options: &SheetOptions) -> Result<()> {
    if !(options.theta_deg.is_finite() && (0.0..90.0).contains(&options.theta_deg)) {
        return Err(Error::field("light", format!("theta must be in [0, 90) degrees, not {}", options.theta_deg)));
    }
    if !options.phi_deg.is_finite() {
        return Err(Error::field("light", format!("phi must be a finite number of degrees, not {}", options.phi_deg)));
    }
    if !(64..=4096).contains(&options.panel) {
        return Err(Error::field("size", format!("a panel must be 64 to 4096 pixels, not {}", options.panel)));
    }
    Ok(())
}

/// `f_r(l, v)` of `m` in the local frame.
fn f_r(m: &Material, brdf: Brdf, l: Vec3, v: Vec3) -> Vec3 {
    reflectance(m, brdf, l, v, Vec3::Z, Vec3::X).unwrap_or(Vec3::ZERO)
}

/// The sheet's quantity for `m` in the local frame: `f_r`, or the response.
fn value(m: &Material, brdf: Brdf, l: Vec3, v: Vec3) -> Vec3 {
    match Quantity::of(brdf) {
        Quantity::Reflectance => f_r(m, brdf, l, v),
        Quantity::Response => response(m, brdf, l, v, Vec3::Z, Vec3::X),
    }
}

/// The directional albedo of `m` for light from `l`.
pub fn albedo(m: &Material, brdf: Brdf, l: Vec3) -> Vec3 {
    let (nu, nphi) = ALBEDO_CELLS;
    let cell = (1.0 / nu as f32) * (2.0 * PI / nphi as f32);
    let mut sum = Vec3::ZERO;
    for i in 0..nu {
        let mu = (i as f32 + 0.5) / nu as f32;
        let theta = mu.acos();
        for j in 0..nphi {
            let phi = (j as f32 + 0.5) * 2.0 * PI / nphi as f32;
            sum += f_r(m, brdf, l, direction(theta, phi)) * mu;
        }
    }
    sum * cell
}

/// The numbers and the picture of `material` (of model `brdf`, the
/// material's own or the scene default) under `options`.
pub fn sheet(material: &Material, brdf: Brdf, options: &SheetOptions) -> Result<BrdfSheet> {
    validate(options)?;
    material.validate()?;
    let quantity = Quantity::of(brdf);
    let (theta, phi) = (options.theta_deg.to_radians(), options.phi_deg.to_radians());
    let l = direction(theta, phi);
    let polar: Vec<(f32, Vec3)> = (0..POLAR_SAMPLES)
        .map(|i| {
            let s = -90.0 + 180.0 * i as f32 / (POLAR_SAMPLES - 1) as f32;
            // Positive angles on the light's side of the normal.
            let v = direction(s.abs().to_radians(), if s >= 0.0 { phi } else { phi + PI });
            (s, value(material, brdf, l, v))
        })
        .collect();
    let curve: Vec<(f32, Vec3)> = match quantity {
        Quantity::Reflectance => (0..ALBEDO_ANGLES)
            .map(|i| {
                let t = i as f32;
                (t, albedo(material, brdf, direction(t.to_radians(), phi)))
            })
            .collect(),
        Quantity::Response => (0..TRANSFER_ANGLES)
            .map(|i| {
                let t = i as f32;
                (t, response(material, brdf, direction(t.to_radians(), phi), Vec3::Z, Vec3::Z, Vec3::X))
            })
            .collect(),
    };

    let p = options.panel as usize;
    let mut canvas = Canvas::new(2 * p, 2 * p, BACKGROUND);
    draw_polar(&mut canvas, 0, 0, p, &polar, options.theta_deg);
    let lobe = render_lobe(material, brdf, l, options.panel)?;
    canvas.paste(p, 0, options.panel, &lobe);
    let sphere = render_sphere(material, brdf, theta, phi, options.panel)?;
    canvas.paste(0, p, options.panel, &sphere);
    draw_curve(&mut canvas, p, p, p, &curve, quantity.curve_end(), options.theta_deg);
    canvas.frame_panels(p);
    Ok(BrdfSheet {
        model: brdf,
        quantity,
        light: l,
        polar,
        curve,
        width: 2 * options.panel,
        height: 2 * options.panel,
        rgba: canvas.rgba(),
    })
}

// ---------------------------------------------------------------------------
// The two plots, drawn in display (sRGB-encoded) colours.

const BACKGROUND: Vec3 = Vec3::new(0.08, 0.08, 0.09);
const AXIS: Vec3 = Vec3::new(0.45, 0.45, 0.47);
const GRID: Vec3 = Vec3::new(0.2, 0.2, 0.22);
const LIGHT: Vec3 = Vec3::new(1.0, 0.75, 0.2);
/// The colour of each channel's curve; where the three coincide they add to white.
const CHANNELS: [Vec3; 3] = [Vec3::new(0.9, 0.1, 0.1), Vec3::new(0.1, 0.8, 0.1), Vec3::new(0.1, 0.25, 0.95)];

/// The polar plot: the surface as a horizontal line, the normal up, the
/// light's direction, the mirror direction dashed, and per channel the
/// curve at radius f_r / max f_r (circles at quarters of the maximum).
fn draw_polar(c: &mut Canvas, x0: usize, y0: usize, p: usize, polar: &[(f32, Vec3)], theta_deg: f32) {
    let s = p as f32;
    let origin = (x0 as f32 + 0.5 * s, y0 as f32 + 0.8 * s);
    let radius = 0.42 * s;
    let at = |angle_deg: f32, r: f32| {
        let a = angle_deg.to_radians();
        (origin.0 + r * a.sin() * radius, origin.1 - r * a.cos() * radius)
    };
    for q in [0.25, 0.5, 0.75, 1.0] {
        let ring: Vec<(f32, f32)> = (0..=180).map(|i| at(-90.0 + i as f32, q)).collect();
        c.polyline(&ring, GRID, 1.0);
    }
    c.line((origin.0 - 1.1 * radius, origin.1), (origin.0 + 1.1 * radius, origin.1), AXIS, 1.5);
    c.line(origin, at(0.0, 1.1), AXIS, 1.0);
    c.line(origin, at(theta_deg, 1.1), LIGHT, 2.0);
    for k in 0..8 {
        let (a, b) = (k as f32 / 8.0 * 1.1, (k as f32 + 0.5) / 8.0 * 1.1);
        c.line(at(-theta_deg, a), at(-theta_deg, b), LIGHT, 1.0);
    }
    let max = polar.iter().map(|(_, f)| f.max_element()).fold(0.0f32, f32::max);
    if max > 0.0 && max.is_finite() {
        for (k, colour) in CHANNELS.iter().enumerate() {
            let curve: Vec<(f32, f32)> = polar.iter().map(|&(a, f)| at(a, f[k] / max)).collect();
            c.channel_curve(&curve, *colour, 2.0);
        }
    }
}

/// The curve against its angle: 0 to `end` degrees across (the albedo to
/// 90, the transfer curve to 180), 0 to max(1, largest value) up, grid
/// lines at quarters of 1 and every 15 degrees, the sheet's angle marked.
fn draw_curve(c: &mut Canvas, x0: usize, y0: usize, p: usize, curve: &[(f32, Vec3)], end: f32, theta_deg: f32) {
    let s = p as f32;
    let (left, right, top, bottom) =
        (x0 as f32 + 0.12 * s, x0 as f32 + 0.92 * s, y0 as f32 + 0.1 * s, y0 as f32 + 0.85 * s);
    let top_value = curve.iter().map(|(_, a)| a.max_element()).fold(1.0f32, f32::max);
    let at = |deg: f32, value: f32| (left + (right - left) * deg / end, bottom - (bottom - top) * value / top_value);
    let mut q = 0.25;
    while q <= top_value + 1e-6 {
        c.line(at(0.0, q), at(end, q), if (q - 1.0).abs() < 1e-6 { AXIS } else { GRID }, 1.0);
        q += 0.25;
    }
    for d in (15..end as u32).step_by(15) {
        c.line(at(d as f32, 0.0), at(d as f32, top_value), if d == 90 { AXIS } else { GRID }, 1.0);
    }
    c.line(at(0.0, 0.0), at(end, 0.0), AXIS, 1.5);
    c.line(at(0.0, 0.0), at(0.0, top_value), AXIS, 1.5);
    c.line(at(theta_deg, 0.0), at(theta_deg, top_value), LIGHT, 1.0);
    for (k, colour) in CHANNELS.iter().enumerate() {
        let line: Vec<(f32, f32)> = curve.iter().map(|&(d, a)| at(d, a[k])).collect();
        c.channel_curve(&line, *colour, 2.0);
    }
}

// ---------------------------------------------------------------------------
// The two rendered panels.

fn panel_image(panel: u32) -> ImageSettings {
    ImageSettings {
        width: panel,
        height: panel,
        background: srgb_to_linear(BACKGROUND),
        samples: 2,
        output: OutputEncoding::Srgb,
        transparent: false,
        outline: None,
    }
}

fn srgb_to_linear(c: Vec3) -> Vec3 {
    let f = |x: f32| if x <= 0.04045 { x / 12.92 } else { ((x + 0.055) / 1.055).powf(2.4) };
    Vec3::new(f(c.x), f(c.y), f(c.z))
}

fn key_light(direction: Vec3, strength: f32) -> Light {
    Light::Directional(DirectionalLight {
        shadows: false,
        direction,
        color: LightColor { ambient: Vec3::ZERO, diffuse: Vec3::splat(strength), specular: Vec3::splat(strength) },
    })
}

fn plain(diffuse: Vec3, specular: f32) -> Material {
    Material {
        emission: Vec3::ZERO,
        ambient: diffuse,
        diffuse,
        specular: Vec3::splat(specular),
        shininess: 40.0,
        ..Material::default()
    }
}

/// The lobe as a surface: every outgoing direction `v` of the upper
/// hemisphere at radius `mean(value(l, v)) / max`, with the surface as a disc
/// and the light's direction as a rod, seen from above the surface at the
/// light's side. The local frame's z (the normal) is world y.
fn render_lobe(m: &Material, brdf: Brdf, l: Vec3, panel: u32) -> Result<Vec<f32>> {
    let (rings, segments) = (64u32, 128u32);
    let to_world = |v: Vec3| Vec3::new(v.x, v.z, -v.y);
    let mut radii = Vec::with_capacity(((rings + 1) * segments) as usize);
    for i in 0..=rings {
        let theta = 0.5 * PI * i as f32 / rings as f32;
        for j in 0..segments {
            let phi = 2.0 * PI * j as f32 / segments as f32;
            let v = direction(theta, phi);
            let f = value(m, brdf, l, v);
            radii.push(((f.x + f.y + f.z) / 3.0, v));
        }
    }
    let max = radii.iter().map(|(r, _)| *r).fold(0.0f32, f32::max);
    let scale = if max > 0.0 && max.is_finite() { 1.0 / max } else { 0.0 };
    let positions: Vec<Vec3> = radii.iter().map(|&(r, v)| to_world(v * (r * scale).max(1e-3))).collect();
    let mut triangles = Vec::with_capacity((2 * rings * segments) as usize);
    for i in 0..rings {
        for j in 0..segments {
            let a = i * segments + j;
            let b = i * segments + (j + 1) % segments;
            let (c, d) = (a + segments, b + segments);
            // Counter-clockwise seen from outside the lobe.
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    let lobe = mesh_of(positions, triangles);
    let disc = Shape::new(
        ShapeKind::Cylinder,
        &[
            (ShapeParameter::Radius, ParameterValue::Length(1.15)),
            (ShapeParameter::Height, ParameterValue::Length(0.02)),
        ],
    )
    .build();
    let rod = Shape::new(
        ShapeKind::Cylinder,
        &[
            (ShapeParameter::Radius, ParameterValue::Length(0.012)),
            (ShapeParameter::Height, ParameterValue::Length(1.3)),
        ],
    )
    .build();
    let lw = to_world(l);
    // The rod's axis is y: rotate y onto the light's direction, centred halfway out.
    let rod_place = Mat4::from_translation(lw * 0.65) * Mat4::from_quat(glam::Quat::from_rotation_arc(Vec3::Y, lw));
    let objects = vec![
        Object::new("lobe", Arc::new(lobe), plain(Vec3::new(0.55, 0.62, 0.75), 0.3), Mat4::IDENTITY),
        Object::new("surface", Arc::new(disc), plain(Vec3::splat(0.25), 0.0), Mat4::from_translation(-0.011 * Vec3::Y)),
        Object::new(
            "light",
            Arc::new(rod),
            Material { emission: srgb_to_linear(LIGHT), ..plain(Vec3::ZERO, 0.0) },
            rod_place,
        ),
    ];
    // Seen from 35 degrees above the surface, 40 degrees round from the
    // plane of incidence, so the lobe's shape and its tilt both show.
    let azimuth = l.y.atan2(l.x) + (-130.0f32).to_radians();
    let eye = to_world(direction(55.0f32.to_radians(), azimuth)) * 4.6;
    let scene = Scene {
        image: panel_image(panel),
        shading: ShadingSettings { two_sided: true, cull: crate::scene::Cull::None, ..ShadingSettings::default() },
        camera: Camera {
            eye,
            target: Vec3::new(0.0, 0.35, 0.0),
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 30.0 },
            near: 0.5,
            far: 20.0,
        },
        lights: vec![
            Light::Ambient { color: Vec3::splat(0.15) },
            key_light(-(eye.normalize() + Vec3::Y).normalize(), 0.7),
            key_light(Vec3::new(0.3, -1.0, 0.2).normalize(), 0.3),
        ],
        objects,
        textures: Default::default(),
    };
    Ok(render(&scene, &RenderOptions::default())?.color)
}

/// A sphere of the material, seen along -z, lit by a white directional
/// light at `theta` from the view axis, azimuth `phi` from the right.
fn render_sphere(m: &Material, brdf: Brdf, theta: f32, phi: f32, panel: u32) -> Result<Vec<f32>> {
    let sphere = Shape::new(
        ShapeKind::Sphere,
        &[
            (ShapeParameter::Radius, ParameterValue::Length(1.0)),
            (ShapeParameter::Segments, ParameterValue::Count(128)),
            (ShapeParameter::Rings, ParameterValue::Count(64)),
        ],
    )
    .build();
    let towards_light = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
    let material = Material { brdf: Some(brdf), ..*m };
    let scene = Scene {
        image: panel_image(panel),
        shading: ShadingSettings::default(),
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 32.0 },
            near: 0.5,
            far: 20.0,
        },
        lights: vec![key_light(-towards_light, 1.0)],
        objects: vec![Object::new("sphere", Arc::new(sphere), material, Mat4::IDENTITY)],
        textures: Default::default(),
    };
    Ok(render(&scene, &RenderOptions::default())?.color)
}

fn mesh_of(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    let normals = vertex_normals(&positions, &triangles, NormalWeighting::Angle);
    Mesh { positions, normals, triangles, ..Mesh::default() }
}

// ---------------------------------------------------------------------------
// A small canvas: anti-aliased lines by coverage, in display colours.

struct Canvas {
    width: usize,
    height: usize,
    rgb: Vec<Vec3>,
}

impl Canvas {
    fn new(width: usize, height: usize, background: Vec3) -> Canvas {
        Canvas { width, height, rgb: vec![background; width * height] }
    }

    /// Blend `colour` over pixel (x, y) with weight `a`; additively when
    /// `add` (so the three channels' curves add to white where they
    /// coincide).
    fn blend(&mut self, x: i64, y: i64, colour: Vec3, a: f32, add: bool) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || a <= 0.0 {
            return;
        }
        let p = &mut self.rgb[y as usize * self.width + x as usize];
        *p = if add { (*p + colour * a.min(1.0)).min(Vec3::ONE) } else { p.lerp(colour, a.min(1.0)) };
    }

    /// A segment `width` pixels wide: each pixel near it covered by the
    /// distance from its centre to the segment.
    fn line(&mut self, a: (f32, f32), b: (f32, f32), colour: Vec3, width: f32) {
        self.stroke(a, b, colour, width, false);
    }

    /// [`Canvas::line`], blended as [`Canvas::blend`] says.
    fn stroke(&mut self, a: (f32, f32), b: (f32, f32), colour: Vec3, width: f32, add: bool) {
        let (ax, ay, bx, by) = (a.0, a.1, b.0, b.1);
        let pad = width + 1.0;
        let (x0, x1) = ((ax.min(bx) - pad).floor() as i64, (ax.max(bx) + pad).ceil() as i64);
        let (y0, y1) = ((ay.min(by) - pad).floor() as i64, (ay.max(by) + pad).ceil() as i64);
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let t = if len2 > 0.0 { (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                let (qx, qy) = (ax + t * dx - px, ay + t * dy - py);
                let d = (qx * qx + qy * qy).sqrt();
                self.blend(x, y, colour, 0.5 * width + 0.5 - d, add);
            }
        }
    }

    fn polyline(&mut self, points: &[(f32, f32)], colour: Vec3, width: f32) {
        for pair in points.windows(2) {
            self.line(pair[0], pair[1], colour, width);
        }
    }

    /// A curve of one colour channel: drawn on a layer of its own and added,
    /// so that overlapping segments of one curve do not add up.
    fn channel_curve(&mut self, points: &[(f32, f32)], colour: Vec3, width: f32) {
        let mut layer = Canvas::new(self.width, self.height, Vec3::ZERO);
        for pair in points.windows(2) {
            layer.stroke(pair[0], pair[1], Vec3::ONE, width, false);
        }
        for (p, cover) in self.rgb.iter_mut().zip(&layer.rgb) {
            if cover.x > 0.0 {
                *p = (*p + colour * cover.x).min(Vec3::ONE);
            }
        }
    }

    /// Copy an RGBA panel (`side` square, already encoded) to (x0, y0).
    fn paste(&mut self, x0: usize, y0: usize, side: u32, rgba: &[f32]) {
        let side = side as usize;
        for y in 0..side {
            for x in 0..side {
                let i = 4 * (y * side + x);
                self.rgb[(y0 + y) * self.width + x0 + x] = Vec3::new(rgba[i], rgba[i + 1], rgba[i + 2]);
            }
        }
    }

    /// Thin lines between the four panels.
    fn frame_panels(&mut self, p: usize) {
        let (w, h) = (self.width as f32, self.height as f32);
        let s = p as f32;
        self.line((s, 0.0), (s, h), AXIS, 1.0);
        self.line((0.0, s), (w, s), AXIS, 1.0);
    }

    fn rgba(&self) -> Vec<f32> {
        self.rgb.iter().flat_map(|c| [c.x, c.y, c.z, 1.0]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lambert(k: f32) -> Material {
        Material { diffuse: Vec3::splat(k), specular: Vec3::ZERO, brdf: Some(Brdf::Lambert), ..Material::default() }
    }

    #[test]
    fn lambert_albedo_is_its_diffuse_reflectance() {
        // f_r = k_d / pi everywhere: rho = k_d for any incidence (the
        // midpoint sum of mu over [0, 1] is exact for a linear integrand).
        for theta in [0.0f32, 30.0, 80.0] {
            let a = albedo(&lambert(0.6), Brdf::Lambert, direction(theta.to_radians(), 0.3));
            assert!((a - Vec3::splat(0.6)).abs().max_element() < 1e-4, "{theta}: {a}");
        }
    }

    #[test]
    fn lambert_polar_plot_is_flat_at_k_d_over_pi() {
        let s = sheet(&lambert(0.5), Brdf::Lambert, &SheetOptions { panel: 64, ..SheetOptions::default() }).unwrap();
        assert_eq!(s.polar.len(), POLAR_SAMPLES);
        for (angle, f) in &s.polar {
            if angle.abs() < 89.9 {
                assert!((*f - Vec3::splat(0.5 / PI)).abs().max_element() < 1e-6, "{angle}: {f}");
            }
        }
        assert_eq!(s.rgba.len(), 4 * 128 * 128);
    }

    #[test]
    fn the_phong_lobe_peaks_at_the_mirror_direction() {
        // Phong's (R.V)^n is largest where V is L's mirror image: at -theta
        // in the plane of incidence.
        let m = Material {
            diffuse: Vec3::ZERO,
            specular: Vec3::ONE,
            shininess: 60.0,
            brdf: Some(Brdf::Phong),
            ..Material::default()
        };
        let s =
            sheet(&m, Brdf::Phong, &SheetOptions { theta_deg: 40.0, panel: 64, ..SheetOptions::default() }).unwrap();
        let peak = s.polar.iter().max_by(|a, b| a.1.y.total_cmp(&b.1.y)).unwrap().0;
        assert!((peak + 40.0).abs() <= 0.5, "peak at {peak}");
    }

    #[test]
    fn gooch_sheets_plot_the_ramp_from_cool_to_warm() {
        // Seen along the normal (v = n), the light at angle a from it: the
        // tones t k_warm + (1 - t) k_cool with t = (1 + cos a) / 2, plus the
        // highlight (N.H)^n where the light is above (a hand calculation
        // from the paper's definitions; H = normalize(l + n)).
        let m = Material {
            diffuse: Vec3::new(0.6, 0.2, 0.1),
            specular: Vec3::splat(0.5),
            shininess: 10.0,
            brdf: Some(Brdf::Gooch),
            ..Material::default()
        };
        let p = m.params;
        let s = sheet(&m, Brdf::Gooch, &SheetOptions { panel: 64, ..SheetOptions::default() }).unwrap();
        assert_eq!(s.quantity, Quantity::Response);
        assert_eq!(s.curve.len(), TRANSFER_ANGLES);
        for &(a, value) in &s.curve {
            let c = a.to_radians().cos();
            let t = (1.0 + c) / 2.0;
            let tones = (p.warm + p.gooch_beta * m.diffuse) * t + (p.cool + p.gooch_alpha * m.diffuse) * (1.0 - t);
            let highlight = if c > 0.0 { ((1.0 + c) / 2.0).sqrt().powf(10.0) * 0.5 } else { 0.0 };
            let want = tones + Vec3::splat(highlight);
            assert!((value - want).abs().max_element() < 2e-5, "{a}: {value} against {want}");
        }
    }

    #[test]
    fn toon_sheets_plot_the_bands() {
        // Three uniform thresholds (bands = 4): N.L in bands of thirds, no
        // specular; the curve steps at 75.5, 60 and 41.4 degrees
        // (acos 0.25, 0.5, 0.75) and is 0 from 90 on.
        let mut m =
            Material { diffuse: Vec3::ONE, specular: Vec3::ZERO, brdf: Some(Brdf::Toon), ..Material::default() };
        m.params.toon_thresholds = [0.25, 0.5, 0.75, 2.0];
        m.params.toon_count = 3;
        let s = sheet(&m, Brdf::Toon, &SheetOptions { panel: 64, ..SheetOptions::default() }).unwrap();
        for &(a, value) in &s.curve {
            let c = a.to_radians().cos();
            let band = [0.25, 0.5, 0.75].iter().filter(|&&t| c >= t).count() as f32 / 3.0;
            let want = if c > 0.0 { band } else { 0.0 };
            assert_eq!(value, Vec3::splat(want), "{a}");
        }
    }

    #[test]
    fn bad_angles_are_refused() {
        let m = Material::default();
        let err = sheet(&m, Brdf::Lambert, &SheetOptions { theta_deg: 90.0, ..SheetOptions::default() })
            .unwrap_err()
            .to_string();
        assert!(err.contains("[0, 90)"), "{err}");
    }
}
