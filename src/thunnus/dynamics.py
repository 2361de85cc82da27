"""Planar three-degree-of-freedom maneuvering dynamics of the robot, eq. (1)-(3) and (11)-(13).

The equations are written in Fossen's form with SNAME axes at the centre of mass,

    M nu_dot + C_RB(nu) nu + C_A(nu) nu = tau(nu, tail),    nu = (u, v, r),

    M = [[m + m11, 0, 0], [0, m + m22, m26], [0, m26, Izz + m66]],

which expands to

    (m + m11) u_dot            = X + (m + m22) v r + m26 r^2
    (m + m22) v_dot + m26 r_dot = Y - (m + m11) u r
    (Izz + m66) r_dot + m26 v_dot = N + (m11 - m22) u v - m26 u r

The paper's printed eq. (1)-(3) differ in three places (``m22 r r`` for ``m26 r^2`` and the signs of
the rigid-body terms ``m r v`` and ``m r u``); ``docs/model.md`` lists them. Both Coriolis matrices are
skew-symmetric, so without ``tau`` the kinetic energy ``nu^T M nu / 2`` is conserved (a test).

Every function here accepts a batch of states with any leading shape (``state[..., 6]``), so a sweep
over tail angles or parameter draws can be integrated as one vectorised system.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike

from thunnus.hydro.drag import quadratic_drag, sway_drag_yaw_moment, two_plate_yaw_moment
from thunnus.hydro.rudder import deflected_tail_drag, rudder_lift
from thunnus.hydro.tail import TailResponse, tail_response
from thunnus.hydro.thrust import lighthill_mean_thrust, thrust_force_and_moment
from thunnus.parameters import RobotParameters

__all__ = [
    "ManeuveringModel",
    "TailCommand",
    "TailMode",
    "body_forces",
    "coriolis_forces",
    "coriolis_matrix",
    "kinetic_energy",
    "mass_matrix",
    "state_derivative",
]


class TailMode(StrEnum):
    """What the tail does during a phase of a maneuver.

    ``swim``: the tail beats (eq. 7 thrust along the mean tail angle; drag multiplied by ``k``).
    ``coast_impulse``: the paper's short thrust input as the tail swings to its static deflection
    (eq. 7 thrust, no boundary-layer factor, rudder lift and tail drag on).
    ``coast``: tail held at a static deflection (no thrust, no boundary-layer factor, rudder lift
    and tail drag on).
    ``glide``: tail straight and still (no thrust, no boundary-layer factor).
    """

    SWIM = "swim"
    COAST_IMPULSE = "coast_impulse"
    COAST = "coast"
    GLIDE = "glide"

    @property
    def thrust(self) -> bool:
        return self in (TailMode.SWIM, TailMode.COAST_IMPULSE)

    @property
    def swimming_drag(self) -> bool:
        return self is TailMode.SWIM

    @property
    def deflected(self) -> bool:
        return self in (TailMode.COAST_IMPULSE, TailMode.COAST)


@dataclass(frozen=True)
class TailCommand:
    """The tail's mode and mean angle at one instant.

    Attributes
    ----------
    mode : TailMode
        Beating, coasting or gliding.
    tail_angle : float or ndarray
        Mean (``swim``) or static (``coast``) tail angle, positive to starboard [rad]; an array
        broadcasts over a batch of states.
    """

    mode: TailMode
    tail_angle: float | np.ndarray = 0.0


@dataclass(frozen=True)
class ManeuveringModel:
    """The maneuvering model for one parameter set, with its derived constants.

    Build it with :meth:`from_parameters`; it is immutable and cheap to evaluate.
    """

    parameters: RobotParameters
    mass: np.ndarray
    mass_inverse: np.ndarray
    tail: TailResponse

    @classmethod
    def from_parameters(cls, parameters: RobotParameters) -> ManeuveringModel:
        M = mass_matrix(parameters)
        M.setflags(write=False)
        Minv = np.linalg.inv(M)
        Minv.setflags(write=False)
        return cls(parameters=parameters, mass=M, mass_inverse=Minv, tail=tail_response(parameters))

    def mean_thrust(self, speed: ArrayLike) -> np.ndarray:
        """Lighthill's mean thrust at forward speed ``speed`` [m/s] for this tail, eq. (7) [N]."""
        tr = self.tail
        return lighthill_mean_thrust(tr.tail_added_mass, tr.amplitude, tr.slope, tr.omega,
                                     tr.wave_number, speed)

    def hinge_x(self) -> float:
        """Body-frame x of the actuation point about which the tail deflects [m]."""
        p = self.parameters
        return p.cg_from_nose - p.actuation_from_nose

    def fin_point(self, tail_angle: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Body-frame position of the fin's centre of pressure for a static deflection [m].

        The fin lies ``l_tail`` behind the centre of mass on the straight body; the deflection
        swings it about the actuation point.
        """
        th = np.asarray(tail_angle, dtype=float)
        xh = self.hinge_x()
        reach = self.parameters.l_tail + xh
        return xh - reach * np.cos(th), reach * np.sin(th)

    def tail_centroid_point(self, tail_angle: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Body-frame position of the deflected rear body's centroid (half-way to the tip) [m]."""
        p = self.parameters
        th = np.asarray(tail_angle, dtype=float)
        reach = 0.5 * (p.body_length - p.actuation_from_nose)
        return self.hinge_x() - reach * np.cos(th), reach * np.sin(th)


def mass_matrix(parameters: RobotParameters) -> np.ndarray:
    """Rigid-body plus added mass matrix ``M`` (3 x 3) of the planar model [kg, kg m, kg m^2]."""
    p = parameters
    return np.array([
        [p.m + p.m11, 0.0, 0.0],
        [0.0, p.m + p.m22, p.m26],
        [0.0, p.m26, p.Izz + p.m66],
    ])


def coriolis_matrix(parameters: RobotParameters, nu: ArrayLike) -> np.ndarray:
    """``C(nu) = C_RB(nu) + C_A(nu)`` (Fossen 2011, eq. 6.43 and 6.51 in 3 DOF), shape (..., 3, 3).

    Added-mass derivatives in SNAME form: ``X_udot = -m11``, ``Y_vdot = -m22``, ``Y_rdot = N_vdot
    = -m26``, ``N_rdot = -m66``. The matrix is skew-symmetric for every ``nu``.
    """
    p = parameters
    nu = np.asarray(nu, dtype=float)
    u, v, r = nu[..., 0], nu[..., 1], nu[..., 2]
    C = np.zeros(nu.shape[:-1] + (3, 3))
    a13 = -(p.m + p.m22) * v - p.m26 * r
    a23 = (p.m + p.m11) * u
    C[..., 0, 2] = a13
    C[..., 1, 2] = a23
    C[..., 2, 0] = -a13
    C[..., 2, 1] = -a23
    return C


def coriolis_forces(parameters: RobotParameters, nu: ArrayLike) -> np.ndarray:
    """``-C(nu) nu``: the Coriolis, centripetal and Munk terms on the right-hand side, (..., 3).

    ``X = (m + m22) v r + m26 r^2``, ``Y = -(m + m11) u r``, ``N = (m11 - m22) u v - m26 u r``.
    """
    p = parameters
    nu = np.asarray(nu, dtype=float)
    u, v, r = nu[..., 0], nu[..., 1], nu[..., 2]
    out = np.empty(nu.shape)
    out[..., 0] = (p.m + p.m22) * v * r + p.m26 * r * r
    out[..., 1] = -(p.m + p.m11) * u * r
    out[..., 2] = (p.m11 - p.m22) * u * v - p.m26 * u * r
    return out


def kinetic_energy(parameters: RobotParameters, nu: ArrayLike) -> np.ndarray:
    """Kinetic energy of body and entrained water, ``nu^T M nu / 2`` [J], shape (...)."""
    nu = np.asarray(nu, dtype=float)
    M = mass_matrix(parameters)
    return 0.5 * np.einsum("...i,ij,...j->...", nu, M, nu)


def body_forces(model: ManeuveringModel, nu: ArrayLike, command: TailCommand) -> np.ndarray:
    """External forces ``tau = (X, Y, N)`` on the body for a tail command, shape (..., 3).

    Drag (eq. 4) in surge and sway, the two-plate yaw moment (eq. 5) and the sway drag's moment
    (``M_dragY``), all multiplied by ``k`` only while the tail beats; thrust (eq. 7) along the tail
    angle (eq. 11-13) while the tail produces it; rudder lift and tail drag while it is deflected.
    """
    p = model.parameters
    nu = np.asarray(nu, dtype=float)
    u, v, r = nu[..., 0], nu[..., 1], nu[..., 2]
    mode = command.mode
    k = p.k if mode.swimming_drag else 1.0
    yaw_factor = p.yaw_drag_factor if mode.swimming_drag else p.yaw_drag_factor_coast

    X = quadratic_drag(u, p.rho, p.wetted_area, p.Cdx, k)
    Y = quadratic_drag(v, p.rho, p.presented_area, p.Cdy, k)
    N = two_plate_yaw_moment(r, p.rho, p.Cdy, k, p.plate_D1, p.plate_A1, p.plate_D2, p.plate_A2,
                             yaw_factor)
    N = N + sway_drag_yaw_moment(v, p.rho, p.Cdy, k, p.plate_D1, p.plate_A1, p.plate_D2, p.plate_A2)

    theta = np.broadcast_to(np.asarray(command.tail_angle, dtype=float), u.shape)
    if mode.thrust:
        T = model.mean_thrust(u)
        tx, ty, tn = thrust_force_and_moment(T, theta, p.l_tail)
        X, Y, N = X + tx, Y + ty, N + tn
    if mode.deflected:
        fx, fy = model.fin_point(theta)
        lx, ly, ln = rudder_lift(u, v, r, theta, rho=p.rho, fin_area=p.fin_area,
                                 lift_coefficient=p.Clift, px=fx, py=fy)
        cx, cy = model.tail_centroid_point(theta)
        dx, dy, dn = deflected_tail_drag(u, v, r, theta, rho=p.rho, tail_area=p.tail_side_area,
                                         drag_coefficient=p.Cdy, px=cx, py=cy)
        X, Y, N = X + lx + dx, Y + ly + dy, N + ln + dn
    return np.stack(np.broadcast_arrays(X, Y, N), axis=-1)


def state_derivative(model: ManeuveringModel, state: ArrayLike, command: TailCommand) -> np.ndarray:
    """Time derivative of ``state = (x, y, psi, u, v, r)``, shape (..., 6).

    ``nu_dot = M^-1 (tau - C(nu) nu)`` and the tank-frame kinematics
    ``x_dot = u cos psi - v sin psi``, ``y_dot = u sin psi + v cos psi``, ``psi_dot = r``.
    """
    state = np.asarray(state, dtype=float)
    psi = state[..., 2]
    nu = state[..., 3:6]
    rhs = body_forces(model, nu, command) + coriolis_forces(model.parameters, nu)
    nu_dot = rhs @ model.mass_inverse.T
    c, s = np.cos(psi), np.sin(psi)
    out = np.empty(state.shape)
    out[..., 0] = nu[..., 0] * c - nu[..., 1] * s
    out[..., 1] = nu[..., 0] * s + nu[..., 1] * c
    out[..., 2] = nu[..., 2]
    out[..., 3:6] = nu_dot
    return out
