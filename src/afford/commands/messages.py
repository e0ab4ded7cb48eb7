"""The command line's messages: values printed literally, usage errors with their value."""

from __future__ import annotations

from afford.errors import shorten

__all__ = ["is_click", "literal", "usage_message"]


def is_click(error: BaseException, name: str) -> bool:
    """Whether ``error`` is click's ``name`` exception (typer may vendor its own click)."""
    return any(cls.__name__ == name for cls in type(error).__mro__)


def literal(text: str) -> str:
    """``text`` on one line with its control characters shown as escapes (``\\n``, ``\\x1b``).

    A path or value in a message then cannot break the line or send the terminal an escape
    sequence (a hyperlink, a colour, a title).
    """
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in str(text))


def usage_message(error: Exception) -> str:
    """A usage error's message, with the value typer could not convert (its text omits it)."""
    message = error.format_message()  # type: ignore[attr-defined]
    # typer converts values with pydantic and drops the ValidationError's input from its text.
    problems = getattr(error.__cause__, "errors", None)
    if callable(problems):
        found = [p["input"] for p in problems() if isinstance(p, dict) and "input" in p]
        if found:
            message += f" (got {shorten(repr(found[0]))})"
    return message
