"""`Word`: the base of i3sa's str-valued enums, which read, print and format as their stored string."""

from __future__ import annotations

from enum import Enum


class Word(str, Enum):
    """An enum member that is its stored string everywhere: in JSON, in the database, in f-strings."""

    def __str__(self) -> str:
        return str.__str__(self)

    def __format__(self, spec: str) -> str:
        return str.__format__(str.__str__(self), spec)
