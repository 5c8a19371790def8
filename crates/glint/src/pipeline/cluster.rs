//! Cluster culling: runs of triangles found facing away as a whole, before
//! any of their vertices is read.
//!
//! Design rule: a cluster is skipped only when setup's own test would cull
//! every one of its triangles — the sign of the area of the *snapped*
//! corners — and would count each as culled; so skipping changes neither a
//! picture nor a count, it only saves reading the corners (about a fifth of
//! the front end at a million triangles, 71 % of them facing away).
//!
//! Per scene, each run of [`CLUSTER_TRIANGLES`] triangles gets world-space
//! bounds ([`TriangleCluster`]): a sphere holding its corners, a cone holding
//! its unit face normals, its smallest altitude and its shortest longest
//! edge. Per view ([`ClusterCull`]), with exact arithmetic in mind:
//!
//! - The view's clip-space x, y and w are `R p + t`; with `e = -R⁻¹ t` (the
//!   eye), a triangle's doubled screen area, in snapped units with y down,
//!   is `-s_x s_y det(R) (p₀ - e)·N / (w₀ w₁ w₂)`, with `N = (p₁ - p₀) ×
//!   (p₂ - p₀)` and `s_x`, `s_y` the viewport's scales. Its sign is the
//!   facing; the cone and sphere bound `|(p₀ - e)·N̂|` below by a margin `m`
//!   when every normal of the cluster faces the culled way.
//! - Snapping moves each corner by at most `ε` per coordinate (half a unit,
//!   plus the f32 rounding of the clip-space transform, bounded here and
//!   required to stay under another half), which changes a doubled area by
//!   at most `2ε(|d₁|₁ + |d₂|₁) + 8ε²` for edge vectors `d₁`, `d₂`; the
//!   sphere bounds their screen length by the world length over the nearest
//!   `w`.
//! - The cluster is skipped when the area's lower bound exceeds the change's
//!   upper bound for every triangle (by the smallest altitude and shortest
//!   longest edge), and the sphere lies inside every clipping plane by more
//!   than the f32 rounding of the outcodes: setup would then accept each
//!   triangle trivially, find its snapped area non-zero with the culled
//!   sign, and cull it.
//!
//! Orthographic views (no eye point) and clusters whose normals spread over
//! a hemisphere or more are never skipped; they are culled triangle by
//! triangle as before. The tests check the claim directly: every triangle
//! of a skipped cluster is culled by setup.

use glam::{DVec3, DVec4, Mat4, Vec3};
use rayon::prelude::*;

use super::clip::GUARD_BAND;
use super::raster::{Viewport, SUBPIXEL_BITS};
use crate::scene::Cull;

/// Triangles per cluster: consecutive triangles of a mesh, which in most
/// meshes are neighbours whose normals point alike.
pub const CLUSTER_TRIANGLES: usize = 64;

/// The unit roundoff of f32.
const F32_UNIT: f64 = 1.0 / (1u64 << 24) as f64;

/// World-space bounds of one run of triangles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleCluster {
    /// Centre of a sphere holding every corner.
    center: DVec3,
    /// Its radius.
    radius: f64,
    /// Unit axis of a cone holding every unit face normal.
    axis: DVec3,
    /// Cosine of the cone's half-angle (above 0: less than a hemisphere).
    cos_cone: f64,
    /// Sine of the cone's half-angle.
    sin_cone: f64,
    /// The smallest altitude of a triangle onto its longest edge.
    min_altitude: f64,
    /// The shortest longest edge.
    min_longest_edge: f64,
}

