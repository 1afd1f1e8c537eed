"""Parameter studies of the built FMUs on Dask (``scripts/study STUDY.toml``; docs/studies.md).

A study is a TOML (or JSON) file: the varied parameters (``[vary.<axis>]``: a grid, a list or
random samples with a seed), the fixed ones (``[fixed]``), the run (``[run]``: ``kind =
"steady"`` for the periodic steady state of fwsweep.steady_state, ``"transient"`` for a fixed
time from rest, ``"wagon"`` for the loaded wagon of vehicle.py) and the metrics kept. It runs
on a ``LocalCluster`` (all cores) or on an existing Dask cluster (``--scheduler``); each worker
thread runs its cases in one FMU instance reset with fmi2Reset (fwsweep.instance).

Nothing is lost: the results are written as they come in, as Parquet parts in
``out/studies/<name>-<hash>/parts/``, where ``<hash>`` is the study's hash (FMU contents,
points, run, metrics). Running the same study again resumes it: only the points without a
result run. A run that the FMU refuses (``refused``) or that fails (``failed``) is a row
with its message; a run whose worker died too often (``lost``) is recorded and run again on
the next resume. At the end ``results.parquet`` and ``results.csv`` (sorted by point, floats
written exactly) and the maps ``map_<x>_<y>.png`` are written; reruns are bit-identical.

The same runner (``execute``) runs scripts/reproduce_paper.py's cases and fwsweep.run_tasks.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import math
import os
import socket
import sys
import time
import tomllib
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmudriver  # noqa: E402
import fwsweep as fw  # noqa: E402

ROOT = fmudriver.ROOT
#: Bumped whenever a metric's definition changes (it is part of the study hash).
RESULTS_VERSION = 1
#: Units of an axis' values: their factor to the FMU's SI unit (SI names are labels only).
UNITS = {None: 1.0, "mm": 1e-3, "deg": math.pi / 180, "km/h": 1 / 3.6, "percent": 1e-2,
         **{u: 1.0 for u in ("SI", "1", "m", "Hz", "kg", "N/m", "N", "rad", "s", "m/s")}}
#: Units converted by a division instead (km/h: v / 3.6 is the correctly rounded m/s).
DIVISORS = {"km/h": 3.6}
KINDS = ("steady", "transient", "wagon")
#: Columns of the parts that are not results (left out of results.parquet).
BOOKKEEPING = ("run_seconds", "worker")

# -- metrics: name -> pandas dtype, per kind ------------------------------------------------------

STEADY_METRICS = {
    "frequency": "float64", "amplitude": "float64", "a": "float64", "psi": "float64",
    "converged": "boolean", "periods": "Int64", "t_end": "float64", "max_dy": "float64",
    "stick_fraction": "float64", "stick_intervals_per_period": "Int64", "pattern": "string",
    "contact_lost": "boolean", "min_normal_force_side_frame": "float64",
    "min_normal_force_bolster": "float64", "mean": "float64", "rms": "float64",
    "rms_with_offset": "float64", "y_min": "float64", "y_max": "float64",
    "peak_to_peak": "float64", "isolation_rate": "float64",
    "isolation_rate_with_offset": "float64", "friction_energy_per_period": "float64",
    "harmonic_balance_amplitude": "float64", "harmonic_balance_phase": "float64",
    "harmonic_balance_isolation_rate": "float64", "warnings": "Int64",
}
TRANSIENT_METRICS = {
    "stick_fraction": "float64", "stick_count": "Int64", "peak_to_peak": "float64",
    "rms": "float64", "y_final": "float64", "friction_energy": "float64",
    "contact_lost": "boolean", "min_normal_force_side_frame": "float64",
    "min_normal_force_bolster": "float64", "warnings": "Int64",
}
WAGON_METRICS = {
    "rms_front_acceleration": "float64", "rms_rear_acceleration": "float64",
    "max_abs_front_acceleration": "float64", "rms_bounce_acceleration": "float64",
    "stick_count_FL": "Int64", "stick_count_FR": "Int64", "stick_count_RL": "Int64",
    "stick_count_RR": "Int64", "stick_count": "Int64", "contact_lost": "boolean",
    "diverged_at": "float64",
}
METRICS = {"steady": STEADY_METRICS, "transient": TRANSIENT_METRICS, "wagon": WAGON_METRICS}
#: Defaults of [run] per kind.
RUN_DEFAULTS = {
    "steady": {"samples": 500, "max_periods": 3000, "tol": 1e-9},
    "transient": {"stop_time": 2.0, "step": 1e-3, "discard": 0.0},
    "wagon": {"stop_time": 2.0, "step": 1e-3, "master": "gauss-seidel"},
}
FMUS = {"steady": ("FrictionWedge",), "transient": ("FrictionWedge",),
        "wagon": ("FrictionWedge", "CarBody", "TrackIrregularity")}


class StudyError(ValueError):
    """A study file that cannot be run (the message says what is wrong)."""


# -- the study file ----------------------------------------------------------------------------

def _axis_values(name: str, ax: dict, rng_draws: dict) -> list | None:
    """The values of a deterministic axis (None for a random one, drawn later)."""
    kinds = [k for k in ("linspace", "values", "uniform", "normal") if k in ax]
    if len(kinds) != 1:
        raise StudyError(f"[vary.{name}] needs exactly one of linspace, values, uniform, "
                         f"normal (it has {kinds or 'none'})")
    k = kinds[0]
    if k == "linspace":
        a, b, n = ax["linspace"]
        vals = np.linspace(float(a), float(b), int(n))
    elif k == "values":
        if all(isinstance(v, int) and not isinstance(v, bool) for v in ax["values"]) \
                and "round" not in ax and ax.get("unit") in (None, "1"):
            return [int(v) for v in ax["values"]]  # an Integer variable (track class, seed)
        vals = np.asarray(ax["values"], dtype=float)
    else:
        rng_draws[name] = (k, [float(x) for x in ax[k]])
        return None
    if "round" in ax:
        vals = np.round(vals, int(ax["round"]))
    return [float(v) for v in vals]


@dataclass
class Study:
    """A loaded study: its spec (as read), points (axis -> value, in the axes' units)."""
    spec: dict
    path: Path | None = None

    def __post_init__(self):
        s = self.spec
        self.name = str(s.get("name") or (self.path.stem if self.path else "study"))
        run = dict(s.get("run", {}))
        self.kind = run.pop("kind", "steady")
        if self.kind not in KINDS:
            raise StudyError(f"[run] kind = {self.kind!r}: choose from {KINDS}")
        self.run = dict(RUN_DEFAULTS[self.kind])
        unknown = set(run) - set(self.run)
        if unknown:
            raise StudyError(f"[run] has unknown keys {sorted(unknown)} for kind "
                             f"{self.kind!r} (valid: {sorted(self.run)})")
        self.run.update(run)
        self.fixed = dict(s.get("fixed", {}))
        self.axes = dict(s.get("vary", {}))
        if not self.axes:
            raise StudyError("the study varies nothing: add a [vary.<parameter>] table")
        for name, ax in self.axes.items():
            if ax.get("unit") not in UNITS:
                raise StudyError(f"[vary.{name}] unit = {ax.get('unit')!r}: choose from "
                                 f"{[u for u in UNITS if u]}")
        all_metrics = METRICS[self.kind]
        self.metrics = list(s.get("metrics", all_metrics))
        bad = [m for m in self.metrics if m not in all_metrics]
        if bad:
            raise StudyError(f"unknown metrics {bad} for kind {self.kind!r} "
                             f"(valid: {list(all_metrics)})")
        self.points = self._points()
        self.plot = dict(s.get("plot", {}))

    @classmethod
    def load(cls, path) -> "Study":
        path = Path(path)
        text = path.read_text()
        try:
            spec = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
        except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
            raise StudyError(f"{path}: {exc}") from None
        return cls(spec, path)

    def _points(self) -> list[dict]:
        draws: dict = {}
        grid = {}
        for name, ax in self.axes.items():
            vals = _axis_values(name, ax, draws)
            if vals is not None:
                grid[name] = vals
        combos = [dict(zip(grid, c)) for c in itertools.product(*grid.values())]
        if draws:
            sample = self.spec.get("sample", {})
            if "n" not in sample or "seed" not in sample:
                raise StudyError("random axes need [sample] n = ... and seed = ...")
            rng = np.random.default_rng(int(sample["seed"]))
            n = int(sample["n"])
            drawn = {}
            for name, (k, (p1, p2)) in draws.items():
                x = rng.uniform(p1, p2, n) if k == "uniform" else rng.normal(p1, p2, n)
                if "round" in self.axes[name]:
                    x = np.round(x, int(self.axes[name]["round"]))
                drawn[name] = [float(v) for v in x]
            combos = [{**c, **{nm: drawn[nm][i] for nm in draws}}
                      for c in combos for i in range(n)]
        order = list(self.axes)
        return [{nm: c[nm] for nm in order} for c in combos]

    def targets(self, axis: str) -> list[str]:
        t = self.axes[axis].get("set", axis)
        return [t] if isinstance(t, str) else list(t)

    def parameters(self, point: dict) -> dict:
        """The FMU values of a point: fixed ones, then each axis' value (in SI) to its
        targets (``set``; default: the variable named like the axis)."""
        p = dict(self.fixed)
        for axis, v in point.items():
            unit = self.axes[axis].get("unit")
            scale = UNITS[unit]
            for t in self.targets(axis):
                p[t] = (v / DIVISORS[unit] if unit in DIVISORS
                        else v * scale if scale != 1.0 else v)
        return p

    def fmu_paths(self, fmu_dir=None) -> dict:
        d = Path(fmu_dir or self.spec.get("fmu_dir") or fmudriver.FMU_DIR)
        if not d.is_absolute():
            d = ROOT / d
        return {ident: d / f"{ident}.fmu" for ident in FMUS[self.kind]}

    def digest(self, fmus: dict) -> str:
        """The study's hash: what the results depend on (not its name, plots or output)."""
        content = {
            "version": RESULTS_VERSION, "kind": self.kind, "run": self.run,
            "fixed": self.fixed, "metrics": self.metrics,
            "axes": {a: {"unit": ax.get("unit"), "set": self.targets(a)}
                     for a, ax in self.axes.items()},
            "points": self.points, "fmus": {k: fmu_digest(p) for k, p in fmus.items()},
        }
        return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def fmu_digest(path) -> str:
    """sha256 of an FMU's member names and contents (not the zip's timestamps)."""
    path = Path(path)
    if not path.is_file():
        raise StudyError(f"{path} is missing: run scripts/build-fmu --skip-windows")
    h = hashlib.sha256()
    with zipfile.ZipFile(path) as z:
        for name in sorted(z.namelist()):
            h.update(name.encode() + b"\0")
            h.update(hashlib.sha256(z.read(name)).digest())
    return h.hexdigest()


# -- the runs (on the workers) -------------------------------------------------------------------

_WAGON_FMUS: dict = {}


def _worker_plugin_base():
    from distributed.diagnostics.plugin import WorkerPlugin

    return WorkerPlugin


class FMUCopies(_worker_plugin_base()):
    """Dask worker plugin: every worker gets the study's FMUs (their bytes) once and runs its
    cases with them (fwsweep.use_fmu): from the driver's paths when it sees the same files
    there (same machine), else from copies written to its local directory, so that a cluster
    needs no shared file system."""

    name = "friction-wedge-fmus"

    def __init__(self, fmus: dict):
        self.paths = {ident: str(p) for ident, p in fmus.items()}
        self.digests = {ident: fmu_digest(p) for ident, p in fmus.items()}
        self.blobs = {ident: Path(p).read_bytes() for ident, p in fmus.items()}
        self.digest = hashlib.sha256("".join(self.digests[k] for k in sorted(self.digests))
                                     .encode()).hexdigest()[:16]

    def setup(self, worker=None):
        dirs = {str(Path(p).parent) for p in self.paths.values()}
        if len(dirs) == 1 and all(Path(p).is_file() and fmu_digest(p) == self.digests[k]
                                  for k, p in self.paths.items()):
            install_fmus(dirs.pop())  # the driver's own files (same machine, unchanged)
            return
        base = Path(getattr(worker, "local_directory", None) or os.getcwd())
        d = base / f"fmus-{self.digest}"
        d.mkdir(parents=True, exist_ok=True)
        for ident, blob in self.blobs.items():
            p = d / f"{ident}.fmu"
            if not p.exists():
                tmp = p.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_bytes(blob)
                os.replace(tmp, p)
        install_fmus(str(d))

    def teardown(self, worker=None):
        pass


def install_fmus(fmu_dir: str) -> None:
    """The FMUs of this process from now on (FrictionWedge for the sweeps, all three for
    the wagon)."""
    fw.use_fmu(Path(fmu_dir) / "FrictionWedge.fmu")
    _WAGON_FMUS.clear()
    _WAGON_FMUS["dir"] = fmu_dir


def _steady(params: dict, run: dict) -> dict:
    r = fw.steady_state(params, samples=int(run["samples"]), max_periods=int(run["max_periods"]),
                        tol=float(run["tol"]))
    r.pop("period", None)
    if "error" in r:
        exc = fw.FMUError(r.pop("error"))
        exc.partial = r  # what is known without a run (frequency, a, psi, converged False)
        raise exc
    return r


def _transient(params: dict, run: dict) -> dict:
    names = ["bolster_displacement", "sticking", "contact_lost", "stick_count",
             "friction_energy", "normal_force_wedge_side_frame", "normal_force_wedge_bolster"]
    t_end, h = float(run["stop_time"]), float(run["step"])
    with fw.instance(params) as inst:
        out = inst.record(t_end, int(round(t_end / h)), names)
        n_warn = len(inst.warnings())
    keep = out["time"] > float(run["discard"]) - 1e-12
    y = out["bolster_displacement"][keep]
    return {
        "stick_fraction": float(np.mean(out["sticking"][keep])),
        "stick_count": int(out["stick_count"][-1]),
        "peak_to_peak": float(y.max() - y.min()), "rms": float(np.std(y)),
        "y_final": float(y[-1]), "friction_energy": float(out["friction_energy"][-1]),
        "contact_lost": bool(out["contact_lost"][keep].any()),
        "min_normal_force_side_frame": float(out["normal_force_wedge_side_frame"][keep].min()),
        "min_normal_force_bolster": float(out["normal_force_wedge_bolster"][keep].min()),
        "warnings": n_warn,
    }


def _wagon(params: dict, run: dict) -> dict:
    import vehicle as v

    if "fmus" not in _WAGON_FMUS:
        _WAGON_FMUS["fmus"] = v.extracted(_WAGON_FMUS.get("dir", v.FMU_DIR))
    parts = {"car": dict(v.CAR_BODY), "suspension": dict(v.SUSPENSION), "track": dict(v.TRACK)}
    for key, val in params.items():
        group, _, name = key.partition(".")
        if group not in parts or not name:
            raise fw.FMUError(f"wagon parameter {key!r}: write car.<name>, suspension.<name> "
                              "or track.<name>")
        parts[group][name] = val
    # The suspension's parameters checked first in a captured instance: a refusal is then an
    # FMUError with the FMU's message (the wagon's own instances print their messages).
    with fw.instance({**v.loaded_suspension(parts["car"], parts["suspension"]),
                      "excitation_source": 1}):
        pass
    try:
        w = v.Wagon(fmus=_WAGON_FMUS["fmus"], car=parts["car"], susp=parts["suspension"],
                    track=parts["track"])
    except fmudriver.FMICallException as exc:
        raise fw.FMUError(f"the wagon's FMUs refused its parameters: {exc}") from None
    try:
        r = w.run(float(run["stop_time"]), float(run["step"]), str(run["master"]))
    finally:
        w.free()
    rms = lambda x: float(np.sqrt(np.mean(np.asarray(x) ** 2)))  # noqa: E731
    out = {"rms_front_acceleration": rms(r["car.front_acceleration"]),
           "rms_rear_acceleration": rms(r["car.rear_acceleration"]),
           "max_abs_front_acceleration": float(np.max(np.abs(r["car.front_acceleration"]))),
           "rms_bounce_acceleration": rms(r["car.bounce_acceleration"]),
           "diverged_at": math.nan if r.diverged_at is None else float(r.diverged_at)}
    for s in v.SHORT:
        out[f"stick_count_{s}"] = int(r[f"{s}.stick_count"][-1])
    out["stick_count"] = sum(out[f"stick_count_{s}"] for s in v.SHORT)
    lost = [k for k in r.columns if k.endswith(".contact_lost")]
    out["contact_lost"] = bool(any(np.asarray(r[k]).any() for k in lost)) if lost else (
        min(float(np.min(r[f"{s}.normal_force_wedge_side_frame"])) for s in v.SHORT) < 0
        or min(float(np.min(r[f"{s}.normal_force_wedge_bolster"])) for s in v.SHORT) < 0)
    return out


RUNNERS = {"steady": _steady, "transient": _transient, "wagon": _wagon}


def run_point(kind: str, params: dict, run: dict, metrics) -> dict:
    """One run: status ("ok", "refused": the FMU refused the parameters, "failed": a call
    failed during the run), the error message and the metrics (missing ones None)."""
    t0 = time.perf_counter()
    row = {"status": "ok", "error": None}
    try:
        got = RUNNERS[kind](params, run)
    except fw.FMUError as exc:
        row.update(status="refused", error=str(exc))
        got = getattr(exc, "partial", {})
    except Exception as exc:  # a run that fails is a row with its message, never lost
        msgs = getattr(exc, "fmu_messages", None)
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}"
                   + (f" (FMU: {'; '.join(msgs)})" if msgs else ""))
        got = {}
    for m in metrics:
        row[m] = got.get(m)
    row["run_seconds"] = time.perf_counter() - t0
    return row


