"""What the benchmarks share: the machine's description and the rewriting of their section of
``docs/performance.md``. Imported by the ``bench_*.py`` scripts, which run from this folder."""

from __future__ import annotations

import platform
import re
from pathlib import Path


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo``), or what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def write_section(path: Path, heading: str, text: str, *, keep_subsections: bool = False) -> None:
    """Replace the section that starts with the line ``heading`` in ``path`` by ``text`` (or add it).

    The section runs to the next ``## `` heading (or, with ``keep_subsections``, to the next ``### ``
    heading too, so that subsections written by other benchmarks stay).
    """
    doc = path.read_text() if path.exists() else "# Performance\n\n"
    stop = r"\n## |\n### |\Z" if keep_subsections else r"\n## |\Z"
    pattern = re.escape(heading) + r"\n.*?(?=" + stop + ")"
    if re.search(pattern, doc, flags=re.S):
        doc = re.sub(pattern, lambda _: text.rstrip() + "\n", doc, count=1, flags=re.S)
    else:
        doc = doc.rstrip() + "\n\n" + text
    path.write_text(doc)
