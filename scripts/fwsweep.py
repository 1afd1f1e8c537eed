"""Sweep machinery for the paper reproduction and the studies: drives the built FrictionWedge
FMU through fmpy's FMU2Slave (scripts/fmudriver.py; one instance per thread, reset with
fmi2Reset between cases), finds the periodic steady state, classifies the stick pattern and
runs many cases in parallel (through the study runner on Dask, scripts/study.py) with a
plain-text progress bar.

Only the built FMU (``target/fmu/FrictionWedge.fmu``) is used, never the Rust library.

Steady state (``steady_state``): the FMU is stepped one excitation period per ``doStep``
(the exact solver locates every event inside a step, so the result does not depend on the
step) and the state (Y_b, dY_b/dt, mode) at the period boundaries is compared; when two
consecutive boundary states agree, two more periods are sampled finely
(``samples`` points each) and accepted when max |Y_b(last) - Y_b(previous)| < ``tol``
(1e-9 m). Otherwise it goes on, up to ``max_periods``; a case that never passes is
returned with ``converged = False`` and the measured max |dY_b| of its last two periods.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import fmudriver

ROOT = Path(__file__).resolve().parents[1]
FMU_PATH = fmudriver.fmu_path("FrictionWedge")

def _parameter_defaults(xml_text: str | None = None) -> dict:
    """Start values of the Real parameters, read from the committed modelDescription.xml (the
    FMU's single source of truth; or from ``xml_text``, e.g. an FMU's own): Table 1 of Lyu et
    al. (2021) and the default excitation. Empty when there is neither (a remote study worker
    before it got its FMU, see use_fmu)."""
    import xml.etree.ElementTree as ET

    if xml_text is None:
        path = ROOT / "modelDescription" / "modelDescription.xml"
        if not path.is_file():
            return {}
        xml_text = path.read_text()
    root = ET.fromstring(xml_text)
    out = {}
    for v in root.iter("ScalarVariable"):
        real = v.find("Real")
        if v.get("causality") == "parameter" and real is not None and real.get("start"):
            out[v.get("name")] = float(real.get("start"))
    return out


#: The FMU's parameter defaults (Table 1, A = 15 mm, f = 7 Hz), SI units.
TABLE1 = _parameter_defaults()

#: Recorded in the fine steady-state period and in time series.
SERIES_VARS = [
    "bolster_displacement", "bolster_velocity", "excitation_displacement",
    "normal_force_wedge_side_frame", "normal_force_wedge_bolster", "sticking",
    "contact_lost", "sliding_direction", "friction_energy",
]

CALCULATED_VARS = [
    "natural_frequency", "coefficient_f_up", "coefficient_h_up", "coefficient_l_up",
    "coefficient_f_down", "coefficient_h_down", "coefficient_l_down",
    "harmonic_balance_amplitude", "harmonic_balance_phase",
    "harmonic_balance_isolation_rate",
]


def full_parameters(params: dict | None) -> dict:
    p = dict(TABLE1)
    p.update(params or {})
    return p


def omega0(params: dict) -> float:
    p = full_parameters(params)
    return math.sqrt(p["bolster_spring_stiffness"] / p["bolster_mass"])


def nondimensional(params: dict) -> tuple[float, float]:
    """(a, psi) of the case: a = w0^2 A/g, psi = 2 pi f / w0."""
    p = full_parameters(params)
    w0 = omega0(p)
    return (w0 ** 2 * p["excitation_amplitude"] / p["gravity"],
            2 * math.pi * p["excitation_frequency"] / w0)


# --------------------------------------------------------------------------------------
# One FMU per process, one reused instance per thread
# --------------------------------------------------------------------------------------

_RT: fmudriver.ExtractedFMU | None = None
_RT_LOCK = threading.Lock()
_LOCAL = threading.local()
#: Run every case in the thread's one instance, reset with fmi2Reset after each case (the
#: default); False: a fresh instance per case, freed at its end.
REUSE = True


def runtime() -> fmudriver.ExtractedFMU:
    """The FMU of this process, extracted on first use (to a temporary directory removed at
    exit): call it before forking workers so that they share it."""
    global _RT
    with _RT_LOCK:
        if _RT is None:
            _RT = fmudriver.extract(FMU_PATH, prefix="fwsweep-")
        return _RT


def use_fmu(path) -> None:
    """Runs the cases with the FrictionWedge FMU at ``path`` from now on (a study worker that
    received its copy of the FMU); instances of the previous one are freed."""
    global FMU_PATH, _RT
    with _RT_LOCK:
        if _RT is not None and Path(path) == Path(FMU_PATH):
            return
        FMU_PATH = Path(path)
        _RT = None
        if not TABLE1:  # a worker without the repository: the defaults of the FMU itself
            import zipfile

            with zipfile.ZipFile(FMU_PATH) as z:
                TABLE1.update(_parameter_defaults(z.read("modelDescription.xml").decode()))
    for slave in getattr(_LOCAL, "free", []):
        slave.close()
    _LOCAL.free = []


class FMUError(RuntimeError):
    pass


class Case(fmudriver.Slave):
    """An instance of the sweep's FMU (not initialized) with ``record``."""

    def __init__(self):
        rt = runtime()
        super().__init__(rt.unzipdir, rt.md, name=f"sweep{os.getpid()}")

    def start(self, params: dict | None = None, start_time: float = 0.0):
        """Initializes with the case's parameters; a refusal raises FMUError with the FMU's
        error messages."""
        try:
            self.init(start_time=start_time, **(params or {}))
        except Exception as exc:
            raise FMUError("; ".join(m for s, _, m in self.messages if s >= 3)
                           or str(exc)) from None
        return self

    def record(self, t_end: float, n: int, names=SERIES_VARS) -> dict:
        """n equal steps from the current time to t_end; returns the samples after each
        step (not the starting point) plus ``time``."""
        groups = self.by_type(names)
        real, ints, bools = (groups[ty] for ty in ("Real", "Integer", "Boolean"))
        vr_r, vr_i, vr_b = self.vrs(real), self.vrs(ints), self.vrs(bools)
        t0 = self.t
        h = (t_end - t0) / n
        R = np.empty((n, len(real)))
        I = np.empty((n, len(ints)), dtype=np.int64)
        B = np.empty((n, len(bools)), dtype=bool)
        times = t0 + h * np.arange(1, n + 1)
        times[-1] = t_end
        fmu = self.fmu
        t = t0
        for k in range(n):
            tn = times[k]
            fmu.doStep(t, tn - t)
            t = tn
            if vr_r:
                R[k] = fmu.getReal(vr_r)
            if vr_i:
                I[k] = fmu.getInteger(vr_i)
            if vr_b:
                B[k] = fmu.getBoolean(vr_b)
        self.t = t_end
        out = {"time": times}
        out.update({x: R[:, j] for j, x in enumerate(real)})
        out.update({x: I[:, j] for j, x in enumerate(ints)})
        out.update({x: B[:, j] for j, x in enumerate(bools)})
        return out


