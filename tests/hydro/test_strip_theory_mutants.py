"""Strip theory on shapes whose integrals are known in closed form, at the edges of its arguments,
and its error messages word for word."""

from __future__ import annotations

import math

import pytest

from hydro.outline_shapes import double_frustum
from thunnus.errors import ParameterError
from thunnus.hydro import strip_theory as st

RHO = 1000.0


def test_strips_may_end_at_the_tail_tip_and_not_beyond():
    outline = double_frustum()
    assert st.sway_yaw_added_mass(outline, 0.1, RHO, strip_end_m=0.3) == st.sway_yaw_added_mass(outline, 0.1, RHO)
    with pytest.raises(ParameterError) as excinfo:
        st.sway_yaw_added_mass(outline, 0.1, RHO, strip_end_m=0.31)
    assert str(excinfo.value) == "strip theory: strip_end_m must lie in (0, 0.3] m, got 0.31"


def test_derived_length_is_the_tail_tips_station():
    coefficients = st.derive_hydrodynamics(double_frustum(), 0.1)
    assert coefficients.length_m == 0.3
    # the equivalent spheroid is 0.3 m long: its volume is the frustums' pi h (r1^2 + r1 r2 + r2^2) / 3
    volume = math.pi / 3 * (0.1 * (0.02**2 + 0.02 * 0.05 + 0.05**2) + 0.2 * (0.05**2 + 0.05 * 0.01 + 0.01**2))
    assert coefficients.volume_m3 == pytest.approx(volume, rel=1e-13)
    assert coefficients.m11_kg == pytest.approx(st.spheroid_surge_added_mass(volume, 0.3, RHO), rel=1e-12)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda o: st.sway_yaw_added_mass(o, 0.1, 0.0),
         "strip theory: rho must be a positive finite number, got 0.0"),
        (lambda o: st.derive_hydrodynamics(o, 0.1, rho=math.inf),
         "strip theory: rho must be a positive finite number, got inf"),
        (lambda o: st.derive_hydrodynamics(o, 0.1, body_density=0.0),
         "strip theory: body_density must be a positive finite number, got 0.0"),
        (lambda o: st.spheroid_surge_added_mass(0.0, 0.3, RHO),
         "strip theory: volume_m3 must be a positive finite number, got 0.0"),
    ],
)
def test_a_bad_argument_is_named_exactly(call, message):
    with pytest.raises(ParameterError) as excinfo:
        call(double_frustum())
    assert str(excinfo.value) == message
