"""A model file's metadata validated whole by schema after its checksum (issue 27, cause C).

Anyone can recompute the checksum, so each file here is edited and re-checksummed: the edit
must be refused at loading, naming the metadata field, never reach predict or evaluate as an
``AttributeError``. Files of every kind and version the loader reads: 0.2.0's version 1, the
``svm`` kind (version 2) and the ``hgb`` kind (version 3).
"""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from afford.cli import main
from afford.errors import InputError
from afford.io import models
from afford.io.models import read_model, save_model

ROOT = Path(__file__).parents[2]
FILES = {
    "v1": ROOT / "tests" / "fixtures" / "v020" / "model20.npz",
    "svm": ROOT / "src" / "afford" / "pretrained" / "general.npz",
    "hgb": ROOT / "src" / "afford" / "pretrained" / "rooms.npz",
}


def rechecksummed(source: Path, target: Path, edit: Callable[[dict], None]) -> Path:
    """A copy of the model ``source`` with its metadata edited and its checksum recomputed."""
    with zipfile.ZipFile(source) as archive:
        members = {
            name.removesuffix(".npy"): np.load(io.BytesIO(archive.read(name)), allow_pickle=False)
            for name in archive.namelist()
        }
    meta = json.loads(members.pop("metadata").tobytes())
    edit(meta)
    meta.pop("checksum", None)
    meta["checksum"] = {"algorithm": "sha256", "hex": models._checksum(meta, members)}
    members["metadata"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    target.write_bytes(buffer.getvalue())
    return target


def put(*path: str | int, value: object) -> Callable[[dict], None]:
    def edit(meta: dict) -> None:
        node = meta
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value

    return edit


EDITS = {
    "training is 7": (put("training", value=7), "metadata training: must be a JSON object"),
    "robot is 5": (put("robot", value=5), "metadata robot: must be a JSON object"),
    "robot with an unknown field": (put("robot", "wings", value=2), "robot.wings: unknown field"),
    "robot of negative height": (
        put("robot", "scanner_height_m", value=-1.0),
        "robot.scanner_height_m: must be > 0",
    ),
    "scanner is a string": (put("scanner", value="x"), "metadata scanner: must be a JSON object"),
    "scanner range 0": (put("scanner", "max_range_m", value=0), "scanner.max_range_m"),
    "feature_config is 7": (put("feature_config", value=7), "metadata feature_config"),
    "feature_config grid 0": (put("feature_config", "grid_size", value=0), "grid_size"),
    # Refused before the checksum: its arrays are larger than no behaviours allow.
    "behaviours empty": (put("behaviours", value=[]), "for 0 behaviours"),
    "behaviour name 7": (put("behaviours", 0, "name", value=7), "behaviours[0].name"),
    "behaviour index moved": (put("behaviours", 1, "index", value=5), "behaviours[1].index"),
    "rotation 1e9": (put("behaviours", 0, "rotation_deg", value=1e9), "rotation_deg: must be <="),
    "class counts short": (
        put("training", "class_counts", value=[[1, 2]]),
        "training.class_counts: must hold one per behaviour",
    ),
    "class count negative": (
        put("training", "class_counts", 0, 0, value=-3),
        "training.class_counts[0][0]: must be >= 0",
    ),
    "cv is a number": (put("cv", value=3), "metadata cv: must be a list"),
    "search too long": (put("search", value=[None] * 9), "search: must hold one per behaviour"),
    "n_samples text": (put("training", "n_samples", value="many"), "training.n_samples"),
    "versions a list": (put("versions", value=[]), "metadata versions"),
    "kind a list": (put("kind", value=[]), "model kind []"),
    "single_output 1": (put("single_output", value=1), "single_output: must be true or false"),
    "unknown top-level field": (put("payload", value="run me"), "payload: unknown field"),
}


@pytest.mark.parametrize("kind", FILES)
@pytest.mark.parametrize("edit, needle", EDITS.values(), ids=EDITS.keys())
def test_a_rechecksummed_edit_is_refused_at_loading_naming_the_field(kind, edit, needle, tmp_path):
    bad = rechecksummed(FILES[kind], tmp_path / "edited.npz", edit)
    with pytest.raises(InputError) as error:
        read_model(bad)
    text = str(error.value)
    assert text.startswith("model: ") and "\n" not in text and "edited.npz" in text
    assert needle in text, text


@pytest.mark.parametrize(
    "argv",
    [
        ("predict", "{model}", "{range}"),
        ("evaluate", "{model}", str(ROOT / "tests" / "fixtures" / "v020" / "clutter4.zarr")),
        ("convert", "{range}", "--model", "{model}", "--out", "{out}"),
    ],
    ids=["predict", "evaluate", "convert"],
)
@pytest.mark.parametrize("field", ["training", "robot"])
def test_the_commands_refuse_it_with_one_line_and_exit_2(argv, field, tmp_path, capsys):
    model = rechecksummed(FILES["svm"], tmp_path / "m.npz", put(field, value=7))
    np.save(tmp_path / "range.npy", np.full((360, 360), 3.0, np.float32))
    paths = {"{model}": str(model), "{range}": str(tmp_path / "range.npy")}
    paths["{out}"] = str(tmp_path / "out.npy")
    code = main([paths.get(arg, arg) for arg in argv])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert f"metadata {field}: must be a JSON object" in err and "internal" not in err
    assert not (tmp_path / "out.npy").exists()


def test_save_model_refuses_what_read_model_would_refuse(tmp_path):
    saved = read_model(FILES["svm"])
    provenance = dict(saved.provenance, robot={"wings": 2})
    with pytest.raises(InputError, match="model metadata robot.wings: unknown field"):
        save_model(saved.model, tmp_path / "m.npz", provenance=provenance)
    assert not (tmp_path / "m.npz").exists()


def test_a_robot_recorded_in_part_is_compared_whole():
    """A robot of defaults that leaves fields out is the default robot, not "another body"; a
    changed field is named (never an empty list)."""
    from afford.commands.navigation import check_model_body
    from afford.geometry import ScannerSpec
    from afford.sim.robot import RobotSpec

    saved = read_model(FILES["svm"])
    part = dict(saved.provenance, robot={"scanner_height_m": RobotSpec().scanner_height_m})
    partial = models.SavedModel(saved.model, part, saved.metadata)
    check_model_body(partial, RobotSpec(), ScannerSpec(), path="m.npz")
    with pytest.raises(InputError, match=r"differs in scanner_height_m\)"):
        check_model_body(partial, RobotSpec(scanner_height_m=0.6), ScannerSpec(), path="m.npz")
