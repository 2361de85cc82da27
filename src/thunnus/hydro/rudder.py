"""Forces of the caudal fin and the deflected tail.

Paper model (section III.E, coast only):

* **rudder lift** of the caudal fin, ``L = 1/2 rho A_fin Clift |w|^2`` perpendicular to its local flow
  ``w``, towards the side opposite to the deflection, with Table I's constant ``Clift``
  (:func:`rudder_lift`);
* **drag of the deflected tail**, the cross-flow load ``1/2 rho Cdy A_tail |w_n| w_n`` of the bent
  rear body at its centroid (:func:`deflected_tail_drag`).

Consistent model (every regime): the fin as a low-aspect-ratio wing at its real angle of attack to
its local flow, Helmbold's lift slope, stall, a flat plate's normal force past it (:func:`fin_force`).

A point's velocity through the water includes the yaw rate: ``(u - r y_p, v + r x_p)``. All force
kernels are Numba ``njit`` functions over plain floats. With the tail deflected to starboard
(``theta > 0``) every one of them turns the robot to starboard, as the thrust of a biased beat does.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["deflected_tail_drag", "fin_force", "helmbold_lift_slope", "point_velocity", "rudder_lift",
           "STALL_WIDTH_RAD"]

#: Width of the smooth transition from attached flow to a stalled plate [rad] (2 deg). A numerical
#: choice: it keeps the right-hand side smooth for the adaptive integrator; the stall of a
#: low-aspect-ratio plate in steady tests is spread over a few degrees (Hoerner 1985, ch. 3).
STALL_WIDTH_RAD = math.radians(2.0)


@njit(cache=True)
def point_velocity(u, v, r, px, py):
    """Velocity through the water of a body-fixed point ``(px, py)`` [m] of the rigid body [m/s]."""
    return u - r * py, v + r * px


@njit(cache=True)
def rudder_lift(u, v, r, tail_angle, rho, fin_area, lift_coefficient, px, py):
    """Lift of the deflected caudal fin at body-frame point ``(px, py)``, constant ``Clift`` (paper).

    Parameters
    ----------
    u, v, r : float
        Surge [m/s], sway [m/s], yaw rate [rad/s].
    tail_angle : float
        Static tail deflection ``theta``, positive to starboard [rad]; only its sign (the side
        of the lift) and the fin's position enter.
    rho : float
        Water density [kg/m^3].
    fin_area : float
        Fin planform area [m^2].
    lift_coefficient : float
        ``Clift`` [-] (Table I).
    px, py : float
        Fin's centre of pressure in the body frame [m].

    Returns
    -------
    (X, Y, N) : tuple of float
        Force [N] and yaw moment about the centre of mass [N m].
    """
    wx, wy = point_velocity(u, v, r, px, py)
    side = 0.0 if tail_angle == 0.0 else math.copysign(1.0, tail_angle)
    speed = math.hypot(wx, wy)
    # 1/2 rho A Cl |w|^2 along the unit normal (wy, -wx)/|w| (to port of the fin's velocity)
    c = 0.5 * rho * fin_area * lift_coefficient * side * speed
    fx, fy = c * wy, -c * wx
    return fx, fy, px * fy - py * fx


@njit(cache=True)
def deflected_tail_drag(u, v, r, tail_angle, rho, tail_area, drag_coefficient, px, py):
    """Cross-flow force on the deflected rear body at its centroid ``(px, py)`` (paper model).

    The rear body aft of the actuation point, bent by ``theta``, is a slender plate at incidence to
    the flow. By the cross-flow principle (Hoerner 1965; Allen and Perkins 1951) only the flow's
    component normal to the plate, ``w_n``, loads it: ``F = -1/2 rho Cdy A_tail |w_n| w_n`` along the
    plate's normal.

    Returns
    -------
    (X, Y, N) : tuple of float
        Force [N] and yaw moment about the centre of mass [N m].
    """
    wx, wy = point_velocity(u, v, r, px, py)
    # unit normal of the deflected plate (its line runs aft along (-cos theta, sin theta))
    nx, ny = math.sin(tail_angle), math.cos(tail_angle)
    wn = wx * nx + wy * ny
    c = -0.5 * rho * drag_coefficient * tail_area * abs(wn) * wn
    fx, fy = c * nx, c * ny
    return fx, fy, px * fy - py * fx


def helmbold_lift_slope(aspect_ratio: float) -> float:
    """Lift-curve slope of a low-aspect-ratio wing, ``2 pi AR / (2 + sqrt(AR^2 + 4))`` [1/rad].

    Helmbold (1942); it tends to the slender-wing ``pi AR / 2`` as ``AR -> 0`` (R. T. Jones) and to
    the 2-D ``2 pi`` as ``AR -> inf``.
    """
    return 2.0 * math.pi * aspect_ratio / (2.0 + math.sqrt(aspect_ratio**2 + 4.0))


@njit(cache=True)
def fin_force(u, v, r, tail_angle, px, py, rho, fin_area, lift_slope, stall_angle, normal_coefficient):
    """Force of the caudal fin, a flat low-aspect-ratio wing at its real angle of attack (consistent).

    The fin at ``(px, py)`` lies along the tail, deflected by ``theta``; its velocity through the water
    ``w`` (body motion and yaw rate) meets its chord at the angle of attack
    ``alpha = atan2(w . n, w . c)`` (``c = (cos theta, -sin theta)`` forward along the chord,
    ``n = (sin theta, cos theta)`` its starboard normal). The force is the plate's normal force
    ``-1/2 rho A C_N(alpha) |w|^2 n`` with

        C_N = sigma a sin(alpha) + (1 - sigma) C_N90 sin(alpha),
        sigma = 1 / (1 + exp((|alpha| - alpha_stall) / 2 deg)),

    ``a`` Helmbold's slope (attached flow, ``C_L = a sin(alpha) cos(alpha) ~ a alpha``) and past the
    stall the flat plate's ``C_N90 sin(alpha)`` (Hoerner, Fluid-Dynamic Lift, 1985, ch. 3 and 17;
    Fluid-Dynamic Drag, 1965, ch. 3). For a straight fin in a small cross-flow it is the linear
    trailing-edge damping ``Y = -1/2 rho A a u (v + r x)``, ``N = x Y``; with the slender-wing slope
    ``a = pi AR / 2`` that is exactly Newman's ``-m(l) u (v + r x_T)`` with Lighthill's ``m(l)`` of
    eq. (7) (``1/2 rho A pi s^2 / (2 A) = rho pi s^2 / 4``).

    Parameters
    ----------
    u, v, r : float
        Surge [m/s], sway [m/s], yaw rate [rad/s].
    tail_angle : float
        Deflection of the fin's chord from the body axis, positive to starboard [rad].
    px, py : float
        Fin's centre of pressure in the body frame [m].
    rho : float
        Water density [kg/m^3].
    fin_area : float
        Planform area [m^2].
    lift_slope : float
        ``a`` [1/rad].
    stall_angle : float
        ``alpha_stall`` [rad].
    normal_coefficient : float
        ``C_N90``, the normal-force coefficient of the plate broadside to the flow [-].

    Returns
    -------
    (X, Y, N) : tuple of float
        Force [N] and yaw moment about the centre of mass [N m].
    """
    wx, wy = point_velocity(u, v, r, px, py)
    c, s = math.cos(tail_angle), math.sin(tail_angle)
    wc = wx * c - wy * s
    wn = wx * s + wy * c
    speed2 = wc * wc + wn * wn
    if speed2 == 0.0:
        return 0.0, 0.0, 0.0
    alpha = math.atan2(wn, wc)
    sin_a = wn / math.sqrt(speed2)
    z = (abs(alpha) - stall_angle) / STALL_WIDTH_RAD
    sigma = 1.0 / (1.0 + math.exp(z)) if z < 50.0 else 0.0
    cn = (sigma * lift_slope + (1.0 - sigma) * normal_coefficient) * sin_a
    f = -0.5 * rho * fin_area * cn * speed2
    fx, fy = f * s, f * c
    return fx, fy, px * fy - py * fx
