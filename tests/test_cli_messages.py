"""The CLI's messages print user data literally, name the flags, and stay on one line.

The console is made a colour terminal here (``make_console(force_terminal=True)``), as a user's
is: there rich would turn markup in a message into styles and hyperlinks. The text is compared
with its colour codes (SGR, ``ESC [ ... m``) removed; any other escape sequence is a failure.
"""

from __future__ import annotations

import re
import sys

import pytest

from afford import cli
from afford.cli import literal, main, make_console
from afford.commands.flags import named_as_flags
from afford.errors import MAX_SHOWN, InputError, shorten

SGR = re.compile(r"\x1b\[[0-9;]*m")
HYPERLINK = "\x1b]8;"


@pytest.fixture
def terminal(monkeypatch):
    """The CLI's console as a colour terminal, wide enough for no wrapping."""
    monkeypatch.setattr(
        cli, "console", make_console(force_terminal=True, color_system="truecolor", width=400)
    )


def one_error_line(capsys) -> str:
    """stderr's single line, colour codes removed; fails on anything else in it."""
    err = capsys.readouterr().err
    assert HYPERLINK not in err and "Traceback" not in err
    plain = SGR.sub("", err)
    assert "\x1b" not in plain, repr(err)
    lines = plain.splitlines()
    assert len(lines) == 1, plain
    return lines[0]


def test_markup_in_a_path_prints_literally(terminal, tmp_path, capsys):
    # Folders "a[", "x]", "[link=http:", "e]x[" and the file "link].json".
    scene = tmp_path / "a[/x]/[link=http:/e]x[/link].json"
    scene.parent.mkdir(parents=True)
    scene.write_bytes(b"\xff\xfe not a scene")
    assert main(["simulate", str(scene)]) == 2
    line = one_error_line(capsys)
    assert line.startswith("error: SCENE: cannot read: ")
    assert line.endswith(f"(got {str(scene)!r})")


def test_a_missing_path_with_markup_prints_literally(terminal, tmp_path, capsys):
    scene = tmp_path / "nope[/x][red]red[/red].json"
    assert main(["scan", str(scene), "--out", str(tmp_path / "r.npy")]) == 2
    assert one_error_line(capsys) == f"error: SCENE: no such file (got {str(scene)!r})"


def test_a_hyperlink_in_a_scene_file_is_not_sent_to_the_terminal(terminal, tmp_path, capsys):
    scene = tmp_path / "link.json"
    scene.write_text('{"objects": [{"kind": "[link=http://e]x[/link]", "center": [1, 0]}]}')
    assert main(["simulate", str(scene)]) == 2
    assert one_error_line(capsys) == (
        "error: SCENE objects[0]: unknown kind; expected one of box, sphere, cylinder, ramp, gap, "
        "hanging_box, table, chair (got {'kind': '[link=http://e]x[/link]', 'center': [1, 0]})"
    )


def test_emoji_codes_in_a_path_stay_text(terminal, tmp_path, capsys):
    scene = tmp_path / ":smile:.json"
    assert main(["simulate", str(scene)]) == 2
    assert one_error_line(capsys).endswith(f"(got {str(scene)!r})")


@pytest.mark.parametrize(
    ("error", "line"),
    [
        (
            InputError("values", [float("nan"), 1.0], "every element must be finite"),
            "error: values: every element must be finite (got [nan, 1.0])",
        ),
        (
            InputError("--backend", "ray", "needs Ray: pip install 'afford[ray]'"),
            "error: --backend: needs Ray: pip install 'afford[ray]' (got 'ray')",
        ),
        (
            InputError("scene", "a\nb\x1b]8;;http://e\x1b\\x", "no such file"),
            r"error: scene: no such file (got 'a\nb\x1b]8;;http://e\x1b\\x')",
        ),
        (
            InputError("a [bold]field[/bold]", 1, "reason [/x] with\na newline"),
            r"error: a [bold]field[/bold]: reason [/x] with\na newline (got 1)",
        ),
    ],
    ids=["NaN in a list", "the ray hint", "control characters", "markup in field and reason"],
)
def test_input_errors_print_exactly_their_text(terminal, monkeypatch, capsys, error, line):
    import afford.commands.learning as learning

    def refuse(*args, **kwargs):
        raise error

    monkeypatch.setattr(learning, "evaluate_command", refuse)
    assert main(["evaluate", "model.npz", "data.zarr"]) == 2
    assert one_error_line(capsys) == line


