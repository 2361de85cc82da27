"""The ``thunnus`` command line: parse, call the library, report errors. No physics here."""

from __future__ import annotations

import importlib
import sys

import typer

from thunnus.errors import ThunnusError

app = typer.Typer(
    name="thunnus",
    help="Model, simulate and measure compliant-body robotic fish.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Modules whose import registers further commands on ``app`` (video edge commands).
_COMMAND_MODULES = ("thunnus.video.render_cli", "thunnus.video.track_cli")


def _register_command_modules() -> None:
    for name in _COMMAND_MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise


def main(argv: list[str] | None = None) -> int:
    """Run the command line; user errors print one line to stderr and exit with status 2."""
    _register_command_modules()
    try:
        app(args=argv, standalone_mode=False)
    except ThunnusError as exc:
        print(f"thunnus: error: {exc}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return int(exc.exit_code or 0)
    except typer.Abort:
        print("thunnus: aborted", file=sys.stderr)
        return 130
    except Exception as exc:  # click usage errors
        import click

        if isinstance(exc, click.exceptions.ClickException):
            exc.show()
            return 2
        raise
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
