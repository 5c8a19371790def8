//! The one home for SIMD.
//!
//! Design rule: shading math is written once, generically over [`Lanes`],
//! and instantiated for `f32` (the scalar path), each instruction set's
//! eight lanes ([`isa::Isa::F8`]: [`f32x8`] of the `wide` crate on the
//! baseline, [`isa::avx2::F8`] on AVX2) and [`F32x16`] (two blocks of eight
//! lit together, for two independent dependency chains in flight). Which
//! instruction set runs is chosen at run time, once per frame ([`isa`]
//! says how, and how to add an operation). Only operations that IEEE 754
//! rounds identically lane by lane are used — add, subtract, multiply,
//! divide, square root, fused multiply-add, compares and selects, bit casts
//! — so the scalar and the SIMD paths give bit-identical results on every
//! machine and instruction set (SSE2, AVX2, NEON or plain scalar). A fused
//! multiply-add is written only as [`Lanes::mul_add`], which is fused on
//! every path: the FMA instruction on the AVX2 path, else (the baseline
//! path, and `f32` on x86-64 builds without FMA) an exact emulation in
//! SSE2 f64 arithmetic ([`fma`]; `f32::mul_add` lane by lane off x86-64),
//! never a multiply and an add that would round twice, nor a call to the C
//! library's `fmaf` per lane.
//!
//! The free functions below ([`deinterleave3`], [`widen`], [`narrow`],
//! [`floor_to_i32`], [`stream::store_lanes`]) are the baseline's; the
//! pipeline calls them through [`isa::Isa`].
//!
//! [`pow`] replaces `powf` (a libm call per lane) by `exp2(n log2 x)` with
//! series whose truncation error is below 1e-8; the result is within 1e-5
//! relative of the exact power over the shading range (x in (0, 1], n in
//! [0, 128]; the f32 rounding of `n log2 x` dominates), 1/400 of an 8-bit
//! step at most (see the tests).

pub mod fma;
pub mod isa;

use std::ops::{Add, BitOr, Div, Mul, Neg, Sub};

use glam::Vec3;
pub use wide::f32x8;
pub use wide::{f64x4, i32x8};
use wide::{CmpEq, CmpGe, CmpGt};

/// A number of `f32` lanes processed together.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A per-lane boolean.
    type Mask: Copy;
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// `self > o` per lane.
    fn gt(self, o: Self) -> Self::Mask;
    /// `self >= o` per lane.
    fn ge(self, o: Self) -> Self::Mask;
    /// Per lane: `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Both masks.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether any lane of the mask is set.
    fn any(m: Self::Mask) -> bool;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// `x = m 2^e` with `m` in [1, 2), for positive normal `x`: `(e, m)`.
    fn split_exponent(self) -> (Self, Self);
    /// `2^i` for integral `i` in [-127, 127]; `2^-127` flushes to 0.
    fn exp2_integral(self) -> Self;
    /// `self * m + a`, rounded once.
    fn mul_add(self, m: Self, a: Self) -> Self;
    /// How many lanes.
    const LANES: usize;
    /// Lane `i` is `f(i)`.
    fn from_lanes(f: impl Fn(usize) -> f32) -> Self;
    /// Lane `i` set where bit `i` of `bits` is.
    fn mask_from_bits(bits: u32) -> Self::Mask;
    /// Bit `i` set where lane `i` of `m` is: [`Lanes::mask_from_bits`]
    /// inverted.
    fn mask_bits(m: Self::Mask) -> u32;
    /// The value of lane `i < LANES` (for work done lane by lane, such as
    /// a shadow ray's traversal).
    fn lane(self, i: usize) -> f32;

    /// `self` where `self > o`, else `o`.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select(self.gt(o), self, o)
    }

    /// `self` where `self < o`, else `o`.
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self::select(o.gt(self), self, o)
    }

    /// `a` where `m`, else +0 (a select against zero, which a bitwise and
    /// does in one instruction).
    #[inline(always)]
    fn keep(m: Self::Mask, a: Self) -> Self {
        Self::select(m, a, Self::splat(0.0))
    }
}

