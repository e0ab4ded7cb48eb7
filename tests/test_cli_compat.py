"""Every command and flag of afford 0.2.0 still exists, with the same defaults.

``tests/fixtures/v020/cli.json`` lists 0.2.0's commands with each parameter's name, spellings
and default, read from its typer app. New commands and new flags may be added; none may go.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.main import get_command

from afford.cli import app

OLD = json.loads((Path(__file__).parent / "fixtures" / "v020" / "cli.json").read_text())
NOW = get_command(app).commands


@pytest.mark.parametrize("command", sorted(OLD))
def test_command_of_020_keeps_its_flags_and_defaults(command):
    assert command in NOW, f"afford {command} is gone"
    params = {p.name: p for p in NOW[command].params}
    for old in OLD[command]:
        now = params.get(old["name"])
        assert now is not None, f"afford {command}: {old['opts'] or old['name']} is gone"
        assert set(old["opts"]) <= set(now.opts + now.secondary_opts), old["opts"]
        assert now.param_type_name == old["kind"]
        default = (
            now.default
            if isinstance(now.default, int | float | str | bool | None)
            else repr(now.default)
        )
        assert default == old["default"], f"afford {command} {old['opts']}: default changed"
