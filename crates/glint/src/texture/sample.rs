//! The sampler, written once over [`Lanes`] for the scalar path (`f32`) and
//! eight samples at a time (`f32x8`): the same operations in the same order,
//! so the same bits; only the texel gather runs lane by lane.
//!
//! OpenGL 4.6 section 8.14, with `(s, t)` the texture coordinates and their
//! screen-space derivatives given exactly (in glint they are planes):
//!
//! - texel coordinates `u = s w`, `v = t h` at the level's size; nearest
//!   reads texel `(floor u, floor v)`; bilinear the four around
//!   `(u - 1/2, v - 1/2)`, weighted by the fractions;
//! - wrap modes act on integer texel indices (repeat: modulo the size;
//!   clamp-to-edge: into `[0, size - 1]`; mirrored-repeat: OpenGL's
//!   `(size - 1) - mirror((i mod 2 size) - size)`);
//! - `lambda = log2 rho`, `rho = max(|(ds/dx, dt/dx)|, |(ds/dy, dt/dy)|)` in
//!   texels of level 0 (the exact lengths, not the per-component maximum
//!   OpenGL also allows); trilinear reads levels `floor(lambda)` and the next
//!   (clamped to the last), blended by `frac(lambda)`; `lambda <= 0` is
//!   magnification (bilinear in level 0);
//! - anisotropic (an option, with trilinear): EXT_texture_filter_anisotropic's
//!   footprint. With `P_max`, `P_min` the longer and shorter derivative
//!   vector in texels, `N = min(ceil(P_max / P_min), max_anisotropy)`
//!   trilinear samples at `lambda = log2(P_max / N)`, spaced evenly along
//!   the longer vector at offsets `i / (N + 1) - 1/2` (i = 1..N) of it, and
//!   averaged.
//!
//! Texel coordinates are clamped to `+-2^22` before `floor` (f32 has no
//! fraction left beyond it), so every input, NaN included, reads some texel.

use crate::wide::isa::{four, F8Ops};
use crate::wide::{log2, Lanes};

use super::{Level, Sampler, Texture, TextureMap, Wrap};

/// Lane types the sampler runs on: [`Lanes`] whose lanes can be read out
/// for the gather (at most eight).
pub trait Gather: Lanes {
    /// The lanes (the first [`Lanes::LANES`] meaningful).
    fn to_lanes(self) -> [f32; 8];
}

impl Gather for f32 {
    #[inline(always)]
    fn to_lanes(self) -> [f32; 8] {
        [self, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    }
}

impl<T: F8Ops> Gather for T {
    #[inline(always)]
    fn to_lanes(self) -> [f32; 8] {
        F8Ops::to_array(self)
    }
}

/// The screen-space derivatives of the texture coordinates, per sample
/// (`d s / d x` and so on, x and y in samples).
#[derive(Debug, Clone, Copy)]
pub struct Derivatives<T> {
    /// `ds/dx`.
    pub s_dx: T,
    /// `dt/dx`.
    pub t_dx: T,
    /// `ds/dy`.
    pub s_dy: T,
    /// `dt/dy`.
    pub t_dy: T,
}

/// Texel coordinates beyond this are clamped to it.
const COORD_LIMIT: f32 = 4_194_304.0;
/// Adding and subtracting 1.5 * 2^23 rounds to the nearest integer.
const ROUNDER: f32 = 12_582_912.0;

/// `x` clamped to `+-2^22` (NaN to `-2^22`).
#[inline(always)]
fn clamp_coord<T: Lanes>(x: T) -> T {
    x.max(T::splat(-COORD_LIMIT)).min(T::splat(COORD_LIMIT))
}

/// `floor x` for `|x| <= 2^22`, in pure f32 arithmetic.
#[inline(always)]
fn floor<T: Lanes>(x: T) -> T {
    let r = (x + T::splat(ROUNDER)) - T::splat(ROUNDER);
    T::select(r.gt(x), r - T::splat(1.0), r)
}

/// Texel index `i` wrapped into `0..size`.
#[inline(always)]
pub fn wrap(i: i64, size: u32, mode: Wrap) -> u32 {
    let n = size as i64;
    let w = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m >= n {
                2 * n - 1 - m
            } else {
                m
            }
        }
    };
    w as u32
}

