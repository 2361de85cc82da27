"""Calibration: estimate parameters of the model from experiments by weighted least squares.

An :class:`Experiment` is a scenario (what the robot was told to do) plus what was measured: a
trajectory (time, position and heading in the tank frame, :class:`MeasuredTrajectory`) or summary
metrics (the keys of :data:`thunnus.metrics.METRIC_KEYS`, as the paper reports them). :func:`fit`
adjusts the chosen parameter-set keys (and, for every trajectory, its time offset and optionally a
rigid offset of position and heading) to minimise

    sum over residuals of ((model - measured) / noise)^2

with :func:`scipy.optimize.least_squares` (trust-region reflective, bounded by each key's defensible
range). The model is evaluated by one function, :func:`simulate_observables`, that maps a batch of
parameter vectors to simulated observables, so the finite-difference Jacobian is one batch call.

Uncertainty: the covariance is ``(J^T J)^-1`` of the noise-weighted Jacobian at the solution when
every noise level was stated, and that matrix times the reduced chi-square (the residual variance)
when any was left at its default. Parameters the data cannot separate (a correlation beyond
:data:`CORRELATION_LIMIT`, a relative standard error beyond :data:`RELATIVE_ERROR_LIMIT`, or a
direction of parameter space the data do not see at all) are reported as not identifiable, never with a
precise-looking standard error alone. Conventions and the method: ``docs/fit.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from thunnus.control import wrap_angle
from thunnus.errors import ParameterError, SimulationError
from thunnus.metrics import METRIC_KEYS, maneuver_metrics
from thunnus.parameters import RobotParameters, parameter_info, with_overrides
from thunnus.scenarios import Scenario

__all__ = [
    "ALIGNMENTS",
    "CORRELATION_LIMIT",
    "DEFAULT_METRIC_NOISE",
    "DEFAULT_NOISE",
    "Experiment",
    "FitProblem",
    "FitResult",
    "MeasuredTrajectory",
    "Noise",
    "ParameterEstimate",
    "RELATIVE_ERROR_LIMIT",
    "fit",
    "model_point",
    "simulate_observables",
]

#: Ways to align a measured trajectory with the simulation: ``none`` (same clock and origin),
#: ``time`` (estimate a time offset) and ``rigid`` (a time offset and a rigid offset of the start:
#: position and heading, when the track's origin is not the scenario's initial state).
ALIGNMENTS = ("none", "time", "rigid")
#: A pair of estimates whose |correlation| exceeds this cannot be separated by the data.
CORRELATION_LIMIT = 0.95
#: An estimate whose standard error exceeds this fraction of its value is not determined.
RELATIVE_ERROR_LIMIT = 0.5
#: Smallest singular value of the scaled Jacobian, relative to the largest, of a direction the data see.
SINGULAR_LIMIT = 1e-7
#: Fewest samples of a measured trajectory inside its scenario's window.
MIN_TRACK_SAMPLES = 10
#: Metrics a simulated run can be fitted to (``duration_s`` is set by the window, not the model).
FITTABLE_METRICS = tuple(k for k in METRIC_KEYS if k != "duration_s")
#: Default noise of each metric when none is stated (only relative weights then, see :class:`Noise`).
DEFAULT_METRIC_NOISE: Mapping[str, float] = {
    "distance_m": 0.01,
    "speed_BL_per_s": 0.01,
    "heading_change_deg": 2.0,
    "average_turning_rate_deg_per_s": 0.5,
    "peak_turning_rate_deg_per_s": 2.0,
    "turning_radius_BL": 0.05,
    "turning_radius_circle_fit_BL": 0.05,
}
# relative finite-difference step of the physical parameters (the integrator's rtol is 1e-9), and the
# larger step of the smoothness check at the solution, with the disagreement that fails it
_FD_STEP = 1e-5
_FD_CHECK_STEP = 1e-3
_FD_CHECK_LIMIT = 0.2


def _finite(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r}: must be a finite number")
    return float(value)


def _positive(name: str, value: Any) -> float:
    if _finite(name, value) <= 0:
        raise ParameterError(f"{name} = {value!r}: must be positive")
    return float(value)


@dataclass(frozen=True)
class Noise:
    """Measurement noise (one standard deviation) that weights the residuals.

    Attributes
    ----------
    position_m : float
        Noise of each measured x and y [m].
    heading_rad : float
        Noise of each measured heading [rad] (the tail beat's wobble of a tracked heading counts here).
    metrics : Mapping[str, float]
        Noise of each summary metric, in the metric's unit.
    stated : bool
        True when the user stated every level this experiment uses; False when any is a default,
        in which case only the relative weights are meaningful and the covariance is scaled by the
        residual variance.
    """

    position_m: float = 0.005
    heading_rad: float = 0.05
    metrics: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_METRIC_NOISE))
    stated: bool = False

    def __post_init__(self) -> None:
        for name in ("position_m", "heading_rad"):
            _positive(f"noise.{name}", getattr(self, name))
        for key, value in self.metrics.items():
            _positive(f"metric_noise.{key}", value)


#: The default noise levels (not stated: the covariance is then scaled by the residual variance).
DEFAULT_NOISE = Noise()


@dataclass(frozen=True)
class MeasuredTrajectory:
    """A measured run in the tank frame.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time of each sample on the track's own clock [s].
    x, y : ndarray, shape (N,)
        Position of ``point`` in the tank frame [m]; NaN marks a gap.
    psi : ndarray, shape (N,)
        Heading from the tank's +x axis towards +y [rad], wrapped or not; NaN marks a gap.
    point : str
        Which body point ``x, y`` are: ``"cg"`` (centre of mass, a simulated ``trajectory.csv``) or
        ``"mid"`` (the mid-body landmark of a ``track.csv``, half the body length from the nose).
    source : str
        Where it came from (for messages).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    point: str = "cg"
    source: str = ""

    def __post_init__(self) -> None:
        arrays = {}
        for name in ("t", "x", "y", "psi"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim != 1:
                raise ParameterError(f"{self.source or 'trajectory'}: {name} must be one-dimensional")
            arrays[name] = arr
            object.__setattr__(self, name, arr)
        sizes = {a.size for a in arrays.values()}
        if len(sizes) != 1:
            raise ParameterError(f"{self.source or 'trajectory'}: t, x, y and psi differ in length")
        if self.point not in ("cg", "mid"):
            raise ParameterError(f"{self.source or 'trajectory'}: point = {self.point!r}: must be cg or mid")


@dataclass(frozen=True)
class Experiment:
    """One experiment: what the robot was told, and what was measured.

    Attributes
    ----------
    scenario : Scenario
        The maneuver (its ``[parameters]`` overrides must not set a free key).
    trajectory : MeasuredTrajectory, optional
        A measured trajectory; its samples inside the scenario's duration (after the initial time
        offset) are fitted.
    metrics : Mapping[str, float], optional
        Measured summary metrics (keys of :data:`FITTABLE_METRICS`).
    name : str
        A label (default: the scenario's name).
    noise : Noise
        Its measurement noise.
    alignment : str
        One of :data:`ALIGNMENTS` (trajectories only).
    time_offset_s : float
        Initial guess of the offset: model time = track time + offset [s].
    max_time_shift_s : float
        The offset is bounded to ``time_offset_s +- max_time_shift_s`` [s].
    metrics_window_s : (float, float), optional
        Window the metrics are measured over in the model's time [s]; default the scenario's
        :meth:`~thunnus.scenarios.Scenario.metrics_window`.
    """

    scenario: Scenario
    trajectory: MeasuredTrajectory | None = None
    metrics: Mapping[str, float] | None = None
    name: str = ""
    noise: Noise = DEFAULT_NOISE
    alignment: str = "time"
    time_offset_s: float = 0.0
    max_time_shift_s: float = 1.0
    metrics_window_s: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        label = self.name or self.scenario.name
        object.__setattr__(self, "name", label)
        if (self.trajectory is None) == (self.metrics is None):
            raise ParameterError(f"experiment {label!r}: give either a trajectory or metrics")
        if self.alignment not in ALIGNMENTS:
            raise ParameterError(f"experiment {label!r}: alignment = {self.alignment!r}: one of {ALIGNMENTS}")
        _finite(f"experiment {label!r}: time_offset_s", self.time_offset_s)
        _positive(f"experiment {label!r}: max_time_shift_s", self.max_time_shift_s)
        if self.metrics is not None:
            if not self.metrics:
                raise ParameterError(f"experiment {label!r}: metrics is empty")
            for key, value in self.metrics.items():
                if key not in FITTABLE_METRICS:
                    raise ParameterError(f"experiment {label!r}: metrics.{key}: not a fittable metric "
                                         f"(one of {', '.join(FITTABLE_METRICS)})")
                _finite(f"experiment {label!r}: metrics.{key}", value)
                if key not in self.noise.metrics:
                    raise ParameterError(f"experiment {label!r}: metric_noise.{key}: missing")
            object.__setattr__(self, "metrics", dict(self.metrics))
        if self.metrics_window_s is not None:
            t0, t1 = (float(v) for v in self.metrics_window_s)
            if not (math.isfinite(t0) and math.isfinite(t1) and 0 <= t0 < t1 <= self.scenario.duration_s):
                raise ParameterError(f"experiment {label!r}: metrics_window_s = {list(self.metrics_window_s)}: "
                                     f"must lie within 0..{self.scenario.duration_s:g} s, start < end")
            object.__setattr__(self, "metrics_window_s", (t0, t1))

    @property
    def n_nuisance(self) -> int:
        """Number of alignment unknowns: 0 (none or metrics), 1 (time) or 4 (rigid)."""
        if self.trajectory is None:
            return 0
        return {"none": 0, "time": 1, "rigid": 4}[self.alignment]


@dataclass(frozen=True)
class FitProblem:
    """What to estimate, from which experiments, starting where.

    Attributes
    ----------
    experiments : tuple of Experiment
        At least one.
    free : tuple of str
        Parameter-set keys to estimate.
    parameters : RobotParameters
        The robot: start values of the free keys and fixed values of all others.
    bounds : Mapping[str, (float, float)]
        Bounds of the free keys; default each key's defensible range in the shipped set.
    model : str, optional
        The named model to fit (``"paper"`` or ``"consistent"``); None: each scenario's own.
    """

    experiments: tuple[Experiment, ...]
    free: tuple[str, ...]
    parameters: RobotParameters
    bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    model: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "experiments", tuple(self.experiments))
        object.__setattr__(self, "free", tuple(self.free))
        if not self.experiments:
            raise ParameterError("fit: no experiments")
        if not self.free:
            raise ParameterError("fit.free: no parameters to estimate")
        if len(set(self.free)) != len(self.free):
            raise ParameterError("fit.free: a key is listed twice")
        known = RobotParameters.model_fields
        ranges = {i.key: i.defensible_range for i in parameter_info()}
        bounds: dict[str, tuple[float, float]] = {}
        for key in self.bounds:
            if key not in self.free:
                raise ParameterError(f"fit.bounds.{key}: not a free parameter")
        for key in self.free:
            if key not in known:
                raise ParameterError(f"fit.free: unknown parameter {key!r}")
            given = self.bounds.get(key, ranges.get(key))
            if given is None:
                raise ParameterError(f"fit.free: parameter {key!r} has no defensible range in the parameter "
                                     f"set; give one in [fit.bounds] ({key} = [low, high])")
            lo, hi = (float(v) for v in given)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ParameterError(f"fit.bounds.{key} = {list(given)}: must be finite with low < high")
            value = getattr(self.parameters, key)
            if not lo <= value <= hi:
                raise ParameterError(f"fit.free: the start value of {key!r} ({value:g}) lies outside its bounds "
                                     f"[{lo:g}, {hi:g}]; set a start value inside them")
            bounds[key] = (lo, hi)
        object.__setattr__(self, "bounds", bounds)
        models = _model_names()
        if self.model is not None and models is not None and self.model not in models:
            raise ParameterError(f"fit.model = {self.model!r}: unknown model (one of {', '.join(models)})")
        names = [e.name for e in self.experiments]
        if len(set(names)) != len(names):
            raise ParameterError("fit: two experiments have the same name; name them")
        for e in self.experiments:
            clash = [k for k in e.scenario.parameter_overrides if k in self.free]
            if clash:
                raise ParameterError(f"experiment {e.name!r}: its scenario's [parameters] sets the free "
                                     f"parameter {clash[0]!r}")

    @property
    def nuisance_names(self) -> list[str]:
        """Names of the alignment unknowns, ``<experiment>.time_offset_s`` etc."""
        names = []
        for e in self.experiments:
            if e.n_nuisance >= 1:
                names.append(f"{e.name}.time_offset_s")
            if e.n_nuisance == 4:
                names += [f"{e.name}.x_offset_m", f"{e.name}.y_offset_m", f"{e.name}.heading_offset_rad"]
        return names

    def parameters_for(self, values: Sequence[float], experiment: Experiment | None = None) -> RobotParameters:
        """The robot with the free keys at ``values`` (and an experiment's scenario overrides)."""
        p = with_overrides(self.parameters, dict(zip(self.free, (float(v) for v in values))),
                           origin="fit")
        if experiment is not None and experiment.scenario.parameter_overrides:
            p = with_overrides(p, experiment.scenario.parameter_overrides,
                               origin=f"{experiment.name}: [parameters]")
        return p


@dataclass(frozen=True)
class ParameterEstimate:
    """One estimated quantity (a free parameter or an alignment unknown).

    Attributes
    ----------
    name : str
        Parameter key or ``<experiment>.<unknown>``.
    value, initial : float
        Estimate and start value.
    standard_error : float
        One standard deviation (``inf`` for a direction the data do not see at all).
    lower, upper : float
        Bounds.
    bound_hit : str or None
        ``"lower"`` or ``"upper"`` when the estimate sits on a bound (its standard error then
        assumes an interior minimum and is not meaningful).
    identifiable : bool
        False when the data cannot determine it (see ``note``).
    note : str
        Why not, or empty.
    """

    name: str
    value: float
    initial: float
    standard_error: float
    lower: float
    upper: float
    bound_hit: str | None
    identifiable: bool
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "initial": self.initial, "standard_error": self.standard_error,
                "relative_standard_error": (self.standard_error / abs(self.value) if self.value else None),
                "bounds": [self.lower, self.upper], "bound_hit": self.bound_hit,
                "identifiable": self.identifiable, "note": self.note}


