"""Hostile input: magnitudes outside the model's limits, bounded work, refused calls that change
nothing, re-validated FMU states, callbacks and logging (the five findings of issue #16).

"Unchanged" is checked on the serialized FMU state, byte for byte; "bounded" by the suite's
watchdog (conftest.TEST_TIMEOUT_S), not by timing assertions.
"""

from __future__ import annotations

import struct
import zlib
from ctypes import byref

import numpy as np
import pytest
import fmudriver
from fwtools import FMICallException, Slave

ERROR = 3
H = 1e-3

#: The documented limits (README, "Limits"), written out independently of the Rust constants.
MAX_LENGTH = 1e3            # m
MAX_OMEGA = 1e5             # rad/s
MAX_VELOCITY = MAX_LENGTH * MAX_OMEGA
MAX_ACCELERATION = MAX_VELOCITY * MAX_OMEGA
MAX_FORCE = 1e9 * MAX_ACCELERATION


def snapshot(s: Slave) -> bytes:
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    return bytes(blob)


def refused(s: Slave, call, *args) -> str:
    """Runs ``call(*args)``, expects fmi2Error and an unchanged instance; returns the message."""
    before = snapshot(s)
    n = len(s.errors())
    with pytest.raises(FMICallException) as e:
        call(*args)
    assert e.value.status == ERROR
    assert snapshot(s) == before, "a refused call changed the instance"
    new = s.errors()[n:]
    assert new, "a refused call logged nothing"
    return new[-1]


