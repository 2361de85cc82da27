"""The parts of ``thunnus.fit`` the mutation run of ``src/thunnus/fit/`` showed untested (docs/testing.md).

Every expected value comes from outside the fit code: a cubic polynomial and its derivative (what
Hermite interpolation reproduces exactly), rotations written as complex multiplications, covariances
of linear models by ``np.linalg.inv``, log-covariances built from chosen eigenvectors, lag-one
autocorrelations by hand, finite differences of runs from :func:`thunnus.simulation.simulate`, and
failures injected into the simulator's call site.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import thunnus.fit as fitpkg
import thunnus.fit.evaluation as evaluation
from thunnus.errors import LimitError, ParameterError, SimulationError
from thunnus.fit import (
    CORRELATION_LIMIT,
    DEFAULT_METRIC_NOISE,
    Experiment,
    FitProblem,
    MeasuredTrajectory,
    Noise,
    fit,
    model_point,
    simulate_observables,
    simulated_metrics,
)
from thunnus.fit.evaluation import _aligned, _bounds, _hermite, _initial_alignment, _Objective, _Run, _track_samples
from thunnus.fit.results import (
    ExperimentFit,
    FitResult,
    ParameterEstimate,
    _blind_group,
    _covariance,
    _group,
    _lag1,
    _roughness,
    correlated_residual_notes,
)
from thunnus.metrics import maneuver_metrics, simulated_run_metrics
from thunnus.parameters import default_parameters
from thunnus.scenarios import InitialState, coasted_turn, glide, steady_swimming
from thunnus.simulation import simulate

CDX = {"Cdx": (0.05, 0.5)}
STATED = Noise(position_m=1e-3, heading_rad=1e-2, stated=True)


# ------------------------------------------------------------------------------------------------
# interpolation and the measured point
# ------------------------------------------------------------------------------------------------


def _cubic(t):
    return 0.3 - 1.2 * t + 0.7 * t**2 - 0.25 * t**3


def _cubic_rate(t):
    return -1.2 + 1.4 * t - 0.75 * t**2


def test_hermite_reproduces_a_cubic_between_uneven_samples():
    t = np.array([0.0, 0.3, 0.5, 1.1, 1.6, 2.0])
    tq = np.array([0.0, 0.05, 0.3, 0.31, 0.77, 1.1, 1.59, 1.99, 2.0])
    out = _hermite(t, _cubic(t), _cubic_rate(t), tq)
    np.testing.assert_allclose(out, _cubic(tq), rtol=0, atol=1e-13)


def test_hermite_extrapolates_linearly_from_the_end_samples():
    t = np.array([1.0, 1.5, 2.5, 3.0])
    f, df = _cubic(t), _cubic_rate(t)
    tq = np.array([0.0, 0.75, 3.25, 5.0])
    out = _hermite(t, f, df, tq)
    expected = [f[0] - 1.0 * df[0], f[0] - 0.25 * df[0], f[-1] + 0.25 * df[-1], f[-1] + 2.0 * df[-1]]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-13)


def test_hermite_on_two_samples_is_the_cubic_through_them():
    t = np.array([0.5, 1.5])
    tq = np.linspace(0.5, 1.5, 7)
    np.testing.assert_allclose(_hermite(t, _cubic(t), _cubic_rate(t), tq), _cubic(tq), rtol=0, atol=1e-13)


def test_model_point_mid_is_behind_the_centre_of_mass_on_the_axis():
    x, y = model_point(np.array([1.0, 1.0]), np.array([2.0, 2.0]), np.array([math.pi / 2, math.pi]), 0.1, "mid")
    np.testing.assert_allclose(x, [1.0, 1.1], atol=1e-15)
    np.testing.assert_allclose(y, [1.9, 2.0], atol=1e-15)
    cx, cy = model_point(np.array([1.0]), np.array([2.0]), np.array([0.7]), 0.1, "cg")
    assert cx.tolist() == [1.0] and cy.tolist() == [2.0]


def _line_run(back=0.0):
    """A run moving at 0.1 m/s along +x from (0.3, 0.3) for 2 s while turning at 0.2 rad/s."""
    t = np.linspace(0.0, 2.0, 21)
    return _Run(t, 0.3 + 0.1 * t, np.full_like(t, 0.3), 0.2 * t, np.full_like(t, 0.1), np.zeros_like(t),
                np.full_like(t, 0.2), back)


def _trajectory_experiment(alignment, offset=0.0, point="cg", n=15, duration=2.0):
    sc = glide(InitialState(u=0.1), duration, name="e")
    t = np.linspace(0.0, 1.4, n)
    tr = MeasuredTrajectory(t, np.zeros(n), np.zeros(n), np.zeros(n), point=point)
    return Experiment(sc, tr, alignment=alignment, time_offset_s=offset, noise=STATED)


def test_rigid_alignment_rotates_about_the_scenarios_start_then_shifts():
    run = _line_run(back=0.05)
    e = _trajectory_experiment("rigid", point="mid")
    tq = np.array([0.2, 0.9, 1.4])
    dt, dx, dy, dpsi = 0.1, 0.4, -0.1, 0.3
    px, py, psi = _aligned(run, e, tq, np.array([dt, dx, dy, dpsi]))
    tm = tq + dt
    heading = 0.2 * tm
    mid = (0.3 + 0.1 * tm + 0.3j) - 0.05 * np.exp(1j * heading)
    moved = (mid - (0.3 + 0.3j)) * np.exp(1j * dpsi) + (0.3 + 0.3j) + (dx + 1j * dy)
    np.testing.assert_allclose(px, moved.real, atol=1e-12)
    np.testing.assert_allclose(py, moved.imag, atol=1e-12)
    np.testing.assert_allclose(psi, heading + dpsi, atol=1e-12)


def test_time_alignment_uses_the_estimated_offset_and_none_the_stated_one():
    run = _line_run()
    tq = np.array([0.0, 0.5, 1.0])
    px, _, psi = _aligned(run, _trajectory_experiment("time", offset=0.3), tq, np.array([0.25]))
    np.testing.assert_allclose(px, 0.3 + 0.1 * (tq + 0.25), atol=1e-13)
    np.testing.assert_allclose(psi, 0.2 * (tq + 0.25), atol=1e-13)
    px, _, _ = _aligned(run, _trajectory_experiment("none", offset=0.3), tq, np.array([]))
    np.testing.assert_allclose(px, 0.3 + 0.1 * (tq + 0.3), atol=1e-13)


def test_track_samples_are_the_finite_ones_inside_the_scenario_at_the_start_offset():
    sc = glide(InitialState(u=0.1), 2.0, name="e")
    t = np.array([-0.5, -0.25, 0.0, 0.5, 1.0, 1.5, 1.75, 2.0, 2.25])  # with the offset 0.25: -0.25 .. 2.5
    x = np.zeros(t.size)
    x[3] = np.nan
    psi = np.zeros(t.size)
    psi[4] = np.nan
    tr = MeasuredTrajectory(t, x, np.zeros(t.size), psi)
    e = Experiment(sc, tr, time_offset_s=0.25)
    # model times -0.25 (out), 0 (in: the start), 0.25, NaN x, NaN psi, 1.75, 2.0 (in: the end), 2.25, 2.5 (out)
    assert _track_samples(e).tolist() == [1, 2, 5, 6]
    t_nan = t.copy()
    t_nan[2] = np.nan
    assert _track_samples(Experiment(sc, MeasuredTrajectory(t_nan, x, np.zeros(t.size), psi),
                                     time_offset_s=0.25)).tolist() == [1, 5, 6]


def test_bounds_of_the_alignment_unknowns():
    tr = _trajectory_experiment("none").trajectory
    exps = (Experiment(glide(InitialState(u=0.1), 2.0, name="a"), tr, alignment="time", time_offset_s=0.2,
                       max_time_shift_s=0.5),
            Experiment(glide(InitialState(u=0.1), 2.0, name="b"), tr, alignment="rigid", time_offset_s=-0.1,
                       max_time_shift_s=0.3),
            Experiment(glide(InitialState(u=0.1), 2.0, name="c"), tr, alignment="none"))
    problem = FitProblem(exps, ("Cdx", "k"), default_parameters(), bounds=CDX)
    k_lo, k_hi = problem.bounds["k"]
    z0 = np.array([0.2, 3.6, 0.2, -0.1, 1.5, -2.5, 0.7])
    lo, hi, scale = _bounds(problem, z0)
    np.testing.assert_allclose(lo, [0.05, k_lo, -0.3, -0.4, 1.5 - 10, -2.5 - 10, 0.7 - math.pi])
    np.testing.assert_allclose(hi, [0.5, k_hi, 0.7, 0.2, 1.5 + 10, -2.5 + 10, 0.7 + math.pi])
    np.testing.assert_allclose(scale, [0.45, k_hi - k_lo, 0.1, 0.1, 0.01, 0.01, 0.02])
    assert problem.nuisance_names == ["a.time_offset_s", "b.time_offset_s", "b.x_offset_m", "b.y_offset_m",
                                      "b.heading_offset_rad"]


# ------------------------------------------------------------------------------------------------
# covariance and identifiability
# ------------------------------------------------------------------------------------------------


def test_covariance_of_a_linear_model_is_the_inverse_normal_matrix():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(40, 3)) * [1.0, 30.0, 0.01]
    scale = np.array([2.0, 0.05, 100.0])
    cov, pinv, blind = _covariance(J, scale)
    np.testing.assert_allclose(cov, np.linalg.inv(J.T @ J), rtol=1e-10)
    Js = J * scale
    np.testing.assert_allclose(pinv, np.linalg.inv(Js.T @ Js), rtol=1e-10)
    assert blind.shape == (0, 3)


def test_a_column_the_data_do_not_see_has_infinite_variance_and_the_rest_stays_finite():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(2, 30))
    J = np.column_stack([a, a, b])  # the first two always move together: their difference is unseen
    cov, pinv, blind = _covariance(J, np.ones(3))
    assert np.isinf(cov[0, 0]) and np.isinf(cov[1, 1])
    assert cov[2, 2] == pytest.approx(1.0 / (b @ b - (a @ b) ** 2 / (a @ a)), rel=1e-9)
    (v,) = blind
    np.testing.assert_allclose(np.abs(v), [math.sqrt(0.5), math.sqrt(0.5), 0.0], atol=1e-9)
    assert v[0] * v[1] < 0
    # over the seen directions the pseudo-inverse is that of the model with a + a as one column
    seen = np.column_stack([a * math.sqrt(2), b])
    inv = np.linalg.inv(seen.T @ seen)
    assert pinv[2, 2] == pytest.approx(inv[1, 1], rel=1e-9)
    assert pinv[0, 0] == pytest.approx(inv[0, 0] / 2, rel=1e-9)


def test_the_singular_value_limit_separates_seen_from_unseen():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(2, 30))
    for tilt, unseen in ((1e-9, True), (1e-5, False)):
        J = np.column_stack([a, a + tilt * b])
        cov, _, blind = _covariance(J, np.ones(2))
        assert (blind.shape[0] == 1) is unseen
        assert bool(np.isinf(cov[0, 0])) is unseen
        if not unseen:
            np.testing.assert_allclose(cov, np.linalg.inv(J.T @ J), rtol=1e-4)


def test_an_unseen_direction_only_infects_the_estimates_it_involves():
    rng = np.random.default_rng(6)
    a, b, c = rng.normal(size=(3, 30))
    J = np.column_stack([a, np.zeros(30), b + 1e-4 * c, c])  # column 1 unseen; 2 and 3 seen
    cov, _, blind = _covariance(J, np.ones(4))
    assert blind.shape[0] == 1
    assert np.isinf(cov[1, 1]) and np.all(np.isfinite(np.diag(cov)[[0, 2, 3]]))
    keep = [0, 2, 3]
    np.testing.assert_allclose(cov[np.ix_(keep, keep)], np.linalg.inv(J[:, keep].T @ J[:, keep]), rtol=1e-6)


def test_a_zero_jacobian_sees_nothing():
    cov, pinv, blind = _covariance(np.zeros((5, 2)), np.ones(2))
    assert np.all(np.isinf(np.diag(cov))) and blind.shape == (2, 2) and np.all(pinv == 0)


def _log_covariance(z, direction, small, large):
    """A covariance of z whose logarithms vary by ``small`` (variance) along ``direction``, ``large`` across."""
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    w = np.array([-u[1], u[0]])
    cl = small * np.outer(u, u) + large * np.outer(w, w)
    return cl * np.outer(z, z)


def test_a_correlated_pair_reports_the_power_law_the_data_fix():
    z = np.array([3.6, 0.18, 7.0])
    cov = np.zeros((3, 3))
    # the logarithms are well determined along (1, 0.5): log k + 0.5 log Cdx, i.e. k * Cdx^0.5
    cov[:2, :2] = _log_covariance(z[:2], (1.0, 0.5), 1e-6, 1e-2)
    cov[2, 2] = 1.0
    group = _group(["k", "Cdx", "other"], 0, 1, 0.99, z, cov)
    assert group["names"] == ["k", "Cdx"] and group["correlation"] == 0.99
    assert group["determined"] == "k * Cdx^0.5"
    assert group["determined_value"] == pytest.approx(3.6 * math.sqrt(0.18), rel=1e-12)
    # var(log k + 0.5 log Cdx) = |(1, 0.5)|^2 * 1e-6
    assert group["determined_relative_standard_error"] == pytest.approx(math.sqrt(1.25e-6), rel=1e-6)
    negative = _group(["k", "Cdx", "other"], 0, 1, -0.99, z, _log_covariance_pair(z, (1.0, -2.0)))
    assert negative["determined"] == "k * Cdx^-2"


def _log_covariance_pair(z, direction):
    cov = np.eye(3)
    cov[:2, :2] = _log_covariance(z[:2], direction, 1e-6, 1e-2)
    return cov


@pytest.mark.parametrize("z, infinite", [((3.6, -0.18, 7.0), False), ((0.0, 0.18, 7.0), False),
                                         ((3.6, 0.18, 7.0), True)])
def test_a_correlated_pair_without_a_power_law(z, infinite):
    z = np.array(z)
    cov = np.eye(3)
    if infinite:
        cov[1, 1] = np.inf
    group = _group(["k", "Cdx", "other"], 0, 1, 0.97, z, cov)
    assert group == {"names": ["k", "Cdx"], "correlation": 0.97}


def test_a_blind_pair_reports_the_product_it_leaves_unchanged():
    z = np.array([3.6, 0.18, 1.0])
    v = np.array([0.6, -0.8, 0.0])  # along v (relative units) k^(1/0.6) and Cdx^(-1/0.8) move together
    pinv = np.diag([1e-4, 4e-4, 1.0])
    g = _blind_group(["k", "Cdx", "t"], [0, 1], v, z, pinv)
    assert g["names"] == ["k", "Cdx"] and g["correlation"] is None
    assert g["determined"] == "k * Cdx^0.75"
    assert g["determined_value"] == pytest.approx(3.6 * 0.18**0.75, rel=1e-12)
    # moving along v: log k + 0.6 s, log Cdx - 0.8 s leaves log k + 0.75 log Cdx unchanged
    s = 0.37
    assert (3.6 * math.exp(0.6 * s)) * (0.18 * math.exp(-0.8 * s)) ** 0.75 == pytest.approx(g["determined_value"])
    assert g["determined_relative_standard_error"] == pytest.approx(math.sqrt(1e-4 + 0.75**2 * 4e-4), rel=1e-12)
    three = _blind_group(["k", "Cdx", "t"], [0, 1, 2], np.array([0.5, 0.5, 0.7]), z, pinv)
    assert three == {"names": ["k", "Cdx", "t"], "correlation": None}
    for z_bad in ((3.6, -0.18, 1.0), (0.0, 0.18, 1.0), (3.6, 0.0, 1.0)):  # no power law through zero
        assert "determined" not in _blind_group(["k", "Cdx", "t"], [0, 1], v, np.array(z_bad), pinv), z_bad


def test_lag_one_autocorrelation_by_hand():
    assert _lag1(np.array([1.0, -1.0, 1.0, -1.0])) == pytest.approx(-0.75)
    # d = (-1.5, -0.5, 0.5, 1.5): sum d_k d_k+1 = 0.75 - 0.25 + 0.75 = 1.25, sum d^2 = 5
    assert _lag1(np.array([0.0, 1.0, 2.0, 3.0])) == pytest.approx(0.25)
    assert _lag1(np.full(5, 2.0)) == 0.0
    assert _lag1(np.array([1.0, 3.0])) == 0.0  # two samples say nothing
    assert _lag1(np.array([1.0, 3.0, 2.0])) == pytest.approx(-0.5)  # d = (-1, 1, 0): -1 / 2


def _fit_of(rho, cost=1.5, n=3, name="e"):
    return ExperimentFit(name, "trajectory", cost, n, {"residual_lag1_autocorrelation": rho})


def test_correlated_residual_notes_give_the_ar1_inflation():
    (note,) = correlated_residual_notes((_fit_of({"x": 0.1, "y": 0.6, "heading": -0.9}),))
    assert note == ("the residuals of 'e' are serially correlated (lag-one autocorrelation 0.60): they are model "
                    "or tracking error rather than independent noise, and the standard errors may be too small "
                    "by a factor of up to about 2")  # sqrt(1.6 / 0.4)
    (note,) = correlated_residual_notes((_fit_of({"x": 1.0, "y": 0.0, "heading": 0.0}),))
    assert note.endswith("about inf")
    assert correlated_residual_notes((_fit_of({"x": 0.5, "y": 0.5, "heading": 0.5}),)) == []
    assert correlated_residual_notes((_fit_of({"x": 0.7, "y": 0.0, "heading": 0.0}),), limit=0.8) == []
    # residuals far below the noise (rms 1e-3 of it or less) say nothing about it
    assert correlated_residual_notes((_fit_of({"x": 0.9, "y": 0, "heading": 0}, cost=0.5e-6, n=1),)) == []
    assert len(correlated_residual_notes((_fit_of({"x": 0.9, "y": 0, "heading": 0}, cost=0.6e-6, n=1),))) == 1
    metrics = ExperimentFit("m", "metrics", 3.0, 1, {"metrics": {}})
    assert correlated_residual_notes((metrics, _fit_of({}, name="f"))) == []


def test_roughness_reports_the_relative_disagreement():
    fine = np.array([[3.0, 1.0, 0.0], [4.0, 0.0, 0.0]])
    coarse = np.array([[3.0, 1.25, 0.0], [4.0, 0.0, 1e-9]])
    # column 1: |(0.25, 0)| / max(1, 1.25) = 0.2, not above the limit; column 2: negligible against 5
    assert _roughness(fine, coarse) == {}
    coarse[0, 1] = 1.3  # 0.3 / 1.3
    assert _roughness(fine, coarse) == {1: pytest.approx(0.3 / 1.3)}
    coarse[1, 0] = 2.0  # column 0: |(0, -2)| / |(3, 4)| = 0.4
    assert _roughness(fine, coarse) == {0: pytest.approx(0.4), 1: pytest.approx(0.3 / 1.3)}
    small = np.array([[1.0, 2e-6], [0.0, 0.0]])  # 2e-6 is above 1e-6 of the largest column: checked
    assert _roughness(small, np.array([[1.0, 0.0], [0.0, 0.0]])) == {1: pytest.approx(1.0)}
    assert _roughness(np.zeros((3, 0)), np.zeros((3, 0))) == {}
    # the floor is relative to the largest column (norm 10 here): a column of norm 5e-6 is below 1e-6 of it
    fine = np.array([[6.0, 0.0], [8.0, 0.0]])
    assert _roughness(fine, np.array([[6.0, 5e-6], [8.0, 0.0]])) == {}
    assert _roughness(fine, np.array([[6.0, 2e-5], [8.0, 0.0]])) == {1: pytest.approx(1.0)}


def _estimate(name="k", value=2.0, se=0.5, hit=None, identifiable=True, note=""):
    return ParameterEstimate(name, value, 1.5, se, 1.0, 6.0, hit, identifiable, note)


def test_parameter_estimate_to_dict():
    assert _estimate(value=-2.0, se=0.5, note="why").to_dict() == {
        "value": -2.0, "initial": 1.5, "standard_error": 0.5, "relative_standard_error": 0.25,
        "bounds": [1.0, 6.0], "bound_hit": None, "identifiable": True, "note": "why"}
    assert _estimate(value=0.0).to_dict()["relative_standard_error"] is None


def _result_with(estimates, groups=()):
    return FitResult(values={}, standard_errors={}, estimates=tuple(estimates), alignment=(),
                     correlation_names=(), correlation=np.zeros((0, 0)), cost=1.0, n_residuals=3,
                     reduced_chi_square=1.0, covariance_rule="stated noise", identifiable=True, groups=tuple(groups),
                     notes=(), experiments=(), parameters=default_parameters(), model="consistent", success=True,
                     message="ok", n_evaluations=7, starts=({"cost": 1.0},))


def test_summary_line_names_values_bounds_and_groups():
    line = _result_with([_estimate("k", 3.60412, 0.005213), _estimate("Cdx", 0.1, 0.0123, hit="lower"),
                         _estimate("Cdy", 1.5, 0.1, hit="upper", identifiable=False)],
                        [{"names": ["a"]}, {"names": ["k", "Cdx"]}]).summary_line()
    assert line == ("k = 3.604 +- 0.0052; Cdx = 0.1 +- 0.012 (at its lower bound); Cdy = 1.5 +- 0.1 (not identifiable)"
                    "; a has no effect on these data; cannot separate k and Cdx")


def test_fit_json_layout():
    r = _result_with([_estimate("k", 3.0, 0.3)])
    d = r.to_dict()
    assert d["optimizer"] == {"success": True, "message": "ok", "function_evaluations": 7, "starts": [{"cost": 1.0}]}
    assert d["parameters"]["k"]["relative_standard_error"] == pytest.approx(0.1)
    assert set(d) == {"model", "parameters", "alignment", "correlation", "identifiable", "not_separable", "notes",
                      "cost", "n_residuals", "reduced_chi_square", "covariance_rule", "experiments", "optimizer"}


# ------------------------------------------------------------------------------------------------
# the fit on small simulated problems
# ------------------------------------------------------------------------------------------------

GLIDE = glide(InitialState(u=0.12, r=0.3), 2.0, name="glide")


def _glide_track(cdx=0.2, *, every=4, noise=0.0, seed=0, scenario=GLIDE):
    """The simulated glide at ``cdx`` sampled at every ``every``-th output time (centre of mass)."""
    run = simulate(scenario, default_parameters().replace(Cdx=cdx))
    rng = np.random.default_rng(seed)
    t, x, y, psi = run.t[::every], run.x[::every], run.y[::every], run.psi[::every]
    n = t.size
    return MeasuredTrajectory(t, x + noise * rng.normal(size=n), y + noise * rng.normal(size=n),
                              psi + 10 * noise * rng.normal(size=n))


def _positions(cdx, t, scenario=GLIDE):
    """x, y, psi of the simulated glide at ``cdx`` at output times ``t`` (independent of the fit code)."""
    run = simulate(scenario, default_parameters().replace(Cdx=cdx))
    idx = np.searchsorted(run.t, t)
    assert np.allclose(run.t[idx], t)
    return run.x[idx], run.y[idx], run.psi[idx]


def _linearised_se(cdx, track, sigma, sigma_psi, h=1e-4):
    """Standard error of Cdx from central differences of simulate() and the weighted normal equation."""
    hi, lo = _positions(cdx + h, track.t), _positions(cdx - h, track.t)
    col = np.concatenate([(a - b) / (2 * h) / s for a, b, s in zip(hi, lo, (sigma, sigma, sigma_psi))])
    return 1.0 / math.sqrt(col @ col)


def _glide_problem(track, noise=STATED, bounds=CDX, start=0.15, **kw):
    return FitProblem((Experiment(GLIDE, track, alignment="none", noise=noise),), ("Cdx",),
                      default_parameters().replace(Cdx=start), bounds=bounds, **kw)


@pytest.fixture
def noisy_glide():  # not module-scoped: mutmut maps a function to the tests that call it, not to a cached fixture
    track = _glide_track(noise=1e-3, seed=11)
    return track, fit(_glide_problem(track))


def test_standard_error_is_that_of_the_linearised_model(noisy_glide):
    track, result = noisy_glide
    cdx = result.values["Cdx"]
    assert cdx == pytest.approx(0.2, rel=0.05)
    assert result.standard_errors["Cdx"] == pytest.approx(_linearised_se(cdx, track, 1e-3, 1e-2), rel=1e-3)
    assert result.covariance_rule == "stated noise"
    # cost and reduced chi-square from the residuals of an independent run at the estimate
    x, y, psi = _positions(cdx, track.t)
    r = np.concatenate([(x - track.x) / 1e-3, (y - track.y) / 1e-3, (psi - track.psi) / 1e-2])
    assert result.n_residuals == r.size == 3 * track.t.size
    assert result.cost == pytest.approx(0.5 * r @ r, rel=1e-5)
    assert result.reduced_chi_square == pytest.approx(r @ r / (r.size - 1), rel=1e-5)
    (est,) = result.estimates
    assert est.initial == 0.15 and est.lower == 0.05 and est.upper == 0.5 and est.bound_hit is None
    assert est.identifiable and est.note == "" and result.identifiable and result.groups == ()
    assert result.correlation_names == ("Cdx",) and result.correlation.tolist() == [[1.0]]
    assert result.parameters.Cdx == cdx and result.parameters.k == default_parameters().k
    assert result.success and result.starts[0]["start"] == {"Cdx": 0.15}
    assert result.starts[0]["end"] == {"Cdx": cdx} and result.starts[0]["cost"] == pytest.approx(result.cost)
    assert result.notes == ()


def test_the_fitted_run_and_its_summary(noisy_glide):
    track, result = noisy_glide
    (e,) = result.experiments
    cdx = result.values["Cdx"]
    x, y, psi = _positions(cdx, track.t)
    np.testing.assert_allclose(e.fitted["x"], x, atol=1e-8)
    np.testing.assert_allclose(e.fitted["y"], y, atol=1e-8)
    np.testing.assert_allclose(e.fitted["psi"], psi, atol=1e-8)
    for key in ("t", "x", "y", "psi"):
        np.testing.assert_array_equal(e.measured[key], getattr(track, key))
    np.testing.assert_array_equal(e.fitted["t"], track.t)
    err = np.hypot(x - track.x, y - track.y)
    s = e.summary
    assert s["rms_position_error_m"] == pytest.approx(math.sqrt(np.mean(err**2)), rel=1e-4)
    assert s["max_position_error_m"] == pytest.approx(err.max(), rel=1e-4)
    assert s["rms_heading_error_rad"] == pytest.approx(math.sqrt(np.mean((psi - track.psi) ** 2)), rel=1e-4)
    assert s["samples"] == track.t.size and s["point"] == "cg" and s["alignment"] == "none"
    assert s["time_offset_s"] == 0.0 and s["position_noise_m"] == 1e-3 and s["heading_noise_rad"] == 1e-2
    assert "x_offset_m" not in s
    for key, (model, data) in {"x": (x, track.x), "y": (y, track.y), "heading": (psi, track.psi)}.items():
        d = (model - data) - np.mean(model - data)
        assert s["residual_lag1_autocorrelation"][key] == pytest.approx(
            np.correlate(d[1:], d[:-1])[0] / np.correlate(d, d)[0], abs=1e-4), key
    assert e.kind == "trajectory" and e.name == "glide" and e.n_residuals == 3 * track.t.size
    assert e.cost == pytest.approx(result.cost)
    run = simulate(GLIDE, result.parameters)
    np.testing.assert_allclose(e.curve["t"], run.t, atol=1e-12)
    np.testing.assert_allclose(e.curve["x"], run.x, atol=1e-8)
    np.testing.assert_allclose(e.curve["psi"], run.psi, atol=1e-8)


def test_unstated_noise_scales_the_standard_error_by_the_residual_variance(noisy_glide):
    track, stated = noisy_glide
    result = fit(_glide_problem(track, noise=Noise(position_m=1e-3, heading_rad=1e-2)))
    assert result.covariance_rule == "scaled by the residual variance"
    assert result.values["Cdx"] == pytest.approx(stated.values["Cdx"], rel=1e-6)
    assert result.standard_errors["Cdx"] == pytest.approx(
        stated.standard_errors["Cdx"] * math.sqrt(stated.reduced_chi_square), rel=1e-4)
    assert result.notes == ()


def test_noise_below_the_truth_is_noted_with_the_factor(noisy_glide):
    track, _ = noisy_glide
    result = fit(_glide_problem(track, noise=Noise(position_m=1e-4, heading_rad=1e-3, stated=True)))
    chi2 = result.reduced_chi_square
    assert 50 < chi2 < 200  # the stated noise is a tenth of the real one
    (note,) = result.notes
    assert note == (f"the reduced chi-square is {chi2:.3g}: the model does not fit within the stated noise, so the "
                    "standard errors (from the stated noise) are too small by about a factor "
                    f"{math.sqrt(chi2):.2g}")
    loose = fit(_glide_problem(track, noise=Noise(position_m=1e-4, heading_rad=1e-3)))
    (note,) = loose.notes
    assert note == (f"the residuals are {math.sqrt(loose.reduced_chi_square):.2g} times the default noise levels: "
                    "the model does not fit these data well (state the noise to weigh the experiments properly)")


def test_a_chi_square_just_above_four_is_noted_and_just_below_not(noisy_glide):
    track, result = noisy_glide
    chi2 = result.reduced_chi_square  # about 1 at the stated 1 mm, 0.01 rad
    for factor, noted in ((1.02, True), (0.98, False)):
        scale = math.sqrt(chi2 / (4.0 * factor))
        r = fit(_glide_problem(track, noise=Noise(position_m=1e-3 * scale, heading_rad=1e-2 * scale, stated=True)))
        assert r.reduced_chi_square == pytest.approx(4.0 * factor, rel=1e-3)
        assert bool(r.notes) is noted
    for factor, noted in ((1.02, True), (0.98, False)):
        scale = math.sqrt(chi2 / (25.0 * factor))
        r = fit(_glide_problem(track, noise=Noise(position_m=1e-3 * scale, heading_rad=1e-2 * scale)))
        assert bool(r.notes) is noted


@pytest.mark.parametrize("bounds, hit, at", [((0.25, 0.5), "lower", 0.25), ((0.05, 0.15), "upper", 0.15)])
def test_an_estimate_on_a_bound_is_marked_and_noted(bounds, hit, at):
    track = _glide_track()
    start = 0.3 if hit == "lower" else 0.1
    result = fit(_glide_problem(track, bounds={"Cdx": bounds}, start=start))
    (est,) = result.estimates
    assert est.value == pytest.approx(at, rel=1e-4) and est.bound_hit == hit
    assert f"Cdx ended on its {hit} bound ({est.value:.6g}): the best value may lie outside the bounds and its " \
           "standard error is not meaningful" in result.notes
    assert f"(at its {hit} bound)" in result.summary_line()


def test_an_estimate_just_inside_the_bound_tolerance_is_not_on_it():
    # the truth 0.2 sits 1e-3 of the width inside the lower bound: an interior minimum, not a bound hit
    track = _glide_track()
    result = fit(_glide_problem(track, bounds={"Cdx": (0.2 - 1e-3 * 0.3, 0.2 + 0.999 * 0.3)}, start=0.3))
    assert result.values["Cdx"] == pytest.approx(0.2, rel=1e-6)
    assert result.estimates[0].bound_hit is None and result.notes == ()


# ------------------------------------------------------------------------------------------------
# the simulated observables
# ------------------------------------------------------------------------------------------------


def test_observables_of_a_track_are_the_run_with_its_tank_frame_rates():
    sc = glide(InitialState(u=0.12, v=0.02, r=0.3), 1.5, name="g")
    params = default_parameters().replace(Cdx=0.2)
    for alignment, extra in (("time", 0.4), ("rigid", 0.4), ("none", 0.0)):
        e = Experiment(sc, _glide_track(scenario=sc, every=3), alignment=alignment, max_time_shift_s=0.4)
        problem = FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX)
        (run,) = simulate_observables(problem, np.array([[0.2]]))[0]
        assert run.t[-1] == pytest.approx(1.5 + extra, abs=1e-12), alignment
        ref = simulate(sc.with_overrides(duration_s=1.5 + extra), params)
        np.testing.assert_allclose(run.x, ref.x, atol=1e-8)
        np.testing.assert_allclose(run.psi, ref.psi, atol=1e-8)
        # the rates are the time derivatives of the positions and heading (fourth-order central differences)
        dt = run.t[1] - run.t[0]
        for rate, f in ((run.x_dot, run.x), (run.y_dot, run.y), (run.r, run.psi)):
            fd = (f[:-4] - 8 * f[1:-3] + 8 * f[3:-1] - f[4:]) / (12 * dt)
            np.testing.assert_allclose(rate[2:-2], fd, rtol=0, atol=1e-5)
        assert abs(run.y_dot).max() > 0.01  # the test above sees the sway and the heading
        assert run.back == pytest.approx(0.5 * params.body_length - params.cg_from_nose, abs=1e-15)


def test_observables_apply_the_scenarios_parameters_and_the_fits_model():
    sc = glide(InitialState(u=0.12, r=0.3), 1.0, name="g", parameter_overrides={"Cdy": 1.2}, model="consistent")
    track = _glide_track(scenario=sc)
    for model in (None, "paper"):
        problem = FitProblem((Experiment(sc, track, alignment="none"),), ("Cdx",), default_parameters(), bounds=CDX,
                             model=model)
        (run,) = simulate_observables(problem, np.array([[0.3]]))[0]
        ref = simulate(sc.with_overrides(model=model or "consistent"), default_parameters().replace(Cdx=0.3))
        np.testing.assert_allclose(run.psi, ref.psi, atol=1e-8)
        other = simulate(sc.with_overrides(model=model or "consistent", parameter_overrides={}),
                         default_parameters().replace(Cdx=0.3))
        assert np.abs(run.psi - other.psi).max() > 1e-4  # Cdy = 1.2 matters here
    assert problem.parameters_for([0.3], problem.experiments[0]).Cdy == 1.2
    assert problem.parameters_for([0.3]).Cdy == default_parameters().Cdy


def test_observables_of_metrics_are_measured_over_the_window_by_the_chosen_method():
    sc = coasted_turn(23.0, 0.8, 2.5, name="coast")  # 3.3 s, the coast from 0.8 s
    run = simulate(sc, default_parameters())
    for window, method in ((None, "exact"), ((1.0, 2.0), "exact"), (None, "polyfit")):
        e = Experiment(sc, metrics={"heading_change_deg": 30.0, "average_turning_rate_deg_per_s": 10.0},
                       metrics_window_s=window)
        problem = FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX, metrics_method=method)
        (metrics,) = simulate_observables(problem, np.array([[default_parameters().Cdx]]))[0]
        t0, t1 = window or (0.8, 3.3)
        if method == "exact":
            ref = simulated_run_metrics(run.t, run.x, run.y, run.psi, run.u, run.v, run.r,
                                        body_length_m=run.body_length_m, t_start=t0, t_end=t1).to_dict()
        else:
            ref = maneuver_metrics(run.t, run.x, run.y, run.psi, body_length_m=run.body_length_m,
                                   t_start=t0, t_end=t1).to_dict()
        for key in e.metrics:
            assert metrics[key] == pytest.approx(ref[key], rel=1e-6), (window, method, key)
        assert simulated_metrics(run, (t0, t1), method)["heading_change_deg"] == pytest.approx(
            ref["heading_change_deg"], rel=1e-12)
    exact = simulated_metrics(run, (0.8, 3.3))
    polyfit = simulated_metrics(run, (0.8, 3.3), "polyfit")
    assert exact["peak_turning_rate_deg_per_s"] != polyfit["peak_turning_rate_deg_per_s"]


def test_a_metric_residual_is_the_difference_over_its_noise():
    sc = coasted_turn(23.0, 0.8, 2.5, name="coast")
    ref = simulated_metrics(simulate(sc, default_parameters()), (0.8, 3.3))
    measured = {"heading_change_deg": ref["heading_change_deg"] + 3.0,
                "average_turning_rate_deg_per_s": ref["average_turning_rate_deg_per_s"] - 1.0}
    noise = Noise(metrics={"heading_change_deg": 1.5, "average_turning_rate_deg_per_s": 0.25})
    e = Experiment(sc, metrics=measured, noise=noise)
    objective = _Objective(FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX))
    np.testing.assert_allclose(objective(np.array([default_parameters().Cdx])), [-2.0, 4.0], rtol=1e-6)


def test_track_residuals_are_position_and_wrapped_heading_errors_over_their_noise():
    run = simulate(GLIDE, default_parameters())
    t = run.t[::5]
    n = t.size
    tr = MeasuredTrajectory(t, run.x[::5] + 2e-3, run.y[::5] - 1e-3, run.psi[::5] - 0.05 + 2 * math.pi)
    e = Experiment(GLIDE, tr, alignment="none", noise=Noise(position_m=1e-3, heading_rad=0.025))
    objective = _Objective(FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX))
    r = objective(np.array([default_parameters().Cdx]))
    np.testing.assert_allclose(r, np.concatenate([np.full(n, -2.0), np.full(n, 1.0), np.full(n, 2.0)]), atol=1e-5)


def test_a_diverging_member_names_the_experiment_and_the_values():
    sc = glide(InitialState(r=60.0), 1.0, name="fast")
    e = Experiment(sc, metrics={"speed_BL_per_s": 0.3})
    problem = FitProblem((e,), ("Cdx", "k"), default_parameters(), bounds=CDX)
    with pytest.raises(SimulationError, match=r"^experiment 'fast': .*diverged.* \(with Cdx = 0\.2, k = 3\.5\)$"):
        simulate_observables(problem, np.array([[0.2, 3.5]]))
    with pytest.raises(SimulationError, match=r" \(with Cdx = 0\.3, k = 3\.5\)$"):  # the member that failed
        simulate_observables(problem, np.array([[0.2, 3.5], [0.3, 3.5]])[1:])


def test_describe_names_a_batch_and_gives_one_members_values():
    from thunnus.fit.evaluation import _describe

    assert _describe(["k", "Cdx"], np.array([[3.5, 0.1234567]])) == "k = 3.5, Cdx = 0.123457"
    assert _describe(["k", "Cdx"], np.array([[3.5, 0.2], [3.6, 0.2]])) == "k, Cdx"
    assert _describe(["k", "Cdx"], np.array([3.5, 0.2])) == "k, Cdx"


def test_an_undefined_simulated_metric_is_refused_with_the_values():
    e = Experiment(steady_swimming(1.0, name="straight"), metrics={"turning_radius_BL": 3.0})
    problem = FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX)
    with pytest.raises(ParameterError, match=re.escape(
            "experiment 'straight': the simulated turning_radius_BL is inf (no net turn?) with Cdx = "
            f"{default_parameters().Cdx:.6g}; fit a quantity the run defines (e.g. a turning rate or heading change)")):
        simulate_observables(problem, np.array([[default_parameters().Cdx]]))


# ------------------------------------------------------------------------------------------------
# the Jacobian and the start of the alignment
# ------------------------------------------------------------------------------------------------


def test_jacobian_agrees_with_central_differences_of_the_residuals():
    track = _glide_track(cdx=0.2, noise=1e-3, seed=2)
    e = Experiment(GLIDE, track, alignment="rigid", time_offset_s=0.05, max_time_shift_s=0.3, noise=STATED)
    problem = FitProblem((e,), ("Cdx", "Cdy"), default_parameters().replace(Cdx=0.2), bounds={**CDX, "Cdy": (0.5, 3)})
    objective = _Objective(problem)
    z = np.array([0.21, 1.7, 0.03, 0.01, -0.02, 0.05])
    lower, upper, _ = _bounds(problem, z)
    J = objective.jacobian(z, lower, upper)
    for j, h in enumerate([1e-4, 1e-3, 1e-5, 1e-5, 1e-5, 1e-5]):
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        column = (objective(zp) - objective(zm)) / (2 * h)
        assert np.abs(column).max() > 1.0, j
        np.testing.assert_allclose(J[:, j], column, rtol=0, atol=(1e-4 if j < 2 else 1e-6) * np.abs(column).max(),
                                   err_msg=str(j))


def test_jacobian_steps_stay_inside_the_bounds(monkeypatch):
    calls = []
    real = evaluation.simulate_observables

    def spy(problem, values):
        calls.append(np.array(values, float))
        return real(problem, values)

    monkeypatch.setattr(evaluation, "simulate_observables", spy)
    track = _glide_track()
    problem = FitProblem((Experiment(GLIDE, track, alignment="none", noise=STATED),), ("Cdx", "k"),
                         default_parameters().replace(Cdx=0.5), bounds=CDX)
    k_lo, k_hi = problem.bounds["k"]
    objective = _Objective(problem)
    lower, upper = np.array([0.05, k_lo]), np.array([0.5, k_hi])
    for z, expected in (([0.5, 3.5], [[0.5 - 5e-6, 3.5], [0.5, 3.5 + 3.5e-5]]),           # at Cdx's upper bound
                        ([0.0001, 3.5], [[0.0001 + 0.0045e-5, 3.5], [0.0001, 3.5 + 3.5e-5]])):  # 1 % of the width
        calls.clear()
        objective.jacobian(np.array(z), lower, upper)
        batch = [c for c in calls if c.shape[0] == 2]
        np.testing.assert_allclose(batch[-1], expected, rtol=1e-12, atol=1e-15)
    calls.clear()
    objective.jacobian(np.array([0.2, 3.5]), lower, upper, relative_step=1e-3)
    np.testing.assert_allclose(calls[-1], [[0.2002, 3.5], [0.2, 3.5035]], rtol=1e-12)


def test_rigid_alignment_starts_at_the_rotation_and_shift_that_map_the_model_onto_the_track():
    run = simulate(GLIDE, default_parameters())
    dx, dy, dpsi = 0.4, -0.1, 0.3
    p = (run.x + 1j * run.y - (0.3 + 0.3j)) * np.exp(1j * dpsi) + (0.3 + 0.3j) + (dx + 1j * dy)
    tr = MeasuredTrajectory(run.t[::4], p.real[::4], p.imag[::4], run.psi[::4] + dpsi)
    e = Experiment(GLIDE, tr, alignment="rigid", time_offset_s=0.02, noise=STATED)
    problem = FitProblem((e,), ("Cdx",), default_parameters(), bounds=CDX)
    objective = _Objective(problem)
    z = np.array([default_parameters().Cdx, 0.0, 0.0, 0.0, 0.0])
    _initial_alignment(problem, objective, z)
    assert z[1] == 0.02
    # the 0.02 s start offset shifts the model a little: the circular mean absorbs it only roughly
    np.testing.assert_allclose(z[2:], [dx, dy, dpsi], atol=5e-3)
    z_exact = z.copy()
    e0 = Experiment(GLIDE, tr, alignment="rigid", noise=STATED)
    problem0 = FitProblem((e0,), ("Cdx",), default_parameters(), bounds=CDX)
    z_exact[1:] = 0.0
    _initial_alignment(problem0, _Objective(problem0), z_exact)
    np.testing.assert_allclose(z_exact[1:], [0.0, dx, dy, dpsi], atol=1e-9)
    result = fit(problem0)
    assert [a.initial for a in result.alignment] == pytest.approx([0.0, dx, dy, dpsi], abs=1e-9)
    assert [a.value for a in result.alignment] == pytest.approx([0.0, dx, dy, dpsi], abs=1e-7)
    assert result.experiments[0].summary["x_offset_m"] == pytest.approx(dx, abs=1e-7)
    assert result.experiments[0].summary["y_offset_m"] == pytest.approx(dy, abs=1e-7)
    assert result.experiments[0].summary["heading_offset_rad"] == pytest.approx(dpsi, abs=1e-7)


def test_a_time_offset_is_recovered_and_the_curve_is_on_the_tracks_clock():
    run = simulate(GLIDE.with_overrides(duration_s=2.5), default_parameters())
    late = 0.15  # the track's clock runs 0.15 s late: model time = track time + 0.15
    t = np.arange(0.0, 2.0, 0.05)
    idx = np.searchsorted(run.t, t + late - 1e-9)
    assert np.allclose(run.t[idx], t + late)
    tr = MeasuredTrajectory(t, run.x[idx], run.y[idx], run.psi[idx])
    result = fit(FitProblem((Experiment(GLIDE, tr, max_time_shift_s=0.5, noise=STATED),), ("Cdx",),
                            default_parameters(), bounds=CDX))
    (offset,) = result.alignment
    assert offset.name == "glide.time_offset_s" and offset.value == pytest.approx(late, abs=1e-6)
    assert offset.lower == -0.5 and offset.upper == 0.5 and offset.initial == 0.0
    (e,) = result.experiments
    assert e.summary["time_offset_s"] == pytest.approx(late, abs=1e-6)
    assert e.curve["t"][0] == pytest.approx(-late, abs=1e-6) and e.curve["t"][-1] == pytest.approx(2.0 - late, abs=1e-6)
    np.testing.assert_allclose(e.curve["x"][-1], simulate(GLIDE, default_parameters()).x[-1], atol=1e-8)


# ------------------------------------------------------------------------------------------------
# starts, failures and the optimiser's verdict
# ------------------------------------------------------------------------------------------------


def test_extra_starts_are_a_latin_hypercube_within_the_bounds():
    track = _glide_track()
    e = Experiment(GLIDE, track, alignment="none", noise=STATED)
    bounds = {"Cdx": (0.1, 0.3), "Cdy": (0.5, 3.0)}
    problem = FitProblem((e,), ("Cdx", "Cdy"), default_parameters().replace(Cdx=0.15), bounds=bounds)
    result = fit(problem, starts=5, seed=3, max_evaluations=2)
    starts = [s["start"] for s in result.starts]
    assert len(starts) == 5
    assert starts[0] == {"Cdx": 0.15, "Cdy": default_parameters().Cdy}
    for key, (lo, hi) in bounds.items():
        cells = sorted(int((s[key] - lo) / (hi - lo) * 4) for s in starts[1:])
        assert cells == [0, 1, 2, 3], key  # one start in each quarter of every range
    again = fit(problem, starts=5, seed=3, max_evaluations=2)
    assert [s["start"] for s in again.starts] == starts
    other = fit(problem, starts=5, seed=4, max_evaluations=2)
    assert [s["start"] for s in other.starts][1:] != starts[1:]
    assert all(s["success"] is False for s in result.starts)  # two evaluations do not converge
    assert all(s["cost"] >= result.cost for s in result.starts)
    assert result.cost == min(s["cost"] for s in result.starts)


def test_an_unconverged_optimiser_is_noted():
    result = fit(_glide_problem(_glide_track(), start=0.45), max_evaluations=1)
    assert not result.success
    assert result.notes[0].startswith("the optimiser stopped before converging (")
    assert result.notes[0] == f"the optimiser stopped before converging ({result.message.strip()})"


def _failing_at(monkeypatch, predicate):
    """Make the simulator's call site fail for members whose values satisfy ``predicate``."""
    real = evaluation._run_simulations

    def run(jobs):
        results, errors = real(jobs)
        for k, (_, params) in enumerate(jobs):
            if predicate(params):
                results[k], errors[k] = None, SimulationError("injected divergence")
        return results, errors

    monkeypatch.setattr(evaluation, "_run_simulations", run)


