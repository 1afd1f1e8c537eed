"""The FMI 3.0 FMU (target/fmu/fmi3/FrictionWedge.fmu) through fmpy's ``FMU3Slave``: it
validates; over fixed steps its outputs equal those of the FMI 2.0 Co-Simulation FMU bit for
bit (the default experiment and parameter variants, with an Enumeration set); bad calls are
refused with fmi3Error and a logged message and change nothing; FMU states round-trip to the
bit; directional, adjoint and output derivatives equal the FMI 2.0 ones."""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
import zipfile
from xml.etree import ElementTree
from ctypes import byref, c_bool, c_double, c_size_t
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi3 import (FMU3Model, FMU3Slave, fmi3ClockUpdateCallback,
                        fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback)
from fmpy.validation import validate_fmu
from fwtools import FMICallException, Slave
import fmudriver

FMU3 = fmudriver.FMU_DIR / "fmi3" / "FrictionWedge.fmu"
FMU2 = fmudriver.fmu_path()
ERROR = 3
H = 1e-3

#: Parameter variants (start values by name): Enumerations (stick_rule, contact_loss_action,
#: excitation_source) and Float64 parameters.
CASES = {
    "default": {},
    "coulomb_5Hz": {"stick_rule": 1, "excitation_frequency": 5.0},
    "20mm_notice": {"excitation_amplitude": 0.020, "contact_loss_action": 2},
    "friction_0.2": {"friction_coefficient_wedge_side_frame": 0.2,
                     "friction_coefficient_wedge_bolster": 0.2, "stick_rule": 1},
}


@pytest.fixture(scope="module")
def md3():
    if not FMU3.is_file():
        pytest.fail(f"{FMU3} is missing: build it with scripts/build-fmu --host-only",
                    pytrace=False)
    return read_model_description(str(FMU3))


@pytest.fixture(scope="module")
def unzip3(md3):
    return fmudriver.extract(FMU3).unzipdir


class Slave3:
    """One FMI 3.0 Co-Simulation instance with name-based access; ``messages`` collects the
    ``(status, category, text)`` of every log call of this instance."""

    def __init__(self, unzipdir, md, logging_on=False, **flags):
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName="fw3")
        self.fmu.instantiate(loggingOn=logging_on, logMessage=self._log, **flags)
        self.t = 0.0

    def _log(self, _env, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def errors(self):
        return [m for s, _, m in self.messages if s == ERROR]

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Float64":
                self.fmu.setFloat64([v.valueReference], [value])
            elif v.type == "Enumeration":
                self.fmu.setInt64([v.valueReference], [value])
            elif v.type == "Int32":
                self.fmu.setInt32([v.valueReference], [value])
            else:
                self.fmu.setBoolean([v.valueReference], [value])

    def get(self, name):
        v = self.vars[name]
        get = {"Float64": self.fmu.getFloat64, "Enumeration": self.fmu.getInt64,
               "Int32": self.fmu.getInt32, "Boolean": self.fmu.getBoolean}[v.type]
        return get([v.valueReference])[0]

    def init(self, **parameters):
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**parameters)
        self.fmu.exitInitializationMode()
        return self

    def run(self, t_end, h, names):
        """Fixed steps at t0 + k h; every name sampled at the start and after each step."""
        t0, n = self.t, int(round((t_end - self.t) / h))
        rows = [[self.get(x) for x in names]]
        for k in range(n):
            tc = t0 + k * h
            event, terminate, early, last = self.fmu.doStep(tc, h)
            assert not (event or terminate or early)
            assert last == tc + h, "the step ends at currentCommunicationPoint + h"
            self.t = t0 + (k + 1) * h
            rows.append([self.get(x) for x in names])
        return np.array(rows, dtype=float)

    def close(self):
        """fmi3Terminate where allowed, then fmi3FreeInstance (which unloads the library)."""
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()


def outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


def fmi2_run(start_values, stop, h, names):
    unzip2 = fmudriver.extract(FMU2).unzipdir
    with Slave(unzip2) as s:
        s.init(**start_values)
        r = s.run(stop, h, record=names)
    return np.array([r[n] for n in names], dtype=float).T


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


# -- the model description -----------------------------------------------------------------

