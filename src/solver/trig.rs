//! sin and cos of one argument together: Cody–Waite reduction by π/2 in three parts and
//! Taylor polynomials on [-π/4, π/4] (truncation below 1e-19); a few ulp from the exact
//! values (tested against the platform libm). Arguments beyond ±1e5 go to the libm.

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 = P1 + P2 + P3 + ..., each part with trailing zero bits so that k·Pi is exact.
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_711_166_5e-21;
const P3T: f64 = 8.478_427_660_368_9e-32;

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= 1e5) {
        return x.sin_cos();
    }
    // Round to nearest with the 1.5·2^52 trick (exact for |x·2/π| < 2^51), no libm call.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let k = (x * FRAC_2_PI + SHIFTER) - SHIFTER;
    let r = ((x - k * P1) - k * P2) - k * P3 - k * P3T;
    let r2 = r * r;
    // sin r = r (1 - r²/3! + r⁴/5! - ...), up to r^17; cos r up to r^18.
    let s = r + r
        * r2
        * (-1.0 / 6.0
            + r2 * (1.0 / 120.0
                + r2 * (-1.0 / 5040.0
                    + r2 * (1.0 / 362_880.0
                        + r2 * (-1.0 / 39_916_800.0
                            + r2 * (1.0 / 6_227_020_800.0
                                + r2 * (-1.0 / 1_307_674_368_000.0
                                    + r2 * (1.0 / 355_687_428_096_000.0))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0
                                        + r2 * (-1.0 / 6_402_373_705_728_000.0)))))))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    #[test]
    fn matches_libm_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let mut x = -2000.0_f64;
        while x < 2000.0 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // absolute error relative to 1 (the scale of sin/cos)
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x += 0.012_345_678_9;
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst abs error {worst:e}");
    }

    #[test]
    fn small_arguments_keep_relative_accuracy() {
        for &x in &[1e-300, 1e-20, 1e-8, 1e-3, 0.3, 0.78] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.sin().abs(),
                "sin {x}"
            );
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
        }
    }

    #[test]
    fn large_and_special_arguments_fall_back() {
        assert_eq!(sin_cos(1e7), 1e7_f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
