"""Volume, areas and inertia of the body outline, and the two plates of eq. (5), by integrals along its length.

The geometric measures of a :class:`~thunnus.hydro.outline.BodyOutline`: the displaced volume, the
wetted area (the reference area of the surge drag coefficient ``Cdx``), the side silhouette
(presented) area (that of ``Cdy``) and parts of it, the top-view (planform) area, the yaw inertia of
a uniform solid filling the outline, and the side silhouette split at the centre of mass into the two
plates of the paper's yaw drag moment, eq. (5). The shipped parameters ``wetted_area`` and
``presented_area`` are estimated from these measures of the shipped outline (``docs/parameters.md``).
The wetted area takes each section's perimeter from Ramanujan's second approximation
(:func:`ellipse_perimeter`). The added masses, which use the same quadrature, are in
:mod:`thunnus.hydro.strip_theory`; the formulas, their assumptions and their values on the shipped
outline against the paper's Table I are in ``docs/hydro-geometry.md``.

Conventions
-----------
* SI units throughout.
* ``x`` is the distance from the nose [m] (the outline's coordinate). Moments are taken about the
  centre of mass with the lever arm ``xi = cg_from_nose_m - x`` [m], **positive forward** of the
  centre of mass (the SNAME body ``x`` axis points forward).
* Every cross-section is an ellipse of height ``depth`` and breadth ``width``.
* An invalid argument raises a :class:`~thunnus.errors.ParameterError` that names it; the message
  starts with ``strip theory:``, as the added masses' do (they share these checks).

Integration
-----------
Between its stations the outline is linear (as :meth:`BodyOutline.at` interpolates it). Every
integral here, and every added-mass integral of :mod:`thunnus.hydro.strip_theory`, is taken over
that piecewise-linear outline with 3-point Gauss-Legendre quadrature on each segment, split at the
integration limits (one helper here places the nodes for both). The integrands of the volume, areas
and inertia are polynomials of degree <= 4 in ``x`` on a segment, so these integrals are exact for
the piecewise-linear outline; only the wetted area (a square root) is approximate, and its
quadrature error is far below that of its perimeter formula.

This module does no I/O; its functions take a :class:`~thunnus.hydro.outline.BodyOutline` (or any
object with ``x_m``, ``depth_m`` and ``width_m`` arrays) or plain arrays and floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from thunnus.errors import ParameterError

__all__ = [
    "OutlineLike",
    "displaced_volume",
    "ellipse_perimeter",
    "planform_area",
    "plate_split",
    "presented_area",
    "rigid_body_yaw_inertia",
    "side_area_aft_of",
    "side_area_between",
    "wetted_area",
]


class OutlineLike(Protocol):
    """Anything with the three outline arrays (see :class:`thunnus.hydro.outline.BodyOutline`)."""

    x_m: NDArray[np.float64]
    depth_m: NDArray[np.float64]
    width_m: NDArray[np.float64]


_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(3)


@dataclass(frozen=True)
class _Stations:
    """Quadrature nodes over part of the outline, with the interpolated geometry at each node."""

    x: NDArray[np.float64]  # node positions from the nose [m]
    weight: NDArray[np.float64]  # quadrature weights [m]
    depth: NDArray[np.float64]  # depth at the node [m]
    width: NDArray[np.float64]  # width at the node [m]
    depth_slope: NDArray[np.float64]  # d(depth)/dx on the node's segment [-]
    width_slope: NDArray[np.float64]  # d(width)/dx on the node's segment [-]


def _stations(outline: OutlineLike, lo: float | None = None, hi: float | None = None) -> _Stations:
    """Gauss-Legendre nodes (3 per segment) on the piecewise-linear outline between ``lo`` and ``hi``."""
    x_m = np.asarray(outline.x_m, dtype=float)
    depth_m = np.asarray(outline.depth_m, dtype=float)
    width_m = np.asarray(outline.width_m, dtype=float)
    lo = float(x_m[0]) if lo is None else max(float(lo), float(x_m[0]))
    hi = float(x_m[-1]) if hi is None else min(float(hi), float(x_m[-1]))
    if hi <= lo:
        empty = np.zeros(0)
        return _Stations(empty, empty, empty, empty, empty, empty)
    inner = x_m[(x_m > lo) & (x_m < hi)]
    breaks = np.concatenate(([lo], inner, [hi]))
    left = breaks[:-1, None]
    half = 0.5 * np.diff(breaks)[:, None]
    x = (left + half * (1.0 + _GL_NODES)).ravel()
    weight = (half * _GL_WEIGHTS).ravel()
    segment = np.clip(np.searchsorted(x_m, x, side="right") - 1, 0, x_m.size - 2)
    dx = np.diff(x_m)
    return _Stations(
        x=x,
        weight=weight,
        depth=np.interp(x, x_m, depth_m),
        width=np.interp(x, x_m, width_m),
        depth_slope=(np.diff(depth_m) / dx)[segment],
        width_slope=(np.diff(width_m) / dx)[segment],
    )


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(f"strip theory: {name} must be a positive finite number, got {value!r}")
    return value


def _check_cg(outline: OutlineLike, cg_from_nose_m: float) -> float:
    cg = float(cg_from_nose_m)
    length = float(outline.x_m[-1])
    if not math.isfinite(cg) or not 0.0 < cg < length:
        raise ParameterError(
            f"strip theory: cg_from_nose_m must lie inside the body (0, {length:.6g}) m, got {cg!r}"
        )
    return cg


# --------------------------------------------------------------------------------------------------
# the section's perimeter


def ellipse_perimeter(a: ArrayLike, b: ArrayLike) -> Any:
    """Perimeter of ellipses with semi-axes ``a`` and ``b`` (Ramanujan's second approximation).

    ``P = pi (a + b) (1 + 3 h / (10 + sqrt(4 - 3 h)))`` with ``h = ((a - b) / (a + b))^2``. The
    relative error is below 4e-4 for every aspect ratio (it is largest for the flat ellipse, where
    it gives ``3.9984 a`` instead of ``4 a``) and vanishes for the circle.

    Parameters
    ----------
    a, b : float or array_like
        Semi-axes [m], >= 0.

    Returns
    -------
    float or ndarray
        Perimeter [m].
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    total = a + b
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.where(total > 0.0, ((a - b) / np.where(total > 0.0, total, 1.0)) ** 2, 0.0)
    return np.pi * total * (1.0 + 3.0 * h / (10.0 + np.sqrt(4.0 - 3.0 * h)))


# --------------------------------------------------------------------------------------------------
# volume, areas and inertia


def displaced_volume(outline: OutlineLike) -> float:
    """Displaced volume of the elliptic-section body, ``V = int pi/4 depth width dx``.

    Parameters
    ----------
    outline : BodyOutline

    Returns
    -------
    float
        Volume [m^3].
    """
    s = _stations(outline)
    return float(np.sum(s.weight * 0.25 * np.pi * s.depth * s.width))


def wetted_area(outline: OutlineLike) -> float:
    """Wetted surface of the elliptic-section body, for the surge drag coefficient ``Cdx``.

    ``S = int P(x) sqrt(1 + (dr/dx)^2) dx + end faces``, where ``P`` is the perimeter of the
    section's ellipse (semi-axes ``depth/2`` and ``width/2``; :func:`ellipse_perimeter`,
    Ramanujan), ``r = (depth + width) / 4`` is the section's mean radius and ``dr/dx`` its slope on
    the outline segment. The end faces ``pi/4 depth width`` at the nose and the tail tip count only
    where the outline ends bluntly (a thick trailing edge).

    Notes
    -----
    The slope correction is exact for a body of revolution (a sphere gives ``4 pi R^2`` to the
    quadrature error). For a thin section (the caudal fin) ``P -> 2 depth``, both faces, as it
    should; the mean-radius slope correction then overstates the fin's faces, which are flat, by
    ``sqrt(1 + (depth'/4)^2) - 1``. On the default outline that is about 4 % of the fin's faces; against
    a direct surface integral around each section the result is 0.1 % high on the body and 0.8 % high
    in total (``docs/hydro-geometry.md``).

    Parameters
    ----------
    outline : BodyOutline

    Returns
    -------
    float
        Wetted area [m^2].
    """
    s = _stations(outline)
    perimeter = ellipse_perimeter(0.5 * s.depth, 0.5 * s.width)
    slope = 0.25 * (s.depth_slope + s.width_slope)
    lateral = float(np.sum(s.weight * perimeter * np.sqrt(1.0 + slope**2)))
    depth = np.asarray(outline.depth_m, dtype=float)
    width = np.asarray(outline.width_m, dtype=float)
    ends = 0.25 * np.pi * (depth[0] * width[0] + depth[-1] * width[-1])
    return lateral + float(ends)


def side_area_between(outline: OutlineLike, x_from_m: float, x_to_m: float) -> float:
    """Side (lateral) silhouette area between two stations, ``int_{x_from}^{x_to} depth dx``.

    Parameters
    ----------
    outline : BodyOutline
    x_from_m, x_to_m : float
        Distances from the nose [m]; clipped to the body. Zero if ``x_to_m <= x_from_m``.

    Returns
    -------
    float
        Area [m^2].
    """
    s = _stations(outline, x_from_m, x_to_m)
    return float(np.sum(s.weight * s.depth))


def presented_area(outline: OutlineLike) -> float:
    """Side silhouette area ``int depth dx``, the presented area of the sway drag coefficient ``Cdy``.

    Parameters
    ----------
    outline : BodyOutline

    Returns
    -------
    float
        Area [m^2].
    """
    return side_area_between(outline, float(outline.x_m[0]), float(outline.x_m[-1]))


def planform_area(outline: OutlineLike) -> float:
    """Top-view silhouette area ``int width dx`` (what an overhead camera sees).

    Parameters
    ----------
    outline : BodyOutline

    Returns
    -------
    float
        Area [m^2].
    """
    s = _stations(outline)
    return float(np.sum(s.weight * s.width))


def side_area_aft_of(outline: OutlineLike, x_from_nose_m: float) -> float:
    """Side area from a station to the tail tip, ``int_x^L depth dx``.

    Used for the deflected part of the tail in the coasted turn (aft of the actuation point).

    Parameters
    ----------
    outline : BodyOutline
    x_from_nose_m : float
        Station, distance from the nose [m], within ``[0, length]``.

    Returns
    -------
    float
        Area [m^2].

    Raises
    ------
    ParameterError
        If the station is outside the body.
    """
    x = float(x_from_nose_m)
    length = float(outline.x_m[-1])
    if not math.isfinite(x) or not 0.0 <= x <= length:
        raise ParameterError(f"strip theory: x_from_nose_m must lie in [0, {length:.6g}] m, got {x!r}")
    return side_area_between(outline, x, length)


def plate_split(outline: OutlineLike, cg_from_nose_m: float) -> tuple[float, float, float, float]:
    """The two flat plates of the paper's yaw drag moment, eq. (5), joined at the centre of mass.

    Parameters
    ----------
    outline : BodyOutline
    cg_from_nose_m : float
        Centre of mass, distance from the nose [m], inside ``(0, length)``.

    Returns
    -------
    D1 : float
        Distance from the centre of mass to the nose [m].
    A1 : float
        Side area forward of the centre of mass [m^2].
    D2 : float
        Distance from the centre of mass to the tail tip [m].
    A2 : float
        Side area aft of the centre of mass [m^2].

    Raises
    ------
    ParameterError
        If ``cg_from_nose_m`` is outside the body.
    """
    cg = _check_cg(outline, cg_from_nose_m)
    length = float(outline.x_m[-1])
    return (
        cg,
        side_area_between(outline, 0.0, cg),
        length - cg,
        side_area_between(outline, cg, length),
    )


def rigid_body_yaw_inertia(outline: OutlineLike, cg_from_nose_m: float, density: float) -> float:
    """Yaw moment of inertia of a solid of uniform density filling the outline, about the centre of mass.

    ``Izz = int density (pi/4 depth width) (xi^2 + width^2 / 16) dx``. The first term is the strips'
    parallel-axis part; the second is each elliptic strip's own moment about the vertical axis
    (``b^2 / 4`` per unit area with the half-width ``b = width / 2``), a few per cent of the total
    for a fish-like body. With it the integral is exact for an ellipsoid (a sphere gives
    ``2/5 M R^2``).

    Parameters
    ----------
    outline : BodyOutline
    cg_from_nose_m : float
        Axis position, distance from the nose [m], inside ``(0, length)``.
    density : float
        Body density [kg/m^3].

    Returns
    -------
    float
        Moment of inertia [kg m^2].

    Raises
    ------
    ParameterError
        If ``cg_from_nose_m`` is outside the body or ``density`` is not positive.
    """
    density = _positive(density, "density")
    cg = _check_cg(outline, cg_from_nose_m)
    s = _stations(outline)
    section = 0.25 * np.pi * s.depth * s.width
    xi = cg - s.x
    return float(np.sum(s.weight * density * section * (xi**2 + s.width**2 / 16.0)))
