"""save_gltf: what it writes passes the Khronos validator and loads back to the same skinned positions."""

import json
import shutil
import subprocess
from pathlib import Path

import gltf_reference as reference
import numpy as np
import pytest

import skinlab
from skinlab.formats.gltf import load_gltf, save_gltf

ROOT = Path(__file__).resolve().parents[2]
VALIDATOR = ROOT / "tools" / "gltf-validator"
DATA = Path(skinlab.__file__).parent / "models" / "data"


def validate(path):
    """The Khronos validator's report on ``path`` (installed by `npm ci` in tools/gltf-validator)."""
    node = shutil.which("node")
    if node is None or not (VALIDATOR / "node_modules" / "gltf-validator").is_dir():
        pytest.fail("the glTF validator is not installed: run `npm ci --prefix tools/gltf-validator` (make test does)")
    result = subprocess.run(
        [node, str(VALIDATOR / "validate.js"), str(path)], capture_output=True, text=True, timeout=120, check=True
    )
    return json.loads(result.stdout)["issues"]


@pytest.fixture(scope="module")
def humanoid():
    mesh, skeleton = skinlab.models.humanoid(target_vertices=3000)
    binding = skinlab.bind(mesh, skeleton)
    return mesh, skeleton, binding, {"walk": skinlab.walk_cycle(skeleton), "wave": skinlab.wave(skeleton)}


def _skinned(binding, skeleton, animation=None, t=0.0, loop=False):
    skeleton = skeleton.copy()
    if animation is not None:
        animation.apply(skeleton, t, loop=loop)
    return skinlab.skin(binding, skeleton.forward_kinematics())[0]


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_a_posed_and_animated_humanoid_is_valid_and_loads_back(tmp_path, humanoid, suffix):
    mesh, skeleton, binding, animations = humanoid
    posed = skeleton.copy()
    posed.set_rotation("forearm_l", skinlab.quaternion.from_axis_angle([1, 0, 0], 0.8))
    path = save_gltf(tmp_path / f"humanoid{suffix}", mesh, posed, binding, animations)
    issues = validate(path)
    assert (issues["numErrors"], issues["numWarnings"], issues["messages"]) == (0, 0, [])
    rig = load_gltf(path)
    assert rig.skeleton.names == skeleton.names
    np.testing.assert_allclose(_skinned(rig.binding, rig.skeleton), _skinned(binding, posed), atol=1e-6)
    np.testing.assert_allclose(reference.skinned_positions(path), _skinned(binding, posed), atol=1e-6)
    for name, animation in animations.items():
        for t in np.linspace(0.0, animation.times[-1], 7):
            expected = _skinned(binding, skeleton, animation, t)
            np.testing.assert_allclose(
                _skinned(rig.binding, rig.skeleton, rig.animations[name], t), expected, atol=1e-6
            )


def test_a_looping_animation_closes_its_cycle_with_the_first_key(tmp_path, humanoid):
    mesh, skeleton, binding, animations = humanoid
    walk = animations["walk"]
    rig = load_gltf(save_gltf(tmp_path / "walk.glb", mesh, skeleton, binding, {"walk": walk}))
    loaded = rig.animations["walk"]
    np.testing.assert_allclose(loaded.times[-1], walk.times[-1] + walk.loop_gap, rtol=1e-7)
    middle = walk.times[-1] + walk.loop_gap / 2
    np.testing.assert_allclose(
        _skinned(rig.binding, rig.skeleton, loaded, middle),
        _skinned(binding, skeleton, walk, middle, loop=True),
        atol=1e-6,
    )


@pytest.mark.parametrize("name", ["Fox.gltf", "RiggedSimple.gltf", "SimpleSkin.gltf"])
def test_imported_rigs_are_written_back_validly(tmp_path, name):
    rig = load_gltf(DATA / name)
    path = save_gltf(tmp_path / "again.glb", rig.mesh, rig.skeleton, rig.binding, rig.animations)
    issues = validate(path)
    assert (issues["numErrors"], issues["numWarnings"], issues["messages"]) == (0, 0, [])
    again = load_gltf(path)
    size = np.ptp(rig.mesh.positions, axis=0).max()
    for animation_name, animation in rig.animations.items():
        for t in np.linspace(animation.times[0], animation.times[-1], 5):
            first = _skinned(rig.binding, rig.skeleton, animation, t)
            second = _skinned(again.binding, again.skeleton, again.animations[animation_name], t)
            np.testing.assert_allclose(second, first, atol=1e-6 * size)


def test_bad_arguments(tmp_path, humanoid):
    mesh, skeleton, binding, animations = humanoid
    with pytest.raises(TypeError, match="skeleton"):
        save_gltf(tmp_path / "x.gltf", mesh, binding, binding)
    with pytest.raises(TypeError, match="animations"):
        save_gltf(tmp_path / "x.gltf", mesh, skeleton, binding, [animations["walk"]])
    other = skeleton.copy()
    other.remove_bone(other.names[-1])
    with pytest.raises(ValueError, match="skeleton: its bones differ from the binding's"):
        save_gltf(tmp_path / "x.gltf", mesh, other, binding)
    assert not (tmp_path / "x.gltf").exists()
