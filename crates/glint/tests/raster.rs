//! Rasterization, clipping and visibility: coverage, the fill rule, the near
//! plane, depth order, culling, perspective-correct interpolation,
//! supersampled coverage, degenerate input and thread-count invariance.
//!
//! Design rule: every expected value comes from geometry computed here in
//! f64 (sample centres against rectangles, rays against planes, the lighting
//! equation evaluated by hand), never from glint's earlier output. Where a
//! sample centre lies so close to an edge that the 1/256-sample vertex snap
//! could decide either way, the tests classify the centre and four points
//! 0.01 sample around it, and assert only what holds either way.

mod common;

use glam::{DVec2, DVec3, Mat4, Vec3, Vec4};
use glint::pipeline::clip::{clip_triangle, ClipResult, ClipVertex};
use glint::pipeline::raster::{Rejected, SetupTriangle, Viewport, VisibilityBuffer, NO_TRIANGLE};
use glint::wide::f32x8;
use glint::{
    Aov, AovSet, Cull, DirectionalLight, Frame, Interpolation, Light, LightColor, Material, Mesh, Object, PointLight,
    Projection, RenderOptions, RenderStats, Scene, SpotLight,
};
use proptest::prelude::*;

use common::{aov, camera, ndc, object, perspective_ray, rect_facing_z, reversed, scene, Rng};

// ---------------------------------------------------------------------------
// Raster-level helpers

/// Clip and set up triangles the way the pipeline does (the clipped polygon
/// as a fan from its first vertex), with culling off.
fn setup_triangles(clip: &[Vec4], triangles: &[[usize; 3]], viewport: Viewport) -> Vec<SetupTriangle> {
    let mut out = Vec::new();
    for (index, t) in triangles.iter().enumerate() {
        let corner = |k: usize, bary: Vec3| ClipVertex { clip: clip[t[k]], bary };
        let pieces: Vec<[ClipVertex; 3]> = match clip_triangle(t.map(|i| clip[i])) {
            ClipResult::Inside => vec![[corner(0, Vec3::X), corner(1, Vec3::Y), corner(2, Vec3::Z)]],
            ClipResult::Outside => Vec::new(),
            ClipResult::Clipped(poly) => {
                let v = &poly.vertices;
                (1..poly.len - 1).map(|k| [v[0], v[k], v[k + 1]]).collect()
            }
        };
        for [a, b, c] in pieces {
            match viewport.setup([&a, &b, &c], index as u32, true, true) {
                Ok(s) => out.push(s),
                Err(Rejected::Culled) => panic!("triangle {index} culled with culling off"),
                // Off screen, or a clipped sliver that snapped to zero area:
                // either covers nothing.
                Err(_) => {}
            }
        }
    }
    out
}

/// Per sample of `viewport`: how many of `setup` cover it when each is
/// rasterized alone into its own buffer, and the last one that did.
fn coverage_counts(setup: &[SetupTriangle], viewport: Viewport) -> (Vec<u32>, Vec<u32>) {
    let n = (viewport.width * viewport.height) as usize;
    let mut counts = vec![0u32; n];
    let mut owner = vec![NO_TRIANGLE; n];
    let mut vis = VisibilityBuffer::with_capacity(n);
    for (i, t) in setup.iter().enumerate() {
        vis.reset([0, 0, viewport.width as i32, viewport.height as i32]);
        vis.rasterize(t, i as u32);
        for (s, hit) in row_major(&vis, viewport).into_iter().enumerate() {
            if hit != NO_TRIANGLE {
                assert_eq!(hit, i as u32, "a buffer holding one triangle names another");
                counts[s] += 1;
                owner[s] = hit;
            }
        }
    }
    (counts, owner)
}

/// The triangle index of every sample of a buffer covering all of
/// `viewport`, row by row.
fn row_major(vis: &VisibilityBuffer, viewport: Viewport) -> Vec<u32> {
    let (w, h) = (viewport.width as i32, viewport.height as i32);
    (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| vis.triangle[vis.slot(x, y)]).collect()
}

/// The triangle index of every sample (row by row) with all of `setup`
/// rasterized into one buffer, in order.
fn rasterize_all(setup: &[SetupTriangle], viewport: Viewport) -> Vec<u32> {
    let n = (viewport.width * viewport.height) as usize;
    let mut vis = VisibilityBuffer::with_capacity(n);
    vis.reset([0, 0, viewport.width as i32, viewport.height as i32]);
    for (i, t) in setup.iter().enumerate() {
        vis.rasterize(t, i as u32);
    }
    row_major(&vis, viewport)
}

/// The clip-space vertex that lands on screen point `p` (in samples) with NDC
/// depth `z` and clip w `w`.
fn clip_at(p: DVec2, z: f64, w: f64, viewport: Viewport) -> Vec4 {
    let n = ndc(p.x, p.y, viewport.width as f64, viewport.height as f64);
    Vec4::new((n.x * w) as f32, (n.y * w) as f32, (z * w) as f32, w as f32)
}

/// Classify a sample centre and four points 0.01 sample around it; `None`
/// when they disagree (the snap may decide either way).
fn robust_class<T: PartialEq>(centre: DVec2, class: impl Fn(DVec2) -> T) -> Option<T> {
    let c = class(centre);
    let d = 0.01;
    for o in [DVec2::new(d, 0.0), DVec2::new(-d, 0.0), DVec2::new(0.0, d), DVec2::new(0.0, -d)] {
        if class(centre + o) != c {
            return None;
        }
    }
    Some(c)
}

/// The centre of sample (or pixel) `(i, j)`.
fn sample_centre(i: u32, j: u32) -> DVec2 {
    DVec2::new(i as f64 + 0.5, j as f64 + 0.5)
}

// ---------------------------------------------------------------------------
// 1. Watertight, no double hits

/// A triangulation of a rectangle: a grid of `nx` x `ny` cells whose vertices
/// are jittered (boundary vertices only along the boundary), each cell split
/// along a random diagonal.
#[derive(Debug, Clone)]
struct JitteredGrid {
    nx: usize,
    ny: usize,
    /// Per vertex (row-major, `(nx + 1) x (ny + 1)`): 0 keeps the grid
    /// position, 1 jitters and snaps to half a sample (sample centres and
    /// the lines through them), 2 jitters and snaps to 1/256 sample; then the
    /// jitter in x and y as a fraction of a cell.
    placement: Vec<(u8, f64, f64)>,
    /// Per cell: true splits it along the (0,0)-(1,1) diagonal.
    diagonal: Vec<bool>,
    /// Per vertex: clip w for the perspective variant.
    w: Vec<f64>,
    /// Per vertex: NDC depth.
    z: Vec<f64>,
    /// Where the rectangle starts, in half samples.
    origin_half: (i32, i32),
}

fn jittered_grid(max_nx: usize, max_ny: usize) -> impl Strategy<Value = JitteredGrid> {
    (2..=max_nx, 2..=max_ny, -8i32..=6, -8i32..=6).prop_flat_map(|(nx, ny, ox, oy)| {
        let nv = (nx + 1) * (ny + 1);
        (
            prop::collection::vec((0u8..3, -0.25f64..0.25, -0.25f64..0.25), nv),
            prop::collection::vec(any::<bool>(), nx * ny),
            prop::collection::vec(0.25f64..4.0, nv),
            prop::collection::vec(-0.9f64..0.9, nv),
        )
            .prop_map(move |(placement, diagonal, w, z)| JitteredGrid {
                nx,
                ny,
                placement,
                diagonal,
                w,
                z,
                origin_half: (ox, oy),
            })
    })
}

impl JitteredGrid {
    /// Vertex positions over the rectangle from `origin` with cells of
    /// `cell`, jittered as `placement` says.
    fn vertices(&self, origin: DVec2, cell: DVec2) -> Vec<DVec2> {
        let mut out = Vec::with_capacity(self.placement.len());
        for j in 0..=self.ny {
            for i in 0..=self.nx {
                let (mode, jx, jy) = self.placement[j * (self.nx + 1) + i];
                let mut p = origin + DVec2::new(i as f64, j as f64) * cell;
                let quantum = match mode {
                    0 => None,
                    1 => Some(0.5),
                    _ => Some(1.0 / 256.0),
                };
                if let Some(q) = quantum {
                    let snap = |v: f64| (v / q).round() * q;
                    if i > 0 && i < self.nx {
                        p.x = snap(p.x + jx * cell.x);
                    }
                    if j > 0 && j < self.ny {
                        p.y = snap(p.y + jy * cell.y);
                    }
                }
                out.push(p);
            }
        }
        out
    }

