//! The instruction sets the pipeline runs on, chosen at run time.
//!
//! One binary runs on every x86-64 CPU: the pipeline's per-frame work is
//! generic over an [`Isa`], and [`crate::pipeline`] picks one per frame
//! ([`Cpu::active`]): [`Avx2`] (AVX2 and FMA, one 256-bit register per
//! eight lanes) where the CPU has them, [`Baseline`] (what the build
//! targets: SSE2 on plain x86-64) otherwise. Each ISA names its own lane
//! types ([`Isa::F8`], [`Isa::I8`], [`Isa::D4`]), because the `wide` crate
//! fixes its types' instructions when it is compiled, not where they are
//! inlined; the `Avx2` types are written in `core::arch` intrinsics
//! instead.
//!
//! The rule that makes this work: every function of the pipeline that
//! touches lane types is generic over `I: Isa`, takes the ISA's token
//! (`isa: I`), and is either `#[inline(always)]` or runs its body through
//! [`Isa::run`], which enables the ISA's target features for everything
//! inlined into it. The intrinsics behind the `Avx2` types are then
//! inlined into AVX2 code; nothing is dispatched per pixel.
//!
//! Both ISAs compute the same bits: every operation is one that IEEE 754
//! rounds identically lane by lane (the module docs of [`crate::wide`]),
//! and a fused multiply-add is the FMA instruction on `Avx2` and its exact
//! SSE2 emulation ([`super::fma`]) on `Baseline`. The tests below check the
//! `Avx2` lane types against the scalar path bit for bit.
//!
//! Adding an operation: add it to [`F8Ops`] (or [`I8Ops`], [`D4Ops`],
//! [`Isa`]), implement it for `Baseline` from the `wide` type's method and
//! for `Avx2` from the intrinsic that rounds the same way, and extend the
//! bit-for-bit test.

use std::fmt::Debug;
use std::ops::{Add, BitAnd, BitAndAssign, BitOr, BitOrAssign, Div, Mul, Not, Sub};
use std::sync::OnceLock;

use bytemuck::Pod;
use wide::{CmpEq, CmpGt, CmpLt};

use super::{f32x8, f64x4, i32x8, Lanes};

/// Eight `f32` lanes: [`Lanes`] and what the pipeline needs besides.
/// Masks are lanes with all bits set or clear.
pub trait F8Ops:
    Lanes<Mask = Self>
    + Pod
    + Debug
    + Send
    + Sync
    + From<[f32; 8]>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Not<Output = Self>
{
    /// The integer lanes of the same ISA.
    type I8: I8Ops<F8 = Self>;
    /// The lanes in order.
    fn to_array(self) -> [f32; 8];
    /// The first eight values of `s`.
    fn from_slice(s: &[f32]) -> Self;
    /// Per lane: `t` where the mask `self` is set, else `f`.
    fn blend(self, t: Self, f: Self) -> Self;
    /// `self == o` per lane.
    fn cmp_eq(self, o: Self) -> Self;
    /// `self > o` per lane.
    fn cmp_gt(self, o: Self) -> Self;
    /// `self < o` per lane.
    fn cmp_lt(self, o: Self) -> Self;
    /// The lanes' sign bits, lane `i` as bit `i`.
    fn move_mask(self) -> i32;
    /// Set where the lane is neither infinite nor NaN.
    fn is_finite(self) -> Self;
    /// Each integer lane converted (rounded to nearest).
    fn from_i32x8(v: Self::I8) -> Self;
}

/// Eight `i32` lanes.
pub trait I8Ops:
    Copy
    + Pod
    + Debug
    + Send
    + Sync
    + From<[i32; 8]>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Not<Output = Self>
    + BitAndAssign
    + BitOrAssign
{
    /// The float lanes of the same ISA.
    type F8;
    /// Every lane `v`.
    fn splat(v: i32) -> Self;
    /// The lanes in order.
    fn to_array(self) -> [i32; 8];
    /// `self == o` per lane (all bits set where true).
    fn cmp_eq(self, o: Self) -> Self;
    /// `self > o` per lane (all bits set where true).
    fn cmp_gt(self, o: Self) -> Self;
    /// The lanes' sign bits, lane `i` as bit `i`.
    fn move_mask(self) -> i32;
    /// Per lane: `t` where the mask `self` is set, else `f`.
    fn blend(self, t: Self, f: Self) -> Self;
}

/// Four `f64` lanes.
pub trait D4Ops:
    Copy + Debug + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
}

