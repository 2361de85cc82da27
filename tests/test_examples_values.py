"""The example scripts print the right numbers, not only something.

References: the paper's Table I for the added masses, the README's documented table for the coasted
turn of the default model (so a change of physics that moves the example must move the README too),
and the paper's observation that the biased turning rate grows with the tail angle.
"""

import re
from pathlib import Path

import pytest

from paper import paper_results

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
README = Path(__file__).resolve().parents[1] / "README.md"


def _run(script, capsys):
    import runpy

    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    return capsys.readouterr().out


def _numbers(text):
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", text)]


def test_added_mass_example_reproduces_table_i(capsys):
    out = _run("added_mass_from_outline.py", capsys)
    found = re.search(r"m22 ([\d.]+) kg \(Table I ([\d.]+)\), m66 ([\d.e-]+) kg m\^2 \(Table I ([\d.e-]+)\)", out)
    m22, table_m22, m66, table_m66 = (float(v) for v in found.groups())
    vehicle = paper_results()["vehicle"]
    assert table_m22 == vehicle["m22_kg"] and table_m66 == pytest.approx(vehicle["m66_kg_m2"])
    assert m22 == pytest.approx(vehicle["m22_kg"], rel=0.03)
    assert m66 == pytest.approx(vehicle["m66_kg_m2"], rel=0.03)


def test_coasted_example_prints_the_readmes_figures(capsys):
    out = _run("simulate_coasted_turn.py", capsys)
    rate, radius = _numbers(out)[:2]
    row_rate = next(ln for ln in README.read_text().splitlines() if ln.startswith("| coasted turn, average turning"))
    row_radius = next(ln for ln in README.read_text().splitlines() if ln.startswith("| coasted turn, turning radius"))
    consistent_rate = _numbers(row_rate.split("|")[3])[0]         # "14.8 (15.5)": exact, then the polyfit
    consistent_radius = _numbers(row_radius.split("|")[3])[0]
    # the example prints the exact metrics of the default (consistent) model, the README rounds them
    assert rate == pytest.approx(consistent_rate, abs=0.06)
    assert radius == pytest.approx(consistent_radius, abs=0.006)
    assert rate > 0                                                       # tail to starboard turns to starboard


def test_biased_sweep_example_rate_grows_with_tail_angle(capsys):
    out = _run("biased_sweep.py", capsys)
    rows = [_numbers(line) for line in out.strip().splitlines()]
    angles, rates, radii = zip(*[(r[0], r[1], r[2]) for r in rows])
    assert list(angles) == [3.0, 6.0, 9.0, 12.5]
    assert all(b > a > 0 for a, b in zip(rates, rates[1:]))
    assert all(b < a for a, b in zip(radii, radii[1:]))
