"""Print, for each example-robot-data robot, how far its meshes' convex hulls are from bounds.

For every URDF of example-robot-data that vffnull loads, every collision mesh is placed at
random poses with spheres around it (``tests/robot_meshes.py``, the measurements of
``tests/test_meshes.py``), and the table gives, over the robot's meshes:

- ``before``: the largest (hull distance - distance to the mesh's nearest vertex) [mm] with the
  "hull" vffnull built before (coal's ``buildConvexRepresentation`` of the mesh as loaded),
  and the mesh where it happened; a positive figure is a "lower bound" above an upper bound;
- ``after``: the same with :func:`vffnull.field.geometry.hull_object` of the mesh vffnull uses
  (cleaned); at most 0 up to rounding;
- ``hull-mesh``: the largest (hull distance - exact mesh distance) [mm] after (<= 1e-6 mm);
- ``false contacts``: samples whose exact mesh distance is -radius (a contact) although the
  nearest vertex is more than 5 cm away, on the mesh as loaded and on the cleaned mesh.

Usage::

    .venv/bin/python scripts/hull_bounds.py [--samples N] [--robots NAME ...]

Exits with status 1 if a hull distance exceeds a bound by more than 1e-9 m or a false contact
is left after cleaning.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from vffnull.field.geometry import hull_object

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"
_CONTACT_GAP = 0.05


def load(name: str, path: Path) -> ModuleType:
    """Import a file as a module (the tests folder is not a package)."""
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@dataclass
class Row:
    """One robot's figures [m] (the worst over its meshes) and counts."""

    meshes: int = 0
    before: float = -math.inf
    before_link: str = ""
    after: float = -math.inf
    gap: float = -math.inf
    contacts_before: int = 0
    contacts_after: int = 0
    no_hull: list[str] = field(default_factory=list)


def false_contacts(d: Any) -> int:
    """Samples whose mesh distance is -radius with the nearest vertex beyond 5 cm."""
    return int(np.count_nonzero((d.mesh <= -d.radius + 1e-12) & (d.vertex > _CONTACT_GAP)))


def main(argv: list[str] | None = None) -> int:
    """Compute and print the table; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=16, help="poses and spheres per mesh")
    parser.add_argument("--robots", nargs="*", help="only these robots")
    args = parser.parse_args(argv)
    meshes = load("vffnull_robot_meshes", TESTS / "robot_meshes.py")
    rows: dict[str, Row] = {}
    failed = False
    t0 = time.perf_counter()
    for m in meshes.example_meshes(per_robot=True):
        if args.robots and m.robot not in args.robots:
            continue
        row = rows.setdefault(m.robot, Row())
        row.meshes += 1
        seed = zlib.crc32(m.raw.meshPath.encode())
        old = meshes.sample_distances(
            m.raw, meshes.legacy_hull(m.raw), np.random.default_rng(seed), args.samples
        )
        worst = float(np.max(old.shape - old.vertex))
        if worst > row.before:
            row.before, row.before_link = worst, m.link
        row.contacts_before += false_contacts(old)
        hull = hull_object(m.clean)
        if hull is None:
            row.no_hull.append(m.link)
            continue
        new = meshes.sample_distances(
            m.clean, hull.geometry, np.random.default_rng(seed), args.samples
        )
        worst = float(np.max(new.shape - new.vertex))
        gap = float(np.max(new.shape - new.mesh))
        contacts = false_contacts(new)
        row.after, row.gap = max(row.after, worst), max(row.gap, gap)
        row.contacts_after += contacts
        failed |= worst > 1e-9 or gap > 1e-9 or contacts > 0
    header = (
        f"{'robot':<28} {'meshes':>6}  {'before [mm]':>11}  {'at link':<28} {'after [mm]':>10}  "
        f"{'hull-mesh [mm]':>14}  {'false contacts':>14}  no hull"
    )
    print(header)
    print("-" * len(header))
    for name, r in rows.items():
        contacts = f"{r.contacts_before} -> {r.contacts_after}"
        print(
            f"{name:<28} {r.meshes:>6}  {r.before * 1e3:>11.1f}  {r.before_link:<28} "
            f"{r.after * 1e3:>10.2g}  {r.gap * 1e3:>14.2g}  {contacts:>14}  "
            f"{', '.join(r.no_hull) or '-'}"
        )
    print(f"\n{args.samples} samples per mesh, {time.perf_counter() - t0:.0f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
