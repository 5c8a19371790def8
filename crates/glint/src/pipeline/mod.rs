//! The rendering pipeline: scene -> transform/clip -> raster -> shade -> resolve.
//! (Being written; the signatures below are final.)

use crate::camera::CameraMatrices;
use crate::error::Result;
use crate::frame::{AovSet, Frame};
use crate::scene::{ImageSettings, Scene, ShadingSettings};

/// Per-render choices that are not part of the scene.
#[derive(Debug, Clone, Copy, Default)]
pub struct RenderOptions {
    /// Which AOV buffers to compute besides the colour.
    pub aovs: AovSet,
}

/// World-space geometry prepared once and reusable for many views.
#[derive(Debug)]
pub struct PreparedScene {}

impl PreparedScene {
    /// Validate the scene and move its geometry to world space.
    pub fn new(scene: &Scene) -> Result<PreparedScene> {
        let _ = scene;
        unimplemented!("pipeline in progress")
    }

    /// Render one view.
    pub fn render(&self, view: &CameraMatrices, image: &ImageSettings, shading: &ShadingSettings, options: &RenderOptions) -> Result<Frame> {
        let _ = (view, image, shading, options);
        unimplemented!("pipeline in progress")
    }
}

/// Render `scene` through its own camera.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<Frame> {
    let prepared = PreparedScene::new(scene)?;
    let view = CameraMatrices::new(&scene.camera, scene.image.width, scene.image.height);
    prepared.render(&view, &scene.image, &scene.shading, options)
}
