"""What a deletion (``explore --overwrite``) killed midway leaves beside the dataset, and after.

``store.remove_dataset`` renames the old dataset to ``.<name>.deleting-<host>-<pid>-<random>``
and deletes it there; a kill -9 in between leaves that folder. A later run clears it when it is
afford's beyond doubt (this host, its process gone, nothing in it but a dataset's files) and
otherwise names it in the summary for the user to remove: it never deletes what afford did not
write.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from _explore_fakes import run_fake

from afford.commands.data import render_explore
from afford.data import open_dataset, preflight


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def _host() -> str:
    name = preflight.deleting_name(Path("x.zarr"))
    return name[len(".x.zarr.deleting-") :].rsplit("-", 2)[0]


def _deleting(tmp_path: Path) -> list[str]:
    return sorted(p.name for p in tmp_path.iterdir() if ".deleting-" in p.name)


# Deletes one chunk file, then waits to be killed: a deletion caught midway.
KILLED_DELETION = """
import shutil, sys, time
from pathlib import Path
from afford.data import store

def first_file_then_wait(folder, *args, **kwargs):
    next(p for p in Path(folder).rglob("*") if p.is_file() and p.name != "zarr.json").unlink()
    print("deleting", flush=True)
    time.sleep(120)

shutil.rmtree = first_file_then_wait
store.remove_dataset(Path(sys.argv[1]))
"""


def test_a_deletion_killed_midway_is_cleared_by_the_next_run(tmp_path):
    out = tmp_path / "x.zarr"
    run_fake(out)
    child = subprocess.Popen(
        [sys.executable, "-c", KILLED_DELETION, str(out)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout.readline() == "deleting\n"
        left = _deleting(tmp_path)
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.kill()
        child.wait()
    # The old dataset is gone from --out, half deleted under a name holding host and process.
    assert not out.exists()
    assert left == [f".x.zarr.deleting-{_host()}-{child.pid}-{left[0][-8:]}"]
    summary = run_fake(out)
    assert _deleting(tmp_path) == []
    assert summary["leftovers"] == [] and open_dataset(out).done.all()


def test_an_overwrite_leaves_nothing_beside_the_dataset(tmp_path):
    out = tmp_path / "x.zarr"
    run_fake(out)
    summary = run_fake(out, overwrite=True, seed=4)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.zarr"]
    assert summary["leftovers"] == [] and open_dataset(out).attrs["seed"] == 4


@pytest.fixture
def deleting_folders(tmp_path):
    """Folders named as deletions of ``x.zarr``, each holding part of a dataset."""
    source = tmp_path / "source.zarr"
    run_fake(source)
    host, dead = _host(), _dead_pid()
    names = {
        "dead": f".x.zarr.deleting-{host}-{dead}-0123abcd",
        "alive": f".x.zarr.deleting-{host}-{os.getppid()}-0123abcd",
        "other host": f".x.zarr.deleting-elsewhere-{dead}-0123abcd",
        "older afford": ".x.zarr.deleting-0123abcd",
        "a user's file in it": f".x.zarr.deleting-{host}-{dead}-4567cdef",
        "another dataset's": f".y.zarr.deleting-{host}-{dead}-0123abcd",
    }
    for name in names.values():
        shutil.copytree(source, tmp_path / name)
        # Half deleted: the features' chunks are gone.
        shutil.rmtree(tmp_path / name / "features" / "c", ignore_errors=True)
    (tmp_path / names["a user's file in it"] / "notes.txt").write_text("mine")
    shutil.rmtree(source)
    return names


def test_only_a_dead_processs_deletion_of_a_dataset_is_cleared(tmp_path, deleting_folders):
    out = tmp_path / "x.zarr"
    names = deleting_folders
    assert preflight.remove_stale_deleting(out) == [tmp_path / names["dead"]]
    left = {p.name for p in tmp_path.iterdir()}
    assert left == set(names.values()) - {names["dead"]}
    # Each left folder's own file is still there.
    assert (tmp_path / names["a user's file in it"] / "notes.txt").read_text() == "mine"


def test_the_run_names_what_it_leaves_for_the_user_to_remove(tmp_path, deleting_folders):
    out = tmp_path / "x.zarr"
    names = deleting_folders
    summary = run_fake(out)
    listed = {Path(item["path"]).name: item["why"] for item in summary["leftovers"]}
    # Not the live process's (a deletion under way), nor another dataset's.
    assert set(listed) == {names["other host"], names["older afford"], names["a user's file in it"]}
    assert "host elsewhere" in listed[names["other host"]]
    assert "older afford" in listed[names["older afford"]]
    assert "files that afford does not write" in listed[names["a user's file in it"]]
    assert not (tmp_path / names["dead"]).exists()
    text = render_explore(summary)
    for name in listed:
        assert f"note: remove {tmp_path / name} yourself" in text


def test_a_link_named_as_a_deletion_is_neither_followed_nor_listed(tmp_path):
    out = tmp_path / "x.zarr"
    target = tmp_path / "precious"
    target.mkdir()
    (target / "0").write_text("mine")
    link = tmp_path / f".x.zarr.deleting-{_host()}-{_dead_pid()}-0123abcd"
    link.symlink_to(target)
    summary = run_fake(out)
    assert link.is_symlink() and (target / "0").read_text() == "mine"
    assert summary["leftovers"] == []


def test_the_creation_leftovers_of_an_older_afford_are_named_too(tmp_path):
    out = tmp_path / "x.zarr"
    (tmp_path / ".x.zarr.creating-0123abcd").mkdir()
    summary = run_fake(out)
    assert [Path(item["path"]).name for item in summary["leftovers"]] == [
        ".x.zarr.creating-0123abcd"
    ]
    assert (tmp_path / ".x.zarr.creating-0123abcd").is_dir()
