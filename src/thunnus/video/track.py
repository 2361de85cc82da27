"""Find the fish in every frame: background model, segmentation, midline, landmarks, head and tail.

The pipeline (``docs/tracking.md`` has the full description):

1. **Background**: the per-pixel median of frames sampled across the whole input (the fish moves, so
   the median is the empty tank). Where the fish sat still long enough to leak into the median (the
   spread of the samples towards the "empty" side is far beyond the noise), the background is
   repaired from the samples on the empty side only. The noise level ``sigma`` is estimated from the
   samples' deviations from the median.
2. **Polarity**: dark fish on a light floor or the reverse, from which side of the background the
   samples deviate over a larger area (or given). The *signal* ``D`` is the background minus the frame
   (dark fish) or the frame minus the background (light fish), in grey levels.
3. **Segmentation**, on a crop around the position predicted from the last step while the track is
   locked (larger crops, then the whole frame, when needed): threshold ``D > max(5 sigma, 10, 0.2 C)``
   (``C`` the fish's contrast, learnt on the way), removal of isolated pixels (an opening that keeps
   one-pixel-wide tails), grouping of nearby pieces (a larva's eyes, a thin tail), the largest
   plausible group (area within bounds around the size learnt from the background samples), masks.
4. **Midline**: sub-pixel weights ``w = clip((D - 0.25 C) / (0.5 C), 0, 1)`` (grey-level partial
   coverage, a faint shadow excluded); the weighted principal axis from the image moments; the weights
   rotated onto that axis (and, under a perspective calibration, locally rectified); column sums give
   the width profile and the centre across; a weighted polynomial through the centres is the
   centreline. The two ends are the outermost places where the width reaches half a pixel
   (interpolated to sub-pixel).
5. **Head and tail** (after all frames are measured): ends are matched frame to frame (the cheaper of
   the two assignments), which links frames into segments of consistent orientation; each segment's
   orientation is decided by the width profile summed over its frames (the head end is the wide one:
   the width centroid lies towards the head), with the direction of travel as a weak tie-breaker. Each
   frame gets an ``orientation_confidence`` in [0, 1].
6. **Landmarks** (``docs/architecture.md``): nose and tail tip are the ends, mid-body the point at half
   the arc length along the centreline (measured in the output frame), the heading the angle of
   mid -> nose, the tail angle from the point at 0.75 of the arc length to the tail tip. Frames
   without a plausible fish, or with one further than ``max_jump_bl`` body lengths per elapsed frame
   from the last position, are gaps (NaN), never invented.

All positions here are pixels (OpenCV: ``(column, row)``, centre of the top-left pixel at ``(0, 0)``);
:meth:`Track.columns` maps them through a :class:`~thunnus.video.calibration.Calibration`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from thunnus.errors import InputFileError, ParameterError, TrackingError
from thunnus.video.calibration import Calibration
from thunnus.video.source import FrameSource

__all__ = [
    "TRACK_COLUMNS",
    "BackgroundModel",
    "Track",
    "TrackerOptions",
    "build_background",
    "load_mask",
    "track_source",
]

#: Columns of ``track.csv`` in order (see :meth:`Track.columns` and ``docs/tracking.md``).
TRACK_COLUMNS: tuple[str, ...] = (
    "frame",
    "t",
    "nose_x",
    "nose_y",
    "mid_x",
    "mid_y",
    "tail_x",
    "tail_y",
    "heading",
    "tail_angle",
    "found",
    "orientation_confidence",
    "mid_x_px",
    "mid_y_px",
    "length_px",
    "area_px",
)

_POLYLINE_POINTS = 21  # centreline points stored per frame, uniform in (pixel) arc length from end A
_END_WIDTH_PX = 0.5  # the silhouette ends where its width along the centreline drops below this [px]
_MIN_AREA_PX = 40.0  # smallest grouped blob (after the 5 x 5 grouping dilation) taken for a fish [px]
_AREA_BOUNDS = (0.3, 3.0)  # plausible blob area relative to the expected one
_OPEN_KERNEL = np.ones((2, 2), np.uint8)  # for the background's polarity and still-fish masks


def _open_isolated(binary: np.ndarray) -> np.ndarray:
    """Remove isolated foreground pixels (0/255 ``uint8`` in, same out).

    The union of the openings by the four two-pixel segments (horizontal, vertical, both diagonals):
    a pixel survives if any of its 8 neighbours is foreground too. Unlike a 2 x 2 or 3 x 3 opening it
    keeps one-pixel-wide structures such as a thin caudal fin seen edge-on.
    """
    count = cv2.boxFilter(binary, cv2.CV_16U, (3, 3), normalize=False, borderType=cv2.BORDER_CONSTANT)
    return cv2.bitwise_and(binary, cv2.compare(count, 255, cv2.CMP_GT))  # itself (255) + a neighbour


_GROUP_KERNEL = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))


@dataclass(frozen=True)
class TrackerOptions:
    """How to track.

    Attributes
    ----------
    polarity : str
        ``"auto"`` (default), ``"dark"`` (dark fish on a light floor) or ``"light"``.
    max_jump_bl : float
        Largest plausible displacement of the mid-body between consecutive frames [body lengths per
        frame]; a fish found further away (times the frames elapsed since the last find) is a gap.
    mask : ndarray of bool, shape (H, W), or None
        Pixels to ignore (True), for wall reflections and clutter.
    background_samples : int
        Frames sampled across the input for the median background.
    threshold_sigma : float
        Detection threshold in noise standard deviations (the threshold is also at least 0.2 of the
        fish's contrast).
    min_found_fraction : float
        Below this fraction of frames with a fish, the input is reported as having no fish.
    body_length_px : float or None
        Expected body length [px]; None: learnt from the background samples.
    use_roi : bool
        Crop around the last position while the track is locked (faster; same result).
    """

    polarity: str = "auto"
    max_jump_bl: float = 0.5
    mask: np.ndarray | None = None
    background_samples: int = 7
    threshold_sigma: float = 5.0
    min_found_fraction: float = 0.05
    body_length_px: float | None = None
    use_roi: bool = True

    def __post_init__(self) -> None:
        if self.polarity not in ("auto", "dark", "light"):
            raise ParameterError(f"--polarity: must be auto, dark or light, got {self.polarity!r}")
        if not (math.isfinite(self.max_jump_bl) and self.max_jump_bl > 0):
            raise ParameterError(
                f"--max-jump: must be a positive number of body lengths, got {self.max_jump_bl!r}"
            )
        if int(self.background_samples) < 3:
            raise ParameterError(f"background_samples: need at least 3, got {self.background_samples!r}")
        if not (math.isfinite(self.threshold_sigma) and self.threshold_sigma > 0):
            raise ParameterError(f"threshold_sigma: must be positive, got {self.threshold_sigma!r}")
        if not 0 <= self.min_found_fraction < 1:
            raise ParameterError(f"min_found_fraction: must be in [0, 1), got {self.min_found_fraction!r}")
        if self.body_length_px is not None and not (
            math.isfinite(self.body_length_px) and self.body_length_px > 2
        ):
            raise ParameterError(f"body_length_px: must be more than 2 px, got {self.body_length_px!r}")


def load_mask(
    path: str | None, rectangles: Sequence[str] | None, shape: tuple[int, int]
) -> np.ndarray | None:
    """Build the ignore mask from a mask image (white = ignore) and/or rectangles.

    Parameters
    ----------
    path : str or None
        Image file of the frame's size; pixels brighter than mid-grey are ignored.
    rectangles : sequence of str or None
        ``"x0,y0,x1,y1"`` pixel rectangles to ignore (inclusive corners, any order).
    shape : (int, int)
        Frame shape ``(height, width)`` [px].

    Returns
    -------
    ndarray of bool or None
        True where pixels are ignored; None when nothing is masked.
    """
    from thunnus.video.calibration import parse_numbers

    if not path and not rectangles:
        return None
    mask = np.zeros(shape, bool)
    if path:
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if image is None:
            from pathlib import Path

            if not Path(path).is_file():
                raise InputFileError(f"{path}: mask file not found")
            raise InputFileError(f"{path}: cannot read the mask image")
        if image.shape != tuple(shape):
            raise InputFileError(
                f"{path}: mask is {image.shape[1]}x{image.shape[0]} px but the frames are "
                f"{shape[1]}x{shape[0]} px"
            )
        mask |= image > 127
    for text in rectangles or ():
        x0, y0, x1, y1 = parse_numbers(text, 4, "--ignore-rect")
        xa, xb = sorted((int(round(x0)), int(round(x1))))
        ya, yb = sorted((int(round(y0)), int(round(y1))))
        mask[max(ya, 0) : max(yb + 1, 0), max(xa, 0) : max(xb + 1, 0)] = True
    return mask if mask.any() else None


# ------------------------------------------------------------------------------------------------
# background
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BackgroundModel:
    """The empty tank as the camera sees it, and what was learnt while building it.

    Attributes
    ----------
    image : ndarray, float32, shape (H, W)
        Background grey levels.
    polarity : str
        ``"dark"`` or ``"light"``.
    polarity_source : str
        ``"auto"`` or ``"option"``.
    noise_sigma : float
        Noise standard deviation of a frame against the background [grey levels] (at least 1.5).
    repaired_px : int
        Pixels where the fish sat still in the median and the background was rebuilt from the samples
        on the empty side (0: none).
    samples : int
        Frames in the sample.
    """

    image: np.ndarray
    polarity: str
    polarity_source: str
    noise_sigma: float
    repaired_px: int
    samples: int

    @property
    def sign(self) -> float:
        """+1 when the signal is background minus frame (dark fish), -1 otherwise."""
        return 1.0 if self.polarity == "dark" else -1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (without the image)."""
        return {
            "method": "median of sampled frames"
            + (", repaired where the fish sat still" if self.repaired_px else ""),
            "samples": self.samples,
            "polarity": self.polarity,
            "polarity_source": self.polarity_source,
            "noise_sigma": self.noise_sigma,
            "repaired_px": self.repaired_px,
        }


def _sorting_network(n: int) -> list[tuple[int, int]]:
    """Comparators (i, j), i < j, of Batcher's odd-even merge sort for ``n`` inputs."""
    size = 1
    while size < n:
        size *= 2
    pairs: list[tuple[int, int]] = []
    p = 1
    while p < size:
        k = p
        while k >= 1:
            for j in range(k % p, size - k, 2 * k):
                for i in range(min(k, size - j - k)):
                    if (i + j) // (2 * p) == (i + j + k) // (2 * p):
                        pairs.append((i + j, i + j + k))
            k //= 2
        p *= 2
    return [(a, b) for a, b in pairs if b < n]


def _sorted_samples(stack: Sequence[np.ndarray]) -> list[np.ndarray]:
    """The samples sorted per pixel (element-wise sorting network: fast for whole frames)."""
    out = [np.array(frame, copy=True) for frame in stack]
    for i, j in _sorting_network(len(out)):
        lo = np.minimum(out[i], out[j])
        np.maximum(out[i], out[j], out=out[j])
        out[i] = lo
    return out


def _noise_sigma(samples: Sequence[np.ndarray], median: np.ndarray) -> float:
    """Robust noise level [grey levels] from a few samples' deviations from the median (at least 1.5)."""
    picks = np.linspace(0, len(samples) - 1, min(3, len(samples))).round().astype(int)
    devs = []
    step = max(1, median.size // 40_000)
    flat_median = median.ravel()[::step]
    for k in picks:
        devs.append(np.asarray(samples[int(k)]).ravel()[::step].astype(np.float32) - flat_median)
    dev = np.concatenate(devs)
    mad = float(np.median(np.abs(dev - np.median(dev))))
    return max(1.4826 * mad, 1.5)


def _open_count(binary: np.ndarray) -> int:
    return int(cv2.countNonZero(cv2.morphologyEx(binary, cv2.MORPH_OPEN, _OPEN_KERNEL)))


def build_background(
    samples: Sequence[np.ndarray],
    polarity: str = "auto",
    mask: np.ndarray | None = None,
    threshold_sigma: float = 5.0,
) -> BackgroundModel:
    """Median background of sampled frames, with polarity, noise level and still-fish repair.

    Parameters
    ----------
    samples : sequence of ndarray, shape (H, W)
        Grey frames spread across the input (at least 3).
    polarity : str
        ``"auto"``, ``"dark"`` or ``"light"``.
    mask : ndarray of bool or None
        Pixels to ignore when deciding the polarity.
    threshold_sigma : float
        Deviation, in noise standard deviations, that counts as "not background".

    Returns
    -------
    BackgroundModel

    Notes
    -----
    Polarity (auto): a moving dark fish leaves, over the samples, a large area where the darkest
    sample is far below the median; a light fish, where the brightest is far above. Still fish: where
    the fish sat in more than half of the samples, the median is the fish; there the sample on the
    empty side (the brightest, for a dark fish) stands far (twice the detection level, at least 10
    sigma) above the median, and the background is rebuilt as the median of the samples on the empty
    side of the mid-level between the two.
    """
    k = len(samples)
    if k < 3:
        raise TrackingError(f"background: need at least 3 frames, got {k}")
    ordered = _sorted_samples(samples)
    if k % 2:
        median = ordered[k // 2].astype(np.float32)
    else:
        median = 0.5 * (ordered[k // 2 - 1].astype(np.float32) + ordered[k // 2].astype(np.float32))
    sigma = _noise_sigma(samples, median)
    level = max(threshold_sigma * sigma, 2.0 * threshold_sigma)
    lowest = ordered[0].astype(np.float32)
    highest = ordered[-1].astype(np.float32)
    if polarity == "auto":
        dark_dev = median - lowest
        light_dev = highest - median
        if mask is not None:
            dark_dev[mask] = 0.0
            light_dev[mask] = 0.0
        dark = _open_count(cv2.compare(dark_dev, level, cv2.CMP_GT))
        light = _open_count(cv2.compare(light_dev, level, cv2.CMP_GT))
        chosen, source = ("dark" if dark >= light else "light"), "auto"
    else:
        chosen, source = polarity, "option"
    empty = (highest if chosen == "dark" else lowest).astype(np.float32)
    excess = (empty - median) if chosen == "dark" else (median - empty)
    suspect = cv2.morphologyEx(
        cv2.compare(excess, max(2.0 * level, 6.0 * sigma), cv2.CMP_GT), cv2.MORPH_OPEN, _OPEN_KERNEL
    )
    repaired = 0
    if cv2.countNonZero(suspect):
        ys, xs = np.nonzero(cv2.dilate(suspect, _GROUP_KERNEL))
        values = np.stack([np.asarray(f)[ys, xs] for f in samples]).astype(np.float32)
        cut = 0.5 * (median[ys, xs] + empty[ys, xs])
        keep = values >= cut if chosen == "dark" else values <= cut
        masked = np.where(keep, values, np.nan)
        with np.errstate(invalid="ignore"):
            counts = keep.sum(axis=0)
            fixed = np.where(
                counts > 0, np.nanmedian(np.where(counts > 0, masked, 0.0), axis=0), median[ys, xs]
            )
        median[ys, xs] = fixed
        repaired = int(ys.size)
    return BackgroundModel(
        image=median,
        polarity=chosen,
        polarity_source=source,
        noise_sigma=float(sigma),
        repaired_px=repaired,
        samples=k,
    )


# ------------------------------------------------------------------------------------------------
# one frame
# ------------------------------------------------------------------------------------------------
@dataclass
class _Measurement:
    """What one frame shows, before head and tail are told apart (pixels)."""

    polyline: np.ndarray  # (5, 2) centreline points at arc fractions 0, 1/4, 1/2, 3/4, 1 from end A
    arc_length: float  # [px]
    width_evidence: float  # centroid of the width profile towards A, in body lengths (> 0: head at A)
    area: float  # weighted area [px^2]
    contrast: float  # fish contrast C [grey levels]
    bbox: tuple[int, int, int, int]  # silhouette bounds in the frame, x0, y0, x1, y1 (exclusive) [px]
    touches_border: bool

    @property
    def centre(self) -> np.ndarray:
        return self.polyline[_POLYLINE_POINTS // 2]


def _select_component(
    binary: np.ndarray, area_range: tuple[float, float]
) -> tuple[np.ndarray, tuple[int, int, int, int], float] | None:
    """Largest plausible group of foreground pieces: (0/1 support of its bbox, bbox, grouped area).

    Pieces closer than about 2 px are grouped (a dilation before labelling), so a larva's eyes or a
    faint tail stay with the body.
    """
    group = cv2.dilate(binary, _GROUP_KERNEL)
    contours, _ = cv2.findContours(group, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    lo, hi = area_range
    best = None
    best_area = -1.0
    for contour in contours:
        if contour.shape[0] < 3:
            continue
        area = cv2.contourArea(contour)
        if lo <= area <= hi and area > best_area:
            best, best_area = contour, area
    if best is None:
        return None
    x, y, w, h = cv2.boundingRect(best)
    support = np.zeros((h, w), np.uint8)
    cv2.drawContours(support, [best], -1, 1, thickness=cv2.FILLED, offset=(-x, -y))
    return support, (x, y, w, h), float(best_area)


_INDEX = np.arange(8192, dtype=np.float64)  # column/row indices for weighted sums
_INDEX32 = _INDEX.astype(np.float32)
_HANKEL = {d: np.add.outer(np.arange(d + 1), np.arange(d + 1)) for d in (1, 3, 5)}  # moment indices
_DENSE = np.linspace(0.0, 1.0, 61)  # fractions of the axis span for the arc length
_FRACTIONS = np.linspace(0.0, 1.0, _POLYLINE_POINTS)  # arc fractions of the stored centreline points


def _outer_ends(width: np.ndarray) -> tuple[float, float] | None:
    """Sub-pixel indices of the outermost samples of ``width`` at or above _END_WIDTH_PX (last, first).

    Scanning from the outside in, so that a thin stretch inside the body (a narrow peduncle) does not
    cut the body short; between the crossing sample and its outer neighbour the width is interpolated
    linearly.
    """
    above = np.flatnonzero(width >= _END_WIDTH_PX)
    if above.size == 0:
        return None
    first, last = int(above[0]), int(above[-1])
    n = width.shape[0]
    if last + 1 < n:
        w0, w1 = float(width[last]), float(width[last + 1])
        end_a = last + ((w0 - _END_WIDTH_PX) / (w0 - w1) if w0 != w1 else 0.0)
    else:
        end_a = float(last)
    if first > 0:
        w0, w1 = float(width[first]), float(width[first - 1])
        end_b = first - ((w0 - _END_WIDTH_PX) / (w0 - w1) if w0 != w1 else 0.0)
    else:
        end_b = float(first)
    return end_a, end_b


def _centreline(
    weights: np.ndarray, rectify: np.ndarray | None = None
) -> tuple[np.ndarray, float, float] | None:
    """Centreline of a weighted silhouette: points uniform in arc length from end A to end B.

    The weights are rotated (bilinear) so that their principal axis runs along the columns; each
    column's weight sum is the silhouette's width there [px] and its weighted mean row the centre
    across. A polynomial (degree 5 for bodies of 30 px or more, 3 from 12 px, else a line; least
    squares weighted by the width) through the column centres is the centreline; the ends are the
    outermost columns where the width reaches :data:`_END_WIDTH_PX` (interpolated between columns).
    End A is the end towards the principal axis' + direction.

    Parameters
    ----------
    weights : ndarray, float32, shape (H, W)
        Sub-pixel weights of the silhouette.
    rectify : ndarray, shape (2, 2), or None
        Local linear map from pixels to an isotropic (metric-shaped) frame with unit determinant, for
        a perspective camera: the measurement is made in that frame, where the body's cross-sections
        are square to its axis, and the points are mapped back to pixels.

    Returns
    -------
    (points, arc_length, evidence) or None
        Points (_POLYLINE_POINTS, 2) in the weights' pixel coordinates; arc length [px, rectified];
        width-centroid offset towards end A in body lengths (> 0: the wide end, the head, is A).
    """
    mom = cv2.moments(weights, binaryImage=False)
    m00 = mom["m00"]
    if m00 <= 0:
        return None
    cx, cy = mom["m10"] / m00, mom["m01"] / m00
    if rectify is None:
        theta = 0.5 * math.atan2(2.0 * mom["mu11"], mom["mu20"] - mom["mu02"])
        c, s_ = math.cos(theta), math.sin(theta)
        lin = np.array([[c, s_], [-s_, c]])
    else:
        cov = rectify @ np.array([[mom["mu20"], mom["mu11"]], [mom["mu11"], mom["mu02"]]]) @ rectify.T
        theta = 0.5 * math.atan2(2.0 * cov[0, 1], cov[0, 0] - cov[1, 1])
        c, s_ = math.cos(theta), math.sin(theta)
        lin = np.array([[c, s_], [-s_, c]]) @ rectify
    h, w = weights.shape
    corners = np.array([[-cx, -cy], [w - 1 - cx, -cy], [-cx, h - 1 - cy], [w - 1 - cx, h - 1 - cy]]) @ lin.T
    reach = float(np.sqrt((corners * corners).sum(axis=1).max()))  # farthest corner from the centroid
    size = 2 * int(math.ceil(reach)) + 7
    if size > _INDEX.size:
        return None
    half = 0.5 * (size - 1)
    # (u, v) = lin (x - cx, y - cy) + half: u along the axis, v across it
    fwd = np.empty((2, 3))
    fwd[:, :2] = lin
    fwd[:, 2] = half - lin @ np.array([cx, cy])
    rot = cv2.warpAffine(
        weights, fwd, (size, size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0
    )
    width = rot.sum(axis=0)
    ends = _outer_ends(width)
    if ends is None:
        return None
    u_a, u_b = ends
    span = u_a - u_b
    if span < 2.0:
        return None
    lo, hi = int(math.floor(u_b)), int(math.ceil(u_a)) + 1
    wcol = width[lo:hi].astype(np.float64)
    vcent = (_INDEX32[:size] @ rot[:, lo:hi]) / np.maximum(wcol, 1e-9)
    inv = 1.0 / half
    degree = 5 if span >= 30 else (3 if span >= 12 else 1)
    # weighted least squares for v(u) = sum_k coef_k u^k through the normal equations, whose matrix is
    # the Hankel matrix of the weighted moments sum(w u^(i+j))
    powers = np.vander((_INDEX[lo:hi] - half) * inv, 2 * degree + 1, increasing=True)
    moments = wcol @ powers
    rhs = (wcol * vcent) @ powers[:, : degree + 1]
    try:
        coef = np.linalg.solve(moments[_HANKEL[degree]], rhs)
    except np.linalg.LinAlgError:
        return None
    dense = np.empty((2, _DENSE.size))
    dense[0] = u_a - span * _DENSE
    dense[1] = np.polyval(coef[::-1], (dense[0] - half) * inv)
    step = np.diff(dense, axis=1)
    cum = np.zeros(_DENSE.size)
    np.cumsum(np.sqrt((step * step).sum(axis=0)), out=cum[1:])
    arc = float(cum[-1])
    target = arc * _FRACTIONS
    pu = np.interp(target, cum, dense[0]) - half
    pv = np.interp(target, cum, dense[1]) - half
    # back to the weights' pixel coordinates: (x, y) = (cx, cy) + lin^-1 (u, v)
    back = np.linalg.inv(lin) if rectify is not None else lin.T
    pts = np.stack([cx + back[0, 0] * pu + back[0, 1] * pv, cy + back[1, 0] * pu + back[1, 1] * pv], axis=1)
    centroid_u = float(_INDEX32[:size] @ width) / float(width.sum())
    evidence = (centroid_u - 0.5 * (u_a + u_b)) / span
    return pts, arc, evidence


def _signal(
    frame: np.ndarray,
    background: np.ndarray,
    sign: float,
    mask: np.ndarray | None,
    x0: int,
    y0: int,
    x1: int,
    y1: int,
) -> np.ndarray:
    """The fish signal D (grey levels, positive on the fish) on the crop [y0:y1, x0:x1].

    ``uint8`` (saturating at 0: only positive values matter) when frame and background are ``uint8``,
    ``float32`` otherwise.
    """
    crop = frame[y0:y1, x0:x1]
    bg = background[y0:y1, x0:x1]
    if crop.dtype == np.uint8 and bg.dtype == np.uint8:
        out = cv2.subtract(bg, crop) if sign > 0 else cv2.subtract(crop, bg)
    else:
        if crop.dtype != np.uint8:
            crop = crop.astype(np.float32)
        out = (
            cv2.subtract(bg, crop, dtype=cv2.CV_32F) if sign > 0 else cv2.subtract(crop, bg, dtype=cv2.CV_32F)
        )
    if mask is not None:
        out[mask[y0:y1, x0:x1]] = 0
    return out


def _measure(
    signal: np.ndarray,
    offset: tuple[int, int],
    threshold: float,
    area_range: tuple[float, float],
    contrast_hint: float | None,
    frame_shape: tuple[int, int],
    rectifier: Callable[[float, float], np.ndarray] | None = None,
) -> _Measurement | None:
    """Measure the fish in ``signal`` (a crop of the frame at ``offset`` = (x0, y0)); None if not found."""
    level = float(math.floor(threshold)) if signal.dtype == np.uint8 else threshold
    binary = _open_isolated(cv2.compare(signal, level, cv2.CMP_GT))
    picked = _select_component(binary, area_range)
    if picked is None:
        return None
    support, (bx, by, bw, bh), _area = picked
    crop = signal[by : by + bh, bx : bx + bw]
    core = crop[binary[by : by + bh, bx : bx + bw] > 0]  # foreground in the group's box
    if core.size < 3:
        return None
    contrast = float(np.partition(core, (3 * core.size) // 4)[(3 * core.size) // 4])
    if contrast_hint is not None:
        contrast = max(contrast, 0.5 * contrast_hint)
    low = max(0.25 * contrast, 0.5 * threshold)
    high = max(0.75 * contrast, low + 1.0)
    weights = crop.astype(np.float32)
    weights -= low
    weights *= 1.0 / (high - low)
    np.clip(weights, 0.0, 1.0, out=weights)
    weights *= support
    rectify = None
    if rectifier is not None:
        rectify = rectifier(offset[0] + bx + 0.5 * bw, offset[1] + by + 0.5 * bh)
    line = _centreline(weights, rectify)
    if line is None:
        return None
    poly, arc, evidence = line
    gx, gy = offset[0] + bx, offset[1] + by
    poly += np.array([gx, gy], dtype=float)[None, :]
    fh, fw = frame_shape
    bbox = (gx, gy, gx + bw, gy + bh)
    touches = bool(bbox[0] <= 0 or bbox[1] <= 0 or bbox[2] >= fw or bbox[3] >= fh)
    return _Measurement(
        polyline=poly,
        arc_length=arc,
        width_evidence=evidence,
        area=float(weights.sum()),
        contrast=contrast,
        bbox=bbox,
        touches_border=touches,
    )


# ------------------------------------------------------------------------------------------------
# the track
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Track:
    """A tracked video, in pixels.

    Attributes
    ----------
    frame : ndarray of int, shape (N,)
        Frame index (0-based).
    t : ndarray, shape (N,)
        Time ``frame / fps`` [s].
    found : ndarray of bool, shape (N,)
        True where the fish was measured; False rows are gaps (NaN landmarks).
    nose, mid, tail, p75 : ndarray, shape (N, 2)
        Nose tip, mid-body (half arc length), tail tip, and the midline point at 0.75 of the arc length
        [px].
    orientation_confidence : ndarray, shape (N,)
        Confidence in [0, 1] that nose and tail are not swapped (0 in gaps).
    length_px, area_px : ndarray, shape (N,)
        Arc length of the centreline [px] and weighted silhouette area [px^2].
    centreline : ndarray, shape (N, K, 2)
        The centreline from nose to tail tip, K points uniform in pixel arc length [px] (NaN in gaps).
    problems : list of dict
        One entry per problem frame: ``frame``, ``t``, ``problem`` (``not_found``, ``jump``,
        ``low_orientation_confidence``, ``touches_border``) and ``detail``.
    info : dict
        Source, background, options, body length, timing.
    """

    frame: np.ndarray
    t: np.ndarray
    found: np.ndarray
    nose: np.ndarray
    mid: np.ndarray
    tail: np.ndarray
    p75: np.ndarray
    orientation_confidence: np.ndarray
    length_px: np.ndarray
    area_px: np.ndarray
    centreline: np.ndarray
    problems: list[dict[str, Any]] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def found_fraction(self) -> float:
        """Fraction of frames with the fish found."""
        return float(np.mean(self.found)) if self.found.size else 0.0

    @property
    def body_length_px(self) -> float:
        """Median centreline length over the found frames [px]."""
        return float(self.info.get("body_length_px", math.nan))

    def landmarks(self, calibration: Calibration | None = None) -> dict[str, np.ndarray]:
        """Nose, mid-body, P75 and tail tip in the calibration's coordinates, with arc lengths there.

        The arc-length fractions (1/2 for the mid-body, 3/4 for P75) are taken along the centreline
        mapped to the output frame, so that under a perspective calibration the mid-body is the point
        at half the body's length in metres (half the pixel arc is not, when the scale varies along the
        body). Returns ``nose``, ``mid``, ``p75``, ``tail`` (N, 2), ``length`` (N,) in output units and
        ``mid_px`` (N, 2), the mid-body in pixels.
        """
        cal = Calibration.uncalibrated() if calibration is None else calibration
        if cal.kind != "tank-corners":  # uniform scale: pixel and output arc fractions agree
            return {
                "nose": cal.to_output(self.nose),
                "mid": cal.to_output(self.mid),
                "p75": cal.to_output(self.p75),
                "tail": cal.to_output(self.tail),
                "length": self.length_px * (1.0 / cal.px_per_m if cal.calibrated else 1.0),
                "mid_px": self.mid,
            }
        line_px = self.centreline
        line = cal.to_output(line_px)
        step = np.diff(line, axis=1)
        cum = np.zeros(line.shape[:2])
        cum[:, 1:] = np.cumsum(np.hypot(step[..., 0], step[..., 1]), axis=1)
        total = cum[:, -1]
        out: dict[str, np.ndarray] = {"nose": line[:, 0], "tail": line[:, -1], "length": total}
        n = line.shape[0]
        rows = np.arange(n)
        ok = np.isfinite(total) & (total > 0)
        for name, fraction in (("mid", 0.5), ("p75", 0.75)):
            target = fraction * np.where(ok, total, 0.0)
            k = np.clip(
                (np.where(ok[:, None], cum, np.inf) < target[:, None]).sum(axis=1) - 1, 0, line.shape[1] - 2
            )
            c0, c1 = cum[rows, k], cum[rows, k + 1]
            with np.errstate(invalid="ignore", divide="ignore"):
                frac = np.where(c1 > c0, (target - c0) / (c1 - c0), 0.0)
            frac = frac[:, None]
            point = line[rows, k] + frac * (line[rows, k + 1] - line[rows, k])
            point[~ok] = np.nan
            out[name] = point
            if name == "mid":
                mid_px = line_px[rows, k] + frac * (line_px[rows, k + 1] - line_px[rows, k])
                mid_px[~ok] = np.nan
                out["mid_px"] = mid_px
        return out

    def body_length(self, calibration: Calibration | None = None) -> float:
        """Median centreline length over the found frames, in the calibration's units."""
        length = self.landmarks(calibration)["length"]
        return float(np.nanmedian(length)) if np.isfinite(length).any() else math.nan

    def columns(self, calibration: Calibration | None = None) -> dict[str, np.ndarray]:
        """The ``track.csv`` columns (:data:`TRACK_COLUMNS`) in the calibration's units.

        Positions from :meth:`landmarks` (m, or px when uncalibrated); ``heading`` is the angle of
        mid -> nose in the mapped frame against its +x axis towards +y, unwrapped over the found frames
        [rad]; ``tail_angle`` is ``heading - angle(p75 - tail)`` wrapped to [-pi, pi) [rad]. ``mid_x_px``
        and ``mid_y_px`` keep the pixel mid-body for overlays.
        """
        marks = self.landmarks(calibration)
        nose, mid, tail, p75 = marks["nose"], marks["mid"], marks["tail"], marks["p75"]
        heading = np.arctan2(nose[:, 1] - mid[:, 1], nose[:, 0] - mid[:, 0])
        ok = np.isfinite(heading)
        if ok.any():
            heading[ok] = np.unwrap(heading[ok])
        back = np.arctan2(p75[:, 1] - tail[:, 1], p75[:, 0] - tail[:, 0])
        tail_angle = (heading - back + math.pi) % (2 * math.pi) - math.pi
        return {
            "frame": self.frame.astype(np.int64),
            "t": self.t,
            "nose_x": nose[:, 0],
            "nose_y": nose[:, 1],
            "mid_x": mid[:, 0],
            "mid_y": mid[:, 1],
            "tail_x": tail[:, 0],
            "tail_y": tail[:, 1],
            "heading": heading,
            "tail_angle": tail_angle,
            "found": self.found.astype(np.int64),
            "orientation_confidence": self.orientation_confidence,
            "mid_x_px": marks["mid_px"][:, 0],
            "mid_y_px": marks["mid_px"][:, 1],
            "length_px": self.length_px,
            "area_px": self.area_px,
        }


def _working_background(model: BackgroundModel, dtype: np.dtype) -> np.ndarray:
    """The background in the frames' type: rounded to ``uint8`` for 8-bit frames (fast saturating
    differences; the rounding, at most half a grey level, is far below the noise), float32 otherwise."""
    if dtype == np.uint8:
        return np.clip(np.rint(model.image), 0, 255).astype(np.uint8)
    return model.image.astype(np.float32)


def _learn_size(
    samples: Sequence[np.ndarray],
    model: BackgroundModel,
    background: np.ndarray,
    mask: np.ndarray | None,
    threshold: float,
    rectifier: Callable[[float, float], np.ndarray] | None = None,
) -> tuple[float | None, float | None, float | None]:
    """Median (area, length, contrast) of the fish in up to 5 of the samples (None when not seen)."""
    h, w = background.shape
    areas, lengths, contrasts = [], [], []
    picks = np.unique(np.linspace(0, len(samples) - 1, min(5, len(samples))).round().astype(int))
    samples = [samples[int(i)] for i in picks]
    for frame in samples:
        sig = _signal(frame, background, model.sign, mask, 0, 0, w, h)
        m = _measure(sig, (0, 0), threshold, (_MIN_AREA_PX, 0.25 * h * w), None, (h, w), rectifier)
        if m is not None:
            areas.append(m.area)
            lengths.append(m.arc_length)
            contrasts.append(m.contrast)
    if len(areas) < 2:
        return None, None, None
    return float(np.median(areas)), float(np.median(lengths)), float(np.median(contrasts))


def _link(prev: np.ndarray, cur: np.ndarray, length: float) -> tuple[int, float]:
    """Relative orientation of two frames from their end points, and how clear it is (0..1).

    Returns (+1 if end A of ``cur`` continues end A of ``prev``, else -1; strength).
    """
    a0, b0 = prev[0], prev[-1]
    a1, b1 = cur[0], cur[-1]
    same = float(np.hypot(*(a1 - a0)) + np.hypot(*(b1 - b0)))
    swap = float(np.hypot(*(a1 - b0)) + np.hypot(*(b1 - a0)))
    strength = min(1.0, abs(swap - same) / max(0.5 * length, 1e-9))
    return (1 if same <= swap else -1), strength


def _resolve_orientation(
    measurements: list[_Measurement | None], fps: float, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """Choose per frame whether end A is the nose (+1) or end B (-1), and a confidence in [0, 1]."""
    n = len(measurements)
    orient = np.zeros(n, dtype=int)
    conf = np.zeros(n)
    idx = [i for i, m in enumerate(measurements) if m is not None]
    if not idx:
        return orient, conf
    max_gap = max(2, int(round(0.5 * fps)))
    segments: list[list[tuple[int, int, float]]] = []  # (frame, relative sign, link strength)
    current: list[tuple[int, int, float]] = [(idx[0], 1, 1.0)]
    for prev_i, i in zip(idx[:-1], idx[1:]):
        prev_m, m = measurements[prev_i], measurements[i]
        sign, strength = _link(prev_m.polyline, m.polyline, length)  # type: ignore[union-attr]
        if i - prev_i > max_gap or strength < 0.25:
            segments.append(current)
            current = [(i, 1, 1.0)]
        else:
            current.append((i, current[-1][1] * sign, strength))
    segments.append(current)
    for seg in segments:
        frames = np.array([f for f, _, _ in seg])
        rel = np.array([r for _, r, _ in seg], dtype=float)
        strength = np.array([s for _, _, s in seg])
        ev = np.array([measurements[f].width_evidence for f in frames]) * rel  # type: ignore[union-attr]
        total = float(ev.sum())
        # direction of travel: the head end leads (a weak cue; fish can drift or back up)
        centres = np.array([measurements[f].centre for f in frames])  # type: ignore[union-attr]
        heads = np.array(
            [
                measurements[f].polyline[0] if r > 0 else measurements[f].polyline[-1]  # type: ignore[union-attr]
                for f, r in zip(frames, rel)
            ]
        )
        motion = 0.0
        if len(frames) > 2:
            vel = np.gradient(centres, frames, axis=0)
            direc = heads - centres
            direc /= np.maximum(np.hypot(direc[:, 0], direc[:, 1]), 1e-9)[:, None]
            motion = float(np.sum(vel * direc)) / max(length, 1e-9)
        score = total + 0.05 * motion
        choice = 1 if score >= 0 else -1
        seg_conf = 1.0 - math.exp(-abs(score) / 0.1)
        agree = np.sign(ev) * choice >= 0
        frame_conf = seg_conf * np.where(agree, 1.0, 0.6) * np.clip(0.5 + strength, 0.0, 1.0)
        orient[frames] = (rel * choice).astype(int)
        conf[frames] = frame_conf
    return orient, conf


def track_source(
    source: FrameSource,
    options: TrackerOptions | None = None,
    progress: Callable[[int, int], None] | None = None,
    calibration: Calibration | None = None,
) -> Track:
    """Track the fish through every frame of ``source``.

    Parameters
    ----------
    source : FrameSource
        Video file or image folder (:func:`thunnus.video.source.open_source`).
    options : TrackerOptions, optional
        Tracking options (defaults: automatic polarity, 0.5 BL/frame jump limit, no mask).
    progress : callable, optional
        Called as ``progress(frames_done, frames_total)`` every few frames.
    calibration : Calibration, optional
        With a perspective calibration (tank corners) each silhouette is measured in a locally
        rectified frame (the homography's local linear map, scaled to keep pixel areas), so that its
        cross-sections are square to its axis as in the tank; outputs stay in pixels.

    Returns
    -------
    Track
        Landmarks in pixels for every frame (gaps as NaN).

    Raises
    ------
    TrackingError
        When the fish is found in fewer than ``options.min_found_fraction`` of the frames.
    InputFileError
        When the video turns out to be truncated or unreadable while decoding.
    """
    opts = TrackerOptions() if options is None else options
    info_src = source.info
    h, w = info_src.height_px, info_src.width_px
    if opts.mask is not None and opts.mask.shape != (h, w):
        raise ParameterError(f"mask: shape {opts.mask.shape} differs from the frames' {(h, w)}")
    started = time.perf_counter()
    stream = source.stream()  # decoding starts now, in parallel with the background sampling
    try:
        samples = source.sample(opts.background_samples)
        if len(samples) < 3:
            raise TrackingError(
                f"{info_src.path}: {len(samples)} frames; a background model needs at least 3 frames"
            )
        model = build_background(samples, opts.polarity, opts.mask, opts.threshold_sigma)
        base_threshold = max(opts.threshold_sigma * model.noise_sigma, 2.0 * opts.threshold_sigma)
        background = _working_background(model, samples[0].dtype)
        rectifier = calibration.rectifier() if calibration is not None else None
        area0, length0, contrast0 = _learn_size(
            samples, model, background, opts.mask, base_threshold, rectifier
        )
        del samples
        if opts.body_length_px is not None:
            length0 = float(opts.body_length_px)
        background_s = time.perf_counter() - started
        measurements, reasons, contrasts = _run(
            stream,
            background,
            model.sign,
            opts,
            (h, w),
            info_src.frame_count,
            area0,
            length0,
            contrast0,
            base_threshold,
            progress,
            rectifier,
        )
    finally:
        stream.close()
    elapsed = time.perf_counter() - started
    n = len(measurements)
    found_idx = [i for i, m in enumerate(measurements) if m is not None]
    if n == 0 or len(found_idx) < max(1, opts.min_found_fraction * n):
        detail = (
            f"polarity {model.polarity}, noise {model.noise_sigma:.1f} grey levels; a fish that never moves "
            "is part of the background"
        )
        if not found_idx:
            raise TrackingError(f"{info_src.path}: no fish found in any frame ({n} frames; {detail})")
        raise TrackingError(
            f"{info_src.path}: no fish found: a plausible fish in only {len(found_idx)} of {n} "
            f"frames (fewer than {100 * opts.min_found_fraction:g} %; {detail})"
        )
    lengths = np.array([measurements[i].arc_length for i in found_idx])  # type: ignore[union-attr]
    body_length = float(np.median(lengths))
    orient, conf = _resolve_orientation(measurements, info_src.fps, body_length)
    nan2 = np.full((n, 2), np.nan)
    nose, mid, tail, p75 = nan2.copy(), nan2.copy(), nan2.copy(), nan2.copy()
    length_px = np.full(n, np.nan)
    area_px = np.full(n, np.nan)
    centreline = np.full((n, _POLYLINE_POINTS, 2), np.nan)
    k75 = int(round(0.75 * (_POLYLINE_POINTS - 1)))
    for i in found_idx:
        m = measurements[i]
        poly = m.polyline if orient[i] > 0 else m.polyline[::-1]  # type: ignore[union-attr]
        nose[i], tail[i] = poly[0], poly[-1]
        mid[i] = poly[_POLYLINE_POINTS // 2]
        p75[i] = poly[k75]
        centreline[i] = poly
        length_px[i] = m.arc_length  # type: ignore[union-attr]
        area_px[i] = m.area  # type: ignore[union-attr]
    found = np.zeros(n, bool)
    found[found_idx] = True
    frames = np.arange(n)
    t = frames / info_src.fps
    problems: list[dict[str, Any]] = []
    for i in range(n):
        if reasons[i]:
            problems.append({"frame": i, "t": float(t[i]), "problem": reasons[i][0], "detail": reasons[i][1]})
        elif conf[i] < 0.5:
            problems.append(
                {
                    "frame": i,
                    "t": float(t[i]),
                    "problem": "low_orientation_confidence",
                    "detail": f"orientation confidence {conf[i]:.2f}",
                }
            )
        elif measurements[i].touches_border:  # type: ignore[union-attr]
            problems.append(
                {
                    "frame": i,
                    "t": float(t[i]),
                    "problem": "touches_border",
                    "detail": "the fish touches the image border; landmarks may be cut",
                }
            )
    info = {
        "source": {
            "path": str(info_src.path),
            "kind": info_src.kind,
            "width_px": w,
            "height_px": h,
            "fps": info_src.fps,
            "fps_source": info_src.fps_source,
            "frame_count": n,
            "codec": info_src.codec,
            "grey": info_src.grey_mode,
        },
        "background": model.to_dict(),
        "threshold_grey_levels": base_threshold,
        "body_length_px": body_length,
        "contrast_grey_levels": float(np.median(contrasts)) if contrasts else math.nan,
        "options": {
            "polarity": opts.polarity,
            "max_jump_bl": opts.max_jump_bl,
            "masked_px": int(opts.mask.sum()) if opts.mask is not None else 0,
            "background_samples": opts.background_samples,
            "threshold_sigma": opts.threshold_sigma,
        },
        "frames": n,
        "frames_found": len(found_idx),
        "found_fraction": len(found_idx) / n,
        "seconds": {"background": background_s, "total": elapsed},
        "frames_per_second": n / elapsed if elapsed > 0 else math.nan,
    }
    return Track(
        frame=frames,
        t=t,
        found=found,
        nose=nose,
        mid=mid,
        tail=tail,
        p75=p75,
        orientation_confidence=np.where(found, conf, 0.0),
        length_px=length_px,
        area_px=area_px,
        centreline=centreline,
        problems=problems,
        info=info,
    )


def _run(
    stream: Any,
    bg: np.ndarray,
    sign: float,
    opts: TrackerOptions,
    shape: tuple[int, int],
    total: int,
    area0: float | None,
    length0: float | None,
    contrast0: float | None,
    base_threshold: float,
    progress: Callable[[int, int], None] | None,
    rectifier: Callable[[float, float], np.ndarray] | None = None,
) -> tuple[list[_Measurement | None], list[tuple[str, str] | None], list[float]]:
    """The per-frame loop: crop around the predicted position, segment, measure, check the jump.

    Crops, in order, until one holds the whole fish: a tight one around the position predicted from
    the last displacement (half a body length plus three times the last step plus 10 px around it), one
    that covers the largest plausible jump, the whole frame.
    """
    h, w = shape
    mask = opts.mask
    measurements: list[_Measurement | None] = []
    reasons: list[tuple[str, str] | None] = []
    contrasts: list[float] = []
    length = length0
    area = area0
    contrast = contrast0
    last_pos: np.ndarray | None = None
    velocity = np.zeros(2)
    last_frame = -1
    report_every = max(1, total // 200) if total else 25
    for index, frame in stream:
        threshold = base_threshold if contrast is None else max(base_threshold, 0.2 * contrast)
        if area is not None:
            area_range = (max(_MIN_AREA_PX, _AREA_BOUNDS[0] * area), _AREA_BOUNDS[1] * area)
        else:
            area_range = (_MIN_AREA_PX, 0.25 * h * w)
        m: _Measurement | None = None
        limit = math.inf
        elapsed = index - last_frame
        if last_pos is not None and length is not None:
            limit = opts.max_jump_bl * length * elapsed
        if opts.use_roi and last_pos is not None and length is not None and elapsed <= 2:
            predicted = last_pos + velocity * elapsed
            step = float(np.hypot(velocity[0], velocity[1])) * elapsed
            halves = [
                int(math.ceil(0.5 * length + 3.0 * step)) + 10,
                int(math.ceil(length * (0.5 + opts.max_jump_bl * elapsed))) + 8,
            ]
            if halves[0] >= halves[1]:
                halves = halves[1:]
            for k, half in enumerate(halves):
                centre = predicted if k == 0 else last_pos
                cx, cy = int(round(centre[0])), int(round(centre[1]))
                x0, y0 = max(cx - half, 0), max(cy - half, 0)
                x1, y1 = min(cx + half + 1, w), min(cy + half + 1, h)
                if x1 - x0 < 4 or y1 - y0 < 4:
                    continue
                sig = _signal(frame, bg, sign, mask, x0, y0, x1, y1)
                m = _measure(sig, (x0, y0), threshold, area_range, contrast, shape, rectifier)
                if m is not None and _cut_by_crop(m.bbox, x0, y0, x1, y1, w, h):
                    m = None  # cut by the crop: try a larger one
                if m is not None:
                    break
        if m is None:
            sig = _signal(frame, bg, sign, mask, 0, 0, w, h)
            m = _measure(sig, (0, 0), threshold, area_range, contrast, shape, rectifier)
        reason: tuple[str, str] | None = None
        if m is None:
            reason = ("not_found", "no plausible blob")
        elif last_pos is not None and float(np.hypot(*(m.centre - last_pos))) > limit:
            dist = float(np.hypot(*(m.centre - last_pos)))
            reason = ("jump", f"blob {dist:.1f} px from the last position (limit {limit:.1f} px)")
            m = None
        measurements.append(m)
        reasons.append(reason)
        if m is not None:
            if last_pos is not None:
                velocity = (m.centre - last_pos) / (index - last_frame)
            last_pos = m.centre
            last_frame = index
            contrasts.append(m.contrast)
            if len(contrasts) <= 50 or index % 10 == 0:
                recent = contrasts[-51:]
                contrast = float(np.median(recent))
            if length is None or area is None:
                found = [x for x in measurements if x is not None]
                if len(found) >= 5:
                    length = float(np.median([x.arc_length for x in found]))
                    area = float(np.median([x.area for x in found]))
        if progress is not None and (index + 1) % report_every == 0:
            progress(index + 1, total)
    if progress is not None:
        progress(len(measurements), len(measurements))
    return measurements, reasons, contrasts


def _cut_by_crop(bbox: tuple[int, int, int, int], x0: int, y0: int, x1: int, y1: int, w: int, h: int) -> bool:
    """True when the silhouette reaches an edge of the crop that is not an edge of the frame."""
    bx0, by0, bx1, by1 = bbox
    return bool(
        (bx0 <= x0 and x0 > 0) or (by0 <= y0 and y0 > 0) or (bx1 >= x1 and x1 < w) or (by1 >= y1 and y1 < h)
    )
