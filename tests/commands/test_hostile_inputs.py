"""Issue 27's hostile inputs on the sensor surfaces, one row a case, through the CLI's ``main``.

Each row: the command line (``{in}``: a folder of prepared inputs, ``{out}``: an empty folder),
the flag or argument its one-line message must name first, the exit code, and the files the
output folder holds afterwards (none for a refusal). Every refusal must be one ``error:`` line
on stderr naming a name of the command's own (``--help`` shows it: issue 27, cause F), with no
traceback and no "internal error", and must leave every file under the test's folder as it was.

Causes: A (PCD header lists against FIELDS), B (PLY names twice), C (model metadata after its
checksum), D (outputs at one path), E (inputs with no return), F (the flag named). G (the
Gymnasium env) is tests/envs/test_reset_checks.py's, H (reproduce over edits)
tests/experiments/test_reproduce_edits.py's. The walk at the end checks that every command of
the CLI has a row here or in tests/test_bad_inputs.py.
"""

from __future__ import annotations

import io
import json
import sys
import zipfile
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
import typer

from afford.cli import app, main
from afford.io import models

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))
sys.path.insert(0, str(TESTS / "io"))
from _bag_writers import write_cloud_bag  # noqa: E402
from test_bad_inputs import ROWS as BAD_INPUT_ROWS  # noqa: E402
from test_bad_inputs import cli_names, named, snapshot  # noqa: E402


class Row(NamedTuple):
    argv: tuple[str, ...]
    flag: str
    code: int = 2
    files_after: tuple[str, ...] = ()
    needle: str = ""


def pcd(**lines: str) -> bytes:
    header = {
        "VERSION": "0.7",
        "FIELDS": "x y z",
        "SIZE": "4 4 4",
        "TYPE": "F F F",
        "COUNT": "1 1 1",
        "WIDTH": "2",
        "HEIGHT": "1",
        "POINTS": "2",
        "DATA": "ascii",
    }
    body = lines.pop("body", "2 0 0\n2 0.5 0\n")
    header.update(lines)
    return ("".join(f"{k} {v}\n" for k, v in header.items()) + body).encode()


def ply(properties: str, body: str = "2 0 0\n") -> bytes:
    head = "ply\nformat ascii 1.0\nelement vertex 1\n"
    return (head + properties + "end_header\n" + body).encode()


