"""Physics through the outputs: the paper's qualitative results, force balance, energy,
closed-form cases, step-size independence, the inputs path and the RK4 option."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwtools import FRICTIONLESS, Reference, Slave

A = 0.015
REF = Reference()

FORCES = ["force_on_side_frame", "bolster_acceleration", "excitation_acceleration",
          "bolster_displacement", "bolster_velocity", "sticking", "contact_lost",
          "normal_force_wedge_side_frame", "normal_force_wedge_bolster",
          "friction_force_wedge_side_frame", "friction_force_wedge_bolster",
          "friction_energy", "sliding_direction", "wedge_vertical_displacement",
          "wedge_horizontal_displacement", "stick_count"]


@pytest.fixture(scope="module")
def runs(unzipdir, model_description):
    """2 s at 1 ms output interval for the paper's frequencies (A = 15 mm), computed once."""
    out = {}
    for f in (2.0, 5.0, 7.0, 10.0, 12.0):
        s = Slave(unzipdir, model_description)
        try:
            out[f] = s.init(excitation_frequency=f).run(2.0, 1e-3, record=FORCES)
        finally:
            s.close()
    return out


def stick_intervals(sticking):
    """(first, last) sample indices of each run of True."""
    idx = np.flatnonzero(np.diff(np.concatenate(([0], sticking.astype(int), [0]))))
    return list(zip(idx[::2], idx[1::2] - 1))


# -- internal excitation and the paper's results ------------------------------------------

def test_excitation_outputs_are_the_harmonic_motion(simulate):
    for f in (2.0, 7.0):
        r = simulate(1.0, 1e-3, ["excitation_displacement", "excitation_velocity",
                                 "excitation_acceleration"], excitation_frequency=f)
        w, t = 2 * math.pi * f, r["time"]
        assert np.max(np.abs(r["excitation_displacement"] - A * np.cos(w * t))) <= 1e-12
        assert np.max(np.abs(r["excitation_velocity"] + A * w * np.sin(w * t))) <= 1e-12 * w
        assert np.max(np.abs(r["excitation_acceleration"] + A * w * w * np.cos(w * t))) \
            <= 1e-12 * w * w


def test_2hz_permanently_stuck_after_the_transient(runs):
    r = runs[2.0]
    late = r["time"] > 1.0
    assert r["sticking"][late].all()
    assert np.ptp(r["bolster_displacement"][late]) == 0.0
    assert np.ptp(r["stick_count"][late]) == 0


def test_5hz_sticks_at_peaks_and_troughs(runs):
    r = runs[5.0]
    late = r["time"] > 1.0
    y, st = r["bolster_displacement"][late], r["sticking"][late]
    lo, hi = y.min(), y.max()
    band = 0.1 * (hi - lo)
    levels = [y[a] for a, b in stick_intervals(st)]
    assert len(levels) >= 8  # 5 periods, two sticks each
    near_peak = [v for v in levels if v >= hi - band]
    near_trough = [v for v in levels if v <= lo + band]
    assert len(near_peak) >= 4 and len(near_trough) >= 4
    assert len(near_peak) + len(near_trough) == len(levels)


def test_7hz_sticks_only_near_the_trough(runs):
    r = runs[7.0]
    late = r["time"] > 1.0
    y, st = r["bolster_displacement"][late], r["sticking"][late]
    lo, hi = y.min(), y.max()
    levels = [y[a] for a, b in stick_intervals(st)]
    assert len(levels) >= 7  # at least one stick per period
    assert all(v <= lo + 0.15 * (hi - lo) for v in levels)


def test_12hz_no_stick_in_steady_state(runs):
    r = runs[12.0]
    late = r["time"] > 1.0
    assert not r["sticking"][late].any()
    assert np.ptp(r["stick_count"][late]) == 0  # not even between output points
    assert not (r["sliding_direction"][late] == 0).any()


def test_10hz_contact_is_lost_at_some_times(runs):
    r = runs[10.0]
    assert r["contact_lost"].any()
    assert not r["contact_lost"].all()


# -- mechanics checked at every output point ----------------------------------------------

