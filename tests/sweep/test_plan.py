"""Sweep plans: grid sizes and order, Latin hypercube stratification, Monte Carlo seeding and moments."""

import math

import numpy as np
import pytest
from scipy import stats

from thunnus.sweep.plan import MAX_POINTS, Distribution, GridAxis, PlanError, SweepPlan


def test_grid_size_and_order_first_key_slowest():
    axes = (GridAxis.from_mapping("a", {"start": 0.0, "stop": 1.0, "num": 3}),
            GridAxis.from_mapping("b", {"values": [10.0, 20.0]}))
    plan = SweepPlan("grid", axes=axes)
    pts = plan.points()
    assert plan.size == 6 and pts["a"].size == 6
    np.testing.assert_array_equal(pts["a"], [0, 0, 0.5, 0.5, 1, 1])
    np.testing.assert_array_equal(pts["b"], [10, 20, 10, 20, 10, 20])


def test_grid_100_by_100_has_10000_distinct_points_with_both_ends():
    axes = (GridAxis.from_mapping("tail_angle_deg", {"start": 0.0, "stop": 15.0, "num": 100}),
            GridAxis.from_mapping("k", {"start": 2.0, "stop": 5.0, "num": 100}))
    pts = SweepPlan("grid", axes=axes).points()
    assert np.unique(np.column_stack([pts["tail_angle_deg"], pts["k"]]), axis=0).shape == (10_000, 2)
    assert pts["tail_angle_deg"].min() == 0.0 and pts["tail_angle_deg"].max() == 15.0
    assert pts["k"].min() == 2.0 and pts["k"].max() == 5.0


@pytest.mark.parametrize("spec, message", [
    ({"start": 0.0, "stop": 1.0, "num": 0}, "empty range"),
    ({"start": 0.0, "stop": 1.0}, "missing 'num'"),
    ({"start": 1.0, "stop": 1.0, "num": 3}, "repeats"),
    ({"values": []}, "non-empty"),
    ({"start": 0.0, "stop": math.nan, "num": 3}, "finite"),
    ({"start": 0.0, "stop": 1.0, "num": 2.5}, "integer"),
    ({"start": 0.0, "stop": 1.0, "num": 2, "step": 1}, "unknown field"),
    # linspace's step overflowed to inf: NumPy's overflow warnings, then a nan value on the grid
    ({"start": -1e308, "stop": 1e308, "num": 3}, r"^k: the range from start = -1e\+308 to stop = 1e\+308 is wider "
                                                 "than float64 holds$"),
])
def test_bad_axes_name_the_key(spec, message):
    with pytest.raises(PlanError, match=message) as info:
        GridAxis.from_mapping("k", spec)
    assert str(info.value).startswith("k:")


def _uniform(key, low, high):
    return Distribution.from_mapping(key, {"distribution": "uniform", "low": low, "high": high})


def test_latin_hypercube_hits_every_stratum_of_every_key_once():
    n = 50
    dists = (_uniform("a", 0.0, 1.0), _uniform("b", -2.0, 2.0),
             Distribution.from_mapping("c", {"distribution": "normal", "mean": 1.0, "std": 0.5}))
    pts = SweepPlan("latin_hypercube", distributions=dists, samples=n, seed=3).points()
    for d in dists:
        q = stats.norm.cdf(pts[d.key], 1.0, 0.5) if d.name == "normal" else (pts[d.key] - d.fields["low"]) / (
            d.fields["high"] - d.fields["low"])
        strata = np.floor(q * n).astype(int)
        assert sorted(strata) == list(range(n)), d.key
    # the keys are paired by independent permutations, not in lock step
    assert abs(np.corrcoef(pts["a"], pts["b"])[0, 1]) < 0.5


def test_monte_carlo_is_seeded_and_reproducible():
    dists = (_uniform("a", 0.0, 1.0),)
    one = SweepPlan("monte_carlo", distributions=dists, samples=100, seed=7).points()["a"]
    two = SweepPlan("monte_carlo", distributions=dists, samples=100, seed=7).points()["a"]
    other = SweepPlan("monte_carlo", distributions=dists, samples=100, seed=8).points()["a"]
    np.testing.assert_array_equal(one, two)
    assert not np.array_equal(one, other)


