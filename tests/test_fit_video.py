"""From video to parameters: a coasted turn simulated with the shipped parameters is rendered as the
overhead camera sees it (``thunnus render``), tracked (``thunnus track``, calibrated by the tank's
corners) and fitted (``thunnus fit``) from start values far from the truth. The fit must find the
values the video was made with: the whole measurement chain (rendering, the tracker's mid-body and
heading, the mid-body model point, the time alignment) is consistent.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from thunnus.cli import main
from thunnus.parameters import default_parameters

COAST = """[scenario]
kind = "coasted"
name = "coast"
duration_s = 5.0
tail_angle_deg = 23.0
turn_at_s = 2.0
"""

FIT = """[fit]
free = ["yaw_drag_factor_coast", "k"]

[fit.start]
yaw_drag_factor_coast = 0.5
k = 3.2

[[experiment]]
scenario = "coast.toml"
track = "track/track.csv"
"""


def _corners(truth: Path) -> str:
    for line in truth.read_text().splitlines():
        if "tank_corners_px" in line:
            return line.split("tank_corners_px", 1)[1].strip().replace(";", ",")
    raise AssertionError("the truth file states no tank corners")


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    d = tmp_path_factory.mktemp("fit_video")
    (d / "coast.toml").write_text(COAST)
    (d / "fit.toml").write_text(FIT)
    assert main(["render", str(d / "coast.toml"), "--out", str(d / "coast.mp4"), "--truth", str(d / "truth.csv")]) == 0
    assert main(["track", str(d / "coast.mp4"), "--out", str(d / "track"), "--overlay", "none",
                 "--tank-corners", _corners(d / "truth.csv")]) == 0
    assert main(["fit", str(d / "fit.toml"), "--out", str(d / "out"), "--no-plots"]) == 0
    return json.loads((d / "out" / "fit.json").read_text())


def test_fit_of_a_tracked_video_recovers_the_parameters_it_was_rendered_with(fitted):
    truth = default_parameters()
    for key in ("yaw_drag_factor_coast", "k"):
        p = fitted["parameters"][key]
        assert p["identifiable"] and p["bound_hit"] is None
        assert abs(p["value"] / getattr(truth, key) - 1) < 0.02, (key, p)  # from 0.5 and 3.2 to within 2 %
    # the noise was not stated: the covariance is scaled by the residual variance
    assert fitted["covariance_rule"] == "scaled by the residual variance"
    coast = fitted["experiments"]["coast"]
    assert coast["point"] == "mid"
    # the tracker's mid-body agrees with the model's to about a third of a pixel (3.6 mm/px)
    assert coast["rms_position_error_m"] < 2e-3
    assert abs(fitted["alignment"]["coast.time_offset_s"]["value"]) < 1 / 29.97  # within a frame
