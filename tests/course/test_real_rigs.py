"""Notebook 10's chapter module: the camera that follows a retargeted walk."""

from types import SimpleNamespace

import numpy as np
import pytest

import skinlab
from skinlab.course import real_rigs
from skinlab.models.samples import CMU_TO_HUMANOID


@pytest.fixture(scope="module")
def walk_on_humanoid():
    mesh, humanoid = skinlab.models.humanoid(2000)
    rig = skinlab.models.sample("cmu_walk")
    source, walk = rig.skeleton, rig.animation
    t_pose = source.copy()
    walk.apply(t_pose, walk.times[0], loop=False)
    return skinlab.bind(mesh, humanoid), humanoid, skinlab.retarget(walk, t_pose, humanoid, CMU_TO_HUMANOID)


def test_the_path_camera_keeps_the_skinned_body_in_the_image_all_the_way(walk_on_humanoid):
    binding, humanoid, moved = walk_on_humanoid
    image = SimpleNamespace(width=480, height=240)  # path_camera reads the image size only
    times = moved.times[1::3]
    camera = real_rigs.path_camera(image, humanoid, moved, times)
    posed, columns = humanoid.copy(), []
    for t in times:
        moved.apply(posed, float(t), loop=False)
        positions, _ = skinlab.skin(binding, posed.forward_kinematics())  # the body, not the joints framed
        pixels = camera.project(positions, image.width, image.height)
        assert pixels[:, 0].min() > 0 and pixels[:, 0].max() < image.width
        assert pixels[:, 1].min() > 0 and pixels[:, 1].max() < image.height
        columns.append(pixels[:, 0].mean())
    assert np.ptp(columns) > 0.4 * image.width and np.all(np.diff(columns) < 0)  # it crosses the frame steadily


def test_the_path_camera_refuses_what_it_cannot_frame(walk_on_humanoid):
    _, humanoid, moved = walk_on_humanoid
    image = SimpleNamespace(width=480, height=240)
    with pytest.raises(ValueError, match="times"):
        real_rigs.path_camera(image, humanoid, moved, [])
    with pytest.raises(TypeError, match="skeleton"):
        real_rigs.path_camera(image, "humanoid", moved, [0.0])
