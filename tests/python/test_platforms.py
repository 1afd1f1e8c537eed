"""Every platform's binary in the packed FMUs, run and compared with linux64.

The test host tests/platforms/ (``platform_host``), built for x86_64-unknown-linux-gnu,
x86_64-pc-windows-gnu and aarch64-unknown-linux-gnu (scripts/test builds all three), loads its
platform's binary from each packed FMU (win64 under Wine, aarch64-linux under qemu) and runs
the same scenarios: the end state of the paper's cases and of the companions' runs, the event
log, and the serialized FMU state at 1 s. The reports are compared across platforms, to
rounding for Reals, exactly for the rest: a state saved by the win64 or aarch64 binary
restores in the linux64 one, and a linux64 state in each of them, serializing again to the
same bytes. The FMI 3.0 FMU's binaries (target/fmu/fmi3/FrictionWedge.fmu, reported as
``FrictionWedge-fmi3``) run the FrictionWedge cases the same way, and on linux64 give the FMI 2.0
FMU's outputs to the bit. The packed binaries themselves are checked too: the three platform
folders of every FMU, exactly the 44 fmi2 functions exported, no DLL beyond Windows' own (the
FMI 3.0 binaries' 75 exports are checked by test_fmi3.py).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import pytest

import fmudriver

ROOT = fmudriver.ROOT
TARGET = fmudriver.FMU_DIR.parent
FMUS = ("FrictionWedge", "CarBody", "TrackIrregularity")
#: The report's name of the FMI 3.0 FMU; every FMU of a report.
FMI3 = "FrictionWedge-fmi3"
REPORTED = (*FMUS, FMI3)
HOST_TRIPLE = "x86_64-unknown-linux-gnu"
#: folder: (Rust target, binary extension, runner or None, host program name)
PLATFORMS = {
    "linux64": (HOST_TRIPLE, "so", None, "platform_host"),
    "win64": ("x86_64-pc-windows-gnu", "dll", "run-win64", "platform_host.exe"),
    "aarch64-linux": ("aarch64-unknown-linux-gnu", "so", "run-aarch64", "platform_host"),
}
CROSS = ("win64", "aarch64-linux")
#: Reals agree to this relative difference (scaled by the variable's largest magnitude over
#: the runs of its FMU); the observed differences are below 1e-15 (docs/platforms.md).
REAL_TOLERANCE = 1e-11
#: Numbers in log messages (event times, displacements printed with 10 digits).
MESSAGE_TOLERANCE = 1e-9
FMI2_FUNCTIONS = sorted(set(re.findall(
    r"fn (fmi2\w+)\(", (ROOT / "crates/fmi2-link/src/lib.rs").read_text())))
#: What a Windows 10 or later machine has (system DLLs and API sets), nothing of MinGW.
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "advapi32.dll",
                       "bcryptprimitives.dll", "userenv.dll", "ws2_32.dll", "ucrtbase.dll"}
LINUX_LIBRARIES = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "libdl.so.2",
                   "libpthread.so.0", "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}


def host_program(platform: str) -> Path:
    triple, _, _, name = PLATFORMS[platform]
    path = TARGET / triple / "debug" / name
    if not path.is_file():
        pytest.fail(f"{path} is missing: build the test hosts with `cargo build -p platform_host "
                    f"--target {' --target '.join(t for t, *_ in PLATFORMS.values())}` "
                    "(scripts/test does)", pytrace=False)
    return path


def run_host(platform: str, out: Path, restore: tuple[Path, ...] = ()) -> dict:
    _, _, runner, _ = PLATFORMS[platform]
    cmd = [str(host_program(platform)), str(fmudriver.FMU_DIR), str(out)]
    if runner:
        cmd.insert(0, str(ROOT / "tests" / "platforms" / runner))
    for d in restore:
        cmd += ["--restore", str(d)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240,
                       env={**os.environ, "CARGO_TARGET_DIR": str(TARGET)})
    assert r.returncode == 0, f"{' '.join(cmd)}:\n{r.stdout}\n{r.stderr}"
    return parse(out / "report.txt")


def real(hex_bits: str) -> float:
    return struct.unpack("<d", bytes.fromhex(hex_bits)[::-1])[0]


def parse(path: Path) -> dict:
    """report.txt as {kind: {key: value}}: outputs keyed by (case[, from], variable)."""
    rep = {"fmu": {}, "end": {}, "trace": {}, "saved": {}, "restored": {}, "restored_end": {},
           "reserialized": {}, "message": {}}
    for line in path.read_text().splitlines():
        kind, *f = line.split("\t")
        if kind == "platform":
            rep["platform"] = f[0]
        elif kind == "fmu":
            rep["fmu"][(f[0], f[1])] = f[2]
        elif kind in ("end", "trace", "saved"):
            rep[kind][(f[0], f[1])] = (f[2], f[3])
        elif kind in ("restored", "restored_end"):
            rep[kind][(f[0], f[1], f[2])] = (f[3], f[4])
        elif kind == "reserialized":
            rep[kind][(f[0], f[1])] = f[2] == "true"
        elif kind == "message":
            rep[kind].setdefault(f[0], []).append((f[1], f[2], f[3]))
    return rep


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """linux64 first; each cross binary restores linux64's states; linux64 restores theirs."""
    base = tmp_path_factory.mktemp("platforms")
    reps = {"linux64": run_host("linux64", base / "linux64")}
    for p in CROSS:
        reps[p] = run_host(p, base / p, (base / "linux64",))
    reps["linux64-restore"] = run_host("linux64", base / "linux64-restore",
                                       tuple(base / p for p in CROSS))
    return reps


