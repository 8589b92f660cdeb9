"""Progress bars on standard error (tqdm), quiet when not on a terminal."""

from __future__ import annotations

import click
from tqdm.auto import tqdm

from .common import RUN_STATE


def progress_bar(total: int, unit: str, desc: str, initial: int = 0):
    """A tqdm bar; disabled automatically when stderr is not a terminal."""
    return tqdm(
        total=total,
        unit=unit,
        desc=desc,
        initial=initial,
        disable=None,
        dynamic_ncols=True,
        smoothing=0.1,
    )


class ResumableProgress:
    """A progress bar that starts when a resumable run knows how much is already done.

    Pass ``on_start`` and ``update`` to the library's run functions; use as a context
    manager so that the bar is closed even when the run is interrupted. It also counts what
    is done, for the line printed on an interruption.
    """

    def __init__(self, unit: str, desc: str) -> None:
        self.unit, self.desc, self.bar = unit, desc, None
        self.total, self.done = 0, 0
        RUN_STATE["progress"] = self

    def on_start(self, total: int, done: int) -> None:
        self.total, self.done = total, done
        self.bar = progress_bar(total=total, unit=self.unit, desc=self.desc, initial=done)
        if done:
            click.echo(f"resuming: {done} of {total} {self.unit}s already done", err=True)

    def update(self, k: int) -> None:
        self.done += k
        self.bar.update(k)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
