//! Explanations for empty and black pictures.
//!
//! A renderer that silently writes a black image leaves the user guessing
//! between a dozen causes. The pipeline counts what happened to every
//! triangle ([`glint::RenderStats`]); from those counts, the scene's lights
//! and materials and the pixels themselves this module names the likely cause
//! in one line. These are warnings: the picture is still written.

use glint::{Aov, Cull, Frame, Scene};

use crate::common::text_vec3;

/// A colour channel below this quantizes to 0 in an 8-bit file.
const BLACK: f32 = 0.5 / 255.0;

/// Warnings (without the `glint: warning:` prefix) about why `frame`, rendered
/// from `scene`, shows nothing or only black surfaces. Empty when the picture
/// looks normal. `alpha` gives the alpha AOV of the same render (by rendering
/// again) for a frame without one; it is called only when the colours and
/// counts cannot tell which pixels are covered (see
/// [`covered_pixels_are_black`]), and `None` from it means "no warning".
pub fn diagnose(scene: &Scene, frame: &Frame, alpha: impl FnOnce() -> Option<Vec<f32>>) -> Vec<String> {
    let mut warnings: Vec<String> = scene.untextured_reason().into_iter().chain(scene.unshadowed_reason()).collect();
    warnings.extend(diagnose_picture(scene, frame, alpha));
    warnings
}

/// The warnings of [`diagnose`] about the picture itself.
fn diagnose_picture(scene: &Scene, frame: &Frame, alpha: impl FnOnce() -> Option<Vec<f32>>) -> Vec<String> {
    let stats = frame.stats;
    let triangles = stats.triangles.max(scene.triangle_count());
    if triangles == 0 {
        return vec!["the scene has no triangles: the picture is only the background".to_string()];
    }
    if stats.covered_pixels == 0 {
        return vec![nothing_visible(scene, frame)];
    }
    if covered_pixels_are_black(frame, alpha) {
        return vec![black_surfaces(scene)];
    }
    Vec::new()
}

fn nothing_visible(scene: &Scene, frame: &Frame) -> String {
    let stats = frame.stats;
    let total = stats.triangles;
    let camera = &scene.camera;
    if stats.outside == total {
        format!(
            "nothing is visible: all {total} triangles are outside the view (camera looking away? eye = {}, target = {})",
            text_vec3(camera.eye),
            text_vec3(camera.target)
        )
    } else if stats.culled == total {
        let side = match scene.shading.cull {
            Cull::Front => "front",
            Cull::Back | Cull::None => "back",
        };
        format!(
            "nothing is visible: all {total} triangles were culled as {side} faces (try cull = \"none\" in [shading], or check the winding: front faces are counter-clockwise as the camera sees them)"
        )
    } else if stats.degenerate == total {
        format!("nothing is visible: all {total} triangles are degenerate (zero area or non-finite positions)")
    } else {
        format!(
            "nothing is visible: of {total} triangles {} are outside the view, {} culled, {} degenerate, and the {} rasterized cover no pixel centre (too small or too far away? eye = {}, target = {})",
            stats.outside,
            stats.culled,
            stats.degenerate,
            stats.rasterized,
            text_vec3(camera.eye),
            text_vec3(camera.target)
        )
    }
}

