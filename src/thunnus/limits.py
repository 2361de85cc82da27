"""Bounded work: the estimate of what a scenario or a render asks for, checked against documented limits.

Before anything is allocated, :func:`check_simulation_work` and :func:`check_render_work` estimate the
output samples (or video frames) and the memory a request needs, and raise a one-line
:class:`~thunnus.errors.LimitError` naming the key and the limit when it is beyond them. One rule,
:func:`check_work`, holds the limits for every caller (``simulate``, batches, ``render``).

Limits (``docs/cli.md``, "Limits"):

- :data:`MAX_SAMPLES` = 10^7 output samples of a simulated run (summed over a batch's members);
- :data:`MAX_DURATION_S` = 10^5 s of simulated time (the integrator steps at least a few dozen times
  per tail beat whatever the output rate);
- :data:`MAX_CONTROL_STEPS` = 10^6 samples of a closed-loop controller (each one restarts the
  integrator);
- :data:`MAX_FRAMES` = 10^6 video frames (over 9 hours at 29.97 frames/s);
- :data:`MAX_BYTES` = 2 GiB of estimated memory.

These are the bounds of an interactive tool on a laptop, not of the physics: a run of the paper's
experiments needs a few thousand samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from thunnus.errors import LimitError

__all__ = [
    "BYTES_PER_PIXEL",
    "BYTES_PER_SAMPLE",
    "MAX_BYTES",
    "MAX_CONTROL_STEPS",
    "MAX_DURATION_S",
    "MAX_FRAMES",
    "MAX_SAMPLES",
    "WorkEstimate",
    "check_control_work",
    "check_render_work",
    "check_simulation_work",
    "check_work",
    "format_bytes",
]

MAX_SAMPLES = 10**7
MAX_DURATION_S = 1.0e5
MAX_FRAMES = 10**6
MAX_CONTROL_STEPS = 10**6
MAX_BYTES = 2 * 1024**3

#: Memory per output sample of a run: 10 float64 columns, about three copies while solving and
#: writing, and about 16 bytes of CSV text per field [bytes].
BYTES_PER_SAMPLE = 10 * (3 * 8 + 16)
#: Memory per pixel of a render: the float32 and uint8 background images, lighting, texture, masks,
#: the noise pool and the frame being encoded [bytes].
BYTES_PER_PIXEL = 64
#: Memory per rendered frame kept for the truth table: 16 float64 columns [bytes].
BYTES_PER_FRAME = 16 * 8


@dataclass(frozen=True)
class WorkEstimate:
    """What a request asks for: output samples (or frames) and memory [bytes]."""

    samples: int
    bytes: int


def format_bytes(n: float) -> str:
    """``n`` bytes in the largest binary unit that keeps it at least 1 (``745 GiB``)."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PiB"  # pragma: no cover


def check_work(what: str, *, samples: float, bytes_: float, sample_limit: int, sample_word: str) -> WorkEstimate:
    """Raise :class:`LimitError` naming ``what`` when ``samples`` or ``bytes_`` exceed the limits.

    Parameters
    ----------
    what : str
        The key (and value) responsible, e.g. ``"scenario.duration_s = 1e+09"``.
    samples : float
        Estimated samples or frames.
    bytes_ : float
        Estimated memory [bytes].
    sample_limit : int
        Limit of ``samples``.
    sample_word : str
        What a sample is, for the message (``"output samples"``, ``"frames"``).
    """
    if not math.isfinite(samples) or samples > sample_limit:
        raise LimitError(f"{what} asks for {samples:.4g} {sample_word} (about {format_bytes(bytes_)}); "
                         f"the limit is {sample_limit:.0e} {sample_word}")
    if not math.isfinite(bytes_) or bytes_ > MAX_BYTES:
        count = f" ({samples:.4g} {sample_word})" if samples > 1 else ""
        raise LimitError(f"{what} needs about {format_bytes(bytes_)} of memory{count}; "
                         f"the limit is {format_bytes(MAX_BYTES)}")
    return WorkEstimate(int(samples), int(bytes_))


def check_simulation_work(duration_s: float, output_rate_hz: float, members: int = 1,
                          origin: str = "scenario") -> WorkEstimate:
    """Estimate and bound a simulation of ``members`` runs of ``duration_s`` sampled at ``output_rate_hz``.

    Raises
    ------
    LimitError
        One line naming the key (``duration_s`` or ``output_rate_hz``, whichever is further beyond its
        usual value) and the limit.
    """
    if duration_s > MAX_DURATION_S:
        raise LimitError(f"{origin}.duration_s = {duration_s:g}: the limit is {MAX_DURATION_S:.0e} s of "
                         "simulated time")
    samples = members * (math.floor(duration_s * output_rate_hz) + 2)
    # name the key that is further from its usual value (20 s, 100 Hz)
    key = ("duration_s", duration_s) if duration_s / 20.0 >= output_rate_hz / 100.0 else (
        "output_rate_hz", output_rate_hz)
    other = (f"output_rate_hz = {output_rate_hz:g} Hz" if key[0] == "duration_s"
             else f"duration_s = {duration_s:g} s")
    what = f"{origin}.{key[0]} = {key[1]:g} (with {other}" + (f", {members} runs)" if members > 1 else ")")
    return check_work(what, samples=samples, bytes_=samples * BYTES_PER_SAMPLE, sample_limit=MAX_SAMPLES,
                      sample_word="output samples")


def check_control_work(duration_s: float, sample_time_s: float, origin: str = "control") -> WorkEstimate:
    """Bound the controller samples of a closed-loop run (``duration_s / sample_time_s``).

    Raises
    ------
    LimitError
        One line naming ``control.sample_time_s`` and the limit.
    """
    steps = math.floor(duration_s / sample_time_s) + 1 if sample_time_s > 0 else math.inf
    return check_work(f"{origin}.sample_time_s = {sample_time_s:g} (over duration_s = {duration_s:g} s)",
                      samples=steps, bytes_=steps * 4 * 8, sample_limit=MAX_CONTROL_STEPS,
                      sample_word="controller samples")


def check_render_work(width_px: int, height_px: int, duration_s: float | None = None,
                      fps: float | None = None) -> WorkEstimate:
    """Estimate and bound a render of ``width_px`` x ``height_px`` over ``duration_s`` at ``fps``.

    Without ``duration_s`` and ``fps`` only the image size is checked (one frame).

    Raises
    ------
    LimitError
        One line naming ``--width``/``--height`` or ``--fps`` and the run's duration, and the limit.
    """
    frames = 1.0 if duration_s is None or fps is None else math.floor(duration_s * fps + 1e-9) + 1
    bytes_ = width_px * height_px * BYTES_PER_PIXEL + frames * BYTES_PER_FRAME
    if frames > MAX_FRAMES:
        return check_work(f"--fps {fps:g} over the run's {duration_s:g} s", samples=frames, bytes_=bytes_,
                          sample_limit=MAX_FRAMES, sample_word="frames")
    return check_work(f"--width {width_px} x --height {height_px}", samples=frames, bytes_=bytes_,
                      sample_limit=MAX_FRAMES, sample_word="frames")
