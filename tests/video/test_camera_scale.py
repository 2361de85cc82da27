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


def test_convexity_is_judged_relative_to_the_quadrilaterals_size():
    """A corner bent by 1e-6 of the side (cross product 2e-3 px^2 on a 1000 px quad) is convex, as is
    the same shape in metres; a flat corner (delta = 0) is not."""
    from thunnus.video.camera import convex_in_order

    def quad(delta, unit=1.0):
        return unit * np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [500.0 - delta, 500.0 + delta]])

    assert convex_in_order(quad(1e-6))
    assert convex_in_order(quad(1e-6, unit=1e-3))
    assert not convex_in_order(quad(0.0))
    assert not convex_in_order(quad(-1e-3))                 # bent the other way: not convex


def test_default_corners_of_a_small_scale_by_hand():
    """A 20 m x 5 m tank in a 30 x 30 px image with a 10 px margin: 0.5 px/m, centred on (14.5, 14.5)."""
    from thunnus.video.camera import default_tank_corners_px

    corners = default_tank_corners_px(30, 30, 20.0, 5.0, margin_px=10)
    np.testing.assert_allclose(corners, [[9.5, 13.25], [19.5, 13.25], [19.5, 15.75], [9.5, 15.75]], rtol=1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"width_px": 8}, "CameraSpec.width_px: must be at least 16, got 8"),
    ({"height_px": 15}, "CameraSpec.height_px: must be at least 16, got 15"),
    ({"shadow_strength": 1.0}, "CameraSpec.shadow_strength: must be < 1, got 1"),
    ({"lighting_gradient": 0.95}, "CameraSpec.lighting_gradient: must be <= 0.9, got 0.95"),
    ({"fps": 0.0}, "CameraSpec.fps: must be > 0, got 0"),
    ({"tank_length_m": 0.0}, "CameraSpec.tank_length_m: must be > 0, got 0"),
    ({"tank_width_m": 0.0}, "CameraSpec.tank_width_m: must be > 0, got 0"),
    ({"noise_sigma": 200.0}, "CameraSpec.noise_sigma: must be <= 100, got 200"),
    ({"lighting_gradient": -0.1}, "CameraSpec.lighting_gradient: must be >= 0, got -0.1"),
    ({"shadow_strength": -0.5}, "CameraSpec.shadow_strength: must be >= 0, got -0.5"),
    ({"seed": -1}, "CameraSpec.seed: must be a non-negative integer or None, got -1"),
    ({"seed": "x"}, "CameraSpec.seed: must be a non-negative integer or None, got 'x'"),
    ({"shadow_offset_px": "ab"}, "CameraSpec.shadow_offset_px: must be two numbers, got 'ab'"),
    ({"shadow_offset_px": (100.5, 0.0)},
     "CameraSpec.shadow_offset_px: must be two finite numbers within +-100 px, got (100.5, 0.0)"),
    ({"shadow_offset_px": (200.0, 0.0)},
     "CameraSpec.shadow_offset_px: must be two finite numbers within +-100 px, got (200.0, 0.0)"),
    ({"tank_corners_px": "abcd"}, "CameraSpec.tank_corners_px: must be 4 (x, y) pixel points, got 'abcd'"),
    ({"tank_corners_px": [[0, 0], [10, 0], [0, 10], [10, 10]]},
     "CameraSpec.tank_corners_px: the four points, in the order (0,0), (L,0), (L,W), (0,W) of the tank, "
     "do not form a convex quadrilateral"),
])
def test_camera_settings_refused_with_their_message(kwargs, message):
    from thunnus.errors import ParameterError

    with pytest.raises(ParameterError) as info:
        CameraSpec(**kwargs)
    assert str(info.value) == message


def test_settings_are_stored_in_their_canonical_types():
    spec = CameraSpec(tank_length_m=2, tank_width_m=1, noise_sigma=np.float32(4), lighting_gradient=0,
                      shadow_strength=0, fish_dark=np.bool_(True), seed=np.int64(3), shadow_offset_px=[1, 2],
                      tank_corners_px=[[0, 0], [700, 0], [700, 400], [0, 400]])
    for name in ("tank_length_m", "tank_width_m", "noise_sigma", "lighting_gradient", "shadow_strength"):
        assert type(getattr(spec, name)) is float, name
    assert spec.fish_dark is True and type(spec.seed) is int and spec.seed == 3
    assert spec.shadow_offset_px == (1.0, 2.0) and type(spec.shadow_offset_px[0]) is float
    assert spec.tank_corners_px[2] == (700.0, 400.0) and type(spec.tank_corners_px[2][0]) is float


