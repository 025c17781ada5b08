"""Where durer's compiled kernels live (durer.kernels._cache): found again by a later process
whatever NUMBA_CACHE_DIR says, in the folder DURER_KERNEL_CACHE names, and never for code that
is not durer's."""

import json
import os
import subprocess
import sys

import pytest

from durer.kernels import _cache
from durer.kernels._cache import KernelCacheLocator

# a process that calls one small kernel and prints how many kernels numba compiled on the way
PROBE = """
import json
from numba.core import event
compiled = []
class L(event.Listener):
    def on_start(self, ev): compiled.append(ev.data["dispatcher"].py_func.__qualname__)
    def on_end(self, ev): pass
event.register("numba:compile", L())
from durer.kernels.optics import reflect
r = reflect(1.0, -1.0, 0.0, 0.0, 1.0, 0.0)
print(json.dumps({"r": list(r), "compiled": compiled}))
"""


def probe(**env):
    done = subprocess.run(
        [sys.executable, "-c", PROBE], env=dict(os.environ, **env), capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_kernel_compiled_once_is_loaded_by_the_next_process_whatever_numba_cache_dir_says(tmp_path):
    kernels, numba_a, numba_b = tmp_path / "k", tmp_path / "na", tmp_path / "nb"
    first = probe(DURER_KERNEL_CACHE=str(kernels), NUMBA_CACHE_DIR=str(numba_a))
    assert first["r"] == [1.0, 1.0, 0.0]  # R = D - 2 (N.D) N
    assert "reflect" in first["compiled"]
    assert any(p.name.startswith("optics.reflect") and p.suffix == ".nbi" for p in (kernels / "kernels").iterdir())
    # numba's own folder holds none of durer's kernels
    assert not any("optics" in p.name for p in numba_a.rglob("*.nbi"))
    # a new process with another (empty) NUMBA_CACHE_DIR loads it: nothing compiles
    second = probe(DURER_KERNEL_CACHE=str(kernels), NUMBA_CACHE_DIR=str(numba_b))
    assert second["compiled"] == [] and second["r"] == first["r"]


def test_numba_as_the_choice_gives_numbas_own_rule(tmp_path):
    numba_dir = tmp_path / "n"
    out = probe(DURER_KERNEL_CACHE="numba", NUMBA_CACHE_DIR=str(numba_dir))
    assert "reflect" in out["compiled"]
    assert any("optics.reflect" in p.name for p in numba_dir.rglob("*.nbi"))


def plain_function(x):
    return x + 1


def test_functions_outside_durers_kernels_keep_numbas_locators(monkeypatch):
    monkeypatch.delenv("DURER_KERNEL_CACHE", raising=False)
    assert KernelCacheLocator.from_function(plain_function, __file__) is None
    from durer.kernels import optics

    inner = optics.reflect.py_func
    located = KernelCacheLocator.from_function(inner, optics.__file__)
    assert located is not None and located.get_cache_path() == KernelCacheLocator.folder()


def test_a_read_only_install_copies_its_kernels_to_the_users_folder_once(tmp_path, monkeypatch):
    shipped = tmp_path / "site" / "__pycache__"
    shipped.mkdir(parents=True)
    (shipped / "optics.reflect-20.py311.nbi").write_bytes(b"index")
    (shipped / "optics.cpython-311.pyc").write_bytes(b"bytecode")
    monkeypatch.setattr(_cache, "SHIPPED", str(shipped))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home"))
    folder = _cache._user_folder()
    assert folder.startswith(str(tmp_path / "home" / "durer"))
    assert sorted(os.listdir(folder)) == ["optics.reflect-20.py311.nbi"]  # no bytecode
    (shipped / "later.nbi").write_bytes(b"x")
    assert _cache._user_folder() == folder and "later.nbi" not in os.listdir(folder)  # once


@pytest.mark.parametrize("writable", [True, False])
def test_the_folder_is_the_packages_when_writable(tmp_path, monkeypatch, writable):
    shipped = tmp_path / "pkg" / "__pycache__"
    shipped.mkdir(parents=True)
    monkeypatch.setattr(_cache, "SHIPPED", str(shipped))
    monkeypatch.setattr(_cache, "_writable", lambda folder: writable)
    monkeypatch.setattr(KernelCacheLocator, "_chosen", None)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home"))
    monkeypatch.delenv("DURER_KERNEL_CACHE", raising=False)
    folder = KernelCacheLocator.folder()
    assert (folder == str(shipped)) == writable
    if not writable:
        assert folder.startswith(str(tmp_path / "home"))
