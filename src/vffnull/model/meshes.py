"""Collision meshes that coal can measure, and the links that have none.

coal's distance from a sphere to a triangle projects the sphere's centre on the triangle's
plane: a zero-area triangle has no normal (coal leaves it at zero), every point then projects
"inside" it, and the distance comes out as exactly -radius, a contact however far the sphere
is. Meshes with such triangles (repeated or collinear vertices) are cleaned when a robot is
loaded (:func:`prepare_collision_geometry`): their duplicate vertices are merged, the
zero-area triangles dropped, and the mesh is rebuilt as a new coal BVH. A triangle is
degenerate when twice its area is at most :data:`DEGENERATE_RATIO` times its longest edge
squared (its height at most 1e-12 of its length). Every vertex is kept, so the mesh's convex
hull is unchanged.

Links that are drawn (visual geometry) but have no collision geometry are invisible to the
field; they are reported by a warning at load and in the run's summary
(:func:`links_without_collision`). :func:`visual_collision_model` gives the visual meshes,
cleaned the same way, to use as collision geometry (``field.geometry = "visual"``).
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from vffnull.errors import ModelError

__all__ = [
    "DEGENERATE_RATIO",
    "GEOMETRY_SOURCES",
    "CleanMesh",
    "CleanedMesh",
    "GeometryReport",
    "clean_geometry_model",
    "compute_clean_mesh",
    "links_without_collision",
    "mesh_arrays",
    "mesh_from_arrays",
    "prepare_collision_geometry",
    "visual_collision_model",
]

_LOG = logging.getLogger("vffnull.model")

DEGENERATE_RATIO = 1e-12
"""A triangle is degenerate when 2 area <= this x (longest edge)^2."""

GEOMETRY_SOURCES = ("collision", "visual")
"""What the field measures: the URDF's collision geometry, or its visual meshes."""


class CleanMesh(NamedTuple):
    """A mesh after cleaning.

    Attributes:
        vertices: Its vertices [m], (N, 3), each position once.
        triangles: Its triangles, indices into ``vertices``, (T, 3) int64, none degenerate.
        merged: How many vertices were duplicates of another (merged into it).
        dropped: How many triangles were degenerate (dropped).
    """

    vertices: np.ndarray
    triangles: np.ndarray
    merged: int
    dropped: int


class CleanedMesh(NamedTuple):
    """A geometry object whose mesh was cleaned.

    Attributes:
        link: The link (frame) it belongs to.
        name: The geometry object's name.
        path: Its mesh file.
        merged: Duplicate vertices merged.
        dropped: Degenerate triangles dropped.
        triangles: Triangles left.
    """

    link: str
    name: str
    path: str
    merged: int
    dropped: int
    triangles: int


class GeometryReport(NamedTuple):
    """What :func:`prepare_collision_geometry` did and found.

    Attributes:
        cleaned: The collision meshes cleaned.
        links_without_collision: Moving links with visual but no collision geometry.
    """

    cleaned: tuple[CleanedMesh, ...]
    links_without_collision: tuple[str, ...]


def mesh_arrays(mesh: coal.BVHModelBase) -> tuple[np.ndarray, np.ndarray]:
    """A coal mesh's vertices [m], (N, 3), and triangles, (T, 3) int64 (new arrays)."""
    vertices = np.array(mesh.vertices(), dtype=float).reshape(-1, 3)
    triangles = np.array(
        [(t[0], t[1], t[2]) for t in map(mesh.tri_indices, range(mesh.num_tris))],
        dtype=np.int64,
    ).reshape(-1, 3)
    return vertices, triangles


def mesh_from_arrays(vertices: np.ndarray, triangles: np.ndarray) -> coal.BVHModelOBBRSS:
    """A coal mesh (OBBRSS bounding volumes, as Pinocchio loads meshes) of these arrays."""
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(triangles), len(vertices))
    mesh.addVertices(np.ascontiguousarray(vertices, dtype=float))
    mesh.addTriangles(np.ascontiguousarray(triangles, dtype=np.int64))
    mesh.endModel()
    return mesh


def compute_clean_mesh(vertices: np.ndarray, triangles: np.ndarray) -> CleanMesh:
    """Merge duplicate vertices and drop degenerate triangles.

    Args:
        vertices: Vertices [m], (N, 3).
        triangles: Triangles, indices into ``vertices``, (T, 3).

    Returns:
        The cleaned mesh: every distinct position once (in sorted order; the vertices that no
        triangle uses are kept), the triangles of nonzero area (see :data:`DEGENERATE_RATIO`).
    """
    V = np.asarray(vertices, dtype=float).reshape(-1, 3)
    T = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    unique, inverse = np.unique(V, axis=0, return_inverse=True)
    T = inverse.reshape(-1)[T]
    a, b, c = unique[T[:, 0]], unique[T[:, 1]], unique[T[:, 2]]
    twice_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    longest = np.max(
        [np.sum((b - a) ** 2, 1), np.sum((c - b) ** 2, 1), np.sum((a - c) ** 2, 1)], axis=0
    )
    good = twice_area > DEGENERATE_RATIO * longest
    return CleanMesh(unique, T[good], len(V) - len(unique), int(np.count_nonzero(~good)))


