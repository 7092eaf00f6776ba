"""The static checker: rigid-block equilibrium as a small linear program (HiGHS via scipy).

An arrangement is called stable when contact forces exist that hold every body still:

* each contact polygon (:mod:`mortplan.physics.contacts`), moved inward by
  :data:`SHRINK` of the smaller body's smallest dimension, carries a force at each corner;
* each corner force lies in the friction cone of the contact, linearised as the
  *inscribed* four-sided pyramid: a non-negative combination of ``n + mu * t`` for the
  four tangent directions ``t = +-t1, +-t2`` (so it never assumes more friction than
  Coulomb's law with ``mu`` allows; ``mu`` is :data:`MU`, the simulator's, unless told: the
  default test's static half asks with less, because with 0.5 the LP can hold a body back
  by a *friction lever* no simulation produces, docs/physics.md, "What the LP assumes");
* for each body, contact forces and its weight (mass = volume, density 1, at the
  centroid of the prism) balance in force and in torque about its center of mass;
* contacts push, never pull; the table is fixed and absorbs anything.

Feasible means stable. The LP is the classic "rigid block equilibrium" test; it assumes
rigid bodies that start at rest and existing (not necessarily unique) forces, so it is
optimistic where the real pile is statically indeterminate: it may find a "squeeze"
between side contacts that a simulation, starting without preload, would not produce.
Its tolerance is HiGHS's feasibility tolerance (1e-7 on forces of order one weight).

Bodies fall into connected groups through body-body contacts. A single body that
touches only the table is stable without an LP (its weight acts at its footprint's
centroid, inside the convex hull of its footprint); a body touching nothing is
unstable. Every other group gets a feasibility LP of its own; ``moved`` lists every body
of a failing group. A group's verdict depends on that group alone, so the checker caches
it under the group's (object, loc) set: after one move, only the groups it touched cost
an LP.

With ``with_margin=True`` a second LP maximises ``t`` in [0, 1] (under plain gravity) such that every support
corner carries at least ``t`` times its equal share of the weight of the body it
holds up (``mass / number of support corners under that body``): t = 1 for a block
centred on the table, t -> 0 as a center of mass approaches the edge of its support.
The combined checker uses it to decide when a static "stable" needs confirming.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np

from ..model.geometry import Placed
from ..model.instance import Instance, Loc
from .base import StabilityChecker, StabilityReport
from .contacts import Contact, InstanceContacts, contacts, shrunk, smallest_dimension
from .tilt import Vector, check_tilt, circumscribing_gravities
from .tree import MU, lone_stands, tree_verdict

#: contact polygons shrink inward by this fraction of the smaller touching body's smallest
#: dimension before the LP: pybullet's soft contacts do not hold a center of mass that
#: close to the edge of its support (docs/physics.md, "Calibration")
SHRINK = 0.005


@dataclass(frozen=True, slots=True)
class Equilibrium:
    """The LP's verdict: ``unstable`` holds the bodies of infeasible groups; ``margin`` as above."""

    stable: bool
    unstable: tuple[int, ...]
    margin: float
    #: every judged group of touching bodies: (its bodies, stable?, margin, has side contacts?)
    groups: tuple[tuple[tuple[int, ...], bool, float, bool], ...] = ()


def centroid(p: Placed) -> tuple[float, float, float]:
    """World center of mass of a uniform prism: its footprint's area centroid, at mid height."""
    if p.shape.box is not None:
        return (p.pose.x, p.pose.y, p.pose.z)
    pts = p.polygon
    a = cx = cy = 0.0
    for k in range(len(pts)):
        x1, y1 = pts[k]
        x2, y2 = pts[(k + 1) % len(pts)]
        w = x1 * y2 - x2 * y1
        a += w
        cx += (x1 + x2) * w
        cy += (y1 + y2) * w
    return (cx / (3 * a), cy / (3 * a), p.pose.z)


def _generators(normals: np.ndarray, mu: float = MU) -> np.ndarray:
    """The four friction-pyramid edges ``n + mu * t`` of each contact corner: (V, 4, 3)."""
    v = len(normals)
    t1 = np.zeros((v, 3))
    t2 = np.zeros((v, 3))
    flat = np.abs(normals[:, 2]) > 0.5  # support contacts: tangents along x and y
    t1[flat, 0] = 1.0
    t2[flat, 1] = 1.0
    t1[~flat, 2] = 1.0  # side contacts: vertical, and horizontal along the face
    t2[~flat, 0] = -normals[~flat, 1]
    t2[~flat, 1] = normals[~flat, 0]
    tangents = np.stack([t1, -t1, t2, -t2], axis=1)
    return normals[:, None, :] + mu * tangents


