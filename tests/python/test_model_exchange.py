"""FrictionWedge as Model Exchange, integrated by fmpy's own solvers, against the exact
Co-Simulation run of the same FMU file: CVode at a relative tolerance of 1e-10 must give Y_b to
1e-7 m and the same stick intervals (count, and start and end times to 1e-6 s); fixed-step
Euler must converge to it at first order; contact loss with ``contact_loss_action = 1`` ends
the simulation at the loss; calls of the wrong interface are refused."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from fwtools import FMICallException, Slave
import fmudriver

FMU = fmudriver.fmu_path()

#: The paper's cases (points of Figs 11-13: the stick patterns trough, both, permanent) and
#: the parameter variants of the tests (start values).
CASES = {
    "table1_15mm_7Hz": {},
    "15mm_5Hz": {"excitation_frequency": 5.0},
    "10mm_7Hz": {"excitation_amplitude": 0.010},
    "5mm_7Hz": {"excitation_amplitude": 0.005},
    "20mm_7Hz": {"excitation_amplitude": 0.020},
    "15mm_2Hz": {"excitation_frequency": 2.0},
    "15mm_4Hz": {"excitation_frequency": 4.0},
    "15mm_8Hz": {"excitation_frequency": 8.0},
    "coulomb_rule": {"stick_rule": 1},
    "friction_0.2": {"friction_coefficient_wedge_side_frame": 0.2,
                     "friction_coefficient_wedge_bolster": 0.2},
}

STOP = 1.5
GRID = 1e-3


def cs_run(start_values, stop=STOP):
    """The exact Co-Simulation run: Y_b on the grid and the stick intervals from logEvents."""
    unzipdir = fmudriver.extract(FMU).unzipdir
    with Slave(unzipdir, logging_on=True) as s:
        s.init(**start_values)
        r = s.run(stop, GRID, record=["bolster_displacement", "stick_count"])
        events = s.events()
    return r, stick_intervals([(t, a, b) for t, a, b, _, _ in events], stop)


def stick_intervals(events, stop):
    """[(start, end)] from (time, from, to) switches; an open interval ends at ``stop``."""
    out, start = [], None
    for t, a, b in events:
        if b == "stick" and a != "stick":
            start = t
        elif a == "stick" and b != "stick" and start is not None:
            out.append((start, t))
            start = None
    if start is not None:
        out.append((start, stop))
    return out


def me_run(start_values, solver="CVode", step_size=None, stop=STOP, tol=1e-10):
    """fmpy's ME simulation; fmpy's Euler takes one step per output interval."""
    return simulate_fmu(str(FMU), fmi_type="ModelExchange", solver=solver, step_size=step_size,
                        relative_tolerance=tol, stop_time=stop, output_interval=step_size or GRID,
                        start_values=start_values, record_events=True,
                        output=["bolster_displacement", "sticking", "stick_count"])


def me_stick_intervals(r, stop):
    """Stick intervals from the recorded rows: the time of the row where ``sticking`` turns."""
    out, start = [], None
    sticking = r["sticking"].astype(bool)
    for k in range(1, len(r)):
        if sticking[k] and not sticking[k - 1]:
            start = r["time"][k]
        elif not sticking[k] and sticking[k - 1] and start is not None:
            out.append((start, r["time"][k]))
            start = None
    if start is not None:
        out.append((start, stop))
    return out


def on_grid(r, times):
    """Y_b of a recorded ME result at ``times``: the row at each time (the last where an
    event repeats one), linear between rows where a time event shifted fmpy's grid (Euler)."""
    t, y = r["time"], r["bolster_displacement"]
    last = np.append(t[1:] != t[:-1], True)
    return np.interp(times, t[last], y[last])


def test_fmpy_validates_the_fmu_with_both_interfaces_of_one_identifier():
    assert validate_fmu(str(FMU)) == []
    md = read_model_description(str(FMU))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "FrictionWedge"
    assert md.numberOfContinuousStates == 5
    assert [d.variable.name for d in md.derivatives] == [
        "der_bolster_displacement", "der_bolster_velocity", "der_friction_energy",
        "der_displacement_integral", "der_displacement_squared_integral"]


@pytest.mark.parametrize("case", CASES)
def test_cvode_at_1e_10_matches_the_exact_co_simulation(case):
    values = CASES[case]
    cs, cs_sticks = cs_run(values)
    me = me_run(values)
    y_me = on_grid(me, cs["time"])
    worst = float(np.max(np.abs(y_me - cs["bolster_displacement"])))
    me_sticks = me_stick_intervals(me, STOP)
    print(f"{case}: max |dY_b| = {worst:.2e} m, {len(cs_sticks)} stick intervals")
    assert worst <= 1e-7
    assert len(me_sticks) == len(cs_sticks) > 0
    shifts = [max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(me_sticks, cs_sticks)]
    print(f"{case}: worst stick start/end shift {max(shifts):.2e} s")
    assert max(shifts) <= 1e-6
    assert me["stick_count"][-1] == cs["stick_count"][-1]


