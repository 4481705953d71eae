"""What the readers of every format raise for a record they read but do not build."""
from __future__ import annotations

from ..params import ParameterError


class NotModelled(ParameterError):
    """A well-formed record (or CGMES governor) of a covered model that uses what hydrofmu does
    not model: its parameter ``name`` says what. Readers list it, not built, and go on."""

    def __init__(self, name: str, message: str):
        super().__init__(message)
        self.name = name
