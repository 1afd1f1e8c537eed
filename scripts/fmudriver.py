"""The one driver of the built FMUs (FrictionWedge, CarBody, TrackIrregularity) through fmpy's
low-level ``FMU2Slave``, shared by the scripts and the pytest suite:

* ``FMU_DIR``, ``fmu_path(ident)``: where scripts/build-fmu puts the FMUs (``target/fmu``);
* ``extract(path, unzipdir=None)``: the model description read and the FMU extracted once
  (an ``ExtractedFMU``; a temporary directory is removed at exit, or at the end of its
  ``with`` block); ``ExtractedFMU.instantiate(name)`` gives a ``Slave``;
* ``load``: the FMU2Slave of an extracted FMU (its library loaded, nothing instantiated);
* ``Slave``: one instance with name-based access: instantiate, ``init`` (setupExperiment,
  enter initialization, set parameters, exit initialization), ``vr``/``vrs``/``by_type``
  (name -> value reference), ``set``/``get``/``sample`` (typed by the model description),
  ``step``, ``run`` (fixed steps, recorded), ``reset`` (fmi2Reset: the same instance again
  as freshly instantiated, for the next run), ``close`` (also as a context manager); the raw
  FMU2Slave is ``Slave.fmu`` for anything else;
* the logger (``callbacks``, ``ROUTES``): fmpy's native logger proxy (it formats the FMU's
  printf-style messages) keeps ONE process-wide Python target, the last one registered, so
  every instance gets the same dispatcher and is told apart by its (unique) instance name.

The scripts import it directly (their directory is on sys.path); tests/python/fwtools.py puts
scripts/ on sys.path for the test suite.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from ctypes import byref
from pathlib import Path

import numpy as np
from fmpy import calloc, free, read_model_description
from fmpy import extract as _extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

__all__ = ["ROOT", "FMU_DIR", "fmu_path", "extract", "ExtractedFMU", "load", "Slave",
           "callbacks", "ROUTES", "FMICallException"]

ROOT = Path(__file__).resolve().parents[1]
#: The built FMUs (scripts/build-fmu).
FMU_DIR = ROOT / "target" / "fmu"

TYPES = ("Real", "Integer", "Boolean")


def fmu_path(ident: str = "FrictionWedge") -> Path:
    """The built FMU of model ``ident``."""
    return FMU_DIR / f"{ident}.fmu"


# -- the logger ---------------------------------------------------------------------------------

#: Instance name -> the list that collects its ``(status, category, message)`` log calls.
ROUTES: dict[str, list] = {}
#: Instance names whose messages are printed as fmpy's default logger prints them.
_PRINTED: set[str] = set()
_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def _dispatch(_env, instance, status, category, message):
    """The one Python logger of all instances: routes by instance name."""
    name = (instance or b"").decode(errors="replace")
    text = (message or b"").decode(errors="replace")
    sink = ROUTES.get(name)
    if sink is not None:
        sink.append((status, (category or b"").decode(errors="replace"), text))
    elif name in _PRINTED:
        label = _LABELS[status] if 0 <= status < len(_LABELS) else str(status)
        print(f"[{label}] {text}")


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
_KEEP_ALIVE: list = []


def callbacks() -> fmi2CallbackFunctions:
    """Fresh callback functions with fmpy's native logger proxy and the one dispatcher;
    registering again restores the proxy's target after other code (e.g.
    ``simulate_fmu(logger=)``) registered its own. Kept alive for the whole process."""
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    _KEEP_ALIVE.append(cb)
    return cb


# -- loading ------------------------------------------------------------------------------------

class ExtractedFMU:
    """A built FMU: its model description and its files extracted once (``unzipdir``)."""

    def __init__(self, path, unzipdir=None, prefix: str | None = None):
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing: run scripts/build-fmu --host-only")
        self.path = path
        self.md = read_model_description(str(path))
        self._tmp = None
        if unzipdir is None:
            unzipdir = self._tmp = tempfile.mkdtemp(prefix=prefix or f"{path.stem}-")
            atexit.register(shutil.rmtree, self._tmp, True)
        self.unzipdir = _extract(str(path), str(unzipdir))

    def instantiate(self, name: str = "fmu", **kwargs) -> "Slave":
        """A new instantiated :class:`Slave` (keyword arguments as for Slave)."""
        return Slave(self.unzipdir, self.md, name=name, **kwargs)

    def cleanup(self):
        """Removes the temporary directory (if this object made one)."""
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.cleanup()


def extract(path, unzipdir=None, prefix: str | None = None) -> ExtractedFMU:
    """Reads the model description of the FMU at ``path`` and extracts it to ``unzipdir``
    (default: a temporary directory ``prefix``..., removed at exit or by ``cleanup``)."""
    return ExtractedFMU(path, unzipdir, prefix)


def load(unzipdir, model_description, name: str, guid: str | None = None) -> FMU2Slave:
    """The FMU2Slave of an extracted FMU: its library loaded, no instance yet."""
    md = model_description
    return FMU2Slave(guid=guid or md.guid, unzipDirectory=str(unzipdir),
                     modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)


# -- one instance -------------------------------------------------------------------------------

class Slave:
    """One FMU instance with name-based access and a clock ``t`` (the communication point).

    The instance name is ``name#<n>``, unique in the process, to route the log messages:
    with ``log="capture"`` (the default) ``messages`` collects ``(status, category, text)``
    of every log call of the FMU for this instance; with ``log="print"`` they are printed as
    fmpy's default logger prints them. ``component`` adopts an existing instance of the
    library instead of instantiating a new one (a host that reloaded the library).
    """

    _count = 0

    def __init__(self, unzipdir, model_description=None, name: str = "fmu",
                 logging_on: bool = False, guid: str | None = None, log: str = "capture",
                 component=None):
        if log not in ("capture", "print"):
            raise ValueError(f"log must be 'capture' or 'print', not {log!r}")
        unzipdir = str(unzipdir)
        self.md = model_description or read_model_description(unzipdir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        Slave._count += 1
        self.name = f"{name}#{Slave._count}"
        if log == "capture":
            ROUTES[self.name] = self.messages
        else:
            _PRINTED.add(self.name)
        self.fmu = load(unzipdir, self.md, self.name, guid)
        self._freed = False
        self.t = 0.0
        if component is not None:
            self.fmu.component = component
            return
        cb = callbacks()
        self._callbacks = cb
        try:
            self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
        except Exception:
            # The route stays: the messages of a failed instantiation can be read there.
            self._freed = True
            self.fmu.freeLibrary()
            raise

    # -- variables ---------------------------------------------------------------------
    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def vrs(self, names) -> list[int]:
        return [self.vars[n].valueReference for n in names]

    def by_type(self, names) -> dict[str, list[str]]:
        """``names`` split by type, in their order: {"Real": [...], "Integer": [...], ...}."""
        out = {ty: [] for ty in TYPES}
        for n in names:
            out[self.vars[n].type].append(n)
        return out

    def set(self, **values):
        """Sets variables by name (type from the model description), one call each."""
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:  # pragma: no cover - the FMUs have no strings
                raise TypeError(v.type)

    def get(self, name: str):
        return self.sample([name])[name]

    def sample(self, names) -> dict:
        """Values of ``names`` (in their order), one fmi2Get call per type."""
        got = {}
        getters = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                   "Boolean": self.fmu.getBoolean}
        for ty, ns in self.by_type(names).items():
            if ns:
                for n, x in zip(ns, getters[ty](self.vrs(ns))):
                    got[n] = bool(x) if ty == "Boolean" else x
        return {n: got[n] for n in names}

    # -- life cycle --------------------------------------------------------------------
    def init(self, start_time: float = 0.0, stop_time: float | None = None,
             **parameters) -> "Slave":
        """setupExperiment, enter initialization, set ``parameters``, exit initialization."""
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        self.set(**parameters)
        self.fmu.exitInitializationMode()
        self.t = start_time
        return self

    def step(self, h: float, t_next: float | None = None):
        """One doStep of size ``h`` from the current communication point; the clock goes to
        ``t_next`` if given (a grid point, no drift), else to t + h."""
        self.fmu.doStep(self.t, h)
        self.t = self.t + h if t_next is None else t_next

    def run(self, t_end: float, h: float, record=(), every: int = 1, before_step=None):
        """Fixed steps of ``h`` up to ``t_end`` at communication points t0 + k h (no drift).

        ``before_step(slave, t)`` is called before each step (to set inputs). Returns a
        dict of numpy arrays: ``time`` and every name in ``record``, sampled at the start
        and after every ``every``-th step.
        """
        t0 = self.t
        n = int(round((t_end - t0) / h))
        rows = [self.sample(record)]
        times = [t0]
        for k in range(n):
            tc = t0 + k * h
            if before_step is not None:
                before_step(self, tc)
            self.fmu.doStep(tc, h)
            self.t = t0 + (k + 1) * h
            if (k + 1) % every == 0:
                rows.append(self.sample(record))
                times.append(self.t)
        out = {"time": np.array(times)}
        for name in record:
            out[name] = np.array([r[name] for r in rows])
        return out

    def errors(self):
        return [m for s, c, m in self.messages if s == 3]

    def warnings(self):
        return [m for s, c, m in self.messages if s == 1]

    def reset(self) -> bool:
        """fmi2Reset: back to the instantiated state with the start values, the log
        messages and the clock cleared, to run the next case in the same instance. Returns
        False (the instance unchanged) when the FMU refuses it (e.g. after fmi2Fatal); the
        caller should then close the instance and instantiate a new one."""
        if self._freed:
            return False
        try:
            self.fmu.reset()
        except Exception:
            return False
        self.messages.clear()
        self.t = 0.0
        return True

    def close(self):
        """fmi2Terminate (its failure ignored) and fmi2FreeInstance, once."""
        if self._freed:
            return
        self._freed = True
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        ROUTES.pop(self.name, None)
        _PRINTED.discard(self.name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
