"""``explore --overwrite`` replaces only a folder afford wrote, all of it, and never a link, a
FIFO or a device; the dataset's files get the umask's modes."""

from __future__ import annotations

import functools
import os
import stat
from pathlib import Path

import pytest
from _compare import assert_same_arrays
from _explore_fakes import run_fake as explore_fake

from afford._files import current_umask
from afford.cli import main
from afford.data import store as store_module
from afford.errors import InputError

#: Four fake episodes in blocks of two.
run_fake = functools.partial(explore_fake, episodes=4, block_size=2)


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture
def dataset(tmp_path):
    out = tmp_path / "data.zarr"
    run_fake(out)
    return out


def test_a_link_to_a_dataset_is_refused_and_kept(dataset, tmp_path):
    link = tmp_path / "link.zarr"
    link.symlink_to(dataset)
    before = _tree(dataset)
    with pytest.raises(InputError, match="symbolic link") as error:
        run_fake(link, overwrite=True, seed=4)
    assert error.value.field == "--out"
    assert link.is_symlink() and os.readlink(link) == str(dataset)
    assert _tree(dataset) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.zarr", "link.zarr"]
    # remove_dataset, the deleting step itself, refuses a link too.
    with pytest.raises(InputError, match="symbolic link"):
        store_module.remove_dataset(link)
    assert link.is_symlink()


def test_a_fifo_or_a_device_is_never_replaced(tmp_path):
    fifo = tmp_path / "pipe.zarr"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        run_fake(fifo, overwrite=True)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    with pytest.raises(InputError, match="character device"):
        run_fake(Path("/dev/null"), overwrite=True)


def test_dot_is_refused(dataset, monkeypatch):
    monkeypatch.chdir(dataset)
    with pytest.raises(InputError, match="names no folder of its own"):
        run_fake(Path("."), overwrite=True)
    assert store_module.foreign_dataset(Path(".")) is None  # it is a dataset, still refused


def test_a_file_added_to_a_dataset_is_never_deleted(dataset):
    (dataset / "notes.txt").write_text("mine")
    (dataset / "plots").mkdir()
    before = _tree(dataset)
    with pytest.raises(InputError, match="holds notes.txt, plots, which afford did not write"):
        run_fake(dataset, overwrite=True, seed=4)
    assert _tree(dataset) == before


def test_overwrite_still_replaces_a_dataset_afford_wrote(dataset, tmp_path):
    assert store_module.foreign_dataset(dataset) is None
    run_fake(dataset, overwrite=True, seed=4)
    run_fake(tmp_path / "fresh.zarr", seed=4)
    assert_same_arrays(dataset, tmp_path / "fresh.zarr")


def test_the_dataset_gets_the_umask_modes(dataset):
    mask = current_umask()
    for path in [dataset, *dataset.rglob("*")]:
        expected = (0o777 if path.is_dir() else 0o666) & ~mask
        assert stat.S_IMODE(path.stat().st_mode) == expected, path


def test_cli_explore_out_a_link_with_overwrite_is_one_line(dataset, tmp_path, capsys):
    link = tmp_path / "link.zarr"
    link.symlink_to(dataset)
    argv = ["explore", "--sampler", "clutter", "--episodes", "2", "--workers", "1"]
    assert main([*argv, "--out", str(link), "--overwrite"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "symbolic link" in err
    assert link.is_symlink()
