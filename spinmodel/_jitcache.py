"""Where numba keeps spinmodel's compiled kernels: one folder per version of the source.

numba invalidates a cached function only when its own file changes. A kernel that inlines
a function from another module (the walk kernels inline the surrogate steps) would keep
the old callee after that module changed, and it could index a new array layout with the
old code. Keying the cache folder on a hash of every kernel module of the package (any
file of the package or its subpackages that mentions numba) makes any change to one of
them recompile everything once.

Only spinmodel's own kernels are affected: `configure` registers a cache locator
(`SpinmodelCacheLocator`) in front of numba's own ones that answers for functions defined
in files of this package and declines every other file, so other packages' cached kernels
keep numba's folder (``numba.config.CACHE_DIR`` is not changed). The folder is
NUMBA_CACHE_DIR (if set) or the user cache directory (``$XDG_CACHE_HOME/numba``, default
``~/.cache/numba``), plus ``spinmodel-<hash>``; if that is not writable, the system
temporary folder's ``numba/spinmodel-<hash>``. It must be configured before the kernel
modules are imported, because numba chooses the locator when a function is decorated.
A user override of numba's locators (NUMBA_CACHE_LOCATOR_CLASSES) takes precedence.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from numba.core import caching

#: The package folder; kernels defined in files below it use the keyed folder.
PACKAGE_ROOT = Path(__file__).resolve().parent


def source_hash() -> str:
    """sha256 (first 16 hex digits) over the package's kernel modules, in path order.

    Every .py file of the package and its subpackages that mentions numba counts; a module
    that does not cannot define a kernel, so its edits need not recompile anything.
    """
    root = Path(__file__).parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if b"numba" in text:
            h.update(str(path.relative_to(root)).encode())
            h.update(text)
    return h.hexdigest()[:16]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
        return True
    except OSError:
        return False


def cache_folder() -> Path | None:
    """The first writable of the keyed folders (see the module docstring), or None."""
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "numba"
    )
    name = f"spinmodel-{source_hash()}"
    for folder in (Path(base) / name, Path(tempfile.gettempdir()) / "numba" / name):
        if _writable(folder):
            return folder
    return None


def _in_package(py_file: str, root: Path) -> bool:
    try:
        Path(py_file).resolve().relative_to(root)
    except (OSError, ValueError):
        return False
    return True


class SpinmodelCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for the kernels of this package only.

    `from_function` returns None (numba then asks its next locator) for any file outside
    `PACKAGE_ROOT` or when no keyed folder is writable (`folder` None).
    """

    #: Set by `configure`: the keyed folder, or None.
    folder: Path | None = None
    #: Set by `configure`: files below this folder are served.
    root: Path = PACKAGE_ROOT

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        sub = self.get_suitable_cache_subpath(py_file)
        self._cache_path = os.path.join(str(type(self).folder), sub)

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if cls.folder is None or not _in_package(py_file, cls.root):
            return None
        return super().from_function(py_func, py_file)


def configure() -> Path | None:
    """Register `SpinmodelCacheLocator` (once) for this source version; returns its folder.

    Returns None when no keyed folder is writable: then spinmodel's kernels fall back to
    numba's own locators, like any other package's.
    """
    folder = cache_folder()
    SpinmodelCacheLocator.folder = folder
    classes = caching.CacheImpl._locator_classes
    if SpinmodelCacheLocator not in classes:
        classes.insert(0, SpinmodelCacheLocator)
    return folder
