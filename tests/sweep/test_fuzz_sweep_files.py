"""Fuzzing sweep files: any file either gives a valid plan or one SweepError line naming the file.

Hypothesis writes sweep files from valid and invalid pieces (known and unknown keys, empty and
reversed ranges, every distribution with good and bad fields, wrong types) and checks that loading
never raises anything but a one-line :class:`~thunnus.errors.ThunnusError`, and that an accepted
file's points are finite, of the announced number and inside the stated bounds.
"""

import math

import numpy as np
from hypothesis import event, given
from hypothesis import strategies as st

from fuzz.strategies import fuzz_settings
from thunnus.errors import ThunnusError
from thunnus.sweep import load_sweep
from thunnus.sweep.plan import DISTRIBUTIONS

KEYS = ["tail_angle_deg", "k", "Cdx", "Cdy", "Clift", "duration_s", "initial_u_m_per_s", "m", "fin_area",
        "turn_at_s", "yaw_drag_factor", "unknown_key", "K", "initial.u"]
numbers = st.one_of(st.floats(-20, 20, allow_nan=False), st.integers(-5, 30),
                    st.sampled_from([0.0, 1.0, 1e-9, 1e9, math.inf, -math.inf]))
values = st.one_of(numbers, st.text(max_size=3), st.booleans(), st.lists(numbers, max_size=3))


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


# keys with a range of values the model accepts (the fuzzer mostly stays inside, sometimes strays)
VALID = {"tail_angle_deg": (0.0, 20.0), "k": (1.0, 5.0), "Cdx": (0.0, 0.5), "Clift": (0.0, 1.5),
         "initial_u_m_per_s": (0.0, 0.2), "yaw_drag_factor": (0.0, 1.0)}
inside = st.floats(0.0, 1.0)


@st.composite
def valid_axis(draw, key):
    lo, hi = VALID[key]
    a, b = lo + (hi - lo) * draw(inside), lo + (hi - lo) * draw(inside)
    return {"start": a, "stop": b, "num": 1 if a == b else draw(st.integers(1, 4))}


@st.composite
def valid_distribution(draw, key):
    lo, hi = VALID[key]
    a, b = sorted([lo + (hi - lo) * draw(inside), lo + (hi - lo) * draw(inside)])
    if a == b:
        b = a + (hi - lo) * 1e-3
        if b > hi:
            a, b = a - (hi - lo) * 1e-3, hi
    mid = 0.5 * (a + b)
    return draw(st.sampled_from([
        {"distribution": "uniform", "low": a, "high": b},
        {"low": a, "high": b},
        {"distribution": "truncated_normal", "mean": mid, "std": (b - a), "low": a, "high": b},
        {"distribution": "triangular", "low": a, "mode": mid, "high": b},
    ]))


@st.composite
def axis(draw):
    if draw(st.booleans()):
        spec = {"start": draw(numbers), "stop": draw(numbers), "num": draw(st.one_of(st.integers(-1, 4), values))}
    else:
        spec = {"values": draw(st.lists(numbers, max_size=4))}
    if draw(st.integers(0, 9)) == 0:
        spec[draw(st.sampled_from(["step", "num", "low"]))] = draw(values)
    return spec


@st.composite
def distribution(draw):
    name = draw(st.sampled_from([*DISTRIBUTIONS, "cauchy"]))
    fields = DISTRIBUTIONS.get(name, ("low", "high"))
    spec = {"distribution": name}
    for f in fields:
        if draw(st.integers(0, 12)) > 0:
            spec[f] = draw(numbers)
    if draw(st.integers(0, 9)) == 0:
        spec[draw(st.sampled_from(["mean", "std", "mode", "bogus"]))] = draw(values)
    return spec


@st.composite
def sweep_file(draw):
    kind = draw(st.sampled_from(["biased", "coasted", "steady", "glide"]))
    lines = ["[scenario]", f'kind = "{kind}"', "duration_s = 2.0"]
    if kind == "coasted":
        lines.append("turn_at_s = 1.0")
    lines += ["[sweep]"]
    method = draw(st.sampled_from(["grid", "latin_hypercube", "monte_carlo", "grid", "halton"]))
    lines.append(f'method = "{method}"')
    sampled = method != "grid"
    if sampled or draw(st.integers(0, 9)) == 0:
        samples = st.integers(1, 20) if draw(st.integers(0, 4)) else st.one_of(st.integers(-1, 20), values)
        seed = st.integers(0, 5) if draw(st.integers(0, 4)) else st.one_of(st.integers(0, 5), values)
        lines.append(f"samples = {toml_value(draw(samples))}")
        lines.append(f"seed = {toml_value(draw(seed))}")
    mostly_valid = draw(st.integers(0, 3)) > 0
    keys = draw(st.lists(st.sampled_from(list(VALID) if mostly_valid else KEYS), min_size=1 if mostly_valid else 0,
                         max_size=3, unique=True))
    table = "distributions" if (sampled != (draw(st.integers(0, 19)) == 0)) else "grid"
    lines.append(f"[sweep.{table}]")
    for key in keys:
        if mostly_valid and key in VALID and draw(st.integers(0, 9)) > 0:
            spec = draw(valid_distribution(key)) if table == "distributions" else draw(valid_axis(key))
        else:
            spec = draw(distribution()) if table == "distributions" else draw(axis())
        lines.append(f'"{key}" = {toml_value(spec)}')
    return "\n".join(lines) + "\n"


@fuzz_settings(150)
@given(text=sweep_file())
def test_any_sweep_file_loads_or_fails_with_one_line(tmp_path, text):
    path = tmp_path / "fuzz.toml"
    path.write_text(text)
    try:
        spec = load_sweep(path)
    except ThunnusError as exc:
        message = str(exc)
        assert "\n" not in message and str(path) in message, message
        event("refused")
        return
    event(f"accepted {spec.plan.method}")
    points = spec.points()
    assert spec.plan.size >= 1
    for key in spec.keys:
        assert points[key].shape == (spec.plan.size,)
        assert np.all(np.isfinite(points[key]))
    if spec.plan.method == "grid":
        for a in spec.plan.axes:
            assert set(np.unique(points[a.key])) == set(a.values)
    else:
        for d in spec.plan.distributions:
            lo, hi = d.support()
            assert np.all(points[d.key] >= lo) and np.all(points[d.key] <= hi)