class Instance(Case):
    """A fresh initialized instance with the case's parameters (context manager, freed at
    its end); an initialization the FMU refuses raises FMUError with the FMU's messages."""

    def __init__(self, params: dict | None = None, start_time: float = 0.0):
        super().__init__()
        try:
            self.start(params, start_time)
        except FMUError:
            self.close()
            raise


def _release(case: Case) -> None:
    """Back to the thread's pool after fmi2Reset (REUSE), else (or if the reset fails) freed."""
    if REUSE and case.reset():
        _LOCAL.free = getattr(_LOCAL, "free", []) + [case]
    else:
        case.close()


@contextmanager
def instance(params: dict | None = None, start_time: float = 0.0):
    """An initialized instance for one case: the thread's instance after fmi2Reset (REUSE),
    else a fresh one; given back (reset) or freed at the end of the ``with`` block. A
    refused initialization raises FMUError with the FMU's messages."""
    free = getattr(_LOCAL, "free", [])
    case = free.pop() if free else Case()
    try:
        case.start(params, start_time)
        yield case
    except Exception as exc:
        if not isinstance(exc, FMUError) and case.errors():
            exc.fmu_messages = case.errors()  # what the FMU logged, for the error's row
        raise
    finally:
        _release(case)


# --------------------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------------------

