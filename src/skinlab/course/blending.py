"""Notebook 11, blending motion: C1 rotation curves, the mixer, phase sync, root motion, foot skate.

Figures ``velocity_jumps`` (the angular-velocity jump at keys for slerp, Hermite and squad,
from :func:`velocity_jump_curves`) and ``foot_skate_sync`` (foot skate of a cross-fade with and
without phase sync and root motion, from :func:`foot_skate_table`); exercises
``squad_control``, ``crossfade_weights``, ``additive_pose`` and ``phase_time``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.motion import curves, foot_skate
from skinlab.core.motion.clip import Clip, gait_span, retimed
from skinlab.core.motion.mixer import Mixer, crossfade_weight
from skinlab.core.retarget import retarget
from skinlab.course._checking import exercise, make_cases, random_unit_quaternion, run, same_rotations
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.models import CMU_TO_HUMANOID, FOX_FEET, HUMANOID_FEET, humanoid_skeleton, sample, walk_cycle

FASTER = 1.4
"""The humanoid's faster walk: the retargeted CMU walk played this many times faster."""

CMU_SCALE = 0.056444
"""The CMU clip's inches / 0.45 to metres."""

FADE = (0.5, 2.0)
"""The cross-fades of :func:`foot_skate_table`: start and duration in seconds."""

MEASURED = 4.5
"""Seconds of each blend :func:`foot_skate_table` measures (from 0: before, during and after the fade)."""

SHORT = {
    "naive cross-fade": "naive",
    "phase-synchronised": "phase sync",
    "naive, root motion": "naive\n+ root motion",
    "phase-synchronised, root motion": "phase sync\n+ root motion",
}
"""The labels of :data:`BLENDS` under the bars of ``foot_skate_sync``."""

BLENDS = {
    "naive cross-fade": (False, False),
    "phase-synchronised": (True, False),
    "naive, root motion": (False, True),
    "phase-synchronised, root motion": (True, True),
}
"""The rows of :func:`foot_skate_table`: label -> (phase_sync, root_motion)."""


# ----------------------------------------------------------------------- curves
def velocity_jump_curves(bone: str = "thigh_l", n_samples: int = 241, skeleton=None) -> dict:
    """The humanoid's walk through its 8 keys by slerp, Hermite and squad: angular speed and jumps.

    Parameters
    ----------
    bone : str
        The bone whose angular speed is drawn.
    n_samples : int
        Times over one cycle of keys.
    skeleton : Skeleton, optional
        The humanoid's skeleton in its rest pose; default :func:`skinlab.models.humanoid_skeleton`.

    Returns
    -------
    dict
        ``"time"`` (n_samples,), ``"keys"`` (k,) seconds; per curve name ``"slerp"``,
        ``"hermite"``, ``"squad"``: ``"<name>_speed"`` the bone's angular speed (rad/s) and
        ``"<name>_jumps"`` (k - 2, n_moving) the angular-velocity jump at each inner key
        (:func:`~skinlab.core.motion.curves.velocity_jumps`) of the bones the walk turns
        (``"moving"``, their names).
    """
    skeleton = humanoid_skeleton() if skeleton is None else skeleton
    walk = walk_cycle(skeleton)
    keys, rotations = walk.times, walk.rotations
    spline = curves.hermite(walk)
    sampled = {
        "slerp": lambda t: walk.sample(t, loop=False),
        "hermite": lambda t: spline.sample(t, loop=False),
        "squad": lambda t: curves.sample_squad(keys, rotations, t),
    }
    time = np.linspace(keys[0], keys[-1], n_samples)
    index = skeleton.index(bone)
    moving = np.ptp(np.abs(np.sum(rotations * rotations[:1], axis=-1)), axis=0) > 1e-9
    out = {"time": time, "keys": keys, "moving": [n for n, m in zip(skeleton.names, moving) if m]}
    for name, at in sampled.items():
        omega = curves.angular_velocity(at(time)[:, index], time[1] - time[0])
        out[f"{name}_speed"] = np.concatenate([np.linalg.norm(omega, axis=-1), [np.nan]])
        out[f"{name}_jumps"] = curves.velocity_jumps(at, keys)[:, moving]
    return out


