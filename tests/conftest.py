import sys
from pathlib import Path

# make tests/paper.py importable as `paper`
sys.path.insert(0, str(Path(__file__).resolve().parent))


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def reproduction_dir(tmp_path_factory):
    """``thunnus reproduce --out DIR`` run once per session (it takes several seconds); returns DIR."""
    from thunnus.cli import main

    out = tmp_path_factory.mktemp("reproduction") / "repro"
    assert main(["reproduce", "--out", str(out)]) == 0
    return out