    fn triangles(&self) -> Vec<[usize; 3]> {
        let v = |i: usize, j: usize| j * (self.nx + 1) + i;
        let mut out = Vec::new();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let (p00, p10, p01, p11) = (v(i, j), v(i + 1, j), v(i, j + 1), v(i + 1, j + 1));
                if self.diagonal[j * self.nx + i] {
                    out.extend_from_slice(&[[p00, p10, p11], [p00, p11, p01]]);
                } else {
                    out.extend_from_slice(&[[p00, p10, p01], [p10, p11, p01]]);
                }
            }
        }
        out
    }
}

/// Every triangle has positive signed area in the y-down screen frame (the
/// jitter did not fold the grid).
fn unfolded(vertices: &[DVec2], triangles: &[[usize; 3]]) -> bool {
    triangles.iter().all(|t| {
        let [a, b, c] = t.map(|i| vertices[i]);
        (b - a).perp_dot(c - a) > 0.0
    })
}

const GRID_VIEWPORT: Viewport = Viewport { width: 37, height: 29 };

/// Set up `grid` over the rectangle `[origin, origin + n cell]`, with w = 1
/// or the grid's own w, and check coverage against the rectangle: a sample
/// belongs to it when `x0 <= cx < x1` and `y0 <= cy < y1` (the top-left rule
/// is ownership of the point nudged right and, infinitesimally less, down).
fn check_partition(grid: &JitteredGrid, origin: DVec2, cell: DVec2, perspective: bool) -> Result<(), TestCaseError> {
    let vp = GRID_VIEWPORT;
    let vertices = grid.vertices(origin, cell);
    let triangles = grid.triangles();
    prop_assume!(unfolded(&vertices, &triangles));
    let clip: Vec<Vec4> = vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| clip_at(p, grid.z[i], if perspective { grid.w[i] } else { 1.0 }, vp))
        .collect();
    let setup = setup_triangles(&clip, &triangles, vp);
    let (counts, owner) = coverage_counts(&setup, vp);
    let all = rasterize_all(&setup, vp);
    let far = origin + DVec2::new(grid.nx as f64, grid.ny as f64) * cell;
    for j in 0..vp.height {
        for i in 0..vp.width {
            let c = sample_centre(i, j);
            let inside = origin.x <= c.x && c.x < far.x && origin.y <= c.y && c.y < far.y;
            let s = (j * vp.width + i) as usize;
            prop_assert_eq!(counts[s], u32::from(inside), "sample ({}, {}) at {:?}", i, j, c);
            // Drawn all together, each sample shows its one owner.
            prop_assert_eq!(all[s], owner[s], "sample ({}, {}) in the shared buffer", i, j);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A jittered triangulation of a rectangle covers every sample of the
    /// rectangle exactly once and nothing else, with w = 1, with random w
    /// per vertex, and when it is so large that the guard band clips it.
    #[test]
    fn triangulated_rectangle_is_watertight_without_double_hits(grid in jittered_grid(6, 5)) {
        // Rectangles from -4 to 40 x -4 to 31 samples, edges on multiples of
        // half a sample, partly off the 37 x 29 viewport.
        let origin = DVec2::new(grid.origin_half.0 as f64, grid.origin_half.1 as f64) * 0.5;
        let cell = DVec2::new(
            ((80 - grid.origin_half.0) / grid.nx as i32) as f64 * 0.5,
            ((62 - grid.origin_half.1) / grid.ny as i32) as f64 * 0.5,
        );
        check_partition(&grid, origin, cell, false)?;
        check_partition(&grid, origin, cell, true)?;
        // Far past the guard band (-55.5..92.5 x -43.5..72.5 samples): every
        // on-screen sample is inside, and the cut seams must match.
        let huge_origin = DVec2::new(-250.0, -230.0) + origin;
        let huge_cell = DVec2::new(540.0 / grid.nx as f64, 490.0 / grid.ny as f64);
        check_partition(&grid, huge_origin, huge_cell, true)?;
    }
}

/// The eye-space plane `Q(s, t) = (s, -h + a t, -t)` over a rectangle of
/// parameters, seen by a perspective camera at the origin looking down -z.
/// `t` is the eye-space depth, so `t < 0` lies behind the eye.
#[derive(Debug, Clone, Copy)]
struct TiltedGround {
    h: f64,
    a: f64,
    s_range: (f64, f64),
    t_range: (f64, f64),
}

const GROUND_FOV_DEG: f64 = 70.0;
const GROUND_NEAR: f64 = 0.5;
const GROUND_FAR: f64 = 100.0;

impl TiltedGround {
    fn point(&self, s: f64, t: f64) -> DVec3 {
        DVec3::new(s, -self.h + self.a * t, -t)
    }

    /// Whether the ray through screen point `p` (in samples) meets the
    /// rectangle between the near and far planes.
    fn visible_at(&self, p: DVec2, viewport: Viewport) -> bool {
        let (w, h) = (viewport.width as f64, viewport.height as f64);
        let d = perspective_ray(ndc(p.x, p.y, w, h), GROUND_FOV_DEG, w / h);
        // (s, -h + a t, -t) = depth * (dx, dy, -1)  =>  t = depth.
        let denom = self.a - d.y;
        if denom <= 0.0 {
            return false;
        }
        let depth = self.h / denom;
        let s = depth * d.x;
        (GROUND_NEAR..=GROUND_FAR).contains(&depth)
            && (self.s_range.0..=self.s_range.1).contains(&s)
            && (self.t_range.0..=self.t_range.1).contains(&depth)
    }
}

/// gluPerspective applied to an eye-space point, in f64, rounded to f32 at
/// the end (independent of glam's matrix).
fn perspective_clip(p: DVec3, aspect: f64) -> Vec4 {
    let f = 1.0 / (0.5 * GROUND_FOV_DEG).to_radians().tan();
    let (n, fa) = (GROUND_NEAR, GROUND_FAR);
    Vec4::new(
        (p.x * f / aspect) as f32,
        (p.y * f) as f32,
        ((fa + n) / (n - fa) * p.z + 2.0 * fa * n / (n - fa)) as f32,
        (-p.z) as f32,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// A jittered triangulation of a ground plane that runs from behind the
    /// eye to far away: after near-plane and guard-band clipping it still
    /// covers every visible sample once and nothing else.
    #[test]
    fn clipped_ground_plane_is_watertight_without_double_hits(
        grid in jittered_grid(6, 8),
        h in 0.08f64..0.3,
        a in -0.05f64..0.05,
        half_width in 2.0f64..20.0,
        t0 in -3.0f64..-0.2,
        t1 in 5.0f64..40.0,
    ) {
        let vp = GRID_VIEWPORT;
        let aspect = vp.width as f64 / vp.height as f64;
        let ground = TiltedGround { h, a, s_range: (-half_width, half_width), t_range: (t0, t1) };
        // The grid lives in (s, t) parameter space.
        let origin = DVec2::new(-half_width, t0);
        let cell = DVec2::new(2.0 * half_width / grid.nx as f64, (t1 - t0) / grid.ny as f64);
        let params = grid.vertices(origin, cell);
        let triangles = grid.triangles();
        prop_assume!(unfolded(&params, &triangles));
        let clip: Vec<Vec4> = params.iter().map(|q| perspective_clip(ground.point(q.x, q.y), aspect)).collect();
        let setup = setup_triangles(&clip, &triangles, vp);
        let (counts, owner) = coverage_counts(&setup, vp);
        let all = rasterize_all(&setup, vp);
        let mut checked = 0;
        for j in 0..vp.height {
            for i in 0..vp.width {
                let s = (j * vp.width + i) as usize;
                prop_assert!(counts[s] <= 1, "sample ({}, {}) drawn {} times", i, j, counts[s]);
                prop_assert_eq!(all[s], owner[s]);
                if let Some(visible) = robust_class(sample_centre(i, j), |p| ground.visible_at(p, vp)) {
                    prop_assert_eq!(counts[s], u32::from(visible), "sample ({}, {})", i, j);
                    checked += u32::from(visible);
                }
            }
        }
        // The plane is seen: the test is not vacuous.
        prop_assert!(checked > 0);
    }
}

// ---------------------------------------------------------------------------
// 2. Fill rule on shared edges through sample centres

/// Rasterize each triangle alone (given in screen samples, w = 1, either
/// winding) and return its coverage mask.
fn masks(triangles: &[[DVec2; 3]], viewport: Viewport) -> Vec<Vec<bool>> {
    triangles
        .iter()
        .map(|tri| {
            let v = tri.map(|p| ClipVertex { clip: clip_at(p, 0.0, 1.0, viewport), bary: Vec3::X });
            let t = viewport.setup([&v[0], &v[1], &v[2]], 0, true, true).expect("a proper triangle");
            let n = (viewport.width * viewport.height) as usize;
            let mut vis = VisibilityBuffer::with_capacity(n);
            vis.reset([0, 0, viewport.width as i32, viewport.height as i32]);
            vis.rasterize(&t, 0);
            row_major(&vis, viewport).into_iter().map(|i| i != NO_TRIANGLE).collect()
        })
        .collect()
}

#[test]
fn shared_vertical_edge_through_centres_belongs_to_the_right_triangle() {
    let vp = Viewport { width: 16, height: 16 };
    let p = |x: f64, y: f64| DVec2::new(x, y);
    // The shared edge x = 6.5 runs through the centres of column 6.
    let left = [p(6.5, 1.0), p(6.5, 15.0), p(1.0, 8.0)];
    let right = [p(6.5, 1.0), p(12.0, 8.0), p(6.5, 15.0)];
    for flip in [false, true] {
        let wind = |mut t: [DVec2; 3]| {
            if flip {
                t.swap(1, 2);
            }
            t
        };
        let m = masks(&[wind(left), wind(right)], vp);
        for y in 0..16u32 {
            let centre_y = y as f64 + 0.5;
            let s = (y * 16 + 6) as usize;
            if centre_y > 1.0 && centre_y < 15.0 {
                assert!(m[1][s], "column 6, row {y}: the right triangle (edge is its left edge) must cover");
                assert!(!m[0][s], "column 6, row {y}: the left triangle (edge is its right edge) must not");
            }
            for x in 0..16u32 {
                let s = (y * 16 + x) as usize;
                assert!(!(m[0][s] && m[1][s]), "sample ({x}, {y}) drawn twice");
            }
        }
    }
}

#[test]
fn shared_horizontal_edge_through_centres_belongs_to_the_lower_triangle() {
    let vp = Viewport { width: 16, height: 16 };
    let p = |x: f64, y: f64| DVec2::new(x, y);
    // The shared edge y = 8.5 runs through the centres of row 8.
    let upper = [p(1.0, 8.5), p(15.0, 8.5), p(8.0, 2.0)];
    let lower = [p(1.0, 8.5), p(8.0, 15.0), p(15.0, 8.5)];
    for flip in [false, true] {
        let wind = |mut t: [DVec2; 3]| {
            if flip {
                t.swap(0, 1);
            }
            t
        };
        let m = masks(&[wind(upper), wind(lower)], vp);
        for x in 0..16u32 {
            let centre_x = x as f64 + 0.5;
            let s = (8 * 16 + x) as usize;
            if centre_x > 1.0 && centre_x < 15.0 {
                assert!(m[1][s], "row 8, column {x}: the lower triangle (edge is its top edge) must cover");
                assert!(!m[0][s], "row 8, column {x}: the upper triangle (edge is its bottom edge) must not");
            }
        }
        for (s, (&upper_hit, &lower_hit)) in m[0].iter().zip(&m[1]).enumerate() {
            assert!(!(upper_hit && lower_hit), "sample {s} drawn twice");
        }
    }
}

// ---------------------------------------------------------------------------
// 3. Near-plane clipping through `render`

fn ambient_white() -> Light {
    Light::Ambient { color: Vec3::ONE }
}

fn all_aovs() -> RenderOptions {
    RenderOptions::with_aovs(AovSet::ALL)
}

/// Relative depth tolerance on a horizontal plane `eye_height` below a
/// perspective eye, at depth `depth`, one sample per pixel.
///
/// For a plane `1 / depth` is affine in screen position, here
/// `(2 (py + 0.5) / height - 1) tan(fov / 2) / eye_height`. Snapping the
/// corners to 1/256 pixel moves each by at most 1/512 pixel per axis, which
/// shifts that affine function by at most `|gradient| * sqrt(2) / 512`:
/// near the horizon, where `1 / depth` is small, this dominates f32 rounding.
fn ground_depth_tolerance(depth: f64, eye_height: f64, fov_y_deg: f64, height: u32) -> f64 {
    let gradient = 2.0 * (0.5 * fov_y_deg).to_radians().tan() / (height as f64 * eye_height);
    1e-4 + 2.0 * (1.0 / 512.0) * gradient * depth
}

#[test]
fn ground_plane_through_the_eye_is_clipped_not_wrapped() {
    let (w, h) = (48u32, 32u32);
    let fov = 90.0;
    let mut s = scene(
        w,
        h,
        camera(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, -1.0), Projection::Perspective { fov_y_deg: fov }),
    );
    // y = 0 from z = -50 to z = +50: the half with z > 0 is behind the eye.
    let ground = common::quad([
        Vec3::new(-50.0, 0.0, -50.0),
        Vec3::new(-50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, -50.0),
    ]);
    s.objects.push(object("ground", ground, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    let f = glint::render(&s, &all_aovs()).unwrap();
    let ids = aov(&f, Aov::ObjectId);
    let depth = aov(&f, Aov::Depth);
    let aspect = w as f64 / h as f64;
    for py in 0..h {
        for px in 0..w {
            let i = (py * w + px) as usize;
            let c = sample_centre(px, py);
            let d = perspective_ray(ndc(c.x, c.y, w as f64, h as f64), fov as f64, aspect);
            // The eye is 1 above the plane; eye-space depth of the hit is 1 / -dy.
            let hit = (d.y < 0.0).then(|| 1.0 / -d.y).filter(|&t| t <= 50.0 && (t * d.x).abs() <= 50.0);
            match hit {
                Some(t) => {
                    assert_eq!(ids[i], 0.0, "pixel ({px}, {py}) below the horizon must show the ground");
                    let rel = (depth[i] as f64 - t).abs() / t;
                    let tol = ground_depth_tolerance(t, 1.0, fov as f64, h);
                    assert!(
                        rel < tol,
                        "pixel ({px}, {py}): depth {} vs analytic {t} (rel {rel:e}, tol {tol:e})",
                        depth[i]
                    );
                }
                None => {
                    assert_eq!(ids[i], -1.0, "pixel ({px}, {py}) above the horizon must be empty");
                    assert_eq!(depth[i], f32::INFINITY);
                    assert_eq!(f.pixel(px, py), [0.0, 0.0, 0.0, 1.0]);
                }
            }
        }
    }
    // The row just below the horizon (row 16; its centre ray meets the plane
    // at depth 32 < 50) is covered, the row just above is not.
    assert!((0..w).all(|px| ids[(16 * w + px) as usize] == 0.0));
    assert!((0..w).all(|px| ids[(15 * w + px) as usize] == -1.0));
    assert_eq!(f.stats.covered_pixels, (w * h / 2) as usize);
    assert_eq!(f.stats.culled, 0);
    assert_eq!(f.stats.outside, 0);
}

#[test]
fn triangle_with_a_vertex_behind_the_eye_is_drawn_where_the_clipped_polygon_projects() {
    // The far edge (z = -3) projects to row 21 (NDC y = -1/3). With near 0.1
    // the region reaches the bottom of the image (the triangle runs behind
    // the eye); with near 1.5 the near plane cuts it off below row 26, whose
    // centre ray meets the plane at depth 1.52 (row 27's at 1.39).
    for (near, last_row) in [(0.1, 31), (1.5, 26)] {
        check_vertex_behind_the_eye(near, last_row);
    }
}

fn check_vertex_behind_the_eye(near: f32, last_row: u32) {
    let (w, h) = (32u32, 32u32);
    let fov = 90.0;
    let mut s = scene(w, h, camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), Projection::Perspective { fov_y_deg: fov }));
    s.camera.near = near;
    // In the plane y = -1, facing up; C is behind the eye (z = +1).
    let (a, b, c) = (Vec3::new(-1.0, -1.0, -3.0), Vec3::new(1.0, -1.0, -3.0), Vec3::new(0.0, -1.0, 1.0));
    let mesh =
        Mesh { positions: vec![a, c, b], normals: vec![Vec3::Y; 3], triangles: vec![[0, 1, 2]], ..Default::default() };
    s.objects.push(object("tri", mesh, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    let f = glint::render(&s, &all_aovs()).unwrap();
    let ids = aov(&f, Aov::ObjectId);
    let depth = aov(&f, Aov::Depth);
    let xz = |v: Vec3| DVec2::new(v.x as f64, v.z as f64);
    // A screen point is covered when its ray meets the plane inside the
    // triangle, in front of the near plane.
    let hit_at = |p: DVec2| -> Option<f64> {
        let d = perspective_ray(ndc(p.x, p.y, w as f64, h as f64), fov as f64, 1.0);
        if d.y >= 0.0 {
            return None;
        }
        let t = 1.0 / -d.y;
        let q = DVec2::new(t * d.x, -t);
        let l = common::barycentric_2d(q, xz(a), xz(c), xz(b));
        (l.min_element() >= 0.0 && t >= near as f64).then_some(t)
    };
    let (mut expected, mut ambiguous, mut rows) = (0usize, 0usize, (h, 0));
    for py in 0..h {
        for px in 0..w {
            let i = (py * w + px) as usize;
            let centre = sample_centre(px, py);
            match robust_class(centre, |p| hit_at(p).is_some()) {
                Some(true) => {
                    expected += 1;
                    rows = (rows.0.min(py), rows.1.max(py));
                    assert_eq!(ids[i], 0.0, "pixel ({px}, {py}) inside the clipped triangle");
                }
                Some(false) => assert_eq!(ids[i], -1.0, "pixel ({px}, {py}) outside the clipped triangle"),
                None => ambiguous += 1,
            }
            if ids[i] == 0.0 {
                if let Some(t) = hit_at(centre) {
                    let tol = ground_depth_tolerance(t, 1.0, fov as f64, h);
                    let rel = (depth[i] as f64 - t).abs() / t;
                    assert!(rel < tol, "pixel ({px}, {py}) depth {} vs {t} (rel {rel:e}, tol {tol:e})", depth[i]);
                }
            }
        }
    }
    assert!(expected > 40, "the analytic region is substantial ({expected} pixels)");
    assert!(f.stats.covered_pixels >= expected && f.stats.covered_pixels <= expected + ambiguous);
    assert_eq!(rows, (21, last_row), "near {near}");
    // Cutting one corner off leaves at least a quadrilateral: two or more pieces.
    assert!(f.stats.rasterized >= 2, "{:?}", f.stats);
    assert_eq!((f.stats.outside, f.stats.degenerate, f.stats.culled), (0, 0, 0));
}

// ---------------------------------------------------------------------------
// 4. Depth order

/// Object ids and depths of two rectangles facing the camera at depths
/// `za`, `zb`, submitted in the given order, checked against ray casting.
fn check_depth_order(za: f32, zb: f32, a_first: bool) {
    let (w, h) = (40u32, 30u32);
    let fov = 60.0;
    let mut s = scene(w, h, camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), Projection::Perspective { fov_y_deg: fov }));
    let rect_a = (-2.0, 0.5, -1.0, 1.0);
    let rect_b = (-0.5, 3.0, -1.5, 1.5);
    let a =
        object("a", rect_facing_z(rect_a.0, rect_a.1, rect_a.2, rect_a.3, -za), Material::default(), Mat4::IDENTITY);
    let b =
        object("b", rect_facing_z(rect_b.0, rect_b.1, rect_b.2, rect_b.3, -zb), Material::default(), Mat4::IDENTITY);
    let (id_a, id_b) = if a_first { (0.0, 1.0) } else { (1.0, 0.0) };
    s.objects = if a_first { vec![a, b] } else { vec![b, a] };
    s.lights.push(ambient_white());
    let f = glint::render(&s, &all_aovs()).unwrap();
    let ids = aov(&f, Aov::ObjectId);
    let depth = aov(&f, Aov::Depth);
    let aspect = w as f64 / h as f64;
    let hits = |p: DVec2, r: (f64, f64, f64, f64), z: f64| {
        let d = perspective_ray(ndc(p.x, p.y, w as f64, h as f64), fov as f64, aspect) * z;
        d.x >= r.0 && d.x <= r.1 && d.y >= r.2 && d.y <= r.3
    };
    let widen = |r: (f32, f32, f32, f32)| (r.0 as f64, r.1 as f64, r.2 as f64, r.3 as f64);
    let mut overlap = 0;
    for py in 0..h {
        for px in 0..w {
            let i = (py * w + px) as usize;
            let class = robust_class(sample_centre(px, py), |p| {
                (hits(p, widen(rect_a), za as f64), hits(p, widen(rect_b), zb as f64))
            });
            let Some((in_a, in_b)) = class else { continue };
            // GL_LESS: the nearer wins, and of equal depths the first drawn.
            let a_wins = in_a && (!in_b || za < zb || (za == zb && a_first));
            let (id, z) = match (in_a, in_b) {
                (false, false) => (-1.0, f32::INFINITY),
                _ if a_wins => (id_a, za),
                _ => (id_b, zb),
            };
            overlap += usize::from(in_a && in_b);
            assert_eq!(ids[i], id, "pixel ({px}, {py}), depths {za} {zb}, a first: {a_first}");
            if id >= 0.0 {
                assert!((depth[i] - z).abs() < 1e-5 * z, "pixel ({px}, {py}) depth {}", depth[i]);
            } else {
                assert_eq!(depth[i], z);
            }
        }
    }
    assert!(overlap > 20, "the rectangles overlap on screen ({overlap} pixels)");
}

#[test]
fn nearer_surface_wins_in_either_submission_order() {
    check_depth_order(3.0, 5.0, true);
    check_depth_order(3.0, 5.0, false);
}

#[test]
fn equal_depth_keeps_the_first_submitted() {
    check_depth_order(4.0, 4.0, true);
    check_depth_order(4.0, 4.0, false);
}

// ---------------------------------------------------------------------------
// 5. Culling

/// A 16 x 16 orthographic view of a quad covering exactly the central 8 x 8
/// pixels, wound counter-clockwise (`ccw`) or clockwise as seen from the
/// camera.
fn culling_stats(ccw: bool, cull: Cull) -> RenderStats {
    let mut s = scene(16, 16, camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: 4.0 }));
    let quad = rect_facing_z(-1.0, 1.0, -1.0, 1.0, 0.0);
    let quad = if ccw { quad } else { reversed(&quad) };
    s.objects.push(object("quad", quad, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    s.shading.cull = cull;
    glint::render(&s, &RenderOptions::default()).unwrap().stats
}

#[test]
fn back_faces_are_culled_by_default_and_front_faces_on_request() {
    let cw_back = culling_stats(false, Cull::Back);
    assert_eq!((cw_back.covered_pixels, cw_back.culled, cw_back.rasterized), (0, 2, 0));
    assert_eq!(Cull::default(), Cull::Back);
    let cw_none = culling_stats(false, Cull::None);
    assert_eq!((cw_none.covered_pixels, cw_none.culled), (64, 0));
    let ccw_front = culling_stats(true, Cull::Front);
    assert_eq!((ccw_front.covered_pixels, ccw_front.culled), (0, 2));
    let ccw_back = culling_stats(true, Cull::Back);
    assert_eq!((ccw_back.covered_pixels, ccw_back.culled), (64, 0));
    let cw_front = culling_stats(false, Cull::Front);
    assert_eq!((cw_front.covered_pixels, cw_front.culled), (64, 0));
}

// ---------------------------------------------------------------------------
// 6. Perspective-correct interpolation

const TILT_FOV: f64 = 50.0;
const TILT_W: u32 = 64;
const TILT_H: u32 = 48;

/// A plane whose normal is 60 degrees from the view axis, 5 units in front
/// of a camera at the origin looking down -z: centre, normal and two unit
/// in-plane axes with `u x v = n`.
fn tilted_plane() -> (DVec3, DVec3, DVec3, DVec3) {
    let (sin, cos) = 60f64.to_radians().sin_cos();
    let n = DVec3::new(0.0, sin, cos);
    let u = DVec3::X;
    let v = n.cross(u);
    (DVec3::new(0.0, 0.0, -5.0), n, u, v)
}

fn tilt_scene() -> Scene {
    scene(
        TILT_W,
        TILT_H,
        camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), Projection::Perspective { fov_y_deg: TILT_FOV as f32 }),
    )
}