def rechecksummed(target: Path, edit) -> None:
    """The packaged ``general`` model with its metadata edited and its checksum recomputed."""
    source = Path(models.__file__).parents[1] / "pretrained" / "general.npz"
    with zipfile.ZipFile(source) as archive:
        members = {
            n.removesuffix(".npy"): np.load(io.BytesIO(archive.read(n)), allow_pickle=False)
            for n in archive.namelist()
        }
    meta = json.loads(members.pop("metadata").tobytes())
    edit(meta)
    meta.pop("checksum")
    meta["checksum"] = {"algorithm": "sha256", "hex": models._checksum(meta, members)}
    members["metadata"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    target.write_bytes(buffer.getvalue())


def prepare(folder: Path) -> None:
    folder.mkdir()
    rng = np.random.default_rng(0)
    cloud = (rng.normal(size=(60, 3)) * 0.2 + [2.0, 0.0, 0.0]).astype(np.float32)
    np.save(folder / "cloud.npy", cloud)
    np.save(folder / "range.npy", np.full((360, 360), 3.0, np.float32))
    # A: PCD header lists against FIELDS and their values.
    (folder / "size2.pcd").write_bytes(pcd(SIZE="4 4"))
    (folder / "type2.pcd").write_bytes(pcd(TYPE="F F"))
    (folder / "count4.pcd").write_bytes(pcd(COUNT="1 1 1 1"))
    (folder / "size3.pcd").write_bytes(pcd(SIZE="4 3 4"))
    (folder / "twice.pcd").write_bytes(pcd(FIELDS="x y x"))
    (folder / "rows.pcd").write_bytes(pcd(body="2 0 0\n2 0 0\n2 0 0\n"))
    # B: PLY names twice.
    xyz = "property float x\nproperty float y\nproperty float z\n"
    (folder / "x2.ply").write_bytes(ply("property float x\n" + xyz, "2 2 0 0\n"))
    (folder / "vertex2.ply").write_bytes(ply(xyz + "element vertex 1\nproperty float w\n"))
    # C: metadata content after a recomputed checksum.
    rechecksummed(folder / "training7.npz", lambda m: m.update(training=7))
    rechecksummed(folder / "robot5.npz", lambda m: m.update(robot=5))
    rechecksummed(folder / "scanner-x.npz", lambda m: m.update(scanner="x"))
    rechecksummed(folder / "names.npz", lambda m: m["behaviours"][0].update(name=7))
    # E: no return anywhere.
    np.save(folder / "origin.npy", np.zeros((100, 3), np.float32))
    np.save(folder / "far.npy", np.tile(np.float32([50.0, 0.0, 0.0]), (100, 1)))
    np.save(folder / "behind.npy", np.tile(np.float32([-2.0, 0.1, 0.0]), (100, 1)))
    np.save(folder / "depth0.npy", np.zeros((24, 32), np.uint16))
    np.save(folder / "range-max.npy", np.full((360, 360), 8.0, np.float32))
    np.save(folder / "range-nan.npy", np.full((360, 360), np.nan, np.float32))
    write_cloud_bag(folder / "blind", [np.zeros((40, 3)), cloud], storage="ros1", topic="/p")
    write_cloud_bag(folder / "run", [cloud, cloud], storage="ros1", topic="/p")
    (folder / "pics").mkdir()


def predict(input_name: str, *more: str) -> tuple[str, ...]:
    return ("predict", "general", f"{{in}}/{input_name}", *more)


def convert(input_name: str, *more: str) -> tuple[str, ...]:
    return ("convert", f"{{in}}/{input_name}", "--out", "{out}/r.npy", *more)


ROWS = {
    # -- A: PCD header lists against FIELDS, and their values ------------------------------------
    "A SIZE 4 4 for x y z": Row(predict("size2.pcd"), "INPUT", needle="SIZE has 2 values"),
    "A TYPE short": Row(convert("type2.pcd"), "INPUT", needle="TYPE has 2 values"),
    "A COUNT long": Row(predict("count4.pcd"), "INPUT", needle="COUNT has 4 values"),
    "A SIZE 3": Row(convert("size3.pcd"), "INPUT", needle="TYPE F SIZE 3"),
    "A a field twice": Row(predict("twice.pcd"), "INPUT", needle="named twice"),
    "A more rows than POINTS": Row(convert("rows.pcd"), "INPUT", needle="holds 3 points"),
    # -- B: PLY names twice ----------------------------------------------------------------------
    "B property x twice": Row(predict("x2.ply"), "INPUT", needle="'x' of element 'vertex'"),
    "B element twice": Row(convert("vertex2.ply"), "INPUT", needle="declared twice"),
    # -- C: model metadata after its checksum ----------------------------------------------------
    "C training 7, predict": Row(
        ("predict", "{in}/training7.npz", "{in}/range.npy"), "MODEL", needle="metadata training"
    ),
    "C robot 5, evaluate": Row(
        ("evaluate", "{in}/robot5.npz", str(TESTS / "fixtures" / "v020" / "clutter4.zarr")),
        "MODEL",
        needle="metadata robot",
    ),
    "C robot 5, navigate": Row(
        ("navigate", "--controller", "cautious", "--room", "office", "--out", "{out}/n")
        + ("--model", "{in}/robot5.npz"),
        "--model",
        needle="metadata robot",
    ),
    "C scanner a string, convert": Row(
        convert("cloud.npy", "--model", "{in}/scanner-x.npz"), "--model", needle="scanner"
    ),
    "C a behaviour's name 7": Row(
        ("predict", "{in}/names.npz", "{in}/cloud.npy"), "MODEL", needle="behaviours[0].name"
    ),
    # -- D: outputs at one path ------------------------------------------------------------------
    "D bag --out and --png one file": Row(
        predict("run.bag", "--topic", "/p", "--out", "{out}/x.jsonl", "--png", "{out}/x.jsonl"),
        "--png",
        needle="must differ from --out",
    ),
    "D bag --out inside --png": Row(
        predict("run.bag", "--out", "{in}/pics/a.png", "--png", "{in}/pics", "--overwrite"),
        "--png",
        needle="must not hold --out",
    ),
    "D cloud --out and --png one file": Row(
        predict("cloud.npy", "--out", "{out}/p.png", "--png", "{out}/p.png"), "--png"
    ),
    "D range --png inside --out": Row(
        predict("range.npy", "--out", "{out}/p", "--png", "{out}/p/x.png"), "--png"
    ),
    "D reproduce --publish at --out": Row(
        ("reproduce", "--out", "{in}/pics", "--publish", "{in}/pics"),
        "--publish",
        needle="must differ from --out",
    ),
    # -- E: no return anywhere: refused at INPUT by predict and convert alike ---------------------
    "E predict origin": Row(predict("origin.npy"), "INPUT", needle="holds no return"),
    "E convert origin": Row(convert("origin.npy"), "INPUT", needle="100 are at the origin"),
    "E predict far": Row(predict("far.npy"), "INPUT", needle="100 at or beyond its range"),
    "E convert behind": Row(convert("behind.npy"), "INPUT", needle="100 outside"),
    "E predict depth of zeros": Row(
        predict("depth0.npy", "--intrinsics", "20,20,16,12"), "INPUT", needle="holds no return"
    ),
    "E convert depth of zeros": Row(
        convert("depth0.npy", "--intrinsics", "20,20,16,12"), "INPUT", needle="no return"
    ),
    "E predict range all max": Row(predict("range-max.npy"), "INPUT", needle="holds no return"),
    "E convert range all max": Row(convert("range-max.npy"), "INPUT", needle="holds no return"),
    "E convert range NaN": Row(convert("range-nan.npy"), "INPUT", needle="NaN"),
    "E convert a bag's blind first message": Row(
        convert("blind.bag"), "INPUT", needle="/p at stamp"
    ),
    "E predict a bag with a blind message": Row(
        predict("blind.bag", "--out", "{out}/p.jsonl"), "", code=0, files_after=("p.jsonl",)
    ),
    # -- F: the flag the user typed ---------------------------------------------------------------
    "F reproduce --only": Row(
        ("reproduce", "--only", "clutter,nosuch", "--out", "{out}/r"), "--only", needle="nosuch"
    ),
    "F features --grid": Row(("features", "{in}/range.npy", "--grid", "0"), "--grid"),
    "F predict's image is INPUT": Row(predict("range-nan.npy"), "INPUT", needle="NaN"),
    "F info's dataset is PATH": Row(("info", "{in}/nope.zarr"), "PATH"),
    "F learn's dataset is DATA": Row(("learn", "{in}/nope.zarr", "--out", "{out}/m.npz"), "DATA"),
    "F evaluate's model is MODEL": Row(("evaluate", "{in}/nope.npz", "{in}/x.zarr"), "MODEL"),
    "F convert's model is --model": Row(convert("cloud.npy", "--model", "{in}/x.npz"), "--model"),
    "F navigate's scene is --scene": Row(
        ("navigate", "--controller", "avoid", "--scene", "{in}/x.json", "--out", "{out}/n"),
        "--scene",
    ),
    "F sensor info's sensor is NAME": Row(("sensor", "info", "nosuch"), "NAME"),
    "F experiment's name is NAME": Row(("experiment", "nosuch", "--out", "{out}/e"), "NAME"),
    # afford live refuses these before it joins a domain (no DDS is opened here).
    "F live's model is MODEL": Row(("live", "{in}/nope.npz", "--topic", "/points"), "MODEL"),
    "F live --domain-id": Row(
        ("live", "general", "--topic", "/points", "--domain-id", "233"), "--domain-id", needle="232"
    ),
    "F live --topic": Row(("live", "general", "--topic", "/a//b"), "--topic", needle="ROS 2"),
}


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
def test_hostile_input(row, tmp_path, capsys, monkeypatch):
    inputs, outputs = tmp_path / "in", tmp_path / "out"
    prepare(inputs)
    outputs.mkdir()
    monkeypatch.chdir(tmp_path)
    before = snapshot(inputs)
    argv = [a.replace("{in}", str(inputs)).replace("{out}", str(outputs)) for a in row.argv]

    code = main(argv)

    captured = capsys.readouterr()
    assert code == row.code, captured.err
    assert sorted(p.name for p in outputs.iterdir()) == sorted(row.files_after)
    assert snapshot(inputs) == before
    assert "Traceback" not in captured.err and "internal error" not in captured.err
    if row.code == 0:
        return
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {row.flag}"), captured.err
    assert row.needle in lines[0], lines[0]
    assert named(lines[0]) in cli_names(argv), lines[0]
    assert captured.out == ""


def test_a_blind_message_of_a_bag_is_unknown_everywhere(tmp_path, capsys):
    prepare(tmp_path / "in")
    out = tmp_path / "p.jsonl"
    bag = tmp_path / "in" / "blind.bag"
    assert main(["predict", "general", str(bag), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_messages"] == 2 and summary["n_no_return"] == 1
    first = json.loads(out.read_text().splitlines()[0])
    assert first["afforded"] == [None] * 7 and first["coverage"] == 0.0


def commands() -> set[str]:
    """Every command of the CLI, a group's as ``group sub``."""
    group = typer.main.get_command(app)
    found = set()
    for name, command in group.commands.items():
        subs = getattr(command, "commands", None)
        found.update(f"{name} {sub}" for sub in subs) if subs else found.add(name)
    return found


def test_every_command_has_hostile_input_rows():
    """The walk of cause F: each command's messages are checked against its own names in the
    rows of this table or of tests/test_bad_inputs.py (which checks them the same way)."""
    rows = [row.argv for row in ROWS.values()] + [row.argv for row in BAD_INPUT_ROWS.values()]
    covered = {" ".join(argv[:2]) if argv[0] == "sensor" else argv[0] for argv in rows}
    without_inputs = {"version", "sensor list"}  # nothing a user can give them is refused
    assert commands() - without_inputs <= covered, sorted(commands() - without_inputs - covered)


def test_the_scene_fields_named_under_scene_are_the_scene_files():
    import dataclasses

    from afford.commands.flags import SCENE_FIELDS
    from afford.sim.scene import Scene

    assert {f.name for f in dataclasses.fields(Scene)} | {"format_version"} == set(SCENE_FIELDS)


def test_typed_field_renames_the_head_only():
    from afford.commands.flags import command_of, typed_field

    assert typed_field("model", "predict") == "MODEL"
    assert typed_field("model metadata robot", "navigate") == "--model metadata robot"
    assert typed_field("modelling", "predict") == "modelling"
    assert typed_field("range image dtype", "predict") == "INPUT dtype"
    assert typed_field("room.size_m[1]", "simulate") == "SCENE room.size_m[1]"
    assert typed_field("--out", "learn") == "--out"
    assert command_of(["sensor", "info", "vlp16", "--png", "x.png"]) == "sensor info"
    assert command_of(["--help"]) == ""
