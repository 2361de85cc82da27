"""The one landmark definition and angle wrapping (thunnus.geometry), and model-vs-measurement alignment."""

from __future__ import annotations

import math

import numpy as np
import pytest

from thunnus.compare import align_track, common_window, compare_metrics, model_reference_point
from thunnus.errors import ParameterError
from thunnus.geometry import (
    beat_average,
    body_axis_point,
    landmark_arrays,
    landmarks,
    unwrap_angle,
    wrap_angle,
)


def test_wrap_and_unwrap_across_gaps() -> None:
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(wrap_angle([7.0, -7.0]), [7.0 - 2 * math.pi, -7.0 + 2 * math.pi])
    true = np.linspace(0.0, 4 * math.pi, 41)
    wrapped = np.asarray(wrap_angle(true))
    wrapped[[5, 6, 20]] = np.nan
    out = unwrap_angle(wrapped)
    ok = np.isfinite(wrapped)
    np.testing.assert_allclose(out[ok], true[ok], atol=1e-12)
    assert np.isnan(out[[5, 6, 20]]).all()


def test_landmarks_of_a_bent_midline() -> None:
    # straight front half along +x (nose at x = 1), then the tail bent to +y (starboard)
    front = np.stack([np.linspace(1.0, 0.0, 11), np.zeros(11)], axis=1)
    angle = 0.3
    back = np.stack([-np.linspace(0, 1, 11)[1:] * math.cos(angle), np.linspace(0, 1, 11)[1:] * math.sin(angle)], 1)
    line = np.concatenate([front, back])
    lm = landmarks(line)
    np.testing.assert_allclose(lm.mid, [0.0, 0.0], atol=1e-12)  # half of the 2.0 arc
    assert lm.heading == pytest.approx(0.0)
    # tail segment from 0.75 of the arc to the tip lies along the bent tail: tail angle = its bend
    assert lm.tail_angle == pytest.approx(angle)
    many = landmark_arrays(np.stack([line, line[::-1] * 0 + np.nan]))
    np.testing.assert_allclose(many["mid"][0], lm.mid)
    assert np.isnan(many["mid"][1]).all() and np.isnan(many["heading"][1])


def test_beat_average_removes_a_sway_of_the_period() -> None:
    t = np.arange(0.0, 3.0, 1 / 29.97)
    path = 0.2 + 0.1 * t
    sway = 0.003 * np.sin(2 * math.pi * 2.0 * t + 0.4)
    avg = beat_average(t, path + sway, 0.5)
    ok = np.isfinite(avg)
    assert ok.sum() > 0.8 * t.size
    np.testing.assert_allclose(avg[ok], path[ok], atol=1e-9)
    assert np.isnan(avg[t < 0.24]).all() and np.isnan(avg[t > t[-1] - 0.24]).all()
    gap = (path + sway).copy()
    gap[40] = np.nan
    assert np.isnan(beat_average(t, gap, 0.5)[35:46]).all()  # within half a period of a gap
    np.testing.assert_array_equal(beat_average(t, path, None), path)


def test_model_reference_point_and_body_axis() -> None:
    x, y = body_axis_point(1.0, 2.0, math.pi / 2, 0.1)
    assert (float(x), float(y)) == pytest.approx((1.0, 1.9))
    mx, my = model_reference_point([1.0], [2.0], [0.0], 0.267, 0.088, "mid")
    assert mx[0] == pytest.approx(1.0 - (0.1335 - 0.088))
    with pytest.raises(ParameterError, match="--reference"):
        model_reference_point([1.0], [2.0], [0.0], 0.267, 0.088, "tail")


def test_rigid_alignment_recovers_a_rotation_and_shift() -> None:
    t = np.linspace(0.0, 4.0, 81)
    xm, ym = 0.5 + 0.6 * np.sin(0.25 * t), 0.3 + 0.6 * (1 - np.cos(0.25 * t))
    a, shift = math.radians(12.0), np.array([0.4, -0.2])
    c, s = math.cos(-a), math.sin(-a)
    p = np.stack([xm, ym], 1) - shift
    xt, yt = c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]  # the model's path seen in the track's frame
    fit = align_track("px-per-m", t, xt, yt, t, xm, ym, (0.0, 4.0))
    assert fit.kind == "rigid-fit" and math.degrees(fit.angle_rad) == pytest.approx(12.0, abs=1e-6)
    bx, by, _ = fit.apply(xt, yt, np.zeros_like(t))
    np.testing.assert_allclose(bx, xm, atol=1e-9)
    np.testing.assert_allclose(by, ym, atol=1e-9)
    assert align_track("tank-corners", t, xt, yt, t, xm, ym, (0.0, 4.0)).kind == "tank-frame"
    assert align_track("px-per-m", t, xt, yt, t, xm, ym, (0, 4), origin_m=(0.1, 0.2)).shift_m == (-0.1, -0.2)


def test_window_and_metric_table() -> None:
    assert common_window([0, 5], [1, 6], (2.0, 10.0), "trk") == (2.0, 5.0)
    with pytest.raises(ParameterError, match="do not overlap"):
        common_window([0, 1], [2, 3], None, "trk")
    table = compare_metrics({"speed_BL_per_s": 0.5, "turning_radius_BL": None}, {"speed_BL_per_s": 0.55})
    assert table["speed_BL_per_s"]["relative_error"] == pytest.approx(0.1)
    assert table["turning_radius_BL"]["error"] is None
