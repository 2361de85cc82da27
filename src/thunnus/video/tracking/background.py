"""The background model: what the empty tank looks like, the fish's polarity and the noise level.

The per-pixel median of frames sampled across the input is the empty tank as long as the fish covers
any pixel in fewer than half of the samples; where it sat still long enough to leak into the median,
the background is repaired from the samples on the empty side.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from thunnus.errors import TrackingError

__all__ = ["BackgroundModel", "build_background", "working_background"]

_OPEN_KERNEL = np.ones((2, 2), np.uint8)  # for the background's polarity and still-fish masks
_GROUP_KERNEL = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))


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


def working_background(model: BackgroundModel, dtype: np.dtype) -> np.ndarray:
    """The background in the frames' type: rounded to ``uint8`` for 8-bit frames (fast saturating
    differences; the rounding, at most half a grey level, is far below the noise), float32 otherwise."""
    if dtype == np.uint8:
        return np.clip(np.rint(model.image), 0, 255).astype(np.uint8)
    return model.image.astype(np.float32)


