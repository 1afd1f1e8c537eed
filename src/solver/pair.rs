//! Two doubles operated on lane by lane (one SSE2 vector on x86_64, else a pair of scalars):
//! the same IEEE operations either way, so the results are bit-identical to scalar code.
//!
//! SAFETY (every `unsafe` block below): the SSE2 intrinsics are only compiled where the
//! target has SSE2 (`cfg(target_feature = "sse2")`, part of the x86_64 baseline); they take
//! and return values, but for `load`/`store`, whose pointers come from a `&[f64; 2]` /
//! `&mut [f64; 2]` (two valid, unaligned-allowed doubles).

use std::ops::{Add, Mul, Sub};

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
use std::arch::x86_64::{
    __m128d, _mm_add_epi64, _mm_add_pd, _mm_and_pd, _mm_and_si128, _mm_andnot_pd, _mm_castpd_si128,
    _mm_castsi128_pd, _mm_cvtsd_f64, _mm_loadu_pd, _mm_mul_pd, _mm_or_pd, _mm_set1_epi64x,
    _mm_set1_pd, _mm_set_pd, _mm_setzero_si128, _mm_slli_epi64, _mm_storeu_pd, _mm_sub_epi64,
    _mm_sub_pd, _mm_unpackhi_pd, _mm_xor_pd,
};

/// `[lo, hi]`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[derive(Clone, Copy)]
pub(crate) struct F2(__m128d);

/// `[lo, hi]`.
#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
#[derive(Clone, Copy)]
pub(crate) struct F2([f64; 2]);

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
impl F2 {
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64) -> Self {
        F2(unsafe { _mm_set_pd(hi, lo) })
    }

    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        F2(unsafe { _mm_set1_pd(x) })
    }

    /// `[a[0], a[1]]` in one load.
    #[inline(always)]
    pub(crate) fn load(a: &[f64; 2]) -> Self {
        F2(unsafe { _mm_loadu_pd(a.as_ptr()) })
    }

    /// Both lanes into `a` in one store.
    #[inline(always)]
    pub(crate) fn store(self, a: &mut [f64; 2]) {
        unsafe { _mm_storeu_pd(a.as_mut_ptr(), self.0) }
    }

    #[inline(always)]
    pub(crate) fn lo(self) -> f64 {
        unsafe { _mm_cvtsd_f64(self.0) }
    }

    #[inline(always)]
    pub(crate) fn hi(self) -> f64 {
        unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
    }

    /// The quadrant signs of a lane whose low two bits (of its IEEE pattern) are `n mod 4`:
    /// `((n & 2) << 62, ((n + 1) & 2) << 62)` as sign masks, and the swap mask `n & 1`
    /// (all ones when odd), as in the scalar [`super::trig`] code.
    #[inline(always)]
    pub(crate) fn quadrant_masks(self) -> (F2, F2, F2) {
        unsafe {
            let n = _mm_castpd_si128(self.0);
            let two = _mm_set1_epi64x(2);
            let one = _mm_set1_epi64x(1);
            let sin_sign = _mm_slli_epi64(_mm_and_si128(n, two), 62);
            let cos_sign = _mm_slli_epi64(_mm_and_si128(_mm_add_epi64(n, one), two), 62);
            let swap = _mm_sub_epi64(_mm_setzero_si128(), _mm_and_si128(n, one));
            (
                F2(_mm_castsi128_pd(sin_sign)),
                F2(_mm_castsi128_pd(cos_sign)),
                F2(_mm_castsi128_pd(swap)),
            )
        }
    }

    /// Lane by lane `mask ? a : b` (mask lanes all ones or all zeros).
    #[inline(always)]
    pub(crate) fn select(mask: F2, a: F2, b: F2) -> F2 {
        F2(unsafe { _mm_or_pd(_mm_and_pd(mask.0, a.0), _mm_andnot_pd(mask.0, b.0)) })
    }

    /// Lane by lane bitwise exclusive or (a sign flip with a sign mask).
    #[inline(always)]
    pub(crate) fn xor(self, mask: F2) -> F2 {
        F2(unsafe { _mm_xor_pd(self.0, mask.0) })
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
impl F2 {
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64) -> Self {
        F2([lo, hi])
    }

    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        F2([x, x])
    }

    /// `[a[0], a[1]]`.
    #[inline(always)]
    pub(crate) fn load(a: &[f64; 2]) -> Self {
        F2(*a)
    }

    /// Both lanes into `a`.
    #[inline(always)]
    pub(crate) fn store(self, a: &mut [f64; 2]) {
        *a = self.0;
    }

    #[inline(always)]
    pub(crate) fn lo(self) -> f64 {
        self.0[0]
    }

    #[inline(always)]
    pub(crate) fn hi(self) -> f64 {
        self.0[1]
    }

    /// See the SSE2 version.
    #[inline(always)]
    pub(crate) fn quadrant_masks(self) -> (F2, F2, F2) {
        let lane = |x: f64| {
            let n = x.to_bits();
            (
                f64::from_bits((n & 2) << 62),
                f64::from_bits((n.wrapping_add(1) & 2) << 62),
                f64::from_bits(0u64.wrapping_sub(n & 1)),
            )
        };
        let (a, b) = (lane(self.0[0]), lane(self.0[1]));
        (F2([a.0, b.0]), F2([a.1, b.1]), F2([a.2, b.2]))
    }

    /// Lane by lane `mask ? a : b` (mask lanes all ones or all zeros).
    #[inline(always)]
    pub(crate) fn select(mask: F2, a: F2, b: F2) -> F2 {
        let pick = |m: f64, x: f64, y: f64| if m.to_bits() != 0 { x } else { y };
        F2([
            pick(mask.0[0], a.0[0], b.0[0]),
            pick(mask.0[1], a.0[1], b.0[1]),
        ])
    }

    /// Lane by lane bitwise exclusive or (a sign flip with a sign mask).
    #[inline(always)]
    pub(crate) fn xor(self, mask: F2) -> F2 {
        let x = |a: f64, m: f64| f64::from_bits(a.to_bits() ^ m.to_bits());
        F2([x(self.0[0], mask.0[0]), x(self.0[1], mask.0[1])])
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt, $intrinsic:ident) => {
        impl $trait for F2 {
            type Output = F2;
            #[inline(always)]
            fn $method(self, other: F2) -> F2 {
                #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
                {
                    F2(unsafe { $intrinsic(self.0, other.0) })
                }
                #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
                {
                    F2([self.0[0] $op other.0[0], self.0[1] $op other.0[1]])
                }
            }
        }
    };
}

lanewise!(Add, add, +, _mm_add_pd);
lanewise!(Sub, sub, -, _mm_sub_pd);
lanewise!(Mul, mul, *, _mm_mul_pd);

#[cfg(test)]
mod tests {
    use super::F2;

    #[test]
    fn lanes_are_the_scalar_operations() {
        use std::hint::black_box;
        let (x0, x1): (f64, f64) = (black_box(0.1), black_box(-3.7));
        let (y0, y1): (f64, f64) = (black_box(1.0 / 3.0), black_box(2.5e-17));
        let (a, b) = (F2::new(x0, x1), F2::new(y0, y1));
        let r = a * b + a - b;
        assert_eq!(r.lo().to_bits(), (x0 * y0 + x0 - y0).to_bits());
        assert_eq!(r.hi().to_bits(), (x1 * y1 + x1 - y1).to_bits());
        assert_eq!(F2::splat(4.0).hi(), 4.0);
        let mut out = [0.0; 2];
        F2::load(&[x0, y1]).store(&mut out);
        assert_eq!(out, [x0, y1]);
    }
}
