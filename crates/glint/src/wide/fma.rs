//! An exact fused multiply-add for CPUs without the FMA instruction.
//!
//! `f32::mul_add` without FMA hardware is a call to the C library's `fmaf`
//! per lane, which made the SSE2 build's Phong lighting 8x slower than
//! AVX2's. The same correctly rounded result comes from f64 arithmetic that
//! SSE2 does two lanes at a time:
//!
//! 1. `p = a * b` in f64 is exact (24 + 24 significant bits fit in 53).
//! 2. `s = p + c` rounded to nearest in f64, and its error `e` exactly, by
//!    Knuth's TwoSum (six additions, exact without overflow, which f32
//!    inputs cannot reach in f64).
//! 3. Round to odd: where `e != 0` and `s` is even (last significand bit
//!    clear), replace `s` by its neighbour towards the exact sum, which is
//!    odd. `s` is then the exact sum rounded to odd at 53 bits.
//! 4. Round `s` to f32 (to nearest, ties to even).
//!
//! Rounding to odd at p' >= 2 p + 2 bits and then to nearest at p bits is
//! rounding to nearest once (Boldo and Melquiond, "Emulation of FMA and
//! correctly rounded sums: proved algorithms using rounding to odd", IEEE
//! Trans. Computers 57(4), 2008): 53 >= 2 * 24 + 2. An odd result is never
//! a tie at 24 bits, and it lies on the same side of every 24-bit tie as
//! the exact sum, which plain double rounding (steps 1, 2, 4) gets wrong
//! when the f64 rounding lands exactly on a tie. f32 subnormal results are
//! coarser still, so the argument holds for them too; the f64 values
//! involved are never subnormal (|p| >= 2^-298 where nonzero).
//!
//! Zero signs follow from f64 addition's (`-0 + -0 = -0`, exact cancellation
//! gives +0), as IEEE 754 specifies for fma. Infinities and NaN make `e` NaN,
//! which the ordered compares below read as "exact", so `s` passes through.
//! A NaN result is a NaN (its payload may differ from the FMA instruction's,
//! which no picture can show: colours are clamped before they are stored).
//!
//! The tests compare both functions here against `f32::mul_add` bit for
//! bit, over random bit patterns and constructed ties.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// `a * b + c` rounded once, from f64 arithmetic (the module docs say why
/// this is exact).
#[inline(always)]
pub fn mul_add_f32(a: f32, b: f32, c: f32) -> f32 {
    let p = a as f64 * b as f64;
    let s = p + c as f64;
    let bb = s - p;
    let e = (p - (s - bb)) + (c as f64 - bb);
    // `s * e` is nonzero exactly where `e` is (s is never 0 then; the
    // product neither overflows nor underflows), negative where the exact
    // sum lies towards zero from `s`, and NaN (every compare false) where
    // an input is infinite or NaN.
    let se = s * e;
    let s = if se.abs() > 0.0 {
        let toward_zero = (se < 0.0) as u64;
        f64::from_bits(s.to_bits().wrapping_sub(toward_zero) | 1)
    } else {
        s
    };
    s as f32
}