def test_image_size_given_as_a_whole_float_is_stored_as_an_int():
    spec = CameraSpec(width_px=640.0, height_px=np.int64(400))
    assert (spec.width_px, spec.height_px) == (640, 400)
    assert type(spec.width_px) is int and type(spec.height_px) is int


def _dart(delta, unit=1.0, reverse=False):
    q = unit * np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [500.0 - delta, 500.0 + delta]])
    return q[::-1] if reverse else q


@pytest.mark.parametrize("reverse", [False, True])
def test_convexity_tolerance_is_a_fixed_fraction_of_the_squared_size(reverse):
    """The tolerance on each corner's cross product is 1e-9 of the squared largest corner distance
    from the centroid (625 px here: 3.9e-4 px^2). A bend of 1.6e-7 (cross 3.2e-4) is flat, one of
    1e-6 (cross 2e-3) is not; either winding."""
    from thunnus.video.camera import convex_in_order

    assert convex_in_order(_dart(1e-6, reverse=reverse))
    assert not convex_in_order(_dart(1.6e-7, reverse=reverse))
    assert not convex_in_order(_dart(5e-8, reverse=reverse))
    assert not convex_in_order(_dart(0.0, reverse=reverse))


def test_convexity_of_darts_bowties_and_a_small_square():
    from thunnus.video.camera import convex_in_order

    assert not convex_in_order([[0, 0], [10, 0], [3, 3], [0, 10]])          # a dart: one corner inside
    assert not convex_in_order([[0, 0], [10, 10], [10, 0], [0, 10]])        # a bowtie order
    assert convex_in_order([[0, 0], [2, 0], [2, 2], [0, 2]])                # corners 1 from the centroid
    assert convex_in_order([[0, 0], [0, 2], [2, 2], [2, 0]])


def test_default_corners_limited_by_the_height_by_hand():
    """A 1 m x 1 m tank in a 100 x 40 px image, 5 px margin: min(90, 30) = 30 px/m, centred on (49.5, 19.5)."""
    from thunnus.video.camera import default_tank_corners_px

    corners = default_tank_corners_px(100, 40, 1.0, 1.0, margin_px=5)
    np.testing.assert_allclose(corners, [[34.5, 4.5], [64.5, 4.5], [64.5, 34.5], [34.5, 34.5]], rtol=1e-12)


def test_default_corners_refuse_an_image_with_no_room_inside_the_margin():
    from thunnus.errors import ParameterError
    from thunnus.video.camera import default_tank_corners_px

    with pytest.raises(ParameterError) as info:
        default_tank_corners_px(20, 20, 1.0, 1.0, margin_px=10)
    assert str(info.value) == "CameraSpec: image 20x20 px too small for a 10 px margin"


SMALL = [[1, 1], [14, 1], [14, 14], [1, 14]]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"width_px": True}, "CameraSpec.width_px: must be an integer, got True"),
    ({"width_px": "720"}, "CameraSpec.width_px: must be an integer, got '720'"),
    ({"width_px": 720.5}, "CameraSpec.width_px: must be an integer, got 720.5"),
    ({"fps": "fast"}, "CameraSpec.fps: must be a number, got 'fast'"),
    ({"fps": math.nan}, "CameraSpec.fps: must be a finite number, got nan"),
    ({"fps": 10000.5}, "CameraSpec.fps: must be <= 10000, got 10000.5"),
    ({"fish_dark": "yes"}, "CameraSpec.fish_dark: must be true or false, got 'yes'"),
    ({"shadow_offset_px": (1.0, 2.0, 3.0)},
     "CameraSpec.shadow_offset_px: must be two finite numbers within +-100 px, got (1.0, 2.0, 3.0)"),
    ({"tank_corners_px": [[0, 0], [10, 0], [10, 10]]},
     "CameraSpec.tank_corners_px: must be 4 (x, y) pixel points, got shape (3, 2)"),
    ({"tank_corners_px": [[0, 0], [10, 0], [10, math.nan], [0, 10]]},
     "CameraSpec.tank_corners_px: must be finite numbers"),
])
def test_more_camera_settings_refused_with_their_message(kwargs, message):
    from thunnus.errors import ParameterError

    with pytest.raises(ParameterError) as info:
        CameraSpec(**kwargs)
    assert str(info.value) == message


def test_camera_settings_at_their_bounds_are_accepted():
    spec = CameraSpec(width_px=16, height_px=16, tank_corners_px=SMALL, fps=10000, lighting_gradient=0.9,
                      noise_sigma=0.5, shadow_offset_px=(100.0, -100.0))
    assert (spec.width_px, spec.height_px) == (16, 16)
    assert type(spec.fps) is float and spec.fps == 10000.0
    assert spec.lighting_gradient == 0.9 and spec.noise_sigma == 0.5
    assert spec.shadow_offset_px == (100.0, -100.0)
