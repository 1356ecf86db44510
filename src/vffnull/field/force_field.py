"""The force field (:class:`ForceField`): per-step distances, forces and the torque tau_e.

Mesh distances whose convex-hull lower bound is beyond eta0 are deferred: the
:class:`~vffnull.field.result.FieldResult` computes them when read, through the field's
:class:`~vffnull.field.deferred.DeferredQueries` (see :mod:`vffnull.field`).
"""

from __future__ import annotations

import logging
import math
import operator
from collections.abc import Sequence

import coal
import numpy as np
import pinocchio as pin

from vffnull.errors import ScenarioError, StateError
from vffnull.field.cores import MeshDistances, add_cores
from vffnull.field.deferred import DeferredQueries
from vffnull.field.geometry import geometry_data, hull_object
from vffnull.field.pairs import BOUND, EXACT
from vffnull.field.params import FieldParams
from vffnull.field.positions import POSITION_MAX, out_of_range, positions_error, real_positions
from vffnull.field.result import NO_PAIRS_READ, FieldResult, StepPairs
from vffnull.kernel import field_forces, select_pairs
from vffnull.model.robot import Robot
from vffnull.obstacles.obstacle import Obstacle

__all__ = ["ForceField"]

# the package's logger name (contact warnings are reported as "vffnull.field")
_LOG = logging.getLogger("vffnull.field")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_F64 = np.dtype(np.float64)
_MIN_DISTANCE = operator.attrgetter("min_distance")
# a hull distance above eta0 + this margin [m] proves the mesh distance is beyond eta0
_HULL_MARGIN = 1e-6
# mesh distances to spheres and capsules through their cores (False: through the obstacles
# themselves, the same numbers more slowly; for tests)
_USE_CORES = True


