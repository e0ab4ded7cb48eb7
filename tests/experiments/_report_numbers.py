"""Every number an experiment's report.md shows must be in its results.json (issue 11)."""

from __future__ import annotations

import re
from typing import Any

import numpy as np

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?")


def numbers(data: Any) -> list[float]:
    """Every number in a JSON value, depth first."""
    if isinstance(data, bool) or data is None:
        return []
    if isinstance(data, int | float):
        return [float(data)]
    if isinstance(data, dict):
        return [v for value in data.values() for v in numbers(value)]
    if isinstance(data, list | tuple):
        return [v for value in data for v in numbers(value)]
    return []


def prose(text: str) -> str:
    """The report without what is not a result: the machinery's footer, headings, figure
    links, code spans, the behaviours' names, figure numbers and "5-fold"."""
    text = text.split("## How this was made")[0]
    text = "\n".join(
        line for line in text.splitlines() if not line.startswith("#") and "![" not in line
    )
    text = re.sub(r"`[^`]*`", "", text)
    text = re.sub(r"turn[+-]\d+", "", text)
    text = re.sub(r"Figure \d+(\(\w\))?", "", text)
    return re.sub(r"\d+-fold", "", text)


def missing_numbers(report: str, results: Any) -> list[str]:
    """The numbers shown in ``report`` that are not in ``results`` (as a value or a percentage
    of one, to the digits shown)."""
    values = np.array(numbers(results))
    candidates = np.concatenate([values, 100 * values])
    missing = []
    for token in NUMBER.findall(prose(report)):
        decimals = len(token.split(".")[1]) if "." in token else 0
        tolerance = 0.5 * 10.0**-decimals + 1e-9
        if not np.any(np.abs(np.abs(candidates) - abs(float(token))) <= tolerance):
            missing.append(token)
    return missing
