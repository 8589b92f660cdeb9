"""The wheel holds the whole package: every module and data file of the source tree.

The wheel is built from this checkout (or taken from SPINMODEL_WHEEL, the one CI built and
installed) and its file list compared with the tree: spinmodel/, with cli/ and data/
installed as spinmodel.cli and spinmodel.data. An explicit package list that forgets a
subpackage (as pyproject.toml once did, leaving out six of them) fails here, although an
editable install would still find the modules.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: Source folder -> its place in the installed package.
FOLDERS = {"spinmodel": "spinmodel", "cli": "spinmodel/cli", "data": "spinmodel/data"}
#: Package data shipped beside the modules (pyproject.toml's package-data).
DATA_SUFFIXES = (".csv", ".nc", ".md", ".sh")


def tree_files() -> set[str]:
    """The files the wheel must hold, as paths inside it."""
    out = set()
    for folder, target in FOLDERS.items():
        base = ROOT / folder
        for path in base.rglob("*"):
            if "__pycache__" in path.parts or not path.is_file():
                continue
            rel = path.relative_to(base).as_posix()
            if path.suffix == ".py" or (path.parent == base and folder == "data"):
                if path.suffix == ".py" or path.suffix in DATA_SUFFIXES:
                    out.add(f"{target}/{rel}")
    return out


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    given = os.environ.get("SPINMODEL_WHEEL")
    if given:
        return Path(given)
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
    )
    (found,) = out.glob("spinmodel-*.whl")
    return found


@pytest.mark.slow
def test_wheel_holds_every_module_and_data_file(wheel):
    with zipfile.ZipFile(wheel) as zf:
        held = {n for n in zf.namelist() if n.startswith("spinmodel/")}
    missing = sorted(tree_files() - held)
    assert not missing, f"{len(missing)} files of the tree are not in {wheel.name}: {missing[:8]}"
    # and the packages the import system needs are all there
    for pkg in ("spinmodel/engine", "spinmodel/breakup", "spinmodel/cli", "spinmodel/data"):
        assert f"{pkg}/__init__.py" in held


def test_tree_listing_sees_the_subpackages():
    """The comparison above is only as good as this listing of the tree."""
    files = tree_files()
    for name in ("engine/lanes.py", "breakup/atlas.py", "portrait/greene.py", "spin3d/fast.py"):
        assert f"spinmodel/{name}" in files
    assert "spinmodel/cli/walk_cmd.py" in files and "spinmodel/data/bodies.csv" in files


def test_the_registries_order_does_not_depend_on_how_spinmodel_is_installed(monkeypatch):
    """A wheel's entry_points.txt lists a group alphabetically, pyproject.toml as written
    (an editable install): both give the order of --help and of every listing (the CI run
    of the wheel once saw ``random-theta, symplectic, theta-star``)."""
    from spinmodel import registry

    wheel_style = {
        "symplectic": "spinmodel.symplectic.store:SymplecticSurrogate",
        "random-theta": "spinmodel.surrogates.random_theta:RandomThetaSurrogate",
        "theta-star": "spinmodel.surrogates.theta_star:ThetaStarSurrogate",
    }
    for own in (wheel_style, dict(reversed(list(wheel_style.items())))):
        monkeypatch.setattr(registry, "_own_entry_points", lambda group, own=own: dict(own))
        kinds = registry.KindRegistry(order=("random-theta", "theta-star", "symplectic"))
        assert list(kinds) == ["random-theta", "theta-star", "symplectic"]
    assert list(registry.SURROGATE_KINDS)[:3] == ["random-theta", "theta-star", "symplectic"]
    assert list(registry.EXACT_BACKENDS)[:3] == ["engine", "cvodes", "idas"]