def test_a_start_that_fails_is_abandoned_with_a_note(monkeypatch):
    _failing_at(monkeypatch, lambda p: p.Cdy > 1.75)
    track = _glide_track()
    e = Experiment(GLIDE, track, alignment="none", noise=STATED)
    problem = FitProblem((e,), ("Cdx", "Cdy"), default_parameters().replace(Cdx=0.15, Cdy=1.0),
                         bounds={"Cdx": (0.1, 0.3), "Cdy": (0.5, 3.0)})
    result = fit(problem, starts=4, seed=0, max_evaluations=3)
    abandoned = [n for n in result.notes if " was abandoned: " in n]
    assert 1 <= len(abandoned) <= 3 and len(result.starts) == 4 - len(abandoned)
    note = abandoned[0]
    assert re.fullmatch(r"start [234] \(Cdx = [0-9.e-]+, Cdy = [0-9.e-]+\) was abandoned: experiment 'glide': "
                        r"injected divergence \(with Cdx = [0-9.e-]+, Cdy = [0-9.e-]+\)", note), note
    assert float(re.search(r"Cdy = ([0-9.e-]+)\)", note).group(1)) > 1.75


def test_a_failure_at_the_first_start_is_raised(monkeypatch):
    _failing_at(monkeypatch, lambda p: p.Cdx > 0.14)
    with pytest.raises(SimulationError, match="injected divergence"):
        fit(_glide_problem(_glide_track(), start=0.15), starts=3)


