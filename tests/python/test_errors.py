"""Error paths, the state machine, fmi2Discard on contact loss, logging, simulate_fmu."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2Terminated

import fmudriver
from fwtools import REAL_PARAMETERS, FMICallException, Slave, trace_hex

H = 1e-3
ERROR, DISCARD = 3, 2


def init_fails(s: Slave, **parameters):
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(**parameters)
    with pytest.raises(FMICallException) as e:
        s.fmu.exitInitializationMode()
    return e.value.status


# -- invalid parameters --------------------------------------------------------------------

@pytest.mark.parametrize("name, value", [
    ("wedge_mass", -1.0),
    ("bolster_mass", 0.0),
    ("wedge_spring_stiffness", -5.0),
    ("wedge_angle", 0.0),
    ("wedge_angle", math.pi / 2),
    ("side_frame_angle", 0.0),
    ("side_frame_angle", -math.radians(40.0)),  # beyond -wedge_angle: no geometry
    ("friction_coefficient_wedge_side_frame", 1.5),
    ("friction_coefficient_wedge_bolster", 1.5),
    ("friction_coefficient_wedge_bolster", -0.1),
    ("gravity", 0.0),
    ("excitation_amplitude", -0.01),
    ("excitation_frequency", -1.0),
    ("excitation_source", 7),
    ("solver_method", 5),
    ("stick_rule", 3),
    ("contact_loss_action", -1),
    ("contact_loss_action", 3),
])
def test_invalid_parameter_is_rejected_at_exit_initialization(new_slave, name, value):
    s = new_slave()
    assert init_fails(s, **{name: value}) == ERROR
    errors = s.errors()
    assert errors and all(m.startswith("fmi2ExitInitializationMode") for m in errors)
    assert any(name in m for m in errors), errors


@pytest.mark.parametrize("name", REAL_PARAMETERS)
def test_nan_parameter_is_rejected_and_named(new_slave, name):
    s = new_slave()
    assert init_fails(s, **{name: float("nan")}) == ERROR
    assert any(name in m for m in s.errors()), s.errors()


@pytest.mark.parametrize("name", ["wedge_mass", "wedge_spring_offset", "excitation_frequency",
                                  "initial_bolster_velocity"])
def test_infinite_parameter_is_rejected_and_named(new_slave, name):
    s = new_slave()
    assert init_fails(s, **{name: float("inf")}) == ERROR
    assert any(name in m for m in s.errors()), s.errors()


def test_self_locking_wedge_is_rejected(new_slave):
    """A steep side-frame face with tan(gamma) > 1/mu locks the wedge on the column."""
    s = new_slave()
    assert init_fails(s, side_frame_angle=math.radians(80.0),
                      friction_coefficient_wedge_side_frame=0.9) == ERROR
    assert any("self-locks" in m for m in s.errors()), s.errors()


def test_self_locking_message_names_the_parameters(new_slave):
    s = new_slave()
    init_fails(s, side_frame_angle=math.radians(80.0),
               friction_coefficient_wedge_side_frame=0.9)
    assert any("side_frame_angle" in m or "friction_coefficient_wedge_side_frame" in m
               for m in s.errors()), s.errors()


def test_parameter_error_through_simulate_fmu_logger(fmu_path):
    """fmpy's simulate_fmu(logger=...) receives the FMU's message naming the parameter."""
    seen = []

    def logger(_env, _name, status, category, message):
        seen.append((status, message.decode()))

    with pytest.raises(FMICallException):
        simulate_fmu(str(fmu_path), validate=False, start_values={"wedge_mass": -1.0},
                     logger=logger)
    assert any(st == ERROR and "wedge_mass" in m for st, m in seen), seen


# -- the state machine ---------------------------------------------------------------------

def test_do_step_with_a_wrong_communication_point(new_slave):
    s = new_slave().init()
    s.run(0.1, H)
    for tc in (0.1 + H, 0.1 - H, 0.0, float("nan")):
        with pytest.raises(FMICallException) as e:
            s.fmu.doStep(tc, H)
        assert e.value.status == ERROR
    assert any("currentCommunicationPoint" in m for m in s.errors())
    ref = new_slave(name="reference").init()
    ref.run(0.1, H)
    assert trace_hex(s, 0.1, H, 100) == trace_hex(ref, 0.1, H, 100)


@pytest.mark.parametrize("h", [0.0, -1e-3, float("nan"), float("inf")])
def test_do_step_with_a_non_positive_step(new_slave, h):
    s = new_slave().init()
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.0, h)
    assert e.value.status == ERROR
    assert any("communicationStepSize" in m for m in s.errors())
    s.fmu.doStep(0.0, H)  # still usable


def test_parameters_cannot_be_set_after_initialization(new_slave):
    s = new_slave().init()
    with pytest.raises(FMICallException):
        s.set(wedge_mass=0.3)
    with pytest.raises(FMICallException):
        s.set(excitation_source=1)
    assert s.get("wedge_mass") == 0.17 and s.get("excitation_source") == 0
    assert any("wedge_mass" in m and "cannot be set" in m for m in s.errors())
    s.set(bolster_external_force=1.0)  # inputs can
    s.step(H)


def test_outputs_and_calculated_parameters_cannot_be_set(new_slave):
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    for name in ("bolster_displacement", "natural_frequency", "coefficient_f_up"):
        with pytest.raises(FMICallException):
            s.set(**{name: 1.0})
    with pytest.raises(FMICallException):
        s.set(sticking=True)
    with pytest.raises(FMICallException):
        s.set(stick_count=3)


def test_do_step_before_exit_initialization(new_slave):
    s = new_slave()
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.0, H)  # instantiated
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.0, H)  # initialization mode
    assert any("not allowed in state" in m for m in s.errors())
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, H)


def test_calls_in_the_wrong_state(new_slave):
    s = new_slave()
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()  # not entered
    with pytest.raises(FMICallException):
        s.fmu.getReal([s.vr("bolster_displacement")])  # nothing to read before init mode
    s.init()
    with pytest.raises(FMICallException):
        s.fmu.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        s.fmu.enterInitializationMode()
    s.run(0.01, H)
    y = s.get("bolster_displacement")
    s.fmu.terminate()
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.01, H)
    assert s.get("bolster_displacement") == y  # still readable after fmi2Terminate


@pytest.mark.parametrize("vr", [999, 17, 0, 150, 2 ** 32 - 1])
def test_get_real_with_an_unknown_value_reference(new_slave, vr):
    s = new_slave().init()
    with pytest.raises(FMICallException) as e:
        s.fmu.getReal([vr])
    assert e.value.status == ERROR
    assert any(f"unknown value reference {vr}" in m for m in s.errors())
    with pytest.raises(FMICallException):
        s.fmu.getReal([s.vr("bolster_displacement"), vr])
    s.step(H)


def test_get_with_the_wrong_type(new_slave):
    s = new_slave().init()
    with pytest.raises(FMICallException):
        s.fmu.getInteger([s.vr("wedge_mass")])
    with pytest.raises(FMICallException):
        s.fmu.getBoolean([s.vr("stick_count")])
    with pytest.raises(FMICallException):
        s.fmu.getReal([s.vr("sticking")])
    with pytest.raises(FMICallException):
        s.fmu.getString([1])


def test_instantiate_with_a_wrong_guid_fails(unzipdir, model_description):
    with pytest.raises(Exception, match="instantiate"):
        Slave(unzipdir, model_description, name="wrongguid",
              guid="{00000000-0000-0000-0000-000000000000}")
    messages = [m for k, v in fmudriver.ROUTES.items() if k.startswith("wrongguid#")
                for _, _, m in v]
    assert any("GUID" in m for m in messages), messages


def test_unsupported_functions_return_errors(new_slave):
    s = new_slave().init()
    s.step(H)
    with pytest.raises(FMICallException):
        s.fmu.cancelStep()
    with pytest.raises(FMICallException):
        s.fmu.getIntegerStatus(fmi2DoStepStatus)
    assert s.fmu.getStatus(fmi2DoStepStatus) == 0
    s.step(H)


def test_directional_derivatives_refuse_unknowns_and_knowns_fmi2_cs_does_not_allow(new_slave):
    s = new_slave().init()
    s.step(H)
    force, acc = s.vr("bolster_external_force"), s.vr("bolster_acceleration")
    # An input as the unknown, an output as the known, a non-finite seed: refused.
    for unknowns, knowns, seed in [([force], [force], [1.0]), ([acc], [acc], [1.0]),
                                   ([acc], [force], [float("nan")])]:
        with pytest.raises(FMICallException):
            s.fmu.getDirectionalDerivative(unknowns, knowns, seed)
    # Allowed: d(bolster_acceleration)/d(bolster_external_force), finite; the run goes on.
    (d,) = s.fmu.getDirectionalDerivative([acc], [force], [1.0])
    assert np.isfinite(d) and d != 0.0
    s.step(H)


# -- inputs: NaN -------------------------------------------------------------------------------

def test_nan_input_is_rejected_and_leaves_the_instance_unchanged(new_slave):
    params = dict(excitation_source=1, bolster_external_force=20.0)
    s = new_slave(name="nan").init(**params)
    ref = new_slave(name="clean").init(**params)
    s.run(0.1, H)
    ref.run(0.1, H)
    acc, force = s.vr("side_frame_acceleration"), s.vr("bolster_external_force")
    before = s.sample(["bolster_acceleration", "force_on_side_frame", "excitation_acceleration"])
    with pytest.raises(FMICallException) as e:
        s.fmu.setReal([acc], [float("nan")])
    assert e.value.status == ERROR
    with pytest.raises(FMICallException):  # all or nothing: the 3.0 is not applied either
        s.fmu.setReal([acc, force], [3.0, float("inf")])
    with pytest.raises(FMICallException):
        s.fmu.setRealInputDerivatives([acc], [1], [float("nan")])
    assert any("not finite" in m for m in s.errors())
    assert s.sample(list(before)) == before
    assert s.get("side_frame_acceleration") == 0.0
    assert trace_hex(s, 0.1, H, 300) == trace_hex(ref, 0.1, H, 300)


def test_input_derivative_order_is_checked(new_slave):
    s = new_slave().init(excitation_source=1)
    acc = s.vr("side_frame_acceleration")
    for order in (0, 4, -1):
        with pytest.raises(FMICallException):
            s.fmu.setRealInputDerivatives([acc], [order], [1.0])
    with pytest.raises(FMICallException):  # not an input
        s.fmu.setRealInputDerivatives([s.vr("wedge_mass")], [1], [1.0])
    s.fmu.setRealInputDerivatives([acc] * 3, [1, 2, 3], [1.0, 2.0, 3.0])
    s.step(H)


# -- contact loss ------------------------------------------------------------------------------

def test_contact_loss_action_1_discards_the_step_at_the_loss(new_slave):
    s = new_slave().init(excitation_frequency=10.0, contact_loss_action=1)
    k = 0
    with pytest.raises(FMICallException) as e:
        while k < 2000:
            s.fmu.doStep(k * H, H)
            k += 1
    assert e.value.status == DISCARD
    t_start = k * H
    t_loss = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
    assert t_start < t_loss < t_start + H
    assert s.fmu.getBooleanStatus(fmi2Terminated) is True
    assert s.fmu.getStatus(fmi2DoStepStatus) == DISCARD
    o = s.sample(["normal_force_wedge_side_frame", "normal_force_wedge_bolster"])
    assert min(o.values()) == pytest.approx(0.0, abs=1e-6)  # the normal force crosses zero
    assert any("contact_loss_action = 1: the step ends at this time" in m for m in s.warnings())
    with pytest.raises(FMICallException) as e2:
        s.fmu.doStep(t_loss, H)
    assert e2.value.status == ERROR
    s.fmu.terminate()

    # a second run that goes on (contact_loss_action = 0) loses contact at the same time
    ref = new_slave(name="goes_on").init(excitation_frequency=10.0)
    ref.run(t_start, H)
    ref.fmu.doStep(t_start, (t_loss - t_start) - 1e-9)
    assert not ref.get("contact_lost")
    ref.fmu.doStep(t_loss - 1e-9, 2e-9)
    assert ref.get("contact_lost")


def test_contact_loss_warns_once_per_episode_even_without_debug_logging(new_slave):
    s = new_slave(logging_on=False).init(excitation_frequency=10.0)
    r = s.run(2.0, H, ["contact_lost"])
    lost = r["contact_lost"]
    episodes = int(np.sum(lost[1:] & ~lost[:-1]))
    assert episodes >= 5
    warnings = s.warnings()
    assert len(warnings) == episodes
    assert all("contact lost" in m for m in warnings)


def test_contact_loss_action_2_logs_the_loss_and_returns_ok(new_slave):
    """For hosts that stop on any fmi2Warning (the Reference fmusim): the same run as with
    contact_loss_action = 0, bit for bit, with every step fmi2OK and each loss logged under
    logStatusWarning with status fmi2OK."""
    runs = {}
    for action in (0, 2):
        s = new_slave(name=f"action{action}", logging_on=False).init(
            excitation_frequency=10.0, contact_loss_action=action)
        statuses, trace = [], []
        for k in range(1000):
            statuses.append(s.fmu.fmi2DoStep(s.fmu.component, k * H, H, 1))
            trace.append(s.sample(["bolster_displacement", "contact_lost", "stick_count"]))
        notes = [(st, c, m) for st, c, m in s.messages if c == "logStatusWarning"]
        runs[action] = (statuses, trace, notes)
    (st0, tr0, notes0), (st2, tr2, notes2) = runs[0], runs[2]
    assert tr2 == tr0
    assert st0.count(1) >= 3 and set(st0) == {0, 1}, "action 0 warns at each loss"
    assert set(st2) == {0}, "action 2 never returns fmi2Warning"
    assert [m for _, _, m in notes2] == [m for _, _, m in notes0]
    assert len(notes2) == st0.count(1)
    assert all(st == 0 and "contact lost" in m for st, _, m in notes2)


# -- logging ------------------------------------------------------------------------------------

def test_event_logging_follows_set_debug_logging(new_slave):
    s = new_slave(logging_on=False).init(excitation_frequency=5.0)
    s.run(0.5, H)
    assert [m for m in s.messages if m[1] == "logEvents"] == []
    count_before = s.get("stick_count")
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.run(1.5, H)
    events = [m for _, c, m in s.messages if c == "logEvents"]
    assert len(events) > 10
    sticks = sum("-> stick" in m for m in events)
    assert sticks == s.get("stick_count") - count_before
    times = [float(m.split("t = ")[1].split(" s")[0]) for m in events]
    assert times == sorted(times) and 0.5 <= times[0] and times[-1] <= 1.5


def test_set_debug_logging_rejects_unknown_categories(new_slave):
    s = new_slave()
    with pytest.raises(FMICallException):
        s.fmu.setDebugLogging(True, ["logNoSuchThing"])
    s.fmu.setDebugLogging(True, ["logAll"])
    s.fmu.setDebugLogging(False, [])


# -- simulate_fmu ---------------------------------------------------------------------------

def test_simulate_fmu_with_default_settings(fmu_path, new_slave):
    r = simulate_fmu(str(fmu_path))
    assert r["time"][0] == 0.0 and r["time"][-1] == pytest.approx(2.0, abs=1e-12)
    assert np.all(np.diff(r["time"]) > 0)
    ref = new_slave().init()
    ref.run(2.0, H)
    assert r["bolster_displacement"][-1] == pytest.approx(ref.get("bolster_displacement"),
                                                          abs=1e-10)
    assert r["stick_count"][-1] == ref.get("stick_count")


def test_simulate_fmu_with_start_values(fmu_path):
    r = simulate_fmu(str(fmu_path), stop_time=2.0, output_interval=1e-3,
                     start_values={"excitation_frequency": 2.0},
                     output=["bolster_displacement", "sticking"])
    late = r["time"] > 1.0
    assert r["sticking"][late].all()
