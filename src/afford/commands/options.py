"""The option types and help texts that several commands share (``--json``, ``--sensor``)."""

from __future__ import annotations

from typing import Annotated

import typer

__all__ = ["JsonFlag", "JsonOption", "SENSOR_HELP"]

#: ``--json``: print the result as JSON on stdout instead of the text for people.
JsonFlag = Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")]
JsonOption = JsonFlag

#: The help of ``--sensor NAME|FILE``: a preset of :mod:`afford.sensors` or a sensor JSON file.
SENSOR_HELP = "Sensor: a preset (afford sensor list) or a sensor JSON file (default: kurt3d)."
