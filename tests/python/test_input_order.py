"""The mode at an instant is decided once, from all inputs of that instant: outputs, and above
all ``stick_count``, never depend on the order or grouping of the host's set calls, on reads
between them, or on values overwritten before the step.

The reference run sets the four inputs in one ``fmi2SetReal`` call in table order; each other
run sets the same final values in a seeded random order, split into random groups, with
superseded values, input derivatives and reads of the outputs in between. Every output must be
bit-identical after every step and at every read after the last set of an instant.
"""

from __future__ import annotations

import math
import random

import numpy as np

INPUTS = ("side_frame_displacement", "side_frame_velocity", "side_frame_acceleration",
          "bolster_external_force")
OUTPUTS = ("bolster_displacement", "bolster_velocity", "bolster_acceleration",
           "normal_force_wedge_side_frame", "friction_force_wedge_side_frame",
           "normal_force_wedge_bolster", "friction_force_wedge_bolster", "force_on_side_frame",
           "friction_energy", "stick_count", "sticking", "sliding_direction", "contact_lost")
H = 1e-3
STEPS = 300


def test_the_stuck_bolster_of_the_issue_stays_stuck_in_either_order(new_slave):
    """Stuck at rest, ``side_frame_acceleration = 20`` with ``bolster_external_force =
    20.2`` keeps the bolster stuck (the two nearly cancel); either value alone makes it slide.
    Setting them one by one, in either order, must not count a stick interval of zero length."""
    for order in ((2, 3), (3, 2)):
        s = new_slave(name=f"order{order}").init(excitation_source=1)
        s.run(1.0, H)  # from Y_b = 0 the bolster settles and sticks
        assert s.get("sticking") and s.get("stick_count") == 1
        values = {2: 20.0, 3: 20.2}
        for k in order:
            s.fmu.setReal([s.vr(INPUTS[k])], [values[k]])
            s.sample(["sticking", "bolster_acceleration"])  # a read between the two sets
        assert s.get("sticking") and s.get("stick_count") == 1
        s.step(H)
        assert s.get("sticking") and s.get("stick_count") == 1
        s.close()
    # Alone, each slides: the pair is a real test of the decision.
    for k in (2, 3):
        s = new_slave(name=f"alone{k}").init(excitation_source=1)
        s.run(1.0, H)
        s.fmu.setReal([s.vr(INPUTS[k])], [20.0 if k == 2 else 20.2])
        assert not s.get("sticking")
        s.close()


def _schedule(n: int) -> list[list[float]]:
    """Input values per step: a 5 Hz side-frame motion whose 15 mm amplitude makes the default
    bolster stick and slip, and a force that jumps between levels every 20 ms (about 8 stick
    intervals in 0.3 s)."""
    w = 2 * math.pi * 5.0
    a = 0.015
    rng = random.Random(7)
    rows = []
    force = 0.0
    for k in range(n):
        t = k * H
        if k % 20 == 0:
            force = rng.choice([0.0, 5.0, -5.0, 10.0])
        rows.append([a * math.cos(w * t), -a * w * math.sin(w * t),
                     -a * w * w * math.cos(w * t), force])
    return rows


def _run(slave, rows, rng: random.Random | None):
    """Steps through ``rows``; returns the outputs after each step and after each instant's
    last set. ``rng`` None: the reference (one call, table order, nothing else)."""
    vrs = [slave.vr(n) for n in INPUTS]
    out = []
    for row in rows:
        if rng is None:
            slave.fmu.setReal(vrs, row)
        else:
            ops = [("set", [i], [row[i]]) for i in rng.sample(range(4), 4)]
            for i in range(4):
                if rng.random() < 0.3:  # a superseded value, somewhere before the final one
                    final = ops.index(("set", [i], [row[i]]))
                    bad = row[i] * rng.uniform(-3, 3) + rng.uniform(-50, 50)
                    ops.insert(rng.randrange(final + 1), ("set", [i], [bad]))
            if rng.random() < 0.3:  # a derivative set and cleared again, anywhere
                j = rng.randrange(len(ops) + 1)
                i = rng.randrange(4)
                ops.insert(j, ("der", i, rng.uniform(-1e3, 1e3)))
                ops.insert(rng.randrange(j + 1, len(ops) + 1), ("der", i, 0.0))
            # merge neighbouring sets of distinct inputs into one call at random
            merged = []
            for op in ops:
                if (merged and op[0] == "set" and merged[-1][0] == "set"
                        and op[1][0] not in merged[-1][1] and rng.random() < 0.5):
                    merged[-1] = ("set", merged[-1][1] + op[1], merged[-1][2] + op[2])
                else:
                    merged.append(op)
            for op in merged:
                if op[0] == "set":
                    slave.fmu.setReal([vrs[i] for i in op[1]], op[2])
                else:
                    slave.fmu.setRealInputDerivatives([vrs[op[1]]], [1], [op[2]])
                if rng.random() < 0.3:  # reads in between
                    slave.sample(rng.sample(OUTPUTS, 3))
        out.append(slave.sample(OUTPUTS))
        slave.step(H)
        out.append(slave.sample(OUTPUTS))
    return out


def test_outputs_and_stick_counts_do_not_depend_on_set_order_or_grouping(new_slave):
    rows = _schedule(STEPS)
    ref = new_slave(name="reference").init(excitation_source=1)
    expected = _run(ref, rows, None)
    counts = [r["stick_count"] for r in expected]
    assert counts[-1] >= 4, f"the schedule must stick and slip repeatedly: {counts[-1]}"
    assert np.all(np.isfinite([r["bolster_displacement"] for r in expected]))
    for seed in range(12):
        s = new_slave(name=f"shuffled{seed}").init(excitation_source=1)
        got = _run(s, rows, random.Random(seed))
        for j, (a, b) in enumerate(zip(expected, got)):
            assert a == b, f"seed {seed}, sample {j} (step {j // 2}): {a} != {b}"
        s.close()