def _groups(n: int, cs: Sequence[Contact]) -> list[list[int]]:
    parent = list(range(n))

    def find(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for c in cs:
        if c.b is not None:
            parent[find(c.a)] = find(c.b)
    groups: dict[int, list[int]] = {}
    for k in range(n):
        groups.setdefault(find(k), []).append(k)
    return list(groups.values())


@dataclass(frozen=True)
class _Equations:
    """Force and torque balance of some bodies: ``a_eq @ forces = b_eq``, six rows per body."""

    a_eq: object  # scipy.sparse.csr_matrix
    b_eq: np.ndarray
    support: np.ndarray  # indices of the support corners (4 force columns each)
    support_owner: np.ndarray  # row block (body) each support corner holds up


def _equations(
    bodies: list[int],
    cs: list[Contact],
    mass: Sequence[float],
    com: np.ndarray,
    gravities: Sequence[Vector],
    mu: float = MU,
) -> _Equations:
    """The balance equations under each of ``gravities`` (unit vectors), one block of rows per gravity.

    The contact forces of each gravity are variables of their own (block diagonal): the
    arrangement must be balanced under each, not under their sum.
    """
    from scipy.sparse import block_diag, csr_matrix

    row_of = {k: r for r, k in enumerate(bodies)}
    pts = np.array([p for c in cs for p in c.points], dtype=float)
    normals = np.array([c.normal for c in cs for _ in c.points], dtype=float)
    body_a = np.array([row_of[c.a] for c in cs for _ in c.points])
    body_b = np.array([-1 if c.b is None else row_of[c.b] for c in cs for _ in c.points])
    support = np.flatnonzero([not c.side for c in cs for _ in c.points])
    nv = len(pts)
    gens = _generators(normals, mu)  # V x 4 x 3
    com_rows = com[np.asarray(bodies)]
    rows, cols, vals = [], [], []
    col = np.broadcast_to((4 * np.arange(nv))[:, None, None] + np.arange(4)[None, :, None], (nv, 4, 6))
    for owner, sign in ((body_a, 1.0), (body_b, -1.0)):
        on = owner >= 0
        lever = pts[on] - com_rows[owner[on]]
        block = sign * np.concatenate([gens[on], np.cross(lever[:, None, :], gens[on])], axis=2)  # v x 4 x 6
        r = 6 * owner[on][:, None, None] + np.arange(6)[None, None, :]
        rows.append(np.broadcast_to(r, block.shape).ravel())
        cols.append(col[on].ravel())
        vals.append(block.ravel())
    nrow = 6 * len(bodies)
    one = csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nrow, 4 * nv))
    weights = np.array([mass[k] for k in bodies], dtype=float)
    blocks = []
    for g in gravities:
        b = np.zeros(nrow)
        for axis in range(3):
            b[axis::6] = -weights * g[axis]  # contact forces carry the weight: sum = -m g
        blocks.append(b)
    k = len(gravities)
    a_eq = one if k == 1 else block_diag([one] * k, format="csr")
    nb = len(bodies)
    support_all = np.concatenate([support + j * nv for j in range(k)])
    owner_all = np.concatenate([body_a[support] + j * nb for j in range(k)])
    return _Equations(a_eq, np.concatenate(blocks), support_all, owner_all)


def _feasible(eq: _Equations) -> bool:
    """Whether some non-negative contact forces balance every body (the plain feasibility LP)."""
    from scipy.optimize import linprog

    res = linprog(np.zeros(eq.a_eq.shape[1]), A_eq=eq.a_eq, b_eq=eq.b_eq, bounds=(0, None), method="highs")
    return res.status == 0


def _margin(eq: _Equations, weights: np.ndarray) -> float | None:
    """The largest support margin t in [0, 1] (module docstring), or None if no equilibrium."""
    from scipy.optimize import linprog
    from scipy.sparse import csr_matrix, hstack

    nrow, ncol = eq.a_eq.shape
    sv, owner = eq.support, eq.support_owner
    corners = np.bincount(owner, minlength=len(weights))
    share = weights[owner] / corners[owner]
    # t * share - (normal force of the corner) <= 0; each pyramid edge has unit normal part
    ur = np.repeat(np.arange(len(sv)), 5)
    uc = np.concatenate([4 * sv[:, None] + np.arange(4)[None, :], np.full((len(sv), 1), ncol)], axis=1).ravel()
    uv = np.concatenate([-np.ones((len(sv), 4)), share[:, None]], axis=1).ravel()
    a_ub = csr_matrix((uv, (ur, uc)), shape=(len(sv), ncol + 1))
    a_eq = hstack([eq.a_eq, csr_matrix((nrow, 1))], format="csr")
    c = np.zeros(ncol + 1)
    c[-1] = -1.0
    bounds = np.zeros((ncol + 1, 2))
    bounds[:, 1] = np.inf
    bounds[-1, 1] = 1.0
    res = linprog(c, A_ub=a_ub, b_ub=np.zeros(len(sv)), A_eq=a_eq, b_eq=eq.b_eq, bounds=bounds, method="highs")
    return float(-res.fun) if res.status == 0 else None


