//! Triangle setup, binning into tiles, and visibility (the z-buffer).
//!
//! Design rules, and why:
//! - Vertices are snapped to a grid of 1/256 sample ([`SUBPIXEL_BITS`]) and
//!   edge functions are evaluated in exact integer arithmetic. Two triangles
//!   sharing an edge then see exactly opposite edge values, and the top-left
//!   fill rule gives every sample on the edge to exactly one of them: closed
//!   meshes have no cracks and no sample is drawn twice.
//! - Sample centres lie at `(i + 0.5, j + 0.5)` in sample units, row 0 at the
//!   top. A triangle covers a sample when the centre is strictly inside or on
//!   a top or left edge.
//! - Rasterization resolves visibility (depth and triangle index per
//!   sample) and hands each sample a triangle keeps to a [`FragmentPayload`].
//!   Phong shading, supersampled frames and frames with AOVs use none
//!   ([`NoPayload`]): shading comes after, once per visible sample
//!   (deferred), so overdraw costs a depth test, not a shading. One-sample
//!   Gouraud frames without AOVs blend each kept sample's colour as it is
//!   rasterized instead (`fragment::GouraudFragments`): a blend costs less
//!   than looking the triangle up again afterwards.
//! - Triangles are kept in submission order in every tile and the depth test
//!   is strict (GL_LESS), so the result does not depend on how tiles are
//!   spread over threads.

use glam::Vec3;

use super::clip::{outcode, outcode_lanes, ClipVertex};
use super::queue::for_each_claimed;
use crate::wide::isa::{kernel, three, Baseline, D4Ops, F8Ops, I8Ops, Isa};
use crate::wide::{f32x8, Lanes};

/// Fractional bits of snapped screen coordinates.
pub const SUBPIXEL_BITS: u32 = 8;
const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;

/// Tile edge in pixels. A tile's samples (at most 256 x 256 with 4x4
/// supersampling) stay in the core's cache while it is rasterized and shaded.
pub const TILE_PIXELS: u32 = 64;

/// Bounding boxes (clamped to the tile) narrower than this many samples are
/// rasterized by testing eight samples of a row at a time against the
/// edges, in i32 lanes, rather than by solving each row for its span (three
/// 64-bit divisions a row, worth it for long spans only).
const BOX_WIDTH: i32 = 32;

/// Boxes narrower than this test their samples one by one.
const NARROW_WIDTH: i32 = 4;

/// Marks an empty sample in the visibility buffer.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// A triangle ready to rasterize: snapped, oriented so that its edge
/// functions are positive inside, with what shading needs to interpolate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetupTriangle {
    /// Snapped x of the corners, in 1/256 samples.
    pub x: [i32; 3],
    /// Snapped y of the corners, in 1/256 samples (down).
    pub y: [i32; 3],
    /// The depth plane `[z0, dzdx, dzdy]`: NDC depth at a sample centre
    /// `(x, y)` (in samples) is `(z0 + dzdy (y - y_0)) + dzdx (x - x_0)`,
    /// with `(x_0, y_0)` corner 0 and `z0` its depth.
    pub depth: [f32; 3],
    /// Index of the original triangle in the world geometry.
    pub triangle: u32,
    /// True when the triangle faces the camera (counter-clockwise on screen
    /// in OpenGL's y-up sense).
    pub front: bool,
    /// Inclusive sample bounds `[x0, y0, x1, y1]`, clamped to the image.
    pub bounds: [i32; 4],
    /// Planes `q_j = a_j dx + b_j dy + c_j` over the sample grid, with
    /// `(dx, dy)` the offset from sample `(bounds[0], bounds[1])`, such that
    /// the perspective-correct weights of the *original* triangle's corners
    /// `j` (in its own order, whatever the orientation or clipping) are
    /// `q_j / sum q`. For a piece of a clipped triangle these are the
    /// piece's planes (`weight_k / w_k`) blended by its corners'
    /// barycentrics, which is again a plane; so shading never needs to know
    /// whether a triangle was clipped.
    pub persp: [[f32; 3]; 3],
    /// Bit `k` set when edge `k` (opposite corner `k`) is not a top or left
    /// edge, so that a sample exactly on it is outside (the fill rule).
    bias: u8,
    /// For bounds of at most 2 x 2 samples, the samples covered, found at
    /// setup: bit `dx + 2 dy` for sample `(bounds[0] + dx, bounds[1] + dy)`
    /// (never 0: such a triangle is dropped). 0 for larger bounds.
    small_coverage: u8,
}

/// Why a triangle produced nothing to rasterize.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejected {
    /// Zero area after snapping, or non-finite coordinates.
    Degenerate,
    /// Removed by face culling.
    Culled,
    /// Its bounds hold no sample centre of the image.
    Offscreen,
    /// A small triangle on screen that covers none of the sample centres of
    /// its bounds (it would rasterize to nothing); counted as rasterized.
    Uncovered,
}

/// Converts clip space to the snapped sample grid for one image.
#[derive(Debug, Clone, Copy)]
pub struct Viewport {
    /// Width in samples.
    pub width: u32,
    /// Height in samples.
    pub height: u32,
}

/// A vertex projected to the snapped sample grid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScreenVertex {
    /// The clip-space position's [`outcode`]: zero inside every clipping
    /// plane.
    pub outcode: u8,
    /// Snapped x, in 1/256 samples.
    pub x: i32,
    /// Snapped y, in 1/256 samples (down).
    pub y: i32,
    /// NDC depth.
    pub z: f32,
    /// 1 / w.
    pub inv_w: f32,
    /// False for a non-finite vertex or one at or behind the eye plane.
    pub valid: bool,
}

