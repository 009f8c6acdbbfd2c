"""The one shape of the package's input errors: the parameter, the value, what was expected."""

from __future__ import annotations

from typing import Any

__all__ = ["fail"]


def fail(name: str, value: Any, expected: str) -> ValueError:
    """A ``ValueError`` reading ``"<name>: got <value>; expected <expected>"``.

    Examples
    --------
    >>> str(fail("k", 0, "an integer >= 2"))
    'k: got 0; expected an integer >= 2'
    """
    return ValueError(f"{name}: got {value}; expected {expected}")