/// An instruction set: its lane types and how code runs with it enabled.
/// A value is a token: only [`Baseline::new`] and [`Avx2::new`] (which
/// checks the CPU) make one, so holding it proves its instructions exist.
pub trait Isa: Copy + Debug + Send + Sync + 'static {
    /// Eight `f32` lanes.
    type F8: F8Ops<I8 = Self::I8>;
    /// Eight `i32` lanes.
    type I8: I8Ops<F8 = Self::F8>;
    /// Four `f64` lanes.
    type D4: D4Ops;
    /// One `f32` lane, for the scalar code of the pipeline's inner loops
    /// (its multiply-add is the FMA instruction on `Avx2`).
    type F1: Lanes<Mask = bool> + From<f32> + Into<f32> + Debug;
    /// What this ISA is, for `glint info` and the benches.
    const CPU: Cpu;
    /// Run `f` with this ISA's target features enabled: what `f` inlines
    /// is compiled for them.
    fn run<R>(self, f: impl FnOnce() -> R) -> R;
    /// The eight lanes of `v` as f64, lanes 0 to 3 and 4 to 7 (exact).
    fn widen(v: Self::F8) -> [Self::D4; 2];
    /// Two halves of f64 lanes rounded to f32 (to nearest, as `as f32`
    /// does): lanes 0 to 3 from `lo`, 4 to 7 from `hi`.
    fn narrow(lo: Self::D4, hi: Self::D4) -> Self::F8;
    /// `floor(v)` as i32 for two halves of f64 lanes (lanes 0 to 3 from
    /// `lo`): what `v.floor() as i32` gives wherever the floor fits in i32.
    /// Outside that range the lane is unspecified (callers never read such
    /// lanes).
    fn floor_to_i32(lo: Self::D4, hi: Self::D4) -> Self::I8;
    /// Eight points stored one after another (`[x0, y0, z0, x1, ...]`) as
    /// three lanes of coordinates `[x, y, z]`.
    fn deinterleave3(points: &[f32; 24]) -> [Self::F8; 3];
    /// Write the first `count` (at most 8) of eight RGBA pixels given
    /// channel by channel (see [`super::stream::store_lanes`]).
    fn store_lanes(dst: &mut [f32], rgba: [Self::F8; 4], count: usize);
    /// `[0, 1, ..., 7]`.
    #[inline(always)]
    fn lane_index() -> Self::I8 {
        Self::I8::from([0, 1, 2, 3, 4, 5, 6, 7])
    }
}

/// `f` itself: a place to write `#[inline(always)]` on a closure that is
/// bound to a name (`let f = kernel(#[inline(always)] |x| ...)`; Rust takes
/// the attribute on a closure only in argument position). Closures that
/// touch lanes are compiled with their ISA's features only where they are
/// inlined into [`Isa::run`]; one left out of line would call its
/// intrinsics instead of containing them.
#[inline(always)]
pub fn kernel<F>(f: F) -> F {
    f
}

/// `[f(0), f(1), f(2)]`, for lane code. `std::array::from_fn` and `[T;
/// N]::map` are generic functions the compiler may leave out of line, and
/// the closure inside one is then compiled without the ISA's features and
/// calls every intrinsic it touches (as [`kernel`] says). Measured: the
/// rasterizer's edge lanes from `from_fn` cost 9 calls a triangle.
#[inline(always)]
pub fn three<T>(mut f: impl FnMut(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// `[f(0), f(1), f(2), f(3)]`, for lane code (see [`three`]).
#[inline(always)]
pub fn four<T>(mut f: impl FnMut(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// Which instruction set the pipeline runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cpu {
    /// AVX2 and FMA (x86-64-v3: Intel Haswell, AMD Excavator and later).
    Avx2,
    /// What the build targets (SSE2 on plain x86-64), multiply-adds fused
    /// by an exact emulation where the target has no FMA.
    Baseline,
}

/// The environment variable that forces a path: `baseline`, `avx2` or
/// `auto` (the default).
pub const CPU_ENV: &str = "GLINT_CPU";

impl Cpu {
    /// The name `glint info` prints and [`CPU_ENV`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Cpu::Avx2 => "avx2",
            Cpu::Baseline => "baseline",
        }
    }

    /// A one-line description: the path and its instructions.
    pub fn describe(self) -> &'static str {
        match self {
            Cpu::Avx2 => "avx2 (AVX2 + FMA, 256-bit lanes)",
            #[cfg(target_arch = "x86_64")]
            Cpu::Baseline => "baseline (SSE2, exact FMA emulation)",
            #[cfg(not(target_arch = "x86_64"))]
            Cpu::Baseline => "baseline (the build's target)",
        }
    }

    /// Whether this CPU runs the AVX2 path.
    pub fn detect_avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// The path for `setting` (the value of [`CPU_ENV`]; `None` when unset):
    /// the fastest this CPU runs for `auto`, or the one named, which must
    /// run here. The error is one line naming the variable.
    pub fn choose(setting: Option<&str>) -> Result<Cpu, String> {
        let avx2 = Cpu::detect_avx2();
        match setting.map(str::trim) {
            None | Some("") | Some("auto") => Ok(if avx2 { Cpu::Avx2 } else { Cpu::Baseline }),
            Some("baseline") => Ok(Cpu::Baseline),
            Some("avx2") if avx2 => Ok(Cpu::Avx2),
            Some("avx2") => Err(format!("{CPU_ENV}=avx2, but this CPU has no AVX2 and FMA")),
            Some(other) => Err(format!("{CPU_ENV}={other:?}: expected auto, avx2 or baseline")),
        }
    }

    /// The path of [`Cpu::choose`] for this process's [`CPU_ENV`], read
    /// once; an error when the variable is set to something unknown or
    /// impossible here. Front ends call this first and report the error.
    pub fn from_env() -> Result<Cpu, String> {
        static CHOSEN: OnceLock<Result<Cpu, String>> = OnceLock::new();
        CHOSEN
            .get_or_init(|| {
                let value = std::env::var_os(CPU_ENV);
                match value.as_ref().map(|v| v.to_str()) {
                    None => Cpu::choose(None),
                    Some(Some(v)) => Cpu::choose(Some(v)),
                    Some(None) => Err(format!("{CPU_ENV} is not valid UTF-8")),
                }
            })
            .clone()
    }

    /// The path every render takes: [`Cpu::from_env`], or where that is an
    /// error (a front end has reported it), the CPU's fastest.
    pub fn active() -> Cpu {
        Cpu::from_env().unwrap_or_else(|_| Cpu::choose(None).unwrap_or(Cpu::Baseline))
    }
}

