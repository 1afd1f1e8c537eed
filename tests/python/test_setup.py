"""scripts/prereqs, the detection behind scripts/setup, against fake library directories.

The rule under test is clang-sys' (what fmi-sys' bindgen loads): libclang.so, libclang-*.so,
libclang.so.*, libclang-*.so.* that are 64-bit ELF files, never libclang-cpp (the C++ library
a fresh Debian image ships on its own). libtbb (for ecospy) is what the dynamic loader finds.
"""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PREREQS = ROOT / "scripts" / "prereqs"
ELF64 = b"\x7fELF\x02\x01\x01" + bytes(57)
ELF32 = b"\x7fELF\x01\x01\x01" + bytes(45)


def run(root, *args, **extra_env):
    env = {k: v for k, v in os.environ.items()
           if k not in ("LIBCLANG_PATH", "LD_LIBRARY_PATH", "LIBRARY_PATH")}
    env.update(FW_SYSROOT=str(root), FW_LLVM_CONFIG="false", **extra_env)
    return subprocess.run(["bash", str(PREREQS), *args], env=env, capture_output=True,
                          text=True, timeout=60)


def lib(root, relative, content=ELF64):
    path = Path(root) / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content)
    return path


def test_libclang_cpp_alone_is_missing(tmp_path):
    lib(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so.14")
    lib(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-cpp.so.14")
    r = run(tmp_path, "--find-libclang")
    assert r.returncode == 1, r.stdout
    r = run(tmp_path, "libclang")
    assert r.returncode == 1
    assert "missing: libclang" in r.stderr and "apt-get install libclang-dev" in r.stderr
    assert run(tmp_path, "--apt", "libclang").stdout.split() == ["libclang-dev"]


@pytest.mark.parametrize("relative", [
    "usr/lib/x86_64-linux-gnu/libclang-14.so.1",   # Debian's libclang1-14
    "usr/lib/llvm-14/lib/libclang.so.1",
    "usr/lib/llvm-14/lib/libclang-14.so",
    "usr/local/lib/libclang.so",
    "usr/local/llvm17/lib64/libclang.so.17",
])
def test_the_c_library_is_found(tmp_path, relative):
    lib(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so.14")
    path = lib(tmp_path, relative)
    r = run(tmp_path, "--find-libclang")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(path)
    assert run(tmp_path, "libclang").returncode == 0
    assert run(tmp_path, "--apt", "libclang").stdout.strip() == ""


@pytest.mark.parametrize("content", [ELF32, b"INPUT(libclang.so.1)\n", b""])
def test_present_but_unusable_is_missing(tmp_path, content):
    """A 32-bit library, a linker script or an empty file is what bindgen cannot load."""
    lib(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-14.so.1", content)
    assert run(tmp_path, "--find-libclang").returncode == 1


def test_too_deep_or_misnamed_is_not_searched(tmp_path):
    lib(tmp_path, "usr/lib/a/b/c/libclang.so")         # deeper than /usr/lib*/*/*
    lib(tmp_path, "usr/lib/x86_64-linux-gnu/clang.so")
    lib(tmp_path, "opt/llvm/lib/libclang.so")
    assert run(tmp_path, "--find-libclang").returncode == 1


def test_libclang_path_is_the_only_place_searched_when_set(tmp_path):
    lib(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-14.so.1")
    own = tmp_path / "own"
    own.mkdir()
    assert run(tmp_path, "--find-libclang", LIBCLANG_PATH=str(own)).returncode == 1
    path = lib(own, "libclang.so.1")
    r = run(tmp_path, "--find-libclang", LIBCLANG_PATH=str(own))
    assert r.stdout.strip() == str(path)
    r = run(tmp_path, "--find-libclang", LIBCLANG_PATH=str(path))
    assert r.stdout.strip() == str(path)
    cpp = lib(own, "libclang-cpp.so.14")
    assert run(tmp_path, "--find-libclang", LIBCLANG_PATH=str(cpp)).returncode == 1


def test_ld_library_path_is_searched(tmp_path):
    extra = tmp_path / "extra"
    path = lib(extra, "libclang-18.so.18")
    r = run(tmp_path / "empty", "--find-libclang", LD_LIBRARY_PATH=f"/nonexistent:{extra}")
    assert r.stdout.strip() == str(path)


def test_libtbb_is_what_the_dynamic_loader_finds(tmp_path):
    """ecospy's libecosc.so links libtbb.so.12 without an RPATH: present when dlopen finds it
    (the real one, which scripts/setup installs), missing otherwise, provided by libtbb12."""
    assert run(tmp_path, "libtbb").returncode == 0
    assert run(tmp_path, "--apt", "libtbb").stdout.strip() == ""
    r = run(tmp_path, "libtbb", FW_LIBTBB="libtbb-absent.so.12")
    assert r.returncode == 1
    assert "missing: libtbb.so.12" in r.stderr and "apt-get install libtbb12" in r.stderr
    assert run(tmp_path, "--apt", "libtbb", FW_LIBTBB="libtbb-absent.so.12").stdout.split() == [
        "libtbb12"]


def test_the_real_machine_is_usable():
    """What scripts/setup guarantees before scripts/test gets here."""
    r = subprocess.run(["bash", str(PREREQS)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_unknown_prerequisite_is_an_error(tmp_path):
    r = run(tmp_path, "libfoo")
    assert r.returncode == 2 and "unknown prerequisite" in r.stderr


def test_a_missing_rust_target_is_installed_with_rustup(tmp_path):
    """The other platforms' Rust targets count as installed when rustc's sysroot has their
    standard library; scripts/setup installs the missing ones with `rustup target add`."""
    sysroot = tmp_path / "sysroot"
    (sysroot / "lib/rustlib/x86_64-pc-windows-gnu/lib").mkdir(parents=True)
    (sysroot / "lib/rustlib/aarch64-unknown-linux-gnu").mkdir(parents=True)  # no lib/: absent
    r = run(tmp_path, "win64-target", "aarch64-target", FW_RUST_SYSROOT=str(sysroot))
    assert r.returncode == 1
    assert "rustup target add aarch64-unknown-linux-gnu" in r.stderr
    assert "x86_64-pc-windows-gnu" not in r.stderr
    r = run(tmp_path, "--rustup", "win64-target", "aarch64-target", FW_RUST_SYSROOT=str(sysroot))
    assert r.stdout.split() == ["aarch64-unknown-linux-gnu"]
    assert run(tmp_path, "--apt", "win64-target", FW_RUST_SYSROOT=str(sysroot)).stdout == ""