impl Viewport {
    /// Project a clip-space point to the sample grid (y down), with its NDC
    /// z and 1/w.
    #[inline]
    pub fn project(&self, clip: glam::Vec4) -> ScreenVertex {
        let outcode = outcode(clip);
        if !clip.is_finite() || clip.w <= 0.0 {
            return ScreenVertex { outcode, ..ScreenVertex::default() };
        }
        let inv_w = 1.0 / clip.w as f64;
        let x = (clip.x as f64 * inv_w + 1.0) * 0.5 * self.width as f64;
        let y = (1.0 - clip.y as f64 * inv_w) * 0.5 * self.height as f64;
        ScreenVertex {
            outcode,
            x: snap(x),
            y: snap(y),
            z: (clip.z as f64 * inv_w) as f32,
            inv_w: inv_w as f32,
            valid: true,
        }
    }

    /// [`Viewport::project`] of eight points given coordinate by coordinate
    /// (`[x, y, z, w]`, lane `i` point `i`): the same values in the fields a
    /// triangle inside every clipping plane uses (`x` and `y` of a vertex
    /// outside the guard band may differ: they are never read). The scalar
    /// path's operations in its order, in f64 lanes.
    #[inline]
    pub fn project_eight(&self, lanes: [f32x8; 4]) -> [ScreenVertex; 8] {
        self.project_eight_in(Baseline::new(), lanes)
    }

    /// [`Viewport::project_eight`] in the lanes of `I`.
    #[inline(always)]
    pub fn project_eight_in<I: Isa>(&self, _: I, [x, y, z, w]: [I::F8; 4]) -> [ScreenVertex; 8] {
        let outcodes = outcode_lanes::<I>(x, y, z, w).to_array();
        let finite = x.is_finite() & y.is_finite() & z.is_finite() & w.is_finite();
        let valid = finite & w.cmp_gt(I::F8::splat(0.0));
        let (width, height) = (I::D4::splat(self.width as f64), I::D4::splat(self.height as f64));
        let (one, half, grid) = (I::D4::splat(1.0), I::D4::splat(0.5), I::D4::splat(ONE as f64));
        let ([x0, x1], [y0, y1], [z0, z1], [w0, w1]) = (I::widen(x), I::widen(y), I::widen(z), I::widen(w));
        let (inv_w0, inv_w1) = (one / w0, one / w1);
        // An invalid vertex is all zeros but its outcode, as `project` makes it.
        let valid_int: I::I8 = bytemuck::cast(valid);
        // `snap`: floor(v ONE + 1/2).
        let snap = kernel(
            #[inline(always)]
            |v0: I::D4, v1: I::D4| (I::floor_to_i32(v0 * grid + half, v1 * grid + half) & valid_int).to_array(),
        );
        let sx = snap(((x0 * inv_w0 + one) * half) * width, ((x1 * inv_w1 + one) * half) * width);
        let sy = snap(((one - y0 * inv_w0) * half) * height, ((one - y1 * inv_w1) * half) * height);
        let sz = I::F8::keep(valid, I::narrow(z0 * inv_w0, z1 * inv_w1)).to_array();
        let iw = I::F8::keep(valid, I::narrow(inv_w0, inv_w1)).to_array();
        let valid = valid.move_mask();
        std::array::from_fn(|i| ScreenVertex {
            outcode: outcodes[i] as u8,
            x: sx[i],
            y: sy[i],
            z: sz[i],
            inv_w: iw[i],
            valid: valid >> i & 1 != 0,
        })
    }

    /// Snap, orient, cull and bound the triangle `(a, b, c)`, a piece of
    /// original triangle `triangle`.
    #[inline]
    pub fn setup(
        &self,
        corners: [&ClipVertex; 3],
        triangle: u32,
        keep_front: bool,
        keep_back: bool,
    ) -> Result<SetupTriangle, Rejected> {
        let [a, b, c] = corners.map(|v| self.project(v.clip));
        self.setup_projected([&a, &b, &c], corners.map(|v| v.bary), triangle, keep_front, keep_back)
    }

