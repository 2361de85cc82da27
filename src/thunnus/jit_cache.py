"""Numba's on-disk cache kept consistent with the sources a compiled function inlines.

Numba's ``cache=True`` checks only the time stamp of the file that defines a function, not of the
functions it calls in other files: after an edit of ``thunnus/hydro/thrust.py`` alone, the cached
right-hand side in ``thunnus/models/rhs.py`` would still run the old thrust (seen once in the batch
integrator: 0.3 % off ``simulate``). :func:`refresh_stale_cache` keeps a fingerprint of the sources
beside the cache and flushes the given functions' cached machine code when it differs, so they
compile afresh on their first call. An installed package whose files are all rewritten on upgrade is
covered by Numba itself; this guards edits of a source tree (an editable install).
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["package_sources", "refresh_stale_cache", "source_fingerprint"]

_PACKAGE = Path(__file__).resolve().parent


def package_sources(*names: str) -> list[Path]:
    """The ``.py`` files of the package's sub-packages or modules ``names`` (``"hydro"``,
    ``"metrics_exact.py"``), in a fixed order."""
    paths: list[Path] = []
    for name in names:
        target = _PACKAGE / name
        paths += sorted(target.glob("*.py")) if target.is_dir() else [target]
    return paths


@functools.cache
def _file_digest(path: Path) -> bytes:
    """SHA-256 of one source file, read once per process (the models and the batch integrator guard
    overlapping sets of files)."""
    return hashlib.sha256(path.read_bytes()).digest()


def source_fingerprint(paths: Iterable[Path]) -> str:
    """SHA-256 of Numba's version and the names and contents of ``paths``."""
    import numba

    h = hashlib.sha256(numba.__version__.encode())
    for path in paths:
        h.update(path.name.encode())
        h.update(_file_digest(path))
    return h.hexdigest()


def refresh_stale_cache(dispatchers: Iterable[Any], sources: Iterable[Path], stamp_name: str) -> None:
    """Flush the cached machine code of ``dispatchers`` (Numba ``@njit(cache=True)`` functions) when
    ``sources`` changed since the fingerprint ``stamp_name`` was written beside the first one's cache.

    Does nothing when Numba keeps no cache directory this process may write (it then compiles in memory).
    """
    dispatchers = list(dispatchers)
    try:
        stamp = Path(dispatchers[0]._cache._cache_path) / stamp_name
        current = source_fingerprint(sources)
        if stamp.is_file() and stamp.read_text(encoding="utf-8") == current:
            return
        for dispatcher in dispatchers:
            dispatcher._cache.flush()
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(current, encoding="utf-8")
    except (OSError, AttributeError, IndexError):
        pass
