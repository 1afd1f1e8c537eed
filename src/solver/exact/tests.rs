//! Unit tests of the closed forms.

use super::*;

/// ∫f over [a, b] by 6-point Gauss–Legendre on `n` panels (the reference quadrature).
fn gauss(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    const X: [f64; 3] = [
        0.238_619_186_083_197,
        0.661_209_386_466_265,
        0.932_469_514_203_152,
    ];
    const W: [f64; 3] = [
        0.467_913_934_572_691,
        0.360_761_573_048_139,
        0.171_324_492_379_170,
    ];
    let h = (b - a) / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let mid = a + (k as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W) {
            sum += w * (f(mid - 0.5 * h * x) + f(mid + 0.5 * h * x));
        }
    }
    0.5 * h * sum
}

#[test]
fn closed_form_statistics_match_quadrature() {
    let mut uniform = crate::solver::test_uniform(0x9e37_79b9_7f4a_7c15_u64);
    let mut checked = 0;
    for case in 0..200 {
        let omega2 = 2000.0 + 20_000.0 * uniform();
        let nu = if case % 5 == 0 {
            0.0
        } else {
            10.0 + 200.0 * uniform()
        };
        let l = 0.5 + uniform();
        let (acc_c, acc_d) = (30.0 * (uniform() - 0.5), 30.0 * (uniform() - 0.5));
        let acc = Signal {
            omega: nu,
            cos_amplitude: if nu > 0.0 { acc_c } else { 0.0 },
            sin_amplitude: if nu > 0.0 { acc_d } else { 0.0 },
            poly: [2.0 * (uniform() - 0.5), 0.0, 0.0, 0.0],
        };
        let force = Signal::constant(1e3 * (uniform() - 0.5));
        let (e, k0) = (1e-4, -9.0 + uniform());
        // r = -l acc + e F + k0, as the simulator's mode forcing.
        let mut r = Signal::combine(-l, &acc, e, &force);
        r.poly[0] += k0;
        let seg = SlideSegment::new(omega2, r, 0.01 * (uniform() - 0.5), 0.2 * (uniform() - 0.5));
        let sign = if uniform() < 0.5 { 1.0 } else { -1.0 };
        let law = [
            1e5 * uniform(),
            50.0 * uniform(),
            0.1 * uniform(),
            10.0 * uniform(),
        ];
        let g = 9.81;
        let Some(stats) = SlideStatistics::new(&seg, &acc, &force, l, &law, g, sign) else {
            continue;
        };
        let (s0, s1) = (0.3 * uniform(), 0.3 * uniform() + 0.05 * uniform());
        let (s0, s1) = (s0.min(s1), s0.max(s1) + 1e-3);
        let angles = |s: f64| angles_at(&seg, &TrigCache::default(), s);
        let m0 = seg.motion(s0);
        let m1 = seg.motion(s1);
        let (ep, iy, iy2) = stats.increments(
            (s0, s1),
            (angles(s0), angles(s1)),
            (m0.y, m0.v),
            (m1.y, m1.v),
        );
        let n = 400;
        let power = |s: f64| {
            let m = seg.motion(s);
            let q = g + acc.value(s);
            sign * m.v * crate::model::ModeCoefficients::eval(&law, m.y, q, force.poly[0])
        };
        let refs = [
            gauss(power, s0, s1, n),
            gauss(|s| seg.motion(s).y, s0, s1, n),
            gauss(|s| seg.motion(s).y.powi(2), s0, s1, n),
        ];
        // Scales: the integrals of the absolute integrands.
        let scales = [
            gauss(|s| power(s).abs(), s0, s1, n),
            gauss(|s| seg.motion(s).y.abs(), s0, s1, n),
            refs[2],
        ];
        for ((got, want), scale) in [ep, iy, iy2].iter().zip(refs).zip(scales) {
            assert!(
                (got - want).abs() <= 1e-11 * scale,
                "case {case}: {got:e} vs quadrature {want:e} (scale {scale:e})"
            );
        }
        checked += 1;
    }
    assert!(checked > 150, "only {checked} cases in the direct form");
}

/// The lower bound of an affine law of the motion (a normal force) never exceeds the law on a
/// dense sample of the segment, and lies within the sum of the amplitudes of its minimum.
#[test]
fn affine_lower_bound_is_below_every_sample() {
    let mut uniform = crate::solver::test_uniform(0x2545_f491_4f6c_dd1d_u64);
    let mut bounded = 0;
    for case in 0..300 {
        let omega2 = 2000.0 + 20_000.0 * uniform();
        let nu = if case % 4 == 0 {
            0.0
        } else {
            10.0 + 200.0 * uniform()
        };
        let l = 0.5 + uniform();
        let acc = Signal {
            omega: nu,
            cos_amplitude: if nu > 0.0 {
                30.0 * (uniform() - 0.5)
            } else {
                0.0
            },
            sin_amplitude: if nu > 0.0 {
                30.0 * (uniform() - 0.5)
            } else {
                0.0
            },
            poly: [2.0 * (uniform() - 0.5), 0.0, 0.0, 0.0],
        };
        let force = Signal::constant(1e3 * (uniform() - 0.5));
        let mut r = Signal::combine(-l, &acc, 1e-4, &force);
        r.poly[0] += -9.0 + uniform();
        let seg = SlideSegment::new(omega2, r, 0.01 * (uniform() - 0.5), 0.2 * (uniform() - 0.5));
        let law = [
            1e5 * (uniform() - 0.5),
            50.0 * (uniform() - 0.5),
            0.1 * (uniform() - 0.5),
            2000.0 * uniform(),
        ];
        let g = 9.81;
        let Some(bound) = seg.affine_lower_bound(&law, g, &acc, &force) else {
            continue;
        };
        bounded += 1;
        let mut least = f64::INFINITY;
        for k in 0..20_000 {
            let s = k as f64 * 1e-4;
            let y = seg.motion(s).y;
            let value = law[0] * y + law[1] * (g + acc.value(s)) + law[2] * force.value(s) + law[3];
            least = least.min(value);
        }
        assert!(
            bound <= least,
            "case {case}: bound {bound} above the samples' {least}"
        );
    }
    assert!(bounded > 200, "{bounded} of 300 segments bounded");
}