    /// [`Viewport::setup`] for corners already projected (the vertex stage
    /// projects each shared vertex once) with barycentrics `bary`.
    #[inline(always)]
    pub fn setup_projected(
        &self,
        corners: [&ScreenVertex; 3],
        mut bary: [Vec3; 3],
        triangle: u32,
        keep_front: bool,
        keep_back: bool,
    ) -> Result<SetupTriangle, Rejected> {
        if !(corners[0].valid && corners[1].valid && corners[2].valid) {
            return Err(Rejected::Degenerate);
        }
        let mut x = corners.map(|v| v.x);
        let mut y = corners.map(|v| v.y);
        let area = edge(x[0], y[0], x[1], y[1], x[2] as i64, y[2] as i64);
        if area == 0 {
            return Err(Rejected::Degenerate);
        }
        // With y pointing down, a negative signed area is counter-clockwise
        // as seen on screen: a front face (GL_CCW). Culling needs nothing
        // but the snapped corners.
        let front = area < 0;
        if (front && !keep_front) || (!front && !keep_back) {
            return Err(Rejected::Culled);
        }
        let mut z = corners.map(|v| v.z);
        let mut inv_w = corners.map(|v| v.inv_w);
        let clipped = bary != [Vec3::X, Vec3::Y, Vec3::Z];
        // Rasterize every triangle with positive orientation.
        if front {
            x.swap(1, 2);
            y.swap(1, 2);
            z.swap(1, 2);
            inv_w.swap(1, 2);
            bary.swap(1, 2);
        }
        let (min_x, max_x) = (x[0].min(x[1]).min(x[2]), x[0].max(x[1]).max(x[2]));
        let (min_y, max_y) = (y[0].min(y[1]).min(y[2]), y[0].max(y[1]).max(y[2]));
        // Sample i is a candidate when its centre i*ONE + HALF lies in
        // [min, max]: the first is ceil((min - HALF) / ONE), the last
        // floor((max - HALF) / ONE) (an arithmetic shift floors).
        let first = |min: i32| (min as i64 - HALF + ONE - 1) >> SUBPIXEL_BITS;
        let last = |max: i32| (max as i64 - HALF) >> SUBPIXEL_BITS;
        let x0 = first(min_x).max(0);
        let y0 = first(min_y).max(0);
        let x1 = last(max_x).min(self.width as i64 - 1);
        let y1 = last(max_y).min(self.height as i64 - 1);
        if x0 > x1 || y0 > y1 {
            return Err(Rejected::Offscreen);
        }
        let bias = u8::from(!is_top_left(x[1], y[1], x[2], y[2]))
            | u8::from(!is_top_left(x[2], y[2], x[0], y[0])) << 1
            | u8::from(!is_top_left(x[0], y[0], x[1], y[1])) << 2;
        let mut t = SetupTriangle {
            x,
            y,
            depth: [z[0], 0.0, 0.0],
            triangle,
            front,
            bounds: [x0 as i32, y0 as i32, x1 as i32, y1 as i32],
            persp: [[0.0; 3]; 3],
            bias,
            small_coverage: 0,
        };
        // Weight k is edge k / area: linear over the grid, one sample step
        // changes edge a->b by -(b.y - a.y) ONE in x and (b.x - a.x) ONE in y.
        let e = t.edges_at(t.bounds[0], t.bounds[1]);
        let [step_x, step_y] = t.steps();
        // A box of at most 2 x 2 samples (most triangles of a dense mesh):
        // test its sample centres now, as the rasterizer would, and drop a
        // triangle that covers none before computing its planes, storing,
        // binning and rasterizing it.
        if x1 - x0 <= 1 && y1 - y0 <= 1 {
            let biased = t.with_fill_rule(e);
            let covers = |dx: i64, dy: i64| {
                let v: [i64; 3] = std::array::from_fn(|k| biased[k] + step_x[k] * dx + step_y[k] * dy);
                (v[0] | v[1] | v[2]) >= 0
            };
            let (w, h) = (x1 - x0, y1 - y0);
            t.small_coverage = u8::from(covers(0, 0))
                | u8::from(w > 0 && covers(1, 0)) << 1
                | u8::from(h > 0 && covers(0, 1)) << 2
                | u8::from(w > 0 && h > 0 && covers(1, 1)) << 3;
            if t.small_coverage == 0 {
                return Err(Rejected::Uncovered);
            }
        }
        let inv_area = 1.0 / t.area2() as f64;
        let [x0f, x1f, x2f] = t.x.map(|v| v as f64);
        let [y0f, y1f, y2f] = t.y.map(|v| v as f64);
        let steps = [(y2f - y1f, x2f - x1f), (y0f - y2f, x0f - x2f), (y1f - y0f, x1f - x0f)];
        let corner_planes: [[f64; 3]; 3] = std::array::from_fn(|k| {
            let iw = inv_w[k] as f64 * inv_area;
            let (dy, dx) = steps[k];
            [-dy * ONE as f64 * iw, dx * ONE as f64 * iw, e[k] as f64 * iw]
        });
        // To the original corners: plane j = sum over corners k of
        // bary[k][j] plane k; for an unclipped triangle that is undoing the
        // swap above.
        if clipped {
            t.persp = std::array::from_fn(|j| {
                let weight = |k: usize| bary[k][j] as f64;
                std::array::from_fn(|c| {
                    (weight(0) * corner_planes[0][c]
                        + weight(1) * corner_planes[1][c]
                        + weight(2) * corner_planes[2][c]) as f32
                })
            });
        } else {
            let order = if front { [0, 2, 1] } else { [0, 1, 2] };
            t.persp = order.map(|k| corner_planes[k].map(|v| v as f32));
        }
        // Depth is linear in screen space; weight k = edge k / area, so one
        // sample step changes it by the edge's step / area.
        let dz1 = (z[1] - z[0]) as f64;
        let dz2 = (z[2] - z[0]) as f64;
        t.depth[1] = ((step_x[1] as f64 * dz1 + step_x[2] as f64 * dz2) * inv_area) as f32;
        t.depth[2] = ((step_y[1] as f64 * dz1 + step_y[2] as f64 * dz2) * inv_area) as f32;
        Ok(t)
    }
}

/// A screen coordinate (in samples) to the 1/256 grid, rounding half up.
/// `floor` by truncation and correction: `f64::round` is a libm call on
/// baseline x86-64, and this runs once per vertex. The guard band keeps `v`
/// far inside the i32 range for every vertex a triangle inside the clipping
/// planes uses; vertices beyond it (whose result is never read) saturate
/// rather than overflow.
#[inline(always)]
fn snap(v: f64) -> i32 {
    let r = v * ONE as f64 + 0.5;
    let t = r as i64;
    t.saturating_sub(i64::from((t as f64) > r)) as i32
}

/// The offset in samples from corner coordinate `corner` (in 1/256 sample)
/// to the centre of sample `sample`, rounded once to f32 (the integer
/// difference is exact; scaling by 1/256 is exact too).
#[inline(always)]
fn offset(sample: i32, corner: i32) -> f32 {
    (sample as i64 * ONE + HALF - corner as i64) as f32 * (1.0 / ONE as f32)
}

/// [`offset`] for the eight samples `sample + i`, lane `i`: the same bits
/// (the integer difference fits i32 for every snapped coordinate, guard
/// band included).
#[inline(always)]
fn offset_lanes<I: Isa>(sample: i32, corner: i32) -> I::F8 {
    let steps = I::lane_index() * I::I8::splat(ONE as i32);
    I::F8::from_i32x8(I::I8::splat(sample * ONE as i32 + HALF as i32 - corner) + steps) * I::F8::splat(1.0 / ONE as f32)
}