@pytest.mark.parametrize("starts, error, message", [
    (0, ParameterError, "fit.starts = 0: must be a positive integer"),
    (-2, ParameterError, "fit.starts = -2: must be a positive integer"),
    (True, ParameterError, "fit.starts = True: must be a positive integer"),
    (2.0, ParameterError, "fit.starts = 2.0: must be a positive integer"),
    (1001, LimitError, "fit.starts = 1001: the limit is 1000 starts"),
])
def test_bad_starts_are_refused(starts, error, message):
    with pytest.raises(error, match="^" + re.escape(message) + "$"):
        fit(_glide_problem(_glide_track()), starts=starts)


def test_a_thousand_starts_are_accepted(monkeypatch):
    # the limit itself is allowed: stop right after the check by failing the first evaluation
    _failing_at(monkeypatch, lambda p: True)
    with pytest.raises(SimulationError, match="injected"):
        fit(_glide_problem(_glide_track()), starts=1000)


def test_an_alternative_minimum_within_the_cost_margin_flags_the_parameter(monkeypatch):
    """Two starts that end at different values with costs within 1 of each other: not identifiable;
    beyond 1: the better one stands. The optimiser is replaced by one that returns chosen ends."""
    from types import SimpleNamespace

    track = _glide_track(noise=1e-3, seed=9)
    problem = _glide_problem(track, start=0.2, bounds={"Cdx": (0.1, 0.3)})
    best = fit(problem)
    cdx, se = best.values["Cdx"], best.standard_errors["Cdx"]
    objective_cost = best.cost

    def run_with(ends_costs):
        calls = iter(ends_costs)

        def fake(fun, x0, jac, **kw):
            end, extra = next(calls)
            x = np.array([end])
            fun(x)
            return SimpleNamespace(x=x, cost=objective_cost + extra, jac=jac(x), success=True, message="fake")
        monkeypatch.setattr(fitpkg, "least_squares", fake)
        return fit(problem, starts=2)

    # the other end 4 standard errors (and more than 1 % of the width) away, cost 0.9 higher: flagged
    far = cdx + max(4 * se, 0.003)
    r = run_with([(cdx, 0.0), (far, 0.9)])
    (est,) = r.estimates
    assert r.cost == pytest.approx(objective_cost, rel=1e-9)
    assert not est.identifiable and f"another start ends at {far:.4g}, fitting as well" in est.note
    # cost 1.1 higher: not an alternative
    assert run_with([(cdx, 0.0), (far, 1.1)]).estimates[0].identifiable
    # within 3 standard errors and within 1 % of the width: the same minimum
    near = cdx + 0.9 * min(3 * se, 0.002)
    assert run_with([(cdx, 0.0), (near, 0.0)]).estimates[0].identifiable


