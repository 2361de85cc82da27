"""Drag of the body: surge and sway (eq. 4), the two-plate yaw moment (eq. 5), the yaw moment of the
sway drag (``M_dragY`` of eq. 13), and the cross-flow drag integral over the body outline, whose
tail sections carry their own motion (the beat, averaged in closed form, or the coast's stroke).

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
    "beat_average_signed_square",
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
def beat_average_signed_square(a, b):
    """Beat averages of ``|w| w`` for a normal velocity ``w = a + b cos(chi)`` that oscillates.

    Over a uniform phase ``chi``: ``G = <|w| w>`` and ``G1 = <|w| w cos(chi)> / b``. Closed form:
    for ``|a| >= b`` the sign of ``w`` never changes and ``G = sign(a) (a^2 + b^2 / 2)``,
    ``G1 = |a|``; otherwise ``w > 0`` for ``|chi| < chi0 = arccos(-a / b)`` and, with
    ``F(chi) = Int_0^chi w^2`` and ``F1(chi) = Int_0^chi w^2 cos``,
    ``G = (2 F(chi0) - F(pi)) / pi``, ``G1 = (2 F1(chi0) - F1(pi)) / (pi b)``. For ``b = 0`` it is
    ``(|a| a, |a|)``; for ``|a| << b`` the mean drag is linear in ``a``, ``G ~ 4 a b / pi``.

    Parameters
    ----------
    a : float
        Mean normal velocity [m/s].
    b : float
        Amplitude of its oscillation, ``b >= 0`` [m/s].

    Returns
    -------
    (G, G1) : tuple of float
        [m^2/s^2], [m/s].
    """
    if abs(a) >= b:
        return abs(a) * a + math.copysign(0.5 * b * b, a), abs(a)
    c0 = math.acos(-a / b)
    s0 = math.sin(c0)
    s20 = math.sin(2.0 * c0)
    big_f = a * a * c0 + 2.0 * a * b * s0 + b * b * (0.5 * c0 + 0.25 * s20)
    f1_over_b = a * a / b * s0 + a * (c0 + 0.5 * s20) + b * (s0 - s0**3 / 3.0)
    return (2.0 * big_f - math.pi * (a * a + 0.5 * b * b)) / math.pi, (2.0 * f1_over_b - a * math.pi) / math.pi


@njit(cache=True)
def crossflow_drag(u, v, r, tail_angle, x_hinge, nodes_x, nodes_w, tail_rate=0.0, beat_amplitude=0.0,
                   tail_length=1.0, envelope_exponent=2.0, omega=0.0, kappa=0.0, beat_phase=0.0,
                   resolved=False):
    """Cross-flow drag of the whole body outline, sway and yaw together (consistent model).

    ``Y = -1/2 rho Int Cd h(x) |w_n| w_n dx`` and ``N = -1/2 rho Int Cd h(x) x |w_n| w_n dx`` with the
    local normal velocity ``w_n = v + x r`` of each section (Fossen 2021, Handbook of Marine Craft
    Hydrodynamics and Motion Control, section 6.7 "cross-flow drag principle"; Hoerner 1965). The
    sections aft of the actuation point ``x_hinge`` lie on the tail, deflected by ``tail_angle``
    about the hinge: their position and normal turn with it, so the same integral is the deflected
    tail's drag of a coasted turn and the body's yaw and sway damping in every regime.

    The tail's own motion (resistive force theory: Taylor, Proc. R. Soc. A 214, 1952; the sectional
    normal force of Lighthill's large-amplitude theory, Proc. R. Soc. B 179, 1971, as added to it by
    Porez, Boyer and Ijspeert, Int. J. Robot. Res. 33, 2014). A tail section at ``d = x_hinge - x``
    behind the hinge, at ``p = (x_hinge - d cos theta, d sin theta)`` on the tail's mean line with
    normal ``n = (sin theta, cos theta)`` and forward tangent ``t = (cos theta, -sin theta)``, moves
    through the water with the body, ``V = (u - r p_y, v + r p_x)``, with the stroke ``d theta_dot n``
    and with the beat of eq. (6), ``h(d, tau) = A(d) sin(psi)`` along ``n``,
    ``psi = psi_te + kappa (l_t - d)`` (``psi_te = omega tau - phi`` at the trailing edge, as
    :func:`thunnus.hydro.thrust.beat_kinematics`), ``A(d) = H (d / l_t)^n`` (``l_t = l - a``; the
    exponent ``n`` makes ``A'(l_t) = n H / l_t = H'(l)``). To first order in the section's slope
    ``h_d = A' sin psi - kappa A cos psi`` its normal is ``n + h_d t`` and its normal velocity

        w = V.n + d theta_dot + h_t + h_d V.t,     h_t = omega A cos psi,

    the cross-flow ``a = V.n + d theta_dot`` plus ``P_c cos psi + P_s sin psi`` with
    ``P_c = (omega - kappa V.t) A``, ``P_s = V.t A'``. The section's force is
    ``-1/2 rho Cd h |w| w (n + h_d t)``: its inclination gives it a component along the tail
    (thrust where the wave runs backwards, drag where the section meets the flow at incidence). Its
    power with the section's own velocity is ``-1/2 rho Cd h |w|^3 <= 0``. Averaged over the beat
    (``resolved=False``), with ``w = a + b cos(psi - eps)``: normal ``<|w| w> = G(a, b)``, along the
    tail ``<|w| w h_d> = G1(a, b) (A' P_s - kappa A P_c)`` (:func:`beat_average_signed_square`). With
    ``beat_amplitude = 0`` and ``tail_rate = 0`` it is the still outline's integral, term for term.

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
    tail_rate : float, default 0
        ``theta_dot``, the rate at which the tail swings as a whole (the coast's stroke) [rad/s].
    beat_amplitude : float, default 0
        Tail-tip amplitude ``H(l)`` of the beat, eq. (9); 0 when the tail does not beat [m].
    tail_length : float, default 1
        ``l - a``, hinge to the trailing edge [m].
    envelope_exponent : float, default 2
        ``n`` of the envelope ``A(d) = H (d / (l - a))^n`` (``tail_slope_factor``) [-].
    omega, kappa : float, default 0
        Beat frequency [rad/s] and wave number, eq. (8) [rad/m].
    beat_phase : float, default 0
        ``psi_te``, the beat's phase at the trailing edge [rad] (``resolved=True`` only).
    resolved : bool, default False
        ``True``: the force at the phase ``beat_phase``; ``False``: its beat average (closed form).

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
            # velocity of the section through the water: normal (s, c) and along the tail (c, -s)
            vx, vy = u - r * py, v + r * px
            wn = vx * s + vy * c + d * tail_rate
            ft = 0.0
            if beat_amplitude == 0.0:
                f = -nodes_w[i] * abs(wn) * wn
            else:
                ut = vx * c - vy * s
                amp = beat_amplitude * (d / tail_length) ** envelope_exponent
                amp_d = envelope_exponent * amp / d
                pc, ps = (omega - kappa * ut) * amp, ut * amp_d
                if resolved:
                    phase = beat_phase + kappa * (tail_length - d)
                    cp, sp = math.cos(phase), math.sin(phase)
                    w = wn + pc * cp + ps * sp
                    f = -nodes_w[i] * abs(w) * w
                    ft = f * (amp_d * sp - kappa * amp * cp)
                else:
                    g, g1 = beat_average_signed_square(wn, math.hypot(pc, ps))
                    f = -nodes_w[i] * g
                    ft = -nodes_w[i] * g1 * (amp_d * ps - kappa * amp * pc)
            fx, fy = f * s + ft * c, f * c - ft * s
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