/// The edge function of `a -> b` at `p`: positive on the inside of a
/// positively oriented triangle. Exact in i64 for coordinates below 2^30.
#[inline(always)]
fn edge(ax: i32, ay: i32, bx: i32, by: i32, px: i64, py: i64) -> i64 {
    (bx as i64 - ax as i64) * (py - ay as i64) - (by as i64 - ay as i64) * (px - ax as i64)
}

/// The top-left rule: on a top edge (horizontal, interior below) or a left
/// edge (going up on screen), samples exactly on the edge are inside.
#[inline(always)]
fn is_top_left(ax: i32, ay: i32, bx: i32, by: i32) -> bool {
    let dy = by - ay;
    dy < 0 || (dy == 0 && bx > ax)
}

impl SetupTriangle {
    /// The three edge functions at the centre of sample `(sx, sy)`, each for
    /// the edge opposite the corresponding corner. Zero-or-positive (after
    /// the fill-rule bias) means inside.
    #[inline(always)]
    pub fn edges_at(&self, sx: i32, sy: i32) -> [i64; 3] {
        let px = sx as i64 * ONE + HALF;
        let py = sy as i64 * ONE + HALF;
        let [x0, x1, x2] = self.x;
        let [y0, y1, y2] = self.y;
        [edge(x1, y1, x2, y2, px, py), edge(x2, y2, x0, y0, px, py), edge(x0, y0, x1, y1, px, py)]
    }

    /// Edge values `e` (as [`SetupTriangle::edges_at`] gives them) with the
    /// fill-rule bias applied: a sample is inside where all three are >= 0
    /// (on a non-top-left edge, zero is outside).
    #[inline(always)]
    fn with_fill_rule(&self, e: [i64; 3]) -> [i64; 3] {
        std::array::from_fn(|k| e[k] - i64::from((self.bias >> k) & 1))
    }

    /// How the edge functions change per sample step: `[step_x, step_y]`.
    /// Stepping one sample right changes edge a->b by -(b.y - a.y) ONE, one
    /// sample down by (b.x - a.x) ONE.
    #[inline(always)]
    fn steps(&self) -> [[i64; 3]; 2] {
        let [x0, x1, x2] = self.x.map(i64::from);
        let [y0, y1, y2] = self.y.map(i64::from);
        [[-(y2 - y1) * ONE, -(y0 - y2) * ONE, -(y1 - y0) * ONE], [(x2 - x1) * ONE, (x0 - x2) * ONE, (x1 - x0) * ONE]]
    }

    /// Twice the snapped area, in (1/256 sample)^2; always positive.
    #[inline(always)]
    pub fn area2(&self) -> i64 {
        edge(self.x[0], self.y[0], self.x[1], self.y[1], self.x[2] as i64, self.y[2] as i64)
    }

    /// The perspective-correct weight planes of the original triangle's
    /// corners, as a small copy that shading keeps for a run of samples.
    #[inline(always)]
    pub fn weight_planes(&self) -> WeightPlanes {
        WeightPlanes { persp: self.persp, origin: [self.bounds[0], self.bounds[1]] }
    }

    /// Perspective-correct weights of the original triangle's corners at the
    /// centre of sample `(sx, sy)`.
    #[inline(always)]
    pub fn original_weights(&self, sx: i32, sy: i32) -> Vec3 {
        self.weight_planes().at(sx, sy)
    }
}

/// The perspective-correct weight planes of a set-up triangle (see
/// [`SetupTriangle::persp`]).
#[derive(Debug, Clone, Copy)]
pub struct WeightPlanes {
    persp: [[f32; 3]; 3],
    origin: [i32; 2],
}

impl WeightPlanes {
    /// Weights of the original triangle's corners at the centre of sample
    /// `(sx, sy)`.
    #[inline(always)]
    pub fn at(&self, sx: i32, sy: i32) -> Vec3 {
        let [a, b, c] = self.weights((sx - self.origin[0]) as f32, (sy - self.origin[1]) as f32);
        Vec3::new(a, b, c)
    }

    /// [`WeightPlanes::at`] in the scalar lane of `I` (the same bits).
    #[inline(always)]
    pub fn at_in<I: Isa>(&self, sx: i32, sy: i32) -> [I::F1; 3] {
        self.weights(I::F1::from((sx - self.origin[0]) as f32), I::F1::from((sy - self.origin[1]) as f32))
    }

    /// [`WeightPlanes::at`] for the eight samples `(sx + i, sy)`, lane `i`:
    /// the same arithmetic, so the same bits.
    #[inline(always)]
    pub fn at_lanes<I: Isa>(&self, sx: i32, sy: i32) -> [I::F8; 3] {
        let dx = I::F8::from_i32x8(I::I8::splat(sx - self.origin[0]) + I::lane_index());
        self.weights(dx, I::F8::splat((sy - self.origin[1]) as f32))
    }

