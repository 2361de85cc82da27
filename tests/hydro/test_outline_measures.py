"""Tests of thunnus.hydro.outline_measures (volume, areas, inertia, eq. (5) plates) on shapes with
known integrals, and of the plates on the default outline."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipeinc, ellipkinc

from hydro.outline_shapes import ellipsoid, plate
from thunnus.errors import ParameterError
from thunnus.hydro import outline_measures as om
from thunnus.hydro.outline import BodyOutline, default_body_outline

# -------------------------------------------------------------------------------------------------
# the section's perimeter


def test_ellipse_perimeter_limits():
    # circle: Ramanujan's formula is exact; flat ellipse: 3.9984 a instead of 4 a, so rtol 5e-4
    assert om.ellipse_perimeter(1.0, 1.0) == pytest.approx(2.0 * math.pi, rel=1e-14)
    assert om.ellipse_perimeter(1.0, 0.0) == pytest.approx(4.0, rel=5e-4)
    assert om.ellipse_perimeter(0.0, 0.0) == 0.0
    # a 3:1 ellipse: exact 4 a E(e^2) = 13.3649 (tabulated); Ramanujan II is good to 1e-6 here
    exact = 4.0 * 3.0 * ellipeinc(math.pi / 2.0, 1.0 - 1.0 / 9.0)
    assert om.ellipse_perimeter(3.0, 1.0) == pytest.approx(exact, rel=1e-5)


# -------------------------------------------------------------------------------------------------
# volume, areas, inertia and the eq. (5) plates


def test_ellipsoid_volume():
    """V = 4/3 pi a b c; linear outline, h^2 convergence: rtol 1e-3 with 2001 stations."""
    a, b, c = 0.1, 0.03, 0.02
    assert om.displaced_volume(ellipsoid(a, b, c)) == pytest.approx(4.0 / 3.0 * math.pi * a * b * c, rel=1e-3)


def test_plate_areas_and_volume_are_exact():
    # constant sections: all integrands constant, exact up to rounding (rtol 1e-12)
    outline = plate(0.3, 0.05, 0.01)
    assert om.presented_area(outline) == pytest.approx(0.015, rel=1e-12)
    assert om.planform_area(outline) == pytest.approx(0.003, rel=1e-12)
    assert om.displaced_volume(outline) == pytest.approx(math.pi / 4 * 0.05 * 0.01 * 0.3, rel=1e-12)


def test_sphere_wetted_area():
    """4 pi R^2: the mean-radius slope correction is exact for a body of revolution; what remains is
    the polygonal (frustum) approximation of the linear outline. rtol 1e-2 as specified (the actual
    error with 401 stations is ~2e-5)."""
    radius = 0.1
    x = np.linspace(0.0, 2.0 * radius, 401)
    d = 2.0 * np.sqrt(np.clip(radius**2 - (x - radius) ** 2, 0.0, None))
    assert om.wetted_area(BodyOutline(x_m=x, depth_m=d, width_m=d)) == pytest.approx(
        4.0 * math.pi * radius**2, rel=1e-2
    )


def test_thin_plate_wetted_area_is_both_faces():
    """A plate of span s, length L and negligible thickness: 2 L s. Ramanujan's perimeter of the
    flat ellipse is 4e-4 low, the edges add thickness/span: rtol 1e-3."""
    outline = plate(0.2, 0.05, 1e-6)
    assert om.wetted_area(outline) == pytest.approx(2.0 * 0.2 * 0.05, rel=1e-3)


def _ellipsoid_surface(a, b, c):
    """Legendre's closed form for the surface of a triaxial ellipsoid, a >= b >= c."""
    phi = math.acos(c / a)
    m = a**2 * (b**2 - c**2) / (b**2 * (a**2 - c**2))
    s = math.sin(phi)
    return 2 * math.pi * c**2 + 2 * math.pi * a * b / s * (
        ellipeinc(phi, m) * s**2 + ellipkinc(phi, m) * (1 - s**2)
    )


def test_triaxial_ellipsoid_wetted_area():
    """Against Legendre's formula. The mean-radius slope correction is the only approximation that
    matters for a non-round body (it is ~0.2 % for these axes): rtol 1e-2."""
    a, b, c = 0.1, 0.03, 0.02
    assert om.wetted_area(ellipsoid(a, b, c)) == pytest.approx(_ellipsoid_surface(a, b, c), rel=1e-2)


def test_sphere_rigid_yaw_inertia():
    """2/5 M R^2 (exact for an ellipsoid once each strip's own moment is included); linear outline,
    h^2 convergence: rtol 1e-3 with 2001 stations."""
    radius = 0.05
    outline = ellipsoid(radius, radius, radius)
    mass = 1000.0 * 4.0 / 3.0 * math.pi * radius**3
    izz = om.rigid_body_yaw_inertia(outline, radius, 1000.0)
    assert izz == pytest.approx(0.4 * mass * radius**2, rel=1e-3)


def test_plate_split_and_side_area_aft():
    # constant depth: the areas are depth * length of each part, exact (rtol 1e-12)
    outline = plate(0.3, 0.05)
    d1, a1, d2, a2 = om.plate_split(outline, 0.1)
    assert (d1, d2) == pytest.approx((0.1, 0.2), rel=1e-12)
    assert a1 == pytest.approx(0.005, rel=1e-12)
    assert a2 == pytest.approx(0.010, rel=1e-12)
    assert om.side_area_aft_of(outline, 0.25) == pytest.approx(0.0025, rel=1e-12)
    assert om.side_area_aft_of(outline, 0.3) == 0.0
    assert om.side_area_aft_of(outline, 0.0) == pytest.approx(om.presented_area(outline), rel=1e-12)
    with pytest.raises(ParameterError, match="x_from_nose_m"):
        om.side_area_aft_of(outline, -0.01)


def test_plate_split_adds_up_on_the_default_outline():
    o = default_body_outline()
    d1, a1, d2, a2 = om.plate_split(o, 0.33 * o.length_m)
    assert d1 + d2 == pytest.approx(o.length_m, rel=1e-12)
    assert a1 + a2 == pytest.approx(om.presented_area(o), rel=1e-12)
