"""Property-based tests of every input file and value the CLI reads.

Whatever the input, the command ends either with a valid result (status 0 and its files) or with
status 2, exactly one line on standard error, and nothing written: no output directory, no temporary
name beside it. A traceback (any other exception) fails the test with the input that caused it.
Deterministic (``derandomize``) and short, so CI always runs the same examples; ``make fuzz`` runs
many more (``THUNNUS_FUZZ_EXAMPLES``).
"""

import json
import math
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz.strategies import (
    TRACK_COLUMNS,
    TRACK_COLUMNS_WITH_UNITS,
    assignments,
    fuzz_settings,
    parameter_tables,
    run_cli,
    scenario_tables,
    toml_text,
    track_csv_texts,
)

# examples per test: few in the ordinary suite (it must stay fast), more with THUNNUS_FUZZ_EXAMPLES=300
FUZZ = fuzz_settings(12)
FUZZ_SLOW = settings(FUZZ, max_examples=max(1, FUZZ.max_examples // 3))  # commands that draw two figures each


def _check(code: int, err: str, out: Path, before: set[str]) -> None:
    assert "Traceback" not in err, err
    if code == 0:
        return
    assert code == 2, f"status {code}: {err}"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("thunnus: error: "), err
    assert not os.path.lexists(out), "partial output left behind"
    assert set(os.listdir(out.parent)) == before, "stray names left beside the output"


def _finite_or_null(value) -> bool:
    if isinstance(value, dict):
        return all(_finite_or_null(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite_or_null(v) for v in value)
    return value is None or not isinstance(value, float) or math.isfinite(value)


@FUZZ
@given(table=scenario_tables())
def test_any_scenario_file_simulates_or_fails_with_one_line(table):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        scenario = d / "scenario.toml"
        scenario.write_text(toml_text(table), encoding="utf-8")
        out = d / "run"
        code, _, err = run_cli(["simulate", scenario, "--out", out, "--no-plots"])
        _check(code, err, out, {"scenario.toml"})
        if code == 0:
            metrics = json.loads((out / "metrics.json").read_text())
            assert _finite_or_null(metrics)
            assert (out / "trajectory.csv").is_file()


@FUZZ
@given(text=st.text(max_size=200))
def test_any_text_as_a_scenario_file_fails_cleanly_or_simulates(text):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "s.toml").write_text(text, encoding="utf-8")
        code, _, err = run_cli(["simulate", d / "s.toml", "--out", d / "run", "--no-plots"])
        _check(code, err, d / "run", {"s.toml"})
        if code == 2:
            assert "s.toml" in err


@FUZZ
@given(table=parameter_tables(max_size=5))
def test_any_parameter_file_is_shown_or_refused_with_one_line(table):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "p.toml").write_text(toml_text(table), encoding="utf-8")
        code, out, err = run_cli(["parameters", "--params", d / "p.toml", "--json"])
        _check(code, err, d / "none", {"p.toml"})
        if code == 0:
            shown = json.loads(out)
            for key, value in table.items():
                expected = value["value"] if isinstance(value, dict) else value
                assert shown[key] == pytest.approx(expected, rel=1e-12)
        else:
            assert "p.toml" in err


@FUZZ
@given(table=parameter_tables(max_size=3))
def test_any_parameter_file_with_a_short_glide_simulates_or_fails_with_one_line(table):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "p.toml").write_text(toml_text(table), encoding="utf-8")
        (d / "s.toml").write_text(toml_text({"scenario": {"kind": "coasted", "duration_s": 0.6, "turn_at_s": 0.2,
                                                          "tail_angle_deg": 10.0}}), encoding="utf-8")
        code, _, err = run_cli(["simulate", d / "s.toml", "--params", d / "p.toml", "--out", d / "run",
                                "--no-plots"])
        _check(code, err, d / "run", {"p.toml", "s.toml"})


@FUZZ
@given(values=assignments())
def test_any_set_assignment_is_applied_or_refused_with_one_line(values):
    argv = ["parameters", "--json"]
    for v in values:
        argv += ["--set", v]
    code, out, err = run_cli(argv)
    assert "Traceback" not in err
    assert code in (0, 2), err
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
    else:
        assert isinstance(json.loads(out), dict)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("model") / "run"
    scenario = out.parent / "coast.toml"
    scenario.write_text(toml_text({"scenario": {"kind": "coasted", "duration_s": 3.0, "turn_at_s": 0.5,
                                                "tail_angle_deg": 23.0}}))
    code, _, err = run_cli(["simulate", scenario, "--out", out, "--no-plots"])
    assert code == 0, err
    return out


@FUZZ_SLOW
@given(text=st.one_of(track_csv_texts(TRACK_COLUMNS), track_csv_texts(TRACK_COLUMNS_WITH_UNITS)))
def test_any_track_csv_is_analyzed_or_refused_with_one_line(text):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "track.csv").write_text(text, encoding="utf-8")
        out = d / "analysis"
        code, _, err = run_cli(["analyze", d / "track.csv", "--out", out])
        _check(code, err, out, {"track.csv"})
        if code == 0:
            assert _finite_or_null(json.loads((out / "metrics.json").read_text()))


@FUZZ_SLOW
@given(text=st.one_of(track_csv_texts(TRACK_COLUMNS), track_csv_texts(TRACK_COLUMNS_WITH_UNITS)))
def test_any_track_csv_is_compared_or_refused_with_one_line(run_dir, text):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "track.csv").write_text(text, encoding="utf-8")
        out = d / "comparison"
        code, _, err = run_cli(["compare", run_dir, d / "track.csv", "--out", out])
        _check(code, err, out, {"track.csv"})
        if code == 0:
            assert _finite_or_null(json.loads((out / "comparison.json").read_text()))