def test_the_ray_hint_end_to_end(monkeypatch, tmp_path, capsys):
    # Not on a terminal: there the (transient) progress bar would draw before the check.
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    out = tmp_path / "d.zarr"
    argv = ["explore", "--sampler", "clutter", "--episodes", "2", "--out", str(out)]
    assert main([*argv, "--backend", "ray"]) == 2
    assert "needs Ray: pip install 'afford[ray]'" in one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_internal_errors_print_literally_too(terminal, monkeypatch, capsys):
    import afford.commands.learning as learning

    def crash(*args, **kwargs):
        raise RuntimeError("broken [/x] here")

    monkeypatch.setattr(learning, "evaluate_command", crash)
    assert main(["evaluate", "model.npz", "data.zarr"]) == 1
    assert one_error_line(capsys) == "internal error: RuntimeError: broken [/x] here"


def test_a_value_typer_cannot_convert_is_named(terminal, capsys):
    assert main(["explore", "--sampler", "clutter", "--episodes", "2.5", "--out", "x"]) == 2
    line = one_error_line(capsys)
    assert line.startswith("error: Invalid value for '--episodes': ")
    assert line.endswith("(got '2.5')")


def test_bare_afford_prints_help_only(capsys):
    assert main([]) == 2  # click's convention for no_args_is_help
    captured = capsys.readouterr()
    assert "Usage: " in captured.out + captured.err
    assert "error" not in captured.err
    assert "Commands" in captured.out + captured.err


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (["demo", "--scenes", "-1"], "error: --scenes: must be an integer in 0..100 (got -1)"),
        (
            ["scene", "--sampler", "cubes", "--out", "s.json"],
            "error: --sampler: unknown sampler; expected one of clutter, hanging, ramp, "
            "ramp-ascent, gap, simple, furniture, office, office-ahead (got 'cubes')",
        ),
        (
            ["scene", "--sampler", "clutter", "--out", "s.json", "--seed", "-2"],
            "error: --seed: must be >= 0 (got -2)",
        ),
        (
            ["scene", "--sampler", "clutter", "--out", "s.json", "--param", "x_range_m=2,1"],
            "error: --param x_range_m: low must not exceed high (got (2.0, 1.0))",
        ),
        (
            ["explore", "--sampler", "cubes", "--episodes", "2", "--out", "d.zarr"],
            "error: --sampler: must be one of clutter, hanging, ramp, ramp-ascent, gap, simple, "
            "furniture, office, office-ahead (got 'cubes')",
        ),
        (
            ["learn", "d.zarr", "--out", "m.npz", "--features", "0"],
            "error: --features: must be > 0 (got 0)",
        ),
    ],
    ids=["demo --scenes", "scene --sampler", "scene --seed", "scene --param", "explore", "learn"],
)
def test_messages_name_the_flag_the_user_typed(tmp_path, monkeypatch, capsys, argv, line):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert one_error_line(capsys) == line
    assert list(tmp_path.iterdir()) == []


def test_named_as_flags_keeps_the_rest_of_the_path_and_leaves_others_alone():
    flags = {"n_scenes": "--scenes", "params": "--param"}
    for field, renamed in [
        ("n_scenes", "--scenes"),
        ("--n-scenes", "--scenes"),
        ("params.types[1]", "--param types[1]"),
        ("objects[0].size", "objects[0].size"),
    ]:
        with pytest.raises(InputError) as caught, named_as_flags(flags):
            raise InputError(field, 3, "bad")
        assert str(caught.value) == f"{renamed}: bad (got 3)"

    class Special(InputError):
        pass

    with pytest.raises(Special), named_as_flags(flags):
        raise Special("n_scenes", 3, "bad")


def test_long_values_keep_both_ends():
    path = "/very/long" * 40 + "/the-file-name.json"
    message = str(InputError("scene", path, "no such file"))
    assert message.endswith("/the-file-name.json')") and "..." in message
    assert len(shorten(repr(path))) == MAX_SHOWN
    assert shorten("short") == "short"


def test_literal_escapes_control_characters_only():
    assert literal("é [b] ok\t\n\x1b\x7f") == r"é [b] ok\t\n\x1b\x7f"
