"""Active against random exploration: wall time per interaction, side by side in one run.

Run: ``python bench/bench_active.py`` (small: clutter, 96 episodes, rounds of 32, on 2 workers,
each strategy twice, alternating) or ``python bench/bench_active.py --large`` (1024 episodes in
rounds of 256: the default round, at a fifth of the paper's run). Options: ``--sampler``,
``--episodes``, ``--round``, ``--pool`` (default ``afford explore``'s, 1.5 x the round),
``--workers``, ``--repeats``, ``--param key=value``. Prints a Markdown table for
docs/benchmarks.md ("Active exploration"): per strategy the medians, per episode and as a ratio
to random's, of a whole ``explore`` call's wall time (start-up included), of its CPU time
(driver and workers: steadier than wall time on a shared machine), and of the wall time of the
episodes after the first round (active's own rounds; random's episodes there are others than
active's, its first round the same), and for active the time its driver spent relearning. An
interaction is one episode (its scan and its seven behaviours), the same unit in both; active's
time includes the scans of the candidates it did not keep."""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path


def _cpu_s() -> float:
    """CPU seconds of this process and of its children that have ended (the pool's workers
    are joined when an explore call returns)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _explore(out: Path, args: argparse.Namespace, strategy: str) -> dict[str, float]:
    """One explore call: its wall and CPU seconds, the wall seconds of its episodes after the
    first round (from the first progress report past it to the end), and the seconds its driver
    spent relearning."""
    from afford.data import explore, selection

    learning = [0.0]
    # The driver's loop (afford.data.selection.stages) calls it by this name.
    relearn = selection.relearn

    def timed(*a, **k):
        start = time.perf_counter()
        try:
            return relearn(*a, **k)
        finally:
            learning[0] += time.perf_counter() - start

    options = {}
    if strategy == "active":
        options = {"strategy": "active", "round_size": args.round, "pool": args.pool}
    past_first: list[tuple[float, int]] = []

    def progress(done: int, total: int, message: str) -> None:
        # The first report at or past the first round's end: random's episodes there are the
        # same as active's first round, so what follows compares like with like.
        if done >= args.round and not past_first:
            past_first.append((time.perf_counter(), done))

    selection.relearn = timed
    try:
        start, cpu = time.perf_counter(), _cpu_s()
        explore(
            sampler=args.sampler,
            episodes=args.episodes,
            seed=args.seed,
            out=out,
            params=args.params,
            workers=args.workers,
            progress=progress,
            **options,
        )
        end = time.perf_counter()
        mark, done = past_first[0]
        return {
            "wall": end - start,
            "cpu": _cpu_s() - cpu,
            "later_per_episode": (end - mark) / (args.episodes - done),
            "relearning": learning[0],
        }
    finally:
        selection.relearn = relearn


def _params(items: list[str], sampler: str) -> dict:
    from afford.commands.params import parse_sampler_params

    return parse_sampler_params(items, sampler)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sampler", default="clutter")
    parser.add_argument("--episodes", type=int)
    parser.add_argument("--round", type=int)
    parser.add_argument("--pool", type=int)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--param", action="append", default=[])
    parser.add_argument("--large", action="store_true", help="1024 episodes, rounds of 256")
    args = parser.parse_args(argv)
    from afford.data.active import default_pool

    args.episodes = args.episodes or (1024 if args.large else 96)
    args.round = args.round or (256 if args.large else 32)
    args.pool = args.pool or default_pool(args.round)
    args.repeats = args.repeats or (1 if args.large else 2)
    args.params = _params(args.param, args.sampler)
    folder = Path(tempfile.mkdtemp(prefix="bench-active-"))
    found: dict[str, list[dict[str, float]]] = {"random": [], "active": []}
    try:
        for repeat in range(args.repeats):
            # Alternating, so that both strategies share the machine's load as it changes.
            for strategy in ("random", "active"):
                out = folder / f"{strategy}-{repeat}.zarr"
                result = _explore(out, args, strategy)
                found[strategy].append(result)
                shutil.rmtree(out)
                print(f"# {strategy} {repeat}: {result}", file=sys.stderr)
    finally:
        shutil.rmtree(folder, ignore_errors=True)

    def median(strategy: str, key: str) -> float:
        return statistics.median(r[key] for r in found[strategy])

    rounds = -(-args.episodes // args.round)
    print(
        f"{args.sampler} {args.params or ''}, {args.episodes} episodes, "
        f"rounds of {args.round} ({rounds}), pool {args.pool}, {args.workers} workers, "
        f"{os.cpu_count()} cores, {args.repeats} run(s) each, alternating\n"
    )
    print(
        "| strategy | wall per episode | CPU per episode | wall per episode after the first "
        "round | relearning (driver) |"
    )
    print("|---|---|---|---|---|")
    base = {key: median("random", key) for key in ("wall", "cpu", "later_per_episode")}
    for strategy in ("random", "active"):
        cells = []
        for key in ("wall", "cpu", "later_per_episode"):
            value = median(strategy, key)
            per = value / (1 if key == "later_per_episode" else args.episodes)
            unit = base[key] / (1 if key == "later_per_episode" else args.episodes)
            cells.append(f"{1e3 * per:.0f} ms ({per / unit:.2f} x)")
        learnt = "-" if strategy == "random" else f"{median(strategy, 'relearning'):.1f} s a run"
        print(f"| {strategy} | {' | '.join(cells)} | {learnt} |")


if __name__ == "__main__":
    main()
