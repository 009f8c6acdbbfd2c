"""The one shape of the package's input errors, and the checks every module shares.

Paper: none (input checks).
Guide: docs/development.md.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any, TypeVar

__all__ = ["check_choice", "check_int", "check_number", "check_probability", "fail"]

T = TypeVar("T")


def fail(name: str, value: Any, expected: str) -> ValueError:
    """A ``ValueError`` reading ``"<name>: got <value>; expected <expected>"``.

    Examples
    --------
    >>> str(fail("k", 0, "an integer >= 2"))
    'k: got 0; expected an integer >= 2'
    """
    return ValueError(f"{name}: got {value}; expected {expected}")


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_int(
    name: str, value: Any, low: int | None = None, high: int | None = None, what: str = "an integer"
) -> int:
    """``value`` as an ``int`` in ``[low, high]`` (either bound optional), or a clear error.

    Booleans and floats are refused, also a float with an integral value: a parameter that counts
    something takes a count.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : Any
    low, high : int, optional
        Inclusive bounds.
    what : str
        What the integer is, for the message (``"an integer number of games"``).

    Examples
    --------
    >>> check_int("n", 3, low=1)
    3
    >>> check_int("n", 0, low=1)
    Traceback (most recent call last):
    ...
    ValueError: n: got 0; expected an integer >= 1
    >>> check_int("k", 2.0, low=2, high=8)
    Traceback (most recent call last):
    ...
    ValueError: k: got 2.0; expected an integer in [2, 8]
    """
    if low is not None and high is not None:
        expected = f"{what} in [{low}, {high}]"
    elif low is not None:
        expected = f"{what} >= {low}"
    elif high is not None:
        expected = f"{what} <= {high}"
    else:
        expected = what
    if not _is_int(value):
        raise fail(name, repr(value), expected)
    if (low is not None and value < low) or (high is not None and value > high):
        raise fail(name, repr(value), expected)
    return int(value)


def check_number(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite ``float`` within the bounds, or a clear error.

    Examples
    --------
    >>> check_number("beta", 2, low=0, low_open=True)
    2.0
    >>> check_number("beta", float("nan"), low=0)
    Traceback (most recent call last):
    ...
    ValueError: beta: got nan; expected a finite number >= 0
    """
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    expected = "a finite number" + (" " + " and ".join(parts) if parts else "")
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        raise fail(name, repr(value), expected)
    x = float(value)
    if x != x or x in (float("inf"), float("-inf")):
        raise fail(name, repr(value), expected)
    if low is not None and (x < low or (low_open and x == low)):
        raise fail(name, repr(value), expected)
    if high is not None and (x > high or (high_open and x == high)):
        raise fail(name, repr(value), expected)
    return x


def check_probability(
    name: str, value: Any, open_low: bool = False, open_high: bool = False
) -> float:
    """``value`` as a probability in ``[0, 1]`` (ends optionally open), or a clear error.

    Examples
    --------
    >>> check_probability("pause_prob", 0.04)
    0.04
    >>> check_probability("min_coverage", 0.0, open_low=True)
    Traceback (most recent call last):
    ...
    ValueError: min_coverage: got 0.0; expected a finite number > 0 and <= 1
    """
    return check_number(name, value, low=0.0, high=1.0, low_open=open_low, high_open=open_high)


def check_choice(name: str, value: T, choices: Iterable[T]) -> T:
    """``value`` if it is one of ``choices``, or an error listing them.

    Examples
    --------
    >>> check_choice("latent", "policy", ("positions", "policy"))
    'policy'
    >>> check_choice("latent", "pos", ("positions", "policy"))
    Traceback (most recent call last):
    ...
    ValueError: latent: got 'pos'; expected one of ['positions', 'policy']
    """
    options = list(choices)
    try:
        ok = value in options
    except TypeError:
        ok = False
    if not ok:
        raise fail(name, repr(value), f"one of {options}")
    return value
