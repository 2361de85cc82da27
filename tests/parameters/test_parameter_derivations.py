"""The shipped estimates against their stated derivations, recomputed here from independent inputs.

A value and its range come from the same TOML, so checking one against the other only checks the
file's consistency. Here each estimate whose source names a derivation is recomputed: geometric
fractions of the paper's body length, areas and moments integrated from the shipped outline CSV
(read with pandas, integrated with the trapezoid rule, not through thunnus's hydro code), servo
conventions, and Table I via the paper's own numbers.
"""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from paper import paper_results
from thunnus.parameters import default_parameters

P = default_parameters()
OUTLINE = pd.read_csv(Path(__file__).resolve().parents[2] / "src" / "thunnus" / "data"
                      / "body_outline.csv", comment="#")
X, DEPTH, WIDTH = (OUTLINE[c].to_numpy(dtype=float) for c in ("x_m", "depth_m", "width_m"))


def _side_area(lo, hi):
    """Side (depth) silhouette between lo and hi from the nose [m^2], trapezoids split at the ends."""
    grid = np.union1d(X[(X > lo) & (X < hi)], [lo, hi])
    return float(np.trapezoid(np.interp(grid, X, DEPTH), grid))


def test_body_length_is_the_papers_and_the_outlines():
    L = paper_results()["vehicle"]["body_length_m"]
    assert P.body_length == L and X[-1] == pytest.approx(L, rel=1e-9) and X[0] == 0.0


@pytest.mark.parametrize(("key", "fraction"), [
    ("cg_from_nose", 0.33),          # 0.33 L
    ("actuation_from_nose", 0.45),   # a = 0.45 L
    ("fin_span", 0.28),              # 0.28 L
])
def test_fractions_of_the_body_length(key, fraction):
    assert getattr(P, key) == pytest.approx(fraction * 0.267, rel=0.01)


def test_plate_lengths_of_eq5_are_the_distances_to_nose_and_tail_tip():
    assert P.plate_D1 == pytest.approx(P.cg_from_nose, rel=1e-9)
    assert P.plate_D2 == pytest.approx(P.body_length - P.cg_from_nose, rel=1e-9)


def test_tail_moment_arm_reaches_the_fin_centre_of_pressure():
    # the fin's centre of pressure about 0.94 L from the nose
    assert P.l_tail == pytest.approx(0.94 * 0.267 - P.cg_from_nose, rel=0.03)


def test_fin_area_is_a_lunate_fin_of_aspect_ratio_3_75():
    assert P.fin_area == pytest.approx(P.fin_span**2 / 3.75, rel=0.01)


@pytest.mark.parametrize(("key", "lo", "hi"), [
    ("presented_area", 0.0, 0.267),                  # the whole side silhouette
    ("plate_A1", 0.0, 0.088),                        # ahead of the centre of mass
    ("plate_A2", 0.088, 0.267),                      # aft of it
    ("tail_side_area", 0.120, 0.267),                # aft of the actuation point
])
def test_side_areas_integrated_from_the_outline(key, lo, hi):
    assert getattr(P, key) == pytest.approx(_side_area(lo, hi), rel=0.03)


def test_wetted_area_is_the_outlines_body_surface():
    """Sections are ellipses of the outline's depth and width (Ramanujan's perimeter); the body ends
    at the peduncle, 0.85 L, where the fin begins (its faces are not in Cdx's area)."""
    a, b = DEPTH / 2, WIDTH / 2
    perimeter = math.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))
    body = X <= 0.85 * 0.267
    surface = float(np.trapezoid(perimeter[body], X[body]))
    assert P.wetted_area == pytest.approx(surface, rel=0.06)
    assert P.wetted_area == pytest.approx(0.4 * 0.267**2, rel=0.10)       # the rule of thumb 0.4 L^2


def test_coasting_yaw_drag_factor_is_the_outlines_cross_flow_integral():
    xi = X - P.cg_from_nose
    integral = float(np.trapezoid(DEPTH * np.abs(xi) ** 3, X))
    printed = P.plate_D1**3 * P.plate_A1 + P.plate_D2**3 * P.plate_A2
    assert P.yaw_drag_factor_coast == pytest.approx(integral / printed, rel=0.02)


def test_servo_conventions():
    assert P.servo_pulse_per_degree == pytest.approx(1000.0 / 100.0)    # 1000-2000 us over 100 degrees
    assert P.servo_neutral_pulse == 1500.0
    assert P.pwm_frame_period == pytest.approx(1 / 50)                   # the 50 Hz servo frame


def test_coast_impulse_is_half_a_tail_beat():
    assert P.coast_impulse_duration == pytest.approx(0.5 / paper_results()["vehicle"]["tail_frequency_hz"])
