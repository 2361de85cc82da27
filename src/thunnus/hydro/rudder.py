"""Forces of a statically deflected tail during a coasted turn (paper section III.E).

Two effects, each at its own point of the deflected tail and each from the local flow there
(the point's velocity through the water includes the yaw rate: ``(u - r y_p, v + r x_p)``):

* **rudder lift** of the caudal fin, a flat plate of planform area ``A_fin`` in its local flow
  ``w``: ``L = 1/2 rho A_fin Clift |w|^2``, perpendicular to ``w``, towards the side opposite to the
  deflection. As in the paper, ``Clift`` is one constant (Table I) for the deflected tail; the lift
  does not fall off or reverse as the turn's own cross-flow changes the fin's angle of attack
  (docs/model.md discusses this choice: an angle-dependent lift coefficient turns the fin into a
  weathervane that stops the turn within a second, far from both the measured and the paper's
  predicted coast).
* **drag of the deflected tail**: the bent rear body is a slender plate at incidence; by the
  cross-flow principle its load is ``1/2 rho Cdy A_tail |w_n| w_n`` from the flow component ``w_n``
  normal to it, at the centroid of the rear body, which the deflection moves to the side.

With the tail deflected to starboard (``theta > 0``) both turn the robot to starboard, as the
thrust of a biased beat does (docs/model.md).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["deflected_tail_drag", "point_velocity", "rudder_lift"]


def point_velocity(u: ArrayLike, v: ArrayLike, r: ArrayLike, px: ArrayLike,
                   py: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Velocity through the water of a body-fixed point ``(px, py)`` [m] of the rigid body [m/s]."""
    u, v, r = (np.asarray(q, dtype=float) for q in (u, v, r))
    return u - r * py, v + r * px


def _moment(px: ArrayLike, py: ArrayLike, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    return px * fy - py * fx


def rudder_lift(u: ArrayLike, v: ArrayLike, r: ArrayLike, tail_angle: ArrayLike, *, rho: float,
                fin_area: float, lift_coefficient: float, px: ArrayLike,
                py: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lift of the deflected caudal fin acting at body-frame point ``(px, py)``.

    Parameters
    ----------
    u, v, r : array_like
        Surge [m/s], sway [m/s], yaw rate [rad/s].
    tail_angle : array_like
        Static tail deflection ``theta``, positive to starboard [rad]; only its sign (the side
        of the lift) and the fin's position enter.
    rho : float
        Water density [kg/m^3].
    fin_area : float
        Fin planform area [m^2].
    lift_coefficient : float
        ``Clift`` [-] (Table I).
    px, py : array_like
        Fin's centre of pressure in the body frame [m].

    Returns
    -------
    (X, Y, N) : tuple of ndarray
        Force [N] and yaw moment about the centre of mass [N m].
    """
    wx, wy = point_velocity(u, v, r, px, py)
    side = np.sign(np.asarray(tail_angle, dtype=float))
    speed = np.hypot(wx, wy)
    # 1/2 rho A Cl |w|^2 along the unit normal (wy, -wx)/|w| (to port of the fin's velocity)
    c = 0.5 * rho * fin_area * lift_coefficient * side * speed
    fx, fy = c * wy, -c * wx
    return fx, fy, _moment(px, py, fx, fy)


def deflected_tail_drag(u: ArrayLike, v: ArrayLike, r: ArrayLike, tail_angle: ArrayLike, *, rho: float,
                        tail_area: float, drag_coefficient: float, px: ArrayLike,
                        py: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cross-flow force on the deflected rear body, acting at its centroid ``(px, py)``.

    The rear body aft of the actuation point, bent by ``theta``, is a slender plate at incidence to
    the flow. By the cross-flow principle (Hoerner 1965; Allen and Perkins 1951) only the flow's
    component normal to the plate, ``w_n``, loads it: ``F = -1/2 rho Cdy A_tail |w_n| w_n`` along the
    plate's normal. Its component along the flow is the extra drag of the deflected tail, the
    component across the flow yaws the robot towards the deflection.

    Parameters
    ----------
    u, v, r : array_like
        Surge [m/s], sway [m/s], yaw rate [rad/s].
    tail_angle : array_like
        Static tail deflection, positive to starboard [rad].
    rho : float
        Water density [kg/m^3].
    tail_area : float
        Side area of the deflecting rear body [m^2].
    drag_coefficient : float
        ``Cdy``, the flat plate's normal-force coefficient [-].
    px, py : array_like
        Centroid of the deflected rear body in the body frame [m].

    Returns
    -------
    (X, Y, N) : tuple of ndarray
        Force [N] and yaw moment about the centre of mass [N m].
    """
    wx, wy = point_velocity(u, v, r, px, py)
    th = np.asarray(tail_angle, dtype=float)
    # unit normal of the deflected plate (its line runs aft along (-cos theta, sin theta))
    nx, ny = np.sin(th), np.cos(th)
    wn = wx * nx + wy * ny
    c = -0.5 * rho * drag_coefficient * tail_area * np.abs(wn) * wn
    fx, fy = c * nx, c * ny
    return fx, fy, _moment(px, py, fx, fy)
