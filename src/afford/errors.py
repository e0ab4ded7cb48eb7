"""The one error type for bad input: it names the field and the value."""

from __future__ import annotations

__all__ = ["InputError", "MAX_SHOWN", "shorten"]


#: The most characters of a value an error message shows.
MAX_SHOWN = 160


def shorten(shown: str, limit: int = MAX_SHOWN) -> str:
    """``shown`` cut in the middle to ``limit`` characters (``...`` marks the cut)."""
    if len(shown) <= limit:
        return shown
    head = (limit - 3) // 3
    return shown[:head] + "..." + shown[len(shown) - (limit - 3 - head) :]


class InputError(ValueError):
    """Bad input from a user: a file, a parameter, an array.

    The message is one line naming the field and the offending value; the CLI prints it
    and exits with status 2.

    Parameters
    ----------
    field : str
        Where the bad value sits, e.g. ``"objects[2].size"`` or ``"--episodes"``.
    value : object
        The offending value (shown with ``repr``; one longer than :data:`MAX_SHOWN` characters
        is shortened in its middle, so that both ends of a long path, the file's name among
        them, stay in the message).
    reason : str
        What is wrong with it, e.g. ``"must be positive"``.
    """

    def __init__(self, field: str, value: object, reason: str) -> None:
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{field}: {reason} (got {shorten(repr(value))})")
