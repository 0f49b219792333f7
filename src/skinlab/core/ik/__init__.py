"""Inverse kinematics: pose a chain of bones by where its end should be (thesis section 2.3).

Forward kinematics answers "where is the hand for these joint rotations"; inverse kinematics
answers the animator's question, "which joint rotations put the hand there". A *chain* is the
path of bones from a root bone down to an end bone; its *end* is the end bone's tail. Three
solvers write the chain's rotations (relative to the parents, w-first, as everywhere):

- ``"two_bone"``: the analytic solver for two bones (law of cosines) with a pole direction
  choosing the plane of the middle joint (the elbow or knee);
- ``"ccd"``: cyclic coordinate descent: from the end bone to the root, turn each joint so that
  the end points at the target;
- ``"fabrik"``: forward and backward reaching: drag the end to the target and pull the chain
  after it, then pin the root back and push the chain out again.

Joint limits (:class:`Hinge` for knees and elbows, :class:`Cone` for shoulders and hips)
are applied to a bone's rotation relative to its parent every time a solver turns it, so
every solution respects them. Where the solution sits at or next to a stop (a nearly
straight elbow, a shoulder on the rim of its cone) the turns that a limit cuts make CCD and
FABRIK crawl; there, and after the two-bone solver, damped least-squares steps on the joints'
limited parameters with the active stops clamped finish the solve. A target beyond the
chain's reach leaves the chain straight, pointing at the target.

The package, in reading order:

- :mod:`~skinlab.core.ik.limits`: :class:`Hinge` and :class:`Cone` on one base;
- :mod:`~skinlab.core.ik.chain`: which bones take part, and their state during a solve;
- :mod:`~skinlab.core.ik.solvers`: two-bone, CCD and FABRIK as notebook 09 tells them, with the
  limit-aware turn of one joint in :mod:`~skinlab.core.ik.turns`;
- :mod:`~skinlab.core.ik.refinement` and :mod:`~skinlab.core.ik.robust`: damped least-squares
  refinement, stall detection and seeded restarts;
- :func:`solve` here: the entry point.
"""

from __future__ import annotations

from dataclasses import dataclass

from skinlab.core._scalar import norm, sub
from skinlab.core.ik.chain import chain_bones, check_limits, read_chain
from skinlab.core.ik.limits import Cone, Hinge, JointLimit
from skinlab.core.ik.refinement import REFINE_STEPS, refine
from skinlab.core.ik.robust import clear_the_stops, iterate, two_bone_within_limits
from skinlab.core.ik.solvers import stretch
from skinlab.core.skeleton import Skeleton, check_rigid_skeleton
from skinlab.core.validation import as_float_array, check_choice, check_instance, check_int, check_real

__all__ = [
    "Hinge",
    "Cone",
    "JointLimit",
    "IKResult",
    "solve",
    "chain_bones",
    "METHODS",
    "DEFAULT_ITERATIONS",
    "RIGID_ONLY",
]

METHODS = ("fabrik", "ccd", "two_bone")
"""The solvers :func:`solve` offers."""

RIGID_ONLY = "inverse kinematics solves rigid chains only"
"""Why :func:`solve` refuses an affine skeleton (:func:`~skinlab.core.skeleton.check_rigid_skeleton`)."""

DEFAULT_ITERATIONS = {"fabrik": 1000, "ccd": 1000, "two_bone": 1}
"""Most iterations each solver runs unless ``iterations`` is given. Limits can trap a chain (a
leg with the knee, hip and ankle at their stops): a stalled FABRIK solve goes on with CCD
sweeps and refined restarts (:func:`skinlab.core.ik.robust.iterate`), so both get the same
budget. Most solves take one iteration; an arm whose shoulder is on the rim of its cone with
the elbow about 1 degree from straight (the hand within 0.005 % of full reach) takes 550-770,
about 0.1 s."""


@dataclass(frozen=True)
class IKResult:
    """What a solve did.

    Attributes
    ----------
    reached : bool
        Whether the chain's end is within the tolerance of the target.
    error : float
        Distance from the chain's end to the target after the solve (world units).
    iterations : int
        Iterations run, the refinement steps near joint stops included (1 for the two-bone
        solver and for a target at or beyond the chain's reach, refinement included; 0 when
        the end was already at the target).
    method : str
        The solver.
    bones : tuple of str
        The chain, parent first.
    """

    reached: bool
    error: float
    iterations: int
    method: str
    bones: tuple


def _point(value, name: str) -> tuple:
    return tuple(float(x) for x in as_float_array(value, name, last_dim=3, ndim=1))


