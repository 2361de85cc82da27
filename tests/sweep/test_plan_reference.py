"""Sweep plans against references written out here: each distribution's inverse CDF in closed form
(Python's ``statistics.NormalDist`` for the normal's, not SciPy), the validation's boundaries, and every
message in full (a mutation run of ``sweep/plan.py`` found them unchecked)."""

import math
from statistics import NormalDist

import numpy as np
import pytest

from thunnus.sweep import plan as plan_module
from thunnus.sweep.plan import (
    PROBABILITY_CLIP,
    Distribution,
    GridAxis,
    PlanError,
    SweepPlan,
    grid_points,
    latin_hypercube_points,
    monte_carlo_points,
)

Q = np.array([1e-6, 0.02, 0.25, 0.5, 0.7, 0.97, 1.0 - 1e-6])
PHI = NormalDist()


def _triangular_ppf(q, low, mode, high):
    split = (mode - low) / (high - low)
    if q < split:
        return low + math.sqrt(q * (high - low) * (mode - low))
    return high - math.sqrt((1.0 - q) * (high - low) * (high - mode))


def _truncated_normal_ppf(q, mean, std, low, high):
    a, b = PHI.cdf((low - mean) / std), PHI.cdf((high - mean) / std)
    return mean + std * PHI.inv_cdf(a + q * (b - a))


REFERENCES = [
    ({"distribution": "uniform", "low": 2.0, "high": 5.0}, lambda q: 2.0 + 3.0 * q),
    ({"distribution": "loguniform", "low": 0.01, "high": 4.0}, lambda q: 0.01 * (400.0 ** q)),
    ({"distribution": "normal", "mean": 4.0, "std": 0.3}, lambda q: 4.0 + 0.3 * PHI.inv_cdf(q)),
    ({"distribution": "truncated_normal", "mean": 4.0, "std": 1.5, "low": 3.0, "high": 6.5},
     lambda q: _truncated_normal_ppf(q, 4.0, 1.5, 3.0, 6.5)),
    ({"distribution": "lognormal", "median": 2.0, "sigma": 0.25}, lambda q: 2.0 * math.exp(0.25 * PHI.inv_cdf(q))),
    ({"distribution": "triangular", "low": 1.0, "mode": 2.0, "high": 5.0}, lambda q: _triangular_ppf(q, 1.0, 2.0, 5.0)),
]


@pytest.mark.parametrize("spec, reference", REFERENCES, ids=[s["distribution"] for s, _ in REFERENCES])
def test_inverse_cdf_matches_the_closed_form(spec, reference):
    d = Distribution.from_mapping("x", spec)
    np.testing.assert_allclose(d.ppf(Q), [reference(q) for q in Q], rtol=1e-9)
    assert d.ppf(Q).dtype == np.float64


def test_a_distribution_without_a_name_is_uniform():
    d = Distribution.from_mapping("x", {"low": 1.0, "high": 3.0})
    assert d.name == "uniform"
    np.testing.assert_allclose(d.ppf(np.array([0.0, 0.5])), [1.0, 2.0])


def _refused(make, message):
    with pytest.raises(PlanError) as info:
        make()
    assert str(info.value) == message


@pytest.mark.parametrize("spec, message", [
    (3.0, 'k: expected a table { start = ..., stop = ..., num = ... } or { values = [...] }'),
    ({"values": [1.0], "num": 2}, "k: give either values or start/stop/num, not both"),
    ({"values": 5}, "k: values must be a non-empty list of numbers"),
    ({"values": "ab"}, "k: values must be a non-empty list of numbers"),
    ({"values": [1.0, "a"]}, "k: values[] = 'a' must be a number"),
    ({"values": [1.0, 1.0]}, "k: values repeat a value"),
    ({"start": "a", "stop": 1.0, "num": 2}, "k: start = 'a' must be a number"),
    ({"start": 0.0, "stop": math.inf, "num": 2}, "k: stop = inf must be finite"),
    ({"start": 0.0, "stop": 1.0, "num": 0}, "k: num = 0 gives an empty range (need num >= 1)"),
    ({"start": 0.0, "stop": 1.0, "num": True}, "k: num = True must be an integer"),
    ({"start": 2.0, "stop": 2.0, "num": 2}, "k: start = stop = 2.0 with num = 2 repeats one value"),
])
def test_grid_axis_messages_in_full(spec, message):
    _refused(lambda: GridAxis.from_mapping("k", spec), message)


def test_grid_axis_boundaries():
    assert GridAxis.from_mapping("k", {"start": 2.0, "stop": 2.0, "num": 1}).values == (2.0,)  # one value
    assert GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": 1}).values == (0.0,)
    assert GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": 2}).values == (0.0, 1.0)