def test_validates_and_describes_the_fmi2_model(md3):
    assert validate_fmu(str(FMU3)) == []
    md2 = read_model_description(str(FMU2))
    assert md3.fmiVersion == "3.0" and md3.guid == md2.guid
    with zipfile.ZipFile(FMU3) as z:
        cs = ElementTree.fromstring(z.read("modelDescription.xml")).find("CoSimulation")
    for flag in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUState",
                 "canSerializeFMUState", "providesDirectionalDerivatives",
                 "providesAdjointDerivatives"):
        assert cs.get(flag) == "true", flag
    for flag in ("hasEventMode", "mightReturnEarlyFromDoStep", "providesIntermediateUpdate"):
        assert cs.get(flag) == "false", flag
    with zipfile.ZipFile(FMU3) as z:
        assert "binaries/x86_64-linux/FrictionWedge.so" in z.namelist()
    assert md3.modelExchange.modelIdentifier == "FrictionWedge"
    assert md3.numberOfEventIndicators == md2.numberOfEventIndicators == 10
    time = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.valueReference, v.type) for v in time] == [("time", 0, "Float64")]
    names3 = {v.name: v.valueReference for v in md3.modelVariables
              if v.name != "time" and not v.name.startswith("event_indicator_")}
    assert names3 == {v.name: v.valueReference for v in md2.modelVariables}
    enums = {v.name: v.declaredType.name for v in md3.modelVariables
             if v.type == "Enumeration"}
    assert enums == {"excitation_source": "ExcitationSource", "solver_method": "Method",
                     "stick_rule": "StickRule", "contact_loss_action": "ContactLossAction"}
    items = {t.name: [(i.name, int(i.value)) for i in t.items] for t in md3.typeDefinitions}
    assert items["StickRule"] == [("Band", 0), ("Coulomb", 1)]
    units = {v.name: (v.unit, v.displayUnit) for v in md3.modelVariables}
    assert units["wedge_angle"] == ("rad", "deg")


# -- bit identity with FMI 2.0 CS ------------------------------------------------------------

@pytest.mark.parametrize("case", list(CASES))
def test_outputs_equal_the_fmi2_fmu_bit_for_bit(md3, unzip3, case):
    names = outputs(md3)
    ex = md3.defaultExperiment
    stop, h = (float(ex.stopTime), float(ex.stepSize)) if case == "default" else (0.6, H)
    s3 = Slave3(unzip3, md3).init(**CASES[case])
    try:
        r3 = s3.run(stop, h, names)
    finally:
        s3.close()
    r2 = fmi2_run(CASES[case], stop, h, names)
    assert r3.shape == r2.shape and r3.shape[0] == int(round(stop / h)) + 1
    same = bits(r3) == bits(r2)
    assert same.all(), [names[j] for j in np.where(~same.all(axis=0))[0]]
    assert r3[:, names.index("stick_count")].max() > 0


# -- refusals ------------------------------------------------------------------------------

def refused(s, call, *args):
    """``call(*args)`` fails with fmi3Error and logs a message naming the function."""
    before = len(s.errors())
    with pytest.raises(FMICallException) as e:
        call(*args)
    assert e.value.status == ERROR
    new = s.errors()[before:]
    assert new and new[-1].startswith(e.value.function), new
    return new[-1]


def test_bad_calls_are_refused_with_a_message_and_change_nothing(md3, unzip3):
    s = Slave3(unzip3, md3)
    f = s.fmu
    vr = {v.name: v.valueReference for v in md3.modelVariables}
    try:
        assert "InitializationMode" not in refused(s, f.doStep, 0.0, H)
        assert "not allowed in state Instantiated" in refused(s, f.doStep, 0.0, H)
        assert "unknown value reference 999" in refused(
            s, f.setFloat64, [999], [1.0])
        s.fmu.enterInitializationMode(startTime=0.0)
        assert "cannot be set" in refused(s, f.setFloat64, [vr["bolster_displacement"]], [1.0])
        assert "cannot be set" in refused(s, f.setBoolean, [vr["sticking"]], [True])
        assert "cannot be set" in refused(s, f.setFloat64, [0], [1.0])
        assert "is an Enumeration, not an Int32" in refused(
            s, f.setInt32, [vr["stick_rule"]], [1])
        assert "not a variable of type Float32" in refused(s, f.getFloat32, [vr["wedge_mass"]])
        assert f.getFloat32([]) == []
        f.setFloat64([vr["wedge_mass"]], [float("nan")])
        assert "wedge_mass" in refused(s, f.exitInitializationMode)
        f.setFloat64([vr["wedge_mass"]], [md3_start(md3, "wedge_mass")])
        f.exitInitializationMode()
        assert "unknown value reference 999" in refused(s, f.getFloat64, [999])
        assert "no event mode" in refused(s, f.enterEventMode)
        assert "Model Exchange" in refused(s, f.fmi3GetNumberOfContinuousStates, f.component,
                                           byref(c_size_t()))
        assert "not the current time" in refused(s, f.doStep, 0.5, H)
        assert "must be finite" in refused(s, f.doStep, 0.0, float("nan"))
        r = s.run(0.3, H, ["bolster_displacement", "stick_count"])
    finally:
        s.close()
    s2 = Slave3(unzip3, md3).init()
    try:
        assert bits(s2.run(0.3, H, ["bolster_displacement", "stick_count"])).tolist() \
            == bits(r).tolist(), "the refused calls changed the instance"
    finally:
        s2.close()


