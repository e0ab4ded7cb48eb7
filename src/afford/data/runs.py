"""The configuration of an exploration run, and whether a stored dataset may be continued.

:func:`make_run_config` turns what a caller gives (configs as dataclasses, dicts or nothing,
sampler parameters as a dict) into the :class:`~afford.data.records.RunConfig` whose JSON form
the dataset records; :func:`check_resumable` refuses to continue a dataset written with
anything different.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from afford.data.records import RunConfig
from afford.data.store import run_config_from_attrs
from afford.errors import InputError

__all__ = [
    "check_resumable",
    "config_dict",
    "identity_difference",
    "make_run_config",
    "version_difference",
]


def _robot_cls() -> type:
    from afford.sim.robot import RobotSpec

    return RobotSpec


def _scanner_cls() -> type:
    from afford.geometry import ScannerSpec

    return ScannerSpec


def _sim_cls() -> type:
    from afford.sim.settings import SimConfig

    return SimConfig


def _feature_cls() -> type:
    from afford.perception import FeatureConfig

    return FeatureConfig


#: Per config of a run: its name in errors and a function giving its class (imported late:
#: a worker must be able to limit its threads before NumPy's and Numba's pools start).
CONFIG_CLASSES: dict[str, tuple[str, Callable[[], type]]] = {
    "robot": ("robot", _robot_cls),
    "scanner": ("scanner", _scanner_cls),
    "sim": ("sim", _sim_cls),
    "features": ("feature_config", _feature_cls),
}


def config_dict(value: Any, config_class: Callable[[], type], where: str, strict: bool) -> dict:
    """A config given as None (defaults), a dataclass or a dict, as its full JSON dict.

    With ``strict``, a dict is validated against the config class and completed with its
    defaults, so that a partial dict and the full one give the same dataset; without (a custom
    episode function with configs of its own), a dict is kept as it is.
    """
    from afford.config import from_dict, to_dict

    if where == "scanner":
        # Any sensor of afford.sensors: its dict's "kind" chooses the class (none: the KURT3D).
        from afford.sensors import is_sensor, sensor_from_dict, sensor_to_dict

        if value is None or is_sensor(value):
            return sensor_to_dict(value if value is not None else config_class()())
        if isinstance(value, Mapping) and strict:
            return sensor_to_dict(sensor_from_dict(dict(value), where=where))
    if value is None:
        return to_dict(config_class()())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_dict(value)
    if isinstance(value, Mapping):
        if strict:
            return to_dict(from_dict(config_class(), dict(value), where=where))
        return dict(value)
    raise InputError(where, value, "must be a config dataclass or a dict")


def make_run_config(
    *,
    sampler: str,
    params: Mapping[str, Any] | None,
    seed: int,
    episodes: int,
    block_size: int,
    configs: Mapping[str, Any] | None = None,
    strict: bool = True,
    exploration: dict[str, Any] | None = None,
) -> RunConfig:
    """The run of ``episodes`` episodes of ``sampler`` with ``seed``, as the dataset records it.

    Parameters
    ----------
    sampler : str
        A scene sampler (``afford.sim.samplers.SAMPLERS``); with ``strict`` it must be known.
    params : dict, optional
        Sampler parameters, already parsed (typed values). With ``strict`` they are validated
        and completed with the sampler's defaults, so that a default spelled out or not gives the
        same dataset.
    seed, episodes, block_size : int
    configs : dict, optional
        ``robot``, ``scanner``, ``sim``, ``features``: each a dataclass, a dict or None (the
        defaults).
    strict : bool
        False for a custom episode function: the sampler, parameters and configs are its own
        and are kept as given.
    exploration : dict, optional
        A strategy's settings (``afford.data.active.ActiveSettings.to_attrs``); None: random.

    Raises
    ------
    InputError
        An unknown sampler or parameter, a bad value, params that are not a dict.
    """
    configs = dict(configs or {})
    if params is None:
        params = {}
    if not isinstance(params, Mapping):
        raise InputError(
            "params",
            params,
            "must be a dict of sampler parameters (the command line parses key=value)",
        )
    if strict:
        from afford.config import to_dict
        from afford.sim.samplers import SAMPLERS, resolve_params

        if sampler not in SAMPLERS:
            raise InputError("--sampler", sampler, f"must be one of {', '.join(SAMPLERS)}")
        params = to_dict(resolve_params(sampler, params))
    return RunConfig(
        sampler=sampler,
        params=dict(params),
        seed=seed,
        n_episodes=episodes,
        block_size=block_size,
        **{
            name: config_dict(configs.get(name), config_class, where, strict)
            for name, (where, config_class) in CONFIG_CLASSES.items()
        },
        exploration=exploration,
    )


#: What a refused resume names for each part of the run's identity.
_IDENTITY_NAMES = {
    "n_episodes": "number of episodes (--episodes)",
    "seed": "seed (--seed)",
    "sampler": "sampler (--sampler)",
    "params": "sampler parameters (--param)",
    "robot": "robot spec",
    "scanner": "scanner spec",
    "sim": "sim config",
    "feature_config": "feature config",
    "exploration": "exploration strategy (--strategy, --round, --pool, --reselect-every)",
}


def _difference(mine: Any, theirs: Any) -> str:
    """What differs between a stored part of the identity and this run's, for a message."""
    if mine is None or theirs is None:  # a strategy's settings against random's none
        here, there = (
            (part or {}).get("strategy", "random") if isinstance(part or {}, dict) else part
            for part in (mine, theirs)
        )
        return f" ({there} there, {here} here)"
    if isinstance(mine, dict) and isinstance(theirs, dict):
        keys = sorted(set(mine) | set(theirs))
        diff = [k for k in keys if mine.get(k) != theirs.get(k)][:3]
        return (
            f" ({', '.join(diff)}: {[theirs.get(k) for k in diff]} "
            f"there, {[mine.get(k) for k in diff]} here)"
        )
    return f" ({theirs!r} there, {mine!r} here)"