def outputs(s: Slave) -> np.ndarray:
    names = [v.name for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"]
    return np.array([s.get(n) for n in names])


# -- 1. huge values are refused where they are set --------------------------------------------

@pytest.mark.parametrize("name, value, limit", [
    ("bolster_external_force", -1e300, "1e22"),
    ("bolster_external_force", 2 * MAX_FORCE, "1e22"),
    ("side_frame_acceleration", 1e300, "1e13"),
    ("side_frame_velocity", -1e200, "1e8"),
    ("side_frame_displacement", 1.5e3, "1e3"),
])
def test_huge_input_is_refused_with_its_range(new_slave, name, value, limit):
    s = new_slave().init(excitation_source=1)
    message = refused(s, lambda: s.set(**{name: value}))
    assert name in message and limit in message, message


@pytest.mark.parametrize("order, value", [(1, 1e300), (1, -1e300), (2, 1e40), (3, -1e50)])
def test_huge_input_derivative_is_refused(new_slave, order, value):
    s = new_slave().init(excitation_source=1)
    vr = s.vr("bolster_external_force")
    message = refused(s, s.fmu.setRealInputDerivatives, [vr], [order], [value])
    assert "bolster_external_force" in message and f"order {order}" in message, message


@pytest.mark.parametrize("name, value", [
    ("bolster_mass", 1e300),
    ("wedge_mass", 1e300),
    ("wedge_mass", 1e-300),
    ("excitation_frequency", 1e300),
    ("excitation_frequency", 2e4),          # 2 pi f > 1e5 rad/s
    ("bolster_spring_stiffness", 1e300),
    ("wedge_spring_stiffness", 1e13),
    ("excitation_amplitude", 1e4),
    ("wedge_spring_offset", -2e3),
    ("initial_bolster_velocity", 1e9),
    ("initial_bolster_displacement", 1e300),
    ("gravity", 1e4),
    ("bolster_static_load", 1e300),
])
def test_huge_parameter_is_refused_at_initialization_then_correctable(new_slave, name, value):
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(**{name: value})
    message = refused(s, s.fmu.exitInitializationMode)
    assert "valid" in message, message
    # Corrected, the same instance initializes and runs (issue #18: correct and go on).
    s.set(**{name: float(s.vars[name].start)})
    s.fmu.exitInitializationMode()
    s.run(0.01, H)
    assert np.isfinite(outputs(s)).all()


def test_derived_frequency_is_bounded(new_slave):
    """Each parameter in its own range, but sqrt(K_b/M_b) = 1e6 rad/s is beyond 1e5."""
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(bolster_mass=1e-6, bolster_spring_stiffness=1e6)
    message = refused(s, s.fmu.exitInitializationMode)
    assert "natural angular frequency" in message and "1e5" in message, message


# -- bounded work ----------------------------------------------------------------------------

@pytest.mark.parametrize("h", [1e300, 1e6])
def test_step_beyond_the_work_limit_is_refused_at_once(new_slave, h):
    s = new_slave().init()
    message = refused(s, s.fmu.doStep, 0.0, h)
    assert "work limit" in message, message
    # The documented largest step at these parameters is accepted afterwards (the message
    # names it), and a 1 ms step goes on as before.
    limit = float(message.rsplit("up to ", 1)[1].split(" s")[0])
    assert 1e3 < limit < 1e5
    s.run(0.01, H)


def test_rk4_step_beyond_its_work_limit_is_refused(new_slave):
    s = new_slave().init(solver_method=1)
    message = refused(s, s.fmu.doStep, 0.0, 1e3)
    assert "RK4" in message and "work limit" in message, message


def test_extreme_valid_inputs_run_linearly_with_finite_outputs(new_slave):
    """At 1e21 and 1e22 N the offsets and gravity are negligible: the motion is the linear
    response, so it scales with the force (an independent check of precision at the limit)."""
    runs = []
    for force in (MAX_FORCE / 10, MAX_FORCE):
        s = new_slave().init(excitation_source=1)
        s.set(bolster_external_force=force)
        rec = s.run(0.02, H, record=["bolster_displacement", "bolster_velocity"])
        assert np.isfinite(outputs(s)).all()
        runs.append(rec)
    for name in ("bolster_displacement", "bolster_velocity"):
        a, b = runs[0][name], runs[1][name]
        np.testing.assert_allclose(b, 10 * a, rtol=1e-9, atol=1e-9 * np.abs(b).max())


@pytest.mark.parametrize("name", ["excitation_amplitude", "excitation_frequency"])
def test_subnormal_excitation_keeps_isolation_rates_finite(new_slave, name):
    """The fuzzer's finding: the smallest subnormal amplitude (or frequency) makes a ψ² round to
    0 in eq (22); the isolation rates stay within ±300 dB instead of going infinite."""
    s = new_slave().init(**{name: 5e-324})
    s.run(0.15 if name == "excitation_amplitude" else 0.05, 0.05)
    assert np.isfinite(outputs(s)).all()
    for rate in ("isolation_rate", "isolation_rate_with_offset", "harmonic_balance_isolation_rate"):
        assert abs(s.get(rate)) <= 300.0


def test_largest_input_derivatives_keep_outputs_finite(new_slave):
    s = new_slave().init(excitation_source=1)
    vr = s.vr("bolster_external_force")
    for order in (1, 2, 3):
        s.fmu.setRealInputDerivatives([vr], [order], [-MAX_FORCE * MAX_OMEGA ** order])
    try:
        s.step(H)
    except FMICallException:
        assert any("the instance is unchanged" in m for m in s.errors())
    assert np.isfinite(outputs(s)).all()


# -- 2. a refused step changes nothing ----------------------------------------------------------

def test_refused_step_after_new_inputs_restores_everything(new_slave):
    """fmi2DoStep applies the inputs before it integrates: a refusal must undo that too."""
    s = new_slave().init(excitation_source=1)
    s.run(0.05, H)
    s.set(side_frame_acceleration=3.0, bolster_external_force=-2.0)
    vr = s.vr("bolster_external_force")
    s.fmu.setRealInputDerivatives([vr], [1], [40.0])
    before = snapshot(s)
    refused(s, s.fmu.doStep, s.t, 1e300)
    # Going on from the refusal gives the run that never saw it.
    twin = new_slave()
    twin.fmu.setFMUstate(twin.fmu.deSerializeFMUstate(before))
    twin.t = s.t
    for slave in (s, twin):
        slave.trace = []
        for _ in range(20):
            slave.step(H)
            slave.trace.append(slave.get("bolster_displacement"))
    assert s.trace == twin.trace


# -- 4. deserialized states are validated -------------------------------------------------------

def with_crc(blob: bytes) -> bytes:
    body = blob[:-4]
    return body + struct.pack("<I", zlib.crc32(body))


@pytest.mark.parametrize("name, value", [("bolster_mass", 1e300), ("excitation_frequency", 1e300),
                                         ("wedge_spring_stiffness", -2550.6)])
def test_state_with_a_forged_parameter_is_refused(new_slave, name, value):
    s = new_slave().init()
    s.run(0.01, H)
    blob = snapshot(s)
    old = struct.pack("<d", s.get(name))
    assert blob.count(old) == 1
    forged = with_crc(blob.replace(old, struct.pack("<d", value)))
    n = len(s.errors())
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(forged)
    assert any(name in m for m in s.errors()[n:]), s.errors()[n:]
    assert snapshot(s) == blob


def test_state_with_a_forged_displacement_is_refused(new_slave):
    s = new_slave().init()
    s.run(0.013, H)
    blob = snapshot(s)
    old = struct.pack("<d", s.get("bolster_displacement"))
    assert blob.count(old) >= 1
    forged = with_crc(blob.replace(old, struct.pack("<d", 1e300)))
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(forged)
    assert snapshot(s) == blob


# -- 5. callbacks and logging -------------------------------------------------------------------

def raw_instantiate(unzipdir, md, fmu_type=1, callbacks=None, name=b"raw"):
    fmu = fmudriver.load(unzipdir, md, "raw")
    try:
        ptr = fmu.fmi2Instantiate(name, fmu_type, md.guid.encode(), b"file:///",
                                  callbacks, 0, 0)
        if ptr:
            fmu.fmi2FreeInstance(ptr)
        return ptr
    finally:
        fmu.freeLibrary()


def test_instantiate_without_callbacks_or_logger_returns_null(unzipdir, model_description):
    assert raw_instantiate(unzipdir, model_description, callbacks=None) is None
    cb = fmudriver.callbacks()
    cb.logger = type(cb.logger)()     # a NULL logger
    assert raw_instantiate(unzipdir, model_description, callbacks=byref(cb)) is None
    cb = fmudriver.callbacks()
    assert raw_instantiate(unzipdir, model_description, callbacks=byref(cb)) is not None


@pytest.mark.parametrize("fmu_type", [5, -1])
def test_instantiate_with_an_fmu_type_not_offered_returns_null_and_says_why(
        unzipdir, model_description, fmu_type):
    messages = []
    fmudriver.ROUTES["typed"] = messages
    cb = fmudriver.callbacks()
    assert raw_instantiate(unzipdir, model_description, fmu_type & 0xFFFFFFFF,
                           byref(cb), name=b"typed") is None
    assert any("is neither fmi2ModelExchange nor fmi2CoSimulation" in m for _, _, m in messages), \
        messages


def test_errors_are_logged_with_logging_off_until_the_host_turns_them_off(new_slave):
    s = new_slave(logging_on=False).init()
    with pytest.raises(FMICallException):
        s.fmu.doStep(1.0, H)
    assert len(s.errors()) == 1
    s.fmu.setDebugLogging(False, [])
    with pytest.raises(FMICallException):
        s.fmu.doStep(1.0, H)
    assert len(s.errors()) == 2, "fmi2SetDebugLogging(false) with no category keeps errors"
    s.fmu.setDebugLogging(False, ["logStatusError"])
    with pytest.raises(FMICallException):
        s.fmu.doStep(1.0, H)
    assert len(s.errors()) == 2
    s.fmu.setDebugLogging(True, ["logStatusError"])
    with pytest.raises(FMICallException):
        s.fmu.doStep(1.0, H)
    assert len(s.errors()) == 3


def test_enabling_only_event_logging_keeps_warnings(new_slave):
    """logEvents on its own switches on events; contact-loss warnings still arrive."""
    s = new_slave(logging_on=True)
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.init(excitation_frequency=10.0)
    s.run(1.0, H)
    assert s.warnings(), "the contact-loss warning was dropped"
    assert any(c == "logEvents" for _, c, _ in s.messages)
    s.fmu.setDebugLogging(False, ["logStatusWarning"])
    n = len(s.warnings())
    s.run(3.0, H)
    assert len(s.warnings()) == n


def test_refusals_are_unchanged_for_every_refused_setter(new_slave):
    """A batch with one bad value changes none of the good ones before it."""
    s = new_slave().init(excitation_source=1)
    vrs = [s.vr("side_frame_acceleration"), s.vr("bolster_external_force")]
    refused(s, s.fmu.setReal, vrs, [1.0, 1e300])
    assert s.get("side_frame_acceleration") == 0.0


# -- the same promises for the companions (CarBody, TrackIrregularity) --------------------------

@pytest.fixture(scope="module")
def companion_fmus(tmp_path_factory):
    out = {}
    for ident in ("CarBody", "TrackIrregularity"):
        path = fmudriver.fmu_path(ident)
        if not path.is_file():
            pytest.fail(f"{path} is missing: build it with scripts/build-fmu --host-only")
        out[ident] = fmudriver.extract(path, tmp_path_factory.mktemp(ident))
    return out


@pytest.fixture
def companion(companion_fmus):
    """``companion(ident)``: an instantiated companion :class:`Slave`, freed after the test."""
    created = []

    def make(ident):
        s = Slave(companion_fmus[ident].unzipdir, companion_fmus[ident].md, name=ident)
        created.append(s)
        return s

    yield make
    for s in reversed(created):
        s.close()


def test_car_body_refuses_huge_inputs_and_derivatives(companion):
    s = companion("CarBody").init()
    vr = s.vr("front_left_bolster_displacement")
    assert "1e3" in refused(s, s.fmu.setReal, [vr], [1e300])
    for order, value in [(1, -1e300), (1, 1e300), (3, 1e40)]:
        message = refused(s, s.fmu.setRealInputDerivatives, [vr], [order], [value])
        assert f"order {order}" in message, message
    vel = s.vr("rear_right_bolster_velocity")
    s.fmu.setRealInputDerivatives([vel], [1], [-1e12])   # within 1e8 m/s * 1e5 1/s
    s.step(H)
    assert np.isfinite(outputs(s)).all()


@pytest.mark.parametrize("ident, name, value", [
    ("CarBody", "car_body_mass", 1e300), ("CarBody", "car_body_mass", 1e-300),
    ("CarBody", "center_plate_stiffness", 1e300), ("CarBody", "center_plate_damping", 1e300),
    ("CarBody", "car_body_pitch_inertia", 1e300), ("CarBody", "initial_bounce_velocity", 1e300),
    ("CarBody", "car_body_mass", 1e-3),    # in range, but sqrt(2k/M) = 1.3e6 > 1e5 1/s
    ("TrackIrregularity", "speed", 1e300), ("TrackIrregularity", "shortest_wavelength", 1e-300),
    ("TrackIrregularity", "fade_in_distance", float("inf")),
    ("TrackIrregularity", "fade_in_distance", 5e-324)])
def test_companion_huge_parameter_is_refused_unchanged_and_correctable(companion, ident, name,
                                                                       value):
    s = companion(ident)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(**{name: value})
    message = refused(s, s.fmu.exitInitializationMode)
    assert "valid" in message, message
    s.set(**{name: float(s.vars[name].start)})
    s.fmu.exitInitializationMode()
    s.run(0.01, H)
    assert np.isfinite(outputs(s)).all()


@pytest.mark.parametrize("ident", ["CarBody", "TrackIrregularity"])
def test_companion_step_beyond_the_work_limit_is_refused(companion, ident):
    s = companion(ident).init()
    s.run(0.005, H)
    if ident == "CarBody":
        assert "work limit" in refused(s, s.fmu.doStep, s.t, 1e300)
    else:
        # The track has no dynamics: any step is one evaluation; 1e300 s is far past the
        # profile's last finite position, so the step is refused as non-finite output or done.
        try:
            s.fmu.doStep(s.t, 1e300)
        except FMICallException:
            assert s.errors()
        else:
            assert np.isfinite(outputs(s)).all()


@pytest.mark.parametrize("ident, name, value", [
    ("CarBody", "car_body_mass", 1e300), ("CarBody", "center_plate_stiffness", -1.0),
    ("TrackIrregularity", "speed", 1e300)])
def test_companion_state_with_a_forged_parameter_is_refused(companion, ident, name, value):
    s = companion(ident).init()
    s.run(0.005, H)
    blob = snapshot(s)
    old = struct.pack("<d", s.get(name))
    assert blob.count(old) >= 1      # the settings, and the running model's copy
    forged = with_crc(blob.replace(old, struct.pack("<d", value)))
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(forged)
    assert snapshot(s) == blob
