"""Write tests/slow.txt, the slow tier, from a full run's durations.

    pytest --durations=0 -q > durations.log
    python tests/make_slow_list.py durations.log [--seconds 0.5] [--merge]

A test is slow when its setup, call and teardown took more than ``--seconds`` together (a
session fixture counts where it was first built). tests/conftest.py marks the listed tests
``slow``; ``pytest -m "not slow"`` is the fast tier. ``--merge`` keeps the tests already
listed and adds the new ones: for a log of the fast tier alone (``pytest -m "not slow"
--durations=0``), whose slow tests did not run.
"""

from __future__ import annotations

import argparse
import re
from collections import defaultdict
from pathlib import Path

LINE = re.compile(r"^(\d+\.\d+)s (setup|call|teardown)\s+(\S.*)$")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log")
    parser.add_argument("--seconds", type=float, default=0.5)
    parser.add_argument("--merge", action="store_true", help="keep the tests already listed")
    args = parser.parse_args()
    seconds: dict[str, float] = defaultdict(float)
    for line in Path(args.log).read_text().splitlines():
        found = LINE.match(line)
        if found:
            seconds[found.group(3).strip()] += float(found.group(1))
    found_slow = {node for node, s in seconds.items() if s > args.seconds}
    out = Path(__file__).with_name("slow.txt")
    if args.merge and out.exists():
        found_slow |= {
            line.strip()
            for line in out.read_text().splitlines()
            if line.strip() and not line.startswith("#")
        }
    slow = sorted(found_slow)
    head = [
        f"# The slow tier: tests that took more than {args.seconds:g} s (setup, call and teardown)",
        "# in a run on 2 cores"
        + (", added to the earlier list" if args.merge else "")
        + "; made by tests/make_slow_list.py, read by tests/conftest.py.",
    ]
    out.write_text("\n".join([*head, *slow]) + "\n")
    print(
        f"{len(slow)} slow tests, {sum(seconds[n] for n in slow):.0f} s of "
        f"{sum(seconds.values()):.0f} s -> {out}"
    )


if __name__ == "__main__":
    main()
