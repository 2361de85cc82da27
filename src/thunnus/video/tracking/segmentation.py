"""One frame: the fish signal against the background, thresholding, grouping, the chosen silhouette.

:func:`measure` finds the largest plausible silhouette in a crop of the signal and measures its
centreline (:mod:`.centreline`) into a :class:`Measurement`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from thunnus.video.tracking.centreline import POLYLINE_POINTS, centreline

__all__ = ["MIN_AREA_PX", "Measurement", "count_groups", "measure", "measure_all", "open_isolated", "signal"]

MIN_AREA_PX = 40.0  # smallest grouped blob (after the 5 x 5 grouping dilation) taken for a fish [px]
_GROUP_KERNEL = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))


def open_isolated(binary: np.ndarray) -> np.ndarray:
    """Remove isolated foreground pixels (0/255 ``uint8`` in, same out).

    The union of the openings by the four two-pixel segments (horizontal, vertical, both diagonals):
    a pixel survives if any of its 8 neighbours is foreground too. Unlike a 2 x 2 or 3 x 3 opening it
    keeps one-pixel-wide structures such as a thin caudal fin seen edge-on.
    """
    count = cv2.boxFilter(binary, cv2.CV_16U, (3, 3), normalize=False, borderType=cv2.BORDER_CONSTANT)
    return cv2.bitwise_and(binary, cv2.compare(count, 255, cv2.CMP_GT))  # itself (255) + a neighbour





@dataclass
class Measurement:
    """What one frame shows, before head and tail are told apart (pixels)."""

    polyline: np.ndarray  # (5, 2) centreline points at arc fractions 0, 1/4, 1/2, 3/4, 1 from end A
    arc_length: float  # [px]
    width_evidence: float  # centroid of the width profile towards A, in body lengths (> 0: head at A)
    area: float  # weighted area [px^2]
    contrast: float  # fish contrast C [grey levels]
    bbox: tuple[int, int, int, int]  # silhouette bounds in the frame, x0, y0, x1, y1 (exclusive) [px]
    touches_border: bool
    touches_mask: bool = False
    grouped_area: float = 0.0  # area of the grouped (dilated) silhouette [px^2]
    others: tuple[tuple[float, tuple[int, int, int, int]], ...] = ()  # other plausible groups in the crop

    @property
    def centre(self) -> np.ndarray:
        return self.polyline[POLYLINE_POINTS // 2]


def _components(
    binary: np.ndarray, area_range: tuple[float, float]
) -> list[tuple[float, np.ndarray]]:
    """Plausible groups of foreground pieces, largest first: (grouped area, contour).

    Pieces closer than about 2 px are grouped (a dilation before labelling), so a larva's eyes or a
    faint tail stay with the body.
    """
    group = cv2.dilate(binary, _GROUP_KERNEL)
    contours, _ = cv2.findContours(group, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    lo, hi = area_range
    out = []
    for contour in contours:
        if contour.shape[0] < 3:
            continue
        area = cv2.contourArea(contour)
        if lo <= area <= hi:
            out.append((float(area), contour))
    out.sort(key=lambda item: -item[0])
    return out


def _bbox(contour: np.ndarray) -> tuple[int, int, int, int]:
    x, y, w, h = cv2.boundingRect(contour)
    return x, y, x + w, y + h


def signal(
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


def measure(
    signal: np.ndarray,
    offset: tuple[int, int],
    threshold: float,
    area_range: tuple[float, float],
    contrast_hint: float | None,
    frame_shape: tuple[int, int],
    rectifier: Callable[[float, float], np.ndarray] | None = None,
    mask: np.ndarray | None = None,
) -> Measurement | None:
    """Measure the largest plausible silhouette in ``signal`` (a crop of the frame at ``offset`` =
    (x0, y0)); None if there is none. ``mask``: the ignore mask's crop (a silhouette touching it is cut).
    """
    found = measure_all(signal, offset, threshold, area_range, contrast_hint, frame_shape, rectifier, mask, 1)
    return found[0] if found else None


def measure_all(
    signal: np.ndarray,
    offset: tuple[int, int],
    threshold: float,
    area_range: tuple[float, float],
    contrast_hint: float | None,
    frame_shape: tuple[int, int],
    rectifier: Callable[[float, float], np.ndarray] | None = None,
    mask: np.ndarray | None = None,
    count: int = 1,
) -> list[Measurement]:
    """Measure up to ``count`` plausible silhouettes in ``signal``, largest first.

    Each measurement lists the other plausible groups of the crop (``others``: grouped area and
    bounding box in frame pixels), for telling several animals and split bodies apart.
    """
    level = float(math.floor(threshold)) if signal.dtype == np.uint8 else threshold
    binary = open_isolated(cv2.compare(signal, level, cv2.CMP_GT))
    groups = _components(binary, area_range)
    ox, oy = offset
    boxes = [(a, _bbox(c)) for a, c in groups]
    boxes = [(a, (x0 + ox, y0 + oy, x1 + ox, y1 + oy)) for a, (x0, y0, x1, y1) in boxes]
    out = []
    for k, (area, contour) in enumerate(groups[:count]):
        others = tuple(b for j, b in enumerate(boxes) if j != k)
        m = _measure_group(
            signal, binary, contour, area, offset, threshold, contrast_hint, frame_shape, rectifier, mask
        )
        if m is not None:
            m.others = others
            out.append(m)
    return out


def _measure_group(
    signal: np.ndarray,
    binary: np.ndarray,
    contour: np.ndarray,
    grouped_area: float,
    offset: tuple[int, int],
    threshold: float,
    contrast_hint: float | None,
    frame_shape: tuple[int, int],
    rectifier: Callable[[float, float], np.ndarray] | None,
    mask: np.ndarray | None,
) -> Measurement | None:
    bx, by, bw, bh = cv2.boundingRect(contour)
    support = np.zeros((bh, bw), np.uint8)
    cv2.drawContours(support, [contour], -1, 1, thickness=cv2.FILLED, offset=(-bx, -by))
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
    line = centreline(weights, rectify)
    if line is None:
        return None
    poly, arc, evidence = line
    gx, gy = offset[0] + bx, offset[1] + by
    poly += np.array([gx, gy], dtype=float)[None, :]
    fh, fw = frame_shape
    bbox = (gx, gy, gx + bw, gy + bh)
    touches = bool(bbox[0] <= 0 or bbox[1] <= 0 or bbox[2] >= fw or bbox[3] >= fh)
    touches_mask = bool(mask is not None and np.any(mask[by : by + bh, bx : bx + bw][support > 0]))
    return Measurement(
        polyline=poly,
        arc_length=arc,
        width_evidence=evidence,
        area=float(weights.sum()),
        contrast=contrast,
        bbox=bbox,
        touches_border=touches,
        touches_mask=touches_mask,
        grouped_area=grouped_area,
    )


def count_groups(
    signal: np.ndarray,
    threshold: float,
    area_range: tuple[float, float],
    exclude: tuple[int, int, int, int] | None = None,
) -> tuple[tuple[float, tuple[int, int, int, int]], ...]:
    """Plausible groups of a whole-frame signal (grouped area, bounding box), largest first, without
    the one overlapping ``exclude`` (the fish being measured): for counting the animals in view."""
    level = float(math.floor(threshold)) if signal.dtype == np.uint8 else threshold
    binary = open_isolated(cv2.compare(signal, level, cv2.CMP_GT))
    out = []
    for area, contour in _components(binary, area_range):
        box = _bbox(contour)
        if exclude is not None and (
            box[0] < exclude[2] and exclude[0] < box[2] and box[1] < exclude[3] and exclude[1] < box[3]
        ):
            continue
        out.append((area, box))
    return tuple(out)