    /// Texture coordinates `st` of the corners at the eight samples `(sx +
    /// i, sy)`, perspective-correct through the same weights as every
    /// attribute, with their exact screen-space derivatives per sample: with
    /// `q_i` the planes and `S = sum q_i`, `s = sum s_i q_i / S` and
    /// `ds/dx = sum (s_i - s) a_i / S` (`a_i = dq_i/dx`; likewise `y`).
    /// Returns `[s, t]` and `[ds/dx, dt/dx, ds/dy, dt/dy]`.
    #[inline(always)]
    pub fn texcoords_lanes<I: Isa>(&self, sx: i32, sy: i32, st: [glam::Vec2; 3]) -> ([I::F8; 2], [I::F8; 4]) {
        let dx = I::F8::from_i32x8(I::I8::splat(sx - self.origin[0]) + I::lane_index());
        let dy = I::F8::splat((sy - self.origin[1]) as f32);
        let q = three(
            #[inline(always)]
            |i| {
                let [a, b, c] = self.persp[i];
                I::F8::splat(a).mul_add(dx, I::F8::splat(b).mul_add(dy, I::F8::splat(c)))
            },
        );
        let inv = I::F8::splat(1.0) / (q[0] + q[1] + q[2]);
        let w = [q[0] * inv, q[1] * inv, q[2] * inv];
        let value = kernel(
            #[inline(always)]
            |k: usize| {
                let v = |i: usize| I::F8::splat(st[i][k]);
                v(2).mul_add(w[2], v(1).mul_add(w[1], v(0) * w[0]))
            },
        );
        let (s, t) = (value(0), value(1));
        let slope = kernel(
            #[inline(always)]
            |k: usize, at: I::F8, axis: usize| {
                let d = |i: usize| I::F8::splat(st[i][k]) - at;
                let p = |i: usize| I::F8::splat(self.persp[i][axis]);
                d(2).mul_add(p(2), d(1).mul_add(p(1), d(0) * p(0))) * inv
            },
        );
        ([s, t], [slope(0, s, 0), slope(1, t, 0), slope(0, s, 1), slope(1, t, 1)])
    }

    #[inline(always)]
    fn weights<T: Lanes>(&self, dx: T, dy: T) -> [T; 3] {
        let plane = kernel(
            #[inline(always)]
            |[a, b, c]: [f32; 3]| T::splat(a).mul_add(dx, T::splat(b).mul_add(dy, T::splat(c))),
        );
        let q = [plane(self.persp[0]), plane(self.persp[1]), plane(self.persp[2])];
        let s = T::splat(1.0) / (q[0] + q[1] + q[2]);
        [q[0] * s, q[1] * s, q[2] * s]
    }
}

/// Bits of a [`SetupList`] index that address a triangle within its run.
pub const RUN_BITS: u32 = 15;

/// Setup triangles in submission order, kept in the runs the parallel setup
/// produced rather than copied into one array. Index `i` is run
/// `i >> RUN_BITS`, element `i & (2^RUN_BITS - 1)`.
#[derive(Debug, Clone, Default)]
pub struct SetupList {
    runs: Vec<Vec<SetupTriangle>>,
}

impl SetupList {
    /// The list of `runs`, each shorter than `2^RUN_BITS`.
    pub fn new(runs: Vec<Vec<SetupTriangle>>) -> SetupList {
        debug_assert!(runs.iter().all(|r| r.len() < 1 << RUN_BITS));
        SetupList { runs }
    }

    /// The runs back, to reuse their buffers.
    pub fn into_runs(self) -> Vec<Vec<SetupTriangle>> {
        self.runs
    }

    /// The triangle with index `i`.
    #[inline(always)]
    pub fn get(&self, i: u32) -> &SetupTriangle {
        &self.runs[(i >> RUN_BITS) as usize][(i & ((1 << RUN_BITS) - 1)) as usize]
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.runs.iter().map(Vec::len).sum()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.runs.iter().all(Vec::is_empty)
    }
}

/// The tiles a triangle's bounds overlap, inclusive: `[x0, y0, x1, y1]` in
/// tiles.
pub type TileRect = [u16; 4];

/// The triangles overlapping each tile, in submission order.
#[derive(Debug, Clone, Default)]
pub struct TileBins {
    /// Tiles per row.
    pub columns: u32,
    /// Tile rows.
    pub rows: u32,
    /// Tile edge in samples (a power of two).
    pub tile_samples: u32,
    /// [`SetupList`] indices of every tile (row-major), one tile after the
    /// other; see [`TileBins::bin`].
    pub indices: Vec<u32>,
    /// Tile `t`'s indices are `indices[offsets[t]..offsets[t + 1]]`.
    pub offsets: Vec<usize>,
}

impl TileBins {
    /// The tiles of `tile_samples` samples (a power of two) that sample
    /// bounds `[x0, y0, x1, y1]` (inclusive, inside the image) overlap.
    #[inline(always)]
    pub fn tile_rect(bounds: [i32; 4], tile_samples: u32) -> TileRect {
        let shift = tile_samples.trailing_zeros();
        bounds.map(|v| (v as u32 >> shift) as u16)
    }

    /// Bin triangles by their tile rectangles: `rects[r][k]` is that of
    /// [`SetupList`] index `(r << RUN_BITS) | k`.
    ///
    /// A counting sort: groups of runs count their triangles per tile in
    /// parallel, a prefix sum over (tile, group) gives every group its place
    /// in every tile, and the groups scatter in parallel. Each tile's indices
    /// come out in submission order.
    pub fn new(rects: &[Vec<TileRect>], viewport: Viewport, tile_samples: u32) -> TileBins {
        let mut bins = TileBins::default();
        bins.rebuild(rects, viewport, tile_samples);
        bins
    }