/// Four lanes of [`mul_add_f32`] in SSE2 (part of every x86-64 CPU).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn mul_add_x4(a: __m128, b: __m128, c: __m128) -> __m128 {
    // SAFETY: SSE2 is part of x86-64, so these intrinsics are available on
    // every CPU this code can run on.
    unsafe {
        let half = |a: __m128, b: __m128, c: __m128| -> __m128 {
            let (a, b, c) = (_mm_cvtps_pd(a), _mm_cvtps_pd(b), _mm_cvtps_pd(c));
            let p = _mm_mul_pd(a, b);
            let s = _mm_add_pd(p, c);
            let bb = _mm_sub_pd(s, p);
            let e = _mm_add_pd(_mm_sub_pd(p, _mm_sub_pd(s, bb)), _mm_sub_pd(c, bb));
            let se = _mm_mul_pd(s, e);
            let zero = _mm_setzero_pd();
            let toward_zero = _mm_castpd_si128(_mm_cmplt_pd(se, zero));
            let inexact = _mm_castpd_si128(_mm_or_pd(_mm_cmplt_pd(se, zero), _mm_cmpgt_pd(se, zero)));
            let s_bits = _mm_castpd_si128(s);
            // All ones is -1 as an i64: subtract one where towards zero.
            let odd = _mm_or_si128(_mm_add_epi64(s_bits, toward_zero), _mm_set1_epi64x(1));
            let bits = _mm_or_si128(_mm_and_si128(inexact, odd), _mm_andnot_si128(inexact, s_bits));
            _mm_cvtpd_ps(_mm_castsi128_pd(bits))
        };
        let lo = half(a, b, c);
        // Lanes 2 and 3 moved down to 0 and 1.
        let hi = half(_mm_movehl_ps(a, a), _mm_movehl_ps(b, b), _mm_movehl_ps(c, c));
        _mm_movelh_ps(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane tests' generator, with this module's draws.
    use crate::wide::TestRng as Rng;
    impl Rng {
        fn bits(&mut self) -> f32 {
            f32::from_bits(self.next() as u32)
        }
        /// A value with a random significand and sign and exponent `e`
        /// (unbiased, normal range).
        fn with_exponent(&mut self, e: i32) -> f32 {
            let r = self.next() as u32;
            f32::from_bits((r & 0x8000_0000) | (((e + 127) as u32) << 23) | (r & 0x007f_ffff))
        }
    }

    /// Both emulations against the correctly rounded `f32::mul_add` (the
    /// FMA instruction, or the C library's `fmaf`), bit for bit; NaN
    /// results need only both be NaN.
    fn check(cases: &[[f32; 3]]) {
        for chunk in cases.chunks(4) {
            let lane = |k: usize| std::array::from_fn::<f32, 4, _>(|i| chunk[i.min(chunk.len() - 1)][k]);
            #[cfg(target_arch = "x86_64")]
            let simd: [f32; 4] = {
                // SAFETY: SSE2 is part of x86-64; the loads read 4 floats.
                let load = |v: [f32; 4]| unsafe { _mm_loadu_ps(v.as_ptr()) };
                bytemuck::cast(mul_add_x4(load(lane(0)), load(lane(1)), load(lane(2))))
            };
            for (i, &[a, b, c]) in chunk.iter().enumerate() {
                let want = a.mul_add(b, c);
                let scalar = mul_add_f32(a, b, c);
                #[cfg(not(target_arch = "x86_64"))]
                let simd = [scalar; 4];
                for (name, got) in [("scalar", scalar), ("sse2", simd[i])] {
                    assert!(
                        got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                        "{name}: fma({a:e} [{:#x}], {b:e} [{:#x}], {c:e} [{:#x}]) = {got:e} [{:#x}], want {want:e} [{:#x}]",
                        a.to_bits(),
                        b.to_bits(),
                        c.to_bits(),
                        got.to_bits(),
                        want.to_bits()
                    );
                }
            }
        }
    }

    #[test]
    fn edge_values_in_every_combination() {
        let edges = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::from_bits(0x007f_ffff),
            f32::MAX,
            -f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::EPSILON,
            1.0 + f32::EPSILON,
            1.0 - f32::EPSILON / 2.0,
            0.5,
            3.0,
            1e-20,
            1e20,
            f32::from_bits(0x3f80_0001),
            f32::from_bits(0x3fff_ffff),
        ];
        let mut cases = Vec::new();
        for &a in &edges {
            for &b in &edges {
                for &c in &edges {
                    cases.push([a, b, c]);
                }
            }
        }
        check(&cases);
    }

    #[test]
    fn random_bit_patterns() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let cases: Vec<[f32; 3]> = (0..400_000).map(|_| [rng.bits(), rng.bits(), rng.bits()]).collect();
        check(&cases);
    }

    /// Products and addends of nearby magnitudes (cancellation) and of
    /// magnitudes 20 to 30 binades apart (the product's bits fall around
    /// the addend's last place), and products that underflow to subnormal
    /// f32 results.
    #[test]
    fn random_values_where_rounding_is_delicate() {
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let mut cases = Vec::new();
        for _ in 0..400_000 {
            let (ea, eb) = ((rng.next() % 80) as i32 - 40, (rng.next() % 80) as i32 - 40);
            let gap = (rng.next() % 34) as i32 - 2;
            let (a, b) = (rng.with_exponent(ea), rng.with_exponent(eb));
            let ec = (ea + eb + gap).clamp(-126, 127);
            cases.push([a, b, rng.with_exponent(ec)]);
            // A product near the bottom of the range, plus a tiny addend.
            let (ta, tb) = ((rng.next() % 30) as i32 - 75, (rng.next() % 30) as i32 - 75);
            let tiny = f32::from_bits(rng.next() as u32 & 0x807f_ffff);
            cases.push([rng.with_exponent(ta), rng.with_exponent(tb), tiny]);
        }
        check(&cases);
    }

    /// `(1 + k u)(1 - k u) = 1 - k^2 u^2` (u = 2^-23), scaled to half an
    /// f32 ulp of an odd addend: the exact sum lies just below a tie, and
    /// f64 rounds it onto the tie, so rounding f64 to f32 once more goes
    /// the wrong way (up, to the even neighbour). These are the cases
    /// round-to-odd exists for: the test shows that plain double rounding
    /// fails them, so that it would catch an emulation without step 3.
    #[test]
    fn sums_just_off_a_tie_that_plain_double_rounding_gets_wrong() {
        let mut rng = Rng(0x0123_4567_89ab_cdef);
        let mut cases = Vec::new();
        let mut naive_wrong = 0;
        for _ in 0..20_000 {
            // k^2 u^2 stays below half an f64 ulp of the sum, so f64 rounds
            // onto the tie.
            let k = 1 + (rng.next() % 256) as i32;
            let ec = (rng.next() % 200) as i32 - 80;
            // An odd significand, so the tie rounds away from it.
            let c = f32::from_bits(rng.with_exponent(ec).to_bits() | 1);
            let half_ulp = 2f64.powi(ec - 24) as f32;
            let a = (1.0 + k as f32 * f32::EPSILON) * half_ulp;
            let b = 1.0 - k as f32 * f32::EPSILON;
            for (a, b) in [(a, b), (-a, b), (a, -b)] {
                let naive = (a as f64 * b as f64 + c as f64) as f32;
                naive_wrong += (naive.to_bits() != a.mul_add(b, c).to_bits()) as u32;
                cases.push([a, b, c]);
            }
        }
        assert!(naive_wrong as usize > cases.len() * 9 / 10, "only {naive_wrong} cases defeat plain double rounding");
        check(&cases);
    }
}
