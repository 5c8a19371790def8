//! The outline image pass: silhouette and crease lines drawn over the
//! resolved picture (`[image] outline`, [`crate::scene::Outline`]), for any
//! reflectance model (commonly with `toon`).
//!
//! The rule, on the per-pixel depth and normal of the picture (those of the
//! depth and normal AOVs: each pixel's nearest covered sample; a pixel with
//! no covered sample is empty). A pixel `p` with a surface is drawn in the
//! outline colour when some pixel `q` of the image within `width` pixels of
//! it (Chebyshev distance: `|qx - px| <= width` and `|qy - py| <= width`)
//! is, relative to `p`:
//!
//! 1. **empty** (the silhouette against the background);
//! 2. **behind**: its depth `d_q > (1 + DEPTH_RATIO) d_p` (a silhouette
//!    against a farther surface; depth is the eye-space distance along the
//!    view axis), or
//! 3. **across a crease**: `n_p . n_q < CREASE_COS` (unit normals more than
//!    60 degrees apart) and `d_q >= d_p`.
//!
//! Lines so lie on the nearer surface, `width` pixels wide, and never on
//! the background; pixels outside the image count as nothing (no line along
//! the image's border). The outline colour replaces the pixel's colour
//! (encoded as the background is) with alpha 1.

use glam::Vec3;
use rayon::prelude::*;

use super::resolve::encode;
use crate::scene::{Outline, OutputEncoding};

/// A pixel whose neighbour is farther than `1 + DEPTH_RATIO` times its own
/// depth is on a silhouette.
pub const DEPTH_RATIO: f32 = 0.1;

/// The cosine of the crease angle, 60 degrees: neighbouring normals less
/// alike than this make a crease.
pub const CREASE_COS: f32 = 0.5;

