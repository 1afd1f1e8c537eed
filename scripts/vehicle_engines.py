"""The wagon in two co-simulation engines: libcosim (Open Simulation Platform, `libcosimpy`)
and ecos (NTNU, `ecospy`), for `scripts/vehicle-cosim --engine libcosim|ecos`.

- libcosim runs OspSystemStructure.xml (`write_osp`: the six simulators with their parameters
  as InitialValues, the 24 connections of vehicle_ssp.connections(), BaseStepSize, fixedStep).
  A time-series observer records the signals of recorded() natively.
- ecos runs the SSP package (vehicle_ssp.write_ssp) with its fixed-step algorithm and applies
  the parameter set vehicle_ssp.PARAMETER_SET at init; with `proxy=True` the package's sources
  are proxyfmu:// URIs and every FMU runs in its own proxyfmu process. A listener reads the
  signals of recorded() after every step.

Both masters are the Jacobi scheme of fmpy.ssp: every FMU steps from t_k with the inputs copied
from the outputs read right after the previous step (outputs that still see the inputs held over
that step), no input derivatives, no iteration. Only the first step's inputs differ: the engines
propagate the outputs through the connections during initialization, fmpy.ssp sets every input
to 0; at rest every exchanged variable of the wagon is exactly 0, so the schemes coincide.

Sampling (row k is t_k = k h; both engines also give the row at t = 0):
- libcosim observes each FMU right after its step to t_k, before the inputs for the next step
  are set, as fmpy.ssp records (its row labels are shifted by h in vehicle_ssp.run_ssp).
- ecos's listener runs after the engine has copied the new outputs to the inputs and set them,
  so outputs with direct feedthrough of an input (force_on_side_frame, the absolute bolster
  motion, excitation_*, the car-body forces and accelerations) are those of the inputs for the
  next step. States (Y_b, velocities, energies, stick_count) are the same at both moments.
  Its time is the sum of the steps (t_k + rounding); libcosim counts integer nanoseconds.
"""

from __future__ import annotations

import contextlib
import os
import time
from xml.sax.saxutils import quoteattr

import numpy as np

import vehicle as v
import vehicle_ssp

ENGINES = ("fmpy", "libcosim", "ecos")
OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def recorded():
    """[(component, variable, column of vehicle.Result, is Integer)] of the recorded signals."""
    out = []
    for s in v.SHORT:
        out += [("fw" + s, n, f"{s}.{n}", False) for n in v.RECORD_FW]
        out += [("fw" + s, n, f"{s}.{n}", True) for n in v.RECORD_FW_INT]
    return out + [("cb", n, f"car.{n}", False) for n in v.RECORD_CB]


# -- libcosim -----------------------------------------------------------------------------------

def _initial_value(name, value) -> str:
    typ = "Integer" if isinstance(value, int) and not isinstance(value, bool) else "Real"
    return f'<InitialValue variable={quoteattr(name)}><{typ} value="{value!r}"/></InitialValue>'


def osp_xml(h: float, fmu_dir: str, **model) -> str:
    """OspSystemStructure.xml; `fmu_dir` as written in the sources (relative to the file)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
             '  <StartTime>0.0</StartTime>', f'  <BaseStepSize>{h!r}</BaseStepSize>',
             '  <Algorithm>fixedStep</Algorithm>', '  <Simulators>']
    for name, (ident, params, _) in vehicle_ssp.components(**model).items():
        source = quoteattr(os.path.join(fmu_dir, ident + ".fmu"))
        lines += [f'    <Simulator name="{name}" source={source}>', '      <InitialValues>']
        lines += ['        ' + _initial_value(k, val) for k, val in params.items()]
        lines += ['      </InitialValues>', '    </Simulator>']
    lines += ['  </Simulators>', '  <Connections>']
    for a, ca, b, cb in vehicle_ssp.connections():
        lines.append(f'    <VariableConnection><Variable simulator="{a}" name="{ca}"/>'
                     f'<Variable simulator="{b}" name="{cb}"/></VariableConnection>')
    lines += ['  </Connections>', '</OspSystemStructure>', '']
    return "\n".join(lines)


def write_osp(directory: str = v.FMU_DIR, h: float = 1e-4, fmu_dir: str = v.FMU_DIR,
              **model) -> str:
    """Writes `directory`/OspSystemStructure.xml for the FMUs in `fmu_dir`; returns its path."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, "OspSystemStructure.xml")
    with open(path, "w") as f:
        f.write(osp_xml(h, os.path.relpath(fmu_dir, directory), **model))
    return path


