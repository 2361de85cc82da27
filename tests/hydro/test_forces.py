"""Drag (eq. 4-5), the compliant tail (eq. 9-10), Lighthill's thrust (eq. 7-8), rudder forces."""

import math

import numpy as np
import pytest

from thunnus.hydro.drag import quadratic_drag, sway_drag_yaw_moment, two_plate_yaw_moment
from thunnus.hydro.rudder import deflected_tail_drag, rudder_lift
from thunnus.hydro.tail import tail_phase, tail_response, tail_tip_amplitude
from thunnus.hydro.thrust import lighthill_mean_thrust, tail_apparent_mass, thrust_force_and_moment
from thunnus.parameters import default_parameters


def test_quadratic_drag_hand_value_and_sign():
    # 1/2 * 1000 * 0.03 * 4 * 0.15 * 0.1^2 = 0.09 N, exactly
    assert quadratic_drag(0.1, 1000.0, 0.03, 0.15, 4.0) == pytest.approx(-0.09, rel=1e-12)
    assert quadratic_drag(-0.1, 1000.0, 0.03, 0.15, 4.0) == pytest.approx(0.09, rel=1e-12)


def test_two_plate_moment_eq5_hand_value():
    r, rho, cd, k = 0.2, 1000.0, 1.9, 1.0
    D1, A1, D2, A2 = 0.088, 0.0048, 0.179, 0.0075
    expected = 0.5 * rho * k * cd * ((r * D1) ** 2 * D1 * A1 + (r * D2) ** 2 * D2 * A2)
    assert two_plate_yaw_moment(r, rho, cd, k, D1, A1, D2, A2) == pytest.approx(-expected, rel=1e-12)
    assert two_plate_yaw_moment(-r, rho, cd, k, D1, A1, D2, A2, 0.25) == pytest.approx(expected / 4, rel=1e-12)


def test_sway_moment_is_weathervane_stable():
    # more area aft: sway to starboard turns the nose to starboard (positive moment)
    assert sway_drag_yaw_moment(0.05, 1000, 1.9, 1, 0.088, 0.0048, 0.179, 0.0075) > 0


def test_lighthill_thrust_against_hand_computation():
    p = default_parameters()
    m_l = tail_apparent_mass(p.fin_span, p.rho)
    assert m_l == pytest.approx(1000 * math.pi * 0.075**2 / 4, rel=1e-12)   # 4.418 kg/m
    H, Hp, w, kap, U = 0.026, 0.35, 4 * math.pi, 6.0, 0.115
    by_hand = m_l / 4 * (H**2 * (w**2 - kap**2 * U**2) - U**2 * Hp**2)
    assert lighthill_mean_thrust(m_l, H, Hp, w, kap, U) == pytest.approx(by_hand, rel=1e-12)
    assert by_hand == pytest.approx(0.1157, rel=2e-3)   # 4.418/4 * (6.76e-4 * 157.4 - 1.62e-3)


def test_thrust_resolution_signs():
    X, Y, N = thrust_force_and_moment(1.0, math.radians(10), 0.16)
    assert X == pytest.approx(math.cos(math.radians(10)))
    assert Y < 0 and N > 0     # tail to starboard: thrust to port, yaw to starboard
    assert N == pytest.approx(0.16 * math.sin(math.radians(10)))


def test_tail_amplitude_is_dimensionally_consistent_and_resonant():
    p = default_parameters()
    tr = tail_response(p)
    # resonance: phase near pi/2 at 2 Hz with the shipped stiffness (model-notes)
    assert tr.phase == pytest.approx(math.pi / 2, abs=0.1)
    # the thrust-drag balance behind 0.43 BL/s needs H of about 26 mm (model-notes)
    assert tr.amplitude == pytest.approx(0.026, rel=0.05)
    assert tr.wave_number == pytest.approx(tr.phase / p.body_length)
    # scaling every term by the same units changes nothing: check linearity in M and the static limit
    args = dict(modulus=4e6, second_moment=1e-7, viscosity=0.0, section_area=1e-3, material_density=1000.0,
                tail_added_mass=0.0, body_length=0.3, actuation_from_nose=0.1)
    static = tail_tip_amplitude(0.1, omega=0.0, **args)
    # static cantilever-like limit of the corrected eq. (9): H = M (l-a)^2 / (E I)
    assert static == pytest.approx(0.1 * 0.2**2 / (4e6 * 1e-7), rel=1e-12)
    assert tail_tip_amplitude(0.2, omega=0.0, **args) == pytest.approx(2 * static)
    assert tail_phase(0.1, omega=0.0, **args) == 0.0


def test_rudder_and_tail_drag_turn_the_same_way_as_thrust():
    p = default_parameters()
    th = math.radians(23)
    _, _, n_lift = rudder_lift(0.1, 0.0, 0.0, th, rho=1000, fin_area=p.fin_area, lift_coefficient=0.5,
                               px=-0.16, py=0.05)
    _, _, n_drag = deflected_tail_drag(0.1, 0.0, 0.0, th, rho=1000, tail_area=0.005, drag_coefficient=1.9,
                                       px=-0.1, py=0.03)
    assert n_lift > 0 and n_drag > 0
    fx, fy, _ = rudder_lift(0.1, 0.0, 0.0, th, rho=1000, fin_area=1.5e-3, lift_coefficient=0.5, px=-0.16, py=0)
    # lift perpendicular to the flow with the magnitude 1/2 rho A Cl U^2
    assert np.hypot(fx, fy) == pytest.approx(0.5 * 1000 * 1.5e-3 * 0.5 * 0.01, rel=1e-12)
    assert fx == pytest.approx(0.0, abs=1e-15)