    /// As [`TileBins::new`], into `self`, reusing its buffers.
    pub fn rebuild(&mut self, rects: &[Vec<TileRect>], viewport: Viewport, tile_samples: u32) {
        use std::sync::atomic::{AtomicU32, Ordering};
        assert!(tile_samples.is_power_of_two(), "tile edge must be a power of two");
        let columns = viewport.width.div_ceil(tile_samples);
        let rows = viewport.height.div_ceil(tile_samples);
        let tiles = (columns * rows) as usize;
        // A few groups per thread balance the work; each holds a counter per tile.
        let groups = (2 * rayon::current_num_threads()).clamp(1, 16);
        let per_group = rects.len().div_ceil(groups).max(1);
        let mut counting: Vec<(&[Vec<TileRect>], Vec<usize>)> =
            rects.chunks(per_group).map(|group| (group, Vec::new())).collect();
        for_each_claimed(&mut counting, |(group, counts)| {
            counts.resize(tiles, 0);
            for r in group.iter().flatten() {
                for ty in r[1] as usize..=r[3] as usize {
                    for tx in r[0] as usize..=r[2] as usize {
                        counts[ty * columns as usize + tx] += 1;
                    }
                }
            }
        });
        let mut cursors: Vec<Vec<usize>> = counting.into_iter().map(|(_, counts)| counts).collect();
        // Counts to the first slot of each (group, tile).
        let mut offsets = std::mem::take(&mut self.offsets);
        offsets.clear();
        let mut total = 0;
        for tile in 0..tiles {
            offsets.push(total);
            for group in cursors.iter_mut() {
                let n = group[tile];
                group[tile] = total;
                total += n;
            }
        }
        offsets.push(total);
        // Every slot is written exactly once, by one group; relaxed atomic
        // stores are plain stores, and keep this free of `unsafe`.
        // The old buffer, in place (`AtomicU32` and `u32` have the same
        // layout, so collecting reuses the allocation).
        let mut indices: Vec<AtomicU32> = std::mem::take(&mut self.indices).into_iter().map(AtomicU32::new).collect();
        indices.truncate(total);
        indices.resize_with(total, || AtomicU32::new(0));
        let mut scatter: Vec<_> = rects.chunks(per_group).zip(cursors.iter_mut()).enumerate().collect();
        for_each_claimed(&mut scatter, |(g, (group, cursor))| {
            for (j, run) in group.iter().enumerate() {
                let run_bits = ((*g * per_group + j) as u32) << RUN_BITS;
                for (k, r) in run.iter().enumerate() {
                    for ty in r[1] as usize..=r[3] as usize {
                        for tx in r[0] as usize..=r[2] as usize {
                            let slot = &mut cursor[ty * columns as usize + tx];
                            indices[*slot].store(run_bits | k as u32, Ordering::Relaxed);
                            *slot += 1;
                        }
                    }
                }
            }
        });
        // In place again.
        let indices = indices.into_iter().map(AtomicU32::into_inner).collect();
        *self = TileBins { columns, rows, tile_samples, indices, offsets };
    }

    /// The [`SetupList`] indices of tile `tile` (row-major), in submission
    /// order.
    #[inline(always)]
    pub fn bin(&self, tile: usize) -> &[u32] {
        &self.indices[self.offsets[tile]..self.offsets[tile + 1]]
    }
}

/// What a rasterizer does with each sample it keeps, besides writing its
/// depth and triangle: nothing, for deferred shading ([`NoPayload`]), or
/// shade it at once (the one-pass Gouraud path, `resolve.rs`). A type
/// parameter, so each kind is its own loop with nothing dispatched per
/// sample.
pub trait FragmentPayload<I: Isa> {
    /// Sample `slot` of the buffer, `(sx, sy)`, was kept.
    fn keep_sample(&mut self, slot: usize, sx: i32, sy: i32);
    /// The lanes `kept` (all bits set) of the eight samples from `slot`,
    /// `(sx + i, sy)`, were kept; `kept` may have no lane set.
    fn keep_lanes(&mut self, slot: usize, sx: i32, sy: i32, kept: I::F8);
}

/// Depth and triangle only (deferred shading).
pub struct NoPayload;

impl<I: Isa> FragmentPayload<I> for NoPayload {
    #[inline(always)]
    fn keep_sample(&mut self, _: usize, _: i32, _: i32) {}
    #[inline(always)]
    fn keep_lanes(&mut self, _: usize, _: i32, _: i32, _: I::F8) {}
}

/// Depth and triangle index per sample of one tile.
///
/// Rows are [`VisibilityBuffer::stride`] samples apart, a multiple of
/// [`LANES`], so the shade and resolve stages read and write eight
/// neighbouring samples of a row with whole-vector loads and stores; the
/// samples past a row's end are empty.
#[derive(Debug, Clone)]
pub struct VisibilityBuffer {
    /// Sample rectangle of the tile: `[x0, y0, width, height]`.
    pub rect: [i32; 4],
    /// Distance between rows in the arrays: `width` rounded up to [`LANES`].
    pub stride: i32,
    /// NDC depth of the nearest fragment; +inf where empty.
    pub depth: Vec<f32>,
    /// Setup-triangle index of the nearest fragment, or [`NO_TRIANGLE`].
    pub triangle: Vec<u32>,
    /// Inclusive sample bounds `[x0, y0, x1, y1]` of what the triangles
    /// rasterized since the last reset could touch (their bounds clamped to
    /// the rectangle), empty (`x0 > x1`) when none could.
    drawn: [i32; 4],
}

/// Samples of a row read or written together by the SIMD loops.
pub const LANES: i32 = 8;

/// [`VisibilityBuffer::drawn`] before anything is rasterized.
const NOTHING_DRAWN: [i32; 4] = [i32::MAX, i32::MAX, i32::MIN, i32::MIN];

impl Default for VisibilityBuffer {
    /// An empty buffer, grown by the first [`VisibilityBuffer::reset`].
    fn default() -> VisibilityBuffer {
        VisibilityBuffer::with_capacity(0)
    }
}

impl VisibilityBuffer {
    /// An empty buffer able to hold `capacity` samples (it grows when a
    /// larger rectangle is reset into it).
    pub fn with_capacity(capacity: usize) -> VisibilityBuffer {
        let n = capacity + LANES as usize;
        VisibilityBuffer {
            rect: [0; 4],
            stride: 0,
            depth: vec![f32::INFINITY; n],
            triangle: vec![NO_TRIANGLE; n],
            drawn: NOTHING_DRAWN,
        }
    }

