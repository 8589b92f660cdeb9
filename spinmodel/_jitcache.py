"""Where numba keeps the compiled kernels: one folder per version of the package's source.

numba invalidates a cached function only when its own file changes. A kernel that inlines
a function from another module (the walk kernels inline the surrogate steps) would keep
the old callee after that module changed, and it could index a new array layout with the
old code. Keying the cache folder on a hash of every module of the package makes any
change to a kernel module (any file of the package or its subpackages that mentions numba)
recompile everything once. The folder is NUMBA_CACHE_DIR (if set) or the user cache
directory, plus ``spinmodel-<hash>``. It must be configured before the kernel modules are
imported, because numba reads the folder when a function is decorated.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path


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


def configure() -> Path | None:
    """Point numba's cache at this source version's folder; returns the folder.

    The first writable of NUMBA_CACHE_DIR (or ~/.cache/numba) and the system temporary
    folder is used; if neither is writable numba's own default is left in place (None).
    """
    import numba

    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "numba"
    )
    name = f"spinmodel-{source_hash()}"
    for folder in (Path(base) / name, Path(tempfile.gettempdir()) / "numba" / name):
        if _writable(folder):
            numba.config.CACHE_DIR = str(folder)
            return folder
    return None