/// Sample `map` at `(s, t)` after its coordinate transform: linear RGBA.
#[inline(always)]
pub fn sample_map<T: Gather>(map: &TextureMap, s: T, t: T, d: &Derivatives<T>) -> [T; 4] {
    let m = &map.transform;
    if *m == super::UvTransform::default() {
        return sample(&map.texture, &map.sampler, s, t, d);
    }
    let (a, b) = (m.linear.x_axis, m.linear.y_axis);
    if m.is_axis_aligned() {
        // Each axis scaled by itself: one rounding per coordinate.
        let (ks, kt) = (T::splat(a.x), T::splat(b.y));
        let s = s.mul_add(ks, T::splat(m.offset.x));
        let t = t.mul_add(kt, T::splat(m.offset.y));
        let d = Derivatives { s_dx: d.s_dx * ks, t_dx: d.t_dx * kt, s_dy: d.s_dy * ks, t_dy: d.t_dy * kt };
        return sample(&map.texture, &map.sampler, s, t, &d);
    }
    // The general affine map; the derivatives go through its linear part.
    let (a00, a10, a01, a11) = (T::splat(a.x), T::splat(a.y), T::splat(b.x), T::splat(b.y));
    let row = |x: T, y: T, k0: T, k1: T, c: T| x.mul_add(k0, y.mul_add(k1, c));
    let zero = T::splat(0.0);
    let (s2, t2) = (row(s, t, a00, a01, T::splat(m.offset.x)), row(s, t, a10, a11, T::splat(m.offset.y)));
    let d = Derivatives {
        s_dx: row(d.s_dx, d.t_dx, a00, a01, zero),
        t_dx: row(d.s_dx, d.t_dx, a10, a11, zero),
        s_dy: row(d.s_dy, d.t_dy, a00, a01, zero),
        t_dy: row(d.s_dy, d.t_dy, a10, a11, zero),
    };
    sample(&map.texture, &map.sampler, s2, t2, &d)
}

/// Sample `texture` at `(s, t)` with `sampler`: linear RGBA per lane.
#[inline(always)]
pub fn sample<T: Gather>(texture: &Texture, sampler: &Sampler, s: T, t: T, d: &Derivatives<T>) -> [T; 4] {
    let wraps = (sampler.wrap_s, sampler.wrap_t);
    match sampler.filter {
        super::Filter::Nearest => nearest(&texture.levels[0], s, t, wraps),
        super::Filter::Bilinear => bilinear(texture, [0; 8], s, t, wraps),
        super::Filter::Trilinear if sampler.anisotropy <= 1 => {
            let (la2, lb2) = footprint(texture, d);
            trilinear(texture, lambda(la2.max(lb2)), s, t, wraps)
        }
        super::Filter::Trilinear => anisotropic(texture, sampler.anisotropy, s, t, d, wraps),
    }
}

/// The squared lengths of the two derivative vectors in texels of level 0.
#[inline(always)]
fn footprint<T: Lanes>(texture: &Texture, d: &Derivatives<T>) -> (T, T) {
    let (w, h) = texture.size();
    let (w, h) = (T::splat(w as f32), T::splat(h as f32));
    let (ax, ay, bx, by) = (d.s_dx * w, d.t_dx * h, d.s_dy * w, d.t_dy * h);
    (ax.mul_add(ax, ay * ay), bx.mul_add(bx, by * by))
}

/// OpenGL's level of detail, `log2 rho = log2(rho^2) / 2` (zero
/// derivatives give a large negative value: magnification).
#[inline(always)]
pub fn lambda<T: Lanes>(rho2: T) -> T {
    T::splat(0.5) * log2(rho2.max(T::splat(f32::MIN_POSITIVE)))
}

/// `GL_NEAREST` in `level`.
#[inline(always)]
fn nearest<T: Gather>(level: &Level, s: T, t: T, (ws, wt): (Wrap, Wrap)) -> [T; 4] {
    let u = floor(clamp_coord(s * T::splat(level.width as f32))).to_lanes();
    let v = floor(clamp_coord(t * T::splat(level.height as f32))).to_lanes();
    let mut q = [[0f32; 8]; 4];
    for lane in 0..T::LANES {
        let texel = level.texel(wrap(u[lane] as i64, level.width, ws), wrap(v[lane] as i64, level.height, wt));
        for c in 0..4 {
            q[c][lane] = texel[c];
        }
    }
    std::array::from_fn(|c| T::from_lanes(|lane| q[c][lane]))
}