/// Whether every pixel a surface covers has a colour that writes as black.
///
/// The alpha AOV (alpha > 0) tells which pixels are covered. Without it, the
/// count of black pixels `k` mostly decides: every uncovered pixel has the
/// background's colour, so with `n` pixels of which `c` are covered
/// (`stats.covered_pixels`), a black background gives `k = n` exactly when
/// the covered pixels are all black, and any other background gives `k = c`
/// exactly then. `k = n` answers yes either way, and `k` equal to neither
/// answers no; only `k = c < n` needs to know the background's blackness
/// after encoding, and there `alpha` is asked for.
fn covered_pixels_are_black(frame: &Frame, alpha: impl FnOnce() -> Option<Vec<f32>>) -> bool {
    let is_black = |rgba: &[f32]| rgba[..3].iter().all(|&c| c < BLACK);
    let all_covered_black =
        |alpha: &[f32]| frame.color.chunks_exact(4).zip(alpha).all(|(rgba, &a)| a <= 0.0 || is_black(rgba));
    if let Some(buffer) = frame.aov(Aov::Alpha) {
        return all_covered_black(&buffer.data);
    }
    let pixels = frame.color.len() / 4;
    let black = frame.color.chunks_exact(4).filter(|rgba| is_black(rgba)).count();
    if black == pixels {
        true
    } else if black != frame.stats.covered_pixels {
        false
    } else {
        alpha().is_some_and(|alpha| alpha.len() == pixels && all_covered_black(&alpha))
    }
}