/// The eye-space ray through pixel centre `(px, py)` of the tilted scene.
fn tilt_ray(p: DVec2) -> DVec3 {
    perspective_ray(ndc(p.x, p.y, TILT_W as f64, TILT_H as f64), TILT_FOV, TILT_W as f64 / TILT_H as f64)
}

#[test]
fn depth_and_normal_on_a_tilted_plane_match_ray_casting() {
    let (c, n, u, v) = tilted_plane();
    let half = 4.0;
    let corner = |a: f64, b: f64| (c + a * u + b * v).as_vec3();
    let mut mesh = common::quad([corner(-half, -half), corner(half, -half), corner(half, half), corner(-half, half)]);
    mesh.normals = vec![n.as_vec3(); 4];
    let mut s = tilt_scene();
    s.shading.interpolation = Interpolation::Phong;
    s.objects.push(object("plane", mesh, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    s.lights.push(Light::Directional(DirectionalLight {
        shadows: false,
        direction: Vec3::new(0.0, -1.0, -1.0).normalize(),
        color: LightColor::default(),
    }));
    let f = glint::render(&s, &all_aovs()).unwrap();
    let ids = aov(&f, Aov::ObjectId);
    let depth = aov(&f, Aov::Depth);
    let normal = aov(&f, Aov::Normal);
    let inside = |p: DVec2| {
        let d = tilt_ray(p);
        ray_hit(d, c, n).is_some_and(|t| {
            let q = t * d - c;
            q.dot(u).abs() <= half && q.dot(v).abs() <= half
        })
    };
    let (mut covered, mut depth_min, mut depth_max) = (0, f64::INFINITY, 0.0f64);
    for py in 0..TILT_H {
        for px in 0..TILT_W {
            let i = (py * TILT_W + px) as usize;
            let centre = sample_centre(px, py);
            if let Some(expect) = robust_class(centre, inside) {
                assert_eq!(ids[i] == 0.0, expect, "coverage of pixel ({px}, {py})");
            }
            if ids[i] != 0.0 {
                continue;
            }
            covered += 1;
            // The plane's depth along the ray through the centre (the ray has
            // z = -1, so its parameter is the eye-space depth).
            let t = ray_hit(tilt_ray(centre), c, n).expect("a covered pixel's ray meets the plane");
            depth_min = depth_min.min(t);
            depth_max = depth_max.max(t);
            let rel = (depth[i] as f64 - t).abs() / t;
            assert!(rel < 1e-4, "pixel ({px}, {py}): depth {} vs analytic {t} (rel {rel:e})", depth[i]);
            let got = DVec3::new(normal[3 * i] as f64, normal[3 * i + 1] as f64, normal[3 * i + 2] as f64);
            assert!((got - n).length() < 1e-5, "pixel ({px}, {py}): normal {got} vs {n}");
        }
    }
    assert!(covered > 1000, "{covered} pixels covered");
    // Strong perspective: the visible depths span a factor of more than 2.
    assert!(depth_max / depth_min > 2.0, "depths {depth_min}..{depth_max}");
}

fn ray_hit(dir: DVec3, point: DVec3, normal: DVec3) -> Option<f64> {
    common::ray_plane(DVec3::ZERO, dir, point, normal).filter(|&t| t > 0.0)
}

#[test]
fn gouraud_colours_are_interpolated_perspective_correctly() {
    let (c, n, u, v) = tilted_plane();
    let corners = [c - 3.0 * u - 3.0 * v, c + 3.0 * u - 3.0 * v, c + 3.0 * v];
    let mesh = Mesh {
        positions: corners.iter().map(|p| p.as_vec3()).collect(),
        normals: vec![n.as_vec3(); 3],
        triangles: vec![[0, 1, 2]],
        ..Default::default()
    };
    let material = Material {
        emission: Vec3::new(0.02, 0.0, 0.01),
        ambient: Vec3::new(0.1, 0.1, 0.15),
        diffuse: Vec3::new(0.6, 0.5, 0.3),
        specular: Vec3::new(0.3, 0.3, 0.3),
        shininess: 12.0,
        opacity: 1.0,
        brdf: None,
        params: glint::BrdfParams::DEFAULT,
        maps: glint::texture::MaterialMaps::NONE,
    };
    // A point light just above the first corner: the three vertex colours
    // differ a lot.
    let light_pos = corners[0] + 0.8 * n + 0.5 * u;
    let lights = vec![
        Light::Ambient { color: Vec3::splat(0.2) },
        Light::Point(PointLight {
            shadows: false,
            position: light_pos.as_vec3(),
            attenuation: glint::Attenuation { constant: 1.0, linear: 0.3, quadratic: 0.0 },
            color: LightColor { ambient: Vec3::splat(0.05), diffuse: Vec3::new(1.0, 0.9, 0.8), specular: Vec3::ONE },
            range: None,
        }),
    ];
    let mut s = tilt_scene();
    s.shading.interpolation = Interpolation::Gouraud;
    s.shading.local_viewer = true;
    s.objects.push(object("tri", mesh, material, Mat4::IDENTITY));
    s.lights = lights.clone();
    let f = glint::render(&s, &all_aovs()).unwrap();
    let ids = aov(&f, Aov::ObjectId);

    // The vertex colours, lit by hand and clamped as OpenGL clamps them.
    let vertex_color = corners.map(|p| {
        common::clamp01(common::gl_lighting(&material, &lights, glint::Brdf::BlinnPhong, p, n, (-p).normalize()))
    });
    // Screen positions of the corners, by hand (pixels, y down).
    let aspect = TILT_W as f64 / TILT_H as f64;
    let tan = (0.5 * TILT_FOV).to_radians().tan();
    let screen = corners.map(|p| {
        let nx = p.x / -p.z / (tan * aspect);
        let ny = p.y / -p.z / tan;
        DVec2::new((nx + 1.0) * 0.5 * TILT_W as f64, (1.0 - ny) * 0.5 * TILT_H as f64)
    });
    let plane_2d = |p: DVec3| DVec2::new((p - c).dot(u), (p - c).dot(v));
    let (mut checked, mut largest_gap) = (0, 0.0f64);
    for py in 0..TILT_H {
        for px in 0..TILT_W {
            let centre = sample_centre(px, py);
            let screen_w = common::barycentric_2d(centre, screen[0], screen[1], screen[2]);
            // Well inside (a quarter pixel from every edge, in weight terms
            // roughly): skip the rim.
            if screen_w.min_element() < 0.02 {
                continue;
            }
            let i = (py * TILT_W + px) as usize;
            assert_eq!(ids[i], 0.0, "pixel ({px}, {py}) is inside the triangle");
            // Perspective-correct: the weights of the ray's hit point on the
            // world triangle.
            let d = tilt_ray(centre);
            let hit = ray_hit(d, c, n).unwrap() * d;
            let world_w =
                common::barycentric_2d(plane_2d(hit), plane_2d(corners[0]), plane_2d(corners[1]), plane_2d(corners[2]));
            let blend = |w: DVec3| vertex_color[0] * w.x + vertex_color[1] * w.y + vertex_color[2] * w.z;
            let expected = blend(world_w);
            let linear = blend(screen_w);
            let got = f.pixel(px, py);
            let got = DVec3::new(got[0] as f64, got[1] as f64, got[2] as f64);
            let err = (got - expected).abs().max_element();
            assert!(err < 2e-4, "pixel ({px}, {py}): {got} vs perspective-correct {expected} (linear {linear})");
            largest_gap = largest_gap.max((expected - linear).abs().max_element());
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked} pixels checked");
    // The test can tell the two apart: somewhere the screen-linear blend is
    // off by far more than the tolerance.
    assert!(largest_gap > 0.03, "perspective and screen-linear blends differ by at most {largest_gap}");
    // The vertex colours really differ.
    assert!((vertex_color[0] - vertex_color[2]).abs().max_element() > 0.2, "{vertex_color:?}");
}

// ---------------------------------------------------------------------------
// 7. Supersampled coverage

/// A quad covering the whole view, ambient-lit to exactly 0.25 everywhere.
fn full_screen_frame(width: u32, height: u32, quad: Mesh, samples: u32, transparent: bool) -> Frame {
    let mut s =
        scene(width, height, camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: 2.0 }));
    s.image.samples = samples;
    s.image.transparent = transparent;
    s.image.background = Vec3::new(1.0, 0.0, 0.5);
    let material = Material { ambient: Vec3::splat(0.5), diffuse: Vec3::ZERO, ..Material::default() };
    s.objects.push(object("quad", quad, material, Mat4::IDENTITY));
    s.lights.push(Light::Ambient { color: Vec3::splat(0.5) });
    glint::render(&s, &all_aovs()).unwrap()
}

#[test]
fn full_screen_quad_covers_every_sample_with_supersampling() {
    // Exactly the view (its diagonal runs through sample centres), and a
    // larger rotated square whose diagonal crosses the samples at 30 degrees
    // off the axes.
    let exact = (24, 24, rect_facing_z(-1.0, 1.0, -1.0, 1.0, 0.0));
    let rotated_square = {
        let r = Mat4::from_rotation_z(30f32.to_radians());
        let m = rect_facing_z(-2.5, 2.5, -2.5, 2.5, 0.0);
        Mesh { positions: m.positions.iter().map(|&p| r.transform_point3(p)).collect(), ..m }
    };
    let rotated = (30, 20, rotated_square);
    for (w, h, quad) in [exact, rotated] {
        for samples in [2, 4] {
            for transparent in [false, true] {
                let f = full_screen_frame(w, h, quad.clone(), samples, transparent);
                let alpha = aov(&f, Aov::Alpha);
                for y in 0..h {
                    for x in 0..w {
                        assert_eq!(f.pixel(x, y), [0.25, 0.25, 0.25, 1.0], "pixel ({x}, {y}), {samples}x{samples}");
                        assert_eq!(alpha[(y * w + x) as usize], 1.0, "alpha at ({x}, {y})");
                    }
                }
                assert_eq!(f.stats.covered_pixels, (w * h) as usize);
            }
        }
    }
}

#[test]
fn an_edge_through_the_middle_of_pixels_gives_them_half_coverage() {
    // 16 x 8 pixels over x in [-2, 2]: 4 pixels per unit. The rectangle's
    // right edge x = 0.125 runs down the middle of pixel column 8, between
    // its sample columns for 2 x 2 and 4 x 4 supersampling.
    let (w, h) = (16u32, 8u32);
    let quad = rect_facing_z(-3.0, 0.125, -2.0, 2.0, 0.0);
    for samples in [2, 4] {
        for transparent in [false, true] {
            let f = full_screen_frame(w, h, quad.clone(), samples, transparent);
            let alpha = aov(&f, Aov::Alpha);
            for y in 0..h {
                for x in 0..w {
                    let coverage = match x {
                        0..=7 => 1.0,
                        8 => 0.5,
                        _ => 0.0,
                    };
                    assert_eq!(alpha[(y * w + x) as usize], coverage, "alpha at ({x}, {y}), {samples}x{samples}");
                    let [r, g, b, a] = f.pixel(x, y);
                    if transparent {
                        assert_eq!(a, coverage, "colour alpha at ({x}, {y})");
                        if coverage > 0.0 {
                            assert_eq!([r, g, b], [0.25; 3], "colour at ({x}, {y})");
                        }
                    } else {
                        // Box filter over the background (1, 0, 0.5).
                        let mix = |bg: f32| 0.25 * coverage + bg * (1.0 - coverage);
                        assert_eq!([r, g, b, a], [mix(1.0), mix(0.0), mix(0.5), 1.0], "pixel ({x}, {y})");
                    }
                }
            }
            assert_eq!(f.stats.covered_pixels, (9 * h) as usize);
        }
    }
}

// ---------------------------------------------------------------------------
// 8. Degenerate and non-finite triangles

#[test]
fn degenerate_and_non_finite_triangles_are_rejected_at_setup() {
    let vp = Viewport { width: 16, height: 16 };
    let cv = |x: f32, y: f32, w: f32| ClipVertex { clip: Vec4::new(x, y, 0.0, w), bary: Vec3::X };
    let good = [cv(-0.5, -0.5, 1.0), cv(0.5, -0.5, 1.0), cv(0.0, 0.5, 1.0)];
    assert!(vp.setup([&good[0], &good[1], &good[2]], 0, true, true).is_ok());
    let cases: [(&str, [ClipVertex; 3]); 8] = [
        ("collinear", [cv(-0.5, -0.5, 1.0), cv(0.0, 0.0, 1.0), cv(0.5, 0.5, 1.0)]),
        ("repeated vertex", [good[0], good[0], good[1]]),
        ("all one point", [good[2], good[2], good[2]]),
        ("NaN x", [cv(f32::NAN, -0.5, 1.0), good[1], good[2]]),
        ("infinite y", [good[0], cv(0.5, f32::INFINITY, 1.0), good[2]]),
        ("w = 0", [good[0], good[1], cv(0.0, 0.5, 0.0)]),
        ("negative w", [good[0], cv(0.5, -0.5, -1.0), good[2]]),
        // Smaller than the 1/256-sample snap: zero area once snapped.
        ("sub-snap sliver", [cv(0.1, 0.1, 1.0), cv(0.1 + 1e-5, 0.1, 1.0), cv(0.1, 0.1 + 1e-5, 1.0)]),
    ];
    for (name, t) in cases {
        for (keep_front, keep_back) in [(true, true), (false, false)] {
            let r = vp.setup([&t[0], &t[1], &t[2]], 0, keep_front, keep_back);
            assert_eq!(r.err(), Some(Rejected::Degenerate), "{name} (keep front {keep_front}, back {keep_back})");
        }
    }
    // A NaN corner through the clipper: nothing it hands on can be set up.
    let nan = Vec4::new(f32::NAN, 0.0, 0.0, 1.0);
    let a = Vec4::new(-0.5, -0.5, 0.0, 1.0);
    let b = Vec4::new(0.5, -0.5, 0.0, 1.0);
    match clip_triangle([a, b, nan]) {
        ClipResult::Outside => {}
        ClipResult::Inside => panic!("a NaN corner cannot be inside"),
        ClipResult::Clipped(poly) => {
            let v = &poly.vertices;
            for k in 1..poly.len.saturating_sub(1) {
                let r = vp.setup([&v[0], &v[k], &v[k + 1]], 0, true, true);
                assert!(r.is_err(), "a piece of a NaN triangle was set up: {r:?}");
            }
        }
    }
}

#[test]
fn degenerate_triangles_are_skipped_and_counted_by_render() {
    let mut s = scene(16, 16, camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: 4.0 }));
    let p = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    // Triangle 0 is the lower-left half of [-1, 1]^2 (the 8 x 8 central
    // pixels); triangle 1 is collinear, triangle 2 has two corners at one point.
    let mesh = Mesh {
        positions: vec![p(-1.0, -1.0), p(1.0, -1.0), p(-1.0, 1.0), p(0.0, 0.0), p(0.5, 0.5), p(0.3, 0.2), p(0.3, 0.2)],
        normals: vec![Vec3::Z; 7],
        triangles: vec![[0, 1, 2], [0, 3, 4], [5, 6, 1]],
        ..Default::default()
    };
    s.objects.push(object("mixed", mesh, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    let f = glint::render(&s, &all_aovs()).unwrap();
    assert_eq!(f.stats.triangles, 3);
    assert_eq!(f.stats.degenerate, 2, "{:?}", f.stats);
    assert_eq!(f.stats.rasterized, 1);
    // Pixel centre (x + 0.5, y + 0.5) is world ((x + 0.5) / 4 - 2, 2 - (y + 0.5) / 4).
    // Centres on the hypotenuse wx + wy = 0 belong to the triangle only if it
    // is a top or left edge; it runs up-left with the inside below-left, so a
    // centre nudged right leaves the triangle: they are not covered.
    let world_count = (0..16)
        .flat_map(|x| (0..16).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            let wx = (x as f64 + 0.5) / 4.0 - 2.0;
            let wy = 2.0 - (y as f64 + 0.5) / 4.0;
            wx > -1.0 && wy > -1.0 && wx + wy < 0.0
        })
        .count();
    assert_eq!(world_count, 28);
    assert_eq!(f.stats.covered_pixels, world_count);
}

