"""What a folder holds, to check that a command left a user's files untouched (importable as
``snapshots``, like ``paper``: ``tests/conftest.py`` puts this folder on the path)."""

from __future__ import annotations

import os
from pathlib import Path


def snapshot(folder: Path, links: bool = False) -> dict[str, bytes]:
    """Every entry under ``folder`` (hidden names included) and its bytes; folders end in ``/``.

    With ``links``, a symbolic link is recorded by its target's name instead of what it points to.
    """
    def link(path: str) -> bytes | None:
        return os.readlink(path).encode() if links and os.path.islink(path) else None

    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs:
            p = os.path.join(root, name)
            found[os.path.relpath(p, folder) + "/"] = link(p) or b""
        for name in files:
            p = os.path.join(root, name)
            target = link(p)
            found[os.path.relpath(p, folder)] = target if target is not None else Path(p).read_bytes()
    return found
