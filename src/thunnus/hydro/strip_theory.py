"""Added mass, volume, areas and inertia of the body outline by strip theory.

Paper section III.B ("strip theory was used to compute the added mass values"), Newman (1977),
*Marine Hydrodynamics*, ch. 4 (strip theory of slender bodies). The body is cut into thin strips
normal to its axis; each strip is a 2-D section whose hydrodynamic and geometric properties are
integrated along the length.

Conventions
-----------
* SI units throughout; ``rho`` is the water density [kg/m^3].
* ``x`` is the distance from the nose [m] (the outline's coordinate). Moments are taken about the
  centre of mass with the lever arm ``xi = cg_from_nose_m - x`` [m], **positive forward** of the
  centre of mass (the SNAME body ``x`` axis points forward). A body with more lateral area aft of
  its centre of mass therefore has a negative ``m26``, as in the paper's Table I.
* Every cross-section is an ellipse of height ``depth`` and breadth ``width``.

Integration
-----------
Between its stations the outline is linear (as :meth:`BodyOutline.at` interpolates it). Every
integral here is taken over that piecewise-linear outline with 3-point Gauss-Legendre quadrature
on each segment (split at the integration limits). The integrands of the added masses, volume,
areas and inertia are polynomials of degree <= 4 in ``x`` on a segment, so these integrals are
exact for the piecewise-linear outline; only the wetted area (a square root) is approximate, and
its quadrature error is far below that of its perimeter formula.

This module does no I/O; its functions take a :class:`~thunnus.hydro.outline.BodyOutline` (or any
object with ``x_m``, ``depth_m`` and ``width_m`` arrays) or plain arrays and floats.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from thunnus.errors import ParameterError

__all__ = [
    "HydroCoefficients",
    "OutlineLike",
    "derive_hydrodynamics",
    "displaced_volume",
    "ellipse_perimeter",
    "lamb_k1",
    "planform_area",
    "plate_split",
    "presented_area",
    "rigid_body_yaw_inertia",
    "sectional_sway_added_mass",
    "side_area_aft_of",
    "side_area_between",
    "spheroid_surge_added_mass",
    "sway_yaw_added_mass",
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


def _check_strip_end(outline: OutlineLike, strip_end_m: float | None) -> float:
    length = float(outline.x_m[-1])
    if strip_end_m is None:
        return length
    end = float(strip_end_m)
    if not math.isfinite(end) or not 0.0 < end <= length:
        raise ParameterError(f"strip theory: strip_end_m must lie in (0, {length:.6g}] m, got {end!r}")
    return end


# --------------------------------------------------------------------------------------------------
# sections


def sectional_sway_added_mass(depth_m: ArrayLike, rho: float) -> Any:
    """Two-dimensional added mass of a section in lateral (sway) motion.

    ``a(x) = rho * pi * (depth / 2)^2``: the added mass of a flat plate of height ``depth`` moving
    normal to itself, which is also that of an ellipse of height ``depth`` moving along its other
    axis, whatever that ellipse's breadth (Newman 1977, ch. 4, table 4.2).

    Parameters
    ----------
    depth_m : float or array_like
        Section height normal to the motion [m].
    rho : float
        Water density [kg/m^3].

    Returns
    -------
    float or ndarray
        Sectional added mass [kg/m].
    """
    depth = np.asarray(depth_m, dtype=float)
    return rho * np.pi * 0.25 * depth**2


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
# added mass


def sway_yaw_added_mass(
    outline: OutlineLike, cg_from_nose_m: float, rho: float, *, strip_end_m: float | None = None
) -> tuple[float, float, float]:
    """Sway, sway-yaw and yaw added mass of the body by strip theory.

    ``m22 = int a dx``, ``m26 = int a xi dx``, ``m66 = int a xi^2 dx`` with the sectional added mass
    ``a = rho pi depth^2 / 4`` (:func:`sectional_sway_added_mass`) and ``xi = cg_from_nose_m - x``
    positive forward of the centre of mass. Paper section III.B; Newman (1977) ch. 4 strip theory.
    End effects (the 3-D relief near the nose and the tail) are neglected, as strip theory does.

    Parameters
    ----------
    outline : BodyOutline
        Body outline; ``depth_m`` is the section height in sway.
    cg_from_nose_m : float
        Centre of mass, distance from the nose [m], inside ``(0, length)``.
    rho : float
        Water density [kg/m^3].
    strip_end_m : float, optional
        Integrate the strips from the nose to this station only [m], in ``(0, length]``; default
        the tail tip. ``strip_end_m`` at the caudal peduncle leaves the caudal fin out, which is
        what reproduces the paper's Table I (``docs/hydro-geometry.md``).

    Returns
    -------
    m22 : float
        Sway added mass [kg].
    m26 : float
        Sway-yaw coupling [kg m]; negative when the lateral area lies mostly aft of the centre of mass.
    m66 : float
        Yaw added moment of inertia about the centre of mass [kg m^2].

    Raises
    ------
    ParameterError
        If ``cg_from_nose_m`` is outside the body, ``rho`` is not positive or ``strip_end_m`` is
        outside ``(0, length]``.
    """
    rho = _positive(rho, "rho")
    cg = _check_cg(outline, cg_from_nose_m)
    end = _check_strip_end(outline, strip_end_m)
    s = _stations(outline, 0.0, end)
    a = sectional_sway_added_mass(s.depth, rho)
    xi = cg - s.x
    return (
        float(np.sum(s.weight * a)),
        float(np.sum(s.weight * a * xi)),
        float(np.sum(s.weight * a * xi**2)),
    )


def lamb_k1(length_over_diameter: float) -> float:
    """Lamb's longitudinal added-mass coefficient of a prolate spheroid.

    ``k1 = alpha0 / (2 - alpha0)``, ``alpha0 = 2 (1 - e^2) / e^3 (0.5 ln((1 + e) / (1 - e)) - e)``,
    ``e = sqrt(1 - (b / a)^2)`` with ``a / b = length_over_diameter`` (Lamb 1932, art. 373; Newman
    1977, ch. 4). Near the sphere (``e < 0.1``) ``alpha0`` is evaluated from its series
    ``2 (1 - e^2) sum_n e^(2n) / (2n + 3)``, so ``k1 -> 0.5`` without a division by zero.

    Parameters
    ----------
    length_over_diameter : float
        Ratio of the major to the minor axis, >= 1 (1 is the sphere).

    Returns
    -------
    float
        ``k1 = m11 / (rho V)`` [-].

    Raises
    ------
    ParameterError
        If the ratio is below 1 (an oblate spheroid) or not finite.
    """
    ratio = float(length_over_diameter)
    if not math.isfinite(ratio) or ratio < 1.0:
        raise ParameterError(
            f"spheroid: length_over_diameter must be a finite number >= 1 (prolate), got {ratio!r}"
        )
    q = 1.0 / ratio  # b / a
    e2 = 1.0 - q * q
    e = math.sqrt(e2)
    if e < 0.1:
        series = sum(e2**n / (2 * n + 3) for n in range(12))
        alpha0 = 2.0 * q * q * series
    else:
        # 0.5 ln((1+e)/(1-e)) = ln((1+e)/q) since (1-e)(1+e) = q^2; stable as q -> 0.
        alpha0 = 2.0 * q * q / e**3 * (math.log((1.0 + e) / q) - e)
    return alpha0 / (2.0 - alpha0)


def spheroid_surge_added_mass(volume_m3: float, length_m: float, rho: float) -> float:
    """Surge added mass of the prolate spheroid with the body's length and volume.

    ``m11 = k1 rho V`` with Lamb's ``k1`` (:func:`lamb_k1`) for the spheroid of semi-major axis
    ``a = length / 2`` and semi-minor axis ``b = sqrt(3 V / (4 pi a))``. Strip theory gives no surge
    added mass, so this equivalent-spheroid estimate is the usual substitute (Newman 1977, ch. 4).

    Parameters
    ----------
    volume_m3 : float
        Displaced volume [m^3].
    length_m : float
        Body length [m].
    rho : float
        Water density [kg/m^3].

    Returns
    -------
    float
        Surge added mass m11 [kg].

    Raises
    ------
    ParameterError
        If an argument is not positive, or the volume is larger than that of the sphere of diameter
        ``length_m`` (no prolate spheroid has that length and volume).
    """
    volume = _positive(volume_m3, "volume_m3")
    length = _positive(length_m, "length_m")
    rho = _positive(rho, "rho")
    a = 0.5 * length
    b = math.sqrt(3.0 * volume / (4.0 * math.pi * a))
    if b > a * (1.0 + 1e-12):
        raise ParameterError(
            f"spheroid: volume_m3={volume:.6g} exceeds the sphere of diameter length_m={length:.6g}; "
            "no prolate spheroid fits"
        )
    return lamb_k1(a / min(b, a)) * rho * volume


# --------------------------------------------------------------------------------------------------
# geometry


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


# --------------------------------------------------------------------------------------------------
# everything at once


@dataclass(frozen=True)
class HydroCoefficients:
    """Hydrodynamic and geometric coefficients derived from a body outline (SI units).

    Attributes
    ----------
    m11_kg : float
        Surge added mass of the equivalent prolate spheroid [kg].
    m22_kg, m26_kg_m, m66_kg_m2 : float
        Strip-theory sway [kg], sway-yaw [kg m] and yaw [kg m^2] added mass about the centre of mass
        (strips from the nose to ``strip_end_m`` of :func:`derive_hydrodynamics`).
    volume_m3 : float
        Displaced volume [m^3].
    wetted_area_m2, presented_area_m2, planform_area_m2 : float
        Wetted surface, side silhouette and top-view silhouette [m^2].
    displaced_mass_kg : float
        ``rho * volume`` [kg].
    rigid_Izz_kg_m2 : float
        Yaw inertia of a solid of ``body_density`` filling the outline [kg m^2].
    plate_D1_m, plate_A1_m2, plate_D2_m, plate_A2_m2 : float
        The two plates of eq. (5) (:func:`plate_split`) [m, m^2].
    cg_from_nose_m, length_m : float
        Centre of mass from the nose and body length [m].
    """

    m11_kg: float
    m22_kg: float
    m26_kg_m: float
    m66_kg_m2: float
    volume_m3: float
    wetted_area_m2: float
    presented_area_m2: float
    planform_area_m2: float
    displaced_mass_kg: float
    rigid_Izz_kg_m2: float
    plate_D1_m: float
    plate_A1_m2: float
    plate_D2_m: float
    plate_A2_m2: float
    cg_from_nose_m: float
    length_m: float

    def to_dict(self) -> dict[str, float]:
        """The coefficients as a JSON-ready ``{name: float}`` dict, keys as the attribute names."""
        return {key: float(value) for key, value in asdict(self).items()}


def derive_hydrodynamics(
    outline: OutlineLike,
    cg_from_nose_m: float,
    rho: float = 1000.0,
    body_density: float | None = None,
    *,
    strip_end_m: float | None = None,
) -> HydroCoefficients:
    """Derive the added masses, areas, volume, inertia and eq. (5) plates from an outline.

    Parameters
    ----------
    outline : BodyOutline
    cg_from_nose_m : float
        Centre of mass, distance from the nose [m], inside ``(0, length)``.
    rho : float, optional
        Water density [kg/m^3]; default 1000.
    body_density : float, optional
        Density of the solid used for ``rigid_Izz_kg_m2`` [kg/m^3]. Default ``rho``: a neutrally
        buoyant robot. Pass ``mass / volume`` to scale the inertia to a given mass.
    strip_end_m : float, optional
        Last station of the added-mass strips [m] (:func:`sway_yaw_added_mass`); default the tail
        tip. Only ``m22``, ``m26`` and ``m66`` depend on it; areas, volume and inertia always cover
        the whole outline.

    Returns
    -------
    HydroCoefficients

    Raises
    ------
    ParameterError
        If ``cg_from_nose_m`` is outside the body, ``rho`` or ``body_density`` is not positive, or
        ``strip_end_m`` is outside ``(0, length]``; the message names the argument.
    """
    rho = _positive(rho, "rho")
    density = rho if body_density is None else _positive(body_density, "body_density")
    cg = _check_cg(outline, cg_from_nose_m)
    length = float(outline.x_m[-1])
    m22, m26, m66 = sway_yaw_added_mass(outline, cg, rho, strip_end_m=strip_end_m)
    volume = displaced_volume(outline)
    d1, a1, d2, a2 = plate_split(outline, cg)
    return HydroCoefficients(
        m11_kg=spheroid_surge_added_mass(volume, length, rho),
        m22_kg=m22,
        m26_kg_m=m26,
        m66_kg_m2=m66,
        volume_m3=volume,
        wetted_area_m2=wetted_area(outline),
        presented_area_m2=presented_area(outline),
        planform_area_m2=planform_area(outline),
        displaced_mass_kg=rho * volume,
        rigid_Izz_kg_m2=rigid_body_yaw_inertia(outline, cg, density),
        plate_D1_m=d1,
        plate_A1_m2=a1,
        plate_D2_m=d2,
        plate_A2_m2=a2,
        cg_from_nose_m=cg,
        length_m=length,
    )
