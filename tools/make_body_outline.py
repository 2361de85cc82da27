"""Generate ``src/thunnus/data/body_outline.csv``, the default outline of the paper's robot tuna.

The outline is a parametric tuna-like shape (see ``docs/hydro-geometry.md``):

* body length L = 0.267 m (paper, Table I and text);
* side view (depth): an elliptic-power nose rising to the maximum depth 0.265 L at 0.36 L, a
  smooth afterbody falling to the caudal peduncle, depth 0.035 L at 0.85 L, and a caudal fin from
  0.85 L to L whose span grows to 0.28 L at the tail tip;
* top view (width): the same kind of nose rising to the maximum width 0.21 L, an afterbody falling
  to the peduncle width 0.02 L at 0.85 L, and a silicone fin about 4.5 mm thick.

The fixed proportions come from the project's design notes (``model-notes.md``). The remaining shape exponents
(the constants in ``SHAPE`` below) were tuned with ``--tune`` so that strip theory, with the centre
of mass at 0.33 L and rho = 1000 kg/m^3, reproduces the paper's Table I (m22, m26, m66, Izz) and
rho*V is close to the robot's mass 0.36 kg.

Usage (from the repository root)::

    .venv/bin/python tools/make_body_outline.py            # write the CSV and print the check
    .venv/bin/python tools/make_body_outline.py --check    # only print the derived values
    .venv/bin/python tools/make_body_outline.py --tune     # re-fit the exponents (does not write)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from thunnus.hydro.outline import BodyOutline
from thunnus.hydro.outline_measures import side_area_aft_of
from thunnus.hydro.strip_theory import derive_hydrodynamics

REPO = Path(__file__).resolve().parents[1]
CSV_PATH = REPO / "src" / "thunnus" / "data" / "body_outline.csv"

LENGTH_M = 0.267
CG_FRACTION = 0.33
RHO = 1000.0

# Fixed proportions (fractions of L) from the model notes.
DEPTH_MAX, DEPTH_MAX_AT = 0.265, 0.36
WIDTH_MAX = 0.21
PEDUNCLE_AT, PEDUNCLE_DEPTH, PEDUNCLE_WIDTH = 0.85, 0.035, 0.02
FIN_SPAN = 0.28
FIN_THICKNESS_M = 0.0045

# Tuned shape constants (``--tune``). Curves, with t running 0 -> 1 over each part:
#   nose      f = (1 - (1 - t)^nose_p)^(1 / nose_q)           (nose_p = nose_q = 2 is an ellipse)
#   afterbody f = (1 - t^aft_p)^aft_q                          (1 at the maximum, 0 at the peduncle)
#   fin span  g = t^fin_p                                      (0 at the peduncle, 1 at the tail tip)
# Fixed by choice: elliptic noses (p = q = 2), straight fin leading edges (fin_p = 1), a smooth width
# maximum (width_aft_p = 2) at 0.33 L. Fitted (``--tune``, then rounded): aft_p, aft_q, width_aft_q.
SHAPE = {
    "nose_p": 2.0,
    "nose_q": 2.0,
    "aft_p": 2.45,
    "aft_q": 3.3,
    "fin_p": 1.0,
    "width_max_at": 0.33,
    "width_nose_p": 2.0,
    "width_nose_q": 2.0,
    "width_aft_p": 2.0,
    "width_aft_q": 3.85,
}
TUNED = ("aft_p", "aft_q", "width_aft_q")

TABLE_I = {"m22_kg": 0.4612, "m26_kg_m": -0.0021, "m66_kg_m2": 8.41e-4, "rigid_Izz_kg_m2": 7.53e-4}
MASS_KG = 0.36


def stations() -> np.ndarray:
    """Fractions of L of the CSV rows: clustered at the nose, finer on the peduncle and fin."""
    nose = 0.06 * np.linspace(0.0, 1.0, 21) ** 2  # sqrt-like nose: cluster the first stations
    body = np.linspace(0.06, PEDUNCLE_AT, 101)
    fin = np.linspace(PEDUNCLE_AT, 1.0, 41)
    s = np.unique(np.concatenate([nose, body, fin, [DEPTH_MAX_AT]]))
    return s


def _nose(t: np.ndarray, p: float, q: float) -> np.ndarray:
    return np.clip(1.0 - (1.0 - t) ** p, 0.0, 1.0) ** (1.0 / q)


def _after(t: np.ndarray, p: float, q: float) -> np.ndarray:
    return np.clip(1.0 - t**p, 0.0, 1.0) ** q


def profile(s: np.ndarray, shape: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Depth and width (fractions of L) at the fractions of L ``s``."""
    depth = np.empty_like(s)
    width = np.empty_like(s)
    fin_t = np.clip((s - PEDUNCLE_AT) / (1.0 - PEDUNCLE_AT), 0.0, 1.0)
    fin_w = FIN_THICKNESS_M / LENGTH_M

    front = s <= DEPTH_MAX_AT
    aft = (s > DEPTH_MAX_AT) & (s <= PEDUNCLE_AT)
    fin = s > PEDUNCLE_AT
    depth[front] = DEPTH_MAX * _nose(s[front] / DEPTH_MAX_AT, shape["nose_p"], shape["nose_q"])
    t = (s[aft] - DEPTH_MAX_AT) / (PEDUNCLE_AT - DEPTH_MAX_AT)
    depth[aft] = PEDUNCLE_DEPTH + (DEPTH_MAX - PEDUNCLE_DEPTH) * _after(t, shape["aft_p"], shape["aft_q"])
    depth[fin] = PEDUNCLE_DEPTH + (FIN_SPAN - PEDUNCLE_DEPTH) * fin_t[fin] ** shape["fin_p"]

    wm = shape["width_max_at"]
    front = s <= wm
    aft = (s > wm) & (s <= PEDUNCLE_AT)
    width[front] = WIDTH_MAX * _nose(s[front] / wm, shape["width_nose_p"], shape["width_nose_q"])
    t = (s[aft] - wm) / (PEDUNCLE_AT - wm)
    width[aft] = PEDUNCLE_WIDTH + (WIDTH_MAX - PEDUNCLE_WIDTH) * _after(
        t, shape["width_aft_p"], shape["width_aft_q"]
    )
    # the fin: from the peduncle width to the fin thickness over the first fifth of the fin
    blend = np.clip(fin_t[fin] / 0.2, 0.0, 1.0)
    width[fin] = PEDUNCLE_WIDTH + (fin_w - PEDUNCLE_WIDTH) * blend
    return depth, width


