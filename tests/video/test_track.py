"""The tracker on hand-drawn frames: background, polarity, landmarks, head/tail, gaps, masks.

These tests draw a simple fish (wide head, widest at 0.36 L, thin tail) with anti-aliasing on a noisy
floor, independent of the renderer; ``test_track_rendered.py`` checks the accuracy targets on
rendered runs.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import pytest

from thunnus.errors import TrackingError
from thunnus.video.calibration import Calibration
from thunnus.video.source import FrameSource, SourceInfo
from thunnus.video.tracking import ProblemKind, TrackerOptions, build_background, load_mask, track_source
from thunnus.video.tracking.background import _sorted_samples, _sorting_network
from thunnus.video.tracking.segmentation import open_isolated

W, H = 240, 160
LENGTH = 60.0  # body length [px]


def fish_polygon(
    x: float,
    y: float,
    psi: float,
    length: float = LENGTH,
    width: float = 13.0,
    bend: float = 0.0,
    symmetric: bool = False,
) -> np.ndarray:
    """Outline (pixels) of a fish with its nose ahead of (x, y) = mid-body, heading psi [rad].

    ``bend``: lateral offset of the tail tip to starboard [px] (quadratic from mid-body).
    ``symmetric``: an ellipse (no head/tail cue).
    """
    xi = np.linspace(0.0, 1.0, 121)
    if symmetric:
        half = 0.5 * width * np.sqrt(np.clip(1 - (2 * xi - 1) ** 2, 0, 1))
    else:
        head = np.sqrt(np.clip(xi / 0.36, 0, 1))
        tail = np.clip(1 - (xi - 0.36) / 0.64, 0, 1) ** 1.3
        half = 0.5 * np.where(xi < 0.36, width * head, np.maximum(width * tail, 1.6))
        half[-1] = 0.8
    lateral = np.where(xi > 0.5, bend * ((xi - 0.5) / 0.5) ** 2, 0.0)
    s = (0.5 - xi) * length  # along the body from mid-body, + towards the nose
    c, sn = math.cos(psi), math.sin(psi)
    left = np.stack([s, lateral - half], 1)
    right = np.stack([s, lateral + half], 1)
    pts = np.concatenate([right, left[::-1]])
    return np.stack([x + c * pts[:, 0] - sn * pts[:, 1], y + sn * pts[:, 0] + c * pts[:, 1]], 1)


def draw(
    poly: list[np.ndarray],
    *,
    dark: bool = True,
    noise: float = 3.0,
    seed: int = 0,
    size: tuple[int, int] = (W, H),
) -> np.ndarray:
    """A grey frame with the polygons drawn anti-aliased (4x supersampled)."""
    w, h = size
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    floor = (200.0 - 30.0 * xx / w) if dark else (50.0 + 20.0 * xx / w)
    f = 4
    big = np.zeros((h * f, w * f), np.uint8)
    for p in poly:
        pts = np.round(((p + 0.5) * f - 0.5) * 16).astype(np.int32)
        cv2.fillPoly(big, [pts], 255, lineType=cv2.LINE_AA, shift=4)
    alpha = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA).astype(float) / 255.0
    fish = 60.0 if dark else 210.0
    image = floor * (1 - alpha) + fish * alpha + rng.normal(0, noise, (h, w))
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


class ArraySource(FrameSource):
    """Frames held in memory."""

    def __init__(self, frames: list[np.ndarray], fps: float = 30.0) -> None:
        self.frames = frames
        h, w = frames[0].shape[:2]
        self.info = SourceInfo(
            path=Path("memory"),
            kind="images",
            width_px=w,
            height_px=h,
            fps=fps,
            fps_source="option",
            frame_count=len(frames),
            codec="array",
            grey_mode="bgr2gray",
        )

    def _iterate(self, colour: bool) -> Iterator[tuple[int, np.ndarray]]:
        for i, f in enumerate(self.frames):
            yield i, (cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) if colour else f)

    def sample(self, count: int) -> list[np.ndarray]:
        idx = np.unique(
            np.linspace(0, len(self.frames) - 1, min(count, len(self.frames))).round().astype(int)
        )
        return [self.frames[i] for i in idx]

    def read(self, index: int, *, colour: bool = False) -> np.ndarray:
        f = self.frames[index]
        return cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) if colour else f


def swim(
    n: int = 40,
    *,
    x0: float = 50.0,
    vx: float = 3.0,
    y: float = 80.0,
    psi: float = 0.0,
    dark: bool = True,
    **kw: float,
) -> tuple[list[np.ndarray], np.ndarray]:
    """Frames of a fish moving at vx px/frame along x with heading psi; and the true mid-body per frame."""
    frames, mids = [], []
    for k in range(n):
        x = x0 + vx * k
        frames.append(draw([fish_polygon(x, y, psi, **kw)], dark=dark, seed=k))
        mids.append((x, y))
    return frames, np.array(mids)


# ------------------------------------------------------------------------------------------------
def test_sorting_network_sorts_per_pixel() -> None:
    rng = np.random.default_rng(3)
    for n in range(2, 34):
        assert all(a < b for a, b in _sorting_network(n))
        stack = [rng.integers(0, 256, (3, 4), dtype=np.uint8) for _ in range(n)]
        out = np.stack(_sorted_samples(stack))
        np.testing.assert_array_equal(out, np.sort(np.stack(stack), axis=0))


def test_isolated_pixels_are_removed_but_thin_lines_kept() -> None:
    b = np.zeros((9, 9), np.uint8)
    b[1, 1] = 255  # isolated
    b[4, 1:8] = 255  # one-pixel-wide horizontal line
    b[np.arange(5, 9), np.arange(5, 9)] = 255  # one-pixel-wide diagonal line
    out = open_isolated(b)
    assert out[1, 1] == 0
    assert np.all(out[4, 1:8] == 255)
    assert np.all(out[np.arange(5, 9), np.arange(5, 9)] == 255)


@pytest.mark.parametrize("dark", [True, False])
def test_background_is_the_empty_tank_and_polarity_is_detected(dark: bool) -> None:
    frames, _ = swim(15, vx=10.0, x0=30.0, dark=dark)
    empty = draw([], dark=dark, noise=0.0)
    model = build_background(frames)
    assert model.polarity == ("dark" if dark else "light")
    assert model.repaired_px == 0
    assert np.percentile(np.abs(model.image - empty), 99) < 4.0
    assert 1.5 <= model.noise_sigma < 5.0


def test_background_repaired_where_the_fish_sat_still() -> None:
    still = [draw([fish_polygon(120, 80, 0.0)], seed=k) for k in range(9)]
    moving, _ = swim(6, vx=25.0, x0=20.0, y=40.0)
    model = build_background(still + moving)
    empty = draw([], noise=0.0)
    assert model.repaired_px > 0
    body = fish_polygon(120, 80, 0.0)
    inside = np.zeros((H, W), np.uint8)
    cv2.fillPoly(inside, [np.round(body).astype(np.int32)], 1)
    err = np.abs(model.image - empty)[cv2.erode(inside, np.ones((3, 3), np.uint8)) > 0]
    assert np.median(err) < 5.0  # the fish is gone from the background


@pytest.mark.parametrize("psi", [0.0, math.pi, 0.6, -2.2])
def test_landmarks_and_heading_of_a_straight_fish(psi: float) -> None:
    frames, mids = swim(30, vx=4.0, x0=45.0 if math.cos(psi) > 0 else 75.0, psi=psi)
    track = track_source(ArraySource(frames))
    assert track.found.all()
    cols = track.columns()
    err = np.hypot(cols["mid_x_px"] - mids[:, 0], cols["mid_y_px"] - mids[:, 1])
    assert np.sqrt(np.mean(err**2)) < 0.01 * LENGTH
    dh = (cols["heading_rad"] - psi + math.pi) % (2 * math.pi) - math.pi
    assert np.degrees(np.sqrt(np.mean(dh**2))) < 1.0
    nose_true = mids + 0.5 * LENGTH * np.array([math.cos(psi), math.sin(psi)])
    assert np.max(np.hypot(*(track.nose - nose_true).T)) < 1.5
    assert np.median(track.length_px) == pytest.approx(LENGTH, abs=1.5)
    assert track.orientation_confidence.min() > 0.9


def test_head_found_from_the_width_profile_even_when_swimming_backwards() -> None:
    frames, _ = swim(30, vx=-2.0, x0=150.0, psi=0.0)  # heading +x, moving -x
    track = track_source(ArraySource(frames))
    assert np.all(np.cos(track.columns()["heading_rad"]) > 0.99)


def test_no_head_tail_flip_through_a_u_turn() -> None:
    frames = []
    n = 60
    for k in range(n):
        a = math.pi * k / (n - 1)  # half a circle of radius 40 px, heading a + pi/2
        x, y = 120 + 40 * math.cos(a - math.pi / 2), 80 + 40 * math.sin(a - math.pi / 2)
        frames.append(draw([fish_polygon(x, y, a)], seed=k))
    track = track_source(ArraySource(frames))
    truth = np.pi * np.arange(n) / (n - 1)
    dh = (track.columns()["heading_rad"] - truth + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(np.degrees(dh))) < 5.0


def test_light_fish_on_dark_floor_and_polarity_option() -> None:
    frames, mids = swim(25, dark=False)
    track = track_source(ArraySource(frames))
    assert track.info["background"]["polarity"] == "light"
    assert track.found.all()
    forced = track_source(ArraySource(frames), TrackerOptions(polarity="light"))
    assert forced.info["background"]["polarity_source"] == "option"
    np.testing.assert_allclose(forced.mid, track.mid)


def test_tail_angle_sign_is_positive_to_starboard() -> None:
    frames, _ = swim(20, bend=6.0)  # tail tip displaced to +y (starboard for heading +x)
    track = track_source(ArraySource(frames))
    cols = track.columns()
    assert np.all(cols["tail_angle_rad"] > 0.05)
    frames, _ = swim(20, bend=-6.0)
    assert np.all(track_source(ArraySource(frames)).columns()["tail_angle_rad"] < -0.05)


def test_gaps_are_never_invented() -> None:
    frames, _ = swim(40)
    empty = draw([], seed=99)
    for k in (12, 13, 14):
        frames[k] = empty
    track = track_source(ArraySource(frames))
    assert list(np.flatnonzero(~track.found)) == [12, 13, 14]
    cols = track.columns()
    assert np.all(np.isnan(cols["mid_x_px"][12:15])) and np.all(cols["found"][12:15] == 0)
    assert {p.kind for p in track.problems} == {ProblemKind.NOT_FOUND}


def test_implausible_jump_is_a_gap() -> None:
    frames, _ = swim(40, x0=40.0, vx=1.5)
    frames[20] = draw([fish_polygon(200.0, 30.0, 0.0)], seed=20)  # 1.6 body lengths away for one frame
    track = track_source(ArraySource(frames))
    assert not track.found[20] and track.found[19] and track.found[21]
    assert any(p.frame == 20 and p.kind is ProblemKind.JUMP for p in track.problems)
    loose = track_source(ArraySource(frames), TrackerOptions(max_jump_bl=5.0))
    assert loose.found[20]


def test_mask_ignores_a_moving_reflection() -> None:
    frames = []
    for k in range(30):
        fish = fish_polygon(60 + 2 * k, 100, 0.0)
        ghost = fish_polygon(40 + 4 * k, 20, 0.0, length=80, width=18)  # bigger "reflection" on the wall
        frames.append(draw([fish, ghost], seed=k))
    with pytest.raises(TrackingError, match="2 fish-sized animals in view in 30 of 30 checked frames"):
        track_source(ArraySource(frames))  # never silently the largest blob: it says what to do
    mask = load_mask(None, ["0,0,239,42"], (H, W))
    masked = track_source(ArraySource(frames), TrackerOptions(mask=mask))
    assert masked.found.all()
    np.testing.assert_allclose(masked.mid[:, 1], 100, atol=0.6)


def test_mask_image(tmp_path: Path) -> None:
    image = np.zeros((H, W), np.uint8)
    image[:10, :] = 255
    cv2.imwrite(str(tmp_path / "mask.png"), image)
    mask = load_mask(str(tmp_path / "mask.png"), None, (H, W))
    assert mask is not None and mask[:10].all() and not mask[10:].any()
    assert load_mask(None, None, (H, W)) is None


def test_no_fish_at_all() -> None:
    frames = [draw([], seed=k) for k in range(20)]
    with pytest.raises(TrackingError, match="memory: no fish found in any frame"):
        track_source(ArraySource(frames))


def test_ambiguous_shape_has_low_orientation_confidence() -> None:
    # an ellipse moving sideways: neither the width profile nor the direction of travel tells the head
    frames = [draw([fish_polygon(120, 30 + 5 * k, 0.0, symmetric=True)], seed=k) for k in range(20)]
    track = track_source(ArraySource(frames))
    assert track.found.all()
    assert np.median(track.orientation_confidence) < 0.5
    assert any(p.kind is ProblemKind.LOW_ORIENTATION_CONFIDENCE for p in track.problems)


def test_roi_gives_the_same_answer_as_whole_frames() -> None:
    frames, _ = swim(30)
    a = track_source(ArraySource(frames))
    b = track_source(ArraySource(frames), TrackerOptions(use_roi=False))
    np.testing.assert_allclose(a.mid, b.mid, atol=1e-6)
    np.testing.assert_allclose(a.nose, b.nose, atol=1e-6)


def test_columns_in_metres() -> None:
    frames, mids = swim(20)
    track = track_source(ArraySource(frames))
    cols = track.columns(Calibration.from_scale(100.0))
    np.testing.assert_allclose(cols["mid_x_m"], cols["mid_x_img_px"] / 100.0)
    np.testing.assert_allclose(cols["heading_rad"], track.columns()["heading_rad"], atol=1e-12)


def test_a_background_of_frames_beyond_the_memory_limit_is_refused_before_decoding() -> None:
    """1000 samples of 40000 x 40000 px frames would hold 6.4 TB; one line naming the option."""
    from thunnus.errors import LimitError
    from thunnus.video.tracking.loop import _check_background_work

    with pytest.raises(LimitError, match=r"--background-samples = 1000 \(frames of 40000 x 40000 px\) needs"):
        _check_background_work(1000, 5000, 40000, 40000)
    _check_background_work(1000, 5000, 720, 480)      # 1000 NTSC frames: about 1.4 GB, within the limit
    # a short input uses only the frames it has: 7 of 4000 x 4000 px is 0.45 GB
    _check_background_work(1000, 7, 4000, 4000)