impl TriangleCluster {
    /// Bounds of `triangles` (into `positions`); `None` when they cannot be
    /// skipped in any view: a zero-area or non-finite triangle, or normals
    /// spread over a hemisphere.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Option<TriangleCluster> {
        let corners = |t: &[u32; 3]| t.map(|i| positions[i as usize].as_dvec3());
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let mut normal_sum = DVec3::ZERO;
        let (mut min_altitude, mut min_longest_edge) = (f64::INFINITY, f64::INFINITY);
        for t in triangles {
            let [a, b, c] = corners(t);
            lo = lo.min(a).min(b).min(c);
            hi = hi.max(a).max(b).max(c);
            let n = (b - a).cross(c - a);
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            let area2 = n.length();
            if !(area2 > 0.0 && area2.is_finite() && longest.is_finite()) {
                return None;
            }
            normal_sum += n / area2;
            min_altitude = min_altitude.min(area2 / longest);
            min_longest_edge = min_longest_edge.min(longest);
        }
        let axis = normal_sum.try_normalize()?;
        let center = 0.5 * (lo + hi);
        let (mut radius, mut cos_cone) = (0.0f64, 1.0f64);
        for t in triangles {
            let [a, b, c] = corners(t);
            radius = radius.max(a.distance(center)).max(b.distance(center)).max(c.distance(center));
            cos_cone = cos_cone.min((b - a).cross(c - a).normalize().dot(axis));
        }
        // Slack for the f64 rounding of these bounds: a bound a hair too
        // tight could skip a triangle setup would keep.
        const SLACK: f64 = 1e-9;
        let cos_cone = cos_cone - SLACK;
        if !(cos_cone > 0.0 && center.is_finite()) {
            return None;
        }
        Some(TriangleCluster {
            center,
            radius: radius * (1.0 + SLACK) + SLACK * center.abs().max_element(),
            axis,
            cos_cone,
            sin_cone: ((1.0 - cos_cone * cos_cone).max(0.0)).sqrt() + SLACK,
            min_altitude: min_altitude * (1.0 - SLACK),
            min_longest_edge: min_longest_edge * (1.0 - SLACK),
        })
    }
}

/// The clusters of a scene's triangles: cluster `k` holds triangles
/// `k CLUSTER_TRIANGLES ..`, `None` where it can never be skipped.
#[derive(Debug, Clone, Default)]
pub struct ClusterBounds {
    clusters: Vec<Option<TriangleCluster>>,
}

impl ClusterBounds {
    /// Bounds of every run of [`CLUSTER_TRIANGLES`] triangles, in parallel.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> ClusterBounds {
        let clusters =
            triangles.par_chunks(CLUSTER_TRIANGLES).map(|run| TriangleCluster::new(positions, run)).collect();
        ClusterBounds { clusters }
    }

    /// Cluster `k`'s bounds.
    #[inline(always)]
    pub fn get(&self, k: usize) -> Option<&TriangleCluster> {
        self.clusters.get(k).and_then(Option::as_ref)
    }
}

/// The per-view test of [`TriangleCluster`]s (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct ClusterCull {
    /// Rows x, y, z, w of clip_from_world.
    rows: [DVec4; 4],
    /// The eye: where x = y = w = 0.
    eye: DVec3,
    /// Unit normals facing this way (`s (e - p)·N̂ > 0`) are culled: `s` is
    /// the sign of `det R`, negated when front faces are culled.
    culled_side: f64,
    /// `s_x s_y |det R|`.
    area_scale: f64,
    /// Snapped units per NDC unit, in x and y.
    scale: [f64; 2],
    /// The six clipping planes as rows (near, far, then the guard band's
    /// left, right, bottom, top), as [`super::clip::outcode`] tests them.
    planes: [DVec4; 6],
    /// Lengths of the planes' linear parts.
    plane_lengths: [f64; 6],
    /// Lengths of the rows' linear parts.
    row_lengths: [f64; 4],
}