impl Lanes for f32 {
    type Mask = bool;
    const LANES: usize = 1;
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f32) -> Self {
        f(0)
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> bool {
        bits & 1 != 0
    }
    #[inline(always)]
    fn mask_bits(m: bool) -> u32 {
        u32::from(m)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f32 {
        self
    }
    #[inline(always)]
    fn mul_add(self, m: Self, a: Self) -> Self {
        #[cfg(all(target_arch = "x86_64", not(target_feature = "fma")))]
        {
            fma::mul_add_f32(self, m, a)
        }
        #[cfg(not(all(target_arch = "x86_64", not(target_feature = "fma"))))]
        {
            f32::mul_add(self, m, a)
        }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        let bits = self.to_bits() as i32;
        let e = ((bits >> 23) - 127) as f32;
        let m = f32::from_bits(((bits & 0x007f_ffff) | 0x3f80_0000) as u32);
        (e, m)
    }
    #[inline(always)]
    fn exp2_integral(self) -> Self {
        // As the lanes' truncating conversion and integer add do: out of
        // i32's range (or NaN) the value is i32::MIN, and the add wraps.
        let t = if (-2147483648.0..2147483648.0).contains(&self) { self as i32 } else { i32::MIN };
        f32::from_bits((t.wrapping_add(127) << 23) as u32)
    }
}

impl Lanes for f32x8 {
    type Mask = f32x8;
    const LANES: usize = 8;
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f32) -> Self {
        f32x8::from(std::array::from_fn::<f32, 8, _>(f))
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> f32x8 {
        mask_from_bits(bits)
    }
    #[inline(always)]
    fn mask_bits(m: f32x8) -> u32 {
        m.move_mask() as u32
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        self.to_array()[i]
    }
    #[inline(always)]
    fn mul_add(self, m: Self, a: Self) -> Self {
        #[cfg(all(target_feature = "avx", target_feature = "fma"))]
        {
            f32x8::mul_add(self, m, a)
        }
        // `wide` would multiply and add here, rounding twice; `f32::mul_add`
        // would call the C library's `fmaf` lane by lane.
        #[cfg(all(target_arch = "x86_64", not(all(target_feature = "avx", target_feature = "fma"))))]
        {
            use std::arch::x86_64::__m128;
            let [x, y, z] = [self, m, a].map(bytemuck::cast::<f32x8, [__m128; 2]>);
            bytemuck::cast([fma::mul_add_x4(x[0], y[0], z[0]), fma::mul_add_x4(x[1], y[1], z[1])])
        }
        #[cfg(not(any(target_arch = "x86_64", all(target_feature = "avx", target_feature = "fma"))))]
        {
            let (x, y, z) = (self.to_array(), m.to_array(), a.to_array());
            f32x8::from(std::array::from_fn::<f32, 8, _>(|i| x[i].mul_add(y[i], z[i])))
        }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        f32x8::splat(v)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> f32x8 {
        self.cmp_gt(o)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> f32x8 {
        self.cmp_ge(o)
    }
    #[inline(always)]
    fn select(m: f32x8, a: Self, b: Self) -> Self {
        m.blend(a, b)
    }
    #[inline(always)]
    fn and(a: f32x8, b: f32x8) -> f32x8 {
        a & b
    }
    #[inline(always)]
    fn any(m: f32x8) -> bool {
        m.any()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32x8::sqrt(self)
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        let bits: i32x8 = bytemuck::cast(self);
        let shifted: i32x8 = bits >> 23;
        let e = (shifted - i32x8::splat(127)).round_float();
        let m: f32x8 = bytemuck::cast((bits & i32x8::splat(0x007f_ffff)) | i32x8::splat(0x3f80_0000));
        (e, m)
    }
    // x86's MAXPS and MINPS (SSE and AVX) are exactly the selects above,
    // `a > b ? a : b` and `a < b ? a : b` (NaN or equal: the second
    // operand), in one instruction instead of a compare and a blend.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.fast_max(o)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.fast_min(o)
    }
    #[inline(always)]
    fn keep(m: f32x8, a: Self) -> Self {
        m & a
    }
    #[inline(always)]
    fn exp2_integral(self) -> Self {
        // The value is integral, so truncation is exact. CVTTPS2DQ, as the
        // AVX2 lanes use it: out of i32's range (or NaN) it gives i32::MIN,
        // where `wide`'s `trunc_int` saturates as Rust's `as` does.
        #[cfg(target_arch = "x86_64")]
        let truncated: i32x8 = {
            use std::arch::x86_64::{__m128, __m128i, _mm_cvttps_epi32};
            let halves: [__m128; 2] = bytemuck::cast(self);
            // SAFETY: SSE2 is part of every x86-64 target.
            let ints: [__m128i; 2] = unsafe { [_mm_cvttps_epi32(halves[0]), _mm_cvttps_epi32(halves[1])] };
            bytemuck::cast(ints)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let truncated = i32x8::from(self.to_array().map(|v| {
            if (-2147483648.0..2147483648.0).contains(&v) {
                v as i32
            } else {
                i32::MIN
            }
        }));
        let biased: i32x8 = truncated + i32x8::splat(127);
        bytemuck::cast(biased << 23)
    }
}

/// Sixteen lanes as two eight-lane halves (`H`, an ISA's [`isa::F8Ops`]
/// type): the lighting of two neighbouring
/// blocks in one pass. Every operation is its halves' operations, so the
/// results are the eight-lane (and the scalar) path's, bit for bit; the gain
/// is two independent dependency chains in flight where one block's
/// lighting (long chains of multiply-adds through `pow`) leaves the FMA
/// units waiting on latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F32x16<H = f32x8> {
    /// Lanes 0 to 7.
    pub lo: H,
    /// Lanes 8 to 15.
    pub hi: H,
}

impl<H> F32x16<H> {
    /// The two halves as one.
    #[inline(always)]
    pub fn from_halves(lo: H, hi: H) -> Self {
        F32x16 { lo, hi }
    }
}

macro_rules! f32x16_binary {
    ($($trait:ident $method:ident),*) => {$(
        impl<H: Lanes> $trait for F32x16<H> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                F32x16 { lo: self.lo.$method(o.lo), hi: self.hi.$method(o.hi) }
            }
        }
    )*};
}
f32x16_binary!(Add add, Sub sub, Mul mul, Div div);

