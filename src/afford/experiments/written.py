"""What afford wrote in a folder, by checksum: a file it did not write, or one changed since, is
the user's and is never replaced without ``--overwrite``.

``afford reproduce`` rewrites its README and results on every run and reruns unfinished reports
into their folders; ``--publish`` rewrites its page and figures. A marker or a first line says
a folder or a page is afford's, not that its content still is: a note added to the README was
replaced by the next run. So each writer keeps a manifest of the SHA-256 of every file it wrote
(:class:`Written`), and checks it before any work (:meth:`Written.check`).

A manifest may hold two digests of one file while it is being replaced (:meth:`Written.expect`
before the write, :meth:`Written.record` after): a run killed between the manifest and the file
leaves either content recognised as afford's.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

from afford.errors import InputError

__all__ = ["Written", "digest", "digest_bytes"]


def digest_bytes(data: bytes) -> str:
    """The SHA-256 of ``data``, in hex."""
    return hashlib.sha256(data).hexdigest()


def digest(path: str | os.PathLike) -> str:
    """The SHA-256 of the file at ``path``, in hex (read in blocks: a report's figures can be
    megabytes)."""
    sha = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()


class Written:
    """The files afford wrote under ``root`` (paths relative to it) and their digests.

    Parameters
    ----------
    root : path
        The folder the paths are relative to.
    files : mapping of str to list of str, optional
        A manifest as stored (:meth:`as_json`); a value may be one digest or a list of them.
    """

    def __init__(self, root: str | os.PathLike, files: object = None) -> None:
        self.root = Path(root)
        self.files: dict[str, list[str]] = {}
        if isinstance(files, dict):
            for name, value in files.items():
                values = [value] if isinstance(value, str) else value
                if isinstance(name, str) and isinstance(values, list):
                    self.files[name] = [v for v in values if isinstance(v, str)]

    def as_json(self) -> dict[str, list[str]]:
        """The manifest to store, sorted."""
        return {name: sorted(set(self.files[name])) for name in sorted(self.files)}

    def owns(self, name: str) -> bool:
        """Whether the file ``name`` is absent, or holds what afford last wrote there."""
        path = self.root / name
        if not path.is_file() and not path.is_symlink():
            return not path.exists()
        return not path.is_symlink() and digest(path) in self.files.get(name, ())

    def expect(self, name: str, data: bytes) -> None:
        """Accept ``data`` for ``name`` beside what is there now (before writing it)."""
        self.files.setdefault(name, []).append(digest_bytes(data))

    def record(self, name: str) -> None:
        """Take the file ``name`` as afford wrote it now (after writing it)."""
        self.files[name] = [digest(self.root / name)]

    def record_folder(self, folder: str) -> None:
        """Take every file under the subfolder ``folder`` as afford's (a report it just wrote),
        forgetting what was recorded there before."""
        prefix = folder.rstrip("/") + "/"
        self.files = {k: v for k, v in self.files.items() if not k.startswith(prefix)}
        for path in sorted((self.root / folder).rglob("*")):
            if path.is_file() and not path.is_symlink():
                self.record(path.relative_to(self.root).as_posix())

    def check(
        self,
        names: Iterable[str],
        *,
        overwrite: bool,
        field: str = "--out",
        writer: str = "afford reproduce",
    ) -> None:
        """Refuse, without ``overwrite``, to replace a file of ``names`` that is the user's.

        Raises
        ------
        InputError
            Naming ``field``, the folder and the first such file: one ``writer`` did not
            write, or one changed since.
        """
        if overwrite:
            return
        for name in names:
            if not self.owns(name):
                raise InputError(
                    field,
                    str(self.root),
                    f"{name}: changed since {writer} wrote it, or not written by it; it is "
                    "yours: pass --overwrite to replace it (or move it away)",
                )
