"""The frame loop: background, then every frame segmented and measured, then head and tail; a Track."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from thunnus.errors import ParameterError, TrackingError
from thunnus.video.calibration import Calibration
from thunnus.video.source import FrameSource
from thunnus.video.tracking.background import BackgroundModel, build_background, working_background
from thunnus.video.tracking.centreline import POLYLINE_POINTS
from thunnus.video.tracking.options import TrackerOptions
from thunnus.video.tracking.orientation import resolve_orientation
from thunnus.video.tracking.result import Problem, ProblemKind, Track
from thunnus.video.tracking.segmentation import MIN_AREA_PX, Measurement, measure, signal

__all__ = ["track_source"]

_AREA_BOUNDS = (0.3, 3.0)  # plausible blob area relative to the expected one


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
        background = working_background(model, samples[0].dtype)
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
    orient, conf = resolve_orientation(measurements, info_src.fps, body_length)
    nan2 = np.full((n, 2), np.nan)
    nose, mid, tail, p75 = nan2.copy(), nan2.copy(), nan2.copy(), nan2.copy()
    length_px = np.full(n, np.nan)
    area_px = np.full(n, np.nan)
    centreline = np.full((n, POLYLINE_POINTS, 2), np.nan)
    k75 = int(round(0.75 * (POLYLINE_POINTS - 1)))
    for i in found_idx:
        m = measurements[i]
        poly = m.polyline if orient[i] > 0 else m.polyline[::-1]  # type: ignore[union-attr]
        nose[i], tail[i] = poly[0], poly[-1]
        mid[i] = poly[POLYLINE_POINTS // 2]
        p75[i] = poly[k75]
        centreline[i] = poly
        length_px[i] = m.arc_length  # type: ignore[union-attr]
        area_px[i] = m.area  # type: ignore[union-attr]
    found = np.zeros(n, bool)
    found[found_idx] = True
    frames = np.arange(n)
    t = frames / info_src.fps
    problems: list[Problem] = []
    for i in range(n):
        ti = float(t[i])
        if reasons[i]:
            kind, detail = reasons[i]  # type: ignore[misc]
            problems.append(Problem(i, ti, kind, detail))
            continue
        if conf[i] < 0.5:
            problems.append(
                Problem(i, ti, ProblemKind.LOW_ORIENTATION_CONFIDENCE, f"orientation confidence {conf[i]:.2f}")
            )
        if measurements[i].touches_border:  # type: ignore[union-attr]
            problems.append(
                Problem(i, ti, ProblemKind.TRUNCATED, "the fish touches the image border; landmarks may be cut")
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
        sig = signal(frame, background, model.sign, mask, 0, 0, w, h)
        m = measure(sig, (0, 0), threshold, (MIN_AREA_PX, 0.25 * h * w), None, (h, w), rectifier)
        if m is not None:
            areas.append(m.area)
            lengths.append(m.arc_length)
            contrasts.append(m.contrast)
    if len(areas) < 2:
        return None, None, None
    return float(np.median(areas)), float(np.median(lengths)), float(np.median(contrasts))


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
) -> tuple[list[Measurement | None], list[tuple[ProblemKind, str] | None], list[float]]:
    """The per-frame loop: crop around the predicted position, segment, measure, check the jump.

    Crops, in order, until one holds the whole fish: a tight one around the position predicted from
    the last displacement (half a body length plus three times the last step plus 10 px around it), one
    that covers the largest plausible jump, the whole frame.
    """
    h, w = shape
    mask = opts.mask
    measurements: list[Measurement | None] = []
    reasons: list[tuple[ProblemKind, str] | None] = []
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
            area_range = (max(MIN_AREA_PX, _AREA_BOUNDS[0] * area), _AREA_BOUNDS[1] * area)
        else:
            area_range = (MIN_AREA_PX, 0.25 * h * w)
        m: Measurement | None = None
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
                sig = signal(frame, bg, sign, mask, x0, y0, x1, y1)
                m = measure(sig, (x0, y0), threshold, area_range, contrast, shape, rectifier)
                if m is not None and _cut_by_crop(m.bbox, x0, y0, x1, y1, w, h):
                    m = None  # cut by the crop: try a larger one
                if m is not None:
                    break
        if m is None:
            sig = signal(frame, bg, sign, mask, 0, 0, w, h)
            m = measure(sig, (0, 0), threshold, area_range, contrast, shape, rectifier)
        reason: tuple[ProblemKind, str] | None = None
        if m is None:
            reason = (ProblemKind.NOT_FOUND, "no plausible blob")
        elif last_pos is not None and float(np.hypot(*(m.centre - last_pos))) > limit:
            dist = float(np.hypot(*(m.centre - last_pos)))
            reason = (ProblemKind.JUMP, f"blob {dist:.1f} px from the last position (limit {limit:.1f} px)")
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
