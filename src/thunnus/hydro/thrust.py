"""Lighthill's elongated-body thrust, eq. (6)-(8), and its resolution along the tail angle,
eq. (11)-(13).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["lighthill_mean_thrust", "tail_apparent_mass", "thrust_force_and_moment", "wave_number"]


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


def lighthill_mean_thrust(tail_added_mass: float, amplitude: float, slope: float, omega: float,
                          kappa: float, speed: ArrayLike) -> np.ndarray:
    """Mean thrust of elongated-body theory, eq. (7).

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
    speed : array_like
        Forward speed ``U`` [m/s].

    Returns
    -------
    ndarray
        Mean thrust [N] (negative when the body outruns its wave).
    """
    U = np.asarray(speed, dtype=float)
    return 0.25 * tail_added_mass * (amplitude**2 * (omega**2 - kappa**2 * U**2) - U**2 * slope**2)


def thrust_force_and_moment(thrust: ArrayLike, tail_angle: ArrayLike,
                            moment_arm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body-frame force and yaw moment of the thrust of a tail at mean angle ``theta``.

    With ``theta`` positive to starboard (docs/architecture.md), the thrust points forward and to
    port, ``(T cos theta, -T sin theta)``, at the fin, ``l_tail`` behind the centre of mass, so its
    moment ``+T l_tail sin theta`` turns the robot to starboard: the paper's eq. (11)-(13) with its
    angle measured the other way round.

    Returns
    -------
    (X, Y, N) : tuple of ndarray
        Surge force [N], sway force [N] and yaw moment [N m].
    """
    T = np.asarray(thrust, dtype=float)
    th = np.asarray(tail_angle, dtype=float)
    s = np.sin(th)
    return T * np.cos(th), -T * s, T * moment_arm * s
