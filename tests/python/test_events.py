"""Event times through the FMU (fmpy, the ``logEvents`` messages with their 15 decimals)
against closed forms derived here, independently of the FMU's code:

* without friction the bolster is a linear oscillator (Lagrange, fwtools.Reference): its
  velocity zeros are the multiples of the half period pi/omega;
* with friction and constant inputs each slide from rest is a half cosine of its own mode
  (omega_up or omega_down from the sliding laws of docs/model.md §2, fwtools.SlidingLaw),
  and the paper's band rule (docs/model.md §6) decides at each velocity zero whether the
  bolster reverses or sticks;
* with the internal excitation a stick ends where a band bound (harmonic in t) meets the
  frozen position, in closed form with arccos, and the slide from rest that follows is a
  closed form whose first velocity zero is found by brentq + Newton on it
  (fwtools.PiecewiseExact).

Tolerances. The FMU locates every event to ROOT_TOLERANCE = 1e-14 s (src/solver/events.rs);
the messages print 15 decimals (5e-16 s) and the references are good to a few 1e-16 s. An
event that starts from an event's state inherits that event's error once (a stick exit does
not: it depends only on the frozen position, which a velocity zero fixes to second order), so
each time is within 2 x 1e-14 s + 1e-15 s: the tests allow EVENT_TOL = 5e-14 s. Where every
half period starts from the previous velocity zero (free vibration) the errors add up like a
sum of n terms, and the tests check the increments to EVENT_TOL and the absolute times to
1e-12 s. Measured (commit cfd4a0d, 2026-12-16): at most 7e-15 s (at t near 10 s, where
ulp(8 s) = 1.8e-15 s).
A root tolerance of 1e-9 s would allow errors 2e4 times EVENT_TOL.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwtools import FRICTIONLESS, PiecewiseExact, Reference

#: Allowed |t_FMU - t_exact| of one event [s] (module docstring).
EVENT_TOL = 5e-14
#: The messages print Y_b with 10 significant digits.
PRINTED_REL = 6e-10


def logged_run(new_slave, t_end, h=1e-3, **parameters):
    """A fresh instance with logEvents on, stepped to ``t_end``; returns its events."""
    s = new_slave(logging_on=True)
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.init(**parameters)
    s.run(t_end, h)
    return s, s.events()


def assert_same_events(fmu, expected, tol=EVENT_TOL):
    """Same sequence of (from, to, kind), times within ``tol``, displacements as printed."""
    assert [e[1:4] for e in fmu] == [e[1:4] for e in expected]
    dt = np.array([a[0] - b[0] for a, b in zip(fmu, expected)])
    worst = float(np.max(np.abs(dt)))
    print(f"\n{len(fmu)} events, max |t_FMU - t_exact| = {worst:.1e} s")
    assert worst <= tol, dt
    for a, b in zip(fmu, expected):
        assert a[4] == pytest.approx(b[4], rel=PRINTED_REL, abs=1e-15), (a, b)
    return worst


def test_reference_sliding_laws_satisfy_the_force_balances_and_match_the_fmu(new_slave):
    """Guards the references below: fwtools.SlidingLaw (docs/model.md §2 closed form) solves
    the three balances written out again, and gives the FMU's calculated parameters."""
    ref = Reference()
    s = new_slave().init()
    for d, name in ((1, "up"), (-1, "down")):
        law = ref.sliding_law(d)
        for y, q, force in ((0.0, 9.81, 0.0), (3e-3, 2.0, 7.0), (-5e-3, 15.0, -4.0)):
            assert np.max(np.abs(law.balance_residuals(y, q, force))) < 1e-12
        f, h, l = law.nondimensional(ref.omega0)
        assert s.get(f"coefficient_f_{name}") == pytest.approx(f, rel=1e-13)
        assert s.get(f"coefficient_h_{name}") == pytest.approx(h, rel=1e-13)
        assert s.get(f"coefficient_l_{name}") == pytest.approx(l, rel=1e-13)


