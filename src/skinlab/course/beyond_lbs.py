"""Notebook 12, beyond LBS and DQS: morph targets, pose-space correctives, delta mush, weights by hand.

Figure ``deformer_measures`` (notebook 07's radius and volume at the tube's joint, for linear
blend skinning, dual quaternions, delta mush and pose-space correctives side by side);
:func:`measure_deformers` computes its table; :func:`tube_morph_targets` gives the tube two
morph targets for the morph panel. Exercises ``rbf_weights`` (the radial-basis blend weights of
the correctives), ``smooth_step`` (one step of delta mush's smoothing) and ``skinned_normal``
(a normal moved by the inverse transpose).
"""

from __future__ import annotations

import numpy as np

from skinlab.core import artifacts
from skinlab.core import quaternion as quat
from skinlab.core.binding import bind
from skinlab.core.correctives import PoseSpaceCorrectives, sculpted_corrective
from skinlab.core.delta_mush import DeltaMush
from skinlab.core.morph import MorphTargets
from skinlab.core.skinning import skin
from skinlab.course._checking import agree, exercise, make_cases, run
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.models.shapes import tube

__all__ = [
    "measure_deformers",
    "tube_correctives",
    "tube_morph_targets",
    "deformer_measures",
    "check_rbf_weights",
    "check_smooth_step",
    "check_skinned_normal",
]

HINGE = (0.0, 0.0, 1.0)
"""The tube's elbow bends about its Z axis (in bone1's frame)."""
EXAMPLE_BENDS = (50.0, 100.0, 140.0)
"""Degrees of the correctives' example poses."""


def _bent(skeleton, degrees: float):
    posed = skeleton.copy()
    turn = quat.from_axis_angle(HINGE, np.radians(degrees))
    posed.set_rotation("bone1", quat.multiply(skeleton.rotations[1], turn))
    return posed.forward_kinematics()


def tube_correctives(binding, skeleton, bends=EXAMPLE_BENDS) -> PoseSpaceCorrectives:
    """Correctives for the tube's elbow: at each example bend the sculpt is the dual quaternion result.

    The sculptor's target keeps the elbow round (what DQS does at a bend); between the examples
    the radial basis functions blend the correctives, and linear blend skinning of the corrected
    rest mesh does the rest.
    """
    poses = [_bent(skeleton, d) for d in bends]
    shapes = [sculpted_corrective(binding, p, skin(binding, p, "dqs", normals=False)) for p in poses]
    return PoseSpaceCorrectives(binding, ["bone1"], poses, shapes)


def measure_deformers(twist: float = 180.0, bends=(75.0, 120.0)) -> dict:
    """Notebook 07's measures at the tube's joint for four deformers.

    Parameters
    ----------
    twist : float
        The twist of ``bone1`` in degrees (180: the candy wrapper).
    bends : sequence of float
        Bends of ``bone1`` in degrees, between the correctives' example poses.

    Returns
    -------
    dict
        ``{deformer: {"twist": SweepResult, "bend": SweepResult}}`` for ``"lbs"``, ``"dqs"``,
        ``"delta_mush"`` and ``"correctives"`` (which correct bends only: their drivers see the
        hinge, and a twist is another rotation, so they leave it to LBS).
    """
    mesh, skeleton = tube()
    binding = bind(mesh, skeleton)
    corrected = tube_correctives(binding, skeleton)
    mush = DeltaMush(binding)
    deformers = {
        "lbs": "lbs",
        "dqs": "dqs",
        "delta_mush": lambda b, p: mush.skin(p, normals=False),
        "correctives": lambda b, p: corrected.skin(p),
    }
    twists, bent = np.radians([twist]), np.radians(list(bends))
    return {
        name: {
            "twist": artifacts.twist_sweep(binding, skeleton, "bone1", twists, method=deform),
            "bend": artifacts.bend_sweep(binding, skeleton, "bone1", bent, method=deform, axis=HINGE),
        }
        for name, deform in deformers.items()
    }