def build(shape: dict[str, float], *, rounded: bool = True) -> BodyOutline:
    """The outline in metres, rounded as it is written to the CSV (1 micrometre) unless ``rounded=False``."""
    s = stations()
    depth, width = profile(s, shape)
    columns = [s * LENGTH_M, depth * LENGTH_M, width * LENGTH_M]
    if rounded:
        columns = [np.round(c, 6) for c in columns]
    return BodyOutline(*columns)


def derived(outline: BodyOutline) -> dict[str, float]:
    """Strip theory with the caudal fin left out of the added mass (as Table I), plus extras."""
    cg = CG_FRACTION * LENGTH_M
    coeffs = derive_hydrodynamics(outline, cg, rho=RHO, strip_end_m=PEDUNCLE_AT * LENGTH_M).to_dict()
    full = derive_hydrodynamics(outline, cg, rho=RHO)
    coeffs["side_area_aft_of_0.45L_m2"] = side_area_aft_of(outline, 0.45 * LENGTH_M)
    coeffs["with_fin_m22_kg"] = full.m22_kg
    coeffs["with_fin_m26_kg_m"] = full.m26_kg_m
    coeffs["with_fin_m66_kg_m2"] = full.m66_kg_m2
    return coeffs


def report(outline: BodyOutline) -> str:
    values = derived(outline)
    lines = [f"rows: {outline.x_m.size}   (added mass: strips from the nose to the peduncle, 0.85 L)"]
    for key, value in values.items():
        ref = TABLE_I.get(key.removeprefix("with_fin_"), MASS_KG if key == "displaced_mass_kg" else None)
        diff = f"  (Table I {ref:.4g}, {100.0 * (value - ref) / abs(ref):+.1f} %)" if ref is not None else ""
        lines.append(f"{key:>28s} = {value:.5g}{diff}")
    return "\n".join(lines)


def csv_text(outline: BodyOutline) -> str:
    header = [
        "# Default body outline of the compliant-body robotic tuna (thunnus).",
        f"# Generated by tools/make_body_outline.py; body length {LENGTH_M} m.",
        "# Units: metres. x_m = distance from the nose (0 at the nose tip, the last row is the tail tip);",
        "# depth_m = dorsal-ventral height of the section (caudal fin span on the fin);",
        "# width_m = port-starboard breadth seen from above. Sections are ellipses; linear between rows.",
        "# Shape: max depth 0.265 L at 0.36 L, max width 0.21 L, peduncle 0.035 L deep and 0.02 L wide at",
        "# 0.85 L, caudal fin 0.85 L to L with span up to 0.28 L and about 4.5 mm thick. Tuned so that",
        "# strip theory (CG 0.33 L, rho 1000 kg/m^3, added-mass strips from the nose to the peduncle)",
        "# matches the paper's Table I; see docs/hydro-geometry.md.",
        "x_m,depth_m,width_m",
    ]
    rows = [f"{x:.6f},{d:.6f},{w:.6f}" for x, d, w in zip(outline.x_m, outline.depth_m, outline.width_m)]
    return "\n".join(header + rows) + "\n"


def tune() -> dict[str, float]:
    """Least-squares fit of the free exponents to Table I (relative errors, rho*V to the mass)."""
    from scipy.optimize import least_squares

    targets = dict(TABLE_I, displaced_mass_kg=MASS_KG)

    def residuals(p: np.ndarray) -> np.ndarray:
        shape = dict(SHAPE, **dict(zip(TUNED, p)))
        values = derived(build(shape, rounded=False))  # no rounding: finite differences need it
        return np.array([(values[k] - v) / abs(v) for k, v in targets.items()])

    start = np.array([2.0, 2.0, 2.0])
    fit = least_squares(residuals, start, bounds=(0.8, 8.0), diff_step=1e-4)
    return dict(SHAPE, **{k: float(v) for k, v in zip(TUNED, fit.x)})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="print the derived values, write nothing")
    parser.add_argument("--tune", action="store_true", help="re-fit the exponents, print them, write nothing")
    args = parser.parse_args(argv)
    if args.tune:
        shape = tune()
        print("SHAPE =", {k: round(v, 3) for k, v in shape.items()})
        print(report(build(shape)))
        return 0
    outline = build(SHAPE)
    if not args.check:
        CSV_PATH.write_text(csv_text(outline), encoding="utf-8")
        print(f"wrote {CSV_PATH.relative_to(REPO)}")
    print(report(outline))
    return 0


if __name__ == "__main__":
    sys.exit(main())
