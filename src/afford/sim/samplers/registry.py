"""The named scene samplers, and :func:`sample_scene`, which draws a scene from one of them.

A sampler is a name, a parameter class (:mod:`afford.sim.samplers.params`) and a draw
(:mod:`afford.sim.samplers.draws`). The scene it returns records the sampler's name and its
resolved parameters, so ``sample_scene(scene.sampler, seed=s, params=scene.params)`` draws it
again.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.sim.samplers.draws import (
    DrawnRoom,
    draw_clutter,
    draw_furniture,
    draw_gap,
    draw_hanging,
    draw_office,
    draw_ramp,
)
from afford.sim.samplers.params import (
    ClutterParams,
    FurnitureParams,
    GapParams,
    HangingParams,
    OfficeAheadParams,
    OfficeParams,
    RampParams,
)
from afford.sim.samplers.ramp_ascent import RampAscentParams, draw_ramp_ascent
from afford.sim.samplers.simple import SimpleParams, draw_simple
from afford.sim.scene import Scene, SceneObject
from afford.validation import NonNegativeInt, from_dict, to_dict, validate

__all__ = ["Sampler", "SAMPLERS", "SeedLike", "get_sampler", "resolve_params", "sample_scene"]

SeedLike = int | np.random.SeedSequence | np.random.Generator


@dataclass(frozen=True)
class Sampler:
    """A named scene sampler: its parameter dataclass and the function that draws objects (or,
    for a room, a :class:`~afford.sim.samplers.draws.DrawnRoom`: objects, room and start)."""

    name: str
    params: type
    draw: Callable[[np.random.Generator, Any], list[SceneObject] | DrawnRoom]
    summary: str


SAMPLERS: dict[str, Sampler] = {
    s.name: s
    for s in (
        Sampler(
            "clutter",
            ClutterParams,
            draw_clutter,
            "0-12 boxes, spheres, upright and lying cylinders ahead (paper 5.1)",
        ),
        Sampler(
            "hanging",
            HangingParams,
            draw_hanging,
            "0-12 boxes of 5-20 cm fixed in the 1 m^3 ahead (paper 5.2.1)",
        ),
        Sampler("ramp", RampParams, draw_ramp, "one ramp at a random pose and slope (paper 5.2.2)"),
        Sampler(
            "ramp-ascent",
            RampAscentParams,
            draw_ramp_ascent,
            "one ramp met on its ascent, 0-20 cm beyond the body (Table 1's bearing)",
        ),
        Sampler(
            "gap", GapParams, draw_gap, "one trench 10-100 cm ahead, 0-45 cm wide (paper 5.2.3)"
        ),
        Sampler(
            "simple",
            SimpleParams,
            draw_simple,
            "clutter's objects with fixed posts, bars, slabs and blocks ahead (generalisation)",
        ),
        Sampler(
            "furniture",
            FurnitureParams,
            draw_furniture,
            "one wooden table, iron table or chair (paper 5.4.2)",
        ),
        Sampler(
            "office",
            OfficeParams,
            draw_office,
            "a walled room of office objects and the robot's start pose in it (paper 5.5)",
        ),
        Sampler(
            "office-ahead",
            OfficeAheadParams,
            draw_office,
            "office's room with half its objects in the robot's way, from near poses (rooms)",
        ),
    )
}


def get_sampler(name: Any) -> Sampler:
    """The sampler called ``name``.

    Raises
    ------
    InputError
        For a name that is not a key of :data:`SAMPLERS` (field ``sampler``).
    """
    if not isinstance(name, str) or name not in SAMPLERS:
        raise InputError("sampler", name, f"unknown sampler; expected one of {', '.join(SAMPLERS)}")
    return SAMPLERS[name]


def _generator(seed: Any) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, np.integer):
        seed = int(seed)
    return np.random.default_rng(validate(NonNegativeInt, seed, where="seed"))


def resolve_params(name: str, params: Mapping[str, object] | None = None) -> Any:
    """The sampler's parameter dataclass with ``params`` overriding its defaults.

    Raises
    ------
    InputError
        For an unknown sampler, an unknown parameter or a bad value (field ``params.<name>``).
    """
    sampler = get_sampler(name)
    if params is None:
        params = {}
    if not isinstance(params, Mapping):
        raise InputError("params", params, "must be a mapping of parameter names to values")
    return from_dict(sampler.params, dict(params), where="params")


def sample_scene(name: str, *, seed: SeedLike, params: Mapping[str, object] | None = None) -> Scene:
    """Draw a random scene from the named sampler.

    Parameters
    ----------
    name : str
        A key of :data:`SAMPLERS`: ``clutter``, ``hanging``, ``ramp``, ``ramp-ascent``, ``gap``,
        ``simple``, ``furniture``, ``office`` or ``office-ahead``.
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        The only source of randomness. A Generator is used (and advanced) as given.
    params : mapping, optional
        Overrides of the sampler's parameter dataclass fields (Python values; tuples may be
        lists). Command-line ``key=value`` strings are converted by
        :func:`afford.commands.params.parse_sampler_params`.

    Returns
    -------
    Scene
        With ``sampler=name`` and ``params`` the resolved parameters (all fields, as JSON data);
        ``office`` also sets the scene's ``room`` and ``start``.

    Raises
    ------
    InputError
        For an unknown sampler or parameter, a bad value or a bad seed.
    """
    sampler = get_sampler(name)
    resolved = resolve_params(name, params)
    rng = _generator(seed)
    drawn = sampler.draw(rng, resolved)
    label = f"{name} seed={seed}" if isinstance(seed, int | np.integer) else name
    room = start = None
    if isinstance(drawn, DrawnRoom):
        drawn, room, start = drawn.objects, drawn.room, drawn.start
    return Scene(
        objects=tuple(drawn),
        name=label,
        sampler=name,
        params=to_dict(resolved),
        room=room,
        start=start,
    )
