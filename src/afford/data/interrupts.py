"""Ctrl-C during an exploration: always stop, and say where the finished work is.

A Ctrl-C must stop a run even when the ``KeyboardInterrupt`` it raises is lost on the way
(:func:`stops_on_every_ctrl_c`), and the caller must learn that the finished blocks are saved
(:class:`ExplorationInterrupted`, which the command line prints).
"""

from __future__ import annotations

import functools
import signal
import threading
from collections.abc import Callable
from typing import Any

__all__ = ["ExplorationInterrupted", "check_ctrl_c", "stops_on_every_ctrl_c"]


class ExplorationInterrupted(KeyboardInterrupt):
    """A Ctrl-C stopped an exploration; its finished blocks are saved at :attr:`path`.

    A ``KeyboardInterrupt``, so that it stops whatever called the exploration. Its message says
    how to continue.
    """

    def __init__(self, path: str) -> None:
        super().__init__(
            f"interrupted: finished blocks are saved in {path}; continue with --resume"
        )
        self.path = path


#: Ctrl-Cs seen by :func:`_note_ctrl_c` during the current exploration.
_CTRL_C: list[int] = []


def _note_ctrl_c(signum: int, frame: Any) -> None:
    _CTRL_C.append(signum)
    raise KeyboardInterrupt


def check_ctrl_c() -> None:
    """Raise KeyboardInterrupt again if a Ctrl-C came and its exception got lost."""
    if _CTRL_C:
        raise KeyboardInterrupt


def stops_on_every_ctrl_c(function: Callable[..., Any]) -> Callable[..., Any]:
    """Run ``function`` with a SIGINT handler that raises as Python's does and remembers.

    Some code drops a KeyboardInterrupt silently when the signal lands in it: Cython's module
    initialisation (numcodecs, imported on zarr's first use inside an exploration) clears the
    error of its ``collections.abc`` registrations, and weakref callbacks (importlib's module
    locks) only print it. The exploration then looks again (:func:`check_ctrl_c`) at each
    episode and block, so a Ctrl-C always stops the run. Only Python's default handler is
    replaced: SIGINT ignored (a background job of a non-interactive shell) or an application's
    own handler are left as they are.
    """

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if (
            threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
        ):
            return function(*args, **kwargs)
        _CTRL_C.clear()
        signal.signal(signal.SIGINT, _note_ctrl_c)
        try:
            return function(*args, **kwargs)
        finally:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            _CTRL_C.clear()

    return wrapper
