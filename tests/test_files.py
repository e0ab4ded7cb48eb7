"""afford._files: file outputs replace only regular files, never through or over a link, and get
the mode the umask gives."""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from afford._files import (
    atomic_save_npy,
    atomic_write_bytes,
    atomic_write_text,
    check_folder_writable,
    check_writable,
    current_umask,
    path_kind,
)
from afford.cli import main
from afford.errors import InputError


@pytest.fixture
def umask():
    """Set the umask for one test and restore it after."""
    old = os.umask(0o022)
    os.umask(old)
    yield lambda mask: os.umask(mask)
    os.umask(old)


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0, err
    return err


# -- what may be replaced ---------------------------------------------------------------------


def test_a_fifo_is_never_replaced(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        check_writable(fifo, overwrite=True)
    with pytest.raises(InputError, match="FIFO"):
        atomic_write_text(fifo, "x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_character_device_is_never_replaced():
    with pytest.raises(InputError, match="character device"):
        check_writable("/dev/null", overwrite=True)


@pytest.mark.parametrize("target", ["file", "missing", "folder"])
def test_a_symbolic_link_is_refused_not_replaced(tmp_path, target):
    real = tmp_path / "real.json"
    if target == "file":
        real.write_text("{}")
    elif target == "folder":
        real.mkdir()
    link = tmp_path / "link.json"
    link.symlink_to(real)
    for overwrite in (False, True):
        with pytest.raises(InputError, match="symbolic link"):
            check_writable(link, overwrite=overwrite)
    with pytest.raises(InputError, match="symbolic link"):
        atomic_write_text(link, "x")
    assert link.is_symlink() and os.readlink(link) == str(real)
    if target == "file":
        assert real.read_text() == "{}"


@pytest.mark.parametrize("overwrite", [False, True])
def test_a_folder_is_not_a_file_output(tmp_path, monkeypatch, overwrite):
    monkeypatch.chdir(tmp_path)
    for path in (".", "..", str(tmp_path)):
        with pytest.raises(InputError, match="is a folder"):
            check_writable(path, overwrite=overwrite)


def test_a_regular_file_is_replaced_only_with_overwrite(tmp_path):
    path = tmp_path / "a.json"
    path.write_text("old")
    with pytest.raises(InputError, match="exists; pass --overwrite"):
        check_writable(path)
    assert check_writable(path, overwrite=True) == path
    with pytest.raises(InputError, match="folder does not exist"):
        check_writable(tmp_path / "no" / "a.json", overwrite=True)


def test_path_kind_names_what_is_there(tmp_path):
    os.mkfifo(tmp_path / "f")
    (tmp_path / "l").symlink_to(tmp_path / "nothing")
    assert path_kind(tmp_path / "f") == "FIFO (named pipe)"
    assert path_kind(tmp_path / "l") == "symbolic link"
    assert path_kind(tmp_path) == "folder"
    assert path_kind(tmp_path / "absent") is None
    assert path_kind("/dev/null") == "character device"


def test_a_folder_output_replaces_only_what_afford_wrote(tmp_path):
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    ours.mkdir()
    theirs.mkdir()

    def foreign(path):
        return None if path.name == "ours" else "exists and is not ours"

    kw = {"foreign": foreign, "what": "a test folder"}
    assert check_folder_writable(ours, overwrite=True, **kw) == ours
    with pytest.raises(InputError, match="exists; pass --overwrite"):
        check_folder_writable(ours, overwrite=False, **kw)
    with pytest.raises(InputError, match="not ours; refusing to delete it"):
        check_folder_writable(theirs, overwrite=True, **kw)
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="is a regular file, not a test folder"):
        check_folder_writable(tmp_path / "file", overwrite=True, **kw)
    (tmp_path / "link").symlink_to(ours)
    with pytest.raises(InputError, match="symbolic link"):
        check_folder_writable(tmp_path / "link", overwrite=True, **kw)
    for name in (".", "..", "/"):
        with pytest.raises(InputError, match="names no folder of its own"):
            check_folder_writable(name, overwrite=True, **kw)


# -- modes ------------------------------------------------------------------------------------


def test_the_umask_is_read_without_changing_it(umask):
    umask(0o027)
    assert current_umask() == 0o027
    assert current_umask() == 0o027


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o002, 0o077])
def test_new_files_get_the_mode_of_the_umask(tmp_path, umask, mask):
    umask(mask)
    atomic_write_bytes(tmp_path / "a.bin", b"x")
    atomic_save_npy(tmp_path / "b.npy", np.zeros(3))
    for name in ("a.bin", "b.npy"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o666 & ~mask, name


def test_a_replaced_file_keeps_its_mode(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "a.txt"
    path.write_text("old")
    path.chmod(0o640)
    atomic_write_text(path, "new")
    assert path.read_text() == "new"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o640


# -- through the command line -----------------------------------------------------------------


def test_scene_out_a_fifo_or_a_link_is_refused_with_one_line(tmp_path, capsys):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    link = tmp_path / "link.json"
    (tmp_path / "mine.json").write_text('{"mine": 1}')
    link.symlink_to(tmp_path / "mine.json")
    for out, words in ((fifo, "FIFO"), (link, "symbolic link"), (tmp_path, "is a folder")):
        assert main(["scene", "--sampler", "clutter", "--out", str(out), "--overwrite"]) == 2
        assert words in _one_error_line(capsys)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and link.is_symlink()
    assert json.loads((tmp_path / "mine.json").read_text()) == {"mine": 1}


def test_scene_out_dot_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["scene", "--sampler", "clutter", "--out", ".", "--overwrite"]) == 2
    assert "is a folder" in _one_error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_scene_files_get_the_umask_mode(tmp_path, umask, capsys):
    umask(0o022)
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    assert main(["scene", "--sampler", "clutter", "--out", str(out), "--png", str(png)]) == 0
    for path in (out, png):
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o644, path


# -- every command that writes goes through the checks ----------------------------------------


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A scene, a range image, a 0.2.0 dataset and model, and a FIFO and a link to refuse."""
    import shutil
    from pathlib import Path

    folder = tmp_path_factory.mktemp("inputs")
    fixtures = Path(__file__).parent / "fixtures" / "v020"
    shutil.copytree(fixtures / "clutter4.zarr", folder / "ds.zarr")
    shutil.copy(fixtures / "model20.npz", folder / "m.npz")
    assert main(["scene", "--sampler", "clutter", "--out", str(folder / "s.json")]) == 0
    assert main(["scan", str(folder / "s.json"), "--out", str(folder / "r.npy")]) == 0
    os.mkfifo(folder / "fifo")
    (folder / "real.png").write_bytes(b"mine")
    (folder / "link").symlink_to(folder / "real.png")
    return folder


COMMANDS = {
    "scene --out": ["scene", "--sampler", "clutter", "--out", "{T}"],
    "scene --png": ["scene", "--sampler", "clutter", "--out", "{D}/s2.json", "--png", "{T}"],
    "scan --out": ["scan", "{D}/s.json", "--out", "{T}"],
    "scan --png": ["scan", "{D}/s.json", "--out", "{D}/r2.npy", "--png", "{T}"],
    "simulate --png": ["simulate", "{D}/s.json", "--png", "{T}"],
    "features --out": ["features", "{D}/r.npy", "--out", "{T}"],
    "features --png": ["features", "{D}/r.npy", "--png", "{T}"],
    "explore --out": ["explore", "--sampler", "clutter", "--episodes", "2", "--out", "{T}"],
    "info --png": ["info", "{D}/ds.zarr", "--png", "{T}"],
    "learn --out": ["learn", "{D}/ds.zarr", "--out", "{T}"],
    "predict --png": ["predict", "{D}/m.npz", "{D}/r.npy", "--png", "{T}"],
    "demo --out": ["demo", "--train-episodes", "20", "--scenes", "0", "--out", "{T}"],
}


@pytest.mark.parametrize("target", ["fifo", "link", "."])
@pytest.mark.parametrize("command", list(COMMANDS))
def test_no_command_replaces_a_fifo_a_link_or_dot(inputs, command, target, monkeypatch, capsys):
    monkeypatch.chdir(inputs)
    before = sorted(p.name for p in inputs.iterdir())
    path = "." if target == "." else str(inputs / target)
    argv = [a.replace("{T}", path).replace("{D}", str(inputs)) for a in COMMANDS[command]]
    assert main([*argv, "--overwrite"]) == 2
    flag = command.split()[1]
    err = _one_error_line(capsys)
    assert err.startswith(f"error: {flag}: "), err
    assert stat.S_ISFIFO(os.lstat(inputs / "fifo").st_mode)
    assert (inputs / "link").is_symlink() and (inputs / "real.png").read_bytes() == b"mine"
    assert sorted(p.name for p in inputs.iterdir()) == before