@dataclass(frozen=True)
class ExperimentFit:
    """An experiment's residuals at the solution, and the fitted run in the measurement's frame.

    Attributes
    ----------
    name, kind : str
        Experiment name; ``"trajectory"`` or ``"metrics"``.
    cost : float
        Half the sum of its squared weighted residuals.
    n_residuals : int
        Number of residuals.
    summary : dict
        Trajectory: RMS position [m] and heading [rad] errors, samples used, alignment; metrics:
        each metric's measured and fitted value, residual and noise.
    measured, fitted : dict of ndarray
        ``t`` (track time), ``x``, ``y``, ``psi`` of the measurement's samples and of the model at the
        same times, in the track's frame (trajectories; empty for metrics).
    curve : dict of ndarray
        The whole fitted run (``t``, ``x``, ``y``, ``psi``) in the track's time and frame (for plots).
    """

    name: str
    kind: str
    cost: float
    n_residuals: int
    summary: dict[str, Any]
    measured: dict[str, np.ndarray] = field(default_factory=dict)
    fitted: dict[str, np.ndarray] = field(default_factory=dict)
    curve: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class FitResult:
    """The outcome of :func:`fit`.

    Attributes
    ----------
    values : dict
        Free key -> estimate.
    standard_errors : dict
        Free key -> standard error (see ``covariance_rule``).
    estimates : tuple of ParameterEstimate
        The free parameters, in ``free`` order.
    alignment : tuple of ParameterEstimate
        The alignment unknowns (time offsets, rigid offsets).
    correlation_names : tuple of str
        Names of the correlation matrix's rows (free keys, then alignment unknowns).
    correlation : ndarray
        Correlation matrix of all estimates (NaN where a variance is infinite).
    cost : float
        ``0.5 * sum(weighted residual^2)`` at the solution.
    n_residuals : int
        Number of residuals.
    reduced_chi_square : float
        ``2 cost / (n_residuals - n_estimates)`` (NaN with no degrees of freedom left).
    covariance_rule : str
        ``"stated noise"`` or ``"scaled by the residual variance"``.
    identifiable : bool
        True when every free parameter is identifiable.
    groups : tuple of dict
        Sets of estimates the data cannot separate, with the combination that is determined.
    notes : tuple of str
        Everything doubtful, one sentence each.
    experiments : tuple of ExperimentFit
        Per-experiment residuals and fitted runs.
    parameters : RobotParameters
        The robot with the estimates in place.
    model : str
        The model fitted.
    success : bool, message : str, n_evaluations : int
        From the optimiser.
    """

    values: dict[str, float]
    standard_errors: dict[str, float]
    estimates: tuple[ParameterEstimate, ...]
    alignment: tuple[ParameterEstimate, ...]
    correlation_names: tuple[str, ...]
    correlation: np.ndarray
    cost: float
    n_residuals: int
    reduced_chi_square: float
    covariance_rule: str
    identifiable: bool
    groups: tuple[dict[str, Any], ...]
    notes: tuple[str, ...]
    experiments: tuple[ExperimentFit, ...]
    parameters: RobotParameters
    model: str
    success: bool
    message: str
    n_evaluations: int

    def to_dict(self) -> dict[str, Any]:
        """``fit.json``: every estimate, the correlation matrix, the residuals per experiment."""
        return {
            "model": self.model,
            "parameters": {e.name: e.to_dict() for e in self.estimates},
            "alignment": {e.name: e.to_dict() for e in self.alignment},
            "correlation": {"names": list(self.correlation_names), "matrix": self.correlation},
            "identifiable": self.identifiable,
            "not_separable": list(self.groups),
            "notes": list(self.notes),
            "cost": self.cost,
            "n_residuals": self.n_residuals,
            "reduced_chi_square": self.reduced_chi_square,
            "covariance_rule": self.covariance_rule,
            "experiments": {e.name: {"kind": e.kind, "cost": e.cost, "n_residuals": e.n_residuals, **e.summary}
                            for e in self.experiments},
            "optimizer": {"success": self.success, "message": self.message,
                          "function_evaluations": self.n_evaluations},
        }

    def summary_line(self) -> str:
        """One line: the estimates, and what the data could not determine."""
        parts = []
        for e in self.estimates:
            text = f"{e.name} = {e.value:.4g} +- {e.standard_error:.2g}"
            if not e.identifiable:
                text += " (not identifiable)"
            elif e.bound_hit:
                text += f" (at its {e.bound_hit} bound)"
            parts.append(text)
        line = "; ".join(parts)
        for g in self.groups:
            line += f"; cannot separate {' and '.join(g['names'])}"
        return line


