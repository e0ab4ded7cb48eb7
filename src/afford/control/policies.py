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

With a goal (``Observation.goal_bearing_deg``), the aggressive controllers take the afforded
behaviour nearest the goal's bearing instead of the fixed priority, and the cautious one heads
for the afforded neighbours nearest it.

When nothing usable is afforded every controller recovers the same way
(:mod:`afford.control.recovery`): the recovery turn ``recovery_deg`` (:data:`RECOVERY_DEG`,
140 deg left), or, where that already failed from about here, the other direction, shorter
turns, or a short back-off.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M, N_BEHAVIOURS
from afford.control.corridor import BodyShape, CorridorConfig, body_shape, corridor_blocked
from afford.control.decisions import (
    DECISION_KINDS,
    Decision,
    Observation,
    afforded_runs,
    behaviour_decision,
    recovery_decision,
)
from afford.control.recovery import BACKOFF_M, check_backoff, choose_escape, escape_motions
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
    "goal_priority",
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
#: The observation fields each ``needs`` entry names.
NEEDS = {"prediction": "afforded", "physics": "truly_afforded", "image": "range_image"}
CONTROLLER_NAMES = ("aggressive", "cautious", "avoid", "random", "oracle")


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


def goal_priority(bearing_deg: float | None) -> tuple[int, ...]:
    """The behaviours in the order an aggressive controller queries them towards a goal.

    Nearest the goal's bearing first; between two equally near, the smaller turn, then the
    left one (as :data:`PRIORITY`, which this is for a goal straight ahead and without one).

    Parameters
    ----------
    bearing_deg : float or None
        The goal's bearing (deg, body frame, positive = left); None: no goal (:data:`PRIORITY`).
    """
    if bearing_deg is None:
        return PRIORITY
    return tuple(
        sorted(
            range(N_BEHAVIOURS),
            key=lambda i: (
                abs(BEHAVIOUR_ANGLES_DEG[i] - bearing_deg),
                abs(BEHAVIOUR_ANGLES_DEG[i]),
                -BEHAVIOUR_ANGLES_DEG[i],
            ),
        )
    )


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
    backoff_m : float
        The recovery's back-off (m, driven backwards).
    escapes : tuple of (rotate_deg, drive_m)
        The recovery's escapes in the order they are tried
        (:func:`afford.control.recovery.escape_motions`).
    """

    name: ClassVar[str] = "controller"
    needs: ClassVar[frozenset[str]] = frozenset()

    def __init__(self, *, recovery_deg: float = RECOVERY_DEG, backoff_m: float = BACKOFF_M) -> None:
        self.recovery_deg = _check_recovery(recovery_deg)
        self.backoff_m = check_backoff(backoff_m)
        self.escapes = escape_motions(self.recovery_deg, self.backoff_m)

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

    def recover(self, considered: np.ndarray, observation: Observation) -> Decision:
        """The recovery, the same for every controller: the first escape that did not fail
        from about here (:func:`afford.control.recovery.choose_escape`).

        Not towards a goal's side: the bearing changes sign as the robot turns, so a recovery
        that turned towards it would turn back and forth between two views; always the same way
        first, successive recoveries visit every heading (docs/navigation.md).
        """
        index = choose_escape(
            observation.escape_failures,
            after_failed_drive=observation.after_failed_drive,
            blocked=observation.escape_blocked,
        )
        rotate, drive = self.escapes[index]
        return recovery_decision(rotate, considered, drive_m=drive)

    def first_by_priority(self, considered: np.ndarray, observation: Observation) -> Decision:
        """The first behaviour in ``considered`` in the priority order (towards the goal when
        there is one: :func:`goal_priority`), or the recovery."""
        for index in goal_priority(observation.goal_bearing_deg):
            if considered[index]:
                return behaviour_decision(index, considered)
        return self.recover(considered, observation)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(recovery_deg={self.recovery_deg}, backoff_m={self.backoff_m})"
        )


class AggressiveController(Controller):
    """Figure 10a: execute the first afforded behaviour in :data:`PRIORITY` (with a goal: the
    afforded behaviour nearest the goal's bearing)."""

    name = "aggressive"
    needs = frozenset({"prediction"})

    def choose(self, observation: Observation) -> Decision:
        return self.first_by_priority(observation.afforded, observation)


def _run_heading(run: tuple[int, ...]) -> float:
    return float(np.mean([BEHAVIOUR_ANGLES_DEG[i] for i in run]))


class CautiousController(Controller):
    """Figure 10b: move only where at least two neighbouring behaviours are afforded.

    Of the runs of >= 2 adjacent afforded behaviours it takes the longest and heads in its
    average direction (``{3, 4}`` -> +10 deg, ``{2, 3, 4}`` -> 0 deg), then drives the
    behaviours' 0.70 m. Runs of equal length: the one of smallest turn, then the left one
    (positive heading). No such run (nothing afforded, or only lone behaviours such as
    ``{3}`` or ``{1, 3, 5}``): the recovery.

    With a goal: the run nearest the goal's bearing (its angular span, 0 when the bearing lies
    in it; equals: the longest), and within it the part of >= 2 neighbours whose average
    direction is nearest the bearing (equals: the longest part): every heading it takes still
    has afforded neighbours on both sides, as without a goal.
    """

    name = "cautious"
    needs = frozenset({"prediction"})

    def choose(self, observation: Observation) -> Decision:
        afforded = observation.afforded
        runs = [run for run in afforded_runs(afforded) if len(run) >= 2]
        if not runs:
            return self.recover(afforded, observation)
        bearing = observation.goal_bearing_deg
        if bearing is None:
            best = min(
                runs, key=lambda run: (-len(run), abs(_run_heading(run)), -_run_heading(run))
            )
        else:

            def span_gap(run: tuple[int, ...]) -> float:
                low, high = BEHAVIOUR_ANGLES_DEG[run[0]], BEHAVIOUR_ANGLES_DEG[run[-1]]
                return max(low - bearing, 0.0, bearing - high)

            chosen = min(runs, key=lambda run: (span_gap(run), -len(run)))
            parts = [chosen[a:b] for a in range(len(chosen)) for b in range(a + 2, len(chosen) + 1)]
            best = min(
                parts,
                key=lambda part: (
                    abs(_run_heading(part) - bearing),
                    -len(part),
                    abs(_run_heading(part)),
                ),
            )
        if len(best) % 2:
            middle = best[len(best) // 2]
            decision = behaviour_decision(middle, afforded)
            return dataclasses.replace(decision, group=best)
        return Decision(
            rotate_deg=_run_heading(best),
            drive_m=DRIVE_DISTANCE_M,
            behaviour=None,
            kind="heading",
            considered=afforded,
            group=best,
        )


class AvoidController(Controller):
    """The costmap baseline: blocked where any return lies in a behaviour's swept corridor
    (:func:`afford.control.corridor.corridor_blocked`, from the range image alone), then the
    aggressive priority over the unblocked ones (with a goal: the unblocked behaviour nearest
    the goal's bearing, so that it steers to the goal around everything it sees).

    Parameters
    ----------
    body : BodyShape or a RobotSpec-like object, optional
        The robot's outline (default: the KURT3D body).
    scanner : ScannerSpec, optional
        The scanner that took the images (default ``ScannerSpec()``).
    corridor : CorridorConfig, optional
        The thresholds (margin, floor, height margin).
    recovery_deg, backoff_m : float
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
        backoff_m: float = BACKOFF_M,
    ) -> None:
        super().__init__(recovery_deg=recovery_deg, backoff_m=backoff_m)
        self.body = BodyShape() if body is None else body_shape(body)
        self.scanner = scanner or ScannerSpec()
        self.corridor = corridor or CorridorConfig()

    def choose(self, observation: Observation) -> Decision:
        blocked = corridor_blocked(
            observation.range_image, scanner=self.scanner, body=self.body, corridor=self.corridor
        )
        if observation.failed_here is not None:
            blocked = blocked | observation.failed_here
        return self.first_by_priority(~blocked, observation)


class RandomController(Controller):
    """A uniformly random behaviour among the seven each step (it never recovers).

    ``reset(seed)`` restarts its generator from ``seed`` (``reset()``: from the seed it was
    made with), so a run is reproduced by its seed.
    """

    name = "random"

    def __init__(
        self, seed: int = 0, *, recovery_deg: float = RECOVERY_DEG, backoff_m: float = BACKOFF_M
    ) -> None:
        super().__init__(recovery_deg=recovery_deg, backoff_m=backoff_m)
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
        return self.first_by_priority(observation.truly_afforded, observation)


def make_controller(
    name: str,
    *,
    seed: int = 0,
    body: Any = None,
    scanner: ScannerSpec | None = None,
    corridor: CorridorConfig | None = None,
    recovery_deg: float = RECOVERY_DEG,
    backoff_m: float = BACKOFF_M,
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
    backoff_m : float
        The recovery's back-off (m; default :data:`afford.control.recovery.BACKOFF_M`).
    """
    common = {"recovery_deg": recovery_deg, "backoff_m": backoff_m}
    if name == "aggressive":
        return AggressiveController(**common)
    if name == "cautious":
        return CautiousController(**common)
    if name == "avoid":
        return AvoidController(body=body, scanner=scanner, corridor=corridor, **common)
    if name == "random":
        return RandomController(seed, **common)
    if name == "oracle":
        return OracleController(**common)
    raise InputError("controller", name, f"must be one of {', '.join(CONTROLLER_NAMES)}")
