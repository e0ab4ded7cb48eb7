"""The one validation layer: pydantic-checked frozen dataclasses, errors as one-line paths."""

from __future__ import annotations

import dataclasses
from typing import Annotated, Literal

import pytest
from pydantic import Field

from afford.errors import InputError
from afford.validation import Float, PositiveFloat, Str, from_dict, frozen, to_dict


@frozen
class _Box:
    kind: Literal["box"] = "box"
    center: tuple[Float, Float]
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]


@frozen
class _Ball:
    kind: Literal["ball"] = "ball"
    radius: PositiveFloat

    def __post_init__(self) -> None:
        if self.radius > 5:
            raise InputError("radius", self.radius, "must be at most 5")


@frozen
class _Scene:
    objects: tuple[Annotated[_Box | _Ball, Field(discriminator="kind")], ...] = ()
    name: Str = ""


def test_python_construction_normalises_and_stays_a_dataclass():
    box = _Box(center=[1, 2], size=(1, 1, 1))
    assert box.center == (1.0, 2.0) and isinstance(box.center, tuple)
    assert all(isinstance(v, float) for v in box.size)
    assert dataclasses.replace(box, center=(3, 4)).center == (3.0, 4.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        box.center = (0.0, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(center=[1, 2], size=(1, -0.1, 1)), "size[1]: must be > 0"),
        (dict(center=[1, "2"], size=(1, 1, 1)), "center[1]: must be a number (got '2')"),
        (dict(center=[1, float("nan")], size=(1, 1, 1)), "center[1]: must be finite"),
        (dict(center=[1, 2], size=(1, 1, 1), colour=3), "colour: unknown field"),
        (dict(size=(1, 1, 1)), "center: missing field"),
    ],
)
def test_python_construction_refuses_with_the_path(kwargs, message):
    with pytest.raises(InputError) as caught:
        _Box(**kwargs)
    assert str(caught.value).startswith(message)


@pytest.mark.parametrize(
    ("objects", "message"),
    [
        (
            [
                {"kind": "box", "center": [0, 0], "size": [1, 1, 1]},
                {"kind": "box", "center": [0, 0], "size": [1, -0.1, 1]},
            ],
            "scene.objects[1].size[1]: must be > 0.0 (got -0.1)",
        ),
        ([{"kind": "cone"}], "scene.objects[0]: unknown kind; expected one of box, ball"),
        ([{"kind": "ball", "radius": 9}], "scene.objects[0].radius: must be at most 5 (got 9.0)"),
        ([{"center": [0, 0]}], "scene.objects[0]: missing field kind"),
        ([{"kind": "ball", "radius": True}], "scene.objects[0].radius: must be a number"),
    ],
)
def test_nested_json_errors_name_the_whole_path(objects, message):
    with pytest.raises(InputError) as caught:
        from_dict(_Scene, {"objects": objects}, where="scene")
    assert str(caught.value).startswith(message)


def test_round_trip_through_plain_dicts():
    scene = from_dict(_Scene, {"objects": [{"kind": "ball", "radius": 1}], "name": "x"})
    assert to_dict(scene) == {"objects": [{"kind": "ball", "radius": 1.0}], "name": "x"}
    assert from_dict(_Scene, to_dict(scene)) == scene
    with pytest.raises(InputError, match="config: must be a JSON object"):
        from_dict(_Scene, [1, 2])