# ------------------------------------------------------------------------------------------------
# Model evaluation: a batch of parameter vectors -> simulated observables
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Run:
    """The simulated centre of mass and heading with their rates, for Hermite interpolation."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    x_dot: np.ndarray
    y_dot: np.ndarray
    r: np.ndarray
    back: float  # distance from the centre of mass back to the mid-body point [m]


def _with_model(scenario: Scenario, model: str | None) -> Scenario:
    """The scenario with the fit's model, where this thunnus has named models."""
    if model is None:
        return scenario
    if "model" in {f.name for f in dataclasses.fields(Scenario)}:
        return scenario.with_overrides(model=model)
    return scenario


def _model_names() -> tuple[str, ...] | None:
    try:
        from thunnus.models import MODEL_NAMES
    except ImportError:
        return None
    return tuple(MODEL_NAMES)


def _simulation_duration(e: Experiment) -> float:
    """How long to simulate: the scenario, and beyond it as far as a shifted track can reach."""
    if e.trajectory is None:
        return e.scenario.duration_s
    return e.scenario.duration_s + (e.max_time_shift_s if e.n_nuisance else 0.0)


def _run_simulations(jobs: Sequence[tuple[Scenario, RobotParameters]]):
    """Simulate every (scenario, parameters) job. THE call site of the simulator for fitting.

    All jobs (every experiment of every member of a Jacobian) go to one
    :func:`thunnus.batch.simulate_batch` call: the models' compiled right-hand side, one adaptive
    Dormand-Prince integration per member, in parallel threads (closed-loop scenarios run through
    :func:`thunnus.simulation.simulate` inside it).

    Returns
    -------
    results : list of SimulationResult or None
    errors : list of ThunnusError or None
        Why a job failed (it diverged), else None.
    """
    from thunnus.batch import simulate_batch

    batch = simulate_batch([sc for sc, _ in jobs], [p for _, p in jobs], options=_batch_options())
    return list(batch.results), list(batch.errors)


