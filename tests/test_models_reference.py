"""The models' packing and force terms against hand computations: the fin's lift slope at the documented
aspect ratio, the paper model's coast forces worked out for a straight coast, the tail angle in force of
a clipped beat by brute force, and where the consistent coast's stroke starts."""

import math

import numpy as np
import pytest

from thunnus import models
from thunnus.parameters import default_parameters

P = default_parameters()


def test_fin_lift_slope_is_helmbolds_at_the_documented_aspect_ratio():
    """The parameter file gives the fin an aspect ratio of 3.75 (span 0.075 m, area 0.0015 m^2).
    Helmbold's slope 2 pi AR / (2 + sqrt(AR^2 + 4)) there: sqrt(3.75^2 + 4) = 4.25, so
    2 pi 3.75 / 6.25 = 1.2 pi per radian."""
    assert (P.fin_span, P.fin_area) == (0.075, 0.0015)
    p = models.pack_parameters(P, "consistent")
    assert p[models.P_FIN_SLOPE] == pytest.approx(1.2 * math.pi, rel=1e-12)


def test_paper_model_coast_forces_of_a_straight_coast_by_hand():
    """Coasting straight ahead (u = 0.2 m/s, v = r = 0) with the tail held at theta = 0.3 rad to
    starboard: no sway or yaw drag; the fin (l_tail behind the centre of mass when straight, so at
    R = l_tail + x_h from the hinge x_h) lifts L = 1/2 rho A_fin Clift u^2 to port at
    x = x_h - R cos(theta), a moment (R cos(theta) - x_h) L; the rear body, a plate of area A_t with its
    centroid half the tail length Rt behind the hinge, meets the flow at theta: normal flow
    u sin(theta), load D = 1/2 rho Cdy A_t u^2 sin^2(theta) along -(sin, cos), moment D (Rt - x_h cos).
    Both turn the robot to starboard."""
    p = models.pack_parameters(P, "paper")
    u, th = 0.2, 0.3
    x_h = P.cg_from_nose - P.actuation_from_nose
    R = P.l_tail + x_h
    Rt = 0.5 * (P.body_length - P.actuation_from_nose)
    L = 0.5 * P.rho * P.fin_area * P.Clift * u**2
    D = 0.5 * P.rho * P.Cdy * P.tail_side_area * u**2 * math.sin(th) ** 2
    X, Y, N = models.body_forces(0.0, u, 0.0, 0.0, models.MODE_COAST, th, 0.0, p)
    assert X == pytest.approx(-0.5 * P.rho * P.Cdx * P.wetted_area * u**2 - D * math.sin(th), rel=1e-12)
    assert Y == pytest.approx(-L - D * math.cos(th), rel=1e-12)
    assert N == pytest.approx((R * math.cos(th) - x_h) * L + D * (Rt - x_h * math.cos(th)), rel=1e-12)
    assert N > 0


def test_tail_angle_in_force_of_a_clipped_beat_by_brute_force():
    """Swimming in the consistent model at 14 deg (beyond the clipping threshold of about 10.2 deg),
    the tail angle in force is the mean of the servo's played wave clip(b + A sin x, -S, S) mapped back
    to the tail: the servo's full travel S = 45 deg holds the tail at its maximum deflection 23 deg, so
    b = 14 * 45 / 23 deg; A = 25 deg. The mean by a fine uniform grid over one period. Below the
    threshold (5 deg) the angle is the request itself, and the paper model never clips."""
    p = models.pack_parameters(P, "consistent")
    S, A, full = P.servo_max_angle, P.servo_beat_amplitude, P.max_tail_deflection
    assert (S, A, full) == (45.0, 25.0, 23.0)
    request = math.radians(14.0)
    b = 14.0 * S / full
    x = np.linspace(0.0, 2 * math.pi, 400_000, endpoint=False)
    played_mean_deg = np.mean(np.clip(b + A * np.sin(x), -S, S))
    expected = math.radians(played_mean_deg * full / S)
    assert expected < request
    got = models.tail_angle_in_force(0.7, models.MODE_SWIM, request, 0.2, p)
    assert got == pytest.approx(expected, rel=1e-6)
    assert models.tail_angle_in_force(0.7, models.MODE_SWIM, -request, 0.2, p) == pytest.approx(-expected, rel=1e-6)
    assert models.tail_angle_in_force(0.7, models.MODE_SWIM, math.radians(5.0), 0.2, p) == math.radians(5.0)
    paper = models.pack_parameters(P, "paper")
    assert models.tail_angle_in_force(0.7, models.MODE_SWIM, request, 0.2, paper) == request