def equilibrium(
    placed: Sequence[Placed],
    cs: Sequence[Contact] | None = None,
    with_margin: bool = False,
    focus: int | None = None,
    shrink: float = SHRINK,
    tilt: float = 0.0,
    gravity: Vector | None = None,
    keys: Sequence[Hashable] | None = None,
    cache: dict[frozenset, tuple[bool, float]] | None = None,
    mu: float = MU,
) -> Equilibrium:
    """Whether every body of ``placed`` can be held in equilibrium (``cs``: precomputed contacts).

    With ``focus``, only the group of touching bodies that contains body ``focus`` is
    judged: the right question after adding one body to an arrangement known to be stable.
    Contact polygons are first moved inward by ``shrink`` times the smallest dimension of
    the smaller of the two bodies (see :data:`SHRINK`). ``tilt`` (degrees) asks for
    equilibrium with gravity turned by up to that much towards any direction
    (:mod:`mortplan.physics.tilt`): the tree path decides it exactly, the LP soundly through
    the circumscribing gravities. ``gravity`` (a unit vector) instead asks about that one
    gravity alone, every group through the LP (what :meth:`StaticChecker.failing_direction` asks).
    With ``keys`` (one hashable per body, e.g. its (object, loc)) and ``cache``, each group's
    verdict is looked up and stored under the set of its bodies' keys: after one move only
    the groups it touched are judged again. ``mu`` is the friction coefficient of the
    contacts (:data:`~mortplan.physics.tree.MU` unless told; the default test's static half
    asks with less, docs/physics.md, "The default margin").
    """
    n = len(placed)
    if cs is None:
        cs = contacts(placed)
    if shrink > 0:
        dim = [smallest_dimension(p.shape) for p in placed]
        cs = [shrunk(c, shrink * (dim[c.a] if c.b is None else min(dim[c.a], dim[c.b]))) for c in cs]
    mass = [p.shape.volume for p in placed]
    com = np.array([centroid(p) for p in placed], dtype=float).reshape(n, 3)
    by_body: list[list[Contact]] = [[] for _ in range(n)]
    for c in cs:
        by_body[c.a].append(c)
    gravities = circumscribing_gravities(tilt) if gravity is None else (gravity,)
    unstable: list[int] = []
    worst = 1.0
    judged = []
    for group in _groups(n, cs):
        if focus is not None and focus not in group:
            continue
        key = frozenset(keys[k] for k in group) if cache is not None and keys is not None else None
        verdict = cache.get(key) if key is not None else None  # type: ignore[union-attr]
        if verdict is None:
            verdict = _group_verdict(group, by_body, mass, com, tilt, with_margin, gravities, gravity is not None, mu)
            if key is not None:
                cache[key] = verdict  # type: ignore[index]
        ok, m = verdict
        if not ok:
            unstable.extend(group)
        else:
            worst = min(worst, m)
        judged.append((tuple(group), ok, m, any(c.side for k in group for c in by_body[k])))
    unstable.sort()
    return Equilibrium(not unstable, tuple(unstable), 0.0 if unstable else worst, tuple(judged))


def _group_verdict(
    group: list[int],
    by_body: list[list[Contact]],
    mass: Sequence[float],
    com: np.ndarray,
    tilt: float,
    with_margin: bool,
    gravities: Sequence[Vector],
    lp_only: bool,
    mu: float = MU,
) -> tuple[bool, float]:
    """(stable?, margin) of one group of touching bodies: a function of the group alone, so
    the checker caches it under the group's (object, loc) set (the rest of the pile cannot
    change it: nothing else touches the group)."""
    if len(group) == 1 and not by_body[group[0]]:
        return False, 0.0  # touches nothing: it falls
    if not lp_only:
        if len(group) == 1:  # alone on the table; at tilt 0 its centroid lies over its own footprint
            return (tilt <= 0 or lone_stands(by_body[group[0]], com[group[0]], tilt, mu)), 1.0
        tree = None if with_margin else tree_verdict(group, by_body, mass, com, tilt, mu)
        if tree is not None:
            return tree, 1.0 if tree else 0.0
    group_cs = [c for k in group for c in by_body[k]]
    # one gravity at a time: the directions share no variable, so the joint LP is feasible exactly
    # when each is, and a group that fails one direction costs no more LPs
    if not all(_feasible(_equations(group, group_cs, mass, com, (g,), mu)) for g in gravities):
        return False, 0.0
    if not with_margin:
        return True, 1.0
    eq = _equations(group, group_cs, mass, com, gravities, mu)
    # the margin under plain gravity: one LP, not one per direction
    plain = eq if tilt <= 0 else _equations(group, group_cs, mass, com, circumscribing_gravities(0.0), mu)
    m = _margin(plain, np.array([mass[k] for k in group]))
    # the two LPs disagree only at their tolerances; then no equilibrium is proven, so unstable
    return (True, m) if m is not None else (False, 0.0)