impl<H: Lanes> Neg for F32x16<H> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F32x16 { lo: -self.lo, hi: -self.hi }
    }
}

impl<H: Lanes<Mask = H> + BitOr<Output = H>> Lanes for F32x16<H> {
    // Every method names the eight-lane `Lanes` method it forwards to:
    // `wide`'s inherent methods of the same names (`mul_add`, `max`, `min`)
    // round or treat NaN differently, and would win method lookup.
    type Mask = F32x16<H>;
    const LANES: usize = 2 * H::LANES;
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f32) -> Self {
        F32x16::from_halves(H::from_lanes(&f), H::from_lanes(|i| f(i + H::LANES)))
    }
    #[inline(always)]
    fn mask_from_bits(bits: u32) -> Self {
        F32x16::from_halves(H::mask_from_bits(bits & 0xff), H::mask_from_bits(bits >> 8))
    }
    #[inline(always)]
    fn mask_bits(m: Self) -> u32 {
        H::mask_bits(m.lo) | H::mask_bits(m.hi) << H::LANES
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        if i < H::LANES {
            self.lo.lane(i)
        } else {
            self.hi.lane(i - H::LANES)
        }
    }
    #[inline(always)]
    fn mul_add(self, m: Self, a: Self) -> Self {
        F32x16 { lo: Lanes::mul_add(self.lo, m.lo, a.lo), hi: Lanes::mul_add(self.hi, m.hi, a.hi) }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        F32x16 { lo: H::splat(v), hi: H::splat(v) }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self {
        F32x16 { lo: Lanes::gt(self.lo, o.lo), hi: Lanes::gt(self.hi, o.hi) }
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self {
        F32x16 { lo: Lanes::ge(self.lo, o.lo), hi: Lanes::ge(self.hi, o.hi) }
    }
    #[inline(always)]
    fn select(m: Self, a: Self, b: Self) -> Self {
        F32x16 { lo: H::select(m.lo, a.lo, b.lo), hi: H::select(m.hi, a.hi, b.hi) }
    }
    #[inline(always)]
    fn and(a: Self, b: Self) -> Self {
        F32x16 { lo: H::and(a.lo, b.lo), hi: H::and(a.hi, b.hi) }
    }
    #[inline(always)]
    fn any(m: Self) -> bool {
        H::any(m.lo | m.hi)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32x16 { lo: Lanes::sqrt(self.lo), hi: Lanes::sqrt(self.hi) }
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        let ((e0, m0), (e1, m1)) = (Lanes::split_exponent(self.lo), Lanes::split_exponent(self.hi));
        (F32x16 { lo: e0, hi: e1 }, F32x16 { lo: m0, hi: m1 })
    }
    #[inline(always)]
    fn exp2_integral(self) -> Self {
        F32x16 { lo: Lanes::exp2_integral(self.lo), hi: Lanes::exp2_integral(self.hi) }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        F32x16 { lo: Lanes::max(self.lo, o.lo), hi: Lanes::max(self.hi, o.hi) }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        F32x16 { lo: Lanes::min(self.lo, o.lo), hi: Lanes::min(self.hi, o.hi) }
    }
    #[inline(always)]
    fn keep(m: Self, a: Self) -> Self {
        F32x16 { lo: H::keep(m.lo, a.lo), hi: H::keep(m.hi, a.hi) }
    }
}

/// `[0, 1, ..., 7]`: lane `i` of a run of eight samples is `i` samples
/// right of the first.
#[inline(always)]
pub fn lane_index() -> i32x8 {
    i32x8::from([0, 1, 2, 3, 4, 5, 6, 7])
}

/// Lane `i` set where bit `i` of `bits` is.
#[inline(always)]
pub fn mask_from_bits(bits: u32) -> f32x8 {
    let lane_bits = i32x8::from([1, 2, 4, 8, 16, 32, 64, 128]);
    bytemuck::cast((i32x8::splat(bits as i32) & lane_bits).cmp_eq(lane_bits))
}

/// Eight points stored one after another (`[x0, y0, z0, x1, ...]`, as a
/// slice of eight `Vec3` is) as three lanes of coordinates `[x, y, z]`.
#[inline(always)]
pub fn deinterleave3(points: &[f32; 24]) -> [f32x8; 3] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        use std::arch::x86_64::{
            __m256, _mm256_blend_ps, _mm256_loadu_ps, _mm256_permutevar8x32_ps, _mm256_setr_epi32,
        };
        // SAFETY: AVX2 is enabled at compile time; the three loads read
        // the 24 floats of `points`.
        unsafe {
            let p = points.as_ptr();
            let (a, b, c) = (_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8)), _mm256_loadu_ps(p.add(16)));
            // Coordinate k of point i is float 3 i + k: lane i of the
            // blend below takes it from the load holding it, then a
            // permutation puts the lanes in point order.
            let x = _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(a, b), c);
            let y = _mm256_blend_ps::<0b0100_1001>(_mm256_blend_ps::<0b0010_0100>(a, b), c);
            let z = _mm256_blend_ps::<0b1001_0010>(_mm256_blend_ps::<0b0100_1001>(a, b), c);
            let x = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
            let y = _mm256_permutevar8x32_ps(y, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
            let z = _mm256_permutevar8x32_ps(z, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
            [x, y, z].map(bytemuck::cast::<__m256, f32x8>)
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        [0, 1, 2].map(|k| f32x8::from(std::array::from_fn::<f32, 8, _>(|i| points[3 * i + k])))
    }
}

