"""``afford features``: the feature vector (and picture) of a range image file."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from afford._files import atomic_save_npy, check_writable
from afford._version import versions
from afford.config import to_dict
from afford.errors import InputError
from afford.geometry import ScannerSpec, downscale, valid_mask
from afford.perception.features import check_range_image, extract_features
from afford.perception.layout import FeatureConfig


def load_range_image(path: str | os.PathLike, scanner: ScannerSpec) -> tuple[np.ndarray, bool]:
    """Read a range image from a ``.npy`` file; a raw scan is down-scaled (paper 4.1).

    Returns
    -------
    image : ndarray, shape scanner.image_shape, float32
    downscaled : bool
        Whether the file held a raw scan (``scanner.raw_shape``) that was down-scaled.

    Raises
    ------
    InputError
        Missing or unreadable file, or not a single array.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("RANGE", str(path), "does not exist or is not a file")
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as error:
        raise InputError("RANGE", str(path), f"is not a readable .npy array ({error})") from None
    if not isinstance(data, np.ndarray):
        data.close()
        raise InputError("RANGE", str(path), "must hold one array (.npy), not an .npz archive")
    if data.shape == scanner.raw_shape and scanner.raw_shape != scanner.image_shape:
        if data.dtype.kind != "f":
            raise InputError("range image dtype", str(data.dtype), "must be float32 metres")
        # Checked before down-scaling, which would silently drop NaN as "no return".
        if not np.isfinite(data).all():
            raise InputError(
                "range image",
                f"{int((~np.isfinite(data)).sum())} pixel(s)",
                "must hold finite ranges (no return reads max_range_m)",
            )
        if (data < 0).any():
            raise InputError(
                "range image", f"{int((data < 0).sum())} pixel(s)", "ranges must be >= 0"
            )
        return downscale(data, scanner), True
    return data, False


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
        scan (720 x 720, down-scaled here first).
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
        JSON-ready summary: input, ``n_features``, config, statistics of the image and of the
        vector, outputs written and ``versions``.
    """
    scanner = ScannerSpec() if scanner is None else scanner
    config = FeatureConfig(grid_size=grid_size, overlap=overlap, image_shape=scanner.image_shape)
    targets = {"--out": out, "--png": png}
    for field, target in targets.items():
        if target is not None:
            check_writable(target, overwrite=overwrite, field=field)
    if out is not None and png is not None and Path(out).resolve() == Path(png).resolve():
        raise InputError("--png", str(png), "must differ from --out")

    image, downscaled = load_range_image(range_path, scanner)
    image = check_range_image(image, config, scanner)
    features = extract_features(image, config=config, scanner=scanner)
    returns = valid_mask(image, scanner)
    distance = features.reshape(config.n_cells, config.cell_features)[:, :3]
    shape = features.reshape(config.n_cells, config.cell_features)[:, 3:]
    written = {}
    if out is not None:
        written["out"] = str(atomic_save_npy(out, features))
    if png is not None:
        from afford.perception.plot import save_feature_view

        written["png"] = str(save_feature_view(image, png, config=config, scanner=scanner))
    return {
        "input": str(range_path),
        "input_shape": list(image.shape) if not downscaled else list(scanner.raw_shape),
        "downscaled": downscaled,
        "n_features": int(features.size),
        "config": to_dict(config),
        "max_range_m": scanner.max_range_m,
        "returns_fraction": float(returns.mean()),
        "nearest_m": float(image[returns].min()),
        "cells": config.n_cells,
        "cells_without_return": int(
            np.count_nonzero(distance[:, 0] >= np.float32(scanner.max_range_m))
        ),
        "cells_without_normal": int(np.count_nonzero(shape.sum(axis=1) == 0)),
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