@pytest.mark.parametrize("spec", [
    {"distribution": "uniform", "low": 2.0, "high": 5.0},
    {"distribution": "loguniform", "low": 0.01, "high": 1.0},
    {"distribution": "normal", "mean": 4.0, "std": 0.3},
    {"distribution": "truncated_normal", "mean": 4.0, "std": 1.0, "low": 3.0, "high": 6.0},
    {"distribution": "lognormal", "median": 2.0, "sigma": 0.25},
    {"distribution": "triangular", "low": 0.0, "mode": 1.0, "high": 4.0},
])
def test_monte_carlo_moments_match_the_distribution(spec):
    """Sample mean and standard deviation of 20,000 draws within 4 standard errors of the analytic ones."""
    d = Distribution.from_mapping("x", spec)
    n = 20_000
    x = SweepPlan("monte_carlo", distributions=(d,), samples=n, seed=11).points()["x"]
    lo, hi = d.support()
    assert np.all(x >= lo) and np.all(x <= hi)
    mu, sd = d.mean(), d.std()
    # analytic references, independent of scipy's frozen distributions
    f = spec
    expected = {
        "uniform": ((f.get("low", 0) + f.get("high", 0)) / 2, None),
        "normal": (f.get("mean"), f.get("std")),
        "lognormal": (f.get("median", 1) * math.exp(f.get("sigma", 0) ** 2 / 2), None),
        "triangular": ((f.get("low", 0) + f.get("mode", 0) + f.get("high", 0)) / 3, None),
    }.get(spec["distribution"])
    if expected is not None:
        assert mu == pytest.approx(expected[0], rel=1e-9)
        if expected[1] is not None:
            assert sd == pytest.approx(expected[1], rel=1e-9)
    assert abs(x.mean() - mu) < 4 * sd / math.sqrt(n)
    assert abs(x.std() - sd) < 4 * sd / math.sqrt(2 * n) * 1.5


def test_latin_hypercube_is_seeded():
    dists = (_uniform("a", 0.0, 1.0), _uniform("b", 0.0, 1.0))
    one = SweepPlan("latin_hypercube", distributions=dists, samples=20, seed=1).points()
    two = SweepPlan("latin_hypercube", distributions=dists, samples=20, seed=1).points()
    np.testing.assert_array_equal(one["a"], two["a"])
    np.testing.assert_array_equal(one["b"], two["b"])


@pytest.mark.parametrize("spec, message", [
    ({"distribution": "uniform", "low": 5.0, "high": 2.0}, "low < high"),
    ({"distribution": "uniform", "low": 1.0, "high": 1.0}, "low < high"),
    ({"distribution": "normal", "mean": 1.0, "std": 0.0}, "std = 0.0 must be > 0"),
    ({"distribution": "normal", "mean": 1.0, "std": -1.0}, "must be > 0"),
    ({"distribution": "loguniform", "low": 0.0, "high": 1.0}, "must be > 0"),
    ({"distribution": "lognormal", "median": -1.0, "sigma": 0.2}, "median"),
    ({"distribution": "triangular", "low": 0.0, "mode": 5.0, "high": 4.0}, "mode"),
    ({"distribution": "truncated_normal", "mean": 0.0, "std": 1.0, "low": 20.0, "high": 30.0}, "check the bounds"),
    ({"distribution": "truncated_normal", "mean": 0.0, "std": 1.0, "low": 1.0}, "needs 'high'"),
    ({"distribution": "cauchy", "low": 0.0, "high": 1.0}, "unknown distribution"),
    ({"distribution": "normal", "mean": 0.0, "std": 1.0, "low": 0.0}, "has no field 'low'"),
    ({"distribution": "uniform", "low": "a", "high": 1.0}, "must be a number"),
    # its inverse CDF overflowed: NumPy's warning on stderr before the error line (found by the sweep-file fuzz test)
    ({"distribution": "lognormal", "median": 1.0, "sigma": 1e9},
     r"^k: a lognormal distribution with median = 1, sigma = 1e\+09 draws values beyond float64 \(0 to inf\)"),
    ({"distribution": "normal", "mean": 1e308, "std": 1e308}, r"\(-inf to inf\): check its spread$"),
    ({"distribution": "uniform", "low": -1e308, "high": 1e308}, "are further apart than float64 holds$"),
    ({"distribution": "triangular", "low": -1e308, "mode": 0.0, "high": 1e308}, "further apart than float64"),
])
def test_invalid_distributions_are_refused(spec, message):
    with pytest.raises(PlanError, match=message) as info:
        Distribution.from_mapping("k", spec)
    assert str(info.value).startswith("k:")


def test_zero_samples_is_an_empty_sweep():
    with pytest.raises(PlanError, match="empty"):
        SweepPlan("monte_carlo", distributions=(_uniform("a", 0, 1),), samples=0, seed=1).points()


def test_an_axis_longer_than_the_point_limit_is_refused_before_its_values_are_made():
    with pytest.raises(PlanError, match=r"^k: num = 10000001 exceeds the limit of 10000000 points$"):
        GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": MAX_POINTS + 1})
    assert len(GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": 3}).values) == 3


def test_the_widest_finite_distributions_are_accepted():
    """The refusal is of overflow only: a lognormal spread of 20 and a normal near float64's limit load."""
    assert np.all(np.isfinite(Distribution.from_mapping("k", {"distribution": "lognormal", "median": 1.0,
                                                               "sigma": 20.0}).ppf(np.array([1e-12, 0.5]))))
    Distribution.from_mapping("k", {"distribution": "normal", "mean": 0.0, "std": 1e306})
