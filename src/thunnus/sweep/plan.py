"""Sweep plans: which points a sweep visits (pure: plain values in, NumPy arrays out).

Three methods, each returning one column of values per key (all of equal length):

``grid``
    the Cartesian product of one axis per key (``start``/``stop``/``num`` or explicit ``values``);
    the first key varies slowest (row-major order, as ``numpy.meshgrid(..., indexing="ij")``).
``latin_hypercube``
    ``samples`` points; every key's range is cut into ``samples`` strata of equal probability and
    each stratum is hit exactly once (McKay, Beckman and Conover 1979), the strata of different keys
    paired by independent random permutations. A key with a distribution other than uniform is
    stratified in probability and mapped through the distribution's inverse CDF.
``monte_carlo``
    ``samples`` independent draws from each key's distribution.

Both sampling methods are seeded (``numpy.random.default_rng(seed)``): one seed gives the same points
on every machine and every run, which the resumable store relies on.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "DISTRIBUTIONS",
    "MAX_POINTS",
    "Distribution",
    "GridAxis",
    "PlanError",
    "SweepPlan",
    "grid_points",
    "latin_hypercube_points",
    "monte_carlo_points",
]


def _stats():
    """:mod:`scipy.stats`, imported on first use (it takes most of a second to import; a grid needs none)."""
    from scipy import stats

    return stats

METHODS = ("grid", "latin_hypercube", "monte_carlo")


class PlanError(ValueError):
    """An axis or a distribution is invalid; the message names the key (the caller adds the file)."""


def _number(key: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PlanError(f"{key}: {name} = {value!r} must be a number")
    value = float(value)
    if not math.isfinite(value):
        raise PlanError(f"{key}: {name} = {value!r} must be finite")
    return value


#: Largest number of points a sweep may have (a typing error in ``num`` should not fill the disk).
MAX_POINTS = 10_000_000


# ----------------------------------------------------------------------------------------------------
# Grid axes
# ----------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GridAxis:
    """The values one key takes on a grid (at least one, finite)."""

    key: str
    values: tuple[float, ...]

    @classmethod
    def from_mapping(cls, key: str, spec: Any) -> GridAxis:
        """``{start, stop, num}`` (``num`` evenly spaced values, both ends included) or ``{values = [...]}``."""
        if not isinstance(spec, Mapping):
            raise PlanError(f"{key}: expected a table {{ start = ..., stop = ..., num = ... }} or {{ values = [...] }}")
        allowed = {"start", "stop", "num", "values"}
        for name in spec:
            if name not in allowed:
                raise PlanError(f"{key}: unknown field {name!r} (expected start, stop, num or values)")
        if "values" in spec:
            if set(spec) != {"values"}:
                raise PlanError(f"{key}: give either values or start/stop/num, not both")
            raw = spec["values"]
            if not isinstance(raw, Sequence) or isinstance(raw, str) or len(raw) == 0:
                raise PlanError(f"{key}: values must be a non-empty list of numbers")
            values = tuple(_number(key, "values[]", v) for v in raw)
            if len(set(values)) != len(values):
                raise PlanError(f"{key}: values repeat a value")
            return cls(key, values)
        missing = [n for n in ("start", "stop", "num") if n not in spec]
        if missing:
            raise PlanError(f"{key}: missing {missing[0]!r} (an axis needs start, stop and num)")
        start, stop = _number(key, "start", spec["start"]), _number(key, "stop", spec["stop"])
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int):
            raise PlanError(f"{key}: num = {num!r} must be an integer")
        if num < 1:
            raise PlanError(f"{key}: num = {num} gives an empty range (need num >= 1)")
        if num > MAX_POINTS:  # before the values are made: num = 1e9 would fill the memory
            raise PlanError(f"{key}: num = {num} exceeds the limit of {MAX_POINTS} points")
        if num > 1 and start == stop:
            raise PlanError(f"{key}: start = stop = {start} with num = {num} repeats one value")
        if not math.isfinite(stop - start):  # linspace would overflow to inf and nan, with NumPy's warnings
            raise PlanError(f"{key}: the range from start = {start} to stop = {stop} is wider than float64 holds")
        return cls(key, tuple(float(v) for v in np.linspace(start, stop, num)))


def grid_points(axes: Sequence[GridAxis]) -> dict[str, np.ndarray]:
    """Every combination of the axes' values, the first axis varying slowest."""
    if not axes:
        raise PlanError("a grid needs at least one key")
    mesh = np.meshgrid(*[np.asarray(a.values) for a in axes], indexing="ij")
    return {a.key: m.ravel().copy() for a, m in zip(axes, mesh)}


# ----------------------------------------------------------------------------------------------------
# Distributions
# ----------------------------------------------------------------------------------------------------