fn black_surfaces(scene: &Scene) -> String {
    let emits = scene.objects.iter().flat_map(|o| &o.materials).any(|m| m.emission.max_element() > 0.0);
    if scene.lights.is_empty() && !emits {
        "the picture is black: the scene has no lights and no material emits (add a light)".to_string()
    } else {
        let kinds: Vec<&str> = scene.lights.iter().map(|l| l.kind_name()).collect();
        format!(
            "the picture is black: every lit colour came out 0 with {} light(s) [{}] (are all lights behind the surfaces? check their positions and directions)",
            scene.lights.len(),
            kinds.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat4, Vec3};
    use glint::{AovBuffer, DirectionalLight, Light, LightColor, Material, Mesh, Object, RenderStats};

    use super::*;

    fn one_triangle_scene() -> Scene {
        let mesh = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let mut scene = Scene::default();
        scene.objects.push(Object::new("tri", Arc::new(mesh), Material::default(), Mat4::IDENTITY));
        scene
    }

    /// A 2 x 1 frame: pixel 0 has colour `left` and alpha 1, pixel 1 is
    /// background colour `right` with alpha 0.
    fn frame(left: [f32; 3], right: [f32; 3], stats: RenderStats) -> Frame {
        Frame {
            width: 2,
            height: 1,
            color: vec![left[0], left[1], left[2], 1.0, right[0], right[1], right[2], 1.0],
            aovs: vec![AovBuffer { aov: Aov::Alpha, data: vec![1.0, 0.0] }],
            stats,
        }
    }

    /// The `alpha` argument for a frame that has the alpha AOV: never called.
    fn has_alpha() -> Option<Vec<f32>> {
        panic!("the frame has the alpha AOV: no second render is needed")
    }

    /// `frame` without its alpha AOV, as a plain render gives it.
    fn without_alpha(mut frame: Frame) -> Frame {
        frame.aovs.clear();
        frame
    }

    fn stats(outside: usize, culled: usize, degenerate: usize, covered_pixels: usize) -> RenderStats {
        RenderStats {
            triangles: 1,
            outside,
            culled,
            degenerate,
            rasterized: 1 - outside - culled - degenerate,
            covered_pixels,
        }
    }

    #[test]
    fn an_empty_scene_says_so() {
        let scene = Scene::default();
        let frame = frame([0.0; 3], [0.0; 3], RenderStats::default());
        let warnings = diagnose(&scene, &frame, has_alpha);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("no triangles"), "{warnings:?}");
    }

    #[test]
    fn all_outside_names_the_camera() {
        let scene = one_triangle_scene();
        let warnings = diagnose(&scene, &frame([0.0; 3], [0.0; 3], stats(1, 0, 0, 0)), has_alpha);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("camera looking away?"), "{warnings:?}");
        assert!(warnings[0].contains("eye = (0, 1, 5), target = (0, 0, 0)"), "{warnings:?}");
    }

    #[test]
    fn all_culled_suggests_cull_none() {
        let scene = one_triangle_scene();
        let warnings = diagnose(&scene, &frame([0.0; 3], [0.0; 3], stats(0, 1, 0, 0)), has_alpha);
        assert!(
            warnings[0].contains("culled as back faces") && warnings[0].contains("cull = \"none\""),
            "{warnings:?}"
        );
    }

    #[test]
    fn all_degenerate_says_degenerate() {
        let scene = one_triangle_scene();
        let warnings = diagnose(&scene, &frame([0.0; 3], [0.0; 3], stats(0, 0, 1, 0)), has_alpha);
        assert!(warnings[0].contains("degenerate"), "{warnings:?}");
    }

    #[test]
    fn black_without_lights_says_no_lights() {
        let scene = one_triangle_scene();
        let warnings = diagnose(&scene, &frame([0.0; 3], [0.0; 3], stats(0, 0, 0, 1)), has_alpha);
        assert!(warnings[0].contains("no lights"), "{warnings:?}");
    }

    #[test]
    fn black_with_lights_suggests_lights_behind() {
        let mut scene = one_triangle_scene();
        scene.lights.push(Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::Z,
            color: LightColor::default(),
        }));
        // The covered pixel is black; the background (not covered) is grey.
        let warnings = diagnose(&scene, &frame([0.0; 3], [0.5; 3], stats(0, 0, 0, 1)), has_alpha);
        assert!(warnings[0].contains("behind the surfaces") && warnings[0].contains("[directional]"), "{warnings:?}");
    }

    #[test]
    fn a_lit_picture_has_no_warnings() {
        let scene = one_triangle_scene();
        // 1/255 quantizes to 1, not black.
        assert!(diagnose(&scene, &frame([0.0, 1.0 / 255.0, 0.0], [0.0; 3], stats(0, 0, 0, 1)), has_alpha).is_empty());
        assert!(diagnose(&scene, &frame([0.8, 0.2, 0.1], [0.0; 3], stats(0, 0, 0, 1)), has_alpha).is_empty());
    }

    #[test]
    fn without_alpha_the_black_pixels_are_counted() {
        let mut scene = one_triangle_scene();
        scene.lights.push(Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::Z,
            color: LightColor::default(),
        }));
        let covered_one = stats(0, 0, 0, 1);
        // Every pixel black: the covered ones are, whatever the background.
        let warnings = diagnose(&scene, &without_alpha(frame([0.0; 3], [0.0; 3], covered_one)), has_alpha);
        assert!(warnings[0].contains("the picture is black"), "{warnings:?}");
        // No black pixel, one covered: a covered pixel is lit.
        assert!(diagnose(&scene, &without_alpha(frame([0.8; 3], [0.5; 3], covered_one)), has_alpha).is_empty());
        // Two covered, one black: one covered pixel is lit.
        let covered_two = RenderStats { covered_pixels: 2, ..covered_one };
        assert!(diagnose(&scene, &without_alpha(frame([0.0; 3], [0.5; 3], covered_two)), has_alpha).is_empty());
    }

    #[test]
    fn without_alpha_as_many_black_pixels_as_covered_ones_asks_for_alpha() {
        let mut scene = one_triangle_scene();
        scene.lights.push(Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::Z,
            color: LightColor::default(),
        }));
        let covered_one = stats(0, 0, 0, 1);
        // One black pixel, one covered: black surface on a grey background,
        // or a lit one on a black background; alpha tells which.
        let dark = without_alpha(frame([0.0; 3], [0.5; 3], covered_one));
        let warnings = diagnose(&scene, &dark, || Some(vec![1.0, 0.0]));
        assert!(warnings[0].contains("the picture is black"), "{warnings:?}");
        let lit = without_alpha(frame([0.0; 3], [0.5; 3], covered_one));
        assert!(diagnose(&scene, &lit, || Some(vec![0.0, 1.0])).is_empty());
        // No alpha to be had: no warning.
        assert!(diagnose(&scene, &dark, || None).is_empty());
    }
}
