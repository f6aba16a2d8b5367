"""The exception tree of bmmplan: every error the library raises is a ``BmmplanError``."""

from __future__ import annotations

from typing import Any


class BmmplanError(Exception):
    """Root of every error raised by bmmplan."""


class RobotError(BmmplanError):
    """A robot description (URDF or agents YAML) is unusable.

    Attributes:
        source: the file the problem was found in.
        field: dotted path of the offending field inside that file ("" when
            the file as a whole is at fault).
    """

    def __init__(self, message: str, *, source: str = "", field: str = "") -> None:
        self.source = source
        self.field = field
        where = ": ".join(p for p in (source, field) if p)
        super().__init__(f"{where}: {message}" if where else message)


class ProblemError(BmmplanError):
    """A problem file is invalid.

    Attributes:
        source: the file the problem was found in.
        field: dotted path of the offending field, e.g. ``tasks[2].post``.
        expected: what the field should have held.
    """

    def __init__(self, message: str, *, source: str = "", field: str = "", expected: str = "") -> None:
        self.source = source
        self.field = field
        self.expected = expected
        where = ": ".join(p for p in (source, field) if p)
        super().__init__(f"{where}: {message}" if where else message)


class InfeasibleError(BmmplanError):
    """No plan was found; ``report`` says which tasks and agent sets failed and why."""

    def __init__(self, message: str, report: Any = None) -> None:
        self.report = report
        super().__init__(message)