#: Named distributions and their fields (all required unless listed in ``_OPTIONAL``).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "loguniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncated_normal": ("mean", "std", "low", "high"),
    "lognormal": ("median", "sigma"),
    "triangular": ("low", "mode", "high"),
}

#: Probabilities are drawn within [PROBABILITY_CLIP, 1 - PROBABILITY_CLIP], so that an unbounded
#: distribution's draws stay finite; a distribution is refused if even these extremes overflow.
PROBABILITY_CLIP = 1e-12

# A truncated normal whose interval holds less probability than this is refused: its draws would all
# sit at one end, which is almost certainly a typing error in the bounds.
_MIN_TRUNCATED_MASS = 1e-6


@dataclass(frozen=True)
class Distribution:
    """A named one-dimensional distribution with validated parameters.

    ``uniform(low, high)``, ``loguniform(low, high)`` (0 < low), ``normal(mean, std)``,
    ``truncated_normal(mean, std, low, high)`` (the normal restricted to [low, high]),
    ``lognormal(median, sigma)`` (``ln X ~ normal(ln median, sigma)``) and
    ``triangular(low, mode, high)``; every ``std``/``sigma`` > 0 and every ``low < high``.
    """

    key: str
    name: str
    fields: Mapping[str, float] = field(default_factory=dict)

    @classmethod
    def from_mapping(cls, key: str, spec: Any) -> Distribution:
        if not isinstance(spec, Mapping):
            raise PlanError(f"{key}: expected a table {{ distribution = \"uniform\", low = ..., high = ... }}")
        name = spec.get("distribution", "uniform")
        if not isinstance(name, str) or name not in DISTRIBUTIONS:
            names = ", ".join(DISTRIBUTIONS)
            raise PlanError(f"{key}: unknown distribution {name!r} (one of {names})")
        needed = DISTRIBUTIONS[name]
        for f in spec:
            if f != "distribution" and f not in needed:
                raise PlanError(f"{key}: a {name} distribution has no field {f!r} (it takes {', '.join(needed)})")
        missing = [f for f in needed if f not in spec]
        if missing:
            raise PlanError(f"{key}: a {name} distribution needs {missing[0]!r} (it takes {', '.join(needed)})")
        values = {f: _number(key, f, spec[f]) for f in needed}
        dist = cls(key, name, values)
        dist._validate()
        return dist

    def _validate(self) -> None:
        v, key, name = self.fields, self.key, self.name
        if "low" in v and "high" in v and not v["low"] < v["high"]:
            raise PlanError(f"{key}: {name} bounds low = {v['low']} and high = {v['high']} need low < high")
        if "low" in v and "high" in v and not math.isfinite(v["high"] - v["low"]):
            raise PlanError(f"{key}: {name} bounds low = {v['low']} and high = {v['high']} are further apart than "
                            "float64 holds")
        for spread in ("std", "sigma"):
            if spread in v and not v[spread] > 0:
                raise PlanError(f"{key}: {name} {spread} = {v[spread]} must be > 0")
        if name == "loguniform" and not v["low"] > 0:
            raise PlanError(f"{key}: loguniform low = {v['low']} must be > 0")
        if name == "lognormal" and not v["median"] > 0:
            raise PlanError(f"{key}: lognormal median = {v['median']} must be > 0")
        if name == "triangular" and not v["low"] <= v["mode"] <= v["high"]:
            raise PlanError(f"{key}: triangular mode = {v['mode']} must lie in [low, high]")
        if name != "truncated_normal":  # (its draws lie within its finite bounds)
            extremes = self.ppf(np.array([PROBABILITY_CLIP, 1.0 - PROBABILITY_CLIP]))
            if not np.all(np.isfinite(extremes)):
                raise PlanError(f"{key}: a {name} distribution with {_fields(v)} draws values beyond float64 "
                                f"({extremes[0]:.3g} to {extremes[1]:.3g}): check its spread")
        else:
            a, b = (v["low"] - v["mean"]) / v["std"], (v["high"] - v["mean"]) / v["std"]
            mass = float(_stats().norm.cdf(b) - _stats().norm.cdf(a))
            if mass < _MIN_TRUNCATED_MASS:
                raise PlanError(
                    f"{key}: truncated_normal bounds [{v['low']}, {v['high']}] hold {mass:.2g} of the "
                    f"normal's probability (mean {v['mean']}, std {v['std']}): check the bounds")

    def _frozen(self):
        v = self.fields
        if self.name == "uniform":
            return _stats().uniform(loc=v["low"], scale=v["high"] - v["low"])
        if self.name == "loguniform":
            return _stats().loguniform(v["low"], v["high"])
        if self.name == "normal":
            return _stats().norm(loc=v["mean"], scale=v["std"])
        if self.name == "truncated_normal":
            a, b = (v["low"] - v["mean"]) / v["std"], (v["high"] - v["mean"]) / v["std"]
            return _stats().truncnorm(a, b, loc=v["mean"], scale=v["std"])
        if self.name == "lognormal":
            return _stats().lognorm(s=v["sigma"], scale=v["median"])
        width = v["high"] - v["low"]
        return _stats().triang(c=(v["mode"] - v["low"]) / width, loc=v["low"], scale=width)

    def ppf(self, q: np.ndarray) -> np.ndarray:
        """Inverse cumulative distribution at probabilities ``q`` in (0, 1).

        A spread too wide for float64 (a lognormal ``sigma`` of 1e9) gives ``inf`` here without NumPy's
        overflow warning; the sweep file's check refuses the point with one line naming the key.
        """
        with np.errstate(over="ignore"):
            return np.asarray(self._frozen().ppf(q), dtype=float)

    def mean(self) -> float:
        return float(self._frozen().mean())

    def std(self) -> float:
        return float(self._frozen().std())

    def support(self) -> tuple[float, float]:
        """Smallest and largest values the distribution can produce (may be infinite)."""
        lo, hi = self._frozen().support()
        return float(lo), float(hi)