#[test]
fn non_finite_mesh_is_refused_by_render_with_the_object_named() {
    let mut s = scene(16, 16, camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Projection::Orthographic { height: 4.0 }));
    let mut mesh = rect_facing_z(-1.0, 1.0, -1.0, 1.0, 0.0);
    mesh.positions.push(Vec3::new(f32::NAN, 0.0, 0.0));
    mesh.normals.push(Vec3::Z);
    mesh.triangles.push([0, 1, 4]);
    s.objects.push(object("nan", mesh, Material::default(), Mat4::IDENTITY));
    s.lights.push(ambient_white());
    // Mesh validation refuses it (rather than the rasterizer meeting NaN),
    // with one line naming the object and the vertex.
    let err = glint::render(&s, &RenderOptions::default()).expect_err("a NaN position must be refused");
    let message = err.to_string();
    assert!(message.contains("objects[0]") && message.contains("vertex 4"), "{message}");
    assert!(!message.contains('\n'), "{message}");
}

// ---------------------------------------------------------------------------
// 9. Thread-count invariance

/// Hundreds of large overlapping random triangles, a few crossing the near
/// plane, and enough small ones to fill more than one setup chunk.
fn busy_scene(interpolation: Interpolation) -> Scene {
    let mut rng = Rng::new(0x5eed_1234);
    let mut s =
        scene(150, 130, camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Projection::Perspective { fov_y_deg: 45.0 }));
    s.image.samples = 2;
    s.shading.interpolation = interpolation;
    s.shading.cull = Cull::None;
    s.shading.two_sided = true;
    let mut random_mesh = |count: usize, spread: f32, size: f32| {
        let mut m = Mesh::default();
        for t in 0..count {
            let centre = rng.in_box(Vec3::splat(-spread), Vec3::splat(spread));
            for _ in 0..3 {
                m.positions.push(centre + rng.in_box(Vec3::splat(-size), Vec3::splat(size)));
                m.normals.push(rng.unit_vector());
            }
            let b = 3 * t as u32;
            m.triangles.push([b, b + 1, b + 2]);
        }
        m
    };
    let big = random_mesh(400, 1.5, 1.0);
    let small = random_mesh(4500, 1.8, 0.08);
    // Reaching from behind the eye to the far side of the scene.
    let near_crossing = Mesh {
        positions: vec![Vec3::new(-1.0, -0.5, 6.0), Vec3::new(1.5, -0.8, -3.0), Vec3::new(0.2, 1.2, 5.0)],
        normals: vec![Vec3::Z, Vec3::Y, Vec3::X],
        triangles: vec![[0, 1, 2]],
        ..Default::default()
    };
    let shiny = Material::preset("gold").unwrap();
    let matte = Material::preset("jade").unwrap();
    s.objects.push(object("big", big, shiny, Mat4::IDENTITY));
    s.objects.push(object("small", small, matte, Mat4::from_rotation_y(0.3)));
    s.objects.push(Object::new("near", std::sync::Arc::new(near_crossing), matte, Mat4::IDENTITY));
    s.lights = vec![
        Light::Ambient { color: Vec3::splat(0.2) },
        Light::Directional(DirectionalLight {
            shadows: false,
            direction: Vec3::new(-1.0, -2.0, -1.0).normalize(),
            color: LightColor::default(),
        }),
        Light::Point(PointLight {
            shadows: false,
            position: Vec3::new(2.0, 1.0, 2.0),
            attenuation: glint::Attenuation { constant: 1.0, linear: 0.2, quadratic: 0.05 },
            color: LightColor::default(),
            range: None,
        }),
        Light::Spot(SpotLight {
            shadows: false,
            position: Vec3::new(0.0, 3.0, 1.0),
            direction: Vec3::new(0.0, -1.0, -0.3).normalize(),
            cutoff_deg: 25.0,
            exponent: 8.0,
            attenuation: glint::Attenuation::default(),
            color: LightColor { ambient: Vec3::splat(0.1), ..LightColor::default() },
            inner_cutoff_deg: None,
            range: None,
        }),
    ];
    s
}

