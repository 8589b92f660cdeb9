"""Interpolators: exact at nodes, periodic, fourth-order, explicit outside policy."""

import math

import numpy as np
import pytest

from spinmodel.errors import ParameterError
from spinmodel.grid import GridSpec, make_dataset
from spinmodel.surrogate import Surrogate


def analytic(theta, omega):
    return np.sin(2 * theta) * np.cos(omega / 40.0) + 0.3 * np.cos(4 * theta) + omega / 100.0


def analytic_store(step, theta_points, kind="random-theta"):
    spec = GridSpec(
        kind=kind,
        e=0.9,
        sigma=0.1,
        omega_min=0.0,
        omega_max=400.0,
        omega_step=step,
        theta_points=theta_points,
    )
    W, T = np.meshgrid(spec.omega_nodes(), spec.theta_nodes(), indexing="ij")
    data = {"d_omega": analytic(T, W), "d_phi": 2 * analytic(T, W)}
    return make_dataset(spec, data, integrator_description="analytic")


@pytest.mark.parametrize("method", ["linear", "bicubic"])
def test_interpolants_pass_through_the_nodes(method):
    ds = analytic_store(20.0, 13)
    sur = Surrogate(ds, method=method)
    W, T = np.meshgrid(ds.omega.values, ds.theta.values[:-1], indexing="ij")
    np.testing.assert_allclose(sur.d_omega(T, W), ds.d_omega.values[:, :-1], atol=1e-12)


@pytest.mark.parametrize("method", ["linear", "bicubic"])
def test_periodic_in_the_angle_with_period_pi(method):
    sur = Surrogate(analytic_store(20.0, 13), method=method)
    th = np.linspace(0, math.pi, 50)
    w = np.full(50, 123.4)
    np.testing.assert_allclose(sur.d_omega(th + math.pi, w), sur.d_omega(th, w), atol=1e-12)
    np.testing.assert_allclose(sur.d_omega(th - 3 * math.pi, w), sur.d_omega(th, w), atol=1e-12)


def test_convergence_orders_linear_two_bicubic_four():
    rng = np.random.default_rng(1)
    th = rng.uniform(0, math.pi, 2000)
    w = rng.uniform(60, 340, 2000)  # away from the mirror boundary of the spline
    errs = {"linear": [], "bicubic": []}
    for step, npts in ((20.0, 17), (10.0, 33), (5.0, 65)):
        ds = analytic_store(step, npts)
        for m in errs:
            errs[m].append(np.abs(Surrogate(ds, method=m).d_omega(th, w) - analytic(th, w)).max())
    lin = np.log2(np.array(errs["linear"][:-1]) / errs["linear"][1:])
    cub = np.log2(np.array(errs["bicubic"][:-1]) / errs["bicubic"][1:])
    assert np.all(lin > 1.8) and np.all(lin < 2.2)
    assert np.all(cub > 3.6)


def test_theta_star_store_serves_d_phi():
    sur = Surrogate(analytic_store(10.0, 33, kind="theta-star"))
    assert sur.d_phi(0.4, 200.0) == pytest.approx(2 * analytic(0.4, 200.0), abs=1e-4)


def test_outside_policy_is_explicit():
    ds = analytic_store(20.0, 13)
    with pytest.raises(
        ParameterError, match=r"omega=401.0 is outside the surrogate; accepted: \[0, 400\]"
    ):
        Surrogate(ds).d_omega(0.1, 401.0)
    assert np.isnan(Surrogate(ds, outside="nan").d_omega(0.1, -5.0))
    clamp = Surrogate(ds, outside="clamp")
    assert clamp.d_omega(0.1, 999.0) == pytest.approx(clamp.d_omega(0.1, 400.0))
    with pytest.raises(ParameterError, match="outside='wrap'"):
        Surrogate(ds, outside="wrap")
    with pytest.raises(ParameterError, match="interpolation='quintic'"):
        Surrogate(ds, method="quintic")


def test_accessor_describe_evaluate_compare():
    import spinmodel  # noqa: F401  (registers the accessor)

    a = analytic_store(20.0, 13)
    b = analytic_store(10.0, 13)
    assert "random-theta" in a.spin.describe()
    assert a.spin.evaluate(0.3, 100.0) == pytest.approx(analytic(0.3, 100.0), abs=0.05)
    diff = a.spin.compare(b)
    assert diff.sizes["omega"] == 21 and diff.attrs["max_abs"] == 0.0