# ------------------------------------------------------------------------------------------------
# the inputs: every refusal names what is wrong
# ------------------------------------------------------------------------------------------------

_SC = glide(InitialState(u=0.1), 2.0, name="g")
_TR = MeasuredTrajectory(np.linspace(0, 2, 30), np.zeros(30), np.zeros(30), np.zeros(30))


def _refused(error, message, build):
    with pytest.raises(error, match="^" + re.escape(message) + "$"):
        build()


@pytest.mark.parametrize("kwargs, message", [
    ({"position_m": 0.0}, "noise.position_m = 0.0: must be positive"),
    ({"heading_rad": -1.0}, "noise.heading_rad = -1.0: must be positive"),
    ({"heading_rad": math.inf}, "noise.heading_rad = inf: must be a finite number"),
    ({"position_m": True}, "noise.position_m = True: must be a finite number"),
    ({"position_m": "1"}, "noise.position_m = '1': must be a finite number"),
    ({"metrics": {"speed_BL_per_s": 0.0}}, "metric_noise.speed_BL_per_s = 0.0: must be positive"),
    ({"metrics": {"speed_BL_per_s": math.nan}}, "metric_noise.speed_BL_per_s = nan: must be a finite number"),
])
def test_bad_noise_is_refused(kwargs, message):
    _refused(ParameterError, message, lambda: Noise(**kwargs))


