"""Lighthill's elongated-body thrust: the beat average of eq. (6)-(8), its resolution along the tail
angle (eq. 11-13), and the instantaneous trailing-edge forces within a beat and during one stroke.

The force kernels are Numba ``njit`` functions over plain floats, callable from Python and from the
compiled right-hand side (:mod:`thunnus.models`).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "beat_kinematics",
    "lighthill_mean_thrust",
    "reactive_trailing_edge_force",
    "tail_apparent_mass",
    "tail_frame_force",
    "tail_swing",
    "thrust_force_and_moment",
    "wave_number",
]


def tail_apparent_mass(fin_span: float, rho: float) -> float:
    """Lighthill's added mass per unit length at the tail, ``m(l) = rho pi s^2 / 4`` [kg/m].

    Parameters
    ----------
    fin_span : float
        Span ``s`` of the caudal fin [m].
    rho : float
        Water density [kg/m^3].
    """
    return rho * math.pi * fin_span**2 / 4.0


def wave_number(phase: float, length: float) -> float:
    """Body wave number ``kappa = phi / l``, eq. (8) [rad/m]."""
    return phase / length


@njit(cache=True)
def lighthill_mean_thrust(tail_added_mass, amplitude, slope, omega, kappa, speed):
    """Mean thrust of elongated-body theory, eq. (7) (Lighthill 1960, 1970).

    ``<T> = m(l)/4 (H(l)^2 (omega^2 - kappa^2 U^2) - U^2 H'(l)^2)`` for the lateral deflection
    ``h(x, t) = H(x) sin(omega t - kappa x)`` of eq. (6).

    Parameters
    ----------
    tail_added_mass : float
        ``m(l)`` [kg/m].
    amplitude : float
        Tail-tip amplitude ``H(l)`` [m].
    slope : float
        Tail-tip slope amplitude ``H'(l)`` [rad].
    omega : float
        Angular frequency of the beat [rad/s].
    kappa : float
        Wave number [rad/m].
    speed : float
        Forward speed ``U`` [m/s].

    Returns
    -------
    float
        Mean thrust [N] (negative when the body outruns its wave).
    """
    U = speed
    return 0.25 * tail_added_mass * (amplitude**2 * (omega**2 - kappa**2 * U**2) - U**2 * slope**2)


@njit(cache=True)
def thrust_force_and_moment(thrust, tail_angle, moment_arm):
    """Body-frame force and yaw moment of the thrust of a tail at mean angle ``theta`` (paper model).

    With ``theta`` positive to starboard (docs/architecture.md), the thrust points forward and to
    port, ``(T cos theta, -T sin theta)``, at the fin, ``l_tail`` behind the centre of mass on the
    body axis, so its moment ``+T l_tail sin theta`` turns the robot to starboard: the paper's
    eq. (11)-(13) with its angle measured the other way round.

    Returns
    -------
    (X, Y, N) : tuple of float
        Surge force [N], sway force [N] and yaw moment [N m].
    """
    s = math.sin(tail_angle)
    return thrust * math.cos(tail_angle), -thrust * s, thrust * moment_arm * s


@njit(cache=True)
def tail_frame_force(thrust, normal_force, tail_angle, px, py):
    """A force given along and across a tail deflected by ``theta``, in the body frame, at ``(px, py)``.

    ``thrust`` acts forward along the tail's line ``(cos theta, -sin theta)``; ``normal_force`` along
    the tail's starboard normal ``(sin theta, cos theta)``.

    Returns
    -------
    (X, Y, N) : tuple of float
        Force [N] and yaw moment about the centre of mass [N m].
    """
    c, s = math.cos(tail_angle), math.sin(tail_angle)
    X = thrust * c + normal_force * s
    Y = -thrust * s + normal_force * c
    return X, Y, px * Y - py * X


@njit(cache=True)
def beat_kinematics(tau, omega, phase, amplitude, slope, kappa, speed):
    """The tail tip's lateral velocity and its velocity normal to itself within a beat.

    The deflection of eq. (6), ``h(x, t) = H(x) sin(omega t - kappa x)``, at the trailing edge
    ``x = l`` (``kappa l = phi``) and ``tau`` seconds into the beat: ``h_t = H omega cos(psi)``,
    ``h_x = H' sin(psi) - kappa H cos(psi)`` with ``psi = omega tau - phi``, and Lighthill's
    ``w = h_t + U h_x`` (the water's lateral velocity relative to the trailing edge).

    Returns
    -------
    (h_t, w) : tuple of float
        [m/s].
    """
    psi = omega * tau - phase
    cp, sp = math.cos(psi), math.sin(psi)
    h_t = amplitude * omega * cp
    h_x = slope * sp - kappa * amplitude * cp
    return h_t, h_t + speed * h_x


@njit(cache=True)
def reactive_trailing_edge_force(tail_added_mass, speed, w, h_t):
    """Instantaneous reactive forces of elongated-body theory at the trailing edge.

    Lighthill (1960; 1971, Proc. R. Soc. B 179, the trailing-edge terms of the large-amplitude
    theory taken in the frame of the tail's mean line): the thrust ``T = m(l) (w h_t - w^2 / 2)``
    along the tail and the lateral force ``F = -m(l) U w`` of the lateral momentum ``m(l) w`` shed
    into the wake at the rate ``U``. Over a beat of eq. (6) ``T`` averages to eq. (7) and ``F`` to
    zero; for the body's own cross-flow ``w = v + r x_T`` the lateral force is the slender-body
    trailing-edge damping ``Y = -m(l) U (v + r x_T)`` (Newman 1977, ch. 7).

    Returns
    -------
    (T, F) : tuple of float
        Thrust forward along the tail [N] and force along its starboard normal [N].
    """
    m = tail_added_mass
    return m * (w * h_t - 0.5 * w * w), -m * speed * w


@njit(cache=True)
def tail_swing(tau, duration, theta_start, theta_end):
    """The tail's angle and angular rate while it swings from ``theta_start`` to ``theta_end``.

    A half-cosine stroke of ``duration`` seconds (zero angular rate at both ends, as at the end of a
    beat): ``theta = theta_s + (theta_e - theta_s) (1 - cos(pi s)) / 2`` with ``s = tau / duration``
    clipped to [0, 1].

    Returns
    -------
    (theta, theta_dot) : tuple of float
        [rad], [rad/s].
    """
    if duration <= 0.0:
        return theta_end, 0.0
    s = min(max(tau / duration, 0.0), 1.0)
    d = theta_end - theta_start
    return theta_start + 0.5 * d * (1.0 - math.cos(math.pi * s)), 0.5 * d * math.pi / duration * math.sin(math.pi * s)
