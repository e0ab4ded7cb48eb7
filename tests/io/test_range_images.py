"""afford.io.range_images: the one loader of range image files (raw scans are down-scaled)."""

from __future__ import annotations

import numpy as np
import pytest

from afford.errors import InputError
from afford.geometry import ScannerSpec, downscale
from afford.io import range_images
from afford.io.range_images import load_range_image, save_range_image

SCANNER = ScannerSpec()


def raw_scan(seed: int = 0) -> np.ndarray:
    """A raw 720 x 720 scan whose four samples per block differ, with some no-returns."""
    rng = np.random.default_rng(seed)
    raw = rng.uniform(0.3, 7.5, SCANNER.raw_shape).astype(np.float32)
    raw[rng.random(raw.shape) < 0.2] = SCANNER.max_range_m
    raw[:4, :4] = SCANNER.max_range_m  # a block with no return at all
    return raw


def one_line(error: pytest.ExceptionInfo) -> str:
    text = str(error.value)
    assert "\n" not in text
    return text


def test_a_raw_scan_is_downscaled_as_geometry_does(tmp_path):
    raw = raw_scan()
    path = tmp_path / "raw.npy"
    np.save(path, raw)
    loaded = load_range_image(path)
    assert loaded.downscaled is True and loaded.input_shape == (720, 720)
    assert loaded.image.dtype == np.float32
    assert np.array_equal(loaded.image, downscale(raw, SCANNER))
    # By hand, one block: the mean of its returns; the empty block reads max_range_m.
    block = raw[10:12, 20:22]
    returns = block[block < SCANNER.max_range_m]
    assert loaded.image[5, 10] == np.float32(np.mean(returns.astype(np.float64)))
    assert loaded.image[0, 0] == SCANNER.max_range_m and loaded.image[1, 1] == SCANNER.max_range_m


def test_a_downscaled_image_is_read_as_it_is(tmp_path):
    image = downscale(raw_scan(1), SCANNER)
    path = tmp_path / "image.npy"
    np.save(path, image)
    loaded = load_range_image(path, SCANNER)
    assert loaded.downscaled is False and loaded.input_shape == (360, 360)
    assert np.array_equal(loaded.image, image)


def test_another_scanner_decides_what_is_raw(tmp_path):
    scanner = ScannerSpec(n_rows_raw=160, n_cols_raw=200)
    raw = np.full((160, 200), 2.0, dtype=np.float32)
    raw[::2, ::2] = 3.0
    path = tmp_path / "small.npy"
    np.save(path, raw)
    loaded = load_range_image(path, scanner)
    assert loaded.downscaled is True and loaded.image.shape == (80, 100)
    assert np.all(loaded.image == np.float32(2.25))


def test_an_npz_is_refused_in_one_line_without_being_opened_as_an_archive(tmp_path, monkeypatch):
    path = tmp_path / "scan.npz"
    np.savez(path, range=raw_scan())
    opened = []

    def spying_load(*args, **kwargs):
        result = real_load(*args, **kwargs)
        opened.append(result)
        return result

    real_load = np.load
    monkeypatch.setattr(range_images.np, "load", spying_load)
    with pytest.raises(InputError, match="not an .npz archive") as error:
        load_range_image(path)
    assert one_line(error).startswith("RANGE: ")
    # Told apart by its first bytes: NumPy never opens it, so no archive is left open.
    assert opened == []


@pytest.mark.parametrize(
    ("value", "match"),
    [(np.nan, "finite"), (np.inf, "finite"), (-np.inf, "finite"), (-0.5, ">= 0")],
)
def test_bad_raw_ranges_are_refused_before_downscaling(tmp_path, value, match):
    raw = raw_scan()
    raw[100, 200] = value  # down-scaling would hide it as a no-return or a mean
    path = tmp_path / "raw.npy"
    np.save(path, raw)
    with pytest.raises(InputError, match=match) as error:
        load_range_image(path, field="--range")
    text = one_line(error)
    assert text.startswith("--range: ") and "'1 pixel(s)'" in text