def value(typed: tuple[str, str]) -> float:
    ty, v = typed
    return real(v) if ty == "Real" else float(v)


def scales(rep: dict) -> dict:
    """The largest magnitude of each (FMU, variable) over the runs of a report."""
    out: dict = {}
    for (case, var), typed in rep["trace"].items():
        key = (case.split("/")[0], var)
        out[key] = max(out.get(key, 0.0), abs(value(typed)))
    return out


def differences(a: dict, b: dict, scale: dict, what: str) -> float:
    """Asserts that two output sets agree; returns the largest scaled Real difference."""
    assert a.keys() == b.keys(), f"{what}: different outputs"
    worst = 0.0
    for key, (ty, va) in a.items():
        tb, vb = b[key]
        assert ty == tb, f"{what} {key}: types {ty} vs {tb}"
        if ty != "Real":
            assert va == vb, f"{what} {key}: {va} vs {vb}"
            continue
        x, y = real(va), real(vb)
        assert math.isfinite(x) and math.isfinite(y), f"{what} {key}: {x} vs {y}"
        s = max(scale.get((key[0].split("/")[0], key[-1]), 0.0), 1e-300)
        d = abs(x - y) / s
        assert d <= REAL_TOLERANCE, f"{what} {key}: {x!r} vs {y!r} ({d:.1e} of {s:.3e})"
        worst = max(worst, d)
    return worst


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|inf|NaN)")


def messages_agree(a: list, b: list, what: str) -> float:
    assert len(a) == len(b), f"{what}: {len(a)} vs {len(b)} messages"
    worst = 0.0
    for i, ((sa, ca, ta), (sb, cb, tb)) in enumerate(zip(a, b)):
        assert (sa, ca) == (sb, cb), f"{what} message {i}: {sa} {ca} vs {sb} {cb}"
        assert NUMBER.sub("#", ta) == NUMBER.sub("#", tb), f"{what} message {i}: {ta!r} vs {tb!r}"
        for x, y in zip(NUMBER.findall(ta), NUMBER.findall(tb)):
            x, y = float(x), float(y)
            d = abs(x - y) / max(abs(x), abs(y), 1e-3)
            assert d <= MESSAGE_TOLERANCE, f"{what} message {i}: {ta!r} vs {tb!r}"
            worst = max(worst, d)
    return worst


