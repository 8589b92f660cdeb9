"""`exact.ExactMap`'s optional SpinMap capabilities (review s12, item 3): ``call_status``
reports the engine's own per-state status in one call (before it, a chaos map through an
ExactMap retried a failing batch state by state), and ``map_attrs`` names the map as
`spinmodel.spinmap.map_attrs` found it before (the words of old files and resume specs).

The reference is the map the ExactMap wraps, called without it: the engine itself
(`spinmodel.fast.map_nodes` with ``raise_on_fail=False``) and `portrait.chaos.EngineMap`,
the (e, sigma) form of the chaos map. A spin of 1e300 n makes the engine report a
non-finite state (status 2) without raising.
"""

from __future__ import annotations

import numpy as np
import pytest

from spinmodel import SpinModel, fast
from spinmodel.exact import ExactMap
from spinmodel.portrait.chaos import EngineMap, chaos_map
from spinmodel.spinmap import call_status, map_attrs

HY51 = SpinModel(0.9684, 0.2)
X = np.array([[0.3, 200.0], [1.1, 1e300], [2.0, -35.0]])
RUN_ATTRS = {"created", "history", "command"}


@pytest.fixture
def engine_calls(monkeypatch):
    """The engine's batched calls (``fast.map_nodes``), counted."""
    calls = []
    inner = fast.map_nodes

    def counted(theta, *args, **kw):
        calls.append(np.size(theta))
        return inner(theta, *args, **kw)

    monkeypatch.setattr(fast, "map_nodes", counted)
    return calls


def test_call_status_is_the_engines_own_status_in_one_call(engine_calls):
    m = ExactMap(HY51, "engine", tol=1e-10)
    X1, st = call_status(m, X)
    assert engine_calls == [3]  # one batch; the fallback retried the states one by one
    _, _, ref = fast.map_nodes(X[:, 0].copy(), X[:, 1].copy(), 0.9684, 0.2, 1e-10,
                               raise_on_fail=False)  # fmt: skip
    assert list(st) == list(ref) == [fast.STATUS_OK, fast.STATUS_NONFINITE, fast.STATUS_OK]
    _, st_engine_map = EngineMap(0.9684, 0.2, 1e-10).call_status(X)
    assert np.array_equal(st, st_engine_map)
    good = X[[0, 2]]
    assert np.array_equal(X1[[0, 2]], m(good))  # the bits of the map's own call
    assert np.all(np.isnan(X1[1]))  # the protocol: NaN where a state failed


def test_a_chaos_map_through_an_exact_map_records_what_the_engine_map_records(engine_calls):
    args = (400.0, 1e300, 2, 4, 20)  # the second line fails on its first orbit
    a = chaos_map(0.9684, 0.2, *args, tol=1e-10)
    n_engine_map = len(engine_calls)
    b = chaos_map(ExactMap(HY51, "engine", tol=1e-10), *args)
    assert len(engine_calls) - n_engine_map == n_engine_map  # no state-by-state retry
    assert set(a.variables) == set(b.variables)
    for v in a.variables:
        x, y = a[v].values, b[v].values
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), v
    assert np.all(np.isnan(b.megno.values[1])) and np.all(b.iterations.values[1] == 1)
    assert np.all(np.isfinite(b.megno.values[0]))
    # the attributes: the same but for how the map is named (EngineMap: tol; ExactMap:
    # its backend's provenance string and its name, as before this change)
    named = {"tol", "integrator", "map"}
    assert {k: v for k, v in a.attrs.items() if k not in RUN_ATTRS | named} == {
        k: v for k, v in b.attrs.items() if k not in RUN_ATTRS | named
    }
    assert a.attrs["tol"] == 1e-10 and b.attrs["integrator"] == "fast tol=1e-10"


@pytest.mark.parametrize("backend", ["engine", "fast", "cvodes"])
def test_map_attrs_names_the_map_as_the_protocol_found_it_before(backend):
    m = ExactMap(HY51, backend)
    assert "map_attrs" in vars(ExactMap) and "call_status" in vars(ExactMap)
    found_before = {
        "e": 0.9684,
        "sigma": 0.2,
        "integrator": m.backend.describe(),
        "map": m.name,
    }
    assert map_attrs(m) == m.map_attrs() == found_before
    if backend != "cvodes":
        assert found_before["integrator"] == "fast tol=1e-10"


def test_a_casadi_backend_keeps_the_protocols_fallback():
    m = ExactMap(HY51, "cvodes")
    X1, st = m.call_status(np.array([[0.3, 20.0]]))
    assert list(st) == [0] and np.array_equal(X1, m(np.array([[0.3, 20.0]])))
