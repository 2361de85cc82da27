"""results.parquet's columns built from their buffers equal pyarrow's own conversion of the same data."""

import numpy as np
import pyarrow as pa

from thunnus.sweep.run import _arrow_column


def test_buffer_built_columns_equal_pyarrows_conversion():
    rng = np.random.default_rng(3)
    columns = [
        rng.normal(size=1000),
        np.array([0.0, -0.0, np.nan, np.inf, -np.inf, 1e-308, 1.7e308]),
        np.arange(-5, 995, dtype=np.int64),
        np.arange(7, dtype=np.int32),
        rng.random(333) > 0.5,
        np.array(["ok", "failed", "", "ok"]),
        np.array(["", "diverged near t = 3 s", "über, \"quoted\"", "ok"], dtype=object),
        np.zeros(0),
    ]
    for values in columns:
        got = _arrow_column(values)
        want = pa.array(list(values) if values.dtype == object else values)
        if values.dtype.kind == "i":
            want = want.cast(pa.int64())
        if values.dtype.kind == "U":
            want = want.cast(pa.string())
        assert got.type == want.type and len(got) == len(values)
        assert got.to_pylist() == want.to_pylist() or (
            values.dtype.kind == "f" and np.array_equal(got.to_numpy(), want.to_numpy(), equal_nan=True))
        got.validate(full=True)
