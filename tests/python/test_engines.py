"""The FMUs in two co-simulation engines, libcosim (libcosimpy) and ecos (ecospy), against
fmpy: the single FrictionWedge against fmpy's simulate_fmu, the wagon (scripts/vehicle_engines.py)
against fmpy.ssp, and the SSP/OSP parameters as each engine applies them.

Samples are matched by step number k = round(t / h), after checking |t - k h| < 1e-6 h, and
every instant t_1 .. t_n is compared (t_0 too where both have it):
- fmpy's simulate_fmu: rows t_0 .. t_n, t_k = k h;
- libcosim's time-series observer: steps 0 .. n at integer nanoseconds, step 0 the state after
  initialization (libcosimpy 0.0.6 drops the last of the samples it returns when step 0 is
  among them: vehicle_engines.observed_samples reads step n separately);
- ecos's listener: after every step, at the engine's time, the sum of the steps (1.0 after
  1000 steps of 1 ms is 1.0000000000000007); t_0 is read after init;
- fmpy.ssp (vehicle_ssp.run_ssp): rows t_1 .. t_n (+ possibly t_n+1), shifted to the end of
  their step.
libcosim observes right after each FMU's step, ecos after the inputs of the next step have been
set; this changes outputs with direct feedthrough, not the states compared here (Y_b,
stick_count). The engines skip only when their package cannot be imported.
"""

from __future__ import annotations

import importlib
import os
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
import vehicle as v  # noqa: E402
import vehicle_engines  # noqa: E402
import vehicle_ssp  # noqa: E402

H, N = 1e-3, 1000                     # the single FrictionWedge: 1 s at 1 ms
WAGON_T, WAGON_H = 0.2, 1e-4          # the wagon: 0.2 s at 0.1 ms (fmpy.ssp's stable step)
#: A 1 m fade-in (default 20 m, 1.2 s at rest) so that the front bogie moves and sticks within
#: 0.2 s (fmpy.ssp: stick counts [13, 10, 1, 1], max |Y_b| 3.5 mm); the rear bogie sees the
#: track 0.325 s later.
TRACK = dict(v.TRACK, fade_in_distance=1.0)
ENGINE_PACKAGE = {"libcosim": "libcosimpy", "ecos": "ecospy"}


def need(package: str):
    try:
        return importlib.import_module(package)
    except (ImportError, OSError) as exc:  # ecospy raises OSError without libtbb.so.12
        pytest.skip(f"{package} cannot be imported ({exc}); scripts/setup installs it")


def by_step(t, h):
    t = np.asarray(t, dtype=float)
    k = np.round(t / h).astype(int)
    assert np.all(np.abs(t - k * h) < 1e-6 * h), "samples off the communication grid"
    return k


@pytest.fixture(scope="module")
def fmpy_run(fmu_path):
    r = simulate_fmu(str(fmu_path), stop_time=N * H, step_size=H, output_interval=H,
                     output=["bolster_displacement", "stick_count"])
    assert list(by_step(r["time"], H)) == list(range(N + 1))
    assert np.max(np.abs(r["bolster_displacement"])) > 1e-3 and r["stick_count"][-1] > 2
    return r


def assert_is_fmpy(k, y, sticks, ref, engine):
    assert list(k) == list(range(N + 1)), f"{engine}: steps {k[:3]}...{k[-3:]}"
    dy = float(np.max(np.abs(np.asarray(y) - ref["bolster_displacement"])))
    print(f"\n{engine} vs fmpy, FrictionWedge alone: max |dY_b| = {dy:.1e} m over {N + 1} samples")
    assert dy <= 1e-12
    assert list(sticks) == list(ref["stick_count"])


def test_friction_wedge_alone_in_libcosim_is_fmpy(fmu_path, fmpy_run):
    need("libcosimpy")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=int(round(H * 1e9)))
    slave = CosimLocalSlave(fmu_path=str(fmu_path), instance_name="fw")
    i = ex.add_local_slave(slave)
    refs = {d.name.decode(): d.reference for d in ex.slave_variables(i)}
    obs = CosimObserver.create_time_series(buffer_size=N + 1)
    ex.add_observer(obs)
    assert obs.start_time_series(i, refs["bolster_displacement"], CosimVariableType.REAL)
    assert obs.start_time_series(i, refs["stick_count"], CosimVariableType.INTEGER)
    assert ex.step(N)
    t, y = vehicle_engines.observed_samples(obs, i, refs["bolster_displacement"], N, False)
    _, sticks = vehicle_engines.observed_samples(obs, i, refs["stick_count"], N, True)
    assert_is_fmpy(by_step(t, H), y, sticks, fmpy_run, "libcosim")