@figure(
    "velocity_jumps",
    "The humanoid's walk through the same 8 keys: slerp's angular velocity jumps at every key, "
    "Hermite (Catmull-Rom tangents) and squad are C1",
)
def velocity_jumps(bone: str = "thigh_l"):
    """The angular speed of one bone over the keys (left) and the jump at each key, every moving bone (right).

    Parameters
    ----------
    bone : str
        The bone drawn on the left.

    Returns
    -------
    matplotlib.figure.Figure
    """
    data = velocity_jump_curves(bone)
    fig, (left, right) = new_figure(1, 2, width=8.0, height=3.4)
    styles = {"slerp": (PALETTE["highlight"], "-"), "hermite": (PALETTE["c1"], "--"), "squad": (PALETTE["c2"], "-.")}
    for name, (color, ls) in styles.items():
        left.plot(data["time"], data[f"{name}_speed"], color=color, ls=ls, label=name)
    for key in data["keys"]:
        left.axvline(key, color=PALETTE["light"], lw=1, zorder=0)
    left.set_xlabel("time (s); keys grey")
    left.set_ylabel(f"angular speed of {bone} (rad/s)")
    left.legend(loc="upper right")
    positions = np.arange(len(styles))
    medians = [float(np.median(data[f"{name}_jumps"])) for name in styles]
    highest = [float(np.max(data[f"{name}_jumps"])) for name in styles]
    right.bar(positions, highest, color=[c for c, _ in styles.values()], alpha=0.35, label="largest")
    right.bar(positions, medians, color=[c for c, _ in styles.values()], label="median")
    right.set_yscale("log")
    right.set_xticks(positions, list(styles))
    right.set_ylabel("angular-velocity jump at a key (rad/s)")
    right.legend(loc="upper right")
    return fig


# -------------------------------------------------------------------- foot skate
@functools.lru_cache(maxsize=1)
def humanoid_walks() -> tuple:
    """The CMU walk retargeted onto the humanoid, its :data:`FASTER` copy and their gait spans.

    Computed once (retargeting takes a few seconds) and shared: do not add keys to them.

    Returns
    -------
    tuple
        ``(walk, fast, span, fast_span)``: two :class:`~skinlab.core.animation.SkeletonAnimation`
        for the bones of :func:`skinlab.models.humanoid` and their ``(start, end, cycles)``
        (:func:`~skinlab.core.motion.clip.gait_span`).
    """
    skeleton = humanoid_skeleton()
    rig = sample("cmu_walk", scale=CMU_SCALE)
    t_pose = rig.skeleton.copy()
    rig.animation.apply(t_pose, rig.animation.times[0], loop=False)
    walk = retarget(rig.animation, t_pose, skeleton, CMU_TO_HUMANOID)
    span = gait_span(walk, skeleton, HUMANOID_FEET[0])
    return walk, retimed(walk, FASTER), span, (span[0] / FASTER, span[1] / FASTER, span[2])


def _measured(skeleton, feet, clips: dict, sync: bool, root: bool) -> foot_skate.Skate:
    a, b = clips[root]
    mixer = Mixer(skeleton, phase_sync=sync, root_motion=root)
    mixer.add("from", a)
    mixer.add("to", b, weight=0.0)
    mixer.crossfade("to", FADE[1], start=FADE[0])
    times = np.arange(0.0, MEASURED, 1.0 / 60.0)
    points = foot_skate.foot_points(skeleton.copy(), feet, mixer.apply, times)
    return foot_skate.foot_skate(points, a.height, down=mixer.stance(times))


