"""The outline's volume, areas and inertia on shapes whose integrals are known in closed form, at the
edges of their arguments, and their error messages word for word."""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest

from hydro.outline_shapes import double_frustum
from thunnus.errors import ParameterError
from thunnus.hydro import outline_measures as om
from thunnus.hydro.outline import BodyOutline


def test_wetted_area_of_a_blunt_double_frustum_is_its_slant_surfaces_and_end_faces():
    """A frustum of radii r1, r2 and length h has the lateral area pi (r1 + r2) sqrt(h^2 + (r2 - r1)^2);
    the flat faces at the nose and the tail are pi r^2 each. Circular sections, linear radii: the
    formula's perimeter (exact for a circle) and slope correction are exact, and so is the quadrature."""
    lateral = (math.pi * (0.02 + 0.05) * math.hypot(0.1, 0.03)
               + math.pi * (0.05 + 0.01) * math.hypot(0.2, 0.04))
    faces = math.pi * 0.02**2 + math.pi * 0.01**2
    assert om.wetted_area(double_frustum()) == pytest.approx(lateral + faces, rel=1e-13)


def test_a_float32_outline_gives_the_areas_of_the_same_numbers_in_double_precision():
    """An object with float32 arrays holds exact binary numbers; every integral is that of the same
    numbers in float64 (here the wetted area, whose slope correction divides differences of stations)."""
    # stations and sections of very different sizes side by side, so that float32 differences round
    x = np.array([0.0, 0.0013, 0.1037, 0.1049, 0.2261, 0.2273], dtype=np.float32)
    depth = np.array([0.0011, 0.0613, 0.0017, 0.0571, 0.0013, 0.0009], dtype=np.float32)
    width = np.array([0.0007, 0.0391, 0.0011, 0.0433, 0.0019, 0.0003], dtype=np.float32)
    single = SimpleNamespace(x_m=x, depth_m=depth, width_m=width)
    double = BodyOutline(x_m=x.astype(float), depth_m=depth.astype(float), width_m=width.astype(float))
    assert om.wetted_area(single) == pytest.approx(om.wetted_area(double), rel=1e-15)
    assert om.displaced_volume(single) == pytest.approx(om.displaced_volume(double), rel=1e-15)


def test_side_area_of_an_empty_or_reversed_range_is_zero():
    outline = double_frustum()
    assert om.side_area_between(outline, 0.2, 0.1) == 0.0
    assert om.side_area_between(outline, 0.2, 0.2) == 0.0
    assert om.side_area_between(outline, 0.4, 0.5) == 0.0   # aft of the tail tip
    assert om.side_area_aft_of(outline, 0.3) == 0.0


def test_the_centre_of_mass_may_lie_aft_of_the_last_station_but_one():
    """cg at 0.2 m, between the stations at 0.1 m and the tail tip at 0.3 m: inside the body. The side
    area aft of it is the trapezoid 0.1 m x (0.06 + 0.02) / 2 m (depth 0.06 m at 0.2 m)."""
    d1, a1, d2, a2 = om.plate_split(double_frustum(), 0.2)
    assert (d1, d2) == pytest.approx((0.2, 0.1), rel=1e-14)
    assert a2 == pytest.approx(0.1 * (0.06 + 0.02) / 2, rel=1e-13)
    with pytest.raises(ParameterError) as excinfo:
        om.plate_split(double_frustum(), 0.3)
    assert str(excinfo.value) == "strip theory: cg_from_nose_m must lie inside the body (0, 0.3) m, got 0.3"


def test_a_bad_density_is_named_exactly():
    with pytest.raises(ParameterError) as excinfo:
        om.rigid_body_yaw_inertia(double_frustum(), 0.1, -1.0)
    assert str(excinfo.value) == "strip theory: density must be a positive finite number, got -1.0"


def test_ellipse_perimeter_of_exact_fractions_or_decimals_is_that_of_the_floats():
    """Any real numbers are semi-axes, each on its own: a Fraction or a Decimal for a or for b gives the
    floats' perimeter (the circle of radius 1 m: 2 pi m; a 3:1 ellipse against the floats)."""
    assert om.ellipse_perimeter(Fraction(1), 1.0) == pytest.approx(2.0 * math.pi, rel=1e-14)
    assert om.ellipse_perimeter(1.0, Fraction(1)) == pytest.approx(2.0 * math.pi, rel=1e-14)
    assert om.ellipse_perimeter(Decimal("3"), 1.0) == om.ellipse_perimeter(3.0, 1.0)
    assert om.ellipse_perimeter(3.0, Decimal("1")) == om.ellipse_perimeter(3.0, 1.0)


def test_a_tail_cut_off_by_a_segment_one_ulp_long_keeps_a_finite_wetted_area():
    """A valid outline may end in a step: stations 0.2 m and the next float, the radius dropping from
    0.05 m to 0 across it (a flat tail face of pi 0.05^2). On a segment a few ulps long the quadrature
    nodes round onto its stations, so the face is integrated only roughly (here 5.5 % of the total too
    much); the area must still come out, near the exact one, not as an index error."""
    tip = np.nextafter(0.2, 1.0)
    radius = np.array([0.02, 0.05, 0.05, 0.0])
    outline = BodyOutline(x_m=[0.0, 0.1, 0.2, tip], depth_m=2 * radius, width_m=2 * radius)
    exact = (math.pi * 0.02**2 + math.pi * 0.07 * math.hypot(0.1, 0.03) + 2 * math.pi * 0.05 * 0.1
             + math.pi * 0.05**2)
    assert om.wetted_area(outline) == pytest.approx(exact, rel=0.06)
