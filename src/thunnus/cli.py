"""The ``thunnus`` command line: parse, call the library, report errors. No physics here."""

from __future__ import annotations

import contextlib
import importlib
import sys
from pathlib import Path
from typing import Annotated

import typer

from thunnus.console import Doubt, report_outcome
from thunnus.errors import ThunnusError

app = typer.Typer(
    name="thunnus",
    help="Model, simulate and measure compliant-body robotic fish.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: rich markup would eat the units in brackets, e.g. [m/s]
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _show_version(value: bool) -> None:
    if value:
        from thunnus import __version__

        typer.echo(f"thunnus {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_show_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """Model, simulate and measure compliant-body robotic fish."""

SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a parameter: KEY=VALUE (repeatable), e.g. --set k=3.6."),
]
ParamsOption = Annotated[
    Path | None, typer.Option("--params", help="A parameter TOML file overriding the shipped defaults."),
]
ModelOption = Annotated[
    str | None, typer.Option("--model", help="Maneuvering model: consistent or paper (default: the scenario's "
                             "[model] name, else consistent; docs/model.md)."),
]
OverwriteOption = Annotated[
    bool, typer.Option("--overwrite", help="Replace the output if it is a previous thunnus output.")
]


@contextlib.contextmanager
def _naming(path: Path):
    """Errors of the work done on an input file (a simulation that diverges, a run too short to measure)
    name that file first, as errors of reading it do: ``FILE: message``."""
    try:
        yield
    except ThunnusError as exc:
        if str(exc).startswith((str(path), "--")):  # already named, or about an option, not the file
            raise
        raise type(exc)(f"{path}: {exc}") from None


def _with_model(scenario, model: str | None):
    """The scenario with ``--model`` applied (ScenarioError for an unknown name, naming the option)."""
    from thunnus.errors import ScenarioError

    if model is None:
        return scenario
    try:
        return scenario.with_overrides(model=model)
    except ScenarioError as exc:
        raise ScenarioError(f"--model: {exc}") from None


def _parameters(params_file: Path | None, assignments: list[str] | None):
    from thunnus.io import read_parameters
    from thunnus.parameters import default_parameters, parse_assignments, with_overrides

    params = read_parameters(params_file) if params_file else default_parameters()
    if assignments:
        params = with_overrides(params, parse_assignments(assignments), origin="--set")
    return params


def scenario_and_parameters(scenario_file: Path, params_file: Path | None = None,
                            assignments: list[str] | None = None, model: str | None = None):
    """A scenario file's scenario and the parameters it runs with.

    Precedence, lowest first: the shipped defaults, ``--params``, the file's ``[parameters]``,
    ``--set``. ``--model`` replaces the file's ``[model] name``.
    """
    from thunnus.io import read_scenario
    from thunnus.parameters import parse_assignments, with_overrides

    scenario, params = read_scenario(scenario_file, _parameters(params_file, None))
    if assignments:
        params = with_overrides(params, parse_assignments(assignments), origin="--set")
    return _with_model(scenario, model), params


def load_run(source: Path, params_file: Path | None = None, assignments: list[str] | None = None,
             model: str | None = None):
    """A run for a command: a run directory is read, a scenario ``.toml`` file is simulated.

    Returns ``(result, parameters)``; for a run directory the parameters are the defaults with
    ``--params`` and ``--set`` applied.

    Raises
    ------
    InputFileError
        The path does not exist or is neither a directory nor a ``.toml`` file (or cannot be read).
    ScenarioError, ParameterError, SimulationError
        From reading or simulating the scenario.
    """
    import os

    from thunnus.errors import InputFileError
    from thunnus.tables import check_input_file

    try:
        os.stat(source)
    except FileNotFoundError:
        raise InputFileError(f"{source}: no such file or directory") from None
    except OSError:
        pass  # a link loop, a name too long: check_input_file says which
    if os.path.isdir(source):
        from thunnus.io import read_run_dir

        if model is not None:
            raise InputFileError(f"{source}: --model applies to a scenario file; a run directory is "
                                 "already simulated")
        return read_run_dir(source), _parameters(params_file, assignments)
    check_input_file(source)
    if source.suffix.lower() != ".toml":
        raise InputFileError(f"{source}: expected a scenario .toml file or a run directory")
    from thunnus.progress import progress_bar
    from thunnus.simulation import simulate

    scenario, params = scenario_and_parameters(source, params_file, assignments, model)
    with progress_bar("simulating"), _naming(source):
        return simulate(scenario, params), params


def _control_figures(scenario, result) -> dict:
    """Closed-loop figures for metrics.json: heading step response or cross-track errors."""
    import math

    import numpy as np

    from thunnus.control import cross_track_errors, heading_step_info
    from thunnus.scenarios import ScenarioKind

    if scenario.kind is ScenarioKind.HEADING:
        from thunnus.errors import ScenarioError

        try:
            return {"heading_step": heading_step_info(result.t, result.psi, math.radians(scenario.heading_deg))}
        except ScenarioError:  # the reference is the initial heading: a course held, no step to measure
            return {"heading_step": None}
    if scenario.kind is ScenarioKind.WAYPOINTS:
        e = cross_track_errors(result.x, result.y, scenario.controller(None).guidance)
        return {"cross_track_error_rms_m": float(np.sqrt(np.mean(e**2))),
                "cross_track_error_max_m": float(np.max(np.abs(e)))}
    return {}


@app.command("simulate")
def simulate_command(
    scenario_file: Annotated[Path, typer.Argument(help="Scenario TOML ([scenario], [initial], [parameters]).")],
    out: Annotated[Path, typer.Option("--out", help="Output directory (created; never replaces what thunnus "
                                                    "did not write).")],
    params_file: ParamsOption = None,
    assignments: SetOption = None,
    plots: Annotated[bool, typer.Option(help="Write PNG plots.")] = True,
    model: ModelOption = None,
    overwrite: OverwriteOption = False,
) -> None:
    """Simulate a scenario: trajectory.csv, metrics.json, run.json and PNG plots in OUT.

    trajectory.csv columns: t_s [s], x_m, y_m [m, tank frame], psi_rad [rad], u_m_per_s, v_m_per_s [m/s],
    r_rad_per_s [rad/s], tail_angle_rad [rad], tail_amplitude_m [m] (in force), tail_command_rad [rad], phase.
    The summary gives distance [m], speed [BL/s], turning rate [deg/s] and radius [BL], and warns when the
    robot leaves the tank (tank_length x tank_width of the parameter set [m]) and when the gait that plays
    the run saturates the servo (servo_max_angle; the consistent model plays the clipped beat, the paper
    model does not).
    """
    from thunnus.gaits import pulse_schedule, servo_saturation_warning
    from thunnus.io import atomic_output_dir, write_json, write_run_dir
    from thunnus.progress import progress_bar
    from thunnus.reproduce import measure, measure_polyfit, with_polyfit
    from thunnus.simulation import simulate
    from thunnus.tank import run_tank_check

    inputs = (scenario_file, params_file)
    figures = contextlib.ExitStack()
    if plots:  # matplotlib is imported in a second process while this one simulates
        from thunnus.figure_worker import FigureWorker

        worker = figures.enter_context(FigureWorker())
    with figures, atomic_output_dir(out, command="simulate", inputs=inputs, overwrite=overwrite) as staging:
        scenario, params = scenario_and_parameters(scenario_file, params_file, assignments, model)
        with progress_bar("simulating"), _naming(scenario_file):
            result = simulate(scenario, params)
            metrics = measure(result, scenario)
        tank = run_tank_check(result, params)
        servo = pulse_schedule(result, params).saturation
        doubts = ([] if tank.inside else [(f"the robot {tank.message()}", "leaves the tank")]) + (
            [(servo_saturation_warning(servo, scenario.model), "servo saturated")] if servo.saturated else [])
        warnings = [text for text, _ in doubts]
        write_run_dir(result, staging)
        write_json(staging / "metrics.json", {**with_polyfit(metrics, measure_polyfit(result, scenario)),
                                              "model": scenario.model, "units": "m",
                                              "body_length_m": params.body_length,
                                              "window_s": list(scenario.metrics_window()),
                                              **_control_figures(scenario, result),
                                              "tank": tank.to_dict(), "servo_saturation": servo.to_dict(),
                                              "warnings": warnings})
        if plots:
            from thunnus.plotting import series_from_result

            series = [series_from_result(result, scenario.name)]
            worker.draw([("figure_trajectories", (series,), {"title": scenario.name}, staging / "trajectory.png"),
                         ("figure_headings", (series,), {"title": scenario.name}, staging / "heading.png")])
    report_outcome(f"wrote {out}: distance {metrics.distance_m:.3f} m, speed {metrics.speed_BL_per_s:.3f} BL/s, "
                   f"turning rate {metrics.average_turning_rate_deg_per_s:.2f} deg/s, "
                   f"radius {metrics.turning_radius_BL:.3g} BL",
                   [Doubt(f"{scenario_file}: {text}", tag) for text, tag in doubts])


@app.command("reproduce")
def reproduce_command(
    out: Annotated[Path, typer.Option("--out", help="Output directory for the report.")] = Path(
        "reports/reproduction"),
    params_file: ParamsOption = None,
    assignments: SetOption = None,
    paper_results: Annotated[Path | None, typer.Option(
        "--paper-results", help="A paper results JSON to compare with (default: the copy shipped in the "
        "package).")] = None,
    model: Annotated[str, typer.Option("--model", help="Model whose runs and figures are written: paper or "
                                       "consistent; the table always compares both.")] = "paper",
    overwrite: OverwriteOption = False,
) -> None:
    """Run the paper's experiments and write summary.json, the figures and report.md.

    Compares steady speed [BL/s], turning rates [deg/s] and turning radii [BL] with the paper's model and
    measurements.
    """
    from thunnus.io import check_output_dir
    from thunnus.models import MODEL_NAMES, model_code
    from thunnus.report import load_paper_results, servo_warning, tank_warning, write_reproduction
    from thunnus.reproduce import reproduce_paper

    model_code(model)  # an unknown name fails before any work
    inputs = (params_file, paper_results)
    check_output_dir(out, inputs=inputs, overwrite=overwrite)
    from thunnus.progress import progress_bar

    params = _parameters(params_file, assignments)
    paper = load_paper_results(paper_results)
    with progress_bar("simulating the paper's experiments") as update:
        rep = reproduce_paper(params, model=model, progress=update)
    with progress_bar("simulating the other model"):
        others = tuple(reproduce_paper(params, model=name) for name in MODEL_NAMES if name != model)
    with progress_bar("writing the report"):
        write_reproduction(rep, out, paper, others, inputs=inputs, overwrite=overwrite)
    c = rep.coasted_metrics
    typer.echo(f"{model} model: steady speed {rep.steady_speed_BL_per_s:.3f} BL/s; coasted turn "
               f"{c.average_turning_rate_deg_per_s:.2f} deg/s, radius {c.turning_radius_BL:.3f} BL")
    doubts = [Doubt(line, tag) for line, tag in ((tank_warning(rep), "runs leave the tank"),
                                                 (servo_warning(rep), "servo saturated")) if line]
    report_outcome(f"report: {out / 'report.md'}", doubts)


#: The strip theory's keys that ``thunnus hydro`` takes from its options, and those options.
_HYDRO_OPTIONS = (("rho", "--rho"), ("strip_end_m", "--strip-end"), ("cg_from_nose_m", "--cg-from-nose"))


@contextlib.contextmanager
def _options_named(options):
    """An error about a key the command line gave as an option names the option, not the core's key,
    and not the input file (``--rho: must be ...``); ``options`` pairs ``(key, option)``."""
    from thunnus.errors import ParameterError

    try:
        yield
    except ParameterError as exc:
        message = str(exc)
        for key, option in options:
            lead = f"strip theory: {key} "
            if message.startswith(lead):
                raise ParameterError(f"{option}: {message[len(lead):]}") from None
        raise


@app.command("hydro")
def hydro_command(
    outline: Annotated[Path | None, typer.Option("--outline", help="Outline CSV: x_m, depth_m, width_m.")] = None,
    cg_from_nose: Annotated[float | None, typer.Option("--cg-from-nose", help="Centre of mass from the nose [m].")]
    = None,
    rho: Annotated[float, typer.Option("--rho", help="Water density [kg/m^3].")] = 1000.0,
    strip_end: Annotated[float | None, typer.Option(
        "--strip-end", help="End the added-mass strips here [m from the nose], e.g. at the caudal peduncle "
        "(0.85 L reproduces Table I; see docs/hydro-geometry.md). Default: the whole outline.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Also write the values to this JSON file.")] = None,
    overwrite: OverwriteOption = False,
) -> None:
    """Added mass (strip theory), volume and areas of a body outline (default: the shipped robot's).

    Prints m11_kg, m22_kg [kg], m26_kg_m [kg m], m66_kg_m2 [kg m^2], volume_m3 [m^3] and areas [m^2].
    """
    import json

    from thunnus.hydro.outline import default_body_outline
    from thunnus.hydro.strip_theory import derive_hydrodynamics
    from thunnus.io import atomic_output_file, check_output_file, json_ready, read_body_outline, write_json
    from thunnus.parameters import default_parameters

    if out is not None:
        check_output_file(out, inputs=(outline,), overwrite=overwrite)
    import numpy as np

    body = read_body_outline(outline) if outline else default_body_outline()
    cg = default_parameters().cg_from_nose if cg_from_nose is None else cg_from_nose
    # an outline of absurd sizes (1e300 m) overflows: the strip theory's own checks refuse the result in
    # one line, NumPy's overflow warnings would add lines of their own
    with np.errstate(over="ignore", invalid="ignore"), (_naming(outline) if outline else contextlib.nullcontext()):
        with _options_named(_HYDRO_OPTIONS if cg_from_nose is not None else _HYDRO_OPTIONS[:2]):
            values = derive_hydrodynamics(body, cg, rho=rho, strip_end_m=strip_end).to_dict()
    if out is not None:
        with atomic_output_file(out, inputs=(outline,), overwrite=overwrite) as staged:
            write_json(staged, {**values, "outline": str(outline) if outline else "shipped body outline",
                                "cg_from_nose_m": cg, "rho_kg_per_m3": rho, "strip_end_m": strip_end})
    if as_json:
        typer.echo(json.dumps(json_ready(values), indent=2))
    else:
        for key, value in values.items():
            typer.echo(f"{key:24s} {value:.6g}")


@app.command("gait")
def gait_command(
    source: Annotated[Path, typer.Argument(help="A scenario TOML (simulated first) or a run directory.")],
    out: Annotated[Path, typer.Option("--out", help="Pulse table CSV: t_s, servo_angle_deg, pulse_us.")],
    c_header: Annotated[Path | None, typer.Option("--c-header", help="Also write the table as a C header.")]
    = None,
    params_file: ParamsOption = None,
    assignments: SetOption = None,
    model: ModelOption = None,
    overwrite: OverwriteOption = False,
) -> None:
    """The servo PWM pulses the robot's microcontroller plays for a scenario or a simulated run.

    One pulse per PWM frame: t_s [s], servo_angle_deg [deg], pulse_us [us]; warns when the servo saturates.
    """
    from thunnus.gaits import pulse_schedule, to_c_header
    from thunnus.io import atomic_output_files, atomic_write_text, write_table

    paths = [out] + ([c_header] if c_header is not None else [])
    options = ["--out", "--c-header"][:len(paths)]
    with atomic_output_files(paths, inputs=(source, params_file), overwrite=overwrite, options=options) as staged:
        run, params = load_run(source, params_file, assignments, model)
        schedule = pulse_schedule(run, params)
        if c_header is not None:
            atomic_write_text(staged[1], to_c_header(schedule))
        write_table(staged[0], {"t_s": schedule.t, "servo_angle_deg": schedule.servo_angle_deg,
                                "pulse_us": schedule.pulse_us},
                    {"description": "servo pulses, one per PWM frame (docs/data-formats.md)",
                     "columns": {"t_s": "start of the PWM frame [s]",
                                 "servo_angle_deg": "servo angle played, positive deflects the tail to starboard "
                                                    "[deg]",
                                 "pulse_us": "pulse width [us]"},
                     "frame_period_s": schedule.frame_period_s, "source": str(source),
                     "servo_saturation": schedule.saturation.to_dict(),
                     "warnings": [schedule.saturation.message()] if schedule.saturation.saturated else []})
    sat = schedule.saturation
    report_outcome(f"wrote {out}: {schedule.pulse_us.size} frames of {schedule.frame_period_s * 1e3:g} ms, "
                   f"pulses {schedule.pulse_us.min()} to {schedule.pulse_us.max()} us",
                   [Doubt(f"{source}: {sat.message()}", f"servo saturated in {sat.frames} frames")]
                   if sat.saturated else [])


@app.command("parameters")
def parameters_command(
    params_file: ParamsOption = None,
    assignments: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    out: Annotated[Path | None, typer.Option(
        "--out", help="Also write the set as a parameter TOML file (usable with --params).")] = None,
    overwrite: OverwriteOption = False,
) -> None:
    """Show the parameter set in force (defaults, a TOML file, --set), with units and sources.

    Values are SI (lengths [m], masses [kg], inertias [kg m^2], frequencies [Hz]) or degrees where the key
    says so; each line shows its unit.
    """
    import json

    from thunnus.io import atomic_output_file, atomic_write_text
    from thunnus.parameters import parameter_info, parameters_toml

    with contextlib.ExitStack() as stack:
        staged = (stack.enter_context(atomic_output_file(out, inputs=(params_file,), overwrite=overwrite))
                  if out is not None else None)
        params = _parameters(params_file, assignments)
        if staged is not None:
            atomic_write_text(staged, parameters_toml(params))
    params = params.as_dict()
    info = {i.key: i for i in parameter_info()}
    if as_json:
        typer.echo(json.dumps(params, indent=2))
        return
    for key, value in params.items():
        i = info.get(key)
        typer.echo(f"{key:24s} {value:<12.6g} {i.unit if i else '':10s} {i.source if i else ''}")


# Modules whose import registers further commands on ``app`` (video edge commands), and the commands
# each registers: a command line imports only its own command's module.
_COMMAND_MODULES = {
    "thunnus.video.render_cli": ("render",),
    "thunnus.video.track_cli": ("track", "analyze", "compare"),
    "thunnus.sweep.cli": ("sweep",),
    "thunnus.fit_cli": ("fit",),
}


def _register_command_modules(names: tuple[str, ...] | None = None) -> None:
    """Import the command modules ``names`` (all of ``_COMMAND_MODULES`` if None); their import
    registers their commands."""
    for name in _COMMAND_MODULES if names is None else names:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise


def _command_modules_needed(argv: list[str] | None) -> tuple[str, ...] | None:
    """The command modules a command line needs: none when its first word is a command defined in this
    module (``thunnus simulate ...``), the one module that defines it for a command of another module
    (``thunnus sweep ...`` imports neither the fit nor video), and all of them (None) for help of the
    whole app or an unknown command (for the nearest-name hint).
    """
    args = sys.argv[1:] if argv is None else argv
    if not args or args[0].startswith("-"):
        return None
    if args[0] in {info.name for info in app.registered_commands}:
        return ()
    for module, commands in _COMMAND_MODULES.items():
        if args[0] in commands:
            return (module,)
    return None


def _click_exceptions():
    """The option parser's exception module: Typer vendors click from 0.2x on, older Typer uses click."""
    try:
        from typer._click import exceptions
    except ImportError:  # pragma: no cover - Typer with the external click
        from click import exceptions
    return exceptions


def _nearest(name: str, candidates: list[str]) -> str | None:
    import difflib

    prefixed = [c for c in candidates if c.startswith(name)]
    found = difflib.get_close_matches(name, prefixed or candidates, n=1, cutoff=0.0)
    return found[0] if found else None


def _usage_message(exc) -> str:
    """One line for a usage error: the command, the problem and, for an unknown name, the nearest valid one."""
    import re

    NoSuchOption = _click_exceptions().NoSuchOption
    ctx = exc.ctx
    path = ctx.command_path if ctx is not None else "thunnus"
    where = path.removeprefix("thunnus").strip()
    prefix = f"{where}: " if where else ""
    if isinstance(exc, NoSuchOption) and ctx is not None:
        names = sorted({opt for p in ctx.command.params for opt in (*p.opts, *p.secondary_opts)
                        if opt.startswith("--")} | {"--help"})
        near = _nearest(exc.option_name, names)
        hint = f"; the nearest is {near}" if near else ""
        return f"{prefix}no such option {exc.option_name}{hint} ('{path} -h' lists them)"
    text = " ".join(exc.format_message().split())
    unknown = re.match(r"No such command '(.+?)'", text)
    if unknown and ctx is not None and hasattr(ctx.command, "list_commands"):
        near = _nearest(unknown.group(1), ctx.command.list_commands(ctx))
        hint = f"; the nearest is {near}" if near else ""
        return f"{prefix}no such command {unknown.group(1)!r}{hint} ('{path} -h' lists them)"
    return f"{prefix}{text}"


def main(argv: list[str] | None = None) -> int:
    """Run the command line and return its exit status.

    User errors (:class:`~thunnus.errors.ThunnusError`) print one line to stderr and give status 2;
    so do usage errors (unknown command or option, with the nearest valid name; missing argument; a
    value of the wrong type). Ctrl-C prints one line and gives status 130.
    """
    errors = _click_exceptions()
    UsageError, NoArgsIsHelpError = errors.UsageError, getattr(errors, "NoArgsIsHelpError", ())

    needed = _command_modules_needed(argv)
    if needed != ():
        _register_command_modules(needed)
    try:
        code = app(args=argv, prog_name="thunnus", standalone_mode=False)
    except ThunnusError as exc:
        print(f"thunnus: error: {exc}", file=sys.stderr)
        return 2
    except NoArgsIsHelpError as exc:
        print(exc.ctx.get_help() if exc.ctx is not None else "thunnus -h", file=sys.stdout)
        return 2
    except UsageError as exc:
        print(f"thunnus: error: {_usage_message(exc)}", file=sys.stderr)
        return 2
    except (typer.Abort, KeyboardInterrupt):
        print("thunnus: interrupted; nothing was written", file=sys.stderr)
        return 130
    except SystemExit as exc:
        if exc.code is None:
            return 0
        return exc.code if isinstance(exc.code, int) else 1
    if code == 130:  # the parser turns Ctrl-C (KeyboardInterrupt) into exit status 130
        print("thunnus: interrupted; nothing was written", file=sys.stderr)
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