/// Call `$body` with `$isa` bound to the token of the active ISA
/// ([`Cpu::active`]); the body is compiled once per ISA.
#[macro_export]
#[doc(hidden)]
macro_rules! with_isa {
    (|$isa:ident| $body:expr) => {
        match $crate::wide::isa::Cpu::active() {
            #[cfg(target_arch = "x86_64")]
            $crate::wide::isa::Cpu::Avx2 => match $crate::wide::isa::Avx2::new() {
                Some($isa) => $body,
                None => {
                    let $isa = $crate::wide::isa::Baseline::new();
                    $body
                }
            },
            _ => {
                let $isa = $crate::wide::isa::Baseline::new();
                $body
            }
        }
    };
}

/// The build's own target: the `wide` crate's types as compiled (SSE2 on
/// plain x86-64), multiply-adds fused by [`super::fma`] where the target
/// has no FMA instruction.
#[derive(Debug, Clone, Copy)]
pub struct Baseline(());

impl Baseline {
    /// The token (every CPU the build runs on has these instructions).
    #[inline(always)]
    pub fn new() -> Baseline {
        Baseline(())
    }
}

impl Default for Baseline {
    fn default() -> Baseline {
        Baseline::new()
    }
}

impl F8Ops for f32x8 {
    type I8 = i32x8;
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        f32x8::to_array(self)
    }
    #[inline(always)]
    fn from_slice(s: &[f32]) -> Self {
        f32x8::from(&s[..8])
    }
    #[inline(always)]
    fn blend(self, t: Self, f: Self) -> Self {
        f32x8::blend(self, t, f)
    }
    #[inline(always)]
    fn cmp_eq(self, o: Self) -> Self {
        CmpEq::cmp_eq(self, o)
    }
    #[inline(always)]
    fn cmp_gt(self, o: Self) -> Self {
        CmpGt::cmp_gt(self, o)
    }
    #[inline(always)]
    fn cmp_lt(self, o: Self) -> Self {
        CmpLt::cmp_lt(self, o)
    }
    #[inline(always)]
    fn move_mask(self) -> i32 {
        f32x8::move_mask(self)
    }
    #[inline(always)]
    fn is_finite(self) -> Self {
        f32x8::is_finite(self)
    }
    #[inline(always)]
    fn from_i32x8(v: i32x8) -> Self {
        f32x8::from_i32x8(v)
    }
}

impl I8Ops for i32x8 {
    type F8 = f32x8;
    #[inline(always)]
    fn splat(v: i32) -> Self {
        i32x8::splat(v)
    }
    #[inline(always)]
    fn to_array(self) -> [i32; 8] {
        i32x8::to_array(self)
    }
    #[inline(always)]
    fn cmp_eq(self, o: Self) -> Self {
        CmpEq::cmp_eq(self, o)
    }
    #[inline(always)]
    fn cmp_gt(self, o: Self) -> Self {
        CmpGt::cmp_gt(self, o)
    }
    #[inline(always)]
    fn move_mask(self) -> i32 {
        i32x8::move_mask(self)
    }
    #[inline(always)]
    fn blend(self, t: Self, f: Self) -> Self {
        i32x8::blend(self, t, f)
    }
}

impl D4Ops for f64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
}

