"""Is the frame rate plausible? The container's rate against ``--fps``, and against the fish's motion.

Containers often carry a wrong rate (a high-speed camera's clip saved at 10 frames/s, a raw DV
stream). Two checks, reported in ``metrics.json`` (``tracking.frame_rate_check``) and the summary line:

- ``--fps`` given and the container says otherwise: both are reported;
- the tail beat: the dominant frequency of the tail angle, at the rate used, outside
  :data:`TAIL_BEAT_RANGE_HZ` (fish and fish robots beat their tails at about 0.5 to 30 Hz); or a speed
  above :data:`MAX_SPEED_BL_PER_S` body lengths per second.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["MAX_SPEED_BL_PER_S", "TAIL_BEAT_RANGE_HZ", "frame_rate_check", "tail_beat_frequency"]

#: Plausible tail-beat frequencies of swimming fish and fish robots [Hz].
TAIL_BEAT_RANGE_HZ = (0.5, 30.0)
#: Faster than this (median over the track) is implausible for a fish [body lengths per second].
MAX_SPEED_BL_PER_S = 30.0
# a tail beat is measured only when the record shows at least this many cycles: a held deflection or a
# turn (a step or a ramp of the tail angle, as in a coasted turn) puts its spectral peak below 2 cycles
_MIN_CYCLES = 2.0
_MIN_AMPLITUDE_RAD = math.radians(3.0)  # ... and its amplitude is at least this


def tail_beat_frequency(tail_angle: np.ndarray, found: np.ndarray) -> tuple[float | None, float]:
    """Dominant frequency of the tail angle [cycles per frame] and its amplitude [rad]; None when the
    record shows no clear beat (fewer than 2 cycles, or less than 3 degrees)."""
    idx = np.flatnonzero(found & np.isfinite(tail_angle))
    if idx.size < 8:
        return None, 0.0
    frames = np.arange(idx[0], idx[-1] + 1)
    series = np.interp(frames, idx, tail_angle[idx])
    series = series - np.polyval(np.polyfit(frames, series, 1), frames)
    n = series.size
    spectrum = np.abs(np.fft.rfft(series * np.hanning(n)))
    freqs = np.fft.rfftfreq(n)
    if spectrum.size < 3:
        return None, 0.0
    k = int(np.argmax(spectrum[1:])) + 1
    amplitude = float(np.sqrt(2.0) * np.std(series))
    f = float(freqs[k])
    if 1 <= k < spectrum.size - 1:  # the peak between bins: a parabola through the log spectrum
        lo, mid, hi = np.log(spectrum[k - 1 : k + 2] + 1e-300)
        denom = lo - 2 * mid + hi
        if denom < 0:
            f += float(0.5 * (lo - hi) / denom) * float(freqs[1])
    if f * n < _MIN_CYCLES or amplitude < _MIN_AMPLITUDE_RAD:
        return None, amplitude
    return f, amplitude


def frame_rate_check(track: Any, info: Any) -> dict[str, Any]:
    """The frame-rate checks of a track (see the module docstring): values and warnings."""
    warnings: list[str] = []
    fps = float(info.fps)
    container = getattr(info, "container_fps", None)
    out: dict[str, Any] = {"fps": fps, "fps_source": info.fps_source, "container_fps": container}
    if info.fps_source == "option" and container and abs(container - fps) > 0.01 * fps:
        warnings.append(f"the container says {container:g} frames/s; --fps {fps:g} used")
    cols = track.columns()
    per_frame, amplitude = tail_beat_frequency(cols["tail_angle_rad"], track.found)
    beat = None if per_frame is None else per_frame * fps
    out["tail_beat_hz"] = beat
    out["tail_beat_amplitude_deg"] = math.degrees(amplitude)
    lo, hi = TAIL_BEAT_RANGE_HZ
    if beat is not None and not lo <= beat <= hi:
        warnings.append(
            f"at {fps:g} frames/s ({info.fps_source}) the tail beats at {beat:.2g} Hz, outside the "
            f"{lo:g}-{hi:g} Hz of swimming fish: the frame rate is likely wrong; give the camera's rate with --fps"
        )
    body = track.body_length_px
    speed = None
    found = np.flatnonzero(track.found)
    if found.size >= 3 and math.isfinite(body) and body > 0:
        steps = np.hypot(*np.diff(track.mid[found], axis=0).T) / np.diff(found)
        speed = float(np.median(steps)) * fps / body
        if speed > MAX_SPEED_BL_PER_S:
            warnings.append(
                f"at {fps:g} frames/s the fish moves {speed:.0f} body lengths/s, faster than fish swim: "
                "the frame rate is likely wrong; give the camera's rate with --fps"
            )
    out["median_speed_BL_per_s"] = speed
    out["plausible_for_the_motion"] = not any("likely wrong" in w for w in warnings)
    out["warnings"] = warnings
    return out