def calculated(params: dict | None = None) -> dict:
    """The FMU's calculated parameters (coefficients, harmonic balance) for a case."""
    with instance(params) as inst:
        return inst.sample(CALCULATED_VARS)


def simulate(params: dict | None = None, t_end: float = 2.0, dt: float = 1e-4,
             names=SERIES_VARS) -> dict:
    """Time series from rest (t = 0 included, outputs at the initial state)."""
    with instance(params) as inst:
        first = inst.sample(names)
        out = inst.record(t_end, int(round(t_end / dt)), names)
        n_warn = len(inst.warnings())
    res = {"time": np.concatenate([[0.0], out["time"]])}
    for x in names:
        res[x] = np.concatenate([[first[x]], out[x]])
    res["warnings"] = n_warn
    return res


def stick_intervals(t, flag) -> list[tuple[float, float]]:
    """[start, end) intervals of the samples where ``flag`` is true."""
    flag = np.asarray(flag, dtype=bool)
    t = np.asarray(t)
    if not flag.any():
        return []
    d = np.diff(np.concatenate([[0], flag.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = t[1] - t[0] if len(t) > 1 else 0.0
    return [(t[a], t[b] + dt) for a, b in zip(starts, ends)]


def classify(y, sticking) -> str:
    """Stick pattern of one steady-state period sampled uniformly: 'none', 'peak',
    'trough', 'both' or 'permanent'. A stick interval (Y_b frozen at a turning point) is
    at the peak if its Y_b lies above the mid-range of the period, else at the trough.
    The period is treated as cyclic (an interval may wrap around its ends)."""
    y = np.asarray(y)
    s = np.asarray(sticking, dtype=bool)
    if s.all():
        return "permanent"
    if not s.any():
        return "none"
    mid = 0.5 * (y.max() + y.min())
    at_peak = bool((y[s] > mid).any())
    at_trough = bool((y[s] <= mid).any())
    if at_peak and at_trough:
        return "both"
    return "peak" if at_peak else "trough"


def _n_intervals_cyclic(s) -> int:
    s = np.asarray(s, dtype=bool)
    if s.all():
        return 1
    return int(np.count_nonzero(s & ~np.roll(s, 1)))


def steady_state(params: dict | None = None, samples: int = 1000, max_periods: int = 3000,
                 tol: float = 1e-9) -> dict:
    """Periodic steady state from rest; see the module docstring. Returns a flat dict of
    scalars plus ``period`` (the last sampled period as arrays, time from its start)."""
    p = full_parameters(params)
    f = p["excitation_frequency"]
    A = p["excitation_amplitude"]
    T = 1.0 / f
    res = {"frequency": f, "amplitude": A}
    res["a"], res["psi"] = nondimensional(p)
    held = instance(params)
    try:
        inst = held.__enter__()
    except FMUError as exc:
        res.update(error=str(exc), converged=False)
        return res
    bnames = ["bolster_displacement", "bolster_velocity", "sliding_direction"]
    try:
        res.update(inst.sample(CALCULATED_VARS))
        k = 0
        prev = inst.sample(bnames)
        converged = False
        max_dy = math.inf
        last = None
        while k < max_periods:
            inst.step(T, (k + 1) * T)
            k += 1
            cur = inst.sample(bnames)
            same = (abs(cur["bolster_displacement"] - prev["bolster_displacement"]) < 0.1 * tol
                    and abs(cur["bolster_velocity"] - prev["bolster_velocity"]) < 1e-7
                    and cur["sliding_direction"] == prev["sliding_direction"])
            prev = cur
            if same or k >= max_periods - 2:
                a = inst.record((k + 1) * T, samples)
                b = inst.record((k + 2) * T, samples)
                k += 2
                max_dy = float(np.max(np.abs(b["bolster_displacement"] - a["bolster_displacement"])))
                last = b
                if max_dy < tol:
                    converged = True
                    break
                prev = inst.sample(bnames)
        n_warn = len(inst.warnings())
        isolation_fmu = inst.sample(["isolation_rate", "isolation_rate_with_offset"])
    finally:
        held.__exit__(None, None, None)
    per = {x: last[x] for x in SERIES_VARS}
    per["time"] = last["time"] - (k - 1) * T  # from the start of the period
    y = per["bolster_displacement"]
    s = per["sticking"]
    mean = float(np.mean(y))
    rms = float(np.std(y))
    rms_off = float(np.sqrt(np.mean(y ** 2)))
    den = A * (2 * math.pi * f / omega0(p)) ** 2 / math.sqrt(2)
    res.update(
        converged=converged,
        periods=k,
        t_end=k * T,
        max_dy=max_dy,
        stick_fraction=float(np.mean(s)),
        stick_intervals_per_period=_n_intervals_cyclic(s),
        friction_energy_per_period=float(last["friction_energy"][-1] - a["friction_energy"][-1]),
        pattern=classify(y, s),
        contact_lost=bool(per["contact_lost"].any()
                          or min(per["normal_force_wedge_side_frame"].min(),
                                 per["normal_force_wedge_bolster"].min()) < 0),
        min_normal_force_side_frame=float(per["normal_force_wedge_side_frame"].min()),
        min_normal_force_bolster=float(per["normal_force_wedge_bolster"].min()),
        mean=mean,
        rms=rms,
        rms_with_offset=rms_off,
        y_max=float(y.max()),
        y_min=float(y.min()),
        peak_to_peak=float(y.max() - y.min()),
        isolation_rate=20 * math.log10(rms / den) if rms > 0 else -math.inf,
        isolation_rate_with_offset=20 * math.log10(rms_off / den) if rms_off > 0 else -math.inf,
        fmu_isolation_rate_all_periods=isolation_fmu["isolation_rate"],
        fmu_isolation_rate_with_offset_all_periods=isolation_fmu["isolation_rate_with_offset"],
        warnings=n_warn,
        period=per,
    )
    return res


# --------------------------------------------------------------------------------------
# Parallel execution (through the study runner) with a progress bar
# --------------------------------------------------------------------------------------


class Progress:
    def __init__(self, total: int, label: str = "cases", stream=sys.stderr, width: int = 40):
        self.total, self.label, self.stream, self.width = total, label, stream, width
        self.done = 0
        self.t0 = time.perf_counter()
        self._last = -1.0
        self.draw()

    def draw(self, force=False):
        now = time.perf_counter()
        if not force and now - self._last < 0.2 and self.done < self.total:
            return
        self._last = now
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(frac * self.width)
        el = now - self.t0
        eta = el / frac - el if frac > 0 else float("nan")
        tty = self.stream.isatty()
        end = "\r" if tty and self.done < self.total else "\n"
        if not tty and self.done < self.total:  # a log file: one line per 10 %
            decile = int(10 * frac)
            if decile == getattr(self, "_decile", -1):
                return
            self._decile = decile
        self.stream.write(f"[{bar:<{self.width}}] {self.done:4d}/{self.total} {self.label}"
                          f"  {el:6.1f} s elapsed, eta {eta:5.1f} s{end}")
        self.stream.flush()

    def update(self, n=1):
        self.done += n
        self.draw(force=self.done == self.total)


def run_tasks(tasks, processes: int | None = None, label: str = "cases") -> dict:
    """tasks: list of (key, function name in this module, kwargs). Returns {key: result}.
    The cases run through the study runner (scripts/study.py: ``execute`` on Dask) on a
    LocalCluster of ``processes`` worker processes (default: the CPU count; 1: one worker
    thread in this process), each worker thread reusing its instance; the longest cases
    should come first for balance."""
    import study

    processes = processes or os.cpu_count() or 1
    client = study.make_client(workers=processes, processes=processes > 1, quiet=True)
    try:
        return study.run_tasks(tasks, client, label=label)
    finally:
        study.close_client(client)