impl Isa for Baseline {
    type F8 = f32x8;
    type I8 = i32x8;
    type D4 = f64x4;
    type F1 = f32;
    const CPU: Cpu = Cpu::Baseline;
    #[inline(always)]
    fn run<R>(self, f: impl FnOnce() -> R) -> R {
        f()
    }
    #[inline(always)]
    fn widen(v: f32x8) -> [f64x4; 2] {
        super::widen(v)
    }
    #[inline(always)]
    fn narrow(lo: f64x4, hi: f64x4) -> f32x8 {
        super::narrow(lo, hi)
    }
    #[inline(always)]
    fn floor_to_i32(lo: f64x4, hi: f64x4) -> i32x8 {
        super::floor_to_i32(lo, hi)
    }
    #[inline(always)]
    fn deinterleave3(points: &[f32; 24]) -> [f32x8; 3] {
        super::deinterleave3(points)
    }
    #[inline(always)]
    fn store_lanes(dst: &mut [f32], rgba: [f32x8; 4], count: usize) {
        super::stream::store_lanes(dst, rgba, count)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

/// AVX2 and FMA lane types, in `core::arch` intrinsics.
///
/// Their methods are `#[inline(always)]` without target features of their
/// own: they are only used inside [`Isa::run`] of an [`Avx2`] token, where
/// they and the intrinsics they call are inlined into AVX2 code.
#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitAndAssign, BitOr, BitOrAssign, Div, Mul, Neg, Not, Sub};

    use super::{Cpu, D4Ops, F8Ops, I8Ops, Isa};
    use crate::wide::Lanes;

    /// The token of the AVX2 + FMA path.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2(());

    impl Avx2 {
        /// The token, where this CPU has AVX2 and FMA.
        #[inline]
        pub fn new() -> Option<Avx2> {
            Cpu::detect_avx2().then_some(Avx2(()))
        }
    }

    /// Eight `f32` lanes in one AVX register.
    #[derive(Debug, Clone, Copy)]
    #[repr(transparent)]
    pub struct F8(pub __m256);
    /// Eight `i32` lanes in one AVX register.
    #[derive(Debug, Clone, Copy)]
    #[repr(transparent)]
    pub struct I8(pub __m256i);
    /// Four `f64` lanes in one AVX register.
    #[derive(Debug, Clone, Copy)]
    #[repr(transparent)]
    pub struct D4(pub __m256d);

    // SAFETY: each is one 32-byte SIMD register, every bit pattern valid,
    // no padding.
    unsafe impl bytemuck::Zeroable for F8 {}
    unsafe impl bytemuck::Pod for F8 {}
    unsafe impl bytemuck::Zeroable for I8 {}
    unsafe impl bytemuck::Pod for I8 {}

    /// Run an intrinsic. SAFETY (for every use below): the lane types are
    /// only used inside `Avx2::run`, whose token proves the CPU has AVX2
    /// and FMA; see the module docs.
    macro_rules! avx {
        ($e:expr) => {
            unsafe { $e }
        };
    }

    macro_rules! binary {
        ($t:ident, $($trait:ident $method:ident $intrinsic:ident),*) => {$(
            impl $trait for $t {
                type Output = $t;
                #[inline(always)]
                fn $method(self, o: $t) -> $t {
                    $t(avx!($intrinsic(self.0, o.0)))
                }
            }
        )*};
    }
    binary!(F8, Add add _mm256_add_ps, Sub sub _mm256_sub_ps, Mul mul _mm256_mul_ps, Div div _mm256_div_ps,
        BitAnd bitand _mm256_and_ps, BitOr bitor _mm256_or_ps);
    binary!(I8, Add add _mm256_add_epi32, Sub sub _mm256_sub_epi32, Mul mul _mm256_mullo_epi32,
        BitAnd bitand _mm256_and_si256, BitOr bitor _mm256_or_si256);
    binary!(D4, Add add _mm256_add_pd, Sub sub _mm256_sub_pd, Mul mul _mm256_mul_pd, Div div _mm256_div_pd);

    /// As the `wide` crate negates (and so the pipeline always has):
    /// `0 - x`, which gives +0 for +0.
    impl Neg for F8 {
        type Output = F8;
        #[inline(always)]
        fn neg(self) -> F8 {
            F8(avx!(_mm256_sub_ps(_mm256_setzero_ps(), self.0)))
        }
    }

    impl Not for F8 {
        type Output = F8;
        #[inline(always)]
        fn not(self) -> F8 {
            F8(avx!(_mm256_xor_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))))
        }
    }

    impl Not for I8 {
        type Output = I8;
        #[inline(always)]
        fn not(self) -> I8 {
            I8(avx!(_mm256_xor_si256(self.0, _mm256_set1_epi32(-1))))
        }
    }

    impl BitAndAssign for I8 {
        #[inline(always)]
        fn bitand_assign(&mut self, o: I8) {
            *self = *self & o;
        }
    }

    impl BitOrAssign for I8 {
        #[inline(always)]
        fn bitor_assign(&mut self, o: I8) {
            *self = *self | o;
        }
    }

    impl From<[f32; 8]> for F8 {
        #[inline(always)]
        fn from(v: [f32; 8]) -> F8 {
            F8(avx!(_mm256_loadu_ps(v.as_ptr())))
        }
    }

    impl From<[i32; 8]> for I8 {
        #[inline(always)]
        fn from(v: [i32; 8]) -> I8 {
            I8(avx!(_mm256_loadu_si256(v.as_ptr().cast())))
        }
    }

    impl Lanes for F8 {
        type Mask = F8;
        const LANES: usize = 8;
        #[inline(always)]
        fn from_lanes(f: impl Fn(usize) -> f32) -> F8 {
            F8::from([f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)])
        }
        #[inline(always)]
        fn mask_from_bits(bits: u32) -> F8 {
            let lane_bits = avx!(_mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128));
            let set = avx!(_mm256_and_si256(_mm256_set1_epi32(bits as i32), lane_bits));
            F8(avx!(_mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane_bits))))
        }
        #[inline(always)]
        fn mask_bits(m: F8) -> u32 {
            avx!(_mm256_movemask_ps(m.0)) as u32
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f32 {
            F8Ops::to_array(self)[i]
        }
        #[inline(always)]
        fn splat(v: f32) -> F8 {
            F8(avx!(_mm256_set1_ps(v)))
        }
        #[inline(always)]
        fn gt(self, o: F8) -> F8 {
            F8(avx!(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0)))
        }
        #[inline(always)]
        fn ge(self, o: F8) -> F8 {
            F8(avx!(_mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0)))
        }
        #[inline(always)]
        fn select(m: F8, a: F8, b: F8) -> F8 {
            F8(avx!(_mm256_blendv_ps(b.0, a.0, m.0)))
        }
        #[inline(always)]
        fn and(a: F8, b: F8) -> F8 {
            a & b
        }
        #[inline(always)]
        fn any(m: F8) -> bool {
            avx!(_mm256_movemask_ps(m.0)) != 0
        }
        #[inline(always)]
        fn sqrt(self) -> F8 {
            F8(avx!(_mm256_sqrt_ps(self.0)))
        }
        #[inline(always)]
        fn split_exponent(self) -> (F8, F8) {
            avx!({
                let bits = _mm256_castps_si256(self.0);
                let e = _mm256_sub_epi32(_mm256_srai_epi32::<23>(bits), _mm256_set1_epi32(127));
                let m = _mm256_or_si256(
                    _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
                    _mm256_set1_epi32(0x3f80_0000),
                );
                (F8(_mm256_cvtepi32_ps(e)), F8(_mm256_castsi256_ps(m)))
            })
        }
        #[inline(always)]
        fn exp2_integral(self) -> F8 {
            avx!({
                // The value is integral, so truncation is exact.
                let biased = _mm256_add_epi32(_mm256_cvttps_epi32(self.0), _mm256_set1_epi32(127));
                F8(_mm256_castsi256_ps(_mm256_slli_epi32::<23>(biased)))
            })
        }
        #[inline(always)]
        fn mul_add(self, m: F8, a: F8) -> F8 {
            F8(avx!(_mm256_fmadd_ps(self.0, m.0, a.0)))
        }
        // MAXPS and MINPS are exactly `a > b ? a : b` and `a < b ? a : b`
        // (NaN or equal: the second operand).
        #[inline(always)]
        fn max(self, o: F8) -> F8 {
            F8(avx!(_mm256_max_ps(self.0, o.0)))
        }
        #[inline(always)]
        fn min(self, o: F8) -> F8 {
            F8(avx!(_mm256_min_ps(self.0, o.0)))
        }
        #[inline(always)]
        fn keep(m: F8, a: F8) -> F8 {
            m & a
        }
    }

    impl F8Ops for F8 {
        type I8 = I8;
        #[inline(always)]
        fn to_array(self) -> [f32; 8] {
            bytemuck::cast(self)
        }
        #[inline(always)]
        fn from_slice(s: &[f32]) -> F8 {
            let s = &s[..8];
            F8(avx!(_mm256_loadu_ps(s.as_ptr())))
        }
        #[inline(always)]
        fn blend(self, t: F8, f: F8) -> F8 {
            F8(avx!(_mm256_blendv_ps(f.0, t.0, self.0)))
        }
        #[inline(always)]
        fn cmp_eq(self, o: F8) -> F8 {
            F8(avx!(_mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, o.0)))
        }
        #[inline(always)]
        fn cmp_gt(self, o: F8) -> F8 {
            Lanes::gt(self, o)
        }
        #[inline(always)]
        fn cmp_lt(self, o: F8) -> F8 {
            F8(avx!(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0)))
        }
        #[inline(always)]
        fn move_mask(self) -> i32 {
            avx!(_mm256_movemask_ps(self.0))
        }
        #[inline(always)]
        fn is_finite(self) -> F8 {
            avx!({
                let exponent = _mm256_set1_epi32(0x7f80_0000);
                let e = _mm256_and_si256(_mm256_castps_si256(self.0), exponent);
                !F8(_mm256_castsi256_ps(_mm256_cmpeq_epi32(e, exponent)))
            })
        }
        #[inline(always)]
        fn from_i32x8(v: I8) -> F8 {
            F8(avx!(_mm256_cvtepi32_ps(v.0)))
        }
    }

    impl I8Ops for I8 {
        type F8 = F8;
        #[inline(always)]
        fn splat(v: i32) -> I8 {
            I8(avx!(_mm256_set1_epi32(v)))
        }
        #[inline(always)]
        fn to_array(self) -> [i32; 8] {
            bytemuck::cast(self)
        }
        #[inline(always)]
        fn cmp_eq(self, o: I8) -> I8 {
            I8(avx!(_mm256_cmpeq_epi32(self.0, o.0)))
        }
        #[inline(always)]
        fn cmp_gt(self, o: I8) -> I8 {
            I8(avx!(_mm256_cmpgt_epi32(self.0, o.0)))
        }
        #[inline(always)]
        fn move_mask(self) -> i32 {
            avx!(_mm256_movemask_ps(_mm256_castsi256_ps(self.0)))
        }
        #[inline(always)]
        fn blend(self, t: I8, f: I8) -> I8 {
            I8(avx!(_mm256_blendv_epi8(f.0, t.0, self.0)))
        }
    }

    impl D4Ops for D4 {
        #[inline(always)]
        fn splat(v: f64) -> D4 {
            D4(avx!(_mm256_set1_pd(v)))
        }
    }

    /// One `f32` lane: `f32`'s operations, but the multiply-add is the FMA
    /// instruction (`f32`'s is the exact emulation on builds without FMA).
    #[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
    #[repr(transparent)]
    pub struct F1(pub f32);

    impl From<f32> for F1 {
        #[inline(always)]
        fn from(v: f32) -> F1 {
            F1(v)
        }
    }

    impl From<F1> for f32 {
        #[inline(always)]
        fn from(v: F1) -> f32 {
            v.0
        }
    }

    macro_rules! scalar_binary {
        ($($trait:ident $method:ident $op:tt),*) => {$(
            impl $trait for F1 {
                type Output = F1;
                #[inline(always)]
                fn $method(self, o: F1) -> F1 {
                    F1(self.0 $op o.0)
                }
            }
        )*};
    }
    scalar_binary!(Add add +, Sub sub -, Mul mul *, Div div /);

    impl Neg for F1 {
        type Output = F1;
        #[inline(always)]
        fn neg(self) -> F1 {
            F1(-self.0)
        }
    }

    impl Lanes for F1 {
        type Mask = bool;
        const LANES: usize = 1;
        #[inline(always)]
        fn from_lanes(f: impl Fn(usize) -> f32) -> F1 {
            F1(f(0))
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
            self.0
        }
        #[inline(always)]
        fn splat(v: f32) -> F1 {
            F1(v)
        }
        #[inline(always)]
        fn gt(self, o: F1) -> bool {
            self.0 > o.0
        }
        #[inline(always)]
        fn ge(self, o: F1) -> bool {
            self.0 >= o.0
        }
        #[inline(always)]
        fn select(m: bool, a: F1, b: F1) -> F1 {
            F1(f32::select(m, a.0, b.0))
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
        fn sqrt(self) -> F1 {
            F1(Lanes::sqrt(self.0))
        }
        #[inline(always)]
        fn split_exponent(self) -> (F1, F1) {
            let (e, m) = Lanes::split_exponent(self.0);
            (F1(e), F1(m))
        }
        #[inline(always)]
        fn exp2_integral(self) -> F1 {
            F1(Lanes::exp2_integral(self.0))
        }
        #[inline(always)]
        fn mul_add(self, m: F1, a: F1) -> F1 {
            avx!({
                let r = _mm_fmadd_ss(_mm_set_ss(self.0), _mm_set_ss(m.0), _mm_set_ss(a.0));
                F1(_mm_cvtss_f32(r))
            })
        }
    }

    /// Run `f` with AVX2 and FMA enabled; inlined into it, `f` is compiled
    /// for them.
    ///
    /// # Safety
    /// The CPU has AVX2 and FMA.
    #[target_feature(enable = "avx,avx2,fma")]
    #[inline]
    unsafe fn enabled<R>(f: impl FnOnce() -> R) -> R {
        f()
    }

    impl Isa for Avx2 {
        type F8 = F8;
        type I8 = I8;
        type D4 = D4;
        type F1 = F1;
        const CPU: Cpu = Cpu::Avx2;
        #[inline(always)]
        fn run<R>(self, f: impl FnOnce() -> R) -> R {
            // SAFETY: the token exists, so the CPU has AVX2 and FMA.
            unsafe { enabled(f) }
        }
        #[inline(always)]
        fn widen(v: F8) -> [D4; 2] {
            avx!([
                D4(_mm256_cvtps_pd(_mm256_castps256_ps128(v.0))),
                D4(_mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v.0))),
            ])
        }
        #[inline(always)]
        fn narrow(lo: D4, hi: D4) -> F8 {
            avx!({
                let (lo, hi) = (_mm256_cvtpd_ps(lo.0), _mm256_cvtpd_ps(hi.0));
                F8(_mm256_insertf128_ps::<1>(_mm256_castps128_ps256(lo), hi))
            })
        }
        #[inline(always)]
        fn floor_to_i32(lo: D4, hi: D4) -> I8 {
            avx!({
                let lo = _mm256_cvttpd_epi32(_mm256_floor_pd(lo.0));
                let hi = _mm256_cvttpd_epi32(_mm256_floor_pd(hi.0));
                I8(_mm256_insertf128_si256::<1>(_mm256_castsi128_si256(lo), hi))
            })
        }
        #[inline(always)]
        fn deinterleave3(points: &[f32; 24]) -> [F8; 3] {
            avx!({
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
                [F8(x), F8(y), F8(z)]
            })
        }
        #[inline(always)]
        fn store_lanes(dst: &mut [f32], rgba: [F8; 4], count: usize) {
            let dst = &mut dst[..4 * count];
            if (dst.as_ptr() as usize) % 16 != 0 {
                let [r, g, b, a] = rgba.map(F8Ops::to_array);
                for (i, px) in dst.chunks_exact_mut(4).enumerate() {
                    crate::wide::stream::store(px, [r[i], g[i], b[i], a[i]]);
                }
                return;
            }
            let [r, g, b, a] = rgba.map(|c| c.0);
            // Every store is to pixel k < count of `dst`, which is 16-byte
            // aligned.
            avx!({
                // A 4 x 8 transpose: `pixels[k]` holds pixel k in its low
                // half and pixel k + 4 in its high half.
                let (rg_lo, rg_hi) = (_mm256_unpacklo_ps(r, g), _mm256_unpackhi_ps(r, g));
                let (ba_lo, ba_hi) = (_mm256_unpacklo_ps(b, a), _mm256_unpackhi_ps(b, a));
                let pixels = [
                    _mm256_shuffle_ps::<0x44>(rg_lo, ba_lo),
                    _mm256_shuffle_ps::<0xee>(rg_lo, ba_lo),
                    _mm256_shuffle_ps::<0x44>(rg_hi, ba_hi),
                    _mm256_shuffle_ps::<0xee>(rg_hi, ba_hi),
                ];
                let base = dst.as_mut_ptr();
                for (k, &p) in pixels.iter().enumerate() {
                    if k < count {
                        _mm_stream_ps(base.add(4 * k), _mm256_castps256_ps128(p));
                    }
                    if k + 4 < count {
                        _mm_stream_ps(base.add(4 * (k + 4)), _mm256_extractf128_ps::<1>(p));
                    }
                }
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wide::{pow, F32x16};

    /// The lane tests' generator, with this module's draws.
    use crate::wide::TestRng as Rng;
    impl Rng {
        /// Random bits half the time, else a value of the shading range
        /// (and its edges: zeros, ones, infinities, NaN).
        fn value(&mut self) -> f32 {
            let r = self.next();
            match r % 8 {
                0..=3 => f32::from_bits((r >> 32) as u32),
                4 | 5 => (r >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 0.5,
                6 => (r >> 40) as f32 / (1u64 << 24) as f32 * 128.0,
                _ => [0.0, -0.0, 1.0, -1.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 1e-40][(r >> 61) as usize],
            }
        }
        fn lanes(&mut self) -> [f32; 8] {
            std::array::from_fn(|_| self.value())
        }
    }

    /// Equal bits, or both NaN (a NaN's payload shows in no picture).
    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Every lane operation of `isa` against the scalar path (`f32`) lane
    /// by lane, bit for bit, over random operands; and the same for the
    /// sixteen lanes made of two halves of the ISA's eight.
    #[allow(clippy::type_complexity)]
    fn lanes_equal_the_scalar_path<I: Isa>(isa: I) {
        isa.run(
            #[inline(always)]
            || {
                let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
                for round in 0..20_000 {
                    let (a, b, c) = (rng.lanes(), rng.lanes(), rng.lanes());
                    let (x, y, z) = (I::F8::from(a), I::F8::from(b), I::F8::from(c));
                    let m = Lanes::gt(x, y);
                    let unary: [(&str, I::F8, fn(f32) -> f32); 1] = [("sqrt", x.sqrt(), f32::sqrt)];
                    let binary: [(&str, I::F8, fn(f32, f32) -> f32); 9] = [
                        ("add", x + y, |a, b| a + b),
                        ("sub", x - y, |a, b| a - b),
                        ("mul", x * y, |a, b| a * b),
                        ("div", x / y, |a, b| a / b),
                        ("max", Lanes::max(x, y), Lanes::max),
                        ("min", Lanes::min(x, y), Lanes::min),
                        ("select", I::F8::select(m, x, y), |a, b| if a > b { a } else { b }),
                        ("keep", I::F8::keep(m, x), |a, b| f32::keep(a > b, a)),
                        // Neither operand a NaN where the pipeline raises a power.
                        ("pow", pow(x, y), |a, b| pow(a, b)),
                    ];
                    let lanes = |v: I::F8| v.to_array();
                    for i in 0..8 {
                        for (name, got, f) in unary {
                            assert!(same(lanes(got)[i], f(a[i])), "{name}({}) round {round}", a[i]);
                        }
                        for (name, got, f) in binary {
                            let want = f(a[i], b[i]);
                            assert!(
                                same(lanes(got)[i], want),
                                "{name}({}, {}) = {} not {want}",
                                a[i],
                                b[i],
                                lanes(got)[i]
                            );
                        }
                        let fma = lanes(x.mul_add(y, z))[i];
                        assert!(same(fma, a[i].mul_add(b[i], c[i])), "mul_add({}, {}, {})", a[i], b[i], c[i]);
                        let neg = lanes(-x)[i];
                        assert!(same(neg, 0.0 - a[i]), "neg({})", a[i]);
                        let masks = [
                            (Lanes::gt(x, y), a[i] > b[i]),
                            (Lanes::ge(x, y), a[i] >= b[i]),
                            (x.cmp_eq(y), a[i] == b[i]),
                            (x.cmp_lt(y), a[i] < b[i]),
                            (x.is_finite(), a[i].is_finite()),
                        ];
                        for (k, (mask, want)) in masks.into_iter().enumerate() {
                            assert_eq!(
                                lanes(mask)[i].to_bits(),
                                if want { !0 } else { 0 },
                                "mask {k} of {}, {}",
                                a[i],
                                b[i]
                            );
                            assert_eq!(mask.move_mask() >> i & 1 != 0, want);
                        }
                        assert!(same(lanes(m.blend(x, y))[i], if a[i] > b[i] { a[i] } else { b[i] }));
                        // Positive normal inputs, as `pow` gives them.
                        let p = a[i].abs();
                        if p.is_normal() {
                            let (e, mant) = I::F8::splat(p).split_exponent();
                            let (se, smant) = Lanes::split_exponent(p);
                            assert!(same(lanes(e)[i], se) && same(lanes(mant)[i], smant), "split_exponent({p})");
                        }
                        // In the shading range, or out of i32's (the
                        // conversion's own edge cases, which `pow` meets
                        // for huge exponents).
                        let r = rng.next();
                        let k = match r % 16 {
                            0 => [
                                3e30,
                                -3e30,
                                2147483648.0,
                                -2147483904.0,
                                f32::INFINITY,
                                f32::NAN,
                                2147483520.0,
                                -2147483648.0,
                            ][(r >> 61) as usize],
                            _ => (r % 255) as f32 - 127.0,
                        };
                        assert!(same(lanes(I::F8::splat(k).exp2_integral())[i], Lanes::exp2_integral(k)), "2^{k}");
                    }
                    // The scalar lane of the ISA.
                    for i in 0..8 {
                        let (p, q, r) = (I::F1::from(a[i]), I::F1::from(b[i]), I::F1::from(c[i]));
                        let got: [f32; 8] = [
                            p.mul_add(q, r).into(),
                            (p + q).into(),
                            (p * q - r).into(),
                            (p / q).into(),
                            Lanes::max(p, q).into(),
                            (-p).into(),
                            pow(p, q).into(),
                            p.sqrt().into(),
                        ];
                        let want = [
                            a[i].mul_add(b[i], c[i]),
                            a[i] + b[i],
                            a[i] * b[i] - c[i],
                            a[i] / b[i],
                            Lanes::max(a[i], b[i]),
                            -a[i],
                            pow(a[i], b[i]),
                            a[i].sqrt(),
                        ];
                        for k in 0..8 {
                            assert!(same(got[k], want[k]), "scalar op {k} of {}, {}, {}", a[i], b[i], c[i]);
                        }
                    }
                    // Sixteen lanes: each half the eight's results.
                    let (x16, y16) = (F32x16::from_halves(x, y), F32x16::from_halves(y, z));
                    let sum = Lanes::mul_add(x16, y16, x16);
                    assert_eq!(sum.lo.to_array().map(f32::to_bits), x.mul_add(y, x).to_array().map(f32::to_bits));
                    assert_eq!(sum.hi.to_array().map(f32::to_bits), y.mul_add(z, y).to_array().map(f32::to_bits));
                }
                // The integer and f64 lanes.
                for _ in 0..20_000 {
                    let (a, b): ([i32; 8], [i32; 8]) = (
                        std::array::from_fn(|_| (rng.next() >> 33) as i32 - (1 << 30)),
                        std::array::from_fn(|_| (rng.next() % 64) as i32 - 32),
                    );
                    let (x, y) = (I::I8::from(a), I::I8::from(b));
                    let m = x.cmp_gt(y);
                    for i in 0..8 {
                        assert_eq!((x + y).to_array()[i], a[i].wrapping_add(b[i]));
                        assert_eq!((x - y).to_array()[i], a[i].wrapping_sub(b[i]));
                        assert_eq!((x * y).to_array()[i], a[i].wrapping_mul(b[i]));
                        assert_eq!((x & y).to_array()[i], a[i] & b[i]);
                        assert_eq!((x | y).to_array()[i], a[i] | b[i]);
                        assert_eq!((!x).to_array()[i], !a[i]);
                        assert_eq!(m.to_array()[i], if a[i] > b[i] { -1 } else { 0 });
                        assert_eq!(x.cmp_eq(y).to_array()[i], if a[i] == b[i] { -1 } else { 0 });
                        assert_eq!(m.move_mask() >> i & 1 != 0, a[i] > b[i]);
                        assert_eq!(m.blend(x, y).to_array()[i], if a[i] > b[i] { a[i] } else { b[i] });
                        assert_eq!(I::F8::from_i32x8(x).to_array()[i].to_bits(), (a[i] as f32).to_bits());
                    }
                    let f = rng.lanes().map(|v| if v.is_finite() { v.clamp(-1e9, 1e9) } else { 0.5 });
                    let [lo, hi] = I::widen(I::F8::from(f));
                    let back = I::narrow(lo * I::D4::splat(3.0), hi * I::D4::splat(3.0)).to_array();
                    let floors = I::floor_to_i32(lo + I::D4::splat(0.5), hi + I::D4::splat(0.5)).to_array();
                    for i in 0..8 {
                        assert_eq!(back[i].to_bits(), ((f[i] as f64 * 3.0) as f32).to_bits());
                        assert_eq!(floors[i], (f[i] as f64 + 0.5).floor() as i32, "floor({} + 0.5)", f[i]);
                    }
                }
                let points: [f32; 24] = std::array::from_fn(|i| i as f32 * 1.5 - 7.0);
                let [x, y, z] = I::deinterleave3(&points).map(F8Ops::to_array);
                for i in 0..8 {
                    assert_eq!([x[i], y[i], z[i]], [points[3 * i], points[3 * i + 1], points[3 * i + 2]], "point {i}");
                }
            },
        );
    }

    #[test]
    fn baseline_lanes_equal_the_scalar_path_bit_for_bit() {
        lanes_equal_the_scalar_path(Baseline::new());
    }

    #[test]
    fn avx2_lanes_equal_the_scalar_path_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        match Avx2::new() {
            Some(isa) => lanes_equal_the_scalar_path(isa),
            None => eprintln!("this CPU has no AVX2 and FMA: the AVX2 lanes are not tested here"),
        }
    }

    #[test]
    fn the_environment_names_a_path_or_an_error() {
        assert_eq!(Cpu::choose(Some("baseline")), Ok(Cpu::Baseline));
        assert_eq!(Cpu::choose(Some(" baseline ")), Ok(Cpu::Baseline));
        let fastest = if Cpu::detect_avx2() { Cpu::Avx2 } else { Cpu::Baseline };
        assert_eq!(Cpu::choose(None), Ok(fastest));
        assert_eq!(Cpu::choose(Some("auto")), Ok(fastest));
        assert_eq!(Cpu::choose(Some("avx2")).is_ok(), Cpu::detect_avx2());
        let err = Cpu::choose(Some("sse9")).unwrap_err();
        assert!(err.contains("GLINT_CPU") && err.contains("sse9"), "{err}");
    }
}