@functools.lru_cache(maxsize=2)
def foot_skate_table(skeleton=None) -> tuple:
    """Foot skate of a walk-to-faster cross-fade on the humanoid and of Walk to Run on the Fox.

    Each blend starts on the first clip, fades to the second over :data:`FADE` and is measured
    over :data:`MEASURED` seconds at 60 frames per second, with the feet the clips' own
    contacts say should stand (:meth:`~skinlab.core.motion.mixer.Mixer.stance`). The
    humanoid plays the CMU walk retargeted onto it against the same walk :data:`FASTER` times
    faster (the package ships no CMU run: a faster walk stands in), each cut to its two whole
    gait cycles; the Fox plays its own in-place Walk and Run loops, whose root motion comes
    from their planted feet.

    Parameters
    ----------
    skeleton : Skeleton, optional
        The humanoid's skeleton in its rest pose; default :func:`skinlab.models.humanoid_skeleton`.

    Returns
    -------
    tuple of dict
        One row per model and blend of :data:`BLENDS`: ``"model"``, ``"blend"``,
        ``"per_step"`` (body heights), ``"steps"``, ``"slide"`` (the model's units).
    """
    skeleton = humanoid_skeleton() if skeleton is None else skeleton
    walk, fast, span, fast_span = humanoid_walks()
    fox = sample("fox")
    models = {
        "humanoid (CMU walk -> 1.4x)": (skeleton, HUMANOID_FEET, walk, fast, span, fast_span),
        "Fox (Walk -> Run)": (fox.skeleton, FOX_FEET, fox.animations["Walk"], fox.animations["Run"], None, None),
    }
    rows = []
    for model, (character, feet, a, b, span_a, span_b) in models.items():
        clips = {
            root: (
                Clip(a, character, feet, span_a, root_motion=root),
                Clip(b, character, feet, span_b, root_motion=root),
            )
            for root in (False, True)
        }
        for blend, (sync, root) in BLENDS.items():
            skate = _measured(character, feet, clips, sync, root)
            rows.append(
                {"model": model, "blend": blend, "per_step": skate.per_step, "steps": skate.steps, "slide": skate.slide}
            )
    return tuple(rows)


def skate_markdown(rows=None) -> str:
    """:func:`foot_skate_table` as a markdown table (body heights slid per step)."""
    rows = foot_skate_table() if rows is None else rows
    lines = ["| model | blend | foot skate (body heights per step) | steps |", "|---|---|---|---|"]
    lines += [f"| {r['model']} | {r['blend']} | {r['per_step']:.3f} | {r['steps']} |" for r in rows]
    return "\n".join(lines)