def _fields(values: Mapping[str, float]) -> str:
    return ", ".join(f"{name} = {value:g}" for name, value in values.items())


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed)))


def _check_samples(samples: Any) -> int:
    if isinstance(samples, bool) or not isinstance(samples, int):
        raise PlanError(f"samples = {samples!r} must be an integer")
    if samples < 1:
        raise PlanError(f"samples = {samples} gives an empty sweep (need samples >= 1)")
    return samples


def latin_hypercube_points(distributions: Sequence[Distribution], samples: int, seed: int) -> dict[str, np.ndarray]:
    """A Latin hypercube of ``samples`` points: each key's ``samples`` equal-probability strata each hit once.

    Within each stratum the point is uniformly random; the strata of different keys are paired by
    independent random permutations. Probabilities map to values by each distribution's inverse CDF.
    """
    samples = _check_samples(samples)
    if not distributions:
        raise PlanError("a Latin hypercube needs at least one key")
    rng = _rng(seed)
    out: dict[str, np.ndarray] = {}
    for dist in distributions:
        strata = rng.permutation(samples)
        q = (strata + rng.random(samples)) / samples
        q = np.clip(q, PROBABILITY_CLIP, 1.0 - PROBABILITY_CLIP)  # keep unbounded distributions finite
        out[dist.key] = dist.ppf(q)
    return out


def monte_carlo_points(distributions: Sequence[Distribution], samples: int, seed: int) -> dict[str, np.ndarray]:
    """``samples`` independent draws of every key from its distribution (inverse CDF of uniform draws)."""
    samples = _check_samples(samples)
    if not distributions:
        raise PlanError("a Monte Carlo sweep needs at least one key")
    rng = _rng(seed)
    out: dict[str, np.ndarray] = {}
    for dist in distributions:
        q = np.clip(rng.random(samples), PROBABILITY_CLIP, 1.0 - PROBABILITY_CLIP)
        out[dist.key] = dist.ppf(q)
    return out


@dataclass(frozen=True)
class SweepPlan:
    """The points of a sweep: a method and its axes or distributions.

    Attributes
    ----------
    method : str
        ``grid``, ``latin_hypercube`` or ``monte_carlo``.
    axes : tuple of GridAxis
        The grid's axes (``grid`` only).
    distributions : tuple of Distribution
        The sampled keys (sampling methods only).
    samples : int
        Number of points of a sampling method.
    seed : int
        Seed of a sampling method.
    """

    method: str
    axes: tuple[GridAxis, ...] = ()
    distributions: tuple[Distribution, ...] = ()
    samples: int = 0
    seed: int = 0

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes) if self.method == "grid" else tuple(d.key for d in self.distributions)

    @property
    def size(self) -> int:
        if self.method == "grid":
            return int(np.prod([len(a.values) for a in self.axes]))
        return self.samples

    def points(self) -> dict[str, np.ndarray]:
        """One array per key, all of length :attr:`size`; point ``i`` is the i-th entry of each."""
        if self.method == "grid":
            return grid_points(self.axes)
        if self.method == "latin_hypercube":
            return latin_hypercube_points(self.distributions, self.samples, self.seed)
        if self.method == "monte_carlo":
            return monte_carlo_points(self.distributions, self.samples, self.seed)
        raise PlanError(f"method = {self.method!r}: unknown (one of {', '.join(METHODS)})")
