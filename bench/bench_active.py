"""Active against random exploration: wall time per interaction, side by side in one run.

Run: ``python bench/bench_active.py`` (small: clutter, 96 episodes, rounds of 32, on 2
workers, each strategy twice, alternating) or ``python bench/bench_active.py --large``
(1024 episodes in rounds of 256: the default round, at a fifth of the paper's run). Options:
``--sampler``, ``--episodes``, ``--round``, ``--pool`` (default 2 x the round), ``--workers``,
``--repeats``, ``--param key=value``. Prints a Markdown table for docs/benchmarks.md
("Active exploration"): per strategy the median wall time of a whole ``explore`` call
(start-up included) per episode and its ratio to random's, the same for the CPU time of the
driver and its workers (steadier than wall time on a shared machine), and for active the time
its driver spent relearning. An interaction is one episode (its scan and its seven
behaviours), the same unit in both; active's time includes the scans of the candidates it did
not keep.
"""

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


def _explore(out: Path, args: argparse.Namespace, strategy: str) -> tuple[float, float, float]:
    """Wall and CPU seconds of one explore call, and the seconds its driver spent relearning."""
    from afford.data import active, explore

    learning = [0.0]
    relearn = active.relearn

    def timed(*a, **k):
        start = time.perf_counter()
        try:
            return relearn(*a, **k)
        finally:
            learning[0] += time.perf_counter() - start

    options = {}
    if strategy == "active":
        options = {"strategy": "active", "round_size": args.round, "pool": args.pool}
    active.relearn = timed
    try:
        start, cpu = time.perf_counter(), _cpu_s()
        explore(
            sampler=args.sampler,
            episodes=args.episodes,
            seed=args.seed,
            out=out,
            params=args.params,
            workers=args.workers,
            **options,
        )
        return time.perf_counter() - start, _cpu_s() - cpu, learning[0]
    finally:
        active.relearn = relearn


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
    args.episodes = args.episodes or (1024 if args.large else 96)
    args.round = args.round or (256 if args.large else 32)
    args.pool = args.pool or 2 * args.round
    args.repeats = args.repeats or (1 if args.large else 2)
    args.params = _params(args.param, args.sampler)
    folder = Path(tempfile.mkdtemp(prefix="bench-active-"))
    times: dict[str, list[float]] = {"random": [], "active": []}
    cpu: dict[str, list[float]] = {"random": [], "active": []}
    learning: list[float] = []
    try:
        for repeat in range(args.repeats):
            # Alternating, so that both strategies share the machine's load as it changes.
            for strategy in ("random", "active"):
                out = folder / f"{strategy}-{repeat}.zarr"
                wall, used, learnt = _explore(out, args, strategy)
                times[strategy].append(wall)
                cpu[strategy].append(used)
                if strategy == "active":
                    learning.append(learnt)
                shutil.rmtree(out)
                print(f"# {strategy} {repeat}: {wall:.1f} s, {used:.1f} s CPU", file=sys.stderr)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    per = {s: 1e3 * statistics.median(t) / args.episodes for s, t in times.items()}
    per_cpu = {s: 1e3 * statistics.median(t) / args.episodes for s, t in cpu.items()}
    rounds = -(-args.episodes // args.round)
    print(
        f"{args.sampler} {args.params or ''}, {args.episodes} episodes, "
        f"rounds of {args.round} ({rounds}), pool {args.pool}, {args.workers} workers, "
        f"{os.cpu_count()} cores, {args.repeats} run(s) each, alternating\n"
    )
    print(
        "| strategy | wall per episode (median) | ratio to random | CPU per episode | "
        "ratio to random | relearning (driver) |"
    )
    print("|---|---|---|---|---|---|")
    print(f"| random | {per['random']:.0f} ms | 1.00 | {per_cpu['random']:.0f} ms | 1.00 | - |")
    print(
        f"| active | {per['active']:.0f} ms | {per['active'] / per['random']:.2f} | "
        f"{per_cpu['active']:.0f} ms | {per_cpu['active'] / per_cpu['random']:.2f} | "
        f"{statistics.median(learning):.1f} s a run |"
    )


if __name__ == "__main__":
    main()