def test_noise_defaults():
    n = Noise()
    assert (n.position_m, n.heading_rad, n.stated) == (0.005, 0.05, False)
    assert dict(n.metrics) == dict(DEFAULT_METRIC_NOISE) and n.metrics is not DEFAULT_METRIC_NOISE
    assert Noise(position_m=1, heading_rad=2).position_m == 1.0  # integers are numbers


def test_bad_trajectories_are_refused():
    z = np.zeros(3)
    _refused(ParameterError, "trajectory: x must be one-dimensional",
             lambda: MeasuredTrajectory(z, np.zeros((3, 1)), z, z))
    _refused(ParameterError, "run.csv: t must be one-dimensional",
             lambda: MeasuredTrajectory(np.zeros((1, 3)), z, z, z, source="run.csv"))
    _refused(ParameterError, "run.csv: t, x, y and psi differ in length",
             lambda: MeasuredTrajectory(z, z, z, np.zeros(4), source="run.csv"))
    _refused(ParameterError, "trajectory: t, x, y and psi differ in length",
             lambda: MeasuredTrajectory(z, np.zeros(2), z, z))
    _refused(ParameterError, "run.csv: point = 'nose': must be cg or mid",
             lambda: MeasuredTrajectory(z, z, z, z, point="nose", source="run.csv"))
    _refused(ParameterError, "trajectory: point = 'nose': must be cg or mid",
             lambda: MeasuredTrajectory(z, z, z, z, point="nose"))
    tr = MeasuredTrajectory([0, 1, 2], [0, 1, 2], (0, 0, 0), [0, 0, 0], point="mid")
    assert tr.t.dtype == float and tr.x.tolist() == [0.0, 1.0, 2.0] and tr.point == "mid"


