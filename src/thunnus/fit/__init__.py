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

import numpy as np
from scipy.optimize import least_squares

from thunnus.fit.evaluation import (
    _bounds,
    _initial_alignment,
    _Objective,
    model_point,
    simulate_observables,
    simulated_metrics,
)
from thunnus.fit.experiments import (
    _FD_CHECK_STEP,
    ALIGNMENTS,
    CORRELATION_LIMIT,
    DEFAULT_METRIC_NOISE,
    DEFAULT_NOISE,
    FITTABLE_METRICS,
    METRICS_METHODS,
    MIN_TRACK_SAMPLES,
    RELATIVE_ERROR_LIMIT,
    SINGULAR_LIMIT,
    Experiment,
    FitProblem,
    MeasuredTrajectory,
    Noise,
)
from thunnus.fit.results import ExperimentFit, FitResult, ParameterEstimate, _result, _roughness

__all__ = [
    "ALIGNMENTS",
    "CORRELATION_LIMIT",
    "DEFAULT_METRIC_NOISE",
    "DEFAULT_NOISE",
    "Experiment",
    "ExperimentFit",
    "FITTABLE_METRICS",
    "FitProblem",
    "FitResult",
    "METRICS_METHODS",
    "MIN_TRACK_SAMPLES",
    "MeasuredTrajectory",
    "Noise",
    "ParameterEstimate",
    "RELATIVE_ERROR_LIMIT",
    "SINGULAR_LIMIT",
    "fit",
    "model_point",
    "simulate_observables",
    "simulated_metrics",
]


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
    model = problem.model or ", ".join(sorted({e.scenario.model for e in problem.experiments}))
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
