"""Checkpoint folders: finished pieces of a long run, saved as they finish.

A run that writes OUTPUT keeps its finished pieces in ``OUTPUT.parts/``: ``spec.json``
(what is being computed; a rerun with another spec is refused), ``meta.json``
(provenance fixed at the first start, so a resumed run writes the same attributes) and
one ``part_KEY.npz`` per finished piece, each written atomically.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .errors import StoreError
from .provenance import provenance


class PartStore:
    """The checkpoint folder of one output file.

    Parameters
    ----------
    output : path
        The final output; the folder is ``OUTPUT.parts`` beside it.
    spec : dict
        JSON-serialisable description of the run; must match to resume.
    """

    def __init__(self, output, spec: dict) -> None:
        self.output = Path(output)
        self.folder = self.output.with_name(self.output.name + ".parts")
        self.spec = spec

    @property
    def spec_file(self) -> Path:
        return self.folder / "spec.json"

    def existing_spec(self) -> dict | None:
        """The spec of a partial run in the folder, if any."""
        if not self.spec_file.exists():
            return None
        try:
            return json.loads(self.spec_file.read_text())
        except ValueError:
            raise StoreError(f"{str(self.spec_file)!r} is corrupted; remove "
                             f"{str(self.folder)!r} to start afresh") from None

    def resume(self, what: str = "run") -> None:
        """Open the folder for this spec, refusing a partial ``what`` with other settings."""
        old = self.existing_spec()
        if old is not None and old != json.loads(json.dumps(self.spec, sort_keys=True)):
            raise StoreError(f"{str(self.folder)!r} holds a partial {what} with other settings; "
                             "rerun that command to finish it, or remove the folder")
        self.open()

    def open(self) -> None:
        """Create the folder and its spec/meta files on a first start."""
        self.folder.mkdir(exist_ok=True)
        if not self.spec_file.exists():
            self._write_text(self.spec_file, json.dumps(self.spec, sort_keys=True))
        meta = self.folder / "meta.json"
        if not meta.exists():
            self._write_text(meta, json.dumps(provenance()))

    def meta(self) -> dict:
        return json.loads((self.folder / "meta.json").read_text())

    def _path(self, key: int) -> Path:
        return self.folder / f"part_{int(key):06d}.npz"

    def done(self, keys) -> set[int]:
        return {k for k in keys if self._path(k).exists()}

    def save(self, key: int, arrays: dict[str, np.ndarray]) -> None:
        """Save one finished piece atomically."""
        fd, tmp = tempfile.mkstemp(prefix=".part.", suffix=".npz.tmp", dir=self.folder)
        os.close(fd)
        try:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
            os.replace(tmp, self._path(key))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def load(self, key: int) -> dict[str, np.ndarray]:
        try:
            with np.load(self._path(key)) as z:
                return {k: z[k] for k in z.files}
        except (OSError, ValueError) as exc:
            raise StoreError(f"checkpoint {str(self._path(key))!r} is unreadable ({exc}); "
                             "delete it to recompute that piece") from None

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    @staticmethod
    def _write_text(path: Path, text: str) -> None:
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
