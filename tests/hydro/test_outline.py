"""Tests of thunnus.hydro.outline: the BodyOutline contract and the packaged default outline."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from thunnus.errors import InputFileError, ParameterError
from thunnus.hydro.outline import COLUMNS, BodyOutline, default_body_outline, parse_outline_csv

REPO = Path(__file__).resolve().parents[2]
L = 0.267  # the paper's body length [m]


def _simple(**overrides):
    columns = {
        "x_m": [0.0, 0.1, 0.2, 0.3],
        "depth_m": [0.0, 0.05, 0.04, 0.02],
        "width_m": [0.0, 0.03, 0.02, 0.01],
    }
    columns.update(overrides)
    return columns


# -------------------------------------------------------------------------------------------------
# validation


@pytest.mark.parametrize(
    ("overrides", "field", "words"),
    [
        ({"depth_m": [0.0, 0.05, -0.01, 0.02]}, "depth_m", "negative value at x_m=0.2"),
        ({"width_m": [0.0, 0.03, 0.02, -1e-9]}, "width_m", "negative value at x_m=0.3"),
        ({"x_m": [0.0, 0.1, 0.1, 0.3]}, "x_m", "strictly increasing"),
        ({"x_m": [0.0, 0.2, 0.1, 0.3]}, "x_m", "strictly increasing"),
        ({"x_m": [0.01, 0.1, 0.2, 0.3]}, "x_m", "start at 0"),
        ({"x_m": [0.0, 0.1, np.nan, 0.3]}, "x_m", "non-finite"),
        ({"depth_m": [0.0, np.nan, 0.04, 0.02]}, "depth_m", "non-finite value at x_m=0.1"),
        ({"width_m": [0.0, 0.03, np.inf, 0.01]}, "width_m", "non-finite"),
        ({"width_m": [0.0, 0.03, 0.02]}, "width_m", "3 values but x_m has 4"),
        ({"x_m": [0.0, 0.1], "depth_m": [0.0, 0.1], "width_m": [0.0, 0.1]}, "x_m", "at least 3"),
        ({"depth_m": [0.0, 0.0, 0.0, 0.0]}, "depth_m", "zero everywhere"),
        ({"depth_m": ["a", "b", "c", "d"]}, "depth_m", "not an array of numbers"),
        ({"depth_m": [[0.0, 0.1], [0.1, 0.0]]}, "depth_m", "one-dimensional"),
    ],
)
def test_invalid_outline_names_the_field(overrides, field, words):
    with pytest.raises(ParameterError) as excinfo:
        BodyOutline(**_simple(**overrides))
    message = str(excinfo.value)
    assert message.startswith("body outline: ")
    assert field in message and words in message
    assert "\n" not in message


def test_from_columns_names_missing_column_and_source():
    columns = _simple()
    del columns["width_m"]
    with pytest.raises(ParameterError, match=r"^my\.csv: missing column 'width_m'"):
        BodyOutline.from_columns(columns, source="my.csv")


def test_from_columns_prefixes_validation_errors_with_source():
    with pytest.raises(ParameterError, match=r"^my\.csv: depth_m has a negative value"):
        BodyOutline.from_columns(_simple(depth_m=[0.0, -0.05, 0.04, 0.02]), source="my.csv")


def test_from_columns_ignores_extra_columns_and_equals_direct_construction():
    columns = dict(_simple(), comment=[1, 2, 3, 4])
    assert BodyOutline.from_columns(columns) == BodyOutline(**_simple())


def test_outline_is_an_immutable_value():
    source = _simple()
    x = np.array(source["x_m"])
    outline = BodyOutline(x_m=x, depth_m=source["depth_m"], width_m=source["width_m"])
    x[1] = 99.0  # the caller's array is copied
    assert outline.x_m[1] == 0.1
    with pytest.raises(ValueError):
        outline.depth_m[1] = 1.0
    with pytest.raises(AttributeError):
        outline.x_m = x  # frozen dataclass
    assert outline.length_m == pytest.approx(0.3, rel=0, abs=0)


def test_at_interpolates_linearly_and_is_zero_outside():
    outline = BodyOutline(**_simple())
    depth, width = outline.at(0.15)
    assert isinstance(depth, float) and isinstance(width, float)
    # linear interpolation between stations: exact up to rounding
    assert depth == pytest.approx(0.045, rel=1e-12)
    assert width == pytest.approx(0.025, rel=1e-12)
    depths, widths = outline.at(np.array([-0.1, 0.0, 0.3, 0.31]))
    np.testing.assert_allclose(depths, [0.0, 0.0, 0.02, 0.0], rtol=0, atol=0)
    np.testing.assert_allclose(widths, [0.0, 0.0, 0.01, 0.0], rtol=0, atol=0)


def test_parse_outline_csv_reads_comments_header_and_rows():
    text = "# comment\nx_m, depth_m, width_m\n0,0,0\n0.1,0.05,0.03\n\n0.2,0.04,0.02\n"
    outline = parse_outline_csv(text, source="t.csv")
    np.testing.assert_array_equal(outline.x_m, [0.0, 0.1, 0.2])


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("x_m,depth_m,width_m\n0,0\n", "line 2 has 2 fields"),
        ("x_m,depth_m,width_m\n0,0,zero\n", "line 2 has a field that is not a number"),
        ("# only a comment\n", "no header row"),
    ],
)
def test_parse_outline_csv_errors_are_one_line_and_name_the_file(text, words):
    with pytest.raises(InputFileError, match=rf"^t\.csv: {words}"):
        parse_outline_csv(text, source="t.csv")


# -------------------------------------------------------------------------------------------------
# the default outline


def test_default_outline_loads_once_and_has_the_contract_columns():
    outline = default_body_outline()
    assert default_body_outline() is outline
    assert COLUMNS == ("x_m", "depth_m", "width_m")
    assert 100 <= outline.x_m.size <= 200
    # the CSV stores micrometres: the length is 0.267 m exactly as written
    assert outline.length_m == pytest.approx(L, abs=1e-9)
    assert outline.at(0.0) == (0.0, 0.0)


def test_default_outline_has_the_model_notes_proportions():
    """Proportions from docs/hydro-geometry.md; tolerance 1 % of the value (the CSV rounds to 1 um
    and the maximum of a sampled curve lies on a station within one station spacing)."""
    o = default_body_outline()
    i_depth = int(np.argmax(np.where(o.x_m < 0.85 * L, o.depth_m, 0.0)))
    assert o.depth_m[i_depth] == pytest.approx(0.265 * L, rel=1e-2)
    assert o.x_m[i_depth] == pytest.approx(0.36 * L, abs=0.01 * L)
    assert o.width_m.max() == pytest.approx(0.21 * L, rel=1e-2)
    peduncle_depth, peduncle_width = o.at(0.85 * L)
    assert peduncle_depth == pytest.approx(0.035 * L, rel=1e-2)
    assert peduncle_width == pytest.approx(0.02 * L, rel=1e-2)
    assert o.depth_m[-1] == pytest.approx(0.28 * L, rel=1e-2)  # fin span at the tail tip
    fin = o.x_m > 0.85 * L
    # the silicone fin must stay visible from above: 4 to 5.5 mm thick everywhere on the fin
    assert np.all((o.width_m[fin] >= 0.004) & (o.width_m[fin] <= 0.0055))


def _load_tool():
    path = REPO / "tools" / "make_body_outline.py"
    if not path.is_file():
        pytest.skip(f"{path} not found (not a source checkout)")
    spec = importlib.util.spec_from_file_location("make_body_outline", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_shipped_csv_is_what_the_tool_generates():
    """The shipped CSV is reproducible: regenerating it gives the same text, byte for byte."""
    tool = _load_tool()
    shipped = (REPO / "src" / "thunnus" / "data" / "body_outline.csv").read_text(encoding="utf-8")
    assert tool.csv_text(tool.build(tool.SHAPE)) == shipped
