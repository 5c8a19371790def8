//! # glint
//!
//! A headless CPU renderer of the classic shading pipeline: triangle meshes
//! under local illumination, the Blinn-Phong model term by term, OpenGL's
//! lights and materials, z-buffer rasterization with flat, Gouraud and Phong
//! interpolation.
//!
//! ## The pipeline, stage by stage
//!
//! | stage | module |
//! | --- | --- |
//! | scene (what to draw) | [`scene`], [`mesh`], [`material`], [`light`], [`camera`] |
//! | transform and clip | [`pipeline::vertex`], [`pipeline::clip`] |
//! | raster (visibility) | [`pipeline::raster`] |
//! | shade (the equation) | [`shade`] |
//! | resolve (filter, encode) | [`pipeline::resolve`], [`frame`], [`output`] |
//!
//! ## Conventions (stated once; see also `docs/conventions.md`)
//!
//! - World space is right-handed; +y is up by default (`camera.up`).
//! - Column vectors: a point maps as `p' = M p`; matrices are named
//!   `b_from_a` so that compositions read right to left.
//! - View space is OpenGL's eye space (eye at origin, looking down -z); clip
//!   space is OpenGL's (NDC z = -1 at the near plane).
//! - Angles are degrees in scene files and in the public light/camera types
//!   (`cutoff_deg`, `fov_y_deg`) and radians inside computations.
//! - Pixel (x, y) covers `[x, x+1] x [y, y+1]` with row 0 at the top; its
//!   centre is `(x + 0.5, y + 0.5)`. Front faces are counter-clockwise as
//!   seen by the camera.
//! - Directions: `N` is the outward unit normal; `L` points from the surface
//!   to the light; `V` from the surface to the eye; a directional light's and
//!   a spot light's `direction` is the way the light travels.
//! - Colours are linear RGB triples, one equation per channel.
//!
//! ## Example
//!
//! ```
//! use std::sync::Arc;
//! use glint::{Scene, Object, Material, Light, DirectionalLight, LightColor, RenderOptions};
//! use glam::{Mat4, Vec3};
//!
//! let mut scene = Scene::default();
//! scene.image.width = 64;
//! scene.image.height = 48;
//! let sphere = Arc::new(glint::mesh::shapes::uv_sphere(1.0, 32, 16));
//! scene.objects.push(Object::new("sphere", sphere, Material::preset("brass").unwrap(), Mat4::IDENTITY));
//! scene.lights.push(Light::Directional(DirectionalLight { shadows: false,
//!     direction: Vec3::new(-1.0, -1.0, -1.0).normalize(),
//!     color: LightColor::default(),
//! }));
//! let frame = glint::render(&scene, &RenderOptions::default()).unwrap();
//! assert!(frame.stats.covered_pixels > 0);
//! ```

#![warn(missing_docs)]

pub mod brdf_view;
pub mod budget;
pub mod camera;
pub mod dataset;
pub mod error;
pub mod frame;
pub mod light;
pub mod material;
pub mod mesh;
pub mod names;
pub mod output;
pub mod pipeline;
pub mod scene;
// Internals, public only for the benches and tests (as are the stage modules
// of `pipeline`): not API, hidden from the docs, so that a redesign breaks no
// user. The API is what this file re-exports, and the modules above.
#[doc(hidden)]
pub mod shade;
pub mod texture;
#[doc(hidden)]
pub mod wide;

/// The most worker threads a render may be given: `glint --threads` and
/// Python's `threads=` / `glint.set_threads` hold their argument to it.
pub const MAX_THREADS: usize = 1024;

pub use budget::MemoryBudget;
pub use camera::{Camera, CameraMatrices, Projection};
pub use error::{Error, ErrorKind, Result};
pub use frame::{Aov, AovBuffer, AovSet, Frame, RenderStats, StageTimes};
pub use light::{Attenuation, DirectionalLight, DiskLight, Light, LightColor, PointLight, RectLight, SpotLight};
pub use material::{Brdf, BrdfParams, Distribution, Fresnel, Geometry, Material, WardForm};
pub use mesh::Mesh;
pub use names::{EnumNames, UnknownName};
pub use pipeline::{render, PreparedScene, RenderOptions};
pub use scene::{Cull, ImageSettings, Interpolation, Object, Outline, OutputEncoding, Scene, ShadingSettings};
/// The instruction set renders run on, chosen at run time (`GLINT_CPU`).
pub use wide::isa::{Cpu, CPU_ENV};
