"""Every example script runs (so the README's and examples' code never rots)."""

import json
import os
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_runs(script, capsys):
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    assert capsys.readouterr().out.strip()


@pytest.mark.parametrize("scenario", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_example_scenarios_simulate(scenario, tmp_path):
    exe = Path(sys.executable).with_name("thunnus")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "thunnus.cli"]
    done = subprocess.run([*cmd, "simulate", str(EXAMPLES / scenario), "--out", str(tmp_path / "run"),
                           "--no-plots"], capture_output=True, text=True, env={**os.environ}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr.lower() and "WARNING" not in done.stdout  # e.g. leaving the tank
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["tank"]["inside"] is True and metrics["warnings"] == []


def test_package_imports_without_matplotlib_loaded():
    code = "import sys, thunnus.simulation, thunnus.reproduce; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
