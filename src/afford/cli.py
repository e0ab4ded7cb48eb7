"""The ``afford`` command line: thin wrappers that parse, call one library function and print.

Exit status: 0 on success, 2 on bad input (one line naming the field and the value), 1 on an
internal error.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import typer
from rich.console import Console

from afford.commands import (
    data,
    demo,
    experiments,
    learning,
    live,
    navigation,
    perception,
    sensor_cli,
    sensors,
    sim,
)
from afford.commands.messages import is_click, literal, usage_message
from afford.commands.options import JsonFlag
from afford.errors import InputError

app = typer.Typer(
    name="afford",
    help="Learn and perceive traversability affordances in 3D range images (Ugur & Sahin 2010).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def make_console(**options: Any) -> Console:
    """The CLI's rich console on stderr (``options``: more of :class:`rich.console.Console`'s).

    Markup, emoji codes and highlighting are off: every message carries user data (paths,
    values) that must print literally; styles are applied to :class:`rich.text.Text` pieces.
    """
    return Console(stderr=True, markup=False, emoji=False, highlight=False, **options)


console = make_console()


def emit(result: Any, as_json: bool, render) -> None:
    """Print ``result`` as JSON or through ``render`` (a function printing it for people)."""
    if as_json:
        sys.stdout.write(json.dumps(result, indent=2) + "\n")
    else:
        render(result)


@app.callback()
def _root() -> None:
    """Learn and perceive traversability affordances in 3D range images (Ugur & Sahin 2010)."""


@app.command()
def version(as_json: JsonFlag = False) -> None:
    """Print the versions of afford and of the packages that change results."""
    from afford import versions

    emit(versions(), as_json, lambda v: [print(f"{k} {x}") for k, x in v.items()])


def progress_bar(total_label: str = "working"):
    """A rich progress bar on the CLI's console and its ``progress(done, total, message)``."""
    from afford.commands.progress import progress_bar as make_bar

    return make_bar(console, total_label)


# Each command group is one module of afford.commands: its flags, help and glue, added here.
for group in (
    sim,  # afford scene, simulate, scan
    data,  # afford info, explore
    learning,  # afford learn, evaluate
    perception,  # afford features
    sensors,  # afford predict, convert (real sensor data)
    live,  # afford live: a ROS 2 node (Cyclone DDS, the live extra)
    demo,  # afford demo
    experiments,  # afford experiment, reproduce
    navigation,  # afford navigate
    sensor_cli,  # the afford sensor group
):
    group.register(app, emit=emit, progress_bar=progress_bar, console=console)

#: The order of ``afford --help``'s commands (a group's commands need not be together there).
COMMAND_ORDER = (
    "version",
    "scene",
    "simulate",
    "info",
    "learn",
    "evaluate",
    "features",
    "scan",
    "explore",
    "predict",
    "convert",
    "live",
    "demo",
    "experiment",
    "navigate",
    "reproduce",
)
app.registered_commands.sort(
    key=lambda command: COMMAND_ORDER.index(command.name or command.callback.__name__)
)


def print_error(label: str, message: str) -> None:
    """Print one line ``label: message`` on stderr, ``message`` exactly as given (no markup)."""
    from rich.text import Text

    console.print(Text.assemble((f"{label}:", "red"), " ", literal(message)), soft_wrap=True)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app, mapping bad input to exit 2 and internal errors to exit 1."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        # Without standalone mode typer *returns* the code of an Exit (Ctrl-C gives 130).
        code = app(args=argv, standalone_mode=False)
    except InputError as error:
        from afford.commands.flags import command_of, typed_field

        # Named as the user typed it (MODEL, --model, DATA), whatever the library calls it.
        field = typed_field(error.field, command_of(argv))
        print_error("error", str(InputError(field, error.value, error.reason)))
        return 2
    except (typer.Exit, SystemExit) as done:
        code = getattr(done, "exit_code", getattr(done, "code", 0))
        return int(code or 0)
    except Exception as error:  # noqa: BLE001 - the CLI's last line of defence
        if is_click(error, "NoArgsIsHelpError"):
            # A bare ``afford``: the help is the whole answer (typer has printed it already
            # when it renders help with rich; click puts it in the message), exit 2 as click's.
            if error.format_message().strip():
                sys.stderr.write(error.format_message() + "\n")
            return 2
        if is_click(error, "ClickException"):
            # Usage errors (unknown option, bad type) are bad input: one line, exit 2.
            print_error("error", usage_message(error))
            return 2
        if is_click(error, "Abort"):
            console.print("aborted")
            return 130
        print_error("internal error", f"{type(error).__name__}: {error}")
        return 1
    return code if isinstance(code, int) and not isinstance(code, bool) else 0


if __name__ == "__main__":
    raise SystemExit(main())