def md3_start(md, name):
    return float(next(v.start for v in md.modelVariables if v.name == name))


def test_event_mode_and_scheduled_execution_are_refused_at_instantiation(md3, unzip3):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave3(unzip3, md3, eventModeUsed=True)
    fmu = FMU3Slave(guid=md3.guid, unzipDirectory=unzip3, modelIdentifier="FrictionWedge",
                    instanceName="se")
    messages = []
    from fmpy.fmi3 import fmi3LogMessageCallback
    cb = fmi3LogMessageCallback(lambda _e, s, c, m: messages.append(m.decode()))
    assert not fmu.fmi3InstantiateScheduledExecution(
        b"se", md3.guid.encode(), b"", False, False, None, cb, fmi3ClockUpdateCallback(),
        fmi3LockPreemptionCallback(), fmi3UnlockPreemptionCallback())
    assert "no Scheduled Execution" in messages[-1]
    assert not fmu.fmi3InstantiateModelExchange(b"me", b"{wrong}", b"", False, False, None, cb)
    assert "does not match" in messages[-1]
    fmu.freeLibrary()


def test_early_return_allowed_runs_as_without_it(md3, unzip3):
    names = ["bolster_displacement", "stick_count", "sticking"]
    runs = []
    for early in (False, True):
        s = Slave3(unzip3, md3, earlyReturnAllowed=early).init(stick_rule=1)
        try:
            runs.append(s.run(0.4, H, names))
        finally:
            s.close()
    assert bits(runs[0]).tolist() == bits(runs[1]).tolist()


# -- FMU state --------------------------------------------------------------------------------

def test_fmu_state_round_trips_to_the_bit(md3, unzip3):
    names = ["bolster_displacement", "bolster_velocity", "stick_count", "sticking"]
    s = Slave3(unzip3, md3).init(excitation_frequency=5.0)
    other = Slave3(unzip3, md3)
    try:
        s.run(0.2, H, names)
        state = s.fmu.getFMUState()
        blob = s.fmu.serializeFMUState(state)
        first = s.run(0.5, H, names)
        s.fmu.setFMUState(state)
        s.t = 0.2
        again = s.run(0.5, H, names)
        assert bits(first).tolist() == bits(again).tolist()
        copy = other.fmu.deserializeFMUState(blob)
        other.fmu.setFMUState(copy)
        other.t = 0.2
        assert bits(other.run(0.5, H, names)).tolist() == bits(first).tolist()
        bad = bytearray(blob)
        bad[-1] ^= 1
        assert "CRC" in refused(s, s.fmu.deserializeFMUState, bytes(bad))
        s.fmu.freeFMUState(state)
        other.fmu.freeFMUState(copy)
    finally:
        s.close()
        other.close()


def test_an_fmi2_state_is_refused(md3, unzip3):
    unzip2 = fmudriver.extract(FMU2).unzipdir
    with Slave(unzip2) as s2:
        s2.init()
        st = s2.fmu.getFMUstate()
        blob2 = s2.fmu.serializeFMUstate(st)
        s2.fmu.freeFMUstate(st)
    s = Slave3(unzip3, md3).init()
    try:
        assert "version" in refused(s, s.fmu.deserializeFMUState, bytes(blob2))
    finally:
        s.close()


# -- derivatives ------------------------------------------------------------------------------

