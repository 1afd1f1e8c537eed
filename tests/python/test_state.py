"""FMU state (get/set, serialize across processes, corrupt blobs), several instances in one
process, fmi2Reset."""

from __future__ import annotations

import math
import subprocess
import sys
from ctypes import byref
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime

from fwtools import FMICallException, trace_hex

H = 1e-3


def test_rollback_with_get_and_set_fmu_state_is_bitwise(new_slave):
    s = new_slave().init(excitation_frequency=5.0)
    s.run(0.5, H)
    state = s.fmu.getFMUstate()
    first = trace_hex(s, 0.5, H, 700)  # to 1.2 s, through several stick/slip events
    s.fmu.setFMUstate(state)
    second = trace_hex(s, 0.5, H, 700)
    s.fmu.freeFMUstate(state)
    assert first == second
    assert len(set(first)) > 100  # it really moved


def test_rollback_restores_counters_and_clock(new_slave):
    s = new_slave().init()
    s.run(0.3, H)
    names = ["stick_count", "completed_periods", "sticking", "contact_lost", "sliding_direction",
             "isolation_rate", "friction_energy"]
    before = s.sample(names)
    state = s.fmu.getFMUstate()
    s.run(1.0, H)
    assert s.sample(names) != before
    s.fmu.setFMUstate(state)
    assert s.sample(names) == before
    with pytest.raises(FMICallException):  # the clock is back at 0.3 s
        s.fmu.doStep(1.0, H)
    s.fmu.doStep(0.3, H)
    s.fmu.freeFMUstate(state)


def test_get_fmu_state_into_an_existing_state_overwrites_it(new_slave):
    """fmi2GetFMUstate with *FMUstate != NULL updates that state (FMI 2.0, 2.1.8)."""
    s = new_slave().init()
    s.run(0.2, H)
    state = s.fmu.getFMUstate()
    s.run(0.4, H)
    s.fmu.fmi2GetFMUstate(s.fmu.component, byref(state))  # same handle, now at 0.4 s
    at_04 = trace_hex(s, 0.4, H, 200)
    s.fmu.setFMUstate(state)
    assert trace_hex(s, 0.4, H, 200) == at_04
    s.fmu.freeFMUstate(state)
    assert not state  # fmi2FreeFMUstate sets the handle to NULL


