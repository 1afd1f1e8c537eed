"""A host that unloads and reloads the FMU's library while instances are alive (ecos through
fmi4c does this between instantiations): the earlier instance must go on exactly as if nothing
had happened, and the new one must work beside it.

The libraries are linked with ``-z nodelete``, so a loaded FMU is never unmapped: its statics
(the registry of live instances, the variable tables) survive ``dlclose``.
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile

import pytest
from fmpy import extract
from fmpy.fmi2 import FMU2Slave

from conftest import REPO_ROOT

H = 1e-3
TRACE = ("bolster_displacement", "bolster_velocity", "friction_energy")


def _slave(unzipdir, md, name):
    return FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir),
                     modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)


def _start(fmu, vr):
    fmu.instantiate(loggingOn=False)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["excitation_frequency"]], [5.0])
    fmu.exitInitializationMode()


def _steps(fmu, vr, k0, n):
    out = []
    for k in range(k0, k0 + n):
        fmu.doStep(k * H, H)
        out.append(tuple(fmu.getReal([vr[x] for x in TRACE]))
                   + tuple(fmu.getInteger([vr["stick_count"]])))
    return out


def test_an_instance_survives_unload_and_reload_of_its_library(fmu_path, model_description,
                                                               tmp_path):
    md = model_description
    vr = {v.name: v.valueReference for v in md.modelVariables}
    # A private copy: no other handle of this test session keeps the library loaded.
    unzipdir = extract(str(fmu_path), unzipdir=str(tmp_path / "fmu"))

    ref_dir = extract(str(fmu_path), unzipdir=str(tmp_path / "ref"))
    reference = _slave(ref_dir, md, "reference")
    _start(reference, vr)
    expected = _steps(reference, vr, 0, 400)
    reference.terminate()
    reference.freeInstance()

    first = _slave(unzipdir, md, "first")
    _start(first, vr)
    got = _steps(first, vr, 0, 200)
    component = first.component
    first.freeLibrary()  # dlclose: the only handle of this copy

    second = _slave(unzipdir, md, "second")  # dlopen again
    _start(second, vr)
    again = _slave(unzipdir, md, "first_again")  # the first instance, through the new handle
    again.component = component
    got += _steps(again, vr, 200, 200)
    assert got == expected, "the instance created before the reload must go on unchanged"
    assert _steps(second, vr, 0, 200) == expected[:200]
    for fmu in (again, second):
        fmu.terminate()
        fmu.freeInstance()


@pytest.mark.skipif(shutil.which("readelf") is None, reason="readelf (binutils) is missing")
def test_every_linux_library_is_linked_nodelete(tmp_path):
    fmus = sorted((REPO_ROOT / "target" / "fmu").glob("*.fmu"))
    assert len(fmus) >= 3
    for fmu in fmus:
        with zipfile.ZipFile(fmu) as z:
            names = [n for n in z.namelist() if n.startswith("binaries/linux64/")]
            assert names, f"{fmu.name} has no linux64 binary"
            for n in names:
                lib = z.extract(n, tmp_path / fmu.stem)
                dyn = subprocess.run(["readelf", "-d", lib], capture_output=True, text=True,
                                     check=True).stdout
                assert "NODELETE" in dyn, f"{fmu.name}: {n} is not linked with -z nodelete"
