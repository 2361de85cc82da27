"""The metrics of one sweep point: exactly those ``thunnus simulate`` writes to ``metrics.json``.

One function, :func:`point_metrics`, maps a simulated run to its metric columns by calling the
single-run path's measurement (:func:`thunnus.reproduce.measure`); nothing is re-derived here.
"""

from __future__ import annotations

import math

from thunnus.metrics import METRIC_KEYS

__all__ = ["METRIC_COLUMNS", "STATUS_CODES", "point_metrics"]

#: Metric columns of a results table, in order: the keys of ``metrics.json``.
METRIC_COLUMNS: tuple[str, ...] = (*METRIC_KEYS, "n_samples", "polynomial_degree")

#: ``status`` column values: 0 computed, 1 the simulation failed (diverged), 2 the point's values are
#: invalid for the model (for example a tail angle beyond ``max_tail_deflection``), 3 measuring failed.
STATUS_CODES = {"ok": 0, "simulation_failed": 1, "invalid_point": 2, "metrics_failed": 3}


def point_metrics(result, scenario) -> dict[str, float]:
    """The metric columns of one simulated run (``metrics.json``'s values, as floats)."""
    from thunnus.reproduce import measure

    values = measure(result, scenario).to_dict()
    return {key: float(values[key]) for key in METRIC_COLUMNS}


def empty_metrics() -> dict[str, float]:
    """NaN in every metric column (a point that could not be computed)."""
    return dict.fromkeys(METRIC_COLUMNS, math.nan)