@pytest.mark.parametrize("kwargs, message", [
    ({}, "experiment 'g': give either a trajectory or metrics"),
    ({"trajectory": _TR, "metrics": {"speed_BL_per_s": 0.3}}, "experiment 'g': give either a trajectory or metrics"),
    ({"trajectory": _TR, "alignment": "affine", "name": "x"},
     "experiment 'x': alignment = 'affine': one of ('none', 'time', 'rigid')"),
    ({"trajectory": _TR, "time_offset_s": math.nan}, "experiment 'g': time_offset_s = nan: must be a finite number"),
    ({"trajectory": _TR, "max_time_shift_s": 0.0}, "experiment 'g': max_time_shift_s = 0.0: must be positive"),
    ({"metrics": {}}, "experiment 'g': metrics is empty"),
    ({"metrics": {"speed_BL_per_s": math.inf}},
     "experiment 'g': metrics.speed_BL_per_s = inf: must be a finite number"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "noise": Noise(metrics={"distance_m": 0.1})},
     "experiment 'g': metric_noise.speed_BL_per_s: missing"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "metrics_window_s": (1.0, 1.0)},
     "experiment 'g': metrics_window_s = [1.0, 1.0]: must lie within 0..2 s, start < end"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "metrics_window_s": (-0.1, 1.0)},
     "experiment 'g': metrics_window_s = [-0.1, 1.0]: must lie within 0..2 s, start < end"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "metrics_window_s": (0.5, 2.01)},
     "experiment 'g': metrics_window_s = [0.5, 2.01]: must lie within 0..2 s, start < end"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "metrics_window_s": (math.nan, 1.0)},
     "experiment 'g': metrics_window_s = [nan, 1.0]: must lie within 0..2 s, start < end"),
    ({"metrics": {"speed_BL_per_s": 0.3}, "metrics_window_s": (0.0, math.inf)},
     "experiment 'g': metrics_window_s = [0.0, inf]: must lie within 0..2 s, start < end"),
])
def test_bad_experiments_are_refused(kwargs, message):
    _refused(ParameterError, message, lambda: Experiment(_SC, **kwargs))


