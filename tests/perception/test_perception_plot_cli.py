"""Pictures (Agg, no pyplot) and the ``afford features`` command."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from _range_scenes import SCANNER, cluttered
from matplotlib.figure import Figure
from matplotlib.image import imread

from afford.cli import main
from afford.geometry import downscale, valid_mask
from afford.perception import FeatureConfig, extract_features, normal_angles
from afford.perception.plot import draw_range_image, feature_view, save_feature_view


def rendered(figure: Figure, dpi: int = 100) -> np.ndarray:
    """The figure's pixels as Agg draws them, RGBA floats in [0, 1] (as imread reads a PNG)."""
    figure.set_dpi(dpi)
    figure.canvas.draw()
    return np.asarray(figure.canvas.buffer_rgba(), dtype=np.float64) / 255.0


def assert_is_the_feature_view(path, image, config=None):
    """The PNG at ``path`` holds the pixels of :func:`feature_view` of ``image``."""
    pixels = imread(path)
    assert pixels.shape == (520, 1650, 4)  # 16.5 x 5.2 in at 100 dpi
    expected = rendered(feature_view(image, feature_config=config))
    assert np.abs(pixels - expected).max() <= 1 / 255 + 1e-9
    # Not a blank canvas: the colour maps put hundreds of colours on it.
    rgb = np.round(pixels[..., :3] * 255).astype(np.uint32)
    assert np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).size > 500


def test_save_feature_view_writes_the_picture(tmp_path):
    config = FeatureConfig(grid_size=10, overlap=False)
    path = save_feature_view(cluttered(0), tmp_path / "view.png", feature_config=config)
    assert_is_the_feature_view(path, cluttered(0), config)
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically


def test_feature_view_draws_the_image_its_angles_and_the_grid():
    image = cluttered(1)
    figure = feature_view(image)
    image_axes = [ax for ax in figure.axes if ax.images]
    assert len(image_axes) == 3
    ranges, theta, phi = (ax.images[0].get_array() for ax in image_axes)
    # The range panel shows the returns, masked (grey) where there is none.
    returns = valid_mask(image, SCANNER)
    assert np.array_equal(ranges.mask, ~returns)
    assert np.array_equal(ranges.data[returns], image[returns])
    # The angle panels show normal_angles, masked where a pixel has no normal.
    theta_deg, phi_deg = normal_angles(image)
    for shown, angles in ((theta, theta_deg), (phi, phi_deg)):
        assert np.array_equal(shown.mask, np.isnan(angles))
        assert np.array_equal(shown.data[~shown.mask], angles[~np.isnan(angles)])
    # The range panel outlines every cell of the 4 layers: the L0 grid tiles the image.
    boxes = [p.get_extents() for c in image_axes[0].collections for p in c.get_paths()]
    assert len(boxes) == 100
    corners = sorted({(round(b.x0 + 0.5), round(b.y0 + 0.5)) for b in boxes[:25]})
    assert corners == [(x, y) for x in range(0, 360, 72) for y in range(0, 360, 72)]


def test_draw_range_image_takes_raw_scans_too():
    figure = Figure()
    ax = figure.add_subplot()
    raw = np.full(SCANNER.raw_shape, 3.0, dtype=np.float32)
    raw[:10] = SCANNER.max_range_m
    artist = draw_range_image(ax, raw, SCANNER, feature_config=FeatureConfig())
    shown = artist.get_array()
    assert np.array_equal(shown.data, raw) and np.array_equal(shown.mask, raw >= 8.0)
    assert not ax.collections  # no grid: the config is for the down-scaled image
    # 0.2.0's keyword draws the grid as well.
    ax = Figure().add_subplot()
    draw_range_image(
        ax, cluttered(0), SCANNER, feature_config=FeatureConfig(grid_size=2, overlap=False)
    )
    assert sum(len(c.get_paths()) for c in ax.collections) == 4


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
    assert_is_the_feature_view(png, np.load(range_file))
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
    small = FeatureConfig(grid_size=2, overlap=False)
    assert np.array_equal(np.load(out), extract_features(np.load(range_file), feature_config=small))
    assert "156 features" in capsys.readouterr().out


def test_cli_downscales_a_raw_scan(tmp_path, capsys):
    raw = np.repeat(np.repeat(cluttered(3), 2, axis=0), 2, axis=1)
    raw[::2, ::2] += np.float32(0.004)  # the four samples of a block differ: averaging shows
    path, out = tmp_path / "raw.npy", tmp_path / "f.npy"
    np.save(path, raw)
    assert main(["features", str(path), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["downscaled"] is True and summary["input_shape"] == [720, 720]
    assert np.array_equal(np.load(out), extract_features(downscale(raw, SCANNER)))
    assert not np.array_equal(np.load(out), extract_features(cluttered(3)))
    assert main(["features", str(path)]) == 0
    assert "from a down-scaled raw scan" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (None, "does not exist"),
        (b"not an array", "readable"),
        (np.zeros((360, 360), dtype=np.int16), "dtype"),
        (np.full((360, 360), np.nan, dtype=np.float32), "NaN"),
        (np.full((720, 720), np.nan, dtype=np.float32), "finite"),
        (np.full((360, 360), 8.0, dtype=np.float32), "no return"),
        (np.ones((1, 360, 360), dtype=np.float32), "2-D"),
        ({"range": np.ones((360, 360), dtype=np.float32)}, ".npz archive"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys, content, match):
    path = tmp_path / "range.npy"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, dict):
        with path.open("wb") as file:  # an archive under a .npy name
            np.savez(file, **content)
    elif content is not None:
        np.save(path, content)
    assert main(["features", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1
