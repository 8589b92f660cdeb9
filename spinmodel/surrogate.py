"""Surrogate stores opened, checked and served as interpolators (kept for existing imports).

The implementation lives in `spinmodel.surrogates`: `open_store` opens a file of any kind,
`Surrogate` interpolates a grid store (``Surrogate(ds)`` gives the store kind's class).
"""

from __future__ import annotations

from .surrogates import OUTSIDE, Surrogate, open_store

__all__ = ["OUTSIDE", "Surrogate", "open_store"]