/// Every buffer of a frame as raw bits (so NaN or -0 differences count too).
fn frame_bits(f: &Frame) -> (Vec<u32>, Vec<Vec<u32>>, RenderStats) {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
    (bits(&f.color), f.aovs.iter().map(|b| bits(&b.data)).collect(), f.stats)
}

#[test]
fn frames_are_bit_identical_for_any_thread_count() {
    for interpolation in [Interpolation::Phong, Interpolation::Gouraud] {
        let s = busy_scene(interpolation);
        let frames: Vec<_> = [1, 2, 3]
            .into_iter()
            .map(|threads| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let f = pool.install(|| glint::render(&s, &all_aovs())).unwrap();
                frame_bits(&f)
            })
            .collect();
        let stats = frames[0].2;
        assert!(stats.covered_pixels > 150 * 130 / 2, "a busy picture: {stats:?}");
        assert!(stats.triangles > 4096, "more than one setup chunk: {stats:?}");
        assert_eq!(frames[0].1.len(), Aov::ALL.len());
        assert!(frames[1] == frames[0], "2 threads differ from 1 ({interpolation:?})");
        assert!(frames[2] == frames[0], "3 threads differ from 1 ({interpolation:?})");
    }
}

/// Every covered sample holds the depth plane's value at its centre, the
/// offsets from corner 0 taken in f64 and rounded once (as the setup's doc
/// states), whichever loop rasterizes the triangle (narrow boxes sample by
/// sample, boxes up to 32 wide eight samples at a time, wider ones by
/// spans), and wherever a span starts and ends.
#[test]
fn rasterized_depth_is_the_plane_at_every_sample_in_both_loops() {
    let vp = Viewport { width: 61, height: 23 };
    let mut rng = Rng::new(7);
    let mut widths = [0; 3];
    for k in 0..300 {
        // Narrow boxes (under 4 samples), middling and wide ones, at odd positions.
        let size = [3.5, 20.0, 60.0][k % 3];
        let mut p = || DVec2::new(rng.uniform(-2.0, size), rng.uniform(-2.0, 25.0));
        let corners = [p(), p(), p()];
        let z = [rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9)];
        let v: Vec<ClipVertex> =
            (0..3).map(|i| ClipVertex { clip: clip_at(corners[i], z[i], 1.0, vp), bary: Vec3::X }).collect();
        let Ok(t) = vp.setup([&v[0], &v[1], &v[2]], 0, true, true) else { continue };
        let mut vis = VisibilityBuffer::with_capacity(0);
        vis.reset([0, 0, vp.width as i32, vp.height as i32]);
        vis.rasterize(&t, 5);
        let width = t.bounds[2] - t.bounds[0];
        widths[usize::from(width >= 4) + usize::from(width >= 32)] += 1;
        let [z0, dzdx, dzdy] = t.depth;
        let offset = |s: i32, corner: i32| (s as f64 + 0.5 - corner as f64 / 256.0) as f32;
        for sy in 0..vp.height as i32 {
            for sx in 0..vp.width as i32 {
                let slot = vis.slot(sx, sy);
                if vis.triangle[slot] == NO_TRIANGLE {
                    assert_eq!(vis.depth[slot], f32::INFINITY);
                    continue;
                }
                assert_eq!(vis.triangle[slot], 5);
                let expected = (z0 + dzdy * offset(sy, t.y[0])) + dzdx * offset(sx, t.x[0]);
                assert_eq!(vis.depth[slot], expected, "triangle {k}, sample ({sx}, {sy})");
            }
        }
    }
    assert!(widths.iter().all(|&n| n > 30), "too few boxes of some width class: {widths:?}");
}