def _batch_options():
    """Tolerances of the batch integrator while fitting: relative 1e-10, absolute 1e-12 per step,
    tighter than its default (1e-8) so that forward differences over relative steps of 1e-5 carry
    under 1e-5 of integration noise (measured: a 12.5 s coast then differs from ``simulate``'s
    DOP853 at 1e-9 by under 1e-8 m and rad, at about 1.3 times the default's cost)."""
    from thunnus.batch import BatchOptions

    return BatchOptions(rtol=1e-10, atol=1e-12)


def simulated_metrics(result, window: tuple[float, float]) -> dict[str, float]:
    """Metrics of a simulated run over ``window`` [s] (the polynomial method of :mod:`thunnus.metrics`)."""
    m = maneuver_metrics(result.t, result.x, result.y, result.psi, body_length_m=result.body_length_m,
                         t_start=window[0], t_end=window[1])
    return m.to_dict()


def simulate_observables(problem: FitProblem, values: np.ndarray) -> list[list[Any]]:
    """Simulate every experiment for each parameter vector of a batch.

    Parameters
    ----------
    problem : FitProblem
        The experiments and the free keys.
    values : ndarray, shape (B, n_free)
        Values of the free keys, one row per member.

    Returns
    -------
    list (B) of lists (one per experiment)
        A trajectory experiment's simulated run (internal ``_Run``), a metrics experiment's
        ``{metric: value}``.

    Raises
    ------
    SimulationError
        A member diverged (the message names the experiment and the values).
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    jobs, keys = [], []
    for b, row in enumerate(values):
        for i, e in enumerate(problem.experiments):
            params = problem.parameters_for(row, e)
            sc = _with_model(e.scenario.with_overrides(parameter_overrides={}), problem.model)
            duration = _simulation_duration(e)
            if duration != sc.duration_s:
                sc = sc.with_overrides(duration_s=duration)
            jobs.append((sc, params))
            keys.append((b, i))
    runs, errors = _run_simulations(jobs)
    for (b, i), error in zip(keys, errors):
        if error is not None:
            raise SimulationError(f"experiment {problem.experiments[i].name!r}: {error} (with "
                                  f"{_describe(problem.free, values[b:b + 1])})")
    out: list[list[Any]] = [[None] * len(problem.experiments) for _ in range(values.shape[0])]
    for (b, i), run, (_, params) in zip(keys, runs, jobs):
        e = problem.experiments[i]
        if e.trajectory is None:
            window = e.metrics_window_s or e.scenario.metrics_window()
            metrics = simulated_metrics(run, window)
            bad = [k for k in e.metrics if not math.isfinite(metrics[k])]
            if bad:
                raise ParameterError(
                    f"experiment {e.name!r}: the simulated {bad[0]} is {metrics[bad[0]]} (no net turn?) with "
                    f"{_describe(problem.free, values[b:b + 1])}; fit a quantity the run defines (e.g. a turning "
                    "rate or heading change)")
            out[b][i] = metrics
        else:
            c, s = np.cos(run.psi), np.sin(run.psi)
            out[b][i] = _Run(run.t, run.x, run.y, run.psi, run.u * c - run.v * s, run.u * s + run.v * c, run.r,
                             0.5 * params.body_length - params.cg_from_nose)
    return out


def _describe(names: Sequence[str], values: np.ndarray) -> str:
    row = values[0] if values.ndim == 2 and values.shape[0] == 1 else None
    if row is None:
        return ", ".join(names)
    return ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, row))


# ------------------------------------------------------------------------------------------------
# Residuals
# ------------------------------------------------------------------------------------------------


def _hermite(t: np.ndarray, f: np.ndarray, df: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation of samples ``f`` with derivatives ``df``; linear extrapolation
    from the first sample before ``t[0]`` (the state held or moving at its initial velocity) and
    from the last after ``t[-1]``."""
    i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.size - 2)
    h = t[i + 1] - t[i]
    s = (tq - t[i]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    out = h00 * f[i] + h10 * h * df[i] + h01 * f[i + 1] + h11 * h * df[i + 1]
    before, after = tq < t[0], tq > t[-1]
    out[before] = f[0] + df[0] * (tq[before] - t[0])
    out[after] = f[-1] + df[-1] * (tq[after] - t[-1])
    return out


def model_point(x: np.ndarray, y: np.ndarray, psi: np.ndarray, back: float, point: str):
    """The tank-frame position of the measured body point given the centre of mass ``x, y`` [m].

    ``"cg"``: the centre of mass itself; ``"mid"``: the mid-body landmark of a track, ``back`` metres
    behind the centre of mass on the straight body's axis (``L/2 - cg_from_nose``; the tail beat
    moves the real landmark by a few millimetres, which the position noise must cover).
    """
    if point == "cg":
        return x, y
    return x - back * np.cos(psi), y - back * np.sin(psi)


def _aligned(run: _Run, e: Experiment, tq_track: np.ndarray, nuisance: np.ndarray):
    """Model positions and heading at track times, transformed into the track's frame."""
    offset = nuisance[0] if e.n_nuisance else e.time_offset_s
    tq = tq_track + offset
    x = _hermite(run.t, run.x, run.x_dot, tq)
    y = _hermite(run.t, run.y, run.y_dot, tq)
    psi = _hermite(run.t, run.psi, run.r, tq)
    px, py = model_point(x, y, psi, run.back, e.trajectory.point)
    if e.n_nuisance == 4:
        dx, dy, dpsi = nuisance[1:4]
        x0, y0 = e.scenario.initial.x, e.scenario.initial.y
        c, s = math.cos(dpsi), math.sin(dpsi)
        px, py = x0 + dx + c * (px - x0) - s * (py - y0), y0 + dy + s * (px - x0) + c * (py - y0)
        psi = psi + dpsi
    return px, py, psi


def _track_samples(e: Experiment) -> np.ndarray:
    """Indices of the track samples fitted: finite, and within the scenario at the initial offset."""
    tr = e.trajectory
    tm = tr.t + e.time_offset_s
    ok = np.isfinite(tr.t) & np.isfinite(tr.x) & np.isfinite(tr.y) & np.isfinite(tr.psi)
    with np.errstate(invalid="ignore"):
        ok &= (tm >= 0.0) & (tm <= e.scenario.duration_s)
    return np.flatnonzero(ok)


def _experiment_residuals(e: Experiment, observed: Any, nuisance: np.ndarray, index: np.ndarray | None):
    if e.trajectory is None:
        return np.array([(observed[k] - v) / e.noise.metrics[k] for k, v in e.metrics.items()])
    tr = e.trajectory
    px, py, psi = _aligned(observed, e, tr.t[index], nuisance)
    return np.concatenate([(px - tr.x[index]) / e.noise.position_m, (py - tr.y[index]) / e.noise.position_m,
                           np.asarray(wrap_angle(psi - tr.psi[index])) / e.noise.heading_rad])


class _Objective:
    """Residuals and Jacobian of a problem over ``z = (free values, alignment unknowns)``."""

    def __init__(self, problem: FitProblem):
        self.problem = problem
        self.n_free = len(problem.free)
        self.index = [(_track_samples(e) if e.trajectory is not None else None) for e in problem.experiments]
        for e, idx in zip(problem.experiments, self.index):
            if idx is not None and idx.size < MIN_TRACK_SAMPLES:
                raise ParameterError(
                    f"experiment {e.name!r} ({e.trajectory.source or 'track'}): {idx.size} valid samples (of "
                    f"{e.trajectory.t.size}) within "
                    f"the scenario's 0..{e.scenario.duration_s:g} s (time offset {e.time_offset_s:g} s); need at "
                    f"least {MIN_TRACK_SAMPLES}")
        self.slices, start = [], self.n_free
        for e in problem.experiments:
            self.slices.append(slice(start, start + e.n_nuisance))
            start += e.n_nuisance
        self.n = start
        self._cache: tuple[bytes, list[Any]] | None = None
        self.evaluations = 0

    def observables(self, values: np.ndarray) -> list[Any]:
        key = np.asarray(values, float).tobytes()
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, simulate_observables(self.problem, values[None, :])[0])
            self.evaluations += 1
        return self._cache[1]

    def residuals_from(self, observed: list[Any], z: np.ndarray) -> list[np.ndarray]:
        return [_experiment_residuals(e, obs, z[sl], idx)
                for e, obs, sl, idx in zip(self.problem.experiments, observed, self.slices, self.index)]

    def __call__(self, z: np.ndarray) -> np.ndarray:
        return np.concatenate(self.residuals_from(self.observables(z[: self.n_free]), z))

    def jacobian(self, z: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 relative_step: float = _FD_STEP) -> np.ndarray:
        n_free = self.n_free
        base_obs = self.observables(z[:n_free])
        r0 = np.concatenate(self.residuals_from(base_obs, z))
        J = np.empty((r0.size, self.n))
        # free parameters: one batch of perturbed members, forward differences into the interior
        steps = relative_step * np.maximum(np.abs(z[:n_free]), 0.01 * (upper[:n_free] - lower[:n_free]))
        steps = np.where(z[:n_free] + steps > upper[:n_free], -steps, steps)
        batch = np.repeat(z[None, :n_free], n_free, axis=0) + np.diag(steps)
        members = simulate_observables(self.problem, batch)
        self.evaluations += n_free
        for j, obs in enumerate(members):
            J[:, j] = (np.concatenate(self.residuals_from(obs, z)) - r0) / steps[j]
        # alignment unknowns: central differences on the same runs (no simulation)
        for j in range(n_free, self.n):
            h = 1e-6  # s, m or rad: the residuals are smooth in these
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            J[:, j] = (np.concatenate(self.residuals_from(base_obs, zp))
                       - np.concatenate(self.residuals_from(base_obs, zm))) / (2 * h)
        return J