/// Draw `outline` into `color` (RGBA rows of `width` pixels, encoded as
/// `output`) from the picture's `depth` (one value a pixel, +inf where
/// empty) and `normal` (three a pixel).
pub fn apply(
    outline: &Outline,
    output: OutputEncoding,
    width: usize,
    depth: &[f32],
    normal: &[f32],
    color: &mut [f32],
) {
    if width == 0 {
        return;
    }
    let height = depth.len() / width;
    let ink = encode(outline.color, output).extend(1.0).to_array();
    let reach = outline.width as usize;
    let normal_at = |i: usize| Vec3::new(normal[3 * i], normal[3 * i + 1], normal[3 * i + 2]);
    color.par_chunks_mut(4 * width).enumerate().for_each(|(y, row)| {
        let rows = y.saturating_sub(reach)..(y + reach + 1).min(height);
        for x in 0..width {
            let p = y * width + x;
            let d = depth[p];
            if !d.is_finite() {
                continue;
            }
            let n = normal_at(p);
            let columns = x.saturating_sub(reach)..(x + reach + 1).min(width);
            let edge = rows.clone().any(|qy| {
                columns.clone().any(|qx| {
                    let q = qy * width + qx;
                    let dq = depth[q];
                    !dq.is_finite() || dq > (1.0 + DEPTH_RATIO) * d || (dq >= d && n.dot(normal_at(q)) < CREASE_COS)
                })
            });
            if edge {
                row[4 * x..4 * x + 4].copy_from_slice(&ink);
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A picture of `w x h` pixels: depth from `depth(x, y)` (None: empty),
    /// normal +z everywhere covered; colour 0.5 grey.
    fn picture(w: usize, h: usize, depth: impl Fn(usize, usize) -> Option<f32>) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let mut d = vec![f32::INFINITY; w * h];
        let mut n = vec![0.0; 3 * w * h];
        for y in 0..h {
            for x in 0..w {
                if let Some(z) = depth(x, y) {
                    d[y * w + x] = z;
                    n[3 * (y * w + x) + 2] = 1.0;
                }
            }
        }
        (d, n, vec![0.5; 4 * w * h])
    }

    fn inked(color: &[f32], w: usize) -> Vec<(usize, usize)> {
        (0..color.len() / 4).filter(|&i| color[4 * i] == 1.0).map(|i| (i % w, i / w)).collect()
    }

    #[test]
    fn a_square_gets_a_border_of_the_given_width_inside_it() {
        // A square covering x, y in 2..8 of a 10 x 10 picture.
        let (w, h) = (10, 10);
        let inside = |x: usize, y: usize| (2..8).contains(&x) && (2..8).contains(&y);
        for width in 1..=3 {
            let (d, n, mut c) = picture(w, h, |x, y| inside(x, y).then_some(5.0));
            apply(&Outline { width, color: Vec3::new(1.0, 0.0, 0.0) }, OutputEncoding::None, w, &d, &n, &mut c);
            // By hand: the square's pixels within `width` of its edge.
            let k = width as usize;
            let expected: Vec<(usize, usize)> = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| inside(x, y) && (x < 2 + k || x >= 8 - k || y < 2 + k || y >= 8 - k))
                .collect();
            assert_eq!(inked(&c, w), expected, "width {width}");
            // The ink is the colour with alpha 1; the rest is untouched.
            let first = 4 * (2 * w + 2);
            assert_eq!(c[first..first + 4], [1.0, 0.0, 0.0, 1.0]);
            // The centre (5, 5) is 3 pixels from the edge: inked at width 3 only.
            let centre = if width == 3 { [1.0, 0.0, 0.0, 1.0] } else { [0.5; 4] };
            assert_eq!(c[4 * (5 * w + 5)..4 * (5 * w + 5) + 4], centre);
        }
    }

    #[test]
    fn depth_steps_and_creases_draw_on_the_nearer_side() {
        // Left half at depth 1, right half at 1.2 (20 % farther: a step),
        // then at 1.05 (5 %: none).
        let (w, h) = (8, 3);
        for (far, lines) in [(1.2, vec![3]), (1.05, vec![])] {
            let (d, n, mut c) = picture(w, h, |x, _| Some(if x < 4 { 1.0 } else { far }));
            apply(&Outline { width: 1, color: Vec3::ONE }, OutputEncoding::None, w, &d, &n, &mut c);
            let columns: Vec<usize> = inked(&c, w).iter().filter(|p| p.1 == 1).map(|p| p.0).collect();
            assert_eq!(columns, lines, "far {far}");
        }
        // One depth, normals +z on the left and 70 degrees away on the right
        // (cos 70 = 0.342 < 0.5): both sides of the crease; at 50 degrees
        // (cos 50 = 0.643) none.
        for (degrees, lines) in [(70.0f32, vec![3, 4]), (50.0, vec![])] {
            let (d, mut n, mut c) = picture(w, h, |_, _| Some(2.0));
            let (s, co) = degrees.to_radians().sin_cos();
            for y in 0..h {
                for x in 4..w {
                    n[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(&[s, 0.0, co]);
                }
            }
            apply(&Outline { width: 1, color: Vec3::ONE }, OutputEncoding::None, w, &d, &n, &mut c);
            let columns: Vec<usize> = inked(&c, w).iter().filter(|p| p.1 == 1).map(|p| p.0).collect();
            assert_eq!(columns, lines, "{degrees} degrees");
        }
    }

    #[test]
    fn the_ink_is_encoded_like_the_background() {
        let (d, n, mut c) = picture(3, 1, |x, _| (x == 1).then_some(1.0));
        apply(&Outline { width: 1, color: Vec3::splat(0.5) }, OutputEncoding::Srgb, 3, &d, &n, &mut c);
        // sRGB of 0.5: 1.055 * 0.5^(1/2.4) - 0.055 = 0.735357.
        assert!((c[4] - 0.735357).abs() < 1e-5, "{}", c[4]);
        assert_eq!(c[7], 1.0);
        assert_eq!(c[0..4], [0.5; 4]);
    }
}
