"""Bad input across every command: exit 2, one line naming the flag and the value, no output.

One table, run in-process through :func:`afford.cli.main`. Each row is an argv (``{in}`` is a
folder of prepared inputs, ``{out}`` an empty folder for outputs), and substrings the one-line
message must hold (the field or flag, and the offending value). Every row also checks that the
message is a single ``error: ...`` line with no traceback, nothing on stdout, and that no file
anywhere under the test's folder was created, changed or removed.

The inputs are small copies (the 0.2.0 fixture dataset of 4 episodes and its 20-feature model),
so nothing here runs an episode or a fit: every refusal comes before any work.

Other engineers append rows below the marked line at the end of ``ROWS``.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from afford.cli import main

FIXTURES = Path(__file__).parent / "fixtures" / "v020"
VALID_SCENE = '{"objects": [{"kind": "box", "center": [0.7, 0.0], "size": [0.3, 0.4, 0.4]}]}'


class Row(NamedTuple):
    """One bad invocation: its argv and the substrings its one-line message must hold."""

    argv: tuple[str, ...]
    needles: tuple[str, ...]


def prepare_inputs(folder: Path) -> None:
    """Write the inputs the rows refer to as ``{in}/NAME``."""
    folder.mkdir()
    shutil.copytree(FIXTURES / "clutter4.zarr", folder / "clutter4.zarr")
    shutil.copy(FIXTURES / "model20.npz", folder / "model20.npz")
    (folder / "scene.json").write_text(VALID_SCENE)
    (folder / "existing.json").write_text(VALID_SCENE)
    (folder / "garbage.json").write_bytes(bytes(range(256)) * 4)
    (folder / "garbage.npz").write_bytes(b"PK\x03\x04" + bytes(range(256)))
    (folder / "a folder").mkdir()
    (folder / "not-afford").mkdir()
    (folder / "not-afford" / "notes.txt").write_text("the user's own notes\n")
    (folder / "nan.json").write_text(
        '{"objects": [{"kind": "box", "center": [NaN, 0], "size": [0.3, 0.3, 0.3]}]}'
    )
    (folder / "link-kind.json").write_text(
        '{"objects": [{"kind": "[link=http://e]x[/link]", "center": [1, 0]}]}'
    )
    image = np.full((360, 360), 3.0, np.float32)
    np.save(folder / "range.npy", image)
    np.savez(folder / "range.npz", image=image)
    np.save(folder / "range3d.npy", np.zeros((2, 360, 360), np.float32))
    np.save(folder / "range_text.npy", np.array(["a", "b"]))
    (folder / "existing.png").write_bytes(b"not really a picture")
    (folder / "existing.npy").write_bytes(b"not really an array")
    (folder / "bad-room.json").write_text('{"objects": [], "room": {"size_m": [8, 0]}}')
    (folder / "bad-start.json").write_text(
        '{"objects": [], "room": {"size_m": [3, 2]}, "start": {"x": 2}}'
    )
    write_model_for_another_body(folder / "model-tall.npz")
    prepare_bounds_inputs(folder)  # the inputs of the bounds block (end of ROWS)
    prepare_sensor_inputs(folder)  # the inputs of the sensor block (issue 13, end of ROWS)


def write_model_for_another_body(path: Path) -> None:
    """The fixture model, recorded as learned by a robot with a taller scanner."""
    from afford.io.models import read_model, save_model
    from afford.sim.robot import RobotSpec
    from afford.validation import to_dict

    saved = read_model(FIXTURES / "model20.npz")
    provenance = dict(saved.provenance)
    provenance["robot"] = to_dict(RobotSpec(scanner_height_m=0.6))
    save_model(saved.model, path, provenance=provenance)


def snapshot(root: Path) -> dict[str, tuple[bool, int, int]]:
    """Every path under ``root`` with (is a folder, size, modification time in ns)."""
    return {
        str(p.relative_to(root)): (p.is_dir(), p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(root.rglob("*"))
    }


S = "{in}/scene.json"
DATA = "{in}/clutter4.zarr"
#: An explore of 20 episodes into a fresh dataset, for the --strategy rows.
EXPLORE = ("explore", "--sampler", "clutter", "--episodes", "20", "--out", "{out}/d.zarr")
MODEL = "{in}/model20.npz"
RANGE = "{in}/range.npy"

#: A valid navigate command line, for rows that spoil one more option.
NAVIGATE = ("navigate", "--controller", "avoid", "--room", "office", "--out", "{out}/n")
NAVIGATE_CAUTIOUS = ("navigate", "--controller", "cautious", "--room", "office", "--out", "{out}/n")

ROWS: dict[str, Row] = {
    # -- scene --------------------------------------------------------------------------------
    "scene unknown sampler": Row(
        ("scene", "--sampler", "pyramids", "--out", "{out}/s.json"), ("--sampler", "pyramids")
    ),
    "scene unknown param": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--param", "bogus=1"),
        ("bogus",),
    ),
    "scene param without =": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--param", "max_objects"),
        ("--param", "max_objects"),
    ),
    "scene param wrong type": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--param", "max_objects=lots"),
        ("max_objects", "lots"),
    ),
    "scene seed not an int": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--seed", "x1"),
        ("--seed", "x1"),
    ),
    "scene existing out": Row(
        ("scene", "--sampler", "clutter", "--out", "{in}/existing.json"),
        ("--out", "existing.json", "--overwrite"),
    ),
    "scene out is a folder": Row(
        ("scene", "--sampler", "clutter", "--out", "{in}/a folder"), ("--out", "a folder")
    ),
    "scene unknown option": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--colour", "red"),
        ("--colour",),
    ),
    # -- simulate -----------------------------------------------------------------------------
    "simulate missing scene": Row(("simulate", "{in}/nope.json"), ("SCENE", "nope.json")),
    "simulate garbage scene": Row(("simulate", "{in}/garbage.json"), ("SCENE", "garbage.json")),
    "simulate folder as scene": Row(("simulate", "{in}/a folder"), ("SCENE", "a folder")),
    "simulate NaN in scene": Row(
        ("simulate", "{in}/nan.json"), ("objects[0].center[0]", "must be finite", "(got nan)")
    ),
    "simulate markup in path": Row(("simulate", "{in}/nope[/x].json"), ("nope[/x].json",)),
    "simulate hyperlink markup in scene": Row(
        ("simulate", "{in}/link-kind.json"), ("objects[0]", "'[link=http://e]x[/link]'")
    ),
    "simulate existing png": Row(
        ("simulate", S, "--png", "{in}/existing.png"), ("--png", "existing.png", "--overwrite")
    ),
    "simulate seed not an int": Row(("simulate", S, "--seed", "1.5"), ("--seed", "1.5")),
    # -- scan ---------------------------------------------------------------------------------
    "scan missing scene": Row(("scan", "{in}/nope.json", "--out", "{out}/r.npy"), ("nope.json",)),
    "scan garbage scene": Row(
        ("scan", "{in}/garbage.json", "--out", "{out}/r.npy"), ("SCENE", "garbage.json")
    ),
    "scan no --out": Row(("scan", S), ("--out",)),
    "scan existing out": Row(
        ("scan", S, "--out", "{in}/existing.npy"), ("--out", "existing.npy", "--overwrite")
    ),
    "scan out is a folder": Row(("scan", S, "--out", "{in}/a folder"), ("--out", "a folder")),
    "scan markup in scene path": Row(
        ("scan", "{in}/[link=http://e]x[/link].json", "--out", "{out}/r.npy"),
        ("[link=http:", "]x[/link].json"),
    ),
    # -- features -----------------------------------------------------------------------------
    "features missing range": Row(("features", "{in}/nope.npy"), ("RANGE", "nope.npy")),
    "features npz as range": Row(("features", "{in}/range.npz"), ("range.npz",)),
    "features garbage as range": Row(("features", "{in}/garbage.json"), ("garbage.json",)),
    "features 3-D array": Row(("features", "{in}/range3d.npy"), ("(2, 360, 360)",)),
    "features folder as range": Row(("features", "{in}/a folder"), ("a folder",)),
    "features zero grid": Row(("features", RANGE, "--grid", "0"), ("grid", "0")),
    "features negative grid": Row(("features", RANGE, "--grid", "-3"), ("grid", "-3")),
    "features existing out": Row(
        ("features", RANGE, "--out", "{in}/existing.npy"), ("--out", "existing.npy", "--overwrite")
    ),
    "features out is a folder": Row(
        ("features", RANGE, "--out", "{in}/a folder"), ("--out", "a folder")
    ),
    # -- explore ------------------------------------------------------------------------------
    "explore zero episodes": Row(
        ("explore", "--sampler", "clutter", "--episodes", "0", "--out", "{out}/d.zarr"),
        ("--episodes", "0"),
    ),
    "explore negative episodes": Row(
        ("explore", "--sampler", "clutter", "--episodes", "-4", "--out", "{out}/d.zarr"),
        ("--episodes", "-4"),
    ),
    "explore episodes not an int": Row(
        ("explore", "--sampler", "clutter", "--episodes", "two", "--out", "{out}/d.zarr"),
        ("--episodes", "two"),
    ),
    "explore unknown sampler": Row(
        ("explore", "--sampler", "pyramids", "--episodes", "2", "--out", "{out}/d.zarr"),
        ("--sampler", "pyramids"),
    ),
    "explore unknown backend": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--backend", "slurm"),
        ("--backend", "slurm"),
    ),
    "explore zero workers": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--workers", "0"),
        ("--workers", "0"),
    ),
    "explore zero block size": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--block-size", "0"),
        ("--block-size", "0"),
    ),
    "explore unknown param": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--param", "bogus=1"),
        ("bogus",),
    ),
    "explore existing dataset": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", DATA),
        ("clutter4.zarr", "--overwrite"),
    ),
    "explore out is a file": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{in}/existing.json"),
        ("--out", "existing.json"),
    ),
    # -- info ---------------------------------------------------------------------------------
    "info missing dataset": Row(("info", "{in}/nope.zarr"), ("nope.zarr",)),
    "info a file": Row(("info", "{in}/scene.json"), ("scene.json",)),
    "info a plain folder": Row(("info", "{in}/not-afford"), ("not-afford",)),
    "info existing png": Row(
        ("info", DATA, "--png", "{in}/existing.png"), ("--png", "existing.png", "--overwrite")
    ),
    # -- learn --------------------------------------------------------------------------------
    "learn zero features": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--features", "0"), ("--features", "0")
    ),
    "learn negative features": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--features", "-5"), ("--features", "-5")
    ),
    "learn zero C": Row(("learn", DATA, "--out", "{out}/m.npz", "--C", "0"), ("--C", "0")),
    "learn NaN C": Row(("learn", DATA, "--out", "{out}/m.npz", "--C", "nan"), ("--C", "nan")),
    "learn unknown solver": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--solver", "sgd"), ("--solver", "sgd")
    ),
    "learn zero iterations": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--iterations", "0"), ("--iterations", "0")
    ),
    "learn iterations not a number": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--iterations", "many"), ("--iterations", "many")
    ),
    "learn one fold": Row(("learn", DATA, "--out", "{out}/m.npz", "--cv", "1"), ("--cv", "1")),
    "learn search without folds": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--search", "--cv", "0"), ("--cv", "0")
    ),
    "learn too few episodes": Row(
        ("learn", DATA, "--out", "{out}/m.npz"), ("DATA", "4 done episodes", "clutter4.zarr")
    ),
    "learn missing dataset": Row(("learn", "{in}/nope.zarr", "--out", "{out}/m.npz"), ("nope",)),
    "learn model file as dataset": Row(("learn", MODEL, "--out", "{out}/m.npz"), ("model20.npz",)),
    "learn existing out": Row(
        ("learn", DATA, "--out", MODEL), ("--out", "model20.npz", "--overwrite")
    ),
    "learn out is a folder": Row(("learn", DATA, "--out", "{in}/a folder"), ("--out", "a folder")),
    # -- evaluate -----------------------------------------------------------------------------
    "evaluate missing model": Row(("evaluate", "{in}/nope.npz", DATA), ("nope.npz",)),
    "evaluate garbage model": Row(("evaluate", "{in}/garbage.npz", DATA), ("garbage.npz",)),
    "evaluate range image as model": Row(("evaluate", RANGE, DATA), ("range.npy",)),
    "evaluate folder as model": Row(("evaluate", "{in}/a folder", DATA), ("a folder",)),
    "evaluate missing dataset": Row(("evaluate", MODEL, "{in}/nope.zarr"), ("nope.zarr",)),
    "evaluate model as dataset": Row(("evaluate", MODEL, MODEL), ("model20.npz",)),
    # -- predict ------------------------------------------------------------------------------
    "predict missing range": Row(("predict", MODEL, "{in}/nope.npy"), ("nope.npy",)),
    "predict npz as range": Row(("predict", MODEL, "{in}/range.npz"), ("range.npz",)),
    "predict 3-D range": Row(("predict", MODEL, "{in}/range3d.npy"), ("(2, 360, 360)",)),
    "predict garbage model": Row(("predict", "{in}/garbage.npz", RANGE), ("garbage.npz",)),
    "predict dataset as model": Row(("predict", DATA, RANGE), ("clutter4.zarr",)),
    "predict existing png": Row(
        ("predict", MODEL, RANGE, "--png", "{in}/existing.png"),
        ("--png", "existing.png", "--overwrite"),
    ),
    # -- demo ---------------------------------------------------------------------------------
    "demo negative scenes": Row(
        ("demo", "--out", "{out}/demo", "--scenes", "-1"), ("--scenes", "-1")
    ),
    "demo too few training episodes": Row(
        ("demo", "--out", "{out}/demo", "--train-episodes", "5"), ("--train-episodes", "5")
    ),
    "demo zero test episodes": Row(
        ("demo", "--out", "{out}/demo", "--test-episodes", "0"), ("--test-episodes", "0")
    ),
    "demo negative seed": Row(("demo", "--out", "{out}/demo", "--seed", "-1"), ("--seed", "-1")),
    "demo a user's folder": Row(("demo", "--out", "{in}/not-afford"), ("not-afford",)),
    "demo a user's folder, overwrite": Row(
        ("demo", "--out", "{in}/not-afford", "--overwrite"), ("not-afford",)
    ),
    # -- no command ---------------------------------------------------------------------------
    "unknown command": Row(("fly",), ("fly",)),
    # --- rows added by other engineers below ---
    # -- bounds, nesting, headers, outputs, seeds (issue 10, cause 4 and cause 5's rows) -------
    "scene max_objects a million": Row(
        (
            "scene",
            "--sampler",
            "clutter",
            "--out",
            "{out}/s.json",
            "--param",
            "max_objects=1000000",
        ),
        ("max_objects", "<= 100", "1000000"),
    ),
    "scene gap width 1e6": Row(
        ("scene", "--sampler", "gap", "--out", "{out}/s.json", "--param", "width_range_m=0.1,1e6"),
        ("width_range_m", "<= 10.0", "1e6"),
    ),
    "scene tries a billion": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json")
        + ("--param", "max_tries_per_object=1000000000"),
        ("max_tries_per_object", "<= 1000"),
    ),
    "scene png not a picture": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.json", "--png", "{out}/top.txt"),
        ("--png", "top.txt", "picture format"),
    ),
    "scene png same as out": Row(
        ("scene", "--sampler", "clutter", "--out", "{out}/s.png", "--png", "{out}/s.png"),
        ("--png", "must differ from --out"),
    ),
    "scene out folder not writable": Row(
        ("scene", "--sampler", "clutter", "--out", "/sys/afford-scene.json"),
        ("--out", "/sys/afford-scene.json", "not writable"),
    ),
    "simulate mass 1e-300": Row(
        ("simulate", "{in}/tiny_mass.json"), ("objects[0].mass_kg", ">= 0.001", "1e-300")
    ),
    "simulate size 1e308": Row(
        ("simulate", "{in}/huge_box.json"), ("objects[0].size[0]", "<= 10.0", "1e+308")
    ),
    "simulate gap width 1e6": Row(
        ("simulate", "{in}/wide_gap.json"), ("objects[0].width", "<= 10.0", "1000000.0")
    ),
    "simulate 101 objects": Row(
        ("simulate", "{in}/crowded.json"), ("objects", "at most 100 elements")
    ),
    "simulate deeply nested scene": Row(
        ("simulate", "{in}/deep.json"), ("SCENE", "deep.json", "nests deeper than")
    ),
    "simulate seed -1": Row(("simulate", S, "--seed", "-1"), ("--seed", "-1", ">= 0")),
    "simulate png not a picture": Row(
        ("simulate", S, "--png", "{out}/paths.txt"), ("--png", "paths.txt", "picture format")
    ),
    "simulate png folder not writable": Row(
        ("simulate", S, "--png", "/sys/afford-paths.png"), ("--png", "not writable")
    ),
    "scan seed -1": Row(
        ("scan", S, "--out", "{out}/r.npy", "--seed", "-1"), ("--seed", "-1", ">= 0")
    ),
    "scan png not a picture": Row(
        ("scan", S, "--out", "{out}/r.npy", "--png", "{out}/r.txt"), ("--png", "r.txt")
    ),
    "scan out folder not writable": Row(
        ("scan", S, "--out", "/sys/afford-range.npy"), ("--out", "not writable")
    ),
    "features huge header": Row(
        ("features", "{in}/huge_header.npy"), ("RANGE", "huge_header.npy", "claims shape")
    ),
    "features text named npy": Row(
        ("features", "{in}/text.npy"), ("RANGE", "text.npy", "not a NumPy .npy file")
    ),
    "features png not a picture": Row(
        ("features", RANGE, "--png", "{out}/f.txt"), ("--png", "f.txt", "picture format")
    ),
    "learn seed -1": Row(("learn", DATA, "--out", "{out}/m.npz", "--seed", "-1"), ("--seed", "-1")),
    "learn seed 2**32": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--seed", "4294967296"),
        ("--seed", "4294967296", "< 4294967296"),
    ),
    "learn out folder not writable": Row(
        ("learn", DATA, "--out", "/sys/afford-model.npz"), ("--out", "not writable")
    ),
    "learn malformed feature_config": Row(
        ("learn", "{in}/bad_feature_config.zarr", "--out", "{out}/m.npz"),
        ("DATA", "bad_feature_config.zarr", "feature_config.grid", "unknown field"),
    ),
    "predict huge header": Row(
        ("predict", MODEL, "{in}/huge_header.npy"), ("INPUT", "huge_header.npy", "claims shape")
    ),
    "predict text named npy": Row(("predict", MODEL, "{in}/text.npy"), ("not a NumPy .npy",)),
    "predict NaN in model metadata": Row(
        ("predict", "{in}/nan_model.npz", RANGE), ("model", "nan_model.npz", "holds NaN")
    ),
    "evaluate NaN in model metadata": Row(
        ("evaluate", "{in}/nan_model.npz", DATA), ("model", "nan_model.npz", "holds NaN")
    ),
    "predict png not a picture": Row(
        ("predict", MODEL, RANGE, "--png", "{out}/p.txt"), ("--png", "p.txt", "picture format")
    ),
    # -- end of the bounds block --------------------------------------------------------------
    # -- explore's limits and start-up checks (issue 10, cause 4; tests/data/test_limits.py) ---
    "explore workers 100000": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--workers", "100000"),
        ("--workers", "100000", "must be at most", "per core"),
    ),
    "explore block size 100000": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--block-size", "100000"),
        ("--block-size", "100000", "1..1024"),
    ),
    "explore resume block size 100000": Row(
        ("explore", "--sampler", "clutter", "--episodes", "4", "--out", DATA, "--resume")
        + ("--block-size", "100000"),
        ("--block-size", "100000", "1..1024"),
    ),
    "explore seed 2**64": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--seed", str(2**64)),
        ("--seed", str(2**64), "0..18446744073709551615"),
    ),
    "explore seed -1": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "{out}/d.zarr")
        + ("--seed", "-1"),
        ("--seed", "-1"),
    ),
    "explore out folder not writable": Row(
        ("explore", "--sampler", "clutter", "--episodes", "2", "--out", "/sys/afford.zarr"),
        ("--out", "/sys/afford.zarr", "not writable"),
    ),
    # -- end of explore's limits ----------------------------------------------------------------
    # -- issue 10's last causes: demo's arguments before anything is made, learn's iterations --
    "demo workers 0": Row(
        ("demo", "--out", "{out}/demo", "--workers", "0"), ("--workers", "(got 0)")
    ),
    "demo workers 100000": Row(
        ("demo", "--out", "{out}/demo", "--workers", "100000"), ("--workers", "must be at most")
    ),
    "demo seed 2**64 - 1": Row(
        ("demo", "--out", "{out}/demo", "--seed", str(2**64 - 1)), ("--seed", "seed + 1")
    ),
    "demo scenes 101": Row(("demo", "--out", "{out}/demo", "--scenes", "101"), ("--scenes", "101")),
    "demo train episodes 2e6": Row(
        ("demo", "--out", "{out}/demo", "--train-episodes", "2000000"),
        ("--train-episodes", "2000000", "20..1000000"),
    ),
    "learn iterations 100000 on 4 episodes": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--iterations", "100000"),
        ("--iterations", "100000", "at most 1000 on 4 training episodes"),
    ),
    "learn iterations 2000000": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--iterations", "2000000"),
        ("--iterations", "2000000", "<= 1000000"),
    ),
    # -- end of issue 10's last causes -----------------------------------------------------------
    # -- experiment and reproduce (issue 11) -----------------------------------------------------
    "experiment unknown name": Row(
        ("experiment", "tables", "--out", "{out}/e"), ("NAME", "tables", "unknown experiment")
    ),
    "experiment no name": Row(("experiment", "--out", "{out}/e"), ("NAME", "--list")),
    "experiment unknown scale": Row(
        ("experiment", "ramps", "--scale", "huge", "--out", "{out}/e"), ("--scale", "huge")
    ),
    "experiment seed -1": Row(
        ("experiment", "ramps", "--seed", "-1", "--out", "{out}/e"), ("--seed", "-1")
    ),
    "experiment seed 2**32": Row(
        ("experiment", "ramps", "--seed", str(2**32), "--out", "{out}/e"), ("--seed", str(2**32))
    ),
    "experiment workers 0": Row(
        ("experiment", "ramps", "--workers", "0", "--out", "{out}/e"), ("--workers", "0")
    ),
    "experiment workers 100000": Row(
        ("experiment", "ramps", "--workers", "100000", "--out", "{out}/e"), ("--workers", "100000")
    ),
    "experiment out a file": Row(
        ("experiment", "ramps", "--out", "{in}/scene.json"), ("--out", "scene.json", "not a folder")
    ),
    "experiment out in a missing folder": Row(
        ("experiment", "ramps", "--out", "{out}/no/such"), ("--out", "does not exist")
    ),
    "reproduce seeds not integers": Row(
        ("reproduce", "--seeds", "0,one", "--out", "{out}/r"), ("--seeds", "0,one")
    ),
    "reproduce seed twice": Row(
        ("reproduce", "--seeds", "1,1", "--out", "{out}/r"), ("--seeds", "given twice")
    ),
    "reproduce seed -1": Row(("reproduce", "--seeds", "-1", "--out", "{out}/r"), ("--seeds", "-1")),
    "reproduce unknown scale": Row(
        ("reproduce", "--scale", "medium", "--out", "{out}/r"), ("--scale", "medium")
    ),
    "reproduce unknown experiment": Row(
        ("reproduce", "--only", "ramps,tables", "--out", "{out}/r"), ("--only", "tables")
    ),
    "reproduce out not a reproduction": Row(
        ("reproduce", "--out", "{in}/not-afford"),
        ("--out", "not-afford", "not an afford reproduce"),
    ),
    "reproduce out a file": Row(
        ("reproduce", "--out", "{in}/scene.json"), ("--out", "scene.json", "not a reproduce folder")
    ),
    # -- end of experiment and reproduce ---------------------------------------------------------
    "simulate room of zero width": Row(
        ("simulate", "{in}/bad-room.json"), ("room.size_m[1]", "must be > 0.0")
    ),
    "simulate start outside its room": Row(
        ("simulate", "{in}/bad-start.json"), ("start.x", "must lie inside the room")
    ),
    "navigate unknown controller": Row(
        ("navigate", "--controller", "greedy", "--room", "office", "--out", "{out}/n"),
        ("--controller", "greedy"),
    ),
    "navigate neither room nor scene": Row(
        ("navigate", "--controller", "avoid", "--out", "{out}/n"), ("--room", "--scene")
    ),
    "navigate room and scene": Row((*NAVIGATE, "--scene", "{in}/scene.json"), ("--room", "either")),
    "navigate unknown room": Row(
        ("navigate", "--controller", "avoid", "--room", "kitchen", "--out", "{out}/n"),
        ("--room", "kitchen"),
    ),
    "navigate bad room file": Row(
        ("navigate", "--controller", "avoid", "--scene", "{in}/bad-room.json", "--out", "{out}/n"),
        ("room.size_m[1]", "must be > 0.0"),
    ),
    "navigate steps 0": Row((*NAVIGATE, "--steps", "0"), ("--steps", "0")),
    "navigate steps too many": Row((*NAVIGATE, "--steps", "99999"), ("--steps", "99999")),
    "navigate seed -1": Row((*NAVIGATE, "--seed", "-1"), ("--seed", "-1")),
    "navigate goal one number": Row((*NAVIGATE, "--goal", "1.5"), ("--goal", "1.5")),
    "navigate learn online without a model's controller": Row(
        (*NAVIGATE, "--learn-online"), ("--learn-online", "avoid")
    ),
    "navigate goal not numbers": Row((*NAVIGATE, "--goal", "a,b"), ("--goal", "a,b")),
    "navigate goal not finite": Row((*NAVIGATE, "--goal", "nan,0"), ("--goal", "nan,0")),
    "navigate goal outside the room": Row(
        (*NAVIGATE, "--goal", "30,0"), ("--goal", "30,0", "inside the room")
    ),
    "navigate model for another body": Row(
        (*NAVIGATE_CAUTIOUS, "--model", "{in}/model-tall.npz"),
        ("--model", "model-tall.npz", "another robot body", "scanner_height_m"),
    ),
    "navigate model garbage": Row(
        (*NAVIGATE_CAUTIOUS, "--model", "{in}/garbage.npz"), ("garbage.npz",)
    ),
    "navigate unknown room param": Row((*NAVIGATE, "--param", "nope=1"), ("--param", "nope")),
    "navigate out not afford's": Row(
        ("navigate", "--controller", "avoid", "--room", "office", "--out", "{in}/not-afford"),
        ("--out", "not-afford"),
    ),
    # -- real sensor input: clouds, depth images, bags (issue 13) -------------------------------
    "predict cloud without x/y/z": Row(
        ("predict", MODEL, "{in}/abc.npy"), ("INPUT", "abc.npy", "missing x, y, z")
    ),
    "predict integer cloud": Row(
        ("predict", MODEL, "{in}/ints.npy"), ("INPUT dtype", "ints.npy", "float32 or float64")
    ),
    "predict non-finite cloud": Row(
        ("predict", MODEL, "{in}/nans.npy"), ("INPUT points", "nans.npy", "no finite point")
    ),
    "predict empty cloud": Row(
        ("predict", MODEL, "{in}/empty.npy"), ("INPUT points", "empty.npy", "holds no point")
    ),
    "predict PLY with a wrong header": Row(
        ("predict", MODEL, "{in}/bad.ply"), ("INPUT", "bad.ply", "PLY header line 4", "'flaot'")
    ),
    "predict PLY that is not PLY": Row(
        ("predict", MODEL, "{in}/text.ply"), ("text.ply", "is not a PLY file")
    ),
    "predict truncated PCD": Row(
        ("predict", MODEL, "{in}/cut.pcd"), ("INPUT", "cut.pcd", "truncated")
    ),
    "predict depth of the wrong dtype": Row(
        ("predict", MODEL, "{in}/depth64.npy", "--intrinsics", "250,250,160,120"),
        ("depth dtype", "float64", "float32 metres (32FC1) or uint16 millimetres (16UC1)"),
    ),
    "predict 8-bit PNG as depth": Row(
        ("predict", MODEL, "{in}/grey8.png", "--intrinsics", "250,250,160,120"),
        ("INPUT dtype", "grey8.png", "16-bit greyscale"),
    ),
    "predict depth npy without intrinsics": Row(
        ("predict", MODEL, "{in}/depth16.npy"), ("--intrinsics", "depth16.npy", "fx,fy,cx,cy")
    ),
    "predict depth png without intrinsics": Row(
        ("predict", MODEL, "{in}/depth16.png"), ("--intrinsics", "depth16.png", "fx,fy,cx,cy")
    ),
    "predict sensor pose of three numbers": Row(
        ("predict", MODEL, "{in}/cloud.npy", "--sensor-pose", "1,2,3"),
        ("--sensor-pose", "'1,2,3'", "6 finite numbers: x,y,z,roll,pitch,yaw"),
    ),
    "predict sensor pose NaN": Row(
        ("predict", MODEL, "{in}/cloud.npy", "--sensor-pose", "0,0,0,nan,0,0"),
        ("--sensor-pose", "nan"),
    ),
    "predict intrinsics not numbers": Row(
        ("predict", MODEL, "{in}/depth16.npy", "--intrinsics", "250,250,x,120"),
        ("--intrinsics", "250,250,x,120", "fx,fy,cx,cy"),
    ),
    "predict intrinsics zero focal length": Row(
        ("predict", MODEL, "{in}/depth16.npy", "--intrinsics", "0,250,160,120"),
        ("--intrinsics fx", "> 0"),
    ),
    "predict fov backwards": Row(
        ("predict", MODEL, "{in}/cloud.npy", "--fov", "10,-10,-5,5"), ("--fov", "from < to")
    ),
    "predict npy of objects": Row(
        ("predict", MODEL, "{in}/objects.npy"), ("objects.npy", "Python objects")
    ),
    "predict cloud npy of objects": Row(
        ("convert", "{in}/objects.npy", "--out", "{out}/r.npy"), ("objects.npy", "Python objects")
    ),
    "predict --topic of a cloud": Row(
        ("predict", MODEL, "{in}/cloud.npy", "--topic", "/points"),
        ("--topic", "does not apply to a cloud"),
    ),
    "predict bag without the topic": Row(
        ("predict", MODEL, "{in}/run.bag", "--topic", "/lidar"),
        ("--topic", "/lidar", "its sensor topics: /points"),
    ),
    "predict corrupt bag": Row(
        ("predict", MODEL, "{in}/corrupt.bag"), ("INPUT", "corrupt.bag", "not a readable ROS bag")
    ),
    "predict truncated bag": Row(
        ("predict", MODEL, "{in}/truncated.bag", "--out", "{out}/p.jsonl"),
        ("INPUT", "truncated.bag"),
    ),
    "predict bag png folder exists": Row(
        ("predict", MODEL, "{in}/run.bag", "--png", "{in}/a folder"),
        ("--png", "a folder", "--overwrite"),
    ),
    "predict unknown input": Row(
        ("predict", MODEL, "{in}/scene.json"), ("INPUT", "scene.json", "is not a range image")
    ),
    "convert without --out": Row(("convert", "{in}/cloud.npy"), ("--out",)),
    "convert existing out": Row(
        ("convert", "{in}/cloud.npy", "--out", "{in}/existing.npy"),
        ("--out", "existing.npy", "--overwrite"),
    ),
    "convert bag without the topic": Row(
        ("convert", "{in}/run.bag", "--topic", "/lidar", "--out", "{out}/r.npy"),
        ("--topic", "/lidar"),
    ),
    # -- end of real sensor input -----------------------------------------------------------------
    # -- afford learn --learner (issue 24, item 3) ------------------------------------------------
    "learn unknown learner": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "xgb"), ("--learner", "xgb")
    ),
    "learn hgb with search": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "hgb", "--search"),
        ("--search", "--learner svm"),
    ),
    "learn hgb with an SVM flag": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "hgb", "--C", "10"),
        ("--C", "10", "--learner svm only"),
    ),
    "learn hgb seed -1": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "hgb", "--seed", "-1"),
        ("--seed", "-1"),
    ),
    "learn tree features with svm": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--tree-features", "5"),
        ("--tree-features", "5", "--learner hgb only"),
    ),
    "learn hgb tree features 0": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "hgb", "--tree-features", "0"),
        ("--tree-features", "0"),
    ),
    "learn tree models with svm": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--tree-models", "3"),
        ("--tree-models", "3", "--learner hgb only"),
    ),
    "learn hgb tree models 0": Row(
        ("learn", DATA, "--out", "{out}/m.npz", "--learner", "hgb", "--tree-models", "0"),
        ("--tree-models", "0"),
    ),
    # -- end of afford learn --learner ------------------------------------------------------------
    # -- explore --strategy (issue 28, deliverable 1; tests/data/test_active_plan.py) -----------
    "explore unknown strategy": Row(
        (*EXPLORE, "--strategy", "greedy"), ("--strategy", "greedy", "random, active")
    ),
    "explore pool with random": Row(
        (*EXPLORE, "--pool", "8"), ("--pool", "8", "--strategy active only")
    ),
    "explore round with random": Row(
        (*EXPLORE, "--round", "4"), ("--round", "4", "--strategy active only")
    ),
    "explore reselect-every with random": Row(
        (*EXPLORE, "--reselect-every", "2"), ("--reselect-every", "2", "--strategy active only")
    ),
    "explore active round 0": Row(
        (*EXPLORE, "--strategy", "active", "--round", "0"), ("--round", "0", ">= 1")
    ),
    "explore active pool 0": Row(
        (*EXPLORE, "--strategy", "active", "--round", "4", "--pool", "0"), ("--pool", "0", ">= 1")
    ),
    "explore active pool under the round": Row(
        (*EXPLORE, "--strategy", "active", "--round", "8", "--pool", "4"),
        ("--pool", "4", "at least --round (8)"),
    ),
    "explore active one round only": Row(
        (*EXPLORE, "--strategy", "active", "--round", "16"),
        ("--episodes", "20", "two rounds"),
    ),
    "explore active default round, few episodes": Row(
        (*EXPLORE, "--strategy", "active"), ("--episodes", "20", "--round 256")
    ),
    "explore active round across blocks": Row(
        (*EXPLORE, "--strategy", "active", "--round", "10", "--block-size", "4"),
        ("--round", "10", "multiple of --block-size (4)"),
    ),
    "explore active reselect-every 0": Row(
        (*EXPLORE, "--strategy", "active", "--round", "4", "--reselect-every", "0"),
        ("--reselect-every", "0"),
    ),
    "explore active resume of a random dataset": Row(
        (
            *("explore", "--sampler", "clutter", "--episodes", "4", "--seed", "3"),
            *("--out", DATA, "--resume"),
            *("--strategy", "active", "--round", "2", "--block-size", "2"),
        ),
        ("--resume", "exploration strategy", "random there, active here"),
    ),
    # -- end of explore --strategy --------------------------------------------------------------
}


def prepare_sensor_inputs(folder: Path) -> None:
    """The sensor block's inputs: small clouds, depth images, a ROS 1 bag and broken files."""
    from PIL import Image

    cloud = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32) + [2.0, 0.0, 0.0]
    np.save(folder / "cloud.npy", cloud)
    np.save(folder / "abc.npy", np.zeros(4, [("a", "f4"), ("b", "f4"), ("c", "f4")]))
    np.save(folder / "ints.npy", np.ones((4, 3), np.int32))
    np.save(folder / "nans.npy", np.full((4, 3), np.nan, np.float32))
    np.save(folder / "empty.npy", np.zeros((0, 3), np.float32))
    np.save(folder / "objects.npy", np.array([{"x": 1}], dtype=object), allow_pickle=True)
    (folder / "bad.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n1\n"
    )
    (folder / "text.ply").write_text("1 2 3\n")
    (folder / "cut.pcd").write_bytes(
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\n"
        b"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA binary\n" + bytes(20)
    )
    np.save(folder / "depth64.npy", np.ones((24, 32)))
    np.save(folder / "depth16.npy", np.full((24, 32), 2000, np.uint16))
    Image.fromarray(np.full((24, 32), 2000, np.uint16)).save(folder / "depth16.png")
    Image.fromarray(np.full((24, 32), 20, np.uint8)).save(folder / "grey8.png")
    bag = _ros1_bag_bytes(folder)
    (folder / "run.bag").write_bytes(bag)
    (folder / "truncated.bag").write_bytes(bag[: len(bag) // 2])
    (folder / "corrupt.bag").write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 8)


_BAG: list[bytes] = []


def _ros1_bag_bytes(folder: Path) -> bytes:
    """A ROS 1 bag of two small clouds on /points (written once, then copied)."""
    if not _BAG:
        import sys

        sys.path.insert(0, str(Path(__file__).parent / "io"))
        from _bag_writers import write_cloud_bag

        cloud = np.random.default_rng(1).normal(size=(40, 3)) + [2.0, 0.0, 0.0]
        path = write_cloud_bag(folder / "scratch", [cloud, cloud], storage="ros1")
        _BAG.append(path.read_bytes())
        path.unlink()
    return _BAG[0]


def prepare_bounds_inputs(folder: Path) -> None:
    """The inputs of the bounds block: absurd scenes, nested JSON, bad headers, a NaN model."""
    import io
    import json
    import zipfile

    def scene(*objects: dict) -> str:
        return json.dumps({"objects": list(objects)})

    box = {"kind": "box", "center": [0.7, 0.0], "size": [0.3, 0.3, 0.3]}
    (folder / "tiny_mass.json").write_text(scene({**box, "mass_kg": 1e-300}))
    (folder / "huge_box.json").write_text(scene({**box, "size": [1e308, 0.3, 0.3]}))
    gap = {"kind": "gap", "center": [1.0, 0.0], "width": 1e6, "depth": 0.3}
    (folder / "wide_gap.json").write_text(scene(gap))
    ball = {"kind": "sphere", "center": [1.0, 0.0], "radius": 0.01}
    (folder / "crowded.json").write_text(scene(*[ball] * 101))
    (folder / "deep.json").write_text('{"objects": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with open(folder / "huge_header.npy", "wb") as handle:
        header = {"descr": "<f4", "fortran_order": False, "shape": (10**6, 10**6)}
        np.lib.format.write_array_header_1_0(handle, header)
        handle.write(bytes(64))
    (folder / "text.npy").write_text("0.5, 0.7\n0.4, 0.8\n")
    with zipfile.ZipFile(FIXTURES / "model20.npz") as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    metadata = np.load(io.BytesIO(members["metadata.npy"]), allow_pickle=False)
    meta = json.loads(metadata.tobytes().decode())
    meta["training"]["n_samples"] = float("nan")
    buffer = io.BytesIO()
    np.save(buffer, np.frombuffer(json.dumps(meta).encode(), np.uint8))
    members["metadata.npy"] = buffer.getvalue()
    with zipfile.ZipFile(folder / "nan_model.npz", "w") as archive:
        for name, blob in members.items():
            archive.writestr(name, blob)
    bad = folder / "bad_feature_config.zarr"
    shutil.copytree(FIXTURES / "clutter4.zarr", bad)
    root = json.loads((bad / "zarr.json").read_text())
    root["attributes"]["feature_config"] = {"grid": 5}
    (bad / "zarr.json").write_text(json.dumps(root))


@pytest.mark.parametrize("row", ROWS.values(), ids=ROWS.keys())
def test_bad_input_exits_2_with_one_line_and_writes_nothing(row, tmp_path, capsys):
    inputs, outputs = tmp_path / "in", tmp_path / "out"
    prepare_inputs(inputs)
    outputs.mkdir()
    before = snapshot(tmp_path)
    argv = [arg.replace("{in}", str(inputs)).replace("{out}", str(outputs)) for arg in row.argv]

    code = main(argv)

    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2, captured.err
    assert len(lines) == 1 and lines[0].startswith("error: "), captured.err
    assert "Traceback" not in captured.err and "\x1b" not in captured.err
    for needle in row.needles:
        assert needle in lines[0], (needle, lines[0])
    head = named(lines[0])
    assert head is None or head in cli_names(argv), (head, sorted(cli_names(argv)), lines[0])
    assert captured.out == ""
    assert snapshot(tmp_path) == before


#: The first words of click's own usage errors (they name the option in their text).
CLICK_MESSAGES = ("Invalid value for", "No such option", "No such command", "Missing ", "Got ")


def named(line: str) -> str | None:
    """What an ``error: FIELD: reason`` line names: the first word of its field (None for
    click's own usage errors)."""
    text = line.removeprefix("error: ")
    if text.startswith(CLICK_MESSAGES) or ": " not in text:
        return None
    return text.split(": ", 1)[0].split(" ", 1)[0]


def cli_names(argv: list[str]) -> set[str]:
    """The options and arguments (as ``--help`` shows them: ``--out``, ``SCENE``) of the
    command ``argv`` runs: every message must name one of them (issue 27, cause F)."""
    import typer

    from afford.cli import app

    command = typer.main.get_command(app)
    for word in argv:
        if not hasattr(command, "commands") or word not in command.commands:
            break
        command = command.commands[word]
    names = set()
    for param in command.params:
        names.update(param.opts)
        if param.param_type_name == "argument":  # NAME|FILE: either word names it
            names.update((param.metavar or param.name.upper()).removesuffix("...").split("|"))
    return names


# -- learn --iterations: its limit, checked before the fit (issue 10) --------------------------


def test_the_iterations_limit_is_the_episodes_or_the_papers_1000():
    from afford.errors import InputError
    from afford.learning import LearningConfig
    from afford.learning.config import check_iterations, max_iterations

    assert [max_iterations(n) for n in (4, 300, 1000, 5000)] == [1000, 1000, 1000, 5000]
    for m, n in ((1000, 4), (1000, 300), (5000, 5000), ("all", 4), (None, 4)):
        check_iterations(LearningConfig(n_iterations=m), n)
    for m, n in ((1001, 300), (5001, 5000), (100_000, 300)):
        with pytest.raises(InputError, match=f"--iterations: must be at most {max(n, 1000)} on"):
            check_iterations(LearningConfig(n_iterations=m), n, field="--iterations")


def test_learn_refuses_too_many_iterations_before_fitting(tmp_path, monkeypatch):
    """On 300 episodes: 1000 (the paper's) and 300 reach the fit, 100,000 never does."""
    from afford.commands import learning as command
    from afford.errors import InputError
    from afford.learning import LearningConfig

    rng = np.random.default_rng(0)
    data = {
        "X": rng.random((300, 20), dtype=np.float32),
        "Y": rng.integers(0, 2, (300, 7)).astype(np.int8),
        "attrs": {},
        "n_total": 300,
    }
    monkeypatch.setattr(command, "load_training_data", lambda path: data)

    class Fitted(Exception):
        pass

    def fit(*args, **kwargs):
        raise Fitted

    # learn_command imports the fit on first use (afford's start stays free of scikit-learn).
    monkeypatch.setattr("afford.learning.learn", fit)
    for m in (300, 1000, "all"):
        with pytest.raises(Fitted):
            command.learn_command(
                "d.zarr", tmp_path / "m.npz", config=LearningConfig(n_iterations=m)
            )
    with pytest.raises(InputError, match="--iterations: must be at most 1000 on 300"):
        command.learn_command(
            "d.zarr", tmp_path / "m.npz", config=LearningConfig(n_iterations=100_000)
        )
    assert list(tmp_path.iterdir()) == []
