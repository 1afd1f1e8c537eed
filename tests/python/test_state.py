"""FMU state (get/set, serialize across processes, corrupt blobs), several instances in one
process, fmi2Reset."""

from __future__ import annotations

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
    assert np.max(np.abs(ya - yb)) <= 1e-10  # half steps: step-size independent, not bitwise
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