def run_batch(kind: str, run: dict, metrics, batch) -> list[dict]:
    """The rows of a batch of (point_id, parameters), in order."""
    rows = []
    worker = f"{socket.gethostname()}:{os.getpid()}"
    for pid, params in batch:
        row = {"point_id": pid, **run_point(kind, params, run, metrics), "worker": worker}
        rows.append(row)
    return rows


def call_task(task):
    """One (key, function name of fwsweep, kwargs) task of reproduce_paper / run_tasks:
    (key, result, seconds); a refusal is {"error": message}."""
    key, fn, kwargs = task
    t0 = time.perf_counter()
    try:
        out = getattr(fw, fn)(**kwargs)
    except fw.FMUError as exc:
        out = {"error": str(exc)}
    return key, out, time.perf_counter() - t0


# -- the cluster ---------------------------------------------------------------------------------

#: Dask settings of the LocalCluster (docs/studies.md §6): no statistical profiler (it samples
#: the running thread's stack every 10 ms: 3-15 % of a worker's CPU on these Python-heavy
#: runs), and the event-loop tick, system and memory monitors once a second instead of every
#: 20/500/100 ms (an idle cluster then costs about 1 % of a core instead of 5 %).
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def make_client(scheduler: str | None = None, workers: int | None = None,
                threads_per_worker: int = 1, processes: bool = True, quiet: bool = False):
    """A dask.distributed Client: of the cluster at ``scheduler`` (tcp://host:8786), else of
    a new LocalCluster with ``workers`` workers (default: one per core) of
    ``threads_per_worker`` threads, in processes or (``processes=False``) threads of this
    process. The scripts are uploaded to a remote cluster's workers."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        here = Path(__file__).resolve().parent
        for mod in ("fmudriver.py", "fwsweep.py", "vehicle.py", "study.py"):
            client.upload_file(str(here / mod))
        return client
    if quiet:
        logging.getLogger("distributed").setLevel(logging.ERROR)
    n = workers or os.cpu_count() or 1
    dask.config.set(QUIET_CLUSTER)
    cluster = LocalCluster(n_workers=n, threads_per_worker=threads_per_worker,
                           processes=processes, dashboard_address=":0",
                           silence_logs=logging.ERROR if quiet else logging.WARNING)
    return Client(cluster)


def dashboard(client) -> str | None:
    """The dashboard link of the client's cluster, None without one (no bokeh)."""
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return None
    try:
        return client.dashboard_link
    except Exception:
        return None