def tube_morph_targets(binding) -> MorphTargets:
    """Two morph targets of the tube: ``bulge`` (the middle swells along the normals) and ``flatten``."""
    positions, normals = binding.mesh.positions, binding.mesh.normals
    middle = np.exp(-(((positions[:, 1] - 1.0) / 0.35) ** 2))[:, None]
    flatten = np.zeros_like(positions)
    flatten[:, 2] = -0.6 * middle[:, 0] * positions[:, 2]
    return MorphTargets(np.stack([0.12 * middle * normals, flatten]), names=("bulge", "flatten"))


@figure(
    "deformer_measures",
    "The tube's joint under four deformers: radius and volume kept at a 180 degree twist and at bends of 75 and "
    "120 degrees (between the correctives' examples at 50, 100 and 140), as fractions of the rest",
)
def deformer_measures():
    """Bars of notebook 07's radius and volume ratios for LBS, DQS, delta mush and correctives.

    Returns
    -------
    matplotlib.figure.Figure
    """
    table = measure_deformers()
    names = list(table)
    columns = [("twist", 0, "twist 180°"), ("bend", 0, "bend 75°"), ("bend", 1, "bend 120°")]
    fig, axes = new_figure(1, 2, width=8.0, height=3.4)
    colors = [PALETTE[k] for k in ("c1", "c2", "product", "highlight")]
    for ax, measure, title in zip(axes, ("radius_ratio", "volume_ratio"), ("joint radius kept", "volume kept")):
        x = np.arange(len(columns))
        for k, name in enumerate(names):
            values = [getattr(table[name][kind], measure)[i] for kind, i, _ in columns]
            ax.bar(x + (k - 1.5) * 0.2, values, 0.2, label=name.replace("_", " "), color=colors[k])
        ax.set_xticks(x, [label for *_, label in columns])
        ax.set_ylim(0, 1.15)
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_title(title)
    axes[0].legend(loc="lower left", fontsize=7)
    return fig


# ---------------------------------------------------------------- exercises
def _rbf_weights_reference(example_angles, width, angle):
    """Gaussian RBF blend weights over a hinge angle: ``solve(Phi, phi(angle))``."""
    examples = np.asarray(example_angles, dtype=np.float64)
    phi = np.exp(-(((examples[:, None] - examples[None, :]) / width) ** 2))
    return np.linalg.solve(phi, np.exp(-(((angle - examples) / width) ** 2)))


@exercise(
    "rbf_weights",
    "12",
    "the radial-basis blend weights of pose-space correctives over one hinge angle",
    _rbf_weights_reference,
    forbidden_modules=("scipy.interpolate",),
)
def check_rbf_weights(rbf_weights, n_cases: int = 12, seed: int = 121, verbose: bool = True) -> bool:
    """Check ``rbf_weights(example_angles (k,), width, angle) -> (k,)``.

    Parameters
    ----------
    rbf_weights : callable
        Your function: the examples' hinge angles (radians), the Gaussian's width and an angle in;
        each example's weight ``r = Phi^-1 phi(angle)`` out.
    n_cases, seed, verbose
        Number of cases (the first is fixed), seed of the random ones, print the verdict.

    Returns
    -------
    bool
    """
    fixed = [(np.radians([0.0, 50.0, 100.0]), 0.8, np.radians(50.0))]

    def random_case(rng):
        # examples at least a width apart, so that Phi is well conditioned (float32 answers agree too)
        examples = np.cumsum(rng.uniform(0.5, 1.0, size=int(rng.integers(2, 6))))
        return examples, float(rng.uniform(0.3, 0.5)), float(rng.uniform(0.0, examples[-1] + 0.5))

    def unsolved(args, expected, got):
        examples, width, angle = args
        if agree(got, np.exp(-(((angle - np.asarray(examples)) / width) ** 2))):
            return (
                "that is phi(angle) itself: solve Phi r = phi(angle), so that r is 1 at its own example "
                "and 0 at the others"
            )
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "rbf_weights",
        rbf_weights,
        cases,
        _rbf_weights_reference,
        ("example_angles", "width", "angle"),
        (unsolved,),
        verbose,
    )


