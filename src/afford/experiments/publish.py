"""``afford reproduce --publish DIR``: a reproduction as one Markdown page with its figures.

The page, ``DIR/reproduction.md``, holds per experiment the paper's numbers beside ours over the
seeds (as ``README.md`` of the reproduction) followed by the first seed's whole report (its
tables, figures and how it was made); the figures are written to ``DIR/figures/`` as
``<experiment>-<file>.png``. So a project's docs can carry the reproduction without its datasets.
Like the README, the page is rendered from results alone (:func:`render_page`, pure): the
reproduction's summary and each first seed's report as its experiment renders it from its
``results.json`` (:func:`first_reports`, in a temporary folder; the report folders are not
touched).

Only what afford published is ever replaced: the page by its first line, the page and the figures
by the manifest ``DIR/figures/.afford-reproduction.json`` that lists them with their SHA-256
(:mod:`afford.experiments.written`): one changed since it was published is the user's, replaced
only with ``--overwrite``. An older afford's manifest lists the figures without checksums: those
count as published as they are.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from afford._files import atomic_write_bytes, atomic_write_json, path_kind
from afford.errors import InputError
from afford.experiments.written import Written

__all__ = [
    "PAGE_MARKER",
    "ReportRender",
    "check_publish",
    "first_reports",
    "publish_reproduction",
    "render_page",
    "write_page",
]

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
    docs: str | os.PathLike,
    out: str | os.PathLike | None = None,
    *,
    overwrite: bool = False,
    out_flag: str = "--out",
) -> Path:
    """``docs`` if it is an existing folder whose page afford may write; else InputError.

    ``out``, the reproduction's folder (given as ``out_flag``: ``--out``, or ``--render``),
    must not be ``docs`` nor hold it: the page and its figures would mix with the files the
    reproduction owns. A page changed since afford published it is replaced only with
    ``overwrite``.
    """
    docs = Path(docs)
    if path_kind(docs) != "folder":
        raise InputError("--publish", str(docs), "must be an existing folder")
    if out is not None and docs.resolve().is_relative_to(Path(out).resolve()):
        same = docs.resolve() == Path(out).resolve()
        raise InputError(
            "--publish",
            str(docs),
            f"must differ from {out_flag}" if same else f"must not lie inside {out_flag}",
        )
    _check_page(docs / "reproduction.md")
    _manifest(docs).check(
        ["reproduction.md"],
        overwrite=overwrite,
        field="--publish",
        writer="afford reproduce --publish",
    )
    return docs


@dataclasses.dataclass(frozen=True, kw_only=True)
class ReportRender:
    """A report as its experiment's ``render`` gives it from its ``results.json``.

    Attributes
    ----------
    markdown : str
        ``report.md``.
    files : mapping of str to bytes
        The figures it wrote, by their names in the report's folder.
    """

    markdown: str
    files: Mapping[str, bytes]


def first_reports(out: str | os.PathLike, summary: Mapping[str, Any]) -> dict[str, ReportRender]:
    """Each experiment's first seed's report, rendered from its ``results.json`` alone.

    The report is rendered in a temporary folder (:func:`afford.experiments.runner.render_report`,
    with the data files its ``results.json`` names beside it); the report's own folder under
    ``out`` is left as it is.

    Parameters
    ----------
    out : path
        The reproduction's folder.
    summary : mapping
        Its summary (``results.json``): the reports of each experiment.

    Returns
    -------
    dict of str to ReportRender
        Per experiment of ``summary``, in its order.

    Raises
    ------
    InputError
        A first seed's ``results.json`` missing or another experiment's, a data file it
        names missing, or results its experiment's ``render`` cannot draw.
    """
    from afford.experiments.runner import render_report

    out = Path(out)
    reports: dict[str, ReportRender] = {}
    with tempfile.TemporaryDirectory(prefix="afford-publish-") as scratch:
        for name, entry in summary["experiments"].items():
            source = (out / entry["reports"][0]).parent
            folder = Path(scratch) / name
            folder.mkdir()
            try:
                text = (source / "results.json").read_text(encoding="utf-8")
                (folder / "results.json").write_text(text, encoding="utf-8")
                kept = {"results.json", *json.loads(text).get("data_files", [])}
                for data in sorted(kept - {"results.json"}):
                    shutil.copyfile(source / data, folder / data)
            except (OSError, UnicodeDecodeError, ValueError, AttributeError) as error:
                reason = f"its first report cannot be rendered from its results ({error})"
                raise InputError("--out", str(source), reason) from None
            try:
                render_report(folder, name=name)
            except InputError:
                raise
            except (KeyError, IndexError, TypeError, ValueError) as error:
                # Results an older afford wrote, without a number today's render reads.
                reason = f"its first report does not render from its results ({error!r})"
                raise InputError("--out", str(source), reason) from None
            files = {
                p.relative_to(folder).as_posix(): p.read_bytes()
                for p in sorted(folder.rglob("*"))
                if p.is_file() and p.relative_to(folder).as_posix() not in kept | {"report.md"}
            }
            markdown = (folder / "report.md").read_text(encoding="utf-8")
            reports[name] = ReportRender(markdown=markdown, files=files)
    return reports


def render_page(
    summary: Mapping[str, Any], reports: Mapping[str, ReportRender]
) -> dict[str, bytes]:
    """The published page and its figures, pure.

    Parameters
    ----------
    summary : mapping
        The reproduction's summary (its ``results.json``).
    reports : mapping of str to ReportRender
        Each experiment's first seed's report (:func:`first_reports`).

    Returns
    -------
    dict of str to bytes
        The files, by their paths under the published folder: ``figures/<experiment>-<file>.png``
        for every figure the reports show, then ``reproduction.md``.

    Raises
    ------
    InputError
        A report shows a figure its render did not write.
    """
    from afford.experiments.index import readme_header, readme_section

    copies: dict[str, bytes] = {}
    parts = [PAGE_MARKER, readme_header(summary)]
    for name, entry in summary["experiments"].items():
        report = reports[name]

        def relink(
            match: re.Match[str],
            name: str = name,
            report: ReportRender = report,
            where: str = entry["reports"][0],
        ) -> str:
            shown = Path(match.group(2)).as_posix()
            if shown not in report.files:
                raise InputError("--out", where, f"shows {shown}, which its render did not write")
            target = f"{name}-{Path(shown).name}"
            copies[f"figures/{target}"] = report.files[shown]
            return f"![{match.group(1)}](figures/{target})"

        section = readme_section(name, entry, summary["seeds"], figures=False, reports=False)
        first_seed = entry.get("seeds", summary["seeds"])[0]
        parts += [section, f"### The report of seed {first_seed}", ""]
        parts.append(_IMAGE.sub(relink, _report_body(report.markdown)))
        parts.append("")
    return {**copies, "reproduction.md": ("\n".join(parts) + "\n").encode("utf-8")}


def publish_reproduction(
    out: str | os.PathLike, docs: str | os.PathLike, *, overwrite: bool = False
) -> dict[str, Any]:
    """Write ``docs/reproduction.md`` and ``docs/figures/`` from the reproduction at ``out``.

    The page is :func:`render_page`'s, from the reproduction's summary and each experiment's
    first seed's report as its ``results.json`` renders (:func:`first_reports`).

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
    out, docs = Path(out), check_publish(docs, overwrite=overwrite)
    try:
        summary = json.loads((out / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError("--out", str(out), "holds no finished reproduction") from None
    return write_page(docs, render_page(summary, first_reports(out, summary)), overwrite=overwrite)


def write_page(
    docs: str | os.PathLike, contents: Mapping[str, bytes], *, overwrite: bool = False
) -> dict[str, Any]:
    """Write :func:`render_page`'s files into ``docs`` (checked by :func:`check_publish`),
    none of them the user's (without ``overwrite``), keeping their checksums in the manifest.

    Returns
    -------
    dict
        ``page`` and ``figures`` (the paths written).

    Raises
    ------
    InputError
        A page or figure there that afford did not publish, or one changed since, without
        ``overwrite`` (checked before anything is written).
    """
    docs = Path(docs)
    page, figures = docs / "reproduction.md", docs / "figures"
    written = _manifest(docs)
    names = [name for name in contents if name != "reproduction.md"]
    written.check(
        names, overwrite=overwrite, field="--publish", writer="afford reproduce --publish"
    )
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
    return {"page": str(page), "figures": [str(docs / n) for n in sorted(names)]}


def _save_manifest(figures: Path, written: Written) -> None:
    digests = written.as_json()
    listed = sorted(name.removeprefix("figures/") for name in digests if name != "reproduction.md")
    atomic_write_json(figures / _MANIFEST, {"files": listed, "sha256": digests})
