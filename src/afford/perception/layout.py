"""Feature layout: the configuration, the grid cells of each layer, and every feature's name.

The feature vector (paper 4.1, Figure 2) is a concatenation of one 39-number block per grid cell
(with the paper's 18 bins), ordered layer by layer, then by grid row, then by grid column::

    index = ((layer * grid_size + row) * grid_size + col) * cell_features + k

with ``cell_features = 3 + 2 * n_bins`` and, inside a cell's block, ``k``:

* ``0, 1, 2``: distance ``min``, ``max``, ``mean`` (metres);
* ``3 .. 3 + n_bins - 1``: the latitude histogram, bin ``b`` covers theta in
  ``[-180 + b w, -180 + (b + 1) w)`` degrees, ``w = 360 / n_bins``;
* ``3 + n_bins .. 3 + 2 n_bins - 1``: the longitude histogram of phi, same bins.

Layers (with overlap on): ``0`` the grid itself, ``1`` shifted half a cell to the right,
``2`` shifted half a cell down, ``3`` shifted both ways. A shifted layer's cells start half a
cell in from the left (top) edge; its last column (row) of cells would run half a cell past the
image edge and is clipped to the image, so it is half as wide (high). The half-cell strip at the
left (top) edge is covered by the unshifted layers only. Every layer has ``grid_size**2`` cells.

Cell boundaries sit on a *fine grid* of ``2 * grid_size`` half-cells per axis (``grid_size``
without overlap), with pixel edges ``(k * n_pixels) // n_fine``, so that every layer's cell is
an exact union of 1, 2 or 4 fine cells: a shifted layer starts one fine cell in, and a clipped
cell ends on the image edge, which is a fine edge too. Statistics are computed once per fine
cell and combined (min of mins, max of maxes, sums of sums and of counts). With the paper's
360 x 360 image and 5 x 5 grid a cell is 72 x 72 pixels and a fine cell 36 x 36.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Annotated

import numpy as np
from pydantic import Strict

from afford.errors import InputError
from afford.validation import Bool, Field, PositiveInt, frozen

#: The groups of a cell's features, in block order.
GROUPS = ("distance", "theta", "phi")
#: The distance statistics, in block order.
DISTANCE_STATS = ("min", "max", "mean")
#: Allowed numbers of histogram bins (bins of 60 down to 1 degree).
MIN_BINS, MAX_BINS = 6, 360


@frozen
class FeatureConfig:
    """How a range image becomes a feature vector; the defaults are the paper's.

    Frozen and keyword-only; the field types are checked on construction (from Python as from
    a saved JSON config), the sizes against each other in ``__post_init__``.

    Parameters
    ----------
    grid_size : int
        Cells per image side (5: a 5 x 5 grid). The Appendix compares 1, 2, 5, 10 and 20.
    overlap : bool
        Add the three half-cell-shifted copies of the grid (4 layers) or not (1 layer).
    neighbour_px : int
        Pixel distance ``n`` to the two neighbours that span a pixel's normal (5).
    n_bins : int
        Bins of each angular histogram over [-180, 180) degrees (18 bins of 20 deg);
        6 to 360.
    image_shape : tuple of int
        (rows, cols) of the input range image (360 x 360: the paper's down-scaled image);
        must equal the scanner's ``image_shape``.
    """

    grid_size: PositiveInt = 5
    overlap: Bool = True
    neighbour_px: PositiveInt = 5
    n_bins: Annotated[int, Strict(), Field(ge=MIN_BINS, le=MAX_BINS)] = 18
    image_shape: tuple[PositiveInt, PositiveInt] = (360, 360)

    def __post_init__(self) -> None:
        n_fine = self.n_fine
        if min(self.image_shape) < n_fine:
            raise InputError(
                "image_shape",
                self.image_shape,
                f"must be at least {n_fine} pixels per side for a {self.grid_size} x "
                f"{self.grid_size} grid{' with overlap' if self.overlap else ''}",
            )
        if self.neighbour_px >= min(self.image_shape):
            raise InputError(
                "neighbour_px",
                self.neighbour_px,
                f"must be smaller than the image ({self.image_shape})",
            )

    @property
    def n_layers(self) -> int:
        """Grid layers: 4 with overlap (none, right, down, both shifted), else 1."""
        return 4 if self.overlap else 1

    @property
    def n_cells(self) -> int:
        """Cells over all layers."""
        return self.n_layers * self.grid_size**2

    @property
    def cell_features(self) -> int:
        """Features per cell: 3 distance + 2 histograms of ``n_bins``."""
        return 3 + 2 * self.n_bins

    @property
    def vector_length(self) -> int:
        """Length of the feature vector (3900 for the paper's configuration)."""
        return self.n_cells * self.cell_features

    @property
    def n_fine(self) -> int:
        """Fine cells per image side: half-cells with overlap, cells without."""
        return 2 * self.grid_size if self.overlap else self.grid_size


#: Length of the paper's feature vector: 4 layers x 25 cells x (3 + 2 x 18) features.
FEATURE_VECTOR_LENGTH = 4 * 5 * 5 * (3 + 2 * 18)


def feature_vector_length(feature_config: FeatureConfig | None = None) -> int:
    """Length of the feature vector for ``feature_config`` (:data:`FEATURE_VECTOR_LENGTH`,
    3900, for the paper's default)."""
    return (feature_config or FeatureConfig()).vector_length


def bin_edges_deg(feature_config: FeatureConfig | None = None) -> np.ndarray:
    """The ``n_bins + 1`` histogram edges in degrees, from -180 to 180.

    Returns
    -------
    ndarray, shape (n_bins + 1,), float64
    """
    feature_config = feature_config or FeatureConfig()
    return -180.0 + np.arange(feature_config.n_bins + 1) * (360.0 / feature_config.n_bins)


@dataclasses.dataclass(frozen=True)
class Grid:
    """Pixel geometry of every cell of every layer (built by :func:`grid_layout`).

    Attributes
    ----------
    fine_row_edges, fine_col_edges : ndarray of int64, shape (n_fine + 1,)
        Pixel edges of the fine cells.
    cell_fine : ndarray of int64, shape (n_cells, 4)
        Per cell (layer-major, then row, col): fine row range ``[r0, r1)`` and fine column range
        ``[c0, c1)``.
    cell_pixels : ndarray of int64, shape (n_cells, 4)
        Per cell: pixel row range ``[row0, row1)`` and column range ``[col0, col1)``.
    """

    fine_row_edges: np.ndarray
    fine_col_edges: np.ndarray
    cell_fine: np.ndarray
    cell_pixels: np.ndarray


@functools.lru_cache(maxsize=64)
def grid_layout(feature_config: FeatureConfig) -> Grid:
    """The fine grid and each layer cell's place on it (cached per feature_config)."""
    g, n_fine = feature_config.grid_size, feature_config.n_fine
    rows, cols = feature_config.image_shape
    fine_rows = (np.arange(n_fine + 1) * rows) // n_fine
    fine_cols = (np.arange(n_fine + 1) * cols) // n_fine
    step = 2 if feature_config.overlap else 1
    cell_fine = np.empty((feature_config.n_cells, 4), dtype=np.int64)
    i = 0
    for layer in range(feature_config.n_layers):
        shift_down, shift_right = layer >> 1, layer & 1  # layer 1 right, 2 down, 3 both
        for row in range(g):
            r0 = step * row + shift_down
            for col in range(g):
                c0 = step * col + shift_right
                # A shifted cell running past the image edge is clipped to the image.
                cell_fine[i] = (r0, min(r0 + step, n_fine), c0, min(c0 + step, n_fine))
                i += 1
    cell_pixels = np.stack(
        [
            fine_rows[cell_fine[:, 0]],
            fine_rows[cell_fine[:, 1]],
            fine_cols[cell_fine[:, 2]],
            fine_cols[cell_fine[:, 3]],
        ],
        axis=1,
    )
    for array in (fine_rows, fine_cols, cell_fine, cell_pixels):
        array.setflags(write=False)
    return Grid(fine_rows, fine_cols, cell_fine, cell_pixels)


#: dtype of :func:`feature_table`'s records.
FEATURE_DTYPE = np.dtype(
    [
        ("index", np.int64),
        ("layer", np.int16),
        ("row", np.int16),
        ("col", np.int16),
        ("cell", np.int32),  # layer-major cell number, index // cell_features
        ("group", "U8"),  # "distance", "theta" or "phi"
        ("stat", "U4"),  # "min", "max", "mean" for distance, "" for a histogram bin
        ("bin", np.int16),  # histogram bin, -1 for distance
        ("lo_deg", np.float64),  # bin range [lo_deg, hi_deg); NaN for distance
        ("hi_deg", np.float64),
        ("row0", np.int32),  # image pixel region [row0, row1) x [col0, col1)
        ("row1", np.int32),
        ("col0", np.int32),
        ("col1", np.int32),
        ("name", "U40"),
    ]
)


@dataclasses.dataclass(frozen=True, kw_only=True)
class FeatureInfo:
    """What one feature measures and where (one row of :func:`feature_table`).

    Attributes
    ----------
    index : int
        Position in the feature vector.
    layer, row, col : int
        Grid layer (0 none, 1 right, 2 down, 3 both shifted) and grid cell.
    group : str
        ``"distance"``, ``"theta"`` (latitude) or ``"phi"`` (longitude).
    stat : str
        ``"min"``, ``"max"`` or ``"mean"`` for distance; ``""`` for a histogram bin.
    bin : int
        Histogram bin, or -1 for distance.
    lo_deg, hi_deg : float
        The bin's angle range ``[lo_deg, hi_deg)``; NaN for distance.
    pixels : tuple of int
        Image region ``(row0, row1, col0, col1)``, half-open, of the cell.
    name : str
        Human name, e.g. ``"L0 r2c2 distance min"`` or ``"L1 r0c3 theta [80,100)"``.
    """

    index: int
    layer: int
    row: int
    col: int
    group: str
    stat: str
    bin: int
    lo_deg: float
    hi_deg: float
    pixels: tuple[int, int, int, int]
    name: str


def _format_deg(value: float) -> str:
    return f"{value:g}"


def _block_labels(feature_config: FeatureConfig) -> list[tuple[str, str, int, float, float, str]]:
    """(group, stat, bin, lo, hi, suffix) for each position ``k`` of a cell's block."""
    edges = bin_edges_deg(feature_config)
    labels = [("distance", stat, -1, np.nan, np.nan, f"distance {stat}") for stat in DISTANCE_STATS]
    for group in ("theta", "phi"):
        for b in range(feature_config.n_bins):
            lo, hi = float(edges[b]), float(edges[b + 1])
            labels.append((group, "", b, lo, hi, f"{group} [{_format_deg(lo)},{_format_deg(hi)})"))
    return labels


@functools.lru_cache(maxsize=16)
def _table(feature_config: FeatureConfig) -> np.ndarray:
    grid = grid_layout(feature_config)
    g, per_cell = feature_config.grid_size, feature_config.cell_features
    labels = _block_labels(feature_config)
    table = np.empty(feature_config.vector_length, dtype=FEATURE_DTYPE)
    i = 0
    for cell in range(feature_config.n_cells):
        layer, rest = divmod(cell, g * g)
        row, col = divmod(rest, g)
        row0, row1, col0, col1 = (int(v) for v in grid.cell_pixels[cell])
        for group, stat, b, lo, hi, suffix in labels:
            table[i] = (
                i,
                layer,
                row,
                col,
                cell,
                group,
                stat,
                b,
                lo,
                hi,
                row0,
                row1,
                col0,
                col1,
                f"L{layer} r{row}c{col} {suffix}",
            )
            i += 1
    assert (
        i == feature_config.vector_length
        and i == len(labels) * feature_config.n_cells == per_cell * feature_config.n_cells
    )
    table.setflags(write=False)
    return table


def feature_table(feature_config: FeatureConfig | None = None) -> np.ndarray:
    """Metadata of every feature, as a structured array (one record per feature, in order).

    Parameters
    ----------
    feature_config : FeatureConfig, optional
        The paper's configuration by default.

    Returns
    -------
    ndarray, shape (vector_length,), dtype :data:`FEATURE_DTYPE`, read-only
        Fields ``index, layer, row, col, cell, group, stat, bin, lo_deg, hi_deg, row0, row1,
        col0, col1, name``; e.g. ``np.flatnonzero(table["group"] == "distance")`` are the
        indices of all distance features.
    """
    return _table(feature_config or FeatureConfig())


def _check_index(index: object, feature_config: FeatureConfig) -> int:
    if isinstance(index, bool) or not isinstance(index, int | np.integer):
        raise InputError("feature index", index, "must be an integer")
    if not 0 <= index < feature_config.vector_length:
        raise InputError(
            "feature index", index, f"must be in 0..{feature_config.vector_length - 1}"
        )
    return int(index)


def feature_name(index: int, feature_config: FeatureConfig | None = None) -> str:
    """Human name of feature ``index``, e.g. ``"L0 r2c2 distance min"``.

    ``L<layer> r<row>c<col>`` is the grid cell, then ``distance min|max|mean``, or
    ``theta [lo,hi)`` / ``phi [lo,hi)`` for a histogram bin in degrees.
    """
    feature_config = feature_config or FeatureConfig()
    return str(feature_table(feature_config)["name"][_check_index(index, feature_config)])


def feature_info(index: int, feature_config: FeatureConfig | None = None) -> FeatureInfo:
    """Structured description of feature ``index`` (see :class:`FeatureInfo`)."""
    feature_config = feature_config or FeatureConfig()
    rec = feature_table(feature_config)[_check_index(index, feature_config)]
    return FeatureInfo(
        index=int(rec["index"]),
        layer=int(rec["layer"]),
        row=int(rec["row"]),
        col=int(rec["col"]),
        group=str(rec["group"]),
        stat=str(rec["stat"]),
        bin=int(rec["bin"]),
        lo_deg=float(rec["lo_deg"]),
        hi_deg=float(rec["hi_deg"]),
        pixels=(int(rec["row0"]), int(rec["row1"]), int(rec["col0"]), int(rec["col1"])),
        name=str(rec["name"]),
    )


def feature_index(
    *,
    layer: int,
    row: int,
    col: int,
    group: str,
    stat: str | None = None,
    bin: int | None = None,
    feature_config: FeatureConfig | None = None,
) -> int:
    """Position in the vector of one feature, the inverse of :func:`feature_info`.

    Parameters
    ----------
    layer, row, col : int
        The cell.
    group : {"distance", "theta", "phi"}
    stat : {"min", "max", "mean"}, optional
        For ``group="distance"``.
    bin : int, optional
        For ``group="theta"`` or ``"phi"``: the bin, ``0 .. n_bins - 1``.
    """
    feature_config = feature_config or FeatureConfig()
    g = feature_config.grid_size
    for name, value, top in (
        ("layer", layer, feature_config.n_layers),
        ("row", row, g),
        ("col", col, g),
    ):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | np.integer)
            or not (0 <= value < top)
        ):
            raise InputError(name, value, f"must be an integer in 0..{top - 1}")
    base = ((layer * g + row) * g + col) * feature_config.cell_features
    if group == "distance":
        if stat not in DISTANCE_STATS:
            raise InputError("stat", stat, f"must be one of {DISTANCE_STATS}")
        return base + DISTANCE_STATS.index(stat)
    if group in ("theta", "phi"):
        if (
            isinstance(bin, bool)
            or not isinstance(bin, int | np.integer)
            or not (0 <= bin < feature_config.n_bins)
        ):
            raise InputError("bin", bin, f"must be an integer in 0..{feature_config.n_bins - 1}")
        return base + 3 + (0 if group == "theta" else feature_config.n_bins) + int(bin)
    raise InputError("group", group, f"must be one of {GROUPS}")