@pytest.mark.parametrize("f", [2.0, 5.0, 7.0])
def test_sticking_means_rest(runs, f):
    r = runs[f]
    st = r["sticking"]
    assert st.any()
    assert np.all(r["bolster_velocity"][st] == 0.0)
    assert np.all(r["bolster_acceleration"][st] == 0.0)
    assert np.all(r["sliding_direction"][st] == 0)
    for a, b in stick_intervals(st):
        assert np.ptp(r["bolster_displacement"][a:b + 1]) == 0.0


@pytest.mark.parametrize("f", [2.0, 5.0, 7.0, 10.0, 12.0])
def test_sliding_direction_is_the_sign_of_the_velocity(runs, f):
    r = runs[f]
    moving = r["bolster_velocity"] != 0
    assert np.all(r["sliding_direction"][moving] == np.sign(r["bolster_velocity"][moving]))


@pytest.mark.parametrize("f", [2.0, 5.0, 7.0, 10.0, 12.0])
def test_force_balance_on_the_side_frame(runs, f):
    """Newton for bolster + wedges: the force on the side frame equals weight plus inertia
    in the inertial frame (a_b relative, a_s of the side frame, wedges at Gamma a_b)."""
    r = runs[f]
    ref = REF.side_frame_force(r["bolster_acceleration"], r["excitation_acceleration"])
    scale = np.maximum(np.abs(ref), REF.total_mass * 9.81)
    assert np.max(np.abs(r["force_on_side_frame"] - ref) / scale) <= 1e-9


def test_force_balance_with_an_external_force(simulate):
    force = 3.0
    r = simulate(1.0, 1e-3, ["force_on_side_frame", "bolster_acceleration",
                             "excitation_acceleration"], bolster_external_force=force)
    ref = REF.side_frame_force(r["bolster_acceleration"], r["excitation_acceleration"], force)
    scale = np.maximum(np.abs(ref), REF.total_mass * 9.81)
    assert np.max(np.abs(r["force_on_side_frame"] - ref) / scale) <= 1e-9


