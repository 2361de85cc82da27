"""``thunnus track``, ``thunnus analyze`` and ``thunnus compare``: measure runs from video.

Usage::

    thunnus track INPUT --out DIR [--fps F] [--tank-corners x1,y1,...,x4,y4 [--tank-size 2.5,0.6] |
        --px-per-m P] [--polarity auto|dark|light] [--mask M.png] [--ignore-rect x0,y0,x1,y1 ...]
        [--max-jump BL] [--body-length L] [--overlay mp4|png|none]
    thunnus analyze TRACK.csv --out DIR [--body-length L]
    thunnus compare RUN_DIR TRACK_DIR --out DIR [--time-offset S] [--reference mid|cg]

Every output goes to a temporary sibling of DIR renamed into place at the end, so a failure leaves no
partial DIR. ``docs/tracking.md`` describes the files and every column.
"""

from __future__ import annotations

import csv
import io
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from thunnus.cli import app
from thunnus.errors import InputFileError, ParameterError
from thunnus.metrics import METRIC_KEYS
from thunnus.progress import progress_bar

__all__ = [
    "METRIC_KEYS",
    "analyze_command",
    "compare_command",
    "compare_runs",
    "read_track_csv",
    "track_command",
    "track_comments",
]

#: Paper's body length [m] (the default of ``--body-length`` for calibrated tracks).
PAPER_BODY_LENGTH_M = 0.267

_OVERLAYS = ("mp4", "png", "none")


def track_comments(track: Any, calibration: Any, input_path: Path) -> list[str]:
    """Comment lines of ``track.csv``: units, frame conventions, column definitions."""
    u = calibration.units
    src = track.info["source"]
    return [
        f"thunnus track of {input_path} (docs/tracking.md); one row per frame",
        f"units: {u}",
        *(
            [f"tank_size_m: {calibration.tank_size_m[0]:g},{calibration.tank_size_m[1]:g}"]
            if calibration.tank_size_m
            else []
        ),
        f"coordinates: {calibration.describe()}",
        f"t [s] = frame / fps; fps = {src['fps']:g} frames/s ({src['fps_source']})",
        f"nose_x,nose_y / mid_x,mid_y / tail_x,tail_y [{u}]: nose tip, mid-body (half the centreline's arc "
        "length), tail tip",
        "heading [rad]: angle of mid->nose from the +x axis towards +y, unwrapped over found frames; "
        "tail_angle [rad]: body line minus the reversed tail line (0.75 arc -> tail tip), positive to "
        "starboard",
        "found: 1 = fish measured, 0 = gap (empty fields, never interpolated); orientation_confidence: 0..1 "
        "that "
        "nose and tail are not swapped",
        "mid_x_px,mid_y_px [px]: mid-body in image pixels (OpenCV: x = column, y = row down, centre of the "
        "top-left "
        "pixel at 0,0); length_px [px]: centreline arc length; area_px [px^2]: weighted silhouette area",
    ]


def _write_problems(path: Path, problems: list[dict[str, Any]]) -> None:
    from thunnus.io import atomic_write_text

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["frame", "t", "problem", "detail"])
    for p in problems:
        writer.writerow([p["frame"], f"{p['t']:.6g}", p["problem"], p["detail"]])
    atomic_write_text(path, buf.getvalue())


def _metrics(
    t: np.ndarray, x: np.ndarray, y: np.ndarray, heading: np.ndarray, body_length: float
) -> tuple[dict[str, Any], str | None]:
    """maneuver_metrics as a dict; on too few samples all keys None and the reason."""
    from thunnus.metrics import maneuver_metrics

    try:
        return maneuver_metrics(t, x, y, heading, body_length_m=body_length).to_dict(), None
    except ParameterError as exc:
        return {key: None for key in METRIC_KEYS}, str(exc)


def _problem_summary(problems: list[dict[str, Any]]) -> dict[str, Any]:
    kinds: dict[str, int] = {}
    for p in problems:
        kinds[p["problem"]] = kinds.get(p["problem"], 0) + 1
    return {"count": len(problems), "by_kind": kinds, "file": "problems.csv"}