def identity_difference(
    mine: RunConfig, theirs: RunConfig, *, skip: tuple[str, ...] = ()
) -> str | None:
    """The first part of the run's identity (``RunConfig.identity``) where ``mine`` and
    ``theirs`` (a stored run) differ, named for a message with what differs
    (``"seed (--seed) (1 there, 0 here)"``); None when they agree on every part but ``skip``.

    A random run's identity has no ``exploration``: None on either side reads as random.
    """
    here, there = mine.identity(), theirs.identity()
    for key in [*here, *(k for k in there if k not in here)]:
        if key not in skip and here.get(key) != there.get(key):
            return f"{_IDENTITY_NAMES.get(key, key)}{_difference(here.get(key), there.get(key))}"
    return None


def version_difference(attrs: dict[str, Any]) -> str | None:
    """``"afford X, this is Y"`` (or MuJoCo's) where the dataset of attributes ``attrs`` was
    written with another afford or MuJoCo version than this one, whose episodes would differ;
    None when both are this one's."""
    from afford import versions

    here, there = versions(), attrs.get("versions", {})
    for package in ("afford", "mujoco"):
        if there.get(package) != here.get(package):
            return f"{package} {there.get(package)}, this is {here.get(package)}"
    return None


def check_resumable(path: Path, run: RunConfig, attrs: dict[str, Any]) -> None:
    """Refuse to continue the dataset at ``path`` (attributes ``attrs``) with a different run.

    Raises
    ------
    InputError
        The run's identity (sampler, parameters, seed, episodes, configs), its block size, or the
        afford or MuJoCo version differs from the dataset's; the message names what differs.
    """
    stored = run_config_from_attrs(attrs)
    differs = identity_difference(run, stored)
    if differs is not None:
        raise InputError(
            "--resume", str(path), f"refused: the dataset was written with a different {differs}"
        )
    if run.block_size != stored.block_size:
        raise InputError(
            "--block-size",
            run.block_size,
            f"refused: the dataset at {path} is written in blocks of {stored.block_size}",
        )
    version = version_difference(attrs)
    if version is not None:
        raise InputError(
            "--resume",
            str(path),
            f"refused: the dataset was written with {version}; its episodes would not match",
        )
