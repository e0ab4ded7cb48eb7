"""``afford features``: the feature vector (and picture) of a range image file.

Glue only: the range image is read by :func:`afford.io.range_images.load_range_image` (a raw
720 x 720 scan is down-scaled there), the features are :mod:`afford.perception`'s, and the text
for people is rendered here.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Annotated, Any

import numpy as np
import typer

from afford._files import atomic_save_npy
from afford._version import versions
from afford.commands.options import JsonFlag
from afford.commands.outputs import check_outputs
from afford.geometry import ScannerSpec, valid_mask
from afford.io.range_images import load_range_image
from afford.perception import FeatureConfig, check_range_image, extract_features
from afford.validation import to_dict

__all__ = ["features_command", "render_features", "register"]


def features_command(
    range_path: str | os.PathLike,
    *,
    out: str | os.PathLike | None = None,
    png: str | os.PathLike | None = None,
    grid_size: int = 5,
    overlap: bool = True,
    overwrite: bool = False,
    scanner: ScannerSpec | None = None,
) -> dict[str, Any]:
    """Compute the feature vector of a range image file; write it and/or a picture.

    Parameters
    ----------
    range_path : path
        ``.npy`` range image, float32 metres: the down-scaled image (360 x 360) or a raw
        scan (720 x 720, down-scaled first).
    out : path, optional
        Where to write the vector (``.npy``, float32, atomically).
    png : path, optional
        Where to write the picture (:func:`afford.perception.plot.save_feature_view`).
    grid_size, overlap : int, bool
        The grid (``FeatureConfig``); other settings are the paper's.
    overwrite : bool
        Replace existing outputs (refused otherwise, before any work).
    scanner : ScannerSpec, optional

    Returns
    -------
    dict
        JSON-ready summary: ``input``, ``input_shape``, ``downscaled``, ``n_features`` (the
        vector's length), ``config``, statistics of the image and of the vector, the outputs
        written and ``versions``.
    """
    scanner = ScannerSpec() if scanner is None else scanner
    feature_config = FeatureConfig(
        grid_size=grid_size, overlap=overlap, image_shape=scanner.image_shape
    )
    check_outputs({"--out": out, "--png": png}, overwrite=overwrite)

    loaded = load_range_image(range_path, scanner)
    image = check_range_image(loaded.image, feature_config, scanner)
    features = extract_features(image, feature_config=feature_config, scanner=scanner)
    returns = valid_mask(image, scanner)
    blocks = features.reshape(feature_config.n_cells, feature_config.cell_features)
    written = {}
    if out is not None:
        written["out"] = str(atomic_save_npy(out, features))
    if png is not None:
        from afford.perception.plot import save_feature_view

        written["png"] = str(
            save_feature_view(image, png, feature_config=feature_config, scanner=scanner)
        )
    return {
        "input": str(range_path),
        "input_shape": list(loaded.input_shape),
        "downscaled": loaded.downscaled,
        "n_features": int(features.size),
        "config": to_dict(feature_config),
        "max_range_m": scanner.max_range_m,
        "returns_fraction": float(returns.mean()),
        "nearest_m": float(image[returns].min()),
        "cells": feature_config.n_cells,
        "cells_without_return": int(
            np.count_nonzero(blocks[:, 0] >= np.float32(scanner.max_range_m))
        ),
        "cells_without_normal": int(np.count_nonzero(blocks[:, 3:].sum(axis=1) == 0)),
        "feature_min": float(features.min()),
        "feature_max": float(features.max()),
        **written,
        "versions": versions(),
    }


def render_features(summary: dict[str, Any]) -> str:
    """The summary of :func:`features_command` for people, a few lines."""
    config = summary["config"]
    lines = [
        f"{summary['input']}: {summary['n_features']} features "
        f"({config['grid_size']} x {config['grid_size']} grid, "
        f"{'4 layers' if config['overlap'] else '1 layer'}, {config['n_bins']} bins)"
        + (" from a down-scaled raw scan" if summary["downscaled"] else ""),
        f"returns {100 * summary['returns_fraction']:.1f} %, nearest {summary['nearest_m']:.3f} m;"
        f" cells without a return {summary['cells_without_return']}/{summary['cells']}, "
        f"without a normal {summary['cells_without_normal']}/{summary['cells']}",
    ]
    for key in ("out", "png"):
        if key in summary:
            lines.append(f"wrote {summary[key]}")
    return "\n".join(lines)


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford features`` to the CLI's ``app`` (``emit``, ``progress_bar``, ``console``:
    :mod:`afford.cli`'s printer, progress bar and console)."""

    @app.command()
    def features(
        range_path: Annotated[
            str, typer.Argument(metavar="RANGE", help="Range image (.npy, metres).")
        ],
        out: Annotated[str | None, typer.Option(help="Feature vector to write (.npy).")] = None,
        png: Annotated[str | None, typer.Option(help="Picture: grid layers, theta, phi.")] = None,
        grid: Annotated[int, typer.Option(help="Grid cells per side.")] = 5,
        overlap: Annotated[bool, typer.Option(help="Four half-shifted grid layers.")] = True,
        overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Compute the paper's features (3900 by default) of a range image."""
        result = features_command(
            range_path, out=out, png=png, grid_size=grid, overlap=overlap, overwrite=overwrite
        )
        emit(result, as_json, lambda r: print(render_features(r)))
