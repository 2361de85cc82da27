"""The example sweep files in ``examples/sweeps/`` run through ``thunnus sweep`` and give physical values."""

from pathlib import Path

import numpy as np
import pandas as pd

from thunnus.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "sweeps"


def test_biased_grid_example_rate_grows_with_tail_angle_and_speed_falls_with_k(tmp_path, capsys):
    assert main(["sweep", str(EXAMPLES / "biased_grid.toml"), "--out", str(tmp_path / "grid")]) == 0
    out = capsys.readouterr().out
    assert "200 points" in out and "leaves the tank" in out  # 30 s runs leave the 2.5 m tank: said so
    rows = pd.read_csv(tmp_path / "grid" / "results.csv")
    assert len(rows) == 200 and (rows["status"] == 0).all()
    for _, at_k in rows.groupby("k"):
        at_k = at_k.sort_values("tail_angle_deg")
        rate = at_k["average_turning_rate_deg_per_s"].to_numpy()
        assert abs(rate[0]) < 1e-6  # a symmetric beat swims straight
        # from 3 deg on (where the paper's robot turned consistently) the turn is faster with the angle;
        # below it the consistent model's rate is tiny and may even take the other sign
        above = at_k["tail_angle_deg"].to_numpy() >= 3.0
        assert np.all(np.diff(rate[above]) > 0) and np.all(np.abs(rate[~above]) < rate[above][0])
    straight = rows[rows["tail_angle_deg"] == 0.0].sort_values("k")["speed_BL_per_s"].to_numpy()
    assert np.all(np.diff(straight) < 0)  # more skin-friction drag (k), slower swimming
    assert (tmp_path / "grid" / "heatmap_turning_radius_BL_vs_tail_angle_deg_k.png").is_file()


def test_monte_carlo_coast_example_draws_inside_their_bounds(tmp_path):
    assert main(["sweep", str(EXAMPLES / "monte_carlo_coast.toml"), "--out", str(tmp_path / "mc")]) == 0
    rows = pd.read_csv(tmp_path / "mc" / "results.csv")
    assert len(rows) == 200 and (rows["status"] == 0).all()
    assert rows["Cdy"].between(1.5, 2.3).all() and rows["coast_impulse_duration_s"].between(0.15, 0.4).all()
    # a positive (starboard) tail deflection turns every draw to starboard
    assert (rows["heading_change_deg"] > 0).all()