def test_every_fmu_packs_the_three_platforms():
    for fmu in FMUS:
        with zipfile.ZipFile(fmudriver.fmu_path(fmu)) as z:
            binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
            assert z.namelist().count("modelDescription.xml") == 1
        assert binaries == sorted(f"binaries/{p}/{fmu}.{ext}"
                                  for p, (_, ext, *_) in PLATFORMS.items()), fmu


def unpacked(fmu: str, platform: str, tmp_path: Path) -> Path:
    ext = PLATFORMS[platform][1]
    with zipfile.ZipFile(fmudriver.fmu_path(fmu)) as z:
        return Path(z.extract(f"binaries/{platform}/{fmu}.{ext}", tmp_path))


def tool(*names: str) -> str:
    for n in names:
        if shutil.which(n):
            return n
    pytest.fail(f"none of {names} is installed (scripts/setup installs them)", pytrace=False)


@pytest.mark.parametrize("fmu", FMUS)
@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
def test_elf_exports_and_libraries(fmu, platform, tmp_path):
    lib = unpacked(fmu, platform, tmp_path)
    nm = tool("aarch64-linux-gnu-nm" if platform == "aarch64-linux" else "nm")
    out = subprocess.run([nm, "-D", "--defined-only", str(lib)], capture_output=True,
                         text=True, check=True).stdout
    assert sorted(line.split()[-1] for line in out.splitlines() if line.strip()) == FMI2_FUNCTIONS
    readelf = subprocess.run([tool("readelf"), "-h", "-d", str(lib)], capture_output=True,
                             text=True, check=True).stdout
    machine = "AArch64" if platform == "aarch64-linux" else "X86-64"
    assert re.search(rf"Machine:\s+.*{machine}", readelf), readelf
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", readelf))
    assert needed <= LINUX_LIBRARIES, needed - LINUX_LIBRARIES
    assert "NODELETE" in readelf


@pytest.mark.parametrize("fmu", FMUS)
def test_win64_exports_and_imports(fmu, tmp_path):
    """Undecorated exports, exactly the 44 (Windows x64 has one C calling convention), and
    only DLLs of Windows itself: nothing of MinGW (libgcc, winpthread) to ship beside it."""
    dll = unpacked(fmu, "win64", tmp_path)
    out = subprocess.run([tool("x86_64-w64-mingw32-objdump"), "-p", str(dll)],
                         capture_output=True, text=True, check=True).stdout
    assert "file format pei-x86-64" in out
    table = out.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    exports = sorted(re.findall(r"^\s+\[\s*\d+\]\s+(\S+)$", table, re.MULTILINE))
    assert exports == FMI2_FUNCTIONS
    imports = {d.lower() for d in re.findall(r"DLL Name: (\S+)", out)}
    foreign = {d for d in imports if d not in WINDOWS_SYSTEM_DLLS
               and not d.startswith(("api-ms-win-", "ext-ms-win-"))}
    assert not foreign, f"{fmu}.dll imports {sorted(foreign)}"


def test_identity_and_resource_location(reports):
    """One GUID for every platform's binary; fmuResourceLocation a file URI with the UTF-8
    of the unpacked directory's name percent-encoded (file:///C:/... on Windows)."""
    for fmu in FMUS:
        guids = {reports[p]["fmu"][(fmu, "guid")] for p in PLATFORMS}
        assert len(guids) == 1, guids
        for p in PLATFORMS:
            assert reports[p]["fmu"][(fmu, "types_platform")] == "default"
            assert reports[p]["fmu"][(fmu, "version")] == "2.0"
            uri = reports[p]["fmu"][(fmu, "resource_uri")]
            assert "h%C3%B4te-%CE%BC" in uri, uri
            assert re.match(r"file:///[A-Za-z]:/" if p == "win64" else "file:///[^/]", uri), uri
    md3 = zipfile.ZipFile(fmudriver.FMU_DIR / "fmi3" / "FrictionWedge.fmu").read(
        "modelDescription.xml").decode()
    token = re.search(r'instantiationToken="([^"]+)"', md3)[1]
    for p in PLATFORMS:
        assert reports[p]["fmu"][(FMI3, "instantiation_token")] == token
        assert reports[p]["fmu"][(FMI3, "version")] == "3.0"
        path = reports[p]["fmu"][(FMI3, "resource_path")]
        assert "h\u00f4te-\u03bc" in path, path
        assert re.match(r"[A-Za-z]:\\.*\\$" if p == "win64" else "/.*/$", path), path


