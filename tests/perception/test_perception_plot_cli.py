"""Pictures (Agg, no pyplot) and the ``afford features`` command."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from _range_scenes import SCANNER, cluttered
from matplotlib.figure import Figure

from afford.cli import main
from afford.perception import FeatureConfig, extract_features
from afford.perception.plot import draw_range_image, feature_view, save_feature_view

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_save_feature_view_writes_a_png(tmp_path):
    path = save_feature_view(
        cluttered(0), tmp_path / "view.png", config=FeatureConfig(grid_size=10, overlap=False)
    )
    assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10_000
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically


def test_feature_view_has_three_panels_and_the_grid():
    figure = feature_view(cluttered(1))
    assert isinstance(figure, Figure)
    image_axes = [ax for ax in figure.axes if ax.images]
    assert len(image_axes) == 3
    # The range panel holds one outline collection per layer (4 layers of 25 cells).
    assert sum(len(c.get_paths()) for c in image_axes[0].collections) == 100


def test_draw_range_image_takes_raw_scans_too():
    figure = Figure()
    ax = figure.add_subplot()
    raw = np.full(SCANNER.raw_shape, 3.0, dtype=np.float32)
    artist = draw_range_image(ax, raw, SCANNER, config=FeatureConfig())
    assert artist.get_array().shape == SCANNER.raw_shape
    assert not ax.collections  # no grid: the config is for the down-scaled image


def test_plotting_does_not_touch_pyplot():
    code = (
        "import sys, numpy as np; from afford.perception.plot import feature_view; "
        "feature_view(np.full((360, 360), 3.0, np.float32)); "
        "assert 'matplotlib.pyplot' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


@pytest.fixture()
def range_file(tmp_path):
    path = tmp_path / "range.npy"
    np.save(path, cluttered(2))
    return path


def test_cli_writes_vector_and_picture(range_file, tmp_path, capsys):
    out, png = tmp_path / "f.npy", tmp_path / "view.png"
    assert main(["features", str(range_file), "--out", str(out), "--png", str(png), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_features"] == 3900 and summary["config"]["grid_size"] == 5
    assert summary["out"] == str(out) and "versions" in summary
    vector = np.load(out)
    assert vector.dtype == np.float32
    assert np.array_equal(vector, extract_features(np.load(range_file)))
    assert png.read_bytes()[:8] == PNG_MAGIC
    # Refuses to overwrite, then does with --overwrite.
    assert main(["features", str(range_file), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert (
        main(
            [
                "features",
                str(range_file),
                "--out",
                str(out),
                "--overwrite",
                "--grid",
                "2",
                "--no-overlap",
            ]
        )
        == 0
    )
    assert np.load(out).shape == (2 * 2 * 39,)
    assert "156 features" in capsys.readouterr().out


def test_cli_downscales_a_raw_scan(tmp_path, capsys):
    raw = np.repeat(np.repeat(cluttered(3), 2, axis=0), 2, axis=1)
    path = tmp_path / "raw.npy"
    np.save(path, raw)
    assert main(["features", str(path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["downscaled"] is True and summary["input_shape"] == [720, 720]


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (None, "does not exist"),
        (b"not an array", "readable"),
        (np.zeros((360, 360), dtype=np.int16), "dtype"),
        (np.full((360, 360), np.nan, dtype=np.float32), "NaN"),
        (np.full((720, 720), np.nan, dtype=np.float32), "finite"),
        (np.full((360, 360), 8.0, dtype=np.float32), "no return"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys, content, match):
    path = tmp_path / "range.npy"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        np.save(path, content)
    assert main(["features", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1