def _smooth_step_reference(positions, neighbours, step):
    """One umbrella step: every vertex moves ``step`` of the way to its neighbours' mean."""
    positions = np.asarray(positions, dtype=np.float64)
    means = np.array([positions[list(n)].mean(axis=0) if len(n) else positions[v] for v, n in enumerate(neighbours)])
    return positions + step * (means - positions)


def _random_neighbours(rng, n: int) -> list:
    """A ring of ``n`` vertices with a few chords: each vertex's neighbours, symmetric."""
    links = {v: {(v - 1) % n, (v + 1) % n} for v in range(n)}
    for _ in range(n // 3):
        a, b = (int(x) for x in rng.choice(n, 2, replace=False))
        links[a].add(b)
        links[b].add(a)
    return [sorted(links[v]) for v in range(n)]


@exercise("smooth_step", "12", "one step of delta mush's smoothing on a small mesh", _smooth_step_reference)
def check_smooth_step(smooth_step, n_cases: int = 10, seed: int = 122, verbose: bool = True) -> bool:
    """Check ``smooth_step(positions (n, 3), neighbours, step) -> (n, 3)``.

    Parameters
    ----------
    smooth_step : callable
        Your function: vertex positions, each vertex's list of neighbour indices and the step
        (0 to 1) in; the smoothed positions out.
    n_cases, seed, verbose
        As in :func:`check_rbf_weights`.

    Returns
    -------
    bool
    """
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    fixed = [(square, [[1, 3], [0, 2], [1, 3], [0, 2]], 0.5)]

    def random_case(rng):
        n = int(rng.integers(4, 12))
        return rng.normal(size=(n, 3)), _random_neighbours(rng, n), float(rng.uniform(0.1, 1.0))

    def full_step(args, expected, got):
        positions, neighbours, step = args
        if agree(got, _smooth_step_reference(positions, neighbours, 1.0)):
            return "every vertex went all the way to its neighbours' mean: move only step of the way"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "smooth_step",
        smooth_step,
        cases,
        _smooth_step_reference,
        ("positions", "neighbours", "step"),
        (full_step,),
        verbose,
    )


def _skinned_normal_reference(blended, normal):
    """``normalize(inv(A)^T n)``, flipped when ``det A < 0`` so that it points outwards."""
    a = np.asarray(blended, dtype=np.float64)
    moved = np.linalg.inv(a).T @ np.asarray(normal, dtype=np.float64)
    moved = moved / np.linalg.norm(moved)
    return -moved if np.linalg.det(a) < 0 else moved


@exercise(
    "skinned_normal",
    "12",
    "a normal moved by the inverse transpose of a vertex's blended 3x3 matrix",
    _skinned_normal_reference,
)
def check_skinned_normal(skinned_normal, n_cases: int = 12, seed: int = 123, verbose: bool = True) -> bool:
    """Check ``skinned_normal(blended (3, 3), normal (3,)) -> (3,)``.

    Parameters
    ----------
    skinned_normal : callable
        Your function: the blend ``A = sum_i w_i R_i`` (column vectors) and a unit rest normal in;
        the unit skinned normal out.
    n_cases, seed, verbose
        As in :func:`check_rbf_weights`.

    Returns
    -------
    bool
    """
    fixed = [(np.diag([2.0, 1.0, 1.0]), np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0))]

    def random_case(rng):
        a = quat.to_matrix(quat.normalize(rng.normal(size=4))) @ np.diag(rng.uniform(0.5, 2.0, 3))
        normal = rng.normal(size=3)
        return a, normal / np.linalg.norm(normal)

    def blended(args, expected, got):
        a, normal = args
        moved = a @ normal
        if agree(got, moved / np.linalg.norm(moved)):
            return "that is A n, which tilts a normal under an uneven scale: use the inverse transpose of A"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "skinned_normal", skinned_normal, cases, _skinned_normal_reference, ("blended", "normal"), (blended,), verbose
    )
