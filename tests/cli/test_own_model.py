"""``skinlab render`` and ``convert`` with your own model: sample names, any file, OBJ with --skeleton,
--weights on a file model, and bones paired by loose names or a shipped map."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

import skinlab
from skinlab import models
from skinlab.cli import main
from skinlab.core.mesh import Mesh
from skinlab.models.bone_maps import MIXAMO_TO_HUMANOID
from skinlab.models.samples import sample_path


def _render(tmp_path, *arguments, name="out.png") -> np.ndarray:
    path = tmp_path / name
    assert main(["render", *arguments, "--size", "64x64", "--out", str(path)]) == 0
    return np.asarray(Image.open(path)).astype(int)


def _silhouette(image: np.ndarray) -> np.ndarray:
    return np.abs(image[..., :3] - image[0, 0, :3]).sum(axis=-1) > 30


def _differing(a: np.ndarray, b: np.ndarray) -> int:
    """Pixels whose colours differ clearly (more than rounding of the 9 digits files keep moves an edge)."""
    return int(np.count_nonzero(np.abs(a - b)[..., :3].sum(axis=-1) > 30))


def test_a_sample_name_is_its_file(tmp_path, capsys):
    by_name = _render(tmp_path, "--model", "fox", "--animation", "Walk", "--time", "0.4", name="a.png")
    by_file = _render(tmp_path, "--model", str(sample_path("fox")), "--animation", "Walk", "--time", "0.4")
    np.testing.assert_array_equal(by_name, by_file)
    clip = _silhouette(_render(tmp_path, "--model", "cmu_walk", "--time", "1.0", name="c.png"))
    rows, _ = np.nonzero(clip)
    assert rows.max() - rows.min() > 0.6 * 64  # the clip's skeleton, upright and framed
    capsys.readouterr()


def test_an_obj_mesh_with_a_skeleton_file_renders_as_the_built_in_model(tmp_path, capsys):
    mesh, skeleton = models.helix()
    skinlab.save(tmp_path / "helix.obj", mesh)
    skinlab.save(tmp_path / "bones.json", skeleton)
    posed = skeleton.copy()
    skinlab.helix_twist(skeleton).apply(posed, 0.4)
    skinlab.save(tmp_path / "pose.json", posed)
    pose = ("--pose", str(tmp_path / "pose.json"), "--color", "weight:bone3")
    built_in = _render(tmp_path, "--model", "helix", *pose, name="a.png")
    own = _render(tmp_path, "--model", str(tmp_path / "helix.obj"), "--skeleton", str(tmp_path / "bones.json"), *pose)
    assert _silhouette(built_in).sum() > 300
    assert _differing(own, built_in) <= 4  # the same picture, but for an edge pixel or two
    capsys.readouterr()


def test_an_obj_mesh_with_a_bvh_skeleton_plays_its_motion(tmp_path, capsys):
    mesh, skeleton = models.tube()
    skinlab.save(tmp_path / "tube.obj", mesh)
    skinlab.save(tmp_path / "twist.bvh", (skeleton, skinlab.helix_twist(skeleton)))
    obj = ("--model", str(tmp_path / "tube.obj"), "--skeleton", str(tmp_path / "twist.bvh"), "--color", "weight:bone1")
    built_in = _render(tmp_path, "--model", "tube", "--animation", "twist", "--time", "0.5", *obj[4:], name="a.png")
    played = _render(tmp_path, *obj, "--time", "0.5", name="b.png")
    rest = _render(tmp_path, *obj, name="c.png")
    assert _differing(played, built_in) <= 4
    assert _differing(played, rest) > 50  # the twist shows
    capsys.readouterr()


def test_weights_rebind_a_file_model(tmp_path, capsys):
    rig = skinlab.sample("fox")
    rest = rig.skeleton.forward_kinematics()
    mesh = Mesh(skinlab.skin(rig.binding, rest, normals=False), rig.mesh.triangles)
    rebound = skinlab.bind(mesh, rig.skeleton, method="distance")
    skinlab.save(tmp_path / "rebound.glb", skinlab.Rig(mesh, rig.skeleton, rebound))
    color = ("--color", "weight:b_Spine02_03")
    own = _render(tmp_path, "--model", "fox", *color, name="own.png")
    cli = _render(tmp_path, "--model", "fox", "--weights", "distance", *color, name="cli.png")
    python = _render(tmp_path, "--model", str(tmp_path / "rebound.glb"), *color, name="python.png")
    assert _differing(cli, python) <= 4  # the CLI's rebinding is skinlab.bind's at the rest pose
    assert _differing(cli, own) > 30  # and not the file's weights
    capsys.readouterr()


def _renamed_bvh(tmp_path, model, rename) -> str:
    """A clip of ``model`` (tube: a twist, humanoid: a walk) as BVH with every joint renamed by ``rename(name)``."""
    if model == "tube":
        _, skeleton = models.tube()
        animation = skinlab.helix_twist(skeleton)
    else:
        _, skeleton = models.humanoid(600)
        animation = models.walk_cycle(skeleton)
    path = skinlab.save(tmp_path / "clip.bvh", (skeleton, animation))
    text = re.sub(r"^(\s*(?:ROOT|JOINT)\s+)(\S+)", lambda m: m[1] + rename(m[2]), path.read_text(), flags=re.M)
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    "model, rename, paired",
    [
        ("tube", lambda n: "Armature|" + n.upper().replace("BONE", "Bone_0"), "2 of 2 bones paired by name"),
        (
            "humanoid",
            lambda n: "mixamorig:" + {t: s for s, t in MIXAMO_TO_HUMANOID.items()}.get(n, n),
            "41 of 43 bones paired by the mixamo map",
        ),
    ],
    ids=["loose names", "mixamo"],
)
def test_convert_pairs_bones_by_loose_names_or_a_shipped_map(tmp_path, capsys, model, rename, paired):
    clip = _renamed_bvh(tmp_path, model, rename)
    out = tmp_path / "moved.glb"
    vertices = ["--vertices", "600"] if model == "humanoid" else []
    assert main(["convert", clip, str(out), "--model", model, *vertices]) == 0
    assert paired in capsys.readouterr().err
    assert skinlab.load(out).animations["clip"].n_keys > 5


def test_convert_a_cmu_sample_onto_the_humanoid_with_the_cmu_map(tmp_path, capsys):
    out = tmp_path / "walk.glb"
    assert main(["convert", "cmu_01_02", str(out), "--model", "humanoid", "--vertices", "600"]) == 0
    assert "21 of 31 bones paired by the cmu map" in capsys.readouterr().err
    assert skinlab.load(out).skeleton.n_bones == 43


def test_convert_lists_both_bone_sets_when_nothing_pairs(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["convert", "cmu_01_02", str(tmp_path / "x.glb"), "--model", "fox"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    motion, model = sample_path("cmu_01_02"), skinlab.sample("fox").skeleton
    assert "the motion has 31 bones: " + ", ".join(skinlab.load(motion).skeleton.names) in err
    assert f"the model has 24 bones: {', '.join(model.names)}" in err
