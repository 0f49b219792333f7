"""Points per exercise, by difficulty: 1 a line or two, 2 a formula to assemble, 3 an algorithm or a subtle case.

:data:`POINTS` is keyed by exercise name (:data:`skinlab.course.registry.EXERCISES`); a test
checks that every exercise has an entry and no entry lacks an exercise. ``skinlab grade`` gives
an exercise its points times the fraction of hidden cases the answer passes.
"""

POINTS = {
    "radians": 1,
    "normalize": 1,
    "complex_product": 1,
    "rotate_polygon": 2,
    "product_angle": 1,
    "quaternion_product": 2,
    "rotate_vector": 2,
    "rotation_angle": 2,
    "animation_bandwidth": 1,
    "chain_points_2d": 2,
    "tail_position": 2,
    "tree_tails": 3,
    "point_segment_distance": 2,
    "binding_weights": 1,
    "nearest_bones": 1,
    "cotangent_weight": 2,
    "heat_jacobi_step": 3,
    "winning_bone": 1,
    "pack_bone_uniforms": 2,
    "skin_vertex": 2,
    "rotate_vector_glsl": 3,
    "key_segment": 2,
    "slerp": 3,
    "slerp_midpoint": 1,
    "lbs_twist_point": 2,
    "split_twist": 1,
    "align_hemisphere": 1,
    "dqs_blend": 3,
    "fit_line": 2,
    "max_vertices": 1,
    "larger_frame_ms": 1,
    "work_groups": 1,
    "crowd_row": 1,
    "morph_texel": 2,
    "knee_angle": 2,
    "ccd_step": 3,
    "joint_matrix": 1,
    "decode_accessor": 3,
    "rbf_weights": 2,
    "smooth_step": 2,
    "skinned_normal": 2,
}
"""Exercise name -> points (1, 2 or 3)."""