impl ClusterCull {
    /// The test for one view; `None` where no cluster can be skipped (no
    /// culling, or a view without an eye point).
    pub fn new(clip_from_world: Mat4, viewport: Viewport, cull: Cull) -> Option<ClusterCull> {
        let face = match cull {
            Cull::Back => 1.0,
            Cull::Front => -1.0,
            Cull::None => return None,
        };
        let m = clip_from_world.as_dmat4();
        let rows = [m.row(0), m.row(1), m.row(2), m.row(3)];
        let linear = glam::DMat3::from_cols(rows[0].truncate(), rows[1].truncate(), rows[3].truncate()).transpose();
        let det = linear.determinant();
        let size = (linear.row(0).length() * linear.row(1).length() * linear.row(2).length()).max(f64::MIN_POSITIVE);
        // An orthographic view's w row has no linear part: no eye.
        if det.abs() <= 1e-9 * size || det.is_nan() {
            return None;
        }
        let eye = -(linear.inverse() * DVec3::new(rows[0].w, rows[1].w, rows[3].w));
        let grid = (1u64 << SUBPIXEL_BITS) as f64;
        let scale = [0.5 * viewport.width as f64 * grid, 0.5 * viewport.height as f64 * grid];
        let [rx, ry, rz, rw] = rows;
        let g = GUARD_BAND as f64;
        let planes = [rw + rz, rw - rz, g * rw + rx, g * rw - rx, g * rw + ry, g * rw - ry];
        let cull = ClusterCull {
            rows,
            eye,
            culled_side: face * det.signum(),
            area_scale: scale[0] * scale[1] * det.abs(),
            scale,
            planes,
            plane_lengths: planes.map(|q| q.truncate().length()),
            row_lengths: rows.map(|r| r.truncate().length()),
        };
        eye.is_finite().then_some(cull)
    }

    /// Whether setup would cull every triangle of `cluster`.
    pub fn culls(&self, cluster: &TriangleCluster) -> bool {
        let TriangleCluster { center, radius, .. } = *cluster;
        // Every normal faces the culled way, by at least `facing` (the
        // cone's worst normal at the sphere's nearest point). First: the
        // cheapest test, and the one the clusters facing the camera fail.
        let to_eye = self.eye - center;
        let axis = self.culled_side * cluster.axis;
        let facing = to_eye.dot(axis) * cluster.cos_cone - to_eye.cross(axis).length() * cluster.sin_cone - radius;
        if facing.is_nan() || facing <= 0.0 {
            return false;
        }
        let [rx, ry, _, rw] = self.rows;
        let at = |r: DVec4| r.truncate().dot(center) + r.w;
        // How far the f32 clip-space transform of a corner can be from the
        // exact value of row `r`: four roundings of at most the sum of the
        // terms' magnitudes each.
        let rounding = |r: DVec4| 5.0 * F32_UNIT * (r.truncate().abs().dot(center.abs() + radius) + r.w.abs());
        let [round_x, round_y, round_z, round_w] = self.rows.map(rounding);
        // Inside every clipping plane, beyond the f32 rounding of the
        // outcodes, so setup accepts every triangle without clipping.
        let margin = (GUARD_BAND as f64 + 2.0) * (round_x + round_y + round_z + round_w);
        if !(0..6).all(|k| at(self.planes[k]) - radius * self.plane_lengths[k] > margin) {
            return false;
        }
        let [len_x, len_y, _, len_w] = self.row_lengths;
        let (w_lo, w_hi) = (at(rw) - radius * len_w, at(rw) + radius * len_w);
        // How far snapping can move a corner, in snapped units.
        let w_rounded = w_lo - round_w;
        if w_rounded.is_nan() || w_rounded <= 0.0 {
            return false;
        }
        let (gx, gy) = ((at(rx).abs() + radius * len_x) / w_lo, (at(ry).abs() + radius * len_y) / w_lo);
        let moved = |k: usize, round: f64, g: f64| self.scale[k] * (round + g * round_w) / w_rounded;
        let eps = 0.5 + moved(0, round_x, gx).max(moved(1, round_y, gy)) * (1.0 + 1e-6) + 1e-6;
        if eps > 1.0 {
            return false;
        }
        // Screen length per world length of an edge (its 1-norm).
        let stretch = (self.scale[0] * (len_x + gx * len_w) + self.scale[1] * (len_y + gy * len_w)) / w_lo;
        // Per triangle with longest edge L: doubled area at least
        // area_scale facing h L / w_hi³, change at most 4 L stretch + 8
        // (ε <= 1); so (area per L - 4 stretch) L > 8 for every L >= the
        // shortest.
        let per_length = self.area_scale * facing * cluster.min_altitude / (w_hi * w_hi * w_hi) - 4.0 * stretch;
        per_length > 0.0 && per_length * cluster.min_longest_edge * (1.0 - 1e-6) > 8.0 * (1.0 + 1e-6)
    }
}

