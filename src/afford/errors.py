"""The one error type for bad input: it names the field and the value."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input from a user: a file, a parameter, an array.

    The message is one line naming the field and the offending value; the CLI prints it
    and exits with status 2.

    Parameters
    ----------
    field : str
        Where the bad value sits, e.g. ``"objects[2].size"`` or ``"--episodes"``.
    value : object
        The offending value (shown with ``repr``, shortened).
    reason : str
        What is wrong with it, e.g. ``"must be positive"``.
    """

    def __init__(self, field: str, value: object, reason: str) -> None:
        self.field = field
        self.value = value
        self.reason = reason
        shown = repr(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        super().__init__(f"{field}: {reason} (got {shown})")