@pytest.mark.parametrize("f", [2.0, 7.0, 10.0])
def test_wedge_kinematics(runs, f):
    r = runs[f]
    y = r["bolster_displacement"]
    G, tg = REF.gamma, math.tan(REF.p["side_frame_angle"])
    np.testing.assert_allclose(r["wedge_vertical_displacement"], G * y, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(r["wedge_horizontal_displacement"], tg * G * y, rtol=1e-14,
                               atol=1e-18)


@pytest.mark.parametrize("f", [2.0, 5.0, 7.0])
def test_friction_energy_is_non_decreasing(runs, f):
    e = runs[f]["friction_energy"]
    assert e[0] == 0.0
    assert np.all(np.diff(e) >= 0.0)
    assert e[-1] > 0.0


def test_friction_energy_decreases_only_while_contact_is_lost(runs):
    """Documented: with contact_loss_action = 0 the bilateral model goes on with a tensile
    normal force, whose friction does positive work; friction_energy stays the work of the
    model's friction forces (so the energy balance holds), and may decrease only then."""
    r = runs[10.0]
    e, lost = r["friction_energy"], r["contact_lost"]
    down = np.diff(e) < 0.0
    assert down.any()
    assert np.all(lost[1:][down] | lost[:-1][down])


@pytest.mark.parametrize("f", [2.0, 5.0, 7.0, 10.0, 12.0])
def test_normal_forces_and_coulomb_law(runs, f):
    r = runs[f]
    ns, nb = r["normal_force_wedge_side_frame"], r["normal_force_wedge_bolster"]
    fs, fb = r["friction_force_wedge_side_frame"], r["friction_force_wedge_bolster"]
    mu = 0.29
    ok = ~r["contact_lost"]
    assert np.array_equal(r["contact_lost"], (ns < 0) | (nb < 0))
    assert np.all(ns[ok] >= 0) and np.all(nb[ok] >= 0)
    tol = 1e-12 * (1 + np.abs(ns) + np.abs(nb))
    # stuck: inside the friction cones; sliding: on them, opposing the relative sliding
    assert np.all(np.abs(fs[ok]) <= mu * ns[ok] + tol[ok])
    assert np.all(np.abs(fb[ok]) <= mu * nb[ok] + tol[ok])
    slide = r["sliding_direction"] != 0
    d = r["sliding_direction"][slide]
    np.testing.assert_allclose(fs[slide], -d * mu * ns[slide], rtol=1e-12, atol=1e-12)
    # gamma > 0: Gamma < 1, the wedge slides down the bolster face when the bolster goes up
    np.testing.assert_allclose(fb[slide], d * mu * nb[slide], rtol=1e-12, atol=1e-12)


# -- step-size independence, solver option --------------------------------------------------

#: README: "1 ms and 50 ms steps agree to rounding". Measured over 2 s on the 50 ms grid
#: (commit cfd4a0d, 2026-12-16): max |dY_b| = 1.8e-17 m at 5 Hz, 6.3e-17 m at 7 Hz,
#: 3.6e-16 m at 10 Hz (1.7e-15 m at 12 Hz, with contact lost); max |dv| 2.7e-14 m/s,
#: |dE_f| 8.0e-15 J at 10 Hz.
#: The event times are located to 1e-14 s, so Y_b can differ by that times |v| (about
#: 1e-14 m here) only where an event's error feeds through; the bounds sit a few times above
#: what is measured, 1e5 below the previous 1e-10 m.
STEP_INDEPENDENCE_Y = 1e-15  # m
STEP_INDEPENDENCE_V = 1e-13  # m/s
STEP_INDEPENDENCE_E = 5e-14  # J


@pytest.mark.parametrize("f", [5.0, 7.0, 10.0])
def test_1ms_and_50ms_steps_agree_to_rounding(simulate, f):
    rec = ["bolster_displacement", "bolster_velocity", "friction_energy", "stick_count"]
    fine = simulate(2.0, 1e-3, rec, every=50, excitation_frequency=f)
    coarse = simulate(2.0, 5e-2, rec, excitation_frequency=f)
    assert len(fine["time"]) == len(coarse["time"]) == 41
    np.testing.assert_allclose(fine["time"], coarse["time"], rtol=0, atol=1e-12)
    dy = np.max(np.abs(fine["bolster_displacement"] - coarse["bolster_displacement"]))
    dv = np.max(np.abs(fine["bolster_velocity"] - coarse["bolster_velocity"]))
    de = np.max(np.abs(fine["friction_energy"] - coarse["friction_energy"]))
    print(f"\n{f} Hz, 1 ms vs 50 ms: max |dY_b| = {dy:.2e} m, |dv| = {dv:.2e} m/s, "
          f"|dE_f| = {de:.2e} J")
    assert dy <= STEP_INDEPENDENCE_Y
    assert dv <= STEP_INDEPENDENCE_V
    assert de <= STEP_INDEPENDENCE_E
    assert np.array_equal(fine["stick_count"], coarse["stick_count"])


def test_one_step_over_the_whole_experiment(simulate):
    one = simulate(2.0, 2.0, ["bolster_displacement", "stick_count"])
    fine = simulate(2.0, 1e-3, ["bolster_displacement", "stick_count"], every=2000)
    # measured 3.5e-18 m (commit cfd4a0d, 2026-12-16)
    assert abs(one["bolster_displacement"][-1] - fine["bolster_displacement"][-1]) \
        <= STEP_INDEPENDENCE_Y
    assert one["stick_count"][-1] == fine["stick_count"][-1]


def test_paper_rk4_converges_to_the_exact_solver_with_order_two_at_5hz(simulate, new_slave):
    """solver_method = 1 is the paper's RK4: its step is the communication step when that is
    below 0.001/omega0 = 11.7 us, and at 5 Hz (every velocity zero ends in a stick) its
    error is second order in that step: a stick freezes the position where the velocity is
    about a h, off by a h^2/2, and a stick ends at most h late but from rest with zero
    acceleration. (Reversals make it first order: tests/physics/paper.rs,
    paper_rk4_converges_with_order_one_at_reversals_and_two_at_sticks, 7 and 12 Hz, too long
    for fmpy.) Measured (commit cfd4a0d, 2026-12-16), 0.5 s, max |dY_b| at the 1 ms points:
    1.86e-10, 3.70e-11, 1.02e-11 m for h = 8, 4, 2 us, fitted order 2.09."""
    t_end = 0.5
    exact = simulate(t_end, 1e-3, ["bolster_displacement", "stick_count"],
                     excitation_frequency=5.0)
    steps = [8e-6, 4e-6, 2e-6]
    errors = []
    for h in steps:
        s = new_slave().init(excitation_frequency=5.0, solver_method=1)
        per_ms, vr = int(round(1e-3 / h)), [s.vr("bolster_displacement")]
        y = [s.fmu.getReal(vr)[0]]
        for i in range(int(round(t_end / h))):
            s.fmu.doStep(i * h, h)
            if (i + 1) % per_ms == 0:
                y.append(s.fmu.getReal(vr)[0])
        errors.append(float(np.max(np.abs(np.array(y) - exact["bolster_displacement"]))))
        assert s.get("stick_count") == exact["stick_count"][-1]
    order = float(np.polyfit(np.log(steps), np.log(errors), 1)[0])
    print("\nRK4 vs exact, 5 Hz: max |dY_b| = " + ", ".join(f"{e:.2e}" for e in errors)
          + f" m for h = 8, 4, 2 us; fitted order {order:.2f}")
    assert abs(order - 2.0) < 0.3
    assert errors[-1] > 1e-13  # RK4's error, not rounding: a different method


# -- isolation rate and periods --------------------------------------------------------------

@pytest.mark.parametrize("f", [5.0, 7.0])
def test_isolation_rate_from_the_sampled_response(simulate, f):
    """Eq (22) recomputed from Y_b sampled every 0.5 ms over the completed periods."""
    r = simulate(2.0, 5e-4, ["bolster_displacement", "completed_periods", "isolation_rate",
                             "isolation_rate_with_offset"], excitation_frequency=f)
    n = int(r["completed_periods"][-1])
    assert n == round(2.0 * f)
    t, y = r["time"], r["bolster_displacement"]
    mean = np.trapezoid(y, t) / 2.0
    mean_square = np.trapezoid(y * y, t) / 2.0
    w0, g = REF.omega0, 9.81
    a, psi = w0 ** 2 / g * A, 2 * math.pi * f / w0

    def db(rms):
        return 20 * math.log10(w0 ** 2 / g * rms / (a * psi ** 2 / math.sqrt(2)))

    assert r["isolation_rate"][-1] == pytest.approx(db(math.sqrt(mean_square - mean ** 2)),
                                                    abs=1e-3)
    assert r["isolation_rate_with_offset"][-1] == pytest.approx(db(math.sqrt(mean_square)),
                                                                abs=1e-3)


def test_start_time_shift_by_one_period_gives_the_same_motion(simulate):
    """A cos(2 pi f t) is periodic: starting at t0 = 1/f is the same experiment."""
    T = 1 / 7.0
    a = simulate(1.0, 1e-3, ["bolster_displacement", "stick_count"])
    b = simulate(T + 1.0, 1e-3, ["bolster_displacement", "stick_count"], start_time=T)
    # measured 7.8e-17 m (commit cfd4a0d, 2026-12-16): the excitation's phase is rounded
    # differently
    assert np.max(np.abs(a["bolster_displacement"] - b["bolster_displacement"])) \
        <= STEP_INDEPENDENCE_Y
    assert np.array_equal(a["stick_count"], b["stick_count"])


def test_start_time_shift_by_one_period_gives_the_same_statistics(simulate):
    T = 1 / 7.0
    rec = ["completed_periods", "isolation_rate"]
    a = simulate(2.0, 1e-3, rec)
    b = simulate(T + 2.0, 1e-3, rec, start_time=T)
    assert np.array_equal(a["completed_periods"], b["completed_periods"])
    np.testing.assert_allclose(a["isolation_rate"], b["isolation_rate"], atol=1e-6)


# -- the inputs path (excitation_source = 1) -------------------------------------------------

@pytest.mark.parametrize("force", [30.0, -10.0, 0.0])
def test_static_force_without_friction_is_a_harmonic_oscillation(simulate, force):
    """mu = 0, at rest at Y_b = 0 under a constant force: Y_b = Y* (1 - cos(omega t))."""
    ref = Reference(**FRICTIONLESS)
    r = simulate(0.5, 1e-3, ["bolster_displacement", "bolster_velocity", "friction_energy"],
                 excitation_source=1, bolster_external_force=force, **FRICTIONLESS)
    ys, w, t = ref.equilibrium(force), ref.omega, r["time"]
    assert np.max(np.abs(r["bolster_displacement"] - ys * (1 - np.cos(w * t)))) <= 1e-12
    assert np.max(np.abs(r["bolster_velocity"] - ys * w * np.sin(w * t))) <= 1e-9
    assert np.all(r["friction_energy"] == 0.0)


@pytest.mark.parametrize("force", [30.0, -10.0, 0.0, 5.0])
def test_static_force_with_friction_energy_balance_and_rest(simulate, force):
    """From rest at Y_b = 0: kinetic + potential energy + friction_energy is conserved
    (work-energy theorem), and the bolster comes to rest for good, closer to the frictionless
    equilibrium, with the static force on the side frame."""
    rec = ["bolster_displacement", "bolster_velocity", "friction_energy", "sticking",
           "force_on_side_frame", "bolster_acceleration"]
    r = simulate(1.0, 1e-3, rec, excitation_source=1, bolster_external_force=force)
    y, v, e = r["bolster_displacement"], r["bolster_velocity"], r["friction_energy"]
    total = 0.5 * REF.m0 * v ** 2 + REF.potential(y, force) + e
    assert np.max(np.abs(total - REF.potential(0.0, force))) <= 1e-12
    late = r["time"] >= 0.5
    assert r["sticking"][late].all()
    assert np.ptp(y[late]) == 0.0 and np.all(v[late] == 0.0)
    ys = REF.equilibrium(force)
    assert abs(y[-1] - ys) < abs(ys)
    static = REF.total_mass * 9.81 - force
    np.testing.assert_allclose(r["force_on_side_frame"][late], static, rtol=1e-12)


def test_at_rest_at_the_frictionless_equilibrium_it_stays_stuck(simulate):
    """The springs, gravity and the force balance without friction: nothing moves."""
    force = 30.0
    ys = REF.equilibrium(force)
    r = simulate(1.0, 1e-2, ["bolster_displacement", "bolster_velocity", "sticking",
                             "friction_energy", "stick_count"],
                 excitation_source=1, bolster_external_force=force,
                 initial_bolster_displacement=ys)
    assert np.all(r["bolster_displacement"] == ys)
    assert np.all(r["bolster_velocity"] == 0.0)
    assert np.all(r["friction_energy"] <= 1e-20)
    assert r["sticking"][1:].all() and np.all(r["stick_count"][1:] == 1)


def test_initial_outputs_use_the_inputs_set_in_initialization(new_slave):
    force = 30.0
    s = new_slave().init(excitation_source=1, bolster_external_force=force,
                         initial_bolster_displacement=REF.equilibrium(force))
    o = s.sample(["sticking", "sliding_direction", "bolster_acceleration", "stick_count"])
    assert o == {"sticking": True, "sliding_direction": 0, "bolster_acceleration": 0.0,
                 "stick_count": 1}


W7 = 2 * math.pi * 7.0
INITIAL_CASES = [
    pytest.param(dict(), id="internal-start-0"),
    pytest.param(dict(start_time=1 / 7.0), id="internal-start-T"),
    pytest.param(dict(start_time=0.5 / 7.0), id="internal-start-T/2"),
    pytest.param(dict(excitation_source=1, side_frame_acceleration=-A * W7 * W7,
                      side_frame_displacement=A), id="inputs-start-0"),
]


@pytest.mark.parametrize("setup", INITIAL_CASES)
def test_initial_outputs_are_continuous_with_the_first_instant(new_slave, setup):
    """The mode and acceleration reported after exitInitializationMode are those of the
    motion that follows (7 Hz, 15 mm, at rest at Y_b = 0)."""
    s = new_slave().init(**setup)
    before = s.sample(["sliding_direction", "bolster_acceleration"])
    s.step(1e-9)
    after = s.sample(["sliding_direction", "bolster_acceleration"])
    assert before["sliding_direction"] == after["sliding_direction"]
    assert before["bolster_acceleration"] == pytest.approx(after["bolster_acceleration"],
                                                           rel=1e-3)


def test_variable_communication_steps(new_slave, simulate):
    rng = np.random.default_rng(20210712)
    fixed = simulate(2.0, 1e-3, ["bolster_displacement", "stick_count"], every=2000)
    s = new_slave().init()
    while s.t < 2.0:
        s.step(min(float(rng.uniform(1e-4, 0.037)), 2.0 - s.t))
    assert abs(s.t - 2.0) < 1e-12
    # measured 3.5e-18 m (commit cfd4a0d, 2026-12-16)
    assert abs(s.get("bolster_displacement") - fixed["bolster_displacement"][-1]) \
        <= STEP_INDEPENDENCE_Y
    assert s.get("stick_count") == fixed["stick_count"][-1]


def test_coulomb_stick_rule_is_consistent(simulate):
    """stick_rule = 1 (two-face Coulomb admissibility): still at rest while stuck, forces
    inside the cones, Newton for the whole suspension."""
    r = simulate(2.0, 1e-3, FORCES, excitation_frequency=5.0, stick_rule=1)
    st = r["sticking"]
    assert st.any() and not st.all()
    assert np.all(r["bolster_velocity"][st] == 0.0)
    ns, nb = r["normal_force_wedge_side_frame"], r["normal_force_wedge_bolster"]
    assert np.all(np.abs(r["friction_force_wedge_side_frame"][st]) <= 0.29 * ns[st] + 1e-12)
    assert np.all(np.abs(r["friction_force_wedge_bolster"][st]) <= 0.29 * nb[st] + 1e-12)
    ref = REF.side_frame_force(r["bolster_acceleration"], r["excitation_acceleration"])
    scale = np.maximum(np.abs(ref), REF.total_mass * 9.81)
    assert np.max(np.abs(r["force_on_side_frame"] - ref) / scale) <= 1e-9
    assert np.all(np.diff(r["friction_energy"]) >= 0)


def _ramp(use_derivative, rate):
    def before_step(s, t):
        s.fmu.setReal([s.vr("side_frame_acceleration")], [rate * t])
        if use_derivative:
            s.fmu.setRealInputDerivatives([s.vr("side_frame_acceleration")], [1], [rate])
    return before_step


def test_first_order_input_derivative_gives_a_linear_ramp(new_slave):
    """mu = 0, at rest at Y*, base acceleration c t (value c t_k and first derivative c set
    before each step): Y_b'' = -omega^2 (Y_b - Y*) - L c t with L = (M_b + 2 M_w Gamma)/m0,
    so Y_b = Y* - L c t/omega^2 + L c/omega^3 sin(omega t). With only the values set
    (zero-order hold) the result is measurably different."""
    ref = Reference(**FRICTIONLESS)
    c = 20.0
    L, w, ys = ref.gravity_mass / ref.m0, ref.omega, ref.equilibrium()
    results = {}
    for use_derivative in (True, False):
        s = new_slave().init(excitation_source=1, initial_bolster_displacement=ys,
                             **FRICTIONLESS)
        results[use_derivative] = s.run(0.5, 1e-3, ["bolster_displacement"],
                                        before_step=_ramp(use_derivative, c))
    t = results[True]["time"]
    exact = ys - L * c * t / w ** 2 + L * c / w ** 3 * np.sin(w * t)
    assert np.max(np.abs(results[True]["bolster_displacement"] - exact)) <= 1e-12
    zoh_error = np.max(np.abs(results[False]["bolster_displacement"] - exact))
    # the hold lags the ramp by h/2 on average: an offset of order L c h / omega^2 = 2e-6 m
    assert 1e-7 < zoh_error < 1e-5


@pytest.mark.parametrize("f", [5.0, 7.0])
def test_inputs_with_taylor_derivatives_reproduce_the_internal_excitation(simulate, new_slave,
                                                                          f):
    """The side-frame acceleration -A w^2 cos(w t) fed as an input with derivatives of
    order 0..3 each step: the error to the internal excitation falls with the order."""
    w = 2 * math.pi * f
    internal = simulate(1.0, 1e-3, ["bolster_displacement"], excitation_frequency=f)
    errors = {}
    for order in (0, 1, 3):
        def before_step(s, t, order=order):
            c, sn = math.cos(w * t), math.sin(w * t)
            vr = s.vr("side_frame_acceleration")
            s.fmu.setReal([vr], [-A * w * w * c])
            ders = [A * w ** 3 * sn, A * w ** 4 * c, -A * w ** 5 * sn][:order]
            if ders:
                s.fmu.setRealInputDerivatives([vr] * order, list(range(1, order + 1)), ders)

        s = new_slave().init(excitation_source=1)
        r = s.run(1.0, 1e-3, ["bolster_displacement"], before_step=before_step)
        errors[order] = np.max(np.abs(r["bolster_displacement"] - internal["bolster_displacement"]))
    assert errors[3] <= 1e-8
    assert errors[3] < errors[1] / 100 < errors[0] / 1000
