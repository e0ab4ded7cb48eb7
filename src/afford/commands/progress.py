"""The command line's progress bar: rich, on stderr, off where stderr is not a terminal."""

from __future__ import annotations

from typing import Any

__all__ = ["progress_bar"]


def progress_bar(console: Any, total_label: str = "working") -> tuple[Any, Any]:
    """A rich progress bar on ``console`` and the ``progress(done, total, message)`` callback."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    bar = Progress(
        TextColumn("{task.description}", markup=False),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console,
        transient=True,
        # Off where stderr is not a terminal: it would only add an empty line before a message.
        disable=not console.is_terminal,
    )
    task = bar.add_task(total_label, total=None)

    def update(done: int, total: int, message: str = "") -> None:
        bar.update(task, completed=done, total=total, description=message or total_label)

    return bar, update
