//! The outline image pass through the whole pipeline, on a picture whose
//! every pixel can be worked out by hand.

mod common;

use glam::{Mat4, Vec3};
use glint::{Aov, Brdf, Light, Material, Projection};

use common::*;

/// `[image] outline` on a hand-checkable picture: an orthographic camera
/// whose view is 16 world units tall on 16 x 16 pixels (a pixel a unit), a
/// square from -4 to 4 facing it, so the square covers exactly the pixels
/// 4..12 of each axis (pixel centres 4.5 ..= 11.5). The outline pixels are
/// the square's pixels within `width` of its border, nothing else changes,
/// for any model, supersampled or not; the AOVs asked for are unchanged and
/// those the pass reads but were not asked for are not returned.
#[test]
fn outline_is_the_silhouette_border_of_the_given_width() {
    use glint::{Outline, RenderOptions};
    let cam = camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, Projection::Orthographic { height: 16.0 });
    for (model, samples) in [(Brdf::BlinnPhong, 1), (Brdf::Toon, 1), (Brdf::Lambert, 2)] {
        let mut s = scene(16, 16, cam);
        s.image.samples = samples;
        s.image.background = Vec3::new(0.0, 0.0, 1.0);
        s.lights.push(Light::Ambient { color: Vec3::ONE });
        let material = Material { brdf: Some(model), ..Material::default() };
        s.objects.push(object("square", rect_facing_z(-4.0, 4.0, -4.0, 4.0, 0.0), material, Mat4::IDENTITY));
        let plain = glint::render(&s, &RenderOptions::with_aovs(glint::AovSet::NONE)).unwrap();
        for width in [1u32, 2] {
            s.image.outline = Some(Outline { width, color: Vec3::new(1.0, 0.0, 0.0) });
            let frame = glint::render(&s, &RenderOptions::with_aovs(glint::AovSet::NONE)).unwrap();
            assert!(frame.aovs.is_empty());
            let k = width;
            for y in 0..16u32 {
                for x in 0..16u32 {
                    let inside = (4..12).contains(&x) && (4..12).contains(&y);
                    let border = inside && (x < 4 + k || x >= 12 - k || y < 4 + k || y >= 12 - k);
                    let expected = if border { [1.0, 0.0, 0.0, 1.0] } else { plain.pixel(x, y) };
                    assert_eq!(frame.pixel(x, y), expected, "{model:?} samples {samples} width {width} at ({x}, {y})");
                }
            }
            // Asked for, the depth AOV comes back as it is without the pass.
            let with_depth = RenderOptions::with_aovs(glint::AovSet::NONE.with(Aov::Depth));
            let a = glint::render(&s, &with_depth).unwrap();
            assert_eq!(a.aovs.len(), 1);
            assert_eq!(a.color, frame.color);
            assert_eq!(aov(&a, Aov::Depth)[0], f32::INFINITY);
            assert_eq!(aov(&a, Aov::Depth)[8 * 16 + 8], 10.0);
        }
    }
}