def feature_blindness(
    uncovered: np.ndarray, feature_config: FeatureConfig, features: np.ndarray | None = None
) -> np.ndarray:
    """For each feature, whether it reads a pixel of ``uncovered`` (what
    :meth:`afford.learning.AffordanceModel.known_behaviours` tests): a distance statistic reads
    its cell's pixels; a histogram bin the cell's pixels that can have a normal (row and
    column ``>= neighbour_px``) and their two neighbours, ``neighbour_px`` up and left
    (:mod:`afford.perception.features`).

    Parameters
    ----------
    uncovered : (H, W) bool
    feature_config : afford.perception.FeatureConfig
    features : (m,) int, optional
        Only these features (all by default).

    Returns
    -------
    (vector_length,) or (m,) bool
    """
    rects = _feature_rectangles(feature_config)
    if features is not None:
        rects = rects[:, np.asarray(features, dtype=np.int64)]
    # Summed-area table: the uncovered pixels of any rectangle in four lookups.
    area = np.zeros((uncovered.shape[0] + 1, uncovered.shape[1] + 1), dtype=np.int32)
    np.cumsum(np.cumsum(uncovered, axis=0, dtype=np.int32), axis=1, out=area[1:, 1:])
    blind = np.zeros(rects.shape[1], dtype=bool)
    for r0, r1, c0, c1 in rects.reshape(3, 4, -1):
        blind |= (area[r1, c1] - area[r0, c1] - area[r1, c0] + area[r0, c0]) > 0
    return blind