#: External excitation: a square wave of side-frame acceleration, ±A every HALF steps of 1 ms.
SQUARE_A, HALF = 20.0, 70


def square(k):
    """The square wave's value over grid step ``k``."""
    return SQUARE_A if (k // HALF) % 2 == 0 else -SQUARE_A


def test_cvode_matches_co_simulation_under_external_inputs():
    """excitation_source = 1: the side frame's acceleration a square wave (fmpy applies it as
    an input with events at the switches; the CS host sets it before each step)."""
    values = {"excitation_source": 1}
    unzipdir = fmudriver.extract(FMU).unzipdir
    with Slave(unzipdir, logging_on=True) as s:
        s.init(**values)
        cs = s.run(STOP, GRID, record=["bolster_displacement", "stick_count", "sticking"],
                   before_step=lambda sl, t: sl.set(side_frame_acceleration=square(round(t / GRID))))
        logged = [(t, a, b) for t, a, b, _, _ in s.events()]
    # A switch the stick rule decides when an input is set (at rest) is not a logged event: it
    # happens at the step's start, where the recorded `sticking` turns with no event inside.
    switches = list(logged)
    for k in range(1, len(cs["time"])):
        t0, t1 = cs["time"][k - 1], cs["time"][k]
        turned = cs["sticking"][k] != cs["sticking"][k - 1]
        if turned and not any(t0 < t <= t1 for t, _, _ in logged):
            into = "stick" if cs["sticking"][k] else "slide"
            switches.append((t0, "slide" if into == "stick" else "stick", into))
    cs_sticks = stick_intervals(sorted(switches), STOP)
    n = int(round(STOP / GRID))
    rows = [(0.0, square(0))]
    for k in range(HALF, n, HALF):
        rows += [(k * GRID, square(k - 1)), (k * GRID, square(k))]
    rows.append((STOP, square(n - 1)))
    signals = np.array(rows, dtype=[("time", np.double), ("side_frame_acceleration", np.double)])
    me = simulate_fmu(str(FMU), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-10, stop_time=STOP, output_interval=GRID,
                      start_values=values, input=signals, record_events=True,
                      output=["bolster_displacement", "sticking", "stick_count"])
    worst = float(np.max(np.abs(on_grid(me, cs["time"]) - cs["bolster_displacement"])))
    me_sticks = me_stick_intervals(me, STOP)
    print(f"external square wave: max |dY_b| = {worst:.2e} m, {len(cs_sticks)} stick intervals")
    assert worst <= 1e-7
    assert len(me_sticks) == len(cs_sticks) > 0
    shifts = [max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(me_sticks, cs_sticks)]
    print(f"external square wave: worst stick start/end shift {max(shifts):.2e} s")
    assert max(shifts) <= 1e-6
    assert me["stick_count"][-1] == cs["stick_count"][-1]


def test_euler_converges_at_first_order():
    stop = 0.5
    cs, _ = cs_run({}, stop=stop)
    errors = []
    for h in (4e-5, 2e-5, 1e-5):
        me = me_run({}, solver="Euler", step_size=h, stop=stop)
        errors.append(float(np.max(np.abs(on_grid(me, cs["time"]) - cs["bolster_displacement"]))))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    print(f"Euler max errors {errors}, ratios {ratios}")
    assert all(1.6 <= q <= 2.5 for q in ratios), (errors, ratios)


def test_contact_loss_action_1_terminates_at_the_loss():
    # Table 1 at 15 mm / 10 Hz loses contact (as in the Co-Simulation tests).
    values = {"excitation_frequency": 10.0, "contact_loss_action": 1}
    unzipdir = fmudriver.extract(FMU).unzipdir
    with Slave(unzipdir) as s:
        s.init(**values)
        with pytest.raises(FMICallException):
            s.run(2.0, GRID)
        from fmpy.fmi2 import fmi2LastSuccessfulTime
        t_loss = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
    me = me_run(values, stop=2.0)
    print(f"contact lost at {t_loss!r} s (CS), ME ends at {me['time'][-1]!r} s")
    assert abs(me["time"][-1] - t_loss) <= 1e-6


def test_calls_of_the_other_interface_are_refused():
    from fmpy.fmi2 import FMU2Model
    md = read_model_description(str(FMU))
    unzipdir = fmudriver.extract(FMU).unzipdir
    fmu = FMU2Model(guid=md.guid, unzipDirectory=str(unzipdir),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    # A Co-Simulation function on a Model Exchange instance: fmi2Error (3).
    do_step = fmu.dll.fmi2DoStep
    do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert do_step(fmu.component, 0.0, 1e-3, 0) == 3
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    def array(values):
        values = np.asarray(values, dtype=float)
        return values, values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    x, px = array(np.zeros(5))
    fmu.getContinuousStates(px, 5)
    with pytest.raises(FMICallException):
        fmu.setContinuousStates(array([np.nan, 0, 0, 0, 0])[1], 5)
    after, pa = array(np.zeros(5))
    fmu.getContinuousStates(pa, 5)
    assert np.array_equal(after, x), "a refused set changes nothing"
    dx, pdx = array(np.zeros(5))
    fmu.getDerivatives(pdx, 5)
    assert np.all(np.isfinite(dx))
    with pytest.raises(FMICallException):
        fmu.getDerivatives(pdx, 4)  # nx is 5
    fmu.terminate()
    fmu.freeInstance()


def _me_instance(**start):
    from fmpy.fmi2 import FMU2Model
    md = read_model_description(str(FMU))
    unzipdir = fmudriver.extract(FMU).unzipdir
    fmu = FMU2Model(guid=md.guid, unzipDirectory=str(unzipdir),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="dd")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    for name, value in start.items():
        fmu.setReal([vrs[name]], [value])
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu, md, vrs


def _pointer(values):
    return values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


@pytest.mark.parametrize("start", [{"initial_bolster_velocity": 0.1},
                                   {"initial_bolster_velocity": -0.1,
                                    "initial_bolster_displacement": 0.004},
                                   {}])
def test_directional_derivatives_match_central_differences_of_the_fmus_derivatives(start):
    """J = d(derivatives, outputs)/d(states, inputs) from fmi2GetDirectionalDerivative against
    central differences of fmi2GetDerivatives / fmi2GetReal (sliding up, down, stuck)."""
    fmu, md, vrs = _me_instance(**start)
    states = [d.variable.derivative.valueReference for d in md.derivatives]
    ders = [d.variable.valueReference for d in md.derivatives]
    outputs = [vrs[n] for n in ("bolster_acceleration", "normal_force_wedge_side_frame",
                                "friction_force_wedge_bolster", "force_on_side_frame",
                                "bolster_absolute_acceleration")]
    x0 = np.zeros(5)
    fmu.getContinuousStates(_pointer(x0), 5)
    x0 += [1e-3, 0.0, 0.1, 1e-4, 1e-6]  # away from the start values
    nominal = np.zeros(5)
    fmu.getNominalsOfContinuousStates(_pointer(nominal), 5)
    worst = 0.0
    for j, known in enumerate(states):
        exact = fmu_column = None
        fmu.setContinuousStates(_pointer(x0.copy()), 5)
        fmu_column = fmu.getDirectionalDerivative(ders + outputs, [known], [1.0])
        d = 1e-6 * nominal[j]
        sides = []
        for sign in (1.0, -1.0):
            x = x0.copy()
            x[j] += sign * d
            fmu.setContinuousStates(_pointer(x), 5)
            dx = np.zeros(5)
            fmu.getDerivatives(_pointer(dx), 5)
            sides.append(np.concatenate([dx, fmu.getReal(outputs)]))
        exact = (sides[0] - sides[1]) / (2 * d)
        scale = np.maximum(np.abs(exact), 1e-6 * np.max(np.abs(exact)) + 1e-12)
        worst = max(worst, float(np.max(np.abs(np.array(fmu_column) - exact) / scale)))
    fmu.setContinuousStates(_pointer(x0.copy()), 5)
    force = vrs["bolster_external_force"]
    column = fmu.getDirectionalDerivative(ders + outputs, [force], [1.0])
    sides = []
    for sign in (1.0, -1.0):
        fmu.setReal([force], [sign * 1.0])
        dx = np.zeros(5)
        fmu.getDerivatives(_pointer(dx), 5)
        sides.append(np.concatenate([dx, fmu.getReal(outputs)]))
    fd = (sides[0] - sides[1]) / 2.0
    worst = max(worst, float(np.max(np.abs(np.array(column) - fd)
                                    / np.maximum(np.abs(fd), 1e-9))))
    print(f"{start}: worst relative difference {worst:.1e}")
    assert worst <= 1e-6
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative([vrs["wedge_mass"]], [states[0]], [1.0])  # not an unknown
    fmu.terminate()
    fmu.freeInstance()
