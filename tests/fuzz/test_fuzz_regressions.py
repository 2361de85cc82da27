"""Inputs the fuzz tests found that once ended in a traceback, kept as ordinary tests."""

import json
from pathlib import Path

from fuzz.strategies import run_cli


def _one_line_error(code, err):
    assert code == 2 and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("thunnus: error: "), err
    return lines[0]


def test_an_impossible_number_of_output_samples_is_refused(tmp_path):
    """output_rate_hz = 1e9 over 1000 s asked NumPy for 7 TiB (MemoryError traceback)."""
    path = tmp_path / "s.toml"
    path.write_text('[scenario]\nkind = "glide"\nduration_s = 1e3\noutput_rate_hz = 1e9\n')
    line = _one_line_error(*run_cli(["simulate", path, "--out", tmp_path / "o", "--no-plots"])[::2])
    assert "s.toml" in line and "scenario.output_rate_hz" in line and "samples" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_an_astronomical_duration_is_refused(tmp_path):
    """duration_s = 2**63 (or 1e300) s at 100 Hz: 'Maximum allowed size exceeded' (ValueError traceback)."""
    for value in ("9223372036854775808", "1e300"):
        path = tmp_path / "s.toml"
        path.write_text(f'[scenario]\nkind = "steady"\nduration_s = {value}\ntail_angle_deg = -19.3\n')
        line = _one_line_error(*run_cli(["simulate", path, "--out", tmp_path / "o", "--no-plots"])[::2])
        assert "duration_s" in line


def test_a_track_whose_time_is_not_finite_is_analyzed_with_that_sample_as_a_gap(tmp_path):
    """A first time of inf (or an empty field) made the trajectory figure's marker grid infinite
    (ValueError traceback in plotting); the sample is a gap for the metrics, and now for the figure."""
    rows = [(0.1 * i, 0.3 + 0.01 * i, 0.3 + 0.0005 * i * i, 0.01 * i) for i in range(1, 30)]
    for first in ("inf", ""):
        track = tmp_path / "track.csv"
        track.write_text("t,mid_x,mid_y,heading\n" + f"{first},0.3,0.3,0.0\n"
                         + "".join(f"{t!r},{x!r},{y!r},{h!r}\n" for t, x, y, h in rows))
        out = tmp_path / f"analysis{first}"
        code, _, err = run_cli(["analyze", track, "--out", out])
        assert code == 0, err
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["n_samples"] == 29
        assert metrics["duration_s"] == __import__("pytest").approx(2.8, abs=1e-9)
        assert Path(out / "trajectory.png").stat().st_size > 0


def test_a_heading_scenario_that_holds_the_initial_heading_simulates(tmp_path):
    """heading_deg equal to the initial heading was refused ("the reference equals the initial
    heading") although holding a course is a valid request; it simulates, with no step figures."""
    path = tmp_path / "hold.toml"
    path.write_text('[scenario]\nkind = "heading"\nduration_s = 2.0\nheading_deg = 0.0\n')
    code, _, err = run_cli(["simulate", path, "--out", tmp_path / "o", "--no-plots"])
    assert code == 0, err
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert metrics["heading_step"] is None
    assert abs(metrics["heading_change_deg"]) < 1e-6


def test_comparing_an_empty_track_is_refused_with_one_line(tmp_path):
    """A track CSV with its header and no rows made compare's time window a NaN-min of nothing
    (ValueError traceback)."""
    scenario = tmp_path / "coast.toml"
    scenario.write_text('[scenario]\nkind = "coasted"\nduration_s = 2.0\nturn_at_s = 0.5\ntail_angle_deg = 23.0\n')
    assert run_cli(["simulate", scenario, "--out", tmp_path / "run", "--no-plots"])[0] == 0
    (tmp_path / "track.csv").write_text("t,mid_x,mid_y,heading\n")
    code, _, err = run_cli(["compare", tmp_path / "run", tmp_path / "track.csv", "--out", tmp_path / "cmp"])
    line = _one_line_error(code, err)
    assert "track.csv" in line and not (tmp_path / "cmp").exists()


def test_a_found_flag_that_is_not_0_or_1_is_refused_with_one_line(tmp_path):
    """found = inf ended in 'OverflowError: cannot convert float infinity to integer' while analyze
    counted the found frames (found by THUNNUS_FUZZ_RANDOM=1); 0.5, 7 and an empty field are no flags either."""
    for value, shown in (("inf", "inf"), ("0.5", "0.5"), ("7", "7"), ("", "nan")):
        track = tmp_path / "track.csv"
        track.write_text(f"t,mid_x,mid_y,heading,found\n0.0,0.3,0.3,0.0,1\n0.1,0.3,0.3,0.0,{value}\n")
        line = _one_line_error(*run_cli(["analyze", track, "--out", tmp_path / "o"])[::2])
        assert line == f"thunnus: error: {track}: column 'found': {shown} at sample 1 (expected 0 or 1)"
        assert not (tmp_path / "o").exists()