def test_consistent_coast_stroke_starts_from_the_beats_opposite_extreme():
    """The stroke into a coast at +0.3 rad starts where the beat left the tail, at its port extreme
    -asin(H / (L - a)) (10.3 deg), at rest: at the stroke's first instant the forces are those of a
    stroke that has ended there (held at that angle, at rest). On a straight coast the tail at port
    turns the robot to port (N < 0); a tail starting straight would give no side force or moment."""
    p = models.pack_parameters(P, "consistent")
    from thunnus.hydro.tail import tail_response

    extreme = math.asin(tail_response(P).amplitude / (P.body_length - P.actuation_from_nose))
    assert math.degrees(extreme) == pytest.approx(10.3, abs=0.05)
    t0, duration = 1.0, P.coast_impulse_duration
    start = models.body_forces(t0, 0.2, 0.0, 0.0, models.MODE_COAST_IMPULSE, 0.3, t0, p)
    held = models.body_forces(t0 + 2 * duration, 0.2, 0.0, 0.0, models.MODE_COAST_IMPULSE, -extreme, t0, p)
    assert start == pytest.approx(held, rel=1e-12, abs=1e-15)
    assert start[2] < 0 and start[1] != 0
    # mirrored: a stroke to -0.3 rad starts at the starboard extreme
    mirrored = models.body_forces(t0, 0.2, 0.0, 0.0, models.MODE_COAST_IMPULSE, -0.3, t0, p)
    assert mirrored == pytest.approx((start[0], -start[1], -start[2]), rel=1e-12, abs=1e-15)


def test_paper_model_coast_is_the_glides_drag_plus_fin_lift_and_tail_drag_in_a_sideslip():
    """Coasting with a sideslip (u = 0.2, v = 0.03 m/s, r = 0) at theta = 0.3 rad: every point moves
    through the water at (u, v). The fin lifts 1/2 rho A_fin Clift |V| |V| at right angles to V, to
    port of it: (v, -u) 1/2 rho A_fin Clift |V|; the rear body's normal flow is
    w_n = u sin(theta) + v cos(theta), its load -1/2 rho Cdy A_t |w_n| w_n (sin, cos). The rest is
    the body's drag, that of a glide in the same state (the same k = 1 and coast yaw factor)."""
    p = models.pack_parameters(P, "paper")
    u, v, th = 0.2, 0.03, 0.3
    x_h = P.cg_from_nose - P.actuation_from_nose
    R, Rt = P.l_tail + x_h, 0.5 * (P.body_length - P.actuation_from_nose)
    fin = np.array([x_h - R * math.cos(th), R * math.sin(th)])
    tail = np.array([x_h - Rt * math.cos(th), Rt * math.sin(th)])
    c = 0.5 * P.rho * P.fin_area * P.Clift * math.hypot(u, v)
    lift = np.array([c * v, -c * u])
    wn = u * math.sin(th) + v * math.cos(th)
    load = -0.5 * P.rho * P.Cdy * P.tail_side_area * abs(wn) * wn * np.array([math.sin(th), math.cos(th)])
    moment = fin[0] * lift[1] - fin[1] * lift[0] + tail[0] * load[1] - tail[1] * load[0]
    glide = np.array(models.body_forces(0.0, u, v, 0.0, models.MODE_GLIDE, th, 0.0, p))
    assert glide[1] != 0.0 and glide[2] != 0.0                    # the sideslip's own drag and moment
    coast = np.array(models.body_forces(0.0, u, v, 0.0, models.MODE_COAST, th, 0.0, p))
    np.testing.assert_allclose(coast, glide + [lift[0] + load[0], lift[1] + load[1], moment], rtol=1e-12)


@pytest.mark.parametrize("name", models.MODEL_NAMES)
def test_time_resolved_beat_is_timed_from_the_phase_start(name):
    """The beat's phase is omega (t - phase_start) - phi: a phase that began at 1.1 s has at 1.3 s the
    forces a phase that began at 0 has at 0.2 s (and not those at 2.4 s)."""
    p = models.pack_parameters(P, name, "time_resolved")
    nu = (0.1, 0.01, 0.05)
    late = models.body_forces(1.3, *nu, models.MODE_SWIM, 0.1, 1.1, p)
    early = models.body_forces(0.2, *nu, models.MODE_SWIM, 0.1, 0.0, p)
    assert late == pytest.approx(early, rel=1e-9, abs=1e-15)
    assert late != pytest.approx(models.body_forces(2.4, *nu, models.MODE_SWIM, 0.1, 0.0, p), rel=1e-3)


