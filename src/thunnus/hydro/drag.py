"""Drag of the body: surge and sway (eq. 4), the two-plate yaw moment (eq. 5), the yaw moment of the
sway drag (``M_dragY`` of eq. 13), and the cross-flow drag integral over the body outline.

Every function is a Numba ``njit`` kernel over plain floats (and, for the cross-flow integral, 1-D
float64 arrays of quadrature nodes), callable from Python and from the compiled right-hand side of
:mod:`thunnus.models`. Forces are in the body frame (SNAME: x forward, y starboard, yaw positive to
starboard). A drag always opposes the motion, so each returns ``-c |q| q`` for its velocity ``q``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "crossflow_drag",
    "crossflow_quadrature",
    "quadratic_drag",
    "sway_drag_yaw_moment",
    "two_plate_yaw_moment",
]


@njit(cache=True)
def quadratic_drag(velocity, rho, area, drag_coefficient, k=1.0):
    """Drag force along one axis, eq. (4): ``F = -1/2 rho A k Cd |U| U``.

    Parameters
    ----------
    velocity : float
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
    float
        Force [N], opposite to ``velocity``.
    """
    return -0.5 * rho * area * k * drag_coefficient * abs(velocity) * velocity


@njit(cache=True)
def two_plate_yaw_moment(yaw_rate, rho, drag_coefficient, k, D1, A1, D2, A2, factor=1.0):
    """Yaw drag moment of two flat plates joined at the centre of mass, eq. (5) (paper model).

    ``M = -1/2 rho k Cdy factor ((r D1)^2 D1 A1 + (r D2)^2 D2 A2) sign(r)``: each plate of length
    ``D_i`` and area ``A_i`` (nose side 1, tail side 2) is taken at its edge velocity ``r D_i`` acting
    at its edge ``D_i``, as printed in the paper. Integrating the cross-flow drag over a uniform
    plate instead gives ``factor = 1/4``. (The paper prints ``A1`` twice; the second is ``A2``.)

    Parameters
    ----------
    yaw_rate : float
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
    float
        Moment about z [N m], opposite to ``yaw_rate``.
    """
    lever = D1**3 * A1 + D2**3 * A2
    return -0.5 * rho * k * drag_coefficient * factor * lever * abs(yaw_rate) * yaw_rate


@njit(cache=True)
def sway_drag_yaw_moment(sway_velocity, rho, drag_coefficient, k, D1, A1, D2, A2):
    """Yaw moment of the sway drag, ``M_dragY`` of eq. (13) (paper model).

    The sway drag of each plate, ``-1/2 rho k Cdy A_i |v| v``, acts at the plate's centroid, ``D1/2``
    ahead of and ``D2/2`` behind the centre of mass. With more area aft (``A2 D2 > A1 D1``) the moment
    turns the nose into the direction of sway (weathervane stability).

    Returns
    -------
    float
        Moment about z [N m].
    """
    v = sway_velocity
    return 0.5 * rho * k * drag_coefficient * 0.5 * (A2 * D2 - A1 * D1) * abs(v) * v


@njit(cache=True)
def crossflow_drag(u, v, r, tail_angle, x_hinge, nodes_x, nodes_w):
    """Cross-flow drag of the whole body outline, sway and yaw together (consistent model).

    ``Y = -1/2 rho Int Cd h(x) |w_n| w_n dx`` and ``N = -1/2 rho Int Cd h(x) x |w_n| w_n dx`` with the
    local normal velocity ``w_n = v + x r`` of each section (Fossen 2021, Handbook of Marine Craft
    Hydrodynamics and Motion Control, section 6.7 "cross-flow drag principle"; Hoerner 1965). The
    sections aft of the actuation point ``x_hinge`` lie on the tail, deflected by ``tail_angle``
    about the hinge: their position and normal turn with it, so the same integral is the deflected
    tail's drag of a coasted turn and the body's yaw and sway damping in every regime.

    Parameters
    ----------
    u, v, r : float
        Surge [m/s], sway [m/s], yaw rate [rad/s].
    tail_angle : float
        Deflection of the body aft of the hinge, positive to starboard [rad].
    x_hinge : float
        Body-frame x of the actuation point (forward of the centre of mass positive) [m].
    nodes_x : 1-D float64 array
        Body-frame x of the quadrature nodes on the straight body [m].
    nodes_w : 1-D float64 array
        ``1/2 rho Cd h(x) dx`` of each node [kg/m] (:func:`crossflow_quadrature`).

    Returns
    -------
    (X, Y, N) : tuple of float
        Force [N] and yaw moment about the centre of mass [N m].
    """
    c, s = math.cos(tail_angle), math.sin(tail_angle)
    X = 0.0
    Y = 0.0
    N = 0.0
    for i in range(nodes_x.size):
        xi = nodes_x[i]
        if xi >= x_hinge:
            wn = v + xi * r
            f = -nodes_w[i] * abs(wn) * wn
            Y += f
            N += xi * f
        else:
            d = x_hinge - xi
            px = x_hinge - d * c
            py = d * s
            # velocity of the section through the water, and the deflected section's normal (s, c)
            wn = (u - r * py) * s + (v + r * px) * c
            f = -nodes_w[i] * abs(wn) * wn
            fx, fy = f * s, f * c
            X += fx
            Y += fy
            N += px * fy - py * fx
    return X, Y, N


def crossflow_quadrature(outline, body_length: float, cg_from_nose: float, end_from_nose: float,
                         rho: float, drag_coefficient: float, n_nodes: int,
                         break_from_nose: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the cross-flow integral over the side outline from the nose to ``end``.

    Midpoint rule on ``n_nodes`` strips; the outline is scaled to ``body_length``. With
    ``break_from_nose`` (the actuation point) a strip edge falls there, so that every strip lies
    wholly on the body or wholly on the deflecting tail (the strips of each part are equal, their
    numbers in proportion to the lengths). The integrand ``h |w_n| w_n`` has a kink where ``w_n``
    changes sign, so a higher-order rule gains nothing; 48 strips integrate the shipped outline's
    yaw-drag lever ``Int h |x|^3 dx`` to 0.1 %.

    Returns
    -------
    nodes_x : ndarray
        Body-frame x of each node (``cg_from_nose - x_from_nose``) [m].
    weights : ndarray
        ``1/2 rho Cd h dx`` [kg/m].
    """
    scale = body_length / outline.length_m
    if break_from_nose is None or not 0.0 < break_from_nose < end_from_nose:
        edges = np.linspace(0.0, end_from_nose, n_nodes + 1)
    else:
        n_front = min(max(round(n_nodes * break_from_nose / end_from_nose), 1), n_nodes - 1)
        edges = np.concatenate([np.linspace(0.0, break_from_nose, n_front + 1),
                                np.linspace(break_from_nose, end_from_nose, n_nodes - n_front + 1)[1:]])
    mid = 0.5 * (edges[:-1] + edges[1:])
    depth = np.interp(mid / scale, outline.x_m, outline.depth_m) * scale
    return cg_from_nose - mid, 0.5 * rho * drag_coefficient * depth * np.diff(edges)