@app.command("track")
def track_command(
    input_path: Annotated[
        Path, typer.Argument(help="Video file, or folder of TIFF/PNG/JPEG frames in name order.")
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output directory (created; never replaces what thunnus did not write).")
    ],
    fps: Annotated[
        float | None, typer.Option("--fps", help="Frame rate in frames/s; overrides the file's.")
    ] = None,
    tank_corners: Annotated[
        str | None,
        typer.Option(
            "--tank-corners",
            help="Pixel points of the tank corners (0,0),(L,0),(L,W),(0,W): 'x1,y1,...,x4,y4'.",
        ),
    ] = None,
    tank_size: Annotated[
        str | None,
        typer.Option("--tank-size", help="Tank length,width in metres for --tank-corners (default 2.5,0.6)."),
    ] = None,
    px_per_m: Annotated[
        float | None, typer.Option("--px-per-m", help="Uniform scale in px per metre.")
    ] = None,
    polarity: Annotated[str, typer.Option("--polarity", help="auto, dark (dark fish) or light.")] = "auto",
    mask: Annotated[
        Path | None, typer.Option("--mask", help="Mask image, white = ignore (reflections).")
    ] = None,
    ignore_rect: Annotated[
        list[str] | None,
        typer.Option("--ignore-rect", help="Pixel rectangle to ignore, 'x0,y0,x1,y1' (repeatable)."),
    ] = None,
    max_jump: Annotated[
        float, typer.Option("--max-jump", help="Largest plausible mid-body move per frame, in body lengths.")
    ] = 0.5,
    body_length: Annotated[
        float | None,
        typer.Option(
            "--body-length",
            help="Body length for the metrics in metres (default 0.267; uncalibrated: the measured "
            "length in px).",
        ),
    ] = None,
    overlay: Annotated[str, typer.Option("--overlay", help="mp4, png (strips) or none.")] = "mp4",
    background_samples: Annotated[
        int, typer.Option("--background-samples", help="Frames sampled for the median background.")
    ] = 7,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace OUT if it holds a previous thunnus output.")
    ] = False,
) -> None:
    """Track a fish in a video: track.csv, metrics.json, problems.csv and an overlay in OUT."""
    from thunnus.io import atomic_output_dir, check_output_dir, write_csv_columns, write_json
    from thunnus.video.calibration import calibration_from_options
    from thunnus.video.source import open_source
    from thunnus.video.track import TrackerOptions, load_mask, track_source

    check_output_dir(out, inputs=(input_path, mask), overwrite=overwrite)
    if overlay not in _OVERLAYS:
        raise ParameterError(f"--overlay: must be one of {', '.join(_OVERLAYS)}, got {overlay!r}")
    if body_length is not None and not (math.isfinite(body_length) and body_length > 0):
        raise ParameterError(f"--body-length: must be a positive length, got {body_length!r}")
    calibration = calibration_from_options(tank_corners, tank_size, px_per_m)
    TrackerOptions(polarity=polarity, max_jump_bl=max_jump, background_samples=background_samples)  # validate
    source = open_source(input_path, fps)
    info = source.info
    ignore = load_mask(str(mask) if mask else None, ignore_rect, (info.height_px, info.width_px))
    options = TrackerOptions(
        polarity=polarity, max_jump_bl=max_jump, mask=ignore, background_samples=background_samples
    )
    with progress_bar("tracking") as update:
        track = track_source(source, options, update, calibration)
    columns = track.columns(calibration)
    if calibration.calibrated:
        length = PAPER_BODY_LENGTH_M if body_length is None else float(body_length)
        length_source = "--body-length" if body_length is not None else "default (the paper's 0.267 m)"
        measured = track.body_length(calibration)
    else:
        length = track.body_length_px if body_length is None else float(body_length)
        length_source = (
            "measured (median centreline length)"
            if body_length is None
            else "--body-length (taken in pixels: the track is uncalibrated)"
        )
        measured = track.body_length_px
    metrics, note = _metrics(columns["t"], columns["mid_x"], columns["mid_y"], columns["heading"], length)
    payload: dict[str, Any] = {
        **metrics,
        "units": calibration.units,
        "body_length": length,
        "body_length_unit": calibration.units,
        "body_length_source": length_source,
        "measured_body_length": measured,
        "metrics_of": "mid-body position (mid_x, mid_y) and heading, all frames, gaps skipped",
        "tracking": {
            key: track.info[key]
            for key in (
                "frames",
                "frames_found",
                "found_fraction",
                "body_length_px",
                "contrast_grey_levels",
                "threshold_grey_levels",
                "frames_per_second",
            )
        },
        "source": track.info["source"],
        "background": track.info["background"],
        "options": track.info["options"],
        "calibration": calibration.to_dict(),
        "problems": _problem_summary(track.problems),
    }
    if note:
        payload["metrics_note"] = note
    with atomic_output_dir(out, command="track", inputs=(input_path, mask), overwrite=overwrite) as staging:
        write_csv_columns(
            staging / "track.csv", columns, comments=track_comments(track, calibration, input_path)
        )
        write_json(staging / "metrics.json", payload)
        _write_problems(staging / "problems.csv", track.problems)
        if overlay == "mp4":
            from thunnus.video.overlay import write_overlay_video

            with progress_bar("overlay") as update:
                write_overlay_video(source, track, staging / "overlay.mp4", progress=update)
        elif overlay == "png":
            from thunnus.video.overlay import write_overlay_strips

            write_overlay_strips(source, track, staging)
    f = track.info
    print(
        f"wrote {out}: {f['frames_found']} of {f['frames']} frames tracked ({100 * f['found_fraction']:.1f} "
        "%), "
        f"{len(track.problems)} problem frames; units {calibration.units}",
        file=sys.stdout,
    )