    /// Clear for the tile with sample rectangle `rect`.
    pub fn reset(&mut self, rect: [i32; 4]) {
        self.rect = rect;
        self.drawn = NOTHING_DRAWN;
        self.stride = (rect[2] + LANES - 1) / LANES * LANES;
        // Eight samples of slack: a span's last vector may run past the end.
        let n = (self.stride * rect[3]) as usize + LANES as usize;
        if self.depth.len() < n {
            self.depth.resize(n, f32::INFINITY);
            self.triangle.resize(n, NO_TRIANGLE);
        }
        self.depth[..n].fill(f32::INFINITY);
        self.triangle[..n].fill(NO_TRIANGLE);
    }

    /// The sample rectangle `[x0, y0, x1, y1)` outside which every sample is
    /// still empty, its left edge moved left to a whole block of [`LANES`]
    /// from the rectangle's (so that [`VisibilityBuffer::block_ids`] reads
    /// aligned blocks); `None` when nothing rasterized since the reset
    /// could touch a sample. Found while rasterizing, so a tile's triangles
    /// are read once, not once more to bound them.
    pub fn drawn_blocks(&self) -> Option<[i32; 4]> {
        let [x0, y0, x1, y1] = self.drawn;
        let aligned = self.rect[0] + (x0 - self.rect[0]) / LANES * LANES;
        (x0 <= x1 && y0 <= y1).then_some([aligned, y0, x1 + 1, y1 + 1])
    }

    /// The index in [`VisibilityBuffer::depth`] and
    /// [`VisibilityBuffer::triangle`] of sample `(sx, sy)` of the rectangle.
    #[inline(always)]
    pub fn slot(&self, sx: i32, sy: i32) -> usize {
        ((sy - self.rect[1]) * self.stride + (sx - self.rect[0])) as usize
    }

    /// The triangles of the eight samples from `slot` (a row's samples
    /// from a multiple of [`LANES`] lie in one row, padding included).
    #[inline(always)]
    pub fn block_ids(&self, slot: usize) -> [u32; 8] {
        self.triangle[slot..slot + 8].try_into().unwrap_or([NO_TRIANGLE; 8])
    }

    /// The depth test (GL_LESS): sample `slot` takes triangle `index` where
    /// `z` is nearer than what it holds.
    #[inline(always)]
    fn keep_nearer(&mut self, slot: usize, z: f32, index: u32) -> bool {
        let nearer = z < self.depth[slot];
        if nearer {
            self.depth[slot] = z;
            self.triangle[slot] = index;
        }
        nearer
    }

    /// [`VisibilityBuffer::keep_nearer`] on the eight samples from `slot`: those of
    /// `lanes` where `z` is nearer than what they hold take it and triangle
    /// `index` (splatted); the others keep their values. Returns the lanes
    /// that took it.
    #[inline(always)]
    fn keep_nearer_lanes<I: Isa>(&mut self, slot: usize, z: I::F8, lanes: I::F8, index: I::I8) -> I::F8 {
        let depth: &mut [f32; 8] = (&mut self.depth[slot..slot + 8]).try_into().expect("eight samples of slack");
        let old = I::F8::from(*depth);
        let nearer = z.cmp_lt(old) & lanes;
        *depth = nearer.blend(z, old).to_array();
        let ids: &mut [u32; 8] = (&mut self.triangle[slot..slot + 8]).try_into().expect("eight samples of slack");
        let old_ids: I::I8 = bytemuck::cast(*ids);
        *ids = bytemuck::cast(bytemuck::cast::<I::F8, I::I8>(nearer).blend(index, old_ids));
        nearer
    }

    /// Rasterize triangle `index` (`t`) into the tile: keep each covered
    /// sample where it is nearer than what is there.
    /// (The ISA is chosen per call: for tests and benches; the pipeline
    /// calls [`VisibilityBuffer::rasterize_with`] in its own.)
    pub fn rasterize(&mut self, t: &SetupTriangle, index: u32) {
        crate::with_isa!(|isa| isa.run(
            #[inline(always)]
            || self.rasterize_with(isa, t, index, &mut NoPayload)
        ))
    }