def test_an_unfittable_metric_lists_the_fittable_ones():
    _refused(ParameterError, "experiment 'g': metrics.duration_s: not a fittable metric (one of "
             "distance_m, speed_BL_per_s, heading_change_deg, average_turning_rate_deg_per_s, "
             "peak_turning_rate_deg_per_s, turning_radius_BL, turning_radius_circle_fit_BL)",
             lambda: Experiment(_SC, metrics={"duration_s": 2.0}))


def test_experiment_defaults_and_the_window_at_the_ends():
    e = Experiment(_SC, metrics={"speed_BL_per_s": 0.3}, metrics_window_s=[0, 2])
    assert e.metrics_window_s == (0.0, 2.0) and e.name == "g" and e.n_nuisance == 0
    assert e.alignment == "time" and e.time_offset_s == 0.0 and e.max_time_shift_s == 1.0
    assert e.noise is fitpkg.DEFAULT_NOISE and Experiment(_SC, _TR, name="own").name == "own"
    metrics = {"speed_BL_per_s": 0.3}
    assert Experiment(_SC, metrics=metrics).metrics is not metrics
    assert [Experiment(_SC, _TR, alignment=a).n_nuisance for a in ("none", "time", "rigid")] == [0, 1, 4]


def _problem(**kwargs):
    base = {"experiments": (Experiment(_SC, _TR),), "free": ("Cdx",), "parameters": default_parameters(),
            "bounds": CDX}
    return FitProblem(**{**base, **kwargs})


@pytest.mark.parametrize("kwargs, message", [
    ({"experiments": ()}, "fit: no experiments"),
    ({"free": ()}, "fit.free: no parameters to estimate"),
    ({"free": ("Cdx", "Cdx")}, "fit.free: a key is listed twice"),
    ({"free": ("Cdx", "kk")}, "fit.free: unknown parameter 'kk'"),
    ({"bounds": {**CDX, "k": (3.0, 4.0)}}, "fit.bounds.k: not a free parameter"),
    ({"bounds": {"Cdx": (0.5, 0.05)}}, "fit.bounds.Cdx = [0.5, 0.05]: must be finite with low < high"),
    ({"bounds": {"Cdx": (0.2, 0.2)}}, "fit.bounds.Cdx = [0.2, 0.2]: must be finite with low < high"),
    ({"bounds": {"Cdx": (0.05, math.inf)}}, "fit.bounds.Cdx = [0.05, inf]: must be finite with low < high"),
    ({"bounds": {"Cdx": (-math.inf, 0.5)}}, "fit.bounds.Cdx = [-inf, 0.5]: must be finite with low < high"),
    ({"bounds": {"Cdx": (0.2, 0.5)}}, "fit.free: the start value of 'Cdx' (0.15) lies outside its bounds "
                                      "[0.2, 0.5]; set a start value inside them"),
    ({"bounds": {"Cdx": (0.05, 0.1)}}, "fit.free: the start value of 'Cdx' (0.15) lies outside its bounds "
                                       "[0.05, 0.1]; set a start value inside them"),
    ({"free": ("Cdy",), "bounds": {}}, "fit.free: parameter 'Cdy' has no defensible range in the parameter set; "
                                       "give one in [fit.bounds] (Cdy = [low, high])"),
    ({"metrics_method": "video"}, "fit.metrics_method = 'video': one of exact, polyfit"),
    ({"model": "tuna"}, "fit.model = 'tuna': unknown model (one of paper, consistent)"),
    ({"experiments": (Experiment(_SC, _TR), Experiment(_SC, _TR))},
     "fit: two experiments have the same name; name them"),
    ({"experiments": (Experiment(glide(InitialState(u=0.1), 2.0, name="o", parameter_overrides={"Cdx": 0.3}), _TR),)},
     "experiment 'o': its scenario's [parameters] sets the free parameter 'Cdx'"),
])
def test_bad_problems_are_refused(kwargs, message):
    _refused(ParameterError, message, lambda: _problem(**kwargs))


def test_problem_bounds_default_to_the_defensible_range_and_accept_their_ends():
    from thunnus.parameters import parameter_info

    ranges = {i.key: i.defensible_range for i in parameter_info()}
    p = _problem(free=("k", "Cdx"), bounds=CDX)
    assert p.bounds == {"k": tuple(map(float, ranges["k"])), "Cdx": (0.05, 0.5)}
    assert default_parameters().Cdx == 0.15
    assert _problem(bounds={"Cdx": (0.15, 0.5)}).bounds["Cdx"] == (0.15, 0.5)  # the start on a bound is inside
    assert _problem(bounds={"Cdx": (0.05, 0.15)}).bounds["Cdx"] == (0.05, 0.15)
    assert _problem(free=["Cdx"], experiments=[Experiment(_SC, _TR)]).free == ("Cdx",)
    assert isinstance(_problem(experiments=[Experiment(_SC, _TR)]).experiments, tuple)
    ok = Experiment(glide(InitialState(u=0.1), 2.0, name="o", parameter_overrides={"Cdy": 1.2}), _TR)
    assert _problem(experiments=(ok,)).experiments == (ok,)
    assert [e.key for e in parameter_info()]  # the set has keys


def test_a_free_value_the_robot_cannot_have_names_the_fit():
    p = _problem(bounds={"Cdx": (-1.0, 1.0)})
    with pytest.raises(ParameterError, match=r"^fit: parameter 'Cdx' = -0\.1"):
        p.parameters_for([-0.1])


def test_too_few_track_samples_are_refused_with_the_counts():
    # track times -0.25, 0, ..., 2.5 (step 0.25): with the offset 0.25, the model times 0 .. 2 are the first 9
    tr = MeasuredTrajectory(np.linspace(-0.25, 2.5, 12), np.zeros(12), np.zeros(12), np.zeros(12), source="run.csv")
    e = Experiment(_SC, tr, time_offset_s=0.25)
    _refused(ParameterError, "experiment 'g' (run.csv): 9 valid samples (of 12) within the scenario's 0..2 s "
             "(time offset 0.25 s); need at least 10", lambda: _Objective(_problem(experiments=(e,))))
    t10 = MeasuredTrajectory(np.linspace(0.0, 2.0, 10), np.zeros(10), np.zeros(10), np.zeros(10))
    assert _Objective(_problem(experiments=(Experiment(_SC, t10),))).n == 2
    t9 = MeasuredTrajectory(np.linspace(0.0, 2.0, 9), np.zeros(9), np.zeros(9), np.zeros(9))
    _refused(ParameterError, "experiment 'g' (track): 9 valid samples (of 9) within the scenario's 0..2 s "
             "(time offset 0 s); need at least 10", lambda: _Objective(_problem(experiments=(Experiment(_SC, t9),))))


