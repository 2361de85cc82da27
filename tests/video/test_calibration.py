"""Pixel <-> tank calibration: homography from the tank corners, uniform scale, none."""

from __future__ import annotations

import numpy as np
import pytest

from thunnus.errors import ParameterError
from thunnus.video.calibration import Calibration, calibration_from_options, convex_in_order

# The renderer's default camera: 720 x 480, tank 2.5 m x 0.6 m axis-aligned at 280 px/m.
DEFAULT_CORNERS = "9.5,155.5,709.5,155.5,709.5,323.5,9.5,323.5"


def test_corners_map_to_the_tank_corners() -> None:
    cal = Calibration.from_tank_corners(DEFAULT_CORNERS, "2.5,0.6")
    corners = np.array(DEFAULT_CORNERS.split(","), float).reshape(4, 2)
    np.testing.assert_allclose(cal.to_output(corners), [[0, 0], [2.5, 0], [2.5, 0.6], [0, 0.6]], atol=1e-12)
    assert cal.units == "m" and cal.calibrated
    assert cal.px_per_m == pytest.approx(280.0)
    np.testing.assert_allclose(cal.to_pixels(cal.to_output(corners)), corners, atol=1e-9)


def test_perspective_corners_are_exact_and_straight_lines_stay_straight() -> None:
    corners = np.array([[40.0, 100.0], [690.0, 140.0], [660.0, 330.0], [70.0, 300.0]])
    cal = Calibration.from_tank_corners(corners.ravel(), (2.5, 0.6))
    np.testing.assert_allclose(cal.to_output(corners), [[0, 0], [2.5, 0], [2.5, 0.6], [0, 0.6]], atol=1e-9)
    # the tank's centre line y = 0.3 m maps to a straight pixel line (a homography keeps lines)
    line = cal.to_pixels(np.column_stack([np.linspace(0, 2.5, 7), np.full(7, 0.3)]))
    d = line - line[0]
    cross = d[:, 0] * d[-1, 1] - d[:, 1] * d[-1, 0]
    assert np.max(np.abs(cross)) < 1e-6 * np.hypot(*d[-1]) ** 2


def test_non_convex_corners_are_refused() -> None:
    bow_tie = "0,0,100,0,0,50,100,50"  # edges cross
    with pytest.raises(ParameterError, match="tank corners do not form a convex quadrilateral"):
        Calibration.from_tank_corners(bow_tie)
    dented = "0,0,100,0,50,10,0,50"
    with pytest.raises(ParameterError, match="convex"):
        Calibration.from_tank_corners(dented)
    assert not convex_in_order(np.zeros((4, 2)))
    assert convex_in_order(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]))
    assert convex_in_order(np.array([[0, 0], [0, 1], [1, 1], [1, 0]]))  # either winding


@pytest.mark.parametrize("text", ["1,2,3", "a,b,c,d,e,f,g,h", "1,2,3,4,5,6,7,nan"])
def test_bad_corner_text(text: str) -> None:
    with pytest.raises(ParameterError, match="--tank-corners"):
        Calibration.from_tank_corners(text)


def test_scale_and_none() -> None:
    cal = Calibration.from_scale(200.0)
    np.testing.assert_allclose(cal.to_output(np.array([[200.0, 100.0]])), [[1.0, 0.5]])
    none = Calibration.uncalibrated()
    assert none.units == "px" and not none.calibrated
    np.testing.assert_allclose(none.to_output(np.array([[3.0, 4.0]])), [[3.0, 4.0]])
    assert "pixels" in none.describe()
    nan = none.to_output(np.array([[np.nan, np.nan]]))
    assert np.all(np.isnan(nan))
    with pytest.raises(ParameterError, match="--px-per-m"):
        Calibration.from_scale(0)


def test_options() -> None:
    assert calibration_from_options().kind == "none"
    assert calibration_from_options(px_per_m=100).kind == "px-per-m"
    assert calibration_from_options(DEFAULT_CORNERS).tank_size_m == (2.5, 0.6)
    with pytest.raises(ParameterError, match="not both"):
        calibration_from_options(DEFAULT_CORNERS, px_per_m=100)
    with pytest.raises(ParameterError, match="--tank-size"):
        calibration_from_options(tank_size="2,1")
    with pytest.raises(ParameterError, match="--tank-size"):
        calibration_from_options(DEFAULT_CORNERS, tank_size="2.5,-1")
    d = calibration_from_options(DEFAULT_CORNERS).to_dict()
    assert d["units"] == "m" and len(d["tank_corners_px"]) == 4


def test_jacobian_and_rectifier() -> None:
    corners = np.array([[40.0, 100.0], [690.0, 140.0], [660.0, 330.0], [70.0, 300.0]])
    cal = Calibration.from_tank_corners(corners.ravel(), (2.5, 0.6))
    p = np.array([300.0, 220.0])
    eps = 1e-3
    numeric = np.column_stack(
        [
            (cal.to_output(p + [eps, 0]) - cal.to_output(p - [eps, 0])) / (2 * eps),
            (cal.to_output(p + [0, eps]) - cal.to_output(p - [0, eps])) / (2 * eps),
        ]
    )
    np.testing.assert_allclose(cal.jacobian(p), numeric, rtol=1e-6)
    rect = cal.rectifier()
    assert rect is not None
    assert abs(np.linalg.det(rect(*p))) == pytest.approx(1.0)
    assert Calibration.from_scale(100).rectifier() is None
    assert Calibration.uncalibrated().rectifier() is None
