"""All outputs of a command checked together before any work (issue 27, cause D): two outputs at
one path, or one inside another, are refused whether they are files or folders (a bag's
``--png``), and nothing is written or left behind.

The CLI is walked: every command with more than one output option must be in
:data:`TWO_OUTPUTS` with a command line that puts two of them at one path.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import typer

from afford.cli import app, main
from afford.commands.outputs import check_outputs
from afford.errors import InputError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from _bag_writers import write_cloud_bag  # noqa: E402

#: The options that name an output file or folder.
OUTPUT_OPTIONS = frozenset({"--out", "--png", "--publish", "--render"})
SCENE = '{"objects": [{"kind": "box", "center": [0.7, 0.0], "size": [0.3, 0.4, 0.4]}]}'

#: Per command with several outputs: a command line with two of them at ``{same}``, and the
#: flag the refusal names.
TWO_OUTPUTS = {
    "scene": (("scene", "--sampler", "clutter", "--out", "{same}", "--png", "{same}"), "--png"),
    "scan": (("scan", "{in}/scene.json", "--out", "{same}", "--png", "{same}"), "--png"),
    "features": (("features", "{in}/range.npy", "--out", "{same}", "--png", "{same}"), "--png"),
    "predict": (("predict", "general", "{in}/range.npy", "--out", "{same}", "--png", "{same}"),)
    + ("--png",),
    "predict a bag": (
        ("predict", "general", "{in}/run.bag", "--topic", "/p", "--out", "{same}")
        + ("--png", "{same}"),
        "--png",
    ),
    "reproduce": (("reproduce", "--out", "{in}/folder", "--publish", "{in}/folder"), "--publish"),
}
#: Commands with several output options of which one is used at a time.
ONE_AT_A_TIME = {"experiment"}  # --render DIR rewrites DIR; --out is then not written


@pytest.fixture
def inputs(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    (folder / "scene.json").write_text(SCENE)
    np.save(folder / "range.npy", np.full((360, 360), 3.0, np.float32))
    (folder / "folder").mkdir()
    cloud = np.random.default_rng(1).normal(size=(40, 3)) + [2.0, 0.0, 0.0]
    write_cloud_bag(folder / "run", [cloud, cloud], storage="ros1", topic="/p")
    return folder


def snapshot(root: Path) -> dict[str, tuple[bool, int, int]]:
    return {
        str(p.relative_to(root)): (p.is_dir(), p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
    }


def output_options(command) -> set[str]:
    """The output options of a click command (boolean flags like navigate's --png are not)."""
    return {
        opt
        for param in command.params
        if not getattr(param, "is_flag", False)
        for opt in param.opts
        if opt in OUTPUT_OPTIONS
    }


def test_every_command_with_several_outputs_is_in_the_table():
    group = typer.main.get_command(app)
    several = set()
    for name, command in group.commands.items():
        for sub in getattr(command, "commands", {}).values() or [command]:
            if len(output_options(sub)) > 1:
                several.add(name)
    assert several == {name.split()[0] for name in TWO_OUTPUTS} | ONE_AT_A_TIME


@pytest.mark.parametrize("argv, flag", TWO_OUTPUTS.values(), ids=TWO_OUTPUTS.keys())
@pytest.mark.parametrize("same", ["out.png", "out.jsonl", "folder"])
def test_two_outputs_at_one_path_are_refused_before_any_work(
    argv, flag, same, inputs, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    target = inputs / same
    before = snapshot(tmp_path)
    code = main([a.replace("{same}", str(target)).replace("{in}", str(inputs)) for a in argv])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"error: {flag}: ") and "internal" not in err
    assert snapshot(tmp_path) == before


def test_the_issues_bag_case_leaves_nothing(inputs, tmp_path, capsys, monkeypatch):
    """``predict general BAG --topic /p --out x.jsonl --png x.jsonl``: it was a
    NotADirectoryError after x.jsonl was written."""
    monkeypatch.chdir(tmp_path)
    argv = ["predict", "general", str(inputs / "run.bag"), "--topic", "/p"]
    code = main([*argv, "--out", "x.jsonl", "--png", "x.jsonl"])
    assert code == 2 and "--png: must differ from --out" in capsys.readouterr().err
    assert not (tmp_path / "x.jsonl").exists()
    # --out inside the --png folder: the folder is replaced whole, so the file would be lost.
    (tmp_path / "pics").mkdir()
    code = main([*argv, "--out", "pics/x.png", "--png", "pics", "--overwrite"])
    assert code == 2 and "--png: must not hold --out" in capsys.readouterr().err
    assert list((tmp_path / "pics").iterdir()) == []
    assert main([*argv, "--out", "x.jsonl", "--png", "pics", "--overwrite"]) == 0
    assert len((tmp_path / "x.jsonl").read_text().splitlines()) == 2
    assert len(list((tmp_path / "pics").iterdir())) == 2


def test_check_outputs_refuses_clashes_of_files_and_folders(tmp_path):
    def folder_check(path):
        return Path(path)

    folders = {"--png": folder_check}
    a, b = tmp_path / "a", tmp_path / "b"
    cases = {
        "same file": ({"--out": a, "--png": a}, "--png: must differ from --out"),
        "a file in the folder": ({"--out": a / "x", "--png": a}, "--png: must not hold --out"),
        "the folder in a file": ({"--out": a, "--png": a / "x"}, "--png: must not lie inside"),
        "one path spelled two ways": (
            {"--out": a, "--png": tmp_path / "sub" / ".." / "a"},
            "must differ from --out",
        ),
    }
    (tmp_path / "sub").mkdir()
    for outputs, message in cases.values():
        with pytest.raises(InputError, match=message):
            check_outputs(outputs, folders=folders)
    assert check_outputs({"--out": a, "--png": b, "--x": None}, folders=folders) == {
        "--out": a,
        "--png": b,
    }
