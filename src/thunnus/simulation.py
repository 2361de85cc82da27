"""Simulation results (and, below, the simulator that produces them).

A :class:`SimulationResult` is a value: uniformly sampled arrays plus the metadata needed to draw,
measure, save and compare the run. See ``docs/architecture.md`` for the frame and sign conventions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["SimulationResult"]


@dataclass(frozen=True)
class SimulationResult:
    """A simulated run, sampled on a uniform time grid (SI units, radians).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time [s].
    x, y : ndarray, shape (N,)
        Centre of mass in the tank frame [m].
    psi : ndarray, shape (N,)
        Heading from the tank's +x axis towards +y, unwrapped [rad].
    u, v, r : ndarray, shape (N,)
        Surge velocity [m/s], sway velocity [m/s], yaw rate [rad/s] in the body frame.
    tail_angle : ndarray, shape (N,)
        Mean tail deflection in force, positive to starboard [rad].
    tail_amplitude : ndarray, shape (N,)
        Tail-tip beat amplitude H of eq. (6) [m]; zero while the tail does not beat.
    phase : ndarray of int, shape (N,)
        Index of the scenario phase active at each sample.
    tail_frequency_hz : float
        Tail-beat frequency [Hz].
    tail_wave_number : float
        Body wave number kappa of eq. (8) [rad/m].
    body_length_m : float
        Body length L [m].
    cg_from_nose_m : float
        Distance from the nose to the centre of mass [m].
    metadata : dict
        Scenario, parameter values and solver statistics (JSON-serialisable).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    u: np.ndarray
    v: np.ndarray
    r: np.ndarray
    tail_angle: np.ndarray
    tail_amplitude: np.ndarray
    phase: np.ndarray
    tail_frequency_hz: float
    tail_wave_number: float
    body_length_m: float
    cg_from_nose_m: float
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def speed(self) -> np.ndarray:
        """Speed through the water sqrt(u^2 + v^2) [m/s]."""
        return np.hypot(self.u, self.v)

    def columns(self) -> dict[str, np.ndarray]:
        """The sampled arrays by their CSV column names (``trajectory.csv``)."""
        return {
            "t": self.t,
            "x": self.x,
            "y": self.y,
            "psi": self.psi,
            "u": self.u,
            "v": self.v,
            "r": self.r,
            "tail_angle": self.tail_angle,
            "tail_amplitude": self.tail_amplitude,
            "phase": self.phase,
        }