def test_frictionless_velocity_zeros_are_the_multiples_of_the_half_period(new_slave):
    """mu = 0 under constant inputs (F = 5 N, Y_s'' = 2 m/s^2), from rest 2 mm above the
    equilibrium Y*: Y_b = Y* + 2 mm cos(omega t) with omega^2 = (K_b + 2 K_w Gamma^2)/(M_b +
    2 M_w Gamma^2/cos^2 gamma) (Lagrange). The velocity zeros are at k pi/omega, at Y* -+ 2 mm,
    and the slide reverses at each (a band of zero width)."""
    ref = Reference(**FRICTIONLESS)
    force, base = 5.0, 2.0
    ys, d = ref.equilibrium(force, base), 2e-3
    _, events = logged_run(new_slave, 1.0, excitation_source=1, bolster_external_force=force,
                           side_frame_acceleration=base, initial_bolster_displacement=ys + d,
                           **FRICTIONLESS)
    half = math.pi / ref.omega
    n = int(1.0 / half)
    assert n == 31
    expected = [(k * half, "slide down" if k % 2 else "slide up",
                 "slide up" if k % 2 else "slide down", "VelocityZero",
                 ys - d if k % 2 else ys + d) for k in range(1, n + 1)]
    assert_same_events(events, expected, tol=1e-12)
    increments = np.diff([0.0] + [e[0] for e in events])
    assert np.max(np.abs(increments - half)) <= EVENT_TOL


def test_friction_free_vibration_from_rest_follows_the_band_rule(new_slave):
    """Table 1 friction, constant inputs 0, from rest at -20 mm (below the band): slide up,
    half a period of the up law (pi/omega_up, to Y = 2 Y0+ - Y), then down (pi/omega_down,
    to 2 Y0- - Y), ..., until a velocity zero lands in the band [Y0+, Y0-] (docs/model.md §6:
    Y0+- = (-h+- - l+- g)/f+-, the zero-acceleration points of the two laws): stick for good."""
    ref = Reference()
    g = ref.p["gravity"]
    laws = {d: ref.sliding_law(d) for d in (1, -1)}
    centre = {d: (-law.h - law.l * g) / law.f for d, law in laws.items()}
    y0_up, y0_down = centre[1], centre[-1]
    expected, t, y, d = [], 0.0, -0.02, 1
    while d:
        t += math.pi / math.sqrt(laws[d].f)
        y = 2 * centre[d] - y
        nxt = 1 if y < y0_up else -1 if y > y0_down else 0
        name = {1: "slide up", -1: "slide down", 0: "stick"}
        expected.append((t, name[d], name[nxt], "VelocityZero", y))
        d = nxt
    assert len(expected) == 13 and expected[-1][2] == "stick"
    s, events = logged_run(new_slave, 1.0, excitation_source=1, initial_bolster_displacement=-0.02)
    assert_same_events(events, expected, tol=1e-12)
    increments = np.diff([0.0] + [e[0] for e in events])
    assert np.max(np.abs(increments - np.diff([0.0] + [e[0] for e in expected]))) <= EVENT_TOL
    assert s.get("sticking")
    assert s.get("bolster_displacement") == pytest.approx(expected[-1][4], rel=1e-12)


def test_stick_exit_and_slide_from_rest_under_the_internal_excitation(new_slave):
    """15 mm, 5 Hz, at rest inside the band at Y_b = 0.4 mm: stuck at t = 0; the stick ends
    where the down law's acceleration at the frozen position, a-(t) = -f- Y - h- - l-(g - A
    nu^2 cos nu t), reaches 0, i.e. at t = arccos((f- Y + h- + l- g)/(l- A nu^2))/nu; the slide
    down from rest that follows is Y = P/W^2 + C cos nu t + a1 cos W s + b1 sin W s, and its
    velocity zero is found on that closed form. Then stick / slide as the band rule says, for
    1 s (peaks and troughs: 20 events)."""
    ref = Reference()
    A, f, y0 = 0.015, 5.0, 4e-4
    chain = PiecewiseExact(ref, amplitude=A, frequency=f)
    law, nu = ref.sliding_law(-1), 2 * math.pi * f
    first_exit = math.acos((law.f * y0 + law.h + law.l * ref.p["gravity"])
                           / (law.l * A * nu * nu)) / nu
    _, expected = chain.run(1.0, y0)
    assert expected[0][:4] == (first_exit, "stick", "slide down", "StickExit")
    _, events = logged_run(new_slave, 1.0, excitation_amplitude=A, excitation_frequency=f,
                           initial_bolster_displacement=y0)
    assert len(events) == 20
    kinds = {e[3] for e in events}
    assert kinds == {"StickExit", "VelocityZero"}
    assert_same_events(events, expected)


def test_every_event_of_10_s_at_7hz_is_the_independent_chain(new_slave):
    """The default case (15 mm, 7 Hz, from rest at 0) for 10 s: the FMU's 339 events are
    those of the piecewise-exact chain, one by one (the native count asserted in
    tests/physics/paper.rs comes from here)."""
    chain = PiecewiseExact(Reference(), amplitude=0.015, frequency=7.0)
    _, expected = chain.run(10.0, 0.0)
    s, events = logged_run(new_slave, 10.0)
    assert len(expected) == 339
    assert_same_events(events, expected)
    assert s.get("stick_count") == sum(e[2] == "stick" for e in expected)