@figure(
    "foot_skate_sync",
    "Foot skate of a cross-fade, per step: root motion removes the jump at each loop, then phase sync "
    "halves the humanoid's (the Fox's walk and gallop put their feet down in different orders)",
)
def foot_skate_sync():
    """Bars of :func:`foot_skate_table`, one group per model.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = foot_skate_table()
    models = list(dict.fromkeys(r["model"] for r in rows))
    fig, axes = new_figure(1, len(models), width=8.0, height=3.4)
    colors = [PALETTE["highlight"], PALETTE["c2"], PALETTE["axis"], PALETTE["c1"]]
    for ax, model in zip(np.atleast_1d(axes), models):
        mine = [r for r in rows if r["model"] == model]
        ax.bar(range(len(mine)), [r["per_step"] for r in mine], color=colors[: len(mine)])
        ax.set_xticks(range(len(mine)), [SHORT[r["blend"]] for r in mine], fontsize=7)
        ax.set_title(model, fontsize=9)
        ax.set_ylabel("slide per step (body heights)")
    return fig


# --------------------------------------------------------------------- exercises
def _squad_control_reference(q_before, q, q_after):
    """Shoemake's squad control point at key ``q`` between its neighbours (w-first unit quaternions, (4,)).

    ``s = q exp(-(log(q^* q_after) + log(q^* q_before)) / 4)``, with ``log`` of a unit
    quaternion ``(cos a, sin a n) = (0, a n)`` and ``exp`` its inverse; the neighbours are first
    put in ``q``'s hemisphere.
    """
    q_before = q_before if q_before @ q >= 0 else -q_before
    q_after = q_after if q_after @ q >= 0 else -q_after

    def log(p):
        half = math.atan2(float(np.linalg.norm(p[1:])), float(p[0]))
        length = float(np.linalg.norm(p[1:]))
        return p[1:] * (half / length if length > 1e-12 else 1.0)

    def exp(v):
        angle = float(np.linalg.norm(v))
        scale = math.sin(angle) / angle if angle > 1e-12 else 1.0
        return np.concatenate([[math.cos(angle)], v * scale])

    inverse = quat.conjugate(q)
    tangent = log(quat.multiply(inverse, q_after)) + log(quat.multiply(inverse, q_before))
    return quat.multiply(q, exp(-tangent / 4.0))


def _near(rng, q, spread=0.8):
    return quat.multiply(quat.from_axis_angle(rng.normal(size=3), float(rng.uniform(0.05, spread))), q)


@exercise(
    "squad_control",
    "11",
    "Shoemake's squad control point at a key from its two neighbours",
    _squad_control_reference,
    forbidden=(curves.squad_controls, curves.sample_squad, curves.log, curves.exp),
    allowed=("skinlab.core.quaternion.multiply", "skinlab.core.quaternion.conjugate"),  # as the text says
)
def check_squad_control(squad_control, n_cases: int = 20, seed: int = 111, verbose: bool = True) -> bool:
    """Check ``squad_control(q_before, q, q_after) -> s`` (w-first unit quaternions, shape (4,)).

    Parameters
    ----------
    squad_control : callable
        Your function.
    n_cases : int
        Number of cases (the first few are fixed).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    z = quat.from_axis_angle([0, 0, 1], 0.6)
    fixed = [(quat.identity(), z, quat.multiply(z, z)), (quat.identity(), z, -quat.identity())]

    def random_case(rng):
        q = random_unit_quaternion(rng)
        return _near(rng, q), q, -_near(rng, q) if rng.uniform() < 0.3 else _near(rng, q)

    def on_the_line(args, expected, got):
        q_before, q, q_after = args
        if same_rotations(got, q):
            return "on a straight run of keys s is q itself; here the neighbours turn, so s leans away from q"
        return None

    def halved(args, expected, got):
        q_before, q, q_after = args
        inverse = quat.conjugate(q)
        tangent = curves.log(quat.multiply(inverse, q_after)) + curves.log(quat.multiply(inverse, q_before))
        if same_rotations(got, quat.multiply(q, curves.exp(-tangent / 2.0))):
            return "check the factor: Shoemake's control point divides the sum of the two logs by 4, not 2"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "squad_control",
        squad_control,
        cases,
        _squad_control_reference,
        ("q_before", "q", "q_after"),
        (on_the_line, halved),
        verbose,
        same=same_rotations,
    )


def _crossfade_weights_reference(t, start, duration, weights, to):
    """The clips' weights at time ``t`` of a cross-fade from ``weights`` (at ``start``) to clip ``to`` alone.

    Smoothstep ``s = 3u^2 - 2u^3`` with ``u = (t - start) / duration`` clamped to [0, 1]:
    ``(1 - s) weights + s e_to``, normalized to sum 1.
    """
    u = min(max((t - start) / duration, 0.0), 1.0)
    s = u * u * (3.0 - 2.0 * u)
    target = np.zeros(len(weights))
    target[to] = 1.0
    mixed = (1.0 - s) * np.asarray(weights, dtype=float) + s * target
    return mixed / mixed.sum()