/// The eight lanes of `v` as f64, lanes 0 to 3 and 4 to 7 (exact).
#[inline(always)]
pub fn widen(v: f32x8) -> [f64x4; 2] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        use std::arch::x86_64::{__m256, _mm256_castps256_ps128, _mm256_cvtps_pd, _mm256_extractf128_ps};
        let v: __m256 = bytemuck::cast(v);
        // SAFETY: AVX is enabled at compile time.
        unsafe {
            [
                bytemuck::cast(_mm256_cvtps_pd(_mm256_castps256_ps128(v))),
                bytemuck::cast(_mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v))),
            ]
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        let v = v.to_array();
        [0, 1].map(|h| f64x4::from(std::array::from_fn::<f64, 4, _>(|i| v[4 * h + i] as f64)))
    }
}

/// Two halves of f64 lanes rounded to f32 (to nearest, as `as f32` does):
/// lanes 0 to 3 from `lo`, 4 to 7 from `hi`.
#[inline(always)]
pub fn narrow(lo: f64x4, hi: f64x4) -> f32x8 {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        use std::arch::x86_64::{_mm256_castps128_ps256, _mm256_cvtpd_ps, _mm256_insertf128_ps};
        // SAFETY: AVX is enabled at compile time.
        unsafe {
            let lo = _mm256_cvtpd_ps(bytemuck::cast(lo));
            let hi = _mm256_cvtpd_ps(bytemuck::cast(hi));
            bytemuck::cast(_mm256_insertf128_ps::<1>(_mm256_castps128_ps256(lo), hi))
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        let (lo, hi) = (lo.to_array(), hi.to_array());
        f32x8::from(std::array::from_fn::<f32, 8, _>(|i| if i < 4 { lo[i] as f32 } else { hi[i - 4] as f32 }))
    }
}

