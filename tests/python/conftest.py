"""Fixtures of the fmpy test suite of the FrictionWedge FMU.

The FMU is ``<repo>/target/fmu/FrictionWedge.fmu`` (``fmudriver.fmu_path``, the shared driver
in scripts/fmudriver.py); build it first with ``scripts/build-fmu --host-only``. Importing
fwtools puts scripts/ on sys.path, so the test modules can import the scripts' modules.
"""

from __future__ import annotations

import faulthandler
import os
import sys
import threading
from pathlib import Path

import pytest

from fwtools import Slave  # first: puts scripts/ on sys.path

import fmudriver

REPO_ROOT = fmudriver.ROOT
FMU_PATH = fmudriver.fmu_path("FrictionWedge")

#: A call into the FMU that never returns cannot be interrupted from Python: after this many
#: seconds in one test a watchdog prints the test id and every thread's traceback to the real
#: stderr and ends the run (exit status 3) instead of hanging.
TEST_TIMEOUT_S = 300


def _abort(item):
    capman = item.config.pluginmanager.getplugin("capturemanager")
    if capman is not None:
        capman.suspend_global_capture(in_=False)  # stderr back to the terminal
    sys.stderr.write(f"\n*** {item.nodeid} still runs after {TEST_TIMEOUT_S} s (a call into "
                     "the FMU does not return?): aborting the test run\n")
    faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
    sys.stderr.flush()
    os._exit(3)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Arms the watchdog over setup (module fixtures included), call and teardown."""
    timer = threading.Timer(TEST_TIMEOUT_S, _abort, args=(item,))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    if not FMU_PATH.is_file():
        pytest.fail(
            f"the FMU {FMU_PATH} is missing: build it with "
            f"`cd {REPO_ROOT} && scripts/build-fmu --host-only`",
            pytrace=False,
        )
    return FMU_PATH


@pytest.fixture(scope="session")
def extracted_fmu(fmu_path, tmp_path_factory) -> fmudriver.ExtractedFMU:
    """The FMU extracted once per session (every instance loads its binary from here)."""
    return fmudriver.extract(fmu_path, tmp_path_factory.mktemp("FrictionWedge"))


@pytest.fixture(scope="session")
def model_description(extracted_fmu):
    return extracted_fmu.md


@pytest.fixture(scope="session")
def unzipdir(extracted_fmu) -> Path:
    return Path(extracted_fmu.unzipdir)


@pytest.fixture
def new_slave(unzipdir, model_description):
    """Factory of instantiated :class:`fwtools.Slave` objects, freed after the test."""
    created: list[Slave] = []

    def make(**kwargs) -> Slave:
        s = Slave(unzipdir, model_description, **kwargs)
        created.append(s)
        return s

    yield make
    for s in reversed(created):
        s.close()


@pytest.fixture
def simulate(new_slave):
    """``simulate(t_end, h, record, **parameters)``: a fresh instance initialized with
    ``parameters`` and stepped with fixed steps; returns the recorded arrays."""

    def run(t_end, h, record, every=1, start_time=0.0, **parameters):
        s = new_slave().init(start_time=start_time, **parameters)
        return s.run(t_end, h, record=record, every=every)

    return run