@exercise(
    "crossfade_weights",
    "11",
    "the clips' weights at a time of a smoothstep cross-fade to one clip",
    _crossfade_weights_reference,
    forbidden=(crossfade_weight, Mixer.crossfade, Mixer.weights),
)
def check_crossfade_weights(crossfade_weights, n_cases: int = 20, seed: int = 112, verbose: bool = True) -> bool:
    """Check ``crossfade_weights(t, start, duration, weights, to) -> (m,)``.

    Parameters
    ----------
    crossfade_weights : callable
        Your function: a time, the fade's start and duration (s), the m clips' weights at the
        start, the index of the clip faded to; the m weights at ``t`` (summing to 1) out.
    n_cases, seed, verbose
        As in :func:`check_squad_control`.

    Returns
    -------
    bool
    """
    fixed = [
        (1.5, 1.0, 1.0, np.array([1.0, 0.0]), 1),
        (0.5, 1.0, 1.0, np.array([1.0, 0.0]), 1),
        (3.0, 1.0, 1.0, np.array([0.5, 0.5, 0.0]), 2),
        (1.25, 1.0, 1.0, np.array([0.2, 0.3, 0.5]), 0),
    ]

    def random_case(rng):
        m = int(rng.integers(2, 5))
        weights = rng.uniform(0.0, 1.0, m)
        return (
            float(rng.uniform(0, 4)),
            float(rng.uniform(0, 2)),
            float(rng.uniform(0.2, 2)),
            weights,
            int(rng.integers(m)),
        )

    def linear(args, expected, got):
        t, start, duration, weights, to = args
        u = min(max((t - start) / duration, 0.0), 1.0)
        target = np.eye(len(weights))[to]
        mixed = (1 - u) * weights + u * target
        if np.allclose(got, mixed / mixed.sum()):
            return "that is a linear fade; a smoothstep 3u² - 2u³ starts and ends with zero slope"
        return None

    def unnormalized(args, expected, got):
        return "the weights should sum to 1" if abs(float(np.sum(got)) - 1.0) > 1e-9 else None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "crossfade_weights",
        crossfade_weights,
        cases,
        _crossfade_weights_reference,
        ("t", "start", "duration", "weights", "to"),
        (linear, unnormalized),
        verbose,
    )


def _additive_pose_reference(base, clip_pose, reference, weight):
    """An additive layer on a pose, per bone: ``base * (reference^* clip_pose)^weight``.

    All (n, 4) w-first unit quaternions; the power of the delta ``d = (cos a, sin a n)`` is
    ``(cos(weight a), sin(weight a) n)`` on its short side (``d`` made ``w >= 0`` first).
    """
    out = np.empty_like(base)
    for i in range(len(base)):
        delta = quat.multiply(quat.conjugate(reference[i]), clip_pose[i])
        delta = delta if delta[0] >= 0 else -delta
        length = float(np.linalg.norm(delta[1:]))
        half = math.atan2(length, float(delta[0]))
        axis = delta[1:] / length if length > 1e-12 else np.zeros(3)
        power = np.concatenate([[math.cos(weight * half)], math.sin(weight * half) * axis])
        out[i] = quat.multiply(base[i], power)
    return out