/// `floor(v)` as i32 for two halves of f64 lanes (lanes 0 to 3 from `lo`):
/// what `v.floor() as i32` gives wherever the floor fits in i32. Outside
/// that range the lane is unspecified (callers never read such lanes).
#[inline(always)]
pub fn floor_to_i32(lo: f64x4, hi: f64x4) -> i32x8 {
    let (lo, hi) = (lo.floor(), hi.floor());
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        use std::arch::x86_64::{_mm256_castsi128_si256, _mm256_cvttpd_epi32, _mm256_insertf128_si256};
        // SAFETY: AVX is enabled at compile time. The floor is integral, so
        // truncation converts it exactly.
        unsafe {
            let lo = _mm256_cvttpd_epi32(bytemuck::cast(lo));
            let hi = _mm256_cvttpd_epi32(bytemuck::cast(hi));
            bytemuck::cast(_mm256_insertf128_si256::<1>(_mm256_castsi128_si256(lo), hi))
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        let (lo, hi) = (lo.to_array(), hi.to_array());
        i32x8::from(std::array::from_fn::<i32, 8, _>(|i| if i < 4 { lo[i] as i32 } else { hi[i - 4] as i32 }))
    }
}

/// A 3-vector of lanes (structure of arrays).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<T> {
    /// x of every lane.
    pub x: T,
    /// y of every lane.
    pub y: T,
    /// z of every lane.
    pub z: T,
}

impl<T: Lanes> V3<T> {
    /// The same vector in every lane.
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        V3 { x: T::splat(v.x), y: T::splat(v.y), z: T::splat(v.z) }
    }
    /// Lane-wise dot product, summed x, y, z in that order (two fused
    /// multiply-adds).
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }
    /// `self * m + a` component by component, each rounded once.
    #[inline(always)]
    pub fn mul_add(self, m: T, a: Self) -> Self {
        V3 { x: self.x.mul_add(m, a.x), y: self.y.mul_add(m, a.y), z: self.z.mul_add(m, a.z) }
    }
    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// Lane-wise cross product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        V3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
    /// Unit vector, or zero where the length is zero.
    #[inline(always)]
    pub fn normalize_or_zero(self) -> Self {
        self.normalize_with_length().0
    }

    /// Per lane: `a` where `m`, else `b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        V3 { x: T::select(m, a.x, b.x), y: T::select(m, a.y, b.y), z: T::select(m, a.z, b.z) }
    }

    /// [`V3::normalize_or_zero`] and the length, from one square root.
    #[inline(always)]
    pub fn normalize_with_length(self) -> (Self, T) {
        let len = self.dot(self).sqrt();
        let positive = len.gt(T::splat(0.0));
        let inv = T::keep(positive, T::splat(1.0) / T::select(positive, len, T::splat(1.0)));
        (self.scale(inv), len)
    }
}

impl<T: Lanes> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<T: Lanes> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

/// Component-wise product.
impl<T: Lanes> Mul for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V3 { x: self.x * o.x, y: self.y * o.y, z: self.z * o.z }
    }
}

impl<H: Copy> V3<F32x16<H>> {
    /// Two eight-lane vectors side by side (`lo` in lanes 0 to 7).
    #[inline(always)]
    pub fn from_halves(lo: V3<H>, hi: V3<H>) -> Self {
        V3 {
            x: F32x16::from_halves(lo.x, hi.x),
            y: F32x16::from_halves(lo.y, hi.y),
            z: F32x16::from_halves(lo.z, hi.z),
        }
    }

    /// Lanes 0 to 7 and 8 to 15.
    #[inline(always)]
    pub fn halves(self) -> (V3<H>, V3<H>) {
        (V3 { x: self.x.lo, y: self.y.lo, z: self.z.lo }, V3 { x: self.x.hi, y: self.y.hi, z: self.z.hi })
    }
}

impl V3<f32> {
    /// As a glam vector.
    #[inline(always)]
    pub fn to_vec3(self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }
    /// From a glam vector.
    #[inline(always)]
    pub fn from_vec3(v: Vec3) -> Self {
        V3 { x: v.x, y: v.y, z: v.z }
    }
}

const SQRT_2: f32 = std::f32::consts::SQRT_2;
/// `2 / (k ln 2)` for k = 1, 3, 5, 7, 9: the series of `log2((1+t)/(1-t))`.
const LOG2_SERIES: [f32; 5] = [
    2.0 / std::f32::consts::LN_2,
    2.0 / (3.0 * std::f32::consts::LN_2),
    2.0 / (5.0 * std::f32::consts::LN_2),
    2.0 / (7.0 * std::f32::consts::LN_2),
    2.0 / (9.0 * std::f32::consts::LN_2),
];
/// `ln(2)^k / k!` for k = 1..7: the series of `2^f`.
const EXP2_SERIES: [f32; 7] = [
    std::f32::consts::LN_2,
    0.240_226_5,
    0.055_504_11,
    0.009_618_129,
    0.001_333_355_8,
    0.000_154_035_3,
    0.000_015_252_734,
];
/// Adding and subtracting 1.5 * 2^23 rounds to the nearest integer (ties
/// to even) in pure f32 arithmetic, identically in every lane type.
const ROUNDER: f32 = 12_582_912.0;