def test_the_point_limit_is_inclusive(monkeypatch):
    monkeypatch.setattr(plan_module, "MAX_POINTS", 5)
    assert len(GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": 5}).values) == 5
    _refused(lambda: GridAxis.from_mapping("k", {"start": 0.0, "stop": 1.0, "num": 6}),
             "k: num = 6 exceeds the limit of 5 points")


@pytest.mark.parametrize("spec, message", [
    ([1.0], 'k: expected a table { distribution = "uniform", low = ..., high = ... }'),
    ({"distribution": "gamma"}, "k: unknown distribution 'gamma' (one of uniform, loguniform, normal, "
                                "truncated_normal, lognormal, triangular)"),
    ({"distribution": "normal", "mean": 0.0, "std": 1.0, "low": 0.0},
     "k: a normal distribution has no field 'low' (it takes mean, std)"),
    ({"distribution": "triangular", "low": 0.0, "high": 1.0},
     "k: a triangular distribution needs 'mode' (it takes low, mode, high)"),
    ({"distribution": "normal", "mean": "a", "std": 1.0}, "k: mean = 'a' must be a number"),
    ({"distribution": "lognormal", "median": 1.0, "sigma": 0.0}, "k: lognormal sigma = 0.0 must be > 0"),
    ({"distribution": "lognormal", "median": 0.0, "sigma": 0.5}, "k: lognormal median = 0.0 must be > 0"),
    ({"distribution": "loguniform", "low": 0.0, "high": 1.0}, "k: loguniform low = 0.0 must be > 0"),
    ({"distribution": "triangular", "low": 0.0, "mode": -1.0, "high": 4.0},
     "k: triangular mode = -1.0 must lie in [low, high]"),
    # the normal's probability between the bounds (mean 5, std 0.1) is below 1e-6 on either side
    ({"distribution": "truncated_normal", "mean": 5.0, "std": 0.1, "low": 6.0, "high": 7.0},
     "k: truncated_normal bounds [6.0, 7.0] hold 0 of the normal's probability (mean 5.0, std 0.1): "
     "check the bounds"),
    ({"distribution": "truncated_normal", "mean": 5.0, "std": 0.1, "low": 3.0, "high": 4.0},
     "k: truncated_normal bounds [3.0, 4.0] hold 7.6e-24 of the normal's probability (mean 5.0, std 0.1): "
     "check the bounds"),
])
def test_distribution_messages_in_full(spec, message):
    _refused(lambda: Distribution.from_mapping("k", spec), message)


def test_distribution_boundaries_are_accepted():
    for mode in (0.0, 4.0):  # the mode may be either bound
        d = Distribution.from_mapping("k", {"distribution": "triangular", "low": 0.0, "mode": mode, "high": 4.0})
        assert 0.0 <= float(d.ppf(np.array([0.5]))[0]) <= 4.0
    # 2e-6 of the probability between the bounds: kept (the refusal is below 1e-6)
    z = PHI.inv_cdf(1.0 - 2e-6)
    Distribution.from_mapping("k", {"distribution": "truncated_normal", "mean": 0.0, "std": 1.0, "low": z,
                                    "high": 40.0})


def test_plans_need_keys_and_a_known_method():
    _refused(lambda: grid_points([]), "a grid needs at least one key")
    _refused(lambda: latin_hypercube_points([], 3, 0), "a Latin hypercube needs at least one key")
    _refused(lambda: monte_carlo_points([], 3, 0), "a Monte Carlo sweep needs at least one key")
    _refused(lambda: SweepPlan("sobol").points(), "method = 'sobol': unknown (one of grid, latin_hypercube, "
                                                  "monte_carlo)")


@pytest.mark.parametrize("samples, message", [
    (2.5, "samples = 2.5 must be an integer"),
    (True, "samples = True must be an integer"),
    (0, "samples = 0 gives an empty sweep (need samples >= 1)"),
])
def test_sample_counts(samples, message):
    _refused(lambda: SweepPlan("monte_carlo", distributions=(Distribution.from_mapping(
        "k", {"low": 0.0, "high": 1.0}),), samples=samples).points(), message)


def test_one_sample_is_a_sweep():
    d = Distribution.from_mapping("k", {"low": 0.0, "high": 1.0})
    for method in ("monte_carlo", "latin_hypercube"):
        assert SweepPlan(method, distributions=(d,), samples=1).points()["k"].shape == (1,)


def test_latin_hypercube_places_each_point_at_random_within_its_stratum():
    """Not at one common offset: the positions within the strata are spread over (0, 1)."""
    d = Distribution.from_mapping("k", {"low": 0.0, "high": 1.0})
    q = latin_hypercube_points([d], 200, 3)["k"] * 200
    offsets = q - np.floor(q)
    assert np.ptp(offsets) > 0.9 and len(np.unique(np.round(offsets, 12))) == 200


def test_the_probability_clip_is_tiny():
    """Draws are clipped to [1e-12, 1 - 1e-12] only so that unbounded distributions stay finite."""
    assert PROBABILITY_CLIP == 1e-12
    d = Distribution.from_mapping("k", {"distribution": "normal", "mean": 0.0, "std": 1.0})
    extremes = d.ppf(np.array([PROBABILITY_CLIP, 1.0 - PROBABILITY_CLIP]))
    assert extremes[0] == pytest.approx(-7.034, abs=1e-3) and extremes[1] == pytest.approx(7.034, abs=1e-3)
