"""Composite scene objects: tables (wooden, or iron with bars) and chairs, made of box parts.

Frozen, validated dataclasses like the simple kinds (:mod:`afford.sim.objects`); checks across
fields (legs fit across the top, bars fit between floor and top) are in ``__post_init__``.
Import them from :mod:`afford.sim.scene`, which gathers every kind. Their bounds are the simple
kinds' (:mod:`afford.sim.objects`): heights (top, seat, backrest, bars) <= 5 m, sizes <= 10 m.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from afford.errors import InputError
from afford.sim.objects import XY, Extents2, Height, Part, Size, part_at
from afford.validation import Float, frozen

__all__ = ["Table", "Chair", "TABLE_VARIANTS"]


TABLE_VARIANTS = ("wooden", "iron")


@frozen
class Table:
    """A table: a top on four legs; the iron variant also has bars connecting its legs.

    Parameters
    ----------
    center : tuple of 2 float
        Footprint centre (x, y), metres.
    height : float
        Height of the top surface above the floor, metres.
    top_size : tuple of 2 float
        Extents of the top (sx, sy), metres, before yaw.
    top_thickness : float
        Metres.
    leg_thickness : float
        Side of the square legs, metres; legs sit flush with the top's corners.
    yaw_deg : float
        Rotation about z, degrees.
    variant : {"wooden", "iron"}
        ``"iron"`` adds four bars between the legs, one per side.
    bar_height : float or None
        Height of the bars' centre line above the floor, metres (iron only); ``None`` puts them
        half way up the legs.
    bar_thickness : float
        Side of the square bars, metres.
    """

    kind: Literal["table"] = "table"
    center: XY
    height: Height
    top_size: Extents2
    top_thickness: Size = 0.03
    leg_thickness: Size = 0.05
    yaw_deg: Float = 0.0
    variant: Literal["wooden", "iron"] = "wooden"
    bar_height: Height | None = None
    bar_thickness: Size = 0.02

    def __post_init__(self) -> None:
        height, top_t, leg, bar_t = (
            self.height,
            self.top_thickness,
            self.leg_thickness,
            self.bar_thickness,
        )
        iron = self.variant == "iron"
        if not top_t < height:
            raise InputError("top_thickness", top_t, "must be less than the height")
        if not 2 * leg <= min(self.top_size):
            raise InputError("leg_thickness", leg, "two legs must fit across the top")
        if self.bar_height is not None:
            if not iron:
                raise InputError("bar_height", self.bar_height, "only iron tables have bars")
            if not bar_t / 2 <= self.bar_height <= height - top_t - bar_t / 2:
                raise InputError(
                    "bar_height", self.bar_height, "bars must fit between floor and top"
                )
        elif iron and not bar_t < height - top_t:
            raise InputError("bar_thickness", bar_t, "bars must fit between floor and top")
        if iron and not bar_t <= leg:
            raise InputError("bar_thickness", bar_t, "must not exceed leg_thickness")

    @property
    def resolved_bar_height(self) -> float | None:
        """Height of the bars' centre line (metres), or ``None`` for a wooden table."""
        if self.variant != "iron":
            return None
        if self.bar_height is None:
            return (self.height - self.top_thickness) / 2
        return self.bar_height

    def parts(self) -> list[Part]:
        """The top, four legs and (iron) four bars as world-frame boxes."""
        sx, sy = self.top_size
        t, leg = self.top_thickness, self.leg_thickness
        leg_h = self.height - t
        parts = [
            part_at("top", self.center, self.yaw_deg, (0.0, 0.0, self.height - t / 2), (sx, sy, t))
        ]
        lx, ly = sx / 2 - leg / 2, sy / 2 - leg / 2
        for i, (px, py) in enumerate(((lx, ly), (-lx, ly), (-lx, -ly), (lx, -ly))):
            parts.append(
                part_at(
                    f"leg{i}", self.center, self.yaw_deg, (px, py, leg_h / 2), (leg, leg, leg_h)
                )
            )
        bar_h = self.resolved_bar_height
        if bar_h is not None:
            b = self.bar_thickness
            # Bars run leg centre to leg centre, so they sink half a leg into each leg.
            for i, py in enumerate((ly, -ly)):
                parts.append(
                    part_at(
                        f"bar_x{i}", self.center, self.yaw_deg, (0.0, py, bar_h), (2 * lx, b, b)
                    )
                )
            for i, px in enumerate((lx, -lx)):
                parts.append(
                    part_at(
                        f"bar_y{i}", self.center, self.yaw_deg, (px, 0.0, bar_h), (b, 2 * ly, b)
                    )
                )
        return parts


@frozen
class Chair:
    """A chair: seat on four legs and a backrest standing on the seat's back edge.

    At yaw 0 the backrest is at the seat's +x edge, so a chair ahead of the robot faces it.

    Parameters
    ----------
    center : tuple of 2 float
        Centre of the seat's footprint (x, y), metres.
    seat_height : float
        Height of the seat's top surface, metres.
    seat_size : tuple of 2 float
        Extents of the seat (sx, sy), metres, before yaw.
    back_height : float
        Height of the backrest above the seat, metres.
    leg_thickness : float
        Side of the square legs, metres.
    yaw_deg : float
        Rotation about z, degrees.
    """

    SEAT_THICKNESS_M: ClassVar[float] = 0.03
    BACK_THICKNESS_M: ClassVar[float] = 0.03

    kind: Literal["chair"] = "chair"
    center: XY
    seat_height: Height = 0.45
    seat_size: Extents2 = (0.42, 0.42)
    back_height: Height = 0.45
    leg_thickness: Size = 0.03
    yaw_deg: Float = 0.0

    def __post_init__(self) -> None:
        if not self.SEAT_THICKNESS_M < self.seat_height:
            raise InputError(
                "seat_height",
                self.seat_height,
                f"must exceed the seat thickness {self.SEAT_THICKNESS_M}",
            )
        if not 2 * max(self.leg_thickness, self.BACK_THICKNESS_M) <= min(self.seat_size):
            raise InputError(
                "leg_thickness", self.leg_thickness, "two legs must fit across the seat"
            )

    def parts(self) -> list[Part]:
        """The seat, four legs and backrest as world-frame boxes."""
        sx, sy = self.seat_size
        t, leg, back_t = self.SEAT_THICKNESS_M, self.leg_thickness, self.BACK_THICKNESS_M
        leg_h = self.seat_height - t
        parts = [
            part_at(
                "seat", self.center, self.yaw_deg, (0.0, 0.0, self.seat_height - t / 2), (sx, sy, t)
            )
        ]
        lx, ly = sx / 2 - leg / 2, sy / 2 - leg / 2
        for i, (px, py) in enumerate(((lx, ly), (-lx, ly), (-lx, -ly), (lx, -ly))):
            parts.append(
                part_at(
                    f"leg{i}", self.center, self.yaw_deg, (px, py, leg_h / 2), (leg, leg, leg_h)
                )
            )
        parts.append(
            part_at(
                "back",
                self.center,
                self.yaw_deg,
                (sx / 2 - back_t / 2, 0.0, self.seat_height + self.back_height / 2),
                (back_t, sy, self.back_height),
            )
        )
        return parts
