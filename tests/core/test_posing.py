"""Posing helpers: a joint's rotation from its rest, bend and twist angles."""

from __future__ import annotations

import numpy as np

from skinlab import joint_rotation
from skinlab import quaternion as quat

X, Y, Z = np.eye(3)


def test_joint_rotation_is_rest_times_bend_times_twist():
    rest = quat.from_axis_angle((0.3, 1.0, -0.2), 0.7)
    q = joint_rotation(rest, bend_x=30.0, bend_z=-45.0, twist=80.0)
    bend = quat.multiply(quat.from_axis_angle(X, np.radians(30.0)), quat.from_axis_angle(Z, np.radians(-45.0)))
    twist = quat.from_axis_angle(Y, np.radians(80.0))
    np.testing.assert_allclose(q, quat.multiply(quat.multiply(rest, bend), twist), atol=1e-12)
    np.testing.assert_allclose(quat.norm(q), 1.0)
    # the twist turns the bone about its own axis: the bone direction ignores it
    direction = quat.rotate(Y, q)
    np.testing.assert_allclose(direction, quat.rotate(Y, quat.multiply(rest, bend)), atol=1e-12)
