"""``track.csv`` read back (``thunnus.video.tracking.table``), against values written out here: the
previous format's comment lines, the current format's units and checks, the truncated frames left out,
and ``track.json`` key by key. Messages are checked in full. (A mutation run of the module found these
paths unchecked by the end-to-end tests.)"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from thunnus.cli import main
from thunnus.errors import InputFileError
from thunnus.video.tracking.table import (
    TrackTable,
    column_descriptions,
    is_track_table,
    track_table_from_columns,
    without_truncated,
)

PATH = Path("runs/track.csv")


def _old(comments: list[str], **extra: np.ndarray) -> TrackTable:
    raw = {"t": np.array([0.0, 0.1]), "mid_x": np.array([1.0, 2.0]), "mid_y": np.array([3.0, 4.0]),
           "heading": np.array([0.1, 0.2]), **extra}
    return track_table_from_columns(PATH, raw, {"comments": comments})


def _new(meta: dict, **columns: np.ndarray) -> TrackTable:
    raw = {"t_s": np.array([0.0, 0.1]), "heading_rad": np.array([0.1, 0.2]), **columns}
    return track_table_from_columns(PATH, raw, meta)


def _refused(make, message: str) -> None:
    with pytest.raises(InputFileError) as info:
        make()
    assert str(info.value) == message


# ------------------------------------------------------------------------------------------------
# the previous format: '# units:', '# tank_size_m:', '# coordinates:' comment lines
# ------------------------------------------------------------------------------------------------
def test_previous_format_metres_with_a_tank_and_its_corners() -> None:
    table = _old(["units: m", "tank_size_m: 2.5, 0.6, 9", "coordinates: tank frame from the tank corners"])
    assert table.units == "m" and table.tank_size_m == (2.5, 0.6)
    assert table.calibration_kind == "tank-corners" and table.px_per_m is None
    assert table.metadata["format"] == "previous (comment header)" and table.metadata["units"] == "m"
    np.testing.assert_array_equal(table.x, [1.0, 2.0])
    np.testing.assert_array_equal(table.y, [3.0, 4.0])
    np.testing.assert_array_equal(table.t, [0.0, 0.1])
    np.testing.assert_array_equal(table.heading, [0.1, 0.2])
    assert table.warnings == ()


def test_previous_format_scale_with_an_exponent_and_a_colon_in_the_text() -> None:
    table = _old(["units: m", "coordinates: uniform 2.8E+02 px/m: origin at pixel 0,0"])
    assert table.calibration_kind == "px-per-m" and table.px_per_m == 280.0


def test_previous_format_defaults() -> None:
    assert _old(["units: px"]).calibration_kind == "none"  # pixels, no coordinates line: Calibration's name
    bare = _old([])
    assert bare.units == "m" and bare.calibration_kind == "unknown" and bare.tank_size_m is None
    assert bare.metadata["calibration"] == {"kind": "unknown"}
    assert _old(["units:   "]).units == "m"  # an empty units line is metres
    assert _old(["units: m", "tank_size_m: wide"]).tank_size_m is None  # not numbers: no tank
    assert _old(["units: m", "coordinates: something else"]).calibration_kind == "unknown"


def test_previous_format_comment_values_are_split_at_the_first_colon_only() -> None:
    _refused(lambda: _old(["units: m: metres"]),
             "runs/track.csv: unknown units 'm: metres' in the '# units:' line (expected m or px)")
    assert _old(["units: m", "tank_size_m:2.5,0.6"]).tank_size_m == (2.5, 0.6)  # no space after the colon
    three = _old(["units: m", "tank_size_m: 2.5, 0.6, 9"])
    assert three.metadata["tank_size_m"] == [2.5, 0.6]  # the first two values only
    assert _old(["units: m", "tank_size_m: 2.5: 0.6, 1.0"]).tank_size_m is None  # '2.5: 0.6' is no number


def test_previous_format_column_names_are_renamed() -> None:
    table = _old(["units: px"], tail_angle=np.array([0.0, 0.5]), area_px=np.array([9.0, 9.0]))
    assert table.units == "px"
    assert {"t_s", "mid_x_px", "mid_y_px", "heading_rad", "tail_angle_rad", "area_px2"} <= set(table.columns)
    np.testing.assert_array_equal(table.x, [1.0, 2.0])


def test_previous_format_with_unknown_units_is_refused() -> None:
    _refused(lambda: _old(["units: furlongs"]),
             "runs/track.csv: unknown units 'furlongs' in the '# units:' line (expected m or px)")


# ------------------------------------------------------------------------------------------------
# the current format
# ------------------------------------------------------------------------------------------------
def test_current_format_units_from_the_metadata_or_the_column_names() -> None:
    metres = _new({}, mid_x_m=np.array([1.0, 2.0]), mid_y_m=np.array([0.0, 0.0]))
    assert metres.units == "m" and metres.calibration_kind == "unknown"  # the metadata do not say
    pixels = _new({}, mid_x_px=np.array([1.0, 2.0]), mid_y_px=np.array([0.0, 0.0]))
    assert pixels.units == "px"
    told = _new({"units": "px"}, mid_x_px=np.array([1.0, 2.0]), mid_y_px=np.array([0.0, 0.0]),
                mid_x_m=np.array([5.0, 6.0]))
    assert told.units == "px" and list(told.x) == [1.0, 2.0]
    both = track_table_from_columns(PATH, {"t": np.zeros(2), "t_s": np.array([0.0, 0.1]), "heading_rad": np.zeros(2),
                                           "mid_x_m": np.zeros(2), "mid_y_m": np.zeros(2)}, {})
    assert "format" not in both.metadata  # a 't_s' column makes it the current format


def test_current_format_refusals_in_full() -> None:
    _refused(lambda: _new({"units": "km"}, mid_x_m=np.zeros(2), mid_y_m=np.zeros(2)),
             "runs/track.json: units: expected m or px, got 'km'")
    _refused(lambda: _new({}, mid_x_m=np.zeros(2)),
             "runs/track.csv: missing column 'mid_y_m' (has t_s, heading_rad, mid_x_m)")


def test_the_found_flag_is_0_or_1() -> None:
    ok = _new({}, mid_x_m=np.zeros(2), mid_y_m=np.zeros(2), found=np.array([0.0, 1.0]))
    np.testing.assert_array_equal(ok.columns["found"], [0.0, 1.0])
    _refused(lambda: _new({}, mid_x_m=np.zeros(2), mid_y_m=np.zeros(2), found=np.array([1.0, 2.0])),
             "runs/track.csv: column 'found': 2 at sample 1 (expected 0 or 1)")


def test_properties_from_the_metadata() -> None:
    table = _new({"calibration": {"kind": "px-per-m", "px_per_m": 300}, "tank_size_m": [2.0, 1.0],
                  "warnings": ["a", "b"]}, mid_x_m=np.zeros(2), mid_y_m=np.zeros(2))
    assert table.calibration_kind == "px-per-m" and table.px_per_m == 300.0
    assert isinstance(table.px_per_m, float) and table.tank_size_m == (2.0, 1.0)
    assert table.warnings == ("a", "b")
    _refused(lambda: _new({"warnings": ["a", 3]}, mid_x_m=np.zeros(2), mid_y_m=np.zeros(2)).warnings,
             "runs/track.json: warnings: expected a list of sentences, got ['a', 3]")


def test_is_track_table() -> None:
    assert is_track_table({"mid_x_m": np.zeros(1)}) and is_track_table({"mid_x_px": np.zeros(1)})
    assert is_track_table({"t": np.zeros(1), "mid_x": np.zeros(1)})
    assert not is_track_table({"t": np.zeros(1)}) and not is_track_table({"mid_x": np.zeros(1)})
    assert not is_track_table({"t_s": np.zeros(1), "x_m": np.zeros(1), "y_m": np.zeros(1)})


# ------------------------------------------------------------------------------------------------
# truncated frames left out
# ------------------------------------------------------------------------------------------------
def test_without_truncated_makes_the_cut_frames_gaps_and_counts_them() -> None:
    x = np.array([1.0, np.nan, 3.0, 4.0, 5.0])
    y = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    flag = np.array([0.0, 1.0, 1.0, np.nan, 0.0])  # an empty field is not a flag
    (gx, gy), dropped = without_truncated({"truncated": flag}, x, y)
    assert dropped == 1  # frame 1 was a gap already; only frame 2 is newly left out
    np.testing.assert_array_equal(gx, [1.0, np.nan, np.nan, 4.0, 5.0])
    np.testing.assert_array_equal(gy, [1.0, np.nan, np.nan, 4.0, 5.0])
    assert gx.dtype == np.float64
    (same,), none = without_truncated({}, x)
    assert same is x and none == 0
    (kept,), zero = without_truncated({"truncated": np.zeros(5)}, y)
    np.testing.assert_array_equal(kept, y)
    assert zero == 0
    assert without_truncated({"truncated": flag}) == ((), 0)


def test_measured_applies_it_to_the_mid_body_and_heading() -> None:
    table = _new({}, mid_x_m=np.array([1.0, 2.0]), mid_y_m=np.array([3.0, 4.0]), truncated=np.array([1.0, 0.0]))
    x, y, heading, dropped = table.measured()
    assert dropped == 1 and np.isnan([x[0], y[0], heading[0]]).all() and (x[1], y[1], heading[1]) == (2.0, 4.0, 0.2)


# ------------------------------------------------------------------------------------------------
# track.json, key by key, and the columns it describes
# ------------------------------------------------------------------------------------------------
def test_column_descriptions_name_every_column_of_track_csv_in_order(tmp_path: Path) -> None:
    from thunnus.video.camera import CameraSpec
    from thunnus.video.render import render_video, synthetic_result

    run = synthetic_result(3.0, speed_m_s=0.1, turn_radius_m=0.6, start_xy_m=(0.9, 0.15))  # as test_track_cli.py
    render_video(run, tmp_path / "clip.avi", CameraSpec())
    corners = "9.5,155.5,709.5,155.5,709.5,323.5,9.5,323.5"
    for units, options in (("m", ["--tank-corners", corners]), ("px", [])):
        out = tmp_path / units
        assert main(["track", str(tmp_path / "clip.avi"), "--out", str(out), "--overlay", "none", *options]) == 0
        meta = json.loads((out / "track.json").read_text())
        header = (out / "track.csv").read_text().splitlines()[0].split(",")
        assert list(meta["columns"]) == header == list(column_descriptions(units))
        for name, text in meta["columns"].items():
            unit = name.rsplit("_", 1)[-1]
            if unit in ("m", "px", "s", "rad"):
                assert f"[{unit}]" in text, (name, text)
        assert meta["table"] == "track.csv" and meta["written_by"] == "thunnus track (docs/tracking.md)"
        assert meta["input"] == str(tmp_path / "clip.avi") and meta["animal"] is None and meta["units"] == units
        assert meta["fps"] == 29.97 and meta["fps_source"] == "container" and meta["warnings"] == []
        assert meta["segmentation"]["method"]
        if units == "m":
            assert meta["calibration"]["kind"] == "tank-corners" and meta["tank_size_m"] == [2.5, 0.6]
            assert "tank" in meta["coordinates"]
        else:
            assert meta["calibration"]["kind"] == "none" and meta["tank_size_m"] is None
            assert track_table_from_columns(out / "track.csv", {"t_s": np.zeros(1), "mid_x_px": np.zeros(1),
                                            "mid_y_px": np.zeros(1), "heading_rad": np.zeros(1)},
                                            meta).calibration_kind == "none"
    assert column_descriptions("px")["nose_x_px"].startswith("nose tip x [px], image pixels")
    assert column_descriptions("m")["nose_x_m"] == "nose tip x [m], tank frame"