# ------------------------------------------------------------------------------------------------
# The fit
# ------------------------------------------------------------------------------------------------


def _initial_alignment(problem: FitProblem, objective: _Objective, z: np.ndarray) -> None:
    """Start values of the alignment unknowns: the offset guesses, and a rigid offset that puts the
    model's first fitted sample on the track's."""
    observed = objective.observables(z[: objective.n_free])
    for e, obs, sl, idx in zip(problem.experiments, observed, objective.slices, objective.index):
        if e.n_nuisance == 0:
            continue
        z[sl.start] = e.time_offset_s
        if e.n_nuisance == 4:
            tr, k = e.trajectory, idx[:1]
            px, py, psi = _aligned(obs, e, tr.t[k], np.array([e.time_offset_s, 0.0, 0.0, 0.0]))
            dpsi = float(wrap_angle(tr.psi[k][0] - psi[0]))
            x0, y0 = e.scenario.initial.x, e.scenario.initial.y
            c, s = math.cos(dpsi), math.sin(dpsi)
            z[sl.start + 1] = tr.x[k][0] - (x0 + c * (px[0] - x0) - s * (py[0] - y0))
            z[sl.start + 2] = tr.y[k][0] - (y0 + s * (px[0] - x0) + c * (py[0] - y0))
            z[sl.start + 3] = dpsi