/// `max(x, 0)^n` for `n >= 0`, with `0^0 = 1` as OpenGL defines it (so
/// shininess 0 gives the full `k_s S` wherever `B` lets the light in, even
/// where `N.H <= 0`).
#[inline(always)]
pub fn pow<T: Lanes>(x: T, n: T) -> T {
    let positive = x.gt(T::splat(0.0));
    let log2x = log2(T::select(positive, x, T::splat(1.0)));
    let at_zero = T::select(n.gt(T::splat(0.0)), T::splat(0.0), T::splat(1.0));
    T::select(positive, exp2(n * log2x), at_zero)
}

/// `log2 x` for positive normal `x` (within 1e-7 absolute for `x` near 1,
/// the series' truncation; the f32 rounding of the exponent's sum elsewhere).
#[inline(always)]
pub fn log2<T: Lanes>(x: T) -> T {
    let (mut e, mut m) = x.split_exponent();
    // Centre the mantissa on 1 so the series converges fast (|t| < 0.172).
    let big = m.gt(T::splat(SQRT_2));
    m = T::select(big, m * T::splat(0.5), m);
    e = T::select(big, e + T::splat(1.0), e);
    let t = (m - T::splat(1.0)) / (m + T::splat(1.0));
    let t2 = t * t;
    // Spelled out rather than `map`ped: `core::array::map` is not always
    // inlined, and out of line it would not run in the ISA's instructions.
    let s = LOG2_SERIES;
    let c = [T::splat(s[0]), T::splat(s[1]), T::splat(s[2]), T::splat(s[3]), T::splat(s[4])];
    let series = t2.mul_add(t2.mul_add(t2.mul_add(t2.mul_add(c[4], c[3]), c[2]), c[1]), c[0]);
    t.mul_add(series, e)
}

/// `2^y` for `y <= 127` (within 1e-7 relative of the exact power for `y`
/// in [-126, 127]); below `-127` it flushes to 0.
#[inline(always)]
pub fn exp2<T: Lanes>(y: T) -> T {
    // 2^y = 2^i 2^f with i integral and f in [-0.5, 0.5].
    let y = y.max(T::splat(-127.0));
    let i = (y + T::splat(ROUNDER)) - T::splat(ROUNDER);
    let f = y - i;
    let s = EXP2_SERIES;
    let k = [s[0], s[1], s[2], s[3], s[4], s[5], s[6]];
    let k = [
        T::splat(k[0]),
        T::splat(k[1]),
        T::splat(k[2]),
        T::splat(k[3]),
        T::splat(k[4]),
        T::splat(k[5]),
        T::splat(k[6]),
    ];
    let mut p = k[6];
    for &coefficient in k[..6].iter().rev() {
        p = f.mul_add(p, coefficient);
    }
    let p = f.mul_add(p, T::splat(1.0));
    p * i.exp2_integral()
}

/// `e^x` for `x <= 88` as `2^(x log2 e)` (the rounding of the product adds
/// `|x|` 6e-8 relative).
#[inline(always)]
pub fn exp<T: Lanes>(x: T) -> T {
    exp2(x * T::splat(std::f32::consts::LOG2_E))
}

/// Streaming (non-temporal) stores of RGBA pixels, for frame buffers that
/// are written once and not read back by this thread.
///
/// A frame is tens of megabytes, far more than any cache: ordinary stores
/// first read each cache line from memory and later write it back, where a
/// streaming store writes it once (measured here: a 1080p float frame fills
/// 2.3x faster). The values stored are the same either way, so pictures do
/// not depend on which path runs. Call [`stream_fence`](stream::stream_fence) before other threads
/// may read what was stored.
pub mod stream {
    /// Whether the slice starts on a 16-byte boundary (one RGBA `f32` pixel),
    /// which streaming stores need; frame buffers from the allocator do.
    #[inline(always)]
    fn aligned(dst: &[f32]) -> bool {
        (dst.as_ptr() as usize) % 16 == 0
    }

