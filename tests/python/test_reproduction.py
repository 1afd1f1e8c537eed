"""The paper-reproduction sweep machinery (scripts/fwsweep.py, scripts/reproduce_paper.py)
on a few cases with the real FMU: steady-state detection, stick fraction, peak/trough
classification, parallel execution, rejected parameter sets."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import fwsweep as fw  # noqa: E402
from fwtools import PiecewiseExact, Reference  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def _fmu(fmu_path):
    """fmu_path (conftest) fails clearly when the FMU has not been built."""
    assert Path(fw.FMU_PATH) == Path(fmu_path)


def case(f, A=0.015, **extra):
    return dict(excitation_frequency=f, excitation_amplitude=A, **extra)


# -- the classifier on synthetic periods (no FMU) -------------------------------------

def test_classify_synthetic():
    t = np.linspace(0, 1, 400, endpoint=False)
    y = np.cos(2 * np.pi * t)
    assert fw.classify(y, np.zeros_like(t, bool)) == "none"
    assert fw.classify(y, np.ones_like(t, bool)) == "permanent"
    peak = (t < 0.05) | (t > 0.95)  # wraps around the period's ends
    trough = abs(t - 0.5) < 0.05
    assert fw.classify(y, peak) == "peak"
    assert fw.classify(y, trough) == "trough"
    assert fw.classify(y, peak | trough) == "both"
    assert fw._n_intervals_cyclic(peak) == 1
    assert fw._n_intervals_cyclic(peak | trough) == 2
    assert fw.stick_intervals(t, trough)[0][0] == pytest.approx(0.4525, abs=3e-3)


# -- steady states with the real FMU --------------------------------------------------

def test_permanent_stick_at_2hz():
    r = fw.steady_state(case(2.0), samples=200)
    assert r["converged"]
    assert r["stick_fraction"] == 1.0
    assert r["pattern"] == "permanent"
    assert r["rms"] < 1e-12  # frozen: no motion about the mean
    assert not r["contact_lost"]


def test_no_stick_at_12hz():
    r = fw.steady_state(case(12.0), samples=200)
    assert r["converged"] and r["max_dy"] < 1e-9
    assert r["stick_fraction"] == 0.0
    assert r["pattern"] == "none"
    assert r["contact_lost"]  # 15 mm / 12 Hz: the normal forces turn negative


def test_steady_state_at_7hz_is_the_independent_piecewise_exact_solution():
    """The sweep's steady state at 7 Hz against fwtools.PiecewiseExact (closed-form slides,
    band rule, written from docs/model.md) run from rest over the same periods: the 500
    samples of the last period agree to rounding, and so do the statistics derived from
    them; the exact time mean and stick fraction of that period are the chain's integrals."""
    r = fw.steady_state(case(7.0), samples=500)
    assert r["converged"]
    assert r["max_dy"] < 1e-9  # the sweep's own criterion
    # regression bound: 20 periods measured (commit cfd4a0d, 2026-12-16, `pytest -s
    # tests/python/test_reproduction.py -k steady_state_at_7hz`)
    assert r["periods"] < 60
    T, k = 1 / 7.0, r["periods"]
    times = r["period"]["time"] + (k - 1) * T  # the sampled period is [(k - 1) T, k T]
    chain = PiecewiseExact(Reference(), amplitude=0.015, frequency=7.0)
    pieces, _ = chain.run(k * T + 1e-9, 0.0)
    y = chain.displacement(pieces, times)
    dy = float(np.max(np.abs(y - r["period"]["bolster_displacement"])))
    mean, stuck = chain.mean_and_stick_time(pieces, (k - 1) * T, k * T)
    intervals = sum(1 for mode, a, b, _ in pieces if mode == 0 and b > (k - 1) * T and a < k * T)
    print(f"\n7 Hz steady state after {k} periods: max |Y_b - chain| = {dy:.1e} m; time mean "
          f"{mean * 1e3:.9f} mm (sampled {r['mean'] * 1e3:.9f} mm), stick fraction "
          f"{stuck / T:.6f} (sampled {r['stick_fraction']}), {intervals} stick intervals")
    assert dy <= 1e-14
    assert np.array_equal(chain.sticking(pieces, times), r["period"]["sticking"])
    assert r["mean"] == pytest.approx(np.mean(y), abs=1e-15)
    # the 500-point mean of the periodic motion is its time mean to 4e-13 m (measured)
    assert r["mean"] == pytest.approx(mean, abs=1e-11)
    assert r["stick_fraction"] == pytest.approx(stuck / T, abs=2 / 500)  # 1 sample per end
    assert r["stick_intervals_per_period"] == intervals == 2  # stick, short slide down, stick


@pytest.mark.parametrize("f, pattern", [(5.0, "both"), (7.0, "trough")])
def test_peak_trough_classifier(f, pattern):
    r = fw.steady_state(case(f), samples=500)
    assert r["converged"]
    assert r["pattern"] == pattern


def test_not_converged_is_reported():
    # 10 Hz needs about 116 periods from rest; a cap of 20 must say "not converged"
    r = fw.steady_state(case(10.0), samples=100, max_periods=20)
    assert not r["converged"]
    assert r["periods"] == 20
    assert r["max_dy"] > 1e-9


def test_rejected_parameters_give_an_error_entry():
    r = fw.steady_state(case(7.0, wedge_angle=math.radians(20),
                             friction_coefficient_wedge_side_frame=0.5,
                             friction_coefficient_wedge_bolster=0.5))
    assert "error" in r and not r["converged"]
    assert "wedge_angle" in r["error"]


