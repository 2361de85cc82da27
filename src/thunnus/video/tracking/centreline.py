"""The centreline of a weighted silhouette: width profile, centre across, polynomial, ends, arc length."""

from __future__ import annotations

import math

import cv2
import numpy as np

__all__ = ["POLYLINE_POINTS", "centreline"]

POLYLINE_POINTS = 21  # centreline points stored per frame, uniform in (pixel) arc length from end A
_END_WIDTH_PX = 0.5  # the silhouette ends where its width along the centreline drops below this [px]

_INDEX = np.arange(8192, dtype=np.float64)  # column/row indices for weighted sums
_INDEX32 = _INDEX.astype(np.float32)
_HANKEL = {d: np.add.outer(np.arange(d + 1), np.arange(d + 1)) for d in (1, 3, 5)}  # moment indices
_DENSE = np.linspace(0.0, 1.0, 61)  # fractions of the axis span for the arc length
_FRACTIONS = np.linspace(0.0, 1.0, POLYLINE_POINTS)  # arc fractions of the stored centreline points


def _outer_ends(width: np.ndarray) -> tuple[float, float] | None:
    """Sub-pixel indices of the outermost samples of ``width`` at or above _END_WIDTH_PX (last, first).

    Scanning from the outside in, so that a thin stretch inside the body (a narrow peduncle) does not
    cut the body short; between the crossing sample and its outer neighbour the width is interpolated
    linearly.
    """
    above = np.flatnonzero(width >= _END_WIDTH_PX)
    if above.size == 0:
        return None
    first, last = int(above[0]), int(above[-1])
    n = width.shape[0]
    if last + 1 < n:
        w0, w1 = float(width[last]), float(width[last + 1])
        end_a = last + ((w0 - _END_WIDTH_PX) / (w0 - w1) if w0 != w1 else 0.0)
    else:
        end_a = float(last)
    if first > 0:
        w0, w1 = float(width[first]), float(width[first - 1])
        end_b = first - ((w0 - _END_WIDTH_PX) / (w0 - w1) if w0 != w1 else 0.0)
    else:
        end_b = float(first)
    return end_a, end_b


def centreline(
    weights: np.ndarray, rectify: np.ndarray | None = None
) -> tuple[np.ndarray, float, float] | None:
    """Centreline of a weighted silhouette: points uniform in arc length from end A to end B.

    The weights are rotated (bilinear) so that their principal axis runs along the columns; each
    column's weight sum is the silhouette's width there [px] and its weighted mean row the centre
    across. A polynomial (degree 5 for bodies of 30 px or more, 3 from 12 px, else a line; least
    squares weighted by the width) through the column centres is the centreline; the ends are the
    outermost columns where the width reaches :data:`_END_WIDTH_PX` (interpolated between columns).
    End A is the end towards the principal axis' + direction.

    Parameters
    ----------
    weights : ndarray, float32, shape (H, W)
        Sub-pixel weights of the silhouette.
    rectify : ndarray, shape (2, 2), or None
        Local linear map from pixels to an isotropic (metric-shaped) frame with unit determinant, for
        a perspective camera: the measurement is made in that frame, where the body's cross-sections
        are square to its axis, and the points are mapped back to pixels.

    Returns
    -------
    (points, arc_length, evidence) or None
        Points (POLYLINE_POINTS, 2) in the weights' pixel coordinates; arc length [px, rectified];
        width-centroid offset towards end A in body lengths (> 0: the wide end, the head, is A).
    """
    mom = cv2.moments(weights, binaryImage=False)
    m00 = mom["m00"]
    if m00 <= 0:
        return None
    cx, cy = mom["m10"] / m00, mom["m01"] / m00
    if rectify is None:
        theta = 0.5 * math.atan2(2.0 * mom["mu11"], mom["mu20"] - mom["mu02"])
        c, s_ = math.cos(theta), math.sin(theta)
        lin = np.array([[c, s_], [-s_, c]])
    else:
        cov = rectify @ np.array([[mom["mu20"], mom["mu11"]], [mom["mu11"], mom["mu02"]]]) @ rectify.T
        theta = 0.5 * math.atan2(2.0 * cov[0, 1], cov[0, 0] - cov[1, 1])
        c, s_ = math.cos(theta), math.sin(theta)
        lin = np.array([[c, s_], [-s_, c]]) @ rectify
    h, w = weights.shape
    corners = np.array([[-cx, -cy], [w - 1 - cx, -cy], [-cx, h - 1 - cy], [w - 1 - cx, h - 1 - cy]]) @ lin.T
    reach = float(np.sqrt((corners * corners).sum(axis=1).max()))  # farthest corner from the centroid
    size = 2 * int(math.ceil(reach)) + 7
    if size > _INDEX.size:
        return None
    half = 0.5 * (size - 1)
    # (u, v) = lin (x - cx, y - cy) + half: u along the axis, v across it
    fwd = np.empty((2, 3))
    fwd[:, :2] = lin
    fwd[:, 2] = half - lin @ np.array([cx, cy])
    rot = cv2.warpAffine(
        weights, fwd, (size, size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0
    )
    width = rot.sum(axis=0)
    ends = _outer_ends(width)
    if ends is None:
        return None
    u_a, u_b = ends
    span = u_a - u_b
    if span < 2.0:
        return None
    lo, hi = int(math.floor(u_b)), int(math.ceil(u_a)) + 1
    wcol = width[lo:hi].astype(np.float64)
    vcent = (_INDEX32[:size] @ rot[:, lo:hi]) / np.maximum(wcol, 1e-9)
    inv = 1.0 / half
    degree = 5 if span >= 30 else (3 if span >= 12 else 1)
    # weighted least squares for v(u) = sum_k coef_k u^k through the normal equations, whose matrix is
    # the Hankel matrix of the weighted moments sum(w u^(i+j))
    powers = np.vander((_INDEX[lo:hi] - half) * inv, 2 * degree + 1, increasing=True)
    moments = wcol @ powers
    rhs = (wcol * vcent) @ powers[:, : degree + 1]
    try:
        coef = np.linalg.solve(moments[_HANKEL[degree]], rhs)
    except np.linalg.LinAlgError:
        return None
    dense = np.empty((2, _DENSE.size))
    dense[0] = u_a - span * _DENSE
    dense[1] = np.polyval(coef[::-1], (dense[0] - half) * inv)
    step = np.diff(dense, axis=1)
    cum = np.zeros(_DENSE.size)
    np.cumsum(np.sqrt((step * step).sum(axis=0)), out=cum[1:])
    arc = float(cum[-1])
    target = arc * _FRACTIONS
    pu = np.interp(target, cum, dense[0]) - half
    pv = np.interp(target, cum, dense[1]) - half
    # back to the weights' pixel coordinates: (x, y) = (cx, cy) + lin^-1 (u, v)
    back = np.linalg.inv(lin) if rectify is not None else lin.T
    pts = np.stack([cx + back[0, 0] * pu + back[0, 1] * pv, cy + back[1, 0] * pu + back[1, 1] * pv], axis=1)
    centroid_u = float(_INDEX32[:size] @ width) / float(width.sum())
    evidence = (centroid_u - 0.5 * (u_a + u_b)) / span
    return pts, arc, evidence