#[cfg(test)]
mod tests {
    use super::super::clip_position;
    use super::super::raster::Rejected;
    use super::*;
    use crate::camera::{Camera, CameraMatrices, Projection};
    use crate::mesh::shapes::uv_sphere;

    /// A small xorshift generator: the tests need no statistics, only
    /// varied inputs that are the same on every run.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * self.next()
        }
        fn direction(&mut self) -> Vec3 {
            loop {
                let v = Vec3::new(self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0));
                if (0.01..1.0).contains(&v.length_squared()) {
                    return v.normalize();
                }
            }
        }
    }

    /// Checks the module's claim on one view: every triangle of a skipped
    /// cluster lies inside the clipping planes and is culled by setup's own
    /// test of its snapped corners. Returns the clusters skipped.
    fn skipped_clusters(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        clip_from_world: Mat4,
        viewport: Viewport,
        cull: Cull,
    ) -> usize {
        let bounds = ClusterBounds::new(positions, triangles);
        let Some(test) = ClusterCull::new(clip_from_world, viewport, cull) else {
            return 0;
        };
        let mut skipped = 0;
        for (k, run) in triangles.chunks(CLUSTER_TRIANGLES).enumerate() {
            if !bounds.get(k).is_some_and(|c| test.culls(c)) {
                continue;
            }
            skipped += 1;
            for t in run {
                let v = t.map(|i| viewport.project(clip_position(clip_from_world, positions[i as usize])));
                assert!(v.iter().all(|s| s.outcode == 0), "cluster {k}: a corner outside the clipping planes");
                let setup = viewport.setup_projected(
                    [&v[0], &v[1], &v[2]],
                    [Vec3::X, Vec3::Y, Vec3::Z],
                    0,
                    cull != Cull::Front,
                    cull != Cull::Back,
                );
                assert!(setup == Err(Rejected::Culled), "cluster {k}, triangle {t:?}: setup gives {setup:?}");
            }
        }
        skipped
    }

    fn view(eye: Vec3, target: Vec3, fov_y_deg: f32, near: f32, size: (u32, u32)) -> Mat4 {
        let camera =
            Camera { eye, target, up: Vec3::Y, projection: Projection::Perspective { fov_y_deg }, near, far: 100.0 };
        CameraMatrices::new(&camera, size.0, size.1).clip_from_world()
    }

    /// A dense sphere (and mirrored, stretched copies of it) from many
    /// cameras, image sizes and both culling modes.
    #[test]
    fn skipped_clusters_of_a_sphere_are_culled_by_setup() {
        let sphere = uv_sphere(1.0, 160, 81);
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let (mut skipped, mut total) = (0, 0);
        for case in 0..60 {
            let scale = Vec3::new(rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0))
                * if case % 3 == 0 { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
            let positions: Vec<Vec3> = sphere.positions.iter().map(|&p| p * scale).collect();
            let eye = rng.direction() * rng.uniform(2.5, 30.0);
            let target = rng.direction() * rng.uniform(0.0, 0.5);
            let size = (rng.uniform(8.0, 4000.0) as u32, rng.uniform(8.0, 3000.0) as u32);
            let m = view(eye, target, rng.uniform(5.0, 120.0), rng.uniform(0.05, 1.0), size);
            let viewport = Viewport { width: size.0, height: size.1 };
            let cull = if case % 2 == 0 { Cull::Back } else { Cull::Front };
            skipped += skipped_clusters(&positions, &sphere.triangles, m, viewport, cull);
            total += sphere.triangles.len().div_ceil(CLUSTER_TRIANGLES);
        }
        // Not vacuous: most of the far side goes in whole clusters.
        assert!(skipped * 5 > total, "{skipped} of {total} clusters skipped");
    }

    /// Clusters of small triangles seen at grazing angles, where snapping
    /// could turn a back face round: the bound must refuse every cluster it
    /// cannot vouch for, and still vouch for some.
    #[test]
    fn grazing_clusters_are_skipped_only_when_snapping_cannot_flip_them() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut skipped = 0;
        for case in 0..400 {
            // 64 small triangles of one patch, their normals within a few
            // degrees of +z, some of them slivers.
            let size = 10f32.powf(rng.uniform(-4.0, -1.0));
            let mut positions = Vec::new();
            let mut triangles = Vec::new();
            for k in 0..CLUSTER_TRIANGLES as u32 {
                let spread = 10.0 * size;
                let origin = Vec3::new(rng.uniform(-spread, spread), rng.uniform(-spread, spread), 0.0);
                // On the plane z = tx x + ty y through `origin`: normal
                // (-tx, -ty, 1), whatever the triangle's shape.
                let (tx, ty) = (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
                let on_plane = |a: f32, b: f32| origin + Vec3::new(a, b, tx * a + ty * b) * size;
                let height = if case % 2 == 1 && k % 5 == 0 { 10f32.powf(rng.uniform(-3.0, 0.0)) } else { 1.0 };
                positions.extend([origin, on_plane(1.0, 0.0), on_plane(rng.uniform(-0.5, 0.5), height)]);
                triangles.push([3 * k, 3 * k + 1, 3 * k + 2]);
            }
            // From below (behind the patch), at a grazing angle from
            // almost edge-on to head-on.
            let grazing = 10f32.powf(rng.uniform(-2.5, 0.0));
            let dir = Vec3::new(rng.uniform(-1.0, 1.0), 1.0, 0.0).normalize() * (1.0 - grazing) - Vec3::Z * grazing;
            let eye = dir.normalize() * size * 10f32.powf(rng.uniform(1.5, 3.0));
            let size_px = (rng.uniform(16.0, 2048.0) as u32, rng.uniform(16.0, 2048.0) as u32);
            let m = view(eye, Vec3::ZERO, rng.uniform(20.0, 90.0), 0.1 * size, size_px);
            let viewport = Viewport { width: size_px.0, height: size_px.1 };
            let cull = if case % 4 == 3 { Cull::Front } else { Cull::Back };
            skipped += skipped_clusters(&positions, &triangles, m, viewport, cull);
        }
        assert!(skipped > 20, "only {skipped} clusters skipped");
    }

    /// No culling, or no eye point, skips nothing; nor does a cluster whose
    /// normals spread over a hemisphere.
    #[test]
    fn clusters_are_kept_without_culling_an_eye_or_a_narrow_cone() {
        let viewport = Viewport { width: 640, height: 480 };
        let m = view(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 45.0, 0.1, (640, 480));
        assert!(ClusterCull::new(m, viewport, Cull::None).is_none());
        let ortho = Camera { projection: Projection::Orthographic { height: 3.0 }, ..Camera::default() };
        let m_ortho = CameraMatrices::new(&ortho, 640, 480).clip_from_world();
        assert!(ClusterCull::new(m_ortho, viewport, Cull::Back).is_none());
        assert!(ClusterCull::new(m, viewport, Cull::Back).is_some());
        // A coarse sphere: 64 consecutive triangles wrap far round it.
        let coarse = uv_sphere(1.0, 8, 5);
        let bounds = ClusterBounds::new(&coarse.positions, &coarse.triangles);
        assert!(bounds.get(0).is_none());
        // A zero-area triangle rules its cluster out.
        let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert!(TriangleCluster::new(&flat, &[[0, 1, 2]]).is_none());
    }
}
