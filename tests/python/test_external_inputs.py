"""The external-inputs path (``excitation_source = 1``) against independent references:

* the internal harmonic excitation fed back as inputs (side-frame motion and its Taylor
  derivatives at each communication point): the observed convergence order in the
  communication step is k + 1 for input derivatives up to order k;
* the inputs are polynomials over the step (pass-through outputs) and held without derivatives;
* a constant ``bolster_external_force`` without friction: the hand-derived static equilibrium
  (position, contact forces, force on the side frame) and the period of the free oscillation
  about it;
* contact loss under the inputs (``contact_loss_action = 1``): fmi2Discard at the time the
  closed-form slide's normal force reaches zero.

Run with ``pytest -s`` to see the measured orders and numbers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmpy.fmi2 import fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2Terminated

from fwtools import (DEFAULTS, FRICTIONLESS, FMICallException, PiecewiseExact, Reference,
                     Slave, first_root)

A = 0.015  # m, amplitude of Y_s = A cos(w t)
F_EXC = 12.0  # Hz: Table 1 at 15 mm never sticks here (stick_count stays 0)
W = 2 * math.pi * F_EXC
T_END = 0.5  # s, compared span
SAMPLE = 0.02  # s, the fixed comparison times 0, 0.02, ..., 0.5
STEPS = (4e-3, 2e-3, 1e-3, 5e-4)  # communication steps h
INPUTS = ("side_frame_displacement", "side_frame_velocity", "side_frame_acceleration")


def side_frame_jet(t: float, n: int = 6) -> list[float]:
    """d^j/dt^j of Y_s = A cos(w t), j = 0..n-1 (j = 0, 1, 2: the three inputs)."""
    c, s = math.cos(W * t), math.sin(W * t)
    cycle = (c, -s, -c, s)  # d^j/d(wt)^j of cos
    return [A * W ** j * cycle[j % 4] for j in range(n)]


def feed_side_frame(order: int):
    """``before_step``: the three inputs at t_c and, for order k >= 1, their derivatives of
    order 1..k (FMI: the j-th time derivative, not divided by j!), so each input is its
    Taylor polynomial of degree k about t_c over the step; k = 0 is a zero-order hold."""

    def before_step(s, t):
        vrs = [s.vr(n) for n in INPUTS]
        jet = side_frame_jet(t, 3 + order)
        s.fmu.setReal(vrs, jet[:3])
        if order:
            refs, orders, values = [], [], []
            for i, vr in enumerate(vrs):
                for j in range(1, order + 1):
                    refs.append(vr)
                    orders.append(j)
                    values.append(jet[i + j])
            s.fmu.setRealInputDerivatives(refs, orders, values)

    return before_step


@pytest.fixture(scope="module")
def internal_run(unzipdir, model_description):
    """Y_b from the internal excitation (excitation_source = 0), 12 Hz, 15 mm, from rest at
    Y_b = 0; exact and independent of the communication step (README)."""
    s = Slave(unzipdir, model_description, name="internal")
    try:
        s.init(excitation_frequency=F_EXC, excitation_amplitude=A)
        r = s.run(T_END, 1e-3, ["bolster_displacement", "stick_count", "contact_lost"],
                  every=int(round(SAMPLE / 1e-3)))
    finally:
        s.close()
    return r


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_input_taylor_order_k_converges_with_order_k_plus_1(new_slave, internal_run, order):
    """The exact solver integrates the cubic (or lower) input polynomial exactly, so the only
    error is the Taylor truncation of Y_s'' over each step: the remainder
    Y_s^(k+3)(t_c) (t - t_c)^(k+1)/(k+1)! has a nonzero mean over the step, O(h^(k+1)), and
    the (smooth, stick-free) response to it is O(h^(k+1)) globally.

    At 12 Hz / 15 mm the Table 1 suspension slides all the time (no stick, checked), but its
    normal forces turn negative (contact_lost; contact_loss_action = 0 goes on with the same
    equations) -- irrelevant for this numerical comparison of two drives of one model."""
    assert internal_run["stick_count"][-1] == 0, "the reference case must not stick"
    y_ref = internal_run["bolster_displacement"]
    t_ref = internal_run["time"]
    errors, exc_errors = [], []
    for h in STEPS:
        s = new_slave().init(excitation_source=1)
        r = s.run(T_END, h, ["bolster_displacement", "excitation_displacement"],
                  every=int(round(SAMPLE / h)), before_step=feed_side_frame(order))
        np.testing.assert_allclose(r["time"], t_ref, rtol=0, atol=1e-12)
        errors.append(float(np.max(np.abs(r["bolster_displacement"] - y_ref))))
        # the passed-through displacement is the degree-k Taylor polynomial at t_c + h
        exc_errors.append(float(np.max(np.abs(r["excitation_displacement"][1:]
                                              - A * np.cos(W * r["time"][1:])))))
        taylor_bound = A * (W * h) ** (order + 1) / math.factorial(order + 1)
        assert exc_errors[-1] <= taylor_bound * (1 + 1e-9) + 1e-15, (h, exc_errors[-1])

    hs, errs = np.array(STEPS), np.array(errors)
    fitted = float(np.polyfit(np.log(hs), np.log(errs), 1)[0])
    pairwise = np.log2(errs[:-1] / errs[1:])
    report = (f"k = {order}: max |Y_b error| for h = 4, 2, 1, 0.5 ms: "
              + ", ".join(f"{e:.3e}" for e in errors)
              + f" m; fitted order {fitted:.3f}, pairwise "
              + ", ".join(f"{p:.3f}" for p in pairwise))
    print("\n" + report)
    # still far above rounding (1e-17 m level): the fit sees truncation error only
    assert errs[-1] > 1e-12, report
    assert abs(fitted - (order + 1)) <= 0.35, report
    assert np.all(np.diff(errs) < 0), report


def test_inputs_are_polynomials_over_the_step_and_held_without_derivatives(new_slave):
    """Derivatives of order 1..3 make an input x + x' s + x'' s^2/2 + x''' s^3/6 over the
    next step only (visible in the pass-through outputs excitation_*); without derivatives
    the last value set is held."""
    s = new_slave().init(excitation_source=1)
    vrs = [s.vr(n) for n in INPUTS]
    values = [1.0, 2.0, 3.0]
    ders = {1: [10.0, 20.0, 30.0], 2: [100.0, 200.0, 300.0], 3: [1e3, 2e3, 3e3]}
    s.fmu.setReal(vrs, values)
    s.fmu.setRealInputDerivatives(vrs * 3, [1] * 3 + [2] * 3 + [3] * 3,
                                  ders[1] + ders[2] + ders[3])
    h = 0.1
    s.step(h)
    out = s.sample(["excitation_displacement", "excitation_velocity", "excitation_acceleration"])
    expect = [x + d1 * h + d2 * h * h / 2 + d3 * h ** 3 / 6
              for x, d1, d2, d3 in zip(values, ders[1], ders[2], ders[3])]
    np.testing.assert_allclose(list(out.values()), expect, rtol=1e-14)
    s.step(h)  # derivatives were reset by the step; the values set are held
    out = s.sample(["excitation_displacement", "excitation_velocity", "excitation_acceleration"])
    assert list(out.values()) == values


# -- a constant bolster_external_force without friction ---------------------------------------

P = DEFAULTS
MW, MB = P["wedge_mass"], P["bolster_mass"]
KW, KB = P["wedge_spring_stiffness"], P["bolster_spring_stiffness"]
ALPHA, GAMMA_ANGLE = P["wedge_angle"], P["side_frame_angle"]
YW0, YB0, G = P["wedge_spring_offset"], P["bolster_spring_offset"], P["gravity"]
CAPITAL_GAMMA = math.tan(ALPHA) / (math.tan(ALPHA) + math.tan(GAMMA_ANGLE))


def frictionless_equilibrium(force: float):
    """Static equilibrium of the half model for mu_ws = mu_wb = 0, side frame at rest, a
    constant force F on the whole bolster (+ up). Returns (Y_b, N_s, N_b).

    Unknowns Y_b, N_s, N_b (per wedge); Y_w = Gamma Y_b; at rest all accelerations vanish.
    With zero friction coefficients the friction forces vanish, F_s = F_b = 0 (Coulomb:
    |F| <= mu N = 0), so the three balances of docs/model.md §2 become

      wedge x:       N_s cos(gamma) - N_b cos(alpha) = 0
      wedge y:      -N_s sin(gamma) - N_b sin(alpha) - K_w (Gamma Y_b + Y_w0) - M_w g = 0
      half bolster:  N_b sin(alpha) - F_b cos(alpha) - K_b/2 (Y_b + Y_b0) - M_b/2 g + F/2 = 0
                     (F_b = 0).

    Wedge x gives N_s = N_b cos(alpha)/cos(gamma); into wedge y:
      N_b (sin(alpha) + cos(alpha) tan(gamma)) = -[K_w (Gamma Y_b + Y_w0) + M_w g],
    and since sin(alpha)/(sin(alpha) + cos(alpha) tan(gamma)) = tan(alpha)/(tan(alpha) +
    tan(gamma)) = Gamma, the bolster balance becomes
      -Gamma [K_w (Gamma Y_b + Y_w0) + M_w g] - K_b/2 (Y_b + Y_b0) - M_b/2 g + F/2 = 0,
    i.e.
      Y_b = (F - (M_b + 2 Gamma M_w) g - K_b Y_b0 - 2 Gamma K_w Y_w0) / (K_b + 2 Gamma^2 K_w).

    Whole suspension (two wedges + bolster) at rest, vertically: the side frame carries the
    weight minus the lift, force_on_side_frame (+ down) = (M_b + 2 M_w) g - F.
    """
    gm = CAPITAL_GAMMA
    yb = ((force - (MB + 2 * gm * MW) * G - KB * YB0 - 2 * gm * KW * YW0)
          / (KB + 2 * gm * gm * KW))
    nb = -(KW * (gm * yb + YW0) + MW * G) / (math.sin(ALPHA)
                                             + math.cos(ALPHA) * math.tan(GAMMA_ANGLE))
    ns = nb * math.cos(ALPHA) / math.cos(GAMMA_ANGLE)
    # the three balances hold (guards the algebra above)
    assert abs(ns * math.cos(GAMMA_ANGLE) - nb * math.cos(ALPHA)) < 1e-12
    assert abs(-ns * math.sin(GAMMA_ANGLE) - nb * math.sin(ALPHA)
               - KW * (gm * yb + YW0) - MW * G) < 1e-12
    assert abs(nb * math.sin(ALPHA) - KB / 2 * (yb + YB0) - MB / 2 * G + force / 2) < 1e-12
    return yb, ns, nb


STATIC = ["bolster_displacement", "bolster_velocity", "force_on_side_frame",
          "normal_force_wedge_side_frame", "normal_force_wedge_bolster",
          "friction_force_wedge_side_frame", "friction_force_wedge_bolster", "friction_energy"]


@pytest.mark.parametrize("force", [-10.0, 5.0, 30.0])
def test_frictionless_static_equilibrium_under_an_external_force(new_slave, force):
    """Started at rest at the hand-derived equilibrium it stays there for 1 s, with the
    hand-derived contact forces and force_on_side_frame = (M_b + 2 M_w) g - F."""
    yb, ns, nb = frictionless_equilibrium(force)
    s = new_slave().init(excitation_source=1, bolster_external_force=force,
                         initial_bolster_displacement=yb, **FRICTIONLESS)
    r = s.run(1.0, 1e-3, STATIC)
    static = (MB + 2 * MW) * G - force
    dev = float(np.max(np.abs(r["bolster_displacement"] - yb)))
    vmax = float(np.max(np.abs(r["bolster_velocity"])))
    print(f"\nF = {force:+.1f} N: Y_b* = {yb * 1e3:.9f} mm, max |Y_b - Y_b*| = {dev:.1e} m, "
          f"max |v| = {vmax:.1e} m/s, force_on_side_frame = {r['force_on_side_frame'][-1]:.12g} N "
          f"(hand {static:.12g} N), N_s = {ns:.9f} N, N_b = {nb:.9f} N")
    assert dev <= 1e-12
    assert vmax <= 1e-12  # 0, or a rounding-level drift when the zero-width band is missed
    np.testing.assert_allclose(r["force_on_side_frame"], static, rtol=1e-12)
    np.testing.assert_allclose(r["normal_force_wedge_side_frame"], ns, rtol=1e-12)
    np.testing.assert_allclose(r["normal_force_wedge_bolster"], nb, rtol=1e-12)
    assert np.max(np.abs(r["friction_force_wedge_side_frame"])) <= 1e-12
    assert np.max(np.abs(r["friction_force_wedge_bolster"])) <= 1e-12
    assert np.all(r["friction_energy"] == 0.0)


def test_frictionless_free_oscillation_period_under_an_external_force(new_slave):
    """Frictionless, started at rest 1 mm above the equilibrium: a harmonic oscillation with
    omega^2 = f = coefficient_f_up omega_0^2 (mu = 0: both modes equal). The zero crossings
    of Y_b - Y_b* are located exactly by Newton steps from a saved FMU state (rollback with
    fmi2Get/SetFMUstate); every half period equals pi/sqrt(f) to 1e-9 relative.

    Independently (Lagrange, one coordinate Y_b, Y_w = Gamma Y_b, X_w = tan(gamma) Y_w):
    kinetic energy 1/2 (M_b + 2 M_w Gamma^2 / cos^2 gamma) Y_b'^2, stiffness
    K_b + 2 K_w Gamma^2, so f is their ratio."""
    force = -10.0
    yb, _, _ = frictionless_equilibrium(force)
    h = 1e-3
    s = new_slave().init(excitation_source=1, bolster_external_force=force,
                         initial_bolster_displacement=yb + 1e-3, **FRICTIONLESS)
    omega0_sq = KB / MB
    f_up, f_down = s.get("coefficient_f_up"), s.get("coefficient_f_down")
    assert f_down == pytest.approx(f_up, rel=1e-12)
    f_phys = f_up * omega0_sq
    gm = CAPITAL_GAMMA
    f_lagrange = (KB + 2 * KW * gm ** 2) / (MB + 2 * MW * gm ** 2 / math.cos(GAMMA_ANGLE) ** 2)
    assert f_phys == pytest.approx(f_lagrange, rel=1e-12)
    period = 2 * math.pi / math.sqrt(f_phys)

    y_vr, v_vr = s.vr("bolster_displacement"), s.vr("bolster_velocity")

    def offset():
        y, v = s.fmu.getReal([y_vr, v_vr])
        return y - yb, v

    crossings = []
    d, _ = offset()
    for k in range(1000):  # 1 s: about 15 periods
        tk = k * h
        state = s.fmu.getFMUstate()
        s.fmu.doStep(tk, h)
        d_next, v_next = offset()
        if d * d_next < 0:  # a crossing in (tk, tk + h): Newton from the saved state
            delta = h - d_next / v_next
            for _ in range(20):
                s.fmu.setFMUstate(state)
                s.fmu.doStep(tk, delta)
                dd, vv = offset()
                step = dd / vv
                delta -= step
                if abs(step) < 1e-16:
                    break
            crossings.append(tk + delta)
            s.fmu.setFMUstate(state)  # back on the grid
            s.fmu.doStep(tk, h)
            d_next, _ = offset()
        s.fmu.freeFMUstate(state)
        d = d_next
    assert s.get("friction_energy") == 0.0
    half = np.diff(crossings)
    rel = float(np.max(np.abs(half / (period / 2) - 1)))
    print(f"\nfree oscillation, F = {force} N: f = coefficient_f_up omega0^2 = {f_phys:.6f} 1/s^2, "
          f"T = 2 pi/sqrt(f) = {period * 1e3:.9f} ms, {len(crossings)} crossings, measured mean "
          f"T = {2 * np.mean(half) * 1e3:.9f} ms, max relative deviation {rel:.1e}")
    assert len(crossings) >= 28
    assert rel <= 1e-9


def test_a_change_of_inputs_at_rest_redecides_the_mode_at_once(new_slave):
    """At rest, new inputs set at a communication point decide the mode in fmi2SetReal, so the
    outputs read before the next step (direct feedthrough, algebraic loops) belong to the motion
    that follows: compare them with the outputs just after a tiny step."""
    names = ["sticking", "sliding_direction", "bolster_acceleration", "force_on_side_frame"]
    s = new_slave().init(excitation_source=1)
    s.run(0.1, 1e-3)
    assert s.sample(["sticking"])["sticking"]
    s.set(side_frame_acceleration=-20.0)
    before = s.sample(names)
    s.step(1e-9)
    after = s.sample(names)
    assert before["sticking"] is False or before["sticking"] == 0
    assert before["sliding_direction"] == after["sliding_direction"] == 1
    assert abs(before["bolster_acceleration"] - after["bolster_acceleration"]) < 1e-3
    assert abs(before["force_on_side_frame"] - after["force_on_side_frame"]) < 1e-3


def test_static_load_is_subtracted_from_the_external_force(new_slave):
    """bolster_static_load L with external force F gives the same motion as F - L alone, and
    the absolute bolster outputs are the sums of the relative ones and the side frame's."""
    names = ["bolster_displacement", "bolster_velocity", "force_on_side_frame",
             "normal_force_wedge_bolster", "friction_energy", "bolster_absolute_displacement",
             "bolster_absolute_velocity", "bolster_absolute_acceleration",
             "excitation_displacement", "excitation_velocity", "excitation_acceleration",
             "bolster_acceleration"]
    a = new_slave().init(excitation_amplitude=0.01, excitation_frequency=6.0,
                         bolster_external_force=-3.0 + 8.0, bolster_static_load=8.0)
    b = new_slave().init(excitation_amplitude=0.01, excitation_frequency=6.0,
                         bolster_external_force=-3.0)
    ra, rb = a.run(0.5, 1e-3, names), b.run(0.5, 1e-3, names)
    for n in names[:5]:
        np.testing.assert_allclose(ra[n], rb[n], rtol=1e-12, atol=1e-15, err_msg=n)
    for q in ("displacement", "velocity", "acceleration"):
        np.testing.assert_allclose(ra[f"bolster_absolute_{q}"],
                                   ra[f"bolster_{q}"] + ra[f"excitation_{q}"], rtol=0, atol=1e-15)