def _bounds(problem: FitProblem, z0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lo, hi, scale = [], [], []
    for key in problem.free:
        a, b = problem.bounds[key]
        lo.append(a)
        hi.append(b)
        scale.append(b - a)
    k = len(problem.free)
    for e in problem.experiments:
        if e.n_nuisance:
            lo.append(e.time_offset_s - e.max_time_shift_s)
            hi.append(e.time_offset_s + e.max_time_shift_s)
            scale.append(0.1)
            k += 1
        if e.n_nuisance == 4:
            lo += [z0[k] - 10.0, z0[k + 1] - 10.0, z0[k + 2] - math.pi]
            hi += [z0[k] + 10.0, z0[k + 1] + 10.0, z0[k + 2] + math.pi]
            scale += [0.01, 0.01, 0.02]
            k += 3
    return np.array(lo), np.array(hi), np.array(scale)


def fit(problem: FitProblem, *, max_evaluations: int = 60) -> FitResult:
    """Estimate the free parameters (and the alignments) of ``problem``.

    Parameters
    ----------
    problem : FitProblem
        Experiments, free keys, bounds, start values.
    max_evaluations : int
        Most iterations of the optimiser (each costs one run per experiment plus one per free key for
        the Jacobian).

    Returns
    -------
    FitResult

    Raises
    ------
    ParameterError
        A track with too few samples in its scenario's window.
    SimulationError
        A scenario diverges at the start values or at a trial point (narrow the bounds).
    """
    notes: list[str] = []
    model = problem.model or ", ".join(sorted({str(getattr(e.scenario, "model", "paper"))
                                                for e in problem.experiments}))
    if problem.model is not None and _model_names() is None:
        notes.append(f"model {problem.model!r} requested, but this thunnus has a single model (the "
                     "paper's equations); that model was fitted")
        model = "paper (the only model available)"
    objective = _Objective(problem)
    z0 = np.zeros(objective.n)
    z0[: objective.n_free] = [getattr(problem.parameters, k) for k in problem.free]
    _initial_alignment(problem, objective, z0)
    lower, upper, scale = _bounds(problem, z0)
    z0 = np.clip(z0, lower, upper)
    solution = least_squares(objective, z0, jac=lambda z: objective.jacobian(z, lower, upper),
                             bounds=(lower, upper), x_scale=scale, method="trf", max_nfev=max_evaluations,
                             xtol=1e-10, ftol=1e-10, gtol=1e-10)
    z = solution.x
    if not solution.success:
        notes.append(f"the optimiser stopped before converging ({solution.message.strip()})")
    J = solution.jac  # our finite-difference Jacobian at the solution (no robust loss: unmodified)
    rough = _roughness(J[:, : objective.n_free],
                       objective.jacobian(z, lower, upper, _FD_CHECK_STEP)[:, : objective.n_free])
    residuals = objective(z)
    return _result(problem, objective, z, z0, lower, upper, residuals, J, solution, model, notes, rough)


def _roughness(fine: np.ndarray, coarse: np.ndarray) -> dict[int, float]:
    """Free parameters whose finite-difference derivatives over relative steps of 1e-5 and 1e-3
    disagree by more than :data:`_FD_CHECK_LIMIT` (a kink or jump in the model's response, for
    example a metric's discrete choice): column index -> relative disagreement."""
    norms = np.maximum(np.linalg.norm(fine, axis=0), np.linalg.norm(coarse, axis=0))
    scale = norms.max() if norms.size else 0.0
    out = {}
    for j in range(fine.shape[1]):
        if norms[j] > 1e-6 * scale and norms[j] > 0:
            d = float(np.linalg.norm(fine[:, j] - coarse[:, j]) / norms[j])
            if d > _FD_CHECK_LIMIT:
                out[j] = d
    return out


def _covariance(J: np.ndarray, scale: np.ndarray):
    """``(J^T J)^-1`` by SVD of the column-scaled Jacobian ``J * scale``.

    Directions whose singular value is below :data:`SINGULAR_LIMIT` times the largest are directions
    the data do not see: the estimates with a component along them get infinite variance.

    Returns
    -------
    cov : ndarray
        Covariance in the parameters' units (infinite diagonal where unseen).
    pinv : ndarray
        Pseudo-inverse of ``Js^T Js`` over the seen directions (scaled coordinates).
    blind : ndarray, shape (k, n)
        The unseen directions (scaled coordinates, unit vectors).
    """
    Js = J * scale
    _, s, vt = np.linalg.svd(Js, full_matrices=False)
    seen = s > SINGULAR_LIMIT * s[0] if s.size and s[0] > 0 else np.zeros(s.size, bool)
    inv = np.where(seen, 1.0 / np.where(seen, s, 1.0) ** 2, 0.0)
    pinv = (vt.T * inv) @ vt
    blind = vt[~seen]
    var_s = np.diag(pinv).copy()
    if blind.size:
        var_s[np.any(np.abs(blind) > 1e-3, axis=0)] = np.inf
    cov = pinv * np.outer(scale, scale)
    np.fill_diagonal(cov, var_s * scale**2)
    return cov, pinv, blind


def _result(problem, objective, z, z0, lower, upper, residuals, J, solution, model, notes, rough) -> FitResult:
    n_free, n = objective.n_free, objective.n
    names = list(problem.free) + problem.nuisance_names
    m = residuals.size
    cost = 0.5 * float(residuals @ residuals)
    dof = m - n
    chi2 = 2.0 * cost / dof if dof > 0 else math.nan
    stated = all(e.noise.stated for e in problem.experiments)
    rule = "stated noise" if stated else "scaled by the residual variance"
    factor = 1.0 if stated else (chi2 if dof > 0 else math.nan)
    if not math.isfinite(factor):
        notes.append(f"{m} residuals for {n} unknowns leave no degrees of freedom to estimate the noise, and "
                     "not every noise level was stated: no standard errors (state the noise)")
    if not stated and dof > 0 and chi2 > 25.0:
        notes.append(f"the residuals are {math.sqrt(chi2):.2g} times the default noise levels: the model does not "
                     "fit these data well (state the noise to weigh the experiments properly)")
    if stated and dof > 0 and chi2 > 4.0:
        notes.append(f"the reduced chi-square is {chi2:.3g}: the model does not fit within the stated noise, so "
                     "the standard errors (from the stated noise) are too small by about a factor "
                     f"{math.sqrt(chi2):.2g}")
    col_scale = np.where(np.abs(z) > 0, np.abs(z), upper - lower)
    col_scale[n_free:] = 1.0
    cov, pinv, blind = _covariance(J, col_scale)
    var0 = np.diag(cov)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.sqrt(np.outer(var0, var0))  # the correlation does not depend on the noise scale
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, [1.0 if math.isfinite(v) else math.nan for v in var0])
    if math.isfinite(factor):
        cov, pinv = cov * factor, pinv * factor
    else:
        cov, pinv = np.where(np.isinf(cov), cov, np.nan), np.full_like(pinv, np.nan)
    var = np.diag(cov)
    se = np.sqrt(np.where(var >= 0, var, np.nan))

    # identifiability: strong correlations, unseen directions, huge relative errors
    flagged: dict[int, list[str]] = {i: [] for i in range(n)}
    groups: list[dict[str, Any]] = []
    for i in range(n_free):
        for j in range(i + 1, n):
            c = corr[i, j]
            if math.isfinite(c) and abs(c) > CORRELATION_LIMIT:
                groups.append(_group(names, i, j, c, z, cov))
                flagged[i].append(f"correlation {c:+.3f} with {names[j]}")
                flagged[j].append(f"correlation {c:+.3f} with {names[i]}")
    for v in blind:
        involved = [i for i in range(n) if abs(v[i]) > 0.1]
        groups.append(_blind_group(names, involved, v, z, pinv))
        for i in involved:
            flagged[i].append("the data do not constrain it (a direction of zero sensitivity: "
                              + ", ".join(names[k] for k in involved) + ")")
    for i in range(n_free):
        if math.isfinite(se[i]) and z[i] != 0 and se[i] / abs(z[i]) > RELATIVE_ERROR_LIMIT:
            flagged[i].append(f"standard error {100 * se[i] / abs(z[i]):.0f} % of the value")
        if i in rough:
            flagged[i].append(f"the model does not respond smoothly to it here (derivatives over relative "
                              f"steps of 1e-5 and 1e-3 differ by {100 * rough[i]:.0f} %), so its standard error "
                              "is unreliable")
        if np.isinf(se[i]) and not flagged[i]:
            flagged[i].append("no finite standard error")

    tol = 1e-6 * (upper - lower)
    estimates = []
    for i in range(n):
        hit = "lower" if z[i] - lower[i] <= tol[i] else "upper" if upper[i] - z[i] <= tol[i] else None
        note = "; ".join(flagged[i])
        if hit and i < n_free:
            notes.append(f"{names[i]} ended on its {hit} bound ({z[i]:.6g}): the best value may lie outside "
                         "the bounds and its standard error is not meaningful")
        estimates.append(ParameterEstimate(names[i], float(z[i]), float(z0[i]), float(se[i]), float(lower[i]),
                                           float(upper[i]), hit, not flagged[i], note))
    for est in estimates[:n_free]:
        if not est.identifiable:
            notes.append(f"{est.name} is not identifiable from these experiments: {est.note}")
    params = problem.parameters_for(z[:n_free])
    fits = _experiment_fits(problem, objective, z)
    return FitResult(
        values={k: float(v) for k, v in zip(problem.free, z[:n_free])},
        standard_errors={k: float(v) for k, v in zip(problem.free, se[:n_free])},
        estimates=tuple(estimates[:n_free]), alignment=tuple(estimates[n_free:]),
        correlation_names=tuple(names), correlation=corr, cost=cost, n_residuals=m, reduced_chi_square=chi2,
        covariance_rule=rule, identifiable=all(e.identifiable for e in estimates[:n_free]),
        groups=tuple(groups), notes=tuple(notes), experiments=fits, parameters=params, model=model,
        success=bool(solution.success), message=str(solution.message), n_evaluations=objective.evaluations,
    )


