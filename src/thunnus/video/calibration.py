"""Pixel <-> tank mapping for tracked videos.

Three ways to calibrate, chosen on the command line:

- ``--tank-corners x1,y1,x2,y2,x3,y3,x4,y4`` with ``--tank-size L,W`` (default the paper's 2.5 m x
  0.6 m): the four pixel points of the tank's water-surface corners that are, in tank metres,
  ``(0, 0)``, ``(L, 0)``, ``(L, W)``, ``(0, W)``, in that order. They define a plane homography, which
  is perspective-correct for a camera that is not exactly overhead. The four points must form a convex
  quadrilateral in that order.
- ``--px-per-m P``: a uniform scale; tank ``x = column / P`` and ``y = row / P``, origin at the centre
  of the image's top-left pixel (image and tank axes parallel).
- neither: coordinates stay in pixels, and every output says so (``units = "px"``).

Pixel coordinates follow OpenCV: ``(column, row)``, the centre of the top-left pixel at ``(0, 0)``,
image ``y`` running down. Angles (heading, tail angle) are always computed from points *after*
mapping, so they are angles in the tank frame (``docs/architecture.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from thunnus.errors import ParameterError
from thunnus.video.camera import apply_homography, convex_in_order, homography_from_points

__all__ = [
    "DEFAULT_TANK_SIZE_M",
    "Calibration",
    "calibration_from_options",
    "convex_in_order",
    "homography_from_points",
    "parse_numbers",
]

#: The paper's tank: 2.5 m long, 0.6 m wide (water surface).
DEFAULT_TANK_SIZE_M: tuple[float, float] = (2.5, 0.6)


def parse_numbers(text: str | Sequence[float], count: int, option: str) -> np.ndarray:
    """Parse ``count`` comma-separated finite numbers (or a sequence of them).

    Raises
    ------
    ParameterError
        Naming ``option`` when the text does not hold exactly ``count`` finite numbers.
    """
    if isinstance(text, str):
        parts = [p for p in text.replace(";", ",").replace(" ", ",").split(",") if p.strip()]
    else:
        parts = list(text)
    try:
        values = np.array([float(p) for p in parts], dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{option}: expected {count} comma-separated numbers, got {text!r}") from None
    if values.size != count:
        raise ParameterError(
            f"{option}: expected {count} comma-separated numbers, got {values.size} in {text!r}"
        )
    if not np.all(np.isfinite(values)):
        raise ParameterError(f"{option}: values must be finite numbers, got {text!r}")
    return values


@dataclass(frozen=True)
class Calibration:
    """A pixel <-> output-coordinate mapping.

    Attributes
    ----------
    kind : str
        ``"tank-corners"`` (homography), ``"px-per-m"`` (uniform scale) or ``"none"`` (pixels).
    units : str
        Unit of the mapped coordinates: ``"m"`` or ``"px"``.
    pixel_to_output : ndarray, shape (3, 3)
        Homography from pixels to output coordinates (identity when uncalibrated).
    tank_corners_px : ndarray, shape (4, 2), or None
        The tank corners given [px].
    tank_size_m : (float, float) or None
        Tank length and width [m] (with ``tank-corners``).
    px_per_m : float or None
        Nominal scale [px/m]: the given one, or the local scale at the tank's centre for corners.
    """

    kind: str
    units: str
    pixel_to_output: np.ndarray
    tank_corners_px: np.ndarray | None = None
    tank_size_m: tuple[float, float] | None = None
    px_per_m: float | None = None

    @classmethod
    def uncalibrated(cls) -> Calibration:
        """No calibration: outputs stay in pixels."""
        return cls(kind="none", units="px", pixel_to_output=np.eye(3))

    @classmethod
    def from_scale(cls, px_per_m: float) -> Calibration:
        """A uniform scale [px/m]; the origin at the top-left pixel's centre.

        Raises
        ------
        ParameterError
            When the scale is not a positive finite number.
        """
        try:
            scale = float(px_per_m)
        except (TypeError, ValueError):
            raise ParameterError(f"--px-per-m: {px_per_m!r} is not a number") from None
        if not math.isfinite(scale) or scale <= 0:
            raise ParameterError(
                f"--px-per-m: must be a positive number of pixels per metre, got {px_per_m!r}"
            )
        h = np.diag([1.0 / scale, 1.0 / scale, 1.0])
        return cls(kind="px-per-m", units="m", pixel_to_output=h, px_per_m=scale)

    @classmethod
    def from_tank_corners(
        cls,
        corners_px: np.ndarray | Sequence[float] | str,
        tank_size_m: Sequence[float] | str = DEFAULT_TANK_SIZE_M,
    ) -> Calibration:
        """The homography from the tank's four water-surface corners [px] and its size [m].

        Parameters
        ----------
        corners_px : array-like of 8 numbers or str ``"x1,y1,...,x4,y4"``
            Pixel points of the tank corners ``(0, 0)``, ``(L, 0)``, ``(L, W)``, ``(0, W)`` [px].
        tank_size_m : two numbers or str ``"L,W"``
            Tank length along its long axis and width [m].

        Raises
        ------
        ParameterError
            Wrong count of numbers, non-positive size, or corners that do not form a convex
            quadrilateral in the given order.
        """
        corners = parse_numbers(
            corners_px if isinstance(corners_px, str) else np.ravel(corners_px), 8, "--tank-corners"
        ).reshape(4, 2)
        size = parse_numbers(
            tank_size_m if isinstance(tank_size_m, str) else list(tank_size_m), 2, "--tank-size"
        )
        if np.any(size <= 0):
            raise ParameterError(
                f"--tank-size: length and width must be positive metres, got {tank_size_m!r}"
            )
        if not convex_in_order(corners):
            raise ParameterError(
                "--tank-corners: tank corners do not form a convex quadrilateral (give the pixel "
                "points of tank (0,0), (L,0), (L,W), (0,W) in that order)"
            )
        length, width = float(size[0]), float(size[1])
        tank = np.array([[0.0, 0.0], [length, 0.0], [length, width], [0.0, width]])
        h = homography_from_points(corners, tank)
        centre_px = apply_homography(np.linalg.inv(h), np.array([length / 2, width / 2]))
        eps = 0.5
        p = apply_homography(h, np.array([centre_px, centre_px + [eps, 0.0], centre_px + [0.0, eps]]))
        sx = float(np.hypot(*(p[1] - p[0]))) / eps
        sy = float(np.hypot(*(p[2] - p[0]))) / eps
        return cls(
            kind="tank-corners",
            units="m",
            pixel_to_output=h,
            tank_corners_px=corners,
            tank_size_m=(length, width),
            px_per_m=1.0 / math.sqrt(sx * sy),
        )

    @property
    def calibrated(self) -> bool:
        """True when outputs are in metres."""
        return self.units == "m"

    def to_output(self, points_px: np.ndarray) -> np.ndarray:
        """Map pixel points, shape (..., 2), to output coordinates (m, or px unchanged); NaN stays NaN."""
        return apply_homography(self.pixel_to_output, points_px)

    def jacobian(self, point_px: np.ndarray | tuple[float, float]) -> np.ndarray:
        """Local linear map d(output)/d(pixel) at a pixel point, shape (2, 2) [output units per px]."""
        h = self.pixel_to_output
        x, y = float(point_px[0]), float(point_px[1])
        w = h[2, 0] * x + h[2, 1] * y + h[2, 2]
        u = (h[0, 0] * x + h[0, 1] * y + h[0, 2]) / w
        v = (h[1, 0] * x + h[1, 1] * y + h[1, 2]) / w
        return (
            np.array(
                [
                    [h[0, 0] - u * h[2, 0], h[0, 1] - u * h[2, 1]],
                    [h[1, 0] - v * h[2, 0], h[1, 1] - v * h[2, 1]],
                ]
            )
            / w
        )

    def rectifier(self) -> Callable[[float, float], np.ndarray] | None:
        """For a perspective calibration, a function giving at a pixel point the local map to an
        isotropic frame with unit determinant (the Jacobian scaled to keep areas in px^2); None when
        the mapping is a uniform scale (nothing to rectify)."""
        if self.kind != "tank-corners":
            return None

        def at(x: float, y: float) -> np.ndarray:
            jac = self.jacobian((x, y))
            return jac / math.sqrt(abs(float(np.linalg.det(jac))))

        return at

    def to_pixels(self, points: np.ndarray) -> np.ndarray:
        """Map output coordinates, shape (..., 2), back to pixels."""
        return apply_homography(np.linalg.inv(self.pixel_to_output), points)

    def describe(self) -> str:
        """One line for file headers: what the coordinates are."""
        if self.kind == "tank-corners":
            c = ", ".join(f"({x:g}, {y:g})" for x, y in self.tank_corners_px)  # type: ignore[union-attr]
            length, width = self.tank_size_m  # type: ignore[misc]
            return (
                f"tank frame in metres from the tank corners {c} px = (0,0), ({length:g},0), "
                f"({length:g},{width:g}), (0,{width:g}) m (homography)"
            )
        if self.kind == "px-per-m":
            return (
                f"metres at a uniform {self.px_per_m:g} px/m, origin at the top-left pixel's centre, "
                "x along image columns, y down the image rows"
            )
        return (
            "pixels (uncalibrated): x = image column, y = image row (down), origin at the top-left pixel's "
            "centre"
        )

    def to_dict(self) -> dict[str, object]:
        """JSON-ready description."""
        return {
            "kind": self.kind,
            "units": self.units,
            "tank_corners_px": None if self.tank_corners_px is None else self.tank_corners_px.tolist(),
            "tank_size_m": None if self.tank_size_m is None else list(self.tank_size_m),
            "px_per_m": self.px_per_m,
            "pixel_to_output": self.pixel_to_output.tolist(),
            "description": self.describe(),
        }


def calibration_from_options(
    tank_corners: str | None = None, tank_size: str | None = None, px_per_m: float | None = None
) -> Calibration:
    """Build the calibration the command-line options ask for.

    Raises
    ------
    ParameterError
        Both ``--tank-corners`` and ``--px-per-m``; ``--tank-size`` without corners; bad values.
    """
    if tank_corners is not None and px_per_m is not None:
        raise ParameterError("--tank-corners and --px-per-m: give one calibration, not both")
    if tank_corners is not None:
        return Calibration.from_tank_corners(
            tank_corners, tank_size if tank_size is not None else DEFAULT_TANK_SIZE_M
        )
    if tank_size is not None:
        raise ParameterError("--tank-size: only meaningful with --tank-corners")
    if px_per_m is not None:
        return Calibration.from_scale(px_per_m)
    return Calibration.uncalibrated()