def test_absolute_bolster_output_derivatives_are_exact(new_slave):
    """d/dt bolster_absolute_displacement = bolster_absolute_velocity and d2/dt2 =
    bolster_absolute_acceleration to rounding (exact jets, not differences), at points inside
    slides and stick intervals."""
    s = new_slave().init(excitation_amplitude=0.015, excitation_frequency=5.0)
    y = s.vr("bolster_absolute_displacement")
    v = s.vr("bolster_absolute_velocity")
    for _ in range(400):
        s.step(1e-3)
        d1, d2, dv = s.fmu.getRealOutputDerivatives([y, y, v], [1, 2, 1])
        assert d1 == pytest.approx(s.get("bolster_absolute_velocity"), rel=1e-14, abs=1e-17)
        assert d2 == pytest.approx(s.get("bolster_absolute_acceleration"), rel=1e-12, abs=1e-12)
        assert dv == pytest.approx(d2, rel=1e-14, abs=1e-15)


# -- contact loss under external inputs (contact_loss_action = 1) ------------------------------

NORMAL = ["normal_force_wedge_side_frame", "normal_force_wedge_bolster"]
DISCARD = 2


def step_until_discard(s, t0, h, before_step=None, max_steps=200):
    """Steps of h from t0 until one ends in fmi2Discard; returns that step's start time."""
    for k in range(max_steps):
        t = t0 + k * h
        if before_step is not None:
            before_step(s, t)
        try:
            s.fmu.doStep(t, h)
        except FMICallException as e:
            assert e.status == DISCARD
            return t
    raise AssertionError(f"no discard within {max_steps} steps")