def test_directional_adjoint_and_output_derivatives_equal_fmi2(md3, unzip3):
    md2 = read_model_description(str(FMU2))
    inputs = [v.valueReference for v in md2.modelVariables
              if v.causality == "input" and v.type == "Real"]
    outs = [v.valueReference for v in md2.modelVariables
            if v.causality == "output" and v.type == "Real"]
    params = {"excitation_source": 1, "stick_rule": 1}
    unzip2 = fmudriver.extract(FMU2).unzipdir
    with Slave(unzip2) as s2:
        s2.init(**params)
        s2.run(0.1, H)
        j2 = [s2.fmu.getDirectionalDerivative(outs, inputs, list(e))
              for e in np.eye(len(inputs))]
        d2 = s2.fmu.getRealOutputDerivatives(outs[:3], [1, 1, 1])
    s = Slave3(unzip3, md3).init(**params)
    try:
        s.run(0.1, H, [])
        j3 = [s.fmu.getDirectionalDerivative(outs, inputs, list(e))
              for e in np.eye(len(inputs))]
        # sensitivityᵀ = seedᵀ J: one seed per unknown, one sensitivity per known (fmpy's
        # default nSensitivity is the number of unknowns, so it is given).
        adj = [s.fmu.getAdjointDerivative(outs, inputs, list(e), nSensitivity=len(inputs))
               for e in np.eye(len(outs))]
        d3 = s.fmu.getOutputDerivatives(outs[:3], [1, 1, 1])
        assert "is not a known here" in refused(s, s.fmu.getDirectionalDerivative, outs, outs,
                                         [1.0] * len(outs))
    finally:
        s.close()
    assert bits(j3).tolist() == bits(j2).tolist()
    assert np.array_equal(np.array(adj), np.array(j3).T)
    assert struct.pack("3d", *d3) == struct.pack("3d", *d2)


# -- the binaries ---------------------------------------------------------------------------

FMI3_FUNCTIONS = sorted(set(re.findall(
    r"fn (fmi3\w+)\(", (fmudriver.ROOT / "crates/fmi3-slave/src/functions.rs").read_text())))
#: FMI 3.0 platform tuple: (file name, nm or objdump).
BINARIES = {
    "x86_64-linux": ("FrictionWedge.so", "nm"),
    "aarch64-linux": ("FrictionWedge.so", "aarch64-linux-gnu-nm"),
    "x86_64-windows": ("FrictionWedge.dll", "x86_64-w64-mingw32-objdump"),
}


def exports(path: Path, tool: str) -> list[str]:
    if tool.endswith("objdump"):
        out = subprocess.run([tool, "-p", str(path)], capture_output=True, text=True,
                             check=True).stdout
        table = out.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
        return sorted(re.findall(r"^\s+\[\s*\d+\]\s+(\S+)$", table, re.MULTILINE))
    out = subprocess.run([tool, "-D", "--defined-only", str(path)], capture_output=True,
                         text=True, check=True).stdout
    return sorted(line.split()[-1] for line in out.splitlines() if line.strip())


def test_every_binary_exports_exactly_the_75_fmi3_functions(md3, tmp_path):
    assert len(FMI3_FUNCTIONS) == 75
    with zipfile.ZipFile(FMU3) as z:
        names = z.namelist()
        packed = [p for p, (f, _) in BINARIES.items() if f"binaries/{p}/{f}" in names]
        assert "x86_64-linux" in packed, names
        for platform in packed:
            name, tool = BINARIES[platform]
            if shutil.which(tool) is None:
                continue
            lib = Path(z.extract(f"binaries/{platform}/{name}", tmp_path))
            assert exports(lib, tool) == FMI3_FUNCTIONS, platform
    assert {n.split("/")[1] for n in names if n.startswith("binaries/")} == set(packed)