@pytest.mark.parametrize("platform", CROSS)
def test_end_states_agree_with_linux64(reports, platform):
    ref = reports["linux64"]
    differences(reports[platform]["end"], ref["end"], scales(ref), f"{platform} end")
    differences(reports[platform]["trace"], ref["trace"], scales(ref), f"{platform} trace")
    differences(reports[platform]["saved"], ref["saved"], scales(ref), f"{platform} saved")


@pytest.mark.parametrize("platform", CROSS)
def test_event_logs_agree_with_linux64(reports, platform):
    ref, rep = reports["linux64"]["message"], reports[platform]["message"]
    cases = [c for c in ref if " from " not in c]
    assert sorted(cases) == sorted(c for c in rep if " from " not in c)
    events = sum(1 for c in cases for m in ref[c] if m[1] == "logEvents")
    assert events > 300, f"only {events} events logged"
    for case in cases:
        messages_agree(rep[case], ref[case], f"{platform} {case}")
    for r in reports.values():
        bad = [m for msgs in r["message"].values() for m in msgs if "<format" in m[2]]
        assert not bad, f"{r['platform']}: a message without the \"%s\" format: {bad[0]}"


@pytest.mark.parametrize("saver,restorer", [("linux64", "win64"), ("linux64", "aarch64-linux"),
                                            ("win64", "linux64"), ("aarch64-linux", "linux64")])
def test_state_restores_across_platforms(reports, saver, restorer):
    rep = reports["linux64-restore" if restorer == "linux64" else restorer]
    save = reports[saver]
    scale = scales(reports["linux64"])
    keys = [k for k in rep["reserialized"] if k[1] == saver]
    assert len(keys) == len(REPORTED)
    for case, _ in keys:
        assert rep["reserialized"][(case, saver)], f"{restorer} re-serializes {saver}'s " \
            f"{case} state to other bytes"
        restored = {(case, v): x for (c, f, v), x in rep["restored"].items()
                    if (c, f) == (case, saver)}
        saved = {k: x for k, x in save["saved"].items() if k[0] == case}
        differences(restored, saved, scale, f"{saver} -> {restorer} at 1 s")
        end = {(case, v): x for (c, f, v), x in rep["restored_end"].items()
               if (c, f) == (case, saver)}
        differences(end, {k: x for k, x in save["end"].items() if k[0] == case}, scale,
                    f"{saver} -> {restorer} at 2 s vs {saver}'s own run")
        own = reports["linux64" if restorer == "linux64" else restorer]["end"]
        differences(end, {k: x for k, x in own.items() if k[0] == case}, scale,
                    f"{saver} -> {restorer} at 2 s vs {restorer}'s own run")


def test_fmi3_is_bit_identical_to_fmi2_on_linux64(reports):
    """The FMI 3.0 Co-Simulation FMU is the FMI 2.0 one to the bit by design: every output of
    every case at every traced step, at the save and at the end, and the event log."""
    rep = reports["linux64"]
    for kind in ("end", "trace", "saved"):
        fmi2 = {k: v for k, v in rep[kind].items() if k[0].startswith("FrictionWedge/")}
        fmi3 = {(c.replace(FMI3, "FrictionWedge", 1), var): v for (c, var), v in rep[kind].items()
                if c.startswith(f"{FMI3}/")}
        assert fmi2 and fmi3 == fmi2, kind
    for case, msgs in rep["message"].items():
        if case.startswith(f"{FMI3}/") and " from " not in case:
            assert msgs == rep["message"][case.replace(FMI3, "FrictionWedge", 1)], case
