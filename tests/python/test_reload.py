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

import fmudriver
from conftest import REPO_ROOT

H = 1e-3
TRACE = ("bolster_displacement", "bolster_velocity", "friction_energy")


def _start(unzipdir, md, name):
    return fmudriver.Slave(unzipdir, md, name=name).init(excitation_frequency=5.0)


def _steps(s, k0, n):
    out = []
    for k in range(k0, k0 + n):
        s.fmu.doStep(k * H, H)
        out.append(tuple(s.fmu.getReal(s.vrs(TRACE)))
                   + tuple(s.fmu.getInteger([s.vr("stick_count")])))
    return out


def test_an_instance_survives_unload_and_reload_of_its_library(fmu_path, model_description,
                                                               tmp_path):
    md = model_description
    # A private copy: no other handle of this test session keeps the library loaded.
    unzipdir = fmudriver.extract(fmu_path, tmp_path / "fmu").unzipdir

    ref_dir = fmudriver.extract(fmu_path, tmp_path / "ref").unzipdir
    reference = _start(ref_dir, md, "reference")
    expected = _steps(reference, 0, 400)
    reference.fmu.terminate()
    reference.fmu.freeInstance()

    first = _start(unzipdir, md, "first")
    got = _steps(first, 0, 200)
    component = first.fmu.component
    first.fmu.freeLibrary()  # dlclose: the only handle of this copy

    second = _start(unzipdir, md, "second")  # dlopen again
    # The first instance, through the new handle.
    again = fmudriver.Slave(unzipdir, md, name="first_again", component=component)
    got += _steps(again, 200, 200)
    assert got == expected, "the instance created before the reload must go on unchanged"
    assert _steps(second, 0, 200) == expected[:200]
    for s in (again, second):
        s.fmu.terminate()
        s.fmu.freeInstance()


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
