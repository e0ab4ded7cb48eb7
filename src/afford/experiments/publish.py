"""``afford reproduce --publish DIR``: a reproduction as one Markdown page with its figures.

The page, ``DIR/reproduction.md``, holds per experiment the paper's numbers beside ours over the
seeds (as ``README.md`` of the reproduction) followed by the first seed's whole report (its
tables, figures and how it was made); the figures are copied to ``DIR/figures/`` as
``<experiment>-<file>.png``. So a project's docs can carry the reproduction without its datasets.

Only what afford published is ever replaced: the page by its first line, the page and the figures
by the manifest ``DIR/figures/.afford-reproduction.json`` that lists them with their SHA-256
(:mod:`afford.experiments.written`): one changed since it was published is the user's, replaced
only with ``--overwrite``. An older afford's manifest lists the figures without checksums: those
count as published as they are.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from afford._files import atomic_write_bytes, atomic_write_json, path_kind
from afford.errors import InputError
from afford.experiments.written import Written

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


def _manifest(docs: Path) -> Written:
    """What afford published in ``docs``: the page and figures with their checksums."""
    path = docs / "figures" / _MANIFEST
    written = Written(docs)
    if not path.is_file():
        return written
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
        listed = [str(name) for name in stored["files"]]
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError("--publish", str(path), "is unreadable") from None
    if isinstance(stored.get("sha256"), dict):
        return Written(docs, stored["sha256"])
    # An older afford's manifest: its figures as they are, the page by its first line.
    for name in listed:
        if (docs / "figures" / name).is_file():
            written.record(f"figures/{name}")
    if (docs / "reproduction.md").is_file():
        written.record("reproduction.md")
    return written


def check_publish(
    docs: str | os.PathLike, out: str | os.PathLike | None = None, *, overwrite: bool = False
) -> Path:
    """``docs`` if it is an existing folder whose page afford may write; else InputError.

    ``out``, the reproduction's folder, must not be ``docs`` nor hold it: the page and its
    figures would mix with the files the reproduction owns. A page changed since afford
    published it is replaced only with ``overwrite``.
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
    _manifest(docs).check(
        ["reproduction.md"],
        overwrite=overwrite,
        field="--publish",
        writer="afford reproduce --publish",
    )
    return docs


def publish_reproduction(
    out: str | os.PathLike, docs: str | os.PathLike, *, overwrite: bool = False
) -> dict[str, Any]:
    """Write ``docs/reproduction.md`` and ``docs/figures/`` from the reproduction at ``out``.

    Parameters
    ----------
    out : path
        A folder ``afford reproduce`` completed (its ``results.json``).
    docs : path
        An existing folder.
    overwrite : bool
        Replace a page or figure there that was changed since afford published it.

    Returns
    -------
    dict
        ``page`` and ``figures`` (the paths written).

    Raises
    ------
    InputError
        ``docs`` missing; a page or figure there that afford did not publish, or one changed
        since, without ``overwrite`` (checked before anything is written).
    """
    from afford.experiments.reproduce import readme_header, readme_section

    out, docs = Path(out), check_publish(docs, overwrite=overwrite)
    try:
        summary = json.loads((out / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError("--out", str(out), "holds no finished reproduction") from None
    page, figures = docs / "reproduction.md", docs / "figures"
    written = _manifest(docs)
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
    names = [f"figures/{target}" for target in copies]
    written.check(
        names, overwrite=overwrite, field="--publish", writer="afford reproduce --publish"
    )
    contents = {f"figures/{target}": source.read_bytes() for target, source in copies.items()}
    contents["reproduction.md"] = ("\n".join(parts) + "\n").encode("utf-8")
    figures.mkdir(exist_ok=True)
    # The manifest first accepts old and new content, then the new only: a run killed between
    # leaves every file recognised as published.
    for name, data in contents.items():
        written.expect(name, data)
    _save_manifest(figures, written)
    for name, data in contents.items():
        atomic_write_bytes(docs / name, data)
        written.record(name)
    _save_manifest(figures, written)
    return {"page": str(page), "figures": [str(figures / t) for t in sorted(copies)]}


def _save_manifest(figures: Path, written: Written) -> None:
    digests = written.as_json()
    listed = sorted(name.removeprefix("figures/") for name in digests if name != "reproduction.md")
    atomic_write_json(figures / _MANIFEST, {"files": listed, "sha256": digests})