# ------------------------------------------------------------------------------------------------
# analyze
# ------------------------------------------------------------------------------------------------
def read_track_csv(path: Path) -> tuple[dict[str, np.ndarray], str]:
    """Read a ``track.csv``: its columns and its units (``m`` or ``px``, from the ``# units:`` line).

    The tank size (``# tank_size_m:`` line, written with ``--tank-corners``) is read by
    :func:`read_tank_size`.

    Raises
    ------
    InputFileError
        Missing file or required column (t, mid_x, mid_y, heading).
    """
    from thunnus.io import read_csv_columns

    path = Path(path)
    if path.is_dir():
        path = path / "track.csv"
    columns = read_csv_columns(path, required=("t", "mid_x", "mid_y", "heading"))
    units = "m"
    try:
        with path.open(encoding="utf-8") as handle:
            for line in handle:
                if not line.startswith("#"):
                    break
                text = line.lstrip("#").strip()
                if text.startswith("units:"):
                    units = text.split(":", 1)[1].strip() or "m"
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read: {exc}") from None
    if units not in ("m", "px"):
        raise InputFileError(f"{path}: unknown units {units!r} in the '# units:' line (expected m or px)")
    return columns, units


def read_tank_size(path: Path) -> tuple[float, float] | None:
    """The ``# tank_size_m: L,W`` comment of a ``track.csv`` [m], or None."""
    path = Path(path)
    if path.is_dir():
        path = path / "track.csv"
    try:
        with path.open(encoding="utf-8") as handle:
            for line in handle:
                if not line.startswith("#"):
                    break
                text = line.lstrip("#").strip()
                if text.startswith("tank_size_m:"):
                    parts = text.split(":", 1)[1].split(",")
                    return float(parts[0]), float(parts[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def _series(label: str, t: np.ndarray, x: np.ndarray, y: np.ndarray, heading: np.ndarray, style: str = "-"):
    from thunnus.plotting import TrackSeries

    return TrackSeries(
        label,
        np.asarray(t, float),
        np.asarray(x, float),
        np.asarray(y, float),
        np.asarray(heading, float),
        style,
    )


@app.command("analyze")
def analyze_command(
    track_csv: Annotated[Path, typer.Argument(help="track.csv written by 'thunnus track' (or its folder).")],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output directory (created; never replaces what thunnus did not write).")
    ],
    body_length: Annotated[
        float | None,
        typer.Option(
            "--body-length",
            help="Body length in the track's units (m; px for an uncalibrated track). Default: "
            "0.267 m, or the measured length for px.",
        ),
    ] = None,
    title: Annotated[str, typer.Option("--title", help="Figure title.")] = "",
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace OUT if it holds a previous thunnus output.")
    ] = False,
) -> None:
    """Metrics and paper-style figures (trajectory in the tank, heading against time) of a track."""
    from thunnus.io import atomic_output_dir, check_output_dir, write_json
    from thunnus.plotting import figure_headings, figure_trajectories, save_figure

    check_output_dir(out, inputs=(track_csv,), overwrite=overwrite)
    if body_length is not None and not (math.isfinite(body_length) and body_length > 0):
        raise ParameterError(f"--body-length: must be a positive length, got {body_length!r}")
    columns, units = read_track_csv(track_csv)
    if body_length is not None:
        length, source = float(body_length), "--body-length"
    elif units == "m":
        length, source = PAPER_BODY_LENGTH_M, "default (the paper's 0.267 m)"
    else:
        lengths = columns.get("length_px")
        if lengths is None or not np.isfinite(lengths).any():
            raise ParameterError(
                f"--body-length: {track_csv} is in pixels and has no length_px column; "
                "give the body length in pixels"
            )
        length, source = float(np.nanmedian(lengths)), "measured (median length_px)"
    t, x, y, heading = columns["t"], columns["mid_x"], columns["mid_y"], columns["heading"]
    metrics, note = _metrics(t, x, y, heading, length)
    found = columns.get("found")
    payload: dict[str, Any] = {
        **metrics,
        "units": units,
        "body_length": length,
        "body_length_unit": units,
        "body_length_source": source,
        "track": str(track_csv),
        "frames": int(t.size),
        "frames_found": int(np.nansum(found)) if found is not None else int(np.isfinite(x).sum()),
    }
    if note:
        payload["metrics_note"] = note
    series = [_series("tracked mid-body", t, x, y, heading)]
    with atomic_output_dir(out, command="analyze", inputs=(track_csv,), overwrite=overwrite) as staging:
        write_json(staging / "metrics.json", payload)
        tank = read_tank_size(track_csv) or (None, None)  # drawn only for a tank-corners calibration
        save_figure(
            figure_trajectories(
                series, tank_length_m=tank[0], tank_width_m=tank[1], units=units, title=title
            ),
            staging / "trajectory.png",
        )
        save_figure(figure_headings(series, title=title), staging / "heading.png")
    print(f"wrote {out}: metrics.json, trajectory.png, heading.png", file=sys.stdout)