def close_client(client):
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def execute(fn, items, client, on_result, label="runs", progress=True, weight=len,
            stop=None):
    """The runner: ``fn(item)`` for every item on the client's workers; ``on_result(item,
    result_or_exception)`` as each finishes (in completion order); a progress bar with the
    time left counts ``weight(result)`` units. ``stop()`` true ends the loop early (the rest
    cancelled). A task whose worker died too often (KilledWorker) is given as its exception."""
    from distributed import as_completed

    total = sum(weight(it) for it in items) if weight else len(items)
    bar = fw.Progress(total, label) if progress else None
    token = uuid.uuid4().hex[:8]
    futs = {client.submit(fn, it, key=f"{label}-{token}-{i}", pure=False): it
            for i, it in enumerate(items)}
    ac = as_completed(futs, with_results=True, raise_errors=False)
    try:
        for fut, res in ac:
            it = futs[fut]
            if fut.status == "error":  # as_completed gives (type, exception, traceback)
                res = res[1] if isinstance(res, tuple) and len(res) == 3 else fut.exception()
            on_result(it, res)
            if bar is not None:
                bar.update(weight(it) if weight else 1)
            if stop is not None and stop():
                break
    finally:
        pending = [f for f in futs if not f.done()]
        if pending:
            client.cancel(pending)
    return bar