def test_friction_wedge_alone_in_ecos_is_fmpy(fmu_path, fmpy_run):
    need("ecospy")
    from ecospy import EcosSimulation, EcosSimulationStructure

    signals = [("fw", "bolster_displacement", "y", False), ("fw", "stick_count", "n", True)]
    with EcosSimulationStructure() as ss:
        ss.add_model("fw", str(fmu_path))
        with EcosSimulation(structure=ss, step_size=H) as sim:
            rec = vehicle_engines.recorder(sim, signals)
            sim.add_listener("recorder", rec)
            assert sim.init()
            rec.sample(sim.get_time())
            sim.step(N)
            sim.terminate()
    rows = np.asarray(rec.rows)
    assert_is_fmpy(by_step(rows[:, 0], H), rows[:, 1], rows[:, 2].astype(int), fmpy_run, "ecos")


# -- the wagon ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ssp_run(tmp_path_factory):
    path = vehicle_ssp.write_ssp(str(tmp_path_factory.mktemp("ssp") / "Wagon.ssp"), track=TRACK)
    return vehicle_ssp.run_ssp(path, WAGON_T, WAGON_H, track=TRACK)


@pytest.mark.parametrize("engine, proxy", [("libcosim", False), ("ecos", False), ("ecos", True)],
                         ids=["libcosim", "ecos", "ecos-proxyfmu"])
def test_wagon_in_engine_is_fmpy_ssp(engine, proxy, ssp_run, tmp_path):
    """Both engines run the Jacobi scheme of fmpy.ssp (vehicle_engines' docstring): the same
    stick counts, Y_b to 1e-12 m at every instant. Measured: ecos (in process and proxyfmu)
    bit-identical; libcosim 1.2e-15 m, from its integer-nanosecond clock (the FMUs get
    t_k = k 1e5 ns / 1e9 and steps t_k+1 - t_k that differ from fmpy.ssp's in the last bits;
    fmpy.ssp given those times is bit-identical to libcosim)."""
    need(ENGINE_PACKAGE[engine])
    r = vehicle_engines.run(engine, WAGON_T, WAGON_H, proxy=proxy, directory=str(tmp_path),
                            track=TRACK)
    assert r.diverged_at is None
    c = vehicle_engines.compare_with_ssp(r, *ssp_run)
    print(f"\n{r.master} vs fmpy.ssp: max |dY_b| = {c['max_dY_b_m']:.1e} m, sticks "
          f"{c['sticks']} vs {c['sticks_fmpy_ssp']}, wall {r.wall_time:.1f} s")
    n = int(round(WAGON_T / WAGON_H))
    assert c["compared"] == n and c["until_s"] == pytest.approx(WAGON_T)
    assert c["sticks"] == c["sticks_fmpy_ssp"]
    assert sum(c["sticks"]) >= 20          # it moves and sticks: [13, 10, 1, 1]
    assert np.max(np.abs(r["FL.bolster_displacement"])) > 1e-3
    assert c["max_dY_b_m"] <= 1e-12


# -- parameters: every engine applies the package's values --------------------------------------

def expected_parameters():
    return {(name, k): val for name, (_, params, _) in vehicle_ssp.components(track=TRACK).items()
            for k, val in params.items()}


def test_ecos_applies_every_parameter_of_the_ssp(tmp_path):
    """ecos applies the inline sets of the one name given to init (PARAMETER_SET): every
    parameter of every component reads back as written."""
    need("ecospy")
    from ecospy import EcosSimulation

    path = vehicle_ssp.write_ssp(str(tmp_path / "Wagon.ssp"), track=TRACK)
    with EcosSimulation(ssp_path=path, step_size=WAGON_H) as sim:
        assert sim.init(parameter_set=vehicle_ssp.PARAMETER_SET)
        for (name, k), val in expected_parameters().items():
            get = sim.get_integer if isinstance(val, int) else sim.get_real
            assert get(f"{name}::{k}") == val, f"{name}.{k}"
        sim.terminate()


@pytest.mark.parametrize("source", ["osp", "ssp"])
def test_libcosim_applies_every_parameter(source, tmp_path):
    """libcosim reads the parameters from OspSystemStructure.xml (InitialValues) and from the
    SSP (each component's first parameter set)."""
    need("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    if source == "osp":
        ex = CosimExecution.from_osp_config_file(
            vehicle_engines.write_osp(str(tmp_path), WAGON_H, track=TRACK))
    else:
        path = vehicle_ssp.write_ssp(str(tmp_path / "Wagon.ssp"), track=TRACK)
        ex = CosimExecution.from_ssp_file(path, step_size=int(round(WAGON_H * 1e9)))
    last = CosimObserver.create_last_value()
    ex.add_observer(last)
    assert ex.step(1)
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {name: {d.name.decode(): d.reference for d in ex.slave_variables(i)}
            for name, i in index.items()}
    for (name, k), val in expected_parameters().items():
        get = last.last_integer_values if isinstance(val, int) else last.last_real_values
        assert get(index[name], [refs[name][k]])[0] == val, f"{name}.{k}"
