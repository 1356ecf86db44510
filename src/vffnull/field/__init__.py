"""The virtual repulsive force field on the links (the paper's eqs. 27-29, corrected).

For every pair of a controlled link i and an obstacle, coal gives the distance eta_i between
the link's collision geometry and the obstacle (surface to surface), the link's witness point
p_i and the unit normal n_i pointing from the obstacle to the link (grad eta_i). Then

    U_i   = 1/2 gamma (1/eta_i - 1/eta0)^2            eta_min < eta_i <= eta0   (27)
    f_i   = gamma (1/eta_i - 1/eta0) / eta_i^2 n_i    = -dU_i/dp_i              (28, corrected)
    f_i   = f_max n_i                                  eta_i <= eta_min (saturated)
    tau_e = + sum_i J_i^T f_i                          (29, sign corrected)

with J_i the translational Jacobian of the point p_i on link i. The paper's eq. (28) drops the
1/eta^2 factor (``exact_gradient=False`` reproduces the printed law), and its (29) carries a
minus sign that would pull the links into the obstacle. f_max, the largest force, defaults to
the force at eta_min, so the field is continuous there; a smaller f_max caps the law above
eta_min too (|f_i| = min(law, f_max)), so the force never falls as a link nears. The force law
is stated once, the compiled :func:`vffnull.kernel.force_magnitude`, which
:mod:`vffnull.field.law` documents and wraps (:meth:`FieldParams.force_magnitude` and the
step's pair selection both call it).

The modules, each importing only those above it: :mod:`~vffnull.field.law` (the law),
:mod:`~vffnull.field.params` (:class:`FieldParams`), :mod:`~vffnull.field.geometry` (coal
settings, convex hulls), :mod:`~vffnull.field.pairs` (pair states and the
:class:`~vffnull.field.pairs.PairQueries` protocol), :mod:`~vffnull.field.cores` (mesh
distances to spheres and capsules through their cores), :mod:`~vffnull.field.deferred` (the
queries of deferred pairs), :mod:`~vffnull.field.positions` (the obstacle-positions check),
:mod:`~vffnull.field.result` (:class:`FieldResult`, :class:`FieldArrays`) and
:mod:`~vffnull.field.force_field` (:class:`ForceField`).

How the distances are computed (exactly, and only as far as needed):

- Every pair is a link's collision object and an obstacle; coal computes its distance
  (``pin.computeDistance`` on the field's own GeometryModel).
- A mesh (BVH) object costs 10-30 us a distance to a point or a segment, up to 5 ms to a ball
  of a few cm (coal bounds the ball loosely), so a sphere's or a capsule's mesh distances are
  queried through its centre or axis, less the radius: the same numbers
  (:mod:`~vffnull.field.cores`); a primitive costs about 1 us. Each mesh object also
  gets its convex hull, which contains it, so the hull's distance (about 1.5 us) is a lower
  bound of the mesh's. When that bound exceeds eta0 (less a 1e-6 m margin for GJK's tolerance)
  the pair's force is exactly zero and its mesh distance is *deferred*: it is not needed by the
  law. A link's pair is resolved when its exact distance is at most eta0 or when none of its
  objects is deferred. A pair without force (beyond eta0, or a disabled field) keeps only its
  distance (exact, or the bound) at the step; its witness points and normal are read later.
- With ``FieldParams(meshes="convex_hull")`` the hulls replace the meshes: every pair is a
  cheap query, none is deferred, and the distance is the hull's (a lower bound of the mesh's,
  equal to it for convex meshes, smooth outside the hull).
- Deferred distances are still exact wherever they are read: :meth:`FieldResult.arrays` (and
  the properties ``eta``, ``clearance``, ``witness_link``, ``witness_obstacle``, ``normal``,
  ``force`` that read it) computes them on its first call, at the configuration and obstacle
  positions of that step, with forward kinematics on data of their own
  (:class:`~vffnull.field.deferred.DeferredQueries`), so a result gives the same numbers
  whenever it is read; later calls return the same read-only record. The simulator's
  minimum-clearance metric uses :meth:`FieldResult.fold_clearance`, which computes a link's
  deferred distances only when their lower bound is below the running minimum: exact as well.
- The hulls are qhull's, of the mesh's vertices (:mod:`~vffnull.field.geometry`), so this
  should not happen: if a deferred mesh distance turns out to be within eta0 after all (a
  mesh not inside its hull), a warning names the link and the mesh; the result reports the
  exact distance and a zero force for that pair (the step's torque was computed without it),
  and the mesh is queried exactly at every step from then on.
- Deferral needs the configuration: ``compute(..., q=q)`` (the controller passes it). Without
  ``q`` everything is computed at once.
- coal's GJK starts every query from its default guess, not from the one cached by the previous
  query (Pinocchio's default), so that a distance depends only on the current placements and
  not on which queries ran before (with the cached guess, results differed at the solver's
  tolerance from one history to another).
- tau_e = sum_i J_i^T f_i is evaluated as J_w^T [f_i; p_i x f_i] with the world-frame joint
  Jacobian ``data.J`` restricted to the joints that move link i (the same product as the point
  Jacobian's, without building it); the wrenches of a link are summed first, and the products
  are one compiled call (:func:`vffnull.kernel.field_forces`); choosing the pairs with a
  force and their magnitudes is another (:func:`vffnull.kernel.select_pairs`).
"""

from vffnull.field.force_field import ForceField
from vffnull.field.geometry import geometry_data as geometry_data
from vffnull.field.params import FieldParams
from vffnull.field.result import FieldArrays, FieldResult

__all__ = ["FieldArrays", "FieldParams", "FieldResult", "ForceField"]
