"""Progress bars on standard error (tqdm), quiet when not on a terminal."""

from __future__ import annotations

from tqdm.auto import tqdm


def progress_bar(total: int, unit: str, desc: str, initial: int = 0):
    """A tqdm bar; disabled automatically when stderr is not a terminal."""
    return tqdm(total=total, unit=unit, desc=desc, initial=initial, disable=None,
                dynamic_ncols=True, smoothing=0.1)
