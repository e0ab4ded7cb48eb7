"""The paper's numbers that the experiments are set beside (Uğur & Şahin 2010).

Only values the paper states are here; anything derived from them (the mean absolute error of
its Tables 1 and 2) is computed by :func:`table_mae`, not written down. Fractions for
accuracies; degrees for slopes; metres for widths. ``None`` where the paper's table has ``-``.

The paper's Tables 1 and 2 show three behaviours, drawn as arrows (``↑``, ``↗``, ``↘``); the
text does not say which turns the two slanted arrows are, so they are reported verbatim beside
our seven behaviours and compared only through their own predicted/actual errors.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

__all__ = [
    "ACCURACY",
    "BOUNDARY_ACCURACY",
    "TABLE1_CRITICAL_SLOPES_DEG",
    "TABLE2_CRITICAL_WIDTHS_M",
    "TABLE_BEHAVIOURS",
    "table_mae",
]

#: Prediction accuracy the paper reports per experiment ("approximately").
ACCURACY: dict[str, float] = {
    "clutter": 0.87,  # 5.1: 100-400 features, C 250-500, random clutter
    "body-size": 0.90,  # 5.2.1: 160 features, hanging boxes
    "ramps": 0.95,  # 5.2.2: 160 features
    "gaps": 0.95,  # 5.2.3: 160 features
}

#: The columns of Tables 1 and 2, as the paper draws them.
TABLE_BEHAVIOURS = ("↑", "↗", "↘")

#: Table 1: ramp orientation (deg) -> per behaviour (predicted, actual) critical slope, deg.
TABLE1_CRITICAL_SLOPES_DEG: dict[int, tuple[tuple[float | None, float | None], ...]] = {
    -45: ((12.0, 11.5), (33.5, 28.0), (None, None)),
    -30: ((10.0, 8.5), (15.5, 13.5), (30.5, 26.5)),
    -15: ((8.0, 7.5), (9.5, 9.5), (32.0, 33.5)),
    0: ((9.0, 8.0), (7.5, 8.0), (14.0, 11.0)),
    15: ((8.0, 7.5), (8.5, 8.0), (8.5, 8.5)),
    30: ((9.0, 8.5), (8.5, 8.0), (8.0, 7.5)),
    45: ((12.0, 11.5), (9.0, 8.5), (9.0, 8.5)),
}

#: Table 2: gap orientation (deg) -> per behaviour (predicted, actual) critical width, metres.
TABLE2_CRITICAL_WIDTHS_M: dict[int, tuple[tuple[float, float], ...]] = {
    -45: ((0.30, 0.30), (0.33, 0.33), (0.36, 0.36)),
    -30: ((0.27, 0.30), (0.27, 0.27), (0.24, 0.24)),
    -15: ((0.21, 0.21), (0.15, 0.18), (0.15, 0.15)),
    0: ((0.12, 0.12), (0.09, 0.18), (0.15, 0.21)),
    15: ((0.24, 0.24), (0.24, 0.24), (0.21, 0.24)),
    30: ((0.30, 0.30), (0.24, 0.27), (0.21, 0.24)),
    45: ((0.30, 0.30), (0.21, 0.27), (0.27, 0.33)),
}

#: Section 7.2 (Figure 15): go-forward accuracy on boxes at the collision boundary, by the
#: number of features; the text gives the two ends.
BOUNDARY_ACCURACY: dict[int, float] = {20: 0.65, 320: 0.85}


def table_mae(
    table: Mapping[int, Sequence[tuple[float | None, float | None]]],
) -> tuple[float, int]:
    """Mean absolute difference of predicted and actual over a table's cells, and their count.

    Cells with ``None`` (the paper's ``-``) are left out.
    """
    errors = [
        abs(predicted - actual)
        for row in table.values()
        for predicted, actual in row
        if predicted is not None and actual is not None
    ]
    return (math.fsum(errors) / len(errors) if errors else math.nan), len(errors)


#: Section 5.3 (experiment ``economy``): "at most 10 % of the features was sufficient to
#: predict traversability" (the 5.1 clutter data).
ECONOMY_MAX_FEATURE_SHARE = 0.10

#: Section 5.3.2: shares of distance, lateral-shape (latitude, theta) and longitudinal-shape
#: (longitude, phi) features among go-forward's 20 most relevant.
ECONOMY_TOP20_SHARES: dict[str, float] = {"distance": 0.65, "theta": 0.30, "phi": 0.05}

#: Table 4: go-forward's 20 most relevant ReliefF features, ranks 1-20, as (group, distance
#: statistic or "", bin from, bin to in degrees or None); the grid positions are pictures in the
#: paper. Ranks 9 and 14 are printed "latitude (phi)": counted as latitude (theta), which makes
#: 13 / 6 / 1 features, the 65 / 30 / 5 % of 5.3.2.
TABLE4_GO_FORWARD: tuple[tuple[str, str, float | None, float | None], ...] = (
    ("distance", "min", None, None),
    ("theta", "", 0.0, 20.0),
    ("distance", "min", None, None),
    ("theta", "", 0.0, 20.0),
    ("theta", "", 60.0, 80.0),
    ("distance", "min", None, None),
    ("distance", "mean", None, None),
    ("distance", "min", None, None),
    ("theta", "", 0.0, 20.0),
    ("distance", "mean", None, None),
    ("distance", "min", None, None),
    ("distance", "min", None, None),
    ("distance", "min", None, None),
    ("theta", "", 60.0, 80.0),
    ("distance", "mean", None, None),
    ("distance", "mean", None, None),
    ("phi", "", 0.0, 20.0),
    ("distance", "min", None, None),
    ("distance", "min", None, None),
    ("theta", "", 60.0, 80.0),
)

__all__ += ["ECONOMY_MAX_FEATURE_SHARE", "ECONOMY_TOP20_SHARES", "TABLE4_GO_FORWARD"]

#: Table 3's test types, in its column order. The paper draws the types as pictures, which its
#: text does not carry; the order is read from the text: case 4 (only traversable objects,
#: spheres) scores 100 % in the last column, cases 2 and 3 (one non-traversable type each) score
#: 97 / 99 % in the second / third, and the first is the type that is sometimes traversable
#: (lying cylinders, case 1). Cases 5-15 are then the pairs, triples and all four in this order,
#: which matches the text (lying cylinders in cases 5, 6, 7, 11, 12, 13 and 15; box and sphere
#: in case 9).
TABLE3_TYPES: tuple[str, ...] = ("lying_cylinder", "box", "cylinder", "sphere")

#: Table 3 (5.4.1): go-forward accuracy per case (row, case 1 first) and test type
#: (:data:`TABLE3_TYPES`), fractions.
TABLE3_ACCURACY: tuple[tuple[float, float, float, float], ...] = tuple(
    tuple(v / 100 for v in row)  # type: ignore[misc]
    for row in (
        (96, 95, 86, 100),
        (66, 97, 94, 31),
        (75, 98, 99, 30),
        (55, 30, 34, 100),
        (96, 98, 91, 88),
        (97, 98, 96, 80),
        (95, 83, 78, 100),
        (70, 97, 97, 30),
        (93, 93, 86, 100),
        (95, 93, 91, 100),
        (95, 98, 93, 81),
        (97, 92, 87, 100),
        (95, 98, 94, 100),
        (95, 96, 90, 100),
        (95, 97, 92, 100),
    )
)

#: 5.4.2: per furniture family, the prediction success rate and the share of traversable
#: objects, fractions.
FURNITURE: dict[str, dict[str, float]] = {
    "wooden_table": {"accuracy": 0.855, "traversable": 0.649},
    "iron_table": {"accuracy": 0.817, "traversable": 0.742},
    "chair": {"accuracy": 0.947, "traversable": 0.684},
}

__all__ += ["FURNITURE", "TABLE3_ACCURACY", "TABLE3_TYPES"]

#: Figure 14 (7.2, text): go-forward accuracy with the first n features of each method,
#: fractions ("64 % (72 %) using the most relevant feature ... the next three features raise
#: the performance to 78 % (80 % for sequentialfs) ... reaches 87 % with 320"; 82 % at 20, 7.2).
FIGURE14_ACCURACY: dict[str, dict[int, float]] = {
    "seqfs": {1: 0.72, 4: 0.80, 20: 0.82},
    "relieff": {1: 0.64, 4: 0.78, 320: 0.87},
}

#: Table 5: the ReliefF rank of each of sequentialfs' 20 features, in sequentialfs' order.
TABLE5_RELIEFF_RANKS: tuple[int, ...] = (
    3, 113, 70, 428, 243, 423, 290, 438, 302, 14, 256, 291, 280, 585, 167, 293, 232, 196, 131, 46,
)  # fmt: skip

#: Table 6: right (1) or wrong (0) per classifier in the paper's eight setups 1..8.
TABLE6_RIGHT: dict[str, tuple[int, ...]] = {
    "Seqfs(1)": (1, 1, 1, 0, 1, 0, 1, 0),
    "Seqfs(2)": (1, 1, 1, 0, 1, 1, 1, 0),
    "Seqfs(3)": (1, 1, 1, 1, 1, 1, 1, 0),
    "Seqfs(4)": (1, 1, 1, 1, 1, 1, 1, 0),
    "Seqfs(20)": (1, 1, 1, 1, 1, 1, 1, 0),
    "ReliefF(1)": (1, 1, 1, 0, 1, 0, 1, 0),
    "ReliefF(2)": (1, 1, 1, 1, 1, 0, 1, 0),
    "ReliefF(3)": (1, 1, 1, 0, 1, 0, 1, 0),
    "ReliefF(4)": (1, 1, 1, 1, 1, 1, 1, 0),
    "ReliefF(320)": (1, 1, 1, 1, 1, 1, 1, 1),
}

__all__ += ["FIGURE14_ACCURACY", "TABLE5_RELIEFF_RANKS", "TABLE6_RIGHT"]

#: The Appendix (Figures 16-18) gives its results as figures, without numbers; what its text
#: finds, as the keys :func:`afford.experiments.parameters.findings` checks on our numbers.
APPENDIX_FINDINGS: dict[str, str] = {
    "medium_best": "medium resolutions (5x5 or 10x10) are best (body size, Figure 16)",
    "no_single_best": "no single resolution is best for all behaviours (boxes, Figure 17(a))",
    "overlap_even_boxes": "overlapping layers: better, more even over behaviours (Figure 17(a))",
    "overlap_even_simple": "the same with all simple objects (Figure 17(b))",
    "overlap_more_evident": "the overlap's effect is more evident with all simple objects",
    "more_features_simple": "with all simple objects more features should be used (Figure 18)",
}
#: The medium resolutions of the Appendix's first finding.
APPENDIX_MEDIUM_GRIDS: tuple[str, ...] = ("5x5", "10x10")

__all__ += ["APPENDIX_FINDINGS", "APPENDIX_MEDIUM_GRIDS"]
