"""The writer's files survive a power cut: each is fsynced before its rename, its folder after.

A power cut cannot be tested; what can is the order of the system calls the promise rests on
(docs/dataset.md, "Blocks, crashes and resume"), recorded by wrapping ``os.fsync`` and
``os.replace`` / ``os.rename``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from _explore_fakes import fake_episode

from afford.data import store
from afford.data.records import RunConfig

RUN = RunConfig(sampler="fake", seed=3, n_episodes=6, block_size=3)


@pytest.fixture
def calls(monkeypatch) -> list[tuple[str, str, str]]:
    """``("fsync", path, "")`` and ``("rename", source, target)`` as the writer makes them."""
    found: list[tuple[str, str, str]] = []
    fsync, replace, rename = os.fsync, os.replace, os.rename

    def recording_fsync(fd: int) -> None:
        found.append(("fsync", os.readlink(f"/proc/self/fd/{fd}"), ""))
        fsync(fd)

    def recording_replace(src, dst, *args, **kwargs) -> None:
        found.append(("rename", str(Path(src).resolve()), str(Path(dst).resolve())))
        replace(src, dst, *args, **kwargs)

    def recording_rename(src, dst, *args, **kwargs) -> None:
        found.append(("rename", str(Path(src).resolve()), str(Path(dst).resolve())))
        rename(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "fsync", recording_fsync)
    monkeypatch.setattr(os, "replace", recording_replace)
    monkeypatch.setattr(os, "rename", recording_rename)
    return found


def _new_store(path: Path) -> None:
    layout = store.Layout.from_record(fake_episode(0, RUN))
    store.create_store(path, RUN, layout, store.make_attrs(RUN, layout, versions={}))


def _assert_durable_renames(calls: list[tuple[str, str, str]]) -> list[str]:
    """Each rename: its source fsynced just before, the target's folder just after."""
    renamed = []
    for i, (kind, source, target) in enumerate(calls):
        if kind != "rename":
            continue
        assert ("fsync", source, "") in calls[:i], f"{source} renamed before it was fsynced"
        folder = str(Path(target).parent)
        later = [c for c in calls[i + 1 :] if c[0] == "fsync"]
        assert later and later[0][1] == folder, f"{folder} not fsynced after the rename"
        renamed.append(target)
    return renamed


def test_a_block_is_written_durably_and_its_done_marks_last(tmp_path, calls):
    path = tmp_path / "d.zarr"
    _new_store(path)
    calls.clear()
    group = store.open_for_writing(path)
    records = [fake_episode(k, RUN) for k in RUN.block_range(1)]
    store.write_block(group, RUN, store.pack_block(RUN, 1, records))
    renamed = _assert_durable_renames(calls)
    chunks = {Path(t).relative_to(path.resolve()).parts[0]: t for t in renamed}
    assert set(chunks) == {*store.WRITE_ORDER, "done"}
    # The done chunk is renamed into place after every other chunk is durable.
    done_at = renamed.index(chunks["done"])
    assert done_at == len(renamed) - 1
    assert np.asarray(group["done"][:]).tolist() == [False] * 3 + [True] * 3


def test_a_new_dataset_is_durable_before_and_after_its_rename(tmp_path, calls):
    path = tmp_path / "new.zarr"
    _new_store(path)
    renamed = _assert_durable_renames(calls)
    # The skeleton's folder, last, under its name; before, every one of its files (all the
    # metadata, the coordinates' chunks) in the hidden folder it was built in.
    assert renamed[-1] == str(path.resolve())
    hidden = Path(renamed[0]).relative_to(tmp_path.resolve()).parts[0]
    assert hidden.startswith(".new.zarr.creating-")
    built = {Path(t).relative_to(tmp_path.resolve() / hidden) for t in renamed[:-1]}
    assert built == {p.relative_to(path) for p in path.rglob("*") if p.is_file()}
    assert len(built) > 10


def test_a_failed_write_leaves_no_partial_file(tmp_path, monkeypatch):
    from afford.data.durable import durable_write

    def failing_fsync(fd: int) -> None:
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "fsync", failing_fsync)
    with pytest.raises(OSError, match="Input/output"):
        durable_write(tmp_path / "sub" / "chunk", b"data")
    assert not (tmp_path / "sub" / "chunk").exists()
    assert list((tmp_path / "sub").iterdir()) == []
