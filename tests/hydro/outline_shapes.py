"""Outlines whose integrals are known in closed form, shared by the tests of
``thunnus.hydro.outline_measures`` and ``thunnus.hydro.strip_theory``.

Import with ``from hydro.outline_shapes import ...`` (``tests/`` is on ``sys.path``, see
``tests/conftest.py``).
"""

from __future__ import annotations

import numpy as np

from thunnus.hydro.outline import BodyOutline


def plate(length=0.3, depth=0.05, width=0.01, n=7):
    """A box-like body of constant section: depth and width constant along the length."""
    x = np.linspace(0.0, length, n)
    return BodyOutline(x_m=x, depth_m=np.full(n, depth), width_m=np.full(n, width))


def ellipsoid(a=0.1, half_depth=0.03, half_width=0.02, n=2001):
    """Triaxial ellipsoid, semi-axes a (along x), half_depth, half_width; cosine-spaced stations so
    that the round ends are resolved."""
    x = a * (1.0 - np.cos(np.linspace(0.0, np.pi, n)))
    x[0], x[-1] = 0.0, 2.0 * a
    u = np.sqrt(np.clip(1.0 - ((x - a) / a) ** 2, 0.0, None))
    return BodyOutline(x_m=x, depth_m=2.0 * half_depth * u, width_m=2.0 * half_width * u)


def double_frustum():
    """A blunt body of revolution: radius 0.02 m at the nose, 0.05 m at 0.1 m, 0.01 m at the tail
    tip (0.3 m); two cone frustums of different slopes, with flat end faces."""
    radius = np.array([0.02, 0.05, 0.01])
    return BodyOutline(x_m=[0.0, 0.1, 0.3], depth_m=2 * radius, width_m=2 * radius)
