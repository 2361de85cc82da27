"""Access to the shared reference files for tests (never copied into the repository)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def shared_dir() -> Path:
    env = os.environ.get("THUNNUS_SHARED")
    return Path(env) if env else (REPO / ".." / "shared").resolve()


def paper_results() -> dict:
    path = shared_dir() / "reference" / "paper_results.json"
    if not path.is_file():
        pytest.skip(f"shared reference results not found at {path}")
    return json.loads(path.read_text(encoding="utf-8"))
