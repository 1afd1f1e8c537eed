"""The packaged FMU, its model description, start values, calculated parameters and
output derivatives."""

from __future__ import annotations

import ctypes
import math
import re
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT
from fwtools import DEFAULTS, PAPER_COEFFICIENTS, REAL_PARAMETERS, FMICallException, Reference

FMI2_CS_FUNCTIONS = """
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate
fmi2Reset fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal
fmi2SetInteger fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate
fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
fmi2GetBooleanStatus fmi2GetStringStatus
""".split()

FMI2_ME_FUNCTIONS = """
fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep
fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators
fmi2GetContinuousStates fmi2GetNominalsOfContinuousStates
""".split()


# -- the archive -------------------------------------------------------------------------

def test_validate_fmu_reports_no_problems(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_archive_contents(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
        assert z.testzip() is None
    for required in ("modelDescription.xml", "binaries/linux64/FrictionWedge.so",
                     "documentation/index.html"):
        assert required in names


def test_binary_exports_the_34_cosimulation_and_10_model_exchange_functions(unzipdir):
    lib = ctypes.CDLL(str(unzipdir / "binaries" / "linux64" / "FrictionWedge.so"))
    assert len(FMI2_CS_FUNCTIONS) == 34 and len(FMI2_ME_FUNCTIONS) == 10
    missing = [f for f in FMI2_CS_FUNCTIONS + FMI2_ME_FUNCTIONS if not hasattr(lib, f)]
    assert missing == []
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.fmi2GetTypesPlatform() == b"default"


def test_packaged_model_description_is_the_repository_copy(fmu_path):
    """modelDescription/modelDescription.xml is generated with the FMU: a stale copy (or a
    stale FMU) shows up here."""
    with zipfile.ZipFile(fmu_path) as z:
        packaged = z.read("modelDescription.xml").decode()
    assert packaged == (REPO_ROOT / "modelDescription" / "modelDescription.xml").read_text()


def test_documentation_lists_every_variable(fmu_path, model_description):
    with zipfile.ZipFile(fmu_path) as z:
        html = z.read("documentation/index.html").decode()
    rows = re.findall(r"<tr><td><code>([a-z_0-9]+)</code></td><td>(\d+)</td><td>(\w+)</td>"
                      r"<td>(\w+)</td>", html)
    documented = {name: (int(vr), ty, causality) for name, vr, ty, causality in rows}
    expected = {v.name: (v.valueReference, v.type, v.causality)
                for v in model_description.modelVariables}
    assert documented == expected


def test_model_description_structure(model_description):
    md = model_description
    cs = md.coSimulation
    assert md.fmiVersion == "2.0"
    assert cs.modelIdentifier == "FrictionWedge"
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canHandleVariableCommunicationStepSize and cs.canInterpolateInputs
    assert cs.maxOutputDerivativeOrder == 2
    assert not cs.canBeInstantiatedOnlyOncePerProcess
    de = md.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 2.0, 0.001)
    vrs = [(v.type, v.valueReference) for v in md.modelVariables]
    assert len(vrs) == len(set(vrs)), "duplicate value references"
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {u.variable.name for u in md.outputs} == outputs
    initial = {u.variable.name for u in md.initialUnknowns}
    calculated = {v.name for v in md.modelVariables if v.causality == "calculatedParameter"}
    derivatives = {u.variable.name for u in md.derivatives}
    states = {u.variable.derivative.name for u in md.derivatives}
    assert initial == outputs | calculated | derivatives | states
    assert md.modelExchange.modelIdentifier == cs.modelIdentifier
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == {"side_frame_displacement", "side_frame_velocity",
                      "side_frame_acceleration", "bolster_external_force"}
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["wedge_angle"] == units["side_frame_angle"] == "rad"
    assert units["bolster_displacement"] == "m" and units["force_on_side_frame"] == "N"
    assert units["friction_energy"] == "J" and units["natural_frequency"] == "Hz"


# -- start values ------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(DEFAULTS))
def test_parameter_start_values_are_table_1(model_description, name):
    v = {v.name: v for v in model_description.modelVariables}[name]
    assert v.causality == "parameter" and v.variability == "fixed"
    assert float(v.start) == pytest.approx(DEFAULTS[name], rel=1e-15, abs=0)


def test_integer_parameters_start_at_zero(model_description):
    v = {v.name: v for v in model_description.modelVariables}
    for name in ("excitation_source", "solver_method", "stick_rule", "contact_loss_action"):
        assert v[name].type == "Integer" and int(v[name].start) == 0


def test_binary_defaults_equal_the_start_values(new_slave, model_description):
    """The values an untouched instance reports equal the modelDescription start values
    (the binary and the XML agree)."""
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    for v in model_description.modelVariables:
        if v.causality in ("parameter", "input"):
            got = s.get(v.name)
            start = float(v.start) if v.type == "Real" else int(v.start)
            assert got == start, v.name


# -- calculated parameters ---------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(PAPER_COEFFICIENTS))
def test_coefficients_match_the_paper(new_slave, name):
    s = new_slave().init()
    assert s.get(name) == pytest.approx(PAPER_COEFFICIENTS[name], abs=5e-5)


def test_coefficients_available_in_initialization_mode(new_slave):
    """Calculated parameters are InitialUnknowns: readable before exitInitializationMode,
    and they follow the parameters set there."""
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    assert s.get("coefficient_f_up") == pytest.approx(PAPER_COEFFICIENTS["coefficient_f_up"],
                                                      abs=5e-5)
    s.set(bolster_mass=2.8)
    assert s.get("natural_frequency") == pytest.approx(math.sqrt(5101.2 / 2.8) / (2 * math.pi),
                                                       rel=1e-14)


def test_natural_frequency(new_slave):
    s = new_slave().init()
    assert s.get("natural_frequency") == pytest.approx(
        math.sqrt(5101.2 / 0.7) / (2 * math.pi), rel=1e-14)


def test_frictionless_coefficients_match_lagrangian_mechanics(new_slave):
    """With mu = 0 both sliding laws reduce to the conservative one-coordinate system of
    fwtools.Reference: f = omega^2/omega0^2, h, l from the potential."""
    other = dict(wedge_angle=math.radians(30.0), side_frame_angle=math.radians(-6.0),
                 wedge_mass=0.3, bolster_spring_offset=0.001)
    for params in ({}, other):
        ref = Reference(**params, friction_coefficient_wedge_side_frame=0.0,
                        friction_coefficient_wedge_bolster=0.0)
        s = new_slave().init(**params, friction_coefficient_wedge_side_frame=0.0,
                             friction_coefficient_wedge_bolster=0.0)
        f, h, l = ref.frictionless_coefficients()
        for mode in ("up", "down"):
            assert s.get(f"coefficient_f_{mode}") == pytest.approx(f, rel=1e-12)
            assert s.get(f"coefficient_h_{mode}") == pytest.approx(h, rel=1e-12)
            assert s.get(f"coefficient_l_{mode}") == pytest.approx(l, rel=1e-12)


def harmonic_balance(c, amplitude, frequency, omega0, g):
    """First-order harmonic balance of y'' + f(+-) y = -h(+-) - l(+-)(1 - a psi^2 cos psi tau)
    with y = Y cos(psi tau + theta), derived by Galerkin projection on cos and sin."""
    a = omega0 ** 2 / g * amplitude
    psi = 2 * math.pi * frequency / omega0
    lsum = c["coefficient_l_up"] + c["coefficient_l_down"]
    delta = (c["coefficient_l_up"] - c["coefficient_l_down"]
             + c["coefficient_h_up"] - c["coefficient_h_down"])
    sin_theta = -4 * delta / (math.pi * a * psi ** 2 * lsum)
    cos_theta = math.sqrt(1 - sin_theta ** 2)
    y = a * psi ** 2 * lsum * cos_theta / (
        c["coefficient_f_up"] + c["coefficient_f_down"] - 2 * psi ** 2)
    return abs(y) * g / omega0 ** 2, 20 * math.log10(abs(y) / (a * psi ** 2))


@pytest.mark.parametrize("frequency", [5.0, 7.0, 12.0])
def test_harmonic_balance_from_the_paper_coefficients(new_slave, frequency):
    s = new_slave().init(excitation_frequency=frequency)
    omega0 = math.sqrt(5101.2 / 0.7)
    amp, iso = harmonic_balance(PAPER_COEFFICIENTS, 0.015, frequency, omega0, 9.81)
    assert s.get("harmonic_balance_amplitude") == pytest.approx(amp, rel=1e-3)
    assert s.get("harmonic_balance_isolation_rate") == pytest.approx(iso, abs=1e-2)


# -- output derivatives ------------------------------------------------------------------

def _output_derivatives(new_slave, h=0.005, n=400):
    s = new_slave().init()
    names = ["bolster_displacement", "bolster_displacement", "bolster_velocity",
             "excitation_displacement", "excitation_displacement"]
    orders = [1, 2, 1, 1, 2]
    vrs = [s.vr(x) for x in names]
    rows = []
    for k in range(n):
        s.fmu.doStep(k * h, h)
        d = s.fmu.getRealOutputDerivatives(vrs, orders)
        o = s.sample(["bolster_velocity", "bolster_acceleration", "excitation_velocity",
                      "excitation_acceleration"])
        rows.append([(k + 1) * h, *d, o["bolster_velocity"], o["bolster_acceleration"],
                     o["excitation_velocity"], o["excitation_acceleration"]])
    return np.array(rows).T


def test_output_derivatives_of_the_bolster_are_exact(new_slave):
    t, dy, ddy, dv, _, _, v, a, _, _ = _output_derivatives(new_slave)
    assert np.array_equal(dy, v)
    assert np.array_equal(ddy, a)
    assert np.array_equal(dv, a)


def test_first_output_derivative_of_the_excitation(new_slave):
    t, _, _, _, dys, _, _, _, vs, _ = _output_derivatives(new_slave)
    w = 2 * math.pi * 7.0
    scale = 0.015 * w
    assert np.max(np.abs(dys - vs)) <= 1e-6 * scale
    assert np.max(np.abs(dys + 0.015 * w * np.sin(w * t))) <= 1e-6 * scale


def test_second_output_derivative_of_the_excitation_roughly(new_slave):
    t, _, _, _, _, ddys, _, _, _, acc = _output_derivatives(new_slave)
    scale = 0.015 * (2 * math.pi * 7.0) ** 2
    assert np.max(np.abs(ddys - acc)) <= 1e-2 * scale


def test_second_output_derivative_of_the_excitation_to_1e_3(new_slave):
    t, _, _, _, _, ddys, _, _, _, acc = _output_derivatives(new_slave)
    scale = 0.015 * (2 * math.pi * 7.0) ** 2
    assert np.max(np.abs(ddys - acc)) <= 1e-3 * scale


#: The outputs whose derivatives are differences along the future trajectory (or, for the
#: wedge displacements, Gamma times the bolster's exact jet; friction_energy's first: the
#: friction power).
NON_KINEMATIC = ["normal_force_wedge_side_frame", "friction_force_wedge_side_frame",
                 "normal_force_wedge_bolster", "friction_force_wedge_bolster",
                 "force_on_side_frame", "friction_energy", "wedge_vertical_displacement",
                 "wedge_horizontal_displacement"]


def test_output_derivatives_of_forces_energy_and_wedge_match_finite_differences(new_slave):
    """fmi2GetRealOutputDerivatives of order 1 and 2 at six points in the middle of slides
    (15 mm, 7 Hz, 0.1-0.6 s, each more than 5 ms from an event, found from logEvents) against
    5-point central differences of the outputs sampled by stepping the FMU to t -+ delta,
    t -+ 2 delta (delta = 0.1 ms: truncation (Omega delta)^4/30 ~ 3e-10 relative, rounding
    below 1e-11). Measured (commit cfd4a0d, 2026-12-16): order 1 within 1e-9, order 2 within
    1.1e-6 of the largest |reference| per output (the FMU's one-sided second difference); a
    sign error or a factor 2 would be off by 1 or more."""
    s = new_slave(logging_on=True)
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.init()
    s.run(0.6, 1e-3)
    ev = s.events()
    points = [0.5 * (a[0] + b[0]) for a, b in zip(ev, ev[1:])
              if a[2] != "stick" and b[0] - a[0] > 0.01 and a[0] > 0.1]
    assert len(points) == 6
    delta = 1e-4
    s = new_slave().init()
    vrs = [s.vr(n) for n in NON_KINEMATIC]
    fmu1, fmu2, ref1, ref2 = [], [], [], []
    for tm in points:
        t0 = tm - 2 * delta
        while s.t + 1e-3 < t0:
            s.step(1e-3)
        values = []
        for j in range(5):
            s.fmu.doStep(s.t, t0 + j * delta - s.t)
            s.t = t0 + j * delta
            assert s.get("sliding_direction") != 0
            values.append(np.array(s.fmu.getReal(vrs)))
            if j == 2:
                fmu1.append(s.fmu.getRealOutputDerivatives(vrs, [1] * len(vrs)))
                fmu2.append(s.fmu.getRealOutputDerivatives(vrs, [2] * len(vrs)))
        fm2, fm1, f0, f1, f2 = values
        ref1.append((8 * (f1 - fm1) - (f2 - fm2)) / (12 * delta))
        ref2.append((-f2 + 16 * f1 - 30 * f0 + 16 * fm1 - fm2) / (12 * delta ** 2))
    for order, fmu, ref, tol in ((1, fmu1, ref1, 2e-8), (2, fmu2, ref2, 2e-5)):
        fmu, ref = np.array(fmu), np.array(ref)
        scale = np.max(np.abs(ref), axis=0)
        assert np.all(scale > 0)
        rel = np.max(np.abs(fmu - ref), axis=0) / scale
        print(f"\norder {order}: " + ", ".join(f"{n} {r:.1e}" for n, r in zip(NON_KINEMATIC, rel)))
        assert np.all(rel <= tol), dict(zip(NON_KINEMATIC, rel))


def test_output_derivative_order_and_variable_are_checked(new_slave):
    s = new_slave().init()
    s.step(1e-3)
    y = s.vr("bolster_displacement")
    for order in (0, 3, -1):
        with pytest.raises(FMICallException):
            s.fmu.getRealOutputDerivatives([y], [order])
    with pytest.raises(FMICallException):
        s.fmu.getRealOutputDerivatives([s.vr("wedge_mass")], [1])
    assert s.fmu.getRealOutputDerivatives([y], [1]) == [s.get("bolster_velocity")]


def test_all_real_parameters_listed(model_description):
    real_params = {v.name for v in model_description.modelVariables
                   if v.causality == "parameter" and v.type == "Real"}
    assert real_params == set(REAL_PARAMETERS)
