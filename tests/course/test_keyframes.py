"""skinlab.course.keyframes (notebook 06): interpolation curves and the slerp and key-segment exercises."""

from __future__ import annotations

import numpy as np
import pytest
from twins import negated, twin

from skinlab.course import keyframes


def _nlerp(q0, q1, u):
    q1 = -q1 if q0 @ q1 < 0 else q1
    blend = (1 - u) * q0 + u * q1
    return blend / np.linalg.norm(blend)


def test_nlerp_is_not_slerp(capsys):
    assert keyframes.check_slerp(_nlerp) is False
    assert "that is nlerp" in capsys.readouterr().out


def test_key_segment_reference():
    assert keyframes._key_segment_reference(np.array([0.0, 3.0]), 1.42) == (0, pytest.approx(1.42 / 3))
    assert keyframes._key_segment_reference(np.array([0.0, 1.0, 2.0]), 5.0) == (1, 1.0)


def test_checkers_reject_something_that_is_not_a_function():
    with pytest.raises(TypeError):
        keyframes.check_slerp(3)


_SLERP_TWIN = twin(keyframes._slerp_reference)


def test_slerp_accepts_the_negated_quaternion(capsys):
    assert keyframes.check_slerp.exercise.check(negated(_SLERP_TWIN)) is True
    assert capsys.readouterr().out.startswith("✓ slerp")


def test_interpolation_curves():
    curves = keyframes.interpolation_curves(160.0, n_samples=101)
    slerp, nlerp, linear = curves["slerp"], curves["nlerp"], curves["linear"]
    assert slerp[-1] == pytest.approx(160.0) and nlerp[-1] == pytest.approx(160.0)
    assert linear[-1] == pytest.approx(200.0)
    assert np.allclose(slerp, 160.0 * curves["time"], atol=1e-6)
    assert np.ptp(np.diff(nlerp)) > 0.1
