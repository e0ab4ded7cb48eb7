"""Configs to and from plain JSON dicts: the names every output's saved config is read with.

The checks themselves are :mod:`afford.validation`'s (pydantic): this module only names the two
conversions that the dataset, the model file and the commands use.
"""

from __future__ import annotations

from afford.validation import from_dict, to_dict

__all__ = ["from_dict", "to_dict"]