def test_parallel_matches_sequential():
    grid = [(("g", A, f), "steady_state", {"params": case(f, A), "samples": 100})
            for A in (0.005, 0.015) for f in (5.0, 9.0)]
    par = fw.run_tasks(grid, processes=2, label="test cases")
    seq = fw.run_tasks(grid, processes=1, label="test cases")
    assert set(par) == set(seq) == {k for k, _, _ in grid}
    for k in seq:
        for name in ("stick_fraction", "pattern", "periods", "mean", "rms"):
            assert par[k][name] == seq[k][name], (k, name)


def galerkin_harmonic_balance(a, psi, laws, omega0):
    """The first-order harmonic balance of y'' + f+- y + h+- + l+-(1 - a psi^2 cos psi tau)
    = 0 solved numerically, not from eq 19: y = Y cos(phi), phi = psi tau + theta, the down
    law on phi in (0, pi) (y' < 0), the up law on (pi, 2 pi); the residual's projections on
    cos(phi) and sin(phi) (Gauss-Legendre, 24 nodes on each half, exact for these
    trigonometric integrands) are set to zero (scipy's fsolve, then Newton). Returns (Y, theta)."""
    from scipy.optimize import fsolve

    coeff = {d: law.nondimensional(omega0) for d, law in laws.items()}
    x, w = np.polynomial.legendre.leggauss(24)
    halves = [(-1, 0.5 * np.pi * (x + 1), 0.5 * np.pi * w),
              (1, np.pi + 0.5 * np.pi * (x + 1), 0.5 * np.pi * w)]

    def projections(unknowns):
        y, theta = unknowns
        out = np.zeros(2)
        for d, phi, wt in halves:
            f, h, l = coeff[d]
            res = ((f - psi ** 2) * y * np.cos(phi) + h
                   + l * (1 - a * psi ** 2 * np.cos(phi - theta)))
            out += [np.sum(wt * res * np.cos(phi)), np.sum(wt * res * np.sin(phi))]
        return out

    lsum = coeff[1][2] + coeff[-1][2]
    fsum = coeff[1][0] + coeff[-1][0]
    below = 2 * psi ** 2 < fsum
    guess = [abs(a * psi ** 2 * lsum / (fsum - 2 * psi ** 2)), 0.0 if below else math.pi]
    sol = fsolve(projections, guess)
    for _ in range(3):  # Newton polish to rounding (fsolve stops at 1.5e-8 relative)
        jac = np.column_stack([(projections(sol + e) - projections(sol - e)) / 2e-7
                               for e in np.eye(2) * 1e-7])
        sol = sol - np.linalg.solve(jac, projections(sol))
    assert np.max(np.abs(projections(sol))) < 1e-12  # solved to rounding
    return float(sol[0]), float(sol[1])


def test_harmonic_balance_is_the_independent_galerkin_solution():
    """The FMU's harmonic_balance_* outputs against the Galerkin equations solved numerically
    here, with coefficients from fwtools.SlidingLaw (docs/model.md §2), below and above the
    resonance: amplitude Y g/omega0^2, phase theta (mod 2 pi) and the eq 22 isolation rate
    20 log10(Y/(a psi^2)) of y_rms = Y/sqrt 2."""
    ref = Reference()
    laws = {d: ref.sliding_law(d) for d in (1, -1)}
    g = ref.p["gravity"]
    for f in (5.0, 9.0, 18.0):
        c = fw.calculated(case(f))
        a, psi = fw.nondimensional(case(f))
        y, theta = galerkin_harmonic_balance(a, psi, laws, ref.omega0)
        assert y > 0
        amp, iso = y * g / ref.omega0 ** 2, 20 * math.log10(y / (a * psi ** 2))
        print(f"\n{f} Hz: Galerkin amplitude {amp * 1e3:.9f} mm, phase {theta:.9f} rad, "
              f"isolation rate {iso:.9f} dB")
        assert c["harmonic_balance_amplitude"] == pytest.approx(amp, rel=1e-10)
        assert c["harmonic_balance_isolation_rate"] == pytest.approx(iso, abs=1e-9)
        assert math.cos(c["harmonic_balance_phase"]) == pytest.approx(math.cos(theta), abs=1e-10)
        assert math.sin(c["harmonic_balance_phase"]) == pytest.approx(math.sin(theta), abs=1e-10)
        if f == 5.0:  # the example quoted in docs/model.md §5
            assert (round(amp * 1e3, 5), round(theta, 6), round(iso, 5)) \
                == (1.55324, -0.543039, -2.33154)


def test_reproduce_paper_eq19_is_the_fmu_harmonic_balance():
    """scripts/reproduce_paper.py's eq 19 (from the FMU's coefficients) gives the FMU's
    harmonic_balance_isolation_rate."""
    import reproduce_paper as rp

    for f in (5.0, 9.0, 18.0):
        r = fw.steady_state(case(f), samples=50, max_periods=3)
        _, ts = rp.hb_eq19(r["psi"], r["a"], r)
        assert ts == pytest.approx(r["harmonic_balance_isolation_rate"], abs=1e-9)


def test_time_series_shapes_and_start():
    s = fw.simulate(case(7.0), t_end=0.1, dt=1e-3)
    assert len(s["time"]) == 101
    assert s["time"][0] == 0.0 and s["time"][-1] == pytest.approx(0.1)
    assert s["bolster_displacement"][0] == 0.0
    assert s["sticking"].dtype == bool
