"""The course's figures and exercises, listed explicitly.

:data:`FIGURE_FUNCTIONS` and :data:`EXERCISE_CHECKERS` are written out by hand; importing a
chapter module adds nothing to them. :data:`FIGURES` and :data:`EXERCISES` index the same
entries by name (from the :class:`~skinlab.course._style.FigureSpec` and
:class:`~skinlab.course._checking.Exercise` their decorators attach). ``skinlab figures`` and
:func:`export_all` draw the figures in the order of :data:`FIGURE_FUNCTIONS`.

A new figure or exercise is decorated in its chapter module and added here. The registry
hands out no answers: the references stay with their checkers (``_reference`` is for the
tests).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from skinlab.course import (
    artifacts,
    beyond_lbs,
    binding_weights,
    blending,
    bone_chains,
    complex_numbers,
    gallery,
    inverse_kinematics,
    keyframes,
    quaternions,
    real_rigs,
    shader,
    speed,
    start,
)
from skinlab.course._checking import Exercise
from skinlab.course._style import FigureSpec, export
from skinlab.render.images import FIGURE_FORMATS

__all__ = ["FIGURE_FUNCTIONS", "EXERCISE_CHECKERS", "FIGURES", "EXERCISES", "exercise_table", "export_all"]

FIGURE_FUNCTIONS = (
    complex_numbers.complex_plane,
    complex_numbers.rotation_2d,
    complex_numbers.composition_2d,
    quaternions.quaternion_rotation_3d,
    quaternions.quaternion_drift,
    quaternions.sandwich_half_angle,
    quaternions.double_cover,
    quaternions.slerp_stereographic,
    quaternions.gimbal_lock,
    bone_chains.chain_2d,
    bone_chains.relative_angles_2d,
    bone_chains.skeleton_3d,
    bone_chains.relative_angles_3d,
    binding_weights.influence_zones,
    binding_weights.falloff_exponents,
    shader.bones_per_vertex,
    binding_weights.leg_crosstalk,
    binding_weights.binding_methods,
    binding_weights.weight_leakage,
    artifacts.lbs_vs_dqs,
    gallery.humanoid_bound,
    gallery.humanoid_posing,
    gallery.pose_walk,
    gallery.pose_wave,
    gallery.pose_cheer,
    gallery.pose_squat,
    gallery.pose_reach,
    gallery.pose_kick,
    gallery.pose_side_bend,
    gallery.helix_animation,
    artifacts.artifact_sweeps_tube,
    artifacts.artifact_sweeps_arm,
    artifacts.blend_collapse,
    artifacts.helper_joint,
    keyframes.interpolation_angle,
    speed.speed_plot,
    inverse_kinematics.ik_two_bone,
    inverse_kinematics.ik_ccd_steps,
    inverse_kinematics.ik_fabrik_steps,
    inverse_kinematics.ik_knee_limits,
    real_rigs.rig_skeletons,
    blending.velocity_jumps,
    blending.foot_skate_sync,
    beyond_lbs.deformer_measures,
)
"""Every course figure, in the order ``skinlab figures`` lists and draws them (the order of the
first edition's list: by notebook, with the thesis figures 8 and 11-22 where they were first
drawn)."""

EXERCISE_CHECKERS = (
    start.check_radians,
    start.check_normalize,
    complex_numbers.check_complex_product,
    complex_numbers.check_rotate_polygon,
    complex_numbers.check_product_angle,
    quaternions.check_quaternion_product,
    quaternions.check_rotate_vector,
    quaternions.check_rotation_angle,
    bone_chains.check_animation_bandwidth,
    bone_chains.check_chain_points_2d,
    bone_chains.check_tail_position,
    bone_chains.check_tree_tails,
    binding_weights.check_point_segment_distance,
    binding_weights.check_binding_weights,
    binding_weights.check_nearest_bones,
    binding_weights.check_cotangent_weight,
    binding_weights.check_heat_jacobi_step,
    binding_weights.check_winning_bone,
    shader.check_pack_bone_uniforms,
    shader.check_skin_vertex,
    shader.check_rotate_vector_glsl,
    keyframes.check_key_segment,
    keyframes.check_slerp,
    keyframes.check_slerp_midpoint,
    artifacts.check_lbs_twist_point,
    artifacts.check_split_twist,
    artifacts.check_align_hemisphere,
    artifacts.check_dqs_blend,
    speed.check_fit_line,
    speed.check_max_vertices,
    speed.check_larger_frame_ms,
    speed.check_work_groups,
    speed.check_crowd_row,
    speed.check_morph_texel,
    inverse_kinematics.check_knee_angle,
    inverse_kinematics.check_ccd_step,
    real_rigs.check_joint_matrix,
    real_rigs.check_decode_accessor,
    blending.check_squad_control,
    blending.check_crossfade_weights,
    blending.check_additive_pose,
    blending.check_phase_time,
    beyond_lbs.check_rbf_weights,
    beyond_lbs.check_smooth_step,
    beyond_lbs.check_skinned_normal,
)
"""Every exercise checker, in notebook order (the order the notebooks pose them)."""


def _by_name(functions, attribute: str) -> dict:
    entries = {}
    for function in functions:
        entry = getattr(function, attribute)
        if entry.name in entries:
            raise ValueError(f"{attribute}: two entries are called {entry.name!r}")
        entries[entry.name] = entry
    return entries


FIGURES: dict[str, FigureSpec] = _by_name(FIGURE_FUNCTIONS, "figure_spec")
"""Name -> :class:`~skinlab.course._style.FigureSpec`, in the order of :data:`FIGURE_FUNCTIONS`."""

EXERCISES: dict[str, Exercise] = _by_name(EXERCISE_CHECKERS, "exercise")
"""Name -> :class:`~skinlab.course._checking.Exercise`, in the order of :data:`EXERCISE_CHECKERS`."""


def exercise_table() -> str:
    """Every exercise as a markdown table: notebook, exercise, kind and task, in :data:`EXERCISES` order.

    Notebook 00 and the README carry this table verbatim (a test compares them).
    """
    rows = ["| notebook | exercise | kind | task |", "|---|---|---|---|"]
    rows += [f"| {e.notebook} | `{e.name}` | {e.kind} | {e.task} |" for e in EXERCISES.values()]
    return "\n".join(rows)


def _reference(name: str) -> Callable:
    """The reference solution of exercise ``name``, for the tests only (the notebooks never get one)."""
    try:
        return EXERCISES[name].reference
    except KeyError:
        raise KeyError(f"name: no exercise called {name!r}; exercises are {list(EXERCISES)}") from None


def export_all(folder, names=None, formats=FIGURE_FORMATS, dpi: int = 150) -> dict[str, list[Path]]:
    """Draw figures with their default arguments and export each to ``folder``.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder (created if missing); files are ``folder/<name>.<format>``.
    names : iterable of str, optional
        Figure names; default all of :data:`FIGURES`.
    formats, dpi
        As in :func:`skinlab.course._style.export`.

    Returns
    -------
    dict
        name -> list of written paths.

    Raises
    ------
    KeyError
        A name is not in :data:`FIGURES`.
    """
    names = list(FIGURES) if names is None else list(names)
    missing = [n for n in names if n not in FIGURES]
    if missing:
        raise KeyError(f"names: no figures called {missing}; the figures are {list(FIGURES)}")
    folder = Path(folder)
    return {name: export(FIGURES[name].function(), folder / name, formats, dpi) for name in names}
