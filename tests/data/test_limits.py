"""The exploration's limits and start-up checks (issue 10, causes 4 and 5).

Every limit is checked before any work: the episode function here (:func:`forbidden_episode`)
fails the test if it is ever called, and nothing may appear at ``--out``. A start that fails
leaves nothing that blocks the same command again.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from _explore_fakes import fake_episode

from afford.cli import main
from afford.config import to_dict
from afford.data import exploration as exploration_module
from afford.data import explore, open_dataset, preflight
from afford.data.records import EpisodeRecord, RunConfig
from afford.errors import InputError
from afford.geometry import ScannerSpec

TESTS = Path(__file__).parent
CONFIGS = {"robot": {"mass": 1}, "scanner": {"max_range_m": 8.0}, "sim": {}, "features": {}}


def forbidden_episode(index: int, run: RunConfig) -> EpisodeRecord:
    """An episode function for runs that must be refused before their first episode."""
    raise AssertionError(f"episode {index} ran: the run should have been refused before")


forbidden_episode.effect_names = fake_episode.effect_names


def run_fake(out: Path, episode_fn=fake_episode, **kwargs):
    options = dict(sampler="fake", episodes=6, seed=3, block_size=3, workers=1, **CONFIGS)
    options.update(kwargs)
    return explore(out=out, episode_fn=episode_fn, **options)


def refused(out: Path, field: str, **kwargs) -> InputError:
    """Run a forbidden run at ``out``; it must be refused on ``field``, leaving nothing."""
    before = set(out.parent.iterdir())
    with pytest.raises(InputError) as error:
        run_fake(out, forbidden_episode, **kwargs)
    assert error.value.field == field
    assert set(out.parent.iterdir()) == before
    return error.value


# -- workers ----------------------------------------------------------------------------------


def test_workers_are_capped_at_four_per_core_and_one_per_pending_block():
    assert preflight.plan_workers(8, cores=2) == 8
    assert preflight.plan_workers(8, 3, cores=2) == 3  # only 3 blocks to run
    assert preflight.plan_workers(5, 0, cores=2) == 1
    assert preflight.plan_workers(None, cores=3) == 3  # the default: the cores
    assert preflight.plan_workers(None, 2, cores=3) == 2
    with pytest.raises(InputError, match=r"must be at most 8 \(4 per core, 2 cores here") as error:
        preflight.plan_workers(9, cores=2)
    assert error.value.field == "--workers" and error.value.value == 9
    with pytest.raises(InputError, match="at most 64"):
        preflight.plan_workers(1000, 500, cores=16)
    # A local Ray instance runs on this machine: the same cap. A cluster's CPUs are its own.
    with pytest.raises(InputError, match="at most 8"):
        preflight.plan_workers(1000, backend="ray", cores=2)
    assert preflight.plan_workers(1000, backend="ray", address="auto", cores=2) == 1000
    for bad in (0, -1, True, 2.0, "2"):
        with pytest.raises(InputError, match="integer >= 1"):
            preflight.plan_workers(bad, cores=2)


def test_too_many_workers_are_refused_before_any_work(tmp_path):
    limit = preflight.WORKERS_PER_CORE * preflight.available_cores()
    error = refused(tmp_path / "x.zarr", "--workers", workers=limit + 1)
    assert f"at most {limit}" in str(error)


def test_more_workers_than_blocks_run_one_per_block(tmp_path):
    summary = run_fake(tmp_path / "x.zarr", workers=2, episodes=3)  # one block of 3
    assert summary["workers"] == 1 and summary["done"] == 3


# -- block size, episodes, seed ---------------------------------------------------------------


def test_block_size_bound_follows_the_image_bytes():
    default = preflight.max_block_size(to_dict(ScannerSpec()))
    assert default == preflight.MAX_BLOCK_SIZE == 1024
    # 720 x 720 float32 images: 2 MB each, 258 of them in 512 MiB.
    assert preflight.max_block_size({"n_rows_raw": 720, "n_cols_raw": 720, "downscale": 1}) == 258
    assert preflight.max_block_size({"max_range_m": 8.0}) == 1024  # image size unknown


@pytest.mark.parametrize(
    ("kwargs", "field", "message"),
    [
        ({"block_size": 100_000}, "--block-size", "1..1024"),
        ({"block_size": 1025}, "--block-size", "at most 1024 episodes and 512 MiB"),
        ({"episodes": preflight.MAX_EPISODES + 1}, "--episodes", "1..1000000"),
        ({"seed": 2**64}, "--seed", "0..18446744073709551615 (seeds are 64-bit)"),
        ({"seed": -1}, "--seed", "(got -1)"),
        ({"seed": 1.5}, "--seed", "must be an integer"),
    ],
)
def test_limits_are_refused_before_any_work(tmp_path, kwargs, field, message):
    assert message in str(refused(tmp_path / "x.zarr", field, **kwargs))


def test_the_largest_seed_and_block_run(tmp_path):
    summary = run_fake(tmp_path / "x.zarr", seed=2**64 - 1, block_size=1024, episodes=2)
    assert summary["done"] == 2 and summary["seed"] == 2**64 - 1
    assert int(open_dataset(tmp_path / "x.zarr").attrs["seed"]) == 2**64 - 1


def test_a_stored_block_size_over_the_limit_says_to_replace_the_dataset(tmp_path, monkeypatch):
    out = tmp_path / "x.zarr"
    with monkeypatch.context() as patch:  # as a 0.2.0 dataset with blocks of 2000 would be
        patch.setattr(preflight, "MAX_BLOCK_SIZE", 4096)
        monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "1")
        with pytest.raises(Exception, match="injected failure"):
            run_fake(out, block_size=2000)
        monkeypatch.delenv("AFFORD_FAKE_FAIL_AT")
    for block_size in (None, 4):
        with pytest.raises(InputError, match=r"1\.\.1024.*replace it \(--overwrite\)") as error:
            run_fake(out, forbidden_episode, resume=True, block_size=block_size)
        assert error.value.field == "--block-size" and error.value.value == 2000
    assert run_fake(out, overwrite=True)["done"] == 6


# -- a failed start leaves nothing that blocks a rerun ----------------------------------------


def test_ray_missing_is_refused_before_anything_is_created(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    error = refused(tmp_path / "x.zarr", "--backend", backend="ray", workers=1)
    assert "pip install 'afford[ray]'" in str(error)


def test_a_start_failing_after_creation_leaves_no_dataset(tmp_path, monkeypatch):
    def no_cluster(*args, **kwargs):
        raise InputError("--ray-address", "auto", "no Ray cluster there")

    monkeypatch.setattr(preflight, "check_backend_available", lambda backend: None)
    monkeypatch.setattr(exploration_module, "run_ray", no_cluster)
    out = tmp_path / "x.zarr"
    with pytest.raises(InputError, match="no Ray cluster"):
        run_fake(out, backend="ray", ray_address="auto")
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()
    assert run_fake(out)["done"] == 6  # the same command (on the local pool) runs


KILLED_DURING_CREATION = """
import os, signal, sys
sys.path.insert(0, {tests!r})
from _explore_fakes import fake_episode
from afford.data import explore
os.rename = lambda *args: os.kill(os.getpid(), signal.SIGKILL)  # the skeleton's last step
explore(sampler="fake", episodes=6, seed=3, block_size=3, workers=1, out={out!r},
        episode_fn=fake_episode, robot={{"mass": 1}}, scanner={{"max_range_m": 8.0}},
        sim={{}}, features={{}})
