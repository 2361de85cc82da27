"""thunnus.geometry against hand computations: wrapping identities, landmarks of known polylines, exact
averages of piecewise-linear series (the references are worked out in the comments, not by the code)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from thunnus.geometry import (
    MID_BODY_FRACTION,
    TAIL_SEGMENT_FRACTION,
    beat_average,
    body_axis_point,
    heading_angle,
    landmark_arrays,
    landmarks,
    point_at_arc_fraction,
    points_at_arc_fraction,
    tail_angle,
    unwrap_angle,
    wrap_angle,
)

# --- angles -------------------------------------------------------------------------------------------


def test_wrap_angle_maps_into_minus_pi_to_pi_and_keeps_the_angle_modulo_two_pi() -> None:
    a = np.linspace(-20.0, 20.0, 401)
    w = np.asarray(wrap_angle(a))
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    # same direction: cos and sin unchanged
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    # inside the interval an angle is left as it is
    inside = np.linspace(-3.1, 3.1, 63)
    np.testing.assert_allclose(wrap_angle(inside), inside, atol=1e-15)


def test_wrap_angle_half_turn_ends_and_scalar_type() -> None:
    assert wrap_angle(math.pi) == -math.pi  # the interval is closed at -pi, open at +pi
    assert wrap_angle(-math.pi) == -math.pi
    assert wrap_angle(0.0) == 0.0
    assert wrap_angle(2 * math.pi + 0.5) == pytest.approx(0.5, abs=1e-12)
    assert wrap_angle(-2 * math.pi - 0.5) == pytest.approx(-0.5, abs=1e-12)
    assert type(wrap_angle(1.0)) is float
    assert isinstance(wrap_angle([1.0]), np.ndarray)
    assert math.isnan(wrap_angle(float("nan")))


def test_unwrap_angle_of_only_gaps_is_all_nan_and_keeps_the_first_value() -> None:
    out = unwrap_angle([np.nan, np.nan, np.nan])
    assert out.shape == (3,) and np.isnan(out).all()
    # a series starting at 3 rad that steps by +0.5 rad each sample, wrapped: unwrapped it climbs on
    true = 3.0 + 0.5 * np.arange(6)
    out = unwrap_angle(np.concatenate([[np.nan], wrap_angle(true)]))
    assert math.isnan(out[0])
    np.testing.assert_allclose(out[1:], true, atol=1e-12)


def test_heading_angle_of_hand_picked_vectors() -> None:
    mid = np.array([1.0, 2.0])
    assert heading_angle(mid + [3.0, 4.0], mid) == pytest.approx(math.atan2(4.0, 3.0))  # 0.9273 rad
    assert heading_angle(mid + [0.0, 2.0], mid) == pytest.approx(math.pi / 2)  # towards +y
    assert heading_angle(mid + [0.0, -2.0], mid) == pytest.approx(-math.pi / 2)
    assert heading_angle(mid + [-1.0, 0.0], mid) == math.pi  # (-pi, pi]: the half turn is +pi
    assert type(heading_angle(mid + [1.0, 0.0], mid)) is float
    many = heading_angle([[1.0, 1.0], [0.0, -1.0], [np.nan, 0.0]], [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose(many[:2], [math.pi / 4, -math.pi / 2])
    assert math.isnan(many[2])


def test_tail_angle_by_hand_positive_to_starboard_and_wrapped() -> None:
    # heading 0 (along +x), tail segment from P75 (0, 0) to the tip (-1, 1): tip on the +y side, 45 deg
    assert tail_angle(0.0, [0.0, 0.0], [-1.0, 1.0]) == pytest.approx(math.pi / 4)
    assert tail_angle(0.0, [0.0, 0.0], [-1.0, -1.0]) == pytest.approx(-math.pi / 4)
    # heading pi/2 (along +y), tail straight behind at (0, -1): zero
    assert tail_angle(math.pi / 2, [0.0, 0.0], [0.0, -1.0]) == pytest.approx(0.0, abs=1e-15)
    # heading 3 rad, back direction -3 rad (just past -pi): the difference 6 rad wraps to 6 - 2 pi
    p75 = np.array([0.0, 0.0])
    tip = -np.array([math.cos(-3.0), math.sin(-3.0)])
    assert tail_angle(3.0, p75, tip) == pytest.approx(6.0 - 2 * math.pi)
    out = tail_angle(np.array([0.0, 0.0]), np.zeros((2, 2)), np.array([[-1.0, 1.0], [-2.0, 0.0]]))
    np.testing.assert_allclose(out, [math.pi / 4, 0.0], atol=1e-15)


# --- arc-length points ----------------------------------------------------------------------------------

# an L of two unequal legs: (0, 0) -> (3, 0) -> (3, 4), arc length 7
ELL = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])


@pytest.mark.parametrize(
    ("fraction", "expected"),
    [
        (0.0, (0.0, 0.0)),
        (1 / 7, (1.0, 0.0)),
        (3 / 7, (3.0, 0.0)),  # exactly at the corner
        (0.5, (3.0, 0.5)),  # 3.5 along: 0.5 up the second leg
        (6 / 7, (3.0, 3.0)),
        (1.0, (3.0, 4.0)),
    ],
)
def test_point_at_arc_fraction_of_an_l_shaped_line(fraction: float, expected: tuple[float, float]) -> None:
    point, length = points_at_arc_fraction(ELL, fraction)
    np.testing.assert_allclose(point, expected, atol=1e-12)
    assert length == pytest.approx(7.0)
    assert point.shape == (2,) and np.ndim(length) == 0
    np.testing.assert_allclose(point_at_arc_fraction(ELL, fraction), expected, atol=1e-12)


def test_points_at_arc_fraction_of_a_polygon_approximating_a_circle() -> None:
    # a regular 720-gon inscribed in the unit circle, from angle 0 counter-clockwise: its length is
    # 720 * 2 sin(pi / 720), and the point at fraction f lies (to within the chord sag) at angle 2 pi f
    n = 720
    ang = np.linspace(0.0, 2 * math.pi, n + 1)
    circle = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    for f in (0.1, 0.25, 0.37, 0.5, 0.9):
        p, length = points_at_arc_fraction(circle, f)
        assert length == pytest.approx(n * 2 * math.sin(math.pi / n), rel=1e-12)
        np.testing.assert_allclose(p, [math.cos(2 * math.pi * f), math.sin(2 * math.pi * f)], atol=2e-5)


def test_points_at_arc_fraction_with_repeated_points_and_a_zero_length_line() -> None:
    # a duplicated vertex in the middle and at the end: zero-length segments are skipped
    line = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0]])
    np.testing.assert_allclose(points_at_arc_fraction(line, 0.5)[0], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(points_at_arc_fraction(line, 0.75)[0], [1.0, 0.5], atol=1e-15)
    np.testing.assert_allclose(points_at_arc_fraction(line, 1.0)[0], [1.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(points_at_arc_fraction(line, 0.0)[0], [0.0, 0.0], atol=1e-15)
    # every point the same: the length is 0 and every fraction gives that point
    dot = np.full((4, 2), 2.5)
    for f in (0.0, 0.5, 1.0):
        p, length = points_at_arc_fraction(dot, f)
        np.testing.assert_array_equal(p, [2.5, 2.5])
        assert length == 0.0


def test_points_at_arc_fraction_row_by_row_with_a_nan_row() -> None:
    straight = np.stack([np.linspace(0.0, 2.0, 5), np.zeros(5)], axis=1)  # length 2 along +x
    broken = ELL.copy()
    broken = np.concatenate([broken, [[3.0, 5.0], [4.0, 5.0]]])  # length 9: ... (3, 5), (4, 5)
    nan_row = broken.copy()
    nan_row[2, 1] = np.nan
    lines = np.stack([np.concatenate([straight[:3], straight[3:]]), broken, nan_row])
    points, lengths = points_at_arc_fraction(lines, 0.5)
    assert points.shape == (3, 2) and lengths.shape == (3,)
    np.testing.assert_allclose(points[0], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(points[1], [3.0, 1.5], atol=1e-15)  # 4.5 along: 1.5 up the second leg
    np.testing.assert_allclose(lengths[:2], [2.0, 9.0])
    assert np.isnan(points[2]).all() and np.isnan(lengths[2])
    # the NaN row does not disturb the others at the ends either
    np.testing.assert_allclose(points_at_arc_fraction(lines, 1.0)[0][:2], [[2.0, 0.0], [4.0, 5.0]])
    np.testing.assert_allclose(points_at_arc_fraction(lines, 0.0)[0][:2], [[0.0, 0.0], [0.0, 0.0]])


# --- landmarks -------------------------------------------------------------------------------------------


def _bent(heading: float, bend: float, n_front: int = 9, n_back: int = 9) -> np.ndarray:
    """A midline of length 4 whose front 3 (nose to 0.75) is straight along ``heading`` and whose last 1
    is bent by ``bend`` to starboard; the nose at (10, 20)."""
    d = np.array([math.cos(heading), math.sin(heading)])
    n = np.array([-d[1], d[0]])  # starboard (+y side of the heading)
    nose = np.array([10.0, 20.0])
    front = nose - np.linspace(0.0, 3.0, n_front)[:, None] * d
    s = np.linspace(0.0, 1.0, n_back)[1:, None]
    back = front[-1] - s * (math.cos(bend) * d - math.sin(bend) * n)
    return np.concatenate([front, back])


@pytest.mark.parametrize(("heading", "bend"), [(0.0, 0.3), (2.0, -0.5), (-2.5, 0.8), (math.pi / 2, 0.0)])
def test_landmarks_of_a_straight_body_with_a_bent_tail(heading: float, bend: float) -> None:
    line = _bent(heading, bend)
    d = np.array([math.cos(heading), math.sin(heading)])
    lm = landmarks(line)
    np.testing.assert_allclose(lm.nose, [10.0, 20.0])
    np.testing.assert_allclose(lm.mid, np.array([10.0, 20.0]) - 2.0 * d, atol=1e-12)  # 2 of 4 along
    np.testing.assert_allclose(lm.tail, line[-1])
    assert lm.heading == pytest.approx(heading, abs=1e-12)
    assert lm.tail_angle == pytest.approx(bend, abs=1e-12)
    assert type(lm.heading) is float and type(lm.tail_angle) is float
    marks = landmark_arrays(line[None])
    np.testing.assert_allclose(marks["p75"][0], np.array([10.0, 20.0]) - 3.0 * d, atol=1e-12)
    assert marks["length"][0] == pytest.approx(4.0)


def test_landmark_fractions_are_half_and_three_quarters() -> None:
    assert MID_BODY_FRACTION == 0.5 and TAIL_SEGMENT_FRACTION == 0.75


def test_landmarks_heading_of_a_body_pointing_along_minus_x_is_minus_pi() -> None:
    line = np.stack([np.linspace(0.0, 1.0, 5), np.zeros(5)], axis=1)  # nose at 0, body along +x behind
    assert landmarks(line).heading == -math.pi  # [-pi, pi): wrapped
    assert landmark_arrays(line[None])["heading"][0] == math.pi  # (-pi, pi]: as arctan2 gives it


def test_landmark_arrays_nan_rows_and_the_input_left_untouched() -> None:
    good = _bent(0.4, 0.2)
    bad = good.copy()
    bad[5] = np.nan  # one point inside the line missing: every landmark of the row is NaN
    lines = np.stack([good, bad])
    before = lines.copy()
    marks = landmark_arrays(lines)
    np.testing.assert_array_equal(lines, before)  # the caller's array is not written to
    for key in ("nose", "mid", "p75", "tail"):
        assert marks[key].shape == (2, 2)
        assert np.isnan(marks[key][1]).all(), key
        assert np.isfinite(marks[key][0]).all(), key
    for key in ("length", "heading", "tail_angle"):
        assert marks[key].shape == (2,) and math.isnan(marks[key][1]), key
    np.testing.assert_allclose(marks["nose"][0], good[0])
    np.testing.assert_allclose(marks["tail"][0], good[-1])
    assert marks["heading"][0] == pytest.approx(0.4)
    assert marks["tail_angle"][0] == pytest.approx(0.2)


def test_body_axis_point_behind_a_three_four_five_heading() -> None:
    psi = math.atan2(3.0, 4.0)  # cos 0.8, sin 0.6
    x, y = body_axis_point(1.0, 2.0, psi, 5.0)
    assert (float(x), float(y)) == pytest.approx((1.0 - 4.0, 2.0 - 3.0))
    xs, ys = body_axis_point([0.0, 1.0], [0.0, 1.0], [0.0, math.pi], 0.5)
    np.testing.assert_allclose(xs, [-0.5, 1.5], atol=1e-15)
    np.testing.assert_allclose(ys, [0.0, 1.0], atol=1e-15)


# --- beat average ----------------------------------------------------------------------------------------


def test_beat_average_of_a_hat_by_hand() -> None:
    # y is a hat: 0 at t = 0, 1, 3, 4 and 1 at t = 2, linear in between. Period 1 s:
    # t = 1: mean over [0.5, 1.5] = area of the ramp from 1 to 1.5 (0.5 * 0.5 * 0.5) / 1 = 0.125;
    # t = 2: mean over [1.5, 2.5] = 2 * (0.5 * (0.5 + 1) / 2) = 0.75; t = 3 as t = 1; the ends NaN.
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    y = np.array([0.0, 0.0, 1.0, 0.0, 0.0])
    out = beat_average(t, y, 1.0)
    assert np.isnan(out[[0, 4]]).all()
    np.testing.assert_allclose(out[1:4], [0.125, 0.75, 0.125], atol=1e-15)
    # period 2 s: t = 2 averages [1, 3], the whole hat: area 1 / 2 = 0.5; t = 1 averages [0, 2], exactly
    # up to the first sample: half the hat, 0.5 / 2 = 0.25; t = 3 likewise; t = 0 and t = 4 NaN
    out = beat_average(t, y, 2.0)
    np.testing.assert_allclose(out[1:4], [0.25, 0.5, 0.25], atol=1e-15)
    assert np.isnan(out[[0, 4]]).all()


def test_beat_average_on_an_uneven_grid_by_hand() -> None:
    # y = t^2 sampled at t = 0, 0.5, 2, 3, 3.5, 5 (piecewise linear between). Period 2 s at t = 2:
    # [1, 3] = [1, 2] on the chord 0.25 -> 4 (slope 2.5: y(1) = 1.5, mean (1.5 + 4) / 2 = 2.75)
    # plus [2, 3] on the chord 4 -> 9 (mean 6.5): (2.75 + 6.5) / 2 = 4.625
    t = np.array([0.0, 0.5, 2.0, 3.0, 3.5, 5.0])
    out = beat_average(t, t**2, 2.0)
    np.testing.assert_allclose(out[2], 4.625, atol=1e-12)
    # t = 3: [2, 4] = [2, 3] mean 6.5, [3, 3.5] chord 9 -> 12.25 mean 10.625 (x 0.5),
    # [3.5, 4] on the chord 12.25 -> 25 (slope 8.5: y(4) = 16.5) mean 14.375 (x 0.5):
    # (6.5 + 0.5 * 10.625 + 0.5 * 14.375) / 2 = 9.5
    np.testing.assert_allclose(out[3], 9.5, atol=1e-12)
    assert np.isnan(out[[0, 1, 5]]).all()
    # 3.5: [2.5, 4.5]: 2.5..3 on 4->9 (y(2.5)=6.5, mean 7.75, x0.5), 3..3.5 (mean 10.625, x0.5),
    # 3.5..4.5 on 12.25->25 (y(4.5)=20.75, mean 16.5): (3.875 + 5.3125 + 16.5) / 2 = 12.84375
    np.testing.assert_allclose(out[4], 12.84375, atol=1e-12)


def test_beat_average_keeps_samples_exactly_half_a_period_from_an_end() -> None:
    # binary-exact times: t = 0.25 is exactly half of the 0.5 s period from the first sample
    t = np.arange(0.0, 2.0 + 1e-9, 0.25)
    y = 3.0 - 2.0 * t  # a line averages to itself
    out = beat_average(t, y, 0.5)
    assert math.isnan(out[0]) and math.isnan(out[-1])
    np.testing.assert_allclose(out[1:-1], y[1:-1], atol=1e-12)


def test_beat_average_of_points_in_two_columns() -> None:
    # a straight path with a sideways sway of the beat period, different in x and y: the averages are
    # the path in both columns (12 samples a period: the trapezoids of a sampled sinusoid sum to zero over
    # a period); a NaN in one column of a sample blanks both columns around it
    t = np.arange(72) / 24
    path = np.stack([0.1 + 0.2 * t, 0.5 - 0.1 * t], axis=1)
    sway = np.stack([0.01 * np.sin(2 * math.pi * 2.0 * t), 0.02 * np.cos(2 * math.pi * 2.0 * t + 1.0)], axis=1)
    out = beat_average(t, path + sway, 0.5)
    assert out.shape == path.shape
    ok = np.isfinite(out).all(axis=1)
    assert ok.sum() > 0.8 * t.size
    np.testing.assert_allclose(out[ok], path[ok], atol=1e-9)
    gapped = path + sway
    gapped[30, 1] = np.nan
    out = beat_average(t, gapped, 0.5)
    assert np.isnan(out[25:36]).all()
    np.testing.assert_allclose(out[45:60], path[45:60], atol=1e-9)  # farther than half a period: kept


def test_beat_average_nan_time_is_a_gap() -> None:
    t = np.arange(0.0, 3.0, 0.125)
    y = 1.0 + 0.5 * t
    tt = t.copy()
    tt[12] = np.nan
    out = beat_average(tt, y, 0.5)
    # the runs 0..1.375 s and 1.625..2.875 s, each averaged on its own: within 0.25 s of an end, NaN
    assert np.isnan(out[10:15]).all() and np.isnan(out[[0, 1, 22, 23]]).all()
    np.testing.assert_allclose(out[2:10], y[2:10], atol=1e-12)
    np.testing.assert_allclose(out[15:22], y[15:22], atol=1e-12)


@pytest.mark.parametrize("period", [None, 0.0, -0.5, float("nan"), float("inf")])
def test_beat_average_without_a_usable_period_returns_a_copy(period: float | None) -> None:
    t = np.arange(5.0)
    y = np.array([1.0, 4.0, 2.0, 8.0, 5.0])
    out = beat_average(t, y, period)
    np.testing.assert_array_equal(out, y)
    out[0] = 99.0
    assert y[0] == 1.0  # a copy, not the caller's array


def test_beat_average_with_a_period_far_below_the_frame_interval_keeps_every_sample() -> None:
    # a 1e-12 s window fits within the 1e-12 s tolerance at both ends: every sample is its own average,
    # even in a run of two samples between gaps
    t = np.arange(7.0)
    y = np.array([1.0, 4.0, np.nan, 2.0, 8.0, np.nan, 5.0])
    out = beat_average(t, y, 1e-12)
    finite = np.isfinite(y)
    np.testing.assert_allclose(out[finite][:4], y[finite][:4], rtol=1e-3)
    assert np.isnan(out[~finite]).all()
    assert math.isnan(out[6])  # a run of one sample has no segment to average over


def test_beat_average_of_two_samples_and_of_a_lone_sample_before_a_run() -> None:
    # exactly two finite samples, a window within the tolerance: both are their own averages
    np.testing.assert_allclose(beat_average([0.0, 1.0], [2.0, 6.0], 1e-12), [2.0, 6.0], rtol=1e-3)
    # a lone sample, a gap, then a run: the lone one is NaN, the run is still averaged
    t = np.arange(8.0)
    y = np.array([7.0, np.nan, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    out = beat_average(t, y, 2.0)
    assert np.isnan(out[:3]).all() and math.isnan(out[-1])
    np.testing.assert_allclose(out[3:7], y[3:7], atol=1e-12)


def test_beat_average_window_starting_a_rounding_error_before_the_first_sample() -> None:
    # t = 0.3, 0.6, 0.9, ...: 0.9 - 0.6 falls 6e-17 below 0.3 in floating point, inside the tolerance; the
    # sample at 0.9 s is averaged over [0.3, 1.5] and a line averages to itself
    t = 0.3 + 0.3 * np.arange(10)
    assert t[2] - 0.6 < t[0]
    y = 2.0 + 3.0 * t
    out = beat_average(t, y, 1.2)
    assert math.isnan(out[1])
    np.testing.assert_allclose(out[2:8], y[2:8], atol=1e-12)
    # y = t^2: at 0.9 s the trapezoids over 0.3 .. 1.5 s, 0.3 (0.09 / 2 + 0.36 + 0.81 + 1.44 + 2.25 / 2)
    # = 1.134, over the 1.2 s period: 0.945
    assert beat_average(t, t**2, 1.2)[2] == pytest.approx(0.945, abs=1e-12)


def test_integer_pixel_input_gives_float_results() -> None:
    # integer pixel midlines and samples: the landmarks and averages are floats (NaN can be stored)
    line = np.array([[0, 0], [4, 0], [8, 0], [12, 0], [16, 0]])
    marks = landmark_arrays(line[None])
    for key in ("nose", "tail", "mid", "p75"):
        assert marks[key].dtype == np.float64, key
    np.testing.assert_array_equal(marks["nose"][0], [0.0, 0.0])
    out = beat_average(np.arange(4), np.array([1, 2, 3, 4]), None)
    assert out.dtype == np.float64
