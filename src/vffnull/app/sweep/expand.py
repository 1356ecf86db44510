"""A sweep's runs: the cartesian product of ``[grid]``, times the samples of ``[random]``.

Runs are numbered grid point by grid point (the last grid key changing fastest), and within a
grid point sample by sample. The samples are drawn once and the same draws are used at every
grid point (common random numbers: a grid key's effect is seen on the same draws). Each random
key has its own generator, ``numpy.random.default_rng([seed, crc32(key)])``, so a key's draws
depend only on the seed, the key, its distribution and the sample count, not on the other keys.
"""

from __future__ import annotations

import itertools
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from vffnull.app.sweep.spec import SweepSpec
from vffnull.app.sweep.values import toml_value

__all__ = ["SweepPoint", "draw_samples", "expand", "run_id"]


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep.

    Attributes:
        run_id: Its folder name under ``runs/`` (zero-padded index, ``0000``...).
        index: Its index, from 0.
        values: ``(key, value)`` of every swept key, in the spec's key order (frozen values).
    """

    run_id: str
    index: int
    values: tuple[tuple[str, Any], ...]

    @property
    def overrides(self) -> tuple[str, ...]:
        """The ``KEY=VALUE`` overrides of this run, as ``vffnull run --set`` takes them."""
        return tuple(f"{key}={toml_value(value)}" for key, value in self.values)


def run_id(index: int, n_runs: int) -> str:
    """The folder name of run ``index`` of ``n_runs``: zero-padded to at least 4 digits."""
    return str(index).zfill(max(4, len(str(max(n_runs - 1, 0)))))


def draw_samples(spec: SweepSpec) -> tuple[tuple[tuple[str, Any], ...], ...]:
    """The random part of each sample: ``samples`` tuples of ``(key, value)``."""
    if not spec.random:
        return ((),)
    seed = spec.seed if spec.seed is not None else 0
    columns = [
        dist.draw(np.random.default_rng([seed, zlib.crc32(key.encode())]), spec.samples)
        for key, dist in spec.random
    ]
    keys = [key for key, _ in spec.random]
    return tuple(
        tuple(zip(keys, (col[s] for col in columns), strict=True)) for s in range(spec.samples)
    )


def expand(spec: SweepSpec) -> tuple[SweepPoint, ...]:
    """Every run of a sweep, in order (see the module docstring)."""
    grid_keys = [key for key, _ in spec.grid]
    samples = draw_samples(spec)
    n = spec.n_runs
    points: list[SweepPoint] = []
    for combo in itertools.product(*(values for _, values in spec.grid)):
        fixed = tuple(zip(grid_keys, combo, strict=True))
        for sample in samples:
            index = len(points)
            points.append(SweepPoint(run_id(index, n), index, fixed + sample))
    return tuple(points)
