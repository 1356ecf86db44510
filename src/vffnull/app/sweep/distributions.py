"""The distributions of a sweep's ``[random]`` table: uniform and normal, scalar or per entry.

A value is a number or an array of numbers (``robot.q0``): ``uniform = [low, high]`` takes two
numbers or two arrays of one length; ``normal = [mean, std]`` a number or an array for the mean
and a number (every entry) or an array of the mean's length for the standard deviation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Distribution", "Normal", "Uniform"]


def _numbers(value: Any, what: str) -> tuple[float, ...] | float:
    """A finite number, or a non-empty array of finite numbers, as float(s)."""

    def number(x: Any) -> float:
        if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
            raise ValueError(f"{what}: expected a finite number, found {x!r}")
        return float(x)

    if isinstance(value, list | tuple):
        if not value:
            raise ValueError(f"{what}: expected a number or a non-empty array, found []")
        return tuple(number(x) for x in value)
    return number(value)


def _pair(args: Any, names: str) -> tuple[Any, Any]:
    if not isinstance(args, list | tuple) or len(args) != 2:
        raise ValueError(f"expected [{names}], found {args!r}")
    return args[0], args[1]


def _value(row: np.ndarray, scalar: bool) -> float | tuple[float, ...]:
    return float(row) if scalar else tuple(float(x) for x in row)


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high), per entry for arrays.

    Attributes:
        low: Lower bound, a number or a tuple.
        high: Upper bound, of the same shape, >= low and not equal to it everywhere.
    """

    low: float | tuple[float, ...]
    high: float | tuple[float, ...]

    @classmethod
    def parse(cls, args: Any) -> Uniform:
        """From the TOML ``[low, high]``.

        Raises:
            ValueError: Not two numbers or two arrays of one length, or low > high, or
                low == high everywhere.
        """
        lo, hi = _pair(args, "low, high")
        low, high = _numbers(lo, "low"), _numbers(hi, "high")
        if isinstance(low, tuple) != isinstance(high, tuple) or np.shape(low) != np.shape(high):
            raise ValueError(f"low and high must have one shape, found {lo!r} and {hi!r}")
        if np.any(np.asarray(low) > np.asarray(high)) or np.array_equal(low, high):
            raise ValueError(f"expected low <= high (and not all equal), found {lo!r}, {hi!r}")
        with np.errstate(over="ignore"):
            width = np.asarray(high, dtype=float) - np.asarray(low, dtype=float)
        if not np.all(np.isfinite(width)):
            raise ValueError(
                f"high - low must be a finite number (at most about 1.8e308), found {lo!r}, {hi!r}"
            )
        return cls(low, high)

    def draw(self, rng: np.random.Generator, samples: int) -> tuple[Any, ...]:
        """``samples`` values (floats, or tuples of floats)."""
        shape = (samples, *np.shape(self.low))
        rows = rng.uniform(np.asarray(self.low), np.asarray(self.high), size=shape)
        return tuple(_value(r, not isinstance(self.low, tuple)) for r in rows)

    @property
    def centre(self) -> float | tuple[float, ...]:
        """The middle of the range (the reference of an array value in the sweep's figure)."""
        mid = (np.asarray(self.low) + np.asarray(self.high)) / 2
        return _value(mid, not isinstance(self.low, tuple))

    def as_dict(self) -> dict[str, Any]:
        """``{"uniform": [low, high]}``, as in the file."""
        return {"uniform": [_plain(self.low), _plain(self.high)]}


@dataclass(frozen=True)
class Normal:
    """Normal with a mean and a standard deviation, per entry for arrays.

    Attributes:
        mean: A number or a tuple.
        std: A number >= 0 (every entry), or a tuple of the mean's length.
    """

    mean: float | tuple[float, ...]
    std: float | tuple[float, ...]

    @classmethod
    def parse(cls, args: Any) -> Normal:
        """From the TOML ``[mean, std]``.

        Raises:
            ValueError: A mean that is not a number or an array of numbers, a negative
                standard deviation, or an array of standard deviations that does not match
                the mean.
        """
        m, s = _pair(args, "mean, std")
        mean, std = _numbers(m, "mean"), _numbers(s, "std")
        if isinstance(std, tuple) and np.shape(std) != np.shape(mean):
            raise ValueError(f"std must be a number or have the mean's length, found {s!r}")
        if np.any(np.asarray(std) < 0):
            raise ValueError(f"std must be >= 0, found {s!r}")
        return cls(mean, std)

    def draw(self, rng: np.random.Generator, samples: int) -> tuple[Any, ...]:
        """``samples`` values (floats, or tuples of floats)."""
        shape = (samples, *np.shape(self.mean))
        rows = rng.normal(np.asarray(self.mean), np.asarray(self.std), size=shape)
        return tuple(_value(r, not isinstance(self.mean, tuple)) for r in rows)

    @property
    def centre(self) -> float | tuple[float, ...]:
        """The mean."""
        return self.mean

    def as_dict(self) -> dict[str, Any]:
        """``{"normal": [mean, std]}``, as in the file."""
        return {"normal": [_plain(self.mean), _plain(self.std)]}


def _plain(value: float | tuple[float, ...]) -> float | list[float]:
    return list(value) if isinstance(value, tuple) else value


#: a distribution of ``[random]``
Distribution = Uniform | Normal