class StaticChecker(StabilityChecker):
    """Rigid-block equilibrium LP (see the module docstring); ``with_margin=True`` also reports the support margin.

    ``mu``: the contacts' friction coefficient (default :data:`~mortplan.physics.tree.MU`, the
    simulator's); the default test's static half asks with less (docs/physics.md, "The default margin").
    """

    name = "static"

    def __init__(self, with_margin: bool = False, shrink: float = SHRINK, tilt: float = 0.0, mu: float = MU) -> None:
        super().__init__()
        self.with_margin = with_margin
        self.shrink = shrink
        self.tilt = check_tilt(tilt, "tilt")
        if not 0.0 < mu <= 1.0:
            raise ValueError(f"friction coefficient must be in (0, 1], got {mu}")
        self.mu = float(mu)
        self._contacts: dict[int, tuple[Instance, InstanceContacts]] = {}

    def equilibrium_of(
        self,
        placed: list[Placed],
        instance: Instance | None = None,
        items: tuple[tuple[int, Loc], ...] | None = None,
    ) -> tuple[Equilibrium, bool]:
        """The LP's verdict on ``placed``, and whether any side contact took part.

        With ``instance`` and ``items`` (the (index, loc) of each placed object) the
        contacts come from the per-instance table, computed once per instance.
        """
        cs = self._contacts_of(placed, instance, items)
        cache = None
        if instance is not None and items is not None:
            cache = self.contact_table(instance).verdicts
        eq = equilibrium(
            placed, cs, self.with_margin, shrink=self.shrink, tilt=self.tilt, keys=items, cache=cache, mu=self.mu
        )
        return eq, any(c.side for c in cs)

    def has_side_contact(
        self, placed: list[Placed], instance: Instance | None = None, items: tuple[tuple[int, Loc], ...] | None = None
    ) -> bool:
        """Whether any two of ``placed`` touch face to face (what :meth:`equilibrium_of` reports
        second), without solving an LP."""
        return any(c.side for c in self._contacts_of(placed, instance, items))

    def failing_direction(
        self, placed: list[Placed], instance: Instance | None = None, items=None, unstable: Sequence[int] = ()
    ) -> int | None:
        """The first direction ``j`` of :func:`~mortplan.physics.tilt.simulated_gravities` whose gravity
        alone holds no equilibrium of a group of ``unstable`` (bodies the tilted LP refused, default all;
        one that stands tilted stands under each alone), or None: where pybullet looks first for a fall."""
        cs = self._contacts_of(placed, instance, items)
        pick = set(unstable) or set(range(len(placed)))
        cache = self.contact_table(instance).directions if instance is not None and items is not None else {}
        for j, grav in enumerate(circumscribing_gravities(self.tilt)):
            for g in (g for g in _groups(len(placed), cs) if pick & set(g)):
                key = (frozenset(items[k] for k in g) if items is not None else tuple(g), j)
                if key not in cache:
                    cache[key] = equilibrium(placed, cs, False, focus=g[0], shrink=self.shrink, gravity=grav, mu=self.mu).stable
                if not cache[key]:
                    return j
        return None

    def contact_table(self, instance: Instance) -> InstanceContacts:
        """Every possible contact among the poses of ``instance`` (computed once per instance)."""
        entry = self._contacts.get(id(instance))
        if entry is None or entry[0] is not instance:
            entry = (instance, InstanceContacts(instance))
            self._contacts[id(instance)] = entry
        return entry[1]

    def _contacts_of(
        self, placed: list[Placed], instance: Instance | None, items: tuple[tuple[int, Loc], ...] | None
    ) -> list[Contact]:
        if instance is not None and items is not None:
            return self.contact_table(instance).select(items)
        return contacts(placed)

    def _cheap(self, instance: Instance, items: tuple[tuple[int, Loc], ...]) -> bool | None:
        return self.check_table(instance, items).stable

    def _judge(
        self,
        placed: list[Placed],
        ids: list[str],
        instance: Instance | None,
        items: tuple[tuple[int, Loc], ...] | None,
    ) -> StabilityReport:
        eq, _ = self.equilibrium_of(placed, instance, items)
        return StabilityReport(eq.stable, tuple(ids[k] for k in eq.unstable), 0.0, eq.margin if self.with_margin else None)
