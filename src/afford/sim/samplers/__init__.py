"""Named random scene samplers (paper sections 5.1, 5.2.1-5.2.3, 5.4.2, 5.5).

- :mod:`~afford.sim.samplers.params`: each sampler's frozen, validated parameters;
- :mod:`~afford.sim.samplers.draws`: the draws (all randomness from the seed given);
- :mod:`~afford.sim.samplers.ramp_ascent`: ``ramp-ascent``, ramp's ramps on their ascent;
- :mod:`~afford.sim.samplers.simple`: ``simple``, clutter with fixed boxes (generalisation);
- :mod:`~afford.sim.samplers.registry`: the names, :func:`sample_scene`, :func:`resolve_params`.
"""

from afford.sim.samplers.params import (
    CLUTTER_TYPES,
    FURNITURE_TYPES,
    ClutterParams,
    FurnitureParams,
    GapParams,
    HangingParams,
    OfficeAheadParams,
    OfficeParams,
    RampParams,
)
from afford.sim.samplers.ramp_ascent import RampAscentParams
from afford.sim.samplers.registry import (
    SAMPLERS,
    Sampler,
    get_sampler,
    resolve_params,
    sample_scene,
)
from afford.sim.samplers.simple import FIXED_TYPES, SimpleParams

__all__ = [
    "ClutterParams",
    "HangingParams",
    "RampParams",
    "RampAscentParams",
    "GapParams",
    "FurnitureParams",
    "OfficeParams",
    "OfficeAheadParams",
    "SimpleParams",
    "FIXED_TYPES",
    "CLUTTER_TYPES",
    "FURNITURE_TYPES",
    "Sampler",
    "SAMPLERS",
    "get_sampler",
    "resolve_params",
    "sample_scene",
]