/// Eight points projected at once give what one at a time gives: every
/// field for points inside the clipping planes, and the outcode, validity,
/// depth and 1/w for the rest (their snapped x and y are never read).
#[test]
fn projecting_eight_points_at_once_matches_one_at_a_time() {
    let vp = Viewport { width: 1920, height: 1080 };
    let mut rng = Rng::new(11);
    let special = [f32::NAN, f32::INFINITY, -f32::INFINITY, 0.0, -0.0, 1e-30, -1.0, 40.0];
    let mut inside = 0;
    for k in 0..400 {
        let points: [Vec4; 8] = std::array::from_fn(|i| {
            let mut c = Vec4::new(
                rng.uniform(-6.0, 6.0) as f32,
                rng.uniform(-6.0, 6.0) as f32,
                rng.uniform(-2.0, 2.0) as f32,
                rng.uniform(-0.5, 2.0) as f32,
            );
            if (k + i) % 7 == 0 {
                c[(k + i) % 4] = special[(k / 7 + i) % special.len()];
            }
            c
        });
        let lanes = [0, 1, 2, 3].map(|k| f32x8::from(points.map(|p| p[k])));
        let eight = vp.project_eight(lanes);
        for (i, &p) in points.iter().enumerate() {
            let one = vp.project(p);
            let got = eight[i];
            assert_eq!((got.outcode, got.valid), (one.outcode, one.valid), "point {p:?}");
            assert_eq!((got.z.to_bits(), got.inv_w.to_bits()), (one.z.to_bits(), one.inv_w.to_bits()), "point {p:?}");
            if one.outcode == 0 {
                inside += 1;
                assert_eq!((got.x, got.y), (one.x, one.y), "point {p:?}");
            }
        }
    }
    assert!(inside > 300, "too few points inside the clipping planes: {inside}");
}