def test_the_objective_counts_its_unknowns_and_caches_one_evaluation():
    exps = (Experiment(glide(InitialState(u=0.1), 2.0, name="a"), _TR, alignment="rigid"),
            Experiment(glide(InitialState(u=0.1), 2.0, name="m"), metrics={"speed_BL_per_s": 0.3}),
            Experiment(glide(InitialState(u=0.1), 2.0, name="b"), _TR, alignment="time"))
    objective = _Objective(_problem(experiments=exps, free=("Cdx", "k"), bounds=CDX))
    assert objective.n_free == 2 and objective.n == 7
    assert objective.slices == [slice(2, 6), slice(6, 6), slice(6, 7)]
    assert objective.index[1] is None and objective.index[0].tolist() == list(range(30))
    z = np.array([0.2, 3.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    r = objective(z)
    assert r.size == 3 * 30 + 1 + 3 * 30 and objective.evaluations == 1
    objective(z + np.r_[0, 0, 0.01, 0, 0, 0, 0.02])  # only alignment unknowns change: no new run
    assert objective.evaluations == 1
    objective(z + np.r_[0.01, 0, 0, 0, 0, 0, 0])
    assert objective.evaluations == 2


# ------------------------------------------------------------------------------------------------
# what the data cannot determine, in whole fits
# ------------------------------------------------------------------------------------------------


def test_a_straight_glide_cannot_separate_the_drag_from_the_mass():
    """In a straight glide (m + m11) du/dt = -drag(Cdx, u): the run fixes Cdx / (m + m11) only, which near
    the truth is the power law Cdx * m^(-m / (m + m11)); the fit must say so."""
    p = default_parameters()
    sc = glide(InitialState(u=0.12), 1.0, name="g")
    run = simulate(sc, p)
    rng = np.random.default_rng(0)
    n = run.t[::4].size
    tr = MeasuredTrajectory(run.t[::4], run.x[::4] + 1e-3 * rng.normal(size=n), run.y[::4] + 1e-3 * rng.normal(size=n),
                            run.psi[::4] + 1e-2 * rng.normal(size=n))
    result = fit(FitProblem((Experiment(sc, tr, alignment="none", noise=STATED),), ("Cdx", "m"), p,
                            bounds={"Cdx": (0.05, 0.5), "m": (p.m / 2, 2 * p.m)}))
    assert not result.identifiable and all(not e.identifiable for e in result.estimates)
    (group,) = result.groups
    assert group["names"] == ["Cdx", "m"] and group["correlation"] > CORRELATION_LIMIT
    exponent = float(group["determined"].removeprefix("Cdx * m^"))
    assert exponent == pytest.approx(-p.m / (p.m + p.m11), abs=2e-3)
    fitted = result.values["Cdx"] * result.values["m"] ** exponent  # the exponent as printed, to 3 digits
    assert group["determined_value"] == pytest.approx(fitted, rel=1e-3)
    rel = group["determined_relative_standard_error"]
    assert 1e-3 < rel < 0.05 and group["determined_value"] == pytest.approx(p.Cdx * p.m**exponent, rel=3 * rel)
    cdx, m = result.estimates
    assert f"correlation +{group['correlation']:.3f} with m" in cdx.note
    assert f"correlation +{group['correlation']:.3f} with Cdx" in m.note
    assert "% of the value" in cdx.note
    assert "cannot separate Cdx and m" in result.summary_line()
    assert any(n.startswith("Cdx is not identifiable from these experiments: correlation") for n in result.notes)


def test_a_poorly_determined_estimate_is_flagged_by_its_relative_error():
    p = default_parameters()
    track = _glide_track(noise=1e-2, seed=4)
    e = Experiment(GLIDE, track, alignment="none", noise=Noise(position_m=1e-2, heading_rad=0.1, stated=True))
    result = fit(FitProblem((e,), ("Cdx", "Cdy"), p.replace(Cdx=0.2), bounds={"Cdx": (0.05, 0.5), "Cdy": (0.5, 6.0)}))
    cdx, cdy = result.estimates
    rel = cdy.standard_error / cdy.value
    assert rel > 0.5 and not cdy.identifiable
    assert cdy.note == f"standard error {100 * rel:.0f} % of the value"
    assert cdx.identifiable == (cdx.standard_error / cdx.value <= 0.5)
    assert result.notes[-1] == f"Cdy is not identifiable from these experiments: {cdy.note}"


@pytest.mark.parametrize("stated", [True, False])
def test_no_degrees_of_freedom(stated):
    sc = steady_swimming(3.0, name="s")
    speed = simulated_metrics(simulate(sc, default_parameters()), (1.0, 3.0))["speed_BL_per_s"]
    e = Experiment(sc, metrics={"speed_BL_per_s": speed * 1.01}, metrics_window_s=(1.0, 3.0),
                   noise=Noise(metrics={"speed_BL_per_s": 0.005}, stated=stated))
    result = fit(FitProblem((e,), ("k",), default_parameters()))
    assert result.n_residuals == 1 and math.isnan(result.reduced_chi_square)
    assert result.experiments[0].summary["metrics"]["speed_BL_per_s"]["fitted"] == pytest.approx(speed * 1.01,
                                                                                                  rel=1e-6)
    note = ("1 residuals for 1 unknowns leave no degrees of freedom to estimate the noise, and not every noise "
            "level was stated: no standard errors (state the noise)")
    if stated:
        assert math.isfinite(result.standard_errors["k"]) and note not in result.notes
        assert result.estimates[0].identifiable
    else:
        assert math.isnan(result.standard_errors["k"]) and result.notes[0] == note
        assert result.covariance_rule == "scaled by the residual variance"
    s = result.experiments[0].summary["metrics"]["speed_BL_per_s"]
    assert s["measured"] == speed * 1.01 and s["noise"] == 0.005
    assert s["residual"] == pytest.approx(s["fitted"] - s["measured"], abs=1e-15)
    assert result.experiments[0].kind == "metrics" and result.experiments[0].n_residuals == 1


def test_observables_take_one_vector_as_a_batch_of_one():
    problem = _glide_problem(_glide_track())
    (run,) = simulate_observables(problem, [0.2])[0]
    ref = simulate(GLIDE, default_parameters().replace(Cdx=0.2))
    np.testing.assert_allclose(run.x, ref.x, atol=1e-8)
    two = simulate_observables(problem, np.array([[0.2], [0.3]]))
    assert len(two) == 2 and np.abs(two[0][0].x - two[1][0].x).max() > 1e-4


def test_the_model_named_is_every_experiments_own_when_the_fit_names_none():
    exps = (Experiment(GLIDE.with_overrides(model="paper", name="p"), _glide_track(), alignment="none", noise=STATED),
            Experiment(GLIDE.with_overrides(model="consistent", name="c"), _glide_track(), alignment="none",
                       noise=STATED))
    result = fit(FitProblem(exps, ("Cdx",), default_parameters(), bounds=CDX), max_evaluations=3)
    assert result.model == "consistent, paper"
    assert fit(FitProblem(exps, ("Cdx",), default_parameters(), bounds=CDX, model="paper"),
               max_evaluations=3).model == "paper"


def test_fit_json_of_a_fit():
    result = fit(_glide_problem(_glide_track(noise=1e-3, seed=11)))
    d = result.to_dict()
    assert d["model"] == "consistent" and d["cost"] == result.cost and d["n_residuals"] == result.n_residuals
    assert d["parameters"]["Cdx"] == result.estimates[0].to_dict() and d["alignment"] == {}
    assert d["correlation"]["names"] == ["Cdx"] and d["correlation"]["matrix"] is result.correlation
    assert d["identifiable"] is True and d["not_separable"] == [] and d["notes"] == []
    assert d["reduced_chi_square"] == result.reduced_chi_square and d["covariance_rule"] == "stated noise"
    glide_entry = d["experiments"]["glide"]
    assert glide_entry["kind"] == "trajectory" and glide_entry["n_residuals"] == result.n_residuals
    assert glide_entry["cost"] == result.experiments[0].cost
    assert glide_entry["rms_position_error_m"] == result.experiments[0].summary["rms_position_error_m"]
    assert d["optimizer"]["function_evaluations"] == result.n_evaluations > 1
    assert d["optimizer"]["success"] is True and d["optimizer"]["message"] == result.message


def test_serially_correlated_residuals_of_a_fit_are_noted():
    track = _glide_track()
    wobble = 3e-3 * np.sin(2 * np.pi * track.t / 1.0)  # a slow systematic error, far above the 1 mm noise
    tr = MeasuredTrajectory(track.t, track.x + wobble, track.y, track.psi)
    result = fit(_glide_problem(tr))
    (note,) = [n for n in result.notes if "serially correlated" in n]
    rho = result.experiments[0].summary["residual_lag1_autocorrelation"]["x"]
    assert rho > 0.8 and note.startswith(f"the residuals of 'glide' are serially correlated (lag-one autocorrelation "
                                         f"{rho:.2f})")


def test_a_rough_response_is_noted(monkeypatch):
    monkeypatch.setattr(fitpkg, "_roughness", lambda fine, coarse: {0: 0.337})
    result = fit(_glide_problem(_glide_track()))
    (est,) = result.estimates
    assert not est.identifiable
    assert est.note == ("the model does not respond smoothly to it here (derivatives over relative steps of 1e-5 and "
                        "1e-3 differ by 34 %), so its standard error is unreliable")
    # the second look uses the larger step at the solution
    seen = []
    monkeypatch.setattr(fitpkg, "_roughness", lambda fine, coarse: seen.append((fine, coarse)) or {})
    fit(_glide_problem(_glide_track()))
    ((fine, coarse),) = seen
    np.testing.assert_allclose(fine, coarse, rtol=1e-3)
    assert np.abs(fine - coarse).max() > 1e-9 * np.abs(fine).max()  # two different steps


def test_an_infinite_standard_error_without_another_reason_says_so(monkeypatch):
    import thunnus.fit.results as results

    real = results._covariance

    def blind_without_direction(J, scale):
        cov, pinv, blind = real(J, scale)
        cov = cov.copy()
        cov[0, 0] = np.inf
        return cov, pinv, blind[:0]

    monkeypatch.setattr(results, "_covariance", blind_without_direction)
    result = fit(_glide_problem(_glide_track()))
    (est,) = result.estimates
    assert math.isinf(est.standard_error) and est.note == "no finite standard error" and not est.identifiable


def test_the_correlation_with_an_unconstrained_estimate_is_undefined():
    """k (the swimming boundary-layer factor) has no effect on a glide: its variance is infinite, so its
    correlation with every other estimate is NaN (fit.json: null), not 0 as ``0 / inf`` would give."""
    e = Experiment(GLIDE, _glide_track(noise=1e-3, seed=5), alignment="time", noise=STATED)
    result = fit(FitProblem((e,), ("Cdx", "k"), default_parameters(), bounds=CDX))
    assert result.correlation_names == ("Cdx", "k", "glide.time_offset_s")
    assert math.isinf(result.standard_errors["k"])
    corr = result.correlation
    assert np.isnan(corr[1]).all() and np.isnan(corr[:, 1]).all()
    assert corr[0, 0] == 1.0 and corr[2, 2] == 1.0 and corr[0, 2] == pytest.approx(corr[2, 0], rel=1e-12)
    assert 0.0 < abs(corr[0, 2]) < 1.0


def test_a_blind_pair_in_a_fit_is_named_with_the_power_law(monkeypatch):
    """A direction the data do not see, injected into the covariance step of a real fit: both estimates
    get infinite standard errors, a note naming the pair, and a group with the power law left unchanged."""
    import thunnus.fit.results as results

    real = results._covariance

    def with_blind_pair(J, scale):
        cov, pinv, _ = real(J, scale)
        cov = cov.copy()
        cov[0, 0] = cov[1, 1] = np.inf
        return cov, pinv, np.array([[0.6, -0.8]])

    monkeypatch.setattr(results, "_covariance", with_blind_pair)
    e = Experiment(GLIDE, _glide_track(), alignment="none", noise=STATED)
    result = fit(FitProblem((e,), ("Cdx", "Cdy"), default_parameters(), bounds={**CDX, "Cdy": (0.5, 3.0)}))
    cdx, cdy = result.estimates
    why = "the data do not constrain it (a direction of zero sensitivity: Cdx, Cdy)"
    assert cdx.note == why and cdy.note == why and not result.identifiable
    (group,) = result.groups
    assert group["names"] == ["Cdx", "Cdy"] and group["determined"] == "Cdx * Cdy^0.75"
    assert group["determined_value"] == pytest.approx(cdx.value * cdy.value**0.75, rel=1e-12)
    assert "cannot separate Cdx and Cdy" in result.summary_line()