@functools.lru_cache(maxsize=8)
def _feature_rectangles(feature_config: FeatureConfig) -> np.ndarray:
    """(12, vector_length) int64: per feature, three pixel rectangles ``(row0, row1, col0,
    col1)`` whose union is what it reads (an empty rectangle where fewer are needed)."""
    table = feature_table(feature_config)
    n = feature_config.neighbour_px
    row0, row1 = table["row0"].astype(np.int64), table["row1"].astype(np.int64)
    col0, col1 = table["col0"].astype(np.int64), table["col1"].astype(np.int64)
    distance = table["group"] == "distance"
    # A histogram reads the pixels with a normal (rows and columns from neighbour_px on) and
    # the neighbours n up and n left; an empty range stays empty when shifted.
    nr0, nc0 = np.maximum(row0, n), np.maximum(col0, n)
    nr1, nc1 = np.maximum(row1, nr0), np.maximum(col1, nc0)
    empty = np.zeros_like(row0)
    rects = np.stack(
        [
            np.where(distance, row0, nr0),
            np.where(distance, row1, nr1),
            np.where(distance, col0, nc0),
            np.where(distance, col1, nc1),
            np.where(distance, empty, nr0 - n),
            np.where(distance, empty, nr1 - n),
            nc0,
            nc1,
            nr0,
            nr1,
            np.where(distance, empty, nc0 - n),
            np.where(distance, empty, nc1 - n),
        ]
    )
    rects.setflags(write=False)
    return rects
