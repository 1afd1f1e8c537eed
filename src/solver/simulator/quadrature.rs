//! Gauss–Legendre quadrature of the statistics where they have no closed form.

use super::*;

/// Gauss–Legendre 6-point nodes and weights on [-1, 1].
pub(super) const GL6: [(f64, f64); 6] = [
    (-0.932_469_514_203_152, 0.171_324_492_379_170_35),
    (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (-0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (0.932_469_514_203_152, 0.171_324_492_379_170_35),
];

/// Gauss–Legendre 4-point nodes and weights on [-1, 1].
pub(super) const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_85),
];

/// Friction energy, ∫Y_b and ∫Y_b² over the local times [s0, s0 + len] of a slide, by
/// Gauss–Legendre quadrature: 4 points when the piece spans ≤ 0.1 rad of the fastest
/// frequency in the integrand (Ω + ν), else 6 points per sub-interval of ≤ 1 rad (relative
/// quadrature error below 1e-14 either way).
#[allow(clippy::too_many_arguments)]
pub(super) fn slide_integrals(
    law: &[f64; 4],
    seg: &SlideSegment,
    acc: &Signal,
    force: &Signal,
    g: f64,
    s0: f64,
    len: f64,
    caches: &mut [super::TrigCache; 6],
) -> (f64, f64, f64) {
    if len <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let fastest = seg.omega2.sqrt() + acc.omega.abs();
    let span = len * fastest;
    let (nodes, subs): (&[(f64, f64)], usize) = if span <= 0.1 {
        (&GL4, 1)
    } else {
        (&GL6, (span.ceil() as usize).clamp(1, 1 << 20))
    };
    let width = len / subs as f64;
    let (mut e, mut iy, mut iy2) = (0.0, 0.0, 0.0);
    for k in 0..subs {
        let mid = s0 + (k as f64 + 0.5) * width;
        for (&(x, w), cache) in nodes.iter().zip(caches.iter_mut()) {
            let s = mid + 0.5 * width * x;
            // On a uniform grid each node moves by the step: its sines and cosines rotate.
            let mo = if subs == 1 {
                seg.motion_cached(cache, s)
            } else {
                seg.motion(s)
            };
            let q = g + base_acceleration_at(acc, seg, s, &mo)[0];
            let p = mo.v.abs() * ModeCoefficients::eval(law, mo.y, q, force.value(s));
            e += w * p;
            iy += w * mo.y;
            iy2 += w * mo.y * mo.y;
        }
    }
    let half = 0.5 * width;
    (half * e, half * iy, half * iy2)
}
