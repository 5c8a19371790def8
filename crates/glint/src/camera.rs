//! The pinhole (perspective) and orthographic cameras.
//!
//! Matrices are named by the spaces they map, so that a composition reads
//! right to left: `clip_from_world = clip_from_view * view_from_world`.
//! View space is OpenGL's eye space: right-handed, the eye at the origin
//! looking down -z, +y up. Clip space is OpenGL's: after the divide by w,
//! x, y and z all lie in [-1, 1], z = -1 on the near plane.

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};

/// How the camera projects view space onto the image plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// A pinhole camera with the given vertical field of view, in degrees.
    Perspective {
        /// Vertical field of view in degrees, in (0, 180).
        fov_y_deg: f32,
    },
    /// Parallel projection; `height` is the world-space height of the view.
    Orthographic {
        /// Height of the view volume in world units, > 0.
        height: f32,
    },
}

impl Projection {
    /// The field of view in (0, 180) degrees, or the orthographic height
    /// finite and > 0. The field is `fov_y` or `height`.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Projection::Perspective { fov_y_deg } if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) => {
                Err(Error::field("fov_y", format!("must be in (0, 180) degrees, got {fov_y_deg}")))
            }
            Projection::Orthographic { height } if !(height.is_finite() && height > 0.0) => {
                Err(Error::field("height", format!("must be a finite number > 0, got {height}")))
            }
            _ => Ok(()),
        }
    }
}

/// A look-at camera. The aspect ratio comes from the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The centre of projection, in world space.
    pub eye: Vec3,
    /// A point the camera looks at.
    pub target: Vec3,
    /// Which way is up; need not be perpendicular to the view direction.
    pub up: Vec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Distance to the near clipping plane, > 0.
    pub near: f32,
    /// Distance to the far clipping plane, > near.
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 45.0 },
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The rigid transform from world space to view (eye) space (gluLookAt).
    pub fn view_from_world(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// The projection from view space to clip space (gluPerspective or glOrtho),
    /// for an image of the given width / height.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective { fov_y_deg } => {
                Mat4::perspective_rh_gl(fov_y_deg.to_radians(), aspect, self.near, self.far)
            }
            Projection::Orthographic { height } => {
                let h = 0.5 * height;
                let w = h * aspect;
                Mat4::orthographic_rh_gl(-w, w, -h, h, self.near, self.far)
            }
        }
    }

    /// Check every value and the view they make. Errors name the field
    /// relative to the camera (`far`, `up`); callers prefix it (`camera`).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("eye", self.eye), ("target", self.target), ("up", self.up)] {
            if !v.is_finite() {
                return Err(Error::field(name, "must be finite"));
            }
        }
        self.projection.validate()?;
        Camera::validate_clipping(self.near, self.far)?;
        let Some(forward) = (self.target - self.eye).try_normalize() else {
            return Err(Error::field("target", format!("must differ from eye ({})", fmt_vec(self.eye))));
        };
        let up = self.up.normalize_or_zero();
        if up.cross(forward).length() < 1e-5 {
            return Err(Error::field(
                "up",
                format!(
                    "{} is zero or parallel to the view direction (target - eye = {})",
                    fmt_vec(self.up),
                    fmt_vec(forward)
                ),
            ));
        }
        Ok(())
    }

    /// The rule for `near` on its own: finite and > 0 (`far` must also
    /// exceed it, which [`Camera::validate`] checks).
    pub fn validate_near(near: f32) -> Result<()> {
        if near.is_finite() && near > 0.0 {
            Ok(())
        } else {
            Err(Error::field("near", format!("must be a finite number > 0, got {near}")))
        }
    }

    /// The rule for the clipping planes: `near` ([`Camera::validate_near`])
    /// and `far` finite and greater. Also the rule of cameras given by
    /// matrices (Python's `Camera.from_opencv`).
    pub fn validate_clipping(near: f32, far: f32) -> Result<()> {
        Camera::validate_near(near)?;
        if far.is_finite() && far > near {
            Ok(())
        } else {
            Err(Error::field("far", format!("must be finite and greater than near ({near}), got {far}")))
        }
    }

    /// The rule for `up` on its own: not the zero vector (it must also not
    /// be parallel to the view direction, which [`Camera::validate`] checks).
    pub fn validate_up(up: Vec3) -> Result<()> {
        if up == Vec3::ZERO {
            Err(Error::field("up", "must not be the zero vector"))
        } else {
            Ok(())
        }
    }

    /// The unit vector from the target back to the eye: OpenGL's infinite
    /// viewer direction `V = (0, 0, 1)` in eye space, expressed in world space.
    pub fn backward(&self) -> Vec3 {
        (self.eye - self.target).normalize()
    }
}

fn fmt_vec(v: Vec3) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

/// The matrices the pipeline needs for one view; built from a [`Camera`] or
/// given directly (for cameras defined by intrinsics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMatrices {
    /// World to eye space; must be rigid (rotation and translation).
    pub view_from_world: Mat4,
    /// Eye to clip space.
    pub clip_from_view: Mat4,
}

impl CameraMatrices {
    /// The matrices of `camera` for an image of `width` x `height` pixels.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        CameraMatrices {
            view_from_world: camera.view_from_world(),
            clip_from_view: camera.clip_from_view(width as f32 / height as f32),
        }
    }

    /// `clip_from_view * view_from_world`.
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view * self.view_from_world
    }

    /// The eye position in world space.
    pub fn eye(&self) -> Vec3 {
        self.view_from_world.inverse().transform_point3(Vec3::ZERO)
    }

    /// The infinite viewer's `V`: eye-space +z in world space.
    pub fn backward(&self) -> Vec3 {
        self.view_from_world.inverse().transform_vector3(Vec3::Z).normalize()
    }
}
