"""Benchmark the simulator: one run, the biased sweep vectorised vs one run per angle, the whole
reproduction. Prints the numbers; with --write PATH updates the '## Simulation' section of
docs/performance.md."""

from __future__ import annotations

import argparse
import os
import platform
import re
import time
from datetime import date
from pathlib import Path

from thunnus.reproduce import BIASED_TAIL_ANGLES_DEG, reproduce_paper
from thunnus.scenarios import biased_turn, coasted_turn
from thunnus.simulation import simulate, simulate_tail_angle_sweep


def best_of(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", type=Path)
    args = ap.parse_args()
    angles = BIASED_TAIL_ANGLES_DEG
    single = best_of(lambda: simulate(coasted_turn()))
    sweep = best_of(lambda: simulate_tail_angle_sweep(biased_turn(1.0), angles))
    loop = best_of(lambda: [simulate(biased_turn(a)) for a in angles], repeat=1)
    repro = best_of(reproduce_paper, repeat=1)
    rows = [
        ("one coasted turn (12.47 s simulated)", single),
        (f"biased sweep, {len(angles)} angles, vectorised", sweep),
        (f"biased sweep, {len(angles)} angles, one run each", loop),
        ("whole reproduction (computation, no figures)", repro),
    ]
    for name, t in rows:
        print(f"{name:50s} {t:8.3f} s")
    if args.write:
        section = "\n".join([
            "## Simulation", "",
            f"Measured {date.today().isoformat()} on {os.cpu_count()} cores ({cpu_model()}), Python "
            f"{platform.python_version()}, by `python bench/bench_simulation.py` (best of 3 where repeated).", "",
            "| what | wall time [s] |", "|---|---|",
            *[f"| {name} | {t:.3f} |" for name, t in rows], "",
            f"The vectorised sweep is {loop / sweep:.1f} x faster than one run per angle.", "",
        ])
        text = args.write.read_text() if args.write.exists() else "# Performance\n\n"
        if "## Simulation" in text:
            text = re.sub(r"## Simulation\n.*?(?=\n## |\Z)", section.rstrip() + "\n", text, flags=re.S)
        else:
            text = text.rstrip() + "\n\n" + section
        args.write.write_text(text)


if __name__ == "__main__":
    main()