    /// Write `rgba` to every pixel of `dst` (`4 n` floats).
    #[inline]
    pub fn fill(dst: &mut [f32], rgba: [f32; 4]) {
        debug_assert!(dst.len() % 4 == 0);
        #[cfg(target_arch = "x86_64")]
        if aligned(dst) {
            use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
            // SAFETY: every store is to pixel k < dst.len() / 4 of `dst`,
            // which is 16-byte aligned, as `_mm_stream_ps` requires; SSE is
            // part of every x86-64 CPU.
            unsafe {
                let v = _mm_loadu_ps(rgba.as_ptr());
                let base = dst.as_mut_ptr();
                for k in 0..dst.len() / 4 {
                    _mm_stream_ps(base.add(4 * k), v);
                }
            }
            return;
        }
        for px in dst.chunks_exact_mut(4) {
            px.copy_from_slice(&rgba);
        }
    }

    /// Write one pixel: `dst` is 4 floats.
    #[inline(always)]
    pub fn store(dst: &mut [f32], rgba: [f32; 4]) {
        let dst = &mut dst[..4];
        #[cfg(target_arch = "x86_64")]
        if aligned(dst) {
            use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
            // SAFETY: `dst` holds 4 floats and is 16-byte aligned.
            unsafe { _mm_stream_ps(dst.as_mut_ptr(), _mm_loadu_ps(rgba.as_ptr())) };
            return;
        }
        dst.copy_from_slice(&rgba);
    }

    /// Write the first `count` (at most 8) of eight pixels given channel by
    /// channel, `[r, g, b, a]` lanes: pixel `i` to `dst[4 i..4 i + 4]`,
    /// one SSE streaming store each (the baseline lanes'; the AVX2 lanes
    /// transpose in registers first, in `isa::avx2`).
    #[inline(always)]
    pub fn store_lanes(dst: &mut [f32], rgba: [super::f32x8; 4], count: usize) {
        let dst = &mut dst[..4 * count];
        let [r, g, b, a] = rgba.map(|c| c.to_array());
        for (i, px) in dst.chunks_exact_mut(4).enumerate() {
            store(px, [r[i], g[i], b[i], a[i]]);
        }
    }

    /// Order every streaming store made so far by this thread before its
    /// later stores (x86 `sfence`), so that a thread synchronizing with it
    /// afterwards sees them.
    #[inline]
    pub fn stream_fence() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `sfence` has no preconditions; SSE is part of x86-64.
        unsafe {
            std::arch::x86_64::_mm_sfence()
        };
    }
}

/// A small deterministic generator (xorshift64*) for the lane tests of
/// this module and its children, so failures repeat; each test module adds
/// its own draws in an `impl` of its own.
#[cfg(test)]
pub(crate) struct TestRng(pub u64);

