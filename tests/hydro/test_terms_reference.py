"""Hydrodynamic terms against hand computations and exact identities: Lighthill's normal velocity of a
wave that travels with the flow, the stroke held past its end, a beat that touches the servo's travel
from beyond it, the cross-flow integral at the hinge and with a frozen beat, the quadrature of a
scaled tapering outline, float32 inputs computed in double precision, and the errors' messages."""

import math

import numpy as np
import pytest

from thunnus.errors import ParameterError
from thunnus.hydro.drag import crossflow_drag, crossflow_quadrature
from thunnus.hydro.outline import BodyOutline
from thunnus.hydro.servo import clipped_beat, servo_angle_for_tail_angle
from thunnus.hydro.strip_theory import sectional_sway_added_mass, spheroid_surge_added_mass
from thunnus.hydro.thrust import beat_kinematics, tail_swing
from thunnus.parameters import default_parameters

P = default_parameters()


def test_lighthill_normal_velocity_by_hand_and_zero_for_a_wave_riding_the_flow():
    """w = h_t + U h_x at the trailing edge. At psi = 0: h_t = H omega, h_x = -kappa H, so
    w = H (omega - U kappa); at psi = pi/2: h_t = 0, h_x = H', so w = U H'. A wave of constant
    amplitude (H' = 0) that runs back at the flow's own speed (omega / kappa = U) leaves the water at
    rest: w = 0 at every phase, while h_t is not."""
    H, Hp, omega, kappa, U, phi = 0.02, 0.3, 12.0, 40.0, 0.1, 0.7
    h_t, w = beat_kinematics(phi / omega, omega, phi, H, Hp, kappa, U)          # psi = 0
    assert h_t == pytest.approx(H * omega, rel=1e-12)
    assert w == pytest.approx(H * (omega - U * kappa), rel=1e-12)
    _, w = beat_kinematics((phi + math.pi / 2) / omega, omega, phi, H, Hp, kappa, U)
    assert w == pytest.approx(U * Hp, rel=1e-12)
    for tau in np.linspace(0.0, 0.5, 7):
        h_t, w = beat_kinematics(tau, 4.0, phi, H, 0.0, 40.0, 0.1)
        assert abs(w) < 1e-15 and (abs(h_t) > 1e-3 or abs(math.cos(4.0 * tau - phi)) < 0.02)


def test_the_stroke_holds_its_end_angle_after_its_duration():
    """Past its duration the half-cosine stroke is over: the end angle, at rest (to the rounding of
    sin(pi) = 1.2e-16 in the rate)."""
    for tau in (0.3, 0.375, 0.45, 10.0):
        theta, rate = tail_swing(tau, 0.25, -0.18, 0.3)
        assert theta == pytest.approx(0.3, abs=1e-15) and abs(rate) < 1e-14


def test_a_beat_beyond_the_travel_that_touches_it_plays_the_travel_and_no_beat_exactly():
    """Bias 58 deg, swing 13 deg: the request's lowest point is 58 - 13 = 45 deg, the travel, so the
    servo holds 45 deg throughout: mean 45 deg, no fundamental at all."""
    assert clipped_beat(58.0, 13.0, 45.0) == (45.0, 0.0)
    assert clipped_beat(-58.0, 13.0, 45.0) == (-45.0, 0.0)


def test_a_section_exactly_at_the_hinge_belongs_to_the_straight_body():
    """The sections aft of the hinge turn with the tail; one at the hinge itself stays on the body:
    its normal velocity is v + x r along +y (X = 0), not that of a section turned by 30 degrees."""
    x_h = -0.03
    u, v, r = 0.1, 0.02, 0.4
    X, Y, N = crossflow_drag(u, v, r, math.radians(30.0), x_h, np.array([x_h]), np.array([2.0]))
    wn = v + x_h * r
    assert X == 0.0
    assert Y == pytest.approx(-2.0 * abs(wn) * wn, rel=1e-12)
    assert N == pytest.approx(x_h * Y, rel=1e-12)


