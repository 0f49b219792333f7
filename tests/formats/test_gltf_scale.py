"""A leaf joint with a non-uniform static scale and the file's own inverse bind matrices.

Exporters write such files when a joint (a muscle, an eye) is scaled after binding: the inverse
bind matrices are those of the unscaled joints, so the specification's
``jointMatrix = globalTransform(joint) * inverseBindMatrix`` stretches the leaf's vertices. The
expected positions are that formula, with the node transforms composed here in numpy.
"""

import gltf_build as build
import numpy as np
import pytest

import skinlab
from skinlab.formats.gltf import load_gltf

SCALE = np.array([1.6, 0.5, 1.2])
ANGLES = {0.0: 0.0, 1.0: 0.9}  # the middle joint's turn about z at each key


def _turn(angle):
    """A rotation about z by ``angle``: its glTF quaternion (x, y, z, w) and its matrix."""
    c, s = np.cos(angle), np.sin(angle)
    return [0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)], np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _trs(translation, rotation=None, scale=(1.0, 1.0, 1.0)):
    m = np.eye(4)
    m[:3, :3] = (np.eye(3) if rotation is None else rotation) @ np.diag(scale)
    m[:3, 3] = translation
    return m


def _file(tmp_path):
    """root (origin) -> mid (0, 1, 0) -> leaf (0, 1, 0), the leaf scaled by SCALE; a strip from y = 0 to 3."""
    g = build.Gltf()
    g.node(name="root", children=[1])
    g.node(name="mid", translation=[0.0, 1.0, 0.0], children=[2])
    g.node(name="leaf", translation=[0.0, 1.0, 0.0], scale=SCALE.tolist())
    positions, triangles = build.strip(rows=7, y1=3.0)
    y = positions[:, 1]
    weights = np.stack([np.clip(1 - y, 0, 1), np.clip(1 - abs(y - 1.5), 0, 1), np.clip(y - 2, 0, 1)], axis=1)
    weights[:, 1] += 1 - weights.sum(axis=1)
    joints = np.tile([0, 1, 2, 0], (len(positions), 1))
    g.mesh([build.skinned_primitive(g, positions, triangles, joints, np.c_[weights, np.zeros(len(y))])])
    g.node(name="strip", mesh=0, skin=0)
    bind = [_trs([0, 0, 0]), _trs([0, 1, 0]), _trs([0, 2, 0])]  # the joints' world matrices before the scale
    inverse_binds = np.linalg.inv(bind)
    g.doc["skins"] = [
        {"joints": [0, 1, 2], "inverseBindMatrices": g.accessor(inverse_binds.transpose(0, 2, 1).reshape(3, 16))}
    ]
    quaternions = [_turn(a)[0] for a in ANGLES.values()]
    g.doc["animations"] = [
        {
            "name": "turn",
            "samplers": [
                {"input": g.accessor(np.array(list(ANGLES))[:, None], bounds=True), "output": g.accessor(quaternions)}
            ],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}],
        }
    ]
    g.doc["scenes"][0]["nodes"] = [0, 3]
    return g.write(tmp_path / "leaf_scale.gltf"), positions, joints, np.c_[weights, np.zeros(len(y))], inverse_binds


def _spec_positions(positions, joints, weights, inverse_binds, angle):
    """``Σ_k w_k globalTransform(joint_k) inverseBind_k v`` with the middle joint turned by ``angle``."""
    root = _trs([0, 0, 0])
    mid = root @ _trs([0, 1, 0], _turn(angle)[1])
    leaf = mid @ _trs([0, 1, 0], scale=SCALE)
    joint_matrices = np.array([root, mid, leaf]) @ inverse_binds
    homogeneous = np.c_[positions, np.ones(len(positions))]
    out = np.zeros_like(positions)
    for v, p in enumerate(homogeneous):
        for j, w in zip(joints[v], weights[v]):
            out[v] += w * (joint_matrices[j] @ p)[:3]
    return out


def test_a_scaled_leaf_joint_with_its_own_inverse_binds_skins_as_the_specification_says(tmp_path):
    path, positions, joints, weights, inverse_binds = _file(tmp_path)
    rig = load_gltf(path)
    for u in (0.0, 0.3, 1.0):
        skeleton = rig.skeleton.copy()
        rig.animations["turn"].apply(skeleton, u, loop=False)
        pose = skeleton.forward_kinematics()
        expected = _spec_positions(positions, joints, weights, inverse_binds, 0.9 * u)  # LINEAR about one axis
        for method in ("lbs", "palette"):
            skinned = skinlab.skin(rig.binding, pose, method=method)[0]
            np.testing.assert_allclose(skinned, expected, atol=1e-6)  # (the file holds float32)
    tip = positions[:, 1] == 3.0  # the leaf's own vertices, stretched by its scale at rest
    np.testing.assert_allclose(
        skinlab.skin(rig.binding, rig.skeleton.forward_kinematics())[0][tip][:, 0], positions[tip][:, 0] * SCALE[0]
    )
    with pytest.raises(ValueError, match="cannot represent; use method="):  # rigid-only methods say so
        skinlab.skin(rig.binding, rig.skeleton.forward_kinematics(), method="dqs")
