"""The compiled right-hand side (thunnus.models): packing, calling convention, both models' physics."""

import math

import numpy as np
import pytest

from thunnus import models
from thunnus.dynamics import ManeuveringModel, TailCommand, TailMode, state_derivative
from thunnus.errors import ParameterError
from thunnus.parameters import default_parameters

P = default_parameters()
RNG = np.random.default_rng(11)


@pytest.mark.parametrize("name", models.MODEL_NAMES)
def test_packed_vector_layout(name):
    p = models.pack_parameters(P, name)
    assert p.shape == (models.PACKED_SIZE,) and p.dtype == np.float64
    assert p[models.P_MODEL] == models.MODEL_NAMES.index(name)
    assert p[models.P_M] == P.m and p[models.P_M26] == P.m26 and p[models.P_K] == P.k
    M = np.array([[P.m + P.m11, 0, 0], [0, P.m + P.m22, P.m26], [0, P.m26, P.Izz + P.m66]])
    np.testing.assert_allclose(p[models.P_MINV:models.P_MINV + 9].reshape(3, 3) @ M, np.eye(3), atol=1e-12)
    nq = int(p[models.P_NQ])
    assert nq == models.QUADRATURE_NODES
    nodes = p[models.P_Q0:models.P_Q0 + nq]
    assert np.all(np.diff(nodes) < 0) and nodes[0] < P.cg_from_nose and nodes[-1] > P.cg_from_nose - P.body_length


def test_unknown_model_and_thrust_model():
    with pytest.raises(ParameterError, match="model.name"):
        models.pack_parameters(P, "exact")
    with pytest.raises(ParameterError, match="thrust_model"):
        models.pack_parameters(P, "paper", "instant")


@pytest.mark.parametrize("name", models.MODEL_NAMES)
def test_rhs_writes_in_place_and_equals_derivative(name):
    p = models.pack_parameters(P, name)
    y = np.array([0.1, -0.2, 0.3, 0.11, 0.01, 0.2])
    for mode in (models.MODE_SWIM, models.MODE_COAST_IMPULSE, models.MODE_COAST, models.MODE_GLIDE):
        out = np.full(6, np.nan)
        models.rhs(1.3, y, mode, 0.2, 1.2, p, out)
        np.testing.assert_array_equal(out, models.derivative(1.3, y, mode, 0.2, 1.2, p))
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(out[:3], [0.11 * math.cos(0.3) - 0.01 * math.sin(0.3),
                                             0.11 * math.sin(0.3) + 0.01 * math.cos(0.3), 0.2], rtol=1e-15)


def test_batch_wrapper_equals_compiled_calls():
    model = ManeuveringModel.from_parameters(P, "paper")
    states = RNG.normal(scale=0.1, size=(4, 6))
    batch = state_derivative(model, states, TailCommand(TailMode.COAST, np.array([0.1, 0.2, -0.1, 0.0])))
    for i, th in enumerate([0.1, 0.2, -0.1, 0.0]):
        np.testing.assert_array_equal(batch[i], models.derivative(0.0, states[i], models.MODE_COAST, th, 0.0,
                                                                  model.packed))


def test_paper_model_forces_by_hand():
    """The paper model's swimming forces are eq. (4), (5), M_dragY and eq. (7) resolved along theta."""
    p = models.pack_parameters(P, "paper")
    u, v, r, th = 0.1, 0.02, 0.15, math.radians(8)
    X, Y, N = models.body_forces(0.0, u, v, r, models.MODE_SWIM, th, 0.0, p)
    q = 0.5 * P.rho * P.k
    from thunnus.hydro.tail import tail_response

    tr = tail_response(P)
    T = tr.tail_added_mass / 4 * (tr.amplitude**2 * (tr.omega**2 - tr.wave_number**2 * u**2) - u**2 * tr.slope**2)
    assert X == pytest.approx(-q * P.Cdx * P.wetted_area * u * u + T * math.cos(th), rel=1e-12)
    assert Y == pytest.approx(-q * P.Cdy * P.presented_area * v * v - T * math.sin(th), rel=1e-12)
    lever = P.plate_D1**3 * P.plate_A1 + P.plate_D2**3 * P.plate_A2
    weather = 0.5 * (P.plate_A2 * P.plate_D2 - P.plate_A1 * P.plate_D1)
    assert N == pytest.approx(-q * P.Cdy * lever * r * r + q * P.Cdy * weather * v * v + T * P.l_tail * math.sin(th),
                              rel=1e-12)