def _group(names: list[str], i: int, j: int, c: float, z: np.ndarray, cov: np.ndarray) -> dict[str, Any]:
    """A pair the data cannot separate, and the power-law combination of the two that they do fix."""
    out: dict[str, Any] = {"names": [names[i], names[j]], "correlation": float(c)}
    if z[i] > 0 and z[j] > 0 and np.all(np.isfinite(cov[np.ix_([i, j], [i, j])])):
        # covariance of the logarithms; the well-determined direction is the minor eigenvector
        cl = cov[np.ix_([i, j], [i, j])] / np.outer(z[[i, j]], z[[i, j]])
        w, v = np.linalg.eigh(cl)
        a = v[:, 0] / v[0, 0]
        rel = math.sqrt(max(w[0], 0.0)) / abs(v[0, 0])
        out["determined"] = f"{names[i]} * {names[j]}^{a[1]:.3g}"
        out["determined_value"] = float(z[i] * z[j] ** a[1])
        out["determined_relative_standard_error"] = rel
    return out


def _blind_group(names: list[str], involved: list[int], v: np.ndarray, z: np.ndarray,
                 pinv: np.ndarray) -> dict[str, Any]:
    """Estimates along a direction the data do not see. For two of them, the power law they fix.

    ``v`` is in relative (logarithmic) units for the free parameters, so moving along it leaves
    ``z_i * z_j^a`` with ``a = -v_i / v_j`` unchanged: that combination is what the data determine."""
    out: dict[str, Any] = {"names": [names[i] for i in involved], "correlation": None}
    if len(involved) == 2 and all(z[i] > 0 for i in involved):
        i, j = involved
        a = np.zeros(v.size)
        a[i], a[j] = 1.0, -v[i] / v[j]
        out["determined"] = f"{names[i]} * {names[j]}^{a[j]:.3g}"
        out["determined_value"] = float(z[i] * z[j] ** a[j])
        out["determined_relative_standard_error"] = float(math.sqrt(max(a @ pinv @ a, 0.0)))
    return out