    /// [`VisibilityBuffer::rasterize`], telling `payload` of every sample
    /// kept (after its depth and triangle are written).
    #[inline(always)]
    pub fn rasterize_with<I: Isa, P: FragmentPayload<I>>(
        &mut self,
        _: I,
        t: &SetupTriangle,
        index: u32,
        payload: &mut P,
    ) {
        let [rx, ry, rw, rh] = self.rect;
        let stride = self.stride;
        let x0 = t.bounds[0].max(rx);
        let y0 = t.bounds[1].max(ry);
        let x1 = t.bounds[2].min(rx + rw - 1);
        let y1 = t.bounds[3].min(ry + rh - 1);
        if x0 > x1 || y0 > y1 {
            return;
        }
        let d = self.drawn;
        self.drawn = [d[0].min(x0), d[1].min(y0), d[2].max(x1), d[3].max(y1)];
        let [z0, dzdx, dzdy] = t.depth;
        if t.small_coverage != 0 {
            // Coverage known from setup: only the depth test is left.
            for k in 0..4 {
                let (sx, sy) = (t.bounds[0] + (k & 1), t.bounds[1] + (k >> 1));
                if t.small_coverage >> k & 1 != 0 && (x0..=x1).contains(&sx) && (y0..=y1).contains(&sy) {
                    let z = (z0 + dzdy * offset(sy, t.y[0])) + dzdx * offset(sx, t.x[0]);
                    let slot = ((sy - ry) * stride + (sx - rx)) as usize;
                    if self.keep_nearer(slot, z, index) {
                        payload.keep_sample(slot, sx, sy);
                    }
                }
            }
            return;
        }
        let [step_x, step_y] = t.steps();
        let mut row = t.with_fill_rule(t.edges_at(x0, y0));
        let (dzdx_lanes, index_lanes) = (I::F8::splat(dzdx), I::I8::splat(index as i32));
        // Inside where all three biased edge values are >= 0.
        if x1 - x0 < NARROW_WIDTH {
            // A box of a few columns (most triangles of a dense mesh): each
            // sample tested directly, cheaper than a vector per row.
            for sy in y0..=y1 {
                let row_base = ((sy - ry) * stride - rx) as isize;
                let z_row = z0 + dzdy * offset(sy, t.y[0]);
                let mut e = row;
                for sx in x0..=x1 {
                    if (e[0] | e[1] | e[2]) >= 0 {
                        let z = z_row + dzdx * offset(sx, t.x[0]);
                        let slot = (row_base + sx as isize) as usize;
                        if self.keep_nearer(slot, z, index) {
                            payload.keep_sample(slot, sx, sy);
                        }
                    }
                    e = [e[0] + step_x[0], e[1] + step_x[1], e[2] + step_x[2]];
                }
                row = [row[0] + step_y[0], row[1] + step_y[1], row[2] + step_y[2]];
            }
            return;
        }
        // The box test computes the edge values in i32 lanes: exact while
        // every value it forms (up to eight steps past the box's right edge)
        // stays below 2^31.
        let (w, h) = ((x1 - x0) as i64 + LANES as i64, (y1 - y0) as i64);
        let fits = (0..3).all(|k| row[k].abs() + step_x[k].abs() * w + step_y[k].abs() * h < 1 << 31);
        if x1 - x0 < BOX_WIDTH && fits {
            // The edge values of a row's first eight samples, stepped eight
            // samples right and one row down by integer adds (exact under
            // `fits`; the steps past the last vector wrap unused).
            let mut row_lanes: [I::I8; 3] = three(
                #[inline(always)]
                |k| I::I8::splat(row[k] as i32) + I::lane_index() * I::I8::splat(step_x[k] as i32),
            );
            let right = three(
                #[inline(always)]
                |k| I::I8::splat((step_x[k] * LANES as i64) as i32),
            );
            let down = three(
                #[inline(always)]
                |k| I::I8::splat(step_y[k] as i32),
            );
            // The last vector of a row: its lanes past the box are outside.
            let last_x = x0 + (x1 - x0) / LANES * LANES;
            let last_in_box = I::I8::splat(x1 - last_x).cmp_gt(I::lane_index() - I::I8::splat(1));
            // A triangle is convex: the sample centres it covers in a row
            // are one run, so past the run's end nothing more is covered.
            // (Not so for rows: a sliver can pass between the centres of one
            // row and cover some of the rows on either side.)
            for sy in y0..=y1 {
                let row_base = ((sy - ry) * stride - rx) as isize;
                let z_row = I::F8::splat(z0 + dzdy * offset(sy, t.y[0]));
                let mut e = row_lanes;
                let mut begun = false;
                for sx in (x0..=x1).step_by(LANES as usize) {
                    let mut covered = (e[0] | e[1] | e[2]).cmp_gt(I::I8::splat(-1));
                    if sx == last_x {
                        covered &= last_in_box;
                    }
                    let inside: I::F8 = bytemuck::cast(covered);
                    if I::F8::any(inside) {
                        let z = z_row + dzdx_lanes * offset_lanes::<I>(sx, t.x[0]);
                        let slot = (row_base + sx as isize) as usize;
                        let kept = self.keep_nearer_lanes::<I>(slot, z, inside, index_lanes);
                        payload.keep_lanes(slot, sx, sy, kept);
                        begun = true;
                    } else if begun {
                        break;
                    }
                    e = [e[0] + right[0], e[1] + right[1], e[2] + right[2]];
                }
                row_lanes = [row_lanes[0] + down[0], row_lanes[1] + down[1], row_lanes[2] + down[2]];
            }
            return;
        }
        for sy in y0..=y1 {
            // The samples of this row inside all three edges form one span:
            // solve each edge's inequality for x instead of testing every
            // sample of the bounding box.
            let (mut first, mut last) = (x0 as i64, x1 as i64);
            for k in 0..3 {
                // Inside when row[k] + step_x[k] * (x - x0) >= 0.
                let value = row[k];
                let step = step_x[k];
                if step > 0 {
                    first =
                        first.max(x0 as i64 + (-value).div_euclid(step) + i64::from((-value).rem_euclid(step) != 0));
                } else if step < 0 {
                    last = last.min(x0 as i64 + value.div_euclid(-step));
                } else if value < 0 {
                    last = first - 1;
                }
            }
            let row_base = ((sy - ry) * stride - rx) as isize;
            let z_row = I::F8::splat(z0 + dzdy * offset(sy, t.y[0]));
            // Eight samples at a time, the depth as `offset` and the narrow
            // path compute it; lanes past the span keep what they hold.
            let (first, last) = (first as i32, last as i32);
            for sx in (first..=last).step_by(LANES as usize) {
                let slot = (row_base + sx as isize) as usize;
                let z = z_row + dzdx_lanes * offset_lanes::<I>(sx, t.x[0]);
                let in_span: I::F8 = bytemuck::cast(I::I8::splat(last - sx).cmp_gt(I::lane_index() - I::I8::splat(1)));
                let kept = self.keep_nearer_lanes::<I>(slot, z, in_span, index_lanes);
                payload.keep_lanes(slot, sx, sy, kept);
            }
            row[0] += step_y[0];
            row[1] += step_y[1];
            row[2] += step_y[2];
        }
    }
}