# ------------------------------------------------------------------------------------------------
# compare
# ------------------------------------------------------------------------------------------------
def compare_runs(model: dict[str, Any], measured: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Each metric of ``model`` and ``measured`` with its error (measured - model) and relative error.

    Returns
    -------
    dict
        ``{key: {"model": v, "measured": w, "error": w - v, "relative_error": (w - v) / |v|}}``; None
        where a value is missing or not finite (an infinite radius).
    """
    table: dict[str, dict[str, Any]] = {}
    for key in METRIC_KEYS:
        a, b = model.get(key), measured.get(key)
        ok = a is not None and b is not None and math.isfinite(a) and math.isfinite(b)
        err = (b - a) if ok else None
        rel = (err / abs(a)) if ok and a != 0 else None
        table[key] = {"model": a, "measured": b, "error": err, "relative_error": rel}
    return table


def _markdown(table: dict[str, dict[str, Any]], header: list[str]) -> str:
    def fmt(v: Any, pct: bool = False) -> str:
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return "-"
        return f"{100 * v:+.2f} %" if pct else f"{v:.4g}"

    lines = header + ["", "| metric | model | measured | error | relative error |", "|---|---|---|---|---|"]
    for key, row in table.items():
        lines.append(
            f"| {key} | {fmt(row['model'])} | {fmt(row['measured'])} | {fmt(row['error'])} | "
            f"{fmt(row['relative_error'], pct=True)} |"
        )
    return "\n".join(lines) + "\n"


@app.command("compare")
def compare_command(
    run_dir: Annotated[Path, typer.Argument(help="Simulated run directory (trajectory.csv, run.json).")],
    track_dir: Annotated[Path, typer.Argument(help="Track directory (track.csv) or the track.csv itself.")],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output directory (created; never replaces what thunnus did not write).")
    ],
    time_offset: Annotated[
        float,
        typer.Option("--time-offset", help="Seconds added to the track's t to align it with the run's."),
    ] = 0.0,
    reference: Annotated[
        str,
        typer.Option(
            "--reference",
            help="Model point compared with the tracked mid-body: mid (the body point at half "
            "the length, rigid-body) or cg (the centre of mass).",
        ),
    ] = "mid",
    body_length: Annotated[
        float | None,
        typer.Option(
            "--body-length", help="Body length for the track's metrics in metres (default: the run's)."
        ),
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace OUT if it holds a previous thunnus output.")
    ] = False,
) -> None:
    """Compare a simulated run with a tracked one: figures, metrics and each metric's error."""
    from thunnus.io import atomic_output_dir, atomic_write_text, check_output_dir, read_run_dir, write_json
    from thunnus.plotting import figure_headings, figure_trajectories, save_figure

    check_output_dir(out, inputs=(run_dir, track_dir), overwrite=overwrite)
    if reference not in ("mid", "cg"):
        raise ParameterError(f"--reference: must be mid or cg, got {reference!r}")
    if not math.isfinite(time_offset):
        raise ParameterError(f"--time-offset: must be a finite number of seconds, got {time_offset!r}")
    if body_length is not None and not (math.isfinite(body_length) and body_length > 0):
        raise ParameterError(f"--body-length: must be a positive length in metres, got {body_length!r}")
    run = read_run_dir(run_dir)
    columns, units = read_track_csv(track_dir)
    if units != "m":
        raise ParameterError(
            f"{track_dir}: the track is in pixels; compare needs a calibrated track "
            "(track it with --tank-corners or --px-per-m)"
        )
    length = float(run.body_length_m)
    psi = np.asarray(run.psi, float)
    mx, my = np.asarray(run.x, float), np.asarray(run.y, float)
    if reference == "mid":
        back = 0.5 * length - float(run.cg_from_nose_m)
        mx = mx - back * np.cos(psi)
        my = my - back * np.sin(psi)
    t_track = columns["t"] + time_offset
    t0 = max(float(run.t[0]), float(np.nanmin(t_track)))
    t1 = min(float(run.t[-1]), float(np.nanmax(t_track)))
    if not t1 > t0:
        raise ParameterError(
            f"{track_dir}: the track's times ({np.nanmin(t_track):g}..{np.nanmax(t_track):g} s) "
            f"do not overlap the run's ({run.t[0]:g}..{run.t[-1]:g} s); use --time-offset"
        )
    from thunnus.metrics import maneuver_metrics

    model = maneuver_metrics(run.t, mx, my, psi, body_length_m=length, t_start=t0, t_end=t1).to_dict()
    track_length = length if body_length is None else float(body_length)
    measured, note = _metrics_window(
        t_track, columns["mid_x"], columns["mid_y"], columns["heading"], track_length, t0, t1
    )
    table = compare_runs(model, measured)
    payload = {
        "run": str(run_dir),
        "track": str(track_dir),
        "reference": reference,
        "window_s": [t0, t1],
        "time_offset_s": time_offset,
        "body_length_m": {"model": length, "track": track_length},
        "metrics": table,
    }
    if note:
        payload["metrics_note"] = note
    header = [
        "# Model versus measurement",
        "",
        f"- run: `{run_dir}`",
        f"- track: `{track_dir}` (time offset {time_offset:g} s)",
        f"- window: {t0:.3f} s to {t1:.3f} s; model point: {reference}; body length {length:g} m",
        "- error = measured - model; relative error = error / |model|",
    ]
    series = [
        _series("model", run.t, mx, my, psi, "-"),
        _series("measured", t_track, columns["mid_x"], columns["mid_y"], columns["heading"], "--"),
    ]
    with atomic_output_dir(out, command="compare", inputs=(run_dir, track_dir), overwrite=overwrite) as staging:
        write_json(staging / "comparison.json", payload)
        atomic_write_text(staging / "comparison.md", _markdown(table, header))
        save_figure(figure_trajectories(series, title="model vs measured"), staging / "trajectories.png")
        save_figure(figure_headings(series, title="model vs measured"), staging / "heading.png")
    rel = table["turning_radius_BL"]["relative_error"]
    print(
        f"wrote {out}: comparison.json, comparison.md, trajectories.png, heading.png"
        + (f"; turning radius error {100 * rel:+.2f} %" if rel is not None else ""),
        file=sys.stdout,
    )


def _metrics_window(
    t: np.ndarray, x: np.ndarray, y: np.ndarray, heading: np.ndarray, length: float, t0: float, t1: float
) -> tuple[dict[str, Any], str | None]:
    from thunnus.metrics import maneuver_metrics

    try:
        return maneuver_metrics(t, x, y, heading, body_length_m=length, t_start=t0, t_end=t1).to_dict(), None
    except ParameterError as exc:
        return {key: None for key in METRIC_KEYS}, str(exc)