def clean_geometry_model(
    model: pin.Model, geometry_model: pin.GeometryModel, what: str = "collision"
) -> tuple[CleanedMesh, ...]:
    """Clean every mesh of a geometry model that needs it, in place.

    A mesh with degenerate triangles gets a new coal mesh, its duplicate vertices merged
    and those triangles dropped (:func:`compute_clean_mesh`); the others are left as they are
    (duplicate vertices alone do not change a distance).

    Args:
        model: The Pinocchio model the geometry belongs to (for the links' names).
        geometry_model: Its geometry; meshes are replaced in it.
        what: ``"collision"`` or ``"visual"``, for messages.

    Returns:
        The meshes cleaned.

    Raises:
        ModelError: A mesh has no triangle of nonzero area (the message names the link, the
            object and the file).
    """
    cleaned = []
    for obj in geometry_model.geometryObjects:
        mesh = obj.geometry
        if not isinstance(mesh, coal.BVHModelBase) or mesh.num_tris == 0:
            continue
        clean = compute_clean_mesh(*mesh_arrays(mesh))
        if not clean.dropped:
            continue
        link = model.frames[obj.parentFrame].name
        if not len(clean.triangles):
            raise ModelError(
                f"link {link!r}: {what} mesh {obj.name!r} ({obj.meshPath}) has no triangle of "
                f"nonzero area ({mesh.num_tris} degenerate triangles): coal cannot measure "
                "distances to it; fix the mesh or remove it from the URDF"
            )
        obj.geometry = mesh_from_arrays(clean.vertices, clean.triangles)
        cleaned.append(
            CleanedMesh(
                link, obj.name, obj.meshPath, clean.merged, clean.dropped, len(clean.triangles)
            )
        )
    return tuple(cleaned)


def _moving_links(model: pin.Model, geometry_model: pin.GeometryModel) -> list[str]:
    """The links (frames) of the objects that move (parent joint > 0), each once, in order."""
    links: dict[str, None] = {}
    for obj in geometry_model.geometryObjects:
        if obj.parentJoint > 0:
            links.setdefault(model.frames[obj.parentFrame].name)
    return list(links)


def links_without_collision(
    model: pin.Model, collision_model: pin.GeometryModel, visual_model: pin.GeometryModel
) -> tuple[str, ...]:
    """The moving links that have visual geometry but no collision geometry.

    The field measures only collision geometry: an obstacle can go through these links
    unseen. Links that have neither (frames such as a tool point) are not listed.
    """
    with_collision = set(_moving_links(model, collision_model))
    return tuple(name for name in _moving_links(model, visual_model) if name not in with_collision)


def prepare_collision_geometry(
    model: pin.Model,
    collision_model: pin.GeometryModel,
    visual_model: pin.GeometryModel,
    source: object = "",
    *,
    warn: bool = True,
) -> GeometryReport:
    """Clean a robot's collision meshes (in place) and warn of links without collision geometry.

    Args:
        model: The robot's Pinocchio model.
        collision_model: Its collision geometry (meshes replaced in it when cleaned).
        visual_model: Its visual geometry (read only).
        source: The URDF, for messages.
        warn: Log the links without collision geometry (a warning).

    Returns:
        The meshes cleaned and the links without collision geometry (logged: the cleaning at
        info level, the links as a warning of the ``vffnull.model`` logger if ``warn``).

    Raises:
        ModelError: A collision mesh has no triangle of nonzero area.
    """
    where = f"{source}: " if str(source) else ""
    try:
        cleaned = clean_geometry_model(model, collision_model, "collision")
    except ModelError as exc:
        raise ModelError(f"{where}{exc}") from exc
    for c in cleaned:
        _LOG.info(
            "%slink %s: collision mesh %s (%s): %d duplicate vertices merged, %d zero-area "
            "triangles dropped (%d left)",
            where, c.link, c.name, c.path, c.merged, c.dropped, c.triangles,
        )  # fmt: skip
    missing = links_without_collision(model, collision_model, visual_model)
    if missing and warn:
        _LOG.warning(
            "%s%d moving link(s) have visual but no collision geometry, which the force field "
            'ignores: %s; set field.geometry = "visual" to measure their visual meshes',
            where,
            len(missing),
            ", ".join(missing),
        )
    return GeometryReport(cleaned, missing)


def visual_collision_model(model: pin.Model, visual_model: pin.GeometryModel) -> pin.GeometryModel:
    """The visual geometry as a new collision model, its meshes cleaned.

    Args:
        model: The robot's Pinocchio model.
        visual_model: Its visual geometry (left unchanged: the objects are copies).

    Raises:
        ModelError: A visual mesh has no triangle of nonzero area.
    """
    out = pin.GeometryModel()
    for obj in visual_model.geometryObjects:
        out.addGeometryObject(obj.copy())
    clean_geometry_model(model, out, "visual")
    return out