def test_serialized_state_continues_identically_in_a_new_process(new_slave, unzipdir, tmp_path):
    s = new_slave().init(excitation_frequency=7.0, wedge_mass=0.2)
    s.run(0.6, H)
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    (tmp_path / "state.bin").write_bytes(blob)
    n = 800
    here = trace_hex(s, 0.6, H, n)
    out = tmp_path / "trace.txt"
    tool = Path(__file__).with_name("fwtools.py")
    proc = subprocess.run(
        [sys.executable, str(tool), "continue", str(unzipdir), str(tmp_path / "state.bin"),
         (0.6).hex(), repr(H), str(n), str(out)],
        capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    there = out.read_text().split("\n")[:-1]
    assert there == here


def test_serialized_state_restores_parameters_in_a_fresh_instance(new_slave):
    """The blob carries the parameters too: a default instance that deserializes it
    continues with wedge_mass 0.2 and 5 Hz."""
    a = new_slave().init(excitation_frequency=5.0, wedge_mass=0.2)
    a.run(0.4, H)
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    a.fmu.freeFMUstate(state)
    b = new_slave(name="fresh")  # only instantiated
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    b.fmu.freeFMUstate(restored)
    assert b.get("wedge_mass") == 0.2 and b.get("excitation_frequency") == 5.0
    assert trace_hex(b, 0.4, H, 300) == trace_hex(a, 0.4, H, 300)


def _blob_and_reference(new_slave):
    s = new_slave(name="target").init(excitation_frequency=5.0)
    s.run(0.3, H)
    state = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    ref = new_slave(name="reference").init(excitation_frequency=5.0)
    ref.run(0.3, H)
    return s, blob, trace_hex(ref, 0.3, H, 200)


def test_truncated_blobs_are_rejected_and_the_instance_stays_usable(new_slave):
    s, blob, expected = _blob_and_reference(new_slave)
    for n in range(len(blob)):
        with pytest.raises(FMICallException):
            s.fmu.deSerializeFMUstate(blob[:n])
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(blob + b"\0")
    assert len(s.errors()) == len(blob) + 1
    assert any("truncated" in m or "short" in m for m in s.errors())
    assert trace_hex(s, 0.3, H, 200) == expected


def test_blobs_with_a_flipped_byte_are_rejected_and_the_instance_stays_usable(new_slave):
    s, blob, expected = _blob_and_reference(new_slave)
    for i in range(len(blob)):
        for mask in (0x01, 0xFF):
            bad = bytearray(blob)
            bad[i] ^= mask
            with pytest.raises(FMICallException):
                s.fmu.deSerializeFMUstate(bytes(bad))
    assert trace_hex(s, 0.3, H, 200) == expected
    good = s.fmu.deSerializeFMUstate(blob)  # the intact blob still works: back to 0.3 s
    s.fmu.setFMUstate(good)
    s.fmu.freeFMUstate(good)
    assert trace_hex(s, 0.3, H, 200) == expected


def test_a_rejected_blob_keeps_an_existing_state_object(new_slave):
    s, blob, expected = _blob_and_reference(new_slave)
    state = s.fmu.deSerializeFMUstate(blob)
    bad = bytearray(blob)
    bad[len(blob) // 2] ^= 0x10
    with pytest.raises(FMICallException):
        s.fmu.deSerializeFMUstate(bytes(bad), state)
    first = trace_hex(s, 0.3, H, 200)
    s.fmu.setFMUstate(state)  # still the intact state at 0.3 s
    s.fmu.freeFMUstate(state)
    assert trace_hex(s, 0.3, H, 200) == first == expected


def test_two_instances_are_independent(new_slave):
    solo = {}
    settings = {"a": dict(excitation_frequency=5.0), "b": dict(excitation_frequency=7.0,
                                                              bolster_mass=0.8)}
    for key, params in settings.items():
        s = new_slave(name=f"solo_{key}").init(**params)
        solo[key] = trace_hex(s, 0.0, H, 1000)
    a = new_slave(name="a").init(**settings["a"])
    b = new_slave(name="b").init(**settings["b"])
    both = {"a": [], "b": []}
    for k in range(1000):  # interleaved, b with two half steps
        both["a"] += trace_hex(a, k * H, H, 1)
        b.fmu.doStep(k * H, H / 2)
        both["b"] += trace_hex(b, k * H + H / 2, H / 2, 1)
    assert both["a"] == solo["a"]
    ya = np.array([float.fromhex(x.split()[0]) for x in both["b"]])
    yb = np.array([float.fromhex(x.split()[0]) for x in solo["b"]])
    # half steps: step-size independent to rounding, not bitwise (measured 5.1e-17 m)
    assert np.max(np.abs(ya - yb)) <= 1e-15
    assert solo["a"] != solo["b"]


def test_reset_gives_a_fresh_instance(new_slave):
    s = new_slave(name="recycled").init(excitation_frequency=5.0, wedge_mass=0.25)
    s.run(0.7, H)
    s.fmu.reset()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    assert s.get("wedge_mass") == 0.17 and s.get("excitation_frequency") == 7.0
    s.fmu.exitInitializationMode()
    assert s.get("friction_energy") == 0.0 and s.get("stick_count") in (0, 1)
    after_reset = trace_hex(s, 0.0, H, 800)
    fresh = new_slave(name="fresh").init()
    assert after_reset == trace_hex(fresh, 0.0, H, 800)


def test_reset_after_a_failed_initialization(new_slave):
    s = new_slave()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(wedge_mass=-1.0)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    s.fmu.reset()
    s.init()
    fresh = new_slave(name="fresh").init()
    assert trace_hex(s, 0.0, H, 100) == trace_hex(fresh, 0.0, H, 100)


def test_rollback_after_a_discarded_step(new_slave):
    """With contact_loss_action = 1 a step that loses contact is discarded; the host rolls
    back to the saved state (StepComplete again) and may step up to the loss time."""
    s = new_slave().init(excitation_frequency=10.0, contact_loss_action=1)
    s.run(0.05, H)
    state = s.fmu.getFMUstate()
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.05, 0.1)
    assert e.value.status == 2
    t_loss = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
    assert 0.05 < t_loss < 0.15
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    s.fmu.doStep(0.05, (t_loss - 0.05) * (1 - 1e-9))  # up to just before the loss
    assert not s.get("contact_lost")


# -- rollback with external inputs (docs/co-simulation.md, "Rollback for iterative masters") -

INPUTS = ["side_frame_displacement", "side_frame_velocity", "side_frame_acceleration",
          "bolster_external_force"]


def all_outputs(s):
    """Every output as exact values: Reals as float.hex, Integers, Booleans."""
    names = [v.name for v in s.md.modelVariables if v.causality == "output"]
    out = s.sample(names)
    return tuple(float(x).hex() if s.vars[n].type == "Real" else x for n, x in out.items())


def inputs_at(t, trial=0):
    """Host inputs at t: the side frame A cos(w t) as Taylor data of order 3 (values and
    derivatives 1-3), a car-body force F0 sin(w2 t) with derivatives 1-2; ``trial`` > 0
    gives a master's wrong guesses (shifted values, other derivatives, and a third force
    derivative that the final inputs do not set)."""
    a, w, f0, w2 = 0.015, 2 * math.pi * 6.0, 4.0, 2 * math.pi * 3.0
    c, s = math.cos(w * t), math.sin(w * t)
    jet = [a * c, -a * w * s, -a * w * w * c, a * w ** 3 * s, a * w ** 4 * c, -a * w ** 5 * s]
    force = [f0 * math.sin(w2 * t), f0 * w2 * math.cos(w2 * t), -f0 * w2 * w2 * math.sin(w2 * t)]
    values = [jet[0], jet[1], jet[2], force[0]]
    ders = [(i, j, jet[i + j]) for i in range(3) for j in (1, 2, 3)]
    ders += [(3, 1, force[1]), (3, 2, force[2])]
    if trial:
        values = [x + 0.5 * trial * (1 + abs(x)) for x in values]
        values[2] += 20.0 * trial  # enough to change the stick/slip decisions
        values[3] += 15.0 * trial
        ders = [(i, j, -3.0 * trial * d) for i, j, d in ders] + [(3, 3, 1e5 * trial)]
    return values, ders


def set_inputs(s, values, ders):
    vrs = [s.vr(n) for n in INPUTS]
    s.fmu.setReal(vrs, values)
    s.fmu.setRealInputDerivatives([vrs[i] for i, _, _ in ders], [j for _, j, _ in ders],
                                  [d for _, _, d in ders])


def test_rollback_with_trial_inputs_is_bitwise_the_run_with_the_final_inputs(new_slave):
    """An iterative master: at each point save the state, step twice with wrong inputs and
    derivatives (each followed by fmi2SetFMUstate), then step with the final ones. All
    outputs after every step equal, bit for bit, those of a run that only ever saw the
    final inputs (Table 1 friction, stick and slip, 300 steps of 1 ms)."""
    h, n = 1e-3, 300
    params = dict(excitation_source=1)
    plain = new_slave(name="plain").init(**params)
    iterated = new_slave(name="iterated").init(**params)
    differs = 0
    for k in range(n):
        t = k * h
        set_inputs(plain, *inputs_at(t))
        plain.fmu.doStep(t, h)
        state = iterated.fmu.getFMUstate()
        for trial in (1, 2):
            set_inputs(iterated, *inputs_at(t, trial))
            iterated.fmu.doStep(t, h)
            differs += all_outputs(iterated) != all_outputs(plain)
            iterated.fmu.setFMUstate(state)
        set_inputs(iterated, *inputs_at(t))
        iterated.fmu.doStep(t, h)
        iterated.fmu.freeFMUstate(state)
        assert all_outputs(iterated) == all_outputs(plain), f"step {k}"
    r = plain.sample(["stick_count", "sticking"])
    assert r["stick_count"] >= 2  # stick and slip on the way
    assert differs == 2 * n  # the trials really went elsewhere


@pytest.mark.parametrize("trial_step", [False, True], ids=["set-only", "set-and-step"])
def test_set_fmu_state_restores_the_inputs_and_their_pending_derivatives(new_slave, trial_step):
    """Inputs X and derivatives D set, state saved, other inputs Y and derivatives E set (and
    stepped with, for set-and-step), state restored: fmi2GetReal of the inputs gives X, the
    outputs (direct feedthrough) are those of X, and the next step, without any set, is the
    step with X and D: bit-identical to an instance that set X and D, and its pass-through
    outputs are the cubic x + x' h + x'' h^2/2 + x''' h^3/6 of D."""
    h, t0 = 1e-3, 0.05
    runs = {}
    for name in ("restored", "reference"):
        s = new_slave(name=name).init(excitation_source=1)
        for k in range(int(round(t0 / h))):
            set_inputs(s, *inputs_at(k * h))
            s.fmu.doStep(k * h, h)
        runs[name] = s
    s, ref = runs["restored"], runs["reference"]
    x, d = inputs_at(t0)
    set_inputs(ref, x, d)
    set_inputs(s, x, d)
    state = s.fmu.getFMUstate()
    set_inputs(s, *inputs_at(t0, trial=1))
    if trial_step:
        s.fmu.doStep(t0, h)
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    assert s.fmu.getReal([s.vr(n) for n in INPUTS]) == x
    assert all_outputs(s) == all_outputs(ref)
    s.fmu.doStep(t0, h)
    ref.fmu.doStep(t0, h)
    assert all_outputs(s) == all_outputs(ref)
    passed = s.sample(["excitation_displacement", "excitation_velocity",
                       "excitation_acceleration"])
    for i, name in enumerate(passed):
        d1, d2, d3 = (v for k, _, v in d if k == i)
        expect = x[i] + d1 * h + d2 * h * h / 2 + d3 * h ** 3 / 6
        assert passed[name] == pytest.approx(expect, rel=1e-14, abs=1e-18), name