@pytest.mark.parametrize(
    ("array", "match"),
    [
        (np.ones((2, 360, 360), dtype=np.float32), "2-D range image, got shape (2, 360, 360)"),
        (np.ones(360, dtype=np.float32), "2-D range image, got shape (360,)"),
        (np.ones((720, 720), dtype=np.int32), "dtype"),
    ],
)
def test_arrays_that_are_not_a_range_image_are_refused(tmp_path, array, match):
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(InputError) as error:
        load_range_image(path)
    assert match in one_line(error)


def test_missing_unreadable_and_folder_paths_are_refused(tmp_path):
    with pytest.raises(InputError, match="does not exist") as error:
        load_range_image(tmp_path / "missing.npy")
    assert str(tmp_path / "missing.npy") in one_line(error)
    with pytest.raises(InputError, match="does not exist or is not a file"):
        load_range_image(tmp_path)
    garbage = tmp_path / "garbage.npy"
    garbage.write_bytes(b"not an array")
    with pytest.raises(InputError, match="not a readable .npy array") as error:
        load_range_image(garbage)
    one_line(error)


def test_save_round_trips_as_float32_and_refuses_to_overwrite(tmp_path):
    image = downscale(raw_scan(2), SCANNER).astype(np.float64)
    path = save_range_image(tmp_path / "out.npy", image)
    assert np.load(path).dtype == np.float32
    assert np.array_equal(load_range_image(path).image, image.astype(np.float32))
    with pytest.raises(InputError, match="exists"):
        save_range_image(path, image)
    save_range_image(path, np.zeros_like(image), overwrite=True)
    assert np.all(np.load(path) == 0)


def write_header_only(path, shape, descr="<f4", data=b"\0" * 64):
    """A small ``.npy`` file whose header claims ``shape``, followed by a few bytes."""
    with open(path, "wb") as handle:
        np.lib.format.write_array_header_1_0(
            handle, {"descr": descr, "fortran_order": False, "shape": shape}
        )
        handle.write(data)


@pytest.mark.parametrize(
    ("shape", "match"),
    [
        ((10**6, 10**6), "claims shape (1000000, 1000000), larger than the scanner's raw scan"),
        ((721, 720), "claims shape (721, 720)"),
        ((10**9, 10**9, 10**9), "2-D range image, got shape (1000000000, 1000000000, 1000000000)"),
    ],
)
def test_a_header_claiming_a_huge_shape_is_refused_before_allocating(
    tmp_path, monkeypatch, shape, match
):
    path = tmp_path / "huge.npy"
    write_header_only(path, shape)
    monkeypatch.setattr(range_images.np, "load", lambda *a, **k: pytest.fail("np.load called"))
    with pytest.raises(InputError) as error:
        load_range_image(path)
    assert match in one_line(error)


def test_a_truncated_array_of_a_plausible_shape_is_refused_in_one_line(tmp_path):
    path = tmp_path / "short.npy"
    write_header_only(path, (720, 720))
    with pytest.raises(InputError, match="not a readable .npy array") as error:
        load_range_image(path)
    one_line(error)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"0.5, 0.7, 1.2\n0.4, 0.8, 1.1\n", "not a NumPy .npy file"),
        (b"", "not a NumPy .npy file"),
    ],
)
def test_a_text_file_named_npy_gets_no_pickle_advice(tmp_path, content, match):
    path = tmp_path / "ranges.npy"
    path.write_bytes(content)
    with pytest.raises(InputError, match=match) as error:
        load_range_image(path)
    assert "pickle" not in one_line(error)


def test_an_object_array_is_refused_without_pickle_advice(tmp_path):
    path = tmp_path / "objects.npy"
    np.save(path, np.array([[1.0, None]], dtype=object), allow_pickle=True)
    with pytest.raises(InputError, match="Python objects") as error:
        load_range_image(path)
    assert "pickle" not in one_line(error)