def observed_samples(obs, index, ref, n, integer):
    """The n + 1 samples (steps 0..n) of one observed variable: (time [s], values).

    libcosimpy 0.0.6 trims a result by the number of zero step numbers in it, which drops one
    sample whenever step 0 is among them: steps 0..n-1 and step n are read separately."""
    get = obs.time_series_integer_samples if integer else obs.time_series_real_samples
    t0, s0, y0 = get(index, ref, from_step=0, sample_count=n + 1)
    t1, s1, y1 = get(index, ref, from_step=n, sample_count=1)
    steps = list(s0) + list(s1)
    if steps != list(range(n + 1)):
        raise RuntimeError(f"libcosim returned steps {steps[:3]}...{steps[-3:]}, not 0..{n}")
    return np.asarray(list(t0) + list(t1)) * 1e-9, np.asarray(list(y0) + list(y1))


def run_libcosim(stop_time: float, h: float, directory: str = v.FMU_DIR, **model) -> v.Result:
    """The wagon in libcosim from `directory`/OspSystemStructure.xml (written here). A failed
    step (an FMU error, e.g. a diverged coupling) ends the run: the rows up to it are kept."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    n = int(round(stop_time / h))
    start = time.perf_counter()
    ex = CosimExecution.from_osp_config_file(write_osp(directory, h, **model))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {name: {d.name.decode(): d.reference for d in ex.slave_variables(i)}
            for name, i in index.items()}
    obs = CosimObserver.create_time_series(buffer_size=n + 1)
    ex.add_observer(obs)
    signals = recorded()
    for comp, var, _, integer in signals:
        kind = CosimVariableType.INTEGER if integer else CosimVariableType.REAL
        if not obs.start_time_series(index[comp], refs[comp][var], kind):
            raise RuntimeError(f"libcosim cannot observe {comp}.{var}")
    done = n if ex.step(n) else int(round(ex.status().current_time * 1e-9 / h))
    if done == 0:
        raise RuntimeError("libcosim failed in its first step (see its log above)")
    cols = {}
    for comp, var, col, integer in signals:
        cols["time"], cols[col] = observed_samples(obs, index[comp], refs[comp][var], done, integer)
    r = v.Result(master="libcosim", step=h, columns=cols, wall_time=time.perf_counter() - start,
                 do_steps=6 * done)
    if done < n:
        r.diverged_at = done * h
    return _cut_at_divergence(r)


def _cut_at_divergence(r: v.Result) -> v.Result:
    """Drops the rows from the first with |Y_b| > vehicle.DIVERGED on (as our masters stop)."""
    y = np.max([np.abs(r[f"{s}.bolster_displacement"]) for s in v.SHORT], axis=0)
    bad = np.flatnonzero(~(y <= v.DIVERGED))
    if len(bad):
        earlier = r.diverged_at if r.diverged_at is not None else np.inf
        r.diverged_at = min(float(r["time"][bad[0]]), earlier)
        r.columns = {k: x[:bad[0]] for k, x in r.columns.items()}
    return r


# -- ecos ---------------------------------------------------------------------------------------

def proxyfmu_executable() -> str:
    """ecospy's proxyfmu program; an error if it cannot be executed (ecospy 0.7.2's wheel
    installs it without the execute bit, ecos then fails with 'Unable to invoke proxyfmu')."""
    import ecospy
    path = os.path.join(os.path.dirname(ecospy.__file__), "binaries", "proxyfmu")
    if not os.access(path, os.X_OK):
        raise RuntimeError(f"{path} is not executable: run scripts/setup (or chmod +x it)")
    return path


@contextlib.contextmanager
def _working_directory(path):
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def recorder(sim, signals):
    """An ecos listener that appends [time, values of `signals`] after every step."""
    from ecospy import SimulationListener

    getters = [(sim.get_integer if integer else sim.get_real, f"{comp}::{var}")
               for comp, var, _, integer in signals]

    class Recorder(SimulationListener):
        def __init__(self):
            self.rows = []

        def sample(self, t):
            self.rows.append([t] + [get(ident) for get, ident in getters])

        def post(self, info):
            self.sample(info.time)

    return Recorder()


def run_ecos(stop_time: float, h: float, proxy: bool = False, directory: str = v.FMU_DIR,
             **model) -> v.Result:
    """The wagon in ecos from `directory`/Wagon.ssp (Wagon-proxyfmu.ssp with `proxy`). The
    proxyfmu processes write logs/<instance>.txt into their working directory: `directory`."""
    from ecospy import EcosLib, EcosSimulation

    if proxy:
        proxyfmu_executable()
    EcosLib.set_log_level("warn")
    n = int(round(stop_time / h))
    name = "Wagon-proxyfmu.ssp" if proxy else "Wagon.ssp"
    start = time.perf_counter()
    directory = os.path.abspath(directory)
    path = vehicle_ssp.write_ssp(os.path.join(directory, name), proxy=proxy, **model)
    signals = recorded()
    with _working_directory(directory), EcosSimulation(ssp_path=path, step_size=h) as sim:
        rec = recorder(sim, signals)
        sim.add_listener("recorder", rec)
        if not sim.init(parameter_set=vehicle_ssp.PARAMETER_SET):
            raise RuntimeError(f"ecos init failed: {EcosLib.get_last_error()}")
        rec.sample(sim.get_time())
        sim.step(n)
        sim.terminate()
    rows = np.asarray(rec.rows)
    cols = {"time": rows[:, 0]}
    for k, (_, _, col, integer) in enumerate(signals, 1):
        cols[col] = rows[:, k].astype(int) if integer else rows[:, k]
    # ecos goes on after an FMU error (it ignores the status): divergence shows in the values.
    return _cut_at_divergence(v.Result(master="ecos (proxyfmu)" if proxy else "ecos", step=h,
                                       columns=cols, wall_time=time.perf_counter() - start,
                                       do_steps=6 * n))


def run(engine: str, stop_time: float, h: float, proxy: bool = False, **kw) -> v.Result:
    if engine == "libcosim":
        return run_libcosim(stop_time, h, **kw)
    if engine == "ecos":
        return run_ecos(stop_time, h, proxy=proxy, **kw)
    raise ValueError(f"unknown engine {engine!r}: choose from {ENGINES[1:]}")


# -- comparison with fmpy.ssp -------------------------------------------------------------------

def compare_with_ssp(r: v.Result, ts, rs) -> dict:
    """Against vehicle_ssp.run_ssp's (ts, rs) at the same step: the instants compared (matched
    by step number; fmpy.ssp's rows are t_1, t_2, ..., the engines' t_0, t_1, ...), max |dY_b|
    over them and the four side frames, and the stick counts at the last one."""
    h = r.step
    k_ssp = np.round(np.asarray(ts) / h).astype(int)
    k_eng = np.round(r["time"] / h).astype(int)
    common = np.intersect1d(k_ssp, k_eng)
    i_ssp, i_eng = np.searchsorted(k_ssp, common), np.searchsorted(k_eng, common)
    dy = max(float(np.max(np.abs(r[f"{s}.bolster_displacement"][i_eng] -
                                 np.asarray(rs[f"fw{s}.bolster_displacement"])[i_ssp])))
             for s in v.SHORT)
    return dict(compared=len(common), until_s=float(common[-1] * h), max_dY_b_m=dy,
                sticks=[int(r[f"{s}.stick_count"][i_eng[-1]]) for s in v.SHORT],
                sticks_fmpy_ssp=[int(rs[f"fw{s}.stick_count"][i_ssp[-1]]) for s in v.SHORT])