/// Triangles within a 2 x 2 box of samples are tested at setup: one that
/// covers no sample centre is rejected as `Uncovered` (and the frame counts
/// it as rasterized), one that covers some is set up and draws exactly the
/// centres inside it, by an f64 point-in-triangle test on its corners.
#[test]
fn tiny_triangles_are_kept_exactly_when_they_cover_a_sample_centre() {
    let vp = Viewport { width: 8, height: 8 };
    let mut rng = Rng::new(3);
    let (mut kept, mut dropped) = (0, 0);
    let inside = |tri: &[DVec2; 3], p: DVec2| {
        let side = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
        let s = [side(tri[0], tri[1]), side(tri[1], tri[2]), side(tri[2], tri[0])];
        s.iter().all(|&v| v > 0.0) || s.iter().all(|&v| v < 0.0)
    };
    for _ in 0..20000 {
        let origin = DVec2::new(rng.uniform(1.0, 6.0), rng.uniform(1.0, 6.0));
        let mut corner = || origin + DVec2::new(rng.uniform(0.0, 1.4), rng.uniform(0.0, 1.4));
        let tri = [corner(), corner(), corner()];
        let v = tri.map(|p| ClipVertex { clip: clip_at(p, 0.0, 1.0, vp), bary: Vec3::X });
        let setup = vp.setup([&v[0], &v[1], &v[2]], 0, true, true);
        // The expected coverage, where no centre lies within 0.02 sample of
        // an edge's line (the 1/256-sample snap may decide those either way).
        let near_an_edge = |p: DVec2| {
            (0..3).any(|k| {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                ((b - a).perp_dot(p - a) / (b - a).length()).abs() < 0.02
            })
        };
        let mut expected = Vec::new();
        let mut robust = true;
        for j in 0..vp.height {
            for i in 0..vp.width {
                let c = sample_centre(i, j);
                robust &= !near_an_edge(c);
                if inside(&tri, c) {
                    expected.push((i as i32, j as i32));
                }
            }
        }
        if !robust {
            continue;
        }
        match setup {
            Ok(t) => {
                let mut vis = VisibilityBuffer::with_capacity(0);
                vis.reset([0, 0, vp.width as i32, vp.height as i32]);
                vis.rasterize(&t, 0);
                let drawn: Vec<(i32, i32)> = (0..vp.height as i32)
                    .flat_map(|y| (0..vp.width as i32).map(move |x| (x, y)))
                    .filter(|&(x, y)| vis.triangle[vis.slot(x, y)] != NO_TRIANGLE)
                    .collect();
                assert_eq!(drawn, expected, "triangle {tri:?}");
                kept += usize::from(!drawn.is_empty());
                let [x0, y0, x1, y1] = vis.drawn_blocks().expect("a kept triangle touches a sample");
                assert!(drawn.iter().all(|&(x, y)| (x0..x1).contains(&x) && (y0..y1).contains(&y)));
            }
            Err(Rejected::Uncovered) => {
                assert!(expected.is_empty(), "triangle {tri:?} covers {expected:?} but was dropped");
                dropped += 1;
            }
            Err(e) => assert!(expected.is_empty() && e != Rejected::Culled, "triangle {tri:?}: {e:?}"),
        }
    }
    assert!(kept > 500 && dropped > 500, "kept {kept}, dropped {dropped}");
}