@pytest.mark.parametrize("inputs, first_lost", [
    (dict(bolster_external_force=40.0), "normal_force_wedge_bolster"),
    (dict(side_frame_acceleration=-60.0), "normal_force_wedge_side_frame"),
], ids=["upward-force", "side-frame-falling"])
def test_contact_loss_under_external_inputs_is_discarded_at_the_closed_form_time(
        new_slave, inputs, first_lost):
    """Table 1, stuck at Y_b = -1 mm inside the band; at t_c = 10 ms the host sets a big
    upward force on the bolster (or a downward side-frame acceleration, q = g - 60 m/s^2):
    the band rule starts a slide up from rest (a+ > 0), and on its closed form (fwtools.Slide,
    constant forcing) a normal force of the corrected eq 3 (fwtools.SlidingLaw) falls through
    zero before the velocity does. With contact_loss_action = 1 the step that holds that
    time ends in fmi2Discard, and fmi2LastSuccessfulTime is that time (to the root tolerance,
    like every event: see test_events.py); the outputs are the state there, with the lost
    normal force 0."""
    y0, tc, h = -1e-3, 0.01, 1e-3
    s = new_slave().init(excitation_source=1, contact_loss_action=1,
                         initial_bolster_displacement=y0)
    s.run(tc, h)
    assert s.get("sticking") and min(s.sample(NORMAL).values()) > 0
    s.set(**inputs)
    assert s.get("sliding_direction") == 1

    ref = Reference()
    chain = PiecewiseExact(ref, force=inputs.get("bolster_external_force", 0.0),
                           base_acceleration=inputs.get("side_frame_acceleration", 0.0))
    assert chain.decide(y0, tc) == 1
    slide, law = chain.slide(1, tc, y0), ref.sliding_law(1)
    q = ref.p["gravity"] + inputs.get("side_frame_acceleration", 0.0)

    def normal(i):
        def fun(ts):
            return np.array([law.normal_forces(slide.y(t), slide.a(t), q)[i] for t in ts])
        return fun, lambda ts: (fun(ts + 1e-7) - fun(ts - 1e-7)) / 2e-7

    t_zero = {name: first_root(*normal(i), tc, tc + 0.1, 1e-4) for i, name in enumerate(NORMAL)}
    t_velocity_zero = first_root(slide.v, slide.a, tc, tc + 0.1, 1e-4)
    t_loss = t_zero[first_lost]
    assert all(t_loss < t for n, t in t_zero.items() if n != first_lost)
    assert t_loss < t_velocity_zero  # still in the closed-form slide

    t_step = step_until_discard(s, tc, h)
    lst = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
    print(f"\n{inputs}: discarded step [{t_step:.3f}, {t_step + h:.3f}] s, "
          f"lastSuccessfulTime {lst!r} s, closed form {t_loss!r} s, diff {lst - t_loss:.1e} s")
    assert t_step < lst < t_step + h
    assert abs(lst - t_loss) <= 5e-14
    assert s.fmu.getBooleanStatus(fmi2Terminated) is True
    assert s.fmu.getStatus(fmi2DoStepStatus) == DISCARD
    assert any("contact_loss_action = 1: the step ends at this time" in m for m in s.warnings())
    o = s.sample(NORMAL + ["bolster_displacement"])
    # |dN/dt| is about 1e3 N/s: 1e-14 s is 1e-11 N
    assert abs(o[first_lost]) <= 1e-10
    assert min(v for n, v in o.items() if n in NORMAL and n != first_lost) > 0.01
    assert o["bolster_displacement"] == pytest.approx(float(slide.y(np.array([lst]))[0]),
                                                      rel=1e-12)


