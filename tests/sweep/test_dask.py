"""The same sweep on a local Dask cluster (started in-process), in local worker processes and serially gives the
same rows, point for point."""

import textwrap

import numpy as np
import pytest

from thunnus.sweep import load_sweep, read_results, run_sweep

distributed = pytest.importorskip("distributed", reason="the [distributed] extra is not installed")

SWEEP = textwrap.dedent("""\
    [scenario]
    kind = "coasted"
    duration_s = 3.0
    turn_at_s = 1.0
    tail_angle_deg = 20.0
    output_rate_hz = 50.0
    [sweep]
    method = "monte_carlo"
    samples = 12
    seed = 2
    chunk_size = 3
    [sweep.distributions]
    Clift = { distribution = "normal", mean = 0.8, std = 0.1 }
    tail_angle_deg = { distribution = "uniform", low = 5.0, high = 23.0 }
    """)


@pytest.fixture
def no_lingering_dask_thread():
    """After the in-process cluster, stop distributed's offload thread (it would outlive the test and make
    later tests that fork refuse to: the video overlay forks only from a single-threaded process)."""
    yield
    from concurrent.futures import ThreadPoolExecutor

    import distributed.utils as dask_utils

    lingering = dask_utils._offload_executor
    dask_utils._offload_executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="Dask-Offload")
    lingering.shutdown(wait=True)


def test_dask_cluster_matches_local_run_point_for_point(tmp_path, no_lingering_dask_thread):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    spec = load_sweep(sweep)
    local = run_sweep(spec, tmp_path / "local", plots=False)
    assert local.n_failed == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, plots=False)
    assert remote.computed_points == 12
    want, got = read_results(tmp_path / "local"), read_results(tmp_path / "dask")
    assert list(got) == list(want)
    for name in want:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    assert (tmp_path / "dask" / "results.csv").read_text() == (tmp_path / "local" / "results.csv").read_text()


@pytest.mark.parametrize("metrics", ["exact", "all"])  # Numba threads here; local processes for "all"
def test_local_workers_match_the_serial_run_point_for_point(tmp_path, metrics):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP.replace('method = "monte_carlo"', f'method = "monte_carlo"\nmetrics = "{metrics}"'))
    spec = load_sweep(sweep)
    assert spec.metrics == metrics
    run_sweep(spec, tmp_path / "serial", plots=False)
    parallel = run_sweep(spec, tmp_path / "workers", workers=2, plots=False)
    assert parallel.computed_points == 12
    want, got = read_results(tmp_path / "serial"), read_results(tmp_path / "workers")
    assert any(name.endswith("_polyfit") for name in want) == (metrics == "all")
    for name in want:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
