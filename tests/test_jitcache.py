"""numba's cache folder is keyed on the package source (spinmodel._jitcache)."""

import numba

from spinmodel import _jitcache


def test_cache_folder_is_per_source_version(monkeypatch, tmp_path):
    before = numba.config.CACHE_DIR
    try:
        monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
        folder = _jitcache.configure()
        assert folder == tmp_path / f"spinmodel-{_jitcache.source_hash()}"
        assert numba.config.CACHE_DIR == str(folder)
    finally:
        numba.config.CACHE_DIR = before


def test_an_unwritable_folder_falls_back_to_the_temporary_folder(monkeypatch, tmp_path):
    before = numba.config.CACHE_DIR
    real = _jitcache._writable
    blocked = tmp_path / "blocked"
    try:
        monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocked))
        monkeypatch.setattr(_jitcache.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
        monkeypatch.setattr(
            _jitcache, "_writable", lambda f: not str(f).startswith(str(blocked)) and real(f)
        )
        folder = _jitcache.configure()
        assert folder == tmp_path / "tmp" / "numba" / f"spinmodel-{_jitcache.source_hash()}"
        assert numba.config.CACHE_DIR == str(folder)
        # nothing writable: numba's own default stays
        monkeypatch.setattr(_jitcache, "_writable", lambda f: False)
        numba.config.CACHE_DIR = "unchanged"
        assert _jitcache.configure() is None and numba.config.CACHE_DIR == "unchanged"
    finally:
        numba.config.CACHE_DIR = before


def test_the_package_uses_it():
    assert f"spinmodel-{_jitcache.source_hash()}" in numba.config.CACHE_DIR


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