/// The rectangle the shade stage walks after rasterizing a tile holds every
/// covered sample, lies in the tile, starts on a whole block of eight from
/// the tile's left edge, and is `None` while nothing touched the tile.
#[test]
fn drawn_rectangle_holds_every_covered_sample_of_the_tile() {
    let vp = Viewport { width: 64, height: 48 };
    let tile = [13, 8, 40, 30];
    let mut rng = Rng::new(11);
    let mut vis = VisibilityBuffer::with_capacity(0);
    let (mut touched, mut untouched) = (0, 0);
    for _ in 0..3000 {
        vis.reset(tile);
        assert_eq!(vis.drawn_blocks(), None);
        for k in 0..1 + (rng.next_u64() % 3) as u32 {
            let mut corner = || DVec2::new(rng.uniform(-4.0, 68.0), rng.uniform(-4.0, 52.0));
            let origin = corner();
            let size = rng.uniform(0.5, 20.0);
            let tri = [
                origin,
                origin + DVec2::new(size, rng.uniform(-size, size)),
                origin + DVec2::new(rng.uniform(-size, size), size),
            ];
            let v = tri.map(|p| ClipVertex { clip: clip_at(p, 0.0, 1.0, vp), bary: Vec3::X });
            if let Ok(t) = vp.setup([&v[0], &v[1], &v[2]], k, true, true) {
                vis.rasterize(&t, k);
            }
        }
        let [tx, ty, tw, th] = tile;
        let covered: Vec<(i32, i32)> = (ty..ty + th)
            .flat_map(|y| (tx..tx + tw).map(move |x| (x, y)))
            .filter(|&(x, y)| vis.triangle[vis.slot(x, y)] != NO_TRIANGLE)
            .collect();
        match vis.drawn_blocks() {
            None => {
                assert!(covered.is_empty(), "{covered:?} covered outside the drawn rectangle");
                untouched += 1;
            }
            Some([x0, y0, x1, y1]) => {
                assert_eq!((x0 - tx) % 8, 0, "block-aligned left edge");
                assert!(
                    x0 >= tx && y0 >= ty && x1 <= tx + tw && y1 <= ty + th,
                    "{:?} outside the tile",
                    [x0, y0, x1, y1]
                );
                for &(x, y) in &covered {
                    assert!(
                        (x0..x1).contains(&x) && (y0..y1).contains(&y),
                        "({x}, {y}) outside {:?}",
                        [x0, y0, x1, y1]
                    );
                }
                touched += usize::from(!covered.is_empty());
            }
        }
    }
    assert!(touched > 500 && untouched > 100, "touched {touched}, untouched {untouched}");
}
