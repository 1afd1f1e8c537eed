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


def test_steady_state_converges_at_7hz():
    r = fw.steady_state(case(7.0), samples=500)
    assert r["converged"]
    assert r["max_dy"] < 1e-9
    assert r["periods"] < 60
    assert 0.10 < r["stick_fraction"] < 0.15
    assert r["stick_intervals_per_period"] == 2  # stick, short slide down, stick
    # the static offset HB ignores (docs/model.md §5 quotes -1.09 mm over 2 s from rest)
    assert r["mean"] == pytest.approx(-1.06e-3, abs=0.02e-3)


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


def test_harmonic_balance_eq19_matches_fmu():
    import reproduce_paper as rp

    for f in (5.0, 9.0, 18.0):
        r = fw.steady_state(case(f), samples=50, max_periods=3)
        _, ts = rp.hb_eq19(r["psi"], r["a"], r)
        assert ts == pytest.approx(r["harmonic_balance_isolation_rate"], abs=1e-9)
    c = fw.calculated(case(5.0))
    assert c["harmonic_balance_isolation_rate"] == pytest.approx(-2.33154, abs=1e-5)
    assert c["harmonic_balance_amplitude"] == pytest.approx(1.55324e-3, abs=1e-8)


def test_time_series_shapes_and_start():
    s = fw.simulate(case(7.0), t_end=0.1, dt=1e-3)
    assert len(s["time"]) == 101
    assert s["time"][0] == 0.0 and s["time"][-1] == pytest.approx(0.1)
    assert s["bolster_displacement"][0] == 0.0
    assert s["sticking"].dtype == bool