def test_a_frozen_beat_at_phase_zero_adds_nothing_to_the_still_tail():
    """With the defaults omega = 0 and beat_phase = 0 and no wave number, a beat of any amplitude is
    frozen at psi = 0 along the tail: sections at their mean line (sin psi = 0), not moving
    (h_t = omega A cos psi = 0) and not inclined (h_d = A' sin psi - kappa A cos psi = 0). Resolved at
    that instant, the cross-flow forces are the still tail's."""
    nodes = np.array([0.05, -0.06, -0.1, -0.14])
    weights = np.array([1.0, 0.8, 0.6, 0.3])
    args = (0.12, 0.03, 0.5, math.radians(10.0), -0.04, nodes, weights)
    still = crossflow_drag(*args)
    frozen = crossflow_drag(*args, beat_amplitude=0.02, tail_length=0.15, resolved=True)
    assert frozen == pytest.approx(still, rel=1e-12, abs=1e-18)
    assert still[1] != 0.0


def test_crossflow_quadrature_of_a_scaled_tapering_outline_by_hand():
    """A diamond outline 1 m long, depth 0 at the ends and 0.2 m at mid-length, scaled to a 2 m body:
    the depth at x m from the nose is 2 (0.2 min(x/2, 1 - x/2) / 0.5) = 0.8 min(x/2, 1 - x/2) m. Four
    strips of 0.5 m, centres 0.25, 0.75, 1.25, 1.75 m: depths 0.1, 0.3, 0.3, 0.1 m; weights
    1/2 rho Cd depth dx with rho = 1000, Cd = 2: 50, 150, 150, 50 kg/m; nodes at cg (1 m) minus the
    centres."""
    diamond = BodyOutline.from_columns({"x_m": [0.0, 0.5, 1.0], "depth_m": [0.0, 0.2, 0.0],
                                        "width_m": [0.0, 0.1, 0.0]})
    x, w = crossflow_quadrature(diamond, 2.0, 1.0, 2.0, 1000.0, 2.0, 4)
    np.testing.assert_allclose(x, [0.75, 0.25, -0.25, -0.75], rtol=1e-12)
    np.testing.assert_allclose(w, [50.0, 150.0, 150.0, 50.0], rtol=1e-12)


def test_float32_inputs_are_computed_in_double_precision():
    """A float32 input holds an exact binary number; the result is that number's, in float64:
    rho pi (d/2)^2 for d = float32(0.03), and the servo angle of float32(0.1) rad at 45 deg of travel
    per 23 deg of tail."""
    d = np.array([0.03], dtype=np.float32)
    a = sectional_sway_added_mass(d, 1000.0)
    assert a.dtype == np.float64
    assert a[0] == pytest.approx(1000.0 * math.pi * (float(d[0]) / 2) ** 2, rel=1e-15)
    angle = np.float32(0.1)
    servo = servo_angle_for_tail_angle(np.array([angle]), P)
    assert servo.dtype == np.float64
    assert servo[0] == pytest.approx(float(angle) * 45.0 / math.radians(23.0), rel=1e-15)


def test_outline_and_spheroid_errors_say_where_and_why():
    with pytest.raises(ParameterError, match=r"^fish\.csv: depth_m is not an array of numbers$"):
        BodyOutline.from_columns({"x_m": [0.0, 0.5, 1.0], "depth_m": ["deep", "a", "b"],
                                  "width_m": [0.0, 0.1, 0.0]}, source="fish.csv")
    with pytest.raises(ParameterError, match=r"^fish\.csv: width_m must be one-dimensional, got shape \(1, 3\)$"):
        BodyOutline.from_columns({"x_m": [0.0, 0.5, 1.0], "depth_m": [0.0, 0.2, 0.0],
                                  "width_m": [[0.0, 0.1, 0.0]]}, source="fish.csv")
    # a sphere of diameter 0.3 m holds 0.0141 m^3: one litre more fits no prolate spheroid of that length
    with pytest.raises(ParameterError, match=r"; no prolate spheroid fits$"):
        spheroid_surge_added_mass(volume_m3=0.0151, length_m=0.3, rho=1000.0)