/// `GL_LINEAR` in level `levels[lane]` of each lane.
#[inline(always)]
fn bilinear<T: Gather>(texture: &Texture, levels: [usize; 8], s: T, t: T, (ws, wt): (Wrap, Wrap)) -> [T; 4] {
    let w = T::from_lanes(|lane| texture.levels[levels[lane]].width as f32);
    let h = T::from_lanes(|lane| texture.levels[levels[lane]].height as f32);
    let u = clamp_coord(s * w - T::splat(0.5));
    let v = clamp_coord(t * h - T::splat(0.5));
    let (fu, fv) = (floor(u), floor(v));
    let (a, b) = (u - fu, v - fv);
    let (iu, iv) = (fu.to_lanes(), fv.to_lanes());
    // q[corner][channel][lane], corners (i0, j0), (i1, j0), (i0, j1), (i1, j1).
    let mut q = [[[0f32; 8]; 4]; 4];
    for lane in 0..T::LANES {
        let level = &texture.levels[levels[lane]];
        let (i0, j0) = (iu[lane] as i64, iv[lane] as i64);
        let (x0, x1) = (wrap(i0, level.width, ws), wrap(i0 + 1, level.width, ws));
        let (y0, y1) = (wrap(j0, level.height, wt), wrap(j0 + 1, level.height, wt));
        for (k, (x, y)) in [(x0, y0), (x1, y0), (x0, y1), (x1, y1)].into_iter().enumerate() {
            let texel = level.texel(x, y);
            for c in 0..4 {
                q[k][c][lane] = texel[c];
            }
        }
    }
    four(
        #[inline(always)]
        |c| {
            let g = |k: usize| T::from_lanes(|lane| q[k][c][lane]);
            let (c00, c10, c01, c11) = (g(0), g(1), g(2), g(3));
            let row0 = a.mul_add(c10 - c00, c00);
            let row1 = a.mul_add(c11 - c01, c01);
            b.mul_add(row1 - row0, row0)
        },
    )
}

/// `GL_LINEAR_MIPMAP_LINEAR` at level of detail `lambda`.
#[inline(always)]
fn trilinear<T: Gather>(texture: &Texture, lambda: T, s: T, t: T, wraps: (Wrap, Wrap)) -> [T; 4] {
    let last = texture.levels.len() - 1;
    let lam = lambda.max(T::splat(0.0)).min(T::splat(last as f32));
    let d1 = floor(lam);
    let f = lam - d1;
    let d1 = d1.to_lanes();
    let first: [usize; 8] = std::array::from_fn(|lane| (d1[lane] as usize).min(last));
    let c1 = bilinear(texture, first, s, t, wraps);
    // Where every fraction is 0 the blend is c1 exactly: skip the second level.
    if !T::any(f.gt(T::splat(0.0))) {
        return c1;
    }
    let second: [usize; 8] = std::array::from_fn(|lane| (first[lane] + 1).min(last));
    let c2 = bilinear(texture, second, s, t, wraps);
    four(
        #[inline(always)]
        |c| f.mul_add(c2[c] - c1[c], c1[c]),
    )
}

/// Anisotropic trilinear (see the module documentation).
#[inline(always)]
fn anisotropic<T: Gather>(
    texture: &Texture,
    max_anisotropy: u32,
    s: T,
    t: T,
    d: &Derivatives<T>,
    wraps: (Wrap, Wrap),
) -> [T; 4] {
    let (la2, lb2) = footprint(texture, d);
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let (pmax2, pmin2) = (la2.max(lb2), la2.min(lb2));
    let ratio = (pmax2 / pmin2.max(T::splat(f32::MIN_POSITIVE))).sqrt();
    let capped = ratio.min(T::splat(max_anisotropy as f32));
    let n = (-floor(-capped)).max(one);
    let lod = lambda(pmax2 / (n * n));
    let x_major = la2.ge(lb2);
    let (ds, dt) = (T::select(x_major, d.s_dx, d.s_dy), T::select(x_major, d.t_dx, d.t_dy));
    let count = n.to_lanes()[..T::LANES].iter().fold(1f32, |a, &b| a.max(b)) as usize;
    let mut acc = [zero; 4];
    for k in 0..count {
        let index = T::splat((k + 1) as f32);
        let offset = index / (n + one) - T::splat(0.5);
        let c = trilinear(texture, lod, offset.mul_add(ds, s), offset.mul_add(dt, t), wraps);
        let inside = n.ge(index);
        for ch in 0..4 {
            acc[ch] = acc[ch] + T::keep(inside, c[ch]);
        }
    }
    four(
        #[inline(always)]
        |c| acc[c] / n,
    )
}