def test_contact_loss_under_a_force_ramp_is_where_the_normal_force_crosses_zero(new_slave):
    """A force ramp F = c (t - t_c) given exactly (value and first derivative each step):
    fmi2Discard, fmi2LastSuccessfulTime inside the discarded step with the lost normal force 0
    there, and an instance that goes on (contact_loss_action = 0) with the same inputs has
    contact 1e-9 s before that time and has lost it 1e-9 s after."""
    y0, tc, h, c = -1e-3, 0.01, 1e-3, 2000.0

    def ramp(s, t):
        vr = s.vr("bolster_external_force")
        s.fmu.setReal([vr], [c * (t - tc)])
        s.fmu.setRealInputDerivatives([vr], [1], [c])

    params = dict(excitation_source=1, initial_bolster_displacement=y0)
    s = new_slave().init(contact_loss_action=1, **params)
    s.run(tc, h)
    t_step = step_until_discard(s, tc, h, before_step=ramp)
    lst = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
    print(f"\nramp {c} N/s from {tc} s: discarded step from {t_step:.3f} s, "
          f"lastSuccessfulTime {lst!r} s, normal forces there {s.sample(NORMAL)}")
    assert t_step < lst < t_step + h
    assert min(s.sample(NORMAL).values()) == pytest.approx(0.0, abs=1e-10)

    go = new_slave(name="goes_on").init(**params)
    go.run(tc, h)
    go.run(t_step, h, before_step=ramp)
    before = lst - 1e-9
    ramp(go, t_step)
    go.fmu.doStep(t_step, before - t_step)
    assert min(go.sample(NORMAL).values()) > 0 and not go.get("contact_lost")
    ramp(go, before)
    go.fmu.doStep(before, 2e-9)
    assert min(go.sample(NORMAL).values()) < 0 and go.get("contact_lost")