def run_tasks(tasks, client, label="cases", progress=True) -> dict:
    """fwsweep-style tasks (key, function, kwargs) through ``execute``: {key: result}."""
    results = {}

    def got(task, res):
        if isinstance(res, BaseException):
            results[task[0]] = {"error": f"{type(res).__name__}: {res}"}
        else:
            results[res[0]] = res[1]

    execute(call_task, list(tasks), client, got, label=label, progress=progress,
            weight=lambda t: 1)
    return results


# -- results on disk -----------------------------------------------------------------------------

def _frame(rows, study: Study):
    import pandas as pd

    cols = {"point_id": "int64", "status": "string", "error": "string",
            **{m: METRICS[study.kind][m] for m in study.metrics},
            "run_seconds": "float64", "worker": "string"}
    nan = float("nan")
    data = {}
    for c, ty in cols.items():
        vals = [r.get(c) for r in rows]
        if ty == "float64":
            data[c] = np.array([nan if v is None else v for v in vals], dtype=np.float64)
        else:
            data[c] = pd.array(vals, dtype=ty)
    return pd.DataFrame(data)


class Store:
    """The study's directory: study.json, parts/part-NNNNN.parquet, results.*, map_*.png."""

    def __init__(self, study: Study, digest: str, out: Path):
        self.study, self.digest = study, digest
        self.dir = Path(out) / f"{study.name}-{digest[:12]}"
        self.parts = self.dir / "parts"
        self.parts.mkdir(parents=True, exist_ok=True)
        meta = self.dir / "study.json"
        if not meta.exists():
            info = {"name": study.name, "hash": digest, "kind": study.kind, "run": study.run,
                    "fixed": study.fixed, "axes": study.axes, "metrics": study.metrics,
                    "points": study.points}
            tmp = meta.with_suffix(".tmp")
            tmp.write_text(json.dumps(info, indent=1))
            os.replace(tmp, meta)

    def read(self):
        import pandas as pd

        files = sorted(self.parts.glob("part-*.parquet"))
        if not files:
            return _frame([], self.study)
        df = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
        # A point run twice (a lost row, then its result) counts once: its last row.
        return df.drop_duplicates("point_id", keep="last").reset_index(drop=True)

    def append(self, rows):
        if not rows:
            return
        n = len(list(self.parts.glob("part-*.parquet")))
        path = self.parts / f"part-{n:05d}.parquet"
        while path.exists():
            n += 1
            path = self.parts / f"part-{n:05d}.parquet"
        tmp = self.parts / f".{path.name}.{os.getpid()}.tmp"
        _frame(rows, self.study).to_parquet(tmp, index=False)
        os.replace(tmp, path)

    def finish(self):
        """results.parquet and results.csv: one row per point (axis values, status, error,
        metrics), sorted by point; bit-identical for the same study."""
        import pandas as pd

        df = self.read().drop(columns=list(BOOKKEEPING)).sort_values("point_id")
        pts = pd.DataFrame(self.study.points)
        pts.insert(0, "point_id", np.arange(len(pts), dtype=np.int64))
        df = pts.merge(df, on="point_id", how="left").reset_index(drop=True)
        df.to_parquet(self.dir / "results.parquet", index=False)
        write_exact_csv(df, self.dir / "results.csv")
        return df