#[cfg(test)]
impl TestRng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deinterleaving_eight_points_gives_their_coordinates() {
        let points: [f32; 24] = std::array::from_fn(|i| i as f32 * 1.5 - 7.0);
        let [x, y, z] = deinterleave3(&points).map(|c| c.to_array());
        for i in 0..8 {
            assert_eq!([x[i], y[i], z[i]], [points[3 * i], points[3 * i + 1], points[3 * i + 2]], "point {i}");
        }
    }

    #[test]
    fn pow_matches_powf_over_the_shading_range() {
        let mut worst = 0.0f64;
        for xi in 1..=2000 {
            let x = xi as f32 / 2000.0;
            for ni in 0..=256 {
                let n = ni as f32 * 0.5;
                let exact = (x as f64).powf(n as f64);
                let got = pow(x, n) as f64;
                // Relative error where the result is a normal f32; below
                // that the result must simply be negligible.
                if exact > 1e-36 {
                    worst = worst.max(((got - exact) / exact).abs());
                } else {
                    assert!(got < 1e-35, "{x}^{n} = {got}, expected {exact}");
                }
            }
        }
        assert!(worst < 1e-5, "worst relative error {worst}");
    }

    #[test]
    fn streaming_stores_write_what_plain_stores_write() {
        // Aligned and misaligned starts take the two paths.
        let mut buffer = vec![0.0f32; 4 * 37 + 1];
        for offset in [0, 1] {
            buffer.fill(0.0);
            let dst = &mut buffer[offset..offset + 4 * 37];
            stream::fill(&mut dst[..4 * 30], [0.25, 0.5, 0.75, 1.0]);
            stream::store(&mut dst[4 * 30..], [1.0, 2.0, 3.0, 4.0]);
            stream::stream_fence();
            for (k, px) in dst.chunks_exact(4).enumerate() {
                let expected = match k {
                    0..30 => [0.25, 0.5, 0.75, 1.0],
                    30 => [1.0, 2.0, 3.0, 4.0],
                    _ => [0.0; 4],
                };
                assert_eq!(px, expected, "pixel {k}, offset {offset}");
            }
        }
    }

    #[test]
    fn lane_stores_write_each_pixel_in_order() {
        let channel = |c: usize| f32x8::from(std::array::from_fn::<f32, 8, _>(|i| (10 * i + c) as f32));
        let rgba = [channel(1), channel(2), channel(3), channel(4)];
        let mut buffer = [0.0f32; 4 * 8 + 1];
        for offset in [0, 1] {
            for count in 0..=8 {
                buffer.fill(-1.0);
                stream::store_lanes(&mut buffer[offset..], rgba, count);
                stream::stream_fence();
                for (k, px) in buffer[offset..offset + 32].chunks_exact(4).enumerate() {
                    let expected = if k < count { std::array::from_fn(|c| (10 * k + c + 1) as f32) } else { [-1.0; 4] };
                    assert_eq!(px, expected, "pixel {k} of {count}, offset {offset}");
                }
            }
        }
    }

    #[test]
    fn pow_edge_cases() {
        assert_eq!(pow(1.0f32, 128.0), 1.0);
        assert_eq!(pow(0.3f32, 0.0), 1.0);
        // OpenGL: 0^0 = 1, and a negative cosine counts as 0.
        assert_eq!(pow(0.0f32, 0.0), 1.0);
        assert_eq!(pow(-0.5f32, 0.0), 1.0);
        assert_eq!(pow(0.0f32, 2.0), 0.0);
        assert_eq!(pow(-0.5f32, 3.0), 0.0);
        assert_eq!(pow(1e-30f32, 128.0), 0.0);
        assert!((pow(0.5f32, 1.0) - 0.5).abs() < 1e-7);
    }

    #[test]
    fn simd_lanes_equal_the_scalar_path_bit_for_bit() {
        let xs: [f32; 8] = [0.999, 0.5, 1e-3, 0.0, -0.2, 0.7, 0.123_456, 1.0];
        let ns: [f32; 8] = [128.0, 1.0, 10.0, 0.0, 5.0, 27.897_4, 76.8, 0.0];
        let simd = pow(f32x8::from(xs), f32x8::from(ns)).to_array();
        for i in 0..8 {
            assert_eq!(simd[i].to_bits(), pow(xs[i], ns[i]).to_bits(), "lane {i}");
        }
        let v = V3 { x: f32x8::from(xs), y: f32x8::from(ns), z: f32x8::splat(0.25) }.normalize_or_zero();
        for i in 0..8 {
            let s = V3 { x: xs[i], y: ns[i], z: 0.25 }.normalize_or_zero();
            assert_eq!(v.x.to_array()[i].to_bits(), s.x.to_bits());
            assert_eq!(v.y.to_array()[i].to_bits(), s.y.to_bits());
        }
    }

    /// MAXPS and MINPS stand in for the compare-and-select on x86: the
    /// same bits as the scalar path for NaN, signed zeros and infinities
    /// in either operand; `keep` gives +0 where the mask is clear.
    #[test]
    fn max_min_and_keep_equal_the_scalar_path_bit_for_bit() {
        let values = [f32::NAN, -0.0, 0.0, 1.0, -1.0, f32::INFINITY, f32::NEG_INFINITY, 1e-40];
        for &b in &values {
            let (a, o) = (f32x8::from(values), f32x8::splat(b));
            let (max, min) = (Lanes::max(a, o).to_array(), Lanes::min(a, o).to_array());
            let keep = f32x8::keep(a.gt(o), a).to_array();
            let (a16, o16) = (F32x16::from_halves(o, a), F32x16::from_halves(o, o));
            let (max16, min16) = (Lanes::max(a16, o16).hi.to_array(), Lanes::min(a16, o16).hi.to_array());
            for (i, &x) in values.iter().enumerate() {
                assert_eq!(max[i].to_bits(), Lanes::max(x, b).to_bits(), "max({x}, {b})");
                assert_eq!(min[i].to_bits(), Lanes::min(x, b).to_bits(), "min({x}, {b})");
                assert_eq!(keep[i].to_bits(), f32::keep(x > b, x).to_bits(), "keep({x} > {b})");
                assert_eq!((max16[i].to_bits(), min16[i].to_bits()), (max[i].to_bits(), min[i].to_bits()));
            }
        }
    }
}
