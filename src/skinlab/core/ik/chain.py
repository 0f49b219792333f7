"""Chains: which bones take part in a solve, and their state while the solvers turn them.

A *chain* is the path of bones from a root bone down to an end bone; its *end* is the end
bone's tail. :func:`read_chain` reads it from world-space joint positions of forward
kinematics (each bone's head and the end bone's tail), not from bone lengths, so the solvers
also work when a child's head is offset from its parent's tail, as long as that offset turns
with the parent (as in every rig format). They turn the bones' joint frames
(``Pose.joint_orientations``), in which the relative rotations are given, so a bone's frame
rotation is carried along.

The state is plain Python floats on 3-vectors and quaternions (tuples, the helpers of
:mod:`skinlab.core._scalar`): on chains of a few bones numpy's per-call cost dominates. A
chain is read with :meth:`~skinlab.core.skeleton.Skeleton.path_kinematics` (the chain's
ancestors only), and after each turn only the joints the solver looks at next are updated.
"""

from __future__ import annotations

from skinlab.core._scalar import add_scaled, norm, qbetween, qconj, qmul, qnormalize, qrotate, sub
from skinlab.core.ik.limits import Cone, Hinge
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_instance, check_int

__all__ = ["Chain", "chain_bones", "read_chain", "check_limits"]


def chain_bones(skeleton: Skeleton, end: str, chain_length: int | None = None, root: str | None = None) -> tuple:
    """The names of the bones of a chain, from its first bone down to ``end``.

    Parameters
    ----------
    skeleton : Skeleton
    end : str
        The last bone of the chain; its tail is the chain's end.
    chain_length : int, optional
        Number of bones in the chain (at least 1).
    root : str, optional
        The first bone of the chain; must be ``end`` or one of its ancestors. Give at most one
        of ``chain_length`` and ``root``; with neither, the chain runs up to the skeleton's root.

    Returns
    -------
    tuple of str
        Parent first.

    Raises
    ------
    ValueError
        ``root`` is not above ``end``, ``chain_length`` is longer than the path to the
        skeleton's root, or both were given.
    """
    check_instance(skeleton, "skeleton", Skeleton)
    path = [skeleton.index(end)]
    parents = skeleton.parents
    while parents[path[-1]] >= 0:
        path.append(parents[path[-1]])
    names = skeleton.names
    if chain_length is not None and root is not None:
        raise ValueError("chain_length: give chain_length or root, not both")
    if chain_length is not None:
        chain_length = check_int(chain_length, "chain_length", low=1)
        if chain_length > len(path):
            raise ValueError(
                f"chain_length: {end!r} has only {len(path)} bones from the skeleton's root "
                f"({names[path[-1]]!r}) down to it, asked for {chain_length}"
            )
        path = path[:chain_length]
    elif root is not None:
        index = skeleton.index(root)
        if index not in path:
            raise ValueError(
                f"root: {root!r} is not above {end!r}, so they make no chain; "
                f"the bones above {end!r} are {[names[i] for i in path]}"
            )
        path = path[: path.index(index) + 1]
    return tuple(names[i] for i in reversed(path))


