"""The exact map's backend names (review s12, item 2): `AphelionMap` and `check_backend`
use the registry's name (`spinmodel.registry.EXACT_BACKENDS`: ``"engine"``, as on the
CLI), take ``"fast"`` as the engine's deprecated alias, and keep the provenance word
(``fast tol=...``) so that files written before compare and resume."""

from __future__ import annotations

import numpy as np
import pytest

from spinmodel.aphelion import AphelionMap, check_backend
from spinmodel.errors import ParameterError
from spinmodel.model import SpinModel
from spinmodel.registry import EXACT_BACKENDS

RUN_ATTRS = ("created", "history", "command")


def test_check_backend_returns_the_registrys_names():
    assert check_backend("fast") == "engine"  # was "fast" (the special case)
    for name in EXACT_BACKENDS:
        assert check_backend(name) == name


@pytest.mark.parametrize("bad", ["rk4", "Engine", "", 3, None])
def test_an_unknown_backend_is_refused_naming_the_value_and_the_accepted_ones(bad):
    with pytest.raises(ParameterError) as err:
        check_backend(bad)
    msg = str(err.value)
    assert msg.startswith(f"integrator={bad!r} is unknown; accepted: "), msg
    assert all(repr(b) in msg for b in (*EXACT_BACKENDS, "fast")), msg


def test_fast_and_engine_are_one_aphelion_map_with_the_old_provenance_word():
    model = SpinModel(0.9684, 0.2)
    old, new = AphelionMap(model, "fast"), AphelionMap(model, "engine")
    assert old.backend == new.backend == "engine"
    assert type(old.impl) is type(new.impl)
    assert old.describe() == new.describe() == "fast tol=1e-10"
    th = np.array([0.3, 1.2, 2.9])
    om = np.array([200.0, -40.0, 7.5])
    for a, b in zip(old(th, om), new(th, om), strict=True):
        assert np.array_equal(a, b)
    da, db = old.trace(0.3, 200.0, 20), new.trace(0.3, 200.0, 20)
    for ds in (da, db):
        for key in RUN_ATTRS:
            ds.attrs.pop(key, None)
    assert da.identical(db)
    assert da.attrs["integrator"] == "fast tol=1e-10"


def test_the_casadi_backends_keep_their_names():
    amap = AphelionMap(SpinModel(0.9684, 0.2), "idas")
    assert amap.backend == "idas" and amap.describe().startswith("idas")