def test_contact_loss_action_1_discards_at_the_loss_time_of_fmi2(md3, unzip3):
    """fmi3Discard with terminateSimulation and lastSuccessfulTime the FMI 2.0 FMU's
    fmi2LastSuccessfulTime, to the bit; then only fmi3Terminate goes on."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime
    params = {"excitation_frequency": 10.0, "contact_loss_action": 1}
    unzip2 = fmudriver.extract(FMU2).unzipdir
    with Slave(unzip2) as s2:
        s2.init(**params)
        k2 = 0
        with pytest.raises(FMICallException):
            while k2 < 2000:
                s2.fmu.doStep(k2 * H, H)
                k2 += 1
        t2 = s2.fmu.getRealStatus(fmi2LastSuccessfulTime)
    s = Slave3(unzip3, md3).init(**params)
    raw = s.fmu._functions["fmi3DoStep"]  # the status without fmpy's exception
    flags = [c_bool(), c_bool(), c_bool()]
    last = c_double()
    try:
        for k in range(2000):
            status = raw(s.fmu.component, k * H, H, True, *map(byref, flags), byref(last))
            if status != 0:
                break
        assert (status, k) == (2, k2)
        assert [f.value for f in flags] == [False, True, False]
        assert struct.pack("d", last.value) == struct.pack("d", t2)
        assert "not allowed" in refused(s, s.fmu.doStep, last.value, H)
        assert any("contact_loss_action = 1" in m for _, _, m in s.messages)
    finally:
        s.close()


# -- Model Exchange ---------------------------------------------------------------------------

ME_CASES = {
    "default": {},
    "coulomb_5Hz": {"stick_rule": 1, "excitation_frequency": 5.0},
    "10mm_inputs_off": {"excitation_amplitude": 0.010, "contact_loss_action": 2},
}


@pytest.mark.parametrize("case", list(ME_CASES))
@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_model_exchange_equals_the_fmi2_model_exchange_run_bit_for_bit(md3, case, solver):
    """fmpy integrates both FMUs as Model Exchange with the same solver and settings: one
    implementation behind both versions, so the same numbers to the bit."""
    names = ["bolster_displacement", "bolster_velocity", "friction_energy", "stick_count",
             "sticking"]
    kw = dict(fmi_type="ModelExchange", solver=solver, relative_tolerance=1e-10,
              output_interval=1e-3, stop_time=0.4, output=names,
              start_values=ME_CASES[case])
    if solver == "Euler":
        kw["step_size"] = 1e-5
    r3 = simulate_fmu(str(FMU3), **kw)
    r2 = simulate_fmu(str(FMU2), **kw)
    assert len(r3) == len(r2)
    for n in ["time"] + names:
        a, b = np.asarray(r3[n], dtype=float), np.asarray(r2[n], dtype=float)
        assert np.array_equal(bits(a), bits(b)), n
    assert r3["stick_count"][-1] > 0


def test_model_exchange_calls_and_wrong_interface_calls(md3, unzip3):
    """The indicator variables read what fmi3GetEventIndicators gives; a Co-Simulation
    function on a Model Exchange instance, a wrong array length, a set of an indicator, and
    a Model Exchange state or function on a Co-Simulation instance are refused."""
    vr = {v.name: v.valueReference for v in md3.modelVariables}
    fmu = FMU3Model(guid=md3.guid, unzipDirectory=unzip3, modelIdentifier="FrictionWedge",
                    instanceName="me3")
    messages = []
    fmu.instantiate(logMessage=lambda _e, s, c, m: messages.append((s, m.decode())))
    me = type("Log", (), {"errors": lambda self: [m for st, m in messages if st == ERROR]})()
    try:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        assert not any(fmu.updateDiscreteStates()[:2])
        fmu.enterContinuousTimeMode()
        assert (fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators()) == (5, 10)
        z, x, dx = (c_double * 10)(), (c_double * 5)(), (c_double * 5)()
        fmu.getEventIndicators(z, 10)
        indicators = [vr[f"event_indicator_{k}"] for k in range(10)]
        assert fmu.getFloat64(indicators) == list(z)
        fmu.getContinuousStates(x, 5)
        assert list(x)[:2] == fmu.getFloat64([vr["bolster_displacement"],
                                              vr["bolster_velocity"]])
        outs = [byref(c_bool()) for _ in range(3)] + [byref(c_double())]
        assert "is a Co-Simulation function" in refused(
            me, fmu.fmi3DoStep, fmu.component, 0.0, H, True, *outs)
        assert "cannot be set" in refused(me, fmu.setFloat64, [indicators[0]], [1.0])
        assert "nContinuousStates = 4" in refused(me, fmu.setContinuousStates, x, 4)
        fmu.setTime(1e-3)
        fmu.setContinuousStates(x, 5)
        fmu.getContinuousStateDerivatives(dx, 5)
        assert np.all(np.isfinite(list(dx)))
        state = fmu.getFMUState()
        blob = fmu.serializeFMUState(state)
        fmu.freeFMUState(state)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    s = Slave3(unzip3, md3).init()
    try:
        copy = s.fmu.deserializeFMUState(blob)
        assert "one of a Model Exchange instance" in refused(s, s.fmu.setFMUState, copy)
        assert "is a Model Exchange function" in refused(s, s.fmu.fmi3SetTime,
                                                         s.fmu.component, 0.0)
    finally:
        s.close()
