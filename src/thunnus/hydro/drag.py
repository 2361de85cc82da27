"""Quadratic drag of the body: surge and sway (eq. 4), the two-plate yaw moment (eq. 5), and the
yaw moment of the sway drag (``M_dragY`` of eq. 13).

All functions are pure, vectorised over NumPy arrays and return forces in the body frame (SNAME:
x forward, y starboard, yaw positive to starboard). A drag always opposes the motion, so each
returns ``-c |q| q`` for its velocity ``q``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["quadratic_drag", "sway_drag_yaw_moment", "two_plate_yaw_moment"]


def quadratic_drag(velocity: ArrayLike, rho: float, area: float, drag_coefficient: float,
                   k: float = 1.0) -> np.ndarray:
    """Drag force along one axis, eq. (4): ``F = -1/2 rho A k Cd |U| U``.

    Parameters
    ----------
    velocity : array_like
        Velocity ``U`` along the axis [m/s] (surge ``u`` or sway ``v``).
    rho : float
        Water density [kg/m^3].
    area : float
        Reference area of the coefficient [m^2] (wetted area for surge, presented area for sway).
    drag_coefficient : float
        ``Cd`` [-].
    k : float, default 1
        Swimming correction factor [-]: Lighthill's boundary-layer thinning (about 4) while the tail
        beats, 1 while gliding or coasting.

    Returns
    -------
    ndarray
        Force [N], opposite to ``velocity``.
    """
    q = np.asarray(velocity, dtype=float)
    return -0.5 * rho * area * k * drag_coefficient * np.abs(q) * q


def two_plate_yaw_moment(yaw_rate: ArrayLike, rho: float, drag_coefficient: float, k: float,
                         D1: float, A1: float, D2: float, A2: float, factor: float = 1.0) -> np.ndarray:
    """Yaw drag moment of two flat plates joined at the centre of mass, eq. (5).

    ``M = -1/2 rho k Cdy factor ((r D1)^2 D1 A1 + (r D2)^2 D2 A2) sign(r)``: each plate of length
    ``D_i`` and area ``A_i`` (nose side 1, tail side 2) is taken at its edge velocity ``r D_i`` acting
    at its edge ``D_i``, as printed in the paper. Integrating the cross-flow drag over a uniform
    plate instead gives ``factor = 1/4``. (The paper prints ``A1`` twice; the second is ``A2``.)

    Parameters
    ----------
    yaw_rate : array_like
        ``r`` [rad/s].
    rho : float
        Water density [kg/m^3].
    drag_coefficient : float
        ``Cdy`` of the plates [-].
    k : float
        Swimming correction factor [-].
    D1, D2 : float
        Distances from the centre of mass to the plates' outer edges [m].
    A1, A2 : float
        Plate areas [m^2].
    factor : float, default 1
        Multiplier on the printed form [-].

    Returns
    -------
    ndarray
        Moment about z [N m], opposite to ``yaw_rate``.
    """
    r = np.asarray(yaw_rate, dtype=float)
    lever = D1**3 * A1 + D2**3 * A2
    return -0.5 * rho * k * drag_coefficient * factor * lever * np.abs(r) * r


def sway_drag_yaw_moment(sway_velocity: ArrayLike, rho: float, drag_coefficient: float, k: float,
                         D1: float, A1: float, D2: float, A2: float) -> np.ndarray:
    """Yaw moment of the sway drag, ``M_dragY`` of eq. (13).

    The sway drag of each plate, ``-1/2 rho k Cdy A_i |v| v``, acts at the plate's centroid, ``D1/2``
    ahead of and ``D2/2`` behind the centre of mass. With more area aft (``A2 D2 > A1 D1``) the moment
    turns the nose into the direction of sway (weathervane stability).

    Returns
    -------
    ndarray
        Moment about z [N m].
    """
    v = np.asarray(sway_velocity, dtype=float)
    return 0.5 * rho * k * drag_coefficient * 0.5 * (A2 * D2 - A1 * D1) * np.abs(v) * v