def _checked(skeleton, end, target, chain_length, root, method, pole, iterations, tolerance):
    """:func:`solve`'s arguments checked: ``(names, target, method, pole, iterations, tolerance)``."""
    check_instance(skeleton, "skeleton", Skeleton)
    check_rigid_skeleton(skeleton, RIGID_ONLY)
    method = check_choice(method, "method", METHODS)
    if method == "two_bone" and chain_length is None and root is None:
        chain_length = 2
    names = chain_bones(skeleton, end, chain_length, root)
    if method == "two_bone" and len(names) != 2:
        raise ValueError(f"method: 'two_bone' needs a chain of exactly 2 bones, got {len(names)}: {list(names)}")
    target = _point(target, "target")
    if pole is not None:
        if method != "two_bone":
            raise ValueError(f"pole: only the 'two_bone' solver takes a pole, not {method!r}")
        pole = _point(pole, "pole")
    iterations = DEFAULT_ITERATIONS[method] if iterations is None else check_int(iterations, "iterations", low=1)
    tolerance = check_real(tolerance, "tolerance", positive=True)
    return names, target, method, pole, iterations, tolerance


def solve(
    skeleton: Skeleton,
    end: str,
    target,
    chain_length: int | None = None,
    root: str | None = None,
    method: str = "fabrik",
    limits: dict | None = None,
    pole=None,
    iterations: int | None = None,
    tolerance: float = 1e-6,
) -> IKResult:
    """Turn the bones of a chain so that its end (the tail of ``end``) reaches ``target``.

    The new rotations relative to the parents are written into ``skeleton``
    (:meth:`~skinlab.core.skeleton.Skeleton.set_rotation`, w-first); bones outside the chain
    keep theirs. A target beyond the chain's reach leaves it straight and pointing at the
    target (``reached`` is then false).

    Parameters
    ----------
    skeleton : Skeleton
        Changed in place.
    end : str
        Name of the chain's last bone.
    target : array_like, shape (3,)
        World position ``(x, y, z)`` for the end bone's tail.
    chain_length, root : optional
        Which bones take part (see :func:`chain_bones`); default the whole path from the
        skeleton's root, or two bones for ``method="two_bone"``.
    method : {"fabrik", "ccd", "two_bone"}
        The solver; ``"two_bone"`` needs a chain of exactly two bones.
    limits : dict of str -> Hinge or Cone, optional
        Joint limits by bone name; bones without an entry turn freely.
        :func:`skinlab.models.humanoid_limits` gives the humanoid's.
    pole : array_like, shape (3,), optional
        ``"two_bone"`` only: the world direction the middle joint bends towards (a knee bends
        towards the toes' side). Default: the side the middle joint is on now.
    iterations : int, optional
        Most iterations; default :data:`DEFAULT_ITERATIONS` of the method.
    tolerance : float
        Stop when the end is within ``tolerance`` times the chain's length of the target.

    Returns
    -------
    IKResult

    Raises
    ------
    ValueError
        The target has NaN or infinite entries or lies at the chain's first joint; the chain is
        not a chain (``root`` not above ``end``, too long); ``"two_bone"`` on another length;
        a pole with another method or parallel to the root-to-target line is fine (the plane is
        then chosen from the current pose). A skeleton with linear maps (an affine skeleton,
        :meth:`Skeleton.linear`): the solvers move rigid chains only.
    TypeError
        Arguments of the wrong type.

    Examples
    --------
    >>> import skinlab
    >>> from skinlab.core import ik
    >>> sk = skinlab.Skeleton()
    >>> _ = sk.add_bone("upper", length=1.0)
    >>> _ = sk.add_bone("lower", parent="upper", length=1.0)
    >>> result = ik.solve(sk, "lower", (1.0, 1.0, 0.0))
    >>> result.reached, sk.forward_kinematics().tails[1].round(6) + 0.0
    (True, array([1., 1., 0.]))
    """
    args = _checked(skeleton, end, target, chain_length, root, method, pole, iterations, tolerance)
    names, target, method, pole, iterations, tolerance = args
    chain = read_chain(skeleton, names, check_limits(limits, skeleton))
    distance = norm(sub(target, chain.base))
    if distance < 1e-9 * chain.reach:
        raise ValueError(
            f"target: {target} is at the chain's first joint (the head of {names[0]!r}); "
            "no rotation moves the end there"
        )
    allowed = tolerance * chain.reach
    done = 0
    if chain.error(target) > allowed:
        if distance >= chain.reach:
            stretch(chain, target)
            done = 1
            if distance - chain.reach <= allowed:
                refine(chain, target, allowed, REFINE_STEPS)
        elif method == "two_bone":
            two_bone_within_limits(chain, target, pole, allowed)
            refine(chain, target, allowed, REFINE_STEPS)
            done = 1
        else:
            clear_the_stops(chain)
            done = iterate(chain, target, method, iterations, allowed)
    for name, rel in zip(names, chain.rel):
        skeleton.set_rotation(name, rel)
    error = chain.error(target)
    return IKResult(error <= allowed, error, done, method, names)