@exercise(
    "additive_pose",
    "11",
    "an additive layer: a clip's delta from its reference pose, applied to a pose with a weight",
    _additive_pose_reference,
    forbidden=(quat.slerp, quat.nlerp, curves.log, curves.exp, Clip.additive, Mixer.sample),
    allowed=("skinlab.core.quaternion.multiply", "skinlab.core.quaternion.conjugate"),  # as the text says
)
def check_additive_pose(additive_pose, n_cases: int = 15, seed: int = 113, verbose: bool = True) -> bool:
    """Check ``additive_pose(base, clip_pose, reference, weight) -> (n, 4)``.

    Parameters
    ----------
    additive_pose : callable
        Your function: the base pose, the layer clip's pose and its reference pose, each (n, 4)
        w-first unit quaternions per bone, and a weight in [0, 1]; the layered pose (n, 4) out.
    n_cases, seed, verbose
        As in :func:`check_squad_control`.

    Returns
    -------
    bool
    """

    def poses(rng, n):
        return np.array([random_unit_quaternion(rng) for _ in range(n)])

    rng0 = np.random.default_rng(seed + 1000)
    base, reference = poses(rng0, 3), poses(rng0, 3)
    fixed = [(base, reference, reference, 1.0), (base, poses(rng0, 3), reference, 1.0), (base, base, reference, 0.0)]

    def random_case(rng):
        n = int(rng.integers(1, 5))
        return poses(rng, n), poses(rng, n), poses(rng, n), float(rng.uniform(0, 1))

    def wrong_order(args, expected, got):
        base, clip_pose, reference, weight = args
        swapped = [
            quat.multiply(quat.multiply(clip_pose[i], quat.conjugate(reference[i])), base[i]) for i in range(len(base))
        ]
        if weight == 1.0 and same_rotations(got, np.array(swapped)):
            return (
                "the delta is reference^* clip_pose (the reference undone first), applied after the base: base * delta"
            )
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run(
        "additive_pose",
        additive_pose,
        cases,
        _additive_pose_reference,
        ("base", "clip_pose", "reference", "weight"),
        (wrong_order,),
        verbose,
        same=same_rotations,
    )


def _phase_time_reference(t_a, a, b):
    """The time in clip b at the gait phase clip a is at at time ``t_a``.

    Each clip is ``(start, length, cycles)``: its loop starts at the footfall ``start``
    (seconds) and holds ``cycles`` gait cycles in ``length`` seconds. The phase of a is
    ``((t_a - start_a) / length_a mod 1) * cycles_a`` cycles; b is at the same point of
    its cycle: ``start_b + ((phase mod 1) / cycles_b) * length_b``, wrapped into
    ``[start_b, start_b + length_b)``.
    """
    start_a, length_a, cycles_a = a
    start_b, length_b, cycles_b = b
    phase = ((t_a - start_a) / length_a) % 1.0 * cycles_a
    return start_b + (phase % 1.0) / cycles_b * length_b


@exercise(
    "phase_time",
    "11",
    "map a time of one clip to the time of another at the same gait phase",
    _phase_time_reference,
    forbidden=(Clip.time_at_phase, Mixer.phase),
)
def check_phase_time(phase_time, n_cases: int = 20, seed: int = 114, verbose: bool = True) -> bool:
    """Check ``phase_time(t_a, a, b) -> t_b`` with each clip given as ``(start, length, cycles)``.

    Parameters
    ----------
    phase_time : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_squad_control`.

    Returns
    -------
    bool
    """
    fixed = [
        (0.55, (0.0, 1.1, 1), (0.0, 0.8, 1)),
        (1.0, (0.25, 1.0, 1), (0.1, 0.5, 1)),
        (2.7, (0.3, 2.2, 2), (0.2, 0.7, 1)),
        (0.2, (0.3, 1.0, 1), (0.0, 2.0, 2)),
    ]

    def random_case(rng):
        a = (float(rng.uniform(0, 1)), float(rng.uniform(0.5, 2.5)), int(rng.integers(1, 3)))
        b = (float(rng.uniform(0, 1)), float(rng.uniform(0.5, 2.5)), int(rng.integers(1, 3)))
        return float(rng.uniform(0, 6)), a, b

    def same_fraction(args, expected, got):
        t_a, (start_a, length_a, _), (start_b, length_b, _) = args
        if abs(got - (start_b + ((t_a - start_a) / length_a) % 1.0 * length_b)) < 1e-9:
            return "that maps the fraction of the whole loop; a loop of 2 cycles maps each cycle onto b's cycle"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run("phase_time", phase_time, cases, _phase_time_reference, ("t_a", "a", "b"), (same_fraction,), verbose)