class ForceField:
    """Distances, forces and torques between the controlled links and the obstacles.

    Args:
        robot: The robot; the collision objects of its controlled links are used.
        obstacles: The obstacles.
        params: The field's parameters.
    """

    def __init__(self, robot: Robot, obstacles: Sequence[Obstacle], params: FieldParams) -> None:
        self.robot = robot
        self.model = robot.model
        self.params = params
        self.obstacles = tuple(obstacles)
        names = [getattr(o, "name", None) for o in self.obstacles]
        twice = sorted({n for n in names if names.count(n) > 1}, key=str)
        if twice:
            raise ScenarioError(
                f"ForceField: obstacle names must be unique (results and positions are keyed "
                f"by them), got {twice} more than once"
            )
        groups = robot.link_geometries()
        self.link_names: tuple[str, ...] = tuple(groups)
        gm = pin.GeometryModel()
        self._link_objects: list[list[int]] = []
        self._joint_of_link: list[int] = []
        hulls: dict[int, int] = {}
        objects = robot.collision_model.geometryObjects
        use_hulls = params.meshes == "convex_hull"
        for name, indices in groups.items():
            own = []
            for k in indices:
                obj = objects[k]
                hobj = hull_object(obj)
                if use_hulls and hobj is not None:
                    # the hull is the link's geometry: no mesh query at all
                    own.append(gm.addGeometryObject(hobj))
                    continue
                if use_hulls and isinstance(obj.geometry, coal.BVHModelBase):
                    _LOG.warning(
                        "link %s: the convex hull of mesh %s could not be built; its exact "
                        "mesh distance is used",
                        name,
                        obj.name,
                    )
                kl = gm.addGeometryObject(obj)
                own.append(kl)
                if hobj is not None:
                    hulls[kl] = gm.addGeometryObject(hobj)
            self._link_objects.append(own)
            self._joint_of_link.append(int(objects[indices[0]].parentJoint))
        self._obstacle_objects = []
        for obs in self.obstacles:
            obj = pin.GeometryObject(
                f"obstacle:{obs.name}", 0, 0, pin.SE3.Identity(), obs.geometry()
            )
            self._obstacle_objects.append(gm.addGeometryObject(obj))
        self._pairs: dict[tuple[int, int], int] = {}

        def pair(a: int, b: int) -> int:
            gm.addCollisionPair(pin.CollisionPair(a, b))
            self._pairs[(a, b)] = len(self._pairs)
            return self._pairs[(a, b)]

        # one group per (link i, obstacle o), g = i O + o: [(exact pair, hull pair or -1), ...]
        # over the link's objects; a group's pairs are consecutive (the core pairs come after
        # them all)
        self._plan: list[list[tuple[int, int]]] = []
        ptr = [0]
        for own in self._link_objects:
            for ko in self._obstacle_objects:
                self._plan.append(
                    [(pair(kl, ko), pair(hulls[kl], ko) if kl in hulls else -1) for kl in own]
                )
                ptr.append(len(self._pairs))
        # spheres and capsules: their hull-bounded meshes' exact pairs become their cores'
        placed, core_pairs = add_cores(gm, self._obstacle_objects, self._plan, _USE_CORES)
        self.geometry_model = gm
        self.geometry_data = geometry_data(gm)
        # the result of each pair, read in place after each query (the vector is not resized)
        self._results = [
            self.geometry_data.distanceResults[k] for k in range(len(gm.collisionPairs))
        ]
        # the placements set at each obstacle's position in geometry_data.oMg, (obstacle o,
        # placement): the obstacles' and their cores' (the vector is never resized)
        self._placements = [(o, self.geometry_data.oMg[k]) for o, k in placed]
        # one computeDistances call covers the cheap pairs: primitives and hulls; a mesh's own
        # pair is queried alone, when its hull does not prove it beyond eta0
        for plan in self._plan:
            for exact, hull in plan:
                if hull >= 0:
                    self.geometry_data.deactivateCollisionPair(exact)
        for core in core_pairs.values():  # (and the obstacles' own pairs of those meshes)
            self.geometry_data.deactivateCollisionPair(core.pair)
        self._meshes = MeshDistances(gm, self.geometry_data, core_pairs)
        self._core_pairs = frozenset(core_pairs)
        self._cheap_pairs = tuple(
            k for k in range(len(gm.collisionPairs)) if self.geometry_data.activeCollisionPairs[k]
        )
        # "simple" groups (no hull-bounded mesh): their minimum is one compiled call
        self._ptr = np.array(ptr, dtype=np.int64)
        self._simple = np.array([all(h < 0 for _, h in plan) for plan in self._plan])
        self._bounded = [(g, plan) for g, plan in enumerate(self._plan) if not self._simple[g]]
        self._link_of_group = np.repeat(np.arange(self.n_links), len(self._obstacle_objects))
        # support masks: joint velocity indices that move each link (world-frame Jacobian)
        n = self.model.nv
        self._support_t = np.zeros((max(self.n_links, 1), n))
        for i, joint in enumerate(self._joint_of_link):
            for j in self.model.supports[joint]:
                if j > 0:
                    jm = self.model.joints[j]
                    self._support_t[i, jm.idx_v : jm.idx_v + jm.nv] = 1.0
        G = self.n_links * len(self._obstacle_objects)
        # scratch: each group's nearest pair, the active groups
        self._scratch = (np.empty(G, dtype=np.int64), np.empty(G, dtype=np.int64))
        self._n_obstacles, self._n_links, self._n_groups = len(self.obstacles), self.n_links, G
        self._nv = self.model.nv
        self._n_pairs = len(gm.collisionPairs)
        # select_pairs' mode without and with deferral (q given): 0 reads every group, 1 the
        # groups with a force, 2 none (a disabled field)
        self._modes = (0, 2 if not params.enabled else 1)
        # the force law's constants as the compiled law takes them (a private writeable copy:
        # numba's dispatcher takes a slower path for read-only arguments)
        self._consts = np.array(params.constants)
        self._obstacle_names = tuple(obs.name for obs in self.obstacles)
        self._queries = DeferredQueries(
            self.model,
            gm,
            self._plan,
            placed,
            core_pairs,
            self.link_names,
            self._obstacle_names,
            params.eta0,
            params.enabled,
        )
        self._positions_shape = (len(self.obstacles), 3)
        self._warned: set[tuple[int, int]] = set()
        self._checked_data: pin.Data | None = None  # the last data found to fit the model
        self.last_pairs: tuple[int, ...] = ()
        """The coal pairs (indices in ``geometry_model.collisionPairs``) of the last compute."""

    @property
    def n_links(self) -> int:
        """L, the number of controlled links with collision geometry."""
        return len(self.link_names)

    def compute(
        self,
        data: pin.Data,
        obstacle_positions: np.ndarray,
        t: float = 0.0,
        q: np.ndarray | None = None,
    ) -> FieldResult:
        """Evaluate the field.

        The torque ``tau_e`` is summed over the pairs the step reads: with ``q``, those within
        eta0 by their exact distance. A mesh whose convex-hull distance proves it beyond eta0
        is deferred; if its exact distance, computed when the result is read, turns out to be
        within eta0 after all (a mesh not inside its hull), a warning says so and the
        result reports that distance, but this step's torque was computed without the pair.

        Args:
            data: Pinocchio data of ``robot.model`` with the joint placements (``oMi``) and
                joint Jacobians (``J``) of the current configuration already computed
                (e.g. by ``computeJointJacobians``).
            obstacle_positions: Obstacle centres [m], (O, 3), one row per obstacle in the
                order of ``obstacles``.
            t: Time [s], for warnings.
            q: The configuration of ``data``, (nq,). Given, the distances that the force does
                not need are deferred until read (see :mod:`vffnull.field`); None: every
                distance is computed now.

        Raises:
            StateError: ``obstacle_positions`` is not of shape (O, 3), not finite, or has a
                coordinate beyond ±:data:`~vffnull.field.positions.POSITION_MAX` (a
                :class:`~vffnull.field.positions.PositionsError`); ``data`` is not of this
                field's model.
        """
        if type(obstacle_positions) is np.ndarray and obstacle_positions.dtype is _F64:
            positions = obstacle_positions.copy()  # (the result's own copy)
        else:  # (a list, integers; booleans, strings, complex or masked arrays are refused)
            positions = real_positions(obstacle_positions, self._obstacle_names)
        if positions.shape != self._positions_shape:
            raise positions_error(obstacle_positions, self._obstacle_names)
        # (the norm of every coordinate together is within the bound only if each is finite
        # and within it, and as cheap as a sum; beyond it, the exact check decides)
        if not math.hypot(*positions.ravel().tolist()) <= POSITION_MAX and out_of_range(positions):
            raise positions_error(obstacle_positions, self._obstacle_names)
        if data is not self._checked_data:
            self._check_data(data)
        O, L, G = self._n_obstacles, self._n_links, self._n_groups
        tau_e = np.zeros(self._nv)
        if not O:
            self.last_pairs = ()
            tau_e.setflags(write=False)
            empty = StepPairs(L, 0, np.zeros(0), np.zeros(0, np.int8), NO_PAIRS_READ, None,
                              positions, t, None)  # fmt: skip
            return FieldResult(tau_e, empty)
        gm, gd = self.geometry_model, self.geometry_data
        pin.updateGeometryPlacements(self.model, data, gm, gd)
        # (by index: iterating an array ends on an IndexError, whose message costs ~1 us)
        for o, placement in self._placements:
            placement.translation = positions[o]  # rotation stays the identity
        pin.computeDistances(gm, gd)
        results = self._results
        ds = np.fromiter(map(_MIN_DISTANCE, results), float, self._n_pairs)
        # (best, state and the magnitudes [N] go to the result; the rest is scratch)
        best = np.empty(G)
        state = np.empty(G, dtype=np.int8)
        mags = np.empty(G)
        best_k, active = self._scratch
        defer = q is not None
        used = self._cheap_pairs
        if self._bounded:
            used = self._bounded_groups(ds, defer, best, best_k, state)
        self.last_pairs = used
        # the groups read now: those with a force (all of them without q)
        k = select_pairs(
            ds, self._ptr, self._simple, self._consts, self._modes[defer], best, best_k, state,
            active, mags,
        )  # fmt: skip
        read = NO_PAIRS_READ
        if k:
            # the pairs read: groups, magnitudes, and coal's witness points and normals copied
            # into arrays of the result's own (the normals negated in place by field_forces)
            groups: list[int] = active[:k].tolist()
            nearest = best_k.tolist()
            # coal's vectors gathered in lists and copied by one np.array call (a row
            # assignment each would cost about three times as much)
            links, obstacles, normals_read = [], [], []
            cores = self._core_pairs
            for g in groups:
                kg = nearest[g]
                if kg in cores:
                    p1, p2, nrm = self._meshes.witnesses(kg)
                else:
                    res = results[kg]
                    p1, p2, nrm = res.getNearestPoint1(), res.getNearestPoint2(), res.normal
                links.append(p1)
                obstacles.append(p2)
                normals_read.append(nrm)
            witnesses = np.array(links + obstacles + normals_read, dtype=float).reshape(3, k, 3)
            contacts = field_forces(
                data.J, self._support_t, O, k, active, best, witnesses, mags, tau_e
            )
            magnitudes = mags[:k]
            if contacts:
                self._warn_contacts(t, groups, best, magnitudes.tolist())
            read = (groups, magnitudes, witnesses)
        tau_e.setflags(write=False)
        qq = None if q is None else np.array(q, dtype=float)
        queries = self._queries if defer else None
        step = StepPairs(L, O, best, state, read, qq, positions, t, queries)
        return FieldResult(tau_e, step)

    def _check_data(self, data: object) -> None:
        """Refuse Pinocchio data of another model (its joint placements and Jacobians would be
        read out of range); remembers data that fits."""
        model = self.model
        ok = (
            isinstance(data, pin.Data)
            and len(data.oMi) == model.njoints
            and np.shape(data.J) == (6, model.nv)
        )
        if not ok:
            raise StateError(
                f"ForceField.compute: data is not Pinocchio data of this field's model "
                f"({model.njoints} joints, nv = {model.nv}); pass robot.model.createData() "
                "with the joint placements and Jacobians computed"
            )
        self._checked_data = data

    def _bounded_groups(
        self,
        ds: np.ndarray,
        defer: bool,
        best: np.ndarray,
        best_k: np.ndarray,
        state: np.ndarray,
    ) -> tuple[int, ...]:
        """Distances of the groups with hull-bounded meshes (``best``, ``best_k``, ``state``).

        A mesh whose hull distance ``ds[hull]`` exceeds eta0 (less the margin) keeps only
        that bound when ``defer``; otherwise its exact distance is queried. Returns the coal
        pairs queried in all (the cheap ones and these).
        """
        results, meshes = self._results, self._meshes
        eta0 = self.params.eta0
        queried = list(self._cheap_pairs)
        for g, plan in self._bounded:
            d_g, k_g, bound = math.inf, -1, math.inf
            for exact, hull in plan:
                if hull >= 0 and defer:
                    h = float(ds[hull]) - _HULL_MARGIN
                    if h > eta0:
                        bound = min(bound, h)
                        continue
                # (a hull, or a distrusted one, DISTRUSTED_HULL: queried; -1: a cheap pair)
                d = results[exact].min_distance if hull == -1 else meshes.distance(exact, queried)
                if d < d_g:
                    d_g, k_g = d, exact
            if bound < d_g:
                best[g], best_k[g], state[g] = bound, -1, BOUND
            else:
                best[g], best_k[g], state[g] = d_g, k_g, EXACT
        return tuple(queried)

    def _warn_contacts(
        self, t: float, groups: list[int], best: np.ndarray, magnitudes: list[float]
    ) -> None:
        """Report, once per pair, the pairs in contact (eta <= 0) with a force."""
        O = len(self.obstacles)
        for g, mag in zip(groups, magnitudes, strict=True):
            i, o = divmod(g, O)
            if best[g] > 0.0 or mag == 0.0 or (i, o) in self._warned:
                continue
            self._warned.add((i, o))
            _LOG.warning(
                "t = %.3f s: link %s is in contact with obstacle %s (distance %.3g m); "
                "the field's force is saturated at %.3g N",
                t,
                self.link_names[i],
                self.obstacles[o].name,
                float(best[g]),
                mag,
            )

    def point_jacobian(self, data: pin.Data, link: int, point: np.ndarray) -> np.ndarray:
        """Translational Jacobian (3, n) of a world point [m] fixed to link ``link``."""
        joint = self._joint_of_link[link]
        local = data.oMi[joint].actInv(np.asarray(point, dtype=float))
        J = pin.getFrameJacobian(self.model, data, joint, pin.SE3(np.eye(3), local), _LWA)
        return np.asarray(J[:3])

    def reset_warnings(self) -> None:
        """Forget which contacts (and deferred pairs within eta0) were already reported."""
        self._warned.clear()
        self._queries.reset_warnings()