def write_exact_csv(df, path):
    """CSV with floats as repr (round-trips exactly), missing values empty."""
    import csv

    import pandas as pd

    def cell(v):
        if v is None or v is pd.NA:
            return ""
        if isinstance(v, float):
            return "" if math.isnan(v) else repr(v)
        return str(v)

    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(df.columns)
        for row in df.itertuples(index=False):
            w.writerow([cell(v) for v in row])


# -- running a study -----------------------------------------------------------------------------

def default_batch(n_points: int, client) -> int:
    """Points per task: enough tasks to balance (8 per worker thread), at most 16 points."""
    try:
        threads = sum(client.nthreads().values()) or 1
    except Exception:
        threads = 1
    return max(1, min(16, n_points // (8 * threads)))


def run_study(study: Study, client, out=None, batch: int | None = None, progress=True,
              flush_seconds: float = 5.0, on_progress=None, plots=True, fmu_dir=None,
              stop_after: int | None = None):
    """Runs the points of ``study`` that have no result yet on ``client``; returns (results
    DataFrame, Store, number of points run now). Rows are written every ``flush_seconds``
    (and at the end, or when interrupted). ``on_progress(n_done_now)`` is called after each
    batch; ``stop_after`` ends it (as an interruption would) once that many were run."""
    fmus = study.fmu_paths(fmu_dir)
    digest = study.digest(fmus)
    store = Store(study, digest, Path(out or ROOT / "out" / "studies"))
    done = store.read()
    have = set(done.loc[done["status"] != "lost", "point_id"].tolist())
    todo = [i for i in range(len(study.points)) if i not in have]
    if progress:
        print(f"study {study.name} ({digest[:12]}): {len(study.points)} points, "
              f"{len(have)} done, {len(todo)} to run -> {store.dir}", file=sys.stderr)
    n_run = 0
    if todo:
        client.register_plugin(FMUCopies(fmus), name=FMUCopies.name)
        b = batch or default_batch(len(todo), client)
        items = [[(i, study.parameters(study.points[i])) for i in todo[k:k + b]]
                 for k in range(0, len(todo), b)]
        buffer, last = [], [time.monotonic()]

        def got(item, res):
            nonlocal n_run
            if isinstance(res, BaseException):  # the worker died (KilledWorker) or similar
                res = [{"point_id": pid, "status": "lost",
                        "error": f"{type(res).__name__}: {res}"} for pid, _ in item]
            buffer.extend(res)
            n_run += len(item)
            if time.monotonic() - last[0] > flush_seconds:
                store.append(buffer)
                buffer.clear()
                last[0] = time.monotonic()
            if on_progress is not None:
                on_progress(n_run)

        kind, run, metrics = study.kind, study.run, study.metrics
        try:
            execute(_BatchFn(kind, run, metrics), items, client, got, label="runs",
                    progress=progress,
                    stop=(lambda: n_run >= stop_after) if stop_after else None)
        finally:
            store.append(buffer)
    if n_run < len(todo) and stop_after:
        return None, store, n_run
    df = store.finish()
    if plots:
        plot_study(study, df, store.dir)
    return df, store, n_run


class _BatchFn:
    """run_batch with the study's kind, run and metrics bound (picklable)."""

    def __init__(self, kind, run, metrics):
        self.kind, self.run, self.metrics = kind, run, list(metrics)

    def __call__(self, batch):
        return run_batch(self.kind, self.run, self.metrics, batch)


def summary(df) -> str:
    counts = df["status"].value_counts(dropna=False).to_dict()
    return ", ".join(f"{v} {k}" for k, v in sorted(counts.items(), key=lambda kv: str(kv[0])))


# -- plots ---------------------------------------------------------------------------------------

PATTERN_MARKERS = {"peak": ("^", "peak"), "trough": ("v", "trough"),
                   "both": ("D", "peak and trough"), "permanent": ("s", "permanent")}


def regime_map(path, xs, ys, cell, xlabel, ylabel, title, metric="stick_fraction",
               label="fraction of a steady-state period spent stuck", vmin=0.0, vmax=1.0,
               contact_label="contact lost in steady state"):
    """A 2-D map: ``cell(x, y)`` gives the row (dict) of a grid point; colour = ``metric``,
    hatched where ``contact_lost``, the stick pattern as a marker, a red cross where the
    steady state did not converge, "n/a" where the FMU refused (a row with "error")."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    Z = np.full((len(ys), len(xs)), np.nan)
    fig, ax = plt.subplots(figsize=(9, 7))
    dx = np.diff(xs).mean() if len(xs) > 1 else 1.0
    dy = np.diff(ys).mean() if len(ys) > 1 else 1.0
    xe = np.concatenate([xs - dx / 2, [xs[-1] + dx / 2]])
    ye = np.concatenate([ys - dy / 2, [ys[-1] + dy / 2]])
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            r = cell(xv, yv)
            if r is None or r.get("error") or r.get(metric) is None:
                continue
            Z[i, j] = r[metric]
    cmap = plt.get_cmap("viridis").with_extremes(bad="lightgrey")
    pc = ax.pcolormesh(xe, ye, np.ma.masked_invalid(Z), cmap=cmap, vmin=vmin, vmax=vmax,
                       shading="flat")
    fig.colorbar(pc, ax=ax, label=label)
    seen = set()
    for yv in ys:
        for xv in xs:
            r = cell(xv, yv)
            if r is None or r.get("error"):
                ax.text(xv, yv, "n/a", ha="center", va="center", fontsize=6, color="k")
                continue
            if r.get("contact_lost"):
                ax.add_patch(plt.Rectangle((xv - dx / 2, yv - dy / 2), dx, dy, fill=False,
                                           hatch="///", edgecolor="tab:red", lw=0))
            if r.get("pattern") in PATTERN_MARKERS:
                m, lab = PATTERN_MARKERS[r["pattern"]]
                ax.plot(xv, yv, m, color="white", mec="k", ms=7,
                        label=lab if lab not in seen else None)
                seen.add(lab)
            if r.get("converged") is False:
                ax.plot(xv, yv, "x", color="tab:red", ms=9, mew=2,
                        label="not converged" if "nc" not in seen else None)
                seen.add("nc")
    handles, _labels = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor="none", edgecolor="tab:red", hatch="///",
                         label=contact_label))
    handles.append(Patch(color="lightgrey", label="n/a: rejected by the FMU"))
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(0, -0.1), ncol=3)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def row_dicts(df) -> list[dict]:
    """Rows as dicts, missing values None, the error under "error" only when there is one."""
    import pandas as pd

    out = []
    for r in df.to_dict("records"):
        d = {k: (None if (v is pd.NA or (isinstance(v, float) and math.isnan(v))) else v)
             for k, v in r.items()}
        if not d.get("error"):
            d.pop("error", None)
        out.append(d)
    return out


def _aggregate(rows):
    """One cell from the rows at a grid point (other axes varied): metrics averaged over
    the rows that ran, contact lost if any, pattern/converged when all agree."""
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        return {"error": rows[0].get("error") or "no result"}
    cell = {}
    for k in ok[0]:
        vals = [r.get(k) for r in ok]
        if all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in vals):
            cell[k] = float(np.mean(vals))
        elif len({str(v) for v in vals}) == 1:
            cell[k] = vals[0]
    cell["contact_lost"] = any(bool(r.get("contact_lost")) for r in ok)
    return cell


def axis_label(study: Study, axis: str) -> str:
    unit = study.axes[axis].get("unit")
    return f"{axis} [{unit}]" if unit else axis


def plot_study(study: Study, df, where: Path) -> list[Path]:
    """map_<x>_<y>.png of the study's two grid axes ([plot] x, y, metric; default: the
    first two axes, stick_fraction when the kind has it); with more axes each cell
    averages over the others. Random axes: a scatter plot instead."""
    axes = list(study.axes)
    if len(axes) < 2:
        return []
    x = study.plot.get("x", axes[1])
    y = study.plot.get("y", axes[0])
    metric = study.plot.get("metric", "stick_fraction" if "stick_fraction" in study.metrics
                            else study.metrics[0])
    rows = row_dicts(df)
    path = Path(where) / f"map_{x}_{y}.png"
    random_axes = [a for a in (x, y) if any(k in study.axes[a] for k in ("uniform", "normal"))]
    lim = (0.0, 1.0) if metric == "stick_fraction" else (None, None)
    title = f"{study.name}: {metric} ({study.kind}, {len(df)} runs)"
    if random_axes:
        _scatter(path, rows, x, y, metric, axis_label(study, x), axis_label(study, y), title,
                 lim)
        return [path]
    cells: dict = {}
    for r in rows:
        cells.setdefault((r[x], r[y]), []).append(r)
    xs = sorted({k[0] for k in cells})
    ys = sorted({k[1] for k in cells})
    regime_map(path, xs, ys, lambda xv, yv: _aggregate(cells[(xv, yv)]) if (xv, yv) in cells
               else None, axis_label(study, x), axis_label(study, y), title, metric=metric,
               label=metric, vmin=lim[0], vmax=lim[1],
               contact_label="contact lost in steady state" if study.kind == "steady"
               else "contact lost")
    return [path]


def _scatter(path, rows, x, y, metric, xlabel, ylabel, title, lim):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("status") == "ok" and r.get(metric) is not None]
    bad = [r for r in rows if r.get("status") != "ok"]
    fig, ax = plt.subplots(figsize=(9, 7))
    sc = ax.scatter([r[x] for r in ok], [r[y] for r in ok], c=[r[metric] for r in ok],
                    vmin=lim[0], vmax=lim[1], s=25)
    fig.colorbar(sc, ax=ax, label=metric)
    cl = [r for r in ok if r.get("contact_lost")]
    if cl:
        ax.plot([r[x] for r in cl], [r[y] for r in cl], "o", mfc="none", mec="tab:red", ms=9,
                label="contact lost")
    if bad:
        ax.plot([r[x] for r in bad], [r[y] for r in bad], "x", color="k",
                label="refused / failed")
    if cl or bad:
        ax.legend(fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- command line --------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description="Runs a parameter study (TOML or JSON) on Dask; "
                                 "see docs/studies.md.")
    ap.add_argument("study", type=Path, help="the study file, e.g. examples/stick_map.toml")
    ap.add_argument("--scheduler", help="an existing Dask scheduler, e.g. tcp://host:8786 "
                    "(default: a LocalCluster on this machine)")
    ap.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--threads-per-worker", type=int, default=1)
    ap.add_argument("--threads", action="store_true",
                    help="LocalCluster workers as threads of this process, not processes")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "studies",
                    help="where the study's directory goes (default: out/studies)")
    ap.add_argument("--batch", type=int, help="points per Dask task (default: automatic)")
    ap.add_argument("--flush-seconds", type=float, default=5.0,
                    help="write the finished runs at least this often (default 5 s)")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)
    try:
        study = Study.load(args.study)
    except (StudyError, OSError) as exc:
        print(f"study: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    client = make_client(args.scheduler, args.workers, args.threads_per_worker,
                         processes=not args.threads, quiet=True)
    try:
        link = dashboard(client)
        print(f"dask: {len(client.nthreads())} workers, "
              f"{sum(client.nthreads().values())} threads"
              + (f"; dashboard {link}" if link else " (no dashboard: pip install bokeh)"),
              file=sys.stderr)
        try:
            df, store, n_run = run_study(study, client, args.out, batch=args.batch,
                                         plots=not args.no_plots,
                                         flush_seconds=args.flush_seconds)
        except KeyboardInterrupt:
            print("\nstudy: interrupted; the finished runs are saved, run the same command "
                  "again to resume", file=sys.stderr)
            return 130
    except StudyError as exc:
        print(f"study: {exc}", file=sys.stderr)
        return 2
    finally:
        close_client(client)
    maps = sorted(p.name for p in store.dir.glob("map_*.png"))
    print(f"study {study.name}: {len(df)} points ({summary(df)}), {n_run} run now in "
          f"{time.perf_counter() - t0:.1f} s; {store.dir}/results.parquet, results.csv"
          + (f", {', '.join(maps)}" if maps else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
