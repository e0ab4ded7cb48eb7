"""Navigation controllers (paper 5.5, Figure 10): an observation in, a decision out.

Each step of a navigation run the robot scans, a model predicts the seven affordances, and a
controller decides what to do; the world then executes it under physics. Nothing here knows a
simulator: a controller reads plain arrays (:class:`Observation`) and returns plain numbers
(:class:`Decision`), on a real robot as in the simulation.

The controllers (docs/navigation.md gives the reasons for each rule):

* ``aggressive`` (Figure 10a): the first afforded behaviour in :data:`PRIORITY` (forward, then
  the smallest turns, left before right).
* ``cautious`` (Figure 10b): only where at least two neighbouring behaviours are afforded,
  head for the average direction of the longest run of them (ties: the smallest turn, then
  left); a lone afforded behaviour is refused.
* ``avoid``: the costmap baseline; a behaviour is blocked when any return lies in its swept
  corridor (:func:`afford.control.corridor.corridor_blocked`), then the aggressive priority.
* ``random``: a uniformly random behaviour each step (seeded).
* ``oracle``: the aggressive priority over what truly succeeds in physics from this state.

When nothing usable is afforded every controller recovers the same way: it turns in place by
``recovery_deg`` (:data:`RECOVERY_DEG`, 140 deg left) and drives nothing.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M, N_BEHAVIOURS
from afford.control.corridor import BodyShape, CorridorConfig, body_shape, corridor_blocked
from afford.errors import InputError
from afford.geometry import ScannerSpec

__all__ = [
    "CONTROLLER_NAMES",
    "DECISION_KINDS",
    "NEEDS",
    "PRIORITY",
    "RECOVERY_DEG",
    "AggressiveController",
    "AvoidController",
    "CautiousController",
    "Controller",
    "Decision",
    "Observation",
    "OracleController",
    "RandomController",
    "afforded_runs",
    "behaviour_decision",
    "make_controller",
    "recovery_decision",
]

#: Behaviour indices in the order the aggressive controllers query them: forward (3), then the
#: smallest turns, left (positive) before right at each size.
PRIORITY: tuple[int, ...] = (3, 4, 2, 5, 1, 6, 0)
#: Turn in place (deg, positive = left) when nothing usable is afforded. 140 deg = 7 x 20 deg:
#: the seven headings seen after it are all new (they span -60..+60 deg around the new
#: heading, 80..200 deg of the old), and since gcd(140, 360) = 20 successive recoveries visit
#: every heading of the 20 deg lattice (all 18 after 18 turns) before repeating any view.
RECOVERY_DEG = 140.0
#: What a decision is: one of the seven behaviours, a heading between two of them (rotate,
#: then drive the behaviours' distance), or the recovery turn (rotate only).
DECISION_KINDS = ("behaviour", "heading", "recovery")
#: The observation fields each ``needs`` entry names.
NEEDS = {"prediction": "afforded", "physics": "truly_afforded", "image": "range_image"}
CONTROLLER_NAMES = ("aggressive", "cautious", "avoid", "random", "oracle")


def _flags(value: Any, field: str) -> np.ndarray | None:
    """``value`` as a read-only (7,) bool array: booleans, or numbers that are 0 or 1."""
    if value is None:
        return None
    array = np.asarray(value)
    numeric = np.issubdtype(array.dtype, np.number) and bool(np.isin(array, (0, 1)).all())
    if array.shape != (N_BEHAVIOURS,) or not (array.dtype == bool or numeric):
        raise InputError(field, value, f"must be {N_BEHAVIOURS} booleans")
    flags = array.astype(bool)
    flags.setflags(write=False)
    return flags


@dataclasses.dataclass(frozen=True, kw_only=True)
class Observation:
    """What a controller sees at one step (any field may be absent: ``None``).

    A plain frozen dataclass (not a validated :func:`afford.validation.frozen` one): it holds
    arrays, built once a step; its fields are checked and stored as read-only copies here.

    Parameters
    ----------
    range_image : ndarray, shape (360, 360) float32, or None
        The scan (metres; ``max_range_m`` = no return), read by ``avoid``.
    afforded : ndarray, shape (7,), bool, or None
        The model's predictions, behaviour 0 (turn -60) to 6 (turn +60); read by
        ``aggressive`` and ``cautious``.
    margins : ndarray, shape (7,), float, or None
        The model's margins (positive = afforded), for the records; no controller reads them.
    truly_afforded : ndarray, shape (7,), bool, or None
        Whether each behaviour, tried in physics from the current state, succeeds; read by
        ``oracle`` only.
    failed_here : ndarray, shape (7,), bool, or None
        The behaviours that head where a motion already failed from about here
        (:class:`afford.control.memory.FailureMemory`): every controller but ``random`` takes
        them as not afforded, whatever it perceives.
    """

    range_image: np.ndarray | None = None
    afforded: np.ndarray | None = None
    margins: np.ndarray | None = None
    truly_afforded: np.ndarray | None = None
    failed_here: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.range_image is not None:
            image = np.array(self.range_image, dtype=np.float32)
            if image.ndim != 2:
                raise InputError(
                    "observation.range_image", image.shape, "must be a 2-D range image"
                )
            image.setflags(write=False)
            object.__setattr__(self, "range_image", image)
        for name in ("afforded", "truly_afforded", "failed_here"):
            object.__setattr__(self, name, _flags(getattr(self, name), f"observation.{name}"))
        if self.margins is not None:
            margins = np.array(self.margins, dtype=np.float64)
            if margins.shape != (N_BEHAVIOURS,) or not np.isfinite(margins).all():
                raise InputError(
                    "observation.margins", self.margins, f"must be {N_BEHAVIOURS} finite numbers"
                )
            margins.setflags(write=False)
            object.__setattr__(self, "margins", margins)


@dataclasses.dataclass(frozen=True, kw_only=True)
class Decision:
    """What a controller decided: turn in place by ``rotate_deg``, then drive ``drive_m``.

    Parameters
    ----------
    rotate_deg : float
        Turn in place about the body centre (deg, positive = left), relative to the current
        heading.
    drive_m : float
        Straight drive after the turn (m): the behaviours' 0.70, or 0 for the recovery.
    behaviour : int or None
        The behaviour index (0..6) when the decision is exactly one of the seven, else None.
    kind : {"behaviour", "heading", "recovery"}
        One of the seven behaviours; a heading between behaviours (the cautious controller's
        average of an even run, e.g. +10 deg); the recovery turn.
    considered : tuple of 7 bool
        What the controller took as afforded (for the records): the predictions, the oracle's
        physics, the avoider's unblocked corridors, all True for ``random``. Any 7 booleans
        (an array too) are accepted and stored as a tuple, so that a decision is plain,
        comparable, hashable data.
    group : tuple of int
        The behaviours the decision stands for: ``(behaviour,)``, the cautious controller's
        run (``(3, 4)`` for +10 deg), or ``()`` for the recovery.
    """

    rotate_deg: float
    drive_m: float
    behaviour: int | None
    kind: str
    considered: tuple[bool, ...]
    group: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in DECISION_KINDS:
            raise InputError("decision.kind", self.kind, f"must be one of {DECISION_KINDS}")
        motion = (self.rotate_deg, self.drive_m)
        if not all(
            isinstance(v, int | float | np.number) and not isinstance(v, bool) and math.isfinite(v)
            for v in motion
        ):
            raise InputError("decision", motion, "rotate_deg and drive_m must be finite numbers")
        object.__setattr__(self, "rotate_deg", float(self.rotate_deg))
        object.__setattr__(self, "drive_m", float(self.drive_m))
        if (self.behaviour is None) == (self.kind == "behaviour"):
            raise InputError(
                "decision.behaviour", self.behaviour, "is set exactly when kind is 'behaviour'"
            )
        if self.behaviour is not None and (
            isinstance(self.behaviour, bool) or self.behaviour not in range(N_BEHAVIOURS)
        ):
            raise InputError("decision.behaviour", self.behaviour, "must be 0..6 or None")
        if self.behaviour is not None:
            object.__setattr__(self, "behaviour", int(self.behaviour))
        considered = _flags(self.considered, "decision.considered")
        object.__setattr__(self, "considered", tuple(bool(f) for f in considered))
        object.__setattr__(self, "group", tuple(int(i) for i in self.group))


def behaviour_decision(index: int, considered: np.ndarray) -> Decision:
    """Execute behaviour ``index`` as it is: its turn, then the drive."""
    return Decision(
        rotate_deg=BEHAVIOUR_ANGLES_DEG[index],
        drive_m=DRIVE_DISTANCE_M,
        behaviour=int(index),
        kind="behaviour",
        considered=considered,
        group=(int(index),),
    )


def recovery_decision(rotate_deg: float, considered: np.ndarray) -> Decision:
    """The recovery: turn in place by ``rotate_deg``, drive nothing."""
    return Decision(
        rotate_deg=float(rotate_deg),
        drive_m=0.0,
        behaviour=None,
        kind="recovery",
        considered=considered,
    )


def afforded_runs(afforded: np.ndarray) -> list[tuple[int, ...]]:
    """Maximal runs of adjacent afforded behaviours, in index order.

    ``[F, T, F, T, T, T, F]`` -> ``[(1,), (3, 4, 5)]``.
    """
    runs: list[tuple[int, ...]] = []
    current: list[int] = []
    for index, flag in enumerate(afforded):
        if flag:
            current.append(index)
        elif current:
            runs.append(tuple(current))
            current = []
    if current:
        runs.append(tuple(current))
    return runs


def _check_recovery(recovery_deg: float) -> float:
    if (
        isinstance(recovery_deg, bool)
        or not isinstance(recovery_deg, int | float)
        or not math.isfinite(recovery_deg)
        or recovery_deg == 0
        or abs(recovery_deg) > 180
    ):
        raise InputError(
            "recovery_deg", recovery_deg, "must be a non-zero number of degrees in -180..180"
        )
    return float(recovery_deg)


class Controller:
    """A navigation controller: ``decide(observation) -> Decision``.

    Attributes
    ----------
    name : str
        One of :data:`CONTROLLER_NAMES` for the built-in ones.
    needs : frozenset of str
        The observation a controller reads: ``"prediction"`` (``afforded``), ``"physics"``
        (``truly_afforded``), ``"image"`` (``range_image``); the loop computes only these (the
        oracle's trials in physics are costly).
    recovery_deg : float
        The recovery turn (deg, positive = left).
    """

    name: ClassVar[str] = "controller"
    needs: ClassVar[frozenset[str]] = frozenset()

    def __init__(self, *, recovery_deg: float = RECOVERY_DEG) -> None:
        self.recovery_deg = _check_recovery(recovery_deg)

    def reset(self, seed: int | None = None) -> None:
        """Start a new run (``seed``: see :class:`RandomController`; the others keep no
        state)."""

    def decide(self, observation: Observation) -> Decision:
        """The decision for one observation; raises :class:`InputError` when a field that
        :attr:`needs` names is missing."""
        for need in sorted(self.needs):
            field = NEEDS[need]
            if getattr(observation, field) is None:
                raise InputError(
                    f"observation.{field}", None, f"the {self.name} controller needs it"
                )
        if observation.failed_here is not None and observation.failed_here.any():
            # What the robot felt overrides what it perceives.
            felt = ~observation.failed_here
            masked = {
                name: getattr(observation, name) & felt
                for name in ("afforded", "truly_afforded")
                if getattr(observation, name) is not None
            }
            observation = dataclasses.replace(observation, **masked)
        return self.choose(observation)

    def choose(self, observation: Observation) -> Decision:
        """The decision, once :meth:`decide` has checked the observation (override this)."""
        raise NotImplementedError

    def recover(self, considered: np.ndarray) -> Decision:
        """The recovery turn, the same for every controller."""
        return recovery_decision(self.recovery_deg, considered)

    def first_by_priority(self, considered: np.ndarray) -> Decision:
        """The first behaviour of :data:`PRIORITY` in ``considered``, or the recovery."""
        for index in PRIORITY:
            if considered[index]:
                return behaviour_decision(index, considered)
        return self.recover(considered)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(recovery_deg={self.recovery_deg})"


class AggressiveController(Controller):
    """Figure 10a: execute the first afforded behaviour in :data:`PRIORITY`."""

    name = "aggressive"
    needs = frozenset({"prediction"})

    def choose(self, observation: Observation) -> Decision:
        return self.first_by_priority(observation.afforded)


class CautiousController(Controller):
    """Figure 10b: move only where at least two neighbouring behaviours are afforded.

    Of the runs of >= 2 adjacent afforded behaviours it takes the longest and heads in its
    average direction (``{3, 4}`` -> +10 deg, ``{2, 3, 4}`` -> 0 deg), then drives the
    behaviours' 0.70 m. Runs of equal length: the one of smallest turn, then the left one
    (positive heading). No such run (nothing afforded, or only lone behaviours such as
    ``{3}`` or ``{1, 3, 5}``): the recovery.
    """

    name = "cautious"
    needs = frozenset({"prediction"})

    def choose(self, observation: Observation) -> Decision:
        afforded = observation.afforded
        runs = [run for run in afforded_runs(afforded) if len(run) >= 2]
        if not runs:
            return self.recover(afforded)

        def heading(run: tuple[int, ...]) -> float:
            return float(np.mean([BEHAVIOUR_ANGLES_DEG[i] for i in run]))

        best = min(runs, key=lambda run: (-len(run), abs(heading(run)), -heading(run)))
        if len(best) % 2:
            middle = best[len(best) // 2]
            decision = behaviour_decision(middle, afforded)
            return dataclasses.replace(decision, group=best)
        return Decision(
            rotate_deg=heading(best),
            drive_m=DRIVE_DISTANCE_M,
            behaviour=None,
            kind="heading",
            considered=afforded,
            group=best,
        )


class AvoidController(Controller):
    """The costmap baseline: blocked where any return lies in a behaviour's swept corridor
    (:func:`afford.control.corridor.corridor_blocked`, from the range image alone), then the
    aggressive priority over the unblocked ones.

    Parameters
    ----------
    body : BodyShape or a RobotSpec-like object, optional
        The robot's outline (default: the KURT3D body).
    scanner : ScannerSpec, optional
        The scanner that took the images (default ``ScannerSpec()``).
    corridor : CorridorConfig, optional
        The thresholds (margin, floor, height margin).
    recovery_deg : float
    """

    name = "avoid"
    needs = frozenset({"image"})

    def __init__(
        self,
        *,
        body: Any = None,
        scanner: ScannerSpec | None = None,
        corridor: CorridorConfig | None = None,
        recovery_deg: float = RECOVERY_DEG,
    ) -> None:
        super().__init__(recovery_deg=recovery_deg)
        self.body = BodyShape() if body is None else body_shape(body)
        self.scanner = scanner or ScannerSpec()
        self.corridor = corridor or CorridorConfig()

    def choose(self, observation: Observation) -> Decision:
        blocked = corridor_blocked(
            observation.range_image, scanner=self.scanner, body=self.body, corridor=self.corridor
        )
        if observation.failed_here is not None:
            blocked = blocked | observation.failed_here
        return self.first_by_priority(~blocked)


class RandomController(Controller):
    """A uniformly random behaviour among the seven each step (it never recovers).

    ``reset(seed)`` restarts its generator from ``seed`` (``reset()``: from the seed it was
    made with), so a run is reproduced by its seed.
    """

    name = "random"

    def __init__(self, seed: int = 0, *, recovery_deg: float = RECOVERY_DEG) -> None:
        super().__init__(recovery_deg=recovery_deg)
        self.seed = 0
        self.reset(seed)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
                raise InputError("seed", seed, "must be a non-negative integer")
            self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)

    def choose(self, observation: Observation) -> Decision:
        index = int(self.rng.integers(N_BEHAVIOURS))
        return behaviour_decision(index, np.ones(N_BEHAVIOURS, dtype=bool))


class OracleController(Controller):
    """The upper bound of the aggressive architecture: its priority over ``truly_afforded``
    (each behaviour tried in physics from the current state)."""

    name = "oracle"
    needs = frozenset({"physics"})

    def choose(self, observation: Observation) -> Decision:
        return self.first_by_priority(observation.truly_afforded)


def make_controller(
    name: str,
    *,
    seed: int = 0,
    body: Any = None,
    scanner: ScannerSpec | None = None,
    corridor: CorridorConfig | None = None,
    recovery_deg: float = RECOVERY_DEG,
) -> Controller:
    """The controller called ``name`` (one of :data:`CONTROLLER_NAMES`).

    Parameters
    ----------
    name : str
    seed : int
        The random controller's seed (the others ignore it).
    body, scanner, corridor
        The avoider's robot outline, scanner and thresholds (the others ignore them).
    recovery_deg : float
        The recovery turn (deg, positive = left; default :data:`RECOVERY_DEG`).
    """
    if name == "aggressive":
        return AggressiveController(recovery_deg=recovery_deg)
    if name == "cautious":
        return CautiousController(recovery_deg=recovery_deg)
    if name == "avoid":
        return AvoidController(
            body=body, scanner=scanner, corridor=corridor, recovery_deg=recovery_deg
        )
    if name == "random":
        return RandomController(seed, recovery_deg=recovery_deg)
    if name == "oracle":
        return OracleController(recovery_deg=recovery_deg)
    raise InputError("controller", name, f"must be one of {', '.join(CONTROLLER_NAMES)}")
