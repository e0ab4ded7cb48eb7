"""Scene files (afford.io.scenes): 0.2.0's files load to equal scenes; writes are atomic, safe."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import afford
from afford.errors import InputError
from afford.io.scenes import load_scene, save_scene
from afford.sim.samplers import sample_scene
from afford.sim.scene import Box, Chair, Gap, Scene, Sphere, Table

FIXTURES = Path(__file__).parent / "fixtures"


def written_by_020(name: str) -> dict:
    return json.loads((FIXTURES / name).read_text())


def test_a_sampled_scene_written_by_020_loads_to_the_same_scene():
    path = FIXTURES / "furniture_seed4_v020.json"
    assert written_by_020(path.name)["versions"]["afford"] == "0.2.0"
    scene = load_scene(path)
    assert scene == sample_scene("furniture", seed=4)
    stored = written_by_020(path.name)
    del stored["versions"]
    assert scene.to_dict() == stored  # the same dict, key for key, float for float


def test_every_kind_written_by_020_loads_and_writes_back_the_same_dict(tmp_path):
    stored = written_by_020("every_kind_v020.json")
    scene = load_scene(FIXTURES / "every_kind_v020.json")
    kinds = [o.kind for o in scene.objects]
    assert kinds == [o["kind"] for o in stored["objects"]]
    assert {"box", "sphere", "cylinder", "ramp", "gap", "hanging_box", "table", "chair"} <= set(
        kinds
    )
    assert isinstance(scene.objects[-1], Chair) and scene.objects[-1].yaw_deg == -90.0
    assert scene.objects[0].center == (1.0, 0.30000000000000004)  # floats survive exactly
    again = json.loads(save_scene(scene, tmp_path / "again.json").read_text())
    assert again.pop("versions")["afford"] == afford.__version__
    del stored["versions"]
    assert again == stored


def test_save_refuses_to_overwrite_and_needs_an_existing_folder(tmp_path):
    one = Scene(objects=(Box(center=(1.0, 0.0), size=(0.3, 0.3, 0.3)),))
    two = Scene(objects=(Sphere(center=(0.6, 0.1), radius=0.1),), name="two")
    path = save_scene(one, tmp_path / "s.json")
    with pytest.raises(InputError, match="exists"):
        save_scene(two, path)
    assert load_scene(path) == one
    save_scene(two, path, overwrite=True)
    assert load_scene(path) == two
    with pytest.raises(InputError, match="folder does not exist"):
        save_scene(one, tmp_path / "absent" / "s.json")
    # Atomic: no temporary file is left beside the output.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]


def test_load_names_the_file_when_the_file_is_the_problem(tmp_path):
    with pytest.raises(InputError) as info:
        load_scene(tmp_path / "absent.json")
    assert str(info.value).startswith("scene: no such file (got '")
    assert "absent.json" in str(info.value)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError) as info:
        load_scene(bad)
    assert info.value.field == "scene" and info.value.value == str(bad)
    assert info.value.reason.startswith("not JSON")
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputError, match="cannot read"):
        load_scene(binary)
    with pytest.raises(InputError, match="cannot read"):
        load_scene(tmp_path)  # a folder


@pytest.mark.parametrize(
    ("document", "message"),
    [
        (
            {
                "objects": [
                    {"kind": "box", "center": [1, 0], "size": [0.3, 0.3, 0.3]},
                    {"kind": "box", "center": [1, 0], "size": [0.3, -0.1, 0.3]},
                ]
            },
            "objects[1].size[1]: must be > 0.0 (got -0.1)",
        ),
        (
            {"objects": [{"kind": "sphere", "center": [1, 0], "radius": "big"}]},
            "objects[0].radius: must be a number (got 'big')",
        ),
        (
            {
                "objects": [
                    {
                        "kind": "table",
                        "center": [1, 0],
                        "height": 0.7,
                        "top_size": [1, 1],
                        "bar_height": 0.2,
                    }
                ]
            },
            "objects[0].bar_height: only iron tables have bars (got 0.2)",
        ),
        (
            {"objects": [{"kind": "pyramid", "center": [1, 0]}]},
            "objects[0]: unknown kind; expected one of box, sphere, cylinder, ramp, gap, "
            "hanging_box, table, chair",
        ),
        (
            {"objects": [{"kind": "box", "center": [1, 0], "size": [1, 1, 1], "colour": "red"}]},
            "objects[0].colour: unknown field (got 'red')",
        ),
        ({"format_version": 2, "objects": []}, "format_version: unsupported; this afford reads 1"),
    ],
)
def test_bad_files_give_one_line_naming_the_path(tmp_path, document, message):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(document))
    with pytest.raises(InputError) as info:
        load_scene(path)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


def test_a_file_round_trips_every_kind_exactly(tmp_path):
    scene = Scene(
        objects=(
            Table(
                center=(1.5, 0.9),
                height=0.72,
                top_size=(1.0, 0.6),
                leg_thickness=0.025,
                variant="iron",
                bar_height=0.3,
            ),
            Gap(center=(3.0, 0.0), width=0.2, depth=0.3, yaw_deg=10.0),
        ),
        name="x",
        params={"note": [1, 2.5, None, True, {"deep": "yes"}]},
    )
    assert load_scene(save_scene(scene, tmp_path / "s.json")) == scene
