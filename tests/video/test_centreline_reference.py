"""The tracker's centreline (thunnus.video.tracking.centreline) on silhouettes whose answer is known.

The weights are built here as exact pixel-coverage fractions of simple shapes (axis-aligned blocks,
a parabolic band, an ellipse sampled 8 x 8 per pixel), so the width of each column, the ends that the
documented rule gives (the outermost columns reaching 0.5 px, interpolated linearly to the next
column) and the centre line are worked out by hand from the shape, not from the code.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from thunnus.video.tracking.centreline import POLYLINE_POINTS, _outer_ends, _solve_small, centreline


def _overlap(lo: float, hi: float, shape_n: int) -> np.ndarray:
    """Length of [lo, hi] inside each pixel [j - 0.5, j + 0.5], j = 0 .. shape_n - 1."""
    j = np.arange(shape_n, dtype=float)
    return np.clip(np.minimum(hi, j + 0.5) - np.maximum(lo, j - 0.5), 0.0, None)


def _blocks(blocks: list[tuple[float, float, float]], cy: float, shape: tuple[int, int]) -> np.ndarray:
    """Coverage weights of axis-aligned blocks (x0, x1, half-height), each centred on row ``cy``."""
    h, w = shape
    out = np.zeros(shape)
    for x0, x1, hh in blocks:
        out += np.outer(_overlap(cy - hh, cy + hh, h), _overlap(x0, x1, w))
    return out.astype(np.float32)


# a two-block fish: a head block 20 px long and 10 px high, a tail block 40 px long and 4 px high, on
# row 34; its area centroid is 23 1/3 px behind its front edge, so with the head's edge at 10 2/3 the
# centroid is x = 34 (whole pixels: the rotation to the principal axis is then an exact shift)
H0 = 10.0 + 2.0 / 3.0
FISH = [(H0, H0 + 20.0, 5.0), (H0 + 20.0, H0 + 60.0, 2.0)]
# by hand: column 11 covers [10.5, 11.5], 5/6 of it head: width 10 * 5/6; column 10 is empty, so the
# head end is 11 - (25/3 - 0.5) / (25/3); column 71 covers 1/6 px of tail: width 4/6 = 2/3 >= 0.5,
# column 72 is empty: the tail end is 71 + (2/3 - 0.5) / (2/3) = 71.25
HEAD_END = 11.0 - (25.0 / 3.0 - 0.5) / (25.0 / 3.0)
TAIL_END = 71.25


def test_two_block_fish_ends_arc_length_and_points_by_hand() -> None:
    weights = _blocks(FISH, 34.0, (70, 90))
    pts, arc, evidence = centreline(weights)
    assert pts.shape == (POLYLINE_POINTS, 2)
    span = TAIL_END - HEAD_END
    assert arc == pytest.approx(span, abs=1e-5)  # a straight centreline: the arc is the span
    # end A is towards the principal axis' + direction (+x here): the tail end; points uniform in arc
    expected_x = TAIL_END - span * np.arange(POLYLINE_POINTS) / (POLYLINE_POINTS - 1)
    np.testing.assert_allclose(pts[:, 0], expected_x, atol=1e-4)
    np.testing.assert_allclose(pts[:, 1], 34.0, atol=1e-4)
    # the width profile's centroid is the area centroid, x = 34: towards end B (the head) by
    # (0.5 (end A + end B) - 34) / span body lengths, negative because the head is end B
    assert evidence == pytest.approx((34.0 - 0.5 * (TAIL_END + HEAD_END)) / span, abs=1e-5)
    assert evidence < -0.1


def test_two_block_fish_turned_round_swaps_the_ends_and_the_evidence_sign() -> None:
    weights = _blocks(FISH, 34.0, (70, 90))
    mirrored = np.ascontiguousarray(weights[:, ::-1])  # x -> 89 - x: the head now at the + end
    pts, arc, evidence = centreline(mirrored)
    span = TAIL_END - HEAD_END
    assert arc == pytest.approx(span, abs=1e-5)
    np.testing.assert_allclose(pts[0], [89.0 - HEAD_END, 34.0], atol=1e-4)  # end A: the head
    np.testing.assert_allclose(pts[-1], [89.0 - TAIL_END, 34.0], atol=1e-4)
    assert evidence == pytest.approx(-(34.0 - 0.5 * (TAIL_END + HEAD_END)) / span, abs=1e-5)


def test_vertical_fish_is_measured_along_its_own_axis() -> None:
    # the same fish transposed (along +y): the axis is the image's y; end A is the + end (the tail)
    weights = np.ascontiguousarray(_blocks(FISH, 34.0, (70, 90)).T)
    pts, arc, evidence = centreline(weights)
    span = TAIL_END - HEAD_END
    assert arc == pytest.approx(span, abs=1e-4)
    np.testing.assert_allclose(np.sort([pts[0, 1], pts[-1, 1]]), [HEAD_END, TAIL_END], atol=1e-3)
    np.testing.assert_allclose(pts[:, 0], 34.0, atol=1e-3)
    assert abs(evidence) == pytest.approx(abs((34.0 - 0.5 * (TAIL_END + HEAD_END)) / span), abs=1e-4)
    # the head (wide) end is the one the evidence points to
    head_is_a = abs(pts[0, 1] - HEAD_END) < abs(pts[-1, 1] - HEAD_END)
    assert (evidence > 0) == head_is_a


def _band(centre_y, x_half: float, thickness: float, cx: float, shape: tuple[int, int]) -> np.ndarray:
    """Coverage of the band |y - centre_y(x)| <= thickness / 2, |x - cx| <= x_half, integrated over 64
    sub-columns per pixel (exact in y)."""
    h, w = shape
    out = np.zeros(shape)
    sub = (np.arange(64) + 0.5) / 64 - 0.5
    for j in range(w):
        xs = j + sub
        for x in xs[np.abs(xs - cx) <= x_half]:
            yc = centre_y(x)
            out[:, j] += _overlap(yc - 0.5 * thickness, yc + 0.5 * thickness, h) / 64
    return out.astype(np.float32)


def _parabolic_band(k: float, x_half: float, thickness: float, cx: float, base: float,
                    shape: tuple[int, int]) -> np.ndarray:
    """The band about y = base + k (x - cx)^2."""
    return _band(lambda x: base + k * (x - cx) ** 2, x_half, thickness, cx, shape)


def test_parabolic_band_centreline_and_analytic_arc_length() -> None:
    # a band of 6 px across, bent along y = 30 + k (x - 60)^2, cut at x = 60 +- 25.3 (both end columns
    # 0.8 covered: width 4.8, so the ends are 60 +- (25 + (4.8 - 0.5) / 4.8)). Within a column the mean
    # of k (x - 60)^2 is k (j - 60)^2 + k / 12, so the centre across is the parabola raised by k / 12.
    k, cx = 0.008, 60.0
    weights = _parabolic_band(k, 25.3, 6.0, cx, 30.0, (50, 120))
    pts, arc, evidence = centreline(weights)
    xe = 25.0 + (4.8 - 0.5) / 4.8
    # arc length of y = k x^2 over [-xe, xe]: xe sqrt(1 + 4 k^2 xe^2) + asinh(2 k xe) / (2 k)
    exact = xe * math.sqrt(1 + 4 * k * k * xe * xe) + math.asinh(2 * k * xe) / (2 * k)
    assert arc == pytest.approx(exact, abs=0.02)
    # (the partly covered end columns pull the fitted ends by about 0.02 px)
    np.testing.assert_allclose(pts[:, 1], 30.0 + k * (pts[:, 0] - cx) ** 2 + k / 12, atol=0.03)
    assert pts[0, 0] == pytest.approx(cx + xe, abs=0.02) and pts[-1, 0] == pytest.approx(cx - xe, abs=0.02)
    chords = np.hypot(*np.diff(pts, axis=0).T)
    np.testing.assert_allclose(chords, exact / (POLYLINE_POINTS - 1), rtol=2e-3)  # uniform in arc length
    assert abs(evidence) < 1e-3  # symmetric: neither end wider


def test_short_bent_body_is_measured_as_a_straight_line() -> None:
    # under 12 px the centreline is a line (the docstring): a bent 9 px body gives collinear points
    k, cx = 0.05, 30.0
    weights = _parabolic_band(k, 4.3, 3.0, cx, 20.0, (40, 60))
    pts, arc, _ = centreline(weights)
    d = pts[-1] - pts[0]
    normal = np.array([-d[1], d[0]]) / np.hypot(*d)
    np.testing.assert_allclose((pts - pts[0]) @ normal, 0.0, atol=1e-6)
    assert arc == pytest.approx(np.hypot(*d), rel=1e-9)
    assert 8.0 < arc < 10.5


def test_bent_body_between_12_and_30_px_follows_a_cubic() -> None:
    # 20 px long: a cubic fits the parabola exactly (a line would not)
    k, cx = 0.02, 30.0
    weights = _parabolic_band(k, 10.3, 4.0, cx, 20.0, (40, 60))
    pts, _, _ = centreline(weights)
    np.testing.assert_allclose(pts[:, 1], 20.0 + k * (pts[:, 0] - cx) ** 2 + k / 12, atol=0.03)


def _ellipse_weights(c: tuple[float, float], a: float, b: float, theta: float, shape: tuple[int, int]) -> np.ndarray:
    """Coverage of an ellipse, sampled 8 x 8 per pixel (pixel centres at integer coordinates)."""
    h, w = shape
    s = (np.arange(8) + 0.5) / 8 - 0.5
    ys = (np.arange(h)[:, None] + s[None, :]).ravel()
    xs = (np.arange(w)[:, None] + s[None, :]).ravel()
    x, y = np.meshgrid(xs - c[0], ys - c[1])
    u = x * math.cos(theta) + y * math.sin(theta)
    v = -x * math.sin(theta) + y * math.cos(theta)
    inside = (u / a) ** 2 + (v / b) ** 2 <= 1.0
    return inside.reshape(h, 8, w, 8).mean(axis=(1, 3)).astype(np.float32)


@pytest.mark.parametrize("theta_deg", [30.0, -60.0, 100.0])
def test_ellipse_centreline_runs_along_its_major_axis(theta_deg: float) -> None:
    theta = math.radians(theta_deg)
    c = (80.3, 60.7)
    pts, arc, evidence = centreline(_ellipse_weights(c, 40.0, 8.0, theta, (120, 160)))
    # the width 2 b sqrt(1 - u^2 / a^2) falls to 0.5 px at u = a sqrt(1 - (0.25 / b)^2): 39.98 px;
    # the bilinear rotation spreads the tips by under a pixel
    assert 2 * 40.0 * math.sqrt(1 - (0.25 / 8.0) ** 2) - 0.3 < arc < 81.5
    d = np.array([math.cos(theta), math.sin(theta)])
    if d[0] < 0 or (d[0] == 0 and d[1] < 0):
        d = -d  # principal-axis angle in (-pi/2, pi/2]: end A is towards +x
    along = (pts - c) @ d
    across = (pts - c) @ np.array([-d[1], d[0]])
    np.testing.assert_allclose(along, arc / 2 - arc * np.arange(POLYLINE_POINTS) / (POLYLINE_POINTS - 1), atol=0.05)
    np.testing.assert_allclose(across, 0.0, atol=0.05)
    assert abs(evidence) < 2e-3


def test_rectified_measurement_of_a_squeezed_fish() -> None:
    # the two-block fish squeezed by 1/3 along x and stretched by 3 along y in the pixels; the rectifying
    # map diag(3, 1/3) (determinant 1) restores it. Measured in the rectified frame the centreline runs
    # along x (in pixels the silhouette is taller than long: 20.3 x 30 px) and its length and evidence
    # are the unsqueezed fish's; the points come back in pixels on row cy.
    cy = 45.0
    squeezed = [(30.0 + (x0 - 34.0) / 3.0, 30.0 + (x1 - 34.0) / 3.0, 3.0 * hh) for x0, x1, hh in FISH]
    weights = _blocks(squeezed, cy, (90, 60))
    plain = centreline(weights)
    assert plain is not None and abs(plain[0][0, 0] - plain[0][-1, 0]) < 1.0  # unrectified: vertical
    pts, arc, evidence = centreline(weights, np.diag([3.0, 1.0 / 3.0]))
    # the bilinear resampling into the rectified frame (x 3 along the body) spreads each sharp end over
    # up to one pixel, 3 rectified px: the ends move out by at most that
    span = TAIL_END - HEAD_END
    assert span - 0.5 < arc < span + 6.0
    np.testing.assert_allclose(pts[:, 1], cy, atol=0.05)
    assert 0.0 < pts[0, 0] - (30.0 + (TAIL_END - 34.0) / 3.0) < 1.0  # end A: the tail, + x
    assert 0.0 < (30.0 + (HEAD_END - 34.0) / 3.0) - pts[-1, 0] < 1.0
    spacing = np.diff(pts[:, 0])
    np.testing.assert_allclose(spacing, -arc / 3.0 / (POLYLINE_POINTS - 1), rtol=1e-6)  # uniform, in px
    assert evidence == pytest.approx((34.0 - 0.5 * (TAIL_END + HEAD_END)) / span, abs=0.03)


def test_rectify_with_a_rotation_of_the_frame() -> None:
    # a rectifying map that is a pure rotation by 30 deg leaves lengths alone: the same arc and
    # evidence as without it, and the same points (the measurement frame is turned, not the body)
    weights = _blocks(FISH, 34.0, (70, 90))
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    pts, arc, evidence = centreline(weights, np.array([[c, -s], [s, c]]))
    ref_pts, ref_arc, ref_ev = centreline(weights)
    assert arc == pytest.approx(ref_arc, abs=1e-4)
    assert evidence == pytest.approx(ref_ev, abs=1e-5)
    np.testing.assert_allclose(pts, ref_pts, atol=1e-3)


def test_empty_tiny_and_oversized_silhouettes_give_none() -> None:
    assert centreline(np.zeros((20, 20), np.float32)) is None
    dot = np.zeros((20, 20), np.float32)
    dot[10, 10] = 1.0  # a 1 px silhouette: its span is under 2 px
    assert centreline(dot) is None
    faint = np.full((20, 20), 0.01, np.float32)  # nowhere 0.5 px wide along any column... 20 x 0.01
    assert centreline(faint) is None
    pair = np.zeros((20, 20), np.float32)
    pair[10, 9:11] = 1.0  # two pixels: widths 1, 1, so the ends 8.5 and 10.5, a span of exactly 2 px
    two = centreline(pair)
    assert two is not None and two[1] == pytest.approx(2.0, abs=1e-9)
    np.testing.assert_allclose(two[0][[0, -1]], [[10.5, 10.0], [8.5, 10.0]], atol=1e-9)
    long_line = np.zeros((1, 9000), np.float32)
    long_line[0, 100] = long_line[0, 8900] = 1.0  # reach over 4096 px: beyond the index table
    assert centreline(long_line) is None


def test_outer_ends_by_hand() -> None:
    w = np.array([0.0, 0.2, 1.0, 2.0, 1.0, 0.3, 0.0], np.float32)
    end_a, end_b, found = _outer_ends(w)
    assert found
    assert end_a == pytest.approx(4 + (1.0 - 0.5) / (1.0 - 0.3), abs=1e-6)
    assert end_b == pytest.approx(2 - (1.0 - 0.5) / (1.0 - 0.2), abs=1e-6)
    # a thin stretch inside does not cut the body: the outermost crossings count
    end_a, end_b, found = _outer_ends(np.array([0.0, 1.0, 0.1, 1.0, 0.0], np.float32))
    assert found and end_a == pytest.approx(3.5) and end_b == pytest.approx(0.5)
    # reaching the first and the last sample: the ends are those samples
    end_a, end_b, found = _outer_ends(np.array([0.6, 2.0, 0.5], np.float32))
    assert found and (end_a, end_b) == (2.0, 0.0)
    assert _outer_ends(np.array([0.1, 0.49, 0.2], np.float32))[2] is False


def test_solve_small_against_numpy() -> None:
    rng = np.random.default_rng(3)
    for n in (1, 2, 4, 6):
        a = rng.normal(size=(n, n)) + n * np.eye(n)
        b = rng.normal(size=n)
        x = b.copy()
        assert _solve_small(a.copy(), x)
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)
    # a zero on the diagonal: needs the row swap
    a = np.array([[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]])
    b = np.array([5.0, 3.0, 4.0])
    x = b.copy()
    assert _solve_small(a.copy(), x)
    np.testing.assert_allclose(a @ x, b, atol=1e-12)
    # the largest pivot is taken, not merely a non-zero one: exact on a small-pivot system
    a = np.array([[1e-17, 1.0], [1.0, 1.0]])
    x = np.array([1.0, 2.0])
    assert _solve_small(a.copy(), x)
    np.testing.assert_allclose(x, [1.0, 1.0], atol=1e-12)
    assert not _solve_small(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 2.0]))  # singular
    assert not _solve_small(np.array([[np.nan, 0.0], [0.0, 1.0]]), np.array([1.0, 1.0]))


def test_fish_centroid_by_hand_matches_opencv_moments() -> None:
    # pixel centres at integer coordinates, as the weights above assume: cv2.moments of the fish puts
    # its centroid at x = 34 (hand value), y = 34
    mom = cv2.moments(_blocks(FISH, 34.0, (70, 90)), binaryImage=False)
    assert mom["m10"] / mom["m00"] == pytest.approx(34.0, abs=1e-5)
    assert mom["m01"] / mom["m00"] == pytest.approx(34.0, abs=1e-5)


def test_transposed_parabolic_band_gives_the_transposed_centreline() -> None:
    # the band of the parabola test turned to run along y (x and y swapped): the same curve, swapped
    k, cx = 0.008, 60.0
    weights = np.ascontiguousarray(_parabolic_band(k, 25.3, 6.0, cx, 30.0, (50, 120)).T)
    pts, arc, _ = centreline(weights)
    xe = 25.0 + (4.8 - 0.5) / 4.8
    exact = xe * math.sqrt(1 + 4 * k * k * xe * xe) + math.asinh(2 * k * xe) / (2 * k)
    assert arc == pytest.approx(exact, abs=0.02)
    np.testing.assert_allclose(pts[:, 0], 30.0 + k * (pts[:, 1] - cx) ** 2 + k / 12, atol=0.03)


def test_faint_weight_beyond_the_end_does_not_move_the_centreline() -> None:
    # a faint pixel (0.3, under the 0.5 px end width) two columns past each end and 3 px off the curve:
    # outside the body, so the centreline is the same as without it
    k, cx = 0.008, 60.0
    band = _parabolic_band(k, 25.3, 6.0, cx, 30.0, (50, 120))
    faint = band.copy()
    row = int(round(30.0 + k * 27**2)) + 3
    faint[row, int(cx) + 27] = faint[row, int(cx) - 27] = 0.3
    pts, arc, _ = centreline(faint)
    ref, ref_arc, _ = centreline(band)
    np.testing.assert_allclose(pts, ref, atol=2e-3)
    assert arc == pytest.approx(ref_arc, abs=2e-3)


def _quartic_band(k2: float, k4: float, x_half: float, thickness: float, cx: float, base: float,
                  shape: tuple[int, int]) -> np.ndarray:
    """The band about y = base + k2 u^2 + k4 u^4, u = x - cx."""
    return _band(lambda x: base + k2 * (x - cx) ** 2 + k4 * (x - cx) ** 4, x_half, thickness, cx, shape)


def test_body_of_30_px_or_more_follows_a_quartic() -> None:
    # a 0.9 px thin band along y = 20 + k2 u^2 + k4 u^4, full columns out to u = +-15: the ends at
    # 15 + (0.9 - 0.5) / 0.9, a span of 30.9 px (degree 5). The mean of the curve over a column j is
    # k2 (j^2 + 1/12) + k4 (j^4 + j^2 / 2 + 1/80): a quartic too, which a cubic would miss by ~0.2 px
    k2, k4, cx = 0.004, 2e-5, 40.0
    weights = _quartic_band(k2, k4, 15.5, 0.9, cx, 20.0, (40, 80))
    pts, arc, _ = centreline(weights)
    assert 30.0 <= 2 * (15 + 0.4 / 0.9) < 31.0
    u = pts[:, 0] - cx
    expected = 20.0 + k2 * (u * u + 1 / 12) + k4 * (u**4 + u * u / 2 + 1 / 80)
    np.testing.assert_allclose(pts[:, 1], expected, atol=0.03)
    # arc length of the curve between the ends, by a fine chord sum (independent of the code's 60 chords)
    ue = 15 + 0.4 / 0.9
    uu = np.linspace(-ue, ue, 200001)
    yy = k2 * (uu * uu + 1 / 12) + k4 * (uu**4 + uu * uu / 2 + 1 / 80)
    assert arc == pytest.approx(float(np.hypot(np.diff(uu), np.diff(yy)).sum()), abs=0.02)


def test_body_of_12_to_13_px_still_follows_a_curve() -> None:
    # a 0.9 px band along a parabola with full columns out to +-6: span 2 (6 + 0.4 / 0.9) = 12.9 px, so a
    # cubic (not a line): the points follow the parabola (raised by k / 12, the column mean)
    k, cx = 0.05, 30.0
    weights = _parabolic_band(k, 6.5, 0.9, cx, 20.0, (40, 60))
    pts, _, _ = centreline(weights)
    assert 12.0 <= 2 * (6 + 0.4 / 0.9) < 13.0
    np.testing.assert_allclose(pts[:, 1], 20.0 + k * (pts[:, 0] - cx) ** 2 + k / 12, atol=0.03)
    assert np.ptp(pts[:, 1]) > 1.5  # bent: 0.05 x 6.4^2 = 2 px from the middle to the ends


def test_tight_crop_keeps_the_whole_body() -> None:
    # the two-block fish in its own bounding box (as the tracker crops it): the ends touch the crop's
    # sides and are found where they are in the larger image, shifted by the crop's origin (10, 29)
    weights = _blocks([(x0 - 10.0, x1 - 10.0, hh) for x0, x1, hh in FISH], 5.0, (11, 62))
    pts, arc, evidence = centreline(weights)
    assert arc == pytest.approx(TAIL_END - HEAD_END, abs=1e-5)
    np.testing.assert_allclose(pts[[0, -1]], [[TAIL_END - 10.0, 5.0], [HEAD_END - 10.0, 5.0]], atol=1e-4)
    assert evidence == pytest.approx((34.0 - 0.5 * (TAIL_END + HEAD_END)) / (TAIL_END - HEAD_END), abs=1e-5)


def test_smallest_measurable_silhouettes() -> None:
    # two half-weight pixels two columns apart: total weight 1, widths reaching exactly 0.5 px at
    # columns 9 and 11, a span of exactly 2 px: measured, along the row, from x = 11 to x = 9
    pair = np.zeros((21, 21), np.float32)
    pair[10, 9] = pair[10, 11] = 0.5
    got = centreline(pair)
    assert got is not None and got[1] == pytest.approx(2.0, abs=1e-9)
    np.testing.assert_allclose(got[0][[0, -1]], [[11.0, 10.0], [9.0, 10.0]], atol=1e-9)
    # a width of exactly 0.5 px reaches the end width
    end_a, end_b, found = _outer_ends(np.array([0.2, 0.5, 0.2], np.float32))
    assert found and (end_a, end_b) == (1.0, 1.0)


def test_two_specks_far_apart_have_no_centreline() -> None:
    # single pixels at (0, 10) and (16, 10) of a 17 x 21 image: a span of 17 px asks for a cubic, but
    # only two columns carry weight; the fit is singular and there is no centreline. (Here the columns
    # sit at x = +-0.5 of the fit's scaled axis, so every moment is an exact binary fraction and the
    # elimination meets an exact zero pivot; at other distances rounding leaves a tiny pivot and the
    # fit returns the straight line through the two specks.)
    specks = np.zeros((21, 17), np.float32)
    specks[10, 0] = specks[10, 16] = 1.0
    assert centreline(specks) is None