class Chain:
    """A chain's state during a solve: relative rotations, world orientations and joint points.

    ``points[k]`` is bone ``k``'s head and ``points[m]`` the chain's end; ``seg[k]`` is the
    vector from bone ``k``'s head to the next point in bone ``k``'s own frame (fixed while it
    turns). The solvers keep ``world`` and ``points`` valid for the joints they read next and
    call :meth:`update` where a turn moved more.

    Parameters
    ----------
    base : tuple of 3 floats
        The first bone's head, world space.
    parent : tuple of 4 floats
        World orientation of the first bone's parent, w-first.
    rel : list of tuples of 4 floats
        Each bone's rotation relative to its parent, w-first.
    seg : list of tuples of 3 floats
        Each bone's segment in its own frame.
    limits : list of JointLimit or None
        Each bone's limit (None: turns freely).
    """

    __slots__ = ("base", "parent", "rel", "seg", "lengths", "limits", "world", "points", "reach")

    def __init__(self, base, parent, rel, seg, limits):
        self.base, self.parent, self.rel, self.seg, self.limits = base, parent, rel, seg, limits
        self.lengths = [norm(v) for v in seg]
        self.reach = sum(self.lengths)
        self.world = [None] * len(rel)
        self.points = [base] + [None] * len(rel)
        self.update()

    def update(self, start: int = 0) -> None:
        """World orientations and points of bones ``start`` onwards from the relative rotations."""
        world, points, rel, seg = self.world, self.points, self.rel, self.seg
        w = self.parent if start == 0 else world[start - 1]
        p = points[start]
        for k in range(start, len(rel)):
            w = qmul(w, rel[k])
            world[k] = w
            d = qrotate(seg[k], w)
            p = (p[0] + d[0], p[1] + d[1], p[2] + d[2])
            points[k + 1] = p

    def set_rel(self, k: int, rel) -> None:
        """Give bone ``k`` the relative rotation ``rel``; updates its orientation and ``points[k + 1]`` only."""
        self.rel[k] = rel
        w = qmul(self.parent if k == 0 else self.world[k - 1], rel)
        self.world[k] = w
        self.points[k + 1] = add_scaled(self.points[k], qrotate(self.seg[k], w), 1.0)

    def allowed(self, k: int, world):
        """The relative rotation of bone ``k`` nearest to the world orientation ``world`` within its limit."""
        rel = qnormalize(qmul(qconj(self.parent if k == 0 else self.world[k - 1]), world))
        limit = self.limits[k]
        return rel if limit is None else limit.nearest(rel)

    def aim(self, k: int, direction) -> None:
        """Turn bone ``k`` by the shortest arc so that its segment points along ``direction`` (then its limit)."""
        turn = qbetween(sub(self.points[k + 1], self.points[k]), direction)
        if turn is not None:
            self.set_rel(k, self.allowed(k, qmul(turn, self.world[k])))

    def error(self, target) -> float:
        """Distance from the chain's end to ``target`` (world units)."""
        return norm(sub(self.points[-1], target))

    @property
    def limited(self) -> bool:
        """Whether any bone of the chain has a limit."""
        return any(limit is not None for limit in self.limits)


def read_chain(skeleton: Skeleton, names: tuple, limits: dict) -> Chain:
    """The chain ``names`` (parent first) as it is posed now, from the kinematics of its ancestors only.

    A bone's rotation outside its limit (``limits``, by name) is read as the nearest allowed one.
    """
    pose = skeleton.path_kinematics(names[-1])
    m = len(names)
    orientations = pose.joint_orientations.tolist()
    heads = pose.heads.tolist()
    points = heads[-m:] + [pose.tails[-1].tolist()]
    world = orientations[-m:]
    parent = (1.0, 0.0, 0.0, 0.0) if len(orientations) == m else tuple(orientations[-m - 1])
    seg = [qrotate(sub(points[k + 1], points[k]), qconj(world[k])) for k in range(m)]
    chain_limits = [limits.get(n) for n in names]
    rel = []
    for name, limit in zip(names, chain_limits):
        q = tuple(skeleton.rotation(name).tolist())
        rel.append(q if limit is None else limit.nearest(q))
    return Chain(tuple(points[0]), parent, rel, seg, chain_limits)


def check_limits(limits, skeleton: Skeleton) -> dict:
    """``limits`` (a dict of bone name -> :class:`~skinlab.core.ik.limits.Hinge` or ``Cone``, or None) checked.

    The solvers know these two kinds (their parameters, :mod:`~skinlab.core.ik.refinement`).
    """
    if limits is None:
        return {}
    if not isinstance(limits, dict):
        raise TypeError(f"limits: expected a dict of bone name -> Hinge or Cone, got {type(limits).__name__}")
    for name, limit in limits.items():
        skeleton.index(name)
        if not isinstance(limit, (Hinge, Cone)):
            raise TypeError(f"limits: the limit of {name!r} must be a Hinge or a Cone, got {type(limit).__name__}")
    return limits
