"""The image scale at the tank's centre under perspective, against OpenCV's own homography.

The default camera is affine (the same scale everywhere), so a scale taken at the wrong point or over
a long step goes unnoticed there; a tilted camera's scale changes across the tank.
"""

import math

import cv2
import numpy as np
import pytest

from thunnus.video.camera import CameraSpec, nominal_px_per_m, tank_to_pixels

# the tank seen at an angle: its far end (x = L) smaller than its near end
CORNERS = [[20.0, 120.0], [700.0, 190.0], [690.0, 290.0], [30.0, 360.0]]


def _scale_at(h, x, y):
    """sqrt(|dp/dx| |dp/dy|) of the homography h at tank point (x, y), differentiated analytically."""
    X = np.array([x, y, 1.0])
    uvw = h @ X
    w = uvw[2]
    jac = (h[:2, :2] * w - np.outer(uvw[:2], h[2, :2])) / w**2
    return math.sqrt(np.hypot(*jac[:, 0]) * np.hypot(*jac[:, 1]))


def test_nominal_scale_is_the_local_scale_at_the_tank_centre_under_perspective():
    spec = CameraSpec(tank_corners_px=CORNERS)
    src = np.array([[0.0, 0.0], [2.5, 0.0], [2.5, 0.6], [0.0, 0.6]], dtype=np.float32)
    h = cv2.getPerspectiveTransform(src, np.array(CORNERS, dtype=np.float32)).astype(float)
    # the library and OpenCV agree on the mapping itself
    np.testing.assert_allclose(tank_to_pixels(spec, np.array([[1.25, 0.3]]))[0],
                               (h @ [1.25, 0.3, 1.0])[:2] / (h @ [1.25, 0.3, 1.0])[2], atol=1e-3)
    expected = _scale_at(h, 1.25, 0.3)
    # forward differences over 0.1 mm: truncation well under 1e-4 of the scale
    assert nominal_px_per_m(spec) == pytest.approx(expected, rel=1e-4)
    # the check has power: the scale changes by more than 1 % across the tank, and x and y differ
    assert abs(_scale_at(h, 0.3, 0.3) / expected - 1) > 0.01
    X = np.array([1.25, 0.3, 1.0])
    uvw = h @ X
    jac = (h[:2, :2] * uvw[2] - np.outer(uvw[:2], h[2, :2])) / uvw[2] ** 2
    assert abs(np.hypot(*jac[:, 0]) / np.hypot(*jac[:, 1]) - 1) > 0.01