def test_unknown_thrust_model_message_lists_the_known_ones():
    with pytest.raises(Exception) as info:
        models.pack_parameters(P, "consistent", "instant")
    assert str(info.value) == "model.thrust_model = 'instant': unknown (one of mean, time_resolved)"


def test_consistent_coast_stroke_to_a_straight_tail_stays_straight():
    """A coast whose tail angle is 0 has no stroke: the tail stays straight at rest (the angle
    tail_angle_in_force reports), so a straight coast feels no side force and no yaw moment."""
    p = models.pack_parameters(P, "consistent")
    for dt in (0.0, 0.05, 0.125, 0.3):
        assert models.tail_angle_in_force(1.0 + dt, models.MODE_COAST_IMPULSE, 0.0, 1.0, p) == 0.0
        X, Y, N = models.body_forces(1.0 + dt, 0.2, 0.0, 0.0, models.MODE_COAST_IMPULSE, 0.0, 1.0, p)
        assert X < 0 and Y == 0.0 and N == 0.0


def test_consistent_fin_acts_at_its_centre_of_pressure_behind_the_hinge():
    """Coasting with the tail held at 0.3 rad, the consistent model's forces are the cross-flow
    integral of the outline plus the fin as a wing at its centre of pressure, R = l_tail + x_h behind
    the hinge x_h along the deflected tail: (x_h - R cos(theta), R sin(theta)) (the hydro terms'
    own tests check each)."""
    from thunnus.hydro.drag import crossflow_drag
    from thunnus.hydro.rudder import fin_force

    p = models.pack_parameters(P, "consistent")
    nq = models.QUADRATURE_NODES
    u, v, r, th = 0.2, 0.02, 0.3, 0.3
    x_h = P.cg_from_nose - P.actuation_from_nose
    R = P.l_tail + x_h
    px, py = x_h - R * math.cos(th), R * math.sin(th)
    drag = crossflow_drag(u, v, r, th, x_h, p[models.P_Q0:models.P_Q0 + nq], p[models.P_Q0 + nq:],
                          0.0, 0.0, P.body_length - P.actuation_from_nose, P.tail_slope_factor)
    skin = models.body_forces(0.0, u, 0.0, 0.0, models.MODE_GLIDE, 0.0, 0.0, p)[0] - crossflow_drag(
        u, 0.0, 0.0, 0.0, x_h, p[models.P_Q0:models.P_Q0 + nq], p[models.P_Q0 + nq:])[0]
    fin = fin_force(u, v, r, th, px, py, P.rho, P.fin_area, p[models.P_FIN_SLOPE], math.radians(P.fin_stall_angle),
                    P.fin_normal_coefficient)
    coast = models.body_forces(0.0, u, v, r, models.MODE_COAST, th, 0.0, p)
    np.testing.assert_allclose(coast, np.array(drag) + np.array(fin) + [skin, 0.0, 0.0], rtol=1e-12, atol=1e-15)


def test_consistent_time_resolved_hover_feels_the_beating_tails_cross_flow_drag():
    """Beating in still water (u = v = r = 0, time-resolved): the trailing edge sheds nothing without a
    flow past it, so the side force is the cross-flow drag of the tail's own sections, which oppose
    their lateral motion at each instant: it varies within the beat and is not zero, while its beat
    average vanishes by symmetry (the beat-averaged model's is zero at every instant)."""
    resolved = models.pack_parameters(P, "consistent", "time_resolved")
    period = 1.0 / P.tail_frequency
    t = np.linspace(0.0, period, 64, endpoint=False)
    Y = np.array([models.body_forces(ti, 0.0, 0.0, 0.0, models.MODE_SWIM, 0.0, 0.0, resolved)[1] for ti in t])
    assert np.max(np.abs(Y)) > 1e-4
    assert abs(np.mean(Y)) < 1e-6 * np.max(np.abs(Y))
    mean_p = models.pack_parameters(P, "consistent")
    averaged = models.body_forces(0.1, 0.0, 0.0, 0.0, models.MODE_SWIM, 0.0, 0.0, mean_p)
    assert averaged[1] == pytest.approx(0.0, abs=1e-15)
