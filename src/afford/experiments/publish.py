"""``afford reproduce --publish DIR``: a reproduction as one Markdown page with its figures.

The page, ``DIR/reproduction.md``, holds per experiment the paper's numbers beside ours over the
seeds (as ``README.md`` of the reproduction) followed by the first seed's whole report (its
tables, figures and how it was made); the figures are copied to ``DIR/figures/`` as
``<experiment>-<file>.png``. So a project's docs can carry the reproduction without its datasets.

Only what afford published is ever replaced: the page by its first line, the figures by the
manifest ``DIR/figures/.afford-reproduction.json`` that lists them.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from afford._files import atomic_write_bytes, atomic_write_json, atomic_write_text, path_kind
from afford.errors import InputError

__all__ = ["PAGE_MARKER", "check_publish", "publish_reproduction"]

#: The first line of a page afford published.
PAGE_MARKER = "<!-- written by afford reproduce --publish; rerun it rather than edit -->"
_MANIFEST = ".afford-reproduction.json"
_IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)\s]+\.png)\)")


def _report_body(text: str) -> str:
    """A report's sections (from its first ``## `` on), two heading levels down (they sit
    under the experiment's ``##`` and the report's ``###``)."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("## ")), len(lines))
    body = ["##" + line if line.startswith("#") else line for line in lines[start:]]
    return "\n".join(body)


def _check_page(page: Path) -> None:
    kind = path_kind(page)
    if kind is None:
        return
    if kind != "regular file":
        raise InputError("--publish", str(page), f"exists and is a {kind}")
    with open(page, encoding="utf-8", errors="replace") as handle:
        first = handle.readline().rstrip("\n")
    if first != PAGE_MARKER:
        raise InputError("--publish", str(page), "exists and was not written by afford reproduce")


def _manifest(figures: Path) -> list[str]:
    path = figures / _MANIFEST
    if not path.is_file():
        return []
    try:
        listed = json.loads(path.read_text(encoding="utf-8"))["files"]
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError("--publish", str(path), "is unreadable") from None
    return [str(name) for name in listed]


def check_publish(docs: str | os.PathLike, out: str | os.PathLike | None = None) -> Path:
    """``docs`` if it is an existing folder whose page afford may write; else InputError.

    ``out``, the reproduction's folder, must not be ``docs`` nor hold it: the page and its
    figures would mix with the files the reproduction owns.
    """
    docs = Path(docs)
    if path_kind(docs) != "folder":
        raise InputError("--publish", str(docs), "must be an existing folder")
    if out is not None and docs.resolve().is_relative_to(Path(out).resolve()):
        same = docs.resolve() == Path(out).resolve()
        raise InputError(
            "--publish",
            str(docs),
            "must differ from --out" if same else "must not lie inside --out",
        )
    _check_page(docs / "reproduction.md")
    return docs


def publish_reproduction(out: str | os.PathLike, docs: str | os.PathLike) -> dict[str, Any]:
    """Write ``docs/reproduction.md`` and ``docs/figures/`` from the reproduction at ``out``.

    Parameters
    ----------
    out : path
        A folder ``afford reproduce`` completed (its ``results.json``).
    docs : path
        An existing folder.

    Returns
    -------
    dict
        ``page`` and ``figures`` (the paths written).

    Raises
    ------
    InputError
        ``docs`` missing; a page or figure there that afford did not publish (checked before
        anything is written).
    """
    from afford.experiments.reproduce import readme_header, readme_section

    out, docs = Path(out), check_publish(docs)
    try:
        summary = json.loads((out / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError("--out", str(out), "holds no finished reproduction") from None
    page, figures = docs / "reproduction.md", docs / "figures"
    ours = set(_manifest(figures))
    copies: dict[str, Path] = {}
    parts = [PAGE_MARKER, readme_header(summary)]
    for name, entry in summary["experiments"].items():
        first = out / entry["reports"][0]
        report = first.read_text(encoding="utf-8")

        def relink(match: re.Match[str], name: str = name, folder: Path = first.parent) -> str:
            target = f"{name}-{Path(match.group(2)).name}"
            copies[target] = folder / match.group(2)
            return f"![{match.group(1)}](figures/{target})"

        section = readme_section(name, entry, summary["seeds"], figures=False, reports=False)
        first_seed = entry.get("seeds", summary["seeds"])[0]
        parts += [section, f"### The report of seed {first_seed}", ""]
        parts.append(_IMAGE.sub(relink, _report_body(report)))
        parts.append("")
    for target in copies:
        kind = path_kind(figures / target)
        if kind is not None and target not in ours:
            raise InputError(
                "--publish", str(figures / target), "exists and was not published by afford"
            )
    figures.mkdir(exist_ok=True)
    for target, source in copies.items():
        atomic_write_bytes(figures / target, source.read_bytes())
    atomic_write_json(figures / _MANIFEST, {"files": sorted(ours | set(copies))})
    atomic_write_text(page, "\n".join(parts) + "\n")
    return {"page": str(page), "figures": [str(figures / t) for t in sorted(copies)]}
