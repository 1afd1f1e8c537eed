//! sin and cos of one argument together, without a libm call: Cody–Waite reduction by π/2
//! in three 33-bit parts (exact products for |x| ≤ 1e5) and the minimax kernels of fdlibm on
//! [-π/4, π/4] (each below 1 ulp there); the quadrant is applied without branches. Within
//! 1–2 ulp of the platform libm (tested). Other arguments (|x| > 1e5, ±∞, NaN) go to the libm.

use super::pair::F2;

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 = P1 + P2 + P3 + P3T, P1..P3 with 33 significant bits each (fdlibm's pio2_1, pio2_2,
// pio2_3, pio2_3t), so that k·P1, k·P2, k·P3 are exact for |k| < 2^20.
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const P3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const P3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);

// fdlibm __kernel_sin (the same doubles, 0xBFC5555555555549 ... 0x3DE5D93A5ACFD57C): sin r = r + r³ (S1 + r² (S2 + ... + r² S6)) on [-π/4, π/4].
const S1: f64 = -0.166_666_666_666_666_32;
const S2: f64 = 0.008_333_333_333_322_49;
const S3: f64 = -0.000_198_412_698_298_579_5;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;
// fdlibm __kernel_cos (0x3FA555555555554C ... 0xBDA8FAE9BE8838D4): cos r = 1 - r²/2 + r⁴ (C1 + r² (C2 + ... + r² C6)).
const C1: f64 = 0.041_666_666_666_666_6;
const C2: f64 = -0.001_388_888_888_887_411;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// Largest |x| reduced here; beyond, the libm (its reduction is exact for any argument).
const LIMIT: f64 = 1e5;

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= LIMIT {
        let (s, c) = reduced2(F2::splat(x));
        (s.lo(), c.lo())
    } else {
        x.sin_cos()
    }
}

/// ((sin x0, cos x0), (sin x1, cos x1)) of two arguments at once: the operations of
/// [`sin_cos`] on both lanes of one vector (the same doubles).
#[inline]
pub fn sin_cos2(x0: f64, x1: f64) -> ((f64, f64), (f64, f64)) {
    if x0.abs() <= LIMIT && x1.abs() <= LIMIT {
        let (s, c) = reduced2(F2::new(x0, x1));
        ((s.lo(), c.lo()), (s.hi(), c.hi()))
    } else {
        (sin_cos(x0), sin_cos(x1))
    }
}

/// Reduction, kernels and quadrant, lane by lane (each lane the scalar IEEE operations).
#[inline(always)]
fn reduced2(x: F2) -> (F2, F2) {
    let c = F2::splat;
    let shifted = x * c(FRAC_2_PI) + c(SHIFTER);
    let k = shifted - c(SHIFTER);
    // x - k·P1 is exact (Sterbenz); the later parts are exact products.
    let r = ((x - k * c(P1)) - k * c(P2)) - k * c(P3) - k * c(P3T);
    let z = r * r;
    let v = z * r;
    let z2 = z * z;
    let sr = (c(S2) + z * c(S3)) + z2 * ((c(S4) + z * c(S5)) + z2 * c(S6));
    let s = r + v * (c(S1) + z * sr);
    let cr = z2 * ((c(C1) + z * c(C2)) + z2 * ((c(C3) + z * c(C4)) + z2 * (c(C5) + z * c(C6))));
    let hz = c(0.5) * z;
    let w = c(1.0) - hz;
    let co = w + (((c(1.0) - w) - hz) + cr);
    // The low bits of the shifted value are k mod 4 (the shifter is a multiple of 4).
    let (sin_sign, cos_sign, swap) = shifted.quadrant_masks();
    (
        F2::select(swap, co, s).xor(sin_sign),
        F2::select(swap, s, co).xor(cos_sign),
    )
}

/// k = x·2/π rounded to nearest by adding and subtracting 1.5·2^52 (exact for |x·2/π| < 2^51).
const SHIFTER: f64 = 6_755_399_441_055_744.0;

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Largest |fast - libm| over a sweep, in units of the f64 epsilon.
    fn worst_over(from: f64, to: f64, step: f64) -> f64 {
        let mut worst: f64 = 0.0;
        let mut x = from;
        while x < to {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x += step;
        }
        worst / f64::EPSILON
    }

    #[test]
    fn matches_libm_to_an_ulp() {
        assert!(worst_over(-2000.0, 2000.0, 0.001_234_567_89) <= 1.0);
        assert!(worst_over(-1e5, 1e5, 0.987_654_321) <= 1.0);
        assert!(worst_over(-1.0, 1.0, 1.234_567e-6) <= 1.0);
    }

    #[test]
    fn near_multiples_of_half_pi() {
        for k in -64..=64 {
            let x0 = f64::from(k) * std::f64::consts::FRAC_PI_2;
            let mut x = x0;
            for _ in 0..20 {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert!((s - s0).abs() <= f64::EPSILON, "sin {x:e}: {s:e} vs {s0:e}");
                assert!((c - c0).abs() <= f64::EPSILON, "cos {x:e}: {c:e} vs {c0:e}");
                x = x.next_up();
            }
        }
    }

    #[test]
    fn small_arguments_keep_relative_accuracy() {
        for &x in &[1e-300, 1e-20, 1e-8, 1e-3, 0.3, 0.78] {
            for x in [x, -x] {
                let (s, c) = sin_cos(x);
                assert!(
                    (s - x.sin()).abs() <= f64::EPSILON * x.sin().abs(),
                    "sin {x}"
                );
                assert!((c - x.cos()).abs() <= f64::EPSILON, "cos {x}");
            }
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn two_lanes_are_the_scalar_results() {
        let mut x = -3000.0;
        while x < 3000.0 {
            let y = 0.37 * x - 11.0;
            let (a, b) = super::sin_cos2(x, y);
            for (got, want) in [(a, sin_cos(x)), (b, sin_cos(y))] {
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "sin {x}");
                assert_eq!(got.1.to_bits(), want.1.to_bits(), "cos {x}");
            }
            x += 0.012_345_678_9;
        }
        let big = super::sin_cos2(2e5, 0.5);
        assert_eq!(big, (2e5_f64.sin_cos(), sin_cos(0.5)));
        assert!(super::sin_cos2(f64::NAN, 1.0).0 .0.is_nan());
    }

    #[test]
    fn large_and_special_arguments_fall_back() {
        assert_eq!(sin_cos(1e7), 1e7_f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
    }
}