def _experiment_fits(problem: FitProblem, objective: _Objective, z: np.ndarray) -> tuple[ExperimentFit, ...]:
    observed = objective.observables(z[: objective.n_free])
    out = []
    for e, obs, sl, idx, r in zip(problem.experiments, observed, objective.slices, objective.index,
                                  objective.residuals_from(observed, z)):
        cost = 0.5 * float(r @ r)
        if e.trajectory is None:
            summary = {"metrics": {k: {"measured": v, "fitted": obs[k], "residual": obs[k] - v,
                                       "noise": e.noise.metrics[k]} for k, v in e.metrics.items()}}
            out.append(ExperimentFit(e.name, "metrics", cost, r.size, summary))
            continue
        tr = e.trajectory
        nuisance = z[sl]
        px, py, psi = _aligned(obs, e, tr.t[idx], nuisance)
        err = np.hypot(px - tr.x[idx], py - tr.y[idx])
        herr = np.asarray(wrap_angle(psi - tr.psi[idx]))
        offset = float(nuisance[0]) if e.n_nuisance else e.time_offset_s
        summary = {"samples": int(idx.size), "point": tr.point, "alignment": e.alignment,
                   "time_offset_s": offset, "rms_position_error_m": float(np.sqrt(np.mean(err**2))),
                   "max_position_error_m": float(np.max(err)),
                   "rms_heading_error_rad": float(np.sqrt(np.mean(herr**2))),
                   "position_noise_m": e.noise.position_m, "heading_noise_rad": e.noise.heading_rad}
        if e.n_nuisance == 4:
            summary.update({"x_offset_m": float(nuisance[1]), "y_offset_m": float(nuisance[2]),
                            "heading_offset_rad": float(nuisance[3])})
        t_curve = obs.t[obs.t <= e.scenario.duration_s] - offset
        cx, cy, cpsi = _aligned(obs, e, t_curve, nuisance)
        out.append(ExperimentFit(
            e.name, "trajectory", cost, r.size, summary,
            measured={"t": tr.t[idx], "x": tr.x[idx], "y": tr.y[idx], "psi": tr.psi[idx]},
            fitted={"t": tr.t[idx], "x": px, "y": py, "psi": psi},
            curve={"t": t_curve, "x": cx, "y": cy, "psi": cpsi}))
    return tuple(out)

