"""numba's cache folder for spinmodel's kernels is keyed on the package source, and other
packages' kernels keep numba's own folder (spinmodel._jitcache)."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba

from spinmodel import _jitcache
from spinmodel.engine import api


def test_cache_folder_is_per_source_version(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert _jitcache.cache_folder() == tmp_path / f"spinmodel-{_jitcache.source_hash()}"


def test_an_unwritable_folder_falls_back_to_the_temporary_folder(monkeypatch, tmp_path):
    real = _jitcache._writable
    blocked = tmp_path / "blocked"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocked))
    monkeypatch.setattr(_jitcache.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    monkeypatch.setattr(
        _jitcache, "_writable", lambda f: not str(f).startswith(str(blocked)) and real(f)
    )
    folder = _jitcache.cache_folder()
    assert folder == tmp_path / "tmp" / "numba" / f"spinmodel-{_jitcache.source_hash()}"
    # nothing writable: no folder, and the locator declines (numba's own locators serve)
    monkeypatch.setattr(_jitcache, "_writable", lambda f: False)
    assert _jitcache.cache_folder() is None


def test_the_package_kernels_use_it_and_the_global_setting_is_untouched():
    path = Path(api._map_nodes_kernel._cache._cache_path)
    folder = _jitcache.SpinmodelCacheLocator.folder  # keyed when the package was imported
    assert path.parent == folder and folder.name.startswith("spinmodel-")
    assert "spinmodel-" not in str(numba.config.CACHE_DIR)


def test_the_locator_declines_files_outside_the_package(tmp_path):
    loc = _jitcache.SpinmodelCacheLocator
    assert loc.from_function(test_the_locator_declines_files_outside_the_package, __file__) is None
    inside = api._map_nodes_kernel.py_func
    assert loc.from_function(inside, api.__file__) is not None


def test_another_packages_kernel_keeps_numbas_folder(tmp_path):
    """A cached kernel of another module, imported after spinmodel, is cached where numba
    would put it without spinmodel (here: numba's in-tree __pycache__)."""
    mod = tmp_path / "otherpkg_kernel.py"
    mod.write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + 1\n")
    code = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {str(tmp_path)!r})
        import numba, spinmodel, otherpkg_kernel
        assert otherpkg_kernel.f(1) == 2
        print(otherpkg_kernel.f._cache._cache_path)
        print(numba.config.CACHE_DIR)
        """
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    ).stdout.split("\n")
    assert out[0] == str(tmp_path / "__pycache__")
    assert "spinmodel-" not in out[1]


def test_hash_follows_every_kernel_module_in_subpackages_too(monkeypatch, tmp_path):
    (tmp_path / "sub").mkdir()
    files = {
        "a.py": "import numba\n",
        "sub/k.py": "from numba import njit\n",
        "plain.py": "x = 1\n",
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    monkeypatch.setattr(_jitcache, "__file__", str(tmp_path / "a.py"))
    h1 = _jitcache.source_hash()
    (tmp_path / "sub/k.py").write_text("from numba import njit  # changed\n")
    h2 = _jitcache.source_hash()
    assert h2 != h1
    # a module that cannot define a kernel does not force a recompile
    (tmp_path / "plain.py").write_text("x = 2\n")
    assert _jitcache.source_hash() == h2