"""


def test_a_creation_killed_midway_is_cleared_by_the_rerun(tmp_path):
    out = tmp_path / "x.zarr"
    code = KILLED_DURING_CREATION.format(tests=str(TESTS), out=str(out))
    killed = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120)
    assert killed.returncode == -9, killed.stderr.decode()
    [left] = list(tmp_path.iterdir())
    assert left.name.startswith(".x.zarr.creating-") and not out.exists()
    assert run_fake(out)["done"] == 6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.zarr"]


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_only_creating_folders_of_dead_processes_of_this_host_are_cleared(tmp_path):
    out = tmp_path / "x.zarr"
    name = preflight.creating_name(out)
    host, pid = name[len(".x.zarr.creating-") :].rsplit("-", 2)[:2]
    assert pid == str(os.getpid())
    folders = {
        "dead": f".x.zarr.creating-{host}-{_dead_pid()}-0123abcd",
        "alive": f".x.zarr.creating-{host}-{os.getppid()}-0123abcd",
        "other host": f".x.zarr.creating-elsewhere-{_dead_pid()}-0123abcd",
        "0.2.0's": ".x.zarr.creating-0123abcd",
        "another dataset's": f".y.zarr.creating-{host}-{_dead_pid()}-0123abcd",
    }
    for folder in folders.values():
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "zarr.json").write_text("{}")
    assert preflight.remove_stale_creating(out) == [tmp_path / folders["dead"]]
    left = {p.name for p in tmp_path.iterdir()}
    assert left == set(folders.values()) - {folders["dead"]}


# -- an output folder that cannot be written --------------------------------------------------


def _as_unprivileged(function) -> str:
    """``function()``'s result (a str) run without root's right to write anywhere.

    Root writes into read-only folders, so as root the function runs in a forked child that
    has become ``nobody``; otherwise here.
    """
    if os.geteuid() != 0:
        return function()
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: no zarr or thread use below, only os calls and the checks
        try:
            os.close(read)
            os.setgid(65534)
            os.setuid(65534)
            result = function()
        except BaseException as error:  # noqa: BLE001 - reported to the parent
            result = f"child failed: {type(error).__name__}: {error}"
        os.write(write, result.encode())
        os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as handle:
        result = handle.read().decode()
    os.waitpid(pid, 0)
    return result


@pytest.fixture
def shared_folder():
    """A folder every user may traverse (pytest's own tmp folders are root's only)."""
    base = Path(tempfile.mkdtemp(prefix="afford-limits-", dir="/tmp"))
    base.chmod(0o755)
    yield base
    for folder in [base, *base.rglob("*")]:
        if folder.is_dir():
            folder.chmod(0o755)
    import shutil

    shutil.rmtree(base)


def _outcome(out: Path, **kwargs) -> str:
    def attempt() -> str:
        try:
            run_fake(out, forbidden_episode, **kwargs)
        except InputError as error:
            return f"InputError {error.field}: {error}"
        except Exception as error:  # noqa: BLE001
            return f"{type(error).__name__}: {error}"
        return "ran"

    return attempt


def test_a_read_only_out_folder_is_refused_before_any_work(shared_folder):
    read_only, writable = shared_folder / "ro", shared_folder / "rw"
    read_only.mkdir(mode=0o555)
    writable.mkdir(mode=0o777)
    read_only.chmod(0o555)
    writable.chmod(0o777)
    result = _as_unprivileged(_outcome(read_only / "x.zarr"))
    assert result.startswith("InputError --out:"), result
    assert f"its folder {read_only} is not writable" in result
    # The same run in a writable folder passes the check and reaches its first episode.
    result = _as_unprivileged(_outcome(writable / "x.zarr"))
    assert "episode 0 ran" in result, result
    assert list(read_only.iterdir()) == []


def test_a_read_only_dataset_is_refused_before_resuming(shared_folder, monkeypatch):
    out = shared_folder / "x.zarr"
    monkeypatch.setenv("AFFORD_FAKE_FAIL_AT", "4")
    with pytest.raises(Exception, match="injected failure"):
        run_fake(out)
    for folder in [out, *out.rglob("*")]:
        if folder.is_dir():
            folder.chmod(0o555)

    def check() -> str:
        try:
            preflight.check_out_writable(out, existing=True, resume=True)
        except InputError as error:
            return str(error)
        return "passed"

    assert _as_unprivileged(check).startswith(f"--out: cannot be written: {out} is read-only")
    (out / "range_images").chmod(0o777)
    (out / "range_images" / "c").chmod(0o777)
    out.chmod(0o777)
    result = _as_unprivileged(check)
    assert "is read-only" in result and f"{out}/" in result, result  # a folder inside


# -- on the command line: one line, exit 2, before any work -----------------------------------


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--workers", "100000"], "--workers: must be at most"),
        (["--block-size", "100000"], "--block-size: must be an integer in 1..1024"),
        (["--episodes", "10000000"], "--episodes: must be an integer in 1..1000000"),
        (["--seed", "-1"], "--seed: must be an integer >= 0 (got -1)"),
        (["--seed", str(2**64)], "--seed: must be an integer in 0..18446744073709551615"),
    ],
)
def test_cli_refuses_limits_in_one_line(tmp_path, capsys, monkeypatch, flags, message):
    # Were a check missing, the run would fail at its first episode instead of running it.
    monkeypatch.setattr(exploration_module, "explore_episode", forbidden_episode)
    out = tmp_path / "x.zarr"
    argv = ["explore", "--sampler", "clutter", "--episodes", "2", "--out", str(out), *flags]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert list(tmp_path.iterdir()) == []


def test_cli_refuses_ray_when_it_is_not_installed(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(exploration_module, "explore_episode", forbidden_episode)
    monkeypatch.setitem(sys.modules, "ray", None)
    out = tmp_path / "x.zarr"
    argv = ["explore", "--sampler", "clutter", "--episodes", "2", "--out", str(out)]
    assert main([*argv, "--backend", "ray", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--backend: needs Ray: pip install" in err, err
    assert list(tmp_path.iterdir()) == []
